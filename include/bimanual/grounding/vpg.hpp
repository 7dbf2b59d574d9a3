#pragma once
/// @file
/// Visual Point Grounding: from an overview view, close-up views, a detector, a raycaster and a vision
/// model to a grounded scene (O, P) with its adjacency graph, written as a "bimanual-scene/1" file.
///
/// Object points: the model names the task-relevant objects of the overview image (guided by the scene
/// label and the command list), the detector finds them, each mask's interior point is raycast, and
/// duplicates of one label within `object_merge_distance` become one point. Interaction points: for each
/// object point a close-up view, the detector with the part prompts ("graspable", "handle", "knob") plus
/// the object's label, a Set-of-Marks image, the model's descriptors through a JSON Schema, and a raycast
/// per mark; marks the model calls siblings share one object name. docs/grounding.md tells the whole story.

#include <bimanual/core/geometry.hpp>
#include <bimanual/core/ids.hpp>
#include <bimanual/core/points.hpp>
#include <bimanual/core/scene.hpp>
#include <bimanual/error.hpp>
#include <bimanual/graph/adjacency.hpp>
#include <bimanual/grounding/camera.hpp>
#include <bimanual/grounding/detector.hpp>
#include <bimanual/grounding/image.hpp>
#include <bimanual/grounding/masks.hpp>
#include <bimanual/grounding/png.hpp>
#include <bimanual/grounding/prompts.hpp>
#include <bimanual/grounding/raycaster.hpp>
#include <bimanual/grounding/set_of_marks.hpp>
#include <bimanual/io/scene.hpp>
#include <bimanual/model/concepts.hpp>

#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <numeric>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace bimanual {

/// What VPG knows about the scene besides its images: names, the command list and the agent.
struct SceneInfo {
  std::string name;                  ///< machine name of the scene written
  std::string label;                 ///< scene label l_scene, e.g. "Convenience Store"
  std::vector<std::string> commands; ///< candidate command list L_command
  Pose agent;                        ///< where the agent starts
  BodyParams body;                   ///< reach and zone parameters written to the scene
};

/// Options of a VPG run. Distances in metres, areas in pixels.
struct VpgOptions {
  double min_score = 0.35;                 ///< detections scoring below are dropped (`below_score`)
  InteriorOptions interior;                ///< how the pixel to raycast is chosen, and the smallest usable mask
  std::vector<std::string> object_labels;  ///< when not empty, these labels are used and the model is not asked to name objects
  std::size_t max_objects = 30;            ///< at most this many object labels are sent to the detector
  double object_merge_distance = 0.5;      ///< same-label object points this close (3D) become one (the higher score wins)
  std::vector<std::string> part_prompts{"graspable", "handle", "knob"}; ///< prompts for parts, besides the object's label
  bool prompt_object_label = true;         ///< add the object point's label to the part prompts
  double duplicate_iou = 0.8;              ///< in a close-up, detections overlapping this much are one mark (the higher score wins)
  double max_part_distance = 1.0;          ///< parts whose hit lies farther (3D) from their object point are dropped
  double interaction_merge_distance = 0.03; ///< a part this close to an earlier point with the same part name is that point
  std::size_t max_marks = 20;              ///< at most this many marks per close-up (the highest scores)
  point_id first_object_id = 1;            ///< the first object point's id; later ones count up
  point_id id_stride = 100;                ///< interaction point id = object point id x stride + mark number
  int model_attempts = 2;                  ///< calls per question when answers fail validation (the error is sent back)
  double adjacency_threshold = 1.5;        ///< object points this close (3D) are adjacent in the graph
  std::optional<double> temperature = 0.0; ///< sampling temperature of model calls (server default when empty)
  std::optional<std::int64_t> seed;        ///< sampling seed of model calls
  ImageDetail image_detail = ImageDetail::high; ///< how closely the model looks at images
  MarkStyle marks;                         ///< how Set-of-Marks images are drawn
};

/// What happened to a detection, a view or an answer that did not become a point.
enum class VpgIssue : unsigned char {
  below_score,              ///< a detection scored below `min_score`
  mask_rejected,            ///< a mask was empty or too small
  ray_missed,               ///< the raycast at the interior point gave no hit
  duplicate_detection,      ///< a close-up detection overlapped a better one (`duplicate_iou`)
  too_far_from_object,      ///< a part's hit lay beyond `max_part_distance` from its object point
  too_many_marks,           ///< a close-up had more usable parts than `max_marks`
  too_many_objects,         ///< the model named more objects than `max_objects`
  merged_object_point,      ///< a detection was merged into an object point of the same label
  merged_interaction_point, ///< a part was merged into an earlier point (`interaction_merge_distance`)
  not_described,            ///< the model did not describe a mark
  model_answer_invalid,     ///< an answer failed validation on every attempt (or was refused or cut short)
  no_local_view,            ///< no close-up view was found for an object point
  nothing_detected,         ///< the detector found nothing usable in a view
};

/// The issue's name as in reports ("below_score", ...).
[[nodiscard]] constexpr std::string_view to_string(VpgIssue i) noexcept {
  switch (i) {
    case VpgIssue::below_score: return "below_score";
    case VpgIssue::mask_rejected: return "mask_rejected";
    case VpgIssue::ray_missed: return "ray_missed";
    case VpgIssue::duplicate_detection: return "duplicate_detection";
    case VpgIssue::too_far_from_object: return "too_far_from_object";
    case VpgIssue::too_many_marks: return "too_many_marks";
    case VpgIssue::too_many_objects: return "too_many_objects";
    case VpgIssue::merged_object_point: return "merged_object_point";
    case VpgIssue::merged_interaction_point: return "merged_interaction_point";
    case VpgIssue::not_described: return "not_described";
    case VpgIssue::model_answer_invalid: return "model_answer_invalid";
    case VpgIssue::no_local_view: return "no_local_view";
    case VpgIssue::nothing_detected: return "nothing_detected";
  }
  return "below_score";
}

/// One reported issue.
struct VpgDiagnostic {
  VpgIssue issue = VpgIssue::below_score; ///< what happened
  std::string view;                       ///< the view it happened in ("" for none)
  std::string label;                      ///< the detection's label or the object's, when there is one
  std::string message;                    ///< a sentence for people
};

/// A detection that reached the world: its interior pixel and its hit.
struct LiftedDetection {
  Detection detection;    ///< as the detector gave it
  InteriorPoint interior; ///< the pixel raycast
  RayHit hit;             ///< where the ray hit
};

/// One part found in a close-up, with the model's description.
struct GroundedPart {
  int mark = 0;                ///< the number drawn on it
  LiftedDetection lifted;      ///< the detection, its pixel and its hit
  MarkDescription description; ///< what the model said about it
};

/// The result of one close-up.
struct LocalGrounding {
  point_id object_point = 0;       ///< the object point it belongs to
  std::string view;                ///< the close-up view's name
  RgbImage marked_image;           ///< the Set-of-Marks image sent to the model (empty when nothing was marked)
  std::vector<GroundedPart> parts; ///< the described parts, by mark number
};

/// Everything a VPG run produced.
struct VpgResult {
  Scene scene;                             ///< the grounded scene (O, P)
  adjacency_graph graph;                   ///< O_adj over the object points
  std::vector<std::string> object_labels;  ///< the labels sent to the detector for the overview
  std::vector<LocalGrounding> locals;      ///< one per object point with a close-up
  std::vector<VpgDiagnostic> diagnostics;  ///< what did not become a point, and why
  Usage usage;                             ///< token counts of every model call
  int model_calls = 0;                     ///< chat calls made

  /// The diagnostics with issue `i`.
  [[nodiscard]] std::vector<const VpgDiagnostic*> issues(VpgIssue i) const {
    std::vector<const VpgDiagnostic*> out;
    for (const auto& d : diagnostics)
      if (d.issue == i) out.push_back(&d);
    return out;
  }
};

// ---------------------------------------------------------------------------------------------
// Close-up views

namespace grounding_detail {
/// `T` has `local_view(const ObjectPoint&)` giving an optional view.
template <class T>
concept has_local_view = requires(T& s, const ObjectPoint& o) {
  { s.local_view(o) } -> std::convertible_to<std::optional<View>>;
};
} // namespace grounding_detail

/// Gives the close-up view of an object point: `std::optional<View> local_view(const ObjectPoint&)`.
/// An engine renders one on demand (a camera placed before the point); `view_set` picks among views
/// captured beforehand.
template <class T>
concept ViewSource = grounding_detail::has_local_view<T>;

/// Compile-time check with a message naming what `T` lacks; use at entry points.
template <class T>
constexpr bool require_view_source() noexcept {
  static_assert(grounding_detail::has_local_view<T>,
                "a ViewSource needs a member `std::optional<bimanual::View> local_view(const bimanual::ObjectPoint&)` "
                "(callable on a non-const object)");
  return grounding_detail::has_local_view<T>;
}

/// Close-up views captured beforehand. For an object point it picks the view that sees the point
/// (projecting inside the image, at least `margin` of the image size from its edges, and, when the view has
/// depth, not hidden behind something nearer by more than `occlusion_tolerance`) from the shortest distance.
class view_set {
 public:
  /// An empty set.
  view_set() = default;
  /// A set of `views`.
  explicit view_set(std::vector<View> views) : views_(std::move(views)) {}
  /// Adds a view.
  void add(View v) { views_.push_back(std::move(v)); }
  /// The views.
  [[nodiscard]] const std::vector<View>& views() const noexcept { return views_; }

  double margin = 0.05;              ///< fraction of the image size kept clear at each edge
  double occlusion_tolerance = 0.15; ///< metres a depth may lie in front of the point before it counts as hidden

  /// The index of the view for `o`, or nothing when no view sees it.
  [[nodiscard]] std::optional<std::size_t> pick(const ObjectPoint& o) const {
    std::optional<std::size_t> best;
    double best_d = 0.0;
    for (std::size_t i = 0; i < views_.size(); ++i) {
      const Camera& c = views_[i].camera();
      const auto px = c.project(o.position);
      if (!px) continue;
      const double mx = margin * c.size().width, my = margin * c.size().height;
      if (px->x() < mx - 0.5 || px->y() < my - 0.5 || px->x() > c.size().width - 0.5 - mx || px->y() > c.size().height - 0.5 - my)
        continue;
      if (const DepthImage* depth = views_[i].depth()) {
        const int x = std::clamp(static_cast<int>(std::lround(px->x())), 0, depth->width() - 1);
        const int y = std::clamp(static_cast<int>(std::lround(px->y())), 0, depth->height() - 1);
        const double seen = depth->at(x, y), z = c.to_camera(o.position).z();
        if (std::isfinite(seen) && seen > 0.0 && seen < z - occlusion_tolerance) continue;
      }
      const double d = (c.position() - o.position).norm();
      if (!best || d < best_d) {
        best = i;
        best_d = d;
      }
    }
    return best;
  }
  /// The view for `o` (a copy), or nothing.
  [[nodiscard]] std::optional<View> local_view(const ObjectPoint& o) const {
    const auto i = pick(o);
    if (!i) return std::nullopt;
    return views_[*i];
  }

 private:
  std::vector<View> views_;
};

static_assert(ViewSource<view_set>);

// ---------------------------------------------------------------------------------------------
// The steps

namespace grounding_detail {

/// Checks detections against the view, drops those below the score, (optionally) near-duplicate
/// masks, unusable masks and rays that miss; reports each drop. Sorted by score, highest first.
template <class Ray>
std::vector<LiftedDetection> lift_detections(const View& view, std::vector<Detection> detections, Ray& raycaster,
                                             const VpgOptions& options, bool dedupe_across_labels,
                                             std::vector<VpgDiagnostic>& report) {
  check_detections(detections, view.image().size(), "view \"" + view.name() + "\"");
  std::stable_sort(detections.begin(), detections.end(), [](const Detection& a, const Detection& b) { return a.score > b.score; });
  std::vector<LiftedDetection> out;
  for (Detection& d : detections) {
    if (d.score < options.min_score) {
      report.push_back({VpgIssue::below_score, view.name(), d.label,
                        "a detection of \"" + d.label + "\" scored " + std::to_string(d.score) + ", below " + std::to_string(options.min_score)});
      continue;
    }
    bool duplicate = false;
    for (const LiftedDetection& k : out) {
      if (!dedupe_across_labels && !iequals(k.detection.label, d.label)) continue;
      if (iou(k.detection.mask, d.mask) >= options.duplicate_iou) {
        duplicate = true;
        report.push_back({VpgIssue::duplicate_detection, view.name(), d.label,
                          "a detection of \"" + d.label + "\" overlaps the better detection of \"" + k.detection.label + "\""});
        break;
      }
    }
    if (duplicate) continue;
    const InteriorResult ip = interior_point(d.mask, options.interior);
    if (!ip) {
      report.push_back({VpgIssue::mask_rejected, view.name(), d.label,
                        "the mask of \"" + d.label + "\" is " + std::string(to_string(ip.rejection)) + " (" +
                            std::to_string(d.mask.area()) + " pixels, at least " + std::to_string(options.interior.min_area) + " needed)"});
      continue;
    }
    const Pixel px(ip.point->pixel.x, ip.point->pixel.y);
    const RayResult r = raycaster.raycast(view, px);
    if (!r.hit()) {
      report.push_back({VpgIssue::ray_missed, view.name(), d.label,
                        "the ray through pixel (" + std::to_string(ip.point->pixel.x) + ", " + std::to_string(ip.point->pixel.y) +
                            ") of \"" + d.label + "\" gave no point (" + std::string(to_string(r.miss())) + ")"});
      continue;
    }
    out.push_back({std::move(d), *ip.point, r.value()});
  }
  return out;
}

/// Asks `model` with `request` until `parse` accepts the answer or `attempts` calls were made; each
/// rejected answer goes back to the model with the reason. Nothing when every answer was rejected.
template <class Model, class Parse>
auto ask(Model& model, ChatRequest request, const Parse& parse, const VpgOptions& options, VpgResult& result,
         const std::string& view, const std::string& label, const std::string& question)
    -> std::optional<decltype(parse(std::string_view{}))> {
  request.temperature = options.temperature;
  request.seed = options.seed;
  std::string last;
  for (int attempt = 0; attempt < std::max(1, options.model_attempts); ++attempt) {
    const ChatResponse a = model.chat(request);
    ++result.model_calls;
    result.usage += a.usage;
    try {
      if (a.refused()) throw error("the model refused: " + a.refusal);
      if (a.cut_by_length()) throw error("the answer was cut off by the token limit");
      return parse(std::string_view(a.text));
    } catch (const error& e) {
      last = e.what();
      request.messages.push_back(Message::assistant(a.text));
      request.messages.push_back(rejected_answer_message(last));
    }
  }
  result.diagnostics.push_back({VpgIssue::model_answer_invalid, view, label, question + ": " + last});
  return std::nullopt;
}

/// Union-find over small index sets.
class groups {
 public:
  explicit groups(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), std::size_t{0}); }
  std::size_t find(std::size_t i) {
    while (parent_[i] != i) i = parent_[i] = parent_[parent_[i]];
    return i;
  }
  void unite(std::size_t a, std::size_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<std::size_t> parent_;
};

} // namespace grounding_detail

/// Object-point generation on the overview view: the object labels (from the options, or named by the
/// model), detection, interior points, raycasts, and same-label merging. Ids count up from
/// `options.first_object_id` in order of score. Fills `result.object_labels` and its diagnostics.
template <class Model, class Det, class Ray>
[[nodiscard]] std::vector<ObjectPoint> generate_object_points(const SceneInfo& info, const View& overview, Model& model, Det& detector,
                                                              Ray& raycaster, const VpgOptions& options, VpgResult& result) {
  static_assert(require_model_client<Model>());
  static_assert(require_detector<Det>());
  static_assert(require_raycaster<Ray>());
  std::vector<std::string> labels = options.object_labels;
  if (labels.empty()) {
    const auto named = grounding_detail::ask(
        model, object_naming_request(info.label, info.commands, png_data_url(overview.image()), options.image_detail),
        [](std::string_view text) { return parse_object_names(text); }, options, result, overview.name(), "",
        "naming the objects of the overview");
    if (!named) return {};
    labels = *named;
  }
  if (labels.size() > options.max_objects) {
    for (std::size_t i = options.max_objects; i < labels.size(); ++i)
      result.diagnostics.push_back({VpgIssue::too_many_objects, overview.name(), labels[i],
                                    "\"" + labels[i] + "\" was left out: at most " + std::to_string(options.max_objects) + " objects"});
    labels.resize(options.max_objects);
  }
  result.object_labels = labels;

  std::vector<LiftedDetection> lifted = grounding_detail::lift_detections(
      overview, detector.detect(overview.image(), labels), raycaster, options, false, result.diagnostics);
  if (lifted.empty())
    result.diagnostics.push_back({VpgIssue::nothing_detected, overview.name(), "", "no detection of the overview became an object point"});

  std::vector<ObjectPoint> out;
  std::vector<std::string> hit_objects;
  for (LiftedDetection& l : lifted) {
    bool merged = false;
    for (std::size_t k = 0; k < out.size(); ++k) {
      if (!iequals(out[k].label, l.detection.label)) continue;
      const bool same_engine_object = !l.hit.object.empty() && l.hit.object == hit_objects[k];
      if (same_engine_object || (out[k].position - l.hit.position).norm() <= options.object_merge_distance) {
        result.diagnostics.push_back({VpgIssue::merged_object_point, overview.name(), l.detection.label,
                                      "a detection of \"" + l.detection.label + "\" was merged into object point " + std::to_string(out[k].id)});
        merged = true;
        break;
      }
    }
    if (merged) continue;
    ObjectPoint o;
    o.id = options.first_object_id + static_cast<point_id>(out.size());
    o.label = l.detection.label;
    o.position = l.hit.position;
    out.push_back(std::move(o));
    hit_objects.push_back(l.hit.object);
  }
  return out;
}

/// Interaction-point generation for one object point and its close-up `view`: detection with the part
/// prompts (plus the object's label), near-duplicate removal, interior points and raycasts, parts beyond
/// `max_part_distance` dropped, the best `max_marks` numbered 1.. by score, a Set-of-Marks image, and the
/// model's descriptors. Marks the model leaves out are reported as `not_described`.
template <class Model, class Det, class Ray>
[[nodiscard]] LocalGrounding generate_interaction_points(const SceneInfo& info, const ObjectPoint& object, const View& view, Model& model,
                                                         Det& detector, Ray& raycaster, const VpgOptions& options, VpgResult& result) {
  static_assert(require_model_client<Model>());
  static_assert(require_detector<Det>());
  static_assert(require_raycaster<Ray>());
  LocalGrounding local;
  local.object_point = object.id;
  local.view = view.name();
  std::vector<std::string> prompts = options.part_prompts;
  if (options.prompt_object_label && std::none_of(prompts.begin(), prompts.end(), [&](const std::string& p) { return iequals(p, object.label); }))
    prompts.push_back(object.label);

  std::vector<LiftedDetection> lifted =
      grounding_detail::lift_detections(view, detector.detect(view.image(), prompts), raycaster, options, true, result.diagnostics);
  std::vector<LiftedDetection> near;
  for (LiftedDetection& l : lifted) {
    const double d = (l.hit.position - object.position).norm();
    if (d > options.max_part_distance) {
      result.diagnostics.push_back({VpgIssue::too_far_from_object, view.name(), l.detection.label,
                                    "a part \"" + l.detection.label + "\" lies " + std::to_string(d) + " m from object point " +
                                        std::to_string(object.id) + ", beyond " + std::to_string(options.max_part_distance)});
      continue;
    }
    if (near.size() >= options.max_marks) {
      result.diagnostics.push_back({VpgIssue::too_many_marks, view.name(), l.detection.label,
                                    "a part \"" + l.detection.label + "\" was left out: at most " + std::to_string(options.max_marks) + " marks"});
      continue;
    }
    near.push_back(std::move(l));
  }
  if (near.empty()) {
    result.diagnostics.push_back({VpgIssue::nothing_detected, view.name(), object.label,
                                  "no part was found in the close-up of object point " + std::to_string(object.id)});
    return local;
  }

  std::vector<Mark> marks;
  std::vector<MarkHint> hints;
  std::vector<int> ids;
  for (std::size_t i = 0; i < near.size(); ++i) {
    const int id = static_cast<int>(i) + 1;
    marks.push_back({id, near[i].interior.pixel, near[i].detection.mask});
    hints.push_back({id, near[i].detection.label, near[i].interior.pixel});
    ids.push_back(id);
  }
  local.marked_image = draw_marks(view.image(), marks, options.marks);
  const auto described = grounding_detail::ask(
      model, mark_descriptor_request(info.label, object.label, hints, png_data_url(local.marked_image), options.image_detail),
      [&](std::string_view text) { return parse_mark_descriptions(text, ids); }, options, result, view.name(), object.label,
      "describing the marks of object point " + std::to_string(object.id));
  if (!described) return local;
  for (std::size_t i = 0; i < near.size(); ++i) {
    const int id = static_cast<int>(i) + 1;
    const auto it = std::find_if(described->begin(), described->end(), [&](const MarkDescription& d) { return d.id == id; });
    if (it == described->end()) {
      result.diagnostics.push_back({VpgIssue::not_described, view.name(), near[i].detection.label,
                                    "the model did not describe mark " + std::to_string(id) + " (\"" + near[i].detection.label + "\")"});
      continue;
    }
    local.parts.push_back({id, std::move(near[i]), *it});
  }
  return local;
}

/// Adds the parts of one close-up to `scene` as interaction points. Marks joined by the model's
/// sibling lists form one object, named by the model's object name of its lowest mark; a name already
/// taken by another object gets " 2", " 3", ... A part within `interaction_merge_distance` of an earlier
/// point with the same part name is that point (and its object takes that point's object name); so is
/// an object whose hit carries the engine object id of an earlier one. Ids: object point id x stride + mark.
inline void add_interaction_points(Scene& scene, const LocalGrounding& local, const VpgOptions& options,
                                   std::map<std::string, std::string>& engine_objects, std::vector<VpgDiagnostic>& report) {
  const std::size_t n = local.parts.size();
  grounding_detail::groups g(n);
  for (std::size_t i = 0; i < n; ++i)
    for (int s : local.parts[i].description.siblings)
      for (std::size_t j = 0; j < n; ++j)
        if (local.parts[j].mark == s) g.unite(i, j);

  // Merges with earlier points, then one name per group.
  constexpr std::size_t none = static_cast<std::size_t>(-1);
  std::vector<std::size_t> merged_into(n, none); // index into scene.interaction_points
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = 0; k < scene.interaction_points.size(); ++k) {
      const InteractionPoint& p = scene.interaction_points[k];
      if (iequals(p.descriptor.part, local.parts[i].description.part) &&
          (p.position - local.parts[i].lifted.hit.position).norm() <= options.interaction_merge_distance) {
        merged_into[i] = k;
        break;
      }
    }
  std::map<std::size_t, std::string> name_of_group;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t root = g.find(i);
    if (name_of_group.count(root)) continue;
    std::string name;
    for (std::size_t j = 0; j < n && name.empty(); ++j)
      if (g.find(j) == root && merged_into[j] != none) name = scene.interaction_points[merged_into[j]].descriptor.object;
    for (std::size_t j = 0; j < n && name.empty(); ++j)
      if (g.find(j) == root && !local.parts[j].lifted.hit.object.empty()) {
        const auto it = engine_objects.find(local.parts[j].lifted.hit.object);
        if (it != engine_objects.end()) name = it->second;
      }
    if (name.empty()) {
      const std::string base = local.parts[root].description.object;
      const auto taken = [&](const std::string& s) {
        for (const auto& p : scene.interaction_points)
          if (iequals(p.descriptor.object, s)) return true;
        for (const auto& [r, nm] : name_of_group)
          if (iequals(nm, s)) return true;
        return false;
      };
      name = base;
      for (int k = 2; taken(name); ++k) name = base + " " + std::to_string(k);
    }
    name_of_group[root] = name;
  }

  for (std::size_t i = 0; i < n; ++i) {
    const GroundedPart& part = local.parts[i];
    const std::string& name = name_of_group[g.find(i)];
    if (!part.lifted.hit.object.empty()) engine_objects.emplace(part.lifted.hit.object, name);
    if (merged_into[i] != none) {
      report.push_back({VpgIssue::merged_interaction_point, local.view, part.lifted.detection.label,
                        "mark " + std::to_string(part.mark) + " (" + part.description.part + ") is interaction point " +
                            std::to_string(scene.interaction_points[merged_into[i]].id) + ", already found"});
      continue;
    }
    InteractionPoint p;
    p.id = local.object_point * options.id_stride + part.mark;
    p.position = part.lifted.hit.position;
    p.descriptor.object = name;
    p.descriptor.part = part.description.part;
    p.descriptor.attributes = part.description.attributes;
    p.descriptor.affordances = part.description.affordances;
    scene.interaction_points.push_back(std::move(p));
  }
}

/// The whole of VPG: object points from `overview`, interaction points from each object point's
/// close-up (from `views`), the scene assembled with `info`, and the adjacency graph. Invalid options
/// and detections whose masks do not match their image are a bimanual::error; everything else that does
/// not become a point is reported in `diagnostics`.
template <class Model, class Det, class Ray, class Views>
[[nodiscard]] VpgResult ground_scene(const SceneInfo& info, const View& overview, Views& views, Model& model, Det& detector,
                                     Ray& raycaster, const VpgOptions& options = {}) {
  static_assert(require_model_client<Model>());
  static_assert(require_detector<Det>());
  static_assert(require_raycaster<Ray>());
  static_assert(require_view_source<Views>());
  if (options.id_stride < 2 || static_cast<point_id>(options.max_marks) >= options.id_stride)
    throw error("VPG options: max_marks (" + std::to_string(options.max_marks) + ") must be below id_stride (" +
                std::to_string(options.id_stride) + ")");
  if (info.name.empty()) throw error("VPG: the scene needs a name");
  VpgResult result;
  result.scene.name = info.name;
  result.scene.label = info.label.empty() ? info.name : info.label;
  result.scene.commands = info.commands;
  result.scene.agent = info.agent;
  result.scene.body = info.body;
  result.scene.object_points = generate_object_points(info, overview, model, detector, raycaster, options, result);

  std::map<std::string, std::string> engine_objects;
  for (const ObjectPoint& o : result.scene.object_points) {
    std::optional<View> local = views.local_view(o);
    if (!local) {
      result.diagnostics.push_back({VpgIssue::no_local_view, "", o.label,
                                    "no close-up view sees object point " + std::to_string(o.id) + " (\"" + o.label + "\")"});
      continue;
    }
    LocalGrounding lg = generate_interaction_points(info, o, *local, model, detector, raycaster, options, result);
    add_interaction_points(result.scene, lg, options, engine_objects, result.diagnostics);
    result.locals.push_back(std::move(lg));
  }
  result.graph = adjacency_graph(result.scene.object_points, options.adjacency_threshold);
  return result;
}

/// Writes the grounded scene to `path` as a "bimanual-scene/1" file (through a temporary file).
inline void save_grounded_scene(const std::string& path, const VpgResult& result) { io::save_scene(path, result.scene); }

} // namespace bimanual
