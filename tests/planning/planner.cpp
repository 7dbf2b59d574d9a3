// The model-driven planner with a scripted model (a test fixture, in process) on the code-built rules
// scene: the stages and their order, repair of each failure mode, the ablation switches, the bounds,
// and the failures that return no plan. The same pipeline over real HTTP is in tests/model/pipeline.cpp.
#include <bimanual/eval/oracle_model.hpp>
#include <bimanual/planning/planner.hpp>
#include <bimanual/skills/library.hpp>

#include "support/example_scenes.hpp"
#include "support/rule_scenes.hpp"
#include "support/scripted_model.hpp"

#include <doctest/doctest.h>

#include <deque>
#include <optional>
#include <stdexcept>
#include <string>

using namespace bimanual;
using namespace bimanual::test;

namespace {

const SkillLibrary& skills() {
  static const SkillLibrary lib = load_skill_library(BIMANUAL_SKILLS_DIR);
  return lib;
}

/// The text of the stage message ("Stage: ...") of a request.
std::string stage_text(const ChatRequest& r) {
  for (auto it = r.messages.rbegin(); it != r.messages.rend(); ++it) {
    const std::string t = it->text();
    if (t.rfind("Stage: ", 0) == 0) return t;
  }
  return {};
}

/// The first candidate's name listed in a skill-choice request.
std::string first_candidate(const ChatRequest& r) {
  const std::string t = stage_text(r);
  const auto at = t.find("\n1. ");
  REQUIRE(at != std::string::npos);
  const auto begin = at + 4;
  const auto end = t.find_first_of(":\n", begin);
  return t.substr(begin, end - begin);
}

std::string goal_answer(point_id at, const std::string& goal, const std::string& skill) {
  return R"({"subgoals": [{"object_point": )" + std::to_string(at) + R"(, "goal": ")" + goal + R"(", "skill": ")" +
         skill + R"("}]})";
}

std::string action(const char* a, std::optional<point_id> p) {
  return std::string(R"({"action": ")") + a + R"(", "point": )" + (p ? std::to_string(*p) : "null") +
         R"(, "reason": "scripted"})";
}

std::string tuple_json(const char* r, std::optional<point_id> rp, const char* l, std::optional<point_id> lp) {
  return R"({"right": )" + action(r, rp) + R"(, "left": )" + action(l, lp) + "}";
}

std::string tuples_answer(std::initializer_list<std::string> tuples) {
  std::string out = R"({"tuples": [)";
  bool first = true;
  for (const auto& t : tuples) {
    out += (first ? "" : ", ") + t;
    first = false;
  }
  return out + "]}";
}

/// A scripted model that answers every skill choice with its first candidate and the rest from a queue.
struct fixture_model {
  scripted_model inner;
  std::deque<std::string> answers;
  ChatResponse chat(const ChatRequest& r) {
    if (r.schema && r.schema->name == skill_choice_schema_name) {
      inner.then(R"({"skill": ")" + first_candidate(r) + R"("})");
    } else {
      REQUIRE_MESSAGE(!answers.empty(), "no scripted answer left for " << stage_text(r).substr(0, 40));
      inner.then(answers.front());
      answers.pop_front();
    }
    return inner.chat(r);
  }
};

using test_planner = basic_planner<fixture_model&, HashingEmbedder, StraightLineNavigator>;

test_planner make(fixture_model& m, PlannerOptions o = {}) {
  return test_planner(m, skills(), HashingEmbedder{}, StraightLineNavigator{}, o);
}

const std::string grab_cup = goal_answer(op::table, "grab the cup", "grab an item with one hand");

} // namespace

TEST_CASE("the pipeline asks goal plan, skill choice and tuples in order and returns a verified plan") {
  fixture_model m;
  m.answers = {grab_cup, tuples_answer({tuple_json("grasp", ip::cup_handle, "idle", std::nullopt)})};
  auto planner = make(m);
  const PlannerResult r = planner.plan(rules_scene(), "pick up the cup");
  REQUIRE_MESSAGE(r.ok(), r.message);
  CHECK(r.plan->operations() == 1);
  CHECK(r.plan->subgoals.at(0).object_point == op::table);
  CHECK(r.plan->task == "pick up the cup");
  CHECK(skills().contains(r.plan->subgoals[0].skill));
  REQUIRE(r.trace.call_count() == 3);
  CHECK(r.trace.calls[0].stage == PlanStage::goal_plan);
  CHECK(r.trace.calls[1].stage == PlanStage::skill_choice);
  CHECK(r.trace.calls[2].stage == PlanStage::tuples);
  CHECK(r.trace.repair_count() == 0);
  CHECK(r.trace.usage().prompt_tokens == 30);
  // The tuples prompt carries the zone-labelled descriptors, the hands and two prototypes.
  const std::string t = stage_text(m.inner.requests()[2]);
  CHECK(t.find("Zone = right") != std::string::npos);
  CHECK(t.find("Hands: ") != std::string::npos);
  CHECK(t.find("Tuple template:") != std::string::npos);
  CHECK(m.inner.requests()[2].schema->name == tuples_schema_name);
  // The stable preamble is the same first message in every call.
  CHECK(m.inner.requests()[0].messages[0] == m.inner.requests()[2].messages[0]);
}

TEST_CASE("malformed JSON from the goal planner is repaired with the parse error") {
  fixture_model m;
  m.answers = {R"({"subgoals": [{"object_point": 1, "goal": )", grab_cup,
               tuples_answer({tuple_json("grasp", ip::cup_handle, "idle", std::nullopt)})};
  auto planner = make(m);
  const PlannerResult r = planner.plan(rules_scene(), "pick up the cup");
  REQUIRE_MESSAGE(r.ok(), r.message);
  CHECK(r.trace.repair_count() == 1);
  CHECK_FALSE(r.trace.calls[0].accepted());
  const ChatRequest& repair = m.inner.requests()[1];
  REQUIRE(repair.messages.size() == 5);
  CHECK(repair.messages[3].role == Role::assistant);
  CHECK(repair.messages[4].text().find("Repair:") == 0);
  CHECK(repair.messages[4].text().find("JSON") != std::string::npos);
}

TEST_CASE("a hallucinated object point is sent back naming the scene's ids") {
  fixture_model m;
  m.answers = {goal_answer(99, "grab the cup", "grab an item"), grab_cup,
               tuples_answer({tuple_json("grasp", ip::cup_handle, "idle", std::nullopt)})};
  auto planner = make(m);
  const PlannerResult r = planner.plan(rules_scene(), "pick up the cup");
  REQUIRE_MESSAGE(r.ok(), r.message);
  const std::string why = m.inner.requests()[1].messages.back().text();
  CHECK(why.find("object_point") != std::string::npos);
  CHECK(why.find("1, 2, 3") != std::string::npos);
}

TEST_CASE("a hallucinated interaction point is repaired from the rules' unknown_point") {
  fixture_model m;
  m.answers = {grab_cup, tuples_answer({tuple_json("grasp", 777, "idle", std::nullopt)}),
               tuples_answer({tuple_json("grasp", ip::cup_handle, "idle", std::nullopt)})};
  auto planner = make(m);
  const PlannerResult r = planner.plan(rules_scene(), "pick up the cup");
  REQUIRE_MESSAGE(r.ok(), r.message);
  CHECK(r.trace.calls[2].rejection.find("unknown_point") != std::string::npos);
  CHECK(r.trace.calls[3].repair == 1);
}

TEST_CASE("a wrong zone is repaired: the left hand may not take a right-zone point") {
  fixture_model m;
  m.answers = {grab_cup, tuples_answer({tuple_json("idle", std::nullopt, "grasp", ip::cup_handle)}),
               tuples_answer({tuple_json("grasp", ip::cup_handle, "idle", std::nullopt)})};
  auto planner = make(m);
  const PlannerResult r = planner.plan(rules_scene(), "pick up the cup");
  REQUIRE_MESSAGE(r.ok(), r.message);
  CHECK(r.trace.calls[2].rejection.find("zone_violation") != std::string::npos);
  CHECK(r.plan->subgoals[0].tuples[0].right.action == Primitive::grasp);
}

TEST_CASE("both hands on one object that is not two-handed is repaired") {
  fixture_model m;
  m.answers = {goal_answer(op::table, "grab the bottle", "grab an item with one hand"),
               tuples_answer({tuple_json("grasp", ip::bottle_body, "grasp", ip::bottle_body)}),
               tuples_answer({tuple_json("grasp", ip::bottle_body, "idle", std::nullopt)})};
  auto planner = make(m);
  const PlannerResult r = planner.plan(rules_scene(), "pick up the bottle");
  REQUIRE_MESSAGE(r.ok(), r.message);
  CHECK(r.trace.calls[2].rejection.find("conflict") != std::string::npos);
}

TEST_CASE("a drift to one hand is repaired: a holding hand may not grasp again") {
  fixture_model m;
  m.answers = {goal_answer(op::table, "grab the cup and the bottle", "grab two items with two hands"),
               tuples_answer({tuple_json("grasp", ip::cup_handle, "idle", std::nullopt),
                              tuple_json("grasp", ip::bottle_body, "idle", std::nullopt)}),
               tuples_answer({tuple_json("grasp", ip::cup_handle, "grasp", ip::bottle_body)})};
  auto planner = make(m);
  const PlannerResult r = planner.plan(rules_scene(), "pick up the cup and the bottle");
  REQUIRE_MESSAGE(r.ok(), r.message);
  CHECK(r.trace.calls[2].rejection.find("hand_busy") != std::string::npos);
  CHECK(r.trace.calls[2].rejection.find("tuple 2") != std::string::npos);
  CHECK(r.plan->operations() == 1);
}

TEST_CASE("an inverted pour is repaired from affordance_mismatch") {
  fixture_model m;
  m.answers = {goal_answer(op::table, "pour the kettle into the cup", "pour from container a to container b"),
               tuples_answer({tuple_json("grasp", ip::cup_handle, "grasp", ip::kettle_handle),
                              tuple_json("idle", std::nullopt, "pour", ip::kettle_handle)}),
               tuples_answer({tuple_json("grasp", ip::cup_handle, "grasp", ip::kettle_handle),
                              tuple_json("idle", std::nullopt, "pour", ip::cup_opening)})};
  auto planner = make(m);
  const PlannerResult r = planner.plan(rules_scene(), "pour the kettle into the cup");
  REQUIRE_MESSAGE(r.ok(), r.message);
  CHECK(r.trace.calls[2].rejection.find("affordance_mismatch") != std::string::npos);
}

TEST_CASE("an answer cut by the token limit is asked again") {
  struct cut_once {
    fixture_model m;
    bool cut = false;
    ChatResponse chat(const ChatRequest& r) {
      ChatResponse a = m.chat(r);
      if (!cut && r.schema && r.schema->name == tuples_schema_name) {
        cut = true;
        a.text = a.text.substr(0, 20);
        a.finish_reason = "length";
      }
      return a;
    }
  } model;
  const std::string good = tuples_answer({tuple_json("grasp", ip::cup_handle, "idle", std::nullopt)});
  model.m.answers = {grab_cup, good, good};
  basic_planner planner(model, skills(), HashingEmbedder{}, StraightLineNavigator{});
  const PlannerResult r = planner.plan(rules_scene(), "pick up the cup");
  REQUIRE_MESSAGE(r.ok(), r.message);
  CHECK(r.trace.calls[2].rejection.find("token limit") != std::string::npos);
}

TEST_CASE("repairs are bounded: an answer still wrong after the last repair is a failure with its violations") {
  fixture_model m;
  PlannerOptions o;
  o.max_repairs = 2;
  const std::string bad = tuples_answer({tuple_json("idle", std::nullopt, "grasp", ip::cup_handle)});
  m.answers = {grab_cup, bad, bad, bad};
  auto planner = make(m, o);
  const PlannerResult r = planner.plan(rules_scene(), "pick up the cup");
  CHECK_FALSE(r.ok());
  CHECK(r.failure == PlanFailure::tuples_rejected);
  CHECK(has(r.violations, ViolationCode::zone_violation, Who::left));
  CHECK(r.failed_subgoal == std::optional<std::size_t>(0));
  CHECK(r.trace.count(PlanStage::tuples) == 3);
  CHECK(m.answers.empty());
}

TEST_CASE("w/o repair: the first rejected answer ends the run") {
  fixture_model m;
  PlannerOptions o;
  o.repair = false;
  m.answers = {grab_cup, tuples_answer({tuple_json("idle", std::nullopt, "grasp", ip::cup_handle)})};
  auto planner = make(m, o);
  const PlannerResult r = planner.plan(rules_scene(), "pick up the cup");
  CHECK(r.failure == PlanFailure::tuples_rejected);
  CHECK(r.trace.call_count() == 3);
  CHECK(r.trace.repair_count() == 0);
}

TEST_CASE("an unusable goal plan after the last repair is goal_plan_unusable") {
  fixture_model m;
  PlannerOptions o;
  o.max_repairs = 1;
  m.answers = {"not json", "{\"subgoals\": []}"};
  auto planner = make(m, o);
  const PlannerResult r = planner.plan(rules_scene(), "pick up the cup");
  CHECK(r.failure == PlanFailure::goal_plan_unusable);
  CHECK(r.message.find("at least one subgoal") != std::string::npos);
}

TEST_CASE("an unusable skill choice falls back to the best retrieved candidate") {
  struct bad_choice {
    fixture_model m;
    ChatResponse chat(const ChatRequest& r) {
      ChatResponse a = m.chat(r);
      if (r.schema && r.schema->name == skill_choice_schema_name) a.text = R"({"skill": "juggle three cups"})";
      return a;
    }
  } model;
  model.m.answers = {grab_cup, tuples_answer({tuple_json("grasp", ip::cup_handle, "idle", std::nullopt)})};
  PlannerOptions o;
  o.max_repairs = 1;
  basic_planner planner(model, skills(), HashingEmbedder{}, StraightLineNavigator{}, o);
  const PlannerResult r = planner.plan(rules_scene(), "pick up the cup");
  REQUIRE_MESSAGE(r.ok(), r.message);
  CHECK(r.trace.count(PlanStage::skill_choice) == 2);
  CHECK(r.trace.calls[1].rejection.find("one of the candidates") != std::string::npos);
  CHECK(skills().contains(r.plan->subgoals[0].skill));
}

TEST_CASE("w/o Skill RAG: no refiner call and no prototypes") {
  fixture_model m;
  PlannerOptions o;
  o.skill_rag = false;
  m.answers = {grab_cup, tuples_answer({tuple_json("grasp", ip::cup_handle, "idle", std::nullopt)})};
  auto planner = make(m, o);
  const PlannerResult r = planner.plan(rules_scene(), "pick up the cup");
  REQUIRE_MESSAGE(r.ok(), r.message);
  CHECK(r.trace.count(PlanStage::skill_choice) == 0);
  CHECK(r.plan->subgoals[0].skill == "grab an item with one hand");
  CHECK(stage_text(m.inner.requests()[1]).find("Tuple template:") == std::string::npos);
}

TEST_CASE("w/o VPG descriptors: the tuples prompt shows object names and states only") {
  fixture_model m;
  PlannerOptions o;
  o.prompt.vpg_descriptors = false;
  m.answers = {grab_cup, tuples_answer({tuple_json("grasp", ip::cup_handle, "idle", std::nullopt)})};
  auto planner = make(m, o);
  const PlannerResult r = planner.plan(rules_scene(), "pick up the cup");
  REQUIRE_MESSAGE(r.ok(), r.message);
  const std::string t = stage_text(m.inner.requests()[2]);
  const auto begin = t.find("Interaction points:\n");
  const auto end = t.find("Examples");
  REQUIRE(begin != std::string::npos);
  const std::string points = t.substr(begin, end - begin);
  CHECK(points.find("[10] Object = cup, State = ") != std::string::npos);
  CHECK(points.find("Affordance =") == std::string::npos);
  CHECK(points.find("Zone =") == std::string::npos);
  CHECK(points.find("Part =") == std::string::npos);
}

TEST_CASE("merging joins adjacent subgoals into one stance; w/o BSP keeps them apart") {
  const std::string two = R"({"subgoals": [{"object_point": 1, "goal": "grab the cup", "skill": "grab an item"},
      {"object_point": 1, "goal": "grab the bottle", "skill": "grab an item"}]})";
  const std::string both = tuples_answer({tuple_json("grasp", ip::cup_handle, "grasp", ip::bottle_body)});
  {
    fixture_model m;
    m.answers = {two, both};
    auto planner = make(m);
    const PlannerResult r = planner.plan(rules_scene(), "pick up the cup and the bottle");
    REQUIRE_MESSAGE(r.ok(), r.message);
    CHECK(r.merge.subgoals.size() == 1);
    CHECK(r.plan->subgoals[0].goal == "grab the cup and grab the bottle");
    CHECK(stage_text(m.inner.requests()[0]).find("Adjacency") != std::string::npos);
  }
  {
    fixture_model m;
    PlannerOptions o;
    o.merging = false;
    m.answers = {two, tuples_answer({tuple_json("grasp", ip::cup_handle, "idle", std::nullopt)}),
                 tuples_answer({tuple_json("idle", std::nullopt, "grasp", ip::bottle_body)})};
    auto planner = make(m, o);
    const PlannerResult r = planner.plan(rules_scene(), "pick up the cup and the bottle");
    REQUIRE_MESSAGE(r.ok(), r.message);
    CHECK(r.plan->subgoals.size() == 2);
    CHECK(r.plan->operations() == 2);
    // The second subgoal's prompt sees the cup in the right hand.
    CHECK(stage_text(m.inner.requests().back()).find("Right hand: holding cup") != std::string::npos);
  }
}

TEST_CASE("a model call that throws ends the run as model_unavailable, with the call in the trace") {
  struct down {
    ChatResponse chat(const ChatRequest&) { throw std::runtime_error("connection refused"); }
  } model;
  basic_planner planner(model, skills(), HashingEmbedder{}, StraightLineNavigator{});
  const PlannerResult r = planner.plan(rules_scene(), "pick up the cup");
  CHECK(r.failure == PlanFailure::model_unavailable);
  CHECK(r.message.find("connection refused") != std::string::npos);
  REQUIRE(r.trace.call_count() == 1);
  CHECK(r.trace.calls[0].failure == "connection refused");
}

TEST_CASE("an object point the navigator cannot reach is a failure naming it") {
  struct walls {
    NavigationPath path(const Pose&, const Vec3&) const { return failed_path(PathStatus::unreachable); }
  };
  fixture_model m;
  m.answers = {grab_cup};
  basic_planner planner(m, skills(), HashingEmbedder{}, walls{});
  const PlannerResult r = planner.plan(rules_scene(), "pick up the cup");
  CHECK(r.failure == PlanFailure::unreachable);
  CHECK(r.message.find("object point 1 (table)") != std::string::npos);
}

TEST_CASE("the trace serializes every call with its stage, answer and totals") {
  fixture_model m;
  m.answers = {grab_cup, tuples_answer({tuple_json("idle", std::nullopt, "grasp", ip::cup_handle)}),
               tuples_answer({tuple_json("grasp", ip::cup_handle, "idle", std::nullopt)})};
  auto planner = make(m);
  const PlannerResult r = planner.plan(rules_scene(), "pick up the cup");
  const auto j = trace_to_json(r.trace);
  REQUIRE(j["calls"].size() == 4);
  CHECK(j["calls"][0]["stage"] == "goal_plan");
  CHECK(j["calls"][3]["repair"] == 1);
  CHECK(j["calls"][2]["rejection"].get<std::string>().find("zone_violation") != std::string::npos);
  CHECK(j["totals"]["calls"] == 4);
  CHECK(j["totals"]["repairs"] == 1);
  CHECK(j["totals"]["prompt_tokens"] == 40);
}

TEST_CASE("with world truth, a valid plan that misses the goal sends the goal plan back") {
  // The oracle answers every stage from the exact plan, except that its first goal plan drops the last
  // subgoal: the tuples are valid, the world says the goal does not hold, and the goal plan is repaired.
  struct forgetful {
    OracleModel oracle;
    bool dropped = false;
    ChatResponse chat(const ChatRequest& r) {
      ChatResponse a = oracle.chat(r);
      if (!dropped && r.schema && r.schema->name == goal_plan_schema_name) {
        dropped = true;
        nlohmann::json j = nlohmann::json::parse(a.text);
        j["subgoals"].erase(j["subgoals"].size() - 1);
        a.text = j.dump();
      }
      return a;
    }
  };
  const example_scene s = load_example_scene("store");
  forgetful model{OracleModel(s.scene, s.truth, "heat a lunch box", s.nav)};
  basic_planner planner(model, example_skills(), HashingEmbedder{}, s.nav);
  const PlannerResult r = planner.plan(s.scene, "heat a lunch box", &s.truth);
  REQUIRE_MESSAGE(r.ok(), r.message);
  CHECK(r.goal_judged);
  CHECK(r.plan->operations() == model.oracle.plan().operations());
  REQUIRE(r.trace.count(PlanStage::goal_plan) == 2);
  const ModelCall* second = nullptr;
  for (const ModelCall& c : r.trace.calls)
    if (c.stage == PlanStage::goal_plan && c.repair == 1) second = &c;
  REQUIRE(second);
  CHECK(second->request.messages.back().text().find("does not reach the task's goal") != std::string::npos);

  // Without repair the same run ends as goal_unmet, naming the goal.
  forgetful again{OracleModel(s.scene, s.truth, "heat a lunch box", s.nav)};
  PlannerOptions o;
  o.repair = false;
  basic_planner strict(again, example_skills(), HashingEmbedder{}, s.nav, o);
  const PlannerResult f = strict.plan(s.scene, "heat a lunch box", &s.truth);
  CHECK(f.failure == PlanFailure::goal_unmet);
  CHECK(has(f.violations, ViolationCode::goal_unmet));
}
