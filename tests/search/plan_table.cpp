// Tests of include/bimanual/render/plan_table.hpp: the readable table of a plan.
#include <bimanual/core/plan.hpp>
#include <bimanual/core/scene.hpp>
#include <bimanual/render/plan_table.hpp>

#include <doctest/doctest.h>

#include <sstream>
#include <string>
#include <vector>

using namespace bimanual;

namespace {

Scene small_scene() {
  Scene s;
  s.name = "shop";
  s.label = "Small Shop";
  s.object_points.push_back(ObjectPoint{3, "shelf with lunch boxes", Vec3(0, 1, 3), std::nullopt});
  InteractionPoint box;
  box.id = 31;
  box.descriptor.object = "lunch_box";
  box.descriptor.part = "body";
  s.interaction_points.push_back(box);
  return s;
}

Plan small_plan() {
  Plan p;
  p.scene = "shop";
  p.task = "grab a lunch box";
  Subgoal g;
  g.object_point = 3;
  g.goal = "take the lunch box";
  g.skill = "grab an item with one hand";
  g.tuples.push_back(BimanualTuple{HandAction{Primitive::grasp, 31, "right hand is free; the lunch box affords grasp"},
                                   HandAction{Primitive::idle, std::nullopt, "left hand is free and not needed"}});
  g.tuples.push_back(BimanualTuple{HandAction{Primitive::release, std::nullopt, "right hand lets go of the lunch box"},
                                   HandAction{}});
  p.subgoals.push_back(g);
  return p;
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

} // namespace

TEST_CASE("the table shows each subgoal's object point, goal and skill, and each tuple's hands") {
  const std::string t = plan_table(small_plan(), small_scene());
  CHECK(contains(t, "Plan for \"grab a lunch box\" in Small Shop (shop)"));
  CHECK(contains(t, "1. object point 3 \"shelf with lunch boxes\""));
  CHECK(contains(t, "goal:  take the lunch box"));
  CHECK(contains(t, "skill: grab an item with one hand"));
  CHECK(contains(t, "tuple  hand"));
  CHECK(contains(t, "lunch box body"));
  CHECK(contains(t, "right hand is free; the lunch box affords grasp"));
  CHECK(contains(t, "left hand is free and not needed"));
  CHECK(contains(t, "\nOp. 2\n"));
}

TEST_CASE("every tuple has a right row numbered from 1 and a left row, with aligned reasons") {
  const std::vector<std::string> ls = lines(plan_table(small_plan(), small_scene()));
  std::vector<std::string> rows;
  for (const auto& l : ls)
    if (contains(l, " right ") || contains(l, " left ")) rows.push_back(l);
  REQUIRE(rows.size() == 4);
  CHECK(rows[0].rfind("   1      right  grasp", 0) == 0);
  CHECK(rows[1].rfind("          left   idle", 0) == 0);
  CHECK(rows[2].rfind("   2      right  release", 0) == 0);
  const std::size_t column = rows[0].find("right hand is free");
  CHECK(rows[1].find("left hand is free") == column);
  CHECK(rows[2].find("right hand lets go") == column);
  CHECK(rows[3].find('-', column) == column); // no reason: a dash
}

TEST_CASE("the last line carries the walk, the search effort and whether the plan is proven optimal") {
  PlanTableNotes n;
  n.path_length = 6.587;
  n.nodes_expanded = 57;
  n.proven_optimal = true;
  CHECK(contains(plan_table(small_plan(), small_scene(), n), "Op. 2 | walk 6.59 m | 57 nodes expanded | proven optimal"));
  n.proven_optimal = false;
  CHECK(contains(plan_table(small_plan(), small_scene(), n), "| NOT proven optimal"));
}

TEST_CASE("points and object points the scene lacks are named as such, and an empty plan says so") {
  Plan p = small_plan();
  p.subgoals[0].object_point = 9;
  p.subgoals[0].tuples[0].right.point = 77;
  const std::string t = plan_table(p, small_scene());
  CHECK(contains(t, "object point 9 (not in the scene)"));
  CHECK(contains(t, "(unknown point)"));
  Plan empty;
  empty.task = "nothing";
  const std::string e = plan_table(empty, small_scene());
  CHECK(contains(e, "no subgoal: nothing to do"));
  CHECK(contains(e, "Op. 0"));
}
