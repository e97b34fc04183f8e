// skill: dwell detection per sample on the synthetic knot-tying demonstration (issue 6: ≤ 30 ns per
// sample), at JIGSAWS' 30 Hz and at 1 kHz (with the default 30 ms smoothing), and all events.
#include <benchmark/benchmark.h>

#include "bench_support.hpp"
#include "fulcrum/skill.hpp"

namespace {

using namespace fulcrum::skill;  // NOLINT(google-build-using-namespace): benchmark TU only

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

}  // namespace

BENCHMARK_MAIN();
