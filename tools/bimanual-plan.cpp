// bimanual-plan: plans a task of a scene and prints the plan as a readable table (or, with --json, as a
// bimanual-plan/1 document). The exact planner (the default) needs world truth and no network; the model
// planner (--model-url, or --replay) runs the BSP + IPBP pipeline against any OpenAI-compatible server, or
// answers from a recorded cassette, and checks every answer with the rules.
// Exit status: 0 plan (proven optimal, for the exact planner), 1 no plan, 2 unusable input, 3 no task like that,
// 4 node budget exhausted, 5 the model could not be reached or refused the request.
// docs/tools.md describes the options and the output.
#include <bimanual/core.hpp>
#include <bimanual/error.hpp>
#include <bimanual/io/detail/reader.hpp>
#include <bimanual/io/navigation.hpp>
#include <bimanual/io/plan.hpp>
#include <bimanual/io/scene.hpp>
#include <bimanual/io/world.hpp>
#include <bimanual/navigation/scene_navigator.hpp>
#include <bimanual/planning/planner.hpp>
#include <bimanual/planning/task_match.hpp>
#include <bimanual/render/plan_table.hpp>
#include <bimanual/skills/library.hpp>
#include <bimanual/world/search.hpp>
#include <bimanual/world/simulator.hpp>

#include "cli.hpp"
#if BIMANUAL_HAS_OPENAI
#include <bimanual/model/any_client.hpp>
#include <bimanual/model/cassette.hpp>
#include <bimanual/model/openai.hpp>
#endif

#include <nlohmann/json.hpp>

#include <cstdio>
#include <exception>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace {

constexpr int exit_optimal = 0;
constexpr int exit_no_plan = 1;
constexpr int exit_unusable = 2;
constexpr int exit_no_task = 3;
constexpr int exit_budget = 4;
constexpr int exit_model = 5;

constexpr std::string_view usage_text =
    "usage: bimanual-plan --scene SCENE.json --task TEXT [options]\n"
    "\n"
    "Plans TEXT on a scene and prints the plan as a table: subgoal by subgoal, each tuple's right and left\n"
    "action, point, part and reason, then Op. (the number of tuples). The exact planner (default) needs a\n"
    "scene with world truth and matches TEXT to one of its tasks; the model planner (--model-url or\n"
    "--replay) plans any text on any scene and checks every answer with the rules (and the world, if any).\n"
    "\n"
    "Options:\n"
    "  --scene PATH         the scene file (bimanual-scene/1; the exact planner needs a \"world\" section)\n"
    "  --task TEXT          the task, in words (matched to the scene's instructions and aliases)\n"
    "  --json               print the plan as a bimanual-plan/1 document instead of the table\n"
    "  --out PATH           also write the plan (bimanual-plan/1) to PATH\n"
    "  --planner NAME       the planner (default: exact, or model when a model is given); --list-planners\n"
    "  --node-budget N      the exact planner expands at most N nodes (default 200000)\n"
    "  --no-pruning         search every afforded action, not only those that can matter for the goal\n"
    "  --no-heuristic       search by uniform cost, without the admissible bound (for comparison)\n"
    "  --skills DIR         the skill library that names the subgoals' skills (default: the shipped skills/)\n"
    "  --match-threshold X  the lowest similarity at which a text matches a task (default 0.5)\n"
    "  --list-planners      list the planners and exit\n"
    "  -h, --help           show this text\n"
    "\n"
    "Model planner options:\n"
    "  --model-url URL      an OpenAI-compatible API root, e.g. https://api.openai.com/v1,\n"
    "                       http://127.0.0.1:8080/v1 (llama.cpp), http://127.0.0.1:8000/v1 (vLLM),\n"
    "                       http://127.0.0.1:11434/v1 (Ollama)\n"
    "  --model NAME         the model (default gpt-4.1)\n"
    "  --api-key-env VAR    the environment variable holding the API key (default OPENAI_API_KEY; local\n"
    "                       servers need none). The key is never printed.\n"
    "  --timeout-ms N       the longest wait for one answer (default 120000)\n"
    "  --record PATH        write every request and answer to a cassette (bimanual-cassette/1)\n"
    "  --replay PATH        answer from a cassette, with no network (bit for bit)\n"
    "  --trace PATH         write every model call (stage, prompt, answer, tokens, latency) as JSON\n"
    "  --max-repairs N      repairs per stage and subgoal (default 5)\n"
    "  --no-repair          ablation: the first rejected answer ends the run\n"
    "  --no-merging         ablation (w/o BSP): no adjacency graph, no merge rule\n"
    "  --no-skill-rag       ablation (w/o Skill RAG): no retrieved skills or prototypes\n"
    "  --no-descriptors     ablation (w/o VPG): prompts show object names and states only\n"
    "\n"
    "Exit status: 0 plan (proven optimal, for the exact planner), 1 no plan (the reason goes to standard\n"
    "error), 2 unusable input, 3 no task like that in this scene (the closest tasks go to standard error),\n"
    "4 node budget exhausted (the best plan found, if any, is printed and marked NOT proven optimal),\n"
    "5 the model could not be reached or refused the request.\n";

struct Arguments {
  std::string scene;
  std::string task;
  bool json = false;
  std::string out;
  std::string planner = "exact";
  std::size_t node_budget = bimanual::SearchOptions{}.node_budget;
  bool prune = true;
  bool heuristic = true;
  std::optional<std::string> skills;
  double threshold = bimanual::TaskMatchOptions{}.threshold;
  bool help = false;
  bool list = false;
  // The model planner.
  std::string model_url;
  std::string model = "gpt-4.1";
  std::string api_key_env = "OPENAI_API_KEY";
  std::size_t timeout_ms = 120000;
  std::string record;
  std::string replay;
  std::string trace;
  std::size_t max_repairs = bimanual::PlannerOptions{}.max_repairs;
  bool repair = true;
  bool merging = true;
  bool skill_rag = true;
  bool descriptors = true;
  bool planner_given = false;
};

using bimanual_tool::LoadedScene;

/// What every planner is given besides the scene and the task.
struct PlannerSettings {
  std::size_t node_budget = 0;
  bool prune = true;
  bool heuristic = true;
  const bimanual::SkillChooser* skills = nullptr; // null: deterministic skill texts
  const bimanual::SkillLibrary* library = nullptr; // the skill library (null when none was loaded)
  const Arguments* args = nullptr;                 // the command line (model settings)
};

/// The task to plan: its text, and the world's task when the scene has one like it.
struct TaskChoice {
  std::string text;                              // what the planner is asked
  const bimanual::WorldTask* world = nullptr;    // the matched world task (required by the exact planner)
};

/// What a planner answers.
struct PlannerOutcome {
  int exit_code = exit_no_plan;         // exit_optimal, exit_no_plan or exit_budget
  std::optional<bimanual::Plan> plan;   // the plan, when there is one
  std::optional<bool> proven_optimal;   // known for the exact planner
  std::optional<std::size_t> nodes_expanded;
  std::optional<double> path_length;
  std::string message;                  // one sentence
  std::string status;                   // "optimal", "unproven", "no_plan", ...
  nlohmann::ordered_json report = nlohmann::ordered_json::object(); // planner-specific figures for --json
  std::vector<std::string> notes;       // lines printed under the table
};

/// The exact offline planner.
PlannerOutcome run_exact(const LoadedScene& s, const TaskChoice& choice, const PlannerSettings& settings) {
  const bimanual::WorldTask& task = *choice.world;
  bimanual::SymbolicSimulator sim(s.scene, *s.world);
  const bimanual::SceneNavigator nav(s.grid);
  bimanual::SearchOptions options;
  options.node_budget = settings.node_budget;
  options.prune_irrelevant = settings.prune;
  options.use_heuristic = settings.heuristic;
  bimanual::SearchResult r = bimanual::search_plan(sim, task, nav, options);
  if (settings.skills) bimanual::choose_skills(r, *settings.skills);
  PlannerOutcome out;
  out.plan = r.plan;
  out.proven_optimal = r.proven_optimal();
  out.nodes_expanded = r.nodes_expanded;
  if (r.plan) out.path_length = r.path_length;
  out.message = r.message;
  out.status = std::string(bimanual::to_string(r.status));
  out.exit_code = r.status == bimanual::SearchStatus::optimal    ? exit_optimal
                  : r.status == bimanual::SearchStatus::unproven ? exit_budget
                                                                 : exit_no_plan;
  return out;
}

#if BIMANUAL_HAS_OPENAI
/// The model client the command line asks for: a replay, or a live server (recorded with --record).
bimanual::any_model_client make_model(const Arguments& a) {
  if (!a.replay.empty()) return bimanual::any_model_client(bimanual::replay_client(a.replay));
  bimanual::OpenAIClientOptions o;
  o.base_url = a.model_url;
  o.model = a.model;
  o.api_key_env = a.api_key_env;
  o.total_timeout = std::chrono::milliseconds(static_cast<long long>(a.timeout_ms));
  bimanual::openai_client client(o);
  if (!a.record.empty()) return bimanual::any_model_client(bimanual::recording_client(std::move(client), a.record));
  return bimanual::any_model_client(std::move(client));
}

/// The model-driven planner: BSP + IPBP with Skill RAG, every answer checked, violations repaired.
PlannerOutcome run_model(const LoadedScene& s, const TaskChoice& choice, const PlannerSettings& settings) {
  const Arguments& a = *settings.args;
  bimanual::PlannerOptions options;
  options.max_repairs = static_cast<unsigned>(a.max_repairs);
  options.repair = a.repair;
  options.merging = a.merging;
  options.skill_rag = a.skill_rag;
  options.prompt.vpg_descriptors = a.descriptors;
  bimanual::basic_planner planner(make_model(a), settings.library ? *settings.library : bimanual::SkillLibrary{},
                                  bimanual::HashingEmbedder{}, bimanual::SceneNavigator(s.grid), options);
  const bimanual::PlannerResult r = planner.plan(s.scene, choice.text, s.world ? &*s.world : nullptr);
  if (!a.trace.empty()) bimanual::io::detail::write_text_file_atomically(a.trace, bimanual::trace_to_json(r.trace).dump(2) + "\n");
  PlannerOutcome out;
  out.plan = r.plan;
  out.message = r.message;
  out.status = r.ok() ? "planned" : std::string(bimanual::to_string(r.failure));
  out.exit_code = r.ok() ? exit_optimal : r.failure == bimanual::PlanFailure::model_unavailable ? exit_model : exit_no_plan;
  if (r.ok()) out.path_length = r.path_length;
  const bimanual::Usage u = r.trace.usage();
  out.report["model"] = a.replay.empty() ? a.model : "replay of " + a.replay;
  out.report["goal_judged"] = r.goal_judged;
  out.report["model_calls"] = r.trace.call_count();
  out.report["repairs"] = r.trace.repair_count();
  out.report["prompt_tokens"] = u.prompt_tokens;
  out.report["cached_tokens"] = u.cached_tokens;
  out.report["completion_tokens"] = u.completion_tokens;
  if (!r.violations.empty()) {
    nlohmann::ordered_json v = nlohmann::ordered_json::array();
    for (const auto& x : r.violations) v.push_back(bimanual::io::violation_to_json<nlohmann::ordered_json>(x));
    out.report["violations"] = std::move(v);
    for (const auto& x : r.violations)
      out.message += "\n  tuple " + std::to_string(x.tuple) + " (" + std::string(bimanual::to_string(x.hand)) + "): " +
                     std::string(bimanual::to_string(x.code)) + ": " + x.message;
  }
  out.notes.push_back("Model calls: " + std::to_string(r.trace.call_count()) + " (" +
                      std::to_string(r.trace.repair_count()) + " repairs); tokens: " + std::to_string(u.prompt_tokens) +
                      " prompt (" + std::to_string(u.cached_tokens) + " cached), " +
                      std::to_string(u.completion_tokens) + " completion");
  out.notes.push_back(r.goal_judged ? "Goal: judged by the scene's world truth and met"
                                    : "Goal: not judged (no world task like this one); every tuple passes the rules");
  return out;
}
#endif

/// A planner the tool can run, chosen by --planner.
struct PlannerEntry {
  std::string_view name;
  std::string_view what;
  PlannerOutcome (*run)(const LoadedScene&, const TaskChoice&, const PlannerSettings&);
  bool needs_world;
};

constexpr PlannerEntry planners[] = {
    {"exact", "the exact offline planner: A* search, fewest tuples, proven optimal within a node budget",
     run_exact, true},
#if BIMANUAL_HAS_OPENAI
    {"model", "the model planner: BSP + IPBP with Skill RAG over an OpenAI-compatible server (--model-url) or a "
              "cassette (--replay), every answer checked by the rules and repaired",
     run_model, false},
#endif
};

const PlannerEntry* find_planner(std::string_view name) {
  for (const auto& p : planners)
    if (p.name == name) return &p;
  return nullptr;
}

using bimanual_tool::parse_count;
using bimanual_tool::parse_unit;

/// Parses the command line; returns nothing (after printing why) when it cannot be used.
std::optional<Arguments> parse_arguments(int argc, char** argv) {
  Arguments args;
  bimanual_tool::ArgumentCursor arg(argc, argv, "bimanual-plan");
  while (arg.next()) {
    const std::string_view name = arg.name();
    const auto value = [&](std::string& out) { return arg.value(out); };
    std::string v;
    if (name == "-h" || name == "--help") {
      args.help = true;
    } else if (name == "--list-planners") {
      args.list = true;
    } else if (name == "--json") {
      args.json = true;
    } else if (name == "--no-pruning") {
      args.prune = false;
    } else if (name == "--no-heuristic") {
      args.heuristic = false;
    } else if (name == "--scene") {
      if (!value(args.scene)) return std::nullopt;
    } else if (name == "--task") {
      if (!value(args.task)) return std::nullopt;
    } else if (name == "--out") {
      if (!value(args.out)) return std::nullopt;
    } else if (name == "--planner") {
      if (!value(args.planner)) return std::nullopt;
      args.planner_given = true;
    } else if (name == "--model-url") {
      if (!value(args.model_url)) return std::nullopt;
    } else if (name == "--model") {
      if (!value(args.model)) return std::nullopt;
    } else if (name == "--api-key-env") {
      if (!value(args.api_key_env)) return std::nullopt;
    } else if (name == "--record") {
      if (!value(args.record)) return std::nullopt;
    } else if (name == "--replay") {
      if (!value(args.replay)) return std::nullopt;
    } else if (name == "--trace") {
      if (!value(args.trace)) return std::nullopt;
    } else if (name == "--timeout-ms" || name == "--max-repairs") {
      if (!value(v)) return std::nullopt;
      std::size_t& target = name == "--timeout-ms" ? args.timeout_ms : args.max_repairs;
      if (!parse_count(v, target) || (name == "--timeout-ms" && target == 0)) {
        std::cerr << "bimanual-plan: " << name << " needs a whole number" << (name == "--timeout-ms" ? " of at least 1" : "")
                  << ", got '" << v << "'\n";
        return std::nullopt;
      }
    } else if (name == "--no-repair") {
      args.repair = false;
    } else if (name == "--no-merging") {
      args.merging = false;
    } else if (name == "--no-skill-rag") {
      args.skill_rag = false;
    } else if (name == "--no-descriptors") {
      args.descriptors = false;
    } else if (name == "--skills") {
      if (!value(v)) return std::nullopt;
      args.skills = v;
    } else if (name == "--node-budget") {
      if (!value(v)) return std::nullopt;
      if (!parse_count(v, args.node_budget) || args.node_budget == 0) {
        std::cerr << "bimanual-plan: --node-budget needs a whole number of at least 1, got '" << v << "'\n";
        return std::nullopt;
      }
    } else if (name == "--match-threshold") {
      if (!value(v)) return std::nullopt;
      if (!parse_unit(v, args.threshold)) {
        std::cerr << "bimanual-plan: --match-threshold needs a number from 0 to 1, got '" << v << "'\n";
        return std::nullopt;
      }
    } else {
      arg.unknown();
      return std::nullopt;
    }
  }
  if (args.help || args.list) return args;
  if (args.scene.empty() || args.task.empty()) {
    std::cerr << "bimanual-plan: both --scene and --task are required\n";
    return std::nullopt;
  }
  const bool model_given = !args.model_url.empty() || !args.replay.empty();
  if (!args.planner_given && model_given) args.planner = "model";
  if (args.planner == "model" && !model_given) {
    std::cerr << "bimanual-plan: the model planner needs --model-url URL or --replay CASSETTE\n";
    return std::nullopt;
  }
  if (args.planner != "model" && model_given) {
    std::cerr << "bimanual-plan: --model-url and --replay are for the model planner, not '" << args.planner << "'\n";
    return std::nullopt;
  }
  if (!args.model_url.empty() && !args.replay.empty()) {
    std::cerr << "bimanual-plan: give --model-url or --replay, not both\n";
    return std::nullopt;
  }
  if (!args.record.empty() && args.model_url.empty()) {
    std::cerr << "bimanual-plan: --record needs --model-url (a replay has nothing new to record)\n";
    return std::nullopt;
  }
  if (!find_planner(args.planner)) {
    std::cerr << "bimanual-plan: unknown planner '" << args.planner << "' (--list-planners shows them"
#if !BIMANUAL_HAS_OPENAI
              << "; this build has no model planner: it was built without libcurl"
#endif
              << ")\n";
    return std::nullopt;
  }
  return args;
}

/// Prints a failure: the message on standard error and, with --json, a small JSON object on standard output.
void report_failure(const Arguments& args, std::string_view code, const std::string& message,
                    const nlohmann::ordered_json& extra = nlohmann::ordered_json::object()) {
  std::cerr << "bimanual-plan: " << message << '\n';
  if (!args.json) return;
  nlohmann::ordered_json j;
  j["error"] = std::string(code);
  j["message"] = message;
  for (auto it = extra.begin(); it != extra.end(); ++it) j[it.key()] = it.value();
  std::cout << j.dump(2) << '\n';
}

} // namespace

int main(int argc, char** argv) {
  const std::optional<Arguments> args = parse_arguments(argc, argv);
  if (!args) {
    std::cerr << usage_text;
    return exit_unusable;
  }
  if (args->help) {
    std::cout << usage_text;
    return exit_optimal;
  }
  if (args->list) {
    for (const auto& p : planners) std::cout << p.name << "  " << p.what << '\n';
    return exit_optimal;
  }

  LoadedScene loaded;
  try {
    loaded = bimanual_tool::load_scene_file(args->scene);
  } catch (const bimanual::error& e) {
    report_failure(*args, "unusable_input", e.what());
    return exit_unusable;
  } catch (const std::exception& e) {
    report_failure(*args, "unusable_input", "cannot use " + args->scene + ": " + e.what());
    return exit_unusable;
  }
  const PlannerEntry& planner = *find_planner(args->planner);
  if (planner.needs_world && !loaded.world) {
    report_failure(*args, "unusable_input",
                   args->scene + ": the scene has no world truth (a \"world\" section); the " +
                       std::string(planner.name) + " planner needs its tasks and what actions do" +
                       (find_planner("model") ? " (the model planner, --model-url, does not)" : ""));
    return exit_unusable;
  }

  // The skill library that names the subgoals' skills.
  std::optional<bimanual::SkillChooser> chooser;
  const std::string skills_dir = args->skills.value_or(BIMANUAL_SKILLS_DIR);
  try {
    chooser.emplace(bimanual::load_skill_library(skills_dir));
  } catch (const bimanual::error& e) {
    if (args->skills) {
      report_failure(*args, "unusable_input", std::string("cannot load the skill library: ") + e.what());
      return exit_unusable;
    }
    std::cerr << "bimanual-plan: note: no skill library (" << e.what() << "); skills are named by their actions\n";
  }

  // The task: one of the world's, required for the exact planner; the model planner plans any text.
  TaskChoice choice;
  choice.text = args->task;
  std::optional<bimanual::TaskMatch> match;
  if (loaded.world) {
    const auto& tasks = loaded.world->tasks();
    bimanual::TaskMatchOptions match_options;
    match_options.threshold = args->threshold;
    match = bimanual::match_task(args->task, tasks, bimanual::HashingEmbedder{}, match_options);
    if (match->matched()) {
      choice.world = &tasks[*match->task];
      choice.text = choice.world->instruction;
    } else if (planner.needs_world) {
      std::string message = "no task like that in this scene: \"" + args->task + "\"";
      nlohmann::ordered_json closest = nlohmann::ordered_json::array();
      if (tasks.empty()) {
        message += " (the scene has no tasks)";
      } else {
        message += "; closest tasks in " + (loaded.scene.name.empty() ? args->scene : loaded.scene.name) + ":";
        for (const auto& c : match->closest) {
          char score[32];
          std::snprintf(score, sizeof score, "%.2f", c.score);
          message += "\n  \"" + tasks[c.task].instruction + "\" (similarity " + score +
                     (c.text != tasks[c.task].instruction ? ", via \"" + c.text + "\")" : ")");
          closest.push_back({{"task", tasks[c.task].instruction}, {"text", c.text}, {"score", c.score}});
        }
      }
      report_failure(*args, "no_task", message, {{"closest", closest}});
      return exit_no_task;
    }
  }

  PlannerSettings settings;
  settings.node_budget = args->node_budget;
  settings.prune = args->prune;
  settings.heuristic = args->heuristic;
  settings.skills = chooser ? &*chooser : nullptr;
  settings.library = chooser ? &chooser->library() : nullptr;
  settings.args = &*args;
  PlannerOutcome outcome;
  try {
    outcome = planner.run(loaded, choice, settings);
  } catch (const bimanual::error& e) {
    report_failure(*args, "unusable_input", e.what());
    return exit_unusable;
  }

  if (!outcome.plan) {
    report_failure(*args,
                   outcome.exit_code == exit_budget  ? "budget_exhausted"
                   : outcome.exit_code == exit_model ? "model_unavailable"
                                                     : "no_plan",
                   outcome.message, outcome.report);
    return outcome.exit_code;
  }

  if (!args->out.empty()) {
    try {
      bimanual::io::save_plan(args->out, *outcome.plan);
    } catch (const bimanual::error& e) {
      report_failure(*args, "unusable_input", e.what());
      return exit_unusable;
    }
  }

  if (args->json) {
    nlohmann::ordered_json j = bimanual::io::plan_to_ordered_json(*outcome.plan);
    nlohmann::ordered_json p;
    p["name"] = std::string(planner.name);
    p["status"] = outcome.status;
    if (outcome.proven_optimal) p["proven_optimal"] = *outcome.proven_optimal;
    if (outcome.nodes_expanded) p["nodes_expanded"] = *outcome.nodes_expanded;
    if (outcome.path_length) p["path_length"] = *outcome.path_length;
    p["message"] = outcome.message;
    for (auto it = outcome.report.begin(); it != outcome.report.end(); ++it) p[it.key()] = it.value();
    if (choice.world && match)
      p["task_match"] = {{"text", args->task}, {"matched", choice.world->instruction}, {"score", match->score}};
    j["planner"] = std::move(p);
    std::cout << j.dump(2) << '\n';
  } else {
    if (choice.world && match && !match->exact) {
      char score[32];
      std::snprintf(score, sizeof score, "%.2f", match->score);
      std::cout << "Task \"" << args->task << "\" matched \"" << choice.world->instruction << "\" (similarity " << score
                << ")\n";
    }
    bimanual::PlanTableNotes notes;
    notes.path_length = outcome.path_length;
    notes.nodes_expanded = outcome.nodes_expanded;
    notes.proven_optimal = outcome.proven_optimal;
    std::cout << bimanual::plan_table(*outcome.plan, loaded.scene, notes);
    for (const std::string& n : outcome.notes) std::cout << n << '\n';
  }
  if (outcome.exit_code == exit_budget) std::cerr << "bimanual-plan: " << outcome.message << '\n';
  std::cout.flush();
  return outcome.exit_code;
}
