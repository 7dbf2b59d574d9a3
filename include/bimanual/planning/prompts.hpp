#pragma once
/// @file
/// Prompt builders and answer schemas of the model-driven pipeline: the goal planner (BSP stage 1),
/// the skill refiner (BSP stage 2), IPBP (tuples) and repair. Every request puts its stable part
/// first (the shared rules and the scene's object points, then the stage's instructions), so
/// servers' prompt caches hit across the calls of one plan. The wire contract is in
/// docs/pipeline.md.
#include <bimanual/core/describe.hpp>
#include <bimanual/core/hand_state.hpp>
#include <bimanual/core/primitive.hpp>
#include <bimanual/core/sampling.hpp>
#include <bimanual/core/scene.hpp>
#include <bimanual/core/violation.hpp>
#include <bimanual/model/concepts.hpp>
#include <bimanual/skills/skill.hpp>

#include <nlohmann/json.hpp>

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace bimanual {

/// The schema name of the goal planner's answer.
inline constexpr std::string_view goal_plan_schema_name = "bimanual_goal_plan";
/// The schema name of the refiner's answer.
inline constexpr std::string_view skill_choice_schema_name = "bimanual_skill_choice";
/// The schema name of IPBP's answer.
inline constexpr std::string_view tuples_schema_name = "bimanual_tuples";

/// How prompts are written and sampled.
struct PromptOptions {
  bool vpg_descriptors = true;              ///< false: the "w/o VPG" ablation (object names and states only)
  std::optional<double> temperature = 0.0;  ///< sampling temperature (none: the server's default)
  std::optional<std::int64_t> seed;         ///< sampling seed, for servers that honour it
  std::optional<std::int32_t> max_tokens = 2048; ///< the longest answer
};

/// The answer schema of the goal planner: {"subgoals": [{"object_point", "goal", "skill"}]}.
[[nodiscard]] inline ResponseSchema goal_plan_schema() {
  nlohmann::json subgoal = {
      {"type", "object"},
      {"properties",
       {{"object_point", {{"type", "integer"}, {"description", "the id of the object point to walk to"}}},
        {"goal", {{"type", "string"}, {"description", "what to achieve there, free-form"}}},
        {"skill", {{"type", "string"}, {"description", "the abstract, object-neutral skill it takes"}}}}},
      {"required", {"object_point", "goal", "skill"}},
      {"additionalProperties", false}};
  nlohmann::json schema = {{"type", "object"},
                           {"properties", {{"subgoals", {{"type", "array"}, {"items", subgoal}}}}},
                           {"required", {"subgoals"}},
                           {"additionalProperties", false}};
  return ResponseSchema{std::string(goal_plan_schema_name), std::move(schema), true};
}

/// The answer schema of the refiner: {"skill": one of `candidates`}.
[[nodiscard]] inline ResponseSchema skill_choice_schema(std::span<const std::string> candidates) {
  nlohmann::json skill = {{"type", "string"}};
  if (!candidates.empty()) skill["enum"] = std::vector<std::string>(candidates.begin(), candidates.end());
  nlohmann::json schema = {{"type", "object"},
                           {"properties", {{"skill", skill}}},
                           {"required", {"skill"}},
                           {"additionalProperties", false}};
  return ResponseSchema{std::string(skill_choice_schema_name), std::move(schema), true};
}

/// The answer schema of IPBP: {"tuples": [{"right": action, "left": action}]}, an action being
/// {"action": primitive, "point": id or null, "reason": text}.
[[nodiscard]] inline ResponseSchema tuples_schema() {
  std::vector<std::string> names;
  for (Primitive p : all_primitives) names.emplace_back(to_string(p));
  const nlohmann::json action = {
      {"type", "object"},
      {"properties",
       {{"action", {{"type", "string"}, {"enum", names}}},
        {"point", {{"type", {"integer", "null"}}, {"description", "the interaction point id; null when idle"}}},
        {"reason", {{"type", "string"}, {"description", "why the action is feasible in the current hand state"}}}}},
      {"required", {"action", "point", "reason"}},
      {"additionalProperties", false}};
  const nlohmann::json tuple = {{"type", "object"},
                                {"properties", {{"right", action}, {"left", action}}},
                                {"required", {"right", "left"}},
                                {"additionalProperties", false}};
  nlohmann::json schema = {{"type", "object"},
                           {"properties", {{"tuples", {{"type", "array"}, {"items", tuple}}}}},
                           {"required", {"tuples"}},
                           {"additionalProperties", false}};
  return ResponseSchema{std::string(tuples_schema_name), std::move(schema), true};
}

namespace detail::prompt {

/// The rules every stage shares (the paper's hand-state consistency, zone feasibility and
/// visual-attribute affordance alignment, and this library's checked rules).
inline constexpr std::string_view shared_rules =
    "You plan for a two-handed agent that walks between object points and acts with a right and a left hand.\n"
    "Every step is a synchronous tuple (right hand action, left hand action); both actions run at once.\n"
    "Hand actions: idle, grasp, release, put, press, push, pull, lift, rotate, pour. put and pour name the "
    "receiving point; release names nothing or the held point.\n"
    "Rules, which a checker enforces on every answer:\n"
    "- Hand-state consistency: only a free hand may grasp; never grasp what a hand already holds; an object stays "
    "in the same hand until it is put, poured out, released or handed over; put, pour and release need a held "
    "object. A hand that holds something acts only on what it holds.\n"
    "- Zone feasibility: the left hand may only use points in the left or mid zone, the right hand only points in "
    "the right or mid zone.\n"
    "- Affordance alignment: a hand may do at a point only what the point affords; use the visual attributes "
    "(hinged, opens vertically, fixed, movable, filled, ...) to choose the action.\n"
    "- Both hands may grasp one object only when it is two-handed; two hands never do conflicting things to one "
    "object in the same tuple.\n"
    "- Use only ids that are listed; never invent an id.\n";

/// The object points as the goal planner and refiner see them.
inline std::string object_point_lines(const Scene& scene) {
  std::string out;
  for (const ObjectPoint& o : scene.object_points) {
    out += "[" + std::to_string(o.id) + "] " + o.label;
    out += '\n';
  }
  return out;
}

/// The shared first message: rules, then the scene (identical for every call of one plan).
inline std::string preamble(const Scene& scene) {
  std::string out(shared_rules);
  out += "\nScene: " + (scene.label.empty() ? scene.name : scene.label) + "\n";
  out += "Object points (where the agent can stand):\n";
  out += object_point_lines(scene);
  return out;
}

/// A descriptor line without VPG's part-level reasoning: the object's name and its state only.
inline std::string plain_line(const SampledPoint& s) {
  const Descriptor& d = s.point->descriptor;
  std::string line = "[" + std::to_string(s.point->id) + "] Object = " + d.object;
  line += ", State = " + (d.status.empty() ? std::string("as found") : join(d.status, ", "));
  return line;
}

/// The sampled points as IPBP shows them.
inline std::string point_lines(const Scene& scene, const std::vector<SampledPoint>& sample, bool descriptors) {
  if (sample.empty()) return "(none within reach)\n";
  if (descriptors) return d_concat(scene, sample);
  std::string out;
  for (const SampledPoint& s : sample) out += plain_line(s) + '\n';
  return out;
}

/// A template action as JSON text: {"action": "grasp", "point": "<item>"} (strings escaped).
inline std::string template_action_text(const TemplateAction& a) {
  const auto quoted = [](const std::string& v) { return nlohmann::json(v).dump(); };
  std::string out = "{\"action\": \"" + std::string(to_string(a.action)) + "\", \"point\": ";
  out += a.point ? quoted(*a.point) : std::string("null");
  if (!a.reason.empty()) out += ", \"reason\": " + quoted(a.reason);
  return out + "}";
}

/// One retrieved prototype as a few-shot example.
inline std::string prototype_text(const SkillPrototype& k) {
  std::string out = "Skill: " + k.name + "\n";
  if (!k.description.empty()) out += "Description: " + k.description + "\n";
  out += "Coordination: " + std::string(to_string(k.coordination)) + "\n";
  out += "Hands before: right " + std::string(to_string(k.hands.right)) + ", left " +
         std::string(to_string(k.hands.left)) + "\n";
  if (!k.point_templates.empty()) {
    out += "Point templates:\n";
    for (const std::string& p : k.point_templates) out += "  " + p + "\n";
  }
  out += "Tuple template:\n";
  for (const TemplateTuple& t : k.sequence)
    out += "  {\"right\": " + template_action_text(t.right) + ", \"left\": " + template_action_text(t.left) + "}\n";
  return out;
}

/// What the coordination type asks of the tuples, in words.
inline std::string_view coordination_guidance(Coordination c) {
  switch (c) {
    case Coordination::bimanual_same_object:
      return "Both hands work on different parts of the same object: fill both hands in the same tuples.";
    case Coordination::bimanual_separate_objects:
      return "The hands work on two different objects: let them act in the same tuples where they can.";
    case Coordination::unimanual:
      return "One hand does the work; the other stays idle or keeps holding what it holds.";
  }
  return "";
}

} // namespace detail::prompt

/// The messages of a first ask: the shared preamble, the stage's instructions, the stage's request.
[[nodiscard]] inline ChatRequest make_request(const Scene& scene, std::string stage_instructions, std::string user,
                                              ResponseSchema schema, const PromptOptions& options) {
  ChatRequest r;
  r.messages.push_back(Message::system(detail::prompt::preamble(scene)));
  r.messages.push_back(Message::system(std::move(stage_instructions)));
  r.messages.push_back(Message::user(std::move(user)));
  r.schema = std::move(schema);
  r.temperature = options.temperature;
  r.seed = options.seed;
  r.max_tokens = options.max_tokens;
  return r;
}

/// BSP stage 1: ordered object points, free-form subgoals and abstract skills for `task`, over the
/// adjacency graph described by `adjacency_text` (graph/describe.hpp) and the hands in `hands`.
[[nodiscard]] inline ChatRequest goal_plan_request(const Scene& scene, std::string_view task,
                                                   std::string_view adjacency_text, const HandState& hands,
                                                   const PromptOptions& options = {}) {
  std::string instructions =
      "Instructions: goal planner.\n"
      "Split the task into an ordered list of subgoals, one per object point the agent walks to. For each give "
      "the object point id, the subgoal in a few words (\"grab the lunch box\", \"open the microwave door and put "
      "the lunch box inside\") and an abstract, object-neutral skill (\"grab an item with one hand\"). Write "
      "\"while holding the <object>\" when a subgoal needs an object grasped earlier. Subgoals at adjacent object "
      "points may be done from one stance; the planner merges them when both hands suffice.\n"
      "Answer with JSON only: {\"subgoals\": [{\"object_point\": <id>, \"goal\": \"...\", \"skill\": \"...\"}]}.\n";
  std::string user = "Stage: goal plan\nTask: " + std::string(task) + "\nScene: " + scene.name + "\nObject points:\n" +
                     detail::prompt::object_point_lines(scene);
  if (!scene.commands.empty()) user += "Commands this scene supports: " + join(scene.commands, "; ") + "\n";
  user += "Adjacency (object points close enough to be worked on from one stance):\n" + std::string(adjacency_text);
  if (!adjacency_text.empty() && adjacency_text.back() != '\n') user += '\n';
  user += "Hands: " + describe(hands) + "\n";
  return make_request(scene, std::move(instructions), std::move(user), goal_plan_schema(), options);
}

/// What the refiner and IPBP know about one subgoal.
struct SubgoalPrompt {
  std::string_view task;        ///< the task text
  std::string_view goal;        ///< g_t
  std::string_view skill;       ///< a_t (refiner) or b_t (IPBP)
  const ObjectPoint* object = nullptr; ///< o_t
};

/// The "Object point: [id] label" line.
[[nodiscard]] inline std::string object_point_line(const ObjectPoint* o) {
  return o ? "[" + std::to_string(o->id) + "] " + o->label : std::string("(unknown)");
}

/// BSP stage 2: choose one of the retrieved canonical skills for the subgoal (`candidates` must not be
/// empty: with none there is nothing to choose, and `parse_skill_choice` accepts no answer).
[[nodiscard]] inline ChatRequest skill_choice_request(const Scene& scene, const SubgoalPrompt& sg,
                                                      std::span<const SkillPrototype* const> candidates,
                                                      const PromptOptions& options = {}) {
  std::string instructions =
      "Instructions: skill refiner.\n"
      "Choose the one canonical skill from the candidates that (1) is feasible at the object point, (2) means "
      "what the abstract skill means and (3) can run in this scene with the hands as they are. Answer with JSON "
      "only: {\"skill\": \"<a candidate's name, exactly>\"}.\n";
  std::string user = "Stage: skill choice\nTask: " + std::string(sg.task) + "\nSubgoal: " + std::string(sg.goal) +
                     "\nAbstract skill: " + std::string(sg.skill) + "\nObject point: " + object_point_line(sg.object) +
                     "\nCandidates:\n";
  std::vector<std::string> names;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const SkillPrototype& k = *candidates[i];
    names.push_back(k.name);
    user += std::to_string(i + 1) + ". " + k.name;
    if (!k.description.empty()) user += ": " + k.description;
    user += '\n';
  }
  return make_request(scene, std::move(instructions), std::move(user), skill_choice_schema(names), options);
}

/// What IPBP sees at the stance: the scene as it is now, the hands and P^(t).
struct StanceView {
  const Scene* scene = nullptr;                   ///< the scene now (positions and status text)
  const HandState* hands = nullptr;               ///< H_t
  const std::vector<SampledPoint>* sample = nullptr; ///< P^(t) with zones
};

/// IPBP: write the tuples of one subgoal from the points in reach, the hands and (with Skill RAG)
/// the retrieved prototypes as few-shot examples.
[[nodiscard]] inline ChatRequest tuples_request(const Scene& scene, const SubgoalPrompt& sg, const StanceView& view,
                                                std::span<const SkillPrototype* const> prototypes,
                                                const PromptOptions& options = {}) {
  std::string instructions =
      "Instructions: bimanual prompting.\n"
      "Write the tuples that achieve the subgoal from where the agent stands, using only the interaction points "
      "listed. Follow the examples' tuple structure and coordination: when the coordination is two-handed, fill "
      "both hands in the same tuple instead of adding one-handed steps; choose points whose descriptors match the "
      "point templates; when a hand the template uses is busy, give its role to the other hand.\n"
      "Answer with JSON only: {\"tuples\": [{\"right\": {\"action\": \"...\", \"point\": <id or null>, \"reason\": "
      "\"...\"}, \"left\": {...}}]}.\n";
  std::string user = "Stage: tuples\nTask: " + std::string(sg.task) + "\nSubgoal: " + std::string(sg.goal) +
                     "\nSkill: " + std::string(sg.skill) + "\nObject point: " + object_point_line(sg.object) +
                     "\nHands: " + (view.hands ? describe(*view.hands) : std::string("both free")) +
                     "\nInteraction points:\n" +
                     (view.sample && view.scene
                          ? detail::prompt::point_lines(*view.scene, *view.sample, options.vpg_descriptors)
                          : std::string("(none within reach)\n"));
  if (!prototypes.empty()) {
    user += "Examples (canonical skills retrieved for this subgoal):\n";
    for (const SkillPrototype* k : prototypes) {
      user += detail::prompt::prototype_text(*k);
      user += std::string(detail::prompt::coordination_guidance(k->coordination)) + "\n";
    }
  }
  return make_request(scene, std::move(instructions), std::move(user), tuples_schema(), options);
}

/// The repair text for violations of one subgoal's tuples; `first_tuple` is the plan-wide index of
/// its first tuple (violations are numbered from 1 within the subgoal).
[[nodiscard]] inline std::string describe_violations(std::span<const Violation> violations, std::size_t first_tuple) {
  std::string out;
  for (const Violation& v : violations) {
    const std::size_t k = v.tuple >= first_tuple ? v.tuple - first_tuple + 1 : 1;
    out += "- tuple " + std::to_string(k) + " (" + std::string(to_string(v.hand)) + "): " +
           std::string(to_string(v.code)) + ": " + v.message + "\n";
  }
  return out;
}

/// A repair ask: the earlier conversation, the rejected answer, and what was wrong with it. The
/// earlier messages stay a prefix, so the server's prompt cache serves them.
[[nodiscard]] inline ChatRequest repair_request(ChatRequest previous, std::string_view rejected_answer,
                                                std::string_view problem) {
  previous.messages.push_back(Message::assistant(std::string(rejected_answer)));
  std::string text = "Repair: the answer cannot be used.\n" + std::string(problem);
  if (!problem.empty() && problem.back() != '\n') text += '\n';
  text += "Answer again with the whole answer in the same JSON format, fixing every problem listed.\n";
  previous.messages.push_back(Message::user(std::move(text)));
  return previous;
}

} // namespace bimanual
