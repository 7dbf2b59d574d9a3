#pragma once
/// @file
/// The text a model sees for each sampled point, and d_concat.

#include <bimanual/core/sampling.hpp>
#include <bimanual/core/scene.hpp>

#include <string>
#include <vector>

namespace bimanual {

/// Joins `items` with `sep`.
[[nodiscard]] inline std::string join(const std::vector<std::string>& items, std::string_view sep) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i) out += sep;
    out += items[i];
  }
  return out;
}

/// The affordances as "grasp, pull" ("none" when empty).
[[nodiscard]] inline std::string describe(PrimitiveSet s) {
  std::string out;
  s.for_each([&](Primitive p) {
    if (!out.empty()) out += ", ";
    out += to_string(p);
  });
  return out.empty() ? "none" : out;
}

/// One point's descriptor line:
/// "[31] Object = lunch_box, Part = body, Visible = small item, on shelf, Affordance = grasp, Zone = right, Siblings = [32, 33]".
/// Visible lists the visual attributes followed by the planning status text.
[[nodiscard]] inline std::string describe(const Scene& scene, const SampledPoint& s) {
  const Descriptor& d = s.point->descriptor;
  std::vector<std::string> visible = d.attributes;
  visible.insert(visible.end(), d.status.begin(), d.status.end());
  std::vector<std::string> sib;
  for (point_id id : siblings(scene, *s.point)) sib.push_back(std::to_string(id));
  std::string line = "[" + std::to_string(s.point->id) + "] Object = " + d.object + ", Part = " + d.part +
                     ", Visible = " + (visible.empty() ? std::string("nothing notable") : join(visible, ", ")) +
                     ", Affordance = " + describe(d.affordances) + ", Zone = " + std::string(to_string(s.zone)) +
                     ", Siblings = [" + join(sib, ", ") + "]";
  return line;
}

/// d_concat^(t): the descriptor lines of every sampled point, one per line, in sample order.
[[nodiscard]] inline std::string d_concat(const Scene& scene, const std::vector<SampledPoint>& sample) {
  std::string out;
  for (const auto& s : sample) {
    out += describe(scene, s);
    out += '\n';
  }
  return out;
}

} // namespace bimanual
