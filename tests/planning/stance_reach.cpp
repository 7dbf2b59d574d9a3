// The merge rule's reach predicate from sampling: adjacent object points are not always in each other's reach.
#include <bimanual/graph/adjacency.hpp>
#include <bimanual/io/scene.hpp>
#include <bimanual/planning/stance_reach.hpp>
#include <bimanual/planning/subgoals.hpp>

#include "support/rule_scenes.hpp"

#include <doctest/doctest.h>

#include <string>
#include <vector>

using namespace bimanual;

namespace {

Scene convenience_store() { return io::load_scene(std::string(BIMANUAL_SOURCE_DIR) + "/examples/scenes/convenience_store.json"); }

} // namespace

TEST_CASE("the shelf is adjacent to the microwave but its stance does not reach the microwave's interior") {
  const Scene s = convenience_store();
  const adjacency_graph graph(s.object_points, 1.5);
  REQUIRE(graph.adjacent(3, 4));
  const StanceReach reach(s);
  CHECK_FALSE(reach(3, 4));
  CHECK_FALSE(reach(4, 3));
  CHECK(reach(3, 3));
  CHECK(reach(4, 4));
  CHECK(reach.points_of(4) == std::vector<point_id>{41, 42, 43, 44, 45});
  CHECK(reach.points_of(3) == std::vector<point_id>{31, 32, 33, 34});
  CHECK_FALSE(reach(3, 99));
  CHECK(reach.points_of(99).empty());
}

TEST_CASE("with the stance reach, grabbing at the shelf and using the microwave stay two subgoals") {
  const Scene s = convenience_store();
  const adjacency_graph graph(s.object_points, 1.5);
  const std::vector<SubgoalTriplet> triplets{{3, "grab the lunch box", "grab an item with one hand"},
                                             {4, "press the microwave button", "press a button"}};
  // Adjacency alone would join them at one stance, from which the button is out of reach.
  const MergeResult by_adjacency = merge_subgoals(triplets, graph);
  REQUIRE(by_adjacency.subgoals.size() == 1);
  const MergeResult by_reach = merge_subgoals(triplets, graph, MergeOptions{}, TextDemands{}, StanceReach(s));
  CHECK(by_reach.subgoals.size() == 2);
}

TEST_CASE("points of one object point's stance reach each other") {
  const Scene s = bimanual::test::rules_scene();
  const StanceReach reach(s);
  CHECK_FALSE(reach(bimanual::test::op::table, bimanual::test::op::microwave));
  CHECK_FALSE(reach.points_of(bimanual::test::op::table).empty());
}
