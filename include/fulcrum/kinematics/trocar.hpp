/// @file
/// The trocar (remote centre of motion): the virtual-RCM construction from a desired tip pose to the
/// shaft line through the fulcrum, the fulcrum error, and the trocar-constrained velocity map.
#pragma once

#include <cmath>
#include <limits>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "fulcrum/core/fast_atan2.hpp"
#include "fulcrum/core/finite.hpp"
#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/core/twist.hpp"
#include "fulcrum/kinematics/instrument.hpp"

namespace fulcrum::kinematics {

/// A trocar port: the fulcrum every inserted instrument pivots about ([Paper] §2, "trocar
/// kinematics").
template <class Scalar>
struct Trocar {
  Vector3<Scalar> p_world_fulcrum = Vector3<Scalar>::Zero();  ///< fulcrum in world coordinates [m]
  /// Minimum insertion depth: distance from the fulcrum to the shaft's distal end (the pitch axis),
  /// so that the wrist never enters the port [m].
  Scalar min_depth = Scalar(0.02);
  /// Minimum length of shaft that stays outside the body, mount side [m].
  Scalar min_outside = Scalar(0.05);

  /// The tip pose with the wrist straight and the tip at `p_world_tip`: z along the shaft, from the
  /// fulcrum through the tip (into the body); x any unit vector ⟂ z (`unitOrthogonal`, so the same
  /// point always gives the same frame), y = z × x.
  /// @param p_world_tip the tip [m]
  /// @param[out] T_world_tip the pose; untouched unless `kOk`
  /// @return `kOk`; `kNonFiniteInput`; `kTooCloseToFulcrum` when the tip is at the fulcrum (no shaft
  ///         direction: ‖p − f‖ ≤ 64 ε (1 + ‖f‖))
  [[nodiscard]] Status straightTip(const Vector3<Scalar>& p_world_tip, Isometry3<Scalar>& T_world_tip) const noexcept {
    if (!core::allFinite(p_world_tip, p_world_fulcrum)) return Status::kNonFiniteInput;
    const Vector3<Scalar> d = p_world_tip - p_world_fulcrum;
    const Scalar n = d.norm();
    if (!(n > Scalar(64) * std::numeric_limits<Scalar>::epsilon() * (Scalar(1) + p_world_fulcrum.norm())))
      return Status::kTooCloseToFulcrum;
    const Vector3<Scalar> z = d / n, x = z.unitOrthogonal();
    T_world_tip.setIdentity();
    T_world_tip.linear() << x, z.cross(x), z;
    T_world_tip.translation() = p_world_tip;
    return Status::kOk;
  }
};

/// Checks a trocar at setup time. @throws InvalidInput naming the field
template <class Scalar>
void validate(const Trocar<Scalar>& t) {
  if (!core::allFinite(t.p_world_fulcrum)) throw InvalidInput("Trocar.p_world_fulcrum", "not finite");
  if (!(std::isfinite(t.min_depth) && t.min_depth >= 0)) throw InvalidInput("Trocar.min_depth", "must be >= 0");
  if (!(std::isfinite(t.min_outside) && t.min_outside >= 0)) {
    throw InvalidInput("Trocar.min_outside", "must be >= 0");
  }
}

namespace detail {

/// `validate` without exceptions: `kNonFiniteInput` for NaN/Inf, `kInvalidArgument` for a negative
/// depth or outside length.
template <class Scalar>
[[nodiscard]] inline Status checkTrocar(const Trocar<Scalar>& t) noexcept {
  if (!core::allFinite(t.p_world_fulcrum, t.min_depth, t.min_outside)) return Status::kNonFiniteInput;
  return t.min_depth >= 0 && t.min_outside >= 0 ? Status::kOk : Status::kInvalidArgument;
}

}  // namespace detail

/// The instrument configuration that puts the tip at a pose with the shaft through the fulcrum.
template <class Scalar>
struct RcmSolution {
  Matrix3<Scalar> R_world_shaft;  ///< shaft frame after the roll: x = pitch axis, z = shaft axis (outward)
  Vector3<Scalar> p_world_pitch;  ///< distal end of the shaft (on the pitch axis) [m]
  Scalar depth = 0;               ///< fulcrum to distal end along the shaft [m]
  Scalar pitch = 0;               ///< wrist pitch [rad]
  Scalar yaw = 0;                 ///< wrist yaw [rad]
};

/// The virtual-RCM construction: from the desired tip pose, back to the yaw axis, to the pitch axis,
/// then the shaft line through the fulcrum.
///
/// The pitch axis x_s must be perpendicular to the shaft, which passes through the fulcrum f and the
/// pitch point p_pitch = p_yaw − pitch_to_yaw·z_pitch. Since x_s ⟂ z_pitch, the condition reduces to
/// x_s·(p_yaw − f) = 0 with x_s = cos(yaw)·x_tip + sin(yaw)·z_tip: yaw in closed form, the solution with
/// cos(yaw) ≥ 0 (the wrist bent less than 90°). Then z_s = (p_pitch − f)/‖·‖ and the pitch turns z_s
/// into z_pitch about x_s. Exact: the fulcrum lies on the shaft line to rounding.
/// @param trocar the port
/// @param instrument geometry
/// @param T_world_tip desired tip pose
/// @param[out] out shaft frame, depth and wrist angles; untouched unless `kOk`
/// @return `kOk`; `kTooCloseToFulcrum` (depth below `min_depth`); `kUnreachable` (the shaft would have
///         to enter deeper than its length allows); `kSingular` (the yaw axis passes through the
///         fulcrum); `kNonFiniteInput` (pose, trocar or instrument); `kInvalidArgument` (trocar or
///         instrument parameters `validate` refuses); `kNotNormalized`
template <class Scalar>
[[nodiscard]] inline Status solveRcm(const Trocar<Scalar>& trocar, const InstrumentParams<Scalar>& instrument,
                                     const Isometry3<Scalar>& T_world_tip, RcmSolution<Scalar>& out) noexcept {
  using std::abs;
  using std::cos;
  using std::sin;
  if (const Status s = detail::checkTrocar(trocar); s != Status::kOk) return s;
  if (const Status s = detail::checkInstrument(instrument); s != Status::kOk) return s;
  if (!core::allFinite(T_world_tip)) return Status::kNonFiniteInput;
  const Matrix3<Scalar> R = T_world_tip.linear();
  if (!core::isRotation(R)) return Status::kNotNormalized;
  const Vector3<Scalar> x_tip = R.col(0), z_tip = R.col(2);
  const Vector3<Scalar> p_yaw = T_world_tip.translation() - instrument.yaw_to_tip * z_tip;
  const Vector3<Scalar> w = p_yaw - trocar.p_world_fulcrum;
  const Scalar a = x_tip.dot(w), b = z_tip.dot(w);
  const Scalar scale = w.norm();
  if (std::hypot(a, b) <= Scalar(64) * std::numeric_limits<Scalar>::epsilon() * (Scalar(1) + scale)) {
    return Status::kSingular;
  }
  // cos(yaw)·a + sin(yaw)·b = 0, with cos(yaw) ≥ 0.
  const Scalar yaw = b >= Scalar(0) ? core::fastAtan2(-a, b) : core::fastAtan2(a, -b);
  const Scalar cy = cos(yaw), sy = sin(yaw);
  const Vector3<Scalar> x_s = cy * x_tip + sy * z_tip;
  const Vector3<Scalar> z_pitch = -sy * x_tip + cy * z_tip;
  const Vector3<Scalar> p_pitch = p_yaw - instrument.pitch_to_yaw * z_pitch;
  const Vector3<Scalar> v = p_pitch - trocar.p_world_fulcrum;
  const Scalar depth = v.norm();
  if (depth < trocar.min_depth) return Status::kTooCloseToFulcrum;
  if (depth > instrument.shaft_length - trocar.min_outside) return Status::kUnreachable;
  const Vector3<Scalar> z_s = v / depth;
  // Re-orthogonalise x_s against z_s (they are perpendicular to rounding by construction).
  const Vector3<Scalar> x_o = (x_s - x_s.dot(z_s) * z_s).normalized();
  const Vector3<Scalar> y_s = z_s.cross(x_o);
  out.R_world_shaft.col(0) = x_o;
  out.R_world_shaft.col(1) = y_s;
  out.R_world_shaft.col(2) = z_s;
  out.p_world_pitch = p_pitch;
  out.depth = depth;
  out.pitch = core::fastAtan2(z_s.cross(z_pitch).dot(x_o), z_s.dot(z_pitch));
  out.yaw = yaw;
  return Status::kOk;
}

/// Distance from the fulcrum to the shaft line of an instrument whose mount frame is `T_world_mount`
/// (the shaft is the mount's z axis) [m]. 0 for a perfectly constrained instrument.
/// @param trocar the port
/// @param T_world_mount instrument mount pose
/// @param[out] error the distance [m]; untouched unless `kOk`
template <class Scalar>
[[nodiscard]] inline Status fulcrumError(const Trocar<Scalar>& trocar, const Isometry3<Scalar>& T_world_mount,
                                         Scalar& error) noexcept {
  if (const Status s = detail::checkTrocar(trocar); s != Status::kOk) return s;
  if (!core::allFinite(T_world_mount)) return Status::kNonFiniteInput;
  const Vector3<Scalar> z = T_world_mount.linear().col(2);
  error = (trocar.p_world_fulcrum - T_world_mount.translation()).cross(z).norm() / z.norm();
  return Status::kOk;
}

/// Rates of a trocar-constrained instrument with locked wrist and held roll: insertion along the
/// shaft and the two pivot rates about the shaft frame's x and y axes through the fulcrum.
template <class Scalar>
struct TrocarRates {
  Scalar insertion = 0;  ///< ḋ, along the shaft z (positive = deeper) [m/s]
  Scalar pivot_x = 0;    ///< angular rate about the shaft x axis [rad/s]
  Scalar pivot_y = 0;    ///< angular rate about the shaft y axis [rad/s]
};

/// The trocar-constrained velocity map, closed form (no pseudo-inverse): the rates that move the
/// point `p_world_point` rigidly attached to the shaft (the tip, the wrist locked) with linear velocity
/// `v_world_point`, with no roll. Solves [z, x × r, y × r]·(ḋ, ω_x, ω_y) = v, r = p − f, by Cramer's
/// rule: this is the 3-DoF part of the paper's §3.2 servo (v_x, v_y, v_z free, the two angular rates
/// fixed by the trocar).
/// @param p_world_fulcrum fulcrum [m]
/// @param R_world_shaft shaft frame (x, y pivot axes; z shaft axis)
/// @param p_world_point the driven point [m]
/// @param v_world_point its desired linear velocity [m/s]
/// @param[out] rates insertion and pivot rates; untouched unless `kOk`
/// @return `kSingular` when the point lies on the fulcrum, `kNonFiniteInput`
template <class Scalar>
[[nodiscard]] inline Status trocarRates(const Vector3<Scalar>& p_world_fulcrum, const Matrix3<Scalar>& R_world_shaft,
                                        const Vector3<Scalar>& p_world_point, const Vector3<Scalar>& v_world_point,
                                        TrocarRates<Scalar>& rates) noexcept {
  if (!core::allFinite(p_world_fulcrum, R_world_shaft, p_world_point, v_world_point)) {
    return Status::kNonFiniteInput;
  }
  const Vector3<Scalar> r = p_world_point - p_world_fulcrum;
  const Vector3<Scalar> c0 = R_world_shaft.col(2);
  const Vector3<Scalar> c1 = R_world_shaft.col(0).cross(r);
  const Vector3<Scalar> c2 = R_world_shaft.col(1).cross(r);
  const Scalar det = c0.dot(c1.cross(c2));
  if (std::abs(det) <= Scalar(1e3) * std::numeric_limits<Scalar>::epsilon() * (Scalar(1e-6) + r.squaredNorm())) {
    return Status::kSingular;
  }
  rates.insertion = v_world_point.dot(c1.cross(c2)) / det;
  rates.pivot_x = c0.dot(v_world_point.cross(c2)) / det;
  rates.pivot_y = c0.dot(c1.cross(v_world_point)) / det;
  return Status::kOk;
}

/// The twist of the shaft at the fulcrum for given rates, in world coordinates (v of the shaft point
/// at the fulcrum, ω).
template <class Scalar>
[[nodiscard]] inline core::Twist<Scalar> shaftTwistAtFulcrum(const Matrix3<Scalar>& R_world_shaft,
                                                             const TrocarRates<Scalar>& rates) noexcept {
  core::Twist<Scalar> xi;
  xi.template head<3>() = rates.insertion * R_world_shaft.col(2);
  xi.template tail<3>() = rates.pivot_x * R_world_shaft.col(0) + rates.pivot_y * R_world_shaft.col(1);
  return xi;
}

using Trocard = Trocar<double>;  ///< `double` trocar.

}  // namespace fulcrum::kinematics
