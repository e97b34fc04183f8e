// fastAtan2 against std::atan2: within 2 ulp everywhere sampled, exact at the axes and special cases.
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "allocation_guard.hpp"
#include "fulcrum/core/fast_atan2.hpp"
#include "test_support.hpp"

namespace fulcrum::core {
namespace {

double ulpDistance(double a, double b) {
  if (a == b) return 0;
  const double ulp = std::nextafter(std::max(std::abs(a), std::abs(b)), std::numeric_limits<double>::infinity()) -
                     std::max(std::abs(a), std::abs(b));
  return std::abs(a - b) / ulp;
}

TEST(FastAtan2, WithinTwoUlpOfStdAtan2) {
  std::mt19937_64 rng(test::kSeed + 20);
  std::uniform_real_distribution<double> u(-1.0, 1.0), e(-12.0, 12.0);
  double worst = 0;
  for (std::size_t i = 0; i < test::randomCount(1000000); ++i) {
    const double y = u(rng) * std::pow(10.0, e(rng)), x = u(rng) * std::pow(10.0, e(rng));
    worst = std::max(worst, ulpDistance(fastAtan2(y, x), std::atan2(y, x)));
  }
  // Near-axis and near-diagonal arguments, where the reductions switch.
  for (double t = -4.0; t <= 4.0; t += 1e-4) {
    worst = std::max(worst, ulpDistance(fastAtan2(std::sin(t), std::cos(t)), std::atan2(std::sin(t), std::cos(t))));
  }
  EXPECT_LE(worst, 2.0);
  std::printf("[ atan2 ] worst difference to std::atan2: %.2f ulp\n", worst);
}

TEST(FastAtan2, SpecialCasesEqualStdAtan2) {
  const double inf = std::numeric_limits<double>::infinity();
  for (const double y : {0.0, -0.0, 1.0, -1.0, inf, -inf, 1e-300, -1e-300}) {
    for (const double x : {0.0, -0.0, 1.0, -1.0, inf, -inf, 1e-300, -1e-300}) {
      const double a = fastAtan2(y, x), b = std::atan2(y, x);
      EXPECT_LE(ulpDistance(a, b), 2.0) << y << ", " << x;
      EXPECT_EQ(std::signbit(a), std::signbit(b)) << y << ", " << x;
    }
  }
  EXPECT_TRUE(std::isnan(fastAtan2(std::nan(""), 1.0)));
  EXPECT_EQ(fastAtan2(1.0f, 1.0f), std::atan2(1.0f, 1.0f)) << "float forwards to std::atan2";
}

TEST(FastAtan2, BatchWithinTwoUlpOfStdAtan2) {
  std::mt19937_64 rng(test::kSeed + 21);
  std::uniform_real_distribution<double> u(-1.0, 1.0), e(-12.0, 12.0);
  constexpr int kN = 24;
  double y[kN], x[kN], a[kN];
  double worst = 0;
  for (std::size_t i = 0; i < test::randomCount(1000000) / kN; ++i) {
    for (int k = 0; k < kN; ++k) {
      y[k] = u(rng) * std::pow(10.0, e(rng));
      x[k] = u(rng) * std::pow(10.0, e(rng));
    }
    fastAtan2Batch(y, x, a);
    for (int k = 0; k < kN; ++k) worst = std::max(worst, ulpDistance(a[k], std::atan2(y[k], x[k])));
  }
  // Unit vectors over several turns, through every reduction boundary (tan π/8·…, 0.66, tan 3π/8).
  for (double t = -4.0; t <= 4.0; t += 1e-4 * kN) {
    for (int k = 0; k < kN; ++k) {
      y[k] = std::sin(t + 1e-4 * k);
      x[k] = std::cos(t + 1e-4 * k);
    }
    fastAtan2Batch(y, x, a);
    for (int k = 0; k < kN; ++k) worst = std::max(worst, ulpDistance(a[k], std::atan2(y[k], x[k])));
  }
  EXPECT_LE(worst, 2.0);
  std::printf("[ atan2 batch ] worst difference to std::atan2: %.2f ulp\n", worst);
}

TEST(FastAtan2, BatchEqualsStdAtan2AtAxesAndSignedZeros) {
  const double values[] = {0.0, -0.0, 1.0, -1.0, 1e-300, -1e-300, 1e300, -1e300, 0.66, -2.41421356237309504880};
  constexpr int kV = 10;
  double y[kV * kV], x[kV * kV], a[kV * kV];
  for (int i = 0; i < kV; ++i) {
    for (int j = 0; j < kV; ++j) {
      y[kV * i + j] = values[i];
      x[kV * i + j] = values[j];
    }
  }
  fastAtan2Batch(y, x, a);
  for (int k = 0; k < kV * kV; ++k) {
    const double b = std::atan2(y[k], x[k]);
    EXPECT_LE(ulpDistance(a[k], b), 2.0) << y[k] << ", " << x[k];
    EXPECT_EQ(std::signbit(a[k]), std::signbit(b)) << y[k] << ", " << x[k];
    if (y[k] == 0.0 || x[k] == 0.0) {
      EXPECT_EQ(a[k], b) << "exact on the axes: " << y[k] << ", " << x[k];
    }
  }
  float yf[2] = {1.0f, -2.0f}, xf[2] = {1.0f, 0.5f}, af[2];
  fastAtan2Batch(yf, xf, af);
  EXPECT_EQ(af[1], std::atan2(-2.0f, 0.5f)) << "float forwards to std::atan2";
}

TEST(FastAtan2, BatchForPairsNeverBothZeroGivesTheSameBits) {
  // Atan2Domain::kNeverBothZero drops the (±0, ±0) fix-ups; on every other pair the results must be
  // the same bits as kAny's: random magnitudes, unit vectors, and each axis with either signed zero.
  std::mt19937_64 rng(test::kSeed + 22);
  std::uniform_real_distribution<double> u(-1.0, 1.0), e(-12.0, 12.0);
  const double axis[] = {0.0, -0.0, 1.0, -1.0, 1e-300, -1e-300, 1e300, -1e300, 0.66, -2.41421356237309504880};
  constexpr int kN = 24;
  double y[kN], x[kN], a[kN], b[kN];
  std::size_t differing = 0, compared = 0;
  for (std::size_t i = 0; i < test::randomCount(200000) / kN; ++i) {
    for (int k = 0; k < kN; ++k) {
      const int kind = static_cast<int>(rng() % 4);
      const double t = 4.0 * u(rng);
      y[k] = kind == 0 ? u(rng) * std::pow(10.0, e(rng)) : kind == 1 ? std::sin(t) : kind == 2 ? axis[rng() % 10] : 0.0;
      x[k] = kind == 0 ? u(rng) * std::pow(10.0, e(rng)) : kind == 1 ? std::cos(t) : kind == 2 ? 0.0 : axis[rng() % 10];
      if (y[k] == 0.0 && x[k] == 0.0) x[k] = 1.0;
    }
    fastAtan2Batch(y, x, a);
    fastAtan2Batch<Atan2Domain::kNeverBothZero>(y, x, b);
    for (int k = 0; k < kN; ++k, ++compared) differing += std::memcmp(&a[k], &b[k], sizeof(double)) != 0;
  }
  EXPECT_EQ(differing, 0u) << "of " << compared;
  // The precondition's edge, as documented: a (0, 0) pair gives NaN there (kAny gives atan2's ±0, ±π).
  double y2[2] = {0.0, 1.0}, x2[2] = {0.0, 0.0}, c2[2];
  fastAtan2Batch<Atan2Domain::kNeverBothZero>(y2, x2, c2);
  EXPECT_TRUE(std::isnan(c2[0]));
  EXPECT_EQ(c2[1], std::atan2(1.0, 0.0));
}

TEST(FastAtan2, DoesNotAllocate) {
  double s = 0;
  FULCRUM_EXPECT_NO_ALLOCATION({
    for (int i = 0; i < 1000; ++i) s += fastAtan2(0.001 * i - 0.5, 0.3);
  });
  EXPECT_TRUE(std::isfinite(s));
}

}  // namespace
}  // namespace fulcrum::core
