/// @file
/// `BorderedSolver`: solves [B C; Cᵀ D]·[x; y] = [r; s] with B factored once and the border (the
/// enriched dofs) handled by a Schur complement S = D − Cᵀ·B⁻¹·C that is updated column by column.
#pragma once

#include <algorithm>
#include <utility>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "fulcrum/core/status.hpp"
#include "fulcrum/fem/sparse_ldlt.hpp"

namespace fulcrum::fem {

/// The factor-once bordered solver. A cut only appends rows and columns to the system and never
/// changes the standard block B, so B is factored once. The Schur complement S = D − Cᵀ·B⁻¹·C (dense,
/// m×m) is updated column by column: a new cut element re-solves only the ≤ 12 columns of its
/// enriched nodes (Z_j = B⁻¹·C_j, one multi-right-hand-side solve) and rewrites those rows and columns
/// of S; S is then refactored (Cholesky, m³/3 flops).
///
/// A solve then either applies the kept Z (`keep_z`: one sparse solve and a dense n×m product, the
/// default) or re-solves (two sparse solves, no n×m storage). Measured with ~290 enriched dofs: at
/// 13.6k dofs keeping Z is 1.4× faster (13.0 vs 18.2 ms), at 3.6k dofs 7 % slower (docs/fem.md).
/// @tparam Backend `CholmodLdlt` or `EigenLdlt`
template <SparseLdltBackend Backend>
class BorderedSolver {
 public:
  /// @param max_border capacity of the border (m ≤ max_border)
  /// @param keep_z keep Z = B⁻¹·C and solve with one sparse solve + a GEMV instead of two sparse solves
  explicit BorderedSolver(int max_border = 600, bool keep_z = true) : cap_(max_border), keep_z_(keep_z) {}

  /// Factors the base block B (n×n, symmetric positive definite; lower triangle read) and clears the
  /// border. Setup-time.
  core::Status factorBase(const SparseMatrix& B) {
    m_ = 0;
    n_ = 0;
    const core::Status s = base_.factorize(B);
    if (s != core::Status::kOk) return s;
    n_ = static_cast<int>(B.rows());
    Z_.resize(n_, 0);
    t_.setZero(cap_);
    r0_.setZero(n_);
    S_.resize(0, 0);
    C_.resize(n_, 0);
    return core::Status::kOk;
  }

  /// Sets the border C (n×m, sparse) and D (m×m, dense, symmetric). Columns listed in `dirty` (new
  /// ones, and old ones whose C or D entries changed) are re-solved and their rows and columns of S
  /// rewritten; every other column must equal the previous call's column of the same index.
  /// Setup-time (the topology thread).
  /// @return `kCapacityExceeded` when m > max_border (nothing changed), `kSingular` when the Schur
  ///         complement is not positive definite, `kNotReady` before `factorBase`
  core::Status setBorder(const SparseMatrix& C, const Eigen::MatrixXd& D, const std::vector<int>& dirty) {
    if (n_ == 0) return core::Status::kNotReady;
    const int m = static_cast<int>(C.cols());
    if (m > cap_) return core::Status::kCapacityExceeded;
    if (C.rows() != n_ || D.rows() != m || D.cols() != m) return core::Status::kInvalidArgument;
    Eigen::MatrixXd Zd = Eigen::MatrixXd::Zero(n_, static_cast<Eigen::Index>(dirty.size()));
    for (std::size_t k = 0; k < dirty.size(); ++k) Zd.col(static_cast<Eigen::Index>(k)) = C.col(dirty[k]);
    if (!dirty.empty()) {
      const core::Status s = base_.solveInPlace(Zd);
      if (s != core::Status::kOk) return s;
      solves_ += static_cast<long>(dirty.size());
    }
    if (keep_z_ && Z_.cols() < m) Z_.conservativeResize(n_, m);
    Eigen::MatrixXd S = Eigen::MatrixXd::Zero(m, m);
    const int keep = std::min<int>(m, static_cast<int>(S_.rows()));
    S.topLeftCorner(keep, keep) = S_.topLeftCorner(keep, keep);
    for (std::size_t k = 0; k < dirty.size(); ++k) {
      const int i = dirty[k];
      Eigen::VectorXd col = D.col(i);
      col.noalias() -= C.transpose() * Zd.col(static_cast<Eigen::Index>(k));
      S.col(i) = col;
      S.row(i) = col.transpose();
      if (keep_z_) Z_.col(i) = Zd.col(static_cast<Eigen::Index>(k));
    }
    if (m > 0) {
      Eigen::LLT<Eigen::MatrixXd> llt(S);
      if (llt.info() != Eigen::Success) return core::Status::kSingular;
      schur_ = std::move(llt);
    }
    S_ = std::move(S);
    C_ = C;
    m_ = m;
    return core::Status::kOk;
  }

  /// Solves the bordered system in place: on entry `r` (n) and `s` (m) hold the right-hand side, on
  /// return the solution x and y. noexcept and allocation-free.
  core::Status solve(Eigen::VectorXd& r, Eigen::VectorXd& s) noexcept {
    if (n_ == 0) return core::Status::kNotReady;
    if (r.size() != n_ || s.size() != m_) return core::Status::kInvalidArgument;
    if (m_ > 0 && !keep_z_) r0_ = r;
    core::Status st = base_.solveInPlace(r);  // r ← B⁻¹·r
    if (st != core::Status::kOk) return st;
    if (m_ == 0) return core::Status::kOk;
    auto t = t_.head(m_);
    t = s;
    t.noalias() -= C_.transpose() * r;  // s − Cᵀ·B⁻¹·r
    schur_.matrixL().solveInPlace(t);
    schur_.matrixU().solveInPlace(t);  // y = S⁻¹·(s − Cᵀ·B⁻¹·r)
    if (keep_z_) {
      r.noalias() -= Z_.leftCols(m_) * t;  // x = B⁻¹·r − Z·y
    } else {
      r0_.noalias() -= C_ * t;  // x = B⁻¹·(r − C·y)
      r = r0_;
      st = base_.solveInPlace(r);
      if (st != core::Status::kOk) return st;
    }
    s = t;
    return core::Status::kOk;
  }

  /// Base order n.
  [[nodiscard]] int baseSize() const noexcept { return n_; }
  /// Border order m.
  [[nodiscard]] int borderSize() const noexcept { return m_; }
  /// Border capacity.
  [[nodiscard]] int capacity() const noexcept { return cap_; }
  /// The Cholesky factor of the Schur complement.
  [[nodiscard]] const Eigen::LLT<Eigen::MatrixXd>& schur() const noexcept { return schur_; }
  /// The base factorisation.
  [[nodiscard]] Backend& base() noexcept { return base_; }
  /// Sparse solves spent on border columns since construction.
  [[nodiscard]] long borderSolves() const noexcept { return solves_; }

 private:
  int cap_;
  bool keep_z_;
  int n_ = 0, m_ = 0;
  long solves_ = 0;
  Backend base_;
  SparseMatrix C_;
  Eigen::MatrixXd Z_, S_;
  Eigen::VectorXd t_, r0_;
  Eigen::LLT<Eigen::MatrixXd> schur_;
};

}  // namespace fulcrum::fem
