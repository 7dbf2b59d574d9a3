// Runs the built bimanual-eval program over the example scenes: the exact planner succeeds on every scene-task
// with the optimal Op.; the JSON form says the same; bad input exits 2.
// The program is found next to this suite: <build>/tests/bimanual_tests_tools -> <build>/tools/bimanual-eval.
#include "support/run_tool.hpp"

#include <nlohmann/json.hpp>

#include <doctest/doctest.h>

#include <filesystem>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace bimanual::test;

namespace {

fs::path eval_tool() { return built_tool("bimanual-eval"); }
fs::path scenes_dir() { return fs::path(BIMANUAL_SOURCE_DIR) / "examples" / "scenes"; }

tool_run run(const std::vector<std::string>& args) { return run_tool("bimanual-eval", args); }

} // namespace

TEST_CASE("bimanual-eval is built next to the test suite") {
  INFO("expected the program at " << eval_tool().string());
  CHECK(fs::is_regular_file(eval_tool()));
}

TEST_CASE("bimanual-eval prints Table I with 100% success for the exact planner") {
  REQUIRE(fs::is_regular_file(eval_tool()));
  const tool_run r = run({"--scenes", scenes_dir().string()});
  INFO(r.out << r.err);
  CHECK(r.status == 0);
  CHECK(contains(r.out, "Scene-Task"));
  CHECK(contains(r.out, "Succ."));
  CHECK(contains(r.out, "Optimal Op."));
  CHECK(contains(r.out, "Convenience Store / heat a lunch box"));
  CHECK(contains(r.out, "Outdoor Yard / throw away a trash"));
  CHECK(contains(r.out, "Average"));
  CHECK(contains(r.out, "100.00%"));
  CHECK(!contains(r.out, "Failures"));
  CHECK(contains(r.err, "skipping")); // scenes without world truth are noted
}

TEST_CASE("bimanual-eval --json reports every trial, the mean Op. and the optimal Op. per task") {
  const tool_run r = run({"--scenes", scenes_dir().string(), "--trials", "2", "--json"});
  REQUIRE(r.status == 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  CHECK(j.at("format") == "bimanual-eval/1");
  CHECK(j.at("planner") == "exact");
  CHECK(j.at("trials") == 2);
  const auto& rows = j.at("rows");
  CHECK(rows.size() >= 12);
  double optimal_sum = 0.0;
  for (const auto& row : rows) {
    INFO(row.dump());
    CHECK(row.at("trials") == 2);
    CHECK(row.at("successes") == 2);
    CHECK(row.at("success_rate") == 1.0);
    REQUIRE(row.at("optimal_op").is_number_unsigned());
    CHECK(row.at("op_mean").get<double>() == doctest::Approx(row.at("optimal_op").get<double>()));
    CHECK(row.at("failures").empty());
    optimal_sum += row.at("optimal_op").get<double>();
  }
  const auto& avg = j.at("average");
  CHECK(avg.at("success_rate") == 1.0);
  CHECK(avg.at("trials") == 2 * rows.size());
  CHECK(avg.at("op_mean").get<double>() == doctest::Approx(optimal_sum / static_cast<double>(rows.size())));
  CHECK(avg.at("optimal_op_mean").get<double>() == doctest::Approx(optimal_sum / static_cast<double>(rows.size())));
}

TEST_CASE("bimanual-eval counts a planner's failures: a task with no plan is a failed trial") {
  scratch_dir tmp("eval_cli");
  fs::copy_file(fs::path(BIMANUAL_SOURCE_DIR) / "tests" / "data" / "search" / "out_of_reach.json", tmp.file("out_of_reach.json"));
  const tool_run r = run({"--scenes", tmp.path().string(), "--json"});
  CHECK(r.status == 1);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  REQUIRE(j.at("rows").size() == 4);
  CHECK(j.at("average").at("successes") == 0);
  CHECK(j.at("rows")[0].at("failures").size() == 1);
  CHECK(contains(j.at("rows")[0].at("failures")[0].at("reason").get<std::string>(), "no plan"));
  CHECK(j.at("rows")[0].at("optimal_op").is_null());
}

TEST_CASE("bimanual-eval rejects bad input and exits 2") {
  scratch_dir tmp("eval_cli");
  CHECK(run({"--scenes", tmp.file("nothing_here").string()}).status == 2);
  CHECK(run({"--scenes", tmp.path().string()}).status == 2); // a folder without scenes with tasks
  write_whole_file(tmp.file("broken.json"), "{ not json");
  const tool_run broken = run({"--scenes", tmp.path().string()});
  CHECK(broken.status == 2);
  CHECK(contains(broken.err, "broken.json"));
  CHECK(run({"--scenes", scenes_dir().string(), "--trials", "0"}).status == 2);
  CHECK(run({"--scenes", scenes_dir().string(), "--planner", "nonsense"}).status == 2);
  CHECK(run({}).status == 2);
  CHECK(run({"--help"}).status == 0);
}
