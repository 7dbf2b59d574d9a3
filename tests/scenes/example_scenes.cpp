// The example scenes with world truth (examples/scenes/*.json) and their hand-made plans
// (examples/plans/world/<scene>__<task>.json): every scene loads with its world and navigation grid,
// every stance is walkable from the agent's start, every task has a plan that the reference simulator
// runs with no violation and its goal met, and no shorter prefix of that plan meets the goal.

#include <bimanual/core.hpp>
#include <bimanual/io/navigation.hpp>
#include <bimanual/io/plan.hpp>
#include <bimanual/io/world.hpp>
#include <bimanual/navigation.hpp>
#include <bimanual/world/simulator.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

using namespace bimanual;
namespace fs = std::filesystem;

namespace {

fs::path source() { return fs::path(BIMANUAL_SOURCE_DIR); }
fs::path scenes_dir() { return source() / "examples" / "scenes"; }
fs::path plans_dir() { return source() / "examples" / "plans" / "world"; }

// The scenes this suite is about, and the tasks each must offer.
const std::map<std::string, std::vector<std::string>>& expected_tasks() {
  static const std::map<std::string, std::vector<std::string>> tasks{
      {"yard", {"throw away a trash", "water a flower", "carry the crate to the potting table", "clean up the yard"}},
      {"store", {"buy two bottles of coke", "heat a lunch box"}},
      {"cafe", {"pour a tea", "make a coffee", "serve a cup of tea"}},
      {"kitchen", {"open the jar", "put the spoon in the drawer"}},
      {"workshop", {"put the battery in the drill", "hang the hammer on the pegboard"}},
  };
  return tasks;
}

// The tasks beyond the paper's six: their plans must keep both hands busy at once somewhere.
const std::set<std::string>& two_hand_tasks() {
  static const std::set<std::string> tasks{
      "carry the crate to the potting table", "clean up the yard", "serve a cup of tea", "open the jar",
      "put the spoon in the drawer",          "put the battery in the drill", "hang the hammer on the pegboard",
      // The paper's tasks that the optimal plans also do with both hands:
      "throw away a trash", "buy two bottles of coke", "heat a lunch box", "pour a tea"};
  return tasks;
}

// "throw away a trash" -> "throw_away_a_trash".
std::string slug(const std::string& text) {
  std::string s;
  for (char c : text) s += std::isalnum(static_cast<unsigned char>(c)) ? static_cast<char>(std::tolower(c)) : '_';
  return s;
}

fs::path plan_path(const std::string& scene, const std::string& task) {
  return plans_dir() / (scene + "__" + slug(task) + ".json");
}

std::string scene_path(const std::string& name) { return (scenes_dir() / (name + ".json")).string(); }

// The plan cut after its first `n` tuples.
Plan prefix(const Plan& p, std::size_t n) {
  Plan out;
  out.scene = p.scene;
  out.task = p.task;
  for (const Subgoal& s : p.subgoals) {
    if (n == 0) break;
    Subgoal t = s;
    if (t.tuples.size() > n) t.tuples.resize(n);
    n -= t.tuples.size();
    out.subgoals.push_back(std::move(t));
  }
  return out;
}

std::string violations_text(const std::vector<Violation>& vs) {
  std::string s;
  for (const auto& v : vs)
    s += "\n  tuple " + std::to_string(v.tuple) + " " + std::string(to_string(v.code)) + ": " + v.message;
  return s;
}

// True when at some tuple one hand acts while the other holds something or acts too.
bool keeps_both_hands_busy(SymbolicSimulator& sim, const Plan& plan) {
  WorldState state = sim.initial_state();
  std::vector<Violation> ignored;
  for (const Subgoal& sg : plan.subgoals) {
    const ObjectPoint* op = sim.scene().find_object_point(sg.object_point);
    REQUIRE(op != nullptr);
    const Pose stance = stance_at(*op, sim.scene().agent, sim.scene().body);
    for (const BimanualTuple& t : sg.tuples) {
      const HandState& h = state.hands();
      const bool r = is_active(t.right), l = is_active(t.left);
      if ((r && l) || (r && h.left) || (l && h.right)) return true;
      state = sim.step(state, t, stance, 0, ignored);
    }
  }
  return false;
}

// One tuple at an object point, for the one-handed attempts below.
Plan single(const std::string& scene, const std::string& task,
            std::vector<std::pair<point_id, std::vector<BimanualTuple>>> steps) {
  Plan p;
  p.scene = scene;
  p.task = task;
  for (auto& [op, tuples] : steps) p.subgoals.push_back(Subgoal{op, "attempt", "", std::move(tuples)});
  return p;
}

BimanualTuple tuple(Primitive right, std::optional<point_id> rp, Primitive left, std::optional<point_id> lp) {
  BimanualTuple t;
  t.right = HandAction{right, rp, ""};
  t.left = HandAction{left, lp, ""};
  return t;
}

constexpr auto idle = Primitive::idle;

bool has_code(const SimulationReport& r, ViolationCode c) {
  return std::any_of(r.violations.begin(), r.violations.end(), [&](const Violation& v) { return v.code == c; });
}

SymbolicSimulator simulator(const std::string& name) {
  io::WorldScene w = io::load_world_scene(scene_path(name));
  return SymbolicSimulator(std::move(w.scene), std::move(w.truth));
}

} // namespace

TEST_CASE("every example scene with world truth has a navigation grid, two tasks and walkable stances") {
  std::size_t with_world = 0;
  for (const auto& entry : fs::directory_iterator(scenes_dir())) {
    if (entry.path().extension() != ".json") continue;
    CAPTURE(entry.path().string());
    const io::SceneWithWorld s = io::load_scene_with_world(entry.path().string());
    if (!s.world) continue;
    ++with_world;
    CHECK(s.world->tasks().size() >= 2);
    const io::NavigableScene nav = io::load_navigable_scene(entry.path().string());
    CHECK(nav.navigator.has_grid());
    const auto problems = unreachable_stances(nav.scene, nav.navigator);
    for (const auto& p : problems) FAIL_CHECK(describe(p));
    // Every task instruction is also offered as a command.
    for (const auto& t : s.world->tasks())
      CHECK(std::find(s.scene.commands.begin(), s.scene.commands.end(), t.instruction) != s.scene.commands.end());
  }
  CHECK(with_world >= expected_tasks().size());
}

TEST_CASE("the example scenes offer the paper's six tasks and at least six more") {
  std::size_t total = 0;
  for (const auto& [scene_name, scene_tasks] : expected_tasks()) {
    const std::string& name = scene_name;
    const std::vector<std::string>& tasks = scene_tasks;
    CAPTURE(name);
    const io::WorldScene w = io::load_world_scene(scene_path(name));
    CHECK(w.scene.name == name);
    for (const auto& t : tasks) CHECK_MESSAGE(w.truth.find_task(t) != nullptr, t);
    total += w.truth.tasks().size();
  }
  CHECK(total >= 12);
}

TEST_CASE("every example task's hand-made plan passes the simulator with its goal met") {
  for (const auto& entry : expected_tasks()) {
    const std::string& name = entry.first;
    SymbolicSimulator sim = simulator(name);
    for (const WorldTask& task : sim.truth().tasks()) {
      CAPTURE(name);
      CAPTURE(task.instruction);
      const fs::path path = plan_path(name, task.instruction);
      REQUIRE_MESSAGE(fs::exists(path), "no plan file " << path.string());
      const Plan plan = io::load_plan(path.string());
      CHECK(plan.scene == name);
      CHECK(task.matches(plan.task));

      const SimulationReport r = sim.run(plan, &task);
      CHECK_MESSAGE(r.violations.empty(), violations_text(r.violations));
      CHECK(r.goal_judged);
      CHECK(r.goal_met);
      CHECK(r.tuples == plan.operations());

      // The goal needs every step: it holds neither at the start nor after any shorter prefix.
      for (std::size_t n = 0; n < plan.operations(); ++n) {
        CAPTURE(n);
        const SimulationReport cut = sim.run(prefix(plan, n), &task);
        CHECK_FALSE(cut.goal_met);
      }

      // The walk between the plan's object points is walkable on the grid.
      const io::NavigableScene nav = io::load_navigable_scene(scene_path(name));
      const PlanRoute route = plan_route(nav.scene, plan, nav.navigator);
      CHECK(route.ok());
      CHECK(route.length > 0.0);
    }
  }
}

TEST_CASE("every example plan file belongs to a task of its scene") {
  for (const auto& entry : fs::directory_iterator(plans_dir())) {
    if (entry.path().extension() != ".json") continue;
    const std::string stem = entry.path().stem().string();
    CAPTURE(stem);
    const auto sep = stem.find("__");
    REQUIRE(sep != std::string::npos);
    const std::string scene = stem.substr(0, sep);
    const auto it = expected_tasks().find(scene);
    REQUIRE_MESSAGE(it != expected_tasks().end(), "a plan for an unknown scene");
    const bool known = std::any_of(it->second.begin(), it->second.end(),
                                   [&](const std::string& t) { return plan_path(scene, t) == entry.path(); });
    CHECK(known);
  }
}

TEST_CASE("the two-handed tasks' plans keep both hands busy at once") {
  for (const auto& [scene_name, scene_tasks] : expected_tasks()) {
    const std::string& name = scene_name;
    const std::vector<std::string>& tasks = scene_tasks;
    SymbolicSimulator sim = simulator(name);
    for (const auto& t : tasks) {
      if (two_hand_tasks().count(t) == 0) continue;
      CAPTURE(t);
      const Plan plan = io::load_plan(plan_path(name, t).string());
      CHECK(keeps_both_hands_busy(sim, plan));
    }
  }
}

TEST_CASE("the crate of flower pots cannot be carried with one hand") {
  SymbolicSimulator sim = simulator("yard");
  const Plan p = single("yard", "carry the crate to the potting table",
                        {{6, {tuple(Primitive::grasp, 62, idle, std::nullopt)}},
                         {7, {tuple(Primitive::put, 71, idle, std::nullopt)}}});
  const SimulationReport r = sim.run(p);
  CHECK(has_code(r, ViolationCode::two_handed_required));
}

TEST_CASE("the trash goes in the bin only with the lid open") {
  SymbolicSimulator sim = simulator("yard");
  const Plan p = single("yard", "throw away a trash",
                        {{1, {tuple(Primitive::grasp, 21, idle, std::nullopt), tuple(Primitive::put, 12, idle, std::nullopt)}}});
  const SimulationReport r = sim.run(p);
  CHECK(has_code(r, ViolationCode::precondition_unmet));
  CHECK_FALSE(r.goal_met);
}

TEST_CASE("the coke bottles cannot be taken from the closed fridge") {
  SymbolicSimulator sim = simulator("store");
  const Plan p = single("store", "buy two bottles of coke",
                        {{1, {tuple(Primitive::grasp, 13, Primitive::grasp, 14)}}});
  const SimulationReport r = sim.run(p);
  CHECK(has_code(r, ViolationCode::precondition_unmet));
}

TEST_CASE("the microwave heats nothing with its door open") {
  SymbolicSimulator sim = simulator("store");
  const Plan p = single("store", "heat a lunch box",
                        {{3, {tuple(idle, std::nullopt, Primitive::grasp, 31)}},
                         {4,
                          {tuple(Primitive::pull, 41, idle, std::nullopt), tuple(idle, std::nullopt, Primitive::put, 43),
                           tuple(Primitive::press, 44, idle, std::nullopt)}}});
  const SimulationReport r = sim.run(p);
  CHECK(r.violations.size() == 1);
  CHECK(has_code(r, ViolationCode::goal_unmet));
}

TEST_CASE("the microwave's handle is out of the left hand's zone") {
  SymbolicSimulator sim = simulator("store");
  const Plan p = single("store", "heat a lunch box",
                        {{3, {tuple(Primitive::grasp, 31, idle, std::nullopt)}}, {4, {tuple(idle, std::nullopt, Primitive::pull, 41)}}});
  const SimulationReport r = sim.run(p);
  CHECK(has_code(r, ViolationCode::zone_violation));
}

TEST_CASE("tea cannot be poured into the cup where it stands on the counter") {
  // The cup stands in the left zone, out of the pouring right hand's reach, until the left hand lifts it.
  SymbolicSimulator sim = simulator("cafe");
  const Plan p = single("cafe", "pour a tea",
                        {{1, {tuple(Primitive::grasp, 11, idle, std::nullopt), tuple(Primitive::pour, 13, idle, std::nullopt)}}});
  const SimulationReport r = sim.run(p);
  CHECK(has_code(r, ViolationCode::zone_violation));
}

TEST_CASE("the kettle pours water, not tea") {
  SymbolicSimulator sim = simulator("cafe");
  const Plan p = single("cafe", "pour a tea",
                        {{1,
                          {tuple(Primitive::grasp, 15, Primitive::grasp, 12), tuple(Primitive::pour, 13, idle, std::nullopt),
                           tuple(Primitive::put, 14, idle, std::nullopt)}}});
  const SimulationReport r = sim.run(p);
  CHECK(r.violations.size() == 1);
  CHECK(has_code(r, ViolationCode::goal_unmet));
}

TEST_CASE("the jar's lid turns only while the other hand holds the jar") {
  SymbolicSimulator sim = simulator("kitchen");
  SUBCASE("the jar standing on the counter") {
    const Plan p = single("kitchen", "open the jar", {{1, {tuple(idle, std::nullopt, Primitive::rotate, 12)}}});
    CHECK(has_code(sim.run(p), ViolationCode::precondition_unmet));
  }
  SUBCASE("the hand that holds the jar") {
    const Plan p = single("kitchen", "open the jar",
                          {{1, {tuple(idle, std::nullopt, Primitive::grasp, 11), tuple(idle, std::nullopt, Primitive::rotate, 12)}}});
    CHECK(has_code(sim.run(p), ViolationCode::precondition_unmet));
  }
}

TEST_CASE("the battery goes into the drill only while the drill is held") {
  SymbolicSimulator sim = simulator("workshop");
  const Plan p = single("workshop", "put the battery in the drill",
                        {{1, {tuple(Primitive::grasp, 13, idle, std::nullopt), tuple(Primitive::put, 12, idle, std::nullopt)}}});
  CHECK(has_code(sim.run(p), ViolationCode::precondition_unmet));
}

TEST_CASE("the pegboard hook is out of the right hand's zone") {
  SymbolicSimulator sim = simulator("workshop");
  const Plan p = single("workshop", "hang the hammer on the pegboard",
                        {{1, {tuple(Primitive::grasp, 14, idle, std::nullopt), tuple(Primitive::put, 15, idle, std::nullopt)}}});
  CHECK(has_code(sim.run(p), ViolationCode::zone_violation));
}

TEST_CASE("the spoon goes into the drawer only when it is open") {
  SymbolicSimulator sim = simulator("kitchen");
  const Plan p = single("kitchen", "put the spoon in the drawer",
                        {{2, {tuple(Primitive::grasp, 23, idle, std::nullopt), tuple(Primitive::put, 22, idle, std::nullopt)}}});
  CHECK(has_code(sim.run(p), ViolationCode::precondition_unmet));
}

TEST_CASE("the bin lid is lifted only by a free hand") {
  SymbolicSimulator sim = simulator("yard");
  // The left hand holds the bottle from the lawn and tries to lift the lid too.
  const Plan p = single("yard", "clean up the yard",
                        {{3, {tuple(idle, std::nullopt, Primitive::grasp, 31)}},
                         {1, {tuple(Primitive::grasp, 21, Primitive::lift, 11)}}});
  const SimulationReport r = sim.run(p);
  CHECK(has_code(r, ViolationCode::precondition_unmet));
}
