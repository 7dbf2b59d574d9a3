// bimanual-check: checks a plan file against a scene file with the planner rules.
// Prints one JSON line per violation, {"tuple", "hand", "code", "message"}, on standard output.
// Exit status: 0 no violation, 1 violations, 2 unusable input (usage, unreadable or invalid file).
#include <bimanual/core.hpp>
#include <bimanual/error.hpp>
#include <bimanual/io/plan.hpp>
#include <bimanual/io/scene.hpp>
#include <bimanual/io/world.hpp>
#include <bimanual/planning/check.hpp>
#include <bimanual/world/simulator.hpp>

#include "cli.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <exception>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace {

constexpr int exit_valid = 0;
constexpr int exit_violations = 1;
constexpr int exit_unusable = 2;

constexpr std::string_view usage_text =
    "usage: bimanual-check --scene SCENE.json --plan PLAN.json [--task TEXT] [--stop-at-first]\n"
    "\n"
    "Checks a plan (bimanual-plan/1) against a scene (bimanual-scene/1) with the planner rules:\n"
    "the subgoals are walked in order, each tuple is judged against the hand state and the points\n"
    "sampled at the subgoal's stance, then applied. When the scene has world truth (a \"world\"\n"
    "section), the symbolic simulator judges the plan instead: the planner rules plus\n"
    "precondition_unmet, conflicts between the hands' effects, and goal_unmet for the plan's task\n"
    "(its \"task\" text matched to the scene's task instructions and aliases, ignoring case).\n"
    "\n"
    "Prints one JSON line per violation on standard output:\n"
    "  {\"tuple\": 0, \"hand\": \"left|right|both\", \"code\": \"...\", \"message\": \"...\"}\n"
    "\n"
    "Options:\n"
    "  --scene PATH       the scene file\n"
    "  --plan PATH        the plan file\n"
    "  --task TEXT        judge the goal of this task instead of the plan's \"task\" field\n"
    "  --stop-at-first    stop after the first tuple that has a violation\n"
    "  -h, --help         show this text\n"
    "\n"
    "Exit status: 0 no violation, 1 violations, 2 unusable input (the reason goes to standard error).\n";

struct Arguments {
  std::string scene;
  std::string plan;
  std::optional<std::string> task;
  bool stop_at_first = false;
  bool help = false;
};

/// Parses the command line; returns nothing (after printing why) when it cannot be used.
std::optional<Arguments> parse_arguments(int argc, char** argv) {
  Arguments args;
  bimanual_tool::ArgumentCursor arg(argc, argv, "bimanual-check");
  while (arg.next()) {
    const std::string_view name = arg.name();
    if (name == "-h" || name == "--help") {
      args.help = true;
    } else if (name == "--stop-at-first") {
      args.stop_at_first = true;
    } else if (name == "--scene") {
      if (!arg.value(args.scene)) return std::nullopt;
    } else if (name == "--plan") {
      if (!arg.value(args.plan)) return std::nullopt;
    } else if (name == "--task") {
      std::string text;
      if (!arg.value(text)) return std::nullopt;
      args.task = std::move(text);
    } else {
      arg.unknown();
      return std::nullopt;
    }
  }
  if (args.help) return args;
  if (args.scene.empty() || args.plan.empty()) {
    std::cerr << "bimanual-check: both --scene and --plan are required\n";
    return std::nullopt;
  }
  return args;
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
    return exit_valid;
  }

  bimanual::Scene scene;
  std::optional<bimanual::WorldTruth> world;
  bimanual::Plan plan;
  try {
    bimanual::io::SceneWithWorld loaded = bimanual::io::load_scene_with_world(args->scene);
    scene = std::move(loaded.scene);
    world = std::move(loaded.world);
    plan = bimanual::io::load_plan(args->plan);
  } catch (const bimanual::error& e) {
    std::cerr << "bimanual-check: " << e.what() << '\n';
    return exit_unusable;
  } catch (const std::exception& e) {
    std::cerr << "bimanual-check: cannot use the input: " << e.what() << '\n';
    return exit_unusable;
  }
  if (!plan.scene.empty() && plan.scene != scene.name)
    std::cerr << "bimanual-check: note: the plan names scene \"" << plan.scene << "\", the scene file is \""
              << scene.name << "\"\n";

  const auto print = [](const bimanual::Violation& v) {
    nlohmann::ordered_json line;
    line["tuple"] = v.tuple;
    line["hand"] = std::string(bimanual::to_string(v.hand));
    line["code"] = std::string(bimanual::to_string(v.code));
    line["message"] = v.message;
    std::cout << line.dump() << '\n';
  };

  if (world) {
    const std::string& task_text = args->task ? *args->task : plan.task;
    const bimanual::WorldTask* task = world->find_task(task_text);
    if (!task && !world->tasks().empty()) {
      std::cerr << "bimanual-check: " << (args->task ? std::string("--task") : args->plan + ": $.task")
                << ": expected one of the scene's tasks (" << world->task_list() << "), got \"" << task_text
                << "\"\n";
      return exit_unusable;
    }
    bimanual::SymbolicSimulator simulator(std::move(scene), std::move(*world));
    bimanual::RunOptions run_options;
    run_options.stop_at_first_violation = args->stop_at_first;
    const bimanual::SimulationReport report = simulator.run(plan, task, run_options);
    for (const bimanual::Violation& v : report.violations) print(v);
    std::cout.flush();
    return report.violations.empty() ? exit_valid : exit_violations;
  }

  bimanual::CheckOptions options;
  options.stop_at_first_violation = args->stop_at_first;
  const bimanual::CheckSummary summary = bimanual::check_plan(
      scene, plan, print, options);
  std::cout.flush();
  return summary.violations == 0 ? exit_valid : exit_violations;
}
