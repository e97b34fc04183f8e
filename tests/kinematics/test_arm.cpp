// Trocar-constrained arm: solve → forward round trips with zero fulcrum error, minimum depth, 1 kHz
// paths without branch switches, the tip Jacobian and the trocar velocity map against finite
// differences, the roll rules, bad input, no allocation.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <gtest/gtest.h>

#include "allocation_guard.hpp"
#include "fulcrum/kinematics/arm.hpp"
#include "fulcrum/kinematics/system_config.hpp"
#include "kinematics_test_util.hpp"

namespace fulcrum::kinematics {
namespace {

using test::poseError;

// A tip pose for arm `a`: shaft through the fulcrum along `dir` (pointing into the body) at `depth`,
// instrument joints (roll, pitch, yaw).
Isometry3<double> tipPose(const Arm<double>& a, const Eigen::Vector3d& dir, double depth, double roll, double pitch,
                          double yaw) {
  const Eigen::Vector3d z = dir.normalized();
  const Eigen::Vector3d x = z.unitOrthogonal();
  Isometry3<double> T_world_mount = Isometry3<double>::Identity();
  T_world_mount.linear() << x, z.cross(x), z;
  T_world_mount.translation() = a.trocar().p_world_fulcrum - (a.instrument().shaft_length - depth) * z;
  InstrumentFrames<double> f;
  EXPECT_EQ(forward(a.instrument(), InstrumentJoints<double>(roll, pitch, yaw, 0.3), f), Status::kOk);
  return T_world_mount * f.T_mount_tip;
}

class ArmTest : public ::testing::Test {
 protected:
  ArmTest() : config_(SystemConfig::paperDefault()), arm_(config_.makeArm(0)) {}

  ArmJoints<double> nominalSeed() const {
    // Solve a nominal pose from a neutral seed (elbow up, wrist down for an inverted arm).
    ArmJoints<double> out;
    const Status s = arm_.solve(tipPose(arm_, config_.arms[0].port_axis, 0.08, 0, 0, 0), 0.3, config_.arms[0].home, out);
    EXPECT_EQ(s, Status::kOk) << toString(s);
    return out;
  }

  SystemConfig config_;
  Arm<double> arm_;
};

TEST_F(ArmTest, SolveForwardRoundTripWithZeroFulcrumError) {
  const ArmJoints<double> seed = nominalSeed();
  std::mt19937_64 rng(fulcrum::test::kSeed + 500);
  std::uniform_real_distribution<double> u(-1, 1);
  const std::size_t n = fulcrum::test::randomCount(20000);
  std::size_t ok = 0;
  double worst_fulcrum = 0, worst_p = 0, worst_r = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d dir = (config_.arms[0].port_axis + 0.3 * Eigen::Vector3d(u(rng), u(rng), u(rng))).normalized();
    const Isometry3<double> target = tipPose(arm_, dir, 0.08 + 0.05 * u(rng), 0.8 * u(rng), 0.6 * u(rng), 0.6 * u(rng));
    ArmJoints<double> q;
    const Status s = arm_.solve(target, 0.3, seed, q);
    if (s != Status::kOk) {
      EXPECT_TRUE(s == Status::kNoSolutionInLimits || s == Status::kUnreachable) << toString(s);
      continue;
    }
    ++ok;
    Isometry3<double> T;
    ASSERT_EQ(arm_.forward(q, T), Status::kOk);
    double dp = 0, dr = 0, fe = 0;
    poseError(target, T, dp, dr);
    ASSERT_EQ(arm_.fulcrumError(q, fe), Status::kOk);
    worst_p = std::max(worst_p, dp);
    worst_r = std::max(worst_r, dr);
    worst_fulcrum = std::max(worst_fulcrum, fe);
    EXPECT_TRUE(arm_.limits().contains(q.robot));
  }
  std::printf("[ arm ] %zu/%zu tip poses solved; worst %.2e m, %.2e rad, fulcrum error %.2e m\n", ok, n, worst_p,
              worst_r, worst_fulcrum);
  EXPECT_GE(double(ok), 0.9 * double(n));
  EXPECT_LE(worst_p, 1e-12);
  EXPECT_LE(worst_r, 1e-9);
  EXPECT_LE(worst_fulcrum, 1e-12);
}

TEST_F(ArmTest, EveryArmOfTheDefaultLayoutReachesItsPort) {
  for (std::size_t i = 0; i < config_.arms.size(); ++i) {
    const Arm<double> a = config_.makeArm(i);
    ArmJoints<double> out;
    const Status s = a.solve(tipPose(a, config_.arms[i].port_axis, 0.08, 0, 0, 0), 0.0, config_.arms[i].home, out);
    EXPECT_EQ(s, Status::kOk) << config_.arms[i].name << ": " << toString(s);
  }
}

TEST_F(ArmTest, RefusesTargetsTooCloseToTheFulcrum) {
  const ArmJoints<double> seed = nominalSeed();
  ArmJoints<double> out;
  out.robot.setConstant(5.0);
  const Isometry3<double> shallow = tipPose(arm_, config_.arms[0].port_axis, 0.005, 0, 0, 0);
  EXPECT_EQ(arm_.solve(shallow, 0.3, seed, out), Status::kTooCloseToFulcrum);
  EXPECT_EQ(out.robot, JointVector<double>::Constant(5.0)) << "outputs untouched";
  const Isometry3<double> too_deep = tipPose(arm_, config_.arms[0].port_axis, 0.44, 0, 0, 0);
  EXPECT_EQ(arm_.solve(too_deep, 0.3, seed, out), Status::kUnreachable);
  EXPECT_EQ(arm_.solve(tipPose(arm_, config_.arms[0].port_axis, 0.08, 0, 0, 0), 2.0, seed, out),
            Status::kNoSolutionInLimits)
      << "jaw beyond its limit";
}

TEST_F(ArmTest, NonFiniteInputGivesStatus) {
  const ArmJoints<double> seed = nominalSeed();
  Isometry3<double> target = tipPose(arm_, config_.arms[0].port_axis, 0.08, 0, 0, 0);
  ArmJoints<double> out;
  EXPECT_EQ(arm_.solve(target, std::nan(""), seed, out), Status::kNonFiniteInput);
  ArmJoints<double> bad_seed = seed;
  bad_seed.robot(2) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(arm_.solve(target, 0.3, bad_seed, out), Status::kNonFiniteInput);
  target.translation().y() = std::nan("");
  EXPECT_EQ(arm_.solve(target, 0.3, seed, out), Status::kNonFiniteInput);
  Isometry3<double> T;
  EXPECT_EQ(arm_.forward(bad_seed, T), Status::kNonFiniteInput);
  double e = 0;
  EXPECT_EQ(arm_.fulcrumError(bad_seed, e), Status::kNonFiniteInput);
}

// 1 kHz paths: joints move by a bounded step per cycle and the branch never changes.
TEST_F(ArmTest, OneKilohertzPathsStayOnOneBranchWithBoundedSteps) {
  const ArmJoints<double> start = nominalSeed();
  const Eigen::Vector3d dir0 = config_.arms[0].port_axis;
  const Eigen::Vector3d ex = dir0.unitOrthogonal(), ey = dir0.cross(ex);
  struct Path {
    const char* name;
    int cycles;
  };
  for (const Path path : {Path{"spiral", 3000}, Path{"insertion sweep", 2000}, Path{"roll sweep", 2000}}) {
    ArmJoints<double> q = start;
    ArmSolveInfo<double> info;
    int first_branch = -1;
    double max_step = 0;
    double min_wrist = 1;
    for (int k = 0; k <= path.cycles; ++k) {
      const double t = double(k) / path.cycles;
      Isometry3<double> target;
      if (std::string(path.name) == "spiral") {
        const double a = 6 * std::numbers::pi * t;
        const Eigen::Vector3d d = (dir0 + 0.15 * t * (std::cos(a) * ex + std::sin(a) * ey)).normalized();
        target = tipPose(arm_, d, 0.08 + 0.02 * t, 0, 0.2 * std::sin(a), 0.2 * std::cos(a));
      } else if (std::string(path.name) == "insertion sweep") {
        target = tipPose(arm_, dir0, 0.04 + 0.10 * t, 0, 0, 0);
      } else {
        target = tipPose(arm_, dir0, 0.08, 2.0 * t, 0.1, 0);
      }
      ArmJoints<double> next;
      ASSERT_EQ(arm_.solve(target, 0.3, q, next, &info), Status::kOk) << path.name << " k=" << k;
      if (k == 0) {  // the path's start: reached from the nominal seed, not a 1 ms step
        first_branch = info.branch;
        q = next;
        continue;
      }
      EXPECT_EQ(info.branch, first_branch) << path.name << " switched branch at k=" << k;
      max_step = std::max(max_step, (next.robot - q.robot).cwiseAbs().maxCoeff());
      min_wrist = std::min(min_wrist, info.singularity.wrist);
      q = next;
    }
    std::printf("[ arm ] %-15s largest joint step per 1 ms cycle %.2e rad, smallest |sin q5| %.3f\n", path.name,
                max_step, min_wrist);
    EXPECT_LE(max_step, 0.01) << path.name;
  }
}

TEST_F(ArmTest, MaxJointStepRefusesABranchSwitch) {
  ArmOptions<double> options;
  options.max_joint_step = 0.05;
  const Arm<double> strict = config_.makeArm(0, options);
  ArmJoints<double> seed = nominalSeed();
  ArmJoints<double> out;
  const Isometry3<double> target = tipPose(arm_, config_.arms[0].port_axis, 0.08, 0, 0, 0);
  EXPECT_EQ(strict.solve(target, 0.3, seed, out), Status::kOk);
  seed.robot(3) += 1.0;  // a seed far from the solution
  EXPECT_EQ(strict.solve(target, 0.3, seed, out), Status::kStepTooLarge);
}

TEST_F(ArmTest, SolveStartReachesThePoseWithAWiderMarginAndNoStepCheck) {
  ArmOptions<double> options;
  options.max_joint_step = 0.05;
  const Arm<double> strict = config_.makeArm(0, options);
  const ArmJoints<double> seed = config_.arms[0].home;
  std::mt19937_64 rng(fulcrum::test::kSeed + 510);
  std::uniform_real_distribution<double> u(-1, 1);
  int solved = 0;
  for (int t = 0; t < 200; ++t) {
    const Eigen::Vector3d dir = config_.arms[0].port_axis + 0.3 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const Isometry3<double> target = tipPose(arm_, dir, 0.06 + 0.04 * u(rng), u(rng), 0.5 * u(rng), 0.5 * u(rng));
    ArmJoints<double> start, near;
    ArmSolveInfo<double> info;
    if (strict.solveStart(target, 0.3, seed, start, &info) != Status::kOk) continue;
    ++solved;
    Isometry3<double> T;
    ASSERT_EQ(strict.forward(start, T), Status::kOk);
    EXPECT_LE((T.matrix() - target.matrix()).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_TRUE(strict.limits().contains(start.robot));
    EXPECT_EQ(start.instrument(0), seed.instrument(0)) << "the roll of the seed is held";
    double fe = 1;
    ASSERT_EQ(strict.fulcrumError(start, fe), Status::kOk);
    EXPECT_LE(fe, 1e-12);
    // From the start itself, solve keeps it (the step check applies to tracking, not to the start).
    ASSERT_EQ(strict.solve(target, 0.3, start, near), Status::kOk);
    EXPECT_LE((near.robot - start.robot).cwiseAbs().maxCoeff(), 1e-9);
  }
  EXPECT_GE(solved, 150);
}

TEST_F(ArmTest, ShareRollKeepsJ6AndRollNearMidRange) {
  ArmOptions<double> share;
  share.roll_rule = RollRule::kShareRoll;
  const Arm<double> sharing = config_.makeArm(0, share);
  ArmJoints<double> seed = nominalSeed();
  seed.instrument(0) = 2.0;  // held roll far from mid-range
  const Isometry3<double> target = tipPose(arm_, config_.arms[0].port_axis, 0.08, 0.5, 0.1, 0.2);
  ArmJoints<double> hold, shared;
  ASSERT_EQ(arm_.solve(target, 0.3, seed, hold), Status::kOk);
  ASSERT_EQ(sharing.solve(target, 0.3, seed, shared), Status::kOk);
  EXPECT_NEAR(hold.instrument(0), 2.0, 1e-15) << "hold keeps the seed's roll";
  const double cost_hold = hold.robot(5) * hold.robot(5) + hold.instrument(0) * hold.instrument(0);
  const double cost_shared = shared.robot(5) * shared.robot(5) + shared.instrument(0) * shared.instrument(0);
  EXPECT_LT(cost_shared, cost_hold);
  Isometry3<double> T;
  ASSERT_EQ(sharing.forward(shared, T), Status::kOk);
  double dp = 0, dr = 0;
  poseError(target, T, dp, dr);
  EXPECT_LE(dp, 1e-12);
  EXPECT_LE(dr, 1e-9);
}

TEST_F(ArmTest, TipJacobianMatchesFiniteDifferences) {
  const ArmJoints<double> base = nominalSeed();
  std::mt19937_64 rng(fulcrum::test::kSeed + 501);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  for (int trial = 0; trial < 100; ++trial) {
    ArmJoints<double> q = base;
    for (int j = 0; j < 6; ++j) q.robot(j) += u(rng);
    for (int j = 0; j < 3; ++j) q.instrument(j) += u(rng);
    Arm<double>::Jacobian J;
    ShaftState<double> shaft;
    ASSERT_EQ(arm_.jacobian(q, J, &shaft), Status::kOk);
    // The shaft state from the same pass: the tip, and a rotation whose z is the shaft's mount axis.
    Isometry3<double> T_tip, T_mount;
    ASSERT_EQ(arm_.forward(q, T_tip), Status::kOk);
    ASSERT_EQ(arm_.mountPose(q, T_mount), Status::kOk);
    EXPECT_LE((shaft.p_world_tip - T_tip.translation()).norm(), 1e-14);
    EXPECT_LE((shaft.R_world_shaft.col(2) - T_mount.linear().col(2)).norm(), 1e-14);
    EXPECT_LE((shaft.R_world_shaft.transpose() * shaft.R_world_shaft - Matrix3<double>::Identity()).norm(), 1e-12);
    const double h = 1e-6;
    for (int j = 0; j < 9; ++j) {
      ArmJoints<double> qp = q, qm = q;
      (j < 6 ? qp.robot(j) : qp.instrument(j - 6)) += h;
      (j < 6 ? qm.robot(j) : qm.instrument(j - 6)) -= h;
      Isometry3<double> Tp, Tm;
      ASSERT_EQ(arm_.forward(qp, Tp), Status::kOk);
      ASSERT_EQ(arm_.forward(qm, Tm), Status::kOk);
      Eigen::Vector3d w;
      ASSERT_EQ(core::logSO3(Matrix3<double>(Tp.linear() * Tm.linear().transpose()), w), Status::kOk);
      EXPECT_LE(((Tp.translation() - Tm.translation()) / (2 * h) - J.block<3, 1>(0, j)).norm(), 1e-7) << j;
      EXPECT_LE((w / (2 * h) - J.block<3, 1>(3, j)).norm(), 1e-7) << j;
    }
  }
}

TEST_F(ArmTest, TrocarRatesReproduceTheTipVelocity) {
  const ArmJoints<double> q = nominalSeed();
  Isometry3<double> T_mount;
  ASSERT_EQ(arm_.mountPose(q, T_mount), Status::kOk);
  Isometry3<double> T_tip;
  ASSERT_EQ(arm_.forward(q, T_tip), Status::kOk);
  std::mt19937_64 rng(fulcrum::test::kSeed + 502);
  std::uniform_real_distribution<double> u(-0.01, 0.01);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d v(u(rng), u(rng), u(rng));
    TrocarRates<double> r;
    ASSERT_EQ(arm_.trocarRatesAt(q, v, r), Status::kOk);
    // Move the whole shaft: rotate about the fulcrum by ω·h, slide by ḋ·h along the shaft.
    InstrumentFrames<double> f;
    ASSERT_EQ(forward(arm_.instrument(), q.instrument, f), Status::kOk);
    Matrix3<double> R_shaft;
    R_shaft.col(0) = T_mount.linear() * f.axis_pitch;
    R_shaft.col(2) = T_mount.linear().col(2);
    R_shaft.col(1) = R_shaft.col(2).cross(R_shaft.col(0));
    const core::Twist<double> xi = shaftTwistAtFulcrum(R_shaft, r);
    const double h = 1e-6;
    Matrix3<double> dR;
    ASSERT_EQ(core::expSO3(Eigen::Vector3d(h * xi.tail<3>()), dR), Status::kOk);
    const Eigen::Vector3d fulcrum = arm_.trocar().p_world_fulcrum;
    const Eigen::Vector3d moved = fulcrum + dR * (T_tip.translation() - fulcrum) + h * xi.head<3>();
    EXPECT_LE(((moved - T_tip.translation()) / h - v).norm(), 1e-8);
    // The shaft still passes through the fulcrum after the motion (ω ⟂ nothing moves it off).
    const Eigen::Vector3d new_axis = dR * R_shaft.col(2);
    const Eigen::Vector3d new_origin = fulcrum + dR * (T_mount.translation() - fulcrum) + h * xi.head<3>();
    EXPECT_LE((fulcrum - new_origin).cross(new_axis).norm(), 1e-12);
  }
  TrocarRates<double> r;
  EXPECT_EQ(trocarRates(Eigen::Vector3d::Zero().eval(), Eigen::Matrix3d::Identity().eval(),
                        Eigen::Vector3d::Zero().eval(), Eigen::Vector3d::UnitX().eval(), r),
            Status::kSingular);
}

TEST_F(ArmTest, ConstructionRejectsAMountOffTheFlangeAxis) {
  Isometry3<double> mount = Isometry3<double>::Identity();
  mount.translation() << 0.01, 0, 0.05;
  EXPECT_THROW(Arm<double>(arm_.baseInWorld(), arm_.robot(), arm_.limits(), mount, arm_.instrument(), arm_.trocar()),
               InvalidInput);
}

TEST_F(ArmTest, LoopFunctionsDoNotAllocate) {
  const ArmJoints<double> seed = nominalSeed();
  const Isometry3<double> target = tipPose(arm_, config_.arms[0].port_axis, 0.09, 0.1, 0.1, 0.1);
  ArmJoints<double> out;
  Isometry3<double> T;
  Arm<double>::Jacobian J;
  TrocarRates<double> r;
  double e = 0;
  FULCRUM_EXPECT_NO_ALLOCATION({
    (void)arm_.solve(target, 0.3, seed, out);
    (void)arm_.solveStart(target, 0.3, seed, out);
    (void)arm_.forward(out, T);
    (void)arm_.jacobian(out, J);
    (void)arm_.fulcrumError(out, e);
    (void)arm_.trocarRatesAt(out, Eigen::Vector3d(0.001, 0, 0), r);
    (void)arm_.integrate(seed, Eigen::Vector3d(0.01, 0.02, 0), 0.001, 1e-3, out);
    (void)arm_.trocar().straightTip(Eigen::Vector3d(0.01, 0.02, -0.05), T);
  });
}

TEST(Trocar, StraightTipLooksFromTheFulcrumThroughThePoint) {
  Trocar<double> t;
  t.p_world_fulcrum << 0.1, -0.2, 0.05;
  const Eigen::Vector3d p(0.13, -0.16, -0.03);
  Isometry3<double> T;
  ASSERT_EQ(t.straightTip(p, T), Status::kOk);
  EXPECT_EQ(T.translation(), p);
  const Eigen::Matrix3d R = T.linear();
  EXPECT_LE((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-15);
  EXPECT_LE((R.col(2) - (p - t.p_world_fulcrum).normalized()).norm(), 1e-16);
  // The shaft line through the tip passes through the fulcrum: a wrist-straight instrument fits.
  EXPECT_LE((t.p_world_fulcrum - p).cross(R.col(2)).norm(), 1e-16);
  Isometry3<double> untouched = Isometry3<double>::Identity();
  untouched.translation() << 7, 7, 7;
  const Isometry3<double> before = untouched;
  EXPECT_EQ(t.straightTip(t.p_world_fulcrum, untouched), Status::kTooCloseToFulcrum);
  EXPECT_EQ(t.straightTip(Eigen::Vector3d(0, std::nan(""), 0), untouched), Status::kNonFiniteInput);
  t.p_world_fulcrum.x() = INFINITY;
  EXPECT_EQ(t.straightTip(p, untouched), Status::kNonFiniteInput);
  EXPECT_EQ(untouched.matrix(), before.matrix());
}

TEST_F(ArmTest, IntegrateMovesTheTipAsTheRatesSayAndKeepsTheFulcrum) {
  const ArmJoints<double> q0 = nominalSeed();
  Isometry3<double> T0, T1, T_mount;
  ASSERT_EQ(arm_.forward(q0, T0), Status::kOk);
  ASSERT_EQ(arm_.mountPose(q0, T_mount), Status::kOk);
  const Eigen::Vector3d f = arm_.trocar().p_world_fulcrum, z = T_mount.linear().col(2);
  const Eigen::Vector3d w(0.03, -0.05, 0.02);
  const double insertion = 0.004;
  // First order: v_tip = ω × (p − f) + ḋ z, for small steps (error O(dt²)).
  for (double dt : {1e-3, 1e-4}) {
    ArmJoints<double> q1;
    ASSERT_EQ(arm_.integrate(q0, w, insertion, dt, q1), Status::kOk);
    ASSERT_EQ(arm_.forward(q1, T1), Status::kOk);
    const Eigen::Vector3d v = w.cross(T0.translation() - f) + insertion * z;
    const Eigen::Vector3d moved = T1.translation() - T0.translation();
    EXPECT_LE((moved - v * dt).norm(), 5.0 * dt * dt * (w.norm() * v.norm() + w.squaredNorm())) << dt;
    // The tip frame turns by ω dt.
    const Eigen::AngleAxisd turn(T1.linear() * T0.linear().transpose());
    EXPECT_LE((turn.angle() * turn.axis() - w * dt).norm(), 1e-12) << dt;
    EXPECT_EQ(q1.instrument(3), q0.instrument(3));  // the jaw is held
  }
  // A second of 1 kHz steps: the shaft stays through the fulcrum.
  ArmJoints<double> q = q0;
  double worst = 0;
  for (int k = 0; k < 1000; ++k) {
    ArmJoints<double> next;
    ASSERT_EQ(arm_.integrate(q, w, insertion * std::cos(0.01 * k), 1e-3, next), Status::kOk) << k;
    q = next;
    double e = 1;
    ASSERT_EQ(arm_.fulcrumError(q, e), Status::kOk);
    worst = std::max(worst, e);
  }
  EXPECT_LE(worst, 1e-12);
  // No motion: the same joints.
  ArmJoints<double> same;
  ASSERT_EQ(arm_.integrate(q0, Eigen::Vector3d::Zero(), 0.0, 1e-3, same), Status::kOk);
  EXPECT_LE((same.robot - q0.robot).cwiseAbs().maxCoeff(), 1e-9);
  // Refusals leave the output untouched.
  ArmJoints<double> out = q0;
  EXPECT_EQ(arm_.integrate(q0, Eigen::Vector3d(0, std::nan(""), 0), 0.0, 1e-3, out), Status::kNonFiniteInput);
  EXPECT_EQ(arm_.integrate(q0, w, INFINITY, 1e-3, out), Status::kNonFiniteInput);
  EXPECT_EQ(arm_.integrate(q0, w, 0.0, -1e-3, out), Status::kInvalidArgument);
  EXPECT_EQ(arm_.integrate(q0, w, 10.0, 1.0, out), Status::kUnreachable);  // 10 m deeper
  EXPECT_EQ(out.robot, q0.robot);
}

}  // namespace
}  // namespace fulcrum::kinematics
