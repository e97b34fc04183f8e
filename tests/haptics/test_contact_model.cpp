// The adaptive contact models and the one RLS step: RLS with λ = 1 equals batch least squares (Eigen's
// QR as the oracle); the laws against their closed forms; identification of k, c, n and the surface
// from reports of a tissue whose law and surface the prior gets wrong (Kelvin–Voigt, Hunt–Crossley,
// exponential); the surface guard before contact is confirmed; re-location in both directions; the CUSUM re-base on a tear; the contact gate of the
// compensator; the passivity layer's free-space rule; bad input refused with nothing changed; no
// allocation.
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include <Eigen/QR>
#include <gtest/gtest.h>

#include "allocation_guard.hpp"
#include "fulcrum/haptics/change_detector.hpp"
#include "fulcrum/haptics/compensator.hpp"
#include "fulcrum/haptics/contact_model.hpp"
#include "fulcrum/haptics/force_predictor.hpp"
#include "fulcrum/haptics/passivity.hpp"
#include "fulcrum/haptics/recursive_least_squares.hpp"
#include "test_support.hpp"

namespace fulcrum::haptics {
namespace {

using core::Status;

TEST(RecursiveLeastSquares, WithoutForgettingItIsBatchLeastSquares) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01;
  constexpr int kN = 3, kM = 200;
  Eigen::MatrixXd Phi(kM, kN);
  Eigen::VectorXd y(kM);
  const Eigen::Vector3d truth(1.5, -2.0, 0.25);
  for (int i = 0; i < kM; ++i) {
    Phi.row(i) << n01(rng), n01(rng), 1.0;
    y(i) = Phi.row(i).dot(truth) + 0.1 * n01(rng);
  }
  // A large prior covariance: the recursive estimate equals batch least squares up to the prior's pull.
  RecursiveLeastSquares<double, 3> rls(Eigen::Vector3d::Zero(), 1e10 * Eigen::Matrix3d::Identity(), 1.0, 1e30);
  for (int i = 0; i < kM; ++i) ASSERT_EQ(rls.update(Phi.row(i).transpose(), y(i)), Status::kOk);
  const Eigen::Vector3d batch = Phi.colPivHouseholderQr().solve(y);
  EXPECT_LT((rls.estimate() - batch).norm(), 1e-7);
  // Bad input changes nothing.
  const Eigen::Vector3d before = rls.estimate();
  EXPECT_EQ(rls.update(Eigen::Vector3d(NAN, 0, 0), 1.0), Status::kNonFiniteInput);
  EXPECT_EQ(rls.correct(Eigen::Vector3d::Ones(), std::numeric_limits<double>::infinity()), Status::kNonFiniteInput);
  EXPECT_EQ(rls.estimate(), before);
}

TEST(ContactLaws, MatchTheirClosedForms) {
  ContactParams kv;  // k = 1000, c = 2, n = 1, s = 0
  double f = -1;
  ASSERT_EQ(contactForce(kv, 3e-3, 0.01, f), Status::kOk);
  EXPECT_DOUBLE_EQ(f, 1000 * 3e-3 + 2 * 0.01);
  ASSERT_EQ(contactForce(kv, -1e-3, 0.5, f), Status::kOk);
  EXPECT_EQ(f, 0.0);                                       // free space
  ASSERT_EQ(contactForce(kv, 1e-4, -1.0, f), Status::kOk);  // damping cannot pull
  EXPECT_EQ(f, 0.0);
  ContactParams hc{ContactLaw::kHuntCrossley, 800.0, 0.5, 1.5, 5e-3, 1e-3};
  ASSERT_EQ(contactForce(hc, 4e-3, 0.02, f), Status::kOk);
  EXPECT_NEAR(f, 800 * 5e-3 * std::pow(3e-3 / 5e-3, 1.5) * (1 + 0.5 * 0.02), 1e-12);
  // The stiffness is the secant at δ₀ whatever n.
  ASSERT_EQ(contactForce(hc, 1e-3 + 5e-3, 0.0, f), Status::kOk);
  EXPECT_NEAR(f / 5e-3, 800.0, 1e-9);
  // Parameter structs are checked on every call; the output is untouched.
  f = 42;
  for (double ContactParams::*field : {&ContactParams::stiffness, &ContactParams::damping, &ContactParams::exponent,
                                       &ContactParams::reference_depth, &ContactParams::surface}) {
    for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
      ContactParams p = hc;
      p.*field = bad;
      EXPECT_EQ(contactForce(p, 1e-3, 0.0, f), Status::kNonFiniteInput);
    }
  }
  ContactParams p = kv;
  p.stiffness = 0;
  EXPECT_EQ(contactForce(p, 1e-3, 0.0, f), Status::kInvalidArgument);
  p = kv;
  p.exponent = 0.5;
  EXPECT_EQ(contactForce(p, 1e-3, 0.0, f), Status::kInvalidArgument);
  EXPECT_EQ(contactForce(kv, NAN, 0.0, f), Status::kNonFiniteInput);
  EXPECT_EQ(f, 42);
}

// Presses into a tissue with law `truth` (0.5 Hz, 6 mm deep from 2 mm above its surface), reporting
// every millisecond with 0.02 N noise.
template <class Truth>
void press(AdaptiveContactModel& m, Truth truth, double surface, double seconds, std::uint64_t seed = 3) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.02);
  for (double t = 0; t < seconds; t += 1e-3) {
    const double x = surface - 2e-3 + 4e-3 * (1 - std::cos(M_PI * t)), v = 4e-3 * M_PI * std::sin(M_PI * t);
    ContactUpdate what{};
    (void)m.report({x, v}, truth(x - surface, v) + noise(rng), what);
  }
}

TEST(AdaptiveContactModel, IdentifiesStiffnessDampingAndTheSurface) {
  // Truth: Kelvin–Voigt 1000 N/m, 3 N·s/m, surface at +1.2 mm; prior 30 % soft, surface at 0.
  const auto truth = [](double d, double v) { return d > 0 ? std::max(0.0, 1000 * d + 3 * v) : 0.0; };
  ContactParams prior;
  prior.stiffness = 700;
  prior.damping = 1.0;
  AdaptiveContactModel m(prior);
  press(m, truth, 1.2e-3, 6.0);
  EXPECT_NEAR(m.params().stiffness, 1000, 30);
  EXPECT_NEAR(m.params().surface, 1.2e-3, 5e-5);
  EXPECT_NEAR(m.params().damping, 3.0, 1.0);
  EXPECT_GT(m.relocations(), 0);  // the first reports contradicted the prior's surface
  EXPECT_EQ(m.changes(), 0);      // no tear
  // Prediction at 4 mm of penetration, at rest, once the rendered law has caught up (a shallower
  // surface rises in over ~`rise_cycles`, 20).
  AdaptiveContactModel::Force f;
  for (int i = 0; i < 500; ++i) ASSERT_EQ(m.predict({1.2e-3 + 4e-3, 0.0}, f), Status::kOk);
  EXPECT_NEAR(f(0), 4.0, 0.15);
}

TEST(AdaptiveContactModel, LearnsTheExponentOfStiffeningTissue) {
  // Hunt–Crossley truth with n = 1.6; a linear prior with the exponent free to adapt.
  const auto truth = [](double d, double v) {
    return d > 0 ? std::max(0.0, 900 * 5e-3 * std::pow(d / 5e-3, 1.6) * (1 + 0.3 * v)) : 0.0;
  };
  ContactParams prior;
  prior.law = ContactLaw::kHuntCrossley;
  prior.stiffness = 600;
  prior.damping = 0.0;
  ContactAdaptationOptions o;
  o.exponent_sd = 0.3;
  AdaptiveContactModel m(prior, o);
  press(m, truth, -0.8e-3, 8.0);
  EXPECT_NEAR(m.params().exponent, 1.6, 0.1);
  EXPECT_NEAR(m.params().stiffness, 900, 60);
  EXPECT_NEAR(m.params().surface, -0.8e-3, 1e-4);
  // Against an exponential tissue (which no law of the family is) the model tracks the force where the
  // tool is: after the first press, the law rendered just before each report is off the report's true
  // force by at most 10 % RMS over the depths beyond 1 mm.
  const auto expo = [](double d, double v) { return d > 0 ? std::max(0.0, 1.2 * std::expm1(300 * d) + 2 * v) : 0.0; };
  AdaptiveContactModel e(ContactParams{}, o);
  double se = 0.0, sf = 0.0;
  for (double t = 0; t < 8.0; t += 1e-3) {
    const double x = -2e-3 + 4e-3 * (1 - std::cos(M_PI * t)), v = 4e-3 * M_PI * std::sin(M_PI * t);
    AdaptiveContactModel::Force f = AdaptiveContactModel::Force::Zero();
    ASSERT_EQ(e.predict({x, v}, f), Status::kOk);
    if (t > 2.0 && x > 1e-3) {
      se += (f(0) - expo(x, v)) * (f(0) - expo(x, v));
      sf += expo(x, v) * expo(x, v);
    }
    ContactUpdate what{};
    ASSERT_NE(e.report({x, v}, expo(x, v), what), Status::kNonFiniteInput);
  }
  std::printf("exponential tissue: %.1f %% RMS\n", 100 * std::sqrt(se / sf));
  EXPECT_LE(std::sqrt(se / sf), 0.1);
}

// Options for a prior whose surface is taken as it is (no guard; `confirm_contact` is on by default).
ContactAdaptationOptions trustingThePrior() {
  ContactAdaptationOptions o;
  o.confirm_contact = false;
  return o;
}

TEST(AdaptiveContactModel, UntilContactIsConfirmedTheSurfaceIsGuarded) {
  ContactParams prior;  // surface at 0, ±2 mm
  const ContactAdaptationOptions o;
  ASSERT_TRUE(o.confirm_contact) << "the guard is the default";
  AdaptiveContactModel m(prior, o);
  EXPECT_FALSE(m.confirmed());
  AdaptiveContactModel::Force f;
  ASSERT_EQ(m.predict({1.9e-3, 0.0}, f), Status::kOk);  // within the prior's uncertainty: nothing
  EXPECT_EQ(f(0), 0.0);
  ASSERT_EQ(m.predict({3e-3, 0.0}, f), Status::kOk);  // beyond it: the law from the deepest plausible surface
  EXPECT_NEAR(f(0), 1000 * 1e-3, 1e-9);
  ContactUpdate what{};
  ASSERT_EQ(m.report({0.5e-3, 0.0}, 0.5, what), Status::kOk);  // the tissue is there
  EXPECT_TRUE(m.confirmed());
  EXPECT_EQ(what, ContactUpdate::kRelocated);
  EXPECT_NEAR(m.params().surface, 0.5e-3 - 0.5 / 1000, 1e-9);
}

TEST(AdaptiveContactModel, RelocatesTheSurfaceBothWays) {
  ContactParams prior;  // surface at 0
  AdaptiveContactModel m(prior, trustingThePrior());
  ContactUpdate what{};
  // Free space where the model expects 2 N: the surface is at least that deep.
  ASSERT_EQ(m.report({2e-3, 0.0}, 0.01, what), Status::kOk);
  EXPECT_EQ(what, ContactUpdate::kRelocated);
  EXPECT_NEAR(m.params().surface, 2e-3 - 1e-5, 1e-9);  // where 0.01 N puts it
  AdaptiveContactModel::Force f;
  ASSERT_EQ(m.predict({1.9e-3, 0.0}, f), Status::kOk);
  EXPECT_EQ(f(0), 0.0);  // deeper acts at once: no force there any more
  // Contact shown where the model expects none: the surface moves up to where 1 N puts it.
  ASSERT_EQ(m.report({1.5e-3, 0.0}, 1.0, what), Status::kOk);
  EXPECT_EQ(what, ContactUpdate::kRelocated);
  EXPECT_NEAR(m.params().surface, 1.5e-3 - 1.0 / 1000, 1e-6);
  // Shallower raises the force: the rendered law follows over ~`rise_cycles` (20), not while withdrawing.
  EXPECT_NEAR(m.rendered().surface, 2e-3 - 1e-5, 1e-9);
  ASSERT_EQ(m.predict({2.5e-3, -0.01}, f), Status::kOk);  // withdrawing from contact: held
  EXPECT_NEAR(m.rendered().surface, 2e-3 - 1e-5, 1e-9);
  for (int i = 0; i < 400; ++i) ASSERT_EQ(m.predict({2.5e-3, 0.0}, f), Status::kOk);
  EXPECT_NEAR(m.rendered().surface, m.params().surface, 1e-6);
}

TEST(AdaptiveContactModel, ATearIsRebasedInAFewReports) {
  // Presses into Kelvin–Voigt tissue (1000 N/m, 2 N·s/m); in the second press, once the force
  // reaches 2 N, the tissue tears to half its stiffness.
  ContactParams prior;
  prior.stiffness = 800;
  AdaptiveContactModel m(prior, trustingThePrior());
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.02);
  double k = 1000, torn_at = -1;
  long reports_after = -1;
  for (double t = 0; t < 4.0; t += 1e-3) {
    const double x = -2e-3 + 4e-3 * (1 - std::cos(M_PI * t)), v = 4e-3 * M_PI * std::sin(M_PI * t);
    const double f = x > 0 ? std::max(0.0, k * x + 2 * v) : 0.0;
    if (torn_at < 0 && t > 2.0 && f >= 2.0) {
      k = 500;
      torn_at = t;
      continue;
    }
    ContactUpdate what{};
    const Status s = m.report({x, v}, f + noise(rng), what);
    if (torn_at >= 0 && reports_after >= 0) ++reports_after;
    if (torn_at >= 0 && reports_after < 0) reports_after = 0;
    if (s == Status::kThresholdReached && torn_at >= 0) {
      EXPECT_EQ(what, ContactUpdate::kRebased);
      break;
    }
    ASSERT_NE(s, Status::kThresholdReached) << "a change detected before the tear, at " << t << " s";
  }
  ASSERT_GE(torn_at, 0.0);
  EXPECT_GE(reports_after, 0) << "the tear was not detected";
  EXPECT_LE(reports_after, 10);
  EXPECT_NEAR(m.params().stiffness, 500, 75);  // re-based on the report, lowered at once
  EXPECT_NEAR(m.rendered().stiffness, m.params().stiffness, 1e-9);
}

TEST(AdaptiveContactModel, RefusesBadInputAndChangesNothing) {
  AdaptiveContactModel m(ContactParams{});
  ContactUpdate what = ContactUpdate::kAdapted;
  const ContactParams before = m.params();
  EXPECT_EQ(m.report({NAN, 0.0}, 1.0, what), Status::kNonFiniteInput);
  EXPECT_EQ(m.report({1e-3, 0.0}, std::numeric_limits<double>::infinity(), what), Status::kNonFiniteInput);
  EXPECT_EQ(m.params().stiffness, before.stiffness);
  EXPECT_EQ(m.params().surface, before.surface);
  AdaptiveContactModel::Force f = AdaptiveContactModel::Force::Constant(7.0);
  EXPECT_EQ(m.predict({0.0, NAN}, f), Status::kNonFiniteInput);
  EXPECT_EQ(f(0), 7.0);
  ContactParams bad;
  bad.damping = NAN;
  EXPECT_NE(test::invalidInputMessage([&] { AdaptiveContactModel x(bad); }).find("ContactParams"), std::string::npos);
  ContactAdaptationOptions o;
  o.forgetting = 1.5;
  EXPECT_NE(test::invalidInputMessage([&] { AdaptiveContactModel x(ContactParams{}, o); }).find("forgetting"),
            std::string::npos);
  o = {};
  o.force_noise = std::numeric_limits<double>::infinity();
  EXPECT_NE(test::invalidInputMessage([&] { AdaptiveContactModel x(ContactParams{}, o); }).find("force_noise"),
            std::string::npos);
  o = {};
  o.change_threshold = NAN;
  EXPECT_NE(test::invalidInputMessage([&] { AdaptiveContactModel x(ContactParams{}, o); }).find("change_threshold"),
            std::string::npos);
}

TEST(AdaptiveContactModel, NoAllocationInTheLoop) {
  AdaptiveContactModel m(ContactParams{});
  ContactUpdate what{};
  AdaptiveContactModel::Force f;
  FULCRUM_EXPECT_NO_ALLOCATION((void)m.report({3e-3, 0.01}, 3.1, what));
  FULCRUM_EXPECT_NO_ALLOCATION((void)m.predict({3e-3, 0.01}, f));
}

// The compensator's correction knows contact: none where the model predicts free space, never
// larger than the model's own force.
TEST(DelayCompensatorGate, NoCorrectionInFreeSpaceAndNeverAReversal) {
  CompensatorOptions o;
  o.time_constant = 1e-9;  // follow the target at once
  o.max_step = 10.0;
  DelayCompensator<AdaptiveContactModel> comp(AdaptiveContactModel(ContactParams{}, trustingThePrior()), o);
  using F = AdaptiveContactModel::Force;
  F shown;
  ASSERT_EQ(comp.command(1, {3e-3, 0.0}, shown), Status::kOk);  // model: 3 N
  ASSERT_EQ(comp.measurement(1, F(1.0)), Status::kOk);          // measured 1 N: correction −2 N
  ASSERT_EQ(comp.command(2, {3e-3, 0.0}, shown), Status::kOk);
  EXPECT_NEAR(shown(0), 1.0, 1e-9);
  ASSERT_EQ(comp.command(3, {-1e-3, 0.0}, shown), Status::kOk);  // free space: nothing, whatever the correction
  EXPECT_EQ(shown(0), 0.0);
  ASSERT_EQ(comp.command(4, {1e-3, 0.0}, shown), Status::kOk);  // 1 N of model, −2 N of correction: 0, not −1
  EXPECT_NEAR(shown(0), 0.0, 1e-12);
  comp.resetCorrection();
  EXPECT_EQ(comp.correction()(0), 0.0);
  EXPECT_EQ(comp.measurement(4, F(0.0)), Status::kStale);  // commands before the reset no longer match
}

TEST(PassivityFreeSpace, HoldsTheDebtInsteadOfDraggingTheHand) {
  PassivityController<1> pc;
  using V = PassivityController<1>::Vector;
  V out;
  // An active contact: the force pushes the hand out while it moves out (energy to the hand).
  for (int i = 0; i < 100; ++i) ASSERT_NE(pc.filter(V(10.0), V(0.05), out), Status::kNonFiniteInput);
  const double debt = pc.energy();
  EXPECT_LT(debt, 0.0);  // a debt the capped damper could not pay
  for (int i = 0; i < 100; ++i) {
    ASSERT_EQ(pc.filter(V(0.0), V(-0.1), out), Status::kOk);  // free space: no force, the debt held
    EXPECT_EQ(out(0), 0.0);
  }
  EXPECT_EQ(pc.energy(), debt);
  // The next contact's loading pays it: the hand pressing in (force against its motion) feels damping.
  ASSERT_NE(pc.filter(V(-1.0), V(0.05), out), Status::kNonFiniteInput);
  EXPECT_LT(out(0), -1.0);
  EXPECT_GT(pc.energy(), debt);
  PassivityOptions drag;
  drag.hold_in_free_space = false;
  PassivityController<1> old(drag);
  for (int i = 0; i < 100; ++i) ASSERT_NE(old.filter(V(10.0), V(0.05), out), Status::kNonFiniteInput);
  ASSERT_NE(old.filter(V(0.0), V(-0.1), out), Status::kNonFiniteInput);
  EXPECT_GT(out(0), 0.0);  // without the rule the damper acts on the hand in free space
}

}  // namespace
}  // namespace fulcrum::haptics

namespace fulcrum::haptics {
namespace {

TEST(CusumDetector, FiresOnAStepNotOnNoise) {
  CusumDetector c;  // κ = 1, h = 10
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n01;
  for (int i = 0; i < 100000; ++i) ASSERT_EQ(c.update(n01(rng)), CusumDetector::Change::kNone) << i;
  int samples = 0;
  CusumDetector::Change change = CusumDetector::Change::kNone;
  while (change == CusumDetector::Change::kNone && samples < 20) {
    change = c.update(-5.0 + n01(rng));
    ++samples;
  }
  EXPECT_EQ(change, CusumDetector::Change::kDown);
  EXPECT_LE(samples, 5);
  EXPECT_EQ(c.low(), 0.0);  // it restarted
  EXPECT_EQ(c.update(std::numeric_limits<double>::quiet_NaN()), CusumDetector::Change::kNone);
  EXPECT_EQ(c.high(), 0.0);
}

TEST(IncisionRebase, OnlyWhileIndentingAndTheResidualIsThere) {
  IncisionPredictorParams p;  // surface at z = 0, normal +z, K* 1000 N/m, rupture 3 N
  IncisionForcePredictor model(p);
  BladeState b;
  b.position = Eigen::Vector3d(0, 0, 0.001);  // above the surface
  EXPECT_EQ(model.rebaseRupture(b), Status::kInvalidArgument);
  Eigen::Vector3d f;
  ASSERT_EQ(model.predict(b, f), Status::kOk);
  b.position.z() = -0.001;  // 1 mm in: 1 N, not pierced
  ASSERT_EQ(model.predict(b, f), Status::kOk);
  ASSERT_EQ(model.stage(), IncisionStage::kIndentation);
  BladeState bad = b;
  bad.velocity.x() = NAN;
  EXPECT_EQ(model.rebaseRupture(bad), Status::kNonFiniteInput);
  EXPECT_EQ(model.stage(), IncisionStage::kIndentation);
  ASSERT_EQ(model.rebaseRupture(b), Status::kOk);
  EXPECT_EQ(model.stage(), IncisionStage::kRupture);
  EXPECT_EQ(model.rupturePoint(), b.position);
  EXPECT_EQ(model.rebaseRupture(b), Status::kInvalidArgument);  // pierced already
  // The compensator shows the residual a detector watches: measured − the stored prediction.
  DelayCompensator<IncisionForcePredictor> comp(IncisionForcePredictor(p), CompensatorOptions{});
  Eigen::Vector3d shown;
  ASSERT_EQ(comp.command(1, b, shown), Status::kOk);
  ASSERT_EQ(comp.measurement(1, Eigen::Vector3d(0, 0, 0.2)), Status::kOk);
  EXPECT_TRUE(comp.lastMatchedPrediction().isApprox(shown));
  EXPECT_TRUE(comp.lastResidual().isApprox(Eigen::Vector3d(0, 0, 0.2) - shown));
}

}  // namespace
}  // namespace fulcrum::haptics
