// Tests of include/bimanual/planning/task_match.hpp: matching free text to a scene's tasks with the offline
// embedder.
#include <bimanual/io/world.hpp>
#include <bimanual/planning/task_match.hpp>

#include <doctest/doctest.h>

#include <string>
#include <vector>

using namespace bimanual;

namespace {

std::vector<WorldTask> tasks_of(const std::string& stem) {
  return io::load_world_scene(std::string(BIMANUAL_SOURCE_DIR) + "/examples/scenes/" + stem + ".json").truth.tasks();
}

/// A task type of a user's own.
struct my_task {
  std::string instruction;
  std::vector<std::string> aliases;
};
struct no_aliases {
  std::string instruction;
};

static_assert(TaskText<WorldTask>);
static_assert(TaskText<my_task>);
static_assert(!TaskText<no_aliases>);

} // namespace

TEST_CASE("an instruction matches itself exactly, whatever its case and spacing") {
  const auto tasks = tasks_of("store");
  const TaskMatch m = match_task("  Heat   a LUNCH box ", tasks);
  REQUIRE(m.matched());
  CHECK(tasks[*m.task].instruction == "heat a lunch box");
  CHECK(m.exact);
  CHECK(m.score == doctest::Approx(1.0));
}

TEST_CASE("an alias matches its task") {
  const auto tasks = tasks_of("store");
  const TaskMatch m = match_task("microwave the lunch box", tasks);
  REQUIRE(m.matched());
  CHECK(tasks[*m.task].instruction == "heat a lunch box");
  CHECK(m.exact);
  CHECK(m.closest.front().text == "microwave the lunch box");
}

TEST_CASE("a paraphrase matches the closest task") {
  const auto store = tasks_of("store");
  const TaskMatch coke = match_task("buy coke", store);
  REQUIRE(coke.matched());
  CHECK(store[*coke.task].instruction == "buy two bottles of coke");
  CHECK_FALSE(coke.exact);
  const auto workshop = tasks_of("workshop");
  const TaskMatch battery = match_task("insert battery", workshop);
  REQUIRE(battery.matched());
  CHECK(workshop[*battery.task].instruction == "put the battery in the drill");
  const auto kitchen = tasks_of("kitchen");
  const TaskMatch jar = match_task("unscrew jar", kitchen);
  REQUIRE(jar.matched());
  CHECK(kitchen[*jar.task].instruction == "open the jar");
}

TEST_CASE("a text like no task matches nothing and lists the closest tasks, best first") {
  const auto tasks = tasks_of("yard");
  TaskMatchOptions o;
  o.candidates = 3;
  const TaskMatch m = match_task("fly to the moon", tasks, HashingEmbedder{}, o);
  CHECK_FALSE(m.matched());
  CHECK_FALSE(m.exact);
  REQUIRE(m.closest.size() == 3);
  for (std::size_t i = 1; i < m.closest.size(); ++i) CHECK(m.closest[i - 1].score >= m.closest[i].score);
  CHECK(m.score == doctest::Approx(m.closest.front().score));
  CHECK(m.score < o.threshold);
}

TEST_CASE("a resemblance in the action alone, with no word in common, is not a match") {
  // The embedder weighs actions heavily: "throw the can away" is close to "put away the spoon".
  const auto tasks = tasks_of("kitchen");
  const TaskMatch m = match_task("throw the can away", tasks);
  CHECK_FALSE(m.matched());
  REQUIRE(!m.closest.empty());
  CHECK(m.closest.front().score >= TaskMatchOptions{}.threshold);
  CHECK_FALSE(m.closest.front().shares_word);
}

TEST_CASE("the threshold decides how close a text must be") {
  const auto tasks = tasks_of("store");
  TaskMatchOptions strict;
  strict.threshold = 0.95;
  CHECK_FALSE(match_task("buy coke", tasks, HashingEmbedder{}, strict).matched());
  TaskMatchOptions loose;
  loose.threshold = 0.3;
  CHECK(match_task("buy coke", tasks, HashingEmbedder{}, loose).matched());
}

TEST_CASE("tasks of any type with an instruction and aliases can be matched") {
  const std::vector<my_task> tasks{{"water the plants", {"water a flower"}}, {"feed the cat", {}}};
  const TaskMatch m = match_task("water the flowers", tasks);
  REQUIRE(m.matched());
  CHECK(*m.task == 0);
  const TaskMatch none = match_task("anything", std::vector<my_task>{});
  CHECK_FALSE(none.matched());
  CHECK(none.closest.empty());
}
