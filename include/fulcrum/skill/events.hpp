/// @file
/// The unsupervised event detector of [Paper] §3.1.1: where the tool dwells (every sample of a 0.2 s
/// window within 1.5 mm of the window's first sample), where the gripper closes or opens
/// (hysteresis), and where the tip force crosses a threshold (hysteresis). Offline code over a
/// recorded `io::ArmTrack`; setup errors throw `InvalidInput`.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/io/demonstration.hpp"

namespace fulcrum::skill {

/// The dwell definition.
struct DwellOptions {
  double radius = 1.5e-3;  ///< every sample of the window within this of the window's first sample [m]
  double duration = 0.2;   ///< the window's length [s]
  /// Before the test, each position is replaced by the mean of the samples within ±smoothing/2 of it
  /// (centred, so no lag; 0: raw samples). 30 ms averages 3 samples at 100 Hz and none at 30 Hz.
  double smoothing = 0.03;
};

/// Gripper and force thresholds (each with hysteresis: `on` and `off` differ).
struct EventOptions {
  DwellOptions dwell;      ///< dwells
  double jaw_close = 0.3;  ///< the gripper closes when the jaw falls below this [rad]
  double jaw_open = 0.4;   ///< … and opens when it rises above this [rad] (> jaw_close)
  double force_on = 0.5;   ///< a force event starts when |f| rises above this [N]
  double force_off = 0.3;  ///< … and ends when it falls below this [N] (< force_on)
};

/// A half-open range of sample indices [begin, end).
struct SampleRange {
  std::size_t begin = 0;  ///< first sample
  std::size_t end = 0;    ///< one past the last sample
};

/// What happened at a sample.
enum class EventKind : std::uint8_t {
  kDwellStart,    ///< the first sample of a dwell
  kDwellEnd,      ///< the last sample of a dwell
  kGripperClose,  ///< the first sample below `jaw_close`
  kGripperOpen,   ///< the first sample above `jaw_open`
  kForceOn,       ///< the first sample with |f| above `force_on`
  kForceOff,      ///< the first sample with |f| below `force_off`
};

/// One event.
struct Event {
  EventKind kind = EventKind::kDwellStart;  ///< what
  std::size_t sample = 0;                   ///< where (sample index)
  double time = 0.0;                        ///< when [s]
};

/// The dwells of a path: the union of every window [t_i, t_i + duration] (full windows only) whose
/// samples all lie within `radius` of the window's first sample p_i, with overlapping
/// windows merged (windows that only touch stay apart: a hop between two holds is a boundary). The
/// anchor is the *first* sample, not the window's centroid: with the centroid, a
/// slow drift (10 mm/s: 2 mm per window, every sample within 1 mm of the centroid) counts as a dwell
/// and the boundary F1 on demonstrations falls from 0.98 to 0.30 (DESIGN.md).
/// Cost: each window is scanned from its last sample back (a moving tool fails at once), and inside a
/// range only the last holding start before the range's end is looked for (window ends grow with their
/// starts, so no other start can extend the range): a long hold costs one full window per window
/// length. The answer is exactly that of checking every sample of every window (tested).
/// @param time sample times [s], strictly increasing
/// @param position tip positions [m], as many
/// @param options radius and duration
/// @return the dwell ranges in increasing order
/// @throws InvalidInput for columns of different lengths, non-positive radius or duration
[[nodiscard]] inline std::vector<SampleRange> detectDwells(const std::vector<double>& time,
                                                           const std::vector<Eigen::Vector3d>& position,
                                                           const DwellOptions& options = {}) {
  if (time.size() != position.size()) throw InvalidInput("position", "needs one sample per time");
  if (!(options.radius > 0.0) || !std::isfinite(options.radius))
    throw InvalidInput("dwell radius", "must be positive and finite");
  if (!(options.duration > 0.0) || !std::isfinite(options.duration))
    throw InvalidInput("dwell duration", "must be positive and finite");
  if (!(options.smoothing >= 0.0) || !std::isfinite(options.smoothing))
    throw InvalidInput("dwell smoothing", "must be non-negative and finite");
  const std::size_t n = time.size();
  std::vector<Eigen::Vector3d> smoothed;
  const double h = 0.5 * options.smoothing * (1.0 + 1e-9);
  bool averages = false;  // does any sample have a neighbour within ±h (30 ms at 30 Hz: none)?
  for (std::size_t i = 1; i < n && !averages; ++i) averages = time[i] - time[i - 1] <= h;
  if (averages) {
    smoothed.resize(n);
    std::size_t lo = 0, hi = 0;  // the samples within ±h of sample i: [lo, hi)
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < n; ++i) {
      while (hi < n && time[hi] - time[i] <= h) sum += position[hi++];
      while (time[i] - time[lo] > h) sum -= position[lo++];
      smoothed[i] = sum / static_cast<double>(hi - lo);
    }
  }
  const std::vector<Eigen::Vector3d>& path = smoothed.empty() ? position : smoothed;
  const double r2 = options.radius * options.radius;
  const double span = options.duration * (1.0 + 1e-9);  // rounding of t_k − t_i must not drop the last sample
  // end[i]: one past the last sample of the window that starts at i (monotone in i).
  std::vector<std::size_t> end(n);
  for (std::size_t i = 0, e = 0; i < n; ++i) {
    if (e < i + 1) e = i + 1;
    while (e < n && time[e] - time[i] <= span) ++e;
    end[i] = e;
  }
  // Window i holds: it is full (the recording reaches t_i + duration) and every sample of it lies
  // within the radius of p_i. The scan runs from the window's last sample back, so a moving tool
  // (whose last sample is the farthest) is rejected at once.
  const auto holds = [&](std::size_t i) {
    const std::size_t e = end[i];
    if (!(time[n - 1] - time[i] >= options.duration * (1.0 - 1e-9))) return false;
    const Eigen::Vector3d& p = path[i];
    for (std::size_t k = e - 1; k > i; --k) {
      if ((path[k] - p).squaredNorm() > r2) return false;
    }
    return true;
  };
  std::vector<SampleRange> dwells;
  // A range starts at the first holding window. The windows that start inside it merge into it, and
  // since window ends grow with their starts, only the *last* holding start before the range's end
  // can extend it: search it from the end down, jump, repeat. A long hold costs one full window per
  // window length, and the starts inside a range that do not matter are never checked.
  for (std::size_t i = 0; i < n;) {
    if (!holds(i)) {
      ++i;
      continue;
    }
    std::size_t s = i, e = end[i];
    for (bool extended = true; extended;) {
      extended = false;
      for (std::size_t j = e - 1; j > s; --j) {
        if (holds(j)) {
          s = j;
          e = end[j];
          extended = true;
          break;
        }
      }
    }
    dwells.push_back({i, e});
    i = e;  // a window starting at the range's end only touches it: a new range
  }
  return dwells;
}

/// All events of one arm, sorted by sample (ties: dwell start, gripper, force, dwell end).
/// @param arm the recording (forces optional)
/// @param options thresholds
/// @throws InvalidInput as `detectDwells`, or for thresholds without hysteresis (jaw_open ≤ jaw_close,
///         force_off ≥ force_on) or columns of different lengths
[[nodiscard]] inline std::vector<Event> detectEvents(const io::ArmTrack& arm,
                                                     const EventOptions& options = {}) {
  if (!(options.jaw_open > options.jaw_close))
    throw InvalidInput("jaw_open", "must be above jaw_close (hysteresis)");
  if (!(options.force_on > options.force_off) || !(options.force_off >= 0.0))
    throw InvalidInput("force_on", "must be above force_off ≥ 0 (hysteresis)");
  if (arm.jaw.size() != arm.size() || (arm.hasForce() && arm.force.size() != arm.size()))
    throw InvalidInput("arm '" + arm.name + "'", "columns of different lengths");
  std::vector<Event> events;
  for (const SampleRange& d : detectDwells(arm.time, arm.position, options.dwell)) {
    events.push_back({EventKind::kDwellStart, d.begin, arm.time[d.begin]});
    events.push_back({EventKind::kDwellEnd, d.end - 1, arm.time[d.end - 1]});
  }
  bool closed = !arm.jaw.empty() && arm.jaw.front() < options.jaw_close;
  bool pressing = arm.hasForce() && arm.force.front().norm() > options.force_on;
  for (std::size_t i = 1; i < arm.size(); ++i) {
    if (!closed && arm.jaw[i] < options.jaw_close) {
      closed = true;
      events.push_back({EventKind::kGripperClose, i, arm.time[i]});
    } else if (closed && arm.jaw[i] > options.jaw_open) {
      closed = false;
      events.push_back({EventKind::kGripperOpen, i, arm.time[i]});
    }
    if (!arm.hasForce()) continue;
    const double f = arm.force[i].norm();
    if (!pressing && f > options.force_on) {
      pressing = true;
      events.push_back({EventKind::kForceOn, i, arm.time[i]});
    } else if (pressing && f < options.force_off) {
      pressing = false;
      events.push_back({EventKind::kForceOff, i, arm.time[i]});
    }
  }
  const auto rank = [](EventKind k) {
    return k == EventKind::kDwellStart                               ? 0
           : k == EventKind::kDwellEnd                               ? 3
           : (k == EventKind::kForceOn || k == EventKind::kForceOff) ? 2
                                                                     : 1;
  };
  std::stable_sort(events.begin(), events.end(), [&](const Event& a, const Event& b) {
    return a.sample != b.sample ? a.sample < b.sample : rank(a.kind) < rank(b.kind);
  });
  return events;
}

/// Boundary agreement of detected against true event times: a true boundary is found when a detected
/// one lies within `tolerance`, each detected boundary matching at most one true one. The matching is
/// a maximum one-to-one matching (both in time order, each true boundary takes the earliest unused
/// detected one within its window: for equal windows on a line this matches the most pairs).
struct BoundaryScore {
  double precision = 0.0;       ///< matched / detected
  double recall = 0.0;          ///< matched / true
  double f1 = 0.0;              ///< harmonic mean
  std::vector<double> offsets;  ///< detected − true time of each match [s]
};

/// Scores detected boundary times against true ones (both sorted or not). O(n log n).
/// @param detected detected times [s]
/// @param truth true times [s]
/// @param tolerance match window ± [s]
[[nodiscard]] inline BoundaryScore scoreBoundaries(std::vector<double> detected, std::vector<double> truth,
                                                   double tolerance) {
  std::sort(detected.begin(), detected.end());
  std::sort(truth.begin(), truth.end());
  BoundaryScore s;
  std::size_t j = 0;
  for (const double t : truth) {
    // A detected time before t - tolerance is before every later window as well.
    while (j < detected.size() && detected[j] < t - tolerance) ++j;
    if (j < detected.size() && detected[j] <= t + tolerance) s.offsets.push_back(detected[j++] - t);
  }
  const double m = static_cast<double>(s.offsets.size());
  s.precision = detected.empty() ? 0.0 : m / static_cast<double>(detected.size());
  s.recall = truth.empty() ? 0.0 : m / static_cast<double>(truth.size());
  s.f1 = s.precision + s.recall > 0.0 ? 2.0 * s.precision * s.recall / (s.precision + s.recall) : 0.0;
  return s;
}

}  // namespace fulcrum::skill
