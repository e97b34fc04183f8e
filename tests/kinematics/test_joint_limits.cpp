// Branch choice: nearest in-limit branch with 2π copies; statuses for no in-limit / unreachable.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "fulcrum/kinematics/joint_limits.hpp"
#include "kinematics_test_util.hpp"

namespace fulcrum::kinematics {
namespace {

TEST(JointLimits, NearestCopyUsesTwoPiCopiesInsideTheRange) {
  double out = 0;
  // J6 of the RV-6SL spans ±360°: 3 rad can also be reached as 3 − 2π.
  ASSERT_TRUE(nearestCopyInLimits(3.0, -3.0, -2 * std::numbers::pi, 2 * std::numbers::pi, out));
  EXPECT_NEAR(out, 3.0 - 2 * std::numbers::pi, 1e-15);
  ASSERT_TRUE(nearestCopyInLimits(3.0, 2.9, -2 * std::numbers::pi, 2 * std::numbers::pi, out));
  EXPECT_NEAR(out, 3.0, 1e-15);
  // A joint limited to ±170°: 175° has no copy inside.
  const double lim = 170 * std::numbers::pi / 180;
  EXPECT_FALSE(nearestCopyInLimits(175 * std::numbers::pi / 180, 0.0, -lim, lim, out));
  // A seed far outside the range still finds the copy inside.
  ASSERT_TRUE(nearestCopyInLimits(0.5, 40.0, -1.0, 1.0, out));
  EXPECT_NEAR(out, 0.5, 1e-15);
}

TEST(JointLimits, NearestPicksTheSeedBranchAndOftenOnlyFewAreInLimits) {
  const OpwParams<double> p = makeRv6sl<double>();
  const JointLimits<double, 6> limits = makeRv6slLimits<double>();
  std::mt19937_64 rng(fulcrum::test::kSeed + 200);
  std::size_t histogram[9] = {};
  const std::size_t n = fulcrum::test::randomCount(20000);
  for (std::size_t i = 0; i < n; ++i) {
    const JointVector<double> q = test::randomInLimits<double, 6>(limits, rng);
    Isometry3<double> T;
    ASSERT_EQ(forward(p, q, T), Status::kOk);
    OpwSolutions<double> sol;
    ASSERT_EQ(inverse(p, T, q, sol), Status::kOk);
    JointVector<double> best;
    int branch = -1;
    ASSERT_EQ(nearest(sol, limits, q, best, &branch), Status::kOk);
    EXPECT_LE((best - q).cwiseAbs().maxCoeff(), 1e-7) << "the seed's own branch is the nearest";
    EXPECT_TRUE(limits.contains(best));
    int in_limits = 0;
    for (int b = 0; b < 8; ++b) {
      JointVector<double> c;
      bool ok = sol.valid[b];
      for (int j = 0; j < 6 && ok; ++j) ok = nearestCopyInLimits(sol.q[b](j), q(j), limits.lower(j), limits.upper(j), c(j));
      in_limits += ok ? 1 : 0;
    }
    ++histogram[in_limits];
  }
  std::printf("[ limits ] RV-6SL, in-limit branches per pose (0..8):");
  for (std::size_t h : histogram) std::printf(" %zu", h);
  std::printf("\n");
  EXPECT_EQ(histogram[0], 0U) << "the original configuration is always in limits";
  // Branch choice matters: a fifth of random in-limit poses have only one or two usable branches.
  EXPECT_GE(double(histogram[1] + histogram[2]), 0.15 * double(n));
}

TEST(JointLimits, StatusWhenNoBranchIsInsideTheLimits) {
  const OpwParams<double> p = makeRv6sl<double>();
  JointLimits<double, 6> limits = makeRv6slLimits<double>();
  JointVector<double> q;
  q << 0.2, 0.3, 0.4, 0.5, 0.6, 0.7;
  Isometry3<double> T;
  ASSERT_EQ(forward(p, q, T), Status::kOk);
  OpwSolutions<double> sol;
  ASSERT_EQ(inverse(p, T, q, sol), Status::kOk);
  limits.upper(1) = 0.1;  // the seed's J2 is now beyond the limit, and so are the others' here
  limits.lower(1) = 0.0;
  JointVector<double> best = JointVector<double>::Constant(9.0);
  const Status s = nearest(sol, limits, q, best);
  EXPECT_EQ(s, Status::kNoSolutionInLimits);
  EXPECT_EQ(best, JointVector<double>::Constant(9.0));
  OpwSolutions<double> none;
  EXPECT_EQ(nearest(none, limits, q, best), Status::kUnreachable);
  q(0) = std::nan("");
  EXPECT_EQ(nearest(sol, limits, q, best), Status::kNonFiniteInput);
}

TEST(JointLimits, WeightsChangeTheChoice) {
  OpwSolutions<double> sol;
  sol.valid[0] = sol.valid[1] = true;
  sol.q[0] << 1.0, 0, 0, 0, 0, 0;    // far in J1
  sol.q[1] << 0, 0, 0, 0, 0, 1.5;    // farther, but in J6
  const JointLimits<double, 6> limits = makeRv6slLimits<double>();
  const JointVector<double> seed = JointVector<double>::Zero();
  JointVector<double> best;
  int branch = -1;
  ASSERT_EQ(nearest(sol, limits, seed, best, &branch), Status::kOk);
  EXPECT_EQ(branch, 0);
  JointWeights<double, 6> w = JointWeights<double, 6>::Ones();
  w(0) = 10.0;  // a heavy J1 should stay still
  ASSERT_EQ(nearest(sol, limits, seed, w, best, &branch), Status::kOk);
  EXPECT_EQ(branch, 1);
}

}  // namespace
}  // namespace fulcrum::kinematics
