/// @file
/// `RecursiveLeastSquares<Scalar, N>`: the one recursive least-squares step of the haptics module,
/// with exponential forgetting and a covariance bound. The incision identifier (eq. 23) and the
/// adaptive contact models (Kelvin–Voigt, Hunt–Crossley, with surface re-location) are built on it;
/// for a model that is not linear in its parameters the same step with the model's Jacobian as the
/// regressor is the extended Kalman filter of a constant parameter vector.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "fulcrum/core/status.hpp"

namespace fulcrum::haptics {

/// Recursive least squares with forgetting factor λ on N parameters:
///
///     e = y − φᵀθ,   g = Pφ / (λ + φᵀPφ),   θ ← θ + g·e,   P ← (P − g·(Pφ)ᵀ) / λ,
///
/// where P is not divided by λ while its trace is at or above `max_trace` (no wind-up when the data
/// do not excite every parameter). A parameter whose row and column of P are zero is frozen: its
/// gain is zero. noexcept, fixed size, allocation-free.
/// @tparam Scalar float or double
/// @tparam N the number of parameters
template <class Scalar, int N>
class RecursiveLeastSquares {
 public:
  using Vector = Eigen::Matrix<Scalar, N, 1>;  ///< θ, φ
  using Matrix = Eigen::Matrix<Scalar, N, N>;  ///< P

  /// A zero estimate with zero covariance (every parameter frozen until `reset`).
  RecursiveLeastSquares() noexcept {
    theta_.setZero();
    P_.setZero();
  }
  /// @param theta the initial estimate θ₀
  /// @param P the initial covariance P₀ (symmetric, positive semi-definite)
  /// @param forgetting λ ∈ (0, 1] (the caller validates)
  /// @param max_trace the covariance bound (the caller validates)
  RecursiveLeastSquares(const Vector& theta, const Matrix& P, Scalar forgetting, Scalar max_trace) noexcept
      : theta_(theta), P_(P), lambda_(forgetting), max_trace_(max_trace) {}

  /// One step from the a-priori residual e = y − φᵀθ (the EKF form: φ the model's Jacobian, e the
  /// measurement minus the model's prediction).
  /// @return `kNonFiniteInput` when φ or e is not finite or the step would make θ or P non-finite
  ///         (nothing changes)
  [[nodiscard]] core::Status correct(const Vector& phi, Scalar e) noexcept {
    if (!phi.allFinite() || !std::isfinite(e)) return core::Status::kNonFiniteInput;
    const Vector Pphi = P_ * phi;
    const Scalar denom = lambda_ + phi.dot(Pphi);
    const Vector gain = Pphi / denom;
    const Vector theta = theta_ + gain * e;
    Matrix P = P_ - gain * Pphi.transpose();
    P = Scalar(0.5) * (P + P.transpose());  // keep it symmetric against rounding
    if (P.trace() < max_trace_) P /= lambda_;
    if (!theta.allFinite() || !P.allFinite()) return core::Status::kNonFiniteInput;
    theta_ = theta;
    P_ = P;
    return core::Status::kOk;
  }
  /// One step of the linear model y = φᵀθ.
  /// @return as `correct`
  [[nodiscard]] core::Status update(const Vector& phi, Scalar y) noexcept { return correct(phi, y - phi.dot(theta_)); }

  /// Replaces the estimate (e.g. after a detected change); the covariance is kept.
  void setEstimate(const Vector& theta) noexcept { theta_ = theta; }
  /// Replaces the covariance (e.g. back to the prior after a detected change).
  void setCovariance(const Matrix& P) noexcept { P_ = P; }

  /// θ.
  [[nodiscard]] const Vector& estimate() const noexcept { return theta_; }
  /// P.
  [[nodiscard]] const Matrix& covariance() const noexcept { return P_; }
  /// λ.
  [[nodiscard]] Scalar forgetting() const noexcept { return lambda_; }

 private:
  Vector theta_;
  Matrix P_;
  Scalar lambda_ = Scalar(1), max_trace_ = Scalar(0);
};

}  // namespace fulcrum::haptics
