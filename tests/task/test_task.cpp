// The task algebra's eight minimal contradictions, each reported with exactly the relations (or the
// names) involved; eq. (1) validation; the knot-tying task.
#include <algorithm>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "fulcrum/task/planner.hpp"
#include "fulcrum/task/task_file.hpp"
#include "task_test_util.hpp"

namespace fulcrum::task {
namespace {

using test::tasklet;

std::set<std::string> conflictOf(const Task& t) {
  const PlanResult r = plan(t);
  EXPECT_FALSE(r.consistent);
  return {r.conflict.described.begin(), r.conflict.described.end()};
}

Task chain(int n) {
  Task t;
  for (int i = 0; i < n; ++i) t.tasklets.push_back(tasklet(std::string(1, char('a' + i)), "tr" + std::to_string(i), 1, 2));
  return t;
}

TEST(Validation, RelationsNamingMissingTaskletsAreReportedNotIndexed) {
  Task t = chain(2);
  t.relate("a", RelationType::kPrecedes, "b");
  t.relations.push_back({RelationType::kPrecedes, 0, 7, false});   // built field by field
  t.relations.push_back({RelationType::kExcludes, -1, 1, false});
  const std::vector<Violation> v = t.validate();
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[0].what, "relation 1 names tasklet 7 of 2");
  EXPECT_EQ(v[1].what, "relation 2 names tasklet -1 of 2");
}

TEST(Contradictions, PrecedenceCycle) {
  Task t = chain(4);
  t.relate("a", RelationType::kPrecedes, "b");
  t.relate("b", RelationType::kPrecedes, "c");
  t.relate("c", RelationType::kPrecedes, "a");
  t.relate("a", RelationType::kPrecedes, "d");  // not part of the conflict
  EXPECT_EQ(conflictOf(t), (std::set<std::string>{"a < b", "b < c", "c < a"}));
}

TEST(Contradictions, SynchronisationWithIncompatibleDurations) {
  Task t;
  t.tasklets = {tasklet("a", "l", 1, 2), tasklet("b", "r", 3, 4)};
  t.relate("a", RelationType::kSynchronous, "b");
  const PlanResult r = plan(t);
  ASSERT_FALSE(r.consistent);
  EXPECT_EQ(std::set<std::string>(r.conflict.described.begin(), r.conflict.described.end()),
            (std::set<std::string>{"a = b"}));
  EXPECT_EQ(std::set<std::string>(r.conflict.bounds.begin(), r.conflict.bounds.end()),
            (std::set<std::string>{"a", "b"}))
      << "both tasklets' duration bounds take part";
}

TEST(Contradictions, SynchronousAndExclusiveOnOnePair) {
  Task t;
  t.tasklets = {tasklet("a", "l", 1, 2), tasklet("b", "r", 1, 2), tasklet("c", "x", 1, 1)};
  t.relate("a", RelationType::kSynchronous, "b");
  t.relate("a", RelationType::kExcludes, "b");
  t.relate("c", RelationType::kExcludes, "a");
  EXPECT_EQ(conflictOf(t), (std::set<std::string>{"a = b", "a != b"}));
}

TEST(Contradictions, PrecedenceBothWaysThroughAChain) {
  Task t = chain(4);
  t.relate("a", RelationType::kPrecedes, "b");
  t.relate("b", RelationType::kPrecedes, "c");
  t.relate("c", RelationType::kPrecedes, "d");
  t.relate("d", RelationType::kPrecedes, "b");
  EXPECT_EQ(conflictOf(t), (std::set<std::string>{"b < c", "c < d", "d < b"}));
}

TEST(Contradictions, SyncReferencingASync) {
  Task t;
  t.tasklets = {tasklet("lead", "l", 1, 2, TaskletKind::kPlanar), tasklet("s1", "r", 1, 2, TaskletKind::kSynchronized),
                tasklet("s2", "x", 1, 2, TaskletKind::kSynchronized)};
  t.tasklets[1].reference = "lead";
  t.tasklets[2].reference = "s1";
  const std::vector<Violation> v = t.validate();
  ASSERT_EQ(v.size(), 1U);
  EXPECT_EQ(v[0].names, (std::vector<std::string>{"s2", "s1"}));
}

// Without `=`, exclusions can never contradict `<` and duration bounds (running the tasklets one after
// another in a topological order satisfies every exclusion), so every exclusion conflict closes its
// cycle through synchronisations: here c and d both start and end with a, and c ≠ d then has no
// orientation without a negative cycle.
TEST(Contradictions, ExclusionsThatForceACycle) {
  Task t;
  t.tasklets = {tasklet("a", "l", 1, 2), tasklet("c", "r", 1, 2), tasklet("d", "x", 1, 2), tasklet("e", "y", 1, 1)};
  t.relate("a", RelationType::kSynchronous, "c");
  t.relate("a", RelationType::kSynchronous, "d");
  t.relate("c", RelationType::kExcludes, "d");
  t.relate("e", RelationType::kExcludes, "a");   // satisfiable: not in the conflict
  t.relate("e", RelationType::kPrecedes, "d");   // not in the conflict either
  EXPECT_EQ(conflictOf(t), (std::set<std::string>{"a = c", "a = d", "c != d"}));
}

TEST(Contradictions, PreconditionNoTaskletProvides) {
  Task t;
  t.pre = {{"needle.state", std::string("pierced")}};
  t.post = {{"knot.state", std::string("tied")}};
  t.tasklets = {tasklet("pull", "l", 1, 2), tasklet("tie", "r", 1, 2)};
  t.tasklets[0].pre = {{"needle.state", std::string("pierced")}};
  t.tasklets[0].post = {{"needle.state", std::string("pulled")}};
  t.tasklets[1].pre = {{"thread.loop", std::string("around_right")}};  // nobody makes the loop
  t.tasklets[1].post = {{"knot.state", std::string("tied")}};
  t.relate("pull", RelationType::kPrecedes, "tie");
  const std::vector<Violation> v = t.validate();
  ASSERT_EQ(v.size(), 1U) << v[0].what;
  EXPECT_EQ(v[0].names, (std::vector<std::string>{"tie", "thread.loop = around_right"}));
}

TEST(Contradictions, PostconditionNeverReached) {
  Task t;
  t.pre = {{"needle.state", std::string("pierced")}};
  t.post = {{"knot.state", std::string("tied")}};
  t.tasklets = {tasklet("pull", "l", 1, 2)};
  t.tasklets[0].pre = {{"needle.state", std::string("pierced")}};
  t.tasklets[0].post = {{"needle.state", std::string("pulled")}};
  const std::vector<Violation> v = t.validate();
  ASSERT_GE(v.size(), 1U);
  EXPECT_EQ(v[0].names, (std::vector<std::string>{"knot.state = tied"}));
}

TEST(Task, SameTrackTaskletsExcludeEachOtherImplicitly) {
  Task t;
  t.tasklets = {tasklet("a", "left", 1, 1), tasklet("b", "left", 2, 2), tasklet("c", "right", 1, 1)};
  const PlanResult r = plan(t);
  ASSERT_TRUE(r.consistent);
  const Slot& a = r.slots[0];
  const Slot& b = r.slots[1];
  EXPECT_TRUE(a.end <= b.start + 1e-12 || b.end <= a.start + 1e-12) << "no overlap on one track";
  EXPECT_NEAR(r.makespan, 3.0, 1e-12);
}

TEST(Task, RelationOnItselfIsReported) {
  Task t;
  t.tasklets = {tasklet("a", "l", 1, 1)};
  t.relations.push_back({RelationType::kPrecedes, 0, 0, false});
  EXPECT_EQ(t.validate().size(), 1U);
  EXPECT_THROW(t.relate("a", RelationType::kPrecedes, "zz"), InvalidInput);
}

TEST(KnotTying, ConsistentWithSynchronisedPairsAndNoOverlaps) {
  const Task t = loadTask(FULCRUM_SOURCE_DIR "/examples/knot_tying/knot_tying.task.json");
  EXPECT_TRUE(t.validate().empty()) << t.validate()[0].what;
  const PlanResult best = plan(t);
  const PlanResult first = planFirstFeasible(t);
  ASSERT_TRUE(best.consistent);
  ASSERT_TRUE(first.consistent);
  for (const Relation& r : t.allRelations()) {
    const Slot& a = best.slots[static_cast<std::size_t>(r.a)];
    const Slot& b = best.slots[static_cast<std::size_t>(r.b)];
    if (r.type == RelationType::kSynchronous) {
      EXPECT_NEAR(a.start, b.start, 1e-12) << t.describe(r);
      EXPECT_NEAR(a.end, b.end, 1e-12) << t.describe(r);
    } else if (r.type == RelationType::kExcludes) {
      EXPECT_TRUE(a.end <= b.start + 1e-9 || b.end <= a.start + 1e-9) << t.describe(r);
    } else {
      EXPECT_LE(a.end, b.start + 1e-9) << t.describe(r);
    }
  }
  EXPECT_LE(best.makespan, first.makespan + 1e-12);
  std::printf("[ knot ] minimum makespan %.3f s (first feasible %.3f s), %lld / %lld nodes\n", best.makespan,
              first.makespan, best.nodes, first.nodes);
  const ExecutionOrder eo = executionOrder(t, best);
  EXPECT_EQ(eo.tracks.size(), 3U);
  EXPECT_GE(eo.sync_points.size(), 3U);
}

}  // namespace
}  // namespace fulcrum::task
