// Planning time of the exact planner (world/search): every example scene-task, and scaling with 10, 50 and 200
// distractor objects (with their interaction points) generated around a base scene, a quarter of them next to
// the goal's objects. docs/benchmarks/planning.md records the results and the command.
#include <bimanual/core.hpp>
#include <bimanual/io/detail/reader.hpp>
#include <bimanual/io/navigation.hpp>
#include <bimanual/io/scene.hpp>
#include <bimanual/io/world.hpp>
#include <bimanual/navigation/scene_navigator.hpp>
#include <bimanual/world/search.hpp>
#include <bimanual/world/simulator.hpp>

#include <benchmark/benchmark.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace {

/// A scene file's parts, with the world in its plain form so distractors can be added.
struct Base {
  bimanual::Scene scene;
  bimanual::WorldSpec spec;
  std::optional<bimanual::NavigationGrid> grid;
};

Base load_base(const std::string& path) {
  namespace io = bimanual::io;
  const nlohmann::json j = io::detail::parse_json(io::detail::read_text_file(path), path);
  const io::detail::node root(j, "$", path);
  Base b;
  b.scene = io::scene_from_json(root);
  b.spec = io::world_spec_from_json(root.at("world"));
  b.grid = io::navigation_from_json(root);
  return b;
}

/// A small deterministic generator (the same numbers on every platform).
class lcg {
 public:
  explicit lcg(std::uint64_t seed) : s_(seed * 6364136223846793005ull + 1442695040888963407ull) {}
  double uniform() {
    s_ = s_ * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(s_ >> 11) * (1.0 / 9007199254740992.0);
  }
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  std::size_t below(std::size_t n) { return std::min(n - 1, static_cast<std::size_t>(uniform() * static_cast<double>(n))); }

 private:
  std::uint64_t s_;
};

/// Adds `count` distractor objects to `b`: small items (grasp), appliances (a button whose press turns them on),
/// surfaces (put) and cabinets (a door handle to pull open and an interior to put into, reachable only when
/// open). A quarter stand within a metre of a point of an object the task's goal names; the rest anywhere
/// within the object points' bounding box.
void add_distractors(Base& b, const std::string& task, std::size_t count, std::uint64_t seed) {
  lcg rng(seed);
  // Where the goal's objects are.
  std::vector<bimanual::Vec3> near;
  for (const auto& t : b.spec.tasks)
    if (t.instruction == task)
      for (const auto& p : b.scene.interaction_points)
        for (const auto& g : t.goal)
          if (g.find(p.descriptor.object) != std::string::npos) near.push_back(p.position);
  double x0 = 1e9, x1 = -1e9, z0 = 1e9, z1 = -1e9;
  for (const auto& o : b.scene.object_points) {
    x0 = std::min(x0, o.position.x() - 1.0);
    x1 = std::max(x1, o.position.x() + 1.0);
    z0 = std::min(z0, o.position.z() - 1.0);
    z1 = std::max(z1, o.position.z() + 1.0);
  }
  bimanual::point_id next_id = 100000;
  for (std::size_t i = 0; i < count; ++i) {
    bimanual::Vec3 at;
    if (!near.empty() && i % 4 == 0) {
      const bimanual::Vec3& c = near[rng.below(near.size())];
      const double r = rng.uniform(0.25, 1.0), a = rng.uniform(0.0, 6.283185307179586);
      at = bimanual::Vec3(c.x() + r * std::cos(a), rng.uniform(0.7, 1.2), c.z() + r * std::sin(a));
    } else {
      at = bimanual::Vec3(rng.uniform(x0, x1), rng.uniform(0.4, 1.4), rng.uniform(z0, z1));
    }
    const std::string name = "distractor_" + std::to_string(i);
    const double kind = rng.uniform();
    bimanual::WorldObjectSpec obj;
    obj.name = name;
    const auto point = [&](const std::string& part, std::initializer_list<bimanual::Primitive> aff,
                           std::vector<std::string> attributes, const bimanual::Vec3& pos) {
      bimanual::InteractionPoint p;
      p.id = next_id++;
      p.position = pos;
      p.descriptor.object = name;
      p.descriptor.part = part;
      p.descriptor.attributes = std::move(attributes);
      p.descriptor.affordances = bimanual::PrimitiveSet(aff);
      b.scene.interaction_points.push_back(p);
      return p.id;
    };
    if (kind < 0.6) {
      point("body", {bimanual::Primitive::grasp}, {"small item"}, at);
    } else if (kind < 0.8) {
      obj.mobility = bimanual::Mobility::fixed;
      obj.state.emplace_back("power", "off");
      const auto id = point("button", {bimanual::Primitive::press}, {"fixed", "button"}, at);
      bimanual::WorldActionSpec a;
      a.point = id;
      a.action = bimanual::Primitive::press;
      a.effects.push_back({true, {name + ".power == off"}, {name + ".power = on"}});
      b.spec.actions.push_back(a);
    } else if (kind < 0.95) {
      obj.mobility = bimanual::Mobility::fixed;
      point("top", {bimanual::Primitive::put}, {"fixed", "flat surface"}, at);
    } else {
      obj.mobility = bimanual::Mobility::fixed;
      obj.state.emplace_back("door", "closed");
      obj.access.push_back(name + ".door == open");
      const auto handle = point("handle", {bimanual::Primitive::pull}, {"fixed", "hinged"}, at);
      const auto inside = point("interior", {bimanual::Primitive::put}, {"fixed"}, at + bimanual::Vec3(0.0, -0.1, 0.2));
      bimanual::WorldActionSpec pull;
      pull.point = handle;
      pull.action = bimanual::Primitive::pull;
      pull.preconditions.push_back(name + ".door == closed");
      pull.effects.push_back({false, {}, {name + ".door = open"}});
      b.spec.actions.push_back(pull);
      bimanual::WorldActionSpec put;
      put.point = inside;
      put.action = bimanual::Primitive::put;
      put.place = bimanual::Relation::in;
      b.spec.actions.push_back(put);
    }
    b.spec.objects.push_back(std::move(obj));
  }
}

std::string scene_path(const std::string& stem) {
  return (std::filesystem::path(BIMANUAL_SOURCE_DIR) / "examples" / "scenes" / (stem + ".json")).string();
}

/// Plans `task` on `base` plus `distractors` distractor objects, once per iteration.
void plan_task(benchmark::State& state, const std::string& scene, const std::string& task, std::size_t distractors,
               const bimanual::SearchOptions& options = {}) {
  Base b = load_base(scene_path(scene));
  add_distractors(b, task, distractors, 7);
  bimanual::WorldTruth truth = bimanual::compile_world(b.spec, b.scene, scene + " with distractors");
  const bimanual::WorldTask* t = truth.find_task(task);
  if (!t) throw std::runtime_error("no task " + task);
  const bimanual::WorldTask wt = *t;
  bimanual::SymbolicSimulator sim(b.scene, std::move(truth));
  const bimanual::SceneNavigator nav(b.grid);
  bimanual::SearchResult r;
  for (auto _ : state) {
    r = bimanual::search_plan(sim, wt, nav, options);
    benchmark::DoNotOptimize(r.plan);
  }
  if (!r.proven_optimal()) state.SkipWithError(r.message.c_str());
  state.counters["op"] = static_cast<double>(r.operations());
  state.counters["nodes"] = static_cast<double>(r.nodes_expanded);
  state.counters["points"] = static_cast<double>(b.scene.interaction_points.size());
  state.counters["kept"] = static_cast<double>(r.relevance.kept_points());
}

struct Case {
  const char* scene;
  const char* task;
};

constexpr Case tasks[] = {
    {"yard", "throw away a trash"},
    {"yard", "water a flower"},
    {"store", "buy two bottles of coke"},
    {"store", "heat a lunch box"},
    {"cafe", "pour a tea"},
    {"cafe", "make a coffee"},
    {"yard", "carry the crate to the potting table"},
    {"yard", "clean up the yard"},
    {"cafe", "serve a cup of tea"},
    {"kitchen", "open the jar"},
    {"kitchen", "put the spoon in the drawer"},
    {"workshop", "put the battery in the drill"},
    {"workshop", "hang the hammer on the pegboard"},
};

const int registered = [] {
  for (const Case& c : tasks) {
    const std::string name = std::string("task/") + c.scene + "/" + c.task;
    benchmark::RegisterBenchmark(name.c_str(), [c](benchmark::State& s) { plan_task(s, c.scene, c.task, 0); })
        ->Unit(benchmark::kMillisecond);
  }
  for (const Case& c : tasks)
    for (std::size_t n : {10u, 50u, 200u}) {
      const std::string name = std::string("distractors/") + c.scene + "/" + c.task + "/" + std::to_string(n);
      benchmark::RegisterBenchmark(name.c_str(), [c, n](benchmark::State& s) { plan_task(s, c.scene, c.task, n); })
          ->Unit(benchmark::kMillisecond);
    }
  // The same searches without the heuristic (plain uniform cost), for comparison.
  bimanual::SearchOptions uniform;
  uniform.use_heuristic = false;
  for (const auto& [c, n] : {std::pair{tasks[3], std::size_t{0}}, std::pair{tasks[1], std::size_t{50}},
                             std::pair{tasks[1], std::size_t{200}}}) {
    const std::string name = std::string("uniform_cost/") + c.scene + "/" + c.task + "/" + std::to_string(n);
    benchmark::RegisterBenchmark(name.c_str(), [c = c, n = n, uniform](benchmark::State& s) {
      plan_task(s, c.scene, c.task, n, uniform);
    })->Unit(benchmark::kMillisecond);
  }
  return 0;
}();

} // namespace
