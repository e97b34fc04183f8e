/// @file
/// `EyeToHandChain`: the endoscope's camera on one arm, the instrument on another ([Paper] §3.2). It
/// takes a tip velocity commanded in the camera frame through camera → endoscope tip → endoscope
/// flange → endoscope base → world → instrument base, and through the instrument's trocar to
/// insertion and pivot rates and robot joint rates; and it gives the tool tip in the camera frame from
/// the kinematic chain (the depth the paper's interaction matrix uses).
#pragma once

#include <cstdint>

#include <Eigen/Core>
#include <Eigen/LU>

#include "fulcrum/core/finite.hpp"
#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/core/twist.hpp"
#include "fulcrum/kinematics/arm.hpp"

namespace fulcrum::vision {

using core::Vector3;

/// What happens to the rotation about the shaft while the tip is servoed.
enum class RollRate : std::uint8_t {
  kHeld,  ///< no rotation about the shaft axis (the trocar map of `kinematics::trocarRates`)
  kFree,  ///< the rotation about the shaft is left free: the minimum-norm shaft rates (angular rates
          ///< weighted by the tip's lever about the fulcrum) that give the tip velocity
};

/// The command for the instrument's robot in one cycle.
template <class Scalar>
struct InstrumentCommand {
  Vector3<Scalar> v_world = Vector3<Scalar>::Zero();  ///< tip velocity, world frame [m/s]
  Vector3<Scalar> v_base = Vector3<Scalar>::Zero();   ///< tip velocity, instrument robot's base frame [m/s]
  kinematics::TrocarRates<Scalar> rates{};           ///< insertion [m/s] and pivot rates [rad/s]
  Scalar roll_rate = 0;  ///< rotation rate about the shaft axis [rad/s] (0 with `RollRate::kHeld`)
  core::Twist<Scalar> tip_twist = core::Twist<Scalar>::Zero();  ///< (v, ω) of the tip, world frame
  kinematics::JointVector<Scalar> qdot = kinematics::JointVector<Scalar>::Zero();  ///< J1…J6 rates [rad/s]
};

/// The eye-to-hand chain across two robots. Construction copies both arms; `setEndoscope` is called
/// whenever the endoscope arm moves (it usually holds still during a servo); the rest runs in the
/// servo loop: `noexcept`, allocation-free, statuses instead of exceptions.
template <class Scalar>
class EyeToHandChain {
 public:
  /// @param endoscope the arm holding the endoscope (its "tip" is the endoscope's distal end)
  /// @param T_tip_camera the left camera in the endoscope's tip frame (hand–eye calibration)
  /// @param instrument the arm holding the servoed instrument
  /// @throws InvalidInput if T_tip_camera is not a finite rigid transform
  EyeToHandChain(const kinematics::Arm<Scalar>& endoscope, const core::Isometry3<Scalar>& T_tip_camera,
                 const kinematics::Arm<Scalar>& instrument)
      : endoscope_(endoscope), instrument_(instrument), T_tip_camera_(T_tip_camera) {
    if (!core::allFinite(T_tip_camera) ||
        !(T_tip_camera.linear().transpose() * T_tip_camera.linear()).isIdentity(Scalar(1e-9))) {
      throw InvalidInput("EyeToHandChain.T_tip_camera", "must be a finite rigid transform");
    }
  }

  /// Places the camera: T_world_camera = T_world_endoscope_tip(q) · T_tip_camera.
  /// @param q_endoscope joints of the endoscope arm
  /// @return `kOk`; a status of `Arm::forward` (camera pose unchanged)
  [[nodiscard]] Status setEndoscope(const kinematics::ArmJoints<Scalar>& q_endoscope) noexcept {
    core::Isometry3<Scalar> T_world_tip;
    const Status s = endoscope_.forward(q_endoscope, T_world_tip);
    if (s != Status::kOk) return s;
    T_world_camera_ = T_world_tip * T_tip_camera_;
    T_camera_world_ = T_world_camera_.inverse();
    ready_ = true;
    return Status::kOk;
  }

  /// The left camera in the world (valid after `setEndoscope`).
  [[nodiscard]] const core::Isometry3<Scalar>& cameraInWorld() const noexcept { return T_world_camera_; }

  /// The instrument tip in the left-camera frame, from the kinematic chain of both arms.
  /// @param q instrument arm joints
  /// @param[out] p_camera [m]; untouched unless `kOk`
  /// @return `kNotReady` before `setEndoscope`; a status of `Arm::forward`
  [[nodiscard]] Status toolInCamera(const kinematics::ArmJoints<Scalar>& q, Vector3<Scalar>& p_camera) const noexcept {
    if (!ready_) return Status::kNotReady;
    core::Isometry3<Scalar> T_world_tip;
    const Status s = instrument_.forward(q, T_world_tip);
    if (s != Status::kOk) return s;
    p_camera = T_camera_world_ * T_world_tip.translation();
    return Status::kOk;
  }

  /// A tip velocity commanded in the camera frame, taken to the instrument's robot and through its
  /// trocar: world and base-frame velocity, insertion and pivot rates, the tip twist, and the robot
  /// joint rates with the instrument's wrist locked.
  /// @param q instrument arm joints
  /// @param v_camera commanded tip velocity, left-camera frame [m/s]
  /// @param roll `kHeld` (no rotation about the shaft) or `kFree` (see `RollRate`)
  /// @param[out] out the command; untouched unless `kOk`
  /// @return `kNotReady` before `setEndoscope`; `kNonFiniteInput`; `kSingular` (tip on the fulcrum, or
  ///         the robot Jacobian singular: rcond < 1e-9). The instrument joints are read but never
  ///         commanded: the wrist is locked and the jaw untouched.
  [[nodiscard]] Status command(const kinematics::ArmJoints<Scalar>& q, const Vector3<Scalar>& v_camera, RollRate roll,
                               InstrumentCommand<Scalar>& out) const noexcept {
    if (!ready_) return Status::kNotReady;
    if (!core::allFinite(v_camera)) return Status::kNonFiniteInput;
    InstrumentCommand<Scalar> c;
    c.v_world = T_world_camera_.linear() * v_camera;
    c.v_base = instrument_.baseInWorld().linear().transpose() * c.v_world;
    // One pass of the instrument's kinematics: the Jacobian, and the shaft frame the rates refer to.
    typename kinematics::Arm<Scalar>::Jacobian J;
    kinematics::ShaftState<Scalar> shaft;
    Status s = instrument_.jacobian(q, J, &shaft);
    if (s != Status::kOk) return s;
    const core::Matrix3<Scalar>& R_shaft = shaft.R_world_shaft;
    const Vector3<Scalar>& p_tip = shaft.p_world_tip;
    const Vector3<Scalar>& f = instrument_.trocar().p_world_fulcrum;
    if (roll == RollRate::kHeld) {
      s = kinematics::trocarRates(f, R_shaft, p_tip, c.v_world, c.rates);
      if (s != Status::kOk) return s;
    } else {
      // Four shaft rates (ḋ, ω_x, ω_y, ω_z), three tip constraints [z, x×r, y×r, z×r]·rates = v:
      // the minimum-norm solution, angular rates scaled by the lever ‖r‖ so the units agree.
      const Vector3<Scalar> r = p_tip - f;
      const Scalar lever = r.norm();
      if (!(lever > Scalar(1e-9))) return Status::kSingular;
      Eigen::Matrix<Scalar, 3, 4> A;
      A.col(0) = R_shaft.col(2);
      for (int k = 0; k < 3; ++k) A.col(1 + k) = R_shaft.col(k).cross(r) / lever;
      const Eigen::Matrix<Scalar, 3, 3> AAt = A * A.transpose();
      const Eigen::PartialPivLU<Eigen::Matrix<Scalar, 3, 3>> lu(AAt);
      if (!(lu.rcond() > Scalar(1e-12))) return Status::kSingular;
      const Eigen::Matrix<Scalar, 4, 1> x = A.transpose() * lu.solve(c.v_world);
      c.rates.insertion = x(0);
      c.rates.pivot_x = x(1) / lever;
      c.rates.pivot_y = x(2) / lever;
      c.roll_rate = x(3) / lever;
    }
    c.tip_twist.template head<3>() = c.v_world;
    c.tip_twist.template tail<3>() =
        c.rates.pivot_x * R_shaft.col(0) + c.rates.pivot_y * R_shaft.col(1) + c.roll_rate * R_shaft.col(2);
    const Eigen::Matrix<Scalar, 6, 6> Jr = J.template leftCols<6>();
    const Eigen::PartialPivLU<Eigen::Matrix<Scalar, 6, 6>> lu(Jr);
    if (!(lu.rcond() > Scalar(1e-9))) return Status::kSingular;
    c.qdot = lu.solve(c.tip_twist);
    if (!core::allFinite(c.qdot)) return Status::kSingular;
    out = c;
    return Status::kOk;
  }

  /// The endoscope arm.
  [[nodiscard]] const kinematics::Arm<Scalar>& endoscope() const noexcept { return endoscope_; }
  /// The instrument arm.
  [[nodiscard]] const kinematics::Arm<Scalar>& instrument() const noexcept { return instrument_; }

 private:
  kinematics::Arm<Scalar> endoscope_;
  kinematics::Arm<Scalar> instrument_;
  core::Isometry3<Scalar> T_tip_camera_;
  core::Isometry3<Scalar> T_world_camera_ = core::Isometry3<Scalar>::Identity();
  core::Isometry3<Scalar> T_camera_world_ = core::Isometry3<Scalar>::Identity();
  bool ready_ = false;
};

using EyeToHandChaind = EyeToHandChain<double>;  ///< `double` eye-to-hand chain.

}  // namespace fulcrum::vision
