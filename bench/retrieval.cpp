// Top-10 cosine retrieval over 10^4 skills x 768 dimensions, against one streaming read of the
// same matrix (the floor any exact search must pay). docs/benchmarks/retrieval.md has the figures.
#include <bimanual/skills.hpp>

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace {

constexpr std::size_t rows = 10'000;
constexpr std::size_t dims = 768;

// A fixed-seed generator of floats in [-1, 1) (splitmix64), the same on every platform.
struct Random {
  std::uint64_t state;
  float next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return static_cast<float>(static_cast<double>(z >> 40) / static_cast<double>(1ull << 23) - 1.0);
  }
  std::vector<float> unit_vector(std::size_t n) {
    std::vector<float> v(n);
    double norm = 0.0;
    for (float& x : v) {
      x = next();
      norm += static_cast<double>(x) * x;
    }
    for (float& x : v) x = static_cast<float>(x / std::sqrt(norm));
    return v;
  }
};

const bimanual::SkillIndex& random_index() {
  static const bimanual::SkillIndex index = [] {
    bimanual::HashingEmbedderOptions o;
    o.dimension = dims;
    bimanual::SkillIndex idx{bimanual::HashingEmbedder(o)};
    idx.reserve(rows);
    Random rng{42};
    for (std::size_t i = 0; i < rows; ++i) idx.add("skill " + std::to_string(i), rng.unit_vector(dims));
    return idx;
  }();
  return index;
}

const std::size_t matrix_bytes = rows * dims * sizeof(float);

void top10_over_10k_x_768(benchmark::State& state) {
  const auto& idx = random_index();
  Random rng{7};
  const std::vector<float> query = rng.unit_vector(dims);
  for (auto _ : state) {
    auto hits = idx.top_k(std::span<const float>(query), 10);
    benchmark::DoNotOptimize(hits.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(matrix_bytes));
}
BENCHMARK(top10_over_10k_x_768)->Unit(benchmark::kMillisecond);

// The matrix-vector product alone (all 10^4 cosines, no selection).
void cosine_scores_10k_x_768(benchmark::State& state) {
  const auto& idx = random_index();
  Random rng{7};
  const std::vector<float> query = rng.unit_vector(dims);
  for (auto _ : state) {
    Eigen::VectorXf s = idx.scores(std::span<const float>(query));
    benchmark::DoNotOptimize(s.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(matrix_bytes));
}
BENCHMARK(cosine_scores_10k_x_768)->Unit(benchmark::kMillisecond);

void streaming_read_10k_x_768(benchmark::State& state) {
  const auto& idx = random_index();
  for (auto _ : state) {
    float sum = idx.matrix().sum();
    benchmark::DoNotOptimize(sum);
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(matrix_bytes));
}
BENCHMARK(streaming_read_10k_x_768)->Unit(benchmark::kMillisecond);

// The refiner's real case: a free-form skill text against the shipped library (embedding included).
void top10_text_query_shipped_library(benchmark::State& state) {
  static const bimanual::SkillIndex idx(bimanual::load_skill_library(BIMANUAL_SKILLS_DIR));
  for (auto _ : state) {
    auto hits = idx.top_k(std::string_view("use both hands to pick up the two cans"), 10);
    benchmark::DoNotOptimize(hits.data());
  }
}
BENCHMARK(top10_text_query_shipped_library)->Unit(benchmark::kMicrosecond);

void embed_one_text(benchmark::State& state) {
  const bimanual::HashingEmbedder e;
  for (auto _ : state) {
    auto v = e.embed("open the microwave door while still holding the lunch box");
    benchmark::DoNotOptimize(v.data());
  }
}
BENCHMARK(embed_one_text)->Unit(benchmark::kMicrosecond);

} // namespace
