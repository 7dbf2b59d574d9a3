// bimanual-eval: runs a planner over every task of every scene with world truth in a folder, N trials each,
// checks each plan with the symbolic simulator and prints the paper's Table I (Scene-Task, Succ., Op.) with
// an average row, plus the optimal Op. of each task from the exact planner; --json prints the same as JSON.
// Planners are chosen by name (--planner). --model fault:RATE evaluates the model-driven pipeline against
// simulated faults: an oracle model answers every stage from the exact planner's plan and a fault injector
// corrupts answers at RATE; the table shows Succ. and Op. with and without repair, and model calls and tokens
// per plan. --ablations adds the paper's ablations. Exit status: 0 every trial of the first configuration
// succeeded, 1 some trial failed, 2 unusable input. docs/tools.md describes the options and the output.
#include <bimanual/core.hpp>
#include <bimanual/error.hpp>
#include <bimanual/io/detail/reader.hpp>
#include <bimanual/io/navigation.hpp>
#include <bimanual/io/scene.hpp>
#include <bimanual/io/world.hpp>
#include <bimanual/eval/fault_model.hpp>
#include <bimanual/eval/oracle_model.hpp>
#include <bimanual/navigation/scene_navigator.hpp>
#include <bimanual/planning/planner.hpp>
#include <bimanual/skills/library.hpp>
#include <bimanual/world/search.hpp>
#include <bimanual/world/simulator.hpp>

#include "cli.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace {

constexpr int exit_all_succeeded = 0;
constexpr int exit_some_failed = 1;
constexpr int exit_unusable = 2;

constexpr std::string_view usage_text =
    "usage: bimanual-eval --scenes DIR [--trials N] [--planner NAME] [--json] [options]\n"
    "\n"
    "Runs a planner over every task of every scene with world truth in DIR (*.json, in file-name order),\n"
    "N trials each, checks every plan with the symbolic simulator, and prints the paper's Table I: per\n"
    "scene-task Succ. (successful trials / trials) and Op. (mean tuples over successful trials), the optimal\n"
    "Op. from the exact planner, and an Average row. Scenes without world truth are skipped (noted on\n"
    "standard error).\n"
    "\n"
    "Options:\n"
    "  --scenes DIR       the folder of scene files\n"
    "  --trials N         trials per scene-task (default 1)\n"
    "  --planner NAME     the planner under evaluation (default: exact); --list-planners shows them\n"
    "  --json             print the table as JSON (format bimanual-eval/1)\n"
    "  --node-budget N    node budget of the exact planner (default 200000)\n"
    "  --model fault:RATE evaluate the model planner (BSP + IPBP) against SIMULATED faults: an oracle answers\n"
    "                     every stage correctly from the exact planner's plan, and each answer is corrupted\n"
    "                     with probability RATE (0..1) by one of the failure modes of docs/fault_model.md;\n"
    "                     prints Succ. and Op. with and without repair, model calls and tokens per plan\n"
    "  --seed N           the first fault seed (default 1); trial t of task k uses a seed derived from N, k, t\n"
    "  --max-repairs N    repairs per stage and subgoal of the model planner (default 5)\n"
    "  --ablations        with --model: also run w/o BSP merging, w/o Skill RAG, w/o VPG descriptors\n"
    "  --skills DIR       the skill library of the model planner (default: the shipped skills/)\n"
    "  --list-planners    list the planners and exit\n"
    "  -h, --help         show this text\n"
    "\n"
    "Exit status: 0 every trial (of the first configuration) succeeded, 1 some trial failed, 2 unusable input.\n";

struct Arguments {
  std::string scenes;
  std::size_t trials = 1;
  std::string planner = "exact";
  bool json = false;
  std::size_t node_budget = bimanual::SearchOptions{}.node_budget;
  bool help = false;
  bool list = false;
  std::optional<double> fault_rate; // --model fault:RATE
  std::size_t seed = 1;
  std::size_t max_repairs = bimanual::PlannerOptions{}.max_repairs;
  bool ablations = false;
  std::optional<std::string> skills;
  bool planner_given = false;
};

using bimanual_tool::LoadedScene;

/// One configuration of the planner under evaluation (the model planner's ablations are several).
struct Config {
  std::string label;                 // "with repair", "w/o BSP merging", ...
  bimanual::PlannerOptions options;  // the model planner's options (unused by the exact planner)
};

/// What every planner is given besides the scene, the task and the trial number.
struct PlannerSettings {
  std::size_t node_budget = 0;
  double fault_rate = 0.0;
  std::size_t seed = 1;
  const bimanual::SkillLibrary* library = nullptr;
  const bimanual::SkillChooser* skills = nullptr; // names the exact plan's skills (the model planner's runs)
};

/// What the model planner spent on one trial.
struct ModelFigures {
  std::size_t calls = 0;         // model calls, repairs included
  std::size_t repairs = 0;       // of which repairs
  std::size_t subgoals = 0;      // merged subgoals planned (for the bound 1 + 2 x subgoals)
  std::size_t faults = 0;        // answers the injector corrupted
  std::int64_t prompt_tokens = 0;
  std::int64_t cached_tokens = 0;
  std::int64_t completion_tokens = 0;
};

/// What a planner answers for one trial.
struct TrialPlan {
  std::optional<bimanual::Plan> plan; // nothing: the planner gave no plan
  std::optional<bool> proven_optimal; // known for the exact planner
  std::string message;                // why there is no plan, or what was found
  std::optional<ModelFigures> model;  // the model planner's costs
};

/// The task being evaluated: the world task, its index over the run, and the exact planner's plan of it.
struct TaskContext {
  const bimanual::WorldTask* task = nullptr;
  std::size_t index = 0;
  const TrialPlan* reference = nullptr; // the exact planner's answer (the oracle's ground truth)
};

/// The exact offline planner (deterministic: every trial gives the same plan).
TrialPlan run_exact(const LoadedScene& s, const TaskContext& t, std::size_t /*trial*/, const PlannerSettings& settings,
                    const Config& /*config*/) {
  bimanual::SymbolicSimulator sim(s.scene, *s.world);
  const bimanual::SceneNavigator nav(s.grid);
  bimanual::SearchOptions options;
  options.node_budget = settings.node_budget;
  bimanual::SearchResult r = bimanual::search_plan(sim, *t.task, nav, options);
  if (settings.skills) bimanual::choose_skills(r, *settings.skills);  // canonical names, for the oracle's answers
  return TrialPlan{r.plan, r.proven_optimal(), r.message, std::nullopt};
}

/// The model planner answered by the oracle (the exact planner's plan) through the fault injector.
TrialPlan run_fault_model(const LoadedScene& s, const TaskContext& t, std::size_t trial, const PlannerSettings& settings,
                          const Config& config) {
  if (!t.reference || !t.reference->plan) return TrialPlan{std::nullopt, std::nullopt, "the exact planner found no plan to answer from", std::nullopt};
  bimanual::FaultOptions faults(settings.fault_rate, settings.seed * 1000003u + t.index * 1009u + trial);
  faults.scene = &s.scene;
  bimanual::FaultInjectingModel<bimanual::OracleModel> model(bimanual::OracleModel(*t.reference->plan), faults);
  bimanual::basic_planner planner(model, settings.library ? *settings.library : bimanual::SkillLibrary{},
                                  bimanual::HashingEmbedder{}, bimanual::SceneNavigator(s.grid), config.options);
  const bimanual::PlannerResult r = planner.plan(s.scene, t.task->instruction, &*s.world);
  ModelFigures f;
  f.calls = r.trace.call_count();
  f.repairs = r.trace.repair_count();
  f.subgoals = r.merge.subgoals.size();
  f.faults = model.injected();
  const bimanual::Usage u = r.trace.usage();
  f.prompt_tokens = u.prompt_tokens;
  f.cached_tokens = u.cached_tokens;
  f.completion_tokens = u.completion_tokens;
  return TrialPlan{r.plan, std::nullopt, r.message, f};
}

/// A planner the tool can evaluate, chosen by --planner.
struct PlannerEntry {
  std::string_view name;
  std::string_view what;
  TrialPlan (*run)(const LoadedScene&, const TaskContext&, std::size_t trial, const PlannerSettings&, const Config&);
};

constexpr PlannerEntry planners[] = {
    {"exact", "the exact offline planner: A* search, fewest tuples, proven optimal within a node budget",
     run_exact},
    {"fault-model", "the model planner (BSP + IPBP) answered by an oracle with simulated faults (--model fault:RATE)",
     run_fault_model},
};

const PlannerEntry* find_planner(std::string_view name) {
  for (const auto& p : planners)
    if (p.name == name) return &p;
  return nullptr;
}

using bimanual_tool::parse_count;

/// Parses the command line; returns nothing (after printing why) when it cannot be used.
std::optional<Arguments> parse_arguments(int argc, char** argv) {
  Arguments args;
  bimanual_tool::ArgumentCursor arg(argc, argv, "bimanual-eval");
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
    } else if (name == "--scenes") {
      if (!value(args.scenes)) return std::nullopt;
    } else if (name == "--planner") {
      if (!value(args.planner)) return std::nullopt;
      args.planner_given = true;
    } else if (name == "--trials" || name == "--node-budget" || name == "--seed" || name == "--max-repairs") {
      if (!value(v)) return std::nullopt;
      std::size_t& target = name == "--trials"        ? args.trials
                            : name == "--node-budget" ? args.node_budget
                            : name == "--seed"        ? args.seed
                                                      : args.max_repairs;
      const bool zero_ok = name == "--seed" || name == "--max-repairs";
      if (!parse_count(v, target) || (target == 0 && !zero_ok)) {
        std::cerr << "bimanual-eval: " << name << " needs a whole number" << (zero_ok ? "" : " of at least 1")
                  << ", got '" << v << "'\n";
        return std::nullopt;
      }
    } else if (name == "--model") {
      if (!value(v)) return std::nullopt;
      double rate = -1.0;
      if (v.rfind("fault:", 0) == 0) {
        try {
          std::size_t used = 0;
          rate = std::stod(v.substr(6), &used);
          if (used != v.size() - 6) rate = -1.0;
        } catch (const std::exception&) {
          rate = -1.0;
        }
      }
      if (!(rate >= 0.0 && rate <= 1.0)) {
        std::cerr << "bimanual-eval: --model needs fault:RATE with RATE from 0 to 1 (simulated faults), got '" << v
                  << "'\n";
        return std::nullopt;
      }
      args.fault_rate = rate;
    } else if (name == "--ablations") {
      args.ablations = true;
    } else if (name == "--skills") {
      if (!value(v)) return std::nullopt;
      args.skills = v;
    } else {
      arg.unknown();
      return std::nullopt;
    }
  }
  if (args.help || args.list) return args;
  if (args.scenes.empty()) {
    std::cerr << "bimanual-eval: --scenes is required\n";
    return std::nullopt;
  }
  if (args.fault_rate && !args.planner_given) args.planner = "fault-model";
  if ((args.planner == "fault-model") != args.fault_rate.has_value()) {
    std::cerr << "bimanual-eval: --model fault:RATE goes with the model planner (fault-model) and only with it\n";
    return std::nullopt;
  }
  if (args.ablations && !args.fault_rate) {
    std::cerr << "bimanual-eval: --ablations needs --model fault:RATE\n";
    return std::nullopt;
  }
  if (!find_planner(args.planner)) {
    std::cerr << "bimanual-eval: unknown planner '" << args.planner << "' (--list-planners shows them)\n";
    return std::nullopt;
  }
  return args;
}

/// The outcome of one configuration on one scene-task.
struct Cell {
  std::size_t trials = 0;
  std::size_t successes = 0;
  std::size_t op_sum = 0;  // tuples over the successful trials
  std::vector<std::pair<std::size_t, std::string>> failures; // trial, why
  ModelFigures model;      // summed over the trials (the model planner only)
  std::size_t bound = 0;   // summed 1 + 2 x subgoals over the trials
  bool has_model = false;
};

/// One row of the table.
struct Row {
  std::string file;        // the scene file's name
  std::string scene;       // the scene's machine name
  std::string scene_label; // the scene's label
  std::string task;        // the task's instruction
  std::optional<std::size_t> optimal_op;
  std::string optimal_note;             // why the optimum is unknown
  std::vector<Cell> cells;              // one per configuration
};

/// Totals of one configuration over every row.
struct Totals {
  std::size_t trials = 0, successes = 0, ops = 0, calls = 0, repairs = 0, bound = 0, faults = 0;
  std::int64_t prompt_tokens = 0, cached_tokens = 0, completion_tokens = 0;
  [[nodiscard]] double success_rate() const { return trials ? static_cast<double>(successes) / static_cast<double>(trials) : 0.0; }
  [[nodiscard]] std::optional<double> op_mean() const {
    return successes ? std::optional<double>(static_cast<double>(ops) / static_cast<double>(successes)) : std::nullopt;
  }
  [[nodiscard]] double per_trial(double v) const { return trials ? v / static_cast<double>(trials) : 0.0; }
};

std::string fixed(double v, int decimals) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string pad(const std::string& s, std::size_t w) { return s.size() >= w ? s : s + std::string(w - s.size(), ' '); }

} // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  const std::optional<Arguments> args = parse_arguments(argc, argv);
  if (!args) {
    std::cerr << usage_text;
    return exit_unusable;
  }
  if (args->help) {
    std::cout << usage_text;
    return exit_all_succeeded;
  }
  if (args->list) {
    for (const auto& p : planners) std::cout << p.name << "  " << p.what << '\n';
    return exit_all_succeeded;
  }

  std::error_code ec;
  if (!fs::is_directory(args->scenes, ec)) {
    std::cerr << "bimanual-eval: " << args->scenes << ": not a readable folder\n";
    return exit_unusable;
  }
  std::vector<fs::path> files;
  for (fs::directory_iterator it(args->scenes, ec), end; !ec && it != end; it.increment(ec))
    if (it->path().extension() == ".json" && it->is_regular_file(ec)) files.push_back(it->path());
  if (ec) {
    std::cerr << "bimanual-eval: " << args->scenes << ": cannot list: " << ec.message() << '\n';
    return exit_unusable;
  }
  std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) { return a.filename() < b.filename(); });

  std::vector<LoadedScene> scenes;
  for (const fs::path& f : files) {
    try {
      LoadedScene s = bimanual_tool::load_scene_file(f.string());
      if (!s.world) {
        std::cerr << "bimanual-eval: note: skipping " << f.string() << " (no world truth)\n";
        continue;
      }
      scenes.push_back(std::move(s));
    } catch (const std::exception& e) {
      std::cerr << "bimanual-eval: " << e.what() << '\n';
      return exit_unusable;
    }
  }
  std::size_t task_count = 0;
  for (const auto& s : scenes) task_count += s.world->tasks().size();
  if (task_count == 0) {
    std::cerr << "bimanual-eval: " << args->scenes << ": no scene with world truth and tasks\n";
    return exit_unusable;
  }

  const PlannerEntry& planner = *find_planner(args->planner);
  const PlannerEntry& exact = *find_planner("exact");
  PlannerSettings settings;
  settings.node_budget = args->node_budget;
  settings.fault_rate = args->fault_rate.value_or(0.0);
  settings.seed = args->seed;

  // The configurations: one for the exact planner; with and without repair (and the ablations) for the model.
  std::vector<Config> configs;
  std::optional<bimanual::SkillLibrary> library;
  std::optional<bimanual::SkillChooser> chooser;
  if (args->fault_rate) {
    const std::string dir = args->skills.value_or(BIMANUAL_SKILLS_DIR);
    try {
      library = bimanual::load_skill_library(dir);
    } catch (const std::exception& e) {
      std::cerr << "bimanual-eval: cannot load the skill library: " << e.what() << '\n';
      return exit_unusable;
    }
    settings.library = &*library;
    chooser.emplace(*library);
    settings.skills = &*chooser;
    bimanual::PlannerOptions full;
    full.max_repairs = static_cast<unsigned>(args->max_repairs);
    configs.push_back({"with repair", full});
    bimanual::PlannerOptions no_repair = full;
    no_repair.repair = false;
    configs.push_back({"w/o repair", no_repair});
    if (args->ablations) {
      bimanual::PlannerOptions o = full;
      o.merging = false;
      configs.push_back({"w/o BSP merging", o});
      o = full;
      o.skill_rag = false;
      configs.push_back({"w/o Skill RAG", o});
      o = full;
      o.prompt.vpg_descriptors = false;
      configs.push_back({"w/o VPG descriptors", o});
    }
  } else {
    configs.push_back({std::string(planner.name), {}});
  }

  std::vector<Row> rows;
  std::size_t task_index = 0;
  for (const LoadedScene& s : scenes) {
    for (const bimanual::WorldTask& task : s.world->tasks()) {
      Row row;
      row.file = fs::path(s.path).filename().string();
      row.scene = s.scene.name;
      row.scene_label = s.scene.label.empty() ? s.scene.name : s.scene.label;
      row.task = task.instruction;
      TrialPlan reference;
      try {
        reference = exact.run(s, TaskContext{&task, task_index, nullptr}, 0, settings, configs.front());
      } catch (const std::exception& e) {
        reference.message = std::string("the exact planner failed: ") + e.what();
      }
      const TaskContext context{&task, task_index, &reference};
      for (const Config& config : configs) {
        Cell cell;
        cell.trials = args->trials;
        for (std::size_t trial = 0; trial < args->trials; ++trial) {
          TrialPlan tp;
          if (&planner == &exact) {
            tp = reference;
          } else {
            try {
              tp = planner.run(s, context, trial, settings, config);
            } catch (const std::exception& e) {
              tp.message = std::string("the planner failed: ") + e.what();
            }
          }
          if (tp.model) {
            cell.has_model = true;
            cell.model.calls += tp.model->calls;
            cell.model.repairs += tp.model->repairs;
            cell.model.faults += tp.model->faults;
            cell.model.prompt_tokens += tp.model->prompt_tokens;
            cell.model.cached_tokens += tp.model->cached_tokens;
            cell.model.completion_tokens += tp.model->completion_tokens;
            cell.bound += 1 + 2 * tp.model->subgoals;
          }
          if (!tp.plan) {
            cell.failures.emplace_back(trial, "no plan: " + tp.message);
            continue;
          }
          bimanual::SymbolicSimulator sim(s.scene, *s.world);
          const bimanual::SimulationReport report = sim.run(*tp.plan, &task);
          if (report.ok()) {
            ++cell.successes;
            cell.op_sum += tp.plan->operations();
          } else {
            std::string why = report.violations.empty() ? std::string("the goal was not judged")
                                                        : std::string(bimanual::to_string(report.violations.front().code)) +
                                                              ": " + report.violations.front().message;
            if (report.violations.size() > 1) why += " (and " + std::to_string(report.violations.size() - 1) + " more)";
            cell.failures.emplace_back(trial, why);
          }
        }
        row.cells.push_back(std::move(cell));
      }
      if (reference.plan && reference.proven_optimal.value_or(false))
        row.optimal_op = reference.plan->operations();
      else
        row.optimal_note = reference.message;
      rows.push_back(std::move(row));
      ++task_index;
    }
  }

  // Totals per configuration: Succ. over every trial; Op. over every successful trial; optimal Op. over the
  // tasks whose optimum is known.
  std::vector<Totals> totals(configs.size());
  std::size_t known = 0, optimal_sum = 0;
  for (const Row& r : rows) {
    for (std::size_t c = 0; c < configs.size(); ++c) {
      const Cell& cell = r.cells[c];
      Totals& t = totals[c];
      t.trials += cell.trials;
      t.successes += cell.successes;
      t.ops += cell.op_sum;
      t.calls += cell.model.calls;
      t.repairs += cell.model.repairs;
      t.bound += cell.bound;
      t.faults += cell.model.faults;
      t.prompt_tokens += cell.model.prompt_tokens;
      t.cached_tokens += cell.model.cached_tokens;
      t.completion_tokens += cell.model.completion_tokens;
    }
    if (r.optimal_op) {
      ++known;
      optimal_sum += *r.optimal_op;
    }
  }
  const std::optional<double> optimal_mean =
      known ? std::optional<double>(static_cast<double>(optimal_sum) / static_cast<double>(known)) : std::nullopt;
  const bool model = args->fault_rate.has_value();
  const auto nullable = [](const std::optional<double>& v) {
    return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
  };

  if (args->json) {
    nlohmann::ordered_json j;
    j["format"] = "bimanual-eval/1";
    j["planner"] = std::string(planner.name);
    j["trials"] = args->trials;
    j["scenes"] = args->scenes;
    if (model) {
      j["faults"] = {{"simulated", true}, {"rate", *args->fault_rate}, {"seed", args->seed},
                     {"max_repairs", args->max_repairs}};
      nlohmann::ordered_json names = nlohmann::ordered_json::array();
      for (const Config& c : configs) names.push_back(c.label);
      j["configurations"] = std::move(names);
    }
    const auto cell_json = [&](const Cell& cell, nlohmann::ordered_json& x) {
      x["trials"] = cell.trials;
      x["successes"] = cell.successes;
      x["success_rate"] = static_cast<double>(cell.successes) / static_cast<double>(cell.trials);
      x["op_mean"] = cell.successes ? nlohmann::ordered_json(static_cast<double>(cell.op_sum) / static_cast<double>(cell.successes))
                                    : nlohmann::ordered_json(nullptr);
      if (cell.has_model) {
        const double n = static_cast<double>(cell.trials);
        x["calls_per_plan"] = static_cast<double>(cell.model.calls) / n;
        x["repairs_per_plan"] = static_cast<double>(cell.model.repairs) / n;
        x["call_bound_per_plan"] = static_cast<double>(cell.bound) / n;
        x["faults_per_plan"] = static_cast<double>(cell.model.faults) / n;
        x["prompt_tokens_per_plan"] = static_cast<double>(cell.model.prompt_tokens) / n;
        x["cached_tokens_per_plan"] = static_cast<double>(cell.model.cached_tokens) / n;
        x["completion_tokens_per_plan"] = static_cast<double>(cell.model.completion_tokens) / n;
      }
      nlohmann::ordered_json failures = nlohmann::ordered_json::array();
      for (const auto& [trial, why] : cell.failures) failures.push_back({{"trial", trial}, {"reason", why}});
      x["failures"] = std::move(failures);
    };
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (const Row& r : rows) {
      nlohmann::ordered_json x;
      x["scene"] = r.scene;
      x["scene_label"] = r.scene_label;
      x["file"] = r.file;
      x["task"] = r.task;
      cell_json(r.cells.front(), x);
      x["optimal_op"] = r.optimal_op ? nlohmann::ordered_json(*r.optimal_op) : nlohmann::ordered_json(nullptr);
      if (!r.optimal_op) x["optimal_note"] = r.optimal_note;
      if (model) {
        nlohmann::ordered_json by = nlohmann::ordered_json::object();
        for (std::size_t c = 0; c < configs.size(); ++c) {
          nlohmann::ordered_json y;
          cell_json(r.cells[c], y);
          by[configs[c].label] = std::move(y);
        }
        x["by_configuration"] = std::move(by);
      }
      list.push_back(std::move(x));
    }
    j["rows"] = std::move(list);
    const auto totals_json = [&](const Totals& t) {
      nlohmann::ordered_json avg;
      avg["tasks"] = rows.size();
      avg["trials"] = t.trials;
      avg["successes"] = t.successes;
      avg["success_rate"] = t.success_rate();
      avg["op_mean"] = nullable(t.op_mean());
      avg["optimal_op_mean"] = nullable(optimal_mean);
      if (model) {
        avg["calls_per_plan"] = t.per_trial(static_cast<double>(t.calls));
        avg["repairs_per_plan"] = t.per_trial(static_cast<double>(t.repairs));
        avg["call_bound_per_plan"] = t.per_trial(static_cast<double>(t.bound));
        avg["faults_per_plan"] = t.per_trial(static_cast<double>(t.faults));
        avg["prompt_tokens_per_plan"] = t.per_trial(static_cast<double>(t.prompt_tokens));
        avg["cached_tokens_per_plan"] = t.per_trial(static_cast<double>(t.cached_tokens));
        avg["completion_tokens_per_plan"] = t.per_trial(static_cast<double>(t.completion_tokens));
      }
      return avg;
    };
    j["average"] = totals_json(totals.front());
    if (model) {
      nlohmann::ordered_json by = nlohmann::ordered_json::object();
      for (std::size_t c = 0; c < configs.size(); ++c) by[configs[c].label] = totals_json(totals[c]);
      j["average_by_configuration"] = std::move(by);
    }
    std::cout << j.dump(2) << '\n';
  } else {
    const auto print_table = [](const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& lines) {
      std::vector<std::size_t> w(header.size());
      for (std::size_t c = 0; c < header.size(); ++c) {
        w[c] = header[c].size();
        for (const auto& l : lines) w[c] = std::max(w[c], l[c].size());
      }
      const auto print = [&](const std::vector<std::string>& l) {
        std::string out;
        for (std::size_t c = 0; c < l.size(); ++c) out += (c ? "  " : "") + (c + 1 < l.size() ? pad(l[c], w[c]) : l[c]);
        std::cout << out << '\n';
      };
      print(header);
      for (const auto& l : lines) print(l);
    };
    const auto succ = [](std::size_t ok, std::size_t n) { return std::to_string(ok) + "/" + std::to_string(n); };
    const auto op = [](const Cell& c) {
      return c.successes ? fixed(static_cast<double>(c.op_sum) / static_cast<double>(c.successes), 2) : std::string("-");
    };
    if (model) {
      std::cout << "Planner: model (BSP + IPBP), answered by an oracle from the exact planner's plans with SIMULATED faults\n"
                << "at " << fixed(100.0 * *args->fault_rate, 1) << "% per answer (seed " << args->seed << "), at most "
                << args->max_repairs << " repairs per stage and subgoal; " << args->trials << " trial"
                << (args->trials == 1 ? "" : "s") << " per scene-task, " << rows.size() << " scene-tasks in "
                << args->scenes << ".\nThe faults are simulated, not a real model's mistakes (docs/fault_model.md).\n\n";
      std::vector<std::vector<std::string>> lines;
      for (const Row& r : rows) {
        const Cell& a = r.cells[0];
        const Cell& b = r.cells[1];
        const double n = static_cast<double>(a.trials);
        lines.push_back({r.scene_label + " / " + r.task, succ(a.successes, a.trials), op(a), succ(b.successes, b.trials),
                         op(b), fixed(static_cast<double>(a.model.calls) / n, 2),
                         fixed(static_cast<double>(a.bound) / n, 1),
                         fixed(static_cast<double>(a.model.prompt_tokens + a.model.completion_tokens) / n, 0),
                         r.optimal_op ? std::to_string(*r.optimal_op) : "?"});
      }
      const Totals& a = totals[0];
      const Totals& b = totals[1];
      lines.push_back({"Average", fixed(100.0 * a.success_rate(), 2) + "%", a.op_mean() ? fixed(*a.op_mean(), 2) : "-",
                       fixed(100.0 * b.success_rate(), 2) + "%", b.op_mean() ? fixed(*b.op_mean(), 2) : "-",
                       fixed(a.per_trial(static_cast<double>(a.calls)), 2),
                       fixed(a.per_trial(static_cast<double>(a.bound)), 1),
                       fixed(a.per_trial(static_cast<double>(a.prompt_tokens + a.completion_tokens)), 0),
                       optimal_mean ? fixed(*optimal_mean, 2) : "?"});
      print_table({"Scene-Task", "Succ. (repair)", "Op.", "Succ. (no repair)", "Op.", "Calls/plan", "1+2xSubgoals",
                   "Tokens/plan", "Optimal Op."},
                  lines);
      std::cout << "\nCalls/plan counts every model call with repairs (with repair); 1+2xSubgoals is the call budget\n"
                << "before repairs. Tokens are the oracle's estimate (characters / 4), not a tokenizer's count.\n\n";
      std::vector<std::vector<std::string>> summary;
      for (std::size_t c = 0; c < configs.size(); ++c) {
        const Totals& t = totals[c];
        summary.push_back({configs[c].label, fixed(100.0 * t.success_rate(), 2) + "%",
                           t.op_mean() ? fixed(*t.op_mean(), 2) : "-", fixed(t.per_trial(static_cast<double>(t.calls)), 2),
                           fixed(t.per_trial(static_cast<double>(t.repairs)), 2),
                           fixed(t.per_trial(static_cast<double>(t.faults)), 2),
                           fixed(t.per_trial(static_cast<double>(t.prompt_tokens)), 0),
                           fixed(t.per_trial(static_cast<double>(t.cached_tokens)), 0),
                           fixed(t.per_trial(static_cast<double>(t.completion_tokens)), 0)});
      }
      print_table({"Configuration", "Succ.", "Op.", "Calls/plan", "Repairs/plan", "Faults/plan", "Prompt tok.",
                   "Cached tok.", "Completion tok."},
                  summary);
    } else {
      std::vector<std::vector<std::string>> lines;
      for (const Row& r : rows)
        lines.push_back({r.scene_label + " / " + r.task, succ(r.cells[0].successes, r.cells[0].trials), op(r.cells[0]),
                         r.optimal_op ? std::to_string(*r.optimal_op) : "?"});
      const Totals& t = totals[0];
      lines.push_back({"Average", fixed(100.0 * t.success_rate(), 2) + "%", t.op_mean() ? fixed(*t.op_mean(), 2) : "-",
                       optimal_mean ? fixed(*optimal_mean, 2) : "?"});
      std::cout << "Planner: " << planner.name << ", " << args->trials << " trial" << (args->trials == 1 ? "" : "s")
                << " per scene-task, " << rows.size() << " scene-tasks in " << args->scenes << "\n\n";
      print_table({"Scene-Task", "Succ.", "Op.", "Optimal Op."}, lines);
    }
    bool any = false;
    for (const Row& r : rows)
      for (const auto& [trial, why] : r.cells[0].failures) {
        if (!any) std::cout << "\nFailures" << (model ? " (with repair)" : "") << ":\n";
        any = true;
        std::cout << "  " << r.scene_label << " / " << r.task << ", trial " << trial + 1 << ": " << why << '\n';
      }
    for (const Row& r : rows)
      if (!r.optimal_op) std::cout << "\nOptimal Op. unknown for " << r.scene_label << " / " << r.task << ": " << r.optimal_note << '\n';
  }
  std::cout.flush();
  return totals.front().successes == totals.front().trials ? exit_all_succeeded : exit_some_failed;
}
