#pragma once
/// @file
/// Object points (where to stand) and interaction points (where to touch) with their descriptors.

#include <bimanual/core/geometry.hpp>
#include <bimanual/core/ids.hpp>
#include <bimanual/core/primitive.hpp>

#include <algorithm>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace bimanual {

/// A navigation anchor o_i = (x_i, t_i): a task-relevant place and the object it belongs to.
struct ObjectPoint {
  point_id id = 0;              ///< unique among object points
  std::string label;            ///< t_i, e.g. "shelf with lunch boxes"
  Vec3 position = Vec3::Zero(); ///< x_i
  std::optional<Pose> stance;   ///< where the agent stands to work here; derived when absent
};

/// The semantic descriptor d_j of an interaction point.
struct Descriptor {
  std::string object;                   ///< the parent object; points sharing it are siblings
  std::string part;                     ///< handle, lid, door, button, knob, spout, body, ...
  std::vector<std::string> attributes;  ///< visual attributes: "wall-mounted", "hinged", "filled", ...
  PrimitiveSet affordances;             ///< what a hand may do here
  std::vector<std::string> status;      ///< state text added by planning updates ("held by right hand", ...)
};

/// A contact site p_j = (x_j, d_j).
struct InteractionPoint {
  point_id id = 0;              ///< unique among interaction points
  Vec3 position = Vec3::Zero(); ///< x_j
  Descriptor descriptor;        ///< d_j
};

/// ASCII case-insensitive equality.
[[nodiscard]] constexpr bool iequals(std::string_view a, std::string_view b) noexcept {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    char x = a[i], y = b[i];
    if (x >= 'A' && x <= 'Z') x = static_cast<char>(x - 'A' + 'a');
    if (y >= 'A' && y <= 'Z') y = static_cast<char>(y - 'A' + 'a');
    if (x != y) return false;
  }
  return true;
}

/// True when the descriptor lists `attribute` (case-insensitive).
[[nodiscard]] inline bool has_attribute(const Descriptor& d, std::string_view attribute) noexcept {
  return std::any_of(d.attributes.begin(), d.attributes.end(),
                     [&](const std::string& a) { return iequals(a, attribute); });
}

/// True when the point may never be grasped or lifted (`fixed` or `wall-mounted`).
[[nodiscard]] inline bool is_fixed(const Descriptor& d) noexcept {
  return has_attribute(d, "fixed") || has_attribute(d, "wall-mounted");
}

/// True when the object is carried only with both hands on it (`two-handed`).
[[nodiscard]] inline bool is_two_handed(const Descriptor& d) noexcept { return has_attribute(d, "two-handed"); }

} // namespace bimanual
