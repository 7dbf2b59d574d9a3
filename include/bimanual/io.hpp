#pragma once
/// @file
/// Umbrella header of io/: JSON for the core types, and the scene and plan file formats.

#include <bimanual/io/json.hpp>
#include <bimanual/io/plan.hpp>
#include <bimanual/io/scene.hpp>
