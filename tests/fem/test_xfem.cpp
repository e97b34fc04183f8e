// XFEM: eq. 22's blocks against two element copies (stiffness by volume fractions, mass by each piece),
// the enriched mass as the field's kinetic energy, patch tests with an inclined crack, the separated
// and half-cut bar, rigid modes, the conforming-mesh comparison and the front rule, conditioning of
// slivers, exact separation next to constraints and for slivers, the tool's reaction with applied
// forces, the bordered solver against monolithic and rebuilt ones, energy of the time integrators,
// and the allocation-free loop. (GetFEM, an outside code, checks the same in getfem/.)
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <gtest/gtest.h>

#include "allocation_guard.hpp"
#include "fulcrum/fem.hpp"
#include "test_support.hpp"

namespace fulcrum::fem {
namespace {

// A planar cut through point c with normal n, swept by a blade wide enough to cross a box of
// half-size r around c: blade edge along t2, moved along t1 (steps blade positions).
CutSurface planarCut(const Eigen::Vector3d& c, const Eigen::Vector3d& n, double r, int steps = 2) {
  const Eigen::Vector3d nn = n.normalized();
  const Eigen::Vector3d t1 = nn.unitOrthogonal(), t2 = nn.cross(t1);
  CutSurface s;
  for (int k = 0; k <= steps; ++k) {
    const Eigen::Vector3d o = c + (-r + 2.0 * r * k / steps) * t1;
    s.addBladeSegment(o - r * t2, o + r * t2);
  }
  return s;
}

std::vector<int> nodesWhere(const TetMesh& m, const std::function<bool(const Eigen::Vector3d&)>& pred) {
  std::vector<int> out;
  for (int i = 0; i < m.nodeCount(); ++i) {
    if (pred(m.nodes[static_cast<std::size_t>(i)])) out.push_back(i);
  }
  return out;
}

// Static pull of a bar clamped at x = 0 and displaced by (pull, 0, 0) at x = L: the reaction along x.
template <class Body>
double pullReaction(Body& body, double pull) {
  const int c = static_cast<int>(body.reaction().size()) / 3;
  Eigen::VectorXd up = Eigen::VectorXd::Zero(3 * c);
  for (int k = 0; k < c; ++k) up(3 * k) = pull;
  EXPECT_EQ(body.step(up), Status::kOk);
  double r = 0.0;
  for (int k = 0; k < c; ++k) r += body.reaction()(3 * k);
  return r;
}

BodyOptions staticOptions() {
  BodyOptions o;
  o.material.youngs_modulus = 1e4;
  o.material.poisson_ratio = 0.3;
  o.scheme = TimeScheme::kStatic;
  return o;
}

const Eigen::Vector3d kBar(0.08, 0.02, 0.02);

// The degree-2 four-point rule on each tetrahedron of `pieces` (parts of element x): per point its
// barycentric coordinates in x and its weight (the piece's volume / 4).
std::vector<std::pair<Eigen::Vector4d, double>> pieceQuadrature(const std::array<Eigen::Vector3d, 4>& x,
                                                                const std::vector<std::array<Eigen::Vector3d, 4>>& pieces) {
  Eigen::Matrix3d J;
  for (int k = 0; k < 3; ++k) J.col(k) = x[static_cast<std::size_t>(k + 1)] - x[0];
  const Eigen::Matrix3d Jinv = J.inverse();
  const double qa = 0.5854101966249685, qb = 0.1381966011250105;
  std::vector<std::pair<Eigen::Vector4d, double>> out;
  for (const auto& T : pieces) {
    const double V = std::abs(signedVolume(T[0], T[1], T[2], T[3]));
    for (int p = 0; p < 4; ++p) {
      Eigen::Vector4d w = Eigen::Vector4d::Constant(qb);
      w(p) = qa;
      Eigen::Vector3d y = Eigen::Vector3d::Zero();
      for (int k = 0; k < 4; ++k) y += w(k) * T[static_cast<std::size_t>(k)];
      const Eigen::Vector3d l = Jinv * (y - x[0]);
      out.emplace_back(Eigen::Vector4d(1.0 - l.sum(), l(0), l(1), l(2)), V / 4.0);
    }
  }
  return out;
}

// ρ∫ N_i N_j over the part of element x where the interpolant of phi is positive (or not), by the
// quadrature rule on the clipped tetrahedra (independent of pieceMass's moment formula).
Eigen::Matrix4d quadraturePieceMass(const std::array<Eigen::Vector3d, 4>& x, const Eigen::Vector4d& phi, bool positive, double rho) {
  Eigen::Matrix4d out = Eigen::Matrix4d::Zero();
  for (const auto& [N, w] : pieceQuadrature(x, clipTetrahedra(x, phi, positive))) out += rho * w * N * N.transpose();
  return out;
}

TEST(Xfem, Eq22BlocksEqualTwoCopiesOfTheElement) {
  // Stiffness: two copies of the element weighted by the volume fractions (eq. 22, exact: the strain
  // is constant on each side). Consistent mass: two copies with each side's exact piece mass (eq. 22's
  // fraction weighting is not exact for the mass). Lumped mass: lumped per piece.
  TetMesh m;
  m.nodes = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.01, 0.001, 0), Eigen::Vector3d(0.002, 0.011, 0.0005),
             Eigen::Vector3d(0.001, 0.002, 0.012)};
  m.elements = {{0, 1, 2, 3}};
  m.validate();
  for (const Eigen::Vector3d& n : {Eigen::Vector3d(1, 0.4, 0.7), Eigen::Vector3d(0.2, 1, -0.3), Eigen::Vector3d(-0.1, 0.2, 1)}) {
    for (const MassKind kind : {MassKind::kConsistent, MassKind::kLumped}) {
      Assembler as(m, Material{}, kind);
      SparseMatrix K = as.pattern(), M = as.pattern();
      as.assemble(K, M);
      Enrichment enr(as, {});
      (void)enr.update(planarCut(Eigen::Vector3d(0.004, 0.004, 0.003), n, 0.05));
      ASSERT_EQ(enr.element(0).kind, CutKind::kCut);
      ASSERT_EQ(enr.enrichedNodeCount(), 4);
      const ElementCut& c = enr.element(0);
      EXPECT_NEAR(c.fraction + c.negative_fraction, 1.0, 1e-15);
      std::array<Eigen::Vector3d, 4> x;
      Eigen::Vector4d phi;
      for (int a = 0; a < 4; ++a) {
        x[static_cast<std::size_t>(a)] = m.nodes[static_cast<std::size_t>(a)];
        phi(a) = enr.phi(a);
      }
      const double rho = as.material().density, V = std::abs(m.volume(0));
      Eigen::Matrix4d ma = quadraturePieceMass(x, phi, true, rho), mb = quadraturePieceMass(x, phi, false, rho);
      EXPECT_NEAR(ma.sum(), rho * V * c.fraction, 1e-12 * rho * V);
      if (kind == MassKind::kLumped) {
        ma = (rho * V / 4.0 * c.fraction) * Eigen::Matrix4d::Identity();
        mb = (rho * V / 4.0 * c.negative_fraction) * Eigen::Matrix4d::Identity();
      }
      // T_a = [I, diag(Ψ_a)], Ψ_a,i = 1 − H_i;  T_b = [I, diag(Ψ_b)], Ψ_b,i = −H_i (enriched dofs by slot).
      Eigen::Matrix<double, 12, 24> Ta = Eigen::Matrix<double, 12, 24>::Zero(), Tb = Ta;
      Ta.leftCols<12>().setIdentity();
      Tb.leftCols<12>().setIdentity();
      for (int i = 0; i < 4; ++i) {
        const int s_i = enr.slot(i);
        const double H = c.positive[static_cast<std::size_t>(i)] ? 1.0 : 0.0;
        Ta.block<3, 3>(3 * i, 12 + 3 * s_i) = (1.0 - H) * Eigen::Matrix3d::Identity();
        Tb.block<3, 3>(3 * i, 12 + 3 * s_i) = -H * Eigen::Matrix3d::Identity();
      }
      Matrix12d Ma, Mb;
      for (int i = 0; i < 4; ++i) {
        for (int j = 0; j < 4; ++j) {
          Ma.block<3, 3>(3 * i, 3 * j) = ma(i, j) * Eigen::Matrix3d::Identity();
          Mb.block<3, 3>(3 * i, 3 * j) = mb(i, j) * Eigen::Matrix3d::Identity();
        }
      }
      const Matrix12d& Ke = as.elementK(0);
      for (const auto& [cK, cM] : {std::pair{1.0, 0.0}, std::pair{0.0, 1.0}, std::pair{2.0, 3e4}}) {
        SparseMatrix XUA;
        Eigen::MatrixXd XAA;
        enr.blocks(cK, cM, XUA, XAA);
        const Eigen::Matrix<double, 24, 24> two = Ta.transpose() * (cK * c.fraction * Ke + cM * Ma) * Ta +
                                                  Tb.transpose() * (cK * c.negative_fraction * Ke + cM * Mb) * Tb;
        EXPECT_LE((two.topLeftCorner<12, 12>() - (cK * Ke + cM * as.elementM(0))).norm(), 1e-12 * two.norm()) << "the sides add up to the element";
        EXPECT_LE((two.topRightCorner<12, 12>() - Eigen::MatrixXd(XUA)).norm(), 1e-13 * two.norm());
        EXPECT_LE((two.bottomRightCorner<12, 12>() - XAA).norm(), 1e-13 * two.norm());
      }
    }
  }
}

TEST(Xfem, EnrichedMassIsTheKineticEnergyOfTheDiscontinuousField) {
  // uᵀM u over all dofs (standard and enriched) equals ρ∫|u|² of eq. (19)'s field, integrated piece by
  // piece with displacementAt — on an inclined cut and on a 1e-4 sliver.
  const TetMesh mesh = makeBox(8, 2, 2, kBar, TetPattern::kSix);
  Material mat;
  mat.density = 1e4;
  Assembler as(mesh, mat);
  SparseMatrix K = as.pattern(), M = as.pattern();
  as.assemble(K, M);
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  for (const auto& [c, n] : {std::pair{Eigen::Vector3d(0.043, 0.0103, 0.0097), Eigen::Vector3d(1, 0.2, 0.1)},
                            std::pair{Eigen::Vector3d(0.040001, 0.01, 0.01), Eigen::Vector3d(1, 1e-3, 0)}}) {
    Enrichment enr(as, {});
    (void)enr.update(planarCut(c, n, 0.1));
    SparseMatrix MUA;
    Eigen::MatrixXd MAA;
    enr.blocks(0.0, 1.0, MUA, MAA);
    Eigen::VectorXd u(3 * mesh.nodeCount()), a(enr.enrichedDofCount());
    for (Eigen::Index i = 0; i < u.size(); ++i) u(i) = g(rng);
    for (Eigen::Index i = 0; i < a.size(); ++i) a(i) = g(rng);
    const double uMu = u.dot(M * u) + 2.0 * u.dot(MUA * a) + a.dot(MAA * a);
    double integral = 0.0;
    for (int e = 0; e < mesh.elementCount(); ++e) {
      const Tet& t = mesh.elements[static_cast<std::size_t>(e)];
      std::array<Eigen::Vector3d, 4> x;
      Eigen::Vector4d phi;
      for (int k = 0; k < 4; ++k) {
        x[static_cast<std::size_t>(k)] = mesh.nodes[t[k]];
        phi(k) = enr.phi(t[k]);
      }
      const bool cut = enr.element(e).kind == CutKind::kCut;
      for (const bool side : {true, false}) {
        if (!cut && !side) continue;
        const auto pieces = cut ? clipTetrahedra(x, phi, side) : std::vector<std::array<Eigen::Vector3d, 4>>{x};
        for (const auto& [b, w] : pieceQuadrature(x, pieces)) {
          integral += mat.density * w * enr.displacementAt(e, b, side, u, a).squaredNorm();
        }
      }
    }
    EXPECT_NEAR(uMu, integral, 1e-13 * integral) << "cut through " << c.transpose();
  }
}

TEST(Xfem, ADifferentSurfaceReplacesThePreviousCut) {
  const TetMesh mesh = makeBox(8, 2, 2, kBar, TetPattern::kSix);
  Assembler as(mesh, Material{});
  SparseMatrix K = as.pattern(), M = as.pattern();
  as.assemble(K, M);
  Enrichment enr(as, {});
  (void)enr.update(planarCut(Eigen::Vector3d(0.015, 0.01, 0.01), Eigen::Vector3d::UnitX(), 0.012));
  const int first = enr.cutElementCount();
  ASSERT_GT(first, 0);
  const EnrichmentChange change = enr.update(planarCut(Eigen::Vector3d(0.065, 0.01, 0.01), Eigen::Vector3d::UnitX(), 0.012));
  EXPECT_TRUE(change.removed);
  EXPECT_EQ(enr.cutElementCount(), first) << "the same cross-section, cut elsewhere";
  for (int e = 0; e < mesh.elementCount(); ++e) {
    if (enr.element(e).kind == CutKind::kCut) {
      EXPECT_GT(mesh.nodes[mesh.elements[static_cast<std::size_t>(e)][0]].x(), 0.05) << "element " << e << " kept the old cut";
    }
  }
}

TEST(Xfem, StandardBlockIsUntouchedByTheCut) {
  const TetMesh mesh = makeBox(8, 2, 2, kBar, TetPattern::kSix);
  XfemBody<> body(mesh, nodesWhere(mesh, [](const auto& x) { return x.x() < 1e-9; }),
                  nodesWhere(mesh, [](const auto& x) { return x.x() > 0.08 - 1e-9; }), staticOptions());
  const SparseMatrix K0 = body.fullMatrix(1.0, 0.0);
  (void)body.cut(planarCut(Eigen::Vector3d(0.045, 0.01, 0.01), Eigen::Vector3d::UnitX(), 0.03));
  ASSERT_GT(body.enrichment().enrichedDofCount(), 0);
  const SparseMatrix K1 = body.fullMatrix(1.0, 0.0);
  EXPECT_EQ(SparseMatrix(K1.topLeftCorner(K0.rows(), K0.cols()) - K0).norm(), 0.0);  // K_UU = K exactly
}

TEST(Xfem, PatchTestUniformStrainWithAnInclinedCrack) {
  for (const TetPattern pattern : {TetPattern::kFive, TetPattern::kSix}) {
    const TetMesh mesh = makeBox(4, 4, 4, Eigen::Vector3d(0.04, 0.04, 0.04), pattern);
    const auto boundary = nodesWhere(mesh, [](const auto& x) {
      return x.minCoeff() < 1e-9 || x.maxCoeff() > 0.04 - 1e-9;
    });
    BodyOptions o = staticOptions();
    o.contact_groups.assign(boundary.size(), 0);  // the whole boundary held as one: it grips both lips where the crack crosses it
    XfemBody<> body(mesh, {}, boundary, o);
    const Eigen::Vector3d n = Eigen::Vector3d(1.0, 0.35, 0.2).normalized();
    (void)body.cut(planarCut(Eigen::Vector3d(0.021, 0.019, 0.02), n, 0.05));
    ASSERT_GT(body.enrichment().enrichedDofCount(), 0);
    // Any stress in the crack's plane leaves its faces traction-free: the uniform strain is exact.
    const Eigen::Vector3d t1 = n.unitOrthogonal(), t2 = n.cross(t1);
    const Eigen::Matrix3d sigma = 300.0 * t1 * t1.transpose() - 120.0 * t2 * t2.transpose() + 80.0 * (t1 * t2.transpose() + t2 * t1.transpose());
    const Material& mat = o.material;
    const Eigen::Matrix3d eps = ((1.0 + mat.poisson_ratio) * sigma - mat.poisson_ratio * sigma.trace() * Eigen::Matrix3d::Identity()) /
                                mat.youngs_modulus;
    Eigen::VectorXd up(3 * static_cast<Eigen::Index>(boundary.size()));
    for (std::size_t k = 0; k < boundary.size(); ++k) up.segment<3>(3 * static_cast<Eigen::Index>(k)) = eps * mesh.nodes[boundary[k]];
    ASSERT_EQ(body.step(up), Status::kOk);
    double err = 0.0, scale = 0.0;
    for (int i = 0; i < mesh.nodeCount(); ++i) {
      const Eigen::Vector3d exact = eps * mesh.nodes[static_cast<std::size_t>(i)];
      err = std::max(err, (body.displacement().segment<3>(3 * i) - exact).norm());
      scale = std::max(scale, exact.norm());
    }
    EXPECT_LE(err, 1e-12 * scale);
    EXPECT_LE(body.enrichedDisplacement().cwiseAbs().maxCoeff(), 1e-12 * scale);
  }
}

TEST(Xfem, LinearJumpFieldIsReproducedExactly) {
  const TetMesh mesh = makeBox(4, 4, 4, Eigen::Vector3d(0.04, 0.04, 0.04), TetPattern::kSix);
  Assembler as(mesh, Material{});
  SparseMatrix K = as.pattern(), M = as.pattern();
  as.assemble(K, M);
  Enrichment enr(as, {}, EnrichmentOptions{true, 0.0});
  const Eigen::Vector3d n = Eigen::Vector3d(1.0, 0.35, 0.2).normalized();
  (void)enr.update(planarCut(Eigen::Vector3d(0.021, 0.019, 0.02), n, 0.05));
  ASSERT_GT(enr.cutElementCount(), 10);
  Eigen::Matrix3d eps, G;
  eps << 1e-3, 2e-4, 0, 1e-4, -4e-4, 3e-4, 0, 2e-4, 5e-4;
  G << 2e-3, -1e-3, 4e-4, 0, 3e-3, 1e-3, 1e-3, 0, -2e-3;
  const Eigen::Vector3d j0(1e-4, -2e-4, 3e-5);
  const auto jump = [&](const Eigen::Vector3d& x) -> Eigen::Vector3d { return j0 + G * x; };
  Eigen::VectorXd u(3 * mesh.nodeCount()), a = Eigen::VectorXd::Zero(enr.enrichedDofCount());
  for (int i = 0; i < mesh.nodeCount(); ++i) {
    const Eigen::Vector3d& x = mesh.nodes[static_cast<std::size_t>(i)];
    const bool pos = enr.slot(i) >= 0 ? enr.phi(i) > 0.0 : (x - Eigen::Vector3d(0.021, 0.019, 0.02)).dot(n) > 0.0;
    u.segment<3>(3 * i) = eps * x + (pos ? jump(x) : Eigen::Vector3d::Zero());
    if (enr.slot(i) >= 0) a.segment<3>(3 * enr.slot(i)) = jump(x);  // a_j = J(x_j)
  }
  std::mt19937_64 rng(fulcrum::test::kSeed + 801);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int checked = 0;
  for (int e = 0; e < mesh.elementCount(); ++e) {
    if (enr.element(e).kind != CutKind::kCut) continue;
    const Tet& t = mesh.elements[static_cast<std::size_t>(e)];
    bool all = true;
    for (int i : t) all = all && enr.slot(i) >= 0;
    ASSERT_TRUE(all) << "element " << e << ": a cut element with an unenriched node";
    for (int k = 0; k < 20; ++k) {
      Eigen::Vector4d b(U(rng), U(rng), U(rng), U(rng));
      b /= b.sum();
      Eigen::Vector3d x = Eigen::Vector3d::Zero();
      double phi = 0.0;
      for (int i = 0; i < 4; ++i) {
        x += b(i) * mesh.nodes[t[i]];
        phi += b(i) * enr.phi(t[i]);
      }
      const Eigen::Vector3d exact = eps * x + (phi > 0.0 ? jump(x) : Eigen::Vector3d::Zero());
      EXPECT_LE((enr.displacementAt(e, b, phi > 0.0, u, a) - exact).norm(), 1e-12 * exact.norm() + 1e-18);
      ++checked;
    }
  }
  EXPECT_GT(checked, 200);
}

TEST(Xfem, FullySeparatedBarCarriesNoForceAndOpensByThePull) {
  const TetMesh mesh = makeBox(8, 2, 2, kBar, TetPattern::kSix);
  const auto fixed = nodesWhere(mesh, [](const auto& x) { return x.x() < 1e-9; });
  const auto pulled = nodesWhere(mesh, [](const auto& x) { return x.x() > 0.08 - 1e-9; });
  XfemBody<> body(mesh, fixed, pulled, staticOptions());
  const double pull = 1e-3;
  const double r_uncut = pullReaction(body, pull);
  EXPECT_GT(r_uncut, 0.0);
  (void)body.cut(planarCut(Eigen::Vector3d(0.045, 0.01, 0.01), Eigen::Vector3d::UnitX(), 0.03));
  EXPECT_EQ(body.enrichment().cutElementCount(), 2 * 2 * 6);
  const double r_cut = pullReaction(body, pull);
  EXPECT_LE(std::abs(r_cut), 1e-12 * r_uncut);
  // The jump across the cut equals the pull.
  for (int e = 0; e < mesh.elementCount(); ++e) {
    if (body.enrichment().element(e).kind != CutKind::kCut) continue;
    const Eigen::Vector4d b = Eigen::Vector4d::Constant(0.25);
    const Eigen::Vector3d jump = body.enrichment().displacementAt(e, b, true, body.displacement(), body.enrichedDisplacement()) -
                                 body.enrichment().displacementAt(e, b, false, body.displacement(), body.enrichedDisplacement());
    const int node0 = mesh.elements[static_cast<std::size_t>(e)][0];
    const bool positive_is_right = (body.enrichment().phi(node0) > 0.0) == (mesh.nodes[static_cast<std::size_t>(node0)].x() > 0.045);
    EXPECT_LE((jump - (positive_is_right ? 1.0 : -1.0) * Eigen::Vector3d(pull, 0, 0)).norm(), 1e-9 * pull);
  }
}

TEST(Xfem, DeeperCutsLowerTheReactionMonotonically) {
  const Eigen::Vector3d size(0.08, 0.02, 0.02);
  const TetMesh mesh = makeBox(16, 4, 8, size, TetPattern::kSix);
  const auto fixed = nodesWhere(mesh, [](const auto& x) { return x.x() < 1e-9; });
  const auto pulled = nodesWhere(mesh, [](const auto& x) { return x.x() > 0.08 - 1e-9; });
  double previous = 0.0;
  for (int k = 0; k <= 6; ++k) {
    XfemBody<> body(mesh, fixed, pulled, staticOptions());
    if (k > 0) {
      const double depth = 0.02 * k / 8.0 + 1e-4;  // from the top face z = 0.02 down
      CutSurface s;
      for (double y = -0.01; y <= 0.0301; y += 0.02) s.addBladeSegment(Eigen::Vector3d(0.0425, y, 0.02 - depth), Eigen::Vector3d(0.0425, y, 0.03));
      (void)body.cut(s);
    }
    const double r = pullReaction(body, 1e-3);
    if (k > 0) {
      EXPECT_LT(r, previous) << "depth " << k << "/8";
    }
    previous = r;
  }
}

int zeroEigenvalues(const SparseMatrix& K) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es{Eigen::MatrixXd(K)};
  const double top = es.eigenvalues().maxCoeff();
  return static_cast<int>((es.eigenvalues().array().abs() < 1e-10 * top).count());
}

TEST(Xfem, FreeBarHasSixRigidModesUncutAndTwelveCut) {
  const TetMesh mesh = makeBox(8, 2, 2, kBar, TetPattern::kFive);
  Assembler as(mesh, Material{});
  SparseMatrix K = as.pattern(), M = as.pattern();
  as.assemble(K, M);
  EXPECT_EQ(zeroEigenvalues(K), 6);
  Enrichment enr(as, {});
  (void)enr.update(planarCut(Eigen::Vector3d(0.043, 0.01, 0.01), Eigen::Vector3d(1, 0.1, -0.05), 0.03));
  SparseMatrix KUA;
  Eigen::MatrixXd KAA;
  enr.blocks(1.0, 0.0, KUA, KAA);
  const int n3 = static_cast<int>(K.rows()), m = enr.enrichedDofCount();
  Eigen::MatrixXd full(n3 + m, n3 + m);
  full << Eigen::MatrixXd(K), Eigen::MatrixXd(KUA), Eigen::MatrixXd(KUA).transpose(), KAA;
  EXPECT_EQ(zeroEigenvalues(full.sparseView()), 12);
}

// A bar clamped at x = 0, pulled at x = L, cut at x_c = 0.04 + s·h through the lower half (z ≤ H/2).
double xfemHalfCut(double s, bool front_rule, int nx = 16) {
  const TetMesh mesh = makeBox(nx, 2, 2, kBar, TetPattern::kSix);
  BodyOptions o = staticOptions();
  o.enrichment.front_rule = front_rule;
  XfemBody<> body(mesh, nodesWhere(mesh, [](const auto& x) { return x.x() < 1e-9; }),
                  nodesWhere(mesh, [](const auto& x) { return x.x() > 0.08 - 1e-9; }), o);
  CutSurface cut;
  const double xc = 0.04 + s * 0.08 / nx;
  for (double y = -0.01; y <= 0.0301; y += 0.02) cut.addBladeSegment(Eigen::Vector3d(xc, y, 0.0101), Eigen::Vector3d(xc, y, -0.01));
  (void)body.cut(cut);
  return pullReaction(body, 1e-3);
}

// The same crack in a conforming mesh: node plane x_4 moved onto the crack, its nodes below z = H/2
// duplicated for the elements on the right.
double conformingHalfCut(double s, int nx = 16) {
  TetMesh mesh = makeBox(nx, 2, 2, kBar, TetPattern::kSix);
  const double xc = 0.04 + s * 0.08 / nx;
  for (auto& x : mesh.nodes) {
    if (std::abs(x.x() - 0.04) < 1e-9) x.x() = xc;
  }
  std::vector<int> twin(static_cast<std::size_t>(mesh.nodeCount()), -1);
  for (int i = 0, n = mesh.nodeCount(); i < n; ++i) {
    const Eigen::Vector3d x = mesh.nodes[static_cast<std::size_t>(i)];
    if (std::abs(x.x() - xc) < 1e-9 && x.z() < 0.01 - 1e-9) {
      twin[static_cast<std::size_t>(i)] = mesh.nodeCount();
      mesh.nodes.push_back(x);
    }
  }
  for (Tet& t : mesh.elements) {
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (int i : t) centroid += 0.25 * mesh.nodes[static_cast<std::size_t>(i)];
    if (centroid.x() < xc) continue;
    for (int& i : t) {
      if (twin[static_cast<std::size_t>(i)] >= 0) i = twin[static_cast<std::size_t>(i)];
    }
  }
  mesh.validate(true);
  XfemBody<> body(mesh, nodesWhere(mesh, [](const auto& x) { return x.x() < 1e-9; }),
                  nodesWhere(mesh, [](const auto& x) { return x.x() > 0.08 - 1e-9; }), staticOptions());
  return pullReaction(body, 1e-3);
}

TEST(Xfem, AgreesWithAConformingMeshAndNeedsTheFrontRule) {
  // A 32×2×2 bar resolves the field around the crack well enough that the two discretisations differ
  // by the sliver's own effect (16×2×2: up to 0.14·s; 0.17·s there with a 1e-3 drop threshold).
  for (const double s : {0.3, 0.1, 0.03, 0.01, 0.003}) {
    const double rx = xfemHalfCut(s, true, 32), rc = conformingHalfCut(s, 32);
    const double err = std::abs(rx / rc - 1.0);
    RecordProperty(("sliver_" + std::to_string(s)).c_str(), std::to_string(err / s) + "*s");
    EXPECT_LE(err, 0.1 * s) << "sliver fraction " << s << ": XFEM " << rx << " N, conforming " << rc << " N";
  }
  // Without the front rule the nodes on the front carry the jump into the uncut front elements: a
  // spurious crack opens along their faces and the bar is too soft.
  const double rx = xfemHalfCut(0.1, false), rc = conformingHalfCut(0.1);
  RecordProperty("no_front_rule_0.1", std::to_string(std::abs(rx / rc - 1.0)));
  EXPECT_GT(std::abs(rx / rc - 1.0), 0.05) << "without the front rule: XFEM " << rx << " N, conforming " << rc << " N";
  EXPECT_LT(rx, rc);
}

double scaledCondition(const SparseMatrix& A) {
  const Eigen::VectorXd d = Eigen::VectorXd(A.diagonal()).cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd S = d.asDiagonal() * Eigen::MatrixXd(A) * d.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(S);
  return es.eigenvalues().maxCoeff() / es.eigenvalues().minCoeff();
}

// κ₂ = λ_max/λ_min (∞ when not positive definite).
double plainCondition(const SparseMatrix& A) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es{Eigen::MatrixXd(A)};
  return es.eigenvalues().minCoeff() > 0.0 ? es.eigenvalues().maxCoeff() / es.eigenvalues().minCoeff()
                                           : std::numeric_limits<double>::infinity();
}

// κ₂ of the Jacobi-scaled matrix (unit diagonal), the conditioning an LDLᵀ sees.
double schurCondition(const SparseMatrix& A, int nf) {
  const int m = static_cast<int>(A.rows()) - nf;
  const Eigen::MatrixXd D(A);
  const Eigen::MatrixXd S =
      D.bottomRightCorner(m, m) - D.bottomLeftCorner(m, nf) * D.topLeftCorner(nf, nf).llt().solve(D.topRightCorner(nf, m));
  return scaledCondition(S.sparseView());
}

TEST(Xfem, SliversNeedNoDropForConditioning) {
  // The default (drop threshold 0) enriches every node whose far side has volume. A sliver's enriched
  // dof has a small diagonal, not a near-dependence: after Jacobi scaling (what an LDLᵀ sees) the
  // enriched block's Schur complement stays ≤ 1e3 whatever the sliver, while the unscaled matrix
  // becomes nearly singular. The old threshold 1e-3 bounded the unscaled κ₂ too, but bonded the
  // sliver to the far side (SliverAndBoundaryCutsSeparateExactly).
  const TetMesh mesh = makeBox(8, 2, 2, kBar, TetPattern::kSix);
  const auto fixed = nodesWhere(mesh, [](const auto& x) { return x.x() < 1e-9; });
  const auto pulled = nodesWhere(mesh, [](const auto& x) { return x.x() > 0.08 - 1e-9; });
  ASSERT_EQ(BodyOptions{}.enrichment.drop_threshold, 0.0);
  XfemBody<> reference(mesh, fixed, pulled, staticOptions());
  const double uncut = scaledCondition(reference.enlargedMatrix()), uncut_plain = plainCondition(reference.enlargedMatrix());
  for (const double s : {1e-2, 1e-4, 1e-6, 1e-8}) {
    for (const Eigen::Vector3d& n : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(1, 1e-3, -2e-3)}) {
      for (const double drop : {1e-3, 0.0}) {
        BodyOptions o = staticOptions();
        o.enrichment.drop_threshold = drop;
        XfemBody<> body(mesh, fixed, pulled, o);
        (void)body.cut(planarCut(Eigen::Vector3d(0.04 + s * 0.01, 0.01, 0.01), n, 0.03));
        const SparseMatrix A = body.enlargedMatrix();
        const double plain = plainCondition(A), full = scaledCondition(A);
        const double schur = schurCondition(A, static_cast<int>(body.freeDofs().size()));
        ::testing::Test::RecordProperty(("kappa_s" + std::to_string(s) + "_tilt" + std::to_string(n.y()) + "_drop" + std::to_string(drop)).c_str(),
                                        std::to_string(plain) + " scaled " + std::to_string(full) + " schur " + std::to_string(schur));
        EXPECT_LE(schur, 1e3) << "sliver " << s << " drop " << drop;
        if (drop > 0.0) {
          EXPECT_LE(full, 10.0 * uncut) << "sliver " << s;
          EXPECT_LE(plain, 10.0 * uncut_plain) << "sliver " << s << " (uncut " << uncut_plain << ")";
        } else if (s <= 1e-4 && n.y() == 0.0) {
          EXPECT_GT(plain, 1e10) << "unscaled, the sliver's enriched dofs are nearly singular";
        }
      }
    }
  }
}

// R_cut/R_uncut of a pure pull along x after the full cut through c with normal n.
double pullRatioAfterCut(const TetMesh& mesh, const Eigen::Vector3d& c, const Eigen::Vector3d& n, double drop = 0.0) {
  const auto fixed = nodesWhere(mesh, [](const auto& x) { return x.x() < 1e-9; });
  const auto pulled = nodesWhere(mesh, [](const auto& x) { return x.x() > 0.08 - 1e-9; });
  BodyOptions o = staticOptions();
  o.enrichment.drop_threshold = drop;
  XfemBody<> uncut(mesh, fixed, pulled, o), body(mesh, fixed, pulled, o);
  const double r0 = pullReaction(uncut, 1e-3);
  (void)body.cut(planarCut(c, n, 0.05));
  return std::abs(pullReaction(body, 1e-3)) / r0;
}

TEST(Xfem, SliverAndBoundaryCutsSeparateExactly) {
  // Issue 20's cases: cuts in the first and last element layers (next to the clamp and the tool,
  // whose nodes are now enriched: a constraint holds its own node's side), slivers down to 1e-8 of an
  // element, a plane through a clamped corner node and one through a node of the pulled face.
  for (const TetPattern pattern : {TetPattern::kSix, TetPattern::kFive}) {
    const TetMesh mesh = makeBox(8, 2, 2, kBar, pattern);
    struct Cut {
      Eigen::Vector3d c, n;
      const char* what;
    };
    std::vector<Cut> cuts = {{{0.005, 0.01, 0.01}, {1, 0, 0}, "first layer"},
                             {{0.075, 0.01, 0.01}, {1, 0, 0}, "last layer"},
                             {{0.005, 0.01, 0.01}, {1, 0.3, -0.2}, "first layer, through the clamped corner node (0, 0.02, 0)"},
                             {{0.075, 0.01, 0.01}, {1, 0.3, -0.2}, "last layer, through a node of the pulled face"}};
    for (const double s : {3e-2, 1e-2, 1e-4, 1e-6, 1e-8}) {
      cuts.push_back({{0.04 + s * 0.01, 0.01, 0.01}, {1, 0, 0}, "sliver past a node plane"});
      cuts.push_back({{0.04 + s * 0.01, 0.01, 0.01}, {1, 0.3, -0.2}, "inclined, near a node plane"});
    }
    for (const Cut& cut : cuts) {
      const double ratio = pullRatioAfterCut(mesh, cut.c, cut.n);
      EXPECT_LE(ratio, 1e-10) << cut.what << " at x = " << cut.c.x() << ", pattern " << static_cast<int>(pattern);
    }
  }
  // The old rules, for the record: constrained nodes never enriched and a drop threshold each leak.
  const TetMesh mesh = makeBox(8, 2, 2, kBar, TetPattern::kSix);
  EXPECT_GT(pullRatioAfterCut(mesh, {0.0403, 0.01, 0.01}, {1, 0, 0}, 1e-4), 1e-6) << "a drop threshold bonds the sliver";
}

TEST(Xfem, TouchingElementsAreCutWithFractionOne) {
  // A node exactly on the plane counts as negative (H_i = 0); a tetrahedron on the positive side that
  // touches the plane only there is cut with fraction 1, so that node's enrichment reaches it.
  CutSurface s = planarCut(Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d::UnitX(), 1.0);
  const std::array<Eigen::Vector3d, 4> x = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(1, 1, 0), Eigen::Vector3d(1, 0, 1)};
  Eigen::Vector4d phi;
  for (int a = 0; a < 4; ++a) phi(a) = s.signedDistance(x[static_cast<std::size_t>(a)]);
  if (phi(1) < 0.0) phi = -phi;  // orient: the three others positive
  phi(0) = 0.0;
  EXPECT_EQ(s.classify(x, phi, 1e-12), CutKind::kCut);
  EXPECT_EQ(positiveVolumeFraction(phi), 1.0);
  EXPECT_EQ(positiveVolumeFraction(-phi), 0.0);
  // Touching the plane beyond the surface's edge: not cut.
  CutSurface small = planarCut(Eigen::Vector3d(0.0, 5.0, 5.0), Eigen::Vector3d::UnitX(), 1.0);
  EXPECT_EQ(small.classify(x, phi, 1e-12), CutKind::kUncut);
  // All negative or on the plane: not cut.
  EXPECT_EQ(s.classify(x, Eigen::Vector4d(0.0, -1.0, -1.0, -1.0), 1e-12), CutKind::kUncut);
}

TEST(Xfem, ReactionIsTheToolsForceWithAppliedForcesIncluded) {
  // Held only by the tool (every node of the face x = L prescribed), uncut and half cut, under nodal
  // "gravity" on every node — contact nodes included — and an extra force on the contact nodes; static,
  // and settled Newmark and backward Euler: in equilibrium the tool
  // carries the whole load, Σ reaction = −Σ f, per direction. (The reaction used to omit the
  // applied force at the contact dofs: 14 % off under gravity.)
  const TetMesh mesh = makeBox(8, 2, 2, kBar, TetPattern::kSix);
  const auto tool = nodesWhere(mesh, [](const auto& x) { return x.x() > 0.08 - 1e-9; });
  for (const bool cut : {false, true}) {
    for (const TimeScheme scheme : {TimeScheme::kStatic, TimeScheme::kNewmark, TimeScheme::kBackwardEuler}) {
      BodyOptions o = staticOptions();
      o.scheme = scheme;
      o.dt = 1e-2;
      o.rayleigh_alpha = 20.0;  // about critical for the first bending mode (~10 rad/s): the body settles
      o.rayleigh_beta = 1e-3;
      XfemBody<> body(mesh, {}, tool, o);
      if (cut) {  // through the lower half: the body stays in one piece
        CutSurface half;
        for (double y = -0.01; y <= 0.0301; y += 0.02) half.addBladeSegment(Eigen::Vector3d(0.063, y, 0.0101), Eigen::Vector3d(0.063, y, -0.01));
        (void)body.cut(half);
        ASSERT_GT(body.enrichment().cutElementCount(), 0);
      }
      Eigen::VectorXd f = Eigen::VectorXd::Zero(3 * mesh.nodeCount());
      for (int i = 0; i < mesh.nodeCount(); ++i) f(3 * i + 2) = -9.81e-3;
      for (int i : tool) f(3 * i) += 2e-3;
      // The tool holds the body displaced (static) or in place (dynamic: under Newmark a jump of a
      // prescribed displacement leaves those dofs' velocity alternating, undamped, forever).
      const Eigen::VectorXd up = Eigen::VectorXd::Constant(3 * static_cast<Eigen::Index>(tool.size()), scheme == TimeScheme::kStatic ? 1e-4 : 0.0);
      for (int k = 0; k < (scheme == TimeScheme::kStatic ? 1 : 600); ++k) ASSERT_EQ(body.step(up, &f), Status::kOk);
      for (int d = 0; d < 3; ++d) {
        double total = 0.0, load = 0.0;
        for (std::size_t a = 0; a < tool.size(); ++a) total += body.reaction()(3 * static_cast<Eigen::Index>(a) + d);
        for (int i = 0; i < mesh.nodeCount(); ++i) load += f(3 * i + d);
        EXPECT_NEAR(total, -load, 1e-10) << "direction " << d << (cut ? ", cut" : "") << ", scheme " << static_cast<int>(scheme);
      }
      // contactForce at the last contact displacement is the reaction.
      Eigen::VectorXd fc(up.size());
      ASSERT_EQ(body.contactForce(up, fc), Status::kOk);
      EXPECT_LE((fc - body.reaction()).norm(), 1e-14 * body.reaction().norm());
    }
  }
}

template <class Backend>
void compareSolvers() {
  const TetMesh mesh = makeBox(8, 4, 4, kBar, TetPattern::kFive);
  const auto fixed = nodesWhere(mesh, [](const auto& x) { return x.x() < 1e-9; });
  const auto pulled = nodesWhere(mesh, [](const auto& x) { return x.x() > 0.08 - 1e-9 && x.z() > 0.02 - 1e-9; });
  BodyOptions o;
  o.rayleigh_beta = 0.01;
  o.rayleigh_alpha = 0.5;
  BodyOptions mono = o;
  mono.refactor_every_cut = true;
  BodyOptions small = o;
  small.max_border = 24;  // `absorbing` refactors when its border fills: enriched dofs move into the base
  small.background_refactor = false;
  BodyOptions bg = o;
  bg.max_border = 36;  // `background` factors in the background once its border passes 18 dofs
  XfemBody<Backend> inc(mesh, fixed, pulled, o), rebuilt(mesh, fixed, pulled, o), absorbing(mesh, fixed, pulled, small),
      background(mesh, fixed, pulled, bg);
  XfemBody<EigenLdlt> monolithic(mesh, fixed, pulled, mono);
  CutSurface s;
  const long solves0 = inc.solver().borderSolves();
  int cut_elements = 0;
  for (int k = 0; k <= 8; ++k) {
    s.addBladeSegment(Eigen::Vector3d(0.02 + 0.005 * k, 0.011, 0.008), Eigen::Vector3d(0.02 + 0.005 * k, 0.011, 0.03));
    if (k == 0) continue;
    (void)inc.cut(s);
    (void)absorbing.cut(s);
    (void)background.cut(s);
    ASSERT_EQ(background.step(Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(pulled.size()))), Status::kOk);  // while it factors
    (void)monolithic.cut(s);
    cut_elements = inc.enrichment().cutElementCount();
  }
  (void)rebuilt.cut(s);
  ASSERT_GT(inc.enrichment().enrichedDofCount(), 0);
  EXPECT_EQ(inc.enrichment().enrichedDofCount(), rebuilt.enrichment().enrichedDofCount());
  EXPECT_EQ(inc.absorbedNodes(), 0) << "the incremental body kept every enriched dof in the border";
  EXPECT_GT(absorbing.absorbedNodes(), 0) << "the small border refactored";
  (void)background.adoptRefactor(true);
  EXPECT_GT(background.backgroundRefactorCount(), 0) << background.enrichment().enrichedDofCount() << " enriched, " << background.refactorCount() << " refactors, absorbed " << background.absorbedNodes();
  EXPECT_EQ(background.refactorCount(), 1 + background.backgroundRefactorCount()) << "every refactor after the first ran in the background";
  EXPECT_FALSE(background.refactorPending());
  ::testing::Test::RecordProperty("border_solves_per_cut_element", std::to_string(double(inc.solver().borderSolves() - solves0) / cut_elements));
  Eigen::VectorXd up = Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(pulled.size()));
  for (int step = 0; step < 5; ++step) {
    for (Eigen::Index k = 0; k < up.size(); k += 3) up(k + 2) = 2e-4 * (step + 1);
    ASSERT_EQ(inc.step(up), Status::kOk);
    ASSERT_EQ(rebuilt.step(up), Status::kOk);
    ASSERT_EQ(monolithic.step(up), Status::kOk);
    ASSERT_EQ(absorbing.step(up), Status::kOk);
    ASSERT_EQ(background.step(up), Status::kOk);
    const double scale = inc.displacement().norm();
    EXPECT_LE((inc.displacement() - monolithic.displacement()).norm(), 1e-10 * scale);
    EXPECT_LE((inc.enrichedDisplacement() - monolithic.enrichedDisplacement()).norm(), 1e-10 * scale);
    EXPECT_LE((inc.displacement() - rebuilt.displacement()).norm(), 1e-10 * scale);
    EXPECT_LE((absorbing.displacement() - monolithic.displacement()).norm(), 1e-10 * scale);
    EXPECT_LE((absorbing.enrichedDisplacement() - monolithic.enrichedDisplacement()).norm(), 1e-10 * scale);
    EXPECT_LE((background.enrichedDisplacement() - monolithic.enrichedDisplacement()).norm(), 1e-10 * scale);
    EXPECT_LE((inc.reaction() - monolithic.reaction()).norm(), 1e-10 * inc.reaction().norm());
  }
  EXPECT_LE((inc.contactStiffness() - monolithic.contactStiffness()).norm(), 1e-10 * monolithic.contactStiffness().norm());
  // The condensed stiffness is the derivative of the step's reaction with respect to the contact
  // displacement: redo the last step from the same state with a different contact displacement.
  XfemBody<Backend> twin(mesh, fixed, pulled, o);
  (void)twin.cut(s);
  Eigen::VectorXd up2 = up;
  for (int step = 0; step < 5; ++step) {
    for (Eigen::Index k = 0; k < up.size(); k += 3) up(k + 2) = 2e-4 * (step + 1);
    up2 = up;
    if (step == 4) up2.array() += 1e-4;
    ASSERT_EQ(twin.step(up2), Status::kOk);
  }
  const Eigen::VectorXd df = twin.reaction() - inc.reaction(), dfp = inc.contactStiffness() * (up2 - up);
  EXPECT_LE((df - dfp).norm(), 1e-8 * dfp.norm());
  Eigen::VectorXd predicted(up.size());
  // A static body is exactly linear in the contact displacement from any state.
  BodyOptions st = o;
  st.scheme = TimeScheme::kStatic;
  XfemBody<Backend> stat(mesh, fixed, pulled, st);
  (void)stat.cut(s);
  ASSERT_EQ(stat.step(up), Status::kOk);
  ASSERT_EQ(stat.contactForce(up2, predicted), Status::kOk);
  ASSERT_EQ(stat.step(up2), Status::kOk);
  EXPECT_LE((predicted - stat.reaction()).norm(), 1e-9 * stat.reaction().norm());
}

TEST(Xfem, FactorOnceSchurEqualsMonolithicAndRebuiltCholmod) { compareSolvers<CholmodLdlt>(); }
TEST(Xfem, FactorOnceSchurEqualsMonolithicAndRebuiltEigen) { compareSolvers<EigenLdlt>(); }

// Total energy ½u̇ᵀMu̇ + ½uᵀKu − fᵀu under a constant load, from rest, with a cut.
std::vector<double> energyHistory(double beta, TimeScheme scheme, int steps, double* peak = nullptr) {
  const TetMesh mesh = makeBox(8, 2, 2, kBar, TetPattern::kSix);
  BodyOptions o;
  o.scheme = scheme;
  o.rayleigh_beta = beta;
  o.dt = 1e-3;
  XfemBody<> body(mesh, nodesWhere(mesh, [](const auto& x) { return x.x() < 1e-9; }), {}, o);
  (void)body.cut(planarCut(Eigen::Vector3d(0.045, 0.01, 0.005), Eigen::Vector3d(1, 0, 0.3), 0.03));
  Eigen::VectorXd f = Eigen::VectorXd::Zero(3 * mesh.nodeCount());
  for (int i = 0; i < mesh.nodeCount(); ++i) f(3 * i + 2) = -1e-3;
  std::vector<double> out;
  const Eigen::VectorXd none(0);
  for (int k = 0; k < steps; ++k) {
    EXPECT_EQ(body.step(none, &f), Status::kOk);
    out.push_back(body.energy() - f.dot(body.displacement()));
    if (peak != nullptr) *peak = std::max(*peak, body.energy());
  }
  return out;
}

TEST(Xfem, NewmarkConservesEnergyAndDampingNeverAddsIt) {
  // From rest H = E − f·u starts at 0; Newmark keeps it there up to rounding, measured against the peak
  // mechanical energy E.
  double scale = 0.0;
  const auto h = energyHistory(0.0, TimeScheme::kNewmark, 1000, &scale);
  ASSERT_GT(scale, 0.0);
  for (double e : h) EXPECT_LE(std::abs(e), 1e-6 * scale);
  for (const TimeScheme scheme : {TimeScheme::kNewmark, TimeScheme::kBackwardEuler}) {
    const auto d = energyHistory(scheme == TimeScheme::kNewmark ? 1e-3 : 0.0, scheme, 300);
    for (std::size_t k = 1; k < d.size(); ++k) EXPECT_LE(d[k], d[k - 1] + 1e-12 * scale) << "step " << k;
  }
}

TEST(Xfem, StepAndContactForceAllocateNothing) {
  const TetMesh mesh = makeBox(8, 2, 2, kBar, TetPattern::kSix);
  const auto fixed = nodesWhere(mesh, [](const auto& x) { return x.x() < 1e-9; });
  const auto pulled = nodesWhere(mesh, [](const auto& x) { return x.x() > 0.08 - 1e-9; });
  XfemBody<CholmodLdlt> a(mesh, fixed, pulled, BodyOptions{});
  XfemBody<EigenLdlt> b(mesh, fixed, pulled, BodyOptions{});
  const CutSurface s = planarCut(Eigen::Vector3d(0.045, 0.01, 0.01), Eigen::Vector3d::UnitX(), 0.03);
  (void)a.cut(s);
  (void)b.cut(s);
  Eigen::VectorXd up = Eigen::VectorXd::Constant(3 * static_cast<Eigen::Index>(pulled.size()), 1e-4), f(up.size());
  ASSERT_EQ(a.step(up), Status::kOk);  // CHOLMOD allocates its solve workspaces on the first call
  ASSERT_EQ(b.step(up), Status::kOk);
  FULCRUM_EXPECT_NO_ALLOCATION((void)a.step(up));
  FULCRUM_EXPECT_NO_ALLOCATION((void)b.step(up));
  FULCRUM_EXPECT_NO_ALLOCATION((void)a.contactForce(up, f));
  // Bad input: a status, nothing changed.
  const Eigen::VectorXd before = a.displacement();
  up(0) = std::nan("");
  EXPECT_EQ(a.step(up), Status::kNonFiniteInput);
  EXPECT_EQ(a.contactForce(up, f), Status::kNonFiniteInput);
  EXPECT_EQ(a.displacement(), before);
  EXPECT_EQ(a.step(Eigen::VectorXd(2)), Status::kInvalidArgument);
  EXPECT_THROW(XfemBody<>(mesh, {}, {}, staticOptions()), InvalidInput);  // rigid motions left free
  EXPECT_THROW(XfemBody<>(mesh, {0}, {0}, staticOptions()), InvalidInput);
  for (const double drop : {std::nan(""), -1e-3, 1.0, std::numeric_limits<double>::infinity()}) {
    BodyOptions o = staticOptions();
    o.enrichment.drop_threshold = drop;
    EXPECT_THROW(XfemBody<>(mesh, {0}, {1}, o), InvalidInput) << "drop threshold " << drop;
  }
  for (const double damping : {std::nan(""), -1.0, std::numeric_limits<double>::infinity()}) {
    BodyOptions o = staticOptions();
    o.rayleigh_beta = damping;
    EXPECT_THROW(XfemBody<>(mesh, {0}, {1}, o), InvalidInput) << "rayleigh_beta " << damping;
    o = staticOptions();
    o.rayleigh_alpha = damping;
    EXPECT_THROW(XfemBody<>(mesh, {0}, {1}, o), InvalidInput) << "rayleigh_alpha " << damping;
  }
  {  // every node held: nothing to solve, said as such
    std::vector<int> all(static_cast<std::size_t>(mesh.nodeCount()));
    for (int i = 0; i < mesh.nodeCount(); ++i) all[static_cast<std::size_t>(i)] = i;
    try {
      XfemBody<> held(mesh, all, {}, staticOptions());
      ADD_FAILURE() << "a body without a free node was accepted";
    } catch (const InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find("no free node"), std::string::npos) << e.what();
    }
  }
  BodyOptions g = staticOptions();
  g.contact_groups = {0, 1};  // two groups for one contact node
  EXPECT_THROW(XfemBody<>(mesh, {0}, {1}, g), InvalidInput);
  g.contact_groups = {-1};
  EXPECT_THROW(XfemBody<>(mesh, {0}, {1}, g), InvalidInput);
}

// A cut that frees part of the body (a bar clamped at one end only, cut through) leaves an enlarged
// system that no constraint holds: `cut` throws and the body is as before — same cut, same solution.
template <class Backend>
void failedCutChangesNothing() {
  const TetMesh mesh = makeBox(8, 2, 2, kBar, TetPattern::kSix);
  const auto fixed = nodesWhere(mesh, [](const auto& x) { return x.x() < 1e-9; });
  const auto pressed = nodesWhere(mesh, [](const auto& x) { return std::abs(x.x() - 0.03) < 1e-9 && x.z() > 0.02 - 1e-9; });
  BodyOptions o = staticOptions();
  XfemBody<Backend> body(mesh, fixed, pressed, o), twin(mesh, fixed, pressed, o);
  // A vertical blade at x = 0.051 from z = z0 up, swept across the width.
  const auto section = [](double z0) {
    CutSurface c;
    for (double y : {-0.01, 0.01, 0.03}) c.addBladeSegment(Eigen::Vector3d(0.051, y, z0), Eigen::Vector3d(0.051, y, 0.03));
    return c;
  };
  // A first cut through the top layer that leaves the body connected.
  const CutSurface partial = section(0.007);
  ASSERT_FALSE(body.cut(partial).empty());
  (void)twin.cut(partial);
  Eigen::VectorXd up = Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(pressed.size()));
  for (Eigen::Index k = 2; k < up.size(); k += 3) up(k) = -1e-4;
  ASSERT_EQ(body.step(up), Status::kOk);
  ASSERT_EQ(twin.step(up), Status::kOk);
  const int cut_before = body.enrichment().cutElementCount(), dofs_before = body.enrichment().enrichedDofCount();
  const Eigen::VectorXd u_before = body.displacement();
  // Through the whole section: the part beyond x = 0.051 floats.
  const CutSurface through = section(-0.01);
  const std::string message = test::invalidInputMessage([&] { (void)body.cut(through); });
  EXPECT_NE(message.find("singular"), std::string::npos) << message;
  EXPECT_EQ(body.enrichment().cutElementCount(), cut_before);
  EXPECT_EQ(body.enrichment().enrichedDofCount(), dofs_before);
  EXPECT_EQ(body.displacement(), u_before);
  // The body still works, and as its twin that never tried.
  for (Eigen::Index k = 2; k < up.size(); k += 3) up(k) = -2e-4;
  ASSERT_EQ(body.step(up), Status::kOk);
  ASSERT_EQ(twin.step(up), Status::kOk);
  EXPECT_LE((body.displacement() - twin.displacement()).norm(), 1e-10 * twin.displacement().norm());
  EXPECT_LE((body.reaction() - twin.reaction()).norm(), 1e-10 * twin.reaction().norm());
  EXPECT_LE((body.contactStiffness() - twin.contactStiffness()).norm(), 1e-10 * twin.contactStiffness().norm());
}
TEST(Xfem, FailedCutChangesNothingCholmod) { failedCutChangesNothing<CholmodLdlt>(); }
TEST(Xfem, FailedCutChangesNothingEigen) { failedCutChangesNothing<EigenLdlt>(); }

// A blade never sweeps a perfect plane: the executed tip of fulcrum-demo's incision wanders by
// ~1e-5 m across it. With the crossing tolerance at 1e-9 of the element size a sweep wandering by
// 1 µm cut no element at all (every crossing a few µm off the triangulated sweep counted as "beyond
// the surface"); at 5 % of the size a zig-zag of ±20 µm cuts as the flat sweep does.
TEST(Xfem, AWavySweepCutsLikeAFlatOne) {
  const TetMesh mesh = makeBox(20, 12, 7, Eigen::Vector3d(0.040, 0.024, 0.014), TetPattern::kSix);
  std::vector<int> fixed;
  for (int i = 0; i < mesh.nodeCount(); ++i)
    if (mesh.nodes[static_cast<std::size_t>(i)].z() < 1e-9) fixed.push_back(i);
  BodyOptions o;
  o.scheme = TimeScheme::kStatic;
  const auto cutElements = [&](double wobble) {
    XfemBody<> body(mesh, fixed, {}, o);
    CutSurface blade;
    for (int k = 0; k < 30; ++k) {
      const double x = 0.0097 + 6e-4 * k, y = 0.0135 + wobble * std::sin(1.7 * k);
      blade.addBladeSegment(Eigen::Vector3d(x, y, 0.005), Eigen::Vector3d(x, y, 0.024));
      (void)body.cut(blade);
    }
    return body.enrichment().cutElementCount();
  };
  const int flat = cutElements(0.0), wavy = cutElements(2e-5);
  std::printf("cut elements: flat sweep %d, sweep wandering ±20 µm %d\n", flat, wavy);
  EXPECT_GT(flat, 100);
  EXPECT_GE(wavy, 0.8 * flat);
}

}  // namespace
}  // namespace fulcrum::fem
