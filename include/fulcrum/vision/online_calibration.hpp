/// @file
/// On-line corrections of a servo's model from the tool's own observations ([Paper] §3.2 names the
/// error sources; these two are the ones that break the loop when they are large):
///
/// - `StereoRotationRefiner`: the stereo extrinsic *rotation*, refined from the tool's image points and
///   its depth from the kinematic chain. A rotation error of the right camera shifts every right
///   image point by a depth-independent homography, so a few degrees of it turn triangulated depth
///   into nonsense (at a 5.5 mm baseline and 8 cm the disparity is 4°): with 5° the triangulated depth
///   is off by a factor 0.2–1.5, or the rays meet behind the cameras.
/// - `RegistrationEstimator`: the camera-to-robot (hand–eye) registration, re-estimated from pairs
///   (tool tip from the kinematic chain, tool tip triangulated) by `Eigen::umeyama`.
///
/// Both keep a fixed number of observations (no heap), and every member is `noexcept`.
#pragma once

#include <array>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "fulcrum/core/finite.hpp"
#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/rotation.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/core/twist.hpp"
#include "fulcrum/vision/camera.hpp"

namespace fulcrum::vision {

/// Options of `StereoRotationRefiner`.
template <class Scalar>
struct StereoRefinerOptions {
  /// σ of the Gaussian prior on the correction [rad] (the calibration is believed to within ~3°).
  Scalar prior_angle = Scalar(0.05);
  /// σ of one right-image residual [normalised coordinates]; it is dominated by the chain's depth
  /// error (10 % of the depth is ~7e-3 at a 5.5 mm baseline and 8 cm), not by pixel noise.
  Scalar image_sigma = Scalar(5e-3);
  /// A new observation is stored once the tool has moved this far from the last stored one [m].
  Scalar min_motion = Scalar(5e-4);
  /// A correction larger than this is refused and the previous one kept [rad].
  Scalar max_angle = Scalar(0.2);
  /// An observation whose chain point lies farther than this off the observed left ray is refused
  /// [rad]: a chain that far off in direction (a registration error of tens of degrees) says nothing
  /// reliable about depth either. The paper-level errors (3°, 4 mm at 8 cm) stay below 0.1 rad.
  Scalar max_ray_angle = Scalar(0.15);
};

/// Refines the rotation of the right camera of a stereo model about its own centre,
/// T_R_L' = [δR·R, δR·t], from observations of one point (the tool tip) whose depth is known from
/// elsewhere (the kinematic chain):
///
///   min over δ  Σᵢ ‖π(δR·(R·Pᵢ + t)) − x_Rᵢ‖² / σ² + ‖δ‖² / σ_p²,   δR = exp([δ]×),
///
/// with Pᵢ = Zᵢ·(x_Lᵢ, y_Lᵢ, 1) the point on the left ray at the chain's depth Zᵢ (the left camera
/// defines the frame and its ray is trusted; the chain gives the distance along it), π the
/// projection to normalised coordinates and x_Rᵢ the measured right point. Three Gauss–Newton steps
/// from the last estimate per new observation, over the last `Capacity` observations.
///
/// What it can and cannot see: the rotations that shift right points along the epipolar lines (the
/// ones that change depth) are fixed by the chain's depth, so the refined rig triangulates depth
/// consistent with the chain (its registration error included); a rotation about a point's own ray
/// is seen only as the tool moves across the image, and stays at the prior until then.
template <class Scalar, int Capacity = 64>
class StereoRotationRefiner {
  static_assert(Capacity >= 1, "keep at least one observation");

 public:
  /// @param T_R_L the stereo model's left-to-right transform (the calibration as given)
  /// @param options priors and thresholds
  /// @throws InvalidInput naming the item for a non-finite transform or a non-positive option
  explicit StereoRotationRefiner(const core::Isometry3<Scalar>& T_R_L, const StereoRefinerOptions<Scalar>& options = {})
      : T_model_(T_R_L), T_refined_(T_R_L), options_(options) {
    if (!core::allFinite(T_R_L.matrix())) throw InvalidInput("StereoRotationRefiner.T_R_L", "must be finite");
    auto positive = [](Scalar x) { return std::isfinite(x) && x > Scalar(0); };
    if (!positive(options.prior_angle)) throw InvalidInput("StereoRefinerOptions.prior_angle", "must be finite and > 0");
    if (!positive(options.image_sigma)) throw InvalidInput("StereoRefinerOptions.image_sigma", "must be finite and > 0");
    if (!(std::isfinite(options.min_motion) && options.min_motion >= Scalar(0)))
      throw InvalidInput("StereoRefinerOptions.min_motion", "must be finite and >= 0");
    if (!positive(options.max_angle)) throw InvalidInput("StereoRefinerOptions.max_angle", "must be finite and > 0");
    if (!positive(options.max_ray_angle)) throw InvalidInput("StereoRefinerOptions.max_ray_angle", "must be finite and > 0");
  }

  /// Adds one observation and refines.
  /// @param P_left the tool tip in the left-camera frame from the chain [m] (only its depth is used)
  /// @param x_left, x_right the tool tip's undistorted normalised coordinates in both images
  /// @return `kOk` (stored and refined); `kStale` (the tool has not moved `min_motion` since the last
  ///         stored observation: nothing changes); `kNonFiniteInput`; `kInvalidArgument` (a point
  ///         not in front of the left camera); `kOutOfRange` (the chain point is more than
  ///         `max_ray_angle` off the left ray: not used); `kNotConverged` (the step would exceed
  ///         `max_angle`: the observation is dropped, the previous correction kept)
  [[nodiscard]] Status add(const Vector3<Scalar>& P_left, const Vector2<Scalar>& x_left, const Vector2<Scalar>& x_right) noexcept {
    if (!core::allFinite(P_left, x_left, x_right)) return Status::kNonFiniteInput;
    if (!(P_left.z() > Scalar(0))) return Status::kInvalidArgument;
    const Vector3<Scalar> ray(x_left.x(), x_left.y(), Scalar(1));
    if (!(ray.cross(P_left).norm() <= std::sin(options_.max_ray_angle) * ray.norm() * P_left.norm())) return Status::kOutOfRange;
    const Vector3<Scalar> P = P_left.z() * ray;
    if (count_ > 0 && (P - last_).norm() < options_.min_motion) return Status::kStale;
    const Observation previous = obs_[next_];
    obs_[next_] = Observation{P, x_right};
    const int previous_count = count_;
    next_ = (next_ + 1) % Capacity;
    if (count_ < Capacity) ++count_;
    Vector3<Scalar> d = delta_;
    core::Matrix3<Scalar> dR;
    bool ok = true;
    for (int it = 0; it < 3 && ok; ++it) {
      ok = core::expSO3(d, dR) == Status::kOk;
      if (ok) d -= step(dR, d);
    }
    ok = ok && core::allFinite(d) && d.norm() <= options_.max_angle && core::expSO3(d, dR) == Status::kOk;
    if (!ok) {  // undo: the estimate stays
      next_ = (next_ + Capacity - 1) % Capacity;
      obs_[next_] = previous;
      count_ = previous_count;
      return Status::kNotConverged;
    }
    last_ = P;
    delta_ = d;
    T_refined_.linear() = dR * T_model_.linear();
    T_refined_.translation() = dR * T_model_.translation();
    return Status::kOk;
  }

  /// The refined left-to-right transform (the model's until the first observation).
  [[nodiscard]] const core::Isometry3<Scalar>& refined() const noexcept { return T_refined_; }
  /// The correction δ as a rotation vector [rad] (δR = exp([δ]×) applied on the right camera's side).
  [[nodiscard]] const Vector3<Scalar>& correction() const noexcept { return delta_; }
  /// Observations kept.
  [[nodiscard]] int count() const noexcept { return count_; }
  /// Forgets the observations and the correction.
  void reset() noexcept {
    count_ = 0;
    next_ = 0;
    delta_.setZero();
    T_refined_ = T_model_;
  }

 private:
  struct Observation {
    Vector3<Scalar> P = Vector3<Scalar>::Zero();
    Vector2<Scalar> x_right = Vector2<Scalar>::Zero();
  };

  // One Gauss–Newton step of the prior-weighted problem at d, dR = exp([d]×) (the Jacobian of δR·Q
  // taken as −[δR·Q]×, exact at d = 0; the residuals are exact, so the fixed point is the minimiser).
  Vector3<Scalar> step(const core::Matrix3<Scalar>& dR, const Vector3<Scalar>& d) const noexcept {
    const Scalar wp = Scalar(1) / (options_.prior_angle * options_.prior_angle);
    const Scalar wi = Scalar(1) / (options_.image_sigma * options_.image_sigma);
    core::Matrix3<Scalar> H = wp * core::Matrix3<Scalar>::Identity();
    Vector3<Scalar> g = wp * d;
    for (int i = 0; i < count_; ++i) {
      const Vector3<Scalar> Q = dR * (T_model_.linear() * obs_[i].P + T_model_.translation());
      if (!(Q.z() > Scalar(0))) continue;
      const Scalar iz = Scalar(1) / Q.z();
      Eigen::Matrix<Scalar, 2, 3> Jp;
      Jp << iz, Scalar(0), -Q.x() * iz * iz, Scalar(0), iz, -Q.y() * iz * iz;
      const Eigen::Matrix<Scalar, 2, 3> J = -Jp * core::hat(Q);
      const Vector2<Scalar> r(Q.x() * iz - obs_[i].x_right.x(), Q.y() * iz - obs_[i].x_right.y());
      H.noalias() += wi * J.transpose() * J;
      g.noalias() += wi * J.transpose() * r;
    }
    return H.ldlt().solve(g);
  }

  core::Isometry3<Scalar> T_model_;
  core::Isometry3<Scalar> T_refined_;
  StereoRefinerOptions<Scalar> options_;
  std::array<Observation, Capacity> obs_{};
  int count_ = 0;
  int next_ = 0;
  Vector3<Scalar> last_ = Vector3<Scalar>::Zero();
  Vector3<Scalar> delta_ = Vector3<Scalar>::Zero();
};

/// Options of `RegistrationEstimator`.
template <class Scalar>
struct RegistrationOptions {
  int min_pairs = 3;                    ///< fewer stored pairs: `kNotReady`
  Scalar min_spread = Scalar(0);        ///< stored chain tips closer than this (RMS about their mean) to each other: `kNotReady` [m]
  Scalar min_motion = Scalar(5e-4);     ///< a new pair is stored once the chain's tip moved this far [m]
  /// Half-width of the prior's virtual pairs [m]: six pairs at ±a along each axis about both centroids
  /// keep the rotation at the prior (no correction) in the directions the pairs do not determine —
  /// tips on one line leave the rotation about that line free — and make a compact cloud of pairs
  /// (a few millimetres) a translation: its rotation would be noise. Small against a real spread.
  Scalar prior_spread = Scalar(0.005);
};

/// Re-estimates a rigid registration from point pairs: T such that P_observed ≈ T·P_model, by
/// `Eigen::umeyama` (least squares, proper rotation, no scale) over the last `Capacity` pairs.
/// In the servo the model points are the tool tip from the kinematic chain in the camera frame the
/// chain believes, the observed ones the tip triangulated by the stereo model; T is then the
/// correction of the hand–eye registration.
///
/// No heap: the pairs sit in fixed 3×(Capacity + 6) matrices, the unused columns filled with the
/// centroids (a pair at both means changes neither the means nor the cross-covariance, so the fit is
/// the fit of the stored pairs), and six virtual pairs ±a·e_k about the centroids act as a prior
/// towards no rotation (they add 2a²·I to the cross-covariance and change no mean).
template <class Scalar, int Capacity = 64>
class RegistrationEstimator {
  static_assert(Capacity >= 3, "a rigid fit needs three points");

 public:
  /// @throws InvalidInput naming the option that is out of range
  explicit RegistrationEstimator(const RegistrationOptions<Scalar>& options = {}) : options_(options) {
    if (options.min_pairs < 3 || options.min_pairs > Capacity)
      throw InvalidInput("RegistrationOptions.min_pairs", "must be in [3, capacity]");
    auto nonneg = [](Scalar x) { return std::isfinite(x) && x >= Scalar(0); };
    if (!nonneg(options.min_spread)) throw InvalidInput("RegistrationOptions.min_spread", "must be finite and >= 0");
    if (!nonneg(options.min_motion)) throw InvalidInput("RegistrationOptions.min_motion", "must be finite and >= 0");
    if (!nonneg(options.prior_spread)) throw InvalidInput("RegistrationOptions.prior_spread", "must be finite and >= 0");
  }

  /// Stores a pair.
  /// @return `kOk`; `kStale` (the model point moved less than `min_motion`: not stored); `kNonFiniteInput`
  [[nodiscard]] Status add(const Vector3<Scalar>& P_model, const Vector3<Scalar>& P_observed) noexcept {
    if (!core::allFinite(P_model, P_observed)) return Status::kNonFiniteInput;
    if (count_ > 0 && (P_model - last_).norm() < options_.min_motion) return Status::kStale;
    src_.col(next_) = P_model;
    dst_.col(next_) = P_observed;
    last_ = P_model;
    next_ = (next_ + 1) % Capacity;
    if (count_ < Capacity) ++count_;
    ++added_;
    return Status::kOk;
  }

  /// The rigid fit of the stored pairs.
  /// @param[out] T_observed_model P_observed ≈ T·P_model; untouched unless `kOk`
  /// @param[out] rms RMS residual of the stored pairs [m] (may be nullptr)
  /// @return `kOk`; `kNotReady` (fewer than `min_pairs`, or a spread below `min_spread`);
  ///         `kSingular` (a degenerate fit)
  [[nodiscard]] Status estimate(core::Isometry3<Scalar>& T_observed_model, Scalar* rms = nullptr) const noexcept {
    if (count_ < options_.min_pairs) return Status::kNotReady;
    const auto src = src_.leftCols(count_), dst = dst_.leftCols(count_);
    const Vector3<Scalar> ms = src.rowwise().mean(), md = dst.rowwise().mean();
    const Scalar spread = std::sqrt((src.colwise() - ms).squaredNorm() / static_cast<Scalar>(count_));
    if (!(spread >= options_.min_spread)) return Status::kNotReady;
    Points s, d;
    s.template leftCols<Capacity>() = src_;
    d.template leftCols<Capacity>() = dst_;
    for (int i = count_; i < Capacity; ++i) {
      s.col(i) = ms;
      d.col(i) = md;
    }
    const Scalar a = options_.prior_spread;
    for (int k = 0; k < 3; ++k) {
      s.col(Capacity + 2 * k) = ms + a * Vector3<Scalar>::Unit(k);
      s.col(Capacity + 2 * k + 1) = ms - a * Vector3<Scalar>::Unit(k);
      d.col(Capacity + 2 * k) = md + a * Vector3<Scalar>::Unit(k);
      d.col(Capacity + 2 * k + 1) = md - a * Vector3<Scalar>::Unit(k);
    }
    const Eigen::Matrix<Scalar, 4, 4> M = Eigen::umeyama(s, d, false);
    if (!core::allFinite(M) || !(M.template topLeftCorner<3, 3>().determinant() > Scalar(0.5))) return Status::kSingular;
    core::Isometry3<Scalar> T = core::Isometry3<Scalar>::Identity();
    T.linear() = M.template topLeftCorner<3, 3>();
    T.translation() = M.template topRightCorner<3, 1>();
    if (rms != nullptr) {
      Scalar sum = 0;
      for (int i = 0; i < count_; ++i) sum += (T * Vector3<Scalar>(src_.col(i)) - dst_.col(i)).squaredNorm();
      *rms = std::sqrt(sum / static_cast<Scalar>(count_));
    }
    T_observed_model = T;
    return Status::kOk;
  }

  /// Pairs kept.
  [[nodiscard]] int count() const noexcept { return count_; }
  /// Pairs stored since construction or `reset` (a caller can tell whether a new estimate has news).
  [[nodiscard]] long added() const noexcept { return added_; }
  /// Forgets the pairs.
  void reset() noexcept {
    count_ = 0;
    next_ = 0;
    added_ = 0;
  }

 private:
  using Points = Eigen::Matrix<Scalar, 3, Capacity + 6>;
  RegistrationOptions<Scalar> options_;
  Eigen::Matrix<Scalar, 3, Capacity> src_ = Eigen::Matrix<Scalar, 3, Capacity>::Zero();
  Eigen::Matrix<Scalar, 3, Capacity> dst_ = Eigen::Matrix<Scalar, 3, Capacity>::Zero();
  int count_ = 0;
  int next_ = 0;
  long added_ = 0;
  Vector3<Scalar> last_ = Vector3<Scalar>::Zero();
};

}  // namespace fulcrum::vision
