/// @file
/// `IncisionForcePredictor`: the two-stage contact-force model of [Paper] §4.1 that the delay
/// compensator runs locally — approach, indentation (the fem module's condensed contact stiffness,
/// eq. 20–21), rupture (the identified threshold), cutting (eq. 23) and withdrawal — with a state that
/// says which stage is active. Loop code: noexcept, allocation-free, a status for bad input.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/LU>  // 3×3 determinant

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/haptics/incision_force.hpp"

namespace fulcrum::haptics {

/// Which stage of an incision the predictor is in.
enum class IncisionStage : std::uint8_t {
  kApproach,     ///< the blade is outside the tissue: no force
  kIndentation,  ///< first stage: the surface deforms (condensed contact stiffness K*, eq. 20–21)
  kRupture,      ///< the cycle in which the normal force reached the rupture threshold
  kCutting,      ///< second stage: the blade advances through the tissue (eq. 23)
  kWithdrawal,   ///< the blade moves back along the cut: friction only
};

/// The stage's name ("approach", "indentation", …).
[[nodiscard]] constexpr const char* stageName(IncisionStage s) noexcept {
  switch (s) {
    case IncisionStage::kApproach:
      return "approach";
    case IncisionStage::kIndentation:
      return "indentation";
    case IncisionStage::kRupture:
      return "rupture";
    case IncisionStage::kCutting:
      return "cutting";
    case IncisionStage::kWithdrawal:
      return "withdrawal";
  }
  return "?";
}

/// What the predictor is told about the tissue and the blade (all in one world frame).
struct IncisionPredictorParams {
  Eigen::Vector3d surface_point = Eigen::Vector3d::Zero();  ///< a point of the undeformed surface [m]
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();        ///< outward unit surface normal
  /// Condensed contact stiffness K* of the contact node (3×3 [N/m], symmetric positive
  /// semi-definite): `fem::XfemBody::contactStiffness()` or `fem::ContactSnapshot::stiffness`.
  Eigen::Matrix3d contact_stiffness = Eigen::Matrix3d::Identity() * 1000.0;
  double contact_damping = 0.0;  ///< Kelvin–Voigt damping of the indentation along the normal [N·s/m]
  double rupture_force = 3.0;    ///< the identified normal force at which the blade pierces [N]
  IncisionForceParams<double> cutting{};  ///< ε, τ, m g of eq. (23)
  /// Unit direction in which the blade cuts after piercing (r of eq. 23 grows along it); the zero
  /// vector means "straight in", −normal.
  Eigen::Vector3d cut_direction = Eigen::Vector3d::Zero();
};

/// The blade's state, the predictor's command.
struct BladeState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< blade tip [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< its velocity [m/s]
};

/// The two-stage incision force predictor. `predict(blade, force)` advances the stage machine with
/// the blade's state and writes the force the tissue applies to the blade (what the operator should
/// feel):
/// - approach: depth d = (s − p)·n ≤ 0 → 0;
/// - indentation: the blade sticks to the surface point it touched, p₀; the reaction is
///   R = K*·(p − p₀) + c·((v·n)n) and the force on the blade −R;
/// - rupture: when −R·n — the normal force — reaches `rupture_force`; r₀ is set there;
/// - cutting: r = (p − p_r)·t ≥ its running maximum, ṙ = v·t: force −t·f₂₃(r, ṙ) (eq. 23);
/// - behind the front (r < r_max) the material ahead relaxes like a spring of stiffness tᵀK*t, so
///   the elastic part max(0, ε·r_max − tᵀK*t·(r_max − r)) falls continuously (still cutting while
///   it is positive: a pause or a tremor at the front does not flip the force);
/// - withdrawal: the blade is free of the front: −t·(τ·ṙ·r + m g), friction along the cut it made;
///   once d ≤ 0 again the predictor returns to approach (a new contact indents afresh).
/// Satisfies `ForceModel` (Command = `BladeState`, Force = `Eigen::Vector3d`).
class IncisionForcePredictor {
 public:
  using Command = BladeState;     ///< the blade's state
  using Force = Eigen::Vector3d;  ///< force on the blade [N]

  /// @param params validated tissue and blade parameters
  /// @throws InvalidInput naming the parameter: a non-finite value, a normal or cut direction that is
  ///         not a unit vector, an asymmetric or indefinite K*, a non-positive rupture force, negative
  ///         damping or eq. (23) parameters
  explicit IncisionForcePredictor(const IncisionPredictorParams& params) : params_(params) {
    if (!params.surface_point.allFinite()) throw InvalidInput("surface_point", "must be finite");
    if (!params.normal.allFinite() || std::abs(params.normal.norm() - 1.0) > 1e-9)
      throw InvalidInput("normal", "must be a unit vector");
    if (!params.cut_direction.allFinite()) throw InvalidInput("cut_direction", "must be finite");
    if (params.cut_direction.squaredNorm() == 0.0) {
      params_.cut_direction = -params.normal;
    } else if (std::abs(params.cut_direction.norm() - 1.0) > 1e-9) {
      throw InvalidInput("cut_direction", "must be a unit vector (or zero for straight in)");
    }
    if (!(params.contact_damping >= 0.0) || !std::isfinite(params.contact_damping))
      throw InvalidInput("contact_damping", "must be finite and non-negative");
    if (!(params.rupture_force > 0.0) || !std::isfinite(params.rupture_force))
      throw InvalidInput("rupture_force", "must be positive and finite");
    (void)IncisionForceModel<double>(params.cutting);  // validates ε, τ, m g
    if (setContactStiffness(params.contact_stiffness) != core::Status::kOk) {
      throw InvalidInput("contact_stiffness", "must be finite, symmetric and positive semi-definite");
    }
  }

  /// One cycle: advances the stage with the blade's state and predicts the force on it.
  /// @param blade position and velocity [m, m/s]
  /// @param[out] force force on the blade [N]; untouched unless `kOk`
  /// @return `kNonFiniteInput` (stage unchanged)
  [[nodiscard]] core::Status predict(const BladeState& blade, Force& force) noexcept {
    if (!blade.position.allFinite() || !blade.velocity.allFinite()) return core::Status::kNonFiniteInput;
    const Eigen::Vector3d& n = params_.normal;
    const double depth = (params_.surface_point - blade.position).dot(n);
    const Eigen::Vector3d& t = params_.cut_direction;
    Force f = Force::Zero();
    switch (stage_) {
      case IncisionStage::kApproach:
        if (depth > 0.0) {
          contact_point_ = blade.position + depth * n;  // where it crossed the surface
          stage_ = IncisionStage::kIndentation;
          f = indentationForce(blade);
        }
        break;
      case IncisionStage::kIndentation:
        if (depth <= 0.0) {
          stage_ = IncisionStage::kApproach;
          break;
        }
        f = indentationForce(blade);
        if (f.dot(n) >= params_.rupture_force) {
          stage_ = IncisionStage::kRupture;
          rupture_point_ = blade.position;
          cut_length_ = 0.0;
          f = cuttingForce(0.0, blade.velocity.dot(t));
        }
        break;
      case IncisionStage::kRupture:
      case IncisionStage::kCutting:
      case IncisionStage::kWithdrawal: {
        if (depth <= 0.0) {
          stage_ = IncisionStage::kApproach;
          break;
        }
        const double r = (blade.position - rupture_point_).dot(t);
        const double r_dot = blade.velocity.dot(t);
        if (r >= cut_length_) {
          cut_length_ = r;
          stage_ = IncisionStage::kCutting;
          f = cuttingForce(r, r_dot);
        } else {
          // Behind the cut front: the material ahead relaxes like a spring of K* along t, so the
          // elastic part falls continuously from ε·r_max to zero; then only friction is left.
          const double front_stiffness = t.dot(params_.contact_stiffness * t);
          const double elastic =
              std::max(0.0, params_.cutting.stiffness * cut_length_ - front_stiffness * (cut_length_ - r));
          stage_ = elastic > 0.0 ? IncisionStage::kCutting : IncisionStage::kWithdrawal;
          const double along =
              elastic + params_.cutting.friction * r_dot * std::max(r, 0.0) + params_.cutting.weight;
          f = -along * t;
        }
        break;
      }
    }
    if (!f.allFinite()) return core::Status::kNonFiniteInput;
    force = f;
    return core::Status::kOk;
  }

  /// Loop-safe update of K* (e.g. the fem snapshot's after a cut advanced).
  /// @param k 3×3 [N/m]
  /// @return `kInvalidArgument` (nothing changed) unless finite, symmetric (1e-9 relative) and
  ///         positive semi-definite
  [[nodiscard]] core::Status setContactStiffness(const Eigen::Matrix3d& k) noexcept {
    if (!k.allFinite()) return core::Status::kInvalidArgument;
    const double scale = k.cwiseAbs().maxCoeff();
    if ((k - k.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) return core::Status::kInvalidArgument;
    // Positive semi-definite 3×3: all principal minors ≥ 0 (to a rounding margin).
    const double tol = -1e-12 * scale;
    const double m1 = k(0, 0), m2 = k(1, 1), m3 = k(2, 2);
    const double m12 = k(0, 0) * k(1, 1) - k(0, 1) * k(1, 0), m13 = k(0, 0) * k(2, 2) - k(0, 2) * k(2, 0),
                 m23 = k(1, 1) * k(2, 2) - k(1, 2) * k(2, 1);
    if (m1 < tol || m2 < tol || m3 < tol || m12 < tol * scale || m13 < tol * scale || m23 < tol * scale ||
        k.determinant() < tol * scale * scale) {
      return core::Status::kInvalidArgument;
    }
    params_.contact_stiffness = k;
    return core::Status::kOk;
  }
  /// Loop-safe update of eq. (23)'s parameters (e.g. from `RecursiveIncisionIdentifier`).
  /// @return `kInvalidArgument` (nothing changed) for non-finite or negative ε, τ
  [[nodiscard]] core::Status setCuttingParams(const IncisionForceParams<double>& p) noexcept {
    if (!std::isfinite(p.stiffness) || !(p.stiffness >= 0.0) || !std::isfinite(p.friction) ||
        !(p.friction >= 0.0) || !std::isfinite(p.weight)) {
      return core::Status::kInvalidArgument;
    }
    params_.cutting = p;
    return core::Status::kOk;
  }
  /// The tissue has pierced although the model did not say so — a change detector on the delayed
  /// reports saw the force drop (`CusumDetector` on the compensator's `lastResidual()`): re-base
  /// the stage machine at once, as if the rupture threshold had been reached at `blade` now.
  /// @param blade the blade's current state
  /// @return `kNonFiniteInput` (nothing changed); `kInvalidArgument` unless the model is indenting
  ///         (nothing changed: it has pierced already, or is not in contact)
  [[nodiscard]] core::Status rebaseRupture(const BladeState& blade) noexcept {
    if (!blade.position.allFinite() || !blade.velocity.allFinite()) return core::Status::kNonFiniteInput;
    if (stage_ != IncisionStage::kIndentation) return core::Status::kInvalidArgument;
    stage_ = IncisionStage::kRupture;
    rupture_point_ = blade.position;
    cut_length_ = 0.0;
    return core::Status::kOk;
  }

  /// Back to approach, forgetting the cut (a new incision).
  void reset() noexcept {
    stage_ = IncisionStage::kApproach;
    cut_length_ = 0.0;
  }

  /// The active stage.
  [[nodiscard]] IncisionStage stage() const noexcept { return stage_; }
  /// How far the blade has cut since the rupture, r_max [m] (0 before).
  [[nodiscard]] double cutLength() const noexcept { return cut_length_; }
  /// Where the blade pierced [m] (meaningful once the stage has passed rupture).
  [[nodiscard]] const Eigen::Vector3d& rupturePoint() const noexcept { return rupture_point_; }
  /// The surface point the blade touched first [m] (meaningful from indentation on).
  [[nodiscard]] const Eigen::Vector3d& contactPoint() const noexcept { return contact_point_; }
  /// The parameters in use.
  [[nodiscard]] const IncisionPredictorParams& params() const noexcept { return params_; }

 private:
  // Force on the blade while indenting: −(K*·u + c·(u̇·n)n), u = p − p₀.
  [[nodiscard]] Force indentationForce(const BladeState& blade) const noexcept {
    const Eigen::Vector3d u = blade.position - contact_point_;
    const Eigen::Vector3d& n = params_.normal;
    return -(params_.contact_stiffness * u + params_.contact_damping * blade.velocity.dot(n) * n);
  }
  // Force on the blade while cutting: −t·(ε r + τ ṙ r + m g), eq. (23) with r₀ = 0.
  [[nodiscard]] Force cuttingForce(double r, double r_dot) const noexcept {
    const double along = incisionRegressor(r, r_dot, 0.0).dot(params_.cutting.vector());
    return -along * params_.cut_direction;
  }

  IncisionPredictorParams params_;
  IncisionStage stage_ = IncisionStage::kApproach;
  Eigen::Vector3d contact_point_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d rupture_point_ = Eigen::Vector3d::Zero();
  double cut_length_ = 0.0;
};

}  // namespace fulcrum::haptics
