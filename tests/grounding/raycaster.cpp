// grounding/raycaster.hpp: views, the Raycaster concept and the depth-image raycaster.

#include <bimanual/grounding/raycaster.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <limits>

using namespace bimanual;

namespace {

/// A user's raycaster against the plane z = 2, reporting an object id.
struct plane_raycaster {
  std::optional<RayHit> raycast(const View& v, const Pixel& px) {
    const Ray r = v.camera().ray(px);
    if (r.direction.z() <= 0) return std::nullopt;
    const double t = (2.0 - r.origin.z()) / r.direction.z();
    return RayHit{r.at(t), t, "wall"};
  }
};
struct no_raycast {
  int cast(const View&) { return 0; }
};

static_assert(Raycaster<depth_raycaster>);
static_assert(Raycaster<plane_raycaster>);
static_assert(!Raycaster<no_raycast>);
static_assert(require_raycaster<plane_raycaster>());

Camera test_camera() { return Camera::look_at({40, 30}, 60.0, Vec3(0, 1, 0), Vec3(0, 1, 2)); }

} // namespace

TEST_CASE("a view refuses images of another size than its camera") {
  const Camera cam = test_camera();
  CHECK_NOTHROW(View("ok", RgbImage({40, 30}), cam, DepthImage({40, 30})));
  CHECK_THROWS_WITH_AS(View("close-up", RgbImage({20, 30}), cam), "view \"close-up\": the RGB image: expected an image of 40x30, got 20x30",
                       error);
  CHECK_THROWS_WITH_AS(View("close-up", RgbImage({40, 30}), cam, DepthImage({40, 31})),
                       "view \"close-up\": the depth image: expected an image of 40x30, got 40x31", error);
}

TEST_CASE("the depth raycaster places z-depth on the pixel's ray") {
  const Camera cam = test_camera();
  DepthImage depth({40, 30}, 2.0f);
  const View v("v", RgbImage({40, 30}), cam, depth);
  depth_raycaster rc;
  const RayResult r = rc.raycast(v, Pixel(5, 7));
  REQUIRE(r.hit());
  CHECK(cam.to_camera(r->position).z() == doctest::Approx(2.0));
  CHECK((cam.project(r->position).value() - Pixel(5, 7)).norm() < 1e-9);
  CHECK(r->distance == doctest::Approx((r->position - cam.position()).norm()));
  CHECK(r->object.empty());
  // The pixel nearest a fractional position is read.
  const RayResult f = rc.raycast(v, Pixel(5.4, 6.6));
  REQUIRE(f.hit());
  CHECK((f->position - r->position).norm() < 1e-12);
}

TEST_CASE("range depth is measured along the ray") {
  const Camera cam = test_camera();
  const View v("v", RgbImage({40, 30}), cam, DepthImage({40, 30}, 3.0f));
  DepthSettings s;
  s.kind = DepthKind::range;
  const RayResult r = depth_raycaster(s).raycast(v, Pixel(0, 0));
  REQUIRE(r.hit());
  CHECK((r->position - cam.position()).norm() == doctest::Approx(3.0));
  CHECK(r->distance == doctest::Approx(3.0));
}

TEST_CASE("a ray that hits nothing, a depth out of range, a pixel outside and a missing depth image are misses") {
  const Camera cam = test_camera();
  DepthImage depth({40, 30}, 2.0f);
  depth.set(1, 1, 0.0f);
  depth.set(2, 1, std::numeric_limits<float>::quiet_NaN());
  depth.set(3, 1, std::numeric_limits<float>::infinity());
  depth.set(4, 1, 9.5f);
  depth.set(5, 1, 0.05f);
  const View v("v", RgbImage({40, 30}), cam, depth);
  DepthSettings s;
  s.min = 0.1;
  s.max = 9.0;
  depth_raycaster rc(s);
  CHECK(rc.raycast(v, Pixel(1, 1)).miss() == RayMiss::nothing_hit);
  CHECK(rc.raycast(v, Pixel(2, 1)).miss() == RayMiss::nothing_hit);
  CHECK(rc.raycast(v, Pixel(3, 1)).miss() == RayMiss::nothing_hit);
  CHECK(rc.raycast(v, Pixel(4, 1)).miss() == RayMiss::out_of_range);
  CHECK(rc.raycast(v, Pixel(5, 1)).miss() == RayMiss::out_of_range);
  CHECK_FALSE(rc.raycast(v, Pixel(4, 1)).hit());
  CHECK(rc.raycast(v, Pixel(-3, 1)).miss() == RayMiss::outside_image);
  CHECK(rc.raycast(v, Pixel(40, 1)).miss() == RayMiss::outside_image);
  const View no_depth("rgb only", RgbImage({40, 30}), cam);
  CHECK(rc.raycast(no_depth, Pixel(1, 1)).miss() == RayMiss::no_depth);
  CHECK(to_string(RayMiss::out_of_range) == "out_of_range");
}

TEST_CASE("a user's raycaster may return an optional hit with an object id") {
  plane_raycaster p;
  const View v("v", RgbImage({40, 30}), test_camera());
  const RayResult r = p.raycast(v, Pixel(20, 15));
  REQUIRE(r.hit());
  CHECK(r->position.z() == doctest::Approx(2.0));
  CHECK(r->object == "wall");
}

TEST_CASE("depth settings are read from a camera document's depth section") {
  const nlohmann::json j = nlohmann::json::parse(R"({"depth": {"kind": "range", "scale": 0.001, "min": 0.2, "max": 8}})");
  const DepthSettings s = depth_settings_from_json(io::detail::node(j, "$", "cam.json"));
  CHECK(s.kind == DepthKind::range);
  CHECK(s.scale == doctest::Approx(0.001));
  CHECK(s.min == doctest::Approx(0.2));
  CHECK(s.max == doctest::Approx(8.0));
  const nlohmann::json none = nlohmann::json::object();
  CHECK(std::isinf(depth_settings_from_json(io::detail::node(none, "$", "cam.json")).max));
  const nlohmann::json bad = nlohmann::json::parse(R"({"depth": {"kind": "disparity"}})");
  CHECK_THROWS_WITH_AS((void)depth_settings_from_json(io::detail::node(bad, "$", "cam.json")),
                       "cam.json: $.depth.kind: expected \"z\" (along the optical axis) or \"range\" (along the ray), got the string \"disparity\"",
                       parse_error);
  const nlohmann::json inverted = nlohmann::json::parse(R"({"depth": {"min": 5, "max": 2}})");
  CHECK_THROWS_AS((void)depth_settings_from_json(io::detail::node(inverted, "$", "cam.json")), parse_error);
}
