/// @file
/// The PC side of MELFA real-time external control: `MxtClient` runs the controller's cycle
/// (7.11 ms on CR750-class controllers, 3.5 ms on CR800; UDP port 10000), refuses NaN, out-of-limit
/// and over-speed joint targets before they reach the wire, counts missed replies and declares the
/// link lost after a configurable number in a row. `SimulatedMxtController` is its twin on
/// loopback: simulated joints under speed limits, TCount, hold and then fault on silence.
///
/// Setup (constructors) may throw `InvalidInput`; every cycle call is `noexcept`, allocates nothing
/// and returns a status.
#pragma once

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <mutex>
#include <numbers>
#include <string>
#include <thread>

#include <Eigen/Core>

#include "fulcrum/core/finite.hpp"
#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/drivers/mxt.hpp"
#include "fulcrum/kinematics/joint_limits.hpp"
#include "fulcrum/kinematics/robots.hpp"
#include "fulcrum/net/udp.hpp"

namespace fulcrum::drivers {

/// Six joint values [rad] or [rad/s].
using Joints6 = Eigen::Matrix<double, 6, 1>;

/// The controller's default home: J3 = 90°, J5 = 90°, the others 0 (structural flags 7); the RV-6SL
/// model's `RobotModel::home`.
[[nodiscard]] inline Joints6 mxtHome() { return kinematics::makeMelfaHome<double>(); }

/// Client settings.
struct MxtClientOptions {
  std::string host = "127.0.0.1";  ///< the controller's IPv4 address
  std::uint16_t port = 10000;      ///< the controller's real-time port
  std::uint16_t local_port = 0;    ///< this side's port (0: any)
  double cycle = 7.11e-3;          ///< controller cycle [s] (CR750: 7.11 ms, CR800: 3.5 ms)
  double reply_timeout = 0.0;      ///< how long a cycle waits for the reply [s] (0: one cycle)
  int max_missed = 10;             ///< replies missed in a row before the link is declared lost
  /// Joint limits the targets must respect [rad] (default: the RV-6SL's).
  kinematics::JointLimits<double, 6> limits = kinematics::makeRv6slLimits<double>();
  Joints6 max_speed = kinematics::makeRv6slRatedSpeed<double>();  ///< rated joint speeds [rad/s]
  double speed_fraction = 1.0;  ///< a target's step may reach this fraction of max_speed·cycle

  /// The settings for an arm: its limits and rated speeds, the rest as default.
  /// @param robot the arm's model (`ArmConfig::robot`)
  [[nodiscard]] static MxtClientOptions forRobot(const kinematics::RobotModel& robot) {
    MxtClientOptions o;
    o.limits = robot.limits;
    o.max_speed = robot.rated_speed;
    return o;
  }
};

/// What the client did.
struct MxtClientCounters {
  long sent = 0;       ///< packets sent
  long replies = 0;    ///< valid replies matched to their packet
  long missed = 0;     ///< cycles whose reply did not come in time
  long refused = 0;    ///< targets refused (NaN, limits, speed), each answered with a hold
  long malformed = 0;  ///< datagrams that failed `decode`
  long stale = 0;      ///< valid replies to an older packet (CCount mismatch), ignored
};

/// The PC side of MXT joint-mode control.
class MxtClient {
 public:
  /// @param options settings
  /// @throws InvalidInput for a malformed host, non-positive cycle or counts, bad limits or speeds
  explicit MxtClient(const MxtClientOptions& options)
      : o_(validated(options)),
        socket_(o_.local_port, 1 << 20, o_.host != "127.0.0.1"),
        to_(net::UdpSocket::endpoint(o_.host, o_.port)) {}

  /// Opens the exchange: no-motion packets until the controller answers with its joints (up to
  /// `max_missed` cycles); the answer becomes the first target (the arm holds).
  /// @return `kOk`, or `kLinkLost` if the controller never answered
  Status connect() noexcept {
    link_lost_ = false;
    consecutive_missed_ = 0;
    for (int i = 0; i < o_.max_missed; ++i) {
      if (exchange(MxtCommand::kNone, target_) == Status::kOk) {
        target_ = feedback_;
        connected_ = true;
        return Status::kOk;
      }
    }
    link_lost_ = true;
    return Status::kLinkLost;
  }

  /// One cycle in joint mode: checks the target, sends it, waits for the reply.
  /// A refused target (non-finite, outside the limits, or a step from the last sent target larger
  /// than `speed_fraction`·max_speed·cycle on any joint) is never sent: the cycle sends the last
  /// valid target again (the arm holds) and returns the refusal.
  /// @param q target joints [rad]
  /// @return `kOk`; `kNonFiniteInput`, `kOutOfRange` (limits), `kStepTooLarge` (speed) for a refused
  ///         target; `kNotConverged` for a missed reply; `kLinkLost` once `max_missed` replies were
  ///         missed in a row (nothing is sent any more until `connect`); `kNotReady` before `connect`
  Status moveJoints(const Joints6& q) noexcept {
    if (!connected_) return Status::kNotReady;
    if (link_lost_) return Status::kLinkLost;
    const Status check = admissible(q);
    if (check != Status::kOk) {
      ++counters_.refused;
      const Status s = exchange(MxtCommand::kMove, target_);
      return s == Status::kLinkLost ? s : check;
    }
    target_ = q;
    return exchange(MxtCommand::kMove, target_);
  }

  /// One cycle holding the last target.
  /// @return as `moveJoints`
  Status hold() noexcept {
    if (!connected_) return Status::kNotReady;
    if (link_lost_) return Status::kLinkLost;
    return exchange(MxtCommand::kMove, target_);
  }

  /// Ends real-time control (Command 255); the client must `connect` again afterwards.
  /// @return `kOk` when the controller acknowledged
  Status end() noexcept {
    if (!connected_) return Status::kNotReady;
    const Status s = exchange(MxtCommand::kEnd, target_);
    connected_ = false;
    return s;
  }

  /// Checks a target without sending it.
  /// @param q target joints [rad]
  /// @return `kOk`, `kNonFiniteInput`, `kOutOfRange` or `kStepTooLarge`
  [[nodiscard]] Status admissible(const Joints6& q) const noexcept {
    if (!core::allFinite(q)) return Status::kNonFiniteInput;
    if (!o_.limits.contains(q)) return Status::kOutOfRange;
    const Joints6 step_max = o_.speed_fraction * o_.cycle * o_.max_speed;
    if (((q - target_).cwiseAbs().array() > step_max.array()).any()) return Status::kStepTooLarge;
    return Status::kOk;
  }

  /// The joints the controller reported last [rad].
  [[nodiscard]] const Joints6& feedback() const noexcept { return feedback_; }
  /// The last target sent [rad].
  [[nodiscard]] const Joints6& target() const noexcept { return target_; }
  /// The controller's TCount in its last reply (its cycles without communication).
  [[nodiscard]] std::uint16_t controllerTCount() const noexcept { return tcount_; }
  /// True once `max_missed` replies were missed in a row.
  [[nodiscard]] bool linkLost() const noexcept { return link_lost_; }
  /// Replies missed in a row now.
  [[nodiscard]] int consecutiveMissed() const noexcept { return consecutive_missed_; }
  /// What the client did.
  [[nodiscard]] const MxtClientCounters& counters() const noexcept { return counters_; }
  /// The settings.
  [[nodiscard]] const MxtClientOptions& options() const noexcept { return o_; }
  /// This side's UDP port.
  [[nodiscard]] std::uint16_t localPort() const noexcept { return socket_.port(); }

 private:
  static MxtClientOptions validated(const MxtClientOptions& o) {
    if (!(o.cycle > 0 && std::isfinite(o.cycle)))
      throw InvalidInput("MxtClientOptions.cycle", "must be positive");
    if (!(o.reply_timeout >= 0 && std::isfinite(o.reply_timeout)))
      throw InvalidInput("MxtClientOptions.reply_timeout", "must be finite and not negative");
    if (o.max_missed < 1) throw InvalidInput("MxtClientOptions.max_missed", "must be at least 1");
    if (!core::allFinite(o.limits.lower, o.limits.upper) ||
        !(o.limits.lower.array() <= o.limits.upper.array()).all())
      throw InvalidInput("MxtClientOptions.limits", "must be finite with lower <= upper");
    if (!core::allFinite(o.max_speed) || !(o.max_speed.array() > 0).all())
      throw InvalidInput("MxtClientOptions.max_speed", "must be finite and positive");
    if (!(o.speed_fraction > 0 && o.speed_fraction <= 1))
      throw InvalidInput("MxtClientOptions.speed_fraction", "must lie in (0, 1]");
    return o;
  }

  Status exchange(MxtCommand command, const Joints6& q) noexcept {
    MxtPacket p;
    p.command = static_cast<std::uint16_t>(command);
    p.send_type =
        static_cast<std::uint16_t>(command == MxtCommand::kMove ? MxtDataType::kJoint : MxtDataType::kNone);
    p.recv_type = static_cast<std::uint16_t>(MxtDataType::kJoint);
    std::array<float, 8> j{};
    for (int i = 0; i < 6; ++i) j[static_cast<std::size_t>(i)] = static_cast<float>(q(i));
    if (command == MxtCommand::kMove) packJoints(j, p.data);
    p.ccount = ++ccount_;
    encode(p, wire_);
    (void)socket_.sendTo(wire_.data(), wire_.size(), to_);
    ++counters_.sent;
    const double timeout = o_.reply_timeout > 0 ? o_.reply_timeout : o_.cycle;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
    for (;;) {
      std::size_t n = 0;
      const Status r = socket_.receive(in_.data(), in_.size(), n);
      if (r == Status::kOk || r == Status::kMalformed) {
        MxtPacket reply;
        if (r != Status::kOk || decode(in_.data(), n, reply) != Status::kOk ||
            reply.send_type != static_cast<std::uint16_t>(MxtDataType::kJoint)) {
          ++counters_.malformed;
          continue;
        }
        if (reply.ccount != ccount_) {
          ++counters_.stale;
          continue;
        }
        const std::array<float, 8> fb = unpackJoints(reply.data);
        for (int i = 0; i < 6; ++i) feedback_(i) = static_cast<double>(fb[static_cast<std::size_t>(i)]);
        tcount_ = reply.tcount;
        ++counters_.replies;
        consecutive_missed_ = 0;
        return Status::kOk;
      }
      const auto now = std::chrono::steady_clock::now();
      if (now >= deadline) break;
      const double left_ms = std::chrono::duration<double, std::milli>(deadline - now).count();
      (void)socket_.wait(static_cast<int>(std::ceil(left_ms)));
    }
    ++counters_.missed;
    if (++consecutive_missed_ >= o_.max_missed) {
      link_lost_ = true;
      return Status::kLinkLost;
    }
    return Status::kNotConverged;
  }

  MxtClientOptions o_;
  net::UdpSocket socket_;
  sockaddr_in to_;
  std::array<std::uint8_t, kMxtPacketSize> wire_{};
  std::array<std::uint8_t, 256> in_{};
  Joints6 target_ = Joints6::Zero();
  Joints6 feedback_ = Joints6::Zero();
  std::uint32_t ccount_ = 0;
  std::uint16_t tcount_ = 0;
  int consecutive_missed_ = 0;
  bool connected_ = false;
  bool link_lost_ = false;
  MxtClientCounters counters_;
};

/// Sleeps to fixed-period deadlines (the cycle of a real-time loop).
class CyclePacer {
 public:
  /// @param period [s]
  explicit CyclePacer(double period)
      : period_(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
            std::chrono::duration<double>(period))),
        next_(std::chrono::steady_clock::now() + period_) {}
  /// Sleeps until the next deadline; a late caller skips the deadlines it missed.
  /// @return the deadlines missed (0 when on time)
  long wait() noexcept {
    const auto now = std::chrono::steady_clock::now();
    long late = 0;
    while (next_ < now) {
      next_ += period_;
      ++late;
    }
    std::this_thread::sleep_until(next_);
    next_ += period_;
    return late;
  }

 private:
  std::chrono::steady_clock::duration period_;
  std::chrono::steady_clock::time_point next_;
};

// ---------------------------------------------------------------------------------------------

/// Settings of the simulated controller.
struct SimulatedMxtOptions {
  std::uint16_t port = 0;       ///< where it listens on 127.0.0.1 (0: any free port)
  double cycle = 7.11e-3;       ///< its cycle [s]
  Joints6 initial = mxtHome();  ///< joints at power-on [rad]
  kinematics::JointLimits<double, 6> limits = kinematics::makeRv6slLimits<double>();  ///< [rad]
  Joints6 max_speed = kinematics::makeRv6slRatedSpeed<double>();  ///< the servo's speed limits [rad/s]
  double fault_after = 0.5;  ///< silence that faults it [s] (before: TCount counts, the arm holds)
  kinematics::OpwParameters<double> arm = kinematics::makeRv6sl<double>();  ///< for pose mode

  /// The twin of an arm: its geometry, limits, rated speeds and home (power-on joints).
  /// @param robot the arm's model (`ArmConfig::robot`)
  [[nodiscard]] static SimulatedMxtOptions forRobot(const kinematics::RobotModel& robot) {
    SimulatedMxtOptions o;
    o.initial = robot.home;
    o.limits = robot.limits;
    o.max_speed = robot.rated_speed;
    o.arm = robot.geometry;
    return o;
  }
};

/// What the simulated controller saw.
struct SimulatedMxtCounters {
  long received = 0;      ///< valid packets
  long malformed = 0;     ///< refused datagrams
  long moves = 0;         ///< move commands applied
  long clamped = 0;       ///< moves limited by the speed limits
  long out_of_limit = 0;  ///< moves refused for the joint limits (the arm held)
  long replies = 0;       ///< replies sent
};

/// A MELFA controller in MXT mode on loopback, on its own thread: each move (joint or pose target)
/// moves the simulated joints towards the target by at most max_speed·cycle per joint; every cycle
/// without a packet increments TCount (the arm holds its last target); a silence of `fault_after`
/// faults it — it stops answering, as a real controller leaves real-time mode on a communication
/// error — until `reset`. Each valid packet is answered with the current joints (or pose, or
/// pulses: RecvType), TCount and the packet's CCount.
class SimulatedMxtController {
 public:
  /// @param options settings
  /// @throws InvalidInput for a bad cycle, fault time, limits, speeds, or an initial pose outside
  ///         the limits; or if the port cannot be bound
  explicit SimulatedMxtController(const SimulatedMxtOptions& options)
      : o_(validated(options)), socket_(o_.port) {
    q_ = o_.initial;
  }
  ~SimulatedMxtController() { stop(); }
  SimulatedMxtController(const SimulatedMxtController&) = delete;
  SimulatedMxtController& operator=(const SimulatedMxtController&) = delete;

  /// Starts the controller's thread.
  void start() {
    if (thread_.joinable()) return;
    stop_ = false;
    thread_ = std::thread([this] { run(); });
  }
  /// Stops it (joins the thread).
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  /// Clears a fault (the operator's reset); TCount restarts at 0.
  void reset() {
    const std::lock_guard<std::mutex> lock(m_);
    faulted_ = false;
    tcount_ = 0;
    last_packet_ = std::chrono::steady_clock::now();
  }
  /// The port it listens on.
  [[nodiscard]] std::uint16_t port() const noexcept { return socket_.port(); }
  /// True after a silence of `fault_after`.
  [[nodiscard]] bool faulted() const {
    const std::lock_guard<std::mutex> lock(m_);
    return faulted_;
  }
  /// Current joints [rad].
  [[nodiscard]] Joints6 joints() const {
    const std::lock_guard<std::mutex> lock(m_);
    return q_;
  }
  /// Current TCount.
  [[nodiscard]] std::uint16_t tcount() const {
    const std::lock_guard<std::mutex> lock(m_);
    return tcount_;
  }
  /// The counters.
  [[nodiscard]] SimulatedMxtCounters counters() const {
    const std::lock_guard<std::mutex> lock(m_);
    return c_;
  }
  /// True once a Command 255 (end) arrived.
  [[nodiscard]] bool ended() const {
    const std::lock_guard<std::mutex> lock(m_);
    return ended_;
  }

 private:
  static SimulatedMxtOptions validated(const SimulatedMxtOptions& o) {
    if (!(o.cycle > 0 && std::isfinite(o.cycle)))
      throw InvalidInput("SimulatedMxtOptions.cycle", "must be positive");
    if (!(o.fault_after > o.cycle && std::isfinite(o.fault_after)))
      throw InvalidInput("SimulatedMxtOptions.fault_after", "must be finite and longer than a cycle");
    if (!core::allFinite(o.max_speed) || !(o.max_speed.array() > 0).all())
      throw InvalidInput("SimulatedMxtOptions.max_speed", "must be finite and positive");
    if (!core::allFinite(o.initial) || !o.limits.contains(o.initial))
      throw InvalidInput("SimulatedMxtOptions.initial", "must be finite and inside the limits");
    return o;
  }

  void run() {
    using Clock = std::chrono::steady_clock;
    const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o_.cycle));
    auto next_tick = Clock::now() + period;
    {
      const std::lock_guard<std::mutex> lock(m_);
      last_packet_ = Clock::now();
    }
    bool heard = false;  // a packet this cycle
    std::array<std::uint8_t, 256> in{};
    std::array<std::uint8_t, kMxtPacketSize> out{};
    while (!stop_.load(std::memory_order_relaxed)) {
      const auto now = Clock::now();
      if (now >= next_tick) {
        next_tick += period;
        const std::lock_guard<std::mutex> lock(m_);
        if (!heard && !faulted_) {
          if (tcount_ < 0xFFFF) ++tcount_;
          if (std::chrono::duration<double>(now - last_packet_).count() >= o_.fault_after) faulted_ = true;
        }
        heard = false;
        continue;
      }
      const double wait_ms = std::chrono::duration<double, std::milli>(next_tick - now).count();
      if (!socket_.wait(std::max(1, static_cast<int>(std::ceil(wait_ms))))) continue;
      std::size_t n = 0;
      std::uint16_t from = 0;
      const Status r = socket_.receive(in.data(), in.size(), n, &from);
      if (r == Status::kNotReady) continue;
      const std::lock_guard<std::mutex> lock(m_);
      MxtPacket p;
      if (r != Status::kOk || decode(in.data(), n, p) != Status::kOk) {
        ++c_.malformed;
        continue;
      }
      if (faulted_) continue;  // out of real-time mode: silent
      ++c_.received;
      heard = true;
      tcount_ = 0;
      last_packet_ = Clock::now();
      if (p.command == static_cast<std::uint16_t>(MxtCommand::kEnd)) ended_ = true;
      if (p.command == static_cast<std::uint16_t>(MxtCommand::kMove)) apply(p);
      MxtPacket reply;
      reply.command = p.command;
      reply.recv_type = p.recv_type;
      reply.send_type = p.recv_type == static_cast<std::uint16_t>(MxtDataType::kPose) ||
                                p.recv_type == static_cast<std::uint16_t>(MxtDataType::kPulse)
                            ? p.recv_type
                            : static_cast<std::uint16_t>(MxtDataType::kJoint);
      fill(reply.send_type, reply.data);
      reply.tcount = tcount_;
      reply.ccount = p.ccount;
      encode(reply, out);
      if (socket_.sendTo(out.data(), out.size(), from) == Status::kOk) ++c_.replies;
    }
  }

  void apply(const MxtPacket& p) {
    Joints6 target = q_;
    if (p.send_type == static_cast<std::uint16_t>(MxtDataType::kJoint)) {
      const std::array<float, 8> j = unpackJoints(p.data);
      for (int i = 0; i < 6; ++i) target(i) = static_cast<double>(j[static_cast<std::size_t>(i)]);
    } else if (p.send_type == static_cast<std::uint16_t>(MxtDataType::kPose)) {
      if (jointsOfPose(o_.arm, unpackPose(p.data), target) != Status::kOk) {
        ++c_.out_of_limit;
        return;
      }
    } else {
      return;  // pulses and monitor types are not simulated as targets
    }
    if (!o_.limits.contains(target)) {
      ++c_.out_of_limit;
      return;
    }
    const Joints6 step_max = o_.max_speed * o_.cycle;
    const Joints6 step = (target - q_).cwiseMax(-step_max).cwiseMin(step_max);
    if ((step - (target - q_)).cwiseAbs().maxCoeff() > 1e-12) ++c_.clamped;
    q_ += step;
    ++c_.moves;
  }

  void fill(std::uint16_t type, MxtData& d) const {
    if (type == static_cast<std::uint16_t>(MxtDataType::kPose)) {
      MxtPose pose;
      (void)poseOfJoints(o_.arm, q_, pose);
      packPose(pose, d);
    } else if (type == static_cast<std::uint16_t>(MxtDataType::kPulse)) {
      std::array<std::int32_t, 8> pulses{};
      // 2^18 pulses per motor turn through a 1:100 gear: a nominal resolution for the twin.
      for (int i = 0; i < 6; ++i)
        pulses[static_cast<std::size_t>(i)] =
            static_cast<std::int32_t>(std::lround(q_(i) / (2 * std::numbers::pi) * 262144.0 * 100.0));
      packPulses(pulses, d);
    } else {
      std::array<float, 8> j{};
      for (int i = 0; i < 6; ++i) j[static_cast<std::size_t>(i)] = static_cast<float>(q_(i));
      packJoints(j, d);
    }
  }

  SimulatedMxtOptions o_;
  net::UdpSocket socket_;
  mutable std::mutex m_;
  Joints6 q_;
  std::uint16_t tcount_ = 0;
  bool faulted_ = false;
  bool ended_ = false;
  std::chrono::steady_clock::time_point last_packet_{};
  SimulatedMxtCounters c_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace fulcrum::drivers
