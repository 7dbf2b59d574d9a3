// Tests of include/bimanual/world/search.hpp: the exact planner finds proven-optimal plans for every example
// task, each passing the simulator; it agrees with a brute-force breadth-first search over every tuple on small
// generated worlds; it breaks ties by the walk; it explains "no plan"; it honours the node budget.
#include <bimanual/io/detail/reader.hpp>
#include <bimanual/io/navigation.hpp>
#include <bimanual/io/plan.hpp>
#include <bimanual/io/scene.hpp>
#include <bimanual/io/world.hpp>
#include <bimanual/navigation/scene_navigator.hpp>
#include <bimanual/skills/library.hpp>
#include <bimanual/world/search.hpp>

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>
#include <unordered_set>
#include <vector>

using namespace bimanual;

namespace {

/// A scene file with its world truth and navigator.
struct loaded {
  Scene scene;
  WorldTruth truth;
  SceneNavigator nav;
};

loaded load(const std::string& path) {
  const nlohmann::json j = io::detail::parse_json(io::detail::read_text_file(path), path);
  const io::detail::node root(j, "$", path);
  loaded l;
  l.scene = io::scene_from_json(root);
  l.truth = io::world_from_json(root, l.scene);
  l.nav = SceneNavigator(io::navigation_from_json(root));
  return l;
}

std::string example(const std::string& stem) { return std::string(BIMANUAL_SOURCE_DIR) + "/examples/scenes/" + stem + ".json"; }
std::string data(const std::string& stem) { return std::string(BIMANUAL_SOURCE_DIR) + "/tests/data/search/" + stem + ".json"; }

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

/// Plans `task` of the scene at `path`.
SearchResult plan(const std::string& path, const std::string& task, const SearchOptions& options = {}) {
  loaded l = load(path);
  SymbolicSimulator sim(l.scene, l.truth);
  const WorldTask* t = sim.truth().find_task(task);
  REQUIRE_MESSAGE(t, "no task \"" << task << "\" in " << path);
  return search_plan(sim, *t, l.nav, options);
}

/// The optimal Op. of every example task; docs/planner.md argues each one by hand.
struct expected_task {
  const char* scene;
  const char* task;
  std::size_t op;
};
constexpr expected_task example_tasks[] = {
    {"yard", "throw away a trash", 2},
    {"yard", "water a flower", 2},
    {"store", "buy two bottles of coke", 3},
    {"store", "heat a lunch box", 5},
    {"cafe", "pour a tea", 3},
    {"cafe", "make a coffee", 3},
    {"yard", "carry the crate to the potting table", 2},
    {"yard", "clean up the yard", 4},
    {"cafe", "serve a cup of tea", 4},
    {"kitchen", "open the jar", 2},
    {"kitchen", "put the spoon in the drawer", 3},
    {"workshop", "put the battery in the drill", 2},
    {"workshop", "hang the hammer on the pegboard", 3},
};

// ------------------------------------------------------------------------------------------------------------
// Brute force: breadth-first over Op. with every tuple a hand pair can form at every stance from the sampled
// points (a point that is not sampled is out of reach) and their afforded actions (any other action breaks
// affordance_mismatch), plus release with and without a point - no relevance pruning, no heuristic. Walking is
// free, so a level holds every state reachable with that many tuples.

std::vector<HandAction> every_hand_action(const std::vector<SampledPoint>& sample) {
  std::vector<HandAction> out;
  out.push_back(HandAction{});                                     // idle
  out.push_back(HandAction{Primitive::release, std::nullopt, ""}); // release without a point
  for (const SampledPoint& sp : sample) {
    out.push_back(HandAction{Primitive::release, sp.point->id, ""});
    sp.point->descriptor.affordances.for_each([&](Primitive p) {
      if (p != Primitive::idle && p != Primitive::release) out.push_back(HandAction{p, sp.point->id, ""});
    });
  }
  return out;
}

std::optional<std::size_t> brute_force_op(SymbolicSimulator& sim, const WorldTask& task, std::size_t max_depth) {
  const Scene& scene = sim.scene();
  std::vector<Pose> stances;
  for (const ObjectPoint& o : scene.object_points) stances.push_back(stance_at(o, scene.agent, scene.body));
  std::vector<WorldState> level{sim.initial_state()};
  std::unordered_set<WorldState> seen{level.front()};
  for (std::size_t depth = 0; depth <= max_depth; ++depth) {
    for (const WorldState& s : level)
      if (sim.goal_holds(s, task)) return depth;
    std::vector<WorldState> next;
    for (const WorldState& s : level)
      for (const Pose& stance : stances) {
        const std::vector<HandAction> acts = every_hand_action(sim.sample(s, stance));
        for (const HandAction& r : acts)
          for (const HandAction& l : acts) {
            if (!is_active(r) && !is_active(l)) continue;
            std::vector<Violation> v;
            WorldState after = sim.step(s, BimanualTuple{r, l}, stance, 0, v);
            if (v.empty() && seen.insert(after).second) next.push_back(std::move(after));
          }
      }
    level = std::move(next);
  }
  return std::nullopt;
}

// ------------------------------------------------------------------------------------------------------------
// Small generated worlds: two object points, a few objects drawn from templates, a goal drawn from the
// templates' possible goals.

class lcg {
 public:
  explicit lcg(std::uint64_t seed) : s_(seed * 2862933555777941757ull + 3037000493ull) {}
  std::uint32_t below(std::uint32_t n) {
    s_ = s_ * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<std::uint32_t>((s_ >> 33) % n);
  }

 private:
  std::uint64_t s_;
};

struct generated {
  Scene scene;
  WorldSpec spec;
};

generated generate_world(std::uint64_t seed) {
  lcg rng(seed);
  generated g;
  g.scene.name = "generated_" + std::to_string(seed);
  g.scene.agent.position = Vec3(0.0, 0.0, 0.0);
  const double stance_x[2] = {0.0, 3.0};
  for (int k = 0; k < 2; ++k) {
    ObjectPoint o;
    o.id = k + 1;
    o.label = k == 0 ? "left bench" : "right bench";
    o.position = Vec3(stance_x[k], 0.9, 1.6);
    o.stance = Pose{Vec3(stance_x[k], 0.0, 1.0), 0.0};
    g.scene.object_points.push_back(o);
  }
  point_id next = 10;
  // Lateral offsets of the three zones seen from a stance facing +z: right is -x.
  const double lateral[3] = {-0.45, 0.0, 0.45};
  const auto place = [&](int bench, int zone, double dz) {
    return Vec3(stance_x[bench] + lateral[zone], 0.9, 1.45 + dz);
  };
  const auto point = [&](const std::string& object, const std::string& part, PrimitiveSet aff, const Vec3& at,
                         std::vector<std::string> attributes = {}) {
    InteractionPoint p;
    p.id = next++;
    p.position = at;
    p.descriptor.object = object;
    p.descriptor.part = part;
    p.descriptor.affordances = aff;
    p.descriptor.attributes = std::move(attributes);
    g.scene.interaction_points.push_back(p);
    return p.id;
  };
  const auto fixed = [&](const std::string& name) {
    WorldObjectSpec o;
    o.name = name;
    o.mobility = Mobility::fixed;
    return o;
  };
  std::vector<std::vector<std::string>> goals;

  // Always: one item and one surface somewhere.
  point("item", "body", {Primitive::grasp}, place(static_cast<int>(rng.below(2)), static_cast<int>(rng.below(3)), 0.0));
  point("table", "top", {Primitive::put}, place(static_cast<int>(rng.below(2)), static_cast<int>(rng.below(3)), 0.1));
  g.spec.objects.push_back(fixed("table"));
  goals.push_back({"item on table"});

  const std::uint32_t extras = 1 + rng.below(2);
  for (std::uint32_t e = 0; e < extras; ++e) {
    const int bench = static_cast<int>(rng.below(2));
    switch (rng.below(8)) {
      case 0: { // a cabinet with a door
        const point_id handle = point("cabinet", "handle", {Primitive::pull, Primitive::push}, place(bench, 0, 0.05));
        const point_id inside = point("cabinet", "interior", {Primitive::put}, place(bench, 1, 0.15));
        WorldObjectSpec o = fixed("cabinet");
        o.state.emplace_back("door", "closed");
        o.access.push_back("cabinet.door == open");
        g.spec.objects.push_back(o);
        g.spec.actions.push_back({handle, Primitive::pull, {"cabinet.door == closed"}, {{false, {}, {"cabinet.door = open"}}}, std::nullopt});
        g.spec.actions.push_back({handle, Primitive::push, {"cabinet.door == open"}, {{false, {}, {"cabinet.door = closed"}}}, std::nullopt});
        g.spec.actions.push_back({inside, Primitive::put, {}, {}, Relation::in});
        goals.push_back({"item in cabinet", "cabinet.door == closed"});
        break;
      }
      case 1: { // a jug of water and a cup
        point("jug", "handle", {Primitive::grasp}, place(bench, 0, 0.0));
        point("cup", "handle", {Primitive::grasp}, place(bench, 2, 0.0));
        point("cup", "opening", {Primitive::pour}, place(bench, 2, 0.05));
        WorldObjectSpec jug;
        jug.name = "jug";
        jug.state.emplace_back("contains", "water");
        g.spec.objects.push_back(jug);
        goals.push_back({"cup.contains == water"});
        goals.push_back({"cup.contains == water", "cup on table"});
        break;
      }
      case 2: { // a machine that stamps what is on it
        point("stamper", "pad", {Primitive::put}, place(bench, 1, 0.1));
        const point_id button = point("stamper", "button", {Primitive::press}, place(bench, 2, 0.05));
        g.spec.objects.push_back(fixed("stamper"));
        g.spec.actions.push_back({button, Primitive::press, {}, {{true, {"any on stamper"}, {"each on stamper: stamped = yes"}}}, std::nullopt});
        goals.push_back({"item.stamped == yes"});
        goals.push_back({"item.stamped == yes", "item on table"});
        break;
      }
      case 3: { // a two-handed box
        point("box", "left handle", {Primitive::grasp}, place(bench, 2, 0.0), {"two-handed"});
        point("box", "right handle", {Primitive::grasp}, place(bench, 0, 0.0), {"two-handed"});
        WorldObjectSpec box;
        box.name = "box";
        box.mobility = Mobility::two_handed;
        g.spec.objects.push_back(box);
        goals.push_back({"box on table"});
        break;
      }
      case 4: { // a bin whose lid is lifted by a free hand
        const point_id lid = point("bin", "lid", {Primitive::lift, Primitive::push}, place(bench, static_cast<int>(rng.below(3)), 0.05));
        const point_id opening = point("bin", "opening", {Primitive::put}, place(bench, 1, 0.2));
        WorldObjectSpec o = fixed("bin");
        o.state.emplace_back("lid", "closed");
        o.access.push_back("bin.lid == open");
        g.spec.objects.push_back(o);
        g.spec.actions.push_back({lid, Primitive::lift, {"bin.lid == closed", "not held held"}, {{false, {}, {"bin.lid = open"}}}, std::nullopt});
        g.spec.actions.push_back({lid, Primitive::push, {"bin.lid == open"}, {{false, {}, {"bin.lid = closed"}}}, std::nullopt});
        g.spec.actions.push_back({opening, Primitive::put, {}, {}, Relation::in});
        goals.push_back({"item in bin"});
        break;
      }
      case 5: { // a basket to carry things in
        point("basket", "handle", {Primitive::grasp}, place(bench, static_cast<int>(rng.below(3)), -0.05));
        const point_id inside = point("basket", "interior", {Primitive::put}, place(bench, 1, -0.1));
        WorldObjectSpec o;
        o.name = "basket";
        g.spec.objects.push_back(o);
        g.spec.actions.push_back({inside, Primitive::put, {}, {}, Relation::in});
        goals.push_back({"item in basket"});
        goals.push_back({"basket on table"});
        break;
      }
      case 6: { // a lamp with a toggle switch
        const point_id sw = point("lamp", "switch", {Primitive::press}, place(bench, static_cast<int>(rng.below(3)), 0.1));
        WorldObjectSpec o = fixed("lamp");
        o.state.emplace_back("power", "off");
        g.spec.objects.push_back(o);
        g.spec.actions.push_back({sw, Primitive::press, {}, {{true, {"lamp.power == off"}, {"lamp.power = on"}}, {true, {"lamp.power == on"}, {"lamp.power = off"}}}, std::nullopt});
        goals.push_back({"lamp.power == on", "item on table"});
        break;
      }
      default: { // a closed box with a spoon inside
        const point_id handle = point("chest", "handle", {Primitive::pull}, place(bench, static_cast<int>(rng.below(3)), 0.05));
        point("chest", "interior", {Primitive::put}, place(bench, 1, 0.2));
        point("spoon", "handle", {Primitive::grasp}, place(bench, 1, 0.22));
        WorldObjectSpec o = fixed("chest");
        o.state.emplace_back("lid", "closed");
        o.access.push_back("chest.lid == open");
        g.spec.objects.push_back(o);
        WorldObjectSpec spoon;
        spoon.name = "spoon";
        spoon.location = std::pair{Relation::in, std::string("chest")};
        g.spec.objects.push_back(spoon);
        g.spec.actions.push_back({handle, Primitive::pull, {"chest.lid == closed"}, {{false, {}, {"chest.lid = open"}}}, std::nullopt});
        goals.push_back({"spoon on table"});
        break;
      }
    }
  }
  // Sometimes a hand already holds the item.
  if (rng.below(4) == 0) g.scene.hands.right = g.scene.interaction_points.front().id;
  // Object names must be unique: a template drawn twice keeps its first objects only.
  std::vector<std::string> names;
  std::vector<WorldObjectSpec> objects;
  for (auto& o : g.spec.objects)
    if (std::find(names.begin(), names.end(), o.name) == names.end()) {
      names.push_back(o.name);
      objects.push_back(o);
    }
  g.spec.objects = objects;
  std::vector<WorldActionSpec> actions;
  for (auto& a : g.spec.actions)
    if (std::none_of(actions.begin(), actions.end(), [&](const WorldActionSpec& b) { return b.point == a.point && b.action == a.action; }))
      if (g.scene.find_interaction_point(a.point)) actions.push_back(a);
  g.spec.actions = actions;
  // A spoon drawn twice is declared once; a location for a held object is not allowed.
  for (auto& o : g.spec.objects)
    if (o.location && g.scene.hands.right && o.name == "item") o.location.reset();
  g.spec.tasks.push_back({"the task", {}, goals[rng.below(static_cast<std::uint32_t>(goals.size()))]});
  return g;
}

} // namespace

TEST_CASE("every example task gets a proven optimal plan that passes the simulator") {
  for (const expected_task& e : example_tasks) {
    const std::string what = std::string(e.scene) + " / " + e.task;
    INFO(what);
    loaded l = load(example(e.scene));
    SymbolicSimulator sim(l.scene, l.truth);
    const WorldTask* t = sim.truth().find_task(e.task);
    REQUIRE(t);
    const SearchResult r = search_plan(sim, *t, l.nav);
    INFO(r.message);
    REQUIRE(r.plan);
    CHECK(r.status == SearchStatus::optimal);
    CHECK(r.proven_optimal());
    CHECK(r.operations() == e.op);
    CHECK(r.lower_bound == e.op);
    CHECK(r.nodes_expanded > 0);
    CHECK(r.plan->scene == l.scene.name);
    CHECK(r.plan->task == t->instruction);
    const SimulationReport report = sim.run(*r.plan, t);
    CHECK(report.violations.empty());
    CHECK(report.goal_met);
    // The walk the result reports is the plan's walk.
    CHECK(r.path_length == doctest::Approx(plan_route(l.scene, *r.plan, l.nav).length));
  }
}

TEST_CASE("every hand action of a plan has a reason and every subgoal a goal and a skill") {
  for (const expected_task& e : example_tasks) {
    const std::string what = std::string(e.scene) + " / " + e.task;
    INFO(what);
    const SearchResult r = plan(example(e.scene), e.task);
    REQUIRE(r.plan);
    REQUIRE(r.sketches.size() == r.plan->subgoals.size());
    for (const Subgoal& s : r.plan->subgoals) {
      CHECK(!s.goal.empty());
      CHECK(!s.skill.empty());
      CHECK(!s.tuples.empty());
      for (const BimanualTuple& t : s.tuples) {
        CHECK(!t.right.reason.empty());
        CHECK(!t.left.reason.empty());
        CHECK((is_active(t.right) || is_active(t.left)));
      }
    }
  }
}

TEST_CASE("reasons say what makes each action possible") {
  const SearchResult r = plan(example("store"), "heat a lunch box");
  REQUIRE(r.plan);
  REQUIRE(r.plan->subgoals.size() == 2);
  const BimanualTuple& grab = r.plan->subgoals[0].tuples[0];
  const HandAction& g = is_active(grab.right) ? grab.right : grab.left;
  CHECK(g.action == Primitive::grasp);
  CHECK(contains(g.reason, "is free; the lunch box affords grasp"));
  const BimanualTuple& open = r.plan->subgoals[1].tuples[0];
  CHECK(contains(open.right.reason + open.left.reason, "the microwave door is closed"));
  CHECK(contains(open.right.reason + open.left.reason, "keeps holding the lunch box"));
  const BimanualTuple& press = r.plan->subgoals[1].tuples.back();
  CHECK(contains(press.right.reason + press.left.reason, "something is in the microwave"));
  CHECK(contains(r.plan->subgoals[1].goal, "put the lunch box in the microwave"));
}

TEST_CASE("the plan's subgoals follow the visited object points") {
  const SearchResult r = plan(example("store"), "buy two bottles of coke");
  REQUIRE(r.plan);
  REQUIRE(r.plan->subgoals.size() == 2);
  CHECK(r.plan->subgoals[0].object_point == 1); // the drinks fridge
  CHECK(r.plan->subgoals[1].object_point == 2); // the checkout counter
  CHECK(r.plan->subgoals[0].tuples.size() == 2);
  CHECK(r.plan->subgoals[1].tuples.size() == 1);
}

TEST_CASE("a zone the grasping hand cannot reach forces a handover") {
  const SearchResult r = plan(data("handover"), "hang the mug on the hook");
  REQUIRE(r.plan);
  CHECK(r.proven_optimal());
  REQUIRE(r.operations() == 3);
  const auto& ts = r.plan->subgoals.front().tuples;
  CHECK(ts[0].right.action == Primitive::grasp);
  CHECK(ts[1].right.action == Primitive::release);
  CHECK(ts[1].left.action == Primitive::grasp);
  CHECK(ts[2].left.action == Primitive::put);
  CHECK(contains(ts[1].right.reason, "so the left hand can take it"));
}

TEST_CASE("the walk breaks ties between plans with as few tuples") {
  const SearchResult r = plan(data("two_counters"), "ring the bell");
  REQUIRE(r.plan);
  CHECK(r.operations() == 1);
  REQUIRE(r.plan->subgoals.size() == 1);
  CHECK(r.plan->subgoals[0].object_point == 2); // the near counter, 1.5 m away rather than 6 m
  CHECK(r.path_length == doctest::Approx(1.5));
}

TEST_CASE("the empty plan is optimal when the goal already holds") {
  const SearchResult r = plan(data("already"), "turn the lamp on");
  REQUIRE(r.plan);
  CHECK(r.proven_optimal());
  CHECK(r.operations() == 0);
  CHECK(r.plan->subgoals.empty());
  CHECK(contains(r.message, "already holds"));
  const SearchResult off = plan(data("already"), "turn the lamp off");
  REQUIRE(off.plan);
  CHECK(off.operations() == 1);
}

TEST_CASE("a goal object out of reach of every stance gives no plan, with the reason") {
  const SearchResult r = plan(data("out_of_reach"), "put the ball on the table");
  CHECK(r.status == SearchStatus::no_plan);
  CHECK(!r.plan);
  CHECK(!r.proven_optimal());
  CHECK(contains(r.message, "no plan"));
  CHECK(contains(r.message, "ball is out of reach"));
}

TEST_CASE("a goal no action can achieve gives no plan, with the reason") {
  const SearchResult paint = plan(data("out_of_reach"), "paint the table red");
  CHECK(paint.status == SearchStatus::no_plan);
  CHECK(contains(paint.message, "\"table.color == red\" cannot be made to hold"));
  CHECK(paint.nodes_expanded == 0);
  const SearchResult move = plan(data("out_of_reach"), "move the table");
  CHECK(move.status == SearchStatus::no_plan);
  CHECK(contains(move.message, "table is fixed and cannot be moved"));
}

TEST_CASE("a goal whose conditions cannot hold together exhausts the search space") {
  const SearchResult r = plan(data("out_of_reach"), "put the cup on and off the table");
  CHECK(r.status == SearchStatus::no_plan);
  CHECK(contains(r.message, "no sequence of tuples reaches the goal"));
  CHECK(!contains(r.message, "cup is out of reach"));
}

TEST_CASE("an object point the agent cannot walk to is never visited and is named in the reason") {
  const SearchResult r = plan(data("walled"), "put the key on the shelf");
  CHECK(r.status == SearchStatus::no_plan);
  REQUIRE(r.unreachable.size() == 1);
  CHECK(r.unreachable[0].object_point == 2);
  CHECK(contains(r.message, "object point 2 (\"locked room table\")"));
  CHECK(contains(r.message, "key is out of reach"));
}

TEST_CASE("a node budget too small to prove optimality says so and never claims an optimal plan") {
  const SearchResult full = plan(example("store"), "heat a lunch box");
  REQUIRE(full.proven_optimal());
  REQUIRE(full.nodes_expanded > 10);
  for (std::size_t budget : {std::size_t{1}, std::size_t{10}, full.nodes_expanded - 1}) {
    INFO("budget " << budget);
    SearchOptions o;
    o.node_budget = budget;
    const SearchResult r = plan(example("store"), "heat a lunch box", o);
    CHECK(r.status == SearchStatus::unproven);
    CHECK(!r.proven_optimal());
    CHECK(r.nodes_expanded == budget);
    CHECK(contains(r.message, "budget exhausted after " + std::to_string(budget) + " node"));
    CHECK(contains(r.message, "no plan proven optimal"));
    CHECK(r.lower_bound <= full.operations());
    if (r.plan) {
      // The best found is a real plan, never better than the optimum.
      CHECK(r.operations() >= full.operations());
      loaded l = load(example("store"));
      SymbolicSimulator sim(l.scene, l.truth);
      CHECK(sim.run(*r.plan).ok());
    }
  }
  SearchOptions exact;
  exact.node_budget = full.nodes_expanded;
  CHECK(plan(example("store"), "heat a lunch box", exact).proven_optimal());
}

TEST_CASE("past the budget the best plan found is returned as unproven, or dropped when keep_unproven is off") {
  // Uniform cost (no heuristic) finds a plan long before it can prove it the cheapest.
  SearchOptions o;
  o.use_heuristic = false;
  const SearchResult full = plan(example("store"), "buy two bottles of coke", o);
  REQUIRE(full.proven_optimal());
  o.node_budget = full.nodes_expanded / 2;
  const SearchResult kept = plan(example("store"), "buy two bottles of coke", o);
  CHECK(kept.status == SearchStatus::unproven);
  CHECK(!kept.proven_optimal());
  REQUIRE(kept.plan);
  CHECK(kept.operations() >= full.operations());
  CHECK(contains(kept.message, "best plan found: " + std::to_string(kept.operations()) + " tuples, not proven optimal"));
  loaded l = load(example("store"));
  SymbolicSimulator sim(l.scene, l.truth);
  CHECK(sim.run(*kept.plan).ok());
  o.keep_unproven = false;
  const SearchResult dropped = plan(example("store"), "buy two bottles of coke", o);
  CHECK(dropped.status == SearchStatus::unproven);
  CHECK(!dropped.plan);
  CHECK(contains(dropped.message, "was found but is not returned"));
}

TEST_CASE("pruning and the heuristic never change the optimal Op. or walk") {
  const expected_task subset[] = {
      {"yard", "throw away a trash", 2},      {"yard", "carry the crate to the potting table", 2},
      {"kitchen", "open the jar", 2},          {"kitchen", "put the spoon in the drawer", 3},
      {"workshop", "put the battery in the drill", 2}, {"workshop", "hang the hammer on the pegboard", 3},
      {"yard", "water a flower", 2},
  };
  for (const expected_task& e : subset) {
    const std::string what = std::string(e.scene) + " / " + e.task;
    INFO(what);
    const SearchResult fast = plan(example(e.scene), e.task);
    SearchOptions plain;
    plain.prune_irrelevant = false;
    plain.use_heuristic = false;
    const SearchResult slow = plan(example(e.scene), e.task, plain);
    REQUIRE(fast.proven_optimal());
    REQUIRE(slow.proven_optimal());
    CHECK(fast.operations() == e.op);
    CHECK(slow.operations() == e.op);
    CHECK(fast.path_length == doctest::Approx(slow.path_length));
    CHECK(fast.nodes_expanded <= slow.nodes_expanded);
  }
}

TEST_CASE("the exact planner agrees with a brute-force search over every tuple on small generated worlds") {
  std::size_t compared = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    generated g = generate_world(seed);
    INFO("seed " << seed << ", goal " << g.spec.tasks[0].goal.front());
    const WorldTruth truth = compile_world(g.spec, g.scene, "generated");
    SymbolicSimulator sim(g.scene, truth);
    const WorldTask& task = sim.truth().tasks().front();
    const std::optional<std::size_t> brute = brute_force_op(sim, task, 5);
    for (int variant = 0; variant < 2; ++variant) {
      SearchOptions o;
      o.prune_irrelevant = variant == 0;
      o.use_heuristic = variant == 0;
      const SearchResult r = search_plan(sim, task, o);
      INFO("variant " << variant << ": " << r.message);
      if (!brute) {
        // Beyond 5 tuples or impossible: the planner must not find a shorter plan.
        CHECK((!r.plan || r.operations() > 5));
        continue;
      }
      REQUIRE(r.plan);
      CHECK(r.proven_optimal());
      CHECK(r.operations() == *brute);
      CHECK(sim.run(*r.plan, &task).ok());
    }
    if (brute) {
      ++compared;
      // The relaxed bound never overestimates: at every state of an optimal plan it is at most the tuples left.
      const Relevance rel = compute_relevance(sim.truth(), sim.scene(), task);
      detail::search::relaxed_bound bound(sim.truth(), sim.scene(), rel, task, sim.initial_state());
      const SearchResult r = search_plan(sim, task);
      REQUIRE(r.plan);
      WorldState s = sim.initial_state();
      std::size_t left = r.operations();
      CHECK(bound(s) <= left);
      for (const Subgoal& sg : r.plan->subgoals) {
        const Pose stance = stance_at(*sim.scene().find_object_point(sg.object_point), sim.scene().agent, sim.scene().body);
        for (const BimanualTuple& t : sg.tuples) {
          std::vector<Violation> v;
          s = sim.step(s, t, stance, 0, v);
          --left;
          CHECK(bound(s) <= left);
        }
      }
    }
  }
  CHECK(compared >= 30);
}

TEST_CASE("the search is deterministic") {
  const SearchResult a = plan(example("yard"), "clean up the yard");
  const SearchResult b = plan(example("yard"), "clean up the yard");
  REQUIRE(a.plan);
  REQUIRE(b.plan);
  CHECK(io::plan_to_json(*a.plan) == io::plan_to_json(*b.plan));
  CHECK(a.nodes_expanded == b.nodes_expanded);
}

TEST_CASE("choose_skills names each subgoal with the closest library skill") {
  const SkillChooser chooser(load_skill_library(BIMANUAL_SKILLS_DIR));
  SearchResult r = plan(example("store"), "heat a lunch box");
  REQUIRE(r.plan);
  CHECK(contains(r.plan->subgoals[0].skill, "one hand: grasp")); // the deterministic text before choosing
  choose_skills(r, chooser);
  CHECK(r.plan->subgoals[0].skill == "grab an item with one hand");
  CHECK(r.plan->subgoals[1].skill == "put an item inside and close the door");
  for (const Subgoal& s : r.plan->subgoals) CHECK(chooser.library().contains(s.skill));
  SearchResult crate = plan(example("yard"), "carry the crate to the potting table");
  choose_skills(crate, chooser);
  REQUIRE(crate.plan);
  CHECK(crate.plan->subgoals[0].skill == "carry an object with two hands");
  CHECK(crate.plan->subgoals[1].skill == "set down an object carried with two hands");
}

TEST_CASE("a scene without a navigation grid walks in straight lines") {
  loaded l = load(data("two_counters"));
  SymbolicSimulator sim(l.scene, l.truth);
  const SearchResult r = search_plan(sim, sim.truth().tasks().front());
  REQUIRE(r.plan);
  CHECK(r.path_length == doctest::Approx(1.5));
}
