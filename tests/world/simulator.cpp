// Tests of include/bimanual/world/simulator.hpp: one test (or more) per world rule, each with a plan that breaks
// it and one that passes, on the test kitchen (tests/data/world/kitchen.json).
#include <bimanual/io/world.hpp>
#include <bimanual/planning/check.hpp>
#include <bimanual/world/simulator.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <string>
#include <vector>

using namespace bimanual;
using P = Primitive;

namespace {

const std::string kitchen_path = std::string(BIMANUAL_SOURCE_DIR) + "/tests/data/world/kitchen.json";

// Object points of the kitchen.
namespace op {
constexpr point_id counter = 1, microwave = 2, fridge = 3, coffee = 4, crate = 5, sink = 6, plant = 7;
}
// Interaction points of the kitchen.
namespace ip {
constexpr point_id lunch_box = 11, cup = 12, kettle = 13, counter_top = 14, watering_can = 15;
constexpr point_id mw_handle = 21, mw_interior = 22, mw_button = 23;
constexpr point_id fridge_handle = 31, milk = 32;
constexpr point_id spout = 41, brew = 42;
constexpr point_id crate_left = 51, crate_right = 52;
constexpr point_id faucet = 61, flower_pot = 71;
} // namespace ip

HandAction act(P p, point_id id) { return HandAction{p, id, ""}; }
HandAction idle() { return HandAction{}; }
BimanualTuple tuple(HandAction r, HandAction l) { return BimanualTuple{std::move(r), std::move(l)}; }
Subgoal at(point_id object_point, std::vector<BimanualTuple> tuples) {
  return Subgoal{object_point, "subgoal", "", std::move(tuples)};
}
Plan plan(std::string task, std::vector<Subgoal> subgoals) { return Plan{"test_kitchen", std::move(task), std::move(subgoals)}; }

std::vector<ViolationCode> codes(const std::vector<Violation>& vs) {
  std::vector<ViolationCode> out;
  for (const auto& v : vs) out.push_back(v.code);
  return out;
}

std::string all_messages(const std::vector<Violation>& vs) {
  std::string out;
  for (const auto& v : vs) out += std::string(to_string(v.code)) + " [" + std::string(to_string(v.hand)) + "] " + v.message + "\n";
  return out;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

struct kitchen_fixture {
  io::WorldScene ws = io::load_world_scene(kitchen_path);
  SymbolicSimulator sim{ws.scene, ws.truth};

  const WorldTruth& truth() const { return sim.truth(); }
  object_index obj(const char* name) const { return *truth().find_object(name); }
  key_id key(const char* name) const { return *truth().symbols().find_key(name); }
  std::string value(const WorldState& s, const char* object, const char* k) const {
    const auto kk = truth().symbols().find_key(k);
    return kk ? truth().value_name(s.value(truth(), obj(object), *kk)) : "none";
  }
  Pose stance(point_id object_point) const {
    return stance_at(*ws.scene.find_object_point(object_point), ws.scene.agent, ws.scene.body);
  }
  Relation relation(const WorldState& s, const char* object, const char* other_name) const {
    const auto [r, other] = s.relation(truth(), obj(object));
    return other == obj(other_name) ? r : Relation::none;
  }
};

// Plans used by several tests.
Subgoal grab_lunch_box() { return at(op::counter, {tuple(act(P::grasp, ip::lunch_box), idle())}); }
Subgoal heat_in_microwave() {
  return at(op::microwave, {tuple(idle(), act(P::pull, ip::mw_handle)), tuple(act(P::put, ip::mw_interior), idle()),
                            tuple(idle(), act(P::push, ip::mw_handle)), tuple(act(P::press, ip::mw_button), idle())});
}

} // namespace

// ---------------------------------------------------------------------------------------------
// The Simulator concept

namespace {

/// A minimal user simulator (e.g. an engine bridge) with its own state type.
struct engine_bridge {
  struct state {
    int tick = 0;
  };
  using state_type = state;
  state initial_state() { return {}; }
  state step(const state& s, const BimanualTuple&, const Pose&, std::size_t, std::vector<Violation>&) {
    return {s.tick + 1};
  }
  basic_simulation_report<state> run(const Plan& p) {
    basic_simulation_report<state> r;
    r.final_state.tick = static_cast<int>(p.operations());
    r.tuples = p.operations();
    r.goal_judged = true;
    r.goal_met = true;
    return r;
  }
};

struct bridge_without_run {
  using state_type = int;
  int initial_state() { return 0; }
  int step(const int& s, const BimanualTuple&, const Pose&, std::size_t, std::vector<Violation>&) { return s + 1; }
};

struct bridge_without_state_type {
  int initial_state() { return 0; }
  basic_simulation_report<int> run(const Plan&) { return {}; }
};

struct bridge_with_wrong_step {
  using state_type = int;
  int initial_state() { return 0; }
  int step(const int& s) { return s; }
  basic_simulation_report<int> run(const Plan&) { return {}; }
};

} // namespace

static_assert(Simulator<SymbolicSimulator>, "the reference simulator is a Simulator");
static_assert(Simulator<engine_bridge>, "a minimal user type is a Simulator");
static_assert(!Simulator<bridge_without_run>, "a type without run is not a Simulator");
static_assert(!Simulator<bridge_without_state_type>, "a type without state_type is not a Simulator");
static_assert(!Simulator<bridge_with_wrong_step>, "a type whose step takes no tuple is not a Simulator");

TEST_CASE("simulator: simulate runs any Simulator, the reference one and a user bridge") {
  engine_bridge bridge;
  const Plan p = plan("x", {at(op::counter, {tuple(idle(), idle()), tuple(idle(), idle())})});
  const auto r = simulate(bridge, p);
  CHECK(r.final_state.tick == 2);
  CHECK(r.ok());

  kitchen_fixture k;
  const SimulationReport ok = simulate(k.sim, plan("heat a lunch box", {grab_lunch_box(), heat_in_microwave()}));
  CHECK(ok.ok());
}

// ---------------------------------------------------------------------------------------------
// A whole plan

TEST_CASE_FIXTURE(kitchen_fixture, "simulator: heating a lunch box with a valid plan meets the goal") {
  const SimulationReport r = sim.run(plan("Heat a lunch box", {grab_lunch_box(), heat_in_microwave()}));
  INFO(all_messages(r.violations));
  CHECK(r.violations.empty());
  CHECK(r.goal_judged);
  CHECK(r.goal_met);
  CHECK(r.ok());
  CHECK(r.tuples == 5);
  CHECK(value(r.final_state, "lunch_box", "temperature") == "hot");
  CHECK(value(r.final_state, "microwave", "power") == "on");
  CHECK(value(r.final_state, "microwave", "door") == "closed");
  CHECK(relation(r.final_state, "lunch_box", "microwave") == Relation::in);
  CHECK(r.final_state.hands().is_free(Hand::right));
  // The box's gripped point landed on the interior point.
  CHECK(sim.position(r.final_state, ip::lunch_box)->isApprox(ws.scene.find_interaction_point(ip::mw_interior)->position));
}

TEST_CASE_FIXTURE(kitchen_fixture, "simulator: the plan's task is found by alias; an unknown task is not judged") {
  const Plan p = plan("warm up the lunch box", {grab_lunch_box(), heat_in_microwave()});
  CHECK(sim.run(p).goal_met);
  const SimulationReport r = sim.run(plan("juggle", {grab_lunch_box()}));
  CHECK_FALSE(r.goal_judged);
  CHECK_FALSE(r.goal_met);
  CHECK(r.violations.empty());
}

// ---------------------------------------------------------------------------------------------
// precondition_unmet

TEST_CASE_FIXTURE(kitchen_fixture, "precondition_unmet: a put into a closed microwave is forbidden and does not happen") {
  const SimulationReport r =
      sim.run(plan("", {grab_lunch_box(), at(op::microwave, {tuple(act(P::put, ip::mw_interior), idle())})}));
  REQUIRE(codes(r.violations) == std::vector{ViolationCode::precondition_unmet});
  CHECK(r.violations[0].hand == Who::right);
  CHECK(r.violations[0].tuple == 1);
  CHECK(contains(r.violations[0].message, "putting into microwave needs \"microwave.door == open\""));
  // Nothing of it happened: the box is still in the right hand.
  CHECK(r.final_state.hands().holds(Hand::right, "lunch_box"));
  CHECK(relation(r.final_state, "lunch_box", "microwave") == Relation::none);

  const SimulationReport ok = sim.run(plan("", {grab_lunch_box(), at(op::microwave, {tuple(idle(), act(P::pull, ip::mw_handle)),
                                                                                     tuple(act(P::put, ip::mw_interior), idle())})}));
  CHECK(ok.violations.empty());
  CHECK(relation(ok.final_state, "lunch_box", "microwave") == Relation::in);
}

TEST_CASE_FIXTURE(kitchen_fixture, "precondition_unmet: an action's requires are judged before the tuple") {
  // Pushing a closed door: the table says push needs the door open.
  const SimulationReport r = sim.run(plan("", {at(op::microwave, {tuple(idle(), act(P::push, ip::mw_handle))})}));
  REQUIRE(codes(r.violations) == std::vector{ViolationCode::precondition_unmet});
  CHECK(r.violations[0].hand == Who::left);
  CHECK(contains(r.violations[0].message, "\"microwave.door == open\" does not hold"));
  CHECK(value(r.final_state, "microwave", "door") == "closed");
}

TEST_CASE_FIXTURE(kitchen_fixture, "precondition_unmet: pouring from an empty cup") {
  const SimulationReport r = sim.run(plan("water the flower", {at(op::counter, {tuple(idle(), act(P::grasp, ip::cup))}),
                                                               at(op::plant, {tuple(idle(), act(P::pour, ip::flower_pot))})}));
  REQUIRE(codes(r.violations) == std::vector{ViolationCode::precondition_unmet, ViolationCode::goal_unmet});
  CHECK(r.violations[0].hand == Who::left);
  CHECK(contains(r.violations[0].message, "cup is empty"));
  CHECK(value(r.final_state, "flower_pot", "watered") == "none");

  const SimulationReport ok =
      sim.run(plan("water the flower", {at(op::counter, {tuple(idle(), act(P::grasp, ip::watering_can))}),
                                        at(op::plant, {tuple(idle(), act(P::pour, ip::flower_pot))})}));
  INFO(all_messages(ok.violations));
  CHECK(ok.ok());
  CHECK(value(ok.final_state, "flower_pot", "contains") == "water");
  CHECK(value(ok.final_state, "watering_can", "contains") == "water"); // it keeps its contents
}

TEST_CASE_FIXTURE(kitchen_fixture, "precondition_unmet: grasping an item inside a closed fridge") {
  const SimulationReport r = sim.run(plan("get the milk", {at(op::fridge, {tuple(act(P::grasp, ip::milk), idle())})}));
  REQUIRE(codes(r.violations) == std::vector{ViolationCode::precondition_unmet, ViolationCode::goal_unmet});
  CHECK(contains(r.violations[0].message, "milk is in fridge, which is reachable only when \"self.door == open\""));
  CHECK(r.final_state.hands().is_free(Hand::right));
  CHECK(relation(r.final_state, "milk", "fridge") == Relation::in);

  const SimulationReport ok = sim.run(plan(
      "get the milk", {at(op::fridge, {tuple(idle(), act(P::pull, ip::fridge_handle)), tuple(act(P::grasp, ip::milk), idle()),
                                       tuple(idle(), act(P::push, ip::fridge_handle))})}));
  INFO(all_messages(ok.violations));
  CHECK(ok.ok());
  CHECK(relation(ok.final_state, "milk", "fridge") == Relation::none);
  CHECK(ok.final_state.hands().holds(Hand::right, "milk"));
}

// ---------------------------------------------------------------------------------------------
// World mobility through the core codes

TEST_CASE_FIXTURE(kitchen_fixture, "fixed_object: the world's mobility judges a grasp the descriptor allows") {
  const Plan p = plan("", {at(op::sink, {tuple(act(P::grasp, ip::faucet), idle())})});
  // The descriptor affords grasp and says nothing of fixing: the core rules alone allow it.
  CHECK(check_plan(ws.scene, p).empty());
  const SimulationReport r = sim.run(p);
  REQUIRE(codes(r.violations) == std::vector{ViolationCode::fixed_object});
  CHECK(r.violations[0].hand == Who::right);
  CHECK(r.final_state.hands().is_free(Hand::right));

  const SimulationReport ok = sim.run(plan("", {at(op::sink, {tuple(act(P::rotate, ip::faucet), idle())})}));
  CHECK(ok.violations.empty());
}

TEST_CASE_FIXTURE(kitchen_fixture, "two_handed_required: the world's mobility judges a one-handed carry") {
  const Plan one = plan("carry the crate", {at(op::crate, {tuple(act(P::grasp, ip::crate_right), idle())})});
  CHECK(check_plan(ws.scene, one).empty());
  const SimulationReport r = sim.run(one);
  REQUIRE(codes(r.violations) == std::vector{ViolationCode::two_handed_required, ViolationCode::goal_unmet});
  CHECK(r.violations[0].hand == Who::both);

  const SimulationReport ok = sim.run(plan(
      "carry the crate", {at(op::crate, {tuple(act(P::grasp, ip::crate_right), act(P::grasp, ip::crate_left))})}));
  INFO(all_messages(ok.violations));
  CHECK(ok.ok());
}

// ---------------------------------------------------------------------------------------------
// conflict by interference

TEST_CASE_FIXTURE(kitchen_fixture, "conflict: putting inside while the other hand closes the door") {
  const SimulationReport r = sim.run(plan(
      "", {grab_lunch_box(), at(op::microwave, {tuple(idle(), act(P::pull, ip::mw_handle)),
                                                tuple(act(P::put, ip::mw_interior), act(P::push, ip::mw_handle))})}));
  REQUIRE(codes(r.violations) == std::vector{ViolationCode::conflict});
  CHECK(r.violations[0].hand == Who::both);
  CHECK(r.violations[0].tuple == 2);
  CHECK(contains(r.violations[0].message, "\"microwave.door = closed\" changes microwave.door"));
  CHECK(contains(r.violations[0].message, "\"microwave.door == open\""));

  // The same two actions one after the other are fine.
  const SimulationReport ok = sim.run(plan(
      "", {grab_lunch_box(), at(op::microwave, {tuple(idle(), act(P::pull, ip::mw_handle)), tuple(act(P::put, ip::mw_interior), idle()),
                                                tuple(idle(), act(P::push, ip::mw_handle))})}));
  CHECK(ok.violations.empty());
}

TEST_CASE_FIXTURE(kitchen_fixture, "conflict: placing a cup on the spout while the other hand presses brew") {
  const SimulationReport r = sim.run(plan("make a coffee", {at(op::counter, {tuple(idle(), act(P::grasp, ip::cup))}),
                                                            at(op::coffee, {tuple(act(P::press, ip::brew), act(P::put, ip::spout))})}));
  REQUIRE(codes(r.violations) == std::vector{ViolationCode::conflict, ViolationCode::goal_unmet});
  CHECK(contains(r.violations[0].message, "what is in or on coffee_machine"));
}

TEST_CASE_FIXTURE(kitchen_fixture, "conflict: two hands assigning one key different values at once") {
  WorldSpec spec;
  spec.actions.push_back({ip::mw_handle, P::pull, {}, {{false, {}, {"microwave.power = off"}}}, std::nullopt});
  spec.actions.push_back({ip::mw_button, P::press, {}, {{false, {}, {"microwave.power = on"}}}, std::nullopt});
  SymbolicSimulator s(ws.scene, compile_world(spec, ws.scene, "<code>"));
  const SimulationReport r = s.run(plan("", {at(op::microwave, {tuple(act(P::press, ip::mw_button), act(P::pull, ip::mw_handle))})}));
  REQUIRE(codes(r.violations) == std::vector{ViolationCode::conflict});
  CHECK(contains(r.violations[0].message, "the hands set microwave.power differently"));

  // Hands acting on unrelated things in one tuple do not interfere.
  const SimulationReport ok = sim.run(plan("", {at(op::counter, {tuple(act(P::grasp, ip::lunch_box), act(P::grasp, ip::cup))})}));
  CHECK(ok.violations.empty());
}

// ---------------------------------------------------------------------------------------------
// Conditional effects, device triggers, each in

TEST_CASE_FIXTURE(kitchen_fixture, "conditional effects: a press with the door open is allowed and does nothing") {
  const SimulationReport r = sim.run(plan(
      "heat a lunch box", {grab_lunch_box(), at(op::microwave, {tuple(idle(), act(P::pull, ip::mw_handle)),
                                                                tuple(act(P::put, ip::mw_interior), idle()),
                                                                tuple(act(P::press, ip::mw_button), idle())})}));
  REQUIRE(codes(r.violations) == std::vector{ViolationCode::goal_unmet});
  CHECK(value(r.final_state, "microwave", "power") == "off");
  CHECK(value(r.final_state, "lunch_box", "temperature") == "cold");
}

TEST_CASE_FIXTURE(kitchen_fixture, "conditional effects: a press with the door closed and nothing inside does nothing") {
  const SimulationReport r = sim.run(plan("", {at(op::microwave, {tuple(act(P::press, ip::mw_button), idle())})}));
  CHECK(r.violations.empty());
  CHECK(value(r.final_state, "microwave", "power") == "off");
}

TEST_CASE_FIXTURE(kitchen_fixture, "conditional effects: with the door closed and the box inside the press heats it") {
  const SimulationReport r = sim.run(plan("heat a lunch box", {grab_lunch_box(), heat_in_microwave()}));
  CHECK(r.ok());
  CHECK(value(r.final_state, "lunch_box", "temperature") == "hot");
}

TEST_CASE_FIXTURE(kitchen_fixture, "each in: the effect reaches every object directly inside and nothing else") {
  WorldState s = sim.initial_state();
  s.set_placement(truth(), obj("lunch_box"), Relation::in, obj("microwave"), Vec3(5.3, 0.1, 0.1));
  s.set_placement(truth(), obj("cup"), Relation::in, obj("microwave"), Vec3(4.7, 0.1, 0.1));
  std::vector<Violation> out;
  const WorldState after = sim.step(s, tuple(act(P::press, ip::mw_button), idle()), stance(op::microwave), 0, out);
  CHECK(out.empty());
  CHECK(value(after, "lunch_box", "temperature") == "hot");
  CHECK(value(after, "cup", "temperature") == "hot");
  CHECK(value(after, "kettle", "temperature") == "none");
  CHECK(value(after, "milk", "temperature") == "cold"); // in the fridge, not in the microwave
}

TEST_CASE_FIXTURE(kitchen_fixture, "device triggers: the coffee machine fills a cup on its spout") {
  const SimulationReport r =
      sim.run(plan("make a coffee", {at(op::counter, {tuple(idle(), act(P::grasp, ip::cup))}),
                                     at(op::coffee, {tuple(idle(), act(P::put, ip::spout)), tuple(act(P::press, ip::brew), idle())})}));
  INFO(all_messages(r.violations));
  CHECK(r.ok());
  CHECK(relation(r.final_state, "cup", "coffee_machine") == Relation::on);
  CHECK(value(r.final_state, "cup", "contains") == "coffee");

  // Brewing with nothing on the spout fills nothing.
  const SimulationReport empty = sim.run(plan("make a coffee", {at(op::coffee, {tuple(act(P::press, ip::brew), idle())})}));
  CHECK(codes(empty.violations) == std::vector{ViolationCode::goal_unmet});
}

TEST_CASE_FIXTURE(kitchen_fixture, "liquids: pouring tea from a kettle into a cup the other hand holds") {
  const SimulationReport r = sim.run(plan(
      "pour a tea", {at(op::counter, {tuple(act(P::grasp, ip::kettle), act(P::grasp, ip::cup)), tuple(act(P::pour, ip::cup), idle())})}));
  INFO(all_messages(r.violations));
  CHECK(r.ok());
  CHECK(value(r.final_state, "cup", "contains") == "tea");
  CHECK(value(r.final_state, "kettle", "contains") == "tea");
}

// ---------------------------------------------------------------------------------------------
// goal_unmet

TEST_CASE_FIXTURE(kitchen_fixture, "goal_unmet: a plan that ends before the goal is reported at its last tuple") {
  const SimulationReport r = sim.run(plan("heat a lunch box", {grab_lunch_box(), at(op::microwave, {tuple(idle(), act(P::pull, ip::mw_handle))})}));
  REQUIRE(codes(r.violations) == std::vector{ViolationCode::goal_unmet});
  CHECK(r.violations[0].tuple == 1);
  CHECK(r.violations[0].hand == Who::both);
  CHECK(contains(r.violations[0].message, "\"heat a lunch box\": \"lunch_box.temperature == hot\" does not hold"));
  CHECK_FALSE(r.goal_met);
  CHECK(r.goal_judged);

  const SimulationReport empty = sim.run(plan("heat a lunch box", {}));
  REQUIRE(codes(empty.violations) == std::vector{ViolationCode::goal_unmet});
  CHECK(empty.violations[0].tuple == 0);
}

TEST_CASE_FIXTURE(kitchen_fixture, "goal_unmet: every failing goal condition is named") {
  const SimulationReport r = sim.run(plan("water the flower", {}));
  REQUIRE(r.violations.size() == 1);
  CHECK(contains(r.violations[0].message, "\"flower_pot.watered == yes\", \"flower_pot.contains == water\""));
}

// ---------------------------------------------------------------------------------------------
// The core rules inside the simulator

TEST_CASE_FIXTURE(kitchen_fixture, "simulator: the core rules are reported first, then the world's, in one tuple") {
  // Right hand grasps the milk in the closed fridge from the counter: out of reach, and forbidden.
  const SimulationReport r = sim.run(plan("", {at(op::counter, {tuple(act(P::grasp, ip::milk), idle())})}));
  CHECK(codes(r.violations) == std::vector{ViolationCode::out_of_reach, ViolationCode::precondition_unmet});
  const SimulationReport u = sim.run(plan("", {at(99, {tuple(act(P::grasp, ip::lunch_box), idle())})}));
  REQUIRE_FALSE(u.violations.empty());
  CHECK(u.violations[0].code == ViolationCode::unknown_point);
}

TEST_CASE_FIXTURE(kitchen_fixture, "simulator: a run may stop at the first tuple with a violation") {
  const Plan p = plan("heat a lunch box", {at(op::microwave, {tuple(idle(), act(P::push, ip::mw_handle)),
                                                              tuple(idle(), act(P::push, ip::mw_handle))})});
  const SimulationReport all = sim.run(p);
  CHECK(codes(all.violations) ==
        std::vector{ViolationCode::precondition_unmet, ViolationCode::precondition_unmet, ViolationCode::goal_unmet});
  RunOptions first;
  first.stop_at_first_violation = true;
  const SimulationReport one = sim.run(p, first);
  CHECK(codes(one.violations) == std::vector{ViolationCode::precondition_unmet});
  CHECK(one.stopped_early);
  CHECK(one.tuples == 1);
  CHECK_FALSE(one.goal_judged);
}

TEST_CASE_FIXTURE(kitchen_fixture, "simulator: a copy keeps its own scratch and gives the same results") {
  const Plan p = plan("heat a lunch box", {grab_lunch_box(), heat_in_microwave()});
  (void)sim.sample(sim.initial_state(), stance(op::counter));
  SymbolicSimulator copy = sim;
  SymbolicSimulator moved = std::move(copy);
  const auto& sample = moved.sample(moved.initial_state(), stance(op::counter));
  REQUIRE_FALSE(sample.empty());
  const auto& points = moved.scene_in(moved.initial_state()).interaction_points;
  const InteractionPoint* first = sample.front().point;
  CHECK(std::any_of(points.begin(), points.end(), [&](const InteractionPoint& q) { return &q == first; }));
  CHECK(moved.run(p).ok());
  CHECK(sim.run(p).ok());
  CHECK(truth().task_list().find("\"heat a lunch box\", \"make a coffee\"") == 0);
}

TEST_CASE("simulator: a world compiled for another scene is refused") {
  const io::WorldScene ws = io::load_world_scene(kitchen_path);
  Scene other = ws.scene;
  other.interaction_points.pop_back();
  CHECK_THROWS_AS(SymbolicSimulator(other, ws.truth), bimanual::error);
}

TEST_CASE("fixed_object: a world that declares an object movable overrides a wall-mounted descriptor") {
  Scene scene = io::load_scene(kitchen_path);
  scene.find_interaction_point(ip::cup)->descriptor.attributes.push_back("wall-mounted");
  const Plan p = plan("", {at(op::counter, {tuple(idle(), act(P::grasp, ip::cup))})});
  CHECK(codes(check_plan(scene, p)) == std::vector{ViolationCode::fixed_object});

  WorldSpec declared;
  declared.objects.push_back({"cup", Mobility::movable, {}, {}, std::nullopt});
  SymbolicSimulator movable(scene, compile_world(declared, scene, "<code>"));
  CHECK(movable.run(p).violations.empty());

  // Without an entry, the mobility comes from the descriptors.
  SymbolicSimulator derived(scene, compile_world(WorldSpec{}, scene, "<code>"));
  CHECK(derived.truth().object(*derived.truth().find_object("cup")).mobility == Mobility::fixed);
  CHECK(codes(derived.run(p).violations) == std::vector{ViolationCode::fixed_object});
}

TEST_CASE_FIXTURE(kitchen_fixture, "simulator: a put on a surface relates the object to it, a grasp ends that") {
  const SimulationReport r = sim.run(plan("", {at(op::counter, {tuple(act(P::grasp, ip::lunch_box), idle()),
                                                                tuple(act(P::put, ip::counter_top), idle())})}));
  CHECK(r.violations.empty());
  CHECK(relation(r.final_state, "lunch_box", "counter") == Relation::on);
  CHECK(sim.position(r.final_state, ip::lunch_box)->isApprox(ws.scene.find_interaction_point(ip::counter_top)->position));
  std::vector<Violation> out;
  const WorldState again = sim.step(r.final_state, tuple(idle(), act(P::grasp, ip::lunch_box)), stance(op::counter), 2, out);
  CHECK(out.empty());
  CHECK(relation(again, "lunch_box", "counter") == Relation::none);
  CHECK(again.hands().holds(Hand::left, "lunch_box"));
}
