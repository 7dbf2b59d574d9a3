#pragma once
/// @file
/// The exact offline planner: the plan with the fewest tuples (the paper's Op.) for a task of a scene with
/// world truth, found by A* (uniform cost guided by an admissible bound) over world states through the
/// simulator's own step function, so every plan it returns passes the simulator. Walking between object points costs no tuple; the walked
/// length breaks ties, then the number of hand actions. Optimality is proven within a node budget; past it the
/// result says so and never calls a plan optimal. docs/planner.md describes the search and its proof.

#include <bimanual/core/geometry.hpp>
#include <bimanual/core/hand.hpp>
#include <bimanual/core/plan.hpp>
#include <bimanual/core/primitive.hpp>
#include <bimanual/core/scene.hpp>
#include <bimanual/core/tuple.hpp>
#include <bimanual/navigation/concepts.hpp>
#include <bimanual/navigation/reachability.hpp>
#include <bimanual/navigation/straight_line.hpp>
#include <bimanual/skills/skill.hpp>
#include <bimanual/world/detail/search_core.hpp>
#include <bimanual/world/detail/search_skills.hpp>
#include <bimanual/world/detail/search_text.hpp>
#include <bimanual/world/relevance.hpp>
#include <bimanual/world/simulator.hpp>
#include <bimanual/world/state.hpp>
#include <bimanual/world/truth.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace bimanual {

/// Per-call options of the exact planner.
struct SearchOptions {
  std::size_t node_budget = 200000; ///< most nodes expanded before the search gives up proving optimality
  bool prune_irrelevant = true;     ///< try only the (point, action) pairs that can matter for the goal (world/relevance)
  bool keep_unproven = true;        ///< past the budget, return the best plan found so far (marked not proven)
  bool use_heuristic = true;        ///< order by g + h with the admissible relaxed bound (A*); off: uniform cost
};

/// How a search ended.
enum class SearchStatus : std::uint8_t {
  optimal,  ///< a plan, proven to have the fewest tuples (then the shortest walk, then the fewest hand actions)
  unproven, ///< the node budget ran out: the plan (if any) is the best found, not proven optimal
  no_plan,  ///< proven: no plan reaches the goal (the reason says why)
};

/// The status as a word ("optimal", "unproven", "no_plan").
[[nodiscard]] constexpr std::string_view to_string(SearchStatus s) noexcept {
  switch (s) {
    case SearchStatus::optimal: return "optimal";
    case SearchStatus::unproven: return "unproven";
    case SearchStatus::no_plan: return "no_plan";
  }
  return "no_plan";
}

/// What the exact planner found.
struct SearchResult {
  SearchStatus status = SearchStatus::no_plan; ///< how the search ended
  std::optional<Plan> plan;                    ///< the plan (optimal, or the best found when unproven)
  std::vector<SubgoalSketch> sketches;         ///< one per subgoal of `plan`: what it does, for naming its skill
  double path_length = 0.0;                    ///< metres walked by `plan` (start pose to each subgoal's stance)
  std::size_t lower_bound = 0;                 ///< proven: no plan has fewer tuples
  std::size_t nodes_expanded = 0;              ///< nodes taken off the open list and expanded
  std::size_t nodes_generated = 0;             ///< successors created (duplicates included)
  std::size_t nodes_stored = 0;                ///< distinct nodes kept
  std::size_t dead_ends = 0;                   ///< successors cut because the relaxed bound proves no plan from them
  std::string message;                         ///< one sentence: what was found, or why there is no plan
  Relevance relevance;                         ///< what the search tried (kept points and actions)
  std::vector<StanceProblem> unreachable;      ///< object points the agent cannot walk to (never visited)

  /// True when `plan` is proven optimal.
  [[nodiscard]] bool proven_optimal() const noexcept { return status == SearchStatus::optimal; }
  /// Op. of the plan (0 without one).
  [[nodiscard]] std::size_t operations() const noexcept { return plan ? plan->operations() : 0; }
};

namespace detail::search {

/// "9.87".
[[nodiscard]] inline std::string metres(double m) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", m);
  return buf;
}

/// Adds the objects a hand action concerns to `out`: the point's object, and the held object for a put, pour
/// or release. Both hands putting, pouring or releasing one object they hold together concern only that object.
inline void concerned(const WorldTruth& w, const WorldState& before, const BimanualTuple& t, Hand h,
                      std::vector<object_index>& out) {
  const HandAction& a = t.of(h);
  if (!is_active(a)) return;
  const auto add = [&](object_index o) {
    if (o != no_object && std::find(out.begin(), out.end(), o) == out.end()) out.push_back(o);
  };
  const object_index held = held_object(w, before, h);
  if (needs_held_object(a.action)) add(held);
  if (search_text::joint(w, before, t)) return;
  if (a.action != Primitive::release && a.point) add(w.object_of_point_id(*a.point));
}

/// The default skill text when no skill library chooses one: who acts and the verbs, e.g.
/// "two hands, two objects: pull, put, push and press".
[[nodiscard]] inline std::string default_skill(const SubgoalSketch& s, const std::vector<std::string>& verbs) {
  std::string who;
  switch (s.coordination) {
    case Coordination::unimanual: who = "one hand"; break;
    case Coordination::bimanual_same_object: who = "two hands, one object"; break;
    case Coordination::bimanual_separate_objects: who = "two hands, two objects"; break;
  }
  return who + ": " + search_text::join_phrases(verbs);
}

/// One subgoal under construction.
struct subgoal_build {
  Subgoal subgoal;                    ///< the subgoal as it will be in the plan
  std::vector<std::string> phrases;   ///< goal phrases with effects
  std::vector<std::string> plain;     ///< the actions in skill words (the skill description)
  std::vector<std::string> verbs;     ///< distinct verbs in order
  bool acted[2] = {false, false};     ///< which hands act in it
  std::vector<object_index> objects;  ///< the objects its actions concern
  HandPreconditions hands;            ///< free / holding at its start
  object_index held_at_start[2] = {no_object, no_object}; ///< what each hand (right, left) holds at its start
};

/// Turns the chain of nodes from the root to `goal` into a plan with reasons, goals and sketches.
inline void assemble(const SymbolicSimulator& sim, const WorldTask& task, const engine& e, std::uint32_t goal,
                     const std::vector<std::vector<double>>& walk_m, SearchResult& out) {
  namespace tx = search_text;
  const Scene& scene = sim.scene();
  const WorldTruth& w = sim.truth();
  std::vector<std::uint32_t> chain;
  for (std::uint32_t i = goal; i != no_node; i = e.nodes()[i].parent) chain.push_back(i);
  std::reverse(chain.begin(), chain.end());

  Plan plan;
  plan.scene = scene.name;
  plan.task = task.instruction;
  std::vector<subgoal_build> builds;
  double walked = 0.0;
  std::int32_t here = -1;
  for (std::size_t k = 1; k < chain.size(); ++k) {
    const node& n = e.nodes()[chain[k]];
    const node& p = e.nodes()[n.parent];
    if (n.walked) {
      const std::size_t from = here < 0 ? walk_m.size() - 1 : static_cast<std::size_t>(here);
      walked += walk_m[from][static_cast<std::size_t>(n.at)];
      here = n.at;
      subgoal_build b;
      b.subgoal.object_point = scene.object_points[static_cast<std::size_t>(n.at)].id;
      for (Hand h : {Hand::right, Hand::left}) {
        const object_index x = held_object(w, n.state, h);
        b.held_at_start[h == Hand::right ? 0 : 1] = x;
        (h == Hand::right ? b.hands.right : b.hands.left) = x == no_object ? HandRequirement::free : HandRequirement::holding;
      }
      builds.push_back(std::move(b));
      continue;
    }
    subgoal_build& b = builds.back();
    BimanualTuple t = n.tuple.expand();
    for (Hand h : {Hand::right, Hand::left}) t.of(h).reason = tx::reason(scene, w, p.state, t, h);
    for (Hand h : {Hand::right, Hand::left}) {
      if (!is_active(t.of(h))) continue;
      b.acted[h == Hand::right ? 0 : 1] = true;
      concerned(w, p.state, t, h, b.objects);
      const std::string verb(to_string(t.of(h).action));
      if (std::find(b.verbs.begin(), b.verbs.end(), verb) == b.verbs.end()) b.verbs.push_back(verb);
      if (auto ph = tx::action_phrase(scene, w, p.state, n.state, t, h, true)) b.phrases.push_back(*ph);
      if (auto ph = tx::skill_phrase(scene, w, p.state, t, h))
        if (std::find(b.plain.begin(), b.plain.end(), *ph) == b.plain.end()) b.plain.push_back(*ph);
    }
    b.subgoal.tuples.push_back(std::move(t));
  }

  for (subgoal_build& b : builds) {
    SubgoalSketch sk;
    sk.hands = b.hands;
    sk.coordination = (b.acted[0] && b.acted[1]) ? (b.objects.size() > 1 ? Coordination::bimanual_separate_objects
                                                           : Coordination::bimanual_same_object)
                                                 : Coordination::unimanual;
    std::string description = tx::join_phrases(b.plain);
    for (int h = 0; h < 2; ++h)
      if (b.held_at_start[h] != no_object && !b.acted[h]) {
        description += " while holding an item";
        break;
      }
    sk.description = description;
    b.subgoal.goal = tx::join_phrases(b.phrases);
    b.subgoal.skill = default_skill(sk, b.verbs);
    plan.subgoals.push_back(std::move(b.subgoal));
    out.sketches.push_back(std::move(sk));
  }
  out.path_length = walked;
  out.plan = std::move(plan);
}

/// True when some point of object `o` (at its scene position) is within reach of a stance the agent can walk to.
[[nodiscard]] inline bool object_in_reach(const Scene& scene, const WorldTruth& w, object_index o,
                                          const std::vector<Pose>& stances, const std::vector<bool>& reachable) {
  for (std::uint32_t i : w.objects()[o].points)
    for (std::size_t s = 0; s < stances.size(); ++s)
      if (reachable[s] && ground_distance(stances[s].position, scene.interaction_points[i].position) <= scene.body.sample_radius)
        return true;
  return false;
}

/// The goal's objects that must be touched (moved, held, put onto) and that no reachable stance can reach.
[[nodiscard]] inline std::vector<object_index> goal_objects_out_of_reach(const Scene& scene, const WorldTruth& w,
                                                                         const WorldTask& task, const WorldState& start,
                                                                         const std::vector<Pose>& stances,
                                                                         const std::vector<bool>& reachable) {
  using K = Condition::Kind;
  std::vector<object_index> out;
  const auto consider = [&](object_index o) {
    if (o == no_object || std::find(out.begin(), out.end(), o) != out.end()) return;
    if (start.hands().holds_any(w.object_name(o))) return;
    if (w.objects()[o].points.empty()) return;
    if (!object_in_reach(scene, w, o, stances, reachable)) out.push_back(o);
  };
  for (const Condition& c : task.goal) {
    if (c.subject.kind != ObjectRef::Kind::named) continue;
    switch (c.kind) {
      case K::in:
      case K::on:
        consider(c.subject.index);
        if (c.target.kind == ObjectRef::Kind::named) consider(c.target.index);
        break;
      case K::held:
      case K::held_by: consider(c.subject.index); break;
      case K::equals:
      case K::not_equals: {
        // Only when every rule that can set the key acts on the object's own points.
        bool own = true;
        for (const ActionRule& r : w.actions())
          for (const Effect& ef : r.effects)
            for (const Assignment& a : ef.then)
              if (a.key == c.key && r.object != c.subject.index) own = false;
        if (own) consider(c.subject.index);
        break;
      }
      default: break;
    }
  }
  return out;
}

} // namespace detail::search

/// Finds the plan with the fewest tuples for `task` on the simulator's scene, walking with `nav`. The search
/// uses `sim.step` for every transition, so the plan passes `sim.run`. Subgoals get a deterministic skill
/// text; `choose_skills` replaces it with the closest canonical skill of a library.
template <class Nav>
[[nodiscard]] SearchResult search_plan(SymbolicSimulator& sim, const WorldTask& task, const Nav& nav,
                                       const SearchOptions& options = {}) {
  static_assert(detail::check_navigator<Nav>(), "bimanual::search_plan needs a Navigator");
  namespace ds = detail::search;
  const Scene& scene = sim.scene();
  const WorldTruth& w = sim.truth();
  SearchResult out;
  const WorldState start = sim.initial_state();
  out.relevance = options.prune_irrelevant ? compute_relevance(w, scene, task, start) : keep_every_action(w, scene);

  if (sim.goal_holds(start, task)) {
    out.status = SearchStatus::optimal;
    out.plan = Plan{scene.name, task.instruction, {}};
    out.message = "the goal already holds at the start: the empty plan (0 tuples) is optimal";
    return out;
  }
  if (const auto u = find_unachievable_goal(w, scene, task, start)) {
    out.status = SearchStatus::no_plan;
    out.message = "no plan: " + u->reason;
    return out;
  }

  // Stances, which of them the agent can walk to, and the walks between them.
  const std::size_t k = scene.object_points.size();
  std::vector<Pose> stances;
  stances.reserve(k);
  for (const ObjectPoint& o : scene.object_points) stances.push_back(stance_at(o, scene.agent, scene.body));
  out.unreachable = unreachable_stances(scene, nav);
  std::vector<bool> reachable(k, true);
  for (const StanceProblem& p : out.unreachable)
    for (std::size_t i = 0; i < k; ++i)
      if (scene.object_points[i].id == p.object_point) reachable[i] = false;
  std::vector<std::vector<std::int64_t>> walk(k + 1, std::vector<std::int64_t>(k, -1));
  std::vector<std::vector<double>> walk_m(k + 1, std::vector<double>(k, -1.0));
  for (std::size_t from = 0; from <= k; ++from) {
    if (from < k && !reachable[from]) continue;
    const Pose pose = from == k ? scene.agent : stances[from];
    for (std::size_t to = 0; to < k; ++to) {
      if (to == from || !reachable[to]) continue;
      const NavigationPath p = nav.path(pose, stances[to].position);
      if (!p.ok()) continue;
      walk[from][to] = std::llround(p.length * 1e6);
      walk_m[from][to] = p.length;
    }
  }
  if (std::none_of(reachable.begin(), reachable.end(), [](bool b) { return b; })) {
    out.status = SearchStatus::no_plan;
    out.message = k == 0 ? "no plan: the scene has no object point to walk to"
                         : "no plan: the agent cannot walk to any object point (" + describe(out.unreachable.front()) + ")";
    return out;
  }

  ds::engine e(sim, task, out.relevance, stances, reachable, walk, options.node_budget, options.use_heuristic, start);
  const ds::end_kind end = e.run(start);
  out.nodes_expanded = e.expanded();
  out.nodes_generated = e.generated();
  out.nodes_stored = e.stored();
  out.dead_ends = e.dead_ends();
  const std::string nodes = std::to_string(e.expanded()) + " node" + (e.expanded() == 1 ? "" : "s");

  if (end == ds::end_kind::proven) {
    ds::assemble(sim, task, e, e.incumbent(), walk_m, out);
    out.status = SearchStatus::optimal;
    out.lower_bound = out.operations();
    out.message = "optimal plan: " + std::to_string(out.operations()) + " tuple" + (out.operations() == 1 ? "" : "s") +
                  ", walk " + ds::metres(out.path_length) + " m; proven optimal after " + nodes + " expanded";
    return out;
  }
  if (end == ds::end_kind::budget) {
    out.status = SearchStatus::unproven;
    out.lower_bound = e.frontier().tuples;
    std::string best;
    if (e.incumbent() != ds::no_node && options.keep_unproven) {
      ds::assemble(sim, task, e, e.incumbent(), walk_m, out);
      best = "best plan found: " + std::to_string(out.operations()) + " tuples, not proven optimal";
      if (out.operations() == out.lower_bound) best += " (no plan has fewer tuples, but a shorter walk is not ruled out)";
    } else if (e.incumbent() != ds::no_node) {
      best = "a plan of " + std::to_string(e.nodes()[e.incumbent()].g.tuples) + " tuples was found but is not returned";
    } else {
      best = "no plan found yet";
    }
    out.message = "budget exhausted after " + nodes + "; no plan proven optimal (" + best + "; every plan needs at least " +
                  std::to_string(out.lower_bound) + " tuple" + (out.lower_bound == 1 ? "" : "s") + ")";
    return out;
  }

  out.status = SearchStatus::no_plan;
  std::string why = e.expanded() == 0
                        ? std::string("no sequence of tuples reaches the goal (the relaxed bound proves it from the start)")
                        : "no sequence of tuples reaches the goal (every reachable state was searched: " + nodes +
                              " expanded, " + std::to_string(e.dead_ends()) + " dead ends cut)";
  const auto far = ds::goal_objects_out_of_reach(scene, w, task, start, stances, reachable);
  for (object_index o : far)
    why += "; " + w.object_name(o) + " is out of reach: none of its points lies within " +
           ds::metres(scene.body.sample_radius) + " m of a stance the agent can walk to";
  for (const StanceProblem& p : out.unreachable) why += "; " + describe(p);
  out.message = "no plan: " + why;
  return out;
}

/// The exact planner with straight-line walking (a scene without a navigation grid).
[[nodiscard]] inline SearchResult search_plan(SymbolicSimulator& sim, const WorldTask& task,
                                              const SearchOptions& options = {}) {
  return search_plan(sim, task, StraightLineNavigator{}, options);
}

/// Replaces each subgoal's skill text with the closest canonical skill `chooser` finds.
template <class E>
void choose_skills(SearchResult& result, const BasicSkillChooser<E>& chooser) {
  if (!result.plan) return;
  for (std::size_t i = 0; i < result.plan->subgoals.size() && i < result.sketches.size(); ++i) {
    std::string name = chooser.choose(result.sketches[i]);
    if (!name.empty()) result.plan->subgoals[i].skill = std::move(name);
  }
}

} // namespace bimanual
