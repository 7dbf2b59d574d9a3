#pragma once
/// @file
/// `PositionedPoint`: what the adjacency graph needs from a point type (an id and a 3D position),
/// and `point_traits`, the customization point that reads them.

#include <bimanual/core/geometry.hpp>
#include <bimanual/core/ids.hpp>

#include <concepts>
#include <type_traits>

namespace bimanual {

namespace detail {

/// An integer type usable as an id (any integer but bool).
template <class U>
concept id_integer = std::integral<std::remove_cvref_t<U>> && !std::same_as<std::remove_cvref_t<U>, bool>;

/// Exactly `Vec3`, by value or by reference.
template <class U>
concept exactly_vec3 = std::same_as<std::remove_cvref_t<U>, Vec3>;

/// A member `id`: an integer data member or a member function returning one.
template <class T>
concept has_id_member = requires(const T& p) {
  { p.id } -> id_integer;
} || requires(const T& p) {
  { p.id() } -> id_integer;
};

/// A member `position`: a `Vec3` data member or a member function returning one.
template <class T>
concept has_position_member = requires(const T& p) {
  { p.position } -> exactly_vec3;
} || requires(const T& p) {
  { p.position() } -> exactly_vec3;
};

} // namespace detail

/// Reads a point's id and position. The primary template uses the members `id` (an integer) and
/// `position` (a `Vec3`), each a data member or a member function without arguments; specialize it
/// for a type that stores them otherwise (an engine's own vector type, an id under another name).
template <class T>
struct point_traits {
  /// The point's id.
  [[nodiscard]] static constexpr point_id id(const T& p) noexcept
    requires detail::has_id_member<T>
  {
    if constexpr (requires { { p.id } -> detail::id_integer; })
      return static_cast<point_id>(p.id);
    else
      return static_cast<point_id>(p.id());
  }

  /// The point's position in metres.
  [[nodiscard]] static Vec3 position(const T& p) noexcept
    requires detail::has_position_member<T>
  {
    if constexpr (requires { { p.position } -> detail::exactly_vec3; })
      return p.position;
    else
      return p.position();
  }
};

namespace detail {

/// `point_traits<T>` yields an id.
template <class T>
concept has_point_id = requires(const T& p) {
  { point_traits<T>::id(p) } -> std::convertible_to<point_id>;
};

/// `point_traits<T>` yields a position.
template <class T>
concept has_point_position = requires(const T& p) {
  { point_traits<T>::position(p) } -> std::convertible_to<Vec3>;
};

} // namespace detail

/// A type with an id and a 3D position, read through `point_traits<T>`. `ObjectPoint` and
/// `InteractionPoint` satisfy it out of the box.
template <class T>
concept PositionedPoint = detail::has_point_id<T> && detail::has_point_position<T>;

} // namespace bimanual
