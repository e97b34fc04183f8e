/// @file
/// Rotations: short-path slerp, the SO(3) exponential and logarithm, axis-angle helpers, roll-pitch-yaw.
#pragma once

#include <cmath>
#include <limits>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "fulcrum/core/finite.hpp"
#include "fulcrum/core/status.hpp"

namespace fulcrum::core {

/// Unit quaternion (w, x, y, z), Eigen's storage (x, y, z, w).
template <class Scalar>
using Quaternion = Eigen::Quaternion<Scalar>;
/// 3×3 matrix.
template <class Scalar>
using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
/// 3-vector.
template <class Scalar>
using Vector3 = Eigen::Matrix<Scalar, 3, 1>;

/// Tolerances for "is this a unit quaternion / rotation matrix": sqrt(machine epsilon), i.e.
/// 1.5e-8 in double and 3.5e-4 in float, so that data that went through a float stage passes in double
/// only if it was renormalised.
template <class Scalar>
[[nodiscard]] inline Scalar unitTolerance() noexcept {
  return std::sqrt(std::numeric_limits<Scalar>::epsilon());
}

/// True if `q` has unit norm within `unitTolerance()`.
template <class Scalar>
[[nodiscard]] inline bool isUnit(const Quaternion<Scalar>& q) noexcept {
  using std::abs;
  return abs(q.squaredNorm() - Scalar(1)) <= Scalar(2) * unitTolerance<Scalar>();
}

/// True if `R` is orthonormal with determinant +1 within `unitTolerance()` (Frobenius norm of RᵀR − I).
template <class Derived>
[[nodiscard]] inline bool isRotation(const Eigen::MatrixBase<Derived>& R) noexcept {
  using Scalar = typename Derived::Scalar;
  static_assert(Derived::RowsAtCompileTime == 3 && Derived::ColsAtCompileTime == 3,
                "isRotation expects a 3x3 matrix");
  // RᵀR − I is symmetric: its three diagonal and three off-diagonal entries, squared Frobenius norm
  // against the squared tolerance; the determinant as the triple product c0·(c1 × c2). Coefficients
  // are read with coeff() (no bounds assertion: this runs in every loop-rate pose check).
  const auto m = [&R](int i, int j) { return R.derived().coeff(i, j); };
  const auto dot = [&m](int a, int b) { return m(0, a) * m(0, b) + m(1, a) * m(1, b) + m(2, a) * m(2, b); };
  const Scalar d0 = dot(0, 0) - Scalar(1), d1 = dot(1, 1) - Scalar(1), d2 = dot(2, 2) - Scalar(1);
  const Scalar o01 = dot(0, 1), o02 = dot(0, 2), o12 = dot(1, 2);
  const Scalar e2 = d0 * d0 + d1 * d1 + d2 * d2 + Scalar(2) * (o01 * o01 + o02 * o02 + o12 * o12);
  const Scalar tol = Scalar(4) * unitTolerance<Scalar>();
  const Scalar det = m(0, 0) * (m(1, 1) * m(2, 2) - m(2, 1) * m(1, 2)) + m(1, 0) * (m(2, 1) * m(0, 2) - m(0, 1) * m(2, 2)) +
                     m(2, 0) * (m(0, 1) * m(1, 2) - m(1, 1) * m(0, 2));
  return e2 <= tol * tol && det > Scalar(0);
}

/// The skew-symmetric (cross-product) matrix of `v`: hat(v)·w = v × w. Pure algebra, no checks.
template <class Derived>
[[nodiscard]] inline Matrix3<typename Derived::Scalar> hat(const Eigen::MatrixBase<Derived>& v) noexcept {
  using Scalar = typename Derived::Scalar;
  Matrix3<Scalar> S;
  S << Scalar(0), -v.z(), v.y(),  //
      v.z(), Scalar(0), -v.x(),   //
      -v.y(), v.x(), Scalar(0);
  return S;
}

/// The vector of the skew-symmetric part of `S`: vee(hat(v)) = v.
template <class Derived>
[[nodiscard]] inline Vector3<typename Derived::Scalar> vee(const Eigen::MatrixBase<Derived>& S) noexcept {
  using Scalar = typename Derived::Scalar;
  return Scalar(0.5) * Vector3<Scalar>(S(2, 1) - S(1, 2), S(0, 2) - S(2, 0), S(1, 0) - S(0, 1));
}

/// Spherical linear interpolation along the shorter arc [Shoemake85].
///
/// `out` = q0 · (q0⁻¹ q1')^t where q1' is q1 or −q1, whichever is closer to q0, so that t = 0 gives
/// q0 and t = 1 gives ±q1 (the same rotation). The arc angle is computed as 2·atan2(‖q0 − q1'‖,
/// ‖q0 + q1'‖), accurate for nearly equal and nearly opposite quaternions; the result is renormalised.
/// `t` may lie outside [0, 1] (extrapolation along the same great circle).
///
/// @param q0, q1 unit quaternions
/// @param t interpolation parameter [-]
/// @param[out] out the interpolated unit quaternion; untouched unless the status is `kOk`
/// @return `kNonFiniteInput` for NaN/Inf input, `kNotNormalized` if q0 or q1 is not unit
/// @see [Shoemake85]; the paper's eq. (3)–(5) use it for every tasklet's rotation.
template <class Scalar>
[[nodiscard]] inline Status slerp(const Quaternion<Scalar>& q0, const Quaternion<Scalar>& q1, Scalar t,
                                  Quaternion<Scalar>& out) noexcept {
  using std::atan2;
  using std::sin;
  if (!allFinite(q0, q1, t)) return Status::kNonFiniteInput;
  if (!isUnit(q0) || !isUnit(q1)) return Status::kNotNormalized;
  const Eigen::Matrix<Scalar, 4, 1> a = q0.coeffs();
  const Eigen::Matrix<Scalar, 4, 1> b = q0.dot(q1) < Scalar(0) ? Eigen::Matrix<Scalar, 4, 1>(-q1.coeffs())
                                                              : Eigen::Matrix<Scalar, 4, 1>(q1.coeffs());
  const Scalar half_angle = atan2((a - b).norm(), (a + b).norm());  // half of the arc angle in R^4
  const Scalar theta = Scalar(2) * half_angle;
  const Scalar s = sin(theta);
  Eigen::Matrix<Scalar, 4, 1> c;
  if (s < std::numeric_limits<Scalar>::epsilon()) {
    c = (Scalar(1) - t) * a + t * b;  // arcs this short are straight to machine precision
  } else {
    c = (sin((Scalar(1) - t) * theta) / s) * a + (sin(t * theta) / s) * b;
  }
  out.coeffs() = c / c.norm();
  return Status::kOk;
}

/// The rotation angle between two unit quaternions, in [0, π] [rad] (the shorter way round).
/// @param q0, q1 unit quaternions
/// @param[out] angle the angle [rad]; untouched unless `kOk`
/// @return `kNonFiniteInput` or `kNotNormalized`
template <class Scalar>
[[nodiscard]] inline Status angularDistance(const Quaternion<Scalar>& q0, const Quaternion<Scalar>& q1,
                                            Scalar& angle) noexcept {
  using std::atan2;
  if (!allFinite(q0, q1)) return Status::kNonFiniteInput;
  if (!isUnit(q0) || !isUnit(q1)) return Status::kNotNormalized;
  const Eigen::Matrix<Scalar, 4, 1> a = q0.coeffs();
  const Eigen::Matrix<Scalar, 4, 1> b = q0.dot(q1) < Scalar(0) ? Eigen::Matrix<Scalar, 4, 1>(-q1.coeffs())
                                                              : Eigen::Matrix<Scalar, 4, 1>(q1.coeffs());
  angle = Scalar(4) * atan2((a - b).norm(), (a + b).norm());  // twice the arc angle in R^4
  return Status::kOk;
}

/// The SO(3) exponential as a quaternion: the rotation by angle ‖ω‖ about ω/‖ω‖.
///
/// Exact near 0 (series of sin(θ/2)/θ below θ = 1e-4, error below θ⁶/10⁵).
/// @param omega rotation vector [rad], 3×1
/// @param[out] q the unit quaternion; untouched unless `kOk`
/// @return `kNonFiniteInput` for NaN/Inf
template <class Derived>
[[nodiscard]] inline Status expQuaternion(const Eigen::MatrixBase<Derived>& omega,
                                          Quaternion<typename Derived::Scalar>& q) noexcept {
  using Scalar = typename Derived::Scalar;
  using std::cos;
  using std::sin;
  static_assert(Derived::SizeAtCompileTime == 3, "expQuaternion expects a 3-vector");
  if (!allFinite(omega)) return Status::kNonFiniteInput;
  const Scalar theta2 = omega.squaredNorm();
  const Scalar theta = std::sqrt(theta2);
  Scalar w;
  Scalar k;  // sin(θ/2)/θ
  if (theta < Scalar(1e-4)) {
    w = Scalar(1) - theta2 / Scalar(8) + theta2 * theta2 / Scalar(384);
    k = Scalar(0.5) - theta2 / Scalar(48) + theta2 * theta2 / Scalar(3840);
  } else {
    w = cos(Scalar(0.5) * theta);
    k = sin(Scalar(0.5) * theta) / theta;
  }
  q.w() = w;
  q.vec() = k * omega;
  q.normalize();
  return Status::kOk;
}

/// The SO(3) exponential: R = exp(hat(ω)) (Rodrigues), computed through the unit quaternion.
/// @param omega rotation vector [rad], 3×1
/// @param[out] R 3×3 rotation matrix; untouched unless `kOk`
template <class Derived>
[[nodiscard]] inline Status expSO3(const Eigen::MatrixBase<Derived>& omega,
                                   Matrix3<typename Derived::Scalar>& R) noexcept {
  Quaternion<typename Derived::Scalar> q;
  const Status s = expQuaternion(omega, q);
  if (s == Status::kOk) R = q.toRotationMatrix();
  return s;
}

/// The SO(3) logarithm of a unit quaternion: the rotation vector ω with ‖ω‖ ∈ [0, π].
///
/// Uses θ = 2·atan2(‖v‖, |w|), which is well conditioned at both ends: near 0 (ω ≈ 2v/w) and near π
/// (w ≈ 0). At exactly π the sign of the axis is that of the quaternion's vector part.
/// @param q unit quaternion
/// @param[out] omega rotation vector [rad]; untouched unless `kOk`
/// @return `kNonFiniteInput`, or `kNotNormalized` when q is not unit
template <class Scalar>
[[nodiscard]] inline Status logQuaternion(const Quaternion<Scalar>& q, Vector3<Scalar>& omega) noexcept {
  using std::atan2;
  if (!allFinite(q)) return Status::kNonFiniteInput;
  if (!isUnit(q)) return Status::kNotNormalized;
  Quaternion<Scalar> p = q;
  p.normalize();
  if (p.w() < Scalar(0)) p.coeffs() = -p.coeffs();
  const Scalar n = p.vec().norm();
  if (n <= std::numeric_limits<Scalar>::min()) {
    omega.setZero();
    return Status::kOk;
  }
  omega = (Scalar(2) * atan2(n, p.w()) / n) * p.vec();
  return Status::kOk;
}

/// The SO(3) logarithm: ω with R = exp(hat(ω)), ‖ω‖ ∈ [0, π]; exact near 0 and near π (the quaternion
/// of R is extracted with Eigen's branch on the largest diagonal element, which stays accurate there).
/// @param R 3×3 rotation matrix
/// @param[out] omega rotation vector [rad]; untouched unless `kOk`
/// @return `kNonFiniteInput`, or `kNotNormalized` when R is not a rotation within `unitTolerance()`
template <class Derived>
[[nodiscard]] inline Status logSO3(const Eigen::MatrixBase<Derived>& R,
                                   Vector3<typename Derived::Scalar>& omega) noexcept {
  using Scalar = typename Derived::Scalar;
  if (!allFinite(R)) return Status::kNonFiniteInput;
  if (!isRotation(R)) return Status::kNotNormalized;
  const Quaternion<Scalar> q{Matrix3<Scalar>(R)};
  return logQuaternion(q.normalized(), omega);
}

/// Unit quaternion from an axis (any non-zero length, normalised here) and an angle [rad].
/// @return `kNonFiniteInput`, or `kInvalidArgument` for a zero axis
template <class Derived>
[[nodiscard]] inline Status fromAxisAngle(const Eigen::MatrixBase<Derived>& axis, typename Derived::Scalar angle,
                                          Quaternion<typename Derived::Scalar>& q) noexcept {
  using Scalar = typename Derived::Scalar;
  if (!allFinite(axis, angle)) return Status::kNonFiniteInput;
  const Scalar n = axis.norm();
  if (n <= std::numeric_limits<Scalar>::epsilon()) return Status::kInvalidArgument;
  return expQuaternion(Vector3<Scalar>((angle / n) * axis), q);
}

/// Axis (unit) and angle in [0, π] of a unit quaternion; for the identity the axis is +x.
/// @return `kNonFiniteInput` or `kNotNormalized`
template <class Scalar>
[[nodiscard]] inline Status toAxisAngle(const Quaternion<Scalar>& q, Vector3<Scalar>& axis, Scalar& angle) noexcept {
  Vector3<Scalar> omega;
  const Status s = logQuaternion(q, omega);
  if (s != Status::kOk) return s;
  angle = omega.norm();
  if (angle <= std::numeric_limits<Scalar>::min()) {
    axis = Vector3<Scalar>::UnitX();
  } else {
    axis = omega / angle;
  }
  return Status::kOk;
}

/// Rotation matrix of roll-pitch-yaw angles: R = Rz(yaw)·Ry(pitch)·Rx(roll) (fixed axes x, y, z; MELFA's
/// A, B, C and the `rpy_deg` of fulcrum's files). The one convention of the library; inverse of
/// `toRollPitchYaw`.
/// @param roll, pitch, yaw [rad]
template <class Scalar>
[[nodiscard]] inline Matrix3<Scalar> fromRollPitchYaw(Scalar roll, Scalar pitch, Scalar yaw) noexcept {
  return (Eigen::AngleAxis<Scalar>(yaw, Vector3<Scalar>::UnitZ()) *
          Eigen::AngleAxis<Scalar>(pitch, Vector3<Scalar>::UnitY()) *
          Eigen::AngleAxis<Scalar>(roll, Vector3<Scalar>::UnitX()))
      .toRotationMatrix();
}

/// Roll, pitch, yaw [rad] of a rotation matrix, R = Rz(yaw)·Ry(pitch)·Rx(roll): pitch in [−π/2, π/2]
/// (from atan2 and hypot, so it stays accurate near ±π/2 where asin loses half the digits), roll and yaw
/// in [−π, π]. Yaw is atan2(R₁₀, R₀₀), and roll is read from Rz(−yaw)·R, so that the three angles
/// rebuild R to rounding everywhere, next to the gimbal lock too; at pitch = ±π/2 exactly (where only
/// roll ∓ yaw is defined) yaw is 0. For a finite rotation matrix the result is finite.
/// @return (roll, pitch, yaw)
template <class Derived>
[[nodiscard]] inline Vector3<typename Derived::Scalar> toRollPitchYaw(const Eigen::MatrixBase<Derived>& R) noexcept {
  using std::atan2;
  using std::cos;
  using std::hypot;
  using std::sin;
  using Scalar = typename Derived::Scalar;
  const Scalar c = hypot(R(0, 0), R(1, 0));  // |cos(pitch)|
  const Scalar pitch = atan2(-R(2, 0), c);
  const Scalar yaw = c > std::numeric_limits<Scalar>::epsilon() ? atan2(R(1, 0), R(0, 0)) : Scalar(0);
  // Rz(−yaw)·R = Ry(pitch)·Rx(roll), whose second row is (0, cos roll, −sin roll).
  const Scalar cy = cos(yaw), sy = sin(yaw);
  const Scalar roll = atan2(sy * R(0, 2) - cy * R(1, 2), cy * R(1, 1) - sy * R(0, 1));
  return Vector3<Scalar>(roll, pitch, yaw);
}

using Quaterniond = Quaternion<double>;  ///< `double` unit quaternion.

}  // namespace fulcrum::core
