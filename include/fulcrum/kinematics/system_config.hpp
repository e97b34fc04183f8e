/// @file
/// `SystemConfig`: the four-arm ceiling gantry of [Paper] §2 — base poses, robots, instruments,
/// trocars, and which arm holds the endoscope — with a JSON file format and a default layout.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/rotation.hpp"
#include "fulcrum/core/twist.hpp"
#include "fulcrum/io/json.hpp"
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
  InstrumentParameters<double> instrument{};               ///< instrument (or endoscope shaft) geometry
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

namespace detail {

inline Eigen::Vector3d vector3(const io::JsonDocument& doc, const io::Json& j, const std::string& path) {
  if (!j.is_array() || j.size() != 3) doc.fail(j, path, "expected an array of 3 numbers");
  return {doc.number(j[0], path + "[0]"), doc.number(j[1], path + "[1]"), doc.number(j[2], path + "[2]")};
}

inline double numberOr(const io::JsonDocument& doc, const io::Json& j, const char* key, double fallback,
                       const std::string& path) {
  const io::Json* v = io::JsonDocument::find(j, key);
  return v == nullptr ? fallback : doc.number(*v, path + "." + key);
}

inline Isometry3<double> pose(const io::JsonDocument& doc, const io::Json& j, const std::string& path) {
  Isometry3<double> T = Isometry3<double>::Identity();
  T.translation() = vector3(doc, doc.at(j, "position", path), path + ".position");
  if (const io::Json* rpy_deg = io::JsonDocument::find(j, "rpy_deg")) {
    const Eigen::Vector3d rpy = vector3(doc, *rpy_deg, path + ".rpy_deg") * (std::numbers::pi / 180.0);
    T.linear() = core::fromRollPitchYaw(rpy.x(), rpy.y(), rpy.z());
  }
  return T;
}

inline JointVector<double> vector6(const io::JsonDocument& doc, const io::Json& j, const std::string& path) {
  if (!j.is_array() || j.size() != 6) doc.fail(j, path, "expected an array of 6 numbers");
  JointVector<double> v;
  for (std::size_t i = 0; i < 6; ++i) v(static_cast<Eigen::Index>(i)) = doc.number(j[i], path + "[" + std::to_string(i) + "]");
  return v;
}

/// A robot: a name (`robotModel`), or an object with every number (a calibrated arm).
inline RobotModel robot(const io::JsonDocument& doc, const io::Json& j, const std::string& path) {
  RobotModel m;
  if (j.is_string()) {
    const std::string& name = j.get_ref<const std::string&>();
    if (!isKnownRobot(name))
      doc.fail(j, path, "unknown robot '" + io::excerpt(name) + "' (known: " + knownRobotNames() + ")");
    return robotModel(name);
  }
  if (!j.is_object()) doc.fail(j, path, "expected a robot name or an object with its numbers");
  m.name = doc.string(doc.at(j, "name", path), path + ".name");
  const char* keys[] = {"a1", "a2", "b", "c1", "c2", "c3", "c4"};
  double* dst[] = {&m.geometry.a1, &m.geometry.a2, &m.geometry.b, &m.geometry.c1, &m.geometry.c2, &m.geometry.c3,
                   &m.geometry.c4};
  for (int i = 0; i < 7; ++i) *dst[i] = doc.number(doc.at(j, keys[i], path), path + "." + keys[i]);
  const JointVector<double> offsets = vector6(doc, doc.at(j, "offsets", path), path + ".offsets");
  const JointVector<double> signs = vector6(doc, doc.at(j, "signs", path), path + ".signs");
  for (int i = 0; i < 6; ++i) {
    m.geometry.offsets[static_cast<std::size_t>(i)] = offsets(i);
    m.geometry.signs[static_cast<std::size_t>(i)] = signs(i);
  }
  m.limits.lower = vector6(doc, doc.at(j, "lower", path), path + ".lower");
  m.limits.upper = vector6(doc, doc.at(j, "upper", path), path + ".upper");
  m.rated_speed = vector6(doc, doc.at(j, "rated_speed", path), path + ".rated_speed");
  m.home = vector6(doc, doc.at(j, "home", path), path + ".home");
  if (const io::Json* prov = io::JsonDocument::find(j, "provenance")) m.provenance = doc.string(*prov, path + ".provenance");
  try {
    validate(m);
  } catch (const InvalidInput& e) {
    doc.fail(j, path, e.what());
  }
  return m;
}

inline nlohmann::json array6(const JointVector<double>& v) { return {v(0), v(1), v(2), v(3), v(4), v(5)}; }

/// A robot as the file writes it: its name when it is the registry's model of that name, else every number.
inline nlohmann::json robotJson(const RobotModel& m) {
  if (isKnownRobot(m.name) && robotModel(m.name).sameNumbers(m)) return m.name;
  const OpwParameters<double>& g = m.geometry;
  nlohmann::json offsets = nlohmann::json::array(), signs = nlohmann::json::array();
  for (std::size_t i = 0; i < 6; ++i) {
    offsets.push_back(g.offsets[i]);
    signs.push_back(g.signs[i]);
  }
  return {{"name", m.name}, {"a1", g.a1}, {"a2", g.a2}, {"b", g.b}, {"c1", g.c1}, {"c2", g.c2}, {"c3", g.c3},
          {"c4", g.c4}, {"offsets", offsets}, {"signs", signs}, {"lower", array6(m.limits.lower)},
          {"upper", array6(m.limits.upper)}, {"rated_speed", array6(m.rated_speed)}, {"home", array6(m.home)},
          {"provenance", m.provenance}};
}

inline nlohmann::json poseJson(const Isometry3<double>& T) {
  const Eigen::Vector3d rpy = core::toRollPitchYaw(T.linear()) * (180.0 / std::numbers::pi);
  const Eigen::Vector3d t = T.translation();
  return {{"position", {t.x(), t.y(), t.z()}}, {"rpy_deg", {rpy.x(), rpy.y(), rpy.z()}}};
}

}  // namespace detail

/// Reads a system configuration from JSON text (format in docs/kinematics.md).
/// @param text the JSON document
/// @param source a name for messages (the file name)
/// @throws InvalidInput naming "source:line:column: path" ("arms[2].trocar.fulcrum"): JSON errors
///         (`io::JsonDocument`: syntax, nesting, overflowing numbers, duplicate keys), missing or
///         mistyped fields, geometry the `Arm` refuses, not exactly one endoscope arm; nothing is
///         returned half-built and no other exception escapes
inline SystemConfig parseSystemConfig(const std::string& text, const std::string& source = "<string>") {
  const io::JsonDocument doc(text, source);
  const io::Json& root = doc.root();
  if (!root.is_object()) doc.fail(root, "", "expected a JSON object");
  const io::Json* fmt = io::JsonDocument::find(root, "format");
  if (fmt == nullptr || !fmt->is_string() || fmt->get<std::string>() != "fulcrum-system") {
    doc.fail(fmt != nullptr ? *fmt : root, "format", "expected \"fulcrum-system\"");
  }
  const io::Json* ver = io::JsonDocument::find(root, "version");
  if (ver == nullptr || !ver->is_number_integer() || ver->get<std::int64_t>() != 1) {
    doc.fail(ver != nullptr ? *ver : root, "version", "expected 1");
  }
  const io::Json& arms = doc.at(root, "arms", "");
  if (!arms.is_array() || arms.empty()) doc.fail(arms, "arms", "expected a non-empty array");
  SystemConfig config;
  for (std::size_t i = 0; i < arms.size(); ++i) {
    const std::string path = "arms[" + std::to_string(i) + "]";
    const io::Json& a = arms[i];
    if (!a.is_object()) doc.fail(a, path, "expected an object");
    ArmConfig arm;
    const io::Json& name = doc.at(a, "name", path);
    if (!name.is_string() || name.get<std::string>().empty()) doc.fail(name, path + ".name", "expected a name");
    arm.name = name.get<std::string>();
    for (const ArmConfig& other : config.arms) {
      if (other.name == arm.name) doc.fail(name, path + ".name", "duplicate arm name '" + io::excerpt(arm.name) + "'");
    }
    if (const io::Json* robot = io::JsonDocument::find(a, "robot")) arm.robot = detail::robot(doc, *robot, path + ".robot");
    const io::Json& tool = doc.at(a, "tool", path);
    if (tool == "instrument") {
      arm.tool = ToolKind::kInstrument;
    } else if (tool == "endoscope") {
      arm.tool = ToolKind::kEndoscope;
      arm.instrument.pitch_to_yaw = 0.0;
      arm.instrument.yaw_to_tip = 0.0;
      arm.instrument.limits = JointLimits<double, 4>::fromDegrees({-260, 0, 0, 0}, {260, 0, 0, 0});
    } else {
      doc.fail(tool, path + ".tool", "expected \"instrument\" or \"endoscope\"");
    }
    arm.T_world_base = detail::pose(doc, doc.at(a, "base", path), path + ".base");
    if (const io::Json* mount = io::JsonDocument::find(a, "mount")) {
      arm.T_flange_mount = detail::pose(doc, *mount, path + ".mount");
    }
    if (const io::Json* ins = io::JsonDocument::find(a, "instrument")) {
      const std::string ip = path + ".instrument";
      if (!ins->is_object()) doc.fail(*ins, ip, "expected an object");
      arm.instrument.shaft_length = detail::numberOr(doc, *ins, "shaft_length", arm.instrument.shaft_length, ip);
      arm.instrument.pitch_to_yaw = detail::numberOr(doc, *ins, "pitch_to_yaw", arm.instrument.pitch_to_yaw, ip);
      arm.instrument.yaw_to_tip = detail::numberOr(doc, *ins, "yaw_to_tip", arm.instrument.yaw_to_tip, ip);
    }
    const io::Json& tr = doc.at(a, "trocar", path);
    const std::string tp = path + ".trocar";
    arm.trocar.p_world_fulcrum = detail::vector3(doc, doc.at(tr, "fulcrum", tp), tp + ".fulcrum");
    arm.trocar.min_depth = detail::numberOr(doc, tr, "min_depth", arm.trocar.min_depth, tp);
    arm.trocar.min_outside = detail::numberOr(doc, tr, "min_outside", arm.trocar.min_outside, tp);
    if (const io::Json* axis = io::JsonDocument::find(tr, "axis")) {
      const Eigen::Vector3d v = detail::vector3(doc, *axis, tp + ".axis");
      if (!(std::abs(v.norm() - 1.0) <= 1e-9)) doc.fail(*axis, tp + ".axis", "must be a unit vector");
      arm.port_axis = v.normalized();
    } else {
      try {
        arm.port_axis = nominalPortAxis(arm.T_world_base, arm.trocar.p_world_fulcrum);
      } catch (const InvalidInput& e) {
        doc.fail(tr, tp + ".axis", e.what());
      }
    }
    if (const io::Json* home = io::JsonDocument::find(a, "home")) {
      arm.home.robot = detail::vector6(doc, *home, path + ".home");
      if (!arm.robot.limits.contains(arm.home.robot)) doc.fail(*home, path + ".home", "outside the robot's joint limits");
    }
    // Construct once so that geometry errors surface here, named after the arm.
    try {
      (void)Arm<double>(arm.T_world_base, arm.robot.geometry, arm.robot.limits, arm.T_flange_mount, arm.instrument,
                        arm.trocar);
    } catch (const InvalidInput& e) {
      doc.fail(a, path, e.what());
    }
    config.arms.push_back(arm);
  }
  try {
    (void)config.endoscopeIndex();
  } catch (const InvalidInput& e) {
    doc.fail(arms, "", e.what());
  }
  return config;
}

/// Reads a system configuration file. @throws InvalidInput (unreadable file, or see `parseSystemConfig`)
inline SystemConfig loadSystemConfig(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InvalidInput(path, "cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseSystemConfig(ss.str(), path);
}

/// Writes a configuration as JSON text that `parseSystemConfig` reads back.
inline std::string toJson(const SystemConfig& config) {
  nlohmann::json arms = nlohmann::json::array();
  for (const ArmConfig& a : config.arms) {
    const Eigen::Vector3d f = a.trocar.p_world_fulcrum;
    nlohmann::json j = {
        {"name", a.name},
        {"robot", detail::robotJson(a.robot)},
        {"home", detail::array6(a.home.robot)},
        {"tool", a.tool == ToolKind::kEndoscope ? "endoscope" : "instrument"},
        {"base", detail::poseJson(a.T_world_base)},
        {"mount", detail::poseJson(a.T_flange_mount)},
        {"trocar", {{"fulcrum", {f.x(), f.y(), f.z()}}, {"min_depth", a.trocar.min_depth},
                    {"min_outside", a.trocar.min_outside},
                    {"axis", {a.port_axis.x(), a.port_axis.y(), a.port_axis.z()}}}}};
    if (a.tool == ToolKind::kInstrument) {
      j["instrument"] = {{"shaft_length", a.instrument.shaft_length},
                         {"pitch_to_yaw", a.instrument.pitch_to_yaw},
                         {"yaw_to_tip", a.instrument.yaw_to_tip}};
    } else {
      j["instrument"] = {{"shaft_length", a.instrument.shaft_length}};
    }
    arms.push_back(j);
  }
  return nlohmann::json{{"format", "fulcrum-system"}, {"version", 1}, {"arms", arms}}.dump(2) + "\n";
}

}  // namespace fulcrum::kinematics
