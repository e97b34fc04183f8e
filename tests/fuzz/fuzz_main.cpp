// libFuzzer driver for every target of targets.hpp: the target is chosen by the environment
// variable FULCRUM_FUZZ_TARGET (one binary, one compilation of the library's readers):
//   FULCRUM_FUZZ_TARGET=task_file build-fuzz/tests/fuzz/fulcrum_fuzz tests/fuzz/corpus/task_file
// Built with clang by FULCRUM_BUILD_FUZZERS=ON (scripts/fuzz.sh).
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "targets.hpp"

namespace {
const fulcrum::fuzz::Target* g_target = nullptr;
}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  const char* name = std::getenv("FULCRUM_FUZZ_TARGET");
  g_target = name != nullptr ? fulcrum::fuzz::findTarget(name) : nullptr;
  if (g_target == nullptr) {
    std::fprintf(stderr, "set FULCRUM_FUZZ_TARGET to one of:");
    for (const fulcrum::fuzz::Target& t : fulcrum::fuzz::kTargets) std::fprintf(stderr, " %s", t.name);
    std::fprintf(stderr, "\n");
    std::exit(2);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  g_target->run(std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
