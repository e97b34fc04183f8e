/// @file
/// The rank-aware image-based control law ξ = −λ·L⁺·e ([Paper] eq. (17)): a truncated pseudo-inverse
/// on fixed-size matrices, and a structured, exactly rank-3 fast path for one point seen in stereo.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/SVD>

#include "fulcrum/core/finite.hpp"
#include "fulcrum/core/rotation.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/core/twist.hpp"

namespace fulcrum::vision {

/// Options of the control law.
template <class Scalar>
struct LawOptions {
  Scalar gain = Scalar(0.5);  ///< λ [1/s]
  /// Singular values below relative_threshold·σ_max are dropped (ViSP's default is 1e-6, which keeps
  /// the noise-made 4th singular value of a single stereo point and amplifies noise ~100×).
  Scalar relative_threshold = Scalar(1e-3);
  int rank = -1;  ///< ≥ 0: keep exactly this many singular values instead of thresholding
};

/// The truncated Moore–Penrose pseudo-inverse of a fixed-size R×6 matrix (JacobiSVD, no heap).
/// @param L R×6
/// @param relative_threshold drop σ_i < threshold·σ_max
/// @param rank ≥ 0: keep exactly `rank` singular values (overrides the threshold)
/// @param[out] L_pinv 6×R; untouched unless `kOk`
/// @param[out] rank_used the rank kept (may be nullptr)
/// @return `kNonFiniteInput`, `kRankDeficient` when L is zero
template <class Scalar, int R>
[[nodiscard]] inline Status pseudoInverse(const Eigen::Matrix<Scalar, R, 6>& L, Scalar relative_threshold, int rank,
                                          Eigen::Matrix<Scalar, 6, R>& L_pinv, int* rank_used = nullptr) noexcept {
  if (!core::allFinite(L)) return Status::kNonFiniteInput;
  const Eigen::JacobiSVD<Eigen::Matrix<Scalar, R, 6>> svd(L, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const auto& sv = svd.singularValues();
  const int n = static_cast<int>(sv.size());
  if (!(sv(0) > Scalar(0))) return Status::kRankDeficient;
  int r = 0;
  if (rank >= 0) {
    r = rank < n ? rank : n;
  } else {
    while (r < n && sv(r) >= relative_threshold * sv(0)) ++r;
  }
  Eigen::Matrix<Scalar, 6, R> P = Eigen::Matrix<Scalar, 6, R>::Zero();
  for (int i = 0; i < r; ++i) P.noalias() += (svd.matrixV().col(i) / sv(i)) * svd.matrixU().col(i).transpose();
  L_pinv = P;
  if (rank_used != nullptr) *rank_used = r;
  return Status::kOk;
}

/// The image-based law ξ = −λ·L⁺·e (ViSP's sign; the paper writes ξ = λ·L⁺·e with the sign inside
/// e) with a truncated pseudo-inverse. For an eye-in-hand camera ξ is the camera's twist in its own
/// frame; for eye-to-hand (the camera on the endoscope arm watching the instrument), the instrument's
/// motion seen from the camera is −ξ.
/// @param L R×6 interaction matrix
/// @param e R feature error s − s*
/// @param options gain, threshold, explicit rank
/// @param[out] xi twist (v, ω) in the camera frame; set to zero on any failure (a safe command)
/// @param[out] rank_used the rank kept (may be nullptr)
/// @see [Paper] §3.2 eq. (17)
template <class Scalar, int R>
[[nodiscard]] inline Status ibvsVelocity(const Eigen::Matrix<Scalar, R, 6>& L, const Eigen::Matrix<Scalar, R, 1>& e,
                                         const LawOptions<Scalar>& options, core::Twist<Scalar>& xi,
                                         int* rank_used = nullptr) noexcept {
  xi.setZero();
  if (!core::allFinite(e) || !core::allFinite(options.gain)) return Status::kNonFiniteInput;
  Eigen::Matrix<Scalar, 6, R> P;
  const Status s = pseudoInverse(L, options.relative_threshold, options.rank, P, rank_used);
  if (s != Status::kOk) return s;
  xi.noalias() = -options.gain * (P * e);  // eq. (17)
  return Status::kOk;
}

namespace detail {

/// J⁺·e for one point seen by both cameras: J (4×3) is the derivative of the four normalised
/// coordinates with respect to the point P in the left-camera frame; J⁺·e is the point velocity
/// that best explains the image error e (a 3×3 LDLᵀ solve of the normal equations).
template <class Scalar>
[[nodiscard]] inline Status stereoPointPinv(const Eigen::Matrix<Scalar, 3, 1>& P_left, const Eigen::Matrix<Scalar, 4, 1>& e,
                                            const core::Isometry3<Scalar>& R_T_L,
                                            Eigen::Matrix<Scalar, 3, 1>& pdot) noexcept {
  if (!core::allFinite(P_left, e) || !core::allFinite(R_T_L)) return Status::kNonFiniteInput;
  const Eigen::Matrix<Scalar, 3, 1> P_right = R_T_L * P_left;
  if (!(P_left.z() > Scalar(0)) || !(P_right.z() > Scalar(0))) return Status::kInvalidArgument;
  Eigen::Matrix<Scalar, 4, 3> J;
  const Scalar izl = Scalar(1) / P_left.z(), izr = Scalar(1) / P_right.z();
  J.template topRows<2>() << izl, Scalar(0), -P_left.x() * izl * izl, Scalar(0), izl, -P_left.y() * izl * izl;
  Eigen::Matrix<Scalar, 2, 3> Jr;
  Jr << izr, Scalar(0), -P_right.x() * izr * izr, Scalar(0), izr, -P_right.y() * izr * izr;
  J.template bottomRows<2>().noalias() = Jr * R_T_L.linear();
  const Eigen::Matrix<Scalar, 3, 3> JtJ = J.transpose() * J;
  const Eigen::LDLT<Eigen::Matrix<Scalar, 3, 3>> ldlt(JtJ);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > Scalar(1e-12) * ldlt.vectorD().maxCoeff())) {
    return Status::kSingular;
  }
  pdot = ldlt.solve(J.transpose() * e);
  return Status::kOk;
}

}  // namespace detail

/// The structured law for one point seen by both cameras: L = J·M with J (4×3) the derivative of the
/// four normalised coordinates with respect to the point P in the left-camera frame and
/// M = [−I, [P]×] (3×6) its velocity under the rig's twist, so L⁺ = M⁺·J⁺ (J full column rank,
/// M full row rank) with M⁺ = Mᵀ(I + PPᵀ)/(1 + ‖P‖²) in closed form and J⁺ a 3×3 solve: exactly
/// rank 3, whatever the pixel noise.
/// @param P_left the point in the left-camera frame [m] (triangulated, or from the kinematic chain)
/// @param e 4-vector error (x_L − x_L*, y_L − y_L*, x_R − x_R*, y_R − y_R*), normalised coordinates
/// @param R_T_L left-camera to right-camera transform
/// @param gain λ [1/s]
/// @param[out] xi_left twist of the rig in the left-camera frame; zero on failure
/// @return `kInvalidArgument` if the point is not in front of both cameras, `kNonFiniteInput`,
///         `kSingular` if J is rank-deficient
template <class Scalar>
[[nodiscard]] inline Status stereoPointVelocity(const Eigen::Matrix<Scalar, 3, 1>& P_left,
                                                const Eigen::Matrix<Scalar, 4, 1>& e,
                                                const core::Isometry3<Scalar>& R_T_L, Scalar gain,
                                                core::Twist<Scalar>& xi_left) noexcept {
  xi_left.setZero();
  if (!core::allFinite(gain)) return Status::kNonFiniteInput;
  Eigen::Matrix<Scalar, 3, 1> pdot;
  const Status s = detail::stereoPointPinv(P_left, e, R_T_L, pdot);  // J⁺·e: the point velocity
  if (s != Status::kOk) return s;
  // M⁺·ṗ with M = [−I, [P]×]: w = (I + PPᵀ)ṗ/(1 + ‖P‖²), then Mᵀw = (−w, −P × w).
  const Eigen::Matrix<Scalar, 3, 1> w = (pdot + P_left * P_left.dot(pdot)) / (Scalar(1) + P_left.squaredNorm());
  xi_left.template head<3>() = gain * w;                 // −λ·(−w)
  xi_left.template tail<3>() = gain * P_left.cross(w);   // −λ·(−P × w)
  return Status::kOk;
}

/// The eye-to-hand form of the one-point stereo law: the cameras stand still and the observed point
/// (the tool tip) moves, so the law commands the point's own velocity, v = −λ·J⁺·e, in the
/// left-camera frame. It is the image motion M·ξ of `stereoPointVelocity`'s twist (M·M⁺ = I), i.e. the
/// eye-in-hand law with the sign flipped, without the detour through a 6-D twist.
/// @param P_left the tool tip in the left-camera frame [m] (from the kinematic chain or triangulated)
/// @param e 4-vector error tool − target (x_L, y_L, x_R, y_R), normalised coordinates
/// @param R_T_L left-camera to right-camera transform
/// @param gain λ [1/s]
/// @param[out] v_left commanded tip velocity in the left-camera frame [m/s]; zero on failure
/// @return as `stereoPointVelocity`
/// @see [Paper] §3.2 eq. (17), (18)
template <class Scalar>
[[nodiscard]] inline Status stereoPointMotion(const Eigen::Matrix<Scalar, 3, 1>& P_left, const Eigen::Matrix<Scalar, 4, 1>& e,
                                              const core::Isometry3<Scalar>& R_T_L, Scalar gain,
                                              Eigen::Matrix<Scalar, 3, 1>& v_left) noexcept {
  v_left.setZero();
  if (!core::allFinite(gain)) return Status::kNonFiniteInput;
  Eigen::Matrix<Scalar, 3, 1> pdot;
  const Status s = detail::stereoPointPinv(P_left, e, R_T_L, pdot);
  if (s != Status::kOk) return s;
  v_left = -gain * pdot;
  return Status::kOk;
}

}  // namespace fulcrum::vision
