// grounding/camera.hpp: projection, rays, look-at poses and the camera file.

#include <bimanual/grounding/camera.hpp>

#include <doctest/doctest.h>

#include <string>

using namespace bimanual;

namespace {

std::string camera_text(const std::string& body) { return "{\"format\": \"bimanual-camera/1\", " + body + "}"; }

const std::string good_body =
    "\"width\": 320, \"height\": 240, \"intrinsics\": {\"fx\": 300, \"fy\": 310, \"cx\": 160, \"cy\": 118},"
    "\"pose\": {\"position\": [0, 1.5, -2], \"look_at\": [0, 0.5, 1]}";

std::string error_of(const std::string& text) {
  try {
    (void)parse_camera(text, "cam.json");
  } catch (const parse_error& e) {
    return e.what();
  }
  return "";
}

} // namespace

TEST_CASE("a world point projects to the pixel whose ray passes through it") {
  const Camera cam = Camera::look_at({320, 240}, 60.0, Vec3(0.2, 1.6, -1.0), Vec3(0.0, 0.7, 1.5));
  for (const Vec3& p : {Vec3(0.0, 0.7, 1.5), Vec3(0.4, 0.9, 1.0), Vec3(-0.5, 0.2, 2.5)}) {
    const auto px = cam.project(p);
    REQUIRE(px);
    CHECK(cam.in_image(*px));
    const Ray r = cam.ray(*px);
    const Vec3 along = p - r.origin;
    CHECK((along.normalized() - r.direction).norm() < 1e-9);
    const double z = cam.to_camera(p).z();
    CHECK((cam.unproject(*px, z) - p).norm() < 1e-9);
    CHECK((cam.unproject_range(*px, along.norm()) - p).norm() < 1e-9);
  }
}

TEST_CASE("the look-at target projects to the principal point and image up is world up") {
  const Camera cam = Camera::look_at({320, 240}, 60.0, Vec3(0, 1, 0), Vec3(0, 1, 3));
  const auto c = cam.project(Vec3(0, 1, 3));
  REQUIRE(c);
  CHECK(c->x() == doctest::Approx(159.5));
  CHECK(c->y() == doctest::Approx(119.5));
  const auto above = cam.project(Vec3(0, 1.5, 3));
  REQUIRE(above);
  CHECK(above->y() < c->y()); // higher in the world is higher in the image (smaller row)
  const auto right = cam.project(Vec3(-0.5, 1, 3)); // looking along +z with y up, the camera's right is -x
  REQUIRE(right);
  CHECK(right->x() > c->x());
  // A 60 degree vertical field of view: the top edge of the image is 30 degrees up.
  const Ray top = cam.ray(Pixel(159.5, -0.5));
  CHECK(std::asin(top.direction.y()) * 180.0 / std::numbers::pi == doctest::Approx(30.0));
}

TEST_CASE("points behind the camera do not project") {
  const Camera cam = Camera::look_at({160, 120}, 60.0, Vec3(0, 1, 0), Vec3(0, 1, 3));
  CHECK_FALSE(cam.project(Vec3(0, 1, -1)).has_value());
  const auto outside = cam.project(Vec3(10, 1, 1));
  REQUIRE(outside);
  CHECK_FALSE(cam.in_image(*outside));
}

TEST_CASE("a camera file with explicit intrinsics and a look-at pose loads") {
  const Camera cam = parse_camera(camera_text(good_body), "cam.json");
  CHECK(cam.size() == ImageSize{320, 240});
  CHECK(cam.intrinsics() == Intrinsics{300, 310, 160, 118});
  const auto px = cam.project(Vec3(0, 0.5, 1));
  REQUIRE(px);
  CHECK(px->x() == doctest::Approx(160));
  CHECK(px->y() == doctest::Approx(118));
}

TEST_CASE("a camera file round-trips through camera_to_json") {
  const Camera a = Camera::look_at({200, 100}, 50.0, Vec3(1, 2, 3), Vec3(0, 0.5, 0));
  const Camera b = parse_camera(camera_to_json(a).dump(), "roundtrip");
  CHECK(b.size() == a.size());
  CHECK(b.world_from_camera().matrix().isApprox(a.world_from_camera().matrix(), 1e-12));
  CHECK(b.intrinsics() == a.intrinsics());
}

TEST_CASE("an OpenGL-frame rotation and a quaternion give the same camera as look-at") {
  const Camera ref = Camera::look_at({160, 120}, 60.0, Vec3(0, 1, 0), Vec3(0, 1, 3));
  // OpenGL: looking along -z of the camera; the world view direction is +z, so the GL frame is a
  // half turn about y: x_gl = -x_world, y_gl = y, z_gl = -z_world.
  const std::string rotation = camera_text(
      "\"width\": 160, \"height\": 120, \"intrinsics\": {\"fov_y_deg\": 60}, \"axes\": \"opengl\","
      "\"pose\": {\"position\": [0, 1, 0], \"rotation\": [[-1, 0, 0], [0, 1, 0], [0, 0, -1]]}");
  const Camera gl = parse_camera(rotation, "gl.json");
  CHECK(gl.world_from_camera().matrix().isApprox(ref.world_from_camera().matrix(), 1e-12));
  const std::string quat = camera_text(
      "\"width\": 160, \"height\": 120, \"intrinsics\": {\"fov_y_deg\": 60}, \"axes\": \"opengl\","
      "\"pose\": {\"position\": [0, 1, 0], \"quaternion\": [0, 0, 1, 0]}");
  CHECK(parse_camera(quat, "q.json").world_from_camera().matrix().isApprox(ref.world_from_camera().matrix(), 1e-12));
}

TEST_CASE("a missing camera field is an error naming the file, the path and the field") {
  const std::string no_fx = camera_text(
      "\"width\": 320, \"height\": 240, \"intrinsics\": {\"fy\": 300, \"cx\": 160, \"cy\": 120},"
      "\"pose\": {\"position\": [0, 1, 0], \"look_at\": [0, 1, 1]}");
  CHECK(error_of(no_fx) == "cam.json: $.intrinsics: expected a field \"fx\", got none");
  const std::string no_pose = camera_text("\"width\": 320, \"height\": 240, \"intrinsics\": {\"fov_y_deg\": 60}");
  CHECK(error_of(no_pose) == "cam.json: $: expected a field \"pose\", got none");
  const std::string no_height = camera_text("\"width\": 320, \"intrinsics\": {\"fov_y_deg\": 60}, \"pose\": {\"position\": [0,0,0], \"look_at\": [0,0,1]}");
  CHECK(error_of(no_height) == "cam.json: $: expected a field \"height\", got none");
  CHECK(error_of("{\"width\": 3}").find("\"format\"") != std::string::npos);
}

TEST_CASE("bad camera values are errors naming their JSON path") {
  CHECK(error_of(camera_text("\"width\": 0, \"height\": 240, \"intrinsics\": {\"fov_y_deg\": 60}, \"pose\": {\"position\": [0,0,0], \"look_at\": [0,0,1]}"))
            .find("$.width: expected a whole number of pixels") != std::string::npos);
  CHECK(error_of(camera_text("\"width\": 10, \"height\": 10, \"intrinsics\": {\"fx\": -1, \"fy\": 1, \"cx\": 0, \"cy\": 0}, \"pose\": {\"position\": [0,0,0], \"look_at\": [0,0,1]}"))
            .find("$.intrinsics.fx: expected a number greater than 0") != std::string::npos);
  CHECK(error_of(camera_text("\"width\": 10, \"height\": 10, \"intrinsics\": {\"fov_y_deg\": 200}, \"pose\": {\"position\": [0,0,0], \"look_at\": [0,0,1]}"))
            .find("$.intrinsics.fov_y_deg") != std::string::npos);
  CHECK(error_of(camera_text("\"width\": 10, \"height\": 10, \"intrinsics\": {\"fov_y_deg\": 60}, \"pose\": {\"position\": [0,0,0], \"rotation\": [[2,0,0],[0,1,0],[0,0,1]]}"))
            .find("$.pose.rotation: expected a rotation matrix") != std::string::npos);
  CHECK(error_of(camera_text("\"width\": 10, \"height\": 10, \"intrinsics\": {\"fov_y_deg\": 60}, \"pose\": {\"position\": [0,0,0]}"))
            .find("$.pose: expected exactly one of the fields \"look_at\", \"rotation\", \"quaternion\", got none") != std::string::npos);
  CHECK(error_of(camera_text("\"width\": 10, \"height\": 10, \"intrinsics\": {\"fov_y_deg\": 60}, \"pose\": {\"position\": [0,0,0], \"look_at\": [0,1,0]}"))
            .find("$.pose.up: expected a direction not parallel to the view direction") != std::string::npos);
  CHECK(error_of(camera_text("\"width\": 10, \"height\": 10, \"intrinsics\": {\"fov_y_deg\": 60}, \"axes\": \"unity\", \"pose\": {\"position\": [0,0,0], \"look_at\": [0,0,1]}"))
            .find("$.axes: expected \"opencv\"") != std::string::npos);
}

TEST_CASE("a field of view and focal lengths together are refused") {
  CHECK(error_of(camera_text("\"width\": 10, \"height\": 10, \"intrinsics\": {\"fov_y_deg\": 60, \"fx\": 5}, \"pose\": {\"position\": [0,0,0], \"look_at\": [0,0,1]}")) ==
        "cam.json: $.intrinsics: expected either a field \"fov_y_deg\" or fields \"fx\" and \"fy\", got both");
}

TEST_CASE("a camera that cannot exist is refused when built in code") {
  CHECK_THROWS_AS(Camera({0, 10}, Intrinsics{1, 1, 0, 0}, Eigen::Isometry3d::Identity()), error);
  CHECK_THROWS_AS(Camera({10, 10}, Intrinsics{0, 1, 0, 0}, Eigen::Isometry3d::Identity()), error);
  Eigen::Isometry3d mirrored = Eigen::Isometry3d::Identity();
  mirrored.linear()(0, 0) = -1.0;
  CHECK_THROWS_AS(Camera({10, 10}, Intrinsics{1, 1, 0, 0}, mirrored), error);
  CHECK_THROWS_AS((void)Camera::look_at({10, 10}, 60.0, Vec3(0, 0, 0), Vec3(0, 0, 0)), error);
}

TEST_CASE("a camera file that cannot be read is a file error") {
  CHECK_THROWS_AS((void)load_camera("/nonexistent/cam.json"), file_error);
}
