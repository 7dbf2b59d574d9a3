// Tests of include/bimanual/world/relevance.hpp: what the exact planner may skip for a task, and the static
// check for goal conditions no action can achieve.
#include <bimanual/io/world.hpp>
#include <bimanual/world/relevance.hpp>

#include <doctest/doctest.h>

#include <string>

using namespace bimanual;

namespace {

io::WorldScene load(const std::string& path) { return io::load_world_scene(path); }
std::string example(const std::string& stem) { return std::string(BIMANUAL_SOURCE_DIR) + "/examples/scenes/" + stem + ".json"; }
std::string data(const std::string& stem) { return std::string(BIMANUAL_SOURCE_DIR) + "/tests/data/search/" + stem + ".json"; }

/// The relevance of task `task` in the scene at `path`.
struct case_ {
  io::WorldScene ws;
  Relevance rel;
  case_(const std::string& path, const std::string& task) : ws(load(path)) {
    const WorldTask* t = ws.truth.find_task(task);
    REQUIRE_MESSAGE(t, "no task " << task);
    rel = compute_relevance(ws.truth, ws.scene, *t);
  }
  [[nodiscard]] bool keeps(point_id id, Primitive p) const { return rel.keeps(*ws.truth.point_index(id), p); }
  [[nodiscard]] bool object(const char* name) const { return rel.objects[*ws.truth.find_object(name)]; }
  [[nodiscard]] bool location(const char* name) const { return rel.locations[*ws.truth.find_object(name)]; }
};

} // namespace

TEST_CASE("the goal's objects keep the actions that can change them and distractors lose theirs") {
  const case_ c(example("store"), "heat a lunch box");
  CHECK(c.rel.pruned);
  CHECK(c.keeps(31, Primitive::grasp)); // the lunch box
  CHECK(c.keeps(41, Primitive::pull));  // the microwave handle opens the door
  CHECK(c.keeps(41, Primitive::push));
  CHECK(c.keeps(42, Primitive::push));  // the door closes it
  CHECK(c.keeps(44, Primitive::press)); // the button heats what is inside
  CHECK(c.keeps(43, Primitive::put));   // the interior
  CHECK_FALSE(c.keeps(32, Primitive::grasp)); // a sandwich: nothing the goal reads
  CHECK_FALSE(c.keeps(33, Primitive::grasp)); // a rice ball
  CHECK_FALSE(c.keeps(23, Primitive::press)); // the card reader: no effect at all
  CHECK_FALSE(c.keeps(46, Primitive::press)); // the hot water dispenser: no effect at all
  CHECK_FALSE(c.keeps(13, Primitive::grasp)); // a coke
  CHECK(c.object("lunch_box"));
  CHECK(c.object("microwave"));
  CHECK_FALSE(c.object("sandwich"));
  CHECK_FALSE(c.object("card_reader"));
  CHECK(c.rel.kept_points() < c.ws.scene.interaction_points.size());
}

TEST_CASE("an effect into a box implies something is in it: other items are not needed to fill the box") {
  const case_ c(example("store"), "heat a lunch box");
  CHECK(c.location("lunch_box"));
  CHECK_FALSE(c.location("sandwich"));
  CHECK_FALSE(c.location("chips"));
}

TEST_CASE("every put site is kept while a relevant object can be carried, and containers keep their doors") {
  const case_ c(example("store"), "heat a lunch box");
  CHECK(c.rel.parking);
  for (point_id site : {12, 21, 22, 34, 45, 62}) {
    INFO("site " << site);
    CHECK(c.keeps(site, Primitive::put));
  }
  // The drinks fridge is a place to set the lunch box down, reachable only with its door open.
  CHECK(c.keeps(11, Primitive::pull));
  CHECK_FALSE(c.object("checkout_counter")); // a site kept only for setting things down is not relevant itself
}

TEST_CASE("a condition on the held object pulls in the carried objects that can satisfy it") {
  const case_ c(example("yard"), "water a flower");
  CHECK(c.keeps(43, Primitive::grasp)); // the watering can holds water
  CHECK(c.keeps(51, Primitive::pour));  // pouring on the flower bed waters it
  CHECK(c.keeps(41, Primitive::rotate)); // the faucet fills what stands on its spout...
  CHECK(c.keeps(81, Primitive::grasp));  // ...so even the football could carry water there
}

TEST_CASE("the wanted contents narrow the pour sources") {
  const case_ c(example("cafe"), "pour a tea");
  CHECK(c.keeps(11, Primitive::grasp)); // the teapot holds tea
  CHECK(c.keeps(13, Primitive::pour));  // into the tea cup
  CHECK(c.keeps(34, Primitive::grasp)); // the mug can be poured into and then hold tea
  CHECK_FALSE(c.keeps(15, Primitive::grasp)); // the kettle holds water, which never becomes tea
  CHECK_FALSE(c.keeps(16, Primitive::grasp)); // the sugar jar
  CHECK_FALSE(c.keeps(32, Primitive::press)); // the coffee machine makes coffee, not tea
}

TEST_CASE("an object with a point that is acted on can be held, because holding it changes its zone") {
  const case_ c(data("zones_pour"), "fill the cup");
  CHECK(c.keeps(22, Primitive::pour));
  CHECK(c.keeps(11, Primitive::grasp));
  CHECK(c.keeps(21, Primitive::grasp)); // the cup itself: the goal does not move it, but a hand may hold it
  CHECK_FALSE(c.keeps(31, Primitive::press)); // the radio's power is not part of the goal
  CHECK_FALSE(c.keeps(41, Primitive::grasp)); // nor is the sponge
}

TEST_CASE("keep_every_action keeps every afforded action") {
  const io::WorldScene ws = load(example("store"));
  const Relevance all = keep_every_action(ws.truth, ws.scene);
  CHECK_FALSE(all.pruned);
  REQUIRE(all.actions.size() == ws.scene.interaction_points.size());
  for (std::size_t i = 0; i < all.actions.size(); ++i) {
    PrimitiveSet a = ws.scene.interaction_points[i].descriptor.affordances;
    a.erase(Primitive::idle);
    CHECK(all.actions[i] == a);
  }
  CHECK(all.kept_points() == static_cast<std::size_t>(std::count_if(
                                 ws.scene.interaction_points.begin(), ws.scene.interaction_points.end(),
                                 [](const InteractionPoint& p) { return !p.descriptor.affordances.empty(); })));
}

TEST_CASE("a goal value no effect writes is unachievable") {
  const io::WorldScene ws = load(data("out_of_reach"));
  const WorldTask* t = ws.truth.find_task("paint the table red");
  REQUIRE(t);
  const auto u = find_unachievable_goal(ws.truth, ws.scene, *t, initial_world_state(ws.scene));
  REQUIRE(u);
  CHECK(u->goal == 0);
  CHECK(u->reason.find("no action in the world sets table.color to red") != std::string::npos);
}

TEST_CASE("moving a fixed object is unachievable") {
  const io::WorldScene ws = load(data("out_of_reach"));
  const WorldTask* t = ws.truth.find_task("move the table");
  REQUIRE(t);
  const auto u = find_unachievable_goal(ws.truth, ws.scene, *t, initial_world_state(ws.scene));
  REQUIRE(u);
  CHECK(u->reason.find("table is fixed") != std::string::npos);
}

TEST_CASE("putting something where nothing can be put is unachievable") {
  const io::WorldScene ws = load(data("zones_pour"));
  WorldSpec spec;
  spec.objects.push_back({"radio", Mobility::fixed, {}, {}, std::nullopt});
  spec.tasks.push_back({"put the sponge in the radio", {}, {"sponge in radio"}});
  const WorldTruth w = compile_world(spec, ws.scene, "test");
  const auto u = find_unachievable_goal(w, ws.scene, w.tasks().front(), initial_world_state(ws.scene));
  REQUIRE(u);
  CHECK(u->reason.find("nothing can be put in radio") != std::string::npos);
}

TEST_CASE("no example task is called unachievable") {
  for (const char* scene : {"store", "yard", "cafe", "kitchen", "workshop"}) {
    const io::WorldScene ws = load(example(scene));
    for (const WorldTask& t : ws.truth.tasks()) {
      INFO(scene << " / " << t.instruction);
      CHECK_FALSE(find_unachievable_goal(ws.truth, ws.scene, t, initial_world_state(ws.scene)).has_value());
    }
  }
}
