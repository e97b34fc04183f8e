/// @file
/// Umbrella header of the `net` module: the authenticated teleoperation link — ChaCha20-Poly1305
/// sealing with per-direction keys and a replay window, the command and report messages with clutch
/// and emergency stop, the watchdog tiers, the slave's hold-in-place set-point — and UDP on loopback
/// with an impairing relay. Needs libsodium (Debian `libsodium-dev`).
#pragma once

#include "fulcrum/net/secure_channel.hpp"
#include "fulcrum/net/teleop_link.hpp"
#include "fulcrum/net/udp.hpp"
