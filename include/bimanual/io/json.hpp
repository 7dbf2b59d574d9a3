#pragma once
/// @file
/// JSON for the core types: writers (`*_to_json`) and path-aware readers (`*_from_json`) shared by the
/// scene and plan formats and by anything else that reads these types (for example a model's answer).
/// Readers take an `io::detail::node`, so every rejection names the file, the JSON path and what was expected.

#include <bimanual/core/geometry.hpp>
#include <bimanual/core/hand.hpp>
#include <bimanual/core/hand_state.hpp>
#include <bimanual/core/ids.hpp>
#include <bimanual/core/plan.hpp>
#include <bimanual/core/points.hpp>
#include <bimanual/core/primitive.hpp>
#include <bimanual/core/scene.hpp>
#include <bimanual/core/tuple.hpp>
#include <bimanual/core/violation.hpp>
#include <bimanual/error.hpp>
#include <bimanual/io/detail/reader.hpp>

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace bimanual::io {

namespace detail {

/// `j` as saved: 2-space indent and a trailing newline. A string that is not valid UTF-8 is a bimanual::error.
template <class Json>
[[nodiscard]] std::string dump_document(const Json& j, const std::string& path) {
  try {
    return j.dump(2) + "\n";
  } catch (const nlohmann::json::type_error& e) {
    throw error(path + ": cannot write: " + e.what());
  }
}

/// Parses `text` (from `file`) into JSON; the same as `parse_json`, kept for the io headers.
[[nodiscard]] inline nlohmann::json parse_document(std::string_view text, const std::string& file) {
  return parse_json(text, file);
}

} // namespace detail

// ---------------------------------------------------------------------------------------------
// Names

/// Every primitive name, comma separated in declaration order: "idle, grasp, release, ...".
[[nodiscard]] inline std::string primitive_names() {
  std::string out;
  for (Primitive p : all_primitives) {
    if (!out.empty()) out += ", ";
    out += to_string(p);
  }
  return out;
}

/// The primitive names an interaction point may afford (every primitive but `idle`), comma separated.
[[nodiscard]] inline std::string affordance_names() {
  std::string out;
  for (Primitive p : all_primitives) {
    if (p == Primitive::idle) continue;
    if (!out.empty()) out += ", ";
    out += to_string(p);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Small readers

/// True when the JSON value is an integer (signed or unsigned), not a float such as 3.0.
[[nodiscard]] inline bool is_integer_value(const nlohmann::json& j) noexcept {
  return j.is_number_integer() || j.is_number_unsigned();
}

/// The optional string field `key` of `obj`, or `fallback` when absent or null.
[[nodiscard]] inline std::string optional_string(const detail::node& obj, std::string_view key, std::string fallback = {}) {
  const auto f = obj.find(key);
  return f ? f->string() : fallback;
}

/// The optional string-array field `key` of `obj`, or empty when absent or null.
[[nodiscard]] inline std::vector<std::string> optional_strings(const detail::node& obj, std::string_view key) {
  const auto f = obj.find(key);
  return f ? f->strings() : std::vector<std::string>{};
}

/// An integer that fits in 64 signed bits. (nlohmann counts unsigned values as integers too, so a value
/// above INT64_MAX is rejected here rather than wrapped.)
[[nodiscard]] inline std::int64_t integer_from_json(const detail::node& n) {
  if (n.json().is_number_unsigned() &&
      n.json().get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
    n.fail("an integer that fits in 64 bits");
  return n.integer();
}

/// An id field that may be absent or null (nothing) or an integer; `what` names it in errors.
[[nodiscard]] inline std::optional<point_id> optional_id(const detail::node& obj, std::string_view key,
                                                         std::string_view what) {
  const auto f = obj.find(key);
  if (!f) return std::nullopt;
  if (!is_integer_value(f->json())) f->fail(std::string(what) + " (an integer) or null");
  return integer_from_json(*f);
}

/// A position [x, y, z] of three finite numbers.
[[nodiscard]] inline Vec3 vec3_from_json(const detail::node& n) { return n.vec3(); }

/// Any primitive name, `idle` included ("grasp", "pull", ...).
[[nodiscard]] inline Primitive primitive_from_json(const detail::node& n) {
  if (!n.json().is_string()) n.fail("a primitive name (one of " + primitive_names() + ")");
  const auto p = parse_primitive(n.json().get_ref<const std::string&>());
  if (!p) n.fail("one of " + primitive_names());
  return *p;
}

/// An affordance list: an array of primitive names other than `idle`, each at most once.
[[nodiscard]] inline PrimitiveSet affordances_from_json(const detail::node& n) {
  n.require_array();
  PrimitiveSet set;
  n.each([&](const detail::node& e) {
    if (!e.json().is_string()) e.fail("an affordance name (one of " + affordance_names() + ")");
    const std::string& name = e.json().get_ref<const std::string&>();
    const auto p = parse_primitive(name);
    if (!p) e.fail("one of " + affordance_names());
    if (*p == Primitive::idle) e.fail("one of " + affordance_names(), "\"idle\", which is not an affordance");
    if (set.contains(*p)) e.fail("each affordance at most once", "a second \"" + name + "\"");
    set.insert(*p);
  });
  return set;
}

/// A pose {position, heading_deg}: position required, heading_deg defaults to `default_heading_deg`.
[[nodiscard]] inline Pose pose_from_json(const detail::node& n, double default_heading_deg = 0.0) {
  n.require_object();
  Pose p;
  p.position = n.at("position").vec3();
  const auto h = n.find("heading_deg");
  p.heading_deg = h ? h->number() : default_heading_deg;
  return p;
}

/// Body parameters; every field optional (defaults of `BodyParams`), radius and offset > 0, half-width >= 0.
[[nodiscard]] inline BodyParams body_from_json(const detail::node& n) {
  n.require_object();
  BodyParams b;
  if (const auto f = n.find("sample_radius")) b.sample_radius = f->positive_number();
  if (const auto f = n.find("mid_half_width")) b.mid_half_width = f->nonnegative_number();
  if (const auto f = n.find("stance_offset")) b.stance_offset = f->positive_number();
  return b;
}

/// An object point {id, label, position, stance?}. A stance without heading_deg faces the object point.
[[nodiscard]] inline ObjectPoint object_point_from_json(const detail::node& n) {
  n.require_object();
  ObjectPoint o;
  o.id = integer_from_json(n.at("id"));
  o.label = n.at("label").nonempty_string();
  o.position = n.at("position").vec3();
  if (const auto s = n.find("stance")) {
    s->require_object();
    const Vec3 at = s->at("position").vec3();
    o.stance = pose_from_json(*s, heading_towards(at, o.position));
  }
  return o;
}

/// An interaction point {id, position, object, part?, attributes?, affordances?, status?}.
/// Defaults: part "body", attributes [], affordances [], status [].
[[nodiscard]] inline InteractionPoint interaction_point_from_json(const detail::node& n) {
  n.require_object();
  InteractionPoint p;
  p.id = integer_from_json(n.at("id"));
  p.position = n.at("position").vec3();
  p.descriptor.object = n.at("object").nonempty_string();
  if (const auto f = n.find("part"))
    p.descriptor.part = f->nonempty_string();
  else
    p.descriptor.part = "body";
  p.descriptor.attributes = optional_strings(n, "attributes");
  if (const auto f = n.find("affordances")) p.descriptor.affordances = affordances_from_json(*f);
  p.descriptor.status = optional_strings(n, "status");
  return p;
}

/// One hand's action {action, point?, reason?}: point absent or null means none; reason defaults to "".
[[nodiscard]] inline HandAction hand_action_from_json(const detail::node& n) {
  n.require_object();
  HandAction a;
  a.action = primitive_from_json(n.at("action"));
  a.point = optional_id(n, "point", "an interaction point id");
  a.reason = optional_string(n, "reason");
  return a;
}

/// A bimanual tuple {right, left}; both hands are required.
[[nodiscard]] inline BimanualTuple tuple_from_json(const detail::node& n) {
  n.require_object();
  BimanualTuple t;
  t.right = hand_action_from_json(n.at("right"));
  t.left = hand_action_from_json(n.at("left"));
  return t;
}

/// An array of bimanual tuples.
[[nodiscard]] inline std::vector<BimanualTuple> tuples_from_json(const detail::node& n) {
  std::vector<BimanualTuple> out;
  out.reserve(n.size());
  n.each([&](const detail::node& e) { out.push_back(tuple_from_json(e)); });
  return out;
}

/// A subgoal {object_point, goal, skill?, tuples}; skill defaults to "".
[[nodiscard]] inline Subgoal subgoal_from_json(const detail::node& n) {
  n.require_object();
  Subgoal s;
  s.object_point = integer_from_json(n.at("object_point"));
  s.goal = n.at("goal").string();
  s.skill = optional_string(n, "skill");
  s.tuples = tuples_from_json(n.at("tuples"));
  return s;
}

/// A violation report {tuple, hand, code, message}.
[[nodiscard]] inline Violation violation_from_json(const detail::node& n) {
  n.require_object();
  Violation v;
  const detail::node t = n.at("tuple");
  const auto index = integer_from_json(t);
  if (index < 0) t.fail("a tuple index of at least 0");
  v.tuple = static_cast<std::size_t>(index);
  const detail::node h = n.at("hand");
  const std::string hand = h.string();
  if (hand == "right")
    v.hand = Who::right;
  else if (hand == "left")
    v.hand = Who::left;
  else if (hand == "both")
    v.hand = Who::both;
  else
    h.fail("one of right, left, both");
  const detail::node c = n.at("code");
  const auto code = parse_violation_code(c.string());
  if (!code) c.fail("a violation code from FORMATS.md");
  v.code = *code;
  v.message = n.at("message").string();
  return v;
}

// ---------------------------------------------------------------------------------------------
// Writers. `Json` is nlohmann::json (sorted keys) or nlohmann::ordered_json (keys in the order written).

/// [x, y, z].
template <class Json = nlohmann::json>
[[nodiscard]] Json vec3_to_json(const Vec3& v) {
  return Json::array({v.x(), v.y(), v.z()});
}

/// The affordances as an array of names in declaration order.
template <class Json = nlohmann::json>
[[nodiscard]] Json affordances_to_json(PrimitiveSet s) {
  Json out = Json::array();
  s.for_each([&](Primitive p) { out.push_back(std::string(to_string(p))); });
  return out;
}

/// {position, heading_deg}.
template <class Json = nlohmann::json>
[[nodiscard]] Json pose_to_json(const Pose& p) {
  Json j = Json::object();
  j["position"] = vec3_to_json<Json>(p.position);
  j["heading_deg"] = p.heading_deg;
  return j;
}

/// {sample_radius, mid_half_width, stance_offset}.
template <class Json = nlohmann::json>
[[nodiscard]] Json body_to_json(const BodyParams& b) {
  Json j = Json::object();
  j["sample_radius"] = b.sample_radius;
  j["mid_half_width"] = b.mid_half_width;
  j["stance_offset"] = b.stance_offset;
  return j;
}

/// {id, label, position, stance?}.
template <class Json = nlohmann::json>
[[nodiscard]] Json object_point_to_json(const ObjectPoint& o) {
  Json j = Json::object();
  j["id"] = o.id;
  j["label"] = o.label;
  j["position"] = vec3_to_json<Json>(o.position);
  if (o.stance) j["stance"] = pose_to_json<Json>(*o.stance);
  return j;
}

/// {id, position, object, part, attributes, affordances, status?} (status only when not empty).
template <class Json = nlohmann::json>
[[nodiscard]] Json interaction_point_to_json(const InteractionPoint& p) {
  Json j = Json::object();
  j["id"] = p.id;
  j["position"] = vec3_to_json<Json>(p.position);
  j["object"] = p.descriptor.object;
  j["part"] = p.descriptor.part;
  j["attributes"] = p.descriptor.attributes;
  j["affordances"] = affordances_to_json<Json>(p.descriptor.affordances);
  if (!p.descriptor.status.empty()) j["status"] = p.descriptor.status;
  return j;
}

/// {action, point (id or null), reason}.
template <class Json = nlohmann::json>
[[nodiscard]] Json hand_action_to_json(const HandAction& a) {
  Json j = Json::object();
  j["action"] = std::string(to_string(a.action));
  if (a.point)
    j["point"] = *a.point;
  else
    j["point"] = nullptr;
  j["reason"] = a.reason;
  return j;
}

/// {right, left}.
template <class Json = nlohmann::json>
[[nodiscard]] Json tuple_to_json(const BimanualTuple& t) {
  Json j = Json::object();
  j["right"] = hand_action_to_json<Json>(t.right);
  j["left"] = hand_action_to_json<Json>(t.left);
  return j;
}

/// {object_point, goal, skill, tuples}.
template <class Json = nlohmann::json>
[[nodiscard]] Json subgoal_to_json(const Subgoal& s) {
  Json j = Json::object();
  j["object_point"] = s.object_point;
  j["goal"] = s.goal;
  j["skill"] = s.skill;
  Json tuples = Json::array();
  for (const auto& t : s.tuples) tuples.push_back(tuple_to_json<Json>(t));
  j["tuples"] = std::move(tuples);
  return j;
}

/// {tuple, hand, code, message}, the checker's report line.
template <class Json = nlohmann::json>
[[nodiscard]] Json violation_to_json(const Violation& v) {
  Json j = Json::object();
  j["tuple"] = v.tuple;
  j["hand"] = std::string(to_string(v.hand));
  j["code"] = std::string(to_string(v.code));
  j["message"] = v.message;
  return j;
}

/// {"right": {point, object} or null, "left": ...}.
template <class Json = nlohmann::json>
[[nodiscard]] Json hand_state_to_json(const HandState& h) {
  auto one = [](const std::optional<Grip>& g) {
    if (!g) return Json(nullptr);
    Json j = Json::object();
    j["point"] = g->point;
    j["object"] = g->object;
    return j;
  };
  Json j = Json::object();
  j["right"] = one(h.right);
  j["left"] = one(h.left);
  return j;
}

} // namespace bimanual::io
