/// @file
/// `StereoRig`: two cameras and the left-to-right extrinsics; rectification-free triangulation
/// (midpoint and linear) and reprojection error.
#pragma once

#include <cmath>

#include <Eigen/Core>
#include <Eigen/SVD>

#include "fulcrum/core/finite.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/core/twist.hpp"
#include "fulcrum/vision/camera.hpp"

namespace fulcrum::vision {

/// A calibrated stereo endoscope: left and right cameras and T_R_L, which maps left-camera
/// coordinates to right-camera coordinates.
template <class Scalar>
struct StereoRig {
  PinholeCamera<Scalar> left;   ///< left camera
  PinholeCamera<Scalar> right;  ///< right camera
  core::Isometry3<Scalar> T_R_L = core::Isometry3<Scalar>::Identity();  ///< left → right coordinates

  /// The point closest to both viewing rays (the midpoint of their common perpendicular), in the
  /// left-camera frame.
  /// @param xl, xr undistorted normalised coordinates in the left and right image
  /// @param[out] P_left [m]; untouched unless `kOk`
  /// @return `kSingular` for (nearly) parallel rays, `kInvalidArgument` for a point behind a camera
  [[nodiscard]] Status triangulateMidpoint(const Vector2<Scalar>& xl, const Vector2<Scalar>& xr,
                                           Vector3<Scalar>& P_left) const noexcept {
    if (!core::allFinite(xl, xr)) return Status::kNonFiniteInput;
    const core::Isometry3<Scalar> T_L_R = T_R_L.inverse();
    const Vector3<Scalar> o1 = Vector3<Scalar>::Zero(), d1(xl.x(), xl.y(), Scalar(1));
    const Vector3<Scalar> o2 = T_L_R.translation(), d2 = T_L_R.linear() * Vector3<Scalar>(xr.x(), xr.y(), Scalar(1));
    // Minimise ‖o1 + a d1 − (o2 + b d2)‖ over a, b.
    const Vector3<Scalar> w = o1 - o2;
    const Scalar A = d1.dot(d1), B = d1.dot(d2), C = d2.dot(d2), D = d1.dot(w), E = d2.dot(w);
    const Scalar den = A * C - B * B;
    if (!(den > Scalar(1e-14) * A * C)) return Status::kSingular;
    const Scalar a = (B * E - C * D) / den, b = (A * E - B * D) / den;
    if (!(a > Scalar(0)) || !(b > Scalar(0))) return Status::kInvalidArgument;
    P_left = Scalar(0.5) * ((o1 + a * d1) + (o2 + b * d2));
    return Status::kOk;
  }

  /// Linear (DLT) triangulation: the null vector of the 4×4 system of both projections.
  /// @param xl, xr undistorted normalised coordinates
  /// @param[out] P_left [m]; untouched unless `kOk`
  [[nodiscard]] Status triangulateLinear(const Vector2<Scalar>& xl, const Vector2<Scalar>& xr,
                                         Vector3<Scalar>& P_left) const noexcept {
    if (!core::allFinite(xl, xr)) return Status::kNonFiniteInput;
    Eigen::Matrix<Scalar, 3, 4> P1 = Eigen::Matrix<Scalar, 3, 4>::Zero(), P2;
    P1.template leftCols<3>().setIdentity();
    P2 << T_R_L.linear(), T_R_L.translation();
    Eigen::Matrix<Scalar, 4, 4> A;
    A.row(0) = xl.x() * P1.row(2) - P1.row(0);
    A.row(1) = xl.y() * P1.row(2) - P1.row(1);
    A.row(2) = xr.x() * P2.row(2) - P2.row(0);
    A.row(3) = xr.y() * P2.row(2) - P2.row(1);
    const Eigen::JacobiSVD<Eigen::Matrix<Scalar, 4, 4>> svd(A, Eigen::ComputeFullV);
    const Eigen::Matrix<Scalar, 4, 1> X = svd.matrixV().col(3);
    if (!(std::abs(X(3)) > Scalar(1e-12) * X.template head<3>().norm())) return Status::kSingular;
    const Vector3<Scalar> P = X.template head<3>() / X(3);
    if (!(P.z() > Scalar(0))) return Status::kInvalidArgument;
    P_left = P;
    return Status::kOk;
  }

  /// RMS reprojection error of a left-camera point against two measured pixels [px].
  [[nodiscard]] Status reprojectionError(const Vector3<Scalar>& P_left, const Vector2<Scalar>& pixel_l,
                                         const Vector2<Scalar>& pixel_r, Scalar& rms) const noexcept {
    Vector2<Scalar> ul, ur;
    Status s = left.project(P_left, ul);
    if (s != Status::kOk && s != Status::kOutOfRange) return s;
    s = right.project(Vector3<Scalar>(T_R_L * P_left), ur);
    if (s != Status::kOk && s != Status::kOutOfRange) return s;
    rms = std::sqrt(Scalar(0.5) * ((ul - pixel_l).squaredNorm() + (ur - pixel_r).squaredNorm()));
    return Status::kOk;
  }
};

using StereoRigd = StereoRig<double>;  ///< `double` stereo rig.

}  // namespace fulcrum::vision
