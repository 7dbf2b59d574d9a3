#pragma once
/// @file
/// Positions, poses, ground-plane distances and the left / mid / right zones.

#include <Eigen/Core>

#include <cmath>
#include <numbers>
#include <string_view>

namespace bimanual {

/// A position in metres: right-handed, y up.
using Vec3 = Eigen::Vector3d;

/// Where an agent stands and which way it faces.
/// A heading h (degrees) faces forward = (sin h, 0, cos h); right = forward x up = (-cos h, 0, sin h).
struct Pose {
  Vec3 position = Vec3::Zero();  ///< the agent's root on the ground
  double heading_deg = 0.0;      ///< rotation about +y, degrees

  /// The unit direction the pose faces, on the ground plane.
  [[nodiscard]] Vec3 forward() const noexcept {
    const double h = heading_deg * (std::numbers::pi / 180.0);
    return {std::sin(h), 0.0, std::cos(h)};
  }
  /// The unit direction to the agent's right, on the ground plane.
  [[nodiscard]] Vec3 right() const noexcept {
    const double h = heading_deg * (std::numbers::pi / 180.0);
    return {-std::cos(h), 0.0, std::sin(h)};
  }
};

/// Distance between two positions measured on the ground plane (x, z); reach is judged this way.
[[nodiscard]] inline double ground_distance(const Vec3& a, const Vec3& b) noexcept {
  const double dx = a.x() - b.x();
  const double dz = a.z() - b.z();
  return std::sqrt(dx * dx + dz * dz);
}

/// The heading (degrees) of a pose at `from` that faces `to` on the ground plane.
[[nodiscard]] inline double heading_towards(const Vec3& from, const Vec3& to) noexcept {
  return std::atan2(to.x() - from.x(), to.z() - from.z()) * (180.0 / std::numbers::pi);
}

/// Which side of the agent a point lies on.
enum class Zone : unsigned char {
  left,   ///< reachable by the left hand only
  mid,    ///< reachable by either hand
  right,  ///< reachable by the right hand only
};

/// The zone's name as it appears in descriptors and files.
[[nodiscard]] constexpr std::string_view to_string(Zone z) noexcept {
  switch (z) {
    case Zone::left: return "left";
    case Zone::mid: return "mid";
    case Zone::right: return "right";
  }
  return "mid";
}

/// Signed lateral offset of `p` from the pose, positive to the agent's right (ground plane).
[[nodiscard]] inline double lateral_offset(const Pose& stance, const Vec3& p) noexcept {
  const Vec3 d = p - stance.position;
  return d.dot(stance.right());
}

/// The zone of `p` seen from `stance`: mid within `mid_half_width` of the facing line, else left or right.
[[nodiscard]] inline Zone zone_of(const Pose& stance, const Vec3& p, double mid_half_width) noexcept {
  const double lateral = lateral_offset(stance, p);
  if (lateral > mid_half_width) return Zone::right;
  if (lateral < -mid_half_width) return Zone::left;
  return Zone::mid;
}

} // namespace bimanual
