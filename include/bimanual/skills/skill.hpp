#pragma once
/// @file
/// A canonical skill prototype k = (L name, C coordination, pi sequence, P point templates, H hand
/// preconditions), object-neutral, as the files in `skills/` hold it (docs/skills.md).

#include <bimanual/core/hand.hpp>
#include <bimanual/core/primitive.hpp>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace bimanual {

/// C: how the two hands work together in a skill.
enum class Coordination : std::uint8_t {
  unimanual,                 ///< one hand acts, the other does nothing for this skill
  bimanual_same_object,      ///< both hands act on parts of one object
  bimanual_separate_objects  ///< the hands act on two different objects
};

/// The coordination's name as written in skill files.
[[nodiscard]] constexpr std::string_view to_string(Coordination c) noexcept {
  switch (c) {
    case Coordination::unimanual: return "unimanual";
    case Coordination::bimanual_same_object: return "bimanual_same_object";
    case Coordination::bimanual_separate_objects: return "bimanual_separate_objects";
  }
  return "unimanual";
}

/// The coordination named `name` (exact), or nothing.
[[nodiscard]] constexpr std::optional<Coordination> parse_coordination(std::string_view name) noexcept {
  for (Coordination c : {Coordination::unimanual, Coordination::bimanual_same_object,
                         Coordination::bimanual_separate_objects})
    if (to_string(c) == name) return c;
  return std::nullopt;
}

/// One entry of H: what a hand must be doing before the skill starts.
enum class HandRequirement : std::uint8_t {
  free,    ///< the hand holds nothing
  holding, ///< the hand already holds an item (the one the sequence calls "<held ...>")
  any      ///< either; the skill does not use this hand
};

/// The requirement's name as written in skill files.
[[nodiscard]] constexpr std::string_view to_string(HandRequirement r) noexcept {
  switch (r) {
    case HandRequirement::free: return "free";
    case HandRequirement::holding: return "holding";
    case HandRequirement::any: return "any";
  }
  return "any";
}

/// The requirement named `name` (exact), or nothing.
[[nodiscard]] constexpr std::optional<HandRequirement> parse_hand_requirement(std::string_view name) noexcept {
  for (HandRequirement r : {HandRequirement::free, HandRequirement::holding, HandRequirement::any})
    if (to_string(r) == name) return r;
  return std::nullopt;
}

/// H: the hand-occupancy preconditions of a skill.
struct HandPreconditions {
  HandRequirement right = HandRequirement::any; ///< the right hand's requirement
  HandRequirement left = HandRequirement::any;  ///< the left hand's requirement

  /// The requirement of hand `h`.
  [[nodiscard]] constexpr HandRequirement of(Hand h) const noexcept { return h == Hand::right ? right : left; }
  friend constexpr bool operator==(const HandPreconditions&, const HandPreconditions&) noexcept = default;
};

/// One hand's step in a sequence template: a primitive and the point it acts on, named by a
/// template such as "<held item>" (nothing for none).
struct TemplateAction {
  Primitive action = Primitive::idle; ///< h
  std::optional<std::string> point;   ///< a point template "<...>", or nothing
  std::string reason;                 ///< optional guidance text for a model ("" when none)
  friend bool operator==(const TemplateAction&, const TemplateAction&) = default;
};

/// One synchronous (right, left) step of pi.
struct TemplateTuple {
  TemplateAction right; ///< the right hand's step
  TemplateAction left;  ///< the left hand's step

  /// The step of hand `h`.
  [[nodiscard]] const TemplateAction& of(Hand h) const noexcept { return h == Hand::right ? right : left; }
  /// The step of hand `h` (mutable).
  [[nodiscard]] TemplateAction& of(Hand h) noexcept { return h == Hand::right ? right : left; }
  friend bool operator==(const TemplateTuple&, const TemplateTuple&) = default;
};

/// A canonical, object-neutral skill prototype k_j.
struct SkillPrototype {
  std::string name;                         ///< L: the canonical name, e.g. "grab two items with two hands"
  Coordination coordination = Coordination::unimanual; ///< C
  std::vector<TemplateTuple> sequence;      ///< pi: the canonical tuple sequence (never empty once loaded)
  std::vector<std::string> point_templates; ///< P: descriptors "Object = ..., Visible = ..., Affordance = ..."
  HandPreconditions hands;                  ///< H
  std::string description;                  ///< what the skill does, in a sentence ("" when none)
  std::vector<std::string> aliases;         ///< other phrasings of the name, used for retrieval
  std::vector<std::string> tags;            ///< free labels for grouping ("door", "pour", ...)
  std::string source;                       ///< the file it was loaded from ("" when built in code)
  friend bool operator==(const SkillPrototype&, const SkillPrototype&) = default;
};

/// The texts that stand for a skill in retrieval: its name, then each alias.
[[nodiscard]] inline std::vector<std::string> retrieval_texts(const SkillPrototype& s) {
  std::vector<std::string> out;
  out.reserve(1 + s.aliases.size());
  out.push_back(s.name);
  out.insert(out.end(), s.aliases.begin(), s.aliases.end());
  return out;
}

/// True when `text` is a point template: "<" + at least one character other than "<" and ">" + ">".
[[nodiscard]] constexpr bool is_point_template(std::string_view text) noexcept {
  if (text.size() < 3 || text.front() != '<' || text.back() != '>') return false;
  for (std::size_t i = 1; i + 1 < text.size(); ++i)
    if (text[i] == '<' || text[i] == '>') return false;
  return text.find_first_not_of(' ', 1) != text.size() - 1;
}

/// A point template of P read into its fields: "Object = Door, Part = Handle, Visible = Closed,
/// Hinged, Affordance = Pull" gives object "Door", part "Handle", visible {"Closed", "Hinged"},
/// affordances {pull}.
struct DescriptorTemplate {
  std::string object;               ///< Object = ... (required)
  std::string part;                 ///< Part = ... ("" when absent)
  std::vector<std::string> visible; ///< Visible = a, b, ... (empty when absent)
  PrimitiveSet affordances;         ///< Affordance = primitive names, case-insensitive
  std::string zone;                 ///< Zone = left | mid | right ("" when absent)
};

/// The outcome of reading a point template: the fields, or what was wrong.
struct DescriptorTemplateResult {
  std::optional<DescriptorTemplate> value; ///< the fields when the text is well formed
  std::string error;                       ///< what was expected, when it is not
};

namespace detail {

/// `s` without leading and trailing spaces.
[[nodiscard]] constexpr std::string_view descriptor_trim(std::string_view s) noexcept {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

/// The lower-case ASCII form of `s`.
[[nodiscard]] inline std::string descriptor_lower(std::string_view s) {
  std::string out(s);
  for (char& c : out)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return out;
}

} // namespace detail

/// Reads a point template in the descriptor format "Key = value, Key = value, ...". Keys are Object
/// (required), Part, Visible, Affordance and Zone, each at most once, case-insensitive; a value may
/// itself hold commas ("Visible = Closed, Hinged"); every Affordance item must name a primitive.
[[nodiscard]] inline DescriptorTemplateResult parse_descriptor_template(std::string_view text) {
  static constexpr std::array<std::string_view, 5> keys{"object", "part", "visible", "affordance", "zone"};
  DescriptorTemplateResult r;
  std::array<std::optional<std::vector<std::string>>, 5> fields;
  std::size_t current = keys.size();
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t comma = text.find(',', pos);
    if (comma == std::string_view::npos) comma = text.size();
    const std::string_view segment = detail::descriptor_trim(text.substr(pos, comma - pos));
    pos = comma + 1;
    const std::size_t eq = segment.find('=');
    if (eq != std::string_view::npos) {
      const std::string key = detail::descriptor_lower(detail::descriptor_trim(segment.substr(0, eq)));
      std::size_t k = 0;
      while (k < keys.size() && keys[k] != key) ++k;
      if (k == keys.size()) {
        r.error = "a descriptor key (Object, Part, Visible, Affordance or Zone) before \"=\", not \"" +
                  std::string(detail::descriptor_trim(segment.substr(0, eq))) + "\"";
        return r;
      }
      if (fields[k]) {
        r.error = "each descriptor key at most once (\"" + std::string(detail::descriptor_trim(segment.substr(0, eq))) +
                  "\" repeats)";
        return r;
      }
      fields[k].emplace();
      current = k;
      const std::string_view value = detail::descriptor_trim(segment.substr(eq + 1));
      if (value.empty()) {
        r.error = "a value after \"" + std::string(detail::descriptor_trim(segment.substr(0, eq))) + " =\"";
        return r;
      }
      fields[k]->emplace_back(value);
    } else {
      if (current == keys.size()) {
        r.error = "a descriptor of the form \"Object = ..., Visible = ..., Affordance = ...\"";
        return r;
      }
      if (segment.empty()) {
        r.error = "no empty item between commas";
        return r;
      }
      fields[current]->emplace_back(segment);
    }
  }
  if (!fields[0]) {
    r.error = "an \"Object = ...\" field in the descriptor";
    return r;
  }
  DescriptorTemplate d;
  auto joined = [](const std::vector<std::string>& v) {
    std::string out;
    for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + v[i];
    return out;
  };
  d.object = joined(*fields[0]);
  if (fields[1]) d.part = joined(*fields[1]);
  if (fields[2]) d.visible = *fields[2];
  if (fields[3]) {
    for (const std::string& a : *fields[3]) {
      const auto p = parse_primitive(detail::descriptor_lower(a));
      if (!p) {
        r.error = "affordances that name primitives (idle, grasp, release, put, press, push, pull, lift, rotate, "
                  "pour), not \"" + a + "\"";
        return r;
      }
      d.affordances.insert(*p);
    }
  }
  if (fields[4]) {
    const std::string z = detail::descriptor_lower(joined(*fields[4]));
    if (z != "left" && z != "mid" && z != "right") {
      r.error = "a zone of left, mid or right, not \"" + joined(*fields[4]) + "\"";
      return r;
    }
    d.zone = z;
  }
  r.value = std::move(d);
  return r;
}

} // namespace bimanual
