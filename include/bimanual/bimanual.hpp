#pragma once
/// @file
/// Umbrella header: the header-only library. The rules core alone (no exceptions, no RTTI) is
/// `core.hpp` + `graph.hpp` + `planning.hpp`; file loading (`io.hpp`) throws `bimanual::error`s.
/// The model-driven planner is here (it needs only the `ModelClient` concept); the HTTP model client
/// (`model.hpp`, compiled: link `bimanual::openai`), grounding (`grounding.hpp`) and the evaluation
/// fixtures (`eval.hpp`) are included separately.

#include <bimanual/core.hpp>
#include <bimanual/error.hpp>
#include <bimanual/graph.hpp>
#include <bimanual/io.hpp>
#include <bimanual/io/navigation.hpp>
#include <bimanual/io/world.hpp>
#include <bimanual/navigation.hpp>
#include <bimanual/planning.hpp>
#include <bimanual/planning/planner.hpp>
#include <bimanual/planning/task_match.hpp>
#include <bimanual/render/plan_table.hpp>
#include <bimanual/skills.hpp>
#include <bimanual/version.hpp>
#include <bimanual/world.hpp>
