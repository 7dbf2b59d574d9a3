#pragma once
/// @file
/// Scenes, tuples and hand states built in code for the planning rule, update and check tests
/// (no file loading: these tests also build with -fno-exceptions -fno-rtti).

#include <bimanual/core.hpp>
#include <bimanual/planning/rules.hpp>

#include "support/require.hpp"

#include <algorithm>
#include <initializer_list>
#include <optional>
#include <string>
#include <utility>
#include <vector>


namespace bimanual::test {

/// Object point ids of `rules_scene()`.
namespace op {
inline constexpr point_id table = 1;     ///< stance (0, 0, 0) facing +z; its right is -x
inline constexpr point_id microwave = 2; ///< stance (0, 0, 5) facing +z
inline constexpr point_id shelf = 3;     ///< stance (3, 0, 0) facing +z
} // namespace op

/// Interaction point ids of `rules_scene()`, with their zone seen from their object point's stance.
namespace ip {
inline constexpr point_id cup_handle = 10;     ///< table, right zone, grasp lift
inline constexpr point_id cup_opening = 11;    ///< table, right zone, pour put (a receiver)
inline constexpr point_id kettle_handle = 20;  ///< table, left zone, grasp lift; the kettle is filled
inline constexpr point_id kettle_body = 21;    ///< table, left zone, grasp (not a receiver)
inline constexpr point_id bottle_body = 30;    ///< table, mid, grasp lift
inline constexpr point_id bottle_cap = 31;     ///< table, mid, rotate
inline constexpr point_id rail = 40;           ///< table, mid, wall-mounted, grasp pull
inline constexpr point_id light_switch = 41;   ///< table, mid, wall-mounted, press
inline constexpr point_id drawer_handle = 50;  ///< table, mid, push pull
inline constexpr point_id crate_left = 60;     ///< table, left zone, two-handed, grasp lift
inline constexpr point_id crate_right = 61;    ///< table, right zone, two-handed, grasp lift
inline constexpr point_id table_top = 70;      ///< table, mid, fixed, put (a surface)
inline constexpr point_id apple = 80;          ///< shelf, mid, grasp; out of reach from the table
inline constexpr point_id door_handle = 90;    ///< microwave, left zone, fixed, push pull
inline constexpr point_id interior = 91;       ///< microwave, mid, fixed, put (an interior)
inline constexpr point_id start_button = 92;   ///< microwave, right zone, fixed, press
inline constexpr point_id lunch_box = 100;     ///< shelf, right zone, grasp lift
inline constexpr point_id shelf_board = 101;   ///< shelf, left zone, fixed, put
} // namespace ip

/// One interaction point.
inline InteractionPoint point(point_id id, Vec3 position, std::string object, std::string part, PrimitiveSet affordances,
                              std::vector<std::string> attributes = {}) {
  InteractionPoint p;
  p.id = id;
  p.position = position;
  p.descriptor.object = std::move(object);
  p.descriptor.part = std::move(part);
  p.descriptor.affordances = affordances;
  p.descriptor.attributes = std::move(attributes);
  return p;
}

/// A small scene with a table (cup, kettle, bottle, wall rail and switch, drawer, two-handed crate, table top),
/// a microwave (door handle, interior, start button) and a shelf (apple, lunch box, shelf board).
/// The agent starts at the table's stance. Body parameters are the defaults (radius 1.2 m, mid half-width 0.15 m).
inline Scene rules_scene() {
  using P = Primitive;
  Scene s;
  s.name = "rules_test";
  s.label = "Rules Test Room";
  s.agent = Pose{Vec3(0, 0, 0), 0.0};
  s.object_points = {
      ObjectPoint{op::table, "table", Vec3(0, 0, 0.8), Pose{Vec3(0, 0, 0), 0.0}},
      ObjectPoint{op::microwave, "microwave", Vec3(0, 0, 5.6), Pose{Vec3(0, 0, 5), 0.0}},
      ObjectPoint{op::shelf, "shelf", Vec3(3, 0, 0.8), Pose{Vec3(3, 0, 0), 0.0}},
  };
  s.interaction_points = {
      point(ip::cup_handle, Vec3(-0.40, 0.9, 0.5), "cup", "handle", {P::grasp, P::lift}, {"small item"}),
      point(ip::cup_opening, Vec3(-0.45, 1.0, 0.5), "cup", "opening", {P::pour, P::put}, {"empty"}),
      point(ip::kettle_handle, Vec3(0.40, 0.9, 0.5), "kettle", "handle", {P::grasp, P::lift}, {"filled"}),
      point(ip::kettle_body, Vec3(0.45, 0.9, 0.55), "kettle", "body", {P::grasp}, {"filled"}),
      point(ip::bottle_body, Vec3(0.0, 0.9, 0.6), "bottle", "body", {P::grasp, P::lift}),
      point(ip::bottle_cap, Vec3(0.0, 1.1, 0.6), "bottle", "cap", {P::rotate}),
      point(ip::rail, Vec3(-0.05, 1.2, 0.9), "rail", "handle", {P::grasp, P::pull}, {"wall-mounted"}),
      point(ip::light_switch, Vec3(0.05, 1.3, 0.9), "light_switch", "button", {P::press}, {"wall-mounted"}),
      point(ip::drawer_handle, Vec3(0.1, 0.7, 0.8), "drawer", "handle", {P::push, P::pull}, {"closed"}),
      point(ip::crate_left, Vec3(0.3, 0.5, 0.7), "crate", "handle", {P::grasp, P::lift}, {"two-handed", "heavy"}),
      point(ip::crate_right, Vec3(-0.3, 0.5, 0.7), "crate", "handle", {P::grasp, P::lift}, {"two-handed", "heavy"}),
      point(ip::table_top, Vec3(0.0, 0.8, 0.9), "table", "surface", {P::put}, {"fixed"}),
      point(ip::apple, Vec3(3.0, 0.9, 0.6), "apple", "body", {P::grasp, P::lift}),
      point(ip::door_handle, Vec3(0.3, 1.0, 5.5), "microwave", "door handle", {P::push, P::pull},
            {"fixed", "hinged", "opens horizontally"}),
      point(ip::interior, Vec3(0.0, 1.0, 5.6), "microwave", "interior", {P::put}, {"fixed"}),
      point(ip::start_button, Vec3(-0.3, 1.0, 5.5), "microwave", "button", {P::press}, {"fixed"}),
      point(ip::lunch_box, Vec3(2.7, 1.0, 0.5), "lunch_box", "body", {P::grasp, P::lift}, {"small item", "on shelf"}),
      point(ip::shelf_board, Vec3(3.2, 0.8, 0.6), "shelf", "board", {P::put}, {"fixed"}),
  };
  return s;
}

/// The stance at object point `id` of `scene`.
inline Pose stance_of(const Scene& scene, point_id id) {
  return stance_at(*scene.find_object_point(id), scene.agent, scene.body);
}

/// One hand's action.
inline HandAction act(Primitive p, std::optional<point_id> at = std::nullopt) { return HandAction{p, at, {}}; }
/// An idle hand.
inline HandAction idle(std::optional<point_id> at = std::nullopt) { return act(Primitive::idle, at); }
/// A (right, left) tuple.
inline BimanualTuple tuple(HandAction right, HandAction left) { return BimanualTuple{std::move(right), std::move(left)}; }

/// A hand state in which the hands grip the given points of `scene` (0 = free).
inline HandState holding(const Scene& scene, point_id right, point_id left = 0) {
  HandState h;
  if (right) h.right = Grip{right, scene.find_interaction_point(right)->descriptor.object};
  if (left) h.left = Grip{left, scene.find_interaction_point(left)->descriptor.object};
  return h;
}

/// The codes of `vs`, in order.
inline std::vector<ViolationCode> codes(const std::vector<Violation>& vs) {
  std::vector<ViolationCode> out;
  for (const auto& v : vs) out.push_back(v.code);
  return out;
}

/// True when `vs` holds a violation with `code` about `w`.
inline bool has(const std::vector<Violation>& vs, ViolationCode code, Who w) {
  return std::any_of(vs.begin(), vs.end(), [&](const Violation& v) { return v.code == code && v.hand == w; });
}

/// True when `vs` holds a violation with `code` (any hand).
inline bool has(const std::vector<Violation>& vs, ViolationCode code) {
  return std::any_of(vs.begin(), vs.end(), [&](const Violation& v) { return v.code == code; });
}

/// Checks `t` at object point `at` with the hands in state `hands`: samples P^(t) there and runs the rules.
inline std::vector<Violation> check_at(const Scene& scene, const HandState& hands, point_id at, const BimanualTuple& t) {
  const auto sample = sample_points(scene, hands, stance_of(scene, at));
  return check_tuple(scene, hands, sample, t);
}

/// The status text of point `id`.
inline const std::vector<std::string>& status_of(const Scene& scene, point_id id) {
  return scene.find_interaction_point(id)->descriptor.status;
}

/// True when point `id` has the status entry `text`.
inline bool has_status(const Scene& scene, point_id id, const std::string& text) {
  const auto& s = status_of(scene, id);
  return std::find(s.begin(), s.end(), text) != s.end();
}

} // namespace bimanual::test
