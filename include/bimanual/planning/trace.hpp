#pragma once
/// @file
/// The trace of a model-driven planning run: every model call with its stage, prompt, answer,
/// tokens, latency and retries, and whether its answer was used.
#include <bimanual/model/concepts.hpp>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace bimanual {

/// The pipeline stage a model call serves.
enum class PlanStage : unsigned char {
  goal_plan,    ///< BSP stage 1: ordered object points, subgoals and abstract skills
  skill_choice, ///< BSP stage 2: one canonical skill out of the retrieved candidates
  tuples,       ///< IPBP: the bimanual tuples of one subgoal
};

/// The stage's name ("goal_plan", "skill_choice", "tuples").
[[nodiscard]] constexpr std::string_view to_string(PlanStage s) noexcept {
  switch (s) {
    case PlanStage::goal_plan: return "goal_plan";
    case PlanStage::skill_choice: return "skill_choice";
    case PlanStage::tuples: return "tuples";
  }
  return "goal_plan";
}

/// One model call of a planning run.
struct ModelCall {
  PlanStage stage = PlanStage::goal_plan;           ///< what it was for
  std::optional<std::size_t> subgoal;               ///< the merged subgoal it served (none for the goal plan)
  unsigned repair = 0;                              ///< 0 for the first ask, k for the k-th repair
  ChatRequest request;                              ///< what was asked
  std::optional<ChatResponse> response;             ///< the answer (none when the call failed)
  std::string failure;                              ///< the transport or HTTP error, when the call failed
  std::string rejection;                            ///< why the answer was not used ("" when it was)
  /// True when the call answered and the answer was used.
  [[nodiscard]] bool accepted() const noexcept { return response.has_value() && rejection.empty(); }
};

/// Every model call of one run, in order.
struct PlanTrace {
  std::vector<ModelCall> calls; ///< in call order

  /// Calls made.
  [[nodiscard]] std::size_t call_count() const noexcept { return calls.size(); }
  /// Calls that were repairs.
  [[nodiscard]] std::size_t repair_count() const noexcept {
    std::size_t n = 0;
    for (const ModelCall& c : calls) n += c.repair > 0 ? 1 : 0;
    return n;
  }
  /// Calls of stage `s`.
  [[nodiscard]] std::size_t count(PlanStage s) const noexcept {
    std::size_t n = 0;
    for (const ModelCall& c : calls) n += c.stage == s ? 1 : 0;
    return n;
  }
  /// Token counts summed over every answered call.
  [[nodiscard]] Usage usage() const noexcept {
    Usage u;
    for (const ModelCall& c : calls)
      if (c.response) u += c.response->usage;
    return u;
  }
  /// Wall time spent waiting for answers, retries included.
  [[nodiscard]] std::chrono::microseconds latency() const noexcept {
    std::chrono::microseconds t{0};
    for (const ModelCall& c : calls)
      if (c.response) t += c.response->latency;
    return t;
  }
  /// HTTP retries over every call (attempts beyond the first).
  [[nodiscard]] std::size_t retries() const noexcept {
    std::size_t n = 0;
    for (const ModelCall& c : calls)
      if (c.response && c.response->attempts > 1) n += static_cast<std::size_t>(c.response->attempts - 1);
    return n;
  }
};

/// The trace as JSON: {"calls": [{stage, subgoal, repair, messages, schema, answer, finish_reason,
/// usage, latency_us, attempts, retry_waits_ms, failure, rejection}], "totals": {...}}.
[[nodiscard]] inline nlohmann::ordered_json trace_to_json(const PlanTrace& trace) {
  nlohmann::ordered_json calls = nlohmann::ordered_json::array();
  for (const ModelCall& c : trace.calls) {
    nlohmann::ordered_json j;
    j["stage"] = std::string(to_string(c.stage));
    j["subgoal"] = c.subgoal ? nlohmann::ordered_json(*c.subgoal) : nlohmann::ordered_json(nullptr);
    j["repair"] = c.repair;
    nlohmann::ordered_json messages = nlohmann::ordered_json::array();
    for (const Message& m : c.request.messages)
      messages.push_back({{"role", std::string(to_string(m.role))}, {"text", m.text()}});
    j["messages"] = std::move(messages);
    j["schema"] = c.request.schema ? nlohmann::ordered_json(c.request.schema->name) : nlohmann::ordered_json(nullptr);
    if (c.response) {
      const ChatResponse& r = *c.response;
      j["answer"] = r.text;
      j["finish_reason"] = r.finish_reason;
      j["model"] = r.model;
      j["usage"] = {{"prompt_tokens", r.usage.prompt_tokens},
                    {"completion_tokens", r.usage.completion_tokens},
                    {"cached_tokens", r.usage.cached_tokens}};
      j["latency_us"] = r.latency.count();
      j["attempts"] = r.attempts;
      nlohmann::ordered_json waits = nlohmann::ordered_json::array();
      for (auto w : r.retry_waits) waits.push_back(w.count());
      j["retry_waits_ms"] = std::move(waits);
      j["structured_output"] = std::string(to_string(r.structured));
    }
    if (!c.failure.empty()) j["failure"] = c.failure;
    j["rejection"] = c.rejection;
    calls.push_back(std::move(j));
  }
  const Usage u = trace.usage();
  nlohmann::ordered_json out;
  out["calls"] = std::move(calls);
  out["totals"] = {{"calls", trace.call_count()},
                   {"repairs", trace.repair_count()},
                   {"http_retries", trace.retries()},
                   {"prompt_tokens", u.prompt_tokens},
                   {"completion_tokens", u.completion_tokens},
                   {"cached_tokens", u.cached_tokens},
                   {"latency_us", trace.latency().count()}};
  return out;
}

} // namespace bimanual
