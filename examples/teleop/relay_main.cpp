// fulcrum-udp-relay: the impairing UDP relay on loopback as a process of its own, for a master and a
// slave of your own (this machine's kernel has no netem). Datagrams arriving at --master-side go to
// 127.0.0.1:--slave-port and those at --slave-side to 127.0.0.1:--master-port, each way through a
// seeded sim::DelayChannel.
//
//   fulcrum-udp-relay --master-port P --slave-port Q [--master-side R] [--slave-side S]
//                     [--rtt SECONDS] [--jitter FRACTION] [--loss P] [--duplicate P] [--reorder P]
//                     [--outage START,END] [--seconds S] [--seed N]
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include "fulcrum/net.hpp"
#include "fulcrum/sim/delay_channel.hpp"
#include "fulcrum/sim/udp_relay.hpp"

namespace {
std::atomic<bool> g_stop{false};
void onSignal(int) {
  g_stop = true;
}
}  // namespace

int main(int argc, char** argv) {
  using namespace fulcrum;
  long master_port = -1, slave_port = -1, master_side = 0, slave_side = 0;
  double rtt = 0.1, seconds = 0.0, outage_start = -1, outage_end = -1;
  sim::ChannelOptions ch;
  ch.capacity = 1 << 15;
  for (int i = 1; i < argc; i += 2) {
    const std::string a = argv[i];
    if (i + 1 >= argc) {  // --help, or an option without its value
      std::fprintf(
          stderr,
          "usage: %s --master-port P --slave-port Q [--master-side R] [--slave-side S] [--rtt SECONDS]\n"
          "       [--jitter FRACTION] [--loss P] [--duplicate P] [--reorder P] [--outage START,END] "
          "[--seconds S] [--seed N]\n",
          argv[0]);
      return 2;
    }
    const char* v = argv[i + 1];
    bool ok = true;
    if (a == "--master-port") {
      master_port = std::atol(v);
    } else if (a == "--slave-port") {
      slave_port = std::atol(v);
    } else if (a == "--master-side") {
      master_side = std::atol(v);
    } else if (a == "--slave-side") {
      slave_side = std::atol(v);
    } else if (a == "--rtt") {
      rtt = std::atof(v);
    } else if (a == "--jitter") {
      ch.jitter = std::atof(v);
    } else if (a == "--loss") {
      ch.loss = std::atof(v);
    } else if (a == "--duplicate") {
      ch.duplicate = std::atof(v);
    } else if (a == "--reorder") {
      ch.reorder = std::atof(v);
    } else if (a == "--seconds") {
      seconds = std::atof(v);
    } else if (a == "--seed") {
      ch.seed = std::strtoull(v, nullptr, 10);
    } else if (a == "--outage") {
      ok = std::sscanf(v, "%lf,%lf", &outage_start, &outage_end) == 2;
    } else {
      ok = false;
    }
    if (!ok) {
      std::fprintf(stderr, "fulcrum-udp-relay: unknown or malformed option %s\n", a.c_str());
      return 2;
    }
  }
  if (master_port <= 0 || master_port > 65535 || slave_port <= 0 || slave_port > 65535 || master_side < 0 ||
      master_side > 65535 || slave_side < 0 || slave_side > 65535) {
    std::fprintf(stderr, "fulcrum-udp-relay: --master-port and --slave-port (1–65535) are required\n");
    return 2;
  }
  try {
    ch.delay = 0.5 * rtt;
    sim::UdpRelay relay(static_cast<std::uint16_t>(master_port), static_cast<std::uint16_t>(slave_port), ch,
                        ch, static_cast<std::uint16_t>(master_side), static_cast<std::uint16_t>(slave_side));
    if (outage_start >= 0) relay.addOutage(outage_start, outage_end);
    std::printf(
        "fulcrum-udp-relay: master sends to :%u, slave sends to :%u; RTT %.0f ms, jitter %.0f %%, loss %.1f "
        "%%\n",
        relay.masterSidePort(), relay.slaveSidePort(), rtt * 1e3, ch.jitter * 100, ch.loss * 100);
    std::fflush(stdout);
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    std::thread timer;
    if (seconds > 0)
      timer = std::thread([seconds] {
        std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
        g_stop = true;
      });
    relay.run(g_stop);
    if (timer.joinable()) timer.join();
    const sim::RelayStats s = relay.stats();
    std::printf(
        "fulcrum-udp-relay: to slave %llu sent, %llu lost, %llu duplicated; to master %llu sent, %llu lost\n",
        static_cast<unsigned long long>(s.to_slave.sent), static_cast<unsigned long long>(s.to_slave.lost),
        static_cast<unsigned long long>(s.to_slave.duplicated),
        static_cast<unsigned long long>(s.to_master.sent), static_cast<unsigned long long>(s.to_master.lost));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fulcrum-udp-relay: %s\n", e.what());
    return 1;
  }
  return 0;
}
