// The simulator agrees with the core checker: on a world that adds no rules, random plans (valid and not) get
// the same core violations, hand states and point positions from SymbolicSimulator::run / step as from
// planning/check's PlanWalk.
#include <bimanual/io/world.hpp>
#include <bimanual/planning/check.hpp>
#include <bimanual/world/simulator.hpp>

#include <doctest/doctest.h>

#include <random>
#include <string>
#include <vector>

using namespace bimanual;

namespace {

const std::string kitchen_path = std::string(BIMANUAL_SOURCE_DIR) + "/tests/data/world/kitchen.json";

/// A random plan over the scene's points (and one unknown id), pour left out (the world judges pours).
Plan random_plan(const Scene& scene, std::mt19937& rng, std::size_t subgoals, std::size_t tuples) {
  std::vector<point_id> points;
  for (const auto& p : scene.interaction_points) points.push_back(p.id);
  points.push_back(999);
  const std::vector<Primitive> actions{Primitive::idle, Primitive::grasp, Primitive::grasp, Primitive::release,
                                       Primitive::put,  Primitive::press, Primitive::push,  Primitive::pull,
                                       Primitive::lift, Primitive::rotate};
  std::uniform_int_distribution<std::size_t> pick_point(0, points.size() - 1);
  std::uniform_int_distribution<std::size_t> pick_action(0, actions.size() - 1);
  std::uniform_int_distribution<std::size_t> pick_op(0, scene.object_points.size());
  Plan plan;
  for (std::size_t i = 0; i < subgoals; ++i) {
    Subgoal sg;
    const std::size_t o = pick_op(rng);
    sg.object_point = o < scene.object_points.size() ? scene.object_points[o].id : 77;
    for (std::size_t j = 0; j < tuples; ++j) {
      BimanualTuple t;
      for (HandAction* a : {&t.right, &t.left}) {
        a->action = actions[pick_action(rng)];
        if (a->action != Primitive::idle && !(a->action == Primitive::release && pick_action(rng) < 3))
          a->point = points[pick_point(rng)];
      }
      sg.tuples.push_back(t);
    }
    plan.subgoals.push_back(std::move(sg));
  }
  return plan;
}

/// Drops the world's own codes, leaving what the core rules report.
std::vector<Violation> core_only(std::vector<Violation> vs) {
  std::erase_if(vs, [](const Violation& v) {
    return v.code == ViolationCode::precondition_unmet || v.code == ViolationCode::goal_unmet;
  });
  return vs;
}

bool same(const std::vector<Violation>& a, const std::vector<Violation>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].tuple != b[i].tuple || a[i].hand != b[i].hand || a[i].code != b[i].code || a[i].message != b[i].message)
      return false;
  return true;
}

} // namespace

TEST_CASE("simulator walk: on a world without rules, random plans get the core checker's violations and states") {
  const Scene scene = io::load_scene(kitchen_path);
  SymbolicSimulator sim(scene, compile_world(WorldSpec{}, scene, "<none>"));
  std::mt19937 rng(20240611);
  std::size_t compared = 0, with_violations = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Plan plan = random_plan(scene, rng, 1 + static_cast<std::size_t>(trial % 4), 1 + static_cast<std::size_t>(trial % 5));
    const std::vector<Violation> core = check_plan(scene, plan);
    const SimulationReport r = sim.run(plan);
    INFO("trial " << trial);
    CHECK(same(core_only(r.violations), core));
    with_violations += core.empty() ? 0 : 1;

    // Step by step: hands and every point position agree with the core walk.
    PlanWalk walk(scene);
    WorldState s = sim.initial_state();
    std::vector<Violation> ignored;
    Pose pose = scene.agent;
    for (const Subgoal& sg : plan.subgoals) {
      if (const ObjectPoint* o = scene.find_object_point(sg.object_point)) pose = stance_at(*o, scene.agent, scene.body);
      for (const BimanualTuple& t : sg.tuples) s = sim.step(s, t, pose, 0, ignored);
      (void)walk.step(sg);
      CHECK(s.hands() == walk.hands());
      for (const auto& p : walk.scene().interaction_points) {
        const Vec3 mine = *sim.position(s, p.id);
        CHECK((mine - p.position).norm() < 1e-9);
      }
      ++compared;
    }
  }
  CHECK(compared > 200);
  CHECK(with_violations > 50); // the comparison covers plans that break rules, too
}
