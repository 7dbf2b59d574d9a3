#include <bimanual/navigation/astar.hpp>
#include <bimanual/navigation/reachability.hpp>
#include <bimanual/navigation/straight_line.hpp>

#include <doctest/doctest.h>

#include <string>

using namespace bimanual;

namespace {

// A 4 m x 4 m room (cell 0.25) with a closet walled off in its far corner.
NavigationGrid room() {
  GridSpec s;
  s.cell = 0.25;
  s.origin_x = 0.0;
  s.origin_z = 0.0;
  s.size_x = 16;
  s.size_z = 16;
  s.blocked = {GridRect{2.0, 2.0, 4.0, 2.2},  // closet wall along z
               GridRect{2.0, 2.0, 2.2, 4.0},  // closet wall along x
               GridRect{0.0, 1.0, 1.0, 1.2}}; // a counter
  return NavigationGrid(s);
}

ObjectPoint point(point_id id, std::string label, Vec3 at, std::optional<Pose> stance) {
  ObjectPoint o;
  o.id = id;
  o.label = std::move(label);
  o.position = at;
  o.stance = stance;
  return o;
}

Scene scene() {
  Scene s;
  s.name = "room";
  s.agent = Pose{Vec3(0.5, 0.0, 0.5), 0.0};
  s.object_points = {
      point(1, "counter", Vec3(0.5, 0.9, 1.1), Pose{Vec3(0.5, 0.0, 0.6), 0.0}),
      point(2, "table", Vec3(3.0, 0.7, 0.5), Pose{Vec3(2.4, 0.0, 0.5), 90.0}),
      point(3, "closet shelf", Vec3(3.5, 1.0, 3.5), Pose{Vec3(3.0, 0.0, 3.0), 45.0}),
      point(4, "counter top", Vec3(0.2, 0.9, 1.1), Pose{Vec3(0.2, 0.0, 1.1), 0.0}),
  };
  return s;
}

} // namespace

TEST_CASE("stances in a walled-off area or in a blocked cell are reported by object point") {
  const GridNavigator nav(room());
  const auto problems = unreachable_stances(scene(), nav);
  REQUIRE(problems.size() == 2);
  CHECK(problems[0].object_point == 3);
  CHECK(problems[0].status == PathStatus::unreachable);
  CHECK(problems[0].label == "closet shelf");
  CHECK(problems[1].object_point == 4);
  CHECK(problems[1].status == PathStatus::goal_blocked);
  CHECK(describe(problems[0]) ==
        "object point 3 (\"closet shelf\"): its stance at (3.00, 3.00) cannot be reached from the agent's start");
  CHECK(describe(problems[1]) == "object point 4 (\"counter top\"): its stance at (0.20, 1.10) lies in a blocked cell");
}

TEST_CASE("every stance is reachable with straight-line walking") {
  CHECK(unreachable_stances(scene(), StraightLineNavigator{}).empty());
}

TEST_CASE("a derived stance is checked like a given one") {
  Scene s = scene();
  s.object_points = {point(7, "closet box", Vec3(3.5, 0.3, 3.9), std::nullopt)};
  const auto problems = unreachable_stances(s, GridNavigator(room()));
  REQUIRE(problems.size() == 1);
  CHECK(problems[0].object_point == 7);
  // The derived stance stands 0.6 m from the point towards the agent: inside the closet.
  CHECK(problems[0].stance.position.x() > 2.2);
  CHECK(problems[0].stance.position.z() > 2.2);
}

TEST_CASE("a start in a blocked cell makes every stance a problem naming the start") {
  Scene s = scene();
  s.agent.position = Vec3(0.5, 0.0, 1.1);  // on the counter
  const auto problems = unreachable_stances(s, GridNavigator(room()));
  REQUIRE(problems.size() == s.object_points.size());
  CHECK(problems[0].status == PathStatus::start_blocked);
  CHECK(describe(problems[0]) == "object point 1 (\"counter\"): the agent's start lies in a blocked cell");
}

TEST_CASE("a plan's walk adds the legs between distinct object points") {
  Scene s = scene();
  Plan plan;
  plan.subgoals.resize(4);
  plan.subgoals[0].object_point = 1;
  plan.subgoals[1].object_point = 1;  // same point: no walk
  plan.subgoals[2].object_point = 2;
  plan.subgoals[3].object_point = 1;
  const StraightLineNavigator line;
  const PlanRoute w = plan_route(s, plan, line);
  REQUIRE(w.ok());
  CHECK(w.legs == 3);
  const double expected = ground_distance(s.agent.position, Vec3(0.5, 0.0, 0.6)) +
                          2.0 * ground_distance(Vec3(0.5, 0.0, 0.6), Vec3(2.4, 0.0, 0.5));
  CHECK(w.length == doctest::Approx(expected));

  const PlanRoute grid = plan_route(s, plan, GridNavigator(room()));
  REQUIRE(grid.ok());
  CHECK(grid.length >= w.length - 1e-9);
}

TEST_CASE("a plan's walk stops at an unreachable or unknown object point") {
  Scene s = scene();
  Plan plan;
  plan.subgoals.resize(3);
  plan.subgoals[0].object_point = 2;
  plan.subgoals[1].object_point = 3;
  plan.subgoals[2].object_point = 1;
  const PlanRoute w = plan_route(s, plan, GridNavigator(room()));
  CHECK_FALSE(w.ok());
  CHECK(w.status == PathStatus::unreachable);
  CHECK(w.failed_at == point_id{3});
  CHECK_FALSE(w.unknown_object_point);
  CHECK(w.legs == 2);

  plan.subgoals[1].object_point = 42;
  const PlanRoute u = plan_route(s, plan, StraightLineNavigator{});
  CHECK_FALSE(u.ok());
  CHECK(u.unknown_object_point);
  CHECK(u.failed_at == point_id{42});
}
