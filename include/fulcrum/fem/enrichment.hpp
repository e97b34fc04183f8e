/// @file
/// Shifted-Heaviside enrichment of cut elements ([Paper] eq. 19, 22): which elements are cut, which
/// nodes carry enriched dofs (front rule, drop threshold), and the enriched blocks K^UA, K^AA (each a
/// cut element's matrix weighted by its volume fractions) and M^UA, M^AA (the mass of each side's piece).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>
#include <Eigen/SparseCore>

#include "fulcrum/fem/assembly.hpp"
#include "fulcrum/fem/cut.hpp"

namespace fulcrum::fem {

namespace detail {

/// ρ∫ N_i N_j dV (4×4) over the part of tetrahedron `x` where the interpolant of `phi` is positive
/// (`positive`) or not, N the element's own shape functions: the part split into tetrahedra T
/// (`clipTetrahedra`), each integrated exactly, ∫_T N_i N_j = V_T/20·(Σ_m n_im n_jm + Σ_m n_im·Σ_m n_jm)
/// with n_im = N_i at T's vertex m.
[[nodiscard]] inline Eigen::Matrix4d pieceMass(const std::array<Eigen::Vector3d, 4>& x, const Eigen::Vector4d& phi, bool positive,
                                               double density) {
  Eigen::Matrix3d J;
  for (int k = 0; k < 3; ++k) J.col(k) = x[static_cast<std::size_t>(k + 1)] - x[0];
  const Eigen::Matrix3d Jinv = J.inverse();
  Eigen::Matrix4d out = Eigen::Matrix4d::Zero();
  for (const auto& T : clipTetrahedra(x, phi, positive)) {
    const double V = std::abs(signedVolume(T[0], T[1], T[2], T[3]));
    if (V == 0.0) continue;
    Eigen::Matrix4d n;  // n(i, m) = N_i(T_m)
    for (int v = 0; v < 4; ++v) {
      const Eigen::Vector3d l = Jinv * (T[static_cast<std::size_t>(v)] - x[0]);
      n.col(v) << 1.0 - l.sum(), l(0), l(1), l(2);
    }
    const Eigen::Vector4d sum = n.rowwise().sum();
    out.noalias() += V / 20.0 * (n * n.transpose() + sum * sum.transpose());
  }
  return density * out;
}

}  // namespace detail

/// Options of the enrichment.
struct EnrichmentOptions {
  /// Nodes of elements on the crack front (partially cut) stay unenriched. Without this rule an
  /// enriched node's jump ends abruptly at the face of the uncut front element: a spurious crack
  /// opens along element faces.
  bool front_rule = true;
  /// A node of a cut element is enriched when the part of its support on the far side of the cut
  /// (where its shifted Heaviside is non-zero) is more than this fraction of its support. The default
  /// 0 enriches every node whose far side has any volume: a dropped node ties its far-side sliver to
  /// its own side, so a drop threshold t leaks a force of order t through a body the cut has fully
  /// separated (1e-4 leaked up to 1e-3 of the uncut reaction). Slivers need no drop for conditioning:
  /// a sliver's enriched dof has a small diagonal, not a near-dependence, and the Jacobi-scaled Schur
  /// complement of the enriched dofs (what an LDLᵀ sees) stays below 1e3 for slivers down to 1e-8 of
  /// an element (tests/fem/test_xfem.cpp). A node whose far side is exactly empty (volume 0, e.g. a
  /// tetrahedron that only touches the cut at one face) is never enriched: its dof would be singular.
  double drop_threshold = 0.0;
};

/// The cut state of one element.
struct ElementCut {
  CutKind kind = CutKind::kUncut;  ///< uncut, fully cut, or on the front
  double fraction = 0.0;           ///< V_a/V: volume fraction on the positive side (φ > 0)
  /// V_b/V: volume fraction on the negative side, computed from −φ in closed form rather than as
  /// 1 − fraction, so a sliver on either side keeps its relative accuracy (1 − fraction loses it).
  double negative_fraction = 0.0;
  std::array<bool, 4> positive{};  ///< H_i: node i lies on the positive side
};

/// What an `Enrichment::update` changed, as enriched node ids.
struct EnrichmentChange {
  std::vector<int> added;    ///< newly enriched nodes (slots appended)
  std::vector<int> changed;  ///< already enriched nodes whose enriched rows changed
  bool removed = false;      ///< some node lost its enrichment: slots were renumbered
  /// True if nothing changed.
  [[nodiscard]] bool empty() const noexcept { return added.empty() && changed.empty() && !removed; }
};

/// Bookkeeping of the enrichment as the cut advances. Enriched node k (slot k) owns enriched dofs
/// 3k, 3k+1, 3k+2 (appended after the 3n standard dofs). Slots are stable while nodes are only added.
class Enrichment {
 public:
  /// @param assembler the assembled standard model (element matrices, volumes; must outlive this)
  /// @param constraint_group per node, the constraint holding it (a clamp, a tool, a retractor: one
  ///        id ≥ 0 per rigid holder) or −1 for a free node; empty when nothing is held. With the
  ///        shifted Heaviside a node's standard dof is the displacement of its own side of the cut,
  ///        so a constraint on it holds the side the node is on and the node's enriched dof carries
  ///        the far side: constrained nodes are enriched like any other, and a cut next to a clamp or
  ///        a retractor separates the body. Where the cut crosses the held surface itself — a
  ///        boundary face of a cut element whose three nodes all belong to one group and lie on both
  ///        sides — the holder grips both lips: those nodes are not enriched (their far side is held
  ///        at the constraint's value too).
  /// @param options front rule, drop threshold
  /// @throws InvalidInput when `constraint_group` is neither empty nor one entry per node, or the
  ///         drop threshold is not in [0, 1) (NaN included)
  Enrichment(const Assembler& assembler, std::vector<int> constraint_group, EnrichmentOptions options = {})
      : asm_(assembler), options_(options), group_(std::move(constraint_group)) {
    const TetMesh& mesh = assembler.mesh();
    const auto n = static_cast<std::size_t>(mesh.nodeCount());
    if (group_.empty()) group_.assign(n, -1);
    if (group_.size() != n) throw InvalidInput("constraint_group", "needs one entry per node");
    if (!(options_.drop_threshold >= 0.0 && options_.drop_threshold < 1.0)) throw InvalidInput("drop_threshold", "must be in [0, 1)");
    cuts_.resize(mesh.elements.size());
    phi_.assign(n, 0.0);
    slot_.assign(n, -1);
    node_elements_.resize(n);
    support_.assign(n, 0.0);
    for (int e = 0; e < mesh.elementCount(); ++e) {
      for (int i : mesh.elements[static_cast<std::size_t>(e)]) {
        node_elements_[static_cast<std::size_t>(i)].push_back(e);
        support_[static_cast<std::size_t>(i)] += std::abs(mesh.volume(e));
      }
    }
    // Held boundary faces: faces of one tetrahedron only, all three nodes in one group.
    struct Face {
      std::array<int, 3> key;
      int element;
    };
    std::vector<Face> faces;
    for (int e = 0; e < mesh.elementCount(); ++e) {
      const Tet& t = mesh.elements[static_cast<std::size_t>(e)];
      for (int skip = 0; skip < 4; ++skip) {
        std::array<int, 3> f{};
        int k = 0;
        for (int a = 0; a < 4; ++a) {
          if (a != skip) f[static_cast<std::size_t>(k++)] = t[static_cast<std::size_t>(a)];
        }
        const int g = group_[static_cast<std::size_t>(f[0])];
        if (g < 0 || group_[static_cast<std::size_t>(f[1])] != g || group_[static_cast<std::size_t>(f[2])] != g) continue;
        std::sort(f.begin(), f.end());
        faces.push_back({f, e});
      }
    }
    std::sort(faces.begin(), faces.end(), [](const Face& a, const Face& b) { return a.key < b.key; });
    held_faces_.resize(n);
    for (std::size_t k = 0; k < faces.size(); ++k) {
      const bool shared = (k > 0 && faces[k - 1].key == faces[k].key) || (k + 1 < faces.size() && faces[k + 1].key == faces[k].key);
      if (shared) continue;  // interior: not a surface the holder grips
      for (int i : faces[k].key) held_faces_[static_cast<std::size_t>(i)].push_back({faces[k].key, faces[k].element});
    }
  }

  /// The cut state an `update` changes, kept to undo it (`XfemBody::cut` restores it when the
  /// enlarged system turns out singular).
  struct Snapshot {
    std::vector<ElementCut> cuts;            ///< per element
    std::vector<double> phi;                 ///< nodal signed distances
    std::vector<int> slot;                   ///< node → slot
    std::vector<int> nodes;                  ///< slot → node
    int seen_segments = 0;                   ///< blade segments of the last surface
    std::pair<Eigen::Vector3d, Eigen::Vector3d> first_segment;  ///< its first segment
  };
  /// A copy of the cut state (O(elements + nodes)).
  [[nodiscard]] Snapshot snapshot() const {
    return Snapshot{cuts_, phi_, slot_, nodes_, seen_segments_, first_segment_};
  }
  /// Restores a state taken by `snapshot` of this object.
  void restore(Snapshot state) noexcept {
    cuts_ = std::move(state.cuts);
    phi_ = std::move(state.phi);
    slot_ = std::move(state.slot);
    nodes_ = std::move(state.nodes);
    seen_segments_ = state.seen_segments;
    first_segment_ = state.first_segment;
  }

  /// Re-evaluates the cut against `surface` for the elements near it (its bounding box inflated by the
  /// longest element edge): nodal signed distances, element kinds and fractions, and the enriched node
  /// set. When `surface` is the previous call's surface with blade segments appended (same first
  /// segment, more segments), only the region swept since the previous last segment is re-evaluated:
  /// the cost of an update then follows the blade's advance, not the incision's length. Any other
  /// surface replaces the previous one: elements it does not reach become uncut. Setup-time
  /// (allocates).
  EnrichmentChange update(const CutSurface& surface) {
    const TetMesh& mesh = asm_.mesh();
    EnrichmentChange change;
    if (surface.triangleCount() == 0) return change;
    if (h_ == 0.0) {
      for (const Tet& t : mesh.elements) {
        for (int a = 0; a < 4; ++a) {
          for (int b = a + 1; b < 4; ++b) h_ = std::max(h_, (mesh.nodes[t[a]] - mesh.nodes[t[b]]).norm());
        }
      }
    }
    const bool grown = seen_segments_ >= 2 && surface.segmentCount() > seen_segments_ && surface.segment(0) == first_segment_;
    const Eigen::AlignedBox3d box = surface.bounds(h_, grown ? seen_segments_ - 1 : 0);
    seen_segments_ = surface.segmentCount();
    first_segment_ = surface.segment(0);
    std::vector<char> near(static_cast<std::size_t>(mesh.nodeCount()), 0);
    for (int i = 0; i < mesh.nodeCount(); ++i) {
      if (box.contains(mesh.nodes[static_cast<std::size_t>(i)])) {
        near[static_cast<std::size_t>(i)] = 1;
        phi_[static_cast<std::size_t>(i)] = surface.signedDistance(mesh.nodes[static_cast<std::size_t>(i)]);
      }
    }
    std::vector<char> touched(static_cast<std::size_t>(mesh.nodeCount()), 0);  // nodes of elements whose cut changed
    for (int e = 0; e < mesh.elementCount(); ++e) {
      const Tet& t = mesh.elements[static_cast<std::size_t>(e)];
      bool all_near = true;
      for (int i : t) all_near = all_near && near[static_cast<std::size_t>(i)] != 0;
      if (!all_near) {
        // Outside the re-evaluated region: kept when the surface only grew; otherwise this surface
        // does not reach the element, so an earlier (different) surface's cut must not linger.
        ElementCut& old = cuts_[static_cast<std::size_t>(e)];
        if (!grown && old.kind != CutKind::kUncut) {
          old = ElementCut{};
          for (int i : t) touched[static_cast<std::size_t>(i)] = 1;
        }
        continue;
      }
      std::array<Eigen::Vector3d, 4> x;
      Eigen::Vector4d phi;
      for (int a = 0; a < 4; ++a) {
        x[static_cast<std::size_t>(a)] = mesh.nodes[t[a]];
        phi(a) = phi_[static_cast<std::size_t>(t[a])];
      }
      ElementCut c;
      // An edge crossing within 5 % of the element size of the sweep counts as on it: a real blade
      // does not sweep a plane, and at 1e-9 of the size a sweep wandering by 1 µm cut no element.
      c.kind = surface.classify(x, phi, 5e-2 * h_);
      if (c.kind == CutKind::kCut) {
        c.fraction = positiveVolumeFraction(phi);
        c.negative_fraction = positiveVolumeFraction(-phi);
        for (int a = 0; a < 4; ++a) c.positive[static_cast<std::size_t>(a)] = phi(a) > 0.0;
      }
      ElementCut& old = cuts_[static_cast<std::size_t>(e)];
      if (old.kind != c.kind || old.fraction != c.fraction || old.negative_fraction != c.negative_fraction || old.positive != c.positive) {
        old = c;
        for (int i : t) touched[static_cast<std::size_t>(i)] = 1;
      }
    }
    // The enriched node set.
    std::vector<int> want;
    for (int i = 0; i < mesh.nodeCount(); ++i) {
      if (enrichable(i)) want.push_back(i);
    }
    for (int i = 0; i < mesh.nodeCount(); ++i) {
      const bool is = slot_[static_cast<std::size_t>(i)] >= 0;
      const bool should = std::binary_search(want.begin(), want.end(), i);
      if (is && !should) change.removed = true;
    }
    if (change.removed) {
      std::fill(slot_.begin(), slot_.end(), -1);
      nodes_.clear();
    }
    for (int i : want) {
      if (slot_[static_cast<std::size_t>(i)] < 0) {
        slot_[static_cast<std::size_t>(i)] = static_cast<int>(nodes_.size());
        nodes_.push_back(i);
        change.added.push_back(i);
      } else if (touched[static_cast<std::size_t>(i)] != 0) {
        change.changed.push_back(i);
      }
    }
    return change;
  }

  /// Builds the enriched blocks of X = cK·K + cM·M (eq. 22; K and M alike): `XUA` (3n × m, sparse) and
  /// `XAA` (m × m, dense), m = 3·enrichedNodeCount(). A cut element with volume fractions
  /// f_a = V_a/V, f_b = V_b/V and shifted Heavisides Ψ_a,i = 1 − H_i, Ψ_b,i = −H_i contributes
  /// K^UA_ij = (f_a Ψ_a,j + f_b Ψ_b,j)·K_ij and K^AA_ij = (f_a Ψ_a,i Ψ_a,j + f_b Ψ_b,i Ψ_b,j)·K_ij — exact,
  /// the strain of a linear tetrahedron being constant on each side. The consistent mass is integrated
  /// over each side's piece exactly, M^UA_ij = Ψ_a,j M^a_ij + Ψ_b,j M^b_ij with M^a_ij = ρ∫_a N_i N_j
  /// (the pieces split into tetrahedra; eq. 22's f_a·M_ij is not exact for the mass, whose integrand
  /// is not constant); a lumped mass is lumped per piece, M^a_ii = f_a·ρV/4.
  /// @see [Paper] §4.1.1 eq. (22)
  void blocks(double cK, double cM, SparseMatrix& XUA, Eigen::MatrixXd& XAA) const {
    const TetMesh& mesh = asm_.mesh();
    const int m = enrichedDofCount();
    std::vector<Eigen::Triplet<double>> trip;
    XAA.setZero(m, m);
    const bool consistent = asm_.massKind() == MassKind::kConsistent;
    for (int e = 0; e < mesh.elementCount(); ++e) {
      const ElementCut& c = cuts_[static_cast<std::size_t>(e)];
      if (c.kind != CutKind::kCut) continue;
      const Tet& t = mesh.elements[static_cast<std::size_t>(e)];
      const Matrix12d& K = asm_.elementK(e);
      const Matrix12d& M = asm_.elementM(e);
      const double fa = c.fraction, fb = c.negative_fraction;
      // Scalar piece masses (4×4; the 12×12 block is m_ij·I₃).
      Eigen::Matrix4d ma = Eigen::Matrix4d::Zero(), mb = Eigen::Matrix4d::Zero();
      if (cM != 0.0) {
        if (consistent) {
          std::array<Eigen::Vector3d, 4> x;
          Eigen::Vector4d phi;
          for (int a = 0; a < 4; ++a) {
            x[static_cast<std::size_t>(a)] = mesh.nodes[t[a]] - mesh.nodes[t[0]];  // local: tiny pieces keep their digits
            phi(a) = phi_[static_cast<std::size_t>(t[a])];
          }
          ma = detail::pieceMass(x, phi, true, asm_.material().density);
          mb = detail::pieceMass(x, phi, false, asm_.material().density);
        } else {
          for (int a = 0; a < 4; ++a) {
            ma(a, a) = fa * M(3 * a, 3 * a);
            mb(a, a) = fb * M(3 * a, 3 * a);
          }
        }
      }
      std::array<double, 4> pa{}, pb{};
      for (int a = 0; a < 4; ++a) {
        pa[static_cast<std::size_t>(a)] = c.positive[static_cast<std::size_t>(a)] ? 0.0 : 1.0;   // Ψ_a = 1 − H
        pb[static_cast<std::size_t>(a)] = c.positive[static_cast<std::size_t>(a)] ? -1.0 : 0.0;  // Ψ_b = −H
      }
      for (int j = 0; j < 4; ++j) {
        const int sj = slot_[static_cast<std::size_t>(t[j])];
        if (sj < 0) continue;
        const double paj = pa[static_cast<std::size_t>(j)], pbj = pb[static_cast<std::size_t>(j)];
        const double wj = fa * paj + fb * pbj;
        for (int i = 0; i < 4; ++i) {
          const int si = slot_[static_cast<std::size_t>(t[i])];
          const double pai = pa[static_cast<std::size_t>(i)], pbi = pb[static_cast<std::size_t>(i)];
          const double wij = fa * pai * paj + fb * pbi * pbj;
          const double mua = cM * (paj * ma(i, j) + pbj * mb(i, j));
          const double maa = cM * (pai * paj * ma(i, j) + pbi * pbj * mb(i, j));
          for (int r = 0; r < 3; ++r) {
            for (int k = 0; k < 3; ++k) {
              const double kv = cK * K(3 * i + r, 3 * j + k);
              const double ua = wj * kv + (r == k ? mua : 0.0);
              if (ua != 0.0) trip.emplace_back(3 * t[i] + r, 3 * sj + k, ua);
              if (si >= 0) XAA(3 * si + r, 3 * sj + k) += wij * kv + (r == k ? maa : 0.0);
            }
          }
        }
      }
    }
    XUA.resize(3 * mesh.nodeCount(), m);
    XUA.setFromTriplets(trip.begin(), trip.end());
  }

  /// Number of enriched nodes.
  [[nodiscard]] int enrichedNodeCount() const noexcept { return static_cast<int>(nodes_.size()); }
  /// Number of enriched dofs (3 per enriched node).
  [[nodiscard]] int enrichedDofCount() const noexcept { return 3 * enrichedNodeCount(); }
  /// Enriched node ids, by slot.
  [[nodiscard]] const std::vector<int>& enrichedNodes() const noexcept { return nodes_; }
  /// Slot of node `i`, −1 if not enriched.
  [[nodiscard]] int slot(int i) const noexcept { return slot_[static_cast<std::size_t>(i)]; }
  /// Cut state of element `e`.
  [[nodiscard]] const ElementCut& element(int e) const noexcept { return cuts_[static_cast<std::size_t>(e)]; }
  /// Nodal signed distance of node `i` (valid near the cut).
  [[nodiscard]] double phi(int i) const noexcept { return phi_[static_cast<std::size_t>(i)]; }
  /// Number of fully cut elements.
  [[nodiscard]] int cutElementCount() const noexcept {
    return static_cast<int>(std::count_if(cuts_.begin(), cuts_.end(), [](const ElementCut& c) { return c.kind == CutKind::kCut; }));
  }
  /// The options.
  [[nodiscard]] const EnrichmentOptions& options() const noexcept { return options_; }

  /// The displacement of point `x` inside element `e` from standard nodal values `u` (3n) and
  /// enriched values `a` (m), eq. (19): Σ N_i u_i + Σ_j N_j (H(x) − H_j) a_j.
  /// @param e element
  /// @param barycentric the point's barycentric coordinates in e (sum 1)
  /// @param positive_side H(x): which side of the cut the point is on (ignored for uncut elements)
  /// @param u standard nodal displacements (3n) [m]
  /// @param a enriched dof values (m) [m]
  [[nodiscard]] Eigen::Vector3d displacementAt(int e, const Eigen::Vector4d& barycentric, bool positive_side, const Eigen::VectorXd& u,
                                               const Eigen::VectorXd& a) const noexcept {
    const Tet& t = asm_.mesh().elements[static_cast<std::size_t>(e)];
    const ElementCut& c = cuts_[static_cast<std::size_t>(e)];
    Eigen::Vector3d out = Eigen::Vector3d::Zero();
    for (int i = 0; i < 4; ++i) {
      out += barycentric(i) * u.segment<3>(3 * t[i]);
      const int s = slot_[static_cast<std::size_t>(t[i])];
      if (c.kind == CutKind::kCut && s >= 0) {
        const double psi = (positive_side ? 1.0 : 0.0) - (c.positive[static_cast<std::size_t>(i)] ? 1.0 : 0.0);  // eq. (19)
        out += barycentric(i) * psi * a.segment<3>(3 * s);
      }
    }
    return out;
  }

 private:
  [[nodiscard]] bool enrichable(int i) const {
    for (const HeldFace& f : held_faces_[static_cast<std::size_t>(i)]) {
      if (cuts_[static_cast<std::size_t>(f.element)].kind != CutKind::kCut) continue;
      const bool p0 = phi_[static_cast<std::size_t>(f.nodes[0])] > 0.0;
      if (p0 != (phi_[static_cast<std::size_t>(f.nodes[1])] > 0.0) || p0 != (phi_[static_cast<std::size_t>(f.nodes[2])] > 0.0)) {
        return false;  // the cut crosses a held face: the holder grips both lips at this node
      }
    }
    bool in_cut = false;
    double far_side = 0.0;
    for (int e : node_elements_[static_cast<std::size_t>(i)]) {
      const ElementCut& c = cuts_[static_cast<std::size_t>(e)];
      if (c.kind == CutKind::kFront && options_.front_rule) return false;
      if (c.kind != CutKind::kCut) continue;
      in_cut = true;
      const Tet& t = asm_.mesh().elements[static_cast<std::size_t>(e)];
      const int local = static_cast<int>(std::find(t.begin(), t.end(), i) - t.begin());
      const double V = std::abs(asm_.mesh().volume(e));
      far_side += c.positive[static_cast<std::size_t>(local)] ? c.negative_fraction * V : c.fraction * V;
    }
    return in_cut && far_side > options_.drop_threshold * support_[static_cast<std::size_t>(i)];
  }

  const Assembler& asm_;
  EnrichmentOptions options_;
  std::vector<ElementCut> cuts_;
  std::vector<double> phi_, support_;
  std::vector<int> slot_, nodes_;
  std::vector<int> group_;
  struct HeldFace {
    std::array<int, 3> nodes;
    int element;
  };
  std::vector<std::vector<HeldFace>> held_faces_;  // per node: the held boundary faces it is on
  std::vector<std::vector<int>> node_elements_;
  double h_ = 0.0;
  int seen_segments_ = 0;
  std::pair<Eigen::Vector3d, Eigen::Vector3d> first_segment_;
};

}  // namespace fulcrum::fem
