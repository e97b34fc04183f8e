/// @file
/// Twists (v, ω), wrenches (f, τ) and the 6×6 velocity twist transform between frames.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "fulcrum/core/finite.hpp"
#include "fulcrum/core/rotation.hpp"
#include "fulcrum/core/status.hpp"

namespace fulcrum::core {

/// A twist ξ = (v, ω): linear velocity [m/s] of the frame's origin, then angular velocity [rad/s],
/// both expressed in the frame named by the variable (`xi_c` is in frame c).
template <class Scalar>
using Twist = Eigen::Matrix<Scalar, 6, 1>;
/// A wrench w = (f, τ): force [N] then torque about the frame's origin [N·m].
template <class Scalar>
using Wrench = Eigen::Matrix<Scalar, 6, 1>;
/// 6×6 matrix.
template <class Scalar>
using Matrix6 = Eigen::Matrix<Scalar, 6, 6>;
/// Rigid transform. `T_a_b` maps coordinates in frame b to frame a.
template <class Scalar>
using Isometry3 = Eigen::Transform<Scalar, 3, Eigen::Isometry>;

/// True if `T` has finite coefficients and an orthonormal rotation part (see `isRotation`).
template <class Scalar>
[[nodiscard]] inline bool isRigid(const Isometry3<Scalar>& T) noexcept {
  return allFinite(T) && isRotation(T.linear());
}

/// The velocity twist transform V_a_b = [R, hat(t)·R; 0, R] of T_a_b = (R, t): for two frames rigidly
/// attached to one body, ξ_a = V_a_b · ξ_b (twists ordered (v, ω)).
///
/// This is the `V` of the paper's eq. (18), which maps the left camera's velocity to the right camera:
/// ξ_R = V_R_L · ξ_L with T_R_L the transform from left-camera to right-camera coordinates.
/// Composition: V_a_b · V_b_c = V_a_c; inverse: (V_a_b)⁻¹ = V_b_a.
/// @param T_a_b rigid transform
/// @param[out] V_a_b 6×6 twist transform; untouched unless `kOk`
/// @return `kNonFiniteInput`, or `kNotNormalized` if the rotation part is not orthonormal
/// @see [Paper] §3.2 eq. (18); [Chaumette06]
template <class Scalar>
[[nodiscard]] inline Status twistTransform(const Isometry3<Scalar>& T_a_b, Matrix6<Scalar>& V_a_b) noexcept {
  if (!allFinite(T_a_b)) return Status::kNonFiniteInput;
  if (!isRotation(T_a_b.linear())) return Status::kNotNormalized;
  const Matrix3<Scalar> R = T_a_b.linear();
  V_a_b.template topLeftCorner<3, 3>() = R;
  V_a_b.template topRightCorner<3, 3>().noalias() = hat(T_a_b.translation()) * R;  // eq. (18)
  V_a_b.template bottomLeftCorner<3, 3>().setZero();
  V_a_b.template bottomRightCorner<3, 3>() = R;
  return Status::kOk;
}

/// ξ_a = V_a_b · ξ_b without forming the 6×6 matrix: ω_a = R ω_b, v_a = R v_b + t × (R ω_b).
/// @param T_a_b rigid transform
/// @param xi_b twist in frame b (v, ω)
/// @param[out] xi_a the same motion as a twist in frame a; untouched unless `kOk`
template <class Scalar>
[[nodiscard]] inline Status transformTwist(const Isometry3<Scalar>& T_a_b, const Twist<Scalar>& xi_b,
                                           Twist<Scalar>& xi_a) noexcept {
  if (!allFinite(T_a_b, xi_b)) return Status::kNonFiniteInput;
  if (!isRotation(T_a_b.linear())) return Status::kNotNormalized;
  const Vector3<Scalar> w = T_a_b.linear() * xi_b.template tail<3>();
  xi_a.template head<3>() = T_a_b.linear() * xi_b.template head<3>() + T_a_b.translation().cross(w);
  xi_a.template tail<3>() = w;
  return Status::kOk;
}

/// w_a = V_a_b⁻ᵀ · w_b: the same wrench, expressed in frame a (force rotated, torque about a's origin):
/// f_a = R f_b, τ_a = R τ_b + t × (R f_b).
/// @param T_a_b rigid transform
/// @param w_b wrench in frame b (f, τ)
/// @param[out] w_a wrench in frame a; untouched unless `kOk`
template <class Scalar>
[[nodiscard]] inline Status transformWrench(const Isometry3<Scalar>& T_a_b, const Wrench<Scalar>& w_b,
                                            Wrench<Scalar>& w_a) noexcept {
  if (!allFinite(T_a_b, w_b)) return Status::kNonFiniteInput;
  if (!isRotation(T_a_b.linear())) return Status::kNotNormalized;
  const Vector3<Scalar> f = T_a_b.linear() * w_b.template head<3>();
  w_a.template tail<3>() = T_a_b.linear() * w_b.template tail<3>() + T_a_b.translation().cross(f);
  w_a.template head<3>() = f;
  return Status::kOk;
}

using Twistd = Twist<double>;          ///< `double` twist.
using Wrenchd = Wrench<double>;        ///< `double` wrench.
using Matrix6d = Matrix6<double>;      ///< `double` 6×6 matrix.
using Isometry3d = Isometry3<double>;  ///< `double` rigid transform.

}  // namespace fulcrum::core
