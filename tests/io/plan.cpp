// Tests of include/bimanual/io/plan.hpp.
#include <bimanual/io/plan.hpp>

#include "io/io_support.hpp"

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

using namespace bimanual;
using io_test::check_error;
using io_test::expect_parse_error;
using nlohmann::json;

namespace {

const std::string label = "plan.json";
const std::string primitive_list = "one of idle, grasp, release, put, press, push, pull, lift, rotate, pour";

/// A plan with every field the format defines (5 tuples over 2 subgoals).
json full_plan() { return io_test::fixture_json("good-full-plan.json"); }

/// The parse_error of `doc` as a plan.
parse_error plan_error(const json& doc) {
  return expect_parse_error([&] { (void)io::parse_plan(doc.dump(), label); });
}

} // namespace

TEST_CASE("a plan with only the required fields loads with the documented defaults") {
  const Plan p = io::load_plan(io_test::fixture("good-minimal-plan.json"));
  CHECK(p.scene.empty());
  CHECK(p.task.empty());
  REQUIRE(p.subgoals.size() == 1);
  const Subgoal& s = p.subgoals[0];
  CHECK(s.object_point == 3);
  CHECK(s.goal == "grab the lunch box");
  CHECK(s.skill.empty());
  REQUIRE(s.tuples.size() == 1);
  CHECK(s.tuples[0].right.action == Primitive::grasp);
  CHECK(s.tuples[0].right.point == std::optional<point_id>(31));
  CHECK(s.tuples[0].right.reason.empty());
  CHECK(s.tuples[0].left.action == Primitive::idle);
  CHECK_FALSE(s.tuples[0].left.point.has_value());
  CHECK(s.tuples[0].left.reason.empty());
  CHECK(p.operations() == 1);
}

TEST_CASE("every plan field is read into the plan") {
  const Plan p = io::load_plan(io_test::fixture("good-full-plan.json"));
  CHECK(p.scene == "convenience_store");
  CHECK(p.task == "heat a lunch box");
  REQUIRE(p.subgoals.size() == 2);
  CHECK(p.subgoals[1].object_point == 4);
  CHECK(p.subgoals[1].skill == "open a hinged door while holding an item");
  REQUIRE(p.subgoals[1].tuples.size() == 4);
  const BimanualTuple& t = p.subgoals[1].tuples[0];
  CHECK(t.right.action == Primitive::idle);
  CHECK(t.right.point == std::optional<point_id>(31));  // idle may name the held point
  CHECK(t.right.reason == "keep holding the lunch box");
  CHECK(t.left.action == Primitive::pull);
  CHECK(t.left.point == std::optional<point_id>(41));
  CHECK(p.subgoals[1].tuples[2].right.action == Primitive::release);
  CHECK_FALSE(p.subgoals[1].tuples[2].right.point.has_value());
  CHECK(p.operations() == 5);
}

TEST_CASE("every primitive name is accepted as an action") {
  for (Primitive prim : all_primitives) {
    INFO(to_string(prim));
    json doc = full_plan();
    doc["subgoals"][0]["tuples"][0]["left"]["action"] = std::string(to_string(prim));
    CHECK(io::parse_plan(doc.dump(), label).subgoals[0].tuples[0].left.action == prim);
  }
}

TEST_CASE("a plan naming points the scene lacks, or breaking the rules, still loads") {
  const Plan p = io::load_plan(io_test::fixture("good-plan-with-violations.json"));
  REQUIRE(p.subgoals.size() == 2);
  CHECK(p.subgoals[0].object_point == 99);
  CHECK(p.subgoals[0].tuples[0].right.point == std::optional<point_id>(12345));
  CHECK(p.subgoals[0].tuples[0].left.action == Primitive::grasp);
  CHECK_FALSE(p.subgoals[0].tuples[0].left.point.has_value());
  CHECK(p.subgoals[1].tuples.empty());
  CHECK(p.operations() == 2);
}

TEST_CASE("an empty plan loads") {
  const Plan p = io::parse_plan(R"({"format": "bimanual-plan/1", "subgoals": [], "operations": 0})", label);
  CHECK(p.subgoals.empty());
  CHECK(p.operations() == 0);
}

TEST_CASE("unknown fields are ignored at every level of a plan") {
  json doc = full_plan();
  doc["model"] = "some-model";
  doc["subgoals"][0]["confidence"] = 0.9;
  doc["subgoals"][0]["tuples"][0]["note"] = "first";
  doc["subgoals"][0]["tuples"][0]["right"]["duration_s"] = 1.5;
  const Plan p = io::parse_plan(doc.dump(), label);
  CHECK(p.operations() == 5);
}

TEST_CASE("plan rejection: invalid JSON names the line and column") {
  const parse_error e =
      expect_parse_error([&] { (void)io::parse_plan("{\"format\": \"bimanual-plan/1\",\n\"subgoals\": [}", label); });
  check_error(e, label, "$", "valid JSON");
  CHECK(e.got().find("line 2, column 14") != std::string::npos);
  check_error(expect_parse_error([&] { (void)io::parse_plan("", label); }), label, "$", "valid JSON");
}

TEST_CASE("plan rejection: a missing or wrong format tag") {
  json doc = full_plan();
  doc.erase("format");
  check_error(plan_error(doc), label, "$", "a field \"format\" with the value \"bimanual-plan/1\"");
  doc["format"] = "bimanual-scene/1";
  check_error(plan_error(doc), label, "$.format", "\"bimanual-plan/1\"");
  check_error(plan_error(json("plan")), label, "$", "an object");
}

TEST_CASE("plan rejection: each missing required field") {
  json doc = full_plan();
  doc.erase("subgoals");
  check_error(plan_error(doc), label, "$", "a field \"subgoals\"");
  for (const char* field : {"object_point", "goal", "tuples"}) {
    INFO(field);
    doc = full_plan();
    doc["subgoals"][1].erase(field);
    check_error(plan_error(doc), label, "$.subgoals[1]", std::string("a field \"") + field + "\"");
  }
  for (const char* hand : {"right", "left"}) {
    INFO(hand);
    doc = full_plan();
    doc["subgoals"][1]["tuples"][2].erase(hand);
    check_error(plan_error(doc), label, "$.subgoals[1].tuples[2]", std::string("a field \"") + hand + "\"");
  }
  doc = full_plan();
  doc["subgoals"][0]["tuples"][0]["left"].erase("action");
  check_error(plan_error(doc), label, "$.subgoals[0].tuples[0].left", "a field \"action\"");
}

TEST_CASE("plan rejection: wrong types") {
  struct Case {
    json::json_pointer where;
    json value;
    std::string path;
    std::string expected;
  };
  const std::vector<Case> cases{
      {json::json_pointer("/scene"), 1, "$.scene", "a string"},
      {json::json_pointer("/task"), json::array(), "$.task", "a string"},
      {json::json_pointer("/subgoals"), json::object(), "$.subgoals", "an array"},
      {json::json_pointer("/subgoals/0"), "grab", "$.subgoals[0]", "an object"},
      {json::json_pointer("/subgoals/0/object_point"), "3", "$.subgoals[0].object_point", "an integer"},
      {json::json_pointer("/subgoals/0/object_point"), 3.5, "$.subgoals[0].object_point", "an integer"},
      {json::json_pointer("/subgoals/0/goal"), 5, "$.subgoals[0].goal", "a string"},
      {json::json_pointer("/subgoals/0/skill"), false, "$.subgoals[0].skill", "a string"},
      {json::json_pointer("/subgoals/1/tuples"), "none", "$.subgoals[1].tuples", "an array"},
      {json::json_pointer("/subgoals/1/tuples/3"), json::array(), "$.subgoals[1].tuples[3]", "an object"},
      {json::json_pointer("/subgoals/1/tuples/3/left"), "press", "$.subgoals[1].tuples[3].left", "an object"},
      {json::json_pointer("/subgoals/1/tuples/3/left/action"), 4, "$.subgoals[1].tuples[3].left.action",
       "a primitive name (" + primitive_list + ")"},
      {json::json_pointer("/subgoals/1/tuples/3/left/point"), "44", "$.subgoals[1].tuples[3].left.point",
       "an interaction point id (an integer) or null"},
      {json::json_pointer("/subgoals/1/tuples/3/left/point"), 44.5, "$.subgoals[1].tuples[3].left.point",
       "an interaction point id (an integer) or null"},
      {json::json_pointer("/subgoals/1/tuples/3/left/reason"), 1, "$.subgoals[1].tuples[3].left.reason", "a string"},
      {json::json_pointer("/operations"), "five", "$.operations", "a count of tuples (an integer of at least 0)"},
      {json::json_pointer("/operations"), -5, "$.operations", "a count of tuples (an integer of at least 0)"},
  };
  for (const auto& c : cases) {
    INFO(c.path);
    json doc = full_plan();
    doc[c.where] = c.value;
    check_error(plan_error(doc), label, c.path, c.expected);
  }
}

TEST_CASE("plan rejection: an unknown primitive") {
  json doc = full_plan();
  doc["subgoals"][1]["tuples"][1]["left"]["action"] = "grab";
  const parse_error e = plan_error(doc);
  check_error(e, label, "$.subgoals[1].tuples[1].left.action", primitive_list);
  CHECK(e.got() == "the string \"grab\"");
}

TEST_CASE("plan rejection: operations that do not count the tuples say the count") {
  json doc = full_plan();
  doc["operations"] = 4;
  const parse_error e = plan_error(doc);
  check_error(e, label, "$.operations", "the number of tuples over all subgoals, 5");
  CHECK(e.got() == "the number 4");
  doc.erase("operations");  // absent is fine
  CHECK(io::parse_plan(doc.dump(), label).operations() == 5);
  doc["operations"] = nullptr;  // null is the same as absent
  CHECK(io::parse_plan(doc.dump(), label).operations() == 5);
}

TEST_CASE("a rejected plan leaves the caller's plan as it was") {
  Plan p = io::load_plan(io_test::fixture("good-minimal-plan.json"));
  json doc = full_plan();
  doc["operations"] = 1;
  CHECK_THROWS_AS(p = io::parse_plan(doc.dump(), label), parse_error);
  CHECK(p.subgoals.size() == 1);
  CHECK(p.task.empty());
}

TEST_CASE("load_plan names the path in errors and reports unreadable files") {
  const std::string path = io_test::fixture("bad-plan-unknown-action.json");
  CHECK(expect_parse_error([&] { (void)io::load_plan(path); }).file() == path);
  CHECK_THROWS_AS((void)io::load_plan(io_test::fixture("no-such-plan.json")), file_error);
}

TEST_CASE("plan_to_json includes operations and writes every default") {
  const Plan p = io::load_plan(io_test::fixture("good-minimal-plan.json"));
  const json j = io::plan_to_json(p);
  CHECK(j["format"] == "bimanual-plan/1");
  CHECK(j["operations"] == 1);
  CHECK(j["scene"] == "");
  CHECK(j["task"] == "");
  CHECK(j["subgoals"][0]["skill"] == "");
  CHECK(j["subgoals"][0]["tuples"][0]["left"]["point"].is_null());
  CHECK(j["subgoals"][0]["tuples"][0]["left"]["reason"] == "");
}

TEST_CASE("a saved plan loads back identical") {
  io_test::scratch_dir dir;
  for (const char* name : {"good-minimal-plan.json", "good-full-plan.json", "good-plan-with-violations.json"}) {
    INFO(name);
    const Plan a = io::load_plan(io_test::fixture(name));
    const std::string path = dir.file(std::string("copy-") + name);
    io::save_plan(path, a);
    const Plan b = io::load_plan(path);
    io_test::check_equal(a, b);
    CHECK(io::plan_to_json(a) == io::plan_to_json(b));
    const std::string first = io_test::read_file(path);
    CHECK(first.rfind("{\n  \"format\": \"bimanual-plan/1\",", 0) == 0);
    io::save_plan(path, b);
    CHECK(io_test::read_file(path) == first);
    CHECK_FALSE(std::filesystem::exists(path + ".tmp"));
  }
}

TEST_CASE("a plan built in code round-trips through save and load") {
  Plan p;
  p.scene = "cafe";
  p.task = "pour a tea";
  Subgoal s;
  s.object_point = 2;
  s.goal = "pour tea into the cup";
  s.skill = "pour from one container into another";
  BimanualTuple t;
  t.right = {Primitive::pour, 22, "the teapot is held in the right hand"};
  t.left = {Primitive::idle, std::nullopt, "steady"};
  s.tuples = {t, t};
  s.tuples[1].right = {Primitive::release, std::nullopt, ""};
  p.subgoals.push_back(s);
  io_test::scratch_dir dir;
  const std::string path = dir.file("plan.json");
  io::save_plan(path, p);
  const Plan back = io::load_plan(path);
  io_test::check_equal(p, back);
  CHECK(nlohmann::json::parse(io_test::read_file(path))["operations"] == 2);
}

TEST_CASE("saving a plan into a missing folder is a file_error") {
  io_test::scratch_dir dir;
  const Plan p = io::load_plan(io_test::fixture("good-minimal-plan.json"));
  CHECK_THROWS_AS(io::save_plan(dir.file("missing/plan.json"), p), file_error);
}
