#pragma once
/// @file
/// The deterministic scene-state update for one bimanual tuple: who holds what afterwards, where
/// released and placed objects end up, and the status text of the descriptors (docs/rules.md).

#include <bimanual/core/geometry.hpp>
#include <bimanual/core/hand.hpp>
#include <bimanual/core/hand_state.hpp>
#include <bimanual/core/ids.hpp>
#include <bimanual/core/points.hpp>
#include <bimanual/core/primitive.hpp>
#include <bimanual/core/scene.hpp>
#include <bimanual/core/tuple.hpp>

#include <algorithm>
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace bimanual {

/// True when any interaction point of `object` carries the `two-handed` attribute.
[[nodiscard]] inline bool object_is_two_handed(const Scene& scene, std::string_view object) noexcept {
  return std::any_of(scene.interaction_points.begin(), scene.interaction_points.end(),
                     [&](const InteractionPoint& p) { return p.descriptor.object == object && is_two_handed(p.descriptor); });
}

/// Parameters of the update that are not part of the scene.
struct UpdateOptions {
  double release_forward = 0.4; ///< a released object lands this far (metres) in front of the stance
};

/// Where a hand lets go of an object on `release`: `forward` metres in front of the stance, at `height`.
[[nodiscard]] inline Vec3 release_position(const Pose& stance, double height, double forward = 0.4) noexcept {
  Vec3 p = stance.position + stance.forward() * forward;
  p.y() = height;
  return p;
}

/// The past-tense status text an action leaves on the acted point ("pressed", ...); empty for the others.
[[nodiscard]] constexpr std::string_view action_status(Primitive p) noexcept {
  switch (p) {
    case Primitive::press: return "pressed";
    case Primitive::push: return "pushed";
    case Primitive::pull: return "pulled";
    case Primitive::lift: return "lifted";
    case Primitive::rotate: return "rotated";
    default: return {};
  }
}

/// True when a put onto `target` places the object inside it rather than on it: the part is interior,
/// inside, opening, cavity or compartment, or the point has the attribute "open top".
[[nodiscard]] inline bool places_inside(const Descriptor& target) noexcept {
  constexpr std::array<std::string_view, 5> inner{"interior", "inside", "opening", "cavity", "compartment"};
  return std::any_of(inner.begin(), inner.end(), [&](std::string_view w) { return iequals(target.part, w); }) ||
         has_attribute(target, "open top");
}

namespace detail {

/// A grip seen without copying: the point and a view of the object name (into the scene or the hand state).
struct grip_ref {
  point_id point = 0;       ///< the gripped interaction point
  std::string_view object;  ///< the object it belongs to
  friend bool operator==(const grip_ref&, const grip_ref&) = default;
};

/// The grip as a view.
[[nodiscard]] inline grip_ref ref_of(const Grip& g) noexcept { return {g.point, g.object}; }

/// True when `a` (by a hand gripping `g`) lets go of the held object: a release naming no point or a
/// point of the held object, or a put onto an existing point of another object.
[[nodiscard]] inline bool lets_go(const Scene& scene, const HandAction& a, const Grip& g) noexcept {
  if (a.action == Primitive::release) {
    if (!a.point) return true;
    const InteractionPoint* p = scene.find_interaction_point(*a.point);
    return p && p->descriptor.object == g.object;
  }
  if (a.action == Primitive::put && a.point) {
    const InteractionPoint* p = scene.find_interaction_point(*a.point);
    return p && p->descriptor.object != g.object;
  }
  return false;
}

/// True when `a` is a grasp of an existing point of `object`.
[[nodiscard]] inline bool grasps_object(const Scene& scene, const HandAction& a, std::string_view object) noexcept {
  if (a.action != Primitive::grasp || !a.point) return false;
  const InteractionPoint* p = scene.find_interaction_point(*a.point);
  return p && p->descriptor.object == object;
}

/// What hand `h` grips after tuple `t`, judged from the state before the tuple (parallel semantics).
/// Only well-defined effects apply: a grasp needs a free hand, an existing point that is not fixed, and an
/// object the other hand does not hold (unless it lets go of it in this tuple, or the object is two-handed
/// and both hands grasp it now); a release or put needs a hand that holds something. Allocates nothing.
[[nodiscard]] inline std::optional<grip_ref> grip_after(const Scene& scene, const HandState& hands,
                                                        const BimanualTuple& t, Hand h) noexcept {
  const HandAction& a = t.of(h);
  const std::optional<Grip>& g = hands.of(h);
  const std::optional<grip_ref> keep = g ? std::optional<grip_ref>(ref_of(*g)) : std::nullopt;
  switch (a.action) {
    case Primitive::release:
    case Primitive::put: return (g && lets_go(scene, a, *g)) ? std::nullopt : keep;
    case Primitive::grasp: {
      if (g || !a.point) return keep;
      const InteractionPoint* p = scene.find_interaction_point(*a.point);
      if (!p || is_fixed(p->descriptor)) return keep;
      const std::string_view object = p->descriptor.object;
      const std::optional<Grip>& og = hands.of(other(h));
      if (og && og->object == object) {
        const HandAction& oa = t.of(other(h));
        const bool handover = lets_go(scene, oa, *og);
        const bool joint = object_is_two_handed(scene, object) && grasps_object(scene, oa, object);
        if (!handover && !joint) return keep;
      }
      return grip_ref{p->id, object};
    }
    default: return keep;
  }
}

/// Status kinds the update owns; each appears at most once per point.
enum class status_kind : unsigned char { held, placed, poured, acted };

/// True when `s` is a status entry of kind `k`.
[[nodiscard]] inline bool is_status_of(status_kind k, std::string_view s) noexcept {
  switch (k) {
    case status_kind::held: return s.substr(0, 8) == "held by ";
    case status_kind::placed: return s.substr(0, 7) == "placed ";
    case status_kind::poured: return s.substr(0, 12) == "poured into ";
    case status_kind::acted:
      return s == "pressed" || s == "pushed" || s == "pulled" || s == "lifted" || s == "rotated";
  }
  return false;
}

/// Replaces the status entry of kind `k` on `d` with `text` (removes it when `text` is empty).
inline void set_status(Descriptor& d, status_kind k, std::string_view text) {
  std::erase_if(d.status, [&](const std::string& s) { return is_status_of(k, s); });
  if (!text.empty()) d.status.emplace_back(text);
}

/// Sets the status entry of kind `k` on every point of `object`.
inline void set_object_status(Scene& scene, std::string_view object, status_kind k, std::string_view text) {
  for (auto& p : scene.interaction_points)
    if (p.descriptor.object == object) set_status(p.descriptor, k, text);
}

} // namespace detail

/// H_{t+1}: the hand state after tuple `t`, computed from `hands` (the state before it). Both hands' effects
/// are judged on the state before the tuple; only well-defined effects apply (see docs/rules.md), so the
/// result is the most plausible state even for a tuple with violations.
[[nodiscard]] inline HandState next_hand_state(const Scene& scene, const HandState& hands, const BimanualTuple& t) {
  HandState out;
  for (Hand h : {Hand::right, Hand::left}) {
    const auto after = detail::grip_after(scene, hands, t, h);
    const auto& before = hands.of(h);
    if (!after)
      out.of(h) = std::nullopt;
    else if (before && detail::ref_of(*before) == *after)
      out.of(h) = before;
    else
      out.of(h) = Grip{after->point, std::string(after->object)};
  }
  return out;
}

/// Applies tuple `t`, performed at `stance`, to the scene and the hand state:
/// - the hands take the state `next_hand_state` gives;
/// - an object no hand holds any more is moved (all its points translated alike) so the gripped point lands
///   on the put target's position (put), or at `release_position(stance, grip height)` (release);
/// - status text: "held by right hand" / "held by left hand" / "held by both hands" on a held object's points
///   (removed when released), "placed in X" / "placed on X" after a put (removed when grasped again),
///   "poured into X" on the pouring object's points, and "pressed", "pushed", "pulled", "lifted", "rotated" on
///   the acted point (the latest only).
inline void apply(Scene& scene, HandState& hands, const BimanualTuple& t, const Pose& stance,
                  const UpdateOptions& options = {}) {
  const HandState before = hands;
  HandState after = next_hand_state(scene, before, t);

  // Point-level and pour status: judged on the state before the tuple.
  for (Hand h : {Hand::right, Hand::left}) {
    const HandAction& a = t.of(h);
    if (!a.point) continue;
    InteractionPoint* p = scene.find_interaction_point(*a.point);
    if (!p) continue;
    if (const std::string_view s = action_status(a.action); !s.empty())
      detail::set_status(p->descriptor, detail::status_kind::acted, s);
    const auto& g = before.of(h);
    if (a.action == Primitive::pour && g && p->descriptor.object != g->object) {
      const std::string text = "poured into " + p->descriptor.object;
      detail::set_object_status(scene, g->object, detail::status_kind::poured, text);
    }
  }

  // Objects no hand holds any more: move them and mark where they were put. A put is applied before a
  // release of the same object; among equals the right hand comes first.
  std::optional<std::string> moved;
  for (const bool puts : {true, false}) {
    for (Hand h : {Hand::right, Hand::left}) {
      const auto& g = before.of(h);
      if (!g || after.of(h) || after.holds_any(g->object)) continue;
      const HandAction& a = t.of(h);
      if ((a.action == Primitive::put) != puts) continue;
      if (moved && *moved == g->object) continue;
      const InteractionPoint* grip_point = scene.find_interaction_point(g->point);
      if (!grip_point) continue;
      Vec3 target;
      std::string placed;
      if (puts) {
        const InteractionPoint* site = scene.find_interaction_point(*a.point); // exists: lets_go checked it
        target = site->position;
        placed = std::string(places_inside(site->descriptor) ? "placed in " : "placed on ") + site->descriptor.object;
      } else {
        target = release_position(stance, grip_point->position.y(), options.release_forward);
      }
      const Vec3 delta = target - grip_point->position;
      for (auto& p : scene.interaction_points)
        if (p.descriptor.object == g->object) p.position += delta;
      detail::set_object_status(scene, g->object, detail::status_kind::placed, placed);
      moved = g->object;
    }
  }

  // Newly gripped objects are no longer placed anywhere.
  for (Hand h : {Hand::right, Hand::left}) {
    const auto& g = after.of(h);
    if (g && !before.holds_any(g->object)) detail::set_object_status(scene, g->object, detail::status_kind::placed, {});
  }

  // Held status of every object held before or after the tuple.
  const std::array<const std::optional<Grip>*, 4> grips{&before.right, &before.left, &after.right, &after.left};
  for (const auto* g : grips) {
    if (!*g) continue;
    const std::string& object = (*g)->object;
    const bool r = after.holds(Hand::right, object);
    const bool l = after.holds(Hand::left, object);
    const std::string_view text = (r && l) ? "held by both hands"
                                  : r      ? "held by right hand"
                                  : l      ? "held by left hand"
                                           : std::string_view{};
    detail::set_object_status(scene, object, detail::status_kind::held, text);
  }

  hands = std::move(after);
}

} // namespace bimanual
