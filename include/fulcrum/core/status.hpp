/// @file
/// `Status`: the outcome of every loop-rate call, with grouped codes and `toString`.
#pragma once

#include <cstdint>

namespace fulcrum::core {

/// Outcome of a loop-rate function. Loop code never throws: it returns one of these and writes
/// results into caller-owned storage only when the status is `kOk` (unless a function documents
/// otherwise). The type itself is `[[nodiscard]]`: every function returning a `Status` warns when
/// its caller drops it, whether or not the function says so; a caller that means to ignore one
/// writes `(void)` and, in examples, a comment why.
///
/// Codes are grouped by hundreds so that `category()` can tell the kind of failure:
/// - 0: success
/// - 1xx: the input itself is unusable (non-finite, outside the domain, wrong size or not normalised)
/// - 2xx: geometry (unreachable, no solution inside limits, singular, too close to the fulcrum)
/// - 3xx: numerics (no convergence, rank deficiency)
/// - 4xx: data and links (stale, lost, malformed, forged, replayed)
/// - 5xx: state and capacity (not ready, full, threshold reached)
enum class [[nodiscard]] Status : std::uint16_t {
  kOk = 0,  ///< Success; outputs are valid.

  kNonFiniteInput = 100,   ///< An input held NaN or infinity; outputs untouched.
  kInvalidArgument = 101,  ///< An input is outside the function's domain (e.g. a zero-length axis).
  kOutOfRange = 102,       ///< A parameter (time, index) lies outside the valid interval.
  kNotNormalized = 103,    ///< A quaternion or rotation is not normalised / orthonormal within tolerance.

  kUnreachable = 200,         ///< The target lies outside the workspace.
  kNoSolutionInLimits = 201,  ///< Solutions exist, but none within the joint limits.
  kSingular = 202,            ///< A singular configuration prevents a unique or finite result.
  kTooCloseToFulcrum = 203,   ///< The target is nearer the fulcrum than the minimum insertion depth.
  kStepTooLarge = 204,        ///< The nearest solution is farther from the seed than allowed (a branch switch).

  kNotConverged = 300,   ///< An iterative method stopped before reaching its tolerance.
  kRankDeficient = 301,  ///< A matrix had lower rank than required.

  kStale = 400,                 ///< The newest data sample is older than allowed.
  kLinkLost = 401,              ///< A communication link was declared lost.
  kMalformed = 402,             ///< A packet or record has the wrong size or content.
  kAuthenticationFailed = 403,  ///< A packet failed authentication (forged or corrupted).
  kReplayed = 404,              ///< A packet was already seen or is older than the window.

  kNotReady = 500,          ///< The object was not initialised or has no data yet.
  kCapacityExceeded = 501,  ///< A fixed-capacity container or workspace is full.
  kThresholdReached = 502,  ///< A monitored quantity crossed its threshold (not necessarily an error).
};

/// The group of a status code (its hundreds).
enum class StatusCategory : std::uint8_t {
  kOk = 0,         ///< `Status::kOk`.
  kInput = 1,      ///< 1xx codes.
  kGeometry = 2,   ///< 2xx codes.
  kNumerics = 3,   ///< 3xx codes.
  kData = 4,       ///< 4xx codes.
  kState = 5,      ///< 5xx codes.
};

/// The category of a status, from its code's hundreds.
[[nodiscard]] constexpr StatusCategory category(Status s) noexcept {
  return static_cast<StatusCategory>(static_cast<std::uint16_t>(s) / 100U);
}

/// True for `Status::kOk`.
[[nodiscard]] constexpr bool isOk(Status s) noexcept { return s == Status::kOk; }

/// A static, human-readable name for a status (no allocation; safe in loops).
[[nodiscard]] constexpr const char* toString(Status s) noexcept {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kNonFiniteInput: return "non-finite input";
    case Status::kInvalidArgument: return "invalid argument";
    case Status::kOutOfRange: return "out of range";
    case Status::kNotNormalized: return "not normalized";
    case Status::kUnreachable: return "unreachable";
    case Status::kNoSolutionInLimits: return "no solution within joint limits";
    case Status::kSingular: return "singular";
    case Status::kTooCloseToFulcrum: return "too close to the fulcrum";
    case Status::kStepTooLarge: return "step too large";
    case Status::kNotConverged: return "not converged";
    case Status::kRankDeficient: return "rank deficient";
    case Status::kStale: return "stale data";
    case Status::kLinkLost: return "link lost";
    case Status::kMalformed: return "malformed";
    case Status::kAuthenticationFailed: return "authentication failed";
    case Status::kReplayed: return "replayed";
    case Status::kNotReady: return "not ready";
    case Status::kCapacityExceeded: return "capacity exceeded";
    case Status::kThresholdReached: return "threshold reached";
  }
  return "unknown status";
}

}  // namespace fulcrum::core

namespace fulcrum {
using core::Status;
using core::StatusCategory;
}  // namespace fulcrum
