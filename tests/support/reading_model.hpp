#pragma once
/// @file
/// `reading_fixture_model`: a test fixture `ModelClient` that answers the planning pipeline like a model
/// does, from the prompt text only (no scene, no world truth), following a small script per task. The goal
/// plan names object points by a label substring, resolved against the prompt's "Object points:" lines; the
/// skill choice takes the first candidate; the tuples name interaction points by object name and part,
/// resolved against the prompt's "Interaction points:" lines, with the hand chosen by the listed zone. What
/// it cannot find in the prompt is a `bimanual::error` naming it, never a guess. Serve it over HTTP with
/// `support/loopback_model.hpp`.

#include <bimanual/core/hand.hpp>
#include <bimanual/core/primitive.hpp>
#include <bimanual/error.hpp>
#include <bimanual/eval/detail/prompt_text.hpp>
#include <bimanual/model/concepts.hpp>

#include <nlohmann/json.hpp>

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace bimanual::test {

/// One step of a scripted subgoal: one hand acts on one interaction point while the other idles.
struct reading_step {
  std::string object;               ///< the point's "Object = ..." text (exact, ignoring case)
  std::string part;                 ///< the point's "Part = ..." text (exact, ignoring case)
  Primitive action = Primitive::grasp; ///< what the hand does; for put and pour the point is the receiving one
  Hand preferred = Hand::right;     ///< the hand to use when the point's zone allows it
};

/// One subgoal of the script: what the goal planner answers, and the steps the tuples answer holds.
struct reading_subgoal {
  std::string object_point; ///< a substring of exactly one "Object points:" line's label (ignoring case)
  std::string goal;         ///< the goal text answered (and read back from the "Subgoal:" line)
  std::string skill;        ///< the abstract skill answered
  std::vector<reading_step> steps; ///< the tuples, one per step, when this subgoal is asked about
};

/// The script of one task.
struct reading_script {
  std::vector<reading_subgoal> subgoals; ///< in order
  /// When true, the first answer to each tuples question uses every step's preferred hand whatever the
  /// zone (a model's typical zone mistake); repairs then follow the zones.
  bool zone_blind_first_answer = false;
};

/// A fixture model that reads the prompts and answers from a `reading_script` (see the file comment).
class reading_fixture_model {
 public:
  /// The model answering from `script`.
  explicit reading_fixture_model(reading_script script) : script_(std::move(script)) {}

  /// Requests answered so far.
  [[nodiscard]] std::size_t calls() const noexcept { return calls_; }
  /// Tuples answers given on a first ask with a hand the zone does not allow (zone-blind mode only).
  [[nodiscard]] std::size_t zone_mistakes() const noexcept { return zone_mistakes_; }

  /// Answers one request of the planning pipeline. Throws `bimanual::error` naming what it did not find.
  [[nodiscard]] ChatResponse chat(const ChatRequest& request) {
    namespace ed = eval_detail;
    const ed::stage st = ed::stage_of(request);
    if (st == ed::stage::unknown)
      throw error("reading fixture model: the request's schema " +
                  (request.schema ? "\"" + request.schema->name + "\"" : std::string("(none)")) +
                  " names no stage of the planning pipeline");
    const auto at = ed::stage_message(request);
    if (!at) throw error("reading fixture model: no message starts with \"Stage: \"");
    const std::string text = request.messages[*at].text();
    const bool repair = *at + 1 < request.messages.size();
    nlohmann::ordered_json answer;
    switch (st) {
      case ed::stage::goal_plan: answer = goal_plan(text); break;
      case ed::stage::skill_choice: answer = skill_choice(text); break;
      case ed::stage::tuples: answer = tuples(text, repair); break;
      case ed::stage::unknown: break;
    }
    return ed::fixture_response(answer.dump(), request, "reading-fixture", ++calls_);
  }

 private:
  [[nodiscard]] static std::string lower(std::string_view s) {
    std::string out(s);
    for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return out;
  }

  [[nodiscard]] nlohmann::ordered_json goal_plan(const std::string& text) const {
    const std::vector<eval_detail::listed_object_point> listed = eval_detail::object_points(text);
    if (listed.empty()) throw error("reading fixture model: the goal plan prompt lists no \"Object points:\"");
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (const reading_subgoal& s : script_.subgoals) {
      std::vector<const eval_detail::listed_object_point*> found;
      for (const auto& o : listed)
        if (lower(o.text).find(lower(s.object_point)) != std::string::npos) found.push_back(&o);
      if (found.size() != 1) {
        std::string names;
        for (const auto& o : listed) names += (names.empty() ? "" : ", ") + ("[" + std::to_string(o.id) + "] " + o.text);
        throw error("reading fixture model: " + std::string(found.empty() ? "no" : "more than one") +
                    " listed object point has a label containing \"" + s.object_point + "\" (listed: " + names + ")");
      }
      nlohmann::ordered_json j;
      j["object_point"] = found.front()->id;
      j["goal"] = s.goal;
      j["skill"] = s.skill;
      list.push_back(std::move(j));
    }
    nlohmann::ordered_json out;
    out["subgoals"] = std::move(list);
    return out;
  }

  [[nodiscard]] static nlohmann::ordered_json skill_choice(const std::string& text) {
    const std::vector<std::string> entries = eval_detail::candidates(text);
    if (entries.empty()) throw error("reading fixture model: the skill choice prompt lists no \"Candidates:\"");
    nlohmann::ordered_json out;
    out["skill"] = eval_detail::candidate_name(entries.front());
    return out;
  }

  /// The forms a member's goal takes in a merged goal: as written, and (when the merge rule binds it to an
  /// earlier grasp) without its "while holding ..." phrase.
  [[nodiscard]] static std::vector<std::string> goal_forms(const std::string& goal) {
    std::vector<std::string> forms{goal};
    if (const auto at = goal.find(" while holding "); at != std::string::npos)
      forms.emplace_back(eval_detail::trim(std::string_view(goal).substr(0, at)));
    if (goal.starts_with("while holding "))
      if (const auto comma = goal.find(", "); comma != std::string::npos)
        forms.emplace_back(eval_detail::trim(std::string_view(goal).substr(comma + 2)));
    return forms;
  }

  /// True when `rest` is the goals of script subgoals [j, last] joined with " and ", for some `last` (set);
  /// `first` is the run's first member. A subgoal alone keeps its goal as written.
  [[nodiscard]] bool joins(std::string_view rest, std::size_t first, std::size_t j, std::size_t& last) const {
    const auto& sg = script_.subgoals;
    if (j >= sg.size()) return false;
    for (const std::string& form : goal_forms(sg[j].goal)) {
      if (!rest.starts_with(form)) continue;
      const std::string_view after = rest.substr(form.size());
      if (after.empty() && (j > first || form == sg[j].goal)) {
        last = j;
        return true;
      }
      if (after.starts_with(" and ") && joins(after.substr(5), first, j + 1, last)) return true;
    }
    return false;
  }

  /// The script subgoals [first, last] whose goals, joined with " and ", are the prompt's "Subgoal:" line.
  [[nodiscard]] std::pair<std::size_t, std::size_t> members(const std::string& text) const {
    const auto goal = eval_detail::line_value(text, "Subgoal: ");
    if (!goal) throw error("reading fixture model: the tuples prompt has no \"Subgoal: \" line");
    const std::string anchor = lower(eval_detail::line_value(text, "Object point: ").value_or(""));
    std::vector<std::pair<std::size_t, std::size_t>> runs;
    const auto& sg = script_.subgoals;
    for (std::size_t i = 0; i < sg.size(); ++i) {
      std::size_t last = i;
      if (joins(*goal, i, i, last)) runs.emplace_back(i, last);
    }
    if (runs.size() > 1) {  // the same goal text twice: keep the runs whose first member stands at the anchor
      std::vector<std::pair<std::size_t, std::size_t>> at;
      for (const auto& r : runs)
        if (anchor.find(lower(sg[r.first].object_point)) != std::string::npos) at.push_back(r);
      runs = std::move(at);
    }
    if (runs.size() != 1)
      throw error("reading fixture model: " + std::string(runs.empty() ? "no" : "more than one") +
                  " run of scripted subgoals has the goal \"" + *goal + "\"");
    return runs.front();
  }

  [[nodiscard]] static bool allows(Hand h, Zone z) noexcept {
    return z == Zone::mid || (h == Hand::left ? z == Zone::left : z == Zone::right);
  }

  [[nodiscard]] nlohmann::ordered_json tuples(const std::string& text, bool repair) {
    const std::vector<eval_detail::listed_point> listed = eval_detail::interaction_points(text);
    if (listed.empty())
      throw error("reading fixture model: the tuples prompt lists no \"Interaction points:\" with object, part and "
                  "zone");
    const auto [first, last] = members(text);
    const bool blind = script_.zone_blind_first_answer && !repair;
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (std::size_t k = first; k <= last; ++k)
      for (const reading_step& step : script_.subgoals[k].steps) {
        std::vector<const eval_detail::listed_point*> found;
        for (const auto& p : listed)
          if (iequals(p.object, step.object) && iequals(p.part, step.part)) found.push_back(&p);
        if (found.size() != 1) {
          std::string ids;
          for (const auto& p : listed) ids += (ids.empty() ? "" : ", ") + std::to_string(p.id);
          throw error("reading fixture model: " + std::string(found.empty() ? "no" : "more than one") +
                      " listed interaction point has Object = " + step.object + ", Part = " + step.part +
                      " (subgoal \"" + script_.subgoals[k].goal + "\"; listed: " + ids + ")");
        }
        const eval_detail::listed_point& p = *found.front();
        Hand hand = step.preferred;
        if (!allows(hand, p.zone)) {
          if (blind) ++zone_mistakes_;
          else hand = other(hand);
        }
        nlohmann::ordered_json acting;
        acting["action"] = std::string(to_string(step.action));
        acting["point"] = p.id;
        acting["reason"] = std::string(to_string(step.action)) + " the " + p.object + " " + p.part + " in the " +
                           std::string(to_string(p.zone)) + " zone";
        nlohmann::ordered_json idle;
        idle["action"] = "idle";
        idle["point"] = nullptr;
        idle["reason"] = "nothing to do";
        nlohmann::ordered_json t;
        t["right"] = hand == Hand::right ? acting : idle;
        t["left"] = hand == Hand::left ? acting : idle;
        list.push_back(std::move(t));
      }
    nlohmann::ordered_json out;
    out["tuples"] = std::move(list);
    return out;
  }

  reading_script script_;
  std::size_t calls_ = 0;
  std::size_t zone_mistakes_ = 0;
};

static_assert(ModelClient<reading_fixture_model>);

} // namespace bimanual::test
