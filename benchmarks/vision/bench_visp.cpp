// ViSP reference lines for bench_vision (built as C++17: Debian 12's ViSP headers do not compile as
// C++20). The same workloads as the fulcrum lines.
#include <benchmark/benchmark.h>

#include <visp3/visual_features/vpFeaturePoint.h>
#include <visp3/vs/vpServo.h>

namespace {

void BM_VispFeaturePointInteraction(benchmark::State& state) {
  vpFeaturePoint p;
  double x = 0.1;
  for (auto _ : state) {
    x = x > 0.2 ? 0.1 : x + 1e-6;
    p.buildFrom(x, 0.05, 0.1);
    vpMatrix L = p.interaction();
    benchmark::DoNotOptimize(L);
  }
}
BENCHMARK(BM_VispFeaturePointInteraction);

// One stereo point as two vpFeaturePoints (the right one in the left frame through the twist
// transform is ViSP's vpServo::set_cVe business; here the law's cost on a 4×6 matrix): the servo
// task is built once, the law computed per iteration.
void BM_VispServoComputeControlLaw4x6(benchmark::State& state) {
  vpServo task;
  task.setServo(vpServo::EYEINHAND_CAMERA);
  task.setInteractionMatrixType(vpServo::CURRENT, vpServo::PSEUDO_INVERSE);
  task.setLambda(0.5);
  vpFeaturePoint p1, p2, d1, d2;
  p1.buildFrom(0.1, 0.05, 0.1);
  p2.buildFrom(0.05, 0.05, 0.1);
  d1.buildFrom(0.09, 0.055, 0.1);
  d2.buildFrom(0.038, 0.055, 0.1);
  task.addFeature(p1, d1);
  task.addFeature(p2, d2);
  double x = 0.1;
  for (auto _ : state) {
    x = x > 0.2 ? 0.1 : x + 1e-9;
    p1.set_x(x);
    vpColVector v = task.computeControlLaw();
    benchmark::DoNotOptimize(v);
  }
}
BENCHMARK(BM_VispServoComputeControlLaw4x6);

}  // namespace
