/// @file
/// `SynchronizedMotion`: the paper's synchronized tasklet (eq. 6) — a primitive that follows a leader
/// through an affine bijection, sharing its timing exactly.
#pragma once

#include <cmath>

#include <Eigen/Core>
#include <Eigen/SVD>

#include "fulcrum/core/finite.hpp"
#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/trajectory/motion_sample.hpp"

namespace fulcrum::trajectory {

/// An affine bijection x ↦ A·x + t of space (eq. 8's 4×4 matrix, last row [0 0 0 1]); a similarity
/// (A = scale·R) is the case the paper's eq. (9)–(12) fit.
template <class Scalar>
struct AffineMap {
  Matrix3<Scalar> A = Matrix3<Scalar>::Identity();   ///< linear part
  Vector3<Scalar> t = Vector3<Scalar>::Zero();       ///< translation [m]

  /// The similarity scale·R, t.
  [[nodiscard]] static AffineMap similarity(Scalar scale, const Matrix3<Scalar>& R, const Vector3<Scalar>& t) {
    return {scale * R, t};
  }
  /// From the 4×4 homogeneous matrix of eq. (8).
  [[nodiscard]] static AffineMap fromMatrix(const Eigen::Matrix<Scalar, 4, 4>& M) {
    return {M.template topLeftCorner<3, 3>(), M.template topRightCorner<3, 1>()};
  }
  /// Maps a point.
  [[nodiscard]] Vector3<Scalar> operator()(const Vector3<Scalar>& p) const noexcept { return A * p + t; }
};

/// Follows `Leader` through an affine map: position A·p + t, orientation R_A·R_leader with R_A the
/// rotation of A's polar decomposition (A itself for a similarity, up to its scale), linear velocity
/// and acceleration A·v and A·a, angular ones R_A·ω and R_A·α. Same duration and timing as the leader
/// by construction ([Paper] §3.1 eq. (6)): re-timing the leader re-times the follower.
///
/// @tparam Leader a `Primitive` that is not itself synchronized (eq. 6 forbids chains)
template <Primitive Leader>
class SynchronizedMotion {
 public:
  using Scalar = typename Leader::ScalarType;  ///< scalar type
  using ScalarType = Scalar;                   ///< scalar type (for the `Primitive` concept)

  /// @param leader the primitive to follow (copied)
  /// @param map the affine bijection
  /// @throws InvalidInput if the map is not finite or not invertible, or mirrors (det A ≤ 0)
  SynchronizedMotion(const Leader& leader, const AffineMap<Scalar>& map) : leader_(leader), map_(map) {
    if (!core::allFinite(map.A, map.t)) throw InvalidInput("SynchronizedMotion map", "not finite");
    const Eigen::JacobiSVD<Matrix3<Scalar>> svd(map.A, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Scalar smax = svd.singularValues()(0), smin = svd.singularValues()(2);
    if (!(smin > smax * Scalar(1e-9))) throw InvalidInput("SynchronizedMotion map", "not invertible");
    if (!(map.A.determinant() > Scalar(0))) {
      throw InvalidInput("SynchronizedMotion map", "mirrors space (det <= 0): orientations cannot follow");
    }
    R_ = svd.matrixU() * svd.matrixV().transpose();
  }

  /// The leader's duration [s].
  [[nodiscard]] Scalar duration() const noexcept { return leader_.duration(); }

  /// The leader's sample at t, mapped.
  /// @return the leader's status; out untouched unless `kOk`
  [[nodiscard]] Status sample(Scalar t, MotionSample<Scalar>& out) const noexcept {
    const Status s = leader_.sample(t, out);
    if (s != Status::kOk) return s;
    mapInPlace(out);
    return Status::kOk;
  }

  /// Maps one leader sample into `out`.
  void mapSample(const MotionSample<Scalar>& l, MotionSample<Scalar>& out) const noexcept {
    out = l;
    mapInPlace(out);
  }

  /// A follower of the leader re-timed to `duration` (requires `Leader::withDuration`).
  [[nodiscard]] SynchronizedMotion withDuration(Scalar duration) const {
    return SynchronizedMotion(leader_.withDuration(duration), map_);
  }

  /// Start pose (the leader's, mapped).
  [[nodiscard]] Isometry3<Scalar> startPose() const { return mapPose(leader_.startPose()); }
  /// End pose (the leader's, mapped).
  [[nodiscard]] Isometry3<Scalar> endPose() const { return mapPose(leader_.endPose()); }
  /// The leader.
  [[nodiscard]] const Leader& leader() const noexcept { return leader_; }
  /// The map.
  [[nodiscard]] const AffineMap<Scalar>& map() const noexcept { return map_; }

 private:
  void mapInPlace(MotionSample<Scalar>& m) const noexcept {
    const Matrix3<Scalar> R = R_ * m.pose.linear();
    m.pose.linear() = R;
    const Vector3<Scalar> p = m.pose.translation();
    m.pose.translation() = map_.A * p + map_.t;
    const Vector3<Scalar> v = m.twist.template head<3>(), w = m.twist.template tail<3>();
    m.twist.template head<3>() = map_.A * v;
    m.twist.template tail<3>() = R_ * w;
    const Vector3<Scalar> a = m.acceleration.template head<3>(), al = m.acceleration.template tail<3>();
    m.acceleration.template head<3>() = map_.A * a;
    m.acceleration.template tail<3>() = R_ * al;
  }

  Isometry3<Scalar> mapPose(const Isometry3<Scalar>& T) const {
    Isometry3<Scalar> M = Isometry3<Scalar>::Identity();
    M.linear() = R_ * T.linear();
    M.translation() = map_(T.translation());
    return M;
  }

  Leader leader_;
  AffineMap<Scalar> map_;
  Matrix3<Scalar> R_;
};

}  // namespace fulcrum::trajectory
