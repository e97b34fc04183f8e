// expectOk: how the examples treat a status they have no way to recover from. A call whose failure
// would mean a bug in the example (a forward kinematics of a configuration the solver just returned,
// reading a device that was opened) is checked rather than discarded: the example stops with the
// call's name and the status, instead of going on with a stale output. Statuses that are expected
// in normal operation (a stale measurement, a full delay line) are handled where they occur.
#pragma once

#include <cstdio>
#include <cstdlib>

#include "fulcrum/core/status.hpp"

namespace fulcrum::examples {

/// Stops the program with "what: status" on stderr unless `s` is `kOk`.
inline void expectOk(core::Status s, const char* what) {
  if (s == core::Status::kOk) return;
  std::fprintf(stderr, "fulcrum example: %s failed: %s\n", what, core::toString(s));
  std::exit(EXIT_FAILURE);
}

}  // namespace fulcrum::examples
