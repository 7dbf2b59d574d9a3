// What world truth expresses, each with a plan that breaks it and one that passes, on the test household
// (tests/data/world/household.json): a door that opens vertically (lift), a drawer, a screw lid that needs the
// jar held, a knob that toggles, a fixed faucet that fills what is in the sink, a surface to place a
// two-handed box on.
#include <bimanual/io/world.hpp>
#include <bimanual/world/simulator.hpp>

#include <doctest/doctest.h>

#include <string>
#include <vector>

using namespace bimanual;
using P = Primitive;

namespace {

const std::string household_path = std::string(BIMANUAL_SOURCE_DIR) + "/tests/data/world/household.json";

HandAction act(P p, point_id id) { return HandAction{p, id, ""}; }
HandAction idle() { return HandAction{}; }
BimanualTuple tuple(HandAction r, HandAction l) { return BimanualTuple{std::move(r), std::move(l)}; }
Subgoal at(point_id object_point, std::vector<BimanualTuple> tuples) {
  return Subgoal{object_point, "subgoal", "", std::move(tuples)};
}
Plan plan(std::string task, std::vector<Subgoal> subgoals) { return Plan{"test_household", std::move(task), std::move(subgoals)}; }

std::vector<ViolationCode> codes(const std::vector<Violation>& vs) {
  std::vector<ViolationCode> out;
  for (const auto& v : vs) out.push_back(v.code);
  return out;
}

std::string all_messages(const std::vector<Violation>& vs) {
  std::string out;
  for (const auto& v : vs) out += std::string(to_string(v.code)) + ": " + v.message + "\n";
  return out;
}

struct household {
  io::WorldScene ws = io::load_world_scene(household_path);
  SymbolicSimulator sim{ws.scene, ws.truth};
  std::string value(const WorldState& s, const char* object, const char* key) const {
    const WorldTruth& w = sim.truth();
    const auto k = w.symbols().find_key(key);
    return k ? w.value_name(s.value(w, *w.find_object(object), *k)) : "none";
  }
};

} // namespace

TEST_CASE_FIXTURE(household, "household: a door that opens vertically is lifted, not pulled, and must be open to load") {
  const SimulationReport shut = sim.run(plan("bake on the tray", {at(1, {tuple(act(P::grasp, 103), idle()), tuple(act(P::put, 102), idle())})}));
  CHECK(codes(shut.violations) == std::vector{ViolationCode::precondition_unmet, ViolationCode::goal_unmet});
  const SimulationReport pulled = sim.run(plan("open the oven", {at(1, {tuple(idle(), act(P::pull, 101))})}));
  CHECK(codes(pulled.violations) == std::vector{ViolationCode::affordance_mismatch, ViolationCode::goal_unmet});

  const SimulationReport ok = sim.run(plan(
      "bake on the tray", {at(1, {tuple(act(P::grasp, 103), act(P::lift, 101)), tuple(act(P::put, 102), idle()),
                                  tuple(idle(), act(P::push, 101))})}));
  INFO(all_messages(ok.violations));
  CHECK(ok.ok());
}

TEST_CASE_FIXTURE(household, "household: a spoon in a closed drawer is reached after pulling the drawer open") {
  const SimulationReport closed = sim.run(plan("take a spoon", {at(2, {tuple(act(P::grasp, 202), idle())})}));
  CHECK(codes(closed.violations) == std::vector{ViolationCode::precondition_unmet, ViolationCode::goal_unmet});
  const SimulationReport ok = sim.run(plan("take a spoon", {at(2, {tuple(idle(), act(P::pull, 201)), tuple(act(P::grasp, 202), idle())})}));
  INFO(all_messages(ok.violations));
  CHECK(ok.ok());
  CHECK(value(ok.final_state, "drawer", "position") == "open");
}

TEST_CASE_FIXTURE(household, "household: a screw lid turns only while a hand holds the jar, then the cookie is reachable") {
  const SimulationReport loose = sim.run(plan("take a cookie", {at(3, {tuple(idle(), act(P::rotate, 301))})}));
  CHECK(codes(loose.violations) == std::vector{ViolationCode::precondition_unmet, ViolationCode::goal_unmet});
  CHECK(value(loose.final_state, "jar", "lid") == "closed");

  const SimulationReport ok = sim.run(plan(
      "take a cookie", {at(3, {tuple(act(P::grasp, 302), idle()), tuple(idle(), act(P::rotate, 301)), tuple(idle(), act(P::grasp, 303))})}));
  INFO(all_messages(ok.violations));
  CHECK(ok.ok());
  // Grasping the jar and turning its lid in one tuple: the lid needs the jar held before the tuple.
  const SimulationReport together = sim.run(plan("take a cookie", {at(3, {tuple(act(P::grasp, 302), act(P::rotate, 301))})}));
  CHECK(codes(together.violations).front() == ViolationCode::precondition_unmet);
}

TEST_CASE_FIXTURE(household, "household: a knob toggles, its two effects both judged before the tuple") {
  const SimulationReport once = sim.run(plan("turn on the stove", {at(4, {tuple(act(P::rotate, 401), idle())})}));
  CHECK(once.ok());
  const SimulationReport twice =
      sim.run(plan("turn on the stove", {at(4, {tuple(act(P::rotate, 401), idle()), tuple(act(P::rotate, 401), idle())})}));
  CHECK(codes(twice.violations) == std::vector{ViolationCode::goal_unmet});
  CHECK(value(twice.final_state, "stove", "heat") == "off");
}

TEST_CASE_FIXTURE(household, "household: a fixed faucet is turned, not taken, and fills what is in the sink") {
  const SimulationReport taken = sim.run(plan("", {at(5, {tuple(idle(), act(P::grasp, 501))})}));
  CHECK(codes(taken.violations) == std::vector{ViolationCode::fixed_object});
  // Water with the pot still in hand fills nothing.
  const SimulationReport held = sim.run(plan("fill the pot", {at(5, {tuple(act(P::grasp, 503), idle()), tuple(idle(), act(P::rotate, 501))})}));
  CHECK(codes(held.violations) == std::vector{ViolationCode::goal_unmet});
  const SimulationReport ok = sim.run(plan(
      "fill the pot", {at(5, {tuple(act(P::grasp, 503), idle()), tuple(act(P::put, 502), idle()), tuple(idle(), act(P::rotate, 501))})}));
  INFO(all_messages(ok.violations));
  CHECK(ok.ok());
}

TEST_CASE_FIXTURE(household, "household: a two-handed box is put on a surface with both hands") {
  const SimulationReport one = sim.run(plan("put the box on the table", {at(6, {tuple(act(P::grasp, 602), idle()), tuple(act(P::put, 601), idle())})}));
  CHECK(codes(one.violations).front() == ViolationCode::two_handed_required);
  const SimulationReport ok = sim.run(plan(
      "put the box on the table", {at(6, {tuple(act(P::grasp, 602), act(P::grasp, 603)), tuple(act(P::put, 601), act(P::put, 601))})}));
  INFO(all_messages(ok.violations));
  CHECK(ok.ok());
  CHECK(ok.final_state.hands().is_free(Hand::right));
  CHECK(ok.final_state.hands().is_free(Hand::left));
}

TEST_CASE("household: a lift the world defines on a fixed object is an articulation; a grasp of it is still fixed_object") {
  io::WorldScene ws = io::load_world_scene(household_path);
  ws.scene.find_interaction_point(101)->descriptor.affordances.insert(P::grasp); // the oven handle
  ws.scene.find_interaction_point(401)->descriptor.affordances.insert(P::lift);  // the stove knob: no lift rule
  SymbolicSimulator sim(ws.scene, ws.truth);
  const SimulationReport grasp = sim.run(plan("", {at(1, {tuple(idle(), act(P::grasp, 101))})}));
  CHECK(codes(grasp.violations) == std::vector{ViolationCode::fixed_object});
  CHECK(grasp.final_state.hands().is_free(Hand::left));
  const SimulationReport lift = sim.run(plan("", {at(1, {tuple(idle(), act(P::lift, 101))})}));
  CHECK(lift.violations.empty());
  const SimulationReport knob = sim.run(plan("", {at(4, {tuple(act(P::lift, 401), idle())})}));
  CHECK(codes(knob.violations) == std::vector{ViolationCode::fixed_object});
}
