// One patient-side arm of the four-arm system on simulated hardware: a simulated MELFA controller
// in MXT mode on UDP loopback with the PC-side client, and the wristed instrument's servos with
// their cables. `track(q)` takes a 1 kHz joint command (robot and instrument) and replaces it by
// what the hardware reached: every MXT cycle (7.11 ms) the robot joints go to the controller and its
// reply comes back; every millisecond the instrument joints go through the coupling to the servos.
#pragma once

#include <cmath>
#include <memory>

#include <fulcrum/drivers.hpp>
#include <fulcrum/kinematics.hpp>
#include <fulcrum/sim/mxt_controller.hpp>
#include <fulcrum/sim/wrist_servos.hpp>

namespace fulcrum::examples::system {

/// Counters of one arm's run.
struct ArmRunStats {
  long commands = 0;    ///< 1 kHz commands
  long mxt_cycles = 0;  ///< MXT exchanges
  long refused = 0;     ///< MXT targets the client refused (NaN, limits)
  long limited = 0;     ///< MXT targets shortened to the joint speed limits (the arm lags)
  drivers::Joints6 peak_speed = drivers::Joints6::Zero();  ///< largest commanded joint speed / its limit
  long missed = 0;                                         ///< MXT replies missed
  double worst_wrist_lag = 0;  ///< largest |command − servo joint| of roll, pitch, yaw [rad]
  double worst_jaw_lag = 0;    ///< the same for the jaw [rad] (its steps at gripper toggles)
};

/// An arm on simulated hardware.
class PatientSideArm {
 public:
  /// @param robot the arm's model (`ArmConfig::robot`): the controller twin and the client's target
  ///        checks both take its limits and rated speeds
  /// @param q0 the joints the arm starts at (docked at its port)
  /// @param cycle the MXT cycle [s]
  PatientSideArm(const kinematics::RobotModel& robot, const kinematics::ArmJoints<double>& q0,
                 double cycle = 7.11e-3)
      : controller_(controllerOptions(robot, q0, cycle)),
        coupling_(kinematics::Couplingd::makeDefault()),
        wrist_command_(coupling_, drivers::WristServoOptions{}),
        wrist_(coupling_, drivers::WristServoOptions{}),
        cycle_ms_(static_cast<int>(std::lround(cycle * 1e3))) {
    controller_.start();
    drivers::MxtClientOptions co = drivers::MxtClientOptions::forRobot(robot);
    co.port = controller_.port();
    co.cycle = cycle;
    co.reply_timeout = 0.05;  // unpaced on a shared machine: wait for the reply rather than miss it
    client_ = std::make_unique<drivers::MxtClient>(co);
    if (client_->connect() != Status::kOk)
      throw InvalidInput("PatientSideArm", "the simulated controller did not answer");
    wrist_.reset(q0.instrument);
    wrist_command_.reset(coupling_.actuatorsFromJoints(q0.instrument));
  }

  /// One 1 kHz command; `q` becomes the joints the hardware reached.
  /// @param q commanded joints (robot J1…J6, instrument roll, pitch, yaw, jaw) [rad]
  /// @return `kLinkLost` if the MXT link was lost; `kStepTooLarge` for a robot target more than twice
  ///         as fast as the rated joint speeds (the arm holds); otherwise `kOk`
  Status track(kinematics::ArmJoints<double>& q) {
    ++stats_.commands;
    drivers::Vector4 a = drivers::Vector4::Zero();
    const Status w = wrist_command_.commandLimited(q.instrument, a);
    if (w == Status::kOk || w == Status::kThresholdReached)
      (void)wrist_.step(a);  // both finite (checked by commandLimited): kOk
    else
      (void)wrist_.step(wrist_.motors());  // hold the motors where they are
    const drivers::Vector4 lag = (wrist_.joints() - q.instrument).cwiseAbs();
    stats_.worst_wrist_lag = std::max(stats_.worst_wrist_lag, lag.head<3>().maxCoeff());
    stats_.worst_jaw_lag = std::max(stats_.worst_jaw_lag, lag(3));
    if (++tick_ >= cycle_ms_) {
      tick_ = 0;
      ++stats_.mxt_cycles;
      // A target up to twice the arm's rated speed is shortened to 95 % of it (the arm lags and
      // catches up); a larger jump is a discontinuity (an IK branch switch): the arm holds and the
      // caller is told, as the client would refuse it.
      const drivers::MxtClientOptions& co = client_->options();
      const drivers::Joints6 rated = co.speed_fraction * co.cycle * co.max_speed;
      const drivers::Joints6 want = q.robot - client_->target();
      if (!want.allFinite() || (want.cwiseAbs().array() > 2.0 * rated.array()).any()) {
        ++stats_.refused;
        (void)client_->hold();  // a missed reply is counted by the client; kLinkLost shows in the next cycle
        return Status::kStepTooLarge;
      }
      stats_.peak_speed = stats_.peak_speed.cwiseMax(want.cwiseAbs().cwiseQuotient(co.cycle * co.max_speed));
      const drivers::Joints6 step = want.cwiseMax(-0.95 * rated).cwiseMin(0.95 * rated);
      if (step != want) ++stats_.limited;
      const Status s = client_->moveJoints(client_->target() + step);
      if (s == Status::kLinkLost) return s;
      if (s == Status::kNotConverged)
        ++stats_.missed;
      else if (s != Status::kOk)
        ++stats_.refused;
    }
    q.robot = client_->feedback();
    q.instrument = wrist_.joints();
    return Status::kOk;
  }
  /// Ends MXT control.
  void finish() { (void)client_->end(); }  // the run is over whether or not the controller acknowledges
  /// The run's counters.
  [[nodiscard]] const ArmRunStats& stats() const { return stats_; }
  /// The simulated controller.
  [[nodiscard]] const sim::SimulatedMxtController& controller() const { return controller_; }

 private:
  static sim::SimulatedMxtOptions controllerOptions(const kinematics::RobotModel& robot,
                                                        const kinematics::ArmJoints<double>& q0, double cycle) {
    sim::SimulatedMxtOptions o = sim::SimulatedMxtOptions::forRobot(robot);
    o.initial = q0.robot;
    o.cycle = cycle;
    o.fault_after = 2.0;  // the demo's threads may be descheduled on a loaded machine
    return o;
  }
  sim::SimulatedMxtController controller_;
  kinematics::Couplingd coupling_;
  drivers::WristServoCommand wrist_command_;
  sim::SimulatedWristServos wrist_;
  std::unique_ptr<drivers::MxtClient> client_;
  int cycle_ms_;
  int tick_ = 0;
  ArmRunStats stats_;
};

}  // namespace fulcrum::examples::system
