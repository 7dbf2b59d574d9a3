#pragma once
/// @file
/// The navigation grid: square cells on the ground plane (x, z), some blocked by axis-aligned
/// rectangles given in metres. A cell is blocked when its centre lies inside a rectangle.

#include <bimanual/core/geometry.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

namespace bimanual {

/// An axis-aligned rectangle on the ground plane in metres: x from x0 to x1, z from z0 to z1 (closed).
struct GridRect {
  double x0 = 0.0; ///< one x edge
  double z0 = 0.0; ///< one z edge
  double x1 = 0.0; ///< the other x edge
  double z1 = 0.0; ///< the other z edge

  /// True when the ground position (x, z) lies inside or on the edge, whatever the corners' order.
  [[nodiscard]] bool contains(double x, double z) const noexcept {
    return x >= std::min(x0, x1) && x <= std::max(x0, x1) && z >= std::min(z0, z1) && z <= std::max(z0, z1);
  }
  friend bool operator==(const GridRect&, const GridRect&) = default;
};

/// What a navigation grid is made from, as a scene file's `navigation` section writes it.
struct GridSpec {
  double cell = 0.25;             ///< side of a square cell, metres
  double origin_x = 0.0;          ///< x of cell (0, 0)'s outer corner
  double origin_z = 0.0;          ///< z of cell (0, 0)'s outer corner
  std::int32_t size_x = 0;        ///< number of cells along x
  std::int32_t size_z = 0;        ///< number of cells along z
  std::vector<GridRect> blocked;  ///< rectangles whose covered cell centres are blocked
  friend bool operator==(const GridSpec&, const GridSpec&) = default;
};

/// A cell of the grid: column `x` (along x) and row `z` (along z), counted from 0.
struct GridCell {
  std::int32_t x = 0; ///< column
  std::int32_t z = 0; ///< row
  friend bool operator==(const GridCell&, const GridCell&) = default;
};

/// A grid of walkable and blocked cells. Cells are half-open squares: cell (i, j) covers
/// [origin_x + i*cell, origin_x + (i+1)*cell) x [origin_z + j*cell, origin_z + (j+1)*cell).
class NavigationGrid {
 public:
  /// The largest number of cells a grid may have (2^22, about 2000 x 2000).
  static constexpr std::int64_t max_cells = std::int64_t{1} << 22;

  /// True when `spec` describes a usable grid: a finite positive cell, finite origin, sizes of at
  /// least 1 whose product is at most `max_cells`, and finite rectangle coordinates.
  [[nodiscard]] static bool spec_is_valid(const GridSpec& spec) noexcept {
    if (!(std::isfinite(spec.cell) && spec.cell > 0.0)) return false;
    if (!std::isfinite(spec.origin_x) || !std::isfinite(spec.origin_z)) return false;
    if (spec.size_x < 1 || spec.size_z < 1) return false;
    if (std::int64_t{spec.size_x} * std::int64_t{spec.size_z} > max_cells) return false;
    for (const GridRect& r : spec.blocked)
      if (!std::isfinite(r.x0) || !std::isfinite(r.z0) || !std::isfinite(r.x1) || !std::isfinite(r.z1)) return false;
    return true;
  }

  /// An empty grid: no cells, every position outside.
  NavigationGrid() = default;

  /// The grid `spec` describes, with its rectangles blocked. An invalid spec (see `spec_is_valid`)
  /// gives an empty grid; the file loader rejects such specs with a clear error first.
  explicit NavigationGrid(GridSpec spec) : spec_(std::move(spec)) {
    if (!spec_is_valid(spec_)) {
      spec_.size_x = 0;
      spec_.size_z = 0;
      spec_.blocked.clear();
      return;
    }
    blocked_.assign(static_cast<std::size_t>(spec_.size_x) * static_cast<std::size_t>(spec_.size_z), 0);
    for (const GridRect& r : spec_.blocked) mark(r);
  }

  /// What the grid was made from (the rectangles it was built with; `block` adds none here).
  [[nodiscard]] const GridSpec& spec() const noexcept { return spec_; }
  /// Side of a cell, metres.
  [[nodiscard]] double cell_size() const noexcept { return spec_.cell; }
  /// Number of cells along x.
  [[nodiscard]] std::int32_t size_x() const noexcept { return spec_.size_x; }
  /// Number of cells along z.
  [[nodiscard]] std::int32_t size_z() const noexcept { return spec_.size_z; }
  /// Number of cells.
  [[nodiscard]] std::size_t cell_count() const noexcept { return blocked_.size(); }
  /// True when the grid has no cells.
  [[nodiscard]] bool empty() const noexcept { return blocked_.empty(); }

  /// True when `c` is a cell of this grid.
  [[nodiscard]] bool contains(GridCell c) const noexcept {
    return c.x >= 0 && c.z >= 0 && c.x < spec_.size_x && c.z < spec_.size_z;
  }
  /// True when `c` is blocked; cells outside the grid count as blocked.
  [[nodiscard]] bool blocked(GridCell c) const noexcept { return !contains(c) || blocked_[index(c)] != 0; }
  /// True when `c` is a walkable cell of this grid.
  [[nodiscard]] bool walkable(GridCell c) const noexcept { return !blocked(c); }
  /// Number of blocked cells.
  [[nodiscard]] std::size_t blocked_count() const noexcept {
    return static_cast<std::size_t>(std::count(blocked_.begin(), blocked_.end(), std::uint8_t{1}));
  }

  /// The cell holding the ground position of `p` (its x and z), or nothing when outside the grid.
  [[nodiscard]] std::optional<GridCell> cell_of(const Vec3& p) const noexcept {
    if (empty() || !std::isfinite(p.x()) || !std::isfinite(p.z())) return std::nullopt;
    const double fx = std::floor((p.x() - spec_.origin_x) / spec_.cell);
    const double fz = std::floor((p.z() - spec_.origin_z) / spec_.cell);
    if (fx < 0.0 || fz < 0.0 || fx >= static_cast<double>(spec_.size_x) || fz >= static_cast<double>(spec_.size_z))
      return std::nullopt;
    return GridCell{static_cast<std::int32_t>(fx), static_cast<std::int32_t>(fz)};
  }

  /// The centre of cell `c` on the ground plane (y = 0).
  [[nodiscard]] Vec3 centre(GridCell c) const noexcept {
    return {spec_.origin_x + (static_cast<double>(c.x) + 0.5) * spec_.cell, 0.0,
            spec_.origin_z + (static_cast<double>(c.z) + 0.5) * spec_.cell};
  }

  /// The dense index of cell `c` (row-major along x); `c` must be a cell of the grid.
  [[nodiscard]] std::size_t index(GridCell c) const noexcept {
    return static_cast<std::size_t>(c.z) * static_cast<std::size_t>(spec_.size_x) + static_cast<std::size_t>(c.x);
  }
  /// The cell with dense index `i` (< cell_count()).
  [[nodiscard]] GridCell cell_at(std::size_t i) const noexcept {
    const auto nx = static_cast<std::size_t>(spec_.size_x);
    return GridCell{static_cast<std::int32_t>(i % nx), static_cast<std::int32_t>(i / nx)};
  }

  /// Blocks every cell whose centre lies inside `r` (it is not added to `spec().blocked`).
  void block(const GridRect& r) noexcept { mark(r); }
  /// Sets cell `c` blocked or walkable; a cell outside the grid is ignored.
  void set_blocked(GridCell c, bool is_blocked) noexcept {
    if (contains(c)) blocked_[index(c)] = is_blocked ? 1 : 0;
  }

 private:
  // Marks the cells whose centres lie in r, visiting only the covered index range.
  void mark(const GridRect& r) noexcept {
    if (empty()) return;
    const double lo_x = std::min(r.x0, r.x1), hi_x = std::max(r.x0, r.x1);
    const double lo_z = std::min(r.z0, r.z1), hi_z = std::max(r.z0, r.z1);
    // Centre of column i is origin + (i + 0.5) * cell; the range of i whose centre is in [lo, hi].
    auto range = [&](double lo, double hi, double origin, std::int32_t n) {
      const double a = std::ceil((lo - origin) / spec_.cell - 0.5);
      const double b = std::floor((hi - origin) / spec_.cell - 0.5);
      const auto first = static_cast<std::int32_t>(std::clamp(a, 0.0, static_cast<double>(n)));
      const auto last = static_cast<std::int32_t>(std::clamp(b, -1.0, static_cast<double>(n - 1)));
      return std::pair<std::int32_t, std::int32_t>{first, last};
    };
    const auto [x_first, x_last] = range(lo_x, hi_x, spec_.origin_x, spec_.size_x);
    const auto [z_first, z_last] = range(lo_z, hi_z, spec_.origin_z, spec_.size_z);
    for (std::int32_t z = z_first; z <= z_last; ++z)
      for (std::int32_t x = x_first; x <= x_last; ++x) {
        const GridCell c{x, z};
        // The range arithmetic is exact up to rounding at the edges; the centre test decides.
        const Vec3 m = centre(c);
        if (r.contains(m.x(), m.z())) blocked_[index(c)] = 1;
      }
    // Cells just outside the computed range whose centres sit on an edge (rounding) are caught here.
    auto edge = [&](std::int32_t x, std::int32_t z) {
      const GridCell c{x, z};
      if (!contains(c)) return;
      const Vec3 m = centre(c);
      if (r.contains(m.x(), m.z())) blocked_[index(c)] = 1;
    };
    for (std::int32_t z = z_first - 1; z <= z_last + 1; ++z) {
      edge(x_first - 1, z);
      edge(x_last + 1, z);
    }
    for (std::int32_t x = x_first; x <= x_last; ++x) {
      edge(x, z_first - 1);
      edge(x, z_last + 1);
    }
  }

  GridSpec spec_;
  std::vector<std::uint8_t> blocked_;
};

} // namespace bimanual
