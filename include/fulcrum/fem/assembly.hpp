/// @file
/// `Assembler`: the global stiffness and mass of a tetrahedral mesh, assembled into a sparsity
/// pattern computed once (scatter by precomputed value indices, no triplets per step).
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <Eigen/StdVector>

#include "fulcrum/fem/elasticity.hpp"
#include "fulcrum/fem/mesh.hpp"

namespace fulcrum::fem {

/// Column-major sparse matrix used throughout `fem` (CHOLMOD's layout).
using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

/// Assembles K and M of a validated mesh. The pattern (all 3×3 node blocks of node pairs that share an
/// element, both triangles stored) and, for every element, the 144 positions of its entries in the
/// value array are computed in the constructor; `assemble()` then only computes element matrices and
/// adds them at those positions: allocation-free.
class Assembler {
 public:
  /// @param mesh a validated mesh (kept by reference: it must outlive the assembler)
  /// @param material E, ν, ρ (validated here)
  /// @param mass consistent or lumped
  /// @throws InvalidInput for a bad material
  Assembler(const TetMesh& mesh, const Material& material, MassKind mass = MassKind::kConsistent)
      : mesh_(mesh), material_(material), mass_kind_(mass) {
    material_.validate();
    const int n = mesh.nodeCount();
    std::vector<std::vector<int>> adj(static_cast<std::size_t>(n));
    for (const Tet& t : mesh.elements) {
      for (int a : t) {
        for (int b : t) adj[static_cast<std::size_t>(a)].push_back(b);
      }
    }
    for (auto& list : adj) {
      std::sort(list.begin(), list.end());
      list.erase(std::unique(list.begin(), list.end()), list.end());
    }
    // CSC: column 3j + c holds rows 3i + r for every neighbour i of j (sorted).
    const int dofs = 3 * n;
    pattern_.resize(dofs, dofs);
    std::vector<int> outer(static_cast<std::size_t>(dofs) + 1, 0);
    for (int j = 0; j < n; ++j) {
      for (int c = 0; c < 3; ++c) outer[static_cast<std::size_t>(3 * j + c) + 1] = 3 * static_cast<int>(adj[static_cast<std::size_t>(j)].size());
    }
    for (int k = 0; k < dofs; ++k) outer[static_cast<std::size_t>(k) + 1] += outer[static_cast<std::size_t>(k)];
    const int nnz = outer.back();
    pattern_.resizeNonZeros(nnz);
    std::copy(outer.begin(), outer.end(), pattern_.outerIndexPtr());
    for (int j = 0; j < n; ++j) {
      const auto& list = adj[static_cast<std::size_t>(j)];
      for (int c = 0; c < 3; ++c) {
        int pos = outer[static_cast<std::size_t>(3 * j + c)];
        for (int i : list) {
          for (int r = 0; r < 3; ++r) pattern_.innerIndexPtr()[pos++] = 3 * i + r;
        }
      }
    }
    std::fill(pattern_.valuePtr(), pattern_.valuePtr() + nnz, 0.0);
    // Scatter indices: entry (3a + r, 3b + c) of element e goes to value slot scatter_[e][12(3b + c) + 3a + r].
    scatter_.resize(mesh.elements.size());
    for (std::size_t e = 0; e < mesh.elements.size(); ++e) {
      const Tet& t = mesh.elements[e];
      for (int b = 0; b < 4; ++b) {
        const auto& list = adj[static_cast<std::size_t>(t[b])];
        for (int a = 0; a < 4; ++a) {
          const int p = static_cast<int>(std::lower_bound(list.begin(), list.end(), t[a]) - list.begin());
          for (int c = 0; c < 3; ++c) {
            for (int r = 0; r < 3; ++r) {
              scatter_[e][static_cast<std::size_t>(12 * (3 * b + c) + 3 * a + r)] = outer[static_cast<std::size_t>(3 * t[b] + c)] + 3 * p + r;
            }
          }
        }
      }
    }
    element_K_.resize(mesh.elements.size());
    element_M_.resize(mesh.elements.size());
    volumes_.resize(mesh.elements.size());
  }

  /// Computes every element's stiffness and mass and assembles them into `K` and `M`, which must have
  /// been initialised from `pattern()` (same structure; values are overwritten). Allocation-free.
  /// @param[out] K 3n×3n global stiffness [N/m]
  /// @param[out] M 3n×3n global mass [kg]
  void assemble(SparseMatrix& K, SparseMatrix& M) noexcept {
    std::fill(K.valuePtr(), K.valuePtr() + K.nonZeros(), 0.0);
    std::fill(M.valuePtr(), M.valuePtr() + M.nonZeros(), 0.0);
    for (std::size_t e = 0; e < mesh_.elements.size(); ++e) {
      const Tet& t = mesh_.elements[e];
      const TetGeometry geo(mesh_.nodes[t[0]], mesh_.nodes[t[1]], mesh_.nodes[t[2]], mesh_.nodes[t[3]]);
      volumes_[e] = geo.volume;
      elementStiffness(geo, material_, element_K_[e]);
      elementMass(geo.volume, material_.density, mass_kind_, element_M_[e]);
      const auto& idx = scatter_[e];
      const double* ke = element_K_[e].data();
      const double* me = element_M_[e].data();
      double* kv = K.valuePtr();
      double* mv = M.valuePtr();
      for (int k = 0; k < 144; ++k) {
        kv[idx[static_cast<std::size_t>(k)]] += ke[k];
        mv[idx[static_cast<std::size_t>(k)]] += me[k];
      }
    }
  }

  /// The sparsity pattern (values zero): copy it to get K and M of the right structure.
  [[nodiscard]] const SparseMatrix& pattern() const noexcept { return pattern_; }
  /// Element stiffness of element `e` from the last `assemble()` (12×12) [N/m].
  [[nodiscard]] const Matrix12d& elementK(int e) const noexcept { return element_K_[static_cast<std::size_t>(e)]; }
  /// Element mass of element `e` from the last `assemble()` (12×12) [kg].
  [[nodiscard]] const Matrix12d& elementM(int e) const noexcept { return element_M_[static_cast<std::size_t>(e)]; }
  /// Volume of element `e` [m³] from the last `assemble()`.
  [[nodiscard]] double volume(int e) const noexcept { return volumes_[static_cast<std::size_t>(e)]; }
  /// Value-array slots of element `e`'s 144 entries (column-major over the 12×12 element matrix).
  [[nodiscard]] const std::array<int, 144>& scatter(int e) const noexcept { return scatter_[static_cast<std::size_t>(e)]; }
  /// The mesh.
  [[nodiscard]] const TetMesh& mesh() const noexcept { return mesh_; }
  /// The material.
  [[nodiscard]] const Material& material() const noexcept { return material_; }
  /// Consistent or lumped mass.
  [[nodiscard]] MassKind massKind() const noexcept { return mass_kind_; }

 private:
  const TetMesh& mesh_;
  Material material_;
  MassKind mass_kind_;
  SparseMatrix pattern_;
  std::vector<std::array<int, 144>> scatter_;
  std::vector<Matrix12d, Eigen::aligned_allocator<Matrix12d>> element_K_, element_M_;
  std::vector<double> volumes_;
};

}  // namespace fulcrum::fem
