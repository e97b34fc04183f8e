// The watchdog tiers on a simulated 1 kHz clock: hold ≤ 10 ms, then freeze (the slave holds where it
// is) with the master force fading to zero over the fade, then disengaged until a new clutch press;
// tier entries at the specified times ±1 cycle; emergency stop latched; no automatic retraction.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "fulcrum/net.hpp"

namespace fulcrum::net {
namespace {

constexpr double kDt = 1e-3;

TEST(WatchdogTest, TiersEnterAtTheSpecifiedTimes) {
  LinkWatchdog w(WatchdogOptions{kDt, 0.010, 0.075});
  w.clutch(true);
  double t = 0.0;
  for (int k = 0; k < 100; ++k, t += kDt) {
    w.packet(t);
    w.update(t);
  }
  ASSERT_EQ(w.state(), LinkState::kEngaged);
  const double last = t - kDt;  // the last packet
  double hold_at = -1, freeze_at = -1, disengage_at = -1, scale_at_half = -1;
  for (int k = 0; k < 200; ++k, t += kDt) {
    const LinkState before = w.state();
    const LinkState s = w.update(t);
    if (s != before && s == LinkState::kHolding) hold_at = t - last;
    if (s != before && s == LinkState::kFrozen) freeze_at = t - last;
    if (s != before && s == LinkState::kDisengaged) disengage_at = t - last;
    if (s == LinkState::kFrozen && std::abs(t - last - (0.010 + 0.0375)) < 0.5 * kDt)
      scale_at_half = w.forceScale();
  }
  EXPECT_NEAR(hold_at, 0.002, kDt + 1e-9);
  EXPECT_NEAR(freeze_at, 0.010, kDt + 1e-9);
  EXPECT_NEAR(disengage_at, 0.085, kDt + 1e-9);
  EXPECT_NEAR(scale_at_half, 0.5, 1.0 / 75 + 1e-9);
  EXPECT_EQ(w.forceScale(), 0.0);
  // The link comes back: still disengaged (the pedal is held, but that press is old).
  for (int k = 0; k < 20; ++k, t += kDt) {
    w.packet(t);
    w.update(t);
  }
  EXPECT_EQ(w.state(), LinkState::kDisengaged);
  // Re-clutch: release, press.
  w.clutch(false);
  w.update(t);
  w.clutch(true);
  w.packet(t);
  EXPECT_EQ(w.update(t), LinkState::kEngaged);
}

TEST(WatchdogTest, ForceFadesMonotonicallyAndLinkReturnDuringFreezeStillDisengages) {
  LinkWatchdog w;
  w.clutch(true);
  double t = 0.0;
  for (int k = 0; k < 10; ++k, t += kDt) w.packet(t), w.update(t);
  double previous = 1.0;
  for (int k = 0; k < 40; ++k, t += kDt) {
    w.update(t);
    EXPECT_LE(w.forceScale(), previous + 1e-15);
    previous = w.forceScale();
  }
  ASSERT_EQ(w.state(), LinkState::kFrozen);
  for (int k = 0; k < 100; ++k, t += kDt) w.packet(t), w.update(t);
  EXPECT_EQ(w.state(), LinkState::kDisengaged);
}

TEST(WatchdogTest, ClutchReleaseAndEmergencyStop) {
  LinkWatchdog w;
  double t = 0.0;
  w.packet(t);
  EXPECT_EQ(w.update(t), LinkState::kDisengaged);  // no clutch press yet
  w.clutch(true);
  EXPECT_EQ(w.update(t), LinkState::kEngaged);
  w.clutch(false);
  EXPECT_EQ(w.update(t), LinkState::kDisengaged);
  w.clutch(true);
  EXPECT_EQ(w.update(t), LinkState::kEngaged);
  w.emergencyStop(true);
  EXPECT_EQ(w.update(t), LinkState::kEmergencyStop);
  EXPECT_EQ(w.forceScale(), 0.0);
  w.emergencyStop(false);
  EXPECT_EQ(w.update(t), LinkState::kEmergencyStop);  // latched while the pedal is still down
  w.clutch(false);
  EXPECT_EQ(w.update(t), LinkState::kDisengaged);
  w.clutch(true);
  w.packet(t);
  EXPECT_EQ(w.update(t), LinkState::kEngaged);
  EXPECT_THROW(LinkWatchdog(WatchdogOptions{kDt, 0.01, 0.2}), InvalidInput);
}

// The slave set-point under the watchdog: frozen where it was when the link went quiet, however the
// stale command or a later command moves — never a retraction.
TEST(WatchdogTest, SlaveHoldsInPlace) {
  LinkWatchdog w;
  SlaveSetpoint sp;
  w.clutch(true);
  double t = 0.0;
  Eigen::Vector3d measured(0.0, 0.0, 0.05), cmd = measured;
  for (int k = 0; k < 50; ++k, t += kDt) {
    w.packet(t);
    w.update(t);
    cmd.z() += 1e-5;
    const Eigen::Vector3d& s = sp.update(w.following(), cmd, measured);
    EXPECT_EQ(s, cmd);
    measured = 0.9 * measured + 0.1 * cmd;  // the servo lags
  }
  Eigen::Vector3d frozen_at = measured;
  bool entered = false;
  for (int k = 0; k < 300; ++k, t += kDt) {
    w.update(t);
    cmd.z() -= 1e-4;  // whatever the last or a stale command says (e.g. back out)
    if (!w.following() && !entered) frozen_at = measured;
    const Eigen::Vector3d s = sp.update(w.following(), cmd, measured);
    if (!w.following()) {
      EXPECT_EQ(s, frozen_at);
      entered = true;
      EXPECT_EQ(s, sp.update(false, cmd, measured + Eigen::Vector3d::Constant(1e-3)));  // stays latched
      EXPECT_TRUE(sp.holding());
    } else {
      measured = 0.9 * measured + 0.1 * s;
    }
  }
  EXPECT_TRUE(entered);
}

}  // namespace
}  // namespace fulcrum::net
