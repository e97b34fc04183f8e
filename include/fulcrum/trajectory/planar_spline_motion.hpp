/// @file
/// `PlanarSplineMotion`: the paper's 2D tasklet (eq. 4) — a C² cubic spline through waypoints in a
/// plane, parameterised by arc length and time-scaled, with the rotation by slerp.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SVD>

#include "fulcrum/core/finite.hpp"
#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/trajectory/linear_motion.hpp"
#include "fulcrum/trajectory/motion_sample.hpp"
#include "fulcrum/trajectory/time_scaling.hpp"

namespace fulcrum::trajectory {

/// A plane: origin and two orthonormal in-plane axes (normal = x × y).
template <class Scalar>
struct Plane {
  Vector3<Scalar> origin = Vector3<Scalar>::Zero();  ///< a point of the plane [m]
  Vector3<Scalar> x = Vector3<Scalar>::UnitX();      ///< first in-plane axis (unit)
  Vector3<Scalar> y = Vector3<Scalar>::UnitY();      ///< second in-plane axis (unit, ⟂ x)
  /// The unit normal x × y.
  [[nodiscard]] Vector3<Scalar> normal() const noexcept { return x.cross(y); }
};

/// The total-least-squares plane of a point set (centroid and the two principal directions).
/// Collinear points give the plane through the line that contains `hint_normal`'s orthogonal
/// complement; fewer than 2 distinct points throw.
/// @throws InvalidInput if fewer than two points are given or they coincide
template <class Scalar>
[[nodiscard]] inline Plane<Scalar> fitPlane(const std::vector<Vector3<Scalar>>& points) {
  if (points.size() < 2) throw InvalidInput("fitPlane", "needs at least two points");
  Vector3<Scalar> c = Vector3<Scalar>::Zero();
  for (const auto& p : points) c += p;
  c /= Scalar(points.size());
  Matrix3<Scalar> S = Matrix3<Scalar>::Zero();
  for (const auto& p : points) S.noalias() += (p - c) * (p - c).transpose();
  const Eigen::JacobiSVD<Matrix3<Scalar>> svd(S, Eigen::ComputeFullU);
  const Scalar sv0 = svd.singularValues()(0);
  if (!(sv0 > Scalar(0))) throw InvalidInput("fitPlane", "all points coincide");
  Plane<Scalar> plane;
  plane.origin = c;
  plane.x = svd.matrixU().col(0);
  if (svd.singularValues()(1) <= std::numeric_limits<Scalar>::epsilon() * Scalar(64) * sv0) {
    plane.y = plane.x.unitOrthogonal();  // collinear: any plane through the line
  } else {
    plane.y = svd.matrixU().col(1);
  }
  plane.y = (plane.y - plane.y.dot(plane.x) * plane.x).normalized();
  return plane;
}

/// A C² natural cubic spline through waypoints that lie in a plane, embedded in 3D, traversed by arc
/// length with a rest-to-rest time-optimal (or given-duration) profile; the orientation goes from the
/// start to the end orientation by slerp on the arc-length fraction ([Paper] §3.1 eq. (4)).
///
/// Construction (allocates; may throw) fits or takes the plane, checks that every waypoint is in it
/// within `planarity_tolerance`, solves the spline (chord-length knots, natural end conditions), and
/// tabulates the arc length (32 Gauss-Legendre pieces per segment) for the inversion σ → u by cubic
/// Hermite interpolation. Sampling is `noexcept`, allocation-free and O(log n).
template <class Scalar>
class PlanarSplineMotion {
 public:
  using ScalarType = Scalar;  ///< scalar type
  static constexpr int kTablePerSegment = 32;  ///< arc-length table entries per spline segment

  /// Options of the construction.
  struct Options {
    Scalar planarity_tolerance = Scalar(1e-6);  ///< largest allowed waypoint distance from the plane [m]
    Scalar duration = Scalar(-1);               ///< > 0: stretch to this duration [s]; otherwise time-optimal
    const Plane<Scalar>* plane = nullptr;       ///< the plane to use; nullptr: fit it to the waypoints
  };

  /// @param waypoints ≥ 2 distinct consecutive points in a plane [m]; the first and last are the ends
  /// @param q_start, q_end end orientations (unit quaternions)
  /// @param limits translation limits apply to the arc length, rotation limits to the slerp angle
  /// @param options plane, tolerance, duration
  /// @throws InvalidInput naming the waypoint that is out of the plane or repeated, or the limits
  PlanarSplineMotion(const std::vector<Vector3<Scalar>>& waypoints, const Quaternion<Scalar>& q_start,
                     const Quaternion<Scalar>& q_end, const CartesianLimits<Scalar>& limits,
                     const Options& options)
      : waypoints_(waypoints), q_start_(q_start), q_end_(q_end), limits_(limits), options_(options) {
    build();
  }

  /// The time-optimal motion with the plane fitted to the waypoints.
  PlanarSplineMotion(const std::vector<Vector3<Scalar>>& waypoints, const Quaternion<Scalar>& q_start,
                     const Quaternion<Scalar>& q_end, const CartesianLimits<Scalar>& limits)
      : PlanarSplineMotion(waypoints, q_start, q_end, limits, Options()) {}


  /// The same path stretched to a longer duration [s].
  [[nodiscard]] PlanarSplineMotion withDuration(Scalar duration) const {
    Options o = options_;
    o.duration = duration;
    o.plane = &plane_;
    return PlanarSplineMotion(waypoints_, q_start_, q_end_, limits_, o);
  }

  /// Duration [s].
  [[nodiscard]] Scalar duration() const noexcept { return profile_.duration(); }

  /// The sample at local time t ∈ [0, duration()]: pose, twist and acceleration (world frame).
  /// @return `kOutOfRange` outside [0, duration()], `kNonFiniteInput` for NaN t; out untouched then
  [[nodiscard]] Status sample(Scalar t, MotionSample<Scalar>& out) const noexcept {
    const Status st = detail::checkTime(t, duration());
    if (st != Status::kOk) return st;
    const ProfileState<Scalar> a = profile_.evaluate(t);
    int seg = 0;
    Scalar tau = 0;
    locate(a.position, seg, tau);
    Eigen::Matrix<Scalar, 2, 1> c, d1, d2;
    curve(seg, tau, c, d1, d2);
    const Vector3<Scalar> p = embed(c);
    const Vector3<Scalar> t1 = plane_.x * d1.x() + plane_.y * d1.y();
    const Vector3<Scalar> t2 = plane_.x * d2.x() + plane_.y * d2.y();
    const Scalar n2 = t1.squaredNorm(), n = std::sqrt(n2);
    const Vector3<Scalar> T = t1 / n;                                  // unit tangent
    const Vector3<Scalar> dT = (t2 * n2 - t1 * t1.dot(t2)) / (n2 * n2);  // dT/dσ (curvature vector)
    const Scalar f = a.position / length_;
    out.pose.linear() = rotation_.at(f).toRotationMatrix();
    out.pose.translation() = p;
    out.pose.makeAffine();
    out.twist.template head<3>() = a.velocity * T;
    out.twist.template tail<3>() = (a.velocity / length_) * rotation_.omega;
    out.acceleration.template head<3>() = a.acceleration * T + a.velocity * a.velocity * dT;
    out.acceleration.template tail<3>() = (a.acceleration / length_) * rotation_.omega;
    out.s = f;
    return Status::kOk;
  }

  /// Position only at local time t (the cheap path for a position loop).
  [[nodiscard]] Status samplePosition(Scalar t, Vector3<Scalar>& p) const noexcept {
    const Status st = detail::checkTime(t, duration());
    if (st != Status::kOk) return st;
    p = positionAtArcLength(profile_.evaluate(t).position);
    return Status::kOk;
  }

  /// The point at arc length σ ∈ [0, length()] [m].
  [[nodiscard]] Vector3<Scalar> positionAtArcLength(Scalar sigma) const noexcept {
    int seg = 0;
    Scalar tau = 0;
    locate(sigma, seg, tau);
    Eigen::Matrix<Scalar, 2, 1> c, d1, d2;
    curve(seg, tau, c, d1, d2);
    return embed(c);
  }

  /// Arc length from the start to waypoint i [m] (exact knots of the table).
  [[nodiscard]] Scalar waypointArcLength(std::size_t i) const noexcept {
    return sigma_[std::min(i, knots_.size() - 1) * kTablePerSegment];
  }

  /// In-plane position and first and second derivatives with respect to the chord parameter on
  /// segment `segment` at offset `tau` ∈ [0, h_segment] (for checking continuity at knots).
  void curve(int segment, Scalar tau, Eigen::Matrix<Scalar, 2, 1>& c, Eigen::Matrix<Scalar, 2, 1>& d1,
             Eigen::Matrix<Scalar, 2, 1>& d2) const noexcept {
    const Eigen::Matrix<Scalar, 2, 4>& k = coeffs_[static_cast<std::size_t>(segment)];
    c = k.col(0) + tau * (k.col(1) + tau * (k.col(2) + tau * k.col(3)));
    d1 = k.col(1) + tau * (Scalar(2) * k.col(2) + Scalar(3) * tau * k.col(3));
    d2 = Scalar(2) * k.col(2) + Scalar(6) * tau * k.col(3);
  }

  /// Number of spline segments (waypoints − 1).
  [[nodiscard]] int segments() const noexcept { return static_cast<int>(coeffs_.size()); }
  /// Chord-parameter length of a segment.
  [[nodiscard]] Scalar segmentLength(int segment) const noexcept {
    return knots_[static_cast<std::size_t>(segment) + 1] - knots_[static_cast<std::size_t>(segment)];
  }
  /// Total arc length [m].
  [[nodiscard]] Scalar length() const noexcept { return length_; }
  /// The plane of the path.
  [[nodiscard]] const Plane<Scalar>& plane() const noexcept { return plane_; }
  /// Start pose.
  [[nodiscard]] Isometry3<Scalar> startPose() const noexcept { return pose(waypoints_.front(), q_start_); }
  /// End pose.
  [[nodiscard]] Isometry3<Scalar> endPose() const noexcept { return pose(waypoints_.back(), q_end_); }
  /// The profile of the arc length.
  [[nodiscard]] const TimeScaling<Scalar>& profile() const noexcept { return profile_; }

 private:
  static Isometry3<Scalar> pose(const Vector3<Scalar>& p, const Quaternion<Scalar>& q) noexcept {
    Isometry3<Scalar> T = Isometry3<Scalar>::Identity();
    T.linear() = q.normalized().toRotationMatrix();
    T.translation() = p;
    return T;
  }

  Vector3<Scalar> embed(const Eigen::Matrix<Scalar, 2, 1>& c) const noexcept {
    return plane_.origin + plane_.x * c.x() + plane_.y * c.y();
  }

  // σ → (segment, offset) through the arc-length table and cubic Hermite interpolation of u(σ).
  void locate(Scalar sigma, int& seg, Scalar& tau) const noexcept {
    sigma = std::clamp(sigma, Scalar(0), length_);
    const auto it = std::upper_bound(sigma_.begin(), sigma_.end(), sigma);
    std::size_t k = it == sigma_.begin() ? 0 : static_cast<std::size_t>(it - sigma_.begin()) - 1;
    if (k + 1 >= sigma_.size()) k = sigma_.size() - 2;
    const Scalar ds = sigma_[k + 1] - sigma_[k];
    const Scalar x = ds > Scalar(0) ? (sigma - sigma_[k]) / ds : Scalar(0);
    const Scalar x2 = x * x, x3 = x2 * x;
    const Scalar u = (Scalar(2) * x3 - Scalar(3) * x2 + Scalar(1)) * u_[k] + (x3 - Scalar(2) * x2 + x) * ds * dudsigma_[k] +
                     (Scalar(-2) * x3 + Scalar(3) * x2) * u_[k + 1] + (x3 - x2) * ds * dudsigma_[k + 1];
    seg = static_cast<int>(std::min(k / kTablePerSegment, coeffs_.size() - 1));
    tau = std::clamp(u - knots_[static_cast<std::size_t>(seg)], Scalar(0), segmentLength(seg));
  }

  void build() {
    const std::size_t n = waypoints_.size();
    if (n < 2) throw InvalidInput("PlanarSplineMotion", "needs at least two waypoints");
    for (std::size_t i = 0; i < n; ++i) {
      if (!core::allFinite(waypoints_[i])) throw InvalidInput("PlanarSplineMotion waypoint " + std::to_string(i), "not finite");
    }
    if (!core::allFinite(q_start_, q_end_) || !core::isUnit(q_start_) || !core::isUnit(q_end_)) {
      throw InvalidInput("PlanarSplineMotion orientation", "end orientations must be finite unit quaternions");
    }
    detail::checkLimits(limits_);
    plane_ = options_.plane != nullptr ? *options_.plane : fitPlane(waypoints_);
    options_.plane = nullptr;  // the pointer is only valid during construction
    const Vector3<Scalar> normal = plane_.normal();
    std::vector<Eigen::Matrix<Scalar, 2, 1>> xy(n);
    for (std::size_t i = 0; i < n; ++i) {
      const Vector3<Scalar> d = waypoints_[i] - plane_.origin;
      const Scalar off = std::abs(normal.dot(d));
      if (off > options_.planarity_tolerance) {
        throw InvalidInput("PlanarSplineMotion waypoint " + std::to_string(i),
                           std::to_string(double(off)) + " m out of the plane (tolerance " +
                               std::to_string(double(options_.planarity_tolerance)) + " m)");
      }
      xy[i] << plane_.x.dot(d), plane_.y.dot(d);
    }
    // Chord-length knots.
    knots_.assign(n, Scalar(0));
    for (std::size_t i = 1; i < n; ++i) {
      const Scalar h = (xy[i] - xy[i - 1]).norm();
      if (!(h > Scalar(0))) {
        throw InvalidInput("PlanarSplineMotion waypoint " + std::to_string(i), "repeats the previous waypoint");
      }
      knots_[i] = knots_[i - 1] + h;
    }
    // Natural cubic spline: second derivatives M from the tridiagonal system (Thomas algorithm).
    std::vector<Eigen::Matrix<Scalar, 2, 1>> M(n, Eigen::Matrix<Scalar, 2, 1>::Zero());
    if (n > 2) {
      const std::size_t m = n - 2;
      std::vector<Scalar> diag(m), upper(m);
      std::vector<Eigen::Matrix<Scalar, 2, 1>> rhs(m);
      for (std::size_t r = 0; r < m; ++r) {
        const std::size_t i = r + 1;
        const Scalar h0 = knots_[i] - knots_[i - 1], h1 = knots_[i + 1] - knots_[i];
        diag[r] = Scalar(2) * (h0 + h1);
        upper[r] = h1;
        rhs[r] = Scalar(6) * ((xy[i + 1] - xy[i]) / h1 - (xy[i] - xy[i - 1]) / h0);
        if (r > 0) {  // eliminate the sub-diagonal h0
          const Scalar w = h0 / diag[r - 1];
          diag[r] -= w * upper[r - 1];
          rhs[r] -= w * rhs[r - 1];
        }
      }
      for (std::size_t r = m; r-- > 0;) {
        Eigen::Matrix<Scalar, 2, 1> b = rhs[r];
        if (r + 1 < m) b -= upper[r] * M[r + 2];
        M[r + 1] = b / diag[r];
      }
    }
    coeffs_.resize(n - 1);
    for (std::size_t i = 0; i + 1 < n; ++i) {
      const Scalar h = knots_[i + 1] - knots_[i];
      auto& k = coeffs_[i];
      k.col(0) = xy[i];
      k.col(1) = (xy[i + 1] - xy[i]) / h - h * (Scalar(2) * M[i] + M[i + 1]) / Scalar(6);
      k.col(2) = M[i] / Scalar(2);
      k.col(3) = (M[i + 1] - M[i]) / (Scalar(6) * h);
    }
    // Arc-length table: 5-point Gauss–Legendre on each piece.
    static constexpr double kGx[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                                      0.9061798459386640};
    static constexpr double kGw[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                                      0.4786286704993665, 0.2369268850561891};
    const std::size_t entries = (n - 1) * kTablePerSegment + 1;
    sigma_.assign(entries, Scalar(0));
    u_.assign(entries, Scalar(0));
    dudsigma_.assign(entries, Scalar(0));
    auto speed = [&](std::size_t seg, Scalar tau) {
      Eigen::Matrix<Scalar, 2, 1> c, d1, d2;
      curve(static_cast<int>(seg), tau, c, d1, d2);
      return d1.norm();
    };
    Scalar sigma = 0;
    for (std::size_t seg = 0; seg + 1 < n; ++seg) {
      const Scalar h = knots_[seg + 1] - knots_[seg];
      for (int j = 0; j < kTablePerSegment; ++j) {
        const std::size_t e = seg * kTablePerSegment + static_cast<std::size_t>(j);
        const Scalar a = h * Scalar(j) / kTablePerSegment, b = h * Scalar(j + 1) / kTablePerSegment;
        const Scalar v = speed(seg, a);
        if (!(v > Scalar(1e-9))) throw InvalidInput("PlanarSplineMotion segment " + std::to_string(seg), "has a cusp");
        sigma_[e] = sigma;
        u_[e] = knots_[seg] + a;
        dudsigma_[e] = Scalar(1) / v;
        Scalar piece = 0;
        for (int g = 0; g < 5; ++g) {
          piece += Scalar(kGw[g]) * speed(seg, Scalar(0.5) * (a + b) + Scalar(0.5) * (b - a) * Scalar(kGx[g]));
        }
        sigma += Scalar(0.5) * (b - a) * piece;
      }
    }
    sigma_.back() = sigma;
    u_.back() = knots_.back();
    dudsigma_.back() = Scalar(1) / speed(n - 2, knots_[n - 1] - knots_[n - 2]);
    length_ = sigma;
    rotation_ = detail::GreatCircle<Scalar>(q_start_.normalized(), q_end_.normalized());
    const Scalar angle = Scalar(2) * rotation_.half_angle;
    // The arc length carries the translation limits; the rotation's (angle per arc length) bounds it too.
    ProfileLimits<Scalar> pl = detail::parameterLimits(Scalar(1), angle / length_, limits_);
    profile_ = options_.duration > Scalar(0) ? TimeScaling<Scalar>::withDuration(length_, pl, options_.duration)
                                             : TimeScaling<Scalar>::timeOptimal(length_, pl);
  }

  std::vector<Vector3<Scalar>> waypoints_;
  Quaternion<Scalar> q_start_, q_end_;
  CartesianLimits<Scalar> limits_;
  Options options_;
  Plane<Scalar> plane_;
  std::vector<Scalar> knots_;
  std::vector<Eigen::Matrix<Scalar, 2, 4>> coeffs_;
  std::vector<Scalar> sigma_, u_, dudsigma_;
  Scalar length_ = 0;
  detail::GreatCircle<Scalar> rotation_;
  TimeScaling<Scalar> profile_;
};

using PlanarSplineMotiond = PlanarSplineMotion<double>;  ///< `double` planar spline motion.

}  // namespace fulcrum::trajectory
