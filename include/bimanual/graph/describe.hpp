#pragma once
/// @file
/// The adjacency graph as text for a goal planner's prompt: one line per object point with its
/// position and neighbours, then one line per cluster. Deterministic and locale-independent.

#include <bimanual/core/geometry.hpp>
#include <bimanual/core/ids.hpp>
#include <bimanual/core/points.hpp>
#include <bimanual/graph/adjacency.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

namespace bimanual {

/// What the adjacency description contains.
struct adjacency_description_options {
  bool header = true;   ///< a first line naming the threshold and the metric
  bool clusters = true; ///< one "Cluster k: ..." line per cluster after the point lines
  int decimals = 2;     ///< digits after the decimal point in coordinates, clamped to 0..6
};

namespace detail {

/// Appends `v` with `decimals` fixed digits ("2.00"); "-0.00" is written "0.00"; "nan", "inf", "-inf".
inline void append_fixed(std::string& out, double v, int decimals) {
  if (std::isnan(v)) {
    out += "nan";
    return;
  }
  if (std::isinf(v)) {
    out += v < 0 ? "-inf" : "inf";
    return;
  }
  char buf[400]; // 309 integer digits, a sign, a point and 6 decimals fit
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, std::clamp(decimals, 0, 6));
  if (r.ec != std::errc{}) {
    out += "nan";
    return;
  }
  std::string_view text(buf, static_cast<std::size_t>(r.ptr - buf));
  if (text.front() == '-' && text.find_first_not_of("-0.") == std::string_view::npos) text.remove_prefix(1);
  out += text;
}

/// Appends `v` in the shortest form that reads back exactly ("1.5", "0.125").
inline void append_shortest(std::string& out, double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  if (r.ec == std::errc{}) out.append(buf, static_cast<std::size_t>(r.ptr - buf));
}

/// Appends `label` on one line: control characters become spaces; an empty label is "unnamed".
inline void append_label(std::string& out, std::string_view label) {
  if (label.empty()) {
    out += "unnamed";
    return;
  }
  for (char c : label) {
    const auto u = static_cast<unsigned char>(c);
    out += (u < 0x20 || u == 0x7f) ? ' ' : c;
  }
}

} // namespace detail

/// The graph described line by line, with `label(id)` (anything convertible to `std::string_view`)
/// naming each vertex:
/// ```
/// Object points within 1.5 m of each other (3D distance) are adjacent.
/// 3: shelf with lunch boxes at (2.00, 0.00, 4.00); adjacent: 4 (microwave)
/// 4: microwave at (2.50, 1.00, 4.00); adjacent: 3 (shelf with lunch boxes)
/// 7: trash bin at (9.00, 0.00, 1.00); adjacent: none
/// Cluster 1: 3, 4
/// Cluster 2: 7
/// ```
/// Points appear in ascending id order, every line ends with '\n'.
template <class Point, class Label>
  requires requires(const Label& label, point_id id) {
    { label(id) } -> std::convertible_to<std::string_view>;
  }
[[nodiscard]] std::string describe(const basic_adjacency_graph<Point>& graph, const Label& label,
                                   const adjacency_description_options& options = {}) {
  std::string out;
  if (options.header) {
    if (graph.has_valid_threshold()) {
      out += "Object points within ";
      detail::append_shortest(out, graph.threshold());
      out += " m of each other (";
      out += graph.metric() == distance_metric::ground_plane ? "ground-plane distance" : "3D distance";
      out += ") are adjacent.\n";
    } else {
      out += "No object points are adjacent (no valid distance threshold).\n";
    }
  }
  for (point_id id : graph.vertices()) {
    out += std::to_string(id);
    out += ": ";
    detail::append_label(out, std::string_view(label(id)));
    out += " at (";
    const Vec3& p = *graph.find_position(id);
    for (int axis = 0; axis < 3; ++axis) {
      if (axis) out += ", ";
      detail::append_fixed(out, p[axis], options.decimals);
    }
    out += "); adjacent: ";
    const auto n = graph.neighbours(id);
    if (n.empty()) out += "none";
    for (std::size_t k = 0; k < n.size(); ++k) {
      if (k) out += ", ";
      out += std::to_string(n[k]);
      out += " (";
      detail::append_label(out, std::string_view(label(n[k])));
      out += ')';
    }
    out += '\n';
  }
  if (options.clusters) {
    std::size_t number = 0;
    for (const auto cluster : graph.clusters()) {
      out += "Cluster ";
      out += std::to_string(++number);
      out += ": ";
      for (std::size_t k = 0; k < cluster.size(); ++k) {
        if (k) out += ", ";
        out += std::to_string(cluster[k]);
      }
      out += '\n';
    }
  }
  return out;
}

/// The graph of object points described with their labels (see the overload above). Labels come
/// from `points` by id, the first point of an id winning as in the graph; a vertex that `points`
/// lacks, or whose label is empty, is "unnamed".
[[nodiscard]] inline std::string describe(const adjacency_graph& graph, std::span<const ObjectPoint> points,
                                          const adjacency_description_options& options = {}) {
  std::vector<const ObjectPoint*> by_vertex(graph.size(), nullptr);
  for (const ObjectPoint& o : points) {
    const auto i = graph.index_of(o.id);
    if (i && !by_vertex[*i]) by_vertex[*i] = &o;
  }
  const auto label = [&](point_id id) -> std::string_view {
    const auto i = graph.index_of(id);
    return i && by_vertex[*i] ? std::string_view(by_vertex[*i]->label) : std::string_view{};
  };
  return describe(graph, label, options);
}

} // namespace bimanual
