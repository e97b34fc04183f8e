// The other drivers: the haptic device concept, the force limiter and the scripted operator; the
// wrist servos (coupling round trip, refusals, the cable's lag and compliance); the stereo
// endoscope's camera_info files (the shipped ones load, every malformed variant is refused naming
// file and field); the master console (scaling, clutch without jumps, foot-switch hand-over).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fulcrum/drivers/camera_info.hpp"
#include "fulcrum/drivers/haptic_device.hpp"
#include "fulcrum/drivers/master_console.hpp"
#include "fulcrum/drivers/wrist_servo.hpp"
#include "fulcrum/sim/haptic_device.hpp"
#include "fulcrum/sim/wrist_servos.hpp"
#include "test_support.hpp"

namespace fulcrum::drivers {
namespace {

using sim::SimulatedHapticDevice;
using sim::SimulatedWristServos;

TEST(ForceLimiter, ClampsToThePeakAndKeepsTheContinuousBudget) {
  ForceLimiter lim(ForceLimits{}, 1000.0);
  Eigen::Vector3d out;
  EXPECT_EQ(lim.limit(Eigen::Vector3d(0, 0, 1.0), out), Status::kOk);
  EXPECT_DOUBLE_EQ(out.z(), 1.0);
  EXPECT_EQ(lim.limit(Eigen::Vector3d(0, 0, 20.0), out), Status::kThresholdReached);
  EXPECT_NEAR(out.norm(), 8.5, 1e-12) << "a short peak passes up to 8.5 N";
  // 5 N held for 3 s: the RMS budget scales it to 1.4 N.
  for (int i = 0; i < 3000; ++i) (void)lim.limit(Eigen::Vector3d(5.0, 0, 0), out);
  EXPECT_NEAR(out.norm(), 1.4, 1e-9);
  EXPECT_LE(lim.meanSquare(), 1.4 * 1.4 * (1 + 1e-9));
  EXPECT_EQ(lim.limit(Eigen::Vector3d(std::nan(""), 0, 0), out), Status::kNonFiniteInput);
  EXPECT_EQ(out, Eigen::Vector3d::Zero());
  EXPECT_NE(test::invalidInputMessage([] {
              ForceLimiter l(ForceLimits{1.0, 2.0, 1.0}, 1000.0);
            }).find("ForceLimits"),
            std::string::npos);
}

TEST(SimulatedHapticDevice, TheHandFollowsItsPathAndYieldsToForce) {
  static_assert(HapticDevice<SimulatedHapticDevice>);
  SimulatedHapticDevice dev(
      [](double t) { return Eigen::Vector3d(0.02 * std::sin(2 * std::numbers::pi * 0.5 * t), 0, 0); },
      [](double t) { return t > 1.2 ? 1U : 0U; });
  HapticState s;
  double worst = 0;
  for (int i = 0; i < 1000; ++i) {
    dev.advance(1e-3);
    ASSERT_EQ(dev.read(s), Status::kOk);
    if (i > 300) worst = std::max(worst, std::abs(s.position.x() - 0.02 * std::sin(2 * std::numbers::pi * 0.5 * s.time)));
  }
  EXPECT_LT(worst, 3e-3) << "a 300 N/m grip follows a 2 cm, 0.5 Hz path within 3 mm";
  EXPECT_EQ(s.buttons, 0U);
  // A 1.5 N push against a hand holding still at x = 0 (the path at t = 2 s): it yields 5 mm.
  SimulatedHapticDevice still([](double) { return Eigen::Vector3d::Zero(); });
  ASSERT_EQ(still.command(Eigen::Vector3d(1.5, 0, 0)), Status::kOk);
  for (int i = 0; i < 3000; ++i) still.advance(1e-3);
  ASSERT_EQ(still.read(s), Status::kOk);
  EXPECT_NEAR(s.position.x(), 1.5 / 300.0, 1e-4);
  dev.advance(0.5);
  ASSERT_EQ(dev.read(s), Status::kOk);
  EXPECT_EQ(s.buttons, 1U);
}

TEST(WristServos, CouplingRoundTripRefusalsLagAndCompliance) {
  const kinematics::Couplingd c = kinematics::Couplingd::makeDefault();
  WristServoOptions o;
  WristServoCommand cmd(c, o);
  SimulatedWristServos servo(c, o);
  const Vector4 start(0.1, 0.2, -0.1, 0.3);
  servo.reset(start);
  cmd.reset(c.actuatorsFromJoints(start));
  EXPECT_LT((c.jointsFromActuators(c.actuatorsFromJoints(start)) - start).norm(), 1e-14);
  Vector4 a;
  EXPECT_EQ(cmd.command(Vector4(0.1, 0.2, -0.1, std::nan("")), a), Status::kNonFiniteInput);
  EXPECT_EQ(cmd.command(Vector4(0.1, 2.0, -0.1, 0.3), a), Status::kOutOfRange);    // pitch beyond 80°
  EXPECT_EQ(cmd.command(Vector4(0.1, 0.4, -0.1, 0.3), a), Status::kStepTooLarge);  // 0.2 rad in 1 ms
  {
    WristServoCommand limited(c, o);
    limited.reset(c.actuatorsFromJoints(start));
    Vector4 b;
    EXPECT_EQ(limited.commandLimited(Vector4(0.1, 0.4, -0.1, 0.3), b), Status::kThresholdReached);
    EXPECT_NEAR((b - c.actuatorsFromJoints(start)).cwiseAbs().maxCoeff(), o.motor_speed / o.rate, 1e-12);
  }
  // A 0.1 rad pitch ramp over 0.1 s, then hold: the joint follows with a lag, then settles.
  const Vector4 goal(0.1, 0.3, -0.1, 0.3);
  std::vector<double> err;
  for (int i = 1; i <= 600; ++i) {
    const double f = std::min(1.0, i / 100.0);
    ASSERT_EQ(cmd.command(start + f * (goal - start), a), Status::kOk) << i;
    ASSERT_EQ(servo.step(a), Status::kOk);
    err.push_back((servo.joints() - (start + f * (goal - start))).norm());
  }
  EXPECT_GT(err[99], 1e-3) << "the servo lags during the ramp";
  EXPECT_LT(err.back(), 1e-5) << "and settles";
  // A 0.01 N·m load on pitch: the cable stretches by τ/k.
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(servo.step(a, Vector4(0, 0.01, 0, 0)), Status::kOk);
  EXPECT_NEAR(goal(1) - servo.joints()(1), 0.01 / o.cable_stiffness, 1e-5);
  const Vector4 before = servo.joints();
  EXPECT_EQ(servo.step(Vector4::Constant(std::nan(""))), Status::kNonFiniteInput);
  EXPECT_EQ(servo.joints(), before);
}

const std::string kConfig = FULCRUM_SOURCE_DIR "/examples/config/";

TEST(CameraInfo, TheShippedEndoscopeCalibrationLoads) {
  const CameraInfo left = loadCameraInfo(kConfig + "endoscope_left.yaml");
  EXPECT_EQ(left.name, "endoscope/left");
  EXPECT_EQ(left.camera.width, 640);
  EXPECT_DOUBLE_EQ(left.camera.fx, 800.0);
  EXPECT_DOUBLE_EQ(left.camera.k1, -0.25);
  const vision::StereoRig<double> rig =
      loadStereoCalibration(kConfig + "endoscope_left.yaml", kConfig + "endoscope_right.yaml",
                            kConfig + "endoscope_extrinsics.yaml");
  EXPECT_NEAR(rig.T_R_L.translation().x(), -0.0055, 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(rig.T_R_L.linear()).angle(), 0.02, 1e-9);
  // Without the extrinsics file: the rectified pair (identity R, P_r(0,3) = −f·B) gives the baseline.
  const vision::StereoRig<double> rect =
      loadStereoCalibration(kConfig + "endoscope_left.yaml", kConfig + "endoscope_right.yaml");
  EXPECT_NEAR(rect.T_R_L.translation().x(), -0.0055, 1e-12);
  EXPECT_NEAR((rect.T_R_L.linear() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
  // The loaded rig triangulates what it projects.
  const Eigen::Vector3d P(0.004, -0.003, 0.08);
  Eigen::Vector2d pl, pr, xl, xr;
  ASSERT_EQ(rig.left.project(P, pl), Status::kOk);
  ASSERT_EQ(rig.right.project(Eigen::Vector3d(rig.T_R_L * P), pr), Status::kOk);
  ASSERT_EQ(rig.left.normalize(pl, xl), Status::kOk);
  ASSERT_EQ(rig.right.normalize(pr, xr), Status::kOk);
  Eigen::Vector3d back;
  ASSERT_EQ(rig.triangulateMidpoint(xl, xr, back), Status::kOk);
  EXPECT_LT((back - P).norm(), 1e-7);
}

TEST(CameraInfo, MalformedFilesAreRefusedNamingFileAndField) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "fulcrum_camera_info_test";
  std::filesystem::create_directories(dir);
  std::ifstream in(kConfig + "endoscope_left.yaml");
  const std::string good((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto variant = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    const std::size_t at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    s.replace(at, from.size(), to);
    const std::string path = (dir / "bad.yaml").string();
    std::ofstream(path) << s;
    return test::invalidInputMessage([&] { (void)loadCameraInfo(path); });
  };
  struct Case {
    std::string from;
    std::string to;
    std::string expect;
  };
  for (const Case& c : {Case{"plumb_bob", "equidistant", "distortion_model"},
                        Case{"image_width: 640", "image_width: -1", "image_width"},
                        Case{"image_width: 640", "image_widt: 640", "image_width"},
                        Case{"[800.0, 0.0, 320.0, 0.0, 800.0, 240.0, 0.0, 0.0, 1.0]", "[800.0, 0.0, 320.0]",
                             "camera_matrix.data"},
                        Case{"[800.0, 0.0, 320.0, 0.0, 800.0, 240.0, 0.0, 0.0, 1.0]",
                             "[800.0, 0.0, 320.0, 0.0, x, 240.0, 0.0, 0.0, 1.0]", "camera_matrix"},
                        Case{"[800.0, 0.0, 320.0, 0.0, 800.0, 240.0, 0.0, 0.0, 1.0]",
                             "[.nan, 0.0, 320.0, 0.0, 800.0, 240.0, 0.0, 0.0, 1.0]", "non-finite"},
                        Case{"  rows: 1\n  cols: 5", "  rows: 5\n  cols: 1", "distortion_coefficients"},
                        Case{"[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]",
                             "[2.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]", "rectification_matrix"},
                        Case{"projection_matrix:", "projection:", "projection_matrix"},
                        Case{"camera_matrix:\n  rows: 3", "camera_matrix: [\n  rows: 3", "bad.yaml:"},
                        // Issue 23: duplicate keys, skew, K's third row, sizes, principal points.
                        Case{"image_height: 480", "image_height: 480\nimage_width: 99", "duplicate key 'image_width'"},
                        Case{"image_width: 640", "image_width: 2147483647", "image_width: must be in [1, 65536]"},
                        Case{"[800.0, 0.0, 320.0, 0.0, 800.0, 240.0, 0.0, 0.0, 1.0]",
                             "[800.0, 0.5, 320.0, 0.0, 800.0, 240.0, 0.0, 0.0, 1.0]", "no skew"},
                        Case{"[800.0, 0.0, 320.0, 0.0, 800.0, 240.0, 0.0, 0.0, 1.0]",
                             "[800.0, 0.0, 320.0, 0.0, 800.0, 240.0, 0.0, 1.0, 1.0]", "no skew"},
                        Case{"[800.0, 0.0, 320.0, 0.0, 800.0, 240.0, 0.0, 0.0, 1.0]",
                             "[800.0, 0.0, 1e300, 0.0, 800.0, 240.0, 0.0, 0.0, 1.0]", "principal point"},
                        Case{"camera_name: endoscope/left", "camera_name: " + std::string(3000, '['),
                             "bad.yaml"}}) {
    const std::string msg = variant(c.from, c.to);
    EXPECT_NE(msg.find("bad.yaml"), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.expect), std::string::npos) << c.to << " → " << msg;
  }
  EXPECT_NE(test::invalidInputMessage([&] {
              (void)loadCameraInfo((dir / "missing.yaml").string());
            }).find("cannot be opened"),
            std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(MasterConsole, ScalingClutchAndHandOverNeverJump) {
  const std::vector<Eigen::Vector3d> tips{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.05, 0, 0),
                                          Eigen::Vector3d(0.1, 0, 0)};
  MasterConsole console(2, tips);
  HapticState s;
  s.position = Eigen::Vector3d(0.3, 0.2, 0.1);  // wherever the stylus is when the master engages
  int arm = -1;
  Eigen::Vector3d t;
  ASSERT_EQ(console.update(0, s, arm, t), Status::kOk);
  EXPECT_EQ(arm, 0);
  EXPECT_EQ(t, tips[0]) << "engaging does not move the tool";
  s.position.x() += 0.04;
  ASSERT_EQ(console.update(0, s, arm, t), Status::kOk);
  EXPECT_NEAR(t.x(), 0.01, 1e-15) << "4 cm of master are 1 cm of tool (scale 0.25)";
  // Clutch: the master moves back 4 cm, the tool holds; released, the tool continues from there.
  s.buttons = 1;
  s.position.x() -= 0.04;
  EXPECT_EQ(console.update(0, s, arm, t), Status::kNotReady);
  EXPECT_NEAR(t.x(), 0.01, 1e-15);
  s.buttons = 0;
  ASSERT_EQ(console.update(0, s, arm, t), Status::kOk);
  EXPECT_NEAR(t.x(), 0.01, 1e-15);
  s.position.x() += 0.02;
  ASSERT_EQ(console.update(0, s, arm, t), Status::kOk);
  EXPECT_NEAR(t.x(), 0.015, 1e-15);
  // Foot switch: master 0 takes arm 2 (free); arm 0 holds at 15 mm; arm 1 is master 1's.
  EXPECT_EQ(console.assign(0, 1), Status::kInvalidArgument);
  EXPECT_EQ(console.assign(0, 7), Status::kOutOfRange);
  ASSERT_EQ(console.assign(0, 2), Status::kOk);
  ASSERT_EQ(console.update(0, s, arm, t), Status::kOk);
  EXPECT_EQ(arm, 2);
  EXPECT_EQ(t, tips[2]) << "the new arm does not jump";
  EXPECT_NEAR(console.target(0).x(), 0.015, 1e-15) << "the released arm holds";
  s.position.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(console.update(0, s, arm, t), Status::kNonFiniteInput);
  EXPECT_EQ(t, tips[2]);
  EXPECT_EQ(console.masterForce(Eigen::Vector3d(0, 0, 2)), Eigen::Vector3d(0, 0, 2));
  EXPECT_NE(test::invalidInputMessage([] { MasterConsole c(3, {}); }).find("MasterConsole"),
            std::string::npos);
}

}  // namespace
}  // namespace fulcrum::drivers
