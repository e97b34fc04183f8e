/// @file
/// The PC side of MELFA real-time external control: `MxtClient` runs the controller's cycle
/// (7.11 ms on CR750-class controllers, 3.5 ms on CR800; UDP port 10000), refuses NaN, out-of-limit
/// and over-speed joint targets before they reach the wire, counts missed replies and declares the
/// link lost after a configurable number in a row. Its twin on loopback, a simulated controller, is
/// `sim::SimulatedMxtController` (fulcrum/sim/mxt_controller.hpp).
///
/// Setup (constructors) may throw `InvalidInput`; every cycle call is `noexcept`, allocates nothing
/// and returns a status.
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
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
  [[nodiscard]] Status connect() noexcept {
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
  [[nodiscard]] Status moveJoints(const Joints6& q) noexcept {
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
  [[nodiscard]] Status hold() noexcept {
    if (!connected_) return Status::kNotReady;
    if (link_lost_) return Status::kLinkLost;
    return exchange(MxtCommand::kMove, target_);
  }

  /// Ends real-time control (Command 255); the client must `connect` again afterwards.
  /// @return `kOk` when the controller acknowledged
  [[nodiscard]] Status end() noexcept {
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

  [[nodiscard]] Status exchange(MxtCommand command, const Joints6& q) noexcept {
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

}  // namespace fulcrum::drivers
