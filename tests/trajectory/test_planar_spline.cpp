// Planar spline (eq. 4): through the waypoints, C², in the plane, arc-length parameterised, limits;
// non-planar input rejected; no allocation while sampling.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "allocation_guard.hpp"
#include "fulcrum/trajectory/planar_spline_motion.hpp"
#include "test_support.hpp"

namespace fulcrum::trajectory {

// Explicit instantiation: every member compiles.
template class PlanarSplineMotion<float>;
template class PlanarSplineMotion<double>;
static_assert(Primitive<PlanarSplineMotion<double>>);

namespace {


// An arc of radius 3 cm with a wiggle, in an inclined plane.
template <class Scalar>
std::vector<Vector3<Scalar>> arcWaypoints(int n) {
  const Matrix3<Scalar> R = Eigen::AngleAxis<Scalar>(Scalar(0.7), Vector3<Scalar>(1, 1, 0).normalized()).toRotationMatrix();
  std::vector<Vector3<Scalar>> w;
  for (int i = 0; i < n; ++i) {
    const Scalar a = Scalar(2.5) * Scalar(i) / Scalar(n - 1);
    const Scalar r = Scalar(0.03) + Scalar(0.004) * std::sin(Scalar(3) * a);
    w.push_back(R * Vector3<Scalar>(r * std::cos(a), r * std::sin(a), 0) + Vector3<Scalar>(0.1, -0.05, 0.02));
  }
  return w;
}

template <class Scalar>
class PlanarSplineTest : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(PlanarSplineTest, Scalars);

TYPED_TEST(PlanarSplineTest, PassesThroughWaypointsInThePlaneAndIsC2) {
  using S = TypeParam;
  const bool dbl = std::is_same_v<S, double>;
  const auto w = arcWaypoints<S>(9);
  const PlanarSplineMotion<S> m(w, Quaternion<S>::Identity(), Quaternion<S>(Eigen::AngleAxis<S>(S(0.4), Vector3<S>::UnitZ())),
                                CartesianLimits<S>());
  for (std::size_t i = 0; i < w.size(); ++i) {
    EXPECT_LE((m.positionAtArcLength(m.waypointArcLength(i)) - w[i]).norm(), dbl ? S(1e-12) : S(2e-6)) << i;
  }
  for (int seg = 0; seg + 1 < m.segments(); ++seg) {
    Eigen::Matrix<S, 2, 1> c0, d10, d20, c1, d11, d21;
    m.curve(seg, m.segmentLength(seg), c0, d10, d20);
    m.curve(seg + 1, S(0), c1, d11, d21);
    EXPECT_LE((c0 - c1).norm(), dbl ? S(1e-12) : S(1e-6));
    EXPECT_LE((d10 - d11).norm(), dbl ? S(1e-9) : S(1e-4)) << "C1 at knot " << seg + 1;
    EXPECT_LE((d20 - d21).norm(), dbl ? S(1e-9) : S(1e-1)) << "C2 at knot " << seg + 1;
  }
  const Vector3<S> n = m.plane().normal();
  MotionSample<S> s;
  for (int k = 0; k <= 500; ++k) {
    ASSERT_EQ(m.sample(m.duration() * S(k) / S(500), s), Status::kOk);
    EXPECT_LE(std::abs(n.dot(s.pose.translation() - m.plane().origin)), dbl ? S(1e-12) : S(1e-6)) << "out of plane";
  }
}

TYPED_TEST(PlanarSplineTest, ArcLengthParameterisation) {
  using S = TypeParam;
  if (!std::is_same_v<S, double>) GTEST_SKIP() << "the 1e-6 arc-length check needs double chord sums";
  const auto w = arcWaypoints<S>(7);
  const PlanarSplineMotion<S> m(w, Quaternion<S>::Identity(), Quaternion<S>::Identity(), CartesianLimits<S>());
  // Sum of fine chords between sampled positions vs the profile's arc length.
  const int n = 20000;
  S chord = 0, worst = 0;
  Vector3<S> prev = m.positionAtArcLength(0);
  for (int k = 1; k <= n; ++k) {
    const S sigma = m.length() * S(k) / S(n);
    const Vector3<S> p = m.positionAtArcLength(sigma);
    chord += (p - prev).norm();
    prev = p;
    if (k % 1000 == 0) worst = std::max(worst, std::abs(chord - sigma) / sigma);
  }
  EXPECT_LE(worst, 1e-6);
}

TYPED_TEST(PlanarSplineTest, SpeedFollowsTheProfileWithinLimits) {
  using S = TypeParam;
  const S tol = std::is_same_v<S, double> ? S(1e-9) : S(1e-4);
  CartesianLimits<S> l;
  l.linear_velocity = S(0.02);
  const PlanarSplineMotion<S> m(arcWaypoints<S>(6), Quaternion<S>::Identity(),
                                Quaternion<S>(Eigen::AngleAxis<S>(S(1.0), Vector3<S>::UnitX())), l);
  MotionSample<S> s;
  for (S t = 0; t <= m.duration(); t += S(1e-3)) {
    ASSERT_EQ(m.sample(t, s), Status::kOk);
    EXPECT_LE(s.twist.template head<3>().norm(), l.linear_velocity * (S(1) + tol));
    EXPECT_LE(s.twist.template tail<3>().norm(), l.angular_velocity * (S(1) + tol));
    EXPECT_NEAR(s.twist.template head<3>().norm(), m.profile().evaluate(t).velocity, tol);
  }
}

TEST(PlanarSpline, TwistAndAccelerationMatchFiniteDifferences) {
  const PlanarSplineMotion<double> m(arcWaypoints<double>(8), Quaternion<double>::Identity(),
                                     Quaternion<double>(Eigen::AngleAxisd(0.5, Vector3<double>::UnitZ())),
                                     CartesianLimits<double>());
  const double h = 1e-5;
  for (int k = 1; k < 40; ++k) {
    const double t = m.duration() * k / 40.0;
    MotionSample<double> a, b, c;
    ASSERT_EQ(m.sample(t - h, a), Status::kOk);
    ASSERT_EQ(m.sample(t, b), Status::kOk);
    ASSERT_EQ(m.sample(t + h, c), Status::kOk);
    EXPECT_LE(((c.pose.translation() - a.pose.translation()) / (2 * h) - b.twist.head<3>()).norm(), 1e-7);
    EXPECT_LE(((c.twist.head<3>() - a.twist.head<3>()) / (2 * h) - b.acceleration.head<3>()).norm(), 1e-4);
  }
}

TEST(PlanarSpline, RejectsNonPlanarAndRepeatedWaypoints) {
  std::vector<Vector3<double>> helix;
  for (int i = 0; i < 8; ++i) {
    const double a = 0.8 * i;
    helix.emplace_back(0.03 * std::cos(a), 0.03 * std::sin(a), 0.004 * i);
  }
  try {
    PlanarSplineMotion<double> m(helix, Quaternion<double>::Identity(), Quaternion<double>::Identity(),
                                 CartesianLimits<double>());
    FAIL() << "a helix is not planar";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("out of the plane"), std::string::npos) << e.what();
    EXPECT_NE(e.item().find("waypoint"), std::string::npos);
  }
  auto w = arcWaypoints<double>(5);
  w.insert(w.begin() + 2, w[2]);
  EXPECT_THROW(PlanarSplineMotion<double>(w, Quaternion<double>::Identity(), Quaternion<double>::Identity(),
                                          CartesianLimits<double>()),
               InvalidInput);
  EXPECT_THROW(PlanarSplineMotion<double>({Vector3<double>::Zero()}, Quaternion<double>::Identity(),
                                          Quaternion<double>::Identity(), CartesianLimits<double>()),
               InvalidInput);
}

TEST(PlanarSpline, TwoWaypointsGiveAStraightLineAndRetimingKeepsThePath) {
  const std::vector<Vector3<double>> w = {Vector3<double>::Zero(), Vector3<double>(0.05, 0, 0)};
  const PlanarSplineMotion<double> m(w, Quaternion<double>::Identity(), Quaternion<double>::Identity(),
                                     CartesianLimits<double>());
  EXPECT_NEAR(m.length(), 0.05, 1e-14);
  const PlanarSplineMotion<double> slow = m.withDuration(2 * m.duration());
  EXPECT_NEAR(slow.duration(), 2 * m.duration(), 1e-12);
  EXPECT_LE((slow.positionAtArcLength(0.02) - m.positionAtArcLength(0.02)).norm(), 1e-15);
}

TEST(PlanarSpline, SampleDoesNotAllocate) {
  const PlanarSplineMotion<double> m(arcWaypoints<double>(9), Quaternion<double>::Identity(),
                                     Quaternion<double>::Identity(), CartesianLimits<double>());
  MotionSample<double> s;
  Vector3<double> p;
  FULCRUM_EXPECT_NO_ALLOCATION({
    for (int k = 0; k < 100; ++k) {
      (void)m.sample(m.duration() * k / 100.0, s);
      (void)m.samplePosition(m.duration() * k / 100.0, p);
    }
  });
}

}  // namespace
}  // namespace fulcrum::trajectory
