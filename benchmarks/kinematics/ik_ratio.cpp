// fulcrum_ik_ratio: the 8-branch inverse against fulcrum's own forward in a plain timing loop, the
// way an outside harness measures it (no Google Benchmark, no per-call bookkeeping): 1000 random
// RV-6SL configurations, 20 passes per repetition, 15 repetitions, medians and their ratio. Issue 22's
// target is inverse / forward ≤ 2.5 (opw_kinematics' inverse is 2.9× fulcrum's forward).
//
//   fulcrum_ik_ratio [--repetitions N]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <vector>

#include "fulcrum/kinematics/opw.hpp"
#include "fulcrum/kinematics/robots.hpp"

int main(int argc, char** argv) {
  using namespace fulcrum::kinematics;
  int repetitions = 15;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--repetitions") == 0) repetitions = std::max(1, std::atoi(argv[i + 1]));
  }
  const OpwParams<double> p = robotModel("rv6sl").geometry;
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-2.5, 2.5);
  std::vector<fulcrum::core::Isometry3d> poses;
  std::vector<JointVector<double>> qs;
  for (int i = 0; i < 1000; ++i) {
    JointVector<double> q;
    for (int j = 0; j < 6; ++j) q(j) = u(rng);
    fulcrum::core::Isometry3d T;
    if (forward(p, q, T) != fulcrum::core::Status::kOk) return 1;
    poses.push_back(T);
    qs.push_back(q);
  }
  OpwSolutions<double> s;
  const JointVector<double> seed = JointVector<double>::Zero();
  double sink = 0;
  std::vector<double> t_forward, t_inverse;
  constexpr int kPasses = 20;
  const double calls = kPasses * static_cast<double>(qs.size());
  for (int rep = 0; rep < repetitions; ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int r = 0; r < kPasses; ++r) {
      for (const auto& q : qs) {
        fulcrum::core::Isometry3d T;
        (void)forward(p, q, T);
        sink += T(0, 3);
      }
    }
    const auto t1 = std::chrono::steady_clock::now();
    for (int r = 0; r < kPasses; ++r) {
      for (const auto& T : poses) {
        (void)inverse(p, T, seed, s);
        sink += s.q[3](2);
      }
    }
    const auto t2 = std::chrono::steady_clock::now();
    t_forward.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / calls);
    t_inverse.push_back(std::chrono::duration<double, std::nano>(t2 - t1).count() / calls);
  }
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  const double f = median(t_forward), i = median(t_inverse);
  std::printf("forward %.1f ns, inverse (8 branches) %.1f ns, inverse / forward %.2f  (checksum %g)\n", f, i, i / f, sink);
  return 0;
}
