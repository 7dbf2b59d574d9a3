#pragma once
/// @file
/// A pinhole camera: intrinsics, image size and the world-from-camera pose; projecting world points
/// to pixels and pixels to rays; the camera file ("format": "bimanual-camera/1"), see docs/grounding.md.
///
/// Conventions: the camera frame is OpenCV's (x right, y down, z forward); pixel coordinates are
/// (u, v) = (column, row) with integer values at pixel centres, so the image spans [-0.5, width - 0.5].

#include <bimanual/core/geometry.hpp>
#include <bimanual/error.hpp>
#include <bimanual/grounding/image.hpp>
#include <bimanual/io/detail/reader.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>

namespace bimanual {

/// A continuous pixel position (u = column, v = row); integer values are pixel centres.
using Pixel = Eigen::Vector2d;

/// The format tag of camera files.
inline constexpr std::string_view camera_format = "bimanual-camera/1";

/// Pinhole intrinsics in pixels: u = fx * x / z + cx, v = fy * y / z + cy.
struct Intrinsics {
  double fx = 0.0; ///< focal length along u
  double fy = 0.0; ///< focal length along v
  double cx = 0.0; ///< principal point, column
  double cy = 0.0; ///< principal point, row

  /// Square-pixel intrinsics with vertical field of view `fov_y_deg` and the principal point at the image centre.
  [[nodiscard]] static Intrinsics from_fov_y(ImageSize size, double fov_y_deg) noexcept {
    const double f = 0.5 * size.height / std::tan(0.5 * fov_y_deg * std::numbers::pi / 180.0);
    return {f, f, 0.5 * (size.width - 1), 0.5 * (size.height - 1)};
  }
  friend bool operator==(const Intrinsics&, const Intrinsics&) = default;
};

/// A ray in world coordinates.
struct Ray {
  Vec3 origin = Vec3::Zero();       ///< where it starts (the camera centre)
  Vec3 direction = Vec3::UnitZ();   ///< unit direction
  /// The point `t` metres along the ray.
  [[nodiscard]] Vec3 at(double t) const { return origin + t * direction; }
};

/// A calibrated pinhole camera.
class Camera {
 public:
  /// A camera of `size` pixels with `intrinsics` at `world_from_camera` (OpenCV camera frame).
  /// Non-positive or non-finite focal lengths, a non-finite principal point, or a pose whose rotation is
  /// not a rotation are a bimanual::error.
  Camera(ImageSize size, Intrinsics intrinsics, const Eigen::Isometry3d& world_from_camera)
      : size_(size), k_(intrinsics), world_from_camera_(world_from_camera) {
    if (size.width <= 0 || size.height <= 0) throw error("camera: expected an image size above 0, got " + size.to_string());
    if (!(std::isfinite(k_.fx) && k_.fx > 0.0 && std::isfinite(k_.fy) && k_.fy > 0.0))
      throw error("camera: expected focal lengths fx and fy above 0");
    if (!std::isfinite(k_.cx) || !std::isfinite(k_.cy)) throw error("camera: expected a finite principal point");
    if (!is_rotation(world_from_camera_.linear())) throw error("camera: the pose's rotation is not a rotation matrix");
    if (!world_from_camera_.translation().allFinite()) throw error("camera: the pose's position is not finite");
    camera_from_world_ = world_from_camera_.inverse(Eigen::Isometry);
  }

  /// A camera at `eye` looking at `target` with `up` pointing up in the image, vertical field of view
  /// `fov_y_deg` and the principal point at the image centre. `target == eye` or `up` along the view
  /// direction is a bimanual::error.
  [[nodiscard]] static Camera look_at(ImageSize size, double fov_y_deg, const Vec3& eye, const Vec3& target,
                                      const Vec3& up = Vec3::UnitY()) {
    if (!(fov_y_deg > 0.0 && fov_y_deg < 180.0)) throw error("camera: expected a field of view between 0 and 180 degrees");
    return Camera(size, Intrinsics::from_fov_y(size, fov_y_deg), look_at_pose(eye, target, up));
  }

  /// The world-from-camera pose of a camera at `eye` looking at `target` (OpenCV frame, image up along `up`).
  [[nodiscard]] static Eigen::Isometry3d look_at_pose(const Vec3& eye, const Vec3& target, const Vec3& up) {
    const Vec3 d = target - eye;
    if (!(d.norm() > 1e-12)) throw error("camera: look_at target equals the eye position");
    const Vec3 z = d.normalized();
    const Vec3 x0 = z.cross(up);  // camera x = right in the image
    if (!(x0.norm() > 1e-9)) throw error("camera: the up direction is parallel to the view direction");
    const Vec3 x = x0.normalized();
    const Vec3 y = z.cross(x);    // camera y = down in the image
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear().col(0) = x;
    pose.linear().col(1) = y;
    pose.linear().col(2) = z;
    pose.translation() = eye;
    return pose;
  }

  /// The image size.
  [[nodiscard]] ImageSize size() const noexcept { return size_; }
  /// The intrinsics.
  [[nodiscard]] const Intrinsics& intrinsics() const noexcept { return k_; }
  /// The world-from-camera pose (OpenCV camera frame).
  [[nodiscard]] const Eigen::Isometry3d& world_from_camera() const noexcept { return world_from_camera_; }
  /// The camera-from-world pose.
  [[nodiscard]] const Eigen::Isometry3d& camera_from_world() const noexcept { return camera_from_world_; }
  /// The camera centre in the world.
  [[nodiscard]] Vec3 position() const { return world_from_camera_.translation(); }
  /// The optical axis (camera +z) in the world.
  [[nodiscard]] Vec3 forward() const { return world_from_camera_.linear().col(2); }

  /// `world` in camera coordinates.
  [[nodiscard]] Vec3 to_camera(const Vec3& world) const { return camera_from_world_ * world; }
  /// The pixel `world` projects to, or nothing when it lies on or behind the camera plane.
  /// The pixel may lie outside the image; see `in_image`.
  [[nodiscard]] std::optional<Pixel> project(const Vec3& world) const {
    const Vec3 c = to_camera(world);
    if (!(c.z() > 1e-12)) return std::nullopt;
    return Pixel(k_.fx * c.x() / c.z() + k_.cx, k_.fy * c.y() / c.z() + k_.cy);
  }
  /// True when `p` lies within the image ([-0.5, width - 0.5] x [-0.5, height - 0.5]).
  [[nodiscard]] bool in_image(const Pixel& p) const noexcept {
    return p.x() >= -0.5 && p.y() >= -0.5 && p.x() <= size_.width - 0.5 && p.y() <= size_.height - 0.5;
  }
  /// The direction through pixel `p` in camera coordinates, scaled so that its z is 1.
  [[nodiscard]] Vec3 camera_direction(const Pixel& p) const {
    return {(p.x() - k_.cx) / k_.fx, (p.y() - k_.cy) / k_.fy, 1.0};
  }
  /// The world ray through pixel `p`, from the camera centre, with a unit direction.
  [[nodiscard]] Ray ray(const Pixel& p) const {
    return {position(), (world_from_camera_.linear() * camera_direction(p)).normalized()};
  }
  /// The world point seen at pixel `p` at depth `z` along the optical axis.
  [[nodiscard]] Vec3 unproject(const Pixel& p, double z) const { return world_from_camera_ * (camera_direction(p) * z); }
  /// The world point seen at pixel `p` at distance `range` along the ray.
  [[nodiscard]] Vec3 unproject_range(const Pixel& p, double range) const { return ray(p).at(range); }

 private:
  static bool is_rotation(const Eigen::Matrix3d& r) {
    if (!r.allFinite()) return false;
    if (!(r.transpose() * r).isApprox(Eigen::Matrix3d::Identity(), 1e-6)) return false;
    return std::abs(r.determinant() - 1.0) < 1e-6;
  }

  ImageSize size_;
  Intrinsics k_;
  Eigen::Isometry3d world_from_camera_;
  Eigen::Isometry3d camera_from_world_;
};

/// The change of camera frame between OpenCV (x right, y down, z forward) and OpenGL (x right, y up,
/// looking along -z): diag(1, -1, -1), its own inverse. world_from_opencv = world_from_opengl * this.
[[nodiscard]] inline Eigen::Matrix3d opengl_from_opencv() {
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
  m(1, 1) = -1.0;
  m(2, 2) = -1.0;
  return m;
}

namespace grounding_detail {

/// A 3x3 matrix given as three rows of three numbers.
inline Eigen::Matrix3d matrix3_from_json(const io::detail::node& n) {
  if (!n.json().is_array() || n.json().size() != 3) n.fail("three rows of three numbers");
  Eigen::Matrix3d m;
  for (std::size_t r = 0; r < 3; ++r) {
    const io::detail::node row = n[r];
    if (!row.json().is_array() || row.json().size() != 3) row.fail("a row of three numbers");
    for (std::size_t c = 0; c < 3; ++c)
      m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = row[c].number();
  }
  return m;
}

/// A positive integer that fits an image dimension (1 .. 65535).
inline int image_dimension(const io::detail::node& n) {
  if (!n.json().is_number_integer() && !n.json().is_number_unsigned()) n.fail("a whole number of pixels (1 to 65535)");
  const std::int64_t v = n.integer();
  if (v < 1 || v > 65535) n.fail("a whole number of pixels (1 to 65535)");
  return static_cast<int>(v);
}

} // namespace grounding_detail

/// Reads a camera document (see docs/grounding.md): `width`, `height`, `intrinsics` ({fx, fy, cx, cy}
/// or {fov_y_deg}), `pose` ({position} plus one of `look_at` (+ `up`), `rotation` (3 rows,
/// world-from-camera) or `quaternion` [w, x, y, z]) and `axes` ("opencv", the default, or "opengl").
/// Throws parse_error naming the file, the JSON path and what was expected.
[[nodiscard]] inline Camera camera_from_json(const io::detail::node& root) {
  io::detail::require_format(root, camera_format);
  const ImageSize size{grounding_detail::image_dimension(root.at("width")),
                       grounding_detail::image_dimension(root.at("height"))};

  const io::detail::node k = root.at("intrinsics");
  k.require_object();
  Intrinsics in;
  if (const auto fov = k.find("fov_y_deg")) {
    if (k.has("fx") || k.has("fy"))
      throw parse_error(k.file(), k.path(), "either a field \"fov_y_deg\" or fields \"fx\" and \"fy\"", "both");
    const double deg = fov->number();
    if (!(deg > 0.0 && deg < 180.0)) fov->fail("a field of view in degrees between 0 and 180");
    in = Intrinsics::from_fov_y(size, deg);
    if (const auto cx = k.find("cx")) in.cx = cx->number();
    if (const auto cy = k.find("cy")) in.cy = cy->number();
  } else {
    if (!k.has("fx") && !k.has("fy"))
      throw parse_error(k.file(), k.path(), "fields \"fx\", \"fy\", \"cx\", \"cy\" or a field \"fov_y_deg\"", "neither");
    in.fx = k.at("fx").positive_number();
    in.fy = k.at("fy").positive_number();
    in.cx = k.at("cx").number();
    in.cy = k.at("cy").number();
  }

  bool opengl = false;
  if (const auto a = root.find("axes")) {
    const std::string s = a->string();
    if (s == "opengl")
      opengl = true;
    else if (s != "opencv")
      a->fail("\"opencv\" (x right, y down, z forward) or \"opengl\" (x right, y up, looking along -z)");
  }

  const io::detail::node p = root.at("pose");
  p.require_object();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = p.at("position").vec3();
  const int given = (p.has("look_at") ? 1 : 0) + (p.has("rotation") ? 1 : 0) + (p.has("quaternion") ? 1 : 0);
  if (given != 1)
    throw parse_error(p.file(), p.path(), "exactly one of the fields \"look_at\", \"rotation\", \"quaternion\"",
                      given == 0 ? "none" : std::to_string(given) + " of them");
  if (const auto t = p.find("look_at")) {
    const Vec3 target = t->vec3();
    const Vec3 up = p.find("up") ? p.at("up").vec3() : Vec3(Vec3::UnitY());
    if ((target - pose.translation()).norm() < 1e-12) t->fail("a point other than the camera position");
    if ((target - pose.translation()).normalized().cross(up).norm() < 1e-9)
      throw parse_error(p.file(), p.path() + ".up", "a direction not parallel to the view direction", "a parallel one");
    pose = Camera::look_at_pose(pose.translation(), target, up);
  } else {
    Eigen::Matrix3d r;
    if (const auto m = p.find("rotation")) {
      r = grounding_detail::matrix3_from_json(*m);
      const bool ok = (r.transpose() * r).isApprox(Eigen::Matrix3d::Identity(), 1e-6) && std::abs(r.determinant() - 1.0) < 1e-6;
      if (!ok) m->fail("a rotation matrix (orthonormal rows, determinant 1)", "a matrix that is not a rotation");
    } else {
      const io::detail::node q = p.at("quaternion");
      if (!q.json().is_array() || q.json().size() != 4) q.fail("an array of four numbers [w, x, y, z]");
      Eigen::Quaterniond quat(q[0].number(), q[1].number(), q[2].number(), q[3].number());
      if (!(quat.norm() > 1e-9)) q.fail("a quaternion of non-zero length");
      r = quat.normalized().toRotationMatrix();
    }
    if (opengl) r = r * opengl_from_opencv();
    pose.linear() = r;
  }
  return Camera(size, in, pose);
}

/// Parses camera text; `source_label` (a path or a label) is the "file" of every error.
[[nodiscard]] inline Camera parse_camera(std::string_view text, const std::string& source_label) {
  const nlohmann::json j = io::detail::parse_json(text, source_label);
  return camera_from_json(io::detail::node(j, "$", source_label));
}

/// Reads the camera file at `path`. Throws file_error or parse_error.
[[nodiscard]] inline Camera load_camera(const std::string& path) { return parse_camera(io::detail::read_text_file(path), path); }

/// The camera as a document: explicit intrinsics and a rotation matrix in the OpenCV frame.
[[nodiscard]] inline nlohmann::ordered_json camera_to_json(const Camera& c) {
  nlohmann::ordered_json j;
  j["format"] = std::string(camera_format);
  j["width"] = c.size().width;
  j["height"] = c.size().height;
  j["intrinsics"] = {{"fx", c.intrinsics().fx}, {"fy", c.intrinsics().fy}, {"cx", c.intrinsics().cx}, {"cy", c.intrinsics().cy}};
  const Vec3 t = c.position();
  const Eigen::Matrix3d& r = c.world_from_camera().linear();
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (int i = 0; i < 3; ++i) rows.push_back({r(i, 0), r(i, 1), r(i, 2)});
  j["pose"] = {{"position", {t.x(), t.y(), t.z()}}, {"rotation", rows}};
  j["axes"] = "opencv";
  return j;
}

} // namespace bimanual
