#include <bimanual/navigation/scene_navigator.hpp>

#include <doctest/doctest.h>

#include <optional>

using namespace bimanual;

namespace {

NavigationGrid walled_grid() {
  GridSpec s;
  s.cell = 0.5;
  s.origin_x = -2.0;
  s.origin_z = -2.0;
  s.size_x = 8;
  s.size_z = 8;
  s.blocked = {GridRect{-2.0, 0.0, 1.0, 0.4}};  // a wall across z = 0.25 from x = -2 to 1
  return NavigationGrid(s);
}

} // namespace

TEST_CASE("a scene without a grid walks straight lines") {
  const SceneNavigator nav;
  CHECK_FALSE(nav.has_grid());
  CHECK(nav.grid() == nullptr);
  const NavigationPath p = nav.path(Pose{Vec3(0.0, 0.0, -1.0), 0.0}, Vec3(0.0, 0.0, 1.0));
  REQUIRE(p.ok());
  CHECK(p.length == doctest::Approx(2.0));
  CHECK_FALSE(SceneNavigator(std::optional<NavigationGrid>{}).has_grid());
}

TEST_CASE("a scene with a grid walks round its obstacles") {
  const SceneNavigator nav(walled_grid());
  REQUIRE(nav.has_grid());
  REQUIRE(nav.grid() != nullptr);
  CHECK(nav.grid()->size_x() == 8);
  const NavigationPath p = nav.path(Pose{Vec3(-0.75, 0.0, -0.75), 0.0}, Vec3(-0.75, 0.0, 0.75));
  REQUIRE(p.ok());
  CHECK(p.length > 2.0);  // the straight line is 1.5 m; the wall ends at x = 1
  CHECK(nav.path(Pose{Vec3(-0.75, 0.0, -0.75), 0.0}, Vec3(-0.75, 0.0, 0.25)).status == PathStatus::goal_blocked);
  CHECK(SceneNavigator(std::optional<NavigationGrid>(walled_grid())).has_grid());
}
