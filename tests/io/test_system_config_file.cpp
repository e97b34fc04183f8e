// The system configuration file (io/system_config_file.hpp): round trips, the shipped file, and
// malformed and hostile files named by file, line, column and field.
#include <cmath>
#include <fstream>
#include <functional>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "fulcrum/io/system_config_file.hpp"

namespace fulcrum::kinematics {
namespace {

using io::loadSystemConfig;
using io::parseSystemConfig;
using io::toJson;

std::string messageOf(const std::string& text) {
  try {
    (void)parseSystemConfig(text, "gantry.json");
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

TEST(SystemConfigFile, JsonRoundTrip) {
  const SystemConfig c = SystemConfig::paperDefault();
  const SystemConfig back = parseSystemConfig(toJson(c), "default.json");
  ASSERT_EQ(back.arms.size(), c.arms.size());
  for (std::size_t i = 0; i < c.arms.size(); ++i) {
    EXPECT_EQ(back.arms[i].name, c.arms[i].name);
    EXPECT_EQ(back.arms[i].tool, c.arms[i].tool);
    EXPECT_LE((back.arms[i].T_world_base.matrix() - c.arms[i].T_world_base.matrix()).norm(), 1e-12);
    EXPECT_LE((back.arms[i].trocar.p_world_fulcrum - c.arms[i].trocar.p_world_fulcrum).norm(), 1e-15);
  }
}


TEST(SystemConfigFile, LoadsTheShippedExampleFile) {
  const SystemConfig c = loadSystemConfig(FULCRUM_SOURCE_DIR "/examples/config/four_arm_gantry.json");
  EXPECT_EQ(c.arms.size(), 4U);
  EXPECT_EQ(c.endoscopeIndex(), 2U);
}


TEST(SystemConfigFile, MalformedFilesNameTheItem) {
  const std::string good = toJson(SystemConfig::paperDefault());
  EXPECT_NE(messageOf("{\n  \"format\": \"fulcrum-system\",\n  \"version\": 1,\n  \"arms\": [ }").find("gantry.json:4:"),
            std::string::npos)
      << messageOf("{\n \"arms\": [ }");
  EXPECT_NE(messageOf("{\"format\": \"other\"}").find("format"), std::string::npos);
  EXPECT_NE(messageOf("{\"format\": \"fulcrum-system\", \"version\": 2, \"arms\": []}").find("version"),
            std::string::npos);
  std::string no_endoscope = good;
  for (std::size_t p = no_endoscope.find("\"endoscope\""); p != std::string::npos;
       p = no_endoscope.find("\"endoscope\"")) {
    no_endoscope.replace(p, 11, "\"scope2\"");
  }
  EXPECT_NE(messageOf(no_endoscope).find("tool"), std::string::npos) << messageOf(no_endoscope);
  std::string bad_robot = good;
  bad_robot.replace(bad_robot.find("rv6sl"), 5, "rv9zz");
  EXPECT_NE(messageOf(bad_robot).find("arms[0].robot"), std::string::npos) << messageOf(bad_robot);
  std::string bad_number = good;
  const std::size_t f = bad_number.find("\"fulcrum\"");
  bad_number.replace(bad_number.find('[', f), 1, "[\"x\", ");
  EXPECT_NE(messageOf(bad_number).find("arms[0].trocar.fulcrum"), std::string::npos) << messageOf(bad_number);
  std::string duplicate = good;
  duplicate.replace(duplicate.find("\"right\""), 7, "\"left\"");
  EXPECT_NE(messageOf(duplicate).find("duplicate arm name"), std::string::npos);
  EXPECT_THROW((void)loadSystemConfig("/nonexistent/gantry.json"), InvalidInput);
}


TEST(SystemConfigFile, HostileFilesAreInvalidInputNamingFileLineAndField) {
  // Issue 23: no nlohmann exception escapes, numbers that overflow and deep nesting are refused,
  // and every message (the endoscope's too) starts with the file.
  const std::string good = toJson(SystemConfig::paperDefault());
  const auto expectMessage = [&](const std::string& from, const std::string& to, const std::string& expect) {
    std::string text = good;
    const std::size_t at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    const std::string m = messageOf(text);
    EXPECT_EQ(m.rfind("gantry.json:", 0), 0U) << m;
    EXPECT_NE(m.find(expect), std::string::npos) << "'" << m << "' lacks '" << expect << "'";
  };
  expectMessage("\"left\"", "5", "arms[0].name");
  expectMessage("\"rv6sl\"", "7", "arms[0].robot: expected a robot name or an object with its numbers");
  expectMessage("\"rv6sl\"", "\"" + std::string(5000, 'r') + "\"", "unknown robot 'rrrrrrrr");
  expectMessage("\"version\": 1", "\"version\": 4294967297", "version");
  expectMessage("\"fulcrum\": [", "\"fulcrum\": [1e400, ", "number out of range");
  expectMessage("\"arms\":", "\"x\": " + std::string(1000, '{') + ", \"arms\":", "nested deeper than");
  expectMessage("\"tool\": \"endoscope\"", "\"tool\": \"instrument\"", "no arm holds the endoscope");
  expectMessage("\"tool\": \"instrument\"", "\"tool\": \"endoscope\"", "a second endoscope arm");
  const std::string m = messageOf(good);
  EXPECT_EQ(m, "");
}


TEST(SystemConfigFile, DefaultEqualsTheShippedFile) {
  // One gantry: the built-in layout and examples/config/four_arm_gantry.json describe the same arms
  // (the file's yaw angles are decimal degrees, so the bases agree to rounding, the rest exactly).
  const SystemConfig d = SystemConfig::paperDefault();
  const SystemConfig f = loadSystemConfig(FULCRUM_SOURCE_DIR "/examples/config/four_arm_gantry.json");
  ASSERT_EQ(f.arms.size(), d.arms.size());
  for (std::size_t i = 0; i < d.arms.size(); ++i) {
    const ArmConfig &a = d.arms[i], &b = f.arms[i];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.tool, b.tool);
    EXPECT_TRUE(a.robot.sameNumbers(b.robot)) << a.name;
    EXPECT_LE((a.T_world_base.matrix() - b.T_world_base.matrix()).cwiseAbs().maxCoeff(), 1e-15) << a.name;
    EXPECT_EQ(a.T_flange_mount.matrix(), b.T_flange_mount.matrix()) << a.name;
    EXPECT_EQ(a.instrument.shaft_length, b.instrument.shaft_length) << a.name;
    EXPECT_EQ(a.instrument.pitch_to_yaw, b.instrument.pitch_to_yaw) << a.name;
    EXPECT_EQ(a.instrument.yaw_to_tip, b.instrument.yaw_to_tip) << a.name;
    EXPECT_EQ(a.instrument.limits.lower, b.instrument.limits.lower) << a.name;
    EXPECT_EQ(a.instrument.limits.upper, b.instrument.limits.upper) << a.name;
    EXPECT_EQ(a.trocar.p_world_fulcrum, b.trocar.p_world_fulcrum) << a.name;
    EXPECT_EQ(a.trocar.min_depth, b.trocar.min_depth) << a.name;
    EXPECT_EQ(a.trocar.min_outside, b.trocar.min_outside) << a.name;
    EXPECT_LE((a.port_axis - b.port_axis).norm(), 1e-15) << a.name;
    EXPECT_EQ(a.home.robot, b.home.robot) << a.name;
    EXPECT_EQ(a.home.instrument, b.home.instrument) << a.name;
  }
}


TEST(SystemConfigFile, ACalibratedRobotHomeAndAxisRoundTripExactly) {
  SystemConfig c = SystemConfig::paperDefault();
  RobotModel calibrated = robotModel("rv6sl");
  calibrated.name = "rv6sl-serial-1234";
  calibrated.geometry.c2 += 1.25e-4;  // a measured upper arm
  calibrated.geometry.offsets[1] = 3e-4;
  calibrated.limits.upper(3) = 2.5;
  calibrated.rated_speed(5) = 10.0;
  calibrated.provenance = "laser-tracker calibration";
  c.arms[0].robot = calibrated;
  c.arms[1].home.robot(3) = 0.25;
  c.arms[2].port_axis = Eigen::Vector3d(0.1, -0.2, -1.0).normalized();
  const std::string text = toJson(c);
  EXPECT_NE(text.find("rv6sl-serial-1234"), std::string::npos);
  const SystemConfig back = parseSystemConfig(text, "calibrated.json");
  EXPECT_TRUE(back.arms[0].robot.sameNumbers(calibrated));
  EXPECT_EQ(back.arms[0].robot.provenance, "laser-tracker calibration");
  EXPECT_TRUE(back.arms[1].robot.sameNumbers(robotModel("rv6sl")));  // written as its name
  EXPECT_EQ(back.arms[1].home.robot, c.arms[1].home.robot);
  EXPECT_LE((back.arms[2].port_axis - c.arms[2].port_axis).norm(), 1e-15);
  EXPECT_EQ(back.makeArm(0).robot().c2, calibrated.geometry.c2);
  EXPECT_EQ(back.makeArm(0).limits().upper(3), 2.5);
}


TEST(SystemConfigFile, RobotObjectsHomesAndAxesAreChecked) {
  SystemConfig c = SystemConfig::paperDefault();
  RobotModel m = robotModel("rv6sl");
  m.name = "custom";
  c.arms[0].robot = m;
  const nlohmann::json good = nlohmann::json::parse(toJson(c));
  ASSERT_EQ(messageOf(good.dump()), "");
  const auto expectMessage = [&](const std::function<void(nlohmann::json&)>& change, const std::string& expect) {
    nlohmann::json j = good;
    change(j["arms"][0]);
    const std::string msg = messageOf(j.dump(1));
    EXPECT_EQ(msg.rfind("gantry.json:", 0), 0U) << msg;
    EXPECT_NE(msg.find(expect), std::string::npos) << "'" << msg << "' lacks '" << expect << "'";
  };
  expectMessage([](nlohmann::json& a) { a["robot"]["c2"] = -0.38; }, "arms[0].robot: RobotModel 'custom' geometry");
  expectMessage([](nlohmann::json& a) { a["robot"].erase("c2"); }, "arms[0].robot.c2: missing");
  expectMessage([](nlohmann::json& a) { a["robot"]["rated_speed"][2] = 0.0; }, "rated_speed J3");
  expectMessage([](nlohmann::json& a) { a["robot"]["signs"].push_back(1.0); },
                "arms[0].robot.signs: expected an array of 6");
  expectMessage([](nlohmann::json& a) { a["robot"]["signs"][0] = 2.0; }, "sign must be +1 or -1");
  expectMessage([](nlohmann::json& a) { a["robot"]["home"][0] = 9.0; }, "home J1");
  expectMessage([](nlohmann::json& a) { a["home"][1] = 9.6; }, "arms[0].home: outside the robot's joint limits");
  expectMessage([](nlohmann::json& a) { a["home"][0] = "a"; }, "arms[0].home[0]: expected a number");
  expectMessage([](nlohmann::json& a) { a["trocar"]["axis"].push_back(0.5); }, "arms[0].trocar.axis: expected an array of 3");
  expectMessage([](nlohmann::json& a) { a["trocar"]["axis"] = {0.1, 0.0, -1.0}; },
                "arms[0].trocar.axis: must be a unit vector");
  // Without an axis the default one: the file need not repeat it.
  nlohmann::json j = good;
  j["arms"][1]["trocar"].erase("axis");
  const SystemConfig no_axis = parseSystemConfig(j.dump(), "gantry.json");
  EXPECT_EQ(no_axis.arms[1].port_axis, nominalPortAxis(no_axis.arms[1].T_world_base, no_axis.arms[1].trocar.p_world_fulcrum));
}

}  // namespace
}  // namespace fulcrum::kinematics
