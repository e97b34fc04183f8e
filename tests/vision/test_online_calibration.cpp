// On-line model corrections: the stereo rotation refined from a point of known depth, the registration
// re-estimated by umeyama (against known rigid truths, noise, lines of points, bad input, no heap).
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "allocation_guard.hpp"
#include "fulcrum/vision/online_calibration.hpp"
#include "fulcrum/vision/stereo.hpp"
#include "test_support.hpp"

namespace fulcrum::vision {
namespace {

using core::Isometry3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

Isometry3d stereo() {
  Isometry3d T = Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(-0.02, Vector3d::UnitY()).toRotationMatrix();
  T.translation() << -0.0055, 0, 0;
  return T;
}

Eigen::Matrix3d randomRotation(std::mt19937_64& rng, double angle) {
  std::normal_distribution<double> n(0, 1);
  return Eigen::AngleAxisd(angle, Vector3d(n(rng), n(rng), n(rng)).normalized()).toRotationMatrix();
}

double angleBetween(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  return Eigen::AngleAxisd(A.transpose() * B).angle();
}

Vector2d normalised(const Vector3d& P) { return {P.x() / P.z(), P.y() / P.z()}; }

// The stereo transform with its right camera turned by dR about its own centre.
Isometry3d turned(const Isometry3d& model, const Eigen::Matrix3d& dR) {
  Isometry3d T = model;
  T.linear() = dR * model.linear();
  T.translation() = dR * model.translation();
  return T;
}

// A right camera turned by 5 deg about its own centre; the refiner sees points of exactly known depth.
TEST(StereoRotationRefiner, RecoversARotationOfTheRightCamera) {
  std::mt19937_64 rng(test::kSeed + 2201);
  std::uniform_real_distribution<double> lat(-0.02, 0.02), depth(0.06, 0.11);
  for (int trial = 0; trial < 20; ++trial) {
    const Isometry3d model = stereo();
    const Isometry3d truth = turned(model, randomRotation(rng, 5 * kDeg));
    StereoRotationRefiner<double> refiner(model);
    for (int i = 0; i < 60; ++i) {
      const Vector3d P(lat(rng), lat(rng), depth(rng));
      ASSERT_EQ(refiner.add(P, normalised(P), normalised(truth * P)), Status::kOk);
    }
    // The prior (σ 3 deg) against 60 exact observations pulls by well under 1e-3 rad.
    EXPECT_LT(angleBetween(refiner.refined().linear(), truth.linear()), 1e-3) << "trial " << trial;
    EXPECT_NEAR(refiner.correction().norm(), 5 * kDeg, 1e-3);
    // Triangulated depth: off by tens of per cent with the model, within 0.5 % with the refined rig.
    StereoRig<double> wrong, refined;
    wrong.T_R_L = model;
    refined.T_R_L = refiner.refined();
    const Vector3d P(0.004, -0.003, 0.085);
    Vector3d Pw, Pr;
    const Status sw = wrong.triangulateMidpoint(normalised(P), normalised(truth * P), Pw);
    ASSERT_EQ(refined.triangulateMidpoint(normalised(P), normalised(truth * P), Pr), Status::kOk);
    EXPECT_LT((Pr - P).norm(), 0.005 * P.z());
    if (sw == Status::kOk) {
      EXPECT_GT((Pw - P).norm(), 10 * (Pr - P).norm());
    }
  }
}

// The chain's depth carries a rigid registration error: the refined rig triangulates consistently
// with the chain (the triangulated depth follows the chain's), which is what PBVS needs.
TEST(StereoRotationRefiner, MakesStereoDepthAgreeWithTheChain) {
  std::mt19937_64 rng(test::kSeed + 2202);
  std::uniform_real_distribution<double> lat(-0.015, 0.015), depth(0.07, 0.10);
  const Isometry3d model = stereo();
  const Isometry3d truth = turned(model, randomRotation(rng, 5 * kDeg));
  StereoRotationRefiner<double> refiner(model);
  const double chain_scale = 1.06;  // the chain puts every point 6 % deeper
  for (int i = 0; i < 40; ++i) {
    const Vector3d P(lat(rng), lat(rng), depth(rng));
    ASSERT_EQ(refiner.add(chain_scale * P, normalised(P), normalised(truth * P)), Status::kOk);
  }
  StereoRig<double> refined;
  refined.T_R_L = refiner.refined();
  const Vector3d P(0.002, 0.004, 0.08);
  Vector3d Pr;
  ASSERT_EQ(refined.triangulateMidpoint(normalised(P), normalised(truth * P), Pr), Status::kOk);
  EXPECT_NEAR(Pr.z() / P.z(), chain_scale, 0.01);
}

TEST(StereoRotationRefiner, OneStillPointFixesTheDepthDirection) {
  // The servo's first frames: the tool stands still; one observation is enough to fix the rotation
  // that changes depth (the one about the camera's y axis for a horizontal baseline).
  const Isometry3d model = stereo();
  const Isometry3d truth = turned(model, Eigen::AngleAxisd(5 * kDeg, Vector3d::UnitY()).toRotationMatrix());
  StereoRotationRefiner<double> refiner(model);
  const Vector3d P(0.003, -0.002, 0.08);
  ASSERT_EQ(refiner.add(P, normalised(P), normalised(truth * P)), Status::kOk);
  EXPECT_EQ(refiner.add(P, normalised(P), normalised(truth * P)), Status::kStale);  // not moved
  EXPECT_EQ(refiner.count(), 1);
  StereoRig<double> refined, wrong;
  refined.T_R_L = refiner.refined();
  wrong.T_R_L = model;
  const Vector3d target(-0.004, 0.003, 0.09);
  Vector3d Pt, Pw;
  ASSERT_EQ(refined.triangulateMidpoint(normalised(target), normalised(truth * target), Pt), Status::kOk);
  EXPECT_LT(std::abs(Pt.z() - target.z()), 0.02 * target.z());
  // The model alone: its rays meet behind the cameras or far off.
  const Status sw = wrong.triangulateMidpoint(normalised(target), normalised(truth * target), Pw);
  EXPECT_TRUE(sw != Status::kOk || std::abs(Pw.z() - target.z()) > 0.2 * target.z());
}

TEST(StereoRotationRefiner, BadInputChangesNothing) {
  const Isometry3d model = stereo();
  StereoRotationRefiner<double> refiner(model);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(refiner.add(Vector3d(0, 0, nan), Vector2d(0, 0), Vector2d(0, 0)), Status::kNonFiniteInput);
  EXPECT_EQ(refiner.add(Vector3d(0, 0, 0.08), Vector2d(inf, 0), Vector2d(0, 0)), Status::kNonFiniteInput);
  EXPECT_EQ(refiner.add(Vector3d(0, 0, 0.08), Vector2d(0, 0), Vector2d(0, nan)), Status::kNonFiniteInput);
  EXPECT_EQ(refiner.add(Vector3d(0, 0, -0.08), Vector2d(0, 0), Vector2d(0, 0)), Status::kInvalidArgument);
  // A right point 30 deg away would need a correction beyond max_angle (0.2 rad): refused.
  EXPECT_EQ(refiner.add(Vector3d(0, 0, 0.08), Vector2d(0, 0), Vector2d(0.6, 0)), Status::kNotConverged);
  EXPECT_EQ(refiner.count(), 0);
  EXPECT_TRUE(refiner.refined().isApprox(model, 0));
  EXPECT_THROW(StereoRotationRefiner<double>(model, {.prior_angle = nan}), InvalidInput);
  EXPECT_THROW(StereoRotationRefiner<double>(model, {.image_sigma = 0}), InvalidInput);
  EXPECT_THROW(StereoRotationRefiner<double>(model, {.min_motion = -1}), InvalidInput);
  EXPECT_THROW(StereoRotationRefiner<double>(model, {.max_angle = inf}), InvalidInput);
  EXPECT_THROW(StereoRotationRefiner<double>(model, {.max_ray_angle = 0}), InvalidInput);
  // A chain point 0.2 rad off the left ray (a registration tens of degrees off): not used.
  EXPECT_EQ(refiner.add(Vector3d(0.016, 0, 0.08), Vector2d(0, 0), Vector2d(-0.07, 0)), Status::kOutOfRange);
  EXPECT_EQ(refiner.count(), 0);
  Isometry3d bad = model;
  bad.translation().x() = nan;
  EXPECT_THROW(StereoRotationRefiner<double>{bad}, InvalidInput);
}

TEST(StereoRotationRefiner, AddIsAllocationFree) {
  StereoRotationRefiner<double> refiner(stereo());
  std::mt19937_64 rng(test::kSeed + 2203);
  std::uniform_real_distribution<double> lat(-0.02, 0.02);
  for (int i = 0; i < 100; ++i) {  // past the capacity: the ring overwrites
    const Vector3d P(lat(rng), lat(rng), 0.08);
    const Vector2d xl = normalised(P), xr = normalised(stereo() * P);
    Status s = Status::kOk;
    FULCRUM_EXPECT_NO_ALLOCATION(s = refiner.add(P, xl, xr));
    EXPECT_EQ(s, Status::kOk);
  }
  EXPECT_EQ(refiner.count(), 64);
  EXPECT_LT(refiner.correction().norm(), 1e-9);  // a right model gets no correction
}

Isometry3d randomRigid(std::mt19937_64& rng, double angle, double offset) {
  std::normal_distribution<double> n(0, 1);
  Isometry3d T = Isometry3d::Identity();
  T.linear() = randomRotation(rng, angle);
  T.translation() = offset * Vector3d(n(rng), n(rng), n(rng)).normalized();
  return T;
}

TEST(RegistrationEstimator, RecoversARigidTransform) {
  std::mt19937_64 rng(test::kSeed + 2204);
  std::uniform_real_distribution<double> u(-0.015, 0.015);
  for (int trial = 0; trial < 20; ++trial) {
    const Isometry3d T = randomRigid(rng, 30 * kDeg, 0.01);
    RegistrationEstimator<double> exact({.prior_spread = 0});
    RegistrationEstimator<double> with_prior;
    for (int i = 0; i < 40; ++i) {
      const Vector3d P(u(rng), u(rng), 0.08 + u(rng));
      ASSERT_EQ(exact.add(P, T * P), Status::kOk);
      ASSERT_EQ(with_prior.add(P, T * P), Status::kOk);
    }
    Isometry3d E;
    double rms = 1;
    ASSERT_EQ(exact.estimate(E, &rms), Status::kOk);
    EXPECT_LT((E.matrix() - T.matrix()).norm(), 1e-10);
    EXPECT_LT(rms, 1e-12);
    ASSERT_EQ(with_prior.estimate(E), Status::kOk);
    // The prior (±5 mm virtual pairs) pulls a 30° rotation of a 15 mm RMS cloud by ~0.6°.
    EXPECT_LT(angleBetween(E.linear(), T.linear()), 0.015);
  }
}

TEST(RegistrationEstimator, PairsOnALineKeepTheRotationAboutItAtThePrior) {
  // PBVS moves the tool on a straight line: the rotation about that line is not observed, and the
  // fit must not invent one (without the prior's virtual pairs the SVD completes it arbitrarily).
  const Vector3d dir = Vector3d(1, 2, 0.5).normalized();
  Isometry3d T = Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(20 * kDeg, dir.unitOrthogonal()).toRotationMatrix();
  T.translation() << 0.004, -0.003, 0.002;
  RegistrationEstimator<double> est;
  std::mt19937_64 rng(test::kSeed + 2205);
  std::normal_distribution<double> noise(0, 2e-4);
  for (int i = 0; i < 30; ++i) {
    const Vector3d P = Vector3d(0, 0, 0.08) + (0.001 * i) * dir;
    ASSERT_EQ(est.add(P, T * P + Vector3d(noise(rng), noise(rng), noise(rng))), Status::kOk);
  }
  Isometry3d E;
  ASSERT_EQ(est.estimate(E), Status::kOk);
  // The line's direction is mapped as the truth maps it, and no rotation about the line appears.
  EXPECT_LT(((E.linear() * dir) - (T.linear() * dir)).norm(), 0.02);
  const Eigen::AngleAxisd residual(T.linear().transpose() * E.linear());
  EXPECT_LT(std::abs(residual.angle() * residual.axis().dot(dir)), 0.02);
  for (int i = 0; i < 30; i += 7) {
    const Vector3d P = Vector3d(0, 0, 0.08) + (0.001 * i) * dir;
    EXPECT_LT((E * P - T * P).norm(), 1e-3);
  }
}

TEST(RegistrationEstimator, RefusesTooFewOrTooCompactPairs) {
  const RegistrationOptions<double> strict{.min_pairs = 8, .min_spread = 0.003};
  RegistrationEstimator<double> est(strict);
  Isometry3d E = Isometry3d::Identity();
  EXPECT_EQ(est.estimate(E), Status::kNotReady);
  for (int i = 0; i < 10; ++i) ASSERT_EQ(est.add(Vector3d(0.0015 * i, 0, 0.08), Vector3d(0.0015 * i, 0, 0.08)), Status::kOk);
  EXPECT_EQ(est.estimate(E), Status::kOk);  // 10 pairs over 13.5 mm (RMS spread 4.3 mm)
  RegistrationEstimator<double> compact(strict);
  for (int i = 0; i < 10; ++i) ASSERT_EQ(compact.add(Vector3d(0.0006 * i, 0, 0.08), Vector3d(0, 0, 0)), Status::kOk);
  EXPECT_EQ(compact.estimate(E), Status::kNotReady);  // RMS spread 1.7 mm < 3 mm
  EXPECT_EQ(compact.add(Vector3d(0.0054, 0, 0.08), Vector3d(0, 0, 0)), Status::kStale);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(compact.add(Vector3d(nan, 0, 0.08), Vector3d(0, 0, 0)), Status::kNonFiniteInput);
  EXPECT_EQ(compact.count(), 10);
  EXPECT_THROW(RegistrationEstimator<double>({.min_pairs = 2}), InvalidInput);
  EXPECT_THROW(RegistrationEstimator<double>({.min_pairs = 65}), InvalidInput);
  EXPECT_THROW(RegistrationEstimator<double>({.min_spread = nan}), InvalidInput);
  EXPECT_THROW(RegistrationEstimator<double>({.prior_spread = -1}), InvalidInput);
}

TEST(RegistrationEstimator, EstimateIsAllocationFreeAndTheRingKeepsTheLatest) {
  std::mt19937_64 rng(test::kSeed + 2206);
  std::uniform_real_distribution<double> u(-0.015, 0.015);
  const Isometry3d old_T = randomRigid(rng, 10 * kDeg, 0.005), T = randomRigid(rng, 30 * kDeg, 0.01);
  RegistrationEstimator<double> est({.prior_spread = 0});
  for (int i = 0; i < 200; ++i) {  // the first 136 pairs follow another transform and are overwritten
    const Vector3d P(u(rng), u(rng), 0.08 + u(rng));
    Status s = Status::kOk;
    FULCRUM_EXPECT_NO_ALLOCATION(s = est.add(P, (i < 136 ? old_T : T) * P));
    ASSERT_EQ(s, Status::kOk);
  }
  EXPECT_EQ(est.count(), 64);
  EXPECT_EQ(est.added(), 200);
  Isometry3d E;
  Status s = Status::kOk;
  FULCRUM_EXPECT_NO_ALLOCATION(s = est.estimate(E));
  ASSERT_EQ(s, Status::kOk);
  EXPECT_LT((E.matrix() - T.matrix()).norm(), 1e-10);
}

}  // namespace
}  // namespace fulcrum::vision
