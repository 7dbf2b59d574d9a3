#pragma once
/// @file
/// The `navigation` section of a scene file: a grid on the ground plane with blocked rectangles.
/// Load it, write it, and check that every stance is walkable from the agent's start.
/// docs/navigation.md describes the section; schemas/navigation.schema.json is its JSON Schema.

#include <bimanual/core/geometry.hpp>
#include <bimanual/core/scene.hpp>
#include <bimanual/error.hpp>
#include <bimanual/io/detail/reader.hpp>
#include <bimanual/io/scene.hpp>
#include <bimanual/navigation/concepts.hpp>
#include <bimanual/navigation/grid.hpp>
#include <bimanual/navigation/reachability.hpp>
#include <bimanual/navigation/scene_navigator.hpp>

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace bimanual::io {

/// The name of the scene document's field that holds the navigation grid.
inline constexpr std::string_view navigation_field = "navigation";

/// The navigation section `{cell, origin, size, blocked?}` as a grid. Throws parse_error naming the
/// file, the JSON path and what was expected; unknown fields are ignored.
[[nodiscard]] inline NavigationGrid navigation_grid_from_json(const detail::node& n) {
  n.require_object();
  GridSpec spec;
  spec.cell = n.at("cell").positive_number();

  const detail::node origin = n.at("origin");
  if (!origin.json().is_array() || origin.json().size() != 2) origin.fail("an array of two numbers [x, z]");
  spec.origin_x = origin[0].number();
  spec.origin_z = origin[1].number();

  const detail::node size = n.at("size");
  if (!size.json().is_array() || size.json().size() != 2)
    size.fail("an array of two integers [cells along x, cells along z]");
  auto count = [](const detail::node& c) {
    const std::int64_t v = c.integer();
    if (v < 1 || v > std::int64_t{std::numeric_limits<std::int32_t>::max()}) c.fail("an integer of at least 1");
    return static_cast<std::int32_t>(v);
  };
  spec.size_x = count(size[0]);
  spec.size_z = count(size[1]);
  const std::int64_t cells = std::int64_t{spec.size_x} * std::int64_t{spec.size_z};
  if (cells > NavigationGrid::max_cells)
    size.fail("a grid of at most " + std::to_string(NavigationGrid::max_cells) + " cells",
              std::to_string(spec.size_x) + " x " + std::to_string(spec.size_z) + " = " + std::to_string(cells) +
                  " cells");

  if (const auto blocked = n.find("blocked")) {
    blocked->require_array();
    blocked->each([&](const detail::node& r) {
      if (!r.json().is_array() || r.json().size() != 4) r.fail("a rectangle [x0, z0, x1, z1] of four numbers");
      const GridRect rect{r[0].number(), r[1].number(), r[2].number(), r[3].number()};
      if (!(rect.x0 < rect.x1) || !(rect.z0 < rect.z1))
        r.fail("a rectangle [x0, z0, x1, z1] with x0 < x1 and z0 < z1",
               "[" + r[0].json().dump() + ", " + r[1].json().dump() + ", " + r[2].json().dump() + ", " +
                   r[3].json().dump() + "]");
      spec.blocked.push_back(rect);
    });
  }
  return NavigationGrid(std::move(spec));
}

/// The grid of a scene document's `navigation` section, or nothing when the document has none
/// (absent or null). Throws parse_error for a malformed section.
[[nodiscard]] inline std::optional<NavigationGrid> navigation_from_json(const detail::node& root) {
  root.require_object();
  const auto n = root.find(navigation_field);
  if (!n) return std::nullopt;
  return navigation_grid_from_json(*n);
}

/// The navigation grid of scene text (nothing when it has no `navigation` section); the scene's
/// other fields are not checked here. `source_label` is the "file" of every error.
[[nodiscard]] inline std::optional<NavigationGrid> parse_navigation(std::string_view json_text,
                                                                    const std::string& source_label) {
  const nlohmann::json j = detail::parse_json(json_text, source_label);
  return navigation_from_json(detail::node(j, "$", source_label));
}

/// The navigation grid of the scene file at `path`. Throws file_error or parse_error.
[[nodiscard]] inline std::optional<NavigationGrid> load_navigation(const std::string& path) {
  return parse_navigation(detail::read_text_file(path), path);
}

/// The grid as a navigation section {cell, origin, size, blocked}, with the rectangles it was made from.
template <class Json = nlohmann::ordered_json>
[[nodiscard]] Json navigation_to_json(const NavigationGrid& grid) {
  const GridSpec& s = grid.spec();
  Json j = Json::object();
  j["cell"] = s.cell;
  j["origin"] = Json::array({s.origin_x, s.origin_z});
  j["size"] = Json::array({s.size_x, s.size_z});
  Json blocked = Json::array();
  for (const GridRect& r : s.blocked) blocked.push_back(Json::array({r.x0, r.z0, r.x1, r.z1}));
  j["blocked"] = std::move(blocked);
  return j;
}

/// Requires the agent's start to be walkable and every object point's stance reachable from it
/// with `nav`. Throws parse_error in `file`: at `$.agent.position` for a bad start, else at the
/// first failing object point (`$.object_points[i].stance.position`, or `$.object_points[i]` for a
/// derived stance), naming the object point and why.
template <class Nav>
void check_stances(const Scene& scene, const Nav& nav, const std::string& file) {
  static_assert(bimanual::detail::check_navigator<Nav>(), "check_stances needs a Navigator");
  const std::vector<StanceProblem> problems = unreachable_stances(scene, nav);
  if (problems.empty()) return;
  const StanceProblem& p = problems.front();
  if (p.status == PathStatus::start_blocked || p.status == PathStatus::start_outside)
    throw parse_error(file, "$.agent.position", "an agent start in a walkable cell of the navigation grid",
                      "a start at " + bimanual::detail::ground_text(scene.agent.position) +
                          (p.status == PathStatus::start_blocked ? " in a blocked cell" : " outside the grid"));
  std::size_t index = 0;
  while (index < scene.object_points.size() && scene.object_points[index].id != p.object_point) ++index;
  const bool given = index < scene.object_points.size() && scene.object_points[index].stance.has_value();
  const std::string path = "$.object_points[" + std::to_string(index) + "]" + (given ? ".stance.position" : "");
  throw parse_error(file, path, "a stance in a walkable cell reachable from the agent's start", describe(p));
}

/// A scene with the navigator its file implies (grid A* with a `navigation` section, else straight lines).
struct NavigableScene {
  Scene scene;              ///< the scene itself
  SceneNavigator navigator; ///< how the agent walks in it
};

/// Parses scene text with its navigation section and checks every stance (`check_stances`).
/// Throws parse_error; nothing half-loaded is returned.
[[nodiscard]] inline NavigableScene parse_navigable_scene(std::string_view json_text, const std::string& source_label) {
  const nlohmann::json j = detail::parse_json(json_text, source_label);
  const detail::node root(j, "$", source_label);
  NavigableScene out{scene_from_json(root), SceneNavigator(navigation_from_json(root))};
  check_stances(out.scene, out.navigator, source_label);
  return out;
}

/// Reads the scene file at `path` with its navigation section and checks every stance.
/// Throws file_error or parse_error.
[[nodiscard]] inline NavigableScene load_navigable_scene(const std::string& path) {
  return parse_navigable_scene(detail::read_text_file(path), path);
}

} // namespace bimanual::io
