/// @file
/// The wristed instruments' drive ([Paper] §2: small servo motors turn the instrument's input discs
/// through Oldham couplings; cables carry the motion to roll, pitch, yaw and jaw). `WristServoCommand`
/// turns joint targets into actuator commands through the kinematics module's `Coupling` and
/// refuses what the servos must not get (non-finite, outside the joint limits, faster than the
/// motors); its twin is `sim::SimulatedWristServos` (fulcrum/sim/wrist_servos.hpp). Loop code.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Core>

#include "fulcrum/core/finite.hpp"
#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/kinematics/instrument.hpp"

namespace fulcrum::drivers {

using Vector4 = Eigen::Vector4d;  ///< roll, pitch, yaw, jaw (or four actuators)

/// Servo and cable parameters.
struct WristServoOptions {
  kinematics::JointLimits<double, 4> limits =
      kinematics::InstrumentParametersd{}.limits;  ///< joint limits [rad]
  double motor_speed = 2 * std::numbers::pi;                   ///< largest motor speed [rad/s]
  double bandwidth = 40.0;                         ///< motor position loop bandwidth [rad/s]
  double cable_stiffness = 0.8;                    ///< cable stiffness at each joint [N·m/rad]
  double joint_inertia = 2e-6;                     ///< [kg·m²]
  double joint_damping = 1e-3;                     ///< [N·m·s/rad] (damping ratio 0.4 with the defaults)
  double rate = 1000.0;                            ///< servo rate [Hz]
};

/// Joint targets → actuator commands, refusing what the servos must not get.
class WristServoCommand {
 public:
  /// @param coupling joint ← actuator map
  /// @param options limits and rates
  /// @throws InvalidInput for a non-positive speed or rate
  WristServoCommand(const kinematics::Couplingd& coupling, const WristServoOptions& options)
      : c_(coupling), o_(options) {
    if (!(o_.motor_speed > 0 && o_.rate > 0))
      throw InvalidInput("WristServoOptions", "speed and rate must be positive");
  }
  /// Sets the actuators' current position (at start-up, from the encoders).
  /// @param actuators [rad]
  void reset(const Vector4& actuators) noexcept { last_ = actuators; }
  /// The actuator command for joint targets.
  /// @param joints (roll, pitch, yaw, jaw) [rad]
  /// @param[out] actuators [rad]; untouched unless `kOk`
  /// @return `kNonFiniteInput`, `kOutOfRange` (joint limits), `kStepTooLarge` (faster than
  ///         motor_speed from the last command)
  [[nodiscard]] Status command(const Vector4& joints, Vector4& actuators) noexcept {
    if (!core::allFinite(joints)) return Status::kNonFiniteInput;
    if (!o_.limits.contains(joints)) return Status::kOutOfRange;
    const Vector4 a = c_.actuatorsFromJoints(joints);
    if ((a - last_).cwiseAbs().maxCoeff() > o_.motor_speed / o_.rate * (1 + 1e-9))
      return Status::kStepTooLarge;
    last_ = a;
    actuators = a;
    return Status::kOk;
  }
  /// As `command`, but a step faster than motor_speed is shortened to it (a rate limiter) rather
  /// than refused: the servos approach the target at full speed.
  /// @param joints (roll, pitch, yaw, jaw) [rad]
  /// @param[out] actuators [rad]; untouched unless `kOk` or `kThresholdReached`
  /// @return `kOk`; `kThresholdReached` when the step was shortened; `kNonFiniteInput`, `kOutOfRange`
  [[nodiscard]] Status commandLimited(const Vector4& joints, Vector4& actuators) noexcept {
    if (!core::allFinite(joints)) return Status::kNonFiniteInput;
    if (!o_.limits.contains(joints)) return Status::kOutOfRange;
    const double m = o_.motor_speed / o_.rate;
    const Vector4 want = c_.actuatorsFromJoints(joints) - last_;
    const Vector4 step = want.cwiseMax(-m).cwiseMin(m);
    last_ += step;
    actuators = last_;
    return step == want ? Status::kOk : Status::kThresholdReached;
  }

 private:
  kinematics::Couplingd c_;
  WristServoOptions o_;
  Vector4 last_ = Vector4::Zero();
};

}  // namespace fulcrum::drivers
