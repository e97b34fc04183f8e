// Breakpoint-preserving smoothing: the curve passes through every breakpoint's position, averages a
// 9 Hz tremor and white noise away between breakpoints, keeps a sharp edge that a plain smoothing
// spline rounds off, and refuses malformed input.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "fulcrum/skill.hpp"
#include "fulcrum/sim/synthetic.hpp"
#include "test_support.hpp"

namespace fulcrum::skill {
namespace {

using sim::SyntheticDemonstration;
using sim::SyntheticOptions;
using sim::makeSyntheticDemonstration;

SyntheticOptions cleanOf(SyntheticOptions o) {
  o.noise = 0.0;
  o.tremor = 0.0;
  o.jaw_noise = 0.0;
  o.force_noise = 0.0;
  return o;
}

double rmsError(const SmoothedPath& s, const io::ArmTrack& clean) {
  double e = 0.0;
  for (std::size_t i = 0; i < clean.size(); ++i)
    e += (s.position(clean.time[i]) - clean.position[i]).squaredNorm();
  return std::sqrt(e / static_cast<double>(clean.size()));
}

TEST(Smoothing, PassesThroughEveryBreakpoint) {
  for (double rate : {30.0, 100.0, 1000.0}) {
    SyntheticOptions o;
    o.rate = rate;
    o.noise = 0.3e-3;
    const SyntheticDemonstration d = makeSyntheticDemonstration(o);
    for (const io::ArmTrack& arm : d.demo.arms) {
      const SmoothedPath s = smoothWithBreakpoints(arm.time, arm.position, breakpointsOf(detectEvents(arm)));
      ASSERT_GE(s.breakpoints().size(), 8U) << "rate " << rate;
      for (std::size_t k = 0; k < s.breakpoints().size(); ++k) {
        EXPECT_LE((s.position(s.breakpoints()[k]) - s.breakpointPositions()[k]).norm(), 1e-9)
            << "rate " << rate << " breakpoint " << k;  // the issue asks ≤ 0.1 mm
      }
    }
  }
}

TEST(Smoothing, SuppressesTremorAndNoise) {
  for (double rate : {30.0, 100.0, 1000.0}) {
    for (double sigma : {0.0, 0.1e-3, 0.3e-3}) {
      SyntheticOptions o;
      o.rate = rate;
      o.noise = sigma;
      o.seed = test::kSeed;
      const SyntheticDemonstration d = makeSyntheticDemonstration(o),
                                   c = makeSyntheticDemonstration(cleanOf(o));
      for (std::size_t a = 0; a < 2; ++a) {
        const io::ArmTrack& arm = d.demo.arms[a];
        const SmoothedPath s =
            smoothWithBreakpoints(arm.time, arm.position, breakpointsOf(detectEvents(arm)));
        double raw = 0.0;
        for (std::size_t i = 0; i < arm.size(); ++i)
          raw += (arm.position[i] - c.demo.arms[a].position[i]).squaredNorm();
        raw = std::sqrt(raw / static_cast<double>(arm.size()));
        const double smoothed = rmsError(s, c.demo.arms[a]);
        // Tremor alone (0.3 mm at 9 Hz, RMS 0.21 mm): 0.08–0.10 mm left, most of it the spline's lag
        // on the fastest arcs. At 30 Hz a 0.1 s knot span holds 3 samples: less to average.
        EXPECT_LT(smoothed, (rate < 50.0 ? 0.65 : 0.5) * raw) << "rate " << rate << " sigma " << sigma;
        std::printf("rate %4.0f Hz σ %.1f mm %s: RMS error %.3f mm raw, %.3f mm smoothed\n", rate,
                    sigma * 1e3, arm.name.c_str(), raw * 1e3, smoothed * 1e3);
      }
    }
  }
}

TEST(Smoothing, KeepsAnEdgeAtABreakpoint) {
  // The thread pickup: down at 40 mm/s, a 0.3 s dwell at the bottom, up again; the speed jumps at the
  // dwell's ends (t = 0.85 and 1.15 s). 100 Hz, 0.1 mm noise, 0.3 mm tremor at 9 Hz.
  std::vector<double> t;
  std::vector<Eigen::Vector3d> p, clean;
  std::mt19937_64 rng(test::kSeed);
  std::normal_distribution<double> g(0.0, 0.1e-3);
  for (int i = 0; i <= 200; ++i) {
    t.push_back(0.01 * i);
    clean.emplace_back(0.0, 0.0, -0.04 * std::max(0.0, std::abs(t.back() - 1.0) - 0.15));
    p.push_back(clean.back() + Eigen::Vector3d(g(rng), g(rng), g(rng)) +
                0.3e-3 * std::sin(2 * std::numbers::pi * 9.0 * t.back()) * Eigen::Vector3d::UnitZ());
  }
  const SmoothedPath with = smoothWithBreakpoints(t, p, {{0.85, 1}, {1.15, -1}});
  const SmoothedPath without = smoothWithBreakpoints(t, p, {});
  for (double corner : {0.85, 1.15}) {
    EXPECT_LT(with.position(corner).norm(), 0.1e-3) << corner;     // the issue: within 0.1 mm
    EXPECT_GT(without.position(corner).norm(), 0.3e-3) << corner;  // a plain spline rounds it off
  }
}

TEST(Smoothing, RefusesMalformedInput) {
  std::vector<double> t(20);
  std::vector<Eigen::Vector3d> p(20, Eigen::Vector3d::Zero());
  for (int i = 0; i < 20; ++i) t[static_cast<std::size_t>(i)] = 0.01 * i;
  EXPECT_NO_THROW((void)smoothWithBreakpoints(t, p, {}));
  std::vector<Eigen::Vector3d> short_p(p.begin(), p.end() - 1);
  EXPECT_THROW((void)smoothWithBreakpoints(t, short_p, {}), InvalidInput);
  std::vector<Eigen::Vector3d> nan_p = p;
  nan_p[7].x() = std::nan("");
  EXPECT_NE(test::invalidInputMessage([&] { (void)smoothWithBreakpoints(t, nan_p, {}); }).find("sample 7"),
            std::string::npos);
  std::vector<double> back = t;
  back[5] = back[4];
  EXPECT_NE(test::invalidInputMessage([&] { (void)smoothWithBreakpoints(back, p, {}); }).find("sample 5"),
            std::string::npos);
  std::vector<double> few(t.begin(), t.begin() + 5);
  std::vector<Eigen::Vector3d> few_p(p.begin(), p.begin() + 5);
  EXPECT_THROW((void)smoothWithBreakpoints(few, few_p, {}), InvalidInput);
  SmoothingOptions bad;
  bad.knot_spacing = 0.0;
  EXPECT_THROW((void)smoothWithBreakpoints(t, p, {}, bad), InvalidInput);
}

}  // namespace
}  // namespace fulcrum::skill
