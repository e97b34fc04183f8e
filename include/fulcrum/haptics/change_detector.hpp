/// @file
/// `CusumDetector`: Page's two-sided cumulative-sum test on a normalised residual, the change
/// detector of the haptics module (a tear, a rupture: the tissue no longer behaves as the local model
/// says). The adaptive contact model runs one on its prediction residual; a user runs one on the
/// compensator's `lastResidual()` to re-base any other model (the incision predictor's
/// `rebaseRupture`). noexcept, no allocation.
#pragma once

#include <algorithm>
#include <cmath>

namespace fulcrum::haptics {

/// Options of a `CusumDetector`, in units of the normalised residual z.
struct CusumOptions {
  double drift = 1.0;       ///< κ: residuals within ±κ do not accumulate (> 0)
  double threshold = 10.0;  ///< h: the test fires when a sum exceeds it (> 0)
};

/// Two-sided CUSUM: g⁺ ← max(0, g⁺ + z − κ), g⁻ ← max(0, g⁻ − z − κ); fires when either exceeds h,
/// then restarts. A residual of 5κ fires in about h / (4κ) samples; zero-mean noise of unit
/// variance with κ = 1, h = 10 essentially never.
class CusumDetector {
 public:
  /// Which way the residual went when the test fired.
  enum class Change { kNone, kUp, kDown };

  /// @param options drift and threshold (the caller validates: positive and finite)
  explicit CusumDetector(CusumOptions options = {}) noexcept : o_(options) {}

  /// One normalised residual z; a non-finite z is ignored.
  /// @return the change detected by this sample (the sums restart), or `kNone`
  Change update(double z) noexcept {
    if (!std::isfinite(z)) return Change::kNone;
    high_ = std::max(0.0, high_ + z - o_.drift);
    low_ = std::max(0.0, low_ - z - o_.drift);
    const Change c = high_ > o_.threshold ? Change::kUp : low_ > o_.threshold ? Change::kDown : Change::kNone;
    if (c != Change::kNone) reset();
    return c;
  }
  /// Restarts the test.
  void reset() noexcept { high_ = low_ = 0.0; }
  /// g⁺, the evidence that the residual has gone up.
  [[nodiscard]] double high() const noexcept { return high_; }
  /// g⁻, the evidence that it has gone down.
  [[nodiscard]] double low() const noexcept { return low_; }
  /// The options.
  [[nodiscard]] const CusumOptions& options() const noexcept { return o_; }

 private:
  CusumOptions o_;
  double high_ = 0.0, low_ = 0.0;
};

}  // namespace fulcrum::haptics
