#pragma once
/// @file
/// The shipped example scenes (examples/scenes/*.json) loaded with the real loaders, their 13 tasks,
/// and the shipped skill library, for suites that plan end to end.

#include <bimanual/core/scene.hpp>
#include <bimanual/io/detail/reader.hpp>
#include <bimanual/io/navigation.hpp>
#include <bimanual/io/scene.hpp>
#include <bimanual/io/world.hpp>
#include <bimanual/navigation/scene_navigator.hpp>
#include <bimanual/skills/library.hpp>
#include <bimanual/world/truth.hpp>

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace bimanual::test {

/// One example scene file: the scene, its world truth and its navigator.
struct example_scene {
  Scene scene;        ///< the scene
  WorldTruth truth;   ///< its world truth
  SceneNavigator nav; ///< grid A* over its navigation grid
};

/// The path of examples/scenes/<stem>.json.
inline std::string example_scene_path(const std::string& stem) {
  return std::string(BIMANUAL_SOURCE_DIR) + "/examples/scenes/" + stem + ".json";
}

/// Loads examples/scenes/<stem>.json with the real loaders (throws bimanual::error when it cannot).
inline example_scene load_example_scene(const std::string& stem) {
  const std::string path = example_scene_path(stem);
  const nlohmann::json j = io::detail::parse_json(io::detail::read_text_file(path), path);
  const io::detail::node root(j, "$", path);
  example_scene s;
  s.scene = io::scene_from_json(root);
  s.truth = io::world_from_json(root, s.scene);
  s.nav = SceneNavigator(io::navigation_from_json(root));
  return s;
}

/// One example task: the scene's file stem and the instruction.
struct example_task {
  const char* scene; ///< "store", ...
  const char* task;  ///< "heat a lunch box", ...
};

/// The 13 tasks of the five example scenes (the paper's six first).
inline const std::vector<example_task>& example_tasks() {
  static const std::vector<example_task> tasks{
      {"yard", "throw away a trash"},
      {"yard", "water a flower"},
      {"store", "buy two bottles of coke"},
      {"store", "heat a lunch box"},
      {"cafe", "pour a tea"},
      {"cafe", "make a coffee"},
      {"yard", "carry the crate to the potting table"},
      {"yard", "clean up the yard"},
      {"cafe", "serve a cup of tea"},
      {"kitchen", "open the jar"},
      {"kitchen", "put the spoon in the drawer"},
      {"workshop", "put the battery in the drill"},
      {"workshop", "hang the hammer on the pegboard"},
  };
  return tasks;
}

/// The shipped skill library (skills/), loaded once.
inline const SkillLibrary& example_skills() {
  static const SkillLibrary lib = load_skill_library(BIMANUAL_SKILLS_DIR);
  return lib;
}

} // namespace bimanual::test
