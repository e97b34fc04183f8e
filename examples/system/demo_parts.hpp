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

/// (a) the teleoperated incision over the delayed link; appends its report, true when its checks pass.
bool partA(const Options& o, std::string& report);
/// (b) knot tying learned and executed on three arms.
bool partB(const Options& o, std::string& report);
/// (c) visual guidance to the laser dot and the piercing.
bool partC(const Options& o, std::string& report);

}  // namespace fulcrum::examples::system
