#include <bimanual/navigation/grid.hpp>

#include <doctest/doctest.h>

#include <limits>
#include <vector>

using namespace bimanual;

namespace {

GridSpec spec(double cell, double ox, double oz, std::int32_t nx, std::int32_t nz, std::vector<GridRect> blocked = {}) {
  GridSpec s;
  s.cell = cell;
  s.origin_x = ox;
  s.origin_z = oz;
  s.size_x = nx;
  s.size_z = nz;
  s.blocked = std::move(blocked);
  return s;
}

} // namespace

TEST_CASE("cells are half-open squares counted from the origin corner") {
  const NavigationGrid g(spec(0.5, -1.0, 2.0, 4, 3));
  CHECK(g.cell_count() == 12);
  CHECK(g.cell_of(Vec3(-1.0, 0.0, 2.0)) == GridCell{0, 0});
  CHECK(g.cell_of(Vec3(-0.51, 7.0, 2.49)) == GridCell{0, 0});
  CHECK(g.cell_of(Vec3(-0.5, 0.0, 2.5)) == GridCell{1, 1});
  CHECK(g.cell_of(Vec3(0.99, 0.0, 3.49)) == GridCell{3, 2});
  // The far edges belong to no cell.
  CHECK_FALSE(g.cell_of(Vec3(1.0, 0.0, 2.2)).has_value());
  CHECK_FALSE(g.cell_of(Vec3(0.0, 0.0, 3.5)).has_value());
  CHECK_FALSE(g.cell_of(Vec3(-1.01, 0.0, 2.2)).has_value());
  CHECK_FALSE(g.cell_of(Vec3(0.0, 0.0, 1.99)).has_value());
}

TEST_CASE("a cell's centre is half a cell from its corner and maps back to the cell") {
  const NavigationGrid g(spec(0.25, 1.0, -2.0, 10, 8));
  const Vec3 c = g.centre(GridCell{3, 5});
  CHECK(c.x() == doctest::Approx(1.875));
  CHECK(c.z() == doctest::Approx(-0.625));
  CHECK(c.y() == 0.0);
  for (std::size_t i = 0; i < g.cell_count(); ++i) {
    const GridCell cell = g.cell_at(i);
    CHECK(g.index(cell) == i);
    CHECK(g.cell_of(g.centre(cell)) == cell);
  }
}

TEST_CASE("a rectangle blocks exactly the cells whose centres lie inside it, edges included") {
  // Centres along x: 0.5, 1.5, 2.5, 3.5, 4.5; the rectangle's x edge 1.5 passes through a centre.
  const NavigationGrid g(spec(1.0, 0.0, 0.0, 5, 5, {GridRect{1.5, 0.6, 3.2, 2.5}}));
  for (std::int32_t z = 0; z < 5; ++z)
    for (std::int32_t x = 0; x < 5; ++x) {
      const bool inside = (x == 1 || x == 2) && (z == 1 || z == 2);
      CHECK_MESSAGE(g.blocked(GridCell{x, z}) == inside, "cell (" << x << ", " << z << ")");
    }
  CHECK(g.blocked_count() == 4);
}

TEST_CASE("a rectangle's corners may come in either order") {
  const NavigationGrid a(spec(1.0, 0.0, 0.0, 4, 4, {GridRect{0.2, 0.2, 2.8, 1.8}}));
  const NavigationGrid b(spec(1.0, 0.0, 0.0, 4, 4, {GridRect{2.8, 1.8, 0.2, 0.2}}));
  CHECK(a.blocked_count() == 6);
  for (std::size_t i = 0; i < a.cell_count(); ++i) CHECK(a.blocked(a.cell_at(i)) == b.blocked(b.cell_at(i)));
}

TEST_CASE("a rectangle between cell centres or outside the grid blocks nothing") {
  const NavigationGrid g(spec(1.0, 0.0, 0.0, 4, 4,
                              {GridRect{0.6, 0.0, 1.4, 4.0}, GridRect{10.0, 10.0, 12.0, 12.0},
                               GridRect{-5.0, -5.0, -1.0, 3.0}}));
  CHECK(g.blocked_count() == 0);
}

TEST_CASE("a rectangle larger than the grid blocks every cell") {
  const NavigationGrid g(spec(0.5, 0.0, 0.0, 6, 3, {GridRect{-100.0, -100.0, 100.0, 100.0}}));
  CHECK(g.blocked_count() == g.cell_count());
}

TEST_CASE("cells outside the grid count as blocked") {
  const NavigationGrid g(spec(1.0, 0.0, 0.0, 3, 3));
  CHECK(g.walkable(GridCell{0, 0}));
  CHECK(g.blocked(GridCell{-1, 0}));
  CHECK(g.blocked(GridCell{0, 3}));
  CHECK(g.blocked(GridCell{3, 0}));
  CHECK_FALSE(g.contains(GridCell{0, -1}));
}

TEST_CASE("cells can be blocked and freed one by one") {
  NavigationGrid g(spec(1.0, 0.0, 0.0, 3, 3));
  g.set_blocked(GridCell{1, 2}, true);
  CHECK(g.blocked(GridCell{1, 2}));
  CHECK(g.blocked_count() == 1);
  g.set_blocked(GridCell{1, 2}, false);
  CHECK(g.walkable(GridCell{1, 2}));
  g.set_blocked(GridCell{7, 7}, true);  // outside: ignored
  CHECK(g.blocked_count() == 0);
  g.block(GridRect{0.0, 0.0, 1.0, 1.0});
  CHECK(g.blocked(GridCell{0, 0}));
  CHECK(g.spec().blocked.empty());
}

TEST_CASE("an invalid spec gives an empty grid where every position is outside") {
  CHECK_FALSE(NavigationGrid::spec_is_valid(spec(0.0, 0.0, 0.0, 3, 3)));
  CHECK_FALSE(NavigationGrid::spec_is_valid(spec(-1.0, 0.0, 0.0, 3, 3)));
  CHECK_FALSE(NavigationGrid::spec_is_valid(spec(1.0, 0.0, 0.0, 0, 3)));
  CHECK_FALSE(NavigationGrid::spec_is_valid(spec(1.0, 0.0, 0.0, 3, -2)));
  CHECK_FALSE(NavigationGrid::spec_is_valid(spec(1.0, 0.0, 0.0, 4096, 4096)));
  CHECK_FALSE(NavigationGrid::spec_is_valid(spec(1.0, std::numeric_limits<double>::infinity(), 0.0, 3, 3)));
  CHECK_FALSE(NavigationGrid::spec_is_valid(
      spec(1.0, 0.0, 0.0, 3, 3, {GridRect{0.0, 0.0, std::numeric_limits<double>::quiet_NaN(), 1.0}})));
  CHECK(NavigationGrid::spec_is_valid(spec(1.0, 0.0, 0.0, 2048, 2048)));

  const NavigationGrid g(spec(0.0, 0.0, 0.0, 3, 3));
  CHECK(g.empty());
  CHECK(g.cell_count() == 0);
  CHECK_FALSE(g.cell_of(Vec3(0.5, 0.0, 0.5)).has_value());
  CHECK(g.blocked(GridCell{0, 0}));
  CHECK(NavigationGrid().empty());
}

TEST_CASE("the grid keeps the spec it was made from") {
  const GridSpec s = spec(0.25, -1.0, -1.0, 40, 32, {GridRect{0.0, 0.0, 1.0, 1.0}});
  const NavigationGrid g(s);
  CHECK(g.spec() == s);
  CHECK(g.cell_size() == 0.25);
  CHECK(g.size_x() == 40);
  CHECK(g.size_z() == 32);
}
