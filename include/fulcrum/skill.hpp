/// @file
/// Umbrella header of the `skill` module (learning by demonstration, [Paper] §3.1.1): the event
/// detector (dwells, gripper, force) with boundary scoring, breakpoint-preserving smoothing, the
/// task-driven segmenter, extraction per tasklet kind, the knowledge base file, flow-field
/// re-targeting of planar paths, instantiation with scheduling and trocar feasibility, gesture
/// segmentation of JIGSAWS recordings. (The synthetic demonstration generator is in `sim`.)
#pragma once

#include "fulcrum/skill/boundary_scorer.hpp"
#include "fulcrum/skill/events.hpp"
#include "fulcrum/skill/extraction.hpp"
#include "fulcrum/skill/flow_field.hpp"
#include "fulcrum/skill/gesture_task.hpp"
#include "fulcrum/skill/gestures.hpp"
#include "fulcrum/skill/instantiation.hpp"
#include "fulcrum/skill/knowledge_base.hpp"
#include "fulcrum/skill/segmenter.hpp"
#include "fulcrum/skill/smoothing.hpp"
#include "fulcrum/skill/trocar_feasibility.hpp"
