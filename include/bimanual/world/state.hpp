#pragma once
/// @file
/// The simulation state: the hand state, each object's state values and its placement, stored as the
/// differences from the world's initial state so that a state is small, canonical, comparable and hashable.
/// Also the evaluation of compiled conditions on a state.

#include <bimanual/core/geometry.hpp>
#include <bimanual/core/hand.hpp>
#include <bimanual/core/hand_state.hpp>
#include <bimanual/core/scene.hpp>
#include <bimanual/world/conditions.hpp>
#include <bimanual/world/truth.hpp>

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

namespace bimanual {

/// One state value that differs from the initial state.
struct ValueChange {
  object_index object = 0;     ///< whose
  key_id key = 0;              ///< which key
  value_id value = none_value; ///< its value now
  friend bool operator==(const ValueChange&, const ValueChange&) = default;
};

/// Where an object is now, when that differs from the initial state: its relation to another object and the
/// translation of all its points from their scene positions.
struct Placement {
  object_index object = 0;            ///< whose
  Relation relation = Relation::none; ///< in / on another object, or none (also while held)
  object_index other = no_object;     ///< the object of the relation
  Vec3 offset = Vec3::Zero();         ///< added to the scene position of each of its points
  friend bool operator==(const Placement& a, const Placement& b) noexcept {
    return a.object == b.object && a.relation == b.relation && a.other == b.other && a.offset == b.offset;
  }
};

/// A world state: the hand state plus what differs from the world's initial state. Two states are equal when
/// they describe the same world; `hash()` agrees with `==`. Objects a hand holds are "held"; everything else
/// is where its placement (or the initial state) says.
class WorldState {
 public:
  /// The state with both hands free and everything as the world starts (use `initial_world_state` for a scene's).
  WorldState() = default;
  /// The initial state with the given hand state.
  explicit WorldState(HandState hands) : hands_(std::move(hands)) {}

  /// What each hand holds.
  [[nodiscard]] const HandState& hands() const noexcept { return hands_; }
  /// What each hand holds (mutable).
  [[nodiscard]] HandState& hands() noexcept { return hands_; }

  /// The value of `key` of object `o` (its initial value unless changed).
  [[nodiscard]] value_id value(const WorldTruth& w, object_index o, key_id key) const noexcept {
    const auto it = find_value(o, key);
    if (it != values_.end() && it->object == o && it->key == key) return it->value;
    return w.objects()[o].initial(key);
  }
  /// Sets `key` of object `o` to `v` (`none_value` unsets it).
  void set_value(const WorldTruth& w, object_index o, key_id key, value_id v) {
    const auto it = find_value(o, key);
    const bool present = it != values_.end() && it->object == o && it->key == key;
    const bool initial = w.objects()[o].initial(key) == v;
    if (present) {
      if (initial)
        values_.erase(it);
      else
        it->value = v;
    } else if (!initial) {
      values_.insert(it, ValueChange{o, key, v});
    }
  }

  /// The relation of object `o` and the object of it (none while held).
  [[nodiscard]] std::pair<Relation, object_index> relation(const WorldTruth& w, object_index o) const noexcept {
    if (const Placement* p = placement(o)) return {p->relation, p->other};
    const WorldObject& obj = w.objects()[o];
    return {obj.relation, obj.relation_object};
  }
  /// The translation of object `o`'s points from their scene positions.
  [[nodiscard]] Vec3 offset(object_index o) const noexcept {
    const Placement* p = placement(o);
    return p ? p->offset : Vec3::Zero();
  }
  /// Sets where object `o` is: its relation and the translation of its points.
  void set_placement(const WorldTruth& w, object_index o, Relation r, object_index other, const Vec3& offset) {
    const auto it = find_placement(o);
    const bool present = it != placements_.end() && it->object == o;
    const WorldObject& obj = w.objects()[o];
    if (r == Relation::none) other = no_object;
    const bool initial = obj.relation == r && obj.relation_object == other && offset == Vec3::Zero();
    if (present) {
      if (initial)
        placements_.erase(it);
      else
        *it = Placement{o, r, other, offset};
    } else if (!initial) {
      placements_.insert(it, Placement{o, r, other, offset});
    }
  }

  /// The values that differ from the initial state, sorted by (object, key).
  [[nodiscard]] const std::vector<ValueChange>& changed_values() const noexcept { return values_; }
  /// The placements that differ from the initial state, sorted by object.
  [[nodiscard]] const std::vector<Placement>& changed_placements() const noexcept { return placements_; }

  /// A hash that agrees with `==`.
  [[nodiscard]] std::size_t hash() const noexcept {
    std::uint64_t h = 0x9e3779b97f4a7c15ull;
    const auto mix = [&h](std::uint64_t v) {
      h ^= v + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
      h *= 0xff51afd7ed558ccdull;
    };
    for (const auto* g : {&hands_.right, &hands_.left}) mix(*g ? static_cast<std::uint64_t>((*g)->point) * 2 + 1 : 0);
    for (const auto& v : values_) mix((static_cast<std::uint64_t>(v.object) << 32) ^ (static_cast<std::uint64_t>(v.key) << 16) ^ v.value);
    for (const auto& p : placements_) {
      mix((static_cast<std::uint64_t>(p.object) << 8) ^ static_cast<std::uint64_t>(p.relation) ^
          (static_cast<std::uint64_t>(p.other) << 40));
      for (int i = 0; i < 3; ++i) mix(std::bit_cast<std::uint64_t>(p.offset[i] + 0.0)); // -0.0 hashes as 0.0
    }
    return static_cast<std::size_t>(h);
  }

  /// Same hands, same values, same placements. Grips compare by point (the object follows from it).
  friend bool operator==(const WorldState& a, const WorldState& b) noexcept {
    const auto same_grip = [](const std::optional<Grip>& x, const std::optional<Grip>& y) {
      return x.has_value() == y.has_value() && (!x || x->point == y->point);
    };
    return same_grip(a.hands_.right, b.hands_.right) && same_grip(a.hands_.left, b.hands_.left) &&
           a.values_ == b.values_ && a.placements_ == b.placements_;
  }

 private:
  std::vector<ValueChange>::iterator find_value(object_index o, key_id key) noexcept {
    return std::lower_bound(values_.begin(), values_.end(), std::pair{o, key}, less_value);
  }
  [[nodiscard]] std::vector<ValueChange>::const_iterator find_value(object_index o, key_id key) const noexcept {
    return std::lower_bound(values_.begin(), values_.end(), std::pair{o, key}, less_value);
  }
  static bool less_value(const ValueChange& v, const std::pair<object_index, key_id>& k) noexcept {
    return v.object != k.first ? v.object < k.first : v.key < k.second;
  }
  std::vector<Placement>::iterator find_placement(object_index o) noexcept {
    return std::lower_bound(placements_.begin(), placements_.end(), o,
                            [](const Placement& p, object_index x) { return p.object < x; });
  }
  [[nodiscard]] const Placement* placement(object_index o) const noexcept {
    const auto it = std::lower_bound(placements_.begin(), placements_.end(), o,
                                     [](const Placement& p, object_index x) { return p.object < x; });
    return it != placements_.end() && it->object == o ? &*it : nullptr;
  }

  HandState hands_;
  std::vector<ValueChange> values_;
  std::vector<Placement> placements_;
};

/// The state a plan starts from: the scene's initial hand state, the world's initial values and locations.
[[nodiscard]] inline WorldState initial_world_state(const Scene& scene) { return WorldState(initial_hand_state(scene)); }

/// The object hand `h` holds in `s`, or no_object.
[[nodiscard]] inline object_index held_object(const WorldTruth& w, const WorldState& s, Hand h) {
  const auto& g = s.hands().of(h);
  return g ? w.object_of_point_id(g->point) : no_object;
}

/// The current position of the interaction point with index `i`: its scene position moved by its object's
/// placement. A held object keeps the position it had when it was grasped.
[[nodiscard]] inline Vec3 point_position(const WorldTruth& w, const Scene& scene, const WorldState& s, std::uint32_t i) {
  return scene.interaction_points[i].position + s.offset(w.object_of_point(i));
}

/// The current position of interaction point `id`, or nothing when the scene lacks it.
[[nodiscard]] inline std::optional<Vec3> point_position_of(const WorldTruth& w, const Scene& scene, const WorldState& s,
                                                           point_id id) {
  const auto i = w.point_index(id);
  if (!i) return std::nullopt;
  return point_position(w, scene, s, *i);
}

/// Who acts while a condition is judged: the object the acting hand holds, and what each hand holds.
struct EvalContext {
  object_index held = no_object;                  ///< what `held` names (the acting hand's object)
  object_index right = no_object;                 ///< what the right hand holds
  object_index left = no_object;                  ///< what the left hand holds

  /// The context of hand `h` acting in state `s` (`held` = what `h` holds).
  [[nodiscard]] static EvalContext of(const WorldTruth& w, const WorldState& s, std::optional<Hand> h = std::nullopt) {
    EvalContext c;
    c.right = held_object(w, s, Hand::right);
    c.left = held_object(w, s, Hand::left);
    if (h) c.held = *h == Hand::right ? c.right : c.left;
    return c;
  }
};

/// The object `r` names in context `c` (no_object for `held` with a free hand).
[[nodiscard]] constexpr object_index resolve(const ObjectRef& r, const EvalContext& c) noexcept {
  return r.kind == ObjectRef::Kind::held ? c.held : r.index;
}

/// The value of operand `v` in state `s`.
[[nodiscard]] inline value_id evaluate(const Operand& v, const WorldTruth& w, const WorldState& s, const EvalContext& c) noexcept {
  if (!v.is_key) return v.value;
  const object_index o = resolve(v.object, c);
  return o == no_object ? none_value : s.value(w, o, v.key);
}

/// True when some object is directly `r` (in / on) `container` in state `s`.
[[nodiscard]] inline bool has_related(const WorldTruth& w, const WorldState& s, object_index container, Relation r) noexcept {
  for (object_index o = 0; o < w.objects().size(); ++o) {
    const auto [rel, other] = s.relation(w, o);
    if (other == container && rel == r) return true;
  }
  return false;
}

/// Calls `f(o)` for every object directly `r` (in / on) `container` in state `s`, in index order.
template <class F>
void for_each_related(const WorldTruth& w, const WorldState& s, object_index container, Relation r, F&& f) {
  for (object_index o = 0; o < w.objects().size(); ++o) {
    const auto [rel, other] = s.relation(w, o);
    if (other == container && rel == r) f(o);
  }
}

/// True when condition `cond` holds in state `s` (context `c`). An object that `held` names while the hand
/// is free reads as having no state and no location.
[[nodiscard]] inline bool holds(const Condition& cond, const WorldTruth& w, const WorldState& s, const EvalContext& c) noexcept {
  const object_index o = resolve(cond.subject, c);
  bool r = false;
  switch (cond.kind) {
    case Condition::Kind::equals:
    case Condition::Kind::not_equals: {
      const value_id lhs = o == no_object ? none_value : s.value(w, o, cond.key);
      const bool eq = lhs == evaluate(cond.value, w, s, c);
      r = cond.kind == Condition::Kind::equals ? eq : !eq;
      break;
    }
    case Condition::Kind::in:
    case Condition::Kind::on: {
      const object_index t = resolve(cond.target, c);
      if (o != no_object && t != no_object) {
        const auto [rel, other] = s.relation(w, o);
        r = other == t && rel == (cond.kind == Condition::Kind::in ? Relation::in : Relation::on);
      }
      break;
    }
    case Condition::Kind::held: r = o != no_object && (o == c.right || o == c.left); break;
    case Condition::Kind::held_by: r = o != no_object && o == (cond.hand == Hand::right ? c.right : c.left); break;
    case Condition::Kind::any_in: r = o != no_object && has_related(w, s, o, Relation::in); break;
    case Condition::Kind::any_on: r = o != no_object && has_related(w, s, o, Relation::on); break;
    case Condition::Kind::empty:
      r = o != no_object && !has_related(w, s, o, Relation::in) && !has_related(w, s, o, Relation::on);
      break;
  }
  return cond.negated ? !r : r;
}

/// True when every condition of `conds` holds.
[[nodiscard]] inline bool all_hold(const std::vector<Condition>& conds, const WorldTruth& w, const WorldState& s,
                                   const EvalContext& c) noexcept {
  return std::all_of(conds.begin(), conds.end(), [&](const Condition& x) { return holds(x, w, s, c); });
}

/// True when every goal condition of `task` holds in `s`.
[[nodiscard]] inline bool goal_holds(const WorldTruth& w, const WorldState& s, const WorldTask& task) {
  return all_hold(task.goal, w, s, EvalContext::of(w, s));
}

} // namespace bimanual

/// Hashing a WorldState, for unordered containers.
template <>
struct std::hash<bimanual::WorldState> {
  /// The state's own hash.
  [[nodiscard]] std::size_t operator()(const bimanual::WorldState& s) const noexcept { return s.hash(); }
};
