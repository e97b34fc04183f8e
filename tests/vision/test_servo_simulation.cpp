// The closed-loop servo simulation (sim::ServoScene): Monte Carlo of PBVS-only against PBVS → IBVS
// switching over 300 targets under the paper's error sources; the perfect-model decay rate; the
// switch's continuity; a wrong stereo calibration and a 30° / 10 mm registration (the servo's on-line
// corrections); the fulcrum held throughout.
#include <algorithm>
#include <cstdio>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "fulcrum/sim/servo_scene.hpp"
#include "test_support.hpp"

namespace fulcrum::sim {
namespace {

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

struct Summary {
  int runs = 0, converged = 0;
  std::vector<double> final_error, pbvs_error, jump, switched_error;
  double worst_fulcrum = 0;
};

Summary monteCarlo(const ServoScene& scene, const ServoErrors& em, const ServoLoopOptions& ls, int runs, std::uint64_t seed,
                   bool start_in_view = false) {
  std::mt19937_64 rng(seed);
  Summary s;
  for (int i = 0; i < runs; ++i) {
    Vector3d start, target;
    EXPECT_TRUE(drawServoTask(scene, rng, start, target, 100, start_in_view)) << "run " << i << ": no reachable task drawn";
    const ServoRun r = runServo(scene, start, target, em, ls, rng);
    EXPECT_EQ(r.failure, Status::kOk) << "run " << i << ": " << core::toString(r.failure);
    ++s.runs;
    if (r.converged) ++s.converged;
    if (!r.converged) {
      std::printf("  run %d not settled: spread %.3f mm, final error %.3f mm, switch at %.2f s\n", i,
                  1e3 * r.settle_spread, 1e3 * r.final_error, r.switch_time);
    }
    s.final_error.push_back(r.final_error);
    s.pbvs_error.push_back(r.pbvs_error);
    if (r.switch_time >= 0) {
      s.jump.push_back(r.max_switch_jump);
      s.switched_error.push_back(r.final_error);
    }
    s.worst_fulcrum = std::max(s.worst_fulcrum, r.worst_fulcrum);
  }
  return s;
}

TEST(ServoSimulation, PerfectModelDecaysByOneMinusLambdaT) {
  const ServoScene scene;
  ServoErrors em;
  em.deflection = em.registration_angle_deg = em.registration_offset = 0;
  em.extrinsic_angle_deg = em.baseline_error = em.focal_error = em.noise_px = 0;
  ServoLoopOptions ls;
  ls.record = true;
  ls.duration = 3.0;
  ls.servo.switch_distance = 1.0;   // IBVS from the first frame
  ls.servo.max_speed = 1.0;         // no saturation
  ls.servo.blend_time = 1e-6;       // no continuity term
  ls.servo.ibvs_gain = 1.0;         // λT = 1/30: steps small against the depth, so the map is linear to 1e-3
  std::mt19937_64 rng(test::kSeed + 700);
  int checked = 0;
  for (int run = 0; run < 5; ++run) {
    Vector3d start, target;
    ASSERT_TRUE(drawServoTask(scene, rng, start, target));
    const ServoRun r = runServo(scene, start, target, em, ls, rng);
    ASSERT_EQ(r.failure, Status::kOk);
    const double expected = 1.0 - ls.servo.ibvs_gain / ls.frame_rate;
    for (std::size_t k = 2; k + 1 < r.frames.size(); ++k) {
      const ServoFrame& a = r.frames[k];
      const ServoFrame& b = r.frames[k + 1];
      // Pure IBVS frames only: at the switch frame the continuity term still commands the previous law.
      if (r.frames[k - 1].mode != vision::ServoMode::kIbvs || a.mode != vision::ServoMode::kIbvs ||
          b.mode != vision::ServoMode::kIbvs || a.image_error < 1e-6) {
        continue;
      }
      EXPECT_NEAR(b.image_error / a.image_error, expected, 1e-3) << "run " << run << " frame " << k;
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
}

TEST(ServoSimulation, MonteCarloSwitchingReachesTheTargetPbvsDoesNot) {
  const ServoScene scene;
  const int runs = std::max(300, static_cast<int>(test::randomCount(300)));
  const ServoErrors em;  // deflection 3 mm, registration 3° / 4 mm, stereo 0.5° / 5 %, focal 2 %, 0.3 px
  ServoLoopOptions switching;
  const Summary sw = monteCarlo(scene, em, switching, runs, test::kSeed + 701);
  // The paper's PBVS-only baseline: without the servo's on-line corrections (with them PBVS alone
  // comes to ~1 mm, measured in docs/vision.md).
  ServoLoopOptions pbvs_only;
  pbvs_only.servo.allow_ibvs = false;
  pbvs_only.servo.refine_extrinsics = false;
  pbvs_only.servo.recover_registration = false;
  const Summary pb = monteCarlo(scene, em, pbvs_only, runs, test::kSeed + 701);
  const double ibvs95 = percentile(sw.final_error, 0.95), pbvs50 = percentile(pb.final_error, 0.5);
  std::printf("[ servo ] %d runs at 0.3 px: switching converged %d, final error p50 %.3f mm p95 %.3f mm max %.3f mm; "
              "PBVS-only converged %d, error p50 %.2f mm p95 %.2f mm; switch jump p95 %.4f, max %.4f; worst fulcrum "
              "%.2e m\n",
              runs, sw.converged, 1e3 * percentile(sw.final_error, 0.5), 1e3 * ibvs95, 1e3 * percentile(sw.final_error, 1.0),
              pb.converged, 1e3 * pbvs50, 1e3 * percentile(pb.final_error, 0.95), percentile(sw.jump, 0.95),
              percentile(sw.jump, 1.0), std::max(sw.worst_fulcrum, pb.worst_fulcrum));
  EXPECT_EQ(sw.converged, runs);
  EXPECT_EQ(pb.converged, runs);
  EXPECT_LE(ibvs95, 1e-3);
  EXPECT_GT(pbvs50, 2e-3) << "PBVS alone should be several mm off, as in the paper";
  // A run whose tool is seen near the target on its first frame starts in IBVS (no switch to measure).
  EXPECT_GE(static_cast<int>(sw.jump.size()), runs * 95 / 100) << "runs that switched PBVS -> IBVS";
  EXPECT_LE(percentile(sw.jump, 1.0), 0.01) << "command jump at the switch above 1 % of the pre-switch command";
  EXPECT_LE(std::max(sw.worst_fulcrum, pb.worst_fulcrum), 1e-9);
}

TEST(ServoSimulation, HalfPixelNoiseAndStressRegistration) {
  const ServoScene scene;
  ServoErrors em;
  em.noise_px = 0.5;
  const ServoLoopOptions ls;
  const Summary half = monteCarlo(scene, em, ls, 100, test::kSeed + 702);
  em.noise_px = 0.3;
  em.registration_angle_deg = 30;
  em.registration_offset = 0.010;
  const Summary stress = monteCarlo(scene, em, ls, 100, test::kSeed + 703);
  std::printf("[ servo ] 0.5 px: converged %d/100, error p95 %.3f mm; 30 deg registration: converged %d/100, "
              "switched to IBVS %zu/100 with error p95 %.3f mm there; the rest end PBVS-only, error p50 %.1f mm\n",
              half.converged, 1e3 * percentile(half.final_error, 0.95), stress.converged, stress.switched_error.size(),
              1e3 * percentile(stress.switched_error, 0.95), 1e3 * percentile(stress.final_error, 0.5));
  EXPECT_EQ(half.converged, 100);
  EXPECT_LE(percentile(half.final_error, 0.95), 1.5e-3);
  // Starting anywhere, a tool the cameras never see cannot correct the registration (nothing is
  // searched for blindly): those runs end centimetres off, the others reach the target. Reported.
  const auto reached = std::count_if(stress.final_error.begin(), stress.final_error.end(), [](double e) { return e <= 1e-3; });
  std::printf("[ servo ] 30 deg / 10 mm registration, start anywhere: %td/100 runs end within 1 mm of the target\n", reached);
  EXPECT_GE(stress.converged, 95);
  EXPECT_GE(reached, 70);
}

// Issue 22: a stereo calibration 2° and 5° off in rotation (0.5 px noise, the rest of the paper's errors)
// is refined on line from the tool; both depth sources of the IBVS law.
TEST(ServoSimulation, WrongStereoCalibrationConverges) {
  const ServoScene scene;
  for (const double deg : {0.5, 2.0, 5.0}) {
    ServoErrors em;
    em.noise_px = 0.5;
    em.extrinsic_angle_deg = deg;
    for (const vision::DepthSource depth : {vision::DepthSource::kKinematic, vision::DepthSource::kTriangulated}) {
      if (depth == vision::DepthSource::kTriangulated && deg != 5.0) continue;
      ServoLoopOptions ls;
      ls.servo.depth = depth;
      const Summary s = monteCarlo(scene, em, ls, 300, test::kSeed + 704);
      const double p95 = percentile(s.final_error, 0.95);
      std::printf("[ servo ] stereo rotation %.1f deg, %s depth: converged %d/300, error p50 %.3f mm p95 %.3f mm max %.3f mm\n",
                  deg, depth == vision::DepthSource::kKinematic ? "chain" : "triangulated", s.converged,
                  1e3 * percentile(s.final_error, 0.5), 1e3 * p95, 1e3 * percentile(s.final_error, 1.0));
      EXPECT_EQ(s.converged, 300) << deg << " deg";
      EXPECT_LE(p95, 1e-3) << deg << " deg";
    }
  }
  // Without the refinement 5° loses runs: the target's depth is the wrong model's.
  ServoErrors em;
  em.noise_px = 0.5;
  em.extrinsic_angle_deg = 5;
  ServoLoopOptions ls;
  ls.servo.refine_extrinsics = false;
  const Summary s = monteCarlo(scene, em, ls, 100, test::kSeed + 704);
  std::printf("[ servo ] stereo rotation 5 deg unrefined: converged %d/100, error p95 %.1f mm\n", s.converged,
              1e3 * percentile(s.final_error, 0.95));
  EXPECT_GT(percentile(s.final_error, 0.95), 5e-3);
}

// Issue 22: a registration 30° and 10 mm off, the tool starting in view: the servo's on-line
// registration (umeyama on chain/triangulated pairs) brings the p95 under 1 mm; without it the tool ends
// centimetres off, often out of the image.
TEST(ServoSimulation, RegistrationRecoveryAt30Degrees) {
  const ServoScene scene;
  ServoErrors em;
  em.registration_angle_deg = 30;
  em.registration_offset = 0.010;
  const ServoLoopOptions ls;
  const Summary s = monteCarlo(scene, em, ls, 300, test::kSeed + 705, true);
  ServoLoopOptions off;
  off.servo.recover_registration = false;
  const Summary u = monteCarlo(scene, em, off, 300, test::kSeed + 705, true);
  std::printf("[ servo ] 30 deg / 10 mm registration, start in view: converged %d/300, p50 %.3f mm p95 %.3f mm max %.1f mm; "
              "without the recovery p95 %.1f mm\n",
              s.converged, 1e3 * percentile(s.final_error, 0.5), 1e3 * percentile(s.final_error, 0.95),
              1e3 * percentile(s.final_error, 1.0), 1e3 * percentile(u.final_error, 0.95));
  EXPECT_GE(s.converged, 295);
  EXPECT_LE(percentile(s.final_error, 0.95), 1e-3);
  EXPECT_GT(percentile(u.final_error, 0.95), 10e-3);
  EXPECT_LE(s.worst_fulcrum, 1e-9);
}

}  // namespace
}  // namespace fulcrum::sim
