/// @file
/// The incision force model of [Paper] §4.1.2 eq. (23) and its identification: batch linear least
/// squares with parameter standard errors, and recursive least squares with exponential forgetting
/// for on-line adaptation (loop code: noexcept, fixed size, allocation-free).
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/QR>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/haptics/recursive_least_squares.hpp"

namespace fulcrum::haptics {

/// Parameters of eq. (23), f = ε·(r − r₀) + τ·ṙ·(r − r₀) + m·g.
template <class Scalar>
struct IncisionForceParams {
  Scalar stiffness = Scalar(0);  ///< ε [N/m]: the Hookean resistance of the material ahead of the blade
  Scalar friction = Scalar(0);   ///< τ [N·s/m²]: viscous friction, proportional to speed and cut length
  Scalar weight = Scalar(0);     ///< m·g [N]: the scalpel's weight along the measured axis

  /// The parameters as the vector θ = (ε, τ, m g) of the regression f = φᵀθ.
  [[nodiscard]] Eigen::Matrix<Scalar, 3, 1> vector() const noexcept { return {stiffness, friction, weight}; }
  /// From θ = (ε, τ, m g).
  [[nodiscard]] static IncisionForceParams fromVector(const Eigen::Matrix<Scalar, 3, 1>& theta) noexcept {
    return {theta(0), theta(1), theta(2)};
  }
};

/// The regressor of eq. (23): φ = (r − r₀, ṙ·(r − r₀), 1), so that f = φᵀθ.
/// @param r scalpel position along the cut [m]
/// @param r_dot its speed [m/s]
/// @param r0 where the incision started [m]
template <class Scalar>
[[nodiscard]] Eigen::Matrix<Scalar, 3, 1> incisionRegressor(Scalar r, Scalar r_dot, Scalar r0) noexcept {
  const Scalar d = r - r0;
  return {d, r_dot * d, Scalar(1)};
}

/// Eq. (23): the cutting force on the scalpel in the second stage of the incision (after the blade
/// has pierced the surface), along the cut direction.
/// @tparam Scalar float or double
/// @see [Paper] §4.1.2 eq. (23)
template <class Scalar>
class IncisionForceModel {
 public:
  /// @param params ε, τ, m g (finite; ε and τ non-negative)
  /// @param r0 the incision's start position [m]
  /// @throws InvalidInput for non-finite or negative parameters
  explicit IncisionForceModel(IncisionForceParams<Scalar> params = {}, Scalar r0 = Scalar(0)) : params_(params), r0_(r0) {
    if (!std::isfinite(params.stiffness) || !(params.stiffness >= Scalar(0))) throw InvalidInput("stiffness ε", "must be finite and non-negative");
    if (!std::isfinite(params.friction) || !(params.friction >= Scalar(0))) throw InvalidInput("friction τ", "must be finite and non-negative");
    if (!std::isfinite(params.weight)) throw InvalidInput("weight m g", "must be finite");
    if (!std::isfinite(r0)) throw InvalidInput("r0", "must be finite");
  }

  /// f of eq. (23) at position r and speed ṙ. noexcept, allocation-free.
  /// @param r scalpel position along the cut [m]
  /// @param r_dot its speed [m/s]
  /// @param[out] f force [N]; untouched unless `kOk`
  /// @return `kNonFiniteInput` for a non-finite r or ṙ (or a result that overflows)
  [[nodiscard]] core::Status force(Scalar r, Scalar r_dot, Scalar& f) const noexcept {
    if (!std::isfinite(r) || !std::isfinite(r_dot)) return core::Status::kNonFiniteInput;
    const Scalar value = incisionRegressor(r, r_dot, r0_).dot(params_.vector());
    if (!std::isfinite(value)) return core::Status::kNonFiniteInput;
    f = value;
    return core::Status::kOk;
  }

  /// The parameters.
  [[nodiscard]] const IncisionForceParams<Scalar>& params() const noexcept { return params_; }
  /// The start position r₀ [m].
  [[nodiscard]] Scalar start() const noexcept { return r0_; }

 private:
  IncisionForceParams<Scalar> params_;
  Scalar r0_;
};

/// One recorded sample of an incision experiment.
template <class Scalar>
struct IncisionSample {
  Scalar r = Scalar(0);      ///< scalpel position along the cut [m]
  Scalar r_dot = Scalar(0);  ///< its speed [m/s]
  Scalar f = Scalar(0);      ///< measured force along the cut [N]
};

/// What batch identification found.
template <class Scalar>
struct IncisionFit {
  IncisionForceParams<Scalar> params;          ///< ε, τ, m g
  IncisionForceParams<Scalar> standard_error;  ///< their standard errors (σ̂·√diag((ΦᵀΦ)⁻¹))
  Scalar rms_residual = Scalar(0);             ///< √(RSS / N) [N]
  std::size_t samples = 0;                     ///< N
};

/// Batch linear least squares of eq. (23)'s parameters from recorded (r, ṙ, f) samples: θ minimises
/// ‖Φθ − f‖² (column-pivoting Householder QR on the N×3 regressor — better conditioned than the
/// normal equations), with standard errors from σ̂² (ΦᵀΦ)⁻¹, σ̂² = RSS/(N − 3). Setup-time.
/// @param samples at least 4 finite samples from the second stage
/// @param r0 the incision's start position [m]
/// @throws InvalidInput for fewer than 4 samples, a non-finite sample (named by index), or data that
///         cannot separate the parameters (rank < 3: e.g. a constant speed makes ṙ·(r − r₀) a multiple
///         of r − r₀ — vary the speed during the experiment)
template <class Scalar>
[[nodiscard]] IncisionFit<Scalar> identifyIncisionForce(const std::vector<IncisionSample<Scalar>>& samples, Scalar r0) {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, 3>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  const auto n = static_cast<Eigen::Index>(samples.size());
  if (n < 4) throw InvalidInput("incision samples", "need at least 4, got " + std::to_string(n));
  if (!std::isfinite(r0)) throw InvalidInput("r0", "must be finite");
  Matrix phi(n, 3);
  Vector f(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const IncisionSample<Scalar>& s = samples[static_cast<std::size_t>(k)];
    if (!std::isfinite(s.r) || !std::isfinite(s.r_dot) || !std::isfinite(s.f)) {
      throw InvalidInput("incision sample " + std::to_string(k), "is not finite");
    }
    phi.row(k) = incisionRegressor(s.r, s.r_dot, r0).transpose();
    f(k) = s.f;
  }
  // Scale the columns to unit norm so the rank decision does not depend on units.
  const Eigen::Matrix<Scalar, 3, 1> scale = phi.colwise().norm().transpose();
  for (int c = 0; c < 3; ++c) {
    if (!(scale(c) > Scalar(0))) throw InvalidInput("incision samples", "do not excite the model (a zero regressor column)");
  }
  const Matrix scaled = phi * scale.cwiseInverse().asDiagonal();
  Eigen::ColPivHouseholderQR<Matrix> qr(scaled);
  qr.setThreshold(Scalar(1e3) * std::numeric_limits<Scalar>::epsilon());
  if (qr.rank() < 3) {
    throw InvalidInput("incision samples", "cannot separate ε, τ and m g (rank " + std::to_string(qr.rank()) +
                                               " < 3): vary the cutting speed and position during the experiment");
  }
  const Eigen::Matrix<Scalar, 3, 1> theta = qr.solve(f).cwiseQuotient(scale);
  const Vector residual = f - phi * theta;
  const Scalar rss = residual.squaredNorm();
  // (ΦᵀΦ)⁻¹ = D⁻¹ (ΦₛᵀΦₛ)⁻¹ D⁻¹ with Φₛ = Φ D⁻¹ = Q R Pᵀ: (ΦₛᵀΦₛ)⁻¹ = P R⁻¹ R⁻ᵀ Pᵀ.
  const Eigen::Matrix<Scalar, 3, 3> R = qr.matrixR().topLeftCorner(3, 3).template triangularView<Eigen::Upper>();
  const Eigen::Matrix<Scalar, 3, 3> Rinv = R.template triangularView<Eigen::Upper>().solve(Eigen::Matrix<Scalar, 3, 3>::Identity());
  Eigen::Matrix<Scalar, 3, 3> cov = qr.colsPermutation() * (Rinv * Rinv.transpose()) * qr.colsPermutation().transpose();
  cov = scale.cwiseInverse().asDiagonal() * cov * scale.cwiseInverse().asDiagonal();
  const Scalar sigma2 = n > 3 ? rss / Scalar(n - 3) : Scalar(0);
  IncisionFit<Scalar> fit;
  fit.params = IncisionForceParams<Scalar>::fromVector(theta);
  fit.standard_error = IncisionForceParams<Scalar>::fromVector((sigma2 * cov.diagonal()).cwiseSqrt());
  fit.rms_residual = std::sqrt(rss / Scalar(n));
  fit.samples = samples.size();
  return fit;
}

/// Options of the recursive identification.
template <class Scalar>
struct RlsOptions {
  Scalar forgetting = Scalar(0.995);          ///< λ ∈ (0, 1]: memory of about 1/(1 − λ) samples (200 at 1 kHz: 0.2 s)
  Scalar initial_covariance = Scalar(1e4);    ///< P₀ = p₀·I on the scaled parameters (large: trust the data, not θ₀)
  Scalar max_covariance_trace = Scalar(1e8);  ///< P is not divided by λ once its trace exceeds this (no wind-up while the data do not excite the model)
  Scalar length_scale = Scalar(0.01);         ///< typical r − r₀ [m]: the regressor is scaled to O(1) so P stays balanced (float too)
  Scalar speed_scale = Scalar(0.01);          ///< typical ṙ [m/s]
  /// Which of (ε, τ, m g) adapt; the others stay at their initial values. Over a memory of 0.2 s the
  /// speed and the cut length barely change, so the data there determine one effective stiffness,
  /// not three parameters: adapt ε alone on-line (θ₀ from `identifyIncisionForce`) unless the
  /// memory spans several speed changes.
  std::array<bool, 3> adapt{true, true, true};
};

/// Recursive least squares with exponential forgetting for eq. (23): θ follows slowly changing tissue
/// (ε, τ) on-line. Each `update` is one 3×3 rank-one step: noexcept, fixed size, allocation-free.
/// The parameter uncertainty is σ̂·√diag(P) with σ̂² an exponentially weighted mean of the a-priori
/// residuals' squares (0 for frozen parameters). With λ = 1 it is recursive batch least squares.
template <class Scalar>
class RecursiveIncisionIdentifier {
 public:
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;  ///< θ, φ
  using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;  ///< P

  /// @param initial θ₀
  /// @param r0 the incision's start position [m]
  /// @param options forgetting factor and covariance bounds
  /// @throws InvalidInput for λ ∉ (0, 1], a non-positive p₀ or trace bound, non-finite θ₀ or r₀
  RecursiveIncisionIdentifier(IncisionForceParams<Scalar> initial, Scalar r0, RlsOptions<Scalar> options = {})
      : options_(options), r0_(r0) {
    if (!(options.forgetting > Scalar(0) && options.forgetting <= Scalar(1))) throw InvalidInput("forgetting λ", "must lie in (0, 1]");
    if (!(options.initial_covariance > Scalar(0)) || !std::isfinite(options.initial_covariance)) {
      throw InvalidInput("initial_covariance", "must be positive and finite");
    }
    if (!(options.max_covariance_trace >= Scalar(3) * options.initial_covariance)) {
      throw InvalidInput("max_covariance_trace", "must be at least 3·initial_covariance");
    }
    const Vector3 theta = initial.vector();
    if (!theta.allFinite() || !std::isfinite(r0)) throw InvalidInput("initial parameters", "must be finite");
    if (!(options.length_scale > Scalar(0)) || !(options.speed_scale > Scalar(0)) || !std::isfinite(options.length_scale) ||
        !std::isfinite(options.speed_scale)) {
      throw InvalidInput("length_scale, speed_scale", "must be positive and finite");
    }
    scale_ = Vector3(options.length_scale, options.length_scale * options.speed_scale, Scalar(1));
    // The scaled parameters θₛ = θ ∘ s, regressor φₛ = φ ∘ s⁻¹; a frozen parameter has zero rows and
    // columns in P, so zero gain.
    Matrix3 P = Matrix3::Zero();
    for (int i = 0; i < 3; ++i) {
      if (options.adapt[static_cast<std::size_t>(i)]) P(i, i) = options.initial_covariance;
    }
    rls_ = RecursiveLeastSquares<Scalar, 3>(theta.cwiseProduct(scale_), P, options.forgetting, options.max_covariance_trace);
  }

  /// One sample. noexcept, allocation-free.
  /// @param r scalpel position along the cut [m]
  /// @param r_dot its speed [m/s]
  /// @param f measured force along the cut [N]
  /// @return `kNonFiniteInput` for a non-finite sample (nothing changes)
  [[nodiscard]] core::Status update(Scalar r, Scalar r_dot, Scalar f) noexcept {
    if (!std::isfinite(r) || !std::isfinite(r_dot) || !std::isfinite(f)) return core::Status::kNonFiniteInput;
    const Vector3 phi = incisionRegressor(r, r_dot, r0_).cwiseQuotient(scale_);
    const Scalar error = f - phi.dot(rls_.estimate());  // a-priori residual
    if (rls_.correct(phi, error) != core::Status::kOk) return core::Status::kNonFiniteInput;
    const Scalar w = Scalar(1) - options_.forgetting;
    noise_ = samples_ == 0 ? error * error : (Scalar(1) - w) * noise_ + w * error * error;
    ++samples_;
    return core::Status::kOk;
  }

  /// The current estimate.
  [[nodiscard]] IncisionForceParams<Scalar> params() const noexcept {
    return IncisionForceParams<Scalar>::fromVector(rls_.estimate().cwiseQuotient(scale_));
  }
  /// Standard deviations of the estimate, σ̂·√diag(P) (σ̂²: the weighted mean squared a-priori residual).
  [[nodiscard]] IncisionForceParams<Scalar> uncertainty() const noexcept {
    return IncisionForceParams<Scalar>::fromVector((noise_ * rls_.covariance().diagonal()).cwiseSqrt().cwiseQuotient(scale_));
  }
  /// The covariance P of the scaled parameters θₛ = (ε·L, τ·L·V, m g), L and V the length and speed
  /// scales.
  [[nodiscard]] const Matrix3& covariance() const noexcept { return rls_.covariance(); }
  /// Samples accepted.
  [[nodiscard]] long samples() const noexcept { return samples_; }

 private:
  RlsOptions<Scalar> options_;
  Scalar r0_;
  Vector3 scale_;
  RecursiveLeastSquares<Scalar, 3> rls_;
  Scalar noise_ = Scalar(0);
  long samples_ = 0;
};

}  // namespace fulcrum::haptics
