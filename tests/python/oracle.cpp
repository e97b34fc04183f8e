// The C++ side of tests/python/test_same_numbers.py: the same calls the bindings make, printed as
// hexadecimal floats (exact), one JSON object on stdout.
#include <cstdio>
#include <random>
#include <string>

#include "fulcrum/kinematics.hpp"

namespace {

using namespace fulcrum::kinematics;  // NOLINT(google-build-using-namespace): test program

std::string hex(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "\"%a\"", v);
  return buf;
}

template <class Derived>
std::string hexList(const Eigen::MatrixBase<Derived>& m) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) s += (s.size() > 1 ? "," : "") + hex(m(i, j));
  return s + "]";
}

}  // namespace

int main() {
  std::mt19937_64 rng(20261222);
  std::string out = "{\"opw\":[";
  bool first = true;
  for (const char* name : {"rv6sl", "irb2400", "kr6r700"}) {
    const RobotModel m = robotModel(name);
    for (int k = 0; k < 20; ++k) {
      JointVector<double> q;
      for (int j = 0; j < 6; ++j) {
        std::uniform_real_distribution<double> u(m.limits.lower(j), m.limits.upper(j));
        q(j) = u(rng);
      }
      Isometry3<double> T;
      if (forward(m.geometry, q, T) != fulcrum::Status::kOk) return 1;
      OpwSolutions<double> s;
      if (inverse(m.geometry, T, s) != fulcrum::Status::kOk) return 1;
      Eigen::Matrix<double, 8, 6> Q;
      std::string valid = "[";
      for (int b = 0; b < 8; ++b) {
        Q.row(b) = s.q[static_cast<std::size_t>(b)].transpose();
        valid += std::string(b ? "," : "") + (s.valid[static_cast<std::size_t>(b)] ? "true" : "false");
      }
      JointVector<double> qn;
      int branch = -1;
      if (nearest(s, m.limits, q, qn, &branch) != fulcrum::Status::kOk) return 1;
      out += std::string(first ? "" : ",") + "{\"robot\":\"" + name + "\",\"q\":" + hexList(q) +
             ",\"T\":" + hexList(T.matrix()) + ",\"branches\":" + hexList(Q) + ",\"valid\":" + valid +
             "],\"nearest\":" + hexList(qn) + ",\"branch\":" + std::to_string(branch) + "}";
      first = false;
    }
  }
  // The gantry's left arm: a straight tip 8 cm down its port axis, then 1 cm sideways, from its home.
  const SystemConfig c = SystemConfig::paperDefault();
  const ArmConfig& a = c.arm("left");
  const Arm<double> arm = c.makeArm("left");
  out += "],\"arm\":[";
  for (int k = 0; k < 5; ++k) {
    const Eigen::Vector3d p = a.trocar.p_world_fulcrum + 0.08 * a.port_axis + Eigen::Vector3d(0.002 * k, -0.001 * k, 0);
    Isometry3<double> T;
    if (a.trocar.straightTip(p, T) != fulcrum::Status::kOk) return 1;
    ArmJoints<double> q;
    if (arm.solve(T, 0.1, a.home, q) != fulcrum::Status::kOk) return 1;
    out += std::string(k ? "," : "") + "{\"p\":" + hexList(p) + ",\"T\":" + hexList(T.matrix()) +
           ",\"robot\":" + hexList(q.robot) + ",\"instrument\":" + hexList(q.instrument) + "}";
  }
  out += "]}";
  std::puts(out.c_str());
  return 0;
}
