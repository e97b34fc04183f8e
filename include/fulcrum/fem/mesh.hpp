/// @file
/// `TetMesh`: a linear tetrahedral mesh with validation, and the structured box generator.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "fulcrum/core/invalid_input.hpp"

namespace fulcrum::fem {

/// A tetrahedron's four node indices, positively oriented: (x1 − x0)·((x2 − x0) × (x3 − x0)) > 0.
using Tet = std::array<int, 4>;

/// Signed volume of the tetrahedron (x0, x1, x2, x3) [m³]: positive when positively oriented.
[[nodiscard]] inline double signedVolume(const Eigen::Vector3d& x0, const Eigen::Vector3d& x1, const Eigen::Vector3d& x2,
                                         const Eigen::Vector3d& x3) noexcept {
  return (x1 - x0).dot((x2 - x0).cross(x3 - x0)) / 6.0;
}

/// A linear tetrahedral mesh: node coordinates [m] and elements. Build it, then call `validate()` (the
/// generators and the Gmsh reader do) before handing it to the assembler.
struct TetMesh {
  std::vector<Eigen::Vector3d> nodes;  ///< node coordinates [m]
  std::vector<Tet> elements;           ///< four node indices per element, positively oriented

  /// Number of nodes.
  [[nodiscard]] int nodeCount() const noexcept { return static_cast<int>(nodes.size()); }
  /// Number of elements.
  [[nodiscard]] int elementCount() const noexcept { return static_cast<int>(elements.size()); }

  /// Signed volume of element `e` [m³].
  [[nodiscard]] double volume(int e) const noexcept {
    const Tet& t = elements[static_cast<std::size_t>(e)];
    return signedVolume(nodes[t[0]], nodes[t[1]], nodes[t[2]], nodes[t[3]]);
  }

  /// Checks the mesh and throws `InvalidInput` naming the first offending node or element: a
  /// non-finite coordinate, an index out of range or repeated within an element, an inverted
  /// (negative volume) or degenerate (volume ≤ 1e-10·ℓ³, ℓ the element's longest edge) element,
  /// two nodes at the same position, a node in no element, the same element twice, a face shared by
  /// more than two elements (non-manifold), or two elements on the same side of their shared face
  /// (overlapping).
  /// @param allow_coincident_nodes accept nodes at the same position (a conforming mesh with a
  ///        crack has two copies of every node on the crack faces)
  void validate(bool allow_coincident_nodes = false) const {
    const int n = nodeCount();
    if (n < 4 || elements.empty()) throw InvalidInput("mesh", "needs at least 4 nodes and 1 element");
    for (int i = 0; i < n; ++i) {
      if (!nodes[static_cast<std::size_t>(i)].allFinite()) throw InvalidInput("node " + std::to_string(i), "non-finite coordinate");
    }
    std::vector<char> used(static_cast<std::size_t>(n), 0);
    for (int e = 0; e < elementCount(); ++e) {
      const Tet& t = elements[static_cast<std::size_t>(e)];
      for (int a = 0; a < 4; ++a) {
        if (t[a] < 0 || t[a] >= n) {
          throw InvalidInput(name(e), "node index " + std::to_string(t[a]) + " out of range [0, " + std::to_string(n) + ")");
        }
        for (int b = 0; b < a; ++b) {
          if (t[a] == t[b]) throw InvalidInput(name(e), "node " + std::to_string(t[a]) + " appears twice");
        }
        used[static_cast<std::size_t>(t[a])] = 1;
      }
      double edge = 0.0;
      for (int a = 0; a < 4; ++a) {
        for (int b = a + 1; b < 4; ++b) edge = std::max(edge, (nodes[t[a]] - nodes[t[b]]).norm());
      }
      const double v = volume(e);
      const double edge3 = edge * edge * edge;
      if (!std::isfinite(v) || !std::isfinite(edge3))
        throw InvalidInput(name(e), "coordinates too large: its volume overflows a double");
      if (!(std::abs(v) > 1e-10 * edge3)) throw InvalidInput(name(e), "zero volume (degenerate element)");
      if (v < 0.0) throw InvalidInput(name(e), "inverted (negative volume " + std::to_string(v) + " m^3)");
    }
    for (int i = 0; i < n; ++i) {
      if (used[static_cast<std::size_t>(i)] == 0) throw InvalidInput("node " + std::to_string(i), "belongs to no element");
    }
    if (!allow_coincident_nodes) checkDuplicateNodes();
    checkTopology();
  }

 private:
  [[nodiscard]] std::string name(int e) const {
    const Tet& t = elements[static_cast<std::size_t>(e)];
    return "element " + std::to_string(e) + " (nodes " + std::to_string(t[0]) + " " + std::to_string(t[1]) + " " +
           std::to_string(t[2]) + " " + std::to_string(t[3]) + ")";
  }

  // Coincident nodes: sorted by their projection on a direction no grid is aligned with (powers of
  // the plastic number), then compared within the tolerance window of that projection. O(n log n)
  // for real meshes, also for slabs whose nodes share a coordinate.
  void checkDuplicateNodes() const {
    Eigen::Vector3d lo = nodes[0], hi = nodes[0];
    for (const auto& x : nodes) {
      lo = lo.cwiseMin(x);
      hi = hi.cwiseMax(x);
    }
    const double tol = 1e-12 * std::max((hi - lo).norm(), 1e-300);
    const Eigen::Vector3d d = Eigen::Vector3d(1.0, 0.7548776662466927, 0.5698402909980532).normalized();
    std::vector<std::pair<double, int>> order(nodes.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = {d.dot(nodes[i] - lo), static_cast<int>(i)};
    std::sort(order.begin(), order.end());
    for (std::size_t i = 0; i < order.size(); ++i) {
      for (std::size_t j = i + 1; j < order.size() && order[j].first - order[i].first <= tol; ++j) {
        const int p = order[i].second, q = order[j].second;
        if ((nodes[static_cast<std::size_t>(p)] - nodes[static_cast<std::size_t>(q)]).norm() <= tol) {
          const int a = std::min(p, q), b = std::max(p, q);
          throw InvalidInput("node " + std::to_string(b), "duplicates node " + std::to_string(a) + " (same position)");
        }
      }
    }
  }

  void checkTopology() const {
    // Faces as sorted triples; each records (element, opposite local vertex).
    std::map<std::array<int, 3>, std::vector<std::pair<int, int>>> faces;
    std::map<std::array<int, 4>, int> seen;
    for (int e = 0; e < elementCount(); ++e) {
      Tet s = elements[static_cast<std::size_t>(e)];
      std::sort(s.begin(), s.end());
      const auto [it, fresh] = seen.emplace(s, e);
      if (!fresh) throw InvalidInput(name(e), "repeats " + name(it->second));
      const Tet& t = elements[static_cast<std::size_t>(e)];
      for (int opp = 0; opp < 4; ++opp) {
        std::array<int, 3> f{};
        int k = 0;
        for (int a = 0; a < 4; ++a) {
          if (a != opp) f[static_cast<std::size_t>(k++)] = t[a];
        }
        std::sort(f.begin(), f.end());
        auto& list = faces[f];
        list.emplace_back(e, t[opp]);
        if (list.size() > 2) {
          throw InvalidInput(name(e), "face (" + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) +
                                          ") is shared by more than two elements (non-manifold)");
        }
      }
    }
    for (const auto& [f, list] : faces) {
      if (list.size() != 2) continue;
      const Eigen::Vector3d &a = nodes[f[0]], &b = nodes[f[1]], &c = nodes[f[2]];
      const double s0 = signedVolume(a, b, c, nodes[list[0].second]);
      const double s1 = signedVolume(a, b, c, nodes[list[1].second]);
      if (s0 * s1 > 0.0) throw InvalidInput(name(list[1].first), "overlaps " + name(list[0].first));
    }
  }
};

/// How the box generator splits each cube.
enum class TetPattern {
  kFive,  ///< 5 tetrahedra per cube (a central one and four corners), alternating by cube parity
  kSix,   ///< 6 tetrahedra per cube around the main diagonal (Kuhn / Freudenthal)
};

/// A structured box [0, size.x] × [0, size.y] × [0, size.z] of nx × ny × nz cubes, each split into 5 or 6
/// tetrahedra; conforming, positively oriented, validated. Node (i, j, k) has index
/// i + (nx + 1)·(j + (ny + 1)·k).
/// @param nx, ny, nz cubes along x, y, z (≥ 1)
/// @param size box dimensions [m] (> 0)
/// @param pattern 5 or 6 tetrahedra per cube
/// @throws InvalidInput for a non-positive count or size
[[nodiscard]] inline TetMesh makeBox(int nx, int ny, int nz, const Eigen::Vector3d& size, TetPattern pattern) {
  if (nx < 1 || ny < 1 || nz < 1) throw InvalidInput("box", "needs at least one cube along each axis");
  if (!size.allFinite() || !(size.minCoeff() > 0.0)) throw InvalidInput("box", "size must be positive and finite");
  TetMesh mesh;
  const Eigen::Vector3d h(size.x() / nx, size.y() / ny, size.z() / nz);
  mesh.nodes.reserve(static_cast<std::size_t>((nx + 1) * (ny + 1) * (nz + 1)));
  for (int k = 0; k <= nz; ++k) {
    for (int j = 0; j <= ny; ++j) {
      for (int i = 0; i <= nx; ++i) mesh.nodes.emplace_back(i * h.x(), j * h.y(), k * h.z());
    }
  }
  const auto id = [&](int i, int j, int k) { return i + (nx + 1) * (j + (ny + 1) * k); };
  // Cube corner c has bit 0 → +x, bit 1 → +y, bit 2 → +z.
  static constexpr int kSixTets[6][4] = {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7}, {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}};
  static constexpr int kFiveEven[5][4] = {{1, 2, 4, 7}, {0, 1, 2, 4}, {3, 1, 2, 7}, {5, 1, 4, 7}, {6, 2, 4, 7}};
  static constexpr int kFiveOdd[5][4] = {{0, 3, 5, 6}, {1, 0, 3, 5}, {2, 0, 3, 6}, {4, 0, 5, 6}, {7, 3, 5, 6}};
  mesh.elements.reserve(static_cast<std::size_t>(nx * ny * nz * (pattern == TetPattern::kSix ? 6 : 5)));
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        std::array<int, 8> c{};
        for (int b = 0; b < 8; ++b) c[static_cast<std::size_t>(b)] = id(i + (b & 1), j + ((b >> 1) & 1), k + ((b >> 2) & 1));
        const auto add = [&](const int (&local)[4]) {
          Tet t{c[static_cast<std::size_t>(local[0])], c[static_cast<std::size_t>(local[1])],
                c[static_cast<std::size_t>(local[2])], c[static_cast<std::size_t>(local[3])]};
          if (signedVolume(mesh.nodes[t[0]], mesh.nodes[t[1]], mesh.nodes[t[2]], mesh.nodes[t[3]]) < 0.0) std::swap(t[2], t[3]);
          mesh.elements.push_back(t);
        };
        if (pattern == TetPattern::kSix) {
          for (const auto& t : kSixTets) add(t);
        } else if ((i + j + k) % 2 == 0) {
          for (const auto& t : kFiveEven) add(t);
        } else {
          for (const auto& t : kFiveOdd) add(t);
        }
      }
    }
  }
  mesh.validate();
  return mesh;
}

}  // namespace fulcrum::fem
