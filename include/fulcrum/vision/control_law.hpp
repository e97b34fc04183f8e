/// @file
/// The rank-aware image-based control law ξ = −λ·L⁺·e ([Paper] eq. (17)): a truncated pseudo-inverse
/// on fixed-size matrices, and a structured, exactly rank-3 fast path for one point seen in stereo.
#pragma once

#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "fulcrum/core/finite.hpp"
#include "fulcrum/core/rotation.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/core/twist.hpp"
#include "fulcrum/vision/interaction.hpp"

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

namespace detail {

/// One-sided (Hestenes) Jacobi orthogonalisation of the N columns of an M×N matrix, N ≤ M: plane
/// rotations from the right until every pair of columns is orthogonal to working precision, so that
/// W_out = W_in·V with V (N×N) orthogonal and the columns of W_out the left singular vectors scaled by
/// the singular values. Accurate to a small multiple of ε in every singular value relative to itself
/// (Demmel–Veselić), and on a 6×4 block 2.3× cheaper than a two-sided JacobiSVD with full U and V.
/// @param[in,out] W M×N; on return its columns are σ_i·u_i (unordered)
/// @param[out] V N×N orthogonal accumulated rotations
template <class Scalar, int M, int N>
inline void oneSidedJacobi(Eigen::Matrix<Scalar, M, N>& W, Eigen::Matrix<Scalar, N, N>& V) noexcept {
  static_assert(N <= M, "orthogonalise the thin side");
  V.setIdentity();
  const Scalar tol = Scalar(4) * Eigen::NumTraits<Scalar>::epsilon();
  for (int sweep = 0; sweep < 30; ++sweep) {
    bool rotated = false;
    for (int i = 0; i < N - 1; ++i) {
      for (int j = i + 1; j < N; ++j) {
        const Scalar a = W.col(i).squaredNorm(), b = W.col(j).squaredNorm(), g = W.col(i).dot(W.col(j));
        if (!(std::abs(g) > tol * std::sqrt(a * b))) continue;  // orthogonal already (or a zero column)
        rotated = true;
        const Scalar zeta = (b - a) / (Scalar(2) * g);
        const Scalar t = (zeta >= Scalar(0) ? Scalar(1) : Scalar(-1)) / (std::abs(zeta) + std::sqrt(Scalar(1) + zeta * zeta));
        const Scalar c = Scalar(1) / std::sqrt(Scalar(1) + t * t), s = c * t;
        for (int r = 0; r < M; ++r) {
          const Scalar wi = W(r, i), wj = W(r, j);
          W(r, i) = c * wi - s * wj;
          W(r, j) = s * wi + c * wj;
        }
        for (int r = 0; r < N; ++r) {
          const Scalar vi = V(r, i), vj = V(r, j);
          V(r, i) = c * vi - s * vj;
          V(r, j) = s * vi + c * vj;
        }
      }
    }
    if (!rotated) return;
  }
}

/// Which of the N singular values σ² (`s2`) to keep: the `rank` largest when rank ≥ 0, else those
/// with σ ≥ threshold·σ_max. Writes a 0/1 mask and returns the count.
template <class Scalar, int N>
inline int keptSingularValues(const Eigen::Matrix<Scalar, N, 1>& s2, Scalar relative_threshold, int rank,
                              Eigen::Matrix<Scalar, N, 1>& keep) noexcept {
  keep.setZero();
  const Scalar s2max = s2.maxCoeff();
  if (rank < 0) {
    int r = 0;
    const Scalar cut = relative_threshold * relative_threshold * s2max;
    for (int i = 0; i < N; ++i) {
      if (s2(i) >= cut && s2(i) > Scalar(0)) {
        keep(i) = Scalar(1);
        ++r;
      }
    }
    return r;
  }
  const int r = rank < N ? rank : N;
  for (int k = 0; k < r; ++k) {  // N ≤ 6: pick the largest remaining r times
    int best = -1;
    for (int i = 0; i < N; ++i) {
      if (keep(i) == Scalar(0) && s2(i) > Scalar(0) && (best < 0 || s2(i) > s2(best))) best = i;
    }
    if (best < 0) return k;
    keep(best) = Scalar(1);
  }
  return r;
}

}  // namespace detail

/// The truncated Moore–Penrose pseudo-inverse of a fixed-size R×6 matrix (one-sided Jacobi SVD on the
/// thin side, no heap).
/// @param L R×6
/// @param relative_threshold drop σ_i < threshold·σ_max
/// @param rank ≥ 0: keep exactly `rank` singular values (overrides the threshold)
/// @param[out] L_pinv 6×R; untouched unless `kOk`
/// @param[out] rank_used the rank kept (may be nullptr)
/// @return `kNonFiniteInput`, `kRankDeficient` when L is zero
template <class Scalar, int R>
[[nodiscard]] inline Status pseudoInverse(const Eigen::Matrix<Scalar, R, 6>& L, Scalar relative_threshold, int rank,
                                          Eigen::Matrix<Scalar, 6, R>& L_pinv, int* rank_used = nullptr) noexcept {
  static_assert(R > 0, "fixed-size interaction matrices only");
  if (!core::allFinite(L)) return Status::kNonFiniteInput;
  constexpr int kThin = R < 6 ? R : 6;
  constexpr int kTall = R < 6 ? 6 : R;
  // Orthogonalise the columns of Lᵀ (R ≤ 6) or of L (R > 6): A·V = W, σ_i = ‖W_i‖, and
  // L⁺ = Σ_kept W_i·V_iᵀ/σ_i² (R ≤ 6) or Σ_kept V_i·W_iᵀ/σ_i² (R > 6).
  Eigen::Matrix<Scalar, kTall, kThin> W;
  if constexpr (R <= 6) {
    W = L.transpose();
  } else {
    W = L;
  }
  Eigen::Matrix<Scalar, kThin, kThin> V;
  detail::oneSidedJacobi(W, V);
  const Eigen::Matrix<Scalar, kThin, 1> s2 = W.colwise().squaredNorm().transpose();
  if (!(s2.maxCoeff() > Scalar(0))) return Status::kRankDeficient;
  Eigen::Matrix<Scalar, kThin, 1> keep;
  const int r = detail::keptSingularValues(s2, relative_threshold, rank, keep);
  const Eigen::Matrix<Scalar, kThin, 1> inv = (keep.array() / s2.array().max(std::numeric_limits<Scalar>::min())).matrix();
  if constexpr (R <= 6) {
    L_pinv.noalias() = W * inv.asDiagonal() * V.transpose();
  } else {
    L_pinv.noalias() = V * inv.asDiagonal() * W.transpose();
  }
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

/// ξ = −λ·L⁺·e for one point seen by both cameras, with L⁺ the pseudo-inverse truncated to the rank
/// the structure gives (3): no threshold decides whether a noise-made fourth singular value is
/// inverted. `options.rank` ≥ 0 still overrides (a caller who wants rank 4 asks for it);
/// `options.relative_threshold` is not used.
/// @return as the generic `ibvsVelocity`
template <class Scalar>
[[nodiscard]] inline Status ibvsVelocity(const StereoPointInteraction<Scalar>& L, const Eigen::Matrix<Scalar, 4, 1>& e,
                                         const LawOptions<Scalar>& options, core::Twist<Scalar>& xi,
                                         int* rank_used = nullptr) noexcept {
  LawOptions<Scalar> structured = options;
  if (structured.rank < 0) structured.rank = StereoPointInteraction<Scalar>::kRank;
  return ibvsVelocity(static_cast<const Eigen::Matrix<Scalar, 4, 6>&>(L), e, structured, xi, rank_used);
}

namespace detail {

/// J⁺·e for one point seen by both cameras: J (4×3) is the derivative of the four normalised
/// coordinates with respect to the point P in the left-camera frame; J⁺·e is the point velocity
/// that best explains the image error e (a 3×3 LDLᵀ solve of the normal equations).
template <class Scalar>
[[nodiscard]] inline Status stereoPointPinv(const Eigen::Matrix<Scalar, 3, 1>& P_left, const Eigen::Matrix<Scalar, 4, 1>& e,
                                            const core::Isometry3<Scalar>& T_R_L,
                                            Eigen::Matrix<Scalar, 3, 1>& pdot) noexcept {
  if (!core::allFinite(P_left, e) || !core::allFinite(T_R_L)) return Status::kNonFiniteInput;
  const Eigen::Matrix<Scalar, 3, 1> P_right = T_R_L * P_left;
  if (!(P_left.z() > Scalar(0)) || !(P_right.z() > Scalar(0))) return Status::kInvalidArgument;
  Eigen::Matrix<Scalar, 4, 3> J;
  const Scalar izl = Scalar(1) / P_left.z(), izr = Scalar(1) / P_right.z();
  J.template topRows<2>() << izl, Scalar(0), -P_left.x() * izl * izl, Scalar(0), izl, -P_left.y() * izl * izl;
  Eigen::Matrix<Scalar, 2, 3> Jr;
  Jr << izr, Scalar(0), -P_right.x() * izr * izr, Scalar(0), izr, -P_right.y() * izr * izr;
  J.template bottomRows<2>().noalias() = Jr * T_R_L.linear();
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
/// @param T_R_L left-camera to right-camera transform
/// @param gain λ [1/s]
/// @param[out] xi_left twist of the rig in the left-camera frame; zero on failure
/// @return `kInvalidArgument` if the point is not in front of both cameras, `kNonFiniteInput`,
///         `kSingular` if J is rank-deficient
template <class Scalar>
[[nodiscard]] inline Status stereoPointVelocity(const Eigen::Matrix<Scalar, 3, 1>& P_left,
                                                const Eigen::Matrix<Scalar, 4, 1>& e,
                                                const core::Isometry3<Scalar>& T_R_L, Scalar gain,
                                                core::Twist<Scalar>& xi_left) noexcept {
  xi_left.setZero();
  if (!core::allFinite(gain)) return Status::kNonFiniteInput;
  Eigen::Matrix<Scalar, 3, 1> pdot;
  const Status s = detail::stereoPointPinv(P_left, e, T_R_L, pdot);  // J⁺·e: the point velocity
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
/// @param T_R_L left-camera to right-camera transform
/// @param gain λ [1/s]
/// @param[out] v_left commanded tip velocity in the left-camera frame [m/s]; zero on failure
/// @return as `stereoPointVelocity`
/// @see [Paper] §3.2 eq. (17), (18)
template <class Scalar>
[[nodiscard]] inline Status stereoPointMotion(const Eigen::Matrix<Scalar, 3, 1>& P_left, const Eigen::Matrix<Scalar, 4, 1>& e,
                                              const core::Isometry3<Scalar>& T_R_L, Scalar gain,
                                              Eigen::Matrix<Scalar, 3, 1>& v_left) noexcept {
  v_left.setZero();
  if (!core::allFinite(gain)) return Status::kNonFiniteInput;
  Eigen::Matrix<Scalar, 3, 1> pdot;
  const Status s = detail::stereoPointPinv(P_left, e, T_R_L, pdot);
  if (s != Status::kOk) return s;
  v_left = -gain * pdot;
  return Status::kOk;
}

}  // namespace fulcrum::vision
