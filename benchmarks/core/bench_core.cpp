// core: slerp (with Eigen's slerp as the reference line), SO(3) exp/log, twist transforms.
#include <random>

#include <benchmark/benchmark.h>

#include "bench_support.hpp"
#include "fulcrum/core.hpp"

namespace {

using namespace fulcrum::core;  // NOLINT(google-build-using-namespace): benchmark TU only

Quaterniond randomQuaternion(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
}

void BM_SlerpFulcrum(benchmark::State& state) {
  std::mt19937_64 rng(1);
  const Quaterniond q0 = randomQuaternion(rng), q1 = randomQuaternion(rng);
  Quaterniond q;
  double t = 0.0;
  auto call = [&] {
    t = t > 1.0 ? 0.0 : t + 1e-3;
    benchmark::DoNotOptimize(slerp(q0, q1, t, q));
    benchmark::DoNotOptimize(q);
  };
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
  fulcrum::bench::reportLatency(state, call);
}
BENCHMARK(BM_SlerpFulcrum);

void BM_SlerpEigen(benchmark::State& state) {
  std::mt19937_64 rng(1);
  const Quaterniond q0 = randomQuaternion(rng), q1 = randomQuaternion(rng);
  Quaterniond q;
  double t = 0.0;
  auto call = [&] {
    t = t > 1.0 ? 0.0 : t + 1e-3;
    q = q0.slerp(t, q1);
    benchmark::DoNotOptimize(q);
  };
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
  fulcrum::bench::reportLatency(state, call);
}
BENCHMARK(BM_SlerpEigen);

void BM_ExpSO3(benchmark::State& state) {
  Eigen::Vector3d omega(0.3, -0.2, 1.1);
  Eigen::Matrix3d R;
  auto call = [&] {
    omega.x() += 1e-9;
    benchmark::DoNotOptimize(expSO3(omega, R));
    benchmark::DoNotOptimize(R);
  };
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
  fulcrum::bench::reportLatency(state, call);
}
BENCHMARK(BM_ExpSO3);

void BM_LogSO3(benchmark::State& state) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(2.0, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  Eigen::Vector3d omega;
  auto call = [&] {
    benchmark::DoNotOptimize(logSO3(R, omega));
    benchmark::DoNotOptimize(omega);
  };
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
  fulcrum::bench::reportLatency(state, call);
}
BENCHMARK(BM_LogSO3);

void BM_TwistTransform6x6(benchmark::State& state) {
  Isometry3d T = Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T.translation() << 0.1, 0.2, 0.3;
  Matrix6d V;
  auto call = [&] {
    benchmark::DoNotOptimize(twistTransform(T, V));
    benchmark::DoNotOptimize(V);
  };
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
  fulcrum::bench::reportLatency(state, call);
}
BENCHMARK(BM_TwistTransform6x6);

void BM_TransformTwistDirect(benchmark::State& state) {
  Isometry3d T = Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T.translation() << 0.1, 0.2, 0.3;
  const Twistd xi = Twistd::LinSpaced(0.1, 0.6);
  Twistd out;
  auto call = [&] {
    benchmark::DoNotOptimize(transformTwist(T, xi, out));
    benchmark::DoNotOptimize(out);
  };
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
  fulcrum::bench::reportLatency(state, call);
}
BENCHMARK(BM_TransformTwistDirect);

}  // namespace

BENCHMARK_MAIN();
