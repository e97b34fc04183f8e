// The two-stage incision force predictor: the stage sequence of a push through the surface, the
// indentation force equal to the fem body's contact force for the same K*, rupture at the threshold,
// eq. (23) while cutting, a continuous force behind the front, withdrawal; bad input refused with the
// state unchanged; no allocation; usable as the compensator's model.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include "allocation_guard.hpp"
#include "fulcrum/fem/incision_simulation.hpp"
#include "fulcrum/fem/mesh.hpp"
#include "fulcrum/fem/xfem_body.hpp"
#include "fulcrum/haptics.hpp"
#include "test_support.hpp"

namespace fulcrum::haptics {
namespace {

using core::Status;

static_assert(ForceModel<IncisionForcePredictor>);

IncisionPredictorParams params() {
  IncisionPredictorParams p;
  p.contact_stiffness << 600, 20, -40, 20, 650, 30, -40, 30, 1000;  // symmetric positive definite [N/m]
  p.contact_damping = 2.0;
  p.rupture_force = 2.5;
  p.cutting = {150.0, 4000.0, 0.3};
  return p;
}

// A block of tissue clamped at the bottom, and the node nearest the top point `at`.
struct ClampedBlock {
  fem::TetMesh mesh;
  std::vector<int> fixed;
  int contact = 0;
  ClampedBlock(int nx, int ny, int nz, const Eigen::Vector3d& size, const Eigen::Vector3d& at)
      : mesh(fem::makeBox(nx, ny, nz, size, fem::TetPattern::kSix)) {
    double best = 1e9;
    for (int i = 0; i < mesh.nodeCount(); ++i) {
      const Eigen::Vector3d& x = mesh.nodes[static_cast<std::size_t>(i)];
      if (x.z() < 1e-9) fixed.push_back(i);
      if ((x - at).norm() < best) best = (x - at).norm(), contact = i;
    }
  }
};

BladeState blade(double z, double vz) {
  BladeState b;
  b.position = Eigen::Vector3d(0.001, -0.002, z);
  b.velocity = Eigen::Vector3d(0.0, 0.0, vz);
  return b;
}

// Pushes straight in at 5 mm/s (1 kHz), then back out, recording stages and forces.
TEST(IncisionPredictorTest, StagesOfAPushThroughTheSurface) {
  IncisionForcePredictor p(params());
  const double v = 5e-3, dt = 1e-3;
  std::vector<IncisionStage> stages;
  Eigen::Vector3d f;
  double z = 2e-3, rupture_z = 0.0, last_normal = 0.0;
  for (int k = 0; k < 3000; ++k) {  // 15 mm down
    ASSERT_EQ(p.predict(blade(z, -v), f), Status::kOk);
    if (stages.empty() || stages.back() != p.stage()) stages.push_back(p.stage());
    if (p.stage() == IncisionStage::kIndentation) {
      // −(K*·u + c·(v·n)n), u from the point where the blade crossed the surface.
      const Eigen::Vector3d u = blade(z, -v).position - p.contactPoint();
      const Eigen::Vector3d expected =
          -(params().contact_stiffness * u + params().contact_damping * (-v) * Eigen::Vector3d::UnitZ());
      EXPECT_LT((f - expected).norm(), 1e-12);
      EXPECT_LT(f.z(), params().rupture_force);
      last_normal = f.z();
    }
    if (p.stage() == IncisionStage::kRupture) rupture_z = z;
    if (p.stage() == IncisionStage::kCutting) {
      // Eq. (23) along the cut direction (−n: straight in), r from the rupture point.
      const double r = rupture_z - z;
      double f23 = 0.0;
      ASSERT_EQ(IncisionForceModel<double>(params().cutting).force(r, v, f23), Status::kOk);
      EXPECT_NEAR(f.z(), f23, 1e-12);
      EXPECT_NEAR(f.x(), 0.0, 1e-15);
    }
    z -= v * dt;
  }
  // The rupture came when the normal force reached the threshold (within one cycle's increase).
  EXPECT_GT(last_normal, params().rupture_force - 1000.0 * v * dt - 1e-9);
  EXPECT_GT(p.cutLength(), 0.0);
  // Back out at 10 mm/s: still at the front while the material relaxes, then withdrawal, then out.
  Eigen::Vector3d previous = f;
  double max_jump = 0.0;
  for (int k = 0; k < 1700; ++k) {
    ASSERT_EQ(p.predict(blade(z, 10e-3), f), Status::kOk);
    if (stages.back() != p.stage()) stages.push_back(p.stage());
    if (k > 0 && p.stage() != IncisionStage::kApproach) max_jump = std::max(max_jump, (f - previous).norm());
    previous = f;
    z += 10e-3 * dt;
  }
  const std::vector<IncisionStage> expected{IncisionStage::kApproach,   IncisionStage::kIndentation,
                                            IncisionStage::kRupture,    IncisionStage::kCutting,
                                            IncisionStage::kWithdrawal, IncisionStage::kApproach};
  EXPECT_EQ(stages, expected);
  // Reversing at the front changes the friction term's sign (2τ·v·r ≈ 0.9 N here) but the elastic part
  // relaxes continuously: after that, no step above 10 µm of motion through the front's stiffness.
  EXPECT_LT(max_jump, 2.0 * 4000.0 * 10e-3 * p.cutLength() + 1000.0 * 10e-6 + 1e-9);
  EXPECT_EQ(f, Eigen::Vector3d::Zero());
  EXPECT_STREQ(stageName(IncisionStage::kWithdrawal), "withdrawal");
}

// The indentation force is the fem body's: the same K* gives the same reaction (with opposite sign:
// the body reports the force the tool applies to it).
TEST(IncisionPredictorTest, IndentationMatchesTheFemContactForce) {
  const ClampedBlock block(6, 6, 4, Eigen::Vector3d(0.03, 0.03, 0.02), Eigen::Vector3d(0.015, 0.015, 0.02));
  fem::BodyOptions o;
  o.material = fem::Material{2.0e4, 0.45, 1.0e3};
  o.scheme = fem::TimeScheme::kStatic;
  const fem::XfemBody<> body(block.mesh, block.fixed, {block.contact}, o);
  IncisionPredictorParams p = params();
  p.contact_stiffness = body.contactStiffness();
  p.contact_damping = 0.0;
  p.surface_point = block.mesh.nodes[static_cast<std::size_t>(block.contact)];
  p.rupture_force = 1e3;
  IncisionForcePredictor predictor(p);
  Eigen::Vector3d f;
  ASSERT_EQ(predictor.predict({p.surface_point, Eigen::Vector3d::Zero()}, f),
            Status::kOk);  // touch (depth 0: approach)
  const Eigen::Vector3d u(2e-4, -1e-4, -1e-3);
  BladeState b{p.surface_point + u, Eigen::Vector3d::Zero()};
  ASSERT_EQ(predictor.predict(b, f), Status::kOk);
  ASSERT_EQ(predictor.stage(), IncisionStage::kIndentation);
  // The blade touched at its own lateral position: the sticking point is straight above it.
  const Eigen::Vector3d u_node = b.position - predictor.contactPoint();
  Eigen::VectorXd r(3);
  ASSERT_EQ(body.contactForce(u_node, r), Status::kOk);
  EXPECT_LT((f + r).norm(), 1e-10 * r.norm());
  EXPECT_GT(r.norm(), 0.0);
}

// The pipeline of [Paper] §4.1 in one loop: the predictor detects the rupture; as the blade is drawn
// along the cut direction, each new millimetre of cut goes to the XFEM simulation as a blade segment;
// the simulation's published K* comes back into the predictor.
TEST(IncisionPredictorTest, DrivesTheXfemCutAndTakesItsStiffness) {
  const ClampedBlock block(10, 6, 5, Eigen::Vector3d(0.05, 0.03, 0.025),
                           Eigen::Vector3d(0.015, 0.015, 0.025));
  fem::BodyOptions o;
  o.rayleigh_beta = 0.01;
  fem::IncisionSimulation<> sim(block.mesh, block.fixed, {block.contact}, o);
  ASSERT_EQ(sim.stepOnce(), Status::kOk);
  const Eigen::Matrix3d k0 = sim.snapshot().stiffness;
  IncisionPredictorParams p = params();
  p.surface_point = Eigen::Vector3d(0.0, 0.0, 0.025);
  p.contact_stiffness = 0.5 * (k0 + k0.transpose());
  p.cut_direction = Eigen::Vector3d::UnitX();
  p.rupture_force = 2e-3 * k0(2, 2);  // pierces at 2 mm of indentation
  IncisionForcePredictor predictor(p);
  BladeState b;
  b.position = Eigen::Vector3d(0.02, 0.0151, 0.0255);
  Eigen::Vector3d f;
  // Press down until it pierces.
  for (int k = 0; k < 20000 && predictor.stage() != IncisionStage::kRupture; ++k) {
    b.velocity = Eigen::Vector3d(0, 0, -5e-3);
    b.position.z() -= 5e-6;
    ASSERT_EQ(predictor.predict(b, f), Status::kOk);
  }
  ASSERT_EQ(predictor.stage(), IncisionStage::kRupture);
  // Draw the blade along +x (its edge spans 12 mm below to 15 mm above the tip's depth).
  const auto segment = [&](double r) {
    const Eigen::Vector3d tip =
        predictor.rupturePoint() + r * Eigen::Vector3d::UnitX() - Eigen::Vector3d(0, 0, 0.012);
    sim.addBladeSegment(tip, tip + Eigen::Vector3d(0, 0, 0.027));
  };
  segment(0.0);
  double sent = 0.0;
  int accepted = 0, segments = 0;
  b.velocity = Eigen::Vector3d(5e-3, 0, 0);
  for (int k = 0; k < 4000; ++k) {  // 20 mm at 5 mm/s
    b.position.x() += 5e-6;
    ASSERT_EQ(predictor.predict(b, f), Status::kOk);
    ASSERT_EQ(predictor.stage(), IncisionStage::kCutting);
    if (predictor.cutLength() >= sent + 2e-3) {
      sent = predictor.cutLength();
      segment(sent);
      ++segments;
      ASSERT_EQ(sim.stepOnce(), Status::kOk);
      const Eigen::Matrix3d k = sim.snapshot().stiffness;
      accepted += predictor.setContactStiffness(0.5 * (k + k.transpose())) == Status::kOk;
    }
  }
  EXPECT_GE(segments, 9);  // every 2 mm of 20 mm (the last one may fall a rounding short)
  EXPECT_EQ(accepted, segments);
  EXPECT_GE(sim.topologyUpdates(), 5);
  EXPECT_GT(sim.snapshot().enriched_dofs, 0);
  // The cut changed the contact stiffness, and the predictor uses it.
  EXPECT_GT((predictor.params().contact_stiffness - p.contact_stiffness).norm(),
            1e-6 * p.contact_stiffness.norm());
}

TEST(IncisionPredictorTest, BadInputIsRefusedAndChangesNothing) {
  IncisionForcePredictor p(params());
  Eigen::Vector3d f = Eigen::Vector3d::Constant(7.0);
  ASSERT_EQ(p.predict(blade(-1e-3, 0.0), f), Status::kOk);
  ASSERT_EQ(p.stage(), IncisionStage::kIndentation);
  const Eigen::Vector3d held = f;
  EXPECT_EQ(p.predict(blade(std::nan(""), 0.0), f), Status::kNonFiniteInput);
  EXPECT_EQ(p.predict(blade(-1e-3, INFINITY), f), Status::kNonFiniteInput);
  EXPECT_EQ(f, held);
  EXPECT_EQ(p.stage(), IncisionStage::kIndentation);
  Eigen::Matrix3d asym = params().contact_stiffness;
  asym(0, 1) += 50.0;
  EXPECT_EQ(p.setContactStiffness(asym), Status::kInvalidArgument);
  EXPECT_EQ(p.setContactStiffness(-params().contact_stiffness), Status::kInvalidArgument);
  EXPECT_EQ(p.setContactStiffness(Eigen::Matrix3d::Constant(NAN)), Status::kInvalidArgument);
  EXPECT_EQ(p.params().contact_stiffness, params().contact_stiffness);
  EXPECT_EQ(p.setCuttingParams({-1.0, 0.0, 0.0}), Status::kInvalidArgument);
  EXPECT_EQ(p.params().cutting.stiffness, 150.0);
  EXPECT_EQ(p.setContactStiffness(2.0 * params().contact_stiffness), Status::kOk);

  IncisionPredictorParams bad = params();
  bad.normal = Eigen::Vector3d(0, 0, 2);
  EXPECT_NE(test::invalidInputMessage([&] { IncisionForcePredictor x(bad); }).find("normal"),
            std::string::npos);
  bad = params();
  bad.rupture_force = 0.0;
  EXPECT_NE(test::invalidInputMessage([&] { IncisionForcePredictor x(bad); }).find("rupture_force"),
            std::string::npos);
  bad = params();
  bad.contact_stiffness(2, 2) = -5.0;
  EXPECT_NE(test::invalidInputMessage([&] { IncisionForcePredictor x(bad); }).find("contact_stiffness"),
            std::string::npos);
  bad = params();
  bad.cutting.friction = -1.0;
  EXPECT_NE(test::invalidInputMessage([&] { IncisionForcePredictor x(bad); }).find("friction"),
            std::string::npos);
}

TEST(IncisionPredictorTest, PredictAllocatesNothing) {
  IncisionForcePredictor p(params());
  Eigen::Vector3d f;
  double z = 1e-3;
  FULCRUM_EXPECT_NO_ALLOCATION(for (int k = 0; k < 4000; ++k) {
    (void)p.predict(blade(z, -5e-3), f);
    z -= 5e-6;
  });
  EXPECT_EQ(p.stage(), IncisionStage::kCutting);
}

}  // namespace
}  // namespace fulcrum::haptics
