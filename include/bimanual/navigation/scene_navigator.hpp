#pragma once
/// @file
/// The navigator a scene implies: grid A* when the scene has a navigation grid, else straight lines.

#include <bimanual/core/geometry.hpp>
#include <bimanual/navigation/astar.hpp>
#include <bimanual/navigation/concepts.hpp>
#include <bimanual/navigation/grid.hpp>
#include <bimanual/navigation/straight_line.hpp>

#include <optional>
#include <utility>

namespace bimanual {

/// Grid A* over the scene's navigation grid when it has one, straight-line walking otherwise.
class SceneNavigator {
 public:
  /// Straight-line walking (a scene without a navigation grid).
  SceneNavigator() = default;
  /// Grid A* over `grid`.
  explicit SceneNavigator(NavigationGrid grid) : grid_(GridNavigator(std::move(grid))) {}
  /// Grid A* over `grid` when given, else straight-line walking.
  explicit SceneNavigator(std::optional<NavigationGrid> grid) {
    if (grid) grid_.emplace(std::move(*grid));
  }

  /// The path from the pose's position to `to`.
  [[nodiscard]] NavigationPath path(const Pose& from, const Vec3& to) const {
    return grid_ ? grid_->path(from, to) : StraightLineNavigator{}.path(from, to);
  }

  /// True when walking uses a navigation grid.
  [[nodiscard]] bool has_grid() const noexcept { return grid_.has_value(); }
  /// The navigation grid, or null for straight-line walking.
  [[nodiscard]] const NavigationGrid* grid() const noexcept { return grid_ ? &grid_->grid() : nullptr; }

 private:
  std::optional<GridNavigator> grid_;
};

static_assert(Navigator<SceneNavigator>, "SceneNavigator must model Navigator");

} // namespace bimanual
