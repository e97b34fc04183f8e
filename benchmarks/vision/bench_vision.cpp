// vision: point interaction, stereo 4×6 stack, the generic SVD law, the structured one-point stereo
// law. ViSP's vpFeaturePoint::interaction and vpServo::computeControlLaw run in the same binary
// (bench_visp.cpp, built as C++17).
#include <cmath>
#include <benchmark/benchmark.h>

#include "bench_support.hpp"
#include "fulcrum/kinematics/system_config.hpp"
#include "fulcrum/vision.hpp"

namespace {

using namespace fulcrum::vision;  // NOLINT(google-build-using-namespace): benchmark TU only
using fulcrum::core::Isometry3d;
using fulcrum::core::Twistd;

Isometry3d extrinsics() {
  Isometry3d T = Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.06, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T.translation() << -0.0055, 0.0001, 0.0002;
  return T;
}

void BM_PointInteraction(benchmark::State& state) {
  PointInteraction<double> L;
  double x = 0.1;
  auto call = [&] {
    x = x > 0.2 ? 0.1 : x + 1e-6;
    benchmark::DoNotOptimize(pointInteraction(x, 0.05, 0.1, L));
    benchmark::DoNotOptimize(L);
  };
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
  fulcrum::bench::reportLatency(state, call);
}
BENCHMARK(BM_PointInteraction);

void BM_StereoStack4x6(benchmark::State& state) {
  fulcrum::core::Matrix6d V;
  (void)fulcrum::core::twistTransform(extrinsics(), V);
  Eigen::Matrix<double, 4, 6> L;
  double x = 0.1;
  auto call = [&] {
    x = x > 0.2 ? 0.1 : x + 1e-6;
    benchmark::DoNotOptimize(stereoInteraction(Eigen::Vector2d(x, 0.05), 0.1, Eigen::Vector2d(x - 0.05, 0.05), 0.1, V, L));
    benchmark::DoNotOptimize(L);
  };
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
  fulcrum::bench::reportLatency(state, call);
}
BENCHMARK(BM_StereoStack4x6);

void BM_GenericSvdLaw4x6(benchmark::State& state) {
  fulcrum::core::Matrix6d V;
  (void)fulcrum::core::twistTransform(extrinsics(), V);
  Eigen::Matrix<double, 4, 6> L;
  (void)stereoInteraction(Eigen::Vector2d(0.1, 0.05), 0.1, Eigen::Vector2d(0.05, 0.05), 0.1, V, L);
  Eigen::Vector4d e(0.01, -0.005, 0.012, -0.005);
  Twistd xi;
  const LawOptions<double> opt;
  auto call = [&] {
    e(0) += 1e-9;
    benchmark::DoNotOptimize(ibvsVelocity(L, e, opt, xi));
    benchmark::DoNotOptimize(xi);
  };
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
  fulcrum::bench::reportLatency(state, call);
}
BENCHMARK(BM_GenericSvdLaw4x6);

void BM_StructuredStereoLaw(benchmark::State& state) {
  const Isometry3d T = extrinsics();
  Eigen::Vector4d e(0.01, -0.005, 0.012, -0.005);
  Twistd xi;
  auto call = [&] {
    e(0) += 1e-9;
    benchmark::DoNotOptimize(stereoPointVelocity(Eigen::Vector3d(0.01, 0.005, 0.1), e, T, 0.5, xi));
    benchmark::DoNotOptimize(xi);
  };
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
  fulcrum::bench::reportLatency(state, call);
}
BENCHMARK(BM_StructuredStereoLaw);

// The endoscope of the servo benchmarks: barrel distortion, the verged 5.5 mm stereo pair.
StereoRig<double> servoRig() {
  StereoRig<double> rig;
  rig.left.k1 = rig.right.k1 = -0.25;
  rig.T_R_L = extrinsics();
  return rig;
}

// One cycle of the PBVS → IBVS servo in IBVS: normalise four pixels (iterative undistortion),
// triangulate the target, the one-point stereo law, continuity and saturation. Arg 0: the tool stands
// still (the on-line corrections have nothing new); arg 1: the servo's worst frame, the tool seen at a
// new place every frame, so the stereo refiner runs its three Gauss–Newton steps over a full ring of 64
// observations and the registration its umeyama fit over 64 pairs.
void BM_SwitchingServoStep(benchmark::State& state) {
  const bool moving = state.range(0) != 0;
  const StereoRig<double> rig = servoRig();
  SwitchingServo<double> servo(rig, SwitchingOptions<double>{});
  ServoMeasurement<double> m;
  auto seeTool = [&](const Eigen::Vector3d& p) {
    m.tool_in_camera = p;
    (void)rig.left.project(m.tool_in_camera, m.tool_left);
    (void)rig.right.project(Eigen::Vector3d(rig.T_R_L * m.tool_in_camera), m.tool_right);
  };
  seeTool(Eigen::Vector3d(0.004, 0.002, 0.09));
  const Eigen::Vector3d target(0.0, 0.0, 0.088);
  (void)rig.left.project(target, m.target_left);
  (void)rig.right.project(Eigen::Vector3d(rig.T_R_L * target), m.target_right);
  m.tool_detected = m.target_detected = true;
  Eigen::Vector3d v;
  double t = 0;
  int k = 0;
  auto call = [&] {
    t += 1.0 / 30;
    ++k;
    if (moving) {  // 1 mm steps around a 6 mm circle: every frame a new observation and a new pair
      seeTool(Eigen::Vector3d(0.004 + 0.006 * std::cos(0.17 * k), 0.002 + 0.006 * std::sin(0.17 * k), 0.09));
    } else {
      m.tool_left.x() += 1e-9;
    }
    benchmark::DoNotOptimize(servo.step(t, m, v));
    benchmark::DoNotOptimize(v);
  };
  for (int i = 0; i < 100; ++i) call();  // fill both rings
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
  fulcrum::bench::reportLatency(state, call);
}
BENCHMARK(BM_SwitchingServoStep)->Arg(0)->Arg(1);

// The eye-to-hand chain: camera-frame tip velocity → world → trocar rates → RV-6SL joint rates.
void BM_EyeToHandCommand(benchmark::State& state) {
  const auto config = fulcrum::kinematics::SystemConfig::paperDefault();
  const auto endoscope = config.makeArm(config.endoscopeIndex());
  const auto arm = config.makeArm(0);
  const fulcrum::kinematics::ArmJoints<double> seed = config.arms[0].home;
  fulcrum::kinematics::ArmJoints<double> q, qe;
  Isometry3d T;
  const Eigen::Vector3d d = Eigen::Vector3d(0.3, 0.1, -1).normalized();
  if (arm.trocar().straightTip(arm.trocar().p_world_fulcrum + 0.08 * d, T) != fulcrum::Status::kOk ||
      arm.solve(T, 0.0, seed, q) != fulcrum::Status::kOk)
    state.SkipWithError("instrument pose unreachable");
  const Eigen::Vector3d de = (endoscope.trocar().p_world_fulcrum - endoscope.baseInWorld().translation()).normalized();
  if (endoscope.trocar().straightTip(endoscope.trocar().p_world_fulcrum + 0.06 * de, T) != fulcrum::Status::kOk ||
      endoscope.solve(T, 0.0, seed, qe) != fulcrum::Status::kOk)
    state.SkipWithError("endoscope pose unreachable");
  EyeToHandChain<double> chain(endoscope, Isometry3d::Identity(), arm);
  (void)chain.setEndoscope(qe);
  InstrumentCommand<double> c;
  Eigen::Vector3d v(0.01, -0.004, 0.002);
  auto call = [&] {
    v.x() += 1e-12;
    benchmark::DoNotOptimize(chain.command(q, v, RollRate::kHeld, c));
    benchmark::DoNotOptimize(c);
  };
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
  fulcrum::bench::reportLatency(state, call);
}
BENCHMARK(BM_EyeToHandCommand);

}  // namespace

BENCHMARK_MAIN();
