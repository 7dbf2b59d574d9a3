#pragma once
/// @file
/// `OracleModel`: a `ModelClient` that answers the planning pipeline's three questions (goal plan, skill
/// choice, tuples; docs/fault_model.md and the pipeline's wire contract) correctly, from the optimal plan of the
/// exact planner. For tests and benchmarks: it needs no network, and wrapped in `FaultInjectingModel` it is the
/// ground truth that simulated faults corrupt. A request it does not understand is a `bimanual::error`, never a
/// guess. Token usage is an estimate (ceil(characters / 4) of prompt and answer), not a tokenizer's count.

#include <bimanual/core/plan.hpp>
#include <bimanual/core/primitive.hpp>
#include <bimanual/core/scene.hpp>
#include <bimanual/error.hpp>
#include <bimanual/eval/detail/prompt_text.hpp>
#include <bimanual/model/concepts.hpp>
#include <bimanual/navigation/straight_line.hpp>
#include <bimanual/world/search.hpp>
#include <bimanual/world/simulator.hpp>
#include <bimanual/world/truth.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace bimanual {

/// How `OracleModel` computes its plan.
struct OracleOptions {
  const SkillChooser* skills = nullptr; ///< names the subgoals' skills from a skill library (null: the planner's texts)
  SearchOptions search;                 ///< the exact planner's options
};

/// A model that answers every stage of the planning pipeline correctly from one plan (by default the exact
/// planner's optimal plan). Answers are the contract's JSON shapes; `finish_reason` is "stop", `model` is
/// "oracle", and usage counts ceil(characters / 4) of prompt and answer: an estimate, not a tokenizer.
class OracleModel {
 public:
  /// The oracle of `task` (an instruction or alias of `truth`) on `scene`, planned once by the exact planner
  /// walking with `nav`. Throws `bimanual::error` when the task is unknown or the planner proves no plan or runs
  /// out of budget without one.
  template <class Nav = StraightLineNavigator>
  OracleModel(const Scene& scene, const WorldTruth& truth, std::string_view task, const Nav& nav = Nav{},
              const OracleOptions& options = {})
      : plan_(compute_plan(scene, truth, task, nav, options)) {}

  /// The oracle of an already computed plan.
  explicit OracleModel(Plan plan) : plan_(std::move(plan)) {}

  /// The plan the answers come from.
  [[nodiscard]] const Plan& plan() const noexcept { return plan_; }
  /// Requests answered so far.
  [[nodiscard]] std::size_t calls() const noexcept { return calls_; }

  /// Answers one request of the pipeline. Throws `bimanual::error` naming what it did not understand.
  [[nodiscard]] ChatResponse chat(const ChatRequest& request) {
    const eval_detail::stage st = eval_detail::stage_of(request);
    if (st == eval_detail::stage::unknown)
      throw error("oracle model: the request's schema " +
                  (request.schema ? "\"" + request.schema->name + "\"" : std::string("(none)")) +
                  " names no stage of the planning pipeline (expected bimanual_goal_plan, bimanual_skill_choice or "
                  "bimanual_tuples)");
    const auto at = eval_detail::stage_message(request);
    if (!at) throw error("oracle model: no message starts with \"Stage: \"");
    const std::string text = request.messages[*at].text();
    const std::string stage_text = eval_detail::line_value(text, "Stage: ").value_or("");
    if (stage_text != eval_detail::stage_line(st))
      throw error("oracle model: the schema " + request.schema->name + " asks for stage \"" +
                  std::string(eval_detail::stage_line(st)) + "\" but the stage message says \"" + stage_text + "\"");
    const bool repair = *at + 1 < request.messages.size();

    nlohmann::ordered_json answer;
    switch (st) {
      case eval_detail::stage::goal_plan: answer = goal_plan(); break;
      case eval_detail::stage::skill_choice: answer = skill_choice(text, repair); break;
      case eval_detail::stage::tuples: answer = tuples(text, repair); break;
      case eval_detail::stage::unknown: break;
    }
    ChatResponse out = eval_detail::fixture_response(answer.dump(), request, "oracle", ++calls_);
    out.usage.cached_tokens = cached_tokens(request);
    return out;
  }

  /// The smallest prompt (estimated tokens) whose prefix the simulated prompt cache serves.
  static constexpr std::int64_t cache_min_tokens = 1024;
  /// The simulated cache serves whole blocks of this many tokens.
  static constexpr std::int64_t cache_block_tokens = 128;
  /// The simulated cache remembers this many recent prompts (a plan makes far fewer calls).
  static constexpr std::size_t cache_history = 64;

  /// The consecutive plan subgoals [first, last] a merged subgoal's goal text names: goals joined with " and ".
  struct Members {
    std::size_t first = 0; ///< the first member
    std::size_t last = 0;  ///< the last member (inclusive)
  };

  /// Every run of consecutive plan subgoals whose goals, joined with " and ", are `goal`.
  [[nodiscard]] std::vector<Members> runs_named(std::string_view goal) const {
    std::vector<Members> out;
    const auto& sg = plan_.subgoals;
    for (std::size_t i = 0; i < sg.size(); ++i) {
      std::string joined;
      for (std::size_t j = i; j < sg.size(); ++j) {
        if (j > i) joined += " and ";
        joined += sg[j].goal;
        if (joined.size() > goal.size()) break;
        if (joined == goal) out.push_back({i, j});
      }
    }
    return out;
  }

 private:
  /// A simulated server prompt cache, shaped like OpenAI's: a prompt of at least `cache_min_tokens` has the
  /// longest prefix it shares with one of the last `cache_history` prompts served from cache, in whole
  /// `cache_block_tokens` blocks.
  /// It measures how well the prompts put their stable part first; it is not a real server's count.
  [[nodiscard]] std::int64_t cached_tokens(const ChatRequest& request) {
    std::string text;
    for (const Message& m : request.messages) {
      text += to_string(m.role);
      text += '\n';
      text += m.text();
      text += '\n';
    }
    std::size_t shared = 0;
    for (const std::string& earlier : seen_) {
      const std::size_t n = std::min(earlier.size(), text.size());
      std::size_t k = 0;
      while (k < n && earlier[k] == text[k]) ++k;
      shared = std::max(shared, k);
    }
    seen_.push_back(std::move(text));
    if (seen_.size() > cache_history) seen_.erase(seen_.begin());  // bounded, like a server's cache
    const std::int64_t prompt = eval_detail::estimate_prompt_tokens(request);
    if (prompt < cache_min_tokens) return 0;
    const std::int64_t tokens = static_cast<std::int64_t>(shared / 4);
    return tokens / cache_block_tokens * cache_block_tokens;
  }

  template <class Nav>
  [[nodiscard]] static Plan compute_plan(const Scene& scene, const WorldTruth& truth, std::string_view task,
                                         const Nav& nav, const OracleOptions& options) {
    SymbolicSimulator sim(scene, truth);
    const WorldTask* t = sim.truth().find_task(task);
    if (!t)
      throw error("oracle model: no task \"" + std::string(task) + "\" in scene " + scene.name +
                  " (its tasks: " + truth.task_list() + ")");
    SearchResult r = search_plan(sim, *t, nav, options.search);
    if (!r.plan) throw error("oracle model: the exact planner has no plan for \"" + t->instruction + "\": " + r.message);
    if (options.skills) choose_skills(r, *options.skills);
    return std::move(*r.plan);
  }

  [[nodiscard]] nlohmann::ordered_json goal_plan() {
    next_[0] = next_[1] = 0;
    remembered_.clear();
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (const Subgoal& s : plan_.subgoals) {
      nlohmann::ordered_json j;
      j["object_point"] = s.object_point;
      j["goal"] = s.goal;
      j["skill"] = s.skill;
      list.push_back(std::move(j));
    }
    nlohmann::ordered_json out;
    out["subgoals"] = std::move(list);
    return out;
  }

  /// The plan subgoals the stage message's "Subgoal:" (and "Object point:") lines name. `which` is 0 for the
  /// skill choice, 1 for the tuples: each keeps its own place in the plan for repeated goals.
  [[nodiscard]] Members members(const std::string& text, bool repair, int which) {
    const auto goal = eval_detail::line_value(text, "Subgoal: ");
    if (!goal) throw error("oracle model: the stage message has no \"Subgoal: \" line");
    std::vector<Members> runs = runs_named(*goal);
    if (runs.empty())
      throw error("oracle model: the subgoal \"" + *goal + "\" is no plan subgoal nor a run of them joined with \" and \"");
    const std::string key = std::to_string(which) + '\n' + text;
    if (repair)
      if (const auto it = remembered_.find(key); it != remembered_.end()) return it->second;
    if (runs.size() > 1) {
      std::optional<point_id> anchor;
      if (const auto op = eval_detail::line_value(text, "Object point: ")) anchor = eval_detail::bracket_id(*op);
      if (anchor) {
        std::vector<Members> at;
        for (const Members& m : runs)
          for (std::size_t k = m.first; k <= m.last; ++k)
            if (plan_.subgoals[k].object_point == *anchor) {
              at.push_back(m);
              break;
            }
        if (!at.empty()) runs = std::move(at);
      }
    }
    Members chosen = runs.front();
    for (const Members& m : runs)
      if (m.first >= next_[which]) {
        chosen = m;
        break;
      }
    next_[which] = chosen.last + 1;
    remembered_[key] = chosen;
    return chosen;
  }

  [[nodiscard]] nlohmann::ordered_json skill_choice(const std::string& text, bool repair) {
    const std::vector<std::string> entries = eval_detail::candidates(text);
    if (entries.empty()) throw error("oracle model: the skill choice prompt lists no \"Candidates:\"");
    const Members m = members(text, repair, 0);
    std::string choice = eval_detail::candidate_name(entries.front());
    bool found = false;
    for (std::size_t k = m.first; k <= m.last && !found; ++k) {
      const std::string& skill = plan_.subgoals[k].skill;
      for (const std::string& e : entries) {
        const std::string name = eval_detail::candidate_name(e);
        // A skill name may itself hold ": "; compare the entry's start too.
        if (iequals(name, skill) ||
            (eval_detail::istarts_with(e, skill) && (e.size() == skill.size() || e.compare(skill.size(), 2, ": ") == 0))) {
          choice = e.substr(0, skill.size());
          found = true;
          break;
        }
      }
    }
    nlohmann::ordered_json out;
    out["skill"] = choice;
    return out;
  }

  [[nodiscard]] static nlohmann::ordered_json hand_json(const HandAction& a) {
    nlohmann::ordered_json j;
    j["action"] = std::string(to_string(a.action));
    if (a.action == Primitive::idle || !a.point) j["point"] = nullptr;
    else j["point"] = *a.point;
    j["reason"] = a.reason.empty() ? std::string(a.action == Primitive::idle ? "nothing to do" : "as planned") : a.reason;
    return j;
  }

  [[nodiscard]] nlohmann::ordered_json tuples(const std::string& text, bool repair) {
    const Members m = members(text, repair, 1);
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (std::size_t k = m.first; k <= m.last; ++k)
      for (const BimanualTuple& t : plan_.subgoals[k].tuples) {
        nlohmann::ordered_json j;
        j["right"] = hand_json(t.right);
        j["left"] = hand_json(t.left);
        list.push_back(std::move(j));
      }
    nlohmann::ordered_json out;
    out["tuples"] = std::move(list);
    return out;
  }

  Plan plan_;
  std::size_t calls_ = 0;
  std::vector<std::string> seen_; // the last prompts, for the simulated prompt cache
  std::size_t next_[2] = {0, 0};          // per stage (skill choice, tuples): the first subgoal not answered yet
  std::map<std::string, Members> remembered_; // stage message -> the members answered, for repairs
};

static_assert(ModelClient<OracleModel>);

} // namespace bimanual
