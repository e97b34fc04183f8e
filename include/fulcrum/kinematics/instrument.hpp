/// @file
/// Wristed (EndoWrist-like) instruments: shaft roll, wrist pitch, wrist yaw and jaw; forward
/// kinematics and the actuator ↔ joint coupling of a cable-driven wrist.
#pragma once

#include <cmath>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>

#include "fulcrum/core/finite.hpp"
#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/core/twist.hpp"
#include "fulcrum/kinematics/joint_limits.hpp"

namespace fulcrum::kinematics {

/// Instrument joints (roll, pitch, yaw, jaw) [rad]. `jaw` is the opening angle between the blades.
template <class Scalar>
using InstrumentJoints = Eigen::Matrix<Scalar, 4, 1>;

/// Geometry and limits of a wristed instrument.
///
/// Frames: the mount frame sits on the robot flange, z along the shaft (the flange z axis, so the
/// instrument roll and J6 turn about one axis: the paper's "8 DoF"). T_mount_tip =
/// Rz(roll)·Tz(shaft_length)·Rx(pitch)·Tz(pitch_to_yaw)·Ry(yaw)·Tz(yaw_to_tip): the pitch axis is the
/// shaft frame's x at the distal end of the shaft, the yaw axis is y after the pitch, the tip (jaw
/// centre) lies yaw_to_tip beyond the yaw axis along the tip z.
template <class Scalar>
struct InstrumentParams {
  Scalar shaft_length = Scalar(0.45);    ///< mount origin to pitch axis [m]
  Scalar pitch_to_yaw = Scalar(0.0091);  ///< pitch axis to yaw axis [m] (EndoWrist-like: 9.1 mm)
  Scalar yaw_to_tip = Scalar(0.010);     ///< yaw axis to the jaw centre [m]
  /// Limits of roll, pitch, yaw and jaw [rad] (default ±260°, ±80°, ±80°, 0…60°).
  JointLimits<Scalar, 4> limits = JointLimits<Scalar, 4>::fromDegrees({-260, -80, -80, 0}, {260, 80, 80, 60});
};

/// The earlier name, kept for existing code (one suffix per kind: `Params` for physical parameters,
/// `Options` for run-time knobs).
template <class Scalar>
using InstrumentParameters [[deprecated("renamed InstrumentParams")]] = InstrumentParams<Scalar>;

/// Checks instrument geometry at setup time.
/// @throws InvalidInput naming the field (non-finite, non-positive length, reversed limits)
template <class Scalar>
void validate(const InstrumentParams<Scalar>& p) {
  if (!(std::isfinite(p.shaft_length) && p.shaft_length > 0)) {
    throw InvalidInput("InstrumentParams.shaft_length", "must be finite and positive");
  }
  if (!(std::isfinite(p.pitch_to_yaw) && p.pitch_to_yaw >= 0)) {
    throw InvalidInput("InstrumentParams.pitch_to_yaw", "must be finite and not negative");
  }
  if (!(std::isfinite(p.yaw_to_tip) && p.yaw_to_tip >= 0)) {
    throw InvalidInput("InstrumentParams.yaw_to_tip", "must be finite and not negative");
  }
  if (!core::allFinite(p.limits.lower, p.limits.upper) || !(p.limits.lower.array() <= p.limits.upper.array()).all()) {
    throw InvalidInput("InstrumentParams.limits", "must be finite with lower <= upper");
  }
}

namespace detail {

/// `validate` without exceptions, for the loop-rate functions: `kNonFiniteInput` for NaN/Inf in any
/// field, `kInvalidArgument` for a non-positive shaft, a negative wrist length or reversed limits.
template <class Scalar>
[[nodiscard]] inline Status checkInstrument(const InstrumentParams<Scalar>& p) noexcept {
  if (!core::allFinite(p.shaft_length, p.pitch_to_yaw, p.yaw_to_tip)) return Status::kNonFiniteInput;
  if (const Status s = checkLimits(p.limits); s != Status::kOk) return s;
  return p.shaft_length > 0 && p.pitch_to_yaw >= 0 && p.yaw_to_tip >= 0 ? Status::kOk : Status::kInvalidArgument;
}

}  // namespace detail

/// Points and axes of the instrument in its mount frame, for one joint configuration.
template <class Scalar>
struct InstrumentFrames {
  Isometry3<Scalar> T_mount_tip;    ///< tip (jaw centre) pose
  Vector3<Scalar> p_pitch;          ///< point on the pitch axis (distal end of the shaft) [m]
  Vector3<Scalar> p_yaw;            ///< point on the yaw axis [m]
  Vector3<Scalar> axis_roll;        ///< shaft axis (mount z)
  Vector3<Scalar> axis_pitch;       ///< pitch axis (shaft frame x after roll)
  Vector3<Scalar> axis_yaw;         ///< yaw axis (y after pitch)
};

/// Forward kinematics of the instrument (jaw does not move the tip frame).
/// @param p geometry
/// @param q joints (roll, pitch, yaw, jaw) [rad]
/// @param[out] frames tip pose, axis points and directions in the mount frame; untouched unless `kOk`
/// @return `kOk`; `kNonFiniteInput` (joints or parameters), `kInvalidArgument` (parameters
///         `validate` refuses)
template <class Scalar>
[[nodiscard]] inline Status forward(const InstrumentParams<Scalar>& p, const InstrumentJoints<Scalar>& q,
                                    InstrumentFrames<Scalar>& frames) noexcept {
  using std::cos;
  using std::sin;
  if (const Status s = detail::checkInstrument(p); s != Status::kOk) return s;
  if (!core::allFinite(q)) return Status::kNonFiniteInput;
  const Scalar cr = cos(q(0)), sr = sin(q(0)), cp = cos(q(1)), sp = sin(q(1)), cy = cos(q(2)), sy = sin(q(2));
  Matrix3<Scalar> Rr, Rp, Ry;
  Rr << cr, -sr, 0, sr, cr, 0, 0, 0, 1;
  Rp << 1, 0, 0, 0, cp, -sp, 0, sp, cp;
  Ry << cy, 0, sy, 0, 1, 0, -sy, 0, cy;
  const Matrix3<Scalar> R_pitch = Rr * Rp;
  const Matrix3<Scalar> R_tip = R_pitch * Ry;
  frames.axis_roll = Vector3<Scalar>::UnitZ();
  frames.axis_pitch = Rr.col(0);
  frames.axis_yaw = R_pitch.col(1);
  frames.p_pitch = p.shaft_length * Vector3<Scalar>::UnitZ();
  frames.p_yaw = frames.p_pitch + p.pitch_to_yaw * R_pitch.col(2);
  frames.T_mount_tip.linear() = R_tip;
  frames.T_mount_tip.translation() = frames.p_yaw + p.yaw_to_tip * R_tip.col(2);
  frames.T_mount_tip.makeAffine();
  return Status::kOk;
}

/// Closed-form inverse of the instrument: roll, pitch and yaw that give the tip pose `T_mount_tip` in
/// the mount frame. The orientation fixes them (R = Rz(roll)·Rx(pitch)·Ry(yaw), the solution with
/// |pitch| ≤ 90°); the position must then be the one the geometry reaches.
/// @param p geometry
/// @param T_mount_tip desired tip pose in the mount frame
/// @param jaw jaw opening to return in `q(3)` [rad]
/// @param[out] q (roll, pitch, yaw, jaw); untouched unless `kOk`
/// @param position_tolerance allowed distance between the reached and the desired tip position [m]
/// @return `kUnreachable` if the position does not follow from the orientation, `kSingular` at
///         pitch = ±90° (roll and yaw about one axis), `kNonFiniteInput` (pose, jaw, tolerance or
///         parameters), `kInvalidArgument` (parameters `validate` refuses, negative tolerance),
///         `kNotNormalized`
template <class Scalar>
[[nodiscard]] inline Status inverse(const InstrumentParams<Scalar>& p, const Isometry3<Scalar>& T_mount_tip, Scalar jaw,
                                    InstrumentJoints<Scalar>& q, Scalar position_tolerance = Scalar(1e-9)) noexcept {
  using std::atan2;
  if (const Status s = detail::checkInstrument(p); s != Status::kOk) return s;
  if (!core::allFinite(T_mount_tip) || !core::allFinite(jaw) || !(position_tolerance >= 0)) {
    return std::isnan(position_tolerance) || !core::allFinite(T_mount_tip) || !core::allFinite(jaw)
               ? Status::kNonFiniteInput
               : Status::kInvalidArgument;
  }
  const Matrix3<Scalar> R = T_mount_tip.linear();
  if (!core::isRotation(R)) return Status::kNotNormalized;
  // Rz(r)·Rx(p)·Ry(y): R(2,1) = sin p, R(0,1) = −sin r cos p, R(1,1) = cos r cos p,
  // R(2,0) = −cos p sin y, R(2,2) = cos p cos y.
  const Scalar cp = std::sqrt(R(0, 1) * R(0, 1) + R(1, 1) * R(1, 1));
  if (cp < Scalar(1e-12)) return Status::kSingular;
  InstrumentJoints<Scalar> sol;
  sol(0) = atan2(-R(0, 1), R(1, 1));
  sol(1) = atan2(R(2, 1), cp);
  sol(2) = atan2(-R(2, 0), R(2, 2));
  sol(3) = jaw;
  InstrumentFrames<Scalar> f;
  (void)forward(p, sol, f);
  if ((f.T_mount_tip.translation() - T_mount_tip.translation()).norm() > position_tolerance) {
    return Status::kUnreachable;
  }
  q = sol;
  return Status::kOk;
}

/// Actuator ↔ joint coupling of a cable-driven wrist: q_joint = C · q_actuator, for the four joints
/// (roll, pitch, yaw, jaw) and four actuators (servo motors through Oldham couplings, [Paper] §2).
/// Positions and velocities map with C and C⁻¹; torques with the transpose, so that power is
/// preserved: τ_actuator = Cᵀ τ_joint.
template <class Scalar>
class Coupling {
 public:
  using Matrix4 = Eigen::Matrix<Scalar, 4, 4>;  ///< 4×4 matrix
  using Vector4 = Eigen::Matrix<Scalar, 4, 1>;  ///< 4-vector

  /// @param joint_from_actuator C, 4×4, invertible
  /// @throws InvalidInput if C is not finite or is singular (condition number above 1e8)
  explicit Coupling(const Matrix4& joint_from_actuator) : C_(joint_from_actuator) {
    if (!C_.allFinite()) throw InvalidInput("Coupling", "matrix is not finite");
    const Eigen::JacobiSVD<Matrix4> svd(C_);
    const Scalar smax = svd.singularValues()(0), smin = svd.singularValues()(3);
    if (!(smin > smax * Scalar(1e-8))) throw InvalidInput("Coupling", "matrix is singular");
    C_inv_ = C_.inverse();
  }

  /// An EndoWrist-like default: roll and pitch each driven by one motor; the two jaw blades are driven
  /// by one motor each and follow the pitch cables (coupling −0.5 per blade), yaw = mean of the
  /// blades, jaw = their difference. Gear ratios are illustrative, not a calibrated instrument.
  [[nodiscard]] static Coupling makeDefault() {
    Matrix4 C;
    // actuators: m0 roll, m1 pitch, m2 blade 1, m3 blade 2 [rad of motor]
    C << Scalar(0.65), 0, 0, 0,                              // roll
        0, Scalar(0.98), 0, 0,                               // pitch
        0, Scalar(-0.5) * Scalar(0.98), Scalar(0.6), Scalar(0.6),  // yaw = (b1 + b2)/2, blades couple to pitch
        0, 0, Scalar(-1.2), Scalar(1.2);                     // jaw = b2 − b1
    return Coupling(C);
  }

  /// Joint positions (or velocities) from actuator positions (or velocities).
  [[nodiscard]] Vector4 jointsFromActuators(const Vector4& actuators) const noexcept { return C_ * actuators; }
  /// Actuator positions (or velocities) from joint positions (or velocities).
  [[nodiscard]] Vector4 actuatorsFromJoints(const Vector4& joints) const noexcept { return C_inv_ * joints; }
  /// Actuator torques that produce the joint torques `joint_torques` [N·m]: τ_a = Cᵀ τ_j.
  [[nodiscard]] Vector4 actuatorTorques(const Vector4& joint_torques) const noexcept {
    return C_.transpose() * joint_torques;
  }
  /// Joint torques produced by actuator torques [N·m]: τ_j = C⁻ᵀ τ_a.
  [[nodiscard]] Vector4 jointTorques(const Vector4& actuator_torques) const noexcept {
    return C_inv_.transpose() * actuator_torques;
  }
  /// C.
  [[nodiscard]] const Matrix4& matrix() const noexcept { return C_; }
  /// C⁻¹.
  [[nodiscard]] const Matrix4& inverseMatrix() const noexcept { return C_inv_; }

 private:
  Matrix4 C_;
  Matrix4 C_inv_;
};

using InstrumentParametersd = InstrumentParams<double>;  ///< `double` instrument geometry.
using Couplingd = Coupling<double>;                          ///< `double` coupling.

}  // namespace fulcrum::kinematics
