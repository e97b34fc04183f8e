// The one pose schema of the JSON files: both rotation spellings, their round trips, and every
// malformed pose refused naming file:line:column and the field.
#include <cmath>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include "fulcrum/core/rotation.hpp"
#include "fulcrum/io/pose_json.hpp"

namespace fulcrum::io {
namespace {

Eigen::Isometry3d readText(const std::string& text) {
  const JsonDocument doc(text, "p.json");
  return readPose(doc, doc.root(), "base");
}

std::string errorOf(const std::string& text) {
  try {
    (void)readText(text);  // the refusal is the result under test
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

Eigen::Isometry3d samplePose() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = core::fromRollPitchYaw(0.3, -1.1, 2.9);
  T.translation() << -0.35, 0.4, 1.2;
  return T;
}

TEST(PoseJson, MatrixRoundTripIsBitForBit) {
  const Eigen::Isometry3d T = samplePose();
  const Eigen::Isometry3d back = readText(poseJson(T, PoseRotation::kMatrix).dump());
  EXPECT_EQ(back.matrix(), T.matrix());
}

TEST(PoseJson, RollPitchYawRoundTripToRounding) {
  const Eigen::Isometry3d T = samplePose();
  const Eigen::Isometry3d back = readText(poseJson(T, PoseRotation::kRollPitchYawDegrees).dump());
  EXPECT_LT((back.matrix() - T.matrix()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ(back.translation(), T.translation());
}

TEST(PoseJson, BothSpellingsMeanTheSamePose) {
  const Eigen::Isometry3d a = readText(R"({"position": [1, 2, 3], "rpy_deg": [0, 0, 90]})");
  const Eigen::Isometry3d b = readText(R"({"position": [1, 2, 3], "R": [0, -1, 0, 1, 0, 0, 0, 0, 1]})");
  EXPECT_LT((a.matrix() - b.matrix()).cwiseAbs().maxCoeff(), 1e-15);  // cos(90°) in floating point
  const Eigen::Isometry3d legacy = readText(R"({"p": [1, 2, 3], "R": [0, -1, 0, 1, 0, 0, 0, 0, 1]})");
  EXPECT_EQ(legacy.matrix(), b.matrix());
  EXPECT_EQ(readText(R"({"position": [1, 2, 3]})").linear(), Eigen::Matrix3d::Identity());
}

TEST(PoseJson, MalformedPosesNameTheField) {
  EXPECT_EQ(errorOf(R"({"rpy_deg": [0, 0, 0]})"), "p.json:1:1: base.position: missing");
  EXPECT_EQ(errorOf(R"({"position": [0, 0, 0], "p": [0, 0, 0]})"), "p.json:1:30: base.p: give position or p, not both");
  EXPECT_EQ(errorOf(R"({"position": [0, 0, 0], "rpy_deg": [0, 0, 0], "R": [1, 0, 0, 0, 1, 0, 0, 0, 1]})"),
            "p.json:1:52: base.R: give rpy_deg or R, not both");
  EXPECT_EQ(errorOf(R"({"position": [0, 0, 0], "R": [1, 0, 0, 0, 1, 0, 0, 0, -1]})"),
            "p.json:1:30: base.R: is not a rotation");
  EXPECT_EQ(errorOf(R"({"position": [0, 0, 0], "R": [2, 0, 0, 0, 1, 0, 0, 0, 1]})"),
            "p.json:1:30: base.R: is not a rotation");
  EXPECT_EQ(errorOf(R"({"position": [0, 0, 0], "R": [1, 0, 0]})"), "p.json:1:30: base.R: expected 9 numbers (row by row)");
  EXPECT_EQ(errorOf(R"({"position": [0, 0, "x"]})"), "p.json:1:21: base.position[2]: expected a number");
  EXPECT_EQ(errorOf(R"({"position": [0, 0]})"), "p.json:1:14: base.position: expected an array of 3 numbers");
  EXPECT_EQ(errorOf(R"([1, 2])"), "p.json:1:1: base: expected an object with position and rpy_deg or R");
  EXPECT_EQ(errorOf(R"({"position": [0, 0, 0], "R": [1, 0, 0, 0, 1, 0, 0, 0, 1e400]})").substr(0, 7), "p.json:");
}

}  // namespace
}  // namespace fulcrum::io
