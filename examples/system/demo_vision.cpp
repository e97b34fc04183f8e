// fulcrum-demo part (c): stereo visual guidance to a laser dot, then the circular piercing.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <numbers>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <fulcrum/drivers.hpp>
#include <fulcrum/trajectory.hpp>
#include <fulcrum/vision.hpp>

#include "fulcrum/sim/servo_scene.hpp"
#include "demo_parts.hpp"
#include "expect_ok.hpp"
#include "patient_side.hpp"

namespace fulcrum::examples::system {
namespace {

// ------------------------------------------------------------------------------------------------
// (c) Visual guidance to a laser dot, then the piercing.

int peakJoint(const examples::system::ArmRunStats& st) {
  int j = 0;
  (void)st.peak_speed.maxCoeff(&j);
  return j + 1;
}

}  // namespace

bool partC(const Options& o, std::string& report) {
  sim::ServoScene scene;
  const std::string cfg_dir = FULCRUM_SOURCE_DIR "/examples/config/";
  scene.setTrueRig(drivers::loadStereoCalibration(cfg_dir + "endoscope_left.yaml",
                                                  cfg_dir + "endoscope_right.yaml",
                                                  cfg_dir + "endoscope_extrinsics.yaml"));
  std::mt19937 rng(o.seed);
  Vector3d start, target;
  if (!sim::drawServoTask(scene, rng, start, target)) {
    report += "(c) visual guidance: no reachable task drawn\n";
    return false;
  }
  const auto& arm = scene.instrument();
  kinematics::ArmJoints<double> q0;
  if (scene.solveStraight(start, q0) != Status::kOk) return false;
  std::printf("  part c: stereo servo to the laser dot through MXT ...\n");
  std::fflush(stdout);
  PatientSideArm hw(scene.config().arm("left").robot, q0);
  // The fourth arm: the endoscope holds the camera still behind its own MXT link.
  PatientSideArm endoscope(scene.config().arms[scene.config().endoscopeIndex()].robot, scene.endoscopeJoints());
  double camera_drift = 0;
  const auto robots = [&](kinematics::ArmJoints<double>& q) {
    kinematics::ArmJoints<double> e = scene.endoscopeJoints();
    if (endoscope.track(e) != Status::kOk) return Status::kLinkLost;
    camera_drift = std::max(camera_drift, (e.robot - scene.endoscopeJoints().robot).cwiseAbs().maxCoeff());
    return hw.track(q);
  };
  sim::ServoLoopOptions ls;
  ls.duration = o.quick ? 5.0 : 8.0;
  ls.record = true;
  const sim::ServoRun r = sim::runServo(scene, start, target, sim::ServoErrors{}, ls, rng, robots);
  endoscope.finish();
  std::ofstream csv(o.out + "/c_servo.csv");
  csv << "t,error,image_error,mode,tool_u,tool_v,target_u,target_v\n";
  for (const sim::ServoFrame& f : r.frames) {
    csv << f.t << ',' << f.error << ',' << f.image_error << ','
        << (f.mode == vision::ServoMode::kIbvs   ? "IBVS"
            : f.mode == vision::ServoMode::kPbvs ? "PBVS"
                                                 : "idle")
        << ',' << f.tool_px.x() << ',' << f.tool_px.y() << ',' << f.target_px.x() << ',' << f.target_px.y()
        << '\n';
  }
  char line[400];
  if (r.failure != Status::kOk) {
    std::snprintf(line, sizeof line, "(c) visual guidance failed: %s\n", core::toString(r.failure));
    report += line;
    return false;
  }
  std::snprintf(
      line, sizeof line,
      "(c) visual guidance (stereo calibration from camera_info YAML; deflection 3 mm, registration 3°/4 mm, "
      "pixel noise 0.3 px): start %.1f mm from the dot; PBVS → IBVS at %.2f s with %.2f mm left; final "
      "error %.2f mm; fulcrum error ≤ %.1e m; MXT %ld cycles, %ld refused, %ld speed-limited (peak joint "
      "speed "
      "%.0f %% of rated, J%d)\n",
      1e3 * (start - target).norm(), r.switch_time, 1e3 * r.pbvs_error, 1e3 * r.final_error, r.worst_fulcrum,
      hw.stats().mxt_cycles, hw.stats().refused, hw.stats().limited, 100 * hw.stats().peak_speed.maxCoeff(),
      peakJoint(hw.stats()));
  report += line;
  std::snprintf(line, sizeof line,
                "    endoscope arm held still through its own MXT link: %ld cycles, %ld refused, joints "
                "within %.1e rad "
                "of the hold (float32 on the wire)\n",
                endoscope.stats().mxt_cycles, endoscope.stats().refused, camera_drift);
  report += line;
  // The piercing: re-orient so the needle's point is on the reached point, turn it through the tissue.
  core::Isometry3d T_tip = core::Isometry3d::Identity();
  kinematics::ArmJoints<double> q = r.q_final;
  fulcrum::examples::expectOk(arm.forward(q, T_tip), "arm.forward");
  trajectory::CircularNeedled needle;
  needle.radius = 0.008;
  const double grasp = -0.6 * needle.arc_angle;
  needle.T_tip_needle.translation() = -needle.radius * Vector3d(std::cos(grasp), std::sin(grasp), 0);
  const Vector3d s = (T_tip.translation() - arm.trocar().p_world_fulcrum).normalized();
  trajectory::StitchSited site;
  site.direction = s.unitOrthogonal();
  site.normal = s.cross(site.direction).normalized();
  site.entry = T_tip.translation();
  site.bite_depth = 0.004;
  const core::Isometry3d T_entry = trajectory::needleEntryPose(needle, site);
  trajectory::CartesianLimits<double> lim;
  lim.linear_velocity = 0.02;
  lim.linear_acceleration = 0.1;
  lim.angular_velocity = 1.0;
  lim.angular_acceleration = 4.0;
  const trajectory::LinearMotion<double> approach(T_tip, T_entry, lim);
  trajectory::ForceWatch<double> watch;
  watch.threshold = 2.0;
  trajectory::NeedleArcMotiond arc(T_entry, needle, site.normal, {1.0, 4.0}, watch);
  std::ofstream pc(o.out + "/c_piercing.csv");
  pc << "phase,t,x,y,z\n";
  double worst_arc = 0;
  trajectory::MotionSample<double> ms;
  for (int phase = 0; phase < 2; ++phase) {
    const double T = phase == 0 ? approach.duration() : arc.duration();
    for (double t = 0; t <= T; t += 1e-3) {
      const Status st = phase == 0 ? approach.sample(t, ms) : arc.sample(t, ms);
      kinematics::ArmJoints<double> next;
      if (st != Status::kOk || arm.solve(ms.pose, 0.0, q, next) != Status::kOk ||
          hw.track(next) != Status::kOk) {
        report += "    piercing failed\n";
        return false;
      }
      q = next;
      core::Isometry3d T_now = core::Isometry3d::Identity();
      fulcrum::examples::expectOk(arm.forward(q, T_now), "arm.forward");
      const Vector3d p = T_now * needle.pointInTip();
      if (phase == 1 && t > 0.05) {
        const Vector3d rr = p - arc.centre();
        worst_arc = std::max({worst_arc, std::abs(rr.norm() - needle.radius), std::abs(rr.dot(arc.axis()))});
      }
      pc << (phase == 0 ? "approach" : "arc") << ',' << t << ',' << p.x() << ',' << p.y() << ',' << p.z()
         << '\n';
    }
  }
  hw.finish();
  std::snprintf(
      line, sizeof line,
      "    piercing: %.0f° turn of an 8 mm needle, bite %.1f mm; executed needle point off its arc ≤ %.2f mm "
      "(MXT cycle and wrist servo lag)\n",
      arc.totalAngle() * 180 / std::numbers::pi, 1e3 * arc.biteDepth(), 1e3 * worst_arc);
  report += line;
  return r.converged && r.final_error < 2e-3 && worst_arc < 2e-3 && hw.stats().refused == 0;
}

}  // namespace fulcrum::examples::system
