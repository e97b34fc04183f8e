/// @file
/// The closed-loop visual-servoing simulation of [Paper] §3.2 (the servo scene), used by the example
/// fulcrum-visual-servoing, the main demo's part (c) and tests/vision/test_servo_simulation.cpp.
///
/// Two RV-6SL arms of the default gantry: the endoscope arm holds the stereo endoscope still, the
/// "left" arm drives a wristed instrument through its trocar. The servo sees the truth only through
/// noisy pixels; its model of the world carries the errors the paper lists: unknown shaft deflection
/// (the tool tip is not where the kinematic chain says), stereo extrinsic error, focal-length error,
/// camera-to-robot registration error, lens distortion, pixel noise. Frames arrive at `frame_rate`;
/// between frames the instrument follows the last command at 1 kHz through the trocar-constrained map
/// (insertion and pivot rates, then exact trocar IK), so the fulcrum constraint holds to rounding.
#pragma once

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "fulcrum/kinematics.hpp"
#include "fulcrum/vision.hpp"

namespace fulcrum::sim {

using core::Isometry3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

/// The errors of one Monte Carlo configuration.
struct ServoErrors {
  double deflection = 0.003;            ///< unknown lateral tool-tip offset [m]
  double registration_angle_deg = 3.0;  ///< camera-to-robot registration: rotation error [deg]
  double registration_offset = 0.004;   ///< and translation error [m]
  double extrinsic_angle_deg = 0.5;     ///< stereo extrinsics: rotation error [deg]
  double baseline_error = 0.05;         ///< and relative baseline error
  double focal_error = 0.02;            ///< relative focal-length error
  double noise_px = 0.3;                ///< pixel noise σ [px]
  double k1 = -0.25;                    ///< the lenses' radial distortion (known to the servo)
  double k2 = 0.08;                     ///< r⁴ term
};

/// Loop settings.
struct ServoLoopOptions {
  double frame_rate = 30.0;                  ///< camera frames per second
  double duration = 8.0;                     ///< simulated time per run [s]
  double control_rate = 1000.0;              ///< robot interpolation rate [Hz]
  vision::SwitchingOptions<double> servo{};  ///< the servo's options
  bool record = false;                       ///< keep per-frame traces
};

/// One frame of a recorded run.
struct ServoFrame {
  double t = 0;              ///< time [s]
  Vector2d tool_px{0, 0};    ///< tool tip, left image [px] (true projection, noise-free)
  Vector2d target_px{0, 0};  ///< target, left image [px]
  double error = 0;          ///< true 3-D tool–target distance [m]
  double image_error = 0;    ///< servo's normalised image error (IBVS only)
  double speed = 0;          ///< commanded speed [m/s]
  vision::ServoMode mode = vision::ServoMode::kIdle;  ///< active law
  double fulcrum_error = 0;                           ///< instrument fulcrum error [m]
};

/// The outcome of one run.
struct ServoRun {
  /// Settled with no failure: over the last second the true tip stays within 1.5 mm of its mean
  /// position (PBVS alone settles too, at a biased point).
  bool converged = false;
  double settle_spread = 0;      ///< largest distance of the true tip from its mean over the last second [m]
  Status failure = Status::kOk;  ///< first IK or chain failure, if any
  double final_error = 0;        ///< true 3-D tool–target distance at the end [m]
  double pbvs_error = 0;         ///< the same at the PBVS → IBVS switch (or the end of a PBVS-only run) [m]
  double switch_time = -1;       ///< time of the switch [s] (−1: none)
  /// Command jump at the switch: ‖v − v_PBVS‖/‖v_PBVS‖, v_PBVS what PBVS alone commands on the same frame.
  double max_switch_jump = 0;
  double worst_fulcrum = 0;               ///< largest fulcrum error over the run [m]
  kinematics::ArmJoints<double> q_final;  ///< the instrument's joints at the end
  Vector3d deflection{0, 0, 0};           ///< the run's true tip offset in the tip frame [m]
  int registration_updates = 0;           ///< registration re-estimations by the servo
  /// How far the servo's registration puts the target from where it is at the start (the model's
  /// registration error there) [m].
  double registration_error_start = 0;
  double registration_error_end = 0;  ///< the same at the end, after the servo's on-line correction [m]
  double extrinsic_error_start = 0;  ///< the stereo model's extrinsic rotation error at the start [rad]
  double extrinsic_error_end = 0;    ///< the same at the end, after the servo's on-line refinement [rad]
  std::vector<ServoFrame> frames;        ///< per-frame traces when `ServoLoopOptions::record`
};

/// The scene: arms, the true stereo endoscope, the endoscope's joint state, the work volume.
class ServoScene {
 public:
  /// The paper's default gantry: the endoscope arm 6 cm down its port axis, the "left" arm's instrument.
  /// @throws InvalidInput if the endoscope pose is unreachable
  ServoScene()
      : config_(kinematics::SystemConfig::paperDefault()),
        endoscope_(config_.makeArm(config_.endoscopeIndex())),
        instrument_(config_.makeArm("left")) {
    // The endoscope looks along its port axis, 6 cm inside.
    const Vector3d dir = config_.arms[config_.endoscopeIndex()].port_axis;
    Isometry3d T;
    if (endoscope_.trocar().straightTip(endoscope_.trocar().p_world_fulcrum + 0.06 * dir, T) != Status::kOk ||
        endoscope_.solve(T, 0.0, config_.arms[config_.endoscopeIndex()].home, q_endoscope_) != Status::kOk)
      throw InvalidInput("ServoScene", "endoscope pose unreachable");
    // Left camera in the endoscope tip frame: half a baseline to the side, looking along the shaft.
    T_tip_camera_ = Isometry3d::Identity();
    T_tip_camera_.translation() << -0.5 * kBaseline, 0, 0;
    truth_.left.k1 = truth_.right.k1 = -0.25;
    truth_.left.k2 = truth_.right.k2 = 0.08;
    truth_.T_R_L = Isometry3d::Identity();
    truth_.T_R_L.linear() =
        Eigen::AngleAxisd(-0.02, Vector3d::UnitY()).toRotationMatrix();  // slight vergence
    truth_.T_R_L.translation() << -kBaseline, 0, 0;
    Isometry3d T_world_tip;
    (void)endoscope_.forward(q_endoscope_, T_world_tip);
    T_world_camera_ = T_world_tip * T_tip_camera_;
  }

  static constexpr double kBaseline = 0.0055;  ///< stereo baseline [m]

  /// The gantry (`SystemConfig::paperDefault()`).
  const kinematics::SystemConfig& config() const { return config_; }
  /// The arm holding the stereo endoscope.
  const kinematics::Arm<double>& endoscope() const { return endoscope_; }
  /// The arm driving the instrument ("left").
  const kinematics::Arm<double>& instrument() const { return instrument_; }
  /// The instrument arm's home joints (the seed a run starts from).
  const kinematics::ArmJoints<double>& instrumentHome() const { return config_.arm("left").home; }
  /// The endoscope arm's (fixed) joints.
  const kinematics::ArmJoints<double>& endoscopeJoints() const { return q_endoscope_; }
  /// T_tip_camera: the left camera in the endoscope tip frame.
  const Isometry3d& tipToCamera() const { return T_tip_camera_; }
  /// T_world_camera: the left camera in the world.
  const Isometry3d& cameraInWorld() const { return T_world_camera_; }
  /// The true stereo rig (the servo's model carries the errors).
  const vision::StereoRig<double>& trueRig() const { return truth_; }
  /// Replaces the true stereo rig (e.g. by one loaded from calibration files); the servo's model is
  /// derived from it per run.
  void setTrueRig(const vision::StereoRig<double>& rig) { truth_ = rig; }

  /// A point in the camera frame at (x, y, z) → world.
  Vector3d cameraToWorld(const Vector3d& p) const { return T_world_camera_ * p; }

  /// The instrument's joints with the wrist straight and the tip at `p_world`, from the instrument
  /// arm's home (`Arm::solveStart`), or from `seed` when given (`Arm::solve`).
  /// @return the solver's status (`Trocar::straightTip`'s for a tip at the fulcrum)
  [[nodiscard]] Status solveStraight(const Vector3d& p_world, kinematics::ArmJoints<double>& q,
                       const kinematics::ArmJoints<double>* seed = nullptr) const {
    Isometry3d T;
    if (const Status s = instrument_.trocar().straightTip(p_world, T); s != Status::kOk) return s;
    return seed == nullptr ? instrument_.solveStart(T, 0.0, instrumentHome(), q) : instrument_.solve(T, 0.0, *seed, q);
  }

 private:
  kinematics::SystemConfig config_;
  kinematics::Arm<double> endoscope_;
  kinematics::Arm<double> instrument_;
  kinematics::ArmJoints<double> q_endoscope_;
  Isometry3d T_tip_camera_;
  Isometry3d T_world_camera_;
  vision::StereoRig<double> truth_;
};

/// A small rigid perturbation: rotation `angle` about a random axis, translation `offset` in a random
/// direction.
template <class Rng>
Isometry3d randomPerturbation(Rng& rng, double angle, double offset) {
  std::normal_distribution<double> n(0, 1);
  Vector3d axis(n(rng), n(rng), n(rng)), dir(n(rng), n(rng), n(rng));
  Isometry3d T = Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  T.translation() = offset * dir.normalized();
  return T;
}

/// The robot of an ideal simulation: it is where it was commanded.
struct IdealServoRobot {
  /// Leaves the commanded joints as they are. @return `kOk`
  [[nodiscard]] Status operator()(kinematics::ArmJoints<double>& /*q*/) const { return Status::kOk; }
};

/// One servo run from a start tip position to a target (both in the world, the start with the wrist
/// straight), under the given errors; `rng` draws the errors and the pixel noise. `robot(q)` is
/// called with every 1 kHz joint command and replaces it by the joints the robot reached (a driver
/// in the loop, e.g. MXT to a controller); a non-`kOk` status ends the run with that failure.
template <class Rng, class Robot = IdealServoRobot>
ServoRun runServo(const ServoScene& scene, const Vector3d& start, const Vector3d& target, const ServoErrors& em,
                   const ServoLoopOptions& ls, Rng& rng, Robot robot = {}) {
  using vision::ServoMode;
  ServoRun out;
  constexpr double kDeg = std::numbers::pi / 180.0;
  // The servo's (believed) model: stereo intrinsics and extrinsics, hand–eye registration.
  std::uniform_real_distribution<double> sgn(-1, 1);
  vision::StereoRig<double> model = scene.trueRig();
  const double fe = sgn(rng) > 0 ? em.focal_error : -em.focal_error;
  model.left.fx *= 1 + fe;
  model.left.fy *= 1 + fe;
  model.right.fx *= 1 - fe;
  model.right.fy *= 1 - fe;
  model.left.k1 = model.right.k1 = em.k1;
  model.left.k2 = model.right.k2 = em.k2;
  vision::StereoRig<double> truth = scene.trueRig();
  truth.left.k1 = truth.right.k1 = em.k1;
  truth.left.k2 = truth.right.k2 = em.k2;
  const Isometry3d dx = randomPerturbation(rng, em.extrinsic_angle_deg * kDeg, 0.0);
  model.T_R_L.linear() = dx.linear() * truth.T_R_L.linear();
  model.T_R_L.translation() =
      truth.T_R_L.translation() * (1 + (sgn(rng) > 0 ? em.baseline_error : -em.baseline_error));
  const Isometry3d T_tip_camera_model =
      scene.tipToCamera() * randomPerturbation(rng, em.registration_angle_deg * kDeg, em.registration_offset);
  vision::EyeToHandChain<double> chain(scene.endoscope(), T_tip_camera_model, scene.instrument());
  if ((out.failure = chain.setEndoscope(scene.endoscopeJoints())) != Status::kOk) return out;
  // Unknown shaft deflection: a lateral offset of the true tip in the tip frame.
  std::normal_distribution<double> n(0, 1);
  const Vector3d deflection = em.deflection * Vector3d(n(rng), n(rng), 0).normalized();
  const kinematics::Arm<double>& arm = scene.instrument();
  kinematics::ArmJoints<double> q;
  if ((out.failure = scene.solveStraight(start, q)) != Status::kOk) return out;

  vision::SwitchingServo<double> servo(model, ls.servo);
  vision::SwitchingOptions<double> shadow_options = ls.servo;
  shadow_options.allow_ibvs = false;
  vision::SwitchingServo<double> shadow(model,
                                        shadow_options);  // PBVS alone on the same frames, until the switch
  std::normal_distribution<double> noise(0, em.noise_px);
  const Isometry3d T_camera_world = scene.cameraInWorld().inverse();
  auto trueTip = [&](const kinematics::ArmJoints<double>& qq) {
    Isometry3d T;
    (void)arm.forward(qq, T);
    return Vector3d(T * deflection);
  };
  // Seen by both cameras (`both`), or by at least one; a pixel outside its image stays as projected
  // (the servo tells which image saw it).
  auto observe = [&](const Vector3d& p_world, Vector2d& pl, Vector2d& pr, bool both) {
    const Vector3d pc = T_camera_world * p_world;
    const Status sl = truth.left.project(pc, pl);
    const Status sr = truth.right.project(Vector3d(truth.T_R_L * pc), pr);
    constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
    if (sl != Status::kOk && sl != Status::kOutOfRange) pl = Vector2d(kNaN, kNaN);  // behind the camera
    if (sr != Status::kOk && sr != Status::kOutOfRange) pr = Vector2d(kNaN, kNaN);
    return both ? sl == Status::kOk && sr == Status::kOk : sl == Status::kOk || sr == Status::kOk;
  };

  // The commanded joints integrate the servo's rates; the measured ones (what `robot` reports) are
  // where the tool is: the camera sees them and the chain reads them.
  kinematics::ArmJoints<double> q_measured = q;
  const int substeps = static_cast<int>(std::lround(ls.control_rate / ls.frame_rate));
  const double dt = 1.0 / ls.control_rate;
  const int frames = static_cast<int>(ls.duration * ls.frame_rate);
  std::vector<Vector3d> last_second;
  for (int k = 0; k <= frames; ++k) {
    const double t = k / ls.frame_rate;
    vision::ServoMeasurement<double> m;
    if ((out.failure = chain.toolInCamera(q_measured, m.tool_in_camera)) != Status::kOk) return out;
    const Vector3d tip = trueTip(q_measured);
    m.tool_detected = observe(tip, m.tool_left, m.tool_right, false);
    m.target_detected = observe(target, m.target_left, m.target_right, true);
    ServoFrame rec;
    if (ls.record) {
      (void)truth.left.project(T_camera_world * tip, rec.tool_px);
      (void)truth.left.project(T_camera_world * target, rec.target_px);
    }
    for (Vector2d* px : {&m.tool_left, &m.tool_right, &m.target_left, &m.target_right}) {
      *px += Vector2d(noise(rng), noise(rng));
    }
    const ServoMode before = servo.state().mode;
    Vector3d v_cam;
    const Status s = servo.step(t, m, v_cam);
    if (s != Status::kOk && s != Status::kStale && s != Status::kNotReady) {
      out.failure = s;
      return out;
    }
    const ServoMode now = servo.state().mode;
    Vector3d v_shadow = Vector3d::Zero();
    if (out.switch_time < 0) (void)shadow.step(t, m, v_shadow);
    if (before == ServoMode::kPbvs && now == ServoMode::kIbvs && out.switch_time < 0) {
      out.switch_time = t;
      out.pbvs_error = (tip - target).norm();
      out.max_switch_jump = v_shadow.norm() > 0 ? (v_cam - v_shadow).norm() / v_shadow.norm() : 0.0;
    }
    if (t > ls.duration - 1.0) last_second.push_back(tip);
    if (ls.record) {
      rec.t = t;
      rec.error = (tip - target).norm();
      rec.image_error = servo.state().image_error;
      rec.speed = v_cam.norm();
      rec.mode = now;
      (void)arm.fulcrumError(q, rec.fulcrum_error);
      out.frames.push_back(rec);
    }
    if (k == frames) break;
    // The robot follows the command until the next frame: trocar map, rigid shaft motion about the
    // fulcrum, exact trocar IK.
    for (int j = 0; j < substeps; ++j) {
      vision::InstrumentCommand<double> c;
      if ((out.failure = chain.command(q, v_cam, vision::RollRate::kHeld, c)) != Status::kOk) return out;
      kinematics::ArmJoints<double> next;
      const Vector3d w = c.tip_twist.tail<3>();
      if ((out.failure = arm.integrate(q, w, c.rates.insertion, dt, next)) != Status::kOk) return out;
      q = next;
      q_measured = q;
      if ((out.failure = robot(q_measured)) != Status::kOk) return out;
      double fe_now = 0;
      (void)arm.fulcrumError(q, fe_now);
      out.worst_fulcrum = std::max(out.worst_fulcrum, fe_now);
    }
  }
  const Vector3d tip = trueTip(q_measured);
  out.final_error = (tip - target).norm();
  if (out.switch_time < 0) out.pbvs_error = out.final_error;
  Vector3d mean = Vector3d::Zero();
  for (const Vector3d& p : last_second) mean += p / static_cast<double>(last_second.size());
  double spread = 0;
  for (const Vector3d& p : last_second) spread = std::max(spread, (p - mean).norm());
  out.settle_spread = spread;
  out.converged = !last_second.empty() && spread < 1.5e-3;
  out.q_final = q;
  out.deflection = deflection;
  out.registration_updates = servo.state().registration_updates;
  const Vector3d target_chain = chain.cameraInWorld().inverse() * target;  // where the chain puts it
  out.registration_error_start = (target_chain - T_camera_world * target).norm();
  out.registration_error_end = (servo.state().T_camera_chain * target_chain - T_camera_world * target).norm();
  auto rotationError = [&](const Isometry3d& T) {
    return Eigen::AngleAxisd(T.linear().transpose() * truth.T_R_L.linear()).angle();
  };
  out.extrinsic_error_start = rotationError(model.T_R_L);
  out.extrinsic_error_end = rotationError(servo.rig().T_R_L);
  return out;
}

/// Draws a target in the camera's view and a start 25–52 mm from it that the instrument reaches with
/// its wrist straight (the start in both images too when `start_in_view`, as in the paper's runs, where
/// the servo starts on a tool it sees); returns false if `tries` draws found none.
template <class Rng>
bool drawServoTask(const ServoScene& scene, Rng& rng, Vector3d& start, Vector3d& target, int tries = 100,
                   bool start_in_view = false) {
  std::uniform_real_distribution<double> lateral(-0.015, 0.015), depth(0.07, 0.10), offset(-0.03, 0.03);
  for (int i = 0; i < tries; ++i) {
    const Vector3d tc(lateral(rng), lateral(rng), depth(rng));
    const Vector3d sc = tc + Vector3d(offset(rng), offset(rng), offset(rng));
    if ((sc - tc).norm() < 0.025) continue;  // a PBVS phase first (the switch is at 15 mm)
    target = scene.cameraToWorld(tc);
    start = scene.cameraToWorld(sc);
    kinematics::ArmJoints<double> q, q2;
    if (scene.solveStraight(start, q) != Status::kOk) continue;
    if (scene.solveStraight(target, q2, &q) != Status::kOk) continue;
    Vector2d px;
    const Vector3d tcam = scene.cameraInWorld().inverse() * target;
    if (scene.trueRig().left.project(tcam, px) != Status::kOk) continue;
    if (scene.trueRig().right.project(Vector3d(scene.trueRig().T_R_L * tcam), px) != Status::kOk) continue;
    if (start_in_view && (scene.trueRig().left.project(sc, px) != Status::kOk ||
                          scene.trueRig().right.project(Vector3d(scene.trueRig().T_R_L * sc), px) != Status::kOk))
      continue;
    return true;
  }
  return false;
}

}  // namespace fulcrum::sim
