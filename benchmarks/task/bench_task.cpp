// task: knot-tying consistency + optimal plan, one minimal contradiction, Floyd–Warshall on 201 time
// points, one incremental update.
#include <random>

#include <benchmark/benchmark.h>

#include "bench_support.hpp"
#include "fulcrum/task.hpp"

namespace {

using namespace fulcrum::task;  // NOLINT(google-build-using-namespace): benchmark TU only

void BM_KnotTyingPlanOptimal(benchmark::State& state) {
  const Task t = loadTask(FULCRUM_SOURCE_DIR "/examples/knot_tying/knot_tying.task.json");
  for (auto _ : state) {
    PlanResult r = plan(t);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_KnotTyingPlanOptimal);

void BM_KnotTyingPlanFirstFeasible(benchmark::State& state) {
  const Task t = loadTask(FULCRUM_SOURCE_DIR "/examples/knot_tying/knot_tying.task.json");
  for (auto _ : state) {
    PlanResult r = planFirstFeasible(t);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_KnotTyingPlanFirstFeasible);

// a < b < c < a: detect and explain.
void BM_MinimalContradiction(benchmark::State& state) {
  Task t;
  for (const char* n : {"a", "b", "c"}) {
    Tasklet k;
    k.name = n;
    k.track = n;
    k.min_duration = 1;
    k.max_duration = 2;
    t.tasklets.push_back(k);
  }
  t.relate("a", RelationType::kPrecedes, "b");
  t.relate("b", RelationType::kPrecedes, "c");
  t.relate("c", RelationType::kPrecedes, "a");
  for (auto _ : state) {
    PlanResult r = plan(t);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_MinimalContradiction);

TemporalNetwork randomNetwork(int points, int constraints, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> pick(0, points - 1);
  std::uniform_real_distribution<double> w(0.0, 10.0);
  TemporalNetwork net(points);
  for (int k = 0; k < constraints; ++k) net.add(pick(rng), pick(rng), w(rng));
  return net;
}

void BM_FloydWarshall201(benchmark::State& state) {
  TemporalNetwork net = randomNetwork(201, 800, 1);
  for (auto _ : state) benchmark::DoNotOptimize(net.solve());
}
BENCHMARK(BM_FloydWarshall201);

void BM_IncrementalUpdate201(benchmark::State& state) {
  TemporalNetwork net = randomNetwork(201, 800, 2);
  (void)net.solve();
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<int> pick(0, 200);
  for (auto _ : state) {
    state.PauseTiming();
    TemporalNetwork copy = net;
    const int a = pick(rng), b = pick(rng);
    state.ResumeTiming();
    benchmark::DoNotOptimize(copy.addIncremental(a, b, 0.5 * copy.distance(a, b)));
  }
}
BENCHMARK(BM_IncrementalUpdate201);

}  // namespace

BENCHMARK_MAIN();
