#pragma once
/// @file
/// Goal relevance: which (interaction point, action) pairs can matter for a task's goal, computed backwards
/// from the goal through the action table's effects and conditions and the built-in semantics (grasp, put,
/// release, pour, container access). The exact planner tries only the kept pairs, so a scene with many
/// distractor objects stays fast; docs/planner.md proves that the pruning keeps every optimal plan.
/// Also a static check that finds goal conditions no action can ever make hold.

#include <bimanual/core/points.hpp>
#include <bimanual/core/primitive.hpp>
#include <bimanual/core/scene.hpp>
#include <bimanual/world/conditions.hpp>
#include <bimanual/world/state.hpp>
#include <bimanual/world/truth.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace bimanual {

/// The (point, action) pairs the exact planner tries for one task, and why.
struct Relevance {
  std::vector<PrimitiveSet> actions;   ///< by interaction point index: the actions tried there (release is always tried)
  std::vector<bool> objects;           ///< by object index: true when something about the object can matter
  std::vector<bool> locations;         ///< by object index: true when where the object is can matter (it may be carried)
  bool parking = false;                ///< true when some goal-relevant object can be carried: every put site is kept
  bool pruned = true;                  ///< false for `keep_every_action` (nothing was pruned)

  /// True when the planner tries `action` on the point with index `point_index`.
  [[nodiscard]] bool keeps(std::uint32_t point_index, Primitive action) const noexcept {
    return point_index < actions.size() && actions[point_index].contains(action);
  }
  /// Number of interaction points with at least one kept action.
  [[nodiscard]] std::size_t kept_points() const noexcept {
    return static_cast<std::size_t>(std::count_if(actions.begin(), actions.end(), [](PrimitiveSet s) { return !s.empty(); }));
  }
  /// Number of objects marked relevant.
  [[nodiscard]] std::size_t relevant_objects() const noexcept {
    return static_cast<std::size_t>(std::count(objects.begin(), objects.end(), true));
  }
};

/// A goal condition that no sequence of actions can make hold, and why.
struct UnachievableGoal {
  std::size_t goal = 0; ///< index of the condition in the task's goal
  std::string reason;   ///< a sentence naming the condition and what is missing
};

namespace detail::relevance {

/// True when the object can be grasped and carried.
[[nodiscard]] inline bool movable(const WorldObject& o) noexcept { return o.mobility != Mobility::fixed; }

/// The values one (object, key) may take: a small set, or anything.
struct value_set {
  std::vector<value_id> values; ///< values it may take (the initial one included)
  bool any = false;             ///< true when any value is possible (copied from another key)

  /// True when `v` may be taken.
  [[nodiscard]] bool may_be(value_id v) const noexcept {
    return any || std::find(values.begin(), values.end(), v) != values.end();
  }
  /// True when some value other than `v` may be taken.
  [[nodiscard]] bool may_differ(value_id v) const noexcept {
    return any || std::any_of(values.begin(), values.end(), [v](value_id x) { return x != v; });
  }
  /// Adds `v`; returns true when it is new.
  bool add(value_id v) {
    if (any || may_be(v)) return false;
    values.push_back(v);
    return true;
  }
  /// Allows any value; returns true when it is new.
  bool add_any() {
    if (any) return false;
    any = true;
    return true;
  }
};

/// Static facts of one world: what each object may hold, where it may be placed.
class world_facts {
 public:
  world_facts(const WorldTruth& w, const Scene& scene) : w_(w) {
    no_ = w.objects().size();
    nk_ = w.symbols().key_count();
    values_.resize(no_ * nk_);
    put_in_.assign(no_, false);
    put_on_.assign(no_, false);
    pour_.assign(no_, false);
    for (object_index o = 0; o < no_; ++o)
      for (std::size_t k = 0; k < nk_; ++k) values_[o * nk_ + k].add(w.objects()[o].initial(static_cast<key_id>(k)));
    for (std::uint32_t i = 0; i < scene.interaction_points.size(); ++i) {
      const object_index o = w.object_of_point(i);
      const PrimitiveSet aff = scene.interaction_points[i].descriptor.affordances;
      if (aff.contains(Primitive::put)) (w.put_relation(i) == Relation::in ? put_in_ : put_on_)[o] = true;
      if (aff.contains(Primitive::pour)) pour_[o] = true;
    }
    // Everything any assignment may write, to a fixpoint (values copied from other keys make "any").
    for (bool changed = true; changed;) {
      changed = false;
      for (const ActionRule& r : w.actions())
        for (const Effect& e : r.effects)
          for (const Assignment& a : e.then)
            for_each_target(a, [&](object_index x) {
              value_set& s = values_[x * nk_ + a.key];
              changed = (a.value.is_key ? s.add_any() : s.add(a.value.value)) || changed;
            });
      // Pour copies the pourer's contents: the target may hold whatever some carried object may hold.
      const key_id c = w.contains_key();
      for (object_index t = 0; t < no_; ++t) {
        if (!pour_[t]) continue;
        for (object_index x = 0; x < no_; ++x) {
          if (x == t || !movable(w.objects()[x])) continue;
          const value_set& src = values_[x * nk_ + c];
          if (src.any) changed = values_[t * nk_ + c].add_any() || changed;
          else
            for (value_id v : src.values)
              if (v != none_value) changed = values_[t * nk_ + c].add(v) || changed;
        }
      }
    }
  }

  /// The values `o.key` may take.
  [[nodiscard]] const value_set& values(object_index o, key_id key) const { return values_[o * nk_ + key]; }
  /// True when something can be put in (`Relation::in`) or on (`Relation::on`) object `o`.
  [[nodiscard]] bool has_site(object_index o, Relation r) const {
    return r == Relation::in ? put_in_[o] : r == Relation::on ? put_on_[o] : (put_in_[o] || put_on_[o]);
  }
  /// True when `o` has a point that affords pour.
  [[nodiscard]] bool pourable(object_index o) const { return pour_[o]; }
  /// True when object `x` may end up `r` (in / on) `c`: it starts there, or it can be carried and put there.
  [[nodiscard]] bool may_relate(object_index x, Relation r, object_index c) const {
    const WorldObject& ox = w_.objects()[x];
    if (ox.relation == r && ox.relation_object == c) return true;
    return movable(ox) && x != c && has_site(c, r);
  }
  /// Calls `f(x)` for every object assignment `a` may write.
  template <class F>
  void for_each_target(const Assignment& a, F&& f) const {
    if (a.kind == Assignment::Kind::object) {
      if (a.target.kind == ObjectRef::Kind::named) {
        f(a.target.index);
      } else {
        for (object_index x = 0; x < no_; ++x)
          if (movable(w_.objects()[x])) f(x);
      }
      return;
    }
    const Relation r = a.kind == Assignment::Kind::each_in ? Relation::in : Relation::on;
    if (a.target.kind != ObjectRef::Kind::named) {
      for (object_index x = 0; x < no_; ++x)
        if (movable(w_.objects()[x])) f(x);
      return;
    }
    for (object_index x = 0; x < no_; ++x)
      if (may_relate(x, r, a.target.index)) f(x);
  }
  /// Number of objects.
  [[nodiscard]] std::size_t objects() const noexcept { return no_; }
  /// Number of keys.
  [[nodiscard]] std::size_t keys() const noexcept { return nk_; }

 private:
  const WorldTruth& w_;
  std::size_t no_ = 0, nk_ = 0;
  std::vector<value_set> values_;
  std::vector<bool> put_in_, put_on_, pour_;
};

/// How a condition is read: it must hold (goals, requires, access lists), or either way matters (the `when`
/// of an effect: true to make it happen, false to keep it from happening).
enum class read_mode : std::uint8_t { must_hold, either };

/// The backward closure: the values and locations that can matter, and the rules that can produce them.
class closure {
 public:
  closure(const WorldTruth& w, const Scene& scene, const WorldState& start)
      : w_(w), scene_(scene), facts_(w, scene), start_(start) {
    want_.resize(facts_.objects() * facts_.keys());
    location_.assign(facts_.objects(), false);
    rule_.assign(w.actions().size(), false);
    pour_target_.assign(facts_.objects(), false);
  }

  /// Marks what the goal conditions read.
  void seed(const WorldTask& task) {
    for (const Condition& c : task.goal) read(c, read_mode::must_hold, false, no_object, Relation::none);
  }

  /// Runs the closure to its fixpoint.
  void run() {
    for (bool again = true; again;) {
      changed_ = false;
      for (std::size_t r = 0; r < w_.actions().size(); ++r) visit_rule(r);
      visit_builtins();
      again = changed_;
    }
  }

  /// The result.
  [[nodiscard]] Relevance result() const {
    Relevance out;
    const std::size_t np = scene_.interaction_points.size();
    out.actions.assign(np, PrimitiveSet{});
    out.objects.assign(facts_.objects(), false);
    out.locations = location_;
    out.parking = parking();
    for (std::uint32_t i = 0; i < np; ++i) {
      const object_index o = w_.object_of_point(i);
      const PrimitiveSet keep = keep_of(i);
      out.actions[i] = keep;
      // A put site kept only for setting carried objects down does not make its object relevant.
      PrimitiveSet acting = keep;
      if (!rule_kept(i, Primitive::put)) acting.erase(Primitive::put);
      if (!acting.empty()) out.objects[o] = true;
    }
    for (object_index o = 0; o < facts_.objects(); ++o) {
      if (location_[o]) out.objects[o] = true;
      for (std::size_t k = 0; k < facts_.keys(); ++k)
        if (wanted(o, static_cast<key_id>(k))) out.objects[o] = true;
    }
    return out;
  }

 private:
  /// The actions kept on the point with index `i` (release aside: always tried).
  [[nodiscard]] PrimitiveSet keep_of(std::uint32_t i) const {
    const object_index o = w_.object_of_point(i);
    const WorldObject& obj = w_.objects()[o];
    const PrimitiveSet aff = scene_.interaction_points[i].descriptor.affordances;
    PrimitiveSet keep;
    if (aff.contains(Primitive::grasp) && movable(obj) && location_[o]) keep.insert(Primitive::grasp);
    if (aff.contains(Primitive::put) && (parking() || rule_kept(i, Primitive::put))) keep.insert(Primitive::put);
    if (aff.contains(Primitive::pour) && (pour_target_[o] || rule_kept(i, Primitive::pour))) keep.insert(Primitive::pour);
    for (Primitive p : {Primitive::press, Primitive::push, Primitive::pull, Primitive::lift, Primitive::rotate})
      if (aff.contains(p) && rule_kept(i, p)) keep.insert(p);
    if (one_hand_two_handed(o)) keep = aff; // see docs/planner.md: the one case where any action may matter
    keep.erase(Primitive::idle);
    keep.erase(Primitive::release);
    return keep;
  }

  [[nodiscard]] bool rule_kept(std::uint32_t i, Primitive a) const {
    const ActionRule* r = w_.rule(i, a);
    return r && rule_[static_cast<std::size_t>(r - w_.actions().data())];
  }

  /// True when a hand holds the two-handed object `o` alone at the start.
  [[nodiscard]] bool one_hand_two_handed(object_index o) const {
    if (w_.objects()[o].mobility != Mobility::two_handed) return false;
    const object_index r = held_object(w_, start_, Hand::right), l = held_object(w_, start_, Hand::left);
    return (r == o) != (l == o);
  }

  [[nodiscard]] bool parking() const {
    for (object_index o = 0; o < facts_.objects(); ++o)
      if (location_[o] && movable(w_.objects()[o])) return true;
    return false;
  }

  /// The values of `o.k` that matter.
  [[nodiscard]] const value_set& want(object_index o, key_id k) const { return want_[o * facts_.keys() + k]; }
  /// True when some value of `o.k` matters.
  [[nodiscard]] bool wanted(object_index o, key_id k) const {
    const value_set& s = want(o, k);
    return s.any || !s.values.empty();
  }
  /// True when a write of `v` (or of a copied value, `copy`) to `o.k` can produce a value that matters.
  [[nodiscard]] bool produces(object_index o, key_id k, value_id v, bool copy) const {
    return copy ? wanted(o, k) : want(o, k).may_be(v);
  }

  void want_value(object_index o, key_id k, value_id v) {
    if (o != no_object && want_[o * facts_.keys() + k].add(v)) changed_ = true;
  }
  void want_any(object_index o, key_id k) {
    if (o != no_object && want_[o * facts_.keys() + k].add_any()) changed_ = true;
  }
  void want_all(object_index o, key_id k, const value_set& s) {
    if (s.any) want_any(o, k);
    else
      for (value_id v : s.values) want_value(o, k, v);
  }
  void mark_location(object_index o) {
    if (o == no_object) return;
    if (!location_[o]) {
      location_[o] = true;
      changed_ = true;
    }
  }
  void mark_every_carried_location() {
    for (object_index x = 0; x < facts_.objects(); ++x)
      if (movable(w_.objects()[x])) mark_location(x);
  }

  /// Wants what makes `c` true (must_hold) or either value (either) of the key it reads on object `o`.
  void want_for(const Condition& c, object_index o, read_mode mode) {
    using K = Condition::Kind;
    if (mode == read_mode::either || c.value.is_key) {
      want_any(o, c.key);
      return;
    }
    const bool eq = (c.kind == K::equals) != c.negated;
    if (eq) want_value(o, c.key, c.value.value);
    else want_any(o, c.key);
  }

  /// True when `c` (whose subject is `held`) may hold while the acting hand holds `x`.
  [[nodiscard]] bool may_hold_on(const Condition& c, object_index x) const {
    using K = Condition::Kind;
    if (c.kind != K::equals && c.kind != K::not_equals) return true;
    if (c.value.is_key) return true;
    const value_set& s = facts_.values(x, c.key);
    const bool eq = (c.kind == K::equals) != c.negated;
    return eq ? s.may_be(c.value.value) : s.may_differ(c.value.value);
  }
  /// True when `c` (whose subject is `held`) may fail while the acting hand holds `x`.
  [[nodiscard]] bool may_fail_on(const Condition& c, object_index x) const {
    using K = Condition::Kind;
    if (c.kind != K::equals && c.kind != K::not_equals) return true;
    if (c.value.is_key) return true;
    const value_set& s = facts_.values(x, c.key);
    const bool eq = (c.kind == K::equals) != c.negated;
    return eq ? s.may_differ(c.value.value) : s.may_be(c.value.value);
  }

  /// True when `c` holds when `held` names no object (a free hand), judged on its form alone.
  [[nodiscard]] static bool holds_with_nothing(const Condition& c) {
    using K = Condition::Kind;
    bool base = false;
    switch (c.kind) {
      case K::equals: base = !c.value.is_key && c.value.value == none_value; break;
      case K::not_equals: base = !c.value.is_key && c.value.value != none_value; break;
      default: base = false; break;
    }
    return c.negated ? !base : base;
  }

  /// Marks what condition `c` reads. `needs_held`: the acting hand holds something whenever the action is
  /// allowed (put, pour, release). `implied_box` / `implied`: "any in/on" that box is implied by the effect.
  void read(const Condition& c, read_mode mode, bool needs_held, object_index implied_box, Relation implied) {
    using K = Condition::Kind;
    if (c.subject.kind == ObjectRef::Kind::held) {
      read_held(c, mode, needs_held);
      return;
    }
    switch (c.kind) {
      case K::equals:
      case K::not_equals: {
        want_for(c, c.subject.index, mode);
        if (c.value.is_key) {
          if (c.value.object.kind == ObjectRef::Kind::named)
            want_any(c.value.object.index, c.value.key);
          else
            for (object_index x = 0; x < facts_.objects(); ++x)
              if (movable(w_.objects()[x])) {
                want_any(x, c.value.key);
                mark_location(x);
              }
        }
        break;
      }
      case K::in:
      case K::on:
      case K::held:
      case K::held_by:
        mark_location(c.subject.index);
        if ((c.kind == K::in || c.kind == K::on) && c.target.kind == ObjectRef::Kind::held) mark_every_carried_location();
        break;
      case K::any_in:
      case K::any_on:
      case K::empty: {
        const object_index box = c.subject.index;
        const Relation r = c.kind == K::any_in ? Relation::in : c.kind == K::any_on ? Relation::on : Relation::none;
        // Objects there at the start may have to be taken out.
        for (object_index x = 0; x < facts_.objects(); ++x) {
          const WorldObject& ox = w_.objects()[x];
          if (ox.relation_object == box && (r == Relation::none || ox.relation == r)) mark_location(x);
        }
        const bool wants_something = mode == read_mode::either || (c.kind != K::empty) != c.negated;
        if (wants_something && !(box == implied_box && r == implied)) {
          for (object_index x = 0; x < facts_.objects(); ++x)
            if (r == Relation::none ? (facts_.may_relate(x, Relation::in, box) || facts_.may_relate(x, Relation::on, box))
                                    : facts_.may_relate(x, r, box))
              mark_location(x);
        }
        break;
      }
    }
  }

  /// A condition on the object the acting hand holds: the carried objects that can make it come out as needed.
  void read_held(const Condition& c, read_mode mode, bool needs_held) {
    using K = Condition::Kind;
    const bool free_ok = !needs_held && holds_with_nothing(c);
    for (object_index x = 0; x < facts_.objects(); ++x) {
      if (!movable(w_.objects()[x])) continue;
      bool candidate = false;
      switch (c.kind) {
        case K::equals:
        case K::not_equals:
          // Holding x may be needed to make it hold (when a free hand does not), or - for an effect's `when` - to
          // keep it from holding (when a free hand would make it hold).
          candidate = (!free_ok && may_hold_on(c, x)) || (mode == read_mode::either && free_ok && may_fail_on(c, x));
          break;
        case K::held:
        case K::held_by:
          // "held held": true exactly when the hand holds something; a put, pour or release always does.
          candidate = !needs_held && (!c.negated || mode == read_mode::either);
          break;
        default: candidate = !needs_held || mode == read_mode::either || !free_ok; break;
      }
      if (!candidate) continue;
      mark_location(x);
      if (c.kind == K::equals || c.kind == K::not_equals) want_any(x, c.key);
    }
    if (c.value.is_key && c.value.object.kind == ObjectRef::Kind::named) want_any(c.value.object.index, c.value.key);
  }

  void visit_rule(std::size_t index) {
    const ActionRule& r = w_.actions()[index];
    const bool needs_held = needs_held_object(r.action);
    // Per effect: does it write a value that matters (produces), does it touch a key that matters at all, and
    // do its producing writes all go to the objects in (on) one box.
    struct effect_view {
      bool produces = false;
      bool touches = false;
      bool only_each = true;
      object_index box = no_object;
      Relation rel = Relation::none;
    };
    std::vector<effect_view> views(r.effects.size());
    bool relevant = false;
    for (std::size_t ei = 0; ei < r.effects.size(); ++ei) {
      effect_view& v = views[ei];
      for (const Assignment& a : r.effects[ei].then) {
        bool hit = false;
        facts_.for_each_target(a, [&](object_index x) {
          if (wanted(x, a.key)) v.touches = true;
          if (!produces(x, a.key, a.value.value, a.value.is_key)) return;
          hit = true;
          // The target must be where the write reaches it: held, or in / on the container.
          if (a.kind != Assignment::Kind::object || a.target.kind == ObjectRef::Kind::held) mark_location(x);
          if (a.value.is_key) {
            if (a.value.object.kind == ObjectRef::Kind::named)
              want_all(a.value.object.index, a.value.key, want(x, a.key));
            else
              for (object_index y = 0; y < facts_.objects(); ++y)
                if (movable(w_.objects()[y])) {
                  want_all(y, a.value.key, want(x, a.key));
                  mark_location(y);
                }
          }
        });
        if (!hit) continue;
        v.produces = true;
        if (a.kind == Assignment::Kind::object || a.target.kind != ObjectRef::Kind::named) {
          v.only_each = false;
          continue;
        }
        const Relation ar = a.kind == Assignment::Kind::each_in ? Relation::in : Relation::on;
        if (v.box == no_object) {
          v.box = a.target.index;
          v.rel = ar;
        } else if (v.box != a.target.index || v.rel != ar) {
          v.only_each = false;
        }
      }
      relevant = relevant || v.produces;
    }
    if (!relevant) return;
    if (!rule_[index]) {
      rule_[index] = true;
      changed_ = true;
    }
    for (const Condition& c : r.preconditions) read(c, read_mode::must_hold, needs_held, no_object, Relation::none);
    // A value a kept action copies from another key is read whatever it is (docs/planner.md: two hands' writes
    // to one key must come out the same in the plan the pruning proof builds).
    for (const Effect& e : r.effects)
      for (const Assignment& a : e.then)
        if (a.value.is_key) {
          if (a.value.object.kind == ObjectRef::Kind::named) want_any(a.value.object.index, a.value.key);
          else
            for (object_index y = 0; y < facts_.objects(); ++y)
              if (movable(w_.objects()[y])) want_any(y, a.value.key);
        }
    // Every effect of a kept action that touches what matters can happen or be kept from happening, so what
    // decides it matters either way. When its producing writes all go to the objects in (on) one box, "any in
    // (on)" that box holds whenever the effect is wanted.
    for (std::size_t ei = 0; ei < r.effects.size(); ++ei) {
      const effect_view& v = views[ei];
      if (!v.touches && !v.produces) continue;
      const bool implied = v.produces && v.only_each;
      for (const Condition& c : r.effects[ei].when)
        read(c, read_mode::either, needs_held, implied ? v.box : no_object, implied ? v.rel : Relation::none);
    }
  }

  void visit_builtins() {
    const key_id contents = w_.contains_key();
    // Holding an object moves its points with the agent and puts them in the holding hand's zone, where
    // either hand may act on them: an object with a point that is acted on may have to be held.
    for (std::uint32_t i = 0; i < scene_.interaction_points.size(); ++i) {
      const object_index o = w_.object_of_point(i);
      if (location_[o] || !movable(w_.objects()[o])) continue;
      PrimitiveSet k = keep_of(i);
      k.erase(Primitive::grasp);
      if (!k.empty()) mark_location(o);
    }
    // Pour into an object whose contents matter: the carried objects that may hold a wanted content are sources.
    for (object_index t = 0; t < facts_.objects(); ++t) {
      if (!facts_.pourable(t) || !wanted(t, contents)) continue;
      if (!pour_target_[t]) {
        pour_target_[t] = true;
        changed_ = true;
      }
      const value_set& need = want(t, contents);
      for (object_index x = 0; x < facts_.objects(); ++x) {
        if (x == t || !movable(w_.objects()[x])) continue;
        const value_set& can = facts_.values(x, contents);
        bool useful = need.any ? can.may_differ(none_value) : false;
        for (value_id v : need.values) useful = useful || (v != none_value && can.may_be(v));
        if (!useful) continue;
        // A pour that makes a wanted content pours that content, so "not empty" holds whenever it matters.
        want_all(x, contents, need);
        mark_location(x);
      }
    }
    // Pour rules kept for their own effects: any carried object with contents can be poured.
    for (std::size_t r = 0; r < w_.actions().size(); ++r) {
      if (!rule_[r] || w_.actions()[r].action != Primitive::pour) continue;
      for (object_index x = 0; x < facts_.objects(); ++x)
        if (movable(w_.objects()[x]) && facts_.values(x, contents).may_differ(none_value)) {
          want_any(x, contents);
          mark_location(x);
        }
    }
    // What the world requires of the built-in actions the planner tries (grasp of carried objects, put at
    // every site while something relevant can be carried, pour into relevant targets, every release).
    const bool park = parking();
    for (std::size_t r = 0; r < w_.actions().size(); ++r) {
      const ActionRule& rule = w_.actions()[r];
      const bool tried = (rule.action == Primitive::grasp && location_[rule.object]) ||
                         (rule.action == Primitive::put && park) ||
                         (rule.action == Primitive::pour && pour_target_[rule.object]) || rule.action == Primitive::release;
      if (!tried) continue;
      for (const Condition& c : rule.preconditions)
        read(c, read_mode::must_hold, needs_held_object(rule.action), no_object, Relation::none);
    }
    // Grasping an object out of a container, and putting one into it, read the container's access list.
    for (object_index box = 0; box < facts_.objects(); ++box) {
      const WorldObject& b = w_.objects()[box];
      if (b.access.empty()) continue;
      bool reads = park && facts_.has_site(box, Relation::in);
      for (object_index x = 0; x < facts_.objects() && !reads; ++x) {
        const WorldObject& ox = w_.objects()[x];
        reads = location_[x] && ox.relation == Relation::in && ox.relation_object == box;
      }
      for (std::size_t r = 0; r < w_.actions().size() && !reads; ++r)
        reads = rule_[r] && w_.actions()[r].action == Primitive::put && w_.actions()[r].object == box &&
                w_.actions()[r].place == Relation::in;
      if (!reads) continue;
      for (const Condition& c : b.access) {
        read(c, read_mode::must_hold, false, no_object, Relation::none); // as a grasp judges it (the hand is free)
        read(c, read_mode::must_hold, true, no_object, Relation::none);  // as a put judges it (the hand holds what it puts)
      }
    }
  }

  const WorldTruth& w_;
  const Scene& scene_;
  world_facts facts_;
  const WorldState& start_;
  std::vector<value_set> want_;
  std::vector<bool> location_;
  std::vector<bool> rule_;
  std::vector<bool> pour_target_;
  bool changed_ = false;
};

/// The condition as text for a reason, e.g. "lunch_box.temperature == hot".
[[nodiscard]] inline std::string quoted_condition(const Condition& c) { return "\"" + c.text + "\""; }

} // namespace detail::relevance

/// The (point, action) pairs that can matter for `task` in the world `truth` over `scene`, starting from
/// `start`. docs/planner.md gives the rules and the proof that no optimal plan needs a pruned pair.
[[nodiscard]] inline Relevance compute_relevance(const WorldTruth& truth, const Scene& scene, const WorldTask& task,
                                                 const WorldState& start) {
  detail::relevance::closure c(truth, scene, start);
  c.seed(task);
  c.run();
  return c.result();
}

/// The same, from the scene's initial state.
[[nodiscard]] inline Relevance compute_relevance(const WorldTruth& truth, const Scene& scene, const WorldTask& task) {
  return compute_relevance(truth, scene, task, initial_world_state(scene));
}

/// No pruning: every afforded action on every point (the relevance the planner uses with pruning off).
[[nodiscard]] inline Relevance keep_every_action(const WorldTruth& truth, const Scene& scene) {
  Relevance out;
  out.pruned = false;
  out.parking = true;
  out.actions.reserve(scene.interaction_points.size());
  for (const auto& p : scene.interaction_points) {
    PrimitiveSet s = p.descriptor.affordances;
    s.erase(Primitive::idle);
    s.erase(Primitive::release);
    out.actions.push_back(s);
  }
  out.objects.assign(truth.objects().size(), true);
  out.locations.assign(truth.objects().size(), true);
  return out;
}

/// The first goal condition of `task` that is false in `start` and that no action of the world can ever make
/// hold (no effect writes the value it needs, the object is fixed, nothing can be put there, ...), or nothing.
/// Conservative: it names a condition only when that is certain; conditions that are possible one by one but
/// not together are left to the search.
[[nodiscard]] inline std::optional<UnachievableGoal> find_unachievable_goal(const WorldTruth& w, const Scene& scene,
                                                                            const WorldTask& task,
                                                                            const WorldState& start) {
  using detail::relevance::movable;
  using K = Condition::Kind;
  const detail::relevance::world_facts facts(w, scene);
  const EvalContext ctx = EvalContext::of(w, start);
  for (std::size_t i = 0; i < task.goal.size(); ++i) {
    const Condition& c = task.goal[i];
    if (holds(c, w, start, ctx)) continue;
    const std::string q = detail::relevance::quoted_condition(c);
    if (c.subject.kind != ObjectRef::Kind::named) continue;
    const object_index o = c.subject.index;
    const WorldObject& obj = w.objects()[o];
    switch (c.kind) {
      case K::equals:
      case K::not_equals: {
        if (c.value.is_key) break;
        const bool eq = (c.kind == K::equals) != c.negated;
        const auto& s = facts.values(o, c.key);
        const bool possible = eq ? s.may_be(c.value.value) : s.may_differ(c.value.value);
        if (!possible)
          return UnachievableGoal{i, "the goal condition " + q + " cannot be made to hold: no action in the world "
                                     "sets " + obj.name + "." + w.key_name(c.key) +
                                     (eq ? " to " + w.value_name(c.value.value) : " to anything else")};
        break;
      }
      case K::in:
      case K::on: {
        if (c.negated) {
          if (!movable(obj))
            return UnachievableGoal{i, "the goal condition " + q + " cannot be made to hold: " + obj.name +
                                       " is fixed and cannot be moved"};
          break;
        }
        if (c.target.kind != ObjectRef::Kind::named) break;
        const Relation r = c.kind == K::in ? Relation::in : Relation::on;
        if (!movable(obj))
          return UnachievableGoal{i, "the goal condition " + q + " cannot be made to hold: " + obj.name +
                                     " is fixed and cannot be moved"};
        if (!facts.may_relate(o, r, c.target.index))
          return UnachievableGoal{i, "the goal condition " + q + " cannot be made to hold: nothing can be put " +
                                     std::string(r == Relation::in ? "in " : "on ") +
                                     w.object_name(c.target.index) + " (no point of it affords put " +
                                     std::string(r == Relation::in ? "in" : "on") + " it)"};
        break;
      }
      case K::held:
      case K::held_by:
        if (!c.negated && !movable(obj))
          return UnachievableGoal{i, "the goal condition " + q + " cannot be made to hold: " + obj.name +
                                     " is fixed and cannot be grasped"};
        break;
      case K::any_in:
      case K::any_on:
      case K::empty: {
        const bool wants_something = (c.kind != K::empty) != c.negated;
        if (wants_something) {
          const Relation r = c.kind == K::any_in ? Relation::in : c.kind == K::any_on ? Relation::on : Relation::none;
          bool possible = false;
          for (object_index x = 0; x < w.objects().size() && !possible; ++x)
            possible = r == Relation::none ? (facts.may_relate(x, Relation::in, o) || facts.may_relate(x, Relation::on, o))
                                           : facts.may_relate(x, r, o);
          if (!possible)
            return UnachievableGoal{i, "the goal condition " + q + " cannot be made to hold: nothing can be put " +
                                       std::string(r == Relation::on ? "on " : "in ") + obj.name};
        } else {
          for (object_index x = 0; x < w.objects().size(); ++x) {
            const auto [rel, other] = start.relation(w, x);
            const bool there = other == o && (c.kind == K::empty || rel == (c.kind == K::any_in ? Relation::in : Relation::on));
            if (there && !movable(w.objects()[x]))
              return UnachievableGoal{i, "the goal condition " + q + " cannot be made to hold: " + w.object_name(x) +
                                         " is fixed and cannot be taken out of " + obj.name};
          }
        }
        break;
      }
    }
  }
  return std::nullopt;
}

} // namespace bimanual
