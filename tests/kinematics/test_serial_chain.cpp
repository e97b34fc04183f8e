// DH chain: Jacobian against finite differences, DLS inverse accuracy and success rate, no allocation.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "allocation_guard.hpp"
#include "fulcrum/kinematics/serial_chain.hpp"
#include "kinematics_test_util.hpp"

namespace fulcrum::kinematics {
namespace {

TEST(DhChain, JacobianMatchesFiniteDifferences) {
  const DhChain<double, 6> c = makeRv6slDh<double>();
  std::mt19937_64 rng(fulcrum::test::kSeed + 300);
  for (int i = 0; i < 500; ++i) {
    const JointVector<double> q = test::randomInLimits<double, 6>(makeRv6slLimits<double>(), rng);
    Eigen::Matrix<double, 6, 6> J;
    ASSERT_EQ(jacobian(c, q, J), Status::kOk);
    const double h = 1e-6;
    for (int j = 0; j < 6; ++j) {
      JointVector<double> qp = q, qm = q;
      qp(j) += h;
      qm(j) -= h;
      Isometry3<double> Tp, Tm;
      ASSERT_EQ(forward(c, qp, Tp), Status::kOk);
      ASSERT_EQ(forward(c, qm, Tm), Status::kOk);
      Eigen::Vector3d w;
      ASSERT_EQ(core::logSO3(Matrix3<double>(Tp.linear() * Tm.linear().transpose()), w), Status::kOk);
      EXPECT_LE(((Tp.translation() - Tm.translation()) / (2 * h) - J.block<3, 1>(0, j)).norm(), 1e-7);
      EXPECT_LE((w / (2 * h) - J.block<3, 1>(3, j)).norm(), 1e-7);
    }
  }
}

TEST(DhChain, DlsConvergesFromANearSeed) {
  const DhChain<double, 6> c = makeRv6slDh<double>();
  const JointLimits<double, 6> limits = makeRv6slLimits<double>();
  std::mt19937_64 rng(fulcrum::test::kSeed + 301);
  std::uniform_real_distribution<double> noise(-0.1, 0.1);
  const std::size_t n = fulcrum::test::randomCount(5000);
  std::size_t ok = 0;
  double iterations = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const JointVector<double> q = test::randomInLimits<double, 6>(limits, rng);
    Isometry3<double> T;
    ASSERT_EQ(forward(c, q, T), Status::kOk);
    JointVector<double> seed = q;
    for (int j = 0; j < 6; ++j) seed(j) += noise(rng);
    JointVector<double> sol;
    DlsReport<double> report;
    DlsOptions<double> opt;
    opt.position_tolerance = 1e-6;
    opt.rotation_tolerance = 1e-6;
    if (inverseDls(c, limits, T, seed, sol, opt, &report) == Status::kOk) {
      ++ok;
      iterations += report.iterations;
      Isometry3<double> Ts;
      ASSERT_EQ(forward(c, sol, Ts), Status::kOk);
      EXPECT_LE((Ts.translation() - T.translation()).norm(), 1e-6);
      EXPECT_TRUE(limits.contains(sol));
    }
  }
  const double rate = double(ok) / double(n);
  std::printf("[ dls ] success %.4f at 1 um / 1 urad from seeds within 0.1 rad, %.1f iterations\n", rate,
              iterations / double(ok));
  EXPECT_GE(rate, 0.99);
}

TEST(DhChain, DlsReportsNonConvergenceAndBadInput) {
  const DhChain<double, 6> c = makeRv6slDh<double>();
  const JointLimits<double, 6> limits = makeRv6slLimits<double>();
  Isometry3<double> far = Isometry3<double>::Identity();
  far.translation() << 3.0, 0, 0;
  JointVector<double> out = JointVector<double>::Constant(7.0);
  EXPECT_EQ(inverseDls(c, limits, far, JointVector<double>::Zero().eval(), out), Status::kNotConverged);
  EXPECT_EQ(out, JointVector<double>::Constant(7.0));
  far.translation().x() = std::nan("");
  EXPECT_EQ(inverseDls(c, limits, far, JointVector<double>::Zero().eval(), out), Status::kNonFiniteInput);
}

TEST(DhChain, LoopFunctionsDoNotAllocate) {
  const DhChain<double, 6> c = makeRv6slDh<double>();
  const JointLimits<double, 6> limits = makeRv6slLimits<double>();
  JointVector<double> q;
  q << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
  Isometry3<double> T;
  (void)forward(c, q, T);
  Eigen::Matrix<double, 6, 6> J;
  JointVector<double> sol;
  const JointVector<double> seed = (q.array() + 0.05).matrix();
  FULCRUM_EXPECT_NO_ALLOCATION({
    (void)forward(c, q, T);
    (void)jacobian(c, q, J);
    (void)inverseDls(c, limits, T, seed, sol);
  });
}

}  // namespace
}  // namespace fulcrum::kinematics
