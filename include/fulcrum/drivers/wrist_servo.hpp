/// @file
/// The wristed instruments' drive ([Paper] §2: small servo motors turn the instrument's input discs
/// through Oldham couplings; cables carry the motion to roll, pitch, yaw and jaw). `WristServoCommand`
/// turns joint targets into actuator commands through the kinematics module's `Coupling` and
/// refuses what the servos must not get (non-finite, outside the joint limits, faster than the
/// motors); `SimulatedWristServos` is the twin: position-controlled motors (first-order, speed
/// limited) and the cables as springs between each motor's joint-space image C·θ_m and the joint,
/// with the joint's inertia and damping — so the joint lags and, under load, sits short of the
/// command by τ/k (the cable's compliance). Loop code.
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
  Status command(const Vector4& joints, Vector4& actuators) noexcept {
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
  Status commandLimited(const Vector4& joints, Vector4& actuators) noexcept {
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

/// The simulated servos and cables.
class SimulatedWristServos {
 public:
  /// @param coupling joint ← actuator map
  /// @param options servo and cable parameters
  /// @throws InvalidInput for non-positive parameters
  SimulatedWristServos(const kinematics::Couplingd& coupling, const WristServoOptions& options)
      : c_(coupling), o_(options) {
    if (!(o_.bandwidth > 0 && o_.cable_stiffness > 0 && o_.joint_inertia > 0 && o_.joint_damping >= 0 &&
          o_.rate > 0))
      throw InvalidInput("WristServoOptions", "bandwidth, stiffness, inertia, rate must be positive");
  }
  /// One servo period: the motors move towards `actuators` (first order, speed limited); each joint
  /// is pulled by its cable towards C·θ_m against inertia, damping and `load` (sub-stepped for the
  /// cable's stiff dynamics).
  /// @param actuators commanded motor positions [rad]
  /// @param load external joint torques [N·m]
  /// @return `kNonFiniteInput` (nothing moves)
  Status step(const Vector4& actuators, const Vector4& load = Vector4::Zero()) noexcept {
    if (!core::allFinite(actuators) || !core::allFinite(load)) return Status::kNonFiniteInput;
    const double dt = 1.0 / o_.rate;
    const Vector4 v =
        (o_.bandwidth * (actuators - motor_)).cwiseMax(-o_.motor_speed).cwiseMin(o_.motor_speed);
    motor_ += dt * v;
    const Vector4 pulled = c_.jointsFromActuators(motor_);
    constexpr int kSub = 20;
    const double h = dt / kSub;
    for (int i = 0; i < kSub; ++i) {
      const Vector4 acc =
          (o_.cable_stiffness * (pulled - joints_) - o_.joint_damping * rate_ - load) / o_.joint_inertia;
      rate_ += h * acc;
      joints_ += h * rate_;
    }
    return Status::kOk;
  }
  /// Sets motors and joints (at start-up).
  /// @param joints [rad]
  void reset(const Vector4& joints) noexcept {
    joints_ = joints;
    rate_.setZero();
    motor_ = c_.actuatorsFromJoints(joints);
  }
  /// Joint positions [rad].
  [[nodiscard]] const Vector4& joints() const noexcept { return joints_; }
  /// Motor positions [rad].
  [[nodiscard]] const Vector4& motors() const noexcept { return motor_; }

 private:
  kinematics::Couplingd c_;
  WristServoOptions o_;
  Vector4 motor_ = Vector4::Zero();
  Vector4 joints_ = Vector4::Zero();
  Vector4 rate_ = Vector4::Zero();
};

}  // namespace fulcrum::drivers
