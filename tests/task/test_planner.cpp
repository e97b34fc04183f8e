// Planner: soundness on random consistent problems, completeness against Boost Graph's Bellman–Ford
// on STN-only instances, the optimum against brute force over all orientations, incremental = batch.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "fulcrum/task/planner.hpp"
#include "task_test_util.hpp"
#include "test_support.hpp"

#ifdef FULCRUM_HAVE_BOOST_GRAPH
// GCC 12 reports false -Wmaybe-uninitialized inside Boost.Graph's edge iterators (in this TU only).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/bellman_ford_shortest_paths.hpp>
#endif

namespace fulcrum::task {
namespace {

// Every relation and bound holds in the schedule (to 1e-9 s).
void expectSatisfied(const Task& t, const PlanResult& r) {
  ASSERT_EQ(r.slots.size(), t.tasklets.size());
  for (std::size_t i = 0; i < t.tasklets.size(); ++i) {
    const Slot& s = r.slots[i];
    EXPECT_GE(s.start, -1e-9);
    EXPECT_GE(s.end - s.start, t.tasklets[i].min_duration - 1e-9);
    EXPECT_LE(s.end - s.start, t.tasklets[i].max_duration + 1e-9);
    EXPECT_LE(s.end, r.makespan + 1e-9);
    EXPECT_GE(s.slack(), -1e-9);
  }
  for (const Relation& rel : t.allRelations()) {
    const Slot& a = r.slots[static_cast<std::size_t>(rel.a)];
    const Slot& b = r.slots[static_cast<std::size_t>(rel.b)];
    if (rel.type == RelationType::kPrecedes) {
      EXPECT_LE(a.end, b.start + 1e-9) << t.describe(rel);
    } else if (rel.type == RelationType::kSynchronous) {
      EXPECT_NEAR(a.start, b.start, 1e-9) << t.describe(rel);
      EXPECT_NEAR(a.end, b.end, 1e-9) << t.describe(rel);
    } else {
      EXPECT_TRUE(a.end <= b.start + 1e-9 || b.end <= a.start + 1e-9) << t.describe(rel);
    }
  }
}

TEST(Planner, SoundOnRandomConsistentProblems) {
  std::mt19937_64 rng(fulcrum::test::kSeed + 800);
  std::size_t consistent = 0, attempts = 0;
  const std::size_t wanted = fulcrum::test::randomCount(1000);
  while (consistent < wanted && attempts < 20 * wanted) {
    ++attempts;
    const Task t = test::randomTask(rng, 6, 5, 1, 3);
    const PlanResult r = plan(t);
    if (!r.consistent) {
      EXPECT_FALSE(r.conflict.relations.empty() && r.conflict.bounds.empty());
      continue;
    }
    ++consistent;
    expectSatisfied(t, r);
  }
  std::printf("[ planner ] %zu consistent random problems checked (%zu drawn)\n", consistent, attempts);
  EXPECT_EQ(consistent, wanted);
}

// Dropping any one relation of a reported conflict makes the task consistent (minimality), and the
// conflict alone is inconsistent.
TEST(Planner, ConflictSetsAreMinimal) {
  std::mt19937_64 rng(fulcrum::test::kSeed + 801);
  std::size_t checked = 0;
  for (int k = 0; k < 400 && checked < 60; ++k) {
    Task t = test::randomTask(rng, 5, 6, 2, 2);
    const PlanResult r = plan(t);
    if (r.consistent) continue;
    ++checked;
    const std::vector<Relation> all = t.allRelations();
    Task only = t;
    only.relations.clear();
    for (int i : r.conflict.relations) only.relations.push_back(all[static_cast<std::size_t>(i)]);
    // Same-track implicit exclusions do not arise here (distinct tracks), so relations map 1:1.
    EXPECT_FALSE(plan(only).consistent);
    for (std::size_t drop = 0; drop < only.relations.size(); ++drop) {
      Task fewer = only;
      fewer.relations.erase(fewer.relations.begin() + static_cast<std::ptrdiff_t>(drop));
      EXPECT_TRUE(plan(fewer).consistent) << "conflict not minimal without " << only.describe(only.relations[drop]);
    }
  }
  EXPECT_GE(checked, 20U);
}

TEST(Planner, CompleteOnStnInstancesAgainstBoostBellmanFord) {
#ifdef FULCRUM_HAVE_BOOST_GRAPH
  using Graph = boost::adjacency_list<boost::vecS, boost::vecS, boost::directedS, boost::no_property,
                                      boost::property<boost::edge_weight_t, double>>;
  std::mt19937_64 rng(fulcrum::test::kSeed + 802);
  std::size_t agree = 0, n_consistent = 0;
  const std::size_t n = fulcrum::test::randomCount(1000);
  for (std::size_t k = 0; k < n; ++k) {
    // Include backward precedences so that a good share is inconsistent.
    Task t = test::randomTask(rng, 6, 0, 2, 0);
    std::uniform_int_distribution<int> pick(0, 5);
    for (int e = 0; e < 4; ++e) {
      const int a = pick(rng), b = pick(rng);
      if (a != b) t.relations.push_back({RelationType::kPrecedes, a, b, false});
    }
    const PlanResult r = plan(t);
    const std::vector<bool> use(t.relations.size(), true);
    const TemporalNetwork net = detail::baseNetwork(t, t.relations, use);
    // Oracle: Bellman–Ford from a virtual source connected to every point with weight 0.
    const int points = net.points();
    Graph g(static_cast<std::size_t>(points + 1));
    for (const auto& c : net.constraints()) boost::add_edge(static_cast<std::size_t>(c.from), static_cast<std::size_t>(c.to), c.weight, g);
    for (int p = 0; p < points; ++p) boost::add_edge(static_cast<std::size_t>(points), static_cast<std::size_t>(p), 0.0, g);
    std::vector<double> dist(static_cast<std::size_t>(points + 1), std::numeric_limits<double>::max());
    dist[static_cast<std::size_t>(points)] = 0;
    const bool oracle = boost::bellman_ford_shortest_paths(
        g, static_cast<int>(points + 1), boost::weight_map(boost::get(boost::edge_weight, g)).distance_map(dist.data()));
    agree += (oracle == r.consistent) ? 1 : 0;
    n_consistent += r.consistent ? 1 : 0;
  }
  std::printf("[ planner ] Boost Bellman-Ford agrees on %zu/%zu STN instances (%zu consistent)\n", agree, n, n_consistent);
  EXPECT_EQ(agree, n);
  EXPECT_GT(n_consistent, n / 10);
  EXPECT_LT(n_consistent, n - n / 10);
#else
  GTEST_SKIP() << "Boost Graph not found at configure time (Debian: apt-get install libboost-graph-dev)";
#endif
}

// The optimum equals the best of all 2^k orientations of the exclusions, each solved as an STN.
// The brute-force optimum over every orientation of the exclusions (written and implicit).
double bruteForceMakespan(const Task& t) {
  const std::vector<Relation> rels = t.allRelations();
  std::vector<int> ex;
  for (std::size_t i = 0; i < rels.size(); ++i)
    if (rels[i].type == RelationType::kExcludes) ex.push_back(static_cast<int>(i));
  double best = std::numeric_limits<double>::infinity();
  for (unsigned mask = 0; mask < (1U << ex.size()); ++mask) {
    std::vector<bool> use(rels.size(), true);
    TemporalNetwork net = detail::baseNetwork(t, rels, use);
    for (std::size_t j = 0; j < ex.size(); ++j) {
      const Relation& e = rels[static_cast<std::size_t>(ex[j])];
      if (mask & (1U << j)) {
        net.add(detail::startPoint(e.b), detail::endPoint(e.a), 0.0);
      } else {
        net.add(detail::startPoint(e.a), detail::endPoint(e.b), 0.0);
      }
    }
    if (net.solve()) best = std::min(best, detail::earliestMakespan(net, static_cast<int>(t.tasklets.size())));
  }
  return best;
}

TEST(Planner, OptimumEqualsBruteForceOverOrientations) {
  std::mt19937_64 rng(fulcrum::test::kSeed + 803);
  std::size_t compared = 0;
  for (int k = 0; k < 300; ++k) {
    const Task t = test::randomTask(rng, 6, 3, 1, 5);
    const PlanResult r = plan(t);
    const double best = bruteForceMakespan(t);
    ASSERT_EQ(r.consistent, std::isfinite(best));
    if (r.consistent) {
      EXPECT_NEAR(r.makespan, best, 1e-9);
      ++compared;
      const PlanResult first = planFirstFeasible(t);
      ASSERT_TRUE(first.consistent);
      EXPECT_GE(first.makespan, r.makespan - 1e-9);
      expectSatisfied(t, first);
    }
  }
  EXPECT_GE(compared, 100U);
}

TEST(Planner, SharedTrackBoundKeepsTheOptimum) {
  // Tasklets sharing tracks (implicit exclusions, where the per-track bound prunes), with written
  // relations including `=` inside a track (where it must not apply): optimum = brute force.
  std::mt19937_64 rng(fulcrum::test::kSeed + 811);
  std::uniform_int_distribution<int> track(0, 1), pick(0, 5), kind(0, 2);
  std::uniform_real_distribution<double> d(0.5, 3.0), w(0.0, 2.0);
  int compared = 0;
  for (int k = 0; k < 200; ++k) {
    Task t;
    for (int i = 0; i < 6; ++i) {
      const double a = d(rng);
      t.tasklets.push_back(test::tasklet("t" + std::to_string(i), "tr" + std::to_string(track(rng)), a, a + w(rng)));
    }
    for (int r = 0; r < 3; ++r) {
      int a = pick(rng), b = pick(rng);
      if (a == b) continue;
      const int kd = kind(rng);
      if (kd == 0 && a > b) std::swap(a, b);
      t.relations.push_back({kd == 0 ? RelationType::kPrecedes : kd == 1 ? RelationType::kSynchronous
                                                                         : RelationType::kExcludes,
                             a, b, false});
    }
    const double best = bruteForceMakespan(t);
    const PlanResult r = plan(t);
    ASSERT_EQ(r.consistent, std::isfinite(best)) << k;
    EXPECT_FALSE(r.budget_exhausted);
    if (r.consistent) {
      EXPECT_NEAR(r.makespan, best, 1e-9) << k;
      expectSatisfied(t, r);
      ++compared;
    }
  }
  EXPECT_GE(compared, 50);
}

TEST(Planner, ManyTaskletsOnOneTrackAreQuick) {
  // Finding 23.4: 12 tasklets on one track (66 implicit exclusions) ran past 120 s; with the
  // per-track bound the first schedule is optimal and proven so at once.
  Task t;
  for (int i = 0; i < 40; ++i) t.tasklets.push_back(test::tasklet("t" + std::to_string(i), "left", 1.0 + 0.01 * i, 5.0));
  const PlanResult r = plan(t);
  ASSERT_TRUE(r.consistent);
  EXPECT_FALSE(r.budget_exhausted);
  double sum = 0;
  for (const Tasklet& x : t.tasklets) sum += x.min_duration;
  EXPECT_NEAR(r.makespan, sum, 1e-9);
  EXPECT_LT(r.nodes, 10000) << "the bound prunes every other orientation";
  expectSatisfied(t, r);
}

TEST(Planner, BudgetStopsTheSearchWithTheBestScheduleFound) {
  // Written exclusions across tracks: the per-track bound does not apply, the search is exponential.
  Task t;
  for (int i = 0; i < 14; ++i)
    t.tasklets.push_back(test::tasklet("t" + std::to_string(i), "tr" + std::to_string(i), 1.0 + 0.1 * i, 5.0));
  for (int a = 0; a < 14; ++a)
    for (int b = a + 1; b < 14; ++b) t.relations.push_back({RelationType::kExcludes, a, b, false});
  PlanOptions o;
  o.max_nodes = 5000;
  const PlanResult r = plan(t, o);
  EXPECT_TRUE(r.budget_exhausted);
  ASSERT_TRUE(r.consistent) << "the first descent finds a schedule";
  EXPECT_LE(r.nodes, 5001);
  expectSatisfied(t, r);
  o.max_nodes = 1LL << 40;
  o.max_seconds = 0.05;
  const PlanResult timed = plan(t, o);
  EXPECT_TRUE(timed.budget_exhausted);
  EXPECT_TRUE(timed.consistent);
}

TEST(TemporalNetwork, IncrementalEqualsBatchAfterManyConstraints) {
  std::mt19937_64 rng(fulcrum::test::kSeed + 804);
  std::uniform_int_distribution<int> pick(0, 40);
  std::uniform_real_distribution<double> w(-1.0, 10.0);
  TemporalNetwork inc(41);
  (void)inc.solve();
  int added = 0;
  while (added < 100) {
    const int a = pick(rng), b = pick(rng);
    if (a == b) continue;
    if (inc.addIncremental(a, b, w(rng))) ++added;
  }
  TemporalNetwork batch(41);
  for (const auto& c : inc.constraints()) batch.add(c.from, c.to, c.weight);
  ASSERT_TRUE(batch.solve());
  double worst = 0;
  for (int i = 0; i < 41; ++i) {
    for (int j = 0; j < 41; ++j) {
      const double x = inc.distance(i, j), y = batch.distance(i, j);
      if (std::isinf(x) || std::isinf(y)) {
        EXPECT_EQ(x, y);
      } else {
        worst = std::max(worst, std::abs(x - y));
      }
    }
  }
  EXPECT_LE(worst, 1e-12);
}

TEST(TemporalNetwork, NegativeCycleIsReportedWithItsLabels) {
  TemporalNetwork n(3);
  n.add(0, 1, 2.0, 10);
  n.add(1, 2, 3.0, 11);
  n.add(2, 0, -6.0, 12);
  n.add(0, 2, 9.0, 13);
  EXPECT_FALSE(n.solve());
  std::vector<int> labels = n.negativeCycleLabels();
  std::sort(labels.begin(), labels.end());
  EXPECT_EQ(labels, (std::vector<int>{10, 11, 12}));
}

}  // namespace
}  // namespace fulcrum::task
