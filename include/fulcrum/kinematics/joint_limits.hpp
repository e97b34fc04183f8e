/// @file
/// Joint limits and the choice of the in-limit inverse-kinematics branch nearest a seed.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <type_traits>

#include <Eigen/Core>

#include "fulcrum/core/finite.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/kinematics/opw.hpp"

namespace fulcrum::kinematics {

/// Lower and upper joint limits [rad] of an N-joint chain. A joint whose range exceeds 2π (the
/// RV-6SL's J6, ±360°) reaches the same angle at several 2π copies; branch choice considers all.
template <class Scalar, int N = 6>
struct JointLimits {
  Eigen::Matrix<Scalar, N, 1> lower;  ///< [rad]
  Eigen::Matrix<Scalar, N, 1> upper;  ///< [rad]

  /// How far outside a limit [rad] an inverse-kinematics branch may come out and still be taken by
  /// `nearest`, snapped onto the limit. The inverse reproduces a configuration that sits exactly at a
  /// limit only to rounding: over 2·10⁵ RV-6SL configurations with joints at their limits the
  /// recomputed angle exceeded the limit by up to 4e-12 rad (5e-11 rad from the original near
  /// singular poses). Snapping moves the flange by at most this times the arm's reach (< 1 nm).
  static constexpr Scalar kSnapTolerance = std::is_same_v<Scalar, float> ? Scalar(1e-5) : Scalar(1e-9);

  /// True if every joint of q lies within [lower, upper] (with `slack` [rad]).
  template <class Derived>
  [[nodiscard]] bool contains(const Eigen::MatrixBase<Derived>& q, Scalar slack = Scalar(0)) const noexcept {
    return ((q.array() >= lower.array() - slack) && (q.array() <= upper.array() + slack)).all();
  }

  /// Limits from degrees.
  [[nodiscard]] static JointLimits fromDegrees(const std::array<Scalar, N>& lower_deg,
                                               const std::array<Scalar, N>& upper_deg) noexcept {
    JointLimits l;
    for (int i = 0; i < N; ++i) {
      l.lower(i) = lower_deg[i] * Scalar(std::numbers::pi / 180.0);
      l.upper(i) = upper_deg[i] * Scalar(std::numbers::pi / 180.0);
    }
    return l;
  }
};

/// Per-joint weights of the distance Σ wᵢ(qᵢ − seedᵢ)² used to pick the nearest branch
/// (default all 1; larger weights keep heavy proximal joints still).
template <class Scalar, int N = 6>
using JointWeights = Eigen::Matrix<Scalar, N, 1>;

namespace detail {

/// Limits usable by the loop-rate functions: `kNonFiniteInput` for NaN/Inf, `kInvalidArgument` for
/// a lower limit above its upper one.
template <class Scalar, int N>
[[nodiscard]] inline Status checkLimits(const JointLimits<Scalar, N>& limits) noexcept {
  if (!core::allFinite(limits.lower, limits.upper)) return Status::kNonFiniteInput;
  return (limits.lower.array() <= limits.upper.array()).all() ? Status::kOk : Status::kInvalidArgument;
}

/// Branch weights: finite (`kNonFiniteInput`) and not negative (`kInvalidArgument`).
template <class Scalar, int N>
[[nodiscard]] inline Status checkWeights(const JointWeights<Scalar, N>& weights) noexcept {
  if (!core::allFinite(weights)) return Status::kNonFiniteInput;
  return (weights.array() >= Scalar(0)).all() ? Status::kOk : Status::kInvalidArgument;
}

}  // namespace detail

/// The 2π copy of `angle` inside [lower, upper] nearest `seed`; a copy at most `tolerance` outside
/// the interval counts as inside and is snapped onto its end.
/// @return false if no copy lies inside the interval
template <class Scalar>
[[nodiscard]] inline bool nearestCopyInLimits(Scalar angle, Scalar seed, Scalar lower, Scalar upper, Scalar& out,
                                              Scalar tolerance = JointLimits<Scalar, 1>::kSnapTolerance) noexcept {
  constexpr Scalar kTwoPi = Scalar(2 * std::numbers::pi);
  const Scalar lo = lower - tolerance, hi = upper + tolerance;
  // Round to the nearest turn with a cast (no libm call on this hot path); |seed − angle| is bounded
  // by the joint ranges in practice, far inside the range of long.
  const Scalar turns = (seed - angle) / kTwoPi;
  const Scalar base = angle + kTwoPi * Scalar(static_cast<long>(turns + (turns >= Scalar(0) ? Scalar(0.5) : Scalar(-0.5))));
  bool found = false;
  Scalar best = 0;
  for (int k = -1; k <= 1; ++k) {
    const Scalar c = base + Scalar(k) * kTwoPi;
    if (c < lo || c > hi) continue;
    if (!found || std::abs(c - seed) < std::abs(best - seed)) {
      best = c;
      found = true;
    }
  }
  if (!found) {  // the seed may itself be far outside: search the copies inside the interval
    const Scalar first = angle + kTwoPi * std::ceil((lo - angle) / kTwoPi);
    if (first <= hi) {
      best = first;
      found = true;
    }
  }
  if (found) out = std::clamp(best, lower, upper);
  return found;
}

/// Chooses, among the valid branches of `solutions`, the in-limit configuration nearest `q_seed`
/// (every joint at its nearest in-limit 2π copy; then the smallest weighted distance).
///
/// A branch angle up to `JointLimits::kSnapTolerance` outside a limit is taken and snapped onto it,
/// so a configuration that `JointLimits::contains` accepts is always found again from its own pose
/// (the inverse reproduces angles at a limit only to rounding).
/// @param solutions branches from `inverse`
/// @param limits joint limits (finite, lower ≤ upper)
/// @param q_seed current configuration [rad]
/// @param weights distance weights (finite, ≥ 0)
/// @param[out] q_out the chosen configuration, inside the limits; untouched unless `kOk`
/// @param[out] branch index of the chosen branch (may be nullptr)
/// @return `kOk`, `kUnreachable` (no valid branch), `kNoSolutionInLimits`, `kNonFiniteInput` (seed,
///         limits or weights), `kInvalidArgument` (reversed limits, negative weights)
template <class Scalar>
[[nodiscard]] inline Status nearest(const OpwSolutions<Scalar>& solutions, const JointLimits<Scalar, 6>& limits,
                                    const JointVector<Scalar>& q_seed, const JointWeights<Scalar, 6>& weights,
                                    JointVector<Scalar>& q_out, int* branch = nullptr) noexcept {
  if (!core::allFinite(q_seed)) return Status::kNonFiniteInput;
  if (const Status s = detail::checkLimits(limits); s != Status::kOk) return s;
  if (const Status s = detail::checkWeights(weights); s != Status::kOk) return s;
  if (solutions.count() == 0) return Status::kUnreachable;
  int best = -1;
  Scalar best_cost = std::numeric_limits<Scalar>::infinity();
  JointVector<Scalar> best_q;
  constexpr Scalar kPi = Scalar(std::numbers::pi);
  constexpr Scalar kTol = JointLimits<Scalar, 6>::kSnapTolerance;
  // A range (with the tolerance) strictly inside (−π, π) holds no other 2π copy of an angle in
  // (−π, π]: a bounds check suffices.
  bool single_turn[6];
  for (int j = 0; j < 6; ++j) single_turn[j] = limits.lower(j) - kTol > -kPi && limits.upper(j) + kTol < kPi;
  for (int i = 0; i < 8; ++i) {
    if (!solutions.valid[i]) continue;
    JointVector<Scalar> c;
    Scalar cost = 0;
    bool ok = true;
    for (int j = 0; j < 6 && ok; ++j) {
      const Scalar a = solutions.q[i](j);  // in (−π, π]
      if (single_turn[j]) {
        ok = a >= limits.lower(j) - kTol && a <= limits.upper(j) + kTol;
        c(j) = std::clamp(a, limits.lower(j), limits.upper(j));
      } else {
        ok = nearestCopyInLimits(a, q_seed(j), limits.lower(j), limits.upper(j), c(j), kTol);
      }
      if (ok) {
        cost += weights(j) * (c(j) - q_seed(j)) * (c(j) - q_seed(j));
        ok = cost < best_cost;  // already worse than the best branch: stop early
      }
    }
    if (!ok) continue;
    best_cost = cost;
    best = i;
    best_q = c;
  }
  if (best < 0) return Status::kNoSolutionInLimits;
  q_out = best_q;
  if (branch != nullptr) *branch = best;
  return Status::kOk;
}

/// Chooses, among the valid branches of `solutions`, the in-limit configuration that keeps the
/// widest margin to the joint limits and to the wrist and elbow singularities: the largest
/// min(min_j min(q_j − lower_j, upper_j − q_j) / (upper_j − lower_j), wrist / 2, elbow / 2), with
/// `OpwSingularity`'s measures (|sin θ5| and 1 − |cos φ|, each joint at its in-limit 2π copy nearest
/// `q_seed`). For a *start* configuration, where the seed is only a hint: a start next to a limit (a
/// wrist at J4's limit, say) or next to a singularity (J5 near 0, where J4 and J6 spin) leaves the
/// first motion nowhere to go but a branch switch. Ties (within 1e-12) go to the branch nearer the seed.
/// @param solutions branches from `inverse`
/// @param limits joint limits (finite, lower ≤ upper; a zero range counts as no margin)
/// @param q_seed configuration whose 2π copies are preferred [rad]
/// @param[out] q_out the chosen configuration, inside the limits; untouched unless `kOk`
/// @param[out] branch index of the chosen branch (may be nullptr)
/// @return as `nearest`
template <class Scalar>
[[nodiscard]] inline Status widestMargin(const OpwSolutions<Scalar>& solutions, const JointLimits<Scalar, 6>& limits,
                                         const JointVector<Scalar>& q_seed, JointVector<Scalar>& q_out,
                                         int* branch = nullptr) noexcept {
  if (!core::allFinite(q_seed)) return Status::kNonFiniteInput;
  if (const Status s = detail::checkLimits(limits); s != Status::kOk) return s;
  if (solutions.count() == 0) return Status::kUnreachable;
  constexpr Scalar kTol = JointLimits<Scalar, 6>::kSnapTolerance;
  int best = -1;
  Scalar best_margin = -1, best_cost = 0;
  JointVector<Scalar> best_q;
  for (int i = 0; i < 8; ++i) {
    if (!solutions.valid[i]) continue;
    JointVector<Scalar> c;
    bool ok = true;
    Scalar margin = std::numeric_limits<Scalar>::infinity();
    for (int j = 0; j < 6 && ok; ++j) {
      ok = nearestCopyInLimits(solutions.q[i](j), q_seed(j), limits.lower(j), limits.upper(j), c(j), kTol);
      if (!ok) break;
      const Scalar range = limits.upper(j) - limits.lower(j);
      const Scalar m = range > 0 ? std::min(c(j) - limits.lower(j), limits.upper(j) - c(j)) / range : Scalar(0);
      margin = std::min(margin, m);
    }
    if (!ok) continue;
    const OpwSingularity<Scalar>& sing = solutions.singularity[i];
    margin = std::min({margin, Scalar(0.5) * sing.wrist, Scalar(0.5) * sing.elbow});
    const Scalar cost = (c - q_seed).squaredNorm();
    if (best < 0 || margin > best_margin + Scalar(1e-12) ||
        (std::abs(margin - best_margin) <= Scalar(1e-12) && cost < best_cost)) {
      best = i;
      best_margin = margin;
      best_cost = cost;
      best_q = c;
    }
  }
  if (best < 0) return Status::kNoSolutionInLimits;
  q_out = best_q;
  if (branch != nullptr) *branch = best;
  return Status::kOk;
}

/// `nearest` with unit weights.
template <class Scalar>
[[nodiscard]] inline Status nearest(const OpwSolutions<Scalar>& solutions, const JointLimits<Scalar, 6>& limits,
                                    const JointVector<Scalar>& q_seed, JointVector<Scalar>& q_out,
                                    int* branch = nullptr) noexcept {
  return nearest(solutions, limits, q_seed, JointWeights<Scalar, 6>::Ones().eval(), q_out, branch);
}

}  // namespace fulcrum::kinematics
