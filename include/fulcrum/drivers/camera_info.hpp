/// @file
/// The stereo endoscope's calibration ([Paper] §3.2): two files in the ROS `camera_info` YAML
/// convention (as written by ROS' camera_calibration: image_width, image_height, camera_name,
/// camera_matrix, distortion_model, distortion_coefficients, rectification_matrix,
/// projection_matrix; each matrix as rows, cols, data) and the extrinsics, loaded into the vision
/// module's `StereoRig`. The extrinsics come from an optional third file (`rotation` 3×3 and
/// `translation` 3×1 [m]: right-camera coordinates of a left-camera point, X_r = R·X_l + t) or,
/// without it, from the rectified pair ROS writes: X_r = R_rᵀ(R_l·X_l − (B, 0, 0)) with the baseline
/// B = −P_r(0,3)/P_r(0,0). Setup code: every error names the file and the field.
#pragma once

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/vision/camera.hpp"
#include "fulcrum/vision/stereo.hpp"

namespace fulcrum::drivers {

/// One camera's calibration file.
struct CameraInfo {
  std::string name;                                             ///< camera_name
  vision::PinholeCamera<double> camera;                         ///< intrinsics and plumb_bob distortion
  Eigen::Matrix3d rectification = Eigen::Matrix3d::Identity();  ///< rectification_matrix R
  Eigen::Matrix<double, 3, 4> projection = Eigen::Matrix<double, 3, 4>::Zero();  ///< projection_matrix P
};

/// The largest image width or height a calibration file may give [px].
inline constexpr int kMaxImageSize = 65536;

namespace detail {

// A key that appears twice in one map (yaml-cpp keeps the first silently). Iterative; the depth is
// bounded by yaml-cpp's own parser limit.
inline void checkDuplicateKeys(const YAML::Node& root, const std::string& path) {
  std::vector<YAML::Node> todo{root};
  while (!todo.empty()) {
    const YAML::Node n = todo.back();
    todo.pop_back();
    if (n.IsMap()) {
      std::set<std::string> keys;
      for (const auto& kv : n) {
        const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : std::string("<non-scalar key>");
        if (!keys.insert(k).second) {
          throw InvalidInput(path + ":" + std::to_string(kv.first.Mark().line + 1),
                             "duplicate key '" + core::excerpt(k) + "'");
        }
        todo.push_back(kv.second);
      }
    } else if (n.IsSequence()) {
      for (const auto& v : n) todo.push_back(v);
    }
  }
}

inline YAML::Node parseYaml(const std::string& text, const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {
    throw InvalidInput(path + ":" + std::to_string(e.mark.line + 1),
                       "nested too deeply for a calibration file (yaml-cpp's limit)");
  } catch (const YAML::Exception& e) {
    const std::string at = e.mark.is_null() ? path : path + ":" + std::to_string(e.mark.line + 1);
    throw InvalidInput(at, "is not valid YAML: " + core::excerpt(e.msg, 160));
  }
  checkDuplicateKeys(root, path);
  return root;
}

inline YAML::Node loadYaml(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InvalidInput(path, "cannot be opened");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseYaml(ss.str(), path);
}

inline Eigen::MatrixXd yamlMatrix(const YAML::Node& root, const std::string& path, const char* key, int rows,
                                  int cols) {
  const std::string where = path + ": " + key;
  const YAML::Node m = root[key];
  if (!m || !m.IsMap()) throw InvalidInput(where, "is missing (a map with rows, cols, data)");
  try {
    if (!m["rows"] || !m["cols"] || !m["data"]) throw InvalidInput(where, "needs rows, cols and data");
    const int r = m["rows"].as<int>(), c = m["cols"].as<int>();
    if (r != rows || c != cols) {
      throw InvalidInput(where, "must be " + std::to_string(rows) + "×" + std::to_string(cols) + ", is " +
                                    std::to_string(r) + "×" + std::to_string(c));
    }
    const YAML::Node d = m["data"];
    if (!d.IsSequence() || static_cast<int>(d.size()) != rows * cols) {
      throw InvalidInput(where + ".data", "must hold " + std::to_string(rows * cols) + " numbers");
    }
    Eigen::MatrixXd out(rows, cols);
    for (int i = 0; i < rows * cols; ++i) {
      const double v = d[static_cast<std::size_t>(i)].as<double>();
      if (!std::isfinite(v)) throw InvalidInput(where + ".data", "holds a non-finite number");
      out(i / cols, i % cols) = v;
    }
    return out;
  } catch (const YAML::Exception& e) {
    throw InvalidInput(where, "holds a value that is not a number: " + core::excerpt(e.msg, 160));
  }
}

inline void checkRotation(const Eigen::Matrix3d& R, const std::string& where) {
  if (!((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6 && R.determinant() > 0))
    throw InvalidInput(where, "is not a rotation");
}

}  // namespace detail

/// Reads one ROS camera_info YAML document.
/// @param text the document
/// @param path the file's name for messages
/// @return the calibration
/// @throws InvalidInput naming the file and field: YAML syntax (with its line),
///         nesting past yaml-cpp's limit, a duplicate key, a missing key, wrong matrix shape or
///         count, non-numbers, a distortion model other than plumb_bob (5 coefficients), a size
///         outside [1, `kMaxImageSize`], non-positive focal lengths, a camera matrix with skew or a
///         third row other than (0 0 1), a principal point more than an image size outside the
///         image, a non-rotation R
[[nodiscard]] inline CameraInfo parseCameraInfo(const std::string& text, const std::string& path) {
  const YAML::Node root = detail::parseYaml(text, path);
  if (!root.IsMap()) throw InvalidInput(path, "is not a camera_info map");
  CameraInfo info;
  try {
    if (!root["image_width"] || !root["image_height"])
      throw InvalidInput(path, "needs image_width and image_height");
    info.camera.width = root["image_width"].as<int>();
    info.camera.height = root["image_height"].as<int>();
    if (root["camera_name"]) info.name = root["camera_name"].as<std::string>();
    const std::string model = root["distortion_model"] ? root["distortion_model"].as<std::string>() : "";
    if (model != "plumb_bob") {
      throw InvalidInput(path + ": distortion_model", "'" + core::excerpt(model) + "' is not supported (plumb_bob only)");
    }
  } catch (const YAML::Exception& e) {
    throw InvalidInput(path, "holds a field of the wrong type: " + core::excerpt(e.msg, 160));
  }
  if (info.camera.width <= 0 || info.camera.width > kMaxImageSize)
    throw InvalidInput(path + ": image_width", "must be in [1, " + std::to_string(kMaxImageSize) + "]");
  if (info.camera.height <= 0 || info.camera.height > kMaxImageSize)
    throw InvalidInput(path + ": image_height", "must be in [1, " + std::to_string(kMaxImageSize) + "]");
  const Eigen::MatrixXd K = detail::yamlMatrix(root, path, "camera_matrix", 3, 3);
  const Eigen::MatrixXd D = detail::yamlMatrix(root, path, "distortion_coefficients", 1, 5);
  info.rectification = detail::yamlMatrix(root, path, "rectification_matrix", 3, 3);
  info.projection = detail::yamlMatrix(root, path, "projection_matrix", 3, 4);
  if (!(K(0, 0) > 0 && K(1, 1) > 0))
    throw InvalidInput(path + ": camera_matrix", "needs positive focal lengths");
  // K = [fx 0 cx; 0 fy cy; 0 0 1]: the pinhole model has no skew, and the principal point lies
  // within an image's size of the image.
  if (K(0, 1) != 0.0 || K(1, 0) != 0.0 || K(2, 0) != 0.0 || K(2, 1) != 0.0 || K(2, 2) != 1.0)
    throw InvalidInput(path + ": camera_matrix", "must be [fx 0 cx; 0 fy cy; 0 0 1] (no skew)");
  const double w = info.camera.width, h = info.camera.height;
  if (!(K(0, 2) >= -w && K(0, 2) <= 2 * w && K(1, 2) >= -h && K(1, 2) <= 2 * h))
    throw InvalidInput(path + ": camera_matrix", "principal point more than an image size outside the image");
  detail::checkRotation(info.rectification, path + ": rectification_matrix");
  info.camera.fx = K(0, 0);
  info.camera.fy = K(1, 1);
  info.camera.cx = K(0, 2);
  info.camera.cy = K(1, 2);
  info.camera.k1 = D(0, 0);
  info.camera.k2 = D(0, 1);
  info.camera.p1 = D(0, 2);
  info.camera.p2 = D(0, 3);
  info.camera.k3 = D(0, 4);
  return info;
}

/// Loads one ROS camera_info YAML file (see `parseCameraInfo`).
/// @param path the file
/// @throws InvalidInput when the file cannot be read, or as `parseCameraInfo`
[[nodiscard]] inline CameraInfo loadCameraInfo(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InvalidInput(path, "cannot be opened");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseCameraInfo(ss.str(), path);
}

/// Loads a stereo calibration: two camera_info files and, optionally, an extrinsics file.
/// @param left_path the left camera's file
/// @param right_path the right camera's file
/// @param extrinsics_path `rotation` and `translation` of left → right (empty: from the rectified
///        pair's R and P)
/// @return the rig (`T_R_L` maps left-camera to right-camera coordinates)
/// @throws InvalidInput as `loadCameraInfo`, or for a non-rotation, a zero baseline
[[nodiscard]] inline vision::StereoRig<double> loadStereoCalibration(
    const std::string& left_path, const std::string& right_path, const std::string& extrinsics_path = {}) {
  const CameraInfo left = loadCameraInfo(left_path), right = loadCameraInfo(right_path);
  vision::StereoRig<double> rig;
  rig.left = left.camera;
  rig.right = right.camera;
  rig.T_R_L = core::Isometry3<double>::Identity();
  if (!extrinsics_path.empty()) {
    const YAML::Node root = detail::loadYaml(extrinsics_path);
    const Eigen::Matrix3d R = detail::yamlMatrix(root, extrinsics_path, "rotation", 3, 3);
    const Eigen::Vector3d t = detail::yamlMatrix(root, extrinsics_path, "translation", 3, 1);
    detail::checkRotation(R, extrinsics_path + ": rotation");
    if (!(t.norm() > 0))
      throw InvalidInput(extrinsics_path + ": translation", "must not be zero (no baseline)");
    rig.T_R_L.linear() = R;
    rig.T_R_L.translation() = t;
    return rig;
  }
  const double fx = right.projection(0, 0);
  if (!(fx > 0)) throw InvalidInput(right_path + ": projection_matrix", "needs a positive focal length");
  const double baseline = -right.projection(0, 3) / fx;
  if (!(std::abs(baseline) > 0))
    throw InvalidInput(right_path + ": projection_matrix",
                       "has no baseline (P(0,3) = 0): give an extrinsics file");
  rig.T_R_L.linear() = right.rectification.transpose() * left.rectification;
  rig.T_R_L.translation() = -right.rectification.transpose() * Eigen::Vector3d(baseline, 0, 0);
  return rig;
}

}  // namespace fulcrum::drivers
