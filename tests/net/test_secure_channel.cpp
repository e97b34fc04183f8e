// The sealed teleoperation packets: round trips, the nonce as sequence number, one key per direction;
// every forged, corrupted (each byte, each bit of a packet), replayed or too old packet refused and
// counted; content checks (non-finite, stale, future-dated, unknown flags); no allocation.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "allocation_guard.hpp"
#include "fulcrum/net.hpp"
#include "test_support.hpp"

namespace fulcrum::net {
namespace {

using core::Status;

Key testKey(std::uint8_t salt) {
  Key k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(i * 7 + salt);
  return k;
}

CommandMessage command(std::uint64_t stamp, double time) {
  CommandMessage c;
  c.stamp = stamp;
  c.time = time;
  c.position = Eigen::Vector3d(0.01, -0.02, 0.1 + 1e-6 * static_cast<double>(stamp));
  c.velocity = Eigen::Vector3d(0.001, 0.0, -0.002);
  c.grip = 0.3;
  c.clutch = true;
  return c;
}

TEST(SecureChannelTest, RoundTripAndEachDirectionHasItsOwnKey) {
  MasterEndpoint master(testKey(1), 7);
  SlaveEndpoint slave(testKey(1), 7);
  std::array<std::uint8_t, 256> buf{};
  std::size_t n = 0;
  ASSERT_EQ(master.send(command(1, 1.0), buf.data(), buf.size(), n), Status::kOk);
  EXPECT_EQ(n, MasterEndpoint::kSendSize);
  CommandMessage got;
  ASSERT_EQ(slave.receive(buf.data(), n, 1.0, got), Status::kOk);
  EXPECT_EQ(got.stamp, 1U);
  EXPECT_EQ(got.position, command(1, 1.0).position);
  EXPECT_TRUE(got.clutch);
  EXPECT_FALSE(got.estop);
  ReportMessage r;
  r.echo = 1;
  r.time = 1.001;
  r.force = Eigen::Vector3d(0.1, 0.2, 2.5);
  r.state = static_cast<std::uint8_t>(LinkState::kEngaged);
  ASSERT_EQ(slave.send(r, buf.data(), buf.size(), n), Status::kOk);
  ReportMessage back;
  ASSERT_EQ(master.receive(buf.data(), n, 1.001, back), Status::kOk);
  EXPECT_EQ(back.force, r.force);
  // A packet sealed for one direction does not open in the other (different key and nonce space),
  // nor under another session's or link's key.
  ASSERT_EQ(master.send(command(2, 1.0), buf.data(), buf.size(), n), Status::kOk);
  SlaveEndpoint other_session(testKey(1), 8), other_key(testKey(2), 7);
  EXPECT_EQ(other_session.receive(buf.data(), n, 1.0, got), Status::kAuthenticationFailed);
  EXPECT_EQ(other_key.receive(buf.data(), n, 1.0, got), Status::kAuthenticationFailed);
  const Key a = deriveDirectionKey(testKey(1), 7, Direction::kMasterToSlave),
            b = deriveDirectionKey(testKey(1), 7, Direction::kSlaveToMaster);
  EXPECT_NE(a, b);
  // The nonce is the sequence number: the header carries it in clear and it increases by one.
  std::uint64_t seq = 0;
  std::memcpy(&seq, buf.data() + 4, 8);
  EXPECT_EQ(seq, 2U);
}

TEST(SecureChannelTest, EveryBitFlipIsRejected) {
  MasterEndpoint master(testKey(3), 1);
  SlaveEndpoint slave(testKey(3), 1);
  std::array<std::uint8_t, 256> buf{};
  std::size_t n = 0;
  ASSERT_EQ(master.send(command(1, 0.0), buf.data(), buf.size(), n), Status::kOk);
  int rejected = 0;
  for (std::size_t byte = 0; byte < n; ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      auto copy = buf;
      copy[byte] ^= static_cast<std::uint8_t>(1U << bit);
      CommandMessage got;
      const Status s = slave.receive(copy.data(), n, 0.0, got);
      EXPECT_NE(s, Status::kOk) << byte << ":" << bit;
      rejected += s != Status::kOk;
    }
  }
  EXPECT_EQ(rejected, static_cast<int>(8 * n));
  // The original still opens: corrupted copies did not move the replay window.
  CommandMessage got;
  EXPECT_EQ(slave.receive(buf.data(), n, 0.0, got), Status::kOk);
  EXPECT_EQ(slave.openerCounters().accepted, 1U);
  EXPECT_GT(slave.openerCounters().rejected_auth, 0U);
  EXPECT_GT(slave.openerCounters().malformed, 0U);  // flips in the magic, version or direction byte
}

TEST(SecureChannelTest, ForgeriesReplaysAndOldPacketsAreCounted) {
  MasterEndpoint master(testKey(4), 2);
  SlaveEndpoint slave(testKey(4), 2);
  std::mt19937_64 rng(test::kSeed);
  std::vector<std::array<std::uint8_t, 256>> sent;
  std::array<std::uint8_t, 256> buf{};
  std::size_t n = 0;
  for (std::uint64_t k = 1; k <= 3000; ++k) {
    ASSERT_EQ(master.send(command(k, 0.0), buf.data(), buf.size(), n), Status::kOk);
    sent.push_back(buf);
  }
  CommandMessage got;
  // Deliver in a shuffled order inside windows of 500 (reordering within the replay window).
  std::vector<std::size_t> order(sent.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  for (std::size_t b = 0; b < order.size(); b += 500)
    std::shuffle(order.begin() + static_cast<long>(b), order.begin() + static_cast<long>(b + 500), rng);
  for (std::size_t i : order) ASSERT_EQ(slave.receive(sent[i].data(), n, 0.0, got), Status::kOk) << i;
  // Replays: each already accepted.
  for (std::size_t i = 2500; i < 3000; ++i)
    EXPECT_EQ(slave.receive(sent[i].data(), n, 0.0, got), Status::kReplayed);
  // Older than the 1024-packet window.
  for (std::size_t i = 0; i < 100; ++i)
    EXPECT_EQ(slave.receive(sent[i].data(), n, 0.0, got), Status::kReplayed);
  // Forgeries: a valid header with a fresh sequence number and random ciphertext and tag.
  for (int f = 0; f < 1000; ++f) {
    auto forged = sent.back();
    const std::uint64_t seq = 3001 + static_cast<std::uint64_t>(f);
    std::memcpy(forged.data() + 4, &seq, 8);
    for (std::size_t i = PacketLayout::kHeader; i < n; ++i) forged[i] = static_cast<std::uint8_t>(rng());
    EXPECT_EQ(slave.receive(forged.data(), n, 0.0, got), Status::kAuthenticationFailed);
  }
  // Wrong length, and the wrong direction's header.
  EXPECT_EQ(slave.receive(sent[5].data(), n - 1, 0.0, got), Status::kMalformed);
  const OpenerCounters& c = slave.openerCounters();
  EXPECT_EQ(c.accepted, 3000U);
  EXPECT_EQ(c.replayed, 500U);
  EXPECT_EQ(c.too_old, 100U);
  EXPECT_EQ(c.rejected_auth, 1000U);
  EXPECT_EQ(slave.counters().wrong_size, 1U);
}

TEST(SecureChannelTest, ContentIsChecked) {
  MasterEndpoint master(testKey(5), 3);
  SlaveEndpoint slave(testKey(5), 3, EndpointOptions{0.5, 0.005});
  std::array<std::uint8_t, 256> buf{};
  std::size_t n = 0;
  CommandMessage got = command(99, 0.0);
  const CommandMessage held = got;
  CommandMessage bad = command(1, 10.0);
  bad.position.x() = NAN;
  ASSERT_EQ(master.send(bad, buf.data(), buf.size(), n), Status::kOk);
  EXPECT_EQ(slave.receive(buf.data(), n, 10.0, got), Status::kNonFiniteInput);
  ASSERT_EQ(master.send(command(2, 10.1), buf.data(), buf.size(), n), Status::kOk);  // from the future
  EXPECT_EQ(slave.receive(buf.data(), n, 10.0, got), Status::kInvalidArgument);
  ASSERT_EQ(master.send(command(3, 9.0), buf.data(), buf.size(), n), Status::kOk);  // 1 s old
  EXPECT_EQ(slave.receive(buf.data(), n, 10.0, got), Status::kStale);
  EXPECT_EQ(got.stamp, held.stamp);
  EXPECT_EQ(slave.counters().invalid_content, 1U);
  EXPECT_EQ(slave.counters().future, 1U);
  EXPECT_EQ(slave.counters().stale, 1U);
  // Unknown flag bits are malformed even when authentic.
  PacketSealer sealer(deriveDirectionKey(testKey(5), 3, Direction::kMasterToSlave),
                      Direction::kMasterToSlave);
  std::array<std::uint8_t, Wire<CommandMessage>::kSize> plain{};
  Wire<CommandMessage>::encode(command(4, 10.0), plain.data());
  plain[72] = 0x80;
  // The endpoint's own sealer has used sequence numbers 1–3; this one starts at 1 too, so skip ahead.
  for (int i = 0; i < 3; ++i)
    ASSERT_EQ(sealer.seal(1, plain.data(), plain.size(), buf.data(), buf.size(), n), Status::kOk);
  ASSERT_EQ(sealer.seal(1, plain.data(), plain.size(), buf.data(), buf.size(), n), Status::kOk);
  EXPECT_EQ(slave.receive(buf.data(), n, 10.0, got), Status::kMalformed);
  EXPECT_THROW(SlaveEndpoint(testKey(5), 3, EndpointOptions{0.0, 0.0}), InvalidInput);
}

TEST(SecureChannelTest, MessageBytesAreTheDocumentedLittleEndianLayout) {
  // Pinned bytes, so the format is the same on every host (core::wire writes by shifts).
  CommandMessage c;
  c.stamp = 0x0102030405060708ULL;
  c.time = 1.0;
  c.position = Eigen::Vector3d(-2.5, 0, 0);
  c.grip = 1.0;
  c.estop = true;
  std::array<std::uint8_t, Wire<CommandMessage>::kSize> b{};
  Wire<CommandMessage>::encode(c, b.data());
  const std::array<std::uint8_t, 8> stamp{8, 7, 6, 5, 4, 3, 2, 1}, one{0, 0, 0, 0, 0, 0, 0xF0, 0x3F},
      minus_2_5{0, 0, 0, 0, 0, 0, 0x04, 0xC0};
  EXPECT_TRUE(std::equal(stamp.begin(), stamp.end(), b.begin()));
  EXPECT_TRUE(std::equal(one.begin(), one.end(), b.begin() + 8));
  EXPECT_TRUE(std::equal(minus_2_5.begin(), minus_2_5.end(), b.begin() + 16));
  EXPECT_TRUE(std::equal(one.begin(), one.end(), b.begin() + 64));
  EXPECT_EQ(b[72], 2);
  CommandMessage back;
  ASSERT_EQ(Wire<CommandMessage>::decode(b.data(), back), Status::kOk);
  EXPECT_EQ(back.stamp, c.stamp);
  EXPECT_EQ(back.position, c.position);
  EXPECT_TRUE(back.estop);
  // The sealed header carries the sequence number least significant byte first.
  PacketSealer sealer(deriveDirectionKey(testKey(6), 1, Direction::kMasterToSlave), Direction::kMasterToSlave);
  std::array<std::uint8_t, 128> packet{};
  std::size_t n = 0;
  ASSERT_EQ(sealer.seal(1, b.data(), b.size(), packet.data(), packet.size(), n), Status::kOk);
  EXPECT_EQ(packet[4], 1);
  for (int i = 5; i < 12; ++i) EXPECT_EQ(packet[static_cast<std::size_t>(i)], 0) << i;
}

TEST(SecureChannelTest, RefusalsLeaveEveryOutputUntouched) {
  // Issue 23: a replay used to leave its decrypted bytes in `payload`; a NaN clock made both
  // freshness comparisons false, so any authentic packet was accepted (and its number spent).
  const Key k = deriveDirectionKey(testKey(4), 9, Direction::kMasterToSlave);
  PacketSealer sealer(k, Direction::kMasterToSlave);
  PacketOpener opener(k, Direction::kMasterToSlave);
  const std::array<std::uint8_t, 5> secret{1, 2, 3, 4, 5};
  std::array<std::uint8_t, 64> packet{};
  std::size_t n = 0;
  ASSERT_EQ(sealer.seal(2, secret.data(), secret.size(), packet.data(), packet.size(), n), Status::kOk);
  std::array<std::uint8_t, 16> payload{};
  std::size_t written = 0;
  std::uint8_t kind = 0;
  std::uint64_t seq = 0;
  ASSERT_EQ(opener.open(packet.data(), n, payload.data(), payload.size(), written, kind, seq), Status::kOk);
  EXPECT_EQ(written, 5U);
  payload.fill(0xA5);
  written = 99;
  kind = 42;
  seq = 1234;
  EXPECT_EQ(opener.open(packet.data(), n, payload.data(), payload.size(), written, kind, seq), Status::kReplayed);
  for (const std::uint8_t v : payload) EXPECT_EQ(v, 0xA5);
  EXPECT_EQ(written, 99U);
  EXPECT_EQ(kind, 42);
  EXPECT_EQ(seq, 1234U);
  packet[20] ^= 1U;  // forged
  EXPECT_EQ(opener.open(packet.data(), n, payload.data(), payload.size(), written, kind, seq),
            Status::kAuthenticationFailed);
  for (const std::uint8_t v : payload) EXPECT_EQ(v, 0xA5);

  MasterEndpoint master(testKey(5), 3);
  SlaveEndpoint slave(testKey(5), 3);
  std::array<std::uint8_t, 256> buf{};
  ASSERT_EQ(master.send(command(1, -1e9), buf.data(), buf.size(), n), Status::kOk);
  CommandMessage got;
  got.stamp = 77;
  for (const double now : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity()}) {
    EXPECT_EQ(slave.receive(buf.data(), n, now, got), Status::kNonFiniteInput);
    EXPECT_EQ(got.stamp, 77U);
  }
  EXPECT_EQ(slave.openerCounters().accepted, 0U) << "not opened: the sequence number is not spent";
  ASSERT_EQ(master.send(command(2, 1.0), buf.data(), buf.size(), n), Status::kOk);
  EXPECT_EQ(slave.receive(buf.data(), n, 1.0, got), Status::kOk);
  EXPECT_EQ(got.stamp, 2U);
}

TEST(SecureChannelTest, SealAndOpenAllocateNothing) {
  MasterEndpoint master(testKey(6), 4);
  SlaveEndpoint slave(testKey(6), 4);
  std::array<std::uint8_t, 256> buf{};
  std::size_t n = 0;
  CommandMessage got;
  int ok = 0;
  FULCRUM_EXPECT_NO_ALLOCATION(for (std::uint64_t k = 1; k <= 1000; ++k) {
    (void)master.send(command(k, 0.0), buf.data(), buf.size(), n);
    ok += slave.receive(buf.data(), n, 0.0, got) == Status::kOk;
  });
  EXPECT_EQ(ok, 1000);
}

}  // namespace
}  // namespace fulcrum::net
