/// @file
/// The one pose schema of fulcrum's JSON files (the system configuration, knowledge bases): an object
/// with `position` [m] and at most one rotation — `rpy_deg` (roll, pitch, yaw in degrees,
/// R = Rz(yaw)·Ry(pitch)·Rx(roll) as `core::fromRollPitchYaw`) for people, or `R` (9 numbers row by
/// row) for exact round trips. Every file reads both spellings; each writer picks one. Setup-time.
#pragma once

#include <numbers>
#include <string>

#include <Eigen/Geometry>

#include "fulcrum/core/rotation.hpp"
#include "fulcrum/io/json.hpp"

namespace fulcrum::io {

/// How `poseJson` writes the rotation.
enum class PoseRotation {
  kRollPitchYawDegrees,  ///< `rpy_deg`: readable; reads back to rounding (~1e-15)
  kMatrix,               ///< `R`, row by row: reads back bit for bit
};

/// Three finite numbers.
/// @param doc the document (for messages)
/// @param j the value
/// @param path its name in messages
/// @throws InvalidInput "path: expected an array of 3 numbers", or naming the element
[[nodiscard]] inline Eigen::Vector3d readVector3(const JsonDocument& doc, const Json& j, const std::string& path) {
  if (!j.is_array() || j.size() != 3) doc.fail(j, path, "expected an array of 3 numbers");
  return {doc.number(j[0], path + "[0]"), doc.number(j[1], path + "[1]"), doc.number(j[2], path + "[2]")};
}

/// A pose: `position` (required; `p` is read as its older spelling) and at most one of `rpy_deg` and
/// `R`; without a rotation the identity.
/// @param doc the document (for messages)
/// @param j the pose object
/// @param path its name in messages ("arms[1].base")
/// @throws InvalidInput naming the field: missing or malformed numbers, both `position` and `p`, both
///         `rpy_deg` and `R`, an `R` that is not a rotation (‖RᵀR − I‖ ≥ 1e-6 or det ≤ 0)
[[nodiscard]] inline Eigen::Isometry3d readPose(const JsonDocument& doc, const Json& j, const std::string& path) {
  if (!j.is_object()) doc.fail(j, path, "expected an object with position and rpy_deg or R");
  const Json* position = JsonDocument::find(j, "position");
  const Json* p = JsonDocument::find(j, "p");
  if (position != nullptr && p != nullptr) doc.fail(*p, path + ".p", "give position or p, not both");
  if (position == nullptr && p == nullptr) doc.fail(j, path + ".position", "missing");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = position != nullptr ? readVector3(doc, *position, path + ".position") : readVector3(doc, *p, path + ".p");
  const Json* rpy_deg = JsonDocument::find(j, "rpy_deg");
  const Json* R = JsonDocument::find(j, "R");
  if (rpy_deg != nullptr && R != nullptr) doc.fail(*R, path + ".R", "give rpy_deg or R, not both");
  if (rpy_deg != nullptr) {
    const Eigen::Vector3d rpy = readVector3(doc, *rpy_deg, path + ".rpy_deg") * (std::numbers::pi / 180.0);
    T.linear() = core::fromRollPitchYaw(rpy.x(), rpy.y(), rpy.z());
  } else if (R != nullptr) {
    if (!R->is_array() || R->size() != 9) doc.fail(*R, path + ".R", "expected 9 numbers (row by row)");
    Eigen::Matrix3d M;
    for (int k = 0; k < 9; ++k)
      M(k / 3, k % 3) = doc.number((*R)[static_cast<std::size_t>(k)], path + ".R[" + std::to_string(k) + "]");
    if (!((M.transpose() * M - Eigen::Matrix3d::Identity()).norm() < 1e-6) || !(M.determinant() > 0.0))
      doc.fail(*R, path + ".R", "is not a rotation");
    T.linear() = M;
  }
  return T;
}

/// A pose as JSON (see `readPose`).
/// @param T the pose
/// @param rotation `rpy_deg` or `R`
[[nodiscard]] inline nlohmann::json poseJson(const Eigen::Isometry3d& T, PoseRotation rotation) {
  const Eigen::Vector3d t = T.translation();
  nlohmann::json j = {{"position", {t.x(), t.y(), t.z()}}};
  if (rotation == PoseRotation::kRollPitchYawDegrees) {
    const Eigen::Vector3d rpy = core::toRollPitchYaw(Eigen::Matrix3d(T.linear())) * (180.0 / std::numbers::pi);
    j["rpy_deg"] = {rpy.x(), rpy.y(), rpy.z()};
  } else {
    nlohmann::json m = nlohmann::json::array();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) m.push_back(T.linear()(r, c));
    j["R"] = m;
  }
  return j;
}

}  // namespace fulcrum::io
