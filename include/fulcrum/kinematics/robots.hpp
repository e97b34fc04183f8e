/// @file
/// The robot models: parameter factories for industrial arms in OPW form with their joint limits,
/// and `RobotModel` — the one description of an arm (geometry, limits, rated speeds, home,
/// provenance) that the system configuration, the MXT client and the simulated controller share.
#pragma once

#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <string_view>

#include "fulcrum/core/invalid_input.hpp"

#include "fulcrum/kinematics/joint_limits.hpp"
#include "fulcrum/kinematics/opw.hpp"

namespace fulcrum::kinematics {

/// Mitsubishi RV-6SL, the arm of the paper's four-arm system [Paper] §2.
///
/// a1 = 0.085, a2 = −0.100, b = 0, c1 = 0.350, c2 = 0.380, c3 = 0.425, c4 = 0.085 m, zero offsets,
/// all signs +1 (joint zero = arm straight up). Source: DESIGN.md, from the RV-6SL's published
/// dimensions (shoulder height 350, shoulder offset 85, upper arm 380, elbow offset 100, forearm 425,
/// flange 85 mm). Checked against the standard DH table of the RV-6SL in the tests (same FK to 1e-12).
/// Not validated on a physical arm here.
template <class Scalar>
[[nodiscard]] OpwParams<Scalar> makeRv6sl() {
  OpwParams<Scalar> p;
  p.a1 = Scalar(0.085);
  p.a2 = Scalar(-0.100);
  p.b = Scalar(0);
  p.c1 = Scalar(0.350);
  p.c2 = Scalar(0.380);
  p.c3 = Scalar(0.425);
  p.c4 = Scalar(0.085);
  return p;
}

/// RV-6SL joint limits [Paper]'s arm (deg): J1 ±170, J2 −92…135, J3 −129…166, J4 ±160, J5 ±120,
/// J6 ±360. Source: DESIGN.md (Mitsubishi's RV-6S series specification).
template <class Scalar>
[[nodiscard]] JointLimits<Scalar, 6> makeRv6slLimits() {
  return JointLimits<Scalar, 6>::fromDegrees({-170, -92, -129, -160, -120, -360},
                                             {170, 135, 166, 160, 120, 360});
}

/// Mitsubishi RV-6S, the shorter sibling of the RV-6SL: the same base, shoulder, elbow offset and
/// flange, with a 280 mm upper arm and a 315 mm forearm (Mitsubishi's RV-6S series arm lengths).
/// Not validated against a controller; the limits are taken equal to the RV-6SL's.
template <class Scalar>
[[nodiscard]] OpwParams<Scalar> makeRv6s() {
  OpwParams<Scalar> p = makeRv6sl<Scalar>();
  p.c2 = Scalar(0.280);
  p.c3 = Scalar(0.315);
  return p;
}

/// ABB IRB 2400/10 (public OPW parameters, as in opw_kinematics' examples; offset −90° on J3).
template <class Scalar>
[[nodiscard]] OpwParams<Scalar> makeIrb2400() {
  OpwParams<Scalar> p;
  p.a1 = Scalar(0.100);
  p.a2 = Scalar(-0.135);
  p.c1 = Scalar(0.615);
  p.c2 = Scalar(0.705);
  p.c3 = Scalar(0.755);
  p.c4 = Scalar(0.085);
  p.offsets[2] = Scalar(-std::numbers::pi / 2);
  return p;
}

/// KUKA KR 6 R700 sixx (public OPW parameters; sign corrections on J1, J4, J6, offset −90° on J2).
template <class Scalar>
[[nodiscard]] OpwParams<Scalar> makeKr6R700() {
  OpwParams<Scalar> p;
  p.a1 = Scalar(0.025);
  p.a2 = Scalar(-0.035);
  p.c1 = Scalar(0.400);
  p.c2 = Scalar(0.315);
  p.c3 = Scalar(0.365);
  p.c4 = Scalar(0.080);
  p.offsets[1] = Scalar(-std::numbers::pi / 2);
  p.signs[0] = Scalar(-1);
  p.signs[3] = Scalar(-1);
  p.signs[5] = Scalar(-1);
  return p;
}

/// Stäubli TX40 (public OPW parameters; lateral offset b = 0.035 m; offset −90° on J3 as published,
/// unverified by its author).
template <class Scalar>
[[nodiscard]] OpwParams<Scalar> makeTx40() {
  OpwParams<Scalar> p;
  p.b = Scalar(0.035);
  p.c1 = Scalar(0.320);
  p.c2 = Scalar(0.225);
  p.c3 = Scalar(0.225);
  p.c4 = Scalar(0.065);
  p.offsets[2] = Scalar(-std::numbers::pi / 2);
  return p;
}

/// Fanuc R-2000iB/200R (public OPW parameters; offset −90° on J3 as published, unverified by its
/// author). A large arm: exercises metre-scale round trips.
template <class Scalar>
[[nodiscard]] OpwParams<Scalar> makeR2000ib() {
  OpwParams<Scalar> p;
  p.a1 = Scalar(0.720);
  p.a2 = Scalar(-0.225);
  p.c1 = Scalar(0.600);
  p.c2 = Scalar(1.075);
  p.c3 = Scalar(1.280);
  p.c4 = Scalar(0.235);
  p.offsets[2] = Scalar(-std::numbers::pi / 2);
  return p;
}

/// Joint limits used for the non-Mitsubishi sets in tests: approximate datasheet ranges (deg),
/// J1 ±170, J2 −90…150, J3 −120…150, J4 ±180, J5 ±120, J6 ±360. Not any vendor's exact values.
template <class Scalar>
[[nodiscard]] JointLimits<Scalar, 6> makeGenericLimits() {
  return JointLimits<Scalar, 6>::fromDegrees({-170, -90, -120, -180, -120, -360}, {170, 150, 150, 180, 120, 360});
}

/// Rated joint speeds of the RV-6SL [rad/s]: J1 401, J2 321, J3 337, J4 352, J5 450, J6 660 °/s
/// (Mitsubishi RV-6S series specification, RV-6SL column). Check them against the arm's own manual
/// before connecting hardware (docs/system.md).
template <class Scalar>
[[nodiscard]] JointVector<Scalar> makeRv6slRatedSpeed() {
  return (JointVector<Scalar>() << 401, 321, 337, 352, 450, 660).finished() * Scalar(std::numbers::pi / 180.0);
}

/// The MELFA controllers' home posture: J3 = J5 = 90°, the others 0 (structural flags 7) [rad].
template <class Scalar>
[[nodiscard]] JointVector<Scalar> makeMelfaHome() {
  return (JointVector<Scalar>() << 0, 0, Scalar(std::numbers::pi / 2), 0, Scalar(std::numbers::pi / 2), 0).finished();
}

/// Joint speeds used for the non-Mitsubishi sets: 180 °/s on J1–J3, 360 °/s on J4–J6. Not any
/// vendor's values (as `makeGenericLimits`).
template <class Scalar>
[[nodiscard]] JointVector<Scalar> makeGenericRatedSpeed() {
  return (JointVector<Scalar>() << 180, 180, 180, 360, 360, 360).finished() * Scalar(std::numbers::pi / 180.0);
}

/// One industrial arm, as every part of fulcrum that needs it sees it: the kinematics (`Arm`), the
/// system configuration (`ArmConfig::robot`), the MXT client's target checks and the simulated
/// controller. A calibrated arm is a `RobotModel` with measured numbers (a system file may give them
/// instead of a name, docs/kinematics.md).
struct RobotModel {
  std::string name;                      ///< "rv6sl", …; a calibrated arm keeps its family's name or its own
  OpwParams<double> geometry{};      ///< the OPW parameters [m, rad]
  JointLimits<double, 6> limits = makeGenericLimits<double>();  ///< joint limits [rad]
  JointVector<double> rated_speed = JointVector<double>::Zero();  ///< rated joint speeds, all > 0 [rad/s]
  /// The controller's home posture [rad] (MELFA: J3 = J5 = 90°, the others 0, structural flags 7);
  /// where a real arm parks, not the seed a scene starts from (that is `ArmConfig::home`).
  JointVector<double> home = JointVector<double>::Zero();
  std::string provenance;  ///< where the numbers come from

  /// Bit-for-bit equality of every number and the name (provenance ignored).
  [[nodiscard]] bool sameNumbers(const RobotModel& o) const noexcept {
    return name == o.name && geometry.a1 == o.geometry.a1 && geometry.a2 == o.geometry.a2 && geometry.b == o.geometry.b &&
           geometry.c1 == o.geometry.c1 && geometry.c2 == o.geometry.c2 && geometry.c3 == o.geometry.c3 &&
           geometry.c4 == o.geometry.c4 && geometry.offsets == o.geometry.offsets && geometry.signs == o.geometry.signs &&
           limits.lower == o.limits.lower && limits.upper == o.limits.upper && rated_speed == o.rated_speed &&
           home == o.home;
  }
};

/// Checks a robot model at setup time: the geometry (`validate(OpwParams)`), ordered finite limits,
/// finite positive rated speeds, a finite home inside the limits.
/// @throws InvalidInput naming the field ("RobotModel 'rv6sl' rated_speed J3")
inline void validate(const RobotModel& m) {
  const std::string who = "RobotModel '" + core::excerpt(m.name) + "'";
  if (m.name.empty()) throw InvalidInput("RobotModel.name", "must not be empty");
  try {
    validate(m.geometry);
  } catch (const InvalidInput& e) {
    throw InvalidInput(who + " geometry", e.what());
  }
  for (int i = 0; i < 6; ++i) {
    const std::string j = " J" + std::to_string(i + 1);
    if (!(std::isfinite(m.limits.lower(i)) && std::isfinite(m.limits.upper(i)) && m.limits.lower(i) < m.limits.upper(i)))
      throw InvalidInput(who + " limits" + j, "needs finite lower < upper");
    if (!(std::isfinite(m.rated_speed(i)) && m.rated_speed(i) > 0))
      throw InvalidInput(who + " rated_speed" + j, "must be finite and > 0");
    if (!(m.home(i) >= m.limits.lower(i) && m.home(i) <= m.limits.upper(i)))
      throw InvalidInput(who + " home" + j, "must be finite and within the limits");
  }
}

/// The names `robotModel` knows, in the order the docs list them.
inline constexpr std::array<std::string_view, 6> kKnownRobots = {"rv6sl", "rv6s", "irb2400", "kr6r700", "tx40",
                                                                 "r2000ib"};

/// "rv6sl, rv6s, …": the known names for messages.
[[nodiscard]] inline std::string knownRobotNames() {
  std::string known;
  for (std::string_view k : kKnownRobots) known += (known.empty() ? "" : ", ") + std::string(k);
  return known;
}

/// True for a name `robotModel` knows.
/// @param name a robot's name
[[nodiscard]] inline bool isKnownRobot(std::string_view name) noexcept {
  for (std::string_view k : kKnownRobots)
    if (k == name) return true;
  return false;
}

/// The robot model of a name: "rv6sl" and "rv6s" (Mitsubishi limits and RV-6SL speeds, MELFA home),
/// "irb2400", "kr6r700", "tx40", "r2000ib" (public OPW geometry, generic test limits and speeds, home
/// at zero).
/// @param name one of `kKnownRobots`
/// @throws InvalidInput for an unknown name, listing the known ones
[[nodiscard]] inline RobotModel robotModel(std::string_view name) {
  RobotModel m;
  m.name = std::string(name);
  m.limits = makeGenericLimits<double>();
  m.rated_speed = makeGenericRatedSpeed<double>();
  m.provenance = "public OPW parameters (opw_kinematics' examples); generic limits and speeds, not the vendor's";
  if (name == "rv6sl" || name == "rv6s") {
    m.geometry = name == "rv6sl" ? makeRv6sl<double>() : makeRv6s<double>();
    m.limits = makeRv6slLimits<double>();
    m.rated_speed = makeRv6slRatedSpeed<double>();
    m.home = makeMelfaHome<double>();
    m.provenance = name == "rv6sl" ? "Mitsubishi RV-6S series specification (RV-6SL column); not measured on an arm"
                                   : "RV-6SL with the RV-6S arm lengths; limits and speeds taken from the RV-6SL";
  } else if (name == "irb2400") {
    m.geometry = makeIrb2400<double>();
  } else if (name == "kr6r700") {
    m.geometry = makeKr6R700<double>();
  } else if (name == "tx40") {
    m.geometry = makeTx40<double>();
  } else if (name == "r2000ib") {
    m.geometry = makeR2000ib<double>();
  } else {
    throw InvalidInput("robot '" + core::excerpt(name) + "'", "unknown robot (known: " + knownRobotNames() + ")");
  }
  return m;
}

}  // namespace fulcrum::kinematics
