// Helpers shared by the kinematics tests: parameter sets, random in-limit configurations, pose errors.
#pragma once

#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "fulcrum/kinematics/robots.hpp"
#include "test_support.hpp"

namespace fulcrum::kinematics::test {

struct NamedRobot {
  std::string name;
  OpwParams<double> params;
  JointLimits<double, 6> limits;
};

inline std::vector<NamedRobot> allRobots() {
  std::vector<NamedRobot> out;
  for (std::string_view name : kKnownRobots) {
    const RobotModel m = robotModel(name);
    out.push_back({m.name, m.geometry, m.limits});
  }
  return out;
}

template <class Scalar, int N>
Eigen::Matrix<Scalar, N, 1> randomInLimits(const JointLimits<double, N>& l, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::Matrix<Scalar, N, 1> q;
  for (int i = 0; i < N; ++i) q(i) = static_cast<Scalar>(l.lower(i) + (l.upper(i) - l.lower(i)) * u(rng));
  return q;
}

/// Position error [m] and rotation error [rad] between two poses.
template <class Scalar>
void poseError(const Isometry3<Scalar>& A, const Isometry3<Scalar>& B, Scalar& dp, Scalar& dr) {
  dp = (A.translation() - B.translation()).norm();
  const Eigen::AngleAxis<Scalar> aa(Matrix3<Scalar>(A.linear().transpose() * B.linear()));
  dr = std::abs(aa.angle());
}

/// Largest joint difference modulo 2π.
template <class Derived1, class Derived2>
double maxAngleDiff(const Eigen::MatrixBase<Derived1>& a, const Eigen::MatrixBase<Derived2>& b) {
  double m = 0;
  for (int i = 0; i < a.size(); ++i) {
    const double d = std::remainder(static_cast<double>(a(i)) - static_cast<double>(b(i)), 2 * std::numbers::pi);
    m = std::max(m, std::abs(d));
  }
  return m;
}

}  // namespace fulcrum::kinematics::test
