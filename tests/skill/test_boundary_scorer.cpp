// The learned boundary scorer: the one-to-one matching against a brute-force maximum matching, the
// features' invariance to the units of positions and gripper angles, peak picking, the parameter
// file's bit-exact round trip and its refusals; and on real da Vinci recordings (JIGSAWS knot tying,
// subjects B–E, read from ../shared/data/jigsaws when present): all 19 trials parsed, the
// leave-one-subject-out figures, never below the gripper-only baseline, and the trainer reproducing
// the shipped parameter file bit for bit.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fulcrum/skill/boundary_scorer.hpp"
#include "fulcrum/skill/gesture_task.hpp"
#include "fulcrum/skill/instantiation.hpp"

namespace fulcrum::skill {
namespace {

const std::string kKnotTying = std::string(FULCRUM_SOURCE_DIR) + "/../shared/data/jigsaws/Knot_Tying";
const std::string kShippedModel =
    std::string(FULCRUM_SOURCE_DIR) + "/data/skill/jigsaws_boundary_scorer.json";

// Maximum bipartite matching by augmenting paths (Kuhn): the oracle of the one-to-one matching.
std::size_t maximumMatching(const std::vector<double>& det, const std::vector<double>& tru, double tol) {
  std::vector<int> owner(det.size(), -1);
  std::size_t m = 0;
  for (std::size_t t = 0; t < tru.size(); ++t) {
    std::vector<char> seen(det.size(), 0);
    std::function<bool(std::size_t)> augment = [&](std::size_t u) {
      for (std::size_t d = 0; d < det.size(); ++d) {
        if (seen[d] || std::abs(det[d] - tru[u]) > tol) continue;
        seen[d] = 1;
        if (owner[d] < 0 || augment(static_cast<std::size_t>(owner[d]))) {
          owner[d] = static_cast<int>(u);
          return true;
        }
      }
      return false;
    };
    if (augment(t)) ++m;
  }
  return m;
}

TEST(BoundaryScore, MatchesAsManyPairsAsAMaximumMatching) {
  // Nearest-first would give 1.5 the detection at 1.9 and leave 2.3 unmatched.
  const BoundaryScore s = scoreBoundaries({1.0, 1.9}, {1.5, 2.3}, 0.5);
  EXPECT_EQ(s.offsets.size(), 2U);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<double> det(rng() % 12), tru(rng() % 12);
    for (double& x : det) x = u(rng);
    for (double& x : tru) x = u(rng);
    const double tol = 0.1 + 0.1 * static_cast<double>(trial % 10);
    ASSERT_EQ(scoreBoundaries(det, tru, tol).offsets.size(), maximumMatching(det, tru, tol))
        << "trial " << trial;
  }
}

// Two arms moving with pauses and gripper cycles, at 30 Hz.
io::Demonstration twoArms(std::size_t n, double position_scale, double jaw_scale, double jaw_offset) {
  io::Demonstration d;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 1e-4);
  for (int a = 0; a < 2; ++a) {
    io::ArmTrack t;
    t.name = a == 0 ? "left" : "right";
    for (std::size_t i = 0; i < n; ++i) {
      const double time = static_cast<double>(i) / 30.0;
      const double phase = std::sin(0.7 * time + a);
      t.time.push_back(time);
      t.position.push_back(position_scale * Eigen::Vector3d(0.02 * phase * phase + noise(rng) + 0.05 * a,
                                                            0.01 * std::cos(0.4 * time) + noise(rng),
                                                            0.005 * time + noise(rng)));
      t.orientation.emplace_back(Eigen::AngleAxisd(0.3 * std::sin(0.5 * time + a), Eigen::Vector3d::UnitZ()));
      t.jaw.push_back(jaw_offset + jaw_scale * (std::sin(0.9 * time + 2 * a) > 0.2 ? 1.0 : 0.1));
    }
    d.arms.push_back(t);
  }
  return d;
}

TEST(BoundaryFeatures, ShapeAndInvarianceToUnits) {
  const io::Demonstration d = twoArms(600, 1.0, 1.0, 0.0);
  const Eigen::MatrixXd f = boundaryFeatures(d);
  ASSERT_EQ(f.rows(), 600);
  ASSERT_EQ(f.cols(), static_cast<Eigen::Index>(kBoundaryFeatureCount));
  EXPECT_TRUE(f.allFinite());
  // Millimetres instead of metres, a gripper in degrees with an offset: the same features (speeds and
  // distances are relative to the trial's medians, gripper angles to its percentile range).
  const Eigen::MatrixXd g = boundaryFeatures(twoArms(600, 1000.0, 57.3, 0.2));
  EXPECT_LT((f - g).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(BoundaryFeatures, RefusesWhatItCannotUse) {
  io::Demonstration d = twoArms(100, 1.0, 1.0, 0.0);
  io::Demonstration one = d;
  one.arms.pop_back();
  EXPECT_THROW((void)boundaryFeatures(one), InvalidInput);
  io::Demonstration nan = d;
  nan.arms[1].position[40].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)boundaryFeatures(nan), InvalidInput);
  io::Demonstration inf = d;
  inf.arms[0].jaw[3] = std::numeric_limits<double>::infinity();
  EXPECT_THROW((void)boundaryFeatures(inf), InvalidInput);
  io::Demonstration shorter = d;
  shorter.arms[0].jaw.pop_back();
  EXPECT_THROW((void)boundaryFeatures(shorter), InvalidInput);
  io::Demonstration backwards = d;
  backwards.arms[0].time[50] = backwards.arms[0].time[49];
  EXPECT_THROW((void)boundaryFeatures(backwards), InvalidInput);
}

TEST(PickPeaks, KeepsTheHighestAndSuppressesItsNeighbours) {
  Eigen::VectorXd p = Eigen::VectorXd::Zero(40);
  p[5] = 0.5, p[7] = 0.9, p[12] = 0.4, p[30] = 0.05, p[33] = 0.3;
  // 7 suppresses 5 (2 apart) but not 12 (5 apart); 30 is below the threshold.
  EXPECT_EQ(pickPeaks(p, 0.1, 3), (std::vector<std::size_t>{7, 12, 33}));
  EXPECT_EQ(pickPeaks(p, 0.1, 5), (std::vector<std::size_t>{7, 33}));
  EXPECT_TRUE(pickPeaks(p, 0.95, 3).empty());
}

BoundaryScorer someScorer() {
  BoundaryScorer s;
  const auto m = static_cast<Eigen::Index>(kBoundaryFeatureCount);
  s.mean = Eigen::VectorXd::LinSpaced(m, -1.0 / 3.0, 2.0 / 7.0);
  s.scale = Eigen::VectorXd::LinSpaced(m, 0.1, std::sqrt(2.0));
  s.weights = Eigen::VectorXd::LinSpaced(m, -std::acos(-1.0), 1e-300);
  s.bias = -3.0000000000000004;
  s.threshold = 0.07;
  s.min_separation = 1.3;
  s.drop_first = true;
  s.trained_on = "test";
  return s;
}

TEST(BoundaryScorerFile, RoundTripsBitForBit) {
  const BoundaryScorer s = someScorer();
  const BoundaryScorer r = parseBoundaryScorer(toJson(s).dump(1), "scorer.json");
  for (Eigen::Index i = 0; i < s.mean.size(); ++i) {
    EXPECT_EQ(r.mean[i], s.mean[i]);
    EXPECT_EQ(r.scale[i], s.scale[i]);
    EXPECT_EQ(r.weights[i], s.weights[i]);
  }
  EXPECT_EQ(r.bias, s.bias);
  EXPECT_EQ(r.threshold, s.threshold);
  EXPECT_EQ(r.min_separation, s.min_separation);
  EXPECT_EQ(r.drop_first, true);
  EXPECT_EQ(r.drop_last, false);
  EXPECT_EQ(r.trained_on, "test");
}

TEST(BoundaryScorerFile, RefusesMalformedFilesNamingTheItem) {
  const nlohmann::json good = toJson(someScorer());
  const auto refuses = [](const std::string& text, const std::string& fragment) {
    try {
      (void)parseBoundaryScorer(text, "scorer.json");
      ADD_FAILURE() << "accepted: " << text.substr(0, 80);
    } catch (const InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  refuses("", "scorer.json:1:1: JSON syntax error");
  refuses("{\"format\": ", "JSON syntax error");
  refuses("[1e400]", "scorer.json:1:2: number out of range");
  refuses("[]", "one JSON object");
  refuses("{}", "format: missing");
  refuses(std::string(100000, '[') + std::string(100000, ']'), "scorer.json:1:17: nested deeper than 16");
  refuses("{\"format\": \"a\", \"format\": \"b\"}", "scorer.json:1:17: duplicate key 'format'");
  nlohmann::json j = good;
  j["format"] = "something.else";
  refuses(j.dump(), ": format");
  j = good;
  j["version"] = 4294967297LL;
  refuses(j.dump(), ": version");
  j = good;
  j["features"] = "fulcrum.boundary-features/0";
  refuses(j.dump(), ": features");
  j = good;
  j["weights"].erase(0);
  refuses(j.dump(), ": weights");
  j = good;
  j["mean"][3] = "0.5";
  refuses(j.dump(), ": mean[3]");
  j = good;
  j["scale"][0] = 0.0;
  refuses(j.dump(), ": scale[0]");
  j = good;
  j["threshold"] = 1.5;
  refuses(j.dump(), ": threshold");
  j = good;
  j["min_separation"] = -1.0;
  refuses(j.dump(), ": min_separation");
  j = good;
  j["bias"] = nullptr;
  refuses(j.dump(), ": bias");
  j = good;
  j["drop_first"] = 1;
  refuses(j.dump(), ": drop_first");
  j = good;
  j["bias"] = "x";
  refuses(j.dump(1), "scorer.json:2:10: bias: expected a number");  // dump(1) sorts keys: bias is line 2
  EXPECT_THROW((void)loadBoundaryScorer("/nonexistent/scorer.json"), InvalidInput);
}

TEST(BoundaryScorer, RefusesAScorerOfAnotherSize) {
  BoundaryScorer s = someScorer();
  s.weights.resize(3);
  EXPECT_THROW((void)segmentWithScorer(twoArms(100, 1.0, 1.0, 0.0), s), InvalidInput);
}

TEST(BoundaryTraining, RefusesBadOptionsAndData) {
  EXPECT_THROW((void)trainBoundaryScorer({}), InvalidInput);
  LabelledTrial t{"Synthetic_S001", "S", twoArms(300, 1.0, 1.0, 0.0), {3.0, 6.0}};
  BoundaryTrainingOptions o;
  o.l2 = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)trainBoundaryScorer({t}, o), InvalidInput);
  o = {};
  o.separations = {0.5, -1.0};
  EXPECT_THROW((void)trainBoundaryScorer({t}, o), InvalidInput);
  LabelledTrial none = t;
  none.boundaries.clear();
  EXPECT_THROW((void)trainBoundaryScorer({none}), InvalidInput);
  EXPECT_THROW((void)evaluateLoso({t, t}), InvalidInput);  // one subject
}

TEST(GestureTask, OneTaskletPerGestureAndArmOrderedAndSynchronous) {
  const io::Demonstration d = twoArms(300, 1.0, 1.0, 0.0);
  // Cuts at samples 60, 150, 200 (and one too close to 200, and the last sample: ignored).
  const std::vector<GestureBoundary> b{
      {150, 5.0, false}, {60, 2.0, false}, {200, 6.67, false}, {201, 6.7, false}, {299, 9.97, false}};
  const GestureTask g = gestureTask(d, b);
  ASSERT_EQ(g.task.tasklets.size(), 8U);  // 4 gestures × 2 arms
  EXPECT_TRUE(g.task.validate().empty());
  ASSERT_TRUE(g.segmentation.report.ok());
  ASSERT_EQ(g.segmentation.segments.size(), 8U);
  const std::size_t cuts[] = {0, 60, 150, 200, 299};
  for (std::size_t k = 0; k < 4; ++k) {
    const Segment& s = g.segmentation.segments[k];
    EXPECT_EQ(s.tasklet, "left_" + std::to_string(k + 1));
    EXPECT_EQ(s.range.begin, cuts[k]);
    EXPECT_EQ(s.range.end, cuts[k + 1] + 1);
    EXPECT_DOUBLE_EQ(s.start_time, d.arms[0].time[cuts[k]]);
    EXPECT_EQ(g.segmentation.segments[4 + k].track, "right");
  }
  std::size_t precedes = 0, synchronous = 0;
  for (const task::Relation& r : g.task.relations) {
    precedes += r.type == task::RelationType::kPrecedes ? 1U : 0U;
    synchronous += r.type == task::RelationType::kSynchronous ? 1U : 0U;
  }
  EXPECT_EQ(precedes, 6U);
  EXPECT_EQ(synchronous, 4U);
  // Learnt and instantiated: the plan starts where the recording is at each cut.
  Environment env;
  env.objects["site"] = Eigen::Isometry3d::Identity();
  const LearnResult l = learnGestures(d, b, env);
  ASSERT_TRUE(l.report.ok()) << l.report.reason;
  const Instantiation inst = instantiate(l.knowledge, env);
  ASSERT_EQ(inst.arms.size(), 2U);
  EXPECT_LT((inst.arms[0].pose.front().translation() - d.arms[0].position.front()).norm(), 2e-3);
  EXPECT_THROW((void)gestureTask(io::Demonstration{}, b), InvalidInput);
  GestureTaskOptions bad;
  bad.max_duration_factor = std::numeric_limits<double>::infinity();
  EXPECT_THROW((void)gestureTask(d, b, "g", bad), InvalidInput);
}

// ---- real recordings -------------------------------------------------------------------------

bool haveJigsaws() {
  if (std::filesystem::is_directory(kKnotTying + "/transcriptions")) return true;
  std::printf(
      "[  SKIPPED ] JIGSAWS knot tying not found at %s (the shared data folder beside the checkout)\n",
      kKnotTying.c_str());
  return false;
}

const std::vector<LabelledTrial>& knotTying() {
  static const std::vector<LabelledTrial> trials = loadJigsawsTrials(kKnotTying);
  return trials;
}

TEST(JigsawsKnotTying, AllNineteenTrialsParse) {
  if (!haveJigsaws()) GTEST_SKIP() << "JIGSAWS knot tying not found at " << kKnotTying;
  const std::vector<LabelledTrial>& t = knotTying();
  ASSERT_EQ(t.size(), 19U);
  std::set<std::string> subjects;
  std::size_t boundaries = 0;
  for (const LabelledTrial& x : t) {
    subjects.insert(x.subject);
    boundaries += x.boundaries.size();
    ASSERT_EQ(x.demo.arms.size(), 2U);
    EXPECT_GT(x.demo.arms[0].size(), 1000U) << x.name;
    EXPECT_FALSE(x.boundaries.empty()) << x.name;
  }
  EXPECT_EQ(subjects, (std::set<std::string>{"B", "C", "D", "E"}));
  EXPECT_EQ(t[0].name, "Knot_Tying_B001");
  EXPECT_EQ(t[0].demo.arms[0].size(), 1735U);
  // B001's second gesture starts at frame 86: (86 − 1) / 30 s.
  EXPECT_DOUBLE_EQ(t[0].boundaries.front(), 85.0 / 30.0);
  EXPECT_EQ(boundaries, 179U);
}

TEST(JigsawsKnotTying, LeaveOneSubjectOutBeatsTheGripperBaselineEverywhere) {
  if (!haveJigsaws()) GTEST_SKIP() << "JIGSAWS knot tying not found at " << kKnotTying;
  const LosoResult r = evaluateLoso(knotTying());
  ASSERT_EQ(r.folds.size(), 4U);
  for (const LosoResult::Fold& f : r.folds) {
    std::printf("held out %s: F1 %.3f / %.3f (gripper only %.3f / %.3f)\n", f.subject.c_str(),
                f.at_half.score().f1, f.at_one.score().f1, f.gripper_half.score().f1,
                f.gripper_one.score().f1);
    EXPECT_GE(f.at_half.score().f1, f.gripper_half.score().f1) << f.subject;
    EXPECT_GE(f.at_one.score().f1, f.gripper_one.score().f1) << f.subject;
  }
  const double f05 = r.pooled(0).score().f1, f10 = r.pooled(1).score().f1;
  std::printf("LOSO micro F1 %.3f at ±0.5 s, %.3f at ±1 s (gripper only %.3f / %.3f)\n", f05, f10,
              r.pooled(2).score().f1, r.pooled(3).score().f1);
  // Measured 0.695 / 0.815; the floor is 0.60 / 0.75, its stretch 0.66 at ±0.5 s.
  EXPECT_GE(f05, 0.67);
  EXPECT_GE(f10, 0.79);
}

TEST(JigsawsKnotTying, EveryTrialLearnsAGestureTaskThatInstantiates) {
  if (!haveJigsaws()) GTEST_SKIP() << "JIGSAWS knot tying not found at " << kKnotTying;
  const BoundaryScorer s = loadBoundaryScorer(kShippedModel);
  Environment env;
  env.objects["site"] = Eigen::Isometry3d::Identity();
  for (const LabelledTrial& t : knotTying()) {
    const std::vector<GestureBoundary> b = segmentWithScorer(t.demo, s);
    const LearnResult l = learnGestures(t.demo, b, env);
    ASSERT_TRUE(l.report.ok()) << t.name << ": " << l.report.reason;
    EXPECT_EQ(l.knowledge.task.tasklets.size(), 2 * (b.size() + 1)) << t.name;
    const Instantiation inst = instantiate(l.knowledge, env);
    EXPECT_TRUE(inst.schedule.consistent) << t.name;
    // The executors are slower than a surgeon's quick gestures, never more than the task allows.
    EXPECT_GT(inst.schedule.makespan, t.demo.arms[0].time.back() - t.demo.arms[0].time.front()) << t.name;
  }
}

TEST(JigsawsKnotTying, TrainerReproducesTheShippedParameters) {
  // The same choices exactly, the continuous parameters to 1e-12 (bit for bit only on the machine
  // that wrote the file: Eigen's products block by the detected cache sizes).
  if (!haveJigsaws()) GTEST_SKIP() << "JIGSAWS knot tying not found at " << kKnotTying;
  const BoundaryScorer s = trainBoundaryScorer(knotTying());
  const BoundaryScorer shipped = loadBoundaryScorer(kShippedModel);
  const ScorerDifference d = compareScorers(s, shipped);
  RecordProperty("max_relative_difference", std::to_string(d.max_relative));
  EXPECT_TRUE(d.same_choices);
  EXPECT_LE(d.max_relative, 1e-12);
  EXPECT_FALSE(compareScorers(s, [&] {
                 BoundaryScorer t = shipped;
                 t.threshold += 0.01;
                 return t;
               }()).same_choices);
}

}  // namespace
}  // namespace fulcrum::skill
