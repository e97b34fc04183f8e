/// @file
/// Umbrella header of the `task` module: the task algebra (tasklets, <, =, ≠), temporal networks,
/// consistency with minimal conflicts, optimal schedules, execution order, and task files.
#pragma once

#include "fulcrum/task/planner.hpp"
#include "fulcrum/task/task.hpp"
#include "fulcrum/task/task_file.hpp"
#include "fulcrum/task/temporal_network.hpp"
