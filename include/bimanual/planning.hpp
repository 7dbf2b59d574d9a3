#pragma once
/// @file
/// The planning rules core: tuple rules, the hand-state update, the whole-plan check and the merge rule.

#include <bimanual/planning/check.hpp>
#include <bimanual/planning/rules.hpp>
#include <bimanual/planning/subgoals.hpp>
#include <bimanual/planning/update.hpp>
