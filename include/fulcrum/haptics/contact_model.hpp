/// @file
/// Local contact models for force feedback over a delayed link: Kelvin–Voigt and Hunt–Crossley laws
/// along a contact normal, and `AdaptiveContactModel`, which identifies the law's stiffness, damping,
/// exponent *and the surface's position* on line from the slave's delayed reports, re-locates the
/// surface when a report contradicts the model about contact, and recognises a sudden change of the
/// tissue (a tear, a rupture) with a CUSUM test on the prediction residual and re-bases at once.
/// It is a `ForceModel` for `DelayCompensator` ([Paper] §4, Fig. 7: the local model of the Smith
/// predictor). Everything is noexcept and allocation-free after construction.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/haptics/change_detector.hpp"
#include "fulcrum/haptics/recursive_least_squares.hpp"

namespace fulcrum::haptics {

/// The contact law along the normal, δ = x − s the penetration and δ̇ its rate.
enum class ContactLaw : std::uint8_t {
  kKelvinVoigt,   ///< f = k·δ₀·(δ/δ₀)ⁿ + c·δ̇ (n = 1: the linear spring–damper k·δ + c·δ̇)
  kHuntCrossley,  ///< f = k·δ₀·(δ/δ₀)ⁿ·(1 + λ·δ̇) (Hunt and Crossley 1975; damping vanishes at the surface)
};

/// Parameters of a contact law. The stiffness is the secant stiffness at the reference depth δ₀, so
/// it keeps its units [N/m] and its meaning whatever the exponent.
struct ContactParams {
  ContactLaw law = ContactLaw::kKelvinVoigt;  ///< the law
  double stiffness = 1000.0;                  ///< k: f(δ₀)/δ₀ at rest [N/m] (> 0)
  double damping = 2.0;                       ///< Kelvin–Voigt c [N·s/m]; Hunt–Crossley λ [s/m] (≥ 0)
  double exponent = 1.0;                      ///< n (≥ 1; Kelvin–Voigt: usually 1)
  double reference_depth = 5e-3;              ///< δ₀ [m] (> 0)
  double surface = 0.0;                       ///< s: the surface along the normal [m]; contact for x > s
};

/// Checks a parameter struct.
/// @return `kNonFiniteInput` for a non-finite field, `kInvalidArgument` for k ≤ 0, a negative
///         damping, n < 1 or δ₀ ≤ 0; `kOk` otherwise
[[nodiscard]] inline core::Status validate(const ContactParams& p) noexcept {
  if (!std::isfinite(p.stiffness) || !std::isfinite(p.damping) || !std::isfinite(p.exponent) ||
      !std::isfinite(p.reference_depth) || !std::isfinite(p.surface))
    return core::Status::kNonFiniteInput;
  if (!(p.stiffness > 0.0) || !(p.damping >= 0.0) || !(p.exponent >= 1.0) || !(p.reference_depth > 0.0))
    return core::Status::kInvalidArgument;
  if (p.law != ContactLaw::kKelvinVoigt && p.law != ContactLaw::kHuntCrossley) return core::Status::kInvalidArgument;
  return core::Status::kOk;
}

namespace detail {
// The law's elastic shape g(δ) = δ₀·(δ/δ₀)ⁿ for a penetration δ > 0 (δ itself for n = 1).
inline double contactShape(const ContactParams& p, double d) noexcept {
  return p.exponent == 1.0 ? d : p.reference_depth * std::pow(d / p.reference_depth, p.exponent);
}
// The law for valid parameters and finite x, v: f ≥ 0 (a tissue only pushes).
inline double contactLaw(const ContactParams& p, double x, double v) noexcept {
  const double d = x - p.surface;
  if (!(d > 0.0)) return 0.0;
  const double g = contactShape(p, d);
  const double f = p.law == ContactLaw::kKelvinVoigt ? p.stiffness * g + p.damping * v
                                                     : p.stiffness * g * (1.0 + p.damping * v);
  return std::max(0.0, f);
}
}  // namespace detail

/// The force of a contact law at position x moving at v along the normal.
/// @param p the law (validated here)
/// @param x position along the normal [m] (into the tissue positive)
/// @param v its rate [m/s] (the surface at rest)
/// @param[out] f the force pushing the tool out [N] (≥ 0); untouched unless `kOk`
/// @return as `validate(p)`, or `kNonFiniteInput` for non-finite x or v
[[nodiscard]] inline core::Status contactForce(const ContactParams& p, double x, double v, double& f) noexcept {
  const core::Status s = validate(p);
  if (s != core::Status::kOk) return s;
  if (!std::isfinite(x) || !std::isfinite(v)) return core::Status::kNonFiniteInput;
  f = detail::contactLaw(p, x, v);
  return core::Status::kOk;
}

/// How an `AdaptiveContactModel` learns. The defaults suit soft tissue at 1 kHz reports with a
/// 0.02 N force sensor.
struct ContactAdaptationOptions {
  double forgetting = 0.995;     ///< λ ∈ (0, 1]: a memory of about 1/(1 − λ) reports (200: 0.2 s at 1 kHz)
  double force_noise = 0.02;     ///< σ of the measured force [N] (> 0)
  double model_tolerance = 0.2;  ///< relative model error: a residual is weighed by σ + this·f̂ (≥ 0)
  double contact_force = 0.1;    ///< a report above this [N] shows contact (> 0)
  double min_depth = 2e-4;       ///< reports shallower than this [m] re-locate but do not adapt the law (≥ 0)
  double stiffness_sd = 0.5;     ///< prior standard deviation of ln k (0.5: ±50 %) (≥ 0; 0 freezes k)
  double damping_sd = 2.0;       ///< prior standard deviation of c [N·s/m] or λ [s/m] (≥ 0)
  double surface_sd = 2e-3;      ///< prior standard deviation of s [m] (≥ 0)
  double exponent_sd = 0.0;      ///< prior standard deviation of n (≥ 0; 0: n fixed, the default)
  double max_exponent = 3.0;     ///< n stays in [1, this]
  bool relocate = true;          ///< move the surface to a report that contradicts the model about contact
  /// Until a report has shown contact the rendered surface is the prior's moved `surface_sd` deeper
  /// (the deepest plausible surface): the prior is a guess, and a force rendered from it where the
  /// tissue is not would push the hand (outwards) in free air. The first contact report re-locates
  /// it. On by default: no force in free air whatever the prior. The price, on a prior that was
  /// right: the first contact is felt a round trip after the slave touched (the force then rises
  /// over `rise_cycles`), about 3× the force error of trusting the prior. Off for a surface known
  /// well (e.g. registered by the vision module). docs/haptics.md measures both sides.
  bool confirm_contact = true;
  /// Changes of the estimate that *raise* the force at a fixed position (the surface found
  /// shallower, a stiffer law) reach the rendered law over about this many `predict` cycles (first
  /// order), and only while the command is not withdrawing from contact: raising the force under a
  /// withdrawing hand would return more energy than the hand put in, while a loading hand absorbs
  /// it. Changes that lower the force (a deeper surface, softer or torn tissue) act at once.
  /// 0: at once (still not while withdrawing).
  double rise_cycles = 20.0;
  bool detect_changes = true;    ///< the CUSUM change detector (tear, rupture)
  double change_drift = 1.0;     ///< CUSUM drift κ, in weighted residuals (> 0)
  double change_threshold = 10;  ///< CUSUM threshold h, in weighted residuals (> 0)
  /// The test runs only after this many estimation steps since the start, the last re-location or
  /// the last re-base: a model still converging is wrong by design, not changed (≥ 0).
  double change_warmup = 0;
  /// A detected change re-bases the stiffness on a report at least this deep [m]; on a shallower one
  /// it re-locates the surface instead (near the surface a surface error looks like a stiffness
  /// error) (≥ 0).
  double rebase_min_depth = 1e-3;
};

/// What `AdaptiveContactModel::report` did with a report.
enum class ContactUpdate : std::uint8_t {
  kNone,       ///< free air, as the model predicted (or too shallow to adapt)
  kAdapted,    ///< an estimation step
  kRelocated,  ///< the surface moved to the report (the model was wrong about contact)
  kRebased,    ///< the change detector fired: the stiffness was re-based on the report
};

/// The command of a 1-D contact model: position and rate along the normal.
struct ContactCommand {
  double x = 0.0;  ///< position along the normal [m] (into the tissue positive)
  double v = 0.0;  ///< its rate [m/s]
};

/// A contact law whose parameters follow the slave's reports. Estimation is a recursive
/// least-squares step on θ = (ln k, c or λ, s/L, n) with the law's Jacobian as regressor (an
/// extended Kalman filter with forgetting; L = 1 mm scales the surface), each report weighed by
/// 1/(σ + tol·f̂) and the covariance bounded by the prior's trace. Two rules handle what smooth
/// estimation cannot:
/// - **Re-location**: a report showing contact (f ≥ `contact_force`) where the model predicts
///   (almost) none, or no contact where it predicts some, moves the surface to where the report's
///   force puts it (the law inverted at the current k, c, n).
/// - **Change detection**: a `CusumDetector` on the weighted residual (drift κ, threshold h; after
///   `change_warmup` steps, 0 by default). When it fires, the stiffness is scaled so that the model
///   reproduces the report — on a report deeper than `rebase_min_depth`; on a shallower one the
///   surface is re-located instead — the covariance returns to the prior and the test restarts. A
///   tear to half the stiffness is re-based within a few reports.
/// What the reports change reaches the rendered law (`rendered()`) at once when it lowers the force
/// and over `rise_cycles` when it raises it (not while the command withdraws).
///
/// A `ForceModel` (`Command` = `ContactCommand`, `Force` = a 1-vector): `predict` renders one cycle,
/// `report` adapts. noexcept and allocation-free.
class AdaptiveContactModel {
 public:
  using Command = ContactCommand;              ///< for `DelayCompensator`
  using Force = Eigen::Matrix<double, 1, 1>;   ///< the force along the normal [N]
  using Vector4 = Eigen::Matrix<double, 4, 1>;  ///< θ

  /// @param prior the law and its first parameters (e.g. identified on another specimen)
  /// @param options the estimation
  /// @throws InvalidInput naming an invalid field of either
  explicit AdaptiveContactModel(const ContactParams& prior, const ContactAdaptationOptions& options = {})
      : p_(prior), o_(options) {
    const core::Status s = validate(prior);
    if (s == core::Status::kNonFiniteInput) throw InvalidInput("ContactParams", "every field must be finite");
    if (s != core::Status::kOk)
      throw InvalidInput("ContactParams", "needs stiffness > 0, damping >= 0, exponent >= 1, reference_depth > 0");
    const auto nonneg = [](double v, const char* name) {
      if (!(v >= 0.0) || !std::isfinite(v)) throw InvalidInput(name, "must be finite and >= 0");
    };
    const auto positive = [](double v, const char* name) {
      if (!(v > 0.0) || !std::isfinite(v)) throw InvalidInput(name, "must be finite and > 0");
    };
    if (!(o_.forgetting > 0.0 && o_.forgetting <= 1.0)) throw InvalidInput("ContactAdaptationOptions.forgetting", "must lie in (0, 1]");
    positive(o_.force_noise, "ContactAdaptationOptions.force_noise");
    nonneg(o_.model_tolerance, "ContactAdaptationOptions.model_tolerance");
    positive(o_.contact_force, "ContactAdaptationOptions.contact_force");
    nonneg(o_.min_depth, "ContactAdaptationOptions.min_depth");
    nonneg(o_.stiffness_sd, "ContactAdaptationOptions.stiffness_sd");
    nonneg(o_.damping_sd, "ContactAdaptationOptions.damping_sd");
    nonneg(o_.surface_sd, "ContactAdaptationOptions.surface_sd");
    nonneg(o_.exponent_sd, "ContactAdaptationOptions.exponent_sd");
    if (!(o_.max_exponent >= prior.exponent) || !std::isfinite(o_.max_exponent))
      throw InvalidInput("ContactAdaptationOptions.max_exponent", "must be finite and >= the prior's exponent");
    positive(o_.change_drift, "ContactAdaptationOptions.change_drift");
    positive(o_.change_threshold, "ContactAdaptationOptions.change_threshold");
    nonneg(o_.change_warmup, "ContactAdaptationOptions.change_warmup");
    cusum_ = CusumDetector(CusumOptions{o_.change_drift, o_.change_threshold});
    nonneg(o_.rebase_min_depth, "ContactAdaptationOptions.rebase_min_depth");
    nonneg(o_.rise_cycles, "ContactAdaptationOptions.rise_cycles");
    rise_ = o_.rise_cycles > 0.0 ? 1.0 - std::exp(-1.0 / o_.rise_cycles) : 1.0;
    confirmed_ = !o_.confirm_contact;
    if (!confirmed_) p_.surface += o_.surface_sd;
    shown_ = p_;
    P0_.setZero();
    P0_.diagonal() << o_.stiffness_sd * o_.stiffness_sd, o_.damping_sd * o_.damping_sd,
        (o_.surface_sd / kL) * (o_.surface_sd / kL), o_.exponent_sd * o_.exponent_sd;
    const double trace = P0_.trace();
    rls_ = RecursiveLeastSquares<double, 4>(theta(), P0_, o_.forgetting, trace > 0.0 ? trace : 1.0);
  }

  /// One rendering cycle: advances the rendered law towards the estimate (see `rise_cycles`) and
  /// gives the force for the command. Call it once per haptic cycle.
  /// @param c position and rate along the normal
  /// @param[out] f the force [N] (≥ 0); untouched unless `kOk`
  /// @return `kNonFiniteInput` for a non-finite command (nothing changes)
  [[nodiscard]] core::Status predict(const Command& c, Force& f) noexcept {
    if (!std::isfinite(c.x) || !std::isfinite(c.v)) return core::Status::kNonFiniteInput;
    follow(c);
    f(0) = detail::contactLaw(shown_, c.x, c.v);
    return core::Status::kOk;
  }
  /// The force the rendered law gives for a command, without advancing it.
  /// @return `kNonFiniteInput` for a non-finite command
  [[nodiscard]] core::Status force(const Command& c, double& f) const noexcept {
    if (!std::isfinite(c.x) || !std::isfinite(c.v)) return core::Status::kNonFiniteInput;
    f = detail::contactLaw(shown_, c.x, c.v);
    return core::Status::kOk;
  }

  /// One report from the slave: where it was and what it measured.
  /// @param at the slave's position and rate along the normal when it measured
  /// @param measured the measured force along the normal [N]
  /// @param[out] what what the report changed
  /// @return `kNonFiniteInput` (nothing changes), `kThresholdReached` when the change detector
  ///         fired and the model was re-based, `kOk` otherwise
  [[nodiscard]] core::Status report(const Command& at, double measured, ContactUpdate& what) noexcept {
    if (!std::isfinite(at.x) || !std::isfinite(at.v) || !std::isfinite(measured)) return core::Status::kNonFiniteInput;
    what = ContactUpdate::kNone;
    const core::Status s = step(at, measured, what);
    lower();  // what lowers the force acts at once, before the next predict
    return s;
  }

  /// The estimated parameters (what the reports say now).
  [[nodiscard]] const ContactParams& params() const noexcept { return p_; }
  /// The parameters `predict` renders: the estimate, with force-raising changes still rising.
  [[nodiscard]] const ContactParams& rendered() const noexcept { return shown_; }
  /// True once a report has shown contact (always, without `confirm_contact`).
  [[nodiscard]] bool confirmed() const noexcept { return confirmed_; }

 private:
  // One report's estimation step (see `report`).
  core::Status step(const Command& at, double measured, ContactUpdate& what) noexcept {
    const double predicted = detail::contactLaw(p_, at.x, at.v);
    const bool shows = measured >= o_.contact_force, expects = predicted >= o_.contact_force;
    if (shows) confirmed_ = true;
    if (o_.relocate && ((shows && predicted < 0.5 * o_.contact_force) || (!shows && measured < 0.5 * o_.contact_force && expects))) {
      p_.surface = at.x - depthFor(std::max(measured, 0.0), at.v);
      rls_.setEstimate(theta());
      cusum_.reset();
      since_reset_ = 0;
      ++relocations_;
      what = ContactUpdate::kRelocated;
      return core::Status::kOk;
    }
    const double d = at.x - p_.surface;
    if (!shows || !(d > o_.min_depth)) return core::Status::kOk;
    const double weight = 1.0 / (o_.force_noise + o_.model_tolerance * predicted);
    const double e = measured - predicted;
    residual_ = e * weight;
    if (o_.detect_changes && static_cast<double>(since_reset_) >= o_.change_warmup) {
      if (cusum_.update(residual_) != CusumDetector::Change::kNone) {
        rebase(at, measured, d);
        what = ContactUpdate::kRebased;
        return core::Status::kThresholdReached;
      }
    }
    const Vector4 phi = jacobian(at, d) * weight;
    if (rls_.correct(phi, e * weight) != core::Status::kOk) return core::Status::kOk;  // a step that would not be finite: skipped
    setFrom(rls_.estimate());
    ++adaptations_;
    ++since_reset_;
    what = ContactUpdate::kAdapted;
    return core::Status::kOk;
  }

 public:
  /// The options.
  [[nodiscard]] const ContactAdaptationOptions& options() const noexcept { return o_; }
  /// The last contact report's weighted residual (measured − predicted)/(σ + tol·f̂).
  [[nodiscard]] double residual() const noexcept { return residual_; }
  /// Estimation steps, surface re-locations and change detections so far.
  [[nodiscard]] long adaptations() const noexcept { return adaptations_; }
  [[nodiscard]] long relocations() const noexcept { return relocations_; }  ///< surface re-locations so far
  [[nodiscard]] long changes() const noexcept { return changes_; }          ///< change detections so far

 private:
  static constexpr double kL = 1e-3;  // the surface's scale in θ [m]

  Vector4 theta() const noexcept {
    return Vector4(std::log(p_.stiffness), p_.damping, p_.surface / kL, p_.exponent);
  }
  // θ → parameters, kept in their domain.
  void setFrom(const Vector4& t) noexcept {
    p_.stiffness = std::exp(std::clamp(t(0), -20.0, 30.0));
    p_.damping = std::max(0.0, t(1));
    p_.surface = t(2) * kL;
    p_.exponent = std::clamp(t(3), 1.0, o_.max_exponent);
    rls_.setEstimate(theta());
  }
  // ∂f/∂θ at a report in contact (d > 0).
  Vector4 jacobian(const Command& at, double d) const noexcept {
    const double n = p_.exponent, g = detail::contactShape(p_, d);
    const double k = p_.stiffness, log_ratio = std::log(d / p_.reference_depth);
    Vector4 J;
    if (p_.law == ContactLaw::kKelvinVoigt) {
      J << k * g, at.v, -k * n * g / d * kL, k * g * log_ratio;
    } else {
      const double a = 1.0 + p_.damping * at.v;
      J << k * g * a, k * g * at.v, -k * n * g / d * a * kL, k * g * a * log_ratio;
    }
    return J;
  }
  // The penetration at which the law gives f at rate v (the law inverted; 0 for f = 0).
  double depthFor(double f, double v) const noexcept {
    const double n = p_.exponent, d0 = p_.reference_depth, k = p_.stiffness;
    double g = 0.0;
    if (p_.law == ContactLaw::kKelvinVoigt) {
      g = std::max(0.0, f - p_.damping * v) / k;
    } else {
      g = f / (k * std::max(0.1, 1.0 + p_.damping * v));
    }
    const double d = n == 1.0 ? g : d0 * std::pow(g / d0, 1.0 / n);
    return std::isfinite(d) ? std::min(d, 0.1) : 0.0;
  }
  // The change detector fired: the stiffness that reproduces this report, the prior's covariance.
  void rebase(const Command& at, double measured, double d) noexcept {
    const double g = detail::contactShape(p_, d);
    const double k = p_.law == ContactLaw::kKelvinVoigt ? (measured - p_.damping * at.v) / g
                                                        : measured / (g * std::max(0.1, 1.0 + p_.damping * at.v));
    if (d < o_.rebase_min_depth) {
      p_.surface = at.x - depthFor(measured, at.v);
    } else if (std::isfinite(k) && k > 0.0) {
      p_.stiffness = std::clamp(k, 0.1 * p_.stiffness, 10.0 * p_.stiffness);
    }
    rls_.setEstimate(theta());
    rls_.setCovariance(P0_);
    cusum_.reset();
    since_reset_ = 0;
    ++changes_;
  }

  // The rendered law takes at once what lowers the force: a softer law, a deeper surface.
  void lower() noexcept {
    shown_.stiffness = std::min(shown_.stiffness, p_.stiffness);
    shown_.surface = std::max(shown_.surface, p_.surface);
  }
  // The rendered law follows the estimate: what raises the force by `rise_` per cycle, and not
  // while the command withdraws from contact.
  void follow(const Command& c) noexcept {
    shown_.damping = p_.damping;
    shown_.exponent = p_.exponent;
    lower();
    if (c.v < 0.0 && c.x > shown_.surface) return;  // withdrawing from contact: hold
    shown_.stiffness += rise_ * (p_.stiffness - shown_.stiffness);
    shown_.surface += rise_ * (p_.surface - shown_.surface);
  }

  ContactParams p_, shown_;
  ContactAdaptationOptions o_;
  double rise_ = 1.0;
  bool confirmed_ = false;
  Eigen::Matrix4d P0_;
  RecursiveLeastSquares<double, 4> rls_;
  CusumDetector cusum_;
  double residual_ = 0.0;
  long adaptations_ = 0, relocations_ = 0, changes_ = 0, since_reset_ = 0;
};

}  // namespace fulcrum::haptics
