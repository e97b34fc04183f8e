/// @file
/// Umbrella header of the `core` module: status codes, assertions, errors, rotations, twists,
/// ring buffers and time-stamped samples.
#pragma once

#include "fulcrum/core/assert.hpp"
#include "fulcrum/core/fast_atan2.hpp"
#include "fulcrum/core/finite.hpp"
#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/core/ring_buffer.hpp"
#include "fulcrum/core/triple_buffer.hpp"
#include "fulcrum/core/rotation.hpp"
#include "fulcrum/core/sample.hpp"
#include "fulcrum/core/status.hpp"
#include "fulcrum/core/twist.hpp"
#include "fulcrum/core/version.hpp"
