#pragma once
/// @file
/// The default `Navigator`: A* over a `NavigationGrid`, 8-connected, no corner cutting, with the
/// admissible octile heuristic and deterministic tie-breaking.

#include <bimanual/core/geometry.hpp>
#include <bimanual/navigation/concepts.hpp>
#include <bimanual/navigation/grid.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <queue>
#include <utility>
#include <vector>

namespace bimanual {

/// A route through grid cells: the status, the cells from start to goal, and its cost in metres
/// (a cell per straight step, sqrt(2) cells per diagonal step).
struct GridRoute {
  PathStatus status = PathStatus::unreachable; ///< ok, or why there is no route
  std::vector<GridCell> cells;                 ///< start first, goal last; empty unless ok
  double cost = 0.0;                           ///< metres; 0 unless ok

  /// True when a route was found.
  [[nodiscard]] bool ok() const noexcept { return status == PathStatus::ok; }
};

namespace detail {

/// One of the eight moves: a column step, a row step, and whether it is diagonal.
struct grid_move {
  std::int32_t dx; ///< column step
  std::int32_t dz; ///< row step
};

/// The eight moves in the fixed order the search expands them (straight moves first).
inline constexpr std::array<grid_move, 8> grid_moves{
    grid_move{1, 0}, grid_move{-1, 0}, grid_move{0, 1},  grid_move{0, -1},
    grid_move{1, 1}, grid_move{1, -1}, grid_move{-1, 1}, grid_move{-1, -1}};

/// The octile distance in metres between two cells: the exact cost on an empty 8-connected grid.
[[nodiscard]] inline double octile_distance(GridCell a, GridCell b, double cell) noexcept {
  const double dx = std::abs(static_cast<double>(a.x) - static_cast<double>(b.x));
  const double dz = std::abs(static_cast<double>(a.z) - static_cast<double>(b.z));
  return cell * (std::max(dx, dz) + (std::numbers::sqrt2 - 1.0) * std::min(dx, dz));
}

} // namespace detail

/// True when the step from `from` by (dx, dz) (each -1, 0 or 1, not both 0) is allowed: the target
/// is walkable and, for a diagonal step, both cells it passes between are walkable (no corner cutting).
[[nodiscard]] inline bool grid_step_allowed(const NavigationGrid& grid, GridCell from, std::int32_t dx,
                                            std::int32_t dz) noexcept {
  const GridCell to{from.x + dx, from.z + dz};
  if (!grid.walkable(to)) return false;
  if (dx != 0 && dz != 0)
    return grid.walkable(GridCell{from.x + dx, from.z}) && grid.walkable(GridCell{from.x, from.z + dz});
  return true;
}

/// The cheapest route between two cells (A*). Among equally cheap routes the result is fixed by
/// the expansion order: lowest f = g + h first, then lowest h, then lowest cell index.
[[nodiscard]] inline GridRoute astar_route(const NavigationGrid& grid, GridCell start, GridCell goal) {
  GridRoute route;
  if (!grid.contains(start)) return GridRoute{PathStatus::start_outside, {}, 0.0};
  if (!grid.contains(goal)) return GridRoute{PathStatus::goal_outside, {}, 0.0};
  if (grid.blocked(start)) return GridRoute{PathStatus::start_blocked, {}, 0.0};
  if (grid.blocked(goal)) return GridRoute{PathStatus::goal_blocked, {}, 0.0};
  if (start == goal) return GridRoute{PathStatus::ok, {start}, 0.0};

  const double cell = grid.cell_size();
  const double diagonal = cell * std::numbers::sqrt2;
  const std::size_t n = grid.cell_count();
  constexpr double inf = std::numeric_limits<double>::infinity();
  constexpr auto none = std::numeric_limits<std::uint32_t>::max();
  std::vector<double> g(n, inf);
  std::vector<std::uint32_t> parent(n, none);
  std::vector<std::uint8_t> closed(n, 0);

  struct entry {
    double f;
    double h;
    std::uint32_t index;
  };
  // "a after b": the heap's top is the lowest f, then lowest h, then lowest index.
  auto after = [](const entry& a, const entry& b) {
    if (a.f != b.f) return a.f > b.f;
    if (a.h != b.h) return a.h > b.h;
    return a.index > b.index;
  };
  std::priority_queue<entry, std::vector<entry>, decltype(after)> open(after);

  const auto start_index = static_cast<std::uint32_t>(grid.index(start));
  const auto goal_index = static_cast<std::uint32_t>(grid.index(goal));
  g[start_index] = 0.0;
  const double h0 = detail::octile_distance(start, goal, cell);
  open.push(entry{h0, h0, start_index});

  while (!open.empty()) {
    const entry top = open.top();
    open.pop();
    if (closed[top.index] != 0) continue;
    closed[top.index] = 1;
    if (top.index == goal_index) break;
    const GridCell here = grid.cell_at(top.index);
    for (const detail::grid_move& m : detail::grid_moves) {
      if (!grid_step_allowed(grid, here, m.dx, m.dz)) continue;
      const GridCell next{here.x + m.dx, here.z + m.dz};
      const auto next_index = static_cast<std::uint32_t>(grid.index(next));
      if (closed[next_index] != 0) continue;
      const double candidate = g[top.index] + ((m.dx != 0 && m.dz != 0) ? diagonal : cell);
      if (candidate < g[next_index]) {
        g[next_index] = candidate;
        parent[next_index] = top.index;
        const double h = detail::octile_distance(next, goal, cell);
        open.push(entry{candidate + h, h, next_index});
      }
    }
  }

  if (closed[goal_index] == 0) return GridRoute{PathStatus::unreachable, {}, 0.0};
  route.status = PathStatus::ok;
  route.cost = g[goal_index];
  for (std::uint32_t i = goal_index; i != none; i = parent[i]) route.cells.push_back(grid.cell_at(i));
  std::reverse(route.cells.begin(), route.cells.end());
  return route;
}

/// The walking path between two ground positions on `grid`: the waypoints are `from`, the centres
/// of the route's inner cells (at `from`'s height), and `to`; the length is measured along them on
/// the ground plane. Consecutive waypoints lie in adjacent walkable cells, so no leg crosses a
/// blocked cell. Start and goal in one cell give the straight segment.
[[nodiscard]] inline NavigationPath grid_path(const NavigationGrid& grid, const Vec3& from, const Vec3& to) {
  const std::optional<GridCell> start = grid.cell_of(from);
  if (!start) return failed_path(PathStatus::start_outside);
  const std::optional<GridCell> goal = grid.cell_of(to);
  if (!goal) return failed_path(PathStatus::goal_outside);
  const GridRoute route = astar_route(grid, *start, *goal);
  if (!route.ok()) return failed_path(route.status);
  NavigationPath path;
  path.status = PathStatus::ok;
  path.waypoints.reserve(route.cells.size() + 1);
  path.waypoints.push_back(from);
  for (std::size_t i = 1; i + 1 < route.cells.size(); ++i) {
    Vec3 c = grid.centre(route.cells[i]);
    c.y() = from.y();
    path.waypoints.push_back(c);
  }
  path.waypoints.push_back(to);
  for (std::size_t i = 1; i < path.waypoints.size(); ++i)
    path.length += ground_distance(path.waypoints[i - 1], path.waypoints[i]);
  return path;
}

/// The shipped `Navigator`: grid A* (8-connected, no corner cutting) on a scene's navigation grid.
class GridNavigator {
 public:
  /// A navigator over `grid`.
  explicit GridNavigator(NavigationGrid grid) : grid_(std::move(grid)) {}

  /// The path from the pose's position to the ground position `to`; see `grid_path`.
  [[nodiscard]] NavigationPath path(const Pose& from, const Vec3& to) const { return grid_path(grid_, from.position, to); }

  /// The grid searched.
  [[nodiscard]] const NavigationGrid& grid() const noexcept { return grid_; }

 private:
  NavigationGrid grid_;
};

static_assert(Navigator<GridNavigator>, "GridNavigator must model Navigator");

} // namespace bimanual
