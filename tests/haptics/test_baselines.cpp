// The baselines: raw feedback keeps the newest measurement; the low-pass filter has its time constant;
// wave variables satisfy the power identities F·ẋ = ½(u² − v²) on both sides, and the delayed wave
// channel never gives out more energy than it took, for random inputs and any constant delay.
#include <cmath>
#include <cstdint>
#include <deque>
#include <numbers>
#include <random>
#include <string>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "allocation_guard.hpp"
#include "fulcrum/haptics.hpp"
#include "test_support.hpp"

namespace fulcrum::haptics {
namespace {

using core::Status;
using V3 = Eigen::Vector3d;

TEST(Baselines, RawFeedbackKeepsTheNewestAndLowPassHasItsTimeConstant) {
  RawFeedback<3> raw;
  EXPECT_EQ(raw.output(), V3::Zero());
  ASSERT_EQ(raw.measurement(5, V3(1, 2, 3)), Status::kOk);
  EXPECT_EQ(raw.measurement(4, V3(9, 9, 9)), Status::kStale) << "a reordered older packet";
  EXPECT_EQ(raw.measurement(6, V3(std::nan(""), 0, 0)), Status::kNonFiniteInput);
  EXPECT_EQ(raw.output(), V3(1, 2, 3));
  LowPassFeedback<3> lp(2.0, 1e-3);  // τ = 1/(2π·2 Hz) = 79.6 ms
  ASSERT_EQ(lp.measurement(1, V3(1, 0, 0)), Status::kOk);
  const int tau_cycles = static_cast<int>(std::lround(1e3 / (2.0 * std::numbers::pi * 2.0)));
  V3 y = V3::Zero();
  for (int k = 0; k < tau_cycles; ++k) y = lp.step();
  EXPECT_NEAR(y.x(), 1.0 - std::exp(-1.0), 5e-3);
  FULCRUM_EXPECT_NO_ALLOCATION((void)lp.step());
  EXPECT_NE(test::invalidInputMessage([] { LowPassFeedback<1>(0.0, 1e-3); }).find("cutoff"), std::string::npos);
}

TEST(Baselines, WaveVariablesArePowerPreservingAndTheDelayedChannelIsPassive) {
  const WaveVariables<3> wave(20.0);
  std::mt19937_64 rng(test::kSeed + 40);
  std::normal_distribution<double> n(0.0, 1.0);
  for (const int delay : {1, 50, 300}) {
    std::deque<V3> to_slave(static_cast<std::size_t>(delay), V3::Zero()), to_master(static_cast<std::size_t>(delay), V3::Zero());
    double energy = 0.0, min_energy = 0.0;  // Σ (F_m·ẋ_m − F_s·ẋ_s)·Δt: what the channel has absorbed
    for (int k = 0; k < 5000; ++k) {
      const V3 x_dot_m(0.05 * n(rng), 0.05 * n(rng), 0.05 * n(rng)), f_s(2.0 * n(rng), 2.0 * n(rng), 2.0 * n(rng));
      V3 f_m = V3::Zero(), u_m = V3::Zero(), x_dot_s = V3::Zero(), v_s = V3::Zero();
      ASSERT_EQ(wave.master(x_dot_m, to_master.front(), f_m, u_m), Status::kOk);
      const V3 v_m = to_master.front();
      to_master.pop_front();
      ASSERT_EQ(wave.slave(to_slave.front(), f_s, x_dot_s, v_s), Status::kOk);
      const V3 u_s = to_slave.front();
      to_slave.pop_front();
      EXPECT_NEAR(f_m.dot(x_dot_m), 0.5 * (u_m.squaredNorm() - v_m.squaredNorm()), 1e-13 * (u_m.squaredNorm() + v_m.squaredNorm() + 1.0));
      EXPECT_NEAR(f_s.dot(x_dot_s), 0.5 * (u_s.squaredNorm() - v_s.squaredNorm()), 1e-13 * (u_s.squaredNorm() + v_s.squaredNorm() + 1.0));
      to_slave.push_back(u_m);
      to_master.push_back(v_s);
      energy += (f_m.dot(x_dot_m) - f_s.dot(x_dot_s)) * 1e-3;
      min_energy = std::min(min_energy, energy);
    }
    EXPECT_GE(min_energy, -1e-9) << "delay " << delay << " cycles: the wave channel is passive";
  }
  V3 f = V3::Zero(), u = V3::Zero();
  EXPECT_EQ(wave.master(V3(std::nan(""), 0, 0), V3::Zero(), f, u), Status::kNonFiniteInput);
  EXPECT_NE(test::invalidInputMessage([] { WaveVariables<1>(-1.0); }).find("impedance"), std::string::npos);
}

}  // namespace
}  // namespace fulcrum::haptics
