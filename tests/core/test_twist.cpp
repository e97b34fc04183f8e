// Twist transforms: composition and inverse identities, agreement of the 6x6 and direct forms,
// wrench duality (power is frame-independent), finite differences of a real motion, NaN handling.
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "allocation_guard.hpp"
#include "fulcrum/core/twist.hpp"
#include "test_support.hpp"

namespace fulcrum::core {
namespace {

Isometry3d randomPose(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Isometry3d T = Isometry3d::Identity();
  T.linear() = test::randomQuaternion<double>(rng).toRotationMatrix();
  T.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return T;
}

Twistd randomTwist(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Twistd xi;
  for (int i = 0; i < 6; ++i) xi(i) = u(rng);
  return xi;
}

TEST(Twist, CompositionAndInverseIdentities) {
  std::mt19937_64 rng(test::kSeed + 10);
  for (std::size_t i = 0; i < test::randomCount(10000); ++i) {
    const Isometry3d T_a_b = randomPose(rng);
    const Isometry3d T_b_c = randomPose(rng);
    Matrix6d V_a_b, V_b_c, V_a_c, V_b_a;
    ASSERT_EQ(twistTransform(T_a_b, V_a_b), Status::kOk);
    ASSERT_EQ(twistTransform(T_b_c, V_b_c), Status::kOk);
    ASSERT_EQ(twistTransform(Isometry3d(T_a_b * T_b_c), V_a_c), Status::kOk);
    ASSERT_EQ(twistTransform(Isometry3d(T_a_b.inverse()), V_b_a), Status::kOk);
    EXPECT_LE((V_a_b * V_b_c - V_a_c).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LE((V_a_b * V_b_a - Matrix6d::Identity()).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LE((V_b_a - V_a_b.inverse()).cwiseAbs().maxCoeff(), 1e-13);
  }
}

TEST(Twist, DirectFormEqualsMatrixForm) {
  std::mt19937_64 rng(test::kSeed + 11);
  for (std::size_t i = 0; i < test::randomCount(1000); ++i) {
    const Isometry3d T_a_b = randomPose(rng);
    const Twistd xi_b = randomTwist(rng);
    Matrix6d V_a_b;
    Twistd xi_a;
    ASSERT_EQ(twistTransform(T_a_b, V_a_b), Status::kOk);
    ASSERT_EQ(transformTwist(T_a_b, xi_b, xi_a), Status::kOk);
    EXPECT_LE((xi_a - V_a_b * xi_b).norm(), 1e-14);
  }
}

TEST(Twist, PowerIsFrameIndependent) {
  std::mt19937_64 rng(test::kSeed + 12);
  for (std::size_t i = 0; i < test::randomCount(1000); ++i) {
    const Isometry3d T_a_b = randomPose(rng);
    const Twistd xi_b = randomTwist(rng);
    const Wrenchd w_b = randomTwist(rng);
    Twistd xi_a;
    Wrenchd w_a;
    ASSERT_EQ(transformTwist(T_a_b, xi_b, xi_a), Status::kOk);
    ASSERT_EQ(transformWrench(T_a_b, w_b, w_a), Status::kOk);
    EXPECT_NEAR(w_a.dot(xi_a), w_b.dot(xi_b), 1e-13);
  }
}

// A body moves with twist xi_b (in its own frame b) for a short time; frame a is rigidly attached
// (T_b_a fixed). The finite-difference motion of a must equal V_a_b * xi_b.
TEST(Twist, MatchesFiniteDifferenceOfRigidMotion) {
  std::mt19937_64 rng(test::kSeed + 13);
  for (int i = 0; i < 100; ++i) {
    const Isometry3d T_b_a = randomPose(rng);
    const Twistd xi_b = randomTwist(rng);
    const double h = 1e-6;
    Eigen::Matrix3d dR;
    ASSERT_EQ(expSO3(Eigen::Vector3d(h * xi_b.tail<3>()), dR), Status::kOk);
    Isometry3d motion_b = Isometry3d::Identity();  // body-frame increment (first order)
    motion_b.linear() = dR;
    motion_b.translation() = h * xi_b.head<3>();
    const Isometry3d T_a_b = T_b_a.inverse();
    const Isometry3d delta_a = T_a_b * motion_b * T_b_a;  // the same increment seen from a
    Eigen::Vector3d w;
    ASSERT_EQ(logSO3(delta_a.linear(), w), Status::kOk);
    Twistd fd;
    fd << delta_a.translation() / h, w / h;
    Twistd xi_a;
    ASSERT_EQ(transformTwist(T_a_b, xi_b, xi_a), Status::kOk);
    EXPECT_LE((fd - xi_a).norm(), 1e-5 * (1.0 + xi_a.norm()));
  }
}

TEST(Twist, NonFiniteOrNonRigidInputGivesStatus) {
  Isometry3d T = Isometry3d::Identity();
  T.translation().x() = std::numeric_limits<double>::quiet_NaN();
  Matrix6d V = Matrix6d::Constant(5.0);
  Twistd xi = Twistd::Ones();
  Twistd out = Twistd::Constant(3.0);
  EXPECT_EQ(twistTransform(T, V), Status::kNonFiniteInput);
  EXPECT_EQ(transformTwist(T, xi, out), Status::kNonFiniteInput);
  EXPECT_EQ(transformWrench(T, xi, out), Status::kNonFiniteInput);
  EXPECT_FALSE(isRigid(T));
  Isometry3d S = Isometry3d::Identity();
  S.linear() *= 1.01;
  EXPECT_EQ(twistTransform(S, V), Status::kNotNormalized);
  xi(2) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(transformTwist(Isometry3d::Identity(), xi, out), Status::kNonFiniteInput);
  EXPECT_EQ(V, Matrix6d::Constant(5.0));
  EXPECT_EQ(out, Twistd::Constant(3.0));
}

TEST(Twist, LoopFunctionsDoNotAllocate) {
  std::mt19937_64 rng(test::kSeed + 14);
  const Isometry3d T = randomPose(rng);
  const Twistd xi = randomTwist(rng);
  Matrix6d V;
  Twistd out;
  FULCRUM_EXPECT_NO_ALLOCATION({
    (void)twistTransform(T, V);
    (void)transformTwist(T, xi, out);
    (void)transformWrench(T, xi, out);
    (void)isRigid(T);
  });
}

}  // namespace
}  // namespace fulcrum::core
