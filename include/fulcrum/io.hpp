/// @file
/// Umbrella header of the `io` module: recorded demonstrations and their files — fulcrum's
/// demonstration CSV (reader and writer), the JIGSAWS kinematics and transcription readers.
#pragma once

#include "fulcrum/io/demonstration.hpp"
