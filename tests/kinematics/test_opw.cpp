// OPW forward/inverse: round trips for every parameter set (double and float), the RV-6SL DH table and
// Orocos KDL as oracles, singular sets, unreachable targets, bad input, no allocation.
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

#include "allocation_guard.hpp"
#include "fulcrum/kinematics/joint_limits.hpp"
#include "fulcrum/kinematics/opw.hpp"
#include "fulcrum/kinematics/serial_chain.hpp"
#include "kinematics_test_util.hpp"

#ifdef FULCRUM_HAVE_KDL
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#endif

namespace fulcrum::kinematics {
namespace {

using test::allRobots;
using test::maxAngleDiff;
using test::poseError;

TEST(Opw, RoundTripEveryBranchAllParameterSets) {
  for (const test::NamedRobot& robot : allRobots()) {
    std::mt19937_64 rng(fulcrum::test::kSeed + 100);
    const std::size_t n = fulcrum::test::randomCount(100000);
    std::size_t found = 0, branches = 0;
    double worst_p = 0, worst_r = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const JointVector<double> q = test::randomInLimits<double, 6>(robot.limits, rng);
      Isometry3<double> T;
      ASSERT_EQ(forward(robot.params, q, T), Status::kOk);
      OpwSolutions<double> sol;
      ASSERT_EQ(inverse(robot.params, T, q, sol), Status::kOk) << robot.name << " i=" << i;
      bool has_original = false;
      for (int b = 0; b < 8; ++b) {
        if (!sol.valid[b]) continue;
        ++branches;
        ASSERT_TRUE(sol.q[b].allFinite());
        Isometry3<double> Tb;
        ASSERT_EQ(forward(robot.params, sol.q[b], Tb), Status::kOk);
        double dp = 0, dr = 0;
        poseError(T, Tb, dp, dr);
        worst_p = std::max(worst_p, dp);
        worst_r = std::max(worst_r, dr);
        if (maxAngleDiff(sol.q[b], q) < 1e-7) has_original = true;
      }
      found += has_original ? 1 : 0;
    }
    EXPECT_LE(worst_p, 1e-12) << robot.name;
    EXPECT_LE(worst_r, 1e-9) << robot.name;
    EXPECT_EQ(found, n) << robot.name << ": the original configuration must be among the branches";
    std::printf("[ opw ] %-8s %zu poses, %.2f branches/pose, worst %.2e m %.2e rad\n", robot.name.c_str(), n,
                double(branches) / double(n), worst_p, worst_r);
  }
}

TEST(Opw, RoundTripFloat) {
  for (const test::NamedRobot& robot : allRobots()) {
    const OpwParams<float> p = robot.params.cast<float>();
    std::mt19937_64 rng(fulcrum::test::kSeed + 101);
    const std::size_t n = fulcrum::test::randomCount(20000);
    std::size_t found = 0;
    // Metre-scale arms in float: position to 1e-4 m relative to reach, orientation to 1e-4 rad.
    const float reach = robot.params.c1 + robot.params.c2 + robot.params.c3 + robot.params.c4;
    for (std::size_t i = 0; i < n; ++i) {
      const JointVector<float> q = test::randomInLimits<float, 6>(robot.limits, rng);
      Isometry3<float> T;
      ASSERT_EQ(forward(p, q, T), Status::kOk);
      T.linear() = Eigen::Quaternionf(T.linear()).normalized().toRotationMatrix();
      OpwSolutions<float> sol;
      ASSERT_EQ(inverse(p, T, q, sol), Status::kOk);
      bool has_original = false;
      for (int b = 0; b < 8; ++b) {
        if (!sol.valid[b]) continue;
        Isometry3<float> Tb;
        ASSERT_EQ(forward(p, sol.q[b], Tb), Status::kOk);
        float dp = 0, dr = 0;
        poseError(T, Tb, dp, dr);
        EXPECT_LE(dp, 1e-4F * reach) << robot.name;
        EXPECT_LE(dr, 1e-4F) << robot.name;
        if (maxAngleDiff(sol.q[b], q) < 2e-2) has_original = true;
      }
      found += has_original ? 1 : 0;
    }
    // float loses θ4/θ6 near θ5 = 0; the branch is still found unless the wrist is within ~1e-3 rad.
    EXPECT_GE(double(found), 0.999 * double(n)) << robot.name;
  }
}

TEST(Opw, Rv6slDhTableGivesTheSameForwardKinematics) {
  const OpwParams<double> p = makeRv6sl<double>();
  const DhChain<double, 6> dh = makeRv6slDh<double>();
  std::mt19937_64 rng(fulcrum::test::kSeed + 102);
  for (std::size_t i = 0; i < fulcrum::test::randomCount(10000); ++i) {
    const JointVector<double> q = test::randomInLimits<double, 6>(makeRv6slLimits<double>(), rng);
    Isometry3<double> A, B;
    ASSERT_EQ(forward(p, q, A), Status::kOk);
    ASSERT_EQ(forward(dh, q, B), Status::kOk);
    EXPECT_LE((A.matrix() - B.matrix()).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Opw, ForwardAgreesWithOrocosKdl) {
#ifdef FULCRUM_HAVE_KDL
  const OpwParams<double> p = makeRv6sl<double>();
  const DhChain<double, 6> dh = makeRv6slDh<double>();
  KDL::Chain chain;
  for (const DhJoint<double>& j : dh.joints) {
    chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ), KDL::Frame::DH(j.a, j.alpha, j.d, j.theta_offset)));
  }
  KDL::ChainFkSolverPos_recursive fk(chain);
  std::mt19937_64 rng(fulcrum::test::kSeed + 103);
  double worst = 0;
  for (std::size_t i = 0; i < fulcrum::test::randomCount(10000); ++i) {
    const JointVector<double> q = test::randomInLimits<double, 6>(makeRv6slLimits<double>(), rng);
    KDL::JntArray jq(6);
    for (int k = 0; k < 6; ++k) jq(k) = q(k);
    KDL::Frame f;
    ASSERT_GE(fk.JntToCart(jq, f), 0);
    Isometry3<double> T;
    ASSERT_EQ(forward(p, q, T), Status::kOk);
    for (int r = 0; r < 3; ++r) {
      worst = std::max(worst, std::abs(T.translation()(r) - f.p(r)));
      for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(T.linear()(r, c) - f.M(r, c)));
    }
  }
  EXPECT_LE(worst, 1e-12);
#else
  GTEST_SKIP() << "Orocos KDL not found at configure time (Debian: apt-get install liborocos-kdl-dev)";
#endif
}

TEST(Opw, JacobianMatchesFiniteDifferences) {
  for (const test::NamedRobot& robot : allRobots()) {
    std::mt19937_64 rng(fulcrum::test::kSeed + 104);
    for (int i = 0; i < 200; ++i) {
      const JointVector<double> q = test::randomInLimits<double, 6>(robot.limits, rng);
      Eigen::Matrix<double, 6, 6> J;
      ASSERT_EQ(jacobian(robot.params, q, J), Status::kOk);
      Isometry3<double> T0;
      ASSERT_EQ(forward(robot.params, q, T0), Status::kOk);
      const double h = 1e-6;
      for (int j = 0; j < 6; ++j) {
        JointVector<double> qp = q, qm = q;
        qp(j) += h;
        qm(j) -= h;
        Isometry3<double> Tp, Tm;
        ASSERT_EQ(forward(robot.params, qp, Tp), Status::kOk);
        ASSERT_EQ(forward(robot.params, qm, Tm), Status::kOk);
        const Eigen::Vector3d v = (Tp.translation() - Tm.translation()) / (2 * h);
        Eigen::Vector3d w;
        ASSERT_EQ(core::logSO3(Matrix3<double>(Tp.linear() * Tm.linear().transpose()), w), Status::kOk);
        w /= 2 * h;
        EXPECT_LE((v - J.block<3, 1>(0, j)).norm(), 1e-7) << robot.name << " joint " << j;
        EXPECT_LE((w - J.block<3, 1>(3, j)).norm(), 1e-7) << robot.name << " joint " << j;
      }
    }
  }
}

// Exact singular sets: finite solutions that reproduce the pose, the free joint taken from the seed.
TEST(Opw, WristSingularityIsExactAndDeterministic) {
  const OpwParams<double> p = makeRv6sl<double>();
  for (const double t5 : {0.0, 1e-9, -1e-9, 1e-7}) {
    JointVector<double> q;
    q << 0.3, 0.2, 0.4, 0.7, t5, -0.5;
    Isometry3<double> T;
    ASSERT_EQ(forward(p, q, T), Status::kOk);
    for (const double seed4 : {0.0, 0.7, -1.1}) {
      JointVector<double> seed = q;
      seed(3) = seed4;
      OpwSolutions<double> sol;
      ASSERT_EQ(inverse(p, T, seed, sol), Status::kOk);
      OpwSolutions<double> again;
      ASSERT_EQ(inverse(p, T, seed, again), Status::kOk);
      for (int b = 0; b < 8; ++b) {
        if (!sol.valid[b]) continue;
        ASSERT_TRUE(sol.q[b].allFinite());
        EXPECT_EQ(sol.q[b], again.q[b]) << "deterministic";
        Isometry3<double> Tb;
        ASSERT_EQ(forward(p, sol.q[b], Tb), Status::kOk);
        double dp = 0, dr = 0;
        poseError(T, Tb, dp, dr);
        EXPECT_LE(dp, 1e-12) << "t5=" << t5;
        EXPECT_LE(dr, 1e-9) << "t5=" << t5;
        // The branches with the original arm (J1–J3) have the singular wrist.
        if (test::maxAngleDiff(sol.q[b].head<3>(), q.head<3>()) < 1e-9) {
          EXPECT_LE(sol.singularity[b].wrist, 1e-6);
          EXPECT_EQ(sol.singularity[b].wristSingular(), std::abs(t5) < 1e-6);
          EXPECT_TRUE(t5 == 1e-7 || sol.singularity[b].any());
        }
      }
      if (t5 == 0.0) {
        // Exactly singular: J4 is free and comes from the seed (in the first wrist branch).
        EXPECT_NEAR(sol.q[0](3), seed4, 1e-12);
      }
    }
  }
}


// A free joint taken from the seed is reduced to (−π, π] like every other output angle, however far
// the seed has wound (found while vectorising the inverse: seeds beyond ±5π came back unwrapped).
TEST(Opw, FreeJointFromAWoundSeedIsWrapped) {
  const OpwParams<double> p = makeRv6sl<double>();
  JointVector<double> q;
  q << 0.3, 0.2, 0.1, 0.5, 0.0, 0.4;  // J5 = 0: J4 free in the branches with the original arm
  Isometry3<double> T;
  ASSERT_EQ(forward(p, q, T), Status::kOk);
  int free_branches = 0;
  for (const double seed4 : {100.0, -100.0, 1e6, -3 * std::numbers::pi, 5 * std::numbers::pi + 0.25}) {
    JointVector<double> seed = JointVector<double>::Zero();
    seed(3) = seed4;
    OpwSolutions<double> sol;
    ASSERT_EQ(inverse(p, T, seed, sol), Status::kOk);
    for (int b = 0; b < 8; ++b) {
      if (!sol.valid[b]) continue;
      for (int m = 0; m < 6; ++m) {
        EXPECT_GT(sol.q[b](m), -std::numbers::pi) << "seed " << seed4 << " branch " << b << " joint " << m;
        EXPECT_LE(sol.q[b](m), std::numbers::pi) << "seed " << seed4 << " branch " << b << " joint " << m;
      }
      Isometry3<double> Tb;
      ASSERT_EQ(forward(p, sol.q[b], Tb), Status::kOk);
      double dp = 0, dr = 0;
      poseError(T, Tb, dp, dr);
      EXPECT_LE(dp, 1e-12) << "seed " << seed4 << " branch " << b;
      if (b < 4 && sol.singularity[b].wrist < OpwTolerances<double>::kWristFree) {
        ++free_branches;
        // J4 is the seed's angle modulo 2π (the seed's own rounding of 1e6 rad aside).
        EXPECT_LE(maxAngleDiff(sol.q[b].segment<1>(3), seed.segment<1>(3)), 1e-9) << "seed " << seed4;
      }
    }
  }
  EXPECT_GT(free_branches, 0) << "no branch had J4 free: the test would prove nothing";
}
TEST(Opw, ShoulderSingularityWristCentreOnJ1Axis) {
  const OpwParams<double> p = makeRv6sl<double>();
  // Straight up (q = 0 puts the wrist centre at x = a1): find a configuration with the wrist centre on
  // the axis by choosing θ2, θ3 so that x = 0, then solve it.
  JointVector<double> q = JointVector<double>::Zero();
  q(2) = 0.6;
  // Solve x(θ2) = 0 by bisection on θ2 (x = a1 + c2 sin θ2 + c3 sin(θ2+θ3) + a2 cos(θ2+θ3)).
  auto x_of = [&](double t2) {
    return p.a1 + p.c2 * std::sin(t2) + p.c3 * std::sin(t2 + q(2)) + p.a2 * std::cos(t2 + q(2));
  };
  double lo = -1.5, hi = 0.5;
  ASSERT_LT(x_of(lo) * x_of(hi), 0.0);
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (x_of(lo) * x_of(mid) <= 0 ? hi : lo) = mid;
  }
  q(1) = 0.5 * (lo + hi);
  q(4) = 0.8;
  Isometry3<double> T;
  ASSERT_EQ(forward(p, q, T), Status::kOk);
  const Eigen::Vector3d C = T.translation() - p.c4 * T.linear().col(2);
  ASSERT_LT(C.head<2>().norm(), 1e-12);
  for (const double seed1 : {0.0, 0.4}) {
    JointVector<double> seed = q;
    seed(0) = seed1;
    OpwSolutions<double> sol;
    ASSERT_EQ(inverse(p, T, seed, sol), Status::kOk);
    EXPECT_GE(sol.count(), 4);
    for (int b = 0; b < 8; ++b) {
      if (!sol.valid[b]) continue;
      ASSERT_TRUE(sol.q[b].allFinite());
      Isometry3<double> Tb;
      ASSERT_EQ(forward(p, sol.q[b], Tb), Status::kOk);
      double dp = 0, dr = 0;
      poseError(T, Tb, dp, dr);
      EXPECT_LE(dp, 1e-12);
      EXPECT_LE(dr, 1e-9);
      EXPECT_LE(sol.singularity[b].shoulder, 1e-6);
      EXPECT_TRUE(sol.singularity[b].shoulderSingular());
    }
    EXPECT_NEAR(sol.q[0](0), seed1, 1e-12) << "J1 is free and follows the seed";
  }
}

TEST(Opw, StretchedElbowIsExact) {
  for (const test::NamedRobot& robot : allRobots()) {
    const OpwParams<double>& p = robot.params;
    // φ = θ3 + atan2(a2, c3) = 0: the forearm line continues the upper arm.
    JointVector<double> q;
    q << 0.2, 0.3, 0, 0.4, 0.9, -0.2;
    const double t3 = -std::atan2(p.a2, p.c3);
    q(2) = (t3 + p.offsets[2]) * p.signs[2];
    Isometry3<double> T;
    ASSERT_EQ(forward(p, q, T), Status::kOk);
    OpwSolutions<double> sol;
    ASSERT_EQ(inverse(p, T, q, sol), Status::kOk) << robot.name;
    bool has_original = false;
    for (int b = 0; b < 8; ++b) {
      if (!sol.valid[b]) continue;
      Isometry3<double> Tb;
      ASSERT_EQ(forward(p, sol.q[b], Tb), Status::kOk);
      double dp = 0, dr = 0;
      poseError(T, Tb, dp, dr);
      EXPECT_LE(dp, 1e-12) << robot.name;
      EXPECT_LE(dr, 1e-9) << robot.name;
      if (maxAngleDiff(sol.q[b], q) < 1e-6) has_original = true;
    }
    EXPECT_TRUE(has_original) << robot.name;
    EXPECT_LE(sol.singularity[0].elbow, 1e-9) << robot.name;
    EXPECT_TRUE(sol.singularity[0].elbowSingular()) << robot.name;
  }
}

TEST(Opw, UnreachableTargetsAreRefusedWithoutNaN) {
  const OpwParams<double> p = makeRv6sl<double>();
  OpwSolutions<double> sol;
  sol.q[0].setConstant(42.0);
  Isometry3<double> T = Isometry3<double>::Identity();
  T.translation() << 2.0, 0.0, 0.5;  // beyond the reach of ~0.9 m
  EXPECT_EQ(inverse(p, T, sol), Status::kUnreachable);
  EXPECT_EQ(sol.q[0](0), 42.0) << "output untouched";
  T.translation() << 0.085, 0.0, 0.35 + 0.02;  // the wrist centre inside the shoulder
  T.linear() = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Status s = inverse(p, T, sol);
  if (s == Status::kOk) {
    for (int b = 0; b < 8; ++b) EXPECT_TRUE(sol.q[b].allFinite());
  } else {
    EXPECT_EQ(s, Status::kUnreachable);
  }
}

TEST(Opw, NonFiniteAndNonRigidInputGiveStatus) {
  const OpwParams<double> p = makeRv6sl<double>();
  JointVector<double> q = JointVector<double>::Zero();
  Isometry3<double> T = Isometry3<double>::Identity();
  q(2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(forward(p, q, T), Status::kNonFiniteInput);
  Eigen::Matrix<double, 6, 6> J;
  EXPECT_EQ(jacobian(p, q, J), Status::kNonFiniteInput);
  OpwSolutions<double> sol;
  T.translation().x() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(inverse(p, T, sol), Status::kNonFiniteInput);
  T = Isometry3<double>::Identity();
  T.translation() << 0.4, 0, 0.6;
  T.linear() *= 1.1;
  EXPECT_EQ(inverse(p, T, sol), Status::kNotNormalized);
  T.linear() = Eigen::Matrix3d::Identity();
  EXPECT_EQ(inverse(p, T, q, sol), Status::kNonFiniteInput) << "NaN seed";
  // Every one of the pose's 16 stored coefficients and the seed's 6, NaN and ±Inf: refused, the
  // output untouched (the inverse tests them in SIMD packets, not one by one).
  T.translation() << 0.4, 0, 0.6;
  OpwSolutions<double> before;
  ASSERT_EQ(inverse(p, T, before), Status::kOk);
  for (const double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity()}) {
    for (int i = 0; i < 16; ++i) {
      Isometry3<double> Tb = T;
      Tb.matrix().data()[i] = bad;
      OpwSolutions<double> out = before;
      EXPECT_EQ(inverse(p, Tb, out), Status::kNonFiniteInput) << "pose coefficient " << i;
      for (int b = 0; b < 8; ++b) EXPECT_EQ(out.q[b], before.q[b]) << "output touched, coefficient " << i;
    }
    for (int i = 0; i < 6; ++i) {
      JointVector<double> seed = JointVector<double>::Zero();
      seed(i) = bad;
      OpwSolutions<double> out = before;
      EXPECT_EQ(inverse(p, T, seed, out), Status::kNonFiniteInput) << "seed " << i;
      for (int b = 0; b < 8; ++b) EXPECT_EQ(out.q[b], before.q[b]) << "output touched, seed " << i;
    }
  }
}

TEST(Opw, InvalidParametersThrowNamingTheField) {
  OpwParams<double> p = makeRv6sl<double>();
  p.c2 = -1;
  try {
    validate(p);
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.item(), "OpwParams.c2");
  }
  p = makeRv6sl<double>();
  p.signs[3] = 0.5;
  EXPECT_THROW(validate(p), InvalidInput);
}

TEST(Opw, LoopFunctionsDoNotAllocate) {
  const OpwParams<double> p = makeRv6sl<double>();
  const JointLimits<double, 6> limits = makeRv6slLimits<double>();
  JointVector<double> q;
  q << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
  Isometry3<double> T;
  OpwSolutions<double> sol;
  Eigen::Matrix<double, 6, 6> J;
  JointVector<double> best;
  FULCRUM_EXPECT_NO_ALLOCATION({
    (void)forward(p, q, T);
    (void)inverse(p, T, q, sol);
    (void)nearest(sol, limits, q, best);
    (void)jacobian(p, q, J);
  });
  EXPECT_LE(maxAngleDiff(best, q), 1e-9);
}

}  // namespace
}  // namespace fulcrum::kinematics
