/// @file
/// `DelayCompensator`: Smith-predictor-style force feedback over a delayed link ([Paper] §4, Fig. 7).
/// The operator feels the local model's force for the *current* command, corrected by how far the
/// delayed measurement was from what the model predicted for the command that produced it — matched
/// by the command stamp the slave echoes, so variable delay, jitter, loss and reordering are
/// handled — through a slow, rate-clamped filter, so the operator never feels a jump.
#pragma once

#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/status.hpp"

namespace fulcrum::haptics {

/// A local plant model for the compensator: predicts the contact force (an Eigen vector type
/// `M::Force`) for a command (`M::Command`), noexcept.
template <class M>
concept ForceModel = requires(M& m, const typename M::Command& c, typename M::Force& f) {
  { m.predict(c, f) } -> std::same_as<core::Status>;
  requires noexcept(m.predict(c, f));
};

/// Options of a `DelayCompensator`.
struct CompensatorOptions {
  double period = 1e-3;          ///< the haptic cycle [s]
  double time_constant = 0.5;    ///< the correction's first-order time constant [s] (slow)
  double max_step = 2e-3;        ///< the correction changes by at most this per cycle [N] (2 N/s at 1 kHz)
  double max_correction = 2.0;   ///< |correction| ≤ this [N] per axis: a bad measurement cannot take over (0: no additive correction)
  double stale_after = 0.5;      ///< with no matched measurement for this long [s] the correction fades to zero
  std::size_t history = 2048;    ///< commands remembered (≥ the round trip in cycles: 2048 = 2 s at 1 kHz)
  /// The correction knows contact: it is applied only while the model predicts a non-zero force for
  /// the current command, and never larger than that force (|c| ≤ |model|), so it can neither push
  /// nor pull the hand in free air nor reverse the model's force. Off: the plain additive correction.
  bool gate_by_contact = true;
};

/// The compensator. `command` runs once per haptic cycle and returns the force to display;
/// `measurement` takes each (possibly late, reordered or duplicated) measurement with the stamp of the
/// command it answers. Both are noexcept and allocation-free (fixed-capacity history).
/// @tparam Model a `ForceModel` (held by value; `model()` gives access, e.g. to adapt it)
template <ForceModel Model>
class DelayCompensator {
 public:
  using Command = typename Model::Command;  ///< what the master sends
  using Force = typename Model::Force;      ///< an Eigen vector of forces [N]

  /// @param model the local model
  /// @param options filter, clamps, history
  /// @throws InvalidInput for non-positive period, time constant, step or history, a negative
  ///         max_correction
  DelayCompensator(Model model, CompensatorOptions options) : model_(std::move(model)), options_(options) {
    const auto positive = [](double v, const char* name) {
      if (!(v > 0.0) || !std::isfinite(v)) throw InvalidInput(name, "must be positive and finite");
    };
    positive(options.period, "period");
    positive(options.time_constant, "time_constant");
    positive(options.max_step, "max_step");
    if (!(options.max_correction >= 0.0) || !std::isfinite(options.max_correction))
      throw InvalidInput("max_correction", "must be finite and >= 0");
    positive(options.stale_after, "stale_after");
    if (options.history < 2) throw InvalidInput("history", "must hold at least 2 commands");
    stamps_.assign(options.history, 0);
    predicted_.assign(options.history, Force::Zero());
    gain_ = 1.0 - std::exp(-options.period / options.time_constant);
    stale_cycles_ = static_cast<long>(std::ceil(options.stale_after / options.period));
    correction_.setZero();
    target_.setZero();
    residual_.setZero();
    matched_prediction_.setZero();
  }

  /// One haptic cycle: predicts the force for `command`, remembers it under `stamp` (strictly
  /// increasing, e.g. the cycle counter the packet carries), advances the correction by at most
  /// `max_step`, and writes the force to display.
  /// @param stamp the command's stamp (> every earlier one)
  /// @param command the master's command
  /// @param[out] displayed model(command) + correction [N]; untouched unless `kOk`
  /// @return `kInvalidArgument` for a stamp not above the last one, the model's status if it fails
  [[nodiscard]] core::Status command(std::uint64_t stamp, const Command& command, Force& displayed) noexcept {
    if (count_ > 0 && stamp <= newest_) return core::Status::kInvalidArgument;
    Force f;
    const core::Status s = model_.predict(command, f);
    if (s != core::Status::kOk) return s;
    if (!f.allFinite()) return core::Status::kNonFiniteInput;
    const std::size_t slot = head_;
    stamps_[slot] = stamp;
    predicted_[slot] = f;
    head_ = (head_ + 1) % stamps_.size();
    count_ = std::min(count_ + 1, stamps_.size());
    newest_ = stamp;
    if (++since_match_ > stale_cycles_) target_.setZero();
    const double step = options_.max_step;
    for (Eigen::Index i = 0; i < correction_.size(); ++i) {
      correction_(i) += std::clamp(gain_ * (target_(i) - correction_(i)), -step, step);
    }
    if (!options_.gate_by_contact) {
      displayed = f + correction_;
      return core::Status::kOk;
    }
    // In contact only, and at most the model's own force: never a force of the correction alone.
    const double model = f.norm(), c = correction_.norm();
    displayed = f + (c <= model ? 1.0 : model / c) * correction_;
    return core::Status::kOk;
  }

  /// A measured force from the slave for the command stamped `stamp` (echoed back).
  /// @param stamp the echoed command stamp
  /// @param measured the force the slave's sensor read [N]
  /// @return `kNonFiniteInput` (ignored), `kInvalidArgument` for a stamp never issued (from the
  ///         future), `kStale` for a stamp older than the newest matched one or no longer in the
  ///         history (ignored: reordered or too late); `kOk` when it set the correction's target
  [[nodiscard]] core::Status measurement(std::uint64_t stamp, const Force& measured) noexcept {
    if (!measured.allFinite()) return core::Status::kNonFiniteInput;
    if (count_ == 0 || stamp > newest_) return core::Status::kInvalidArgument;
    if (matched_any_ && stamp <= matched_) return core::Status::kStale;
    const Force* predicted = find(stamp);
    if (predicted == nullptr) return core::Status::kStale;
    residual_ = measured - *predicted;
    matched_prediction_ = *predicted;
    target_ = residual_.cwiseMax(-Force::Constant(options_.max_correction)).cwiseMin(Force::Constant(options_.max_correction));
    matched_ = stamp;
    matched_any_ = true;
    since_match_ = 0;
    return core::Status::kOk;
  }

  /// Forgets the correction at once (e.g. when the model was re-based on a detected tear: the
  /// predictions remembered for earlier commands were made with the old model). Measurements for
  /// the commands issued so far are refused as `kStale` from now on.
  void resetCorrection() noexcept {
    correction_.setZero();
    target_.setZero();
    if (count_ > 0) {
      matched_ = newest_;
      matched_any_ = true;
    }
  }

  /// The last matched measurement's residual, measured − the prediction stored for its command [N]
  /// (zero before the first): what a change detector watches (`CusumDetector`).
  [[nodiscard]] const Force& lastResidual() const noexcept { return residual_; }
  /// The prediction that the last matched measurement was compared with [N].
  [[nodiscard]] const Force& lastMatchedPrediction() const noexcept { return matched_prediction_; }

  /// The current correction (displayed − model before the contact gate) [N].
  [[nodiscard]] const Force& correction() const noexcept { return correction_; }
  /// The model.
  [[nodiscard]] Model& model() noexcept { return model_; }
  /// The options.
  [[nodiscard]] const CompensatorOptions& options() const noexcept { return options_; }

 private:
  // The prediction stored under `stamp`, or nullptr. Stamps in the ring increase from the oldest
  // entry, so a binary search finds it.
  const Force* find(std::uint64_t stamp) const noexcept {
    const std::size_t n = count_, cap = stamps_.size();
    const std::size_t oldest = (head_ + cap - n) % cap;
    std::size_t lo = 0, hi = n;  // over logical positions 0 … n − 1
    while (lo < hi) {
      const std::size_t mid = lo + (hi - lo) / 2;
      if (stamps_[(oldest + mid) % cap] < stamp) {
        lo = mid + 1;
      } else {
        hi = mid;
      }
    }
    if (lo == n) return nullptr;
    const std::size_t slot = (oldest + lo) % cap;
    return stamps_[slot] == stamp ? &predicted_[slot] : nullptr;
  }

  Model model_;
  CompensatorOptions options_;
  std::vector<std::uint64_t> stamps_;
  std::vector<Force> predicted_;
  std::size_t head_ = 0, count_ = 0;
  std::uint64_t newest_ = 0, matched_ = 0;
  bool matched_any_ = false;
  long since_match_ = 0, stale_cycles_ = 0;
  double gain_ = 0.0;
  Force correction_, target_, residual_, matched_prediction_;
};

}  // namespace fulcrum::haptics
