// Tests of include/bimanual/io/scene.hpp.
#include <bimanual/io/scene.hpp>

#include "io/io_support.hpp"

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <string>

using namespace bimanual;
using io_test::check_error;
using io_test::expect_parse_error;
using nlohmann::json;

namespace {

const std::string label = "scene.json";

/// A scene with every field the format defines, used as the base of the rejection tests.
json full_scene() { return io_test::fixture_json("good-full-scene.json"); }

/// The parse_error of `doc` as a scene.
parse_error scene_error(const json& doc) {
  return expect_parse_error([&] { (void)io::parse_scene(doc.dump(), label); });
}

} // namespace

TEST_CASE("a scene with only the required fields loads with the documented defaults") {
  const Scene s = io::load_scene(io_test::fixture("good-minimal-scene.json"));
  CHECK(s.name == "kitchen_corner");
  CHECK(s.label == "kitchen_corner");
  CHECK(s.commands.empty());
  CHECK(s.agent.position == Vec3::Zero());
  CHECK(s.agent.heading_deg == 0.0);
  CHECK(s.body.sample_radius == 1.2);
  CHECK(s.body.mid_half_width == 0.15);
  CHECK(s.body.stance_offset == 0.6);
  CHECK_FALSE(s.hands.right.has_value());
  CHECK_FALSE(s.hands.left.has_value());
  REQUIRE(s.object_points.size() == 1);
  CHECK(s.object_points[0].id == 1);
  CHECK(s.object_points[0].label == "counter with a cup");
  CHECK(s.object_points[0].position == Vec3(0.0, 0.9, 2.0));
  CHECK_FALSE(s.object_points[0].stance.has_value());
  REQUIRE(s.interaction_points.size() == 1);
  const InteractionPoint& p = s.interaction_points[0];
  CHECK(p.id == 10);
  CHECK(p.position == Vec3(0.1, 0.95, 2.1));
  CHECK(p.descriptor.object == "cup");
  CHECK(p.descriptor.part == "body");
  CHECK(p.descriptor.attributes.empty());
  CHECK(p.descriptor.affordances.empty());
  CHECK(p.descriptor.status.empty());
}

TEST_CASE("every scene field is read into the scene") {
  const Scene s = io::load_scene(io_test::fixture("good-full-scene.json"));
  CHECK(s.name == "cafe");
  CHECK(s.label == "Cafe");
  CHECK(s.commands == std::vector<std::string>{"make a coffee", "pour a tea"});
  CHECK(s.agent.position == Vec3(0.5, 0.0, -1.0));
  CHECK(s.agent.heading_deg == 90.0);
  CHECK(s.body.sample_radius == 1.0);
  CHECK(s.body.mid_half_width == 0.2);
  CHECK(s.body.stance_offset == 0.5);
  CHECK(s.hands.right == std::optional<point_id>(21));
  CHECK_FALSE(s.hands.left.has_value());
  REQUIRE(s.object_points.size() == 2);
  REQUIRE(s.object_points[0].stance.has_value());
  CHECK(s.object_points[0].stance->position == Vec3(1.4, 0.0, -1.0));
  CHECK(s.object_points[0].stance->heading_deg == 90.0);
  REQUIRE(s.interaction_points.size() == 4);
  const Descriptor& teapot = s.interaction_points[2].descriptor;
  CHECK(teapot.object == "teapot");
  CHECK(teapot.part == "handle");
  CHECK(teapot.attributes == std::vector<std::string>{"filled", "hot"});
  CHECK(teapot.affordances == PrimitiveSet{Primitive::grasp, Primitive::lift, Primitive::pour});
  CHECK(teapot.status == std::vector<std::string>{"held by right hand"});
  CHECK(s.interaction_points[1].descriptor.affordances.empty());
  // The initial hold feeds the hand state.
  const HandState h = initial_hand_state(s);
  REQUIRE(h.right.has_value());
  CHECK(h.right->object == "teapot");
  CHECK(h.is_free(Hand::left));
}

TEST_CASE("a stance without a heading faces its object point") {
  json doc = full_scene();
  doc["object_points"][0]["stance"].erase("heading_deg");
  doc["object_points"][0]["stance"]["position"] = {2.0, 0.0, -2.0};  // object point at (2, _, -1): straight ahead is +z
  const Scene s = io::parse_scene(doc.dump(), label);
  REQUIRE(s.object_points[0].stance.has_value());
  CHECK(s.object_points[0].stance->heading_deg == doctest::Approx(0.0));
  doc["object_points"][0]["stance"]["position"] = {1.0, 0.0, -1.0};  // object point lies along +x: heading 90
  const Scene t = io::parse_scene(doc.dump(), label);
  CHECK(t.object_points[0].stance->heading_deg == doctest::Approx(90.0));
}

TEST_CASE("unknown fields are ignored at every level of a scene") {
  const Scene s = io::load_scene(io_test::fixture("good-scene-extra-fields.json"));
  CHECK(s.name == "with_extras");
  REQUIRE(s.object_points.size() == 1);
  REQUIRE(s.object_points[0].stance.has_value());
  CHECK(s.object_points[0].stance->heading_deg == doctest::Approx(0.0));
  REQUIRE(s.interaction_points.size() == 1);
  CHECK(s.interaction_points[0].descriptor.affordances == PrimitiveSet{Primitive::grasp});
}

TEST_CASE("object point and interaction point ids are separate namespaces") {
  // good-scene-extra-fields.json uses id 1 for both an object point and an interaction point.
  const Scene s = io::load_scene(io_test::fixture("good-scene-extra-fields.json"));
  CHECK(s.find_object_point(1) != nullptr);
  CHECK(s.find_interaction_point(1) != nullptr);
}

TEST_CASE("scene_from_json reads a document that another component extends") {
  json doc = full_scene();
  doc["world"] = {{"states", {{"teapot", "full"}}}};
  const std::string file = "extended.json";
  const Scene s = io::scene_from_json(io::detail::node(doc, "$", file));
  CHECK(s.name == "cafe");
  doc["interaction_points"][0]["id"] = "eleven";
  const parse_error e = expect_parse_error([&] { (void)io::scene_from_json(io::detail::node(doc, "$", file)); });
  check_error(e, file, "$.interaction_points[0].id", "an integer");
}

TEST_CASE("scene rejection: invalid JSON names the line and column") {
  const parse_error e = expect_parse_error([&] { (void)io::parse_scene("{\n  \"format\": \"bimanual-scene/1\",\n  \"name\" \"x\"\n}", label); });
  check_error(e, label, "$", "valid JSON");
  INFO(e.got());
  CHECK(e.got().find("line 3, column 12") != std::string::npos);  // where the parser stopped: the end of "x"
}

TEST_CASE("scene rejection: a missing format tag") {
  json doc = full_scene();
  doc.erase("format");
  check_error(scene_error(doc), label, "$", "a field \"format\" with the value \"bimanual-scene/1\"");
}

TEST_CASE("scene rejection: a wrong format tag") {
  json doc = full_scene();
  doc["format"] = "bimanual-scene/2";
  const parse_error e = scene_error(doc);
  check_error(e, label, "$.format", "\"bimanual-scene/1\"");
  CHECK(e.got() == "the string \"bimanual-scene/2\"");
  doc["format"] = 1;
  check_error(scene_error(doc), label, "$.format", "\"bimanual-scene/1\"");
}

TEST_CASE("scene rejection: a root that is not an object") {
  check_error(scene_error(json::array()), label, "$", "an object");
}

TEST_CASE("scene rejection: each missing required field") {
  for (const char* field : {"name", "object_points", "interaction_points"}) {
    INFO(field);
    json doc = full_scene();
    doc.erase(field);
    check_error(scene_error(doc), label, "$", std::string("a field \"") + field + "\"");
  }
  for (const char* field : {"id", "label", "position"}) {
    INFO(field);
    json doc = full_scene();
    doc["object_points"][1].erase(field);
    check_error(scene_error(doc), label, "$.object_points[1]", std::string("a field \"") + field + "\"");
  }
  for (const char* field : {"id", "position", "object"}) {
    INFO(field);
    json doc = full_scene();
    doc["interaction_points"][3].erase(field);
    check_error(scene_error(doc), label, "$.interaction_points[3]", std::string("a field \"") + field + "\"");
  }
  json doc = full_scene();
  doc["object_points"][0]["stance"].erase("position");
  check_error(scene_error(doc), label, "$.object_points[0].stance", "a field \"position\"");
}

TEST_CASE("scene rejection: wrong types") {
  struct Case {
    json::json_pointer where;
    json value;
    std::string path;
    std::string expected;
  };
  const std::vector<Case> cases{
      {json::json_pointer("/name"), 3, "$.name", "a string"},
      {json::json_pointer("/name"), "", "$.name", "a non-empty string"},
      {json::json_pointer("/label"), false, "$.label", "a string"},
      {json::json_pointer("/commands"), "make a coffee", "$.commands", "an array"},
      {json::json_pointer("/commands/1"), 2, "$.commands[1]", "a string"},
      {json::json_pointer("/agent"), json::array(), "$.agent", "an object"},
      {json::json_pointer("/agent/heading_deg"), "east", "$.agent.heading_deg", "a number"},
      {json::json_pointer("/body/stance_offset"), "far", "$.body.stance_offset", "a number"},
      {json::json_pointer("/hands"), 21, "$.hands", "an object"},
      {json::json_pointer("/hands/right"), 21.5, "$.hands.right", "an interaction point id (an integer) or null"},
      {json::json_pointer("/object_points"), json::object(), "$.object_points", "an array"},
      {json::json_pointer("/object_points/0"), "coffee machine", "$.object_points[0]", "an object"},
      {json::json_pointer("/object_points/0/id"), 1.5, "$.object_points[0].id", "an integer"},
      {json::json_pointer("/object_points/0/label"), "", "$.object_points[0].label", "a non-empty string"},
      {json::json_pointer("/object_points/0/stance"), "front", "$.object_points[0].stance", "an object"},
      {json::json_pointer("/object_points/0/stance/heading_deg"), "north", "$.object_points[0].stance.heading_deg", "a number"},
      {json::json_pointer("/interaction_points/1/id"), "12", "$.interaction_points[1].id", "an integer"},
      {json::json_pointer("/interaction_points/1/object"), json::array(), "$.interaction_points[1].object", "a string"},
      {json::json_pointer("/interaction_points/1/part"), "", "$.interaction_points[1].part", "a non-empty string"},
      {json::json_pointer("/interaction_points/0/attributes"), "fixed", "$.interaction_points[0].attributes", "an array"},
      {json::json_pointer("/interaction_points/0/attributes/1"), 7, "$.interaction_points[0].attributes[1]", "a string"},
      {json::json_pointer("/interaction_points/0/affordances"), "press", "$.interaction_points[0].affordances", "an array"},
      {json::json_pointer("/interaction_points/2/status/0"), true, "$.interaction_points[2].status[0]", "a string"},
  };
  for (const auto& c : cases) {
    INFO(c.path);
    json doc = full_scene();
    doc[c.where] = c.value;
    check_error(scene_error(doc), label, c.path, c.expected);
  }
}

TEST_CASE("scene rejection: wrong array lengths of positions") {
  json doc = full_scene();
  doc["object_points"][0]["position"] = {2.0, 1.0};
  check_error(scene_error(doc), label, "$.object_points[0].position", "an array of three numbers [x, y, z]");
  doc = full_scene();
  doc["interaction_points"][3]["position"] = {0.6, 0.72, 1.45, 1.0};
  check_error(scene_error(doc), label, "$.interaction_points[3].position", "an array of three numbers [x, y, z]");
  doc = full_scene();
  doc["agent"]["position"] = json::array();
  check_error(scene_error(doc), label, "$.agent.position", "an array of three numbers [x, y, z]");
  doc = full_scene();
  doc["object_points"][0]["stance"]["position"] = {1.4, 0.0, "-1.0"};
  check_error(scene_error(doc), label, "$.object_points[0].stance.position[2]", "a number");
}

TEST_CASE("scene rejection: infinite coordinates") {
  // JSON has no NaN or infinity; a number too large for a double is read as infinite and rejected.
  std::string text = full_scene().dump();
  const std::string from = "[2.0,1.1,-1.1]";
  REQUIRE(text.find(from) != std::string::npos);
  text.replace(text.find(from), from.size(), "[2.0,1e999,-1.1]");
  const parse_error e = expect_parse_error([&] { (void)io::parse_scene(text, label); });
  check_error(e, label, "$.interaction_points[0].position[1]", "a finite number");

  std::string agent = full_scene().dump();
  const std::string heading = "\"agent\":{\"heading_deg\":90.0";
  REQUIRE(agent.find(heading) != std::string::npos);
  agent.replace(agent.find(heading), heading.size(), "\"agent\":{\"heading_deg\":-1e400");
  check_error(expect_parse_error([&] { (void)io::parse_scene(agent, label); }), label, "$.agent.heading_deg",
              "a finite number");
}

TEST_CASE("scene rejection: body parameters out of range") {
  json doc = full_scene();
  doc["body"]["sample_radius"] = 0.0;
  check_error(scene_error(doc), label, "$.body.sample_radius", "a number greater than 0");
  doc = full_scene();
  doc["body"]["stance_offset"] = -0.5;
  check_error(scene_error(doc), label, "$.body.stance_offset", "a number greater than 0");
  doc = full_scene();
  doc["body"]["mid_half_width"] = -0.01;
  check_error(scene_error(doc), label, "$.body.mid_half_width", "a number of at least 0");
  doc["body"]["mid_half_width"] = 0.0;  // a zero-width mid band is allowed
  CHECK(io::parse_scene(doc.dump(), label).body.mid_half_width == 0.0);
}

TEST_CASE("scene rejection: a duplicate object point id names both paths") {
  json doc = full_scene();
  doc["object_points"][1]["id"] = 1;
  const parse_error e = scene_error(doc);
  check_error(e, label, "$.object_points[1].id", "an object point id not used before");
  CHECK(e.got() == "the id 1, already used at $.object_points[0].id");
}

TEST_CASE("scene rejection: a duplicate interaction point id names both paths") {
  json doc = full_scene();
  doc["interaction_points"][3]["id"] = 12;
  const parse_error e = scene_error(doc);
  check_error(e, label, "$.interaction_points[3].id", "an interaction point id not used before");
  CHECK(e.got() == "the id 12, already used at $.interaction_points[1].id");
  CHECK(std::string(e.what()).find("$.interaction_points[1].id") != std::string::npos);
}

TEST_CASE("scene rejection: an unknown affordance names the allowed list") {
  json doc = full_scene();
  doc["interaction_points"][3]["affordances"] = {"grasp", "fly"};
  const parse_error e = scene_error(doc);
  check_error(e, label, "$.interaction_points[3].affordances[1]",
              "one of grasp, release, put, press, push, pull, lift, rotate, pour");
  CHECK(e.got() == "the string \"fly\"");
  doc["interaction_points"][3]["affordances"] = {"Grasp"};  // names are exact and lower case
  check_error(scene_error(doc), label, "$.interaction_points[3].affordances[0]",
              "one of grasp, release, put, press, push, pull, lift, rotate, pour");
  doc["interaction_points"][3]["affordances"] = {3};
  check_error(scene_error(doc), label, "$.interaction_points[3].affordances[0]",
              "an affordance name (one of grasp, release, put, press, push, pull, lift, rotate, pour)");
}

TEST_CASE("scene rejection: idle is not an affordance") {
  json doc = full_scene();
  doc["interaction_points"][0]["affordances"] = {"press", "idle"};
  const parse_error e = scene_error(doc);
  check_error(e, label, "$.interaction_points[0].affordances[1]",
              "one of grasp, release, put, press, push, pull, lift, rotate, pour");
  CHECK(e.got().find("not an affordance") != std::string::npos);
}

TEST_CASE("scene rejection: an affordance listed twice") {
  json doc = full_scene();
  doc["interaction_points"][2]["affordances"] = {"grasp", "pour", "grasp"};
  check_error(scene_error(doc), label, "$.interaction_points[2].affordances[2]", "each affordance at most once");
}

TEST_CASE("scene rejection: an initial hold of a point the scene lacks") {
  json doc = full_scene();
  doc["hands"]["left"] = 99;
  const parse_error e = scene_error(doc);
  check_error(e, label, "$.hands.left", "the id of an interaction point in this scene, or null");
  CHECK(e.got().find("99") != std::string::npos);
  doc["hands"]["left"] = 1;  // an object point id is not an interaction point id
  check_error(scene_error(doc), label, "$.hands.left", "the id of an interaction point in this scene, or null");
}

TEST_CASE("a rejected scene leaves the caller's scene as it was") {
  Scene s = io::load_scene(io_test::fixture("good-full-scene.json"));
  json doc = full_scene();
  doc["name"] = "other";
  doc["interaction_points"][3]["affordances"] = {"fly"};
  CHECK_THROWS_AS(s = io::parse_scene(doc.dump(), label), parse_error);
  CHECK(s.name == "cafe");
  CHECK(s.interaction_points.size() == 4);
}

TEST_CASE("load_scene names the path in errors and reports unreadable files") {
  const std::string path = io_test::fixture("bad-scene-unknown-affordance.json");
  const parse_error e = expect_parse_error([&] { (void)io::load_scene(path); });
  CHECK(e.file() == path);
  CHECK_THROWS_AS((void)io::load_scene(io_test::fixture("no-such-scene.json")), file_error);
}

TEST_CASE("a saved scene loads back identical") {
  io_test::scratch_dir dir;
  for (const char* name : {"good-minimal-scene.json", "good-full-scene.json", "good-scene-extra-fields.json"}) {
    INFO(name);
    const Scene a = io::load_scene(io_test::fixture(name));
    const std::string path = dir.file(std::string("copy-") + name);
    io::save_scene(path, a);
    const Scene b = io::load_scene(path);
    io_test::check_equal(a, b);
    CHECK(io::scene_to_json(a) == io::scene_to_json(b));
    // Saving again writes the same bytes.
    const std::string first = io_test::read_file(path);
    io::save_scene(path, b);
    CHECK(io_test::read_file(path) == first);
  }
}

TEST_CASE("a saved scene is indented by two spaces, starts with the format tag and leaves no temporary file") {
  io_test::scratch_dir dir;
  const Scene s = io::load_scene(io_test::fixture("good-minimal-scene.json"));
  const std::string path = dir.file("scene.json");
  io::save_scene(path, s);
  const std::string text = io_test::read_file(path);
  CHECK(text.rfind("{\n  \"format\": \"bimanual-scene/1\",\n  \"name\": \"kitchen_corner\",", 0) == 0);
  CHECK(text.back() == '\n');
  CHECK_FALSE(std::filesystem::exists(path + ".tmp"));
  // The saved file writes every default explicitly.
  const json j = json::parse(text);
  CHECK(j["label"] == "kitchen_corner");
  CHECK(j["body"]["sample_radius"] == 1.2);
  CHECK(j["hands"]["right"].is_null());
  CHECK(j["interaction_points"][0]["part"] == "body");
  CHECK(j["interaction_points"][0]["affordances"] == json::array());
  CHECK_FALSE(j["interaction_points"][0].contains("status"));
  CHECK_FALSE(j["object_points"][0].contains("stance"));
}

TEST_CASE("saving a scene into a missing folder is a file_error and writes nothing") {
  io_test::scratch_dir dir;
  const Scene s = io::load_scene(io_test::fixture("good-minimal-scene.json"));
  const std::string path = dir.file("missing/scene.json");
  CHECK_THROWS_AS(io::save_scene(path, s), file_error);
  CHECK_FALSE(std::filesystem::exists(path));
}

TEST_CASE("a failed save leaves the previous file intact") {
  io_test::scratch_dir dir;
  const std::string path = dir.file("scene.json");
  const Scene good = io::load_scene(io_test::fixture("good-minimal-scene.json"));
  io::save_scene(path, good);
  const std::string before = io_test::read_file(path);
  Scene bad = good;
  bad.label = "\xff\xfe not UTF-8";
  CHECK_THROWS_AS(io::save_scene(path, bad), bimanual::error);
  CHECK(io_test::read_file(path) == before);
}

TEST_CASE("scene_to_json writes what the loader reads") {
  Scene s;
  s.name = "built_in_code";
  s.label = "Built";
  s.commands = {"carry the crate"};
  s.agent.position = Vec3(1.0, 0.0, 2.0);
  s.agent.heading_deg = -45.0;
  s.body.sample_radius = 0.9;
  ObjectPoint o;
  o.id = 7;
  o.label = "crate";
  o.position = Vec3(1.0, 0.2, 3.0);
  o.stance = Pose{Vec3(1.0, 0.0, 2.4), 0.0};
  s.object_points.push_back(o);
  InteractionPoint p;
  p.id = -3;  // ids are any 64-bit integers
  p.position = Vec3(0.8, 0.3, 3.0);
  p.descriptor = {"crate", "handle", {"two-handed", "heavy"}, {Primitive::grasp, Primitive::lift}, {}};
  s.interaction_points.push_back(p);
  s.hands.left = -3;
  const json j = io::scene_to_json(s);
  CHECK(j["format"] == "bimanual-scene/1");
  CHECK(j["interaction_points"][0]["affordances"] == json({"grasp", "lift"}));
  CHECK(j["hands"]["left"] == -3);
  const Scene back = io::scene_from_json(io::detail::node(j, "$", label));
  io_test::check_equal(s, back);
}
