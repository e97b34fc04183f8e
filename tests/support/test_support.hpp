// Shared helpers for fulcrum's tests: randomized-test sizes, fixed seeds, scalar tolerances.
#pragma once

#include <cstddef>
#include <cstdint>
#include <random>
#include <string>

#include "fulcrum/core/invalid_input.hpp"

#include <Eigen/Geometry>

namespace fulcrum::test {

/// `base` multiplied by the scale given as --fulcrum-scale=K or FULCRUM_TEST_SCALE=K (default 1).
std::size_t randomCount(std::size_t base);

/// Runs `f` and returns the message of the `InvalidInput` it throws ("" when it throws nothing).
template <class F>
std::string invalidInputMessage(F&& f) {
  try {
    f();
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

/// The one seed randomized tests start from (each test adds its own offset).
inline constexpr std::uint64_t kSeed = 20261213;

/// A uniformly distributed random unit quaternion (normalised 4D Gaussian).
template <class Scalar, class Rng>
Eigen::Quaternion<Scalar> randomQuaternion(Rng& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  return q.cast<Scalar>();
}

/// A uniformly distributed random unit vector.
template <class Scalar, class Rng>
Eigen::Matrix<Scalar, 3, 1> randomUnitVector(Rng& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Vector3d v(n(rng), n(rng), n(rng));
  return v.normalized().cast<Scalar>();
}

/// Tolerances that scale with the precision of Scalar: `tight` for a few roundings, `loose` for
/// results that went through trigonometry or a decomposition.
template <class Scalar>
struct Tolerance;
template <>
struct Tolerance<double> {
  static constexpr double tight = 1e-14;
  static constexpr double loose = 1e-12;
};
template <>
struct Tolerance<float> {
  static constexpr float tight = 2e-6F;
  static constexpr float loose = 2e-5F;
};

/// Keeps the optimizer from removing an allocation whose result is otherwise unused.
inline void escape(void* p) { asm volatile("" : : "g"(p) : "memory"); }

}  // namespace fulcrum::test
