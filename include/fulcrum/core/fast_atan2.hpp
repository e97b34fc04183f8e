/// @file
/// `fastAtan2`: atan2 in double to within 2 ulp of glibc's, about 3× faster; `fastAtan2Batch`: the same
/// for N independent angles at once without branches, which the closed-form inverse kinematics uses
/// for all of its output angles together.
#pragma once

#include <cmath>
#include <numbers>
#include <type_traits>

#include <Eigen/Core>

namespace fulcrum::core {

namespace detail {

/// The rational approximation of atan on |x| ≤ 0.66, x·(1 + x²·P(x²)/Q(x²)), degree 4/5 in x²: the
/// coefficients of the Cephes library's `atan` (S. Moshier); Q's leading coefficient is 1.
inline constexpr double kAtanP[5] = {-8.750608600031904122785e-1, -1.615753718733365076637e1,
                                     -7.500855792314704667340e1, -1.228866684490136173410e2,
                                     -6.485021904942025371773e1};
inline constexpr double kAtanQ[5] = {2.485846490142306297962e1, 1.650270098316988542046e2, 4.328810604912902668951e2,
                                     4.853903996359136964868e2, 1.945506571482613964425e2};
inline constexpr double kTan3PiOver8 = 2.41421356237309504880;
inline constexpr double kPiOver2 = std::numbers::pi / 2;  // fl(π/2): halving is exact
inline constexpr double kPiOver4 = std::numbers::pi / 4;
inline constexpr double kPiOver2Tail = 6.123233995736765886130e-17;  // π/2 − fl(π/2)
inline constexpr double kPiTail = 1.2246467991473531772e-16;         // π − fl(π)

/// atan(x) for x ≥ 0 in double: reduction to |x| ≤ 0.66 (through π/4 and π/2) and the rational
/// approximation above: within 1 ulp of libm on 10⁷ samples (tested).
inline double atanNonNegative(double x) noexcept {
  constexpr const double* kP = kAtanP;
  constexpr const double* kQ = kAtanQ;
  constexpr double kMoreBits = kPiOver2Tail;
  double y = 0, tail = 0;
  if (x > kTan3PiOver8) {
    y = kPiOver2;
    tail = kMoreBits;
    x = -1.0 / x;
  } else if (x > 0.66) {
    y = kPiOver4;
    tail = 0.5 * kMoreBits;
    x = (x - 1.0) / (x + 1.0);
  }
  const double z = x * x;
  const double p = (((kP[0] * z + kP[1]) * z + kP[2]) * z + kP[3]) * z + kP[4];
  const double q = ((((z + kQ[0]) * z + kQ[1]) * z + kQ[2]) * z + kQ[3]) * z + kQ[4];
  return y + ((x * (z * p / q) + tail) + x);
}

}  // namespace detail

/// atan2(y, x) ∈ [−π, π]: the angle of the point (x, y). Double: the quadrant from the signs and
/// `detail::atanNonNegative` of |y/x|, within 2 ulp of `std::atan2` (tested on 10⁶ samples over all
/// quadrants, and exactly equal at the axes); other scalar types use `std::atan2`. Non-finite input
/// goes to `std::atan2`.
template <class Scalar>
[[nodiscard]] inline Scalar fastAtan2(Scalar y, Scalar x) noexcept {
  if constexpr (!std::is_same_v<Scalar, double>) {
    return std::atan2(y, x);
  } else {
    const double r = std::abs(y / x);
    if (!(r < 1e300) || !std::isfinite(y) || !std::isfinite(x) || y == 0.0) return std::atan2(y, x);
    double a = detail::atanNonNegative(r);
    if (x < 0) a = (std::numbers::pi - a) + detail::kPiTail;
    return std::signbit(y) ? -a : a;
  }
}

/// What `fastAtan2Batch` may assume of its inputs.
enum class Atan2Domain {
  kAny,            ///< every finite pair, (±0, ±0) included (atan2's signed-zero conventions)
  kNeverBothZero,  ///< no pair is (±0, ±0), e.g. (sin, cos) of an angle: two mask steps fewer per packet
};

namespace detail {

/// `fastAtan2Batch` on one SIMD packet of Eigen's (2 doubles with SSE2, 4 with AVX; plain double
/// when Eigen does not vectorise). Every choice is a mask select: no branch depends on the data.
template <Atan2Domain kInputs, class Packet>
inline Packet atan2Packet(const Packet& y, const Packet& x) noexcept {
  namespace ei = Eigen::internal;
  const Packet zero = ei::pset1<Packet>(0.0), sign = ei::pset1<Packet>(-0.0);
  const Packet ax = ei::pabs(x), ay = ei::pabs(y);
  // |y/x| > tan 3π/8: π/2 − atan(x/|y|) (the sign of x in t, so x = ±0 give π/2 exactly);
  // 0.66 < |y/x|: π/4 + atan((|y| − |x|)/(|y| + |x|)); else atan|y/x|. `big` and `mid` are disjoint,
  // so a value that is zero outside its range is a mask `and`, and two of them an `or`.
  const Packet big = ei::pcmp_lt(ei::pmul(ei::pset1<Packet>(kTan3PiOver8), ax), ay);
  const Packet mid = ei::pandnot(ei::pcmp_lt(ei::pmul(ei::pset1<Packet>(0.66), ax), ay), big);
  const Packet num = ei::pselect(big, ei::pxor(x, sign), ei::psub(ay, ei::pand(mid, ax)));
  Packet den = ei::pselect(big, ay, ei::padd(ax, ei::pand(mid, ay)));
  if constexpr (kInputs == Atan2Domain::kAny) {
    den = ei::padd(den, ei::pand(ei::pcmp_eq(den, zero), ei::pset1<Packet>(1.0)));  // x = y = 0: t = 0
  }
  const Packet t = ei::pdiv(num, den);
  const Packet z = ei::pmul(t, t);
  // P(z) and Q(z) by Horner's rule (Q's leading coefficient is 1).
  Packet p = ei::padd(ei::pmul(ei::pset1<Packet>(kAtanP[0]), z), ei::pset1<Packet>(kAtanP[1]));
  p = ei::padd(ei::pmul(p, z), ei::pset1<Packet>(kAtanP[2]));
  p = ei::padd(ei::pmul(p, z), ei::pset1<Packet>(kAtanP[3]));
  p = ei::padd(ei::pmul(p, z), ei::pset1<Packet>(kAtanP[4]));
  Packet q = ei::padd(z, ei::pset1<Packet>(kAtanQ[0]));
  q = ei::padd(ei::pmul(q, z), ei::pset1<Packet>(kAtanQ[1]));
  q = ei::padd(ei::pmul(q, z), ei::pset1<Packet>(kAtanQ[2]));
  q = ei::padd(ei::pmul(q, z), ei::pset1<Packet>(kAtanQ[3]));
  q = ei::padd(ei::pmul(q, z), ei::pset1<Packet>(kAtanQ[4]));
  const Packet base = ei::por(ei::pand(big, ei::pset1<Packet>(kPiOver2)), ei::pand(mid, ei::pset1<Packet>(kPiOver4)));
  const Packet tail = ei::por(ei::pand(big, ei::pset1<Packet>(kPiOver2Tail)), ei::pand(mid, ei::pset1<Packet>(0.5 * kPiOver2Tail)));
  const Packet a = ei::padd(base, ei::padd(ei::padd(ei::pmul(t, ei::pdiv(ei::pmul(z, p), q)), tail), t));
  // Elsewhere x < 0 reflects: π − a. With (±0, ±0) allowed, x = −0 counts as negative (its sign bit,
  // as atan2 has it); otherwise a zero x is always in `big`, which a plain comparison leaves out.
  Packet x_negative;
  if constexpr (kInputs == Atan2Domain::kAny) {
    x_negative = ei::pandnot(ei::pcmp_lt(ei::por(ei::pset1<Packet>(1.0), ei::pand(x, sign)), zero), big);
  } else {
    x_negative = ei::pandnot(ei::pcmp_lt(x, zero), big);
  }
  const Packet b = ei::pselect(x_negative, ei::padd(ei::psub(ei::pset1<Packet>(std::numbers::pi), a), ei::pset1<Packet>(kPiTail)), a);
  return ei::por(b, ei::pand(y, sign));  // b ≥ 0: the sign of y
}

}  // namespace detail

/// atan2 of N independent pairs at once: `angle[i] = atan2(y[i], x[i])` ∈ [−π, π], within 2 ulp of
/// `std::atan2` (tested on 10⁶ samples over all quadrants; equal at the axes and at signed zeros).
///
/// The scheme of `fastAtan2` in Eigen's SIMD packets: the reduced argument is formed directly as
/// −x/|y|, (|y| − |x|)/(|y| + |x|) or |y|/|x| (one division instead of two), and the range, the
/// quadrant and the sign are mask selects, so no branch depends on the data; 2 (SSE2) or 4 (AVX)
/// angles per instruction: 24 angles ~3.5× faster than 24 scalar `fastAtan2` calls with SSE2 (106 vs 378 ns), ~5×
/// with AVX2 (docs/benchmarks.md). For double; other scalar types call `std::atan2` per element.
/// @tparam kInputs `Atan2Domain::kNeverBothZero` when no pair is (±0, ±0) — the results are the same
///         bits, a (±0, ±0) pair then gives NaN; `kAny` (default) handles it as atan2 does
/// @param y ordinates, N; finite with |y| ≤ 1e300 (precondition: beyond it the result is not atan2's)
/// @param x abscissae, N; finite with |x| ≤ 1e300
/// @param[out] angle the angles [rad], N
template <Atan2Domain kInputs = Atan2Domain::kAny, class Scalar, int N>
inline void fastAtan2Batch(const Scalar (&y)[N], const Scalar (&x)[N], Scalar (&angle)[N]) noexcept {
  if constexpr (!std::is_same_v<Scalar, double>) {
    for (int i = 0; i < N; ++i) angle[i] = std::atan2(y[i], x[i]);
  } else {
    using Packet = typename Eigen::internal::packet_traits<double>::type;
    constexpr int kSize = Eigen::internal::packet_traits<double>::size;
    int i = 0;
    for (; i + kSize <= N; i += kSize) {
      const Packet a = detail::atan2Packet<kInputs>(Eigen::internal::ploadu<Packet>(y + i),
                                                    Eigen::internal::ploadu<Packet>(x + i));
      Eigen::internal::pstoreu(angle + i, a);
    }
    for (; i < N; ++i) angle[i] = detail::atan2Packet<kInputs>(y[i], x[i]);
  }
}

}  // namespace fulcrum::core
