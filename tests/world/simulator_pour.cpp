// Pouring aims at where the receiver is: the other hand may not move the receiver in the same tuple.
#include <bimanual/world/simulator.hpp>

#include "support/example_scenes.hpp"

#include <doctest/doctest.h>

#include <algorithm>

using namespace bimanual;
using namespace bimanual::test;

namespace {

HandAction act(Primitive p, point_id at) { return HandAction{p, at, {}}; }
HandAction idle() { return HandAction{}; }

/// The cafe: take the teapot (11, right) and the cup (12, left) at the counter (1), then at the table (4)
/// pour into the cup (13) and put the cup down (41), in one tuple or in two.
Plan serve(bool same_tuple) {
  Plan p;
  p.scene = "cafe";
  p.task = "serve a cup of tea";
  p.subgoals.push_back(Subgoal{1, "take the teapot and the cup", "", {{act(Primitive::grasp, 11), act(Primitive::grasp, 12)}}});
  Subgoal at_table{4, "pour and put the cup down", "", {}};
  if (same_tuple) {
    at_table.tuples.push_back({act(Primitive::pour, 13), act(Primitive::put, 41)});
  } else {
    at_table.tuples.push_back({act(Primitive::pour, 13), idle()});
    at_table.tuples.push_back({idle(), act(Primitive::put, 41)});
  }
  p.subgoals.push_back(at_table);
  return p;
}

bool has_conflict(const SimulationReport& r) {
  return std::any_of(r.violations.begin(), r.violations.end(),
                     [](const Violation& v) { return v.code == ViolationCode::conflict; });
}

} // namespace

TEST_CASE("pouring into a cup while the other hand puts that cup down is a conflict") {
  const example_scene cafe = load_example_scene("cafe");
  SymbolicSimulator sim(cafe.scene, cafe.truth);
  const SimulationReport r = sim.run(serve(true), nullptr);
  REQUIRE(has_conflict(r));
  const auto v = std::find_if(r.violations.begin(), r.violations.end(),
                              [](const Violation& x) { return x.code == ViolationCode::conflict; });
  CHECK(v->tuple == 1);
  CHECK(v->message.find("its pour") != std::string::npos);
}

TEST_CASE("pouring into a held cup, then putting it down in the next tuple, is valid") {
  const example_scene cafe = load_example_scene("cafe");
  SymbolicSimulator sim(cafe.scene, cafe.truth);
  const SimulationReport r = sim.run(serve(false), nullptr);
  CHECK_MESSAGE(r.violations.empty(), (r.violations.empty() ? "" : r.violations.front().message));
}
