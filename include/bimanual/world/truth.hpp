#pragma once
/// @file
/// World truth: the facts a model never sees. Object mobility, states and initial locations, what an action on
/// an interaction point requires and changes, and each task's instruction with its goal. `WorldSpec` is the
/// plain form (strings, as in the scene file's "world" section); `WorldTruth` is its compiled form, checked
/// against one scene. docs/world.md describes every field.

#include <bimanual/core/describe.hpp>
#include <bimanual/core/hand_state.hpp>
#include <bimanual/core/ids.hpp>
#include <bimanual/core/points.hpp>
#include <bimanual/core/primitive.hpp>
#include <bimanual/core/scene.hpp>
#include <bimanual/error.hpp>
#include <bimanual/planning/update.hpp>
#include <bimanual/world/conditions.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

namespace bimanual {

/// How an object may be handled.
enum class Mobility : std::uint8_t {
  movable,    ///< one hand may grasp and carry it
  fixed,      ///< never grasped or lifted (fixtures, wall-mounted devices)
  two_handed, ///< carried only with both hands on it
};

/// The mobility's name as written in files ("movable", "fixed", "two_handed").
[[nodiscard]] constexpr std::string_view to_string(Mobility m) noexcept {
  switch (m) {
    case Mobility::movable: return "movable";
    case Mobility::fixed: return "fixed";
    case Mobility::two_handed: return "two_handed";
  }
  return "movable";
}

/// The mobility named `name`, or nothing.
[[nodiscard]] constexpr std::optional<Mobility> parse_mobility(std::string_view name) noexcept {
  if (name == "movable") return Mobility::movable;
  if (name == "fixed") return Mobility::fixed;
  if (name == "two_handed") return Mobility::two_handed;
  return std::nullopt;
}

/// A placement relation between two objects.
enum class Relation : std::uint8_t {
  none, ///< at its own position, related to nothing (or held)
  in,   ///< inside another object
  on,   ///< on another object
};

/// The relation's name ("none", "in", "on").
[[nodiscard]] constexpr std::string_view to_string(Relation r) noexcept {
  switch (r) {
    case Relation::none: return "none";
    case Relation::in: return "in";
    case Relation::on: return "on";
  }
  return "none";
}

// ---------------------------------------------------------------------------------------------
// The plain form

/// One entry of `world.objects`, as written.
struct WorldObjectSpec {
  std::string name;                                        ///< the object (an interaction point's `object`, or a new one)
  std::optional<Mobility> mobility;                        ///< absent: from the descriptors' attributes
  std::vector<std::pair<std::string, std::string>> state;  ///< initial state, key -> value
  std::vector<std::string> access;                         ///< conditions to put something in it or take something out
  std::optional<std::pair<Relation, std::string>> location; ///< initial relation to another object ({"in": "fridge"})
};

/// One effect of an action, as written: a plain assignment, or a `{"when": [...], "then": [...]}` block.
struct WorldEffectSpec {
  bool conditional = false;       ///< false: a plain assignment (then holds exactly one text)
  std::vector<std::string> when;  ///< conditions judged before the tuple
  std::vector<std::string> then;  ///< assignments
};

/// One entry of `world.actions`, as written.
struct WorldActionSpec {
  point_id point = 0;                     ///< the interaction point
  Primitive action = Primitive::press;    ///< the action on it
  std::vector<std::string> preconditions; ///< the "requires" list
  std::vector<WorldEffectSpec> effects;   ///< the "effects" list
  std::optional<Relation> place;          ///< put only: in or on
};

/// One entry of `world.tasks`, as written.
struct WorldTaskSpec {
  std::string instruction;          ///< the task text, e.g. "heat a lunch box"
  std::vector<std::string> aliases; ///< other texts that name the same task
  std::vector<std::string> goal;    ///< conditions that must all hold at the end
};

/// The `world` section of a scene file, as written.
struct WorldSpec {
  std::vector<WorldObjectSpec> objects; ///< `objects`
  std::vector<WorldActionSpec> actions; ///< `actions`
  std::vector<WorldTaskSpec> tasks;     ///< `tasks`
};

// ---------------------------------------------------------------------------------------------
// The compiled form

/// One (key, value) of an object's state.
struct StateEntry {
  key_id key = 0;              ///< the key
  value_id value = none_value; ///< its value
  friend bool operator==(const StateEntry&, const StateEntry&) = default;
};

/// An object of the world, compiled.
struct WorldObject {
  std::string name;                    ///< its name
  Mobility mobility = Mobility::movable; ///< how it may be handled
  bool declared = false;               ///< true when `world.objects` has an entry for it
  std::vector<StateEntry> state;       ///< initial state, sorted by key, no `none` values
  std::vector<Condition> access;       ///< conditions to put something in it or take something out
  Relation relation = Relation::none;  ///< initial relation
  object_index relation_object = no_object; ///< the object of the initial relation
  std::vector<std::uint32_t> points;   ///< its interaction points (indices into the scene's list)

  /// The initial value of `key` (`none` when unset).
  [[nodiscard]] value_id initial(key_id key) const noexcept {
    const auto it = std::lower_bound(state.begin(), state.end(), key,
                                     [](const StateEntry& e, key_id k) { return e.key < k; });
    return it != state.end() && it->key == key ? it->value : none_value;
  }
};

/// What an action on one interaction point requires and changes.
struct ActionRule {
  point_id point = 0;                    ///< the interaction point
  std::uint32_t point_index = 0;         ///< its index in the scene's list
  object_index object = 0;               ///< the object it belongs to (`self`)
  Primitive action = Primitive::press;   ///< the action
  std::vector<Condition> preconditions;  ///< must hold before the tuple, else precondition_unmet
  std::vector<Effect> effects;           ///< applied after the tuple
  Relation place = Relation::none;       ///< put only: the relation the put object gets (in or on)
};

/// True when `text`, trimmed and with runs of spaces folded, equals `name` ignoring ASCII case.
[[nodiscard]] inline bool same_text(std::string_view text, std::string_view name) noexcept {
  const auto trim = [](std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\n')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\n')) s.remove_suffix(1);
    return s;
  };
  const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\n'; };
  const auto lower = [](char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; };
  text = trim(text);
  name = trim(name);
  std::size_t i = 0, j = 0;
  while (i < text.size() && j < name.size()) {
    if (space(text[i]) && space(name[j])) {
      while (i < text.size() && space(text[i])) ++i;
      while (j < name.size() && space(name[j])) ++j;
      continue;
    }
    if (lower(text[i]) != lower(name[j])) return false;
    ++i;
    ++j;
  }
  return i == text.size() && j == name.size();
}

/// A task of the world: its instruction, aliases and goal.
struct WorldTask {
  std::string instruction;          ///< the task text
  std::vector<std::string> aliases; ///< other texts for it
  std::vector<Condition> goal;      ///< all must hold at the end (never empty)

  /// True when `text` is the instruction or an alias (case-insensitive, spaces trimmed and folded).
  [[nodiscard]] bool matches(std::string_view text) const noexcept {
    if (same_text(text, instruction)) return true;
    return std::any_of(aliases.begin(), aliases.end(), [&](const std::string& a) { return same_text(text, a); });
  }
};

class WorldTruth;

/// Compiles `spec` against `scene`. Errors are parse_errors naming `file` and the JSON path the text would have
/// in a scene file (`base_path` is the path of the world section, "$.world" in a scene file).
[[nodiscard]] inline WorldTruth compile_world(const WorldSpec& spec, const Scene& scene, const std::string& file,
                                              const std::string& base_path = "$.world");

/// World truth compiled against one scene: objects (declared ones first, in file order, then the scene's
/// other objects in order of first appearance), interned keys and values, the action table and the tasks.
class WorldTruth {
 public:
  /// An empty world for an empty scene.
  WorldTruth() = default;

  /// Names of objects, keys and values.
  [[nodiscard]] const WorldSymbols& symbols() const noexcept { return symbols_; }
  /// Every object, by index.
  [[nodiscard]] const std::vector<WorldObject>& objects() const noexcept { return objects_; }
  /// The object with index `o`.
  [[nodiscard]] const WorldObject& object(object_index o) const { return objects_.at(o); }
  /// The index of object `name`, or nothing.
  [[nodiscard]] std::optional<object_index> find_object(std::string_view name) const { return symbols_.find_object(name); }
  /// Every action rule, in file order.
  [[nodiscard]] const std::vector<ActionRule>& actions() const noexcept { return actions_; }
  /// Every task, in file order.
  [[nodiscard]] const std::vector<WorldTask>& tasks() const noexcept { return tasks_; }

  /// The task whose instruction or alias is `text` (case-insensitive), or null.
  [[nodiscard]] const WorldTask* find_task(std::string_view text) const noexcept {
    for (const auto& t : tasks_)
      if (t.matches(text)) return &t;
    return nullptr;
  }

  /// The instructions of every task, quoted and comma separated ("none" when there is no task), for messages.
  [[nodiscard]] std::string task_list() const {
    std::string out;
    for (const auto& t : tasks_) out += (out.empty() ? "\"" : ", \"") + t.instruction + "\"";
    return out.empty() ? "none" : out;
  }

  /// Number of interaction points of the scene this world was compiled for.
  [[nodiscard]] std::size_t point_count() const noexcept { return point_object_.size(); }
  /// The index (in the scene's list) of interaction point `id`, or nothing.
  [[nodiscard]] std::optional<std::uint32_t> point_index(point_id id) const {
    const auto it = point_index_.find(id);
    if (it == point_index_.end()) return std::nullopt;
    return it->second;
  }
  /// The object of the interaction point with index `i`.
  [[nodiscard]] object_index object_of_point(std::uint32_t i) const noexcept { return point_object_[i]; }
  /// The object of interaction point `id`, or no_object.
  [[nodiscard]] object_index object_of_point_id(point_id id) const {
    const auto i = point_index(id);
    return i ? point_object_[*i] : no_object;
  }
  /// The rule for `action` on the point with index `i`, or null.
  [[nodiscard]] const ActionRule* rule(std::uint32_t i, Primitive action) const noexcept {
    const std::int32_t r = rule_index_[static_cast<std::size_t>(i) * all_primitives.size() + static_cast<std::size_t>(action)];
    return r < 0 ? nullptr : &actions_[static_cast<std::size_t>(r)];
  }
  /// The relation a put onto the point with index `i` gives the put object: the rule's `place`, else `in` for
  /// a part that `places_inside` names (interior, inside, opening, cavity, compartment), else `on`.
  [[nodiscard]] Relation put_relation(std::uint32_t i) const noexcept {
    if (const ActionRule* r = rule(i, Primitive::put)) return r->place;
    return put_inside_[i] ? Relation::in : Relation::on;
  }
  /// The key that holds liquids and other contents ("contains"), read and written by pour.
  [[nodiscard]] key_id contains_key() const noexcept { return contains_key_; }

  /// True when `scene` has the interaction points this world was compiled for (same ids, same order, same objects).
  [[nodiscard]] bool fits(const Scene& scene) const noexcept {
    if (scene.interaction_points.size() != point_ids_.size()) return false;
    for (std::size_t i = 0; i < point_ids_.size(); ++i) {
      const auto& p = scene.interaction_points[i];
      if (p.id != point_ids_[i] || p.descriptor.object != symbols_.object_name(point_object_[i])) return false;
    }
    return true;
  }

  /// Text of a value.
  [[nodiscard]] const std::string& value_name(value_id v) const { return symbols_.value_name(v); }
  /// Text of a key.
  [[nodiscard]] const std::string& key_name(key_id k) const { return symbols_.key_name(k); }
  /// Name of an object.
  [[nodiscard]] const std::string& object_name(object_index o) const { return symbols_.object_name(o); }

 private:
  friend WorldTruth compile_world(const WorldSpec&, const Scene&, const std::string&, const std::string&);

  WorldSymbols symbols_;
  std::vector<WorldObject> objects_;
  std::vector<ActionRule> actions_;
  std::vector<WorldTask> tasks_;
  std::unordered_map<point_id, std::uint32_t> point_index_;
  std::vector<point_id> point_ids_;
  std::vector<object_index> point_object_;
  std::vector<bool> put_inside_;
  std::vector<std::int32_t> rule_index_;
  key_id contains_key_ = 0;
};

namespace detail {

/// "$.world.objects[2]".
[[nodiscard]] inline std::string world_index_path(const std::string& base, std::string_view field, std::size_t i) {
  return base + "." + std::string(field) + "[" + std::to_string(i) + "]";
}

/// True when `s` can be a state value: non-empty, no single quote, no line break.
[[nodiscard]] inline bool is_world_state_value_text(std::string_view s) noexcept {
  return !s.empty() && s.find('\'') == std::string_view::npos && s.find('\n') == std::string_view::npos;
}

/// Mobility from the descriptors: fixed when a point is fixed or wall-mounted, two_handed when one is two-handed.
[[nodiscard]] inline Mobility mobility_from_descriptors(const Scene& scene, const std::vector<std::uint32_t>& points) {
  bool fixed = false, two = false;
  for (auto i : points) {
    fixed = fixed || is_fixed(scene.interaction_points[i].descriptor);
    two = two || is_two_handed(scene.interaction_points[i].descriptor);
  }
  return fixed ? Mobility::fixed : two ? Mobility::two_handed : Mobility::movable;
}

} // namespace detail

inline WorldTruth compile_world(const WorldSpec& spec, const Scene& scene, const std::string& file,
                                const std::string& base_path) {
  WorldTruth w;
  WorldSymbols& sy = w.symbols_;
  const std::size_t np = scene.interaction_points.size();

  // Objects: declared ones first, then the scene's others.
  detail::world_name_map<std::size_t> declared_at;
  for (std::size_t i = 0; i < spec.objects.size(); ++i) {
    const std::string path = detail::world_index_path(base_path, "objects", i) + ".name";
    const std::string& name = spec.objects[i].name;
    if (name.empty()) throw parse_error(file, path, "a non-empty string", "an empty string");
    if (const auto it = declared_at.find(name); it != declared_at.end())
      throw parse_error(file, path, "an object name not used before",
                        "\"" + name + "\", already used at " + detail::world_index_path(base_path, "objects", it->second) + ".name");
    declared_at.emplace(name, i);
    sy.add_object(name);
  }
  for (const auto& p : scene.interaction_points)
    if (!sy.find_object(p.descriptor.object)) sy.add_object(p.descriptor.object);
  w.objects_.resize(sy.object_count());
  for (object_index o = 0; o < w.objects_.size(); ++o) {
    w.objects_[o].name = sy.object_name(o);
    w.objects_[o].declared = o < spec.objects.size();
  }

  // Points.
  w.point_ids_.reserve(np);
  w.point_object_.reserve(np);
  w.put_inside_.reserve(np);
  for (std::size_t i = 0; i < np; ++i) {
    const auto& p = scene.interaction_points[i];
    const object_index o = *sy.find_object(p.descriptor.object);
    w.point_index_.emplace(p.id, static_cast<std::uint32_t>(i));
    w.point_ids_.push_back(p.id);
    w.point_object_.push_back(o);
    w.put_inside_.push_back(places_inside(p.descriptor));
    w.objects_[o].points.push_back(static_cast<std::uint32_t>(i));
  }
  w.contains_key_ = sy.intern_key("contains");

  // Object details.
  const HandState start = initial_hand_state(scene);
  for (object_index o = 0; o < w.objects_.size(); ++o) {
    WorldObject& obj = w.objects_[o];
    obj.mobility = detail::mobility_from_descriptors(scene, obj.points);
    if (!obj.declared) continue;
    const WorldObjectSpec& s = spec.objects[o];
    const std::string path = detail::world_index_path(base_path, "objects", o);
    if (s.mobility) obj.mobility = *s.mobility;
    for (const auto& [key, value] : s.state) {
      const std::string kpath = path + ".state." + key;
      if (!detail::is_condition_plain_word(key))
        throw parse_error(file, path + ".state", "keys that are bare words (letters, digits, '_', '-')", "\"" + key + "\"");
      if (!detail::is_world_state_value_text(value))
        throw parse_error(file, kpath, "a non-empty value without quotes or line breaks", "\"" + value + "\"");
      const key_id k = sy.intern_key(key);
      const value_id v = sy.intern_value(value);
      if (v == none_value) continue;
      obj.state.push_back({k, v});
    }
    std::sort(obj.state.begin(), obj.state.end(), [](const StateEntry& a, const StateEntry& b) { return a.key < b.key; });
    const ConditionScope scope{o, true, "an access list"};
    for (std::size_t j = 0; j < s.access.size(); ++j)
      obj.access.push_back(parse_condition(s.access[j], sy, scope, file, detail::world_index_path(path, "access", j)));
    if (s.location) {
      const std::string lpath = path + ".location";
      const auto& [rel, other] = *s.location;
      const auto target = sy.find_object(other);
      if (!target)
        throw parse_error(file, lpath + "." + std::string(to_string(rel)),
                          "an object named in world.objects or by an interaction point", "\"" + other + "\"");
      if (*target == o) throw parse_error(file, lpath + "." + std::string(to_string(rel)), "another object", "the object itself");
      if (start.holds_any(obj.name))
        throw parse_error(file, lpath, "no location for an object a hand holds at the start",
                          "a location for " + obj.name + ", which the scene's hands hold");
      obj.relation = rel;
      obj.relation_object = *target;
    }
  }

  // Actions.
  constexpr std::size_t nprim = all_primitives.size();
  w.rule_index_.assign(np * nprim, -1);
  for (std::size_t i = 0; i < spec.actions.size(); ++i) {
    const WorldActionSpec& a = spec.actions[i];
    const std::string path = detail::world_index_path(base_path, "actions", i);
    const auto pi = w.point_index(a.point);
    if (!pi)
      throw parse_error(file, path + ".point", "the id of an interaction point in this scene",
                        "the id " + std::to_string(a.point) + ", which no interaction point has");
    const InteractionPoint& ip = scene.interaction_points[*pi];
    if (a.action == Primitive::idle)
      throw parse_error(file, path + ".action", "an action other than idle", "\"idle\", which starts nothing");
    if (a.action != Primitive::release && !ip.descriptor.affordances.contains(a.action))
      throw parse_error(file, path + ".action", "an action that point " + std::to_string(a.point) + " affords (" +
                                                    describe(ip.descriptor.affordances) + ")",
                        "\"" + std::string(to_string(a.action)) + "\"");
    std::int32_t& slot = w.rule_index_[static_cast<std::size_t>(*pi) * nprim + static_cast<std::size_t>(a.action)];
    if (slot >= 0)
      throw parse_error(file, path, "one entry per (point, action)",
                        "point " + std::to_string(a.point) + " with " + std::string(to_string(a.action)) +
                            " again, first at " + detail::world_index_path(base_path, "actions", static_cast<std::size_t>(slot)));
    if (a.place && a.action != Primitive::put)
      throw parse_error(file, path + ".place", "no place for a " + std::string(to_string(a.action)) + " (place is for put only)",
                        "\"" + std::string(to_string(*a.place)) + "\"");
    if (a.place && *a.place == Relation::none)
      throw parse_error(file, path + ".place", "in or on", "\"none\"");
    ActionRule r;
    r.point = a.point;
    r.point_index = *pi;
    r.object = w.point_object_[*pi];
    r.action = a.action;
    r.place = a.action == Primitive::put ? a.place.value_or(w.put_inside_[*pi] ? Relation::in : Relation::on) : Relation::none;
    const ConditionScope scope{r.object, true, "an action"};
    for (std::size_t j = 0; j < a.preconditions.size(); ++j)
      r.preconditions.push_back(parse_condition(a.preconditions[j], sy, scope, file, detail::world_index_path(path, "requires", j)));
    for (std::size_t j = 0; j < a.effects.size(); ++j) {
      const WorldEffectSpec& e = a.effects[j];
      const std::string epath = detail::world_index_path(path, "effects", j);
      Effect out;
      if (!e.conditional) {
        if (e.then.size() != 1 || !e.when.empty())
          throw parse_error(file, epath, "one assignment (a plain effect holds exactly one)",
                            std::to_string(e.then.size()) + " assignments");
        out.then.push_back(parse_assignment(e.then[0], sy, scope, file, epath));
      } else {
        if (e.then.empty()) throw parse_error(file, epath + ".then", "at least one assignment", "an empty list");
        for (std::size_t k = 0; k < e.when.size(); ++k)
          out.when.push_back(parse_condition(e.when[k], sy, scope, file, detail::world_index_path(epath, "when", k)));
        for (std::size_t k = 0; k < e.then.size(); ++k)
          out.then.push_back(parse_assignment(e.then[k], sy, scope, file, detail::world_index_path(epath, "then", k)));
      }
      r.effects.push_back(std::move(out));
    }
    slot = static_cast<std::int32_t>(w.actions_.size());
    w.actions_.push_back(std::move(r));
  }

  // Tasks.
  std::vector<std::pair<std::string, std::string>> names; // text, path
  for (std::size_t i = 0; i < spec.tasks.size(); ++i) {
    const WorldTaskSpec& t = spec.tasks[i];
    const std::string path = detail::world_index_path(base_path, "tasks", i);
    if (t.instruction.empty()) throw parse_error(file, path + ".instruction", "a non-empty string", "an empty string");
    const auto check_name = [&](const std::string& text, const std::string& where) {
      if (text.empty()) throw parse_error(file, where, "a non-empty string", "an empty string");
      for (const auto& [other, other_path] : names)
        if (same_text(text, other))
          throw parse_error(file, where, "a task text no other instruction or alias uses",
                            "\"" + text + "\", already used at " + other_path);
      names.emplace_back(text, where);
    };
    check_name(t.instruction, path + ".instruction");
    for (std::size_t j = 0; j < t.aliases.size(); ++j) check_name(t.aliases[j], detail::world_index_path(path, "aliases", j));
    if (t.goal.empty())
      throw parse_error(file, path + ".goal", "a non-empty array of conditions (the task's goal)", "an empty array");
    WorldTask out;
    out.instruction = t.instruction;
    out.aliases = t.aliases;
    const ConditionScope scope{no_object, false, "a goal"};
    for (std::size_t j = 0; j < t.goal.size(); ++j)
      out.goal.push_back(parse_condition(t.goal[j], sy, scope, file, detail::world_index_path(path, "goal", j)));
    w.tasks_.push_back(std::move(out));
  }
  return w;
}

} // namespace bimanual
