/// @file
/// Gesture boundaries of real two-handed recordings (JIGSAWS da Vinci trials) by a learned scorer.
///
/// Real hands pause, tremble and regrasp far more often than they change gesture, so the paper's
/// events (dwells, gripper closes and opens) alone over-segment a real recording. The boundary scorer
/// keeps them as evidence and lets a small model decide: per sample, 48 local kinematic features of
/// both arms (gripper-angle change over 0.17 / 0.5 / 1 s windows, speed change and level, angular
/// speed, direction change, the nearness of a hysteresis gripper event, the change of the distance
/// between the tools), every speed and distance normalised by the trial's own median and every
/// gripper angle by its own 5th–95th percentile range, so that the model sees the surgeon's motion
/// relative to that surgeon. A logistic regression turns them into the probability that a gesture
/// starts within ±0.1 s; boundaries are the peaks above a threshold, greedily kept by score with a
/// minimum separation (non-maximum suppression).
///
/// `trainBoundaryScorer` fits the model (L2-regularised logistic regression by Newton's method) and
/// chooses the threshold and the separation on its own training trials; `evaluateLoso` scores it by
/// leave-one-subject-out cross-validation. A trained scorer is a versioned JSON parameter file
/// (`toJson` / `parseBoundaryScorer`; numbers round-trip bit for bit); the shipped one is
/// `data/skill/jigsaws_boundary_scorer.json`, made by `fulcrum-train-segmenter` from JIGSAWS knot
/// tying, subjects B–E. Setup-time code (it allocates); ~0.3 µs per sample.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <fstream>
#include <map>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/io/demonstration.hpp"
#include "fulcrum/io/json.hpp"
#include "fulcrum/skill/events.hpp"
#include "fulcrum/skill/gestures.hpp"

namespace fulcrum::skill {

/// The feature set's name; a parameter file names the feature set it was trained on.
inline constexpr const char* kBoundaryFeatureSet = "fulcrum.boundary-features/1";
/// The parameter file's format name.
inline constexpr const char* kBoundaryScorerFormat = "fulcrum.boundary-scorer";
/// The deepest nesting a parameter file may have (the format needs 3).
inline constexpr int kBoundaryScorerMaxDepth = 16;
/// Features per arm: 3 windows × 6, plus 5 per-sample values.
inline constexpr std::size_t kBoundaryFeaturesPerArm = 23;
/// Features of a two-arm recording: 2 × 23 per arm, plus 2 for the distance between the tools.
inline constexpr std::size_t kBoundaryFeatureCount = 2 * kBoundaryFeaturesPerArm + 2;

/// A trained boundary scorer: the standardisation, the logistic model and the peak picking.
struct BoundaryScorer {
  Eigen::VectorXd mean;         ///< feature means (kBoundaryFeatureCount)
  Eigen::VectorXd scale;        ///< feature standard deviations (> 0)
  Eigen::VectorXd weights;      ///< logistic weights on the standardised features
  double bias = 0.0;            ///< logistic intercept
  double threshold = 0.1;       ///< peaks of a lower probability are no boundary
  double min_separation = 1.0;  ///< kept boundaries lie more than this apart [s]
  /// The first peak is no boundary: it is the onset of the first gesture after the lead-in (a
  /// recording starts before its first gesture, and that start is no boundary between gestures).
  bool drop_first = false;
  /// The last peak is no boundary: it is where the last gesture ends (the recording goes on after).
  bool drop_last = false;
  std::string trained_on;  ///< provenance (data set, subjects, trials)
  nlohmann::json trainer;  ///< the options that made it (for the file)

  /// The boundary probability of every sample.
  /// @param features n × kBoundaryFeatureCount, from `boundaryFeatures`
  /// @return n probabilities in [0, 1]
  [[nodiscard]] Eigen::VectorXd probability(const Eigen::MatrixXd& features) const {
    // σ(b + Σ w_k (x_k − μ_k) / σ_k), with the standardisation folded into the weights.
    const Eigen::VectorXd w = weights.cwiseQuotient(scale);
    const double b = bias - w.dot(mean);
    const Eigen::ArrayXd z = (features * w).array() + b;
    return (1.0 / (1.0 + (-z).exp())).matrix();
  }
};

namespace detail {

// Gaussian smoothing with edge padding (sigma in samples; none below 0.5).
inline std::vector<double> gaussSmooth(const std::vector<double>& x, double sigma) {
  const std::size_t n = x.size();
  if (sigma < 0.5 || n == 0) return x;
  const int r = static_cast<int>(3.0 * sigma);
  std::vector<double> k(static_cast<std::size_t>(2 * r + 1));
  double sum = 0.0;
  for (int i = -r; i <= r; ++i)
    sum += (k[static_cast<std::size_t>(i + r)] = std::exp(-0.5 * (i / sigma) * (i / sigma)));
  for (double& v : k) v /= sum;
  std::vector<double> y(n);
  const long last = static_cast<long>(n) - 1;
  const auto at = [&](long t) {  // edge-clamped taps near the ends
    double acc = 0.0;
    for (int i = -r; i <= r; ++i)
      acc += k[static_cast<std::size_t>(i + r)] * x[static_cast<std::size_t>(std::clamp(t + i, 0L, last))];
    return acc;
  };
  for (long t = 0; t <= last; ++t) {
    if (t < r || t + r > last) {
      y[static_cast<std::size_t>(t)] = at(t);
      continue;
    }
    const double* xt = x.data() + (t - r);
    double acc = 0.0;
    for (std::size_t i = 0; i < k.size(); ++i) acc += k[i] * xt[i];
    y[static_cast<std::size_t>(t)] = acc;
  }
  return y;
}

// Central differences (one-sided at the ends) times `rate`.
inline std::vector<double> gradient(const std::vector<double>& x, double rate) {
  const std::size_t n = x.size();
  std::vector<double> g(n, 0.0);
  if (n < 2) return g;
  g[0] = (x[1] - x[0]) * rate;
  g[n - 1] = (x[n - 1] - x[n - 2]) * rate;
  for (std::size_t i = 1; i + 1 < n; ++i) g[i] = 0.5 * (x[i + 1] - x[i - 1]) * rate;
  return g;
}

// The q-quantile by order statistic (index floor(q (n-1))).
inline double quantile(std::vector<double> x, double q) {
  const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(x.size() - 1));
  std::nth_element(x.begin(), x.begin() + k, x.end());
  return x[static_cast<std::size_t>(k)];
}

// A normaliser: v when positive, else 1 (a recording without motion).
inline double positiveOr1(double v) {
  return v > 0.0 ? v : 1.0;
}

// Mean of x over [t+a, t+b) clipped to the recording (at least one sample), for every t.
class BoxMeans {
 public:
  explicit BoxMeans(const std::vector<double>& x) : c_(x.size() + 1, 0.0) {
    for (std::size_t i = 0; i < x.size(); ++i) c_[i + 1] = c_[i] + x[i];
  }
  [[nodiscard]] double operator()(long t, long a, long b) const noexcept {
    const long n = static_cast<long>(c_.size()) - 1;
    long i = std::clamp(t + a, 0L, n), j = std::clamp(t + b, 0L, n);
    j = std::min(std::max(j, i + 1), n);
    i = std::min(i, j - 1);
    return (c_[static_cast<std::size_t>(j)] - c_[static_cast<std::size_t>(i)]) / static_cast<double>(j - i);
  }

 private:
  std::vector<double> c_;
};

// Distance (in samples) from every sample to the nearest event; a large number without events.
inline std::vector<double> eventDistance(std::size_t n, const std::vector<std::size_t>& ev) {
  std::vector<double> d(n, 1e9);
  std::size_t k = 0;
  for (std::size_t t = 0; t < n; ++t) {
    const long tt = static_cast<long>(t);
    while (k + 1 < ev.size() && static_cast<long>(ev[k + 1]) <= tt) ++k;
    for (std::size_t j = k; j < std::min(ev.size(), k + 2); ++j)
      d[t] = std::min(d[t], static_cast<double>(std::abs(static_cast<long>(ev[j]) - tt)));
  }
  return d;
}

}  // namespace detail

/// The boundary features of a two-arm recording.
///
/// Windows and smoothing widths are in seconds (converted with the recording's median sample
/// interval), so a recording at another rate sees the same motion. Per arm, with p the tool
/// position smoothed by σ = 1/15 s, s = |ṗ| / median|ṗ|, ω the angular speed (from consecutive
/// orientations, smoothed likewise) over its median, g the gripper angle mapped to its 5th–95th
/// percentile range and smoothed by σ = 1/20 s, and for h = 1/6, 1/2, 1 s: ḡ after − ḡ before, its
/// magnitude, mean log s after − before, mean log s and mean log ω over [t − h, t + h), the cosine
/// of the direction change between p(t+h) − p(t) and p(t) − p(t−h); then g, |ġ|, log s and the
/// nearness exp(−d²/2σ²) of the nearest hysteresis gripper event for σ = 2/15 and 1/3 s. Last, the
/// change of the tools' distance (over its median) over 1/2 and 1 s.
/// @param demo two arms of equal length (≥ 3 samples) with jaw angles, e.g.
///        `JigsawsKinematics::slaves()`
/// @return n × kBoundaryFeatureCount
/// @throws InvalidInput for another number of arms, unequal lengths, no jaw, non-finite values
[[nodiscard]] inline Eigen::MatrixXd boundaryFeatures(const io::Demonstration& demo) {
  if (demo.arms.size() != 2)
    throw InvalidInput("demonstration", "the boundary scorer needs exactly two arms");
  const std::size_t n = demo.arms[0].size();
  for (const io::ArmTrack& a : demo.arms) {
    if (a.size() != n || a.position.size() != n || a.orientation.size() != n || a.jaw.size() != n)
      throw InvalidInput("arm '" + a.name + "'",
                         "needs equally long time, position, orientation and jaw columns");
    if (n < 3) throw InvalidInput("arm '" + a.name + "'", "needs at least 3 samples");
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(a.time[i]) || !a.position[i].allFinite() || !a.orientation[i].coeffs().allFinite() ||
          !std::isfinite(a.jaw[i]))
        throw InvalidInput("arm '" + a.name + "' sample " + std::to_string(i), "is not finite");
      if (i > 0 && !(a.time[i] > a.time[i - 1]))
        throw InvalidInput("arm '" + a.name + "' sample " + std::to_string(i), "time is not increasing");
    }
  }
  std::vector<double> dt(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) dt[i] = demo.arms[0].time[i + 1] - demo.arms[0].time[i];
  const double rate = 1.0 / detail::quantile(dt, 0.5);
  const auto samples = [rate](double seconds) { return std::max(1L, std::lround(seconds * rate)); };
  const long windows[3] = {samples(1.0 / 6.0), samples(0.5), samples(1.0)};
  const double sig_p = rate / 15.0, sig_g = rate / 20.0;
  Eigen::MatrixXd f(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(kBoundaryFeatureCount));
  std::vector<std::vector<double>> smoothed_position[2];
  const long ln = static_cast<long>(n);
  for (std::size_t arm = 0; arm < 2; ++arm) {
    const io::ArmTrack& a = demo.arms[arm];
    std::vector<std::vector<double>>& ps = smoothed_position[arm];
    std::vector<double> speed2(n, 0.0);
    for (int c = 0; c < 3; ++c) {
      std::vector<double> x(n);
      for (std::size_t i = 0; i < n; ++i) x[i] = a.position[i][c];
      ps.push_back(detail::gaussSmooth(x, sig_p));
      const std::vector<double> v = detail::gradient(ps.back(), rate);
      for (std::size_t i = 0; i < n; ++i) speed2[i] += v[i] * v[i];
    }
    std::vector<double> s(n), w(n);
    for (std::size_t i = 0; i < n; ++i) s[i] = std::sqrt(speed2[i]);
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t i0 = i == 0 ? 0 : i - 1, i1 = std::min(n - 1, i + 1);
      w[i] = a.orientation[i0].angularDistance(a.orientation[i1]) * rate / static_cast<double>(i1 - i0);
    }
    w = detail::gaussSmooth(w, sig_p);
    const double s_med = detail::positiveOr1(detail::quantile(s, 0.5)),
                 w_med = detail::positiveOr1(detail::quantile(w, 0.5));
    std::vector<double> ls(n), lw(n);
    for (std::size_t i = 0; i < n; ++i) {
      ls[i] = std::log(s[i] / s_med + 0.05);
      lw[i] = std::log(w[i] / w_med + 0.05);
    }
    const double lo = detail::quantile(a.jaw, 0.05), hi = detail::quantile(a.jaw, 0.95);
    const double range = detail::positiveOr1(hi - lo);
    std::vector<double> g(n);
    for (std::size_t i = 0; i < n; ++i) g[i] = (a.jaw[i] - lo) / range;
    g = detail::gaussSmooth(g, sig_g);
    const std::vector<double> gv = detail::gradient(g, rate);
    const std::vector<double> ev = detail::eventDistance(n, detail::gripperEvents(a.jaw, lo, hi));
    const detail::BoxMeans bg(g), bls(ls), blw(lw);
    const Eigen::Index base = static_cast<Eigen::Index>(arm * kBoundaryFeaturesPerArm);
    for (long t = 0; t < ln; ++t) {
      const Eigen::Index r = t;
      Eigen::Index c = base;
      for (const long h : windows) {
        const double dg = bg(t, 0, h) - bg(t, -h, 0);
        f(r, c++) = dg;
        f(r, c++) = std::abs(dg);
        f(r, c++) = bls(t, 0, h) - bls(t, -h, 0);
        f(r, c++) = bls(t, -h, h);
        f(r, c++) = blw(t, -h, h);
        const std::size_t tn = static_cast<std::size_t>(std::min(t + h, ln - 1)),
                          tp = static_cast<std::size_t>(std::max(t - h, 0L)),
                          tc = static_cast<std::size_t>(t);
        double dot = 0.0, n1 = 0.0, n0 = 0.0;
        for (int k = 0; k < 3; ++k) {
          const double d1 = ps[static_cast<std::size_t>(k)][tn] - ps[static_cast<std::size_t>(k)][tc],
                       d0 = ps[static_cast<std::size_t>(k)][tc] - ps[static_cast<std::size_t>(k)][tp];
          dot += d1 * d0;
          n1 += d1 * d1;
          n0 += d0 * d0;
        }
        f(r, c++) = n1 > 0.0 && n0 > 0.0 ? dot / std::sqrt(n1 * n0) : 0.0;
      }
      const std::size_t ti = static_cast<std::size_t>(t);
      f(r, c++) = g[ti];
      f(r, c++) = std::abs(gv[ti]);
      f(r, c++) = ls[ti];
      const double d = ev[ti] / rate;  // [s]
      const double s1 = 4.0 / 30.0, s2 = 10.0 / 30.0;
      f(r, c++) = std::exp(-0.5 * (d / s1) * (d / s1));
      f(r, c++) = std::exp(-0.5 * (d / s2) * (d / s2));
    }
  }
  std::vector<double> dist(n);
  for (std::size_t i = 0; i < n; ++i) {
    double d2 = 0.0;
    for (std::size_t k = 0; k < 3; ++k) {
      const double d = smoothed_position[0][k][i] - smoothed_position[1][k][i];
      d2 += d * d;
    }
    dist[i] = std::sqrt(d2);
  }
  const double d_med = detail::positiveOr1(detail::quantile(dist, 0.5));
  for (double& d : dist) d /= d_med;
  const detail::BoxMeans bd(dist);
  const Eigen::Index c = static_cast<Eigen::Index>(2 * kBoundaryFeaturesPerArm);
  for (long t = 0; t < ln; ++t) {
    f(t, c) = bd(t, 0, windows[1]) - bd(t, -windows[1], 0);
    f(t, c + 1) = bd(t, 0, windows[2]) - bd(t, -windows[2], 0);
  }
  return f;
}

/// Peaks of a probability curve: samples above `threshold`, taken in decreasing probability (ties
/// by index), each suppressing its neighbours within `separation` samples.
/// @param p the probabilities
/// @param threshold the lowest probability of a peak
/// @param separation samples (kept peaks lie more than this apart)
/// @return sample indices, increasing
[[nodiscard]] inline std::vector<std::size_t> pickPeaks(const Eigen::VectorXd& p, double threshold,
                                                        long separation) {
  const std::size_t n = static_cast<std::size_t>(p.size());
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < n; ++i)
    if (p[static_cast<Eigen::Index>(i)] >= threshold) order.push_back(i);
  std::stable_sort(order.begin(), order.end(), [&p](std::size_t a, std::size_t b) {
    return p[static_cast<Eigen::Index>(a)] > p[static_cast<Eigen::Index>(b)];
  });
  std::vector<char> blocked(n, 0);
  std::vector<std::size_t> out;
  for (const std::size_t i : order) {
    if (blocked[i]) continue;
    out.push_back(i);
    const std::size_t b = i > static_cast<std::size_t>(separation) ? i - static_cast<std::size_t>(separation)
                                                                   : 0,
                      e = std::min(n, i + static_cast<std::size_t>(separation) + 1);
    std::fill(blocked.begin() + static_cast<std::ptrdiff_t>(b),
              blocked.begin() + static_cast<std::ptrdiff_t>(e), 1);
  }
  std::sort(out.begin(), out.end());
  return out;
}

namespace detail {
inline long separationSamples(const io::Demonstration& demo, double seconds) {
  const io::ArmTrack& a = demo.arms.front();
  const double dt = (a.time.back() - a.time.front()) / static_cast<double>(a.size() - 1);
  return std::max(1L, std::lround(seconds / dt));
}
inline std::vector<GestureBoundary> peaksToBoundaries(const io::Demonstration& demo, const Eigen::VectorXd& p,
                                                      double threshold, double separation, bool drop_first,
                                                      bool drop_last) {
  std::vector<std::size_t> peaks = pickPeaks(p, threshold, separationSamples(demo, separation));
  if (drop_last && !peaks.empty()) peaks.pop_back();
  if (drop_first && !peaks.empty()) peaks.erase(peaks.begin());
  std::vector<GestureBoundary> out;
  for (const std::size_t i : peaks) out.push_back({i, demo.arms.front().time[i], false});
  return out;
}
}  // namespace detail

/// The gesture boundaries of a two-arm recording by a trained scorer.
/// @param demo as `boundaryFeatures`
/// @param scorer a trained scorer (e.g. `loadBoundaryScorer` of the shipped file)
/// @return boundaries in time order (`gripper` is false: the scorer weighs every kind of evidence)
/// @throws InvalidInput as `boundaryFeatures`, or for a scorer of the wrong size
[[nodiscard]] inline std::vector<GestureBoundary> segmentWithScorer(const io::Demonstration& demo,
                                                                    const BoundaryScorer& scorer) {
  const auto m = static_cast<Eigen::Index>(kBoundaryFeatureCount);
  if (scorer.mean.size() != m || scorer.scale.size() != m || scorer.weights.size() != m)
    throw InvalidInput("boundary scorer", "has " + std::to_string(scorer.weights.size()) +
                                              " weights, needs " + std::to_string(kBoundaryFeatureCount));
  return detail::peaksToBoundaries(demo, scorer.probability(boundaryFeatures(demo)), scorer.threshold,
                                   scorer.min_separation, scorer.drop_first, scorer.drop_last);
}

/// One labelled recording for training and evaluation.
struct LabelledTrial {
  std::string name;                ///< e.g. "Knot_Tying_B001"
  std::string subject;             ///< e.g. "B" (the unit of leave-one-subject-out)
  io::Demonstration demo;          ///< two arms
  std::vector<double> boundaries;  ///< true boundary times [s] (starts of every gesture but the first)
};

/// Settings of `trainBoundaryScorer`.
struct BoundaryTrainingOptions {
  double label_halfwidth = 0.1;      ///< samples within this of a true boundary are positives [s]
  double l2 = 300.0;                 ///< ridge penalty on the weights (not the intercept), summed loss
  int max_iterations = 50;           ///< Newton iterations at most
  double selection_tolerance = 0.5;  ///< threshold and separation maximise the micro F1 at this [s]
  std::vector<double> separations{0.7, 1.0, 1.3, 1.7};  ///< candidate minimum separations [s]
  int threshold_steps = 58;                             ///< thresholds 0.02, 0.03, … (steps of 0.01)
};

/// Micro-averaged counts of a boundary evaluation.
struct BoundaryCounts {
  std::size_t matched = 0;   ///< detected boundaries matched one-to-one to a true one
  std::size_t detected = 0;  ///< detected boundaries
  std::size_t truth = 0;     ///< true boundaries
  /// Precision, recall and F1 of the counts.
  [[nodiscard]] BoundaryScore score() const {
    BoundaryScore s;
    s.precision = detected ? static_cast<double>(matched) / static_cast<double>(detected) : 0.0;
    s.recall = truth ? static_cast<double>(matched) / static_cast<double>(truth) : 0.0;
    s.f1 = s.precision + s.recall > 0.0 ? 2.0 * s.precision * s.recall / (s.precision + s.recall) : 0.0;
    return s;
  }
  /// Adds another evaluation's counts.
  BoundaryCounts& operator+=(const BoundaryCounts& o) {
    matched += o.matched;
    detected += o.detected;
    truth += o.truth;
    return *this;
  }
};

/// The counts of `scoreBoundaries` (maximum one-to-one matching within `tolerance`).
/// @param detected detected times [s]
/// @param truth true times [s]
/// @param tolerance [s]
[[nodiscard]] inline BoundaryCounts countBoundaries(const std::vector<double>& detected,
                                                    const std::vector<double>& truth, double tolerance) {
  BoundaryCounts c;
  c.matched = scoreBoundaries(detected, truth, tolerance).offsets.size();
  c.detected = detected.size();
  c.truth = truth.size();
  return c;
}

/// Trains a boundary scorer on labelled trials.
///
/// The features of all trials are standardised by their pooled mean and standard deviation; the
/// weights minimise the logistic loss summed over all samples plus ½·`l2`·|w|² (Newton's method with
/// a Cholesky solve, from zero, until the largest step is below 1e-10), samples within
/// `label_halfwidth` of a true boundary being positives. The threshold (0.02 … in steps of 0.01),
/// the separation (from `separations`) and whether the first and the last peak of a recording are
/// dropped (the lead-in's end and the last gesture's end) are those of the highest micro F1 at
/// `selection_tolerance` on the training trials themselves (the first best in grid order).
/// Deterministic.
/// @param trials two-arm labelled recordings (at least one true boundary in all)
/// @param options the training settings
/// @throws InvalidInput for no trials, no positive or no negative samples, bad options
[[nodiscard]] inline BoundaryScorer trainBoundaryScorer(const std::vector<LabelledTrial>& trials,
                                                        const BoundaryTrainingOptions& options = {}) {
  if (trials.empty()) throw InvalidInput("training", "needs at least one trial");
  if (!(options.l2 >= 0.0) || !std::isfinite(options.l2) || !(options.label_halfwidth >= 0.0) ||
      !std::isfinite(options.label_halfwidth) || options.max_iterations < 1 || options.separations.empty() ||
      options.threshold_steps < 1 || !(options.selection_tolerance > 0.0) ||
      !std::isfinite(options.selection_tolerance))
    throw InvalidInput("BoundaryTrainingOptions",
                       "needs finite l2 ≥ 0, label_halfwidth ≥ 0, tolerance > 0, "
                       "iterations, thresholds and separations");
  for (const double s : options.separations)
    if (!(s > 0.0) || !std::isfinite(s))
      throw InvalidInput("BoundaryTrainingOptions", "separations must be > 0");
  const auto m = static_cast<Eigen::Index>(kBoundaryFeatureCount);
  std::vector<Eigen::MatrixXd> feats;
  Eigen::Index rows = 0;
  for (const LabelledTrial& t : trials) {
    feats.push_back(boundaryFeatures(t.demo));
    rows += feats.back().rows();
  }
  Eigen::MatrixXd x(rows, m + 1);
  Eigen::VectorXd y = Eigen::VectorXd::Zero(rows);
  Eigen::Index r0 = 0;
  for (std::size_t k = 0; k < trials.size(); ++k) {
    const Eigen::Index nk = feats[k].rows();
    x.block(r0, 0, nk, m) = feats[k];
    const std::vector<double>& time = trials[k].demo.arms.front().time;
    for (Eigen::Index i = 0; i < nk; ++i) {
      for (const double b : trials[k].boundaries)
        if (std::abs(time[static_cast<std::size_t>(i)] - b) <= options.label_halfwidth + 1e-9)
          y[r0 + i] = 1.0;
    }
    r0 += nk;
  }
  const double positives = y.sum();
  if (positives < 1.0 || positives > static_cast<double>(rows) - 1.0)
    throw InvalidInput("training", "needs both boundary and non-boundary samples");
  BoundaryScorer s;
  s.mean = x.leftCols(m).colwise().mean().transpose();
  s.scale.resize(m);
  for (Eigen::Index j = 0; j < m; ++j) {
    const double sd = std::sqrt((x.col(j).array() - s.mean[j]).square().mean());
    s.scale[j] = sd + 1e-9;
    x.col(j) = (x.col(j).array() - s.mean[j]) / s.scale[j];
  }
  x.col(m).setOnes();
  Eigen::VectorXd theta = Eigen::VectorXd::Zero(m + 1);
  Eigen::VectorXd reg = Eigen::VectorXd::Constant(m + 1, options.l2);
  reg[m] = 0.0;
  for (int it = 0; it < options.max_iterations; ++it) {
    const Eigen::VectorXd p = (1.0 / (1.0 + (-(x * theta)).array().exp())).matrix();
    const Eigen::VectorXd wgt = (p.array() * (1.0 - p.array())).matrix();
    Eigen::MatrixXd h = x.transpose() * wgt.asDiagonal() * x;
    h.diagonal() += reg;
    const Eigen::VectorXd grad = x.transpose() * (p - y) + reg.cwiseProduct(theta);
    const Eigen::VectorXd step = h.ldlt().solve(grad);
    theta -= step;
    if (step.cwiseAbs().maxCoeff() < 1e-10) break;
  }
  s.weights = theta.head(m);
  s.bias = theta[m];
  std::vector<Eigen::VectorXd> prob;
  for (const Eigen::MatrixXd& f : feats) prob.push_back(s.probability(f));
  double best = -1.0;
  for (int edges = 0; edges < 4; ++edges) {
    const bool drop_first = (edges & 1) != 0, drop_last = (edges & 2) != 0;
    for (const double sep : options.separations) {
      for (int k = 0; k < options.threshold_steps; ++k) {
        const double thr = static_cast<double>(k + 2) / 100.0;
        BoundaryCounts c;
        for (std::size_t j = 0; j < trials.size(); ++j) {
          std::vector<double> det;
          for (const GestureBoundary& b :
               detail::peaksToBoundaries(trials[j].demo, prob[j], thr, sep, drop_first, drop_last))
            det.push_back(b.time);
          c += countBoundaries(det, trials[j].boundaries, options.selection_tolerance);
        }
        const double f1 = c.score().f1;
        if (f1 > best) {
          best = f1;
          s.threshold = thr;
          s.min_separation = sep;
          s.drop_first = drop_first;
          s.drop_last = drop_last;
        }
      }
    }
  }
  s.trainer = {{"label_halfwidth", options.label_halfwidth},
               {"l2", options.l2},
               {"max_iterations", options.max_iterations},
               {"selection_tolerance", options.selection_tolerance},
               {"separations", options.separations},
               {"threshold_steps", options.threshold_steps},
               {"training_f1", best}};
  std::map<std::string, int> per_subject;
  for (const LabelledTrial& t : trials) ++per_subject[t.subject];
  std::string subjects;
  for (const auto& [name, count] : per_subject) subjects += (subjects.empty() ? "" : ",") + name;
  s.trained_on = std::to_string(trials.size()) + " trials of subjects " + subjects;
  return s;
}

/// The result of a leave-one-subject-out evaluation.
struct LosoResult {
  /// One held-out subject.
  struct Fold {
    std::string subject;          ///< held out
    double threshold = 0.0;       ///< chosen on the other subjects
    double min_separation = 0.0;  ///< chosen on the other subjects [s]
    BoundaryCounts at_half;       ///< counts at ±0.5 s
    BoundaryCounts at_one;        ///< counts at ±1 s
    BoundaryCounts gripper_half;  ///< the gripper-only baseline at ±0.5 s
    BoundaryCounts gripper_one;   ///< the gripper-only baseline at ±1 s
  };
  std::vector<Fold> folds;  ///< in subject order
  /// Micro-averaged counts over all folds: ours at ±0.5 s, ±1 s, the baseline at ±0.5 s, ±1 s.
  [[nodiscard]] BoundaryCounts pooled(int which) const {
    BoundaryCounts c;
    for (const Fold& f : folds)
      c += which == 0 ? f.at_half : which == 1 ? f.at_one : which == 2 ? f.gripper_half : f.gripper_one;
    return c;
  }
};

/// The gripper-only baseline's boundary times (`segmentGestures` without dwells).
/// @param demo the recording
[[nodiscard]] inline std::vector<double> gripperBaseline(const io::Demonstration& demo) {
  GestureOptions o;
  o.use_dwells = false;
  std::vector<double> t;
  for (const GestureBoundary& b : segmentGestures(demo, o)) t.push_back(b.time);
  return t;
}

/// Leave-one-subject-out cross-validation: for each subject, a scorer trained on all other
/// subjects' trials segments the held-out subject's trials.
/// @param trials labelled trials of at least two subjects
/// @param options the training settings of every fold
/// @throws InvalidInput as `trainBoundaryScorer`, or for fewer than two subjects
[[nodiscard]] inline LosoResult evaluateLoso(const std::vector<LabelledTrial>& trials,
                                             const BoundaryTrainingOptions& options = {}) {
  std::map<std::string, int> subjects;
  for (const LabelledTrial& t : trials) ++subjects[t.subject];
  if (subjects.size() < 2) throw InvalidInput("evaluateLoso", "needs trials of at least two subjects");
  LosoResult r;
  for (const auto& [subject, count] : subjects) {
    std::vector<LabelledTrial> train;
    for (const LabelledTrial& t : trials)
      if (t.subject != subject) train.push_back(t);
    const BoundaryScorer s = trainBoundaryScorer(train, options);
    LosoResult::Fold f;
    f.subject = subject;
    f.threshold = s.threshold;
    f.min_separation = s.min_separation;
    for (const LabelledTrial& t : trials) {
      if (t.subject != subject) continue;
      std::vector<double> det;
      for (const GestureBoundary& b : segmentWithScorer(t.demo, s)) det.push_back(b.time);
      const std::vector<double> grip = gripperBaseline(t.demo);
      f.at_half += countBoundaries(det, t.boundaries, 0.5);
      f.at_one += countBoundaries(det, t.boundaries, 1.0);
      f.gripper_half += countBoundaries(grip, t.boundaries, 0.5);
      f.gripper_one += countBoundaries(grip, t.boundaries, 1.0);
    }
    r.folds.push_back(f);
  }
  return r;
}

/// One labelled JIGSAWS trial: both slave arms, true boundaries at the starts of every gesture but
/// the first, time = (frame − 1) / rate.
/// @param f the trial's files (`io::findJigsawsTrials`)
/// @param rate frames per second (30 for JIGSAWS)
/// @throws InvalidInput as the readers (file and line named), or for a file that cannot be opened
[[nodiscard]] inline LabelledTrial loadJigsawsTrial(const io::JigsawsTrialFiles& f, double rate = 30.0) {
  std::ifstream kin(f.kinematics), tr(f.transcription);
  if (!kin) throw InvalidInput(f.kinematics, "cannot open file");
  if (!tr) throw InvalidInput(f.transcription, "cannot open file");
  LabelledTrial t;
  t.name = f.name;
  t.subject = f.subject;
  t.demo = io::readJigsawsKinematics(kin, f.kinematics, rate).slaves();
  const std::vector<io::JigsawsGesture> g = io::readJigsawsTranscription(tr, f.transcription, f.task);
  for (std::size_t i = 1; i < g.size(); ++i)
    t.boundaries.push_back(static_cast<double>(g[i].start - 1) / rate);
  return t;
}

/// The labelled trials of a JIGSAWS task folder (`io::findJigsawsTrials`, `loadJigsawsTrial`).
/// @param dir the task folder
/// @param rate frames per second (30 for JIGSAWS)
/// @throws InvalidInput as `io::findJigsawsTrials` and `loadJigsawsTrial` (the first bad trial)
[[nodiscard]] inline std::vector<LabelledTrial> loadJigsawsTrials(const std::string& dir,
                                                                  double rate = 30.0) {
  std::vector<LabelledTrial> out;
  for (const io::JigsawsTrialFiles& f : io::findJigsawsTrials(dir)) out.push_back(loadJigsawsTrial(f, rate));
  return out;
}

/// The scorer as its parameter file (format `fulcrum.boundary-scorer`, version 1).
/// @param s the scorer
[[nodiscard]] inline nlohmann::json toJson(const BoundaryScorer& s) {
  const auto vec = [](const Eigen::VectorXd& v) {
    return std::vector<double>(v.data(), v.data() + v.size());
  };
  return {{"format", kBoundaryScorerFormat},
          {"version", 1},
          {"features", kBoundaryFeatureSet},
          {"trained_on", s.trained_on},
          {"trainer", s.trainer},
          {"threshold", s.threshold},
          {"min_separation", s.min_separation},
          {"drop_first", s.drop_first},
          {"drop_last", s.drop_last},
          {"bias", s.bias},
          {"mean", vec(s.mean)},
          {"scale", vec(s.scale)},
          {"weights", vec(s.weights)}};
}

/// Reads a boundary scorer parameter file (through `io::JsonDocument`).
/// @param text the file's contents
/// @param name the file's name in error messages
/// @throws InvalidInput "name:line:column: key: …" for malformed JSON, duplicate keys, nesting
///         deeper than kBoundaryScorerMaxDepth, another format, version or feature set, a missing
///         or non-finite number, vectors of the wrong length, a scale ≤ 0, a threshold outside
///         (0, 1) or a separation outside (0, 1e6] s
[[nodiscard]] inline BoundaryScorer parseBoundaryScorer(const std::string& text, const std::string& name) {
  const io::JsonDocument doc(text, name, kBoundaryScorerMaxDepth);
  const io::Json& j = doc.root();
  if (!j.is_object()) doc.fail(j, "", "a boundary scorer file is one JSON object");
  const auto text_of = [&](const char* key) { return doc.string(doc.at(j, key, ""), key); };
  const auto number = [&](const char* key) { return doc.number(doc.at(j, key, ""), key); };
  const auto flag = [&](const char* key) { return doc.boolean(doc.at(j, key, ""), key); };
  const auto vector = [&](const char* key) {
    const io::Json& v = doc.at(j, key, "");
    if (!v.is_array() || v.size() != kBoundaryFeatureCount)
      doc.fail(v, key, "must be an array of " + std::to_string(kBoundaryFeatureCount) + " numbers");
    Eigen::VectorXd out(static_cast<Eigen::Index>(kBoundaryFeatureCount));
    for (std::size_t i = 0; i < kBoundaryFeatureCount; ++i)
      out[static_cast<Eigen::Index>(i)] = doc.number(v[i], std::string(key) + "[" + std::to_string(i) + "]");
    return out;
  };
  if (text_of("format") != kBoundaryScorerFormat)
    doc.fail(doc.at(j, "format", ""), "format", std::string("must be \"") + kBoundaryScorerFormat + "\"");
  (void)doc.integer(doc.at(j, "version", ""), "version", 1, 1);
  if (text_of("features") != kBoundaryFeatureSet)
    doc.fail(doc.at(j, "features", ""), "features", std::string("must be \"") + kBoundaryFeatureSet + "\"");
  BoundaryScorer s;
  s.trained_on = text_of("trained_on");
  if (const io::Json* trainer = io::JsonDocument::find(j, "trainer")) s.trainer = nlohmann::json(*trainer);
  s.threshold = number("threshold");
  s.min_separation = number("min_separation");
  s.drop_first = flag("drop_first");
  s.drop_last = flag("drop_last");
  s.bias = number("bias");
  s.mean = vector("mean");
  s.scale = vector("scale");
  s.weights = vector("weights");
  if (!(s.threshold > 0.0 && s.threshold < 1.0)) doc.fail(doc.at(j, "threshold", ""), "threshold", "must lie in (0, 1)");
  if (!(s.min_separation > 0.0) || s.min_separation > 1e6)
    doc.fail(doc.at(j, "min_separation", ""), "min_separation", "must lie in (0, 1e6] seconds");
  for (Eigen::Index i = 0; i < s.scale.size(); ++i)
    if (!(s.scale[i] > 0.0)) doc.fail(doc.at(j, "scale", "")[static_cast<std::size_t>(i)], "scale[" + std::to_string(i) + "]", "must be positive");
  return s;
}

/// Reads a boundary scorer parameter file from disk.
/// @param path the file
/// @throws InvalidInput as `parseBoundaryScorer`, or when the file cannot be read
[[nodiscard]] inline BoundaryScorer loadBoundaryScorer(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InvalidInput(path, "cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parseBoundaryScorer(ss.str(), path);
}

/// How far two scorers' parameters are apart (a retrained scorer against a shipped file).
struct ScorerDifference {
  /// The discrete choices agree: feature count, threshold, minimum separation, edge rules.
  bool same_choices = false;
  /// The largest difference of the continuous parameters relative to their vector's size: for each of
  /// means, scales and weights max|a_i − b_i| / max(‖a‖∞, ‖b‖∞); for the bias |a − b| / max(|a|, |b|).
  double max_relative = 0.0;
  /// True when the choices agree and the continuous parameters are within `rel_tol`.
  [[nodiscard]] bool within(double rel_tol) const noexcept { return same_choices && max_relative <= rel_tol; }
};

/// Compares two scorers (no allocation). A retrained scorer matches its file to ~1e-15, not bit for bit, on another
/// machine: Eigen's matrix products block by the cache sizes it detects at run time, which changes
/// the order of the sums in the Newton solve.
[[nodiscard]] inline ScorerDifference compareScorers(const BoundaryScorer& a, const BoundaryScorer& b) noexcept {
  ScorerDifference d;
  d.same_choices = a.mean.size() == b.mean.size() && a.scale.size() == b.scale.size() && a.weights.size() == b.weights.size() &&
                   a.threshold == b.threshold && a.min_separation == b.min_separation && a.drop_first == b.drop_first &&
                   a.drop_last == b.drop_last;
  if (!d.same_choices) return d;
  const auto rel = [](const Eigen::VectorXd& x, const Eigen::VectorXd& y) {
    double diff = 0.0, scale = 1e-300;
    for (Eigen::Index i = 0; i < x.size(); ++i) {
      diff = std::max(diff, std::abs(x[i] - y[i]));
      scale = std::max({scale, std::abs(x[i]), std::abs(y[i])});
    }
    return diff / scale;
  };
  d.max_relative = std::max({rel(a.mean, b.mean), rel(a.scale, b.scale), rel(a.weights, b.weights)});
  const double bias_scale = std::max({std::abs(a.bias), std::abs(b.bias), 1e-300});
  d.max_relative = std::max(d.max_relative, std::abs(a.bias - b.bias) / bias_scale);
  return d;
}

}  // namespace fulcrum::skill
