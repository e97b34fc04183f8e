/// @file
/// A synthetic demonstration generator with known ground truth, for testing the learning-by-
/// demonstration pipeline ([Paper] §3.1.1): two arms moving by minimum-jerk laws between dwells —
/// straight moves, planar arcs, one non-planar helix — with gripper toggles during dwells, white
/// noise and a 9 Hz tremor, sampled at any rate. Setup-time code.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/io/demonstration.hpp"
#include "fulcrum/skill/events.hpp"

namespace fulcrum::sim {

/// What a stretch of a synthetic demonstration is.
enum class SyntheticSegment : std::uint8_t {
  kDwell,      ///< the tool holds still (noise and tremor only)
  kLinear,     ///< a straight minimum-jerk move
  kPlanarArc,  ///< a circular arc in a tilted plane, minimum-jerk along it
  kHelix,      ///< a helix (not planar), minimum-jerk along it
  kPress,      ///< a straight minimum-jerk move pressing with a force (`press_force`)
  kFollow,     ///< the left arm's last arc, mapped (right arm, `RightLast::kFollow`)
};

/// Generator settings.
struct SyntheticOptions {
  double rate = 100.0;      ///< samples per second (30–1000)
  double noise = 0.1e-3;    ///< white position noise, standard deviation per axis [m]
  double tremor = 0.3e-3;   ///< tremor amplitude along a random direction per arm [m]
  double tremor_hz = 9.0;   ///< tremor frequency [Hz]
  double jaw_noise = 0.01;  ///< jaw noise, standard deviation [rad]
  std::uint64_t seed = 1;   ///< noise, tremor phase and direction
  /// The right arm's last move.
  enum class RightLast : std::uint8_t {
    kHelix,      ///< a two-turn helix (not planar)
    kPlanarArc,  ///< a planar arc
    kFollow,     ///< the left arm's last arc mapped by `follow_scale`·`follow_rotation`, same times
  };
  RightLast right_last = RightLast::kHelix;                       ///< the right arm's last move
  double follow_scale = 0.8;                                      ///< kFollow: scale
  Eigen::Matrix3d follow_rotation = Eigen::Matrix3d::Identity();  ///< kFollow: rotation
  /// Peak tip force during each arm's second straight move (a press along −z, sin² in time) [N];
  /// 0: the recording has no force column.
  double press_force = 1.5;
  double force_noise = 0.03;  ///< force noise, standard deviation per axis [N]
  /// A third arm, "assist" (the paper's knot tying has three): it reaches the thread end, closes on
  /// it, tensions it (a press), hands over, opens and retracts.
  bool assist = false;
  /// The tool's orientation throughout (default: z pointing down, into the body, as an instrument
  /// entering through a port above the site).
  Eigen::Quaterniond tip_orientation = Eigen::Quaterniond(0.0, 1.0, 0.0, 0.0);
};

/// The ground truth of one arm.
struct SyntheticTruth {
  /// The dwells: the dwell definition (`detectDwells`, default options) applied to the noise-free path,
  /// i.e. each scheduled hold extended by the ends of the neighbouring moves that stay within the radius.
  std::vector<skill::SampleRange> dwells;
  std::vector<std::size_t> gripper_close;  ///< first sample of each close (noise-free jaw below 0.3 rad)
  std::vector<std::size_t> gripper_open;   ///< first sample of each open (noise-free jaw above 0.4 rad)
  /// The schedule: each stretch's kind and sample range, in order.
  std::vector<std::pair<SyntheticSegment, skill::SampleRange>> segments;
};

/// A generated demonstration with its truth, per arm in the same order ("left", "right", and
/// "assist" when asked for).
struct SyntheticDemonstration {
  io::Demonstration demo;             ///< "left" and "right"
  std::vector<SyntheticTruth> truth;  ///< per arm
};

/// Generates a knot-tying-like demonstration (about 14 s): per arm, holds of 0.5–0.8 s between a
/// straight move, a planar three-quarter arc, a pressing straight move (force `press_force` along −z;
/// a plain move when 0) and a last move: (left arm) a second planar arc, (right arm) as
/// `right_last` says; the gripper closes in the second hold (the thread pickup) and opens in the
/// fourth; the jaw ramps in 50 ms between 0.8 (open) and 0.1 rad (closed). Both arms share one
/// schedule, so the right arm's kFollow move runs at the same times as the left's last arc.
/// @param options rate, noise, tremor, seed
/// @throws InvalidInput for a rate outside [10, 10000] Hz or negative noise
[[nodiscard]] inline SyntheticDemonstration makeSyntheticDemonstration(const SyntheticOptions& options = {}) {
  if (!(options.rate >= 10.0 && options.rate <= 1e4))
    throw InvalidInput("rate", "must lie in [10, 10000] Hz");
  if (!(options.noise >= 0.0) || !(options.tremor >= 0.0) || !(options.jaw_noise >= 0.0))
    throw InvalidInput("noise", "must be non-negative");
  constexpr double kPi = std::numbers::pi;
  struct Step {
    SyntheticSegment kind;
    double duration;
    Eigen::Vector3d target;  // linear: end point; arc: centre offset from start; helix: axis offset
    bool toggle_jaw = false;
  };
  SyntheticDemonstration out;
  std::mt19937_64 rng(options.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double dt = 1.0 / options.rate;
  std::vector<Eigen::Vector3d> left_clean;  // the left arm's noise-free path (for kFollow)
  for (int arm = 0; arm < (options.assist ? 3 : 2); ++arm) {
    const double side = arm == 0 ? -1.0 : 1.0;
    const SyntheticSegment press_kind =
        options.press_force > 0.0 ? SyntheticSegment::kPress : SyntheticSegment::kLinear;
    const std::vector<Step> assist_plan = {
        {SyntheticSegment::kDwell, 0.8, {}},
        {SyntheticSegment::kLinear, 1.2, Eigen::Vector3d(0.0, 0.015, -0.015)},
        {SyntheticSegment::kDwell, 0.7, {}, true},               // grasp the thread end: close
        {press_kind, 2.0, Eigen::Vector3d(0.0, -0.012, 0.006)},  // tension it
        {SyntheticSegment::kDwell, 0.6, {}},
        {SyntheticSegment::kLinear, 1.0, Eigen::Vector3d(0.008, 0.012, 0.0)},  // hand it over
        {SyntheticSegment::kDwell, 0.7, {}, true},                             // release: open
        {SyntheticSegment::kLinear, 3.0, Eigen::Vector3d(0.0, -0.015, 0.02)},  // retract
        {SyntheticSegment::kDwell, 0.8, {}},
    };
    const std::vector<Step> arm_plan = {
        {SyntheticSegment::kDwell, 0.8, {}},
        {SyntheticSegment::kLinear, 1.2, Eigen::Vector3d(0.03 * side, 0.02, -0.015)},
        {SyntheticSegment::kDwell, 0.7, {}, true},  // the pickup: close
        {SyntheticSegment::kPlanarArc, 2.0, Eigen::Vector3d(0.0, 0.015, 0.0)},
        {SyntheticSegment::kDwell, 0.6, {}},
        {press_kind, 1.0, Eigen::Vector3d(-0.02 * side, -0.01, 0.02)},
        {SyntheticSegment::kDwell, 0.7, {}, true},  // release: open
        {arm == 0 || options.right_last == SyntheticOptions::RightLast::kPlanarArc
             ? SyntheticSegment::kPlanarArc
         : options.right_last == SyntheticOptions::RightLast::kHelix ? SyntheticSegment::kHelix
                                                                     : SyntheticSegment::kFollow,
         3.0, Eigen::Vector3d(0.0, -0.012, 0.0)},
        {SyntheticSegment::kDwell, 0.8, {}},
    };
    const std::vector<Step>& plan = arm == 2 ? assist_plan : arm_plan;
    // The noise-free path, sample by sample.
    io::ArmTrack track;
    track.name = arm == 0 ? "left" : arm == 1 ? "right" : "assist";
    SyntheticTruth truth;
    std::vector<Eigen::Vector3d> clean;
    std::vector<double> jaw_clean;
    std::vector<double> press;  // force magnitude per sample [N]
    Eigen::Vector3d p =
        arm == 2 ? Eigen::Vector3d(0.0, -0.035, 0.10) : Eigen::Vector3d(0.03 * side, 0.0, 0.10);
    double t0 = 0.0, jaw = 0.8, jaw_target = 0.8, jaw_switch = -1.0;
    const Eigen::Vector3d plane_normal =
        Eigen::Vector3d(0.3 * side, 0.2, 1.0).normalized();  // tilted plane of the arcs
    for (const Step& s : plan) {
      const std::size_t first = clean.size();
      const Eigen::Vector3d start = p;
      // Arc geometry: centre, radius vector, in-plane perpendicular.
      const Eigen::Vector3d centre = start + (s.target - s.target.dot(plane_normal) * plane_normal);
      const Eigen::Vector3d r0 = start - centre, r1 = plane_normal.cross(r0);
      if (s.toggle_jaw) {
        jaw_target = jaw_target > 0.45 ? 0.1 : 0.8;
        jaw_switch = t0 + 0.5 * s.duration;
      }
      for (double t = static_cast<double>(clean.size()) * dt; t < t0 + s.duration - 1e-12;
           t = static_cast<double>(clean.size()) * dt) {
        const double tau = (t - t0) / s.duration, m = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
        double f = 0.0;
        switch (s.kind) {
          case SyntheticSegment::kDwell:
            p = start;
            break;
          case SyntheticSegment::kPress:
            f = options.press_force * std::pow(std::sin(kPi * tau), 2);
            [[fallthrough]];
          case SyntheticSegment::kLinear:
            p = start + m * s.target;
            break;
          case SyntheticSegment::kFollow: {  // the left arm's path over the same samples, mapped
            const std::size_t k = clean.size();
            p = start + options.follow_scale * options.follow_rotation * (left_clean[k] - left_clean[first]);
            break;
          }
          case SyntheticSegment::kPlanarArc: {
            const double a = 1.5 * kPi * m;
            p = centre + std::cos(a) * r0 + std::sin(a) * r1;
            break;
          }
          case SyntheticSegment::kHelix: {
            const double a = 4.0 * kPi * m;
            p = centre + std::cos(a) * r0 + std::sin(a) * r1 + 0.01 * m * plane_normal;
            break;
          }
        }
        if (jaw_switch >= 0.0 && t >= jaw_switch) {
          const double ramp = std::min(1.0, (t - jaw_switch) / 0.05);
          const double from = jaw_target > 0.45 ? 0.1 : 0.8;
          jaw = from + ramp * (jaw_target - from);
          if (ramp >= 1.0) jaw_switch = -1.0;
        }
        clean.push_back(p);
        press.push_back(f);
        jaw_clean.push_back(jaw);
        track.time.push_back(t);
      }
      // The arc and helix end where they end; the next step starts there.
      truth.segments.push_back({s.kind, {first, clean.size()}});
      t0 += s.duration;
    }
    truth.dwells = skill::detectDwells(track.time, clean);
    for (std::size_t i = 1; i < jaw_clean.size(); ++i) {
      if (jaw_clean[i] < 0.3 && jaw_clean[i - 1] >= 0.3) truth.gripper_close.push_back(i);
      if (jaw_clean[i] > 0.4 && jaw_clean[i - 1] <= 0.4) truth.gripper_open.push_back(i);
    }
    // Noise and tremor.
    const Eigen::Vector3d tremor_dir = Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized();
    const double phase = 2.0 * kPi * uni(rng);
    for (std::size_t i = 0; i < clean.size(); ++i) {
      const double t = track.time[i];
      track.position.push_back(
          clean[i] + options.noise * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)) +
          options.tremor * std::sin(2.0 * kPi * options.tremor_hz * t + phase) * tremor_dir);
      track.orientation.push_back(options.tip_orientation);
      track.jaw.push_back(jaw_clean[i] + options.jaw_noise * gauss(rng));
      if (options.press_force > 0.0) {
        track.force.push_back(Eigen::Vector3d(0.0, 0.0, -press[i]) +
                              options.force_noise * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)));
      }
    }
    if (arm == 0) left_clean = clean;
    out.demo.arms.push_back(std::move(track));
    out.truth.push_back(std::move(truth));
  }
  return out;
}

/// A JIGSAWS-style transcription of a synthetic demonstration: one gesture per move of the shared
/// schedule, from the move's first frame to the frame before the next move (the first gesture from
/// frame 1, the last to the end); labels G1, G2, … in order, after G15 again from G1 (JIGSAWS'
/// vocabulary has 15). Frames are 1-based.
/// @param d a generated demonstration
[[nodiscard]] inline std::vector<io::JigsawsGesture> syntheticTranscription(const SyntheticDemonstration& d) {
  std::vector<long> starts{1};
  const auto& segs = d.truth.front().segments;
  for (std::size_t k = 1; k < segs.size(); ++k) {
    if (segs[k].first != SyntheticSegment::kDwell)
      starts.push_back(static_cast<long>(segs[k].second.begin) + 1);
  }
  const auto frames = static_cast<long>(d.demo.arms.front().size());
  std::vector<io::JigsawsGesture> g;
  for (std::size_t k = 0; k < starts.size(); ++k) {
    const long end = k + 1 < starts.size() ? starts[k + 1] - 1 : frames;
    g.push_back({starts[k], end, "G" + std::to_string(k % static_cast<std::size_t>(io::kJigsawsGestureCount) + 1)});
  }
  return g;
}

}  // namespace fulcrum::sim
