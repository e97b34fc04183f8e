/// @file
/// `Report`: the outcome of an offline computation that may refuse its input (learning a task,
/// segmenting or extracting a demonstration, fitting a plane) — a status and, unless `kOk`, why, in
/// words. Results that can be refused hold one as `report`; loop-rate code returns a bare `Status`.
#pragma once

#include <string>
#include <utility>

#include "fulcrum/core/status.hpp"

namespace fulcrum::core {

/// A status with its reason.
struct Report {
  Status status = Status::kNotReady;  ///< `kOk` when the result holding it is valid; `kNotReady` before it is computed
  std::string reason;                 ///< why not, for a person (empty when `kOk`)

  /// True when the result is valid.
  [[nodiscard]] bool ok() const noexcept { return status == Status::kOk; }
  /// A successful outcome.
  [[nodiscard]] static Report success() { return {Status::kOk, {}}; }
  /// A refusal.
  /// @param status why, as a code (not `kOk`)
  /// @param reason why, in words
  [[nodiscard]] static Report failure(Status status, std::string reason) { return {status, std::move(reason)}; }
};

}  // namespace fulcrum::core
