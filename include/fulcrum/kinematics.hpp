/// @file
/// Umbrella header of the `kinematics` module: OPW arms, joint limits and branch choice, DH chains
/// with DLS IK, wristed instruments, trocars, arms, and the four-arm system configuration.
#pragma once

#include "fulcrum/kinematics/arm.hpp"
#include "fulcrum/kinematics/instrument.hpp"
#include "fulcrum/kinematics/joint_limits.hpp"
#include "fulcrum/kinematics/opw.hpp"
#include "fulcrum/kinematics/robots.hpp"
#include "fulcrum/kinematics/serial_chain.hpp"
#include "fulcrum/kinematics/system_config.hpp"
#include "fulcrum/kinematics/trocar.hpp"
