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
  bool ok = p.c2 > 0 && (p.c3 > 0 || p.a2 != 0) && p.c4 >= 0;
  for (int i = 0; i < 6; ++i) {
    zero += Scalar(0) * p.offsets[i] + Scalar(0) * p.signs[i];
    ok = ok && std::abs(p.offsets[i]) <= Scalar(2 * std::numbers::pi) && std::abs(p.signs[i]) == Scalar(1);
  }
  if (!(zero == Scalar(0))) return Status::kNonFiniteInput;
  return ok ? Status::kOk : Status::kInvalidArgument;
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

/// `wrapAngle` of N angles in Eigen's SIMD packets: each step subtracts or adds 2π where a mask
/// says so (exact), so no branch depends on the angles. |a| ≤ 5π.
template <class Scalar, int N>
inline void wrapAngles(Scalar (&a)[N]) noexcept {
  namespace ei = Eigen::internal;
  using Packet = typename ei::packet_traits<Scalar>::type;
  constexpr int kSize = ei::packet_traits<Scalar>::size;
  const Packet pi = ei::pset1<Packet>(Scalar(std::numbers::pi)), minus_pi = ei::pset1<Packet>(Scalar(-std::numbers::pi));
  const Packet two_pi = ei::pset1<Packet>(Scalar(2 * std::numbers::pi));
  int i = 0;
  for (; i + kSize <= N; i += kSize) {
    Packet v = ei::ploadu<Packet>(a + i);
    v = ei::psub(v, ei::pand(ei::pcmp_lt(pi, v), two_pi));
    v = ei::psub(v, ei::pand(ei::pcmp_lt(pi, v), two_pi));
    v = ei::padd(v, ei::pand(ei::pcmp_le(v, minus_pi), two_pi));
    v = ei::padd(v, ei::pand(ei::pcmp_le(v, minus_pi), two_pi));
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
  [[nodiscard]] UnitAngle negated() const noexcept { return {-c, -s}; }
  [[nodiscard]] Scalar angle() const noexcept { return core::fastAtan2(s, c); }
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

/// Model angles θ from controller angles q.
template <class Scalar>
inline std::array<Scalar, 6> modelAngles(const OpwParams<Scalar>& p, const JointVector<Scalar>& q) noexcept {
  std::array<Scalar, 6> t;
  for (int i = 0; i < 6; ++i) t[i] = p.signs[i] * q(i) - p.offsets[i];
  return t;
}

}  // namespace detail

namespace detail {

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
/// angles of all branches are taken in one branch-free `core::fastAtan2Batch`.
/// @param p arm geometry (checked on every call: NaN/Inf → `kNonFiniteInput`, otherwise invalid →
///        `kInvalidArgument`, see `validate`)
/// @param T_base_flange target flange pose
/// @param q_seed configuration used for free joints at singularities [rad]
/// @param[out] out the branches; untouched unless `kOk`
/// @return `kOk` if at least one branch is valid, `kUnreachable` if none, `kNonFiniteInput`,
///         `kInvalidArgument`, `kNotNormalized` (rotation part not orthonormal)
/// @see [Brandstoetter14]
template <class Scalar>
[[nodiscard]] inline Status inverse(const OpwParams<Scalar>& p, const Isometry3<Scalar>& T_base_flange,
                                    const JointVector<Scalar>& q_seed, OpwSolutions<Scalar>& out) noexcept {
  using std::abs;
  using std::sqrt;
  using Tol = OpwTolerances<Scalar>;
  if (const Status ps = detail::checkParameters(p); ps != Status::kOk) return ps;
  if (!core::allFinite(T_base_flange) || !core::allFinite(q_seed)) return Status::kNonFiniteInput;
  const Matrix3<Scalar> R = T_base_flange.linear();
  if (!core::isRotation(R)) return Status::kNotNormalized;
  const std::array<Scalar, 6> seed = detail::modelAngles(p, q_seed);
  using C = detail::UnitAngle<Scalar>;

  const Vector3<Scalar> Cw = T_base_flange.translation() - p.c4 * R.col(2);  // wrist centre
  const Scalar r2 = Cw.x() * Cw.x() + Cw.y() * Cw.y();
  const Scalar rho2 = r2 - p.b * p.b;
  if (rho2 < -Tol::kReachSlack * (p.b * p.b + Scalar(1e-30))) return Status::kUnreachable;
  const Scalar rho = sqrt(rho2 > Scalar(0) ? rho2 : Scalar(0));

  // Two shoulder choices: e^{iθ1} = e^{iα}·e^{−iβ} and −e^{iα}·e^{iβ}, α = arg(C_xy), β = arg(ρ + i b).
  C e1[2];
  if (p.b == Scalar(0) && rho < Tol::kShoulderFree) {
    e1[0] = C::fromAngle(seed[0]);  // wrist centre on the J1 axis: J1 is free
    e1[1] = e1[0].negated();
  } else {
    const Scalar inv_r = Scalar(1) / sqrt(r2);
    const C alpha{Cw.x() * inv_r, Cw.y() * inv_r};
    const C beta{rho * inv_r, p.b * inv_r};
    e1[0] = alpha * beta.conjugate();
    e1[1] = (alpha * beta).negated();
  }

  const Scalar k2 = p.a2 * p.a2 + p.c3 * p.c3;
  const Scalar k = sqrt(k2);
  const Scalar inv_k = Scalar(1) / k;
  const C psi3{p.c3 * inv_k, p.a2 * inv_k};
  const Scalar inv_two_c2k = Scalar(0.5) / (p.c2 * k);
  // Rounding of u and v (below) at a stretched or folded elbow, and the elbow-angle uncertainty it
  // leaves, with a factor 2 of margin: δφ ≈ 2·δv / max(sin φ, √δv) (at φ = 0 a v of δv reads as
  // φ = √(2δv)); measured rounding of v up to 0.6·δv.
  const Scalar dv = Scalar(4) * std::numeric_limits<Scalar>::epsilon() * (p.c2 + k) * (p.c2 + k) / (p.c2 * k);

  // The arm plane of each shoulder choice: wrist centre (x, z), and the law of cosines in Kahan's
  // factored form, accurate at a stretched and at a folded elbow: u = 1 + cos φ, v = 1 − cos φ, with φ
  // the angle between the upper arm and the forearm line. Reachability is known before `out` is touched.
  Scalar xs[2], zs[2], ds[2], us[2], vs[2];
  bool reach[2];
  for (int s = 0; s < 2; ++s) {
    xs[s] = Cw.x() * e1[s].c + Cw.y() * e1[s].s - p.a1;
    zs[s] = Cw.z() - p.c1;
    ds[s] = sqrt(xs[s] * xs[s] + zs[s] * zs[s]);  // metre-scale values: no overflow, no need for hypot
    us[s] = (ds[s] - (p.c2 - k)) * (ds[s] + (p.c2 - k)) * inv_two_c2k;
    vs[s] = ((p.c2 + k) - ds[s]) * ((p.c2 + k) + ds[s]) * inv_two_c2k;
    reach[s] = us[s] >= -Tol::kReachSlack && vs[s] >= -Tol::kReachSlack;  // else beyond reach, or inside the fold
  }
  if (!reach[0] && !reach[1]) return Status::kUnreachable;

  // The unit complex numbers of the output angles as (y, x) pairs for one batched atan2: θ1 of
  // shoulder s in slot s; θ2…θ6 of branch j = 2s + e (shoulder s, elbow e) in slots [2 + 5j, 7 + 5j);
  // padded to whole SIMD packets.
  constexpr int kPacket = std::is_same_v<Scalar, double> ? Eigen::internal::packet_traits<double>::size : 1;
  constexpr int kSlots = (22 + kPacket - 1) / kPacket * kPacket;
  Scalar ang_y[kSlots], ang_x[kSlots], angle[kSlots];
  for (int i = 0; i < kSlots; ++i) {
    ang_y[i] = Scalar(0);
    ang_x[i] = Scalar(1);
  }
  bool wrist_free[4] = {false, false, false, false};
  bool elbow_free[2] = {false, false};
  Scalar wrist_measure[4] = {0, 0, 0, 0};
  const Scalar sqrt_dv = sqrt(dv);
  for (int s = 0; s < 2; ++s) {
    if (!reach[s]) continue;
    const Scalar x = xs[s], z = zs[s], d = ds[s];
    const Scalar u0 = us[s] > Scalar(0) ? us[s] : Scalar(0);
    const Scalar v0 = vs[s] > Scalar(0) ? vs[s] : Scalar(0);
    const Scalar sphi_abs = sqrt(u0 * v0);
    const Scalar cphi = Scalar(0.5) * (u0 - v0);
    // A wrist centre on the shoulder itself (folded elbow with c2 = k) leaves θ2 free: from the seed.
    elbow_free[s] = d < Tol::kShoulderFree;
    const Scalar inv_d = Scalar(1) / d;
    const C direction = elbow_free[s] ? C::fromAngle(seed[1]) : C{z * inv_d, x * inv_d};  // angle from z towards x
    // θ2 = arg(direction) − arg(c2 + k·e^{iφ}), with c2 + k·cos φ = (c2 − k) + k·u free of
    // cancellation; both elbows share |c2 + k·e^{iφ}|.
    const Scalar A = (p.c2 - k) + k * u0, B = k * sphi_abs;
    const Scalar inv_h = Scalar(1) / sqrt(A * A + B * B);
    // Rz(θ1)ᵀ·R, columns 0 and 2 (all the wrist needs): rows M0, M1, M2. R_ce = Ry(θ2 + θ3)ᵀ·M.
    const C& a1 = e1[s];
    ang_y[s] = a1.s;
    ang_x[s] = a1.c;
    const Scalar M00 = a1.c * R(0, 0) + a1.s * R(1, 0), M02 = a1.c * R(0, 2) + a1.s * R(1, 2);
    const Scalar M10 = -a1.s * R(0, 0) + a1.c * R(1, 0), M12 = -a1.s * R(0, 2) + a1.c * R(1, 2);
    const Scalar M20 = R(2, 0), M22 = R(2, 2);
    // Stretched or folded elbow (δφ = 2δv / max(sin φ, √δv) above the free-wrist threshold) with the
    // wrist's out-of-plane tilt r12 = M12 at the threshold: the elbow angle may be moved (below).
    const bool near_singular_elbow =
        Scalar(2) * dv > Tol::kWristFree * std::max(sphi_abs, sqrt_dv) && abs(M12) < Tol::kWristFree && !elbow_free[s];
    for (int e = 0; e < 2; ++e) {
      const int j = 2 * s + e;
      C ephi{cphi, e == 0 ? sphi_abs : -sphi_abs};
      C shape{A * inv_h, (e == 0 ? B : -B) * inv_h};  // (c2 + k·e^{iφ}) / |·|
      if (near_singular_elbow) {
        detail::absorbElbowRounding(p.c2, k, psi3, direction, M02, M22, Scalar(2) * dv / std::max(sphi_abs, sqrt_dv), u0, ephi,
                                    shape);
      }
      const C e2 = elbow_free[s] ? direction : direction * shape.conjugate();
      const C e23 = e2 * ephi * psi3.conjugate();  // θ2 + θ3 = θ2 + φ − ψ3
      const Scalar Rce00 = e23.c * M00 - e23.s * M20;
      const Scalar Rce02 = e23.c * M02 - e23.s * M22;
      const Scalar Rce20 = e23.s * M00 + e23.c * M20;
      const Scalar Rce22 = e23.s * M02 + e23.c * M22;
      const Scalar Rce10 = M10, Rce12 = M12;
      const Scalar sin5 = sqrt(Rce02 * Rce02 + Rce12 * Rce12);
      wrist_free[j] = sin5 < Tol::kWristFree;
      C e4;
      if (wrist_free[j]) {
        e4 = C::fromAngle(seed[3]);
      } else {
        const Scalar inv5 = Scalar(1) / sin5;
        e4 = C{Rce02 * inv5, Rce12 * inv5};
      }
      // sin θ5 projected on θ4 (equals sin5 unless J4 is free); s5² + c5² = 1 to rounding.
      const Scalar s5 = e4.c * Rce02 + e4.s * Rce12;
      const Scalar c5 = Rce22;
      // θ6 from the O(1) entries of Rz(θ6) = Ry(θ5)ᵀ·Rz(θ4)ᵀ·R_ce: exact as θ5 → 0.
      const Scalar m00 = c5 * (e4.c * Rce00 + e4.s * Rce10) - s5 * Rce20;
      const Scalar m10 = -e4.s * Rce00 + e4.c * Rce10;
      const C e3 = ephi * psi3.conjugate();  // θ3 = φ − ψ3
      Scalar* y = ang_y + 2 + 5 * j;
      Scalar* xx = ang_x + 2 + 5 * j;
      y[0] = e2.s, xx[0] = e2.c;
      y[1] = e3.s, xx[1] = e3.c;
      y[2] = e4.s, xx[2] = e4.c;
      y[3] = s5, xx[3] = c5;
      y[4] = m10, xx[4] = m00;
      wrist_measure[j] = abs(s5);
    }
  }
  core::fastAtan2Batch(ang_y, ang_x, angle);

  // Controller angles sign·(θ + offset) of all 8 branches, wrapped together.
  constexpr Scalar kPi = Scalar(std::numbers::pi);
  Scalar qs[48];  // branch i, joint m at 6i + m
  for (int j = 0; j < 4; ++j) {
    const int s = j / 2;
    const Scalar* a = angle + 2 + 5 * j;
    // Free joints exactly as seeded.
    const Scalar t[6] = {angle[s], elbow_free[s] ? seed[1] : a[0], a[1], wrist_free[j] ? seed[3] : a[2], a[3], a[4]};
    const Scalar flipped[6] = {t[0], t[1], t[2], t[3] + kPi, -t[4], t[5] - kPi};
    for (int m = 0; m < 6; ++m) {
      qs[6 * j + m] = (t[m] + p.offsets[m]) * p.signs[m];
      qs[6 * (j + 4) + m] = (flipped[m] + p.offsets[m]) * p.signs[m];
    }
  }
  detail::wrapAngles(qs);

  OpwSolutions<Scalar>& sol = out;
  for (int i = 0; i < 8; ++i) {
    const int j = i % 4, s = j / 2;
    sol.valid[i] = reach[s];
    if (!reach[s]) {
      sol.q[i].setZero();
      sol.singularity[i] = OpwSingularity<Scalar>{};
      continue;
    }
    sol.q[i] = Eigen::Map<const JointVector<Scalar>>(qs + 6 * i);
    const Scalar u = us[s] > Scalar(0) ? us[s] : Scalar(0);
    const Scalar v = vs[s] > Scalar(0) ? vs[s] : Scalar(0);
    sol.singularity[i].wrist = wrist_measure[j];
    sol.singularity[i].shoulder = rho;
    sol.singularity[i].elbow = u < v ? u : v;
  }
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
