// net: the per-packet cost of the authenticated link — sealing a command, opening it (ChaCha20-Poly1305
// with the replay window and content checks), rejecting a forgery, a watchdog update, and one whole
// master cycle. Issue 9: authentication ≤ 3 µs per packet, the compensator ≤ 20 µs per cycle.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>

#include "bench_support.hpp"
#include "fulcrum/haptics.hpp"
#include "fulcrum/net.hpp"

namespace {

using namespace fulcrum::net;  // NOLINT(google-build-using-namespace): benchmark TU only

Key benchKey() {
  Key k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(i + 1);
  return k;
}

void BM_SealCommand(benchmark::State& state) {
  MasterEndpoint master(benchKey(), 1);
  std::array<std::uint8_t, 256> buf{};
  std::size_t n = 0;
  CommandMessage c;
  c.clutch = true;
  auto call = [&] {
    ++c.stamp;
    benchmark::DoNotOptimize(master.send(c, buf.data(), buf.size(), n));
    benchmark::DoNotOptimize(buf);
  };
  for (auto _ : state) call();
  state.counters["bytes"] = static_cast<double>(n);
  fulcrum::bench::reportAllocations(state, call);
}
BENCHMARK(BM_SealCommand);

// Seal + open: the receiver's authentication, decryption, replay window and content checks.
void BM_SealOpenCommand(benchmark::State& state) {
  MasterEndpoint master(benchKey(), 1);
  SlaveEndpoint slave(benchKey(), 1);
  std::array<std::uint8_t, 256> buf{};
  std::size_t n = 0;
  CommandMessage c, got;
  auto call = [&] {
    ++c.stamp;
    (void)master.send(c, buf.data(), buf.size(), n);
    benchmark::DoNotOptimize(slave.receive(buf.data(), n, 0.0, got));
    benchmark::DoNotOptimize(got);
  };
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
}
BENCHMARK(BM_SealOpenCommand);

// A forged packet: the MAC check fails (the cost an attacker can impose per packet).
void BM_RejectForgery(benchmark::State& state) {
  MasterEndpoint master(benchKey(), 1);
  SlaveEndpoint slave(benchKey(), 1);
  std::array<std::uint8_t, 256> buf{};
  std::size_t n = 0;
  CommandMessage c, got;
  (void)master.send(c, buf.data(), buf.size(), n);
  buf[n - 1] ^= 1;
  std::uint64_t seq = 2;
  auto call = [&] {
    std::memcpy(buf.data() + 4, &seq, 8);
    ++seq;
    benchmark::DoNotOptimize(slave.receive(buf.data(), n, 0.0, got));
  };
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
}
BENCHMARK(BM_RejectForgery);

void BM_WatchdogUpdate(benchmark::State& state) {
  LinkWatchdog w;
  w.clutch(true);
  double t = 0.0;
  auto call = [&] {
    t += 1e-3;
    w.packet(t);
    benchmark::DoNotOptimize(w.update(t));
  };
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
}
BENCHMARK(BM_WatchdogUpdate);

struct Wall {
  using Command = Eigen::Vector3d;
  using Force = Eigen::Vector3d;
  fulcrum::core::Status predict(const Command& x, Force& f) const noexcept {
    f = Force(0.0, 0.0, 1000.0 * std::max(0.0, -x.z()));
    return fulcrum::core::Status::kOk;
  }
};

// One whole master cycle: open a report, the compensator's measurement and command, the passivity
// layer, the watchdog, seal the next command (issue 9: the compensator ≤ 20 µs per cycle).
void BM_MasterCycle(benchmark::State& state) {
  MasterEndpoint master(benchKey(), 1);
  SlaveEndpoint slave(benchKey(), 1);
  fulcrum::haptics::DelayCompensator<Wall> comp(Wall{}, fulcrum::haptics::CompensatorOptions{});
  fulcrum::haptics::PassivityController<3> passivity;
  LinkWatchdog watchdog;
  watchdog.clutch(true);
  std::array<std::uint8_t, 256> report{}, command{};
  std::size_t rn = 0, cn = 0;
  std::uint64_t stamp = 0;
  Eigen::Vector3d x(0, 0, -0.002), shown, out;
  for (int k = 0; k < 400; ++k) (void)comp.command(++stamp, x, shown);
  ReportMessage r;
  double t = 1.0;
  auto call = [&] {
    t += 1e-3;
    r.echo = stamp - 300;
    r.time = t;
    r.force = Eigen::Vector3d(0, 0, 2.1);
    (void)slave.send(r, report.data(), report.size(),
                     rn);  // the slave's side, outside the master's budget in reality
    ReportMessage got;
    if (master.receive(report.data(), rn, t, got) == fulcrum::core::Status::kOk) {
      watchdog.packet(t);
      (void)comp.measurement(got.echo, got.force);
    }
    (void)watchdog.update(t);
    (void)comp.command(++stamp, x, shown);
    (void)passivity.filter(-shown * watchdog.forceScale(), Eigen::Vector3d(0, 0, -1e-3), out);
    CommandMessage c;
    c.stamp = stamp;
    c.time = t;
    c.position = x;
    c.clutch = true;
    benchmark::DoNotOptimize(master.send(c, command.data(), command.size(), cn));
    benchmark::DoNotOptimize(out);
  };
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
}
BENCHMARK(BM_MasterCycle);

}  // namespace

BENCHMARK_MAIN();
