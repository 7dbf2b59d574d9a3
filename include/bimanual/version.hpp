#pragma once
/// @file
/// The library's version: the one source CMake reads.

#define BIMANUAL_VERSION_MAJOR 0
#define BIMANUAL_VERSION_MINOR 1
#define BIMANUAL_VERSION_PATCH 0

namespace bimanual {
/// The library's version as "major.minor.patch".
inline constexpr const char* version_string = "0.1.0";
} // namespace bimanual
