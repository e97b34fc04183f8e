/// @file
/// `SystemConfig`: the four-arm ceiling gantry of [Paper] §2 — base poses, robots, instruments,
/// trocars, and which arm holds the endoscope — with a JSON file format and a default layout.
#pragma once

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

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

/// One arm of the system, as configured.
struct ArmConfig {
  std::string name;                                        ///< unique name ("left", "endoscope", …)
  std::string robot = "rv6sl";                             ///< parameter set, see `robotByName`
  Isometry3<double> T_world_base = Isometry3<double>::Identity();   ///< base pose on the gantry
  Isometry3<double> T_flange_mount = Isometry3<double>::Identity();  ///< instrument mount on the flange
  ToolKind tool = ToolKind::kInstrument;                   ///< what the arm carries
  InstrumentParameters<double> instrument{};               ///< instrument (or endoscope shaft) geometry
  Trocar<double> trocar{};                                 ///< the port this arm's tool passes through
};

/// Robot parameters and limits for a name: "rv6sl", "rv6s" (Mitsubishi limits), "irb2400",
/// "kr6r700", "tx40", "r2000ib" (generic test limits).
/// @throws InvalidInput for an unknown name
inline void robotByName(const std::string& name, OpwParameters<double>& params, JointLimits<double, 6>& limits) {
  if (name == "rv6sl") {
    params = makeRv6sl<double>();
    limits = makeRv6slLimits<double>();
  } else if (name == "rv6s") {
    params = makeRv6s<double>();
    limits = makeRv6slLimits<double>();
  } else if (name == "irb2400") {
    params = makeIrb2400<double>();
    limits = makeGenericLimits<double>();
  } else if (name == "kr6r700") {
    params = makeKr6R700<double>();
    limits = makeGenericLimits<double>();
  } else if (name == "tx40") {
    params = makeTx40<double>();
    limits = makeGenericLimits<double>();
  } else if (name == "r2000ib") {
    params = makeR2000ib<double>();
    limits = makeGenericLimits<double>();
  } else {
    throw InvalidInput("robot '" + name + "'",
                       "unknown robot (known: rv6sl, rv6s, irb2400, kr6r700, tx40, r2000ib)");
  }
}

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
    OpwParameters<double> p;
    JointLimits<double, 6> l;
    robotByName(arms[i].robot, p, l);
    return Arm<double>(arms[i].T_world_base, p, l, arms[i].T_flange_mount, arms[i].instrument, arms[i].trocar,
                       options);
  }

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
                                 Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix();
      a.T_world_base.translation() << s.bx, s.by, 1.2;
      a.trocar.p_world_fulcrum << s.fx, s.fy, 0.0;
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

inline std::string lineColumnOf(const std::string& text, std::size_t byte) {
  std::size_t line = 1, col = 1;
  for (std::size_t i = 0; i < byte && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return std::to_string(line) + ":" + std::to_string(col);
}

inline const nlohmann::json& member(const nlohmann::json& j, const char* key, const std::string& path) {
  if (!j.is_object()) throw InvalidInput(path, "expected an object");
  const auto it = j.find(key);
  if (it == j.end()) throw InvalidInput(path + "." + key, "missing");
  return *it;
}

inline double number(const nlohmann::json& j, const std::string& path) {
  if (!j.is_number()) throw InvalidInput(path, "expected a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw InvalidInput(path, "not finite");
  return v;
}

inline double numberOr(const nlohmann::json& j, const char* key, double fallback, const std::string& path) {
  const auto it = j.find(key);
  return it == j.end() ? fallback : number(*it, path + "." + key);
}

inline Eigen::Vector3d vector3(const nlohmann::json& j, const std::string& path) {
  if (!j.is_array() || j.size() != 3) throw InvalidInput(path, "expected an array of 3 numbers");
  return {number(j[0], path + "[0]"), number(j[1], path + "[1]"), number(j[2], path + "[2]")};
}

inline Isometry3<double> pose(const nlohmann::json& j, const std::string& path) {
  Isometry3<double> T = Isometry3<double>::Identity();
  T.translation() = vector3(member(j, "position", path), path + ".position");
  const auto it = j.find("rpy_deg");
  if (it != j.end()) {
    const Eigen::Vector3d rpy = vector3(*it, path + ".rpy_deg") * (M_PI / 180.0);
    T.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
  }
  return T;
}

inline nlohmann::json poseJson(const Isometry3<double>& T) {
  const Eigen::Matrix3d R = T.linear();
  // R = Rz(y)·Ry(p)·Rx(r)
  const double p = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double r = std::atan2(R(2, 1), R(2, 2));
  const double y = std::atan2(R(1, 0), R(0, 0));
  const Eigen::Vector3d t = T.translation();
  return {{"position", {t.x(), t.y(), t.z()}}, {"rpy_deg", {r * 180 / M_PI, p * 180 / M_PI, y * 180 / M_PI}}};
}

}  // namespace detail

/// Reads a system configuration from JSON text (format in docs/kinematics.md).
/// @param text the JSON document
/// @param source a name for messages (the file name)
/// @throws InvalidInput naming the source and line:column for syntax errors, the JSON path
///         ("arms[2].trocar.fulcrum") for content errors; nothing is returned half-built
inline SystemConfig parseSystemConfig(const std::string& text, const std::string& source = "<string>") {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InvalidInput(source + ":" + detail::lineColumnOf(text, e.byte == 0 ? 0 : e.byte - 1),
                       std::string("JSON syntax error: ") + e.what());
  }
  const std::string root = source;
  if (!doc.is_object()) throw InvalidInput(root, "expected a JSON object");
  const auto fmt = doc.find("format");
  if (fmt == doc.end() || !fmt->is_string() || fmt->get<std::string>() != "fulcrum-system") {
    throw InvalidInput(root + ": format", "expected \"fulcrum-system\"");
  }
  const auto ver = doc.find("version");
  if (ver == doc.end() || !ver->is_number_integer() || ver->get<int>() != 1) {
    throw InvalidInput(root + ": version", "expected 1");
  }
  const nlohmann::json& arms = detail::member(doc, "arms", root + ":");
  if (!arms.is_array() || arms.empty()) throw InvalidInput(root + ": arms", "expected a non-empty array");
  SystemConfig config;
  for (std::size_t i = 0; i < arms.size(); ++i) {
    const std::string path = root + ": arms[" + std::to_string(i) + "]";
    const nlohmann::json& a = arms[i];
    ArmConfig arm;
    const nlohmann::json& name = detail::member(a, "name", path);
    if (!name.is_string() || name.get<std::string>().empty()) throw InvalidInput(path + ".name", "expected a name");
    arm.name = name.get<std::string>();
    for (const ArmConfig& other : config.arms) {
      if (other.name == arm.name) throw InvalidInput(path + ".name", "duplicate arm name '" + arm.name + "'");
    }
    if (a.contains("robot")) {
      if (!a["robot"].is_string()) throw InvalidInput(path + ".robot", "expected a string");
      arm.robot = a["robot"].get<std::string>();
    }
    OpwParameters<double> p;
    JointLimits<double, 6> l;
    try {
      robotByName(arm.robot, p, l);
    } catch (const InvalidInput& e) {
      throw InvalidInput(path + ".robot", e.what());
    }
    const nlohmann::json& tool = detail::member(a, "tool", path);
    if (tool == "instrument") {
      arm.tool = ToolKind::kInstrument;
    } else if (tool == "endoscope") {
      arm.tool = ToolKind::kEndoscope;
      arm.instrument.pitch_to_yaw = 0.0;
      arm.instrument.yaw_to_tip = 0.0;
      arm.instrument.limits = JointLimits<double, 4>::fromDegrees({-260, 0, 0, 0}, {260, 0, 0, 0});
    } else {
      throw InvalidInput(path + ".tool", "expected \"instrument\" or \"endoscope\"");
    }
    arm.T_world_base = detail::pose(detail::member(a, "base", path), path + ".base");
    if (a.contains("mount")) arm.T_flange_mount = detail::pose(a["mount"], path + ".mount");
    if (a.contains("instrument")) {
      const nlohmann::json& ins = a["instrument"];
      const std::string ip = path + ".instrument";
      if (!ins.is_object()) throw InvalidInput(ip, "expected an object");
      arm.instrument.shaft_length = detail::numberOr(ins, "shaft_length", arm.instrument.shaft_length, ip);
      arm.instrument.pitch_to_yaw = detail::numberOr(ins, "pitch_to_yaw", arm.instrument.pitch_to_yaw, ip);
      arm.instrument.yaw_to_tip = detail::numberOr(ins, "yaw_to_tip", arm.instrument.yaw_to_tip, ip);
    }
    const nlohmann::json& tr = detail::member(a, "trocar", path);
    const std::string tp = path + ".trocar";
    arm.trocar.p_world_fulcrum = detail::vector3(detail::member(tr, "fulcrum", tp), tp + ".fulcrum");
    arm.trocar.min_depth = detail::numberOr(tr, "min_depth", arm.trocar.min_depth, tp);
    arm.trocar.min_outside = detail::numberOr(tr, "min_outside", arm.trocar.min_outside, tp);
    // Construct once so that geometry errors surface here, named after the arm.
    try {
      (void)Arm<double>(arm.T_world_base, p, l, arm.T_flange_mount, arm.instrument, arm.trocar);
    } catch (const InvalidInput& e) {
      throw InvalidInput(path, e.what());
    }
    config.arms.push_back(arm);
  }
  (void)config.endoscopeIndex();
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
        {"robot", a.robot},
        {"tool", a.tool == ToolKind::kEndoscope ? "endoscope" : "instrument"},
        {"base", detail::poseJson(a.T_world_base)},
        {"mount", detail::poseJson(a.T_flange_mount)},
        {"trocar", {{"fulcrum", {f.x(), f.y(), f.z()}}, {"min_depth", a.trocar.min_depth},
                    {"min_outside", a.trocar.min_outside}}}};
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
