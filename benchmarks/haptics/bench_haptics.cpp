// haptics: the 1 kHz calls — eq. (23), one RLS update, one compensator cycle (command + measurement
// with its history search), the same over the adaptive contact model with its report, one
// delay-channel send/receive, one two-stage predictor cycle.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "bench_support.hpp"
#include "fulcrum/haptics.hpp"
#include "fulcrum/sim/delay_channel.hpp"

namespace {

using namespace fulcrum::haptics;  // NOLINT(google-build-using-namespace): benchmark TU only
using namespace fulcrum::sim;  // NOLINT(google-build-using-namespace): benchmark TU only

void BM_IncisionForce(benchmark::State& state) {
  const IncisionForceModel<double> model({150.0, 4000.0, 0.5}, 0.01);
  double r = 0.02, f = 0.0;
  auto call = [&] {
    r += 1e-9;
    benchmark::DoNotOptimize(model.force(r, 0.005, f));
    benchmark::DoNotOptimize(f);
  };
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
}
BENCHMARK(BM_IncisionForce);

void BM_RlsUpdate(benchmark::State& state) {
  RecursiveIncisionIdentifier<double> rls({100.0, 1000.0, 0.0}, 0.01);
  double r = 0.011;
  auto call = [&] {
    r += 1e-6;
    benchmark::DoNotOptimize(rls.update(r, 0.005, 150.0 * (r - 0.01) + 0.5));
  };
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
}
BENCHMARK(BM_RlsUpdate);

struct Wall {
  using Command = Eigen::Vector3d;
  using Force = Eigen::Vector3d;
  fulcrum::core::Status predict(const Command& x, Force& f) const noexcept {
    f = Force(0.0, 0.0, 1000.0 * std::max(0.0, -x.z()));
    return fulcrum::core::Status::kOk;
  }
};

// One cycle with a 300 ms round trip: the measurement answers the command 300 cycles back.
void BM_CompensatorCycle(benchmark::State& state) {
  DelayCompensator<Wall> comp(Wall{}, CompensatorOptions{});
  std::uint64_t stamp = 0;
  Eigen::Vector3d x(0, 0, -0.002), shown;
  for (int k = 0; k < 400; ++k) (void)comp.command(++stamp, x, shown);
  auto call = [&] {
    benchmark::DoNotOptimize(comp.measurement(stamp - 300, Eigen::Vector3d(0, 0, 2.1)));
    benchmark::DoNotOptimize(comp.command(++stamp, x, shown));
    benchmark::DoNotOptimize(shown);
  };
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
}
BENCHMARK(BM_CompensatorCycle);

// The issue-21 cycle: the compensator over the adaptive contact model, one report per cycle (an
// estimation step on the 4-parameter law, the CUSUM) plus the command and measurement above.
void BM_AdaptiveContactCycle(benchmark::State& state) {
  ContactAdaptationOptions o;
  o.exponent_sd = 0.3;
  CompensatorOptions co;
  co.max_correction = 0.0;
  DelayCompensator<AdaptiveContactModel> comp(AdaptiveContactModel(ContactParams{}, o), co);
  std::uint64_t stamp = 0;
  AdaptiveContactModel::Force shown;
  double t = 0.0;
  for (int k = 0; k < 400; ++k) (void)comp.command(++stamp, {0.003, 0.0}, shown);
  auto call = [&] {
    t += 1e-3;
    const double x = 0.003 + 0.002 * std::sin(3.0 * t), v = 0.006 * std::cos(3.0 * t);
    ContactUpdate what{};
    benchmark::DoNotOptimize(comp.measurement(stamp - 300, AdaptiveContactModel::Force(1000.0 * x)));
    benchmark::DoNotOptimize(comp.model().report({x, v}, 1000.0 * x + 2.0 * v, what));
    benchmark::DoNotOptimize(comp.command(++stamp, {x, v}, shown));
    benchmark::DoNotOptimize(shown);
  };
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
}
BENCHMARK(BM_AdaptiveContactCycle);

// One passivity cycle (3-D) over 1 Hz presses of a spring rendered late (its force lags the motion,
// so each contact ends with a debt), free space between them: the observer, the cycle's damper, the
// debt held through free space and paid back at the next press.
void BM_PassivityCycle(benchmark::State& state) {
  PassivityController<3> pc;
  PassivityController<3>::Vector out;
  std::vector<Eigen::Vector3d> f(1000), v(1000);  // one period, precomputed: the loop times the filter only
  for (int k = 0; k < 1000; ++k) {
    f[k] = Eigen::Vector3d(-8.0 * std::max(0.0, std::sin(6.283e-3 * k - 0.3)), 0, 0);
    v[k] = Eigen::Vector3d(0.05 * std::cos(6.283e-3 * k), 0, 0);
  }
  std::size_t k = 0;
  auto call = [&] {
    benchmark::DoNotOptimize(pc.filter(f[k], v[k], out));
    benchmark::DoNotOptimize(out);
    k = k + 1 == f.size() ? 0 : k + 1;
  };
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
}
BENCHMARK(BM_PassivityCycle);

struct Packet {
  std::uint64_t stamp;
  double x[3];
};

void BM_DelayChannelSendReceive(benchmark::State& state) {
  ChannelOptions o;
  o.delay = 0.075;
  o.jitter = 0.2;
  o.loss = 0.05;
  DelayChannel<Packet> ch(o);
  double t = 0.0;
  Packet p{};
  auto call = [&] {
    t += 1e-3;
    benchmark::DoNotOptimize(ch.send(Packet{static_cast<std::uint64_t>(t * 1e3), {0, 0, 0}}, t));
    while (ch.receive(t, p)) benchmark::DoNotOptimize(p);
  };
  for (int k = 0; k < 200; ++k) call();  // fill the pipe: ~75 packets in flight
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
}
BENCHMARK(BM_DelayChannelSendReceive);

// One cycle of the two-stage predictor while cutting (the compensator's model in an incision), and a
// compensator cycle on it.
void BM_IncisionPredictor(benchmark::State& state) {
  IncisionPredictorParams p;
  p.cutting = {150.0, 4000.0, 0.3};
  IncisionForcePredictor predictor(p);
  BladeState b;
  b.velocity = Eigen::Vector3d(0, 0, -5e-3);
  Eigen::Vector3d f;
  for (int k = 0; k < 1000; ++k) {  // indent and pierce
    b.position.z() -= 5e-6;
    (void)predictor.predict(b, f);
  }
  auto call = [&] {
    b.position.z() -= 1e-9;
    benchmark::DoNotOptimize(predictor.predict(b, f));
    benchmark::DoNotOptimize(f);
  };
  for (auto _ : state) call();
  state.counters["cutting"] = predictor.stage() == IncisionStage::kCutting ? 1 : 0;
  fulcrum::bench::reportAllocations(state, call);
}
BENCHMARK(BM_IncisionPredictor);

}  // namespace

BENCHMARK_MAIN();
