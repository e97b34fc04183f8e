/// @file
/// Instantiation of a knowledge base in a new environment ([Paper] §3.1.1): the primitives follow
/// their anchor object to its new pose, 2D primitives are re-targeted around the environment's
/// obstacles by the flow field, each tasklet gets a duration (its demonstrated one, at least its
/// executor's time-optimal one, within the task's bounds), the task algebra schedules them, and each
/// arm's trajectory is sampled at the knowledge base's rate, with the joins between consecutive
/// tasklets blended. An optional feasibility check (e.g. `skill/trocar_feasibility.hpp`) is run on
/// every sample; the first infeasible time and arm are reported. Setup-time code.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <functional>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/io/json.hpp"
#include "fulcrum/skill/flow_field.hpp"
#include "fulcrum/skill/knowledge_base.hpp"
#include "fulcrum/task/planner.hpp"
#include "fulcrum/trajectory/force_restricted_motion.hpp"
#include "fulcrum/trajectory/sequence.hpp"

namespace fulcrum::skill {

/// A per-sample feasibility check: the status of reaching `T_world_tip` with jaw `jaw` [rad] on arm
/// `track` (`Status::kOk`: feasible). It may keep state (e.g. the previous joints as the seed): it is
/// called in time order per arm.
using FeasibilityCheck =
    std::function<Status(const std::string& track, const Eigen::Isometry3d& T_world_tip, double jaw)>;

/// Settings of the instantiation.
struct InstantiationOptions {
  bool flow_field = true;        ///< re-target 2D primitives around obstacles (false: rigid map only)
  FlowFieldOptions flow;         ///< the flow field's settings
  FeasibilityCheck feasibility;  ///< optional per-sample check
  double jaw_open = 0.8;         ///< jaw angle while the gripper is open [rad]
  double jaw_closed = 0.1;       ///< … closed [rad]
  /// The most samples per arm `instantiate` produces; a longer schedule (makespan × rate) is
  /// refused before anything is allocated (10⁷: 2.8 h at 1 kHz).
  std::size_t max_samples = 10'000'000;
};

/// One arm's sampled trajectory.
struct ArmTrajectory {
  std::string track;                    ///< the arm
  std::vector<Eigen::Isometry3d> pose;  ///< tip pose per sample (world)
  std::vector<double> jaw;              ///< jaw angle per sample [rad]
  std::vector<int> tasklet;             ///< the running tasklet's index per sample (−1: waiting)
};

/// An instantiated task.
struct Instantiation {
  task::Task task;                         ///< the task with the durations used (min = max = the tasklet's)
  task::PlanResult schedule;               ///< the minimum-makespan schedule
  double rate = 1000.0;                    ///< [Hz]
  std::vector<double> time;                ///< sample times [s]
  std::vector<ArmTrajectory> arms;         ///< per track, in the task's track order
  double max_join_gap = 0.0;               ///< the largest position gap blended out at a join [m]
  std::vector<std::string> notes;          ///< re-targetings around obstacles, force thresholds
  std::vector<double> force_thresholds;    ///< per tasklet: the force watch's threshold [N] (0: none)
  bool feasible = true;                    ///< every sample passed the feasibility check (true without one)
  double first_infeasible_time = 0.0;      ///< when not: the first failing sample's time [s]
  std::string infeasible_arm;              ///< … its arm
  Status infeasible_status = Status::kOk;  ///< … and the check's status
};

namespace detail {

inline double smootherstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * x * (x * (6.0 * x - 15.0) + 10.0);
}

/// The 2D primitive's waypoints re-targeted around the obstacles cut by its plane (or unchanged).
inline std::vector<Eigen::Vector3d> aroundObstacles(const Primitive& p, const Environment& env,
                                                    const FlowFieldOptions& flow, std::string& note) {
  const Eigen::Vector3d o = p.plane.origin, x = p.plane.x, y = p.plane.y, n = p.plane.normal();
  std::vector<CircleObstacle> circles;
  for (const Environment::Sphere& s : env.obstacles) {
    const double d = n.dot(s.centre - o);
    if (std::abs(d) >= s.radius) continue;
    circles.push_back(
        {Eigen::Vector2d(x.dot(s.centre - o), y.dot(s.centre - o)), std::sqrt(s.radius * s.radius - d * d)});
  }
  if (circles.empty()) return p.waypoints;
  std::vector<Eigen::Vector2d> demo;
  for (const Eigen::Vector3d& w : p.waypoints) demo.emplace_back(x.dot(w - o), y.dot(w - o));
  const PlanarPath rigid = retargetSimilarity(demo, demo.front(), demo.back(), circles);
  if (rigid.clearance >= flow.margin) return p.waypoints;
  const PlanarPath adapted = retargetFlowField(demo, demo.front(), demo.back(), circles, flow);
  char b[200];
  std::snprintf(b, sizeof b,
                "tasklet '%s': re-targeted around %zu obstacle(s) by the flow field: clearance %.2f mm "
                "(rigid map: %.2f mm)",
                p.tasklet.c_str(), circles.size(), adapted.clearance * 1e3, rigid.clearance * 1e3);
  note = b;
  std::vector<Eigen::Vector3d> out;
  for (const Eigen::Vector2d& q : adapted.points) out.push_back(o + q.x() * x + q.y() * y);
  out.front() = p.waypoints.front();
  out.back() = p.waypoints.back();
  return out;
}

}  // namespace detail

/// Instantiates a knowledge base in an environment.
/// @param kb the knowledge base (e.g. from `loadKnowledgeBase`)
/// @param env the new environment (must contain the anchor)
/// @param options flow field, feasibility check, jaw angles
/// @throws InvalidInput for a missing anchor or primitive, a tasklet whose executor needs longer than
///         the task allows, an inconsistent schedule, a schedule longer than `options.max_samples`
///         samples, or primitives the executors refuse
[[nodiscard]] inline Instantiation instantiate(const KnowledgeBase& kb, const Environment& env,
                                               const InstantiationOptions& options = {}) {
  const auto a = env.objects.find(kb.anchor);
  if (a == env.objects.end())
    throw InvalidInput("anchor '" + kb.anchor + "'", "is not an object of the environment");
  const Eigen::Isometry3d T = a->second;
  const task::Task& task = kb.task;
  const std::size_t n = task.tasklets.size();
  const auto& lim = kb.general.limits;
  Instantiation res;
  res.rate = kb.general.rate;
  res.force_thresholds.assign(n, 0.0);
  // World primitives, by tasklet index.
  std::vector<Primitive> world(n);
  std::vector<bool> have(n, false);
  for (const Primitive& p : kb.primitives) {
    const int i = task.find(p.tasklet);
    if (i < 0) throw InvalidInput("primitive '" + p.tasklet + "'", "is no tasklet of the task");
    world[static_cast<std::size_t>(i)] = p.transformed(T);
    have[static_cast<std::size_t>(i)] = true;
  }
  for (std::size_t i = 0; i < n; ++i)
    if (!have[i])
      throw InvalidInput("tasklet '" + task.tasklets[i].name + "'", "has no primitive in the knowledge base");
  // Executors at their natural durations.
  using Motion = trajectory::AnyPrimitive<double>;
  std::vector<std::optional<Motion>> motion(n);
  const auto build = [&](std::size_t i, double duration) -> Motion {
    const Primitive& p = world[i];
    switch (p.kind) {
      case task::TaskletKind::kLinear:
      case task::TaskletKind::kForceRestricted: {
        const trajectory::LinearMotion<double> m(p.start, p.end, lim);
        return duration > m.duration() ? m.withDuration(duration) : m;
      }
      case task::TaskletKind::kPlanar: {
        typename trajectory::PlanarSplineMotion<double>::Options o;
        o.plane = &p.plane;
        const trajectory::PlanarSplineMotion<double> m(p.waypoints, Eigen::Quaterniond(p.start.linear()),
                                                       Eigen::Quaterniond(p.end.linear()), lim, o);
        return duration > m.duration() ? m.withDuration(duration) : m;
      }
      case task::TaskletKind::kSynchronized: {
        const int r = task.find(p.reference);
        if (r < 0 || !motion[static_cast<std::size_t>(r)])
          throw InvalidInput("tasklet '" + p.tasklet + "'",
                             "its reference '" + p.reference + "' has no executor");
        const Motion& leader = *motion[static_cast<std::size_t>(r)];
        if (const auto* l = std::get_if<trajectory::LinearMotion<double>>(&leader))
          return trajectory::SynchronizedMotion<trajectory::LinearMotion<double>>(
              duration > l->duration() ? l->withDuration(duration) : *l, p.map);
        if (const auto* l = std::get_if<trajectory::PlanarSplineMotion<double>>(&leader))
          return trajectory::SynchronizedMotion<trajectory::PlanarSplineMotion<double>>(
              duration > l->duration() ? l->withDuration(duration) : *l, p.map);
        throw InvalidInput("tasklet '" + p.tasklet + "'", "its reference must be a linear or 2D tasklet");
      }
    }
    throw InvalidInput("tasklet '" + p.tasklet + "'", "unknown kind");
  };
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t i = 0; i < n; ++i) {
      Primitive& p = world[i];
      if ((p.kind == task::TaskletKind::kSynchronized) != (pass == 1)) continue;
      if (p.kind == task::TaskletKind::kPlanar && options.flow_field) {
        std::string note;
        p.waypoints = detail::aroundObstacles(p, env, options.flow, note);
        if (!note.empty()) res.notes.push_back(note);
      }
      motion[i] = build(i, 0.0);
    }
  }
  // Durations: the demonstrated pace, at least the executor's, within the task's bounds.
  res.task = task;
  for (std::size_t i = 0; i < n; ++i) {
    task::Tasklet& t = res.task.tasklets[i];
    const double natural =
        std::max(world[i].duration, std::visit([](const auto& m) { return m.duration(); }, *motion[i])) +
        kb.general.hold;
    if (natural > t.max_duration * (1.0 + 1e-12)) {
      char b[160];
      std::snprintf(b, sizeof b, "needs %.3f s (demonstrated or time-optimal), more than its maximum %.3f s",
                    natural, t.max_duration);
      throw InvalidInput("tasklet '" + t.name + "'", b);
    }
    t.min_duration = std::max(t.min_duration, natural);
  }
  // '=' pairs share one duration: the longer.
  for (const task::Relation& r : res.task.relations) {
    if (r.type != task::RelationType::kSynchronous) continue;
    task::Tasklet& ta = res.task.tasklets[static_cast<std::size_t>(r.a)];
    task::Tasklet& tb = res.task.tasklets[static_cast<std::size_t>(r.b)];
    ta.min_duration = tb.min_duration = std::max(ta.min_duration, tb.min_duration);
  }
  for (task::Tasklet& t : res.task.tasklets) t.max_duration = t.min_duration;
  res.schedule = task::plan(res.task);
  if (!res.schedule.consistent) {
    std::string why = "no schedule with the executors' durations:";
    for (const std::string& c : res.schedule.conflict.described) why += " " + c;
    throw InvalidInput("task '" + task.name + "'", why);
  }
  // The executors stretched to their slots.
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t i = 0; i < n; ++i) {
      if ((world[i].kind == task::TaskletKind::kSynchronized) != (pass == 1)) continue;
      motion[i] = build(i, res.schedule.slots[i].end - res.schedule.slots[i].start - kb.general.hold);
      if (world[i].kind == task::TaskletKind::kForceRestricted) {
        res.force_thresholds[i] =
            std::max(kb.general.min_force_threshold, kb.general.force_factor * world[i].max_force.norm());
      }
    }
  }
  // Sampling, bounded before anything is allocated (a knowledge base's rate and durations come
  // from a file).
  const double samples = std::ceil(res.schedule.makespan * res.rate - 1e-9) + 1.0;
  if (!(res.rate > 0.0) || !(samples <= static_cast<double>(options.max_samples))) {
    char b[160];
    std::snprintf(b, sizeof b, "makespan %.6g s at %.6g Hz needs more than the %zu samples allowed (max_samples)",
                  res.schedule.makespan, res.rate, options.max_samples);
    throw InvalidInput("task '" + io::excerpt(task.name) + "'", b);
  }
  const double dt = 1.0 / res.rate;
  const auto count = static_cast<std::size_t>(samples);
  res.time.resize(count);
  for (std::size_t k = 0; k < count; ++k) res.time[k] = static_cast<double>(k) * dt;
  const task::ExecutionOrder eo = task::executionOrder(res.task, res.schedule);
  for (std::size_t tr = 0; tr < eo.tracks.size(); ++tr) {
    ArmTrajectory arm;
    arm.track = eo.tracks[tr];
    arm.pose.resize(count);
    arm.jaw.resize(count);
    arm.tasklet.assign(count, -1);
    std::vector<std::size_t> seq;
    for (const std::string& name : eo.sequences[tr]) seq.push_back(static_cast<std::size_t>(task.find(name)));
    const auto sampleOf = [&](std::size_t i, double t) {
      trajectory::MotionSample<double> s;
      const Status st =
          std::visit([&](const auto& m) { return m.sample(std::min(t, m.duration()), s); }, *motion[i]);
      if (st != Status::kOk)
        throw InvalidInput("tasklet '" + task.tasklets[i].name + "'", "its executor cannot sample");
      return s.pose;
    };
    const auto jawOf = [&](std::size_t i) {
      return world[i].gripper_closed ? options.jaw_closed : options.jaw_open;
    };
    Eigen::Isometry3d hold = sampleOf(seq.front(), 0.0);
    double hold_jaw = jawOf(seq.front());
    std::size_t next = 0;  // the next tasklet of the sequence
    Eigen::Vector3d gap = Eigen::Vector3d::Zero();
    Eigen::AngleAxisd turn(0.0, Eigen::Vector3d::UnitZ());
    double blend = 0.0;
    bool running = false;
    std::size_t cur = 0;
    for (std::size_t k = 0; k < count; ++k) {
      const double t = res.time[k];
      if (!running && next < seq.size() && t >= res.schedule.slots[seq[next]].start - 1e-12) {
        cur = seq[next++];
        running = true;
        const Eigen::Isometry3d start = sampleOf(cur, 0.0);
        gap = hold.translation() - start.translation();
        turn = Eigen::AngleAxisd(Eigen::Matrix3d(hold.linear() * start.linear().transpose()));
        res.max_join_gap = std::max(res.max_join_gap, gap.norm());
        const task::Slot& sl = res.schedule.slots[cur];
        blend = std::min(kb.general.blend, 0.5 * (sl.end - sl.start - kb.general.hold));
      }
      if (running) {
        const task::Slot& sl = res.schedule.slots[cur];
        const double local = std::clamp(t - sl.start, 0.0, sl.end - sl.start);
        Eigen::Isometry3d pose = sampleOf(cur, local);
        const double w = blend > 0.0 ? 1.0 - detail::smootherstep(local / blend) : 0.0;
        if (w > 0.0) {
          pose.translation() += w * gap;
          pose.linear() = Eigen::AngleAxisd(w * turn.angle(), turn.axis()).toRotationMatrix() * pose.linear();
        }
        arm.pose[k] = pose;
        arm.tasklet[k] = static_cast<int>(cur);
        // The jaw: the tasklet's state while moving, then towards the next tasklet's in the hold.
        const double in_hold = local - (sl.end - sl.start - kb.general.hold);
        const double after = next < seq.size() ? jawOf(seq[next]) : jawOf(cur);
        arm.jaw[k] = in_hold > 0.0 && kb.general.hold > 0.0
                         ? jawOf(cur) + (after - jawOf(cur)) * detail::smootherstep(in_hold / kb.general.hold)
                         : jawOf(cur);
        hold_jaw = arm.jaw[k];
        if (t >= sl.end - 1e-12) {
          running = false;
          hold = sampleOf(cur, sl.end - sl.start);
          arm.pose[k] = hold;
        }
      } else {
        arm.pose[k] = hold;
        arm.jaw[k] = hold_jaw;
      }
    }
    res.arms.push_back(std::move(arm));
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (res.force_thresholds[i] <= 0.0) continue;
    char b[160];
    std::snprintf(b, sizeof b, "tasklet '%s': force watch at %.2f N (demonstrated peak %.2f N)",
                  task.tasklets[i].name.c_str(), res.force_thresholds[i], world[i].max_force.norm());
    res.notes.push_back(b);
  }
  // Feasibility, sample by sample in time order, every arm; the first failure is reported.
  if (options.feasibility) {
    for (std::size_t k = 0; k < count && res.feasible; ++k) {
      for (const ArmTrajectory& arm : res.arms) {
        const Status s = options.feasibility(arm.track, arm.pose[k], arm.jaw[k]);
        if (s != Status::kOk) {
          res.feasible = false;
          res.first_infeasible_time = res.time[k];
          res.infeasible_arm = arm.track;
          res.infeasible_status = s;
          break;
        }
      }
    }
  }
  return res;
}

}  // namespace fulcrum::skill
