// kinematics: OPW forward / inverse / nearest, the trocar-constrained arm solve, Jacobians, the DLS
// fallback — with Orocos KDL (FK and ChainIkSolverPos_NR_JL) side by side when it is installed.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench_support.hpp"
#include "fulcrum/kinematics.hpp"

#ifdef FULCRUM_HAVE_KDL
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_nr_jl.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>
#endif

namespace {

using namespace fulcrum::kinematics;  // NOLINT(google-build-using-namespace): benchmark TU only
using fulcrum::Status;

constexpr int kPoses = 1024;

struct Problem {
  std::vector<JointVector<double>> q;        // ground-truth configurations
  std::vector<JointVector<double>> seed;     // near seeds (±0.1 rad)
  std::vector<fulcrum::core::Isometry3<double>> T;  // their flange poses
};

const Problem& problem() {
  static const Problem p = [] {
    Problem pr;
    const auto params = makeRv6sl<double>();
    const auto limits = makeRv6slLimits<double>();
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0, 1), n(-0.1, 0.1);
    for (int i = 0; i < kPoses; ++i) {
      JointVector<double> q;
      for (int j = 0; j < 6; ++j) q(j) = limits.lower(j) + (limits.upper(j) - limits.lower(j)) * u(rng);
      q = q.array().max(limits.lower.array() + 0.1).min(limits.upper.array() - 0.1).matrix();
      JointVector<double> s = q;
      for (int j = 0; j < 6; ++j) s(j) += n(rng);
      fulcrum::core::Isometry3<double> T;
      (void)forward(params, q, T);
      pr.q.push_back(q);
      pr.seed.push_back(s);
      pr.T.push_back(T);
    }
    return pr;
  }();
  return p;
}

void BM_OpwForward(benchmark::State& state) {
  const auto params = makeRv6sl<double>();
  const Problem& pr = problem();
  fulcrum::core::Isometry3<double> T;
  int i = 0;
  auto call = [&] {
    benchmark::DoNotOptimize(forward(params, pr.q[i], T));
    benchmark::DoNotOptimize(T);
    i = (i + 1) % kPoses;
  };
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
  fulcrum::bench::reportLatency(state, call);
}
BENCHMARK(BM_OpwForward);

void BM_OpwInverse8Branches(benchmark::State& state) {
  const auto params = makeRv6sl<double>();
  const Problem& pr = problem();
  OpwSolutions<double> sol;
  int i = 0;
  auto call = [&] {
    benchmark::DoNotOptimize(inverse(params, pr.T[i], pr.seed[i], sol));
    benchmark::DoNotOptimize(sol);
    i = (i + 1) % kPoses;
  };
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
  fulcrum::bench::reportLatency(state, call);
}
BENCHMARK(BM_OpwInverse8Branches);

// The inverse's angle extraction on its own: 24 atan2 of unit vectors, batched (SIMD, branch-free),
// one scalar fastAtan2 at a time, and glibc's atan2.
struct Atan2Inputs {
  double y[kPoses][24];
  double x[kPoses][24];
};
const Atan2Inputs& atan2Inputs() {
  static const Atan2Inputs in = [] {
    Atan2Inputs a{};
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-std::numbers::pi, std::numbers::pi);
    for (int i = 0; i < kPoses; ++i) {
      for (int k = 0; k < 24; ++k) {
        const double t = u(rng);
        a.y[i][k] = std::sin(t);
        a.x[i][k] = std::cos(t);
      }
    }
    return a;
  }();
  return in;
}

void BM_Atan2Batch24(benchmark::State& state) {
  const Atan2Inputs& in = atan2Inputs();
  double out[24];
  int i = 0;
  for (auto _ : state) {
    fulcrum::core::fastAtan2Batch(in.y[i], in.x[i], out);
    benchmark::DoNotOptimize(out);
    i = (i + 1) % kPoses;
  }
}
BENCHMARK(BM_Atan2Batch24);

// The same for pairs known never to be (0, 0), as in the inverse (Atan2Domain::kNeverBothZero).
void BM_Atan2Batch24NeverBothZero(benchmark::State& state) {
  const Atan2Inputs& in = atan2Inputs();
  double out[24];
  int i = 0;
  for (auto _ : state) {
    fulcrum::core::fastAtan2Batch<fulcrum::core::Atan2Domain::kNeverBothZero>(in.y[i], in.x[i], out);
    benchmark::DoNotOptimize(out);
    i = (i + 1) % kPoses;
  }
}
BENCHMARK(BM_Atan2Batch24NeverBothZero);

void BM_Atan2Scalar24(benchmark::State& state) {
  const Atan2Inputs& in = atan2Inputs();
  double out[24];
  int i = 0;
  for (auto _ : state) {
    for (int k = 0; k < 24; ++k) out[k] = fulcrum::core::fastAtan2(in.y[i][k], in.x[i][k]);
    benchmark::DoNotOptimize(out);
    i = (i + 1) % kPoses;
  }
}
BENCHMARK(BM_Atan2Scalar24);

void BM_Atan2Libm24(benchmark::State& state) {
  const Atan2Inputs& in = atan2Inputs();
  double out[24];
  int i = 0;
  for (auto _ : state) {
    for (int k = 0; k < 24; ++k) out[k] = std::atan2(in.y[i][k], in.x[i][k]);
    benchmark::DoNotOptimize(out);
    i = (i + 1) % kPoses;
  }
}
BENCHMARK(BM_Atan2Libm24);

void BM_OpwInverseNearestInLimits(benchmark::State& state) {
  const auto params = makeRv6sl<double>();
  const auto limits = makeRv6slLimits<double>();
  const Problem& pr = problem();
  OpwSolutions<double> sol;
  JointVector<double> q;
  int i = 0;
  auto call = [&] {
    (void)inverse(params, pr.T[i], pr.seed[i], sol);
    benchmark::DoNotOptimize(nearest(sol, limits, pr.seed[i], q));
    benchmark::DoNotOptimize(q);
    i = (i + 1) % kPoses;
  };
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
  fulcrum::bench::reportLatency(state, call);
}
BENCHMARK(BM_OpwInverseNearestInLimits);

void BM_OpwJacobian(benchmark::State& state) {
  const auto params = makeRv6sl<double>();
  const Problem& pr = problem();
  Eigen::Matrix<double, 6, 6> J;
  int i = 0;
  auto call = [&] {
    benchmark::DoNotOptimize(jacobian(params, pr.q[i], J));
    benchmark::DoNotOptimize(J);
    i = (i + 1) % kPoses;
  };
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
  fulcrum::bench::reportLatency(state, call);
}
BENCHMARK(BM_OpwJacobian);

// Tip pose → arm joints through the trocar (RCM construction, OPW inverse, nearest in limits).
void BM_ArmSolveThroughTrocar(benchmark::State& state) {
  const SystemConfig config = SystemConfig::paperDefault();
  const Arm<double> arm = config.makeArm(0);
  // A 1 kHz spiral of tip poses around the nominal one, solved from the previous cycle.
  std::vector<fulcrum::core::Isometry3<double>> targets;
  ArmJoints<double> seed = config.arms[0].home;
  const Eigen::Vector3d dir0 = config.arms[0].port_axis;
  const Eigen::Vector3d ex = dir0.unitOrthogonal(), ey = dir0.cross(ex);
  for (int k = 0; k < kPoses; ++k) {
    const double a = 2 * std::numbers::pi * k / kPoses;
    const Eigen::Vector3d z = (dir0 + 0.1 * (std::cos(a) * ex + std::sin(a) * ey)).normalized();
    fulcrum::core::Isometry3<double> T_mount = fulcrum::core::Isometry3<double>::Identity();
    T_mount.linear() << z.unitOrthogonal(), z.cross(z.unitOrthogonal()), z;
    T_mount.translation() = arm.trocar().p_world_fulcrum - (arm.instrument().shaft_length - 0.08) * z;
    InstrumentFrames<double> f;
    (void)forward(arm.instrument(), InstrumentJoints<double>(0.0, 0.2 * std::sin(a), 0.2 * std::cos(a), 0.3), f);
    targets.push_back(T_mount * f.T_mount_tip);
  }
  ArmJoints<double> q;
  if (arm.solve(targets[0], 0.3, seed, q) != Status::kOk) state.SkipWithError("nominal pose not reachable");
  int i = 0;
  auto call = [&] {
    ArmJoints<double> next;
    benchmark::DoNotOptimize(arm.solve(targets[i], 0.3, q, next));
    q = next;
    i = (i + 1) % kPoses;
  };
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
  fulcrum::bench::reportLatency(state, call);
}
BENCHMARK(BM_ArmSolveThroughTrocar);

void BM_ArmTipJacobian(benchmark::State& state) {
  const Arm<double> arm = SystemConfig::paperDefault().makeArm(0);
  ArmJoints<double> q;
  q.robot << 0.1, 0.6, 1.2, 0.1, 0.9, 0.2;
  q.instrument << 0.1, 0.2, 0.3, 0.4;
  Arm<double>::Jacobian J;
  auto call = [&] {
    benchmark::DoNotOptimize(arm.jacobian(q, J));
    benchmark::DoNotOptimize(J);
  };
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
  fulcrum::bench::reportLatency(state, call);
}
BENCHMARK(BM_ArmTipJacobian);

void BM_DlsFallbackNearSeed(benchmark::State& state) {
  const DhChain<double, 6> chain = makeRv6slDh<double>();
  const auto limits = makeRv6slLimits<double>();
  const Problem& pr = problem();
  DlsOptions<double> opt;
  opt.position_tolerance = 1e-6;
  opt.rotation_tolerance = 1e-6;
  JointVector<double> q;
  int i = 0;
  std::size_t calls = 0, ok = 0;
  auto call = [&] {
    ok += inverseDls(chain, limits, pr.T[i], pr.seed[i], q, opt) == Status::kOk ? 1 : 0;
    ++calls;
    benchmark::DoNotOptimize(q);
    i = (i + 1) % kPoses;
  };
  for (auto _ : state) call();
  state.counters["success"] = double(ok) / double(calls);
  fulcrum::bench::reportAllocations(state, call);
  fulcrum::bench::reportLatency(state, call, 5000);
}
BENCHMARK(BM_DlsFallbackNearSeed);

#ifdef FULCRUM_HAVE_KDL
KDL::Chain kdlChain() {
  KDL::Chain chain;
  for (const DhJoint<double>& j : makeRv6slDh<double>().joints) {
    chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ), KDL::Frame::DH(j.a, j.alpha, j.d, j.theta_offset)));
  }
  return chain;
}

KDL::Frame toKdl(const fulcrum::core::Isometry3<double>& T) {
  KDL::Frame f;
  for (int r = 0; r < 3; ++r) {
    f.p(r) = T.translation()(r);
    for (int c = 0; c < 3; ++c) f.M(r, c) = T.linear()(r, c);
  }
  return f;
}

void BM_KdlForward(benchmark::State& state) {
  const KDL::Chain chain = kdlChain();
  KDL::ChainFkSolverPos_recursive fk(chain);
  const Problem& pr = problem();
  std::vector<KDL::JntArray> qs(kPoses, KDL::JntArray(6));
  for (int i = 0; i < kPoses; ++i) {
    for (int j = 0; j < 6; ++j) qs[i](j) = pr.q[i](j);
  }
  KDL::Frame f;
  int i = 0;
  auto call = [&] {
    benchmark::DoNotOptimize(fk.JntToCart(qs[i], f));
    benchmark::DoNotOptimize(f);
    i = (i + 1) % kPoses;
  };
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
  fulcrum::bench::reportLatency(state, call);
}
BENCHMARK(BM_KdlForward);

// KDL's numeric IK with joint limits from the same near seeds, at its default 1e-6 tolerance.
void BM_KdlIkNrJlNearSeed(benchmark::State& state) {
  const KDL::Chain chain = kdlChain();
  const auto limits = makeRv6slLimits<double>();
  KDL::JntArray qmin(6), qmax(6);
  for (int j = 0; j < 6; ++j) {
    qmin(j) = limits.lower(j);
    qmax(j) = limits.upper(j);
  }
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainIkSolverVel_pinv ikv(chain);
  KDL::ChainIkSolverPos_NR_JL ik(chain, qmin, qmax, fk, ikv, 100, 1e-6);
  const Problem& pr = problem();
  std::vector<KDL::JntArray> seeds(kPoses, KDL::JntArray(6));
  std::vector<KDL::Frame> targets(kPoses);
  for (int i = 0; i < kPoses; ++i) {
    for (int j = 0; j < 6; ++j) seeds[i](j) = pr.seed[i](j);
    targets[i] = toKdl(pr.T[i]);
  }
  KDL::JntArray out(6);
  int i = 0;
  std::size_t calls = 0, ok = 0;
  auto call = [&] {
    ok += ik.CartToJnt(seeds[i], targets[i], out) >= 0 ? 1 : 0;
    ++calls;
    benchmark::DoNotOptimize(out);
    i = (i + 1) % kPoses;
  };
  for (auto _ : state) call();
  state.counters["success"] = double(ok) / double(calls);
  fulcrum::bench::reportAllocations(state, call);
  fulcrum::bench::reportLatency(state, call, 2000);
}
BENCHMARK(BM_KdlIkNrJlNearSeed);
#endif

}  // namespace

int main(int argc, char** argv) {
#ifndef FULCRUM_HAVE_KDL
  std::printf("Orocos KDL not found at configure time: the KDL reference lines are not built "
              "(apt-get install liborocos-kdl-dev)\n");
#endif
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
