// fulcrum-demo part (b): knot tying learned from a demonstration, executed on three arms.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <fulcrum/skill.hpp>
#include <fulcrum/task.hpp>
#include <fulcrum/sim/synthetic.hpp>

#include "demo_parts.hpp"
#include "expect_ok.hpp"
#include "patient_side.hpp"

namespace fulcrum::examples::system {

// Executes every arm of an instantiation through its trocar IK, wrist servos and MXT link; writes
// every tenth sample to `csv_path` and a line per arm to `lines`. True when no target was refused
// and every arm tracked its plan within 5 mm with the shaft through its fulcrum.
bool executeOnMxt(const skill::Instantiation& inst, const kinematics::SystemConfig& cfg,
                  const std::string& csv_path, std::string& lines) {
  std::printf("  part b: executing %zu arms × %zu samples through MXT ...\n", inst.arms.size(),
              inst.time.size());
  std::fflush(stdout);
  std::ofstream csv(csv_path);
  csv << "arm,t,plan_x,plan_y,plan_z,x,y,z\n";
  char line[400];
  bool ok = true;
  for (const skill::ArmTrajectory& a : inst.arms) {
    const kinematics::Arm<double> arm = cfg.makeArm(a.track);
    kinematics::ArmJoints<double> q;
    if (arm.solve(a.pose[0], a.jaw[0], cfg.arm(a.track).home, q) != Status::kOk) return false;
    PatientSideArm hw(cfg.arm(a.track).robot, q);
    kinematics::ArmJoints<double> seed = q;
    double worst = 0, worst_fulcrum = 0;
    for (std::size_t k = 0; k < inst.time.size(); ++k) {
      kinematics::ArmJoints<double> cmd;
      if (arm.solve(a.pose[k], a.jaw[k], seed, cmd) != Status::kOk) return false;
      seed = cmd;
      if (hw.track(cmd) != Status::kOk) return false;
      core::Isometry3d T = core::Isometry3d::Identity();
      fulcrum::examples::expectOk(arm.forward(cmd, T), "arm.forward");
      const double e = (T.translation() - a.pose[k].translation()).norm();
      worst = std::max(worst, e);
      double fe = 0;
      fulcrum::examples::expectOk(arm.fulcrumError(cmd, fe), "arm.fulcrumError");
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
  return ok;
}

// The patient's suture site in the gantry's world: moved and turned from the demonstration's.
Eigen::Isometry3d patientSite() {
  Eigen::Isometry3d site = Eigen::Isometry3d::Identity();
  site.linear() = Eigen::AngleAxisd(0.2, Vector3d::UnitZ()).toRotationMatrix();
  site.translation() << 0.005, 0.02, -0.165;
  return site;
}

// ------------------------------------------------------------------------------------------------
// (b, real) Knot tying learned from a real da Vinci recording (JIGSAWS), executed on two arms.

// The similarity x ↦ s R (x − c) that maps a da Vinci recording into the gantry's site frame: c the
// centroid of both tools' positions, R a half turn about x (the recording's camera frame looks along
// +z into the patient, the gantry's world has z up), s = min(1, 40 mm / the 95th-percentile distance
// from c), so that the workspace fits the site; orientations are turned by R.
struct Similarity {
  double s = 1.0;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Vector3d c = Vector3d::Zero();
};

Similarity similarityOf(const io::Demonstration& d) {
  Similarity m;
  std::size_t count = 0;
  for (const io::ArmTrack& a : d.arms)
    for (const Vector3d& p : a.position) m.c += p, ++count;
  m.c /= static_cast<double>(count);
  std::vector<double> r;
  for (const io::ArmTrack& a : d.arms)
    for (const Vector3d& p : a.position) r.push_back((p - m.c).norm());
  std::nth_element(r.begin(), r.begin() + static_cast<std::ptrdiff_t>(r.size() * 95 / 100), r.end());
  m.s = std::min(1.0, 0.04 / r[r.size() * 95 / 100]);
  m.R = Vector3d(1.0, -1.0, -1.0).asDiagonal();
  return m;
}

io::Demonstration mapped(const io::Demonstration& d, const Similarity& m) {
  io::Demonstration out = d;
  const Eigen::Quaterniond qR(m.R);
  for (io::ArmTrack& a : out.arms) {
    for (std::size_t i = 0; i < a.size(); ++i) {
      a.position[i] = m.s * (m.R * (a.position[i] - m.c));
      a.orientation[i] = (qR * a.orientation[i]).normalized();
    }
  }
  return out;
}

// The tasklet of `arm` scheduled at time t.
std::string taskletAt(const skill::Instantiation& inst, const std::string& arm, double t) {
  for (std::size_t i = 0; i < inst.task.tasklets.size(); ++i) {
    const task::Tasklet& x = inst.task.tasklets[i];
    const task::Slot& slot = inst.schedule.slots[i];
    if (x.track == arm && t >= slot.start - 1e-9 && t <= slot.end + 1e-9) return x.name;
  }
  return "(between tasklets)";
}

bool partBReal(const Options& o, std::string& report) {
  if (!std::filesystem::is_directory(o.jigsaws + "/transcriptions")) {
    report += "(b, real) skipped: no JIGSAWS knot tying at " + o.jigsaws + " (--jigsaws DIR)\n";
    return true;
  }
  const std::vector<skill::LabelledTrial> trials = skill::loadJigsawsTrials(o.jigsaws);
  const skill::BoundaryScorer scorer =
      skill::loadBoundaryScorer(FULCRUM_SOURCE_DIR "/data/skill/jigsaws_boundary_scorer.json");
  const kinematics::SystemConfig cfg = kinematics::SystemConfig::paperDefault();
  skill::Environment demo_env, patient;
  demo_env.objects["site"] = Eigen::Isometry3d::Identity();
  patient.objects["site"] = patientSite();
  std::size_t executable = 0;
  std::string failures, chosen_line;
  std::optional<skill::Instantiation> chosen;
  char line[600];
  for (const skill::LabelledTrial& t : trials) {
    const std::vector<skill::GestureBoundary> b = skill::segmentWithScorer(t.demo, scorer);
    const Similarity m = similarityOf(t.demo);
    const skill::LearnResult learnt = skill::learnGestures(mapped(t.demo, m), b, demo_env);
    std::string why;
    if (!learnt.report.ok()) {
      why = learnt.report.reason;
    } else {
      skill::TrocarFeasibility trocars(cfg);
      skill::InstantiationOptions io;
      io.feasibility = std::ref(trocars);
      try {
        skill::Instantiation inst = skill::instantiate(learnt.knowledge, patient, io);
        if (inst.feasible) {
          ++executable;
          if (!chosen && (o.trial.empty() || o.trial == t.name)) {
            std::snprintf(line, sizeof line,
                          "    executing %s: %zu boundaries → %zu gestures per arm, similarity s = %.3f, R = "
                          "half turn about x, c = (%.1f, %.1f, %.1f) mm → site; makespan %.1f s\n",
                          t.name.c_str(), b.size(), learnt.knowledge.task.tasklets.size() / 2, m.s,
                          1e3 * m.c.x(), 1e3 * m.c.y(), 1e3 * m.c.z(), inst.schedule.makespan);
            chosen_line = line;
            chosen = std::move(inst);
          }
        } else {
          std::snprintf(line, sizeof line, "trocar IK on arm %s at %.2f s (tasklet %s): %s",
                        inst.infeasible_arm.c_str(), inst.first_infeasible_time,
                        taskletAt(inst, inst.infeasible_arm, inst.first_infeasible_time).c_str(),
                        toString(inst.infeasible_status));
          why = line;
        }
      } catch (const InvalidInput& e) {
        why = e.what();
      }
    }
    if (!why.empty()) failures += "      " + t.name + ": " + why + "\n";
  }
  std::snprintf(
      line, sizeof line,
      "(b, real) knot tying from real da Vinci recordings (JIGSAWS, %zu trials of %s): segmented by "
      "the shipped boundary scorer, one linear primitive per gesture and arm, mapped by a similarity "
      "into the site, instantiated through the trocars: %zu of %zu yield an executable plan\n",
      trials.size(), o.jigsaws.c_str(), executable, trials.size());
  report += line;
  if (!failures.empty()) report += "    first failures:\n" + failures;
  if (!chosen) {
    report += "    no executable trial" + (o.trial.empty() ? std::string() : " named " + o.trial) + "\n";
    return false;
  }
  std::string lines = chosen_line;
  const Clock::time_point t0 = Clock::now();
  const bool ok = executeOnMxt(*chosen, cfg, o.out + "/b_real_knot_tying.csv", lines);
  std::snprintf(line, sizeof line, "    (%.1f s of wall time for the two arms, unpaced)\n", secondsSince(t0));
  report += lines + line;
  return ok;
}

// ------------------------------------------------------------------------------------------------
// (b) Knot tying: learned, instantiated, executed on three arms.

bool partB(const Options& o, std::string& report) {
  const task::Task task = task::loadTask(FULCRUM_SOURCE_DIR "/examples/knot_tying/demonstration3.task.json");
  sim::SyntheticOptions so;
  so.rate = o.quick ? 30.0 : 100.0;
  so.noise = 0.2e-3;
  so.seed = o.seed;
  so.right_last = sim::SyntheticOptions::RightLast::kFollow;
  so.assist = true;
  so.follow_rotation = Eigen::AngleAxisd(0.5, Vector3d(0.2, 0.3, 1.0).normalized()).toRotationMatrix();
  const sim::SyntheticDemonstration demo = sim::makeSyntheticDemonstration(so);
  skill::Environment demo_env;
  demo_env.objects["site"] = Eigen::Isometry3d::Identity();
  const skill::LearnResult learnt = skill::learn(task, demo.demo, demo_env);
  if (!learnt.report.ok()) {
    report += "(b) knot tying: the demonstration was rejected: " + learnt.report.reason + "\n";
    return false;
  }
  skill::saveKnowledgeBase(learnt.knowledge, o.out + "/b_knowledge.json");
  const skill::KnowledgeBase kb = skill::loadKnowledgeBase(o.out + "/b_knowledge.json");
  const Eigen::Isometry3d site = patientSite();
  skill::Environment patient;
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
  char line[400];
  std::snprintf(line, sizeof line,
                "(b) knot tying: demonstration (%.0f Hz, 3 arms) segmented into %zu primitives, knowledge "
                "base saved and "
                "loaded, instantiated at a site moved %.0f mm and turned 0.2 rad; makespan %.2f s\n",
                so.rate, learnt.segmentation.segments.size(), 1e3 * site.translation().norm(),
                inst.schedule.makespan);
  std::string lines = line;
  const Clock::time_point t0 = Clock::now();
  const bool ok = executeOnMxt(inst, cfg, o.out + "/b_knot_tying.csv", lines);
  std::snprintf(line, sizeof line, "    (%.1f s of wall time for the three arms, unpaced)\n",
                secondsSince(t0));
  report += lines + line;
  return partBReal(o, report) && ok;
}

}  // namespace fulcrum::examples::system
