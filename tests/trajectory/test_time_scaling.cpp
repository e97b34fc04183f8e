// Time scaling: closed-form time-optimal durations, limits at every 1 kHz sample, given-duration mode.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "allocation_guard.hpp"
#include "fulcrum/trajectory/time_scaling.hpp"
#include "test_support.hpp"

namespace fulcrum::trajectory {

// Explicit instantiation: every member compiles.
template class TimeScaling<float>;
template class TimeScaling<double>;

namespace {

template <class Scalar>
class TimeScalingTest : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(TimeScalingTest, Scalars);

// Walks a profile at 1 kHz (and at its end): position monotone, limits respected, jerk by differences.
template <class Scalar>
void checkLimits(const TimeScaling<Scalar>& p, const ProfileLimits<Scalar>& l, Scalar tol) {
  const Scalar T = p.duration();
  Scalar prev_a = 0, prev_s = 0;
  const int n = static_cast<int>(std::ceil(T / Scalar(1e-3)));
  for (int k = 0; k <= n; ++k) {
    const Scalar t = std::min(T, Scalar(k) * Scalar(1e-3));
    const ProfileState<Scalar> s = p.evaluate(t);
    ASSERT_LE(s.velocity, l.velocity * (Scalar(1) + tol) + tol) << "t=" << t;
    ASSERT_GE(s.velocity, -tol);
    ASSERT_LE(std::abs(s.acceleration), l.acceleration * (Scalar(1) + tol) + tol) << "t=" << t;
    ASSERT_GE(s.position, prev_s - tol);
    if (k > 0 && !std::isinf(l.jerk)) {
      const Scalar dt = t - std::min(T, Scalar(k - 1) * Scalar(1e-3));
      if (dt > Scalar(0)) {
        ASSERT_LE(std::abs(s.acceleration - prev_a) / dt, l.jerk * (Scalar(1) + tol) + tol) << "t=" << t;
      }
    }
    prev_a = s.acceleration;
    prev_s = s.position;
  }
  const ProfileState<Scalar> end = p.evaluate(T);
  EXPECT_NEAR(end.position, p.length(), tol * (Scalar(1) + p.length()));
  EXPECT_EQ(end.velocity, Scalar(0));
}

TYPED_TEST(TimeScalingTest, TrapezoidDurationsAreTheClosedFormOptimum) {
  using S = TypeParam;
  const S tol = std::is_same_v<S, double> ? S(1e-9) : S(1e-4);
  // Cruise reached: T = L/v + v/a.
  ProfileLimits<S> l{S(0.05), S(0.2)};
  auto p = TimeScaling<S>::timeOptimal(S(0.1), l);
  EXPECT_NEAR(p.duration(), S(0.1) / S(0.05) + S(0.05) / S(0.2), tol);
  checkLimits(p, l, tol);
  // Triangle: T = 2·sqrt(L/a).
  p = TimeScaling<S>::timeOptimal(S(0.005), l);
  EXPECT_NEAR(p.duration(), S(2) * std::sqrt(S(0.005) / S(0.2)), tol);
  checkLimits(p, l, tol);
}

TYPED_TEST(TimeScalingTest, DoubleSDurationsAreTheClosedFormOptimum) {
  using S = TypeParam;
  const S tol = std::is_same_v<S, double> ? S(1e-9) : S(1e-4);
  const ProfileLimits<S> l{S(0.05), S(0.2), S(2.0)};
  // (1) v, a and j all reached: T = L/v + v/a + a/j.
  auto p = TimeScaling<S>::timeOptimal(S(0.1), l);
  EXPECT_NEAR(p.duration(), S(0.1) / S(0.05) + S(0.05) / S(0.2) + S(0.2) / S(2.0), tol);
  checkLimits(p, l, tol);
  // (2) a reached, no cruise: Ta = (Tj + sqrt(Tj² + 4L/a))/2, T = 2Ta.
  const S L2 = S(0.012), tj = S(0.2) / S(2.0);
  p = TimeScaling<S>::timeOptimal(L2, l);
  EXPECT_NEAR(p.duration(), tj + std::sqrt(tj * tj + S(4) * L2 / S(0.2)), tol);
  EXPECT_NEAR(p.peakAcceleration(), S(0.2), tol);
  checkLimits(p, l, tol);
  // (3) neither: T = 4·cbrt(L/(2j)).
  const S L3 = S(0.0005);
  p = TimeScaling<S>::timeOptimal(L3, l);
  EXPECT_NEAR(p.duration(), S(4) * std::cbrt(L3 / S(4.0)), tol);
  checkLimits(p, l, tol);
  // v reached but not a (v·j < a²): Tj = sqrt(v/j), T = L/v + 2·sqrt(v/j).
  const ProfileLimits<S> l4{S(0.01), S(0.5), S(2.0)};
  p = TimeScaling<S>::timeOptimal(S(0.1), l4);
  EXPECT_NEAR(p.duration(), S(0.1) / S(0.01) + S(2) * std::sqrt(S(0.01) / S(2.0)), tol);
  checkLimits(p, l4, tol);
}

TYPED_TEST(TimeScalingTest, RandomProfilesRespectLimits) {
  using S = TypeParam;
  const S tol = std::is_same_v<S, double> ? S(1e-9) : S(2e-4);
  std::mt19937_64 rng(fulcrum::test::kSeed + 600);
  std::uniform_real_distribution<double> u(-3, 0.5);
  for (std::size_t i = 0; i < fulcrum::test::randomCount(200); ++i) {
    const ProfileLimits<S> l{S(std::pow(10, u(rng))), S(std::pow(10, u(rng) + 0.5)),
                             i % 3 == 0 ? std::numeric_limits<S>::infinity() : S(std::pow(10, u(rng) + 1))};
    const S L = S(std::pow(10, u(rng)));
    const auto p = TimeScaling<S>::timeOptimal(L, l);
    if (p.duration() > S(10)) continue;  // keep the 1 kHz walk short
    checkLimits(p, l, tol);
    const auto q = TimeScaling<S>::withDuration(L, l, p.duration() * S(1.7));
    EXPECT_NEAR(q.duration(), p.duration() * S(1.7), tol * p.duration());
    checkLimits(q, l, tol);
  }
}

TYPED_TEST(TimeScalingTest, GivenDurationModeIsExactAndRejectsTooShort) {
  using S = TypeParam;
  const ProfileLimits<S> l{S(0.05), S(0.2), S(2.0)};
  const auto fastest = TimeScaling<S>::timeOptimal(S(0.1), l);
  for (const S f : {S(1.0), S(1.01), S(1.5), S(4.0)}) {
    const auto p = TimeScaling<S>::withDuration(S(0.1), l, fastest.duration() * f);
    const S tol = std::is_same_v<S, double> ? S(1e-12) : S(1e-5);
    EXPECT_NEAR(p.duration(), fastest.duration() * f, tol);
  }
  EXPECT_THROW((void)TimeScaling<S>::withDuration(S(0.1), l, fastest.duration() * S(0.9)), InvalidInput);
}

TYPED_TEST(TimeScalingTest, BadLimitsThrow) {
  using S = TypeParam;
  EXPECT_THROW((void)TimeScaling<S>::timeOptimal(S(0), {S(1), S(1)}), InvalidInput);
  EXPECT_THROW((void)TimeScaling<S>::timeOptimal(S(1), {S(-1), S(1)}), InvalidInput);
  EXPECT_THROW((void)TimeScaling<S>::timeOptimal(S(1), {S(1), std::numeric_limits<S>::quiet_NaN()}), InvalidInput);
  EXPECT_THROW((void)TimeScaling<S>::timeOptimal(S(1), {S(1), S(1), S(0)}), InvalidInput);
  EXPECT_EQ(TimeScaling<S>::timeOptimalNoThrow(S(-1), {S(1), S(1)}).duration(), S(0));
}

TEST(TimeScaling, EvaluateDoesNotAllocate) {
  const auto p = TimeScaling<double>::timeOptimal(0.1, {0.05, 0.2, 2.0});
  double acc = 0;
  FULCRUM_EXPECT_NO_ALLOCATION({
    for (int k = 0; k < 3000; ++k) acc += p.evaluate(1e-3 * k).position;
  });
  EXPECT_GT(acc, 0.0);
}

}  // namespace
}  // namespace fulcrum::trajectory
