/// @file
/// Cut geometry: the exact volume of a tetrahedron on either side of a plane (closed form and by
/// clipping), and the cut surface swept by a blade with signed distances and element classification.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/fem/mesh.hpp"

namespace fulcrum::fem {

namespace detail {

/// The nodes of a tetrahedron on the positive side of d (d > 0) and the others, in node order.
struct SignSplit {
  std::array<int, 4> pos{};  ///< nodes with d > 0 (first np entries)
  std::array<int, 4> neg{};  ///< nodes with d ≤ 0 (first nn entries)
  int np = 0;                ///< count of positive nodes
  int nn = 0;                ///< count of non-positive nodes
  /// @param d nodal values
  explicit SignSplit(const Eigen::Vector4d& d) noexcept {
    for (int i = 0; i < 4; ++i) {
      if (d(i) > 0.0) {
        pos[static_cast<std::size_t>(np++)] = i;
      } else {
        neg[static_cast<std::size_t>(nn++)] = i;
      }
    }
  }
};

}  // namespace detail

/// The fraction of a tetrahedron's volume where the linear interpolant of the nodal values `d` is
/// positive, in closed form. With k nodes positive: 0 (k = 0), d₀³/∏(d₀ − d_j) (k = 1), the
/// cancellation-free 2–2 form [a²b² + (c+e)ab(a+b) + ce(a²+ab+b²)] / ((a+c)(a+e)(b+c)(b+e)) with
/// a, b the positive and c, e the negated non-positive values (k = 2), the complement of the k = 1 form
/// (k = 3), 1 (k = 4). Always finite and in [0, 1]; a value of exactly 0 counts as negative.
/// @param d signed distances of the four nodes to the cut plane [m] (any common scale)
[[nodiscard]] inline double positiveVolumeFraction(const Eigen::Vector4d& d) noexcept {
  if (!d.allFinite()) return 0.0;
  const detail::SignSplit split(d);
  const int np = split.np;
  std::array<double, 4> pos{}, neg{};  // positive values; negated non-positive values (≥ 0)
  for (int k = 0; k < split.np; ++k) pos[static_cast<std::size_t>(k)] = d(split.pos[static_cast<std::size_t>(k)]);
  for (int k = 0; k < split.nn; ++k) neg[static_cast<std::size_t>(k)] = -d(split.neg[static_cast<std::size_t>(k)]);
  const auto corner = [](double a, double b, double c, double e) {  // a > 0 alone against b, c, e ≥ 0
    const double r = a / (a + b) * (a / (a + c)) * (a / (a + e));
    return std::clamp(r, 0.0, 1.0);
  };
  switch (np) {
    case 0: return 0.0;
    case 1: return corner(pos[0], neg[0], neg[1], neg[2]);
    case 3: return neg[0] > 0.0 ? 1.0 - corner(neg[0], pos[0], pos[1], pos[2]) : 1.0;
    case 4: return 1.0;
    default: break;
  }
  const double a = pos[0], b = pos[1], c = neg[0], e = neg[1];
  const double num = a * a * b * b + (c + e) * a * b * (a + b) + c * e * (a * a + a * b + b * b);
  const double den = (a + c) * (a + e) * (b + c) * (b + e);
  return std::clamp(num / den, 0.0, 1.0);
}

/// The volume of the part of tetrahedron x where the linear interpolant of `d` is positive, by
/// clipping: the positive piece is built explicitly (a tetrahedron, the complement of one, or a
/// wedge split into three tetrahedra) and its volume summed. An independent check of
/// `positiveVolumeFraction`.
/// @param x the four vertices [m]
/// @param d nodal signed distances
/// @return volume [m³] ≥ 0
[[nodiscard]] inline double clippedPositiveVolume(const std::array<Eigen::Vector3d, 4>& x, const Eigen::Vector4d& d) noexcept {
  const detail::SignSplit split(d);
  const std::array<int, 4>&p = split.pos, &n = split.neg;
  const int np = split.np;
  const auto cross = [&](int i, int j) -> Eigen::Vector3d {  // the zero of the interpolant on edge (i, j)
    const double t = d(i) / (d(i) - d(j));
    return x[static_cast<std::size_t>(i)] + t * (x[static_cast<std::size_t>(j)] - x[static_cast<std::size_t>(i)]);
  };
  const auto vol = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, const Eigen::Vector3d& e) {
    return std::abs(signedVolume(a, b, c, e));
  };
  const double V = vol(x[0], x[1], x[2], x[3]);
  if (np == 0) return 0.0;
  if (np == 4) return V;
  if (np == 1) {
    const int a = p[0];
    return vol(x[static_cast<std::size_t>(a)], cross(a, n[0]), cross(a, n[1]), cross(a, n[2]));
  }
  if (np == 3) {
    const int a = n[0];
    if (!(d(a) < 0.0)) return V;
    return V - vol(x[static_cast<std::size_t>(a)], cross(a, p[0]), cross(a, p[1]), cross(a, p[2]));
  }
  // Wedge: bottom (p0, p0n0, p0n1), top (p1, p1n0, p1n1), lateral edges p0–p1, p0n0–p1n0, p0n1–p1n1.
  const Eigen::Vector3d v0 = x[static_cast<std::size_t>(p[0])], v1 = cross(p[0], n[0]), v2 = cross(p[0], n[1]);
  const Eigen::Vector3d v3 = x[static_cast<std::size_t>(p[1])], v4 = cross(p[1], n[0]), v5 = cross(p[1], n[1]);
  return vol(v0, v1, v2, v3) + vol(v1, v2, v3, v4) + vol(v2, v3, v4, v5);
}

/// The part of tetrahedron x where the interpolant of `d` is positive (`positive` = true) or
/// negative, as tetrahedra: none, one (a corner), three (a wedge, or the prism left when a corner is
/// removed), or the whole. For output (VTU) and tests; allocates.
/// @param x the four vertices [m]
/// @param d nodal signed distances
/// @param positive which side
[[nodiscard]] inline std::vector<std::array<Eigen::Vector3d, 4>> clipTetrahedra(const std::array<Eigen::Vector3d, 4>& x,
                                                                             const Eigen::Vector4d& d, bool positive) {
  const Eigen::Vector4d s = positive ? d : Eigen::Vector4d(-d);
  const detail::SignSplit split(s);
  const std::array<int, 4>&p = split.pos, &n = split.neg;
  const int np = split.np;
  const auto cross = [&](int i, int j) -> Eigen::Vector3d {
    const double t = s(i) / (s(i) - s(j));
    return x[static_cast<std::size_t>(i)] + t * (x[static_cast<std::size_t>(j)] - x[static_cast<std::size_t>(i)]);
  };
  const auto X = [&](int i) { return x[static_cast<std::size_t>(i)]; };
  std::vector<std::array<Eigen::Vector3d, 4>> out;
  if (np == 4) {
    out.push_back(x);
  } else if (np == 1) {
    out.push_back({X(p[0]), cross(p[0], n[0]), cross(p[0], n[1]), cross(p[0], n[2])});
  } else if (np == 2) {
    const Eigen::Vector3d v1 = cross(p[0], n[0]), v2 = cross(p[0], n[1]), v4 = cross(p[1], n[0]), v5 = cross(p[1], n[1]);
    out.push_back({X(p[0]), v1, v2, X(p[1])});
    out.push_back({v1, v2, X(p[1]), v4});
    out.push_back({v2, X(p[1]), v4, v5});
  } else if (np == 3) {
    // The tetrahedron minus the corner at n0: a prism (the three positive vertices and the three crossings).
    const Eigen::Vector3d c0 = cross(p[0], n[0]), c1 = cross(p[1], n[0]), c2 = cross(p[2], n[0]);
    out.push_back({X(p[0]), X(p[1]), X(p[2]), c0});
    out.push_back({X(p[1]), X(p[2]), c0, c1});
    out.push_back({X(p[2]), c0, c1, c2});
  }
  return out;
}

/// How a cut surface meets an element.
enum class CutKind {
  kUncut,  ///< the surface does not separate the element
  kCut,    ///< fully cut: the element's whole cross-section with the cut lies on the surface
  kFront,  ///< partially cut: the crack front (blade edge or sweep boundary) passes through it
};

/// The surface swept by a straight blade edge: consecutive blade segments (tip, heel) bound
/// quadrilaterals, each split into two triangles with consistently oriented normals. Signed distance
/// of a point: (x − q)·n with q the nearest surface point and n the normal of its triangle, which is
/// exactly the plane's signed distance for a planar sweep.
class CutSurface {
 public:
  /// Appends a blade position: the blade's cutting edge from `tip` (inside the tissue) to `heel`
  /// [m]. The first call only records it; each later call adds the strip swept since the previous one.
  /// @throws InvalidInput ("blade segment k") for non-finite or zero-length segments, or when the blade
  ///         did not move
  void addBladeSegment(const Eigen::Vector3d& tip, const Eigen::Vector3d& heel) {
    const std::string item = "blade segment " + std::to_string(tips_.size());
    if (!tip.allFinite() || !heel.allFinite()) throw InvalidInput(item, "non-finite point");
    if (!((heel - tip).norm() > 1e-12)) throw InvalidInput(item, "zero length");
    if (!tips_.empty()) {
      const Eigen::Vector3d &t0 = tips_.back(), &h0 = heels_.back();
      const Eigen::Vector3d n1 = (heel - tip).cross(t0 - tip), n2 = (heel - t0).cross(h0 - t0);
      if (!(n1.norm() + n2.norm() > 1e-18)) throw InvalidInput(item, "the blade did not sweep any area since the previous segment");
      addTriangle(t0, h0, tip);
      addTriangle(h0, heel, tip);
    }
    tips_.push_back(tip);
    heels_.push_back(heel);
  }

  /// Number of triangles.
  [[nodiscard]] int triangleCount() const noexcept { return static_cast<int>(tri_.size()); }
  /// Number of blade segments recorded.
  [[nodiscard]] int segmentCount() const noexcept { return static_cast<int>(tips_.size()); }
  /// Blade segment k: (tip, heel) [m].
  [[nodiscard]] std::pair<Eigen::Vector3d, Eigen::Vector3d> segment(int k) const {
    return {tips_.at(static_cast<std::size_t>(k)), heels_.at(static_cast<std::size_t>(k))};
  }

  /// Signed distance of `x` to the surface [m], and the unsigned distance to the nearest surface point
  /// in `dist` (may be nullptr). An empty surface gives +∞.
  [[nodiscard]] double signedDistance(const Eigen::Vector3d& x, double* dist = nullptr) const noexcept {
    double best = std::numeric_limits<double>::infinity(), sd = best;
    for (const Triangle& t : tri_) {
      const Eigen::Vector3d q = closestPoint(t, x);
      const double dd = (x - q).squaredNorm();
      if (dd < best) {
        best = dd;
        sd = (x - q).dot(t.n);
      }
    }
    if (dist != nullptr) *dist = std::sqrt(best);
    return sd;
  }

  /// How the surface meets a tetrahedron: fully cut when every edge crossing of the zero level set
  /// lies on the surface and no boundary edge of the sweep passes through it; front when the sweep's
  /// boundary passes through it or only some crossings lie on the surface. A node with φ = 0 counts
  /// as negative: a tetrahedron on the positive side that touches the surface only at such nodes is
  /// fully cut (its positive fraction is 1).
  /// @param x the four vertices [m]
  /// @param phi their signed distances [m]
  /// @param tol distance below which an edge crossing counts as on the surface [m]
  [[nodiscard]] CutKind classify(const std::array<Eigen::Vector3d, 4>& x, const Eigen::Vector4d& phi, double tol) const noexcept {
    if (tri_.empty()) return CutKind::kUncut;
    bool any_pos = false, any_neg = false;
    for (int i = 0; i < 4; ++i) {
      any_pos = any_pos || phi(i) > 0.0;
      any_neg = any_neg || phi(i) < 0.0;
    }
    int on = 0, off = 0;
    if (any_pos && any_neg) {
      for (int i = 0; i < 4; ++i) {
        for (int j = i + 1; j < 4; ++j) {
          if ((phi(i) > 0.0) == (phi(j) > 0.0)) continue;
          const double t = phi(i) / (phi(i) - phi(j));
          const Eigen::Vector3d c = x[static_cast<std::size_t>(i)] + t * (x[static_cast<std::size_t>(j)] - x[static_cast<std::size_t>(i)]);
          double dist = 0.0;
          (void)signedDistance(c, &dist);
          (dist <= tol ? on : off) += 1;
        }
      }
    } else if (any_pos) {
      // Positive side, touching the zero level set at nodes (a value of exactly 0 counts as negative,
      // H_i = 0): on the surface this element lies across the cut from those nodes, so it is cut with
      // fraction 1 — their enriched functions H − H_i = 1 must reach it, or it bonds the two sides.
      for (int i = 0; i < 4; ++i) {
        if (phi(i) != 0.0) continue;
        double dist = 0.0;
        (void)signedDistance(x[static_cast<std::size_t>(i)], &dist);
        (dist <= tol ? on : off) += 1;
      }
      if (off > 0) on = 0;  // touching the plane beyond the surface's edge: not cut
    }
    if (on > 0 && off == 0 && !boundaryCrosses(x)) return CutKind::kCut;
    if (on > 0 || boundaryCrosses(x)) return CutKind::kFront;
    return CutKind::kUncut;
  }

  /// Bounding box of blade segments `first`… (all by default), inflated by `margin` [m] (empty box
  /// for an empty surface).
  [[nodiscard]] Eigen::AlignedBox3d bounds(double margin, int first = 0) const noexcept {
    Eigen::AlignedBox3d box;
    for (std::size_t k = static_cast<std::size_t>(std::max(first, 0)); k < tips_.size(); ++k) {
      box.extend(tips_[k]);
      box.extend(heels_[k]);
    }
    if (!box.isEmpty()) {
      box.min().array() -= margin;
      box.max().array() += margin;
    }
    return box;
  }

 private:
  struct Triangle {
    Eigen::Vector3d a, b, c, n;
  };

  void addTriangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (!(n.norm() > 1e-300)) return;  // a degenerate half of a strip (blade moved along itself)
    tri_.push_back({a, b, c, n.normalized()});
  }

  // Ericson, Real-Time Collision Detection §5.1.5.
  static Eigen::Vector3d closestPoint(const Triangle& t, const Eigen::Vector3d& p) noexcept {
    const Eigen::Vector3d ab = t.b - t.a, ac = t.c - t.a, ap = p - t.a;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    if (d1 <= 0.0 && d2 <= 0.0) return t.a;
    const Eigen::Vector3d bp = p - t.b;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp);
    if (d3 >= 0.0 && d4 <= d3) return t.b;
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return t.a + d1 / (d1 - d3) * ab;
    const Eigen::Vector3d cp = p - t.c;
    const double d5 = ab.dot(cp), d6 = ac.dot(cp);
    if (d6 >= 0.0 && d5 <= d6) return t.c;
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return t.a + d2 / (d2 - d6) * ac;
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) return t.b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (t.c - t.b);
    const double denom = 1.0 / (va + vb + vc);
    return t.a + ab * (vb * denom) + ac * (vc * denom);
  }

  // Does the segment (p, q) pass through the (closed) tetrahedron? Clip the parameter range against
  // the four face half-spaces.
  static bool segmentHitsTet(const std::array<Eigen::Vector3d, 4>& x, const Eigen::Vector3d& p, const Eigen::Vector3d& q) noexcept {
    double t0 = 0.0, t1 = 1.0;
    for (int f = 0; f < 4; ++f) {
      const Eigen::Vector3d &a = x[static_cast<std::size_t>((f + 1) % 4)], &b = x[static_cast<std::size_t>((f + 2) % 4)],
                            &c = x[static_cast<std::size_t>((f + 3) % 4)];
      Eigen::Vector3d n = (b - a).cross(c - a);
      if (n.dot(x[static_cast<std::size_t>(f)] - a) < 0.0) n = -n;  // inward
      const double sp = n.dot(p - a), sq = n.dot(q - a);
      if (sp < 0.0 && sq < 0.0) return false;
      if (sp < 0.0 || sq < 0.0) {
        const double t = sp / (sp - sq);
        if (sp < 0.0) {
          t0 = std::max(t0, t);
        } else {
          t1 = std::min(t1, t);
        }
        if (t0 > t1) return false;
      }
    }
    return true;
  }

  // The crack front: the tip path, the heel path, the first and the last blade segment.
  [[nodiscard]] bool boundaryCrosses(const std::array<Eigen::Vector3d, 4>& x) const noexcept {
    const std::size_t k = tips_.size();
    if (k < 2) return false;
    if (segmentHitsTet(x, tips_[0], heels_[0]) || segmentHitsTet(x, tips_[k - 1], heels_[k - 1])) return true;
    for (std::size_t s = 1; s < k; ++s) {
      if (segmentHitsTet(x, tips_[s - 1], tips_[s]) || segmentHitsTet(x, heels_[s - 1], heels_[s])) return true;
    }
    return false;
  }

  std::vector<Eigen::Vector3d> tips_, heels_;
  std::vector<Triangle> tri_;
};

}  // namespace fulcrum::fem
