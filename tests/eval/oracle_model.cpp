// Tests of include/bimanual/eval/oracle_model.hpp over the questions the planner really asks (planning/prompts.hpp):
// on every example task the oracle's goal plan is the exact plan's subgoals, its tuples for each subgoal rebuild a
// plan the simulator runs with no violation and the goal met, a merged subgoal gets its members' tuples in order,
// the skill choice follows the plan's skill, repairs are answered for the same subgoal, the simulated prompt cache
// serves the shared preamble, and a request it does not understand is an error.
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

OracleModel oracle_of(const example_scene& s, const std::string& task) {
  OracleOptions o;
  o.skills = &chooser();
  return OracleModel(s.scene, s.truth, task, s.nav, o);
}

/// A code-built prototype that only names a candidate.
SkillPrototype candidate(std::string name) {
  SkillPrototype k;
  k.name = std::move(name);
  k.description = "a canonical skill";
  k.sequence = {TemplateTuple{}};
  return k;
}

/// The skill choice question of subgoal `sg` among candidates named `names`.
ChatRequest skill_question(const example_scene& s, const std::string& task, const std::string& goal, point_id anchor,
                           const std::vector<std::string>& names) {
  std::vector<SkillPrototype> protos;
  for (const std::string& n : names) protos.push_back(candidate(n));
  std::vector<const SkillPrototype*> ptrs;
  for (const SkillPrototype& k : protos) ptrs.push_back(&k);
  return skill_choice_ask(s.scene, task, goal, "do it", anchor, ptrs);
}

/// The tuples of an answer, which must parse.
std::vector<BimanualTuple> tuples_of(const ChatResponse& r) {
  const auto p = parse_tuples(r);
  REQUIRE_MESSAGE(p, p.error);
  return *p.value;
}

bool throws_error(OracleModel& m, const ChatRequest& r, const std::string& naming = {}) {
  try {
    (void)m.chat(r);
  } catch (const bimanual::error& e) {
    CHECK_MESSAGE(std::string(e.what()).find(naming) != std::string::npos, e.what());
    return true;
  }
  return false;
}

} // namespace

TEST_CASE("the oracle's goal plan is the exact plan's subgoals, for every example task") {
  for (const example_task& tc : example_tasks()) {
    CAPTURE(tc.task);
    const example_scene s = load_example_scene(tc.scene);
    OracleModel oracle = oracle_of(s, tc.task);
    const Plan expected = exact_plan(s, tc.task);
    const ChatResponse r = oracle.chat(goal_plan_ask(s.scene, tc.task));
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
    // The planner's own parser accepts it.
    const auto parsed = parse_goal_plan(r, s.scene);
    REQUIRE_MESSAGE(parsed, parsed.error);
    CHECK(parsed.value->size() == expected.subgoals.size());
  }
}

TEST_CASE("the oracle's tuples for each subgoal form a plan the simulator runs with no violation and the goal met") {
  std::size_t subgoals = 0;
  for (const example_task& tc : example_tasks()) {
    CAPTURE(tc.task);
    const example_scene s = load_example_scene(tc.scene);
    OracleModel oracle = oracle_of(s, tc.task);
    const auto goals = parse_goal_plan(oracle.chat(goal_plan_ask(s.scene, tc.task)), s.scene);
    REQUIRE_MESSAGE(goals, goals.error);
    // The plan rebuilt only from the oracle's answers.
    Plan rebuilt;
    rebuilt.scene = s.scene.name;
    rebuilt.task = tc.task;
    for (const SubgoalTriplet& g : *goals.value) rebuilt.subgoals.push_back({g.object_point, g.goal, g.skill, {}});
    for (const subgoal_question& q : tuples_requests(s, rebuilt)) {
      const std::vector<BimanualTuple> tuples = tuples_of(oracle.chat(q.request));
      CHECK(!tuples.empty());
      rebuilt.subgoals[q.subgoal].tuples = tuples;
      ++subgoals;
    }
    CHECK(rebuilt.operations() == oracle.plan().operations());
    SymbolicSimulator sim(s.scene, s.truth);
    const SimulationReport report = sim.run(rebuilt);
    for (const Violation& v : report.violations) MESSAGE(to_string(v.code) << ": " << v.message);
    CHECK(report.violations.empty());
    CHECK(report.goal_judged);
    CHECK(report.goal_met);
  }
  CHECK(subgoals >= example_tasks().size());
}

TEST_CASE("idle hands answer a null point and every hand action has a reason") {
  const example_scene s = load_example_scene("cafe");
  OracleModel oracle = oracle_of(s, "pour a tea");
  for (const subgoal_question& q : tuples_requests(s, oracle.plan())) {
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
  const example_scene s = load_example_scene("store");
  const Plan plan = exact_plan(s, "heat a lunch box");
  REQUIRE(plan.subgoals.size() >= 2);
  OracleModel oracle(plan);
  // Members 0 and 1 merged, asked at member 1's object point with the world before member 0.
  const std::string merged = plan.subgoals[0].goal + " and " + plan.subgoals[1].goal;
  const Plan nothing_yet;
  const ChatRequest r = tuples_ask(s, nothing_yet, plan.task, merged, plan.subgoals[1].object_point, "x");
  const std::vector<BimanualTuple> tuples = tuples_of(oracle.chat(r));
  std::vector<BimanualTuple> expected = plan.subgoals[0].tuples;
  expected.insert(expected.end(), plan.subgoals[1].tuples.begin(), plan.subgoals[1].tuples.end());
  REQUIRE(tuples.size() == expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k)
    for (Hand h : {Hand::right, Hand::left}) {
      CHECK(tuples[k].of(h).action == expected[k].of(h).action);
      if (expected[k].of(h).action != Primitive::idle) CHECK(tuples[k].of(h).point == expected[k].of(h).point);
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
  Scene scene;
  scene.name = "s";
  scene.object_points = {ObjectPoint{1, "thing", Vec3(0, 0, 1), std::nullopt},
                         ObjectPoint{2, "other thing", Vec3(3, 0, 1), std::nullopt}};
  const auto ask = [&](point_id anchor) {
    return tuples_request(scene, SubgoalPrompt{"t", "open it", "k", scene.find_object_point(anchor)}, StanceView{}, {});
  };
  const auto first_point = [&](const ChatResponse& r) {
    const std::vector<BimanualTuple> t = tuples_of(r);
    REQUIRE(t.size() == 1);
    const BimanualTuple& x = t.front();
    return is_active(x.right) ? *x.right.point : *x.left.point;
  };
  // Two subgoals at object point 1 and one at 2: the object point narrows, then plan order decides.
  CHECK(first_point(oracle.chat(ask(1))) == 11);
  CHECK(first_point(oracle.chat(ask(2))) == 21);
  const ChatRequest again = ask(1);
  const ChatResponse third = oracle.chat(again);
  CHECK(first_point(third) == 31);
  // A repair of that question is answered for the same subgoal.
  const std::vector<Violation> v{{0, Who::left, ViolationCode::zone_violation, "..."}};
  CHECK(first_point(oracle.chat(repair_request(again, third.text, describe_violations(v, 0)))) == 31);
  // A new goal plan starts over.
  (void)oracle.chat(goal_plan_request(scene, "t", "", initial_hand_state(scene)));
  CHECK(first_point(oracle.chat(ask(1))) == 11);
}

TEST_CASE("the skill choice is the listed candidate equal to the plan's skill, case aside, else candidate 1") {
  const example_scene s = load_example_scene("store");
  OracleModel oracle = oracle_of(s, "heat a lunch box");
  const Subgoal& sg = oracle.plan().subgoals.front();
  std::string shouted = sg.skill;
  for (char& ch : shouted) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  const std::vector<std::string> listed{"wipe a table", "open a drawer", shouted, "press a button"};
  const auto answer = [&](const ChatRequest& r, const std::vector<std::string>& names) {
    const ChatResponse resp = oracle.chat(r);
    CHECK(resp.finish_reason == "stop");
    const auto choice = parse_skill_choice(resp, names); // the planner's parser, exact spelling back
    REQUIRE_MESSAGE(choice, choice.error);
    CHECK(*choice.value == nlohmann::json::parse(resp.text)["skill"].get<std::string>());
    return *choice.value;
  };
  CHECK(answer(skill_question(s, oracle.plan().task, sg.goal, sg.object_point, listed), listed) == shouted);
  const std::vector<std::string> without{"wipe a table", "open a drawer", "press a button"};
  CHECK(answer(skill_question(s, oracle.plan().task, sg.goal, sg.object_point, without), without) == "wipe a table");
  // Among the candidates the planner retrieves for the plan's skill, the plan's skill itself.
  const std::vector<const SkillPrototype*> top = retrieved(sg.skill, 10);
  REQUIRE(!top.empty());
  const ChatRequest real = skill_choice_ask(s.scene, oracle.plan().task, sg.goal, sg.skill, sg.object_point, top);
  CHECK(answer(real, names_of(top)) == sg.skill);
}

TEST_CASE("usage estimates ceil(characters / 4) of prompt and answer") {
  const example_scene s = load_example_scene("kitchen");
  OracleModel oracle = oracle_of(s, "open the jar");
  const ChatRequest r = goal_plan_ask(s.scene, "open the jar");
  const ChatResponse resp = oracle.chat(r);
  std::size_t chars = 0;
  for (const Message& m : r.messages) chars += m.text().size();
  CHECK(resp.usage.prompt_tokens == static_cast<std::int64_t>((chars + 3) / 4));
  CHECK(resp.usage.completion_tokens == static_cast<std::int64_t>((resp.text.size() + 3) / 4));
  CHECK(resp.usage.total_tokens == resp.usage.prompt_tokens + resp.usage.completion_tokens);
  CHECK(oracle.calls() == 1);
}

TEST_CASE("the simulated prompt cache serves the shared preamble of the planner's prompts") {
  const example_scene s = load_example_scene("store");
  OracleModel oracle = oracle_of(s, "heat a lunch box");
  const Plan& plan = oracle.plan();
  // A first prompt is never cached; a later one of the same scene shares at least the preamble.
  const ChatResponse first = oracle.chat(goal_plan_ask(s.scene, plan.task));
  CHECK(first.usage.cached_tokens == 0);
  std::int64_t cached = 0;
  for (const subgoal_question& q : tuples_requests(s, plan)) {
    const ChatResponse r = oracle.chat(q.request);
    CHECK(r.usage.cached_tokens % OracleModel::cache_block_tokens == 0);
    CHECK(r.usage.cached_tokens <= r.usage.prompt_tokens);
    if (r.usage.prompt_tokens >= OracleModel::cache_min_tokens) {
      const std::int64_t preamble = static_cast<std::int64_t>(q.request.messages[0].text().size() / 4);
      CHECK(r.usage.cached_tokens >= preamble / OracleModel::cache_block_tokens * OracleModel::cache_block_tokens);
    }
    cached += r.usage.cached_tokens;
  }
  CHECK(cached > 0);
}

TEST_CASE("a request the oracle does not understand is an error, never a guess") {
  const example_scene s = load_example_scene("store");
  OracleModel oracle = oracle_of(s, "heat a lunch box");
  const Subgoal& sg = oracle.plan().subgoals.front();
  const Plan nothing_yet;

  ChatRequest no_schema = goal_plan_ask(s.scene, "heat a lunch box");
  no_schema.schema.reset();
  CHECK(throws_error(oracle, no_schema, "(none)"));

  ChatRequest other_schema = goal_plan_ask(s.scene, "heat a lunch box");
  other_schema.schema->name = "weather_report";
  CHECK(throws_error(oracle, other_schema, "weather_report"));

  // No message starts with "Stage: ": the preamble and a free-form question only.
  ChatRequest no_stage = goal_plan_ask(s.scene, "heat a lunch box");
  no_stage.messages = {no_stage.messages.front(), Message::user("Plan the task, please.")};
  CHECK(throws_error(oracle, no_stage, "no message starts with"));

  ChatRequest mismatch = goal_plan_ask(s.scene, "x");
  mismatch.schema = tuples_schema();
  CHECK(throws_error(oracle, mismatch, "asks for stage \"tuples\""));

  CHECK(throws_error(oracle, tuples_ask(s, nothing_yet, "heat a lunch box", "juggle three oranges", sg.object_point, "k"),
                     "juggle three oranges"));
  CHECK(throws_error(oracle, skill_question(s, "heat a lunch box", "juggle three oranges", sg.object_point, {"a"}),
                     "juggle three oranges"));
  CHECK(throws_error(oracle, skill_question(s, "heat a lunch box", sg.goal, sg.object_point, {}), "Candidates:"));
}

TEST_CASE("an unknown task is an error naming the scene's tasks") {
  const example_scene s = load_example_scene("store");
  try {
    OracleModel oracle(s.scene, s.truth, "fly to the moon", s.nav);
    FAIL("no error");
  } catch (const bimanual::error& e) {
    const std::string what = e.what();
    CHECK(what.find("fly to the moon") != std::string::npos);
    CHECK(what.find("heat a lunch box") != std::string::npos);
  }
}
