#include <bimanual/error.hpp>
#include <bimanual/io/navigation.hpp>

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>
#include <string>

using namespace bimanual;

namespace {

std::string data(const std::string& name) {
  return (std::filesystem::path(BIMANUAL_SOURCE_DIR) / "tests" / "data" / "navigation" / name).string();
}

// A scene document around the given navigation section text.
std::string with_navigation(const std::string& section) {
  return R"({"format": "bimanual-scene/1", "name": "t", "object_points": [], "interaction_points": [],
            "navigation": )" +
         section + "}";
}

// The parse_error the section raises; fails the test when it parses.
parse_error rejection(const std::string& section) {
  try {
    (void)io::parse_navigation(with_navigation(section), "scene.json");
  } catch (const parse_error& e) {
    return e;
  }
  FAIL("the section was accepted: " << section);
  return parse_error("", "", "");
}

} // namespace

TEST_CASE("a navigation section loads into the grid it describes") {
  const auto grid = io::parse_navigation(
      with_navigation(R"({"cell": 0.5, "origin": [-1.0, 2.0], "size": [6, 4], "blocked": [[0.0, 2.0, 0.6, 4.0]]})"),
      "scene.json");
  REQUIRE(grid.has_value());
  CHECK(grid->cell_size() == 0.5);
  CHECK(grid->spec().origin_x == -1.0);
  CHECK(grid->spec().origin_z == 2.0);
  CHECK(grid->size_x() == 6);
  CHECK(grid->size_z() == 4);
  REQUIRE(grid->spec().blocked.size() == 1);
  // Centres x 0.25 (column 2) lie in [0, 0.6]; every row.
  CHECK(grid->blocked_count() == 4);
  CHECK(grid->blocked(GridCell{2, 3}));
  CHECK(grid->walkable(GridCell{3, 0}));
}

TEST_CASE("blocked rectangles are optional") {
  const auto grid = io::parse_navigation(with_navigation(R"({"cell": 1, "origin": [0, 0], "size": [3, 3]})"), "s.json");
  REQUIRE(grid.has_value());
  CHECK(grid->blocked_count() == 0);
}

TEST_CASE("a scene without a navigation section has no grid") {
  CHECK_FALSE(io::load_navigation(data("no_grid.json")).has_value());
  CHECK_FALSE(io::parse_navigation(with_navigation("null"), "s.json").has_value());
}

TEST_CASE("a malformed navigation section names the file, the JSON path and what was expected") {
  struct bad {
    const char* section;
    const char* path;
    const char* expected;
  };
  const bad cases[] = {
      {R"([1, 2])", "$.navigation", "an object"},
      {R"({"origin": [0, 0], "size": [3, 3]})", "$.navigation", "a field \"cell\""},
      {R"({"cell": 0, "origin": [0, 0], "size": [3, 3]})", "$.navigation.cell", "a number greater than 0"},
      {R"({"cell": -0.25, "origin": [0, 0], "size": [3, 3]})", "$.navigation.cell", "a number greater than 0"},
      {R"({"cell": "big", "origin": [0, 0], "size": [3, 3]})", "$.navigation.cell", "a number"},
      {R"({"cell": 1, "size": [3, 3]})", "$.navigation", "a field \"origin\""},
      {R"({"cell": 1, "origin": [0, 0, 0], "size": [3, 3]})", "$.navigation.origin", "an array of two numbers [x, z]"},
      {R"({"cell": 1, "origin": [0, "a"], "size": [3, 3]})", "$.navigation.origin[1]", "a number"},
      {R"({"cell": 1, "origin": [0, 0]})", "$.navigation", "a field \"size\""},
      {R"({"cell": 1, "origin": [0, 0], "size": [3]})", "$.navigation.size",
       "an array of two integers [cells along x, cells along z]"},
      {R"({"cell": 1, "origin": [0, 0], "size": [3.5, 3]})", "$.navigation.size[0]", "an integer"},
      {R"({"cell": 1, "origin": [0, 0], "size": [3, 0]})", "$.navigation.size[1]", "an integer of at least 1"},
      {R"({"cell": 1, "origin": [0, 0], "size": [-3, 2]})", "$.navigation.size[0]", "an integer of at least 1"},
      {R"({"cell": 1, "origin": [0, 0], "size": [3000, 3000]})", "$.navigation.size",
       "a grid of at most 4194304 cells"},
      {R"({"cell": 1, "origin": [0, 0], "size": [3, 3], "blocked": {}})", "$.navigation.blocked", "an array"},
      {R"({"cell": 1, "origin": [0, 0], "size": [3, 3], "blocked": [[0, 0, 1]]})", "$.navigation.blocked[0]",
       "a rectangle [x0, z0, x1, z1] of four numbers"},
      {R"({"cell": 1, "origin": [0, 0], "size": [3, 3], "blocked": [[0, 0, 1, 1], [0, 0, 1, true]]})",
       "$.navigation.blocked[1][3]", "a number"},
      {R"({"cell": 1, "origin": [0, 0], "size": [3, 3], "blocked": [[2, 0, 1, 1]]})", "$.navigation.blocked[0]",
       "a rectangle [x0, z0, x1, z1] with x0 < x1 and z0 < z1"},
      {R"({"cell": 1, "origin": [0, 0], "size": [3, 3], "blocked": [[0, 1, 1, 1]]})", "$.navigation.blocked[0]",
       "a rectangle [x0, z0, x1, z1] with x0 < x1 and z0 < z1"},
  };
  for (const bad& b : cases) {
    CAPTURE(b.section);
    const parse_error e = rejection(b.section);
    CHECK(e.file() == "scene.json");
    CHECK(e.json_path() == b.path);
    CHECK(e.expected() == b.expected);
    CHECK(std::string(e.what()).find("scene.json: " + std::string(b.path)) == 0);
  }
}

TEST_CASE("a grid too large says how many cells it asked for") {
  const parse_error e = rejection(R"({"cell": 1, "origin": [0, 0], "size": [3000, 3000]})");
  CHECK(e.got() == "3000 x 3000 = 9000000 cells");
}

TEST_CASE("invalid JSON and a missing file are rejected before any grid is built") {
  CHECK_THROWS_AS((void)io::parse_navigation("{\"navigation\": ", "broken.json"), parse_error);
  CHECK_THROWS_AS((void)io::load_navigation(data("no_such_file.json")), file_error);
}

TEST_CASE("a grid written as a section reads back equal") {
  const auto grid = io::load_navigation(data("room.json"));
  REQUIRE(grid.has_value());
  const nlohmann::ordered_json j = io::navigation_to_json(*grid);
  CHECK(j.begin().key() == "cell");
  const std::string file = "<written>";
  const NavigationGrid back = io::navigation_grid_from_json(io::detail::node(nlohmann::json(j), "$", file));
  CHECK(back.spec() == grid->spec());
  CHECK(back.blocked_count() == grid->blocked_count());
}

TEST_CASE("a navigable scene loads with its grid and all stances reachable") {
  const io::NavigableScene s = io::load_navigable_scene(data("room.json"));
  CHECK(s.scene.name == "room");
  REQUIRE(s.navigator.has_grid());
  CHECK(s.navigator.grid()->size_x() == 16);
  const NavigationPath p = s.navigator.path(s.scene.agent, s.scene.object_points[1].stance->position);
  CHECK(p.ok());
}

TEST_CASE("a scene without a grid walks straight lines to every stance") {
  const io::NavigableScene s = io::load_navigable_scene(data("no_grid.json"));
  CHECK_FALSE(s.navigator.has_grid());
}

TEST_CASE("an unreachable stance is an error naming the object point and its JSON path") {
  try {
    (void)io::load_navigable_scene(data("room_closet_stance.json"));
    FAIL("the scene was accepted");
  } catch (const parse_error& e) {
    CHECK(e.json_path() == "$.object_points[1].stance.position");
    CHECK(e.expected() == "a stance in a walkable cell reachable from the agent's start");
    CHECK(e.got() ==
          "object point 5 (\"closet shelf\"): its stance at (3.00, 3.00) cannot be reached from the agent's start");
    CHECK(e.file() == data("room_closet_stance.json"));
  }
}

TEST_CASE("a stance in a blocked cell and a blocked start are errors at their paths") {
  nlohmann::json j = nlohmann::json::parse(io::detail::read_text_file(data("room.json")));
  SUBCASE("a stance on the counter") {
    j["object_points"][0]["stance"]["position"] = {0.5, 0.0, 1.1};
    try {
      (void)io::parse_navigable_scene(j.dump(), "edited.json");
      FAIL("the scene was accepted");
    } catch (const parse_error& e) {
      CHECK(e.json_path() == "$.object_points[0].stance.position");
      CHECK(e.got() == "object point 1 (\"counter\"): its stance at (0.50, 1.10) lies in a blocked cell");
    }
  }
  SUBCASE("a derived stance inside the closet is reported at the object point") {
    j["object_points"][1].erase("stance");
    j["object_points"][1]["position"] = {3.5, 0.3, 3.9};
    try {
      (void)io::parse_navigable_scene(j.dump(), "edited.json");
      FAIL("the scene was accepted");
    } catch (const parse_error& e) {
      CHECK(e.json_path() == "$.object_points[1]");
    }
  }
  SUBCASE("the agent starts on the counter") {
    j["agent"]["position"] = {0.5, 0.0, 1.1};
    try {
      (void)io::parse_navigable_scene(j.dump(), "edited.json");
      FAIL("the scene was accepted");
    } catch (const parse_error& e) {
      CHECK(e.json_path() == "$.agent.position");
      CHECK(e.expected() == "an agent start in a walkable cell of the navigation grid");
      CHECK(e.got() == "a start at (0.50, 1.10) in a blocked cell");
    }
  }
  SUBCASE("the agent starts outside the grid") {
    j["agent"]["position"] = {-3.0, 0.0, 1.0};
    try {
      (void)io::parse_navigable_scene(j.dump(), "edited.json");
      FAIL("the scene was accepted");
    } catch (const parse_error& e) {
      CHECK(e.json_path() == "$.agent.position");
      CHECK(e.got() == "a start at (-3.00, 1.00) outside the grid");
    }
  }
}

TEST_CASE("a malformed scene is rejected by the scene loader before navigation is read") {
  CHECK_THROWS_AS((void)io::parse_navigable_scene(R"({"format": "bimanual-scene/1"})", "s.json"), parse_error);
}
