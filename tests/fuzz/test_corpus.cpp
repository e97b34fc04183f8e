// The fuzz targets' regression corpus (tests/fuzz/corpus/<target>/): every input that once broke a
// reader or decoder — the findings of issue 23 — and seeds from the shipped files, replayed through
// the same targets libFuzzer runs. Each must end in a result or a documented refusal, within the
// fuzzing stage's 5 s per input. Large valid inputs that used to take quadratic time are generated
// here (too big to check in) and must finish in linear time.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "targets.hpp"

namespace fulcrum::fuzz {
namespace {

const std::filesystem::path kCorpus = FULCRUM_SOURCE_DIR "/tests/fuzz/corpus";

std::string readAll(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs one input; returns its time [s]; a broken invariant or a foreign exception fails the test.
// Files named seed_* must be accepted; files named after a finding (f<k>_*) must be refused, except
// the valid inputs that were only slow (*_planner_*, *_valid_*).
double replay(const Target& t, const std::string& input, const std::string& label) {
  const auto start = std::chrono::steady_clock::now();
  Outcome o;
  try {
    o = t.run(input);
  } catch (const std::exception& e) {
    ADD_FAILURE() << t.name << " / " << label << ": escaped: " << e.what();
    return 0.0;
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const bool valid = label.find("_planner_") != std::string::npos || label.find("_valid_") != std::string::npos;
  if (label.rfind("seed_", 0) == 0 || valid) {
    EXPECT_TRUE(o.accepted) << t.name << " / " << label << " refused: " << o.message;
  } else if (label.size() > 1 && label[0] == 'f' && label[1] >= '1' && label[1] <= '9') {
    EXPECT_FALSE(o.accepted) << t.name << " / " << label << " accepted";
  }
  std::printf("  %-22s %-34s %s\n", t.name, label.c_str(),
              o.accepted ? "accepted" : core::excerpt(o.message, 110).c_str());
  return s;
}

class Corpus : public ::testing::TestWithParam<Target> {};

TEST_P(Corpus, EveryInputEndsInAResultOrARefusal) {
  const Target& t = GetParam();
  const std::filesystem::path dir = kCorpus / t.name;
  ASSERT_TRUE(std::filesystem::is_directory(dir)) << dir;
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  ASSERT_FALSE(files.empty()) << dir;
  double slowest = 0.0;
  std::string slowest_name;
  for (const auto& f : files) {
    const double s = replay(t, readAll(f), f.filename().string());
    EXPECT_LT(s, 5.0) << f.filename().string() << " took " << s << " s";
    if (s > slowest) {
      slowest = s;
      slowest_name = f.filename().string();
    }
  }
  std::printf("[ corpus ] %s: %zu inputs, slowest %s %.3f s\n", t.name, files.size(), slowest_name.c_str(), slowest);
}

INSTANTIATE_TEST_SUITE_P(Fuzz, Corpus, ::testing::ValuesIn(kTargets),
                         [](const ::testing::TestParamInfo<Target>& i) { return std::string(i.param.name); });

// ---- valid inputs that used to take quadratic time (issue 23, finding 5) ----------------------------

TEST(LinearTime, TwentyThousandTaskletsParse) {
  std::string text = R"({"format": "fulcrum-task", "version": 1, "tasklets": [)";
  for (int i = 0; i < 20000; ++i)
    text += std::string(i ? ",\n" : "\n") + "{\"name\": \"t" + std::to_string(i) +
            "\", \"kind\": \"linear\", \"track\": \"left\", \"duration\": [1, 2]}";
  text += "]}";
  const auto start = std::chrono::steady_clock::now();
  const task::Task t = task::parseTask(text, "many.json");
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(t.tasklets.size(), 20000U);
  std::printf("[ linear ] 20,000 tasklets (%zu bytes) parsed in %.3f s (was 35 s)\n", text.size(), s);
  EXPECT_LT(s, 5.0);
}

TEST(LinearTime, FiftyThousandArmsInADemonstrationCsv) {
  std::string text = "# fulcrum demonstration v1\narm,t,x,y,z,qw,qx,qy,qz,jaw\n";
  for (int i = 0; i < 50000; ++i) text += "arm" + std::to_string(i) + ",0,0,0,0,1,0,0,0,0.5\n";
  std::istringstream in(text);
  const auto start = std::chrono::steady_clock::now();
  const io::Demonstration d = io::readDemonstrationCsv(in, "arms.csv");
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(d.arms.size(), 50000U);
  std::printf("[ linear ] 50,000 arms read in %.3f s (was 3.4 s)\n", s);
  EXPECT_LT(s, 5.0);
}

TEST(LinearTime, ASlabWhoseNodesShareAnXIsValidatedFast) {
  // A valid 1 x 300 x 300 slab, 181k nodes, all with x in {0, 1}: the duplicate-node sweep over x
  // was quadratic within each x value (28 s).
  const fem::TetMesh m = fem::makeBox(1, 300, 300, Eigen::Vector3d(0.001, 0.3, 0.3), fem::TetPattern::kSix);
  EXPECT_EQ(m.nodeCount(), 2 * 301 * 301);
  const auto start = std::chrono::steady_clock::now();
  m.validate();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("[ linear ] %d-node slab validated in %.3f s (was 28 s)\n", m.nodeCount(), s);
  EXPECT_LT(s, 10.0);
}

}  // namespace
}  // namespace fulcrum::fuzz
