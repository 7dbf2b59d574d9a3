#pragma once
/// @file
/// Lifting pixels into the world: a view (image + camera + optional depth), the `Raycaster` concept
/// (pixel -> hit point, optionally the hit object's id, or a miss with its reason) and the default
/// depth-image raycaster.

#include <bimanual/core/geometry.hpp>
#include <bimanual/error.hpp>
#include <bimanual/grounding/camera.hpp>
#include <bimanual/grounding/image.hpp>
#include <bimanual/io/detail/reader.hpp>

#include <algorithm>
#include <cmath>
#include <concepts>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace bimanual {

/// One captured view: an RGB image, the camera that took it and, for the depth raycaster, a depth
/// image of the same size.
class View {
 public:
  /// A view named `name` (used in messages). An image or depth image whose size differs from the
  /// camera's is a bimanual::error naming the view.
  View(std::string name, RgbImage image, Camera camera, std::optional<DepthImage> depth = std::nullopt)
      : name_(std::move(name)), image_(std::move(image)), camera_(std::move(camera)), depth_(std::move(depth)) {
    require_image_size(camera_.size(), image_.size(), "view \"" + name_ + "\": the RGB image");
    if (depth_) require_image_size(camera_.size(), depth_->size(), "view \"" + name_ + "\": the depth image");
  }
  /// The view's name.
  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  /// The RGB image.
  [[nodiscard]] const RgbImage& image() const noexcept { return image_; }
  /// The camera.
  [[nodiscard]] const Camera& camera() const noexcept { return camera_; }
  /// The depth image, if the view has one.
  [[nodiscard]] const DepthImage* depth() const noexcept { return depth_ ? &*depth_ : nullptr; }

 private:
  std::string name_;
  RgbImage image_;
  Camera camera_;
  std::optional<DepthImage> depth_;
};

/// Where a ray hit.
struct RayHit {
  Vec3 position = Vec3::Zero(); ///< the hit point in the world
  double distance = 0.0;        ///< metres from the camera centre along the ray
  std::string object;           ///< the hit object's id when the raycaster knows it, else empty
};

/// Why a ray gave no point.
enum class RayMiss : unsigned char {
  nothing_hit,   ///< the ray hit nothing (no depth at the pixel: 0, NaN or infinity)
  out_of_range,  ///< the depth lies outside the raycaster's [min, max]
  outside_image, ///< the pixel lies outside the image
  no_depth,      ///< the view has no depth image (depth raycaster only)
};

/// The miss's name as in diagnostics ("nothing_hit", "out_of_range", "outside_image", "no_depth").
[[nodiscard]] constexpr std::string_view to_string(RayMiss m) noexcept {
  switch (m) {
    case RayMiss::nothing_hit: return "nothing_hit";
    case RayMiss::out_of_range: return "out_of_range";
    case RayMiss::outside_image: return "outside_image";
    case RayMiss::no_depth: return "no_depth";
  }
  return "nothing_hit";
}

/// A hit or a miss. Converts from a `RayHit`, a `RayMiss`, `std::nullopt` (nothing hit) and
/// `std::optional<RayHit>`, so a raycaster may return whichever is handiest.
class RayResult {
 public:
  /// A hit.
  RayResult(RayHit hit) : hit_(std::move(hit)) {} // NOLINT(google-explicit-constructor)
  /// A miss for `reason`.
  RayResult(RayMiss reason) noexcept : miss_(reason) {} // NOLINT(google-explicit-constructor)
  /// Nothing hit.
  RayResult(std::nullopt_t) noexcept {} // NOLINT(google-explicit-constructor)
  /// A hit when `hit` holds one, else nothing hit.
  RayResult(std::optional<RayHit> hit) : hit_(std::move(hit)) {} // NOLINT(google-explicit-constructor)

  /// True when the ray hit.
  [[nodiscard]] bool hit() const noexcept { return hit_.has_value(); }
  /// True when the ray hit.
  explicit operator bool() const noexcept { return hit(); }
  /// The hit (only when `hit()`).
  [[nodiscard]] const RayHit& value() const noexcept { return *hit_; }
  /// The hit (only when `hit()`).
  [[nodiscard]] const RayHit* operator->() const noexcept { return &*hit_; }
  /// Why there is no hit (only meaningful when `!hit()`).
  [[nodiscard]] RayMiss miss() const noexcept { return miss_; }

 private:
  std::optional<RayHit> hit_;
  RayMiss miss_ = RayMiss::nothing_hit;
};

namespace grounding_detail {
/// `T` has `raycast(const View&, const Pixel&)` giving something convertible to `RayResult`.
template <class T>
concept has_raycast = requires(T& r, const View& view, const Pixel& px) {
  { r.raycast(view, px) } -> std::convertible_to<RayResult>;
};
} // namespace grounding_detail

/// Lifts a pixel of a view into the world: `raycast(const View&, const Pixel&)` returns a `RayResult`
/// (or `std::optional<RayHit>`). An engine casts `view.camera().ray(px)` into its physics world and may
/// ignore the view's images; the depth raycaster reads the view's depth image.
template <class T>
concept Raycaster = grounding_detail::has_raycast<T>;

/// Compile-time check with a message naming what `T` lacks; use at entry points.
template <class T>
constexpr bool require_raycaster() noexcept {
  static_assert(grounding_detail::has_raycast<T>,
                "a Raycaster needs a member `raycast(const bimanual::View&, const bimanual::Pixel&)` (callable on a "
                "non-const object) returning bimanual::RayResult, bimanual::RayHit or std::optional<bimanual::RayHit>");
  return grounding_detail::has_raycast<T>;
}

/// What a depth value measures.
enum class DepthKind : unsigned char {
  z,     ///< distance along the optical axis (a linearised depth buffer, most depth cameras)
  range, ///< distance from the camera centre along the pixel's ray
};

/// How to read a view's depth image.
struct DepthSettings {
  DepthKind kind = DepthKind::z;                            ///< what a value measures
  double scale = 1.0;                                       ///< metres per stored unit (for integer depth files; 0.001 for millimetres)
  double min = 0.0;                                         ///< nearer depths (metres) are out of range
  double max = std::numeric_limits<double>::infinity();     ///< farther depths (metres) are out of range (a far plane)
};

/// Reads the optional "depth" section of a camera document: {kind: "z" | "range", scale, min, max}
/// (each optional). Throws parse_error.
[[nodiscard]] inline DepthSettings depth_settings_from_json(const io::detail::node& root) {
  DepthSettings s;
  const auto d = root.find("depth");
  if (!d) return s;
  d->require_object();
  if (const auto k = d->find("kind")) {
    const std::string v = k->string();
    if (v == "z")
      s.kind = DepthKind::z;
    else if (v == "range")
      s.kind = DepthKind::range;
    else
      k->fail("\"z\" (along the optical axis) or \"range\" (along the ray)");
  }
  if (const auto f = d->find("scale")) s.scale = f->positive_number();
  if (const auto f = d->find("min")) s.min = f->nonnegative_number();
  if (const auto f = d->find("max")) s.max = f->positive_number();
  if (!(s.max > s.min)) d->at("max").fail("a number above \"min\"");
  return s;
}

/// The default raycaster: reads the depth at the pixel (nearest pixel) from the view's depth image.
/// No depth image: `no_depth`; pixel outside the image: `outside_image`; 0, negative, NaN or infinite
/// depth: `nothing_hit`; a depth below `min` or above `max`: `out_of_range`; otherwise the point the
/// depth places on the pixel's ray. Never throws.
class depth_raycaster {
 public:
  /// A raycaster reading depths as `settings` say.
  explicit depth_raycaster(DepthSettings settings = {}) noexcept : s_(settings) {}
  /// The settings.
  [[nodiscard]] const DepthSettings& settings() const noexcept { return s_; }

  /// The hit at pixel `px` of `view`, or why there is none.
  [[nodiscard]] RayResult raycast(const View& view, const Pixel& px) const {
    const DepthImage* depth = view.depth();
    if (!depth) return RayMiss::no_depth;
    if (!view.camera().in_image(px) || !px.allFinite()) return RayMiss::outside_image;
    const int x = std::clamp(static_cast<int>(std::lround(px.x())), 0, depth->width() - 1);
    const int y = std::clamp(static_cast<int>(std::lround(px.y())), 0, depth->height() - 1);
    const double d = static_cast<double>(depth->at(x, y));
    if (!std::isfinite(d) || !(d > 0.0)) return RayMiss::nothing_hit;
    if (d < s_.min || d > s_.max) return RayMiss::out_of_range;
    const Pixel centre(x, y);
    RayHit hit;
    if (s_.kind == DepthKind::z) {
      hit.position = view.camera().unproject(centre, d);
      hit.distance = (hit.position - view.camera().position()).norm();
    } else {
      hit.position = view.camera().unproject_range(centre, d);
      hit.distance = d;
    }
    return hit;
  }

 private:
  DepthSettings s_;
};

static_assert(Raycaster<depth_raycaster>);

} // namespace bimanual
