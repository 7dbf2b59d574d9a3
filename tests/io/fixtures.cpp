// The fixture files of tests/data/io: every good-*.json loads, every bad-*.json is rejected exactly as
// tests/data/io/fixtures.json says (the same list drives tests/data/io/validate_schemas.py).
#include <bimanual/io/plan.hpp>
#include <bimanual/io/scene.hpp>

#include "io/io_support.hpp"

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <set>
#include <string>

using namespace bimanual;
using nlohmann::json;

namespace {

/// Loads the file as a scene or a plan, by the fixture's kind.
void load_as(const std::string& kind, const std::string& path) {
  if (kind == "scene")
    (void)io::load_scene(path);
  else if (kind == "plan")
    (void)io::load_plan(path);
  else
    FAIL("unknown fixture kind " << kind);
}

} // namespace

TEST_CASE("every bad fixture is listed in fixtures.json and every listed fixture exists") {
  const json manifest = io_test::fixture_json("fixtures.json");
  std::set<std::string> listed;
  for (const auto& f : manifest.at("fixtures")) {
    const std::string name = f.at("file").get<std::string>();
    CHECK_MESSAGE(listed.insert(name).second, name << " listed twice");
    CHECK_MESSAGE(std::filesystem::exists(io_test::data_dir() / name), name << " is listed but missing");
  }
  std::size_t bad_files = 0;
  for (const auto& path : io_test::json_files(io_test::data_dir(), false)) {
    const std::string name = path.filename().string();
    if (name.rfind("bad-", 0) != 0) continue;
    ++bad_files;
    CHECK_MESSAGE(listed.count(name) == 1, name << " is not listed in fixtures.json");
  }
  CHECK(bad_files == listed.size());
  CHECK(bad_files >= 30);
}

TEST_CASE("every bad fixture is rejected at the listed path with the listed expectation") {
  const json manifest = io_test::fixture_json("fixtures.json");
  for (const auto& f : manifest.at("fixtures")) {
    const std::string path = io_test::fixture(f.at("file").get<std::string>());
    INFO(path);
    const parse_error e = io_test::expect_parse_error([&] { load_as(f.at("kind").get<std::string>(), path); });
    io_test::check_error(e, path, f.at("json_path").get<std::string>(), f.at("expected").get<std::string>());
    if (f.contains("got_contains")) CHECK(e.got().find(f.at("got_contains").get<std::string>()) != std::string::npos);
  }
}

TEST_CASE("every good fixture loads as the kind its name says") {
  std::size_t scenes = 0, plans = 0;
  for (const auto& path : io_test::json_files(io_test::data_dir(), false)) {
    const std::string name = path.filename().string();
    if (name.rfind("good-", 0) != 0) continue;
    INFO(name);
    if (name.find("scene") != std::string::npos) {
      CHECK_NOTHROW((void)io::load_scene(path.string()));
      ++scenes;
    } else if (name.find("plan") != std::string::npos) {
      CHECK_NOTHROW((void)io::load_plan(path.string()));
      ++plans;
    } else {
      FAIL_CHECK(name << " names neither a scene nor a plan");
    }
  }
  CHECK(scenes >= 3);
  CHECK(plans >= 3);
}
