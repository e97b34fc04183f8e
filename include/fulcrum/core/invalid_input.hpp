/// @file
/// `InvalidInput`: the exception that setup code (files, meshes, task definitions) throws.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>

namespace fulcrum::core {

/// Thrown by setup-time code, never by loop code, when its input cannot be used. The message names
/// the offending item first ("knot.json:12: tasklet 'pull': ...", "element 41: ...") so a user can
/// find it; `item()` returns that name alone.
class InvalidInput : public std::invalid_argument {
 public:
  /// @param item the offending item: file and line, node or element id, tasklet name, parameter name
  /// @param reason what is wrong with it
  InvalidInput(std::string item, const std::string& reason)
      : std::invalid_argument(item + ": " + reason), item_(std::move(item)) {}

  /// The name of the offending item.
  [[nodiscard]] const std::string& item() const noexcept { return item_; }

 private:
  std::string item_;
};

}  // namespace fulcrum::core

namespace fulcrum {
using core::InvalidInput;
}  // namespace fulcrum
