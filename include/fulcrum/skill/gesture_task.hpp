/// @file
/// A task learnt from gesture boundaries, for recordings that come without a task definition (real
/// JIGSAWS trials): the recording is cut at the boundaries (shared by all arms, e.g. from
/// `segmentWithScorer`), every arm's motion between two consecutive cuts becomes one linear tasklet
/// (from the pose at the first cut to the pose at the next, gripper state the segment's majority),
/// or, with `planar_ratio` > 0, a planar one where the path bends far from its chord (a loop),
/// consecutive tasklets of an arm are ordered (`<`) and the arms' tasklets of one gesture are
/// synchronous (`=`). The result feeds `extractPrimitives` and a knowledge base exactly as the
/// task automaton's does ([Paper] §3.1.1), so it is instantiated, re-targeted and checked through
/// the trocars by `instantiate`. Setup-time code.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/report.hpp"
#include "fulcrum/io/demonstration.hpp"
#include "fulcrum/skill/extraction.hpp"
#include "fulcrum/skill/gestures.hpp"
#include "fulcrum/skill/knowledge_base.hpp"
#include "fulcrum/skill/segmenter.hpp"
#include "fulcrum/task/task.hpp"

namespace fulcrum::skill {

/// Settings of `gestureTask`.
struct GestureTaskOptions {
  /// Each tasklet may take from `min_duration_factor` × its demonstrated duration …
  double min_duration_factor = 0.25;
  /// … to `max_duration_factor` × it plus `max_duration_slack` (the executors' time-optimal
  /// motions and the hold are usually longer than a quick real gesture).
  double max_duration_factor = 4.0;
  double max_duration_slack = 2.0;  ///< see `max_duration_factor` [s]
  double min_segment = 0.1;         ///< boundaries closer than this to the previous cut are ignored [s]
  /// A segment whose path is longer than this × its chord (and longer than `planar_min_path`) becomes
  /// a planar (`2d`) tasklet, its path kept as waypoints; ≤ 0 (the default): every segment is
  /// linear. On the 19 JIGSAWS knot-tying trials, 1.5 makes 5 plans fail in `PlanarSplineMotion`
  /// (waypoints repeated where the tool rests, a cusp), so it is off until that is handled.
  double planar_ratio = 0.0;
  double planar_min_path = 0.01;  ///< see `planar_ratio` [m]
};

/// A task and its segmentation made from gesture boundaries.
struct GestureTask {
  task::Task task;                  ///< tasklets `<arm>_<k>` (k = 1, 2, …), linear
  SegmentationResult segmentation;  ///< accepted, one segment per tasklet
};

/// The task of a recording cut at gesture boundaries.
/// @param demo the recording (all arms of equal sampling, with jaw angles)
/// @param boundaries the cuts (`sample` is used), e.g. `segmentWithScorer(demo, scorer)`
/// @param name the task's name
/// @param options durations and the shortest segment
/// @throws InvalidInput for no arm, arms of unequal length, fewer than 2 samples, bad options
[[nodiscard]] inline GestureTask gestureTask(const io::Demonstration& demo,
                                             const std::vector<GestureBoundary>& boundaries,
                                             const std::string& name = "gestures",
                                             const GestureTaskOptions& options = {}) {
  if (demo.arms.empty()) throw InvalidInput("gestureTask", "the recording has no arm");
  const std::size_t n = demo.arms.front().size();
  for (const io::ArmTrack& a : demo.arms) {
    if (a.size() != n || a.jaw.size() != n || a.position.size() != n || a.orientation.size() != n)
      throw InvalidInput("arm '" + a.name + "'",
                         "needs as many samples, positions, orientations and jaws as the others");
  }
  if (n < 2) throw InvalidInput("gestureTask", "needs at least 2 samples");
  if (!(options.min_duration_factor > 0.0) || !(options.max_duration_factor >= options.min_duration_factor) ||
      !std::isfinite(options.max_duration_factor) || !(options.max_duration_slack >= 0.0) ||
      !std::isfinite(options.max_duration_slack) || !(options.min_segment >= 0.0) ||
      !std::isfinite(options.min_segment))
    throw InvalidInput("GestureTaskOptions",
                       "needs 0 < min factor ≤ max factor, finite slack and segment ≥ 0");
  const std::vector<double>& time = demo.arms.front().time;
  // The cuts: the first sample, the boundaries in order, the last sample.
  std::vector<std::size_t> cuts{0};
  std::vector<std::size_t> b;
  for (const GestureBoundary& x : boundaries) b.push_back(x.sample);
  std::sort(b.begin(), b.end());
  for (const std::size_t s : b) {
    if (s >= n - 1) continue;
    if (time[s] - time[cuts.back()] >= options.min_segment && s > cuts.back()) cuts.push_back(s);
  }
  if (time[n - 1] - time[cuts.back()] < options.min_segment && cuts.size() > 1) cuts.pop_back();
  cuts.push_back(n - 1);
  GestureTask g;
  g.task.name = name;
  SegmentationResult& seg = g.segmentation;
  seg.report = core::Report::success();
  for (const io::ArmTrack& a : demo.arms) {
    seg.tracks.push_back(a.name);
    seg.events.emplace_back();
    std::vector<double> sorted = a.jaw;
    std::sort(sorted.begin(), sorted.end());
    const double mid = 0.5 * (sorted[sorted.size() / 20] + sorted[sorted.size() - 1 - sorted.size() / 20]);
    for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
      Segment s;
      s.tasklet = a.name + "_" + std::to_string(k + 1);
      double path = 0.0;
      for (std::size_t i = cuts[k]; i < cuts[k + 1]; ++i) path += (a.position[i + 1] - a.position[i]).norm();
      const double chord = (a.position[cuts[k + 1]] - a.position[cuts[k]]).norm();
      s.kind =
          options.planar_ratio > 0.0 && path > options.planar_min_path && path > options.planar_ratio * chord
              ? task::TaskletKind::kPlanar
              : task::TaskletKind::kLinear;
      s.track = a.name;
      s.range = {cuts[k], cuts[k + 1] + 1};
      s.start_time = time[cuts[k]];
      s.end_time = time[cuts[k + 1]];
      std::size_t closed = 0;
      for (std::size_t i = cuts[k]; i <= cuts[k + 1]; ++i) closed += a.jaw[i] < mid ? 1U : 0U;
      s.gripper_closed = 2 * closed > cuts[k + 1] - cuts[k] + 1;
      seg.segments.push_back(s);
      task::Tasklet t;
      t.name = s.tasklet;
      t.kind = s.kind;
      t.track = a.name;
      const double d = s.end_time - s.start_time;
      t.min_duration = std::max(1e-3, options.min_duration_factor * d);
      t.max_duration = options.max_duration_factor * d + options.max_duration_slack;
      g.task.tasklets.push_back(t);
    }
  }
  const std::size_t per_arm = cuts.size() - 1;
  for (const io::ArmTrack& a : demo.arms) {
    for (std::size_t k = 1; k < per_arm; ++k)
      g.task.relate(a.name + "_" + std::to_string(k), task::RelationType::kPrecedes,
                    a.name + "_" + std::to_string(k + 1));
  }
  for (std::size_t arm = 1; arm < demo.arms.size(); ++arm) {
    for (std::size_t k = 1; k <= per_arm; ++k)
      g.task.relate(demo.arms[0].name + "_" + std::to_string(k), task::RelationType::kSynchronous,
                    demo.arms[arm].name + "_" + std::to_string(k));
  }
  return g;
}

/// Learns a knowledge base from a recording cut at gesture boundaries (`gestureTask`, then
/// `extractPrimitives` and the parameters stored relative to `anchor`, as `learn` does). Planar
/// segments that the extraction rejects (no plane fits) are made linear and extracted again.
/// @param demo the recording
/// @param boundaries the cuts
/// @param environment the recording's environment (must contain `anchor`)
/// @param anchor the object the parameters are relative to
/// @param options as `gestureTask`
/// @param general the executors' settings stored with the result
/// @throws InvalidInput as `gestureTask`, or for a missing anchor
[[nodiscard]] inline LearnResult learnGestures(const io::Demonstration& demo,
                                               const std::vector<GestureBoundary>& boundaries,
                                               const Environment& environment,
                                               const std::string& anchor = "site",
                                               const GestureTaskOptions& options = {},
                                               const GeneralKnowledge& general = {}) {
  const auto a = environment.objects.find(anchor);
  if (a == environment.objects.end())
    throw InvalidInput("anchor '" + anchor + "'", "is not an object of the environment");
  GestureTask g = gestureTask(demo, boundaries, "gestures", options);
  LearnResult r;
  r.segmentation = std::move(g.segmentation);
  r.extraction = extractPrimitives(demo, r.segmentation, g.task);
  if (!r.extraction.report.ok()) {
    // Planar segments without a plane (a wiggle, not a loop) fall back to linear ones, once.
    bool changed = false;
    for (const std::string& why : r.extraction.rejections) {
      for (std::size_t i = 0; i < r.segmentation.segments.size(); ++i) {
        Segment& sg = r.segmentation.segments[i];
        if (sg.kind == task::TaskletKind::kPlanar && why.rfind("tasklet '" + sg.tasklet + "'", 0) == 0) {
          sg.kind = task::TaskletKind::kLinear;
          g.task.tasklets[static_cast<std::size_t>(g.task.find(sg.tasklet))].kind =
              task::TaskletKind::kLinear;
          changed = true;
        }
      }
    }
    if (changed) r.extraction = extractPrimitives(demo, r.segmentation, g.task);
  }
  storeKnowledge(r, g.task, anchor, a->second, general);
  return r;
}

}  // namespace fulcrum::skill
