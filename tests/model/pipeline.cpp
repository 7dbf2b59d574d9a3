// The model-driven planner end to end over real HTTP: the OpenAI-compatible client (libcurl) talks to a
// loopback server that this suite starts, speaking the OpenAI wire format. The server's answers come from a
// fixture: the oracle model (answers derived from the exact planner), optionally corrupted for the first
// answers of a stage. Every example task is planned; every adversarial case ends in a valid plan or a clear
// error, and nothing hangs (every wait is bounded).
#include <bimanual/eval/fault_model.hpp>
#include <bimanual/eval/oracle_model.hpp>
#include <bimanual/model/openai.hpp>
#include <bimanual/planning/planner.hpp>

#include "support/example_scenes.hpp"
#include "support/loopback_client.hpp"
#include "support/loopback_model.hpp"
#include "support/loopback_server.hpp"

#include <doctest/doctest.h>

#include <chrono>
#include <map>
#include <mutex>
#include <random>
#include <string>

using namespace bimanual;
using namespace bimanual::test;
using namespace std::chrono_literals;
using nlohmann::json;

namespace {

/// A loopback OpenAI-compatible server answering from the oracle of one task; the first answer of a stage to
/// which a given fault kind applies is corrupted with it, once.
struct oracle_server {
  loopback_server server;
  OracleModel oracle;
  std::mutex mutex;
  std::map<std::string, FaultKind> faults; // by schema name, each injected once
  std::mt19937_64 rng{7};
  const Scene* scene = nullptr;
  std::vector<std::string> injected;

  oracle_server(const example_scene& s, const std::string& task) : oracle(s.scene, s.truth, task, s.nav), scene(&s.scene) {
    server.respond_with("/v1/chat/completions", [this](const RecordedRequest& req) {
      const ChatRequest r = chat_request_from_wire(req.json());
      std::lock_guard<std::mutex> lock(mutex);
      ChatResponse a = oracle.chat(r);
      const std::string stage = r.schema ? r.schema->name : "";
      if (const auto f = faults.find(stage); f != faults.end())
        if (auto bad = inject_fault(f->second, r, a, rng, scene)) {
          a = *bad;
          injected.emplace_back(to_string(f->second));
          faults.erase(f);
        }
      return chat_answer(a);
    });
  }
};


/// Plans `task` of `s` with the model at `base_url`, verified by the scene's world truth.
PlannerResult plan_over_http(const example_scene& s, const std::string& task, const OpenAIClientOptions& o,
                             PlannerOptions options = {}) {
  openai_client client(o);
  basic_planner planner(client, example_skills(), HashingEmbedder{}, s.nav, options);
  return planner.plan(s.scene, task, &s.truth);
}

const example_scene& store() {
  static const example_scene s = load_example_scene("store");
  return s;
}

} // namespace

TEST_CASE("every example task is planned over HTTP from the oracle's answers, verified by the world") {
  for (const example_task& t : example_tasks()) {
    CAPTURE(t.task);
    const example_scene s = load_example_scene(t.scene);
    oracle_server srv(s, t.task);
    const PlannerResult r = plan_over_http(s, t.task, loopback_client_options(srv.server.base_url()));
    REQUIRE_MESSAGE(r.ok(), r.message);
    CHECK(r.goal_judged);
    CHECK(r.trace.repair_count() == 0);
    CHECK(r.plan->operations() == srv.oracle.plan().operations());
    // Model economy: at most 1 + 2 x subgoals calls without repairs.
    CHECK(r.trace.call_count() <= 1 + 2 * r.merge.subgoals.size());
    CHECK(r.trace.usage().cached_tokens > 0);
    const SimulationReport check = SymbolicSimulator(s.scene, s.truth).run(*r.plan);
    CHECK(check.violations.empty());
    CHECK(check.goal_met);
  }
}

TEST_CASE("adversarial answers over HTTP are repaired into a valid plan") {
  struct fault_case {
    const char* stage;
    FaultKind kind;
    const char* task;
    const char* rejection; // what the repair request names
  };
  const fault_case cases[] = {
      {"bimanual_goal_plan", FaultKind::malformed_json, "heat a lunch box", "JSON"},
      {"bimanual_goal_plan", FaultKind::hallucinated_point, "heat a lunch box", "object_point"},
      {"bimanual_tuples", FaultKind::malformed_json, "heat a lunch box", "JSON"},
      {"bimanual_tuples", FaultKind::hallucinated_point, "heat a lunch box", "unknown_point"},
      {"bimanual_tuples", FaultKind::both_hands_one_object, "heat a lunch box", "conflict"},
      {"bimanual_tuples", FaultKind::wrong_zone, "heat a lunch box", "zone_violation"},
      {"bimanual_tuples", FaultKind::one_hand_drift, "buy two bottles of coke", "hand_busy"},
      {"bimanual_tuples", FaultKind::truncated, "heat a lunch box", "token limit"},
      {"bimanual_skill_choice", FaultKind::unknown_skill, "heat a lunch box", "one of the candidates"},
  };
  for (const fault_case& c : cases) {
    CAPTURE(c.stage);
    CAPTURE(to_string(c.kind));
    oracle_server srv(store(), c.task);
    srv.faults[c.stage] = c.kind;
    const PlannerResult r = plan_over_http(store(), c.task, loopback_client_options(srv.server.base_url()));
    REQUIRE_MESSAGE(r.ok(), r.message);
    REQUIRE(srv.injected.size() == 1);
    CHECK(r.trace.repair_count() == 1);
    std::string rejection;
    for (const ModelCall& call : r.trace.calls) rejection += call.rejection;
    CHECK(rejection.find(c.rejection) != std::string::npos);
  }
}

TEST_CASE("an inverted pour over HTTP is caught by affordance_mismatch and repaired") {
  const example_scene cafe = load_example_scene("cafe");
  oracle_server srv(cafe, "pour a tea");
  srv.faults["bimanual_tuples"] = FaultKind::inverted_pour;
  const PlannerResult r = plan_over_http(cafe, "pour a tea", loopback_client_options(srv.server.base_url()));
  REQUIRE_MESSAGE(r.ok(), r.message);
  REQUIRE(srv.injected.size() == 1);
  std::string rejection;
  for (const ModelCall& call : r.trace.calls) rejection += call.rejection;
  CHECK(rejection.find("affordance_mismatch") != std::string::npos);
}

TEST_CASE("transport trouble over HTTP: retried statuses plan, fatal ones end clearly") {
  SUBCASE("429 with Retry-After, then success") {
    oracle_server srv(store(), "heat a lunch box");
    ScriptedResponse busy = failure(429, "Rate limit reached", "requests", "rate_limit_exceeded");
    busy.headers.emplace_back("Retry-After", "0");
    srv.server.script("/v1/chat/completions", busy);
    const PlannerResult r = plan_over_http(store(), "heat a lunch box", loopback_client_options(srv.server.base_url()));
    REQUIRE_MESSAGE(r.ok(), r.message);
    CHECK(r.trace.retries() == 1);
    CHECK(r.trace.calls[0].response->attempts == 2);
  }
  SUBCASE("500 then success") {
    oracle_server srv(store(), "heat a lunch box");
    srv.server.script("/v1/chat/completions", failure(500, "internal error", "server_error"));
    const PlannerResult r = plan_over_http(store(), "heat a lunch box", loopback_client_options(srv.server.base_url()));
    REQUIRE_MESSAGE(r.ok(), r.message);
    CHECK(r.trace.retries() == 1);
  }
  SUBCASE("401 is not retried and ends the run as model_unavailable") {
    oracle_server srv(store(), "heat a lunch box");
    srv.server.script("/v1/chat/completions", failure(401, "Incorrect API key provided", "invalid_request_error",
                                                      "invalid_api_key"));
    const PlannerResult r = plan_over_http(store(), "heat a lunch box", loopback_client_options(srv.server.base_url()));
    CHECK(r.failure == PlanFailure::model_unavailable);
    CHECK(r.message.find("401") != std::string::npos);
    CHECK(r.message.find("Incorrect API key") != std::string::npos);
    CHECK(srv.server.request_count() == 1);
  }
  SUBCASE("an answer slower than the timeout, every attempt, ends the run without hanging") {
    oracle_server srv(store(), "heat a lunch box");
    for (int i = 0; i < 3; ++i) {
      ScriptedResponse slow = ok_text("{}");
      slow.delay = 3000ms;
      srv.server.script("/v1/chat/completions", slow);
    }
    OpenAIClientOptions o = loopback_client_options(srv.server.base_url());
    o.total_timeout = 200ms;
    const PlannerResult r = plan_over_http(store(), "heat a lunch box", o);
    CHECK(r.failure == PlanFailure::model_unavailable);
    CHECK(r.trace.call_count() == 1);
  }
  SUBCASE("a slow answer once, then a prompt one, plans") {
    oracle_server srv(store(), "heat a lunch box");
    ScriptedResponse slow = ok_text("{}");
    slow.delay = 3000ms;
    srv.server.script("/v1/chat/completions", slow);
    OpenAIClientOptions o = loopback_client_options(srv.server.base_url());
    o.total_timeout = 1500ms; // far below the 3 s delay, far above a prompt answer even under sanitizers
    const PlannerResult r = plan_over_http(store(), "heat a lunch box", o);
    REQUIRE_MESSAGE(r.ok(), r.message);
  }
  SUBCASE("a truncated body is retried") {
    oracle_server srv(store(), "heat a lunch box");
    ScriptedResponse cut = ok_text(R"({"subgoals": []})");
    cut.truncate_after = 10;
    srv.server.script("/v1/chat/completions", cut);
    const PlannerResult r = plan_over_http(store(), "heat a lunch box", loopback_client_options(srv.server.base_url()));
    REQUIRE_MESSAGE(r.ok(), r.message);
    CHECK(r.trace.retries() == 1);
  }
  SUBCASE("finish_reason length on the wire is repaired") {
    oracle_server srv(store(), "heat a lunch box");
    ChatBody b;
    b.content = R"({"subgoals": [{"object_point": 3)";
    b.finish_reason = "length";
    srv.server.script("/v1/chat/completions", ok(b));
    const PlannerResult r = plan_over_http(store(), "heat a lunch box", loopback_client_options(srv.server.base_url()));
    REQUIRE_MESSAGE(r.ok(), r.message);
    CHECK(r.trace.calls[0].rejection.find("token limit") != std::string::npos);
  }
  SUBCASE("connection refused ends the run as model_unavailable") {
    const PlannerResult r = plan_over_http(store(), "heat a lunch box", loopback_client_options(refused_url()));
    CHECK(r.failure == PlanFailure::model_unavailable);
    CHECK_FALSE(r.message.empty());
  }
}
