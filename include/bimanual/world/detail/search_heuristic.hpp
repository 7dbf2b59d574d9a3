#pragma once
/// @file
/// The exact planner's admissible heuristic: a relaxed h_max bound on the tuples still needed. Facts are
/// values (o.k == v), held objects and placements (o in / on c); achievers are the kept actions with only
/// preconditions every real execution needs (judged before the tuple), and no action undoes anything. A
/// fact's cost is 0 when it holds, else 1 + the largest cost among the preconditions of its cheapest achiever:
/// a chain of actions each needing the previous one's effect takes one tuple per link, because a tuple's
/// preconditions are judged before it. The bound is the largest cost over the goal's conditions; an
/// unreachable fact proves a dead end. docs/planner.md proves it admissible and consistent.

#include <bimanual/core/hand.hpp>
#include <bimanual/core/primitive.hpp>
#include <bimanual/core/scene.hpp>
#include <bimanual/world/conditions.hpp>
#include <bimanual/world/relevance.hpp>
#include <bimanual/world/state.hpp>
#include <bimanual/world/truth.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <unordered_map>
#include <utility>
#include <vector>

namespace bimanual::detail::search {

/// "No plan from here": the bound of a dead end.
inline constexpr std::uint32_t unreachable_bound = std::numeric_limits<std::uint32_t>::max();

/// The relaxed h_max bound over one task, compiled once for a world and its relevance.
class relaxed_bound {
 public:
  relaxed_bound(const WorldTruth& w, const Scene& scene, const Relevance& rel, const WorldTask& task,
                const WorldState& start)
      : w_(w), no_(w.objects().size()) {
    build_objects(scene, rel, start);
    index_facts(task);
    build_achievers(scene, rel);
    for (const Condition& c : task.goal) goal_.push_back(compile(c, no_object));
  }

  /// A lower bound on the tuples any plan needs from `s` to the goal (unreachable_bound for a dead end).
  [[nodiscard]] std::uint32_t operator()(const WorldState& s) {
    const EvalContext ctx = EvalContext::of(w_, s);
    cost_.assign(facts_.size(), inf);
    any_.assign(any_slots_.size(), inf);
    for (std::size_t f = 0; f < facts_.size(); ++f)
      if (holds_now(facts_[f], s, ctx)) cost_[f] = 0;
    for (bool changed = true; changed;) {
      changed = false;
      for (const achiever& a : achievers_) {
        std::uint32_t pre = 0;
        for (const expr& e : a.pres) {
          pre = std::max(pre, cost(e, s));
          if (pre == inf) break;
        }
        if (pre == inf) continue;
        const std::uint32_t c = pre + 1;
        for (std::uint32_t f : a.facts)
          if (c < cost_[f]) {
            cost_[f] = c;
            changed = true;
          }
        for (std::uint32_t slot : a.any_slots)
          if (c < any_[slot]) {
            any_[slot] = c;
            changed = true;
          }
      }
    }
    std::uint32_t h = 0;
    for (const expr& e : goal_) h = std::max(h, cost(e, s));
    return h;
  }

 private:
  static constexpr std::uint32_t inf = unreachable_bound;
  static constexpr std::uint32_t none = std::numeric_limits<std::uint32_t>::max();

  /// A fact: a value, a held object or a placement.
  struct fact {
    enum class kind : std::uint8_t { value, held, placed } what = kind::value;
    object_index object = 0;          ///< whose
    key_id key = 0;                   ///< value: the key
    value_id value = none_value;      ///< value: the value
    Relation relation = Relation::in; ///< placed: in / on
    object_index other = no_object;   ///< placed: the container
  };

  /// A precondition's cost expression.
  struct expr {
    enum class kind : std::uint8_t {
      zero,      ///< always satisfied (or ignored: a lower bound may drop preconditions)
      fact,      ///< the cost of one fact (values also read their "any value" slot)
      min_facts, ///< the cheapest of several facts ("any in c"), 0 when `cond` holds now
      generic,   ///< 0 when `cond` holds now (with `held` = `bound`), else 1
      access,    ///< grasping `object`: the access list of the container it is in now
    } what = kind::zero;
    std::uint32_t fact = 0;              ///< fact
    std::uint32_t slot = none;           ///< fact (values): the "any value" slot, or none
    std::vector<std::uint32_t> facts;    ///< min_facts
    const Condition* cond = nullptr;     ///< generic, min_facts
    object_index bound = no_object;      ///< what `held` names for `cond`
    object_index object = no_object;     ///< access
  };

  /// An action (or one effect of it, for one binding of `held`): its preconditions and the facts it makes true.
  struct achiever {
    std::vector<expr> pres;
    std::vector<std::uint32_t> facts;
    std::vector<std::uint32_t> any_slots;
  };

  // -- objects ------------------------------------------------------------------------------------------

  /// The objects a hand may hold: those with a kept grasp, and those a hand holds at the start.
  void build_objects(const Scene& scene, const Relevance& rel, const WorldState& start) {
    carried_.assign(no_, false);
    for (std::uint32_t i = 0; i < scene.interaction_points.size(); ++i)
      if (rel.keeps(i, Primitive::grasp)) carried_[w_.object_of_point(i)] = true;
    for (Hand h : {Hand::right, Hand::left})
      if (const object_index x = held_object(w_, start, h); x != no_object) carried_[x] = true;
    for (object_index o = 0; o < no_; ++o)
      if (carried_[o]) carried_list_.push_back(o);
  }

  [[nodiscard]] bool may_be_placed(object_index x, Relation r, object_index c) const {
    const WorldObject& ox = w_.objects()[x];
    return x != c && (carried_[x] || (ox.relation == r && ox.relation_object == c));
  }

  // -- facts ---------------------------------------------------------------------------------------------

  /// The exact identity of a fact, for the index.
  struct fact_key {
    std::uint64_t a = 0, b = 0;
    std::uint32_t c = 0;
    friend bool operator==(const fact_key&, const fact_key&) = default;
  };
  struct fact_key_hash {
    std::size_t operator()(const fact_key& k) const noexcept {
      std::uint64_t h = k.a * 0x9e3779b97f4a7c15ull;
      h ^= k.b + 0x632be59bd9b4e019ull + (h << 6) + (h >> 2);
      h ^= k.c + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
      return static_cast<std::size_t>(h);
    }
  };
  [[nodiscard]] static fact_key key_of(const fact& f) noexcept {
    return {(static_cast<std::uint64_t>(f.key) << 32) | f.object, (static_cast<std::uint64_t>(f.value) << 32) | f.other,
            static_cast<std::uint32_t>(f.what) | (static_cast<std::uint32_t>(f.relation) << 8)};
  }

  std::uint32_t add_fact(const fact& f) {
    const auto [it, fresh] = fact_index_.try_emplace(key_of(f), static_cast<std::uint32_t>(facts_.size()));
    if (fresh) facts_.push_back(f);
    return it->second;
  }
  [[nodiscard]] std::uint32_t find_fact(const fact& f) const {
    const auto it = fact_index_.find(key_of(f));
    return it == fact_index_.end() ? none : it->second;
  }
  [[nodiscard]] static fact value_fact(object_index o, key_id k, value_id v) {
    fact f;
    f.what = fact::kind::value;
    f.object = o;
    f.key = k;
    f.value = v;
    return f;
  }
  [[nodiscard]] static fact held_fact(object_index o) {
    fact f;
    f.what = fact::kind::held;
    f.object = o;
    return f;
  }
  [[nodiscard]] static fact placed_fact(object_index o, Relation r, object_index c) {
    fact f;
    f.what = fact::kind::placed;
    f.object = o;
    f.relation = r;
    f.other = c;
    return f;
  }
  std::uint32_t any_slot(object_index o, key_id k) {
    const std::uint64_t key = (static_cast<std::uint64_t>(o) << 32) | k;
    const auto [it, fresh] = slot_of_.try_emplace(key, static_cast<std::uint32_t>(any_slots_.size()));
    if (fresh) any_slots_.push_back(key);
    return it->second;
  }
  [[nodiscard]] std::uint32_t find_slot(object_index o, key_id k) const {
    const auto it = slot_of_.find((static_cast<std::uint64_t>(o) << 32) | k);
    return it == slot_of_.end() ? none : it->second;
  }

  /// Indexes the facts conditions can ask for: values named by positive comparisons, held carried objects,
  /// placements in / on the containers conditions and effects name.
  void index_facts(const WorldTask& task) {
    for (object_index o : carried_list_) add_fact(held_fact(o));
    const auto visit = [&](const Condition& c) { index_condition(c); };
    for (const Condition& c : task.goal) visit(c);
    for (const ActionRule& r : w_.actions()) {
      for (const Condition& c : r.preconditions) visit(c);
      for (const Effect& e : r.effects) {
        for (const Condition& c : e.when) visit(c);
        for (const Assignment& a : e.then)
          if (a.kind != Assignment::Kind::object && a.target.kind == ObjectRef::Kind::named)
            index_box(a.target.index, a.kind == Assignment::Kind::each_in ? Relation::in : Relation::on);
      }
    }
    for (const WorldObject& o : w_.objects())
      for (const Condition& c : o.access) visit(c);
    // Pour copies contents: whatever contents a target is asked for, any carried source may be asked for.
    std::vector<value_id> contents;
    for (const fact& f : facts_)
      if (f.what == fact::kind::value && f.key == w_.contains_key() &&
          std::find(contents.begin(), contents.end(), f.value) == contents.end())
        contents.push_back(f.value);
    for (object_index x : carried_list_)
      for (value_id v : contents) add_fact(value_fact(x, w_.contains_key(), v));
  }

  void index_box(object_index c, Relation r) {
    for (object_index x = 0; x < no_; ++x)
      if (may_be_placed(x, r, c)) add_fact(placed_fact(x, r, c));
  }

  void index_condition(const Condition& c) {
    using K = Condition::Kind;
    const bool named = c.subject.kind == ObjectRef::Kind::named;
    switch (c.kind) {
      case K::equals:
      case K::not_equals: {
        const bool eq = (c.kind == K::equals) != c.negated;
        if (!eq || c.value.is_key) break;
        if (named) add_fact(value_fact(c.subject.index, c.key, c.value.value));
        else
          for (object_index x : carried_list_) add_fact(value_fact(x, c.key, c.value.value));
        break;
      }
      case K::in:
      case K::on:
        if (!c.negated && c.target.kind == ObjectRef::Kind::named) index_box(c.target.index, c.kind == K::in ? Relation::in : Relation::on);
        break;
      case K::any_in:
      case K::any_on:
        if (!c.negated && named) index_box(c.subject.index, c.kind == K::any_in ? Relation::in : Relation::on);
        break;
      default: break;
    }
  }

  // -- conditions -----------------------------------------------------------------------------------------

  /// The cost expression of condition `c` with `held` naming `bound`.
  [[nodiscard]] expr compile(const Condition& c, object_index bound) const {
    using K = Condition::Kind;
    expr e;
    e.what = expr::kind::generic;
    e.cond = &c;
    e.bound = bound;
    const object_index subject = c.subject.kind == ObjectRef::Kind::held ? bound : c.subject.index;
    if (subject == no_object || c.negated) return e;
    switch (c.kind) {
      case K::equals: {
        if (c.value.is_key) return e;
        const std::uint32_t f = find_fact(value_fact(subject, c.key, c.value.value));
        if (f == none) return e;
        e.what = expr::kind::fact;
        e.fact = f;
        e.slot = find_slot(subject, c.key);
        return e;
      }
      case K::in:
      case K::on: {
        const object_index t = c.target.kind == ObjectRef::Kind::held ? bound : c.target.index;
        if (t == no_object) return e;
        const std::uint32_t f = find_fact(placed_fact(subject, c.kind == K::in ? Relation::in : Relation::on, t));
        if (f == none) return e;
        e.what = expr::kind::fact;
        e.fact = f;
        return e;
      }
      case K::held:
      case K::held_by: {
        if (c.subject.kind == ObjectRef::Kind::held) return e; // "held held": the binding decides it
        const std::uint32_t f = find_fact(held_fact(subject));
        if (f == none) return e;
        e.what = expr::kind::fact;
        e.fact = f;
        return e;
      }
      case K::any_in:
      case K::any_on: {
        const Relation r = c.kind == K::any_in ? Relation::in : Relation::on;
        e.what = expr::kind::min_facts;
        for (object_index x = 0; x < no_; ++x) {
          const std::uint32_t f = find_fact(placed_fact(x, r, subject));
          if (f != none) e.facts.push_back(f);
        }
        return e;
      }
      default: return e;
    }
  }

  // -- achievers ------------------------------------------------------------------------------------------

  [[nodiscard]] static bool mentions_held(const Condition& c) noexcept {
    return c.subject.kind == ObjectRef::Kind::held || c.target.kind == ObjectRef::Kind::held ||
           (c.value.is_key && c.value.object.kind == ObjectRef::Kind::held);
  }
  [[nodiscard]] static bool mentions_held(const ActionRule& r) noexcept {
    for (const Condition& c : r.preconditions)
      if (mentions_held(c)) return true;
    for (const Effect& e : r.effects) {
      for (const Condition& c : e.when)
        if (mentions_held(c)) return true;
      for (const Assignment& a : e.then)
        if (a.target.kind == ObjectRef::Kind::held || (a.value.is_key && a.value.object.kind == ObjectRef::Kind::held))
          return true;
    }
    return false;
  }

  void add_pres(std::vector<expr>& pres, const std::vector<Condition>& conds, object_index bound) const {
    for (const Condition& c : conds) pres.push_back(compile(c, bound));
  }

  [[nodiscard]] expr fact_expr(std::uint32_t f) const {
    expr e;
    e.what = expr::kind::fact;
    e.fact = f;
    return e;
  }

  void build_achievers(const Scene& scene, const Relevance& rel) {
    const key_id contents = w_.contains_key();
    // grasp: held
    for (object_index o : carried_list_) {
      achiever a;
      expr acc;
      acc.what = expr::kind::access;
      acc.object = o;
      a.pres.push_back(acc);
      a.facts.push_back(find_fact(held_fact(o)));
      achievers_.push_back(std::move(a));
    }
    for (std::uint32_t i = 0; i < scene.interaction_points.size(); ++i) {
      const object_index self = w_.object_of_point(i);
      // put: placed
      if (rel.keeps(i, Primitive::put)) {
        const Relation r = w_.put_relation(i);
        const ActionRule* rule = w_.rule(i, Primitive::put);
        for (object_index x : carried_list_) {
          if (x == self) continue;
          const std::uint32_t f = find_fact(placed_fact(x, r, self));
          if (f == none) continue;
          achiever a;
          a.pres.push_back(fact_expr(find_fact(held_fact(x))));
          if (r == Relation::in) add_pres(a.pres, w_.objects()[self].access, x);
          if (rule) add_pres(a.pres, rule->preconditions, x);
          a.facts.push_back(f);
          achievers_.push_back(std::move(a));
        }
      }
      // pour: the target's contents
      if (rel.keeps(i, Primitive::pour)) {
        const ActionRule* rule = w_.rule(i, Primitive::pour);
        for (const fact& tf : facts_) {
          if (tf.what != fact::kind::value || tf.object != self || tf.key != contents || tf.value == none_value) continue;
          const std::uint32_t target = find_fact(tf);
          for (object_index x : carried_list_) {
            if (x == self) continue;
            const std::uint32_t src = find_fact(value_fact(x, contents, tf.value));
            if (src == none) continue;
            achiever a;
            a.pres.push_back(fact_expr(find_fact(held_fact(x))));
            expr se = fact_expr(src);
            se.slot = find_slot(x, contents);
            a.pres.push_back(se);
            if (rule) add_pres(a.pres, rule->preconditions, x);
            a.facts.push_back(target);
            achievers_.push_back(std::move(a));
          }
        }
      }
      // the action table
      for (Primitive p : all_primitives) {
        const ActionRule* rule = w_.rule(i, p);
        if (!rule) continue;
        if (p != Primitive::release && !rel.keeps(i, p)) continue;
        const bool needs = needs_held_object(p);
        std::vector<object_index> bindings;
        if (mentions_held(*rule) || needs) {
          bindings = carried_list_;
          if (!needs) bindings.push_back(no_object);
        } else {
          bindings.push_back(no_object);
        }
        for (object_index b : bindings) {
          if (b == self && needs) continue;
          for (const Effect& e : rule->effects) {
            // Writes to fixed targets: one achiever; writes into a box: one per object that may be there.
            achiever base;
            if (b != no_object) base.pres.push_back(fact_expr(find_fact(held_fact(b))));
            add_pres(base.pres, rule->preconditions, b);
            add_pres(base.pres, e.when, b);
            achiever direct = base;
            for (const Assignment& as : e.then) {
              if (as.kind == Assignment::Kind::object) {
                const object_index t = as.target.kind == ObjectRef::Kind::held ? b : as.target.index;
                if (t == no_object) continue;
                if (as.value.is_key) direct.any_slots.push_back(any_slot(t, as.key));
                else if (const std::uint32_t f = find_fact(value_fact(t, as.key, as.value.value)); f != none)
                  direct.facts.push_back(f);
                continue;
              }
              if (as.target.kind != ObjectRef::Kind::named) continue;
              const Relation r = as.kind == Assignment::Kind::each_in ? Relation::in : Relation::on;
              for (object_index x = 0; x < no_; ++x) {
                const std::uint32_t there = find_fact(placed_fact(x, r, as.target.index));
                if (there == none) continue;
                achiever a = base;
                a.pres.push_back(fact_expr(there));
                if (as.value.is_key) a.any_slots.push_back(any_slot(x, as.key));
                else if (const std::uint32_t f = find_fact(value_fact(x, as.key, as.value.value)); f != none)
                  a.facts.push_back(f);
                if (!a.facts.empty() || !a.any_slots.empty()) achievers_.push_back(std::move(a));
              }
            }
            if (!direct.facts.empty() || !direct.any_slots.empty()) achievers_.push_back(std::move(direct));
          }
        }
      }
    }
    // Slots may have been added after the expressions that read them were compiled: refresh the fact reads.
    for (achiever& a : achievers_)
      for (expr& e : a.pres)
        if (e.what == expr::kind::fact && facts_[e.fact].what == fact::kind::value)
          e.slot = find_slot(facts_[e.fact].object, facts_[e.fact].key);
    for (object_index o = 0; o < no_; ++o)
      for (const Condition& c : w_.objects()[o].access) access_.emplace_back(o, compile(c, no_object));
  }

  // -- evaluation -----------------------------------------------------------------------------------------

  [[nodiscard]] bool holds_now(const fact& f, const WorldState& s, const EvalContext& ctx) const {
    switch (f.what) {
      case fact::kind::value: return s.value(w_, f.object, f.key) == f.value;
      case fact::kind::held: return f.object == ctx.right || f.object == ctx.left;
      case fact::kind::placed: {
        const auto [r, other] = s.relation(w_, f.object);
        return r == f.relation && other == f.other;
      }
    }
    return false;
  }

  [[nodiscard]] std::uint32_t fact_cost(std::uint32_t f, std::uint32_t slot) const {
    std::uint32_t c = cost_[f];
    if (slot != none) c = std::min(c, any_[slot]);
    return c;
  }

  [[nodiscard]] std::uint32_t cost(const expr& e, const WorldState& s) const {
    switch (e.what) {
      case expr::kind::zero: return 0;
      case expr::kind::fact: return fact_cost(e.fact, e.slot);
      case expr::kind::min_facts: {
        EvalContext ctx = EvalContext::of(w_, s);
        ctx.held = e.bound;
        if (holds(*e.cond, w_, s, ctx)) return 0;
        std::uint32_t best = inf;
        for (std::uint32_t f : e.facts) best = std::min(best, cost_[f]);
        return best;
      }
      case expr::kind::generic: {
        EvalContext ctx = EvalContext::of(w_, s);
        ctx.held = e.bound;
        return holds(*e.cond, w_, s, ctx) ? 0 : 1;
      }
      case expr::kind::access: {
        const auto [r, box] = s.relation(w_, e.object);
        if (r != Relation::in || box == no_object) return 0;
        std::uint32_t worst = 0;
        for (const auto& [o, x] : access_)
          if (o == box) worst = std::max(worst, cost(x, s));
        return worst;
      }
    }
    return 0;
  }

  const WorldTruth& w_;
  std::size_t no_ = 0;
  std::vector<bool> carried_;
  std::vector<object_index> carried_list_;
  std::vector<fact> facts_;
  std::unordered_map<fact_key, std::uint32_t, fact_key_hash> fact_index_;
  std::unordered_map<std::uint64_t, std::uint32_t> slot_of_;
  std::vector<std::uint64_t> any_slots_;
  std::vector<achiever> achievers_;
  std::vector<std::pair<object_index, expr>> access_;
  std::vector<expr> goal_;
  std::vector<std::uint32_t> cost_;
  std::vector<std::uint32_t> any_;
};

} // namespace bimanual::detail::search
