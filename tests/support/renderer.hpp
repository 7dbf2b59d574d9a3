#pragma once
/// @file
/// A small software renderer for the grounding tests: objects made of boxes and cylinders (with
/// handles, lids, buttons, knobs as parts) drawn by ray casting into RGB, z-depth and per-pixel object
/// and part ids, from a known camera; ground-truth masks per object and per part; exact first hits
/// and distances to parts for checking recovered points; and a detector fixture answering prompts
/// with ground-truth masks.

#include <bimanual/grounding/camera.hpp>
#include <bimanual/grounding/detector.hpp>
#include <bimanual/grounding/image.hpp>
#include <bimanual/grounding/masks.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace bimanual::test {

/// A solid: an oriented box or a cylinder (axis along its local y), placed by `pose` (world from local).
/// The factories set everything; after changing `pose` by hand, call `prepare()`.
struct Shape {
  enum class Kind { box, cylinder };
  Kind kind = Kind::box;                                   ///< box or cylinder
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< world from shape
  Vec3 half = Vec3(0.1, 0.1, 0.1);                         ///< box half extents
  double radius = 0.05;                                    ///< cylinder radius
  double half_height = 0.05;                               ///< cylinder half length along local y

  /// An axis-aligned box centred at `c` with half extents `h`.
  static Shape box(const Vec3& c, const Vec3& h) {
    Shape s;
    s.pose.translation() = c;
    s.half = h;
    s.prepare();
    return s;
  }
  /// A cylinder centred at `c` with its axis along `axis` (a unit vector).
  static Shape cylinder(const Vec3& c, double r, double half_len, const Vec3& axis = Vec3::UnitY()) {
    Shape s;
    s.kind = Kind::cylinder;
    s.pose.translation() = c;
    s.pose.linear() = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitY(), axis.normalized()).toRotationMatrix();
    s.radius = r;
    s.half_height = half_len;
    s.prepare();
    return s;
  }
  /// Caches the pose as plain numbers (the hot loop avoids Eigen, which is slow in debug builds).
  void prepare() {
    for (int i = 0; i < 3; ++i) {
      t_[i] = pose.translation()[i];
      h_[i] = half[i];
      for (int j = 0; j < 3; ++j) r_[3 * i + j] = pose.linear()(i, j);
    }
  }

  /// The nearest t > 1e-9 where the ray meets the solid's surface, and the world normal there.
  [[nodiscard]] std::optional<std::pair<double, Vec3>> intersect(const Ray& ray) const {
    double o[3], d[3], w[3], v[3];
    for (int i = 0; i < 3; ++i) {
      w[i] = ray.origin[i] - t_[i];
      v[i] = ray.direction[i];
    }
    for (int j = 0; j < 3; ++j) { // local = R^T world
      o[j] = r_[j] * w[0] + r_[3 + j] * w[1] + r_[6 + j] * w[2];
      d[j] = r_[j] * v[0] + r_[3 + j] * v[1] + r_[6 + j] * v[2];
    }
    constexpr double inf = std::numeric_limits<double>::infinity();
    double best = inf;
    double n[3] = {0, 0, 0};
    if (kind == Kind::box) {
      double t0 = -inf, t1 = inf;
      int axis0 = -1;
      double sign0 = 0.0;
      for (int a = 0; a < 3; ++a) {
        if (std::abs(d[a]) < 1e-15) {
          if (std::abs(o[a]) > h_[a]) return std::nullopt;
          continue;
        }
        double ta = (-h_[a] - o[a]) / d[a], tb = (h_[a] - o[a]) / d[a];
        double sa = -1.0;
        if (ta > tb) {
          std::swap(ta, tb);
          sa = 1.0;
        }
        if (ta > t0) {
          t0 = ta;
          axis0 = a;
          sign0 = sa;
        }
        t1 = std::min(t1, tb);
      }
      if (t0 > t1 || t1 < 1e-9 || axis0 < 0 || t0 < 1e-9) return std::nullopt; // (the camera is never inside a solid)
      best = t0;
      n[axis0] = sign0;
    } else {
      const double a = d[0] * d[0] + d[2] * d[2];
      if (a > 1e-15) { // side: x^2 + z^2 = r^2, |y| <= h
        const double b = 2 * (o[0] * d[0] + o[2] * d[2]);
        const double c = o[0] * o[0] + o[2] * o[2] - radius * radius;
        const double disc = b * b - 4 * a * c;
        if (disc >= 0) {
          const double t = (-b - std::sqrt(disc)) / (2 * a);
          if (t > 1e-9 && std::abs(o[1] + t * d[1]) <= half_height) {
            best = t;
            const double px = o[0] + t * d[0], pz = o[2] + t * d[2], len = std::hypot(px, pz);
            n[0] = px / len;
            n[2] = pz / len;
          }
        }
      }
      if (std::abs(d[1]) > 1e-15) // caps
        for (double cap : {-half_height, half_height}) {
          const double t = (cap - o[1]) / d[1];
          if (t <= 1e-9 || t >= best) continue;
          const double px = o[0] + t * d[0], pz = o[2] + t * d[2];
          if (px * px + pz * pz <= radius * radius) {
            best = t;
            n[0] = 0;
            n[1] = cap > 0 ? 1 : -1;
            n[2] = 0;
          }
        }
      if (best == inf) return std::nullopt;
    }
    Vec3 world_n;
    for (int i = 0; i < 3; ++i) world_n[i] = r_[3 * i] * n[0] + r_[3 * i + 1] * n[1] + r_[3 * i + 2] * n[2];
    return std::pair{best, world_n};
  }

  /// Distance from `p` to the solid (0 inside).
  [[nodiscard]] double distance(const Vec3& p) const {
    const Vec3 q = pose.inverse(Eigen::Isometry) * p;
    if (kind == Kind::box) {
      const Vec3 e = (q.cwiseAbs() - half).cwiseMax(0.0);
      return e.norm();
    }
    const double radial = std::max(0.0, std::hypot(q.x(), q.z()) - radius);
    const double axial = std::max(0.0, std::abs(q.y()) - half_height);
    return std::hypot(radial, axial);
  }

 private:
  double r_[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  double t_[3] = {0, 0, 0};
  double h_[3] = {0.1, 0.1, 0.1};
};

/// A part of an object (body, handle, lid, button, knob, ...): shapes of one colour.
struct Part {
  std::string name;          ///< e.g. "handle"
  std::vector<Shape> shapes; ///< its solids
  Rgb colour{180, 180, 180}; ///< its flat colour
};

/// An object: named parts.
struct Object {
  std::string name;        ///< e.g. "mug"
  std::vector<Part> parts; ///< its parts
};

/// What a pixel sees.
struct Hit {
  double t = 0.0;      ///< ray distance
  Vec3 point;          ///< world point
  Vec3 normal;         ///< world normal
  int object = -1;     ///< object index, -1 for the floor
  int part = -1;       ///< part index within the object
};

/// Options of a rendering.
struct RenderOptions {
  bool floor = true;                 ///< draw the ground plane y = 0
  Rgb floor_colour{110, 100, 90};    ///< its colour
  Rgb sky{200, 220, 255};            ///< where rays hit nothing (depth 0)
  double floor_extent = 6.0;         ///< the floor ends this far from the origin (|x|, |z|)
};

/// A rendered view: colour, z-depth (0 where nothing is hit) and per-pixel ids.
struct Rendering {
  RgbImage rgb;                 ///< shaded colours
  DepthImage depth;             ///< z-depth in metres
  std::vector<int> object_ids;  ///< per pixel: object index, -1 floor, -2 nothing
  std::vector<int> part_ids;    ///< per pixel: part index, -1 when no object

  /// The object and part seen at (x, y).
  [[nodiscard]] std::pair<int, int> at(int x, int y) const {
    const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(rgb.width()) + static_cast<std::size_t>(x);
    return {object_ids[i], part_ids[i]};
  }
  /// The visible pixels of object `o` (all its parts).
  [[nodiscard]] Mask object_mask(int o) const {
    Mask m(rgb.size());
    for (int y = 0; y < rgb.height(); ++y)
      for (int x = 0; x < rgb.width(); ++x)
        if (at(x, y).first == o) m.set(x, y);
    return m;
  }
  /// The visible pixels of part `p` of object `o`.
  [[nodiscard]] Mask part_mask(int o, int p) const {
    Mask m(rgb.size());
    for (int y = 0; y < rgb.height(); ++y)
      for (int x = 0; x < rgb.width(); ++x)
        if (at(x, y) == std::pair{o, p}) m.set(x, y);
    return m;
  }
};

/// A scene of objects to render.
class RenderScene {
 public:
  std::vector<Object> objects; ///< the objects, indexed in `Hit::object`
  RenderOptions options;       ///< floor and sky

  /// The index of the object named `name` (-1 when none).
  [[nodiscard]] int object_index(const std::string& name) const {
    for (std::size_t i = 0; i < objects.size(); ++i)
      if (objects[i].name == name) return static_cast<int>(i);
    return -1;
  }
  /// The index of part `part` of object `o` (-1 when none).
  [[nodiscard]] int part_index(int o, const std::string& part) const {
    const auto& ps = objects[static_cast<std::size_t>(o)].parts;
    for (std::size_t i = 0; i < ps.size(); ++i)
      if (ps[i].name == part) return static_cast<int>(i);
    return -1;
  }

  /// The first thing `ray` hits.
  [[nodiscard]] std::optional<Hit> first_hit(const Ray& ray) const {
    std::optional<Hit> best;
    for (std::size_t o = 0; o < objects.size(); ++o)
      for (std::size_t p = 0; p < objects[o].parts.size(); ++p)
        for (const Shape& s : objects[o].parts[p].shapes)
          if (const auto h = s.intersect(ray); h && (!best || h->first < best->t))
            best = Hit{h->first, ray.at(h->first), h->second, static_cast<int>(o), static_cast<int>(p)};
    if (options.floor && ray.direction.y() < -1e-12) {
      const double t = -ray.origin.y() / ray.direction.y();
      const Vec3 q = ray.at(t);
      if (t > 0 && (!best || t < best->t) && std::abs(q.x()) <= options.floor_extent && std::abs(q.z()) <= options.floor_extent)
        best = Hit{t, q, Vec3::UnitY(), -1, -1};
    }
    return best;
  }

  /// Distance from `p` to part `part` of object `o`.
  [[nodiscard]] double distance_to_part(const Vec3& p, int o, int part) const {
    double d = std::numeric_limits<double>::infinity();
    for (const Shape& s : objects[static_cast<std::size_t>(o)].parts[static_cast<std::size_t>(part)].shapes) d = std::min(d, s.distance(p));
    return d;
  }
  /// Distance from `p` to object `o` (any part).
  [[nodiscard]] double distance_to_object(const Vec3& p, int o) const {
    double d = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < objects[static_cast<std::size_t>(o)].parts.size(); ++k) d = std::min(d, distance_to_part(p, o, static_cast<int>(k)));
    return d;
  }

  /// Renders the scene as `camera` sees it.
  [[nodiscard]] Rendering render(const Camera& camera) const {
    const ImageSize size = camera.size();
    Rendering r{RgbImage(size), DepthImage(size), std::vector<int>(size.pixels(), -2), std::vector<int>(size.pixels(), -1)};
    const Vec3 light = Vec3(0.3, 1.0, -0.5).normalized();
    for (int y = 0; y < size.height; ++y)
      for (int x = 0; x < size.width; ++x) {
        const Ray ray = camera.ray(Pixel(x, y));
        const auto h = first_hit(ray);
        const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(size.width) + static_cast<std::size_t>(x);
        if (!h) {
          r.rgb.set(x, y, options.sky);
          continue;
        }
        const Rgb base = h->object < 0 ? options.floor_colour
                                       : objects[static_cast<std::size_t>(h->object)].parts[static_cast<std::size_t>(h->part)].colour;
        const double shade = 0.45 + 0.55 * std::max(0.0, h->normal.dot(light));
        const auto ch = [&](std::uint8_t c) { return static_cast<std::uint8_t>(std::clamp(std::lround(c * shade), 0L, 255L)); };
        r.rgb.set(x, y, {ch(base.r), ch(base.g), ch(base.b)});
        r.depth.set(x, y, static_cast<float>(camera.to_camera(h->point).z()));
        r.object_ids[i] = h->object;
        r.part_ids[i] = h->part;
      }
    return r;
  }
};

/// What the detector fixture answers for one prompt: regions of an object (or one of its parts) with a score.
struct TruthAnswer {
  std::string object;     ///< the object's name
  std::string part;       ///< a part's name, or empty for the whole object
  double score = 0.9;     ///< the score reported
  std::string label = {}; ///< the label reported (the prompt when empty)
};

/// A detector fixture: it recognises the renderings it was given by their exact pixels and answers each
/// prompt with the ground-truth visible masks of the configured objects or parts. Regions not visible in
/// the image are not reported. It records the prompts of every call.
class truth_detector {
 public:
  /// Answers over `scene`.
  explicit truth_detector(const RenderScene& scene) : scene_(&scene) {}
  /// Registers a rendering it may be asked about.
  void add(const Rendering& r) { renders_.push_back(&r); }
  /// Makes `prompt` answer with `answers`.
  void answer(const std::string& prompt, std::vector<TruthAnswer> answers) { table_[prompt] = std::move(answers); }
  /// Adds an extra region (e.g. a false positive or a mask of another size) reported for `prompt` on rendering `r`.
  void extra(const Rendering& r, const std::string& prompt, Detection d) { extras_.push_back({&r, prompt, std::move(d)}); }
  /// The prompts of each call so far.
  [[nodiscard]] const std::vector<std::vector<std::string>>& calls() const noexcept { return calls_; }

  /// Detections for `prompts` on `image`; an image it was not given is a bimanual::error.
  std::vector<Detection> detect(const RgbImage& image, const std::vector<std::string>& prompts) {
    calls_.push_back(prompts);
    const Rendering* r = nullptr;
    for (const Rendering* c : renders_)
      if (c->rgb.size() == image.size() && c->rgb.data() == image.data()) r = c;
    if (!r) throw error("truth_detector: an image it does not know");
    std::vector<Detection> out;
    for (const std::string& prompt : prompts) {
      const auto it = table_.find(prompt);
      if (it != table_.end())
        for (const TruthAnswer& a : it->second) {
          const int o = scene_->object_index(a.object);
          if (o < 0) throw error("truth_detector: no object \"" + a.object + "\"");
          Mask m = a.part.empty() ? r->object_mask(o) : r->part_mask(o, scene_->part_index(o, a.part));
          const auto box = m.bounding_box();
          if (!box) continue;
          out.push_back({a.label.empty() ? prompt : a.label, a.score, *box, std::move(m)});
        }
      for (const auto& e : extras_)
        if (e.render == r && e.prompt == prompt) out.push_back(e.detection);
    }
    return out;
  }

 private:
  struct extra_entry {
    const Rendering* render;
    std::string prompt;
    Detection detection;
  };
  const RenderScene* scene_;
  std::vector<const Rendering*> renders_;
  std::map<std::string, std::vector<TruthAnswer>> table_;
  std::vector<extra_entry> extras_;
  std::vector<std::vector<std::string>> calls_;
};

static_assert(Detector<truth_detector>);

} // namespace bimanual::test
