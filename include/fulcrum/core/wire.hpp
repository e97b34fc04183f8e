/// @file
/// The one byte codec of fulcrum's wire formats: fixed-width integers and IEEE-754 numbers written
/// and read little-endian by shifts, so the bytes are the same on every host (the MELFA MXT packet and
/// the sealed teleoperation messages both use it). Nothing here checks a value: the decoders that use
/// it refuse what their format forbids (non-finite numbers, unknown flags). Loop code: noexcept,
/// allocation-free; the caller guarantees the byte ranges.
#pragma once

#include <bit>
#include <cstdint>

#include <Eigen/Core>

namespace fulcrum::core::wire {

/// Writes `v` into p[0..1], least significant byte first.
inline void putU16(std::uint8_t* p, std::uint16_t v) noexcept {
  p[0] = static_cast<std::uint8_t>(v & 0xFFU);
  p[1] = static_cast<std::uint8_t>(v >> 8U);
}

/// Writes `v` into p[0..3], least significant byte first.
inline void putU32(std::uint8_t* p, std::uint32_t v) noexcept {
  for (unsigned i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>((v >> (8U * i)) & 0xFFU);
}

/// Writes `v` into p[0..7], least significant byte first.
inline void putU64(std::uint8_t* p, std::uint64_t v) noexcept {
  for (unsigned i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>((v >> (8U * i)) & 0xFFU);
}

/// Reads p[0..1], least significant byte first.
[[nodiscard]] inline std::uint16_t getU16(const std::uint8_t* p) noexcept {
  return static_cast<std::uint16_t>(p[0] | (static_cast<unsigned>(p[1]) << 8U));
}

/// Reads p[0..3], least significant byte first.
[[nodiscard]] inline std::uint32_t getU32(const std::uint8_t* p) noexcept {
  std::uint32_t v = 0;
  for (unsigned i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8U * i);
  return v;
}

/// Reads p[0..7], least significant byte first.
[[nodiscard]] inline std::uint64_t getU64(const std::uint8_t* p) noexcept {
  std::uint64_t v = 0;
  for (unsigned i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8U * i);
  return v;
}

/// Writes an IEEE-754 binary32 into p[0..3] (its bit pattern, little-endian; NaN payloads kept).
inline void putF32(std::uint8_t* p, float v) noexcept { putU32(p, std::bit_cast<std::uint32_t>(v)); }

/// Reads an IEEE-754 binary32 from p[0..3].
[[nodiscard]] inline float getF32(const std::uint8_t* p) noexcept { return std::bit_cast<float>(getU32(p)); }

/// Writes an IEEE-754 binary64 into p[0..7] (its bit pattern, little-endian; NaN payloads kept).
inline void putF64(std::uint8_t* p, double v) noexcept { putU64(p, std::bit_cast<std::uint64_t>(v)); }

/// Reads an IEEE-754 binary64 from p[0..7].
[[nodiscard]] inline double getF64(const std::uint8_t* p) noexcept { return std::bit_cast<double>(getU64(p)); }

/// Writes the N doubles of a fixed-size vector into p[0..8N−1], in index order.
template <int N>
inline void putF64(std::uint8_t* p, const Eigen::Matrix<double, N, 1>& v) noexcept {
  for (int i = 0; i < N; ++i) putF64(p + 8 * i, v(i));
}

/// Reads N doubles from p[0..8N−1] into a fixed-size vector, in index order.
template <int N>
inline void getF64(const std::uint8_t* p, Eigen::Matrix<double, N, 1>& v) noexcept {
  for (int i = 0; i < N; ++i) v(i) = getF64(p + 8 * i);
}

}  // namespace fulcrum::core::wire
