// grounding/prompts.hpp: the object-naming and Set-of-Marks prompts, their schemas and answer readers.

#include <bimanual/grounding/prompts.hpp>

#include <doctest/doctest.h>

#include <string>

using namespace bimanual;

namespace {

std::string mark_error(const std::string& answer, const std::vector<int>& shown = {1, 2, 3}) {
  try {
    (void)parse_mark_descriptions(answer, shown);
  } catch (const parse_error& e) {
    return e.what();
  }
  return "";
}

std::string names_error(const std::string& answer) {
  try {
    (void)parse_object_names(answer);
  } catch (const parse_error& e) {
    return e.what();
  }
  return "";
}

} // namespace

TEST_CASE("the naming prompt carries the scene label, every command and the image") {
  const ChatRequest r = object_naming_request("Cafe", {"make a coffee", "serve a cup of tea"}, "data:image/png;base64,AAAA");
  REQUIRE(r.messages.size() == 2);
  CHECK(r.messages[0].role == Role::system);
  const Message& u = r.messages[1];
  CHECK(u.role == Role::user);
  CHECK(u.text().find("Scene: Cafe.") != std::string::npos);
  CHECK(u.text().find("- make a coffee\n") != std::string::npos);
  CHECK(u.text().find("- serve a cup of tea\n") != std::string::npos);
  REQUIRE(u.has_image());
  CHECK(u.content.back().image_url == "data:image/png;base64,AAAA");
  CHECK(u.content.back().detail == ImageDetail::high);
  REQUIRE(r.schema);
  CHECK(r.schema->name == "object_names");
  CHECK(r.schema->schema["required"] == nlohmann::json::array({"objects"}));
}

TEST_CASE("object names are trimmed and de-duplicated") {
  CHECK(parse_object_names(R"({"objects": [" mug ", "Microwave", "mug", "microwave", "shelf"]})") ==
        std::vector<std::string>{"mug", "Microwave", "shelf"});
  CHECK(parse_object_names("```json\n{\"objects\": [\"kettle\"]}\n```") == std::vector<std::string>{"kettle"});
}

TEST_CASE("bad naming answers are errors naming the answer and the path") {
  CHECK(names_error(R"({"objects": []})") == "<model answer: object names>: $.objects: expected at least one object name, got an empty list");
  CHECK(names_error(R"({"objects": ["mug", "  "]})") == "<model answer: object names>: $.objects[1]: expected a non-empty object name, got the string \"  \"");
  CHECK(names_error(R"({"things": ["mug"]})") == "<model answer: object names>: $: expected a field \"objects\", got none");
  CHECK(names_error("mug, cup").find("expected valid JSON") != std::string::npos);
}

TEST_CASE("the Set-of-Marks prompt lists every mark with its phrase and pixel, and the affordance names") {
  const ChatRequest r = mark_descriptor_request("Kitchen", "microwave", {{1, "handle", {40, 50}}, {2, "microwave", {90, 60}}}, "data:x");
  const std::string t = r.messages[1].text();
  CHECK(t.find("This close-up shows the microwave.") != std::string::npos);
  CHECK(t.find("- 1: \"handle\" at (40, 50)\n") != std::string::npos);
  CHECK(t.find("- 2: \"microwave\" at (90, 60)\n") != std::string::npos);
  CHECK(t.find("grasp, release, put, press, push, pull, lift, rotate, pour") != std::string::npos);
  REQUIRE(r.schema);
  const nlohmann::json& mark = r.schema->schema["properties"]["marks"]["items"];
  CHECK(mark["required"] == nlohmann::json::array({"id", "object", "part", "attributes", "affordances", "siblings"}));
  CHECK(mark["additionalProperties"] == false);
  const nlohmann::json& names = mark["properties"]["affordances"]["items"]["enum"];
  CHECK(names.size() == 9);
  CHECK(std::find(names.begin(), names.end(), "idle") == names.end());
}

TEST_CASE("mark descriptions are read with their siblings") {
  const auto d = parse_mark_descriptions(
      R"({"marks": [
        {"id": 2, "object": "microwave", "part": "door", "attributes": ["hinged", " opens horizontally ", "", "Hinged"],
         "affordances": ["pull", "push"], "siblings": [1, 2, 1]},
        {"id": 1, "object": "microwave", "part": "handle", "attributes": [], "affordances": ["grasp", "pull"], "siblings": [2]}]})",
      {1, 2, 3});
  REQUIRE(d.size() == 2);
  CHECK(d[0].id == 2);
  CHECK(d[0].part == "door");
  CHECK(d[0].attributes == std::vector<std::string>{"hinged", "opens horizontally"});
  CHECK(d[0].affordances == PrimitiveSet{Primitive::pull, Primitive::push});
  CHECK(d[0].siblings == std::vector<int>{1}); // itself and the repeat dropped
  CHECK(d[1].siblings == std::vector<int>{2});
}

TEST_CASE("bad mark answers are errors naming the answer and the path") {
  const std::string ok = R"("object": "mug", "part": "handle", "attributes": [], "affordances": ["grasp"], "siblings": [])";
  CHECK(mark_error(R"({"marks": [{"id": 4, )" + ok + "}]}") ==
        "<model answer: mark descriptors>: $.marks[0].id: expected a mark number (one of 1, 2, 3), got the number 4");
  CHECK(mark_error(R"({"marks": [{"id": 1, )" + ok + R"(}, {"id": 1, )" + ok + "}]}") ==
        "<model answer: mark descriptors>: $.marks[1].id: expected each mark described at most once, got mark 1 again");
  CHECK(mark_error(R"({"marks": [{"id": 1, "object": "mug", "part": "handle", "attributes": [], "affordances": ["hold"], "siblings": []}]})")
            .find("$.marks[0].affordances[0]: expected one of grasp, release") != std::string::npos);
  CHECK(mark_error(R"({"marks": [{"id": 1, "object": "mug", "part": "handle", "attributes": [], "affordances": ["idle"], "siblings": []}]})")
            .find("\"idle\", which is not an affordance") != std::string::npos);
  CHECK(mark_error(R"({"marks": [{"id": 1, "object": "mug", "part": "handle", "attributes": [], "affordances": [], "siblings": [7]}]})") ==
        "<model answer: mark descriptors>: $.marks[0].siblings[0]: expected a mark number (one of 1, 2, 3), got the number 7");
  CHECK(mark_error(R"({"marks": [{"id": 1, "object": "", "part": "handle", "attributes": [], "affordances": [], "siblings": []}]})") ==
        "<model answer: mark descriptors>: $.marks[0].object: expected a non-empty string, got the string \"\"");
  CHECK(mark_error(R"({"marks": [{"id": 1, "part": "handle", "attributes": [], "affordances": [], "siblings": []}]})") ==
        "<model answer: mark descriptors>: $.marks[0]: expected a field \"object\", got none");
}

TEST_CASE("code fences around an answer are removed") {
  CHECK(strip_code_fence("  ```json\n{\"a\": 1}\n```  ") == "{\"a\": 1}");
  CHECK(strip_code_fence("```\n[1]\n```") == "[1]");
  CHECK(strip_code_fence("{\"a\": 1}") == "{\"a\": 1}");
}
