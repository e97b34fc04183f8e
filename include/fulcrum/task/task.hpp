/// @file
/// The task algebra of [Paper] §3.1 eq. (1)–(2): environments as typed facts, tasklets with pre- and
/// post-conditions, tasks Φ = {φ⁺, <, =, ≠}, and their validation (eq. 1 and the relations' rules).
#pragma once

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <variant>
#include <vector>

#include "fulcrum/core/invalid_input.hpp"

namespace fulcrum::task {

/// A property value Θ of an object in Γ: a flag, a number (distance [m], force [N], …) or a symbol.
using Value = std::variant<bool, double, std::string>;

/// Facts "object.property" → value; a condition holds in a state when every fact of it does.
using Facts = std::map<std::string, Value>;

/// Text of a value, for messages and files.
[[nodiscard]] inline std::string toString(const Value& v) {
  if (const bool* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  if (const double* d = std::get_if<double>(&v)) {
    std::string s = std::to_string(*d);
    s.erase(s.find_last_not_of('0') + 1);
    if (!s.empty() && s.back() == '.') s.pop_back();
    return s;
  }
  return std::get<std::string>(v);
}

/// Equality of values (numbers within 1e-9 relative).
[[nodiscard]] inline bool equal(const Value& a, const Value& b) {
  if (a.index() != b.index()) return false;
  if (const double* x = std::get_if<double>(&a)) {
    const double y = std::get<double>(b);
    return std::abs(*x - y) <= 1e-9 * (1.0 + std::abs(*x) + std::abs(y));
  }
  return a == b;
}

/// The four tasklet kinds of [Paper] §3.1 eq. (3)–(6), executed by the trajectory module's primitives.
enum class TaskletKind {
  kLinear,           ///< eq. (3): `trajectory::LinearMotion`
  kPlanar,           ///< eq. (4): `trajectory::PlanarSplineMotion` ("2D")
  kForceRestricted,  ///< eq. (5): `trajectory::ForceRestrictedMotion` ("F")
  kSynchronized,     ///< eq. (6): `trajectory::SynchronizedMotion` ("Sync"), follows `reference`
};

/// Name of a kind as used in task files ("linear", "2d", "force", "sync").
[[nodiscard]] inline const char* toString(TaskletKind k) noexcept {
  switch (k) {
    case TaskletKind::kLinear: return "linear";
    case TaskletKind::kPlanar: return "2d";
    case TaskletKind::kForceRestricted: return "force";
    case TaskletKind::kSynchronized: return "sync";
  }
  return "?";
}

/// A tasklet φ: a transition (Γa, Θa) → (Γb, Θb) carried out by one manipulator (its track).
struct Tasklet {
  std::string name;                          ///< unique within the task
  TaskletKind kind = TaskletKind::kLinear;   ///< how it moves
  std::string track;                         ///< the manipulator ("left", "right", "assist")
  double min_duration = 1.0;                 ///< [s], > 0
  double max_duration = 1.0;                 ///< [s], ≥ min_duration (may be +∞)
  Facts pre;                                 ///< pre-condition
  Facts post;                                ///< post-condition (facts it establishes)
  std::string reference;                     ///< for kSynchronized: the tasklet it follows (eq. 6)
};

/// The three relations of eq. (2).
enum class RelationType {
  kPrecedes,     ///< a < b: a completes before b starts
  kSynchronous,  ///< a = b: same start, same duration
  kExcludes,     ///< a ≠ b: never at the same time, order free
};

/// The operator's text ("<", "=", "!=").
[[nodiscard]] inline const char* toString(RelationType r) noexcept {
  switch (r) {
    case RelationType::kPrecedes: return "<";
    case RelationType::kSynchronous: return "=";
    case RelationType::kExcludes: return "!=";
  }
  return "?";
}

/// One relation between two tasklets (by index).
struct Relation {
  RelationType type = RelationType::kPrecedes;  ///< <, =, ≠
  int a = 0;                                    ///< first tasklet
  int b = 0;                                    ///< second tasklet
  bool implicit = false;                        ///< added by the task (same-track exclusion), not written
};

/// A problem found by `Task::validate`, naming what is involved.
struct Violation {
  std::string what;                 ///< the message
  std::vector<std::string> names;   ///< tasklets or facts involved
};

/// A task Φ = {φ⁺, <, =, ≠} with the environment it starts from and must reach (eq. 1–2).
class Task {
 public:
  std::string name;             ///< task name
  Facts pre;                    ///< (Γ0, Θ0)
  Facts post;                   ///< required facts of (Γn, Θn)
  std::vector<Tasklet> tasklets;   ///< φ⁺
  std::vector<Relation> relations; ///< as written

  /// Index of a tasklet by name, or −1.
  [[nodiscard]] int find(const std::string& n) const {
    for (std::size_t i = 0; i < tasklets.size(); ++i) {
      if (tasklets[i].name == n) return static_cast<int>(i);
    }
    return -1;
  }

  /// Adds a relation by tasklet names. @throws InvalidInput naming an unknown tasklet
  void relate(const std::string& a, RelationType type, const std::string& b) {
    const int ia = find(a), ib = find(b);
    if (ia < 0) throw InvalidInput("relation '" + a + " " + toString(type) + " " + b + "'", "unknown tasklet '" + a + "'");
    if (ib < 0) throw InvalidInput("relation '" + a + " " + toString(type) + " " + b + "'", "unknown tasklet '" + b + "'");
    relations.push_back({type, ia, ib, false});
  }

  /// The relations as written plus the implicit ones: tasklets on the same track exclude each other
  /// unless a written relation already orders or synchronises them.
  [[nodiscard]] std::vector<Relation> allRelations() const {
    std::vector<Relation> all = relations;
    for (std::size_t i = 0; i < tasklets.size(); ++i) {
      for (std::size_t j = i + 1; j < tasklets.size(); ++j) {
        if (tasklets[i].track != tasklets[j].track) continue;
        bool related = false;
        for (const Relation& r : relations) {
          related = related || (static_cast<std::size_t>(std::min(r.a, r.b)) == i &&
                                static_cast<std::size_t>(std::max(r.a, r.b)) == j);
        }
        if (!related) all.push_back({RelationType::kExcludes, static_cast<int>(i), static_cast<int>(j), true});
      }
    }
    return all;
  }

  /// Text of a relation ("grasp < pull", or "a != b (same track left)").
  [[nodiscard]] std::string describe(const Relation& r) const {
    std::string s = tasklets[static_cast<std::size_t>(r.a)].name + " " + toString(r.type) + " " +
                    tasklets[static_cast<std::size_t>(r.b)].name;
    if (r.implicit) s += " (same track " + tasklets[static_cast<std::size_t>(r.a)].track + ")";
    return s;
  }

  /// Everything wrong with the task definition, apart from temporal consistency (see `plan`): relations
  /// naming tasklets that do not exist (reported alone: nothing else is checked then),
  /// tasklet fields, relations on themselves, a synchronized tasklet whose reference is missing or
  /// itself synchronized (eq. 6), and eq. (1): some tasklet's pre-condition holds initially, some
  /// tasklet's post-condition holds at the end, and the transitions chain — tasklets are applied in
  /// precedence order (ties in written order), each pre-condition must hold when it starts, and the
  /// task's post-condition must hold at the end.
  [[nodiscard]] std::vector<Violation> validate() const {
    std::vector<Violation> v;
    // Relations built field by field (not by `relate` or a file) may name tasklets that do not exist:
    // nothing below may index them.
    const auto n = static_cast<int>(tasklets.size());
    for (std::size_t k = 0; k < relations.size(); ++k) {
      const Relation& r = relations[k];
      if (r.a < 0 || r.a >= n || r.b < 0 || r.b >= n)
        v.push_back({"relation " + std::to_string(k) + " names tasklet " + std::to_string(r.a < 0 || r.a >= n ? r.a : r.b) +
                         " of " + std::to_string(n),
                     {name}});
    }
    if (!v.empty()) return v;
    if (tasklets.empty()) v.push_back({"the task has no tasklet", {name}});
    for (const Tasklet& t : tasklets) {
      if (!(t.min_duration > 0) || !(t.max_duration >= t.min_duration) || std::isnan(t.max_duration)) {
        v.push_back({"tasklet '" + t.name + "': duration bounds must satisfy 0 < min <= max", {t.name}});
      }
      if (t.track.empty()) v.push_back({"tasklet '" + t.name + "' has no track", {t.name}});
      if (t.kind == TaskletKind::kSynchronized) {
        const int r = find(t.reference);
        if (r < 0) {
          v.push_back({"synchronized tasklet '" + t.name + "' references no tasklet ('" + t.reference + "')", {t.name}});
        } else if (tasklets[static_cast<std::size_t>(r)].kind == TaskletKind::kSynchronized) {
          v.push_back({"synchronized tasklet '" + t.name + "' references '" + t.reference +
                           "', itself synchronized (eq. 6 requires a non-synchronized reference)",
                       {t.name, t.reference}});
        }
      }
    }
    for (const Relation& r : relations) {
      if (r.a == r.b) v.push_back({"relation '" + describe(r) + "' relates a tasklet to itself (irreflexive)",
                                   {tasklets[static_cast<std::size_t>(r.a)].name}});
    }
    checkTransitions(v);
    return v;
  }

 private:
  static bool holds(const Facts& condition, const Facts& state, std::string* missing) {
    for (const auto& [k, val] : condition) {
      const auto it = state.find(k);
      if (it == state.end() || !equal(it->second, val)) {
        if (missing != nullptr) *missing = k + " = " + toString(val);
        return false;
      }
    }
    return true;
  }

  void checkTransitions(std::vector<Violation>& v) const {
    if (tasklets.empty()) return;
    bool some_pre = false, some_post = false;
    // Precedence order (Kahn; ties by written order). A `<` cycle is left to the planner's report.
    const std::size_t n = tasklets.size();
    std::vector<int> indegree(n, 0);
    for (const Relation& r : relations) {
      if (r.type == RelationType::kPrecedes && r.a != r.b) ++indegree[static_cast<std::size_t>(r.b)];
    }
    std::vector<bool> done(n, false);
    std::vector<int> order;
    for (std::size_t step = 0; step < n; ++step) {
      int next = -1;
      for (std::size_t i = 0; i < n && next < 0; ++i) {
        if (!done[i] && indegree[i] == 0) next = static_cast<int>(i);
      }
      if (next < 0) return;  // a precedence cycle: reported by the planner with its conflict set
      done[static_cast<std::size_t>(next)] = true;
      order.push_back(next);
      for (const Relation& r : relations) {
        if (r.type == RelationType::kPrecedes && r.a == next && r.a != r.b) --indegree[static_cast<std::size_t>(r.b)];
      }
    }
    Facts state = pre;
    for (int i : order) {
      const Tasklet& t = tasklets[static_cast<std::size_t>(i)];
      some_pre = some_pre || (!t.pre.empty() && holds(t.pre, pre, nullptr));
      std::string missing;
      if (!holds(t.pre, state, &missing)) {
        v.push_back({"pre-condition '" + missing + "' of tasklet '" + t.name +
                         "' is provided by no earlier tasklet nor by the task's pre-condition",
                     {t.name, missing}});
      }
      for (const auto& [k, val] : t.post) state[k] = val;
    }
    for (const Tasklet& t : tasklets) some_post = some_post || (!t.post.empty() && holds(t.post, state, nullptr));
    std::string missing;
    if (!holds(post, state, &missing)) {
      v.push_back({"post-condition '" + missing + "' of the task is never reached", {missing}});
    }
    if (!pre.empty() && !some_pre) {
      v.push_back({"eq. (1): the task's pre-condition is no tasklet's pre-condition", {name}});
    }
    if (!post.empty() && !some_post) {
      v.push_back({"eq. (1): the task's post-condition is no tasklet's post-condition", {name}});
    }
  }
};

}  // namespace fulcrum::task
