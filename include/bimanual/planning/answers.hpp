#pragma once
/// @file
/// Parsers of the model's answers. An answer is data to check: a refusal, an answer cut by the
/// token limit, bad JSON, a missing field, a wrong type or an object point the scene lacks is a
/// value (`Parsed::error`) the pipeline sends back for repair, never an exception. Interaction
/// point ids in tuples are left to the rules (`unknown_point`), which name them.
#include <bimanual/core/scene.hpp>
#include <bimanual/core/tuple.hpp>
#include <bimanual/error.hpp>
#include <bimanual/io/json.hpp>
#include <bimanual/model/concepts.hpp>
#include <bimanual/planning/subgoals.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace bimanual {

/// A parsed answer, or why it cannot be used.
template <class T>
struct Parsed {
  std::optional<T> value; ///< the answer's content when usable
  std::string error;      ///< what is wrong, in a sentence for the model to read, when not

  /// True when the answer is usable.
  [[nodiscard]] explicit operator bool() const noexcept { return value.has_value(); }
  /// A usable answer.
  [[nodiscard]] static Parsed ok(T v) { return Parsed{std::move(v), {}}; }
  /// An unusable answer.
  [[nodiscard]] static Parsed fail(std::string why) { return Parsed{std::nullopt, std::move(why)}; }
};

namespace detail::answer {

/// The JSON text inside an answer. Local models often wrap it: a Markdown code fence (```json ... ```,
/// on one line or several), or a sentence before or after it. The fence's content, or else the span from
/// the first '{' to the last '}', is taken; surrounding blanks are dropped. What is left is parsed and
/// checked like any answer, so this leniency never lets a wrong answer through.
[[nodiscard]] inline std::string_view json_text(std::string_view text) noexcept {
  const auto trim = [](std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\n' || s.front() == '\r' || s.front() == '\t'))
      s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\n' || s.back() == '\r' || s.back() == '\t'))
      s.remove_suffix(1);
    return s;
  };
  text = trim(text);
  if (const auto open = text.find("```"); open != std::string_view::npos) {
    std::string_view inner = text.substr(open + 3);
    if (const auto close = inner.find("```"); close != std::string_view::npos) inner = inner.substr(0, close);
    std::size_t tag = 0;  // a language tag ("json") right after the opening fence
    while (tag < inner.size() && ((inner[tag] >= 'a' && inner[tag] <= 'z') || (inner[tag] >= 'A' && inner[tag] <= 'Z')))
      ++tag;
    text = trim(inner.substr(tag));
  }
  if (!text.empty() && text.front() != '{' && text.front() != '[') {
    const auto first = text.find('{');
    const auto last = text.rfind('}');
    if (first != std::string_view::npos && last != std::string_view::npos && last > first)
      text = text.substr(first, last - first + 1);
  }
  return text;
}

/// The answer's JSON document (labelled `label` in errors), or why there is none.
[[nodiscard]] inline Parsed<nlohmann::json> document(const ChatResponse& r, const std::string& label) {
  if (r.refused()) return Parsed<nlohmann::json>::fail("the model refused: " + r.refusal);
  if (r.cut_by_length())
    return Parsed<nlohmann::json>::fail("the answer was cut by the token limit (finish_reason \"length\"); write a "
                                        "shorter answer");
  const std::string_view text = json_text(r.text);
  if (text.empty()) return Parsed<nlohmann::json>::fail("the answer is empty; a JSON object was expected");
  try {
    return Parsed<nlohmann::json>::ok(io::detail::parse_json(text, label));
  } catch (const error& e) {
    return Parsed<nlohmann::json>::fail(e.what());
  }
}

} // namespace detail::answer

/// The goal planner's triplets. Every object point must be one of the scene's; at least one subgoal.
[[nodiscard]] inline Parsed<std::vector<SubgoalTriplet>> parse_goal_plan(const ChatResponse& r, const Scene& scene) {
  using P = Parsed<std::vector<SubgoalTriplet>>;
  const std::string label = "the goal planner's answer";
  auto doc = detail::answer::document(r, label);
  if (!doc) return P::fail(doc.error);
  try {
    const io::detail::node root(*doc.value, "$", label);
    root.require_object();
    std::vector<SubgoalTriplet> out;
    root.at("subgoals").each([&](const io::detail::node& n) {
      n.require_object();
      SubgoalTriplet t;
      const auto id = io::integer_from_json(n.at("object_point"));
      if (!scene.find_object_point(static_cast<point_id>(id))) {
        std::string known;
        for (const ObjectPoint& o : scene.object_points) known += (known.empty() ? "" : ", ") + std::to_string(o.id);
        n.at("object_point").fail("one of the scene's object point ids (" + known + ")");
      }
      t.object_point = static_cast<point_id>(id);
      t.goal = n.at("goal").string();
      t.skill = n.at("skill").string();
      if (t.goal.empty()) n.at("goal").fail("a subgoal in words");
      out.push_back(std::move(t));
    });
    if (out.empty()) root.at("subgoals").fail("at least one subgoal");
    return P::ok(std::move(out));
  } catch (const error& e) {
    return P::fail(e.what());
  }
}

/// The refiner's choice: one of `candidates` (case-insensitive; the candidate's spelling is returned).
[[nodiscard]] inline Parsed<std::string> parse_skill_choice(const ChatResponse& r,
                                                            std::span<const std::string> candidates) {
  using P = Parsed<std::string>;
  const std::string label = "the refiner's answer";
  auto doc = detail::answer::document(r, label);
  if (!doc) return P::fail(doc.error);
  try {
    const io::detail::node root(*doc.value, "$", label);
    root.require_object();
    const std::string name = root.at("skill").string();
    for (const std::string& c : candidates)
      if (iequals(c, name)) return P::ok(c);
    std::string list;
    for (const std::string& c : candidates) list += (list.empty() ? "\"" : ", \"") + c + "\"";
    root.at("skill").fail("one of the candidates " + list);
  } catch (const error& e) {
    return P::fail(e.what());
  }
  return P::fail("no skill chosen");
}

/// IPBP's tuples (at least one). Point ids are not checked here; the rules name unknown ones.
[[nodiscard]] inline Parsed<std::vector<BimanualTuple>> parse_tuples(const ChatResponse& r) {
  using P = Parsed<std::vector<BimanualTuple>>;
  const std::string label = "the tuple answer";
  auto doc = detail::answer::document(r, label);
  if (!doc) return P::fail(doc.error);
  try {
    const io::detail::node root(*doc.value, "$", label);
    root.require_object();
    const io::detail::node list = root.at("tuples");
    std::vector<BimanualTuple> out = io::tuples_from_json(list);
    if (out.empty()) list.fail("at least one tuple");
    return P::ok(std::move(out));
  } catch (const error& e) {
    return P::fail(e.what());
  }
}

} // namespace bimanual
