/// @file
/// `TimeScaling`: rest-to-rest time-optimal trapezoidal and jerk-limited (double-S) profiles of a
/// path parameter over a path of given length, and the given-duration mode used for synchronisation.
#pragma once

#include <cmath>
#include <limits>
#include <string>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/status.hpp"

namespace fulcrum::trajectory {

/// Limits of a profile on the path coordinate (a distance [m], an angle [rad], or a normalised
/// parameter). `jerk = +∞` gives a trapezoidal velocity profile.
template <class Scalar>
struct ProfileLimits {
  Scalar velocity = 0;                                      ///< > 0
  Scalar acceleration = 0;                                  ///< > 0
  Scalar jerk = std::numeric_limits<Scalar>::infinity();    ///< > 0, or +∞ for a trapezoid
};

/// Position, velocity and acceleration of the path coordinate at one time.
template <class Scalar>
struct ProfileState {
  Scalar position = 0;      ///< [path unit]
  Scalar velocity = 0;      ///< [path unit/s]
  Scalar acceleration = 0;  ///< [path unit/s²]
};

/// A symmetric rest-to-rest profile over [0, length] in seven phases (jerk +j, accel, jerk −j,
/// cruise, jerk −j, decel, jerk +j) [Biagiotti08] §3.4; with infinite jerk the jerk phases vanish
/// and it is the trapezoid.
///
/// `timeOptimal` gives the shortest duration the limits allow; `withDuration` the same family
/// stretched to a longer given duration (lower cruise velocity, same acceleration and jerk limits),
/// which is what synchronisation (`=` in the task algebra) needs. Evaluation is `noexcept` and O(1).
template <class Scalar>
class TimeScaling {
 public:
  /// A zero profile (duration 0, length 0).
  TimeScaling() = default;

  /// The time-optimal rest-to-rest profile.
  /// @param length path length (> 0) [path unit]
  /// @param limits velocity, acceleration, jerk (> 0; jerk may be +∞)
  /// @throws InvalidInput for a non-positive or non-finite length or limit
  [[nodiscard]] static TimeScaling timeOptimal(Scalar length, const ProfileLimits<Scalar>& limits) {
    check(length, limits);
    return timeOptimalNoThrow(length, limits);
  }

  /// `timeOptimal` for inputs already known to be valid (loop code re-planning a remainder): `noexcept`;
  /// invalid inputs give the zero profile.
  [[nodiscard]] static TimeScaling timeOptimalNoThrow(Scalar length, const ProfileLimits<Scalar>& limits) noexcept {
    if (!(length > 0) || !(limits.velocity > 0) || !(limits.acceleration > 0) || !(limits.jerk > 0) ||
        !std::isfinite(length) || !std::isfinite(limits.velocity) || !std::isfinite(limits.acceleration)) {
      return TimeScaling();
    }
    TimeScaling p;
    p.length_ = length;
    p.jerk_ = limits.jerk;
    const Scalar v = limits.velocity, a = limits.acceleration, j = limits.jerk;
    const bool trapezoid = std::isinf(j);
    // 1. Cruise velocity reached.
    Scalar tj = trapezoid ? Scalar(0) : (v * j >= a * a ? a / j : std::sqrt(v / j));
    Scalar ta = trapezoid ? v / a : (v * j >= a * a ? tj + v / a : Scalar(2) * tj);
    Scalar tv = length / v - ta;
    if (tv < Scalar(0)) {
      tv = 0;
      // 2. Acceleration limit reached, no cruise: L = a (Ta − Tj) Ta.
      tj = trapezoid ? Scalar(0) : a / j;
      ta = (tj + std::sqrt(tj * tj + Scalar(4) * length / a)) / Scalar(2);
      if (!trapezoid && ta < Scalar(2) * tj) {
        // 3. Neither: L = 2 j Tj³.
        tj = std::cbrt(length / (Scalar(2) * j));
        ta = Scalar(2) * tj;
      }
    }
    p.set(tj, ta, tv);
    return p;
  }

  /// The same family, stretched to exactly `duration` (≥ the time-optimal duration): the cruise
  /// velocity is lowered, acceleration and jerk limits are kept.
  /// @throws InvalidInput if `duration` is shorter than the time-optimal one or not finite
  [[nodiscard]] static TimeScaling withDuration(Scalar length, const ProfileLimits<Scalar>& limits, Scalar duration) {
    const TimeScaling fastest = timeOptimal(length, limits);
    if (!std::isfinite(duration) || duration < fastest.duration() * (Scalar(1) - Scalar(64) * eps())) {
      throw InvalidInput("TimeScaling duration",
                         "shorter than the time-optimal " + std::to_string(double(fastest.duration())) + " s");
    }
    if (duration <= fastest.duration()) return fastest;
    // duration(v) decreases monotonically in the cruise velocity v: bisect v in (0, v_fastest].
    ProfileLimits<Scalar> l = limits;
    Scalar lo = 0, hi = fastest.peakVelocity();
    TimeScaling p = fastest;
    for (int it = 0; it < 200 && hi - lo > eps() * hi; ++it) {
      l.velocity = Scalar(0.5) * (lo + hi);
      p = timeOptimal(length, l);
      (p.duration() > duration ? lo : hi) = l.velocity;
    }
    l.velocity = hi;
    p = timeOptimal(length, l);
    p.stretchTo(duration);  // absorb the bisection's last rounding: the duration is exact
    return p;
  }

  /// Total duration [s].
  [[nodiscard]] Scalar duration() const noexcept { return Scalar(2) * ta_ + tv_; }
  /// Path length [path unit].
  [[nodiscard]] Scalar length() const noexcept { return length_; }
  /// Cruise (peak) velocity [path unit/s].
  [[nodiscard]] Scalar peakVelocity() const noexcept { return vlim_; }
  /// Peak acceleration [path unit/s²].
  [[nodiscard]] Scalar peakAcceleration() const noexcept { return alim_; }
  /// Jerk of the jerk phases [path unit/s³] (+∞ for a trapezoid).
  [[nodiscard]] Scalar jerk() const noexcept { return jerk_; }

  /// Position, velocity and acceleration at time t; t is clamped to [0, duration()].
  [[nodiscard]] ProfileState<Scalar> evaluate(Scalar t) const noexcept {
    const Scalar T = duration();
    if (!(t > Scalar(0))) return {Scalar(0), Scalar(0), Scalar(0)};
    if (t >= T) return {length_, Scalar(0), Scalar(0)};
    if (t < ta_) return accel(t);
    if (t <= ta_ + tv_) return {sa_ + vlim_ * (t - ta_), vlim_, Scalar(0)};
    const ProfileState<Scalar> m = accel(T - t);
    return {length_ - m.position, m.velocity, -m.acceleration};
  }

 private:
  static Scalar eps() noexcept { return std::numeric_limits<Scalar>::epsilon(); }

  static void check(Scalar length, const ProfileLimits<Scalar>& l) {
    if (!(std::isfinite(length) && length > 0)) throw InvalidInput("TimeScaling length", "must be finite and > 0");
    if (!(std::isfinite(l.velocity) && l.velocity > 0)) throw InvalidInput("velocity limit", "must be finite and > 0");
    if (!(std::isfinite(l.acceleration) && l.acceleration > 0)) {
      throw InvalidInput("acceleration limit", "must be finite and > 0");
    }
    if (!(l.jerk > 0) || std::isnan(l.jerk)) throw InvalidInput("jerk limit", "must be > 0 (or +inf)");
  }

  void set(Scalar tj, Scalar ta, Scalar tv) noexcept {
    tj_ = tj;
    ta_ = ta;
    tv_ = tv;
    // Peak acceleration from the phase lengths: with jerk phases, a = j·Tj; trapezoid: L = v (Ta + Tv).
    if (tj_ > Scalar(0)) {
      alim_ = jerk_ * tj_;
      vlim_ = alim_ * (ta_ - tj_);
    } else {
      vlim_ = length_ / (ta_ + tv_);
      alim_ = vlim_ / ta_;
    }
    sa_ = Scalar(0.5) * vlim_ * ta_;
  }

  // Keep Tj and Ta, give the cruise what remains of `duration`, and rescale velocity (and jerk and
  // acceleration, by the same factor 1 ± O(ε)) so that the length is still covered exactly.
  void stretchTo(Scalar duration) noexcept {
    const Scalar tv = duration - Scalar(2) * ta_;
    if (tv >= Scalar(0)) {
      // v (Ta + Tv) = L fixes v for the given Ta; a and j follow from the shape (≤ the limits).
      const Scalar v = length_ / (ta_ + tv);
      if (tj_ > Scalar(0)) {
        const Scalar scale = v / vlim_;
        jerk_ *= scale;
      }
      tv_ = tv;
      vlim_ = v;
      alim_ = tj_ > Scalar(0) ? jerk_ * tj_ : vlim_ / ta_;
      sa_ = Scalar(0.5) * vlim_ * ta_;
    }
  }

  // The acceleration phase, τ ∈ [0, Ta].
  [[nodiscard]] ProfileState<Scalar> accel(Scalar tau) const noexcept {
    if (tj_ <= Scalar(0)) {  // trapezoid
      return {Scalar(0.5) * alim_ * tau * tau, alim_ * tau, alim_};
    }
    const Scalar j = jerk_;
    if (tau < tj_) return {j * tau * tau * tau / Scalar(6), Scalar(0.5) * j * tau * tau, j * tau};
    if (tau <= ta_ - tj_) {
      const Scalar d = tau - tj_;
      return {j * tj_ * tj_ * tj_ / Scalar(6) + Scalar(0.5) * j * tj_ * tj_ * d + Scalar(0.5) * alim_ * d * d,
              Scalar(0.5) * j * tj_ * tj_ + alim_ * d, alim_};
    }
    const Scalar r = ta_ - tau;
    return {sa_ - (vlim_ * r - j * r * r * r / Scalar(6)), vlim_ - Scalar(0.5) * j * r * r, j * r};
  }

  Scalar length_ = 0;
  Scalar jerk_ = std::numeric_limits<Scalar>::infinity();
  Scalar tj_ = 0, ta_ = 0, tv_ = 0;
  Scalar vlim_ = 0, alim_ = 0, sa_ = 0;
};

using TimeScalingd = TimeScaling<double>;      ///< `double` time scaling.
using ProfileLimitsd = ProfileLimits<double>;  ///< `double` profile limits.

}  // namespace fulcrum::trajectory
