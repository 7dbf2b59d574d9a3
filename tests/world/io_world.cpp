// Tests of include/bimanual/io/world.hpp (the scene file's world section) and of compile_world's checks.
#include <bimanual/io/world.hpp>

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <string>

using namespace bimanual;
using nlohmann::json;

namespace {

const std::string kitchen_path = std::string(BIMANUAL_SOURCE_DIR) + "/tests/data/world/kitchen.json";

json kitchen() { return json::parse(io::detail::read_text_file(kitchen_path)); }

/// The error a scene document gets, checking the JSON path it names.
std::string error_of(const json& doc, const std::string& json_path) {
  try {
    (void)io::parse_world_scene(doc.dump(), "bad.json");
  } catch (const parse_error& e) {
    CHECK(e.file() == "bad.json");
    CHECK(e.json_path() == json_path);
    return e.what();
  }
  FAIL("the document loaded");
  return {};
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

/// Index of the action entry for (point, action) in the kitchen.
std::size_t action_at(const json& doc, int point, const std::string& action) {
  const auto& a = doc["world"]["actions"];
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i]["point"] == point && a[i]["action"] == action) return i;
  FAIL("no such action");
  return 0;
}

} // namespace

TEST_CASE("io world: the kitchen loads with its objects, actions and tasks") {
  const io::WorldScene ws = io::load_world_scene(kitchen_path);
  const WorldTruth& w = ws.truth;
  CHECK(ws.scene.name == "test_kitchen");
  CHECK(w.fits(ws.scene));

  // Declared objects first, in file order, then the scene's others.
  REQUIRE(w.objects().size() >= 11);
  CHECK(w.objects()[0].name == "microwave");
  CHECK(w.objects()[0].declared);
  const object_index cup = *w.find_object("cup");
  CHECK_FALSE(w.object(cup).declared);
  CHECK(w.object(cup).mobility == Mobility::movable);

  const WorldObject& mw = w.object(*w.find_object("microwave"));
  CHECK(mw.mobility == Mobility::fixed);
  CHECK(w.value_name(mw.initial(*w.symbols().find_key("door"))) == "closed");
  CHECK(mw.initial(*w.symbols().find_key("temperature")) == none_value);
  REQUIRE(mw.access.size() == 1);
  CHECK(mw.access[0].text == "microwave.door == open");
  CHECK(mw.points.size() == 3);

  const WorldObject& milk = w.object(*w.find_object("milk"));
  CHECK(milk.relation == Relation::in);
  CHECK(milk.relation_object == *w.find_object("fridge"));
  CHECK(w.object(*w.find_object("crate")).mobility == Mobility::two_handed);

  // Actions: looked up by point index and primitive.
  const auto handle = *w.point_index(21);
  const ActionRule* pull = w.rule(handle, Primitive::pull);
  REQUIRE(pull);
  CHECK(pull->point == 21);
  CHECK(pull->object == *w.find_object("microwave"));
  CHECK(pull->preconditions.size() == 1);
  CHECK(pull->effects.size() == 1);
  CHECK(w.rule(handle, Primitive::press) == nullptr);
  const ActionRule* press = w.rule(*w.point_index(23), Primitive::press);
  REQUIRE(press);
  REQUIRE(press->effects.size() == 1);
  CHECK(press->effects[0].when.size() == 2);
  CHECK(press->effects[0].then.size() == 2);
  CHECK(press->effects[0].then[1].kind == Assignment::Kind::each_in);

  // put relations: the rule's place, else the part name.
  CHECK(w.put_relation(*w.point_index(22)) == Relation::in);
  CHECK(w.put_relation(*w.point_index(41)) == Relation::on);
  CHECK(w.put_relation(*w.point_index(14)) == Relation::on);
  CHECK(w.put_relation(*w.point_index(71)) == Relation::in); // "opening", no rule for put

  // Tasks match their instruction or alias, case-insensitively, spaces folded.
  REQUIRE(w.find_task("Heat a Lunch Box"));
  CHECK(w.find_task("  warm up   the lunch box ") == w.find_task("heat a lunch box"));
  CHECK(w.find_task("heat a lunch") == nullptr);
  CHECK(w.find_task("make a coffee")->goal.size() == 1);
}

TEST_CASE("io world: a scene without a world loads with load_scene_with_world, not with load_world_scene") {
  json doc = kitchen();
  doc.erase("world");
  const io::SceneWithWorld sw = io::parse_scene_with_world(doc.dump(), "plain.json");
  CHECK_FALSE(sw.world.has_value());
  CHECK(sw.scene.interaction_points.size() == 16);
  const std::string m = error_of(doc, "$");
  CHECK(contains(m, "expected a field \"world\""));
  CHECK(io::load_scene_with_world(kitchen_path).world.has_value());
}

TEST_CASE("io world: a malformed condition names the file, the JSON path and what was expected") {
  json doc = kitchen();
  doc["world"]["actions"][3]["requires"] = json::array({"microwave.door = open"});
  const std::string m = error_of(doc, "$.world.actions[3].requires[0]");
  CHECK(contains(m, "bad.json: $.world.actions[3].requires[0]: expected a condition such as \"microwave.door == open\""));
  CHECK(contains(m, "got \"microwave.door = open\""));
}

TEST_CASE("io world: unknown objects in conditions and effects are rejected") {
  json doc = kitchen();
  doc["world"]["actions"][0]["effects"][0] = "oven.door = open";
  CHECK(contains(error_of(doc, "$.world.actions[0].effects[0]"), "\"oven\" in \"oven.door = open\""));

  json when = kitchen();
  when["world"]["actions"][action_at(when, 23, "press")]["effects"][0]["when"][1] = "any in oven";
  (void)error_of(when, "$.world.actions[3].effects[0].when[1]");

  json access = kitchen();
  access["world"]["objects"][0]["access"][0] = "door == open";
  CHECK(contains(error_of(access, "$.world.objects[0].access[0]"), "\"door\""));

  json goal = kitchen();
  goal["world"]["tasks"][0]["goal"][0] = "lunchbox.temperature == hot";
  (void)error_of(goal, "$.world.tasks[0].goal[0]");
}

TEST_CASE("io world: unknown points, unknown, idle or unafforded actions are rejected") {
  json point = kitchen();
  point["world"]["actions"][0]["point"] = 99;
  CHECK(contains(error_of(point, "$.world.actions[0].point"), "the id 99, which no interaction point has"));

  json action = kitchen();
  action["world"]["actions"][0]["action"] = "yank";
  CHECK(contains(error_of(action, "$.world.actions[0].action"), "expected one of idle, grasp"));

  json idle = kitchen();
  idle["world"]["actions"][0]["action"] = "idle";
  CHECK(contains(error_of(idle, "$.world.actions[0].action"), "an action other than idle"));

  json unafforded = kitchen();
  unafforded["world"]["actions"][0]["action"] = "rotate";
  CHECK(contains(error_of(unafforded, "$.world.actions[0].action"), "an action that point 21 affords (push, pull)"));
}

TEST_CASE("io world: a second entry for one (point, action) is rejected naming the first") {
  json doc = kitchen();
  doc["world"]["actions"].push_back({{"point", 21}, {"action", "pull"}, {"effects", json::array()}});
  const std::size_t last = doc["world"]["actions"].size() - 1;
  const std::string m = error_of(doc, "$.world.actions[" + std::to_string(last) + "]");
  CHECK(contains(m, "one entry per (point, action)"));
  CHECK(contains(m, "first at $.world.actions[0]"));
}

TEST_CASE("io world: duplicate object names and unknown mobility are rejected") {
  json dup = kitchen();
  dup["world"]["objects"].push_back({{"name", "fridge"}});
  const std::string m = error_of(dup, "$.world.objects[11].name");
  CHECK(contains(m, "already used at $.world.objects[1].name"));

  json mob = kitchen();
  mob["world"]["objects"][0]["mobility"] = "bolted";
  CHECK(contains(error_of(mob, "$.world.objects[0].mobility"), "expected one of movable, fixed, two_handed"));
}

TEST_CASE("io world: place is for put only and must be in or on") {
  json doc = kitchen();
  doc["world"]["actions"][0]["place"] = "in";
  CHECK(contains(error_of(doc, "$.world.actions[0].place"), "place is for put only"));

  json bad = kitchen();
  bad["world"]["actions"][action_at(bad, 22, "put")]["place"] = "under";
  CHECK(contains(error_of(bad, "$.world.actions[2].place"), "expected in or on"));
}

TEST_CASE("io world: a task needs a non-empty goal, an instruction, and texts no other task uses") {
  json empty = kitchen();
  empty["world"]["tasks"][1]["goal"] = json::array();
  CHECK(contains(error_of(empty, "$.world.tasks[1].goal"), "a non-empty array of conditions"));

  json none = kitchen();
  none["world"]["tasks"][1].erase("goal");
  (void)error_of(none, "$.world.tasks[1]");

  json same = kitchen();
  same["world"]["tasks"][1]["aliases"] = json::array({"Warm up the lunch box"});
  CHECK(contains(error_of(same, "$.world.tasks[1].aliases[0]"), "already used at $.world.tasks[0].aliases[0]"));

  json self = kitchen();
  self["world"]["tasks"][1]["goal"][0] = "self.contains == coffee";
  CHECK(contains(error_of(self, "$.world.tasks[1].goal[0]"), "\"self\" in a goal"));
}

TEST_CASE("io world: unknown fields, wrong types and bad locations are rejected") {
  json field = kitchen();
  field["world"]["actions"][0]["require"] = json::array({"microwave.door == closed"});
  CHECK(contains(error_of(field, "$.world.actions[0]"), "a field \"require\""));

  json top = kitchen();
  top["world"]["goals"] = json::array();
  (void)error_of(top, "$.world");

  json value = kitchen();
  value["world"]["objects"][0]["state"]["door"] = 1;
  CHECK(contains(error_of(value, "$.world.objects[0].state.door"), "a state value as a string"));

  json key = kitchen();
  key["world"]["objects"][0]["state"]["door state"] = "open";
  (void)error_of(key, "$.world.objects[0].state");

  json loc = kitchen();
  loc["world"]["objects"][2]["location"] = {{"in", "cellar"}};
  CHECK(contains(error_of(loc, "$.world.objects[2].location.in"), "\"cellar\""));

  json loc2 = kitchen();
  loc2["world"]["objects"][2]["location"] = {{"beside", "fridge"}};
  CHECK(contains(error_of(loc2, "$.world.objects[2].location"), "{\"in\": \"OBJECT\"}"));

  json itself = kitchen();
  itself["world"]["objects"][2]["location"] = {{"on", "milk"}};
  CHECK(contains(error_of(itself, "$.world.objects[2].location.on"), "another object"));

  json then = kitchen();
  then["world"]["actions"][action_at(then, 23, "press")]["effects"][0]["then"] = json::array();
  CHECK(contains(error_of(then, "$.world.actions[3].effects[0].then"), "at least one effect"));

  json effect = kitchen();
  effect["world"]["actions"][0]["effects"][0] = 5;
  CHECK(contains(error_of(effect, "$.world.actions[0].effects[0]"), "expected an effect"));
}

TEST_CASE("io world: an object held at the start has no location") {
  json doc = kitchen();
  doc["hands"] = {{"right", 32}, {"left", nullptr}};
  CHECK(contains(error_of(doc, "$.world.objects[2].location"), "which the scene's hands hold"));
}

TEST_CASE("io world: a world built in code compiles with the same checks and paths") {
  const Scene scene = io::load_scene(kitchen_path);
  WorldSpec spec;
  spec.objects.push_back({"microwave", Mobility::fixed, {{"door", "closed"}}, {"self.door == open"}, std::nullopt});
  spec.actions.push_back({21, Primitive::pull, {"microwave.door == closed"}, {{false, {}, {"microwave.door = open"}}}, std::nullopt});
  spec.tasks.push_back({"open the microwave", {}, {"microwave.door == open"}});
  const WorldTruth w = compile_world(spec, scene, "<code>");
  CHECK(w.actions().size() == 1);
  CHECK(w.tasks().size() == 1);
  CHECK(w.object(*w.find_object("microwave")).mobility == Mobility::fixed);
  CHECK(w.object(*w.find_object("cup")).mobility == Mobility::movable);

  spec.actions[0].effects[0].then[0] = "microwave.door == open";
  try {
    (void)compile_world(spec, scene, "<code>");
    FAIL("compiled");
  } catch (const parse_error& e) {
    CHECK(e.file() == "<code>");
    CHECK(e.json_path() == "$.world.actions[0].effects[0]");
  }
}
