/// @file
/// The master side of [Paper] §2 (two PHANToM Premium 1.5): the `HapticDevice` concept every master
/// driver satisfies (position [m], orientation, buttons, force [N], servo rate), the force limiter
/// a PHANToM needs (nominal peak and a continuous-force budget). Its simulated twin, a device held by
/// a scripted operator, is `sim::SimulatedHapticDevice`. The OpenHaptics adapter lives in
/// `examples/drivers/phantom/` and is compiled only where OpenHaptics' headers are found.
#pragma once

#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "fulcrum/core/finite.hpp"
#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/status.hpp"

namespace fulcrum::drivers {

using core::Status;

/// One reading of a master device, SI units in the device's base frame.
struct HapticState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();               ///< stylus tip [m]
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  ///< stylus orientation
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();               ///< stylus tip [m/s]
  std::uint32_t buttons = 0;  ///< bit 0: the stylus' first button (the clutch), bit 1: the second
  double time = 0;            ///< device time [s]
};

/// What a master driver provides: read the state, command a force, its servo rate.
/// Both calls are loop code (`noexcept`, a status); `command` clamps as the device requires.
template <class D>
concept HapticDevice = requires(D& d, const Eigen::Vector3d& force, HapticState& s) {
  { d.read(s) }
  noexcept->std::same_as<Status>;
  { d.command(force) }
  noexcept->std::same_as<Status>;
  { d.servoRate() } -> std::convertible_to<double>;
};

/// Force limits of a PHANToM Premium 1.5 (SensAble / 3D Systems specification).
struct ForceLimits {
  double peak = 8.5;        ///< nominal peak force [N]
  double continuous = 1.4;  ///< sustained force (24 h) [N]
  double window = 1.0;      ///< the continuous budget's averaging time [s]
};

/// Clamps a force to the peak and keeps its running RMS (time constant `window`) at or below the
/// continuous force: when the budget is spent the force is scaled down to the continuous level.
/// Loop code.
class ForceLimiter {
 public:
  /// @param limits the device's limits
  /// @param rate servo rate [Hz]
  /// @throws InvalidInput for non-positive limits or rate
  ForceLimiter(const ForceLimits& limits, double rate) : l_(limits), alpha_(1.0 / (limits.window * rate)) {
    if (!(l_.peak > 0 && l_.continuous > 0 && l_.continuous <= l_.peak && l_.window > 0 && rate > 0))
      throw InvalidInput("ForceLimits", "needs 0 < continuous <= peak, a positive window and rate");
  }
  /// The force to render.
  /// @param f requested force [N]
  /// @param[out] out the limited force [N] (zero for a non-finite request)
  /// @return `kOk`; `kThresholdReached` when clamped or scaled; `kNonFiniteInput` (output zero)
  [[nodiscard]] Status limit(const Eigen::Vector3d& f, Eigen::Vector3d& out) noexcept {
    if (!core::allFinite(f)) {
      out.setZero();
      return Status::kNonFiniteInput;
    }
    Status s = Status::kOk;
    out = f;
    const double n = f.norm();
    if (n > l_.peak) {
      out *= l_.peak / n;
      s = Status::kThresholdReached;
    }
    // Predict the budget with this sample; scale to keep the RMS at the continuous force.
    const double next = (1 - alpha_) * mean_square_ + alpha_ * out.squaredNorm();
    const double c2 = l_.continuous * l_.continuous;
    if (next > c2 && out.squaredNorm() > c2) {
      out *= l_.continuous / out.norm();
      s = Status::kThresholdReached;
    }
    mean_square_ = (1 - alpha_) * mean_square_ + alpha_ * out.squaredNorm();
    return s;
  }
  /// The running mean square force [N²].
  [[nodiscard]] double meanSquare() const noexcept { return mean_square_; }

 private:
  ForceLimits l_;
  double alpha_;
  double mean_square_ = 0;
};

}  // namespace fulcrum::drivers
