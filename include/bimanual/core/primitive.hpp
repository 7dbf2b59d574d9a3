#pragma once
/// @file
/// Hand action primitives and sets of them (affordances).

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

namespace bimanual {

/// A hand action primitive. `idle` starts nothing new: the hand keeps what it holds.
enum class Primitive : std::uint8_t { idle, grasp, release, put, press, push, pull, lift, rotate, pour };

/// Every primitive, in declaration order.
inline constexpr std::array<Primitive, 10> all_primitives{
    Primitive::idle, Primitive::grasp, Primitive::release, Primitive::put,    Primitive::press,
    Primitive::push, Primitive::pull,  Primitive::lift,    Primitive::rotate, Primitive::pour};

/// The primitive's name as written in files and prompts.
[[nodiscard]] constexpr std::string_view to_string(Primitive p) noexcept {
  constexpr std::array<std::string_view, 10> names{"idle", "grasp", "release", "put",    "press",
                                                   "push", "pull",  "lift",    "rotate", "pour"};
  return names[static_cast<std::size_t>(p)];
}

/// The primitive named `name` (exact, lower case), or nothing.
[[nodiscard]] constexpr std::optional<Primitive> parse_primitive(std::string_view name) noexcept {
  for (Primitive p : all_primitives)
    if (to_string(p) == name) return p;
  return std::nullopt;
}

/// True when the primitive needs something in the hand (put, pour, release).
[[nodiscard]] constexpr bool needs_held_object(Primitive p) noexcept {
  return p == Primitive::put || p == Primitive::pour || p == Primitive::release;
}

/// A set of primitives, e.g. what an interaction point affords. Allocation-free.
class PrimitiveSet {
 public:
  constexpr PrimitiveSet() noexcept = default;
  /// A set holding the given primitives.
  constexpr PrimitiveSet(std::initializer_list<Primitive> ps) noexcept {
    for (Primitive p : ps) insert(p);
  }
  /// Adds `p`.
  constexpr void insert(Primitive p) noexcept { bits_ |= bit(p); }
  /// Removes `p`.
  constexpr void erase(Primitive p) noexcept { bits_ &= static_cast<std::uint16_t>(~bit(p)); }
  /// True when `p` is in the set.
  [[nodiscard]] constexpr bool contains(Primitive p) const noexcept { return (bits_ & bit(p)) != 0; }
  /// True when the set is empty.
  [[nodiscard]] constexpr bool empty() const noexcept { return bits_ == 0; }
  /// Number of primitives in the set.
  [[nodiscard]] constexpr std::size_t size() const noexcept {
    std::size_t n = 0;
    for (Primitive p : all_primitives) n += contains(p) ? 1 : 0;
    return n;
  }
  /// The raw bit mask (bit i is primitive i).
  [[nodiscard]] constexpr std::uint16_t bits() const noexcept { return bits_; }
  /// Calls `f(p)` for each primitive in declaration order.
  template <class F>
  constexpr void for_each(F&& f) const {
    for (Primitive p : all_primitives)
      if (contains(p)) f(p);
  }
  friend constexpr bool operator==(PrimitiveSet, PrimitiveSet) noexcept = default;

 private:
  static constexpr std::uint16_t bit(Primitive p) noexcept {
    return static_cast<std::uint16_t>(1u << static_cast<unsigned>(p));
  }
  std::uint16_t bits_ = 0;
};

} // namespace bimanual
