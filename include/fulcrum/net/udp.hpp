/// @file
/// UDP on loopback for the teleoperation link: a non-blocking socket (the impairing relay between two
/// such sockets is `sim::UdpRelay`). POSIX sockets; setup throws, sending and receiving return a
/// status.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/status.hpp"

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
  [[nodiscard]] core::Status sendTo(const std::uint8_t* data, std::size_t size, std::uint16_t port) noexcept {
    const sockaddr_in a = loopback(port);
    const ssize_t n = ::sendto(fd_, data, size, 0, reinterpret_cast<const sockaddr*>(&a), sizeof a);
    return n == static_cast<ssize_t>(size) ? core::Status::kOk : core::Status::kLinkLost;
  }
  /// Sends a datagram to an IPv4 endpoint (see `endpoint`).
  /// @param data bytes
  /// @param size their number
  /// @param to destination
  /// @return `kLinkLost` if the kernel refused it
  [[nodiscard]] core::Status sendTo(const std::uint8_t* data, std::size_t size, const sockaddr_in& to) noexcept {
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
  [[nodiscard]] core::Status receive(std::uint8_t* out, std::size_t capacity, std::size_t& size,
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

}  // namespace fulcrum::net
