#pragma once
/// @file
/// A plan as a readable text table: subgoal by subgoal (object point id and label, goal, skill), then for each
/// tuple the right and the left hand's action, point, part and reason, and Op. at the end. Plain ASCII, columns
/// aligned over the whole plan. docs/tools.md shows an example.

#include <bimanual/core/hand.hpp>
#include <bimanual/core/plan.hpp>
#include <bimanual/core/points.hpp>
#include <bimanual/core/primitive.hpp>
#include <bimanual/core/scene.hpp>
#include <bimanual/core/tuple.hpp>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

namespace bimanual {

/// What the table's last line says besides Op.
struct PlanTableNotes {
  std::optional<double> path_length;         ///< metres walked ("walk 6.59 m")
  std::optional<std::size_t> nodes_expanded; ///< search effort ("1816 nodes expanded")
  std::optional<bool> proven_optimal;        ///< "proven optimal" / "NOT proven optimal"
};

namespace detail::plan_table {

/// "lunch box" for "lunch_box".
[[nodiscard]] inline std::string spoken(const std::string& s) {
  std::string out = s;
  std::replace(out.begin(), out.end(), '_', ' ');
  return out;
}

/// `s` padded with spaces to `width`.
[[nodiscard]] inline std::string pad(const std::string& s, std::size_t width) {
  return s.size() >= width ? s : s + std::string(width - s.size(), ' ');
}

/// One printed row of a tuple: tuple number (or empty), hand, action, point, part, reason.
using row = std::array<std::string, 6>;

/// The row of hand `h`'s action.
[[nodiscard]] inline row hand_row(const Scene& scene, const HandAction& a, Hand h, std::string number) {
  row r;
  r[0] = std::move(number);
  r[1] = std::string(to_string(h));
  r[2] = std::string(to_string(a.action));
  r[3] = a.point ? std::to_string(*a.point) : "-";
  if (a.point) {
    const InteractionPoint* p = scene.find_interaction_point(*a.point);
    r[4] = p ? spoken(p->descriptor.object) + " " + spoken(p->descriptor.part) : "(unknown point)";
  } else {
    r[4] = "-";
  }
  r[5] = a.reason.empty() ? "-" : a.reason;
  return r;
}

} // namespace detail::plan_table

/// The plan as a text table (ends with a line break). Tuples are numbered from 1 over the whole plan.
[[nodiscard]] inline std::string plan_table(const Plan& plan, const Scene& scene, const PlanTableNotes& notes = {}) {
  namespace pt = detail::plan_table;
  std::string out = "Plan for \"" + plan.task + "\" in " + (scene.label.empty() ? scene.name : scene.label);
  if (!scene.label.empty() && !scene.name.empty() && scene.label != scene.name) out += " (" + scene.name + ")";
  out += "\n";

  const pt::row header{"tuple", "hand", "action", "point", "part", "reason"};
  std::vector<std::vector<pt::row>> rows(plan.subgoals.size());
  std::array<std::size_t, 6> width{};
  for (std::size_t c = 0; c < 6; ++c) width[c] = header[c].size();
  std::size_t number = 0;
  for (std::size_t i = 0; i < plan.subgoals.size(); ++i)
    for (const BimanualTuple& t : plan.subgoals[i].tuples) {
      ++number;
      rows[i].push_back(pt::hand_row(scene, t.right, Hand::right, std::to_string(number)));
      rows[i].push_back(pt::hand_row(scene, t.left, Hand::left, ""));
    }
  for (const auto& sg : rows)
    for (const auto& r : sg)
      for (std::size_t c = 0; c < 5; ++c) width[c] = std::max(width[c], r[c].size());

  if (plan.subgoals.empty()) out += "\n(no subgoal: nothing to do)\n";
  for (std::size_t i = 0; i < plan.subgoals.size(); ++i) {
    const Subgoal& s = plan.subgoals[i];
    const ObjectPoint* o = scene.find_object_point(s.object_point);
    out += "\n" + std::to_string(i + 1) + ". object point " + std::to_string(s.object_point) +
           (o ? " \"" + o->label + "\"" : std::string(" (not in the scene)")) + "\n";
    out += "   goal:  " + (s.goal.empty() ? std::string("-") : s.goal) + "\n";
    out += "   skill: " + (s.skill.empty() ? std::string("-") : s.skill) + "\n";
    const auto line = [&](const pt::row& r) {
      std::string l = "   ";
      for (std::size_t c = 0; c < 5; ++c) l += pt::pad(r[c], width[c]) + "  ";
      l += r[5];
      out += l + "\n";
    };
    line(header);
    for (const auto& r : rows[i]) line(r);
  }

  std::string last = "\nOp. " + std::to_string(plan.operations());
  if (notes.path_length) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.2f", *notes.path_length);
    last += " | walk " + std::string(buf) + " m";
  }
  if (notes.nodes_expanded) last += " | " + std::to_string(*notes.nodes_expanded) + " nodes expanded";
  if (notes.proven_optimal) last += *notes.proven_optimal ? " | proven optimal" : " | NOT proven optimal";
  out += last + "\n";
  return out;
}

} // namespace bimanual
