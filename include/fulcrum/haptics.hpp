/// @file
/// Umbrella header of the `haptics` module: the incision force model of [Paper] §4.1.2 eq. (23) and
/// its identification (batch least squares, recursive least squares with forgetting).
#pragma once

#include "fulcrum/haptics/incision_force.hpp"
