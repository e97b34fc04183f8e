/// @file
/// Closed-form kinematics of ortho-parallel 6R arms (the OPW form): forward, all 8 inverse branches,
/// singularity measures, and the geometric Jacobian.
#pragma once

#include <array>
#include <cmath>
#include <limits>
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
struct OpwParameters {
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
  [[nodiscard]] OpwParameters<Other> cast() const {
    OpwParameters<Other> p;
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

/// Checks a parameter set at setup time.
/// @throws InvalidInput naming the parameter (non-finite value, c2 or c3 not positive, c4 negative,
///         a sign other than ±1)
template <class Scalar>
void validate(const OpwParameters<Scalar>& p) {
  const Scalar values[] = {p.a1, p.a2, p.b, p.c1, p.c2, p.c3, p.c4};
  const char* names[] = {"a1", "a2", "b", "c1", "c2", "c3", "c4"};
  for (int i = 0; i < 7; ++i) {
    if (!std::isfinite(values[i])) throw InvalidInput(std::string("OpwParameters.") + names[i], "not finite");
  }
  if (!(p.c2 > 0)) throw InvalidInput("OpwParameters.c2", "the upper arm length must be positive");
  if (!(p.c3 > 0) && !(std::abs(p.a2) > 0)) throw InvalidInput("OpwParameters.c3", "the forearm has zero length");
  if (p.c4 < 0) throw InvalidInput("OpwParameters.c4", "must not be negative");
  for (int i = 0; i < 6; ++i) {
    const std::string item = "OpwParameters joint " + std::to_string(i + 1);
    if (!(std::abs(p.offsets[i]) <= Scalar(2 * M_PI))) throw InvalidInput(item, "offset must be finite, |offset| <= 2 pi");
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

/// a wrapped to (−π, π]; |a| ≤ 4π (atan2 output plus an offset validated to |offset| ≤ 2π).
template <class Scalar>
inline Scalar wrapAngle(Scalar a) noexcept {
  constexpr Scalar kPi = Scalar(M_PI);
  constexpr Scalar kTwoPi = Scalar(2 * M_PI);
  while (a > kPi) a -= kTwoPi;
  while (a <= -kPi) a += kTwoPi;
  return a;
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
inline std::array<Scalar, 6> modelAngles(const OpwParameters<Scalar>& p, const JointVector<Scalar>& q) noexcept {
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
inline void opwState(const OpwParameters<Scalar>& p, const JointVector<Scalar>& q, OpwState<Scalar>& st) noexcept {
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
/// @return `kNonFiniteInput` for NaN/Inf joints
/// @see [Brandstoetter14] eq. (2)–(5)
template <class Scalar>
[[nodiscard]] inline Status forward(const OpwParameters<Scalar>& p, const JointVector<Scalar>& q,
                                    Isometry3<Scalar>& T_base_flange) noexcept {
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
[[nodiscard]] inline Status skeleton(const OpwParameters<Scalar>& p, const JointVector<Scalar>& q,
                                     std::array<Vector3<Scalar>, 5>& points) noexcept {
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
/// folded elbow loses no digits, where acos would lose half of them), then θ2 by atan2 *given* θ3, so
/// that the wrist centre is reproduced exactly. The wrist solves R_ce = R_0cᵀ·R for
/// Rz(θ4)Ry(θ5)Rz(θ6) with θ5 = atan2(‖(r02, r12)‖, r22), then θ6 from Ry(θ5)ᵀRz(θ4)ᵀR_ce, which
/// keeps the orientation exact as θ5 → 0. At exact singularities the free joint comes from `q_seed`
/// (J1 when the wrist centre is on the J1 axis, J4 when J4 and J6 align): finite and deterministic.
/// @param p arm geometry
/// @param T_base_flange target flange pose
/// @param q_seed configuration used for free joints at singularities [rad]
/// @param[out] out the branches; untouched unless `kOk`
/// @return `kOk` if at least one branch is valid, `kUnreachable` if none, `kNonFiniteInput`,
///         `kNotNormalized` (rotation part not orthonormal)
/// @see [Brandstoetter14]
template <class Scalar>
[[nodiscard]] inline Status inverse(const OpwParameters<Scalar>& p, const Isometry3<Scalar>& T_base_flange,
                                    const JointVector<Scalar>& q_seed, OpwSolutions<Scalar>& out) noexcept {
  using std::abs;
  using std::cos;
  using std::sin;
  using std::sqrt;
  using Tol = OpwTolerances<Scalar>;
  if (!core::allFinite(T_base_flange) || !core::allFinite(q_seed)) return Status::kNonFiniteInput;
  const Matrix3<Scalar> R = T_base_flange.linear();
  if (!core::isRotation(R)) return Status::kNotNormalized;
  const std::array<Scalar, 6> seed = detail::modelAngles(p, q_seed);
  // Angles are carried as unit complex numbers (cos, sin) and combined by multiplication; atan2 is
  // called once per output angle, and no sin/cos of a computed angle is ever needed.
  using C = detail::UnitAngle<Scalar>;

  const Vector3<Scalar> Cw = T_base_flange.translation() - p.c4 * R.col(2);  // wrist centre
  const Scalar r2 = Cw.x() * Cw.x() + Cw.y() * Cw.y();
  const Scalar rho2 = r2 - p.b * p.b;
  if (rho2 < -Tol::kReachSlack * (p.b * p.b + Scalar(1e-30))) return Status::kUnreachable;
  const Scalar rho = sqrt(rho2 > Scalar(0) ? rho2 : Scalar(0));

  // Two shoulder choices: e^{iθ1} = e^{iα}·e^{−iβ} and −e^{iα}·e^{iβ}, α = arg(C_xy), β = core::fastAtan2(b, ρ).
  C e1[2];
  if (p.b == Scalar(0) && rho < Tol::kShoulderFree) {
    e1[0] = C::fromAngle(seed[0]);  // wrist centre on the J1 axis: J1 is free
    e1[1] = e1[0].negated();
  } else {
    const Scalar r = sqrt(r2);
    const C alpha{Cw.x() / r, Cw.y() / r};
    const C beta{rho / r, p.b / r};
    e1[0] = alpha * beta.conjugate();
    e1[1] = (alpha * beta).negated();
  }

  const Scalar k2 = p.a2 * p.a2 + p.c3 * p.c3;
  const Scalar k = sqrt(k2);
  const C psi3{p.c3 / k, p.a2 / k};
  const Scalar psi3_angle = core::fastAtan2(p.a2, p.c3);
  const Scalar two_c2k = Scalar(2) * p.c2 * k;

  // The arm plane of each shoulder choice: wrist centre (x, z), and the law of cosines in Kahan's
  // factored form, accurate at a stretched and at a folded elbow: u = 1 + cos φ, v = 1 − cos φ, with φ
  // the angle between the upper arm and the forearm line. Reachability is known before `out` is touched.
  Scalar xs[2], zs[2], ds[2], us[2], vs[2];
  bool reach[2];
  for (int s = 0; s < 2; ++s) {
    xs[s] = Cw.x() * e1[s].c + Cw.y() * e1[s].s - p.a1;
    zs[s] = Cw.z() - p.c1;
    ds[s] = sqrt(xs[s] * xs[s] + zs[s] * zs[s]);  // metre-scale values: no overflow, no need for hypot
    us[s] = (ds[s] - (p.c2 - k)) * (ds[s] + (p.c2 - k)) / two_c2k;
    vs[s] = ((p.c2 + k) - ds[s]) * ((p.c2 + k) + ds[s]) / two_c2k;
    reach[s] = us[s] >= -Tol::kReachSlack && vs[s] >= -Tol::kReachSlack;  // else beyond reach, or inside the fold
  }
  if (!reach[0] && !reach[1]) return Status::kUnreachable;
  OpwSolutions<Scalar>& sol = out;
  for (int i = 0; i < 8; ++i) {
    sol.valid[i] = false;
    sol.q[i].setZero();
    sol.singularity[i] = OpwSingularity<Scalar>{};
  }
  for (int s = 0; s < 2; ++s) {
    if (!reach[s]) continue;
    const Scalar theta1 = e1[s].angle();
    const Scalar x = xs[s], z = zs[s], d = ds[s];
    const Scalar u = us[s] > Scalar(0) ? us[s] : Scalar(0);
    const Scalar v = vs[s] > Scalar(0) ? vs[s] : Scalar(0);
    const Scalar sphi_abs = sqrt(u * v);
    const Scalar cphi = Scalar(0.5) * (u - v);
    const Scalar phi_abs = Scalar(2) * core::fastAtan2(sqrt(v), sqrt(u));
    // A wrist centre on the shoulder itself (folded elbow with c2 = k) leaves θ2 free: from the seed.
    const bool elbow_free = d < Tol::kShoulderFree;
    const C direction = elbow_free ? C::fromAngle(seed[1]) : C{z / d, x / d};  // angle from z towards x
    for (int e = 0; e < 2; ++e) {
      const Scalar sphi = e == 0 ? sphi_abs : -sphi_abs;
      const C ephi{cphi, sphi};
      // θ2 = arg(x + i…) − arg(c2 + k·e^{iφ}); c2 + k·cos φ = (c2 − k) + k·u without cancellation.
      const Scalar A = (p.c2 - k) + k * u, B = k * sphi;
      const Scalar h = sqrt(A * A + B * B);
      const C e2 = elbow_free ? direction : direction * C{A / h, B / h}.conjugate();
      const C e23 = e2 * ephi * psi3.conjugate();  // θ2 + θ3 = θ2 + φ − ψ3
      const Scalar t2 = elbow_free ? seed[1] : e2.angle();
      const Scalar t3 = (e == 0 ? phi_abs : -phi_abs) - psi3_angle;
      const Matrix3<Scalar> Rce = detail::rotation0c(e1[s].s, e1[s].c, e23.s, e23.c).transpose() * R;
      const Scalar sin5 = sqrt(Rce(0, 2) * Rce(0, 2) + Rce(1, 2) * Rce(1, 2));
      const bool wrist_free = sin5 < Tol::kWristFree;
      const C e4 = wrist_free ? C::fromAngle(seed[3]) : C{Rce(0, 2) / sin5, Rce(1, 2) / sin5};
      // sin θ5 projected on θ4 (equals sin5 unless J4 is free).
      const Scalar s5 = e4.c * Rce(0, 2) + e4.s * Rce(1, 2);
      const Scalar c5 = Rce(2, 2);
      const Scalar t4 = wrist_free ? seed[3] : e4.angle();
      const Scalar t5 = core::fastAtan2(s5, c5);
      // θ6 from the O(1) entries of Rz(θ6) = Ry(θ5)ᵀ·Rz(θ4)ᵀ·R_ce: exact as θ5 → 0.
      const Scalar n5 = sqrt(s5 * s5 + c5 * c5);
      const Scalar m00 = (c5 / n5) * (e4.c * Rce(0, 0) + e4.s * Rce(1, 0)) - (s5 / n5) * Rce(2, 0);
      const Scalar m10 = -e4.s * Rce(0, 0) + e4.c * Rce(1, 0);
      const Scalar t6 = core::fastAtan2(m10, m00);
      constexpr Scalar kPi = Scalar(M_PI);
      const Scalar theta[2][6] = {{theta1, t2, t3, t4, t5, t6}, {theta1, t2, t3, t4 + kPi, -t5, t6 - kPi}};
      for (int w = 0; w < 2; ++w) {
        const int i = 2 * s + e + 4 * w;
        for (int j = 0; j < 6; ++j) {
          sol.q[i](j) = detail::wrapAngle((theta[w][j] + p.offsets[j]) * p.signs[j]);
        }
        sol.valid[i] = true;
        sol.singularity[i].wrist = abs(s5) / n5;
        sol.singularity[i].shoulder = rho;
        sol.singularity[i].elbow = u < v ? u : v;
      }
    }
  }
  return Status::kOk;
}

/// `inverse` with a zero seed for the free joints at singularities.
template <class Scalar>
[[nodiscard]] inline Status inverse(const OpwParameters<Scalar>& p, const Isometry3<Scalar>& T_base_flange,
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
[[nodiscard]] inline Status jacobian(const OpwParameters<Scalar>& p, const JointVector<Scalar>& q,
                                     Eigen::Matrix<Scalar, 6, 6>& J_base_flange,
                                     Isometry3<Scalar>* T_base_flange = nullptr) noexcept {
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
