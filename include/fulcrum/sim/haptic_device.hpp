/// @file
/// A simulated master device (the twin of [Paper] §2's PHANToM) held by a scripted operator: a hand
/// model (mass, spring, damper) follows a reference path and yields to the force the device renders,
/// limited as a PHANToM's (`drivers::ForceLimiter`). Satisfies `drivers::HapticDevice`.
#pragma once

#include <cstdint>
#include <functional>
#include <utility>

#include <Eigen/Core>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/drivers/haptic_device.hpp"

namespace fulcrum::sim {

using core::Status;

/// The scripted operator's hand.
struct HandModel {
  double mass = 0.25;      ///< hand and stylus [kg]
  double stiffness = 300;  ///< grip towards the intended position [N/m]
  double damping = 12;     ///< [N·s/m]
};

/// A simulated master device held by a scripted operator. `reference(t)` is where the operator
/// means the stylus to be; `buttons(t)` what the operator presses. `advance(dt)` integrates the
/// hand (semi-implicit Euler) under the grip and the device's rendered force.
class SimulatedHapticDevice {
 public:
  using Path = std::function<Eigen::Vector3d(double)>;   ///< t [s] → intended position [m]
  using Buttons = std::function<std::uint32_t(double)>;  ///< t [s] → button bits

  /// @param reference the operator's intended path
  /// @param buttons the operator's buttons (empty: none pressed)
  /// @param hand the hand model
  /// @param rate servo rate [Hz]
  /// @param limits the device's force limits
  /// @throws InvalidInput for an empty path or non-positive hand parameters or rate
  SimulatedHapticDevice(Path reference, Buttons buttons = {}, const HandModel& hand = {},
                        double rate = 1000.0, const drivers::ForceLimits& limits = {})
      : reference_(std::move(reference)),
        buttons_(std::move(buttons)),
        hand_(hand),
        rate_(rate),
        limiter_(limits, rate) {
    if (!reference_) throw InvalidInput("SimulatedHapticDevice", "needs a reference path");
    if (!(hand.mass > 0 && hand.stiffness > 0 && hand.damping >= 0))
      throw InvalidInput("HandModel", "mass and stiffness must be positive, damping not negative");
    state_.position = reference_(0.0);
  }

  /// The current state.
  /// @param[out] s the state
  /// @return `kOk`
  [[nodiscard]] Status read(drivers::HapticState& s) noexcept {
    s = state_;
    return Status::kOk;
  }
  /// Sets the force the device renders from now on (limited as a PHANToM's).
  /// @param f force on the operator's hand [N]
  /// @return as `drivers::ForceLimiter::limit`
  [[nodiscard]] Status command(const Eigen::Vector3d& f) noexcept { return limiter_.limit(f, force_); }
  /// Servo rate [Hz].
  [[nodiscard]] double servoRate() const noexcept { return rate_; }
  /// Advances the hand by dt.
  /// @param dt [s]
  void advance(double dt) {
    const double t = state_.time + dt;
    const Eigen::Vector3d grip =
        hand_.stiffness * (reference_(t) - state_.position) - hand_.damping * state_.velocity;
    state_.velocity += dt * (grip + force_) / hand_.mass;
    state_.position += dt * state_.velocity;
    state_.time = t;
    state_.buttons = buttons_ ? buttons_(t) : 0U;
  }
  /// The force being rendered [N].
  [[nodiscard]] const Eigen::Vector3d& renderedForce() const noexcept { return force_; }

 private:
  Path reference_;
  Buttons buttons_;
  HandModel hand_;
  double rate_;
  drivers::ForceLimiter limiter_;
  drivers::HapticState state_;
  Eigen::Vector3d force_ = Eigen::Vector3d::Zero();
};

static_assert(drivers::HapticDevice<SimulatedHapticDevice>);

}  // namespace fulcrum::sim
