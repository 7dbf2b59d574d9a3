#pragma once
/// @file
/// The two hands, and who a violation is about.

#include <optional>
#include <string_view>

namespace bimanual {

/// One of the agent's two hands.
enum class Hand : unsigned char { right, left };

/// The other hand.
[[nodiscard]] constexpr Hand other(Hand h) noexcept { return h == Hand::right ? Hand::left : Hand::right; }

/// The hand's name as written in files ("right", "left").
[[nodiscard]] constexpr std::string_view to_string(Hand h) noexcept { return h == Hand::right ? "right" : "left"; }

/// The hand named `name`, or nothing.
[[nodiscard]] constexpr std::optional<Hand> parse_hand(std::string_view name) noexcept {
  if (name == "right") return Hand::right;
  if (name == "left") return Hand::left;
  return std::nullopt;
}

/// Whom a violation concerns: one hand or the tuple as a whole.
enum class Who : unsigned char { right, left, both };

/// The hand as a `Who`.
[[nodiscard]] constexpr Who who(Hand h) noexcept { return h == Hand::right ? Who::right : Who::left; }

/// The name as written in violation reports ("right", "left", "both").
[[nodiscard]] constexpr std::string_view to_string(Who w) noexcept {
  switch (w) {
    case Who::right: return "right";
    case Who::left: return "left";
    case Who::both: return "both";
  }
  return "both";
}

} // namespace bimanual
