/// @file
/// Time-domain passivity at the master's force display (Hannaford–Ryu passivity observer and
/// controller): whatever produces the displayed force — the compensator's model, a delayed
/// measurement — the rendered environment may not give the operator more energy than it took from
/// them. When the observed energy would turn negative, a variable damper dissipates exactly the excess.
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/status.hpp"

namespace fulcrum::haptics {

/// Options of a `PassivityController`.
struct PassivityOptions {
  double period = 1e-3;         ///< the haptic cycle Δt [s]
  double max_damping = 50.0;    ///< the damper's coefficient is capped here [N·s/m] (what the device renders stably)
  double min_speed = 1e-4;      ///< below this hand speed [m/s] no damping is computed (α ∝ 1/|v|²)
  double energy_leak = 0.0;     ///< stored (positive) energy decays at this rate [1/s] (0: none), so a long passive history cannot hide a later active phase
  /// In free space — a desired force of exactly zero, as a local model gives out of contact — the
  /// output is zero and the observer holds its energy: a debt of the last contact is paid in the
  /// next one (by damping its loading), not by a damper dragging the hand in free air. Off: the
  /// damper also acts in free space.
  bool hold_in_free_space = true;
  /// A debt held through free space is paid back at the next contact by a damper over this horizon
  /// [s]: α_held = −E_held/(|v|²·T), on top of the per-cycle damper for what the new contact itself
  /// owes (the new contact keeps its own account, so the energy its loading absorbs stays its reserve).
  /// 0: at once, in the next contact's first cycles at full strength — a force step of α·v the hand
  /// feels as a jolt (the largest high-frequency force of the teleoperation simulation's palpation,
  /// after a late first contact: docs/haptics.md). Within a contact nothing changes: every deficit it
  /// creates is dissipated in its cycle.
  double payback_time = 0.2;
};

/// The passivity observer/controller for a force display of dimension `Dim`. Conventions: `f` is the
/// force the device applies to the operator's hand [N], `v` the hand's velocity [m/s]; the power
/// the environment absorbs from the operator is −f·v. The observer integrates it,
/// E(n) = Σ −f(k)·v(k)·Δt (plus the damper's share); while E ≥ 0 the force passes unchanged, and when
/// E would go negative the controller outputs f − α·v with α = −E/(|v|²·Δt) (≤ `max_damping`), which
/// brings E back to zero. A debt held through free space (`hold_in_free_space`) is paid back over
/// `payback_time` at the next contact. noexcept, allocation-free.
/// @tparam Dim force/velocity dimension (1, 3, 6)
/// @see [HannafordRyu02]
template <int Dim>
class PassivityController {
 public:
  using Vector = Eigen::Matrix<double, Dim, 1>;  ///< force or velocity

  /// @param options cycle, damping cap, speed floor, leak, free-space hold, payback horizon
  /// @throws InvalidInput for a non-positive period or damping cap, a negative or non-finite speed
  ///         floor, leak or payback horizon
  explicit PassivityController(PassivityOptions options = {}) : options_(options) {
    if (!(options.period > 0.0) || !std::isfinite(options.period)) throw InvalidInput("period", "must be positive and finite");
    if (!(options.max_damping > 0.0) || !std::isfinite(options.max_damping)) throw InvalidInput("max_damping", "must be positive and finite");
    if (!(options.min_speed >= 0.0) || !std::isfinite(options.min_speed)) throw InvalidInput("min_speed", "must be non-negative");
    if (!(options.energy_leak >= 0.0) || !std::isfinite(options.energy_leak)) throw InvalidInput("energy_leak", "must be non-negative");
    if (!(options.payback_time >= 0.0) || !std::isfinite(options.payback_time)) throw InvalidInput("payback_time", "must be finite and non-negative");
    horizon_ = std::max(options.period, options.payback_time);
    leak_ = std::exp(-options.energy_leak * options.period);
  }

  /// One cycle: the force `f` the environment wants to display and the hand velocity `v`.
  /// @param f desired force on the hand [N]
  /// @param v hand velocity [m/s]
  /// @param[out] out the force to display [N]; untouched unless `kOk`
  /// @return `kNonFiniteInput` for non-finite input (state unchanged); `kThresholdReached` when the
  ///         damper was capped and the step stays active (out is still the capped, safest force)
  [[nodiscard]] core::Status filter(const Vector& f, const Vector& v, Vector& out) noexcept {
    if (!f.allFinite() || !v.allFinite()) return core::Status::kNonFiniteInput;
    if (options_.hold_in_free_space && f.isZero(0.0)) {
      out.setZero();
      if (energy_ > 0.0) energy_ *= leak_;
      if (energy_ < 0.0) {  // the contact's debt, held for the next one
        held_ += energy_;
        energy_ = 0.0;
      }
      damping_ = 0.0;
      return core::Status::kOk;
    }
    const double dt = options_.period;
    double energy = (energy_ > 0.0 ? leak_ * energy_ : energy_) - f.dot(v) * dt;  // the observer, before the damper
    double alpha = 0.0, alpha_now = 0.0;
    const double v2 = v.squaredNorm();
    if (v2 > options_.min_speed * options_.min_speed) {
      if (energy < 0.0) alpha_now = -energy / (v2 * dt);                // this cycle's deficit, at once
      alpha = alpha_now + (held_ < 0.0 ? -held_ / (v2 * horizon_) : 0.0);  // plus the held debt, over the horizon
    }
    const bool capped = alpha_now > options_.max_damping;  // this cycle stays active (a held debt only waits)
    alpha = std::min(alpha, options_.max_damping);
    double dissipated = alpha * v2 * dt;  // pays this cycle's deficit first, then the held debt
    if (energy < 0.0) {
      const double paid = std::min(dissipated, -energy);
      energy += paid;
      dissipated -= paid;
    }
    if (held_ < 0.0) {
      const double paid = std::min(dissipated, -held_);
      held_ += paid;
      dissipated -= paid;
    }
    energy += dissipated;
    out = f - alpha * v;
    energy_ = energy;
    damping_ = alpha;
    dissipated_ += alpha * v2 * dt;
    return capped ? core::Status::kThresholdReached : core::Status::kOk;
  }

  /// The observed energy E [J] (≥ 0 while the environment is passive or the damper keeps up), a
  /// debt held from an earlier contact included.
  [[nodiscard]] double energy() const noexcept { return energy_ + held_; }
  /// The part of `energy()` that is a debt held from an earlier contact, being paid back [J] (≤ 0).
  [[nodiscard]] double heldDebt() const noexcept { return held_; }
  /// The damper's coefficient in the last cycle [N·s/m].
  [[nodiscard]] double damping() const noexcept { return damping_; }
  /// Energy the damper has dissipated since construction [J].
  [[nodiscard]] double dissipated() const noexcept { return dissipated_; }
  /// Forgets the observed energy (e.g. at re-clutch).
  void reset() noexcept {
    energy_ = 0.0;
    held_ = 0.0;
    damping_ = 0.0;
  }

 private:
  PassivityOptions options_;
  double leak_ = 1.0;
  double horizon_ = 0.2;  // max(period, payback_time)
  double held_ = 0.0;     // a debt held through free space (≤ 0)
  double energy_ = 0.0, damping_ = 0.0, dissipated_ = 0.0;
};

}  // namespace fulcrum::haptics
