// System configuration: the default layout, JSON round trip, and errors that name the item.
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "fulcrum/kinematics/system_config.hpp"

namespace fulcrum::kinematics {
namespace {

std::string messageOf(const std::string& text) {
  try {
    (void)parseSystemConfig(text, "gantry.json");
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

TEST(SystemConfig, DefaultHasFourArmsAndOneEndoscope) {
  const SystemConfig c = SystemConfig::paperDefault();
  ASSERT_EQ(c.arms.size(), 4U);
  EXPECT_EQ(c.arms[c.endoscopeIndex()].name, "endoscope");
  for (std::size_t i = 0; i < 4; ++i) EXPECT_NO_THROW((void)c.makeArm(i));
}

TEST(SystemConfig, JsonRoundTrip) {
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

TEST(SystemConfig, LoadsTheShippedExampleFile) {
  const SystemConfig c = loadSystemConfig(FULCRUM_SOURCE_DIR "/examples/config/four_arm_gantry.json");
  EXPECT_EQ(c.arms.size(), 4U);
  EXPECT_EQ(c.endoscopeIndex(), 2U);
}

TEST(SystemConfig, MalformedFilesNameTheItem) {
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

TEST(SystemConfig, HostileFilesAreInvalidInputNamingFileLineAndField) {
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
  expectMessage("\"rv6sl\"", "7", "arms[0].robot: expected a string");
  expectMessage("\"rv6sl\"", "\"" + std::string(5000, 'r') + "\"", "unknown robot 'rrrrrrrr");
  expectMessage("\"version\": 1", "\"version\": 4294967297", "version");
  expectMessage("\"fulcrum\": [", "\"fulcrum\": [1e400, ", "number out of range");
  expectMessage("\"arms\":", "\"x\": " + std::string(1000, '{') + ", \"arms\":", "nested deeper than");
  expectMessage("\"tool\": \"endoscope\"", "\"tool\": \"instrument\"", "no arm holds the endoscope");
  expectMessage("\"tool\": \"instrument\"", "\"tool\": \"endoscope\"", "a second endoscope arm");
  const std::string m = messageOf(good);
  EXPECT_EQ(m, "");
}

}  // namespace
}  // namespace fulcrum::kinematics
