// Wristed instrument: forward kinematics geometry, coupling round trips and power preservation.
#include <cmath>

#include <gtest/gtest.h>

#include "allocation_guard.hpp"
#include "fulcrum/kinematics/instrument.hpp"
#include "test_support.hpp"

namespace fulcrum::kinematics {
namespace {

TEST(Instrument, ForwardGeometry) {
  const InstrumentParams<double> p;
  InstrumentFrames<double> f;
  ASSERT_EQ(forward(p, InstrumentJoints<double>::Zero().eval(), f), Status::kOk);
  EXPECT_NEAR(f.T_mount_tip.translation().z(), p.shaft_length + p.pitch_to_yaw + p.yaw_to_tip, 1e-15);
  InstrumentJoints<double> q;
  q << 0.3, 0.4, -0.2, 0.5;
  ASSERT_EQ(forward(p, q, f), Status::kOk);
  EXPECT_NEAR((f.p_yaw - f.p_pitch).norm(), p.pitch_to_yaw, 1e-15);
  EXPECT_NEAR((f.T_mount_tip.translation() - f.p_yaw).norm(), p.yaw_to_tip, 1e-15);
  EXPECT_NEAR(f.axis_pitch.dot(Eigen::Vector3d::UnitZ()), 0.0, 1e-15) << "pitch axis perpendicular to the shaft";
  EXPECT_NEAR(f.axis_yaw.dot(f.axis_pitch), 0.0, 1e-15);
  EXPECT_NEAR((f.T_mount_tip.linear().col(1) - f.axis_yaw).norm(), 0.0, 1e-15);
  q(0) = std::nan("");
  EXPECT_EQ(forward(p, q, f), Status::kNonFiniteInput);
}

TEST(Instrument, InverseRoundTripsAndRefusesInconsistentPositions) {
  const InstrumentParams<double> p;
  std::mt19937_64 rng(fulcrum::test::kSeed + 401);
  std::uniform_real_distribution<double> u(-1.2, 1.2);
  for (int i = 0; i < 10000; ++i) {
    const InstrumentJoints<double> q(2 * u(rng), u(rng), u(rng), 0.3);
    InstrumentFrames<double> f;
    ASSERT_EQ(forward(p, q, f), Status::kOk);
    InstrumentJoints<double> back;
    ASSERT_EQ(inverse(p, f.T_mount_tip, 0.3, back), Status::kOk);
    EXPECT_LE((back - q).cwiseAbs().maxCoeff(), 1e-12) << i;
  }
  InstrumentFrames<double> f;
  ASSERT_EQ(forward(p, InstrumentJoints<double>(0.1, 0.2, 0.3, 0.0), f), Status::kOk);
  Isometry3<double> moved = f.T_mount_tip;
  moved.translation().x() += 1e-3;
  InstrumentJoints<double> out = InstrumentJoints<double>::Constant(5);
  EXPECT_EQ(inverse(p, moved, 0.0, out), Status::kUnreachable);
  EXPECT_EQ(out, InstrumentJoints<double>::Constant(5));
}

TEST(Instrument, CouplingRoundTripsAndPreservesPower) {
  const Coupling<double> c = Coupling<double>::makeDefault();
  std::mt19937_64 rng(fulcrum::test::kSeed + 400);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 1000; ++i) {
    Eigen::Vector4d a(u(rng), u(rng), u(rng), u(rng)), tau(u(rng), u(rng), u(rng), u(rng));
    EXPECT_LE((c.actuatorsFromJoints(c.jointsFromActuators(a)) - a).norm(), 1e-14);
    // Power: τ_jointᵀ·q̇_joint = τ_actuatorᵀ·q̇_actuator.
    const Eigen::Vector4d qd_joint = c.jointsFromActuators(a);
    EXPECT_NEAR(tau.dot(qd_joint), c.actuatorTorques(tau).dot(a), 1e-14);
    EXPECT_LE((c.jointTorques(c.actuatorTorques(tau)) - tau).norm(), 1e-14);
  }
  EXPECT_THROW(Coupling<double>(Eigen::Matrix4d::Zero()), InvalidInput);
  Eigen::Matrix4d bad = Eigen::Matrix4d::Identity();
  bad(2, 2) = std::nan("");
  EXPECT_THROW(Coupling<double>{bad}, InvalidInput);
}

TEST(Instrument, ValidationNamesTheField) {
  InstrumentParams<double> p;
  p.shaft_length = -0.1;
  try {
    validate(p);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.item(), "InstrumentParams.shaft_length");
  }
}

TEST(Instrument, LoopFunctionsDoNotAllocate) {
  const InstrumentParams<double> p;
  const Coupling<double> c = Coupling<double>::makeDefault();
  InstrumentFrames<double> f;
  InstrumentJoints<double> q(0.1, 0.2, 0.3, 0.4);
  Eigen::Vector4d a;
  FULCRUM_EXPECT_NO_ALLOCATION({
    (void)forward(p, q, f);
    a = c.actuatorsFromJoints(q);
    a = c.actuatorTorques(a);
  });
}

}  // namespace
}  // namespace fulcrum::kinematics
