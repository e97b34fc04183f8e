/// @file
/// Parameter factories for industrial arms in OPW form, with their joint limits.
#pragma once

#include <cmath>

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
[[nodiscard]] OpwParameters<Scalar> makeRv6sl() {
  OpwParameters<Scalar> p;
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
[[nodiscard]] OpwParameters<Scalar> makeRv6s() {
  OpwParameters<Scalar> p = makeRv6sl<Scalar>();
  p.c2 = Scalar(0.280);
  p.c3 = Scalar(0.315);
  return p;
}

/// ABB IRB 2400/10 (public OPW parameters, as in opw_kinematics' examples; offset −90° on J3).
template <class Scalar>
[[nodiscard]] OpwParameters<Scalar> makeIrb2400() {
  OpwParameters<Scalar> p;
  p.a1 = Scalar(0.100);
  p.a2 = Scalar(-0.135);
  p.c1 = Scalar(0.615);
  p.c2 = Scalar(0.705);
  p.c3 = Scalar(0.755);
  p.c4 = Scalar(0.085);
  p.offsets[2] = Scalar(-M_PI / 2);
  return p;
}

/// KUKA KR 6 R700 sixx (public OPW parameters; sign corrections on J1, J4, J6, offset −90° on J2).
template <class Scalar>
[[nodiscard]] OpwParameters<Scalar> makeKr6R700() {
  OpwParameters<Scalar> p;
  p.a1 = Scalar(0.025);
  p.a2 = Scalar(-0.035);
  p.c1 = Scalar(0.400);
  p.c2 = Scalar(0.315);
  p.c3 = Scalar(0.365);
  p.c4 = Scalar(0.080);
  p.offsets[1] = Scalar(-M_PI / 2);
  p.signs[0] = Scalar(-1);
  p.signs[3] = Scalar(-1);
  p.signs[5] = Scalar(-1);
  return p;
}

/// Stäubli TX40 (public OPW parameters; lateral offset b = 0.035 m; offset −90° on J3 as published,
/// unverified by its author).
template <class Scalar>
[[nodiscard]] OpwParameters<Scalar> makeTx40() {
  OpwParameters<Scalar> p;
  p.b = Scalar(0.035);
  p.c1 = Scalar(0.320);
  p.c2 = Scalar(0.225);
  p.c3 = Scalar(0.225);
  p.c4 = Scalar(0.065);
  p.offsets[2] = Scalar(-M_PI / 2);
  return p;
}

/// Fanuc R-2000iB/200R (public OPW parameters; offset −90° on J3 as published, unverified by its
/// author). A large arm: exercises metre-scale round trips.
template <class Scalar>
[[nodiscard]] OpwParameters<Scalar> makeR2000ib() {
  OpwParameters<Scalar> p;
  p.a1 = Scalar(0.720);
  p.a2 = Scalar(-0.225);
  p.c1 = Scalar(0.600);
  p.c2 = Scalar(1.075);
  p.c3 = Scalar(1.280);
  p.c4 = Scalar(0.235);
  p.offsets[2] = Scalar(-M_PI / 2);
  return p;
}

/// Joint limits used for the non-Mitsubishi sets in tests: approximate datasheet ranges (deg),
/// J1 ±170, J2 −90…150, J3 −120…150, J4 ±180, J5 ±120, J6 ±360. Not any vendor's exact values.
template <class Scalar>
[[nodiscard]] JointLimits<Scalar, 6> makeGenericLimits() {
  return JointLimits<Scalar, 6>::fromDegrees({-170, -90, -120, -180, -120, -360}, {170, 150, 150, 180, 120, 360});
}

}  // namespace fulcrum::kinematics
