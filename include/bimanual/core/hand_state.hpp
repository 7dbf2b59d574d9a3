#pragma once
/// @file
/// H_t: what each hand holds.

#include <bimanual/core/hand.hpp>
#include <bimanual/core/ids.hpp>
#include <bimanual/core/scene.hpp>

#include <optional>
#include <string>
#include <string_view>

namespace bimanual {

/// What one hand grips: the object, through one of its interaction points.
struct Grip {
  point_id point = 0; ///< the interaction point grasped
  std::string object; ///< the object it belongs to (the descriptor's `object`)
  friend bool operator==(const Grip&, const Grip&) = default;
};

/// The hand state H_t: which hand is free and which holds what.
struct HandState {
  std::optional<Grip> right; ///< the right hand's grip, if any
  std::optional<Grip> left;  ///< the left hand's grip, if any

  /// The grip of hand `h`.
  [[nodiscard]] const std::optional<Grip>& of(Hand h) const noexcept { return h == Hand::right ? right : left; }
  /// The grip of hand `h` (mutable).
  [[nodiscard]] std::optional<Grip>& of(Hand h) noexcept { return h == Hand::right ? right : left; }
  /// True when hand `h` holds nothing.
  [[nodiscard]] bool is_free(Hand h) const noexcept { return !of(h).has_value(); }
  /// True when hand `h` holds `object`.
  [[nodiscard]] bool holds(Hand h, std::string_view object) const noexcept {
    const auto& g = of(h);
    return g && g->object == object;
  }
  /// True when either hand holds `object`.
  [[nodiscard]] bool holds_any(std::string_view object) const noexcept {
    return holds(Hand::right, object) || holds(Hand::left, object);
  }
  friend bool operator==(const HandState&, const HandState&) = default;
};

/// The hand state at the start of a plan: both hands free unless the scene says otherwise.
/// A scene hold naming an unknown point is ignored here (the loader rejects it).
[[nodiscard]] inline HandState initial_hand_state(const Scene& scene) {
  HandState h;
  auto grip = [&](const std::optional<point_id>& id) -> std::optional<Grip> {
    if (!id) return std::nullopt;
    const InteractionPoint* p = scene.find_interaction_point(*id);
    if (!p) return std::nullopt;
    return Grip{p->id, p->descriptor.object};
  };
  h.right = grip(scene.hands.right);
  h.left = grip(scene.hands.left);
  return h;
}

/// A one-line text form of the hand state, as prompts show it.
[[nodiscard]] inline std::string describe(const HandState& h) {
  auto one = [](const std::optional<Grip>& g) {
    return g ? "holding " + g->object + " (point " + std::to_string(g->point) + ")" : std::string("free");
  };
  return "Right hand: " + one(h.right) + "; Left hand: " + one(h.left);
}

} // namespace bimanual
