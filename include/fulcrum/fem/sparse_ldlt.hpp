/// @file
/// Sparse LDLᵀ backends behind one interface: CHOLMOD simplicial (the default) and Eigen's
/// `SimplicialLDLT` (the fallback). Factorisation is setup-time; the single-vector solve is
/// allocation-free after the first call.
#pragma once

#include <cholmod.h>

#include <algorithm>
#include <concepts>
#include <cstddef>
#include <vector>

#include <Eigen/Core>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>

#include "fulcrum/core/assert.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/fem/assembly.hpp"

namespace fulcrum::fem {

/// What a sparse LDLᵀ backend provides.
template <class B>
concept SparseLdltBackend = requires(B b, const SparseMatrix& A, Eigen::VectorXd& x, Eigen::MatrixXd& X) {
  { b.factorize(A) } -> std::same_as<core::Status>;  // analyse + factorise a symmetric matrix (lower triangle used)
  { b.solveInPlace(x) } -> std::same_as<core::Status>;  // x ← A⁻¹x, noexcept, no allocation after the first call
  { b.solveInPlace(X) } -> std::same_as<core::Status>;  // each column, setup-time
  // With A = Pᵀ·L·D·Lᵀ·P: x ← L⁻¹·P·x and x ← Pᵀ·L⁻ᵀ·x (noexcept, no allocation), and D⁻¹.
  { b.forwardInPlace(x) } -> std::same_as<core::Status>;
  { b.backwardInPlace(x) } -> std::same_as<core::Status>;
  { b.inversePivots() } -> std::convertible_to<const Eigen::VectorXd&>;
  { b.rows() } -> std::same_as<int>;
  { B::name() } -> std::convertible_to<const char*>;
};

/// CHOLMOD simplicial LDLᵀ (AMD ordering), called through CHOLMOD's C API so the solve can reuse its
/// workspaces (`cholmod_solve2`) and allocate nothing in the loop.
class CholmodLdlt {
 public:
  CholmodLdlt() noexcept {
    cholmod_start(&common_);
    common_.supernodal = CHOLMOD_SIMPLICIAL;
    common_.final_ll = 0;  // keep LDLᵀ
    common_.print = 0;
    // Try AMD and METIS and keep the ordering with the least fill: on 3D meshes METIS saves 8 % of
    // L's entries at 3.2k dofs and 27 % at 12.6k (the loop solve is memory-bound: its time follows).
    common_.nmethods = 2;
    common_.method[0].ordering = CHOLMOD_AMD;
    common_.method[1].ordering = CHOLMOD_METIS;
  }
  ~CholmodLdlt() { release(); cholmod_finish(&common_); }
  CholmodLdlt(const CholmodLdlt&) = delete;
  CholmodLdlt& operator=(const CholmodLdlt&) = delete;

  /// The backend's name.
  static const char* name() noexcept { return "cholmod"; }

  /// Analyses and factorises A (square, symmetric; only its lower triangle is read).
  /// @return `kSingular` when A is not positive definite (CHOLMOD's minor < n), `kInvalidArgument`
  ///         for a non-square or empty A
  [[nodiscard]] core::Status factorize(const SparseMatrix& A) {
    release();
    FULCRUM_ASSERT(A.rows() == A.cols(), "a size mismatch is a programming error");
    if (A.rows() != A.cols() || A.rows() == 0 || !A.isCompressed()) return core::Status::kInvalidArgument;
    cholmod_sparse S = view(A);
    factor_ = cholmod_analyze(&S, &common_);
    if (factor_ == nullptr) return core::Status::kSingular;
    cholmod_factorize(&S, factor_, &common_);
    if (common_.status != CHOLMOD_OK || factor_->minor < factor_->n || factor_->is_super != 0 || factor_->is_ll != 0 ||
        factor_->itype != CHOLMOD_INT) {
      release();
      return core::Status::kSingular;
    }
    n_ = static_cast<int>(A.rows());
    // Positive definite, numerically: every pivot of D positive and above 1e-13 of the largest (rigid
    // modes left free give pivots of rounding size).
    const int* Lp = static_cast<const int*>(factor_->p);
    const double* Lx = static_cast<const double*>(factor_->x);
    double dmin = Lx[Lp[0]], dmax = dmin;
    for (int j = 1; j < n_; ++j) {
      dmin = std::min(dmin, Lx[Lp[j]]);
      dmax = std::max(dmax, Lx[Lp[j]]);
    }
    if (!(dmin > 1e-13 * dmax)) {
      release();
      return core::Status::kSingular;
    }
    work_.setZero(n_);
    // Packed copy of the factor for the loop solve, by chains (fundamental supernodes): columns
    // j … j + w − 1 where each column's pattern is the next one's plus that next row. A chain is a
    // dense unit-lower triangle (packed by columns) and a dense block of its shared rows R (row-major),
    // so the solve streams contiguous values with one row index per w of them. On 3D meshes most of
    // L lives in chains of 32 columns and more (66 % at 3.2k dofs, 77 % at 12.6k).
    const int* Li = static_cast<const int*>(factor_->i);
    const int* Lnz = static_cast<const int*>(factor_->nz);
    const int* P = static_cast<const int*>(factor_->Perm);
    dinv_.resize(n_);
    perm_.assign(P, P + n_);
    chain_.assign(1, 0);
    row_ptr_.assign(1, 0);
    value_ptr_.assign(1, 0);
    rows_.clear();
    values_.clear();
    int widest = 1, tallest = 0;
    for (int j = 0; j < n_;) {
      int w = 1;
      while (j + w < n_) {
        const int a = j + w - 1, b = j + w;
        const int na = Lnz[a] - 1, nb = Lnz[b] - 1;
        if (na < 1 || Li[Lp[a] + 1] != b || nb != na - 1) break;
        bool same = true;
        for (int k = 0; k < nb && same; ++k) same = Li[Lp[a] + 2 + k] == Li[Lp[b] + 1 + k];
        if (!same) break;
        ++w;
      }
      const int last = j + w - 1, r = Lnz[last] - 1;
      for (int k = 0; k < w; ++k) dinv_(j + k) = 1.0 / Lx[Lp[j + k]];
      // Triangle: column k's rows j + k + 1 … j + w − 1 are its first w − 1 − k off-diagonal entries.
      for (int k = 0; k < w; ++k) {
        for (int q = 0; q < w - 1 - k; ++q) values_.push_back(Lx[Lp[j + k] + 1 + q]);
      }
      // Block of the shared rows, row-major: entry (i, k) is column j + k's entry at row R[i].
      for (int i = 0; i < r; ++i) {
        rows_.push_back(Li[Lp[last] + 1 + i]);
        for (int k = 0; k < w; ++k) values_.push_back(Lx[Lp[j + k] + (w - k) + i]);
      }
      j += w;
      chain_.push_back(j);
      row_ptr_.push_back(static_cast<int>(rows_.size()));
      value_ptr_.push_back(static_cast<long>(values_.size()));
      widest = std::max(widest, w);
      tallest = std::max(tallest, r);
    }
    block_.setZero(tallest);
    small_.setZero(widest);
    return core::Status::kOk;
  }

  /// x ← A⁻¹·x on CHOLMOD's simplicial factor, allocation-free: `cholmod_solve2` mallocs twice per
  /// call even with its workspaces kept, so the factor is copied once into packed arrays (L by chains
  /// of columns, D apart) and solved here: `forwardInPlace`, D⁻¹, `backwardInPlace`.
  [[nodiscard]] core::Status solveInPlace(Eigen::VectorXd& x) noexcept {
    const core::Status s = forwardInPlace(x);
    if (s != core::Status::kOk) return s;
    x.array() *= dinv_.array();
    return backwardInPlace(x);
  }
  /// x ← L⁻¹·P·x (A = Pᵀ·L·D·Lᵀ·P): the forward half of a solve; the result is in the permuted
  /// order. Work is proportional to the reach of x's nonzeros (zero entries are skipped), so a sparse
  /// right-hand side costs what its elimination-tree paths cost. noexcept, allocation-free.
  [[nodiscard]] core::Status forwardInPlace(Eigen::VectorXd& x) noexcept {
    if (factor_ == nullptr) return core::Status::kNotReady;
    FULCRUM_ASSERT(x.size() == n_, "a size mismatch is a programming error");
    if (x.size() != n_) return core::Status::kInvalidArgument;
    for (int k = 0; k < n_; ++k) work_(k) = x(perm_[static_cast<std::size_t>(k)]);
    forward(work_.data());
    x = work_;
    return core::Status::kOk;
  }
  /// x ← Pᵀ·L⁻ᵀ·x: the backward half (x in the permuted order on entry). noexcept, allocation-free.
  [[nodiscard]] core::Status backwardInPlace(Eigen::VectorXd& x) noexcept {
    if (factor_ == nullptr) return core::Status::kNotReady;
    FULCRUM_ASSERT(x.size() == n_, "a size mismatch is a programming error");
    if (x.size() != n_) return core::Status::kInvalidArgument;
    work_ = x;
    backward(work_.data());
    for (int k = 0; k < n_; ++k) x(perm_[static_cast<std::size_t>(k)]) = work_(k);
    return core::Status::kOk;
  }
  /// D⁻¹ of A = Pᵀ·L·D·Lᵀ·P (n, permuted order; empty before `factorize`).
  [[nodiscard]] const Eigen::VectorXd& inversePivots() const noexcept { return dinv_; }
  /// X ← A⁻¹·X, all columns in one call (setup-time).
  [[nodiscard]] core::Status solveInPlace(Eigen::MatrixXd& X) { return solve(X.data(), static_cast<int>(X.cols()), xk_); }

  /// Order of the factorised matrix (0 before `factorize`).
  [[nodiscard]] int rows() const noexcept { return n_; }

 private:
  struct Work {
    cholmod_dense* X = nullptr;
    cholmod_dense* Y = nullptr;
    cholmod_dense* E = nullptr;
  };

  using RowBlock = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;

  // L·y = w in place (unit diagonal), chain by chain; a chain whose entries of w are all zero is
  // skipped (a sparse right-hand side costs its reach).
  void forward(double* w) noexcept {
    const int chains = static_cast<int>(chain_.size()) - 1;
    for (int s = 0; s < chains; ++s) {
      const int j = chain_[static_cast<std::size_t>(s)], cw = chain_[static_cast<std::size_t>(s) + 1] - j;
      const double* t = values_.data() + value_ptr_[static_cast<std::size_t>(s)];
      bool zero = true;
      for (int k = 0; k < cw; ++k) {  // triangle, by columns
        const double yk = w[j + k];
        zero = zero && yk == 0.0;
        if (yk != 0.0) {
          for (int q = 0; q < cw - 1 - k; ++q) w[j + k + 1 + q] -= t[q] * yk;
        }
        t += cw - 1 - k;
      }
      const int r0 = row_ptr_[static_cast<std::size_t>(s)], r = row_ptr_[static_cast<std::size_t>(s) + 1] - r0;
      if (zero || r == 0) continue;
      const int* rows = rows_.data() + r0;
      if (cw == 1) {
        const double y = w[j];
        for (int i = 0; i < r; ++i) w[rows[i]] -= t[i] * y;
        continue;
      }
      auto b = block_.head(r);
      b.noalias() = RowBlock(t, r, cw) * Eigen::Map<const Eigen::VectorXd>(w + j, cw);
      for (int i = 0; i < r; ++i) w[rows[i]] -= b(i);
    }
  }
  // Lᵀ·z = w in place, chains in reverse.
  void backward(double* w) noexcept {
    for (int s = static_cast<int>(chain_.size()) - 2; s >= 0; --s) {
      const int j = chain_[static_cast<std::size_t>(s)], cw = chain_[static_cast<std::size_t>(s) + 1] - j;
      const int r0 = row_ptr_[static_cast<std::size_t>(s)], r = row_ptr_[static_cast<std::size_t>(s) + 1] - r0;
      const int* rows = rows_.data() + r0;
      const double* tri = values_.data() + value_ptr_[static_cast<std::size_t>(s)];
      const double* blk = tri + static_cast<std::ptrdiff_t>(cw) * (cw - 1) / 2;
      if (r > 0) {
        if (cw == 1) {
          double acc = 0.0;
          for (int i = 0; i < r; ++i) acc += blk[i] * w[rows[i]];
          w[j] -= acc;
        } else {
          auto g = block_.head(r);
          for (int i = 0; i < r; ++i) g(i) = w[rows[i]];
          auto y = small_.head(cw);
          y.noalias() = RowBlock(blk, r, cw).transpose() * g;
          for (int k = 0; k < cw; ++k) w[j + k] -= y(k);
        }
      }
      // Triangle transposed: column k's entries meet rows k + 1 … cw − 1 (already solved).
      for (int k = cw - 2; k >= 0; --k) {
        const double* t = tri + (static_cast<std::ptrdiff_t>(k) * (2 * cw - k - 1)) / 2;
        double acc = 0.0;
        for (int q = 0; q < cw - 1 - k; ++q) acc += t[q] * w[j + k + 1 + q];
        w[j + k] -= acc;
      }
    }
  }

  static cholmod_sparse view(const SparseMatrix& A) noexcept {
    cholmod_sparse S{};
    S.nrow = static_cast<std::size_t>(A.rows());
    S.ncol = static_cast<std::size_t>(A.cols());
    S.nzmax = static_cast<std::size_t>(A.nonZeros());
    S.p = const_cast<int*>(A.outerIndexPtr());     // NOLINT(cppcoreguidelines-pro-type-const-cast): CHOLMOD reads only
    S.i = const_cast<int*>(A.innerIndexPtr());     // NOLINT(cppcoreguidelines-pro-type-const-cast)
    S.x = const_cast<double*>(A.valuePtr());       // NOLINT(cppcoreguidelines-pro-type-const-cast)
    S.stype = -1;  // symmetric, lower triangle
    S.itype = CHOLMOD_INT;
    S.xtype = CHOLMOD_REAL;
    S.dtype = CHOLMOD_DOUBLE;
    S.sorted = 1;
    S.packed = 1;
    return S;
  }

  [[nodiscard]] core::Status solve(double* data, int cols, Work& w) noexcept {
    if (factor_ == nullptr) return core::Status::kNotReady;
    cholmod_dense B{};
    B.nrow = static_cast<std::size_t>(n_);
    B.ncol = static_cast<std::size_t>(cols);
    B.nzmax = B.nrow * B.ncol;
    B.d = B.nrow;
    B.x = data;
    B.xtype = CHOLMOD_REAL;
    B.dtype = CHOLMOD_DOUBLE;
    if (cholmod_solve2(CHOLMOD_A, factor_, &B, nullptr, &w.X, nullptr, &w.Y, &w.E, &common_) == 0) return core::Status::kSingular;
    const double* x = static_cast<const double*>(w.X->x);
    for (std::size_t k = 0; k < B.nzmax; ++k) data[k] = x[k];
    return core::Status::kOk;
  }

  void release() noexcept {
    for (Work* w : {&xk_}) {
      cholmod_free_dense(&w->X, &common_);
      cholmod_free_dense(&w->Y, &common_);
      cholmod_free_dense(&w->E, &common_);
    }
    if (factor_ != nullptr) cholmod_free_factor(&factor_, &common_);
    dinv_.resize(0);
    n_ = 0;
  }

  cholmod_common common_{};
  cholmod_factor* factor_ = nullptr;
  Work xk_;
  Eigen::VectorXd work_;
  std::vector<int> perm_;
  std::vector<int> chain_;       // chain s: columns chain_[s] … chain_[s + 1] − 1
  std::vector<int> row_ptr_;     // its shared rows: rows_[row_ptr_[s] …]
  std::vector<long> value_ptr_;  // its triangle then its row-major block: values_[value_ptr_[s] …]
  std::vector<int> rows_;
  std::vector<double> values_;
  Eigen::VectorXd dinv_, block_, small_;
  int n_ = 0;
};

/// Eigen's `SimplicialLDLT` (AMD ordering) with an allocation-free in-place solve.
class EigenLdlt {
 public:
  /// The backend's name.
  static const char* name() noexcept { return "eigen"; }

  /// Analyses and factorises A (only its lower triangle is read).
  /// @return `kSingular` when the factorisation fails or D has a non-positive entry
  [[nodiscard]] core::Status factorize(const SparseMatrix& A) {
    n_ = 0;
    FULCRUM_ASSERT(A.rows() == A.cols(), "a size mismatch is a programming error");
    if (A.rows() != A.cols() || A.rows() == 0) return core::Status::kInvalidArgument;
    ldlt_.compute(A);
    if (ldlt_.info() != Eigen::Success) return core::Status::kSingular;
    const Eigen::VectorXd d = ldlt_.vectorD();  // vectorD() returns a copy
    if (!(d.minCoeff() > 1e-13 * d.maxCoeff())) return core::Status::kSingular;
    dinv_ = d.cwiseInverse();
    n_ = static_cast<int>(A.rows());
    work_.resize(n_);
    return core::Status::kOk;
  }

  /// x ← A⁻¹·x, allocation-free.
  [[nodiscard]] core::Status solveInPlace(Eigen::VectorXd& x) noexcept {
    const core::Status s = forwardInPlace(x);
    if (s != core::Status::kOk) return s;
    x.array() *= dinv_.array();
    return backwardInPlace(x);
  }
  /// x ← L⁻¹·P·x (A = Pᵀ·L·D·Lᵀ·P), the result in the permuted order; allocation-free.
  [[nodiscard]] core::Status forwardInPlace(Eigen::VectorXd& x) noexcept {
    FULCRUM_ASSERT(n_ == 0 || x.size() == n_, "a size mismatch is a programming error");
    if (n_ == 0 || x.size() != n_) return core::Status::kNotReady;
    const auto& P = ldlt_.permutationP().indices();
    for (int i = 0; i < n_; ++i) work_(P(i)) = x(i);
    ldlt_.matrixL().solveInPlace(work_);
    x = work_;
    return core::Status::kOk;
  }
  /// x ← Pᵀ·L⁻ᵀ·x (x in the permuted order on entry); allocation-free.
  [[nodiscard]] core::Status backwardInPlace(Eigen::VectorXd& x) noexcept {
    FULCRUM_ASSERT(n_ == 0 || x.size() == n_, "a size mismatch is a programming error");
    if (n_ == 0 || x.size() != n_) return core::Status::kNotReady;
    const auto& P = ldlt_.permutationP().indices();
    work_ = x;
    ldlt_.matrixU().solveInPlace(work_);
    for (int i = 0; i < n_; ++i) x(i) = work_(P(i));
    return core::Status::kOk;
  }
  /// D⁻¹ (n, permuted order).
  [[nodiscard]] const Eigen::VectorXd& inversePivots() const noexcept { return dinv_; }
  /// X ← A⁻¹·X column by column (setup-time).
  [[nodiscard]] core::Status solveInPlace(Eigen::MatrixXd& X) {
    FULCRUM_ASSERT(n_ == 0 || X.rows() == n_, "a size mismatch is a programming error");
    if (n_ == 0 || X.rows() != n_) return core::Status::kNotReady;
    column_.resize(n_);
    for (Eigen::Index c = 0; c < X.cols(); ++c) {
      column_ = X.col(c);
      const core::Status s = solveInPlace(column_);
      if (s != core::Status::kOk) return s;
      X.col(c) = column_;
    }
    return core::Status::kOk;
  }

  /// Order of the factorised matrix (0 before `factorize`).
  [[nodiscard]] int rows() const noexcept { return n_; }

 private:
  Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower, Eigen::AMDOrdering<int>> ldlt_;
  Eigen::VectorXd work_, column_, dinv_;
  int n_ = 0;
};

static_assert(SparseLdltBackend<CholmodLdlt>);
static_assert(SparseLdltBackend<EigenLdlt>);

}  // namespace fulcrum::fem
