// Tests of include/bimanual/planning/prompts.hpp: the answer schemas are what OpenAI's strict mode accepts,
// every request is [shared preamble, stage instructions, stage message] with the preamble identical across the
// stages of one scene, the stage messages carry the wire contract's lines, the "w/o VPG" point lines, the
// prototypes as few-shot examples, repair asks that keep the conversation as a prefix, the violation text, and
// the sampling options.
#include <bimanual/core/describe.hpp>
#include <bimanual/graph/adjacency.hpp>
#include <bimanual/graph/describe.hpp>
#include <bimanual/planning/prompts.hpp>
#include <bimanual/skills/library.hpp>

#include "support/rule_scenes.hpp"

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <set>
#include <string>
#include <string_view>
#include <vector>

using namespace bimanual;
using namespace bimanual::test;

namespace {

/// The lines of `text`, without their line ends.
std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    out.push_back(text.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

/// True when `text` has the line `line` exactly.
bool has_line(const std::string& text, const std::string& line) {
  for (const std::string& l : lines_of(text))
    if (l == line) return true;
  return false;
}

/// The lines that follow the line `header`, up to the first one that does not start with `lead`.
std::vector<std::string> section(const std::string& text, const std::string& header, const std::string& lead) {
  const std::vector<std::string> ls = lines_of(text);
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < ls.size() && ls[i] != header) ++i;
  for (++i; i < ls.size() && ls[i].rfind(lead, 0) == 0; ++i) out.push_back(ls[i]);
  return out;
}

/// Checks that every object schema under `s` has additionalProperties false and requires every property, as
/// OpenAI's strict structured outputs demand; returns the number of object schemas seen.
std::size_t check_strict(const nlohmann::json& s, const std::string& where) {
  std::size_t objects = 0;
  CAPTURE(where);
  REQUIRE(s.is_object());
  if (s.contains("type") && s["type"] == "object") {
    ++objects;
    REQUIRE(s.contains("properties"));
    REQUIRE(s.contains("required"));
    CHECK(s.contains("additionalProperties"));
    CHECK(s.value("additionalProperties", true) == false);
    std::set<std::string> properties, required;
    for (const auto& [k, v] : s["properties"].items()) {
      properties.insert(k);
      objects += check_strict(v, where + "." + k);
    }
    for (const auto& r : s["required"]) required.insert(r.get<std::string>());
    CHECK(properties == required);
    CHECK(s["required"].size() == required.size());
  }
  if (s.contains("items")) objects += check_strict(s["items"], where + "[]");
  return objects;
}

/// The names of `all_primitives`, in order.
std::vector<std::string> primitive_names_in_order() {
  std::vector<std::string> out;
  for (Primitive p : all_primitives) out.emplace_back(to_string(p));
  return out;
}

/// A code-built prototype: two-handed, with point templates, a held-hand precondition and a reason.
SkillPrototype open_lid_prototype() {
  SkillPrototype k;
  k.name = "open a lid with two hands";
  k.description = "hold a container with one hand and twist its lid off with the other";
  k.coordination = Coordination::bimanual_same_object;
  k.hands = HandPreconditions{HandRequirement::free, HandRequirement::holding};
  k.point_templates = {"Object = Jar, Part = Lid, Affordance = Rotate", "Object = Jar, Part = Body, Affordance = Grasp"};
  TemplateTuple t1;
  t1.right = TemplateAction{Primitive::rotate, "<lid>", "the lid turns"};
  t1.left = TemplateAction{Primitive::idle, "<held container>", ""};
  TemplateTuple t2;
  t2.right = TemplateAction{Primitive::release, std::nullopt, ""};
  t2.left = TemplateAction{Primitive::idle, std::nullopt, ""};
  k.sequence = {t1, t2};
  return k;
}

SkillPrototype named(std::string name, std::string description) {
  SkillPrototype k;
  k.name = std::move(name);
  k.description = std::move(description);
  k.sequence = {TemplateTuple{}};
  return k;
}

/// The goal plan request for the rules scene, its adjacency described as the planner describes it.
ChatRequest goal_request(const Scene& s, const PromptOptions& o = {}) {
  const adjacency_graph graph(s.object_points, 1.5);
  return goal_plan_request(s, "pick up the cup", describe(graph, s.object_points), initial_hand_state(s), o);
}

ChatRequest skill_request(const Scene& s, const std::vector<const SkillPrototype*>& candidates, const PromptOptions& o = {}) {
  const SubgoalPrompt sp{"heat the lunch box", "open the microwave door", "open a door", s.find_object_point(op::microwave)};
  return skill_choice_request(s, sp, candidates, o);
}

ChatRequest tuple_request(const Scene& s, const HandState& hands, const std::vector<SampledPoint>& sample,
                          const std::vector<const SkillPrototype*>& prototypes = {}, const PromptOptions& o = {}) {
  const SubgoalPrompt sp{"pick up the cup", "grab the cup", "grab an item with one hand", s.find_object_point(op::table)};
  return tuples_request(s, sp, StanceView{&s, &hands, &sample}, prototypes, o);
}

} // namespace

TEST_CASE("every answer schema is a strict object schema: no additional properties, every property required") {
  const std::vector<std::string> names{"grab an item", "open a door"};
  const ResponseSchema goal = goal_plan_schema();
  const ResponseSchema skill = skill_choice_schema(names);
  const ResponseSchema tuples = tuples_schema();
  CHECK(goal.name == goal_plan_schema_name);
  CHECK(skill.name == skill_choice_schema_name);
  CHECK(tuples.name == tuples_schema_name);
  for (const ResponseSchema* s : {&goal, &skill, &tuples}) {
    CAPTURE(s->name);
    CHECK(s->strict);
    CHECK(s->schema["type"] == "object");
    CHECK(s->name.size() <= 64);
    CHECK(s->name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_-") == std::string::npos);
  }
  CHECK(check_strict(goal.schema, goal.name) == 2);     // the answer and a subgoal
  CHECK(check_strict(skill.schema, skill.name) == 1);   // the answer
  CHECK(check_strict(tuples.schema, tuples.name) == 4); // the answer, a tuple, the right and the left action
  CHECK(goal.schema["properties"]["subgoals"]["type"] == "array");
  CHECK(goal.schema["properties"]["subgoals"]["items"]["properties"]["object_point"]["type"] == "integer");
}

TEST_CASE("the tuple schema's action enum is exactly the primitives and a point is an integer or null") {
  const nlohmann::json s = tuples_schema().schema;
  const nlohmann::json& tuple = s["properties"]["tuples"]["items"];
  for (const char* h : {"right", "left"}) {
    CAPTURE(h);
    const nlohmann::json& action = tuple["properties"][h];
    CHECK(action["properties"]["action"]["type"] == "string");
    CHECK(action["properties"]["action"]["enum"].get<std::vector<std::string>>() == primitive_names_in_order());
    CHECK(action["properties"]["point"]["type"] == nlohmann::json::array({"integer", "null"}));
    CHECK(action["properties"]["reason"]["type"] == "string");
  }
  CHECK(primitive_names_in_order().size() == 10);
}

TEST_CASE("the skill choice schema's enum is the candidates, in order and as spelled") {
  const std::vector<std::string> names{"Grab an item with one hand", "open a door", "pour from container a to container b"};
  const nlohmann::json s = skill_choice_schema(names).schema;
  CHECK(s["properties"]["skill"]["type"] == "string");
  CHECK(s["properties"]["skill"]["enum"].get<std::vector<std::string>>() == names);
  // Without candidates there is nothing to enumerate: any string.
  const nlohmann::json none = skill_choice_schema({}).schema;
  CHECK_FALSE(none["properties"]["skill"].contains("enum"));
  // The request's schema enumerates the candidates it lists.
  const Scene s2 = rules_scene();
  const SkillPrototype a = named("open a door", "pull a door open by its handle");
  const SkillPrototype b = named("press a button", "");
  const ChatRequest r = skill_request(s2, {&a, &b});
  REQUIRE(r.schema);
  CHECK(r.schema->schema["properties"]["skill"]["enum"].get<std::vector<std::string>>() ==
        std::vector<std::string>{"open a door", "press a button"});
}

TEST_CASE("every request is the shared preamble, the stage's instructions and the stage message, in that order") {
  const Scene s = rules_scene();
  const SkillPrototype door = named("open a door", "pull a door open by its handle");
  const HandState free = initial_hand_state(s);
  const std::vector<SampledPoint> at_table = sample_points(s, free, stance_of(s, op::table));
  const HandState holding_cup = holding(s, ip::cup_handle);
  const std::vector<SampledPoint> at_shelf = sample_points(s, holding_cup, stance_of(s, op::shelf));
  const std::vector<ChatRequest> requests{goal_request(s), skill_request(s, {&door}), tuple_request(s, free, at_table),
                                          tuple_request(s, holding_cup, at_shelf, {&door})};
  const std::vector<std::string_view> schemas{goal_plan_schema_name, skill_choice_schema_name, tuples_schema_name,
                                              tuples_schema_name};
  const std::vector<std::string> stages{"Stage: goal plan", "Stage: skill choice", "Stage: tuples", "Stage: tuples"};
  for (std::size_t i = 0; i < requests.size(); ++i) {
    CAPTURE(i);
    const ChatRequest& r = requests[i];
    REQUIRE(r.messages.size() == 3);
    CHECK(r.messages[0].role == Role::system);
    CHECK(r.messages[1].role == Role::system);
    CHECK(r.messages[2].role == Role::user);
    REQUIRE(r.schema);
    CHECK(r.schema->name == schemas[i]);
    CHECK(lines_of(r.messages[2].text()).front() == stages[i]);
    // Prompt caching: the first message is byte-identical across every stage of one scene.
    CHECK(r.messages[0] == requests[0].messages[0]);
    CHECK(!r.messages[0].has_image());
  }
  // The stage instructions differ by stage; the two tuples asks share theirs.
  CHECK(requests[0].messages[1] != requests[1].messages[1]);
  CHECK(requests[1].messages[1] != requests[2].messages[1]);
  CHECK(requests[2].messages[1] == requests[3].messages[1]);

  const std::string preamble = requests[0].messages[0].text();
  // The zone and hand rules.
  CHECK(preamble.find("the left hand may only use points in the left or mid zone, the right hand only points in "
                      "the right or mid zone") != std::string::npos);
  CHECK(preamble.find("only a free hand may grasp") != std::string::npos);
  CHECK(preamble.find("never grasp what a hand already holds") != std::string::npos);
  CHECK(preamble.find("put, pour and release need a held object") != std::string::npos);
  CHECK(preamble.find("Both hands may grasp one object only when it is two-handed") != std::string::npos);
  CHECK(preamble.find("never invent an id") != std::string::npos);
  // Every primitive is named among the hand actions.
  for (Primitive p : all_primitives) CHECK(preamble.find(std::string(to_string(p))) != std::string::npos);
  // The scene: its label and its object points.
  CHECK(has_line(preamble, "Scene: Rules Test Room"));
  CHECK(section(preamble, "Object points (where the agent can stand):", "[") ==
        std::vector<std::string>{"[1] table", "[2] microwave", "[3] shelf"});
}

TEST_CASE("the preamble names the scene by its label, or by its name when it has no label") {
  Scene s = rules_scene();
  s.label.clear();
  const ChatRequest r = goal_request(s);
  CHECK(has_line(r.messages[0].text(), "Scene: rules_test"));
  // Another scene, another preamble.
  CHECK(r.messages[0] != goal_request(rules_scene()).messages[0]);
}

TEST_CASE("the goal plan message carries the task, the scene, its object points, the adjacency and the hands") {
  Scene s = rules_scene();
  const adjacency_graph graph(s.object_points, 1.5);
  const std::string adjacency = describe(graph, s.object_points);
  const ChatRequest r = goal_request(s);
  const std::string u = r.messages[2].text();
  const std::vector<std::string> ls = lines_of(u);
  REQUIRE(ls.size() >= 7);
  CHECK(ls[0] == "Stage: goal plan");
  CHECK(ls[1] == "Task: pick up the cup");
  CHECK(ls[2] == "Scene: rules_test");
  CHECK(ls[3] == "Object points:");
  CHECK(ls[4] == "[1] table");
  CHECK(ls[5] == "[2] microwave");
  CHECK(ls[6] == "[3] shelf");
  CHECK(u.find("Adjacency (object points close enough to be worked on from one stance):\n" + adjacency) !=
        std::string::npos);
  CHECK(has_line(u, "Hands: Right hand: free; Left hand: free"));
  CHECK(u.find("Commands this scene supports") == std::string::npos);
  CHECK(u.back() == '\n');

  // The scene's command list, when it has one; the hands as they start.
  s.commands = {"heat the lunch box", "pour a tea"};
  s.hands.right = ip::cup_handle;
  const ChatRequest c = goal_plan_request(s, "pour a tea", "no adjacency", initial_hand_state(s));
  const std::string cu = c.messages[2].text();
  CHECK(has_line(cu, "Commands this scene supports: heat the lunch box; pour a tea"));
  CHECK(has_line(cu, "no adjacency")); // a description without a final line end gets one
  CHECK(has_line(cu, "Hands: Right hand: holding cup (point 10); Left hand: free"));
}

TEST_CASE("the skill choice message carries the subgoal, the abstract skill, the object point and numbered candidates") {
  const Scene s = rules_scene();
  const SkillPrototype a = named("open a door", "pull a door open by its handle");
  const SkillPrototype b = named("press a button", "press a button with one hand");
  const SkillPrototype c = named("push a door closed", "");
  const ChatRequest r = skill_request(s, {&a, &b, &c});
  const std::string u = r.messages[2].text();
  const std::vector<std::string> ls = lines_of(u);
  REQUIRE(ls.size() == 9);
  CHECK(ls[0] == "Stage: skill choice");
  CHECK(ls[1] == "Task: heat the lunch box");
  CHECK(ls[2] == "Subgoal: open the microwave door");
  CHECK(ls[3] == "Abstract skill: open a door");
  CHECK(ls[4] == "Object point: [2] microwave");
  CHECK(ls[5] == "Candidates:");
  CHECK(ls[6] == "1. open a door: pull a door open by its handle");
  CHECK(ls[7] == "2. press a button: press a button with one hand");
  CHECK(ls[8] == "3. push a door closed"); // no description: the name alone
  // An object point the prompt does not know.
  const SubgoalPrompt unknown{"t", "g", "k", nullptr};
  CHECK(has_line(skill_choice_request(s, unknown, std::vector<const SkillPrototype*>{&a}).messages[2].text(),
                 "Object point: (unknown)"));
}

TEST_CASE("the tuples message carries the subgoal, the skill, the hands and the sampled points as d_concat lines") {
  const Scene s = rules_scene();
  const HandState hands = holding(s, ip::cup_handle);
  const std::vector<SampledPoint> sample = sample_points(s, hands, stance_of(s, op::table));
  REQUIRE(sample.size() >= 10);
  const ChatRequest r = tuple_request(s, hands, sample);
  const std::string u = r.messages[2].text();
  const std::vector<std::string> ls = lines_of(u);
  REQUIRE(ls.size() >= 7);
  CHECK(ls[0] == "Stage: tuples");
  CHECK(ls[1] == "Task: pick up the cup");
  CHECK(ls[2] == "Subgoal: grab the cup");
  CHECK(ls[3] == "Skill: grab an item with one hand");
  CHECK(ls[4] == "Object point: [1] table");
  CHECK(ls[5] == "Hands: Right hand: holding cup (point 10); Left hand: free");
  CHECK(ls[6] == "Interaction points:");
  // The point lines are the core's d_concat, verbatim and in sample order.
  const std::string points = d_concat(s, sample);
  CHECK(u.find("Interaction points:\n" + points) != std::string::npos);
  const std::vector<std::string> listed = section(u, "Interaction points:", "[");
  REQUIRE(listed.size() == sample.size());
  for (std::size_t i = 0; i < sample.size(); ++i) {
    CHECK(listed[i] == describe(s, sample[i]));
    CHECK(listed[i].find(", Zone = " + std::string(to_string(sample[i].zone)) + ",") != std::string::npos);
  }
  CHECK(u.find("[10] Object = cup, Part = handle, Visible = small item, Affordance = grasp, lift, Zone = right") !=
        std::string::npos);
  CHECK(u.find("Examples") == std::string::npos); // no prototypes given

  // Nothing in reach, and a view without hands or sample.
  const std::vector<SampledPoint> none;
  CHECK(tuple_request(s, hands, none).messages[2].text().find("Interaction points:\n(none within reach)\n") !=
        std::string::npos);
  const SubgoalPrompt sp{"t", "g", "k", s.find_object_point(op::table)};
  const std::string bare = tuples_request(s, sp, StanceView{}, {}).messages[2].text();
  CHECK(has_line(bare, "Hands: both free"));
  CHECK(has_line(bare, "(none within reach)"));
}

TEST_CASE("without VPG descriptors the point lines are the object name and its state only") {
  Scene s = rules_scene();
  s.find_interaction_point(ip::cup_handle)->descriptor.status = {"held by right hand"};
  s.find_interaction_point(ip::drawer_handle)->descriptor.status = {"pulled", "placed on table"};
  const HandState hands = holding(s, ip::cup_handle);
  const std::vector<SampledPoint> sample = sample_points(s, hands, stance_of(s, op::table));
  PromptOptions o;
  o.vpg_descriptors = false;
  const std::string u = tuple_request(s, hands, sample, {}, o).messages[2].text();
  const std::vector<std::string> listed = section(u, "Interaction points:", "[");
  REQUIRE(listed.size() == sample.size());
  for (std::size_t i = 0; i < sample.size(); ++i) {
    const InteractionPoint& p = *sample[i].point;
    CAPTURE(listed[i]);
    const std::string state = p.descriptor.status.empty() ? std::string("as found") : join(p.descriptor.status, ", ");
    CHECK(listed[i] == "[" + std::to_string(p.id) + "] Object = " + p.descriptor.object + ", State = " + state);
  }
  CHECK(has_line(u, "[10] Object = cup, State = held by right hand"));
  CHECK(has_line(u, "[50] Object = drawer, State = pulled, placed on table"));
  CHECK(has_line(u, "[20] Object = kettle, State = as found"));
  for (const char* field : {"Part =", "Visible =", "Affordance =", "Zone =", "Siblings ="})
    CHECK(u.find(field) == std::string::npos);
}

TEST_CASE("prototypes are shown with their coordination, hand preconditions, point templates and tuple template") {
  const Scene s = rules_scene();
  const HandState hands = initial_hand_state(s);
  const std::vector<SampledPoint> sample = sample_points(s, hands, stance_of(s, op::table));
  const SkillPrototype lid = open_lid_prototype();
  const SkillLibrary& lib = [] () -> const SkillLibrary& {
    static const SkillLibrary l = load_skill_library(BIMANUAL_SKILLS_DIR);
    return l;
  }();
  REQUIRE(!lib.skills().empty());
  const SkillPrototype& shipped = lib.skills().front();
  const std::string u = tuple_request(s, hands, sample, {&lid, &shipped}).messages[2].text();

  const std::string examples = "Examples (canonical skills retrieved for this subgoal):\n";
  const auto at = u.find(examples);
  REQUIRE(at != std::string::npos);
  CHECK(at > u.find("Interaction points:")); // after the points
  const std::string lid_text =
      "Skill: open a lid with two hands\n"
      "Description: hold a container with one hand and twist its lid off with the other\n"
      "Coordination: bimanual_same_object\n"
      "Hands before: right free, left holding\n"
      "Point templates:\n"
      "  Object = Jar, Part = Lid, Affordance = Rotate\n"
      "  Object = Jar, Part = Body, Affordance = Grasp\n"
      "Tuple template:\n"
      "  {\"right\": {\"action\": \"rotate\", \"point\": \"<lid>\", \"reason\": \"the lid turns\"}, \"left\": "
      "{\"action\": \"idle\", \"point\": \"<held container>\"}}\n"
      "  {\"right\": {\"action\": \"release\", \"point\": null}, \"left\": {\"action\": \"idle\", \"point\": null}}\n"
      "Both hands work on different parts of the same object: fill both hands in the same tuples.\n";
  CHECK(u.find(examples + lid_text) != std::string::npos);
  // The shipped one follows, in the same layout.
  const auto second = u.find("Skill: " + shipped.name + "\n");
  REQUIRE(second != std::string::npos);
  CHECK(second > at + lid_text.size());
  CHECK(u.find("Coordination: " + std::string(to_string(shipped.coordination)) + "\n", second) != std::string::npos);
  CHECK(u.find("Hands before: right " + std::string(to_string(shipped.hands.right)) + ", left " +
                   std::string(to_string(shipped.hands.left)) + "\n",
               second) != std::string::npos);
  CHECK(u.find("Tuple template:\n", second) != std::string::npos);
  // The other coordinations' guidance.
  SkillPrototype one = lid;
  one.coordination = Coordination::unimanual;
  SkillPrototype two = lid;
  two.coordination = Coordination::bimanual_separate_objects;
  const std::string v = tuple_request(s, hands, sample, {&one, &two}).messages[2].text();
  CHECK(has_line(v, "One hand does the work; the other stays idle or keeps holding what it holds."));
  CHECK(has_line(v, "The hands work on two different objects: let them act in the same tuples where they can."));
}

TEST_CASE("a repair ask keeps the earlier messages as a prefix and appends the rejected answer and a Repair message") {
  const Scene s = rules_scene();
  PromptOptions o;
  o.temperature = 0.5;
  o.seed = 9;
  const ChatRequest first = goal_request(s, o);
  const ChatRequest r = repair_request(first, "{\"subgoals\": []", "the goal planner's answer: $: expected valid JSON");
  REQUIRE(r.messages.size() == first.messages.size() + 2);
  for (std::size_t i = 0; i < first.messages.size(); ++i) CHECK(r.messages[i] == first.messages[i]);
  CHECK(r.messages[3].role == Role::assistant);
  CHECK(r.messages[3].text() == "{\"subgoals\": []");
  CHECK(r.messages[4].role == Role::user);
  const std::string repair = r.messages[4].text();
  CHECK(repair.rfind("Repair:", 0) == 0);
  CHECK(repair.find("\nthe goal planner's answer: $: expected valid JSON\n") != std::string::npos); // a line end added
  CHECK(repair.find("Answer again with the whole answer") != std::string::npos);
  CHECK(repair.back() == '\n');
  // Same schema and sampling.
  CHECK(r.schema == first.schema);
  CHECK(r.temperature == first.temperature);
  CHECK(r.seed == first.seed);
  CHECK(r.max_tokens == first.max_tokens);
  // The stage message stays the last one starting with "Stage: ".
  CHECK(r.messages[2].text().rfind("Stage: ", 0) == 0);
  // A second repair keeps the first as its prefix.
  const ChatRequest again = repair_request(r, "{}", "- tuple 1 (left): zone_violation: ...\n");
  REQUIRE(again.messages.size() == 7);
  for (std::size_t i = 0; i < r.messages.size(); ++i) CHECK(again.messages[i] == r.messages[i]);
  CHECK(again.messages[6].text().find("\n- tuple 1 (left): zone_violation: ...\nAnswer again") != std::string::npos);
}

TEST_CASE("describe_violations numbers the tuples from 1 within the subgoal and names hand, code and message") {
  const std::vector<Violation> v{
      {5, Who::right, ViolationCode::zone_violation, "the right hand cannot reach point 20 in the left zone"},
      {6, Who::both, ViolationCode::conflict, "both hands grasp the bottle"},
      {8, Who::left, ViolationCode::hand_busy, "the left hand holds the kettle"},
  };
  CHECK(describe_violations(v, 5) ==
        "- tuple 1 (right): zone_violation: the right hand cannot reach point 20 in the left zone\n"
        "- tuple 2 (both): conflict: both hands grasp the bottle\n"
        "- tuple 4 (left): hand_busy: the left hand holds the kettle\n");
  CHECK(describe_violations(v, 0).rfind("- tuple 6 (right): ", 0) == 0);
  CHECK(describe_violations({}, 3).empty());
}

TEST_CASE("the sampling options are carried on every request, with deterministic defaults") {
  const Scene s = rules_scene();
  const SkillPrototype a = named("open a door", "pull a door open");
  const HandState hands = initial_hand_state(s);
  const std::vector<SampledPoint> sample = sample_points(s, hands, stance_of(s, op::table));
  // Defaults: temperature 0, no seed, 2048 tokens.
  for (const ChatRequest& r : {goal_request(s), skill_request(s, {&a}), tuple_request(s, hands, sample)}) {
    CHECK(r.temperature == std::optional<double>(0.0));
    CHECK_FALSE(r.seed);
    CHECK(r.max_tokens == std::optional<std::int32_t>(2048));
  }
  PromptOptions o;
  o.temperature = 0.7;
  o.seed = 42;
  o.max_tokens = 300;
  for (const ChatRequest& r : {goal_request(s, o), skill_request(s, {&a}, o), tuple_request(s, hands, sample, {}, o)}) {
    CHECK(r.temperature == std::optional<double>(0.7));
    CHECK(r.seed == std::optional<std::int64_t>(42));
    CHECK(r.max_tokens == std::optional<std::int32_t>(300));
  }
  PromptOptions server;
  server.temperature.reset();
  server.max_tokens.reset();
  const ChatRequest r = goal_request(s, server);
  CHECK_FALSE(r.temperature);
  CHECK_FALSE(r.max_tokens);
}
