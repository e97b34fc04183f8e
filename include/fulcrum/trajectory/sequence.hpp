/// @file
/// `Sequence`: primitives and dwells joined into one continuous per-arm trajectory.
#pragma once

#include <algorithm>
#include <string>
#include <variant>
#include <vector>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/trajectory/linear_motion.hpp"
#include "fulcrum/trajectory/motion_sample.hpp"
#include "fulcrum/trajectory/planar_spline_motion.hpp"
#include "fulcrum/trajectory/synchronized_motion.hpp"

namespace fulcrum::trajectory {

/// Holding a pose for a while (waiting at a synchronisation point).
template <class Scalar>
class Dwell {
 public:
  using ScalarType = Scalar;  ///< scalar type
  /// @throws InvalidInput for a negative or non-finite duration or a non-rigid pose
  Dwell(const Isometry3<Scalar>& pose, Scalar duration) : pose_(pose), duration_(duration) {
    detail::checkPose(pose, "Dwell pose");
    if (!(duration >= 0) || !std::isfinite(duration)) throw InvalidInput("Dwell duration", "must be finite and >= 0");
  }
  /// Duration [s].
  [[nodiscard]] Scalar duration() const noexcept { return duration_; }
  /// The held pose, zero twist.
  [[nodiscard]] Status sample(Scalar t, MotionSample<Scalar>& out) const noexcept {
    const Status s = detail::checkTime(t, duration_);
    if (s != Status::kOk) return s;
    out.pose = pose_;
    out.twist.setZero();
    out.acceleration.setZero();
    out.s = duration_ > Scalar(0) ? t / duration_ : Scalar(1);
    return Status::kOk;
  }
  /// A dwell of another duration.
  [[nodiscard]] Dwell withDuration(Scalar duration) const { return Dwell(pose_, duration); }
  /// The held pose.
  [[nodiscard]] const Isometry3<Scalar>& startPose() const noexcept { return pose_; }
  /// The held pose.
  [[nodiscard]] const Isometry3<Scalar>& endPose() const noexcept { return pose_; }

 private:
  Isometry3<Scalar> pose_;
  Scalar duration_;
};

/// Any primitive a sequence can hold.
template <class Scalar>
using AnyPrimitive = std::variant<LinearMotion<Scalar>, PlanarSplineMotion<Scalar>, Dwell<Scalar>,
                                  SynchronizedMotion<LinearMotion<Scalar>>,
                                  SynchronizedMotion<PlanarSplineMotion<Scalar>>>;

/// Primitives played one after another on one arm. Every primitive is rest-to-rest, so joins are
/// velocity-continuous (zero velocity); construction checks that each starts where the previous one
/// ended (position and orientation within `tolerance`) and throws naming the join otherwise.
/// Sampling is `noexcept`, allocation-free, O(log n).
template <class Scalar>
class Sequence {
 public:
  using ScalarType = Scalar;  ///< scalar type

  /// @param items the primitives, in order (≥ 1)
  /// @param tolerance allowed position [m] and orientation [rad] gap at a join
  /// @throws InvalidInput for an empty list or a gap at join i
  explicit Sequence(std::vector<AnyPrimitive<Scalar>> items, Scalar tolerance = Scalar(1e-9))
      : items_(std::move(items)) {
    if (items_.empty()) throw InvalidInput("Sequence", "needs at least one primitive");
    starts_.resize(items_.size() + 1);
    starts_[0] = 0;
    for (std::size_t i = 0; i < items_.size(); ++i) {
      starts_[i + 1] = starts_[i] + std::visit([](const auto& p) { return p.duration(); }, items_[i]);
      if (i == 0) continue;
      const Isometry3<Scalar> a = std::visit([](const auto& p) { return Isometry3<Scalar>(p.endPose()); }, items_[i - 1]);
      const Isometry3<Scalar> b = std::visit([](const auto& p) { return Isometry3<Scalar>(p.startPose()); }, items_[i]);
      const Scalar dp = (a.translation() - b.translation()).norm();
      const Scalar dr = Eigen::AngleAxis<Scalar>(Matrix3<Scalar>(a.linear().transpose() * b.linear())).angle();
      if (dp > tolerance || std::abs(dr) > tolerance) {
        throw InvalidInput("Sequence join " + std::to_string(i),
                           "primitive " + std::to_string(i) + " does not start where primitive " +
                               std::to_string(i - 1) + " ends (" + std::to_string(double(dp)) + " m, " +
                               std::to_string(double(dr)) + " rad)");
      }
    }
  }

  /// Total duration [s].
  [[nodiscard]] Scalar duration() const noexcept { return starts_.back(); }
  /// Start time of item i [s].
  [[nodiscard]] Scalar startTime(std::size_t i) const noexcept { return starts_[std::min(i, items_.size())]; }
  /// Number of items.
  [[nodiscard]] std::size_t size() const noexcept { return items_.size(); }
  /// Item i.
  [[nodiscard]] const AnyPrimitive<Scalar>& item(std::size_t i) const noexcept { return items_[i]; }

  /// The sample at time t ∈ [0, duration()] of the whole sequence.
  /// @param t time from the start of the sequence [s]
  /// @param[out] out the sample; untouched unless `kOk`
  /// @param[out] index the item that produced it (may be nullptr)
  [[nodiscard]] Status sample(Scalar t, MotionSample<Scalar>& out, std::size_t* index = nullptr) const noexcept {
    const Status s = detail::checkTime(t, duration());
    if (s != Status::kOk) return s;
    const auto it = std::upper_bound(starts_.begin() + 1, starts_.end() - 1, t);
    const std::size_t i = static_cast<std::size_t>(it - starts_.begin()) - 1;
    const Scalar local = std::clamp(t - starts_[i], Scalar(0), starts_[i + 1] - starts_[i]);
    if (index != nullptr) *index = i;
    return std::visit([&](const auto& p) noexcept { return p.sample(local, out); }, items_[i]);
  }

  /// Start pose of the first item.
  [[nodiscard]] Isometry3<Scalar> startPose() const {
    return std::visit([](const auto& p) { return Isometry3<Scalar>(p.startPose()); }, items_.front());
  }
  /// End pose of the last item.
  [[nodiscard]] Isometry3<Scalar> endPose() const {
    return std::visit([](const auto& p) { return Isometry3<Scalar>(p.endPose()); }, items_.back());
  }

 private:
  std::vector<AnyPrimitive<Scalar>> items_;
  std::vector<Scalar> starts_;
};

}  // namespace fulcrum::trajectory
