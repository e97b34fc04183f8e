// A downstream program: includes fulcrum, calls a core function, checks the result.
#include <cmath>
#include <cstdio>

#include <fulcrum/core.hpp>

int main() {
  const Eigen::Quaterniond q0 = Eigen::Quaterniond::Identity();
  const Eigen::Quaterniond q1(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()));
  Eigen::Quaterniond q;
  if (fulcrum::core::slerp(q0, q1, 0.5, q) != fulcrum::Status::kOk) return 1;
  double angle = 0.0;
  if (fulcrum::core::angularDistance(q0, q, angle) != fulcrum::Status::kOk) return 1;
  std::printf("fulcrum %s: slerp halfway = %.15f rad\n", fulcrum::versionString(), angle);
  return std::abs(angle - 0.5) < 1e-12 ? 0 : 1;
}
