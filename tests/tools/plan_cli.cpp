// Runs the built bimanual-plan program: every example task gets a proven optimal plan (table and JSON) that
// passes the simulator; unknown tasks, bad files and small node budgets get their exit codes and messages.
// The program is found next to this suite: <build>/tests/bimanual_tests_tools -> <build>/tools/bimanual-plan.
#include <bimanual/io/plan.hpp>
#include <bimanual/io/world.hpp>
#include <bimanual/world/simulator.hpp>

#include <nlohmann/json.hpp>

#include <doctest/doctest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

fs::path plan_tool() { return fs::read_symlink("/proc/self/exe").parent_path().parent_path() / "tools" / "bimanual-plan"; }
fs::path scenes_dir() { return fs::path(BIMANUAL_SOURCE_DIR) / "examples" / "scenes"; }
fs::path data_dir() { return fs::path(BIMANUAL_SOURCE_DIR) / "tests" / "data" / "search"; }

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// A scratch folder removed at the end of the test.
struct scratch {
  fs::path dir;
  scratch() {
    static int made = 0;
    dir = fs::temp_directory_path() / ("bimanual_plan_cli_" + std::to_string(::getpid()) + "_" + std::to_string(made++));
    fs::create_directories(dir);
  }
  ~scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  scratch(const scratch&) = delete;
  scratch& operator=(const scratch&) = delete;
};

struct Run {
  int status = -1;
  std::string out;
  std::string err;
};

Run run(const std::string& args) {
  scratch tmp;
  const fs::path out = tmp.dir / "stdout", err = tmp.dir / "stderr";
  const std::string cmd =
      quoted(plan_tool().string()) + " " + args + " >" + quoted(out.string()) + " 2>" + quoted(err.string());
  const int raw = std::system(cmd.c_str());
  Run r;
  r.status = (raw != -1 && WIFEXITED(raw)) ? WEXITSTATUS(raw) : -1;
  r.out = read_file(out);
  r.err = read_file(err);
  return r;
}

std::string scene_arg(const std::string& stem) { return "--scene " + quoted((scenes_dir() / (stem + ".json")).string()); }

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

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
    const Run r = run(scene_arg(e.scene) + " --task " + quoted(e.task));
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
    const Run r = run(scene_arg(e.scene) + " --task " + quoted(e.task) + " --json");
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
  const Run r = run(scene_arg("store") + " --task 'microwave lunch'");
  CHECK(r.status == 0);
  CHECK(contains(r.out, "Task \"microwave lunch\" matched \"heat a lunch box\""));
  CHECK(contains(r.out, "Op. 5"));
}

TEST_CASE("bimanual-plan --out writes the plan file atomically and still prints the table") {
  scratch tmp;
  const fs::path out = tmp.dir / "plan.json";
  const Run r = run(scene_arg("kitchen") + " --task 'open the jar' --out " + quoted(out.string()));
  CHECK(r.status == 0);
  CHECK(contains(r.out, "Op. 2"));
  REQUIRE(fs::is_regular_file(out));
  const bimanual::Plan p = bimanual::io::load_plan(out.string());
  CHECK(p.operations() == 2);
  CHECK(p.task == "open the jar");
  CHECK(p.scene == "kitchen");
}

TEST_CASE("bimanual-plan says there is no task like that, lists the closest and exits 3") {
  const Run r = run(scene_arg("store") + " --task 'fly to the moon'");
  CHECK(r.status == 3);
  CHECK(r.out.empty());
  CHECK(contains(r.err, "no task like that in this scene: \"fly to the moon\""));
  CHECK(contains(r.err, "\"heat a lunch box\""));
  CHECK(contains(r.err, "\"buy two bottles of coke\""));
  const Run j = run(scene_arg("store") + " --task 'fly to the moon' --json");
  CHECK(j.status == 3);
  const nlohmann::json doc = nlohmann::json::parse(j.out);
  CHECK(doc.at("error") == "no_task");
  CHECK(doc.at("closest").size() == 2);
}

TEST_CASE("bimanual-plan reports a goal out of reach as no plan and exits 1") {
  const Run r = run("--scene " + quoted((data_dir() / "out_of_reach.json").string()) + " --task 'put the ball on the table'");
  CHECK(r.status == 1);
  CHECK(contains(r.err, "no plan"));
  CHECK(contains(r.err, "ball is out of reach"));
}

TEST_CASE("bimanual-plan with too small a node budget says so and exits 4") {
  const Run r = run(scene_arg("store") + " --task 'heat a lunch box' --node-budget 3");
  CHECK(r.status == 4);
  CHECK(contains(r.err, "budget exhausted after 3 nodes; no plan proven optimal"));
  CHECK(!contains(r.out, "| proven optimal"));
}

TEST_CASE("bimanual-plan prints the best plan found past the budget, marked NOT proven optimal, and exits 4") {
  // Uniform cost finds this plan long before it can prove it the cheapest.
  const Run r = run(scene_arg("store") + " --task 'buy two bottles of coke' --no-heuristic --node-budget 300");
  CHECK(r.status == 4);
  CHECK(contains(r.out, "| NOT proven optimal"));
  CHECK(contains(r.out, "Op. 3"));
  CHECK(contains(r.err, "budget exhausted after 300 nodes; no plan proven optimal (best plan found: 3 tuples"));
  const Run j = run(scene_arg("store") + " --task 'buy two bottles of coke' --no-heuristic --node-budget 300 --json");
  CHECK(j.status == 4);
  const nlohmann::json doc = nlohmann::json::parse(j.out);
  CHECK(doc.at("planner").at("status") == "unproven");
  CHECK(doc.at("planner").at("proven_optimal") == false);
}

TEST_CASE("bimanual-plan rejects bad input with the loader's message and exits 2") {
  scratch tmp;
  const fs::path bad = tmp.dir / "bad.json";
  std::ofstream(bad) << R"({"format": "bimanual-scene/1", "name": "x", "object_points": [{"id": "one"}]})";
  const Run r = run("--scene " + quoted(bad.string()) + " --task 'anything'");
  CHECK(r.status == 2);
  CHECK(contains(r.err, bad.string()));
  CHECK(contains(r.err, "$.object_points[0]"));

  const Run no_world = run(scene_arg("convenience_store") + " --task 'heat a lunch box'");
  CHECK(no_world.status == 2);
  CHECK(contains(no_world.err, "no world truth"));

  CHECK(run("--scene " + quoted((tmp.dir / "missing.json").string()) + " --task x").status == 2);
  CHECK(run("--task 'heat a lunch box'").status == 2);
  CHECK(run(scene_arg("store") + " --task x --node-budget zero").status == 2);
  CHECK(run(scene_arg("store") + " --task x --planner nonsense").status == 2);
  const Run unknown = run(scene_arg("store") + " --task x --frobnicate");
  CHECK(unknown.status == 2);
  CHECK(contains(unknown.err, "unknown argument '--frobnicate'"));
}

TEST_CASE("bimanual-plan --help and --list-planners exit 0") {
  const Run h = run("--help");
  CHECK(h.status == 0);
  CHECK(contains(h.out, "usage: bimanual-plan"));
  const Run l = run("--list-planners");
  CHECK(l.status == 0);
  CHECK(contains(l.out, "exact"));
}
