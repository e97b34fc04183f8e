// fulcrum-demo part (a): the teleoperated incision over a delayed link (see demo_main.cpp).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <fulcrum/drivers.hpp>
#include <fulcrum/haptics.hpp>
#include <fulcrum/net.hpp>
#include <fulcrum/sim/haptic_device.hpp>
#include <fulcrum/sim/udp_relay.hpp>

#include "demo_parts.hpp"
#include "expect_ok.hpp"
#include "patient_side.hpp"

namespace fulcrum::examples::system {
namespace {

// ------------------------------------------------------------------------------------------------
// (a) Teleoperated incision over a delayed link.

// Master → slave: `net::CommandMessage` (the tool-tip target); slave → master: `net::ReportMessage`
// (the measured force, echoing the command stamp) — sealed, authenticated and checked for freshness by
// the link's endpoints, as on the robot.
net::Key demoLinkKey() {
  net::Key k{};  // a demo key; a deployment loads its key from protected storage
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(0x3C ^ (29 * i));
  return k;
}

enum class Display { kUndelayed, kPredictionOff, kPredictionOn };
const char* displayName(Display d) {
  return d == Display::kUndelayed       ? "undelayed"
         : d == Display::kPredictionOff ? "prediction off"
                                        : "prediction on";
}

struct IncisionSample {
  double t, displayed, tissue, depth;
};
struct IncisionRun {
  std::vector<IncisionSample> master;  // 1 kHz, master clock
  double peak_displayed = 0, peak_tissue = 0;
  long refused = 0, missed = 0, mxt_cycles = 0, lost = 0;
  // The link: packets each end authenticated and accepted, refused (forged, replayed, stale,
  // malformed), and datagrams the socket did not take.
  std::uint64_t commands = 0, reports = 0, link_refused = 0, unsent = 0;
};

// The intended insertion depth below the surface [m]: from 5 mm above, in at `speed`, hold, out.
double intent(double t, double duration, double speed) {
  const double in = std::min(0.012, -0.005 + speed * t);
  const double out_start = duration - 1.0;
  if (t < out_start) return in;
  return std::max(-0.005, in - 0.017 * (t - out_start));
}

IncisionRun runIncision(Display display, double duration, double rtt) {
  const kinematics::SystemConfig cfg = kinematics::SystemConfig::paperDefault();
  const kinematics::Arm<double> arm = cfg.makeArm("left");
  const Vector3d f0 = arm.trocar().p_world_fulcrum;
  const Vector3d d = cfg.arm("left").port_axis;  // into the body
  const Vector3d surface = f0 + 0.07 * d;
  // The true tissue and the master's model of it (20 % too soft, rupture 10 % early).
  haptics::IncisionPredictorParams truth;
  truth.surface_point = surface;
  truth.normal = -d;
  truth.contact_stiffness = Eigen::Matrix3d::Identity() * 600.0;
  truth.rupture_force = 2.5;
  haptics::IncisionPredictorParams model = truth;
  model.contact_stiffness *= 0.8;
  model.rupture_force *= 0.9;
  haptics::IncisionForcePredictor tissue(truth);
  haptics::DelayCompensator<haptics::IncisionForcePredictor> compensator(
      haptics::IncisionForcePredictor(model), haptics::CompensatorOptions{});
  // The arm starts with the tip 5 mm above the surface.
  kinematics::ArmJoints<double> q;
  core::Isometry3d T_start;
  if (arm.trocar().straightTip(surface - 0.005 * d, T_start) != Status::kOk ||
      arm.solve(T_start, 0.0, cfg.arm("left").home, q) != Status::kOk)
    throw InvalidInput("incision", "start pose unreachable");
  PatientSideArm hw(cfg.arm("left").robot, q);
  // The network: a relay on loopback, rtt/2 each way (none for the undelayed reference).
  net::UdpSocket master_sock, slave_sock;
  sim::ChannelOptions way;
  way.delay = display == Display::kUndelayed ? 0.0 : 0.5 * rtt;
  way.preserve_order = true;
  sim::UdpRelay relay(master_sock.port(), slave_sock.port(), way, way);
  net::EndpointOptions link_options;
  link_options.max_age = std::max(0.5, 2.0 * rtt);  // the relay's own delay is not staleness
  net::MasterEndpoint master_link(demoLinkKey(), 1, link_options);
  net::SlaveEndpoint slave_link(demoLinkKey(), 1, link_options);
  std::atomic<bool> stop{false};
  std::thread relay_thread([&] { relay.run(stop); });
  const Clock::time_point t0 = Clock::now();
  IncisionRun run;
  std::vector<std::pair<double, double>> slave_log;  // (t, tissue force along −d)
  // The slave: every MXT cycle, the newest target → trocar IK → MXT; the executed tip → tissue force.
  std::thread slave([&] {
    drivers::CyclePacer pacer(7.11e-3);
    Vector3d target = surface - 0.005 * d;
    std::uint64_t newest = 0;
    Vector3d last_tip = target;
    sim::Datagram dg;
    while (!stop.load()) {
      (void)pacer.wait();  // the deadlines missed: the slave thread only paces
      std::size_t n = 0;
      while (slave_sock.receive(dg.bytes.data(), dg.bytes.size(), n) == Status::kOk) {
        net::CommandMessage c;
        if (slave_link.receive(dg.bytes.data(), n, secondsSince(t0), c) != Status::kOk) {
          ++run.link_refused;
          continue;
        }
        ++run.commands;
        if (c.stamp > newest) newest = c.stamp, target = c.position;
      }
      kinematics::ArmJoints<double> next;
      core::Isometry3d T_target;
      if (arm.trocar().straightTip(target, T_target) == Status::kOk &&
          arm.solve(T_target, 0.0, q, next) == Status::kOk) {
        // Seven 1 kHz ticks per MXT cycle: the wrist servos step each, the robot's exchange once.
        for (int k = 0; k < 7; ++k) {
          kinematics::ArmJoints<double> cmd = next;
          if (hw.track(cmd) != Status::kOk) ++run.lost;
          if (k == 6) q = cmd;
        }
      }
      core::Isometry3d T = core::Isometry3d::Identity();
      fulcrum::examples::expectOk(arm.forward(q, T), "arm.forward");
      haptics::BladeState b;
      b.position = T.translation();
      b.velocity = (b.position - last_tip) / 7.11e-3;
      last_tip = b.position;
      Vector3d f = Vector3d::Zero();
      if (tissue.predict(b, f) != Status::kOk) f.setZero();
      net::ReportMessage r;
      r.echo = newest;
      r.time = secondsSince(t0);
      r.force = f;
      r.position = b.position;
      r.state = static_cast<std::uint8_t>(net::LinkState::kEngaged);
      std::size_t w = 0;
      if (slave_link.send(r, dg.bytes.data(), dg.bytes.size(), w) != Status::kOk ||
          slave_sock.sendTo(dg.bytes.data(), w, relay.slaveSidePort()) != Status::kOk)
        ++run.unsent;
      slave_log.emplace_back(r.time, -f.dot(d));
    }
  });
  // The master: 1 kHz, the scripted operator on the simulated PHANToM, the console maps it with
  // scale 0.5 (master x → the shaft direction).
  Eigen::Matrix3d R;
  R.col(0) = d;
  R.col(1) = d.unitOrthogonal();
  R.col(2) = d.cross(R.col(1));
  drivers::ConsoleOptions co;
  co.motion_scale = 0.5;
  co.master_to_world = R;
  drivers::MasterConsole console(1, {surface - 0.005 * d}, co);
  const double speed = 0.004;
  sim::SimulatedHapticDevice device(
      [&](double t) { return Vector3d(2.0 * (intent(t, duration, speed) + 0.005), 0, 0); });
  drivers::CyclePacer pacer(1e-3);
  Vector3d delayed = Vector3d::Zero(), previous_target = surface - 0.005 * d;
  std::uint64_t stamp = 0;
  sim::Datagram dg;
  for (double t = 0; t < duration; t += 1e-3) {
    (void)pacer.wait();  // the deadlines missed: the simulated device keeps its own time
    device.advance(1e-3);
    drivers::HapticState s;
    fulcrum::examples::expectOk(device.read(s), "device.read");
    int arm_index = 0;
    Vector3d target = Vector3d::Zero();
    fulcrum::examples::expectOk(console.update(0, s, arm_index, target), "console.update");
    const Vector3d v = (target - previous_target) / 1e-3;
    previous_target = target;
    net::CommandMessage c;
    c.stamp = ++stamp;
    c.time = secondsSince(t0);
    c.position = target;
    c.velocity = v;
    c.clutch = true;
    std::size_t w = 0;
    if (master_link.send(c, dg.bytes.data(), dg.bytes.size(), w) != Status::kOk ||
        master_sock.sendTo(dg.bytes.data(), w, relay.masterSidePort()) != Status::kOk)
      ++run.unsent;
    std::size_t n = 0;
    while (master_sock.receive(dg.bytes.data(), dg.bytes.size(), n) == Status::kOk) {
      net::ReportMessage r;
      if (master_link.receive(dg.bytes.data(), n, secondsSince(t0), r) != Status::kOk) {
        ++run.link_refused;
        continue;
      }
      ++run.reports;
      delayed = r.force;
      // A report before any command was applied (echo 0) pairs with nothing; a repeated or reordered
      // echo is refused by the compensator as stale, by design (it keeps the newer pairing).
      if (r.echo > 0) (void)compensator.measurement(r.echo, delayed);
    }
    haptics::BladeState b;
    b.position = target;
    b.velocity = v;
    Vector3d predicted = delayed;
    if (compensator.command(stamp, b, predicted) != Status::kOk) predicted = delayed;
    const Vector3d shown = display == Display::kPredictionOn ? predicted : delayed;
    (void)device.command(console.masterForce(shown));  // kThresholdReached: limited to the device, as meant
    const double depth = (target - surface).dot(d);
    run.master.push_back({secondsSince(t0), -shown.dot(d), 0.0, depth});
    run.peak_displayed = std::max(run.peak_displayed, -shown.dot(d));
  }
  stop = true;
  slave.join();
  relay_thread.join();
  hw.finish();
  // The tissue force at the master's sample times (slave clock = master clock here: one process).
  std::size_t j = 0;
  for (IncisionSample& m : run.master) {
    while (j + 1 < slave_log.size() && slave_log[j + 1].first <= m.t) ++j;
    m.tissue = slave_log.empty() ? 0.0 : slave_log[j].second;
    run.peak_tissue = std::max(run.peak_tissue, m.tissue);
  }
  run.refused = hw.stats().refused;
  run.missed = hw.stats().missed;
  run.mxt_cycles = hw.stats().mxt_cycles;
  return run;
}

}  // namespace

bool partA(const Options& o, std::string& report) {
  const double duration = o.quick ? 4.0 : 8.0, rtt = 0.150;
  std::ofstream csv(o.out + "/a_incision.csv");
  csv << "run,t,displayed,tissue,depth\n";
  std::vector<IncisionRun> runs;
  for (Display d : {Display::kUndelayed, Display::kPredictionOff, Display::kPredictionOn}) {
    std::printf("  part a: %s run (%.0f s in real time) ...\n", displayName(d), duration);
    std::fflush(stdout);
    runs.push_back(runIncision(d, duration, rtt));
    for (const IncisionSample& s : runs.back().master)
      csv << displayName(d) << ',' << s.t << ',' << s.displayed << ',' << s.tissue << ',' << s.depth << '\n';
  }
  // Transparency: RMS of (displayed − the slave's tissue force at the same time) per run, and the
  // displayed force's RMS difference to the undelayed run's at the same time.
  const auto rms = [](const IncisionRun& r) {
    double e = 0;
    for (const IncisionSample& s : r.master) e += (s.displayed - s.tissue) * (s.displayed - s.tissue);
    return std::sqrt(e / static_cast<double>(r.master.size()));
  };
  const auto vsReference = [&](const IncisionRun& r) {
    double e = 0;
    const std::size_t n = std::min(r.master.size(), runs[0].master.size());
    for (std::size_t i = 0; i < n; ++i) e += std::pow(r.master[i].displayed - runs[0].master[i].displayed, 2);
    return std::sqrt(e / static_cast<double>(n));
  };
  char line[640];
  std::snprintf(
      line, sizeof line,
      "(a) teleoperated incision, %.0f ms round trip over the UDP relay, MXT at 7.11 ms, scale 0.5:\n",
      rtt * 1e3);
  report += line;
  bool ok = true;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const IncisionRun& r = runs[i];
    std::snprintf(
        line, sizeof line,
        "    %-15s peak displayed %.2f N (tissue %.2f N); displayed − tissue RMS %.3f N; vs undelayed "
        "RMS %.3f N; MXT %ld cycles, %ld refused, %ld missed; sealed link %llu commands, %llu reports "
        "accepted, %llu refused, %llu unsent\n",
        displayName(static_cast<Display>(i)), r.peak_displayed, r.peak_tissue, rms(r),
        i == 0 ? 0.0 : vsReference(r), r.mxt_cycles, r.refused, r.missed,
        static_cast<unsigned long long>(r.commands), static_cast<unsigned long long>(r.reports),
        static_cast<unsigned long long>(r.link_refused), static_cast<unsigned long long>(r.unsent));
    report += line;
    ok = ok && r.lost == 0 && r.peak_tissue > 1.0 && r.link_refused == 0 && r.commands > 0 && r.reports > 0;
  }
  const bool better = vsReference(runs[2]) < vsReference(runs[1]);
  report +=
      better
          ? "    prediction brings the displayed force closer to the undelayed run's\n"
          : "    CHECK FAILED: prediction did not bring the displayed force closer to the undelayed run's\n";
  return ok && better;
}

}  // namespace fulcrum::examples::system
