// Example 1: load a scene and a plan, and check the plan with the planner rules.
//   example_01_check_a_plan [scene.json plan.json]
#include <bimanual/error.hpp>
#include <bimanual/io/plan.hpp>
#include <bimanual/io/scene.hpp>
#include <bimanual/planning/check.hpp>

#include <cstdio>
#include <string>

int main(int argc, char** argv) {
  const std::string dir = BIMANUAL_SOURCE_DIR;
  const std::string scene_file = argc > 2 ? argv[1] : dir + "/examples/scenes/convenience_store.json";
  const std::string plan_file = argc > 2 ? argv[2] : dir + "/examples/plans/bad/zone_violation.json";
  try {
    const bimanual::Scene scene = bimanual::io::load_scene(scene_file);
    const bimanual::Plan plan = bimanual::io::load_plan(plan_file);
    const auto violations = bimanual::check_plan(scene, plan);
    std::printf("%s: %zu tuples, %zu violations\n", plan_file.c_str(), plan.operations(), violations.size());
    for (const auto& v : violations)
      std::printf("  tuple %zu, %s hand: %s: %s\n", v.tuple, std::string(to_string(v.hand)).c_str(),
                  std::string(to_string(v.code)).c_str(), v.message.c_str());
    return violations.empty() ? 0 : 1;
  } catch (const bimanual::error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
}
