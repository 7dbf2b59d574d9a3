// Runs the built bimanual-check program on every shipped example plan and on unusable input.
// The program is found next to this suite: <build>/tests/bimanual_tests_tools -> <build>/tools/bimanual-check.
#include <bimanual/core/violation.hpp>

#include "support/run_tool.hpp"

#include <nlohmann/json.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace bimanual::test;

namespace {

fs::path tool_path() { return built_tool("bimanual-check"); }

fs::path examples_dir() { return fs::path(BIMANUAL_SOURCE_DIR) / "examples"; }

tool_run run(const std::vector<std::string>& args) { return run_tool("bimanual-check", args); }

/// The scene file a plan names in its "scene" field (scene name == file stem under examples/scenes).
fs::path scene_for(const fs::path& plan) {
  const auto j = nlohmann::json::parse(read_whole_file(plan));
  return examples_dir() / "scenes" / (j.at("scene").get<std::string>() + ".json");
}

std::vector<fs::path> plans_in(const std::string& folder) {
  std::vector<fs::path> out;
  const fs::path dir = examples_dir() / "plans" / folder;
  if (!fs::is_directory(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".json") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

tool_run check(const fs::path& scene, const fs::path& plan) {
  return run({"--scene", scene.string(), "--plan", plan.string()});
}

const fs::path store_scene = examples_dir() / "scenes" / "convenience_store.json";

} // namespace

TEST_CASE("bimanual-check is built next to the test suite") {
  INFO("expected the program at " << tool_path().string());
  CHECK(fs::is_regular_file(tool_path()));
}

TEST_CASE("bimanual-check passes every good example plan") {
  REQUIRE_MESSAGE(fs::is_regular_file(tool_path()), "bimanual-check is not built: " << tool_path().string());
  const auto plans = plans_in("good");
  CHECK(plans.size() >= 2);
  for (const auto& plan : plans) {
    INFO(plan.string());
    const tool_run r = check(scene_for(plan), plan);
    CHECK(r.status == 0);
    CHECK(r.out.empty());
    CHECK(r.err.empty());
  }
}

TEST_CASE("bimanual-check flags every bad example plan with exactly the code it is named after") {
  REQUIRE_MESSAGE(fs::is_regular_file(tool_path()), "bimanual-check is not built: " << tool_path().string());
  const auto plans = plans_in("bad");
  CHECK(!plans.empty());
  for (const auto& plan : plans) {
    const std::string code = plan.stem().string();
    INFO(plan.string());
    CHECK(bimanual::parse_violation_code(code).has_value());
    const tool_run r = check(scene_for(plan), plan);
    CHECK(r.status == 1);
    const std::vector<std::string> lines = non_empty_lines(r.out);
    CHECK(!lines.empty());
    for (const auto& line : lines) {
      INFO(line);
      const auto j = nlohmann::json::parse(line, nullptr, false);
      CHECK(j.is_object());
      if (!j.is_object()) continue;
      CHECK(j.size() == 4);
      CHECK(j.value("tuple", nlohmann::json()).is_number_unsigned());
      const std::string hand = j.value("hand", "");
      CHECK((hand == "left" || hand == "right" || hand == "both"));
      CHECK(j.value("code", "") == code);
      CHECK(!j.value("message", "").empty());
    }
  }
}

TEST_CASE("every core violation code has a bad example plan") {
  for (bimanual::ViolationCode c : bimanual::all_violation_codes) {
    if (c == bimanual::ViolationCode::precondition_unmet || c == bimanual::ViolationCode::goal_unmet) continue;
    const std::string code(bimanual::to_string(c));
    INFO(code);
    CHECK(fs::is_regular_file(examples_dir() / "plans" / "bad" / (code + ".json")));
  }
}

TEST_CASE("bimanual-check exits 2 with the loader's message for a malformed plan") {
  REQUIRE_MESSAGE(fs::is_regular_file(tool_path()), "bimanual-check is not built: " << tool_path().string());
  scratch_dir tmp("check_cli");
  const fs::path bad_type = tmp.file("bad_type.json");
  write_whole_file(bad_type, R"({"format": "bimanual-plan/1", "scene": "convenience_store", "subgoals": 3})");
  tool_run r = check(store_scene, bad_type);
  CHECK(r.status == 2);
  CHECK(r.out.empty());
  CHECK(r.err.find(bad_type.string()) != std::string::npos);
  CHECK(r.err.find("$.subgoals") != std::string::npos);

  const fs::path not_json = tmp.file("not_json.json");
  write_whole_file(not_json, "{\"format\": \"bimanual-plan/1\", ");
  r = check(store_scene, not_json);
  CHECK(r.status == 2);
  CHECK(r.err.find(not_json.string()) != std::string::npos);

  const fs::path bad_primitive = tmp.file("bad_primitive.json");
  write_whole_file(bad_primitive, R"({"format": "bimanual-plan/1", "subgoals": [{"object_point": 3, "goal": "g",
    "tuples": [{"right": {"action": "teleport", "point": 31}, "left": {"action": "idle", "point": null}}]}]})");
  r = check(store_scene, bad_primitive);
  CHECK(r.status == 2);
  CHECK(r.err.find("$.subgoals[0].tuples[0].right") != std::string::npos);
}

TEST_CASE("bimanual-check exits 2 for a missing file") {
  REQUIRE_MESSAGE(fs::is_regular_file(tool_path()), "bimanual-check is not built: " << tool_path().string());
  const fs::path good = examples_dir() / "plans" / "good" / "heat_a_lunch_box.json";
  const fs::path missing = examples_dir() / "plans" / "no_such_plan.json";
  tool_run r = check(store_scene, missing);
  CHECK(r.status == 2);
  CHECK(r.err.find("no_such_plan.json") != std::string::npos);
  r = check(examples_dir() / "scenes" / "no_such_scene.json", good);
  CHECK(r.status == 2);
  CHECK(r.err.find("no_such_scene.json") != std::string::npos);
}

TEST_CASE("bimanual-check exits 2 for usage errors and 0 for --help") {
  REQUIRE_MESSAGE(fs::is_regular_file(tool_path()), "bimanual-check is not built: " << tool_path().string());
  const fs::path good = examples_dir() / "plans" / "good" / "heat_a_lunch_box.json";
  tool_run r = run({"--plan", good.string()});
  CHECK(r.status == 2);
  CHECK(r.err.find("usage:") != std::string::npos);
  r = run({"--scene", store_scene.string(), "--plan", good.string(), "--frobnicate"});
  CHECK(r.status == 2);
  CHECK(r.err.find("--frobnicate") != std::string::npos);
  r = run({"--scene", store_scene.string(), "--plan"});
  CHECK(r.status == 2);
  r = run({"--help"});
  CHECK(r.status == 0);
  CHECK(r.out.find("usage: bimanual-check") != std::string::npos);
  r = run({"--scene=" + store_scene.string(), "--plan=" + good.string()});
  CHECK(r.status == 0);
}

TEST_CASE("bimanual-check --stop-at-first reports only the first violating tuple") {
  REQUIRE_MESSAGE(fs::is_regular_file(tool_path()), "bimanual-check is not built: " << tool_path().string());
  scratch_dir tmp("check_cli");
  const fs::path plan = tmp.file("two_faults.json");
  write_whole_file(plan, R"({"format": "bimanual-plan/1", "scene": "convenience_store", "subgoals": [
    {"object_point": 3, "goal": "grab", "tuples": [
      {"right": {"action": "grasp", "point": 33}, "left": {"action": "idle", "point": null}},
      {"right": {"action": "idle", "point": null}, "left": {"action": "grasp", "point": 999}}]}]})");
  tool_run all = check(store_scene, plan);
  CHECK(all.status == 1);
  CHECK(non_empty_lines(all.out).size() == 2);
  tool_run first = run({"--stop-at-first", "--scene", store_scene.string(), "--plan", plan.string()});
  CHECK(first.status == 1);
  CHECK(non_empty_lines(first.out).size() == 1);
  CHECK(first.out.find("zone_violation") != std::string::npos);
}
