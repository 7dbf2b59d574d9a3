// Example 4: the model-driven planner with your own model client. Anything with
// `ChatResponse chat(const ChatRequest&)` is a ModelClient: wrap your engine's LLM call in it, or use
// `bimanual::openai_client` (link bimanual::openai) for any OpenAI-compatible server. This example runs
// offline: its "model" wraps the oracle (answers derived from the exact planner) and, to show the repair
// loop, answers the first tuple request with the left hand reaching across into the right zone.
//   example_04_plan_with_your_model [scene.json] ["task"]
#include <bimanual/eval/oracle_model.hpp>
#include <bimanual/io/navigation.hpp>
#include <bimanual/io/world.hpp>
#include <bimanual/planning/planner.hpp>
#include <bimanual/render/plan_table.hpp>
#include <bimanual/skills/library.hpp>

#include <cstdio>
#include <exception>
#include <string>

namespace {

/// A model client: here a stand-in that lets the oracle answer and spoils one answer on purpose.
struct my_model {
  bimanual::OracleModel oracle;
  bool spoiled = false;

  bimanual::ChatResponse chat(const bimanual::ChatRequest& request) {
    bimanual::ChatResponse answer = oracle.chat(request);
    if (!spoiled && request.schema && request.schema->name == bimanual::tuples_schema_name) {
      spoiled = true;
      // Swap the hands of the first tuple: the rules reject it and the planner asks for a repair.
      nlohmann::json j = nlohmann::json::parse(answer.text);
      std::swap(j["tuples"][0]["right"], j["tuples"][0]["left"]);
      answer.text = j.dump();
    }
    return answer;
  }
};

} // namespace

int main(int argc, char** argv) {
  using namespace bimanual;
  const std::string path = argc > 1 ? argv[1] : std::string(BIMANUAL_SOURCE_DIR) + "/examples/scenes/store.json";
  const std::string task = argc > 2 ? argv[2] : "heat a lunch box";
  try {
    const io::SceneWithWorld loaded = io::load_scene_with_world(path);
    const SceneNavigator navigator(io::load_navigation(path));
    if (!loaded.world) {
      std::fprintf(stderr, "%s has no world truth: the stand-in model needs it (a real model does not)\n", path.c_str());
      return 2;
    }
    const SkillLibrary skills = load_skill_library(BIMANUAL_SKILLS_DIR);
    const SkillChooser chooser(skills);  // names the oracle's skills canonically
    my_model model{OracleModel(loaded.scene, *loaded.world, task, navigator, OracleOptions{&chooser, {}})};
    basic_planner planner(model, skills, HashingEmbedder{}, navigator);
    const PlannerResult r = planner.plan(loaded.scene, task, &*loaded.world);
    for (const ModelCall& call : r.trace.calls)
      std::printf("call %-12s subgoal %-2s repair %u  %s\n", std::string(to_string(call.stage)).c_str(),
                  call.subgoal ? std::to_string(*call.subgoal + 1).c_str() : "-", call.repair,
                  call.accepted() ? "accepted" : ("rejected: " + call.rejection.substr(0, 90)).c_str());
    if (!r.ok()) {
      std::fprintf(stderr, "no plan (%s): %s\n", std::string(to_string(r.failure)).c_str(), r.message.c_str());
      return 1;
    }
    std::printf("\n%s", plan_table(*r.plan, loaded.scene).c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
}
