// MELFA MXT: golden packets byte-exact both ways, every refusal with its reason, random round
// trips; the structural flags ↔ IK branch map; the client never puts NaN, out-of-limit or
// over-speed targets on the wire; 10^4 cycles at 7.11 ms through a relay losing 5 % each way keep
// the link up with a bounded joint error; a 1 s silence faults the simulated controller and the
// client declares the link lost after exactly its configured count of missed replies.
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "fulcrum/drivers/mxt.hpp"
#include "fulcrum/drivers/mxt_client.hpp"
#include "fulcrum/sim/mxt_controller.hpp"
#include "fulcrum/sim/udp_relay.hpp"
#include "test_support.hpp"

namespace fulcrum::drivers {
namespace {

using sim::SimulatedMxtController;
using sim::SimulatedMxtCounters;
using sim::SimulatedMxtOptions;

using Bytes = std::array<std::uint8_t, kMxtPacketSize>;

// Writes v little-endian at offset `at`, `n` bytes: the golden packets are spelled out byte by byte
// here, independently of the codec.
void put(Bytes& b, std::size_t at, std::uint64_t v, int n) {
  for (int i = 0; i < n; ++i) b[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (8 * i));
}

// A joint-mode move: j = 0.5, −1, 1, 2, 0.25, −0.5 rad (IEEE-754 bits written out), CCount 0x01020304.
Bytes goldenJointMove() {
  Bytes b{};
  put(b, 0, 1, 2);  // Command move
  put(b, 2, 2, 2);  // SendType joint
  put(b, 4, 2, 2);  // RecvType joint
  const std::uint32_t bits[6] = {0x3F000000, 0xBF800000, 0x3F800000, 0x40000000, 0x3E800000, 0xBF000000};
  for (int i = 0; i < 6; ++i) put(b, 8 + 4 * static_cast<std::size_t>(i), bits[i], 4);
  put(b, 58, 3, 2);           // TCount
  put(b, 60, 0x01020304, 4);  // CCount
  return b;
}

// A pose-mode move with I/O and a monitor slot: x 100, y −250, z 512 mm, a 1.5, b −0.5, c 0 rad,
// FLG1 7, FLG2 0x00100000 (J6 one turn up); output I/O; monitor 0 of type 4 with bytes 0…39.
Bytes goldenPoseMove() {
  Bytes b{};
  put(b, 0, 1, 2);
  put(b, 2, 1, 2);
  put(b, 4, 1, 2);
  put(b, 8, 0x42C80000, 4);   // 100.0f
  put(b, 12, 0xC37A0000, 4);  // −250.0f
  put(b, 16, 0x44000000, 4);  // 512.0f
  put(b, 20, 0x3FC00000, 4);  // 1.5f
  put(b, 24, 0xBF000000, 4);  // −0.5f
  put(b, 40, 7, 4);
  put(b, 44, 0x00100000, 4);
  put(b, 48, 2, 2);       // SendIOType output
  put(b, 50, 1, 2);       // RecvIOType input
  put(b, 52, 0x0010, 2);  // BitTop
  put(b, 54, 0xFFFF, 2);  // BitMask
  put(b, 56, 0x00A5, 2);  // IoData
  put(b, 60, 7, 4);
  put(b, 64, 4, 2);  // monitor 0: type 4
  for (std::size_t i = 0; i < 40; ++i) b[68 + i] = static_cast<std::uint8_t>(i);
  return b;
}

TEST(MxtOptions, ClientAndTwinAreMadeFromTheArmsRobotModel) {
  // One robot model: a calibrated arm's limits and speeds reach the client's target checks and the
  // simulated controller, its geometry and home the twin (issue 18).
  kinematics::RobotModel m = kinematics::robotModel("rv6sl");
  m.limits.upper(2) = 2.0;
  m.rated_speed(4) = 1.5;
  m.geometry.c3 = 0.43;
  const MxtClientOptions c = MxtClientOptions::forRobot(m);
  EXPECT_EQ(c.limits.upper, m.limits.upper);
  EXPECT_EQ(c.limits.lower, m.limits.lower);
  EXPECT_EQ(c.max_speed, m.rated_speed);
  const SimulatedMxtOptions s = SimulatedMxtOptions::forRobot(m);
  EXPECT_EQ(s.limits.upper, m.limits.upper);
  EXPECT_EQ(s.max_speed, m.rated_speed);
  EXPECT_EQ(s.arm.c3, 0.43);
  EXPECT_EQ(s.initial, m.home);
  // The defaults are the RV-6SL model's.
  const kinematics::RobotModel rv = kinematics::robotModel("rv6sl");
  EXPECT_EQ(MxtClientOptions{}.max_speed, rv.rated_speed);
  EXPECT_EQ(MxtClientOptions{}.limits.upper, rv.limits.upper);
  EXPECT_EQ(SimulatedMxtOptions{}.initial, rv.home);
  EXPECT_EQ(mxtHome(), rv.home);
}

TEST(MxtCodec, GoldenJointPacketRoundTripsByteExact) {
  MxtPacket p;
  p.command = 1;
  p.send_type = 2;
  p.recv_type = 2;
  packJoints({0.5F, -1.0F, 1.0F, 2.0F, 0.25F, -0.5F, 0.0F, 0.0F}, p.data);
  p.tcount = 3;
  p.ccount = 0x01020304;
  Bytes out{};
  encode(p, out);
  EXPECT_EQ(out, goldenJointMove());
  MxtPacket back;
  ASSERT_EQ(decode(goldenJointMove().data(), kMxtPacketSize, back), Status::kOk);
  EXPECT_EQ(back.ccount, 0x01020304U);
  EXPECT_EQ(unpackJoints(back.data)[3], 2.0F);
  Bytes again{};
  encode(back, again);
  EXPECT_EQ(again, goldenJointMove());
}

TEST(MxtCodec, GoldenPosePacketRoundTripsByteExact) {
  MxtPacket p;
  p.command = 1;
  p.send_type = 1;
  p.recv_type = 1;
  MxtPose pose;
  pose.xyz = {100.0F, -250.0F, 512.0F};
  pose.abc = {1.5F, -0.5F, 0.0F};
  pose.flg1 = 7;
  pose.flg2 = 0x00100000;
  packPose(pose, p.data);
  p.send_io_type = 2;
  p.recv_io_type = 1;
  p.bit_top = 0x0010;
  p.bit_mask = 0xFFFF;
  p.io_data = 0x00A5;
  p.ccount = 7;
  p.monitor[0].recv_type = 4;
  for (std::size_t i = 0; i < 40; ++i) p.monitor[0].data[i] = static_cast<std::uint8_t>(i);
  Bytes out{};
  encode(p, out);
  EXPECT_EQ(out, goldenPoseMove());
  MxtPacket back;
  ASSERT_EQ(decode(goldenPoseMove().data(), kMxtPacketSize, back), Status::kOk);
  const MxtPose q = unpackPose(back.data);
  EXPECT_EQ(q.xyz[1], -250.0F);
  EXPECT_EQ(q.flg1, 7U);
  EXPECT_EQ(q.flg2, 0x00100000U);
  EXPECT_EQ(back.monitor[0].data[39], 39);
  Bytes again{};
  encode(back, again);
  EXPECT_EQ(again, goldenPoseMove());
}

TEST(MxtCodec, NonFiniteMonitorSlotsAreRefused) {
  // Issue 23: a monitor slot typed pose or joint holding NaN used to decode as kOk.
  for (const std::uint16_t type : {std::uint16_t{1}, std::uint16_t{2}}) {
    for (std::size_t slot = 0; slot < 3; ++slot) {
      MxtPacket p;
      p.command = 1;
      p.monitor[slot].recv_type = type;
      packJoints({0.1f, std::numeric_limits<float>::quiet_NaN(), 0, 0, 0, 0, 0, 0}, p.monitor[slot].data);
      Bytes a{};
      encode(p, a);
      MxtPacket d;
      d.ccount = 99;
      MxtReject why = MxtReject::kNone;
      EXPECT_EQ(decode(a.data(), a.size(), d, &why), Status::kMalformed);
      EXPECT_EQ(why, MxtReject::kNonFinite);
      EXPECT_EQ(d.ccount, 99U) << "untouched";
    }
  }
}

TEST(MxtCodec, RandomPacketsRoundTrip) {
  std::mt19937 rng(test::kSeed);
  std::uniform_int_distribution<int> byte(0, 255), type(0, 11), io(0, 2), cmd(0, 2);
  for (int k = 0; k < 1000; ++k) {
    MxtPacket p;
    p.command = static_cast<std::uint16_t>(std::array<int, 3>{0, 1, 255}[static_cast<std::size_t>(cmd(rng))]);
    p.send_type = static_cast<std::uint16_t>(type(rng));
    if (p.send_type == 1 || p.send_type == 2) p.send_type = 3;  // raw bytes may hold NaN floats
    p.recv_type = static_cast<std::uint16_t>(type(rng));
    for (auto& b : p.data) b = static_cast<std::uint8_t>(byte(rng));
    p.send_io_type = static_cast<std::uint16_t>(io(rng));
    p.recv_io_type = static_cast<std::uint16_t>(io(rng));
    p.bit_top = static_cast<std::uint16_t>(byte(rng) * 256 + byte(rng));
    p.tcount = static_cast<std::uint16_t>(byte(rng));
    p.ccount = static_cast<std::uint32_t>(rng());
    for (MxtMonitor& m : p.monitor) {
      m.recv_type = static_cast<std::uint16_t>(type(rng));
      if (m.recv_type == 1 || m.recv_type == 2) m.recv_type = 3;  // a pose/joint slot must be finite
      for (auto& b : m.data) b = static_cast<std::uint8_t>(byte(rng));
    }
    Bytes a{}, b{};
    encode(p, a);
    MxtPacket d;
    ASSERT_EQ(decode(a.data(), a.size(), d), Status::kOk) << k;
    encode(d, b);
    ASSERT_EQ(a, b) << k;
  }
}

TEST(MxtCodec, CorruptOrShortPacketsAreRefusedWithAReason) {
  const Bytes good = goldenJointMove();
  MxtPacket out;
  out.ccount = 42;
  MxtReject why = MxtReject::kNone;
  EXPECT_EQ(decode(good.data(), 195, out, &why), Status::kMalformed);
  EXPECT_EQ(why, MxtReject::kWrongLength);
  std::array<std::uint8_t, 197> longer{};
  EXPECT_EQ(decode(longer.data(), longer.size(), out, &why), Status::kMalformed);
  EXPECT_EQ(why, MxtReject::kWrongLength);
  EXPECT_EQ(decode(nullptr, 196, out, &why), Status::kMalformed);
  struct Case {
    std::size_t at;
    std::uint64_t value;
    int n;
    MxtReject expected;
  };
  for (const Case& c :
       {Case{0, 2, 2, MxtReject::kUnknownCommand}, Case{1, 1, 1, MxtReject::kUnknownCommand},
        Case{2, 12, 2, MxtReject::kUnknownType}, Case{4, 0x0102, 2, MxtReject::kUnknownType},
        Case{64, 99, 2, MxtReject::kUnknownType}, Case{152, 12, 2, MxtReject::kUnknownType},
        Case{48, 3, 2, MxtReject::kUnknownIoType}, Case{50, 0xFFFF, 2, MxtReject::kUnknownIoType},
        Case{8, 0x7FC00000, 4, MxtReject::kNonFinite}, Case{36, 0x7F800000, 4, MxtReject::kNonFinite}}) {
    Bytes bad = good;
    put(bad, c.at, c.value, c.n);
    why = MxtReject::kNone;
    EXPECT_EQ(decode(bad.data(), bad.size(), out, &why), Status::kMalformed) << c.at;
    EXPECT_EQ(why, c.expected) << c.at << ": " << describe(why);
  }
  EXPECT_EQ(out.ccount, 42U) << "a refused packet changes nothing";
  EXPECT_STREQ(describe(MxtReject::kWrongLength), "not 196 bytes");
}

TEST(MxtFlags, HomeIsSevenAndEveryBranchHasItsOwnFlags) {
  const auto p = kinematics::makeRv6sl<double>();
  std::uint32_t f1 = 0, f2 = 0;
  ASSERT_EQ(structuralFlags(p, mxtHome(), f1, f2), Status::kOk);
  EXPECT_EQ(f1, 7U);
  EXPECT_EQ(f2, 0U);
  std::mt19937 rng(test::kSeed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int checked = 0;
  for (int k = 0; k < 200; ++k) {
    Joints6 q = mxtHome();
    for (int i = 0; i < 6; ++i) q(i) += 0.8 * u(rng);
    core::Isometry3d T;
    ASSERT_EQ(kinematics::forward(p, q, T), Status::kOk);
    kinematics::OpwSolutions<double> sol;
    ASSERT_EQ(kinematics::inverse(p, T, sol), Status::kOk);
    std::vector<std::uint32_t> seen;
    for (std::size_t b = 0; b < 8; ++b) {
      if (!sol.valid[b]) continue;
      ASSERT_EQ(structuralFlags(p, sol.q[b], f1, f2), Status::kOk);
      for (std::uint32_t s : seen) EXPECT_NE(s, f1) << "two branches with flags " << f1;
      seen.push_back(f1);
    }
    // The pose block of q names q again: flags pick the branch, FLG2 the turns.
    MxtPose pose;
    ASSERT_EQ(poseOfJoints(p, q, pose), Status::kOk);
    Joints6 back;
    ASSERT_EQ(jointsOfPose(p, pose, back), Status::kOk);
    EXPECT_LT((back - q).cwiseAbs().maxCoeff(), 2e-4) << k;  // float32 pose: mm and rad rounding
    ++checked;
  }
  EXPECT_EQ(checked, 200);
  MxtPose bad;
  bad.xyz = {std::numeric_limits<float>::quiet_NaN(), 0.0F, 0.0F};
  Joints6 untouched = Joints6::Constant(3.0);
  EXPECT_EQ(jointsOfPose(p, bad, untouched), Status::kNonFiniteInput);
  EXPECT_EQ(untouched, Joints6::Constant(3.0));
  bad.xyz = {5000.0F, 0.0F, 0.0F};
  EXPECT_EQ(jointsOfPose(p, bad, untouched), Status::kUnreachable);
}

// A controller and a client wired directly (no relay).
struct Direct {
  explicit Direct(SimulatedMxtOptions so = {}) : controller(so) {
    controller.start();
    MxtClientOptions co;
    co.port = controller.port();
    co.reply_timeout = 0.05;  // a loaded test machine
    client = std::make_unique<MxtClient>(co);
  }
  SimulatedMxtController controller;
  std::unique_ptr<MxtClient> client;
};

TEST(MxtClient, NeverSendsNaNOutOfLimitOrOverSpeedTargets) {
  Direct d;
  ASSERT_EQ(d.client->connect(), Status::kOk);
  EXPECT_LT((d.client->feedback() - mxtHome()).norm(), 1e-6);
  Joints6 q = mxtHome();
  q(0) += 0.01;  // 10 mrad: under 401°/s · 7.11 ms = 50 mrad
  EXPECT_EQ(d.client->moveJoints(q), Status::kOk);
  Joints6 nan = q;
  nan(2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(d.client->moveJoints(nan), Status::kNonFiniteInput);
  Joints6 inf = q;
  inf(5) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(d.client->moveJoints(inf), Status::kNonFiniteInput);
  Joints6 beyond = q;
  beyond(1) = 2.5;  // J2 upper limit 135° = 2.356 rad
  EXPECT_EQ(d.client->admissible(beyond), Status::kOutOfRange);
  EXPECT_EQ(d.client->moveJoints(beyond), Status::kOutOfRange);
  Joints6 fast = q;
  fast(1) += 0.1;  // 100 mrad in one cycle: 14 rad/s > 321°/s
  EXPECT_EQ(d.client->moveJoints(fast), Status::kStepTooLarge);
  EXPECT_EQ(d.client->target(), q) << "a refused target is not kept";
  EXPECT_EQ(d.client->counters().refused, 4);
  const SimulatedMxtCounters c = d.controller.counters();
  EXPECT_EQ(c.out_of_limit, 0) << "nothing outside the limits reached the controller";
  EXPECT_EQ(c.clamped, 0) << "nothing over-speed reached the controller";
  EXPECT_EQ(c.moves, 5) << "each refused cycle sent a hold";
  EXPECT_LT((d.controller.joints() - q).norm(), 1e-6);
  EXPECT_EQ(d.client->end(), Status::kOk);
  EXPECT_TRUE(d.controller.ended());
}

TEST(MxtClient, SetupErrorsNameTheField) {
  MxtClientOptions o;
  o.host = "not-an-address";
  EXPECT_NE(test::invalidInputMessage([&] { MxtClient c(o); }).find("host 'not-an-address'"),
            std::string::npos);
  o = {};
  o.cycle = 0;
  EXPECT_NE(test::invalidInputMessage([&] { MxtClient c(o); }).find("cycle"), std::string::npos);
  o = {};
  o.max_missed = 0;
  EXPECT_NE(test::invalidInputMessage([&] { MxtClient c(o); }).find("max_missed"), std::string::npos);
  SimulatedMxtOptions s;
  s.initial(1) = 3.0;
  EXPECT_NE(test::invalidInputMessage([&] { SimulatedMxtController c(s); }).find("initial"),
            std::string::npos);
  MxtClient unconnected(MxtClientOptions{});
  EXPECT_EQ(unconnected.moveJoints(mxtHome()), Status::kNotReady);
}

TEST(MxtSimulator, ClampsOverSpeedAndRefusesOutOfLimitTargetsFromOtherClients) {
  SimulatedMxtController ctl(SimulatedMxtOptions{});
  ctl.start();
  net::UdpSocket s;
  MxtPacket p;
  p.command = 1;
  p.send_type = 2;
  p.recv_type = 2;
  packJoints({1.0F, 0.0F, 1.5707964F, 0.0F, 1.5707964F, 0.0F, 0.0F, 0.0F}, p.data);  // J1 +1 rad at once
  Bytes b{};
  encode(p, b);
  ASSERT_EQ(s.sendTo(b.data(), b.size(), ctl.port()), Status::kOk);
  ASSERT_TRUE(s.wait(500));
  std::array<std::uint8_t, 256> in{};
  std::size_t n = 0;
  ASSERT_EQ(s.receive(in.data(), in.size(), n), Status::kOk);
  MxtPacket r;
  ASSERT_EQ(decode(in.data(), n, r), Status::kOk);
  EXPECT_NEAR(unpackJoints(r.data)[0], 401.0 * std::numbers::pi / 180.0 * 7.11e-3, 1e-6) << "one cycle at the J1 limit";
  EXPECT_EQ(ctl.counters().clamped, 1);
  p.ccount = 2;
  packJoints({0.0F, 3.0F, 1.5707964F, 0.0F, 1.5707964F, 0.0F, 0.0F, 0.0F}, p.data);  // J2 beyond 135°
  encode(p, b);
  ASSERT_EQ(s.sendTo(b.data(), b.size(), ctl.port()), Status::kOk);
  ASSERT_TRUE(s.wait(500));
  ASSERT_EQ(s.receive(in.data(), in.size(), n), Status::kOk);
  EXPECT_EQ(ctl.counters().out_of_limit, 1);
  // A pose-mode read back.
  p.ccount = 3;
  p.command = 0;
  p.send_type = 0;
  p.recv_type = 1;
  encode(p, b);
  ASSERT_EQ(s.sendTo(b.data(), b.size(), ctl.port()), Status::kOk);
  ASSERT_TRUE(s.wait(500));
  ASSERT_EQ(s.receive(in.data(), in.size(), n), Status::kOk);
  ASSERT_EQ(decode(in.data(), n, r), Status::kOk);
  EXPECT_EQ(r.send_type, 1);
  EXPECT_EQ(unpackPose(r.data).flg1, 7U);
  const std::array<std::uint8_t, 10> junk{};
  ASSERT_EQ(s.sendTo(junk.data(), junk.size(), ctl.port()), Status::kOk);
  for (int i = 0; i < 100 && ctl.counters().malformed == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_EQ(ctl.counters().malformed, 1);
}

// Through the relay: client → relay → controller and back, 5 % loss each way.
struct Relayed {
  explicit Relayed(double loss, std::uint64_t seed = test::kSeed) : controller(SimulatedMxtOptions{}) {
    controller.start();
    std::uint16_t relay_in = 0;
    {
      net::UdpSocket probe;  // a free port for the relay's client side
      relay_in = probe.port();
    }
    MxtClientOptions co;
    co.port = relay_in;
    co.reply_timeout = 5e-3;  // the rest of the cycle is the pacer's
    client = std::make_unique<MxtClient>(co);
    sim::ChannelOptions ch;
    ch.loss = loss;
    ch.seed = seed;
    sim::ChannelOptions back = ch;
    back.seed = seed + 1;
    relay = std::make_unique<sim::UdpRelay>(client->localPort(), controller.port(), ch, back, relay_in);
    thread = std::thread([this] { relay->run(stop); });
  }
  ~Relayed() {
    stop = true;
    thread.join();
  }
  SimulatedMxtController controller;
  std::unique_ptr<MxtClient> client;
  std::unique_ptr<sim::UdpRelay> relay;
  std::atomic<bool> stop{false};
  std::thread thread;
};

TEST(MxtLink, TenThousandCyclesWithFivePercentLossKeepTheLinkUp) {
  Relayed r(0.05);
  ASSERT_EQ(r.client->connect(), Status::kOk);
  CyclePacer pacer(7.11e-3);
  double worst = 0.0;
  long late = 0;
  int refused = 0;
  for (int k = 0; k < 10000; ++k) {
    const double t = k * 7.11e-3;
    Joints6 q = mxtHome();
    q += Joints6::Constant(0.3 * std::sin(2 * std::numbers::pi * 0.2 * t));
    late += pacer.wait();
    // The arm's error to the previous cycle's target (what it has had a cycle to reach).
    if (k > 0) worst = std::max(worst, (r.controller.joints() - r.client->target()).cwiseAbs().maxCoeff());
    const Status s = r.client->moveJoints(q);
    ASSERT_NE(s, Status::kLinkLost) << "cycle " << k;
    if (s != Status::kOk && s != Status::kNotConverged) ++refused;
  }
  const MxtClientCounters c = r.client->counters();
  const double missed = static_cast<double>(c.missed) / static_cast<double>(c.sent);
  std::printf(
      "10^4 cycles: %ld replies, %ld missed (%.1f %%), stale %ld, worst joint error %.2f mrad, %ld late "
      "deadlines\n",
      c.replies, c.missed, 100 * missed, c.stale, worst * 1e3, late);
  EXPECT_EQ(refused, 0);
  EXPECT_GT(missed, 0.05) << "the relay did lose packets";
  EXPECT_LT(missed, 0.2);
  // A lost command leaves the arm one step (0.3·2π·0.2·7.11 ms = 2.7 mrad) behind per lost cycle,
  // caught up at the next delivered one (the speed limit allows 40 mrad per cycle).
  EXPECT_GT(worst, 0.0);
  EXPECT_LT(worst, 0.02);
  EXPECT_FALSE(r.controller.faulted());
}

TEST(MxtLink, OneSecondOfSilenceFaultsTheControllerAndTheClientCountsToLinkLost) {
  Relayed r(0.0);
  ASSERT_EQ(r.client->connect(), Status::kOk);
  CyclePacer pacer(7.11e-3);
  // Warm-up: on a loaded machine (the whole suite on two cores) a reply can miss its 7.11 ms window
  // now and then; that is the client's documented kNotConverged, not this test's subject.
  int late = 0;
  for (int k = 0; k < 50; ++k) {
    (void)pacer.wait();
    const Status s = r.client->hold();
    ASSERT_TRUE(s == Status::kOk || s == Status::kNotConverged) << core::toString(s);
    late += s == Status::kNotConverged ? 1 : 0;
  }
  EXPECT_LE(late, 10) << "most warm-up replies arrive in time";
  if (late > 0) std::printf("note: %d of 50 warm-up replies were late (machine load)\n", late);
  ASSERT_EQ(r.client->hold(), Status::kOk) << "the link works before the outage";
  EXPECT_LE(r.controller.tcount(), 2);
  // The network goes silent for 1 s; the client keeps its cycle.
  const double t0 = r.relay->now();
  r.relay->addOutage(t0, t0 + 1.0);
  int cycles = 0;
  Status s = Status::kOk;
  while ((s = r.client->hold()) != Status::kLinkLost && cycles < 100) {
    ++cycles;
    (void)pacer.wait();
  }
  EXPECT_EQ(s, Status::kLinkLost);
  EXPECT_EQ(r.client->consecutiveMissed(), r.client->options().max_missed)
      << "link lost exactly at the configured count";
  EXPECT_EQ(cycles + 1, r.client->options().max_missed);
  EXPECT_EQ(r.client->hold(), Status::kLinkLost) << "nothing is sent after the link is lost";
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  EXPECT_TRUE(r.controller.faulted()) << "1 s of silence > fault_after 0.5 s";
  EXPECT_GT(r.controller.tcount(), 60);  // 0.5 s / 7.11 ms cycles counted before the fault
  // After the outage a faulted controller stays silent until reset.
  EXPECT_EQ(r.client->connect(), Status::kLinkLost);
  r.controller.reset();
  EXPECT_EQ(r.client->connect(), Status::kOk);
}

}  // namespace
}  // namespace fulcrum::drivers
