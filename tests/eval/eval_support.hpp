// Shared by the eval tests: the example scenes loaded with the real loader, the 13 example tasks, and chat
// requests built by hand as the planning pipeline's wire contract describes them.
#pragma once

#include <bimanual/core.hpp>
#include <bimanual/io/detail/reader.hpp>
#include <bimanual/io/navigation.hpp>
#include <bimanual/io/scene.hpp>
#include <bimanual/io/world.hpp>
#include <bimanual/model/concepts.hpp>
#include <bimanual/navigation/scene_navigator.hpp>
#include <bimanual/planning/update.hpp>
#include <bimanual/world/simulator.hpp>

#include <nlohmann/json.hpp>

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace eval_test {

using namespace bimanual;

/// A scene file with its world truth and navigator.
struct loaded {
  Scene scene;
  WorldTruth truth;
  SceneNavigator nav;
};

inline std::string example_path(const std::string& stem) {
  return std::string(BIMANUAL_SOURCE_DIR) + "/examples/scenes/" + stem + ".json";
}

inline loaded load(const std::string& stem) {
  const std::string path = example_path(stem);
  const nlohmann::json j = io::detail::parse_json(io::detail::read_text_file(path), path);
  const io::detail::node root(j, "$", path);
  loaded l;
  l.scene = io::scene_from_json(root);
  l.truth = io::world_from_json(root, l.scene);
  l.nav = SceneNavigator(io::navigation_from_json(root));
  return l;
}

/// One example task.
struct task_case {
  const char* scene;
  const char* task;
};

/// The 13 tasks of the five example scenes.
inline const std::vector<task_case>& example_tasks() {
  static const std::vector<task_case> tasks{
      {"yard", "throw away a trash"},
      {"yard", "water a flower"},
      {"yard", "carry the crate to the potting table"},
      {"yard", "clean up the yard"},
      {"store", "buy two bottles of coke"},
      {"store", "heat a lunch box"},
      {"cafe", "pour a tea"},
      {"cafe", "make a coffee"},
      {"cafe", "serve a cup of tea"},
      {"kitchen", "open the jar"},
      {"kitchen", "put the spoon in the drawer"},
      {"workshop", "put the battery in the drill"},
      {"workshop", "hang the hammer on the pegboard"},
  };
  return tasks;
}

inline const std::string system_text = "You plan two-handed tasks. Answer with JSON only.";

/// A first ask: [system, user] with the schema of `schema_name`.
inline ChatRequest request(const std::string& schema_name, std::string user) {
  ChatRequest r;
  r.messages.push_back(Message::system(system_text));
  r.messages.push_back(Message::user(std::move(user)));
  r.schema = ResponseSchema{schema_name, nlohmann::json{{"type", "object"}}, true};
  return r;
}

/// The request repaired: the previous answer and a repair message appended.
inline ChatRequest repaired(ChatRequest r, const std::string& previous_answer, const std::string& why) {
  r.messages.push_back(Message::assistant(previous_answer));
  r.messages.push_back(Message::user("Repair: " + why + "\nAnswer again with the whole answer."));
  return r;
}

/// The goal plan question of `task` on `scene`.
inline ChatRequest goal_plan_request(const Scene& scene, const std::string& task) {
  std::string u = "Stage: goal plan\nTask: " + task + "\nScene: " + scene.name + "\nObject points:\n";
  for (const ObjectPoint& o : scene.object_points) u += "[" + std::to_string(o.id) + "] " + o.label + "\n";
  u += "Answer with the ordered subgoals.\n";
  return request("bimanual_goal_plan", std::move(u));
}

/// The skill choice question of one (merged) subgoal.
inline ChatRequest skill_request(const Scene& scene, const std::string& task, const std::string& goal, point_id anchor,
                                 const std::vector<std::string>& candidates) {
  const ObjectPoint* op = scene.find_object_point(anchor);
  std::string u = "Stage: skill choice\nTask: " + task + "\nSubgoal: " + goal + "\nAbstract skill: do it\n" +
                  "Object point: [" + std::to_string(anchor) + "] " + (op ? op->label : std::string("?")) + "\nCandidates:\n";
  for (std::size_t i = 0; i < candidates.size(); ++i)
    u += std::to_string(i + 1) + ". " + candidates[i] + ": a canonical skill\n";
  u += "Choose one candidate.\n";
  return request("bimanual_skill_choice", std::move(u));
}

/// "right hand free, left hand holds cup".
inline std::string hands_text(const HandState& hands) {
  std::string out;
  for (Hand h : {Hand::right, Hand::left}) {
    if (!out.empty()) out += ", ";
    out += std::string(to_string(h)) + " hand " + (hands.of(h) ? "holds " + hands.of(h)->object : std::string("free"));
  }
  return out;
}

/// The tuples question of `goal` at `anchor`, with the descriptors of `scene` (its status texts as the update left
/// them) sampled at the anchor's stance.
inline ChatRequest tuples_request(const Scene& scene, const HandState& hands, const std::string& task,
                                  const std::string& goal, point_id anchor, const std::string& skill) {
  const ObjectPoint* op = scene.find_object_point(anchor);
  const Pose stance = op ? stance_at(*op, scene.agent, scene.body) : scene.agent;
  const std::vector<SampledPoint> sample = sample_points(scene, hands, stance);
  std::string u = "Stage: tuples\nTask: " + task + "\nSubgoal: " + goal + "\nSkill: " + skill + "\nObject point: [" +
                  std::to_string(anchor) + "] " + (op ? op->label : std::string("?")) + "\nHands: " + hands_text(hands) +
                  "\nInteraction points:\n" + d_concat(scene, sample) +
                  "\nExamples:\n[<held item>] idle while the other hand works\nRules: keep each hand in its zone.\n";
  return request("bimanual_tuples", std::move(u));
}

/// One tuples question per plan subgoal, each with the scene and hands as they are before it.
struct subgoal_question {
  std::size_t subgoal = 0; ///< the plan subgoal asked about
  ChatRequest request;     ///< the question
};

inline std::vector<subgoal_question> tuples_requests(const Scene& base, const Plan& plan) {
  std::vector<subgoal_question> out;
  Scene scene = base;
  HandState hands = initial_hand_state(scene);
  for (std::size_t i = 0; i < plan.subgoals.size(); ++i) {
    const Subgoal& sg = plan.subgoals[i];
    out.push_back({i, tuples_request(scene, hands, plan.task, sg.goal, sg.object_point, sg.skill)});
    const ObjectPoint* op = scene.find_object_point(sg.object_point);
    const Pose stance = stance_at(*op, scene.agent, scene.body);
    for (const BimanualTuple& t : sg.tuples) apply(scene, hands, t, stance);
  }
  return out;
}

/// The tuples of an answer in the contract's shape, or nothing when it is not one.
inline std::optional<std::vector<BimanualTuple>> parse_tuples(const std::string& text) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("tuples") || !j["tuples"].is_array()) return std::nullopt;
  std::vector<BimanualTuple> out;
  for (const nlohmann::json& t : j["tuples"]) {
    BimanualTuple bt;
    for (Hand h : {Hand::right, Hand::left}) {
      const char* k = h == Hand::right ? "right" : "left";
      if (!t.is_object() || !t.contains(k) || !t[k].is_object()) return std::nullopt;
      const nlohmann::json& a = t[k];
      if (!a.contains("action") || !a["action"].is_string() || !a.contains("point") || !a.contains("reason"))
        return std::nullopt;
      const auto p = parse_primitive(a["action"].get<std::string>());
      if (!p) return std::nullopt;
      bt.of(h).action = *p;
      if (a["point"].is_number_integer()) bt.of(h).point = a["point"].get<point_id>();
      else if (!a["point"].is_null()) return std::nullopt;
      bt.of(h).reason = a["reason"].get<std::string>();
    }
    out.push_back(std::move(bt));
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
