// fulcrum-visual-servoing: the paper's §3.2 closed loop in simulation.
//
// An RV-6SL holds the stereo endoscope still; another drives a wristed instrument through its trocar
// towards a laser dot. The servo's model carries the paper's error sources (shaft deflection, stereo
// extrinsics, focal length, camera-to-robot registration, distortion, pixel noise). A Monte Carlo
// over random targets compares PBVS alone with PBVS → IBVS switching; then, for one run, the needle
// is re-oriented at the reached point and the circular needle is turned through the tissue along its
// own arc. Writes a report and CSV files for scripts/plot_visual_servoing.py.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <fulcrum/core/version.hpp>
#include <fulcrum/trajectory.hpp>

#include "expect_ok.hpp"
#include "fulcrum/sim/servo_scene.hpp"

namespace {

using namespace fulcrum::sim;  // NOLINT(google-build-using-namespace): example
using fulcrum::Status;

void usage() {
  std::printf(
      "usage: fulcrum-visual-servoing [--out DIR] [--runs N]\n"
      "  --out DIR   folder for the report and CSV output (default: out/visual_servoing)\n"
      "  --runs N    Monte Carlo runs per configuration (default 300)\n");
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

struct Config {
  const char* name;
  ServoErrors errors;
  bool ibvs;
  bool refine = true;         ///< the servo refines the stereo rotation on line
  bool recover = true;        ///< the servo re-estimates the registration when the tool is lost
  bool triangulated = false;  ///< IBVS depth triangulated (else from the chain)
  bool start_in_view = false; ///< the tool starts in both images (else anywhere 25–52 mm from the target)
};

const char* modeName(fulcrum::vision::ServoMode m) {
  switch (m) {
    case fulcrum::vision::ServoMode::kPbvs: return "pbvs";
    case fulcrum::vision::ServoMode::kIbvs: return "ibvs";
    case fulcrum::vision::ServoMode::kHold: return "hold";
    case fulcrum::vision::ServoMode::kIdle: return "idle";
  }
  return "?";
}

void writeTrace(std::ofstream& f, int run, const char* config, const ServoRun& r) {
  for (const ServoFrame& fr : r.frames) {
    f << config << ',' << run << ',' << fr.t << ',' << fr.tool_px.x() << ',' << fr.tool_px.y() << ','
      << fr.target_px.x() << ',' << fr.target_px.y() << ',' << fr.error << ',' << fr.speed << ','
      << modeName(fr.mode) << '\n';
  }
}

// Re-orients the instrument so that the needle's point sits on the reached point, then turns the needle
// through the tissue; every 1 ms sample goes through the trocar IK.
int pierce(const ServoScene& scene, const ServoRun& run, const Vector3d& target, const std::string& out_dir,
           std::string& report) {
  const auto& arm = scene.instrument();
  fulcrum::core::Isometry3d T_tip;
  fulcrum::examples::expectOk(arm.forward(run.q_final, T_tip), "arm.forward");
  fulcrum::trajectory::CircularNeedled needle;
  needle.radius = 0.008;
  const double grasp = -0.6 * needle.arc_angle;
  needle.T_tip_needle.translation() = -needle.radius * Vector3d(std::cos(grasp), std::sin(grasp), 0);
  const Vector3d s = (T_tip.translation() - arm.trocar().p_world_fulcrum).normalized();
  fulcrum::trajectory::StitchSited site;
  site.direction = s.unitOrthogonal();
  site.normal = s.cross(site.direction).normalized();
  site.entry = target;
  site.bite_depth = 0.004;
  const fulcrum::core::Isometry3d T_entry = fulcrum::trajectory::needleEntryPose(needle, site);
  fulcrum::trajectory::CartesianLimits<double> lim;
  lim.linear_velocity = 0.02;
  lim.linear_acceleration = 0.1;
  lim.angular_velocity = 1.0;
  lim.angular_acceleration = 4.0;
  const fulcrum::trajectory::LinearMotion<double> approach(T_tip, T_entry, lim);
  fulcrum::trajectory::ForceWatch<double> watch;
  watch.threshold = 2.0;
  fulcrum::trajectory::NeedleArcMotiond arc(T_entry, needle, site.normal, {1.0, 4.0}, watch);
  std::ofstream f(out_dir + "/piercing.csv");
  f << "phase,t,x,y,z,fulcrum_error\n";
  fulcrum::kinematics::ArmJoints<double> q = run.q_final;
  double worst_arc = 0, worst_fulcrum = 0;
  fulcrum::trajectory::MotionSample<double> ms;
  for (int phase = 0; phase < 2; ++phase) {
    const double T = phase == 0 ? approach.duration() : arc.duration();
    for (double t = 0; t <= T; t += 1e-3) {
      const Status st = phase == 0 ? approach.sample(t, ms) : arc.sample(t, ms);
      fulcrum::kinematics::ArmJoints<double> next;
      const Status s2 = st == Status::kOk ? arm.solve(ms.pose, 0.0, q, next) : st;
      if (s2 != Status::kOk) {
        std::printf("piercing: %s at t = %.3f s (%s)\n", fulcrum::core::toString(s2), t,
                    phase == 0 ? "approach" : "arc");
        return 1;
      }
      q = next;
      fulcrum::core::Isometry3d T_now;
      fulcrum::examples::expectOk(arm.forward(q, T_now), "arm.forward");
      const Vector3d p = T_now * needle.pointInTip();
      double fe = 0;
      fulcrum::examples::expectOk(arm.fulcrumError(q, fe), "arm.fulcrumError");
      worst_fulcrum = std::max(worst_fulcrum, fe);
      if (phase == 1) {
        const Vector3d r = p - arc.centre();
        worst_arc = std::max({worst_arc, std::abs(r.norm() - needle.radius), std::abs(r.dot(arc.axis()))});
      }
      f << (phase == 0 ? "approach" : "arc") << ',' << t << ',' << p.x() << ',' << p.y() << ',' << p.z() << ','
        << fe << '\n';
    }
  }
  char line[512];
  std::snprintf(line, sizeof line,
                "piercing after the servo: %.1f deg turn, bite %.1f mm, exit %.1f mm from the entry; needle point "
                "off its arc %.1e m, fulcrum error %.1e m\n",
                arc.totalAngle() * 180 / std::numbers::pi, 1e3 * arc.biteDepth(), 1e3 * (arc.exitPoint() - arc.entryPoint()).norm(),
                worst_arc, worst_fulcrum);
  report += line;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out_dir = "out/visual_servoing";
  int runs = 300;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--out") == 0 && i + 1 < argc) {
      out_dir = argv[++i];
    } else if (std::strcmp(argv[i], "--runs") == 0 && i + 1 < argc) {
      runs = std::atoi(argv[++i]);
    } else {
      usage();
      return std::strcmp(argv[i], "--help") == 0 ? 0 : 2;
    }
  }
  if (runs < 1) {
    usage();
    return 2;
  }
  std::filesystem::create_directories(out_dir);
  std::printf("fulcrum %s visual servoing: %d runs per configuration\n", fulcrum::versionString(), runs);
  const ServoScene scene;
  ServoErrors nominal;
  ServoErrors half = nominal;
  half.noise_px = 0.5;
  ServoErrors stress = nominal;  // the registration 30 deg and 10 mm off
  stress.registration_angle_deg = 30;
  stress.registration_offset = 0.010;
  ServoErrors cal2 = half, cal5 = half;  // stereo rotation 2 and 5 deg off, 0.5 px
  cal2.extrinsic_angle_deg = 2;
  cal5.extrinsic_angle_deg = 5;
  const Config configs[] = {
      {"switching", nominal, true},
      {"pbvs_only", nominal, false},
      {"switching_0.5px", half, true},
      {"pbvs_only_0.5px", half, false},
      {"switching_stereo2deg", cal2, true},
      {"switching_stereo5deg", cal5, true},
      {"switching_stereo5deg_tri", cal5, true, true, true, true},
      {"stereo5deg_unrefined", cal5, true, false, true},
      {"switching_30deg_10mm", stress, true, true, true, false, true},
      {"30deg_10mm_unrecovered", stress, true, true, false, false, true},
      {"pbvs_only_30deg_10mm", stress, false, true, true, false, true},
      {"30deg_10mm_start_anywhere", stress, true},
  };
  std::ofstream mc(out_dir + "/montecarlo.csv"), traces(out_dir + "/traces.csv");
  mc << "config,run,converged,final_error,pbvs_error,switch_time,switch_jump,worst_fulcrum,registration_updates,"
        "extrinsic_error_start,extrinsic_error_end,registration_error_start,registration_error_end\n";
  traces << "config,run,t,tool_u,tool_v,target_u,target_v,error,speed,mode\n";
  std::string report =
      "configuration             converged  final error p50 / p95 / max [mm]   switch jump max  registration "
      "error at the target p95, start -> end [mm]  stereo rotation error p95 at the end [deg]\n";
  int failures = 0;
  ServoRun first;
  Vector3d first_target;
  for (const Config& c : configs) {
    std::mt19937_64 rng(20261215);  // the same targets for every configuration
    ServoLoopOptions ls;
    ls.servo.allow_ibvs = c.ibvs;
    ls.servo.refine_extrinsics = c.refine;
    ls.servo.recover_registration = c.recover;
    ls.servo.depth = c.triangulated ? fulcrum::vision::DepthSource::kTriangulated : fulcrum::vision::DepthSource::kKinematic;
    std::vector<double> err, jump, ext_end, reg_start, reg_end;
    int converged = 0;
    for (int i = 0; i < runs; ++i) {
      Vector3d start, target;
      if (!drawServoTask(scene, rng, start, target, 100, c.start_in_view)) {
        std::printf("%s run %d: no reachable task drawn\n", c.name, i);
        return 1;
      }
      ls.record = i < 6;
      const ServoRun r = runServo(scene, start, target, c.errors, ls, rng);
      if (r.failure != Status::kOk) {
        std::printf("%s run %d: %s\n", c.name, i, fulcrum::core::toString(r.failure));
        ++failures;
        continue;
      }
      converged += r.converged ? 1 : 0;
      reg_start.push_back(r.registration_error_start);
      reg_end.push_back(r.registration_error_end);
      err.push_back(r.final_error);
      ext_end.push_back(r.extrinsic_error_end);
      if (r.switch_time >= 0) jump.push_back(r.max_switch_jump);
      mc << c.name << ',' << i << ',' << (r.converged ? 1 : 0) << ',' << r.final_error << ',' << r.pbvs_error << ','
         << r.switch_time << ',' << r.max_switch_jump << ',' << r.worst_fulcrum << ',' << r.registration_updates
         << ',' << r.extrinsic_error_start << ',' << r.extrinsic_error_end << ',' << r.registration_error_start << ','
         << r.registration_error_end << '\n';
      if (ls.record) writeTrace(traces, i, c.name, r);
      if (i == 0 && std::strcmp(c.name, "switching") == 0) {
        first = r;
        first_target = target;
      }
    }
    char line[320];
    std::snprintf(line, sizeof line, "%-25s %4d/%-4d  %7.3f / %7.3f / %7.3f          %-16s %5.1f -> %5.1f     %.2f\n",
                  c.name, converged, runs, 1e3 * percentile(err, 0.5), 1e3 * percentile(err, 0.95),
                  1e3 * percentile(err, 1.0), jump.empty() ? "-" : std::to_string(percentile(jump, 1.0)).c_str(),
                  1e3 * percentile(reg_start, 0.95), 1e3 * percentile(reg_end, 0.95),
                  percentile(ext_end, 0.95) * 180 / std::numbers::pi);
    report += line;
    std::printf("%s", line);
  }
  if (pierce(scene, first, first_target, out_dir, report) != 0) ++failures;
  std::ofstream(out_dir + "/report.txt") << report;
  std::printf("%s", report.c_str());
  std::printf("wrote %s/{report.txt,montecarlo.csv,traces.csv,piercing.csv}\n", out_dir.c_str());
  return failures == 0 ? 0 : 1;
}
