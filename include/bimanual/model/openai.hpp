#pragma once
/// @file
/// The OpenAI-compatible HTTP clients over libcurl: `openai_client` (POST /chat/completions) and
/// `openai_embedder` (POST /embeddings). They work against OpenAI, llama.cpp's `llama-server`,
/// vLLM and Ollama (see docs/model_client.md). Using them requires linking `bimanual::openai`;
/// this header does not include libcurl.

#include <bimanual/model/concepts.hpp>
#include <bimanual/model/error.hpp>
#include <bimanual/model/openai_wire.hpp>
#include <bimanual/model/retry.hpp>
#include <bimanual/version.hpp>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace bimanual {

/// One HTTP exchange as a trace sees it: the bodies, the status, the attempt and its latency.
/// It never holds headers or the API key (a key the server echoes is replaced by "[redacted]").
struct HttpExchange {
  std::string_view url;                 ///< the endpoint called
  std::string_view request_body;        ///< the JSON body sent
  std::string_view response_body;       ///< the body received (empty when none came)
  int status = 0;                       ///< the HTTP status, 0 when no answer came
  int attempt = 1;                      ///< which attempt of the call (1 = the first)
  std::chrono::microseconds latency{0}; ///< how long this attempt took
  std::string_view error;               ///< the transport's message when no answer came, else empty
};

/// A callback that sees every HTTP exchange (for traces and logs). An exception it throws ends the call.
using ExchangeHook = std::function<void(const HttpExchange&)>;

/// Where and how the HTTP clients connect.
struct ConnectionOptions {
  std::string base_url = "https://api.openai.com/v1"; ///< the API root, `/v1` included
  std::string api_key_env = "OPENAI_API_KEY"; ///< the environment variable holding the key; empty: never send one
  bool require_api_key = false;  ///< refuse to construct when the variable is unset or empty
  std::chrono::milliseconds connect_timeout{10'000}; ///< the longest wait for a connection, per attempt
  std::chrono::milliseconds total_timeout{120'000};  ///< the longest whole exchange, per attempt
  RetryPolicy retry{};                         ///< attempts and backoff
  std::optional<std::uint64_t> jitter_seed;    ///< fixes the backoff jitter (tests); random when absent
  std::vector<std::pair<std::string, std::string>> headers; ///< extra headers (`OpenAI-Organization`, ...)
  std::string user_agent = std::string("bimanual/") + version_string; ///< the User-Agent header
  std::string ca_file;       ///< a CA bundle for TLS instead of the system's (verification stays on)
  std::size_t max_response_bytes = 64u << 20; ///< a longer answer is a transport error
  ExchangeHook on_exchange;  ///< sees every exchange, if set
};

/// The chat client's settings.
struct OpenAIClientOptions : ConnectionOptions {
  std::string model = "gpt-4.1"; ///< the `model` field of every request
  bool json_schema_fallback = true; ///< when the server rejects json_schema, resend once as json_object and remember
  bool schema_in_prompt_on_fallback = true; ///< with json_object, append the schema to the last user message
  openai_wire::MaxTokensField max_tokens_field = openai_wire::MaxTokensField::max_tokens; ///< the token-limit field
  nlohmann::json extra_body = nlohmann::json::object(); ///< fields merged into every body (e.g. `{"cache_prompt": true}`)
};

/// Per-call settings that override the client's.
struct CallOptions {
  std::optional<std::string> model;                          ///< another model for this call
  std::optional<std::chrono::milliseconds> connect_timeout;  ///< another connect timeout
  std::optional<std::chrono::milliseconds> total_timeout;    ///< another total timeout
  std::optional<RetryPolicy> retry;                          ///< another retry policy
  ExchangeHook on_exchange; ///< sees this call's exchanges, besides the client's hook
};

/// A chat-completions client for any OpenAI-compatible server. Satisfies `ModelClient`.
///
/// Retries connection errors, timeouts, truncated answers, 408, 409, 429 and 5xx with exponential
/// backoff and full jitter, honouring `retry-after-ms` and `Retry-After` (capped); never retries
/// 400, 401, 403, 404 or a 429 `insufficient_quota`. What it cannot answer through is an
/// `http_error`. The API key is read from the environment at construction and never appears in
/// errors, traces or logs. Calls may run concurrently from several threads. A moved-from client
/// may only be destroyed or assigned to.
class openai_client {
 public:
  /// A client with `options`; throws `bimanual::error` for settings it cannot use.
  explicit openai_client(OpenAIClientOptions options = {});
  ~openai_client();
  openai_client(openai_client&&) noexcept;
  openai_client& operator=(openai_client&&) noexcept;
  openai_client(const openai_client&) = delete;
  openai_client& operator=(const openai_client&) = delete;

  /// Sends `request` and returns the first choice's answer.
  [[nodiscard]] ChatResponse chat(const ChatRequest& request) const;
  /// Sends `request` with per-call overrides.
  [[nodiscard]] ChatResponse chat(const ChatRequest& request, const CallOptions& call) const;

  /// The settings the client was made with.
  [[nodiscard]] const OpenAIClientOptions& options() const noexcept;
  /// The full URL of the chat endpoint.
  [[nodiscard]] const std::string& chat_url() const noexcept;
  /// True when an API key was found in the environment (the key itself is not exposed).
  [[nodiscard]] bool has_api_key() const noexcept;
  /// The response_format a schema is sent with now: json_schema, or json_object after the server rejected it.
  [[nodiscard]] StructuredOutput structured_output() const noexcept;

 private:
  struct impl;
  std::unique_ptr<impl> impl_;
};

/// The embedder's settings.
struct OpenAIEmbedderOptions : ConnectionOptions {
  std::string model = "text-embedding-3-small"; ///< the `model` field of every request
  std::size_t batch_size = 64;  ///< inputs per request
  std::optional<std::size_t> dimensions; ///< the vectors' length; when set every vector is checked against it
  bool send_dimensions = true; ///< also send `dimensions` (OpenAI's text-embedding-3 models shorten to it)
  nlohmann::json extra_body = nlohmann::json::object(); ///< fields merged into every body
};

/// A text embedder over POST /embeddings: `dimension()`, `embed(text)`, `embed_batch(texts)`
/// (inputs sent in batches of `batch_size`, results reordered by their `index`). Satisfies
/// `BatchEmbedder` (skills/embedder.hpp). Failures are `http_error`s, as for `openai_client`.
/// Calls may run concurrently; a moved-from embedder may only be destroyed or assigned to.
class openai_embedder {
 public:
  /// An embedder with `options`; throws `bimanual::error` for settings it cannot use.
  explicit openai_embedder(OpenAIEmbedderOptions options = {});
  ~openai_embedder();
  openai_embedder(openai_embedder&&) noexcept;
  openai_embedder& operator=(openai_embedder&&) noexcept;
  openai_embedder(const openai_embedder&) = delete;
  openai_embedder& operator=(const openai_embedder&) = delete;

  /// The vectors' length: the configured one, else the one seen in the first answer, else learned
  /// now from one embedding request.
  [[nodiscard]] std::size_t dimension() const;
  /// The vector of one text.
  [[nodiscard]] std::vector<float> embed(std::string_view text) const;
  /// The vectors of `texts`, in their order.
  [[nodiscard]] std::vector<std::vector<float>> embed_batch(std::span<const std::string> texts) const;

  /// The settings the embedder was made with.
  [[nodiscard]] const OpenAIEmbedderOptions& options() const noexcept;
  /// The full URL of the embeddings endpoint.
  [[nodiscard]] const std::string& embeddings_url() const noexcept;
  /// True when an API key was found in the environment.
  [[nodiscard]] bool has_api_key() const noexcept;
  /// Tokens used by all requests so far.
  [[nodiscard]] Usage usage() const;
  /// HTTP requests sent so far, retries included.
  [[nodiscard]] std::size_t requests_sent() const noexcept;

 private:
  struct impl;
  std::unique_ptr<impl> impl_;
};

} // namespace bimanual
