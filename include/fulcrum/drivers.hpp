/// @file
/// Umbrella header of the drivers module: the hardware of [Paper] §2 — MELFA MXT real-time control,
/// haptic masters, wristed-instrument servos, the stereo endoscope's calibration files, the master
/// console — each with its simulated twin.
#pragma once

#include "fulcrum/drivers/camera_info.hpp"
#include "fulcrum/drivers/haptic_device.hpp"
#include "fulcrum/drivers/master_console.hpp"
#include "fulcrum/drivers/mxt.hpp"
#include "fulcrum/drivers/mxt_client.hpp"
#include "fulcrum/drivers/wrist_servo.hpp"
