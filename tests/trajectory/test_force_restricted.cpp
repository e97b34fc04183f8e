// Force-restricted motion (eq. 5): stop at the first sample above the threshold, overshoot within the
// braking distance, rotation finished in place; no stop below the threshold; NaN or stale force stop.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "allocation_guard.hpp"
#include "fulcrum/trajectory/force_restricted_motion.hpp"

namespace fulcrum::trajectory {

// Explicit instantiation: every member compiles.
template class ForceRestrictedMotion<float>;
template class ForceRestrictedMotion<double>;
static_assert(Primitive<ForceRestrictedMotion<double>>);

namespace {


using Motion = ForceRestrictedMotion<double>;

Isometry3<double> goal() {
  Isometry3<double> T = Isometry3<double>::Identity();
  T.translation() << 0.0, 0.0, -0.05;  // 5 cm approach along −z
  T.linear() = Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

ForceWatch<double> watch() {
  ForceWatch<double> w;
  w.threshold = 1.0;
  w.braking_deceleration = 0.5;
  return w;
}

// Runs at 1 kHz with force = ramp(t); returns the first cycle whose command was not kOk.
int run(Motion& m, double ramp_start, double slope, MotionSample<double>& last, int cycles = 6000) {
  int first_stop = -1;
  for (int k = 0; k < cycles; ++k) {
    const double t = 1e-3 * k;
    const double f = t < ramp_start ? 0.0 : slope * (t - ramp_start);
    const core::ForceSampled sample{t, Eigen::Vector3d(0, 0, f)};
    const Status s = m.step(t, sample, last);
    if (s != Status::kOk && first_stop < 0) first_stop = k;
  }
  return first_stop;
}

TEST(ForceRestricted, StopsAtTheFirstSampleAboveTheThreshold) {
  Motion m(Isometry3<double>::Identity(), goal(), CartesianLimits<double>(), watch());
  MotionSample<double> last;
  const double ramp_start = 0.4, slope = 5.0;  // crosses 1 N at t = 0.6 s
  const int first = run(m, ramp_start, slope, last);
  ASSERT_TRUE(m.event().triggered());
  EXPECT_EQ(m.event().cause, ForceEvent<double>::Cause::kThreshold);
  // The first sample whose force exceeds 1 N: k with 5·(k·1e-3 − 0.4) > 1.
  int expected = 0;
  while (!(slope * (1e-3 * expected - ramp_start) > 1.0) || 1e-3 * expected < ramp_start) ++expected;
  EXPECT_EQ(first, expected);
  EXPECT_NEAR(m.event().t, 1e-3 * expected, 1e-12);
  EXPECT_GT(m.event().excess, 0.0);
  EXPECT_LT(m.event().excess, slope * 1e-3 + 1e-12) << "at most one cycle's rise above the threshold";
  // Overshoot beyond the trigger point ≤ braking distance from the speed there.
  MotionSample<double> at_trigger;
  ASSERT_EQ(m.motion().sample(m.event().t, at_trigger), Status::kOk);
  const double v = at_trigger.twist.head<3>().norm();
  const double overshoot = (last.pose.translation() - m.event().position).norm();
  EXPECT_LE(overshoot, m.brakingDistance(v) + 1e-12);
  EXPECT_GT(overshoot, 0.0);
  // At rest, short of the goal, with the rotation finished in place.
  EXPECT_LT(std::abs(last.pose.translation().z()), 0.05);
  EXPECT_LE(last.twist.norm(), 1e-12);
  EXPECT_LE((last.pose.linear() - goal().linear()).norm(), 1e-12) << "rotation completed in place";
}

TEST(ForceRestricted, NoStopBelowTheThreshold) {
  Motion m(Isometry3<double>::Identity(), goal(), CartesianLimits<double>(), watch());
  MotionSample<double> last;
  const int first = run(m, 0.0, 0.95 / 6.0, last);  // reaches 0.95 N at the end
  EXPECT_EQ(first, -1);
  EXPECT_FALSE(m.event().triggered());
  EXPECT_LE((last.pose.translation() - goal().translation()).norm(), 1e-12) << "goal reached";
  EXPECT_NEAR(m.event().max_force.z(), 0.95 * (5999e-3 / 6.0), 1e-9);
}

TEST(ForceRestricted, AxisMeasureIgnoresSidewaysForce) {
  ForceWatch<double> w = watch();
  w.axis = Eigen::Vector3d(0, 0, -1);  // only pushing against the approach counts
  Motion m(Isometry3<double>::Identity(), goal(), CartesianLimits<double>(), w);
  MotionSample<double> out;
  for (int k = 0; k < 500; ++k) {
    ASSERT_EQ(m.step(1e-3 * k, core::ForceSampled{1e-3 * k, Eigen::Vector3d(3.0, 0, 0)}, out), Status::kOk);
  }
  EXPECT_NE(m.step(0.5, core::ForceSampled{0.5, Eigen::Vector3d(0, 0, -1.5)}, out), Status::kOk);
}

TEST(ForceRestricted, NaNOrStaleForceStops) {
  MotionSample<double> out;
  {
    Motion m(Isometry3<double>::Identity(), goal(), CartesianLimits<double>(), watch());
    for (int k = 0; k < 300; ++k) (void)m.step(1e-3 * k, core::ForceSampled{1e-3 * k, Eigen::Vector3d::Zero()}, out);
    EXPECT_EQ(m.step(0.3, core::ForceSampled{0.3, Eigen::Vector3d(0, std::nan(""), 0)}, out), Status::kThresholdReached);
    EXPECT_EQ(m.event().cause, ForceEvent<double>::Cause::kNonFinite);
  }
  {
    Motion m(Isometry3<double>::Identity(), goal(), CartesianLimits<double>(), watch());
    const core::ForceSampled frozen{0.1, Eigen::Vector3d::Zero()};
    int first = -1;
    for (int k = 100; k < 200 && first < 0; ++k) {
      if (m.step(1e-3 * k, frozen, out) != Status::kOk) first = k;
    }
    EXPECT_EQ(first, 106) << "older than 5 cycles of 1 ms";
    EXPECT_EQ(m.event().cause, ForceEvent<double>::Cause::kStale);
  }
}

TEST(ForceRestricted, ResumesWithHysteresisWhenAsked) {
  ForceWatch<double> w = watch();
  w.resume = true;
  w.hysteresis = 0.3;
  Motion m(Isometry3<double>::Identity(), goal(), CartesianLimits<double>(), w);
  MotionSample<double> out;
  Status s = Status::kOk;
  double t = 0;
  for (int k = 0; k < 8000; ++k, t += 1e-3) {
    // 1.2 N between 0.5 s and 2.5 s, 0.8 N (inside the hysteresis band) until 3.5 s, then 0.
    const double f = (t > 0.5 && t < 2.5) ? 1.2 : (t < 3.5 && t > 0.5 ? 0.8 : 0.0);
    s = m.step(t, core::ForceSampled{t, Eigen::Vector3d(0, 0, f)}, out);
    if (t > 2.6 && t < 3.4) {
      ASSERT_NE(s, Status::kOk) << "0.8 N is above threshold − hysteresis";
    }
  }
  EXPECT_EQ(s, Status::kOk);
  EXPECT_LE((out.pose.translation() - goal().translation()).norm(), 1e-12) << "resumed to the goal";
}

TEST(ForceRestricted, BadWatchThrows) {
  ForceWatch<double> w = watch();
  w.threshold = 0;
  EXPECT_THROW(Motion(Isometry3<double>::Identity(), goal(), CartesianLimits<double>(), w), InvalidInput);
  w = watch();
  w.braking_deceleration = -1;
  EXPECT_THROW(Motion(Isometry3<double>::Identity(), goal(), CartesianLimits<double>(), w), InvalidInput);
}

TEST(ForceRestricted, StepDoesNotAllocate) {
  Motion m(Isometry3<double>::Identity(), goal(), CartesianLimits<double>(), watch());
  MotionSample<double> out;
  FULCRUM_EXPECT_NO_ALLOCATION({
    for (int k = 0; k < 3000; ++k) {
      const double t = 1e-3 * k;
      (void)m.step(t, core::ForceSampled{t, Eigen::Vector3d(0, 0, t)}, out);
    }
  });
  EXPECT_TRUE(m.event().triggered());
}

}  // namespace
}  // namespace fulcrum::trajectory
