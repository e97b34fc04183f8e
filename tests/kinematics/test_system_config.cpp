// System configuration: the default layout, port axes, arms by name, the robot models (the file is
// tested in tests/io/test_system_config_file.cpp).
#include <cmath>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include "fulcrum/kinematics/system_config.hpp"

namespace fulcrum::kinematics {
namespace {

TEST(SystemConfig, DefaultHasFourArmsAndOneEndoscope) {
  const SystemConfig c = SystemConfig::paperDefault();
  ASSERT_EQ(c.arms.size(), 4U);
  EXPECT_EQ(c.arms[c.endoscopeIndex()].name, "endoscope");
  for (std::size_t i = 0; i < 4; ++i) EXPECT_NO_THROW((void)c.makeArm(i));
}


TEST(SystemConfig, PortAxesPointDownAndAwayFromTheirBase) {
  // The default axis: unit, atan(0.45) from straight down, its horizontal part pointing away from
  // the base (the tool reaches across the body), and the arm reaches along it.
  const SystemConfig c = SystemConfig::paperDefault();
  for (const ArmConfig& a : c.arms) {
    const Eigen::Vector3d& u = a.port_axis;
    EXPECT_NEAR(u.norm(), 1.0, 1e-15) << a.name;
    EXPECT_NEAR(std::acos(-u.z()), std::atan(0.45), 1e-12) << a.name;
    Eigen::Vector3d to_base = a.T_world_base.translation() - a.trocar.p_world_fulcrum;
    to_base.z() = 0;
    EXPECT_NEAR(u.head<2>().normalized().dot(to_base.head<2>().normalized()), -1.0, 1e-12) << a.name;
    const Arm<double> arm = c.makeArm(a.name);
    Isometry3<double> T;
    ASSERT_EQ(arm.trocar().straightTip(a.trocar.p_world_fulcrum + 0.08 * u, T), Status::kOk);
    ArmJoints<double> q;
    EXPECT_EQ(arm.solve(T, 0.0, a.home, q), Status::kOk) << a.name;
  }
  EXPECT_THROW((void)nominalPortAxis(Isometry3<double>(Eigen::Translation3d(0.1, 0.2, 1.2)),
                                     Eigen::Vector3d(0.1, 0.2, 0.0)),
               InvalidInput);
}


TEST(SystemConfig, ArmsByName) {
  const SystemConfig c = SystemConfig::paperDefault();
  EXPECT_EQ(c.indexOf("endoscope"), c.endoscopeIndex());
  EXPECT_EQ(&c.arm("right"), &c.arms[1]);
  EXPECT_EQ(c.makeArm("assist").trocar().p_world_fulcrum, c.arms[3].trocar.p_world_fulcrum);
  try {
    (void)c.arm("fifth");
    ADD_FAILURE() << "no throw";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(std::string(e.what()), "arm 'fifth': is not in the system");
  }
}


TEST(RobotModel, EveryKnownNameIsValidAndUnknownOnesAreListed) {
  for (std::string_view name : kKnownRobots) {
    const RobotModel m = robotModel(name);
    EXPECT_EQ(m.name, name);
    EXPECT_NO_THROW(validate(m)) << name;
    EXPECT_FALSE(m.provenance.empty()) << name;
    EXPECT_TRUE(m.sameNumbers(robotModel(name)));
  }
  const RobotModel rv = robotModel("rv6sl");
  EXPECT_EQ(rv.home(2), std::numbers::pi / 2);
  EXPECT_EQ(rv.home(4), std::numbers::pi / 2);
  EXPECT_NEAR(rv.rated_speed(0), 401 * std::numbers::pi / 180, 1e-15);
  try {
    (void)robotModel("ur5");
    ADD_FAILURE() << "no throw";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(std::string(e.what()), "robot 'ur5': unknown robot (known: rv6sl, rv6s, irb2400, kr6r700, tx40, r2000ib)");
  }
  RobotModel bad = rv;
  bad.rated_speed(1) = std::nan("");
  EXPECT_THROW(validate(bad), InvalidInput);
  bad = rv;
  bad.home(0) = 4.0;  // beyond ±170°
  EXPECT_THROW(validate(bad), InvalidInput);
  bad = rv;
  bad.limits.lower(2) = bad.limits.upper(2);
  EXPECT_THROW(validate(bad), InvalidInput);
  bad = rv;
  bad.name.clear();
  EXPECT_THROW(validate(bad), InvalidInput);
  bad = rv;
  bad.geometry.c4 = -1;
  EXPECT_THROW(validate(bad), InvalidInput);
}

}  // namespace
}  // namespace fulcrum::kinematics
