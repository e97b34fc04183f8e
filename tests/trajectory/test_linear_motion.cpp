// Linear motion (eq. 3): exact endpoints, on the chord, unit quaternions, rotation fraction equal to
// translation fraction, the short path for an antipodal goal, limits, bad input, no allocation.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "allocation_guard.hpp"
#include "fulcrum/trajectory/linear_motion.hpp"
#include "test_support.hpp"

namespace fulcrum::trajectory {

// Explicit instantiation: every member compiles.
template class LinearMotion<float>;
template class LinearMotion<double>;
static_assert(Primitive<LinearMotion<double>>);

namespace {


template <class Scalar>
Isometry3<Scalar> makePose(const Vector3<Scalar>& p, const Quaternion<Scalar>& q) {
  Isometry3<Scalar> T = Isometry3<Scalar>::Identity();
  T.linear() = q.toRotationMatrix();
  T.translation() = p;
  return T;
}

template <class Scalar>
class LinearMotionTest : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(LinearMotionTest, Scalars);

TYPED_TEST(LinearMotionTest, EndpointsChordAndSharedFraction) {
  using S = TypeParam;
  const bool dbl = std::is_same_v<S, double>;
  const S tol = dbl ? S(1e-12) : S(2e-6);
  std::mt19937_64 rng(fulcrum::test::kSeed + 700);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  const CartesianLimits<S> limits;
  for (int trial = 0; trial < 20; ++trial) {
    const Vector3<S> pa(S(u(rng)), S(u(rng)), S(u(rng))), pb(S(u(rng)), S(u(rng)), S(u(rng)));
    const Quaternion<S> qa = fulcrum::test::randomQuaternion<S>(rng), qb = fulcrum::test::randomQuaternion<S>(rng);
    const LinearMotion<S> m(makePose(pa, qa), makePose(pb, qb), limits);
    MotionSample<S> s;
    ASSERT_EQ(m.sample(S(0), s), Status::kOk);
    EXPECT_LE((s.pose.translation() - pa).norm(), tol);
    EXPECT_LE((s.pose.linear() - qa.toRotationMatrix()).norm(), S(4) * tol);
    ASSERT_EQ(m.sample(m.duration(), s), Status::kOk);
    EXPECT_LE((s.pose.translation() - pb).norm(), tol);
    EXPECT_LE((s.pose.linear() - qb.toRotationMatrix()).norm(), S(4) * tol);
    EXPECT_EQ(s.twist, core::Twist<S>::Zero()) << "rest at the end";
    const Vector3<S> chord = (pb - pa).normalized();
    S total_angle = 0;
    ASSERT_EQ(core::angularDistance(qa, qb, total_angle), Status::kOk);
    for (int k = 0; k <= 200; ++k) {
      const S t = m.duration() * S(k) / S(200);
      ASSERT_EQ(m.sample(t, s), Status::kOk);
      const Vector3<S> d = s.pose.translation() - pa;
      EXPECT_LE((d - d.dot(chord) * chord).norm(), tol) << "distance to the chord";
      const S f_trans = d.norm() / (pb - pa).norm();
      const Quaternion<S> q = m.orientation(s.s);
      EXPECT_LE(std::abs(q.norm() - S(1)), dbl ? S(1e-15) : S(1e-6));
      S partial = 0;
      ASSERT_EQ(core::angularDistance(qa, q, partial), Status::kOk);
      EXPECT_NEAR(partial / total_angle, f_trans, dbl ? S(1e-12) : S(2e-4)) << "rotation fraction = translation fraction";
    }
  }
}

TYPED_TEST(LinearMotionTest, AntipodalGoalTakesTheShortPath) {
  using S = TypeParam;
  const Quaternion<S> qa = Quaternion<S>::Identity();
  Quaternion<S> qb(Eigen::AngleAxis<S>(S(0.5), Vector3<S>::UnitZ()));
  qb.coeffs() = -qb.coeffs();  // same rotation, other hemisphere
  const LinearMotion<S> m(makePose(Vector3<S>::Zero().eval(), qa), makePose(Vector3<S>(0.01, 0, 0), qb),
                          CartesianLimits<S>());
  const S tol = std::is_same_v<S, double> ? S(1e-12) : S(1e-5);
  EXPECT_NEAR(m.angle(), S(0.5), tol);
}

TYPED_TEST(LinearMotionTest, SpeedsRespectTheLimits) {
  using S = TypeParam;
  const S tol = std::is_same_v<S, double> ? S(1e-9) : S(1e-4);
  CartesianLimits<S> l;
  l.linear_velocity = S(0.03);
  l.angular_velocity = S(0.5);
  // Rotation-bound and translation-bound motions.
  for (const S angle : {S(0.1), S(2.5)}) {
    const LinearMotion<S> m(makePose(Vector3<S>::Zero().eval(), Quaternion<S>::Identity()),
                            makePose(Vector3<S>(0.1, 0.05, 0), Quaternion<S>(Eigen::AngleAxis<S>(angle, Vector3<S>::UnitX()))),
                            l);
    MotionSample<S> s;
    for (S t = 0; t <= m.duration(); t += S(1e-3)) {
      ASSERT_EQ(m.sample(t, s), Status::kOk);
      EXPECT_LE(s.twist.template head<3>().norm(), l.linear_velocity * (S(1) + tol));
      EXPECT_LE(s.twist.template tail<3>().norm(), l.angular_velocity * (S(1) + tol));
      EXPECT_LE(s.acceleration.template head<3>().norm(), l.linear_acceleration * (S(1) + tol));
      EXPECT_LE(s.acceleration.template tail<3>().norm(), l.angular_acceleration * (S(1) + tol));
    }
  }
}

TYPED_TEST(LinearMotionTest, TwistMatchesFiniteDifferences) {
  using S = TypeParam;
  if (!std::is_same_v<S, double>) GTEST_SKIP() << "finite differences need double precision";
  const Vector3<S> axis = Vector3<S>(1, 2, 3).normalized();
  const LinearMotion<S> m(makePose(Vector3<S>(0.01, 0.02, 0.03), Quaternion<S>(Eigen::AngleAxis<S>(0.3, Vector3<S>::UnitY()))),
                          makePose(Vector3<S>(0.05, -0.02, 0.01), Quaternion<S>(Eigen::AngleAxis<S>(1.1, axis))),
                          CartesianLimits<S>());
  const S h = S(1e-6);
  for (int k = 1; k < 50; ++k) {
    const S t = m.duration() * S(k) / S(50);
    MotionSample<S> a, b, c;
    ASSERT_EQ(m.sample(t - h, a), Status::kOk);
    ASSERT_EQ(m.sample(t, b), Status::kOk);
    ASSERT_EQ(m.sample(t + h, c), Status::kOk);
    EXPECT_LE(((c.pose.translation() - a.pose.translation()) / (2 * h) - b.twist.template head<3>()).norm(), 1e-8);
    Vector3<S> w;
    ASSERT_EQ(core::logSO3(Matrix3<S>(c.pose.linear() * a.pose.linear().transpose()), w), Status::kOk);
    EXPECT_LE((w / (2 * h) - b.twist.template tail<3>()).norm(), 1e-8);
  }
}

TYPED_TEST(LinearMotionTest, BadInputAndOutOfRangeTimes) {
  using S = TypeParam;
  const Isometry3<S> I = Isometry3<S>::Identity();
  EXPECT_THROW(LinearMotion<S>(I, I, CartesianLimits<S>()), InvalidInput) << "zero-length motion";
  Isometry3<S> bad = I;
  bad.linear() *= S(1.1);
  EXPECT_THROW(LinearMotion<S>(I, bad, CartesianLimits<S>()), InvalidInput) << "non-orthonormal rotation";
  bad = I;
  bad.translation().x() = std::numeric_limits<S>::quiet_NaN();
  EXPECT_THROW(LinearMotion<S>(I, bad, CartesianLimits<S>()), InvalidInput);
  CartesianLimits<S> l;
  l.linear_velocity = 0;
  Isometry3<S> b = I;
  b.translation().x() = S(0.1);
  EXPECT_THROW(LinearMotion<S>(I, b, l), InvalidInput);
  const LinearMotion<S> m(I, b, CartesianLimits<S>());
  EXPECT_THROW((void)m.withDuration(m.duration() * S(0.5)), InvalidInput);
  EXPECT_NEAR(m.withDuration(m.duration() * S(2)).duration(), m.duration() * S(2), m.duration() * S(1e-5));
  MotionSample<S> s;
  s.s = S(42);
  EXPECT_EQ(m.sample(S(-0.1), s), Status::kOutOfRange);
  EXPECT_EQ(m.sample(m.duration() + S(0.1), s), Status::kOutOfRange);
  EXPECT_EQ(m.sample(std::numeric_limits<S>::quiet_NaN(), s), Status::kNonFiniteInput);
  EXPECT_EQ(s.s, S(42)) << "untouched";
}

TEST(LinearMotion, SampleDoesNotAllocate) {
  Isometry3<double> b = Isometry3<double>::Identity();
  b.translation() << 0.1, 0, 0;
  const LinearMotion<double> m(Isometry3<double>::Identity(), b, CartesianLimits<double>());
  MotionSample<double> s;
  FULCRUM_EXPECT_NO_ALLOCATION({
    for (int k = 0; k < 100; ++k) (void)m.sample(m.duration() * k / 100.0, s);
  });
}

}  // namespace
}  // namespace fulcrum::trajectory
