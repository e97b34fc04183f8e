// The servo's parts: the eye-to-hand point law, the PBVS → IBVS switching controller (modes, reasons,
// continuity, saturation, lost and bad input), the eye-to-hand chain to trocar and joint rates
// (finite differences, fulcrum kept), and needle piercing through the trocar.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "allocation_guard.hpp"
#include "fulcrum/kinematics/system_config.hpp"
#include "fulcrum/trajectory/needle_arc_motion.hpp"
#include "fulcrum/vision/control_law.hpp"
#include "fulcrum/vision/eye_to_hand.hpp"
#include "fulcrum/vision/switching_servo.hpp"
#include "test_support.hpp"

namespace fulcrum::vision {
namespace {

using core::Isometry3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

StereoRig<double> rig() {
  StereoRig<double> r;
  r.left.k1 = r.right.k1 = -0.2;
  r.T_R_L.linear() = Eigen::AngleAxisd(-0.02, Vector3d::UnitY()).toRotationMatrix();
  r.T_R_L.translation() << -0.0055, 0, 0;
  return r;
}

TEST(PointMotion, IsTheImageMotionOfTheCameraLaw) {
  const StereoRig<double> R = rig();
  std::mt19937_64 rng(test::kSeed + 800);
  std::uniform_real_distribution<double> u(-0.02, 0.02), z(0.05, 0.15), e(-0.02, 0.02);
  for (int i = 0; i < 1000; ++i) {
    const Vector3d P(u(rng), u(rng), z(rng));
    const Eigen::Vector4d err(e(rng), e(rng), e(rng), e(rng));
    core::Twistd xi;
    Vector3d v;
    ASSERT_EQ(stereoPointVelocity(P, err, R.T_R_L, 0.7, xi), Status::kOk);
    ASSERT_EQ(stereoPointMotion(P, err, R.T_R_L, 0.7, v), Status::kOk);
    // A camera twist ξ moves a still point by −v_c − ω × P; the tool's own motion is that.
    const Vector3d image_motion = -xi.head<3>() + P.cross(xi.tail<3>());
    EXPECT_LE((v - image_motion).norm(), 1e-12 * (1 + v.norm()));
  }
  Vector3d v(1, 1, 1);
  EXPECT_EQ(stereoPointMotion(Vector3d(0, 0, -0.1), Eigen::Vector4d(Eigen::Vector4d::Zero()), R.T_R_L, 1.0, v), Status::kInvalidArgument);
  EXPECT_EQ(v, Vector3d::Zero());
  v.setOnes();
  EXPECT_EQ(stereoPointMotion(Vector3d(0, 0, 0.1), Eigen::Vector4d(NAN, 0, 0, 0), R.T_R_L, 1.0, v),
            Status::kNonFiniteInput);
  EXPECT_EQ(v, Vector3d::Zero());
}

// A point tool that moves exactly as commanded in the camera frame, seen by a perfect rig; the kinematic
// estimate is off by `bias` (the chain's error).
struct PointWorld {
  StereoRig<double> rig;
  Vector3d tool{0.02, 0.01, 0.09}, target{0.0, 0.0, 0.08}, bias{0.003, -0.002, 0.001};
  ServoMeasurement<double> measure(bool tool_visible = true) const {
    ServoMeasurement<double> m;
    m.tool_in_camera = tool + bias;
    m.tool_detected = tool_visible && rig.left.project(tool, m.tool_left) == Status::kOk &&
                      rig.right.project(Vector3d(rig.T_R_L * tool), m.tool_right) == Status::kOk;
    m.target_detected = rig.left.project(target, m.target_left) == Status::kOk &&
                        rig.right.project(Vector3d(rig.T_R_L * target), m.target_right) == Status::kOk;
    return m;
  }
};

TEST(SwitchingServo, PbvsThenIbvsWithoutAJump) {
  PointWorld w;
  w.rig = rig();
  SwitchingOptions<double> opt;
  SwitchingServod servo(w.rig, opt);
  SwitchingOptions<double> pbvs_opt = opt;
  pbvs_opt.allow_ibvs = false;
  SwitchingServod shadow(w.rig, pbvs_opt);  // what PBVS alone would command on the same frames
  const double T = 1.0 / 30;
  int switch_frame = -1;
  std::vector<Vector3d> cmd;
  for (int k = 0; k < 300; ++k) {
    Vector3d v, v_shadow;
    const ServoMode before = servo.state().mode;
    const ServoMeasurement<double> m = w.measure();
    ASSERT_EQ(servo.step(k * T, m, v), Status::kOk);
    ASSERT_EQ(shadow.step(k * T, m, v_shadow), Status::kOk);
    EXPECT_LE(v.norm(), opt.max_speed * (1 + 1e-12));
    const ServoState<double>& s = servo.state();
    if (before == ServoMode::kPbvs && s.mode == ServoMode::kIbvs) {
      ASSERT_LT(switch_frame, 0) << "one switch only";
      switch_frame = k;
      EXPECT_EQ(s.reason, ServoReason::kSeenAndNear);
      EXPECT_LT(s.distance, opt.switch_distance);
      EXPECT_LE((v - v_shadow).norm(), 0.01 * v_shadow.norm()) << "command jump at the switch";
    }
    if (switch_frame < 0 && k > 0) {
      EXPECT_EQ(s.mode, ServoMode::kPbvs);
      EXPECT_EQ(s.reason, ServoReason::kFar);
      EXPECT_EQ(v, v_shadow);
    }
    cmd.push_back(v);
    w.tool += v * T;
  }
  ASSERT_GT(switch_frame, 10);
  // Smooth afterwards too: frame-to-frame changes after the switch stay within 1.5× the law's own rate
  // of change, λT·‖v‖ per frame.
  const double pre = cmd[switch_frame - 1].norm();
  double after_max = 0;
  for (int k = switch_frame; k < switch_frame + 10; ++k) after_max = std::max(after_max, (cmd[k] - cmd[k - 1]).norm());
  EXPECT_LE(after_max, 1.5 * opt.ibvs_gain * T * pre);
  // IBVS took the true tool to the target despite the biased kinematic estimate.
  EXPECT_LE((w.tool - w.target).norm(), 1e-6);
}

TEST(SwitchingServo, PbvsOnlyStopsAtTheBiasedEstimate) {
  PointWorld w;
  w.rig = rig();
  SwitchingOptions<double> opt;
  opt.allow_ibvs = false;
  // PBVS by itself: it stops where the biased chain meets the target.
  opt.refine_extrinsics = false;
  opt.recover_registration = false;
  PointWorld plain = w;
  SwitchingServod servo(w.rig, opt);
  for (int k = 0; k < 600; ++k) {
    Vector3d v;
    ASSERT_EQ(servo.step(k / 30.0, plain.measure(), v), Status::kOk);
    EXPECT_EQ(servo.state().mode, ServoMode::kPbvs);
    plain.tool += v / 30.0;
  }
  EXPECT_NEAR((plain.tool - plain.target).norm(), plain.bias.norm(), 1e-6);
  // With the on-line corrections (the default) the bias is a translation the pairs show: PBVS alone
  // comes within a fraction of a millimetre (the refined stereo follows the chain's depth, so part of
  // its 1 mm depth bias stays).
  SwitchingOptions<double> corrected;
  corrected.allow_ibvs = false;
  SwitchingServod servo2(w.rig, corrected);
  for (int k = 0; k < 600; ++k) {
    Vector3d v;
    ASSERT_EQ(servo2.step(k / 30.0, w.measure(), v), Status::kOk);
    w.tool += v / 30.0;
  }
  EXPECT_LE((w.tool - w.target).norm(), 0.3e-3);
}

TEST(SwitchingServo, LostToolHoldsThenFallsBack) {
  PointWorld w;
  w.rig = rig();
  w.tool = w.target + Vector3d(0.003, 0, 0);
  SwitchingOptions<double> opt;
  opt.lost_frames = 3;
  SwitchingServod servo(w.rig, opt);
  Vector3d v;
  ASSERT_EQ(servo.step(0.0, w.measure(), v), Status::kOk);
  ASSERT_EQ(servo.state().mode, ServoMode::kIbvs);
  for (int k = 1; k <= 3; ++k) {
    EXPECT_EQ(servo.step(k / 30.0, w.measure(false), v), Status::kStale);
    EXPECT_EQ(servo.state().mode, ServoMode::kHold);
    EXPECT_EQ(servo.state().reason, ServoReason::kToolLost);
    EXPECT_EQ(v, Vector3d::Zero());
  }
  EXPECT_EQ(servo.step(4 / 30.0, w.measure(false), v), Status::kOk);
  EXPECT_EQ(servo.state().mode, ServoMode::kPbvs);
  EXPECT_EQ(servo.state().reason, ServoReason::kToolLost);
  EXPECT_LE(v.norm(), 1e-12) << "PBVS resumes from rest (continuity term)";
  // A tool pixel outside the image is not a detection.
  ServoMeasurement<double> m = w.measure();
  m.tool_left = Vector2d(-5, 100);
  EXPECT_EQ(servo.step(5 / 30.0, m, v), Status::kOk);
  EXPECT_EQ(servo.state().reason, ServoReason::kToolNotSeen);
}

TEST(SwitchingServo, BadInputGivesAStatusAndZeroCommand) {
  PointWorld w;
  w.rig = rig();
  SwitchingServod servo(w.rig, SwitchingOptions<double>{});
  Vector3d v(1, 1, 1);
  ServoMeasurement<double> m = w.measure();
  m.target_detected = false;
  EXPECT_EQ(servo.step(0.0, m, v), Status::kNotReady);
  EXPECT_EQ(servo.state().reason, ServoReason::kNoTarget);
  EXPECT_EQ(v, Vector3d::Zero());
  m = w.measure();
  m.tool_in_camera.x() = NAN;
  v.setOnes();
  EXPECT_EQ(servo.step(0.1, m, v), Status::kNonFiniteInput);
  EXPECT_EQ(servo.state().mode, ServoMode::kIdle);
  EXPECT_EQ(v, Vector3d::Zero());
  v.setOnes();
  EXPECT_EQ(servo.step(NAN, w.measure(), v), Status::kNonFiniteInput);
  EXPECT_EQ(v, Vector3d::Zero());
  m = w.measure();
  m.tool_left.x() = NAN;  // a NaN pixel is no detection: PBVS goes on
  EXPECT_EQ(servo.step(0.2, m, v), Status::kOk);
  EXPECT_EQ(servo.state().reason, ServoReason::kToolNotSeen);
  EXPECT_TRUE(v.allFinite());
  // A kinematic estimate behind the camera near the target: the image law refuses, PBVS answers.
  w.tool = w.target;
  m = w.measure();
  m.tool_in_camera = Vector3d(0, 0, -0.01);
  SwitchingOptions<double> far;
  far.switch_distance = 1.0;
  SwitchingServod s2(w.rig, far);
  EXPECT_EQ(s2.step(0.0, m, v), Status::kOk);
  EXPECT_EQ(s2.state().reason, ServoReason::kLawFailed);
  SwitchingOptions<double> bad;
  bad.blend_time = 0;
  EXPECT_THROW(SwitchingServod(w.rig, bad), InvalidInput);
}

TEST(SwitchingServo, StepDoesNotAllocate) {
  PointWorld w;
  w.rig = rig();
  SwitchingServod servo(w.rig, SwitchingOptions<double>{});
  const ServoMeasurement<double> m = w.measure();
  Vector3d v;
  Status s = Status::kOk;
  FULCRUM_EXPECT_NO_ALLOCATION(for (int k = 0; k < 100; ++k) s = servo.step(k * 0.03, m, v));
  EXPECT_EQ(s, Status::kOk);
}

// The servo's stereo model has its right camera turned by 5° about the vertical (the rotation that
// moves disparity): triangulated from the model, the target is far off or behind the cameras. The
// servo refines the rotation from the tool it sees and reaches the target; without refinement the
// target's depth is the model's.
TEST(SwitchingServo, RefinesAWrongStereoRotation) {
  PointWorld w;
  w.rig = rig();
  StereoRig<double> model = w.rig;
  const Eigen::Matrix3d dR = Eigen::AngleAxisd(5 * std::numbers::pi / 180, Vector3d::UnitY()).toRotationMatrix();
  model.T_R_L.linear() = dR.transpose() * w.rig.T_R_L.linear();
  model.T_R_L.translation() = dR.transpose() * w.rig.T_R_L.translation();
  w.bias.setZero();
  for (const bool refine : {true, false}) {
    PointWorld world = w;
    SwitchingOptions<double> opt;
    opt.refine_extrinsics = refine;
    SwitchingServod servo(model, opt);
    Vector3d v;
    Status first = Status::kOk;
    for (int k = 0; k < 400; ++k) {
      const Status s = servo.step(k / 30.0, world.measure(), v);
      if (k == 0) first = s;
      world.tool += v / 30.0;
    }
    if (refine) {
      EXPECT_EQ(first, Status::kOk);
      EXPECT_LE((servo.state().target - w.target).norm(), 1e-4) << "the target triangulated with the refined rig";
      EXPECT_LE(Eigen::AngleAxisd(servo.rig().T_R_L.linear().transpose() * w.rig.T_R_L.linear()).angle(), 1e-3);
      EXPECT_LE((world.tool - w.target).norm(), 1e-6);
      EXPECT_TRUE(servo.modelRig().T_R_L.isApprox(model.T_R_L, 0));
      servo.reset();
      EXPECT_TRUE(servo.rig().T_R_L.isApprox(model.T_R_L, 0));
    } else {
      // The model's rays for the target meet behind the cameras, or far from it: no target, or a wrong one.
      EXPECT_TRUE(first == Status::kNotReady || (servo.state().target - w.target).norm() > 0.01);
    }
  }
}

// The registration is 30° (about the camera's y axis) and 10 mm off: PBVS in the chain's frame would end
// with the tool 4 cm to the side, out of the image. The servo re-estimates the registration from the
// pairs (chain, triangulated) it sees, works in the corrected frame and reaches the target; without
// the recovery the tool leaves the image and stays lost.
TEST(SwitchingServo, RecoversTheRegistrationWhenTheToolIsLost) {
  StereoRig<double> truth = rig();
  Isometry3d T_err = Isometry3d::Identity();  // chain frame from the camera frame
  T_err.linear() = Eigen::AngleAxisd(30 * std::numbers::pi / 180, Vector3d::UnitY()).toRotationMatrix();
  T_err.translation() << 0.006, -0.004, 0.007;
  const Vector3d target(0.0, 0.0, 0.08);
  for (const bool recover : {true, false}) {
    SwitchingOptions<double> opt;
    opt.recover_registration = recover;
    SwitchingServod servo(truth, opt);
    Vector3d tool(0.012, 0.006, 0.085);
    for (int k = 0; k < 900; ++k) {
      ServoMeasurement<double> m;
      m.tool_in_camera = T_err * tool;
      m.tool_detected = truth.left.project(tool, m.tool_left) == Status::kOk &&
                        truth.right.project(Vector3d(truth.T_R_L * tool), m.tool_right) == Status::kOk;
      m.target_detected = truth.left.project(target, m.target_left) == Status::kOk &&
                          truth.right.project(Vector3d(truth.T_R_L * target), m.target_right) == Status::kOk;
      Vector3d v;
      Status s = Status::kOk;
      FULCRUM_EXPECT_NO_ALLOCATION(s = servo.step(k / 30.0, m, v));  // the recovery's umeyama included
      ASSERT_TRUE(s == Status::kOk || s == Status::kStale) << core::toString(s);
      tool += T_err.linear().transpose() * v / 30.0;  // the command is in the chain's frame
    }
    if (recover) {
      EXPECT_GE(servo.state().registration_updates, 10);
      EXPECT_LE((tool - target).norm(), 1e-5);
      EXPECT_EQ(servo.state().mode, ServoMode::kIbvs);
      // The correction maps the chain's target back to within a millimetre of the truth.
      EXPECT_LE((servo.state().T_camera_chain * (T_err * target) - target).norm(), 1e-3);
    } else {
      EXPECT_EQ(servo.state().registration_updates, 0);
      EXPECT_GT((tool - target).norm(), 0.02);
    }
  }
  SwitchingOptions<double> bad;
  bad.registration.min_pairs = 1;
  EXPECT_THROW(SwitchingServod(truth, bad), InvalidInput);
  bad = SwitchingOptions<double>{};
  bad.refiner.prior_angle = NAN;
  EXPECT_THROW(SwitchingServod(truth, bad), InvalidInput);
}

// The default gantry: the endoscope arm and the left instrument arm.
struct Gantry {
  kinematics::SystemConfig config = kinematics::SystemConfig::paperDefault();
  kinematics::Armd endoscope = config.makeArm(config.endoscopeIndex());
  kinematics::Armd left = config.makeArm(0);
  kinematics::ArmJointsd q_endo, q;
  Gantry() {
    const kinematics::ArmJointsd seed = config.arms[0].home;
    Isometry3d T;
    const Vector3d dir = (endoscope.trocar().p_world_fulcrum - endoscope.baseInWorld().translation()).normalized();
    EXPECT_EQ(endoscope.trocar().straightTip(endoscope.trocar().p_world_fulcrum + 0.06 * dir, T), Status::kOk);
    EXPECT_EQ(endoscope.solve(T, 0.0, seed, q_endo), Status::kOk);
    Isometry3d Tt = Isometry3d::Identity();
    const Vector3d d2 = Vector3d(0.3, 0.1, -1).normalized();
    Tt.linear() = Eigen::AngleAxisd(0.5, Vector3d::UnitX()).toRotationMatrix();
    Tt.linear() << d2.unitOrthogonal(), d2.cross(d2.unitOrthogonal()), d2;
    Tt.linear() = Tt.linear() * Eigen::AngleAxisd(0.4, Vector3d::UnitY()).toRotationMatrix();  // wrist bent
    Tt.translation() = left.trocar().p_world_fulcrum + 0.08 * d2;
    EXPECT_EQ(left.solve(Tt, 0.0, seed, q), Status::kOk);
  }
};

TEST(EyeToHandChain, JointRatesMoveTheTipAsCommandedAndKeepTheFulcrum) {
  Gantry g;
  EyeToHandChaind chain(g.endoscope, Isometry3d(Eigen::Translation3d(-0.00275, 0, 0)), g.left);
  InstrumentCommand<double> c;
  EXPECT_EQ(chain.command(g.q, Vector3d(0.01, 0, 0), RollRate::kHeld, c), Status::kNotReady);
  ASSERT_EQ(chain.setEndoscope(g.q_endo), Status::kOk);
  Vector3d p_cam;
  ASSERT_EQ(chain.toolInCamera(g.q, p_cam), Status::kOk);
  Isometry3d T_tip;
  ASSERT_EQ(g.left.forward(g.q, T_tip), Status::kOk);
  EXPECT_LE((chain.cameraInWorld() * p_cam - T_tip.translation()).norm(), 1e-14);
  std::mt19937_64 rng(test::kSeed + 801);
  std::normal_distribution<double> n(0, 0.01);
  for (const RollRate roll : {RollRate::kHeld, RollRate::kFree}) {
    for (int i = 0; i < 50; ++i) {
      const Vector3d v_cam(n(rng), n(rng), n(rng));
      ASSERT_EQ(chain.command(g.q, v_cam, roll, c), Status::kOk);
      EXPECT_LE((c.v_world - chain.cameraInWorld().linear() * v_cam).norm(), 1e-15);
      EXPECT_LE((g.left.baseInWorld().linear() * c.v_base - c.v_world).norm(), 1e-15);
      if (roll == RollRate::kHeld) {
        EXPECT_EQ(c.roll_rate, 0.0);
      }
      // Central differences of the tip along the joint rates.
      const double h = 1e-6;
      kinematics::ArmJointsd qp = g.q, qm = g.q;
      qp.robot += h * c.qdot;
      qm.robot -= h * c.qdot;
      Isometry3d Tp, Tm;
      ASSERT_EQ(g.left.forward(qp, Tp), Status::kOk);
      ASSERT_EQ(g.left.forward(qm, Tm), Status::kOk);
      const Vector3d v_fd = (Tp.translation() - Tm.translation()) / (2 * h);
      EXPECT_LE((v_fd - c.v_world).norm(), 1e-7 * (1 + c.v_world.norm()));
      // The shaft stays through the fulcrum to first order: the fulcrum error grows as h², not h.
      double ep = 0, em = 0;
      ASSERT_EQ(g.left.fulcrumError(qp, ep), Status::kOk);
      ASSERT_EQ(g.left.fulcrumError(qm, em), Status::kOk);
      EXPECT_LE(std::max(ep, em), 1e-10);
      // The angular part: pivots only (held), or pivots plus a shaft roll (free).
      const Eigen::Matrix3d dR = Tp.linear() * Tm.linear().transpose();
      const Eigen::AngleAxisd aa(dR);
      const Vector3d w_fd = aa.angle() * aa.axis() / (2 * h);
      EXPECT_LE((w_fd - c.tip_twist.tail<3>()).norm(), 1e-6 * (1 + c.tip_twist.tail<3>().norm()));
    }
  }
  EXPECT_EQ(chain.command(g.q, Vector3d(NAN, 0, 0), RollRate::kHeld, c), Status::kNonFiniteInput);
  Status s = Status::kOk;
  FULCRUM_EXPECT_NO_ALLOCATION(s = chain.command(g.q, Vector3d(0.01, 0.0, 0.002), RollRate::kFree, c));
  EXPECT_EQ(s, Status::kOk);
  EXPECT_THROW(EyeToHandChaind(g.endoscope, Isometry3d(Eigen::Scaling(2.0)), g.left), InvalidInput);
}

static_assert(trajectory::Primitive<trajectory::NeedleArcMotiond>, "the needle arc is a trajectory primitive");

TEST(NeedlePiercing, ThroughTheTrocarTheNeedleStaysOnItsArcAndStopsAtTheForceLimit) {
  Gantry g;
  Isometry3d T_tip;
  ASSERT_EQ(g.left.forward(g.q, T_tip), Status::kOk);
  // The needle turns about the shaft's direction (a roll), held 60 % back along its body.
  trajectory::CircularNeedled needle;
  needle.radius = 0.008;
  const double grasp = -0.6 * needle.arc_angle;
  needle.T_tip_needle.translation() = -needle.radius * Vector3d(std::cos(grasp), std::sin(grasp), 0);
  const Vector3d s = (T_tip.translation() - g.left.trocar().p_world_fulcrum).normalized();
  trajectory::StitchSited site;
  site.direction = s.unitOrthogonal();
  site.normal = s.cross(site.direction).normalized();  // the needle's axis d × N is then the shaft's
  site.entry = T_tip.translation() + 0.01 * s;
  site.bite_depth = 0.004;
  const Isometry3d T_entry = trajectory::needleEntryPose(needle, site);
  EXPECT_LE((T_entry * needle.pointInTip() - site.entry).norm(), 1e-14);
  trajectory::ForceWatch<double> watch;
  watch.threshold = 2.0;
  watch.braking_deceleration = 0.2;
  trajectory::NeedleArcMotiond arc(T_entry, needle, site.normal, {1.0, 4.0}, watch);
  EXPECT_NEAR(arc.biteDepth(), site.bite_depth, 1e-12);
  const double half = std::sqrt(0.008 * 0.008 - 0.004 * 0.004);
  EXPECT_LE((arc.exitPoint() - (site.entry + 2 * half * site.direction)).norm(), 1e-12);
  // Follow the nominal turn through the trocar IK at 1 kHz.
  kinematics::ArmJointsd q = g.q;
  double worst_arc = 0, worst_fulcrum = 0;
  trajectory::MotionSample<double> ms;
  for (double t = 0; t <= arc.duration(); t += 1e-3) {
    ASSERT_EQ(arc.sample(t, ms), Status::kOk);
    kinematics::ArmJointsd next;
    ASSERT_EQ(g.left.solve(ms.pose, 0.0, q, next), Status::kOk) << "t = " << t;
    q = next;
    Isometry3d T;
    ASSERT_EQ(g.left.forward(q, T), Status::kOk);
    const Vector3d p = T * needle.pointInTip() - arc.centre();
    worst_arc = std::max({worst_arc, std::abs(p.norm() - needle.radius), std::abs(p.dot(arc.axis()))});
    double fe = 0;
    ASSERT_EQ(g.left.fulcrumError(q, fe), Status::kOk);
    worst_fulcrum = std::max(worst_fulcrum, fe);
  }
  std::printf("[ needle ] turn %.1f deg in %.2f s: needle point off its arc %.2e m, fulcrum error %.2e m\n",
              arc.totalAngle() * 180 / std::numbers::pi, arc.duration(), worst_arc, worst_fulcrum);
  EXPECT_LE(worst_arc, 1e-4);
  EXPECT_LE(worst_fulcrum, 1e-9);
  // The sampled twist is the derivative of the sampled pose.
  trajectory::MotionSample<double> a, b;
  ASSERT_EQ(arc.sample(0.3 - 1e-6, a), Status::kOk);
  ASSERT_EQ(arc.sample(0.3 + 1e-6, b), Status::kOk);
  ASSERT_EQ(arc.sample(0.3, ms), Status::kOk);
  EXPECT_LE(((b.pose.translation() - a.pose.translation()) / 2e-6 - ms.twist.head<3>()).norm(), 1e-6);
  // The force limit: the tissue pushes back once the point is 3 mm in; the turn stops on the arc.
  core::ForceSample<double> f;
  bool stopped = false;
  double last_angle = 0;
  for (double t = 0; t <= arc.duration() + 0.5; t += 1e-3) {
    f.t = t;
    const double depth = -(arc.stopped() ? 0.0 : (ms.pose * needle.pointInTip() - site.entry).dot(site.normal));
    f.value = Vector3d(0, 0, depth > 0.003 ? 3.0 : 0.5);
    const Status st = arc.step(t, f, ms);
    if (st == Status::kThresholdReached) stopped = true;
    const Vector3d p = ms.pose * needle.pointInTip() - arc.centre();
    EXPECT_NEAR(p.norm(), needle.radius, 1e-12);
    last_angle = ms.s * arc.totalAngle();
  }
  EXPECT_TRUE(stopped);
  EXPECT_LT(last_angle, arc.totalAngle());
  EXPECT_GT(last_angle, arc.stopAngle());
  EXPECT_EQ(ms.twist.norm(), 0.0) << "at rest after braking";
  // Bad input.
  trajectory::StitchSited bad = site;
  bad.bite_depth = 0.009;
  EXPECT_THROW((void)trajectory::needleEntryPose(needle, bad), InvalidInput);
  EXPECT_THROW(trajectory::NeedleArcMotiond(T_entry, needle, -site.normal, {1.0, 4.0}, watch), InvalidInput);
  EXPECT_EQ(arc.sample(NAN, ms), Status::kNonFiniteInput);
  EXPECT_EQ(arc.sample(arc.duration() + 1, ms), Status::kOutOfRange);
}

}  // namespace
}  // namespace fulcrum::vision
