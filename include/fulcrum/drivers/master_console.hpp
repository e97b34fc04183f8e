/// @file
/// The master console of [Paper] §2: two masters, three instrument arms, foot switches that hand a
/// master from one arm to another. `MasterConsole` maps each master's stylus to its arm's tool tip
/// with motion scaling (relative to an anchor taken when the master engages), a clutch (while the
/// clutch button is held the arm holds and the master moves freely; releasing re-anchors, so the
/// tool never jumps), and the hand-over (the released arm holds its last target; the master
/// re-anchors on the new arm). Forces on the tool map back with the force scale. Loop code except
/// the constructor.
#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "fulcrum/core/finite.hpp"
#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/drivers/haptic_device.hpp"

namespace fulcrum::drivers {

/// Console settings.
struct ConsoleOptions {
  double motion_scale = 0.25;  ///< tool displacement per master displacement
  double force_scale = 1.0;    ///< master force per tool force
  /// Rotation from the master's base frame to the world (the camera-aligned view), 3×3.
  Eigen::Matrix3d master_to_world = Eigen::Matrix3d::Identity();
  std::uint32_t clutch_button = 1U;  ///< the button bit that clutches
};

/// Master → arm mapping with clutch, scaling and hand-over.
class MasterConsole {
 public:
  /// @param masters number of master devices
  /// @param arm_tips each instrument arm's tool tip at start [m] (the arms' first targets)
  /// @param options scaling and frames
  /// @throws InvalidInput for no masters, fewer arms than masters, non-finite tips, a non-positive
  ///         scale or a non-rotation frame
  MasterConsole(int masters, const std::vector<Eigen::Vector3d>& arm_tips, const ConsoleOptions& options = {})
      : o_(options), targets_(arm_tips), held_by_(arm_tips.size(), -1) {
    if (masters < 1) throw InvalidInput("MasterConsole", "needs at least one master");
    if (arm_tips.size() < static_cast<std::size_t>(masters))
      throw InvalidInput("MasterConsole", "needs an arm per master");
    for (const Eigen::Vector3d& p : arm_tips) {
      if (!core::allFinite(p)) throw InvalidInput("MasterConsole arm tip", "must be finite");
    }
    if (!(o_.motion_scale > 0 && o_.force_scale >= 0))
      throw InvalidInput("ConsoleOptions", "scales must be positive");
    const Eigen::Matrix3d& R = o_.master_to_world;
    if (!((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-9 && R.determinant() > 0))
      throw InvalidInput("ConsoleOptions.master_to_world", "is not a rotation");
    masters_.resize(static_cast<std::size_t>(masters));
    for (int m = 0; m < masters; ++m) {
      masters_[static_cast<std::size_t>(m)].arm = m;
      held_by_[static_cast<std::size_t>(m)] = m;
    }
  }

  /// The foot switch: hands `master` over to `arm`. The arm it held holds its last target.
  /// @param master index
  /// @param arm index
  /// @return `kOutOfRange` for a bad index, `kInvalidArgument` if another master holds `arm`
  [[nodiscard]] Status assign(int master, int arm) noexcept {
    if (master < 0 || master >= static_cast<int>(masters_.size()) || arm < 0 ||
        arm >= static_cast<int>(targets_.size()))
      return Status::kOutOfRange;
    const int holder = held_by_[static_cast<std::size_t>(arm)];
    if (holder >= 0 && holder != master) return Status::kInvalidArgument;
    Master& m = masters_[static_cast<std::size_t>(master)];
    held_by_[static_cast<std::size_t>(m.arm)] = -1;
    m.arm = arm;
    m.anchored = false;  // re-anchor on the next update: no jump
    held_by_[static_cast<std::size_t>(arm)] = master;
    return Status::kOk;
  }

  /// One servo tick of one master.
  /// @param master index
  /// @param s the master's state
  /// @param[out] arm the arm it drives
  /// @param[out] tip_target that arm's tool-tip target [m]
  /// @return `kOk`; `kNotReady` while clutched (the target holds); `kNonFiniteInput` (target holds);
  ///         `kOutOfRange` for a bad index
  [[nodiscard]] Status update(int master, const HapticState& s, int& arm, Eigen::Vector3d& tip_target) noexcept {
    if (master < 0 || master >= static_cast<int>(masters_.size())) return Status::kOutOfRange;
    Master& m = masters_[static_cast<std::size_t>(master)];
    arm = m.arm;
    Eigen::Vector3d& target = targets_[static_cast<std::size_t>(m.arm)];
    tip_target = target;
    if (!core::allFinite(s.position)) return Status::kNonFiniteInput;
    if ((s.buttons & o_.clutch_button) != 0U) {
      m.anchored = false;
      return Status::kNotReady;
    }
    if (!m.anchored) {
      m.master_anchor = s.position;
      m.tool_anchor = target;
      m.anchored = true;
    }
    target = m.tool_anchor + o_.motion_scale * (o_.master_to_world * (s.position - m.master_anchor));
    tip_target = target;
    return Status::kOk;
  }

  /// The force to display on a master for a force on its tool.
  /// @param tool_force force on the tool, world frame [N]
  /// @return the master force, master frame [N]
  [[nodiscard]] Eigen::Vector3d masterForce(const Eigen::Vector3d& tool_force) const noexcept {
    return o_.force_scale * (o_.master_to_world.transpose() * tool_force);
  }
  /// The arm a master drives.
  /// @param master index (valid)
  /// @return the arm index
  [[nodiscard]] int armOf(int master) const noexcept {
    return masters_[static_cast<std::size_t>(master)].arm;
  }
  /// An arm's current target [m].
  /// @param arm index (valid)
  /// @return the target
  [[nodiscard]] const Eigen::Vector3d& target(int arm) const noexcept {
    return targets_[static_cast<std::size_t>(arm)];
  }

 private:
  struct Master {
    int arm = 0;
    bool anchored = false;
    Eigen::Vector3d master_anchor = Eigen::Vector3d::Zero();
    Eigen::Vector3d tool_anchor = Eigen::Vector3d::Zero();
  };
  ConsoleOptions o_;
  std::vector<Eigen::Vector3d> targets_;
  std::vector<int> held_by_;
  std::vector<Master> masters_;
};

}  // namespace fulcrum::drivers
