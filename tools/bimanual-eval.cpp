// bimanual-eval: runs a planner over every task of every scene with world truth in a folder, N trials each,
// checks each plan with the symbolic simulator and prints the paper's Table I (Scene-Task, Succ., Op.) with
// an average row, plus the optimal Op. of each task from the exact planner; --json prints the same as JSON.
// Planners are chosen by name (--planner). Exit status: 0 every trial succeeded, 1 some trial failed,
// 2 unusable input. docs/tools.md describes the options and the output.
#include <bimanual/core.hpp>
#include <bimanual/error.hpp>
#include <bimanual/io/detail/reader.hpp>
#include <bimanual/io/navigation.hpp>
#include <bimanual/io/scene.hpp>
#include <bimanual/io/world.hpp>
#include <bimanual/navigation/scene_navigator.hpp>
#include <bimanual/world/search.hpp>
#include <bimanual/world/simulator.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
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
    "  --list-planners    list the planners and exit\n"
    "  -h, --help         show this text\n"
    "\n"
    "Exit status: 0 every trial succeeded, 1 some trial failed, 2 unusable input.\n";

struct Arguments {
  std::string scenes;
  std::size_t trials = 1;
  std::string planner = "exact";
  bool json = false;
  std::size_t node_budget = bimanual::SearchOptions{}.node_budget;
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

/// What every planner is given besides the scene, the task and the trial number.
struct PlannerSettings {
  std::size_t node_budget = 0;
};

/// What a planner answers for one trial.
struct TrialPlan {
  std::optional<bimanual::Plan> plan; // nothing: the planner gave no plan
  std::optional<bool> proven_optimal; // known for the exact planner
  std::string message;                // why there is no plan, or what was found
};

/// The exact offline planner (deterministic: every trial gives the same plan).
TrialPlan run_exact(const LoadedScene& s, const bimanual::WorldTask& task, std::size_t /*trial*/,
                    const PlannerSettings& settings) {
  bimanual::SymbolicSimulator sim(s.scene, *s.world);
  const bimanual::SceneNavigator nav(s.grid);
  bimanual::SearchOptions options;
  options.node_budget = settings.node_budget;
  const bimanual::SearchResult r = bimanual::search_plan(sim, task, nav, options);
  return TrialPlan{r.plan, r.proven_optimal(), r.message};
}

/// A planner the tool can evaluate, chosen by --planner.
struct PlannerEntry {
  std::string_view name;
  std::string_view what;
  TrialPlan (*run)(const LoadedScene&, const bimanual::WorldTask&, std::size_t trial, const PlannerSettings&);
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
        std::cerr << "bimanual-eval: " << name << " needs a value\n";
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
    } else if (name == "--scenes") {
      if (!value(args.scenes)) return std::nullopt;
    } else if (name == "--planner") {
      if (!value(args.planner)) return std::nullopt;
    } else if (name == "--trials" || name == "--node-budget") {
      if (!value(v)) return std::nullopt;
      std::size_t& target = name == "--trials" ? args.trials : args.node_budget;
      if (!parse_count(v, target) || target == 0) {
        std::cerr << "bimanual-eval: " << name << " needs a whole number of at least 1, got '" << v << "'\n";
        return std::nullopt;
      }
    } else {
      std::cerr << "bimanual-eval: unknown argument '" << a << "'\n";
      return std::nullopt;
    }
  }
  if (args.help || args.list) return args;
  if (args.scenes.empty()) {
    std::cerr << "bimanual-eval: --scenes is required\n";
    return std::nullopt;
  }
  if (!find_planner(args.planner)) {
    std::cerr << "bimanual-eval: unknown planner '" << args.planner << "' (--list-planners shows them)\n";
    return std::nullopt;
  }
  return args;
}

/// One row of the table.
struct Row {
  std::string file;        // the scene file's name
  std::string scene;       // the scene's machine name
  std::string scene_label; // the scene's label
  std::string task;        // the task's instruction
  std::size_t trials = 0;
  std::size_t successes = 0;
  std::size_t op_sum = 0;  // tuples over the successful trials
  std::optional<std::size_t> optimal_op;
  std::string optimal_note;             // why the optimum is unknown
  std::vector<std::pair<std::size_t, std::string>> failures; // trial, why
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
      LoadedScene s = load(f.string());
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

  std::vector<Row> rows;
  for (const LoadedScene& s : scenes) {
    for (const bimanual::WorldTask& task : s.world->tasks()) {
      Row row;
      row.file = fs::path(s.path).filename().string();
      row.scene = s.scene.name;
      row.scene_label = s.scene.label.empty() ? s.scene.name : s.scene.label;
      row.task = task.instruction;
      row.trials = args->trials;
      std::optional<TrialPlan> reference;
      for (std::size_t trial = 0; trial < args->trials; ++trial) {
        TrialPlan tp;
        try {
          tp = planner.run(s, task, trial, settings);
        } catch (const std::exception& e) {
          tp.message = std::string("the planner failed: ") + e.what();
        }
        if (&planner == &exact && !reference) reference = tp;
        if (!tp.plan) {
          row.failures.emplace_back(trial, "no plan: " + tp.message);
          continue;
        }
        bimanual::SymbolicSimulator sim(s.scene, *s.world);
        const bimanual::SimulationReport report = sim.run(*tp.plan, &task);
        if (report.ok()) {
          ++row.successes;
          row.op_sum += tp.plan->operations();
        } else {
          std::string why = report.violations.empty() ? std::string("the goal was not judged")
                                                      : std::string(bimanual::to_string(report.violations.front().code)) +
                                                            ": " + report.violations.front().message;
          if (report.violations.size() > 1) why += " (and " + std::to_string(report.violations.size() - 1) + " more)";
          row.failures.emplace_back(trial, why);
        }
      }
      if (!reference) reference = exact.run(s, task, 0, settings);
      if (reference->plan && reference->proven_optimal.value_or(false))
        row.optimal_op = reference->plan->operations();
      else
        row.optimal_note = reference->message;
      rows.push_back(std::move(row));
    }
  }

  // The average row: Succ. over every trial; Op. over every successful trial; optimal Op. over the tasks whose
  // optimum is known.
  std::size_t all_trials = 0, all_successes = 0, all_ops = 0, known = 0, optimal_sum = 0;
  for (const Row& r : rows) {
    all_trials += r.trials;
    all_successes += r.successes;
    all_ops += r.op_sum;
    if (r.optimal_op) {
      ++known;
      optimal_sum += *r.optimal_op;
    }
  }
  const double success_rate = all_trials ? static_cast<double>(all_successes) / static_cast<double>(all_trials) : 0.0;
  const std::optional<double> op_mean =
      all_successes ? std::optional<double>(static_cast<double>(all_ops) / static_cast<double>(all_successes)) : std::nullopt;
  const std::optional<double> optimal_mean =
      known ? std::optional<double>(static_cast<double>(optimal_sum) / static_cast<double>(known)) : std::nullopt;

  if (args->json) {
    nlohmann::ordered_json j;
    j["format"] = "bimanual-eval/1";
    j["planner"] = std::string(planner.name);
    j["trials"] = args->trials;
    j["scenes"] = args->scenes;
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (const Row& r : rows) {
      nlohmann::ordered_json x;
      x["scene"] = r.scene;
      x["scene_label"] = r.scene_label;
      x["file"] = r.file;
      x["task"] = r.task;
      x["trials"] = r.trials;
      x["successes"] = r.successes;
      x["success_rate"] = static_cast<double>(r.successes) / static_cast<double>(r.trials);
      x["op_mean"] = r.successes ? nlohmann::ordered_json(static_cast<double>(r.op_sum) / static_cast<double>(r.successes))
                                 : nlohmann::ordered_json(nullptr);
      x["optimal_op"] = r.optimal_op ? nlohmann::ordered_json(*r.optimal_op) : nlohmann::ordered_json(nullptr);
      if (!r.optimal_op) x["optimal_note"] = r.optimal_note;
      nlohmann::ordered_json failures = nlohmann::ordered_json::array();
      for (const auto& [trial, why] : r.failures) failures.push_back({{"trial", trial}, {"reason", why}});
      x["failures"] = std::move(failures);
      list.push_back(std::move(x));
    }
    j["rows"] = std::move(list);
    nlohmann::ordered_json avg;
    avg["tasks"] = rows.size();
    avg["trials"] = all_trials;
    avg["successes"] = all_successes;
    avg["success_rate"] = success_rate;
    avg["op_mean"] = op_mean ? nlohmann::ordered_json(*op_mean) : nlohmann::ordered_json(nullptr);
    avg["optimal_op_mean"] = optimal_mean ? nlohmann::ordered_json(*optimal_mean) : nlohmann::ordered_json(nullptr);
    j["average"] = std::move(avg);
    std::cout << j.dump(2) << '\n';
  } else {
    std::vector<std::array<std::string, 4>> lines;
    for (const Row& r : rows)
      lines.push_back({r.scene_label + " / " + r.task, std::to_string(r.successes) + "/" + std::to_string(r.trials),
                       r.successes ? fixed(static_cast<double>(r.op_sum) / static_cast<double>(r.successes), 2) : "-",
                       r.optimal_op ? std::to_string(*r.optimal_op) : "?"});
    lines.push_back({"Average", fixed(100.0 * success_rate, 2) + "%", op_mean ? fixed(*op_mean, 2) : "-",
                     optimal_mean ? fixed(*optimal_mean, 2) : "?"});
    const std::array<std::string, 4> header{"Scene-Task", "Succ.", "Op.", "Optimal Op."};
    std::array<std::size_t, 4> w{};
    for (std::size_t c = 0; c < 4; ++c) {
      w[c] = header[c].size();
      for (const auto& l : lines) w[c] = std::max(w[c], l[c].size());
    }
    std::cout << "Planner: " << planner.name << ", " << args->trials << " trial" << (args->trials == 1 ? "" : "s")
              << " per scene-task, " << rows.size() << " scene-tasks in " << args->scenes << "\n\n";
    const auto print = [&](const std::array<std::string, 4>& l) {
      std::cout << pad(l[0], w[0]) << "  " << pad(l[1], w[1]) << "  " << pad(l[2], w[2]) << "  " << l[3] << '\n';
    };
    print(header);
    for (std::size_t i = 0; i + 1 < lines.size(); ++i) print(lines[i]);
    print(lines.back());
    bool any = false;
    for (const Row& r : rows)
      for (const auto& [trial, why] : r.failures) {
        if (!any) std::cout << "\nFailures:\n";
        any = true;
        std::cout << "  " << r.scene_label << " / " << r.task << ", trial " << trial + 1 << ": " << why << '\n';
      }
    for (const Row& r : rows)
      if (!r.optimal_op) std::cout << "\nOptimal Op. unknown for " << r.scene_label << " / " << r.task << ": " << r.optimal_note << '\n';
  }
  std::cout.flush();
  return all_successes == all_trials ? exit_all_succeeded : exit_some_failed;
}
