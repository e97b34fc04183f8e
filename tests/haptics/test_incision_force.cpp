// The incision force model (eq. 23) and its identification: batch least squares recovers the
// parameters from noisy synthetic experiments, with honest standard errors; RLS with forgetting
// tracks a step change of the tissue stiffness; bad input is refused; the loop calls allocate nothing.
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "allocation_guard.hpp"
#include "fulcrum/haptics.hpp"
#include "test_support.hpp"

namespace fulcrum::haptics {
namespace {

using core::Status;

// A silicone-skin-like incision drawn at a varying speed (6 ± 4 mm/s at `hz`) from r0 = 0.01 m, sampled
// at 1 kHz; force with Gaussian noise of `noise`·RMS(f). `stiffness_after` switches ε at `t_switch`.
struct Experiment {
  std::vector<IncisionSample<double>> samples;
  double r0 = 0.01;
};

const IncisionForceParams<double> kTrue{150.0, 4000.0, 0.5};  // ε [N/m], τ [N·s/m²], m g [N]

Experiment experiment(double seconds, double noise, unsigned seed, double hz = 0.5, double t_switch = 1e9, double stiffness_after = 0.0) {
  Experiment e;
  std::vector<double> clean;
  double r = e.r0;
  const double dt = 1e-3;
  for (double t = 0.0; t < seconds; t += dt) {
    const double r_dot = 0.006 + 0.004 * std::sin(2.0 * std::numbers::pi * hz * t);
    IncisionForceParams<double> p = kTrue;
    if (t >= t_switch) p.stiffness = stiffness_after;
    double f = 0.0;
    EXPECT_EQ(IncisionForceModel<double>(p, e.r0).force(r, r_dot, f), Status::kOk);
    e.samples.push_back({r, r_dot, f});
    clean.push_back(f);
    r += r_dot * dt;
  }
  double ms = 0.0;
  for (double f : clean) ms += f * f;
  const double sigma = noise * std::sqrt(ms / static_cast<double>(clean.size()));
  std::mt19937_64 rng(test::kSeed + seed);
  std::normal_distribution<double> n(0.0, sigma);
  for (auto& s : e.samples) s.f += n(rng);
  return e;
}

TEST(IncisionForce, ModelIsEquation23) {
  const IncisionForceModel<double> model(kTrue, 0.01);
  double f = 0.0;
  ASSERT_EQ(model.force(0.03, 0.004, f), Status::kOk);
  EXPECT_NEAR(f, 150.0 * 0.02 + 4000.0 * 0.004 * 0.02 + 0.5, 1e-12);
  // Float works alike.
  const IncisionForceModel<float> single({150.0F, 4000.0F, 0.5F}, 0.01F);
  float g = 0.0F;
  ASSERT_EQ(single.force(0.03F, 0.004F, g), Status::kOk);
  EXPECT_NEAR(g, f, 1e-5);
  // Bad input: a status, the output untouched; bad parameters: InvalidInput naming the parameter.
  f = 7.0;
  EXPECT_EQ(model.force(std::nan(""), 0.0, f), Status::kNonFiniteInput);
  EXPECT_EQ(model.force(0.0, INFINITY, f), Status::kNonFiniteInput);
  EXPECT_EQ(f, 7.0);
  EXPECT_NE(test::invalidInputMessage([] { IncisionForceModel<double>({-1.0, 0.0, 0.0}); }).find("stiffness"), std::string::npos);
  EXPECT_NE(test::invalidInputMessage([] { IncisionForceModel<double>({1.0, NAN, 0.0}); }).find("friction"), std::string::npos);
}

TEST(IncisionForce, BatchIdentificationRecoversTheParametersFromNoisyData) {
  for (unsigned seed = 0; seed < 5; ++seed) {
    const Experiment e = experiment(6.0, 0.05, seed);
    const IncisionFit<double> fit = identifyIncisionForce(e.samples, e.r0);
    const auto err = [](double est, double truth) { return std::abs(est / truth - 1.0); };
    EXPECT_LE(err(fit.params.stiffness, kTrue.stiffness), 0.02) << "seed " << seed;
    EXPECT_LE(err(fit.params.friction, kTrue.friction), 0.02) << "seed " << seed;
    EXPECT_LE(err(fit.params.weight, kTrue.weight), 0.02) << "seed " << seed;
    // The reported standard errors are honest: the true error within 4 of them.
    EXPECT_LE(std::abs(fit.params.stiffness - kTrue.stiffness), 4.0 * fit.standard_error.stiffness) << "seed " << seed;
    EXPECT_LE(std::abs(fit.params.friction - kTrue.friction), 4.0 * fit.standard_error.friction) << "seed " << seed;
    EXPECT_LE(std::abs(fit.params.weight - kTrue.weight), 4.0 * fit.standard_error.weight) << "seed " << seed;
    EXPECT_GT(fit.standard_error.stiffness, 0.0);
    if (seed == 0) {
      ::testing::Test::RecordProperty("relative_errors", std::to_string(err(fit.params.stiffness, kTrue.stiffness)) + " " +
                                                             std::to_string(err(fit.params.friction, kTrue.friction)) + " " +
                                                             std::to_string(err(fit.params.weight, kTrue.weight)));
    }
  }
  // Noise-free data: exact to rounding.
  const Experiment clean = experiment(2.0, 0.0, 0);
  const IncisionFit<double> exact = identifyIncisionForce(clean.samples, clean.r0);
  EXPECT_NEAR(exact.params.stiffness, kTrue.stiffness, 1e-8 * kTrue.stiffness);
  EXPECT_NEAR(exact.params.friction, kTrue.friction, 1e-8 * kTrue.friction);
  EXPECT_NEAR(exact.params.weight, kTrue.weight, 1e-8);
  EXPECT_LE(exact.rms_residual, 1e-10);
}

TEST(IncisionForce, BatchIdentificationRefusesDataThatCannotSeparateTheParameters) {
  // Constant speed: ṙ·(r − r0) is a multiple of r − r0.
  std::vector<IncisionSample<double>> constant;
  for (int k = 0; k < 100; ++k) constant.push_back({0.01 + 5e-6 * k, 0.005, 1.0 + 0.01 * k});
  const std::string rank = test::invalidInputMessage([&] { (void)identifyIncisionForce(constant, 0.01); });
  EXPECT_NE(rank.find("rank"), std::string::npos) << rank;
  EXPECT_NE(test::invalidInputMessage([] { (void)identifyIncisionForce<double>({{0, 0, 0}, {1, 1, 1}}, 0.0); }).find("at least 4"),
            std::string::npos);
  Experiment e = experiment(0.1, 0.0, 0);
  e.samples[17].f = std::nan("");
  EXPECT_NE(test::invalidInputMessage([&] { (void)identifyIncisionForce(e.samples, e.r0); }).find("sample 17"), std::string::npos);
}

TEST(IncisionForce, RecursiveIdentificationWithoutForgettingIsBatchLeastSquares) {
  const Experiment e = experiment(6.0, 0.05, 3);
  RlsOptions<double> o;
  o.forgetting = 1.0;
  o.initial_covariance = 1e8;
  o.max_covariance_trace = 1e9;
  RecursiveIncisionIdentifier<double> rls({}, e.r0, o);
  for (const auto& s : e.samples) ASSERT_EQ(rls.update(s.r, s.r_dot, s.f), Status::kOk);
  const IncisionFit<double> batch = identifyIncisionForce(e.samples, e.r0);
  EXPECT_NEAR(rls.params().stiffness, batch.params.stiffness, 1e-6 * batch.params.stiffness);
  EXPECT_NEAR(rls.params().friction, batch.params.friction, 1e-6 * batch.params.friction);
  EXPECT_NEAR(rls.params().weight, batch.params.weight, 1e-6);
}

TEST(IncisionForce, RecursiveIdentificationTracksAStiffnessStepWithinOneSecond) {
  // Offline: identify from a first experiment. On-line: ε adapts (τ, m g from the batch fit) while
  // ε steps from 150 to 250 N/m at t = 3 s (the blade reaches stiffer tissue).
  const Experiment offline = experiment(6.0, 0.05, 11);
  const IncisionFit<double> batch = identifyIncisionForce(offline.samples, offline.r0);
  const Experiment e = experiment(4.0, 0.05, 7, 0.5, 3.0, 250.0);
  RlsOptions<double> o;
  o.adapt = {true, false, false};
  IncisionForceParams<double> start = batch.params;
  start.stiffness = 100.0;  // a poor initial ε
  RecursiveIncisionIdentifier<double> rls(start, e.r0, o);
  std::size_t k = 0;
  for (; k < 3000; ++k) ASSERT_EQ(rls.update(e.samples[k].r, e.samples[k].r_dot, e.samples[k].f), Status::kOk);
  EXPECT_NEAR(rls.params().stiffness, 150.0, 0.02 * 150.0) << "converged before the step";
  for (; k < e.samples.size(); ++k) ASSERT_EQ(rls.update(e.samples[k].r, e.samples[k].r_dot, e.samples[k].f), Status::kOk);
  EXPECT_NEAR(rls.params().stiffness, 250.0, 0.02 * 250.0) << "tracked within one second of data";
  EXPECT_EQ(rls.params().friction, batch.params.friction) << "frozen";
  EXPECT_EQ(rls.uncertainty().friction, 0.0);
  // The uncertainty is reported and finite.
  EXPECT_GT(rls.uncertainty().stiffness, 0.0);
  EXPECT_LT(rls.uncertainty().stiffness, 0.02 * 250.0);
  ::testing::Test::RecordProperty("stiffness_after_1s", std::to_string(rls.params().stiffness));
  // Bad input changes nothing; the update allocates nothing.
  const IncisionForceParams<double> before = rls.params();
  EXPECT_EQ(rls.update(0.02, std::nan(""), 1.0), Status::kNonFiniteInput);
  EXPECT_EQ(rls.params().stiffness, before.stiffness);
  FULCRUM_EXPECT_NO_ALLOCATION((void)rls.update(0.03, 0.004, 5.0));
  const IncisionForceModel<double> model(kTrue, 0.01);
  double f = 0.0;
  FULCRUM_EXPECT_NO_ALLOCATION((void)model.force(0.03, 0.004, f));
  // Options are validated.
  RlsOptions<double> bad;
  bad.forgetting = 1.5;
  EXPECT_NE(test::invalidInputMessage([&] { RecursiveIncisionIdentifier<double>({}, 0.0, bad); }).find("forgetting"), std::string::npos);
}

TEST(IncisionForce, RecursiveIdentificationWorksInFloat) {
  const Experiment e = experiment(3.0, 0.0, 0, 2.0);
  RecursiveIncisionIdentifier<float> rls({100.0F, 1000.0F, 0.0F}, static_cast<float>(e.r0));
  for (const auto& s : e.samples) ASSERT_EQ(rls.update(static_cast<float>(s.r), static_cast<float>(s.r_dot), static_cast<float>(s.f)), Status::kOk);
  EXPECT_NEAR(rls.params().stiffness, 150.0F, 0.02F * 150.0F);
  EXPECT_NEAR(rls.params().weight, 0.5F, 0.02F * 0.5F);
}

}  // namespace
}  // namespace fulcrum::haptics
