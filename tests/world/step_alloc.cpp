// Proves that SymbolicSimulator::step allocates nothing for a valid tuple once its scratch buffers and the
// output state are warm: this file replaces the global allocation functions with counting ones (for the whole
// world test program; they only count, then defer to malloc).
#include <bimanual/io/world.hpp>
#include <bimanual/world/simulator.hpp>

#include <doctest/doctest.h>

#include <cstddef>
#include <cstdlib>
#include <new>
#include <string>
#include <vector>

#include "support/counting_new.hpp"


using namespace bimanual;
using P = Primitive;

namespace {

HandAction act(P p, point_id id) { return HandAction{p, id, ""}; }
BimanualTuple tuple(HandAction r, HandAction l) { return BimanualTuple{std::move(r), std::move(l)}; }

} // namespace

TEST_CASE("step allocates nothing on a valid tuple once warm") {
  const io::WorldScene ws = io::load_world_scene(std::string(BIMANUAL_SOURCE_DIR) + "/tests/data/world/kitchen.json");
  SymbolicSimulator sim(ws.scene, ws.truth);
  const auto stance = [&](point_id op) { return stance_at(*ws.scene.find_object_point(op), ws.scene.agent, ws.scene.body); };
  std::vector<Violation> out;
  // States to step from, built before counting starts.
  const WorldState s0 = sim.initial_state();
  const WorldState holding = sim.step(s0, tuple(act(P::grasp, 11), HandAction{}), stance(1), 0, out);
  const WorldState open = sim.step(holding, tuple(HandAction{}, act(P::pull, 21)), stance(2), 1, out);
  REQUIRE(out.empty());
  struct Case {
    const WorldState* from;
    point_id at;
    BimanualTuple tuple;
  };
  const std::vector<Case> cases = {
      {&s0, 1, tuple(act(P::grasp, 11), act(P::grasp, 12))},
      {&holding, 2, tuple(HandAction{}, act(P::pull, 21))},
      {&open, 2, tuple(act(P::put, 22), HandAction{})},
      {&s0, 2, tuple(act(P::press, 23), HandAction{})},
      {&s0, 5, tuple(act(P::grasp, 52), act(P::grasp, 51))},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    CAPTURE(i);
    const Case& c = cases[i];
    const Pose pose = stance(c.at);
    const Case& o = cases[(i + 1) % cases.size()]; // another state and stance: the scratch scene is patched again
    const Pose other_pose = stance(o.at);
    WorldState after, other_after;
    std::size_t n = 99, m = 99;
    const auto both = [&] {
      m = sim.step(*o.from, o.tuple, other_pose, i, [](const Violation&) {}, other_after);
      n = sim.step(*c.from, c.tuple, pose, i, [](const Violation&) {}, after);
    };
    for (int warm = 0; warm < 2; ++warm) both();
    REQUIRE(n == 0);
    REQUIRE(m == 0);
    const std::size_t allocations = allocations_during(both);
    CHECK(n == 0);
    CHECK(allocations == 0);
  }
}

TEST_CASE("the allocation counter sees a precondition_unmet message") {
  const io::WorldScene ws = io::load_world_scene(std::string(BIMANUAL_SOURCE_DIR) + "/tests/data/world/kitchen.json");
  SymbolicSimulator sim(ws.scene, ws.truth);
  const Pose pose = stance_at(*ws.scene.find_object_point(2), ws.scene.agent, ws.scene.body);
  WorldState after;
  const WorldState s0 = sim.initial_state();
  std::size_t n = 0;
  (void)sim.step(s0, tuple(HandAction{}, act(P::push, 21)), pose, 0, [](const Violation&) {}, after);
  const std::size_t allocations = allocations_during([&] {
    n = sim.step(s0, tuple(HandAction{}, act(P::push, 21)), pose, 0, [](const Violation&) {}, after);
  });
  CHECK(n == 1);
  CHECK(allocations > 0);
}
