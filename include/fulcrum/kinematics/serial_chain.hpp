/// @file
/// A generic serial chain in standard Denavit–Hartenberg form: forward kinematics, geometric
/// Jacobian, and a damped-least-squares inverse (fixed size, allocation-free) for arms that are not OPW.
#pragma once

#include <array>
#include <cmath>
#include <numbers>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "fulcrum/core/finite.hpp"
#include "fulcrum/core/rotation.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/core/twist.hpp"
#include "fulcrum/kinematics/joint_limits.hpp"

namespace fulcrum::kinematics {

/// One revolute joint in standard DH form: T = Rz(θ + theta_offset)·Tz(d)·Tx(a)·Rx(alpha).
template <class Scalar>
struct DhJoint {
  Scalar a = 0;             ///< link length [m]
  Scalar alpha = 0;         ///< link twist [rad]
  Scalar d = 0;             ///< link offset [m]
  Scalar theta_offset = 0;  ///< joint angle offset [rad]
};

namespace detail {

/// The link transform of one DH joint at angle q.
template <class Scalar>
inline Isometry3<Scalar> dhLink(const DhJoint<Scalar>& j, Scalar q) noexcept {
  using std::cos;
  using std::sin;
  const Scalar th = q + j.theta_offset;
  const Scalar ct = cos(th), st = sin(th), ca = cos(j.alpha), sa = sin(j.alpha);
  Isometry3<Scalar> A;
  A.matrix() << ct, -st * ca, st * sa, j.a * ct,  //
      st, ct * ca, -ct * sa, j.a * st,            //
      Scalar(0), sa, ca, j.d,                     //
      Scalar(0), Scalar(0), Scalar(0), Scalar(1);
  return A;
}

}  // namespace detail

/// An N-joint revolute chain: base → DH joints → tool.
template <class Scalar, int N>
struct DhChain {
  std::array<DhJoint<Scalar>, N> joints{};                        ///< the DH table
  Isometry3<Scalar> T_base_link0 = Isometry3<Scalar>::Identity();  ///< fixed transform before joint 1
  Isometry3<Scalar> T_linkN_tool = Isometry3<Scalar>::Identity();  ///< fixed transform after joint N
};

namespace detail {

/// A chain usable by the loop-rate functions: every DH entry and both fixed transforms finite
/// (`kNonFiniteInput` otherwise).
template <class Scalar, int N>
[[nodiscard]] inline Status checkChain(const DhChain<Scalar, N>& chain) noexcept {
  bool finite = core::allFinite(chain.T_base_link0, chain.T_linkN_tool);
  for (const DhJoint<Scalar>& j : chain.joints) finite = finite && core::allFinite(j.a, j.alpha, j.d, j.theta_offset);
  return finite ? Status::kOk : Status::kNonFiniteInput;
}

}  // namespace detail

/// Forward kinematics of a DH chain.
/// @param chain the chain
/// @param q joint angles [rad], N×1
/// @param[out] T_base_tool tool pose in the base frame; untouched unless `kOk`
template <class Scalar, int N>
[[nodiscard]] inline Status forward(const DhChain<Scalar, N>& chain, const Eigen::Matrix<Scalar, N, 1>& q,
                                    Isometry3<Scalar>& T_base_tool) noexcept {
  using std::cos;
  using std::sin;
  if (const Status s = detail::checkChain(chain); s != Status::kOk) return s;
  if (!core::allFinite(q)) return Status::kNonFiniteInput;
  Isometry3<Scalar> T = chain.T_base_link0;
  for (int i = 0; i < N; ++i) {
    T = T * detail::dhLink(chain.joints[i], q(i));
  }
  T_base_tool = T * chain.T_linkN_tool;
  return Status::kOk;
}

/// Geometric Jacobian of the tool frame: rows (v of the tool origin, ω) in the base frame.
/// @param chain the chain
/// @param q joint angles [rad], N×1
/// @param[out] J_base_tool 6×N; untouched unless `kOk`
/// @param[out] T_base_tool the tool pose, computed on the way (may be nullptr)
template <class Scalar, int N>
[[nodiscard]] inline Status jacobian(const DhChain<Scalar, N>& chain, const Eigen::Matrix<Scalar, N, 1>& q,
                                     Eigen::Matrix<Scalar, 6, N>& J_base_tool,
                                     Isometry3<Scalar>* T_base_tool = nullptr) noexcept {
  using std::cos;
  using std::sin;
  if (const Status s = detail::checkChain(chain); s != Status::kOk) return s;
  if (!core::allFinite(q)) return Status::kNonFiniteInput;
  std::array<Vector3<Scalar>, N> z, o;
  Isometry3<Scalar> T = chain.T_base_link0;
  for (int i = 0; i < N; ++i) {
    z[i] = T.linear().col(2);
    o[i] = T.translation();
    T = T * detail::dhLink(chain.joints[i], q(i));
  }
  const Isometry3<Scalar> T_tool = T * chain.T_linkN_tool;
  const Vector3<Scalar> p = T_tool.translation();
  for (int i = 0; i < N; ++i) {
    J_base_tool.template block<3, 1>(0, i) = z[i].cross(p - o[i]);
    J_base_tool.template block<3, 1>(3, i) = z[i];
  }
  if (T_base_tool != nullptr) *T_base_tool = T_tool;
  return Status::kOk;
}

/// Options of the damped-least-squares inverse.
template <class Scalar>
struct DlsOptions {
  int max_iterations = 60;                  ///< iteration budget
  Scalar position_tolerance = Scalar(1e-9);  ///< stop when the position error is below [m]
  Scalar rotation_tolerance = Scalar(1e-9);  ///< and the rotation error is below [rad]
  Scalar damping = Scalar(1e-4);             ///< bias λ0 of the damping λ² = ‖e‖² + λ0² [m]
  Scalar max_step = Scalar(0.3);             ///< largest joint step per iteration [rad]
};

/// Result details of a DLS solve.
template <class Scalar>
struct DlsReport {
  int iterations = 0;           ///< iterations used
  Scalar position_error = 0;    ///< final ‖Δp‖ [m]
  Scalar rotation_error = 0;    ///< final ‖log(ΔR)‖ [rad]
};

/// Damped-least-squares inverse kinematics: Levenberg–Marquardt steps Δq = Jᵀ(JJᵀ + λ²I)⁻¹e with the
/// error-dependent damping λ² = ‖e‖² + λ0² of [Sugihara11] (strong far from the target and at
/// singularities, vanishing near the solution, so convergence is quadratic there) on the fixed-size
/// 6×N Jacobian; joint limits enforced by clamping. Allocation-free and `noexcept`.
/// @param chain the chain
/// @param limits joint limits (iterates are clamped inside)
/// @param T_base_target target tool pose
/// @param q_seed start configuration [rad]
/// @param[out] q_out the solution; written only when `kOk`
/// @param options tolerances and damping
/// @param[out] report iterations and final errors (may be nullptr)
/// @return `kOk`, `kNotConverged`, `kNonFiniteInput` (pose, seed, chain, limits or options),
///         `kInvalidArgument` (reversed limits, negative tolerances or iterations, max_step ≤ 0),
///         `kNotNormalized`
template <class Scalar, int N>
[[nodiscard]] inline Status inverseDls(const DhChain<Scalar, N>& chain, const JointLimits<Scalar, N>& limits,
                                       const Isometry3<Scalar>& T_base_target,
                                       const Eigen::Matrix<Scalar, N, 1>& q_seed,
                                       Eigen::Matrix<Scalar, N, 1>& q_out,
                                       const DlsOptions<Scalar>& options = DlsOptions<Scalar>(),
                                       DlsReport<Scalar>* report = nullptr) noexcept {
  using Vec = Eigen::Matrix<Scalar, N, 1>;
  if (const Status s = detail::checkChain(chain); s != Status::kOk) return s;
  if (const Status s = detail::checkLimits(limits); s != Status::kOk) return s;
  if (!core::allFinite(options.position_tolerance, options.rotation_tolerance, options.damping, options.max_step)) {
    return Status::kNonFiniteInput;
  }
  if (options.max_iterations < 0 || options.position_tolerance < 0 || options.rotation_tolerance < 0 ||
      !(options.max_step > 0)) {
    return Status::kInvalidArgument;
  }
  if (!core::allFinite(T_base_target) || !core::allFinite(q_seed)) return Status::kNonFiniteInput;
  if (!core::isRotation(T_base_target.linear())) return Status::kNotNormalized;
  Vec q = q_seed.cwiseMax(limits.lower).cwiseMin(limits.upper);
  Eigen::Matrix<Scalar, 6, N> J;
  Isometry3<Scalar> T;
  Scalar ep = 0, er = 0;
  for (int it = 0; it <= options.max_iterations; ++it) {
    (void)jacobian(chain, q, J, &T);
    core::Twist<Scalar> e;
    e.template head<3>() = T_base_target.translation() - T.translation();
    Vector3<Scalar> w;
    if (core::logSO3(Matrix3<Scalar>(T_base_target.linear() * T.linear().transpose()), w) != Status::kOk) {
      return Status::kNotConverged;
    }
    e.template tail<3>() = w;
    ep = e.template head<3>().norm();
    er = w.norm();
    if (report != nullptr) {
      report->iterations = it;
      report->position_error = ep;
      report->rotation_error = er;
    }
    if (ep <= options.position_tolerance && er <= options.rotation_tolerance) {
      q_out = q;
      return Status::kOk;
    }
    if (it == options.max_iterations) break;
    Eigen::Matrix<Scalar, 6, 6> JJt;
    JJt.noalias() = J * J.transpose();
    JJt.diagonal().array() += e.squaredNorm() + options.damping * options.damping;
    const core::Twist<Scalar> y = JJt.ldlt().solve(e);
    Vec dq = J.transpose() * y;
    const Scalar m = dq.cwiseAbs().maxCoeff();
    if (m > options.max_step) dq *= options.max_step / m;
    q = (q + dq).cwiseMax(limits.lower).cwiseMin(limits.upper);
  }
  return Status::kNotConverged;
}

/// The RV-6SL as a standard DH chain (d = [0.350, 0, 0, 0.425, 0, 0.085] m,
/// a = [0.085, 0.380, 0.100, 0, 0, 0] m, α = [−90, 0, −90, +90, +90, 0]°,
/// θ_offset = [0, −90, −90, 0, 180, 0]°). Its flange frame coincides with that of `makeRv6sl()`
/// (identity base and tool transforms; the tests check equal FK to 1e-12 m).
template <class Scalar>
[[nodiscard]] DhChain<Scalar, 6> makeRv6slDh() {
  constexpr Scalar kDeg = Scalar(std::numbers::pi / 180.0);
  DhChain<Scalar, 6> c;
  const Scalar d[6] = {0.350, 0, 0, 0.425, 0, 0.085};
  const Scalar a[6] = {0.085, 0.380, 0.100, 0, 0, 0};
  const Scalar alpha[6] = {-90, 0, -90, 90, 90, 0};
  const Scalar off[6] = {0, -90, -90, 0, 180, 0};
  for (int i = 0; i < 6; ++i) c.joints[i] = DhJoint<Scalar>{a[i], alpha[i] * kDeg, d[i], off[i] * kDeg};
  return c;
}

}  // namespace fulcrum::kinematics
