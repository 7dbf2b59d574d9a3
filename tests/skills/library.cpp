#include <bimanual/skills/library.hpp>

#include <doctest/doctest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

using namespace bimanual;

namespace {

const std::string data_dir = std::string(BIMANUAL_SOURCE_DIR) + "/tests/data/skills";

std::string fixture(const std::string& name) { return data_dir + "/" + name; }

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// Loads `file` and returns the parse_error it must raise, after checking that it names the file.
parse_error rejection(const std::string& file) {
  try {
    (void)load_skill(file);
  } catch (const parse_error& e) {
    CHECK(e.file() == file);
    CHECK(contains(e.what(), file));
    return e;
  }
  FAIL("no parse_error for " << file);
  return parse_error("", "", "");
}

} // namespace

TEST_CASE("a skill file with only the fields FORMATS.md names loads with empty defaults") {
  const std::string file = fixture("minimal.json");
  const SkillPrototype s = load_skill(file);
  CHECK(s.name == "open a hinged door while holding an item");
  CHECK(s.coordination == Coordination::bimanual_separate_objects);
  REQUIRE(s.sequence.size() == 1);
  CHECK(s.sequence[0].right.action == Primitive::idle);
  CHECK(s.sequence[0].right.point == "<held item>");
  CHECK(s.sequence[0].left.action == Primitive::pull);
  CHECK(s.sequence[0].left.point == "<door handle>");
  CHECK(s.sequence[0].left.reason.empty());
  REQUIRE(s.point_templates.size() == 1);
  CHECK(s.point_templates[0] == "Object = Door, Visible = Closed, Affordance = Pull");
  CHECK(s.hands == HandPreconditions{HandRequirement::holding, HandRequirement::free});
  CHECK(s.description.empty());
  CHECK(s.aliases.empty());
  CHECK(s.tags.empty());
  CHECK(s.source == file);
}

TEST_CASE("invalid JSON is rejected at the root with its line") {
  const parse_error e = rejection(fixture("invalid_json.json"));
  CHECK(e.json_path() == "$");
  CHECK(e.expected() == "valid JSON");
  CHECK(contains(e.got(), "line 4"));
}

TEST_CASE("a wrong or missing format tag is rejected") {
  const parse_error wrong = rejection(fixture("wrong_format.json"));
  CHECK(wrong.json_path() == "$.format");
  CHECK(contains(wrong.expected(), "bimanual-skill/1"));
  CHECK(contains(wrong.got(), "bimanual-skill/2"));
  const parse_error missing = rejection(fixture("missing_format.json"));
  CHECK(missing.json_path() == "$");
  CHECK(contains(missing.expected(), "format"));
}

TEST_CASE("missing required fields are rejected where they belong") {
  struct Expect {
    const char* file;
    const char* path;
    const char* field;
  };
  for (const Expect& x : {Expect{"missing_name.json", "$", "\"name\""}, Expect{"missing_sequence.json", "$", "\"sequence\""},
                          Expect{"missing_hands.json", "$", "\"hands\""},
                          Expect{"missing_point_templates.json", "$", "\"point_templates\""},
                          Expect{"missing_left_action.json", "$.sequence[0]", "\"left\""}}) {
    CAPTURE(x.file);
    const parse_error e = rejection(fixture(x.file));
    CHECK(e.json_path() == x.path);
    CHECK(contains(e.expected(), x.field));
    CHECK(e.got() == "none");
  }
}

TEST_CASE("a name that is empty or not a string is rejected") {
  const parse_error empty = rejection(fixture("empty_name.json"));
  CHECK(empty.json_path() == "$.name");
  CHECK(empty.expected() == "a non-empty string");
  const parse_error number = rejection(fixture("name_not_string.json"));
  CHECK(number.json_path() == "$.name");
  CHECK(number.expected() == "a string");
  CHECK(contains(number.got(), "7"));
}

TEST_CASE("an unknown primitive in the sequence is rejected at its action") {
  const parse_error e = rejection(fixture("unknown_primitive.json"));
  CHECK(e.json_path() == "$.sequence[1].left.action");
  CHECK(contains(e.expected(), "grasp"));
  CHECK(contains(e.got(), "wave"));
}

TEST_CASE("unknown coordination and hand values are rejected") {
  const parse_error c = rejection(fixture("unknown_coordination.json"));
  CHECK(c.json_path() == "$.coordination");
  CHECK(contains(c.expected(), "bimanual_same_object"));
  const parse_error h = rejection(fixture("unknown_hand_value.json"));
  CHECK(h.json_path() == "$.hands.left");
  CHECK(h.expected() == "one of free, holding, any");
  CHECK(contains(h.got(), "busy"));
}

TEST_CASE("an empty sequence is rejected") {
  const parse_error e = rejection(fixture("empty_sequence.json"));
  CHECK(e.json_path() == "$.sequence");
  CHECK(contains(e.expected(), "non-empty"));
  CHECK(e.got() == "an empty array");
}

TEST_CASE("a point must be a template in angle brackets, and only idle and release may name none") {
  const parse_error bare = rejection(fixture("point_not_template.json"));
  CHECK(bare.json_path() == "$.sequence[0].right.point");
  CHECK(contains(bare.expected(), "angle brackets"));
  const parse_error none = rejection(fixture("missing_point_for_pull.json"));
  CHECK(none.json_path() == "$.sequence[0].left.point");
  CHECK(contains(none.expected(), "pull"));
  CHECK(none.got() == "null");
}

TEST_CASE("point templates must follow the descriptor format") {
  const parse_error key = rejection(fixture("bad_descriptor_key.json"));
  CHECK(key.json_path() == "$.point_templates[0]");
  CHECK(contains(key.expected(), "Colour"));
  const parse_error aff = rejection(fixture("bad_affordance.json"));
  CHECK(aff.json_path() == "$.point_templates[1]");
  CHECK(contains(aff.expected(), "Grab"));
}

TEST_CASE("optional string lists must hold strings") {
  const parse_error e = rejection(fixture("aliases_not_strings.json"));
  CHECK(e.json_path() == "$.aliases[1]");
  CHECK(e.expected() == "a string");
}

TEST_CASE("a skill file that cannot be read is a file error") {
  CHECK_THROWS_AS((void)load_skill(fixture("no_such_skill.json")), file_error);
}

TEST_CASE("parse_skill names the given source label in its errors") {
  try {
    (void)parse_skill(R"({"format": "bimanual-skill/1"})", "<model answer>");
    FAIL("no error");
  } catch (const parse_error& e) {
    CHECK(e.file() == "<model answer>");
    CHECK(e.json_path() == "$");
    CHECK(contains(e.expected(), "\"name\""));
  }
}

TEST_CASE("a folder loads its json files in file-name order and ignores other files") {
  const SkillLibrary lib = load_skill_library(fixture("ordered"));
  REQUIRE(lib.size() == 2);
  CHECK(lib[0].name == "first by file name");
  CHECK(lib[1].name == "second by file name");
  CHECK(lib[0].source == (std::filesystem::path(fixture("ordered")) / "a_first.json").string());
  CHECK(lib.find("SECOND BY FILE NAME") == &lib[1]);
  CHECK_FALSE(lib.contains("third"));
}

TEST_CASE("two files with the same skill name are rejected naming both files") {
  const std::string first = (std::filesystem::path(fixture("duplicate")) / "a_press.json").string();
  const std::string second = (std::filesystem::path(fixture("duplicate")) / "b_press_again.json").string();
  try {
    (void)load_skill_library(fixture("duplicate"));
    FAIL("no error");
  } catch (const parse_error& e) {
    CHECK(e.file() == second);
    CHECK(e.json_path() == "$.name");
    CHECK(contains(e.got(), first));
    CHECK(contains(e.got(), "Press a Button"));
  }
}

TEST_CASE("one bad file fails the whole folder with that file's error") {
  try {
    (void)load_skill_library(fixture("one_bad"));
    FAIL("no error");
  } catch (const parse_error& e) {
    CHECK(e.file() == (std::filesystem::path(fixture("one_bad")) / "b_bad.json").string());
    CHECK(e.json_path() == "$.coordination");
  }
}

TEST_CASE("a folder without skill files, or no folder at all, is a file error") {
  CHECK_THROWS_AS((void)load_skill_library(fixture("no_json")), file_error);
  CHECK_THROWS_AS((void)load_skill_library(fixture("no_such_folder")), file_error);
  CHECK_THROWS_AS((void)load_skill_library(fixture("minimal.json")), file_error);
}

TEST_CASE("adding a skill whose name is taken names both sources") {
  SkillLibrary lib;
  SkillPrototype a;
  a.name = "open a lid";
  a.source = "a.json";
  lib.add(a);
  SkillPrototype b = a;
  b.name = "Open A Lid";
  b.source = "b.json";
  try {
    lib.add(b);
    FAIL("no error");
  } catch (const parse_error& e) {
    CHECK(e.file() == "b.json");
    CHECK(contains(e.got(), "a.json"));
  }
  CHECK(lib.size() == 1);
}

TEST_CASE("a skill written with skill_to_json and save_skill reads back equal") {
  SkillPrototype s = load_skill(fixture("minimal.json"));
  s.description = "pull a door while the other hand holds something";
  s.aliases = {"open a door with the free hand"};
  s.tags = {"door"};
  s.sequence[0].left.reason = "the left hand is free";
  s.sequence.push_back(TemplateTuple{TemplateAction{Primitive::release, std::nullopt, ""}, TemplateAction{}});

  SkillPrototype again = parse_skill(skill_to_json(s).dump(), "<memory>");
  again.source = s.source;
  CHECK(again == s);
  CHECK(skill_to_json(s).begin().key() == "format");

  const auto path = std::filesystem::temp_directory_path() / "bimanual_skills_roundtrip.json";
  save_skill(path.string(), s);
  SkillPrototype loaded = load_skill(path.string());
  CHECK(loaded.source == path.string());
  loaded.source = s.source;
  CHECK(loaded == s);
  std::filesystem::remove(path);
}

TEST_CASE("the skill schema's enums and required fields match the loader") {
  const std::string path = std::string(BIMANUAL_SOURCE_DIR) + "/schemas/skill.schema.json";
  const nlohmann::json schema = io::detail::parse_json(io::detail::read_text_file(path), path);
  CHECK(schema.at("properties").at("format").at("const") == std::string(skill_format));
  std::vector<std::string> primitives;
  for (Primitive p : all_primitives) primitives.emplace_back(to_string(p));
  CHECK(schema.at("$defs").at("primitive").at("enum").get<std::vector<std::string>>() == primitives);
  CHECK(schema.at("properties").at("coordination").at("enum").get<std::vector<std::string>>() ==
        std::vector<std::string>{"unimanual", "bimanual_same_object", "bimanual_separate_objects"});
  CHECK(schema.at("$defs").at("hand_requirement").at("enum").get<std::vector<std::string>>() ==
        std::vector<std::string>{"free", "holding", "any"});
  CHECK(schema.at("required").get<std::vector<std::string>>() ==
        std::vector<std::string>{"format", "name", "coordination", "sequence", "point_templates", "hands"});
}
