/// @file
/// The task-driven segmenter of [Paper] §3.1.1: a finite-state automaton generated from a task
/// definition (`task::Task`, e.g. read by `task::loadTask`) that consumes each arm's event stream,
/// recognises the arm's tasklets in their scheduled order — one tasklet per motion between two
/// dwells — checks each tasklet's gripper and force conditions, emits a segment at each state change,
/// checks the task's relations between arms on the segments' times, and accepts the demonstration or
/// rejects it naming the tasklet, the arm and the time. Setup-time code.
///
/// Conditions come from the tasklet's facts: `pre["<track>.gripper"]` = "open" or "closed" is the
/// gripper state during the motion, `post["<track>.gripper"]` the state when the next motion starts
/// (the gripper is toggled in the dwell that follows); a `force` tasklet on an arm that records
/// forces must show a force event during its motion.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/report.hpp"
#include "fulcrum/io/demonstration.hpp"
#include "fulcrum/skill/events.hpp"
#include "fulcrum/task/planner.hpp"
#include "fulcrum/task/task.hpp"

namespace fulcrum::skill {

/// Settings of the segmenter.
struct SegmenterOptions {
  EventOptions events;       ///< dwell, gripper and force thresholds
  double min_travel = 3e-3;  ///< a motion between dwells that never goes farther than this is no motion [m]
  /// The task's relations between tracks are checked on the segments' times with this slack [s]:
  /// a < b needs a's end ≤ b's start + slack, a = b starts within slack, a ≠ b no overlap beyond it.
  double relation_slack = 0.5;
};

/// One recognised tasklet: the motion between two dwells.
struct Segment {
  std::string tasklet;                                  ///< its name
  task::TaskletKind kind = task::TaskletKind::kLinear;  ///< its kind
  std::string track;                                    ///< the arm
  SampleRange range;            ///< from the last sample of the dwell before to the first of the dwell after
  double start_time = 0.0;      ///< [s]
  double end_time = 0.0;        ///< [s]
  bool gripper_closed = false;  ///< gripper state during the motion
};

/// The automaton's verdict.
struct SegmentationResult {
  core::Report report;                     ///< `kOk`: the demonstration is an instance of the task; else why not
  std::string failed_tasklet;              ///< the tasklet that failed (empty when none)
  std::string failed_track;                ///< its arm
  double failed_time = 0.0;                ///< where [s]
  std::vector<Segment> segments;           ///< the recognised tasklets, per arm in order, arms in task order
  std::vector<std::string> tracks;         ///< the task's tracks
  std::vector<std::vector<Event>> events;  ///< per task track: the events it consumed
};

/// The automaton of a task: per track, one state per tasklet in the order of the task's
/// minimum-makespan schedule.
class TaskAutomaton {
 public:
  /// A state: the tasklet the arm performs next and what it requires.
  struct State {
    std::string tasklet;                                  ///< name
    task::TaskletKind kind = task::TaskletKind::kLinear;  ///< kind
    std::optional<bool> closed_during;  ///< gripper closed (true) / open (false) during the motion
    std::optional<bool> closed_after;   ///< … when the next motion starts
  };

  /// Builds the automaton.
  /// @param task a valid, consistent task
  /// @throws InvalidInput for an invalid or inconsistent task, or a gripper fact that is neither
  ///         "open" nor "closed"
  explicit TaskAutomaton(const task::Task& task) {
    const std::vector<task::Violation> v = task.validate();
    if (!v.empty()) throw InvalidInput("task '" + task.name + "'", v.front().what);
    const task::PlanResult plan = task::plan(task);
    if (!plan.consistent) throw InvalidInput("task '" + task.name + "'", "its relations are inconsistent");
    const task::ExecutionOrder eo = task::executionOrder(task, plan);
    task_ = task;
    tracks_ = eo.tracks;
    for (std::size_t k = 0; k < eo.tracks.size(); ++k) {
      std::vector<State> states;
      for (const std::string& name : eo.sequences[k]) {
        const task::Tasklet& t = *std::find_if(task.tasklets.begin(), task.tasklets.end(),
                                               [&](const task::Tasklet& x) { return x.name == name; });
        State s;
        s.tasklet = t.name;
        s.kind = t.kind;
        s.closed_during = gripperFact(t.pre, t.track, t.name);
        s.closed_after = gripperFact(t.post, t.track, t.name);
        states.push_back(s);
      }
      states_.push_back(std::move(states));
    }
  }

  /// The tracks (arms), in the task's order.
  [[nodiscard]] const std::vector<std::string>& tracks() const noexcept { return tracks_; }
  /// The states of track k, in order.
  /// @param k track index
  [[nodiscard]] const std::vector<State>& states(std::size_t k) const { return states_.at(k); }

  /// Runs every track's automaton over its arm's recording.
  /// @param demo the demonstration (one arm per track, named as the track; other arms are ignored)
  /// @param options thresholds
  /// @return accepted with the segments, or rejected with the first failure (earliest in time)
  /// @throws InvalidInput as `detectEvents` for malformed tracks
  [[nodiscard]] SegmentationResult run(const io::Demonstration& demo,
                                       const SegmenterOptions& options = {}) const {
    SegmentationResult res;
    res.report = core::Report::success();
    res.failed_time = std::numeric_limits<double>::infinity();
    res.tracks = tracks_;
    for (std::size_t k = 0; k < tracks_.size(); ++k) {
      const io::ArmTrack* arm = demo.arm(tracks_[k]);
      if (arm == nullptr || arm->size() < 2) {
        fail(res, states_[k].empty() ? "" : states_[k].front().tasklet, tracks_[k], 0.0,
             "the demonstration has no recording of arm '" + tracks_[k] + "'");
        res.events.emplace_back();
        continue;
      }
      res.events.push_back(detectEvents(*arm, options.events));
      runTrack(k, *arm, res.events.back(), options, res);
    }
    if (res.report.ok()) checkRelations(res, options.relation_slack);
    if (!res.report.ok()) res.segments.clear();
    if (res.report.ok()) res.failed_time = 0.0;
    return res;
  }

 private:
  // The written relations between the recognised segments' times.
  void checkRelations(SegmentationResult& res, double slack) const {
    const auto seg = [&](int i) -> const Segment& {
      const std::string& name = task_.tasklets[static_cast<std::size_t>(i)].name;
      return *std::find_if(res.segments.begin(), res.segments.end(),
                           [&](const Segment& s) { return s.tasklet == name; });
    };
    for (const task::Relation& r : task_.relations) {
      const Segment& a = seg(r.a);
      const Segment& b = seg(r.b);
      bool holds = true;
      switch (r.type) {
        case task::RelationType::kPrecedes:
          holds = a.end_time <= b.start_time + slack;
          break;
        case task::RelationType::kSynchronous:
          holds = std::abs(a.start_time - b.start_time) <= slack;
          break;
        case task::RelationType::kExcludes:
          holds = std::min(a.end_time, b.end_time) - std::max(a.start_time, b.start_time) <= slack;
          break;
      }
      if (!holds) {
        char b2[200];
        std::snprintf(b2, sizeof b2, "relation '%s' does not hold: '%s' runs %.3f–%.3f s, '%s' %.3f–%.3f s",
                      task_.describe(r).c_str(), a.tasklet.c_str(), a.start_time, a.end_time,
                      b.tasklet.c_str(), b.start_time, b.end_time);
        fail(res, b.tasklet, b.track, b.start_time, b2);
      }
    }
  }

  static std::optional<bool> gripperFact(const task::Facts& facts, const std::string& track,
                                         const std::string& name) {
    const auto it = facts.find(track + ".gripper");
    if (it == facts.end()) return std::nullopt;
    const std::string* s = std::get_if<std::string>(&it->second);
    if (s != nullptr && *s == "closed") return true;
    if (s != nullptr && *s == "open") return false;
    throw InvalidInput("tasklet '" + name + "': " + track + ".gripper", "must be \"open\" or \"closed\"");
  }

  static void fail(SegmentationResult& res, const std::string& tasklet, const std::string& track, double t,
                   const std::string& why) {
    if (!res.report.ok() && res.failed_time <= t) return;  // keep the earliest failure
    res.failed_tasklet = tasklet;
    res.failed_track = track;
    res.failed_time = t;
    res.report = core::Report::failure(Status::kInvalidArgument, why);
  }

  static std::string at(double t) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3f s", t);
    return b;
  }

  // The automaton of one track: a dwell/motion mode, the gripper state from the gripper events, the
  // state index advancing at each motion's end.
  void runTrack(std::size_t k, const io::ArmTrack& arm, const std::vector<Event>& events,
                const SegmenterOptions& options, SegmentationResult& res) const {
    const std::vector<State>& states = states_[k];
    const std::string& track = tracks_[k];
    const std::size_t n = arm.size();
    bool closed = !arm.jaw.empty() && arm.jaw.front() < options.events.jaw_close;
    bool moving = true;
    std::size_t move_begin = 0, next = 0;
    bool move_closed = closed;
    std::optional<bool> pending_after;  // the previous tasklet's post-condition on the gripper
    std::string pending_tasklet;
    const auto startMove = [&](std::size_t sample) {
      moving = true;
      move_begin = sample;
      move_closed = closed;
    };
    const auto endMove = [&](std::size_t sample) {
      moving = false;
      double travel = 0.0;
      for (std::size_t i = move_begin; i <= sample; ++i)
        travel = std::max(travel, (arm.position[i] - arm.position[move_begin]).norm());
      if (travel < options.min_travel) return;  // jitter between two dwells: one long dwell
      const double t0 = arm.time[move_begin], t1 = arm.time[sample];
      if (pending_after && *pending_after != move_closed) {
        fail(res, pending_tasklet, track, t0,
             "tasklet '" + pending_tasklet + "' (arm " + track + ") must leave the gripper " +
                 (*pending_after ? "closed" : "open") + "; at " + at(t0) + " it is " +
                 (move_closed ? "closed" : "open"));
      }
      pending_after.reset();
      bool pressed = false;
      if (arm.hasForce()) {
        for (std::size_t i = move_begin; i <= sample; ++i)
          pressed = pressed || arm.force[i].norm() > options.events.force_on;
      }
      if (next >= states.size()) {
        fail(res, "", track, t0,
             "arm " + track + " moves again at " + at(t0) + " after its last tasklet '" +
                 (states.empty() ? std::string("(none)") : states.back().tasklet) + "'");
        return;
      }
      const State& s = states[next++];
      if (s.closed_during && *s.closed_during != move_closed) {
        fail(res, s.tasklet, track, t0,
             "tasklet '" + s.tasklet + "' (arm " + track + ") needs the gripper " +
                 (*s.closed_during ? "closed" : "open") + "; the motion at " + at(t0) + " has it " +
                 (move_closed ? "closed" : "open"));
      }
      if (s.kind == task::TaskletKind::kForceRestricted && arm.hasForce() && !pressed) {
        fail(res, s.tasklet, track, t0,
             "tasklet '" + s.tasklet + "' (arm " + track + ") is force-restricted; the motion " + at(t0) +
                 "–" + at(t1) + " shows no force event");
      }
      res.segments.push_back({s.tasklet, s.kind, track, {move_begin, sample + 1}, t0, t1, move_closed});
      pending_after = s.closed_after;
      pending_tasklet = s.tasklet;
    };
    for (const Event& e : events) {
      switch (e.kind) {
        case EventKind::kDwellStart:
          if (moving) endMove(e.sample);
          break;
        case EventKind::kDwellEnd:
          startMove(e.sample);
          break;
        case EventKind::kGripperClose:
          closed = true;
          break;
        case EventKind::kGripperOpen:
          closed = false;
          break;
        case EventKind::kForceOn:
        case EventKind::kForceOff:
          break;
      }
    }
    if (moving && move_begin + 1 < n) endMove(n - 1);
    if (pending_after && *pending_after != closed) {
      fail(res, pending_tasklet, track, arm.time[n - 1],
           "tasklet '" + pending_tasklet + "' (arm " + track + ") must leave the gripper " +
               (*pending_after ? "closed" : "open") + "; at the end of the recording it is " +
               (closed ? "closed" : "open"));
    }
    if (next < states.size()) {
      fail(res, states[next].tasklet, track, arm.time[n - 1],
           "tasklet '" + states[next].tasklet + "' (arm " + track + ") not found: the recording ends at " +
               at(arm.time[n - 1]) + " after " + std::to_string(next) + " of " +
               std::to_string(states.size()) + " motions");
    }
  }

  task::Task task_;
  std::vector<std::string> tracks_;
  std::vector<std::vector<State>> states_;
};

}  // namespace fulcrum::skill
