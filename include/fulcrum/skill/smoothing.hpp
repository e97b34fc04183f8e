/// @file
/// Breakpoint-preserving smoothing ([Paper] §3.1.1): a cubic least-squares B-spline with uniform
/// knots and, at every breakpoint (the events), a knot of multiplicity 3 whose control point is fixed
/// to the breakpoint's position. Tremor and noise between breakpoints are averaged away; at a
/// breakpoint the curve passes through the given point and may turn sharply (C⁰ only there), so an
/// edge such as the thread pickup survives. The normal equations are banded (4 basis functions per
/// sample) and solved sparsely with `Eigen::SimplicialLDLT`: O(samples) work, where Eigen's dense
/// `SplineFitting` interpolates every sample at O(n³). Setup-time code.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <unsupported/Eigen/Splines>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/skill/events.hpp"

namespace fulcrum::skill {

/// Settings of the smoothing spline.
struct SmoothingOptions {
  /// Spacing of the uniform knots [s]. A cubic spline on knots h apart passes motion below ~1/(2h)
  /// and averages faster components: 0.1 s keeps minimum-jerk moves of ≥ 0.5 s and removes a 9 Hz
  /// tremor to about a tenth (docs/skill.md).
  double knot_spacing = 0.1;
  /// Weight of the second differences of neighbouring control points (within each piece between
  /// breakpoints), relative to the data term per sample; keeps spans with few samples well posed.
  double penalty = 1e-3;
  /// A breakpoint's position is the mean of the samples in a window of this length [s] on the side
  /// where the tool rests (after a dwell's start, before its end; centred for other events). One
  /// period of a 9 Hz tremor by default, so the tremor averages out. 0: the nearest sample.
  double breakpoint_window = 0.11;
  /// Breakpoints closer than this to each other or to the ends are merged or dropped [s].
  double min_breakpoint_gap = 0.05;
};

/// A smoothed path: a cubic B-spline of time, with the breakpoints it passes through.
class SmoothedPath {
 public:
  using SplineType = Eigen::Spline<double, 3, 3>;  ///< Eigen's cubic spline in 3D

  /// An empty path (assign one from `smoothWithBreakpoints`).
  SmoothedPath() = default;
  /// @param spline the curve (parameter = time [s])
  /// @param breakpoints the breakpoint times [s], increasing
  /// @param breakpoint_positions the fixed positions there [m]
  SmoothedPath(SplineType spline, std::vector<double> breakpoints,
               std::vector<Eigen::Vector3d> breakpoint_positions)
      : spline_(std::move(spline)),
        breakpoints_(std::move(breakpoints)),
        breakpoint_positions_(std::move(breakpoint_positions)) {}

  /// Position at time t [m] (t is clamped to the recording).
  /// @param t time [s]
  [[nodiscard]] Eigen::Vector3d position(double t) const { return spline_(clamp(t)); }
  /// Velocity at time t [m/s] (one-sided at a breakpoint).
  /// @param t time [s]
  [[nodiscard]] Eigen::Vector3d velocity(double t) const { return spline_.derivatives(clamp(t), 1).col(1); }
  /// The breakpoint times [s].
  [[nodiscard]] const std::vector<double>& breakpoints() const noexcept { return breakpoints_; }
  /// The breakpoint positions [m], one per breakpoint.
  [[nodiscard]] const std::vector<Eigen::Vector3d>& breakpointPositions() const noexcept {
    return breakpoint_positions_;
  }
  /// The spline.
  [[nodiscard]] const SplineType& spline() const noexcept { return spline_; }
  /// Start time [s].
  [[nodiscard]] double begin() const { return spline_.knots()(0); }
  /// End time [s].
  [[nodiscard]] double end() const { return spline_.knots()(spline_.knots().size() - 1); }

 private:
  [[nodiscard]] double clamp(double t) const { return std::clamp(t, begin(), end()); }
  SplineType spline_;
  std::vector<double> breakpoints_;
  std::vector<Eigen::Vector3d> breakpoint_positions_;
};

/// A breakpoint: a time at which the smoothed curve passes through the local mean of the samples and
/// may turn sharply.
struct Breakpoint {
  double time = 0.0;  ///< [s]
  /// Where the tool rests, i.e. which samples estimate its position: +1 after (a dwell starts),
  /// −1 before (a dwell ends), 0 both sides.
  int side = 0;
};

/// The breakpoints of an event list: every event, sorted by time, one per time.
/// @param events from `detectEvents`
[[nodiscard]] inline std::vector<Breakpoint> breakpointsOf(const std::vector<Event>& events) {
  std::vector<Breakpoint> b;
  b.reserve(events.size());
  for (const Event& e : events) {
    b.push_back({e.time, e.kind == EventKind::kDwellStart ? 1 : e.kind == EventKind::kDwellEnd ? -1 : 0});
  }
  std::stable_sort(b.begin(), b.end(),
                   [](const Breakpoint& x, const Breakpoint& y) { return x.time < y.time; });
  b.erase(std::unique(b.begin(), b.end(),
                      [](const Breakpoint& x, const Breakpoint& y) { return x.time == y.time; }),
          b.end());
  return b;
}

/// Smooths a sampled path with breakpoints preserved.
/// @param time sample times [s], strictly increasing, ≥ 8 samples
/// @param position positions [m], one per time
/// @param breakpoints where the curve passes through the local mean of the samples and may turn
///        sharply; outside the recording or closer than `min_breakpoint_gap` to another one or to an
///        end they are dropped
/// @param options knot spacing, penalty, windows
/// @throws InvalidInput for columns of different lengths, too few samples, non-increasing or
///         non-finite times or positions, or non-positive options
[[nodiscard]] inline SmoothedPath smoothWithBreakpoints(const std::vector<double>& time,
                                                        const std::vector<Eigen::Vector3d>& position,
                                                        std::vector<Breakpoint> breakpoints,
                                                        const SmoothingOptions& options = {}) {
  const std::size_t n = time.size();
  if (position.size() != n) throw InvalidInput("position", "needs one sample per time");
  if (n < 8) throw InvalidInput("smoothing", "needs at least 8 samples");
  if (!(options.knot_spacing > 0.0) || !std::isfinite(options.knot_spacing))
    throw InvalidInput("knot_spacing", "must be positive and finite");
  if (!(options.penalty >= 0.0) || !(options.breakpoint_window >= 0.0) ||
      !(options.min_breakpoint_gap >= 0.0))
    throw InvalidInput("smoothing options", "penalty and windows must be non-negative");
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(time[i]) || !position[i].allFinite())
      throw InvalidInput("sample " + std::to_string(i), "is not finite");
    if (i > 0 && !(time[i] > time[i - 1]))
      throw InvalidInput("sample " + std::to_string(i), "time does not increase");
  }
  const double t0 = time.front(), t1 = time.back();
  // Breakpoints: inside, apart.
  std::stable_sort(breakpoints.begin(), breakpoints.end(),
                   [](const Breakpoint& x, const Breakpoint& y) { return x.time < y.time; });
  std::vector<double> bp;
  std::vector<int> bp_side;
  for (const Breakpoint& b : breakpoints) {
    const double t = b.time;
    if (!std::isfinite(t) || t - t0 < options.min_breakpoint_gap || t1 - t < options.min_breakpoint_gap)
      continue;
    if (!bp.empty() && t - bp.back() < options.min_breakpoint_gap) continue;
    bp.push_back(t);
    bp_side.push_back(b.side);
  }
  // Knots: clamped ends, uniform interior knots not too close to a breakpoint, triple breakpoints.
  const double h = options.knot_spacing;
  std::vector<double> knots(4, t0);
  const auto spans = static_cast<std::size_t>(std::max(1.0, std::round((t1 - t0) / h)));
  const double step = (t1 - t0) / static_cast<double>(spans);
  std::size_t near_bp = 0;
  for (std::size_t k = 1; k < spans; ++k) {
    const double u = t0 + step * static_cast<double>(k);
    while (near_bp < bp.size() && bp[near_bp] < u - 0.3 * step) ++near_bp;
    if (near_bp < bp.size() && bp[near_bp] <= u + 0.3 * step) continue;  // the breakpoint takes its place
    knots.push_back(u);
  }
  for (double b : bp) knots.insert(knots.end(), 3, b);
  std::sort(knots.begin(), knots.end());
  for (int i = 0; i < 4; ++i) knots.push_back(t1);
  const auto m = static_cast<Eigen::Index>(knots.size() - 4);  // control points
  Eigen::Array<double, 1, Eigen::Dynamic> kv(static_cast<Eigen::Index>(knots.size()));
  for (std::size_t i = 0; i < knots.size(); ++i) kv(static_cast<Eigen::Index>(i)) = knots[i];

  // Fixed control points: the one that carries the curve at each triple knot.
  std::vector<Eigen::Index> fixed_index(static_cast<std::size_t>(m), -1);
  std::vector<Eigen::Vector3d> bp_pos;
  Eigen::Matrix<double, Eigen::Dynamic, 3> fixed_value = Eigen::Matrix<double, Eigen::Dynamic, 3>::Zero(m, 3);
  for (std::size_t q = 0; q < bp.size(); ++q) {
    const double b = bp[q], w = options.breakpoint_window;
    // Local mean of the samples in the window on the resting side (at least the nearest sample).
    const double from = bp_side[q] > 0 ? b : bp_side[q] < 0 ? b - w : b - 0.5 * w;
    const auto lo = std::lower_bound(time.begin(), time.end(), from - 1e-12);
    const auto hi = std::upper_bound(time.begin(), time.end(), from + w + 1e-12);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    if (lo < hi) {
      for (auto it = lo; it != hi; ++it) mean += position[static_cast<std::size_t>(it - time.begin())];
      mean /= static_cast<double>(hi - lo);
    } else {
      const auto near = std::min<std::size_t>(static_cast<std::size_t>(lo - time.begin()), n - 1);
      mean = position[near];
    }
    const Eigen::Index span = SmoothedPath::SplineType::Span(b, 3, kv);
    const auto basis = SmoothedPath::SplineType::BasisFunctions(b, 3, kv);
    Eigen::Index j = 0;
    basis.maxCoeff(&j);
    const Eigen::Index c = span - 3 + j;
    fixed_index[static_cast<std::size_t>(c)] = 0;
    fixed_value.row(c) = mean.transpose();
    bp_pos.push_back(mean);
  }
  // The normal equations BᵀB + λDᵀD, banded (half-bandwidth 3): band(i, d) = N(i, i + d).
  Eigen::Matrix<double, Eigen::Dynamic, 4> band = Eigen::Matrix<double, Eigen::Dynamic, 4>::Zero(m, 4);
  Eigen::Matrix<double, Eigen::Dynamic, 3> bty = Eigen::Matrix<double, Eigen::Dynamic, 3>::Zero(m, 3);
  Eigen::Index span = 3;
  for (std::size_t s = 0; s < n; ++s) {
    const double u = time[s];
    while (span + 1 < m && kv(span + 1) <= u) ++span;  // kv(span) ≤ u < kv(span + 1), samples in order
    const auto basis = SmoothedPath::SplineType::BasisFunctions(u, 3, kv);
    const Eigen::Index first = span - 3;
    for (int a = 0; a < 4; ++a) {
      bty.row(first + a) += basis(a) * position[s].transpose();
      for (int b = a; b < 4; ++b) band(first + a, b - a) += basis(a) * basis(b);
    }
  }
  // Second differences c_{i-1} − 2c_i + c_{i+1} (none centred on a breakpoint's fixed point).
  const double lambda = options.penalty * static_cast<double>(n) / static_cast<double>(m);
  for (Eigen::Index i = 1; i + 1 < m; ++i) {
    if (fixed_index[static_cast<std::size_t>(i)] >= 0) continue;
    const double w[3] = {1.0, -2.0, 1.0};
    for (int a = 0; a < 3; ++a)
      for (int b = a; b < 3; ++b) band(i - 1 + a, b - a) += lambda * w[a] * w[b];
  }
  // Free unknowns; the fixed control points move to the right-hand side.
  std::vector<Eigen::Index> unknown(static_cast<std::size_t>(m), -1);
  Eigen::Index nu = 0;
  for (Eigen::Index c = 0; c < m; ++c)
    if (fixed_index[static_cast<std::size_t>(c)] < 0) unknown[static_cast<std::size_t>(c)] = nu++;
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(static_cast<std::size_t>(m) * 4);
  Eigen::Matrix<double, Eigen::Dynamic, 3> rhs(nu, 3);
  for (Eigen::Index i = 0; i < m; ++i) {
    const Eigen::Index ui = unknown[static_cast<std::size_t>(i)];
    if (ui >= 0) rhs.row(ui) = bty.row(i);
  }
  for (Eigen::Index i = 0; i < m; ++i) {
    for (Eigen::Index d = 0; d < 4 && i + d < m; ++d) {
      const double v = band(i, d);
      if (v == 0.0) continue;
      const Eigen::Index j = i + d;
      const Eigen::Index ui = unknown[static_cast<std::size_t>(i)], uj = unknown[static_cast<std::size_t>(j)];
      if (ui >= 0 && uj >= 0) {
        trip.emplace_back(std::max(ui, uj), std::min(ui, uj), v);  // lower triangle
      } else if (ui >= 0) {
        rhs.row(ui) -= v * fixed_value.row(j);
      } else if (uj >= 0) {
        rhs.row(uj) -= v * fixed_value.row(i);
      }
    }
  }
  Eigen::SparseMatrix<double> N(nu, nu);
  N.setFromTriplets(trip.begin(), trip.end());
  const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower> ldlt(N);
  if (ldlt.info() != Eigen::Success) throw InvalidInput("smoothing", "the least-squares system is singular");
  const Eigen::Matrix<double, Eigen::Dynamic, 3> sol = ldlt.solve(rhs);
  Eigen::Matrix<double, 3, Eigen::Dynamic> ctrl(3, m);
  for (Eigen::Index c = 0; c < m; ++c) {
    const Eigen::Index u = unknown[static_cast<std::size_t>(c)];
    ctrl.col(c) =
        u >= 0 ? Eigen::Vector3d(sol.row(u).transpose()) : Eigen::Vector3d(fixed_value.row(c).transpose());
  }
  if (!ctrl.allFinite()) throw InvalidInput("smoothing", "the least-squares system is singular");
  return {SmoothedPath::SplineType(kv, ctrl), std::move(bp), std::move(bp_pos)};
}

}  // namespace fulcrum::skill
