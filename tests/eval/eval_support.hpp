// Shared by the eval tests: the questions the model-driven planner asks about the example tasks, built with the
// planner's own prompt builders (planning/prompts.hpp) from the state it sees: the goal plan with the adjacency
// description, the skill choice over the candidates retrieved from the shipped library, and the tuples question
// with the scene as the world has it after the plan so far, sampled at the subgoal's stance.
#pragma once

#include <bimanual/core.hpp>
#include <bimanual/graph/adjacency.hpp>
#include <bimanual/graph/describe.hpp>
#include <bimanual/model/concepts.hpp>
#include <bimanual/planning/check.hpp>
#include <bimanual/planning/planner.hpp>
#include <bimanual/planning/prompts.hpp>
#include <bimanual/skills/index.hpp>
#include <bimanual/world/search.hpp>
#include <bimanual/world/simulator.hpp>

#include "support/example_scenes.hpp"

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace eval_test {

using namespace bimanual;
using bimanual::test::example_scene;
using bimanual::test::example_skills;
using bimanual::test::example_task;
using bimanual::test::example_tasks;
using bimanual::test::load_example_scene;

/// The shipped library's skill chooser (names a plan's subgoals' skills), built once.
inline const SkillChooser& chooser() {
  static const SkillChooser c(example_skills());
  return c;
}

/// The shipped library's retrieval index, as the planner builds it (the hashing embedder), built once.
inline const SkillIndex& skill_index() {
  static const SkillIndex index(example_skills(), HashingEmbedder{});
  return index;
}

/// The prototypes of the `k` skills retrieved for `text`, best first, as the planner retrieves them.
inline std::vector<const SkillPrototype*> retrieved(std::string_view text, std::size_t k) {
  std::vector<const SkillPrototype*> out;
  for (const SkillMatch& m : skill_index().top_k(text, k))
    if (const SkillPrototype* p = example_skills().find(m.name)) out.push_back(p);
  return out;
}

/// The names of `prototypes`, in order.
inline std::vector<std::string> names_of(const std::vector<const SkillPrototype*>& prototypes) {
  std::vector<std::string> out;
  for (const SkillPrototype* p : prototypes) out.push_back(p->name);
  return out;
}

/// The exact planner's plan of `task`, its skills named from the shipped library.
inline Plan exact_plan(const example_scene& s, std::string_view task) {
  SymbolicSimulator sim(s.scene, s.truth);
  SearchResult r = search_plan(sim, *sim.truth().find_task(task), s.nav);
  if (!r.plan) throw error("no exact plan for \"" + std::string(task) + "\": " + r.message);
  choose_skills(r, chooser());
  return *r.plan;
}

/// The planner's goal plan question of `task` (adjacency and prompt as `options` say).
inline ChatRequest goal_plan_ask(const Scene& scene, std::string_view task, const PlannerOptions& options = {}) {
  const adjacency_graph graph(scene.object_points, options.adjacency_threshold);
  return goal_plan_request(scene, task, describe(graph, scene.object_points), initial_hand_state(scene),
                           options.prompt);
}

/// The planner's skill choice question of one (merged) subgoal among `candidates`.
inline ChatRequest skill_choice_ask(const Scene& scene, std::string_view task, std::string_view goal,
                                    std::string_view abstract_skill, point_id anchor,
                                    const std::vector<const SkillPrototype*>& candidates) {
  const SubgoalPrompt sp{task, goal, abstract_skill, scene.find_object_point(anchor)};
  return skill_choice_request(scene, sp, candidates);
}

/// The planner's tuples question of `goal` at object point `anchor` after the subgoals of `done`: the scene as
/// the world has it then (positions and changed values), with the core update's status text, sampled at the
/// anchor's stance with the hands as they are; the top two prototypes of `skill` as examples.
inline ChatRequest tuples_ask(const example_scene& s, const Plan& done, std::string_view task, std::string_view goal,
                              point_id anchor, std::string_view skill, const PromptOptions& options = {}) {
  PlanWalk walk(s.scene);
  for (const Subgoal& sg : done.subgoals) (void)walk.step(sg);
  SymbolicSimulator sim(s.scene, s.truth);
  const SimulationReport so_far = sim.run(done, nullptr);
  const WorldState& state = so_far.final_state;
  Scene now = sim.scene_in(state);
  for (std::size_t k = 0; k < now.interaction_points.size() && k < walk.scene().interaction_points.size(); ++k)
    for (const std::string& text : walk.scene().interaction_points[k].descriptor.status)
      now.interaction_points[k].descriptor.status.push_back(text);
  const WorldTruth& w = sim.truth();
  for (const ValueChange& c : state.changed_values())
    for (auto i : w.object(c.object).points)
      now.interaction_points[i].descriptor.status.push_back(
          w.key_name(c.key) + ": " + (c.value == none_value ? std::string("none") : w.value_name(c.value)));
  const ObjectPoint* op = s.scene.find_object_point(anchor);
  const Pose stance = op ? stance_at(*op, s.scene.agent, s.scene.body) : s.scene.agent;
  const std::vector<SampledPoint> sample = sample_points(now, state.hands(), stance);
  const StanceView view{&now, &state.hands(), &sample};
  const std::vector<const SkillPrototype*> prototypes = retrieved(skill, 2);
  return tuples_request(s.scene, SubgoalPrompt{task, goal, skill, op}, view, prototypes, options);
}

/// One tuples question per plan subgoal, each with the world as it is before it.
struct subgoal_question {
  std::size_t subgoal = 0; ///< the plan subgoal asked about
  ChatRequest request;     ///< the question
};

/// The tuples questions of every subgoal of `plan`, in order.
inline std::vector<subgoal_question> tuples_requests(const example_scene& s, const Plan& plan) {
  std::vector<subgoal_question> out;
  Plan done;
  done.scene = plan.scene;
  done.task = plan.task;
  for (std::size_t i = 0; i < plan.subgoals.size(); ++i) {
    const Subgoal& sg = plan.subgoals[i];
    out.push_back({i, tuples_ask(s, done, plan.task, sg.goal, sg.object_point, sg.skill)});
    done.subgoals.push_back(sg);
  }
  return out;
}

/// The codes of a report's violations.
inline std::vector<ViolationCode> codes(const SimulationReport& r) {
  std::vector<ViolationCode> out;
  for (const Violation& v : r.violations) out.push_back(v.code);
  return out;
}

} // namespace eval_test
