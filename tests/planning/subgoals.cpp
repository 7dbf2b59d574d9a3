// The bimanual merge rule and "while holding [A]" continuity (include/bimanual/planning/subgoals.hpp).
#include <bimanual/planning/subgoals.hpp>

#include <doctest/doctest.h>

#include "support/require.hpp"

#include <optional>
#include <utility>
#include <vector>

using namespace bimanual;

namespace {

/// A small adjacency relation given as an undirected edge list.
struct EdgeList {
  std::vector<std::pair<point_id, point_id>> edges;
  [[nodiscard]] bool adjacent(point_id a, point_id b) const noexcept {
    for (const auto& [x, y] : edges)
      if ((x == a && y == b) || (x == b && y == a)) return true;
    return false;
  }
};

/// A type that stores neighbours but offers no `adjacent`.
struct NoAdjacent {
  std::vector<point_id> neighbours;
  [[nodiscard]] bool linked(point_id, point_id) const noexcept { return false; }
};

/// A demand provider without the call operator.
struct NotAProvider {};

/// A reach predicate that takes the wrong arguments.
struct WrongReach {
  bool operator()(const char*) const { return true; }
};

} // namespace

static_assert(PointAdjacency<EdgeList>, "an edge list with adjacent() is an adjacency");
static_assert(!PointAdjacency<NoAdjacent>, "a type without adjacent() must not satisfy PointAdjacency");
static_assert(!PointAdjacency<int>, "int is not an adjacency");
static_assert(DemandProvider<TextDemands>, "the text analysis is a demand provider");
static_assert(!DemandProvider<NotAProvider>, "a type without operator() is not a demand provider");
static_assert(ReachPredicate<bool (*)(point_id, point_id)>, "a function of two points is a reach predicate");
static_assert(!ReachPredicate<WrongReach>, "a predicate over other arguments is not a reach predicate");

TEST_CASE("grasp the cup and press the machine button at adjacent points merge into one bimanual subgoal") {
  const EdgeList adj{{{1, 2}}};
  const std::vector<SubgoalTriplet> triplets{{1, "grasp the cup", "grab an item with one hand"},
                                             {2, "press the machine button", "press a button"}};
  const MergeResult r = merge_subgoals(triplets, adj);
  BIMANUAL_TEST_REQUIRE(r.subgoals.size() == 1);
  const MergedSubgoal& m = r.subgoals[0];
  CHECK(m.anchor == 1);  // adjacent to both, listed first
  CHECK(m.object_points == std::vector<point_id>{1, 2});
  CHECK(m.sources == std::vector<std::size_t>{0, 1});
  CHECK(m.joins == std::vector<JoinKind>{JoinKind::first, JoinKind::parallel});
  CHECK(m.goal == "grasp the cup and press the machine button");
  CHECK(m.skill == "grab an item with one hand and press a button");
  CHECK(m.held_before.empty());
  BIMANUAL_TEST_REQUIRE(m.held_after.size() == 1);
  CHECK(m.held_after[0].object == "cup");
  CHECK(m.held_after[0].grasp_step == std::optional<std::size_t>{0});
  BIMANUAL_TEST_REQUIRE(r.decisions.size() == 1);
  CHECK(r.decisions[0].reason == MergeReason::merged_parallel);
  CHECK(r.unresolved_continuity.empty());
  const std::vector<Subgoal> plan = to_subgoals(r);
  BIMANUAL_TEST_REQUIRE(plan.size() == 1);
  CHECK(plan[0].object_point == 1);
  CHECK(plan[0].goal == m.goal);
  CHECK(plan[0].tuples.empty());
}

TEST_CASE("the merged subgoal is anchored at the point whose stance reaches every member") {
  const EdgeList adj{{{1, 2}}};
  const std::vector<SubgoalTriplet> triplets{{1, "grasp the cup", ""}, {2, "press the machine button", ""}};
  // from the machine's stance the cup is within reach, but not the other way round
  auto machine_reaches_cup = [](point_id anchor, point_id other) { return anchor == 2 && other == 1; };
  const MergeResult r = merge_subgoals(triplets, adj, {}, TextDemands{}, machine_reaches_cup);
  BIMANUAL_TEST_REQUIRE(r.subgoals.size() == 1);
  CHECK(r.subgoals[0].anchor == 2);
  CHECK(to_subgoal(r.subgoals[0]).object_point == 2);

  auto nothing_reaches = [](point_id, point_id) { return false; };
  const MergeResult apart = merge_subgoals(triplets, adj, {}, TextDemands{}, nothing_reaches);
  CHECK(apart.subgoals.size() == 2);
  CHECK(apart.decisions[0].reason == MergeReason::no_joint_reach);
}

TEST_CASE("grab the lunch box, then open the microwave and put it inside: continuity binds to the grasp") {
  const EdgeList adj{{{4, 5}}};  // the shelf (3) is not adjacent to the microwave (4)
  const std::vector<SubgoalTriplet> triplets{
      {3, "grab the lunch box", "grab an item with one hand"},
      {4, "open the microwave door while holding the lunch box", "open a hinged door while holding an item"},
      {4, "put the lunch box inside", "place an item inside"}};
  const MergeResult r = merge_subgoals(triplets, adj);
  BIMANUAL_TEST_REQUIRE(r.subgoals.size() == 2);

  const MergedSubgoal& grab = r.subgoals[0];
  CHECK(grab.anchor == 3);
  CHECK(grab.goal == "grab the lunch box");
  CHECK(grab.sources == std::vector<std::size_t>{0});
  BIMANUAL_TEST_REQUIRE(grab.held_after.size() == 1);
  CHECK(grab.held_after[0].object == "lunch box");

  const MergedSubgoal& heat = r.subgoals[1];
  CHECK(heat.anchor == 4);
  CHECK(heat.goal == "open the microwave door and put the lunch box inside");
  CHECK(heat.sources == std::vector<std::size_t>{1, 2});
  CHECK(heat.joins == std::vector<JoinKind>{JoinKind::first, JoinKind::continuity});
  BIMANUAL_TEST_REQUIRE(heat.continuity.size() == 2);
  const Continuity& holding = heat.continuity[0];
  CHECK(holding.kind == ContinuityKind::while_holding);
  CHECK(holding.step == 1);
  CHECK(holding.object == "lunch box");
  CHECK(holding.grasp_step == std::optional<std::size_t>{0});
  CHECK(holding.grasp_subgoal == std::optional<std::size_t>{0});
  CHECK(holding.hands == 1);
  const Continuity& put = heat.continuity[1];
  CHECK(put.kind == ContinuityKind::uses_held);
  CHECK(put.step == 2);
  CHECK(put.grasp_step == std::optional<std::size_t>{0});
  BIMANUAL_TEST_REQUIRE(heat.held_before.size() == 1);
  CHECK(heat.held_before[0].object == "lunch box");
  CHECK(heat.held_after.empty());

  BIMANUAL_TEST_REQUIRE(r.decisions.size() == 2);
  CHECK(r.decisions[0].reason == MergeReason::not_adjacent);
  CHECK(r.decisions[1].reason == MergeReason::merged_continuity);
  CHECK(r.unresolved_continuity.empty());
}

TEST_CASE("a while-holding step merges back into the grasp step when their points are adjacent") {
  const EdgeList adj{{{3, 4}}};
  const std::vector<SubgoalTriplet> triplets{{3, "grab the lunch box", ""},
                                             {4, "open the microwave door while holding the lunch box", ""},
                                             {4, "put the lunch box inside", ""}};
  const MergeResult r = merge_subgoals(triplets, adj);
  BIMANUAL_TEST_REQUIRE(r.subgoals.size() == 1);
  const MergedSubgoal& m = r.subgoals[0];
  CHECK(m.anchor == 3);
  CHECK(m.goal == "grab the lunch box and open the microwave door and put the lunch box inside");
  CHECK(m.joins == std::vector<JoinKind>{JoinKind::first, JoinKind::continuity, JoinKind::continuity});
  BIMANUAL_TEST_REQUIRE(m.continuity.size() == 2);
  CHECK(m.continuity[0].grasp_subgoal == std::optional<std::size_t>{0});
  CHECK(m.held_after.empty());
}

TEST_CASE("a while-holding step merges back even when the step before it is elsewhere nearby") {
  // 1 and 2 adjacent, 2 and 3 not, 1 and 3 adjacent: the third step continues the grasp made at 1
  const EdgeList adj{{{1, 2}, {1, 3}}};
  const std::vector<SubgoalTriplet> triplets{{1, "grab the cup", ""},
                                             {2, "press the machine button", ""},
                                             {3, "open the lid while holding the cup", ""}};
  const MergeResult r = merge_subgoals(triplets, adj);
  BIMANUAL_TEST_REQUIRE(r.subgoals.size() == 1);
  CHECK(r.subgoals[0].anchor == 1);
  CHECK(r.decisions[1].reason == MergeReason::merged_continuity);
}

TEST_CASE("later steps at one point that all continue holding A merge together") {
  const EdgeList adj{};
  const std::vector<SubgoalTriplet> triplets{{3, "grab the lunch box", ""},
                                             {4, "open the microwave door while holding the lunch box", ""},
                                             {4, "press the start button while holding the lunch box", ""}};
  const MergeResult r = merge_subgoals(triplets, adj);
  BIMANUAL_TEST_REQUIRE(r.subgoals.size() == 2);
  CHECK(r.subgoals[1].goal == "open the microwave door and press the start button");
  CHECK(r.subgoals[1].joins == std::vector<JoinKind>{JoinKind::first, JoinKind::continuity});
  CHECK(r.subgoals[1].continuity.size() == 2);
}

TEST_CASE("independent steps do not run alongside each other when a held object leaves one hand") {
  // the same two actions as above, but without saying they continue the grasp: a parallelism claim
  const EdgeList adj{};
  const std::vector<SubgoalTriplet> triplets{{3, "grab the lunch box", ""},
                                             {4, "open the microwave door", ""},
                                             {4, "press the start button", ""}};
  const MergeResult r = merge_subgoals(triplets, adj);
  CHECK(r.subgoals.size() == 3);
  CHECK(r.decisions[1].reason == MergeReason::hands_exceeded);
}

TEST_CASE("must not merge: object points that are not adjacent") {
  const EdgeList adj{{{1, 2}}};
  const std::vector<SubgoalTriplet> triplets{{1, "grasp the cup", ""}, {7, "press the machine button", ""}};
  const MergeResult r = merge_subgoals(triplets, adj);
  BIMANUAL_TEST_REQUIRE(r.subgoals.size() == 2);
  CHECK(r.subgoals[0].anchor == 1);
  CHECK(r.subgoals[1].anchor == 7);
  CHECK(r.decisions[0].reason == MergeReason::not_adjacent);
  CHECK_FALSE(r.decisions[0].merged());
}

TEST_CASE("must not merge: both need the one free hand left while the right hand holds the box") {
  const EdgeList adj{{{5, 6}}};
  const std::vector<SubgoalTriplet> held{{1, "grab the box with the right hand", ""},
                                         {5, "grab the cup", ""},
                                         {6, "grab the bottle", ""}};
  const MergeResult r = merge_subgoals(held, adj);
  BIMANUAL_TEST_REQUIRE(r.subgoals.size() == 3);
  CHECK(r.decisions[1].reason == MergeReason::hands_exceeded);
  BIMANUAL_TEST_REQUIRE(r.subgoals[1].held_before.size() == 1);
  CHECK(r.subgoals[1].held_before[0].object == "box");
  CHECK(r.subgoals[1].held_before[0].hand == std::optional<Hand>{Hand::right});

  // with both hands free the same two grasps merge
  const std::vector<SubgoalTriplet> free{{5, "grab the cup", ""}, {6, "grab the bottle", ""}};
  const MergeResult f = merge_subgoals(free, adj);
  BIMANUAL_TEST_REQUIRE(f.subgoals.size() == 1);
  CHECK(f.decisions[0].reason == MergeReason::merged_parallel);
}

TEST_CASE("must not merge: both subgoals need two hands") {
  const EdgeList adj{{{1, 2}}};
  const std::vector<SubgoalTriplet> triplets{{1, "carry the box with two hands", ""},
                                             {2, "lift the tray with both hands", ""}};
  const MergeResult r = merge_subgoals(triplets, adj);
  CHECK(r.subgoals.size() == 2);
  CHECK(r.decisions[0].reason == MergeReason::hands_exceeded);
}

TEST_CASE("must not merge: a two-handed grasp next to any other manipulation") {
  const EdgeList adj{{{1, 2}}};
  const std::vector<SubgoalTriplet> triplets{{1, "grab two bottles", ""}, {2, "press the machine button", ""}};
  const MergeResult r = merge_subgoals(triplets, adj);
  CHECK(r.subgoals.size() == 2);
  CHECK(r.decisions[0].reason == MergeReason::hands_exceeded);
}

TEST_CASE("must not merge: exclusive actions on the same object") {
  const EdgeList adj{{{1, 2}, {8, 9}}};
  SUBCASE("both grasp the same cup") {
    const std::vector<SubgoalTriplet> triplets{{1, "grab the cup", ""}, {2, "pick up the cup", ""}};
    const MergeResult r = merge_subgoals(triplets, adj);
    CHECK(r.subgoals.size() == 2);
    CHECK(r.decisions[0].reason == MergeReason::exclusive_object);
  }
  SUBCASE("one grasps what the other has just put down") {
    const std::vector<SubgoalTriplet> triplets{
        {5, "grab the cup", ""}, {8, "put the cup on the tray", ""}, {9, "grab the cup", ""}};
    const MergeResult r = merge_subgoals(triplets, adj);
    CHECK(r.subgoals.size() == 3);
    CHECK(r.decisions[1].reason == MergeReason::exclusive_object);
  }
  SUBCASE("both put down the same cup") {
    const std::vector<SubgoalTriplet> triplets{
        {5, "grab the cup", ""}, {8, "put the cup on the tray", ""}, {9, "place the cup in the sink", ""}};
    const MergeResult r = merge_subgoals(triplets, adj);
    CHECK(r.decisions[1].reason == MergeReason::exclusive_object);
  }
}

TEST_CASE("two new instances of one kind are not the same object: grab a bottle and another bottle merge") {
  const EdgeList adj{{{1, 2}}};
  const std::vector<SubgoalTriplet> triplets{{1, "grab a bottle of coke", ""}, {2, "grab another bottle of coke", ""}};
  const MergeResult r = merge_subgoals(triplets, adj);
  BIMANUAL_TEST_REQUIRE(r.subgoals.size() == 1);
  CHECK(r.subgoals[0].joins[1] == JoinKind::parallel);
  CHECK(r.subgoals[0].held_after.size() == 2);
}

TEST_CASE("putting into a container after opening it is sequential and shares the stance") {
  const EdgeList adj{{{4, 5}}};
  const std::vector<SubgoalTriplet> triplets{{3, "grab the lunch box", ""},
                                             {4, "open the microwave door", ""},
                                             {5, "put the lunch box inside the microwave", ""}};
  const MergeResult r = merge_subgoals(triplets, adj);
  BIMANUAL_TEST_REQUIRE(r.subgoals.size() == 2);
  CHECK(r.decisions[1].reason == MergeReason::merged_sequential);
  CHECK(r.subgoals[1].joins == std::vector<JoinKind>{JoinKind::first, JoinKind::sequential});
  CHECK(r.subgoals[1].goal == "open the microwave door and put the lunch box inside the microwave");
}

TEST_CASE("must not merge: a step that needs the next step's result first") {
  const EdgeList adj{{{4, 5}}};
  const std::vector<SubgoalTriplet> triplets{{3, "grab the lunch box", ""},
                                             {4, "put the lunch box in the microwave", ""},
                                             {5, "open the microwave", ""}};
  const MergeResult r = merge_subgoals(triplets, adj);
  CHECK(r.subgoals.size() == 3);
  CHECK(r.decisions[1].reason == MergeReason::order_conflict);
}

TEST_CASE("a while holding with no earlier grasp is reported unresolved") {
  const EdgeList adj{{{1, 2}}};
  const std::vector<SubgoalTriplet> triplets{{1, "open the door while holding the cup", ""}};
  const MergeResult r = merge_subgoals(triplets, adj);
  BIMANUAL_TEST_REQUIRE(r.unresolved_continuity.size() == 1);
  CHECK(r.unresolved_continuity[0] == UnresolvedContinuity{0, "cup"});
  CHECK(r.subgoals[0].continuity.empty());
}

TEST_CASE("a while holding after the object was put down is reported unresolved") {
  const EdgeList adj{};
  const std::vector<SubgoalTriplet> triplets{{1, "grab the cup", ""},
                                             {2, "put the cup on the tray", ""},
                                             {3, "press the button while holding the cup", ""}};
  const MergeResult r = merge_subgoals(triplets, adj);
  BIMANUAL_TEST_REQUIRE(r.unresolved_continuity.size() == 1);
  CHECK(r.unresolved_continuity[0].step == 2);
  CHECK(r.unresolved_continuity[0].object == "cup");
}

TEST_CASE("a while holding binds to the most recent grasp of that object, a placeholder to the latest grasp") {
  const EdgeList adj{};
  const std::vector<SubgoalTriplet> triplets{{1, "grab the lunch box", ""},
                                             {2, "grab the cup", ""},
                                             {3, "open the door while holding the box", ""},
                                             {4, "press the button", "press a button while holding an item"}};
  const MergeResult r = merge_subgoals(triplets, adj);
  BIMANUAL_TEST_REQUIRE(r.subgoals.size() == 4);
  BIMANUAL_TEST_REQUIRE(r.subgoals[2].continuity.size() == 1);
  CHECK(r.subgoals[2].continuity[0].object == "lunch box");
  CHECK(r.subgoals[2].continuity[0].grasp_step == std::optional<std::size_t>{0});
  BIMANUAL_TEST_REQUIRE(r.subgoals[3].continuity.size() == 1);
  CHECK(r.subgoals[3].continuity[0].object == "cup");
  CHECK(r.subgoals[3].continuity[0].grasp_step == std::optional<std::size_t>{1});
  BIMANUAL_TEST_REQUIRE(r.demands[2].holding.has_value());
  CHECK(r.demands[2].holding->name == "lunch box");  // resolved to the grasp's name
}

TEST_CASE("the ablation switch disables merging and continuity") {
  const EdgeList adj{{{3, 4}, {1, 2}}};
  const std::vector<SubgoalTriplet> triplets{{3, "grab the lunch box", ""},
                                             {4, "open the microwave door while holding the lunch box", ""},
                                             {4, "put the lunch box inside", ""},
                                             {1, "grasp the cup", ""},
                                             {2, "press the machine button while holding the kettle", ""}};
  MergeOptions options;
  options.merging = false;
  const MergeResult r = merge_subgoals(triplets, adj, options);
  BIMANUAL_TEST_REQUIRE(r.subgoals.size() == triplets.size());
  for (std::size_t i = 0; i < triplets.size(); ++i) {
    CAPTURE(i);
    CHECK(r.subgoals[i].sources == std::vector<std::size_t>{i});
    CHECK(r.subgoals[i].anchor == triplets[i].object_point);
    CHECK(r.subgoals[i].goal == triplets[i].goal);
    CHECK(r.subgoals[i].continuity.empty());
  }
  CHECK(r.unresolved_continuity.empty());
  BIMANUAL_TEST_REQUIRE(r.decisions.size() == triplets.size() - 1);
  for (const MergeDecision& d : r.decisions) CHECK(d.reason == MergeReason::merging_disabled);

  // the same triplets with merging on: fewer subgoals, continuity bound, the kettle reported
  const MergeResult on = merge_subgoals(triplets, adj);
  CHECK(on.subgoals.size() == 2);
  CHECK(on.unresolved_continuity == std::vector<UnresolvedContinuity>{{4, "kettle"}});
}

TEST_CASE("a demand provider replaces the text analysis, an empty answer falls back to it") {
  const EdgeList adj{{{1, 2}}};
  const std::vector<SubgoalTriplet> triplets{{1, "grasp the cup", "grab an item with one hand"},
                                             {2, "press the machine button", "press a button with both hands"}};
  // a canonical skill with bimanual coordination says the button takes both hands; the text says so too
  const MergeResult text = merge_subgoals(triplets, adj);
  CHECK(text.decisions[0].reason == MergeReason::hands_exceeded);

  // the caller's retrieved skill says the press is one-handed: supply that demand directly
  auto from_skills = [](const SubgoalTriplet& t) -> std::optional<HandDemand> {
    if (t.object_point != 2) return std::nullopt;
    HandDemand d;
    d.hands = 1;
    d.actions.push_back(ObjectAction{HandEffect::uses, "press", ObjectMention{"machine button"}, false, {}, {}, {}});
    return d;
  };
  const MergeResult supplied = merge_subgoals(triplets, adj, {}, from_skills);
  BIMANUAL_TEST_REQUIRE(supplied.subgoals.size() == 1);
  CHECK(supplied.decisions[0].reason == MergeReason::merged_parallel);
  CHECK(supplied.demands[1].hands == 1);
  CHECK(supplied.demands[0] == analyze_hand_demand(triplets[0]));
}

TEST_CASE("objects held from the start occupy hands and can be continued") {
  const EdgeList adj{{{1, 2}}};
  MergeOptions options;
  options.initially_held.push_back(HeldObject{"tray", 2, std::nullopt, std::nullopt});
  const std::vector<SubgoalTriplet> triplets{{1, "grasp the cup", ""}, {2, "press the machine button", ""}};
  const MergeResult full = merge_subgoals(triplets, adj, options);
  CHECK(full.decisions[0].reason == MergeReason::hands_exceeded);

  options.initially_held = {HeldObject{"kettle", 1, Hand::left, std::nullopt}};
  const std::vector<SubgoalTriplet> pour{{1, "open the lid of the teapot while holding the kettle", ""},
                                         {1, "pour the water into the teapot", ""}};
  const MergeResult r = merge_subgoals(pour, adj, options);
  BIMANUAL_TEST_REQUIRE(r.subgoals.size() == 1);
  BIMANUAL_TEST_REQUIRE(!r.subgoals[0].continuity.empty());
  const Continuity& c = r.subgoals[0].continuity[0];
  CHECK(c.object == "kettle");
  CHECK_FALSE(c.grasp_step.has_value());
  CHECK(c.hand == std::optional<Hand>{Hand::left});
}

TEST_CASE("acting with a held tool continues its grasp") {
  const EdgeList adj{{{1, 2}}};
  const std::vector<SubgoalTriplet> triplets{{1, "pick up the watering can", ""},
                                             {2, "water the flower with the watering can", ""}};
  const MergeResult r = merge_subgoals(triplets, adj);
  BIMANUAL_TEST_REQUIRE(r.subgoals.size() == 1);
  CHECK(r.subgoals[0].joins[1] == JoinKind::continuity);
  BIMANUAL_TEST_REQUIRE(r.subgoals[0].continuity.size() == 1);
  CHECK(r.subgoals[0].continuity[0].kind == ContinuityKind::uses_held);
  CHECK(r.subgoals[0].continuity[0].object == "watering can");
}

TEST_CASE("an empty triplet list gives an empty result") {
  const EdgeList adj{};
  const MergeResult r = merge_subgoals(std::vector<SubgoalTriplet>{}, adj);
  CHECK(r.subgoals.empty());
  CHECK(r.decisions.empty());
  CHECK(r.subgoal_of(0) == MergeResult::npos);
}

TEST_CASE("subgoal_of finds the merged subgoal of each triplet") {
  const EdgeList adj{{{1, 2}}};
  const std::vector<SubgoalTriplet> triplets{
      {1, "grasp the cup", ""}, {2, "press the machine button", ""}, {9, "walk to the door", ""}};
  const MergeResult r = merge_subgoals(triplets, adj);
  CHECK(r.subgoal_of(0) == 0);
  CHECK(r.subgoal_of(1) == 0);
  CHECK(r.subgoal_of(2) == 1);
  CHECK(r.subgoal_of(3) == MergeResult::npos);
}
