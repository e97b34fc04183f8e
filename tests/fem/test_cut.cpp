// Cut geometry: closed-form volume fractions against clipping, on random tetrahedra and planes;
// degenerate planes; the blade sweep's signed distance and element classification.
#include <array>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "fulcrum/fem/cut.hpp"
#include "test_support.hpp"

namespace fulcrum::fem {
namespace {

TEST(Cut, ClosedFormEqualsClippingOnRandomTetrahedra) {
  std::mt19937_64 rng(fulcrum::test::kSeed + 800);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const std::size_t count = fulcrum::test::randomCount(1000);
  int cases[5] = {0, 0, 0, 0, 0};
  for (std::size_t k = 0; k < count; ++k) {
    std::array<Eigen::Vector3d, 4> x;
    for (auto& p : x) p = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.01;
    const double V = std::abs(signedVolume(x[0], x[1], x[2], x[3]));
    if (V < 1e-12) continue;
    const Eigen::Vector3d n = fulcrum::test::randomUnitVector<double>(rng);
    const Eigen::Vector3d c = 0.25 * (x[0] + x[1] + x[2] + x[3]) + 0.004 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    Eigen::Vector4d d, dneg;
    int np = 0;
    for (int i = 0; i < 4; ++i) {
      d(i) = n.dot(x[static_cast<std::size_t>(i)] - c);
      np += d(i) > 0.0 ? 1 : 0;
    }
    ++cases[np];
    dneg = -d;
    const double va = positiveVolumeFraction(d) * V, vb = positiveVolumeFraction(dneg) * V;
    EXPECT_LE(std::abs(va - clippedPositiveVolume(x, d)), 1e-10 * V);
    EXPECT_LE(std::abs(vb - clippedPositiveVolume(x, dneg)), 1e-10 * V);
    EXPECT_LE(std::abs(va + vb - V), 1e-13 * V);
    for (const bool side : {true, false}) {
      double pieces = 0.0;
      for (const auto& t : clipTetrahedra(x, d, side)) pieces += std::abs(signedVolume(t[0], t[1], t[2], t[3]));
      EXPECT_LE(std::abs(pieces - (side ? va : vb)), 1e-10 * V);
    }
  }
  EXPECT_GT(cases[1] + cases[3], 100);
  EXPECT_GT(cases[2], 100);
}

TEST(Cut, DegeneratePlanesStayFinite) {
  const std::array<Eigen::Vector3d, 4> x = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0),
                                            Eigen::Vector3d(0, 0, 1)};
  const Eigen::Vector4d cases[] = {
      {0, 0, 0, 0},            // plane through every node (impossible in 3-D, but finite)
      {0, 0, 0, 1},            // through a face
      {0, 0, 1, -1},           // through an edge
      {1e-300, -1, -1, -1},    // grazing a vertex
      {1, 1 + 1e-15, -1, -1},  // near-equal values (divided differences would cancel)
      {1e-17, 1e-17, -1e-17, -1e-17},
  };
  for (const Eigen::Vector4d& d : cases) {
    const double f = positiveVolumeFraction(d);
    EXPECT_TRUE(std::isfinite(f));
    EXPECT_GE(f, 0.0);
    EXPECT_LE(f, 1.0);
    EXPECT_NEAR(f * (1.0 / 6.0), clippedPositiveVolume(x, d), 1e-12);
  }
  EXPECT_EQ(positiveVolumeFraction(Eigen::Vector4d(std::nan(""), 1, 1, 1)), 0.0);
}

TEST(Cut, BladeSweepDistancesAndClassification) {
  CutSurface s;
  // A vertical blade (edge along z) moving along +x in the plane y = 0.
  s.addBladeSegment(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 1));
  s.addBladeSegment(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(1, 0, 1));
  EXPECT_EQ(s.triangleCount(), 2);
  double dist = 0.0;
  const double sd = s.signedDistance(Eigen::Vector3d(0.5, 0.2, 0.5), &dist);
  EXPECT_NEAR(std::abs(sd), 0.2, 1e-15);
  EXPECT_NEAR(dist, 0.2, 1e-15);
  EXPECT_NEAR(std::abs(s.signedDistance(Eigen::Vector3d(2.0, -0.3, 0.5))), 0.3, 1e-15);  // beyond the edge: the plane's distance
  const auto tet = [](const Eigen::Vector3d& o) {
    return std::array<Eigen::Vector3d, 4>{o + Eigen::Vector3d(-0.05, -0.05, -0.05), o + Eigen::Vector3d(0.1, -0.05, -0.05),
                                          o + Eigen::Vector3d(-0.05, 0.1, -0.05), o + Eigen::Vector3d(-0.05, -0.05, 0.1)};
  };
  const auto phiOf = [&](const std::array<Eigen::Vector3d, 4>& x) {
    Eigen::Vector4d p;
    for (int i = 0; i < 4; ++i) p(i) = s.signedDistance(x[static_cast<std::size_t>(i)]);
    return p;
  };
  const auto inside = tet(Eigen::Vector3d(0.5, 0.0, 0.5));
  EXPECT_EQ(s.classify(inside, phiOf(inside), 1e-12), CutKind::kCut);
  const auto front = tet(Eigen::Vector3d(1.0, 0.0, 0.5));  // the last blade position passes through it
  EXPECT_EQ(s.classify(front, phiOf(front), 1e-12), CutKind::kFront);
  const auto ahead = tet(Eigen::Vector3d(1.5, 0.0, 0.5));  // on the plane's extension, not yet cut
  EXPECT_EQ(s.classify(ahead, phiOf(ahead), 1e-12), CutKind::kUncut);
  const auto aside = tet(Eigen::Vector3d(0.5, 0.5, 0.5));
  EXPECT_EQ(s.classify(aside, phiOf(aside), 1e-12), CutKind::kUncut);
  EXPECT_THROW(s.addBladeSegment(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(1, 0, 1)), InvalidInput);  // did not move
  EXPECT_THROW(s.addBladeSegment(Eigen::Vector3d(2, 0, 0), Eigen::Vector3d(2, 0, 0)), InvalidInput);  // zero length
}

}  // namespace
}  // namespace fulcrum::fem
