// Runs the built bimanual-plan program: every example task gets a proven optimal plan (table and JSON) that
// passes the simulator; unknown tasks, bad files and small node budgets get their exit codes and messages.
// The program is found next to this suite: <build>/tests/bimanual_tests_tools -> <build>/tools/bimanual-plan.
#include <bimanual/io/plan.hpp>
#include <bimanual/io/world.hpp>
#include <bimanual/world/simulator.hpp>

#include "support/run_tool.hpp"

#include <nlohmann/json.hpp>

#include <doctest/doctest.h>

#include <filesystem>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace bimanual::test;

namespace {

fs::path plan_tool() { return built_tool("bimanual-plan"); }
fs::path scenes_dir() { return fs::path(BIMANUAL_SOURCE_DIR) / "examples" / "scenes"; }
fs::path data_dir() { return fs::path(BIMANUAL_SOURCE_DIR) / "tests" / "data" / "search"; }

/// Runs bimanual-plan with `--scene <examples/scenes/stem.json>` followed by `args`.
tool_run run_on(const std::string& stem, std::vector<std::string> args) {
  args.insert(args.begin(), {"--scene", (scenes_dir() / (stem + ".json")).string()});
  return run_tool("bimanual-plan", args);
}

tool_run run(const std::vector<std::string>& args) { return run_tool("bimanual-plan", args); }

struct expected_task {
  const char* scene;
  const char* task;
  std::size_t op;
};
constexpr expected_task example_tasks[] = {
    {"yard", "throw away a trash", 2},        {"yard", "water a flower", 2},
    {"store", "buy two bottles of coke", 3},  {"store", "heat a lunch box", 5},
    {"cafe", "pour a tea", 3},                {"cafe", "make a coffee", 3},
    {"yard", "carry the crate to the potting table", 2}, {"yard", "clean up the yard", 4},
    {"cafe", "serve a cup of tea", 4},        {"kitchen", "open the jar", 2},
    {"kitchen", "put the spoon in the drawer", 3}, {"workshop", "put the battery in the drill", 2},
    {"workshop", "hang the hammer on the pegboard", 3},
};

} // namespace

TEST_CASE("bimanual-plan is built next to the test suite") {
  INFO("expected the program at " << plan_tool().string());
  CHECK(fs::is_regular_file(plan_tool()));
}

TEST_CASE("bimanual-plan prints a proven optimal plan for every example task as a table") {
  REQUIRE(fs::is_regular_file(plan_tool()));
  for (const expected_task& e : example_tasks) {
    const std::string what = std::string(e.scene) + " / " + e.task;
    INFO(what);
    const tool_run r = run_on(e.scene, {"--task", e.task});
    INFO(r.err);
    CHECK(r.status == 0);
    CHECK(contains(r.out, "Plan for \"" + std::string(e.task) + "\""));
    CHECK(contains(r.out, "1. object point "));
    CHECK(contains(r.out, "goal:  "));
    CHECK(contains(r.out, "skill: "));
    CHECK(contains(r.out, "tuple  hand   action"));
    CHECK(contains(r.out, "\nOp. " + std::to_string(e.op) + " | walk "));
    CHECK(contains(r.out, "nodes expanded | proven optimal"));
  }
}

TEST_CASE("bimanual-plan --json prints a bimanual-plan/1 document that passes the simulator") {
  REQUIRE(fs::is_regular_file(plan_tool()));
  for (const expected_task& e : example_tasks) {
    const std::string what = std::string(e.scene) + " / " + e.task;
    INFO(what);
    const tool_run r = run_on(e.scene, {"--task", e.task, "--json"});
    REQUIRE(r.status == 0);
    const nlohmann::json j = nlohmann::json::parse(r.out);
    CHECK(j.at("format") == "bimanual-plan/1");
    CHECK(j.at("operations") == e.op);
    CHECK(j.at("planner").at("name") == "exact");
    CHECK(j.at("planner").at("proven_optimal") == true);
    CHECK(j.at("planner").at("nodes_expanded").get<std::size_t>() > 0);
    const bimanual::Plan plan = bimanual::io::parse_plan(r.out, "<bimanual-plan output>");
    CHECK(plan.operations() == e.op);
    for (const auto& s : plan.subgoals)
      for (const auto& t : s.tuples) CHECK((!t.right.reason.empty() && !t.left.reason.empty()));
    const bimanual::io::WorldScene ws = bimanual::io::load_world_scene((scenes_dir() / (std::string(e.scene) + ".json")).string());
    bimanual::SymbolicSimulator sim(ws.scene, ws.truth);
    const bimanual::SimulationReport report = sim.run(plan);
    CHECK(report.violations.empty());
    CHECK(report.goal_met);
  }
}

TEST_CASE("bimanual-plan matches a paraphrase and says which task it matched") {
  const tool_run r = run_on("store", {"--task", "microwave lunch"});
  CHECK(r.status == 0);
  CHECK(contains(r.out, "Task \"microwave lunch\" matched \"heat a lunch box\""));
  CHECK(contains(r.out, "Op. 5"));
}

TEST_CASE("bimanual-plan --out writes the plan file atomically and still prints the table") {
  scratch_dir tmp("plan_cli");
  const fs::path out = tmp.file("plan.json");
  const tool_run r = run_on("kitchen", {"--task", "open the jar", "--out", out.string()});
  CHECK(r.status == 0);
  CHECK(contains(r.out, "Op. 2"));
  REQUIRE(fs::is_regular_file(out));
  const bimanual::Plan p = bimanual::io::load_plan(out.string());
  CHECK(p.operations() == 2);
  CHECK(p.task == "open the jar");
  CHECK(p.scene == "kitchen");
}

TEST_CASE("bimanual-plan says there is no task like that, lists the closest and exits 3") {
  const tool_run r = run_on("store", {"--task", "fly to the moon"});
  CHECK(r.status == 3);
  CHECK(r.out.empty());
  CHECK(contains(r.err, "no task like that in this scene: \"fly to the moon\""));
  CHECK(contains(r.err, "\"heat a lunch box\""));
  CHECK(contains(r.err, "\"buy two bottles of coke\""));
  const tool_run j = run_on("store", {"--task", "fly to the moon", "--json"});
  CHECK(j.status == 3);
  const nlohmann::json doc = nlohmann::json::parse(j.out);
  CHECK(doc.at("error") == "no_task");
  CHECK(doc.at("closest").size() == 2);
}

TEST_CASE("bimanual-plan reports a goal out of reach as no plan and exits 1") {
  const tool_run r = run({"--scene", (data_dir() / "out_of_reach.json").string(), "--task", "put the ball on the table"});
  CHECK(r.status == 1);
  CHECK(contains(r.err, "no plan"));
  CHECK(contains(r.err, "ball is out of reach"));
}

TEST_CASE("bimanual-plan with too small a node budget says so and exits 4") {
  const tool_run r = run_on("store", {"--task", "heat a lunch box", "--node-budget", "3"});
  CHECK(r.status == 4);
  CHECK(contains(r.err, "budget exhausted after 3 nodes; no plan proven optimal"));
  CHECK(!contains(r.out, "| proven optimal"));
}

TEST_CASE("bimanual-plan prints the best plan found past the budget, marked NOT proven optimal, and exits 4") {
  // Uniform cost finds this plan long before it can prove it the cheapest.
  const tool_run r = run_on("store", {"--task", "buy two bottles of coke", "--no-heuristic", "--node-budget", "300"});
  CHECK(r.status == 4);
  CHECK(contains(r.out, "| NOT proven optimal"));
  CHECK(contains(r.out, "Op. 3"));
  CHECK(contains(r.err, "budget exhausted after 300 nodes; no plan proven optimal (best plan found: 3 tuples"));
  const tool_run j =
      run_on("store", {"--task", "buy two bottles of coke", "--no-heuristic", "--node-budget", "300", "--json"});
  CHECK(j.status == 4);
  const nlohmann::json doc = nlohmann::json::parse(j.out);
  CHECK(doc.at("planner").at("status") == "unproven");
  CHECK(doc.at("planner").at("proven_optimal") == false);
}

TEST_CASE("bimanual-plan rejects bad input with the loader's message and exits 2") {
  scratch_dir tmp("plan_cli");
  const fs::path bad = tmp.file("bad.json");
  write_whole_file(bad, R"({"format": "bimanual-scene/1", "name": "x", "object_points": [{"id": "one"}]})");
  const tool_run r = run({"--scene", bad.string(), "--task", "anything"});
  CHECK(r.status == 2);
  CHECK(contains(r.err, bad.string()));
  CHECK(contains(r.err, "$.object_points[0]"));

  const tool_run no_world = run_on("convenience_store", {"--task", "heat a lunch box"});
  CHECK(no_world.status == 2);
  CHECK(contains(no_world.err, "no world truth"));

  CHECK(run({"--scene", tmp.file("missing.json").string(), "--task", "x"}).status == 2);
  CHECK(run({"--task", "heat a lunch box"}).status == 2);
  CHECK(run_on("store", {"--task", "x", "--node-budget", "zero"}).status == 2);
  CHECK(run_on("store", {"--task", "x", "--planner", "nonsense"}).status == 2);
  const tool_run unknown = run_on("store", {"--task", "x", "--frobnicate"});
  CHECK(unknown.status == 2);
  CHECK(contains(unknown.err, "unknown argument '--frobnicate'"));
}

TEST_CASE("bimanual-plan --help and --list-planners exit 0") {
  const tool_run h = run({"--help"});
  CHECK(h.status == 0);
  CHECK(contains(h.out, "usage: bimanual-plan"));
  const tool_run l = run({"--list-planners"});
  CHECK(l.status == 0);
  CHECK(contains(l.out, "exact"));
}
