// Tests of include/bimanual/eval/oracle_model.hpp: on every example task the oracle's goal plan is the exact
// plan's subgoals, its tuples for each subgoal rebuild a plan the simulator runs with no violation and the goal
// met, a merged subgoal gets its members' tuples in order, the skill choice follows the plan's skill, repairs
// are answered for the same subgoal, and a request it does not understand is an error.
#include "eval/eval_support.hpp"

#include <bimanual/eval/oracle_model.hpp>
#include <bimanual/skills/library.hpp>
#include <bimanual/world/search.hpp>

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <cctype>
#include <cstdint>
#include <string>
#include <vector>

using namespace bimanual;
using namespace eval_test;

static_assert(ModelClient<OracleModel>);

namespace {

const SkillChooser& chooser() {
  static const SkillChooser c(load_skill_library(BIMANUAL_SKILLS_DIR));
  return c;
}

OracleModel oracle_of(const loaded& l, const std::string& task) {
  OracleOptions o;
  o.skills = &chooser();
  return OracleModel(l.scene, l.truth, task, l.nav, o);
}

/// The exact plan, as the oracle computes it.
Plan exact_plan(const loaded& l, const std::string& task) {
  SymbolicSimulator sim(l.scene, l.truth);
  SearchResult r = search_plan(sim, *sim.truth().find_task(task), l.nav);
  choose_skills(r, chooser());
  REQUIRE(r.plan);
  return *r.plan;
}

bool throws_error(OracleModel& m, const ChatRequest& r) {
  try {
    (void)m.chat(r);
  } catch (const bimanual::error&) {
    return true;
  }
  return false;
}

} // namespace

TEST_CASE("the oracle's goal plan is the exact plan's subgoals, for every example task") {
  for (const task_case& tc : example_tasks()) {
    CAPTURE(tc.task);
    const loaded l = load(tc.scene);
    OracleModel oracle = oracle_of(l, tc.task);
    const Plan expected = exact_plan(l, tc.task);
    const ChatResponse r = oracle.chat(goal_plan_request(l.scene, tc.task));
    CHECK(r.finish_reason == "stop");
    CHECK(r.model == "oracle");
    const nlohmann::json j = nlohmann::json::parse(r.text);
    REQUIRE(j["subgoals"].size() == expected.subgoals.size());
    REQUIRE(!expected.subgoals.empty());
    for (std::size_t i = 0; i < expected.subgoals.size(); ++i) {
      CHECK(j["subgoals"][i]["object_point"].get<point_id>() == expected.subgoals[i].object_point);
      CHECK(j["subgoals"][i]["goal"].get<std::string>() == expected.subgoals[i].goal);
      CHECK(j["subgoals"][i]["skill"].get<std::string>() == expected.subgoals[i].skill);
      CHECK(j["subgoals"][i].size() == 3);
    }
  }
}

TEST_CASE("the oracle's tuples for each subgoal form a plan the simulator runs with no violation and the goal met") {
  std::size_t subgoals = 0;
  for (const task_case& tc : example_tasks()) {
    CAPTURE(tc.task);
    const loaded l = load(tc.scene);
    OracleModel oracle = oracle_of(l, tc.task);
    const nlohmann::json goals = nlohmann::json::parse(oracle.chat(goal_plan_request(l.scene, tc.task)).text);
    // The plan rebuilt only from the oracle's answers.
    Plan rebuilt;
    rebuilt.scene = l.scene.name;
    rebuilt.task = tc.task;
    for (const auto& g : goals["subgoals"])
      rebuilt.subgoals.push_back({g["object_point"].get<point_id>(), g["goal"].get<std::string>(),
                                  g["skill"].get<std::string>(), {}});
    for (const subgoal_question& q : tuples_requests(l.scene, rebuilt)) {
      const ChatResponse r = oracle.chat(q.request);
      const auto tuples = parse_tuples(r.text);
      REQUIRE(tuples);
      CHECK(!tuples->empty());
      rebuilt.subgoals[q.subgoal].tuples = *tuples;
      ++subgoals;
    }
    CHECK(rebuilt.operations() == oracle.plan().operations());
    SymbolicSimulator sim(l.scene, l.truth);
    const SimulationReport report = sim.run(rebuilt);
    for (const Violation& v : report.violations) MESSAGE(to_string(v.code) << ": " << v.message);
    CHECK(report.violations.empty());
    CHECK(report.goal_judged);
    CHECK(report.goal_met);
  }
  CHECK(subgoals >= example_tasks().size());
}

TEST_CASE("idle hands answer a null point and every hand action has a reason") {
  const loaded l = load("cafe");
  OracleModel oracle = oracle_of(l, "pour a tea");
  for (const subgoal_question& q : tuples_requests(l.scene, oracle.plan())) {
    const nlohmann::json j = nlohmann::json::parse(oracle.chat(q.request).text);
    for (const auto& t : j["tuples"])
      for (const char* h : {"right", "left"}) {
        CHECK(t[h].size() == 3);
        CHECK(!t[h]["reason"].get<std::string>().empty());
        if (t[h]["action"] == "idle") CHECK(t[h]["point"].is_null());
      }
  }
}

TEST_CASE("a merged subgoal's goal gets the concatenation of its members' tuples") {
  const loaded l = load("store");
  const Plan plan = exact_plan(l, "heat a lunch box");
  REQUIRE(plan.subgoals.size() >= 2);
  OracleModel oracle(plan);
  const std::vector<subgoal_question> qs = tuples_requests(l.scene, plan);
  // Members 0 and 1 merged, asked at member 1's object point with the scene before member 0.
  const std::string merged = plan.subgoals[0].goal + " and " + plan.subgoals[1].goal;
  Scene scene = l.scene;
  const HandState hands = initial_hand_state(scene);
  const ChatRequest r = tuples_request(scene, hands, plan.task, merged, plan.subgoals[1].object_point, "x");
  const auto tuples = parse_tuples(oracle.chat(r).text);
  REQUIRE(tuples);
  std::vector<BimanualTuple> expected = plan.subgoals[0].tuples;
  expected.insert(expected.end(), plan.subgoals[1].tuples.begin(), plan.subgoals[1].tuples.end());
  REQUIRE(tuples->size() == expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k)
    for (Hand h : {Hand::right, Hand::left}) {
      CHECK((*tuples)[k].of(h).action == expected[k].of(h).action);
      if (expected[k].of(h).action != Primitive::idle) CHECK((*tuples)[k].of(h).point == expected[k].of(h).point);
    }
  CHECK(oracle.runs_named(merged).size() == 1);
}

TEST_CASE("repeated goals are told apart by the object point line, then by their order") {
  Plan p;
  p.scene = "s";
  p.task = "t";
  BimanualTuple a;
  a.right = {Primitive::grasp, 11, "free"};
  BimanualTuple b;
  b.right = {Primitive::press, 21, "free"};
  BimanualTuple c;
  c.left = {Primitive::pull, 31, "free"};
  p.subgoals = {{1, "open it", "s1", {a}}, {2, "open it", "s2", {b}}, {1, "open it", "s3", {c}}};
  OracleModel oracle(p);
  const auto ask = [&](point_id anchor) {
    std::string u = "Stage: tuples\nTask: t\nSubgoal: open it\nSkill: k\nObject point: [" + std::to_string(anchor) +
                    "] thing\nHands: free\nInteraction points:\n";
    return request("bimanual_tuples", u);
  };
  const auto first_point = [&](const ChatResponse& r) {
    const auto t = parse_tuples(r.text);
    REQUIRE(t);
    REQUIRE(t->size() == 1);
    const BimanualTuple& x = t->front();
    return is_active(x.right) ? *x.right.point : *x.left.point;
  };
  // Two subgoals at object point 1 and one at 2: the object point narrows, then plan order decides.
  CHECK(first_point(oracle.chat(ask(1))) == 11);
  CHECK(first_point(oracle.chat(ask(2))) == 21);
  const ChatRequest again = ask(1);
  const ChatResponse third = oracle.chat(again);
  CHECK(first_point(third) == 31);
  // A repair of that question is answered for the same subgoal.
  CHECK(first_point(oracle.chat(repaired(again, third.text, "- tuple 0 (left): zone_violation: ..."))) == 31);
  // A new goal plan starts over.
  (void)oracle.chat(request("bimanual_goal_plan", "Stage: goal plan\nTask: t\nScene: s\nObject points:\n[1] a\n"));
  CHECK(first_point(oracle.chat(ask(1))) == 11);
}

TEST_CASE("the skill choice is the listed candidate equal to the plan's skill, case aside, else candidate 1") {
  const loaded l = load("store");
  OracleModel oracle = oracle_of(l, "heat a lunch box");
  const Subgoal& sg = oracle.plan().subgoals.front();
  std::string shouted = sg.skill;
  for (char& ch : shouted) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  const std::vector<std::string> listed{"wipe a table", "open a drawer", shouted, "press a button"};
  const auto answer = [&](const ChatRequest& r) {
    const ChatResponse resp = oracle.chat(r);
    CHECK(resp.finish_reason == "stop");
    return nlohmann::json::parse(resp.text)["skill"].get<std::string>();
  };
  CHECK(answer(skill_request(l.scene, oracle.plan().task, sg.goal, sg.object_point, listed)) == shouted);
  const std::vector<std::string> without{"wipe a table", "open a drawer", "press a button"};
  CHECK(answer(skill_request(l.scene, oracle.plan().task, sg.goal, sg.object_point, without)) == "wipe a table");
}

TEST_CASE("usage estimates ceil(characters / 4) of prompt and answer") {
  const loaded l = load("kitchen");
  OracleModel oracle = oracle_of(l, "open the jar");
  const ChatRequest r = goal_plan_request(l.scene, "open the jar");
  const ChatResponse resp = oracle.chat(r);
  std::size_t chars = 0;
  for (const Message& m : r.messages) chars += m.text().size();
  CHECK(resp.usage.prompt_tokens == static_cast<std::int64_t>((chars + 3) / 4));
  CHECK(resp.usage.completion_tokens == static_cast<std::int64_t>((resp.text.size() + 3) / 4));
  CHECK(resp.usage.total_tokens == resp.usage.prompt_tokens + resp.usage.completion_tokens);
  CHECK(oracle.calls() == 1);
}

TEST_CASE("a request the oracle does not understand is an error, never a guess") {
  const loaded l = load("store");
  OracleModel oracle = oracle_of(l, "heat a lunch box");
  const Subgoal& sg = oracle.plan().subgoals.front();
  HandState hands = initial_hand_state(l.scene);

  ChatRequest no_schema = goal_plan_request(l.scene, "heat a lunch box");
  no_schema.schema.reset();
  CHECK(throws_error(oracle, no_schema));

  ChatRequest other_schema = goal_plan_request(l.scene, "heat a lunch box");
  other_schema.schema->name = "weather_report";
  CHECK(throws_error(oracle, other_schema));

  ChatRequest no_stage = request("bimanual_goal_plan", "Plan the task, please.");
  CHECK(throws_error(oracle, no_stage));

  ChatRequest mismatch = request("bimanual_tuples", "Stage: goal plan\nTask: x\n");
  CHECK(throws_error(oracle, mismatch));

  CHECK(throws_error(oracle, tuples_request(l.scene, hands, "heat a lunch box", "juggle three oranges", sg.object_point, "k")));
  CHECK(throws_error(oracle, skill_request(l.scene, "heat a lunch box", "juggle three oranges", sg.object_point, {"a"})));
  CHECK(throws_error(oracle, skill_request(l.scene, "heat a lunch box", sg.goal, sg.object_point, {})));

  // The error names what was not understood.
  try {
    (void)oracle.chat(tuples_request(l.scene, hands, "heat a lunch box", "juggle three oranges", sg.object_point, "k"));
  } catch (const bimanual::error& e) {
    CHECK(std::string(e.what()).find("juggle three oranges") != std::string::npos);
  }
}

TEST_CASE("an unknown task is an error naming the scene's tasks") {
  const loaded l = load("store");
  try {
    OracleModel oracle(l.scene, l.truth, "fly to the moon", l.nav);
    FAIL("no error");
  } catch (const bimanual::error& e) {
    const std::string what = e.what();
    CHECK(what.find("fly to the moon") != std::string::npos);
    CHECK(what.find("heat a lunch box") != std::string::npos);
  }
}
