/// @file
/// `LinearMotion`: the paper's linear tasklet (eq. 3) — a straight line in translation and slerp in
/// rotation on one shared, time-scaled path parameter.
#pragma once

#include <cmath>
#include <limits>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "fulcrum/core/finite.hpp"
#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/rotation.hpp"
#include "fulcrum/trajectory/motion_sample.hpp"
#include "fulcrum/trajectory/time_scaling.hpp"

namespace fulcrum::trajectory {

/// Cartesian limits: translation and rotation, each with velocity, acceleration and jerk (jerk = +∞:
/// trapezoidal profiles).
template <class Scalar>
struct CartesianLimits {
  Scalar linear_velocity = Scalar(0.05);       ///< [m/s]
  Scalar linear_acceleration = Scalar(0.2);    ///< [m/s²]
  Scalar linear_jerk = Scalar(2.0);            ///< [m/s³]
  Scalar angular_velocity = Scalar(1.0);       ///< [rad/s]
  Scalar angular_acceleration = Scalar(4.0);   ///< [rad/s²]
  Scalar angular_jerk = Scalar(40.0);          ///< [rad/s³]
};

namespace detail {

/// Rotation along a fixed great circle: q(s) = cos(s·φ)·q0 + sin(s·φ)·q⊥, the slerp from q0 to the
/// closer of ±q1 (short path) with one sin/cos per evaluation.
template <class Scalar>
struct GreatCircle {
  Eigen::Matrix<Scalar, 4, 1> q0, q_perp;
  Scalar half_angle = 0;                      // φ: half the rotation angle [rad]
  Vector3<Scalar> omega = Vector3<Scalar>::Zero();  // world-frame rotation vector of q1·q0⁻¹ [rad]

  GreatCircle() = default;
  GreatCircle(const Quaternion<Scalar>& a, const Quaternion<Scalar>& b_in) {
    q0 = a.coeffs();
    Quaternion<Scalar> b = b_in;
    if (a.dot(b) < Scalar(0)) b.coeffs() = -b.coeffs();
    const Scalar d = q0.dot(b.coeffs());
    const Eigen::Matrix<Scalar, 4, 1> perp = b.coeffs() - d * q0;
    const Scalar n = perp.norm();
    half_angle = std::atan2(n, d);
    q_perp = n > Scalar(0) ? Eigen::Matrix<Scalar, 4, 1>(perp / n) : Eigen::Matrix<Scalar, 4, 1>::Zero();
    (void)core::logQuaternion(Quaternion<Scalar>(b * a.conjugate()).normalized(), omega);
  }

  [[nodiscard]] Quaternion<Scalar> at(Scalar s) const noexcept {
    Quaternion<Scalar> q;
    q.coeffs() = std::cos(s * half_angle) * q0 + std::sin(s * half_angle) * q_perp;
    return q;
  }
};

/// The path-parameter limits that respect both a translation of `length` and a rotation of `angle`.
template <class Scalar>
inline ProfileLimits<Scalar> parameterLimits(Scalar length, Scalar angle, const CartesianLimits<Scalar>& l) {
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  auto bound = [&](Scalar lin, Scalar ang) {
    Scalar b = inf;
    if (length > Scalar(0)) b = std::min(b, lin / length);
    if (angle > Scalar(0)) b = std::min(b, ang / angle);
    return b;
  };
  return {bound(l.linear_velocity, l.angular_velocity), bound(l.linear_acceleration, l.angular_acceleration),
          bound(l.linear_jerk, l.angular_jerk)};
}

template <class Scalar>
inline void checkLimits(const CartesianLimits<Scalar>& l) {
  const Scalar v[] = {l.linear_velocity, l.linear_acceleration, l.linear_jerk,
                      l.angular_velocity, l.angular_acceleration, l.angular_jerk};
  const char* names[] = {"linear_velocity", "linear_acceleration", "linear_jerk",
                         "angular_velocity", "angular_acceleration", "angular_jerk"};
  for (int i = 0; i < 6; ++i) {
    if (!(v[i] > Scalar(0)) || std::isnan(v[i])) {
      throw InvalidInput(std::string("CartesianLimits.") + names[i], "must be > 0");
    }
  }
}

template <class Scalar>
inline void checkPose(const Isometry3<Scalar>& T, const char* name) {
  if (!core::allFinite(T)) throw InvalidInput(name, "pose is not finite");
  if (!core::isRotation(T.linear())) throw InvalidInput(name, "rotation is not orthonormal");
}

}  // namespace detail

/// Straight line from T_a to T_b with the rotation by slerp, both on one path parameter s(t), so that
/// rotation and translation start and finish together ([Paper] §3.1 eq. (3)).
///
/// The profile of s is time-optimal for the translation and rotation limits together (whichever is
/// binding), or stretched to a given duration. Sampling is `noexcept` and allocation-free.
template <class Scalar>
class LinearMotion {
 public:
  using ScalarType = Scalar;  ///< scalar type

  /// The time-optimal motion.
  /// @throws InvalidInput for non-rigid or non-finite poses, a zero-length motion (same pose), or
  ///         non-positive limits
  LinearMotion(const Isometry3<Scalar>& T_a, const Isometry3<Scalar>& T_b, const CartesianLimits<Scalar>& limits)
      : LinearMotion(T_a, T_b, limits, Scalar(-1)) {}

  /// The motion stretched to `duration` [s] (≥ the time-optimal duration).
  /// @throws InvalidInput as above, or for a duration shorter than the time-optimal one
  LinearMotion(const Isometry3<Scalar>& T_a, const Isometry3<Scalar>& T_b, const CartesianLimits<Scalar>& limits,
               Scalar duration)
      : T_a_(T_a), T_b_(T_b), limits_(limits) {
    detail::checkPose(T_a, "LinearMotion T_a");
    detail::checkPose(T_b, "LinearMotion T_b");
    detail::checkLimits(limits);
    p0_ = T_a.translation();
    dp_ = T_b.translation() - p0_;
    rotation_ = detail::GreatCircle<Scalar>(Quaternion<Scalar>(T_a.linear()).normalized(),
                                            Quaternion<Scalar>(T_b.linear()).normalized());
    const Scalar length = dp_.norm(), angle = Scalar(2) * rotation_.half_angle;
    const Scalar tiny = Scalar(64) * std::numeric_limits<Scalar>::epsilon();
    if (length <= tiny && angle <= tiny) throw InvalidInput("LinearMotion", "zero-length motion (T_a equals T_b)");
    const ProfileLimits<Scalar> pl = detail::parameterLimits(length, angle, limits);
    profile_ = duration < Scalar(0) ? TimeScaling<Scalar>::timeOptimal(Scalar(1), pl)
                                    : TimeScaling<Scalar>::withDuration(Scalar(1), pl, duration);
  }

  /// The same motion stretched to a longer duration [s] (for `=` synchronisation).
  [[nodiscard]] LinearMotion withDuration(Scalar duration) const {
    return LinearMotion(T_a_, T_b_, limits_, duration);
  }

  /// Duration [s].
  [[nodiscard]] Scalar duration() const noexcept { return profile_.duration(); }

  /// The sample at local time t ∈ [0, duration()].
  /// @param t local time [s]
  /// @param[out] out pose, twist and acceleration (world frame); untouched unless `kOk`
  /// @return `kOutOfRange` outside [0, duration()], `kNonFiniteInput` for NaN t
  [[nodiscard]] Status sample(Scalar t, MotionSample<Scalar>& out) const noexcept {
    const Status st = detail::checkTime(t, duration());
    if (st != Status::kOk) return st;
    const ProfileState<Scalar> s = profile_.evaluate(t);
    atParameter(s, out);
    return Status::kOk;
  }

  /// The pose at path parameter s ∈ [0, 1] with the path parameter's rate and acceleration
  /// (used by the force-restricted and synchronized motions).
  void atParameter(const ProfileState<Scalar>& s, MotionSample<Scalar>& out) const noexcept {
    out.pose.linear() = rotation_.at(s.position).toRotationMatrix();
    out.pose.translation() = p0_ + s.position * dp_;  // eq. (3): on the chord
    out.pose.makeAffine();
    out.twist.template head<3>() = s.velocity * dp_;
    out.twist.template tail<3>() = s.velocity * rotation_.omega;
    out.acceleration.template head<3>() = s.acceleration * dp_;
    out.acceleration.template tail<3>() = s.acceleration * rotation_.omega;
    out.s = s.position;
  }

  /// The orientation at path parameter s ∈ [0, 1] (unit quaternion, short-path slerp).
  [[nodiscard]] Quaternion<Scalar> orientation(Scalar s) const noexcept { return rotation_.at(s); }

  /// Start pose T_a.
  [[nodiscard]] const Isometry3<Scalar>& startPose() const noexcept { return T_a_; }
  /// End pose T_b.
  [[nodiscard]] const Isometry3<Scalar>& endPose() const noexcept { return T_b_; }
  /// The profile of the path parameter (length 1).
  [[nodiscard]] const TimeScaling<Scalar>& profile() const noexcept { return profile_; }
  /// Translation length [m].
  [[nodiscard]] Scalar length() const noexcept { return dp_.norm(); }
  /// Rotation angle (short path) [rad].
  [[nodiscard]] Scalar angle() const noexcept { return Scalar(2) * rotation_.half_angle; }
  /// The limits it was built with.
  [[nodiscard]] const CartesianLimits<Scalar>& limits() const noexcept { return limits_; }

 private:
  Isometry3<Scalar> T_a_, T_b_;
  CartesianLimits<Scalar> limits_;
  Vector3<Scalar> p0_, dp_;
  detail::GreatCircle<Scalar> rotation_;
  TimeScaling<Scalar> profile_;
};

using LinearMotiond = LinearMotion<double>;            ///< `double` linear motion.
using CartesianLimitsd = CartesianLimits<double>;      ///< `double` Cartesian limits.

}  // namespace fulcrum::trajectory
