/// @file
/// Umbrella header of the `skill` module (learning by demonstration, [Paper] §3.1.1; being built,
/// issue 6): the event detector (dwells, gripper, force) with boundary scoring, and the synthetic
/// demonstration generator with known ground truth.
#pragma once

#include "fulcrum/skill/events.hpp"
#include "fulcrum/skill/synthetic.hpp"
