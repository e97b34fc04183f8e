// The 1 kHz teleoperation simulation: issue 9's targets for the compensator at 1000 N/m palpation
// (5 seeds, mean), issue 21's untuned tissue and surfaces, the baselines' known weaknesses,
// determinism, and option checks. The table in
// docs/haptics.md comes from the same functions (benchmarks/haptics/teleop_table.cpp).
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "fulcrum/haptics.hpp"
#include "fulcrum/sim/teleoperation.hpp"
#include "test_support.hpp"

namespace fulcrum::sim {
namespace {

TeleopMetrics mean(const TeleopOptions& o, int seeds = 5) {
  TeleopMetrics sum;
  for (int s = 1; s <= seeds; ++s) {
    TeleopOptions run = o;
    run.seed = static_cast<std::uint64_t>(s);
    TeleopOptions ref = run;
    ref.method = FeedbackMethod::kRaw;
    ref.network = {};
    const TeleopMetrics m = compareTeleoperation(simulateTeleoperation(run), simulateTeleoperation(ref));
    sum.force_rmse += m.force_rmse / seeds;
    sum.stiffness_ratio += m.stiffness_ratio / seeds;
    sum.peak_ratio += m.peak_ratio / seeds;
    sum.drift += m.drift / seeds;
    sum.hf_ratio += m.hf_ratio / seeds;
    sum.channel_energy += m.channel_energy / seeds;
  }
  return sum;
}

// Issue 9, at 1000 N/m palpation: RMSE ≤ 0.3 N at ≤ 150 ms and ≤ 0.4 N at 600 ms; stiffness ≥ 0.8 of
// true at ≤ 150 ms and ≥ 0.7 at 300 ms; peak ≤ 1.3× at ≤ 150 ms; drift ≤ 0.1 mm.
TEST(TeleoperationTest, CompensatorMeetsTheTargetsAt1000NPerM) {
  for (double rtt : {0.05, 0.15, 0.3, 0.6}) {
    TeleopOptions o;
    o.network.round_trip = rtt;
    const TeleopMetrics m = mean(o);
    std::printf("ours, RTT %3.0f ms: RMSE %.3f N, stiffness %.2f, peak %.2f, drift %.4f mm, HF %.2f\n",
                rtt * 1e3, m.force_rmse, m.stiffness_ratio, m.peak_ratio, m.drift * 1e3, m.hf_ratio);
    EXPECT_LE(m.force_rmse, rtt <= 0.15 ? 0.3 : 0.4) << rtt;
    if (rtt <= 0.15) {
      EXPECT_GE(m.stiffness_ratio, 0.8) << rtt;
      EXPECT_LE(m.peak_ratio, 1.3) << rtt;
    }
    if (rtt <= 0.3) {
      EXPECT_GE(m.stiffness_ratio, 0.7) << rtt;
    }
    EXPECT_LE(m.drift, 1e-4) << rtt;
  }
}

// Stable (high-frequency force ≤ 2× the undelayed run's) at every delay ≤ 600 ms with 20 % jitter and
// 5 % loss each way.
TEST(TeleoperationTest, CompensatorIsStableWithJitterAndLoss) {
  for (double rtt : {0.05, 0.15, 0.3, 0.6}) {
    TeleopOptions o;
    o.network = {rtt, 0.2, 0.05};
    const TeleopMetrics m = mean(o);
    std::printf("ours, RTT %3.0f ms, 20 %% jitter, 5 %% loss: RMSE %.3f N, HF %.2f, energy %.2f mJ\n",
                rtt * 1e3, m.force_rmse, m.hf_ratio, m.channel_energy * 1e3);
    EXPECT_LE(m.hf_ratio, 2.0) << rtt;
    EXPECT_LE(m.force_rmse, 0.4) << rtt;
  }
}

// The baselines' known weaknesses, as measured here: raw feedback puts net energy into the hand from
// 50 ms, has lost the stiffness at 150 ms and oscillates (high-frequency force > 2×) at 600 ms with
// 20 % jitter and 5 % loss; wave
// variables are passive but feel soft (≤ 0.4 of true stiffness at 150 ms); low-pass is far behind.
TEST(TeleoperationTest, BaselinesShowTheirKnownWeaknesses) {
  TeleopOptions o;
  o.method = FeedbackMethod::kRaw;
  o.network.round_trip = 0.05;
  EXPECT_GT(mean(o, 3).channel_energy, 0.002);  // the display did net work on the hand: active
  o.network.round_trip = 0.15;
  const TeleopMetrics raw150 = mean(o, 3);
  EXPECT_LT(raw150.stiffness_ratio, 0.8);
  EXPECT_GT(raw150.channel_energy, 0.01);
  o.network = {0.6, 0.2, 0.05};
  EXPECT_GT(mean(o, 3).hf_ratio, 2.0);
  o.network = {0.15, 0.0, 0.0};
  o.method = FeedbackMethod::kWaveVariables;
  const TeleopMetrics wave = mean(o, 3);
  EXPECT_LE(wave.stiffness_ratio, 0.4);
  EXPECT_LE(wave.channel_energy, 0.0);  // passive
  o.method = FeedbackMethod::kCompensated;
  const TeleopMetrics ours = mean(o, 3);
  o.method = FeedbackMethod::kLowPass;
  const TeleopMetrics lowpass = mean(o, 3);
  EXPECT_LT(3.0 * ours.force_rmse, lowpass.force_rmse);
}

TEST(TeleoperationTest, OtherScenariosStayStableWithTheCompensator) {
  for (TeleopScenario s :
       {TeleopScenario::kStiffnessStep, TeleopScenario::kBeatingSurface, TeleopScenario::kIncision}) {
    TeleopOptions o;
    o.scenario = s;
    o.network = {0.3, 0.1, 0.01};
    const TeleopMetrics m = mean(o, 2);
    EXPECT_LE(m.hf_ratio, 2.0) << static_cast<int>(s);
    EXPECT_LE(m.force_rmse, 0.4) << static_cast<int>(s);
    EXPECT_LE(m.peak_ratio, 1.3) << static_cast<int>(s);
  }
  TeleopOptions o;
  o.scenario = TeleopScenario::kIncision;
  EXPECT_TRUE(std::isnan(mean(o, 1).stiffness_ratio));
}

// Issue 21: the scenarios the developers did not tune the local model to — stiffening (exponential)
// and Hunt–Crossley tissue, a surface 1.5 mm deeper or shallower than the model's prior, a tear to
// half the stiffness mid-press, the incision — at 150 and 400 ms RTT with 10 % jitter and 2 % loss,
// 5 seeds each. Every seed: RMSE against the undelayed display ≤ 0.3 N (150 ms) / 0.5 N (400 ms),
// perceived stiffness within [0.8, 1.25] at 150 ms, a tear felt within 0.25 s at 150 ms, no growing
// oscillation (high-frequency force ≤ 3.5× the undelayed run's; the re-locations of a wrong surface
// make it rougher than the ≤ 2× of the palpation tests), and the mean RMSE below every baseline's;
// free-air force ≤ 0.05 N (the surface 1.5 mm deeper than the prior included: `confirm_contact`)
// and energy into the hand ≤ 5 % of the undelayed loading work.
TEST(TeleoperationTest, Issue21ScenariosWithUntunedTissue) {
  struct Case {
    const char* name;
    TeleopOptions o;
  };
  std::vector<Case> cases;
  TeleopOptions base;
  base.network.jitter = 0.1;
  base.network.loss = 0.02;
  cases.push_back({"kelvin-voigt", base});
  TeleopOptions o = base;
  o.tissue_law = TissueLaw::kExponential;
  cases.push_back({"exponential", o});
  o = base;
  o.tissue_law = TissueLaw::kHuntCrossley;
  cases.push_back({"hunt-crossley", o});
  o = base;
  o.surface_offset = 1.5e-3;
  cases.push_back({"surface +1.5 mm", o});
  o = base;
  o.surface_offset = -1.5e-3;
  cases.push_back({"surface -1.5 mm", o});
  o = base;
  o.scenario = TeleopScenario::kTear;
  cases.push_back({"tear 0.5x", o});
  o = base;
  o.scenario = TeleopScenario::kIncision;
  cases.push_back({"incision", o});
  for (const Case& c : cases) {
    for (double rtt : {0.15, 0.4}) {
      double ours_rmse = 0.0;
      for (int seed = 1; seed <= 5; ++seed) {
        TeleopOptions run = c.o;
        run.seed = static_cast<std::uint64_t>(seed);
        run.network.round_trip = rtt;
        TeleopOptions ref = run;
        ref.method = FeedbackMethod::kRaw;
        ref.network = {};
        const TeleopTrace tr = simulateTeleoperation(run);
        const TeleopMetrics m = compareTeleoperation(tr, simulateTeleoperation(ref));
        std::printf("%-16s RTT %3.0f seed %d: RMSE %.3f N, stiffness %.2f, free air %.3f N, tear %.3f s, "
                    "energy %.3f, HF %.2f\n",
                    c.name, rtt * 1e3, seed, m.force_rmse, m.stiffness_ratio, m.free_air_force, m.tear_time,
                    m.energy_ratio, m.hf_ratio);
        ours_rmse += m.force_rmse / 5;
        EXPECT_LE(m.force_rmse, rtt < 0.2 ? 0.3 : 0.5) << c.name << " " << rtt << " " << seed;
        if (rtt < 0.2 && !std::isnan(m.stiffness_ratio)) {
          EXPECT_GE(m.stiffness_ratio, 0.8) << c.name << " " << seed;
          EXPECT_LE(m.stiffness_ratio, 1.25) << c.name << " " << seed;
        }
        if (rtt < 0.2 && c.o.scenario == TeleopScenario::kTear) {
          EXPECT_LE(m.tear_time, 0.25) << seed;
        }
        EXPECT_LE(m.hf_ratio, 3.5) << c.name << " " << rtt << " " << seed;
        EXPECT_LE(m.free_air_force, 0.05) << c.name << " " << rtt << " " << seed;
        EXPECT_LE(m.energy_ratio, 0.05) << c.name << " " << rtt << " " << seed;
      }
      for (FeedbackMethod b : {FeedbackMethod::kRaw, FeedbackMethod::kLowPass, FeedbackMethod::kWaveVariables,
                               FeedbackMethod::kPassivityOnly}) {
        TeleopOptions other = c.o;
        other.method = b;
        other.network.round_trip = rtt;
        EXPECT_LT(ours_rmse, mean(other).force_rmse) << c.name << " " << rtt << " vs " << methodName(b);
      }
    }
  }
}

TEST(TeleoperationTest, SameSeedSameRun) {
  TeleopOptions o;
  o.network = {0.15, 0.2, 0.05, true};
  const TeleopTrace a = simulateTeleoperation(o), b = simulateTeleoperation(o);
  EXPECT_EQ(a.f_display, b.f_display);
  EXPECT_EQ(a.x_slave, b.x_slave);
  o.seed = 2;
  EXPECT_NE(simulateTeleoperation(o).f_display, a.f_display);
}

TEST(TeleoperationTest, BadOptionsAreNamed) {
  TeleopOptions o;
  o.tissue_stiffness = -1.0;
  EXPECT_NE(test::invalidInputMessage([&] { (void)simulateTeleoperation(o); }).find("tissue_stiffness"),
            std::string::npos);
  o = {};
  o.network.round_trip = NAN;
  EXPECT_NE(test::invalidInputMessage([&] { (void)simulateTeleoperation(o); }).find("round_trip"),
            std::string::npos);
  o = {};
  o.surface_offset = NAN;
  EXPECT_NE(test::invalidInputMessage([&] { (void)simulateTeleoperation(o); }).find("surface_offset"),
            std::string::npos);
  o = {};
  o.tear_factor = 0.0;
  EXPECT_NE(test::invalidInputMessage([&] { (void)simulateTeleoperation(o); }).find("tear"), std::string::npos);
  o = {};
  o.network.loss = 1.5;
  EXPECT_NE(test::invalidInputMessage([&] { (void)simulateTeleoperation(o); }).find("loss"),
            std::string::npos);
  TeleopTrace shorter = simulateTeleoperation(TeleopOptions{});
  TeleopTrace ref = shorter;
  shorter.time.pop_back();
  EXPECT_NE(test::invalidInputMessage([&] { (void)compareTeleoperation(shorter, ref); }).find("reference"),
            std::string::npos);
}

}  // namespace
}  // namespace fulcrum::sim
