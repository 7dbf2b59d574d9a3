// schemas/*.schema.json against the loaders: the schemas parse, their "required" lists are exactly
// what the loaders require, their defaults are what the loaders fill in, and their name lists match
// the core's primitives.
#include <bimanual/core/primitive.hpp>
#include <bimanual/io/plan.hpp>
#include <bimanual/io/scene.hpp>

#include "io/io_support.hpp"

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <functional>
#include <set>
#include <string>
#include <vector>

using namespace bimanual;
using nlohmann::json;

namespace {

/// The schema file `name` under schemas/.
json schema(const std::string& name) {
  const auto path = io_test::source_dir() / "schemas" / name;
  const std::string text = io_test::read_file(path);
  json j;
  REQUIRE_NOTHROW(j = json::parse(text));
  return j;
}

/// `node` with a local "$ref" ("#/$defs/x") resolved against `root`.
const json& resolve(const json& root, const json& node) {
  if (node.is_object() && node.contains("$ref")) {
    const std::string ref = node.at("$ref").get<std::string>();
    REQUIRE_MESSAGE(ref.rfind("#/", 0) == 0, "only local references are supported: " << ref);
    return root.at(json::json_pointer(ref.substr(1)));
  }
  return node;
}

/// A loader under test: throws parse_error for a document it rejects.
using loader = std::function<void(const json&)>;

/// Walks `doc` at `at` alongside the schema object `node` (at schema location `where`): removing a
/// property the schema requires must make `load` fail naming that field; removing any other
/// property must still load. Records every schema property visited in `seen`.
void walk_required(const json& root, const json& node_in, const std::string& where, const json& doc,
                   const json::json_pointer& at, const loader& load, std::set<std::string>& seen) {
  const json& node = resolve(root, node_in);
  const json& here = doc.at(at);
  if (node.contains("properties") && here.is_object()) {
    std::set<std::string> required;
    if (node.contains("required"))
      for (const auto& r : node.at("required")) required.insert(r.get<std::string>());
    for (const auto& item : node.at("properties").items()) {
      const std::string name = item.key();
      const json& sub = item.value();
      if (!here.contains(name)) continue;
      seen.insert(where + "/" + name);
      json without = doc;
      without.at(at).erase(name);
      INFO("removing " << at.to_string() << "/" << name);
      if (required.count(name)) {
        const parse_error e = io_test::expect_parse_error([&] { load(without); });
        CHECK(e.expected().find("\"" + name + "\"") != std::string::npos);
      } else {
        CHECK_NOTHROW(load(without));
      }
      walk_required(root, sub, where + "/" + name, doc, at / name, load, seen);
    }
  }
  if (node.contains("items") && here.is_array())
    for (std::size_t i = 0; i < here.size(); ++i) walk_required(root, node.at("items"), where + "[]", doc, at / i, load, seen);
}

/// Every schema location of a property ("/object_points[]/stance/heading_deg"), to check coverage.
void all_properties(const json& root, const json& node_in, const std::string& where, std::set<std::string>& out,
                    int depth = 0) {
  REQUIRE(depth < 20);
  const json& node = resolve(root, node_in);
  if (node.contains("properties"))
    for (const auto& item : node.at("properties").items()) {
      const std::string name = item.key();
      const json& sub = item.value();
      out.insert(where + "/" + name);
      all_properties(root, sub, where + "/" + name, out, depth + 1);
    }
  if (node.contains("items")) all_properties(root, node.at("items"), where + "[]", out, depth + 1);
}

/// Compares every schema "default" with the value the writer produced where the original document
/// omitted the property. Returns the locations whose default could not be compared because the writer
/// leaves them out.
std::set<std::string> compare_defaults(const json& root, const json& node_in, const std::string& where,
                                       const json& original, const json& written) {
  std::set<std::string> omitted;
  const json& node = resolve(root, node_in);
  if (node.contains("properties") && written.is_object() && original.is_object()) {
    for (const auto& item : node.at("properties").items()) {
      const std::string name = item.key();
      const json& sub_in = item.value();
      const json& sub = resolve(root, sub_in);
      if (original.contains(name)) {
        if (written.contains(name)) {
          auto more = compare_defaults(root, sub_in, where + "/" + name, original.at(name), written.at(name));
          omitted.insert(more.begin(), more.end());
        }
        continue;
      }
      const json* def = sub_in.contains("default") ? &sub_in.at("default") : (sub.contains("default") ? &sub.at("default") : nullptr);
      if (!def) {
        // An omitted object without a default of its own: its fields take their defaults.
        if (written.contains(name) && written.at(name).is_object()) {
          auto more = compare_defaults(root, sub_in, where + "/" + name, json::object(), written.at(name));
          omitted.insert(more.begin(), more.end());
        }
        continue;
      }
      INFO(where << "/" << name);
      if (written.contains(name))
        CHECK(written.at(name) == *def);
      else
        omitted.insert(where + "/" + name);
    }
  }
  if (node.contains("items") && written.is_array() && original.is_array()) {
    REQUIRE(written.size() == original.size());
    for (std::size_t i = 0; i < written.size(); ++i) {
      auto more = compare_defaults(root, node.at("items"), where + "[]", original.at(i), written.at(i));
      omitted.insert(more.begin(), more.end());
    }
  }
  return omitted;
}

/// The number of properties with a schema "default" that `original` omits (so that a test of the
/// defaults is known to compare something).
std::size_t count_defaults(const json& root, const json& node_in, const json& original) {
  std::size_t n = 0;
  const json& node = resolve(root, node_in);
  if (node.contains("properties") && original.is_object())
    for (const auto& item : node.at("properties").items()) {
      const std::string name = item.key();
      const json& sub_in = item.value();
      const json& sub = resolve(root, sub_in);
      if (original.contains(name))
        n += count_defaults(root, sub_in, original.at(name));
      else if (sub_in.contains("default") || sub.contains("default"))
        ++n;
      else if (sub.contains("properties"))
        n += count_defaults(root, sub_in, json::object());
    }
  if (node.contains("items") && original.is_array())
    for (const auto& e : original) n += count_defaults(root, node.at("items"), e);
  return n;
}

const loader load_scene_doc = [](const json& doc) { (void)io::parse_scene(doc.dump(), "scene"); };
const loader load_plan_doc = [](const json& doc) { (void)io::parse_plan(doc.dump(), "plan"); };

} // namespace

TEST_CASE("every schema under schemas/ parses as JSON and declares draft 2020-12") {
  std::set<std::string> names;
  for (const auto& path : io_test::json_files(io_test::source_dir() / "schemas", false)) {
    const std::string name = path.filename().string();
    INFO(name);
    names.insert(name);
    const json s = schema(name);
    CHECK(s.at("$schema") == "https://json-schema.org/draft/2020-12/schema");
    CHECK(s.at("type") == "object");
  }
  CHECK(names.count("scene.schema.json") == 1);
  CHECK(names.count("plan.schema.json") == 1);
}

TEST_CASE("the schemas' format tags are the loaders' tags") {
  CHECK(schema("scene.schema.json").at("properties").at("format").at("const") == std::string(io::scene_format));
  CHECK(schema("plan.schema.json").at("properties").at("format").at("const") == std::string(io::plan_format));
}

TEST_CASE("the schemas' primitive lists are the core's primitives") {
  std::vector<std::string> all, affordances;
  for (Primitive p : all_primitives) {
    all.emplace_back(to_string(p));
    if (p != Primitive::idle) affordances.emplace_back(to_string(p));
  }
  CHECK(schema("plan.schema.json").at("$defs").at("primitive").at("enum").get<std::vector<std::string>>() == all);
  CHECK(schema("scene.schema.json").at("$defs").at("affordance").at("enum").get<std::vector<std::string>>() ==
        affordances);
}

TEST_CASE("the scene schema requires exactly what the scene loader requires") {
  const json s = schema("scene.schema.json");
  const json doc = io_test::fixture_json("good-full-scene.json");
  REQUIRE_NOTHROW(load_scene_doc(doc));
  std::set<std::string> seen, all;
  walk_required(s, s, "", doc, json::json_pointer(), load_scene_doc, seen);
  all_properties(s, s, "", all);
  CHECK(seen == all);  // the full fixture exercises every property the schema names
  CHECK(all.size() >= 25);
}

TEST_CASE("the plan schema requires exactly what the plan loader requires") {
  const json s = schema("plan.schema.json");
  const json doc = io_test::fixture_json("good-full-plan.json");
  REQUIRE_NOTHROW(load_plan_doc(doc));
  std::set<std::string> seen, all;
  walk_required(s, s, "", doc, json::json_pointer(), load_plan_doc, seen);
  all_properties(s, s, "", all);
  CHECK(seen == all);
  CHECK(all.size() >= 14);
}

TEST_CASE("the scene schema's defaults are the scene loader's defaults") {
  const json s = schema("scene.schema.json");
  const json original = io_test::fixture_json("good-minimal-scene.json");
  const json written = io::scene_to_json(io::load_scene(io_test::fixture("good-minimal-scene.json")));
  CHECK(count_defaults(s, s, original) >= 10);
  const auto omitted = compare_defaults(s, s, "", original, written);
  // The writer leaves out an empty status list; everything else is written explicitly.
  CHECK(omitted == std::set<std::string>{"/interaction_points[]/status"});
}

TEST_CASE("the plan schema's defaults are the plan loader's defaults") {
  const json s = schema("plan.schema.json");
  const json original = io_test::fixture_json("good-minimal-plan.json");
  const json written = io::plan_to_json(io::load_plan(io_test::fixture("good-minimal-plan.json")));
  CHECK(count_defaults(s, s, original) >= 6);
  CHECK(compare_defaults(s, s, "", original, written).empty());
}
