/// @file
/// UDP on loopback for the teleoperation link: a non-blocking socket, and `UdpRelay`, a process (or
/// thread) between master and slave that applies the in-process `haptics::DelayChannel` impairments
/// — delay, jitter, loss, reordering, duplication, outages — to real datagrams, because this
/// machine's kernel has no netem. POSIX sockets; setup throws, sending and receiving return a status.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/haptics/delay_channel.hpp"

namespace fulcrum::net {

/// A bound, non-blocking IPv4 UDP socket on 127.0.0.1.
class UdpSocket {
 public:
  /// @param port local port (0: any free port)
  /// @param receive_buffer SO_RCVBUF request [bytes]
  /// @param any_interface bind 0.0.0.0 (to reach hardware on a LAN) instead of 127.0.0.1
  /// @throws InvalidInput naming the call that failed
  explicit UdpSocket(std::uint16_t port = 0, int receive_buffer = 4 << 20, bool any_interface = false) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd_ < 0) throw InvalidInput("socket", std::strerror(errno));
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &receive_buffer, sizeof receive_buffer);
    sockaddr_in a = loopback(port);
    if (any_interface) a.sin_addr.s_addr = htonl(INADDR_ANY);
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
      const std::string why = std::strerror(errno);
      ::close(fd_);
      throw InvalidInput(
          std::string("bind to ") + (any_interface ? "0.0.0.0:" : "127.0.0.1:") + std::to_string(port), why);
    }
    socklen_t len = sizeof a;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
  }
  ~UdpSocket() {
    if (fd_ >= 0) ::close(fd_);
  }
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  /// Sends a datagram to 127.0.0.1:`port`.
  /// @param data bytes
  /// @param size their number
  /// @param port destination port
  /// @return `kLinkLost` if the kernel refused it (buffer full, no route)
  core::Status sendTo(const std::uint8_t* data, std::size_t size, std::uint16_t port) noexcept {
    const sockaddr_in a = loopback(port);
    const ssize_t n = ::sendto(fd_, data, size, 0, reinterpret_cast<const sockaddr*>(&a), sizeof a);
    return n == static_cast<ssize_t>(size) ? core::Status::kOk : core::Status::kLinkLost;
  }
  /// Sends a datagram to an IPv4 endpoint (see `endpoint`).
  /// @param data bytes
  /// @param size their number
  /// @param to destination
  /// @return `kLinkLost` if the kernel refused it
  core::Status sendTo(const std::uint8_t* data, std::size_t size, const sockaddr_in& to) noexcept {
    const ssize_t n = ::sendto(fd_, data, size, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
    return n == static_cast<ssize_t>(size) ? core::Status::kOk : core::Status::kLinkLost;
  }
  /// An IPv4 endpoint from dotted-quad text.
  /// @param host e.g. "192.168.0.20"
  /// @param port destination port
  /// @return the address
  /// @throws InvalidInput for text that is not a dotted-quad IPv4 address
  static sockaddr_in endpoint(const std::string& host, std::uint16_t port) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    if (::inet_pton(AF_INET, host.c_str(), &a.sin_addr) != 1) {
      throw InvalidInput("host '" + host + "'", "is not an IPv4 address (dotted quad)");
    }
    return a;
  }
  /// Receives one datagram if one is waiting.
  /// @param out buffer
  /// @param capacity its size (a longer datagram is truncated, and reported as `kMalformed`)
  /// @param[out] size bytes received
  /// @param[out] from_port the sender's port (optional)
  /// @return `kNotReady` when nothing is waiting
  core::Status receive(std::uint8_t* out, std::size_t capacity, std::size_t& size,
                       std::uint16_t* from_port = nullptr) noexcept {
    sockaddr_in a{};
    socklen_t len = sizeof a;
    const ssize_t n = ::recvfrom(fd_, out, capacity, MSG_TRUNC, reinterpret_cast<sockaddr*>(&a), &len);
    if (n < 0) return core::Status::kNotReady;
    if (from_port != nullptr) *from_port = ntohs(a.sin_port);
    if (static_cast<std::size_t>(n) > capacity) return core::Status::kMalformed;
    size = static_cast<std::size_t>(n);
    return core::Status::kOk;
  }
  /// Waits up to `timeout_ms` for a datagram.
  /// @param timeout_ms [ms] (0: poll)
  /// @return true if one is waiting
  bool wait(int timeout_ms) noexcept {
    pollfd p{fd_, POLLIN, 0};
    return ::poll(&p, 1, timeout_ms) > 0;
  }
  /// The bound port.
  [[nodiscard]] std::uint16_t port() const noexcept { return port_; }
  /// The descriptor.
  [[nodiscard]] int fd() const noexcept { return fd_; }

 private:
  static sockaddr_in loopback(std::uint16_t port) noexcept {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    return a;
  }
  int fd_ = -1;
  std::uint16_t port_ = 0;
};

/// A datagram in the relay's channels.
struct Datagram {
  std::array<std::uint8_t, 256> bytes{};  ///< payload
  std::uint16_t size = 0;                 ///< bytes used
};

/// What the relay forwarded.
struct RelayStats {
  haptics::ChannelStats to_slave;   ///< master → slave direction
  haptics::ChannelStats to_master;  ///< slave → master direction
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
  UdpRelay(std::uint16_t master_port, std::uint16_t slave_port, const haptics::ChannelOptions& to_slave,
           const haptics::ChannelOptions& to_master, std::uint16_t master_side_port = 0,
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
  UdpSocket from_master_, from_slave_;
  haptics::DelayChannel<Datagram> to_slave_, to_master_;
  std::chrono::steady_clock::time_point start_;
  std::uint64_t oversized_ = 0;
};

}  // namespace fulcrum::net
