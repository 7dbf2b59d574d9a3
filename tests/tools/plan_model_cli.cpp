// Runs the built bimanual-plan program with the model planner against a loopback OpenAI-compatible server that
// this suite starts: answers from the oracle (store scene) or from the reading fixture model (scenes without
// world truth, and the kitchen scene VPG generates). Recording and replaying a cassette, the --json figures,
// the trace file, an unreachable server (exit 5) and the option combinations that are refused (exit 2).
#include <bimanual/eval/oracle_model.hpp>
#include <bimanual/grounding/vpg.hpp>
#include <bimanual/io/plan.hpp>
#include <bimanual/planning/check.hpp>

#include "grounding/kitchen.hpp"
#include "support/example_scenes.hpp"
#include "support/loopback_server.hpp"
#include "support/loopback_model.hpp"
#include "support/reading_model.hpp"
#include "support/run_tool.hpp"

#include <nlohmann/json.hpp>

#include <doctest/doctest.h>


#include <memory>
#include <optional>
#include <string>
#include <vector>

using namespace bimanual;
using namespace bimanual::test;

namespace {

std::string scene_path(const std::string& stem) { return example_scene_path(stem); }

tool_run plan(const std::vector<std::string>& args) { return run_tool("bimanual-plan", args); }

/// A loopback server answering "heat a lunch box" of the store from the oracle.
struct oracle_server {
  loopback_server server;
  std::shared_ptr<OracleModel> oracle;
  oracle_server() {
    const example_scene s = load_example_scene("store");
    oracle = std::make_shared<OracleModel>(s.scene, s.truth, "heat a lunch box", s.nav);
    serve_fixture_model(server, oracle);
  }
};


/// The number N of the "Model calls: N (...)" line.
std::size_t model_calls_line(const std::string& out) {
  const auto at = out.find("Model calls: ");
  REQUIRE(at != std::string::npos);
  return std::stoul(out.substr(at + 13));
}

/// "buy two bottles of coke" in the convenience store (no world truth), as a model would answer it: open the
/// fridge, take two bottles, put them on the checkout counter and pay.
reading_script convenience_script() {
  reading_script s;
  s.subgoals.push_back({"fridge", "open the fridge door", "pull a handle to open a door",
                        {{"drinks_fridge", "handle", Primitive::pull, Hand::right}}});
  s.subgoals.push_back({"fridge", "grab a bottle of coke", "grab an item with one hand",
                        {{"coke_bottle_1", "body", Primitive::grasp, Hand::right}}});
  s.subgoals.push_back({"fridge", "grab another bottle of coke", "grab an item with the other hand",
                        {{"coke_bottle_2", "body", Primitive::grasp, Hand::right}}}); // left zone: the left hand
  s.subgoals.push_back({"checkout", "put the bottles on the counter", "put held items on a surface",
                        {{"checkout_counter", "surface", Primitive::put, Hand::right},
                         {"checkout_counter", "surface", Primitive::put, Hand::left}}});
  s.subgoals.push_back({"checkout", "pay at the payment terminal", "press a button",
                        {{"payment_terminal", "button", Primitive::press, Hand::right}}});
  return s;
}

} // namespace

TEST_CASE("bimanual-plan --model-url plans over HTTP, records a cassette and replays it bit for bit") {
  scratch_dir tmp("plan_model_cli");
  const std::string cassette = tmp.file("cassette.json").string();
  const std::string trace = tmp.file("trace.json").string();
  auto srv = std::make_unique<oracle_server>();
  const tool_run live = plan({"--scene", scene_path("store"), "--task", "heat a lunch box", "--model-url",
                              srv->server.base_url(), "--record", cassette, "--trace", trace});
  INFO(live.err);
  REQUIRE(live.status == 0);
  CHECK(contains(live.out, "Plan for \"heat a lunch box\""));
  CHECK(contains(live.out, "tuple  hand   action"));
  CHECK(contains(live.out, "\nOp. " + std::to_string(srv->oracle->plan().operations()) + " "));
  CHECK(contains(live.out, "Model calls: "));
  CHECK(contains(live.out, "Goal: judged by the scene's world truth and met"));
  const std::size_t calls = model_calls_line(live.out);
  CHECK(calls == srv->server.request_count());
  CHECK(calls == srv->oracle->calls());

  // The trace: one entry per call, and totals.
  const nlohmann::json t = nlohmann::json::parse(read_whole_file(trace));
  REQUIRE(t.at("calls").is_array());
  CHECK(t.at("calls").size() == calls);
  CHECK(t.at("totals").at("calls") == calls);
  CHECK(t.at("calls").at(0).at("stage") == "goal_plan");
  CHECK(t.at("calls").at(0).at("schema") == "bimanual_goal_plan");
  CHECK(t.at("totals").at("prompt_tokens").get<long long>() > 0);
  for (const nlohmann::json& c : t.at("calls")) {
    CHECK(c.at("messages").size() >= 3);
    CHECK(c.at("rejection") == "");
  }

  // The replay needs no server: stop it, then the same command answers from the cassette.
  srv.reset();
  const tool_run replay =
      plan({"--scene", scene_path("store"), "--task", "heat a lunch box", "--replay", cassette});
  INFO(replay.err);
  CHECK(replay.status == 0);
  CHECK(replay.out == live.out);
}

TEST_CASE("bimanual-plan --json with the model planner carries its name, calls and tokens") {
  oracle_server srv;
  const tool_run r = plan({"--scene", scene_path("store"), "--task", "heat a lunch box", "--model-url",
                           srv.server.base_url(), "--json"});
  INFO(r.err);
  REQUIRE(r.status == 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  CHECK(j.at("format") == "bimanual-plan/1");
  const nlohmann::json& p = j.at("planner");
  CHECK(p.at("name") == "model");
  CHECK(p.at("status") == "planned");
  CHECK(p.at("goal_judged") == true);
  CHECK(p.at("model_calls") == srv.server.request_count());
  CHECK(p.at("repairs") == 0);
  CHECK(p.at("prompt_tokens").get<long long>() > 0);
  CHECK(p.at("cached_tokens").get<long long>() > 0); // the server reports half the prompt as cached
  CHECK(p.at("cached_tokens").get<long long>() < p.at("prompt_tokens").get<long long>());
  CHECK(p.at("completion_tokens").get<long long>() > 0);
  const Plan plan_doc = io::parse_plan(r.out, "<bimanual-plan output>");
  CHECK(plan_doc.operations() == srv.oracle->plan().operations());
}

TEST_CASE("bimanual-plan exits 5 with a clear message when the model's port refuses connections") {
  const std::string url = refused_url();
  const tool_run r = plan({"--scene", scene_path("store"), "--task", "heat a lunch box", "--model-url", url,
                           "--timeout-ms", "2000"});
  CHECK(r.status == 5);
  CHECK(r.out.empty());
  CHECK(contains(r.err, "bimanual-plan: the goal planner's call failed"));
  CHECK(contains(r.err, "127.0.0.1"));
  const tool_run j = plan({"--scene", scene_path("store"), "--task", "heat a lunch box", "--model-url", url,
                           "--timeout-ms", "2000", "--json"});
  CHECK(j.status == 5);
  CHECK(nlohmann::json::parse(j.out).at("error") == "model_unavailable");
}

TEST_CASE("bimanual-plan refuses model options that do not go together and exits 2") {
  scratch_dir tmp("plan_model_cli");
  const std::string cassette = tmp.file("c.json").string();
  const std::string store = scene_path("store");
  const tool_run no_url = plan({"--scene", store, "--task", "heat a lunch box", "--planner", "model"});
  CHECK(no_url.status == 2);
  CHECK(contains(no_url.err, "the model planner needs --model-url URL or --replay CASSETTE"));
  const tool_run both = plan({"--scene", store, "--task", "x", "--model-url", "http://127.0.0.1:9/v1", "--replay", cassette});
  CHECK(both.status == 2);
  CHECK(contains(both.err, "give --model-url or --replay, not both"));
  const tool_run record_replay = plan({"--scene", store, "--task", "x", "--record", cassette, "--replay", cassette});
  CHECK(record_replay.status == 2);
  CHECK(contains(record_replay.err, "--record needs --model-url"));
  const tool_run exact = plan({"--scene", store, "--task", "x", "--model-url", "http://127.0.0.1:9/v1", "--planner", "exact"});
  CHECK(exact.status == 2);
  CHECK(contains(exact.err, "are for the model planner, not 'exact'"));
  CHECK_FALSE(std::filesystem::exists(cassette));
}

TEST_CASE("bimanual-plan plans a scene without world truth with the model planner; the goal is not judged") {
  loopback_server server;
  auto model = std::make_shared<reading_fixture_model>(convenience_script());
  serve_fixture_model(server, model);
  scratch_dir tmp("plan_model_cli");
  const std::string out = tmp.file("plan.json").string();
  const tool_run r = plan({"--scene", scene_path("convenience_store"), "--task", "buy two bottles of coke", "--model-url",
                           server.base_url(), "--out", out});
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(contains(r.out, "Plan for \"buy two bottles of coke\""));
  CHECK(contains(r.out, "Goal: not judged"));
  CHECK(model_calls_line(r.out) == server.request_count());
  CHECK(model_calls_line(r.out) == model->calls());
  // The saved plan passes the rules on that scene.
  const Scene scene = io::load_scene(scene_path("convenience_store"));
  const Plan p = io::load_plan(out);
  CHECK(p.operations() == 6);
  // The second bottle lies in the left zone at the fridge: the reading model gave it to the left hand.
  std::optional<Hand> second_bottle;
  for (const Subgoal& sg : p.subgoals)
    for (const BimanualTuple& t : sg.tuples)
      for (Hand h : {Hand::right, Hand::left})
        if (t.of(h).action == Primitive::grasp && t.of(h).point)
          if (const InteractionPoint* ip = scene.find_interaction_point(*t.of(h).point);
              ip && ip->descriptor.object == "coke_bottle_2")
            second_bottle = h;
  CHECK(second_bottle == Hand::left);
  CHECK(check_plan(scene, p).empty());
}

TEST_CASE("bimanual-plan plans on the kitchen scene VPG generated, through --model-url") {
  scratch_dir tmp("plan_model_cli");
  const std::string scene_file = tmp.file("rendered_kitchen.json").string();
  const VpgResult grounded = ground_kitchen();
  save_grounded_scene(scene_file, grounded);
  loopback_server server;
  auto model = std::make_shared<reading_fixture_model>(microwave_script());
  serve_fixture_model(server, model);
  const std::string out = tmp.file("plan.json").string();
  const tool_run r = plan({"--scene", scene_file, "--task", "open the microwave and press its button", "--model-url",
                           server.base_url(), "--out", out});
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(contains(r.out, "Plan for \"open the microwave and press its button\""));
  CHECK(contains(r.out, "Goal: not judged"));
  const std::size_t calls = model_calls_line(r.out);
  const Plan p = io::load_plan(out);
  CHECK(p.scene == "rendered_kitchen");
  CHECK(p.operations() == 2);
  CHECK(calls <= 1 + 2 * p.subgoals.size());
  CHECK(check_plan(grounded.scene, p).empty());
  for (const Subgoal& s : p.subgoals)
    for (const BimanualTuple& t : s.tuples)
      for (Hand h : {Hand::right, Hand::left})
        if (t.of(h).point) CHECK(grounded.scene.find_interaction_point(*t.of(h).point) != nullptr);
}
