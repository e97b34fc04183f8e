/// @file
/// Umbrella header of the `io` module: the JSON layer (`JsonDocument`), recorded demonstrations and
/// their files — fulcrum's demonstration CSV (reader and writer), the JIGSAWS kinematics and
/// transcription readers — and the system configuration file.
#pragma once

#include "fulcrum/io/demonstration.hpp"
#include "fulcrum/io/json.hpp"
#include "fulcrum/io/pose_json.hpp"
#include "fulcrum/io/system_config_file.hpp"
