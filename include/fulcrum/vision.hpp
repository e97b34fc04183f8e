/// @file
/// Umbrella header of the `vision` module: cameras, stereo rigs and triangulation, interaction
/// matrices, the rank-aware image-based control law, on-line stereo and registration corrections, the PBVS → IBVS switching servo, and the
/// eye-to-hand chain across the endoscope's and the instrument's robots.
#pragma once

#include "fulcrum/vision/camera.hpp"
#include "fulcrum/vision/control_law.hpp"
#include "fulcrum/vision/eye_to_hand.hpp"
#include "fulcrum/vision/interaction.hpp"
#include "fulcrum/vision/online_calibration.hpp"
#include "fulcrum/vision/stereo.hpp"
#include "fulcrum/vision/switching_servo.hpp"
