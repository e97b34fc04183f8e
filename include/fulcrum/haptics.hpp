/// @file
/// Umbrella header of the `haptics` module: the incision force model of [Paper] §4.1.2 eq. (23) and
/// its identification (batch least squares, recursive least squares with forgetting, on the one RLS
/// step); adaptive Kelvin–Voigt and Hunt–Crossley contact models with surface re-location and
/// change detection; the Smith-predictor-style delay compensator; the time-domain passivity observer and controller; the
/// raw, low-pass and wave-variable baselines; the two-stage incision force predictor. (The delay
/// channels and the teleoperation simulation that compares them are in `sim`.)
#pragma once

#include "fulcrum/haptics/baselines.hpp"
#include "fulcrum/haptics/change_detector.hpp"
#include "fulcrum/haptics/compensator.hpp"
#include "fulcrum/haptics/contact_model.hpp"
#include "fulcrum/haptics/force_predictor.hpp"
#include "fulcrum/haptics/incision_force.hpp"
#include "fulcrum/haptics/passivity.hpp"
#include "fulcrum/haptics/recursive_least_squares.hpp"
