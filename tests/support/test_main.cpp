// GoogleTest main for fulcrum's test executables: adds --fulcrum-scale=K (or FULCRUM_TEST_SCALE=K),
// which multiplies the size of every randomized test (fixed seeds, so a larger run is a superset).
#include <cstdlib>
#include <cstring>
#include <string>

#include <gtest/gtest.h>

#include "test_support.hpp"

namespace fulcrum::test {
namespace {
double g_scale = 1.0;
}
std::size_t randomCount(std::size_t base) {
  const double n = static_cast<double>(base) * g_scale;
  return n < 1.0 ? 1 : static_cast<std::size_t>(n);
}
}  // namespace fulcrum::test

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  if (const char* env = std::getenv("FULCRUM_TEST_SCALE")) fulcrum::test::g_scale = std::atof(env);
  for (int i = 1; i < argc; ++i) {
    constexpr const char* kFlag = "--fulcrum-scale=";
    if (std::strncmp(argv[i], kFlag, std::strlen(kFlag)) == 0) {
      fulcrum::test::g_scale = std::atof(argv[i] + std::strlen(kFlag));
    }
  }
  return RUN_ALL_TESTS();
}
