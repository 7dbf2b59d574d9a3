#pragma once
/// @file
/// The `world` section of a scene file (world truth): read it, compile it against the scene, and load a scene
/// together with its world. Unlike the rest of the scene, the world section rejects fields it does not know,
/// so that a misspelt "requires" is an error rather than a rule that silently does nothing. docs/world.md
/// lists every field; schemas/world.schema.json is its JSON Schema.

#include <bimanual/core/scene.hpp>
#include <bimanual/error.hpp>
#include <bimanual/io/detail/reader.hpp>
#include <bimanual/io/json.hpp>
#include <bimanual/io/scene.hpp>
#include <bimanual/world/truth.hpp>

#include <nlohmann/json.hpp>

#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace bimanual::io {

namespace detail {

/// Rejects any field of object `n` not in `known`, naming the field and the ones allowed.
inline void reject_unknown_world_fields(const node& n, std::initializer_list<std::string_view> known) {
  n.require_object();
  for (auto it = n.json().begin(); it != n.json().end(); ++it) {
    bool ok = false;
    for (auto k : known) ok = ok || it.key() == k;
    if (ok) continue;
    std::string list;
    for (auto k : known) list += (list.empty() ? "" : ", ") + std::string(k);
    throw parse_error(n.file(), n.path(), "only the fields " + list, "a field \"" + it.key() + "\"");
  }
}

/// An array of condition texts.
[[nodiscard]] inline std::vector<std::string> world_condition_texts(const node& n, std::string_view what) {
  n.require_array();
  std::vector<std::string> out;
  n.each([&](const node& e) {
    if (!e.json().is_string()) e.fail(std::string(what));
    out.push_back(e.json().get<std::string>());
  });
  return out;
}

/// The optional array of condition texts `key` of `obj`.
[[nodiscard]] inline std::vector<std::string> optional_world_condition_texts(const node& obj, std::string_view key,
                                                                       std::string_view what) {
  const auto f = obj.find(key);
  return f ? world_condition_texts(*f, what) : std::vector<std::string>{};
}

/// What a condition text should look like, for errors.
constexpr std::string_view world_condition_expected = "a condition (a string such as \"microwave.door == open\")";
/// What an effect should look like, for errors.
constexpr std::string_view world_effect_expected =
    "an effect: a string such as \"microwave.door = open\", or {\"when\": [conditions], \"then\": [effects]}";

/// One entry of world.objects.
[[nodiscard]] inline WorldObjectSpec world_object_from_json(const node& n) {
  reject_unknown_world_fields(n, {"name", "mobility", "state", "access", "location"});
  WorldObjectSpec o;
  o.name = n.at("name").nonempty_string();
  if (const auto m = n.find("mobility")) {
    if (!m->json().is_string()) m->fail("one of movable, fixed, two_handed");
    const auto mob = parse_mobility(m->json().get_ref<const std::string&>());
    if (!mob) m->fail("one of movable, fixed, two_handed");
    o.mobility = *mob;
  }
  if (const auto s = n.find("state")) {
    if (!s->json().is_object()) s->fail("an object of state values such as {\"door\": \"closed\"}");
    for (auto it = s->json().begin(); it != s->json().end(); ++it) {
      const node v(*it, s->path() + "." + it.key(), n.file());
      if (!it->is_string()) v.fail("a state value as a string such as \"closed\"");
      o.state.emplace_back(it.key(), it->get<std::string>());
    }
  }
  o.access = optional_world_condition_texts(n, "access", world_condition_expected);
  if (const auto l = n.find("location")) {
    if (!l->json().is_object() || l->json().size() != 1 || !(l->has("in") || l->has("on")))
      l->fail("a relation {\"in\": \"OBJECT\"} or {\"on\": \"OBJECT\"}");
    const bool in = l->has("in");
    o.location = std::pair{in ? Relation::in : Relation::on, l->at(in ? "in" : "on").nonempty_string()};
  }
  return o;
}

/// One effect of world.actions[i].effects.
[[nodiscard]] inline WorldEffectSpec world_effect_from_json(const node& n) {
  WorldEffectSpec e;
  if (n.json().is_string()) {
    e.then.push_back(n.json().get<std::string>());
    return e;
  }
  if (!n.json().is_object()) n.fail(std::string(world_effect_expected));
  reject_unknown_world_fields(n, {"when", "then"});
  e.conditional = true;
  e.when = optional_world_condition_texts(n, "when", world_condition_expected);
  e.then = world_condition_texts(n.at("then"), "an effect (a string such as \"microwave.power = on\")");
  if (e.then.empty()) n.at("then").fail("at least one effect", "an empty array");
  return e;
}

/// One entry of world.actions.
[[nodiscard]] inline WorldActionSpec world_action_from_json(const node& n) {
  reject_unknown_world_fields(n, {"point", "action", "requires", "effects", "place"});
  WorldActionSpec a;
  const node p = n.at("point");
  if (!is_integer_value(p.json())) p.fail("an interaction point id (an integer)");
  a.point = p.integer();
  a.action = primitive_from_json(n.at("action"));
  a.preconditions = optional_world_condition_texts(n, "requires", world_condition_expected);
  if (const auto e = n.find("effects")) e->each([&](const node& x) { a.effects.push_back(world_effect_from_json(x)); });
  if (const auto pl = n.find("place")) {
    const std::string s = pl->string();
    if (s == "in")
      a.place = Relation::in;
    else if (s == "on")
      a.place = Relation::on;
    else
      pl->fail("in or on");
  }
  return a;
}

/// One entry of world.tasks.
[[nodiscard]] inline WorldTaskSpec world_task_from_json(const node& n) {
  reject_unknown_world_fields(n, {"instruction", "aliases", "goal"});
  WorldTaskSpec t;
  t.instruction = n.at("instruction").nonempty_string();
  if (const auto a = n.find("aliases")) a->each([&](const node& x) { t.aliases.push_back(x.nonempty_string()); });
  const node g = n.at("goal");
  t.goal = world_condition_texts(g, world_condition_expected);
  if (t.goal.empty()) g.fail("a non-empty array of conditions (the task's goal)", "an empty array");
  return t;
}

} // namespace detail

/// Reads a `world` section (the node of the "world" field) into its plain form. Throws parse_error.
[[nodiscard]] inline WorldSpec world_spec_from_json(const detail::node& world) {
  detail::reject_unknown_world_fields(world, {"objects", "actions", "tasks"});
  WorldSpec w;
  if (const auto o = world.find("objects")) o->each([&](const detail::node& n) { w.objects.push_back(detail::world_object_from_json(n)); });
  if (const auto a = world.find("actions")) a->each([&](const detail::node& n) { w.actions.push_back(detail::world_action_from_json(n)); });
  if (const auto t = world.find("tasks")) t->each([&](const detail::node& n) { w.tasks.push_back(detail::world_task_from_json(n)); });
  return w;
}

/// Reads and compiles the `world` section of the scene document `root` against `scene`, or nothing when the
/// document has none. Throws parse_error.
[[nodiscard]] inline std::optional<WorldTruth> optional_world_from_json(const detail::node& root, const Scene& scene) {
  const auto w = root.find("world");
  if (!w) return std::nullopt;
  return compile_world(world_spec_from_json(*w), scene, root.file(), w->path());
}

/// Reads and compiles the required `world` section of the scene document `root` against `scene`.
[[nodiscard]] inline WorldTruth world_from_json(const detail::node& root, const Scene& scene) {
  root.require_object();
  if (!root.has("world") || root.json().at("world").is_null())
    throw parse_error(root.file(), "$", "a field \"world\" (the world truth the simulator needs)", "none");
  return *optional_world_from_json(root, scene);
}

/// A scene together with its world truth.
struct WorldScene {
  Scene scene;      ///< the scene
  WorldTruth truth; ///< its world truth, compiled for `scene`
};

/// A scene and, when the file has one, its world truth.
struct SceneWithWorld {
  Scene scene;                     ///< the scene
  std::optional<WorldTruth> world; ///< its world truth, compiled for `scene`, when the file has a `world`
};

/// Parses scene text that must have a `world` section. Throws parse_error.
[[nodiscard]] inline WorldScene parse_world_scene(std::string_view json_text, const std::string& source_label) {
  const nlohmann::json j = detail::parse_json(json_text, source_label);
  const detail::node root(j, "$", source_label);
  Scene scene = scene_from_json(root);
  WorldTruth truth = world_from_json(root, scene);
  return WorldScene{std::move(scene), std::move(truth)};
}

/// Reads the scene file at `path`, which must have a `world` section. Throws file_error or parse_error.
[[nodiscard]] inline WorldScene load_world_scene(const std::string& path) {
  return parse_world_scene(detail::read_text_file(path), path);
}

/// Parses scene text with an optional `world` section. Throws parse_error.
[[nodiscard]] inline SceneWithWorld parse_scene_with_world(std::string_view json_text, const std::string& source_label) {
  const nlohmann::json j = detail::parse_json(json_text, source_label);
  const detail::node root(j, "$", source_label);
  Scene scene = scene_from_json(root);
  std::optional<WorldTruth> world = optional_world_from_json(root, scene);
  return SceneWithWorld{std::move(scene), std::move(world)};
}

/// Reads the scene file at `path` with an optional `world` section. Throws file_error or parse_error.
[[nodiscard]] inline SceneWithWorld load_scene_with_world(const std::string& path) {
  return parse_scene_with_world(detail::read_text_file(path), path);
}

} // namespace bimanual::io
