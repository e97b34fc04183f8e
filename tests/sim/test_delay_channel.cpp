// Delay channels: exact constant delay, jitter within its bounds (and reordering unless the link is
// FIFO), loss rates of the Bernoulli and Gilbert–Elliott models, duplication, outages, capacity,
// determinism by seed, bad input, and allocation-free send/receive.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "allocation_guard.hpp"
#include "fulcrum/haptics.hpp"
#include "fulcrum/sim/delay_channel.hpp"
#include "test_support.hpp"

namespace fulcrum::sim {
namespace {

using core::Status;

struct Packet {
  long seq = 0;
  double sent = 0.0;
};

// Sends n packets at 1 kHz and drains the channel; returns what arrived, in arrival order.
struct Arrival {
  Packet packet;
  double at;
};
std::vector<Arrival> run(DelayChannel<Packet>& ch, long n, double dt = 1e-3) {
  std::vector<Arrival> out;
  Packet p;
  double at = 0.0;
  for (long k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * dt;
    EXPECT_EQ(ch.send(Packet{k, t}, t), Status::kOk);
    while (ch.receive(t, p, &at)) out.push_back({p, at});
  }
  while (ch.receive(1e9, p, &at)) out.push_back({p, at});
  return out;
}

ChannelOptions withSeed(std::uint64_t offset) {
  ChannelOptions o;
  o.seed = test::kSeed + offset;
  o.capacity = 100000;
  return o;
}

TEST(DelayChannel, ConstantDelayIsExactAndInOrder) {
  ChannelOptions o = withSeed(0);
  o.delay = 0.075;
  DelayChannel<Packet> ch(o);
  const auto out = run(ch, 1000);
  ASSERT_EQ(out.size(), 1000U);
  for (std::size_t k = 0; k < out.size(); ++k) {
    EXPECT_EQ(out[k].packet.seq, static_cast<long>(k));
    EXPECT_NEAR(out[k].at - out[k].packet.sent, 0.075, 1e-12);
  }
  EXPECT_EQ(ch.stats().lost, 0);
  EXPECT_EQ(ch.inFlight(), 0U);
}

TEST(DelayChannel, JitterStaysInBoundsAndReordersUnlessTheLinkIsFifo) {
  for (const bool fifo : {false, true}) {
    ChannelOptions o = withSeed(1);
    o.delay = 0.15;
    o.jitter = 0.2;
    o.preserve_order = fifo;
    DelayChannel<Packet> ch(o);
    const auto out = run(ch, 5000);
    ASSERT_EQ(out.size(), 5000U);
    long inversions = 0;
    for (std::size_t k = 0; k < out.size(); ++k) {
      const double d = out[k].at - out[k].packet.sent;
      EXPECT_GE(d, 0.15 * 0.8 - 1e-12);
      if (!fifo) {
        EXPECT_LE(d, 0.15 * 1.2 + 1e-12);
      }
      if (k > 0 && out[k].packet.seq < out[k - 1].packet.seq) ++inversions;
    }
    if (fifo) {
      EXPECT_EQ(inversions, 0);
    } else {
      EXPECT_GT(inversions, 100) << "±30 ms of jitter at 1 kHz reorders";
    }
  }
}

TEST(DelayChannel, BernoulliAndBurstyLossRates) {
  const long n = 100000;
  ChannelOptions b = withSeed(2);
  b.loss = 0.05;
  DelayChannel<Packet> bernoulli(b);
  (void)run(bernoulli, n);
  const double p = static_cast<double>(bernoulli.stats().lost) / n;
  EXPECT_NEAR(p, 0.05, 4.0 * std::sqrt(0.05 * 0.95 / n));
  // Gilbert–Elliott: p_gb = 0.01, p_bg = 0.2 → stationary loss 0.01/0.21 = 4.76 %, mean burst 5 packets.
  ChannelOptions g = withSeed(3);
  g.bursty = true;
  g.gilbert_elliott = {0.01, 0.2, 0.0, 1.0};
  DelayChannel<Packet> ge(g);
  const auto out = run(ge, n);
  const double q = static_cast<double>(ge.stats().lost) / n;
  EXPECT_NEAR(q, 0.01 / 0.21, 0.006);
  // Mean run of consecutive losses, from the gaps in the delivered sequence numbers.
  long bursts = 0, lost = 0;
  for (std::size_t k = 1; k < out.size(); ++k) {
    const long gap = out[k].packet.seq - out[k - 1].packet.seq - 1;
    if (gap > 0) {
      ++bursts;
      lost += gap;
    }
  }
  ASSERT_GT(bursts, 0);
  EXPECT_NEAR(static_cast<double>(lost) / bursts, 5.0, 0.5);
  ::testing::Test::RecordProperty("bursty_loss", std::to_string(q));
}

TEST(DelayChannel, DuplicationReorderingAndOutages) {
  ChannelOptions o = withSeed(4);
  o.delay = 0.01;
  o.duplicate = 0.02;
  o.reorder = 0.01;
  o.reorder_lag = 0.005;
  DelayChannel<Packet> ch(o);
  ch.addOutage(2.0, 2.2);  // 200 ms outage
  const auto out = run(ch, 10000);
  EXPECT_EQ(static_cast<long>(out.size()), 10000 - ch.stats().lost + ch.stats().duplicated);
  EXPECT_NEAR(static_cast<double>(ch.stats().duplicated) / 9800.0, 0.02, 0.006);
  EXPECT_GT(ch.stats().reordered, 50);
  EXPECT_EQ(ch.stats().lost, 200) << "every packet sent in the outage, nothing else";
  for (const auto& a : out) EXPECT_FALSE(a.packet.sent >= 2.0 - 1e-12 && a.packet.sent < 2.2 - 1e-9) << a.packet.seq;
}

TEST(DelayChannel, SameSeedSameImpairments) {
  ChannelOptions o = withSeed(5);
  o.delay = 0.05;
  o.jitter = 0.2;
  o.loss = 0.05;
  o.duplicate = 0.01;
  DelayChannel<Packet> a(o), b(o);
  const auto x = run(a, 3000), y = run(b, 3000);
  ASSERT_EQ(x.size(), y.size());
  for (std::size_t k = 0; k < x.size(); ++k) {
    EXPECT_EQ(x[k].packet.seq, y[k].packet.seq);
    EXPECT_EQ(x[k].at, y[k].at);
  }
  o.seed += 1;
  DelayChannel<Packet> c(o);
  const auto z = run(c, 3000);
  bool differs = z.size() != x.size();
  for (std::size_t k = 0; !differs && k < x.size(); ++k) differs = z[k].at != x[k].at;
  EXPECT_TRUE(differs);
}

TEST(DelayChannel, CapacityBadInputAndNoAllocation) {
  ChannelOptions o = withSeed(6);
  o.delay = 1.0;
  o.capacity = 8;
  DelayChannel<Packet> ch(o);
  for (int k = 0; k < 8; ++k) ASSERT_EQ(ch.send(Packet{k, 0.0}, 0.0), Status::kOk);
  EXPECT_EQ(ch.send(Packet{8, 0.0}, 0.0), Status::kCapacityExceeded);
  EXPECT_EQ(ch.stats().overflowed, 1);
  EXPECT_EQ(ch.send(Packet{9, 0.0}, std::nan("")), Status::kNonFiniteInput);
  Packet p{-1, 0.0};
  EXPECT_FALSE(ch.receive(0.5, p));
  EXPECT_EQ(p.seq, -1) << "untouched";
  ASSERT_TRUE(ch.receive(1.0, p));
  FULCRUM_EXPECT_NO_ALLOCATION((void)ch.send(Packet{10, 1.0}, 1.0));
  FULCRUM_EXPECT_NO_ALLOCATION((void)ch.receive(2.5, p));
  ChannelOptions bad = withSeed(7);
  bad.loss = 1.5;
  EXPECT_NE(test::invalidInputMessage([&] { DelayChannel<Packet>{bad}; }).find("loss"), std::string::npos);
  bad = withSeed(7);
  bad.delay = -1.0;
  EXPECT_NE(test::invalidInputMessage([&] { DelayChannel<Packet>{bad}; }).find("delay"), std::string::npos);
  EXPECT_NE(test::invalidInputMessage([&] { ch.addOutage(1.0, 1.0); }).find("outage"), std::string::npos);
}

}  // namespace
}  // namespace fulcrum::sim
