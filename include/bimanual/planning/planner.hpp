#pragma once
/// @file
/// The model-driven planner: the paper's BSP + IPBP pipeline with Skill RAG, every answer checked by
/// the rules (and by the world when the scene has world truth) and sent back for repair when it
/// breaks one. goal planner -> merge rule and continuity -> top-k retrieval -> refiner -> for each
/// subgoal: walk (Navigator), P^(t) with zones, top-2 prototypes, IPBP -> rules -> repair ->
/// deterministic update. A plan that still breaks a rule after the last repair is a failure naming
/// the violations, never a returned plan. See docs/pipeline.md.
#include <bimanual/core/hand_state.hpp>
#include <bimanual/core/plan.hpp>
#include <bimanual/core/sampling.hpp>
#include <bimanual/core/scene.hpp>
#include <bimanual/graph/adjacency.hpp>
#include <bimanual/graph/describe.hpp>
#include <bimanual/model/concepts.hpp>
#include <bimanual/navigation/concepts.hpp>
#include <bimanual/navigation/scene_navigator.hpp>
#include <bimanual/planning/answers.hpp>
#include <bimanual/planning/check.hpp>
#include <bimanual/planning/prompts.hpp>
#include <bimanual/planning/stance_reach.hpp>
#include <bimanual/planning/subgoals.hpp>
#include <bimanual/planning/trace.hpp>
#include <bimanual/skills/embedder.hpp>
#include <bimanual/skills/index.hpp>
#include <bimanual/skills/library.hpp>
#include <bimanual/world/simulator.hpp>
#include <bimanual/world/truth.hpp>

#include <algorithm>
#include <cstddef>
#include <exception>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace bimanual {

/// Options of the model-driven planner, the paper's ablation switches among them.
struct PlannerOptions {
  bool merging = true;               ///< false: "w/o BSP" (no adjacency in the prompt, no merge rule, no continuity)
  bool skill_rag = true;             ///< false: "w/o Skill RAG" (no retrieval: no refiner call, no prototypes)
  bool repair = true;                ///< false: "w/o repair" (the first rejected answer ends the run)
  unsigned max_repairs = 5;          ///< repairs per stage and subgoal before giving up
  std::size_t skill_candidates = 10; ///< canonical skills the refiner chooses from
  std::size_t prototypes = 2;        ///< prototypes shown to IPBP as few-shot examples
  double adjacency_threshold = 1.5;  ///< metres within which object points are adjacent
  bool use_world = true;             ///< verify with the world truth (preconditions, effects, goal) when given
  PromptOptions prompt;              ///< prompt content ("w/o VPG": prompt.vpg_descriptors = false) and sampling
};

/// Why a planning run produced no plan.
enum class PlanFailure : unsigned char {
  none,               ///< a plan was produced
  model_unavailable,  ///< a model call failed (transport, HTTP status, exhausted retries)
  goal_plan_unusable, ///< the goal planner's answer stayed unusable after the last repair
  unreachable,        ///< the agent cannot walk to a subgoal's object point
  tuples_rejected,    ///< a subgoal's tuples still broke a rule after the last repair
  goal_unmet,         ///< every tuple is valid but the world's goal does not hold at the end
};

/// The failure's name ("none", "model_unavailable", ...).
[[nodiscard]] constexpr std::string_view to_string(PlanFailure f) noexcept {
  switch (f) {
    case PlanFailure::none: return "none";
    case PlanFailure::model_unavailable: return "model_unavailable";
    case PlanFailure::goal_plan_unusable: return "goal_plan_unusable";
    case PlanFailure::unreachable: return "unreachable";
    case PlanFailure::tuples_rejected: return "tuples_rejected";
    case PlanFailure::goal_unmet: return "goal_unmet";
  }
  return "none";
}

/// The outcome of one planning run.
struct PlannerResult {
  std::optional<Plan> plan;                  ///< the verified plan; none on failure
  PlanFailure failure = PlanFailure::none;   ///< why there is no plan
  std::string message;                       ///< one sentence: what was planned, or why not
  std::vector<Violation> violations;         ///< the violations left when the run failed on them
  std::optional<std::size_t> failed_subgoal; ///< the merged subgoal the run failed at, if any
  std::vector<SubgoalTriplet> triplets;      ///< the goal planner's accepted answer
  MergeResult merge;                         ///< what the merge rule made of it
  bool goal_judged = false;                  ///< true when the world judged the task's goal
  double path_length = 0.0;                  ///< metres walked from the start to the last stance
  PlanTrace trace;                           ///< every model call
  /// True when a plan was produced.
  [[nodiscard]] bool ok() const noexcept { return plan.has_value(); }
};

/// The model-driven planner over a `Model` (a `ModelClient`; a reference type borrows it), an
/// `Embedder` for Skill RAG and a `Navigator` for walking. `plan()` is not reentrant on one object.
template <class Model, class Embedder = HashingEmbedder, class Navigator = SceneNavigator>
class basic_planner {
  static_assert(require_model_client<std::remove_reference_t<Model>>());
  static_assert(check_embedder<Embedder>());
  static_assert(detail::check_navigator<Navigator>());

 public:
  /// A planner asking `model`, retrieving from `library` with `embedder`, walking with `navigator`.
  basic_planner(Model model, SkillLibrary library, Embedder embedder, Navigator navigator,
                PlannerOptions options = {})
      : model_(static_cast<Model&&>(model)), library_(std::move(library)),
        index_(library_, std::move(embedder)), navigator_(std::move(navigator)), options_(std::move(options)) {}

  /// The options.
  [[nodiscard]] const PlannerOptions& options() const noexcept { return options_; }
  /// The options (mutable, e.g. to switch an ablation between runs).
  [[nodiscard]] PlannerOptions& options() noexcept { return options_; }
  /// The model client.
  [[nodiscard]] std::remove_reference_t<Model>& model() noexcept { return model_; }
  /// The skill library.
  [[nodiscard]] const SkillLibrary& library() const noexcept { return library_; }

  /// Plans `task` in `scene`. With `truth` (and `options().use_world`), every answer is also run
  /// through the symbolic simulator and the task's goal is judged at the end.
  [[nodiscard]] PlannerResult plan(const Scene& scene, std::string_view task, const WorldTruth* truth = nullptr) {
    run r(*this, scene, task, truth);
    return r.go();
  }

 private:
  /// One planning run: its verifier, its result and the plan built so far.
  class run {
   public:
    run(basic_planner& p, const Scene& scene, std::string_view task, const WorldTruth* truth)
        : p_(p), scene_(scene), task_(task) {
      if (truth && p.options_.use_world) {
        sim_.emplace(scene, *truth);
        world_task_ = sim_->truth().find_task(task);
      }
      plan_.scene = scene.name;
      plan_.task = std::string(task);
    }

    PlannerResult go() {
      // A valid plan that misses the world's goal sends the goal plan back (a bounded number of times).
      for (unsigned round = 0;; ++round) {
        if (!goal_plan(round)) return std::move(res_);
        merge();
        Pose pose = scene_.agent;
        for (std::size_t i = 0; i < res_.merge.subgoals.size(); ++i)
          if (!subgoal(i, pose)) return std::move(res_);
        finish();
        if (res_.failure != PlanFailure::goal_unmet || round >= repairs_allowed()) return std::move(res_);
        goal_problem_ = "The subgoals gave valid tuples, but the plan does not reach the task's goal: " +
                        res_.message + "\nPlan the subgoals again so that the goal holds at the end.";
        plan_.subgoals.clear();
        res_.failure = PlanFailure::none;
        res_.message.clear();
        res_.violations.clear();
        res_.failed_subgoal.reset();
        res_.path_length = 0.0;
      }
    }

   private:
    const PlannerOptions& opt() const noexcept { return p_.options_; }
    unsigned repairs_allowed() const noexcept { return opt().repair ? opt().max_repairs : 0u; }

    void fail(PlanFailure f, std::string message) {
      res_.failure = f;
      res_.message = std::move(message);
    }

    /// Asks `request`, checking each answer with `check` (a Parsed<T>), repairing up to the limit.
    /// Returns the value; on failure sets `failure_kind` to model_unavailable or leaves it none.
    template <class T, class Check>
    std::optional<T> ask(PlanStage stage, std::optional<std::size_t> subgoal, ChatRequest request, Check&& check,
                         std::string& last_problem, bool& transport_failed, unsigned first_repair = 0) {
      transport_failed = false;
      for (unsigned attempt = 0;; ++attempt) {
        ModelCall call;
        call.stage = stage;
        call.subgoal = subgoal;
        call.repair = first_repair + attempt;
        call.request = request;
        ChatResponse answer;
        try {
          answer = p_.model_.chat(request);
        } catch (const std::exception& e) {
          call.failure = e.what();
          res_.trace.calls.push_back(std::move(call));
          last_problem = e.what();
          transport_failed = true;
          return std::nullopt;
        }
        Parsed<T> parsed = check(answer);
        call.response = answer;
        if (parsed) {
          res_.trace.calls.push_back(std::move(call));
          return std::move(parsed.value);
        }
        call.rejection = parsed.error;
        res_.trace.calls.push_back(std::move(call));
        last_problem = parsed.error;
        if (attempt >= repairs_allowed()) return std::nullopt;
        request = repair_request(std::move(request), answer.text, parsed.error);
      }
    }

    /// The goal plan: a first ask (round 0), or the accepted one sent back because its plan missed the goal.
    bool goal_plan(unsigned round) {
      ChatRequest request;
      if (round == 0) {
        graph_.emplace(scene_.object_points, opt().adjacency_threshold);
        const std::string adjacency = opt().merging ? describe(*graph_, scene_.object_points)
                                                    : std::string("(not given: plan one subgoal per object point)\n");
        request = goal_plan_request(scene_, task_, adjacency, initial_hand_state(scene_), opt().prompt);
      } else {
        request = repair_request(goal_request_, goal_answer_, goal_problem_);
      }
      std::string problem;
      bool transport = false;
      auto triplets = ask<std::vector<SubgoalTriplet>>(
          PlanStage::goal_plan, std::nullopt, std::move(request),
          [&](const ChatResponse& r) { return parse_goal_plan(r, scene_); }, problem, transport, round);
      if (triplets) {  // remembered for a later round
        goal_request_ = res_.trace.calls.back().request;
        goal_answer_ = res_.trace.calls.back().response->text;
      }
      if (!triplets) {
        if (transport)
          fail(PlanFailure::model_unavailable, "the goal planner's call failed: " + problem);
        else
          fail(PlanFailure::goal_plan_unusable,
               "the goal planner's answer was still unusable after " + std::to_string(repairs_allowed()) +
                   " repairs: " + problem);
        return false;
      }
      res_.triplets = std::move(*triplets);
      return true;
    }

    void merge() {
      MergeOptions mo;
      mo.merging = opt().merging;
      const HandState h = initial_hand_state(scene_);
      for (Hand hand : {Hand::right, Hand::left})
        if (h.of(hand)) mo.initially_held.push_back(HeldObject{h.of(hand)->object, 1, hand, std::nullopt});
      // Reach as the body samples it: adjacent object points may still be out of each other's reach.
      res_.merge = merge_subgoals(res_.triplets, *graph_, mo, TextDemands{}, StanceReach(scene_));
    }

    /// The canonical skill for merged subgoal `i` (refiner with retrieval), or its abstract skill.
    std::optional<std::string> choose_skill(std::size_t i, const ObjectPoint& o) {
      const MergedSubgoal& m = res_.merge.subgoals[i];
      if (!opt().skill_rag || p_.index_.empty()) return m.skill;
      const auto matches = p_.index_.top_k(m.skill.empty() ? m.goal : m.skill, opt().skill_candidates);
      std::vector<const SkillPrototype*> candidates;
      std::vector<std::string> names;
      for (const SkillMatch& s : matches)
        if (const SkillPrototype* k = p_.library_.find(s.name)) {
          candidates.push_back(k);
          names.push_back(k->name);
        }
      if (candidates.empty()) return m.skill;
      const SubgoalPrompt sp{task_, m.goal, m.skill, &o};
      std::string problem;
      bool transport = false;
      auto choice = ask<std::string>(
          PlanStage::skill_choice, i, skill_choice_request(scene_, sp, candidates, opt().prompt),
          [&](const ChatResponse& r) { return parse_skill_choice(r, names); }, problem, transport);
      if (transport) {
        fail(PlanFailure::model_unavailable, "the refiner's call for subgoal " + std::to_string(i + 1) +
                                                 " failed: " + problem);
        res_.failed_subgoal = i;
        return std::nullopt;
      }
      // An unusable choice falls back to the best retrieved candidate: the skill only guides the examples.
      return choice ? std::move(*choice) : names.front();
    }

    /// The prototypes shown to IPBP for `skill`.
    std::vector<const SkillPrototype*> prototypes_for(const std::string& skill) const {
      std::vector<const SkillPrototype*> out;
      if (!opt().skill_rag || p_.index_.empty() || opt().prototypes == 0) return out;
      for (const SkillMatch& s : p_.index_.top_k(skill, opt().prototypes))
        if (const SkillPrototype* k = p_.library_.find(s.name)) out.push_back(k);
      return out;
    }

    /// The tuples request for subgoal `sg` at `stance`, built from the state after the plan so far.
    ChatRequest tuples_ask(const SubgoalPrompt& sp, const Pose& stance,
                           const std::vector<const SkillPrototype*>& prototypes) {
      PlanWalk walk(scene_);  // the core update: status text ("held by right hand", "placed in ...", "pulled")
      for (const Subgoal& s : plan_.subgoals) (void)walk.step(s);
      if (sim_) {  // the world's positions, with the core's status text and the world's changed states
        const SimulationReport so_far = sim_->run(plan_, nullptr);
        const WorldState& state = so_far.final_state;
        Scene now = sim_->scene_in(state);
        for (std::size_t k = 0; k < now.interaction_points.size() && k < walk.scene().interaction_points.size(); ++k)
          for (const std::string& text : walk.scene().interaction_points[k].descriptor.status)
            now.interaction_points[k].descriptor.status.push_back(text);
        const WorldTruth& w = sim_->truth();
        for (const ValueChange& c : state.changed_values())
          for (auto i : w.object(c.object).points)
            now.interaction_points[i].descriptor.status.push_back(w.key_name(c.key) + ": " +
                                                                  (c.value == none_value ? std::string("none")
                                                                                         : w.value_name(c.value)));
        const std::vector<SampledPoint> sample = sample_points(now, state.hands(), stance);
        const StanceView view{&now, &state.hands(), &sample};
        return tuples_request(scene_, sp, view, prototypes, opt().prompt);
      }
      const std::vector<SampledPoint> sample = sample_points(walk.scene(), walk.hands(), stance);
      const StanceView view{&walk.scene(), &walk.hands(), &sample};
      return tuples_request(scene_, sp, view, prototypes, opt().prompt);
    }

    /// Every violation of `candidate` appended to the plan so far (the plan so far is valid).
    std::vector<Violation> verify(const Subgoal& candidate) {
      Plan trial = plan_;
      trial.subgoals.push_back(candidate);
      std::vector<Violation> v = sim_ ? sim_->run(trial, nullptr).violations : check_plan(scene_, trial);
      return v;
    }

    bool subgoal(std::size_t i, Pose& pose) {
      const MergedSubgoal& m = res_.merge.subgoals[i];
      const ObjectPoint* o = scene_.find_object_point(m.anchor);
      if (!o) {  // parse_goal_plan admits only the scene's object points
        fail(PlanFailure::goal_plan_unusable, "subgoal " + std::to_string(i + 1) + " names object point " +
                                                  std::to_string(m.anchor) + ", which the scene does not have");
        return false;
      }
      const Pose stance = stance_at(*o, scene_.agent, scene_.body);
      const NavigationPath path = p_.navigator_.path(pose, stance.position);
      if (!path.ok()) {
        res_.failed_subgoal = i;
        fail(PlanFailure::unreachable, "the agent cannot walk to object point " + std::to_string(o->id) + " (" +
                                           o->label + "): " + std::string(to_string(path.status)));
        return false;
      }
      res_.path_length += path.length;
      pose = stance;

      auto skill = choose_skill(i, *o);
      if (!skill) return false;
      const auto prototypes = prototypes_for(*skill);
      const SubgoalPrompt sp{task_, m.goal, *skill, o};
      ChatRequest request = tuples_ask(sp, stance, prototypes);

      const std::size_t first = plan_.operations();
      std::vector<Violation> last;
      std::string problem;
      bool transport = false;
      auto tuples = ask<std::vector<BimanualTuple>>(
          PlanStage::tuples, i, std::move(request),
          [&](const ChatResponse& r) -> Parsed<std::vector<BimanualTuple>> {
            auto parsed = parse_tuples(r);
            if (!parsed) {
              last.clear();
              return parsed;
            }
            last = verify(Subgoal{m.anchor, m.goal, *skill, *parsed.value});
            if (last.empty()) return parsed;
            return Parsed<std::vector<BimanualTuple>>::fail("The tuples break these rules:\n" +
                                                            describe_violations(last, first));
          },
          problem, transport);
      if (!tuples) {
        res_.failed_subgoal = i;
        if (transport) {
          fail(PlanFailure::model_unavailable,
               "the tuple call for subgoal " + std::to_string(i + 1) + " failed: " + problem);
        } else {
          res_.violations = last;
          fail(PlanFailure::tuples_rejected, "subgoal " + std::to_string(i + 1) + " (\"" + m.goal +
                                                 "\") was still rejected after " +
                                                 std::to_string(repairs_allowed()) + " repairs: " + problem);
        }
        return false;
      }
      plan_.subgoals.push_back(Subgoal{m.anchor, m.goal, *skill, std::move(*tuples)});
      return true;
    }

    void finish() {
      std::vector<Violation> left;
      if (sim_) {
        const SimulationReport report = sim_->run(plan_, world_task_);
        res_.goal_judged = report.goal_judged;
        left = report.violations;
        if (!left.empty() && report.goal_judged && !report.goal_met &&
            std::all_of(left.begin(), left.end(),
                        [](const Violation& v) { return v.code == ViolationCode::goal_unmet; })) {
          res_.violations = left;
          fail(PlanFailure::goal_unmet, "every tuple is valid, but " + left.front().message);
          return;
        }
      } else {
        left = check_plan(scene_, plan_);
      }
      if (!left.empty()) {  // each subgoal was verified on its own; the whole plan is checked once more
        res_.violations = left;
        fail(PlanFailure::tuples_rejected, "the assembled plan breaks " + std::to_string(left.size()) + " rule(s)");
        return;
      }
      res_.message = "planned " + std::to_string(plan_.subgoals.size()) + " subgoal(s), " +
                     std::to_string(plan_.operations()) + " tuple(s), with " +
                     std::to_string(res_.trace.call_count()) + " model call(s)";
      res_.plan = std::move(plan_);
    }

    basic_planner& p_;
    const Scene& scene_;
    std::string_view task_;
    std::optional<SymbolicSimulator> sim_;
    const WorldTask* world_task_ = nullptr;
    std::optional<adjacency_graph> graph_;
    ChatRequest goal_request_;  // the conversation that gave the accepted goal plan
    std::string goal_answer_;   // its answer
    std::string goal_problem_;  // why it is sent back (a plan that missed the goal)
    Plan plan_;
    PlannerResult res_;
  };

  Model model_;
  SkillLibrary library_;
  BasicSkillIndex<Embedder> index_;
  Navigator navigator_;
  PlannerOptions options_;
};

/// Deduces a planner that borrows an lvalue model client (and owns an rvalue one).
template <class M, class E, class N>
basic_planner(M&&, SkillLibrary, E, N, PlannerOptions = {}) -> basic_planner<M, E, N>;

} // namespace bimanual
