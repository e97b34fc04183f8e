/// @file
/// The system configuration file (`"format": "fulcrum-system"`, version 1): reads and writes a
/// `kinematics::SystemConfig` as JSON through `JsonDocument` — poses in the one schema of
/// `pose_json.hpp` (written as `position` [m] and `rpy_deg`), robots by name or by every number, errors at
/// `file:line:column: path`. Setup code; format in docs/io.md.
#pragma once

#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/rotation.hpp"
#include "fulcrum/io/json.hpp"
#include "fulcrum/io/pose_json.hpp"
#include "fulcrum/kinematics/arm.hpp"
#include "fulcrum/kinematics/robots.hpp"
#include "fulcrum/kinematics/system_config.hpp"

namespace fulcrum::io {

namespace detail::system_file {

inline double numberOr(const JsonDocument& doc, const Json& j, const char* key, double fallback,
                       const std::string& path) {
  const Json* v = JsonDocument::find(j, key);
  return v == nullptr ? fallback : doc.number(*v, path + "." + key);
}

inline kinematics::JointVector<double> vector6(const JsonDocument& doc, const Json& j, const std::string& path) {
  if (!j.is_array() || j.size() != 6) doc.fail(j, path, "expected an array of 6 numbers");
  kinematics::JointVector<double> v;
  for (std::size_t i = 0; i < 6; ++i) v(static_cast<Eigen::Index>(i)) = doc.number(j[i], path + "[" + std::to_string(i) + "]");
  return v;
}

/// A robot: a name (`kinematics::robotModel`), or an object with every number (a calibrated arm).
inline kinematics::RobotModel robot(const JsonDocument& doc, const Json& j, const std::string& path) {
  kinematics::RobotModel m;
  if (j.is_string()) {
    const std::string& name = j.get_ref<const std::string&>();
    if (!kinematics::isKnownRobot(name))
      doc.fail(j, path, "unknown robot '" + excerpt(name) + "' (known: " + kinematics::knownRobotNames() + ")");
    return kinematics::robotModel(name);
  }
  if (!j.is_object()) doc.fail(j, path, "expected a robot name or an object with its numbers");
  m.name = doc.string(doc.at(j, "name", path), path + ".name");
  const char* keys[] = {"a1", "a2", "b", "c1", "c2", "c3", "c4"};
  double* dst[] = {&m.geometry.a1, &m.geometry.a2, &m.geometry.b, &m.geometry.c1, &m.geometry.c2, &m.geometry.c3,
                   &m.geometry.c4};
  for (int i = 0; i < 7; ++i) *dst[i] = doc.number(doc.at(j, keys[i], path), path + "." + keys[i]);
  const kinematics::JointVector<double> offsets = vector6(doc, doc.at(j, "offsets", path), path + ".offsets");
  const kinematics::JointVector<double> signs = vector6(doc, doc.at(j, "signs", path), path + ".signs");
  for (int i = 0; i < 6; ++i) {
    m.geometry.offsets[static_cast<std::size_t>(i)] = offsets(i);
    m.geometry.signs[static_cast<std::size_t>(i)] = signs(i);
  }
  m.limits.lower = vector6(doc, doc.at(j, "lower", path), path + ".lower");
  m.limits.upper = vector6(doc, doc.at(j, "upper", path), path + ".upper");
  m.rated_speed = vector6(doc, doc.at(j, "rated_speed", path), path + ".rated_speed");
  m.home = vector6(doc, doc.at(j, "home", path), path + ".home");
  if (const Json* prov = JsonDocument::find(j, "provenance")) m.provenance = doc.string(*prov, path + ".provenance");
  try {
    kinematics::validate(m);
  } catch (const InvalidInput& e) {
    doc.fail(j, path, e.what());
  }
  return m;
}

inline nlohmann::json array6(const kinematics::JointVector<double>& v) { return {v(0), v(1), v(2), v(3), v(4), v(5)}; }

/// A robot as the file writes it: its name when it is the registry's model of that name, else every number.
inline nlohmann::json robotJson(const kinematics::RobotModel& m) {
  if (kinematics::isKnownRobot(m.name) && kinematics::robotModel(m.name).sameNumbers(m)) return m.name;
  const kinematics::OpwParams<double>& g = m.geometry;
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

}  // namespace detail::system_file

/// Reads a system configuration from JSON text (format in docs/io.md).
/// @param text the JSON document
/// @param source a name for messages (the file name)
/// @throws InvalidInput naming "source:line:column: path" ("arms[2].trocar.fulcrum"): JSON errors
///         (`JsonDocument`: syntax, nesting, overflowing numbers, duplicate keys), missing or
///         mistyped fields, geometry the `kinematics::Arm` refuses, not exactly one endoscope arm; nothing is
///         returned half-built and no other exception escapes
inline kinematics::SystemConfig parseSystemConfig(const std::string& text, const std::string& source = "<string>") {
  const JsonDocument doc(text, source);
  const Json& root = doc.root();
  if (!root.is_object()) doc.fail(root, "", "expected a JSON object");
  const Json* fmt = JsonDocument::find(root, "format");
  if (fmt == nullptr || !fmt->is_string() || fmt->get<std::string>() != "fulcrum-system") {
    doc.fail(fmt != nullptr ? *fmt : root, "format", "expected \"fulcrum-system\"");
  }
  const Json* ver = JsonDocument::find(root, "version");
  if (ver == nullptr || !ver->is_number_integer() || ver->get<std::int64_t>() != 1) {
    doc.fail(ver != nullptr ? *ver : root, "version", "expected 1");
  }
  const Json& arms = doc.at(root, "arms", "");
  if (!arms.is_array() || arms.empty()) doc.fail(arms, "arms", "expected a non-empty array");
  kinematics::SystemConfig config;
  for (std::size_t i = 0; i < arms.size(); ++i) {
    const std::string path = "arms[" + std::to_string(i) + "]";
    const Json& a = arms[i];
    if (!a.is_object()) doc.fail(a, path, "expected an object");
    kinematics::ArmConfig arm;
    const Json& name = doc.at(a, "name", path);
    if (!name.is_string() || name.get<std::string>().empty()) doc.fail(name, path + ".name", "expected a name");
    arm.name = name.get<std::string>();
    for (const kinematics::ArmConfig& other : config.arms) {
      if (other.name == arm.name) doc.fail(name, path + ".name", "duplicate arm name '" + excerpt(arm.name) + "'");
    }
    if (const Json* robot = JsonDocument::find(a, "robot")) arm.robot = detail::system_file::robot(doc, *robot, path + ".robot");
    const Json& tool = doc.at(a, "tool", path);
    if (tool == "instrument") {
      arm.tool = kinematics::ToolKind::kInstrument;
    } else if (tool == "endoscope") {
      arm.tool = kinematics::ToolKind::kEndoscope;
      arm.instrument.pitch_to_yaw = 0.0;
      arm.instrument.yaw_to_tip = 0.0;
      arm.instrument.limits = kinematics::JointLimits<double, 4>::fromDegrees({-260, 0, 0, 0}, {260, 0, 0, 0});
    } else {
      doc.fail(tool, path + ".tool", "expected \"instrument\" or \"endoscope\"");
    }
    arm.T_world_base = readPose(doc, doc.at(a, "base", path), path + ".base");
    if (const Json* mount = JsonDocument::find(a, "mount")) {
      arm.T_flange_mount = readPose(doc, *mount, path + ".mount");
    }
    if (const Json* ins = JsonDocument::find(a, "instrument")) {
      const std::string ip = path + ".instrument";
      if (!ins->is_object()) doc.fail(*ins, ip, "expected an object");
      arm.instrument.shaft_length = detail::system_file::numberOr(doc, *ins, "shaft_length", arm.instrument.shaft_length, ip);
      arm.instrument.pitch_to_yaw = detail::system_file::numberOr(doc, *ins, "pitch_to_yaw", arm.instrument.pitch_to_yaw, ip);
      arm.instrument.yaw_to_tip = detail::system_file::numberOr(doc, *ins, "yaw_to_tip", arm.instrument.yaw_to_tip, ip);
    }
    const Json& tr = doc.at(a, "trocar", path);
    const std::string tp = path + ".trocar";
    arm.trocar.p_world_fulcrum = readVector3(doc, doc.at(tr, "fulcrum", tp), tp + ".fulcrum");
    arm.trocar.min_depth = detail::system_file::numberOr(doc, tr, "min_depth", arm.trocar.min_depth, tp);
    arm.trocar.min_outside = detail::system_file::numberOr(doc, tr, "min_outside", arm.trocar.min_outside, tp);
    if (const Json* axis = JsonDocument::find(tr, "axis")) {
      const Eigen::Vector3d v = readVector3(doc, *axis, tp + ".axis");
      if (!(std::abs(v.norm() - 1.0) <= 1e-9)) doc.fail(*axis, tp + ".axis", "must be a unit vector");
      // Unit to rounding: taken as written, so that a written file reads back bit for bit.
      arm.port_axis = std::abs(v.norm() - 1.0) <= 4 * std::numeric_limits<double>::epsilon() ? v : v.normalized();
    } else {
      try {
        arm.port_axis = kinematics::nominalPortAxis(arm.T_world_base, arm.trocar.p_world_fulcrum);
      } catch (const InvalidInput& e) {
        doc.fail(tr, tp + ".axis", e.what());
      }
    }
    if (const Json* home = JsonDocument::find(a, "home")) {
      arm.home.robot = detail::system_file::vector6(doc, *home, path + ".home");
      if (!arm.robot.limits.contains(arm.home.robot)) doc.fail(*home, path + ".home", "outside the robot's joint limits");
    }
    // Construct once so that geometry errors surface here, named after the arm.
    try {
      (void)kinematics::Arm<double>(arm.T_world_base, arm.robot.geometry, arm.robot.limits, arm.T_flange_mount, arm.instrument,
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
inline kinematics::SystemConfig loadSystemConfig(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InvalidInput(path, "cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseSystemConfig(ss.str(), path);
}

/// Writes a configuration as JSON text that `parseSystemConfig` reads back.
inline std::string toJson(const kinematics::SystemConfig& config) {
  nlohmann::json arms = nlohmann::json::array();
  for (const kinematics::ArmConfig& a : config.arms) {
    const Eigen::Vector3d f = a.trocar.p_world_fulcrum;
    nlohmann::json j = {
        {"name", a.name},
        {"robot", detail::system_file::robotJson(a.robot)},
        {"home", detail::system_file::array6(a.home.robot)},
        {"tool", a.tool == kinematics::ToolKind::kEndoscope ? "endoscope" : "instrument"},
        {"base", poseJson(a.T_world_base, PoseRotation::kRollPitchYawDegrees)},
        {"mount", poseJson(a.T_flange_mount, PoseRotation::kRollPitchYawDegrees)},
        {"trocar", {{"fulcrum", {f.x(), f.y(), f.z()}}, {"min_depth", a.trocar.min_depth},
                    {"min_outside", a.trocar.min_outside},
                    {"axis", {a.port_axis.x(), a.port_axis.y(), a.port_axis.z()}}}}};
    if (a.tool == kinematics::ToolKind::kInstrument) {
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

}  // namespace fulcrum::io
