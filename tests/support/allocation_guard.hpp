// Allocation guard for tests and benchmarks: proves that loop-rate code does not touch the heap.
//
// Two detectors, because each alone misses cases:
//  - Eigen's EIGEN_RUNTIME_NO_MALLOC check (set_is_malloc_allowed(false)) sees every Eigen heap
//    allocation, even one that a custom Eigen allocator or a future Eigen might route around malloc,
//    but nothing outside Eigen (std::vector, std::string, std::function);
//  - a counting global operator new / malloc (glibc: interposed malloc family; sanitizer builds: the
//    sanitizer's malloc hooks) sees every heap allocation of the thread, Eigen's included.
// Counting is per thread: only the thread that opened the guard is watched.
#pragma once

#include <cstddef>

namespace fulcrum::test {

/// Heap activity seen on the current thread while a guard was open.
struct AllocationCounts {
  std::size_t operator_new = 0;  ///< calls of any global operator new / new[]
  std::size_t malloc = 0;        ///< calls of malloc, calloc, realloc, aligned_alloc, posix_memalign, memalign
  std::size_t eigen = 0;         ///< Eigen allocations refused by EIGEN_RUNTIME_NO_MALLOC

  /// True when any detector fired.
  [[nodiscard]] bool any() const noexcept { return operator_new + malloc + eigen > 0; }
};

/// While alive, watches the current thread's heap with both detectors. Not reentrant across threads;
/// nested guards on one thread share counters (the inner one restores the outer one's state).
class AllocationGuard {
 public:
  AllocationGuard() noexcept;
  ~AllocationGuard();
  AllocationGuard(const AllocationGuard&) = delete;
  AllocationGuard& operator=(const AllocationGuard&) = delete;

  /// What was seen since construction.
  [[nodiscard]] AllocationCounts counts() const noexcept;

 private:
  AllocationCounts start_;
  bool previous_active_;
  bool previous_eigen_allowed_;
};

/// True if the malloc-level detector works in this build (it does with glibc and with ASan).
[[nodiscard]] bool mallocCountingAvailable() noexcept;

/// Runs `f` under a guard and returns what it allocated.
template <class F>
AllocationCounts countAllocations(F&& f) {
  AllocationGuard guard;
  f();
  return guard.counts();
}

}  // namespace fulcrum::test

/// GoogleTest assertion: the statement (or braced block) performs no heap allocation (both detectors).
#define FULCRUM_EXPECT_NO_ALLOCATION(...)                                              \
  do {                                                                                       \
    const ::fulcrum::test::AllocationCounts fulcrum_counts_ =                               \
        ::fulcrum::test::countAllocations([&] { __VA_ARGS__; });                               \
    EXPECT_FALSE(fulcrum_counts_.any())                                                      \
        << "`" #__VA_ARGS__ "` allocated: operator new " << fulcrum_counts_.operator_new       \
        << ", malloc " << fulcrum_counts_.malloc << ", Eigen " << fulcrum_counts_.eigen;     \
  } while (false)
