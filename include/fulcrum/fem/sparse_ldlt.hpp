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

#include "fulcrum/core/status.hpp"
#include "fulcrum/fem/assembly.hpp"

namespace fulcrum::fem {

/// What a sparse LDLᵀ backend provides.
template <class B>
concept SparseLdltBackend = requires(B b, const SparseMatrix& A, Eigen::VectorXd& x, Eigen::MatrixXd& X) {
  { b.factorize(A) } -> std::same_as<core::Status>;  // analyse + factorise a symmetric matrix (lower triangle used)
  { b.solveInPlace(x) } -> std::same_as<core::Status>;  // x ← A⁻¹x, noexcept, no allocation after the first call
  { b.solveInPlace(X) } -> std::same_as<core::Status>;  // each column, setup-time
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
  }
  ~CholmodLdlt() { release(); cholmod_finish(&common_); }
  CholmodLdlt(const CholmodLdlt&) = delete;
  CholmodLdlt& operator=(const CholmodLdlt&) = delete;

  /// The backend's name.
  static const char* name() noexcept { return "cholmod"; }

  /// Analyses and factorises A (square, symmetric; only its lower triangle is read).
  /// @return `kSingular` when A is not positive definite (CHOLMOD's minor < n), `kInvalidArgument`
  ///         for a non-square or empty A
  core::Status factorize(const SparseMatrix& A) {
    release();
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
    // Packed copy of the factor for the loop solve.
    const int* Li = static_cast<const int*>(factor_->i);
    const int* Lnz = static_cast<const int*>(factor_->nz);
    const int* P = static_cast<const int*>(factor_->Perm);
    lp_.assign(static_cast<std::size_t>(n_) + 1, 0);
    li_.clear();
    lx_.clear();
    dinv_.resize(static_cast<std::size_t>(n_));
    perm_.assign(P, P + n_);
    for (int j = 0; j < n_; ++j) {
      dinv_[static_cast<std::size_t>(j)] = 1.0 / Lx[Lp[j]];
      for (int p = Lp[j] + 1; p < Lp[j] + Lnz[j]; ++p) {
        li_.push_back(Li[p]);
        lx_.push_back(Lx[p]);
      }
      lp_[static_cast<std::size_t>(j) + 1] = static_cast<int>(li_.size());
    }
    // Pair column j with j + 1 when L's pattern allows (column j = {j + 1} ∪ column j + 1, same order);
    // pairs never overlap.
    pair_.assign(static_cast<std::size_t>(n_), 0);
    for (int j = 0; j + 1 < n_; ++j) {
      const int p0 = lp_[static_cast<std::size_t>(j)], p1 = lp_[static_cast<std::size_t>(j) + 1],
                e1 = lp_[static_cast<std::size_t>(j) + 2];
      bool ok = p1 > p0 && li_[static_cast<std::size_t>(p0)] == j + 1 && (p1 - p0 - 1) == (e1 - p1);
      for (int p = p0 + 1, q = p1; ok && q < e1; ++p, ++q) ok = li_[static_cast<std::size_t>(p)] == li_[static_cast<std::size_t>(q)];
      if (ok) {
        pair_[static_cast<std::size_t>(j)] = 1;
        ++j;  // j + 1 is taken
      }
    }
    return core::Status::kOk;
  }

  /// x ← A⁻¹·x on CHOLMOD's simplicial factor (x ← P·x, L, D, Lᵀ, x ← Pᵀ·x), allocation-free:
  /// `cholmod_solve2` mallocs twice per call even with its workspaces kept, so the factor is copied
  /// once into packed arrays (strictly lower L by columns, D apart) and solved here.
  core::Status solveInPlace(Eigen::VectorXd& x) noexcept {
    if (factor_ == nullptr) return core::Status::kNotReady;
    if (x.size() != n_) return core::Status::kInvalidArgument;
    const int* lp = lp_.data();
    const int* li = li_.data();
    const double* lx = lx_.data();
    double* w = work_.data();
    for (int k = 0; k < n_; ++k) w[k] = x(perm_[static_cast<std::size_t>(k)]);
    // Columns come in chains of one or two (pair_[j]: column j + 1 has column j's pattern minus row
    // j + 1), so a pair updates w once for both columns, as CHOLMOD's own simplicial solve does.
    for (int j = 0; j < n_;) {  // L·y = w (unit diagonal)
      if (pair_[static_cast<std::size_t>(j)] != 0) {
        const int p0 = lp[j], p1 = lp[j + 1], e1 = lp[j + 2];
        const double y0 = w[j];
        const double y1 = w[j + 1] - lx[p0] * y0;
        w[j + 1] = y1;
        for (int p = p0 + 1, q = p1; q < e1; ++p, ++q) w[li[q]] -= lx[p] * y0 + lx[q] * y1;
        j += 2;
      } else {
        const double wj = w[j];
        for (int p = lp[j]; p < lp[j + 1]; ++p) w[li[p]] -= lx[p] * wj;
        j += 1;
      }
    }
    for (int j = 0; j < n_; ++j) w[j] *= dinv_[static_cast<std::size_t>(j)];
    for (int j = n_ - 1; j >= 0;) {  // Lᵀ·z = D⁻¹·y
      if (j > 0 && pair_[static_cast<std::size_t>(j - 1)] != 0) {
        const int p0 = lp[j - 1], p1 = lp[j], e1 = lp[j + 1];
        double s0 = w[j - 1], s1 = w[j];
        for (int p = p0 + 1, q = p1; q < e1; ++p, ++q) {
          const double wi = w[li[q]];
          s0 -= lx[p] * wi;
          s1 -= lx[q] * wi;
        }
        w[j] = s1;
        w[j - 1] = s0 - lx[p0] * s1;
        j -= 2;
      } else {
        double wj = w[j];
        for (int p = lp[j]; p < lp[j + 1]; ++p) wj -= lx[p] * w[li[p]];
        w[j] = wj;
        j -= 1;
      }
    }
    for (int k = 0; k < n_; ++k) x(perm_[static_cast<std::size_t>(k)]) = w[k];
    return core::Status::kOk;
  }
  /// X ← A⁻¹·X, all columns in one call (setup-time).
  core::Status solveInPlace(Eigen::MatrixXd& X) { return solve(X.data(), static_cast<int>(X.cols()), xk_); }

  /// Order of the factorised matrix (0 before `factorize`).
  [[nodiscard]] int rows() const noexcept { return n_; }

 private:
  struct Work {
    cholmod_dense* X = nullptr;
    cholmod_dense* Y = nullptr;
    cholmod_dense* E = nullptr;
  };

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

  core::Status solve(double* data, int cols, Work& w) noexcept {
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
    n_ = 0;
  }

  cholmod_common common_{};
  cholmod_factor* factor_ = nullptr;
  Work xk_;
  Eigen::VectorXd work_;
  std::vector<int> lp_, li_, perm_;
  std::vector<char> pair_;
  std::vector<double> lx_, dinv_;
  int n_ = 0;
};

/// Eigen's `SimplicialLDLT` (AMD ordering) with an allocation-free in-place solve.
class EigenLdlt {
 public:
  /// The backend's name.
  static const char* name() noexcept { return "eigen"; }

  /// Analyses and factorises A (only its lower triangle is read).
  /// @return `kSingular` when the factorisation fails or D has a non-positive entry
  core::Status factorize(const SparseMatrix& A) {
    n_ = 0;
    if (A.rows() != A.cols() || A.rows() == 0) return core::Status::kInvalidArgument;
    ldlt_.compute(A);
    if (ldlt_.info() != Eigen::Success) return core::Status::kSingular;
    d_ = ldlt_.vectorD();  // vectorD() returns a copy: keep one
    if (!(d_.minCoeff() > 1e-13 * d_.maxCoeff())) return core::Status::kSingular;
    n_ = static_cast<int>(A.rows());
    work_.resize(n_);
    return core::Status::kOk;
  }

  /// x ← A⁻¹·x, allocation-free.
  core::Status solveInPlace(Eigen::VectorXd& x) noexcept {
    if (n_ == 0 || x.size() != n_) return core::Status::kNotReady;
    const auto& P = ldlt_.permutationP().indices();
    for (int i = 0; i < n_; ++i) work_(P(i)) = x(i);  // work = P·x
    ldlt_.matrixL().solveInPlace(work_);
    work_.array() /= d_.array();
    ldlt_.matrixU().solveInPlace(work_);
    for (int i = 0; i < n_; ++i) x(i) = work_(P(i));  // x = Pᵀ·work
    return core::Status::kOk;
  }
  /// X ← A⁻¹·X column by column (setup-time).
  core::Status solveInPlace(Eigen::MatrixXd& X) {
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
  Eigen::VectorXd work_, column_, d_;
  int n_ = 0;
};

static_assert(SparseLdltBackend<CholmodLdlt>);
static_assert(SparseLdltBackend<EigenLdlt>);

}  // namespace fulcrum::fem
