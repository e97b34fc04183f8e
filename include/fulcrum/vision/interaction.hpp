/// @file
/// Interaction matrices: the image point of [Paper] eq. (16), and stacked stereo and N-point matrices
/// (eq. 18) with the twist transform between the cameras.
#pragma once

#include <Eigen/Core>

#include "fulcrum/core/finite.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/core/twist.hpp"

namespace fulcrum::vision {

/// 2×6 interaction matrix of one image point.
template <class Scalar>
using PointInteraction = Eigen::Matrix<Scalar, 2, 6>;

/// The interaction matrix L_x of an image point x = (x, y) at depth Z (eq. 16): ẋ = L_x·ξ_c, with
/// ξ_c = (v, ω) the camera's twist in the camera frame [Chaumette06].
///   L_x = [ −1/Z   0    x/Z   x·y     −(1+x²)   y
///            0   −1/Z   y/Z   1+y²    −x·y     −x ]
/// @param x, y normalised image coordinates
/// @param Z depth [m] (> 0)
/// @param[out] L 2×6; untouched unless `kOk`
/// @return `kInvalidArgument` for Z ≤ 0, `kNonFiniteInput`
/// @see [Paper] §3.2 eq. (16)
template <class Scalar>
[[nodiscard]] inline Status pointInteraction(Scalar x, Scalar y, Scalar Z, PointInteraction<Scalar>& L) noexcept {
  if (!core::allFinite(x, y, Z)) return Status::kNonFiniteInput;
  if (!(Z > Scalar(0))) return Status::kInvalidArgument;
  const Scalar iz = Scalar(1) / Z;
  // eq. (16), coefficient by coefficient: Eigen's comma initialiser is not always inlined in large TUs
  // and then costs 4× the formula.
  L(0, 0) = -iz, L(0, 1) = Scalar(0), L(0, 2) = x * iz, L(0, 3) = x * y, L(0, 4) = -(Scalar(1) + x * x), L(0, 5) = y;
  L(1, 0) = Scalar(0), L(1, 1) = -iz, L(1, 2) = y * iz, L(1, 3) = Scalar(1) + y * y, L(1, 4) = -x * y, L(1, 5) = -x;
  return Status::kOk;
}

/// The stacked stereo interaction matrix of one point seen by both cameras (eq. 18):
/// [ẋ_L; ẋ_R] = [L_L; L_R·V_R_L]·ξ_L, with V_R_L the twist transform of T_R_L (left-camera
/// coordinates to right-camera coordinates) and ξ_L the twist of the rig in the left-camera frame.
/// Rank 3 for a single point (the image motion depends only on the point's 3D velocity).
/// @param xl, xr normalised coordinates in the left and right image
/// @param Zl, Zr depths in the left and right camera [m]
/// @param V_R_L 6×6 twist transform (core::twistTransform of T_R_L)
/// @param[out] L 4×6; untouched unless `kOk`
/// @see [Paper] §3.2 eq. (18)
template <class Scalar>
[[nodiscard]] inline Status stereoInteraction(const Eigen::Matrix<Scalar, 2, 1>& xl, Scalar Zl,
                                              const Eigen::Matrix<Scalar, 2, 1>& xr, Scalar Zr,
                                              const core::Matrix6<Scalar>& V_R_L,
                                              Eigen::Matrix<Scalar, 4, 6>& L) noexcept {
  PointInteraction<Scalar> Ll, Lr;
  Status s = pointInteraction(xl.x(), xl.y(), Zl, Ll);
  if (s != Status::kOk) return s;
  s = pointInteraction(xr.x(), xr.y(), Zr, Lr);
  if (s != Status::kOk) return s;
  if (!core::allFinite(V_R_L)) return Status::kNonFiniteInput;
  // eq. (18); the 2×6·6×6 product as plain loops, which GCC unrolls whatever the TU's inlining budget.
  for (int c = 0; c < 6; ++c) {
    Scalar r0 = Scalar(0), r1 = Scalar(0);
    for (int k = 0; k < 6; ++k) {
      r0 += Lr(0, k) * V_R_L(k, c);
      r1 += Lr(1, k) * V_R_L(k, c);
    }
    L(0, c) = Ll(0, c), L(1, c) = Ll(1, c), L(2, c) = r0, L(3, c) = r1;
  }
  return Status::kOk;
}

/// The stereo interaction matrix of *one point* (eq. 18) as a type that knows its structure: L = J·M
/// with J (4×3) and M (3×6), so its rank is 3 by construction — whatever the pixel noise, and even when
/// the depths Zl, Zr given to `stereoInteraction` do not belong to one point (noise, a wrong stereo
/// calibration), which makes the plain 4×6 matrix numerically rank 4. `ibvsVelocity` on this type
/// keeps exactly three singular values (no threshold decides); on a plain `Eigen::Matrix<Scalar, 4, 6>`
/// (two points in one camera, say) it thresholds as for any matrix. It is an `Eigen::Matrix<Scalar, 4,
/// 6>` in every other respect, and `stereoInteraction` writes into it.
template <class Scalar>
class StereoPointInteraction : public Eigen::Matrix<Scalar, 4, 6> {
 public:
  using Base = Eigen::Matrix<Scalar, 4, 6>;  ///< the plain matrix
  static constexpr int kRank = 3;  ///< the rank of one point's stereo interaction
  StereoPointInteraction() : Base(Base::Zero()) {}  ///< a zero matrix
  /// From any 4×6 expression (the caller vouches that it is one point's stereo interaction).
  template <class Derived>
  StereoPointInteraction(const Eigen::MatrixBase<Derived>& other) : Base(other) {}  // NOLINT(google-explicit-constructor): Eigen-style
  /// Assigns any 4×6 expression.
  template <class Derived>
  StereoPointInteraction& operator=(const Eigen::MatrixBase<Derived>& other) {
    Base::operator=(other);
    return *this;
  }
};

/// The stacked interaction matrix of N points in one camera (2N×6).
/// @param x N×2 normalised coordinates, one point per row
/// @param Z N depths [m]
/// @param[out] L 2N×6; untouched unless `kOk`
template <class Scalar, int N>
[[nodiscard]] inline Status stackedInteraction(const Eigen::Matrix<Scalar, N, 2>& x, const Eigen::Matrix<Scalar, N, 1>& Z,
                                               Eigen::Matrix<Scalar, 2 * N, 6>& L) noexcept {
  Eigen::Matrix<Scalar, 2 * N, 6> tmp;
  for (int i = 0; i < N; ++i) {
    PointInteraction<Scalar> Li;
    const Status s = pointInteraction(x(i, 0), x(i, 1), Z(i), Li);
    if (s != Status::kOk) return s;
    tmp.template block<2, 6>(2 * i, 0) = Li;
  }
  L = tmp;
  return Status::kOk;
}

}  // namespace fulcrum::vision
