/// @file
/// `XfemBody`: a linear elastic tetrahedral body with a growing cut — enriched assembly (eq. 22),
/// implicit dynamics of eq. (21) with Rayleigh damping, Dirichlet and prescribed contact
/// displacements, the nodal reaction of eq. (20), and the condensed contact stiffness for a 1 kHz
/// haptic loop. The standard block is factored once; enriched dofs go through the Schur complement.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <future>
#include <memory>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "fulcrum/core/assert.hpp"
#include "fulcrum/core/finite.hpp"
#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/fem/assembly.hpp"
#include "fulcrum/fem/bordered_solver.hpp"
#include "fulcrum/fem/cut.hpp"
#include "fulcrum/fem/enrichment.hpp"
#include "fulcrum/fem/sparse_ldlt.hpp"

namespace fulcrum::fem {

/// Time integration of M ü + (αM + βK) u̇ + K u = f (eq. 21).
enum class TimeScheme {
  kStatic,         ///< K u = f (no inertia)
  kNewmark,        ///< Newmark average acceleration (γ = 1/2, β = 1/4): unconditionally stable, energy-conserving
  kBackwardEuler,  ///< first-order implicit, dissipative
};

/// Parameters of an `XfemBody`.
struct BodyOptions {
  Material material;                            ///< E, ν, ρ
  MassKind mass = MassKind::kConsistent;        ///< consistent or lumped mass
  double rayleigh_alpha = 0.0;                  ///< α [1/s]: damping αM
  double rayleigh_beta = 0.0;                   ///< β [s]: damping βK
  TimeScheme scheme = TimeScheme::kNewmark;     ///< time integration
  double dt = 1.0 / 60.0;                       ///< step [s] (the deformation rate, 30–60 Hz)
  EnrichmentOptions enrichment;                 ///< front rule, drop threshold
  int max_border = 600;                         ///< enriched dofs kept in the Schur border before a refactor
  /// When the border passes `background_at`·max_border, factor the enlarged system (all enriched dofs
  /// absorbed) on a background thread while steps and cuts go on with the current factor; the new
  /// factor is installed by the next `cut` or `adoptRefactor` after it is done.
  bool background_refactor = true;
  double background_at = 0.5;                   ///< fraction of max_border that starts a background refactor
  bool refactor_every_cut = false;              ///< the conventional baseline: refactor the enlarged system at every cut
  /// The holder of each contact node, in the order of `contact` (ids ≥ 0; one id per rigid tool or
  /// retractor). Where an incision crosses a boundary face all of whose nodes one holder holds, the
  /// holder grips both lips there; elsewhere a constraint holds its node's own side of the cut. Empty:
  /// every contact node is its own holder. The clamped (`fixed`) nodes are one holder.
  std::vector<int> contact_groups;
};

/// A linear elastic body that can be cut. Nodes in `fixed` are clamped (u = 0); nodes in `contact`
/// follow a prescribed displacement (the tool) and report their reaction. Construction assembles,
/// factors and allocates; `step` and `contactForce` are loop code (noexcept, allocation-free); `cut`
/// is the topology event (setup-time, allocates). One thread drives a body; a background refactor
/// runs on its own thread with its own solver and touches nothing the body's thread uses.
template <SparseLdltBackend Backend = CholmodLdlt>
class XfemBody {
 public:
  /// @param mesh a validated mesh (kept by reference)
  /// @param fixed clamped nodes (at least enough to remove rigid motions, with `contact`)
  /// @param contact nodes with prescribed displacement
  /// @param options material, damping, scheme, enrichment, solver
  /// @throws InvalidInput for bad indices, a node both fixed and in contact, a non-positive dt or
  ///         negative damping, or a singular system (not enough constraints)
  XfemBody(const TetMesh& mesh, const std::vector<int>& fixed, const std::vector<int>& contact, BodyOptions options)
      : options_(options), assembler_(mesh, options.material, options.mass),
        enrichment_(assembler_, constraintGroups(mesh.nodeCount(), fixed, contact, options.contact_groups), options.enrichment), solver_(std::make_unique<BorderedSolver<Backend>>(options.max_border)) {
    if (!(options.dt > 0.0) || !std::isfinite(options.dt)) throw InvalidInput("dt", "must be positive");
    if (!(options.rayleigh_alpha >= 0.0) || !(options.rayleigh_beta >= 0.0) || !std::isfinite(options.rayleigh_alpha) ||
        !std::isfinite(options.rayleigh_beta))
      throw InvalidInput("rayleigh", "damping must be finite and non-negative");
    if (options.max_border < 0) throw InvalidInput("max_border", "must be non-negative");
    if (!(options.background_at > 0.0 && options.background_at <= 1.0)) throw InvalidInput("background_at", "must be in (0, 1]");
    const int n = mesh.nodeCount();
    kind_.assign(static_cast<std::size_t>(3 * n), kFree);
    for (int i : fixed) {  // indices checked by constraintGroups (the enrichment is built first)
      for (int k = 0; k < 3; ++k) kind_[static_cast<std::size_t>(3 * i + k)] = kFixed;
    }
    for (int i : contact) {
      if (kind_[static_cast<std::size_t>(3 * i)] == kFixed) throw InvalidInput("contact node " + std::to_string(i), "is also fixed");
      for (int k = 0; k < 3; ++k) kind_[static_cast<std::size_t>(3 * i + k)] = kPrescribed;
    }
    free_index_.assign(static_cast<std::size_t>(3 * n), -1);
    for (int d = 0; d < 3 * n; ++d) {
      if (kind_[static_cast<std::size_t>(d)] == kFree) {
        free_index_[static_cast<std::size_t>(d)] = static_cast<int>(free_dofs_.size());
        free_dofs_.push_back(d);
      }
    }
    if (free_dofs_.empty()) throw InvalidInput("body", "has no free node: every node is fixed or in contact");
    for (int i : contact) {
      for (int k = 0; k < 3; ++k) p_dofs_.push_back(3 * i + k);
    }
    K_ = assembler_.pattern();
    M_ = assembler_.pattern();
    assembler_.assemble(K_, M_);
    coefficients();
    E_ = cK_ * K_ + cM_ * M_;
    const int dofs = 3 * n;
    u_.setZero(dofs);
    v_.setZero(dofs);
    acc_.setZero(dofs);
    rhs_.setZero(dofs);
    y1_.setZero(dofs);
    y2_.setZero(dofs);
    reaction_.setZero(static_cast<Eigen::Index>(p_dofs_.size()));
    up_.setZero(static_cast<Eigen::Index>(p_dofs_.size()));
    rebuildEnriched();
    refactor();
  }

  /// Applies the cut `surface` (the blade's sweep so far): re-classifies the elements near it,
  /// updates the enriched dofs (their values start at zero), and updates the solver — incrementally
  /// (the new or changed enriched columns only) unless slots were renumbered, an absorbed dof changed,
  /// the border is full, or `refactor_every_cut` is set: then the enlarged system is refactored here.
  /// A full border first waits for a running background refactor (`background_refactor`), which
  /// covers the change; a border past `background_at`·max_border starts one.
  /// @return what changed
  /// @throws InvalidInput when the enlarged system is singular (the cut separated a part that no
  ///         constraint holds); the body is then as before the call (cut state, solution, solver)
  EnrichmentChange cut(const CutSurface& surface) {
    (void)adoptRefactor();  // install a finished background factor first
    Enrichment::Snapshot before = enrichment_.snapshot();
    EnrichmentChange change = enrichment_.update(surface);
    if (change.empty()) return change;
    const Eigen::VectorXd ua0 = ua_, va0 = va_, acca0 = acca_;
    try {
      applyChange(change);
    } catch (const InvalidInput&) {
      pending_.reset();
      enrichment_.restore(std::move(before));
      rebuildEnriched();
      ua_ = ua0;
      va_ = va0;
      acca_ = acca0;
      for (Eigen::VectorXd* x : {&rhsA_, &y1a_, &y2a_}) x->setZero(ua_.size());
      refactor();  // the previous system was definite: it factors again (its enriched dofs absorbed)
      throw;
    }
    return change;
  }

  /// One time step (or a static solve) with the contact nodes at displacement `u_contact` (3c, in the
  /// order of `contact`, [m]) and optional external nodal forces `f` (3n [N], may be nullptr).
  /// Updates u, u̇, ü (standard and enriched) and the contact reaction.
  /// @return `kNonFiniteInput` (state unchanged), `kSingular` if a solve failed
  [[nodiscard]] core::Status step(const Eigen::VectorXd& u_contact, const Eigen::VectorXd* f = nullptr) noexcept {
    FULCRUM_ASSERT(u_contact.size() == up_.size(), "a size mismatch is a programming error");
    if (u_contact.size() != up_.size()) return core::Status::kInvalidArgument;
    if (!core::allFinite(u_contact) || (f != nullptr && (f->size() != u_.size() || !core::allFinite(*f)))) {
      return core::Status::kNonFiniteInput;
    }
    const int m = static_cast<int>(ua_.size());
    // Right-hand side of the effective system: f + M·(xM + α·xC) + K·(β·xC).
    if (options_.scheme == TimeScheme::kStatic) {
      rhs_.setZero();
      rhsA_.setZero();
    } else {
      y1_ = a0_ * u_ + a2_ * v_ + a3_ * acc_;
      y1a_ = a0_ * ua_ + a2_ * va_ + a3_ * acca_;
      y2_ = a1_ * u_ + a4_ * v_ + a5_ * acc_;
      y2a_ = a1_ * ua_ + a4_ * va_ + a5_ * acca_;
      y1_ += options_.rayleigh_alpha * y2_;
      y1a_ += options_.rayleigh_alpha * y2a_;
      y2_ *= options_.rayleigh_beta;
      y2a_ *= options_.rayleigh_beta;
      multiplyMK(y1_, y1a_, y2_, y2a_, rhs_, rhsA_);
    }
    if (f != nullptr) rhs_ += *f;
    // Prescribed displacements: move E·ũ to the right.
    for (std::size_t k = 0; k < p_dofs_.size(); ++k) {
      const int p = p_dofs_[k];
      const double up = u_contact(static_cast<Eigen::Index>(k));
      for (SparseMatrix::InnerIterator it(E_, p); it; ++it) rhs_(it.row()) -= it.value() * up;
      for (SparseMatrix::InnerIterator it(EAU_, p); it; ++it) rhsA_(it.row()) -= it.value() * up;
    }
    // Gather into base (free + absorbed enriched) and border vectors.
    const int nf = static_cast<int>(free_dofs_.size());
    const int na = 3 * absorbed_nodes_;
    for (int i = 0; i < nf; ++i) xb_(i) = rhs_(free_dofs_[static_cast<std::size_t>(i)]);
    for (int i = 0; i < na; ++i) xb_(nf + i) = rhsA_(i);
    for (int i = na; i < m; ++i) xs_(i - na) = rhsA_(i);
    const core::Status s = solver_->solve(xb_, xs_);
    if (s != core::Status::kOk) return s;
    // New displacement.
    y1_ = u_;  // previous u (standard)
    y1a_ = ua_;
    for (int i = 0; i < nf; ++i) u_(free_dofs_[static_cast<std::size_t>(i)]) = xb_(i);
    for (std::size_t k = 0; k < p_dofs_.size(); ++k) u_(p_dofs_[k]) = u_contact(static_cast<Eigen::Index>(k));
    for (int i = 0; i < na; ++i) ua_(i) = xb_(nf + i);
    for (int i = na; i < m; ++i) ua_(i) = xs_(i - na);
    if (options_.scheme == TimeScheme::kNewmark) {
      // ü⁺ = a0(u⁺ − u) − a2 u̇ − a3 ü;  u̇⁺ = u̇ + Δt((1 − γ) ü + γ ü⁺)
      y2_ = a0_ * (u_ - y1_) - a2_ * v_ - a3_ * acc_;
      v_ += options_.dt * 0.5 * (acc_ + y2_);
      acc_ = y2_;
      y2a_ = a0_ * (ua_ - y1a_) - a2_ * va_ - a3_ * acca_;
      va_ += options_.dt * 0.5 * (acca_ + y2a_);
      acca_ = y2a_;
    } else if (options_.scheme == TimeScheme::kBackwardEuler) {
      y2_ = (u_ - y1_) / options_.dt;
      acc_ = (y2_ - v_) / options_.dt;
      v_ = y2_;
      y2a_ = (ua_ - y1a_) / options_.dt;
      acca_ = (y2a_ - va_) / options_.dt;
      va_ = y2a_;
    }
    computeReaction(f);
    up_ = u_contact;
    return core::Status::kOk;
  }

  /// Contact force of the haptic loop: the reaction at the contact nodes for contact displacement
  /// `u_contact` (3c), f = f_last + K*·(u_contact − u_last) with K* the condensed contact stiffness
  /// of the effective system — the first-order change within one deformation step, no sparse solve
  /// (the applied forces held at the last step's).
  /// noexcept, allocation-free.
  /// @param u_contact 3c contact displacement [m]
  /// @param[out] f 3c reaction [N] (force the tool applies to the body); untouched unless `kOk`
  [[nodiscard]] core::Status contactForce(const Eigen::VectorXd& u_contact, Eigen::VectorXd& f) const noexcept {
    FULCRUM_ASSERT(u_contact.size() == up_.size() && f.size() == up_.size(), "a size mismatch is a programming error");
    if (u_contact.size() != up_.size() || f.size() != up_.size()) return core::Status::kInvalidArgument;
    if (!core::allFinite(u_contact)) return core::Status::kNonFiniteInput;
    for (Eigen::Index a = 0; a < f.size(); ++a) {
      double r = reaction_(a);
      for (Eigen::Index b = 0; b < f.size(); ++b) r += Kc_(a, b) * (u_contact(b) - up_(b));
      f(a) = r;
    }
    return core::Status::kOk;
  }

  /// Reaction at the contact nodes after the last step (3c [N]): the force the tool applies to the
  /// body there, eq. (20)/(21)'s nodal external force (M ü + C u̇ + K u − f) at the contact dofs,
  /// enriched terms included, with f the step's applied nodal forces (so the tool's force and the
  /// applied force at a contact node together balance the body's inertia and stiffness).
  [[nodiscard]] const Eigen::VectorXd& reaction() const noexcept { return reaction_; }
  /// Condensed contact stiffness K* (3c×3c [N/m]) of the effective system: K*_PP = E_PP − G·E⁻¹·Gᵀ,
  /// with the enriched dofs' low-rank Schur correction.
  [[nodiscard]] const Eigen::MatrixXd& contactStiffness() const noexcept { return Kc_; }
  /// Standard nodal displacements (3n [m]).
  [[nodiscard]] const Eigen::VectorXd& displacement() const noexcept { return u_; }
  /// Enriched dof values a (m [m]), by slot.
  [[nodiscard]] const Eigen::VectorXd& enrichedDisplacement() const noexcept { return ua_; }
  /// Total mechanical energy ½u̇ᵀM u̇ + ½uᵀK u [J] (enriched terms included).
  [[nodiscard]] double energy() const {
    Eigen::VectorXd ku(u_.size()), kua(ua_.size()), mv(v_.size()), mva(va_.size());
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(u_.size()), zeroa = Eigen::VectorXd::Zero(ua_.size());
    multiplyMK(v_, va_, zero, zeroa, mv, mva);
    multiplyMK(zero, zeroa, u_, ua_, ku, kua);
    return 0.5 * (v_.dot(mv) + va_.dot(mva) + u_.dot(ku) + ua_.dot(kua));
  }
  /// Sets the state (standard u, u̇, ü; enriched values keep their size). For tests and restarts.
  void setState(const Eigen::VectorXd& u, const Eigen::VectorXd& v, const Eigen::VectorXd& acc) {
    if (u.size() != u_.size() || v.size() != u_.size() || acc.size() != u_.size()) throw InvalidInput("state", "wrong size");
    u_ = u;
    v_ = v;
    acc_ = acc;
  }

  /// The full (standard + enriched) matrix cK·K^enr + cM·M^enr, (3n + m) square, all dofs, no
  /// boundary conditions. For tests and the monolithic reference.
  [[nodiscard]] SparseMatrix fullMatrix(double cK, double cM) const {
    const int n3 = static_cast<int>(u_.size()), m = static_cast<int>(ua_.size());
    std::vector<Eigen::Triplet<double>> trip;
    const SparseMatrix X = cK * K_ + cM * M_;
    const SparseMatrix XUA = cK * KUA_ + cM * MUA_;
    const Eigen::MatrixXd XAA = cK * KAA_ + cM * MAA_;
    for (int c = 0; c < n3; ++c) {
      for (SparseMatrix::InnerIterator it(X, c); it; ++it) trip.emplace_back(static_cast<int>(it.row()), c, it.value());
    }
    for (int c = 0; c < m; ++c) {
      for (SparseMatrix::InnerIterator it(XUA, c); it; ++it) {
        trip.emplace_back(static_cast<int>(it.row()), n3 + c, it.value());
        trip.emplace_back(n3 + c, static_cast<int>(it.row()), it.value());
      }
      for (int r = 0; r < m; ++r) {
        if (XAA(r, c) != 0.0) trip.emplace_back(n3 + r, n3 + c, XAA(r, c));
      }
    }
    SparseMatrix out(n3 + m, n3 + m);
    out.setFromTriplets(trip.begin(), trip.end());
    return out;
  }
  /// The effective matrix restricted to the unknowns (free standard dofs, then all enriched dofs):
  /// what the bordered solver inverts, as one sparse matrix (the monolithic reference).
  [[nodiscard]] SparseMatrix enlargedMatrix() const {
    const SparseMatrix full = fullMatrix(cK_, cM_);
    std::vector<int> map(static_cast<std::size_t>(full.rows()), -1);
    const int nf = static_cast<int>(free_dofs_.size());
    for (int i = 0; i < nf; ++i) map[static_cast<std::size_t>(free_dofs_[static_cast<std::size_t>(i)])] = i;
    for (int i = 0; i < static_cast<int>(ua_.size()); ++i) map[static_cast<std::size_t>(u_.size()) + static_cast<std::size_t>(i)] = nf + i;
    std::vector<Eigen::Triplet<double>> trip;
    for (int c = 0; c < full.cols(); ++c) {
      if (map[static_cast<std::size_t>(c)] < 0) continue;
      for (SparseMatrix::InnerIterator it(full, c); it; ++it) {
        const int r = map[static_cast<std::size_t>(it.row())];
        if (r >= 0) trip.emplace_back(r, map[static_cast<std::size_t>(c)], it.value());
      }
    }
    SparseMatrix out(nf + static_cast<int>(ua_.size()), nf + static_cast<int>(ua_.size()));
    out.setFromTriplets(trip.begin(), trip.end());
    return out;
  }

  /// The enrichment (cut state, enriched nodes).
  [[nodiscard]] const Enrichment& enrichment() const noexcept { return enrichment_; }
  /// The assembler (element matrices, pattern).
  [[nodiscard]] const Assembler& assembler() const noexcept { return assembler_; }
  /// The bordered solver.
  [[nodiscard]] const BorderedSolver<Backend>& solver() const noexcept { return *solver_; }
  /// Installs a finished background refactor (a no-op when none is pending or it is still running,
  /// unless `wait`). Setup-time: the deformation thread calls it between steps.
  /// @param wait block until a pending refactor is done
  /// @return true when a new factor was installed
  bool adoptRefactor(bool wait = false) {
    if (!pending_) return false;
    if (!wait && pending_->done.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return false;
    std::unique_ptr<Pending> p = std::move(pending_);
    if (p->done.get() != core::Status::kOk || p->stale) return false;
    // Install: the new base absorbs p->absorbed enriched nodes; nodes enriched since become its border.
    std::swap(solver_, p->solver);
    const int absorbed = absorbed_nodes_;
    Eigen::MatrixXd W = std::move(W_), K0 = std::move(K0_), Kc = Kc_;
    absorbed_nodes_ = p->absorbed;
    W_ = std::move(p->W);
    contactStiffnessOfBase(p->G);
    xb_.setZero(static_cast<Eigen::Index>(free_dofs_.size()) + 3 * absorbed_nodes_);
    if (setBorder(allBorderColumns()) != core::Status::kOk) {  // keep the old factor
      std::swap(solver_, p->solver);
      absorbed_nodes_ = absorbed;
      W_ = std::move(W);
      K0_ = std::move(K0);
      Kc_ = std::move(Kc);
      xb_.setZero(static_cast<Eigen::Index>(free_dofs_.size()) + 3 * absorbed_nodes_);
      xs_.setZero(enrichment_.enrichedDofCount() - 3 * absorbed_nodes_);
      return false;
    }
    ++refactors_;
    ++background_refactors_;
    return true;
  }
  /// True while a background refactor runs or waits to be installed.
  [[nodiscard]] bool refactorPending() const noexcept { return pending_ != nullptr; }
  /// Background refactorisations installed since construction.
  [[nodiscard]] int backgroundRefactorCount() const noexcept { return background_refactors_; }
  /// Enriched nodes absorbed into the factored base by the last refactor.
  [[nodiscard]] int absorbedNodes() const noexcept { return absorbed_nodes_; }
  /// Refactorisations since construction (the first included).
  [[nodiscard]] int refactorCount() const noexcept { return refactors_; }
  /// Free standard dofs, in base order.
  [[nodiscard]] const std::vector<int>& freeDofs() const noexcept { return free_dofs_; }
  /// The options.
  [[nodiscard]] const BodyOptions& options() const noexcept { return options_; }
  /// Standard stiffness K (3n square).
  [[nodiscard]] const SparseMatrix& stiffness() const noexcept { return K_; }
  /// Standard mass M (3n square).
  [[nodiscard]] const SparseMatrix& mass() const noexcept { return M_; }

 private:
  enum DofKind : char { kFree, kFixed, kPrescribed };

  // Per node: −1 free, 0 clamped, 1 + holder for contact nodes (see BodyOptions::contact_groups).
  static std::vector<int> constraintGroups(int n, const std::vector<int>& fixed, const std::vector<int>& contact, const std::vector<int>& groups) {
    if (!groups.empty() && groups.size() != contact.size()) throw InvalidInput("contact_groups", "needs one entry per contact node");
    std::vector<int> g(static_cast<std::size_t>(n), -1);
    for (int i : fixed) {
      if (i < 0 || i >= n) throw InvalidInput("fixed node " + std::to_string(i), "out of range");
      g[static_cast<std::size_t>(i)] = 0;
    }
    for (std::size_t k = 0; k < contact.size(); ++k) {
      const int i = contact[k];
      if (i < 0 || i >= n) throw InvalidInput("contact node " + std::to_string(i), "out of range");
      const int holder = groups.empty() ? static_cast<int>(k) : groups[k];
      if (holder < 0) throw InvalidInput("contact_groups", "ids must be non-negative");
      g[static_cast<std::size_t>(i)] = 1 + holder;
    }
    return g;
  }

  void coefficients() {
    const double dt = options_.dt;
    constexpr double g = 0.5, b = 0.25;
    a0_ = a1_ = a2_ = a3_ = a4_ = a5_ = 0.0;
    if (options_.scheme == TimeScheme::kNewmark) {
      a0_ = 1.0 / (b * dt * dt);
      a1_ = g / (b * dt);
      a2_ = 1.0 / (b * dt);
      a3_ = 1.0 / (2.0 * b) - 1.0;
      a4_ = g / b - 1.0;
      a5_ = dt / 2.0 * (g / b - 2.0);
    } else if (options_.scheme == TimeScheme::kBackwardEuler) {
      a0_ = 1.0 / (dt * dt);
      a1_ = 1.0 / dt;
      a2_ = 1.0 / dt;
    }
    // E = K + a0·M + a1·C with C = αM + βK.
    cK_ = 1.0 + a1_ * options_.rayleigh_beta;
    cM_ = a0_ + a1_ * options_.rayleigh_alpha;
  }

  void rebuildEnriched() {
    enrichment_.blocks(1.0, 0.0, KUA_, KAA_);
    enrichment_.blocks(0.0, 1.0, MUA_, MAA_);
    EUA_ = cK_ * KUA_ + cM_ * MUA_;
    EAU_ = EUA_.transpose();
    KAU_ = KUA_.transpose();
    MAU_ = MUA_.transpose();
    EAA_ = cK_ * KAA_ + cM_ * MAA_;
    KAAs_ = KAA_.sparseView();  // enriched nodes couple only with their neighbours: sparse in the loop
    MAAs_ = MAA_.sparseView();
  }

  // The solver side of `cut`: enriched blocks, state sizes, and the incremental border update or a
  // refactor. Throws InvalidInput when the enlarged system is singular.
  void applyChange(const EnrichmentChange& change) {
    const int m_old = static_cast<int>(ua_.size());
    rebuildEnriched();
    // Enriched state vectors grow; new dofs start at rest (or are reset when renumbered).
    const int m = enrichment_.enrichedDofCount();
    resizeEnrichedState(change.removed ? 0 : m_old, m);
    if (pending_) {  // a background factor that absorbed a node whose rows changed is out of date
      bool stale = change.removed;
      for (int node : change.changed) stale = stale || enrichment_.slot(node) < pending_->absorbed;
      pending_->stale = pending_->stale || stale;
    }
    bool refactor_needed = change.removed || options_.refactor_every_cut;
    for (int node : change.changed) refactor_needed = refactor_needed || enrichment_.slot(node) < absorbed_nodes_;
    if (!refactor_needed) {
      std::vector<int> dirty;
      for (const auto* list : {&change.added, &change.changed}) {
        for (int node : *list) {
          for (int k = 0; k < 3; ++k) dirty.push_back(3 * (enrichment_.slot(node) - absorbed_nodes_) + k);
        }
      }
      std::sort(dirty.begin(), dirty.end());
      const core::Status s = setBorder(dirty);
      // A full border waits for the background factor when one is running (it covers this change).
      if (s == core::Status::kCapacityExceeded && pending_ && !pending_->stale) {
        refactor_needed = !adoptRefactor(true);
      } else {
        refactor_needed = s != core::Status::kOk;
      }
    }
    if (refactor_needed) {
      pending_.reset();  // waits for a running background factor, then drops it
      refactor();
      return;
    }
    if (pending_ && pending_->stale) pending_.reset();
    if (options_.background_refactor && !pending_ && !options_.refactor_every_cut &&
        3 * (enrichment_.enrichedNodeCount() - absorbed_nodes_) > options_.background_at * options_.max_border) {
      startBackgroundRefactor();
    }
  }

  void resizeEnrichedState(int keep, int m) {
    for (Eigen::VectorXd* x : {&ua_, &va_, &acca_}) {
      Eigen::VectorXd y = Eigen::VectorXd::Zero(m);
      y.head(std::min(keep, m)) = x->head(std::min<Eigen::Index>(keep, x->size()));
      *x = y;
    }
    for (Eigen::VectorXd* x : {&rhsA_, &y1a_, &y2a_}) x->setZero(m);
  }

  // The base system absorbing every enriched node so far: B (lower triangle) and the contact
  // coupling G (one column per contact dof).
  struct BaseSystem {
    SparseMatrix B;
    Eigen::MatrixXd G;
    int absorbed = 0;
  };
  [[nodiscard]] BaseSystem baseSystem() const {
    BaseSystem sys;
    sys.absorbed = enrichment_.enrichedNodeCount();
    const int nf = static_cast<int>(free_dofs_.size()), na = 3 * sys.absorbed;
    std::vector<Eigen::Triplet<double>> trip;
    for (int c = 0; c < nf; ++c) {
      for (SparseMatrix::InnerIterator it(E_, free_dofs_[static_cast<std::size_t>(c)]); it; ++it) {
        const int r = free_index_[static_cast<std::size_t>(it.row())];
        if (r >= c) trip.emplace_back(r, c, it.value());
      }
    }
    for (int c = 0; c < na; ++c) {
      for (SparseMatrix::InnerIterator it(EUA_, c); it; ++it) {
        const int r = free_index_[static_cast<std::size_t>(it.row())];
        if (r >= 0) trip.emplace_back(nf + c, r, it.value());  // lower triangle: enriched rows below
      }
      for (int r = c; r < na; ++r) {
        if (EAA_(r, c) != 0.0) trip.emplace_back(nf + r, nf + c, EAA_(r, c));
      }
    }
    sys.B.resize(nf + na, nf + na);
    sys.B.setFromTriplets(trip.begin(), trip.end());
    const int pc = static_cast<int>(p_dofs_.size());
    sys.G.setZero(nf + na, pc);
    for (int k = 0; k < pc; ++k) {
      const int p = p_dofs_[static_cast<std::size_t>(k)];
      for (SparseMatrix::InnerIterator it(E_, p); it; ++it) {
        const int r = free_index_[static_cast<std::size_t>(it.row())];
        if (r >= 0) sys.G(r, k) = it.value();
      }
      for (SparseMatrix::InnerIterator it(EAU_, p); it; ++it) {
        if (it.row() < na) sys.G(nf + static_cast<int>(it.row()), k) = it.value();
      }
    }
    return sys;
  }

  // Factors B into `solver` and sets W ← B⁻¹·W (W = G on entry). Touches nothing else: it runs on the
  // background thread too.
  [[nodiscard]] static core::Status factorSystem(BorderedSolver<Backend>& solver, const SparseMatrix& B, Eigen::MatrixXd& W) {
    const core::Status s = solver.factorBase(B);
    if (s != core::Status::kOk || W.cols() == 0) return s;
    return solver.base().solveInPlace(W);
  }

  // K0* = E_PP − Gᵀ·W for the base of `absorbed_nodes_` (W_ set).
  void contactStiffnessOfBase(const Eigen::MatrixXd& G) {
    const int pc = static_cast<int>(p_dofs_.size());
    K0_.resize(pc, pc);
    for (int a = 0; a < pc; ++a) {
      for (int b = 0; b < pc; ++b) K0_(a, b) = E_.coeff(p_dofs_[static_cast<std::size_t>(a)], p_dofs_[static_cast<std::size_t>(b)]);
    }
    K0_.noalias() -= G.transpose() * W_;
  }

  // Base = free standard dofs + absorbed enriched dofs (all of them, now); border = empty.
  void refactor() {
    BaseSystem sys = baseSystem();
    Eigen::MatrixXd W = sys.G;
    if (factorSystem(*solver_, sys.B, W) != core::Status::kOk) {
      throw InvalidInput("body", "the effective system is singular: constrain enough nodes to remove rigid motions");
    }
    ++refactors_;
    absorbed_nodes_ = sys.absorbed;
    W_ = std::move(W);
    contactStiffnessOfBase(sys.G);
    xb_.setZero(static_cast<Eigen::Index>(free_dofs_.size()) + 3 * absorbed_nodes_);
    if (setBorder(allBorderColumns()) != core::Status::kOk) throw InvalidInput("body", "the enriched system is singular");
  }

  // Starts factoring the enlarged system (every enriched node absorbed) on a background thread.
  void startBackgroundRefactor() {
    auto p = std::make_unique<Pending>();
    p->solver = std::make_unique<BorderedSolver<Backend>>(options_.max_border);
    BaseSystem sys = baseSystem();
    p->absorbed = sys.absorbed;
    p->W = sys.G;
    p->G = std::move(sys.G);
    BorderedSolver<Backend>* solver = p->solver.get();
    Eigen::MatrixXd* W = &p->W;
    p->done = std::async(std::launch::async, [solver, W, B = std::move(sys.B)] { return factorSystem(*solver, B, *W); });
    pending_ = std::move(p);
  }

  [[nodiscard]] std::vector<int> allBorderColumns() const {
    std::vector<int> all(static_cast<std::size_t>(3 * (enrichment_.enrichedNodeCount() - absorbed_nodes_)));
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
    return all;
  }

  [[nodiscard]] core::Status setBorder(const std::vector<int>& dirty) {
    const int nf = static_cast<int>(free_dofs_.size()), na = 3 * absorbed_nodes_;
    const int m = static_cast<int>(ua_.size()), mb = m - na;
    std::vector<Eigen::Triplet<double>> trip;
    for (int c = 0; c < mb; ++c) {
      for (SparseMatrix::InnerIterator it(EUA_, na + c); it; ++it) {
        const int r = free_index_[static_cast<std::size_t>(it.row())];
        if (r >= 0) trip.emplace_back(r, c, it.value());
      }
      for (int r = 0; r < na; ++r) {
        if (EAA_(r, na + c) != 0.0) trip.emplace_back(nf + r, c, EAA_(r, na + c));
      }
    }
    SparseMatrix C(nf + na, mb);
    C.setFromTriplets(trip.begin(), trip.end());
    const Eigen::MatrixXd D = EAA_.bottomRightCorner(mb, mb);
    const core::Status s = solver_->setBorder(C, D, dirty);
    if (s != core::Status::kOk) return s;
    xs_.setZero(mb);
    // Condensed contact stiffness with the border's low-rank correction:
    // K* = K0* − Qᵀ·S⁻¹·Q, Q = G_border − Cᵀ·W.
    const int pc = static_cast<int>(p_dofs_.size());
    Kc_ = K0_;
    if (mb > 0 && pc > 0) {
      Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(mb, pc);
      for (int k = 0; k < pc; ++k) {
        for (SparseMatrix::InnerIterator it(EAU_, p_dofs_[static_cast<std::size_t>(k)]); it; ++it) {
          if (it.row() >= na) Q(it.row() - na, k) = it.value();
        }
      }
      Q.noalias() -= C.transpose() * W_;
      const Eigen::MatrixXd SQ = solver_->schur().solve(Q);
      Kc_.noalias() -= Q.transpose() * SQ;
    }
    Kc_ = 0.5 * (Kc_ + Kc_.transpose()).eval();
    return core::Status::kOk;
  }

  // out = M·y1 + K·y2 on the enriched space (standard part in one pass over the shared pattern).
  void multiplyMK(const Eigen::VectorXd& y1, const Eigen::VectorXd& y1a, const Eigen::VectorXd& y2, const Eigen::VectorXd& y2a,
                  Eigen::VectorXd& out, Eigen::VectorXd& outa) const noexcept {
    out.setZero();
    const int* outer = K_.outerIndexPtr();
    const int* inner = K_.innerIndexPtr();
    const double* kv = K_.valuePtr();
    const double* mv = M_.valuePtr();
    for (Eigen::Index c = 0; c < K_.cols(); ++c) {
      const double a = y1(c), b = y2(c);
      for (int k = outer[c]; k < outer[c + 1]; ++k) out(inner[k]) += mv[k] * a + kv[k] * b;
    }
    if (ua_.size() == 0) return;
    out.noalias() += MUA_ * y1a;
    out.noalias() += KUA_ * y2a;
    outa.noalias() = MAU_ * y1;
    outa.noalias() += KAU_ * y2;
    outa.noalias() += MAAs_ * y1a;
    outa.noalias() += KAAs_ * y2a;
  }

  // Reaction at the contact dofs: rows P of M(ü + αu̇) + K(u + βu̇) (symmetric: columns of K and M),
  // less the external force applied there: what the tool must add for equilibrium.
  void computeReaction(const Eigen::VectorXd* f) noexcept {
    for (std::size_t k = 0; k < p_dofs_.size(); ++k) {
      const int p = p_dofs_[k];
      double r = f != nullptr ? -(*f)(p) : 0.0;
      for (SparseMatrix::InnerIterator it(K_, p); it; ++it) r += it.value() * (u_(it.row()) + options_.rayleigh_beta * v_(it.row()));
      if (options_.scheme != TimeScheme::kStatic) {
        for (SparseMatrix::InnerIterator it(M_, p); it; ++it) r += it.value() * (acc_(it.row()) + options_.rayleigh_alpha * v_(it.row()));
      }
      for (SparseMatrix::InnerIterator it(KAU_, p); it; ++it) r += it.value() * (ua_(it.row()) + options_.rayleigh_beta * va_(it.row()));
      if (options_.scheme != TimeScheme::kStatic) {
        for (SparseMatrix::InnerIterator it(MAU_, p); it; ++it) r += it.value() * (acca_(it.row()) + options_.rayleigh_alpha * va_(it.row()));
      }
      reaction_(static_cast<Eigen::Index>(k)) = r;
    }
  }

  BodyOptions options_;
  Assembler assembler_;
  Enrichment enrichment_;
  std::unique_ptr<BorderedSolver<Backend>> solver_;
  std::vector<char> kind_;
  std::vector<int> free_index_, free_dofs_, p_dofs_;
  SparseMatrix K_, M_, E_;
  SparseMatrix KUA_, MUA_, EUA_, KAU_, MAU_, EAU_, KAAs_, MAAs_;
  Eigen::MatrixXd KAA_, MAA_, EAA_;
  double a0_ = 0, a1_ = 0, a2_ = 0, a3_ = 0, a4_ = 0, a5_ = 0, cK_ = 1, cM_ = 0;
  Eigen::VectorXd u_, v_, acc_, ua_, va_, acca_;
  Eigen::VectorXd rhs_, rhsA_, y1_, y2_, y1a_, y2a_, xb_, xs_;
  Eigen::VectorXd reaction_, up_;
  Eigen::MatrixXd W_, K0_, Kc_;
  int absorbed_nodes_ = 0;
  int refactors_ = 0;
  int background_refactors_ = 0;
  // A background refactor: its solver, the base it absorbs, B⁻¹·G, and the job (joined on reset).
  struct Pending {
    std::unique_ptr<BorderedSolver<Backend>> solver;
    int absorbed = 0;
    Eigen::MatrixXd G, W;
    std::future<core::Status> done;
    bool stale = false;  // an absorbed node's rows changed (or slots were renumbered) since it started
    Pending() = default;
    Pending(const Pending&) = delete;
    Pending& operator=(const Pending&) = delete;
    ~Pending() {
      if (done.valid()) done.wait();
    }
  };
  std::unique_ptr<Pending> pending_;
};

}  // namespace fulcrum::fem
