#pragma once
/// @file
/// Hand actions and synchronous (right, left) bimanual tuples.

#include <bimanual/core/hand.hpp>
#include <bimanual/core/ids.hpp>
#include <bimanual/core/primitive.hpp>

#include <optional>
#include <string>

namespace bimanual {

/// One hand's part of a tuple: h (primitive), p (interaction point) and r (why it is feasible).
struct HandAction {
  Primitive action = Primitive::idle; ///< h
  std::optional<point_id> point;      ///< p; empty for idle, optional for release
  std::string reason;                 ///< r
};

/// tau_j: the right and left hand actions executed synchronously.
struct BimanualTuple {
  HandAction right; ///< the right hand's action
  HandAction left;  ///< the left hand's action

  /// The action of hand `h`.
  [[nodiscard]] const HandAction& of(Hand h) const noexcept { return h == Hand::right ? right : left; }
  /// The action of hand `h` (mutable).
  [[nodiscard]] HandAction& of(Hand h) noexcept { return h == Hand::right ? right : left; }
};

/// True when the action starts something (anything but idle).
[[nodiscard]] constexpr bool is_active(const HandAction& a) noexcept { return a.action != Primitive::idle; }

} // namespace bimanual
