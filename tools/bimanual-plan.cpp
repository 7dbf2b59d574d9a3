// bimanual-plan: plans a task of a scene with world truth, offline, and prints the plan as a readable table
// (or, with --json, as a bimanual-plan/1 document). The task text is matched to the scene's tasks with the
// offline embedder. Planners are chosen by name (--planner); the exact planner is the default.
// Exit status: 0 plan proven optimal, 1 no plan, 2 unusable input, 3 no task like that, 4 node budget exhausted.
// docs/tools.md describes the options and the output.
#include <bimanual/core.hpp>
#include <bimanual/error.hpp>
#include <bimanual/io/detail/reader.hpp>
#include <bimanual/io/navigation.hpp>
#include <bimanual/io/plan.hpp>
#include <bimanual/io/scene.hpp>
#include <bimanual/io/world.hpp>
#include <bimanual/navigation/scene_navigator.hpp>
#include <bimanual/planning/task_match.hpp>
#include <bimanual/render/plan_table.hpp>
#include <bimanual/skills/library.hpp>
#include <bimanual/world/search.hpp>
#include <bimanual/world/simulator.hpp>

#include <nlohmann/json.hpp>

#include <charconv>
#include <cstdio>
#include <exception>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace {

constexpr int exit_optimal = 0;
constexpr int exit_no_plan = 1;
constexpr int exit_unusable = 2;
constexpr int exit_no_task = 3;
constexpr int exit_budget = 4;

constexpr std::string_view usage_text =
    "usage: bimanual-plan --scene SCENE.json --task TEXT [options]\n"
    "\n"
    "Plans TEXT (matched to one of the scene's tasks) on a scene with world truth, with no network, and\n"
    "prints the plan as a table: subgoal by subgoal, each tuple's right and left action, point, part and\n"
    "reason, then Op. (the number of tuples).\n"
    "\n"
    "Options:\n"
    "  --scene PATH         the scene file (bimanual-scene/1 with a \"world\" section)\n"
    "  --task TEXT          the task, in words (matched to the scene's instructions and aliases)\n"
    "  --json               print the plan as a bimanual-plan/1 document instead of the table\n"
    "  --out PATH           also write the plan (bimanual-plan/1) to PATH\n"
    "  --planner NAME       the planner (default: exact); --list-planners shows them\n"
    "  --node-budget N      the exact planner expands at most N nodes (default 200000)\n"
    "  --no-pruning         search every afforded action, not only those that can matter for the goal\n"
    "  --no-heuristic       search by uniform cost, without the admissible bound (for comparison)\n"
    "  --skills DIR         the skill library that names the subgoals' skills (default: the shipped skills/)\n"
    "  --match-threshold X  the lowest similarity at which a text matches a task (default 0.5)\n"
    "  --list-planners      list the planners and exit\n"
    "  -h, --help           show this text\n"
    "\n"
    "Exit status: 0 plan proven optimal, 1 no plan (the reason goes to standard error), 2 unusable input,\n"
    "3 no task like that in this scene (the closest tasks go to standard error), 4 node budget exhausted\n"
    "(the best plan found, if any, is printed and marked NOT proven optimal).\n";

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
};

/// A scene file's scene, world truth and navigation grid.
struct LoadedScene {
  std::string path;
  bimanual::Scene scene;
  std::optional<bimanual::WorldTruth> world;
  std::optional<bimanual::NavigationGrid> grid;
};

/// Loads a scene document once: scene, world truth (optional) and navigation grid (optional). Throws.
LoadedScene load(const std::string& path) {
  namespace io = bimanual::io;
  const nlohmann::json j = io::detail::parse_json(io::detail::read_text_file(path), path);
  const io::detail::node root(j, "$", path);
  LoadedScene s;
  s.path = path;
  s.scene = io::scene_from_json(root);
  s.world = io::optional_world_from_json(root, s.scene);
  s.grid = io::navigation_from_json(root);
  return s;
}

/// What every planner is given besides the scene and the task.
struct PlannerSettings {
  std::size_t node_budget = 0;
  bool prune = true;
  bool heuristic = true;
  const bimanual::SkillChooser* skills = nullptr; // null: deterministic skill texts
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
};

/// The exact offline planner.
PlannerOutcome run_exact(const LoadedScene& s, const bimanual::WorldTask& task, const PlannerSettings& settings) {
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

/// A planner the tool can run, chosen by --planner.
struct PlannerEntry {
  std::string_view name;
  std::string_view what;
  PlannerOutcome (*run)(const LoadedScene&, const bimanual::WorldTask&, const PlannerSettings&);
};

constexpr PlannerEntry planners[] = {
    {"exact", "the exact offline planner: A* search, fewest tuples, proven optimal within a node budget",
     run_exact},
};

const PlannerEntry* find_planner(std::string_view name) {
  for (const auto& p : planners)
    if (p.name == name) return &p;
  return nullptr;
}

bool parse_count(std::string_view text, std::size_t& out) {
  std::size_t v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || text.empty()) return false;
  out = v;
  return true;
}

bool parse_unit(std::string_view text, double& out) {
  try {
    std::size_t used = 0;
    const double v = std::stod(std::string(text), &used);
    if (used != text.size() || !(v >= 0.0 && v <= 1.0)) return false;
    out = v;
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

/// Parses the command line; returns nothing (after printing why) when it cannot be used.
std::optional<Arguments> parse_arguments(int argc, char** argv) {
  Arguments args;
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    std::optional<std::string> inline_value;
    std::string_view name = a;
    if (a.starts_with("--") && a.find('=') != std::string_view::npos) {
      name = a.substr(0, a.find('='));
      inline_value = std::string(a.substr(a.find('=') + 1));
    }
    const auto value = [&](std::string& out) {
      if (inline_value) {
        out = *inline_value;
        return true;
      }
      if (i + 1 >= argc) {
        std::cerr << "bimanual-plan: " << name << " needs a value\n";
        return false;
      }
      out = argv[++i];
      return true;
    };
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
      std::cerr << "bimanual-plan: unknown argument '" << a << "'\n";
      return std::nullopt;
    }
  }
  if (args.help || args.list) return args;
  if (args.scene.empty() || args.task.empty()) {
    std::cerr << "bimanual-plan: both --scene and --task are required\n";
    return std::nullopt;
  }
  if (!find_planner(args.planner)) {
    std::cerr << "bimanual-plan: unknown planner '" << args.planner << "' (--list-planners shows them)\n";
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
    loaded = load(args->scene);
  } catch (const bimanual::error& e) {
    report_failure(*args, "unusable_input", e.what());
    return exit_unusable;
  } catch (const std::exception& e) {
    report_failure(*args, "unusable_input", "cannot use " + args->scene + ": " + e.what());
    return exit_unusable;
  }
  if (!loaded.world) {
    report_failure(*args, "unusable_input",
                   args->scene + ": the scene has no world truth (a \"world\" section); the planner needs its tasks "
                                 "and what actions do");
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

  // The task.
  const auto& tasks = loaded.world->tasks();
  bimanual::TaskMatchOptions match_options;
  match_options.threshold = args->threshold;
  const bimanual::TaskMatch match = bimanual::match_task(args->task, tasks, bimanual::HashingEmbedder{}, match_options);
  if (!match.matched()) {
    std::string message = "no task like that in this scene: \"" + args->task + "\"";
    nlohmann::ordered_json closest = nlohmann::ordered_json::array();
    if (tasks.empty()) {
      message += " (the scene has no tasks)";
    } else {
      message += "; closest tasks in " + (loaded.scene.name.empty() ? args->scene : loaded.scene.name) + ":";
      for (const auto& c : match.closest) {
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
  const bimanual::WorldTask& task = tasks[*match.task];

  PlannerSettings settings;
  settings.node_budget = args->node_budget;
  settings.prune = args->prune;
  settings.heuristic = args->heuristic;
  settings.skills = chooser ? &*chooser : nullptr;
  const PlannerEntry& planner = *find_planner(args->planner);
  PlannerOutcome outcome;
  try {
    outcome = planner.run(loaded, task, settings);
  } catch (const bimanual::error& e) {
    report_failure(*args, "unusable_input", e.what());
    return exit_unusable;
  }

  if (!outcome.plan) {
    report_failure(*args, outcome.exit_code == exit_budget ? "budget_exhausted" : "no_plan", outcome.message);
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
    p["task_match"] = {{"text", args->task}, {"matched", task.instruction}, {"score", match.score}};
    j["planner"] = std::move(p);
    std::cout << j.dump(2) << '\n';
  } else {
    if (!match.exact) {
      char score[32];
      std::snprintf(score, sizeof score, "%.2f", match.score);
      std::cout << "Task \"" << args->task << "\" matched \"" << task.instruction << "\" (similarity " << score << ")\n";
    }
    bimanual::PlanTableNotes notes;
    notes.path_length = outcome.path_length;
    notes.nodes_expanded = outcome.nodes_expanded;
    notes.proven_optimal = outcome.proven_optimal;
    std::cout << bimanual::plan_table(*outcome.plan, loaded.scene, notes);
  }
  if (outcome.exit_code == exit_budget) std::cerr << "bimanual-plan: " << outcome.message << '\n';
  std::cout.flush();
  return outcome.exit_code;
}
