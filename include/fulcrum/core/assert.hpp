/// @file
/// `FULCRUM_ASSERT`: checks for programming errors, active in debug builds, with an overridable handler.
#pragma once

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace fulcrum::core {

/// Called when a `FULCRUM_ASSERT` fails: the failed expression, the message, file and line.
/// A handler may throw (tests do) or abort; if it returns, execution continues after the assertion.
using AssertHandler = void (*)(const char* expression, const char* message, const char* file, int line);

namespace detail {

/// The default handler: writes one diagnostic line to stderr and aborts, like `assert`.
inline void defaultAssertHandler(const char* expression, const char* message, const char* file,
                                 int line) {
  char buffer[512];
  const int n = std::snprintf(buffer, sizeof(buffer), "%s:%d: fulcrum assertion `%s` failed: %s\n",
                              file, line, expression, message);
  if (n > 0) std::fwrite(buffer, 1, std::strlen(buffer), stderr);
  std::abort();
}

inline std::atomic<AssertHandler>& assertHandlerSlot() noexcept {
  static std::atomic<AssertHandler> slot{&defaultAssertHandler};
  return slot;
}

}  // namespace detail

/// Installs `handler` for failed assertions (nullptr restores the default) and returns the previous one.
inline AssertHandler setAssertHandler(AssertHandler handler) noexcept {
  return detail::assertHandlerSlot().exchange(handler != nullptr ? handler
                                                                 : &detail::defaultAssertHandler);
}

/// Reports a failed assertion to the installed handler.
inline void assertionFailed(const char* expression, const char* message, const char* file, int line) {
  detail::assertHandlerSlot().load()(expression, message, file, line);
}

}  // namespace fulcrum::core

/// Checks a precondition that only a programming error can violate (wrong size, non-unit quaternion
/// passed where one is required). Compiled out under `NDEBUG` or `FULCRUM_NO_ASSERTS`; expected
/// outcomes at run time (NaN sensor data, unreachable targets) are reported by `Status`, not by this.
#if defined(NDEBUG) || defined(FULCRUM_NO_ASSERTS)
#define FULCRUM_ASSERT(cond, message) static_cast<void>(0)
#else
#define FULCRUM_ASSERT(cond, message)                                                 \
  ((cond) ? static_cast<void>(0)                                                      \
          : ::fulcrum::core::assertionFailed(#cond, message, __FILE__, __LINE__))
#endif
