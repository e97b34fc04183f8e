/// @file
/// Umbrella header of the `sim` module: everything that simulates — the seeded delay channels and the
/// impairing UDP relay, the 1 kHz teleoperation simulation and its metrics, synthetic demonstrations
/// with ground truth, the simulated MELFA controller, PHANToM and wrist servos, the visual-servoing
/// scene. Tests, examples and benchmarks use it; no library module includes it.
#pragma once

#include "fulcrum/sim/delay_channel.hpp"
#include "fulcrum/sim/haptic_device.hpp"
#include "fulcrum/sim/mxt_controller.hpp"
#include "fulcrum/sim/servo_scene.hpp"
#include "fulcrum/sim/synthetic.hpp"
#include "fulcrum/sim/teleoperation.hpp"
#include "fulcrum/sim/udp_relay.hpp"
#include "fulcrum/sim/wrist_servos.hpp"
