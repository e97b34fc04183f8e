/// @file
/// Umbrella header of the whole library: includes every module's umbrella header.
#pragma once

#include "fulcrum/core.hpp"
#include "fulcrum/drivers.hpp"
#include "fulcrum/fem.hpp"
#include "fulcrum/haptics.hpp"
#include "fulcrum/io.hpp"
#include "fulcrum/kinematics.hpp"
#include "fulcrum/net.hpp"
#include "fulcrum/skill.hpp"
#include "fulcrum/task.hpp"
#include "fulcrum/trajectory.hpp"
#include "fulcrum/vision.hpp"
