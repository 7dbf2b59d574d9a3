#pragma once
/// @file
/// The object-point adjacency graph O_adj: points whose positions lie within a distance threshold
/// are linked, and its connected components are the clusters. Built with a uniform grid sorted by
/// cell (expected O(n) for bounded density, no O(n^2) pass). Throws nothing; see docs/graph.md.

#include <bimanual/core/geometry.hpp>
#include <bimanual/core/ids.hpp>
#include <bimanual/core/points.hpp>
#include <bimanual/graph/concepts.hpp>

#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <iterator>
#include <optional>
#include <ranges>
#include <span>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace bimanual {

/// How the distance between two points is measured.
enum class distance_metric : unsigned char {
  euclidean,    ///< 3D Euclidean distance (the paper's rule); the default
  ground_plane, ///< distance on the ground plane (x, z), the way reach is measured elsewhere
};

/// The metric's name: "euclidean" or "ground_plane".
[[nodiscard]] constexpr std::string_view to_string(distance_metric m) noexcept {
  return m == distance_metric::ground_plane ? "ground_plane" : "euclidean";
}

/// How a graph finds its edges; every choice gives the same graph.
enum class adjacency_build : unsigned char {
  automatic, ///< all pairs up to `adjacency_all_pairs_limit` points, the grid above; the default
  grid,      ///< uniform grid sorted by cell: expected O(n) for bounded density
  all_pairs, ///< every pair tested, O(n^2): the reference, and the faster choice for a few dozen points
};

/// The build's name: "automatic", "grid" or "all_pairs".
[[nodiscard]] constexpr std::string_view to_string(adjacency_build b) noexcept {
  switch (b) {
    case adjacency_build::grid: return "grid";
    case adjacency_build::all_pairs: return "all_pairs";
    case adjacency_build::automatic: break;
  }
  return "automatic";
}

/// Up to this many points (distinct ids), `adjacency_build::automatic` tests all pairs: below about
/// a hundred points that is faster than setting up the grid.
inline constexpr std::size_t adjacency_all_pairs_limit = 64;

/// Options of an adjacency graph besides its threshold.
struct adjacency_options {
  distance_metric metric = distance_metric::euclidean; ///< how distance is measured
  adjacency_build build = adjacency_build::automatic;   ///< how edges are found
};

/// True when `threshold` can link points: a finite number above zero. Any other threshold
/// (zero, negative, NaN, infinite) gives a graph with its vertices and no edges.
[[nodiscard]] inline bool is_valid_threshold(double threshold) noexcept {
  return std::isfinite(threshold) && threshold > 0.0;
}

namespace detail {

/// The adjacency rule with its scaling precomputed. Differences are scaled by a power of two that
/// brings the threshold into [1, 2), so squaring neither overflows nor underflows, and a pair exactly
/// `threshold` apart along one axis compares equal to the threshold and is linked.
class threshold_test {
public:
  /// A test that links nothing.
  threshold_test() = default;

  /// The test for `threshold` under `metric`.
  threshold_test(double threshold, distance_metric metric) noexcept : metric_(metric) {
    if (!is_valid_threshold(threshold)) return;
    int e = 0;
    (void)std::frexp(threshold, &e); // threshold = m * 2^e, m in [0.5, 1)
    scale_ = std::ldexp(1.0, std::min(1 - e, 1023));
    scaled_threshold_ = threshold * scale_;
    limit_sq_ = scaled_threshold_ * scaled_threshold_;
    valid_ = true;
  }

  /// True when `a` and `b` are within the threshold. False for an invalid threshold and for any
  /// pair with a non-finite coordinate on a measured axis.
  [[nodiscard]] bool operator()(const Vec3& a, const Vec3& b) const noexcept {
    const double* p = a.data(); // raw reads keep unoptimized builds fast
    const double* q = b.data();
    const double dx = (p[0] - q[0]) * scale_;
    const double dz = (p[2] - q[2]) * scale_;
    double d2 = dx * dx + dz * dz;
    if (metric_ == distance_metric::euclidean) {
      const double dy = (p[1] - q[1]) * scale_;
      d2 += dy * dy;
    }
    return d2 <= limit_sq_; // false for NaN
  }

  /// True when the threshold can link points.
  [[nodiscard]] bool valid() const noexcept { return valid_; }
  /// The power of two positions are scaled by.
  [[nodiscard]] double scale() const noexcept { return scale_; }
  /// The threshold times `scale()`.
  [[nodiscard]] double scaled_threshold() const noexcept { return scaled_threshold_; }
  /// The metric.
  [[nodiscard]] distance_metric metric() const noexcept { return metric_; }

private:
  double scale_ = 1.0;
  double scaled_threshold_ = 0.0;
  double limit_sq_ = -1.0; // below every squared distance: links nothing
  distance_metric metric_ = distance_metric::euclidean;
  bool valid_ = false;
};

/// Integer coordinates of a grid cell.
struct cell_key {
  std::int64_t x = 0; ///< cell column along x
  std::int64_t y = 0; ///< cell row along y (0 on the ground plane)
  std::int64_t z = 0; ///< cell column along z
  friend bool operator==(const cell_key&, const cell_key&) = default;
};

/// Sorts `items` stably by `key(item)` (an unsigned 64-bit integer) with an LSD radix sort of
/// 11-bit digits, as many passes as the largest key needs. Items move with their keys, so every
/// pass reads sequentially; `scratch` is the second buffer (resized to fit, reusable across calls).
template <class T, class Key>
void radix_sort(std::vector<T>& items, std::vector<T>& scratch, const Key& key) {
  std::uint64_t largest = 0;
  for (const T& t : items) largest = std::max<std::uint64_t>(largest, key(t));
  if (largest == 0) return;
  constexpr unsigned digit_bits = 11;
  constexpr std::size_t buckets = std::size_t{1} << digit_bits;
  scratch.resize(items.size());
  std::vector<std::size_t> count(buckets);
  for (unsigned shift = 0; shift < 64 && (largest >> shift) != 0; shift += digit_bits) {
    std::fill(count.begin(), count.end(), 0);
    for (const T& t : items) ++count[(key(t) >> shift) & (buckets - 1)];
    std::size_t sum = 0;
    for (std::size_t& c : count) sum += std::exchange(c, sum);
    for (const T& t : items) scratch[count[(key(t) >> shift) & (buckets - 1)]++] = t;
    items.swap(scratch);
  }
}

/// Lexicographic order of cells, written out (faster than the defaulted three-way comparison).
[[nodiscard]] constexpr bool cell_less(const cell_key& a, const cell_key& b) noexcept {
  if (a.x != b.x) return a.x < b.x;
  if (a.y != b.y) return a.y < b.y;
  return a.z < b.z;
}

/// `v - low` as an unsigned offset (`v >= low`).
[[nodiscard]] constexpr std::uint64_t offset_from(std::int64_t v, std::int64_t low) noexcept {
  return static_cast<std::uint64_t>(v) - static_cast<std::uint64_t>(low);
}

/// An unordered pair of local numbers, `a < b`.
struct index_edge {
  std::size_t a; ///< smaller local number
  std::size_t b; ///< larger local number
};

/// The pairs found by an edge search, over local numbers: local number `u` is vertex `vertex[u]`.
/// Vertices without a local number have no edges.
struct found_edges {
  std::vector<std::size_t> vertex; ///< the vertex of each local number
  std::vector<index_edge> edges;   ///< the linked pairs, in local numbers
};

/// Every pair of `positions` within the test, by a uniform grid. Cells are a little larger than the
/// (scaled) threshold, so two linked points always sit in the same or neighbouring cells despite
/// rounding; cell coordinates are clamped to +-2^62, which keeps neighbours neighbours. Points are
/// radix-sorted by cell and numbered in that order; each cell then meets itself and the
/// neighbouring cells after it in lexicographic order, found by one forward-moving cursor per row
/// of neighbours. Expected O(n + pairs tested), with no hashing and no comparison sort.
inline found_edges grid_edges(std::span<const Vec3> positions, const threshold_test& test) {
  found_edges out;
  if (!test.valid() || positions.size() < 2) return out;
  const bool ground = test.metric() == distance_metric::ground_plane;
  const double s = test.scale();

  // Points with a non-finite coordinate on a measured axis are never linked: leave them out.
  double largest = 0.0;
  std::size_t members = 0;
  for (const Vec3& v : positions) {
    const double* p = v.data();
    if (!std::isfinite(p[0]) || !std::isfinite(p[2]) || (!ground && !std::isfinite(p[1]))) continue;
    ++members;
    for (int axis = 0; axis < 3; ++axis) {
      if (ground && axis == 1) continue;
      const double c = std::abs(p[axis] * s);
      if (std::isfinite(c)) largest = std::max(largest, c);
    }
  }
  if (members < 2) return out;

  const double cell = test.scaled_threshold() * (1.0 + 1e-12) + largest * 1e-12;
  constexpr double limit = 4611686018427387904.0; // 2^62
  const auto coordinate = [&](double v) noexcept {
    const double q = std::floor((v * s) / cell);
    return static_cast<std::int64_t>(std::clamp(q, -limit, limit));
  };
  struct grid_point {
    cell_key key;
    std::size_t vertex;
  };
  std::vector<grid_point> pts;
  pts.reserve(members);
  constexpr std::int64_t top = std::int64_t{1} << 62;
  cell_key low{top, top, top};
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const double* p = positions[i].data();
    if (!std::isfinite(p[0]) || !std::isfinite(p[2]) || (!ground && !std::isfinite(p[1]))) continue;
    const cell_key k{coordinate(p[0]), ground ? 0 : coordinate(p[1]), coordinate(p[2])};
    low = {std::min(low.x, k.x), std::min(low.y, k.y), std::min(low.z, k.z)};
    pts.push_back({k, i});
  }

  // Sort by cell: z first, then y, then x, each pass stable.
  {
    std::vector<grid_point> scratch;
    radix_sort(pts, scratch, [&](const grid_point& g) { return offset_from(g.key.z, low.z); });
    if (!ground) radix_sort(pts, scratch, [&](const grid_point& g) { return offset_from(g.key.y, low.y); });
    radix_sort(pts, scratch, [&](const grid_point& g) { return offset_from(g.key.x, low.x); });
  }

  // Occupied cells in order; local number = place in the sorted points, whose positions are laid
  // out contiguously for the distance tests.
  const std::size_t m = pts.size();
  std::vector<cell_key> cells;
  std::vector<std::size_t> start;
  std::vector<Vec3> position(m);
  out.vertex.resize(m);
  for (std::size_t k = 0; k < m; ++k) {
    if (cells.empty() || !(cells.back() == pts[k].key)) {
      cells.push_back(pts[k].key);
      start.push_back(k);
    }
    out.vertex[k] = pts[k].vertex;
    position[k] = positions[pts[k].vertex];
  }
  start.push_back(m);
  pts = {};

  // The neighbouring cells after a cell in lexicographic order, as rows of consecutive z.
  struct row {
    std::int64_t dx, dy, dz_low, dz_high;
  };
  constexpr row rows_3d[] = {{0, 0, 1, 1}, {0, 1, -1, 1}, {1, -1, -1, 1}, {1, 0, -1, 1}, {1, 1, -1, 1}};
  constexpr row rows_ground[] = {{0, 0, 1, 1}, {1, 0, -1, 1}};
  const std::span<const row> rows = ground ? std::span<const row>(rows_ground) : std::span<const row>(rows_3d);
  std::size_t cursor[5] = {0, 0, 0, 0, 0};

  auto& edges = out.edges;
  edges.reserve(m * 2);
  for (std::size_t c = 0; c < cells.size(); ++c) {
    const std::size_t begin = start[c], end = start[c + 1];
    for (std::size_t i = begin; i < end; ++i)
      for (std::size_t j = i + 1; j < end; ++j)
        if (test(position[i], position[j])) edges.push_back({i, j});
    const cell_key k = cells[c];
    for (std::size_t r = 0; r < rows.size(); ++r) {
      const cell_key first{k.x + rows[r].dx, k.y + rows[r].dy, k.z + rows[r].dz_low};
      const cell_key last{k.x + rows[r].dx, k.y + rows[r].dy, k.z + rows[r].dz_high};
      std::size_t& q = cursor[r]; // the targets grow with c, so the cursor only moves forward
      while (q < cells.size() && cell_less(cells[q], first)) ++q;
      for (std::size_t other = q; other < cells.size() && !cell_less(last, cells[other]); ++other)
        for (std::size_t i = begin; i < end; ++i)
          for (std::size_t j = start[other]; j < start[other + 1]; ++j)
            if (test(position[i], position[j])) edges.push_back({i, j}); // i < j: later cell
    }
  }
  return out;
}

/// Every pair of `positions` within the test, by testing all pairs (local number = vertex).
inline found_edges all_pairs_edges(std::span<const Vec3> positions, const threshold_test& test) {
  found_edges out;
  out.vertex.resize(positions.size());
  for (std::size_t i = 0; i < positions.size(); ++i) out.vertex[i] = i;
  if (!test.valid()) return out;
  for (std::size_t i = 0; i < positions.size(); ++i)
    for (std::size_t j = i + 1; j < positions.size(); ++j)
      if (test(positions[i], positions[j])) out.edges.push_back({i, j});
  return out;
}

/// Disjoint sets with path halving and union by size.
class disjoint_sets {
public:
  /// `n` singletons.
  explicit disjoint_sets(std::size_t n) : parent_(n), size_(n, 1) {
    for (std::size_t i = 0; i < n; ++i) parent_[i] = i;
  }
  /// The representative of `i`'s set.
  [[nodiscard]] std::size_t find(std::size_t i) noexcept {
    while (parent_[i] != i) {
      parent_[i] = parent_[parent_[i]];
      i = parent_[i];
    }
    return i;
  }
  /// Joins the sets of `a` and `b`.
  void unite(std::size_t a, std::size_t b) noexcept {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (size_[a] < size_[b]) std::swap(a, b);
    parent_[b] = a;
    size_[a] += size_[b];
  }

private:
  std::vector<std::size_t> parent_;
  std::vector<std::size_t> size_;
};

} // namespace detail

/// True when `a` and `b` lie within `threshold` of each other under `metric`: the rule the graph
/// links by. Inclusive: a pair exactly `threshold` apart is within. False for an invalid threshold
/// (see `is_valid_threshold`) and for a non-finite coordinate on a measured axis.
[[nodiscard]] inline bool within_threshold(const Vec3& a, const Vec3& b, double threshold,
                                           distance_metric metric = distance_metric::euclidean) noexcept {
  return detail::threshold_test(threshold, metric)(a, b);
}

/// One edge of an adjacency graph, `a < b`.
struct adjacency_edge {
  point_id a = 0; ///< the smaller id
  point_id b = 0; ///< the larger id
  friend bool operator==(const adjacency_edge&, const adjacency_edge&) = default;
};

/// The clusters of a graph: a sized forward range of sorted id spans, ordered by smallest id.
class cluster_range {
public:
  /// Walks the clusters in order.
  class iterator {
  public:
    using value_type = std::span<const point_id>; ///< one cluster
    using difference_type = std::ptrdiff_t;       ///< distance between iterators
    using iterator_concept = std::forward_iterator_tag; ///< a forward iterator

    /// A singular iterator.
    iterator() = default;
    /// The members of the current cluster.
    [[nodiscard]] value_type operator*() const noexcept {
      return {members_ + offsets_[k_], offsets_[k_ + 1] - offsets_[k_]};
    }
    /// Steps to the next cluster.
    iterator& operator++() noexcept {
      ++k_;
      return *this;
    }
    /// Steps to the next cluster, returning the old position.
    iterator operator++(int) noexcept {
      iterator old = *this;
      ++k_;
      return old;
    }
    /// Same position.
    friend bool operator==(const iterator&, const iterator&) = default;

  private:
    friend class cluster_range;
    iterator(const std::size_t* offsets, const point_id* members, std::size_t k) noexcept
        : offsets_(offsets), members_(members), k_(k) {}
    const std::size_t* offsets_ = nullptr;
    const point_id* members_ = nullptr;
    std::size_t k_ = 0;
  };

  /// No clusters.
  cluster_range() = default;
  /// The clusters `members[offsets[k] .. offsets[k + 1])`.
  cluster_range(std::span<const std::size_t> offsets, std::span<const point_id> members) noexcept
      : offsets_(offsets), members_(members) {}

  /// The first cluster.
  [[nodiscard]] iterator begin() const noexcept { return {offsets_.data(), members_.data(), 0}; }
  /// Past the last cluster.
  [[nodiscard]] iterator end() const noexcept { return {offsets_.data(), members_.data(), size()}; }
  /// How many clusters.
  [[nodiscard]] std::size_t size() const noexcept { return offsets_.empty() ? 0 : offsets_.size() - 1; }
  /// True when there is no cluster (the graph has no vertex).
  [[nodiscard]] bool empty() const noexcept { return size() == 0; }
  /// Cluster `k` (`k < size()`).
  [[nodiscard]] std::span<const point_id> operator[](std::size_t k) const noexcept {
    return members_.subspan(offsets_[k], offsets_[k + 1] - offsets_[k]);
  }

private:
  std::span<const std::size_t> offsets_;
  std::span<const point_id> members_;
};

/// O_adj over points of type `Point` (see `PositionedPoint`): one vertex per distinct id, an edge
/// between every two points within the threshold (inclusive), clusters = connected components.
/// Immutable once built; queries never allocate except `edges()`, and never throw.
template <class Point>
class basic_adjacency_graph {
  static_assert(detail::has_point_id<Point>,
                "bimanual::basic_adjacency_graph<Point>: Point has no id. Give it a member `id` (an integer, or a "
                "member function returning one), or specialize bimanual::point_traits<Point> with "
                "`static bimanual::point_id id(const Point&)`.");
  static_assert(detail::has_point_position<Point>,
                "bimanual::basic_adjacency_graph<Point>: Point has no position. Give it a member `position` of type "
                "bimanual::Vec3 (or a member function returning one), or specialize bimanual::point_traits<Point> "
                "with `static bimanual::Vec3 position(const Point&)`.");

public:
  using point_type = Point; ///< the point type the graph is built from

  /// A graph without vertices.
  basic_adjacency_graph() = default;

  /// The graph of `points` linked within `threshold` metres. When ids repeat, the first point
  /// with an id is its vertex and later ones are ignored. An invalid threshold links nothing.
  template <std::ranges::input_range R>
    requires std::same_as<std::remove_cvref_t<std::ranges::range_reference_t<R>>, Point>
  basic_adjacency_graph(R&& points, double threshold, adjacency_options options = {})
      : threshold_(threshold), options_(options) {
    std::vector<point_id> ids;
    std::vector<Vec3> positions;
    if constexpr (std::ranges::sized_range<R>) {
      ids.reserve(static_cast<std::size_t>(std::ranges::size(points)));
      positions.reserve(ids.capacity());
    }
    for (auto&& p : points) {
      const Point& q = p;
      ids.push_back(point_traits<Point>::id(q));
      positions.push_back(point_traits<Point>::position(q));
    }
    build(std::move(ids), std::move(positions));
  }

  /// The graph of a braced list of points.
  basic_adjacency_graph(std::initializer_list<Point> points, double threshold, adjacency_options options = {})
      : basic_adjacency_graph(std::span<const Point>(points.begin(), points.size()), threshold, options) {}

  /// The threshold the graph was built with, as given (metres).
  [[nodiscard]] double threshold() const noexcept { return threshold_; }
  /// True when the threshold can link points (finite, above zero).
  [[nodiscard]] bool has_valid_threshold() const noexcept { return is_valid_threshold(threshold_); }
  /// The options the graph was built with.
  [[nodiscard]] const adjacency_options& options() const noexcept { return options_; }
  /// How distance is measured.
  [[nodiscard]] distance_metric metric() const noexcept { return options_.metric; }

  /// How many vertices (distinct ids).
  [[nodiscard]] std::size_t size() const noexcept { return ids_.size(); }
  /// True when the graph has no vertex.
  [[nodiscard]] bool empty() const noexcept { return ids_.empty(); }
  /// Every vertex id, ascending.
  [[nodiscard]] std::span<const point_id> vertices() const noexcept { return ids_; }
  /// The place of `id` in `vertices()`, or nothing for an unknown id.
  [[nodiscard]] std::optional<std::size_t> index_of(point_id id) const noexcept {
    const auto it = std::lower_bound(ids_.begin(), ids_.end(), id);
    if (it == ids_.end() || *it != id) return std::nullopt;
    return static_cast<std::size_t>(it - ids_.begin());
  }
  /// True when `id` is a vertex.
  [[nodiscard]] bool contains(point_id id) const noexcept { return index_of(id).has_value(); }
  /// The position of vertex `id`, or null for an unknown id.
  [[nodiscard]] const Vec3* find_position(point_id id) const noexcept {
    const auto i = index_of(id);
    return i ? &positions_[*i] : nullptr;
  }

  /// The neighbours of `id`, ascending; empty for an unknown id.
  [[nodiscard]] std::span<const point_id> neighbours(point_id id) const noexcept {
    const auto i = index_of(id);
    if (!i) return {};
    return std::span<const point_id>(neighbours_).subspan(offsets_[*i], offsets_[*i + 1] - offsets_[*i]);
  }
  /// How many neighbours `id` has; 0 for an unknown id.
  [[nodiscard]] std::size_t degree(point_id id) const noexcept { return neighbours(id).size(); }
  /// True when `a` and `b` are linked; false when either is unknown, and for `a == b`.
  [[nodiscard]] bool adjacent(point_id a, point_id b) const noexcept {
    const auto n = neighbours(a);
    return std::binary_search(n.begin(), n.end(), b);
  }
  /// How many edges.
  [[nodiscard]] std::size_t edge_count() const noexcept { return neighbours_.size() / 2; }
  /// Every edge, ordered by (a, b). Allocates.
  [[nodiscard]] std::vector<adjacency_edge> edges() const {
    std::vector<adjacency_edge> out;
    out.reserve(edge_count());
    for (std::size_t i = 0; i < ids_.size(); ++i)
      for (std::size_t k = offsets_[i]; k < offsets_[i + 1]; ++k)
        if (neighbours_[k] > ids_[i]) out.push_back({ids_[i], neighbours_[k]});
    return out;
  }

  /// The clusters (connected components): each sorted, ordered by smallest id. Every vertex is in
  /// exactly one; an isolated vertex is a cluster of its own.
  [[nodiscard]] cluster_range clusters() const noexcept { return {cluster_offsets_, cluster_members_}; }
  /// How many clusters.
  [[nodiscard]] std::size_t cluster_count() const noexcept { return clusters().size(); }
  /// The place of `id`'s cluster in `clusters()`, or nothing for an unknown id.
  [[nodiscard]] std::optional<std::size_t> cluster_index(point_id id) const noexcept {
    const auto i = index_of(id);
    if (!i) return std::nullopt;
    return cluster_of_vertex_[*i];
  }
  /// The members of `id`'s cluster (including `id`), ascending; empty for an unknown id.
  [[nodiscard]] std::span<const point_id> cluster_of(point_id id) const noexcept {
    const auto k = cluster_index(id);
    return k ? clusters()[*k] : std::span<const point_id>{};
  }
  /// True when `a` and `b` are known and in one cluster (true for `a == b` when known).
  [[nodiscard]] bool same_cluster(point_id a, point_id b) const noexcept {
    const auto ka = cluster_index(a);
    const auto kb = cluster_index(b);
    return ka && kb && *ka == *kb;
  }

private:
  void build(std::vector<point_id> ids, std::vector<Vec3> positions) {
    // Vertices in id order; the first point of each id wins. Ids that already ascend are taken as
    // they are; otherwise a stable radix sort orders them, keeping the input order among equals.
    if (std::adjacent_find(ids.begin(), ids.end(), [](point_id x, point_id y) { return x >= y; }) == ids.end()) {
      ids_ = std::move(ids);
      positions_ = std::move(positions);
    } else {
      struct tagged {
        point_id id;
        std::size_t input;
      };
      std::vector<tagged> order(ids.size());
      for (std::size_t i = 0; i < ids.size(); ++i) order[i] = {ids[i], i};
      const point_id low = *std::min_element(ids.begin(), ids.end());
      std::vector<tagged> scratch;
      detail::radix_sort(order, scratch, [&](const tagged& t) { return detail::offset_from(t.id, low); });
      ids_.reserve(order.size());
      positions_.reserve(order.size());
      for (const tagged& t : order) {
        if (!ids_.empty() && ids_.back() == t.id) continue;
        ids_.push_back(t.id);
        positions_.push_back(positions[t.input]);
      }
    }
    const std::size_t n = ids_.size();

    const detail::threshold_test test(threshold_, options_.metric);
    const bool all_pairs = options_.build == adjacency_build::all_pairs ||
                           (options_.build == adjacency_build::automatic && n <= adjacency_all_pairs_limit);
    const detail::found_edges found =
        all_pairs ? detail::all_pairs_edges(positions_, test) : detail::grid_edges(positions_, test);
    const std::size_t m = found.vertex.size();

    // Neighbour rows over local numbers first (the grid numbers points by cell, so these passes
    // stay close in memory), each sorted by id, then moved to their vertices in one pass.
    std::vector<point_id> local_id(m);
    for (std::size_t u = 0; u < m; ++u) local_id[u] = ids_[found.vertex[u]];
    std::vector<std::size_t> local_offsets(m + 1, 0);
    for (const auto& e : found.edges) {
      ++local_offsets[e.a + 1];
      ++local_offsets[e.b + 1];
    }
    for (std::size_t u = 0; u < m; ++u) local_offsets[u + 1] += local_offsets[u];
    std::vector<point_id> local_rows(found.edges.size() * 2);
    {
      std::vector<std::size_t> fill(local_offsets.begin(), local_offsets.end() - 1);
      for (const auto& e : found.edges) {
        local_rows[fill[e.a]++] = local_id[e.b];
        local_rows[fill[e.b]++] = local_id[e.a];
      }
    }
    offsets_.assign(n + 1, 0);
    for (std::size_t u = 0; u < m; ++u) {
      const auto first = local_rows.begin() + static_cast<std::ptrdiff_t>(local_offsets[u]);
      const auto last = local_rows.begin() + static_cast<std::ptrdiff_t>(local_offsets[u + 1]);
      std::sort(first, last);
      offsets_[found.vertex[u] + 1] = local_offsets[u + 1] - local_offsets[u];
    }
    for (std::size_t i = 0; i < n; ++i) offsets_[i + 1] += offsets_[i];
    neighbours_.resize(local_rows.size());
    for (std::size_t u = 0; u < m; ++u)
      std::copy(local_rows.begin() + static_cast<std::ptrdiff_t>(local_offsets[u]),
                local_rows.begin() + static_cast<std::ptrdiff_t>(local_offsets[u + 1]),
                neighbours_.begin() + static_cast<std::ptrdiff_t>(offsets_[found.vertex[u]]));

    // Clusters: components over local numbers, numbered by their smallest id, members in id order.
    detail::disjoint_sets sets(m);
    for (const auto& e : found.edges) sets.unite(e.a, e.b);
    constexpr std::size_t none = static_cast<std::size_t>(-1);
    std::vector<std::size_t> local_of(n, none);
    for (std::size_t u = 0; u < m; ++u) local_of[found.vertex[u]] = u;
    std::vector<std::size_t> number_of_root(m, none);
    cluster_of_vertex_.resize(n);
    std::size_t count = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (local_of[i] == none) { // never linked: a cluster of its own
        cluster_of_vertex_[i] = count++;
        continue;
      }
      std::size_t& k = number_of_root[sets.find(local_of[i])];
      if (k == none) k = count++;
      cluster_of_vertex_[i] = k;
    }
    cluster_offsets_.assign(count + 1, 0);
    for (std::size_t k : cluster_of_vertex_) ++cluster_offsets_[k + 1];
    for (std::size_t k = 0; k < count; ++k) cluster_offsets_[k + 1] += cluster_offsets_[k];
    cluster_members_.resize(n);
    std::vector<std::size_t> fill(cluster_offsets_.begin(), cluster_offsets_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) cluster_members_[fill[cluster_of_vertex_[i]]++] = ids_[i];
  }

  double threshold_ = 0.0;
  adjacency_options options_{};
  std::vector<point_id> ids_;                  // ascending
  std::vector<Vec3> positions_;                // by vertex
  std::vector<std::size_t> offsets_{0};        // neighbours_[offsets_[i] .. offsets_[i + 1])
  std::vector<point_id> neighbours_;           // ids, ascending per vertex
  std::vector<std::size_t> cluster_of_vertex_; // by vertex
  std::vector<std::size_t> cluster_offsets_;   // cluster_members_[cluster_offsets_[k] .. [k + 1])
  std::vector<point_id> cluster_members_;      // ids, ascending per cluster
};

/// The adjacency graph over object points.
using adjacency_graph = basic_adjacency_graph<ObjectPoint>;

} // namespace bimanual
