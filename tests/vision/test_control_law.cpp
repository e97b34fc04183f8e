// The control law: Moore–Penrose identities of the truncated pseudo-inverse, a single stereo point
// detected as rank 3, the structured law equal to the rank-3 SVD law, noise robustness against the
// rank-4 inversion, agreement with ViSP's pseudo-inverse law, perfect-model convergence, bad input.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <Eigen/SVD>
#include <gtest/gtest.h>

#include "allocation_guard.hpp"
#include "fulcrum/vision/control_law.hpp"
#include "fulcrum/vision/interaction.hpp"
#include "test_support.hpp"

#ifdef FULCRUM_HAVE_VISP
#include "visp_oracle.hpp"
#endif

namespace fulcrum::vision {
namespace {

using core::Isometry3d;
using core::Twistd;

Isometry3d stereoExtrinsics() {
  Isometry3d T_R_L = Isometry3d::Identity();
  T_R_L.linear() = Eigen::AngleAxisd(0.06, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T_R_L.translation() << -0.0055, 0.0001, 0.0002;
  return T_R_L;
}

Eigen::Matrix<double, 4, 6> stereoMatrix(const Eigen::Vector3d& P, const Isometry3d& T_R_L) {
  core::Matrix6d V;
  EXPECT_EQ(core::twistTransform(T_R_L, V), Status::kOk);
  const Eigen::Vector3d Pr = T_R_L * P;
  Eigen::Matrix<double, 4, 6> L;
  EXPECT_EQ(stereoInteraction(Eigen::Vector2d(P.x() / P.z(), P.y() / P.z()), P.z(),
                              Eigen::Vector2d(Pr.x() / Pr.z(), Pr.y() / Pr.z()), Pr.z(), V, L),
            Status::kOk);
  return L;
}

TEST(ControlLaw, PseudoInverseSatisfiesMoorePenrose) {
  std::mt19937_64 rng(fulcrum::test::kSeed + 920);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 200; ++i) {
    Eigen::Matrix<double, 8, 6> A;
    for (int r = 0; r < 8; ++r) {
      for (int c = 0; c < 6; ++c) A(r, c) = u(rng);
    }
    Eigen::Matrix<double, 6, 8> P;
    ASSERT_EQ(pseudoInverse(A, 1e-6, -1, P), Status::kOk);
    EXPECT_LE((A * P * A - A).norm(), 1e-12);
    EXPECT_LE((P * A * P - P).norm(), 1e-12);
    EXPECT_LE(((A * P).transpose() - A * P).norm(), 1e-12);
    EXPECT_LE(((P * A).transpose() - P * A).norm(), 1e-12);
  }
  // The thin side: random 4×6 and 2×6 (the mono point), and against Eigen's two-sided JacobiSVD.
  for (int i = 0; i < 200; ++i) {
    Eigen::Matrix<double, 4, 6> A;
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 6; ++c) A(r, c) = u(rng);
    }
    Eigen::Matrix<double, 6, 4> P;
    ASSERT_EQ(pseudoInverse(A, 1e-6, -1, P), Status::kOk);
    EXPECT_LE((A * P * A - A).norm(), 1e-12);
    EXPECT_LE((P * A * P - P).norm(), 1e-12 * std::max(1.0, P.norm()));
    EXPECT_LE(((A * P).transpose() - A * P).norm(), 1e-12);
    EXPECT_LE(((P * A).transpose() - P * A).norm(), 1e-12);
    const Eigen::Matrix<double, 6, 4> ref = A.jacobiSvd(Eigen::ComputeFullU | Eigen::ComputeFullV).solve(
        Eigen::Matrix4d::Identity());
    EXPECT_LE((P - ref).norm(), 1e-12 * ref.norm());
    Eigen::Matrix<double, 6, 2> P2;
    const Eigen::Matrix<double, 2, 6> A2 = A.topRows<2>();
    ASSERT_EQ(pseudoInverse(A2, 1e-6, -1, P2), Status::kOk);
    EXPECT_LE((A2 * P2 - Eigen::Matrix2d::Identity()).norm(), 1e-12);
  }
  // Rank-deficient: the single stereo point.
  const Eigen::Matrix<double, 4, 6> L = stereoMatrix(Eigen::Vector3d(0.01, -0.005, 0.08), stereoExtrinsics());
  Eigen::Matrix<double, 6, 4> P;
  int rank = -1;
  ASSERT_EQ(pseudoInverse(L, 1e-3, -1, P, &rank), Status::kOk);
  EXPECT_EQ(rank, 3) << "one point seen by two cameras gives rank 3, not 4";
  const double scale = L.norm();
  EXPECT_LE((L * P * L - L).norm(), 1e-10 * scale);
  EXPECT_LE((P * L * P - P).norm(), 1e-10 * P.norm());
  EXPECT_LE(((L * P).transpose() - L * P).norm(), 1e-10);
  EXPECT_LE(((P * L).transpose() - P * L).norm(), 1e-10);
}

TEST(ControlLaw, StructuredStereoLawEqualsTheRank3Law) {
  const Isometry3d T_R_L = stereoExtrinsics();
  std::mt19937_64 rng(fulcrum::test::kSeed + 921);
  std::uniform_real_distribution<double> u(-0.02, 0.02), z(0.05, 0.15), e(-0.02, 0.02);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d P(u(rng), u(rng), z(rng));
    const Eigen::Vector4d err(e(rng), e(rng), e(rng), e(rng));
    LawOptions<double> opt;
    opt.rank = 3;
    Twistd a, b;
    ASSERT_EQ(ibvsVelocity(stereoMatrix(P, T_R_L), err, opt, a), Status::kOk);
    ASSERT_EQ(stereoPointVelocity(P, err, T_R_L, opt.gain, b), Status::kOk);
    EXPECT_LE((a - b).norm(), 1e-9 * (1 + a.norm())) << i;
  }
}

// Depths that do not belong to one point (a wrong stereo model triangulating, noise) make the plain 4×6
// matrix rank 4, and the threshold then inverts the fourth singular value; the stereo point's type
// keeps three by construction.
TEST(ControlLaw, StereoPointInteractionKeepsRankThreeWhateverTheDepths) {
  const Isometry3d T_R_L = stereoExtrinsics();
  core::Matrix6d V;
  ASSERT_EQ(core::twistTransform(T_R_L, V), Status::kOk);
  std::mt19937_64 rng(fulcrum::test::kSeed + 923);
  std::uniform_real_distribution<double> u(-0.02, 0.02), z(0.06, 0.12), scale(0.3, 1.5), e(-0.01, 0.01);
  int plain_rank4 = 0;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d P(u(rng), u(rng), z(rng));
    const Eigen::Vector3d Pr = T_R_L * P;
    // The right depth as a wrong model would triangulate it: off by a factor 0.3–1.5.
    const double Zr = Pr.z() * scale(rng);
    StereoPointInteraction<double> L;
    ASSERT_EQ(stereoInteraction(Eigen::Vector2d(P.x() / P.z(), P.y() / P.z()), P.z(),
                                Eigen::Vector2d(Pr.x() / Pr.z(), Pr.y() / Pr.z()), Zr, V, L),
              Status::kOk);
    const Eigen::Matrix<double, 4, 6> plain = L;
    const Eigen::Vector4d err(e(rng), e(rng), e(rng), e(rng));
    LawOptions<double> opt, rank3;
    rank3.rank = 3;
    Twistd structured, reference, generic;
    int r_structured = 0, r_generic = 0;
    ASSERT_EQ(ibvsVelocity(L, err, opt, structured, &r_structured), Status::kOk);
    ASSERT_EQ(ibvsVelocity(plain, err, rank3, reference), Status::kOk);
    ASSERT_EQ(ibvsVelocity(plain, err, opt, generic, &r_generic), Status::kOk);
    EXPECT_EQ(r_structured, 3);
    EXPECT_EQ(structured, reference);
    plain_rank4 += r_generic == 4 ? 1 : 0;
  }
  std::printf("[ law ] wrong right-camera depth: the plain 4x6 law inverts rank 4 in %d of 500 cases\n", plain_rank4);
  EXPECT_GT(plain_rank4, 250);
  // An explicit rank still wins.
  StereoPointInteraction<double> L = stereoMatrix(Eigen::Vector3d(0.01, 0, 0.1), T_R_L);
  LawOptions<double> four;
  four.rank = 4;
  Twistd xi;
  int r = 0;
  ASSERT_EQ(ibvsVelocity(L, Eigen::Vector4d(0.01, 0, 0.01, 0.001), four, xi, &r), Status::kOk);
  EXPECT_EQ(r, 4);
}

// Pixel noise of 0.5 px (f = 800 px): the rank-3 law stays near the noise-free command; inverting
// the noise-made 4th singular value (ViSP's default threshold 1e-6) does not.
TEST(ControlLaw, RankAwareLawIsRobustToPixelNoise) {
  const Isometry3d T_R_L = stereoExtrinsics();
  std::mt19937_64 rng(fulcrum::test::kSeed + 922);
  std::normal_distribution<double> noise(0.0, 0.5 / 800.0);
  std::uniform_real_distribution<double> u(-0.015, 0.015), z(0.06, 0.12);
  std::vector<double> dev3, dev4;
  for (int i = 0; i < 400; ++i) {
    const Eigen::Vector3d P(u(rng), u(rng), z(rng));
    // ~1.5 cm away: with a 5.5 mm baseline at 6–12 cm, depth changes of a few mm are a pixel of
    // disparity, comparable to the noise, so nearer targets are noise-dominated in depth anyway.
    const Eigen::Vector3d target = P + Eigen::Vector3d(0.008, -0.006, 0.01);
    const Eigen::Vector3d Pr = T_R_L * P, Tr = T_R_L * target;
    Eigen::Vector4d s(P.x() / P.z(), P.y() / P.z(), Pr.x() / Pr.z(), Pr.y() / Pr.z());
    const Eigen::Vector4d sd(target.x() / target.z(), target.y() / target.z(), Tr.x() / Tr.z(), Tr.y() / Tr.z());
    const Eigen::Matrix<double, 4, 6> L = stereoMatrix(P, T_R_L);
    LawOptions<double> opt;
    Twistd clean, noisy3, noisy4;
    ASSERT_EQ(ibvsVelocity(L, Eigen::Vector4d(s - sd), opt, clean), Status::kOk);
    Eigen::Vector4d sn = s;
    for (int k = 0; k < 4; ++k) sn(k) += noise(rng);
    // The measured features also enter the matrix (x, y and the depths from the kinematics).
    Eigen::Matrix<double, 4, 6> Ln;
    core::Matrix6d V;
    ASSERT_EQ(core::twistTransform(T_R_L, V), Status::kOk);
    ASSERT_EQ(stereoInteraction(Eigen::Vector2d(sn(0), sn(1)), P.z(), Eigen::Vector2d(sn(2), sn(3)), Pr.z(), V, Ln),
              Status::kOk);
    ASSERT_EQ(ibvsVelocity(Ln, Eigen::Vector4d(sn - sd), opt, noisy3), Status::kOk);
    LawOptions<double> visp_like = opt;
    visp_like.relative_threshold = 1e-6;
    ASSERT_EQ(ibvsVelocity(Ln, Eigen::Vector4d(sn - sd), visp_like, noisy4), Status::kOk);
    dev3.push_back((noisy3 - clean).norm() / clean.norm());
    dev4.push_back((noisy4 - clean).norm() / clean.norm());
  }
  std::sort(dev3.begin(), dev3.end());
  std::sort(dev4.begin(), dev4.end());
  const double p95_3 = dev3[dev3.size() * 95 / 100], p95_4 = dev4[dev4.size() * 95 / 100];
  std::printf("[ law ] relative command deviation at 0.5 px, p95: rank 3 %.3f, rank 4 (threshold 1e-6) %.1f\n", p95_3,
              p95_4);
  EXPECT_LE(p95_3, 0.3);
  EXPECT_GT(p95_4, 10 * p95_3);
}

TEST(ControlLaw, PerfectModelErrorDecaysByOneMinusLambdaT) {
  // Four points, eye-in-hand, exact model: the feature error shrinks by (1 − λT) per frame to first order.
  const double lambda = 0.5, T = 0.04;  // 25 Hz
  Eigen::Matrix<double, 4, 3> P0;
  P0 << 0.01, 0.01, 0.1, -0.01, 0.01, 0.1, -0.01, -0.01, 0.11, 0.01, -0.01, 0.09;
  Isometry3d cam = Isometry3d::Identity();  // current camera pose in the target's frame
  cam.translation() << 0.004, -0.003, -0.01;
  cam.linear() = Eigen::AngleAxisd(0.05, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  auto features = [&](const Isometry3d& c, Eigen::Matrix<double, 8, 1>& s, Eigen::Matrix<double, 8, 6>& L) {
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d p = c.inverse() * Eigen::Vector3d(P0.row(i).transpose());
      s(2 * i) = p.x() / p.z();
      s(2 * i + 1) = p.y() / p.z();
      PointInteraction<double> Li;
      EXPECT_EQ(pointInteraction(s(2 * i), s(2 * i + 1), p.z(), Li), Status::kOk);
      L.block<2, 6>(2 * i, 0) = Li;
    }
  };
  Eigen::Matrix<double, 8, 1> sd, s;
  Eigen::Matrix<double, 8, 6> L;
  features(Isometry3d::Identity(), sd, L);
  double prev = 0;
  for (int k = 0; k < 60; ++k) {
    features(cam, s, L);
    const double err = (s - sd).norm();
    if (k > 30) {
      EXPECT_NEAR(err / prev, 1 - lambda * T, 1e-3) << k;
    }
    prev = err;
    LawOptions<double> opt;
    opt.gain = lambda;
    Twistd xi;
    ASSERT_EQ(ibvsVelocity(L, Eigen::Matrix<double, 8, 1>(s - sd), opt, xi), Status::kOk);
    Isometry3d step = Isometry3d::Identity();
    Eigen::Matrix3d R;
    ASSERT_EQ(core::expSO3(Eigen::Vector3d(T * xi.tail<3>()), R), Status::kOk);
    step.linear() = R;
    step.translation() = T * xi.head<3>();
    cam = cam * step;
  }
}

TEST(ControlLaw, MatchesVispPseudoInverseLaw) {
#ifdef FULCRUM_HAVE_VISP
  std::mt19937_64 rng(fulcrum::test::kSeed + 923);
  std::uniform_real_distribution<double> u(-0.2, 0.2), z(0.5, 1.5);
  double worst = 0;
  for (int trial = 0; trial < 100; ++trial) {
    double x[4], y[4], Z[4], xd[4], yd[4];
    Eigen::Matrix<double, 8, 6> L;
    Eigen::Matrix<double, 8, 1> e;
    for (int i = 0; i < 4; ++i) {
      x[i] = u(rng) + (i % 2 ? 0.2 : -0.2);
      y[i] = u(rng) + (i / 2 ? 0.2 : -0.2);
      Z[i] = z(rng);
      xd[i] = x[i] + 0.1 * u(rng);
      yd[i] = y[i] + 0.1 * u(rng);
      PointInteraction<double> Li;
      ASSERT_EQ(pointInteraction(x[i], y[i], Z[i], Li), Status::kOk);
      L.block<2, 6>(2 * i, 0) = Li;
      e(2 * i) = x[i] - xd[i];
      e(2 * i + 1) = y[i] - yd[i];
    }
    double v[6];
    fulcrum::test::visp::controlLaw(4, x, y, Z, xd, yd, 0.7, v);
    LawOptions<double> opt;
    opt.gain = 0.7;
    opt.relative_threshold = 1e-6;
    Twistd xi;
    ASSERT_EQ(ibvsVelocity(L, e, opt, xi), Status::kOk);
    for (int k = 0; k < 6; ++k) worst = std::max(worst, std::abs(v[k] - xi(k)));
  }
  EXPECT_LE(worst, 1e-10);
#else
  GTEST_SKIP() << "ViSP not found at configure time (Debian: apt-get install libvisp-dev)";
#endif
}

TEST(ControlLaw, BadInputGivesStatusAndZeroVelocity) {
  const Eigen::Matrix<double, 4, 6> L = stereoMatrix(Eigen::Vector3d(0.01, 0.0, 0.08), stereoExtrinsics());
  Twistd xi = Twistd::Ones();
  EXPECT_EQ(ibvsVelocity(L, Eigen::Vector4d(std::nan(""), 0, 0, 0), LawOptions<double>(), xi), Status::kNonFiniteInput);
  EXPECT_EQ(xi, Twistd::Zero());
  xi.setOnes();
  EXPECT_EQ(ibvsVelocity(Eigen::Matrix<double, 4, 6>::Zero().eval(), Eigen::Vector4d::Ones().eval(), LawOptions<double>(), xi),
            Status::kRankDeficient);
  EXPECT_EQ(xi, Twistd::Zero());
  xi.setOnes();
  EXPECT_EQ(stereoPointVelocity(Eigen::Vector3d(0, 0, -0.1), Eigen::Vector4d::Zero().eval(), stereoExtrinsics(), 0.5, xi),
            Status::kInvalidArgument);
  EXPECT_EQ(xi, Twistd::Zero());
}

TEST(ControlLaw, NoAllocation) {
  const Isometry3d T_R_L = stereoExtrinsics();
  const Eigen::Matrix<double, 4, 6> L = stereoMatrix(Eigen::Vector3d(0.01, 0.0, 0.08), T_R_L);
  Twistd xi;
  FULCRUM_EXPECT_NO_ALLOCATION({
    (void)ibvsVelocity(L, Eigen::Vector4d(0.01, 0.0, 0.01, 0.0), LawOptions<double>(), xi);
    (void)stereoPointVelocity(Eigen::Vector3d(0.01, 0.0, 0.08), Eigen::Vector4d(0.01, 0.0, 0.01, 0.0), T_R_L, 0.5, xi);
  });
}

}  // namespace
}  // namespace fulcrum::vision
