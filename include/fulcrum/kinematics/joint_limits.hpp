/// @file
/// Joint limits and the choice of the in-limit inverse-kinematics branch nearest a seed.
#pragma once

#include <array>
#include <cmath>
#include <limits>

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
      l.lower(i) = lower_deg[i] * Scalar(M_PI / 180.0);
      l.upper(i) = upper_deg[i] * Scalar(M_PI / 180.0);
    }
    return l;
  }
};

/// Per-joint weights of the distance Σ wᵢ(qᵢ − seedᵢ)² used to pick the nearest branch
/// (default all 1; larger weights keep heavy proximal joints still).
template <class Scalar, int N = 6>
using JointWeights = Eigen::Matrix<Scalar, N, 1>;

/// The 2π copy of `angle` inside [lower, upper] nearest `seed`.
/// @return false if no copy lies inside the interval
template <class Scalar>
[[nodiscard]] inline bool nearestCopyInLimits(Scalar angle, Scalar seed, Scalar lower, Scalar upper,
                                              Scalar& out) noexcept {
  constexpr Scalar kTwoPi = Scalar(2 * M_PI);
  // Round to the nearest turn with a cast (no libm call on this hot path); |seed − angle| is bounded
  // by the joint ranges in practice, far inside the range of long.
  const Scalar turns = (seed - angle) / kTwoPi;
  const Scalar base = angle + kTwoPi * Scalar(static_cast<long>(turns + (turns >= Scalar(0) ? Scalar(0.5) : Scalar(-0.5))));
  bool found = false;
  Scalar best = 0;
  for (int k = -1; k <= 1; ++k) {
    const Scalar c = base + Scalar(k) * kTwoPi;
    if (c < lower || c > upper) continue;
    if (!found || std::abs(c - seed) < std::abs(best - seed)) {
      best = c;
      found = true;
    }
  }
  if (!found) {  // the seed may itself be far outside: search the copies inside the interval
    const Scalar first = angle + kTwoPi * std::ceil((lower - angle) / kTwoPi);
    if (first <= upper) {
      best = first;
      found = true;
    }
  }
  if (found) out = best;
  return found;
}

/// Chooses, among the valid branches of `solutions`, the in-limit configuration nearest `q_seed`
/// (every joint at its nearest in-limit 2π copy; then the smallest weighted distance).
/// @param solutions branches from `inverse`
/// @param limits joint limits
/// @param q_seed current configuration [rad]
/// @param weights distance weights (≥ 0)
/// @param[out] q_out the chosen configuration; untouched unless `kOk`
/// @param[out] branch index of the chosen branch (may be nullptr)
/// @return `kOk`, `kUnreachable` (no valid branch), `kNoSolutionInLimits`, `kNonFiniteInput` (seed)
template <class Scalar>
[[nodiscard]] inline Status nearest(const OpwSolutions<Scalar>& solutions, const JointLimits<Scalar, 6>& limits,
                                    const JointVector<Scalar>& q_seed, const JointWeights<Scalar, 6>& weights,
                                    JointVector<Scalar>& q_out, int* branch = nullptr) noexcept {
  if (!core::allFinite(q_seed)) return Status::kNonFiniteInput;
  if (solutions.count() == 0) return Status::kUnreachable;
  int best = -1;
  Scalar best_cost = std::numeric_limits<Scalar>::infinity();
  JointVector<Scalar> best_q;
  constexpr Scalar kPi = Scalar(M_PI);
  bool single_turn[6];  // a range inside (−π, π] holds no other 2π copy: a bounds check suffices
  for (int j = 0; j < 6; ++j) single_turn[j] = limits.lower(j) >= -kPi && limits.upper(j) <= kPi;
  for (int i = 0; i < 8; ++i) {
    if (!solutions.valid[i]) continue;
    JointVector<Scalar> c;
    Scalar cost = 0;
    bool ok = true;
    for (int j = 0; j < 6 && ok; ++j) {
      const Scalar a = solutions.q[i](j);  // in (−π, π]
      if (single_turn[j]) {
        ok = a >= limits.lower(j) && a <= limits.upper(j);
        c(j) = a;
      } else {
        ok = nearestCopyInLimits(a, q_seed(j), limits.lower(j), limits.upper(j), c(j));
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

/// `nearest` with unit weights.
template <class Scalar>
[[nodiscard]] inline Status nearest(const OpwSolutions<Scalar>& solutions, const JointLimits<Scalar, 6>& limits,
                                    const JointVector<Scalar>& q_seed, JointVector<Scalar>& q_out,
                                    int* branch = nullptr) noexcept {
  return nearest(solutions, limits, q_seed, JointWeights<Scalar, 6>::Ones().eval(), q_out, branch);
}

}  // namespace fulcrum::kinematics
