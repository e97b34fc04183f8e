/// @file
/// Umbrella header of the `trajectory` module: time scaling and the paper's four tasklet motions
/// (linear, planar spline, force-restricted, synchronized), plus sequences and the needle-piercing
/// arc.
#pragma once

#include "fulcrum/trajectory/force_restricted_motion.hpp"
#include "fulcrum/trajectory/linear_motion.hpp"
#include "fulcrum/trajectory/motion_sample.hpp"
#include "fulcrum/trajectory/needle_arc_motion.hpp"
#include "fulcrum/trajectory/planar_spline_motion.hpp"
#include "fulcrum/trajectory/sequence.hpp"
#include "fulcrum/trajectory/synchronized_motion.hpp"
#include "fulcrum/trajectory/time_scaling.hpp"
