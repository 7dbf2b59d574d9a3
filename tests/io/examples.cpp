// The shipped example files: every examples/scenes/*.json loads as a scene and every
// examples/plans/**/*.json as a plan (plans may break the rules; they must still load), and each
// round-trips through save and load. The folders are read at run time, so new files are covered.
#include <bimanual/core.hpp>
#include <bimanual/io/plan.hpp>
#include <bimanual/io/scene.hpp>

#include "io/io_support.hpp"

#include <doctest/doctest.h>

#include <set>
#include <string>

using namespace bimanual;

TEST_CASE("every example scene loads and round-trips") {
  const auto files = io_test::json_files(io_test::source_dir() / "examples" / "scenes", false);
  REQUIRE_MESSAGE(!files.empty(), "no scenes under examples/scenes");
  io_test::scratch_dir dir;
  for (const auto& path : files) {
    INFO(path.string());
    Scene s;
    REQUIRE_NOTHROW(s = io::load_scene(path.string()));
    const std::string copy = dir.file(path.filename().string());
    io::save_scene(copy, s);
    io_test::check_equal(s, io::load_scene(copy));
  }
}

TEST_CASE("every example plan loads and round-trips") {
  const auto files = io_test::json_files(io_test::source_dir() / "examples" / "plans", true);
  if (files.empty()) MESSAGE("no plans under examples/plans yet");
  io_test::scratch_dir dir;
  std::size_t n = 0;
  for (const auto& path : files) {
    INFO(path.string());
    Plan p;
    REQUIRE_NOTHROW(p = io::load_plan(path.string()));
    const std::string copy = dir.file(std::to_string(n++) + ".json");
    io::save_plan(copy, p);
    io_test::check_equal(p, io::load_plan(copy));
  }
}

TEST_CASE("the convenience store example has the paper's objects with parts, attributes and affordances") {
  const Scene s = io::load_scene((io_test::source_dir() / "examples" / "scenes" / "convenience_store.json").string());
  CHECK(s.name == "convenience_store");
  CHECK(s.label == "Convenience Store");
  CHECK(s.commands == std::vector<std::string>{"buy two bottles of coke", "heat a lunch box"});
  CHECK(s.object_points.size() >= 4);
  CHECK(s.interaction_points.size() >= 15);
  CHECK(s.interaction_points.size() <= 30);

  auto part_of = [&](const std::string& object, const std::string& part) -> const InteractionPoint* {
    for (const auto& p : s.interaction_points)
      if (p.descriptor.object == object && p.descriptor.part == part) return &p;
    return nullptr;
  };
  // The microwave: handle, door, interior and start button, all siblings.
  const InteractionPoint* handle = part_of("microwave", "handle");
  const InteractionPoint* door = part_of("microwave", "door");
  const InteractionPoint* interior = part_of("microwave", "interior");
  const InteractionPoint* button = part_of("microwave", "button");
  REQUIRE(handle);
  REQUIRE(door);
  REQUIRE(interior);
  REQUIRE(button);
  CHECK(handle->descriptor.affordances.contains(Primitive::pull));
  CHECK(has_attribute(handle->descriptor, "hinged"));
  CHECK(interior->descriptor.affordances.contains(Primitive::put));
  CHECK(button->descriptor.affordances.contains(Primitive::press));
  CHECK(siblings(s, *handle).size() >= 3);
  // The drinks fridge: a hinged door with a handle, and coke bottles that can be grasped.
  const InteractionPoint* fridge_handle = part_of("drinks_fridge", "handle");
  REQUIRE(fridge_handle);
  CHECK(has_attribute(fridge_handle->descriptor, "hinged"));
  int cokes = 0;
  for (const auto& p : s.interaction_points)
    if (p.descriptor.object.rfind("coke_bottle", 0) == 0 && p.descriptor.affordances.contains(Primitive::grasp)) ++cokes;
  CHECK(cokes >= 2);
  int lunch_boxes = 0;
  for (const auto& p : s.interaction_points)
    if (p.descriptor.object.rfind("lunch_box_", 0) == 0 && p.descriptor.affordances.contains(Primitive::grasp))
      ++lunch_boxes;
  CHECK(lunch_boxes >= 1);
  // Every point is in reach of some object point's stance, so a planner can use it.
  for (const auto& p : s.interaction_points) {
    INFO("point " << p.id);
    bool reached = false;
    for (const auto& o : s.object_points) {
      const Pose stance = stance_at(o, s.agent, s.body);
      for (const auto& sp : sample_points(s, HandState{}, stance))
        if (sp.point->id == p.id) reached = true;
    }
    CHECK(reached);
  }
  // The scene is plannable with a model: every point affords something.
  for (const auto& p : s.interaction_points) CHECK_FALSE(p.descriptor.affordances.empty());
}

TEST_CASE("at the shelf the three lunch boxes fall in the right, mid and left zones") {
  const Scene s = io::load_scene((io_test::source_dir() / "examples" / "scenes" / "convenience_store.json").string());
  const ObjectPoint* shelf = s.find_object_point(3);
  REQUIRE(shelf);
  const auto sample = sample_points(s, HandState{}, stance_at(*shelf, s.agent, s.body));
  std::set<std::string> zones;
  for (const auto& sp : sample)
    if (sp.point->descriptor.object.rfind("lunch_box_", 0) == 0 && sp.point->descriptor.part == "body")
      zones.insert(std::string(to_string(sp.zone)));
  CHECK(zones == std::set<std::string>{"left", "mid", "right"});
}
