// vision: point interaction, stereo 4×6 stack, the generic SVD law, the structured one-point stereo
// law. ViSP's vpFeaturePoint::interaction and vpServo::computeControlLaw run in the same binary
// (bench_visp.cpp, built as C++17).
#include <benchmark/benchmark.h>

#include "bench_support.hpp"
#include "fulcrum/vision.hpp"

namespace {

using namespace fulcrum::vision;  // NOLINT(google-build-using-namespace): benchmark TU only
using fulcrum::core::Isometry3d;
using fulcrum::core::Twistd;

Isometry3d extrinsics() {
  Isometry3d T = Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.06, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T.translation() << -0.0055, 0.0001, 0.0002;
  return T;
}

void BM_PointInteraction(benchmark::State& state) {
  PointInteraction<double> L;
  double x = 0.1;
  auto call = [&] {
    x = x > 0.2 ? 0.1 : x + 1e-6;
    benchmark::DoNotOptimize(pointInteraction(x, 0.05, 0.1, L));
    benchmark::DoNotOptimize(L);
  };
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
  fulcrum::bench::reportLatency(state, call);
}
BENCHMARK(BM_PointInteraction);

void BM_StereoStack4x6(benchmark::State& state) {
  fulcrum::core::Matrix6d V;
  (void)fulcrum::core::twistTransform(extrinsics(), V);
  Eigen::Matrix<double, 4, 6> L;
  double x = 0.1;
  auto call = [&] {
    x = x > 0.2 ? 0.1 : x + 1e-6;
    benchmark::DoNotOptimize(stereoInteraction(Eigen::Vector2d(x, 0.05), 0.1, Eigen::Vector2d(x - 0.05, 0.05), 0.1, V, L));
    benchmark::DoNotOptimize(L);
  };
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
  fulcrum::bench::reportLatency(state, call);
}
BENCHMARK(BM_StereoStack4x6);

void BM_GenericSvdLaw4x6(benchmark::State& state) {
  fulcrum::core::Matrix6d V;
  (void)fulcrum::core::twistTransform(extrinsics(), V);
  Eigen::Matrix<double, 4, 6> L;
  (void)stereoInteraction(Eigen::Vector2d(0.1, 0.05), 0.1, Eigen::Vector2d(0.05, 0.05), 0.1, V, L);
  Eigen::Vector4d e(0.01, -0.005, 0.012, -0.005);
  Twistd xi;
  const LawOptions<double> opt;
  auto call = [&] {
    e(0) += 1e-9;
    benchmark::DoNotOptimize(ibvsVelocity(L, e, opt, xi));
    benchmark::DoNotOptimize(xi);
  };
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
  fulcrum::bench::reportLatency(state, call);
}
BENCHMARK(BM_GenericSvdLaw4x6);

void BM_StructuredStereoLaw(benchmark::State& state) {
  const Isometry3d T = extrinsics();
  Eigen::Vector4d e(0.01, -0.005, 0.012, -0.005);
  Twistd xi;
  auto call = [&] {
    e(0) += 1e-9;
    benchmark::DoNotOptimize(stereoPointVelocity(Eigen::Vector3d(0.01, 0.005, 0.1), e, T, 0.5, xi));
    benchmark::DoNotOptimize(xi);
  };
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
  fulcrum::bench::reportLatency(state, call);
}
BENCHMARK(BM_StructuredStereoLaw);

}  // namespace

BENCHMARK_MAIN();
