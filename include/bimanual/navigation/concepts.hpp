#pragma once
/// @file
/// The `Navigator` customization point: how the agent walks from a pose to a stance, and what a
/// walk query answers (waypoints and length in metres, or why there is no path).

#include <bimanual/core/geometry.hpp>

#include <concepts>
#include <cstdint>
#include <string_view>
#include <vector>

namespace bimanual {

/// Why a path query succeeded or failed. Failures are plain values, never exceptions.
enum class PathStatus : std::uint8_t {
  ok,            ///< a path was found
  start_outside, ///< the start position lies outside the navigation grid
  goal_outside,  ///< the goal position lies outside the navigation grid
  start_blocked, ///< the start position lies in a blocked cell
  goal_blocked,  ///< the goal position lies in a blocked cell
  unreachable,   ///< start and goal are free but no walkable path joins them
};

/// A short English phrase for the status, as error messages use it.
[[nodiscard]] constexpr std::string_view to_string(PathStatus s) noexcept {
  switch (s) {
    case PathStatus::ok: return "ok";
    case PathStatus::start_outside: return "the start lies outside the navigation grid";
    case PathStatus::goal_outside: return "the goal lies outside the navigation grid";
    case PathStatus::start_blocked: return "the start lies in a blocked cell";
    case PathStatus::goal_blocked: return "the goal lies in a blocked cell";
    case PathStatus::unreachable: return "no walkable path joins start and goal";
  }
  return "unknown";
}

/// The answer to a path query: the status, and on success the waypoints and their length.
struct NavigationPath {
  PathStatus status = PathStatus::unreachable; ///< ok, or why there is no path
  std::vector<Vec3> waypoints;                 ///< from the start position to the goal; empty unless ok
  double length = 0.0;                         ///< metres along the waypoints on the ground plane; 0 unless ok

  /// True when a path was found.
  [[nodiscard]] bool ok() const noexcept { return status == PathStatus::ok; }
  /// True when a path was found.
  [[nodiscard]] explicit operator bool() const noexcept { return ok(); }
};

/// A failed path with the given status (no waypoints, length 0).
[[nodiscard]] inline NavigationPath failed_path(PathStatus status) {
  NavigationPath p;
  p.status = status;
  return p;
}

namespace detail {

/// The type has a const member `path(const Pose&, const Vec3&)`.
template <class N>
concept has_path_query = requires(const N& nav, const Pose& from, const Vec3& to) { nav.path(from, to); };

/// The type's `path` query answers with something convertible to `NavigationPath`.
template <class N>
concept path_query_returns_navigation_path = requires(const N& nav, const Pose& from, const Vec3& to) {
  { nav.path(from, to) } -> std::convertible_to<NavigationPath>;
};

} // namespace detail

/// Walks the agent: `nav.path(from, to)` answers how the agent gets from the pose `from` to the
/// ground position `to` (a stance), as a `NavigationPath`. The query is const and reports failure in
/// the result's status, so an engine's navmesh can stand in without exceptions.
template <class N>
concept Navigator = detail::has_path_query<N> && detail::path_query_returns_navigation_path<N>;

namespace detail {

/// Compile-time check at an entry point: names what a would-be `Navigator` lacks.
template <class N>
constexpr bool check_navigator() noexcept {
  static_assert(has_path_query<N>,
                "a Navigator needs a const member function `path(const bimanual::Pose& from, const "
                "bimanual::Vec3& to)`");
  static_assert(!has_path_query<N> || path_query_returns_navigation_path<N>,
                "a Navigator's `path(from, to)` must return a bimanual::NavigationPath (or a type "
                "convertible to it)");
  return Navigator<N>;
}

} // namespace detail

} // namespace bimanual
