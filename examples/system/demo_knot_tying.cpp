// fulcrum-demo part (b): knot tying learned from a demonstration, executed on three arms.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <fulcrum/skill.hpp>
#include <fulcrum/task.hpp>

#include "demo_parts.hpp"
#include "patient_side.hpp"

namespace fulcrum::examples::system {

// ------------------------------------------------------------------------------------------------
// (b) Knot tying: learned, instantiated, executed on three arms.

bool partB(const Options& o, std::string& report) {
  const task::Task task = task::loadTask(FULCRUM_SOURCE_DIR "/examples/knot_tying/demonstration3.task.json");
  skill::SyntheticOptions so;
  so.rate = o.quick ? 30.0 : 100.0;
  so.noise = 0.2e-3;
  so.seed = o.seed;
  so.right_last = skill::SyntheticOptions::RightLast::kFollow;
  so.assist = true;
  so.follow_rotation = Eigen::AngleAxisd(0.5, Vector3d(0.2, 0.3, 1.0).normalized()).toRotationMatrix();
  const skill::SyntheticDemonstration demo = skill::makeSyntheticDemonstration(so);
  skill::Environment demo_env;
  demo_env.objects["site"] = Eigen::Isometry3d::Identity();
  const skill::LearnResult learnt = skill::learn(task, demo.demo, demo_env);
  if (!learnt.ok) {
    report += "(b) knot tying: the demonstration was rejected: " + learnt.reason + "\n";
    return false;
  }
  skill::saveKnowledgeBase(learnt.knowledge, o.out + "/b_knowledge.json");
  const skill::KnowledgeBase kb = skill::loadKnowledgeBase(o.out + "/b_knowledge.json");
  skill::Environment patient;
  Eigen::Isometry3d site = Eigen::Isometry3d::Identity();
  site.linear() = Eigen::AngleAxisd(0.2, Vector3d::UnitZ()).toRotationMatrix();
  site.translation() << 0.005, 0.02, -0.165;
  patient.objects["site"] = site;
  const kinematics::SystemConfig cfg = kinematics::SystemConfig::paperDefault();
  skill::TrocarFeasibility trocars(cfg);
  skill::InstantiationOptions io;
  io.feasibility = std::ref(trocars);
  const skill::Instantiation inst = skill::instantiate(kb, patient, io);
  if (!inst.feasible) {
    report += "(b) knot tying: the instantiation is not trocar-feasible\n";
    return false;
  }
  std::printf("  part b: executing %zu arms × %zu samples through MXT ...\n", inst.arms.size(),
              inst.time.size());
  std::fflush(stdout);
  std::ofstream csv(o.out + "/b_knot_tying.csv");
  csv << "arm,t,plan_x,plan_y,plan_z,x,y,z\n";
  char line[400];
  std::snprintf(line, sizeof line,
                "(b) knot tying: demonstration (%.0f Hz, 3 arms) segmented into %zu primitives, knowledge "
                "base saved and "
                "loaded, instantiated at a site moved %.0f mm and turned 0.2 rad; makespan %.2f s\n",
                so.rate, learnt.segmentation.segments.size(), 1e3 * site.translation().norm(),
                inst.schedule.makespan);
  std::string lines = line;
  bool ok = true;
  const Clock::time_point t0 = Clock::now();
  for (const skill::ArmTrajectory& a : inst.arms) {
    const kinematics::Arm<double> arm = cfg.makeArm(armIndex(cfg, a.track));
    kinematics::ArmJoints<double> q;
    if (arm.solve(a.pose[0], a.jaw[0], defaultSeed(), q) != Status::kOk) return false;
    PatientSideArm hw(q);
    kinematics::ArmJoints<double> seed = q;
    double worst = 0, worst_fulcrum = 0;
    for (std::size_t k = 0; k < inst.time.size(); ++k) {
      kinematics::ArmJoints<double> cmd;
      if (arm.solve(a.pose[k], a.jaw[k], seed, cmd) != Status::kOk) return false;
      seed = cmd;
      if (hw.track(cmd) != Status::kOk) return false;
      core::Isometry3d T = core::Isometry3d::Identity();
      (void)arm.forward(cmd, T);
      const double e = (T.translation() - a.pose[k].translation()).norm();
      worst = std::max(worst, e);
      double fe = 0;
      (void)arm.fulcrumError(cmd, fe);
      worst_fulcrum = std::max(worst_fulcrum, fe);
      if (k % 10 == 0) {
        const Vector3d p = a.pose[k].translation(), x = T.translation();
        csv << a.track << ',' << inst.time[k] << ',' << p.x() << ',' << p.y() << ',' << p.z() << ',' << x.x()
            << ',' << x.y() << ',' << x.z() << '\n';
      }
    }
    hw.finish();
    const examples::system::ArmRunStats& st = hw.stats();
    std::snprintf(
        line, sizeof line,
        "    arm %-6s %ld MXT cycles, %ld refused, %ld missed, %ld speed-limited; executed tip within %.2f "
        "mm of the plan "
        "(one MXT cycle of lag included), fulcrum error ≤ %.1e m, wrist servo lag ≤ %.1f mrad (jaw %.0f mrad "
        "at its toggles)\n",
        a.track.c_str(), st.mxt_cycles, st.refused, st.missed, st.limited, 1e3 * worst, worst_fulcrum,
        1e3 * st.worst_wrist_lag, 1e3 * st.worst_jaw_lag);
    lines += line;
    ok = ok && st.refused == 0 && worst < 5e-3 && worst_fulcrum < 1e-4;
  }
  std::snprintf(line, sizeof line, "    (%.1f s of wall time for the three arms, unpaced)\n",
                secondsSince(t0));
  report += lines + line;
  return ok;
}

}  // namespace fulcrum::examples::system
