#include <bimanual/core/points.hpp>
#include <bimanual/graph/adjacency.hpp>
#include <bimanual/graph/concepts.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <list>
#include <random>
#include <iterator>
#include <ranges>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

using namespace bimanual;

namespace {

// A minimal user type that satisfies PositionedPoint through its members.
struct plain_point {
  int id = 0;
  Vec3 position = Vec3::Zero();
};

// A user type whose id and position are member functions.
class accessor_point {
public:
  accessor_point(std::uint32_t key, Vec3 where) : key_(key), where_(std::move(where)) {}
  [[nodiscard]] std::uint32_t id() const noexcept { return key_; }
  [[nodiscard]] const Vec3& position() const noexcept { return where_; }

private:
  std::uint32_t key_;
  Vec3 where_;
};

// An engine-style type with its own names, adapted through point_traits.
struct engine_actor {
  long long handle = 0;
  float location[3] = {0.0f, 0.0f, 0.0f};
};

// Types that must not satisfy the concept.
struct no_position {
  point_id id = 0;
};
struct no_id {
  Vec3 position = Vec3::Zero();
};
struct float_position {
  point_id id = 0;
  Eigen::Vector3f position = Eigen::Vector3f::Zero();
};
struct bool_id {
  bool id = false;
  Vec3 position = Vec3::Zero();
};

} // namespace

template <>
struct bimanual::point_traits<engine_actor> {
  static point_id id(const engine_actor& a) noexcept { return a.handle; }
  static Vec3 position(const engine_actor& a) noexcept {
    return {double(a.location[0]), double(a.location[1]), double(a.location[2])};
  }
};

static_assert(PositionedPoint<ObjectPoint>, "object points carry an id and a position");
static_assert(PositionedPoint<InteractionPoint>, "interaction points carry an id and a position");
static_assert(PositionedPoint<plain_point>, "members id and position suffice");
static_assert(PositionedPoint<accessor_point>, "member functions id() and position() suffice");
static_assert(PositionedPoint<engine_actor>, "a point_traits specialization suffices");
static_assert(!PositionedPoint<no_position>, "a type without a position is not a positioned point");
static_assert(!PositionedPoint<no_id>, "a type without an id is not a positioned point");
static_assert(!PositionedPoint<float_position>, "a position must be a bimanual::Vec3 unless point_traits says so");
static_assert(!PositionedPoint<bool_id>, "a bool is not an id");
static_assert(!PositionedPoint<int>, "an int is not a positioned point");
static_assert(std::ranges::forward_range<cluster_range>, "clusters are a forward range");
static_assert(std::ranges::sized_range<cluster_range>, "clusters know their count");
static_assert(std::same_as<std::ranges::range_value_t<cluster_range>, std::span<const point_id>>,
              "a cluster is a span of ids");

namespace {

ObjectPoint op(point_id id, double x, double y, double z, std::string label = {}) {
  ObjectPoint o;
  o.id = id;
  o.label = std::move(label);
  o.position = Vec3(x, y, z);
  return o;
}

std::vector<point_id> ids(std::span<const point_id> s) { return {s.begin(), s.end()}; }

std::vector<std::vector<point_id>> clusters_of(const adjacency_graph& g) {
  std::vector<std::vector<point_id>> out;
  for (const auto c : g.clusters()) out.push_back(ids(c));
  return out;
}

// Every way to build a graph; each must give the same graph.
constexpr adjacency_build every_build[] = {adjacency_build::automatic, adjacency_build::grid,
                                           adjacency_build::all_pairs};

constexpr double not_a_number = std::numeric_limits<double>::quiet_NaN();
constexpr double inf = std::numeric_limits<double>::infinity();

// Two chains and a loner, inserted out of id order: 1-2-3 (0.8 m steps), 10-11, 20.
std::vector<ObjectPoint> small_scene() {
  return {op(11, 5, 0, 0.5), op(3, 1.6, 0, 0), op(20, 10, 0, 10), op(1, 0, 0, 0), op(10, 5, 0, 0), op(2, 0.8, 0, 0)};
}

} // namespace

TEST_CASE("a pair exactly at the threshold is within it and one just beyond is not") {
  CHECK(within_threshold(Vec3(0, 0, 0), Vec3(0.25, 0, 0), 0.25));
  CHECK(within_threshold(Vec3(0, 0, 0), Vec3(0, 0.3, 0), 0.3));
  CHECK(within_threshold(Vec3(1, 2, 3), Vec3(1, 2, 3 - 0.75), 0.75));
  CHECK_FALSE(within_threshold(Vec3(0, 0, 0), Vec3(std::nextafter(0.25, 1.0), 0, 0), 0.25));
  CHECK_FALSE(within_threshold(Vec3(0, 0, 0), Vec3(0.3, 0, 0), std::nextafter(0.3, 0.0)));
  // 3-4-5 triangle: exactly 5 apart.
  CHECK(within_threshold(Vec3(0, 0, 0), Vec3(3, 0, 4), 5.0));
  CHECK_FALSE(within_threshold(Vec3(0, 0, 0), Vec3(3, 0, 4), 4.999));
}

TEST_CASE("within_threshold agrees with the textbook squared distance on ordinary coordinates") {
  std::mt19937 rng(7);
  const auto unit = [&] { return double(rng()) / 4294967296.0; };
  for (double t : {1.0, 0.3, 2.5, 0.07}) {
    int agreements = 0;
    for (int k = 0; k < 2000; ++k) {
      const Vec3 a(unit() * 3 * t, unit() * 3 * t, unit() * 3 * t);
      const Vec3 b(unit() * 3 * t, unit() * 3 * t, unit() * 3 * t);
      const double dx = a.x() - b.x(), dy = a.y() - b.y(), dz = a.z() - b.z();
      const bool textbook = dx * dx + dy * dy + dz * dz <= t * t;
      const bool ground = dx * dx + dz * dz <= t * t;
      agreements += within_threshold(a, b, t) == textbook;
      agreements += within_threshold(a, b, t, distance_metric::ground_plane) == ground;
    }
    CHECK(agreements == 4000);
  }
}

TEST_CASE("the ground-plane metric ignores height") {
  const Vec3 floor(0, 0, 0), shelf_top(0.3, 2.0, 0.4);
  CHECK_FALSE(within_threshold(floor, shelf_top, 1.0));
  CHECK(within_threshold(floor, shelf_top, 1.0, distance_metric::ground_plane));
  CHECK(within_threshold(floor, Vec3(0.6, not_a_number, 0.8), 1.0, distance_metric::ground_plane));
  CHECK_FALSE(within_threshold(floor, Vec3(0.6, not_a_number, 0.8), 1.0));
  CHECK(to_string(distance_metric::ground_plane) == "ground_plane");
  CHECK(to_string(distance_metric::euclidean) == "euclidean");
  for (const adjacency_build build : every_build) {
    const std::string_view method = to_string(build);
    CAPTURE(method);
    const adjacency_graph euclid({op(1, 0, 0, 0), op(2, 0.3, 2.0, 0.4)}, 1.0, {.build = build});
    const adjacency_graph ground({op(1, 0, 0, 0), op(2, 0.3, 2.0, 0.4)}, 1.0,
                                 {.metric = distance_metric::ground_plane, .build = build});
    CHECK_FALSE(euclid.adjacent(1, 2));
    CHECK(ground.adjacent(1, 2));
    CHECK(ground.metric() == distance_metric::ground_plane);
    CHECK(euclid.metric() == distance_metric::euclidean);
    CHECK(euclid.options().build == build);
  }
  CHECK(to_string(adjacency_build::automatic) == "automatic");
  CHECK(to_string(adjacency_build::grid) == "grid");
  CHECK(to_string(adjacency_build::all_pairs) == "all_pairs");
}

TEST_CASE("invalid thresholds link nothing and keep every point a vertex") {
  for (double t : {0.0, -0.0, -1.0, not_a_number, inf, -inf}) {
    CAPTURE(t);
    CHECK_FALSE(is_valid_threshold(t));
    CHECK_FALSE(within_threshold(Vec3(1, 1, 1), Vec3(1, 1, 1), t));
    for (const adjacency_build build : every_build) {
      const adjacency_graph g(small_scene(), t, {.build = build});
      CHECK_FALSE(g.has_valid_threshold());
      CHECK(g.size() == 6);
      CHECK(g.edge_count() == 0);
      CHECK(g.edges().empty());
      CHECK(g.neighbours(2).empty());
      CHECK_FALSE(g.adjacent(1, 2));
      CHECK(g.cluster_count() == 6);
      CHECK(ids(g.cluster_of(2)) == std::vector<point_id>{2});
    }
  }
  CHECK(is_valid_threshold(std::numeric_limits<double>::denorm_min()));
  CHECK(is_valid_threshold(std::numeric_limits<double>::max()));
}

TEST_CASE("huge and tiny thresholds neither overflow nor underflow") {
  CHECK(within_threshold(Vec3(0, 0, 0), Vec3(0.7e200, 0.7e200, 0), 1e200));
  CHECK_FALSE(within_threshold(Vec3(0, 0, 0), Vec3(1e200, 1e200, 0), 1e200));
  CHECK(within_threshold(Vec3(0, 0, 0), Vec3(1e-200, 0, 0), 1e-200));
  CHECK(within_threshold(Vec3(0, 0, 0), Vec3(0.7e-200, 0, 0.7e-200), 1e-200));
  CHECK_FALSE(within_threshold(Vec3(0, 0, 0), Vec3(2e-200, 0, 0), 1e-200));
  const double smallest = std::numeric_limits<double>::denorm_min();
  CHECK(within_threshold(Vec3(0, 0, 0), Vec3(smallest, 0, 0), smallest));
  CHECK_FALSE(within_threshold(Vec3(0, 0, 0), Vec3(2 * smallest, 0, 0), smallest));
  const double largest = std::numeric_limits<double>::max();
  CHECK(within_threshold(Vec3(0, 0, 0), Vec3(largest, 0, 0), largest));
  CHECK_FALSE(within_threshold(Vec3(-largest, 0, 0), Vec3(largest, 0, 0), largest));
  // Identical far-away points are at distance zero for any threshold.
  CHECK(within_threshold(Vec3(1e300, -1e300, 1e300), Vec3(1e300, -1e300, 1e300), 1e-300));
  for (const adjacency_build build : every_build) {
    const std::string_view method = to_string(build);
    CAPTURE(method);
    const adjacency_graph far({op(1, 1e300, 0, 0), op(2, 1e300, 0, 0), op(3, -1e300, 0, 0)}, 1e-300, {.build = build});
    CHECK(far.adjacent(1, 2));
    CHECK_FALSE(far.adjacent(1, 3));
    const adjacency_graph extremes({op(1, -largest, 0, 0), op(2, largest, 0, 0), op(3, 0, 0, 0)}, largest,
                                   {.build = build});
    CHECK(extremes.adjacent(1, 3));
    CHECK(extremes.adjacent(2, 3));
    CHECK_FALSE(extremes.adjacent(1, 2));
  }
}

TEST_CASE("a point with a non-finite coordinate has no neighbours") {
  const std::vector<ObjectPoint> pts{op(1, 0, 0, 0), op(2, not_a_number, 0, 0), op(3, 0, inf, 0), op(4, 0.5, 0, 0),
                                     op(5, 0.2, not_a_number, 0.1)};
  for (const adjacency_build build : every_build) {
    const adjacency_graph g(pts, 1.0, {.build = build});
    CHECK(g.size() == 5);
    CHECK(g.neighbours(2).empty());
    CHECK(g.neighbours(3).empty());
    CHECK(g.neighbours(5).empty());
    CHECK(ids(g.neighbours(1)) == std::vector<point_id>{4});
    CHECK(ids(g.cluster_of(2)) == std::vector<point_id>{2});
    const adjacency_graph ground(pts, 1.0, {.metric = distance_metric::ground_plane, .build = build});
    CHECK(ids(ground.neighbours(1)) == std::vector<point_id>{3, 4, 5}); // height is not measured
    CHECK(ground.neighbours(2).empty());
  }
}

TEST_CASE("neighbours are sorted by id whatever the input order") {
  for (const adjacency_build build : every_build) {
    const std::string_view method = to_string(build);
    CAPTURE(method);
    const adjacency_graph g(small_scene(), 1.0, {.build = build});
    CHECK(ids(g.vertices()) == std::vector<point_id>{1, 2, 3, 10, 11, 20});
    CHECK(ids(g.neighbours(2)) == std::vector<point_id>{1, 3});
    CHECK(ids(g.neighbours(1)) == std::vector<point_id>{2});
    CHECK(ids(g.neighbours(3)) == std::vector<point_id>{2});
    CHECK(ids(g.neighbours(10)) == std::vector<point_id>{11});
    CHECK(g.neighbours(20).empty());

    std::vector<ObjectPoint> star{op(50, 0, 0, 0)};
    for (point_id id : {9, 3, 77, 41, 5, 60}) star.push_back(op(id, 0.1 * double(id % 7), 0.0, 0.05));
    const adjacency_graph s(star, 1.0, {.build = build});
    CHECK(ids(s.neighbours(50)) == std::vector<point_id>{3, 5, 9, 41, 60, 77});
  }
}

TEST_CASE("adjacent is symmetric, false for a point with itself and for pairs beyond the threshold") {
  for (const adjacency_build build : every_build) {
    const std::string_view method = to_string(build);
    CAPTURE(method);
    const adjacency_graph g(small_scene(), 1.0, {.build = build});
    CHECK(g.adjacent(1, 2));
    CHECK(g.adjacent(2, 1));
    CHECK(g.adjacent(2, 3));
    CHECK(g.adjacent(11, 10));
    CHECK_FALSE(g.adjacent(1, 3));
    CHECK_FALSE(g.adjacent(1, 1));
    CHECK_FALSE(g.adjacent(3, 10));
  }
}

TEST_CASE("degree and edge counts follow the links") {
  for (const adjacency_build build : every_build) {
    const std::string_view method = to_string(build);
    CAPTURE(method);
    const adjacency_graph g(small_scene(), 1.0, {.build = build});
    CHECK(g.degree(2) == 2);
    CHECK(g.degree(1) == 1);
    CHECK(g.degree(20) == 0);
    CHECK(g.edge_count() == 3);
    CHECK(g.edges() == std::vector<adjacency_edge>{{1, 2}, {2, 3}, {10, 11}});
    const adjacency_graph wider(small_scene(), 1.6, {.build = build}); // 1-3 is exactly 1.6 apart
    CHECK(wider.adjacent(1, 3));
    CHECK(wider.edge_count() == 4);
  }
}

TEST_CASE("clusters are sorted components ordered by their smallest id") {
  for (const adjacency_build build : every_build) {
    const std::string_view method = to_string(build);
    CAPTURE(method);
    const adjacency_graph g(small_scene(), 1.0, {.build = build});
    CHECK(clusters_of(g) == std::vector<std::vector<point_id>>{{1, 2, 3}, {10, 11}, {20}});
    CHECK(g.cluster_count() == 3);
    CHECK(g.clusters().size() == 3);
    CHECK(ids(g.clusters()[1]) == std::vector<point_id>{10, 11});

    // Interleaved ids: {1, 50} and {2, 3}; the component holding 1 comes first.
    const adjacency_graph mixed({op(3, 10, 0, 0), op(50, 0.5, 0, 0), op(2, 10.5, 0, 0), op(1, 0, 0, 0)}, 1.0,
                                {.build = build});
    CHECK(clusters_of(mixed) == std::vector<std::vector<point_id>>{{1, 50}, {2, 3}});
  }
}

TEST_CASE("cluster_of, cluster_index and same_cluster name a point's component") {
  for (const adjacency_build build : every_build) {
    const std::string_view method = to_string(build);
    CAPTURE(method);
    const adjacency_graph g(small_scene(), 1.0, {.build = build});
    CHECK(ids(g.cluster_of(3)) == std::vector<point_id>{1, 2, 3});
    CHECK(ids(g.cluster_of(11)) == std::vector<point_id>{10, 11});
    CHECK(g.cluster_index(1) == std::optional<std::size_t>(0));
    CHECK(g.cluster_index(20) == std::optional<std::size_t>(2));
    CHECK(g.same_cluster(1, 3)); // linked through 2, not adjacent
    CHECK_FALSE(g.adjacent(1, 3));
    CHECK_FALSE(g.same_cluster(1, 10));
    CHECK(g.same_cluster(20, 20));
  }
}

TEST_CASE("unknown ids have no neighbours, no cluster and are adjacent to nothing") {
  for (const adjacency_build build : every_build) {
    const std::string_view method = to_string(build);
    CAPTURE(method);
    const adjacency_graph g(small_scene(), 1.0, {.build = build});
    CHECK_FALSE(g.contains(99));
    CHECK(g.contains(10));
    CHECK(g.neighbours(99).empty());
    CHECK(g.degree(99) == 0);
    CHECK_FALSE(g.adjacent(99, 1));
    CHECK_FALSE(g.adjacent(1, 99));
    CHECK(g.cluster_of(99).empty());
    CHECK_FALSE(g.cluster_index(99).has_value());
    CHECK_FALSE(g.same_cluster(99, 99));
    CHECK_FALSE(g.index_of(99).has_value());
    CHECK(g.find_position(99) == nullptr);
    CHECK(g.index_of(10) == std::optional<std::size_t>(3));
    const Vec3* ten = g.find_position(10);
    CHECK(ten != nullptr);
    CHECK((ten && *ten == Vec3(5, 0, 0)));
  }
}

TEST_CASE("with duplicate ids the first point of an id wins") {
  const std::vector<ObjectPoint> pts{op(1, 0, 0, 0), op(2, 5, 0, 0), op(1, 4.5, 0, 0)};
  for (const adjacency_build build : every_build) {
    const adjacency_graph g(pts, 1.0, {.build = build});
    CHECK(g.size() == 2);
    CHECK_FALSE(g.adjacent(1, 2));
    CHECK(*g.find_position(1) == Vec3(0, 0, 0));
    const std::vector<ObjectPoint> reversed(pts.rbegin(), pts.rend());
    const adjacency_graph r(reversed, 1.0, {.build = build});
    CHECK(r.size() == 2);
    CHECK(r.adjacent(1, 2));
    CHECK(*r.find_position(1) == Vec3(4.5, 0, 0));
  }
}

TEST_CASE("ids anywhere in the 64-bit range are ordered") {
  for (const adjacency_build build : every_build) {
    const std::string_view method = to_string(build);
    CAPTURE(method);
    constexpr point_id lowest = std::numeric_limits<point_id>::min();
    constexpr point_id highest = std::numeric_limits<point_id>::max();
    const adjacency_graph g({op(highest, 0, 0, 0), op(0, 0.5, 0, 0), op(lowest, 9, 0, 0), op(-1, 9.5, 0, 0),
                             op(highest - 1, 20, 0, 0), op(lowest + 1, 20, 0, 0.5)},
                            1.0, {.build = build});
    CHECK(ids(g.vertices()) == std::vector<point_id>{lowest, lowest + 1, -1, 0, highest - 1, highest});
    CHECK(ids(g.neighbours(highest)) == std::vector<point_id>{0});
    CHECK(ids(g.neighbours(lowest)) == std::vector<point_id>{-1});
    CHECK(ids(g.neighbours(lowest + 1)) == std::vector<point_id>{highest - 1});
    CHECK(clusters_of(g) == std::vector<std::vector<point_id>>{{lowest, -1}, {lowest + 1, highest - 1}, {0, highest}});
  }
}

TEST_CASE("an empty graph answers every query") {
  for (const adjacency_build build : every_build) {
    const std::string_view method = to_string(build);
    CAPTURE(method);
    const adjacency_graph none;
    const adjacency_graph built(std::vector<ObjectPoint>{}, 1.0, {.build = build});
    for (const adjacency_graph* g : {&none, &built}) {
      CHECK(g->empty());
      CHECK(g->size() == 0);
      CHECK(g->edge_count() == 0);
      CHECK(g->clusters().empty());
      CHECK(g->clusters().begin() == g->clusters().end());
      CHECK(g->neighbours(0).empty());
      CHECK_FALSE(g->adjacent(0, 0));
    }
    const adjacency_graph one({op(7, 1, 2, 3)}, 1.0, {.build = build});
    CHECK(one.size() == 1);
    CHECK(clusters_of(one) == std::vector<std::vector<point_id>>{{7}});
  }
}

namespace {

// A single-pass range that yields each point shifted 100 m along x, by value.
class shifted_points {
public:
  class iterator {
  public:
    using value_type = ObjectPoint;
    using difference_type = std::ptrdiff_t;
    using iterator_concept = std::input_iterator_tag;
    iterator() = default;
    explicit iterator(const ObjectPoint* at) : at_(at) {}
    ObjectPoint operator*() const {
      ObjectPoint p = *at_;
      p.position.x() += 100.0;
      return p;
    }
    iterator& operator++() {
      ++at_;
      return *this;
    }
    void operator++(int) { ++at_; }
    friend bool operator==(const iterator&, const iterator&) = default;

  private:
    const ObjectPoint* at_ = nullptr;
  };
  explicit shifted_points(const std::vector<ObjectPoint>& v) : v_(&v) {}
  [[nodiscard]] iterator begin() const { return iterator(v_->data()); }
  [[nodiscard]] iterator end() const { return iterator(v_->data() + v_->size()); }

private:
  const std::vector<ObjectPoint>* v_;
};
static_assert(std::ranges::input_range<shifted_points> && !std::ranges::forward_range<shifted_points>,
              "the test range is single-pass");

} // namespace

TEST_CASE("a graph builds from any input range of its point type") {
  const std::vector<ObjectPoint> v = small_scene();
  const std::list<ObjectPoint> l(v.begin(), v.end());
  const adjacency_graph from_vector(v, 1.0);
  const adjacency_graph from_list(l, 1.0);
  const adjacency_graph from_span(std::span<const ObjectPoint>(v), 1.0);
  const adjacency_graph from_input(shifted_points(v), 1.0);
  for (const adjacency_graph* g : {&from_list, &from_span, &from_input}) {
    CHECK(g->edges() == from_vector.edges());
    CHECK(clusters_of(*g) == clusters_of(from_vector));
  }
  CHECK(*from_input.find_position(1) == Vec3(100, 0, 0));
}

TEST_CASE("user point types build graphs through members or point_traits") {
  for (const adjacency_build build : every_build) {
    const std::string_view method = to_string(build);
    CAPTURE(method);
    const std::vector<plain_point> plain{{1, Vec3(0, 0, 0)}, {2, Vec3(0.5, 0, 0)}, {3, Vec3(9, 0, 0)}};
    const basic_adjacency_graph<plain_point> a(plain, 1.0, {.build = build});
    CHECK(a.adjacent(1, 2));
    CHECK_FALSE(a.adjacent(2, 3));

    const std::vector<accessor_point> acc{{4u, Vec3(0, 0, 0)}, {5u, Vec3(0, 0.9, 0)}};
    const basic_adjacency_graph<accessor_point> b(acc, 1.0, {.build = build});
    CHECK(b.adjacent(4, 5));

    std::vector<engine_actor> actors(3);
    actors[0] = {100, {0.0f, 0.0f, 0.0f}};
    actors[1] = {-7, {0.0f, 0.0f, 0.75f}};
    actors[2] = {8, {3.0f, 0.0f, 0.0f}};
    const basic_adjacency_graph<engine_actor> c(actors, 1.0, {.build = build});
    CHECK(ids(c.vertices()) == std::vector<point_id>{-7, 8, 100});
    CHECK(ids(c.neighbours(100)) == std::vector<point_id>{-7});

    std::vector<InteractionPoint> contacts(2);
    contacts[0].id = 31;
    contacts[0].position = Vec3(2.1, 1.0, 4.3);
    contacts[1].id = 32;
    contacts[1].position = Vec3(2.2, 1.0, 4.3);
    const basic_adjacency_graph<InteractionPoint> d(contacts, 0.2, {.build = build});
    CHECK(d.adjacent(31, 32));
  }
}

TEST_CASE("automatic gives the same graph as both methods on either side of its switch") {
  for (std::size_t n : {adjacency_all_pairs_limit - 1, adjacency_all_pairs_limit, adjacency_all_pairs_limit + 1,
                        2 * adjacency_all_pairs_limit}) {
    CAPTURE(n);
    std::mt19937 rng(static_cast<std::uint32_t>(n));
    std::vector<ObjectPoint> pts;
    for (std::size_t k = 0; k < n; ++k)
      pts.push_back(op(point_id(rng() % 1000), double(rng() % 400) / 100.0, double(rng() % 200) / 100.0,
                       double(rng() % 400) / 100.0));
    const adjacency_graph automatic(pts, 0.75);
    const adjacency_graph grid(pts, 0.75, {.build = adjacency_build::grid});
    const adjacency_graph all_pairs(pts, 0.75, {.build = adjacency_build::all_pairs});
    CHECK(automatic.edge_count() > 0);
    CHECK(automatic.edges() == grid.edges());
    CHECK(automatic.edges() == all_pairs.edges());
    CHECK(clusters_of(automatic) == clusters_of(grid));
    CHECK(clusters_of(automatic) == clusters_of(all_pairs));
  }
  CHECK(adjacency_options{}.build == adjacency_build::automatic);
}

TEST_CASE("lattice points exactly one threshold apart are linked and diagonals are not") {
  for (const adjacency_build build : every_build) {
    const std::string_view method = to_string(build);
    CAPTURE(method);
    const double t = 0.25;
    std::vector<ObjectPoint> cube, square;
    point_id next = 0;
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 5; ++j) {
        for (int k = 0; k < 5; ++k) cube.push_back(op(next++, -0.5 + i * t, j * t, 1.0 + k * t));
        square.push_back(op(1000 + i * 5 + j, i * t, 3.0, -j * t));
      }
    const adjacency_graph g(cube, t, {.build = build});
    const auto id_at = [](int i, int j, int k) { return point_id(i * 25 + j * 5 + k); };
    CHECK(g.degree(id_at(2, 2, 2)) == 6);
    CHECK(g.degree(id_at(0, 0, 0)) == 3);
    CHECK(g.degree(id_at(0, 2, 2)) == 5);
    CHECK(g.adjacent(id_at(2, 2, 2), id_at(2, 3, 2)));
    CHECK_FALSE(g.adjacent(id_at(2, 2, 2), id_at(3, 3, 2)));
    CHECK(g.edge_count() == 3 * 5 * 5 * 4); // 4 links per line, 25 lines per axis
    CHECK(g.cluster_count() == 1);

    const adjacency_graph flat(square, t, {.metric = distance_metric::ground_plane, .build = build});
    CHECK(flat.degree(1000 + 2 * 5 + 2) == 4);
    CHECK(flat.degree(1000) == 2);
    CHECK(flat.edge_count() == 2 * 5 * 4);
  }
}

// ---------------------------------------------------------------------------------------------
// Property test: the grid against an independent brute force on random point sets.

namespace {

struct reference_graph {
  std::vector<adjacency_edge> edges;
  std::vector<std::vector<point_id>> clusters;
};

// Every pair tested, first point of an id kept, components by repeated flooding.
reference_graph brute_force(const std::vector<ObjectPoint>& pts, double t, distance_metric m) {
  std::vector<const ObjectPoint*> kept;
  std::set<point_id> seen;
  for (const auto& p : pts)
    if (seen.insert(p.id).second) kept.push_back(&p);
  reference_graph r;
  const std::size_t n = kept.size();
  std::vector<std::vector<std::size_t>> adj(n);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      if (within_threshold(kept[i]->position, kept[j]->position, t, m)) {
        r.edges.push_back({std::min(kept[i]->id, kept[j]->id), std::max(kept[i]->id, kept[j]->id)});
        adj[i].push_back(j);
        adj[j].push_back(i);
      }
  std::sort(r.edges.begin(), r.edges.end(),
            [](const adjacency_edge& x, const adjacency_edge& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; });
  std::vector<bool> done(n, false);
  for (std::size_t s = 0; s < n; ++s) {
    if (done[s]) continue;
    std::vector<std::size_t> stack{s};
    std::vector<point_id> members;
    done[s] = true;
    while (!stack.empty()) {
      const std::size_t v = stack.back();
      stack.pop_back();
      members.push_back(kept[v]->id);
      for (std::size_t w : adj[v])
        if (!done[w]) {
          done[w] = true;
          stack.push_back(w);
        }
    }
    std::sort(members.begin(), members.end());
    r.clusters.push_back(members);
  }
  std::sort(r.clusters.begin(), r.clusters.end(),
            [](const auto& x, const auto& y) { return x.front() < y.front(); });
  return r;
}

struct scenario {
  const char* name;
  int n;
  Vec3 centre;
  double side;      // points uniform in a cube of this side (metres)
  double threshold; // metres
  bool lattice = false;     // snap coordinates to multiples of the threshold
  bool duplicates = false;  // draw ids from a range smaller than n
  bool non_finite = false;  // make a few coordinates NaN or infinite
  bool clumps = false;      // gather points in clumps of about two thresholds across
};

std::vector<ObjectPoint> random_points(const scenario& sc, std::uint32_t seed) {
  std::mt19937 rng(seed);
  const auto unit = [&] { return double(rng()) / 4294967296.0; };
  std::vector<Vec3> clump_centres;
  for (int k = 0; sc.clumps && k < sc.n / 8; ++k)
    clump_centres.push_back(sc.centre + Vec3(unit() - 0.5, unit() - 0.5, unit() - 0.5) * sc.side);
  std::vector<ObjectPoint> pts;
  for (int k = 0; k < sc.n; ++k) {
    Vec3 p(unit() - 0.5, unit() - 0.5, unit() - 0.5);
    p = sc.clumps ? Vec3(clump_centres[rng() % clump_centres.size()] + p * 2.0 * sc.threshold)
                  : Vec3(sc.centre + p * sc.side);
    if (sc.lattice)
      for (int a = 0; a < 3; ++a) p[a] = sc.centre[a] + std::round((p[a] - sc.centre[a]) / sc.threshold) * sc.threshold;
    if (sc.non_finite && rng() % 16 == 0) p[int(rng() % 3)] = (rng() % 2) ? not_a_number : -inf;
    const point_id id = sc.duplicates ? point_id(rng() % std::uint32_t(sc.n / 2)) : point_id(k) * 3 - 500;
    pts.push_back(op(id, p.x(), p.y(), p.z()));
  }
  std::shuffle(pts.begin(), pts.end(), rng);
  return pts;
}

// The random point sets of the property test.
std::vector<scenario> property_scenarios() {
  return {
      {"sparse", 400, Vec3(0, 0, 0), 18.0, 1.0},
      {"medium", 400, Vec3(3, 1, -2), 7.0, 1.0},
      {"dense", 300, Vec3(0, 0, 0), 3.0, 1.0},
      {"all in one cell", 120, Vec3(0.2, 0.2, 0.2), 0.4, 1.0},
      {"exactly at the threshold (lattice)", 300, Vec3(0, 0, 0), 2.0, 0.25, true},
      {"negative coordinates", 400, Vec3(-50, -20, -70), 7.0, 1.0},
      {"huge coordinates 1e6", 400, Vec3(1e6, 1e6, -1e6), 7.0, 1.0},
      {"huge coordinates 1e15", 300, Vec3(1e15, 0, 1e15), 7.0, 1.0},
      {"tiny threshold 1e-200", 300, Vec3(0, 0, 0), 7e-200, 1e-200},
      {"huge threshold 1e200", 300, Vec3(0, 0, 0), 7e200, 1e200},
      {"duplicate ids", 300, Vec3(0, 0, 0), 6.0, 1.0, false, true},
      {"non-finite coordinates", 300, Vec3(0, 0, 0), 6.0, 1.0, false, false, true},
      {"clumps over 5 km", 400, Vec3(0, 0, 0), 5000.0, 1.0, false, false, false, true},
      {"clumps over 1e12 m, 1 mm threshold", 400, Vec3(0, 0, 0), 1e12, 1e-3, false, false, false, true},
  };
}

} // namespace

TEST_CASE("the grid finds exactly the brute-force edges and clusters on random point sets") {
  const auto scenarios = property_scenarios();
  for (const auto& sc : scenarios) {
    for (auto metric : {distance_metric::euclidean, distance_metric::ground_plane}) {
      for (std::uint32_t seed : {1u, 2u, 3u}) {
        CAPTURE(sc.name);
        CAPTURE(to_string(metric));
        CAPTURE(seed);
        const auto pts = random_points(sc, seed);
        const reference_graph want = brute_force(pts, sc.threshold, metric);
        // The grid on every seed; the library's own all-pairs build on the first.
        for (const adjacency_build build : every_build) {
          if (build == adjacency_build::all_pairs && seed != 1) continue;
          const adjacency_graph g(pts, sc.threshold, {.metric = metric, .build = build});
          CHECK(g.edges() == want.edges);
          CHECK(g.edge_count() == want.edges.size());
          CHECK(clusters_of(g) == want.clusters);
          std::size_t degree_sum = 0;
          bool sorted = true, consistent = true;
          for (point_id id : g.vertices()) {
            const auto n = g.neighbours(id);
            degree_sum += g.degree(id);
            sorted = sorted && std::adjacent_find(n.begin(), n.end(), [](point_id x, point_id y) {
                                 return x >= y;
                               }) == n.end();
            for (point_id other : n) consistent = consistent && g.adjacent(other, id) && g.same_cluster(id, other);
            const auto c = g.cluster_of(id);
            consistent = consistent && std::binary_search(c.begin(), c.end(), id);
          }
          CHECK(sorted);
          CHECK(consistent);
          CHECK(degree_sum == 2 * want.edges.size());
        }
      }
    }
  }
}

TEST_CASE("the random scenarios exercise what their names say") {
  // Guards the property test against degenerate inputs: dense sets have many edges, one-cell sets
  // are complete graphs, duplicate and non-finite sets have them, lattice sets have pairs exactly
  // at the threshold.
  const auto sc = property_scenarios();
  const auto named = [&](std::string_view name) {
    return *std::find_if(sc.begin(), sc.end(), [&](const scenario& x) { return x.name == name; });
  };
  const adjacency_graph dense(random_points(named("dense"), 1), 1.0);
  CHECK(dense.edge_count() > dense.size() * 10);
  const scenario one = named("all in one cell");
  const adjacency_graph one_cell(random_points(one, 1), 1.0);
  CHECK(one_cell.edge_count() == std::size_t(one.n) * std::size_t(one.n - 1) / 2);
  const adjacency_graph sparse(random_points(named("sparse"), 1), 1.0);
  CHECK(sparse.edge_count() > 0);
  CHECK(sparse.cluster_count() > sparse.size() / 2);
  const adjacency_graph dup(random_points(named("duplicate ids"), 1), 1.0);
  CHECK(dup.size() < std::size_t(named("duplicate ids").n));
  for (const char* wide : {"clumps over 5 km", "clumps over 1e12 m, 1 mm threshold"}) {
    const scenario w = named(wide);
    const adjacency_graph g(random_points(w, 1), w.threshold);
    CHECK(g.edge_count() > g.size());
    CHECK(g.cluster_count() > std::size_t(w.n / 16));
  }
  const auto odd = random_points(named("non-finite coordinates"), 1);
  CHECK(std::count_if(odd.begin(), odd.end(), [](const ObjectPoint& o) { return !o.position.allFinite(); }) > 5);
  const auto lattice = random_points(named("exactly at the threshold (lattice)"), 1);
  std::size_t exact = 0;
  for (std::size_t i = 0; i < lattice.size(); ++i)
    for (std::size_t j = i + 1; j < lattice.size(); ++j)
      exact += (lattice[i].position - lattice[j].position).squaredNorm() == 0.25 * 0.25;
  CHECK(exact > 100);
}
