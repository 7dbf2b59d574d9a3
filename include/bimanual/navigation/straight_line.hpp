#pragma once
/// @file
/// The navigator for scenes without a navigation grid: the agent walks the straight segment.

#include <bimanual/core/geometry.hpp>
#include <bimanual/navigation/concepts.hpp>

namespace bimanual {

/// A `Navigator` with no obstacles: every goal is reached along the straight segment, whose
/// ground-plane length is reported.
class StraightLineNavigator {
 public:
  /// The straight path from the pose's position to `to`.
  [[nodiscard]] NavigationPath path(const Pose& from, const Vec3& to) const {
    NavigationPath p;
    p.status = PathStatus::ok;
    p.waypoints = {from.position, to};
    p.length = ground_distance(from.position, to);
    return p;
  }
};

static_assert(Navigator<StraightLineNavigator>, "StraightLineNavigator must model Navigator");

} // namespace bimanual
