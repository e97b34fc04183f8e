/// @file
/// `ForceRestrictedMotion`: the paper's force-restricted tasklet (eq. 5) — a linear motion that stops
/// before its goal when a force threshold is exceeded, then finishes its rotation in place.
#pragma once

#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "fulcrum/core/finite.hpp"
#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/sample.hpp"
#include "fulcrum/trajectory/linear_motion.hpp"

namespace fulcrum::trajectory {

/// What the force watch looks at and how the motion stops.
template <class Scalar>
struct ForceWatch {
  Scalar threshold = Scalar(1.0);  ///< stop when the measure exceeds this [N]
  /// Measure: ‖f‖ when zero, else the component f·axis/‖axis‖ along this axis (e.g. the approach
  /// direction, so that sideways contact does not stop the motion).
  Vector3<Scalar> axis = Vector3<Scalar>::Zero();
  Scalar braking_deceleration = Scalar(0.5);  ///< constant deceleration of the stop [m/s²]
  /// Hysteresis [N]: with `resume` set, a motion that has come to rest resumes towards the goal (a
  /// new rest-to-rest line from where it is) once the measure falls below threshold − hysteresis.
  /// Without `resume` (the paper's semantics) a stop is final.
  Scalar hysteresis = Scalar(0.2);
  bool resume = false;       ///< resume after the force falls (see `hysteresis`)
  int max_force_age = 5;     ///< a force sample older than this many cycles stops the motion
  Scalar cycle = Scalar(1e-3);  ///< the control cycle, for the age check [s]
};

/// Why and where the motion stopped.
template <class Scalar>
struct ForceEvent {
  /// What stopped the motion.
  enum class Cause {
    kNone,       ///< not stopped
    kThreshold,  ///< the force measure exceeded the threshold
    kNonFinite,  ///< a force sample held NaN or infinity
    kStale,      ///< the newest force sample was older than `max_force_age` cycles
  };
  Cause cause = Cause::kNone;     ///< what triggered
  Scalar t = 0;                   ///< local time of the trigger [s]
  Scalar s = 0;                   ///< path parameter at the trigger
  Vector3<Scalar> position = Vector3<Scalar>::Zero();  ///< tool position at the trigger [m]
  Scalar measure = 0;             ///< force measure at the trigger [N] (0 for NaN / stale)
  Scalar excess = 0;              ///< measure − threshold at the trigger [N]
  Scalar s_stop = 0;              ///< path parameter where the translation came to rest
  Vector3<Scalar> max_force = Vector3<Scalar>::Zero();  ///< largest force seen (by measure) [N]
  /// True when the motion was stopped by the watch.
  [[nodiscard]] bool triggered() const noexcept { return cause != Cause::kNone; }
};

namespace detail {

/// Checks a force watch at setup time and returns its measuring axis, normalised (zero: ‖f‖).
/// @throws InvalidInput naming the field (non-positive threshold, deceleration or cycle, negative
///         hysteresis or age, non-finite axis)
template <class Scalar>
[[nodiscard]] inline Vector3<Scalar> checkForceWatch(const ForceWatch<Scalar>& watch) {
  if (!(watch.threshold > 0) || !std::isfinite(watch.threshold)) throw InvalidInput("ForceWatch.threshold", "must be > 0");
  if (!(watch.braking_deceleration > 0) || !std::isfinite(watch.braking_deceleration)) {
    throw InvalidInput("ForceWatch.braking_deceleration", "must be > 0");
  }
  if (!(watch.cycle > 0) || watch.max_force_age < 0) throw InvalidInput("ForceWatch.cycle", "must be > 0");
  if (!(watch.hysteresis >= 0) || !std::isfinite(watch.hysteresis)) {
    throw InvalidInput("ForceWatch.hysteresis", "must be >= 0");
  }
  if (!core::allFinite(watch.axis)) throw InvalidInput("ForceWatch.axis", "not finite");
  return watch.axis.norm() > Scalar(0) ? Vector3<Scalar>(watch.axis.normalized()) : Vector3<Scalar>::Zero();
}

/// The watch's measure of a force sample at time t, and what it triggers: `kNonFinite` for a NaN
/// sample, `kStale` for one older than `max_force_age` cycles (measure 0 for both), `kThreshold` above
/// the threshold, else `kNone`.
/// @param axis the normalised axis from `checkForceWatch`
template <class Scalar>
[[nodiscard]] inline Scalar forceMeasure(const ForceWatch<Scalar>& watch, const Vector3<Scalar>& axis, Scalar t,
                                         const core::ForceSample<Scalar>& f,
                                         typename ForceEvent<Scalar>::Cause& cause) noexcept {
  using Cause = typename ForceEvent<Scalar>::Cause;
  cause = Cause::kNone;
  if (!core::allFinite(f)) {
    cause = Cause::kNonFinite;
    return 0;
  }
  if (t - f.t > Scalar(watch.max_force_age) * watch.cycle + Scalar(1e-9)) {
    cause = Cause::kStale;
    return 0;
  }
  const Scalar m = axis.squaredNorm() > Scalar(0) ? f.value.dot(axis) : f.value.norm();
  if (m > watch.threshold) cause = Cause::kThreshold;
  return m;
}

}  // namespace detail

/// A linear motion from T_a to T_b with a force watch ([Paper] §3.1 eq. (5)). Call `step` once per
/// control cycle, in time order, with the newest force sample: until the watch triggers it follows the
/// linear motion; at the first sample whose measure exceeds the threshold (or a NaN or stale sample)
/// the translation brakes with the given constant deceleration to a stop, and the remaining rotation
/// is then completed in place with its own rest-to-rest profile. `step` is `noexcept`,
/// allocation-free and O(1).
template <class Scalar>
class ForceRestrictedMotion {
 public:
  using ScalarType = Scalar;         ///< scalar type
  using Event = ForceEvent<Scalar>;  ///< trigger record

  /// @throws InvalidInput as `LinearMotion`, or for a non-positive threshold, deceleration or cycle
  ForceRestrictedMotion(const Isometry3<Scalar>& T_a, const Isometry3<Scalar>& T_b,
                        const CartesianLimits<Scalar>& limits, const ForceWatch<Scalar>& watch)
      : nominal_(T_a, T_b, limits), current_(nominal_), watch_(watch), axis_(detail::checkForceWatch(watch)) {}

  /// The nominal duration (no stop) [s].
  [[nodiscard]] Scalar duration() const noexcept { return nominal_.duration(); }

  /// The nominal motion's sample (no force watch), for planning and the `Primitive` concept.
  [[nodiscard]] Status sample(Scalar t, MotionSample<Scalar>& out) const noexcept { return nominal_.sample(t, out); }

  /// One control cycle.
  /// @param t local time [s], non-decreasing from call to call
  /// @param force newest force sample (its `t` on the same local clock) [N]
  /// @param[out] out the commanded sample
  /// @return `kOk` while following the line; `kThresholdReached` once the watch has triggered
  ///         (braking, finishing the rotation in place, or at rest); `kNonFiniteInput` for NaN t
  ///         (out untouched)
  [[nodiscard]] Status step(Scalar t, const core::ForceSample<Scalar>& force, MotionSample<Scalar>& out) noexcept {
    if (!std::isfinite(t)) return Status::kNonFiniteInput;
    typename Event::Cause cause = Event::Cause::kNone;
    const Scalar m = detail::forceMeasure(watch_, axis_, t, force, cause);
    if (cause != Event::Cause::kThreshold && cause != Event::Cause::kNone) {
      // NaN or stale: no measure to record.
    } else if (m > max_measure_) {
      max_measure_ = m;
      event_.max_force = force.value;
    }
    if (phase_ == Phase::kFollow && cause != Event::Cause::kNone) trigger(t, m, cause);
    if (phase_ == Phase::kRest && watch_.resume && cause == Event::Cause::kNone &&
        m < watch_.threshold - watch_.hysteresis) {
      resume(t);
    }
    return output(t, out);
  }

  /// The trigger record (cause, where, by how much), and the largest force seen.
  [[nodiscard]] const Event& event() const noexcept { return event_; }
  /// True once the watch has triggered (until a resume).
  [[nodiscard]] bool stopped() const noexcept { return phase_ != Phase::kFollow; }
  /// Back to the start (before a new execution).
  void reset() noexcept {
    current_ = nominal_;
    t0_ = 0;
    phase_ = Phase::kFollow;
    event_ = Event();
    max_measure_ = -std::numeric_limits<Scalar>::infinity();
  }

  /// Braking distance from path speed `v` [m/s] with the configured deceleration [m].
  [[nodiscard]] Scalar brakingDistance(Scalar v) const noexcept {
    return v * v / (Scalar(2) * watch_.braking_deceleration);
  }

  /// The nominal linear motion.
  [[nodiscard]] const LinearMotion<Scalar>& motion() const noexcept { return nominal_; }
  /// Start pose T_a.
  [[nodiscard]] const Isometry3<Scalar>& startPose() const noexcept { return nominal_.startPose(); }
  /// Goal pose T_b (reached only without a stop, or after a resume).
  [[nodiscard]] const Isometry3<Scalar>& endPose() const noexcept { return nominal_.endPose(); }

 private:
  enum class Phase { kFollow, kBrake, kRotate, kRest };

  void trigger(Scalar t, Scalar m, typename Event::Cause cause) noexcept {
    const ProfileState<Scalar> s = current_.profile().evaluate(t - t0_);
    MotionSample<Scalar> at;
    current_.atParameter(s, at);
    event_.cause = cause;
    event_.t = t;
    event_.s = s.position;
    event_.position = at.pose.translation();
    event_.measure = m;
    event_.excess = cause == Event::Cause::kThreshold ? m - watch_.threshold : Scalar(0);
    // Brake along the path: the parameter decelerates at a/L (a pure rotation stops at once).
    const Scalar L = current_.length();
    brake_t0_ = t;
    brake_s0_ = s.position;
    brake_v0_ = s.velocity;
    brake_decel_ = L > Scalar(0) ? watch_.braking_deceleration / L : Scalar(1);
    brake_duration_ = L > Scalar(0) ? brake_v0_ / brake_decel_ : Scalar(0);
    s_stop_ = brake_s0_ + Scalar(0.5) * brake_v0_ * brake_duration_;
    if (s_stop_ > Scalar(1)) {  // the goal comes first: brake just enough to stop on it
      s_stop_ = Scalar(1);
      brake_decel_ = brake_v0_ * brake_v0_ / (Scalar(2) * (Scalar(1) - brake_s0_) + std::numeric_limits<Scalar>::min());
      brake_duration_ = brake_decel_ > Scalar(0) ? brake_v0_ / brake_decel_ : Scalar(0);
    }
    event_.s_stop = s_stop_;
    phase_ = Phase::kBrake;
  }

  void startRotation(Scalar t) noexcept {
    phase_ = Phase::kRotate;
    rot_t0_ = t;
    const Scalar remaining = current_.angle() * (Scalar(1) - s_stop_);
    const CartesianLimits<Scalar>& l = current_.limits();
    rot_profile_ = TimeScaling<Scalar>::timeOptimalNoThrow(remaining, {l.angular_velocity, l.angular_acceleration,
                                                                       l.angular_jerk});
    if (rot_profile_.duration() <= Scalar(0)) phase_ = Phase::kRest;
  }

  void resume(Scalar t) noexcept {
    MotionSample<Scalar> now;
    restSample(t, now);
    try {
      current_ = LinearMotion<Scalar>(now.pose, nominal_.endPose(), nominal_.limits());
    } catch (...) {
      return;  // already at the goal: stay at rest
    }
    t0_ = t;
    phase_ = Phase::kFollow;
  }

  // The at-rest (or rotating-in-place) sample: translation at s_stop, rotation from the rotate profile.
  void restSample(Scalar t, MotionSample<Scalar>& out) const noexcept {
    current_.atParameter({s_stop_, Scalar(0), Scalar(0)}, out);
    out.twist.setZero();
    out.acceleration.setZero();
    if (phase_ == Phase::kRotate || (phase_ == Phase::kRest && rot_profile_.duration() > Scalar(0))) {
      const ProfileState<Scalar> r = rot_profile_.evaluate(t - rot_t0_);
      const Scalar angle = current_.angle();
      MotionSample<Scalar> rot;
      current_.atParameter({s_stop_ + r.position / angle, r.velocity / angle, r.acceleration / angle}, rot);
      out.pose.linear() = rot.pose.linear();
      out.twist.template tail<3>() = rot.twist.template tail<3>();
      out.acceleration.template tail<3>() = rot.acceleration.template tail<3>();
    }
  }

  [[nodiscard]] Status output(Scalar t, MotionSample<Scalar>& out) noexcept {
    if (phase_ == Phase::kFollow) {
      current_.atParameter(current_.profile().evaluate(t - t0_), out);
      return Status::kOk;
    }
    if (phase_ == Phase::kBrake) {
      const Scalar dt = t - brake_t0_;
      if (dt < brake_duration_) {  // translation decelerates; the rotation follows the same parameter
        current_.atParameter({brake_s0_ + brake_v0_ * dt - Scalar(0.5) * brake_decel_ * dt * dt,
                              brake_v0_ - brake_decel_ * dt, -brake_decel_},
                             out);
        return Status::kThresholdReached;
      }
      startRotation(brake_t0_ + brake_duration_);
    }
    if (phase_ == Phase::kRotate && t - rot_t0_ >= rot_profile_.duration()) phase_ = Phase::kRest;
    restSample(t, out);
    return Status::kThresholdReached;
  }

  LinearMotion<Scalar> nominal_;
  LinearMotion<Scalar> current_;  // the nominal motion, or the remainder after a resume
  ForceWatch<Scalar> watch_;
  Vector3<Scalar> axis_;
  Scalar t0_ = 0;  // start time of current_
  Phase phase_ = Phase::kFollow;
  Event event_;
  Scalar max_measure_ = -std::numeric_limits<Scalar>::infinity();
  Scalar brake_t0_ = 0, brake_s0_ = 0, brake_v0_ = 0, brake_decel_ = 0, brake_duration_ = 0, s_stop_ = 0;
  Scalar rot_t0_ = 0;
  TimeScaling<Scalar> rot_profile_;
};

using ForceRestrictedMotiond = ForceRestrictedMotion<double>;  ///< `double` force-restricted motion.

}  // namespace fulcrum::trajectory
