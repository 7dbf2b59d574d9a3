#pragma once
/// @file
/// The adjacency graph over object points, its clusters, and its text for prompts.

#include <bimanual/graph/adjacency.hpp>
#include <bimanual/graph/concepts.hpp>
#include <bimanual/graph/describe.hpp>
