#pragma once
/// @file
/// The `Simulator` concept and the symbolic reference simulator. One function, `SymbolicSimulator::step`,
/// executes one tuple with parallel semantics (both hands judged on the state before the tuple): the core
/// rules (planning/rules), the world rules (precondition_unmet; world mobility through the core's fixed_object
/// and two_handed_required), interference between the hands (conflict), then the effects and the core update
/// (planning/update). The simulator's `run` and the exact planner share it. docs/world.md tells the story.

#include <bimanual/core/geometry.hpp>
#include <bimanual/core/hand.hpp>
#include <bimanual/core/hand_state.hpp>
#include <bimanual/core/plan.hpp>
#include <bimanual/core/points.hpp>
#include <bimanual/core/primitive.hpp>
#include <bimanual/core/sampling.hpp>
#include <bimanual/core/scene.hpp>
#include <bimanual/core/tuple.hpp>
#include <bimanual/core/violation.hpp>
#include <bimanual/error.hpp>
#include <bimanual/planning/rules.hpp>
#include <bimanual/planning/update.hpp>
#include <bimanual/world/conditions.hpp>
#include <bimanual/world/state.hpp>
#include <bimanual/world/truth.hpp>

#include <algorithm>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace bimanual {

/// What a simulator says about a whole plan.
template <class State>
struct basic_simulation_report {
  std::vector<Violation> violations; ///< every violation, in tuple order (goal_unmet last)
  bool goal_judged = false;          ///< true when the plan's task was found and its goal judged
  bool goal_met = false;             ///< true when the goal holds at the end (false when not judged)
  State final_state{};               ///< the state after the last tuple
  std::size_t tuples = 0;            ///< tuples executed
  bool stopped_early = false;        ///< true when `stop_at_first_violation` ended the run (goal not judged)

  /// True when the plan broke no rule and met its goal.
  [[nodiscard]] bool ok() const noexcept { return violations.empty() && goal_met; }
};

/// The report of the symbolic simulator.
using SimulationReport = basic_simulation_report<WorldState>;

namespace detail {

/// The simulator names a state type.
template <class S>
concept simulator_has_state_type = requires { typename S::state_type; };

/// The simulator gives the state a plan starts from.
template <class S>
concept simulator_has_initial_state = simulator_has_state_type<S> && requires(S& s) {
  { s.initial_state() } -> std::convertible_to<typename S::state_type>;
};

/// The simulator executes one tuple at a stance, reporting violations into a vector.
template <class S>
concept simulator_has_step = simulator_has_state_type<S> &&
    requires(S& s, const typename S::state_type& state, const BimanualTuple& t, const Pose& stance,
             std::size_t index, std::vector<Violation>& out) {
      { s.step(state, t, stance, index, out) } -> std::convertible_to<typename S::state_type>;
    };

/// The simulator executes a whole plan.
template <class S>
concept simulator_has_run = simulator_has_state_type<S> && requires(S& s, const Plan& plan) {
  { s.run(plan) } -> std::convertible_to<basic_simulation_report<typename S::state_type>>;
};

} // namespace detail

/// A simulator: it names its `state_type`, gives the `initial_state()`, executes one tuple with
/// `step(state, tuple, stance, tuple_index, std::vector<Violation>&) -> state_type`, and a whole plan with
/// `run(plan) -> basic_simulation_report<state_type>`. A Unity, Unreal or MuJoCo bridge satisfies it as well as
/// the shipped `SymbolicSimulator`.
template <class S>
concept Simulator = detail::simulator_has_state_type<S> && detail::simulator_has_initial_state<S> &&
                    detail::simulator_has_step<S> && detail::simulator_has_run<S>;

/// Runs `plan` on any simulator; the static_asserts say which member a type lacks.
template <class S>
[[nodiscard]] auto simulate(S& simulator, const Plan& plan) {
  static_assert(detail::simulator_has_state_type<S>,
                "bimanual::simulate: the simulator must name its state type: `using state_type = ...;`");
  static_assert(detail::simulator_has_initial_state<S>,
                "bimanual::simulate: the simulator lacks `state_type initial_state()`");
  static_assert(detail::simulator_has_step<S>,
                "bimanual::simulate: the simulator lacks `state_type step(const state_type&, const "
                "bimanual::BimanualTuple&, const bimanual::Pose& stance, std::size_t tuple_index, "
                "std::vector<bimanual::Violation>&)`");
  static_assert(detail::simulator_has_run<S>,
                "bimanual::simulate: the simulator lacks `bimanual::basic_simulation_report<state_type> run(const "
                "bimanual::Plan&)`");
  return simulator.run(plan);
}

/// Per-simulator options.
struct SimulatorOptions {
  UpdateOptions update; ///< parameters of the core update (where released objects land)
};

/// Per-run options.
struct RunOptions {
  bool stop_at_first_violation = false; ///< stop after the first tuple that has any violation (goal not judged)
};

namespace detail {

/// What one hand's action reads or changes, for the interference check.
struct world_access {
  /// What is read or changed.
  enum class kind : unsigned char {
    value,    ///< the value of (object, key)
    location, ///< where `object` is
    contents, ///< what is in or on `object`
  };
  kind what = kind::value;         ///< what is read or changed
  object_index object = 0;         ///< whose
  key_id key = 0;                  ///< which key (values only)
  const std::string* text = nullptr; ///< the condition that reads it (reads only)
};

/// One assignment a hand's action makes, with its value computed before the tuple.
struct world_write {
  object_index object = 0;           ///< whose
  key_id key = 0;                    ///< which key
  value_id value = none_value;       ///< the new value
  const std::string* text = nullptr; ///< the assignment (null for the built-in of pour)
};

/// Scratch lists of one hand, reused across steps.
struct hand_effects {
  std::vector<world_access> reads;   ///< what its conditions read
  std::vector<world_write> writes;   ///< what its effects assign
  std::vector<world_access> changes; ///< locations and contents it changes
  void clear() noexcept {
    reads.clear();
    writes.clear();
    changes.clear();
  }
};

/// Normalizes the mobility attributes of a descriptor to the world's mobility.
inline void set_mobility_attributes(Descriptor& d, Mobility m) {
  std::erase_if(d.attributes, [](const std::string& a) {
    return iequals(a, "fixed") || iequals(a, "wall-mounted") || iequals(a, "two-handed");
  });
  if (m == Mobility::fixed) d.attributes.emplace_back("fixed");
  if (m == Mobility::two_handed) d.attributes.emplace_back("two-handed");
}

} // namespace detail

/// The symbolic reference simulator over one scene and its world truth. `step` is the one transition function
/// of the library (the exact planner uses it too). Not thread-safe: it keeps a scratch copy of the scene whose
/// point positions are patched to the state being judged; use one simulator per thread.
class SymbolicSimulator {
 public:
  /// The state this simulator works on.
  using state_type = WorldState;

  /// A simulator of `scene` with `truth` (compiled for this scene: `truth.fits(scene)`, else bimanual::error).
  SymbolicSimulator(Scene scene, WorldTruth truth, SimulatorOptions options = {})
      : scene_(std::move(scene)), truth_(std::move(truth)), options_(options) {
    if (!truth_.fits(scene_))
      throw error("bimanual::SymbolicSimulator: the world truth was compiled for another scene (its interaction "
                  "points differ)");
    scratch_ = scene_;
    for (object_index o = 0; o < truth_.objects().size(); ++o)
      for (auto i : truth_.object(o).points) {
        // A lift the world defines on a fixed object (a door that opens vertically) is an articulation, not a
        // lift of the object: that point is not marked fixed, and the world judges grasps of it itself.
        const bool articulated = truth_.rule(i, Primitive::lift) != nullptr;
        Mobility m = truth_.object(o).mobility;
        if (m == Mobility::fixed && articulated) m = Mobility::movable;
        detail::set_mobility_attributes(scratch_.interaction_points[i].descriptor, m);
      }
    for (auto& p : scratch_.interaction_points) p.descriptor.status.clear();
  }

  /// A copy with its own scratch (the sample of the original points into the original's scratch scene).
  SymbolicSimulator(const SymbolicSimulator& o)
      : scene_(o.scene_), truth_(o.truth_), options_(o.options_), scratch_(o.scratch_), patched_(o.patched_),
        patched_placements_(o.patched_placements_), patched_valid_(o.patched_valid_) {}
  /// Copies `o`, keeping a scratch of its own.
  SymbolicSimulator& operator=(const SymbolicSimulator& o) {
    if (this != &o) {
      SymbolicSimulator copy(o);
      *this = std::move(copy);
    }
    return *this;
  }
  /// Moves: the sample keeps pointing into the moved scratch scene.
  SymbolicSimulator(SymbolicSimulator&&) noexcept = default;
  /// Moves: the sample keeps pointing into the moved scratch scene.
  SymbolicSimulator& operator=(SymbolicSimulator&&) noexcept = default;
  ~SymbolicSimulator() = default;

  /// The scene as loaded (initial positions).
  [[nodiscard]] const Scene& scene() const noexcept { return scene_; }
  /// The world truth.
  [[nodiscard]] const WorldTruth& truth() const noexcept { return truth_; }
  /// The options.
  [[nodiscard]] const SimulatorOptions& options() const noexcept { return options_; }

  /// The state a plan starts from.
  [[nodiscard]] WorldState initial_state() const { return initial_world_state(scene_); }

  /// The current position of interaction point `id` in state `s`, or nothing when the scene lacks it.
  [[nodiscard]] std::optional<Vec3> position(const WorldState& s, point_id id) const {
    return point_position_of(truth_, scene_, s, id);
  }

  /// The scene as the core rules see it in state `s`: points at their current positions, descriptors' mobility
  /// attributes as the world says. Valid until the next call on this simulator.
  [[nodiscard]] const Scene& scene_in(const WorldState& s) {
    patch(s);
    return scratch_;
  }

  /// P^(t) in state `s` at `stance` (pointing into `scene_in(s)`). Valid until the next call on this simulator.
  [[nodiscard]] const std::vector<SampledPoint>& sample(const WorldState& s, const Pose& stance) {
    prepare(s, stance);
    return sample_;
  }

  /// Executes tuple `t` (index `tuple_index` over the plan) at `stance` from state `before`; reports every
  /// violation to `sink` and writes the next state to `after` (which may not be `before`). Returns the number of
  /// violations. The next state is the most plausible one even when there are violations: an action the world
  /// forbids (precondition_unmet) does not happen; hands and positions follow the core update otherwise.
  template <class Sink>
  std::size_t step(const WorldState& before, const BimanualTuple& t, const Pose& stance, std::size_t tuple_index,
                   Sink&& sink, WorldState& after) {
    static_assert(ViolationSink<Sink>,
                  "bimanual::SymbolicSimulator::step: the sink must be callable as sink(bimanual::Violation&&), e.g. "
                  "a lambda taking `const bimanual::Violation&`");
    prepare(before, stance);
    std::size_t count = check_tuple(scratch_, before.hands(), std::span<const SampledPoint>(sample_), t, tuple_index, sink);
    detail::reporter<std::remove_reference_t<Sink>> report(sink, tuple_index);

    const EvalContext base = EvalContext::of(truth_, before);
    bool forbidden[2] = {false, false};
    for (Hand h : {Hand::right, Hand::left}) {
      effects_[index(h)].clear();
      forbidden[index(h)] = !world_rules(before, t, h, base, report);
    }

    // The hands' grips after the tuple, from the core update on the actions the world allows.
    const BimanualTuple* effective = &t;
    if (forbidden[0] || forbidden[1]) {
      for (Hand h : {Hand::right, Hand::left}) {
        HandAction& e = effective_.of(h);
        e.action = forbidden[index(h)] ? Primitive::idle : t.of(h).action;
        e.point = forbidden[index(h)] ? std::nullopt : t.of(h).point;
      }
      effective = &effective_;
    }
    HandState next = next_hand_state(scratch_, before.hands(), *effective);

    for (Hand h : {Hand::right, Hand::left})
      if (!forbidden[index(h)]) collect_effects(before, *effective, next, h, base);
    if (!forbidden[0] && !forbidden[1]) interference(before, report);

    // Effects, judged before the tuple, applied right hand first.
    after = before;
    for (Hand h : {Hand::right, Hand::left})
      for (const auto& wr : effects_[index(h)].writes) after.set_value(truth_, wr.object, wr.key, wr.value);
    move_objects(before, *effective, next, stance, after);
    after.hands() = std::move(next);
    return count + report.count();
  }

  /// Executes tuple `t` and returns the next state; violations are appended to `out`.
  [[nodiscard]] WorldState step(const WorldState& before, const BimanualTuple& t, const Pose& stance,
                                std::size_t tuple_index, std::vector<Violation>& out) {
    WorldState after;
    step(before, t, stance, tuple_index, detail::vector_sink{&out}, after);
    return after;
  }

  /// True when every goal condition of `task` holds in `s`.
  [[nodiscard]] bool goal_holds(const WorldState& s, const WorldTask& task) const {
    return bimanual::goal_holds(truth_, s, task);
  }

  /// Reports `goal_unmet` (hand both, at `tuple_index`) when the goal of `task` does not hold in `s`, naming
  /// the conditions that fail. Returns true when the goal holds.
  template <class Sink>
  bool check_goal(const WorldState& s, const WorldTask& task, std::size_t tuple_index, Sink&& sink) const {
    const EvalContext c = EvalContext::of(truth_, s);
    std::string failed;
    for (const auto& g : task.goal)
      if (!holds(g, truth_, s, c)) failed += (failed.empty() ? "" : ", ") + ("\"" + g.text + "\"");
    if (failed.empty()) return true;
    std::invoke(sink, Violation{tuple_index, Who::both, ViolationCode::goal_unmet,
                                "the plan ends without the goal of \"" + task.instruction + "\": " + failed +
                                    " does not hold"});
    return false;
  }

  /// Runs `plan` from the initial state; the task is the one whose instruction or alias is `plan.task` (no goal
  /// is judged when none is).
  [[nodiscard]] SimulationReport run(const Plan& plan, const RunOptions& options = {}) {
    return run(plan, truth_.find_task(plan.task), options);
  }

  /// Runs `plan` from the initial state and judges the goal of `task` (none judged when null). The walk is the
  /// core checker's (planning/check): each subgoal moves the agent to its object point's stance; a subgoal
  /// naming an unknown object point gets one unknown_point and its tuples run where the agent stands.
  [[nodiscard]] SimulationReport run(const Plan& plan, const WorldTask* task, const RunOptions& options = {}) {
    SimulationReport r;
    detail::vector_sink sink{&r.violations};
    WorldState state = initial_state(), next;
    Pose pose = scene_.agent;
    std::size_t index = 0;
    const auto stop = [&] {
      if (!options.stop_at_first_violation || r.violations.empty()) return false;
      r.stopped_early = true;
      return true;
    };
    for (const Subgoal& sg : plan.subgoals) {
      bool unknown = false;
      if (const ObjectPoint* op = scene_.find_object_point(sg.object_point))
        pose = stance_at(*op, scene_.agent, scene_.body);
      else
        unknown = true;
      if (unknown)
        sink(Violation{index, Who::both, ViolationCode::unknown_point,
                       "the subgoal \"" + sg.goal + "\" names object point " + std::to_string(sg.object_point) +
                           ", which the scene does not have; its tuples are judged from where the agent stands"});
      if (sg.tuples.empty() && stop()) break;
      for (const BimanualTuple& t : sg.tuples) {
        step(state, t, pose, index, sink, next);
        std::swap(state, next);
        ++index;
        if (stop()) break;
      }
      if (r.stopped_early) break;
    }
    r.tuples = index;
    if (task && !r.stopped_early) {
      r.goal_judged = true;
      r.goal_met = check_goal(state, *task, index ? index - 1 : 0, sink);
    }
    r.final_state = std::move(state);
    return r;
  }

 private:
  static constexpr std::size_t index(Hand h) noexcept { return h == Hand::right ? 0 : 1; }

  /// Moves the scratch scene's points to their positions in `s`.
  void patch(const WorldState& s) {
    if (patched_valid_ && s.changed_placements() == patched_placements_) return;
    for (object_index o : patched_)
      for (auto i : truth_.object(o).points) scratch_.interaction_points[i].position = scene_.interaction_points[i].position;
    patched_.clear();
    for (const auto& p : s.changed_placements()) {
      if (p.offset == Vec3::Zero()) continue;
      for (auto i : truth_.object(p.object).points)
        scratch_.interaction_points[i].position = scene_.interaction_points[i].position + p.offset;
      patched_.push_back(p.object);
    }
    patched_placements_ = s.changed_placements();
    patched_valid_ = true;
    sampled_valid_ = false;
  }

  /// Patches the scratch scene for `s` and samples P^(t) at `stance` (cached for repeated calls).
  void prepare(const WorldState& s, const Pose& stance) {
    patch(s);
    const bool same_pose = sampled_pose_.position == stance.position && sampled_pose_.heading_deg == stance.heading_deg;
    const auto same_grip = [](const std::optional<Grip>& a, const std::optional<Grip>& b) {
      return a.has_value() == b.has_value() && (!a || a->point == b->point);
    };
    if (sampled_valid_ && same_pose && same_grip(sampled_hands_.right, s.hands().right) &&
        same_grip(sampled_hands_.left, s.hands().left))
      return;
    sample_points(scratch_, s.hands(), stance, sample_);
    sampled_pose_ = stance;
    sampled_hands_ = s.hands();
    sampled_valid_ = true;
  }

  /// Records what condition `c` reads.
  void note_reads(std::vector<detail::world_access>& out, const Condition& c, const EvalContext& ctx) const {
    using K = detail::world_access::kind;
    const object_index o = resolve(c.subject, ctx);
    switch (c.kind) {
      case Condition::Kind::equals:
      case Condition::Kind::not_equals:
        if (o != no_object) out.push_back({K::value, o, c.key, &c.text});
        if (c.value.is_key) {
          const object_index v = resolve(c.value.object, ctx);
          if (v != no_object) out.push_back({K::value, v, c.value.key, &c.text});
        }
        break;
      case Condition::Kind::in:
      case Condition::Kind::on:
      case Condition::Kind::held:
      case Condition::Kind::held_by:
        if (o != no_object) out.push_back({K::location, o, 0, &c.text});
        break;
      case Condition::Kind::any_in:
      case Condition::Kind::any_on:
      case Condition::Kind::empty:
        if (o != no_object) out.push_back({K::contents, o, 0, &c.text});
        break;
    }
  }

  /// Appends the texts of the conditions of `conds` that fail, quoted and joined by " and ".
  void failing(const std::vector<Condition>& conds, const WorldState& s, const EvalContext& c, std::string& out) const {
    for (const auto& x : conds)
      if (!holds(x, truth_, s, c)) out += (out.empty() ? "\"" : " and \"") + x.text + "\"";
  }

  /// The world rules of hand `h` (built-ins and the action table), judged on `s`. Reports precondition_unmet
  /// (and fixed_object for a grasp of an articulated point of a fixed object) and records the conditions read;
  /// returns false when the world forbids the action.
  template <class Report>
  bool world_rules(const WorldState& s, const BimanualTuple& t, Hand h, const EvalContext& base, Report& report) {
    const HandAction& a = t.of(h);
    if (!is_active(a) || !a.point) return true;
    const auto pi = truth_.point_index(*a.point);
    if (!pi) return true;
    const object_index self = truth_.object_of_point(*pi);
    EvalContext c = base;
    c.held = h == Hand::right ? base.right : base.left;
    auto& reads = effects_[index(h)].reads;
    bool ok = true;
    const InteractionPoint& p = scratch_.interaction_points[*pi];
    const auto unmet = [&](std::string why) {
      ok = false;
      report(who(h), ViolationCode::precondition_unmet, [&] {
        return detail::hand_text(h) + " " + detail::verb_text(a.action) + " " + detail::point_text(p) + ", but " + why;
      });
    };

    switch (a.action) {
      case Primitive::grasp: {
        if (truth_.object(self).mobility == Mobility::fixed && !is_fixed(p.descriptor)) {
          // An articulated point of a fixed object (see the constructor): the core does not see it as fixed.
          ok = false;
          report(who(h), ViolationCode::fixed_object, [&] {
            return detail::hand_text(h) + " grasps " + detail::point_text(p) + ", which is fixed in place";
          });
          return false;
        }
        if (self == c.right || self == c.left) break; // already held: the core judges the grasp
        const auto [rel, container] = s.relation(truth_, self);
        if (rel == Relation::in && container != no_object) {
          const WorldObject& box = truth_.object(container);
          EvalContext in_box = c;
          for (const auto& x : box.access) note_reads(reads, x, in_box);
          if (!all_hold(box.access, truth_, s, in_box)) {
            std::string f;
            failing(box.access, s, in_box, f);
            unmet(truth_.object_name(self) + " is in " + box.name + ", which is reachable only when " + f);
          }
        }
        break;
      }
      case Primitive::put: {
        if (c.held == no_object || c.held == self) break; // nothing_held / affordance_mismatch: the core's
        if (truth_.put_relation(*pi) == Relation::in) {
          const WorldObject& box = truth_.object(self);
          for (const auto& x : box.access) note_reads(reads, x, c);
          if (!all_hold(box.access, truth_, s, c)) {
            std::string f;
            failing(box.access, s, c, f);
            unmet("putting into " + box.name + " needs " + f);
          }
        }
        break;
      }
      case Primitive::pour: {
        if (c.held == no_object || c.held == self) break;
        reads.push_back({detail::world_access::kind::value, c.held, truth_.contains_key(), nullptr});
        // Pouring aims at where the receiver is: the other hand may not move it in the same tuple.
        reads.push_back({detail::world_access::kind::location, self, 0, nullptr});
        if (s.value(truth_, c.held, truth_.contains_key()) == none_value)
          unmet(truth_.object_name(c.held) + " is empty (" + truth_.object_name(c.held) + ".contains == none)");
        break;
      }
      default: break;
    }

    if (const ActionRule* r = truth_.rule(*pi, a.action)) {
      for (const auto& x : r->preconditions) note_reads(reads, x, c);
      if (!all_hold(r->preconditions, truth_, s, c)) {
        std::string f;
        failing(r->preconditions, s, c, f);
        unmet(f + (r->preconditions.size() > 1 ? " do not all hold" : " does not hold"));
      }
    }
    return ok;
  }

  /// Records the writes and location changes of hand `h`'s (allowed) action, computed on `s`.
  void collect_effects(const WorldState& s, const BimanualTuple& t, const HandState& next, Hand h, const EvalContext& base) {
    using K = detail::world_access::kind;
    detail::hand_effects& fx = effects_[index(h)];
    const HandAction& a = t.of(h);
    EvalContext c = base;
    c.held = h == Hand::right ? base.right : base.left;

    // Location changes, from the core update's grips.
    const auto& g0 = s.hands().of(h);
    const auto& g1 = next.of(h);
    if (g1 && !(g0 && g0->object == g1->object)) {
      const object_index x = truth_.object_of_point_id(g1->point);
      if (x != no_object && x != base.right && x != base.left) {
        fx.changes.push_back({K::location, x, 0, nullptr});
        const auto [rel, other] = s.relation(truth_, x);
        if (rel != Relation::none && other != no_object) fx.changes.push_back({K::contents, other, 0, nullptr});
      }
    }
    if (g0 && !next.holds_any(g0->object)) {
      const object_index x = truth_.object_of_point_id(g0->point);
      if (x != no_object) fx.changes.push_back({K::location, x, 0, nullptr});
      if (a.action == Primitive::put && a.point) {
        const object_index site = truth_.object_of_point_id(*a.point);
        if (site != no_object) fx.changes.push_back({K::contents, site, 0, nullptr});
      }
    }

    if (!is_active(a) || !a.point) return;
    const auto pi = truth_.point_index(*a.point);
    if (!pi) return;
    const object_index self = truth_.object_of_point(*pi);

    // Built-in: pour copies the held object's contents into the point's object.
    if (a.action == Primitive::pour && c.held != no_object && c.held != self)
      fx.writes.push_back({self, truth_.contains_key(), s.value(truth_, c.held, truth_.contains_key()), nullptr});

    const ActionRule* r = truth_.rule(*pi, a.action);
    if (!r) return;
    for (const Effect& e : r->effects) {
      for (const auto& x : e.when) note_reads(fx.reads, x, c);
      const bool taken = all_hold(e.when, truth_, s, c);
      for (const Assignment& as : e.then) {
        if (as.value.is_key) {
          const object_index v = resolve(as.value.object, c);
          if (v != no_object) fx.reads.push_back({K::value, v, as.value.key, &as.text});
        }
        if (as.kind != Assignment::Kind::object) {
          const object_index box = resolve(as.target, c);
          if (box != no_object) fx.reads.push_back({K::contents, box, 0, &as.text});
        }
        if (!taken) continue;
        const value_id v = evaluate(as.value, truth_, s, c);
        const object_index target = resolve(as.target, c);
        if (target == no_object) continue;
        if (as.kind == Assignment::Kind::object) {
          fx.writes.push_back({target, as.key, v, &as.text});
        } else {
          const Relation rel = as.kind == Assignment::Kind::each_in ? Relation::in : Relation::on;
          for_each_related(truth_, s, target, rel, [&](object_index o) { fx.writes.push_back({o, as.key, v, &as.text}); });
        }
      }
    }
  }

  /// Reports one `conflict` when the hands' effects interfere.
  template <class Report>
  void interference(const WorldState& s, Report& report) {
    using K = detail::world_access::kind;
    const detail::hand_effects& r = effects_[0];
    const detail::hand_effects& l = effects_[1];
    const auto quote = [](const std::string* text) { return text ? "\"" + *text + "\"" : std::string("its pour"); };
    // Both assign one key different values.
    for (const auto& a : r.writes)
      for (const auto& b : l.writes)
        if (a.object == b.object && a.key == b.key && a.value != b.value) {
          report(Who::both, ViolationCode::conflict, [&] {
            return "the hands set " + truth_.object_name(a.object) + "." + truth_.key_name(a.key) +
                   " differently at once (right " + quote(a.text) + ", left " + quote(b.text) + ")";
          });
          return;
        }
    // One changes what the other reads.
    for (Hand h : {Hand::right, Hand::left}) {
      const detail::hand_effects& mine = effects_[index(h)];
      const detail::hand_effects& theirs = effects_[index(other(h))];
      for (const auto& rd : theirs.reads) {
        for (const auto& wr : mine.writes) {
          if (rd.what != K::value || rd.object != wr.object || rd.key != wr.key) continue;
          if (s.value(truth_, wr.object, wr.key) == wr.value) continue; // no change
          report(Who::both, ViolationCode::conflict, [&] {
            return "the " + detail::hand_text(h) + "'s " + quote(wr.text) + " changes " + truth_.object_name(wr.object) +
                   "." + truth_.key_name(wr.key) + ", which the " + detail::hand_text(other(h)) + "'s action reads (" +
                   quote(rd.text) + ")";
          });
          return;
        }
        for (const auto& ch : mine.changes) {
          if (rd.what != ch.what || rd.object != ch.object) continue;
          report(Who::both, ViolationCode::conflict, [&] {
            const std::string what = ch.what == K::location ? "where " + truth_.object_name(ch.object) + " is"
                                                            : "what is in or on " + truth_.object_name(ch.object);
            return "the " + detail::hand_text(h) + "'s action changes " + what + ", which the " +
                   detail::hand_text(other(h)) + "'s action reads (" + quote(rd.text) + ")";
          });
          return;
        }
      }
    }
  }

  /// Moves the objects the hands let go of and clears the placement of newly gripped ones, as the core update
  /// does (puts before releases, right hand first, one move per object).
  void move_objects(const WorldState& before, const BimanualTuple& t, const HandState& next, const Pose& stance,
                    WorldState& after) const {
    std::optional<object_index> moved;
    for (const bool puts : {true, false}) {
      for (Hand h : {Hand::right, Hand::left}) {
        const auto& g = before.hands().of(h);
        if (!g || next.of(h) || next.holds_any(g->object)) continue;
        const HandAction& a = t.of(h);
        if ((a.action == Primitive::put) != puts) continue;
        const auto gi = truth_.point_index(g->point);
        if (!gi) continue;
        const object_index x = truth_.object_of_point(*gi);
        if (moved && *moved == x) continue;
        const Vec3 off = after.offset(x);
        const Vec3 grip = scene_.interaction_points[*gi].position + off;
        Vec3 target;
        Relation rel = Relation::none;
        object_index to = no_object;
        if (puts) {
          const auto si = truth_.point_index(*a.point); // exists: the core let go of the object
          target = point_position(truth_, scene_, after, *si);
          rel = truth_.put_relation(*si);
          to = truth_.object_of_point(*si);
        } else {
          target = release_position(stance, grip.y(), options_.update.release_forward);
        }
        after.set_placement(truth_, x, rel, to, off + (target - grip));
        moved = x;
      }
    }
    for (Hand h : {Hand::right, Hand::left}) {
      const auto& g = next.of(h);
      if (!g || before.hands().holds_any(g->object)) continue;
      const object_index x = truth_.object_of_point_id(g->point);
      if (x != no_object) after.set_placement(truth_, x, Relation::none, no_object, after.offset(x));
    }
  }

  Scene scene_;
  WorldTruth truth_;
  SimulatorOptions options_;

  // Scratch, reused across calls.
  Scene scratch_;
  std::vector<object_index> patched_;
  std::vector<Placement> patched_placements_;
  bool patched_valid_ = false;
  std::vector<SampledPoint> sample_;
  Pose sampled_pose_;
  HandState sampled_hands_;
  bool sampled_valid_ = false;
  detail::hand_effects effects_[2];
  BimanualTuple effective_; // the tuple without the actions the world forbids
};

static_assert(Simulator<SymbolicSimulator>, "SymbolicSimulator must satisfy the Simulator concept");

} // namespace bimanual
