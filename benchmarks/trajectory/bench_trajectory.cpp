// trajectory: sampling each primitive at 1 kHz-like times, with Eigen's slerp as the reference line.
#include <vector>

#include <benchmark/benchmark.h>

#include "bench_support.hpp"
#include "fulcrum/trajectory.hpp"

namespace {

using namespace fulcrum::trajectory;  // NOLINT(google-build-using-namespace): benchmark TU only
using fulcrum::Status;

Isometry3<double> pose(double x, double y, double z, double angle) {
  Isometry3<double> T = Isometry3<double>::Identity();
  T.translation() << x, y, z;
  T.linear() = Eigen::AngleAxisd(angle, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  return T;
}

const LinearMotion<double>& linear() {
  static const LinearMotion<double> m(pose(0, 0, 0, 0.1), pose(0.05, 0.02, -0.03, 1.2), CartesianLimits<double>());
  return m;
}

const PlanarSplineMotion<double>& spline() {
  static const PlanarSplineMotion<double> m = [] {
    std::vector<Vector3<double>> w;
    for (int i = 0; i < 12; ++i) w.emplace_back(0.01 * i, 0.02 * std::sin(0.6 * i), 0.0);
    return PlanarSplineMotion<double>(w, Quaternion<double>::Identity(),
                                      Quaternion<double>(Eigen::AngleAxisd(0.8, Eigen::Vector3d::UnitZ())),
                                      CartesianLimits<double>());
  }();
  return m;
}

template <class F>
void finish(benchmark::State& state, F&& call) {
  fulcrum::bench::reportAllocations(state, call);
  fulcrum::bench::reportLatency(state, call);
}

void BM_LinearSample(benchmark::State& state) {
  const auto& m = linear();
  MotionSample<double> s;
  double t = 0;
  auto call = [&] {
    t = t > m.duration() ? 0 : t + 1e-3;
    benchmark::DoNotOptimize(m.sample(t, s));
    benchmark::DoNotOptimize(s);
  };
  for (auto _ : state) call();
  finish(state, call);
}
BENCHMARK(BM_LinearSample);

void BM_EigenSlerpReference(benchmark::State& state) {
  const Eigen::Quaterniond a(pose(0, 0, 0, 0.1).linear()), b(pose(0, 0, 0, 1.2).linear());
  Eigen::Quaterniond q;
  double t = 0;
  auto call = [&] {
    t = t > 1 ? 0 : t + 1e-3;
    q = a.slerp(t, b);
    benchmark::DoNotOptimize(q);
  };
  for (auto _ : state) call();
  finish(state, call);
}
BENCHMARK(BM_EigenSlerpReference);

void BM_SplineSamplePosition(benchmark::State& state) {
  const auto& m = spline();
  Vector3<double> p;
  double t = 0;
  auto call = [&] {
    t = t > m.duration() ? 0 : t + 1e-3;
    benchmark::DoNotOptimize(m.samplePosition(t, p));
    benchmark::DoNotOptimize(p);
  };
  for (auto _ : state) call();
  finish(state, call);
}
BENCHMARK(BM_SplineSamplePosition);

void BM_SplineSampleWithDerivatives(benchmark::State& state) {
  const auto& m = spline();
  MotionSample<double> s;
  double t = 0;
  auto call = [&] {
    t = t > m.duration() ? 0 : t + 1e-3;
    benchmark::DoNotOptimize(m.sample(t, s));
    benchmark::DoNotOptimize(s);
  };
  for (auto _ : state) call();
  finish(state, call);
}
BENCHMARK(BM_SplineSampleWithDerivatives);

// One cycle of the force watch with the motion command (the watch alone is the difference to
// BM_LinearSample).
void BM_ForceRestrictedStep(benchmark::State& state) {
  ForceWatch<double> w;
  w.threshold = 1e9;  // never triggers: measures the watching cycle
  ForceRestrictedMotion<double> m(pose(0, 0, 0, 0.1), pose(0.05, 0.02, -0.03, 1.2), CartesianLimits<double>(), w);
  MotionSample<double> s;
  double t = 0;
  auto call = [&] {
    t = t > m.duration() ? 0 : t + 1e-3;
    const fulcrum::core::ForceSampled f{t, Eigen::Vector3d(0.1, 0.2, t)};
    benchmark::DoNotOptimize(m.step(t, f, s));
    benchmark::DoNotOptimize(s);
  };
  for (auto _ : state) call();
  finish(state, call);
}
BENCHMARK(BM_ForceRestrictedStep);

void BM_SynchronizedOverSpline(benchmark::State& state) {
  const SynchronizedMotion<PlanarSplineMotion<double>> f(
      spline(), AffineMap<double>::similarity(1.2, pose(0, 0, 0, 0.5).linear(), Eigen::Vector3d(0.1, 0, 0)));
  MotionSample<double> s;
  double t = 0;
  auto call = [&] {
    t = t > f.duration() ? 0 : t + 1e-3;
    benchmark::DoNotOptimize(f.sample(t, s));
    benchmark::DoNotOptimize(s);
  };
  for (auto _ : state) call();
  finish(state, call);
}
BENCHMARK(BM_SynchronizedOverSpline);

}  // namespace

BENCHMARK_MAIN();
