/// @file
/// Time-stamped samples: a value with the steady-clock time [s] at which it was taken.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "fulcrum/core/finite.hpp"

namespace fulcrum::core {

/// A value with its own timestamp: `t` is steady-clock time [s] (DESIGN.md: samples carry their time).
template <class T>
struct Stamped {
  double t = 0.0;  ///< time the value was taken [s]
  T value{};       ///< the value
};

/// A pose sample: `value` maps the measured frame into the reference frame.
template <class Scalar>
using PoseSample = Stamped<Eigen::Transform<Scalar, 3, Eigen::Isometry>>;
/// A force sample [N].
template <class Scalar>
using ForceSample = Stamped<Eigen::Matrix<Scalar, 3, 1>>;
/// A wrench sample (f [N], τ [N·m]).
template <class Scalar>
using WrenchSample = Stamped<Eigen::Matrix<Scalar, 6, 1>>;
/// A scalar sample (a jaw angle [rad], a gripper opening, a depth [m]).
template <class Scalar>
using ScalarSample = Stamped<Scalar>;

/// True if both the timestamp and the value are finite.
template <class T>
[[nodiscard]] inline bool allFinite(const Stamped<T>& s) noexcept {
  return allFinite(s.t) && allFinite(s.value);
}

using PoseSampled = PoseSample<double>;      ///< `double` pose sample.
using ForceSampled = ForceSample<double>;    ///< `double` force sample.
using WrenchSampled = WrenchSample<double>;  ///< `double` wrench sample.
using ScalarSampled = ScalarSample<double>;  ///< `double` scalar sample.

}  // namespace fulcrum::core
