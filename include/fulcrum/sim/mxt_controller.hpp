/// @file
/// The twin of a MELFA controller in real-time external control (MXT), on loopback:
/// `SimulatedMxtController` moves simulated joints under speed limits, counts TCount, holds and then
/// faults on silence, answering each packet as the controller does — what `drivers::MxtClient` is
/// tested and demonstrated against. A simulation: it never ships to a robot.
#pragma once

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <mutex>
#include <numbers>
#include <thread>

#include <Eigen/Core>

#include "fulcrum/core/finite.hpp"
#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/drivers/mxt.hpp"
#include "fulcrum/drivers/mxt_client.hpp"
#include "fulcrum/kinematics/joint_limits.hpp"
#include "fulcrum/kinematics/robots.hpp"
#include "fulcrum/net/udp.hpp"

namespace fulcrum::sim {

/// Settings of the simulated controller.
struct SimulatedMxtOptions {
  std::uint16_t port = 0;       ///< where it listens on 127.0.0.1 (0: any free port)
  double cycle = 7.11e-3;       ///< its cycle [s]
  drivers::Joints6 initial = drivers::mxtHome();  ///< joints at power-on [rad]
  kinematics::JointLimits<double, 6> limits = kinematics::makeRv6slLimits<double>();  ///< [rad]
  drivers::Joints6 max_speed = kinematics::makeRv6slRatedSpeed<double>();  ///< the servo's speed limits [rad/s]
  double fault_after = 0.5;  ///< silence that faults it [s] (before: TCount counts, the arm holds)
  kinematics::OpwParams<double> arm = kinematics::makeRv6sl<double>();  ///< for pose mode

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
  [[nodiscard]] drivers::Joints6 joints() const {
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
    std::array<std::uint8_t, drivers::kMxtPacketSize> out{};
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
      drivers::MxtPacket p;
      if (r != Status::kOk || drivers::decode(in.data(), n, p) != Status::kOk) {
        ++c_.malformed;
        continue;
      }
      if (faulted_) continue;  // out of real-time mode: silent
      ++c_.received;
      heard = true;
      tcount_ = 0;
      last_packet_ = Clock::now();
      if (p.command == static_cast<std::uint16_t>(drivers::MxtCommand::kEnd)) ended_ = true;
      if (p.command == static_cast<std::uint16_t>(drivers::MxtCommand::kMove)) apply(p);
      drivers::MxtPacket reply;
      reply.command = p.command;
      reply.recv_type = p.recv_type;
      reply.send_type = p.recv_type == static_cast<std::uint16_t>(drivers::MxtDataType::kPose) ||
                                p.recv_type == static_cast<std::uint16_t>(drivers::MxtDataType::kPulse)
                            ? p.recv_type
                            : static_cast<std::uint16_t>(drivers::MxtDataType::kJoint);
      fill(reply.send_type, reply.data);
      reply.tcount = tcount_;
      reply.ccount = p.ccount;
      drivers::encode(reply, out);
      if (socket_.sendTo(out.data(), out.size(), from) == Status::kOk) ++c_.replies;
    }
  }

  void apply(const drivers::MxtPacket& p) {
    drivers::Joints6 target = q_;
    if (p.send_type == static_cast<std::uint16_t>(drivers::MxtDataType::kJoint)) {
      const std::array<float, 8> j = drivers::unpackJoints(p.data);
      for (int i = 0; i < 6; ++i) target(i) = static_cast<double>(j[static_cast<std::size_t>(i)]);
    } else if (p.send_type == static_cast<std::uint16_t>(drivers::MxtDataType::kPose)) {
      if (drivers::jointsOfPose(o_.arm, drivers::unpackPose(p.data), target) != Status::kOk) {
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
    const drivers::Joints6 step_max = o_.max_speed * o_.cycle;
    const drivers::Joints6 step = (target - q_).cwiseMax(-step_max).cwiseMin(step_max);
    if ((step - (target - q_)).cwiseAbs().maxCoeff() > 1e-12) ++c_.clamped;
    q_ += step;
    ++c_.moves;
  }

  void fill(std::uint16_t type, drivers::MxtData& d) const {
    if (type == static_cast<std::uint16_t>(drivers::MxtDataType::kPose)) {
      drivers::MxtPose pose;
      (void)drivers::poseOfJoints(o_.arm, q_, pose);
      drivers::packPose(pose, d);
    } else if (type == static_cast<std::uint16_t>(drivers::MxtDataType::kPulse)) {
      std::array<std::int32_t, 8> pulses{};
      // 2^18 pulses per motor turn through a 1:100 gear: a nominal resolution for the twin.
      for (int i = 0; i < 6; ++i)
        pulses[static_cast<std::size_t>(i)] =
            static_cast<std::int32_t>(std::lround(q_(i) / (2 * std::numbers::pi) * 262144.0 * 100.0));
      drivers::packPulses(pulses, d);
    } else {
      std::array<float, 8> j{};
      for (int i = 0; i < 6; ++i) j[static_cast<std::size_t>(i)] = static_cast<float>(q_(i));
      drivers::packJoints(j, d);
    }
  }

  SimulatedMxtOptions o_;
  net::UdpSocket socket_;
  mutable std::mutex m_;
  drivers::Joints6 q_;
  std::uint16_t tcount_ = 0;
  bool faulted_ = false;
  bool ended_ = false;
  std::chrono::steady_clock::time_point last_packet_{};
  SimulatedMxtCounters c_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace fulcrum::sim
