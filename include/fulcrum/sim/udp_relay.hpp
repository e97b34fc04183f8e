/// @file
/// `UdpRelay`: a process (or thread) between master and slave on loopback that applies the
/// in-process `DelayChannel` impairments — delay, jitter, loss, reordering, duplication, outages — to
/// real datagrams, because this machine's kernel has no netem. A network emulator: it never ships to
/// a robot.
#pragma once

#include <poll.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "fulcrum/core/status.hpp"
#include "fulcrum/net/udp.hpp"
#include "fulcrum/sim/delay_channel.hpp"

namespace fulcrum::sim {

/// A datagram in the relay's channels.
struct Datagram {
  std::array<std::uint8_t, 256> bytes{};  ///< payload
  std::uint16_t size = 0;                 ///< bytes used
};

/// What the relay forwarded.
struct RelayStats {
  ChannelStats to_slave;   ///< master → slave direction
  ChannelStats to_master;  ///< slave → master direction
  std::uint64_t oversized = 0;      ///< datagrams too long for the relay (dropped)
};

/// A UDP relay on loopback: datagrams arriving at `masterSidePort()` go to the slave's port and those
/// at `slaveSidePort()` to the master's, each through its own `DelayChannel` (so every impairment of
/// the in-process simulations applies to real packets between two processes). `run` loops until
/// the stop flag is set; the relay's clock is steady_clock seconds since construction.
class UdpRelay {
 public:
  /// @param master_port where the master listens
  /// @param slave_port where the slave listens
  /// @param to_slave impairments master → slave
  /// @param to_master impairments slave → master
  /// @param master_side_port the port the master sends to (0: any)
  /// @param slave_side_port the port the slave sends to (0: any)
  UdpRelay(std::uint16_t master_port, std::uint16_t slave_port, const ChannelOptions& to_slave,
           const ChannelOptions& to_master, std::uint16_t master_side_port = 0,
           std::uint16_t slave_side_port = 0)
      : master_port_(master_port),
        slave_port_(slave_port),
        from_master_(master_side_port),
        from_slave_(slave_side_port),
        to_slave_(to_slave),
        to_master_(to_master),
        start_(std::chrono::steady_clock::now()) {}

  /// The port the master sends to.
  [[nodiscard]] std::uint16_t masterSidePort() const noexcept { return from_master_.port(); }
  /// The port the slave sends to.
  [[nodiscard]] std::uint16_t slaveSidePort() const noexcept { return from_slave_.port(); }
  /// Seconds since construction (the channels' clock).
  [[nodiscard]] double now() const noexcept {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  /// An outage of both directions over [start, end) of the relay's clock.
  /// @param start [s]
  /// @param end [s]
  void addOutage(double start, double end) {
    to_slave_.addOutage(start, end);
    to_master_.addOutage(start, end);
  }

  /// Forwards until `stop` is set (poll with a timeout until the next due datagram, ≤ 1 ms).
  /// @param stop set by another thread (or a signal handler) to end the loop
  void run(const std::atomic<bool>& stop) {
    std::array<pollfd, 2> fds{pollfd{from_master_.fd(), POLLIN, 0}, pollfd{from_slave_.fd(), POLLIN, 0}};
    while (!stop.load(std::memory_order_relaxed)) {
      const double next = std::min(to_slave_.nextArrival(), to_master_.nextArrival());
      const double wait_s = std::clamp(next - now(), 0.0, 1e-3);
      ::poll(fds.data(), fds.size(), static_cast<int>(std::ceil(wait_s * 1e3)));
      pump();
    }
  }
  /// One non-blocking pass: takes every waiting datagram into its channel and sends every due one.
  void pump() noexcept {
    Datagram d;
    std::size_t n = 0;
    const double t = now();
    core::Status s;
    while ((s = from_master_.receive(d.bytes.data(), d.bytes.size(), n)) != core::Status::kNotReady) {
      if (s != core::Status::kOk) {
        ++oversized_;
        continue;
      }
      d.size = static_cast<std::uint16_t>(n);
      (void)to_slave_.send(d, t);
    }
    while ((s = from_slave_.receive(d.bytes.data(), d.bytes.size(), n)) != core::Status::kNotReady) {
      if (s != core::Status::kOk) {
        ++oversized_;
        continue;
      }
      d.size = static_cast<std::uint16_t>(n);
      (void)to_master_.send(d, t);
    }
    const double t2 = now();
    while (to_slave_.receive(t2, d)) (void)from_slave_.sendTo(d.bytes.data(), d.size, slave_port_);
    while (to_master_.receive(t2, d)) (void)from_master_.sendTo(d.bytes.data(), d.size, master_port_);
  }
  /// What was forwarded (read it after `run` returned).
  [[nodiscard]] RelayStats stats() const noexcept {
    return {to_slave_.stats(), to_master_.stats(), oversized_};
  }

 private:
  std::uint16_t master_port_, slave_port_;
  net::UdpSocket from_master_, from_slave_;
  DelayChannel<Datagram> to_slave_, to_master_;
  std::chrono::steady_clock::time_point start_;
  std::uint64_t oversized_ = 0;
};

}  // namespace fulcrum::sim
