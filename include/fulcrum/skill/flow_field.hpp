/// @file
/// Re-targeting of a demonstrated planar path to a new start, goal and obstacles in its plane — the
/// role the fluid simulation of [Paper] ref. [16] plays in its general knowledge base. The path is
/// first mapped by the similarity that takes its ends to the new ones (`retargetSimilarity`, the
/// plain affine re-targeting); `retargetFlowField` then follows that reference through a flow field
/// x′ = M(x)·(r′(τ) + k·(r(τ) − x)) in which every circular obstacle modulates the velocity as the
/// potential (harmonic) flow around a cylinder does: normal eigenvalue 1 − 1/Γ, tangential 1 + 1/Γ
/// with Γ = (|x − c| / R)², so the normal velocity vanishes on the boundary and no streamline enters
/// it, while far from obstacles M = I and the demonstrated shape is kept. Setup-time code.
#pragma once

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "fulcrum/core/invalid_input.hpp"

namespace fulcrum::skill {

/// A circular obstacle in the plane of a path.
struct CircleObstacle {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  ///< [m]
  double radius = 0.0;                               ///< [m], > 0
};

/// Settings of the flow-field re-targeting.
struct FlowFieldOptions {
  double gain = 10.0;            ///< attraction k to the reference path [1/s of normalised time]
  double margin = 1.0e-3;        ///< added to every obstacle's radius [m]
  int steps_per_point = 40;      ///< integration steps (RK4) per demonstrated point
  double spacing = 0.25e-3;      ///< the output keeps a point whenever the path has moved this far [m]
  int max_settle_steps = 20000;  ///< after the reference ends: steps to converge to the goal
};

/// A re-targeted planar path.
struct PlanarPath {
  std::vector<Eigen::Vector2d> points;  ///< first = start, last = goal [m]
  /// Smallest distance of the path to an obstacle boundary [m] (negative: it enters one;
  /// +∞ without obstacles).
  double clearance = std::numeric_limits<double>::infinity();
};

namespace detail {

inline void checkPath2(const std::vector<Eigen::Vector2d>& demo, const Eigen::Vector2d& start,
                       const Eigen::Vector2d& goal) {
  if (demo.size() < 2) throw InvalidInput("planar path", "needs at least two points");
  for (const Eigen::Vector2d& p : demo)
    if (!p.allFinite()) throw InvalidInput("planar path", "a point is not finite");
  if (!start.allFinite() || !goal.allFinite())
    throw InvalidInput("planar re-targeting", "start or goal not finite");
  if (!((demo.back() - demo.front()).norm() > 1e-9))
    throw InvalidInput("planar path", "start and end coincide: a similarity cannot place it");
  if (!((goal - start).norm() > 1e-9)) throw InvalidInput("planar re-targeting", "start and goal coincide");
}

inline double clearanceOf(const std::vector<Eigen::Vector2d>& pts,
                          const std::vector<CircleObstacle>& obstacles) {
  double c = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < pts.size(); ++i) {
    for (const CircleObstacle& o : obstacles) {
      c = std::min(c, (pts[i] - o.centre).norm() - o.radius);
      if (i == 0) continue;  // the segment's closest point too
      const Eigen::Vector2d a = pts[i - 1], d = pts[i] - a;
      const double s =
          d.squaredNorm() > 0.0 ? std::clamp((o.centre - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
      c = std::min(c, (a + s * d - o.centre).norm() - o.radius);
    }
  }
  return c;
}

}  // namespace detail

/// The plain re-targeting: the similarity of the plane (rotation, uniform scale, translation) that
/// maps the demonstrated ends onto `start` and `goal`, applied to every point.
/// @param demo the demonstrated path (≥ 2 points, distinct ends) [m]
/// @param start new start [m]
/// @param goal new goal [m]
/// @param obstacles only for the reported clearance
/// @throws InvalidInput for fewer than two points, non-finite values or coinciding ends
[[nodiscard]] inline PlanarPath retargetSimilarity(const std::vector<Eigen::Vector2d>& demo,
                                                   const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                                                   const std::vector<CircleObstacle>& obstacles = {}) {
  detail::checkPath2(demo, start, goal);
  using C = std::complex<double>;
  const C a(demo.front().x(), demo.front().y()), b(demo.back().x(), demo.back().y());
  const C s(start.x(), start.y()), g(goal.x(), goal.y());
  const C k = (g - s) / (b - a);  // rotation and scale as one complex factor
  PlanarPath out;
  out.points.reserve(demo.size());
  for (const Eigen::Vector2d& p : demo) {
    const C z = s + k * (C(p.x(), p.y()) - a);
    out.points.emplace_back(z.real(), z.imag());
  }
  out.points.front() = start;
  out.points.back() = goal;
  out.clearance = detail::clearanceOf(out.points, obstacles);
  return out;
}

/// The flow-field re-targeting: the similarity-mapped path as the reference of a potential-flow field
/// around the obstacles (see the file comment), integrated by RK4 from `start`, then settled onto
/// `goal`. Without obstacles the result follows the similarity-mapped path (to the integration's
/// accuracy).
/// @param demo the demonstrated path (≥ 2 points, distinct ends) [m]
/// @param start new start [m], outside every obstacle (+ margin)
/// @param goal new goal [m], outside every obstacle (+ margin)
/// @param obstacles circles in the plane
/// @param options gain, margin, steps
/// @throws InvalidInput as `retargetSimilarity`, for a non-positive radius, or a start or goal inside
///         an obstacle
[[nodiscard]] inline PlanarPath retargetFlowField(const std::vector<Eigen::Vector2d>& demo,
                                                  const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                                                  const std::vector<CircleObstacle>& obstacles,
                                                  const FlowFieldOptions& options = {}) {
  const PlanarPath ref = retargetSimilarity(demo, start, goal);
  std::vector<CircleObstacle> obs = obstacles;
  for (std::size_t i = 0; i < obs.size(); ++i) {
    if (!(obs[i].radius > 0.0) || !obs[i].centre.allFinite())
      throw InvalidInput("obstacle " + std::to_string(i), "needs a finite centre and a positive radius");
    obs[i].radius += options.margin;
    if ((start - obs[i].centre).norm() <= obs[i].radius || (goal - obs[i].centre).norm() <= obs[i].radius)
      throw InvalidInput("obstacle " + std::to_string(i), "contains the start or the goal");
  }
  if (!(options.gain > 0.0) || options.steps_per_point < 1 || !(options.spacing > 0.0))
    throw InvalidInput("FlowFieldOptions", "gain, steps and spacing must be positive");
  const std::vector<Eigen::Vector2d>& r = ref.points;
  const auto segments = static_cast<double>(r.size() - 1);
  // Reference position and velocity at normalised time τ ∈ [0, 1] (piecewise linear).
  const auto reference = [&](double tau, Eigen::Vector2d& pos, Eigen::Vector2d& vel) {
    if (tau >= 1.0) {
      pos = r.back();
      vel.setZero();
      return;
    }
    const double u = std::max(0.0, tau) * segments;
    const auto i = std::min(static_cast<std::size_t>(u), r.size() - 2);
    pos = r[i] + (u - static_cast<double>(i)) * (r[i + 1] - r[i]);
    vel = segments * (r[i + 1] - r[i]);
  };
  const auto field = [&](double tau, const Eigen::Vector2d& x) {
    Eigen::Vector2d pos, vel;
    reference(tau, pos, vel);
    Eigen::Vector2d f = vel + options.gain * (pos - x);
    for (const CircleObstacle& o : obs) {
      const Eigen::Vector2d d = x - o.centre;
      const double dist = d.norm();
      if (!(dist > 0.0)) continue;
      const Eigen::Vector2d n = d / dist, t(-n.y(), n.x());
      double fn = f.dot(n), ft = f.dot(t);
      if (fn >= 0.0) continue;  // moving away: no modulation (no wake behind the obstacle)
      const double gamma_inv = std::min(1.0, std::pow(o.radius / dist, 2));
      if (std::abs(ft) < 1e-12 * f.norm()) ft = 1e-6 * f.norm();  // the stagnation point: pick a side
      fn *= 1.0 - gamma_inv;
      ft *= 1.0 + gamma_inv;
      f = fn * n + ft * t;
    }
    return f;
  };
  PlanarPath out;
  const int steps = options.steps_per_point * static_cast<int>(r.size() - 1);
  const double h = 1.0 / steps;
  Eigen::Vector2d x = start;
  out.points.push_back(x);
  const auto rk4 = [&](double tau) {
    const Eigen::Vector2d k1 = field(tau, x);
    const Eigen::Vector2d k2 = field(tau + 0.5 * h, x + 0.5 * h * k1);
    const Eigen::Vector2d k3 = field(tau + 0.5 * h, x + 0.5 * h * k2);
    const Eigen::Vector2d k4 = field(tau + h, x + h * k3);
    x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  };
  const auto keep = [&] {
    if ((x - out.points.back()).norm() >= options.spacing) out.points.push_back(x);
  };
  for (int k = 0; k < steps; ++k) {
    rk4(k * h);
    keep();
  }
  // Settle onto the goal (the field is then k·(goal − x), modulated).
  const double close = 1e-6 * std::max(1.0, (goal - start).norm());
  for (int k = 0; k < options.max_settle_steps && (x - goal).norm() > close; ++k) {
    rk4(1.0);
    keep();
  }
  // The goal exactly (replacing a kept point too close to it: the spline needs distinct waypoints).
  if (out.points.size() > 1 && (out.points.back() - goal).norm() < 0.5 * options.spacing)
    out.points.pop_back();
  out.points.push_back(goal);
  out.clearance = detail::clearanceOf(out.points, obstacles);
  return out;
}

}  // namespace fulcrum::skill
