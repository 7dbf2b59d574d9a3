#pragma once
/// @file
/// Plan files ("format": "bimanual-plan/1"): load, validate, save. docs/formats.md lists every field.
/// A plan is checked for form only: ids the scene lacks and actions that break the rules still load,
/// so that the checker (planning/rules) can report them as violations.

#include <bimanual/core/plan.hpp>
#include <bimanual/error.hpp>
#include <bimanual/io/detail/reader.hpp>
#include <bimanual/io/json.hpp>

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>

namespace bimanual::io {

/// The format tag every plan file carries.
inline constexpr std::string_view plan_format = "bimanual-plan/1";

namespace detail {

/// The plan as JSON in either key ordering, "operations" included.
template <class Json>
[[nodiscard]] Json basic_plan_to_json(const Plan& p) {
  Json j = Json::object();
  j["format"] = std::string(plan_format);
  j["scene"] = p.scene;
  j["task"] = p.task;
  Json subgoals = Json::array();
  for (const auto& s : p.subgoals) subgoals.push_back(subgoal_to_json<Json>(s));
  j["subgoals"] = std::move(subgoals);
  j["operations"] = p.operations();
  return j;
}

} // namespace detail

/// Validates and converts a parsed plan document. Unknown fields are ignored. When "operations" is
/// present it must equal the number of tuples over all subgoals. Throws parse_error.
[[nodiscard]] inline Plan plan_from_json(const detail::node& root) {
  detail::require_format(root, plan_format);
  Plan p;
  p.scene = optional_string(root, "scene");
  p.task = optional_string(root, "task");
  const detail::node subgoals = root.at("subgoals");
  p.subgoals.reserve(subgoals.size());
  subgoals.each([&](const detail::node& n) { p.subgoals.push_back(subgoal_from_json(n)); });
  if (const auto ops = root.find("operations")) {
    const nlohmann::json& v = ops->json();
    const bool is_count = v.is_number_unsigned() || (v.is_number_integer() && v.get<std::int64_t>() >= 0);
    if (!is_count) ops->fail("a count of tuples (an integer of at least 0)");
    const std::size_t count = p.operations();
    if (v.get<std::uint64_t>() != count)
      ops->fail("the number of tuples over all subgoals, " + std::to_string(count));
  }
  return p;
}

/// Parses and validates plan text; `source_label` (a path or a label) is the "file" of every error.
[[nodiscard]] inline Plan parse_plan(std::string_view json_text, const std::string& source_label) {
  const nlohmann::json j = detail::parse_document(json_text, source_label);
  return plan_from_json(detail::node(j, "$", source_label));
}

/// Reads and validates the plan file at `path`. Throws file_error or parse_error.
[[nodiscard]] inline Plan load_plan(const std::string& path) { return parse_plan(detail::read_text_file(path), path); }

/// The plan as a JSON document, "operations" (the number of tuples) included.
[[nodiscard]] inline nlohmann::json plan_to_json(const Plan& p) { return detail::basic_plan_to_json<nlohmann::json>(p); }

/// The plan as a JSON document whose keys keep the documented order (format first), as saved.
[[nodiscard]] inline nlohmann::ordered_json plan_to_ordered_json(const Plan& p) {
  return detail::basic_plan_to_json<nlohmann::ordered_json>(p);
}

/// Writes the plan to `path` (2-space indent, trailing newline) through a temporary file renamed into place.
inline void save_plan(const std::string& path, const Plan& p) {
  detail::write_text_file_atomically(path, detail::dump_document(plan_to_ordered_json(p), path));
}

} // namespace bimanual::io
