#pragma once
/// @file
/// P^(t): the interaction points sampled at a stance, each with its zone.

#include <bimanual/core/geometry.hpp>
#include <bimanual/core/hand_state.hpp>
#include <bimanual/core/scene.hpp>

#include <algorithm>
#include <optional>
#include <vector>

namespace bimanual {

/// One member of P^(t): a point, its zone seen from the stance, and its ground distance.
struct SampledPoint {
  const InteractionPoint* point = nullptr; ///< into the scene; never null in a sample
  Zone zone = Zone::mid;                   ///< left / mid / right relative to the stance
  double distance = 0.0;                   ///< ground distance from the stance (0 for held objects)
  std::optional<Hand> held_by;             ///< set when a hand holds the point's object
};

/// Fills `out` with P^(t) at `stance`: every interaction point within `body.sample_radius` on the
/// ground plane, plus every point of an object a hand holds (it travels with the agent; its zone
/// is the holding hand's side, or mid when both hands hold it). Sorted by distance, then id.
inline void sample_points(const Scene& scene, const HandState& hands, const Pose& stance,
                          std::vector<SampledPoint>& out) {
  out.clear();
  for (const auto& p : scene.interaction_points) {
    const bool r = hands.holds(Hand::right, p.descriptor.object);
    const bool l = hands.holds(Hand::left, p.descriptor.object);
    if (r || l) {
      const Zone z = (r && l) ? Zone::mid : (r ? Zone::right : Zone::left);
      out.push_back({&p, z, 0.0, r ? Hand::right : Hand::left});
      continue;
    }
    const double d = ground_distance(stance.position, p.position);
    if (d <= scene.body.sample_radius)
      out.push_back({&p, zone_of(stance, p.position, scene.body.mid_half_width), d, std::nullopt});
  }
  std::sort(out.begin(), out.end(), [](const SampledPoint& a, const SampledPoint& b) {
    return a.distance != b.distance ? a.distance < b.distance : a.point->id < b.point->id;
  });
}

/// P^(t) at `stance` as a new vector.
[[nodiscard]] inline std::vector<SampledPoint> sample_points(const Scene& scene, const HandState& hands,
                                                             const Pose& stance) {
  std::vector<SampledPoint> out;
  sample_points(scene, hands, stance, out);
  return out;
}

/// The sampled entry for point `id`, or null when `id` was not sampled.
[[nodiscard]] inline const SampledPoint* find_sampled(const std::vector<SampledPoint>& sample, point_id id) noexcept {
  for (const auto& s : sample)
    if (s.point->id == id) return &s;
  return nullptr;
}

} // namespace bimanual
