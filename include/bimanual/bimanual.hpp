#pragma once
/// @file
/// Umbrella header: everything header-only in the library.

#include <bimanual/core.hpp>
#include <bimanual/version.hpp>
