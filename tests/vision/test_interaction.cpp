// Interaction matrices against central finite differences of the projection under small rig motions
// (exponential map), mono 2×6 and stereo 4×6; and against ViSP's vpFeaturePoint.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "allocation_guard.hpp"
#include "fulcrum/core/rotation.hpp"
#include "fulcrum/vision/interaction.hpp"
#include "test_support.hpp"

#ifdef FULCRUM_HAVE_VISP
#include "visp_oracle.hpp"
#endif

namespace fulcrum::vision {
namespace {

using core::Isometry3d;
using core::Twistd;

// The camera moves by exp(h·ξ) expressed in its own frame; a world-fixed point P (camera coordinates
// before the motion) then has camera coordinates exp(h·ξ)⁻¹·P.
Isometry3d motion(const Twistd& xi, double h) {
  Isometry3d M = Isometry3d::Identity();
  Eigen::Matrix3d R;
  EXPECT_EQ(core::expSO3(Eigen::Vector3d(h * xi.tail<3>()), R), Status::kOk);
  M.linear() = R;
  M.translation() = h * xi.head<3>();  // first order suffices for a central difference with h³ error
  return M;
}

Eigen::Vector2d normalized(const Eigen::Vector3d& p) { return {p.x() / p.z(), p.y() / p.z()}; }

double relativeColumnError(const Eigen::MatrixXd& fd, const Eigen::MatrixXd& L) {
  double worst = 0;
  for (int j = 0; j < L.cols(); ++j) {
    worst = std::max(worst, (fd.col(j) - L.col(j)).norm() / std::max(1e-3, L.col(j).norm()));
  }
  return worst;
}

TEST(Interaction, MonoMatchesFiniteDifferences) {
  std::mt19937_64 rng(fulcrum::test::kSeed + 900);
  std::uniform_real_distribution<double> u(-1, 1), z(0.03, 0.3);
  double worst = 0;
  for (std::size_t i = 0; i < fulcrum::test::randomCount(10000); ++i) {
    const Eigen::Vector3d P(0.3 * u(rng) * 0.1, 0.3 * u(rng) * 0.1, z(rng));
    const Eigen::Vector2d x = normalized(P);
    PointInteraction<double> L;
    ASSERT_EQ(pointInteraction(x.x(), x.y(), P.z(), L), Status::kOk);
    Eigen::Matrix<double, 2, 6> fd;
    const double h = 1e-6;
    for (int j = 0; j < 6; ++j) {
      const Twistd xi = Twistd::Unit(j);
      const Eigen::Vector2d xp = normalized(motion(xi, h).inverse() * P);
      const Eigen::Vector2d xm = normalized(motion(xi, -h).inverse() * P);
      fd.col(j) = (xp - xm) / (2 * h);
    }
    worst = std::max(worst, relativeColumnError(fd, L));
  }
  EXPECT_LE(worst, 1e-6);
}

TEST(Interaction, StereoMatchesFiniteDifferences) {
  std::mt19937_64 rng(fulcrum::test::kSeed + 901);
  std::uniform_real_distribution<double> u(-1, 1), z(0.05, 0.2);
  Isometry3d T_R_L = Isometry3d::Identity();
  T_R_L.linear() = Eigen::AngleAxisd(0.08, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T_R_L.translation() << -0.005, 0.0002, 0.0001;  // a 5 mm stereo endoscope baseline
  core::Matrix6d V_R_L;
  ASSERT_EQ(core::twistTransform(T_R_L, V_R_L), Status::kOk);
  double worst = 0;
  for (std::size_t i = 0; i < fulcrum::test::randomCount(10000); ++i) {
    const Eigen::Vector3d P(0.02 * u(rng), 0.02 * u(rng), z(rng));
    const Eigen::Vector3d Pr = T_R_L * P;
    Eigen::Matrix<double, 4, 6> L;
    ASSERT_EQ(stereoInteraction(normalized(P), P.z(), normalized(Pr), Pr.z(), V_R_L, L), Status::kOk);
    Eigen::Matrix<double, 4, 6> fd;
    const double h = 1e-6;
    for (int j = 0; j < 6; ++j) {
      const Twistd xi = Twistd::Unit(j);  // the rig's twist in the left frame
      const Isometry3d mp = motion(xi, h).inverse(), mm = motion(xi, -h).inverse();
      fd.block<2, 1>(0, j) = (normalized(mp * P) - normalized(mm * P)) / (2 * h);
      fd.block<2, 1>(2, j) = (normalized(T_R_L * (mp * P)) - normalized(T_R_L * (mm * P))) / (2 * h);
    }
    worst = std::max(worst, relativeColumnError(fd, L));
  }
  EXPECT_LE(worst, 1e-6);
}

TEST(Interaction, MatchesVispFeaturePoint) {
#ifdef FULCRUM_HAVE_VISP
  std::mt19937_64 rng(fulcrum::test::kSeed + 902);
  std::uniform_real_distribution<double> u(-0.5, 0.5), z(0.05, 2.0);
  double worst = 0;
  for (int i = 0; i < 1000; ++i) {
    const double x = u(rng), y = u(rng), Z = z(rng);
    double Lv[12];
    fulcrum::test::visp::pointInteraction(x, y, Z, Lv);
    PointInteraction<double> L;
    ASSERT_EQ(pointInteraction(x, y, Z, L), Status::kOk);
    for (int r = 0; r < 2; ++r) {
      for (int c = 0; c < 6; ++c) worst = std::max(worst, std::abs(Lv[6 * r + c] - L(r, c)));
    }
  }
  EXPECT_LE(worst, 1e-13);
#else
  GTEST_SKIP() << "ViSP not found at configure time (Debian: apt-get install libvisp-dev)";
#endif
}

TEST(Interaction, DegenerateInputGivesStatus) {
  PointInteraction<double> L = PointInteraction<double>::Constant(3.0);
  EXPECT_EQ(pointInteraction(0.1, 0.2, 0.0, L), Status::kInvalidArgument);
  EXPECT_EQ(pointInteraction(0.1, 0.2, -0.1, L), Status::kInvalidArgument);
  EXPECT_EQ(pointInteraction(std::nan(""), 0.2, 0.1, L), Status::kNonFiniteInput);
  EXPECT_EQ(L, PointInteraction<double>::Constant(3.0));
  Eigen::Matrix<double, 4, 6> S;
  EXPECT_EQ(stereoInteraction(Eigen::Vector2d(0, 0), 0.1, Eigen::Vector2d(0, 0), -1.0,
                              core::Matrix6d::Identity().eval(), S),
            Status::kInvalidArgument);
}

TEST(Interaction, StackedAndNotAllocating) {
  Eigen::Matrix<double, 4, 2> x;
  x << 0.1, 0.1, -0.1, 0.1, -0.1, -0.1, 0.1, -0.1;
  const Eigen::Vector4d Z(0.1, 0.12, 0.11, 0.09);
  Eigen::Matrix<double, 8, 6> L;
  core::Matrix6d V = core::Matrix6d::Identity();
  Eigen::Matrix<double, 4, 6> S;
  FULCRUM_EXPECT_NO_ALLOCATION({
    (void)stackedInteraction<double, 4>(x, Z, L);
    (void)stereoInteraction(Eigen::Vector2d(0.1, 0.0), 0.1, Eigen::Vector2d(0.05, 0.0), 0.1, V, S);
  });
  PointInteraction<double> L2;
  ASSERT_EQ(pointInteraction(-0.1, 0.1, 0.12, L2), Status::kOk);
  const PointInteraction<double> block = L.block<2, 6>(2, 0);
  EXPECT_EQ(block, L2);
}

}  // namespace
}  // namespace fulcrum::vision
