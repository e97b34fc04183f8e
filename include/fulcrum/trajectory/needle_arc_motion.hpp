/// @file
/// `NeedleArcMotion`: the paper's automated tissue piercing with a circular needle ([Paper] §3.2) —
/// the gripper turns the needle about its own centre so that the needle's point follows the needle's
/// arc into the tissue and out again, with a force watch that stops the motion.
#pragma once

#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "fulcrum/core/finite.hpp"
#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/sample.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/trajectory/force_restricted_motion.hpp"
#include "fulcrum/trajectory/motion_sample.hpp"
#include "fulcrum/trajectory/time_scaling.hpp"

namespace fulcrum::trajectory {

/// A circular suture needle held in the gripper.
///
/// Needle frame: origin at the circle's centre, z the circle's axis, the needle's point at radius·x;
/// the needle advances (its point moves along +y) when turned about +z, and its body lies at angles
/// [−arc_angle, 0].
template <class Scalar>
struct CircularNeedle {
  Scalar radius = Scalar(0.008);                     ///< [m] (> 0)
  Scalar arc_angle = Scalar(3) * Scalar(std::numbers::pi) / 4;   ///< angular length of the needle, 3/8 circle [rad]
  Isometry3<Scalar> T_tip_needle = Isometry3<Scalar>::Identity();  ///< needle frame in the tool-tip frame

  /// The needle's point in the tool-tip frame [m].
  [[nodiscard]] Vector3<Scalar> pointInTip() const noexcept { return T_tip_needle * Vector3<Scalar>(radius, 0, 0); }
};

/// Where the needle goes in: a surface point (the laser dot), the outward surface normal, and the
/// direction of the stitch along the surface.
template <class Scalar>
struct StitchSite {
  Vector3<Scalar> entry = Vector3<Scalar>::Zero();      ///< entry point on the tissue surface [m]
  Vector3<Scalar> normal = Vector3<Scalar>::UnitZ();    ///< outward surface normal (unit)
  Vector3<Scalar> direction = Vector3<Scalar>::UnitX();  ///< from entry to exit, tangent to the surface
  Scalar bite_depth = Scalar(0.004);                    ///< deepest point of the arc below the surface [m]
};

/// The tool-tip pose that puts a needle's point on `site.entry` with the needle's circle in the plane
/// spanned by the surface normal and the stitch direction, its centre above the surface so that the
/// arc reaches `bite_depth` below it and comes out at `entry + 2·√(r² − (r − depth)²)·direction`.
/// @param needle the needle and its grasp
/// @param site entry, normal, direction, bite depth (0 < depth < radius)
/// @return T_world_tip at the entry
/// @throws InvalidInput naming the field (non-finite, zero normal or direction, direction not tangent
///         within 1e-6, bite depth outside (0, radius))
template <class Scalar>
[[nodiscard]] inline Isometry3<Scalar> needleEntryPose(const CircularNeedle<Scalar>& needle, const StitchSite<Scalar>& site) {
  if (!core::allFinite(site.entry, site.normal, site.direction) || !core::allFinite(site.bite_depth)) {
    throw InvalidInput("StitchSite", "not finite");
  }
  if (!(needle.radius > 0) || !std::isfinite(needle.radius)) throw InvalidInput("CircularNeedle.radius", "must be > 0");
  if (!(site.normal.norm() > Scalar(0.5))) throw InvalidInput("StitchSite.normal", "must be a unit vector");
  if (!(site.direction.norm() > Scalar(0.5))) throw InvalidInput("StitchSite.direction", "must be a unit vector");
  const Vector3<Scalar> N = site.normal.normalized(), d = site.direction.normalized();
  if (std::abs(N.dot(d)) > Scalar(1e-6)) throw InvalidInput("StitchSite.direction", "must be tangent to the surface");
  if (!(site.bite_depth > 0) || !(site.bite_depth < needle.radius)) {
    throw InvalidInput("StitchSite.bite_depth", "must lie in (0, needle radius)");
  }
  const Scalar r = needle.radius, h = r - site.bite_depth;
  const Scalar half = std::sqrt(r * r - h * h);
  const Vector3<Scalar> C = site.entry + half * d + h * N;
  Isometry3<Scalar> T_world_needle = Isometry3<Scalar>::Identity();
  const Vector3<Scalar> x = (site.entry - C) / r, z = d.cross(N);  // turning about z drives the point into the tissue
  T_world_needle.linear() << x, z.cross(x), z;
  T_world_needle.translation() = C;
  return T_world_needle * needle.T_tip_needle.inverse();
}

/// A rotation of the tool tip about the needle's axis through the needle's centre, from the pose whose
/// needle point is on the tissue surface until the point has come out again, plus a margin: the
/// needle's point stays exactly on the needle's circle. Rest-to-rest profile on the angle.
///
/// `sample` is the nominal motion (the `Primitive` concept); `step`, once per control cycle with the
/// newest force sample, also watches the force (as `ForceRestrictedMotion`): above the threshold
/// (or on a NaN or stale sample) the rotation brakes with `braking_deceleration`/radius [rad/s²] to a
/// stop on the arc. Both are `noexcept` and allocation-free.
template <class Scalar>
class NeedleArcMotion {
 public:
  using ScalarType = Scalar;  ///< scalar type

  /// @param T_world_tip_entry tool-tip pose with the needle's point on the tissue surface
  /// @param needle the needle and its grasp
  /// @param surface_normal outward normal of the tissue surface at the entry (unit)
  /// @param limits angular velocity, acceleration (and jerk) of the turn [rad/s, rad/s², rad/s³]
  /// @param watch force threshold and braking (braking deceleration of the needle point [m/s²])
  /// @param exit_margin arc length the point travels beyond the exit [m] (≥ 0)
  /// @throws InvalidInput naming the item: a needle that would leave the tissue tangentially or go
  ///         outward, a turn longer than the needle (the gripper would enter the tissue), bad limits,
  ///         a bad force watch (as `ForceRestrictedMotion`)
  NeedleArcMotion(const Isometry3<Scalar>& T_world_tip_entry, const CircularNeedle<Scalar>& needle,
                  const Vector3<Scalar>& surface_normal, const ProfileLimits<Scalar>& limits,
                  const ForceWatch<Scalar>& watch, Scalar exit_margin = Scalar(0.002))
      : T0_(T_world_tip_entry), needle_(needle), watch_(watch), axis_watch_(detail::checkForceWatch(watch)) {
    if (!core::allFinite(T_world_tip_entry) || !core::allFinite(surface_normal)) {
      throw InvalidInput("NeedleArcMotion.T_world_tip_entry", "not finite");
    }
    if (!(needle.radius > 0) || !std::isfinite(needle.radius)) throw InvalidInput("CircularNeedle.radius", "must be > 0");
    if (!(surface_normal.norm() > Scalar(0.5))) throw InvalidInput("NeedleArcMotion.surface_normal", "must be a unit vector");
    if (!(exit_margin >= 0) || !std::isfinite(exit_margin)) throw InvalidInput("NeedleArcMotion.exit_margin", "must be >= 0");
    const Isometry3<Scalar> T_world_needle = T0_ * needle.T_tip_needle;
    centre_ = T_world_needle.translation();
    axis_ = T_world_needle.linear().col(2);
    entry_ = T_world_needle * Vector3<Scalar>(needle.radius, 0, 0);
    const Vector3<Scalar> N = surface_normal.normalized();
    // Point on the circle: C + r(cos φ u + sin φ w); back on the surface plane where
    // a(cos φ − 1) + b sin φ = 0, a = u·N, b = w·N, i.e. φ_exit = 2·atan2(b, a) (mod 2π).
    const Vector3<Scalar> u = (entry_ - centre_) / needle.radius, w = axis_.cross(u);
    const Scalar a = u.dot(N), b = w.dot(N);
    if (!(b < -Scalar(0.05))) {
      throw InvalidInput("NeedleArcMotion.surface_normal", "the needle's point must enter the tissue (not tangentially)");
    }
    Scalar phi_exit = Scalar(2) * std::atan2(b, a);
    if (phi_exit <= Scalar(0)) phi_exit += Scalar(2) * Scalar(std::numbers::pi);
    exit_angle_ = phi_exit;
    bite_depth_ = -needle.radius * (a * (std::cos(phi_exit / 2) - Scalar(1)) + b * std::sin(phi_exit / 2));
    exit_ = pointAt(phi_exit);
    total_angle_ = phi_exit + exit_margin / needle.radius;
    if (total_angle_ > needle.arc_angle) {
      throw InvalidInput("NeedleArcMotion", "the turn through the tissue is longer than the needle's arc");
    }
    profile_ = TimeScaling<Scalar>::timeOptimal(total_angle_, limits);
  }

  /// Nominal duration [s].
  [[nodiscard]] Scalar duration() const noexcept { return profile_.duration(); }

  /// The nominal sample at local time t (no force watch).
  /// @return `kOutOfRange` for t outside [0, duration()], `kNonFiniteInput` (out untouched)
  [[nodiscard]] Status sample(Scalar t, MotionSample<Scalar>& out) const noexcept {
    const Status s = detail::checkTime(t, duration());
    if (s != Status::kOk) return s;
    atAngle(profile_.evaluate(t), out);
    return Status::kOk;
  }

  /// One control cycle with the force watch.
  /// @param t local time [s], non-decreasing from call to call
  /// @param force newest force sample [N]
  /// @param[out] out the commanded sample
  /// @return `kOk` while turning; `kThresholdReached` once the watch has triggered (braking or at rest
  ///         on the arc); `kNonFiniteInput` for NaN t (out untouched)
  [[nodiscard]] Status step(Scalar t, const core::ForceSample<Scalar>& force, MotionSample<Scalar>& out) noexcept {
    if (!std::isfinite(t)) return Status::kNonFiniteInput;
    const Scalar tc = t < Scalar(0) ? Scalar(0) : (t > duration() ? duration() : t);
    if (!stopped_) {
      typename ForceEvent<Scalar>::Cause cause;
      (void)detail::forceMeasure(watch_, axis_watch_, t, force, cause);
      if (cause != ForceEvent<Scalar>::Cause::kNone) {
        stopped_ = true;
        const ProfileState<Scalar> p = profile_.evaluate(tc);
        stop_t_ = tc;
        stop_angle_ = p.position;
        stop_rate_ = p.velocity;
        brake_ = watch_.braking_deceleration / needle_.radius;
      }
    }
    if (!stopped_) {
      atAngle(profile_.evaluate(tc), out);
      return Status::kOk;
    }
    ProfileState<Scalar> p;
    const Scalar dt = t - stop_t_, t_rest = stop_rate_ / brake_;
    if (dt < t_rest) {
      p.position = stop_angle_ + stop_rate_ * dt - Scalar(0.5) * brake_ * dt * dt;
      p.velocity = stop_rate_ - brake_ * dt;
      p.acceleration = -brake_;
    } else {
      p.position = stop_angle_ + Scalar(0.5) * stop_rate_ * t_rest;
    }
    if (p.position > total_angle_) p.position = total_angle_;
    atAngle(p, out);
    return Status::kThresholdReached;
  }

  /// True once the force watch has triggered.
  [[nodiscard]] bool stopped() const noexcept { return stopped_; }
  /// Needle angle where the watch triggered [rad] (0 before).
  [[nodiscard]] Scalar stopAngle() const noexcept { return stop_angle_; }
  /// Back to the start (before a new execution).
  void reset() noexcept {
    stopped_ = false;
    stop_angle_ = stop_rate_ = stop_t_ = Scalar(0);
  }

  /// The needle's point at needle angle φ (0 = entry) [m].
  [[nodiscard]] Vector3<Scalar> pointAt(Scalar phi) const noexcept {
    const Vector3<Scalar> u = (entry_ - centre_) / needle_.radius, w = axis_.cross(u);
    return centre_ + needle_.radius * (std::cos(phi) * u + std::sin(phi) * w);
  }

  /// Tool-tip pose at the start (the needle's point at the entry).
  [[nodiscard]] const Isometry3<Scalar>& startPose() const noexcept { return T0_; }
  /// Tool-tip pose at the end of the nominal turn.
  [[nodiscard]] Isometry3<Scalar> endPose() const noexcept { return poseAt(total_angle_); }
  /// The needle's centre (the fixed point of the turn) [m].
  [[nodiscard]] const Vector3<Scalar>& centre() const noexcept { return centre_; }
  /// The turning axis (unit).
  [[nodiscard]] const Vector3<Scalar>& axis() const noexcept { return axis_; }
  /// Entry point [m].
  [[nodiscard]] const Vector3<Scalar>& entryPoint() const noexcept { return entry_; }
  /// Exit point, where the needle's point comes back through the surface plane [m].
  [[nodiscard]] const Vector3<Scalar>& exitPoint() const noexcept { return exit_; }
  /// Depth of the arc's deepest point below the surface plane [m].
  [[nodiscard]] Scalar biteDepth() const noexcept { return bite_depth_; }
  /// Needle angle at the exit [rad].
  [[nodiscard]] Scalar exitAngle() const noexcept { return exit_angle_; }
  /// Total turn, exit margin included [rad].
  [[nodiscard]] Scalar totalAngle() const noexcept { return total_angle_; }
  /// The needle.
  [[nodiscard]] const CircularNeedle<Scalar>& needle() const noexcept { return needle_; }

 private:
  [[nodiscard]] Isometry3<Scalar> poseAt(Scalar phi) const noexcept {
    const Matrix3<Scalar> R = Eigen::AngleAxis<Scalar>(phi, axis_).toRotationMatrix();
    Isometry3<Scalar> T = T0_;
    T.linear() = R * T0_.linear();
    T.translation() = centre_ + R * (T0_.translation() - centre_);
    return T;
  }

  void atAngle(const ProfileState<Scalar>& p, MotionSample<Scalar>& out) const noexcept {
    out.pose = poseAt(p.position);
    const Vector3<Scalar> r = out.pose.translation() - centre_;
    const Vector3<Scalar> w = p.velocity * axis_;
    out.twist.template head<3>() = w.cross(r);
    out.twist.template tail<3>() = w;
    out.acceleration.template head<3>() = p.acceleration * axis_.cross(r) + w.cross(w.cross(r));
    out.acceleration.template tail<3>() = p.acceleration * axis_;
    out.s = total_angle_ > Scalar(0) ? p.position / total_angle_ : Scalar(1);
  }

  Isometry3<Scalar> T0_;
  CircularNeedle<Scalar> needle_;
  ForceWatch<Scalar> watch_;
  Vector3<Scalar> axis_watch_;
  Vector3<Scalar> centre_, axis_, entry_, exit_;
  Scalar exit_angle_ = 0, bite_depth_ = 0, total_angle_ = 0;
  TimeScaling<Scalar> profile_;
  bool stopped_ = false;
  Scalar stop_t_ = 0, stop_angle_ = 0, stop_rate_ = 0, brake_ = 1;
};

using NeedleArcMotiond = NeedleArcMotion<double>;  ///< `double` needle arc motion.
using CircularNeedled = CircularNeedle<double>;    ///< `double` circular needle.
using StitchSited = StitchSite<double>;            ///< `double` stitch site.

}  // namespace fulcrum::trajectory
