/// @file
/// The twin of the wristed instruments' drive: position-controlled motors (first-order, speed
/// limited) and the cables as springs between each motor's joint-space image C·θ_m and the joint,
/// with the joint's inertia and damping — so the joint lags and, under load, sits short of the
/// command by τ/k (the cable's compliance). Parameters are `drivers::WristServoOptions`. Loop code.
#pragma once

#include <Eigen/Core>

#include "fulcrum/core/finite.hpp"
#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/drivers/wrist_servo.hpp"
#include "fulcrum/kinematics/instrument.hpp"

namespace fulcrum::sim {

using core::Status;

/// The simulated servos and cables.
class SimulatedWristServos {
 public:
  /// @param coupling joint ← actuator map
  /// @param options servo and cable parameters
  /// @throws InvalidInput for non-positive parameters
  SimulatedWristServos(const kinematics::Couplingd& coupling, const drivers::WristServoOptions& options)
      : c_(coupling), o_(options) {
    if (!(o_.bandwidth > 0 && o_.cable_stiffness > 0 && o_.joint_inertia > 0 && o_.joint_damping >= 0 &&
          o_.rate > 0))
      throw InvalidInput("drivers::WristServoOptions", "bandwidth, stiffness, inertia, rate must be positive");
  }
  /// One servo period: the motors move towards `actuators` (first order, speed limited); each joint
  /// is pulled by its cable towards C·θ_m against inertia, damping and `load` (sub-stepped for the
  /// cable's stiff dynamics).
  /// @param actuators commanded motor positions [rad]
  /// @param load external joint torques [N·m]
  /// @return `kNonFiniteInput` (nothing moves)
  [[nodiscard]] Status step(const drivers::Vector4& actuators, const drivers::Vector4& load = drivers::Vector4::Zero()) noexcept {
    if (!core::allFinite(actuators) || !core::allFinite(load)) return Status::kNonFiniteInput;
    const double dt = 1.0 / o_.rate;
    const drivers::Vector4 v =
        (o_.bandwidth * (actuators - motor_)).cwiseMax(-o_.motor_speed).cwiseMin(o_.motor_speed);
    motor_ += dt * v;
    const drivers::Vector4 pulled = c_.jointsFromActuators(motor_);
    constexpr int kSub = 20;
    const double h = dt / kSub;
    for (int i = 0; i < kSub; ++i) {
      const drivers::Vector4 acc =
          (o_.cable_stiffness * (pulled - joints_) - o_.joint_damping * rate_ - load) / o_.joint_inertia;
      rate_ += h * acc;
      joints_ += h * rate_;
    }
    return Status::kOk;
  }
  /// Sets motors and joints (at start-up).
  /// @param joints [rad]
  void reset(const drivers::Vector4& joints) noexcept {
    joints_ = joints;
    rate_.setZero();
    motor_ = c_.actuatorsFromJoints(joints);
  }
  /// Joint positions [rad].
  [[nodiscard]] const drivers::Vector4& joints() const noexcept { return joints_; }
  /// Motor positions [rad].
  [[nodiscard]] const drivers::Vector4& motors() const noexcept { return motor_; }

 private:
  kinematics::Couplingd c_;
  drivers::WristServoOptions o_;
  drivers::Vector4 motor_ = drivers::Vector4::Zero();
  drivers::Vector4 joints_ = drivers::Vector4::Zero();
  drivers::Vector4 rate_ = drivers::Vector4::Zero();
};

}  // namespace fulcrum::sim
