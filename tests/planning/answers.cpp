// Tests of include/bimanual/planning/answers.hpp: each parser accepts a good answer, one in a Markdown code
// fence or a sentence and one with blanks around it, and rejects a bad one with a value (never an exception) whose reason
// names the JSON path and what was expected there: invalid JSON (with line and column), a refusal, an answer
// cut by the token limit, an empty answer, a missing field, a wrong type, an unknown object point (listing the
// scene's ids), an empty list, an unknown primitive, a skill that is no candidate.
#include <bimanual/planning/answers.hpp>

#include "support/rule_scenes.hpp"

#include <doctest/doctest.h>

#include <string>
#include <vector>

using namespace bimanual;
using namespace bimanual::test;

namespace {

/// An answer with text `text` that stopped normally.
ChatResponse answer(std::string text) {
  ChatResponse r;
  r.text = std::move(text);
  r.finish_reason = "stop";
  return r;
}

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

const std::string good_goal_plan =
    R"({"subgoals": [{"object_point": 1, "goal": "grab the cup", "skill": "grab an item with one hand"},
                     {"object_point": 2, "goal": "put the cup in the microwave", "skill": "put an item into a container"}]})";

const std::string good_tuples =
    R"({"tuples": [{"right": {"action": "grasp", "point": 10, "reason": "the right hand is free"},
                    "left": {"action": "idle", "point": null, "reason": "nothing to do"}},
                   {"right": {"action": "lift", "point": 10, "reason": "it holds the cup"},
                    "left": {"action": "grasp", "point": 20, "reason": "the left hand is free"}}]})";

const std::vector<std::string> candidates{"grab an item with one hand", "Open a Door", "press a button"};

/// The ways a good answer may be wrapped: as is, in a fence with or without a language, with blanks around.
std::vector<std::string> wrappings(const std::string& json) {
  return {json, "```json\n" + json + "\n```", "```\n" + json + "\n```", "  \n\t" + json + "\r\n\n ",
          "\n```json\n" + json + "\n```\n"};
}

} // namespace

TEST_CASE("a good goal plan is read in order, also in a Markdown fence or with blanks around it") {
  const Scene s = rules_scene();
  for (const std::string& text : wrappings(good_goal_plan)) {
    CAPTURE(text);
    const auto p = parse_goal_plan(answer(text), s);
    REQUIRE_MESSAGE(p, p.error);
    CHECK(p.error.empty());
    REQUIRE(p.value->size() == 2);
    CHECK((*p.value)[0].object_point == op::table);
    CHECK((*p.value)[0].goal == "grab the cup");
    CHECK((*p.value)[0].skill == "grab an item with one hand");
    CHECK((*p.value)[1].object_point == op::microwave);
    CHECK((*p.value)[1].goal == "put the cup in the microwave");
  }
}

TEST_CASE("a good skill choice is the candidate, matched case-insensitively and returned as the candidate spells it") {
  for (const std::string& text : wrappings(R"({"skill": "press a button"})")) {
    const auto p = parse_skill_choice(answer(text), candidates);
    REQUIRE_MESSAGE(p, p.error);
    CHECK(*p.value == "press a button");
  }
  const auto shouted = parse_skill_choice(answer(R"({"skill": "GRAB AN ITEM WITH ONE HAND"})"), candidates);
  REQUIRE(shouted);
  CHECK(*shouted.value == "grab an item with one hand");
  const auto lower = parse_skill_choice(answer(R"({"skill": "open a door"})"), candidates);
  REQUIRE(lower);
  CHECK(*lower.value == "Open a Door");
}

TEST_CASE("good tuples are read with their actions, points and reasons, also fenced or with blanks") {
  for (const std::string& text : wrappings(good_tuples)) {
    CAPTURE(text);
    const auto p = parse_tuples(answer(text));
    REQUIRE_MESSAGE(p, p.error);
    REQUIRE(p.value->size() == 2);
    const BimanualTuple& a = (*p.value)[0];
    CHECK(a.right.action == Primitive::grasp);
    CHECK(a.right.point == std::optional<point_id>(ip::cup_handle));
    CHECK(a.right.reason == "the right hand is free");
    CHECK(a.left.action == Primitive::idle);
    CHECK_FALSE(a.left.point);
    const BimanualTuple& b = (*p.value)[1];
    CHECK(b.right.action == Primitive::lift);
    CHECK(b.left.action == Primitive::grasp);
    CHECK(b.left.point == std::optional<point_id>(ip::kettle_handle));
  }
  // Point ids are left to the rules: an id the scene lacks is read as written.
  const auto unknown = parse_tuples(answer(
      R"({"tuples": [{"right": {"action": "grasp", "point": 777, "reason": ""}, "left": {"action": "idle", "point": null, "reason": ""}}]})"));
  REQUIRE(unknown);
  CHECK((*unknown.value)[0].right.point == std::optional<point_id>(777));
}

TEST_CASE("invalid JSON is rejected with its line and column, for every parser") {
  const Scene s = rules_scene();
  const std::string bad = "{\"subgoals\": [\n  {\"object_point\": 1,, \"goal\": \"x\"}]}";
  const auto g = parse_goal_plan(answer(bad), s);
  CHECK_FALSE(g);
  CHECK_FALSE(g.value);
  CHECK(has(g.error, "the goal planner's answer: $: expected valid JSON"));
  CHECK(has(g.error, "line 2, column"));
  const auto k = parse_skill_choice(answer("{\"skill\": \"press a button\""), candidates);
  CHECK_FALSE(k);
  CHECK(has(k.error, "the refiner's answer: $: expected valid JSON"));
  CHECK(has(k.error, "line 1, column"));
  const auto t = parse_tuples(answer("{\"tuples\": [}"));
  CHECK_FALSE(t);
  CHECK(has(t.error, "the tuple answer: $: expected valid JSON"));
  CHECK(has(t.error, "line 1, column"));
  // Prose is not JSON; prose around JSON, or a one-line fence, gives the JSON inside (checked as usual).
  CHECK_FALSE(parse_tuples(answer("I would grasp the cup with the right hand.")));
  CHECK(parse_tuples(answer("```json " + good_tuples + "```")));
  CHECK(parse_tuples(answer("Here are the tuples:\n```json\n" + good_tuples + "\n```\nDone.")));
  CHECK(parse_tuples(answer("Sure! " + good_tuples + " Let me know.")));
  CHECK_FALSE(parse_tuples(answer("Sure! {\"tuples\": [} Let me know.")));
  // A key repeated in one object is rejected at its path.
  const auto twice = parse_skill_choice(answer(R"({"skill": "press a button", "skill": "open a door"})"), candidates);
  CHECK_FALSE(twice);
  CHECK(has(twice.error, "$.skill: expected each key at most once"));
}

TEST_CASE("a refusal, an answer cut by the token limit and an empty answer are rejected with what happened") {
  const Scene s = rules_scene();
  ChatResponse refused = answer("");
  refused.refusal = "I can't help with that.";
  ChatResponse cut = answer(good_goal_plan.substr(0, 30));
  cut.finish_reason = "length";
  // Even a complete-looking answer cut by length is not trusted.
  ChatResponse cut_whole = answer(good_goal_plan);
  cut_whole.finish_reason = "length";
  for (const ChatResponse* r : {&refused, &cut, &cut_whole}) {
    CHECK_FALSE(parse_goal_plan(*r, s));
    CHECK_FALSE(parse_skill_choice(*r, candidates));
    CHECK_FALSE(parse_tuples(*r));
  }
  CHECK(parse_goal_plan(refused, s).error == "the model refused: I can't help with that.");
  CHECK(has(parse_tuples(cut).error, "cut by the token limit (finish_reason \"length\")"));
  CHECK(has(parse_skill_choice(cut_whole, candidates).error, "token limit"));
  for (const std::string& text : {std::string(), std::string("  \n\t "), std::string("```json\n```")}) {
    CAPTURE(text);
    const auto p = parse_tuples(answer(text));
    CHECK_FALSE(p);
    CHECK(p.error == "the answer is empty; a JSON object was expected");
    CHECK(parse_goal_plan(answer(text), s).error == p.error);
    CHECK(parse_skill_choice(answer(text), candidates).error == p.error);
  }
}

TEST_CASE("a goal plan with a missing field or a wrong type is rejected at its path") {
  const Scene s = rules_scene();
  struct bad_case {
    const char* text;
    const char* reason;
  };
  const std::vector<bad_case> cases{
      {R"([1, 2])", "the goal planner's answer: $: expected an object, got an array"},
      {R"({"plan": []})", "$: expected a field \"subgoals\", got none"},
      {R"({"subgoals": {"object_point": 1}})", "$.subgoals: expected an array, got an object"},
      {R"({"subgoals": ["grab the cup"]})", "$.subgoals[0]: expected an object, got the string \"grab the cup\""},
      {R"({"subgoals": [{"goal": "grab the cup", "skill": "grab"}]})",
       "$.subgoals[0]: expected a field \"object_point\", got none"},
      {R"({"subgoals": [{"object_point": 1, "goal": "a", "skill": "b"}, {"object_point": 2, "skill": "b"}]})",
       "$.subgoals[1]: expected a field \"goal\", got none"},
      {R"({"subgoals": [{"object_point": 1, "goal": "grab the cup"}]})",
       "$.subgoals[0]: expected a field \"skill\", got none"},
      {R"({"subgoals": [{"object_point": "1", "goal": "grab the cup", "skill": "grab"}]})",
       "$.subgoals[0].object_point: expected an integer, got the string \"1\""},
      {R"({"subgoals": [{"object_point": 1.5, "goal": "grab the cup", "skill": "grab"}]})",
       "$.subgoals[0].object_point: expected an integer, got the number 1.5"},
      {R"({"subgoals": [{"object_point": 1, "goal": 7, "skill": "grab"}]})",
       "$.subgoals[0].goal: expected a string, got the number 7"},
      {R"({"subgoals": [{"object_point": 1, "goal": "grab the cup", "skill": null}]})",
       "$.subgoals[0].skill: expected a string, got null"},
      {R"({"subgoals": [{"object_point": 1, "goal": "", "skill": "grab"}]})",
       "$.subgoals[0].goal: expected a subgoal in words"},
      {R"({"subgoals": []})", "$.subgoals: expected at least one subgoal"},
  };
  for (const bad_case& c : cases) {
    CAPTURE(c.text);
    const auto p = parse_goal_plan(answer(c.text), s);
    CHECK_FALSE(p);
    CHECK_MESSAGE(has(p.error, c.reason), p.error);
  }
}

TEST_CASE("a goal plan naming an object point the scene lacks is rejected, listing the scene's ids") {
  const Scene s = rules_scene();
  for (const char* id : {"99", "0", "-1", "4"}) {
    CAPTURE(id);
    const auto p = parse_goal_plan(
        answer(std::string(R"({"subgoals": [{"object_point": 1, "goal": "a", "skill": "b"}, {"object_point": )") + id +
               R"(, "goal": "c", "skill": "d"}]})"),
        s);
    CHECK_FALSE(p);
    CHECK(has(p.error, "$.subgoals[1].object_point: expected one of the scene's object point ids (1, 2, 3), got the "
                       "number " +
                           std::string(id)));
  }
  // An interaction point's id is no object point either.
  CHECK_FALSE(parse_goal_plan(answer(R"({"subgoals": [{"object_point": 10, "goal": "a", "skill": "b"}]})"), s));
  // Too large for 64 bits.
  const auto huge =
      parse_goal_plan(answer(R"({"subgoals": [{"object_point": 18446744073709551615, "goal": "a", "skill": "b"}]})"), s);
  CHECK_FALSE(huge);
  CHECK(has(huge.error, "$.subgoals[0].object_point: expected an integer that fits in 64 bits"));
}

TEST_CASE("a skill choice that is no candidate, or not a string, is rejected naming the candidates") {
  const auto p = parse_skill_choice(answer(R"({"skill": "juggle three cups"})"), candidates);
  CHECK_FALSE(p);
  CHECK(has(p.error, "the refiner's answer: $.skill: expected one of the candidates \"grab an item with one hand\", "
                     "\"Open a Door\", \"press a button\", got the string \"juggle three cups\""));
  // Near misses are no match: no prefix, no trimming inside the name.
  CHECK_FALSE(parse_skill_choice(answer(R"({"skill": "press a button twice"})"), candidates));
  CHECK_FALSE(parse_skill_choice(answer(R"({"skill": " press a button"})"), candidates));
  const auto number = parse_skill_choice(answer(R"({"skill": 2})"), candidates);
  CHECK_FALSE(number);
  CHECK(has(number.error, "$.skill: expected a string, got the number 2"));
  const auto missing = parse_skill_choice(answer(R"({"choice": "press a button"})"), candidates);
  CHECK_FALSE(missing);
  CHECK(has(missing.error, "$: expected a field \"skill\", got none"));
  const auto list = parse_skill_choice(answer(R"(["press a button"])"), candidates);
  CHECK_FALSE(list);
  CHECK(has(list.error, "$: expected an object, got an array"));
  // With no candidates nothing can be chosen.
  CHECK_FALSE(parse_skill_choice(answer(R"({"skill": "press a button"})"), std::vector<std::string>{}));
}

TEST_CASE("tuples with a missing hand, a wrong type, an unknown primitive or none at all are rejected at their path") {
  struct bad_case {
    const char* text;
    const char* reason;
  };
  const std::vector<bad_case> cases{
      {R"("grasp")", "the tuple answer: $: expected an object, got the string \"grasp\""},
      {R"({"steps": []})", "$: expected a field \"tuples\", got none"},
      {R"({"tuples": []})", "$.tuples: expected at least one tuple"},
      {R"({"tuples": {"right": {}}})", "$.tuples: expected an array, got an object"},
      {R"({"tuples": [{"right": {"action": "grasp", "point": 10, "reason": ""}}]})",
       "$.tuples[0]: expected a field \"left\", got none"},
      {R"({"tuples": [{"right": "grasp", "left": {"action": "idle", "point": null, "reason": ""}}]})",
       "$.tuples[0].right: expected an object, got the string \"grasp\""},
      {R"({"tuples": [{"right": {"point": 10, "reason": ""}, "left": {"action": "idle", "point": null, "reason": ""}}]})",
       "$.tuples[0].right: expected a field \"action\", got none"},
      {R"({"tuples": [{"right": {"action": "grab", "point": 10, "reason": ""}, "left": {"action": "idle", "point": null, "reason": ""}}]})",
       "$.tuples[0].right.action: expected one of idle, grasp, release, put, press, push, pull, lift, rotate, pour, got "
       "the string \"grab\""},
      {R"({"tuples": [{"right": {"action": "idle", "point": null, "reason": ""}, "left": {"action": "GRASP", "point": 20, "reason": ""}}]})",
       "$.tuples[0].left.action: expected one of idle, grasp"},
      {R"({"tuples": [{"right": {"action": 3, "point": 10, "reason": ""}, "left": {"action": "idle", "point": null, "reason": ""}}]})",
       "$.tuples[0].right.action: expected a primitive name (one of idle, grasp"},
      {R"({"tuples": [{"right": {"action": "grasp", "point": "10", "reason": ""}, "left": {"action": "idle", "point": null, "reason": ""}}]})",
       "$.tuples[0].right.point: expected an interaction point id (an integer) or null, got the string \"10\""},
      {R"({"tuples": [{"right": {"action": "grasp", "point": 10, "reason": ""}, "left": {"action": "idle", "point": null, "reason": ""}},
                      {"right": {"action": "lift", "point": 10, "reason": 5}, "left": {"action": "idle", "point": null, "reason": ""}}]})",
       "$.tuples[1].right.reason: expected a string, got the number 5"},
  };
  for (const bad_case& c : cases) {
    CAPTURE(c.text);
    const auto p = parse_tuples(answer(c.text));
    CHECK_FALSE(p);
    CHECK_FALSE(p.value);
    CHECK_MESSAGE(has(p.error, c.reason), p.error);
  }
}

TEST_CASE("no parser throws, whatever the answer") {
  const Scene s = rules_scene();
  const std::vector<std::string> texts{"",
                                       "null",
                                       "[]",
                                       "{}",
                                       "\"text\"",
                                       "1e999",
                                       "{\"tuples\": [1e999]}",
                                       "{\"subgoals\": [{\"object_point\": -9223372036854775808, \"goal\": \"a\", "
                                       "\"skill\": \"b\"}]}",
                                       std::string("{\"skill\": \"\xff\xfe\"}"),
                                       std::string(1, '\0'),
                                       std::string(2000, '['),
                                       "```",
                                       "```json\n{\"tuples\": [{\"right\": null, \"left\": null}]}\n```",
                                       good_goal_plan.substr(0, good_goal_plan.size() / 2)};
  for (const std::string& t : texts) {
    CAPTURE(t.substr(0, 60));
    ChatResponse r = answer(t);
    CHECK_NOTHROW((void)parse_goal_plan(r, s));
    CHECK_NOTHROW((void)parse_skill_choice(r, candidates));
    CHECK_NOTHROW((void)parse_tuples(r));
    CHECK_FALSE(parse_goal_plan(r, s));
    CHECK_FALSE(parse_skill_choice(r, candidates));
    CHECK_FALSE(parse_tuples(r));
    CHECK(!parse_tuples(r).error.empty());
  }
  // A number too large for a double is rejected at its own path.
  CHECK(has(parse_tuples(answer("{\"tuples\": [1e999]}")).error, "$.tuples[0]: expected a finite number"));
}

TEST_CASE("Parsed says ok or fail and keeps the reason") {
  const Parsed<int> ok = Parsed<int>::ok(3);
  CHECK(static_cast<bool>(ok));
  CHECK(*ok.value == 3);
  CHECK(ok.error.empty());
  const Parsed<int> bad = Parsed<int>::fail("why");
  CHECK_FALSE(static_cast<bool>(bad));
  CHECK(bad.error == "why");
}
