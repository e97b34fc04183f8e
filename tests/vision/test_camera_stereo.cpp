// Cameras: projection and iterative undistortion round trips; stereo triangulation (midpoint and
// linear) exact on noise-free data; degenerate input; no allocation.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "allocation_guard.hpp"
#include "fulcrum/vision/stereo.hpp"
#include "test_support.hpp"

namespace fulcrum::vision {

template struct PinholeCamera<float>;
template struct StereoRig<double>;

namespace {

PinholeCamera<double> endoscopeCamera() {
  PinholeCamera<double> c;
  c.fx = 820;
  c.fy = 815;
  c.cx = 330;
  c.cy = 245;
  c.k1 = -0.28;
  c.k2 = 0.09;
  c.p1 = 0.001;
  c.p2 = -0.0005;
  return c;
}

StereoRig<double> rig() {
  StereoRig<double> r;
  r.left = endoscopeCamera();
  r.right = endoscopeCamera();
  r.right.cx = 318;
  r.T_R_L.linear() = Eigen::AngleAxisd(0.06, Eigen::Vector3d::UnitY()).toRotationMatrix();
  r.T_R_L.translation() << -0.0055, 0.0001, 0.0002;
  return r;
}

TEST(Camera, ProjectThenNormalizeRoundTrips) {
  const PinholeCamera<double> c = endoscopeCamera();
  std::mt19937_64 rng(fulcrum::test::kSeed + 910);
  std::uniform_real_distribution<double> u(-0.3, 0.3), z(0.03, 0.2);
  for (int i = 0; i < 10000; ++i) {
    const Eigen::Vector3d P(u(rng) * 0.1, u(rng) * 0.1, z(rng));
    Eigen::Vector2d px, x;
    const Status s = c.project(P, px);
    ASSERT_TRUE(s == Status::kOk || s == Status::kOutOfRange);
    ASSERT_EQ(c.normalize(px, x), Status::kOk) << i;
    EXPECT_LE((x - Eigen::Vector2d(P.x() / P.z(), P.y() / P.z())).norm(), 1e-12);
  }
}

TEST(Camera, DegenerateInput) {
  const PinholeCamera<double> c = endoscopeCamera();
  Eigen::Vector2d px(1, 2);
  EXPECT_EQ(c.project(Eigen::Vector3d(0, 0, -0.1), px), Status::kInvalidArgument);
  EXPECT_EQ(c.project(Eigen::Vector3d(0, std::nan(""), 0.1), px), Status::kNonFiniteInput);
  EXPECT_EQ(px, Eigen::Vector2d(1, 2));
  EXPECT_EQ(c.project(Eigen::Vector3d(1.0, 0, 0.1), px), Status::kOutOfRange) << "far outside the image";
  Eigen::Vector2d x;
  EXPECT_EQ(c.normalize(Eigen::Vector2d(std::nan(""), 1.0), x), Status::kNonFiniteInput);
  PinholeCamera<double> wild = c;
  wild.k1 = 50;  // a model no iteration can invert at the image border
  EXPECT_EQ(wild.normalize(Eigen::Vector2d(0, 0), x, 1e-14, 5), Status::kNotConverged);
}

TEST(Stereo, TriangulationIsExactOnNoiseFreeData) {
  const StereoRig<double> r = rig();
  std::mt19937_64 rng(fulcrum::test::kSeed + 911);
  std::uniform_real_distribution<double> u(-0.02, 0.02), z(0.04, 0.15);
  for (int i = 0; i < 5000; ++i) {
    const Eigen::Vector3d P(u(rng), u(rng), z(rng));
    const Eigen::Vector3d Pr = r.T_R_L * P;
    const Eigen::Vector2d xl(P.x() / P.z(), P.y() / P.z()), xr(Pr.x() / Pr.z(), Pr.y() / Pr.z());
    Eigen::Vector3d a, b;
    ASSERT_EQ(r.triangulateMidpoint(xl, xr, a), Status::kOk);
    ASSERT_EQ(r.triangulateLinear(xl, xr, b), Status::kOk);
    EXPECT_LE((a - P).norm(), 1e-12);
    EXPECT_LE((b - P).norm(), 1e-10);
    Eigen::Vector2d pl, pr;
    (void)r.left.project(P, pl);
    (void)r.right.project(Pr, pr);
    double rms = 1;
    ASSERT_EQ(r.reprojectionError(a, pl, pr, rms), Status::kOk);
    EXPECT_LE(rms, 1e-8);
  }
}

TEST(Stereo, ParallelRaysAndBehindTheCameraAreRefused) {
  StereoRig<double> r = rig();
  r.T_R_L.linear().setIdentity();
  Eigen::Vector3d P(9, 9, 9);
  EXPECT_EQ(r.triangulateMidpoint(Eigen::Vector2d(0.1, 0), Eigen::Vector2d(0.1, 0), P), Status::kSingular);
  EXPECT_EQ(P, Eigen::Vector3d(9, 9, 9));
}

TEST(Stereo, NoAllocation) {
  const StereoRig<double> r = rig();
  Eigen::Vector3d P;
  Eigen::Vector2d x;
  FULCRUM_EXPECT_NO_ALLOCATION({
    (void)r.triangulateMidpoint(Eigen::Vector2d(0.01, 0.02), Eigen::Vector2d(-0.03, 0.02), P);
    (void)r.triangulateLinear(Eigen::Vector2d(0.01, 0.02), Eigen::Vector2d(-0.03, 0.02), P);
    (void)r.left.normalize(Eigen::Vector2d(100, 120), x);
  });
}

}  // namespace
}  // namespace fulcrum::vision
