// openai_client: POST /chat/completions with retries and the json_schema fallback.

#include <bimanual/model/openai.hpp>

#include "http.hpp"

#include <atomic>
#include <utility>

namespace bimanual {

struct openai_client::impl {
  OpenAIClientOptions options;
  openai_detail::http_endpoint endpoint;
  std::string url;
  std::atomic<bool> schema_rejected{false};

  explicit impl(OpenAIClientOptions o)
      : options(std::move(o)), endpoint(options, "openai_client"), url(endpoint.url("/chat/completions")) {
    if (options.model.empty()) throw error("openai_client: model must not be empty");
  }
};

openai_client::openai_client(OpenAIClientOptions options) : impl_(std::make_unique<impl>(std::move(options))) {}
openai_client::~openai_client() = default;
openai_client::openai_client(openai_client&&) noexcept = default;
openai_client& openai_client::operator=(openai_client&&) noexcept = default;

const OpenAIClientOptions& openai_client::options() const noexcept { return impl_->options; }
const std::string& openai_client::chat_url() const noexcept { return impl_->url; }
bool openai_client::has_api_key() const noexcept { return impl_->endpoint.has_key(); }
StructuredOutput openai_client::structured_output() const noexcept {
  return impl_->schema_rejected.load() ? StructuredOutput::json_object : StructuredOutput::json_schema;
}

ChatResponse openai_client::chat(const ChatRequest& request) const { return chat(request, CallOptions{}); }

ChatResponse openai_client::chat(const ChatRequest& request, const CallOptions& call) const {
  impl& m = *impl_;
  const openai_detail::call_settings settings = m.endpoint.settings(&call);
  openai_detail::call_stats stats;
  const std::string model = call.model.value_or(m.options.model);
  if (model.empty()) throw error("openai_client: model must not be empty");

  StructuredOutput mode = StructuredOutput::none;
  const auto make_body = [&] {
    openai_wire::ChatBodyOptions body;
    body.model = model;
    body.max_tokens_field = m.options.max_tokens_field;
    body.schema_in_prompt = m.options.schema_in_prompt_on_fallback;
    body.extra_body = m.options.extra_body;
    mode = !request.schema ? StructuredOutput::none
                           : (m.schema_rejected.load() ? StructuredOutput::json_object : StructuredOutput::json_schema);
    body.structured = mode;
    return openai_wire::chat_body(request, body).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  };
  const auto fallback = [&](const openai_detail::http_result& r, const ServerError& e) {
    if (!m.options.json_schema_fallback || mode != StructuredOutput::json_schema) return false;
    if (!openai_wire::rejects_json_schema(static_cast<int>(r.status), e, r.body)) return false;
    m.schema_rejected.store(true);
    return true;
  };

  const openai_detail::http_result r = m.endpoint.post(m.url, make_body, settings, stats, fallback);

  openai_wire::ChatCompletion c;
  try {
    c = openai_wire::parse_chat_completion(r.body, "<response from " + openai_detail::display_url(m.url) + ">");
  } catch (const parse_error& e) {
    std::string what = e.what();
    const nlohmann::json j = nlohmann::json::parse(r.body, nullptr, false);
    if (j.is_object() && j.contains("error")) what += "; the server says: " + parse_server_error(r.body).message;
    throw m.endpoint.invalid_response(r, m.url, what, stats);
  }

  ChatResponse out;
  out.text = std::move(c.text);
  out.finish_reason = std::move(c.finish_reason);
  out.refusal = std::move(c.refusal);
  out.usage = c.usage;
  out.model = std::move(c.model);
  out.id = std::move(c.id);
  out.attempts = stats.attempts;
  out.latency =
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - stats.started);
  out.retry_waits = std::move(stats.waits);
  out.structured = mode;
  return out;
}

} // namespace bimanual
