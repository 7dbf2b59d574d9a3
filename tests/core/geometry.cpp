#include <bimanual/core/geometry.hpp>

#include <Eigen/Geometry>
#include <doctest/doctest.h>

using namespace bimanual;

TEST_CASE("heading zero faces +z and has its right at -x") {
  Pose p;
  CHECK(p.forward().isApprox(Vec3(0, 0, 1)));
  CHECK(p.right().isApprox(Vec3(-1, 0, 0)));
}

TEST_CASE("right is forward cross up for any heading") {
  for (double h : {-170.0, -90.0, 0.0, 33.0, 90.0, 180.0}) {
    Pose p{Vec3::Zero(), h};
    CHECK(p.right().isApprox(p.forward().cross(Vec3(0, 1, 0))));
  }
}

TEST_CASE("zone of a point depends on the lateral offset and the mid half-width") {
  Pose stance{Vec3(0, 0, 0), 0.0};  // right is -x
  CHECK(zone_of(stance, Vec3(-0.5, 1.0, 0.5), 0.15) == Zone::right);
  CHECK(zone_of(stance, Vec3(0.5, 1.0, 0.5), 0.15) == Zone::left);
  CHECK(zone_of(stance, Vec3(0.1, 1.0, 0.5), 0.15) == Zone::mid);
  CHECK(zone_of(stance, Vec3(0.1, 1.0, 0.5), 0.05) == Zone::left);
}

TEST_CASE("ground distance ignores height") {
  CHECK(ground_distance(Vec3(0, 0, 0), Vec3(3, 10, 4)) == doctest::Approx(5.0));
}

TEST_CASE("heading towards a point makes forward point at it") {
  const Vec3 from(1, 0, 1), to(3, 0, -1);
  Pose p{from, heading_towards(from, to)};
  CHECK(p.forward().isApprox((to - from).normalized()));
}
