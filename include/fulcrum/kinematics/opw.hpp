/// @file
/// Closed-form kinematics of ortho-parallel 6R arms (the OPW form): forward, all 8 inverse branches,
/// singularity measures, and the geometric Jacobian.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <type_traits>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "fulcrum/core/fast_atan2.hpp"
#include "fulcrum/core/finite.hpp"
#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/rotation.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/core/twist.hpp"

namespace fulcrum::kinematics {

using core::Isometry3;
using core::Matrix3;
using core::Vector3;

/// Joint vector of a 6-joint arm [rad].
template <class Scalar>
using JointVector = Eigen::Matrix<Scalar, 6, 1>;

/// Geometry of an ortho-parallel 6R arm with a spherical wrist, in the parameterisation of
/// [Brandstoetter14]: a1, a2, b, c1…c4 [m], per-joint offsets [rad] and signs (+1 or −1).
///
/// Zero joint angles put the arm straight up: J1 about the base z axis; J2 at (a1, b, c1), tilting
/// the upper arm (length c2) towards +x about y; J3 at the elbow with the offset a2 and the forearm
/// c3; J4, J5, J6 intersect at the wrist centre; the flange is c4 beyond it along the last z axis.
/// A controller angle q maps to the model angle θ = sign·q − offset.
template <class Scalar>
struct OpwParams {
  Scalar a1 = 0;  ///< shoulder offset along x [m]
  Scalar a2 = 0;  ///< elbow offset (perpendicular to the forearm) [m]
  Scalar b = 0;   ///< lateral shoulder offset along y [m]
  Scalar c1 = 0;  ///< base to shoulder height [m]
  Scalar c2 = 0;  ///< upper arm length [m]
  Scalar c3 = 0;  ///< forearm length, elbow to wrist centre [m]
  Scalar c4 = 0;  ///< wrist centre to flange [m]
  std::array<Scalar, 6> offsets{};                  ///< θ = sign·q − offset [rad]
  std::array<Scalar, 6> signs{1, 1, 1, 1, 1, 1};    ///< +1 or −1 per joint

  /// The same parameters in another scalar type.
  template <class Other>
  [[nodiscard]] OpwParams<Other> cast() const {
    OpwParams<Other> p;
    p.a1 = static_cast<Other>(a1);
    p.a2 = static_cast<Other>(a2);
    p.b = static_cast<Other>(b);
    p.c1 = static_cast<Other>(c1);
    p.c2 = static_cast<Other>(c2);
    p.c3 = static_cast<Other>(c3);
    p.c4 = static_cast<Other>(c4);
    for (int i = 0; i < 6; ++i) {
      p.offsets[i] = static_cast<Other>(offsets[i]);
      p.signs[i] = static_cast<Other>(signs[i]);
    }
    return p;
  }
};

/// The earlier name, kept for existing code (one suffix per kind: `Params` for physical parameters,
/// `Options` for run-time knobs).
template <class Scalar>
using OpwParameters [[deprecated("renamed OpwParams")]] = OpwParams<Scalar>;

/// Checks a parameter set at setup time.
/// @throws InvalidInput naming the parameter (non-finite value, c2 or c3 not positive, c4 negative,
///         a sign other than ±1)
template <class Scalar>
void validate(const OpwParams<Scalar>& p) {
  const Scalar values[] = {p.a1, p.a2, p.b, p.c1, p.c2, p.c3, p.c4};
  const char* names[] = {"a1", "a2", "b", "c1", "c2", "c3", "c4"};
  for (int i = 0; i < 7; ++i) {
    if (!std::isfinite(values[i])) throw InvalidInput(std::string("OpwParams.") + names[i], "not finite");
  }
  if (!(p.c2 > 0)) throw InvalidInput("OpwParams.c2", "the upper arm length must be positive");
  if (!(p.c3 > 0) && !(std::abs(p.a2) > 0)) throw InvalidInput("OpwParams.c3", "the forearm has zero length");
  if (p.c4 < 0) throw InvalidInput("OpwParams.c4", "must not be negative");
  for (int i = 0; i < 6; ++i) {
    const std::string item = "OpwParams joint " + std::to_string(i + 1);
    if (!(std::abs(p.offsets[i]) <= Scalar(2 * std::numbers::pi))) throw InvalidInput(item, "offset must be finite, |offset| <= 2 pi");
    if (p.signs[i] != Scalar(1) && p.signs[i] != Scalar(-1)) throw InvalidInput(item, "sign must be +1 or -1");
  }
}

/// Below these measures a branch is reported singular, and the free joint (J1 at the shoulder, J4 at
/// the wrist) is taken from the seed.
template <class Scalar>
struct OpwTolerances {
  /// |sin θ5| below which the wrist is reported singular [-].
  static constexpr Scalar kWristSingular = Scalar(1e-6);
  /// Wrist centre within this distance of the J1 axis: shoulder reported singular [m].
  static constexpr Scalar kShoulderSingular = Scalar(1e-6);
  /// 1 − |cos φ| below this: elbow reported singular [-].
  static constexpr Scalar kElbowSingular = Scalar(1e-9);
  /// Below this |sin θ5| J4 is exactly free: it is taken from the seed [-].
  static constexpr Scalar kWristFree = std::is_same_v<Scalar, float> ? Scalar(1e-6) : Scalar(1e-12);
  /// Below this radial distance J1 is exactly free: it is taken from the seed [m].
  static constexpr Scalar kShoulderFree = std::is_same_v<Scalar, float> ? Scalar(1e-6) : Scalar(1e-12);
  /// A cosine beyond ±1 by at most this is clamped (rounding at the workspace boundary) [-].
  static constexpr Scalar kReachSlack = std::is_same_v<Scalar, float> ? Scalar(1e-5) : Scalar(1e-12);
};

/// Singularity measures of one inverse branch (all ≥ 0; zero at the singularity).
template <class Scalar>
struct OpwSingularity {
  Scalar wrist = 0;     ///< |sin θ5|: J4 and J6 align at 0
  Scalar shoulder = 0;  ///< distance of the wrist centre from the J1 axis beyond b [m]: J1 free at 0
  Scalar elbow = 0;     ///< 1 − |cos φ|, φ the angle between upper arm and forearm line: stretched or folded at 0

  /// J4 and J6 nearly aligned (|sin θ5| below `OpwTolerances::kWristSingular`).
  [[nodiscard]] bool wristSingular() const noexcept { return wrist < OpwTolerances<Scalar>::kWristSingular; }
  /// Wrist centre within 1 µm of the J1 axis (`OpwTolerances::kShoulderSingular`).
  [[nodiscard]] bool shoulderSingular() const noexcept { return shoulder < OpwTolerances<Scalar>::kShoulderSingular; }
  /// Elbow stretched or folded (`OpwTolerances::kElbowSingular`).
  [[nodiscard]] bool elbowSingular() const noexcept { return elbow < OpwTolerances<Scalar>::kElbowSingular; }
  /// Any of the three.
  [[nodiscard]] bool any() const noexcept { return wristSingular() || shoulderSingular() || elbowSingular(); }
};

/// The result of `inverse`: 8 branches, each with a validity flag and singularity measures.
///
/// Branch order: bit 2 selects the wrist flip (θ4 + π, −θ5, θ6 − π), bit 1 the shoulder (front/back,
/// θ1 or θ1 + π), bit 0 the elbow (up/down). Invalid branches hold zeros, never NaN.
template <class Scalar>
struct OpwSolutions {
  std::array<JointVector<Scalar>, 8> q;          ///< joint angles [rad], wrapped to (−π, π]
  std::array<bool, 8> valid{};                   ///< true if branch i reaches the pose
  std::array<OpwSingularity<Scalar>, 8> singularity{};  ///< measures per branch

  /// Number of valid branches.
  [[nodiscard]] int count() const noexcept {
    int n = 0;
    for (bool v : valid) n += v ? 1 : 0;
    return n;
  }
};


namespace detail {

/// `validate` without exceptions, for the loop-rate functions: `kNonFiniteInput` for a NaN/Inf
/// length, offset or sign, `kInvalidArgument` for any other parameter `validate` refuses.
template <class Scalar>
[[nodiscard]] inline Status checkParameters(const OpwParams<Scalar>& p) noexcept {
  // 0·v is 0 for finite v and NaN for NaN or ±Inf: one sum tells all 19 (no branch per field).
  Scalar zero = Scalar(0) * p.a1 + Scalar(0) * p.a2 + Scalar(0) * p.b + Scalar(0) * p.c1 + Scalar(0) * p.c2 +
                Scalar(0) * p.c3 + Scalar(0) * p.c4;
  using Six = Eigen::Array<Scalar, 6, 1>;
  const Eigen::Map<const Six> offsets(p.offsets.data()), signs(p.signs.data());
  zero += (Scalar(0) * offsets + Scalar(0) * signs).sum();
  if (!(zero == Scalar(0))) return Status::kNonFiniteInput;
  const bool ok = p.c2 > 0 && (p.c3 > 0 || p.a2 != 0) && p.c4 >= 0 &&
                  offsets.abs().maxCoeff() <= Scalar(2 * std::numbers::pi) && (signs.abs() - Scalar(1)).abs().maxCoeff() == Scalar(0);
  return ok ? Status::kOk : Status::kInvalidArgument;
}

/// `core::allFinite` of a fixed-size matrix in SIMD packets: 0·x is ±0 for finite x and NaN for NaN
/// or ±∞, so the sum of 0·m tells all (no branch per coefficient). Kept here, not in core: summing
/// every coefficient makes GCC 12 warn (maybe-uninitialized) where a caller's matrix is filled
/// through a status-returning function, and the loop-rate entry points of this file are where the
/// branches per coefficient cost.
template <class Derived>
[[nodiscard]] inline bool allFiniteSimd(const Eigen::MatrixBase<Derived>& m) noexcept {
  using Scalar = typename Derived::Scalar;
  return (m.derived().array() * Scalar(0)).sum() == Scalar(0);
}

/// a wrapped to (−π, π]; |a| ≤ 5π (atan2 output ± π plus an offset validated to |offset| ≤ 2π).
template <class Scalar>
inline Scalar wrapAngle(Scalar a) noexcept {
  constexpr Scalar kPi = Scalar(std::numbers::pi);
  constexpr Scalar kTwoPi = Scalar(2 * std::numbers::pi);
  while (a > kPi) a -= kTwoPi;
  while (a <= -kPi) a += kTwoPi;
  return a;
}

/// `wrapAngle` of the N angles at `a` in Eigen's SIMD packets: `Down` steps subtract 2π where an
/// angle is above π, then `Up` steps add 2π where it is at or below −π (each exact, a mask select, so
/// no branch depends on the angles). −(2·Up + 1)π ≤ a ≤ (2·Down + 1)π.
template <int Down, int Up, int N, class Scalar>
inline void wrapAngles(Scalar* a) noexcept {
  namespace ei = Eigen::internal;
  using Packet = typename ei::packet_traits<Scalar>::type;
  constexpr int kSize = ei::packet_traits<Scalar>::size;
  const Packet pi = ei::pset1<Packet>(Scalar(std::numbers::pi)), minus_pi = ei::pset1<Packet>(Scalar(-std::numbers::pi));
  const Packet two_pi = ei::pset1<Packet>(Scalar(2 * std::numbers::pi));
  int i = 0;
  for (; i + kSize <= N; i += kSize) {
    Packet v = ei::ploadu<Packet>(a + i);
    for (int k = 0; k < Down; ++k) v = ei::psub(v, ei::pand(ei::pcmp_lt(pi, v), two_pi));
    for (int k = 0; k < Up; ++k) v = ei::padd(v, ei::pand(ei::pcmp_le(v, minus_pi), two_pi));
    ei::pstoreu(a + i, v);
  }
  for (; i < N; ++i) a[i] = wrapAngle(a[i]);
}

/// An angle as the unit complex number (cos, sin); products add angles.
template <class Scalar>
struct UnitAngle {
  Scalar c;
  Scalar s;
  static UnitAngle fromAngle(Scalar a) noexcept { return {std::cos(a), std::sin(a)}; }
  [[nodiscard]] UnitAngle operator*(const UnitAngle& o) const noexcept { return {c * o.c - s * o.s, s * o.c + c * o.s}; }
  [[nodiscard]] UnitAngle conjugate() const noexcept { return {c, -s}; }
};

/// The rounding of a stretched or folded elbow moved into the elbow angle: the wrist centre fixes φ
/// only to δφ there (it enters the position to second order), so if the wrist's in-plane tilt
/// ε = r02/r22 is within what δφ can explain, φ moves by Δφ = ε / (dθ23/dφ), dθ23/dφ = c2·A/h²
/// (A + iB = c2 + k·e^{iφ}, h = |A + iB|), and the wrist becomes exactly singular. Rare path of
/// `inverse`; `u`, `ephi` and `shape` (= (A + iB)/h) are updated only when it applies.
template <class Scalar>
inline void absorbElbowRounding(Scalar c2, Scalar k, const UnitAngle<Scalar>& psi3,
                                const UnitAngle<Scalar>& direction, Scalar M02, Scalar M22, Scalar dphi, Scalar u,
                                UnitAngle<Scalar>& ephi, UnitAngle<Scalar>& shape) noexcept {
  using std::abs;
  const UnitAngle<Scalar> e23 = direction * shape.conjugate() * ephi * psi3.conjugate();
  const Scalar r02 = e23.c * M02 - e23.s * M22;
  const Scalar r22 = e23.s * M02 + e23.c * M22;
  const Scalar A = (c2 - k) + k * u, B = k * ephi.s;
  const Scalar h2 = A * A + B * B;
  if (!(abs(r22) > Scalar(0.5) && abs(c2 * A) > Scalar(0.1) * h2)) return;
  const Scalar shift = (r02 / r22) * h2 / (c2 * A);
  if (!(abs(shift) <= dphi)) return;
  const Scalar cd = Scalar(1) - Scalar(0.5) * shift * shift;  // |Δφ| ≤ 1e-6: cos to rounding
  const Scalar u2 = u * cd + Scalar(0.5) * shift * shift - ephi.s * shift;  // 1 + cos(φ + Δφ)
  ephi = ephi * UnitAngle<Scalar>{cd, shift};
  const Scalar A2 = (c2 - k) + k * u2, B2 = k * ephi.s;
  const Scalar inv_h = Scalar(1) / std::sqrt(A2 * A2 + B2 * B2);
  shape = UnitAngle<Scalar>{A2 * inv_h, B2 * inv_h};
}

/// Rotation of the forearm frame c: Rz(θ1)·Ry(θ2 + θ3).
template <class Scalar>
inline Matrix3<Scalar> rotation0c(Scalar s1, Scalar c1, Scalar s23, Scalar c23) noexcept {
  Matrix3<Scalar> R;
  R << c1 * c23, -s1, c1 * s23,  //
      s1 * c23, c1, s1 * s23,    //
      -s23, Scalar(0), c23;
  return R;
}

/// Model angle θ_i = sign_i·q_i − offset_i of joint i (0…5) from the controller angles q.
template <class Scalar>
inline Scalar modelAngle(const OpwParams<Scalar>& p, const JointVector<Scalar>& q, int i) noexcept {
  return p.signs[i] * q.coeff(i) - p.offsets[i];
}

/// Model angles θ from controller angles q.
template <class Scalar>
inline std::array<Scalar, 6> modelAngles(const OpwParams<Scalar>& p, const JointVector<Scalar>& q) noexcept {
  std::array<Scalar, 6> t;
  for (int i = 0; i < 6; ++i) t[i] = modelAngle(p, q, i);
  return t;
}

/// Intermediate quantities of the forward kinematics, shared by `forward` and `jacobian`.
template <class Scalar>
struct OpwState {
  Scalar s1, c1, s2, c2, s4, c4, s5, c5;
  Matrix3<Scalar> R0c;   // forearm frame: Rz(θ1)·Ry(θ2 + θ3)
  Matrix3<Scalar> R;     // flange rotation
  Vector3<Scalar> C;     // wrist centre
};

template <class Scalar>
inline void opwState(const OpwParams<Scalar>& p, const JointVector<Scalar>& q, OpwState<Scalar>& st) noexcept {
  using std::cos;
  using std::sin;
  const std::array<Scalar, 6> t = modelAngles(p, q);
  st.s1 = sin(t[0]);
  st.c1 = cos(t[0]);
  st.s2 = sin(t[1]);
  st.c2 = cos(t[1]);
  const Scalar s23 = sin(t[1] + t[2]), c23 = cos(t[1] + t[2]);
  st.s4 = sin(t[3]);
  st.c4 = cos(t[3]);
  st.s5 = sin(t[4]);
  st.c5 = cos(t[4]);
  const Scalar s6 = sin(t[5]), c6 = cos(t[5]);
  // Wrist centre in the plane of the arm: upper arm c2 along θ2, forearm (c3 with the offset a2).
  const Scalar x1 = p.c2 * st.s2 + p.c3 * s23 + p.a2 * c23 + p.a1;
  const Scalar z1 = p.c2 * st.c2 + p.c3 * c23 - p.a2 * s23 + p.c1;
  st.C = Vector3<Scalar>(x1 * st.c1 - p.b * st.s1, x1 * st.s1 + p.b * st.c1, z1);
  st.R0c = rotation0c(st.s1, st.c1, s23, c23);
  Matrix3<Scalar> Rce;  // Rz(θ4)·Ry(θ5)·Rz(θ6)
  Rce << st.c4 * st.c5 * c6 - st.s4 * s6, -st.c4 * st.c5 * s6 - st.s4 * c6, st.c4 * st.s5,  //
      st.s4 * st.c5 * c6 + st.c4 * s6, -st.s4 * st.c5 * s6 + st.c4 * c6, st.s4 * st.s5,     //
      -st.s5 * c6, st.s5 * s6, st.c5;
  st.R.noalias() = st.R0c * Rce;
}

}  // namespace detail

/// Forward kinematics: the flange pose in the robot base frame.
/// @param p arm geometry
/// @param q joint angles [rad], 6×1
/// @param[out] T_base_flange flange pose; untouched unless `kOk`
/// @return `kNonFiniteInput` for NaN/Inf joints or parameters, `kInvalidArgument` for parameters
///         `validate` refuses
/// @see [Brandstoetter14] eq. (2)–(5)
template <class Scalar>
[[nodiscard]] inline Status forward(const OpwParams<Scalar>& p, const JointVector<Scalar>& q,
                                    Isometry3<Scalar>& T_base_flange) noexcept {
  if (const Status ps = detail::checkParameters(p); ps != Status::kOk) return ps;
  if (!core::allFinite(q)) return Status::kNonFiniteInput;
  detail::OpwState<Scalar> st;
  detail::opwState(p, q, st);
  T_base_flange.linear() = st.R;
  T_base_flange.translation() = st.C + p.c4 * st.R.col(2);
  T_base_flange.makeAffine();
  return Status::kOk;
}

/// Points of the kinematic skeleton in the base frame, for drawing and collision checks: base origin,
/// shoulder (J2 axis point), elbow (J3 axis point), wrist centre, flange origin.
/// @param p arm geometry
/// @param q joint angles [rad]
/// @param[out] points the five points [m]; untouched unless `kOk`
template <class Scalar>
[[nodiscard]] inline Status skeleton(const OpwParams<Scalar>& p, const JointVector<Scalar>& q,
                                     std::array<Vector3<Scalar>, 5>& points) noexcept {
  if (const Status ps = detail::checkParameters(p); ps != Status::kOk) return ps;
  if (!core::allFinite(q)) return Status::kNonFiniteInput;
  detail::OpwState<Scalar> st;
  detail::opwState(p, q, st);
  const Vector3<Scalar> shoulder(p.a1 * st.c1 - p.b * st.s1, p.a1 * st.s1 + p.b * st.c1, p.c1);
  points[0].setZero();
  points[1] = shoulder;
  points[2] = shoulder + p.c2 * Vector3<Scalar>(st.c1 * st.s2, st.s1 * st.s2, st.c2);
  points[3] = st.C;
  points[4] = st.C + p.c4 * st.R.col(2);
  return Status::kOk;
}

/// Inverse kinematics: every joint configuration (up to 8) that puts the flange at `T_base_flange`.
///
/// The arm plane is solved per shoulder choice from the wrist centre C = p − c4·z: the elbow angle from
/// the law of cosines in Kahan's factored form (1 ± cos φ as products of differences, so a stretched or
/// folded elbow loses no digits, where acos would lose half of them), then θ2 *given* θ3, so that the
/// wrist centre is reproduced exactly. The wrist solves R_ce = R_0cᵀ·R for Rz(θ4)Ry(θ5)Rz(θ6) with
/// θ5 = atan2(‖(r02, r12)‖, r22), then θ6 from Ry(θ5)ᵀRz(θ4)ᵀR_ce, which keeps the orientation exact
/// as θ5 → 0. At exact singularities the free joint comes from `q_seed` (J1 when the wrist centre is
/// on the J1 axis, J4 when J4 and J6 align): finite and deterministic.
///
/// At a stretched or folded elbow the wrist centre fixes the elbow angle only to ~√ε (1.5e-8 rad):
/// φ enters the position to second order there. When the wrist tilt that remains is within that
/// uncertainty and lies in the arm plane, φ is moved inside it so that the wrist is exactly singular,
/// and J4 follows the seed (the position changes by ~1e-16 m, the orientation stays exact).
///
/// Every angle is carried as a unit complex number (cos, sin) until the end, where the 22 output
/// angles of all branches are taken in one branch-free `core::fastAtan2Batch`. The two shoulder
/// choices run side by side as 2-vectors and the four arm branches as 4-vectors (Eigen's SIMD
/// packets; the elbow choice is the sign of sin φ), so nothing loops per branch; the singular cases
/// (free J1, J2 or J4, the stretched-elbow correction) patch single lanes. A free joint taken from
/// the seed is reduced to (−π, π] like the others, whatever the seed's magnitude.
/// @param p arm geometry (checked on every call: NaN/Inf → `kNonFiniteInput`, otherwise invalid →
///        `kInvalidArgument`, see `validate`)
/// @param T_base_flange target flange pose
/// @param q_seed configuration used for free joints at singularities [rad]
/// @param[out] out the branches; untouched unless `kOk`
/// @return `kOk` if at least one branch is valid, `kUnreachable` if none, `kNonFiniteInput`,
///         `kInvalidArgument`, `kNotNormalized` (rotation part not orthonormal)
/// @see [Brandstoetter14]
// `flatten`: everything the inverse calls is inlined into it, so its speed does not hang on the
// inliner's budget in the caller's translation unit (with Eigen's assertions on, as in the test and
// benchmark builds, GCC 12 otherwise left Eigen's small operators out of line: 265 instead of 220 ns).
template <class Scalar>
[[nodiscard]] [[gnu::flatten]] inline Status inverse(const OpwParams<Scalar>& p, const Isometry3<Scalar>& T_base_flange,
                                    const JointVector<Scalar>& q_seed, OpwSolutions<Scalar>& out) noexcept {
  using std::abs;
  using std::sqrt;
  using Tol = OpwTolerances<Scalar>;
  if (const Status ps = detail::checkParameters(p); ps != Status::kOk) return ps;
  if (!detail::allFiniteSimd(T_base_flange.matrix()) || !detail::allFiniteSimd(q_seed)) return Status::kNonFiniteInput;
  const Matrix3<Scalar> R = T_base_flange.linear();
  if (!core::isRotation(R)) return Status::kNotNormalized;
  // Model angles of the seed, needed only where a joint is free (rare): formed on demand.
  const auto seed = [&p, &q_seed](int i) { return detail::modelAngle(p, q_seed, i); };
  using C = detail::UnitAngle<Scalar>;

  const Vector3<Scalar> Cw = T_base_flange.translation() - p.c4 * Vector3<Scalar>(R.coeff(0, 2), R.coeff(1, 2), R.coeff(2, 2));  // wrist centre
  const Scalar r2 = Cw.coeff(0) * Cw.coeff(0) + Cw.coeff(1) * Cw.coeff(1);
  const Scalar rho2 = r2 - p.b * p.b;
  if (rho2 < -Tol::kReachSlack * (p.b * p.b + Scalar(1e-30))) return Status::kUnreachable;
  const Scalar rho = sqrt(rho2 > Scalar(0) ? rho2 : Scalar(0));

  // Both shoulder choices side by side (2-vectors, s = 0, 1), then the four branches as 4-vectors in
  // lane l = 2e + s (elbow e, shoulder s), so that a per-shoulder quantity fills the lanes as two copies
  // and the elbow choice is the sign of sin φ: SIMD packets throughout, no per-branch loop.
  using Pair = Eigen::Array<Scalar, 2, 1>;
  using Lanes = Eigen::Array<Scalar, 4, 1>;
  const auto both = [](const Pair& v) { return Lanes(v.coeff(0), v.coeff(1), v.coeff(0), v.coeff(1)); };
  const auto bothSigned = [](const Pair& v) { return Lanes(v.coeff(0), v.coeff(1), -v.coeff(0), -v.coeff(1)); };
  constexpr Scalar kTiny = std::numeric_limits<Scalar>::min();

  // Two shoulder choices: e^{iθ1} = e^{iα}·e^{−iβ} and −e^{iα}·e^{iβ}, α = arg(C_xy), β = arg(ρ + i b).
  Pair e1_c, e1_s;
  if (p.b == Scalar(0) && rho < Tol::kShoulderFree) {
    const C seeded = C::fromAngle(seed(0));  // wrist centre on the J1 axis: J1 is free
    e1_c = Pair(seeded.c, -seeded.c);
    e1_s = Pair(seeded.s, -seeded.s);
  } else {
    // α·β = (C_x + i C_y)(ρ + i b)/r²: one division, no square root on the way.
    const Scalar inv_r2 = Scalar(1) / r2;
    const Scalar pc = Cw.coeff(0) * rho, ps = Cw.coeff(1) * rho, bc = Cw.coeff(0) * p.b, bs = Cw.coeff(1) * p.b;
    e1_c = Pair(pc + bs, bs - pc) * inv_r2;
    e1_s = Pair(ps - bc, -(ps + bc)) * inv_r2;
  }

  const Scalar k2 = p.a2 * p.a2 + p.c3 * p.c3;
  const Scalar k = sqrt(k2);
  const Scalar inv_k = Scalar(1) / k;
  const C psi3{p.c3 * inv_k, p.a2 * inv_k};
  const Scalar inv_c2k = Scalar(1) / (p.c2 * k);
  const Scalar inv_two_c2k = Scalar(0.5) * inv_c2k;
  // Rounding of u and v (below) at a stretched or folded elbow, and the elbow-angle uncertainty it
  // leaves, with a factor 2 of margin: δφ ≈ 2·δv / max(sin φ, √δv) (at φ = 0 a v of δv reads as
  // φ = √(2δv)); measured rounding of v up to 0.6·δv.
  const Scalar dv = Scalar(4) * std::numeric_limits<Scalar>::epsilon() * (p.c2 + k) * (p.c2 + k) * inv_c2k;

  // The arm plane of each shoulder choice: wrist centre (x, z), and the law of cosines in Kahan's
  // factored form, accurate at a stretched and at a folded elbow: u = 1 + cos φ, v = 1 − cos φ, with φ
  // the angle between the upper arm and the forearm line. Reachability is known before `out` is touched.
  const Pair xs = Cw.coeff(0) * e1_c + Cw.coeff(1) * e1_s - p.a1;
  const Scalar z = Cw.coeff(2) - p.c1;
  const Pair ds = (xs * xs + z * z).sqrt();  // metre-scale values: no overflow, no need for hypot
  const Pair us = (ds - (p.c2 - k)) * (ds + (p.c2 - k)) * inv_two_c2k;
  const Pair vs = ((p.c2 + k) - ds) * ((p.c2 + k) + ds) * inv_two_c2k;
  bool reach[2];
  for (int s = 0; s < 2; ++s) reach[s] = us.coeff(s) >= -Tol::kReachSlack && vs.coeff(s) >= -Tol::kReachSlack;  // else beyond reach, or inside the fold
  if (!reach[0] && !reach[1]) return Status::kUnreachable;

  // Per shoulder: the elbow angle, the direction of the wrist centre in the arm plane (angle from z
  // towards x), the shape (c2 + k·e^{iφ})/|·| of upper arm and forearm, and the rows of Rz(θ1)ᵀ·R the
  // wrist needs (columns 0 and 2). An unreachable shoulder's values stay finite and are discarded.
  const Pair u0 = us.max(Scalar(0)), v0 = vs.max(Scalar(0));
  const Pair sphi = (u0 * v0).sqrt();  // |sin φ|
  const Pair cphi = Scalar(0.5) * (u0 - v0);
  const Pair inv_d = ds.max(kTiny).inverse();
  Pair dir_c = z * inv_d, dir_s = xs * inv_d;
  // θ2 = arg(direction) − arg(c2 + k·e^{iφ}), with c2 + k·cos φ = (c2 − k) + k·u free of cancellation;
  // both elbows share |c2 + k·e^{iφ}|, whose square k²·u·v does not wait for sin φ.
  const Pair A = (p.c2 - k) + k * u0, B = k * sphi;
  const Pair inv_h = (A * A + k2 * (u0 * v0)).max(kTiny).sqrt().inverse();
  Pair shape_c = A * inv_h, shape_s = B * inv_h;
  const Pair M00 = e1_c * R.coeff(0, 0) + e1_s * R.coeff(1, 0), M02 = e1_c * R.coeff(0, 2) + e1_s * R.coeff(1, 2);
  const Pair M10 = e1_c * R.coeff(1, 0) - e1_s * R.coeff(0, 0), M12 = e1_c * R.coeff(1, 2) - e1_s * R.coeff(0, 2);
  const Scalar M20 = R.coeff(2, 0), M22 = R.coeff(2, 2);
  bool elbow_free[2], near_singular_elbow[2];
  for (int s = 0; s < 2; ++s) {
    // A wrist centre on the shoulder itself (folded elbow with c2 = k) leaves θ2 free: from the seed.
    elbow_free[s] = ds.coeff(s) < Tol::kShoulderFree;
    // Stretched or folded elbow (δφ = 2δv / max(sin φ, √δv) above the free-wrist threshold) with the
    // wrist's out-of-plane tilt r12 = M12 at the threshold: the elbow angle may be moved (below).
    near_singular_elbow[s] = reach[s] && !elbow_free[s] &&
                             Scalar(2) * dv > Tol::kWristFree * sphi.coeff(s) && Scalar(4) * dv > Tol::kWristFree * Tol::kWristFree &&
                             abs(M12.coeff(s)) < Tol::kWristFree;  // 2δv > kWristFree·√δv without the root
  }
  if (elbow_free[0] || elbow_free[1]) {  // rare
    const C seeded = C::fromAngle(seed(1));
    for (int s = 0; s < 2; ++s) {
      if (!elbow_free[s]) continue;
      dir_c.coeffRef(s) = seeded.c, dir_s.coeffRef(s) = seeded.s;
      shape_c.coeffRef(s) = Scalar(1), shape_s.coeffRef(s) = Scalar(0);
    }
  }
  Lanes ephi_c = both(cphi), ephi_s = bothSigned(sphi);
  Lanes sh_c = both(shape_c), sh_s = bothSigned(shape_s);
  if (near_singular_elbow[0] || near_singular_elbow[1]) {  // rare: per lane, in scalars
    for (int l = 0; l < 4; ++l) {
      const int s = l % 2;
      if (!near_singular_elbow[s]) continue;
      C ephi{ephi_c.coeff(l), ephi_s.coeff(l)}, shape{sh_c.coeff(l), sh_s.coeff(l)};
      detail::absorbElbowRounding(p.c2, k, psi3, C{dir_c.coeff(s), dir_s.coeff(s)}, M02.coeff(s), M22,
                                  Scalar(2) * dv / std::max(sphi.coeff(s), sqrt(dv)), u0.coeff(s), ephi, shape);
      ephi_c.coeffRef(l) = ephi.c, ephi_s.coeffRef(l) = ephi.s, sh_c.coeffRef(l) = shape.c, sh_s.coeffRef(l) = shape.s;
    }
  }
  // e2 = direction·conj(shape) (θ2), e3 = e^{iφ}·conj(ψ3) (θ3 = φ − ψ3), e23 = e2·e3, and
  // R_ce = Ry(θ2 + θ3)ᵀ·M in the entries the wrist reads.
  const Lanes d_c = both(dir_c), d_s = both(dir_s);
  const Lanes e2_c = d_c * sh_c + d_s * sh_s, e2_s = d_s * sh_c - d_c * sh_s;
  const Lanes e3_c = ephi_c * psi3.c + ephi_s * psi3.s, e3_s = ephi_s * psi3.c - ephi_c * psi3.s;
  const Lanes e23_c = e2_c * e3_c - e2_s * e3_s, e23_s = e2_s * e3_c + e2_c * e3_s;
  const Lanes m00 = both(M00), m02 = both(M02);
  const Lanes Rce00 = e23_c * m00 - e23_s * M20;
  const Lanes Rce02 = e23_c * m02 - e23_s * M22;
  const Lanes Rce20 = e23_s * m00 + e23_c * M20;
  const Lanes Rce22 = e23_s * m02 + e23_c * M22;
  const Lanes Rce10 = both(M10), Rce12 = both(M12);
  const Lanes sin5 = (Rce02 * Rce02 + Rce12 * Rce12).sqrt();
  // e4 = (r02, r12)/sin θ5; where the wrist is exactly singular J4 is free: from the seed.
  const Lanes inv5 = sin5.max(kTiny).inverse();
  Lanes e4_c = Rce02 * inv5, e4_s = Rce12 * inv5;
  const bool any_wrist_free = (sin5 < Tol::kWristFree).any();
  if (any_wrist_free) {  // rare
    const C seeded = C::fromAngle(seed(3));
    for (int l = 0; l < 4; ++l) {
      if (sin5.coeff(l) < Tol::kWristFree) e4_c.coeffRef(l) = seeded.c, e4_s.coeffRef(l) = seeded.s;
    }
  }
  // sin θ5 projected on θ4 (equals sin5 unless J4 is free); s5² + c5² = 1 to rounding.
  const Lanes s5 = e4_c * Rce02 + e4_s * Rce12;
  const Lanes& c5 = Rce22;
  // θ6 from the O(1) entries of Rz(θ6) = Ry(θ5)ᵀ·Rz(θ4)ᵀ·R_ce: exact as θ5 → 0.
  const Lanes r6_c = c5 * (e4_c * Rce00 + e4_s * Rce10) - s5 * Rce20;
  const Lanes r6_s = e4_c * Rce10 - e4_s * Rce00;

  // One batched atan2 over the 22 output angles, joint-major so that each SIMD packet is one store:
  // θ2…θ6 of lane l in slot 4(m − 1) + l, θ1 of shoulder s in slot 20 + s; padded to whole packets.
  constexpr int kPacket = std::is_same_v<Scalar, double> ? Eigen::internal::packet_traits<double>::size : 1;
  constexpr int kSlots = (22 + kPacket - 1) / kPacket * kPacket;
  alignas(32) Scalar ang_y[kSlots], ang_x[kSlots], angle[kSlots];
  using LaneMap = Eigen::Map<Lanes>;
  using PairMap = Eigen::Map<Pair>;
  LaneMap(ang_y + 0) = e2_s, LaneMap(ang_x + 0) = e2_c;
  LaneMap(ang_y + 4) = e3_s, LaneMap(ang_x + 4) = e3_c;
  LaneMap(ang_y + 8) = e4_s, LaneMap(ang_x + 8) = e4_c;
  LaneMap(ang_y + 12) = s5, LaneMap(ang_x + 12) = c5;
  LaneMap(ang_y + 16) = r6_s, LaneMap(ang_x + 16) = r6_c;
  PairMap(ang_y + 20) = e1_s, PairMap(ang_x + 20) = e1_c;
  for (int i = 22; i < kSlots; ++i) ang_y[i] = Scalar(0), ang_x[i] = Scalar(1);
  // No pair of a reachable lane is (0, 0): e1, e2 (a unit direction times a unit shape, or the seed's
  // where they are free), e3 and e4 (a unit vector or the seed's) are unit complex numbers, (s5, c5)
  // and r6 are a column and a row of rotations to rounding. A lane of an unreachable shoulder may be
  // anything; it is discarded.
  core::fastAtan2Batch<core::Atan2Domain::kNeverBothZero>(ang_y, ang_x, angle);
  // Free joints as seeded, reduced exactly to [−π, π] (the seed may be any finite angle).
  constexpr Scalar kTwoPi = Scalar(2 * std::numbers::pi);
  for (int s = 0; s < 2; ++s) {
    if (elbow_free[s]) angle[s] = angle[2 + s] = std::remainder(seed(1), kTwoPi);
  }
  if (any_wrist_free) {
    for (int l = 0; l < 4; ++l) {
      if (sin5.coeff(l) < Tol::kWristFree) angle[8 + l] = std::remainder(seed(3), kTwoPi);
    }
  }

  // Controller angles sign·(θ + offset) of the lanes, rows 0…5 (|θ + offset| ≤ 3π: one step down, two
  // up), and of their wrist flips (θ4 + π, −θ5, θ6 − π; J1…J3 are shared): row 6 −θ5 as the others,
  // rows 7 and 8 J4 ± π and J6 ∓ π from the wrapped rows 3 and 5 (within ±2π: one step each way).
  constexpr Scalar kPi = Scalar(std::numbers::pi);
  alignas(32) Scalar qs[36];
  LaneMap(qs + 0) = (both(PairMap(angle + 20)) + p.offsets[0]) * p.signs[0];
  for (int m = 1; m < 6; ++m) LaneMap(qs + 4 * m) = (LaneMap(angle + 4 * (m - 1)) + p.offsets[m]) * p.signs[m];
  LaneMap(qs + 24) = (p.offsets[4] - LaneMap(angle + 12)) * p.signs[4];
  detail::wrapAngles<1, 2, 28>(qs);
  LaneMap(qs + 28) = LaneMap(qs + 12) + p.signs[3] * kPi;
  LaneMap(qs + 32) = LaneMap(qs + 20) - p.signs[5] * kPi;
  detail::wrapAngles<1, 1, 8>(qs + 28);

  // Branch j = 2s + e (bit 1 the shoulder, bit 0 the elbow; + 4 the wrist flip) is lane 2e + s.
  OpwSolutions<Scalar>& sol = out;
  const auto branch = [&]<int J>(std::integral_constant<int, J>) {
    constexpr int s = J / 2, l = 2 * (J % 2) + s;
    sol.valid[J] = sol.valid[J + 4] = reach[s];
    JointVector<Scalar>& q = sol.q[J];
    JointVector<Scalar>& q_flip = sol.q[J + 4];
    if (!reach[s]) {
      q.setZero();
      q_flip.setZero();
      sol.singularity[J] = sol.singularity[J + 4] = OpwSingularity<Scalar>{};
      return;
    }
    q.coeffRef(0) = q_flip.coeffRef(0) = qs[l];
    q.coeffRef(1) = q_flip.coeffRef(1) = qs[4 + l];
    q.coeffRef(2) = q_flip.coeffRef(2) = qs[8 + l];
    q.coeffRef(3) = qs[12 + l], q_flip.coeffRef(3) = qs[28 + l];
    q.coeffRef(4) = qs[16 + l], q_flip.coeffRef(4) = qs[24 + l];
    q.coeffRef(5) = qs[20 + l], q_flip.coeffRef(5) = qs[32 + l];
    const OpwSingularity<Scalar> measures{abs(s5.coeff(l)), rho, u0.coeff(s) < v0.coeff(s) ? u0.coeff(s) : v0.coeff(s)};
    sol.singularity[J] = sol.singularity[J + 4] = measures;
  };
  branch(std::integral_constant<int, 0>{});
  branch(std::integral_constant<int, 1>{});
  branch(std::integral_constant<int, 2>{});
  branch(std::integral_constant<int, 3>{});
  return Status::kOk;
}

/// `inverse` with a zero seed for the free joints at singularities.
template <class Scalar>
[[nodiscard]] inline Status inverse(const OpwParams<Scalar>& p, const Isometry3<Scalar>& T_base_flange,
                                    OpwSolutions<Scalar>& out) noexcept {
  return inverse(p, T_base_flange, JointVector<Scalar>::Zero().eval(), out);
}

/// Geometric Jacobian of the flange: columns (v of the flange origin, ω), in the base frame, with
/// respect to the controller angles q (signs included); optionally the flange pose, computed with the
/// same sines and cosines.
/// @param p arm geometry
/// @param q joint angles [rad]
/// @param[out] J_base_flange 6×6; untouched unless `kOk`
/// @param[out] T_base_flange the flange pose (may be nullptr)
template <class Scalar>
[[nodiscard]] inline Status jacobian(const OpwParams<Scalar>& p, const JointVector<Scalar>& q,
                                     Eigen::Matrix<Scalar, 6, 6>& J_base_flange,
                                     Isometry3<Scalar>* T_base_flange = nullptr) noexcept {
  if (const Status ps = detail::checkParameters(p); ps != Status::kOk) return ps;
  if (!core::allFinite(q)) return Status::kNonFiniteInput;
  detail::OpwState<Scalar> st;
  detail::opwState(p, q, st);
  // Axes: z0; y of Rz(θ1) for J2 and J3; then the wrist axes z_c, Rz(θ4)·y, and the flange z.
  const Vector3<Scalar> z0 = Vector3<Scalar>::UnitZ();
  const Vector3<Scalar> y1(-st.s1, st.c1, Scalar(0));
  const Vector3<Scalar> z4 = st.R0c.col(2);
  const Vector3<Scalar> y5 = st.R0c * Vector3<Scalar>(-st.s4, st.c4, Scalar(0));
  const Vector3<Scalar> z6 = st.R.col(2);
  const Vector3<Scalar> p2(p.a1 * st.c1 - p.b * st.s1, p.a1 * st.s1 + p.b * st.c1, p.c1);
  const Vector3<Scalar> p3 = p2 + p.c2 * Vector3<Scalar>(st.c1 * st.s2, st.s1 * st.s2, st.c2);
  const Vector3<Scalar> f = st.C + p.c4 * z6;
  const Vector3<Scalar> axes[6] = {z0, y1, y1, z4, y5, z6};
  const Vector3<Scalar> points[6] = {Vector3<Scalar>::Zero(), p2, p3, st.C, st.C, st.C};
  for (int j = 0; j < 6; ++j) {
    J_base_flange.template block<3, 1>(0, j) = p.signs[j] * axes[j].cross(f - points[j]);
    J_base_flange.template block<3, 1>(3, j) = p.signs[j] * axes[j];
  }
  if (T_base_flange != nullptr) {
    T_base_flange->linear() = st.R;
    T_base_flange->translation() = f;
    T_base_flange->makeAffine();
  }
  return Status::kOk;
}

}  // namespace fulcrum::kinematics
