// fulcrum-knot-tying: learning by demonstration end to end ([Paper] §3.1.1). A (synthetic) demonstration
// of three arms — left and right: reach, wind the thread (2D), press (force), loop (the right arm
// synchronized with the left); assist: reach the thread end, tension it (force), hand it over, retract
// — is segmented by the automaton of examples/knot_tying/demonstration3.task.json, reduced to
// primitives, saved as a knowledge base, loaded again and instantiated in a shifted and rotated
// patient with an obstacle on one planar path; the schedule, the 1 kHz trajectories and their trocar
// feasibility on the four-arm gantry are reported. Writes CSV and, through scripts/plot_skill.py
// (Debian's /usr/bin/python3 with matplotlib), the paper's Fig. 4 and 5 style figures.
//
//   fulcrum-knot-tying [--out DIR] [--rate HZ] [--noise MM] [--seed N] [--task FILE] [--no-figures]
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include <fulcrum/io.hpp>
#include <fulcrum/kinematics.hpp>
#include <fulcrum/skill.hpp>
#include <fulcrum/sim/synthetic.hpp>
#include <fulcrum/task.hpp>

namespace fs = fulcrum::skill;
namespace fsim = fulcrum::sim;

int main(int argc, char** argv) {
  bool figures = true;
  std::string out = "out/knot_tying",
              task_path = FULCRUM_SOURCE_DIR "/examples/knot_tying/demonstration3.task.json";
  fsim::SyntheticOptions o;
  o.rate = 100.0;
  o.noise = 0.2e-3;
  o.right_last = fsim::SyntheticOptions::RightLast::kFollow;
  o.assist = true;
  o.follow_rotation = Eigen::AngleAxisd(0.5, Eigen::Vector3d(0.2, 0.3, 1.0).normalized()).toRotationMatrix();
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool v = i + 1 < argc;
    if (a == "--help" || a == "-h") {
      std::printf(
          "usage: fulcrum-knot-tying [--out DIR] [--rate HZ] [--noise MM] [--seed N] [--task FILE] "
          "[--no-figures]\n");
      return 0;
    } else if (a == "--no-figures") {
      figures = false;
    } else if (a == "--out" && v) {
      out = argv[++i];
    } else if (a == "--rate" && v) {
      o.rate = std::atof(argv[++i]);
    } else if (a == "--noise" && v) {
      o.noise = 1e-3 * std::atof(argv[++i]);
    } else if (a == "--seed" && v) {
      o.seed = std::strtoull(argv[++i], nullptr, 10);
    } else if (a == "--task" && v) {
      task_path = argv[++i];
    } else {
      std::fprintf(stderr, "fulcrum-knot-tying: unknown option '%s'\n", a.c_str());
      return 2;
    }
  }
  try {
    std::filesystem::create_directories(out);
    const fulcrum::task::Task task = fulcrum::task::loadTask(task_path);
    // 1. The demonstration, recorded around the origin (the demonstration's "site").
    const fsim::SyntheticDemonstration demo = fsim::makeSyntheticDemonstration(o);
    {
      std::ofstream csv(out + "/demonstration.csv"), jig(out + "/demonstration.jigsaws.txt");
      fulcrum::io::writeDemonstrationCsv(csv, demo.demo);
      fulcrum::io::writeJigsawsKinematics(jig, demo.demo);
    }
    std::printf("demonstration: %zu arms, %.1f s at %.0f Hz, noise %.2f mm, tremor %.2f mm at %.0f Hz\n",
                demo.demo.arms.size(), demo.demo.arms[0].time.back(), o.rate, o.noise * 1e3, o.tremor * 1e3,
                o.tremor_hz);
    // 2. Learn: segmentation by the task's automaton, extraction, knowledge base.
    fs::Environment demo_env;
    demo_env.objects["site"] = Eigen::Isometry3d::Identity();
    const fs::LearnResult learnt = fs::learn(task, demo.demo, demo_env);
    if (!learnt.report.ok()) {
      std::printf("rejected: %s\n", learnt.report.reason.c_str());
      return 1;
    }
    std::printf("segmentation by task '%s': accepted, %zu segments\n", task.name.c_str(),
                learnt.segmentation.segments.size());
    {
      std::ofstream seg(out + "/segments.csv");
      seg << "tasklet,track,kind,start,end\n";
      for (std::size_t i = 0; i < learnt.segmentation.segments.size(); ++i) {
        const fs::Segment& s = learnt.segmentation.segments[i];
        const fs::Primitive& p = learnt.extraction.primitives[i];
        std::printf("  %-16s %-6s %-6s %6.2f – %6.2f s  %s\n", s.tasklet.c_str(), s.track.c_str(),
                    fulcrum::task::toString(s.kind), s.start_time, s.end_time,
                    p.kind == fulcrum::task::TaskletKind::kPlanar
                        ? ("plane RMS " + std::to_string(p.fit_rms * 1e3).substr(0, 5) + " mm").c_str()
                    : p.kind == fulcrum::task::TaskletKind::kSynchronized
                        ? ("similarity RMS " + std::to_string(p.fit_rms * 1e3).substr(0, 5) + " mm").c_str()
                    : p.kind == fulcrum::task::TaskletKind::kForceRestricted
                        ? ("peak force " + std::to_string(p.max_force.norm()).substr(0, 4) + " N").c_str()
                        : "");
        seg << s.tasklet << ',' << s.track << ',' << fulcrum::task::toString(s.kind) << ',' << s.start_time
            << ',' << s.end_time << '\n';
      }
      // The events and the smoothed paths (Fig. 4).
      std::ofstream ev(out + "/events.csv"), sm(out + "/smoothed.csv");
      ev << "track,kind,time,x,y,z\n";
      sm << "track,time,x,y,z,raw_x,raw_y,raw_z,jaw\n";
      const char* kinds[] = {"dwell_start",  "dwell_end", "gripper_close",
                             "gripper_open", "force_on",  "force_off"};
      for (std::size_t k = 0; k < learnt.segmentation.tracks.size(); ++k) {
        const fulcrum::io::ArmTrack& arm = *demo.demo.arm(learnt.segmentation.tracks[k]);
        for (const fs::Event& e : learnt.segmentation.events[k]) {
          const Eigen::Vector3d p = arm.position[e.sample];
          ev << arm.name << ',' << kinds[static_cast<int>(e.kind)] << ',' << e.time << ',' << p.x() << ','
             << p.y() << ',' << p.z() << '\n';
        }
        for (std::size_t i = 0; i < arm.size(); ++i) {
          const Eigen::Vector3d s = learnt.extraction.paths[k].position(arm.time[i]);
          sm << arm.name << ',' << arm.time[i] << ',' << s.x() << ',' << s.y() << ',' << s.z() << ','
             << arm.position[i].x() << ',' << arm.position[i].y() << ',' << arm.position[i].z() << ','
             << arm.jaw[i] << '\n';
        }
      }
    }
    const std::string kb_path = out + "/knowledge.json";
    fs::saveKnowledgeBase(learnt.knowledge, kb_path);
    // 3. A new environment: the patient's site 17 cm below the demonstration's, turned by 0.2 rad,
    // with a 4 mm obstacle on the path of the left arm's winding.
    const fs::KnowledgeBase kb = fs::loadKnowledgeBase(kb_path);
    fs::Environment patient;
    Eigen::Isometry3d site = Eigen::Isometry3d::Identity();
    site.linear() = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    site.translation() << 0.005, 0.02, -0.165;
    patient.objects["site"] = site;
    const fs::Instantiation plain = fs::instantiate(kb, patient);
    const int wind = plain.task.find("left_wind");
    if (wind >= 0) {
      const fulcrum::task::Slot& sl = plain.schedule.slots[static_cast<std::size_t>(wind)];
      const auto mid = static_cast<std::size_t>((0.5 * (sl.start + sl.end - kb.general.hold)) * plain.rate);
      patient.obstacles.push_back({plain.arms[0].pose[mid].translation(), 4e-3});
    }
    fulcrum::skill::TrocarFeasibility trocars(fulcrum::kinematics::SystemConfig::paperDefault());
    fs::InstantiationOptions io;
    io.feasibility = std::ref(trocars);
    const fs::Instantiation inst = fs::instantiate(kb, patient, io);
    std::printf(
        "knowledge base %s: saved, loaded, instantiated in the patient (site moved %.0f mm, turned 0.2 "
        "rad)\n",
        kb_path.c_str(), 1e3 * site.translation().norm());
    std::printf("schedule: makespan %.2f s; %zu samples per arm at %.0f Hz; largest join blended %.2f mm\n",
                inst.schedule.makespan, inst.time.size(), inst.rate, inst.max_join_gap * 1e3);
    for (std::size_t i = 0; i < inst.task.tasklets.size(); ++i) {
      std::printf("  %-16s %-6s %6.2f – %6.2f s\n", inst.task.tasklets[i].name.c_str(),
                  inst.task.tasklets[i].track.c_str(), inst.schedule.slots[i].start,
                  inst.schedule.slots[i].end);
    }
    for (const std::string& n : inst.notes) std::printf("  %s\n", n.c_str());
    if (inst.feasible) {
      std::printf("trocar feasibility (four-arm gantry, paper default): every sample of every arm solved\n");
    } else {
      std::printf("trocar feasibility: first infeasible sample at %.3f s on arm %s (%s)\n",
                  inst.first_infeasible_time, inst.infeasible_arm.c_str(),
                  fulcrum::core::toString(inst.infeasible_status));
    }
    {
      std::ofstream tr(out + "/trajectories.csv"), ob(out + "/obstacles.csv");
      tr << "track,time,x,y,z,jaw,tasklet\n";
      for (const fs::ArmTrajectory& a : inst.arms) {
        for (std::size_t k = 0; k < inst.time.size(); k += 5) {  // every 5 ms is enough for the figure
          const Eigen::Vector3d p = a.pose[k].translation();
          tr << a.track << ',' << inst.time[k] << ',' << p.x() << ',' << p.y() << ',' << p.z() << ','
             << a.jaw[k] << ','
             << (a.tasklet[k] >= 0 ? inst.task.tasklets[static_cast<std::size_t>(a.tasklet[k])].name : "")
             << '\n';
        }
      }
      ob << "x,y,z,radius\n";
      for (const auto& s : patient.obstacles)
        ob << s.centre.x() << ',' << s.centre.y() << ',' << s.centre.z() << ',' << s.radius << '\n';
    }  // closed before the plot script reads them
    std::printf("CSV and knowledge base written to %s\n", out.c_str());
    if (figures) {
      const std::string cmd = "/usr/bin/python3 " FULCRUM_SOURCE_DIR "/scripts/plot_skill.py '" + out + "'";
      std::fflush(stdout);
      if (std::system(cmd.c_str()) != 0)
        std::printf("figures not drawn: '%s' failed (python3-matplotlib missing?)\n", cmd.c_str());
    }
    return inst.feasible ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fulcrum-knot-tying: %s\n", e.what());
    return 2;
  }
}
