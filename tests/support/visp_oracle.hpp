// ViSP as an outside oracle, behind plain functions: Debian 12's ViSP 3.5 headers do not compile as
// C++20 (template-id constructors), so visp_oracle.cpp is built as C++17 and includes no fulcrum header.
#pragma once

namespace fulcrum::test::visp {

/// vpFeaturePoint(x, y, Z).interaction(), row-major 2×6.
void pointInteraction(double x, double y, double Z, double L[12]);

/// vpServo EYEINHAND_CAMERA, CURRENT interaction matrix, PSEUDO_INVERSE, gain `lambda`, for n points
/// (x, y, Z) with desired (xd, yd): the camera velocity (v, ω).
void controlLaw(int n, const double* x, const double* y, const double* Z, const double* xd, const double* yd,
                double lambda, double v[6]);

}  // namespace fulcrum::test::visp
