#pragma once
/// @file
/// Scene files ("format": "bimanual-scene/1"): load, validate, save. docs/formats.md lists every field.

#include <bimanual/core/geometry.hpp>
#include <bimanual/core/ids.hpp>
#include <bimanual/core/scene.hpp>
#include <bimanual/error.hpp>
#include <bimanual/io/detail/reader.hpp>
#include <bimanual/io/json.hpp>

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>

namespace bimanual::io {

/// The format tag every scene file carries.
inline constexpr std::string_view scene_format = "bimanual-scene/1";

namespace detail {

/// Rejects a second use of an id within one namespace, naming both JSON paths.
class id_registry {
 public:
  /// `what` names the namespace in errors, e.g. "an object point id".
  explicit id_registry(std::string what) : what_(std::move(what)) {}
  /// Records the id at `id_node`; a repeat is a parse_error at the later path.
  void add(const node& id_node, point_id id) {
    const auto [it, inserted] = seen_.emplace(id, id_node.path());
    if (!inserted)
      id_node.fail(what_ + " not used before",
                   "the id " + std::to_string(id) + ", already used at " + it->second);
  }
  /// True when `id` was recorded.
  [[nodiscard]] bool contains(point_id id) const { return seen_.count(id) != 0; }

 private:
  std::string what_;
  std::unordered_map<point_id, std::string> seen_;
};

/// The scene as JSON in either key ordering.
template <class Json>
[[nodiscard]] Json basic_scene_to_json(const Scene& s) {
  Json j = Json::object();
  j["format"] = std::string(scene_format);
  j["name"] = s.name;
  j["label"] = s.label;
  j["commands"] = s.commands;
  j["agent"] = pose_to_json<Json>(s.agent);
  j["body"] = body_to_json<Json>(s.body);
  Json hands = Json::object();
  hands["right"] = s.hands.right ? Json(*s.hands.right) : Json(nullptr);
  hands["left"] = s.hands.left ? Json(*s.hands.left) : Json(nullptr);
  j["hands"] = std::move(hands);
  Json ops = Json::array();
  for (const auto& o : s.object_points) ops.push_back(object_point_to_json<Json>(o));
  j["object_points"] = std::move(ops);
  Json ips = Json::array();
  for (const auto& p : s.interaction_points) ips.push_back(interaction_point_to_json<Json>(p));
  j["interaction_points"] = std::move(ips);
  return j;
}

} // namespace detail

/// Validates and converts a parsed scene document. Unknown fields (at any level) are ignored, so
/// other components may keep their own sections in the same file. Throws parse_error.
[[nodiscard]] inline Scene scene_from_json(const detail::node& root) {
  detail::require_format(root, scene_format);
  Scene s;
  s.name = root.at("name").nonempty_string();
  s.label = optional_string(root, "label", s.name);
  s.commands = optional_strings(root, "commands");
  if (const auto a = root.find("agent")) {
    a->require_object();
    if (const auto p = a->find("position")) s.agent.position = p->vec3();
    if (const auto h = a->find("heading_deg")) s.agent.heading_deg = h->number();
  }
  if (const auto b = root.find("body")) s.body = body_from_json(*b);

  const detail::node ops = root.at("object_points");
  detail::id_registry object_ids("an object point id");
  s.object_points.reserve(ops.size());
  ops.each([&](const detail::node& n) {
    ObjectPoint o = object_point_from_json(n);
    object_ids.add(n.at("id"), o.id);
    s.object_points.push_back(std::move(o));
  });

  const detail::node ips = root.at("interaction_points");
  detail::id_registry point_ids("an interaction point id");
  s.interaction_points.reserve(ips.size());
  ips.each([&](const detail::node& n) {
    InteractionPoint p = interaction_point_from_json(n);
    point_ids.add(n.at("id"), p.id);
    s.interaction_points.push_back(std::move(p));
  });

  if (const auto h = root.find("hands")) {
    h->require_object();
    auto hold = [&](std::string_view hand) -> std::optional<point_id> {
      const auto id = optional_id(*h, hand, "an interaction point id");
      if (id && !point_ids.contains(*id))
        h->at(hand).fail("the id of an interaction point in this scene, or null",
                         "the id " + std::to_string(*id) + ", which no interaction point has");
      return id;
    };
    s.hands.right = hold("right");
    s.hands.left = hold("left");
  }
  return s;
}

/// Parses and validates scene text; `source_label` (a path or a label) is the "file" of every error.
[[nodiscard]] inline Scene parse_scene(std::string_view json_text, const std::string& source_label) {
  const nlohmann::json j = detail::parse_document(json_text, source_label);
  return scene_from_json(detail::node(j, "$", source_label));
}

/// Reads and validates the scene file at `path`. Throws file_error or parse_error.
[[nodiscard]] inline Scene load_scene(const std::string& path) {
  return parse_scene(detail::read_text_file(path), path);
}

/// The scene as a JSON document (every field written, defaults included).
[[nodiscard]] inline nlohmann::json scene_to_json(const Scene& s) { return detail::basic_scene_to_json<nlohmann::json>(s); }

/// The scene as a JSON document whose keys keep the documented order (format first), as saved.
[[nodiscard]] inline nlohmann::ordered_json scene_to_ordered_json(const Scene& s) {
  return detail::basic_scene_to_json<nlohmann::ordered_json>(s);
}

/// Writes the scene to `path` (2-space indent, trailing newline) through a temporary file renamed into place.
inline void save_scene(const std::string& path, const Scene& s) {
  detail::write_text_file_atomically(path, detail::dump_document(scene_to_ordered_json(s), path));
}

} // namespace bimanual::io
