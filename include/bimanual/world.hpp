#pragma once
/// @file
/// Umbrella header of world/: world truth, the condition language, the simulation state and the symbolic
/// reference simulator. The scene-file loader of world truth is io/world.hpp.

#include <bimanual/world/conditions.hpp>
#include <bimanual/world/relevance.hpp>
#include <bimanual/world/search.hpp>
#include <bimanual/world/simulator.hpp>
#include <bimanual/world/state.hpp>
#include <bimanual/world/truth.hpp>
