// fulcrum-demo part (a): the teleoperated incision over a delayed link (see demo_main.cpp).
//
// The operator presses the scalpel into the tissue until it pierces, draws it 15 mm along the
// surface (eq. 23: the force grows with the cut length), withdraws, and hands the master over to
// another arm with the foot switch. The slave's tissue is the two-stage model with the cutting
// parameters of eq. (23) and the contact stiffness K* of an XFEM body that is cut live, 60 times a
// second, as the blade advances (as in fulcrum-incision); the master's local model uses ε, τ, m g
// identified by batch least squares from a calibration cut on the same tissue type. Master and slave
// talk through the sealed link (`net::MasterEndpoint`/`SlaveEndpoint`) over the UDP relay.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <mutex>
#include <numbers>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <fulcrum/drivers.hpp>
#include <fulcrum/fem.hpp>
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

// The tissue's true eq. (23) parameters (ε [N/m], τ [N·s/m²], m g [N]) and rupture threshold [N].
constexpr haptics::IncisionForceParams<double> kTrueCutting{150.0, 4000.0, 0.2};
constexpr double kRuptureForce = 2.5;
constexpr double kNormalStiffness = 600.0;  // K*'s normal entry [N/m] (the body's E is scaled to it)

// The calibration cut: eq. (23) identified by batch least squares from a cut on the same tissue
// type — 4 s at 1 kHz, the speed varied 2–8 mm/s, 5 % force noise.
haptics::IncisionFit<double> calibrate(unsigned seed) {
  const haptics::IncisionForceModel<double> truth(kTrueCutting, 0.0);
  std::mt19937_64 rng(seed * 7919U + 5U);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<haptics::IncisionSample<double>> samples;
  double r = 0.0;
  for (int k = 0; k < 4000; ++k) {
    const double t = 1e-3 * k, speed = 0.005 + 0.003 * std::sin(std::numbers::pi * t);
    r += speed * 1e-3;
    double f = 0.0;
    expectOk(truth.force(r, speed, f), "eq. (23)");
    samples.push_back({r, speed, f * (1.0 + 0.05 * noise(rng))});
  }
  return haptics::identifyIncisionForce(samples, 0.0);
}

// The tissue block on the slave side: an XFEM body cut live by the blade. Body frame: x along the
// cut direction, y across it, z the outward normal; the block spans 40 × 24 × 14 mm (2 mm
// elements) with its top face through the surface point, the blade entering 10 mm from its x = 0
// end, 1.5 mm off the mid-plane (a cut through a plane of nodes would be degenerate). The side faces
// are retracted 0.8 mm each, so the cut opens.
class LiveTissue {
 public:
  LiveTissue(const Vector3d& surface, const Vector3d& normal, const Vector3d& cut_direction)
      : s_(surface), n_(normal), t_(cut_direction), l_(normal.cross(cut_direction)),
        mesh_(fem::makeBox(20, 12, 7, Vector3d(0.040, 0.024, 0.014), fem::TetPattern::kSix)) {
    std::vector<int> fixed, left, right;
    const Vector3d entry = toBody(surface);
    double best = 1e9;
    for (int i = 0; i < mesh_.nodeCount(); ++i) {
      const Vector3d& x = mesh_.nodes[static_cast<std::size_t>(i)];
      if (x.z() < 1e-9) {
        fixed.push_back(i);
      } else if (x.y() < 1e-9) {
        left.push_back(i);
      } else if (x.y() > 0.024 - 1e-9) {
        right.push_back(i);
      }
      if (x.y() > 1e-9 && x.y() < 0.024 - 1e-9 && (x - entry).norm() < best) best = (x - entry).norm(), contact_ = i;
    }
    // The retractors hold the side faces; the scalpel's indentation is the two-stage model's (K* of
    // this body), so the body only has to be cut.
    prescribed_ = left;
    prescribed_.insert(prescribed_.end(), right.begin(), right.end());
    left_count_ = left.size();
    fem::BodyOptions o;
    o.material = fem::Material{6.0e3, 0.45, 1.0e3};  // soft tissue: E = 6 kPa, nearly incompressible
    o.rayleigh_alpha = 2.0;
    o.rayleigh_beta = 0.002;
    o.dt = 1.0 / 60.0;
    o.contact_groups.assign(prescribed_.size(), 0);  // the left (0) and right (1) retractors
    std::fill(o.contact_groups.begin() + static_cast<std::ptrdiff_t>(left.size()), o.contact_groups.end(), 1);
    // K* is linear in E: one static body gives the scale that puts its normal entry at kNormalStiffness.
    fem::BodyOptions probe = o;
    probe.scheme = fem::TimeScheme::kStatic;
    probe.contact_groups.clear();
    const fem::XfemBody<> unit(mesh_, fixed, {contact_}, probe);
    const double scale = kNormalStiffness / unit.contactStiffness()(2, 2);
    o.material.youngs_modulus *= scale;
    body_ = std::make_unique<fem::XfemBody<>>(mesh_, fixed, prescribed_, o);
    // K* in the world frame, from the scalpel's 3×3 block of the body's condensed stiffness.
    Eigen::Matrix3d R;
    R << t_, l_, n_;
    const Eigen::Matrix3d k_body = unit.contactStiffness() * scale;
    k_world_ = R * k_body * R.transpose();
    k_world_ = 0.5 * (k_world_ + k_world_.transpose());
    u_ = Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(prescribed_.size()));
  }

  /// The scalpel's condensed contact stiffness in the world frame [N/m].
  [[nodiscard]] const Eigen::Matrix3d& contactStiffness() const noexcept { return k_world_; }

  /// One deformation step (60 Hz): the retractors' ramp and, once the blade has pierced, a blade
  /// segment wherever it advanced 0.5 mm along the cut.
  void step(double t, const Vector3d& blade, bool pierced) {
    const double ramp = std::min(1.0, t / 0.5);
    for (std::size_t n = 0; n < prescribed_.size(); ++n)
      u_(3 * static_cast<Eigen::Index>(n) + 1) = (n < left_count_ ? -0.0008 : 0.0008) * ramp;
    const Vector3d b = toBody(blade);
    constexpr double kTop = 0.014;
    // The executed tip, as it is: it wanders ~1e-5 m off the incision's plane (fem's classification
    // takes such sweeps since this demo found that it did not).
    if (pierced && b.z() < kTop && (cut_segments_ == 0 || b.x() > last_cut_x_ + 5e-4)) {
      blade_.addBladeSegment(b, Vector3d(b.x(), b.y(), kTop + 0.01));
      if (cut_segments_ == 0) first_cut_x_ = b.x();
      last_cut_x_ = b.x();
      ++cut_segments_;
      (void)body_->cut(blade_);  // the change it made: the figures read the body itself
    }
    if (body_->step(u_) != Status::kOk) ++failed_steps_;
    ++steps_;
  }
  /// Length of the cut along the surface so far [m].
  [[nodiscard]] double cutLength() const noexcept { return cut_segments_ > 1 ? last_cut_x_ - first_cut_x_ : 0.0; }
  [[nodiscard]] int cutElements() const noexcept { return body_->enrichment().cutElementCount(); }
  [[nodiscard]] int steps() const noexcept { return steps_; }
  [[nodiscard]] int failedSteps() const noexcept { return failed_steps_; }
  /// The body's final state, for the figure.
  void writeVtu(const std::string& path) const {
    fem::writeVtu(path, mesh_, &body_->enrichment(), body_->displacement(), body_->enrichedDisplacement());
  }
  /// The body-frame x of the cut's middle [m] (where the figure takes its section).
  [[nodiscard]] double cutMiddle() const noexcept { return 0.5 * (first_cut_x_ + last_cut_x_); }

 private:
  [[nodiscard]] Vector3d toBody(const Vector3d& p) const {
    const Vector3d d = p - s_;
    return Vector3d(d.dot(t_) + 0.010, d.dot(l_) + 0.0135, d.dot(n_) + 0.014);
  }
  Vector3d s_, n_, t_, l_;
  fem::TetMesh mesh_;
  std::vector<int> prescribed_;
  std::size_t left_count_ = 0;
  int contact_ = 0;
  std::unique_ptr<fem::XfemBody<>> body_;
  Eigen::Matrix3d k_world_;
  Eigen::VectorXd u_;
  fem::CutSurface blade_;
  double first_cut_x_ = 0.0, last_cut_x_ = 0.0;
  int cut_segments_ = 0, steps_ = 0, failed_steps_ = 0;
};

struct IncisionSample {
  double t, displayed, tissue, depth, lateral, cut;
};
struct IncisionRun {
  std::vector<IncisionSample> master;  // 1 kHz, master clock
  double peak_displayed = 0, peak_tissue = 0, free_air = 0, cut_length = 0, xfem_cut = 0;
  int cut_elements = 0, xfem_steps = 0, xfem_failed = 0;
  long refused = 0, missed = 0, mxt_cycles = 0, lost = 0;
  // The link: packets each end authenticated and accepted, refused (forged, replayed, stale,
  // malformed), and datagrams the socket did not take.
  std::uint64_t commands = 0, reports = 0, link_refused = 0, unsent = 0;
  // The foot switch: when, and how far each arm's target moved afterwards [m].
  double handover_t = -1, held_arm_moved = 0, new_arm_moved = 0;
  double section_x = 0;
  double rebased_at = -1;  // when the reports' rupture re-based the master's model [s] (−1: never)
};

// The operator's intent in tool space (depth along the shaft below the surface, lateral along the
// cut direction) [m]: press in at `press` m/s towards 9 mm (the operator's hand gives under the
// tissue's force until it pierces), cut 16 or 20 mm along the surface (the XFEM body counts an
// element as cut once it lies about an element's diagonal behind both ends of the cut), withdraw,
// hand over.
struct Timeline {
  double press_speed, cut_speed, cut_time, t_in, t_cut_end, t_out_end, t_handover, duration;
};
Timeline timeline(double duration) {
  Timeline tl{};
  tl.duration = duration;
  const bool quick = duration < 6.0;
  tl.press_speed = quick ? 0.008 : 0.004;
  tl.cut_time = quick ? 1.6 : 4.0;
  tl.cut_speed = quick ? 0.010 : 0.005;
  tl.t_in = 0.014 / tl.press_speed + 0.3;  // from 5 mm above to 9 mm deep (the hand gives), then pierced
  tl.t_cut_end = tl.t_in + tl.cut_time;
  tl.t_out_end = tl.t_cut_end + 0.85;
  tl.t_handover = tl.t_out_end + 0.2;
  return tl;
}
void intent(const Timeline& tl, double t, double& depth, double& lateral) {
  if (t < tl.t_in) {
    depth = std::min(0.009, -0.005 + tl.press_speed * t);
    lateral = 0.0;
  } else if (t < tl.t_cut_end) {
    depth = 0.009;
    lateral = tl.cut_speed * (t - tl.t_in);
  } else {
    lateral = tl.cut_speed * tl.cut_time;
    depth = std::max(-0.005, 0.009 - 0.017 * (t - tl.t_cut_end));
    if (t > tl.t_handover) lateral += 0.01 * std::min(0.5, t - tl.t_handover);  // driving the other arm
  }
}

IncisionRun runIncision(Display display, double duration, double rtt, const haptics::IncisionFit<double>& fit,
                        bool with_vtu, const std::string& vtu_path) {
  const kinematics::SystemConfig cfg = kinematics::SystemConfig::paperDefault();
  const kinematics::Arm<double> arm = cfg.makeArm("left");
  const Vector3d f0 = arm.trocar().p_world_fulcrum;
  const Vector3d d = cfg.arm("left").port_axis;  // into the body
  const Vector3d surface = f0 + 0.07 * d;
  const Vector3d cut_dir = d.unitOrthogonal();  // the incision runs across the shaft
  LiveTissue body(surface, -d, cut_dir);
  // The true tissue (K* of the body, eq. 23's true parameters) and the master's model of it: K* 20 %
  // too soft, the rupture 10 % late (so the master learns of the piercing from the reports: a CUSUM
  // on the residual re-bases it), eq. (23) as identified by the calibration cut.
  haptics::IncisionPredictorParams truth;
  truth.surface_point = surface;
  truth.normal = -d;
  truth.contact_stiffness = body.contactStiffness();
  truth.rupture_force = kRuptureForce;
  truth.cutting = kTrueCutting;
  truth.cut_direction = cut_dir;
  haptics::IncisionPredictorParams model = truth;
  model.contact_stiffness *= 0.8;
  model.rupture_force *= 1.1;
  model.cutting = fit.params;
  haptics::IncisionForcePredictor tissue(truth);
  haptics::DelayCompensator<haptics::IncisionForcePredictor> compensator(haptics::IncisionForcePredictor(model),
                                                                         haptics::CompensatorOptions{});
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
  std::vector<std::pair<double, Vector3d>> slave_log;  // (t, tissue force on the blade)
  std::vector<double> cut_log;                         // the cut length (eq. 23's r) per slave cycle
  // The blade as the deformation thread sees it (the newest executed tip, whether it pierced).
  std::mutex blade_mutex;
  Vector3d blade_tip = surface - 0.005 * d;
  bool pierced = false;
  // The deformation thread: the XFEM body at 60 Hz, cut as the blade advances.
  std::thread deformation([&] {
    drivers::CyclePacer pacer(1.0 / 60.0);
    while (!stop.load()) {
      (void)pacer.wait();  // the deadlines missed: the body steps at its own rate
      Vector3d b;
      bool p = false;
      {
        const std::lock_guard<std::mutex> lock(blade_mutex);
        b = blade_tip;
        p = pierced;
      }
      body.step(secondsSince(t0), b, p);
    }
  });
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
      expectOk(arm.forward(q, T), "arm.forward");
      haptics::BladeState b;
      b.position = T.translation();
      b.velocity = (b.position - last_tip) / 7.11e-3;
      last_tip = b.position;
      Vector3d f = Vector3d::Zero();
      if (tissue.predict(b, f) != Status::kOk) f.setZero();
      const haptics::IncisionStage stage = tissue.stage();
      {
        const std::lock_guard<std::mutex> lock(blade_mutex);
        blade_tip = b.position;
        pierced = pierced || stage == haptics::IncisionStage::kRupture || stage == haptics::IncisionStage::kCutting ||
                  stage == haptics::IncisionStage::kWithdrawal;
      }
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
      slave_log.emplace_back(r.time, f);
      cut_log.push_back(tissue.cutLength());
    }
  });
  // The master: 1 kHz, the scripted operator on the simulated PHANToM; the console maps it with
  // scale 0.5 (master x → the shaft direction, master y → the cut direction) to the left arm, and a
  // second arm waits for the foot switch.
  Eigen::Matrix3d R;
  R.col(0) = d;
  R.col(1) = cut_dir;
  R.col(2) = d.cross(cut_dir);
  drivers::ConsoleOptions co;
  co.motion_scale = 0.5;
  co.master_to_world = R;
  const kinematics::Arm<double> other = cfg.makeArm("right");
  const Vector3d other_tip = other.trocar().p_world_fulcrum + 0.05 * cfg.arm("right").port_axis;
  drivers::MasterConsole console(1, {surface - 0.005 * d, other_tip}, co);
  const Timeline tl = timeline(duration);
  sim::SimulatedHapticDevice device([&](double t) {
    double depth = 0, lateral = 0;
    intent(tl, t, depth, lateral);
    return Vector3d(2.0 * (depth + 0.005), 2.0 * lateral, 0);
  });
  drivers::CyclePacer pacer(1e-3);
  Vector3d delayed = Vector3d::Zero(), previous_target = surface - 0.005 * d;
  Vector3d held_at_handover = Vector3d::Zero(), other_at_handover = Vector3d::Zero();
  std::uint64_t stamp = 0;
  haptics::CusumDetector rupture_test;
  sim::Datagram dg;
  for (double t = 0; t < duration; t += 1e-3) {
    (void)pacer.wait();  // the deadlines missed: the simulated device keeps its own time
    device.advance(1e-3);
    drivers::HapticState s;
    expectOk(device.read(s), "device.read");
    if (run.handover_t < 0 && t >= tl.t_handover) {  // the foot switch: the master goes to the other arm
      expectOk(console.assign(0, 1), "console.assign");
      run.handover_t = t;
      held_at_handover = console.target(0);
      other_at_handover = console.target(1);
    }
    int arm_index = 0;
    Vector3d master_target = Vector3d::Zero();
    expectOk(console.update(0, s, arm_index, master_target), "console.update");
    const Vector3d target = console.target(0);  // the left arm's target (held after the hand-over)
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
      if (r.echo > 0 && compensator.measurement(r.echo, delayed) == Status::kOk &&
          compensator.model().stage() == haptics::IncisionStage::kIndentation) {
        // The rupture seen in the reports: the normal force fell far below the model's for the same
        // command. A CUSUM on the normalised residual re-bases the model to cutting at once.
        const double predicted_normal = compensator.lastMatchedPrediction().dot(-d);
        const double z = compensator.lastResidual().dot(-d) / (0.05 + 0.2 * std::abs(predicted_normal));
        if (rupture_test.update(z) == haptics::CusumDetector::Change::kDown) {
          haptics::BladeState now;
          now.position = previous_target;
          if (compensator.model().rebaseRupture(now) == Status::kOk) {
            compensator.resetCorrection();
            if (run.rebased_at < 0) run.rebased_at = t;
          }
        }
      }
    }
    haptics::BladeState b;
    b.position = target;
    b.velocity = v;
    Vector3d predicted = delayed;
    if (compensator.command(stamp, b, predicted) != Status::kOk) predicted = delayed;
    Vector3d shown = display == Display::kPredictionOn ? predicted : delayed;
    if (arm_index != 0) shown.setZero();  // after the hand-over this master feels the other (free) arm
    (void)device.command(console.masterForce(shown));  // kThresholdReached: limited to the device, as meant
    const double depth = (target - surface).dot(d), lateral = (target - surface).dot(cut_dir);
    run.master.push_back({secondsSince(t0), shown.norm(), 0.0, depth, lateral, 0.0});
    run.peak_displayed = std::max(run.peak_displayed, shown.norm());
    if (depth < -5e-4) run.free_air = std::max(run.free_air, shown.norm());
  }
  run.held_arm_moved = (console.target(0) - held_at_handover).norm();
  run.new_arm_moved = (console.target(1) - other_at_handover).norm();
  stop = true;
  slave.join();
  deformation.join();
  relay_thread.join();
  hw.finish();
  // The tissue force at the master's sample times (slave clock = master clock here: one process).
  std::size_t j = 0;
  for (IncisionSample& m : run.master) {
    while (j + 1 < slave_log.size() && slave_log[j + 1].first <= m.t) ++j;
    m.tissue = slave_log.empty() ? 0.0 : slave_log[j].second.norm();
    m.cut = cut_log.empty() ? 0.0 : cut_log[j];
    run.peak_tissue = std::max(run.peak_tissue, m.tissue);
  }
  run.cut_length = cut_log.empty() ? 0.0 : *std::max_element(cut_log.begin(), cut_log.end());
  run.xfem_cut = body.cutLength();
  run.cut_elements = body.cutElements();
  run.xfem_steps = body.steps();
  run.xfem_failed = body.failedSteps();
  run.section_x = body.cutMiddle();
  if (with_vtu) body.writeVtu(vtu_path);
  run.refused = hw.stats().refused;
  run.missed = hw.stats().missed;
  run.mxt_cycles = hw.stats().mxt_cycles;
  return run;
}

}  // namespace

bool partA(const Options& o, std::string& report) {
  const double duration = o.quick ? 5.0 : 10.0, rtt = 0.150;
  const haptics::IncisionFit<double> fit = calibrate(o.seed);
  std::ofstream csv(o.out + "/a_incision.csv");
  csv << "run,t,displayed,tissue,depth,lateral,cut\n";
  std::vector<IncisionRun> runs;
  for (Display d : {Display::kUndelayed, Display::kPredictionOff, Display::kPredictionOn}) {
    std::printf("  part a: %s run (%.0f s in real time) ...\n", displayName(d), duration);
    std::fflush(stdout);
    runs.push_back(runIncision(d, duration, rtt, fit, d == Display::kPredictionOn, o.out + "/a_incision.vtu"));
    for (const IncisionSample& s : runs.back().master)
      csv << displayName(d) << ',' << s.t << ',' << s.displayed << ',' << s.tissue << ',' << s.depth << ','
          << s.lateral << ',' << s.cut << '\n';
  }
  std::ofstream(o.out + "/a_incision_section.txt") << runs.back().section_x << '\n';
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
  char line[900];
  std::snprintf(line, sizeof line,
                "(a) teleoperated incision, %.0f ms round trip over the UDP relay, MXT at 7.11 ms, scale 0.5:\n"
                "    eq. (23) identified from a calibration cut: eps %.1f N/m (true %.0f), tau %.0f N s/m^2 "
                "(true %.0f), m g %.3f N (true %.1f)\n",
                rtt * 1e3, fit.params.stiffness, kTrueCutting.stiffness, fit.params.friction, kTrueCutting.friction, fit.params.weight,
                kTrueCutting.weight);
  report += line;
  bool ok = true;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const IncisionRun& r = runs[i];
    std::snprintf(
        line, sizeof line,
        "    %-15s peak displayed %.2f N (tissue %.2f N); displayed - tissue RMS %.3f N; vs undelayed RMS %.3f N; "
        "free-air force %.3f N; cut %.1f mm (XFEM: %.1f mm, %d cut elements, %d steps at 60 Hz, %d failed); MXT %ld "
        "cycles, %ld refused, %ld missed; sealed link %llu commands, %llu reports accepted, %llu refused, %llu unsent\n",
        displayName(static_cast<Display>(i)), r.peak_displayed, r.peak_tissue, rms(r), i == 0 ? 0.0 : vsReference(r),
        r.free_air, 1e3 * r.cut_length, 1e3 * r.xfem_cut, r.cut_elements, r.xfem_steps, r.xfem_failed, r.mxt_cycles,
        r.refused, r.missed, static_cast<unsigned long long>(r.commands), static_cast<unsigned long long>(r.reports),
        static_cast<unsigned long long>(r.link_refused), static_cast<unsigned long long>(r.unsent));
    report += line;
    ok = ok && r.lost == 0 && r.peak_tissue > 1.0 && r.link_refused == 0 && r.commands > 0 && r.reports > 0 &&
         r.cut_length > 0.005 && r.cut_elements > 0 && r.xfem_failed == 0;
  }
  const IncisionRun& on = runs[2];
  if (on.rebased_at >= 0) {
    std::snprintf(line, sizeof line,
                  "    prediction on: the delayed reports' force drop (CUSUM on the normalised residual) re-based the "
                  "master's model to cutting at %.2f s\n",
                  on.rebased_at);
  } else {
    std::snprintf(line, sizeof line, "    prediction on: the master's model pierced by itself (no re-base needed)\n");
  }
  report += line;
  std::snprintf(line, sizeof line,
                "    foot switch at %.2f s: the master went to the right arm (its target then moved %.1f mm with the "
                "master); the left arm held its target (moved %.3f mm)\n",
                on.handover_t, 1e3 * on.new_arm_moved, 1e3 * on.held_arm_moved);
  report += line;
  ok = ok && on.handover_t > 0 && on.held_arm_moved == 0.0;
  const bool better = vsReference(runs[2]) < vsReference(runs[1]);
  report +=
      better
          ? "    prediction brings the displayed force closer to the undelayed run's\n"
          : "    CHECK FAILED: prediction did not bring the displayed force closer to the undelayed run's\n";
  return ok && better;
}

}  // namespace fulcrum::examples::system
