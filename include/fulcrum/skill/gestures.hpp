/// @file
/// Gesture boundaries of a recording without a task definition (e.g. JIGSAWS trials), for
/// `fulcrum-segment`: both arms' gripper events (thresholds relative to each arm's own gripper
/// range, with hysteresis) and the onsets of motion after a dwell, clustered in time (one boundary
/// per cluster, a gripper event preferred), with a minimum gesture length. Setup-time code.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/io/demonstration.hpp"
#include "fulcrum/skill/events.hpp"

namespace fulcrum::skill {

/// Settings of the gesture segmentation.
struct GestureOptions {
  bool use_gripper = true;  ///< gripper closes and opens are boundaries
  bool use_dwells = true;   ///< motion onsets after a dwell are boundaries
  DwellOptions dwell;       ///< the dwell definition
  /// The gripper closes below this fraction of the arm's gripper range (5th to 95th percentile) and
  /// opens above `open_fraction`: the recorded angles differ between instruments and surgeons.
  double close_fraction = 0.3;
  double open_fraction = 0.45;  ///< see `close_fraction`
  double merge = 0.5;           ///< candidates closer than this form one boundary [s]
  double min_gesture = 0.8;     ///< boundaries closer than this to the previous one are dropped [s]
};

/// One detected boundary.
struct GestureBoundary {
  std::size_t sample = 0;  ///< sample index (0-based; JIGSAWS frame = sample + 1)
  double time = 0.0;       ///< [s]
  bool gripper = false;    ///< a gripper event (otherwise a motion onset)
};

namespace detail {

// The samples (first and last excluded) where the jaw closes below lo + close_fraction (hi − lo) or
// opens above lo + open_fraction (hi − lo), with hysteresis; none when hi − lo ≤ 1e-6.
inline std::vector<std::size_t> gripperEvents(const std::vector<double>& jaw, double lo, double hi,
                                              double close_fraction = 0.3, double open_fraction = 0.45) {
  std::vector<std::size_t> ev;
  if (!(hi - lo > 1e-6) || jaw.size() < 3) return ev;
  const double close = lo + close_fraction * (hi - lo), open = lo + open_fraction * (hi - lo);
  bool closed = jaw.front() < close;
  for (std::size_t i = 1; i + 1 < jaw.size(); ++i) {
    if (!closed && jaw[i] < close) {
      closed = true;
      ev.push_back(i);
    } else if (closed && jaw[i] > open) {
      closed = false;
      ev.push_back(i);
    }
  }
  return ev;
}

}  // namespace detail

/// The gesture boundaries of a recording (all arms; the first and last samples are no boundary).
/// @param demo the recording (arms of equal sampling, e.g. `JigsawsKinematics::slaves()`)
/// @param options candidates, clustering
/// @throws InvalidInput as `detectDwells`, or for fractions outside 0 < close < open < 1
[[nodiscard]] inline std::vector<GestureBoundary> segmentGestures(const io::Demonstration& demo,
                                                                  const GestureOptions& options = {}) {
  if (!(options.close_fraction > 0.0 && options.close_fraction < options.open_fraction &&
        options.open_fraction < 1.0))
    throw InvalidInput("GestureOptions", "needs 0 < close_fraction < open_fraction < 1");
  std::vector<GestureBoundary> cand;
  for (const io::ArmTrack& arm : demo.arms) {
    if (arm.size() < 3) continue;
    if (options.use_gripper && arm.jaw.size() == arm.size()) {
      std::vector<double> sorted = arm.jaw;
      std::sort(sorted.begin(), sorted.end());
      const double lo = sorted[sorted.size() / 20], hi = sorted[sorted.size() - 1 - sorted.size() / 20];
      for (const std::size_t i :
           detail::gripperEvents(arm.jaw, lo, hi, options.close_fraction, options.open_fraction))
        cand.push_back({i, arm.time[i], true});
    }
    if (options.use_dwells) {
      for (const SampleRange& d : detectDwells(arm.time, arm.position, options.dwell)) {
        if (d.end < arm.size()) cand.push_back({d.end - 1, arm.time[d.end - 1], false});
      }
    }
  }
  std::sort(cand.begin(), cand.end(),
            [](const GestureBoundary& a, const GestureBoundary& b) { return a.time < b.time; });
  std::vector<GestureBoundary> out;
  for (std::size_t i = 0; i < cand.size();) {
    // A cluster: candidates each within `merge` of the previous one.
    std::size_t j = i + 1;
    while (j < cand.size() && cand[j].time - cand[j - 1].time <= options.merge) ++j;
    GestureBoundary pick = cand[i];
    for (std::size_t k = i; k < j; ++k) {
      if (cand[k].gripper) {
        pick = cand[k];
        break;
      }
    }
    if (out.empty() || pick.time - out.back().time >= options.min_gesture) out.push_back(pick);
    i = j;
  }
  return out;
}

}  // namespace fulcrum::skill
