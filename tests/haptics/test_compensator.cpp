// The delay compensator over seeded delay channels: with a perfect model the displayed force equals
// the undelayed model output exactly, for constant and jittered delays with loss and reordering; with
// a wrong model the correction moves by at most its clamp per cycle and shrinks the error; stale,
// future and non-finite measurements are refused with the last output held; no allocation.
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "allocation_guard.hpp"
#include "fulcrum/haptics.hpp"
#include "fulcrum/sim/delay_channel.hpp"
#include "test_support.hpp"

namespace fulcrum::haptics {
namespace {

using sim::ChannelOptions;
using sim::DelayChannel;

using core::Status;

// A stiff wall at z = 0 (tissue surface): f = (0, 0, k·max(0, −z)).
struct Wall {
  using Command = Eigen::Vector3d;
  using Force = Eigen::Vector3d;
  double k = 1000.0;  // [N/m]
  Status predict(const Command& x, Force& f) const noexcept {
    f = Force(0.0, 0.0, k * std::max(0.0, -x.z()));
    return Status::kOk;
  }
};
static_assert(ForceModel<Wall>);

struct CommandPacket {
  std::uint64_t stamp;
  Eigen::Vector3d x;
};
struct ForcePacket {
  std::uint64_t stamp;
  Eigen::Vector3d f;
};

// Palpation at 1 kHz for `seconds`: the master presses 0–4 mm into the wall at 1 Hz; the slave's
// tissue is `plant`; `ours` is the compensator's model. Calls `check(k, displayed, undelayed_model,
// true_force)` each cycle.
template <class Check>
long palpate(const ChannelOptions& link, const Wall& plant, const Wall& ours, double seconds, Check&& check) {
  long matched = 0;
  DelayChannel<CommandPacket> forward(link);
  ChannelOptions back = link;
  back.seed += 1000;
  DelayChannel<ForcePacket> backward(back);
  CompensatorOptions o;
  DelayCompensator<Wall> comp(ours, o);
  const long n = static_cast<long>(seconds * 1000.0);
  for (long k = 0; k < n; ++k) {
    const double t = 1e-3 * static_cast<double>(k);
    const Eigen::Vector3d x(0.0, 0.0, -0.002 + 0.002 * std::sin(2.0 * std::numbers::pi * t) + 0.0);
    const auto stamp = static_cast<std::uint64_t>(k + 1);
    EXPECT_NE(forward.send({stamp, x}, t), Status::kCapacityExceeded);
    CommandPacket c{};
    while (forward.receive(t, c)) {  // the slave answers every command it gets
      ForcePacket f{c.stamp, Eigen::Vector3d::Zero()};
      EXPECT_EQ(plant.predict(c.x, f.f), Status::kOk);
      EXPECT_NE(backward.send(f, t), Status::kCapacityExceeded);
    }
    ForcePacket m{};
    while (backward.receive(t, m)) matched += comp.measurement(m.stamp, m.f) == Status::kOk ? 1 : 0;
    Eigen::Vector3d displayed, model, truth;
    EXPECT_EQ(comp.command(stamp, x, displayed), Status::kOk);
    EXPECT_EQ(ours.predict(x, model), Status::kOk);
    EXPECT_EQ(plant.predict(x, truth), Status::kOk);
    check(k, displayed, model, truth, comp);
  }
  return matched;
}

ChannelOptions link(double one_way, double jitter, double loss, std::uint64_t seed) {
  ChannelOptions o;
  o.delay = one_way;
  o.jitter = jitter;
  o.loss = loss;
  o.reorder = jitter > 0.0 ? 0.01 : 0.0;
  o.duplicate = jitter > 0.0 ? 0.01 : 0.0;
  o.seed = test::kSeed + seed;
  return o;
}

TEST(DelayCompensator, PerfectModelGivesTheUndelayedModelForceExactly) {
  for (const double rtt : {0.05, 0.15, 0.3, 0.6}) {
    for (const double jitter : {0.0, 0.2}) {
      long mismatches = 0;
      const long matched = palpate(link(rtt / 2.0, jitter, 0.05, 1), Wall{}, Wall{}, 3.0,
                                   [&](long, const Eigen::Vector3d& displayed, const Eigen::Vector3d& model, const Eigen::Vector3d&,
                                       const auto&) {
                                     if (displayed != model) ++mismatches;
                                   });
      EXPECT_EQ(mismatches, 0) << "RTT " << rtt << " s, jitter " << jitter;
      // Only measurements newer than the newest matched one count (jitter reorders most of the rest).
      EXPECT_GT(matched, 100) << "measurements were matched";
    }
  }
}

TEST(DelayCompensator, CorrectionIsClampedPerCycleAndReducesTheModelError) {
  // The tissue is 30 % stiffer than the model thinks.
  double worst_step = 0.0, err_model = 0.0, err_ours = 0.0;
  Eigen::Vector3d last = Eigen::Vector3d::Zero();
  (void)palpate(link(0.075, 0.2, 0.05, 2), Wall{1300.0}, Wall{1000.0}, 8.0,
          [&](long k, const Eigen::Vector3d& displayed, const Eigen::Vector3d& model, const Eigen::Vector3d& truth, const auto& comp) {
            const Eigen::Vector3d c = displayed - model;
            // The correction as gated by contact: none in free space, never more than the model's force.
            const double cn = comp.correction().norm(), mn = model.norm();
            const Eigen::Vector3d gated = cn <= mn ? Eigen::Vector3d(comp.correction()) : Eigen::Vector3d(comp.correction() * (mn / cn));
            EXPECT_LE((c - gated).norm(), 1e-15);
            worst_step = std::max(worst_step, (comp.correction() - last).cwiseAbs().maxCoeff());
            last = comp.correction();
            if (k >= 4000) {  // after the correction has settled
              err_model += (model - truth).squaredNorm();
              err_ours += (displayed - truth).squaredNorm();
            }
          });
  EXPECT_LE(worst_step, 2e-3 + 1e-15) << "never more than max_step per cycle";
  // A slow correction can remove only the mean of an error that oscillates with the palpation (1 Hz):
  // measured 0.69 of the model's RMS error.
  EXPECT_LT(err_ours, 0.75 * 0.75 * err_model) << "the slow correction removes part of the model's error";
  ::testing::Test::RecordProperty("rms_ratio", std::to_string(std::sqrt(err_ours / err_model)));
}

TEST(DelayCompensator, RefusesBadMeasurementsAndHoldsItsOutput) {
  DelayCompensator<Wall> comp(Wall{}, CompensatorOptions{});
  Eigen::Vector3d shown;
  const Eigen::Vector3d x(0, 0, -0.001);
  EXPECT_EQ(comp.measurement(1, Eigen::Vector3d::Zero()), Status::kInvalidArgument) << "nothing issued yet";
  for (std::uint64_t k = 1; k <= 10; ++k) ASSERT_EQ(comp.command(k, x, shown), Status::kOk);
  EXPECT_EQ(comp.command(10, x, shown), Status::kInvalidArgument) << "stamps must increase";
  EXPECT_EQ(comp.measurement(11, Eigen::Vector3d::Zero()), Status::kInvalidArgument) << "from the future";
  EXPECT_EQ(comp.measurement(5, Eigen::Vector3d(0, 0, std::nan(""))), Status::kNonFiniteInput);
  ASSERT_EQ(comp.measurement(6, Eigen::Vector3d(0, 0, 1.5)), Status::kOk);
  EXPECT_EQ(comp.measurement(5, Eigen::Vector3d(0, 0, 9.0)), Status::kStale) << "older than the newest matched";
  EXPECT_EQ(comp.measurement(6, Eigen::Vector3d(0, 0, 9.0)), Status::kStale) << "a duplicate";
  EXPECT_EQ(comp.correction(), Eigen::Vector3d::Zero()) << "the target moves only the next cycles";
  FULCRUM_EXPECT_NO_ALLOCATION((void)comp.command(11, x, shown));
  FULCRUM_EXPECT_NO_ALLOCATION((void)comp.measurement(11, Eigen::Vector3d(0, 0, 1.5)));
  EXPECT_GT(comp.correction().z(), 0.0);
  EXPECT_LE(comp.correction().z(), 2e-3);
  // Too old for the history: stale.
  CompensatorOptions small;
  small.history = 4;
  DelayCompensator<Wall> short_memory(Wall{}, small);
  for (std::uint64_t k = 1; k <= 10; ++k) ASSERT_EQ(short_memory.command(k, x, shown), Status::kOk);
  EXPECT_EQ(short_memory.measurement(3, Eigen::Vector3d::Zero()), Status::kStale);
  EXPECT_EQ(short_memory.measurement(8, Eigen::Vector3d::Zero()), Status::kOk);
  CompensatorOptions bad;
  bad.max_step = 0.0;
  EXPECT_NE(test::invalidInputMessage([&] { DelayCompensator<Wall>(Wall{}, bad); }).find("max_step"), std::string::npos);
}

}  // namespace
}  // namespace fulcrum::haptics
