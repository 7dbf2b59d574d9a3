#pragma once
/// @file
/// Walking a scene: which object points' stances the agent cannot reach from its start, and the
/// walk a plan implies (start pose, then each subgoal's stance in order) with its length.

#include <bimanual/core/geometry.hpp>
#include <bimanual/core/ids.hpp>
#include <bimanual/core/plan.hpp>
#include <bimanual/core/scene.hpp>
#include <bimanual/navigation/concepts.hpp>

#include <cstddef>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

namespace bimanual {

/// An object point whose stance the agent cannot walk to from its start, and why.
struct StanceProblem {
  point_id object_point = 0;                   ///< the object point's id
  std::string label;                           ///< its label
  Pose stance;                                 ///< the stance tried (given or derived)
  PathStatus status = PathStatus::unreachable; ///< never ok
};

namespace detail {

/// "(x, z)" of a ground position with two decimals.
[[nodiscard]] inline std::string ground_text(const Vec3& p) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "(%.2f, %.2f)", p.x(), p.z());
  return buf;
}

} // namespace detail

/// One sentence naming the object point and what is wrong with its stance.
[[nodiscard]] inline std::string describe(const StanceProblem& p) {
  const std::string who = "object point " + std::to_string(p.object_point) + " (\"" + p.label + "\")";
  const std::string at = detail::ground_text(p.stance.position);
  switch (p.status) {
    case PathStatus::goal_blocked: return who + ": its stance at " + at + " lies in a blocked cell";
    case PathStatus::goal_outside: return who + ": its stance at " + at + " lies outside the navigation grid";
    case PathStatus::unreachable: return who + ": its stance at " + at + " cannot be reached from the agent's start";
    case PathStatus::start_blocked: return who + ": the agent's start lies in a blocked cell";
    case PathStatus::start_outside: return who + ": the agent's start lies outside the navigation grid";
    case PathStatus::ok: break;
  }
  return who + ": its stance at " + at + " is reachable";
}

/// Every object point whose stance `nav` cannot reach from the agent's start, in scene order.
/// Stances are the given ones or those `stance_at` derives. Empty when all are reachable.
template <class Nav>
[[nodiscard]] std::vector<StanceProblem> unreachable_stances(const Scene& scene, const Nav& nav) {
  static_assert(detail::check_navigator<Nav>(), "unreachable_stances needs a Navigator");
  std::vector<StanceProblem> out;
  for (const ObjectPoint& o : scene.object_points) {
    const Pose stance = stance_at(o, scene.agent, scene.body);
    const NavigationPath p = nav.path(scene.agent, stance.position);
    if (!p.ok()) out.push_back(StanceProblem{o.id, o.label, stance, p.status});
  }
  return out;
}

/// The route a plan implies: from the agent's start to each subgoal's stance in order.
struct PlanRoute {
  PathStatus status = PathStatus::ok;  ///< ok, or why the first failing leg failed
  double length = 0.0;                 ///< metres walked over the legs that succeeded
  std::size_t legs = 0;                ///< walks to a different object point, including failed ones
  std::optional<point_id> failed_at;   ///< the object point of the first leg that failed
  bool unknown_object_point = false;   ///< true when that failure is an id the scene does not have

  /// True when every leg succeeded.
  [[nodiscard]] bool ok() const noexcept { return status == PathStatus::ok && !unknown_object_point; }
};

/// Walks the plan with `nav`. Consecutive subgoals at one object point walk nothing. The walk stops
/// at the first leg that fails: an object point the scene lacks (`unknown_object_point`, status
/// unreachable) or a path query that fails (its status).
template <class Nav>
[[nodiscard]] PlanRoute plan_route(const Scene& scene, const Plan& plan, const Nav& nav) {
  static_assert(detail::check_navigator<Nav>(), "plan_route needs a Navigator");
  PlanRoute walk;
  Pose here = scene.agent;
  std::optional<point_id> at;
  for (const Subgoal& s : plan.subgoals) {
    if (at && *at == s.object_point) continue;
    ++walk.legs;
    const ObjectPoint* o = scene.find_object_point(s.object_point);
    if (o == nullptr) {
      walk.status = PathStatus::unreachable;
      walk.failed_at = s.object_point;
      walk.unknown_object_point = true;
      return walk;
    }
    const Pose stance = stance_at(*o, scene.agent, scene.body);
    const NavigationPath p = nav.path(here, stance.position);
    if (!p.ok()) {
      walk.status = p.status;
      walk.failed_at = s.object_point;
      return walk;
    }
    walk.length += p.length;
    here = stance;
    at = s.object_point;
  }
  return walk;
}

} // namespace bimanual
