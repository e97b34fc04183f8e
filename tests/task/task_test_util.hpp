// Helpers for the task tests: small tasks by hand and random tasks with fixed seeds.
#pragma once

#include <random>
#include <string>

#include "fulcrum/task/task.hpp"

namespace fulcrum::task::test {

inline Tasklet tasklet(const std::string& name, const std::string& track, double dmin, double dmax,
                       TaskletKind kind = TaskletKind::kLinear) {
  Tasklet t;
  t.name = name;
  t.track = track;
  t.min_duration = dmin;
  t.max_duration = dmax;
  t.kind = kind;
  return t;
}

// n tasklets on distinct tracks (no implicit exclusions) with random bounds and random relations.
inline Task randomTask(std::mt19937_64& rng, int n, int precedences, int syncs, int exclusions) {
  std::uniform_real_distribution<double> d(0.5, 3.0), w(0.0, 2.0);
  std::uniform_int_distribution<int> pick(0, n - 1);
  Task t;
  t.name = "random";
  for (int i = 0; i < n; ++i) {
    const double a = d(rng);
    t.tasklets.push_back(tasklet("t" + std::to_string(i), "track" + std::to_string(i), a, a + w(rng)));
  }
  auto add = [&](RelationType type, int count) {
    for (int k = 0; k < count; ++k) {
      int a = pick(rng), b = pick(rng);
      if (a == b) continue;
      if (type == RelationType::kPrecedes && a > b) std::swap(a, b);  // forward edges: mostly consistent
      t.relations.push_back({type, a, b, false});
    }
  };
  add(RelationType::kPrecedes, precedences);
  add(RelationType::kSynchronous, syncs);
  add(RelationType::kExcludes, exclusions);
  return t;
}

}  // namespace fulcrum::task::test
