/// @file
/// `SystemConfig`: the four-arm ceiling gantry of [Paper] §2 — base poses, robots, instruments,
/// trocars, port axes, homes, and which arm holds the endoscope — and the paper's default layout. Its
/// file format is read and written by the io module (`io::parseSystemConfig`,
/// fulcrum/io/system_config_file.hpp), so this header needs only Eigen.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/twist.hpp"
#include "fulcrum/kinematics/arm.hpp"
#include "fulcrum/kinematics/robots.hpp"

namespace fulcrum::kinematics {

/// What an arm carries.
enum class ToolKind {
  kInstrument,  ///< a wristed instrument
  kEndoscope,   ///< the stereo endoscope (a rigid shaft: wrist pitch and yaw fixed at 0)
};

/// The gantry arms' usual working seed: elbow up, wrist down for an arm hanging from the gantry
/// (J2 0.6, J3 1.2, J5 0.9 rad, the rest and the instrument 0). `ArmConfig::home`'s default.
[[nodiscard]] inline ArmJoints<double> gantrySeed() {
  ArmJoints<double> q;
  q.robot << 0.0, 0.6, 1.2, 0.0, 0.9, 0.0;
  return q;
}

/// The default direction of a port into the body: down, tilted away from the arm's base by
/// atan(0.45) ≈ 24° — −(0.45·b̂ + ẑ)/‖·‖ with b̂ the horizontal unit vector from the fulcrum towards
/// the base, so the instrument reaches across the body from its own side of the gantry.
/// @param T_world_base the arm's base pose
/// @param p_world_fulcrum the port's fulcrum
/// @throws InvalidInput when the base stands directly above the fulcrum (no horizontal direction)
[[nodiscard]] inline Eigen::Vector3d nominalPortAxis(const Isometry3<double>& T_world_base,
                                                     const Eigen::Vector3d& p_world_fulcrum) {
  Eigen::Vector3d towards_base = T_world_base.translation() - p_world_fulcrum;
  towards_base.z() = 0;
  if (!(towards_base.norm() > 1e-9))
    throw InvalidInput("port axis", "the base stands above the fulcrum: give the trocar's axis");
  return (-(0.45 * towards_base.normalized() + Eigen::Vector3d::UnitZ())).normalized();
}

/// One arm of the system, as configured.
struct ArmConfig {
  std::string name;                                        ///< unique name ("left", "endoscope", …)
  RobotModel robot = robotModel("rv6sl");                  ///< the arm (a name in a file resolves to `robotModel`)
  Isometry3<double> T_world_base = Isometry3<double>::Identity();   ///< base pose on the gantry
  Isometry3<double> T_flange_mount = Isometry3<double>::Identity();  ///< instrument mount on the flange
  ToolKind tool = ToolKind::kInstrument;                   ///< what the arm carries
  InstrumentParams<double> instrument{};               ///< instrument (or endoscope shaft) geometry
  Trocar<double> trocar{};                                 ///< the port this arm's tool passes through
  /// The port's axis into the body (unit): the direction a tool enters along, for planning a scene
  /// (the endoscope's view, an instrument's first approach). `paperDefault` and the file reader set
  /// `nominalPortAxis` where none is given; a hand-built ArmConfig starts at −z (straight down).
  Eigen::Vector3d port_axis = -Eigen::Vector3d::UnitZ();
  /// The joints a solve starts from when nothing better is known (the first sample's seed picks the
  /// branch). Default `gantrySeed()`.
  ArmJoints<double> home = gantrySeed();
};

/// The whole gantry.
struct SystemConfig {
  std::vector<ArmConfig> arms;  ///< the arms, four in the paper's system

  /// Index of the arm that holds the endoscope.
  /// @throws InvalidInput if there is not exactly one
  [[nodiscard]] std::size_t endoscopeIndex() const {
    std::size_t found = arms.size();
    for (std::size_t i = 0; i < arms.size(); ++i) {
      if (arms[i].tool != ToolKind::kEndoscope) continue;
      if (found != arms.size()) throw InvalidInput("arms[" + std::to_string(i) + "]", "a second endoscope arm");
      found = i;
    }
    if (found == arms.size()) throw InvalidInput("arms", "no arm holds the endoscope");
    return found;
  }

  /// The `Arm` of arm i, ready to solve.
  [[nodiscard]] Arm<double> makeArm(std::size_t i, const ArmOptions<double>& options = ArmOptions<double>()) const {
    if (i >= arms.size()) throw InvalidInput("arms[" + std::to_string(i) + "]", "no such arm");
    const ArmConfig& a = arms[i];
    return Arm<double>(a.T_world_base, a.robot.geometry, a.robot.limits, a.T_flange_mount, a.instrument, a.trocar,
                       options);
  }
  /// The `Arm` of the arm named `name`.
  /// @throws InvalidInput for a name the system does not have
  [[nodiscard]] Arm<double> makeArm(const std::string& name,
                                    const ArmOptions<double>& options = ArmOptions<double>()) const {
    return makeArm(indexOf(name), options);
  }

  /// The index of the arm named `name`.
  /// @throws InvalidInput "arm 'name': is not in the system"
  [[nodiscard]] std::size_t indexOf(const std::string& name) const {
    for (std::size_t i = 0; i < arms.size(); ++i)
      if (arms[i].name == name) return i;
    throw InvalidInput("arm '" + core::excerpt(name) + "'", "is not in the system");
  }
  /// The arm named `name`.
  /// @throws InvalidInput as `indexOf`
  [[nodiscard]] const ArmConfig& arm(const std::string& name) const { return arms[indexOf(name)]; }

  /// A layout after the paper's Fig. 1: four RV-6SL hanging upside down from a gantry 1.2 m above the
  /// chest ports (world origin between the ports, z up), each base turned to face its port — two
  /// instrument arms ("left", "right"), the endoscope between them behind, and a third instrument
  /// ("assist") opposite, which holds the thread during knot tying. Illustrative numbers, chosen so
  /// every port is reached mid-workspace; not the measured geometry of the original system.
  [[nodiscard]] static SystemConfig paperDefault() {
    struct Spec {
      const char* name;
      double bx, by, fx, fy;
      ToolKind tool;
    };
    const Spec specs[] = {{"left", -0.35, 0.40, -0.05, 0.05, ToolKind::kInstrument},
                          {"right", 0.35, 0.40, 0.05, 0.05, ToolKind::kInstrument},
                          {"endoscope", 0.0, 0.55, 0.0, 0.09, ToolKind::kEndoscope},
                          {"assist", 0.0, -0.50, 0.0, -0.05, ToolKind::kInstrument}};
    SystemConfig c;
    for (const Spec& s : specs) {
      ArmConfig a;
      a.name = s.name;
      a.tool = s.tool;
      const double yaw = std::atan2(s.fy - s.by, s.fx - s.bx);
      a.T_world_base.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix();
      a.T_world_base.translation() << s.bx, s.by, 1.2;
      a.trocar.p_world_fulcrum << s.fx, s.fy, 0.0;
      a.port_axis = nominalPortAxis(a.T_world_base, a.trocar.p_world_fulcrum);
      if (s.tool == ToolKind::kEndoscope) {
        a.instrument.pitch_to_yaw = 0.0;
        a.instrument.yaw_to_tip = 0.0;
        a.instrument.limits = JointLimits<double, 4>::fromDegrees({-260, 0, 0, 0}, {260, 0, 0, 0});
      }
      c.arms.push_back(a);
    }
    return c;
  }
};

}  // namespace fulcrum::kinematics
