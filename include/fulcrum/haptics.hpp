/// @file
/// Umbrella header of the `haptics` module: the incision force model of [Paper] §4.1.2 eq. (23) and
/// its identification (batch least squares, recursive least squares with forgetting); seeded delay
/// channels (delay, jitter, Bernoulli and Gilbert–Elliott loss, reordering, duplication, outages);
/// the Smith-predictor-style delay compensator; the time-domain passivity observer and controller;
/// the raw, low-pass and wave-variable baselines; the two-stage incision force predictor; the 1 kHz
/// teleoperation simulation that compares them.
#pragma once

#include "fulcrum/haptics/baselines.hpp"
#include "fulcrum/haptics/compensator.hpp"
#include "fulcrum/haptics/delay_channel.hpp"
#include "fulcrum/haptics/force_predictor.hpp"
#include "fulcrum/haptics/incision_force.hpp"
#include "fulcrum/haptics/passivity.hpp"
#include "fulcrum/haptics/teleoperation.hpp"
