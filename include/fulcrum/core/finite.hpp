/// @file
/// `allFinite`: one finiteness check for scalars, Eigen matrices, quaternions and transforms.
#pragma once

#include <cmath>
#include <type_traits>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace fulcrum::core {

/// True if `x` is neither NaN nor infinite.
template <class Scalar>
  requires std::is_floating_point_v<Scalar>
[[nodiscard]] inline bool allFinite(Scalar x) noexcept {
  return std::isfinite(x);
}

/// True if every coefficient of `m` is finite.
template <class Derived>
[[nodiscard]] inline bool allFinite(const Eigen::DenseBase<Derived>& m) noexcept {
  return m.allFinite();
}

/// True if every coefficient of `q` is finite.
template <class Scalar, int Options>
[[nodiscard]] inline bool allFinite(const Eigen::Quaternion<Scalar, Options>& q) noexcept {
  return q.coeffs().allFinite();
}

/// True if every coefficient of the transform's matrix is finite.
template <class Scalar, int Dim, int Mode, int Options>
[[nodiscard]] inline bool allFinite(const Eigen::Transform<Scalar, Dim, Mode, Options>& T) noexcept {
  return T.matrix().allFinite();
}

/// True if every argument is finite.
template <class First, class Second, class... Rest>
[[nodiscard]] inline bool allFinite(const First& first, const Second& second,
                                    const Rest&... rest) noexcept {
  return allFinite(first) && allFinite(second) && (allFinite(rest) && ...);
}

}  // namespace fulcrum::core
