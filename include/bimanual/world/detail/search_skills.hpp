#pragma once
/// @file
/// Naming a planned subgoal's skill b_t: the closest canonical skill of a skill library, by the offline
/// embedder over a short description of the subgoal's tuples in the words skills are named with, with a bonus
/// for the skill whose coordination is the subgoal's (docs/planner.md, "Skill names").

#include <bimanual/core/hand.hpp>
#include <bimanual/skills/embedder.hpp>
#include <bimanual/skills/index.hpp>
#include <bimanual/skills/library.hpp>
#include <bimanual/skills/skill.hpp>

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace bimanual {

/// What a planned subgoal does, in the terms skills are described in.
struct SubgoalSketch {
  std::string description;                              ///< verb phrases of its actions, e.g. "pull the microwave handle, put the lunch box in the microwave"
  Coordination coordination = Coordination::unimanual;  ///< how the hands work together in it
  HandPreconditions hands;                              ///< free / holding for each hand when it starts
};

/// Chooses canonical skill names for planned subgoals from a skill library, with embedder `E`.
template <class E = HashingEmbedder>
class BasicSkillChooser {
  static_assert(check_embedder<E>());

 public:
  /// A chooser over `library` (copied), embedding with `embedder`.
  explicit BasicSkillChooser(SkillLibrary library, E embedder = E{})
      : library_(std::move(library)), index_(library_, std::move(embedder)) {}

  /// The library's skill closest to `sketch`: the highest cosine similarity between the description and the
  /// skill's name and aliases, plus `coordination_bonus` when the skill's coordination is the subgoal's. Equal
  /// scores keep library order. Empty when the library is empty.
  [[nodiscard]] std::string choose(const SubgoalSketch& sketch) const {
    if (library_.empty()) return {};
    const std::vector<SkillMatch> ranked = index_.top_k(sketch.description, index_.size());
    const SkillMatch* best = nullptr;
    float best_score = 0.f;
    for (const SkillMatch& m : ranked) {
      const float score = m.score + (library_[m.index].coordination == sketch.coordination ? coordination_bonus : 0.f);
      if (!best || score > best_score || (score == best_score && m.index < best->index)) {
        best = &m;
        best_score = score;
      }
    }
    return best->name;
  }

  /// What a matching coordination adds to the cosine similarity.
  static constexpr float coordination_bonus = 0.15f;

  /// The library chosen from.
  [[nodiscard]] const SkillLibrary& library() const noexcept { return library_; }

 private:
  SkillLibrary library_;
  BasicSkillIndex<E> index_;
};

/// The chooser with the built-in offline embedder.
using SkillChooser = BasicSkillChooser<>;

} // namespace bimanual
