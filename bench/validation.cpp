// Plan validation throughput: single tuples on the valid path, whole example plans, and tuples at a
// stance surrounded by many interaction points.
#include <bimanual/io/plan.hpp>
#include <bimanual/io/scene.hpp>
#include <bimanual/planning/check.hpp>
#include <bimanual/planning/rules.hpp>

#include <benchmark/benchmark.h>

#include <random>
#include <string>

namespace {

using namespace bimanual;

const std::string source_dir = BIMANUAL_SOURCE_DIR;

// A valid grasp at the first object point of the example store, checked again and again.
void tuple_valid_path(benchmark::State& state) {
  const Scene scene = io::load_scene(source_dir + "/examples/scenes/convenience_store.json");
  const Plan plan = io::load_plan(source_dir + "/examples/plans/good/heat_a_lunch_box.json");
  const Subgoal& first = plan.subgoals.front();
  const Pose stance = stance_at(*scene.find_object_point(first.object_point), scene.agent, scene.body);
  const HandState hands = initial_hand_state(scene);
  const auto sample = sample_points(scene, hands, stance);
  const BimanualTuple& t = first.tuples.front();
  if (!is_valid(scene, hands, sample, t)) state.SkipWithError("the first tuple of the example plan is not valid");
  for (auto _ : state) benchmark::DoNotOptimize(is_valid(scene, hands, sample, t));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(tuple_valid_path);

// Whole example plans: walk, sample, check and update, as bimanual-check does.
void whole_plan(benchmark::State& state, const char* plan_file) {
  const Scene scene = io::load_scene(source_dir + "/examples/scenes/convenience_store.json");
  const Plan plan = io::load_plan(source_dir + plan_file);
  std::size_t violations = 0;
  for (auto _ : state) {
    violations = 0;
    check_plan(scene, plan, [&](const Violation&) { ++violations; });
    benchmark::ClobberMemory();
  }
  if (violations != 0) state.SkipWithError("the example plan has violations");
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(plan.operations()));
  state.counters["tuples"] = static_cast<double>(plan.operations());
}
BENCHMARK_CAPTURE(whole_plan, heat_a_lunch_box, "/examples/plans/good/heat_a_lunch_box.json");
BENCHMARK_CAPTURE(whole_plan, buy_two_bottles_of_coke, "/examples/plans/good/buy_two_bottles_of_coke.json");

// One stance with N interaction points around it (all within reach): sampling plus checking a tuple.
void crowded_stance(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  Scene scene;
  scene.name = "crowded";
  scene.object_points.push_back({1, "table", Vec3(0, 0, 0.8), Pose{Vec3::Zero(), 0.0}});
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.8, 0.8);
  for (std::size_t i = 0; i < n; ++i) {
    InteractionPoint p;
    p.id = static_cast<point_id>(100 + i);
    p.position = Vec3(u(rng), 0.9, 0.3 + std::abs(u(rng)));
    p.descriptor = {"item_" + std::to_string(i), "body", {"small item"}, {Primitive::grasp, Primitive::lift}, {}};
    scene.interaction_points.push_back(std::move(p));
  }
  const Pose stance = scene.object_points[0].stance.value();
  const HandState hands;
  std::vector<SampledPoint> sample;
  sample_points(scene, hands, stance, sample);
  const SampledPoint* right = nullptr;
  for (const auto& s : sample)
    if (s.zone == Zone::right) right = &s;
  if (!right) {
    state.SkipWithError("no right-zone point");
    return;
  }
  const BimanualTuple t{{Primitive::grasp, right->point->id, ""}, {Primitive::idle, std::nullopt, ""}};
  for (auto _ : state) {
    sample_points(scene, hands, stance, sample);
    benchmark::DoNotOptimize(is_valid(scene, hands, sample, t));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(crowded_stance)->Arg(10)->Arg(100)->Arg(1000);

} // namespace
