#pragma once
/// @file
/// A scene: the agent, its body parameters, object points and interaction points.

#include <bimanual/core/geometry.hpp>
#include <bimanual/core/ids.hpp>
#include <bimanual/core/points.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace bimanual {

/// Reach and zone parameters of the agent's body.
struct BodyParams {
  double sample_radius = 1.2;   ///< interaction points within this ground distance of a stance are sampled
  double mid_half_width = 0.15; ///< half-width of the mid zone around the facing line
  double stance_offset = 0.6;   ///< distance from an object point to a derived stance
};

/// What a hand holds at the start of a plan: the interaction point it grips.
struct InitialHold {
  std::optional<point_id> right; ///< point held by the right hand, if any
  std::optional<point_id> left;  ///< point held by the left hand, if any
};

/// A grounded scene (O, P) plus the agent. Lookups are linear; scenes hold hundreds of points.
struct Scene {
  std::string name;                                 ///< machine name, e.g. "convenience_store"
  std::string label;                                ///< scene label l_scene, e.g. "Convenience Store"
  std::vector<std::string> commands;                ///< candidate command list L_command
  Pose agent;                                       ///< where the agent starts
  BodyParams body;                                  ///< reach and zone parameters
  InitialHold hands;                                ///< what the hands hold at the start
  std::vector<ObjectPoint> object_points;           ///< O
  std::vector<InteractionPoint> interaction_points; ///< P

  /// The object point with `id`, or null.
  [[nodiscard]] const ObjectPoint* find_object_point(point_id id) const noexcept {
    for (const auto& o : object_points)
      if (o.id == id) return &o;
    return nullptr;
  }
  /// The interaction point with `id`, or null.
  [[nodiscard]] const InteractionPoint* find_interaction_point(point_id id) const noexcept {
    for (const auto& p : interaction_points)
      if (p.id == id) return &p;
    return nullptr;
  }
  /// The interaction point with `id`, or null (mutable).
  [[nodiscard]] InteractionPoint* find_interaction_point(point_id id) noexcept {
    for (auto& p : interaction_points)
      if (p.id == id) return &p;
    return nullptr;
  }
};

/// The ids of the other interaction points that share `p`'s object, in scene order.
[[nodiscard]] inline std::vector<point_id> siblings(const Scene& scene, const InteractionPoint& p) {
  std::vector<point_id> out;
  for (const auto& q : scene.interaction_points)
    if (q.id != p.id && q.descriptor.object == p.descriptor.object) out.push_back(q.id);
  return out;
}

/// The stance at an object point: its own when given, else derived.
/// A derived stance stands `body.stance_offset` metres from the object point towards the agent's
/// start position (on the ground plane) and faces the object point; when the agent starts on the
/// point itself, it stands behind the point along the agent's heading.
[[nodiscard]] inline Pose stance_at(const ObjectPoint& o, const Pose& agent, const BodyParams& body) noexcept {
  if (o.stance) return *o.stance;
  Vec3 towards_agent = agent.position - o.position;
  towards_agent.y() = 0.0;
  const double n = towards_agent.norm();
  const Vec3 dir = n > 1e-9 ? Vec3(towards_agent / n) : Vec3(-agent.forward());
  Pose s;
  s.position = o.position + dir * body.stance_offset;
  s.position.y() = agent.position.y();
  s.heading_deg = heading_towards(s.position, o.position);
  return s;
}

} // namespace bimanual
