#pragma once
/// @file
/// Violation codes and reports (FORMATS.md).

#include <bimanual/core/hand.hpp>

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace bimanual {

/// What is wrong with a tuple or a plan.
enum class ViolationCode : unsigned char {
  unknown_point,       ///< names a point the scene lacks
  out_of_reach,        ///< point not sampled at the current stance
  zone_violation,      ///< left hand on a right-zone point or the reverse
  hand_busy,           ///< grasp with a hand that holds something else
  regrasp,             ///< grasp of what this hand already holds
  held_by_other_hand,  ///< grasp of what the other hand holds
  nothing_held,        ///< put, pour or release without holding (that object)
  affordance_mismatch, ///< the point does not afford the action
  fixed_object,        ///< grasp or lift of something fixed or wall-mounted
  conflict,            ///< both hands act on one point (or object) in exclusive ways
  two_handed_required, ///< a two-handed object held by one hand
  precondition_unmet,  ///< the world forbids the action now
  goal_unmet,          ///< the plan ends without the goal
};

/// Every code, in declaration order.
inline constexpr std::array<ViolationCode, 13> all_violation_codes{
    ViolationCode::unknown_point,      ViolationCode::out_of_reach,        ViolationCode::zone_violation,
    ViolationCode::hand_busy,          ViolationCode::regrasp,             ViolationCode::held_by_other_hand,
    ViolationCode::nothing_held,       ViolationCode::affordance_mismatch, ViolationCode::fixed_object,
    ViolationCode::conflict,           ViolationCode::two_handed_required, ViolationCode::precondition_unmet,
    ViolationCode::goal_unmet};

/// The code's name as written in reports.
[[nodiscard]] constexpr std::string_view to_string(ViolationCode c) noexcept {
  constexpr std::array<std::string_view, 13> names{
      "unknown_point", "out_of_reach",        "zone_violation", "hand_busy",           "regrasp",
      "held_by_other_hand", "nothing_held",   "affordance_mismatch", "fixed_object",   "conflict",
      "two_handed_required", "precondition_unmet", "goal_unmet"};
  return names[static_cast<std::size_t>(c)];
}

/// The code named `name`, or nothing.
[[nodiscard]] constexpr std::optional<ViolationCode> parse_violation_code(std::string_view name) noexcept {
  for (ViolationCode c : all_violation_codes)
    if (to_string(c) == name) return c;
  return std::nullopt;
}

/// One reported problem: {tuple, hand, code, message}; `tuple` counts from 0 over the whole plan.
struct Violation {
  std::size_t tuple = 0;   ///< index of the tuple over the whole plan
  Who hand = Who::both;    ///< which hand, or both
  ViolationCode code = ViolationCode::unknown_point; ///< what kind of problem
  std::string message;     ///< a sentence naming the points and objects involved
};

} // namespace bimanual
