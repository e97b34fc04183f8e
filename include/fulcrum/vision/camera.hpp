/// @file
/// `PinholeCamera`: pinhole intrinsics with radial-tangential (Brown–Conrady) distortion — project,
/// distort, and iterative undistortion with a convergence status.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "fulcrum/core/finite.hpp"
#include "fulcrum/core/rotation.hpp"
#include "fulcrum/core/status.hpp"

namespace fulcrum::vision {

/// 2-vector (pixel or normalised image coordinates).
template <class Scalar>
using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
using core::Vector3;

/// A pinhole camera with the OpenCV / ROS `plumb_bob` distortion model (k1, k2, p1, p2, k3).
/// Normalised coordinates (x, y) = (X/Z, Y/Z) of a point in the camera frame (z forward) map to the
/// distorted (x_d, y_d) and then to pixels u = fx·x_d + cx, v = fy·y_d + cy.
template <class Scalar>
struct PinholeCamera {
  Scalar fx = 800;  ///< focal length along x [px]
  Scalar fy = 800;  ///< focal length along y [px]
  Scalar cx = 320;  ///< principal point x [px]
  Scalar cy = 240;  ///< principal point y [px]
  Scalar k1 = 0;    ///< radial distortion, r²
  Scalar k2 = 0;    ///< radial distortion, r⁴
  Scalar p1 = 0;    ///< tangential distortion
  Scalar p2 = 0;    ///< tangential distortion
  Scalar k3 = 0;    ///< radial distortion, r⁶
  int width = 640;   ///< image width [px]
  int height = 480;  ///< image height [px]

  /// Normalised distorted coordinates of undistorted normalised coordinates.
  [[nodiscard]] Vector2<Scalar> distort(const Vector2<Scalar>& x) const noexcept {
    const Scalar r2 = x.squaredNorm();
    const Scalar radial = Scalar(1) + r2 * (k1 + r2 * (k2 + r2 * k3));
    const Scalar xy = x.x() * x.y();
    return {x.x() * radial + Scalar(2) * p1 * xy + p2 * (r2 + Scalar(2) * x.x() * x.x()),
            x.y() * radial + p1 * (r2 + Scalar(2) * x.y() * x.y()) + Scalar(2) * p2 * xy};
  }

  /// Pixel of a point in the camera frame.
  /// @param p_cam point [m], camera frame
  /// @param[out] pixel [px]; untouched unless `kOk` or `kOutOfRange`
  /// @return `kInvalidArgument` for a point at or behind the camera (z ≤ 0), `kNonFiniteInput`,
  ///         `kOutOfRange` when the pixel lies outside the image (the pixel is still written)
  [[nodiscard]] Status project(const Vector3<Scalar>& p_cam, Vector2<Scalar>& pixel) const noexcept {
    if (!core::allFinite(p_cam)) return Status::kNonFiniteInput;
    if (!(p_cam.z() > Scalar(0))) return Status::kInvalidArgument;
    const Vector2<Scalar> d = distort(Vector2<Scalar>(p_cam.x() / p_cam.z(), p_cam.y() / p_cam.z()));
    pixel << fx * d.x() + cx, fy * d.y() + cy;
    return inImage(pixel) ? Status::kOk : Status::kOutOfRange;
  }

  /// True if the pixel lies inside the image.
  [[nodiscard]] bool inImage(const Vector2<Scalar>& pixel) const noexcept {
    return pixel.x() >= Scalar(0) && pixel.y() >= Scalar(0) && pixel.x() <= Scalar(width - 1) &&
           pixel.y() <= Scalar(height - 1);
  }

  /// Undistorted normalised coordinates of a pixel: Newton iterations on the distortion model.
  /// @param pixel [px]
  /// @param[out] x normalised coordinates; untouched unless `kOk`
  /// @param tolerance on the distorted coordinates
  /// @param max_iterations iteration budget
  /// @return `kNotConverged` if the tolerance was not met, `kNonFiniteInput`
  [[nodiscard]] Status normalize(const Vector2<Scalar>& pixel, Vector2<Scalar>& x,
                                 Scalar tolerance = Scalar(1e-14), int max_iterations = 20) const noexcept {
    if (!core::allFinite(pixel)) return Status::kNonFiniteInput;
    const Vector2<Scalar> xd((pixel.x() - cx) / fx, (pixel.y() - cy) / fy);
    Vector2<Scalar> u = xd;
    for (int it = 0; it < max_iterations; ++it) {
      const Vector2<Scalar> r = distort(u) - xd;
      if (r.norm() <= tolerance * (Scalar(1) + xd.norm())) {
        x = u;
        return Status::kOk;
      }
      // Newton step with the analytic Jacobian of the distortion.
      const Scalar r2 = u.squaredNorm();
      const Scalar radial = Scalar(1) + r2 * (k1 + r2 * (k2 + r2 * k3));
      const Scalar dradial = k1 + r2 * (Scalar(2) * k2 + Scalar(3) * r2 * k3);  // d radial / d r2
      Eigen::Matrix<Scalar, 2, 2> J;
      J(0, 0) = radial + Scalar(2) * u.x() * u.x() * dradial + Scalar(2) * p1 * u.y() + Scalar(6) * p2 * u.x();
      J(0, 1) = Scalar(2) * u.x() * u.y() * dradial + Scalar(2) * p1 * u.x() + Scalar(2) * p2 * u.y();
      J(1, 0) = Scalar(2) * u.x() * u.y() * dradial + Scalar(2) * p1 * u.x() + Scalar(2) * p2 * u.y();
      J(1, 1) = radial + Scalar(2) * u.y() * u.y() * dradial + Scalar(6) * p1 * u.y() + Scalar(2) * p2 * u.x();
      const Scalar det = J.determinant();
      if (!(std::abs(det) > Scalar(1e-12))) return Status::kNotConverged;
      u -= J.inverse() * r;
    }
    return Status::kNotConverged;
  }
};

using PinholeCamerad = PinholeCamera<double>;  ///< `double` camera.

}  // namespace fulcrum::vision
