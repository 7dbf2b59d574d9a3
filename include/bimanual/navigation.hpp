#pragma once
/// @file
/// Umbrella header of navigation/: the Navigator concept, the grid, grid A*, straight-line walking,
/// the scene's navigator and reachability checks.

#include <bimanual/navigation/astar.hpp>
#include <bimanual/navigation/concepts.hpp>
#include <bimanual/navigation/grid.hpp>
#include <bimanual/navigation/reachability.hpp>
#include <bimanual/navigation/scene_navigator.hpp>
#include <bimanual/navigation/straight_line.hpp>
