// Tests of include/bimanual/world/state.hpp: the compact state, its equality and hash, positions, and the
// evaluation of conditions.
#include <bimanual/io/world.hpp>
#include <bimanual/world/simulator.hpp>
#include <bimanual/world/state.hpp>

#include <doctest/doctest.h>

#include <string>
#include <unordered_set>
#include <vector>

using namespace bimanual;
using P = Primitive;

namespace {

const std::string kitchen_path = std::string(BIMANUAL_SOURCE_DIR) + "/tests/data/world/kitchen.json";

HandAction act(P p, point_id id) { return HandAction{p, id, ""}; }
BimanualTuple tuple(HandAction r, HandAction l) { return BimanualTuple{std::move(r), std::move(l)}; }

struct fixture {
  io::WorldScene ws = io::load_world_scene(kitchen_path);
  SymbolicSimulator sim{ws.scene, ws.truth};
  const WorldTruth& w = sim.truth();
  std::vector<Violation> out;

  Pose stance(point_id op) const { return stance_at(*ws.scene.find_object_point(op), ws.scene.agent, ws.scene.body); }
  WorldState step(const WorldState& s, const BimanualTuple& t, point_id op) { return sim.step(s, t, stance(op), 0, out); }
  object_index obj(const char* name) const { return *w.find_object(name); }
  /// True when `text` (a goal-style condition) holds in `s`.
  bool holds_text(const std::string& text, const WorldState& s) {
    WorldSymbols symbols = w.symbols();
    const Condition c = parse_condition(text, symbols, ConditionScope{no_object, false, "a test"}, "<test>", "$");
    return holds(c, w, s, EvalContext::of(w, s));
  }
};

} // namespace

TEST_CASE_FIXTURE(fixture, "state: the initial state reads the world's initial values and locations") {
  const WorldState s = sim.initial_state();
  CHECK(s.changed_values().empty());
  CHECK(s.changed_placements().empty());
  CHECK(w.value_name(s.value(w, obj("microwave"), *w.symbols().find_key("door"))) == "closed");
  CHECK(s.relation(w, obj("milk")) == std::pair{Relation::in, obj("fridge")});
  CHECK(s.relation(w, obj("cup")).first == Relation::none);
  CHECK(holds_text("microwave.door == closed", s));
  CHECK(holds_text("microwave.door != open", s));
  CHECK(holds_text("lunch_box.colour == none", s));
  CHECK(holds_text("milk in fridge", s));
  CHECK_FALSE(holds_text("milk on fridge", s));
  CHECK(holds_text("any in fridge", s));
  CHECK_FALSE(holds_text("empty fridge", s));
  CHECK(holds_text("empty microwave", s));
  CHECK(holds_text("not any on coffee_machine", s));
  CHECK(holds_text("kettle.contains == kettle.contains", s));
  CHECK_FALSE(holds_text("cup.contains == kettle.contains", s));
  CHECK_FALSE(holds_text("cup held", s));
}

TEST_CASE_FIXTURE(fixture, "state: values are stored as differences, and returning to the start gives the start state") {
  const WorldState s0 = sim.initial_state();
  const WorldState open = step(s0, tuple(HandAction{}, act(P::pull, 21)), 2);
  REQUIRE(out.empty());
  CHECK(open.changed_values().size() == 1);
  CHECK_FALSE(open == s0);
  const WorldState closed = step(open, tuple(HandAction{}, act(P::push, 21)), 2);
  REQUIRE(out.empty());
  CHECK(closed.changed_values().empty());
  CHECK(closed == s0);
  CHECK(closed.hash() == s0.hash());
  CHECK(std::hash<WorldState>{}(closed) == s0.hash());
}

TEST_CASE_FIXTURE(fixture, "state: equal states hash alike, different ones are told apart in a set") {
  const WorldState s0 = sim.initial_state();
  const WorldState a = step(s0, tuple(act(P::grasp, 11), HandAction{}), 1);
  const WorldState b = step(s0, tuple(act(P::grasp, 11), HandAction{}), 1);
  const WorldState c = step(s0, tuple(HandAction{}, act(P::grasp, 12)), 1);
  REQUIRE(out.empty());
  CHECK(a == b);
  CHECK(a.hash() == b.hash());
  CHECK_FALSE(a == c);
  std::unordered_set<WorldState> seen{s0, a, b, c};
  CHECK(seen.size() == 3);
}

TEST_CASE_FIXTURE(fixture, "state: holding, placing and releasing change the relation and the positions") {
  WorldState s = step(sim.initial_state(), tuple(HandAction{}, act(P::grasp, 12)), 1);
  CHECK(holds_text("cup held", s));
  CHECK(holds_text("cup held_by left", s));
  CHECK_FALSE(holds_text("cup held_by right", s));
  // A held object keeps its position until it is put or released.
  CHECK(sim.position(s, 12)->isApprox(ws.scene.find_interaction_point(12)->position));

  s = step(s, tuple(HandAction{}, act(P::put, 41)), 4);
  REQUIRE(out.empty());
  CHECK(holds_text("cup on coffee_machine", s));
  CHECK(holds_text("any on coffee_machine", s));
  CHECK(sim.position(s, 12)->isApprox(ws.scene.find_interaction_point(41)->position));

  s = step(s, tuple(HandAction{}, act(P::grasp, 12)), 4);
  CHECK_FALSE(holds_text("cup on coffee_machine", s));
  s = step(s, tuple(HandAction{}, act(P::release, 12)), 4);
  REQUIRE(out.empty());
  // Released 0.4 m in front of the coffee machine's stance (15, 0, 0), heading 0, at grip height.
  CHECK(sim.position(s, 12)->isApprox(Vec3(15.0, 1.0, 0.4)));
  CHECK(s.relation(w, obj("cup")).first == Relation::none);
  CHECK_FALSE(sim.position(s, 999).has_value());
}

TEST_CASE_FIXTURE(fixture, "state: the scene the rules see has the state's positions and the world's mobility") {
  WorldState s = step(sim.initial_state(), tuple(HandAction{}, act(P::grasp, 12)), 1);
  s = step(s, tuple(HandAction{}, act(P::put, 41)), 4);
  const Scene& seen = sim.scene_in(s);
  CHECK(seen.find_interaction_point(12)->position.isApprox(ws.scene.find_interaction_point(41)->position));
  CHECK(has_attribute(seen.find_interaction_point(61)->descriptor, "fixed"));       // faucet: fixed in the world
  CHECK(has_attribute(seen.find_interaction_point(51)->descriptor, "two-handed"));  // crate
  CHECK_FALSE(has_attribute(ws.scene.find_interaction_point(61)->descriptor, "fixed"));
  // Back at the start, the cup is on the counter again.
  const Scene& start = sim.scene_in(sim.initial_state());
  CHECK(start.find_interaction_point(12)->position.isApprox(ws.scene.find_interaction_point(12)->position));
  // The sample at the coffee machine now holds the cup's point.
  const auto& sample = sim.sample(s, stance(4));
  CHECK(find_sampled(sample, 12) != nullptr);
  CHECK(find_sampled(sim.sample(sim.initial_state(), stance(4)), 12) == nullptr);
}

TEST_CASE_FIXTURE(fixture, "state: goal_holds judges every goal condition") {
  const WorldTask& heat = *w.find_task("heat a lunch box");
  WorldState s = sim.initial_state();
  CHECK_FALSE(goal_holds(w, s, heat));
  s.set_value(w, obj("lunch_box"), *w.symbols().find_key("temperature"), *w.symbols().find_value("hot"));
  CHECK(goal_holds(w, s, heat));
  CHECK(sim.goal_holds(s, heat));
  s.set_value(w, obj("lunch_box"), *w.symbols().find_key("temperature"), *w.symbols().find_value("cold"));
  CHECK(s.changed_values().empty()); // back to the initial value: no difference stored
}
