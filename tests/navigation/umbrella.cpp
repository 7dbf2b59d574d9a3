// The navigation umbrella and its file loader compile together with the rest of the library's
// headers in one translation unit (no clashing names), and the umbrella is self-contained.
#include <bimanual/navigation.hpp>
#include <bimanual/io/navigation.hpp>
#include <bimanual/planning/check.hpp>
#include <bimanual/world/simulator.hpp>
#include <bimanual/core.hpp>

#include <doctest/doctest.h>

#include <cmath>

using namespace bimanual;

static_assert(Navigator<GridNavigator> && Navigator<StraightLineNavigator> && Navigator<SceneNavigator>);

TEST_CASE("the navigation umbrella offers the grid, both navigators and the route of a plan") {
  GridSpec s;
  s.cell = 1.0;
  s.size_x = 3;
  s.size_z = 3;
  const SceneNavigator nav{NavigationGrid(s)};
  Scene scene;
  ObjectPoint o;
  o.id = 1;
  o.label = "corner";
  o.position = Vec3(2.5, 0.0, 2.5);
  o.stance = Pose{Vec3(2.5, 0.0, 1.5), 0.0};
  scene.object_points.push_back(o);
  scene.agent = Pose{Vec3(0.5, 0.0, 0.5), 0.0};
  Plan plan;
  plan.subgoals.push_back(Subgoal{1, "go", "", {}});
  const PlanRoute route = plan_route(scene, plan, nav);
  REQUIRE(route.ok());
  CHECK(route.length == doctest::Approx(1.0 + std::sqrt(2.0)));
}
