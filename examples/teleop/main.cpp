// fulcrum-teleop: the authenticated teleoperation link between two processes through the UDP relay.
// The master process simulates the operator's hand on a haptic device palpating at 0.5 Hz and runs
// the delay compensator and the watchdog; the slave process simulates a position-controlled tool on a
// 1000 N/m Kelvin–Voigt tissue with a noisy force sensor; a relay process applies the network's delay
// and loss and, at 1.0 s, a 300 ms outage. Every packet is sealed (ChaCha20-Poly1305, a key per
// direction). The outage drives both watchdogs through hold → freeze/fade → disengaged; the operator
// re-clutches at 1.8 s.
//
//   fulcrum-teleop [--seconds S] [--rtt SECONDS] [--loss P]
//
// Forks the relay and the slave, runs the master, and prints each side's state changes and counters.
// Exit status 0 when the run behaved: nothing unauthentic accepted, the tiers entered in order, the
// link re-engaged after the re-clutch.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "fulcrum/haptics.hpp"
#include "fulcrum/net.hpp"
#include "fulcrum/sim/udp_relay.hpp"

using namespace fulcrum;
using Clock = std::chrono::steady_clock;

namespace {

constexpr double kDt = 1e-3;

// A shared clock origin for both processes (set before fork), so message times compare.
Clock::time_point g_origin;
double now() {
  return std::chrono::duration<double>(Clock::now() - g_origin).count();
}

// The safety-tier changes of one end; engaged ↔ holding flaps (a late or lost packet) are counted.
struct StateLog {
  explicit StateLog(const char* name) : who(name) {}
  const char* who;
  net::LinkState last = net::LinkState::kDisengaged;
  std::vector<std::pair<double, net::LinkState>> changes;
  long holds = 0;
  void record(double t, net::LinkState s) {
    const bool flap = (s == net::LinkState::kHolding && last == net::LinkState::kEngaged) ||
                      (s == net::LinkState::kEngaged && last == net::LinkState::kHolding);
    if (s == net::LinkState::kHolding && last == net::LinkState::kEngaged) ++holds;
    if (!flap && (s != last || changes.empty())) changes.emplace_back(t, s);
    last = s;
  }
  // True when the log went frozen → disengaged → engaged: the outage ran through the tiers and the
  // re-clutch re-engaged.
  [[nodiscard]] bool recovered() const {
    int stage = 0;
    const net::LinkState order[] = {net::LinkState::kFrozen, net::LinkState::kDisengaged,
                                    net::LinkState::kEngaged};
    for (const auto& change : changes) {
      if (stage < 3 && change.second == order[stage]) ++stage;
    }
    return stage == 3;
  }
  void print() const {
    static const char* names[] = {"disengaged", "engaged", "holding", "frozen", "e-stop"};
    std::printf("%s:", who);
    for (const auto& [t, s] : changes) std::printf(" %.3f s %s;", t, names[static_cast<int>(s)]);
    std::printf(" (%ld short holds on late or lost packets)\n", holds);
  }
};

net::Key linkKey() {
  net::Key k{};  // a demo key; a deployment loads its key from protected storage
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(0xA5 ^ (13 * i));
  return k;
}

int runSlave(net::UdpSocket& socket, std::uint16_t relay_port, double seconds) {
  net::SlaveEndpoint link(linkKey(), 1);
  net::LinkWatchdog watchdog;
  net::SlaveSetpoint setpoint;
  StateLog log("slave");
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.02);
  Eigen::Vector3d x = Eigen::Vector3d(0, 0, 0.005), v = Eigen::Vector3d::Zero(), cmd = x,
                  cmd_v = Eigen::Vector3d::Zero();
  std::uint64_t echo = 0;
  const double omega = 2.0 * std::numbers::pi * 15.0;
  auto next = Clock::now();
  for (long k = 0; now() < seconds; ++k) {
    std::array<std::uint8_t, 256> in{};
    std::size_t n = 0;
    while (socket.receive(in.data(), in.size(), n) == core::Status::kOk) {
      net::CommandMessage c;
      if (link.receive(in.data(), n, now(), c) != core::Status::kOk) continue;
      watchdog.packet(now());
      if (c.stamp <= echo) continue;  // an older command, reordered: its clutch state is out of date
      echo = c.stamp;
      cmd = c.position;
      cmd_v = c.velocity;
      watchdog.clutch(c.clutch);
      watchdog.emergencyStop(c.estop);
    }
    const double t = now();
    log.record(t, watchdog.update(t));
    const Eigen::Vector3d& sp = setpoint.update(watchdog.following(), cmd, x);
    const Eigen::Vector3d target_v = watchdog.following() ? cmd_v : Eigen::Vector3d::Zero();
    v += kDt * (omega * omega * (sp - x) + 2.0 * omega * (target_v - v));
    x += kDt * v;
    // Tissue surface at z = 0, the tool pressing down (−z): force pushes up.
    const double depth = -x.z();
    net::ReportMessage r;
    r.echo = echo;
    r.time = t;
    r.force =
        Eigen::Vector3d(0, 0, (depth > 0 ? std::max(0.0, 1000.0 * depth - 2.0 * v.z()) : 0.0) + noise(rng));
    r.position = x;
    r.state = static_cast<std::uint8_t>(watchdog.state());
    std::array<std::uint8_t, 256> out{};
    if (link.send(r, out.data(), out.size(), n) == core::Status::kOk)
      (void)socket.sendTo(out.data(), n, relay_port);  // a send the kernel drops is a lost packet: the link copes
    next += std::chrono::microseconds(1000);
    std::this_thread::sleep_until(next);
  }
  log.print();
  const auto& c = link.openerCounters();
  std::printf(
      "slave: accepted %llu, rejected %llu auth, %llu replayed, %llu too old, %llu malformed, %llu stale\n",
      static_cast<unsigned long long>(c.accepted), static_cast<unsigned long long>(c.rejected_auth),
      static_cast<unsigned long long>(c.replayed), static_cast<unsigned long long>(c.too_old),
      static_cast<unsigned long long>(c.malformed), static_cast<unsigned long long>(link.counters().stale));
  return log.recovered() ? 0 : 1;
}

// The master's local model: the 1000 N/m tissue as identified (5 % low), along −z.
struct LocalTissue {
  using Command = Eigen::Vector3d;
  using Force = Eigen::Vector3d;
  core::Status predict(const Command& x, Force& f) noexcept {
    f = Force(0, 0, x.z() < 0 ? 950.0 * -x.z() : 0.0);
    return core::Status::kOk;
  }
};

int runMaster(net::UdpSocket& socket, std::uint16_t relay_port, double seconds) {
  net::MasterEndpoint link(linkKey(), 1);
  net::LinkWatchdog watchdog;
  haptics::DelayCompensator<LocalTissue> compensator(LocalTissue{}, haptics::CompensatorOptions{});
  StateLog log("master");
  double z = 0.005, vz = 0.0, max_force = 0.0;
  auto next = Clock::now();
  std::uint64_t stamp = 0;
  for (long k = 0; now() < seconds; ++k) {
    const double t = now();
    // The operator: clutch pressed from the start, released at 1.6 s, pressed again at 1.8 s.
    const bool clutch = !(t >= 1.6 && t < 1.8);
    watchdog.clutch(clutch);
    std::array<std::uint8_t, 256> in{};
    std::size_t n = 0;
    while (socket.receive(in.data(), in.size(), n) == core::Status::kOk) {
      net::ReportMessage r;
      if (link.receive(in.data(), n, t, r) != core::Status::kOk) continue;
      watchdog.packet(t);
      (void)compensator.measurement(r.echo, r.force);  // kStale: a reordered or repeated echo, refused by design
    }
    log.record(t, watchdog.update(t));
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    (void)compensator.command(++stamp, Eigen::Vector3d(0, 0, z), f);  // on a refusal f stays zero: nothing is shown
    const double display = std::clamp(f.z() * watchdog.forceScale(), -8.5, 8.5);
    max_force = std::max(max_force, display);
    // Hand: intent palpates from 5 mm above to 3 mm into the surface at 0.5 Hz.
    const double intent = 0.005 - 0.008 * 0.5 * (1.0 - std::cos(std::numbers::pi * t));
    const double az = (1000.0 * (intent - z) - 25.0 * vz + display) / 0.6;
    vz += kDt * az;
    z += kDt * vz;
    net::CommandMessage c;
    c.stamp = stamp;
    c.time = t;
    c.position = Eigen::Vector3d(0, 0, z);
    c.velocity = Eigen::Vector3d(0, 0, vz);
    c.clutch = clutch;
    std::array<std::uint8_t, 256> out{};
    if (link.send(c, out.data(), out.size(), n) == core::Status::kOk)
      (void)socket.sendTo(out.data(), n, relay_port);
    next += std::chrono::microseconds(1000);
    std::this_thread::sleep_until(next);
  }
  log.print();
  const auto& c = link.openerCounters();
  std::printf(
      "master: accepted %llu reports, rejected %llu auth, %llu replayed; peak displayed force %.2f N\n",
      static_cast<unsigned long long>(c.accepted), static_cast<unsigned long long>(c.rejected_auth),
      static_cast<unsigned long long>(c.replayed), max_force);
  return log.recovered() && c.accepted > 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 3.0, rtt = 0.1, loss = 0.01;
  for (int i = 1; i < argc; i += 2) {
    const std::string a = argv[i];
    if (i + 1 >= argc) {  // --help, or an option without its value
      std::fprintf(stderr, "usage: %s [--seconds S] [--rtt SECONDS] [--loss P]\n", argv[0]);
      return 2;
    }
    if (a == "--seconds") {
      seconds = std::atof(argv[i + 1]);
    } else if (a == "--rtt") {
      rtt = std::atof(argv[i + 1]);
    } else if (a == "--loss") {
      loss = std::atof(argv[i + 1]);
    } else {
      std::fprintf(stderr, "usage: %s [--seconds S] [--rtt SECONDS] [--loss P]\n", argv[0]);
      return 2;
    }
  }
  if (!(seconds >= 2.5) || !(rtt >= 0.0) || !(loss >= 0.0 && loss < 1.0)) {
    std::fprintf(stderr, "need --seconds ≥ 2.5 (the outage is at 1.0–1.3 s), --rtt ≥ 0, --loss in [0, 1)\n");
    return 2;
  }
  try {
    net::initSodium();
    net::UdpSocket master_socket, slave_socket;
    sim::ChannelOptions ch;
    ch.delay = 0.5 * rtt;
    ch.jitter = 0.1;
    ch.loss = loss;
    ch.capacity = 1 << 14;
    sim::UdpRelay relay(master_socket.port(), slave_socket.port(), ch, ch);
    relay.addOutage(1.0, 1.3);  // the relay's clock starts now, like g_origin (within microseconds)
    g_origin = Clock::now();
    std::printf(
        "fulcrum-teleop: master :%u, slave :%u, relay :%u/:%u, RTT %.0f ms, loss %.1f %%, outage 1.0–1.3 s\n",
        master_socket.port(), slave_socket.port(), relay.masterSidePort(), relay.slaveSidePort(), rtt * 1e3,
        loss * 100);
    std::fflush(stdout);
    const pid_t relay_pid = fork();
    if (relay_pid == 0) {
      std::atomic<bool> stop{false};
      std::thread timer([&] {
        std::this_thread::sleep_for(std::chrono::duration<double>(seconds + 0.3));
        stop = true;
      });
      relay.run(stop);
      timer.join();
      const sim::RelayStats s = relay.stats();
      std::printf("relay: to slave %llu sent, %llu lost; to master %llu sent, %llu lost\n",
                  static_cast<unsigned long long>(s.to_slave.sent),
                  static_cast<unsigned long long>(s.to_slave.lost),
                  static_cast<unsigned long long>(s.to_master.sent),
                  static_cast<unsigned long long>(s.to_master.lost));
      std::fflush(stdout);
      _exit(0);
    }
    const pid_t slave_pid = fork();
    if (slave_pid == 0) {
      const int rc = runSlave(slave_socket, relay.slaveSidePort(), seconds);
      std::fflush(stdout);
      _exit(rc);
    }
    const int master_rc = runMaster(master_socket, relay.masterSidePort(), seconds);
    std::fflush(stdout);
    int status = 0, slave_rc = 1;
    if (waitpid(slave_pid, &status, 0) == slave_pid && WIFEXITED(status)) slave_rc = WEXITSTATUS(status);
    waitpid(relay_pid, &status, 0);
    std::printf("fulcrum-teleop: master %s, slave %s\n", master_rc == 0 ? "ok" : "FAILED",
                slave_rc == 0 ? "ok" : "FAILED");
    return master_rc == 0 && slave_rc == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fulcrum-teleop: %s\n", e.what());
    return 1;
  }
}
