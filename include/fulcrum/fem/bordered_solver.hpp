/// @file
/// `BorderedSolver`: solves [B C; Cᵀ D]·[x; y] = [r; s] with B factored once and the border (the
/// enriched dofs) handled by extending B's LDLᵀ factor and a Schur complement S = D − Cᵀ·B⁻¹·C that
/// is updated column by column.
#pragma once

#include <algorithm>
#include <utility>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "fulcrum/core/assert.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/fem/sparse_ldlt.hpp"

namespace fulcrum::fem {

/// The factor-once bordered solver. A cut only appends rows and columns to the system and never
/// changes the standard block B, so B = Pᵀ·L·D·Lᵀ·P is factored once and the border extends that
/// factor: V = L⁻¹·P·C (n×m, sparse — column j's nonzeros are the elimination-tree reach of C_j) and
/// the Schur complement S = D_C − Cᵀ·B⁻¹·C = D_C − Vᵀ·D⁻¹·V (dense m×m, Cholesky-factored). A new cut
/// element forward-solves only the ≤ 12 columns of its enriched nodes (sparse forward solves over
/// their reach) and rewrites those rows and columns of S.
///
/// A solve then costs one sparse solve split in its halves with the border in between:
/// w = L⁻¹·P·r, y = S⁻¹·(s − Vᵀ·D⁻¹·w), x = Pᵀ·L⁻ᵀ·D⁻¹·(w − V·y) — the same memory traffic as one
/// solve plus twice nnz(V), against two solves (or one solve and a dense n×m product) without V.
/// @tparam Backend `CholmodLdlt` or `EigenLdlt`
template <SparseLdltBackend Backend>
class BorderedSolver {
 public:
  /// @param max_border capacity of the border (m ≤ max_border)
  explicit BorderedSolver(int max_border = 600) : cap_(max_border) {}

  /// Factors the base block B (n×n, symmetric positive definite; lower triangle read) and clears the
  /// border. Setup-time.
  [[nodiscard]] core::Status factorBase(const SparseMatrix& B) {
    m_ = 0;
    n_ = 0;
    const core::Status s = base_.factorize(B);
    if (s != core::Status::kOk) return s;
    n_ = static_cast<int>(B.rows());
    t_.setZero(cap_);
    q_.setZero(n_);
    S_.resize(0, 0);
    V_.resize(n_, 0);
    return core::Status::kOk;
  }

  /// Sets the border C (n×m, sparse) and D (m×m, dense, symmetric). Columns listed in `dirty` (new
  /// ones, and old ones whose C or D entries changed) are forward-solved and their rows and columns
  /// of S rewritten; every other column must equal the previous call's column of the same index.
  /// Setup-time (the topology thread).
  /// @return `kCapacityExceeded` when m > max_border, `kSingular` when the Schur complement is not
  ///         numerically positive definite (a pivot below 1e-11 of its diagonal entry; nothing
  ///         changed in either case), `kNotReady` before `factorBase`
  [[nodiscard]] core::Status setBorder(const SparseMatrix& C, const Eigen::MatrixXd& D, const std::vector<int>& dirty) {
    if (n_ == 0) return core::Status::kNotReady;
    const int m = static_cast<int>(C.cols());
    if (m > cap_) return core::Status::kCapacityExceeded;
    FULCRUM_ASSERT(C.rows() == n_ && D.rows() == m && D.cols() == m, "a size mismatch is a programming error");
    if (C.rows() != n_ || D.rows() != m || D.cols() != m) return core::Status::kInvalidArgument;
    for (int i : dirty) {
      if (i < 0 || i >= m) return core::Status::kInvalidArgument;
    }
    // New columns are built apart and committed only on success (nothing changes on failure).
    std::vector<Column> fresh(dirty.size());
    std::vector<int> source(static_cast<std::size_t>(m), -1);  // index into `fresh`, or -1: the kept column
    Eigen::VectorXd v(n_);
    for (std::size_t k = 0; k < dirty.size(); ++k) {
      const int i = dirty[k];
      v = C.col(i);
      const core::Status s = base_.forwardInPlace(v);
      if (s != core::Status::kOk) return s;
      for (int r = 0; r < n_; ++r) {
        if (v(r) != 0.0) {
          fresh[k].rows.push_back(r);
          fresh[k].values.push_back(v(r));
        }
      }
      source[static_cast<std::size_t>(i)] = static_cast<int>(k);
    }
    const int kept = static_cast<int>(V_.cols());
    for (int c = kept; c < m; ++c) {
      if (source[static_cast<std::size_t>(c)] < 0) return core::Status::kInvalidArgument;  // a new column not listed dirty
    }
    // V: the fresh columns, and the previous V's columns elsewhere.
    SparseMatrix V(n_, m);
    if (m > 0) {
      Eigen::VectorXi sizes(m);
      for (int c = 0; c < m; ++c) {
        const int k = source[static_cast<std::size_t>(c)];
        sizes(c) = k >= 0 ? static_cast<int>(fresh[static_cast<std::size_t>(k)].rows.size()) : V_.col(c).nonZeros();
      }
      V.reserve(sizes);
      for (int c = 0; c < m; ++c) {
        const int k = source[static_cast<std::size_t>(c)];
        if (k >= 0) {
          const Column& col = fresh[static_cast<std::size_t>(k)];
          for (std::size_t e = 0; e < col.rows.size(); ++e) V.insert(col.rows[e], c) = col.values[e];
        } else {
          for (SparseMatrix::InnerIterator it(V_, c); it; ++it) V.insert(static_cast<int>(it.row()), c) = it.value();
        }
      }
      V.makeCompressed();
    }
    Eigen::MatrixXd S = Eigen::MatrixXd::Zero(m, m);
    const int keep = std::min<int>(m, static_cast<int>(S_.rows()));
    S.topLeftCorner(keep, keep) = S_.topLeftCorner(keep, keep);
    const Eigen::VectorXd& dinv = base_.inversePivots();
    Eigen::VectorXd q(n_), col(m);
    for (int i : dirty) {
      q.noalias() = dinv.cwiseProduct(V.col(i).toDense());
      col = D.col(i);
      col.noalias() -= V.transpose() * q;
      S.col(i) = col;
      S.row(i) = col.transpose();
    }
    if (m > 0) {
      Eigen::LLT<Eigen::MatrixXd> llt(S);
      if (llt.info() != Eigen::Success) return core::Status::kSingular;
      // Numerically definite: each pivot keeps more than 1e-11 of its diagonal entry (a part freed by
      // the cut leaves pivots of rounding size, ~1e-16, that a plain Cholesky accepts).
      const auto& L = llt.matrixLLT();
      for (int i = 0; i < m; ++i) {
        if (!(L(i, i) * L(i, i) > 1e-11 * S(i, i))) return core::Status::kSingular;
      }
      schur_ = std::move(llt);
    }
    S_ = std::move(S);
    V_ = std::move(V);
    solves_ += static_cast<long>(dirty.size());
    m_ = m;
    return core::Status::kOk;
  }

  /// Solves the bordered system in place: on entry `r` (n) and `s` (m) hold the right-hand side, on
  /// return the solution x and y. noexcept and allocation-free.
  [[nodiscard]] core::Status solve(Eigen::VectorXd& r, Eigen::VectorXd& s) noexcept {
    if (n_ == 0) return core::Status::kNotReady;
    FULCRUM_ASSERT(r.size() == n_ && s.size() == m_, "a size mismatch is a programming error");
    if (r.size() != n_ || s.size() != m_) return core::Status::kInvalidArgument;
    if (m_ == 0) return base_.solveInPlace(r);
    core::Status st = base_.forwardInPlace(r);  // w = L⁻¹·P·r
    if (st != core::Status::kOk) return st;
    const Eigen::VectorXd& dinv = base_.inversePivots();
    q_ = dinv.cwiseProduct(r);
    auto t = t_.head(m_);
    t = s;
    t.noalias() -= V_.transpose() * q_;  // s − Cᵀ·B⁻¹·r
    schur_.matrixL().solveInPlace(t);
    schur_.matrixU().solveInPlace(t);  // y = S⁻¹·(s − Cᵀ·B⁻¹·r)
    r.noalias() -= V_ * t;              // w − V·y
    r.array() *= dinv.array();
    st = base_.backwardInPlace(r);  // x = B⁻¹·(r − C·y)
    if (st != core::Status::kOk) return st;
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
  /// The border's factor rows V = L⁻¹·P·C (n×m, permuted order).
  [[nodiscard]] const SparseMatrix& borderFactor() const noexcept { return V_; }
  /// The base factorisation.
  [[nodiscard]] Backend& base() noexcept { return base_; }
  /// Sparse forward solves spent on border columns since construction.
  [[nodiscard]] long borderSolves() const noexcept { return solves_; }

 private:
  struct Column {  // a freshly forward-solved column of V, before it is committed
    std::vector<int> rows;
    std::vector<double> values;
  };

  int cap_;
  int n_ = 0, m_ = 0;
  long solves_ = 0;
  Backend base_;
  SparseMatrix V_;
  Eigen::MatrixXd S_;
  Eigen::VectorXd t_, q_;
  Eigen::LLT<Eigen::MatrixXd> schur_;
};

}  // namespace fulcrum::fem
