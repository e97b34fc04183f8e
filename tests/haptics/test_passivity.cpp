// Time-domain passivity: a sampled spring is passive for the observer (backward-difference
// velocity), so the controller leaves its force untouched; a delayed spring pumps energy into a
// lightly damped hand and oscillates with growing amplitude, and the controller keeps it bounded with
// the observed energy never negative; bad input is refused; no allocation.
#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <string>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "allocation_guard.hpp"
#include "fulcrum/haptics.hpp"
#include "test_support.hpp"

namespace fulcrum::haptics {
namespace {

using core::Status;
using V1 = Eigen::Matrix<double, 1, 1>;

TEST(Passivity, APassiveSpringPassesUnchanged) {
  PassivityController<3> pc;
  const double k = 800.0, dt = 1e-3;
  Eigen::Vector3d x_prev = Eigen::Vector3d::Zero();
  long changed = 0;
  for (int n = 1; n <= 5000; ++n) {
    const double t = n * dt;
    const Eigen::Vector3d x(0.004 * std::sin(3.0 * t), 0.002 * std::sin(7.0 * t + 1.0), 0.003 * std::cos(2.0 * t) - 0.003);
    const Eigen::Vector3d v = (x - x_prev) / dt, f = -k * x;
    Eigen::Vector3d out;
    ASSERT_EQ(pc.filter(f, v, out), Status::kOk);
    if (out != f) ++changed;
    EXPECT_GE(pc.energy(), 0.0);
    x_prev = x;
  }
  EXPECT_EQ(changed, 0);
  EXPECT_EQ(pc.dissipated(), 0.0);
}

// A 1-DoF hand (mass m, held by the operator with stiffness kh and damping bh around 0) touching a
// spring rendered `delay` cycles late. Returns the largest |x| in the last second.
double delayedSpring(bool with_pc, double* first_second = nullptr, double* min_energy = nullptr) {
  const double m = 0.5, kh = 50.0, bh = 0.5, k = 1000.0, dt = 1e-3;
  const int delay = 50;  // 50 ms
  std::deque<double> past(delay, 0.0);
  double x = 0.002, v = 0.0, peak_last = 0.0, peak_first = 0.0, emin = 0.0;
  PassivityController<1> pc;
  for (int n = 0; n < 6000; ++n) {
    const double f_env = -k * past.front();  // the force computed from a 50 ms old position
    past.pop_front();
    V1 out(f_env);
    if (with_pc) {
      const Status s = pc.filter(V1(f_env), V1(v), out);
      EXPECT_TRUE(s == Status::kOk || s == Status::kThresholdReached);
      emin = std::min(emin, pc.energy());
    }
    const double a = (out(0) - kh * x - bh * v) / m;
    v += a * dt;
    x += v * dt;
    past.push_back(x);
    if (n < 1000) peak_first = std::max(peak_first, std::abs(x));
    if (n >= 5000) peak_last = std::max(peak_last, std::abs(x));
  }
  if (first_second != nullptr) *first_second = peak_first;
  if (min_energy != nullptr) *min_energy = emin;
  return peak_last;
}

TEST(Passivity, TheControllerStabilisesADelayedSpring) {
  double first = 0.0, emin = 0.0;
  const double raw = delayedSpring(false, &first);
  EXPECT_GT(raw, 10.0 * first) << "the delayed spring is unstable on its own";
  const double damped = delayedSpring(true, &first, &emin);
  EXPECT_LE(damped, first) << "bounded: no larger in the sixth second than in the first";
  EXPECT_LT(damped, 0.01 * raw);
  // Energy is owed only where the damper is capped or the hand nearly still (measured −0.29 mJ).
  EXPECT_GE(emin, -1e-3);
  ::testing::Test::RecordProperty("peaks", std::to_string(raw) + " raw, " + std::to_string(damped) + " with the controller");
  ::testing::Test::RecordProperty("min_energy", std::to_string(emin));
}

// A debt held through free space is paid back at the next contact over `payback_time` (0.2 s by
// default) instead of in its first cycles at full strength; within a contact every deficit is still
// dissipated in its cycle; a bad horizon is refused by name.
TEST(Passivity, AHeldDebtIsPaidBackOverTheHorizon) {
  using V = PassivityController<1>::Vector;
  constexpr double kDt = 1e-3, kV = 0.05;
  PassivityOptions at_once_options;
  at_once_options.payback_time = 0.0;
  PassivityController<1> spread, at_once(at_once_options);
  ASSERT_EQ(PassivityOptions{}.payback_time, 0.2);
  V out, out_once;
  // An active contact (3 N along the motion: more than the capped damper can take), then free space.
  for (int i = 0; i < 100; ++i) {
    ASSERT_NE(spread.filter(V(3.0), V(kV), out), Status::kNonFiniteInput);
    ASSERT_NE(at_once.filter(V(3.0), V(kV), out_once), Status::kNonFiniteInput);
    EXPECT_EQ(out(0), out_once(0)) << "within a contact the horizon changes nothing";
  }
  for (int i = 0; i < 50; ++i) ASSERT_EQ(spread.filter(V(0.0), V(-0.1), out), Status::kOk);
  for (int i = 0; i < 50; ++i) ASSERT_EQ(at_once.filter(V(0.0), V(-0.1), out_once), Status::kOk);
  const double debt = spread.energy();
  ASSERT_LT(debt, 0.0);
  EXPECT_EQ(spread.heldDebt(), debt);
  EXPECT_EQ(at_once.energy(), debt);
  // The next contact's loading: 1 N against the hand pressing in (5e-5 J absorbed per cycle).
  ASSERT_EQ(spread.filter(V(-1.0), V(kV), out), Status::kOk);
  ASSERT_NE(at_once.filter(V(-1.0), V(kV), out_once), Status::kNonFiniteInput);
  // The held debt is paid by the damper over T; the new contact's absorbed energy is its own reserve.
  EXPECT_NEAR(spread.damping(), -debt / (kV * kV * 0.2), 1e-9);
  EXPECT_NEAR(spread.heldDebt(), debt * (1.0 - kDt / 0.2), 1e-15);
  EXPECT_NEAR(spread.energy(), 1.0 * kV * kDt + debt * (1.0 - kDt / 0.2), 1e-15);
  EXPECT_EQ(at_once.damping(), at_once_options.max_damping);  // at once: the capped damper, a step
  EXPECT_LT(out_once(0), -3.0);                                // −1 − 50·0.05 = −3.5 N
  EXPECT_GT(out(0), -1.3);                                     // −1 − 5·0.05: 0.25 N of damping
  double before = spread.energy();
  for (int i = 1; i < 1000; ++i) {  // 1 s = 5 T of loading: the held debt decays to e⁻⁵ of itself
    ASSERT_EQ(spread.filter(V(-1.0), V(kV), out), Status::kOk);
    EXPECT_GT(spread.energy(), before);
    before = spread.energy();
  }
  EXPECT_NEAR(spread.heldDebt(), debt * std::pow(1.0 - kDt / 0.2, 1000), 1e-12);
  EXPECT_GT(spread.energy(), 0.0);
  FULCRUM_EXPECT_NO_ALLOCATION({  // holding and paying back allocate nothing
    (void)spread.filter(V(3.0), V(kV), out);
    (void)spread.filter(V(0.0), V(-kV), out);
    (void)spread.filter(V(-1.0), V(kV), out);
  });
  for (double t : {-1e-3, std::nan(""), std::numeric_limits<double>::infinity()}) {
    PassivityOptions bad;
    bad.payback_time = t;
    EXPECT_NE(test::invalidInputMessage([&] { PassivityController<1>{bad}; }).find("payback_time"), std::string::npos) << t;
  }
}

TEST(Passivity, BadInputAndNoAllocation) {
  PassivityController<3> pc;
  Eigen::Vector3d out = Eigen::Vector3d::Constant(7.0);
  EXPECT_EQ(pc.filter(Eigen::Vector3d(std::nan(""), 0, 0), Eigen::Vector3d::Zero(), out), Status::kNonFiniteInput);
  EXPECT_EQ(out, Eigen::Vector3d::Constant(7.0));
  EXPECT_EQ(pc.energy(), 0.0);
  FULCRUM_EXPECT_NO_ALLOCATION((void)pc.filter(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0.1, 0, 0), out));
  // Active step: the force pushes along the motion; the damper removes exactly the excess.
  EXPECT_EQ(pc.energy(), 0.0);
  EXPECT_NEAR(out.x(), 1.0 - pc.damping() * 0.1, 1e-15);
  PassivityOptions bad;
  bad.max_damping = 0.0;
  EXPECT_NE(test::invalidInputMessage([&] { PassivityController<1>{bad}; }).find("max_damping"), std::string::npos);
}

}  // namespace
}  // namespace fulcrum::haptics
