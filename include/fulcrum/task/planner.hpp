/// @file
/// Consistency, minimal conflict sets and schedules of a task: `<` and `=` as difference constraints,
/// `≠` as disjunctions resolved by branch and bound.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "fulcrum/task/task.hpp"
#include "fulcrum/task/temporal_network.hpp"

namespace fulcrum::task {

/// Start and end of one tasklet in a schedule.
struct Slot {
  double start = 0;           ///< [s] from the task start
  double end = 0;             ///< [s]
  double latest_start = 0;    ///< latest start that keeps the schedule's makespan [s]
  /// latest_start − start [s]: how long the tasklet may be delayed without delaying the task.
  [[nodiscard]] double slack() const noexcept { return latest_start - start; }
};

/// Why a task is inconsistent: a minimal set of relations (by index into `Task::allRelations()`)
/// and tasklets whose duration bounds take part. Dropping any one relation restores consistency.
struct Conflict {
  std::vector<int> relations;          ///< indices into `Task::allRelations()`
  std::vector<std::string> described;  ///< the same relations as text ("a < b")
  std::vector<std::string> bounds;     ///< tasklets whose duration bounds are involved
};

/// The outcome of planning.
struct PlanResult {
  bool consistent = false;      ///< false: see `conflict`
  std::vector<Slot> slots;      ///< per tasklet (same order as `Task::tasklets`)
  double makespan = 0;          ///< latest end [s]
  Conflict conflict;            ///< when inconsistent
  long long nodes = 0;          ///< branch-and-bound nodes visited
  /// The search stopped at a `PlanOptions` budget: a consistent result is the best schedule found
  /// (valid, not proven of minimum makespan); an inconsistent one means no schedule was found
  /// within the budget (the conflict, if any, may not be minimal).
  bool budget_exhausted = false;
};

/// Budgets of the branch and bound (its worst case is exponential in the exclusions).
struct PlanOptions {
  long long max_nodes = 2'000'000;  ///< nodes over all searches of one call
  double max_seconds = 2.0;         ///< wall time of one call [s]
};

namespace detail {

inline int startPoint(int i) { return 1 + 2 * i; }
inline int endPoint(int i) { return 2 + 2 * i; }
inline int durationLabel(int i) { return -1000 - i; }

/// The network of the task's `<`, `=` and duration bounds (not the exclusions).
inline TemporalNetwork baseNetwork(const Task& task, const std::vector<Relation>& rels, const std::vector<bool>& use) {
  const int n = static_cast<int>(task.tasklets.size());
  TemporalNetwork net(1 + 2 * n);
  for (int i = 0; i < n; ++i) {
    const Tasklet& t = task.tasklets[static_cast<std::size_t>(i)];
    net.add(startPoint(i), 0, 0.0);  // start after the origin: Z − S ≤ 0
    net.add(startPoint(i), endPoint(i), t.max_duration, durationLabel(i));
    net.add(endPoint(i), startPoint(i), -t.min_duration, durationLabel(i));
  }
  for (std::size_t k = 0; k < rels.size(); ++k) {
    if (!use[k]) continue;
    const Relation& r = rels[k];
    const int label = static_cast<int>(k);
    if (r.type == RelationType::kPrecedes) {
      net.add(startPoint(r.b), endPoint(r.a), 0.0, label);  // E_a − S_b ≤ 0
    } else if (r.type == RelationType::kSynchronous) {
      net.add(startPoint(r.a), startPoint(r.b), 0.0, label);
      net.add(startPoint(r.b), startPoint(r.a), 0.0, label);
      net.add(endPoint(r.a), endPoint(r.b), 0.0, label);
      net.add(endPoint(r.b), endPoint(r.a), 0.0, label);
    }
  }
  return net;
}

inline double earliestMakespan(const TemporalNetwork& net, int tasklets) {
  double m = 0;
  for (int i = 0; i < tasklets; ++i) m = std::max(m, -net.distance(endPoint(i), 0));
  return m;
}

/// The nodes and time left to one `plan` call, shared by all its searches.
class Budget {
 public:
  explicit Budget(const PlanOptions& o)
      : nodes_left_(o.max_nodes),
        deadline_(std::chrono::steady_clock::now() +
                  std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                      std::chrono::duration<double>(std::isfinite(o.max_seconds) ? std::max(o.max_seconds, 0.0) : 1e9))) {}
  /// Spends one node; false once the budget is gone.
  bool spend() {
    if (exhausted_) return false;
    if (--nodes_left_ < 0 || ((nodes_left_ & 1023) == 0 && std::chrono::steady_clock::now() > deadline_))
      exhausted_ = true;
    return !exhausted_;
  }
  [[nodiscard]] bool exhausted() const { return exhausted_; }

 private:
  long long nodes_left_;
  std::chrono::steady_clock::time_point deadline_;
  bool exhausted_ = false;
};

class Search {
 public:
  Search(const Task& task, const std::vector<Relation>& rels, const std::vector<bool>& use, bool first_feasible,
         Budget& budget)
      : rels_(rels), first_(first_feasible), n_(static_cast<int>(task.tasklets.size())), budget_(budget) {
    base_ = baseNetwork(task, rels, use);
    for (std::size_t k = 0; k < rels.size(); ++k) {
      if (use[k] && rels[k].type == RelationType::kExcludes) disjunctions_.push_back(static_cast<int>(k));
    }
    // Tracks whose tasklets never overlap (no `=` inside the track): their tasklets run one after
    // another, which bounds the makespan by the earliest start plus the sum of minimum durations.
    std::map<std::string, int> track_of;
    for (const Tasklet& t : task.tasklets) track_of.emplace(t.track, static_cast<int>(track_of.size()));
    std::vector<bool> serial(track_of.size(), true);
    for (std::size_t k = 0; k < rels.size(); ++k) {
      const Relation& r = rels[k];
      const Tasklet& a = task.tasklets[static_cast<std::size_t>(r.a)];
      if (use[k] && r.type == RelationType::kSynchronous && a.track == task.tasklets[static_cast<std::size_t>(r.b)].track)
        serial[static_cast<std::size_t>(track_of[a.track])] = false;
    }
    track_.reserve(task.tasklets.size());
    track_duration_.assign(track_of.size(), 0.0);
    for (const Tasklet& t : task.tasklets) {
      const int k = track_of[t.track];
      track_.push_back(serial[static_cast<std::size_t>(k)] ? k : -1);
      if (serial[static_cast<std::size_t>(k)]) track_duration_[static_cast<std::size_t>(k)] += t.min_duration;
    }
    earliest_.resize(track_duration_.size());
  }

  bool run() {
    if (!base_.solve()) return false;
    recurse(base_, 0);
    return found_;
  }

  const TemporalNetwork& best() const { return best_net_; }
  double bestMakespan() const { return best_makespan_; }
  long long nodes() const { return nodes_; }
  const TemporalNetwork& base() const { return base_; }

 private:
  // The makespan lower bound of a partial network: the earliest-time schedule's, and per serial
  // track its earliest start plus its tasklets' minimum durations.
  double lowerBound(const TemporalNetwork& net) {
    double lb = earliestMakespan(net, n_);
    std::fill(earliest_.begin(), earliest_.end(), std::numeric_limits<double>::infinity());
    for (int i = 0; i < n_; ++i) {
      const int k = track_[static_cast<std::size_t>(i)];
      if (k >= 0) earliest_[static_cast<std::size_t>(k)] = std::min(earliest_[static_cast<std::size_t>(k)], -net.distance(startPoint(i), 0));
    }
    for (std::size_t k = 0; k < earliest_.size(); ++k)
      if (std::isfinite(earliest_[k])) lb = std::max(lb, earliest_[k] + track_duration_[k]);
    return lb;
  }

  void recurse(const TemporalNetwork& net, std::size_t level) {
    ++nodes_;
    if (first_ && found_) return;
    if (!budget_.spend()) return;
    const double lb = lowerBound(net);
    if (found_ && lb >= best_makespan_ - 1e-12) return;  // bound
    if (level == disjunctions_.size()) {
      found_ = true;
      best_makespan_ = lb;
      best_net_ = net;
      return;
    }
    const Relation& r = rels_[static_cast<std::size_t>(disjunctions_[level])];
    const int label = disjunctions_[level];
    // Orientation "a before b": E_a − S_b ≤ 0; already implied if d(S_b, E_a) ≤ 0.
    const bool ab_implied = net.distance(startPoint(r.b), endPoint(r.a)) <= 0;
    const bool ba_implied = net.distance(startPoint(r.a), endPoint(r.b)) <= 0;
    if (ab_implied || ba_implied) {
      recurse(net, level + 1);
      return;
    }
    // Try first the orientation the current earliest times suggest.
    const bool a_first = -net.distance(startPoint(r.a), 0) <= -net.distance(startPoint(r.b), 0);
    for (int o = 0; o < 2; ++o) {
      const bool ab = (o == 0) == a_first;
      TemporalNetwork next = net;
      const bool ok = ab ? next.addIncremental(startPoint(r.b), endPoint(r.a), 0.0, label)
                         : next.addIncremental(startPoint(r.a), endPoint(r.b), 0.0, label);
      if (ok) recurse(next, level + 1);
      if ((first_ && found_) || budget_.exhausted()) return;
    }
  }

  const std::vector<Relation>& rels_;
  bool first_;
  int n_;
  Budget& budget_;
  std::vector<int> track_;             // per tasklet: its serial track, or -1
  std::vector<double> track_duration_;  // per serial track: sum of minimum durations
  std::vector<double> earliest_;        // scratch: per track, earliest start
  TemporalNetwork base_;
  TemporalNetwork best_net_;
  std::vector<int> disjunctions_;
  bool found_ = false;
  double best_makespan_ = std::numeric_limits<double>::infinity();
  long long nodes_ = 0;
};

inline void describeConflict(const Task& task, const std::vector<Relation>& rels, const std::vector<int>& labels,
                             Conflict& c) {
  for (int l : labels) {
    if (l >= 0) {
      c.relations.push_back(l);
    } else if (l <= -1000) {
      c.bounds.push_back(task.tasklets[static_cast<std::size_t>(-1000 - l)].name);
    }
  }
  std::sort(c.relations.begin(), c.relations.end());
  c.relations.erase(std::unique(c.relations.begin(), c.relations.end()), c.relations.end());
  for (int k : c.relations) c.described.push_back(task.describe(rels[static_cast<std::size_t>(k)]));
}

inline PlanResult planImpl(const Task& task, bool first_feasible, const PlanOptions& options) {
  PlanResult res;
  Budget budget(options);
  const std::vector<Relation> rels = task.allRelations();
  std::vector<bool> use(rels.size(), true);
  Search search(task, rels, use, first_feasible, budget);
  res.consistent = search.run();
  res.nodes = search.nodes();
  res.budget_exhausted = budget.exhausted();
  const int n = static_cast<int>(task.tasklets.size());
  if (res.consistent) {
    const TemporalNetwork& net = search.best();
    res.makespan = search.bestMakespan();
    // Latest starts that keep the makespan: add E_i − Z ≤ makespan and read d(Z, S_i).
    TemporalNetwork bounded = net;
    for (int i = 0; i < n; ++i) (void)bounded.addIncremental(0, endPoint(i), res.makespan + 1e-12);
    res.slots.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      Slot& s = res.slots[static_cast<std::size_t>(i)];
      s.start = 0.0 - net.distance(startPoint(i), 0);  // 0.0 − x: no negative zero
      s.end = 0.0 - net.distance(endPoint(i), 0);
      s.latest_start = bounded.distance(0, startPoint(i));
    }
    return res;
  }
  // Inconsistent. The `<`/`=`/bounds network alone: one negative cycle is a minimal conflict.
  if (!search.base().consistent()) {
    // The relations on the cycle, then deletion down to an irreducible set: an `=` contributes four
    // constraints, so a simple cycle can still hold a relation whose removal leaves another cycle.
    std::vector<int> labels = search.base().negativeCycleLabels();
    std::vector<bool> keep(rels.size(), false);
    for (int l : labels) {
      if (l >= 0) keep[static_cast<std::size_t>(l)] = true;
    }
    for (std::size_t k = 0; k < rels.size(); ++k) {
      if (!keep[k]) continue;
      keep[k] = false;
      TemporalNetwork test = baseNetwork(task, rels, keep);
      if (test.solve()) keep[k] = true;  // needed
    }
    TemporalNetwork minimal = baseNetwork(task, rels, keep);
    (void)minimal.solve();
    std::vector<int> final_labels = minimal.negativeCycleLabels();
    describeConflict(task, rels, final_labels, res.conflict);
    return res;
  }
  // Otherwise the exclusions cannot all hold: deletion-based minimisation of the relation set.
  if (budget.exhausted()) return res;  // no schedule found in the budget; no conflict proven
  for (std::size_t k = 0; k < rels.size(); ++k) {
    use[k] = false;
    Search s(task, rels, use, true, budget);
    if (s.run() || budget.exhausted()) use[k] = true;  // needed for the conflict (or unknown)
  }
  res.budget_exhausted = budget.exhausted();
  std::vector<int> labels;
  for (std::size_t k = 0; k < rels.size(); ++k) {
    if (use[k]) labels.push_back(static_cast<int>(k));
  }
  describeConflict(task, rels, labels, res.conflict);
  // Bounds involved: those on a negative cycle of some orientation are not tracked; report all
  // tasklets the remaining relations touch.
  for (int k : res.conflict.relations) {
    for (int t : {rels[static_cast<std::size_t>(k)].a, rels[static_cast<std::size_t>(k)].b}) {
      const std::string& nm = task.tasklets[static_cast<std::size_t>(t)].name;
      if (std::find(res.conflict.bounds.begin(), res.conflict.bounds.end(), nm) == res.conflict.bounds.end()) {
        res.conflict.bounds.push_back(nm);
      }
    }
  }
  return res;
}

}  // namespace detail

/// The schedule of **minimum makespan**: every `≠` (written, or implicit between tasklets on one
/// track) is oriented by branch and bound, with the earliest-time schedule of each partial network as
/// the lower bound (adding constraints never makes anything earlier), so the result is optimal. Each
/// tasklet starts at its earliest time in the optimal network; `Slot::latest_start` and `slack()` come
/// from the same network bounded by the optimal makespan. An inconsistent task yields a minimal
/// `Conflict`: the constraints of one negative cycle when `<`, `=` and the duration bounds already
/// contradict each other, otherwise an irreducible set of relations found by deletion.
/// Besides the earliest-time bound, a track whose tasklets cannot overlap is bounded by its earliest
/// start plus their minimum durations, so many exclusions on one track cost little. The search
/// stops at `options`' node and time budgets: then `budget_exhausted` is set and a consistent
/// result holds the best schedule found.
/// Setup-time code (allocates); tens of microseconds for the knot-tying task.
[[nodiscard]] inline PlanResult plan(const Task& task, const PlanOptions& options = {}) {
  return detail::planImpl(task, false, options);
}

/// The first consistent orientation found (no optimisation of the makespan): a quick feasibility
/// answer with a valid schedule.
[[nodiscard]] inline PlanResult planFirstFeasible(const Task& task, const PlanOptions& options = {}) {
  return detail::planImpl(task, true, options);
}

/// A point where tasklets on several tracks must start together (from `=` relations).
struct SyncPoint {
  double time = 0;                   ///< [s]
  std::vector<std::string> tasklets;  ///< the tasklets that start together
};

/// What a runtime (or a behaviour-tree executor) needs from a schedule.
struct ExecutionOrder {
  std::vector<std::string> tracks;                    ///< track names, in first-appearance order
  std::vector<std::vector<std::string>> sequences;    ///< per track: its tasklets by start time
  std::vector<SyncPoint> sync_points;                 ///< groups that must start together, by time
  /// Cross-track waits: "b waits for a" for every written a < b on different tracks.
  std::vector<std::pair<std::string, std::string>> waits;
};

/// Per-track sequences, synchronisation points and cross-track waits of a consistent schedule.
[[nodiscard]] inline ExecutionOrder executionOrder(const Task& task, const PlanResult& plan) {
  ExecutionOrder eo;
  if (!plan.consistent) return eo;
  for (const Tasklet& t : task.tasklets) {
    if (std::find(eo.tracks.begin(), eo.tracks.end(), t.track) == eo.tracks.end()) eo.tracks.push_back(t.track);
  }
  eo.sequences.resize(eo.tracks.size());
  std::vector<int> order(task.tasklets.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return plan.slots[static_cast<std::size_t>(a)].start < plan.slots[static_cast<std::size_t>(b)].start;
  });
  for (int i : order) {
    const Tasklet& t = task.tasklets[static_cast<std::size_t>(i)];
    const auto k = std::find(eo.tracks.begin(), eo.tracks.end(), t.track) - eo.tracks.begin();
    eo.sequences[static_cast<std::size_t>(k)].push_back(t.name);
  }
  for (const Relation& r : task.relations) {
    const Tasklet& a = task.tasklets[static_cast<std::size_t>(r.a)];
    const Tasklet& b = task.tasklets[static_cast<std::size_t>(r.b)];
    if (r.type == RelationType::kSynchronous) {
      const double t = plan.slots[static_cast<std::size_t>(r.a)].start;
      auto it = std::find_if(eo.sync_points.begin(), eo.sync_points.end(),
                             [&](const SyncPoint& s) { return std::abs(s.time - t) < 1e-9; });
      if (it == eo.sync_points.end()) {
        eo.sync_points.push_back({t, {}});
        it = eo.sync_points.end() - 1;
      }
      for (const std::string* nm : {&a.name, &b.name}) {
        if (std::find(it->tasklets.begin(), it->tasklets.end(), *nm) == it->tasklets.end()) it->tasklets.push_back(*nm);
      }
    } else if (r.type == RelationType::kPrecedes && a.track != b.track) {
      eo.waits.emplace_back(b.name, a.name);
    }
  }
  std::sort(eo.sync_points.begin(), eo.sync_points.end(),
            [](const SyncPoint& x, const SyncPoint& y) { return x.time < y.time; });
  return eo;
}

}  // namespace fulcrum::task
