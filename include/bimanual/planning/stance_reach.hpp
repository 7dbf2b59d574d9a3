#pragma once
/// @file
/// `StanceReach`: the merge rule's reach predicate from the body's reach. A stance at object point A
/// reaches object point B when every interaction point that belongs to B is within the sample radius
/// of A's stance. A point belongs to the object point nearest to it among those whose stance samples it.
#include <bimanual/core/hand_state.hpp>
#include <bimanual/core/ids.hpp>
#include <bimanual/core/sampling.hpp>
#include <bimanual/core/scene.hpp>

#include <algorithm>
#include <cstddef>
#include <limits>
#include <unordered_map>
#include <vector>

namespace bimanual {

/// Reach between object points as sampling sees it, computed once for a scene with free hands. Two
/// object points that are close (adjacent) may still be out of each other's reach: a shelf 1.2 m from
/// a microwave reaches its handle but not its interior or button. Satisfies `ReachPredicate`.
class StanceReach {
 public:
  /// The reach of `scene`'s object points (stances from `stance_at`, P^(t) from `sample_points`).
  explicit StanceReach(const Scene& scene) {
    const HandState free_hands{};
    std::vector<std::vector<point_id>> sampled(scene.object_points.size());
    for (std::size_t i = 0; i < scene.object_points.size(); ++i) {
      const ObjectPoint& o = scene.object_points[i];
      for (const SampledPoint& s : sample_points(scene, free_hands, stance_at(o, scene.agent, scene.body)))
        sampled[i].push_back(s.point->id);
      std::sort(sampled[i].begin(), sampled[i].end());
    }
    // Each interaction point belongs to the nearest object point whose stance samples it.
    std::unordered_map<point_id, std::size_t> owner;
    std::unordered_map<point_id, double> best;
    for (std::size_t i = 0; i < scene.object_points.size(); ++i)
      for (point_id id : sampled[i]) {
        const InteractionPoint* p = scene.find_interaction_point(id);
        const double d = (p->position - scene.object_points[i].position).norm();
        const auto it = best.find(id);
        if (it == best.end() || d < it->second) {
          best[id] = d;
          owner[id] = i;
        }
      }
    for (std::size_t i = 0; i < scene.object_points.size(); ++i) {
      Entry e;
      e.id = scene.object_points[i].id;
      e.sampled = std::move(sampled[i]);
      entries_.push_back(std::move(e));
    }
    for (const auto& [id, i] : owner) entries_[i].own.push_back(id);
    for (Entry& e : entries_) std::sort(e.own.begin(), e.own.end());
  }

  /// True when a stance at `anchor` samples every interaction point that belongs to `other` (always for
  /// the same point; never for an id the scene lacks).
  [[nodiscard]] bool operator()(point_id anchor, point_id other) const {
    if (anchor == other) return true;
    const Entry* a = find(anchor);
    const Entry* b = find(other);
    if (!a || !b) return false;
    return std::includes(a->sampled.begin(), a->sampled.end(), b->own.begin(), b->own.end());
  }

  /// The interaction points that belong to object point `id` (sorted), or none.
  [[nodiscard]] std::vector<point_id> points_of(point_id id) const {
    const Entry* e = find(id);
    return e ? e->own : std::vector<point_id>{};
  }

 private:
  struct Entry {
    point_id id = 0;
    std::vector<point_id> sampled; ///< sampled from its stance, sorted
    std::vector<point_id> own;     ///< belonging to it, sorted
  };
  [[nodiscard]] const Entry* find(point_id id) const noexcept {
    for (const Entry& e : entries_)
      if (e.id == id) return &e;
    return nullptr;
  }
  std::vector<Entry> entries_;
};

} // namespace bimanual
