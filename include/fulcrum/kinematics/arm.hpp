/// @file
/// `Arm`: one manipulator of the system — gantry base pose, OPW robot, limits, flange-to-instrument
/// mount, wristed instrument and trocar — with trocar-constrained IK from a tip pose, forward
/// kinematics, the tip Jacobian and the fulcrum error.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "fulcrum/core/finite.hpp"
#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/core/twist.hpp"
#include "fulcrum/kinematics/instrument.hpp"
#include "fulcrum/kinematics/joint_limits.hpp"
#include "fulcrum/kinematics/opw.hpp"
#include "fulcrum/kinematics/trocar.hpp"

namespace fulcrum::kinematics {

/// Joint state of an arm: six robot joints and four instrument joints.
template <class Scalar>
struct ArmJoints {
  JointVector<Scalar> robot = JointVector<Scalar>::Zero();                ///< J1…J6 [rad]
  InstrumentJoints<Scalar> instrument = InstrumentJoints<Scalar>::Zero();  ///< roll, pitch, yaw, jaw [rad]
};

/// How the redundancy between J6 and the instrument roll (one axis, [Paper] §2 "8 DoF") is resolved.
enum class RollRule {
  /// Keep the instrument roll of the seed; J6 makes up the rest. Predictable; the default.
  kHoldInstrumentRoll,
  /// Split the roll between J6 and the instrument so that both stay near the middle of their ranges
  /// (weighted by `ArmOptions::roll_weight_j6` and `roll_weight_instrument`).
  kShareRoll,
};

/// Options of `Arm::solve`.
template <class Scalar>
struct ArmOptions {
  RollRule roll_rule = RollRule::kHoldInstrumentRoll;  ///< redundancy resolution
  Scalar roll_weight_j6 = Scalar(1);                   ///< weight of J6's distance from its mid-range
  Scalar roll_weight_instrument = Scalar(1);           ///< weight of the roll's distance from its mid-range
  /// Largest allowed change of any robot joint from the seed [rad]; a larger one (a branch switch or a
  /// flip through a singularity) is refused with `kStepTooLarge`. Infinite by default.
  Scalar max_joint_step = std::numeric_limits<Scalar>::infinity();
  JointWeights<Scalar, 6> branch_weights = JointWeights<Scalar, 6>::Ones();  ///< weights for `nearest`
};

/// Where a solve ended, for diagnostics.
template <class Scalar>
struct ArmSolveInfo {
  int branch = -1;               ///< chosen OPW branch
  Scalar depth = 0;              ///< insertion depth [m]
  OpwSingularity<Scalar> singularity{};  ///< singularity measures of the chosen branch
};

/// The instrument's shaft as the trocar map sees it (`trocarRates`): the shaft frame and the tip.
template <class Scalar>
struct ShaftState {
  Matrix3<Scalar> R_world_shaft = Matrix3<Scalar>::Identity();  ///< x = wrist pitch axis, z = shaft axis
  Vector3<Scalar> p_world_tip = Vector3<Scalar>::Zero();        ///< tip (jaw centre) position [m]
};

/// One arm of the system: T_world_tip = T_world_base · FK(q) · T_flange_mount · T_mount_tip(instrument).
///
/// The mount frame's z axis must coincide with the flange z axis (instrument roll and J6 turn about
/// one line); this is checked at construction.
template <class Scalar>
class Arm {
 public:
  /// Jacobian of the tip: 6 rows (v of the tip point, ω, world frame) × 9 joints (J1…J6, roll, pitch, yaw).
  using Jacobian = Eigen::Matrix<Scalar, 6, 9>;

  /// @throws InvalidInput naming the item (non-rigid poses, mount not on the flange axis, invalid
  ///         robot, instrument or trocar parameters, reversed limits, NaN or negative options)
  Arm(const Isometry3<Scalar>& T_world_base, const OpwParams<Scalar>& robot,
      const JointLimits<Scalar, 6>& limits, const Isometry3<Scalar>& T_flange_mount,
      const InstrumentParams<Scalar>& instrument, const Trocar<Scalar>& trocar,
      const ArmOptions<Scalar>& options = ArmOptions<Scalar>())
      : T_world_base_(T_world_base),
        T_base_world_(T_world_base.inverse()),
        robot_(robot),
        limits_(limits),
        T_flange_mount_(T_flange_mount),
        T_mount_flange_(T_flange_mount.inverse()),
        instrument_(instrument),
        trocar_(trocar),
        options_(options) {
    if (!core::isRigid(T_world_base)) throw InvalidInput("Arm.T_world_base", "not a finite rigid transform");
    if (!core::isRigid(T_flange_mount)) throw InvalidInput("Arm.T_flange_mount", "not a finite rigid transform");
    const Scalar tol = Scalar(1e-9);
    if ((T_flange_mount.linear().col(2) - Vector3<Scalar>::UnitZ()).norm() > tol ||
        T_flange_mount.translation().template head<2>().norm() > tol) {
      throw InvalidInput("Arm.T_flange_mount", "the instrument axis must coincide with the flange z axis");
    }
    validate(robot);
    validate(instrument);
    validate(trocar);
    if (!core::allFinite(limits.lower, limits.upper) || !(limits.lower.array() <= limits.upper.array()).all()) {
      throw InvalidInput("Arm.limits", "must be finite with lower <= upper");
    }
    if (!(options.roll_weight_j6 >= 0 && std::isfinite(options.roll_weight_j6)) ||
        !(options.roll_weight_instrument >= 0 && std::isfinite(options.roll_weight_instrument)) ||
        !(options.roll_weight_j6 + options.roll_weight_instrument > 0)) {
      throw InvalidInput("ArmOptions.roll_weight_j6/roll_weight_instrument", "must be finite, >= 0, not both 0");
    }
    if (!(options.max_joint_step > 0)) throw InvalidInput("ArmOptions.max_joint_step", "must be > 0 (or infinite)");
    if (detail::checkWeights(options.branch_weights) != Status::kOk) {
      throw InvalidInput("ArmOptions.branch_weights", "must be finite and >= 0");
    }
  }

  /// Trocar-constrained inverse kinematics: robot and instrument joints that put the tip at
  /// `T_world_tip` with the shaft through the fulcrum, nearest `seed`.
  /// @param T_world_tip desired tip (jaw centre) pose
  /// @param jaw desired jaw opening [rad]
  /// @param seed current joints (branch choice, held roll, free joints at singularities)
  /// @param[out] out the joints; untouched unless `kOk`
  /// @param[out] info chosen branch, depth and singularity measures (may be nullptr)
  /// @return `kOk`; from the trocar: `kTooCloseToFulcrum`, `kUnreachable`, `kSingular`; from the arm:
  ///         `kUnreachable`, `kNoSolutionInLimits` (robot or instrument limits, jaw included),
  ///         `kStepTooLarge`; `kNonFiniteInput`, `kNotNormalized`
  [[nodiscard]] Status solve(const Isometry3<Scalar>& T_world_tip, Scalar jaw, const ArmJoints<Scalar>& seed,
                             ArmJoints<Scalar>& out, ArmSolveInfo<Scalar>* info = nullptr) const noexcept {
    return solveWith(BranchChoice::kNearestSeed, T_world_tip, jaw, seed, out, info);
  }

  /// `solve` for a *start* configuration: of the robot branches inside the limits, the one that keeps
  /// the widest margin to them and to the wrist and elbow singularities (`widestMargin`; the seed only
  /// picks 2π copies and the held roll), and no `max_joint_step` check. Use it where a motion begins
  /// from a pose rather than from the arm's current joints: the seed-nearest branch can sit next to a
  /// limit (J4 at −157° of ±160° on some trocar poses), and the first motion then has nowhere to go
  /// but a branch switch.
  /// @return as `solve`, without `kStepTooLarge`
  [[nodiscard]] Status solveStart(const Isometry3<Scalar>& T_world_tip, Scalar jaw, const ArmJoints<Scalar>& seed,
                                  ArmJoints<Scalar>& out, ArmSolveInfo<Scalar>* info = nullptr) const noexcept {
    return solveWith(BranchChoice::kWidestMargin, T_world_tip, jaw, seed, out, info);
  }

  /// Forward kinematics: the tip pose of a joint state.
  /// @param q robot and instrument joints
  /// @param[out] T_world_tip tip pose; untouched unless `kOk`
  [[nodiscard]] Status forward(const ArmJoints<Scalar>& q, Isometry3<Scalar>& T_world_tip) const noexcept {
    Isometry3<Scalar> T_world_mount;
    InstrumentFrames<Scalar> fr;
    const Status s = mountAndInstrument(q, T_world_mount, fr);
    if (s != Status::kOk) return s;
    T_world_tip = T_world_mount * fr.T_mount_tip;
    return Status::kOk;
  }

  /// The instrument mount pose (the shaft's proximal end, z along the shaft) of a joint state.
  [[nodiscard]] Status mountPose(const ArmJoints<Scalar>& q, Isometry3<Scalar>& T_world_mount) const noexcept {
    if (!core::allFinite(q.robot)) return Status::kNonFiniteInput;
    Isometry3<Scalar> T_base_flange;
    const Status s = kinematics::forward(robot_, q.robot, T_base_flange);
    if (s != Status::kOk) return s;
    T_world_mount = T_world_base_ * T_base_flange * T_flange_mount_;
    return Status::kOk;
  }

  /// Distance from the fulcrum to the shaft line for a joint state [m].
  [[nodiscard]] Status fulcrumError(const ArmJoints<Scalar>& q, Scalar& error) const noexcept {
    Isometry3<Scalar> T_world_mount;
    const Status s = mountPose(q, T_world_mount);
    if (s != Status::kOk) return s;
    return kinematics::fulcrumError(trocar_, T_world_mount, error);
  }

  /// Geometric Jacobian of the tip over J1…J6 and the instrument's roll, pitch and yaw: columns
  /// (v of the tip point, ω) in world coordinates.
  /// @param q robot and instrument joints
  /// @param[out] J_world_tip 6×9; untouched unless `kOk`
  /// @param[out] shaft the shaft frame and tip position at q, from the same kinematics (may be nullptr)
  [[nodiscard]] Status jacobian(const ArmJoints<Scalar>& q, Jacobian& J_world_tip,
                                ShaftState<Scalar>* shaft = nullptr) const noexcept {
    Eigen::Matrix<Scalar, 6, 6> J_base_flange;
    Isometry3<Scalar> T_base_flange;
    Status s = kinematics::jacobian(robot_, q.robot, J_base_flange, &T_base_flange);
    if (s != Status::kOk) return s;
    InstrumentFrames<Scalar> fr;
    s = kinematics::forward(instrument_, q.instrument, fr);
    if (s != Status::kOk) return s;
    const Isometry3<Scalar> T_world_mount = T_world_base_ * T_base_flange * T_flange_mount_;
    const Matrix3<Scalar> Rwb = T_world_base_.linear();
    const Vector3<Scalar> p_tip = T_world_mount * fr.T_mount_tip.translation();
    const Vector3<Scalar> p_flange = T_world_base_ * T_base_flange.translation();
    // Rotate to world coordinates (one 3×3·3×12 product), then move the reference point to the tip.
    Eigen::Matrix<Scalar, 3, 12> vw;
    vw.template leftCols<6>() = J_base_flange.template topRows<3>();
    vw.template rightCols<6>() = J_base_flange.template bottomRows<3>();
    const Eigen::Matrix<Scalar, 3, 12> world = Rwb * vw;
    const Vector3<Scalar> r = p_tip - p_flange;
    for (int j = 0; j < 6; ++j) {
      J_world_tip.template block<3, 1>(0, j) = world.col(j) + world.col(6 + j).cross(r);
      J_world_tip.template block<3, 1>(3, j) = world.col(6 + j);
    }
    const Vector3<Scalar> axes[3] = {fr.axis_roll, fr.axis_pitch, fr.axis_yaw};
    const Vector3<Scalar> points[3] = {Vector3<Scalar>::Zero(), fr.p_pitch, fr.p_yaw};
    for (int j = 0; j < 3; ++j) {
      const Vector3<Scalar> a = T_world_mount.linear() * axes[j];
      const Vector3<Scalar> p = T_world_mount * points[j];
      J_world_tip.template block<3, 1>(0, 6 + j) = a.cross(p_tip - p);
      J_world_tip.template block<3, 1>(3, 6 + j) = a;
    }
    if (shaft != nullptr) *shaft = shaftState(T_world_mount, fr);
    return Status::kOk;
  }

  /// The trocar-constrained velocity map at a joint state: insertion and pivot rates that move the tip
  /// with linear velocity `v_world_tip` (wrist locked, roll held). See `trocarRates`.
  [[nodiscard]] Status trocarRatesAt(const ArmJoints<Scalar>& q, const Vector3<Scalar>& v_world_tip,
                                     TrocarRates<Scalar>& rates) const noexcept {
    Isometry3<Scalar> T_world_mount;
    InstrumentFrames<Scalar> fr;
    const Status s = mountAndInstrument(q, T_world_mount, fr);
    if (s != Status::kOk) return s;
    const ShaftState<Scalar> shaft = shaftState(T_world_mount, fr);
    return trocarRates(trocar_.p_world_fulcrum, shaft.R_world_shaft, shaft.p_world_tip, v_world_tip, rates);
  }

  /// One step of trocar-constrained motion: the shaft turns about the fulcrum by ω·dt (the tip pose
  /// with it, the wrist as it is), moves `insertion`·dt along its new axis, and the arm follows by
  /// `solve` from `q` (jaw held). What a servo's rates do to the joints between two commands; the
  /// fulcrum constraint holds to rounding whatever the step.
  /// @param q the joints now
  /// @param w_world the shaft's angular velocity about the fulcrum, world frame [rad/s]
  /// @param insertion the rate along the shaft (positive: deeper) [m/s]
  /// @param dt the step [s], ≥ 0
  /// @param[out] q_next the joints after the step; untouched unless `kOk`
  /// @return `kOk`; `kNonFiniteInput`; `kInvalidArgument` for dt < 0; as `forward` and `solve`
  [[nodiscard]] Status integrate(const ArmJoints<Scalar>& q, const Vector3<Scalar>& w_world, Scalar insertion,
                                 Scalar dt, ArmJoints<Scalar>& q_next) const noexcept {
    if (!core::allFinite(w_world, insertion, dt)) return Status::kNonFiniteInput;
    if (dt < Scalar(0)) return Status::kInvalidArgument;
    Isometry3<Scalar> T_mount;
    InstrumentFrames<Scalar> fr;
    if (const Status s = mountAndInstrument(q, T_mount, fr); s != Status::kOk) return s;
    const Isometry3<Scalar> T_tip = T_mount * fr.T_mount_tip;
    const Scalar angle = w_world.norm() * dt;
    const Matrix3<Scalar> R = angle > Scalar(0) ? Matrix3<Scalar>(Eigen::AngleAxis<Scalar>(angle, w_world.normalized()))
                                                : Matrix3<Scalar>::Identity();
    const Vector3<Scalar>& f = trocar_.p_world_fulcrum;
    Isometry3<Scalar> T_next = T_tip;
    T_next.linear() = R * T_tip.linear();
    T_next.translation() = f + R * (T_tip.translation() - f) + insertion * dt * (R * T_mount.linear().col(2));
    return solve(T_next, q.instrument(3), q, q_next);
  }

  /// Base pose on the gantry.
  [[nodiscard]] const Isometry3<Scalar>& baseInWorld() const noexcept { return T_world_base_; }
  /// Robot geometry.
  [[nodiscard]] const OpwParams<Scalar>& robot() const noexcept { return robot_; }
  /// Robot joint limits.
  [[nodiscard]] const JointLimits<Scalar, 6>& limits() const noexcept { return limits_; }
  /// Instrument geometry and limits.
  [[nodiscard]] const InstrumentParams<Scalar>& instrument() const noexcept { return instrument_; }
  /// The trocar.
  [[nodiscard]] const Trocar<Scalar>& trocar() const noexcept { return trocar_; }
  /// Solve options.
  [[nodiscard]] const ArmOptions<Scalar>& options() const noexcept { return options_; }

 private:
  enum class BranchChoice { kNearestSeed, kWidestMargin };

  [[nodiscard]] Status solveWith(BranchChoice choice, const Isometry3<Scalar>& T_world_tip, Scalar jaw, const ArmJoints<Scalar>& seed,
                   ArmJoints<Scalar>& out, ArmSolveInfo<Scalar>* info) const noexcept {
    if (!core::allFinite(jaw) || !core::allFinite(seed.robot, seed.instrument)) return Status::kNonFiniteInput;
    RcmSolution<Scalar> rcm;
    Status s = solveRcm(trocar_, instrument_, T_world_tip, rcm);
    if (s != Status::kOk) return s;
    const auto& il = instrument_.limits;
    // Rounding slack, so that a rigid endoscope (pitch and yaw limited to [0, 0]) is solvable; the
    // outputs are clamped into the limits.
    constexpr Scalar kSlack = Scalar(1e-9);
    if (rcm.pitch < il.lower(1) - kSlack || rcm.pitch > il.upper(1) + kSlack || rcm.yaw < il.lower(2) - kSlack ||
        rcm.yaw > il.upper(2) + kSlack || jaw < il.lower(3) || jaw > il.upper(3)) {
      return Status::kNoSolutionInLimits;
    }
    rcm.pitch = std::clamp(rcm.pitch, il.lower(1), il.upper(1));
    rcm.yaw = std::clamp(rcm.yaw, il.lower(2), il.upper(2));
    const Scalar roll0 = std::clamp(seed.instrument(0), il.lower(0), il.upper(0));
    JointVector<Scalar> q;
    OpwSolutions<Scalar> branches;
    int branch = -1;
    s = solveRobot(choice, rcm, roll0, seed.robot, branches, q, branch);
    if (s != Status::kOk) return s;
    Scalar roll = roll0;
    if (options_.roll_rule == RollRule::kShareRoll) shareRoll(q, roll);
    if (choice == BranchChoice::kNearestSeed && (q - seed.robot).cwiseAbs().maxCoeff() > options_.max_joint_step) {
      return Status::kStepTooLarge;
    }
    out.robot = q;
    out.instrument << roll, rcm.pitch, rcm.yaw, jaw;
    if (info != nullptr) {
      info->branch = branch;
      info->depth = rcm.depth;
      info->singularity = branches.singularity[branch];
    }
    return Status::kOk;
  }

  // Flange target for a given instrument roll, then OPW inverse and branch choice.
  [[nodiscard]] Status solveRobot(BranchChoice choice, const RcmSolution<Scalar>& rcm, Scalar roll, const JointVector<Scalar>& seed,
                    OpwSolutions<Scalar>& branches, JointVector<Scalar>& q, int& branch) const noexcept {
    using std::cos;
    using std::sin;
    // R_world_shaft = R_world_mount · Rz(roll)  =>  R_world_mount = R_world_shaft · Rz(−roll).
    Matrix3<Scalar> Rz;
    Rz << cos(roll), sin(roll), Scalar(0), -sin(roll), cos(roll), Scalar(0), Scalar(0), Scalar(0), Scalar(1);
    Isometry3<Scalar> T_world_mount = Isometry3<Scalar>::Identity();
    T_world_mount.linear() = rcm.R_world_shaft * Rz;
    T_world_mount.translation() = rcm.p_world_pitch - instrument_.shaft_length * rcm.R_world_shaft.col(2);
    const Isometry3<Scalar> T_base_flange = T_base_world_ * T_world_mount * T_mount_flange_;
    const Status s = inverse(robot_, T_base_flange, seed, branches);
    if (s != Status::kOk) return s;
    if (choice == BranchChoice::kWidestMargin) return widestMargin(branches, limits_, seed, q, &branch);
    return nearest(branches, limits_, seed, options_.branch_weights, q, &branch);
  }

  // kShareRoll: J6 and the instrument roll turn about one axis, so sign6·q6 + roll is invariant.
  // Minimise w6 (q6 − m6)² + wr (roll − mr)² along that line, inside both ranges.
  void shareRoll(JointVector<Scalar>& q, Scalar& roll) const noexcept {
    const Scalar s6 = robot_.signs[5];
    const Scalar K = s6 * q(5) + roll;
    const Scalar m6 = Scalar(0.5) * (limits_.lower(5) + limits_.upper(5));
    const auto& il = instrument_.limits;
    const Scalar mr = Scalar(0.5) * (il.lower(0) + il.upper(0));
    const Scalar w6 = options_.roll_weight_j6, wr = options_.roll_weight_instrument;
    Scalar q6 = (w6 * m6 + wr * s6 * (K - mr)) / (w6 + wr);
    // Feasible q6: inside J6's limits and with roll = K − s6·q6 inside the roll limits.
    Scalar lo = limits_.lower(5), hi = limits_.upper(5);
    const Scalar r_lo = s6 * (K - il.upper(0)), r_hi = s6 * (K - il.lower(0));
    lo = std::max(lo, std::min(r_lo, r_hi));
    hi = std::min(hi, std::max(r_lo, r_hi));
    if (lo > hi) return;  // no better split: keep the held roll
    q6 = std::clamp(q6, lo, hi);
    q(5) = q6;
    roll = K - s6 * q6;
  }

  static ShaftState<Scalar> shaftState(const Isometry3<Scalar>& T_world_mount, const InstrumentFrames<Scalar>& fr) noexcept {
    ShaftState<Scalar> shaft;
    shaft.R_world_shaft.col(0) = T_world_mount.linear() * fr.axis_pitch;
    shaft.R_world_shaft.col(2) = T_world_mount.linear().col(2);
    shaft.R_world_shaft.col(1) = shaft.R_world_shaft.col(2).cross(shaft.R_world_shaft.col(0));
    shaft.p_world_tip = T_world_mount * fr.T_mount_tip.translation();
    return shaft;
  }

  [[nodiscard]] Status mountAndInstrument(const ArmJoints<Scalar>& q, Isometry3<Scalar>& T_world_mount,
                            InstrumentFrames<Scalar>& fr) const noexcept {
    Status s = mountPose(q, T_world_mount);
    if (s != Status::kOk) return s;
    return kinematics::forward(instrument_, q.instrument, fr);
  }

  Isometry3<Scalar> T_world_base_;
  Isometry3<Scalar> T_base_world_;
  OpwParams<Scalar> robot_;
  JointLimits<Scalar, 6> limits_;
  Isometry3<Scalar> T_flange_mount_;
  Isometry3<Scalar> T_mount_flange_;
  InstrumentParams<Scalar> instrument_;
  Trocar<Scalar> trocar_;
  ArmOptions<Scalar> options_;
};

using Armd = Arm<double>;                ///< `double` arm.
using ArmJointsd = ArmJoints<double>;    ///< `double` arm joints.

}  // namespace fulcrum::kinematics
