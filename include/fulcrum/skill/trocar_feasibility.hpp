/// @file
/// The instantiation's feasibility check through the arms' trocar kinematics: each sample's tip pose
/// is solved by `kinematics::Arm::solve` (shaft through the fulcrum, robot and instrument limits,
/// branch held) seeded with the arm's previous solution. Setup-time code.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/kinematics/system_config.hpp"
#include "fulcrum/skill/instantiation.hpp"

namespace fulcrum::skill {

/// Trocar-constrained IK for every arm of a system, as a `FeasibilityCheck`.
class TrocarFeasibility {
 public:
  /// Every arm starts from its `ArmConfig::home` (the first sample picks the branch).
  /// @param config the system (arms by name; a task track names an arm)
  /// @throws InvalidInput as `SystemConfig::makeArm`
  explicit TrocarFeasibility(const kinematics::SystemConfig& config) {
    for (std::size_t i = 0; i < config.arms.size(); ++i) {
      names_.push_back(config.arms[i].name);
      arms_.push_back(config.makeArm(i));
      seeds_.push_back(config.arms[i].home);
    }
  }

  /// Solves one sample; on success the arm's seed becomes the solution.
  /// @param track the arm's name
  /// @param T_world_tip the tip pose
  /// @param jaw the jaw angle [rad]
  /// @return the solver's status; `kInvalidArgument` for an arm the system does not have
  [[nodiscard]] Status operator()(const std::string& track, const Eigen::Isometry3d& T_world_tip,
                                  double jaw) {
    for (std::size_t i = 0; i < names_.size(); ++i) {
      if (names_[i] != track) continue;
      kinematics::ArmJoints<double> next;
      const Status s = arms_[i].solve(T_world_tip, jaw, seeds_[i], next);
      if (s == Status::kOk) seeds_[i] = next;
      return s;
    }
    return Status::kInvalidArgument;
  }

  /// The last solution of arm `track` (the seed otherwise).
  /// @param track the arm's name
  /// @throws InvalidInput for an unknown arm
  [[nodiscard]] const kinematics::ArmJoints<double>& joints(const std::string& track) const {
    for (std::size_t i = 0; i < names_.size(); ++i)
      if (names_[i] == track) return seeds_[i];
    throw InvalidInput("arm '" + track + "'", "is not in the system");
  }

 private:
  std::vector<std::string> names_;
  std::vector<kinematics::Arm<double>> arms_;
  std::vector<kinematics::ArmJoints<double>> seeds_;
};

}  // namespace fulcrum::skill
