// The event detector: the dwell definition exactly (anchored at the window's first sample, full
// windows only, overlapping windows merged), and why not the centroid; gripper and force events with
// hysteresis; on the synthetic generator (30 and 100 Hz, σ 0.1 and 0.3 mm, tremor 0.3 mm at 9 Hz)
// dwell boundary F1 ≥ 0.95 at ±0.2 s, median offset ≤ 1 sample, gripper events within ±1 sample.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fulcrum/skill.hpp"
#include "fulcrum/sim/synthetic.hpp"
#include "test_support.hpp"

namespace fulcrum::skill {
namespace {

using sim::SyntheticDemonstration;
using sim::SyntheticOptions;
using sim::SyntheticTruth;
using sim::makeSyntheticDemonstration;
using sim::syntheticTranscription;

// Still for 0.5 s at 100 Hz, then 40 mm/s along x for 0.5 s.
void holdThenMove(std::vector<double>& t, std::vector<Eigen::Vector3d>& p) {
  for (int i = 0; i < 100; ++i) {
    t.push_back(0.01 * i);
    p.emplace_back(std::max(0.0, 0.04 * (t.back() - 0.5)), 0.0, 0.0);
  }
}

TEST(Dwell, ExactDefinitionAnchoredAtTheFirstSample) {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> p;
  holdThenMove(t, p);
  const std::vector<SampleRange> d = detectDwells(t, p, DwellOptions{1.5e-3, 0.2, 0.0});
  ASSERT_EQ(d.size(), 1U);
  EXPECT_EQ(d[0].begin, 0U);
  // The last window that holds starts at 0.33 s (at 0.53 s the tool is 1.2 mm on; at 0.54 s 1.6 mm).
  EXPECT_EQ(d[0].end, 54U);
  // A shorter hold at the end is not a full window: no dwell.
  std::vector<double> t2(t.begin(), t.begin() + 15);
  std::vector<Eigen::Vector3d> p2(p.begin(), p.begin() + 15);
  EXPECT_TRUE(detectDwells(t2, p2).empty());
  std::vector<double> t3(t.begin(), t.begin() + 21);  // exactly 0.2 s
  std::vector<Eigen::Vector3d> p3(p.begin(), p.begin() + 21);
  EXPECT_EQ(detectDwells(t3, p3).size(), 1U);
}

// A drift at 10 mm/s moves 2 mm per window: every sample is within 1 mm of the window's centroid, but
// not within 1.5 mm of its first sample. The centroid definition (DESIGN.md: boundary F1 0.30) would
// call the whole drift a dwell; the shipped one does not.
TEST(Dwell, TheCentroidDefinitionIsNotWhatShips) {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < 200; ++i) {
    t.push_back(0.01 * i);
    p.emplace_back(0.01 * t.back(), 0.0, 0.0);
  }
  EXPECT_TRUE(detectDwells(t, p).empty());
  int centroid_windows = 0;
  for (std::size_t i = 0; i + 20 < t.size(); ++i) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (std::size_t k = i; k <= i + 20; ++k) c += p[k] / 21.0;
    bool inside = true;
    for (std::size_t k = i; k <= i + 20; ++k) inside = inside && (p[k] - c).norm() <= 1.5e-3;
    centroid_windows += inside;
  }
  EXPECT_EQ(centroid_windows, 180);  // every window
}

TEST(Dwell, OverlappingWindowsMergeAndOptionsAreChecked) {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> p;
  // Hold, a 5 mm hop (one sample), hold: two dwells; the hop splits them (raw samples: no smoothing).
  for (int i = 0; i < 120; ++i) {
    t.push_back(0.01 * i);
    p.emplace_back(i < 60 ? 0.0 : 5e-3, 0.0, 0.0);
  }
  const std::vector<SampleRange> d = detectDwells(t, p, DwellOptions{1.5e-3, 0.2, 0.0});
  ASSERT_EQ(d.size(), 2U);
  EXPECT_EQ(d[0].begin, 0U);
  EXPECT_EQ(d[0].end, 60U);
  EXPECT_EQ(d[1].begin, 60U);
  EXPECT_EQ(d[1].end, 120U);
  EXPECT_THROW((void)detectDwells(t, std::vector<Eigen::Vector3d>(3)), InvalidInput);
  EXPECT_NE(test::invalidInputMessage([&] {
              (void)detectDwells(t, p, DwellOptions{0.0, 0.2});
            }).find("radius"),
            std::string::npos);
  EXPECT_NE(test::invalidInputMessage([&] {
              (void)detectDwells(t, p, DwellOptions{1e-3, -1.0});
            }).find("duration"),
            std::string::npos);
}

// The bound that spares re-checking a dwelling window changes nothing: the same ranges as checking
// every sample of every window, on generator data at 30 Hz to 1 kHz, raw and smoothed.
// Every window checked sample by sample, overlapping windows merged.
std::vector<SampleRange> naiveDwells(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& p,
                                     double r) {
  std::vector<SampleRange> out;
  for (std::size_t i = 0; i < t.size(); ++i) {
    std::size_t k = i + 1;
    bool inside = true;
    for (; k < t.size() && t[k] - t[i] <= 0.2 * (1 + 1e-9); ++k) inside = inside && (p[k] - p[i]).norm() <= r;
    if (!inside || !(t.back() - t[i] >= 0.2 * (1 - 1e-9))) continue;  // the recording covers the window
    if (!out.empty() && i < out.back().end) {
      out.back().end = std::max(out.back().end, k);
    } else {
      out.push_back({i, k});
    }
  }
  return out;
}

TEST(Dwell, SameAsTheNaiveScan) {
  const auto naive = naiveDwells;
  for (double rate : {30.0, 44.0, 250.0, 1000.0}) {
    for (double sigma : {0.0, 0.3e-3}) {
      SyntheticOptions o;
      o.rate = rate;
      o.noise = sigma;
      const SyntheticDemonstration g = makeSyntheticDemonstration(o);
      const io::ArmTrack& arm = g.demo.arms[0];
      for (double r : {0.5e-3, 1.5e-3}) {
        const std::vector<SampleRange> fast = detectDwells(arm.time, arm.position, DwellOptions{r, 0.2, 0.0});
        const std::vector<SampleRange> slow = naive(arm.time, arm.position, r);
        ASSERT_EQ(fast.size(), slow.size()) << rate << " " << sigma << " " << r;
        for (std::size_t j = 0; j < fast.size(); ++j) {
          EXPECT_EQ(fast[j].begin, slow[j].begin);
          EXPECT_EQ(fast[j].end, slow[j].end);
        }
        if (r == 1.5e-3) {
          EXPECT_FALSE(fast.empty());
        }
      }
    }
  }
}

// The hard cases for the search that skips starts inside a range: a random walk whose step keeps
// windows near the radius (holds that start, fail and resume at random), irregular sample times,
// and short windows (10 samples) as well as long ones (200).
TEST(Dwell, SameAsTheNaiveScanOnARandomWalk) {
  std::mt19937 rng(test::kSeed);
  for (double rate : {50.0, 1000.0}) {
    for (double step : {0.01e-3, 0.06e-3, 0.1e-3}) {
      std::normal_distribution<double> walk(0.0, step * std::sqrt(1000.0 / rate));
      std::uniform_real_distribution<double> jitter(0.5, 1.5);
      std::vector<double> t{0.0};
      std::vector<Eigen::Vector3d> p{Eigen::Vector3d::Zero()};
      for (int i = 1; i < static_cast<int>(20.0 * rate); ++i) {
        t.push_back(t.back() + jitter(rng) / rate);
        p.push_back(p.back() + Eigen::Vector3d(walk(rng), walk(rng), walk(rng)));
      }
      const std::vector<SampleRange> fast = detectDwells(t, p, DwellOptions{1.5e-3, 0.2, 0.0});
      const std::vector<SampleRange> slow = naiveDwells(t, p, 1.5e-3);
      ASSERT_EQ(fast.size(), slow.size()) << rate << " " << step;
      for (std::size_t j = 0; j < fast.size(); ++j) {
        EXPECT_EQ(fast[j].begin, slow[j].begin) << rate << " " << step << " " << j;
        EXPECT_EQ(fast[j].end, slow[j].end) << rate << " " << step << " " << j;
      }
      std::printf("rate %.0f Hz, step %.2f mm: %zu dwells\n", rate, step * 1e3, fast.size());
      EXPECT_GT(fast.size(), 0U) << "the walk must make some windows hold";
    }
  }
}

TEST(Events, GripperAndForceWithHysteresis) {
  io::ArmTrack a;
  a.name = "left";
  const double jaw[] = {0.8, 0.5, 0.29, 0.35, 0.38, 0.32, 0.41, 0.39, 0.2, 0.8};
  const double force[] = {0.0, 0.2, 0.6, 0.4, 0.35, 0.29, 0.45, 0.51, 0.1, 0.0};
  for (int i = 0; i < 10; ++i) {
    a.time.push_back(0.1 * i);
    a.position.emplace_back(0.01 * i, 0.0, 0.0);  // moving: no dwells
    a.orientation.push_back(Eigen::Quaterniond::Identity());
    a.jaw.push_back(jaw[i]);
    a.force.emplace_back(0.0, 0.0, force[i]);
  }
  const std::vector<Event> e = detectEvents(a);
  std::vector<std::pair<EventKind, std::size_t>> got;
  for (const Event& x : e) got.emplace_back(x.kind, x.sample);
  const std::vector<std::pair<EventKind, std::size_t>> expected = {
      {EventKind::kGripperClose, 2}, {EventKind::kForceOn, 2},    {EventKind::kForceOff, 5},
      {EventKind::kGripperOpen, 6},  {EventKind::kForceOn, 7},    {EventKind::kGripperClose, 8},
      {EventKind::kForceOff, 8},     {EventKind::kGripperOpen, 9}};
  EXPECT_EQ(got, expected);
  EXPECT_NE(test::invalidInputMessage([&] {
              (void)detectEvents(a, EventOptions{{}, 0.4, 0.3, 0.5, 0.3});
            }).find("jaw_open"),
            std::string::npos);
  EXPECT_NE(test::invalidInputMessage([&] {
              (void)detectEvents(a, EventOptions{{}, 0.3, 0.4, 0.3, 0.5});
            }).find("force_on"),
            std::string::npos);
  a.jaw.pop_back();
  EXPECT_THROW((void)detectEvents(a), InvalidInput);
}

TEST(Events, BoundaryScore) {
  const BoundaryScore s = scoreBoundaries({1.0, 2.05, 3.5, 9.0}, {1.1, 2.0, 3.0}, 0.2);
  EXPECT_DOUBLE_EQ(s.precision, 0.5);
  EXPECT_NEAR(s.recall, 2.0 / 3.0, 1e-15);
  EXPECT_NEAR(s.f1, 4.0 / 7.0, 1e-15);
  EXPECT_EQ(s.offsets.size(), 2U);
}

// Issue 6 on the generator: dwell boundaries F1 ≥ 0.95 at ±0.2 s, median offset ≤ 1 sample; gripper
// events within ±1 sample.
TEST(Events, RecoverTheGeneratorsTruth) {
  for (double rate : {30.0, 100.0}) {
    for (double sigma : {0.1e-3, 0.3e-3}) {
      std::vector<double> detected_t, truth_t, abs_offsets;
      int gripper_checked = 0;
      for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        SyntheticOptions o;
        o.rate = rate;
        o.noise = sigma;
        o.seed = seed;
        const SyntheticDemonstration g = makeSyntheticDemonstration(o);
        for (std::size_t a = 0; a < g.demo.arms.size(); ++a) {
          const io::ArmTrack& arm = g.demo.arms[a];
          const SyntheticTruth& truth = g.truth[a];
          std::vector<double> det, tru;
          for (const SampleRange& d : detectDwells(arm.time, arm.position))
            det.insert(det.end(), {arm.time[d.begin], arm.time[d.end - 1]});
          for (const SampleRange& d : truth.dwells)
            tru.insert(tru.end(), {arm.time[d.begin], arm.time[d.end - 1]});
          const BoundaryScore s = scoreBoundaries(det, tru, 0.2);
          detected_t.insert(detected_t.end(), det.begin(), det.end());
          truth_t.insert(truth_t.end(), tru.begin(), tru.end());
          for (double off : s.offsets) abs_offsets.push_back(std::abs(off) * rate);
          // Gripper events: the same count, each within one sample.
          std::vector<std::size_t> close, open;
          for (const Event& e : detectEvents(arm)) {
            if (e.kind == EventKind::kGripperClose) close.push_back(e.sample);
            if (e.kind == EventKind::kGripperOpen) open.push_back(e.sample);
          }
          ASSERT_EQ(close.size(), truth.gripper_close.size());
          ASSERT_EQ(open.size(), truth.gripper_open.size());
          for (std::size_t k = 0; k < close.size(); ++k)
            EXPECT_LE(std::abs(static_cast<long>(close[k]) - static_cast<long>(truth.gripper_close[k])), 1);
          for (std::size_t k = 0; k < open.size(); ++k)
            EXPECT_LE(std::abs(static_cast<long>(open[k]) - static_cast<long>(truth.gripper_open[k])), 1);
          gripper_checked += static_cast<int>(close.size() + open.size());
        }
      }
      // Pooled over seeds and arms (each arm scored on its own time axis).
      std::vector<double> sorted = abs_offsets;
      std::sort(sorted.begin(), sorted.end());
      const double median = sorted.empty() ? 1e9 : sorted[sorted.size() / 2];
      const double matched = static_cast<double>(abs_offsets.size());
      const double precision = matched / static_cast<double>(detected_t.size()),
                   recall = matched / static_cast<double>(truth_t.size());
      const double f1 = 2.0 * precision * recall / (precision + recall);
      std::printf(
          "rate %4.0f Hz, sigma %.1f mm: dwell boundary F1 %.3f (P %.3f, R %.3f), median |offset| %.2f "
          "samples; %d gripper events\n",
          rate, sigma * 1e3, f1, precision, recall, median, gripper_checked);
      EXPECT_GE(f1, 0.95) << rate << " " << sigma;
      EXPECT_LE(median, 1.0) << rate << " " << sigma;
      EXPECT_EQ(gripper_checked, 5 * 2 * 2);
    }
  }
}

TEST(Synthetic, TranscriptionReadsBackInJigsawsVocabulary) {
  SyntheticOptions o;
  o.rate = 30.0;
  const SyntheticDemonstration g = makeSyntheticDemonstration(o);
  const std::vector<io::JigsawsGesture> t = syntheticTranscription(g);
  ASSERT_GE(t.size(), 2U);
  std::stringstream s;
  io::writeJigsawsTranscription(s, t);
  const std::vector<io::JigsawsGesture> back = io::readJigsawsTranscription(s, "synthetic.txt");
  ASSERT_EQ(back.size(), t.size());
  for (std::size_t k = 0; k < t.size(); ++k) {
    EXPECT_EQ(back[k].start, t[k].start);
    EXPECT_EQ(back[k].end, t[k].end);
    EXPECT_EQ(back[k].label, "G" + std::to_string(k % 15 + 1));
  }
  EXPECT_EQ(back.back().end, static_cast<long>(g.demo.arms.front().size()));
}

}  // namespace
}  // namespace fulcrum::skill
