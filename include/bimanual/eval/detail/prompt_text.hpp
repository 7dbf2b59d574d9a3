#pragma once
/// @file
/// Reading the model pipeline's prompts as a scripted model does: the stage of a request, its stage
/// message (the last message whose text starts with "Stage: "), "Key: value" lines, and the listed object
/// points, interaction points (descriptor lines) and skill candidates. Shared by the oracle and the
/// fault-injecting model; the prompt layout is the wire contract of the planning pipeline.

#include <bimanual/core/geometry.hpp>
#include <bimanual/core/ids.hpp>
#include <bimanual/core/points.hpp>
#include <bimanual/model/concepts.hpp>
#include <bimanual/planning/prompts.hpp>

#include <algorithm>
#include <charconv>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace bimanual::eval_detail {

/// The three questions of the pipeline, by their schema names.
enum class stage : unsigned char { goal_plan, skill_choice, tuples, unknown };

/// The stage a request's schema names (unknown without a schema or with another name).
[[nodiscard]] inline stage stage_of(const ChatRequest& r) noexcept {
  if (!r.schema) return stage::unknown;
  if (r.schema->name == goal_plan_schema_name) return stage::goal_plan;
  if (r.schema->name == skill_choice_schema_name) return stage::skill_choice;
  if (r.schema->name == tuples_schema_name) return stage::tuples;
  return stage::unknown;
}

/// The "Stage: " line's text that belongs to each stage.
[[nodiscard]] constexpr std::string_view stage_line(stage s) noexcept {
  switch (s) {
    case stage::goal_plan: return "goal plan";
    case stage::skill_choice: return "skill choice";
    case stage::tuples: return "tuples";
    case stage::unknown: break;
  }
  return "";
}

/// Index of the last message whose text starts with "Stage: ", or nothing.
[[nodiscard]] inline std::optional<std::size_t> stage_message(const ChatRequest& r) {
  for (std::size_t i = r.messages.size(); i-- > 0;)
    if (r.messages[i].text().starts_with("Stage: ")) return i;
  return std::nullopt;
}

/// `s` without spaces, tabs and carriage returns at both ends.
[[nodiscard]] inline std::string_view trim(std::string_view s) noexcept {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

/// The lines of `text` (without their line ends).
[[nodiscard]] inline std::vector<std::string_view> lines_of(std::string_view text) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = text.find('\n', start);
    std::string_view line = text.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    out.push_back(line);
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  return out;
}

/// The rest of the first line starting with `key` (e.g. "Subgoal: "), trimmed, or nothing.
[[nodiscard]] inline std::optional<std::string> line_value(std::string_view text, std::string_view key) {
  for (std::string_view line : lines_of(text))
    if (line.starts_with(key)) return std::string(trim(line.substr(key.size())));
  return std::nullopt;
}

/// `s` starts with `prefix`, ignoring ASCII case.
[[nodiscard]] inline bool istarts_with(std::string_view s, std::string_view prefix) noexcept {
  return s.size() >= prefix.size() && iequals(s.substr(0, prefix.size()), prefix);
}

/// The integer at the start of `s` (optionally signed), with the rest after it, or nothing.
[[nodiscard]] inline std::optional<std::int64_t> leading_integer(std::string_view s, std::string_view* rest = nullptr) {
  std::int64_t v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end == s.data()) return std::nullopt;
  if (rest) *rest = s.substr(static_cast<std::size_t>(end - s.data()));
  return v;
}

/// The id of a line "[<id>] ...", with the text after "] " in `rest`, or nothing.
[[nodiscard]] inline std::optional<point_id> bracket_id(std::string_view line, std::string_view* rest = nullptr) {
  line = trim(line);
  if (!line.starts_with('[')) return std::nullopt;
  std::string_view after;
  const auto id = leading_integer(line.substr(1), &after);
  if (!id || !after.starts_with(']')) return std::nullopt;
  if (rest) *rest = trim(after.substr(1));
  return id;
}

/// The lines of the section that follows the line `header` ("Candidates:"), up to the first line that does
/// not satisfy `belongs` (empty when the header is absent).
template <class Pred>
[[nodiscard]] std::vector<std::string_view> section(std::string_view text, std::string_view header, Pred belongs) {
  std::vector<std::string_view> out;
  const std::vector<std::string_view> ls = lines_of(text);
  std::size_t i = 0;
  while (i < ls.size() && trim(ls[i]) != header) ++i;
  for (++i; i < ls.size() && belongs(ls[i]); ++i) out.push_back(ls[i]);
  return out;
}

/// One entry of the goal plan prompt's "Object points:" list.
struct listed_object_point {
  point_id id = 0;  ///< the object point's id
  std::string text; ///< the rest of the line (its name and anything after)
};

/// The "Object points:" list of a goal plan prompt.
[[nodiscard]] inline std::vector<listed_object_point> object_points(std::string_view text) {
  std::vector<listed_object_point> out;
  for (std::string_view line : section(text, "Object points:", [](std::string_view l) { return bracket_id(l).has_value(); })) {
    std::string_view rest;
    const auto id = bracket_id(line, &rest);
    out.push_back({*id, std::string(rest)});
  }
  return out;
}

/// One interaction point of a tuples prompt, read back from its descriptor line
/// "[31] Object = lunch_box, Part = body, Visible = ..., Affordance = grasp, Zone = right, Siblings = [32, 33]".
struct listed_point {
  point_id id = 0;                   ///< the point
  std::string object;                ///< Object
  std::string part;                  ///< Part
  std::vector<std::string> visible;  ///< Visible, split at ", " (attributes and status texts)
  Zone zone = Zone::mid;             ///< Zone
  std::vector<point_id> siblings;    ///< Siblings
  /// True when Visible holds `entry` exactly.
  [[nodiscard]] bool shows(std::string_view entry) const {
    return std::any_of(visible.begin(), visible.end(), [&](const std::string& v) { return v == entry; });
  }
  /// The hand text of a "held by ..." status ("right hand", "left hand", "both hands"), or empty.
  [[nodiscard]] std::string held_by() const {
    for (const std::string& v : visible)
      if (v.starts_with("held by ")) return v.substr(8);
    return {};
  }
};

/// The text between `open` and the next `close` after it in `s`, or nothing.
[[nodiscard]] inline std::optional<std::string_view> between(std::string_view s, std::string_view open,
                                                             std::string_view close) {
  const std::size_t a = s.find(open);
  if (a == std::string_view::npos) return std::nullopt;
  const std::size_t from = a + open.size();
  const std::size_t b = s.find(close, from);
  if (b == std::string_view::npos) return std::nullopt;
  return s.substr(from, b - from);
}

/// Splits `s` at ", ".
[[nodiscard]] inline std::vector<std::string> split_list(std::string_view s) {
  std::vector<std::string> out;
  while (!s.empty()) {
    const std::size_t k = s.find(", ");
    out.emplace_back(trim(s.substr(0, k)));
    if (k == std::string_view::npos) break;
    s.remove_prefix(k + 2);
  }
  return out;
}

/// One descriptor line read back, or nothing when the line is not one.
[[nodiscard]] inline std::optional<listed_point> parse_descriptor(std::string_view line) {
  std::string_view rest;
  const auto id = bracket_id(line, &rest);
  if (!id || !rest.starts_with("Object = ")) return std::nullopt;
  const auto object = between(rest, "Object = ", ", Part = ");
  const auto part = between(rest, ", Part = ", ", ");
  const auto visible = between(rest, ", Visible = ", ", Affordance = ");
  const auto zone = between(rest, ", Zone = ", ",");
  const auto siblings = between(rest, "Siblings = [", "]");
  if (!object || !part || !zone || !siblings) return std::nullopt;
  listed_point p;
  p.id = *id;
  p.object = std::string(*object);
  p.part = std::string(*part);
  if (visible && *visible != "nothing notable") p.visible = split_list(*visible);
  const std::string_view z = trim(*zone);
  if (z == "left") p.zone = Zone::left;
  else if (z == "right") p.zone = Zone::right;
  else if (z == "mid") p.zone = Zone::mid;
  else return std::nullopt;
  for (const std::string& s : split_list(*siblings)) {
    const auto v = leading_integer(s);
    if (!v) return std::nullopt;
    p.siblings.push_back(*v);
  }
  return p;
}

/// The "Interaction points:" list of a tuples prompt (the descriptor lines that follow the header).
[[nodiscard]] inline std::vector<listed_point> interaction_points(std::string_view text) {
  std::vector<listed_point> out;
  for (std::string_view line : section(text, "Interaction points:", [](std::string_view l) { return bracket_id(l).has_value(); }))
    if (auto p = parse_descriptor(line)) out.push_back(std::move(*p));
  return out;
}

/// The "Candidates:" list of a skill choice prompt: the text after "N. " of each entry, in order.
[[nodiscard]] inline std::vector<std::string> candidates(std::string_view text) {
  std::vector<std::string> out;
  const auto numbered = [](std::string_view l) {
    std::string_view rest;
    return leading_integer(trim(l), &rest).has_value() && rest.starts_with(". ");
  };
  for (std::string_view line : section(text, "Candidates:", numbered)) {
    std::string_view rest;
    (void)leading_integer(trim(line), &rest);
    out.emplace_back(trim(rest.substr(2)));
  }
  return out;
}

/// The name of a candidate entry "<name>: <description>" (the text before the first ": ").
[[nodiscard]] inline std::string candidate_name(std::string_view entry) {
  return std::string(trim(entry.substr(0, entry.find(": "))));
}

/// The token estimate of a text of `chars` characters: ceil(chars / 4). An estimate, not a tokenizer.
[[nodiscard]] constexpr std::int64_t estimate_tokens(std::size_t chars) noexcept {
  return static_cast<std::int64_t>((chars + 3) / 4);
}

/// The estimated tokens of every message of `r`.
[[nodiscard]] inline std::int64_t estimate_prompt_tokens(const ChatRequest& r) {
  std::size_t chars = 0;
  for (const Message& m : r.messages) chars += m.text().size();
  return estimate_tokens(chars);
}

/// A fixture model's answer `text` to `request`: finish reason "stop", structured output, the named model,
/// id "<model>-<n>", and estimated token counts (no cached tokens).
[[nodiscard]] inline ChatResponse fixture_response(std::string text, const ChatRequest& request, std::string_view model,
                                                   std::size_t n) {
  ChatResponse out;
  out.text = std::move(text);
  out.finish_reason = "stop";
  out.model = std::string(model);
  out.id = std::string(model) + "-" + std::to_string(n);
  out.structured = StructuredOutput::json_schema;
  out.usage.prompt_tokens = estimate_prompt_tokens(request);
  out.usage.completion_tokens = estimate_tokens(out.text.size());
  out.usage.total_tokens = out.usage.prompt_tokens + out.usage.completion_tokens;
  return out;
}

} // namespace bimanual::eval_detail
