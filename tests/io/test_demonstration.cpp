// Demonstration files: fulcrum's CSV round-trips bit for bit; the JIGSAWS kinematics reader maps the
// four 19-column blocks to the right fields and makes the rotations orthonormal; transcriptions are
// read as 1-based inclusive frame ranges; every malformed input names its file and line.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "fulcrum/io.hpp"
#include "test_support.hpp"

namespace fulcrum::io {
namespace {

Demonstration sample(bool with_force) {
  std::mt19937_64 rng(test::kSeed);
  std::normal_distribution<double> n(0.0, 1.0);
  Demonstration d;
  for (const char* name : {"left", "right"}) {
    ArmTrack a;
    a.name = name;
    for (int i = 0; i < 50; ++i) {
      a.time.push_back(0.01 * i);
      a.position.emplace_back(0.01 * n(rng), 0.01 * n(rng), 0.1 + 0.01 * n(rng));
      a.orientation.push_back(Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized());
      a.jaw.push_back(0.5 + 0.1 * n(rng));
      if (with_force) a.force.emplace_back(n(rng), n(rng), n(rng));
    }
    d.arms.push_back(a);
  }
  return d;
}

std::string readError(const std::string& text) {
  return test::invalidInputMessage([&] {
    std::istringstream in(text);
    (void)readDemonstrationCsv(in, "demo.csv");
  });
}

TEST(DemonstrationCsv, RoundTripIsExact) {
  for (bool with_force : {false, true}) {
    const Demonstration d = sample(with_force);
    std::ostringstream out;
    writeDemonstrationCsv(out, d);
    std::istringstream in(out.str());
    const Demonstration back = readDemonstrationCsv(in);
    ASSERT_EQ(back.arms.size(), 2U);
    for (std::size_t a = 0; a < 2; ++a) {
      EXPECT_EQ(back.arms[a].name, d.arms[a].name);
      EXPECT_EQ(back.arms[a].time, d.arms[a].time);
      EXPECT_EQ(back.arms[a].position, d.arms[a].position);
      EXPECT_EQ(back.arms[a].jaw, d.arms[a].jaw);
      EXPECT_EQ(back.arms[a].force, d.arms[a].force);
      for (std::size_t i = 0; i < d.arms[a].size(); ++i) {
        // normalize() on reading may move the last bit of an already unit quaternion
        EXPECT_LT((back.arms[a].orientation[i].coeffs() - d.arms[a].orientation[i].coeffs()).norm(), 1e-15);
      }
    }
    EXPECT_NE(back.arm("right"), nullptr);
    EXPECT_EQ(back.arm("camera"), nullptr);
  }
}

TEST(DemonstrationCsv, InterleavedArmsAndCommentsAreRead) {
  std::istringstream in(std::string(kDemonstrationCsvMagic) +
                        "\r\narm,t,x,y,z,qw,qx,qy,qz,jaw\r\nleft,0,0,0,0,1,0,0,0,0.5\r\n# a comment\r\n\r\n"
                        "right,0,1,2,3,0,1,0,0,0.1\r\nleft,0.1,+1e-3,0,0,1,0,0,0,0.4\r\n");
  const Demonstration d = readDemonstrationCsv(in);
  ASSERT_EQ(d.arms.size(), 2U);
  EXPECT_EQ(d.arms[0].size(), 2U);
  EXPECT_EQ(d.arms[0].position[1].x(), 1e-3);
  EXPECT_EQ(d.arms[1].position[0], Eigen::Vector3d(1, 2, 3));
  EXPECT_FALSE(d.arms[0].hasForce());
}

TEST(DemonstrationCsv, MalformedFilesNameTheLine) {
  const std::string head = std::string(kDemonstrationCsvMagic) + "\narm,t,x,y,z,qw,qx,qy,qz,jaw\n";
  EXPECT_NE(readError("arm,t\n").find("demo.csv:1"), std::string::npos);
  EXPECT_NE(readError(std::string(kDemonstrationCsvMagic) + "\narm,t,x\n").find("demo.csv:2"),
            std::string::npos);
  EXPECT_NE(readError(std::string(kDemonstrationCsvMagic) + "\narm,t,x,y,z,qw,qx,qy,qz,grip\n").find("'jaw'"),
            std::string::npos);
  EXPECT_NE(readError(head + "left,0,0,0,0,1,0,0,0,0.5\nleft,0.1,0,0,0,1,0,0,0\n")
                .find("demo.csv:4: expected 10 fields, found 9"),
            std::string::npos);
  EXPECT_NE(
      readError(head + "left,0,nan,0,0,1,0,0,0,0.5\n").find("demo.csv:3: field 'x' is not a finite number"),
      std::string::npos);
  EXPECT_NE(readError(head + "left,0,0,0,0,1,0,0,0,abc\n").find("'jaw'"), std::string::npos);
  EXPECT_NE(readError(head + "left,0,0,0,0,2,0,0,0,0.5\n").find("quaternion"), std::string::npos);
  EXPECT_NE(readError(head + "left,0,0,0,0,1,0,0,0,0.5\nleft,0,0,0,0,1,0,0,0,0.5\n")
                .find("demo.csv:4: time of arm 'left' does not increase"),
            std::string::npos);
  EXPECT_NE(readError(head + ",0,0,0,0,1,0,0,0,0.5\n").find("empty arm name"), std::string::npos);
  EXPECT_NE(readError(head).find("no samples"), std::string::npos);
  Demonstration bad = sample(false);
  bad.arms[1].jaw.pop_back();
  std::ostringstream out;
  EXPECT_NE(test::invalidInputMessage([&] { writeDemonstrationCsv(out, bad); }).find("arm 'right'"),
            std::string::npos);
}

// A JIGSAWS-like file: frame i, block b, column c holds 1000·b + c + i/1000 (rotations: a rotation
// about z by 0.01·i, slightly de-orthonormalised as in the recordings).
std::string jigsawsText(int frames) {
  std::ostringstream out;
  out.precision(9);
  for (int i = 0; i < frames; ++i) {
    for (int b = 0; b < 4; ++b) {
      const Eigen::Matrix3d r =
          Eigen::AngleAxisd(0.01 * i + b, Eigen::Vector3d::UnitZ()).toRotationMatrix() * 1.0001;
      for (int c = 0; c < 19; ++c) {
        double v = 1000.0 * b + c + i / 1000.0;
        if (c >= 3 && c < 12) v = r((c - 3) / 3, (c - 3) % 3);
        out << "    " << v;
      }
    }
    out << "\n";
  }
  return out.str();
}

TEST(Jigsaws, KinematicsBlocksMapToTheirFields) {
  std::istringstream in(jigsawsText(120));
  const JigsawsKinematics k = readJigsawsKinematics(in, "Knot_Tying_B001.txt");
  ASSERT_EQ(k.frames(), 120U);
  EXPECT_EQ(k.master_left.position[7], Eigen::Vector3d(0.007, 1.007, 2.007));
  EXPECT_EQ(k.master_right.linear_velocity[7], Eigen::Vector3d(1012.007, 1013.007, 1014.007));
  EXPECT_EQ(k.slave_left.angular_velocity[3], Eigen::Vector3d(2015.003, 2016.003, 2017.003));
  EXPECT_EQ(k.slave_right.gripper[119], 3018.119);
  EXPECT_NEAR(k.slave_right.rotation[5](0, 1), -std::sin(0.05 + 3) * 1.0001, 1e-8);
  const Demonstration d = k.slaves();
  ASSERT_EQ(d.arms.size(), 2U);
  EXPECT_EQ(d.arms[0].name, "left");
  EXPECT_DOUBLE_EQ(d.arms[1].time[30], 1.0);
  EXPECT_EQ(d.arms[1].jaw[119], 3018.119);
  // The nearest rotation of 1.0001·R is R.
  const Eigen::Quaterniond expected(Eigen::AngleAxisd(0.01 * 40 + 2, Eigen::Vector3d::UnitZ()));
  EXPECT_LT(d.arms[0].orientation[40].angularDistance(expected), 1e-7);
  EXPECT_EQ(k.masters().arms[0].position[7], k.master_left.position[7]);
}

TEST(Jigsaws, MalformedKinematicsNameTheLine) {
  std::string text = jigsawsText(5);
  std::string bad = text;
  bad.insert(bad.find('\n', bad.find('\n') + 1), " 1.0");  // line 2 gets a 77th field
  std::istringstream a(bad);
  EXPECT_NE(test::invalidInputMessage([&] {
              (void)readJigsawsKinematics(a, "k.txt");
            }).find("k.txt:2: expected 76 fields, found 77"),
            std::string::npos);
  bad = text;
  bad.replace(bad.find("1000.001"), 8, "1000.0x1");
  std::istringstream b(bad);
  EXPECT_NE(
      test::invalidInputMessage([&] { (void)readJigsawsKinematics(b, "k.txt"); }).find("k.txt:2: column 20"),
      std::string::npos);
  std::istringstream c("\n\n");
  EXPECT_NE(test::invalidInputMessage([&] { (void)readJigsawsKinematics(c, "k.txt"); }).find("no frames"),
            std::string::npos);
}

TEST(Jigsaws, Transcriptions) {
  std::istringstream in("61 145 G1 \n146 306 G5\r\n\n307 503 G11\n");
  const std::vector<JigsawsGesture> g = readJigsawsTranscription(in, "t.txt");
  ASSERT_EQ(g.size(), 3U);
  EXPECT_EQ(g[0].start, 61);
  EXPECT_EQ(g[1].end, 306);
  EXPECT_EQ(g[2].label, "G11");
  const auto error = [](const std::string& text) {
    std::istringstream s(text);
    return test::invalidInputMessage([&] { (void)readJigsawsTranscription(s, "t.txt"); });
  };
  EXPECT_NE(error("61 145 G1\n100 200 G2\n").find("t.txt:2: overlaps"), std::string::npos);
  EXPECT_NE(error("61 45 G1\n").find("t.txt:1: needs 1 <= start <= end"), std::string::npos);
  EXPECT_NE(error("61 145 X1\n").find("t.txt:1: expected 'start end G<k>'"), std::string::npos);
  EXPECT_NE(error("61 145\n").find("t.txt:1"), std::string::npos);
  EXPECT_NE(error("").find("no gestures"), std::string::npos);
}

TEST(Jigsaws, GestureSetsPerTask) {
  EXPECT_EQ(jigsawsTaskOf("Knot_Tying_B001"), "Knot_Tying");
  EXPECT_EQ(jigsawsTaskOf("Suturing_F003"), "Suturing");
  EXPECT_EQ(jigsawsTaskOf("B001"), "");
  EXPECT_EQ(jigsawsSubjectOf("Knot_Tying_B001"), "B");
  EXPECT_EQ(jigsawsSubjectOf("Suturing_FG12"), "FG");
  EXPECT_EQ(jigsawsSubjectOf("B001"), "B");
  EXPECT_EQ(jigsawsSubjectOf("Knot_Tying_B"), "");     // no trial number
  EXPECT_EQ(jigsawsSubjectOf("Knot_Tying_001"), "");   // no subject letters
  EXPECT_EQ(jigsawsSubjectOf(""), "");
  const auto read = [](const std::string& text, std::string_view task) {
    std::istringstream s(text);
    return readJigsawsTranscription(s, "Knot_Tying_B001.txt", task);
  };
  // Knot tying: G1, G11 ... G15 only.
  EXPECT_EQ(read("1 40 G1\n41 90 G12\n91 99 G15\n", "Knot_Tying").size(), 3U);
  const std::string refused =
      test::invalidInputMessage([&] { (void)read("1 40 G1\n41 90 G5\n", "Knot_Tying"); });
  EXPECT_NE(refused.find("Knot_Tying_B001.txt:2: G5 is not a gesture of Knot_Tying (G1, G11, G12, G13, G14, G15)"),
            std::string::npos)
      << refused;
  // A task the reader has no vocabulary for, or none named: all of G1 ... G15.
  EXPECT_EQ(read("1 40 G5\n41 90 G7\n", "Suturing").size(), 2U);
  EXPECT_EQ(read("1 40 G5\n41 90 G15\n", "").size(), 2U);
  for (long k = 1; k <= kJigsawsGestureCount; ++k) {
    const bool knot = k == 1 || k >= 11;
    EXPECT_EQ((jigsawsGestureSet("Knot_Tying") >> k) & 1U, knot ? 1U : 0U) << k;
    EXPECT_EQ((jigsawsGestureSet("Needle_Passing") >> k) & 1U, 1U) << k;
  }
  EXPECT_EQ(jigsawsGestureSet("") & 1U, 0U);  // no G0
}

TEST(Jigsaws, FindsTrialsWithTheirSubjectAndTask) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "fulcrum_test_jigsaws_find" / "Knot_Tying";
  fs::remove_all(dir.parent_path());
  fs::create_directories(dir / "kinematics" / "AllGestures");
  fs::create_directories(dir / "transcriptions");
  for (const char* n : {"Knot_Tying_C002", "Knot_Tying_B001", "Knot_Tying_Z009"}) {
    std::ofstream(dir / "transcriptions" / (std::string(n) + ".txt")) << "1 2 G1\n";
    if (std::string(n) != "Knot_Tying_Z009")  // no kinematics: not a trial
      std::ofstream(dir / "kinematics" / "AllGestures" / (std::string(n) + ".txt")) << "\n";
  }
  const std::vector<JigsawsTrialFiles> t = findJigsawsTrials(dir.string());
  ASSERT_EQ(t.size(), 2U);
  EXPECT_EQ(t[0].name, "Knot_Tying_B001");
  EXPECT_EQ(t[0].subject, "B");
  EXPECT_EQ(t[0].task, "Knot_Tying");
  EXPECT_EQ(t[1].subject, "C");
  fs::remove_all(dir.parent_path());
}

TEST(Jigsaws, WriterRoundTrip) {
  const Demonstration d = sample(false);
  std::stringstream k;
  writeJigsawsKinematics(k, d);
  const JigsawsKinematics r = readJigsawsKinematics(k, "written.txt", 30.0);
  ASSERT_EQ(r.frames(), d.arms[0].size());
  const Demonstration back = r.slaves();
  for (std::size_t a = 0; a < 2; ++a) {
    for (std::size_t i = 0; i < r.frames(); ++i) {
      EXPECT_EQ(back.arms[a].position[i], d.arms[a].position[i]);  // 17 digits: exact
      EXPECT_EQ(back.arms[a].jaw[i], d.arms[a].jaw[i]);
      EXPECT_LT(back.arms[a].orientation[i].angularDistance(d.arms[a].orientation[i]), 1e-12);
    }
  }
  EXPECT_EQ(r.master_left.position, r.slave_left.position);
  std::stringstream t;
  writeJigsawsTranscription(t, {{1, 40, "G1"}, {41, 90, "G12"}});
  const std::vector<JigsawsGesture> g = readJigsawsTranscription(t);
  ASSERT_EQ(g.size(), 2U);
  EXPECT_EQ(g[1].start, 41);
  EXPECT_EQ(g[1].label, "G12");
  Demonstration one = d;
  one.arms.pop_back();
  std::stringstream bad;
  EXPECT_THROW(writeJigsawsKinematics(bad, one), InvalidInput);
}

}  // namespace
}  // namespace fulcrum::io
