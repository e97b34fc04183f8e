// Synchronized motion (eq. 6) and sequences: follower = A·leader at every sample, same timing;
// sequences join primitives continuously and refuse gaps.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "allocation_guard.hpp"
#include "fulcrum/trajectory/sequence.hpp"
#include "fulcrum/trajectory/synchronized_motion.hpp"
#include "test_support.hpp"

namespace fulcrum::trajectory {

// Explicit instantiation: every member compiles.
template class SynchronizedMotion<LinearMotion<float>>;
template class SynchronizedMotion<PlanarSplineMotion<double>>;
template class Sequence<double>;
static_assert(Primitive<SynchronizedMotion<PlanarSplineMotion<double>>>);
static_assert(Primitive<Dwell<double>>);

namespace {


PlanarSplineMotion<double> leader() {
  std::vector<Vector3<double>> w;
  for (int i = 0; i < 7; ++i) w.emplace_back(0.01 * i, 0.02 * std::sin(0.5 * i), 0.0);
  return PlanarSplineMotion<double>(w, Quaternion<double>::Identity(),
                                    Quaternion<double>(Eigen::AngleAxisd(0.3, Vector3<double>::UnitZ())),
                                    CartesianLimits<double>());
}

template <class Scalar>
class SynchronizedTest : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(SynchronizedTest, Scalars);

TYPED_TEST(SynchronizedTest, FollowerIsTheMappedLeaderAtEverySample) {
  using S = TypeParam;
  const bool dbl = std::is_same_v<S, double>;
  Isometry3<S> b = Isometry3<S>::Identity();
  b.translation() << S(0.04), S(0.01), S(-0.02);
  b.linear() = Eigen::AngleAxis<S>(S(0.8), Vector3<S>::UnitY()).toRotationMatrix();
  const LinearMotion<S> lead(Isometry3<S>::Identity(), b, CartesianLimits<S>());
  const Matrix3<S> R = Eigen::AngleAxis<S>(S(0.4), Vector3<S>(1, 2, 3).normalized()).toRotationMatrix();
  const AffineMap<S> A = AffineMap<S>::similarity(S(1.3), R, Vector3<S>(S(0.1), S(-0.2), S(0.05)));
  const SynchronizedMotion<LinearMotion<S>> follower(lead, A);
  EXPECT_EQ(follower.duration(), lead.duration());
  MotionSample<S> l, f;
  for (int k = 0; k <= 300; ++k) {
    const S t = lead.duration() * S(k) / S(300);
    ASSERT_EQ(lead.sample(t, l), Status::kOk);
    ASSERT_EQ(follower.sample(t, f), Status::kOk);
    EXPECT_LE((f.pose.translation() - A(l.pose.translation())).norm(), dbl ? S(1e-12) : S(1e-6));
    EXPECT_LE((f.pose.linear() - R * l.pose.linear()).norm(), dbl ? S(1e-12) : S(1e-5));
    EXPECT_LE((f.twist.template head<3>() - S(1.3) * R * l.twist.template head<3>()).norm(), dbl ? S(1e-12) : S(1e-6));
  }
}

TEST(Synchronized, FollowsASplineAndRetimesWithIt) {
  const auto lead = leader();
  const AffineMap<double> A = AffineMap<double>::similarity(0.8, Eigen::Matrix3d::Identity(), Vector3<double>(0, 0.05, 0));
  const SynchronizedMotion<PlanarSplineMotion<double>> f(lead, A);
  const auto slow = f.withDuration(lead.duration() * 1.5);
  EXPECT_NEAR(slow.duration(), lead.duration() * 1.5, 1e-12);
  EXPECT_NEAR(slow.leader().duration(), slow.duration(), 0.0);
}

TEST(Synchronized, RejectsSingularAndMirroringMaps) {
  const auto lead = leader();
  AffineMap<double> A;
  A.A.setZero();
  EXPECT_THROW(SynchronizedMotion<PlanarSplineMotion<double>>(lead, A), InvalidInput);
  A.A = Eigen::Matrix3d::Identity();
  A.A(2, 2) = -1;
  EXPECT_THROW(SynchronizedMotion<PlanarSplineMotion<double>>(lead, A), InvalidInput);
}

TEST(Sequence, JoinsPrimitivesContinuouslyAndSamplesAcrossThem) {
  const auto spline = leader();
  Isometry3<double> far = spline.endPose();
  far.translation().z() += 0.03;
  const LinearMotion<double> lift(spline.endPose(), far, CartesianLimits<double>());
  const Sequence<double> seq({spline, Dwell<double>(spline.endPose(), 0.25), lift});
  EXPECT_NEAR(seq.duration(), spline.duration() + 0.25 + lift.duration(), 1e-12);
  MotionSample<double> prev, s;
  ASSERT_EQ(seq.sample(0.0, prev), Status::kOk);
  double worst_jump = 0, worst_v_jump = 0;
  for (int k = 1; k <= 5000; ++k) {
    const double t = seq.duration() * k / 5000.0;
    std::size_t index = 99;
    ASSERT_EQ(seq.sample(t, s, &index), Status::kOk);
    ASSERT_LT(index, 3U);
    worst_jump = std::max(worst_jump, (s.pose.translation() - prev.pose.translation()).norm());
    worst_v_jump = std::max(worst_v_jump, (s.twist - prev.twist).norm());
    prev = s;
  }
  EXPECT_LT(worst_jump, 1e-4) << "continuous positions";
  EXPECT_LT(worst_v_jump, 1e-3) << "velocity-continuous joins";
  EXPECT_LE((s.pose.translation() - far.translation()).norm(), 1e-12);
  EXPECT_EQ(seq.sample(seq.duration() + 1, s), Status::kOutOfRange);
}

TEST(Sequence, RefusesAGapNamingTheJoin) {
  const auto spline = leader();
  Isometry3<double> elsewhere = spline.endPose();
  elsewhere.translation().x() += 0.01;
  Isometry3<double> far = elsewhere;
  far.translation().z() += 0.02;
  try {
    Sequence<double> seq({spline, LinearMotion<double>(elsewhere, far, CartesianLimits<double>())});
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.item(), "Sequence join 1");
  }
  EXPECT_THROW(Sequence<double>({}), InvalidInput);
}

TEST(Sequence, SampleDoesNotAllocate) {
  const auto spline = leader();
  const Sequence<double> seq({spline, Dwell<double>(spline.endPose(), 0.1)});
  const SynchronizedMotion<PlanarSplineMotion<double>> f(spline, AffineMap<double>{});
  MotionSample<double> s;
  FULCRUM_EXPECT_NO_ALLOCATION({
    for (int k = 0; k < 100; ++k) {
      (void)seq.sample(seq.duration() * k / 100.0, s);
      (void)f.sample(f.duration() * k / 100.0, s);
    }
  });
}

}  // namespace
}  // namespace fulcrum::trajectory
