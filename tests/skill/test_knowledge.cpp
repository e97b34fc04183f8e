// Knowledge base and instantiation: save → load → instantiate is bitwise the instantiation of the
// original; the trajectories follow the anchor object rigidly into a new environment, are sampled at
// 1 kHz without jumps and keep the schedule; the trocar check reports the first infeasible time and
// arm; malformed files are refused naming the field; the flow field keeps a planar path out of an
// obstacle that the plain similarity re-targeting runs through, and otherwise keeps its shape.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fulcrum/skill.hpp"
#include "fulcrum/task/task_file.hpp"
#include "fulcrum/sim/synthetic.hpp"
#include "test_support.hpp"

namespace fulcrum::skill {
namespace {

using sim::SyntheticOptions;
using sim::makeSyntheticDemonstration;

Eigen::Isometry3d pose(double yaw, const Eigen::Vector3d& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = p;
  return T;
}

// The generator's demonstration (recorded around the origin) learnt with the site at the origin.
const LearnResult& learnt() {
  static const LearnResult r = [] {
    SyntheticOptions o;
    o.rate = 100.0;
    o.noise = 0.1e-3;
    o.right_last = SyntheticOptions::RightLast::kFollow;
    o.follow_rotation =
        Eigen::AngleAxisd(0.5, Eigen::Vector3d(0.2, 0.3, 1.0).normalized()).toRotationMatrix();
    Environment env;
    env.objects["site"] = Eigen::Isometry3d::Identity();
    return learn(task::loadTask(FULCRUM_SOURCE_DIR "/examples/knot_tying/demonstration.task.json"),
                 makeSyntheticDemonstration(o).demo, env);
  }();
  return r;
}

// The patient: the site 17 cm lower (below the fulcrums of `SystemConfig::paperDefault`), turned.
Environment patient(double yaw = 0.2) {
  Environment env;
  env.objects["site"] = pose(yaw, Eigen::Vector3d(0.005, 0.02, -0.165));
  return env;
}

bool bitwiseEqual(const Instantiation& a, const Instantiation& b) {
  if (a.arms.size() != b.arms.size() || a.time.size() != b.time.size()) return false;
  for (std::size_t k = 0; k < a.arms.size(); ++k) {
    for (std::size_t i = 0; i < a.time.size(); ++i) {
      if (std::memcmp(a.arms[k].pose[i].matrix().data(), b.arms[k].pose[i].matrix().data(),
                      16 * sizeof(double)) != 0 ||
          std::memcmp(&a.arms[k].jaw[i], &b.arms[k].jaw[i], sizeof(double)) != 0)
        return false;
    }
  }
  return true;
}

TEST(KnowledgeBase, SaveLoadInstantiateIsBitwiseTheSame) {
  const LearnResult& r = learnt();
  ASSERT_TRUE(r.report.ok()) << r.report.reason;
  const std::string path = ::testing::TempDir() + "/fulcrum_kb.json";
  saveKnowledgeBase(r.knowledge, path);
  const KnowledgeBase loaded = loadKnowledgeBase(path);
  EXPECT_EQ(toJson(loaded), toJson(r.knowledge));
  const Instantiation a = instantiate(r.knowledge, patient()), b = instantiate(loaded, patient());
  EXPECT_TRUE(bitwiseEqual(a, b));
  EXPECT_GT(a.time.size(), 4000U);
}

TEST(Instantiation, FollowsTheAnchorAndKeepsTheSchedule) {
  const LearnResult& r = learnt();
  ASSERT_TRUE(r.report.ok()) << r.report.reason;
  const Environment e1 = patient(0.0), e2 = patient(0.4);
  const Instantiation a = instantiate(r.knowledge, e1), b = instantiate(r.knowledge, e2);
  ASSERT_EQ(a.time.size(), b.time.size());
  const Eigen::Isometry3d delta = e2.objects.at("site") * e1.objects.at("site").inverse();
  double worst = 0.0, step = 0.0;
  for (std::size_t k = 0; k < a.arms.size(); ++k) {
    for (std::size_t i = 0; i < a.time.size(); ++i) {
      worst =
          std::max(worst, (delta * a.arms[k].pose[i].translation() - b.arms[k].pose[i].translation()).norm());
      ASSERT_TRUE(a.arms[k].pose[i].matrix().allFinite());
      if (i > 0)
        step = std::max(step, (a.arms[k].pose[i].translation() - a.arms[k].pose[i - 1].translation()).norm());
    }
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT(step, 0.1 * 1e-3 * 1.5);  // ≤ the velocity limit (0.1 m/s) per 1 ms sample, with blending
  EXPECT_DOUBLE_EQ(a.time[1] - a.time[0], 1e-3);
  // The '=' pair starts together; every tasklet lasts at least its demonstrated duration.
  const int l = a.task.find("left_loop"), rr = a.task.find("right_loop");
  EXPECT_NEAR(a.schedule.slots[static_cast<std::size_t>(l)].start,
              a.schedule.slots[static_cast<std::size_t>(rr)].start, 1e-9);
  for (const Primitive& p : r.knowledge.primitives) {
    const task::Slot& s = a.schedule.slots[static_cast<std::size_t>(a.task.find(p.tasklet))];
    EXPECT_GE(s.end - s.start, p.duration + r.knowledge.general.hold - 1e-9) << p.tasklet;
  }
  // The gripper: closed while winding, open while looping.
  const ArmTrajectory& left = a.arms[0];
  for (std::size_t i = 0; i < a.time.size(); ++i) {
    const int t = left.tasklet[i];
    if (t == a.task.find("left_wind") &&
        a.time[i] < a.schedule.slots[static_cast<std::size_t>(t)].end - 0.3) {
      ASSERT_DOUBLE_EQ(left.jaw[i], 0.1);
    }
    if (t == a.task.find("left_loop") &&
        a.time[i] < a.schedule.slots[static_cast<std::size_t>(t)].end - 0.3) {
      ASSERT_DOUBLE_EQ(left.jaw[i], 0.8);
    }
  }
  EXPECT_LT(a.max_join_gap, 4e-3);  // up to two dwell radii between a motion's end and the next's start
}

TEST(Instantiation, TrocarFeasibilityReportsTheFirstFailure) {
  const LearnResult& r = learnt();
  ASSERT_TRUE(r.report.ok()) << r.report.reason;
  const kinematics::SystemConfig system = kinematics::SystemConfig::paperDefault();
  TrocarFeasibility ok_check(system);
  InstantiationOptions o;
  o.feasibility = std::ref(ok_check);
  const Instantiation a = instantiate(r.knowledge, patient(), o);
  EXPECT_TRUE(a.feasible) << a.infeasible_arm << " at " << a.first_infeasible_time
                          << " s: " << core::toString(a.infeasible_status);
  // The site 30 cm away: out of reach at once.
  Environment far = patient();
  far.objects["site"].translation() += Eigen::Vector3d(0.3, 0.3, 0.0);
  TrocarFeasibility far_check(system);
  o.feasibility = std::ref(far_check);
  const Instantiation b = instantiate(r.knowledge, far, o);
  EXPECT_FALSE(b.feasible);
  EXPECT_EQ(b.first_infeasible_time, 0.0);
  EXPECT_EQ(b.infeasible_arm, "left");
  // A check that fails after 2.5 s on the right arm only: reported there, not earlier.
  double when = -1.0;
  o.feasibility = [&when, t = 0.0, n = 0](const std::string& arm, const Eigen::Isometry3d&, double) mutable {
    if (arm == "left") t = 1e-3 * n++;  // the left arm is checked first at every sample
    if (arm == "right" && t >= 2.5) {
      if (when < 0.0) when = t;
      return Status::kUnreachable;
    }
    return Status::kOk;
  };
  const Instantiation c = instantiate(r.knowledge, patient(), o);
  EXPECT_FALSE(c.feasible);
  EXPECT_EQ(c.infeasible_arm, "right");
  EXPECT_NEAR(c.first_infeasible_time, 2.5, 1e-9);
  EXPECT_EQ(c.infeasible_status, Status::kUnreachable);
}

TEST(Instantiation, AroundAnObstacleByTheFlowField) {
  const LearnResult& r = learnt();
  ASSERT_TRUE(r.report.ok()) << r.report.reason;
  Environment env = patient();
  const Instantiation plain = instantiate(r.knowledge, env);
  // A 4 mm sphere on the middle of left_wind's path.
  const int w = plain.task.find("left_wind");
  const task::Slot& s = plain.schedule.slots[static_cast<std::size_t>(w)];
  const auto mid = static_cast<std::size_t>(std::lround(0.5 * (s.start + s.end - 0.3) * 1000.0));
  env.obstacles.push_back({plain.arms[0].pose[mid].translation(), 4e-3});
  const Instantiation around = instantiate(r.knowledge, env);
  ASSERT_FALSE(around.notes.empty());
  EXPECT_NE(around.notes.front().find("left_wind"), std::string::npos) << around.notes.front();
  double clearance = 1.0;
  for (std::size_t i = 0; i < around.time.size(); ++i) {
    if (around.arms[0].tasklet[i] != w) continue;
    clearance =
        std::min(clearance, (around.arms[0].pose[i].translation() - env.obstacles[0].centre).norm() - 4e-3);
  }
  EXPECT_GT(clearance, 0.5e-3);  // margin 1 mm
  InstantiationOptions rigid;
  rigid.flow_field = false;
  const Instantiation through = instantiate(r.knowledge, env, rigid);
  EXPECT_TRUE(bitwiseEqual(through, plain));
}

TEST(FlowField, KeepsTheShapeAndTheClearance) {
  std::vector<Eigen::Vector2d> demo;
  for (int i = 0; i <= 30; ++i) {
    const double a = std::numbers::pi * i / 30.0;
    demo.emplace_back(0.02 * (1.0 - std::cos(a)), 0.015 * std::sin(a));
  }
  const Eigen::Vector2d start(0.01, 0.0), goal(0.05, 0.01);
  const PlanarPath affine = retargetSimilarity(demo, start, goal);
  const auto distance = [](const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b,
                           double* mean) {
    double worst = 0.0, sum = 0.0;
    for (const Eigen::Vector2d& p : a) {
      double d = 1.0;
      for (std::size_t i = 1; i < b.size(); ++i) {
        const Eigen::Vector2d e = b[i] - b[i - 1];
        const double t = std::clamp((p - b[i - 1]).dot(e) / e.squaredNorm(), 0.0, 1.0);
        d = std::min(d, (b[i - 1] + t * e - p).norm());
      }
      worst = std::max(worst, d);
      sum += d;
    }
    if (mean != nullptr) *mean = sum / static_cast<double>(a.size());
    return worst;
  };
  // The similarity maps the ends exactly and keeps the shape (ratios of distances).
  EXPECT_LT((affine.points.front() - start).norm() + (affine.points.back() - goal).norm(), 1e-15);
  // Without obstacles the flow follows it.
  const PlanarPath free = retargetFlowField(demo, start, goal, {});
  EXPECT_LT(distance(free.points, affine.points, nullptr), 0.02e-3);
  EXPECT_EQ(free.points.back(), goal);
  // An obstacle on the path: the similarity runs through it, the flow goes around and comes back.
  for (const Eigen::Vector2d& off :
       {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.001, 0.002), Eigen::Vector2d(-0.002, -0.001)}) {
    const CircleObstacle o{affine.points[15] + off, 4e-3};
    const PlanarPath through = retargetSimilarity(demo, start, goal, {o});
    const PlanarPath around = retargetFlowField(demo, start, goal, {o});
    EXPECT_LT(through.clearance, -1e-3);
    EXPECT_GT(around.clearance, 0.9e-3);  // the 1 mm margin, to the integration's sampling
    double mean = 0.0;
    const double worst = distance(around.points, affine.points, &mean);
    EXPECT_LT(worst, 4e-3 + 1.5e-3);  // never farther than the obstacle's radius and margin
    EXPECT_LT(mean, 1.5e-3);
    EXPECT_EQ(around.points.front(), start);
    EXPECT_EQ(around.points.back(), goal);
  }
  EXPECT_THROW((void)retargetFlowField(demo, start, goal, {CircleObstacle{start, 2e-3}}), InvalidInput);
  EXPECT_THROW((void)retargetFlowField(demo, start, goal, {CircleObstacle{goal, -1.0}}), InvalidInput);
  EXPECT_THROW((void)retargetSimilarity(demo, start, start), InvalidInput);
}

TEST(KnowledgeBase, MalformedFilesAreRefusedNamingTheField) {
  const LearnResult& r = learnt();
  ASSERT_TRUE(r.report.ok()) << r.report.reason;
  const std::string good = toJson(r.knowledge);
  const auto refuse = [&](const std::string& from, const std::string& to, const std::string& expect,
                          bool last = false) {
    std::string text = good;
    const std::size_t at = last ? text.rfind(from) : text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    const std::string msg = test::invalidInputMessage([&] { (void)parseKnowledgeBase(text, "kb.json"); });
    EXPECT_NE(msg.find(expect), std::string::npos) << "'" << msg << "' lacks '" << expect << "'";
    EXPECT_NE(msg.find("kb.json"), std::string::npos) << msg;
  };
  refuse("\"fulcrum-knowledge\"", "\"fulcrum-task\"", "format");
  refuse("\"version\": 1", "\"version\": 2", "version", true);  // the file's, not the embedded task's
  refuse("\"rate\":", "\"rte\":", "general.rate");
  refuse("\"tasklet\": \"left_wind\"", "\"tasklet\": \"left_winds\"", "left_winds");
  refuse("\"fit_rms\":", "\"fit_rms\": \"x\", \"old\":", "fit_rms");
  refuse("\"linear_velocity\":", "\"linear_velocity\": -1, \"x\":", "linear_velocity");
  EXPECT_NE(test::invalidInputMessage([&] {
              (void)parseKnowledgeBase(good.substr(0, good.size() / 2), "kb.json");
            }).find("JSON syntax error"),
            std::string::npos);
  // Issue 23: hostile values are refused at load time, naming the field, cut to an excerpt.
  refuse("\"linear_velocity\":", "\"linear_velocity\": \"inf\", \"x\":", "general.limits.linear_velocity");
  refuse("\"linear_acceleration\":", "\"linear_acceleration\": \"inf\", \"x\":", "linear_acceleration");
  refuse("\"rate\":", "\"rate\": 1e308, \"x\":", "general.rate: must be in [1, 1e+05]");
  refuse("\"rate\":", "\"rate\": 1e400, \"x\":", "number out of range");
  refuse("\"force_factor\":", "\"force_factor\": -1.5, \"x\":", "general.force_factor");
  refuse("\"hold\":", "\"hold\": -0.1, \"x\":", "general.hold");
  refuse("\"duration\":", "\"duration\": 0, \"x\":", ".duration: must be > 0");
  refuse("\"duration\":", "\"duration\": -3, \"x\":", ".duration");
  refuse("\"version\": 1", "\"version\": 4294967297", "version", true);
  refuse("\"anchor\":", "\"deep\": " + std::string(20000, '[') + std::string(20000, ']') + ", \"anchor\":",
         "nested deeper than 64 levels");
  refuse("\"anchor\":", "\"anchor\": 1, \"anchor\":", "duplicate key 'anchor'");
  refuse("\"kind\": \"linear\"", "\"kind\": 7", "kind");  // in the embedded task: no type_error escapes
  {
    // Plane axes that are not orthonormal (a 2D primitive's plane).
    std::string text = good;
    const std::size_t plane = text.find("\"plane\"");
    ASSERT_NE(plane, std::string::npos);
    const std::size_t x = text.find("\"x\"", plane);
    const std::size_t open = text.find('[', x);
    text.replace(open, text.find(']', open) - open + 1, "[1, 0.5, 0]");
    const std::string msg = test::invalidInputMessage([&] { (void)parseKnowledgeBase(text, "kb.json"); });
    EXPECT_NE(msg.find(".plane: x and y must be orthonormal"), std::string::npos) << msg;
  }
  {
    // Finding 23.7: makespan × rate used to reach a size_t conversion of inf; now bounded.
    KnowledgeBase slow = r.knowledge;
    slow.general.rate = 1e5;
    for (Primitive& p : slow.primitives) p.duration = 1e5;
    for (task::Tasklet& t : slow.task.tasklets) t.max_duration = std::numeric_limits<double>::infinity();
    const KnowledgeBase back = parseKnowledgeBase(toJson(slow), "kb.json");  // each value is in range
    const std::string msg = test::invalidInputMessage([&] { (void)instantiate(back, patient()); });
    EXPECT_NE(msg.find("max_samples"), std::string::npos) << msg;
  }
  EXPECT_NE(
      test::invalidInputMessage([] { (void)loadKnowledgeBase("/nonexistent/kb.json"); }).find("cannot open"),
      std::string::npos);
  // A knowledge base missing a tasklet's primitive.
  KnowledgeBase kb = r.knowledge;
  kb.primitives.pop_back();
  EXPECT_NE(
      test::invalidInputMessage([&] { (void)parseKnowledgeBase(toJson(kb), "kb.json"); }).find("right_loop"),
      std::string::npos);
  EXPECT_THROW((void)instantiate(kb, patient()), InvalidInput);
  Environment nowhere;
  EXPECT_NE(test::invalidInputMessage([&] { (void)instantiate(r.knowledge, nowhere); }).find("site"),
            std::string::npos);
}

}  // namespace
}  // namespace fulcrum::skill
