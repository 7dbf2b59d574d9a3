// Example 2: the bimanual merge rule on the paper's lunch-box case. Object points 3 (a shelf) and 4 (a
// microwave) are far apart; the planner's three triplets become two subgoals, the "while holding" step
// bound to the grasp that established it.
#include <bimanual/graph/adjacency.hpp>
#include <bimanual/planning/subgoals.hpp>

#include <cstdio>
#include <vector>

int main() {
  using namespace bimanual;
  const std::vector<ObjectPoint> points{{3, "shelf with lunch boxes", Vec3(2, 0, 4), std::nullopt},
                                        {4, "microwave", Vec3(6, 0, 4), std::nullopt}};
  const adjacency_graph graph(points, 1.5);
  const std::vector<SubgoalTriplet> triplets{
      {3, "grab the lunch box", "grab an item with one hand"},
      {4, "open the microwave door while holding the lunch box", "open a hinged door while holding an item"},
      {4, "put the lunch box inside", "put an item into a container"}};
  const MergeResult merged = merge_subgoals(triplets, graph);
  for (const MergedSubgoal& s : merged.subgoals) {
    std::printf("at object point %lld: %s\n", static_cast<long long>(s.anchor), s.goal.c_str());
    for (const Continuity& c : s.continuity)
      std::printf("  keeps holding %s from step %zu\n", c.object.c_str(), c.grasp_step);
  }
  return merged.subgoals.size() == 2 ? 0 : 1;
}
