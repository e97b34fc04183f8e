// The multi-rate simulation: a synchronous iteration equals stepping the body; with the worker
// running, the haptic thread's calls never allocate while blade events arrive from a third thread.
#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

#include <gtest/gtest.h>

#include "allocation_guard.hpp"
#include "fulcrum/fem/incision_simulation.hpp"

namespace fulcrum::fem {
namespace {

struct Block {
  TetMesh mesh = makeBox(10, 6, 5, Eigen::Vector3d(0.05, 0.03, 0.025), TetPattern::kSix);
  std::vector<int> fixed, contact;
  Block() {
    int best = 0;
    double bd = 1e9;
    for (int i = 0; i < mesh.nodeCount(); ++i) {
      const Eigen::Vector3d& x = mesh.nodes[static_cast<std::size_t>(i)];
      if (x.z() < 1e-9) fixed.push_back(i);
      const double d = (x - Eigen::Vector3d(0.015, 0.015, 0.025)).norm();
      if (d < bd) bd = d, best = i;
    }
    contact.push_back(best);
  }
};

TEST(IncisionSimulation, SynchronousIterationEqualsTheBody) {
  const Block b;
  BodyOptions o;
  o.rayleigh_beta = 0.01;
  IncisionSimulation<> sim(b.mesh, b.fixed, b.contact, o);
  XfemBody<> body(b.mesh, b.fixed, b.contact, o);
  Eigen::VectorXd f(3), g(3);
  EXPECT_EQ(sim.contactForce(Eigen::Vector3d::Zero(), f), Status::kNotReady);
  CutSurface cut;
  for (int k = 0; k < 6; ++k) {
    const Eigen::VectorXd u = Eigen::Vector3d(0.0, 0.0, -2e-4 * (k + 1));
    ASSERT_EQ(sim.setContactDisplacement(u), Status::kOk);
    const Eigen::Vector3d tip(0.02 + 0.004 * k, 0.0151, 0.012), heel(0.02 + 0.004 * k, 0.0151, 0.04);
    sim.addBladeSegment(tip, heel);
    cut.addBladeSegment(tip, heel);
    (void)body.cut(cut);
    ASSERT_EQ(sim.stepOnce(), Status::kOk);
    ASSERT_EQ(body.step(u), Status::kOk);
    ASSERT_EQ(sim.contactForce(u, f), Status::kOk);
    EXPECT_LE((f - body.reaction()).norm(), 1e-12 * body.reaction().norm() + 1e-15);
    const Eigen::VectorXd v = u + Eigen::Vector3d(0, 0, -1e-5);
    ASSERT_EQ(sim.contactForce(v, f), Status::kOk);
    ASSERT_EQ(body.contactForce(v, g), Status::kOk);
    EXPECT_LE((f - g).norm(), 1e-12 * g.norm());
  }
  EXPECT_GT(sim.snapshot().enriched_dofs, 0);
  EXPECT_EQ(sim.setContactDisplacement(Eigen::Vector3d(std::nan(""), 0, 0)), Status::kNonFiniteInput);
  EXPECT_EQ(sim.contactForce(Eigen::Vector2d::Zero(), f), Status::kInvalidArgument);
  EXPECT_THROW(sim.addBladeSegment(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()), InvalidInput);
}

TEST(IncisionSimulation, HapticThreadNeverAllocatesWhileTheWorkerCuts) {
  const Block b;
  BodyOptions o;
  o.dt = 1.0 / 60.0;
  IncisionSimulation<> sim(b.mesh, b.fixed, b.contact, o);
  sim.start();
  std::atomic<bool> done{false};
  std::thread blade([&] {
    for (int k = 0; k < 8 && !done; ++k) {
      sim.addBladeSegment(Eigen::Vector3d(0.02 + 0.003 * k, 0.0151, 0.012), Eigen::Vector3d(0.02 + 0.003 * k, 0.0151, 0.04));
      std::this_thread::sleep_for(std::chrono::milliseconds(40));
    }
  });
  Eigen::VectorXd u = Eigen::VectorXd::Zero(3), f = Eigen::VectorXd::Zero(3);
  long ok = 0, calls = 0;
  bool finite = true;
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(600);
  while (std::chrono::steady_clock::now() < end) {
    u(2) = -1e-3 * std::min(1.0, double(calls) / 300.0);
    FULCRUM_EXPECT_NO_ALLOCATION({
      (void)sim.setContactDisplacement(u);
      if (sim.contactForce(u, f) == Status::kOk) ++ok;
    });
    finite = finite && f.allFinite();
    ++calls;
    std::this_thread::sleep_for(std::chrono::microseconds(1000));
  }
  done = true;
  blade.join();
  sim.stop();
  EXPECT_TRUE(finite);
  EXPECT_GT(ok, calls / 2);
  EXPECT_GT(sim.snapshot().step, 10);
  EXPECT_GT(sim.topologyUpdates(), 0);
  EXPECT_GT(sim.body().enrichment().enrichedDofCount(), 0);
  EXPECT_LT(f(2), 0.0) << "pressing down: the reaction on the body points down";
}

}  // namespace
}  // namespace fulcrum::fem
