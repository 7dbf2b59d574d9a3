#pragma once
/// @file
/// Identifiers of object points and interaction points.

#include <cstdint>

namespace bimanual {

/// The id of an object point or an interaction point, as written in scene and plan files.
using point_id = std::int64_t;

} // namespace bimanual
