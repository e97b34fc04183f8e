// fem: assembly into the fixed pattern, one dynamic step with ~300 enriched dofs, one cut update
// (incremental Schur vs the refactor baseline), and the haptic contact-force query; CHOLMOD and
// Eigen backends side by side.
#include <benchmark/benchmark.h>

#include <memory>

#include "bench_support.hpp"
#include "fulcrum/fem.hpp"

namespace {

using namespace fulcrum::fem;  // NOLINT(google-build-using-namespace): benchmark TU only

// Box meshes of ~3.6k and ~13.6k dofs (4 mm and 3.3 mm elements of a 56×32×32 mm and 80×43×40 mm block).
TetMesh boxFor(int size) {
  return size == 0 ? makeBox(14, 8, 8, Eigen::Vector3d(0.056, 0.032, 0.032), TetPattern::kSix)
                   : makeBox(24, 13, 12, Eigen::Vector3d(0.080, 0.043, 0.040), TetPattern::kSix);
}

struct Scene {
  TetMesh mesh;
  std::vector<int> fixed, contact;
  Eigen::Vector3d size;
};

Scene scene(int size) {
  Scene s{boxFor(size), {}, {}, Eigen::Vector3d::Zero()};
  for (const auto& x : s.mesh.nodes) s.size = s.size.cwiseMax(x);
  for (int i = 0; i < s.mesh.nodeCount(); ++i) {
    if (s.mesh.nodes[static_cast<std::size_t>(i)].z() < 1e-9) s.fixed.push_back(i);  // the tissue rests on its bottom face
  }
  // The scalpel presses on the top face node nearest (0.3 L, W/2).
  int best = 0;
  double bd = 1e9;
  for (int i = 0; i < s.mesh.nodeCount(); ++i) {
    const Eigen::Vector3d& x = s.mesh.nodes[static_cast<std::size_t>(i)];
    const double d = (x - Eigen::Vector3d(0.3 * s.size.x(), 0.5 * s.size.y(), s.size.z())).norm();
    if (d < bd) bd = d, best = i;
  }
  s.contact.push_back(best);
  return s;
}

// A vertical incision at y = W/2 from x = 0.05 L to `reach`·L, `depth` of the block's height.
CutSurface incision(const Eigen::Vector3d& size, double reach, double depth, int steps) {
  CutSurface c;
  const double y = 0.5 * size.y() + 1e-4;
  for (int k = 0; k <= steps; ++k) {
    const double x = size.x() * (0.05 + (reach - 0.05) * k / steps);
    c.addBladeSegment(Eigen::Vector3d(x, y, (1.0 - depth) * size.z()), Eigen::Vector3d(x, y, 1.2 * size.z()));
  }
  return c;
}

void BM_Assemble6000Tets(benchmark::State& state) {
  const TetMesh mesh = makeBox(10, 10, 10, Eigen::Vector3d(0.05, 0.05, 0.05), TetPattern::kSix);
  Assembler as(mesh, Material{});
  SparseMatrix K = as.pattern(), M = as.pattern();
  auto call = [&] {
    as.assemble(K, M);
    benchmark::DoNotOptimize(K.valuePtr());
  };
  for (auto _ : state) call();
  state.counters["tets"] = mesh.elementCount();
  fulcrum::bench::reportAllocations(state, call);
}
BENCHMARK(BM_Assemble6000Tets)->Unit(benchmark::kMillisecond);

template <class Backend>
void BM_DynamicStep(benchmark::State& state) {
  const Scene s = scene(static_cast<int>(state.range(0)));
  BodyOptions o;
  o.rayleigh_alpha = 0.1;
  o.rayleigh_beta = 0.01;
  XfemBody<Backend> body(s.mesh, s.fixed, s.contact, o);
  // About 300 enriched dofs on either mesh.
  (void)body.cut(state.range(0) == 0 ? incision(s.size, 0.8, 0.7, 12) : incision(s.size, 0.5, 0.5, 12));
  Eigen::VectorXd up = Eigen::VectorXd::Zero(3);
  int k = 0;
  auto call = [&] {
    up(2) = -1e-3 * (1.0 + 0.1 * ((k++) % 10));
    benchmark::DoNotOptimize(body.step(up));
  };
  call();
  for (auto _ : state) call();
  state.counters["dofs"] = static_cast<double>(3 * s.mesh.nodeCount());
  state.counters["enriched"] = body.enrichment().enrichedDofCount();
  state.counters["V_fill"] = static_cast<double>(body.solver().borderFactor().nonZeros()) /
                             static_cast<double>(body.solver().borderFactor().size());  // density of V = L⁻¹·P·C
  fulcrum::bench::reportAllocations(state, call);
}
// range(0): mesh (0: 3.6k dofs, 1: 13.6k dofs).
BENCHMARK(BM_DynamicStep<CholmodLdlt>)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DynamicStep<EigenLdlt>)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// One cut update as the blade advances by a quarter element: incremental Schur update, or the
// baseline that refactors the enlarged system (range(1) = 1).
template <class Backend>
void BM_CutUpdate(benchmark::State& state) {
  const Scene s = scene(static_cast<int>(state.range(0)));
  BodyOptions o;
  o.refactor_every_cut = state.range(1) == 1;
  o.max_border = 2000;
  XfemBody<Backend> body(s.mesh, s.fixed, s.contact, o);
  const double h = s.size.x() / (state.range(0) == 0 ? 14 : 24);
  CutSurface c;
  const double y = 0.5 * s.size.y() + 1e-4;
  double x = 0.05 * s.size.x();
  const auto advance = [&] {
    c.addBladeSegment(Eigen::Vector3d(x, y, 0.6 * s.size.z()), Eigen::Vector3d(x, y, 1.2 * s.size.z()));
    x += 0.25 * h;
  };
  advance();
  for (int k = 0; k < 20; ++k) {  // start from an incision already 5 elements long
    advance();
    (void)body.cut(c);
  }
  const int cut0 = body.enrichment().cutElementCount();
  long calls = 0;
  for (auto _ : state) {
    advance();
    benchmark::DoNotOptimize(body.cut(c));
    ++calls;
  }
  state.counters["new_cut_elements_per_call"] = double(body.enrichment().cutElementCount() - cut0) / double(calls);
  state.counters["enriched"] = body.enrichment().enrichedDofCount();
  state.counters["refactors"] = body.refactorCount();
}
BENCHMARK(BM_CutUpdate<CholmodLdlt>)->Args({0, 0})->Args({1, 0})->Args({0, 1})->Args({1, 1})->Iterations(16)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CutUpdate<EigenLdlt>)->Args({0, 0})->Args({1, 0})->Args({0, 1})->Args({1, 1})->Iterations(16)->Unit(benchmark::kMillisecond);

void BM_HapticContactForce(benchmark::State& state) {
  const Scene s = scene(0);
  XfemBody<CholmodLdlt> body(s.mesh, s.fixed, s.contact, BodyOptions{});
  (void)body.cut(incision(s.size, 0.95, 0.8, 12));
  Eigen::VectorXd up = Eigen::VectorXd::Constant(3, -1e-3), f(3);
  (void)body.step(up);
  auto call = [&] {
    up(2) -= 1e-9;
    benchmark::DoNotOptimize(body.contactForce(up, f));
    benchmark::DoNotOptimize(f);
  };
  for (auto _ : state) call();
  fulcrum::bench::reportAllocations(state, call);
  fulcrum::bench::reportLatency(state, call);
}
BENCHMARK(BM_HapticContactForce);

}  // namespace

BENCHMARK_MAIN();
