#pragma once
/// @file
/// A plan Pi = {T_1..T_k}: subgoals at object points, each with its tuples.

#include <bimanual/core/ids.hpp>
#include <bimanual/core/tuple.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace bimanual {

/// One visited object point o_t with its subgoal g_t, skill b_t and tuples T_t.
struct Subgoal {
  point_id object_point = 0;         ///< o_t
  std::string goal;                  ///< g_t, free-form
  std::string skill;                 ///< b_t, a canonical skill name
  std::vector<BimanualTuple> tuples; ///< T_t
};

/// A whole plan for one task in one scene.
struct Plan {
  std::string scene;             ///< the scene's name
  std::string task;              ///< the task text
  std::vector<Subgoal> subgoals; ///< in visiting order

  /// Op.: the number of tuples over all subgoals.
  [[nodiscard]] std::size_t operations() const noexcept {
    std::size_t n = 0;
    for (const auto& s : subgoals) n += s.tuples.size();
    return n;
  }
};

} // namespace bimanual
