// Rotations: slerp against Eigen and the short-path rule; exp/log round trips near 0 and π;
// NaN and non-unit input give a status; no allocation.
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "allocation_guard.hpp"
#include "fulcrum/core/rotation.hpp"
#include "test_support.hpp"

namespace fulcrum::core {
namespace {

using test::Tolerance;

template <class Scalar>
class RotationTest : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(RotationTest, Scalars);

template <class Scalar>
Scalar rotationDistance(const Quaternion<Scalar>& a, const Quaternion<Scalar>& b) {
  return std::min((a.coeffs() - b.coeffs()).norm(), (a.coeffs() + b.coeffs()).norm());
}

TYPED_TEST(RotationTest, SlerpMatchesEigenAndEndpoints) {
  using S = TypeParam;
  std::mt19937_64 rng(test::kSeed + 1);
  std::uniform_real_distribution<double> ut(0.0, 1.0);
  for (std::size_t i = 0; i < test::randomCount(2000); ++i) {
    const Quaternion<S> q0 = test::randomQuaternion<S>(rng);
    const Quaternion<S> q1 = test::randomQuaternion<S>(rng);
    const S t = static_cast<S>(ut(rng));
    Quaternion<S> q;
    ASSERT_EQ(slerp(q0, q1, t, q), Status::kOk);
    const Quaternion<S> eigen = q0.slerp(t, q1);  // Eigen also takes the short path
    EXPECT_LE(rotationDistance(q, eigen), Tolerance<S>::loose) << "i=" << i;
    EXPECT_LE(std::abs(q.norm() - S(1)), Tolerance<S>::tight);
    Quaternion<S> e0, e1;
    ASSERT_EQ(slerp(q0, q1, S(0), e0), Status::kOk);
    ASSERT_EQ(slerp(q0, q1, S(1), e1), Status::kOk);
    EXPECT_LE(rotationDistance(e0, q0), Tolerance<S>::tight);
    EXPECT_LE(rotationDistance(e1, q1), Tolerance<S>::tight);
  }
}

TYPED_TEST(RotationTest, SlerpTakesTheShortPath) {
  using S = TypeParam;
  std::mt19937_64 rng(test::kSeed + 2);
  for (std::size_t i = 0; i < test::randomCount(1000); ++i) {
    const Quaternion<S> q0 = test::randomQuaternion<S>(rng);
    Quaternion<S> q1 = test::randomQuaternion<S>(rng);
    if (q0.dot(q1) > S(0)) q1.coeffs() = -q1.coeffs();  // the long way round in R^4
    S total = 0;
    ASSERT_EQ(angularDistance(q0, q1, total), Status::kOk);
    ASSERT_LE(total, S(std::numbers::pi) + Tolerance<S>::loose);
    for (const S t : {S(0.25), S(0.5), S(0.75)}) {
      Quaternion<S> a, b;
      ASSERT_EQ(slerp(q0, q1, t, a), Status::kOk);
      Quaternion<S> minus_q1 = q1;
      minus_q1.coeffs() = -q1.coeffs();
      ASSERT_EQ(slerp(q0, minus_q1, t, b), Status::kOk);
      EXPECT_LE(rotationDistance(a, b), Tolerance<S>::loose) << "sign of q1 must not matter";
      S partial = 0;
      ASSERT_EQ(angularDistance(q0, a, partial), Status::kOk);
      EXPECT_NEAR(partial, t * total, S(10) * Tolerance<S>::loose) << "rotation fraction = t";
    }
  }
}

TYPED_TEST(RotationTest, SlerpOfNearlyEqualAndAntipodalQuaternions) {
  using S = TypeParam;
  const Quaternion<S> q0 = Quaternion<S>::Identity();
  Quaternion<S> tiny;
  ASSERT_EQ(fromAxisAngle(Vector3<S>::UnitZ(), S(1e-7), tiny), Status::kOk);
  Quaternion<S> q;
  ASSERT_EQ(slerp(q0, tiny, S(0.5), q), Status::kOk);
  EXPECT_TRUE(allFinite(q));
  Quaternion<S> antipode = q0;
  antipode.coeffs() = -q0.coeffs();  // same rotation: the path has zero length
  ASSERT_EQ(slerp(q0, antipode, S(0.3), q), Status::kOk);
  EXPECT_LE(rotationDistance(q, q0), Tolerance<S>::tight);
}

TYPED_TEST(RotationTest, ExpLogRoundTripIncludingNearZeroAndPi) {
  using S = TypeParam;
  std::mt19937_64 rng(test::kSeed + 3);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  // double meets 1e-12; float is limited by its 24-bit mantissa.
  const S tol = std::is_same_v<S, double> ? S(1e-12) : S(2e-6);
  const std::size_t n = test::randomCount(std::is_same_v<S, double> ? 100000 : 20000);
  for (std::size_t i = 0; i < n; ++i) {
    const Vector3<S> axis = test::randomUnitVector<S>(rng);
    double angle = 0.0;
    switch (i % 4) {
      case 0: angle = std::numbers::pi * u01(rng); break;                // anywhere
      case 1: angle = 1e-9 * u01(rng); break;                // within 1e-9 of 0
      case 2: angle = std::numbers::pi - 1e-9 * u01(rng); break;         // within 1e-9 of π
      default: angle = (i % 8 == 3) ? 0.0 : std::numbers::pi; break;     // exactly 0 and π
    }
    const Matrix3<S> R = Eigen::AngleAxis<S>(static_cast<S>(angle), axis).toRotationMatrix();
    Vector3<S> omega;
    ASSERT_EQ(logSO3(R, omega), Status::kOk) << "i=" << i;
    ASSERT_TRUE(allFinite(omega));
    EXPECT_LE(omega.norm(), S(std::numbers::pi) + tol);
    Matrix3<S> back = Matrix3<S>::Zero();
    ASSERT_EQ(expSO3(omega, back), Status::kOk);
    EXPECT_LE((back - R).norm(), tol) << "i=" << i << " angle=" << angle;
  }
}

TYPED_TEST(RotationTest, LogOfExpIsIdentityBelowPi) {
  using S = TypeParam;
  std::mt19937_64 rng(test::kSeed + 4);
  std::uniform_real_distribution<double> u(0.0, 3.0);
  for (std::size_t i = 0; i < test::randomCount(5000); ++i) {
    const Vector3<S> omega = (test::randomUnitVector<S>(rng) * static_cast<S>(u(rng))).eval();
    Quaternion<S> q;
    ASSERT_EQ(expQuaternion(omega, q), Status::kOk);
    Vector3<S> back;
    ASSERT_EQ(logQuaternion(q, back), Status::kOk);
    EXPECT_LE((back - omega).norm(), S(10) * Tolerance<S>::tight * (S(1) + omega.norm()));
  }
}

TYPED_TEST(RotationTest, AxisAngleHelpers) {
  using S = TypeParam;
  Quaternion<S> q;
  ASSERT_EQ(fromAxisAngle(Vector3<S>(0, 0, 2), S(0.5), q), Status::kOk);  // axis normalised here
  Vector3<S> axis;
  S angle = 0;
  ASSERT_EQ(toAxisAngle(q, axis, angle), Status::kOk);
  EXPECT_NEAR(angle, S(0.5), Tolerance<S>::tight);
  EXPECT_LE((axis - Vector3<S>::UnitZ()).norm(), Tolerance<S>::tight);
  EXPECT_EQ(fromAxisAngle(Vector3<S>::Zero(), S(0.5), q), Status::kInvalidArgument);
  ASSERT_EQ(toAxisAngle(Quaternion<S>::Identity(), axis, angle), Status::kOk);
  EXPECT_EQ(angle, S(0));
  EXPECT_EQ(axis, Vector3<S>::UnitX());
}

TYPED_TEST(RotationTest, HatVee) {
  using S = TypeParam;
  const Vector3<S> a(1, 2, 3), b(-2, 0.5, 4);
  EXPECT_LE((hat(a) * b - a.cross(b)).norm(), Tolerance<S>::tight);
  EXPECT_EQ(vee(hat(a)), a);
}

TYPED_TEST(RotationTest, NonFiniteAndNonUnitInputGiveStatusAndLeaveOutputs) {
  using S = TypeParam;
  const S nan = std::numeric_limits<S>::quiet_NaN();
  const S inf = std::numeric_limits<S>::infinity();
  const Quaternion<S> id = Quaternion<S>::Identity();
  const Quaternion<S> bad(nan, 0, 0, 0);
  const Quaternion<S> not_unit(2, 0, 0, 0);
  Quaternion<S> q = id;
  EXPECT_EQ(slerp(bad, id, S(0.5), q), Status::kNonFiniteInput);
  EXPECT_EQ(slerp(id, id, nan, q), Status::kNonFiniteInput);
  EXPECT_EQ(slerp(id, id, inf, q), Status::kNonFiniteInput);
  EXPECT_EQ(slerp(not_unit, id, S(0.5), q), Status::kNotNormalized);
  EXPECT_EQ(q.coeffs(), id.coeffs()) << "output must be untouched on failure";
  Vector3<S> omega = Vector3<S>::Constant(7);
  EXPECT_EQ(logQuaternion(bad, omega), Status::kNonFiniteInput);
  EXPECT_EQ(logQuaternion(not_unit, omega), Status::kNotNormalized);
  Matrix3<S> R = Matrix3<S>::Identity();
  R(1, 2) = nan;
  EXPECT_EQ(logSO3(R, omega), Status::kNonFiniteInput);
  EXPECT_EQ(logSO3(Matrix3<S>(Matrix3<S>::Identity() * S(2)), omega), Status::kNotNormalized);
  Matrix3<S> reflection = Matrix3<S>::Identity();
  reflection(2, 2) = -1;
  EXPECT_EQ(logSO3(reflection, omega), Status::kNotNormalized) << "det = -1 is not a rotation";
  EXPECT_EQ(omega, Vector3<S>::Constant(7));
  EXPECT_EQ(expSO3(Vector3<S>(nan, 0, 0), R), Status::kNonFiniteInput);
  EXPECT_EQ(expQuaternion(Vector3<S>(0, inf, 0), q), Status::kNonFiniteInput);
  S angle = 3;
  EXPECT_EQ(angularDistance(bad, id, angle), Status::kNonFiniteInput);
  EXPECT_EQ(angle, S(3));
  Vector3<S> axis;
  EXPECT_EQ(toAxisAngle(bad, axis, angle), Status::kNonFiniteInput);
  EXPECT_EQ(fromAxisAngle(Vector3<S>(nan, 0, 1), S(1), q), Status::kNonFiniteInput);
}

TYPED_TEST(RotationTest, RollPitchYawMatchesTheElementaryRotationsAndRoundTrips) {
  using S = TypeParam;
  std::mt19937_64 rng(test::kSeed + 40);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> half(-std::numbers::pi / 2, std::numbers::pi / 2);
  const auto Rx = [](double a) {
    Eigen::Matrix3d R;
    R << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
    return R;
  };
  const auto Ry = [](double a) {
    Eigen::Matrix3d R;
    R << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
    return R;
  };
  const auto Rz = [](double a) {
    Eigen::Matrix3d R;
    R << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
    return R;
  };
  for (int i = 0; i < 2000; ++i) {
    const double r = angle(rng), p = half(rng), y = angle(rng);
    // Independent oracle: the product of the elementary matrices, written out.
    const Eigen::Matrix3d expected = Rz(y) * Ry(p) * Rx(r);
    const Matrix3<S> R = fromRollPitchYaw(S(r), S(p), S(y));
    EXPECT_LT((R.template cast<double>() - expected).norm(), 8 * Tolerance<S>::tight) << i;
    const Vector3<S> rpy = toRollPitchYaw(R);
    EXPECT_LT((fromRollPitchYaw(rpy(0), rpy(1), rpy(2)) - R).norm(), 8 * Tolerance<S>::tight) << i;
    if (std::abs(p) < 1.5) {  // away from the gimbal lock the angles themselves come back
      EXPECT_LT(std::abs(double(rpy(0)) - r), 16 * Tolerance<S>::tight) << i;
      EXPECT_LT(std::abs(double(rpy(1)) - p), 16 * Tolerance<S>::tight) << i;
      EXPECT_LT(std::abs(double(rpy(2)) - y), 16 * Tolerance<S>::tight) << i;
    }
  }
  // At and next to pitch = ±π/2: the matrix round trip holds, pitch stays accurate (asin(-R(2,0))
  // would lose half the digits there) and the result is finite.
  for (const double p : {std::numbers::pi / 2, -std::numbers::pi / 2, std::numbers::pi / 2 - 1e-6,
                         -std::numbers::pi / 2 + 1e-7}) {
    const Matrix3<S> R = fromRollPitchYaw(S(0.3), S(p), S(-1.1));
    const Vector3<S> rpy = toRollPitchYaw(R);
    EXPECT_TRUE(rpy.allFinite());
    EXPECT_LT((fromRollPitchYaw(rpy(0), rpy(1), rpy(2)) - R).norm(), 8 * Tolerance<S>::tight) << p;
    EXPECT_LT(std::abs(double(rpy(1)) - double(S(p))), 8 * Tolerance<S>::tight) << p;
  }
}

TYPED_TEST(RotationTest, LoopFunctionsDoNotAllocate) {
  using S = TypeParam;
  const Quaternion<S> q0 = Quaternion<S>::Identity();
  const Quaternion<S> q1(Eigen::AngleAxis<S>(S(1), Vector3<S>::UnitY()));
  Quaternion<S> q;
  Vector3<S> omega(S(0.1), S(0.2), S(0.3));
  Matrix3<S> R = Matrix3<S>::Identity();  // GCC 12 cannot see that expSO3 fills it
  S angle;
  Vector3<S> axis;
  FULCRUM_EXPECT_NO_ALLOCATION({
    (void)slerp(q0, q1, S(0.3), q);
    (void)expQuaternion(omega, q);
    (void)expSO3(omega, R);
    (void)logSO3(R, omega);
    (void)logQuaternion(q, omega);
    (void)angularDistance(q0, q1, angle);
    (void)fromAxisAngle(axis.setUnit(1), S(0.2), q);
    (void)toAxisAngle(q, axis, angle);
    R = fromRollPitchYaw(S(0.1), S(0.2), S(0.3));
    omega = toRollPitchYaw(R);
  });
}

}  // namespace
}  // namespace fulcrum::core
