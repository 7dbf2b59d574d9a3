#include <bimanual/navigation/straight_line.hpp>

#include <doctest/doctest.h>

using namespace bimanual;

TEST_CASE("straight-line walking goes from the start to the goal on the ground plane") {
  const StraightLineNavigator nav;
  const Pose from{Vec3(1.0, 0.0, 1.0), 90.0};
  const NavigationPath p = nav.path(from, Vec3(4.0, 0.5, 5.0));
  REQUIRE(p.ok());
  CHECK(p.waypoints.size() == 2);
  CHECK(p.waypoints.front() == from.position);
  CHECK(p.waypoints.back() == Vec3(4.0, 0.5, 5.0));
  CHECK(p.length == doctest::Approx(5.0));  // height ignored
}

TEST_CASE("straight-line walking reaches any goal, however far") {
  const StraightLineNavigator nav;
  const NavigationPath p = nav.path(Pose{}, Vec3(-1000.0, 0.0, 0.0));
  CHECK(p.ok());
  CHECK(p.length == doctest::Approx(1000.0));
}
