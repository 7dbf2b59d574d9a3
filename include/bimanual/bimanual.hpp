#pragma once
/// @file
/// Umbrella header: the header-only library. The rules core alone (no exceptions, no RTTI) is
/// `core.hpp` + `graph.hpp` + `planning.hpp`; file loading (`io.hpp`) throws `bimanual::error`s.
/// The model client (`model.hpp`, compiled: link `bimanual::openai`) and grounding (`grounding.hpp`)
/// are included separately.

#include <bimanual/core.hpp>
#include <bimanual/error.hpp>
#include <bimanual/graph.hpp>
#include <bimanual/io.hpp>
#include <bimanual/io/navigation.hpp>
#include <bimanual/io/world.hpp>
#include <bimanual/navigation.hpp>
#include <bimanual/planning.hpp>
#include <bimanual/skills.hpp>
#include <bimanual/version.hpp>
#include <bimanual/world.hpp>
