#pragma once
/// @file
/// Umbrella header of skills/: skill prototypes, the skill library loader, the Embedder concept
/// with the built-in offline embedder, and the cosine-similarity SkillIndex.

#include <bimanual/skills/embedder.hpp>
#include <bimanual/skills/index.hpp>
#include <bimanual/skills/library.hpp>
#include <bimanual/skills/skill.hpp>
