// Adjacency graph build: the uniform grid against all pairs, at constant point density.
//
// Points are uniform in a box 2 m high whose floor area grows with n (one point per cubic metre),
// and the threshold is 1 m, so each point has about 3.4 neighbours at every size. Each build
// includes everything the constructor does: ordering by id, finding edges, neighbour lists and
// clusters. Figures and the command that produced them: docs/benchmarks/adjacency.md.

#include <bimanual/core/points.hpp>
#include <bimanual/graph/adjacency.hpp>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

namespace {

using namespace bimanual;

constexpr double threshold = 1.0; // metres
constexpr double density = 1.0;   // points per cubic metre
constexpr double height = 2.0;    // metres

// n points with ids 0 .. n-1 in input order (as scene files list them).
std::vector<ObjectPoint> uniform_points(std::size_t n) {
  std::mt19937 rng(42);
  const auto unit = [&] { return double(rng()) / 4294967296.0; };
  const double side = std::sqrt(double(n) / (density * height));
  std::vector<ObjectPoint> pts(n);
  for (std::size_t i = 0; i < n; ++i) {
    pts[i].id = static_cast<point_id>(i);
    pts[i].position = Vec3(unit() * side, unit() * height, unit() * side);
  }
  return pts;
}

// What the last graph built looks like, as counters next to the timings.
struct shape {
  std::size_t points = 0, edges = 0, clusters = 0;
};

void report(benchmark::State& state, const shape& s) {
  state.counters["points"] = double(s.points);
  state.counters["edges"] = double(s.edges);
  state.counters["mean_degree"] = s.points == 0 ? 0.0 : 2.0 * double(s.edges) / double(s.points);
  state.counters["clusters"] = double(s.clusters);
  state.SetComplexityN(static_cast<std::int64_t>(s.points));
}

void build(benchmark::State& state, adjacency_build how, bool shuffled) {
  auto pts = uniform_points(static_cast<std::size_t>(state.range(0)));
  if (shuffled) std::shuffle(pts.begin(), pts.end(), std::mt19937(7));
  const adjacency_options options{.metric = distance_metric::euclidean, .build = how};
  shape last;
  for (auto _ : state) {
    const adjacency_graph g(pts, threshold, options);
    last = {g.size(), g.edge_count(), g.cluster_count()};
    benchmark::DoNotOptimize(last);
  }
  report(state, last);
}

// The grid, ids already ascending.
void grid_build(benchmark::State& state) { build(state, adjacency_build::grid, false); }
// The grid, points in random order (the constructor sorts them by id first).
void grid_build_shuffled(benchmark::State& state) { build(state, adjacency_build::grid, true); }
// Every pair tested.
void all_pairs_build(benchmark::State& state) { build(state, adjacency_build::all_pairs, false); }

// The fastest repetition is the figure least disturbed by other processes on a shared machine.
double fastest(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::min_element(v.begin(), v.end()); }

} // namespace

BENCHMARK(grid_build)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)
    ->ComputeStatistics("min", fastest)->Complexity();
BENCHMARK(grid_build_shuffled)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)
    ->ComputeStatistics("min", fastest)->Complexity();
BENCHMARK(all_pairs_build)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)
    ->ComputeStatistics("min", fastest)->Complexity();
