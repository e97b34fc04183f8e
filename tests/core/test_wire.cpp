// core::wire: the byte codec of the MXT packet and the sealed teleoperation messages.
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "allocation_guard.hpp"
#include "fulcrum/core/wire.hpp"
#include "test_support.hpp"

namespace fulcrum::core::wire {
namespace {

TEST(Wire, WritesLeastSignificantByteFirst) {
  std::array<std::uint8_t, 8> b{};
  putU16(b.data(), 0x0102);
  EXPECT_EQ(b[0], 0x02);
  EXPECT_EQ(b[1], 0x01);
  putU32(b.data(), 0x01020304U);
  EXPECT_EQ((std::array<std::uint8_t, 4>{b[0], b[1], b[2], b[3]}), (std::array<std::uint8_t, 4>{4, 3, 2, 1}));
  putU64(b.data(), 0x0102030405060708ULL);
  EXPECT_EQ(b, (std::array<std::uint8_t, 8>{8, 7, 6, 5, 4, 3, 2, 1}));
  // IEEE-754 patterns, independent of the host: 1.0 = 0x3FF0000000000000, 1.0f = 0x3F800000,
  // -2.5 = 0xC004000000000000.
  putF64(b.data(), 1.0);
  EXPECT_EQ(b, (std::array<std::uint8_t, 8>{0, 0, 0, 0, 0, 0, 0xF0, 0x3F}));
  putF64(b.data(), -2.5);
  EXPECT_EQ(b, (std::array<std::uint8_t, 8>{0, 0, 0, 0, 0, 0, 0x04, 0xC0}));
  putF32(b.data(), 1.0F);
  EXPECT_EQ((std::array<std::uint8_t, 4>{b[0], b[1], b[2], b[3]}), (std::array<std::uint8_t, 4>{0, 0, 0x80, 0x3F}));
  const std::array<std::uint8_t, 8> pi{0x18, 0x2D, 0x44, 0x54, 0xFB, 0x21, 0x09, 0x40};  // 0x400921FB54442D18
  EXPECT_EQ(getF64(pi.data()), 3.141592653589793);
  EXPECT_EQ(getU16(pi.data()), 0x2D18);
  EXPECT_EQ(getU32(pi.data()), 0x54442D18U);
  EXPECT_EQ(getU64(pi.data()), 0x400921FB54442D18ULL);
}

TEST(Wire, EveryBitPatternRoundTripsIncludingNaNPayloadsAndInfinities) {
  std::mt19937_64 rng(test::kSeed + 41);
  std::array<std::uint8_t, 8> b{};
  for (int i = 0; i < 10000; ++i) {
    const std::uint64_t v = rng();
    putU64(b.data(), v);
    EXPECT_EQ(getU64(b.data()), v);
    const double d = std::bit_cast<double>(v);
    putF64(b.data(), d);
    EXPECT_EQ(std::bit_cast<std::uint64_t>(getF64(b.data())), v);  // NaN payloads too
    const auto u = static_cast<std::uint32_t>(v);
    putF32(b.data(), std::bit_cast<float>(u));
    EXPECT_EQ(std::bit_cast<std::uint32_t>(getF32(b.data())), u);
    putU16(b.data(), static_cast<std::uint16_t>(v));
    EXPECT_EQ(getU16(b.data()), static_cast<std::uint16_t>(v));
  }
  putF64(b.data(), std::numeric_limits<double>::infinity());
  EXPECT_EQ(getF64(b.data()), std::numeric_limits<double>::infinity());
  putF64(b.data(), -0.0);
  EXPECT_TRUE(std::signbit(getF64(b.data())));
}

TEST(Wire, VectorsInIndexOrderWithoutAllocating) {
  std::array<std::uint8_t, 24> b{};
  const Eigen::Vector3d v(1.0, -2.5, 3.141592653589793);
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  FULCRUM_EXPECT_NO_ALLOCATION({
    putF64(b.data(), v);
    getF64(b.data(), w);
  });
  EXPECT_EQ(w, v);
  EXPECT_EQ(getF64(b.data() + 8), -2.5);
}

}  // namespace
}  // namespace fulcrum::core::wire
