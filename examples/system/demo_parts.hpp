// fulcrum-demo's parts, one translation unit each (built in parallel), and what they share.
#pragma once

#include <chrono>
#include <string>

#include <Eigen/Core>

#include <fulcrum/kinematics.hpp>

namespace fulcrum::examples::system {

using Clock = std::chrono::steady_clock;
using Eigen::Vector3d;

/// The demo's command line.
struct Options {
  std::string out = "out/demo";
  std::string part = "all";
  bool quick = false;
  bool figures = true;
  unsigned seed = 1;
  /// (b): the JIGSAWS knot-tying folder whose real recordings are learned and executed
  std::string jigsaws = FULCRUM_SOURCE_DIR "/../shared/data/jigsaws/Knot_Tying";
  std::string trial;  ///< (b): the trial executed (default: the first executable one)
};

inline double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// The gantry arms' usual elbow-up, wrist-down seed (as `skill::TrocarFeasibility::defaultSeed`).
inline kinematics::ArmJoints<double> defaultSeed() {
  kinematics::ArmJoints<double> q;
  q.robot << 0.0, 0.6, 1.2, 0.0, 0.9, 0.0;
  return q;
}

/// The direction of a port into the body (as the gantry example and the servo scene).
inline Vector3d portDirection(const kinematics::Arm<double>& arm) {
  Vector3d towards_base = arm.baseInWorld().translation() - arm.trocar().p_world_fulcrum;
  towards_base.z() = 0;
  return (-(0.45 * towards_base.normalized() + Vector3d(0, 0, 1))).normalized();
}

inline std::size_t armIndex(const kinematics::SystemConfig& c, const std::string& name) {
  for (std::size_t i = 0; i < c.arms.size(); ++i)
    if (c.arms[i].name == name) return i;
  throw InvalidInput("arm '" + name + "'", "is not in the system");
}

// The tip pose with the wrist straight, the shaft from the fulcrum through p.
inline core::Isometry3d straightTip(const kinematics::Arm<double>& arm, const Vector3d& p) {
  const Vector3d z = (p - arm.trocar().p_world_fulcrum).normalized();
  core::Isometry3d T = core::Isometry3d::Identity();
  const Vector3d x = z.unitOrthogonal();
  T.linear() << x, z.cross(x), z;
  T.translation() = p;
  return T;
}

/// (a) the teleoperated incision over the delayed link; appends its report, true when its checks pass.
bool partA(const Options& o, std::string& report);
/// (b) knot tying learned and executed on three arms.
bool partB(const Options& o, std::string& report);
/// (c) visual guidance to the laser dot and the piercing.
bool partC(const Options& o, std::string& report);

}  // namespace fulcrum::examples::system
