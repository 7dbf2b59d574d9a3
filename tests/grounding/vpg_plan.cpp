// From pixels to a plan: VPG turns the rendered kitchen into a scene file, the real loader reads it back, and
// the model-driven planner plans a task on it over real HTTP (the OpenAI-compatible client talking to a
// loopback server). The server's answers come from the reading fixture model, which sees only the prompts: the
// ids, parts and zones it answers with are the ones VPG generated.
#if BIMANUAL_HAS_GROUNDING_HTTP

#include <bimanual/grounding/vpg.hpp>
#include <bimanual/io/scene.hpp>
#include <bimanual/model/openai.hpp>
#include <bimanual/planning/check.hpp>
#include <bimanual/planning/planner.hpp>

#include "grounding/kitchen.hpp"
#include "support/example_scenes.hpp"
#include "support/loopback_server.hpp"
#include "support/loopback_client.hpp"
#include "support/loopback_model.hpp"
#include "support/reading_model.hpp"
#include "support/run_tool.hpp"

#include <doctest/doctest.h>

#include <chrono>
#include <memory>
#include <set>
#include <string>

using namespace bimanual;
using namespace bimanual::test;
using namespace std::chrono_literals;

namespace {

/// VPG over the kitchen with the perfect model and the detector fixture, as the VPG tests run it.
const VpgResult& grounded_kitchen() {
  static const VpgResult r = ground_kitchen();
  return r;
}

/// The generated scene, written with `save_grounded_scene` and read back with the real loader.
Scene generated_scene_from_file() {
  const scratch_dir tmp("vpg_plan");
  const std::string path = tmp.file("rendered_kitchen.json").string();
  save_grounded_scene(path, grounded_kitchen());
  return io::load_scene(path);
}


constexpr const char* microwave_task = "open the microwave and press its button";

/// Plans `task` on `scene` through the OpenAI client and a loopback server answering from `model`.
PlannerResult plan_over_http(const Scene& scene, const std::string& task, std::shared_ptr<reading_fixture_model> model,
                             std::size_t* requests = nullptr) {
  loopback_server server;
  serve_fixture_model(server, model);
  openai_client client(loopback_client_options(server.base_url()));
  basic_planner planner(client, example_skills(), HashingEmbedder{}, SceneNavigator{});
  PlannerResult r = planner.plan(scene, task);
  if (requests) *requests = server.request_count();
  return r;
}

} // namespace

TEST_CASE("the generated kitchen's descriptors and zones support opening the microwave and pressing its button") {
  // What the script relies on, read from the generated scene (not written into it).
  const Scene scene = generated_scene_from_file();
  const ObjectPoint* microwave = nullptr;
  for (const ObjectPoint& o : scene.object_points)
    if (o.label == "microwave") microwave = &o;
  REQUIRE(microwave);
  const auto sample = sample_points(scene, HandState{}, stance_at(*microwave, scene.agent, scene.body));
  const SampledPoint* handle = nullptr;
  const SampledPoint* button = nullptr;
  for (const SampledPoint& s : sample) {
    if (s.point->descriptor.object == "microwave" && s.point->descriptor.part == "handle") handle = &s;
    if (s.point->descriptor.object == "microwave" && s.point->descriptor.part == "button") button = &s;
  }
  REQUIRE(handle);
  REQUIRE(button);
  CHECK(handle->point->descriptor.affordances.contains(Primitive::pull));
  CHECK(button->point->descriptor.affordances.contains(Primitive::press));
  CHECK(handle->zone != Zone::right); // the left hand may pull it
  CHECK(button->zone == Zone::right); // the left hand may not press it: the zone sends the right hand
}

TEST_CASE("a task is planned over HTTP on the scene VPG generated, with the generated ids and zones") {
  const Scene scene = generated_scene_from_file();
  auto model = std::make_shared<reading_fixture_model>(microwave_script());
  std::size_t requests = 0;
  const PlannerResult r = plan_over_http(scene, microwave_task, model, &requests);
  REQUIRE_MESSAGE(r.ok(), r.message);
  CHECK_FALSE(r.goal_judged); // a generated scene has no world truth
  CHECK(check_plan(scene, *r.plan).empty());
  CHECK(r.trace.repair_count() == 0);
  CHECK(r.trace.call_count() <= 1 + 2 * r.merge.subgoals.size());
  CHECK(requests == r.trace.call_count());
  CHECK(model->calls() == r.trace.call_count());

  // Every point of the plan is one VPG generated: object point x 100 + mark number.
  std::set<point_id> generated;
  for (const InteractionPoint& p : grounded_kitchen().scene.interaction_points) generated.insert(p.id);
  std::set<point_id> object_points;
  for (const ObjectPoint& o : grounded_kitchen().scene.object_points) object_points.insert(o.id);
  std::vector<std::pair<Hand, point_id>> acts;
  for (const Subgoal& s : r.plan->subgoals) {
    CHECK(object_points.count(s.object_point) == 1);
    for (const BimanualTuple& t : s.tuples)
      for (Hand h : {Hand::right, Hand::left})
        if (t.of(h).action != Primitive::idle) {
          REQUIRE(t.of(h).point);
          CHECK(generated.count(*t.of(h).point) == 1);
          acts.emplace_back(h, *t.of(h).point);
        }
  }
  // The handle is pulled by the preferred left hand; the button, in the right zone, is pressed by the right.
  const auto id_of = [&](const std::string& part) {
    for (const InteractionPoint& p : scene.interaction_points)
      if (p.descriptor.object == "microwave" && p.descriptor.part == part) return p.id;
    FAIL("no microwave " << part);
    return point_id{};
  };
  REQUIRE(acts.size() == 2);
  CHECK(acts[0] == std::pair<Hand, point_id>{Hand::left, id_of("handle")});
  CHECK(acts[1] == std::pair<Hand, point_id>{Hand::right, id_of("button")});
}

TEST_CASE("a tuple answer with the wrong hand for the zone is repaired on the generated scene") {
  const Scene scene = generated_scene_from_file();
  reading_script script = microwave_script();
  script.zone_blind_first_answer = true; // the first answer presses the right-zone button with the left hand
  auto model = std::make_shared<reading_fixture_model>(script);
  const PlannerResult r = plan_over_http(scene, microwave_task, model);
  REQUIRE_MESSAGE(r.ok(), r.message);
  CHECK(model->zone_mistakes() == 1);
  CHECK(r.trace.repair_count() == 1);
  std::string rejections;
  for (const ModelCall& c : r.trace.calls) rejections += c.rejection;
  CHECK(contains(rejections, "zone_violation"));
  CHECK(contains(rejections, "left hand"));
  CHECK(check_plan(scene, *r.plan).empty());
  // The repaired plan presses the button with the right hand.
  const BimanualTuple& last = r.plan->subgoals.back().tuples.back();
  CHECK(last.right.action == Primitive::press);
  CHECK(last.left.action == Primitive::idle);
}

TEST_CASE("a script naming a part the generated scene lacks ends the run with the fixture's reason") {
  const Scene scene = generated_scene_from_file();
  reading_script script = microwave_script();
  script.subgoals[1].steps[0].part = "dial";
  auto model = std::make_shared<reading_fixture_model>(script);
  const PlannerResult r = plan_over_http(scene, microwave_task, model);
  CHECK_FALSE(r.ok());
  CHECK(r.failure == PlanFailure::model_unavailable);
  CHECK(contains(r.message, "Object = microwave, Part = dial"));
}

#endif // BIMANUAL_HAS_GROUNDING_HTTP
