// fulcrum-plan: validates a task definition, plans it (minimum makespan and first feasible), prints
// the schedule, the per-track order and the synchronisation points, or the minimal conflict.
// Writes schedule.csv for scripts/plot_task.py.
//
//   fulcrum-plan [TASK.json] [--out DIR]     (default: examples/knot_tying/knot_tying.task.json)
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <fulcrum/task.hpp>

int main(int argc, char** argv) {
  using namespace fulcrum::task;  // NOLINT(google-build-using-namespace): example
  std::string path = FULCRUM_SOURCE_DIR "/examples/knot_tying/knot_tying.task.json", out = "out/task";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::printf("usage: fulcrum-plan [TASK.json] [--out DIR]\n");
      return 0;
    }
    if (a == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else {
      path = a;
    }
  }
  Task task;
  try {
    task = loadTask(path);
  } catch (const fulcrum::InvalidInput& e) {
    std::fprintf(stderr, "fulcrum-plan: %s\n", e.what());
    return 2;
  }
  std::printf("task '%s': %zu tasklets, %zu relations (%zu with same-track exclusions)\n", task.name.c_str(),
              task.tasklets.size(), task.relations.size(), task.allRelations().size());
  const std::vector<Violation> issues = task.validate();
  for (const Violation& v : issues) std::printf("  invalid: %s\n", v.what.c_str());
  const PlanResult best = plan(task);
  if (!best.consistent) {
    std::printf("inconsistent; minimal conflict:\n");
    for (const std::string& r : best.conflict.described) std::printf("  %s\n", r.c_str());
    for (const std::string& b : best.conflict.bounds) std::printf("  duration bounds of %s\n", b.c_str());
    return 1;
  }
  const PlanResult first = planFirstFeasible(task);
  std::printf("minimum makespan %.3f s (%lld nodes); first feasible %.3f s (%lld nodes)\n", best.makespan, best.nodes,
              first.makespan, first.nodes);
  std::printf("  %-16s %-7s %-6s %8s %8s %8s\n", "tasklet", "track", "kind", "start", "end", "slack");
  for (std::size_t i = 0; i < task.tasklets.size(); ++i) {
    const Tasklet& t = task.tasklets[i];
    const Slot& s = best.slots[i];
    std::printf("  %-16s %-7s %-6s %8.3f %8.3f %8.3f\n", t.name.c_str(), t.track.c_str(), toString(t.kind), s.start,
                s.end, s.slack());
  }
  const ExecutionOrder eo = executionOrder(task, best);
  for (std::size_t k = 0; k < eo.tracks.size(); ++k) {
    std::printf("  track %-7s:", eo.tracks[k].c_str());
    for (const std::string& n : eo.sequences[k]) std::printf(" %s", n.c_str());
    std::printf("\n");
  }
  for (const SyncPoint& sp : eo.sync_points) {
    std::printf("  sync at %.3f s:", sp.time);
    for (const std::string& n : sp.tasklets) std::printf(" %s", n.c_str());
    std::printf("\n");
  }
  std::filesystem::create_directories(out);
  std::ofstream csv(out + "/schedule.csv");
  csv << "tasklet,track,kind,start,end,latest_start\n";
  for (std::size_t i = 0; i < task.tasklets.size(); ++i) {
    const Tasklet& t = task.tasklets[i];
    const Slot& s = best.slots[i];
    csv << t.name << ',' << t.track << ',' << toString(t.kind) << ',' << s.start << ',' << s.end << ','
        << s.latest_start << '\n';
  }
  std::ofstream sync(out + "/sync_points.csv");
  sync << "time\n";
  for (const SyncPoint& sp : eo.sync_points) sync << sp.time << '\n';
  std::printf("schedule written to %s/schedule.csv (plot: /usr/bin/python3 scripts/plot_task.py %s)\n", out.c_str(),
              out.c_str());
  return issues.empty() ? 0 : 1;
}
