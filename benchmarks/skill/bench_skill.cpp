// skill: dwell detection per sample on the synthetic knot-tying demonstration (issue 6: ≤ 30 ns per
// sample), at JIGSAWS' 30 Hz and at 1 kHz (with the default 30 ms smoothing), all events; the
// breakpoint-preserving smoothing; the full segmentation (events, smoothing, the task automaton and
// extraction of every primitive; issue 6: ≤ 1 µs per sample); instantiation; gesture boundaries.
#include <cmath>
#include <fstream>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench_support.hpp"
#include "fulcrum/skill.hpp"
#include "fulcrum/task/task_file.hpp"
#include "fulcrum/sim/synthetic.hpp"

namespace {

using namespace fulcrum::skill;  // NOLINT(google-build-using-namespace): benchmark TU only
using namespace fulcrum::sim;  // NOLINT(google-build-using-namespace): benchmark TU only

void BM_DetectDwells(benchmark::State& state) {
  SyntheticOptions o;
  o.rate = static_cast<double>(state.range(0));
  o.noise = 0.1e-3;
  const SyntheticDemonstration g = makeSyntheticDemonstration(o);
  const fulcrum::io::ArmTrack& arm = g.demo.arms[1];
  for (auto _ : state) benchmark::DoNotOptimize(detectDwells(arm.time, arm.position));
  state.counters["ns/sample"] =
      benchmark::Counter(static_cast<double>(arm.size()) * 1e-9,
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_DetectDwells)->Arg(30)->Arg(100)->Arg(1000);

void BM_DetectDwellsRaw(benchmark::State& state) {
  SyntheticOptions o;
  o.rate = static_cast<double>(state.range(0));
  const SyntheticDemonstration g = makeSyntheticDemonstration(o);
  const fulcrum::io::ArmTrack& arm = g.demo.arms[1];
  const DwellOptions raw{1.5e-3, 0.2, 0.0};
  for (auto _ : state) benchmark::DoNotOptimize(detectDwells(arm.time, arm.position, raw));
  state.counters["ns/sample"] =
      benchmark::Counter(static_cast<double>(arm.size()) * 1e-9,
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_DetectDwellsRaw)->Arg(30)->Arg(1000);

// The hard case for the dwell search: a random walk (σ 0.06 mm per millisecond) whose windows sit near
// the radius, so holds start, fail and resume at random; 20 s at the given rate.
void BM_DetectDwellsWalk(benchmark::State& state) {
  const double rate = static_cast<double>(state.range(0));
  std::mt19937 rng(7);
  std::normal_distribution<double> walk(0.0, 0.06e-3 * std::sqrt(1000.0 / rate));
  std::vector<double> t{0.0};
  std::vector<Eigen::Vector3d> p{Eigen::Vector3d::Zero()};
  for (int i = 1; i < static_cast<int>(20.0 * rate); ++i) {
    t.push_back(static_cast<double>(i) / rate);
    p.push_back(p.back() + Eigen::Vector3d(walk(rng), walk(rng), walk(rng)));
  }
  const DwellOptions raw{1.5e-3, 0.2, 0.0};
  for (auto _ : state) benchmark::DoNotOptimize(detectDwells(t, p, raw));
  state.counters["ns/sample"] =
      benchmark::Counter(static_cast<double>(t.size()) * 1e-9,
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_DetectDwellsWalk)->Arg(30)->Arg(1000);

void BM_DetectEvents(benchmark::State& state) {
  SyntheticOptions o;
  o.rate = 30.0;
  const SyntheticDemonstration g = makeSyntheticDemonstration(o);
  const fulcrum::io::ArmTrack& arm = g.demo.arms[1];
  for (auto _ : state) benchmark::DoNotOptimize(detectEvents(arm));
  state.counters["ns/sample"] =
      benchmark::Counter(static_cast<double>(arm.size()) * 1e-9,
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_DetectEvents);

fulcrum::task::Task demoTask() {
  return fulcrum::task::loadTask(FULCRUM_SOURCE_DIR "/examples/knot_tying/demonstration.task.json");
}

SyntheticOptions followOptions(double rate) {
  SyntheticOptions o;
  o.rate = rate;
  o.noise = 0.1e-3;
  o.right_last = SyntheticOptions::RightLast::kFollow;
  o.follow_rotation = Eigen::AngleAxisd(0.5, Eigen::Vector3d(0.2, 0.3, 1.0).normalized()).toRotationMatrix();
  return o;
}

void perSample(benchmark::State& state, std::size_t samples) {
  state.counters["ns/sample"] =
      benchmark::Counter(static_cast<double>(samples) * 1e-9,
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_Smoothing(benchmark::State& state) {
  const SyntheticDemonstration g =
      makeSyntheticDemonstration(followOptions(static_cast<double>(state.range(0))));
  const fulcrum::io::ArmTrack& arm = g.demo.arms[1];
  const std::vector<Breakpoint> b = breakpointsOf(detectEvents(arm));
  for (auto _ : state) benchmark::DoNotOptimize(smoothWithBreakpoints(arm.time, arm.position, b));
  perSample(state, arm.size());
}
BENCHMARK(BM_Smoothing)->Arg(30)->Arg(100)->Arg(1000);

// Events + automaton + smoothing + extraction of both arms, per sample of both arms.
void BM_FullSegmentation(benchmark::State& state) {
  const SyntheticDemonstration g =
      makeSyntheticDemonstration(followOptions(static_cast<double>(state.range(0))));
  const fulcrum::task::Task task = demoTask();
  const TaskAutomaton fsm(task);
  for (auto _ : state) {
    const SegmentationResult r = fsm.run(g.demo);
    benchmark::DoNotOptimize(extractPrimitives(g.demo, r, task));
  }
  perSample(state, 2 * g.demo.arms[0].size());
}
BENCHMARK(BM_FullSegmentation)->Arg(30)->Arg(100)->Arg(1000);

// Knowledge base → 1 kHz trajectories of both arms (scheduling included), per output sample.
void BM_Instantiate(benchmark::State& state) {
  Environment env;
  env.objects["site"] = Eigen::Isometry3d::Identity();
  const LearnResult l = learn(demoTask(), makeSyntheticDemonstration(followOptions(100.0)).demo, env);
  std::size_t samples = 0;
  for (auto _ : state) {
    const Instantiation i = instantiate(l.knowledge, env);
    samples = i.time.size() * i.arms.size();
    benchmark::DoNotOptimize(i.arms.data());
  }
  perSample(state, samples);
}
BENCHMARK(BM_Instantiate);

void BM_SegmentGestures(benchmark::State& state) {
  SyntheticOptions o;
  o.rate = 30.0;
  o.noise = 0.3e-3;
  const SyntheticDemonstration g = makeSyntheticDemonstration(o);
  for (auto _ : state) benchmark::DoNotOptimize(segmentGestures(g.demo));
  perSample(state, 2 * g.demo.arms[0].size());
}
BENCHMARK(BM_SegmentGestures);

// The learned boundary scorer on a real recording (JIGSAWS Knot_Tying_B001, 1735 frames at 30 Hz,
// both slave arms) with the shipped parameter file; per frame. Issue 19: ≤ 1 µs per sample.
const fulcrum::io::Demonstration* jigsawsB001() {
  static const std::optional<fulcrum::io::Demonstration> demo =
      []() -> std::optional<fulcrum::io::Demonstration> {
    std::ifstream in(std::string(FULCRUM_SOURCE_DIR) +
                     "/../shared/data/jigsaws/Knot_Tying/kinematics/AllGestures/Knot_Tying_B001.txt");
    if (!in) return std::nullopt;
    return fulcrum::io::readJigsawsKinematics(in, "B001").slaves();
  }();
  return demo ? &*demo : nullptr;
}

void BM_BoundaryScorerJigsaws(benchmark::State& state) {
  const fulcrum::io::Demonstration* demo = jigsawsB001();
  if (demo == nullptr) {
    state.SkipWithError("JIGSAWS knot tying not found beside the checkout (../shared/data/jigsaws)");
    return;
  }
  const BoundaryScorer s =
      loadBoundaryScorer(std::string(FULCRUM_SOURCE_DIR) + "/data/skill/jigsaws_boundary_scorer.json");
  for (auto _ : state) benchmark::DoNotOptimize(segmentWithScorer(*demo, s));
  perSample(state, demo->arms[0].size());
}
BENCHMARK(BM_BoundaryScorerJigsaws);

void BM_BoundaryFeaturesJigsaws(benchmark::State& state) {
  const fulcrum::io::Demonstration* demo = jigsawsB001();
  if (demo == nullptr) {
    state.SkipWithError("JIGSAWS knot tying not found beside the checkout (../shared/data/jigsaws)");
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(boundaryFeatures(*demo));
  perSample(state, demo->arms[0].size());
}
BENCHMARK(BM_BoundaryFeaturesJigsaws);

}  // namespace

BENCHMARK_MAIN();
