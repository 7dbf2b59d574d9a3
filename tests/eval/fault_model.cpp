// Tests of include/bimanual/eval/fault_model.hpp: rate 0 passes every answer, rate 1 changes every one; each
// tuple mode applied to a correct answer makes the simulator report the violation it stands for, the JSON
// modes make the answer unparsable, the goal plan and skill choice modes break what they say; the same seed
// gives the same faults; the injected fraction at rate 0.3 is near 0.3; a reference Inner is borrowed.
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
  loaded l;
  Plan plan;
  std::vector<ChatRequest> requests; ///< goal plan, one skill choice and one tuples question per subgoal
  std::vector<subgoal_question> tuples;
};

task_questions questions(const task_case& tc) {
  task_questions q;
  q.l = load(tc.scene);
  SymbolicSimulator sim(q.l.scene, q.l.truth);
  const SearchResult r = search_plan(sim, *sim.truth().find_task(tc.task), q.l.nav);
  REQUIRE(r.plan);
  q.plan = *r.plan;
  q.requests.push_back(goal_plan_request(q.l.scene, tc.task));
  for (const Subgoal& s : q.plan.subgoals)
    q.requests.push_back(skill_request(q.l.scene, tc.task, s.goal, s.object_point, {"wipe a table", s.skill, "open a drawer"}));
  q.tuples = tuples_requests(q.l.scene, q.plan);
  for (const subgoal_question& t : q.tuples) q.requests.push_back(t.request);
  return q;
}

const std::vector<task_questions>& all_questions() {
  static const std::vector<task_questions> all = [] {
    std::vector<task_questions> out;
    for (const task_case& tc : example_tasks()) out.push_back(questions(tc));
    return out;
  }();
  return all;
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
  SymbolicSimulator sim(q.l.scene, q.l.truth);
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
      CHECK(codes_at(q, sq.subgoal, *parse_tuples(correct.text)).empty());
      const std::vector<FaultKind> applicable = applicable_faults(sq.request, correct, &q.l.scene);
      for (const auto& entry : expected) {
        const FaultKind kind = entry.first;
        const std::vector<ViolationCode>& wanted = entry.second;
        for (std::uint64_t seed = 1; seed <= 4; ++seed) {
          std::mt19937_64 rng(seed);
          const auto bad = inject_fault(kind, sq.request, correct, rng, &q.l.scene);
          CHECK(bad.has_value() == (std::find(applicable.begin(), applicable.end(), kind) != applicable.end()));
          if (!bad) break;
          CAPTURE(q.plan.task);
          CAPTURE(to_string(kind));
          CAPTURE(bad->text);
          const auto tuples = parse_tuples(bad->text);
          REQUIRE(tuples);
          const std::vector<ViolationCode> got = codes_at(q, sq.subgoal, *tuples);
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
  const auto tuples = parse_tuples(bad->text);
  REQUIRE(tuples);
  bool hallucinated = false;
  for (const BimanualTuple& t : *tuples)
    for (Hand h : {Hand::right, Hand::left})
      if (t.of(h).point && !q.l.scene.find_interaction_point(*t.of(h).point)) hallucinated = true;
  CHECK(hallucinated);
  CHECK(contains(codes_at(q, sq.subgoal, *tuples), ViolationCode::unknown_point));
}

TEST_CASE("the JSON modes make every stage's answer unparsable; truncation says length") {
  for (const task_questions& q : all_questions()) {
    OracleModel oracle(q.plan);
    std::uint64_t seed = 0;
    for (const ChatRequest& r : q.requests) {
      const ChatResponse correct = oracle.chat(r);
      REQUIRE(nlohmann::json::accept(correct.text));
      for (FaultKind k : {FaultKind::malformed_json, FaultKind::truncated}) {
        std::mt19937_64 rng(++seed);
        const auto bad = inject_fault(k, r, correct, rng);
        REQUIRE(bad);
        CHECK(!nlohmann::json::accept(bad->text));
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
    const auto hall = inject_fault(FaultKind::hallucinated_point, r, correct, rng, &q.l.scene);
    REQUIRE(hall);
    const nlohmann::json j = nlohmann::json::parse(hall->text);
    Plan p = q.plan;
    std::size_t unknown = 0;
    for (std::size_t i = 0; i < j["subgoals"].size(); ++i) {
      const point_id id = j["subgoals"][i]["object_point"].get<point_id>();
      if (!q.l.scene.find_object_point(id)) ++unknown;
      p.subgoals[i].object_point = id;
    }
    CHECK(unknown == 1);
    SymbolicSimulator sim(q.l.scene, q.l.truth);
    const SimulationReport report = sim.run(p);
    CHECK(contains(codes(report), ViolationCode::unknown_point));

    const auto missing = inject_fault(FaultKind::missing_field, r, correct, rng);
    REQUIRE(missing);
    const nlohmann::json m = nlohmann::json::parse(missing->text);
    std::size_t lacking = 0;
    for (const auto& s : m["subgoals"]) lacking += (!s.contains("goal") || !s.contains("object_point")) ? 1 : 0;
    CHECK(lacking == 1);
  }
}

TEST_CASE("an unknown skill is no candidate") {
  for (const task_questions& q : all_questions()) {
    OracleModel oracle(q.plan);
    for (const ChatRequest& r : q.requests) {
      if (r.schema->name != "bimanual_skill_choice") continue;
      const ChatResponse correct = oracle.chat(r);
      std::mt19937_64 rng(9);
      const auto bad = inject_fault(FaultKind::unknown_skill, r, correct, rng);
      REQUIRE(bad);
      const std::string skill = nlohmann::json::parse(bad->text)["skill"].get<std::string>();
      const std::string prompt = r.messages.back().text();
      CHECK(prompt.find(". " + skill + ":") == std::string::npos);
      CHECK(skill != nlohmann::json::parse(correct.text)["skill"].get<std::string>());
    }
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
  const task_questions& q = all_questions().front();
  FaultInjectingModel<OracleModel> model(OracleModel(q.plan), FaultOptions{0.3, 2024});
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
