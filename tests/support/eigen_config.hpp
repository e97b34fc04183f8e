// Force-included (-include) into every test and benchmark TU, before any Eigen header.
//
// EIGEN_RUNTIME_NO_MALLOC makes Eigen check `is_malloc_allowed()` before each heap allocation. Eigen
// reports a violation through eigen_assert, which would abort the whole test binary (and is compiled
// out under NDEBUG); here it reports to the allocation guard instead, so a guarded test fails with
// a message and the others still run, in every build type.
#pragma once

#define EIGEN_RUNTIME_NO_MALLOC 1

namespace fulcrum::test {
/// Records an Eigen assertion failure (see allocation_guard.hpp); aborts outside a guard.
void eigenAssertFailed(const char* expression, const char* file, int line) noexcept;
}  // namespace fulcrum::test

#define eigen_assert(x)                                                    \
  do {                                                                     \
    if (!static_cast<bool>(x)) ::fulcrum::test::eigenAssertFailed(#x, __FILE__, __LINE__); \
  } while (false)
