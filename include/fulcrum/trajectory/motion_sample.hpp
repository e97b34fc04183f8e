/// @file
/// `MotionSample` and the `Primitive` concept shared by every trajectory primitive.
#pragma once

#include <cmath>
#include <concepts>
#include <limits>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "fulcrum/core/status.hpp"
#include "fulcrum/core/twist.hpp"

namespace fulcrum::trajectory {

using core::Isometry3;
using core::Matrix3;
using core::Quaternion;
using core::Vector3;

/// One sample of a Cartesian trajectory, all in the frame the primitive was defined in (the world).
template <class Scalar>
struct MotionSample {
  Isometry3<Scalar> pose = Isometry3<Scalar>::Identity();  ///< pose at t
  core::Twist<Scalar> twist = core::Twist<Scalar>::Zero();  ///< (v of the frame origin [m/s], ω [rad/s])
  core::Twist<Scalar> acceleration = core::Twist<Scalar>::Zero();  ///< (dv/dt [m/s²], dω/dt [rad/s²])
  Scalar s = 0;  ///< path parameter in [0, 1]
};

/// What the trajectory module's consumers (sequencer, task runtime, synchronized motion) need:
/// - `duration()`: the primitive's length in time [s];
/// - `sample(t, out)`: the sample at local time t ∈ [0, duration()] into caller storage, `noexcept`,
///   allocation-free; `kOutOfRange` for t outside (out untouched), `kNonFiniteInput` for NaN;
/// - `startPose()`, `endPose()`: where it begins and ends (for sequencing).
template <class P>
concept Primitive = requires(const P& p, typename P::ScalarType t, MotionSample<typename P::ScalarType>& out) {
  typename P::ScalarType;
  { p.duration() } -> std::convertible_to<typename P::ScalarType>;
  { p.sample(t, out) } noexcept -> std::same_as<Status>;
  { p.startPose() } -> std::convertible_to<Isometry3<typename P::ScalarType>>;
  { p.endPose() } -> std::convertible_to<Isometry3<typename P::ScalarType>>;
};

namespace detail {

/// Status of a sampling time: NaN → kNonFiniteInput, outside [0, T] (beyond rounding) → kOutOfRange.
template <class Scalar>
[[nodiscard]] inline Status checkTime(Scalar t, Scalar duration) noexcept {
  if (!std::isfinite(t)) return Status::kNonFiniteInput;
  const Scalar slack = Scalar(16) * std::numeric_limits<Scalar>::epsilon() * (Scalar(1) + duration);
  if (t < -slack || t > duration + slack) return Status::kOutOfRange;
  return Status::kOk;
}

}  // namespace detail

}  // namespace fulcrum::trajectory
