// Runs the built bimanual-eval program with the model planner against simulated faults (--model fault:RATE):
// the table says the faults are simulated and shows Succ. with and without repair, calls and tokens per plan;
// the JSON form gives the same per configuration; --ablations adds the paper's ablations; bad --model values
// exit 2. Every run is deterministic for its seed.
#include "support/run_tool.hpp"

#include <nlohmann/json.hpp>

#include <doctest/doctest.h>

#include <string>
#include <vector>

using namespace bimanual::test;

namespace {

std::string scenes_dir() { return std::string(BIMANUAL_SOURCE_DIR) + "/examples/scenes"; }

tool_run eval(std::vector<std::string> args) {
  args.insert(args.begin(), {"--scenes", scenes_dir()});
  return run_tool("bimanual-eval", args);
}

/// The fault run of the issue: 30% of the answers corrupted, 5 trials per scene-task, seed 1.
const tool_run& fault_json() {
  static const tool_run r = eval({"--model", "fault:0.3", "--trials", "5", "--seed", "1", "--json"});
  return r;
}

} // namespace

TEST_CASE("bimanual-eval --model fault:0.3 prints the fault table, marked SIMULATED") {
  const tool_run r = eval({"--model", "fault:0.3", "--trials", "5", "--seed", "1"});
  INFO(r.err);
  CHECK((r.status == 0 || r.status == 1));
  CHECK(contains(r.out, "SIMULATED"));
  CHECK(contains(r.out, "at 30.0% per answer (seed 1)"));
  CHECK(contains(r.out, "Succ. (repair)"));
  CHECK(contains(r.out, "Succ. (no repair)"));
  CHECK(contains(r.out, "Calls/plan"));
  CHECK(contains(r.out, "Tokens/plan"));
  CHECK(contains(r.out, "1+2xSubgoals"));
  CHECK(contains(r.out, "\nAverage "));
  CHECK(contains(r.out, "with repair"));
  CHECK(contains(r.out, "w/o repair"));
  CHECK(contains(r.out, "Store / heat a lunch box"));
}

TEST_CASE("bimanual-eval --model fault:0.3 --json: repair keeps success at least 99%, without it lower") {
  const tool_run& r = fault_json();
  INFO(r.err);
  REQUIRE((r.status == 0 || r.status == 1));
  const nlohmann::json j = nlohmann::json::parse(r.out);
  CHECK(j.at("format") == "bimanual-eval/1");
  CHECK(j.at("planner") == "fault-model");
  CHECK(j.at("faults").at("simulated") == true);
  CHECK(j.at("faults").at("rate") == doctest::Approx(0.3));
  CHECK(j.at("faults").at("seed") == 1);
  CHECK(j.at("configurations") == nlohmann::json::array({"with repair", "w/o repair"}));
  const nlohmann::json& by = j.at("average_by_configuration");
  const nlohmann::json& with = by.at("with repair");
  const nlohmann::json& without = by.at("w/o repair");
  CHECK(with.at("trials") == 13 * 5);
  CHECK(with.at("success_rate").get<double>() >= 0.99);
  CHECK(without.at("success_rate").get<double>() < with.at("success_rate").get<double>());
  CHECK(with.at("calls_per_plan").get<double>() > 0.0);
  CHECK(with.at("repairs_per_plan").get<double>() > 0.0); // faults were injected and repaired
  CHECK(with.at("faults_per_plan").get<double>() > 0.0);
  CHECK(with.at("cached_tokens_per_plan").get<double>() > 0.0);
  CHECK(with.at("prompt_tokens_per_plan").get<double>() > with.at("cached_tokens_per_plan").get<double>());
  // Without repair the first rejected answer ends the run: fewer calls than with repair.
  CHECK(without.at("calls_per_plan").get<double>() < with.at("calls_per_plan").get<double>());
  // The average is the first configuration's.
  CHECK(j.at("average").at("success_rate") == with.at("success_rate"));
  CHECK(j.at("rows").size() == 13);
  CHECK(r.status == (with.at("successes") == with.at("trials") ? 0 : 1));
}

TEST_CASE("bimanual-eval --model fault:0.3 is deterministic for its seed") {
  const tool_run again = eval({"--model", "fault:0.3", "--trials", "5", "--seed", "1", "--json"});
  CHECK(again.status == fault_json().status);
  CHECK(again.out == fault_json().out);
}

TEST_CASE("bimanual-eval --model fault:0 succeeds in both configurations without repairs") {
  const tool_run r = eval({"--model", "fault:0", "--json"});
  INFO(r.err);
  CHECK(r.status == 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  for (const char* c : {"with repair", "w/o repair"}) {
    CAPTURE(c);
    const nlohmann::json& a = j.at("average_by_configuration").at(c);
    CHECK(a.at("success_rate") == 1.0);
    CHECK(a.at("repairs_per_plan") == 0.0);
    CHECK(a.at("faults_per_plan") == 0.0);
    // Model economy: without faults, at most 1 + 2 x subgoals calls per plan.
    CHECK(a.at("calls_per_plan").get<double>() <= a.at("call_bound_per_plan").get<double>());
  }
  const tool_run table = eval({"--model", "fault:0"});
  CHECK(table.status == 0);
  CHECK(contains(table.out, "\nAverage "));
  CHECK(contains(table.out, "100.00%"));
}

TEST_CASE("bimanual-eval --ablations lists the five configurations") {
  const tool_run r = eval({"--model", "fault:0.3", "--seed", "1", "--ablations", "--json"});
  INFO(r.err);
  CHECK((r.status == 0 || r.status == 1));
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const nlohmann::json names =
      nlohmann::json::array({"with repair", "w/o repair", "w/o BSP merging", "w/o Skill RAG", "w/o VPG descriptors"});
  CHECK(j.at("configurations") == names);
  for (const nlohmann::json& n : names) CHECK(j.at("average_by_configuration").contains(n.get<std::string>()));
  CHECK(j.at("rows").at(0).at("by_configuration").size() == 5);
  const tool_run table = eval({"--model", "fault:0.3", "--seed", "1", "--ablations"});
  CHECK(table.status == r.status);
  for (const nlohmann::json& n : names) CHECK(contains(table.out, "\n" + n.get<std::string>() + " "));
}

TEST_CASE("bimanual-eval refuses --model values other than fault:RATE with RATE in 0..1 and exits 2") {
  for (const char* bad : {"fault:1.5", "gpt", "fault:-0.1", "fault:", "fault:0.3x"}) {
    CAPTURE(bad);
    const tool_run r = eval({"--model", bad});
    CHECK(r.status == 2);
    CHECK(contains(r.err, "--model needs fault:RATE with RATE from 0 to 1"));
    CHECK(r.out.empty());
  }
  const tool_run ablations = eval({"--ablations"});
  CHECK(ablations.status == 2);
  CHECK(contains(ablations.err, "--ablations needs --model fault:RATE"));
}
