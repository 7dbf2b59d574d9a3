#pragma once
/// @file
/// The whole core vocabulary.

#include <bimanual/core/describe.hpp>
#include <bimanual/core/geometry.hpp>
#include <bimanual/core/hand.hpp>
#include <bimanual/core/hand_state.hpp>
#include <bimanual/core/ids.hpp>
#include <bimanual/core/plan.hpp>
#include <bimanual/core/points.hpp>
#include <bimanual/core/primitive.hpp>
#include <bimanual/core/sampling.hpp>
#include <bimanual/core/scene.hpp>
#include <bimanual/core/tuple.hpp>
#include <bimanual/core/violation.hpp>
