#include <bimanual/navigation/astar.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

using namespace bimanual;

namespace {

constexpr double sqrt2 = std::numbers::sqrt2;

// A grid drawn as text: row 0 is the first line, '#' blocked, anything else walkable.
NavigationGrid drawn(const std::vector<std::string>& rows, double cell = 1.0) {
  GridSpec s;
  s.cell = cell;
  s.size_x = static_cast<std::int32_t>(rows.front().size());
  s.size_z = static_cast<std::int32_t>(rows.size());
  NavigationGrid g(s);
  for (std::size_t z = 0; z < rows.size(); ++z)
    for (std::size_t x = 0; x < rows[z].size(); ++x)
      if (rows[z][x] == '#') g.set_blocked(GridCell{static_cast<std::int32_t>(x), static_cast<std::int32_t>(z)}, true);
  return g;
}

NavigationGrid random_grid(std::mt19937& rng, std::int32_t nx, std::int32_t nz, unsigned blocked_percent, double cell) {
  GridSpec s;
  s.cell = cell;
  s.size_x = nx;
  s.size_z = nz;
  NavigationGrid g(s);
  for (std::size_t i = 0; i < g.cell_count(); ++i)
    if (rng() % 100 < blocked_percent) g.set_blocked(g.cell_at(i), true);
  return g;
}

// Brute force: Bellman-Ford relaxation over the 8-connected, no-corner-cutting graph until nothing
// changes. Written without the library's step rule so it checks it.
std::vector<double> brute_force_distances(const NavigationGrid& g, GridCell from) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> d(g.cell_count(), inf);
  d[g.index(from)] = 0.0;
  auto free_cell = [&](std::int32_t x, std::int32_t z) {
    return x >= 0 && z >= 0 && x < g.size_x() && z < g.size_z() && !g.blocked(GridCell{x, z});
  };
  bool changed = true;
  while (changed) {
    changed = false;
    for (std::int32_t z = 0; z < g.size_z(); ++z)
      for (std::int32_t x = 0; x < g.size_x(); ++x) {
        if (!free_cell(x, z)) continue;
        const double here = d[g.index(GridCell{x, z})];
        if (here == inf) continue;
        for (std::int32_t dz = -1; dz <= 1; ++dz)
          for (std::int32_t dx = -1; dx <= 1; ++dx) {
            if (dx == 0 && dz == 0) continue;
            if (!free_cell(x + dx, z + dz)) continue;
            if (dx != 0 && dz != 0 && (!free_cell(x + dx, z) || !free_cell(x, z + dz))) continue;
            const double step = (dx != 0 && dz != 0) ? g.cell_size() * sqrt2 : g.cell_size();
            double& there = d[g.index(GridCell{x + dx, z + dz})];
            if (here + step < there - 1e-12) {
              there = here + step;
              changed = true;
            }
          }
      }
  }
  return d;
}

// Every step of the route joins 8-neighbours, stays on walkable cells, never cuts a corner, and the
// steps add up to the reported cost.
void check_route_shape(const NavigationGrid& g, const GridRoute& r, GridCell from, GridCell to) {
  REQUIRE(r.ok());
  REQUIRE_FALSE(r.cells.empty());
  CHECK(r.cells.front() == from);
  CHECK(r.cells.back() == to);
  double sum = 0.0;
  for (std::size_t i = 0; i < r.cells.size(); ++i) {
    CHECK(g.walkable(r.cells[i]));
    if (i == 0) continue;
    const std::int32_t dx = r.cells[i].x - r.cells[i - 1].x;
    const std::int32_t dz = r.cells[i].z - r.cells[i - 1].z;
    REQUIRE(std::abs(dx) <= 1);
    REQUIRE(std::abs(dz) <= 1);
    REQUIRE((dx != 0 || dz != 0));
    if (dx != 0 && dz != 0) {
      CHECK(g.walkable(GridCell{r.cells[i - 1].x + dx, r.cells[i - 1].z}));
      CHECK(g.walkable(GridCell{r.cells[i - 1].x, r.cells[i - 1].z + dz}));
      sum += g.cell_size() * sqrt2;
    } else {
      sum += g.cell_size();
    }
  }
  CHECK(r.cost == doctest::Approx(sum).epsilon(1e-12));
}

} // namespace

TEST_CASE("on an open grid the route costs the octile distance") {
  const NavigationGrid g = drawn({".......", ".......", ".......", "......."}, 0.5);
  const GridRoute r = astar_route(g, GridCell{0, 0}, GridCell{6, 2});
  check_route_shape(g, r, GridCell{0, 0}, GridCell{6, 2});
  CHECK(r.cost == doctest::Approx(0.5 * (4.0 + 2.0 * sqrt2)));
  CHECK(r.cells.size() == 7);
}

TEST_CASE("a route goes round a wall through its gap") {
  // The wall in column 3 has one gap, in row 4.
  const NavigationGrid g = drawn({
      "...#...",
      "...#...",
      "...#...",
      "...#...",
      ".......",
  });
  const GridRoute r = astar_route(g, GridCell{0, 0}, GridCell{6, 0});
  check_route_shape(g, r, GridCell{0, 0}, GridCell{6, 0});
  // (0,0) to (2,4) is 2 diagonals + 2 straight; the gap is entered and left straight, because the
  // diagonals into it would cut the wall's corner; then (4,4) to (6,0) mirrors the first leg.
  CHECK(r.cost == doctest::Approx(2.0 * (2.0 * sqrt2 + 2.0) + 2.0).epsilon(1e-12));
  bool through_gap = false;
  for (const GridCell& c : r.cells) through_gap = through_gap || c == GridCell{3, 4};
  CHECK(through_gap);
}

TEST_CASE("a diagonal step may not cut a blocked corner") {
  SUBCASE("one side of the corner blocked: the route takes two straight steps") {
    const NavigationGrid g = drawn({"..", "#."});
    const GridRoute r = astar_route(g, GridCell{0, 0}, GridCell{1, 1});
    check_route_shape(g, r, GridCell{0, 0}, GridCell{1, 1});
    CHECK(r.cost == doctest::Approx(2.0));
    CHECK(r.cells.size() == 3);
    CHECK_FALSE(grid_step_allowed(g, GridCell{0, 0}, 1, 1));
  }
  SUBCASE("both sides blocked: the diagonal neighbours are not connected") {
    const NavigationGrid g = drawn({".#", "#."});
    const GridRoute r = astar_route(g, GridCell{0, 0}, GridCell{1, 1});
    CHECK(r.status == PathStatus::unreachable);
    CHECK(r.cells.empty());
  }
  SUBCASE("nothing blocked: the diagonal is taken") {
    const NavigationGrid g = drawn({"..", ".."});
    const GridRoute r = astar_route(g, GridCell{0, 0}, GridCell{1, 1});
    CHECK(r.cost == doctest::Approx(sqrt2));
    CHECK(r.cells.size() == 2);
    CHECK(grid_step_allowed(g, GridCell{0, 0}, 1, 1));
  }
}

TEST_CASE("a goal walled in is unreachable") {
  const NavigationGrid g = drawn({
      ".....",
      ".###.",
      ".#.#.",
      ".###.",
      ".....",
  });
  const GridRoute r = astar_route(g, GridCell{0, 0}, GridCell{2, 2});
  CHECK(r.status == PathStatus::unreachable);
  CHECK_FALSE(r.ok());
  CHECK(r.cells.empty());
  CHECK(r.cost == 0.0);
}

TEST_CASE("a blocked start or goal is reported as such") {
  const NavigationGrid g = drawn({"#..", "...", "..#"});
  CHECK(astar_route(g, GridCell{0, 0}, GridCell{1, 1}).status == PathStatus::start_blocked);
  CHECK(astar_route(g, GridCell{1, 1}, GridCell{2, 2}).status == PathStatus::goal_blocked);
}

TEST_CASE("a start or goal outside the grid is reported as such") {
  const NavigationGrid g = drawn({"...", "..."});
  CHECK(astar_route(g, GridCell{-1, 0}, GridCell{1, 1}).status == PathStatus::start_outside);
  CHECK(astar_route(g, GridCell{0, 0}, GridCell{3, 1}).status == PathStatus::goal_outside);
  CHECK(astar_route(g, GridCell{0, 0}, GridCell{0, 2}).status == PathStatus::goal_outside);
}

TEST_CASE("start and goal in one cell give a route of that cell with cost zero") {
  const NavigationGrid g = drawn({"..", ".."});
  const GridRoute r = astar_route(g, GridCell{1, 0}, GridCell{1, 0});
  CHECK(r.ok());
  CHECK(r.cells == std::vector<GridCell>{GridCell{1, 0}});
  CHECK(r.cost == 0.0);
}

TEST_CASE("a* finds the brute-force shortest cost on random grids") {
  std::mt19937 rng(20240611u);
  int compared = 0, unreachable = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const std::int32_t nx = 6 + static_cast<std::int32_t>(rng() % 15);
    const std::int32_t nz = 6 + static_cast<std::int32_t>(rng() % 15);
    const unsigned density = 10u + static_cast<unsigned>(trial % 4) * 10u;  // 10% .. 40% blocked
    const double cell = (trial % 2 == 0) ? 0.25 : 1.0;
    NavigationGrid g = random_grid(rng, nx, nz, density, cell);
    const GridCell from{static_cast<std::int32_t>(rng() % static_cast<unsigned>(nx)),
                        static_cast<std::int32_t>(rng() % static_cast<unsigned>(nz))};
    g.set_blocked(from, false);
    const std::vector<double> d = brute_force_distances(g, from);
    for (int q = 0; q < 12; ++q) {
      const GridCell to{static_cast<std::int32_t>(rng() % static_cast<unsigned>(nx)),
                        static_cast<std::int32_t>(rng() % static_cast<unsigned>(nz))};
      const GridRoute r = astar_route(g, from, to);
      const double expected = d[g.index(to)];
      if (g.blocked(to)) {
        CHECK(r.status == PathStatus::goal_blocked);
      } else if (expected == std::numeric_limits<double>::infinity()) {
        CHECK(r.status == PathStatus::unreachable);
        ++unreachable;
      } else {
        check_route_shape(g, r, from, to);
        CHECK_MESSAGE(r.cost == doctest::Approx(expected).epsilon(1e-9),
                      "trial " << trial << " query " << q);
        ++compared;
      }
    }
  }
  // The seeds produce both kinds of answer, so both branches above are exercised.
  CHECK(compared > 200);
  CHECK(unreachable > 0);
}

TEST_CASE("the octile heuristic never exceeds the true cost") {
  std::mt19937 rng(7u);
  for (int trial = 0; trial < 10; ++trial) {
    NavigationGrid g = random_grid(rng, 15, 12, 30, 0.5);
    const GridCell from{0, 0};
    g.set_blocked(from, false);
    const std::vector<double> d = brute_force_distances(g, from);
    for (std::size_t i = 0; i < g.cell_count(); ++i)
      if (d[i] != std::numeric_limits<double>::infinity())
        CHECK(detail::octile_distance(from, g.cell_at(i), g.cell_size()) <= d[i] + 1e-12);
  }
}

TEST_CASE("equal queries give identical routes") {
  std::mt19937 rng(99u);
  const NavigationGrid g = random_grid(rng, 20, 20, 15, 0.25);
  NavigationGrid h = g;
  h.set_blocked(GridCell{0, 0}, false);
  h.set_blocked(GridCell{19, 19}, false);
  const GridRoute a = astar_route(h, GridCell{0, 0}, GridCell{19, 19});
  const GridRoute b = astar_route(h, GridCell{0, 0}, GridCell{19, 19});
  REQUIRE(a.status == b.status);
  CHECK(a.cells == b.cells);
  CHECK(a.cost == b.cost);
}

TEST_CASE("the walking path starts at the start, ends at the goal and passes cell centres between") {
  GridSpec s;
  s.cell = 0.5;
  s.origin_x = -1.0;
  s.origin_z = -1.0;
  s.size_x = 8;
  s.size_z = 8;
  s.blocked = {GridRect{0.0, -1.0, 0.4, 1.4}};  // a wall at x in [0, 0.4] from z = -1 to 1.4
  const NavigationGrid g(s);
  const Vec3 from(-0.8, 0.0, -0.9), to(1.9, 0.0, -0.7);
  const NavigationPath p = grid_path(g, from, to);
  REQUIRE(p.ok());
  CHECK(p.waypoints.front() == from);
  CHECK(p.waypoints.back() == to);
  double sum = 0.0;
  for (std::size_t i = 1; i < p.waypoints.size(); ++i) sum += ground_distance(p.waypoints[i - 1], p.waypoints[i]);
  CHECK(p.length == doctest::Approx(sum));
  for (std::size_t i = 1; i + 1 < p.waypoints.size(); ++i) {
    const auto c = g.cell_of(p.waypoints[i]);
    REQUIRE(c.has_value());
    CHECK(g.walkable(*c));
    CHECK(p.waypoints[i].isApprox(g.centre(*c)));
  }
  // The wall forces a detour over z = 1.4: well over the straight 2.7 m.
  CHECK(p.length > 2.0 * (1.4 - (-0.9)));
}

TEST_CASE("walking within one cell is the straight segment") {
  GridSpec s;
  s.cell = 1.0;
  s.size_x = 2;
  s.size_z = 2;
  const NavigationGrid g(s);
  const NavigationPath p = grid_path(g, Vec3(0.1, 0.0, 0.1), Vec3(0.9, 0.0, 0.7));
  REQUIRE(p.ok());
  CHECK(p.waypoints.size() == 2);
  CHECK(p.length == doctest::Approx(1.0));
}

TEST_CASE("the grid navigator reports positions outside the grid and in blocked cells") {
  GridSpec s;
  s.cell = 0.5;
  s.size_x = 4;
  s.size_z = 4;
  s.blocked = {GridRect{1.0, 1.0, 1.4, 1.4}};  // blocks cell (2, 2)
  const GridNavigator nav{NavigationGrid(s)};
  const Pose start{Vec3(0.2, 0.0, 0.2), 0.0};
  CHECK(nav.path(start, Vec3(5.0, 0.0, 0.2)).status == PathStatus::goal_outside);
  CHECK(nav.path(Pose{Vec3(-0.1, 0.0, 0.2), 0.0}, Vec3(1.0, 0.0, 0.2)).status == PathStatus::start_outside);
  CHECK(nav.path(start, Vec3(1.2, 0.0, 1.2)).status == PathStatus::goal_blocked);
  CHECK(nav.path(Pose{Vec3(1.2, 0.0, 1.2), 0.0}, Vec3(0.2, 0.0, 0.2)).status == PathStatus::start_blocked);
  const NavigationPath ok = nav.path(start, Vec3(1.8, 0.0, 1.8));
  CHECK(ok.ok());
  CHECK(static_cast<bool>(ok));
  CHECK(nav.path(start, Vec3(5.0, 0.0, 0.2)).waypoints.empty());
  CHECK(nav.path(start, Vec3(5.0, 0.0, 0.2)).length == 0.0);
}
