// Tests of include/bimanual/eval/fault_model.hpp over the questions the planner really asks (planning/prompts.hpp):
// rate 0 passes every answer, rate 1 changes every one; each tuple mode applied to a correct answer makes the
// simulator report the violation it stands for, the JSON modes make the answer unparsable, the goal plan and skill
// choice modes break what they say and the planner's parsers send them back; the same seed gives the same faults;
// the injected fraction at rate 0.3 is near 0.3; a reference Inner is borrowed; and the real planner answered by
// the oracle at fault rate 0.3 plans (nearly) every example task with repair, fewer without.
#include "eval/eval_support.hpp"

#include <bimanual/eval/fault_model.hpp>
#include <bimanual/eval/oracle_model.hpp>
#include <bimanual/world/search.hpp>

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <map>
#include <random>
#include <string>
#include <vector>

using namespace bimanual;
using namespace eval_test;

static_assert(ModelClient<FaultInjectingModel<OracleModel>>);
static_assert(ModelClient<FaultInjectingModel<OracleModel&>>);

namespace {

static_assert(to_string(FaultKind::one_hand_drift) == "one_hand_drift");
static_assert(parse_fault_kind("inverted_pour") == FaultKind::inverted_pour);
static_assert(!parse_fault_kind("gremlins"));

/// One example task with its plan and every question of the pipeline about it, in order.
struct task_questions {
  example_scene s;
  Plan plan;
  std::vector<ChatRequest> requests; ///< goal plan, one skill choice and one tuples question per subgoal
  std::vector<std::vector<std::string>> candidates; ///< the candidate names of each skill choice, in order
  std::vector<subgoal_question> tuples;
};

task_questions questions(const example_task& tc) {
  task_questions q;
  q.s = load_example_scene(tc.scene);
  q.plan = exact_plan(q.s, tc.task);
  q.requests.push_back(goal_plan_ask(q.s.scene, tc.task));
  for (const Subgoal& sg : q.plan.subgoals) {
    // The candidates the planner retrieves for the subgoal's skill.
    const std::vector<const SkillPrototype*> top = retrieved(sg.skill, PlannerOptions{}.skill_candidates);
    REQUIRE(!top.empty());
    q.requests.push_back(skill_choice_ask(q.s.scene, tc.task, sg.goal, sg.skill, sg.object_point, top));
    q.candidates.push_back(names_of(top));
  }
  q.tuples = tuples_requests(q.s, q.plan);
  for (const subgoal_question& t : q.tuples) q.requests.push_back(t.request);
  return q;
}

const std::vector<task_questions>& all_questions() {
  static const std::vector<task_questions> all = [] {
    std::vector<task_questions> out;
    for (const example_task& tc : example_tasks()) out.push_back(questions(tc));
    return out;
  }();
  return all;
}

/// True when the planner's parser of the request's stage accepts `a` (the skill candidates are the schema's enum).
bool usable(const task_questions& q, const ChatRequest& r, const ChatResponse& a) {
  REQUIRE(r.schema);
  if (r.schema->name == goal_plan_schema_name) return static_cast<bool>(parse_goal_plan(a, q.s.scene));
  if (r.schema->name == skill_choice_schema_name)
    return static_cast<bool>(
        parse_skill_choice(a, r.schema->schema["properties"]["skill"]["enum"].get<std::vector<std::string>>()));
  return static_cast<bool>(parse_tuples(a));
}

/// The tuples of an answer, which must parse with the planner's parser.
std::vector<BimanualTuple> tuples_of(const ChatResponse& r) {
  const auto p = parse_tuples(r);
  REQUIRE_MESSAGE(p, p.error);
  return *p.value;
}

/// A model that always answers the same text.
struct fixed_model {
  std::string text;
  ChatResponse chat(const ChatRequest&) {
    ChatResponse r;
    r.text = text;
    r.finish_reason = "stop";
    return r;
  }
};

bool contains(const std::vector<ViolationCode>& codes, ViolationCode c) {
  return std::find(codes.begin(), codes.end(), c) != codes.end();
}

/// The codes the simulator reports at the tuples of subgoal `s` when its tuples are `tuples`.
std::vector<ViolationCode> codes_at(const task_questions& q, std::size_t s, const std::vector<BimanualTuple>& tuples) {
  Plan p = q.plan;
  std::size_t first = 0;
  for (std::size_t i = 0; i < s; ++i) first += p.subgoals[i].tuples.size();
  p.subgoals[s].tuples = tuples;
  SymbolicSimulator sim(q.s.scene, q.s.truth);
  const SimulationReport r = sim.run(p);
  std::vector<ViolationCode> out;
  for (const Violation& v : r.violations)
    if (v.tuple >= first && v.tuple < first + tuples.size()) out.push_back(v.code);
  return out;
}

} // namespace

TEST_CASE("fault kinds have names") {
  for (FaultKind k : all_fault_kinds) CHECK(parse_fault_kind(to_string(k)) == k);
}

TEST_CASE("at rate 0 no answer changes") {
  for (const task_questions& q : all_questions()) {
    OracleModel reference(q.plan);
    FaultInjectingModel<OracleModel> model(OracleModel(q.plan), FaultOptions{0.0, 7});
    for (const ChatRequest& r : q.requests) {
      const ChatResponse want = reference.chat(r);
      const ChatResponse got = model.chat(r);
      CHECK(got.text == want.text);
      CHECK(got.finish_reason == "stop");
      CHECK(!model.last_fault());
    }
    CHECK(model.calls() == q.requests.size());
    CHECK(model.injected() == 0);
    CHECK(model.not_applicable() == 0);
  }
}

TEST_CASE("at rate 1 every answer changes, each with a mode that applies to its stage") {
  std::map<FaultKind, std::size_t> seen;
  for (std::uint64_t seed = 11; seed <= 14; ++seed) {
    for (const task_questions& q : all_questions()) {
      OracleModel reference(q.plan);
      FaultInjectingModel<OracleModel> model(OracleModel(q.plan), FaultOptions{1.0, seed});
      for (const ChatRequest& r : q.requests) {
        const ChatResponse want = reference.chat(r);
        const ChatResponse got = model.chat(r);
        CHECK((got.text != want.text || got.finish_reason != want.finish_reason));
        REQUIRE(model.last_fault());
        const FaultKind k = *model.last_fault();
        ++seen[k];
        const std::string& schema = r.schema->name;
        if (schema == "bimanual_goal_plan")
          CHECK((k == FaultKind::malformed_json || k == FaultKind::truncated || k == FaultKind::hallucinated_point ||
                 k == FaultKind::missing_field));
        else if (schema == "bimanual_skill_choice")
          CHECK((k == FaultKind::malformed_json || k == FaultKind::truncated || k == FaultKind::unknown_skill));
        else
          CHECK((k != FaultKind::missing_field && k != FaultKind::unknown_skill));
      }
      CHECK(model.injected() == q.requests.size());
      CHECK(model.not_applicable() == 0);
    }
  }
  for (FaultKind k : all_fault_kinds) {
    CAPTURE(to_string(k));
    CHECK(seen[k] > 0);
  }
}

TEST_CASE("each tuple mode applied to a correct answer makes the simulator report its violation") {
  const std::map<FaultKind, std::vector<ViolationCode>> expected{
      {FaultKind::hallucinated_point, {ViolationCode::unknown_point}},
      {FaultKind::both_hands_one_object, {ViolationCode::conflict}},
      {FaultKind::wrong_zone, {ViolationCode::zone_violation}},
      {FaultKind::inverted_pour, {ViolationCode::affordance_mismatch}},
      {FaultKind::one_hand_drift,
       {ViolationCode::hand_busy, ViolationCode::regrasp, ViolationCode::zone_violation, ViolationCode::nothing_held,
        ViolationCode::held_by_other_hand}},
  };
  std::map<FaultKind, std::size_t> applied;
  for (const task_questions& q : all_questions()) {
    OracleModel oracle(q.plan);
    for (const subgoal_question& sq : q.tuples) {
      const ChatResponse correct = oracle.chat(sq.request);
      CHECK(codes_at(q, sq.subgoal, tuples_of(correct)).empty());
      const std::vector<FaultKind> applicable = applicable_faults(sq.request, correct, &q.s.scene);
      for (const auto& entry : expected) {
        const FaultKind kind = entry.first;
        const std::vector<ViolationCode>& wanted = entry.second;
        for (std::uint64_t seed = 1; seed <= 4; ++seed) {
          std::mt19937_64 rng(seed);
          const auto bad = inject_fault(kind, sq.request, correct, rng, &q.s.scene);
          CHECK(bad.has_value() == (std::find(applicable.begin(), applicable.end(), kind) != applicable.end()));
          if (!bad) break;
          CAPTURE(q.plan.task);
          CAPTURE(to_string(kind));
          CAPTURE(bad->text);
          const std::vector<ViolationCode> got = codes_at(q, sq.subgoal, tuples_of(*bad));
          CHECK(std::any_of(wanted.begin(), wanted.end(), [&](ViolationCode c) { return contains(got, c); }));
          ++applied[kind];
        }
      }
    }
  }
  for (const auto& entry : expected) {
    const FaultKind kind = entry.first;
    CAPTURE(to_string(kind));
    CHECK(applied[kind] >= 4); // at least one answer, at four seeds
  }
}

TEST_CASE("a hallucinated tuple point is one the scene lacks, and the rules say unknown_point without the scene too") {
  const task_questions& q = all_questions().front();
  OracleModel oracle(q.plan);
  const subgoal_question& sq = q.tuples.front();
  const ChatResponse correct = oracle.chat(sq.request);
  std::mt19937_64 rng(3);
  const auto bad = inject_fault(FaultKind::hallucinated_point, sq.request, correct, rng); // no scene given
  REQUIRE(bad);
  const std::vector<BimanualTuple> tuples = tuples_of(*bad);
  bool hallucinated = false;
  for (const BimanualTuple& t : tuples)
    for (Hand h : {Hand::right, Hand::left})
      if (t.of(h).point && !q.s.scene.find_interaction_point(*t.of(h).point)) hallucinated = true;
  CHECK(hallucinated);
  CHECK(contains(codes_at(q, sq.subgoal, tuples), ViolationCode::unknown_point));
}

TEST_CASE("the JSON modes make every stage's answer unparsable; truncation says length") {
  for (const task_questions& q : all_questions()) {
    OracleModel oracle(q.plan);
    std::uint64_t seed = 0;
    for (const ChatRequest& r : q.requests) {
      const ChatResponse correct = oracle.chat(r);
      REQUIRE(nlohmann::json::accept(correct.text));
      CHECK(usable(q, r, correct));
      for (FaultKind k : {FaultKind::malformed_json, FaultKind::truncated}) {
        std::mt19937_64 rng(++seed);
        const auto bad = inject_fault(k, r, correct, rng);
        REQUIRE(bad);
        CHECK(!nlohmann::json::accept(bad->text));
        CHECK_FALSE(usable(q, r, *bad));
        CHECK(bad->finish_reason == (k == FaultKind::truncated ? "length" : "stop"));
        if (k == FaultKind::truncated) CHECK(correct.text.starts_with(bad->text));
      }
    }
  }
}

TEST_CASE("goal plan faults: an object point the scene lacks, or a subgoal missing a field") {
  for (const task_questions& q : all_questions()) {
    OracleModel oracle(q.plan);
    const ChatRequest& r = q.requests.front();
    const ChatResponse correct = oracle.chat(r);
    std::mt19937_64 rng(5);
    const auto hall = inject_fault(FaultKind::hallucinated_point, r, correct, rng, &q.s.scene);
    REQUIRE(hall);
    const nlohmann::json j = nlohmann::json::parse(hall->text);
    Plan p = q.plan;
    std::size_t unknown = 0;
    for (std::size_t i = 0; i < j["subgoals"].size(); ++i) {
      const point_id id = j["subgoals"][i]["object_point"].get<point_id>();
      if (!q.s.scene.find_object_point(id)) ++unknown;
      p.subgoals[i].object_point = id;
    }
    CHECK(unknown == 1);
    CHECK_FALSE(usable(q, r, *hall)); // the planner's parser sends it back
    SymbolicSimulator sim(q.s.scene, q.s.truth);
    const SimulationReport report = sim.run(p);
    CHECK(contains(codes(report), ViolationCode::unknown_point));

    const auto missing = inject_fault(FaultKind::missing_field, r, correct, rng);
    REQUIRE(missing);
    const nlohmann::json m = nlohmann::json::parse(missing->text);
    std::size_t lacking = 0;
    for (const auto& s : m["subgoals"]) lacking += (!s.contains("goal") || !s.contains("object_point")) ? 1 : 0;
    CHECK(lacking == 1);
    CHECK_FALSE(usable(q, r, *missing));
  }
}

TEST_CASE("an unknown skill is no candidate") {
  for (const task_questions& q : all_questions()) {
    OracleModel oracle(q.plan);
    std::size_t asked = 0;
    for (const ChatRequest& r : q.requests) {
      if (r.schema->name != skill_choice_schema_name) continue;
      const std::vector<std::string>& names = q.candidates.at(asked++);
      const ChatResponse correct = oracle.chat(r);
      CHECK(parse_skill_choice(correct, names));
      std::mt19937_64 rng(9);
      const auto bad = inject_fault(FaultKind::unknown_skill, r, correct, rng);
      REQUIRE(bad);
      const std::string skill = nlohmann::json::parse(bad->text)["skill"].get<std::string>();
      CAPTURE(skill);
      CHECK(std::none_of(names.begin(), names.end(), [&](const std::string& n) { return iequals(n, skill); }));
      CHECK(skill != nlohmann::json::parse(correct.text)["skill"].get<std::string>());
      const auto parsed = parse_skill_choice(*bad, names);
      CHECK_FALSE(parsed);
      CHECK(parsed.error.find("one of the candidates") != std::string::npos);
    }
    CHECK(asked == q.candidates.size());
  }
}

TEST_CASE("modes that do not apply are not injected: the answer passes and counts as not applicable") {
  const task_questions& q = all_questions().front();
  FaultOptions o{1.0, 1};
  o.kinds = {FaultKind::inverted_pour, FaultKind::unknown_skill};
  OracleModel reference(q.plan);
  FaultInjectingModel<OracleModel> model(OracleModel(q.plan), o);
  const ChatRequest& goal = q.requests.front();
  CHECK(model.chat(goal).text == reference.chat(goal).text);
  CHECK(model.not_applicable() == 1);
  CHECK(model.injected() == 0);
  CHECK(!model.last_fault());

  // An empty answer: nothing applies, whatever the stage.
  FaultInjectingModel<fixed_model> empty(fixed_model{""}, FaultOptions{1.0, 1});
  CHECK(empty.chat(goal).text.empty());
  CHECK(empty.not_applicable() == 1);

  // An answer that is not the stage's JSON: only the JSON modes apply.
  ChatResponse prose;
  prose.text = "I would grasp the bottle.";
  prose.finish_reason = "stop";
  const std::vector<FaultKind> kinds = applicable_faults(q.tuples.front().request, prose);
  CHECK(kinds == std::vector<FaultKind>{FaultKind::malformed_json, FaultKind::truncated});
}

TEST_CASE("the same seed gives the same faults; another seed other faults") {
  const auto run = [](std::uint64_t seed) {
    std::vector<std::string> out;
    for (const task_questions& q : all_questions()) {
      FaultInjectingModel<OracleModel> model(OracleModel(q.plan), FaultOptions{0.5, seed});
      for (const ChatRequest& r : q.requests) {
        const ChatResponse resp = model.chat(r);
        out.push_back(resp.text + "|" + resp.finish_reason + "|" +
                      (model.last_fault() ? std::string(to_string(*model.last_fault())) : std::string("-")));
      }
    }
    return out;
  };
  const std::vector<std::string> a = run(42);
  CHECK(a == run(42));
  CHECK(a != run(43));
}

TEST_CASE("over 2000 calls at rate 0.3 the injected fraction is near 0.3, spread over the applicable modes") {
  // The oracle's correct goal plan, answered again and again (a fixed model: the oracle's simulated prompt cache
  // would compare every prompt with every earlier one).
  const task_questions& q = all_questions().front();
  const ChatResponse correct = OracleModel(q.plan).chat(q.requests.front());
  FaultInjectingModel<fixed_model> model(fixed_model{correct.text}, FaultOptions{0.3, 2024});
  for (int i = 0; i < 2000; ++i) (void)model.chat(q.requests.front());
  CHECK(model.calls() == 2000);
  const double fraction = static_cast<double>(model.injected()) / 2000.0;
  CHECK(fraction > 0.26);
  CHECK(fraction < 0.34);
  CHECK(model.not_applicable() == 0);
  // Four modes apply to a goal plan: each about a quarter of the faults.
  for (FaultKind k : {FaultKind::malformed_json, FaultKind::truncated, FaultKind::hallucinated_point, FaultKind::missing_field}) {
    CAPTURE(to_string(k));
    CHECK(model.injected(k) > model.injected() / 8);
    CHECK(model.injected(k) < model.injected() * 3 / 8);
  }
  CHECK(model.injected(FaultKind::wrong_zone) == 0);
}

TEST_CASE("a reference Inner is borrowed, not copied") {
  const task_questions& q = all_questions().front();
  OracleModel oracle(q.plan);
  FaultInjectingModel<OracleModel&> model(oracle, FaultOptions{0.0, 0});
  (void)model.chat(q.requests.front());
  (void)model.chat(q.requests.front());
  CHECK(oracle.calls() == 2);
  CHECK(&model.inner() == &oracle);
}

TEST_CASE("the planner answered by the oracle at fault rate 0.3 plans at least 99% of the tasks with repair, fewer without") {
  // Every example task, five trials each, each trial its own fixed fault seed: deterministic.
  struct trial_outcome {
    bool ok = false;          // a plan the simulator runs with no violation and the goal met
    std::size_t calls = 0;    // model calls
    std::size_t faults = 0;   // answers corrupted
    std::string failure;      // why there was no plan
    bool operator==(const trial_outcome&) const = default;
  };
  // One planner per scene (retrieval is indexed once), asking whichever model the trial has.
  struct trial_model {
    FaultInjectingModel<OracleModel>* current = nullptr;
    ChatResponse chat(const ChatRequest& r) { return current->chat(r); }
  } model_of_trial;
  std::map<std::string, basic_planner<trial_model&, HashingEmbedder, SceneNavigator>> planners;
  const auto run_all = [&](bool repair) {
    std::vector<trial_outcome> out;
    for (std::size_t t = 0; t < all_questions().size(); ++t) {
      const task_questions& q = all_questions()[t];
      const WorldTask* task = q.s.truth.find_task(q.plan.task);
      REQUIRE(task);
      for (std::uint64_t trial = 0; trial < 5; ++trial) {
        FaultOptions f(0.3, 2025u + 1009u * t + trial);
        f.scene = &q.s.scene;
        FaultInjectingModel<OracleModel> model(OracleModel(q.plan), f);
        model_of_trial.current = &model;
        auto& planner = planners.try_emplace(q.s.scene.name, model_of_trial, example_skills(), HashingEmbedder{}, q.s.nav)
                            .first->second;
        planner.options().repair = repair;
        const PlannerResult r = planner.plan(q.s.scene, q.plan.task, &q.s.truth);
        trial_outcome o;
        o.calls = r.trace.call_count();
        o.faults = model.injected();
        o.failure = std::string(to_string(r.failure));
        if (!repair) CHECK(r.trace.repair_count() == 0);
        if (r.ok()) {
          const SimulationReport check = SymbolicSimulator(q.s.scene, q.s.truth).run(*r.plan, task);
          o.ok = check.violations.empty() && check.goal_met;
        }
        out.push_back(std::move(o));
      }
    }
    return out;
  };
  const auto tally = [](const std::vector<trial_outcome>& v, auto field) {
    std::size_t n = 0;
    for (const trial_outcome& o : v) n += field(o);
    return n;
  };
  const std::vector<trial_outcome> with = run_all(true);
  const std::vector<trial_outcome> without = run_all(false);
  REQUIRE(with.size() == 13 * 5);
  REQUIRE(without.size() == with.size());
  const std::size_t ok_with = tally(with, [](const trial_outcome& o) { return o.ok ? 1u : 0u; });
  const std::size_t ok_without = tally(without, [](const trial_outcome& o) { return o.ok ? 1u : 0u; });
  const std::size_t faults_with = tally(with, [](const trial_outcome& o) { return o.faults; });
  const std::size_t faults_without = tally(without, [](const trial_outcome& o) { return o.faults; });
  std::string failed;
  for (std::size_t i = 0; i < with.size(); ++i)
    if (!with[i].ok) failed += " trial " + std::to_string(i) + ": " + with[i].failure + ";";
  INFO("with repair " << ok_with << "/" << with.size() << " (" << faults_with << " faults), without " << ok_without
                      << "/" << without.size() << " (" << faults_without << " faults); failed with repair:" << failed);
  CHECK(faults_with > with.size()); // faults were injected: more than one per plan on average
  CHECK(faults_without > 0);
  CHECK(ok_with * 100 >= with.size() * 99);
  CHECK(ok_without < ok_with);
  // Repairs cost calls: with repair, more calls over the run than without.
  CHECK(tally(with, [](const trial_outcome& o) { return o.calls; }) >
        tally(without, [](const trial_outcome& o) { return o.calls; }));
  // Deterministic given the seeds: the run without repair again gives the same outcomes.
  CHECK(run_all(false) == without);
}
