// fulcrum-gantry: the paper's four-arm system driven through its trocars at 1 kHz.
//
// Loads the gantry (the built-in default layout, or --config FILE), then for every instrument arm
// follows a 4 s tip path inside the body — a circle swept by pivoting about the fulcrum, an insertion
// change, wrist pitch/yaw and a roll — solving trocar-constrained IK each 1 ms cycle from the previous
// solution. Reports per arm: cycles solved, worst fulcrum error, worst joint step per cycle, branch
// changes, solve time. Writes CSV files (skeleton at the start pose, tip paths, joint trajectories)
// into the output folder for scripts/plot_kinematics.py.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include <fulcrum/core/version.hpp>
#include <fulcrum/io/system_config_file.hpp>
#include <fulcrum/kinematics.hpp>

#include "expect_ok.hpp"

namespace {

using fulcrum::Status;
using namespace fulcrum::kinematics;  // NOLINT(google-build-using-namespace): example
using Iso = fulcrum::core::Isometry3<double>;

void usage() {
  std::printf(
      "usage: fulcrum-gantry [--config FILE] [--out DIR] [--seconds S]\n"
      "  --config FILE  gantry layout (JSON, see docs/kinematics.md); default: the built-in layout\n"
      "  --out DIR      folder for the CSV output (default: out/gantry)\n"
      "  --seconds S    length of each arm's path (default 4)\n");
}

// The tip pose at time t of the demo path through the arm's port.
Iso tipAt(const Arm<double>& arm, const Eigen::Vector3d& dir0, double t, double T) {
  const Eigen::Vector3d ex = dir0.unitOrthogonal(), ey = dir0.cross(ex);
  const double a = 2 * std::numbers::pi * t / T;
  const double ease = 0.5 - 0.5 * std::cos(std::numbers::pi * t / T);  // starts and ends at rest
  const Eigen::Vector3d z = (dir0 + 0.18 * std::sin(std::numbers::pi * t / T) * (std::cos(a) * ex + std::sin(a) * ey)).normalized();
  const Eigen::Vector3d x = (ex - ex.dot(z) * z).normalized();
  Iso T_mount = Iso::Identity();
  T_mount.linear() << x, z.cross(x), z;
  const double depth = 0.07 + 0.03 * ease;
  T_mount.translation() = arm.trocar().p_world_fulcrum - (arm.instrument().shaft_length - depth) * z;
  InstrumentFrames<double> f;
  const InstrumentJoints<double> qi(0.8 * ease, 0.4 * std::sin(2 * a), 0.4 * std::cos(a) - 0.4, 0.2);
  fulcrum::examples::expectOk(forward(arm.instrument(), qi, f), "forward");
  return T_mount * f.T_mount_tip;
}

}  // namespace

int main(int argc, char** argv) {
  std::string config_path, out_dir = "out/gantry";
  double seconds = 4.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      usage();
      return 0;
    } else if (a == "--config" && i + 1 < argc) {
      config_path = argv[++i];
    } else if (a == "--out" && i + 1 < argc) {
      out_dir = argv[++i];
    } else if (a == "--seconds" && i + 1 < argc) {
      seconds = std::atof(argv[++i]);
    } else {
      usage();
      return 2;
    }
  }
  SystemConfig config;
  try {
    config = config_path.empty() ? SystemConfig::paperDefault() : fulcrum::io::loadSystemConfig(config_path);
  } catch (const fulcrum::InvalidInput& e) {
    std::fprintf(stderr, "fulcrum-gantry: %s\n", e.what());
    return 2;
  }
  std::filesystem::create_directories(out_dir);
  std::ofstream skel(out_dir + "/skeleton.csv"), path(out_dir + "/tip_paths.csv"), joints(out_dir + "/joints.csv");
  skel << "arm,point,x,y,z\n";
  path << "arm,t,x,y,z,fulcrum_error\n";
  joints << "arm,t,q1,q2,q3,q4,q5,q6,roll,pitch,yaw\n";

  std::printf("fulcrum %s gantry: %zu arms, endoscope on '%s'; %.1f s per arm at 1 kHz\n", fulcrum::versionString(),
              config.arms.size(), config.arms[config.endoscopeIndex()].name.c_str(), seconds);
  bool all_ok = true;
  for (std::size_t i = 0; i < config.arms.size(); ++i) {
    const ArmConfig& ac = config.arms[i];
    const Arm<double> arm = config.makeArm(i);
    const Eigen::Vector3d dir0 = ac.port_axis;
    ArmJoints<double> q = ac.home;
    const int cycles = static_cast<int>(seconds * 1000);
    const bool moving = ac.tool == ToolKind::kInstrument;
    int solved = 0, branch0 = -1, branch_changes = 0;
    double worst_fulcrum = 0, worst_step = 0;
    std::vector<double> times;
    times.reserve(static_cast<std::size_t>(cycles) + 1);
    for (int k = 0; k <= cycles; ++k) {
      const double t = k * 1e-3;
      Iso target;
      if (moving) {
        target = tipAt(arm, dir0, t, seconds);
      } else if (arm.trocar().straightTip(arm.trocar().p_world_fulcrum + 0.06 * dir0, target) != Status::kOk) {
        // the endoscope holds its view: a rigid shaft looking along the port axis
        target = Iso::Identity();  // unreachable: the solve below reports it
      }
      ArmJoints<double> next;
      ArmSolveInfo<double> info;
      const auto t0 = std::chrono::steady_clock::now();
      const Status s = arm.solve(target, moving ? 0.2 : 0.0, q, next, &info);
      const auto t1 = std::chrono::steady_clock::now();
      times.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      if (s != Status::kOk) {
        std::printf("  %-9s t=%.3f s: %s\n", ac.name.c_str(), t, fulcrum::core::toString(s));
        all_ok = false;
        break;
      }
      if (k == 0) {
        branch0 = info.branch;
      } else {
        worst_step = std::max(worst_step, (next.robot - q.robot).cwiseAbs().maxCoeff());
        branch_changes += info.branch != branch0 ? 1 : 0;
      }
      q = next;
      ++solved;
      double fe = 0;
      fulcrum::examples::expectOk(arm.fulcrumError(q, fe), "arm.fulcrumError");
      worst_fulcrum = std::max(worst_fulcrum, fe);
      if (k % 10 == 0) {
        Iso T;
        fulcrum::examples::expectOk(arm.forward(q, T), "arm.forward");
        path << ac.name << ',' << t << ',' << T.translation().x() << ',' << T.translation().y() << ','
             << T.translation().z() << ',' << fe << '\n';
        joints << ac.name << ',' << t;
        for (int j = 0; j < 6; ++j) joints << ',' << q.robot(j);
        for (int j = 0; j < 3; ++j) joints << ',' << q.instrument(j);
        joints << '\n';
      }
      if (k == 0) {  // the skeleton at the start pose: robot links, then the instrument
        std::array<Eigen::Vector3d, 5> pts;
        fulcrum::examples::expectOk(skeleton(arm.robot(), q.robot, pts), "skeleton");
        const char* names[] = {"base", "shoulder", "elbow", "wrist", "flange"};
        for (int p = 0; p < 5; ++p) {
          const Eigen::Vector3d w = arm.baseInWorld() * pts[p];
          skel << ac.name << ',' << names[p] << ',' << w.x() << ',' << w.y() << ',' << w.z() << '\n';
        }
        Iso T_mount, T_tip;
        fulcrum::examples::expectOk(arm.mountPose(q, T_mount), "arm.mountPose");
        fulcrum::examples::expectOk(arm.forward(q, T_tip), "arm.forward");
        InstrumentFrames<double> f;
        fulcrum::examples::expectOk(forward(arm.instrument(), q.instrument, f), "forward");
        const Eigen::Vector3d pitch = T_mount * f.p_pitch, tip = T_tip.translation();
        const Eigen::Vector3d fulcrum = arm.trocar().p_world_fulcrum;
        skel << ac.name << ",pitch," << pitch.x() << ',' << pitch.y() << ',' << pitch.z() << '\n';
        skel << ac.name << ",tip," << tip.x() << ',' << tip.y() << ',' << tip.z() << '\n';
        skel << ac.name << ",fulcrum," << fulcrum.x() << ',' << fulcrum.y() << ',' << fulcrum.z() << '\n';
      }
    }
    std::sort(times.begin(), times.end());
    std::printf("  %-9s %-10s %5d/%d cycles  fulcrum error <= %.1e m  joint step <= %.2e rad/ms  branch changes %d"
                "  solve p50 %.2f us, p99 %.2f us\n",
                ac.name.c_str(), moving ? "instrument" : "endoscope", solved, cycles + 1, worst_fulcrum, worst_step,
                branch_changes, times[times.size() / 2], times[times.size() * 99 / 100]);
    all_ok = all_ok && worst_fulcrum < 1e-12 && branch_changes == 0;
  }
  std::printf("CSV written to %s (plot: /usr/bin/python3 scripts/plot_kinematics.py %s)\n", out_dir.c_str(),
              out_dir.c_str());
  std::printf("%s\n", all_ok ? "all arms stayed on their trocars" : "CHECK FAILED");
  return all_ok ? 0 : 1;
}
