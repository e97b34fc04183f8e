/// @file
/// Umbrella header of the `vision` module: cameras, stereo rigs and triangulation, interaction
/// matrices, and the rank-aware image-based control law.
#pragma once

#include "fulcrum/vision/camera.hpp"
#include "fulcrum/vision/control_law.hpp"
#include "fulcrum/vision/interaction.hpp"
#include "fulcrum/vision/stereo.hpp"
