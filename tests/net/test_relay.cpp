// 10^5 sealed commands through the UDP relay on loopback (a real socket pair and the relay on its own
// thread) with 5 % loss, jitter that reorders, duplication and reordering, plus injected forgeries,
// replays of captured packets and bit-flipped copies: nothing forged, replayed or corrupted is
// accepted, every accepted command is one that was sent, and nothing crashes.
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "fulcrum/net.hpp"
#include "fulcrum/sim/udp_relay.hpp"
#include "test_support.hpp"

namespace fulcrum::net {
namespace {

using sim::RelayStats;
using sim::UdpRelay;

using core::Status;

TEST(RelayTest, HundredThousandPacketsWithAttacks) {
  constexpr std::uint64_t kPackets = 100000;
  Key key{};
  for (std::size_t i = 0; i < key.size(); ++i) key[i] = static_cast<std::uint8_t>(31 * i + 5);
  UdpSocket master_socket, slave_socket;
  sim::ChannelOptions ch;
  ch.delay = 0.002;
  ch.jitter = 0.5;
  ch.loss = 0.05;
  ch.duplicate = 0.02;
  ch.reorder = 0.02;
  ch.reorder_lag = 0.003;
  ch.capacity = 1 << 16;
  ch.seed = test::kSeed;
  UdpRelay relay(master_socket.port(), slave_socket.port(), ch, ch);
  std::atomic<bool> stop{false};
  std::thread relay_thread([&] { relay.run(stop); });

  MasterEndpoint master(key, 1, EndpointOptions{10.0, 10.0});
  SlaveEndpoint slave(key, 1, EndpointOptions{10.0, 10.0});
  std::mt19937_64 rng(test::kSeed);
  std::vector<std::uint8_t> accepted(kPackets + 1, 0);
  std::uint64_t received = 0, bad_content = 0, duplicates_accepted = 0, newest = 0;
  std::vector<std::array<std::uint8_t, 128>> captured;
  std::uint64_t forged_sent = 0, replays_sent = 0, flips_sent = 0;
  const auto drain = [&] {
    std::array<std::uint8_t, 256> in{};
    std::size_t n = 0;
    while (slave_socket.receive(in.data(), in.size(), n) == Status::kOk) {
      ++received;
      CommandMessage c;
      if (slave.receive(in.data(), n, 0.0, c) != Status::kOk) continue;
      // Accepted: it must be exactly what the master sent under that stamp.
      if (c.stamp == 0 || c.stamp > kPackets || c.position.z() != 1e-6 * static_cast<double>(c.stamp) ||
          !c.clutch) {
        ++bad_content;
        continue;
      }
      duplicates_accepted += accepted[c.stamp];
      accepted[c.stamp] = 1;
      newest = std::max(newest, c.stamp);
    }
  };
  std::array<std::uint8_t, 128> out{};
  std::size_t n = 0;
  for (std::uint64_t k = 1; k <= kPackets; ++k) {
    CommandMessage c;
    c.stamp = k;
    c.position.z() = 1e-6 * static_cast<double>(k);
    c.clutch = true;
    ASSERT_EQ(master.send(c, out.data(), out.size(), n), Status::kOk);
    (void)master_socket.sendTo(out.data(), n, relay.masterSidePort());
    if (k % 97 == 0) captured.push_back(out);
    const std::uint64_t r = rng() % 100;
    if (r < 2) {  // a forgery: fresh-looking header, random body
      auto f = out;
      const std::uint64_t seq = k + 1 + rng() % 50;
      std::memcpy(f.data() + 4, &seq, 8);
      for (std::size_t i = PacketLayout::kHeader; i < n; ++i) f[i] = static_cast<std::uint8_t>(rng());
      (void)master_socket.sendTo(f.data(), n, relay.masterSidePort());
      ++forged_sent;
    } else if (r < 4 && !captured.empty()) {  // a replay of a captured packet
      (void)master_socket.sendTo(captured[rng() % captured.size()].data(), n, relay.masterSidePort());
      ++replays_sent;
    } else if (r < 6) {  // a bit flip of this packet
      auto f = out;
      f[rng() % n] ^= static_cast<std::uint8_t>(1U << (rng() % 8));
      (void)master_socket.sendTo(f.data(), n, relay.masterSidePort());
      ++flips_sent;
    }
    if (k % 64 == 0) {
      drain();
      std::this_thread::sleep_for(std::chrono::microseconds(200));  // pace: the relay's buffers are finite
      // Back-pressure: on a loaded machine the sender runs in bursts while the relay's delays are in
      // time, so a delayed packet can fall more than the 1024-packet replay window behind and be
      // refused as too old — right, but not what this test counts. Keep at most 256 packets in
      // flight (waiting at most 50 ms per pause).
      const auto cap = std::chrono::steady_clock::now() + std::chrono::milliseconds(50);
      while (newest + 256 < k && std::chrono::steady_clock::now() < cap) {
        slave_socket.wait(1);
        drain();
      }
    }
  }
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(200);
  while (std::chrono::steady_clock::now() < until) {
    slave_socket.wait(5);
    drain();
  }
  stop = true;
  relay_thread.join();

  const RelayStats rs = relay.stats();
  const OpenerCounters& oc = slave.openerCounters();
  std::uint64_t unique = 0;
  for (std::uint8_t a : accepted) unique += a;
  std::printf(
      "relay: %llu in, %llu lost, %llu duplicated, %llu reordered; slave received %llu, accepted %llu "
      "unique; "
      "rejected: %llu auth, %llu replayed, %llu too old, %llu malformed; injected %llu forged, %llu replays, "
      "%llu flips\n",
      static_cast<unsigned long long>(rs.to_slave.sent), static_cast<unsigned long long>(rs.to_slave.lost),
      static_cast<unsigned long long>(rs.to_slave.duplicated),
      static_cast<unsigned long long>(rs.to_slave.reordered), static_cast<unsigned long long>(received),
      static_cast<unsigned long long>(unique), static_cast<unsigned long long>(oc.rejected_auth),
      static_cast<unsigned long long>(oc.replayed), static_cast<unsigned long long>(oc.too_old),
      static_cast<unsigned long long>(oc.malformed), static_cast<unsigned long long>(forged_sent),
      static_cast<unsigned long long>(replays_sent), static_cast<unsigned long long>(flips_sent));
  EXPECT_EQ(bad_content, 0U);          // nothing accepted that was not sent
  EXPECT_EQ(duplicates_accepted, 0U);  // no stamp accepted twice (duplicates, replays)
  EXPECT_EQ(oc.accepted, unique);
  // Every authentic packet the relay delivered was accepted once; the rest is accounted for.
  EXPECT_EQ(oc.accepted + oc.rejected_auth + oc.replayed + oc.too_old + oc.malformed +
                slave.counters().wrong_size + slave.counters().invalid_content,
            received);
  // Most packets got through (5 % loss each, plus a little kernel loss at most).
  EXPECT_GT(unique, kPackets * 90 / 100);
  EXPECT_GT(oc.rejected_auth + oc.malformed, 0U);
  EXPECT_GT(oc.replayed + oc.too_old, 0U);
}

}  // namespace
}  // namespace fulcrum::net
