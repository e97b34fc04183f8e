// Counting allocator behind allocation_guard.hpp. Compiled once into each test and benchmark
// executable (an OBJECT library, so the replacement operator new is always linked in).
#include "allocation_guard.hpp"

#include <Eigen/Core>

#include <cstdio>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define FULCRUM_TEST_SANITIZER_HOOKS 1
// From the sanitizer runtime's public interface (sanitizer/allocator_interface.h, which GCC does not
// install on Debian): hooks called on every allocation and deallocation.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                                          void (*free_hook)(const volatile void*));
#elif defined(__GLIBC__)
#define FULCRUM_TEST_GLIBC_INTERPOSE 1
#endif

namespace fulcrum::test {
namespace {

thread_local bool g_active = false;
thread_local std::size_t g_new_calls = 0;
thread_local std::size_t g_malloc_calls = 0;
thread_local std::size_t g_eigen_calls = 0;

inline void countNew() noexcept {
  if (g_active) ++g_new_calls;
}
inline void countMalloc() noexcept {
  if (g_active) ++g_malloc_calls;
}

}  // namespace

void eigenAssertFailed(const char* expression, const char* file, int line) noexcept {
  if (g_active) {
    ++g_eigen_calls;
    return;
  }
  std::fprintf(stderr, "%s:%d: Eigen assertion `%s` failed\n", file, line, expression);
  std::abort();
}

AllocationGuard::AllocationGuard() noexcept
    : start_{g_new_calls, g_malloc_calls, g_eigen_calls},
      previous_active_(g_active),
      previous_eigen_allowed_(Eigen::internal::is_malloc_allowed()) {
  Eigen::internal::set_is_malloc_allowed(false);
  g_active = true;
}

AllocationGuard::~AllocationGuard() {
  g_active = previous_active_;
  Eigen::internal::set_is_malloc_allowed(previous_eigen_allowed_);
}

AllocationCounts AllocationGuard::counts() const noexcept {
  AllocationCounts c;
  c.operator_new = g_new_calls - start_.operator_new;
  c.malloc = g_malloc_calls - start_.malloc;
  c.eigen = g_eigen_calls - start_.eigen;
  return c;
}

#if defined(FULCRUM_TEST_SANITIZER_HOOKS)
namespace {
void sanitizerMallocHook(const volatile void*, std::size_t) { countMalloc(); }
void sanitizerFreeHook(const volatile void*) {}
const int g_hooks_installed =
    __sanitizer_install_malloc_and_free_hooks(&sanitizerMallocHook, &sanitizerFreeHook);
}  // namespace
bool mallocCountingAvailable() noexcept { return g_hooks_installed != 0; }
#elif defined(FULCRUM_TEST_GLIBC_INTERPOSE)
bool mallocCountingAvailable() noexcept { return true; }
#else
bool mallocCountingAvailable() noexcept { return false; }
#endif

}  // namespace fulcrum::test

// ---- the malloc family (glibc, non-sanitizer builds): count, then forward to glibc ----------------
#if defined(FULCRUM_TEST_GLIBC_INTERPOSE)
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) {
  fulcrum::test::countMalloc();
  return __libc_malloc(n);
}
void* calloc(std::size_t count, std::size_t n) {
  fulcrum::test::countMalloc();
  return __libc_calloc(count, n);
}
void* realloc(void* p, std::size_t n) {
  fulcrum::test::countMalloc();
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
void* memalign(std::size_t alignment, std::size_t n) {
  fulcrum::test::countMalloc();
  return __libc_memalign(alignment, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  fulcrum::test::countMalloc();
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
  fulcrum::test::countMalloc();
  void* p = __libc_memalign(alignment, n);
  if (p == nullptr) return 12;  // ENOMEM
  *out = p;
  return 0;
}
}
#endif

// ---- global operator new / delete: count, then use the malloc family -------------------------------
namespace {
void* allocateOrThrow(std::size_t n) {
  fulcrum::test::countNew();
  if (n == 0) n = 1;
  void* p = std::malloc(n);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* allocateAligned(std::size_t n, std::align_val_t alignment) {
  fulcrum::test::countNew();
  if (n == 0) n = 1;
  const auto a = static_cast<std::size_t>(alignment);
  void* p = std::aligned_alloc(a, (n + a - 1) / a * a);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t n) { return allocateOrThrow(n); }
void* operator new[](std::size_t n) { return allocateOrThrow(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  fulcrum::test::countNew();
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  fulcrum::test::countNew();
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new(std::size_t n, std::align_val_t a) { return allocateAligned(n, a); }
void* operator new[](std::size_t n, std::align_val_t a) { return allocateAligned(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
