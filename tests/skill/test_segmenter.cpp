// The task-driven segmenter and extraction per kind: on the generator (30 and 100 Hz, σ 0.1 and
// 0.3 mm, 5 seeds) every demonstration is accepted with every primitive of the right kind; the helix
// is rejected as not planar while the planar arcs pass; demonstrations that are not instances of the
// task are rejected naming the tasklet; eq. (7) against the orthogonal plane fit; the synchronized
// map exact on noise-free data and within the bounds at the 95th percentile with noise.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fulcrum/skill.hpp"
#include "fulcrum/task/task_file.hpp"
#include "fulcrum/sim/synthetic.hpp"
#include "test_support.hpp"

namespace fulcrum::skill {
namespace {

using sim::SyntheticDemonstration;
using sim::SyntheticOptions;
using sim::SyntheticSegment;
using sim::makeSyntheticDemonstration;

task::Task demoTask() {
  return task::loadTask(FULCRUM_SOURCE_DIR "/examples/knot_tying/demonstration.task.json");
}

SyntheticOptions followOptions(double rate, double sigma, std::uint64_t seed) {
  SyntheticOptions o;
  o.rate = rate;
  o.noise = sigma;
  o.seed = seed;
  o.right_last = SyntheticOptions::RightLast::kFollow;
  o.follow_rotation = Eigen::AngleAxisd(0.5, Eigen::Vector3d(0.2, 0.3, 1.0).normalized()).toRotationMatrix();
  return o;
}

task::TaskletKind kindOf(SyntheticSegment s) {
  switch (s) {
    case SyntheticSegment::kPlanarArc:
      return task::TaskletKind::kPlanar;
    case SyntheticSegment::kPress:
      return task::TaskletKind::kForceRestricted;
    case SyntheticSegment::kFollow:
      return task::TaskletKind::kSynchronized;
    default:
      return task::TaskletKind::kLinear;
  }
}

TEST(Segmenter, RecognisesEveryTaskletOfTheGenerator) {
  const task::Task task = demoTask();
  const TaskAutomaton fsm(task);
  ASSERT_EQ(fsm.tracks().size(), 2U);
  int runs = 0;
  for (double rate : {30.0, 100.0}) {
    for (double sigma : {0.1e-3, 0.3e-3}) {
      for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        const SyntheticDemonstration d = makeSyntheticDemonstration(followOptions(rate, sigma, seed));
        const SegmentationResult r = fsm.run(d.demo);
        ASSERT_TRUE(r.report.ok()) << r.report.reason << " (rate " << rate << ", σ " << sigma << ", seed " << seed
                                << ")";
        ASSERT_EQ(r.segments.size(), 8U);
        for (std::size_t a = 0; a < 2; ++a) {
          // The truth's moves, in order, against this arm's segments.
          std::vector<std::pair<SyntheticSegment, SampleRange>> moves;
          for (const auto& s : d.truth[a].segments)
            if (s.first != SyntheticSegment::kDwell) moves.push_back(s);
          std::vector<const Segment*> mine;
          for (const Segment& s : r.segments)
            if (s.track == d.demo.arms[a].name) mine.push_back(&s);
          ASSERT_EQ(mine.size(), moves.size());
          for (std::size_t k = 0; k < moves.size(); ++k) {
            EXPECT_EQ(mine[k]->kind, kindOf(moves[k].first)) << mine[k]->tasklet;
            // The segment runs from the true dwell's end to the next true dwell's start (±0.2 s).
            ASSERT_EQ(d.truth[a].dwells.size(), moves.size() + 1);
            const double t0 = d.demo.arms[a].time[d.truth[a].dwells[k].end - 1];
            const double t1 = d.demo.arms[a].time[d.truth[a].dwells[k + 1].begin];
            EXPECT_NEAR(mine[k]->start_time, t0, 0.2) << mine[k]->tasklet;
            EXPECT_NEAR(mine[k]->end_time, t1, 0.2) << mine[k]->tasklet;
          }
        }
        const ExtractionResult x = extractPrimitives(d.demo, r, task);
        EXPECT_TRUE(x.report.ok()) << (x.rejections.empty() ? "" : x.rejections.front());
        ++runs;
      }
    }
  }
  EXPECT_EQ(runs, 20);
}

TEST(Segmenter, ThreeArms) {
  const task::Task task = task::loadTask(FULCRUM_SOURCE_DIR "/examples/knot_tying/demonstration3.task.json");
  for (double rate : {30.0, 100.0}) {
    SyntheticOptions o = followOptions(rate, 0.3e-3, test::kSeed);
    o.assist = true;
    const SyntheticDemonstration d = makeSyntheticDemonstration(o);
    ASSERT_EQ(d.demo.arms.size(), 3U);
    const SegmentationResult r = TaskAutomaton(task).run(d.demo);
    ASSERT_TRUE(r.report.ok()) << r.report.reason;
    ASSERT_EQ(r.segments.size(), 12U);
    int assist = 0;
    for (const Segment& s : r.segments) {
      if (s.track != "assist") continue;
      const task::TaskletKind want =
          s.tasklet == "assist_tension" ? task::TaskletKind::kForceRestricted : task::TaskletKind::kLinear;
      EXPECT_EQ(s.kind, want) << s.tasklet;
      ++assist;
    }
    EXPECT_EQ(assist, 4);
    EXPECT_TRUE(extractPrimitives(d.demo, r, task).report.ok());
  }
}

TEST(Segmenter, TheHelixIsRejectedThePlanarArcsAccepted) {
  task::Task task = demoTask();
  const int i = task.find("right_loop");
  ASSERT_GE(i, 0);
  task.tasklets[static_cast<std::size_t>(i)].kind = task::TaskletKind::kPlanar;  // "2d": must be planar
  task.tasklets[static_cast<std::size_t>(i)].reference.clear();
  for (double rate : {30.0, 100.0}) {
    for (double sigma : {0.1e-3, 0.3e-3}) {
      SyntheticOptions o;
      o.rate = rate;
      o.noise = sigma;
      o.seed = test::kSeed;
      const SyntheticDemonstration d = makeSyntheticDemonstration(o);  // right_last = helix
      const SegmentationResult r = TaskAutomaton(task).run(d.demo);
      ASSERT_TRUE(r.report.ok()) << r.report.reason;
      const ExtractionResult x = extractPrimitives(d.demo, r, task);
      EXPECT_FALSE(x.report.ok());
      ASSERT_EQ(x.rejections.size(), 1U);  // the three planar arcs pass
      EXPECT_NE(x.rejections[0].find("right_loop"), std::string::npos) << x.rejections[0];
      EXPECT_NE(x.rejections[0].find("not planar"), std::string::npos) << x.rejections[0];
    }
  }
}

TEST(Segmenter, RejectsWhatIsNoInstanceOfTheTask) {
  const task::Task task = demoTask();
  const SyntheticDemonstration d = makeSyntheticDemonstration(followOptions(100.0, 0.1e-3, 1));
  {  // the left gripper never closes: left_reach must leave it closed
    io::Demonstration demo = d.demo;
    for (double& j : demo.arms[0].jaw) j = 0.8;
    const SegmentationResult r = TaskAutomaton(task).run(demo);
    EXPECT_FALSE(r.report.ok());
    EXPECT_EQ(r.failed_tasklet, "left_reach");
    EXPECT_EQ(r.failed_track, "left");
    EXPECT_NE(r.report.reason.find("closed"), std::string::npos) << r.report.reason;
    EXPECT_GT(r.failed_time, 1.0);
    EXPECT_TRUE(r.segments.empty());
  }
  {  // one tasklet more than the demonstration shows
    task::Task longer = task;
    task::Tasklet extra = longer.tasklets[static_cast<std::size_t>(longer.find("left_loop"))];
    extra.name = "left_extra";
    extra.pre = {};
    longer.tasklets.push_back(extra);
    longer.relations.push_back(
        {task::RelationType::kPrecedes, longer.find("left_loop"), longer.find("left_extra"), false});
    const SegmentationResult r = TaskAutomaton(longer).run(d.demo);
    EXPECT_FALSE(r.report.ok());
    EXPECT_EQ(r.failed_tasklet, "left_extra");
    EXPECT_NE(r.report.reason.find("not found"), std::string::npos) << r.report.reason;
  }
  {  // a force tasklet where the recording shows no force
    io::Demonstration demo = d.demo;
    for (Eigen::Vector3d& f : demo.arms[1].force) f.setZero();
    const SegmentationResult r = TaskAutomaton(task).run(demo);
    EXPECT_FALSE(r.report.ok());
    EXPECT_EQ(r.failed_tasklet, "right_press");
    EXPECT_NE(r.report.reason.find("no force event"), std::string::npos) << r.report.reason;
  }
  {  // no recording of an arm
    io::Demonstration demo = d.demo;
    demo.arms.pop_back();
    const SegmentationResult r = TaskAutomaton(task).run(demo);
    EXPECT_FALSE(r.report.ok());
    EXPECT_EQ(r.failed_track, "right");
  }
  {  // a relation between arms that the recording contradicts: both presses start together
    task::Task ordered = task;
    ordered.relations.push_back(
        {task::RelationType::kPrecedes, ordered.find("right_press"), ordered.find("left_press"), false});
    const SegmentationResult r = TaskAutomaton(ordered).run(d.demo);
    EXPECT_FALSE(r.report.ok());
    EXPECT_EQ(r.failed_tasklet, "left_press");
    EXPECT_NE(r.report.reason.find("right_press < left_press"), std::string::npos) << r.report.reason;
  }
  {  // a gripper fact that is neither open nor closed
    task::Task bad = task;
    bad.tasklets[0].pre["left.gripper"] = std::string("ajar");
    EXPECT_NE(test::invalidInputMessage([&] { (void)TaskAutomaton(bad); }).find("left.gripper"),
              std::string::npos);
  }
}

TEST(Extraction, Equation7AgainstTheOrthogonalFit) {
  std::mt19937_64 rng(test::kSeed + 7);
  std::normal_distribution<double> g(0.0, 0.1e-3);
  // A tilted plane: both fit it, to the noise.
  const Eigen::Vector3d n = Eigen::Vector3d(0.3, -0.2, 1.0).normalized();
  const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
  std::vector<Eigen::Vector3d> tilted, wall;
  for (int i = 0; i < 60; ++i) {
    const double a = 0.1 * i;
    tilted.push_back(0.02 * std::cos(a) * u + 0.015 * std::sin(a) * v + g(rng) * n);
    wall.emplace_back(0.01 + g(rng), 0.02 * std::cos(a), 0.015 * std::sin(a));  // the plane x = 0.01
  }
  const PlaneFit o = fitPlaneOrthogonal(tilted), z = fitPlaneVertical(tilted);
  ASSERT_TRUE(o.report.ok() && z.report.ok());
  EXPECT_LT(o.rms, 0.15e-3);
  EXPECT_LT(z.rms, 0.2e-3);  // vertical distances: 1/cos(tilt) longer
  EXPECT_GT(std::abs(o.plane.normal().dot(n)), 0.9999);
  EXPECT_GT(std::abs(z.plane.normal().dot(n)), 0.9999);
  // A plane parallel to z: eq. (7) cannot represent it.
  const PlaneFit wo = fitPlaneOrthogonal(wall);
  ASSERT_TRUE(wo.report.ok());
  EXPECT_LT(wo.rms, 0.15e-3);
  EXPECT_GT(std::abs(wo.plane.normal().x()), 0.9999);
  const PlaneFit wz = fitPlaneVertical(wall);
  EXPECT_TRUE(!wz.report.ok() || wz.rms > 3e-3) << "eq. (7) rms " << wz.rms;
  // The threshold rejects: the helix (RMS ≈ 3 mm from its best plane) fails at 1 mm, passes at 10 mm.
  task::Task task = demoTask();
  const int i = task.find("right_loop");
  task.tasklets[static_cast<std::size_t>(i)].kind = task::TaskletKind::kPlanar;
  task.tasklets[static_cast<std::size_t>(i)].reference.clear();
  const SyntheticDemonstration d = makeSyntheticDemonstration();
  const SegmentationResult r = TaskAutomaton(task).run(d.demo);
  ASSERT_TRUE(r.report.ok());
  ExtractionOptions loose;
  loose.max_plane_rms = 10e-3;
  const ExtractionResult lx = extractPrimitives(d.demo, r, task, loose);
  EXPECT_TRUE(lx.report.ok()) << (lx.rejections.empty() ? "" : lx.rejections.front());
  loose.plane_fit = PlaneFitMethod::kVertical;
  loose.max_plane_rms = 1e-3;
  EXPECT_FALSE(extractPrimitives(d.demo, r, task, loose).report.ok());
}

TEST(Extraction, ForceMaximumAndLinearEnds) {
  const task::Task task = demoTask();
  const SyntheticDemonstration d = makeSyntheticDemonstration(followOptions(100.0, 0.1e-3, 2));
  const SegmentationResult r = TaskAutomaton(task).run(d.demo);
  ASSERT_TRUE(r.report.ok());
  const ExtractionResult x = extractPrimitives(d.demo, r, task);
  ASSERT_TRUE(x.report.ok());
  for (const Primitive& p : x.primitives) {
    if (p.kind == task::TaskletKind::kForceRestricted) {
      EXPECT_NEAR(p.max_force.z(), -1.5, 0.12) << p.tasklet;  // 1.5 N press + 0.03 N noise
      EXPECT_LT(p.max_force.head<2>().norm(), 0.15);
    }
    // Primitives start and end on the smoothed path of their arm.
    const std::size_t k = p.track == "left" ? 0 : 1;
    EXPECT_LT((x.paths[k].position(d.demo.arms[k].time.front()) - d.demo.arms[k].position.front()).norm(),
              1e-3);
    EXPECT_TRUE(p.start.matrix().allFinite() && p.end.matrix().allFinite());
  }
}

TEST(Similarity, ExactOnNoiseFreeData) {
  std::vector<Eigen::Vector3d> ref, fol;
  const double s = 0.8;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(0.01, -0.02, 0.03);
  for (int i = 0; i < 50; ++i) {
    const double a = 0.1 * i;
    ref.emplace_back(0.02 * std::cos(a), 0.02 * std::sin(a), 0.004 * a);
    fol.push_back(s * R * ref.back() + t);
  }
  const SimilarityFit f = fitSimilarity(ref, fol);
  EXPECT_NEAR(f.scale, s, 1e-12);
  EXPECT_LT((f.R - R).norm(), 1e-12);
  EXPECT_LT((f.t - t).norm(), 1e-12);
  EXPECT_LT(f.rms, 1e-12);
  EXPECT_FALSE(f.mirrored);
  // A mirror image of the (non-planar) reference is detected.
  std::vector<Eigen::Vector3d> mirror;
  for (const Eigen::Vector3d& p : ref) mirror.emplace_back(-p.x(), p.y(), p.z());
  EXPECT_TRUE(fitSimilarity(ref, mirror).mirrored);
  EXPECT_THROW((void)fitSimilarity(ref, std::vector<Eigen::Vector3d>(ref.begin(), ref.end() - 1)),
               InvalidInput);
  EXPECT_THROW((void)fitSimilarity(std::vector<Eigen::Vector3d>(50, Eigen::Vector3d::Zero()), fol),
               InvalidInput);
}

TEST(Similarity, NinetyFifthPercentileWithNoise) {
  // 50 points of a space curve (Lissajous) 5 cm across in each axis, the follower measured with 0.1 mm noise
  // per axis; random similarities (scale 0.7–1.3, any rotation, translation ±5 cm); 100 runs.
  std::mt19937_64 rng(test::kSeed + 11);
  std::normal_distribution<double> g(0.0, 0.1e-3);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::vector<double> rot, trans, scale;
  for (int run = 0; run < 100; ++run) {
    const double s = 1.0 + 0.3 * uni(rng);
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(std::numbers::pi * uni(rng), Eigen::Vector3d(uni(rng), uni(rng), uni(rng)).normalized())
            .toRotationMatrix();
    const Eigen::Vector3d t(0.05 * uni(rng), 0.05 * uni(rng), 0.05 * uni(rng));
    std::vector<Eigen::Vector3d> ref, fol;
    for (int i = 0; i < 50; ++i) {
      const double a = 2.0 * std::numbers::pi * i / 50.0;
      const Eigen::Vector3d p(0.025 * std::cos(a), 0.025 * std::sin(2.0 * a), 0.025 * std::sin(3.0 * a));
      ref.push_back(p);
      fol.push_back(s * R * p + t + Eigen::Vector3d(g(rng), g(rng), g(rng)));
    }
    const SimilarityFit f = fitSimilarity(ref, fol);
    rot.push_back(Eigen::AngleAxisd(Eigen::Matrix3d(f.R.transpose() * R)).angle() * 180.0 / std::numbers::pi);
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& p : ref) c += p / 50.0;
    trans.push_back((f.scale * f.R * c + f.t - (s * R * c + t)).norm());  // at the reference's centroid
    scale.push_back(std::abs(f.scale / s - 1.0));
  }
  const auto p95 = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[94];
  };
  EXPECT_LE(p95(rot), 0.1);       // [deg]
  EXPECT_LE(p95(trans), 0.2e-3);  // [m]
  EXPECT_LE(p95(scale), 0.005);
  std::printf("similarity, 100 runs: 95th percentile rotation %.4f deg, translation %.4f mm, scale %.3f %%\n",
              p95(rot), p95(trans) * 1e3, p95(scale) * 100.0);
}

TEST(Similarity, ThroughTheWholePipeline) {
  // The generator's right arm follows the left's last arc by 0.8·R(0.5 rad); 0.1 mm noise, 100 Hz,
  // 100 seeds: the extracted map, from both smoothed paths resampled to 50 points.
  const task::Task task = demoTask();
  const TaskAutomaton fsm(task);
  std::vector<double> rot, scale;
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    const SyntheticOptions o = followOptions(100.0, 0.1e-3, seed);
    const SyntheticDemonstration d = makeSyntheticDemonstration(o);
    const SegmentationResult r = fsm.run(d.demo);
    ASSERT_TRUE(r.report.ok()) << r.report.reason;
    const ExtractionResult x = extractPrimitives(d.demo, r, task);
    ASSERT_TRUE(x.report.ok()) << x.rejections.front();
    const Primitive& p = x.primitives.back();
    ASSERT_EQ(p.tasklet, "right_loop");
    const double s = std::cbrt(p.map.A.determinant());
    scale.push_back(std::abs(s / o.follow_scale - 1.0));
    rot.push_back(Eigen::AngleAxisd(Eigen::Matrix3d(p.map.A / s * o.follow_rotation.transpose())).angle() *
                  180.0 / std::numbers::pi);
  }
  std::sort(rot.begin(), rot.end());
  std::sort(scale.begin(), scale.end());
  EXPECT_LE(rot[94], 0.5);  // a planar 3/4 arc of 12 mm radius: less lever than 5 cm
  EXPECT_LE(scale[94], 0.005);
  std::printf("pipeline, 100 seeds: 95th percentile rotation %.4f deg, scale %.3f %%\n", rot[94],
              scale[94] * 100.0);
}

}  // namespace
}  // namespace fulcrum::skill
