#pragma once
/// @file
/// The condition language of world truth, compiled: conditions ("microwave.door == open", "any in fridge",
/// "not lunch_box held"), assignments ("microwave.power = on", "each in microwave: temperature = hot") and
/// conditional effects. Text is parsed once, at load time, into object indices and interned keys and values,
/// so evaluation compares integers. The grammar is in docs/world.md.

#include <bimanual/core/hand.hpp>
#include <bimanual/error.hpp>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

namespace bimanual {

/// Index of an object in a world's symbol table (declared objects first, then the scene's other objects).
using object_index = std::uint32_t;
/// An interned state key ("door", "power", "contains", ...).
using key_id = std::uint32_t;
/// An interned state value ("open", "hot", "tea", ...); 0 is `none`, the value of an unset key.
using value_id = std::uint32_t;

/// The value every unset key reads as.
inline constexpr value_id none_value = 0;
/// "No object" (for example: the acting hand holds nothing).
inline constexpr object_index no_object = static_cast<object_index>(-1);

namespace detail {

/// Hash that lets string-keyed maps be searched with a std::string_view.
struct world_name_hash {
  using is_transparent = void; ///< enables heterogeneous lookup
  [[nodiscard]] std::size_t operator()(std::string_view s) const noexcept { return std::hash<std::string_view>{}(s); }
};

/// A string-to-id map searchable by std::string_view.
template <class Id>
using world_name_map = std::unordered_map<std::string, Id, world_name_hash, std::equal_to<>>;

} // namespace detail

/// Names of a world: objects, state keys and state values, each numbered densely from 0.
class WorldSymbols {
 public:
  /// A table whose only value is `none` (id 0).
  WorldSymbols() { intern_value("none"); }

  /// Adds object `name` (must be new) and returns its index.
  object_index add_object(std::string name) {
    const auto index = static_cast<object_index>(objects_.size());
    object_ids_.emplace(name, index);
    objects_.push_back(std::move(name));
    return index;
  }
  /// The index of object `name`, or nothing.
  [[nodiscard]] std::optional<object_index> find_object(std::string_view name) const {
    const auto it = object_ids_.find(name);
    if (it == object_ids_.end()) return std::nullopt;
    return it->second;
  }
  /// The name of object `o`.
  [[nodiscard]] const std::string& object_name(object_index o) const { return objects_.at(o); }
  /// Number of objects.
  [[nodiscard]] std::size_t object_count() const noexcept { return objects_.size(); }

  /// The id of key `name`, added when new.
  key_id intern_key(std::string_view name) { return intern(keys_, key_ids_, name); }
  /// The id of key `name`, or nothing.
  [[nodiscard]] std::optional<key_id> find_key(std::string_view name) const { return find(key_ids_, name); }
  /// The name of key `k`.
  [[nodiscard]] const std::string& key_name(key_id k) const { return keys_.at(k); }
  /// Number of keys.
  [[nodiscard]] std::size_t key_count() const noexcept { return keys_.size(); }

  /// The id of value `name`, added when new ("none" is 0).
  value_id intern_value(std::string_view name) { return intern(values_, value_ids_, name); }
  /// The id of value `name`, or nothing.
  [[nodiscard]] std::optional<value_id> find_value(std::string_view name) const { return find(value_ids_, name); }
  /// The name of value `v`.
  [[nodiscard]] const std::string& value_name(value_id v) const { return values_.at(v); }
  /// Number of values, `none` included.
  [[nodiscard]] std::size_t value_count() const noexcept { return values_.size(); }

 private:
  static std::uint32_t intern(std::vector<std::string>& names, detail::world_name_map<std::uint32_t>& ids, std::string_view name) {
    if (const auto it = ids.find(name); it != ids.end()) return it->second;
    const auto id = static_cast<std::uint32_t>(names.size());
    names.emplace_back(name);
    ids.emplace(std::string(name), id);
    return id;
  }
  static std::optional<std::uint32_t> find(const detail::world_name_map<std::uint32_t>& ids, std::string_view name) {
    const auto it = ids.find(name);
    if (it == ids.end()) return std::nullopt;
    return it->second;
  }

  std::vector<std::string> objects_, keys_, values_;
  detail::world_name_map<object_index> object_ids_;
  detail::world_name_map<std::uint32_t> key_ids_, value_ids_;
};

/// Which object a condition speaks of: a named one, or the object the acting hand holds (`held`).
/// `self` (the object of the acted point, or the container of an access list) is resolved when parsed.
struct ObjectRef {
  /// How the object is found.
  enum class Kind : std::uint8_t {
    named, ///< `index` names it
    held,  ///< the object the acting hand holds (none when the hand is free)
  };
  Kind kind = Kind::named;      ///< how the object is found
  object_index index = 0;       ///< the object, when named
  friend bool operator==(const ObjectRef&, const ObjectRef&) = default;
};

/// The right-hand side of a comparison or an assignment: a literal value or another object's key.
struct Operand {
  bool is_key = false;          ///< true: the value of `object.key`; false: the literal `value`
  value_id value = none_value;  ///< the literal
  ObjectRef object;             ///< whose key, when `is_key`
  key_id key = 0;               ///< which key, when `is_key`
  friend bool operator==(const Operand&, const Operand&) = default;
};

/// A compiled condition.
struct Condition {
  /// The form of the condition.
  enum class Kind : std::uint8_t {
    equals,     ///< `OBJ.KEY == VALUE`
    not_equals, ///< `OBJ.KEY != VALUE`
    in,         ///< `OBJ in OBJ2`
    on,         ///< `OBJ on OBJ2`
    held,       ///< `OBJ held` (by either hand)
    held_by,    ///< `OBJ held_by right|left`
    any_in,     ///< `any in OBJ`: something is in it
    any_on,     ///< `any on OBJ`: something is on it
    empty,      ///< `empty OBJ`: nothing is in or on it
  };
  Kind kind = Kind::equals;  ///< the form
  bool negated = false;      ///< `not ...`
  ObjectRef subject;         ///< OBJ (the container for any_in, any_on, empty)
  key_id key = 0;            ///< KEY of equals / not_equals
  Operand value;             ///< VALUE of equals / not_equals
  ObjectRef target;          ///< OBJ2 of in / on
  Hand hand = Hand::right;   ///< the hand of held_by
  std::string text;          ///< the source text, for messages
};

/// A compiled assignment.
struct Assignment {
  /// Which objects it sets.
  enum class Kind : std::uint8_t {
    object,  ///< `OBJ.KEY = VALUE`
    each_in, ///< `each in OBJ: KEY = VALUE`: every object directly in OBJ
    each_on, ///< `each on OBJ: KEY = VALUE`: every object directly on OBJ
  };
  Kind kind = Kind::object; ///< which objects it sets
  ObjectRef target;         ///< OBJ (the container for each_in / each_on)
  key_id key = 0;           ///< KEY
  Operand value;            ///< VALUE, read on the state before the tuple
  std::string text;         ///< the source text, for messages
};

/// One effect: assignments that happen when every `when` condition holds before the tuple
/// (always, when `when` is empty).
struct Effect {
  std::vector<Condition> when; ///< judged on the state before the tuple
  std::vector<Assignment> then; ///< applied after the tuple
};

/// What the words `self` and `held` may mean where a text is parsed.
struct ConditionScope {
  object_index self = no_object; ///< what `self` names; no_object: `self` is not allowed here
  bool allow_held = true;        ///< whether `held` (the acting hand's object) is allowed here
  std::string_view place;        ///< where the text stands, for errors ("a goal", "an access list", ...)
};

} // namespace bimanual

#include <bimanual/world/detail/condition_parser.hpp>

namespace bimanual {

/// Parses condition `text`; `symbols` resolves object names and interns keys and values. A text that is not a
/// condition, or names an unknown object, is a parse_error naming `file`, `json_path` and the offending text.
[[nodiscard]] inline Condition parse_condition(std::string_view text, WorldSymbols& symbols, const ConditionScope& scope,
                                               const std::string& file, const std::string& json_path) {
  return detail::condition_parser(text, symbols, scope, file, json_path).condition();
}

/// Parses assignment `text` ("OBJ.KEY = VALUE", "each in OBJ: KEY = VALUE"); errors as parse_condition.
[[nodiscard]] inline Assignment parse_assignment(std::string_view text, WorldSymbols& symbols,
                                                 const ConditionScope& scope, const std::string& file,
                                                 const std::string& json_path) {
  return detail::condition_parser(text, symbols, scope, file, json_path).assignment();
}

/// True when `s` is a bare word of the condition language (letters, digits, `_`, `-`): a key, or a name
/// that needs no quotes.
[[nodiscard]] inline bool is_condition_word(std::string_view s) noexcept { return detail::is_condition_plain_word(s); }

} // namespace bimanual
