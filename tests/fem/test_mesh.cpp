// Meshes: the box generator (both tetrahedrisations), validation errors that name the element or
// node, elements' stiffness and mass.
#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "fulcrum/fem/assembly.hpp"
#include "fulcrum/fem/elasticity.hpp"
#include "fulcrum/fem/mesh.hpp"
#include "test_support.hpp"

namespace fulcrum::fem {
namespace {

using fulcrum::test::invalidInputMessage;

TEST(Mesh, BoxBothPatternsFillTheVolume) {
  for (const TetPattern pattern : {TetPattern::kFive, TetPattern::kSix}) {
    const TetMesh mesh = makeBox(4, 3, 2, Eigen::Vector3d(0.04, 0.03, 0.02), pattern);
    EXPECT_EQ(mesh.nodeCount(), 5 * 4 * 3);
    EXPECT_EQ(mesh.elementCount(), 4 * 3 * 2 * (pattern == TetPattern::kSix ? 6 : 5));
    double v = 0.0;
    for (int e = 0; e < mesh.elementCount(); ++e) {
      EXPECT_GT(mesh.volume(e), 0.0);
      v += mesh.volume(e);
    }
    EXPECT_NEAR(v, 0.04 * 0.03 * 0.02, 1e-18);
    EXPECT_NO_THROW(mesh.validate());  // conforming: every interior face shared by exactly two elements
  }
}

TEST(Mesh, ValidationNamesTheOffendingItem) {
  const TetMesh good = makeBox(1, 1, 1, Eigen::Vector3d::Ones(), TetPattern::kSix);
  TetMesh m = good;
  std::swap(m.elements[3][0], m.elements[3][1]);
  EXPECT_NE(invalidInputMessage([&] { m.validate(); }).find("element 3"), std::string::npos);
  EXPECT_NE(invalidInputMessage([&] { m.validate(); }).find("inverted"), std::string::npos);

  m = good;
  m.nodes[m.elements[2][3]] = m.nodes[m.elements[2][0]] + 1e-9 * Eigen::Vector3d::UnitX();  // flattens element 2
  EXPECT_NE(invalidInputMessage([&] { m.validate(); }).find("element"), std::string::npos);

  m = good;
  m.elements[1][2] = 99;
  EXPECT_NE(invalidInputMessage([&] { m.validate(); }).find("element 1"), std::string::npos);

  m = good;
  m.nodes.push_back(m.nodes[0]);
  m.elements.push_back({8, 1, 2, 4});
  const std::string dup = invalidInputMessage([&] { m.validate(); });
  EXPECT_NE(dup.find("node 8"), std::string::npos) << dup;

  m = good;
  m.nodes[5].x() = std::nan("");
  EXPECT_NE(invalidInputMessage([&] { m.validate(); }).find("node 5"), std::string::npos);

  m = good;
  m.elements.push_back(m.elements[0]);
  EXPECT_NE(invalidInputMessage([&] { m.validate(); }).find("repeats"), std::string::npos);

  // Non-manifold: a third element on an interior face.
  m = good;
  m.nodes.emplace_back(0.3, 0.3, 0.31);
  const Tet& t0 = m.elements[0];
  m.elements.push_back({t0[0], t0[1], t0[2], 8});
  if (m.volume(m.elementCount() - 1) < 0.0) std::swap(m.elements.back()[0], m.elements.back()[1]);
  const std::string nm = invalidInputMessage([&] { m.validate(); });
  EXPECT_FALSE(nm.empty());

  m = good;
  m.nodes.emplace_back(5.0, 5.0, 5.0);  // in no element
  EXPECT_NE(invalidInputMessage([&] { m.validate(); }).find("node 8"), std::string::npos);

  EXPECT_NE(invalidInputMessage([] { (void)makeBox(0, 1, 1, Eigen::Vector3d::Ones(), TetPattern::kFive); }).find("box"), std::string::npos);
  Material bad;
  bad.poisson_ratio = 0.5;
  EXPECT_NE(invalidInputMessage([&] { bad.validate(); }).find("material"), std::string::npos);
}

TEST(Elasticity, StiffnessHasSixRigidModesAndMassIsExact) {
  const Eigen::Vector3d x0(0.001, 0.0, 0.0), x1(0.011, 0.001, 0.0), x2(0.002, 0.012, 0.001), x3(0.0, 0.003, 0.009);
  const TetGeometry geo(x0, x1, x2, x3);
  Material mat;
  Matrix12d K;
  elementStiffness(geo, mat, K);
  EXPECT_LE((K - K.transpose()).norm(), 1e-12 * K.norm());
  const Eigen::SelfAdjointEigenSolver<Matrix12d> es(K);
  int zeros = 0;
  for (int i = 0; i < 12; ++i) zeros += std::abs(es.eigenvalues()(i)) < 1e-10 * es.eigenvalues().maxCoeff() ? 1 : 0;
  EXPECT_EQ(zeros, 6);
  // Strain energy of a uniform strain equals V·½ε:σ.
  Eigen::Matrix3d eps;
  eps << 1e-3, 2e-4, 0, 2e-4, -5e-4, 1e-4, 0, 1e-4, 3e-4;
  Eigen::Matrix<double, 12, 1> u;
  const Eigen::Vector3d xs[4] = {x0, x1, x2, x3};
  for (int i = 0; i < 4; ++i) u.segment<3>(3 * i) = eps * xs[i];
  const Eigen::Matrix3d sigma = mat.lambda() * eps.trace() * Eigen::Matrix3d::Identity() + 2.0 * mat.mu() * eps;
  EXPECT_NEAR(0.5 * u.dot(K * u), 0.5 * geo.volume * (eps.cwiseProduct(sigma)).sum(), 1e-12 * u.dot(K * u));
  Matrix12d M, Ml;
  elementMass(geo.volume, mat.density, MassKind::kConsistent, M);
  elementMass(geo.volume, mat.density, MassKind::kLumped, Ml);
  Eigen::Matrix<double, 12, 1> ex = Eigen::Matrix<double, 12, 1>::Zero();
  for (int i = 0; i < 4; ++i) ex(3 * i) = 1.0;
  EXPECT_NEAR(ex.dot(M * ex), mat.density * geo.volume, 1e-15);
  EXPECT_NEAR(ex.dot(Ml * ex), mat.density * geo.volume, 1e-15);
}

TEST(Assembly, FixedPatternEqualsTripletAssembly) {
  const TetMesh mesh = makeBox(3, 2, 2, Eigen::Vector3d(0.03, 0.02, 0.02), TetPattern::kFive);
  Assembler as(mesh, Material{});
  SparseMatrix K = as.pattern(), M = as.pattern();
  as.assemble(K, M);
  std::vector<Eigen::Triplet<double>> tk;
  for (int e = 0; e < mesh.elementCount(); ++e) {
    const Tet& t = mesh.elements[static_cast<std::size_t>(e)];
    for (int a = 0; a < 4; ++a) {
      for (int b = 0; b < 4; ++b) {
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) tk.emplace_back(3 * t[a] + r, 3 * t[b] + c, as.elementK(e)(3 * a + r, 3 * b + c));
        }
      }
    }
  }
  SparseMatrix Kt(K.rows(), K.cols());
  Kt.setFromTriplets(tk.begin(), tk.end());
  EXPECT_LE(SparseMatrix(K - Kt).norm(), 1e-14 * K.norm());
  // Re-assembly overwrites (no accumulation across calls).
  as.assemble(K, M);
  EXPECT_LE(SparseMatrix(K - Kt).norm(), 1e-14 * K.norm());
}

}  // namespace
}  // namespace fulcrum::fem
