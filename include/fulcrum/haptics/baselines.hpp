/// @file
/// The classical force-feedback schemes the compensator is compared against: raw delayed feedback,
/// low-pass filtered feedback, and wave variables (Niemeyer–Slotine). All noexcept and
/// allocation-free.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>

#include <Eigen/Core>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/status.hpp"

namespace fulcrum::haptics {

/// Raw delayed feedback: displays the newest measurement received (by the echoed stamp, so a
/// reordered older packet does not move the display back in time).
template <int Dim>
class RawFeedback {
 public:
  using Vector = Eigen::Matrix<double, Dim, 1>;  ///< force [N]

  /// A measurement for the command stamped `stamp`.
  /// @param stamp the echoed command stamp
  /// @param f measured force [N]
  /// @return `kNonFiniteInput`, or `kStale` for one older than the newest (ignored)
  [[nodiscard]] core::Status measurement(std::uint64_t stamp, const Vector& f) noexcept {
    if (!f.allFinite()) return core::Status::kNonFiniteInput;
    if (seen_ && stamp <= stamp_) return core::Status::kStale;
    stamp_ = stamp;
    seen_ = true;
    force_ = f;
    return core::Status::kOk;
  }
  /// The force to display [N] (zero before the first measurement).
  [[nodiscard]] const Vector& output() const noexcept { return force_; }

 private:
  Vector force_ = Vector::Zero();
  std::uint64_t stamp_ = 0;
  bool seen_ = false;
};

/// Low-pass filtered delayed feedback: a first-order filter (cut-off `cutoff_hz`) on the raw
/// feedback, stepped once per haptic cycle. Stabilises the loop at the price of a softer feel.
template <int Dim>
class LowPassFeedback {
 public:
  using Vector = Eigen::Matrix<double, Dim, 1>;  ///< force [N]

  /// @param cutoff_hz cut-off frequency [Hz]
  /// @param period haptic cycle [s]
  /// @throws InvalidInput for non-positive values
  LowPassFeedback(double cutoff_hz, double period) {
    if (!(cutoff_hz > 0.0) || !std::isfinite(cutoff_hz)) throw InvalidInput("cutoff_hz", "must be positive and finite");
    if (!(period > 0.0) || !std::isfinite(period)) throw InvalidInput("period", "must be positive and finite");
    alpha_ = 1.0 - std::exp(-2.0 * std::numbers::pi * cutoff_hz * period);
  }
  /// As `RawFeedback::measurement`.
  /// @param stamp the echoed command stamp
  /// @param f measured force [N]
  /// @return `kNonFiniteInput`, or `kStale` for one older than the newest (ignored)
  [[nodiscard]] core::Status measurement(std::uint64_t stamp, const Vector& f) noexcept { return raw_.measurement(stamp, f); }
  /// One haptic cycle: advances the filter and returns the force to display [N].
  const Vector& step() noexcept {
    y_ += alpha_ * (raw_.output() - y_);
    return y_;
  }

 private:
  RawFeedback<Dim> raw_;
  Vector y_ = Vector::Zero();
  double alpha_ = 1.0;
};

/// Wave variables with impedance b (Niemeyer–Slotine): power-variable pairs (velocity ẋ, force F)
/// are sent as waves u = (b·ẋ + F)/√(2b) (master → slave) and v = (b·ẋ − F)/√(2b) (slave → master),
/// which makes the delayed channel passive for any constant delay. Master side: from its velocity
/// and the returning wave, `master` gives the force to display and the wave to send; slave side:
/// from the arriving wave and the measured force, `slave` gives the velocity command and the wave to
/// return. Conventions: F_m is the force displayed to the operator's hand opposing the motion
/// (positive against +ẋ_m), F_s the force the environment exerts against the slave's motion.
template <int Dim>
class WaveVariables {
 public:
  using Vector = Eigen::Matrix<double, Dim, 1>;  ///< velocity, force or wave

  /// @param impedance wave impedance b [N·s/m]
  /// @throws InvalidInput for a non-positive b
  explicit WaveVariables(double impedance) : b_(impedance) {
    if (!(impedance > 0.0) || !std::isfinite(impedance)) throw InvalidInput("impedance", "must be positive and finite");
    s_ = std::sqrt(2.0 * impedance);
  }

  /// Master side: F_m = b·ẋ_m − √(2b)·v_m, u_m = √(2b)·ẋ_m − v_m.
  /// @param x_dot master velocity [m/s]
  /// @param v_wave the wave arriving from the slave
  /// @param[out] force force to display [N]
  /// @param[out] u_wave wave to send to the slave
  /// @return `kNonFiniteInput` (outputs untouched)
  [[nodiscard]] core::Status master(const Vector& x_dot, const Vector& v_wave, Vector& force, Vector& u_wave) const noexcept {
    if (!x_dot.allFinite() || !v_wave.allFinite()) return core::Status::kNonFiniteInput;
    force = b_ * x_dot - s_ * v_wave;
    u_wave = s_ * x_dot - v_wave;
    return core::Status::kOk;
  }

  /// Slave side: ẋ_sd = (√(2b)·u_s − F_s)/b, v_s = u_s − √(2/b)·F_s.
  /// @param u_wave the wave arriving from the master
  /// @param force measured environment force on the slave [N]
  /// @param[out] x_dot velocity command for the slave [m/s]
  /// @param[out] v_wave wave to return
  /// @return `kNonFiniteInput` (outputs untouched)
  [[nodiscard]] core::Status slave(const Vector& u_wave, const Vector& force, Vector& x_dot, Vector& v_wave) const noexcept {
    if (!u_wave.allFinite() || !force.allFinite()) return core::Status::kNonFiniteInput;
    x_dot = (s_ * u_wave - force) / b_;
    v_wave = u_wave - (2.0 / s_) * force;
    return core::Status::kOk;
  }

  /// The impedance b [N·s/m].
  [[nodiscard]] double impedance() const noexcept { return b_; }

 private:
  double b_, s_;
};

}  // namespace fulcrum::haptics
