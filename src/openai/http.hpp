#pragma once
/// @file
/// Internal: one JSON POST over libcurl and the retry loop shared by the chat client and the
/// embedder. Not installed.

#include <bimanual/model/error.hpp>
#include <bimanual/model/openai.hpp>
#include <bimanual/model/retry.hpp>

#include <chrono>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace bimanual::openai_detail {

/// Calls `curl_global_init` exactly once in the process.
void ensure_curl_global_init();

/// `text` with every occurrence of `secret` replaced by "[redacted]".
[[nodiscard]] std::string redact(std::string text, std::string_view secret);

/// `url` without user information ("https://user:pass@host/..." becomes "https://host/...").
[[nodiscard]] std::string display_url(std::string_view url);

/// What one attempt produced.
struct http_result {
  int curl_code = 0;                         ///< CURLcode of the transfer (0: an answer came)
  std::string curl_message;                  ///< the transport's description when curl_code != 0
  long status = 0;                           ///< the HTTP status, 0 without an answer
  std::string body;                          ///< the body received
  std::map<std::string, std::string> headers; ///< response headers, names in lower case (last value wins)
  std::chrono::microseconds latency{0};      ///< how long the attempt took

  /// The header `name` (lower case), if present.
  [[nodiscard]] std::optional<std::string_view> header(const std::string& name) const {
    auto it = headers.find(name);
    if (it == headers.end()) return std::nullopt;
    return std::string_view(it->second);
  }
};

/// The settings of one call after per-call overrides.
struct call_settings {
  RetryPolicy retry;                              ///< attempts and backoff
  std::chrono::milliseconds connect_timeout{0};   ///< per attempt
  std::chrono::milliseconds total_timeout{0};     ///< per attempt
  const ExchangeHook* call_hook = nullptr;        ///< the call's own hook, if any
};

/// What a call spent.
struct call_stats {
  int attempts = 0;                                   ///< HTTP requests sent
  std::vector<std::chrono::milliseconds> waits;       ///< waits before retries
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now(); ///< when the call began
};

/// A failed attempt, decided: the error to raise and whether the loop may retry it.
[[nodiscard]] HttpErrorInfo classify_failure(const http_result& r, const std::string& url, std::string_view secret,
                                             const call_settings& s);

/// A JSON endpoint root with its key, timeouts, retry policy and jitter source.
class http_endpoint {
 public:
  /// Validates `options` (throws `bimanual::error`) and reads the key from the environment.
  http_endpoint(const ConnectionOptions& options, std::string_view who);
  ~http_endpoint();
  http_endpoint(const http_endpoint&) = delete;
  http_endpoint& operator=(const http_endpoint&) = delete;

  /// The full URL of `path` ("/chat/completions").
  [[nodiscard]] std::string url(std::string_view path) const;
  /// True when a key was found.
  [[nodiscard]] bool has_key() const noexcept { return !key_.empty(); }
  /// The settings of a call with `call` overrides (null: none).
  [[nodiscard]] call_settings settings(const CallOptions* call) const;

  /// Decides, after a failed HTTP status, whether to resend at once with a changed body
  /// (the json_schema fallback); returning true consumes no retry.
  using resend_rule = std::function<bool(const http_result&, const ServerError&)>;

  /// POSTs the body `make_body()` gives (asked again before every attempt) to `url` and retries
  /// by the policy. Returns the 2xx result; throws `http_error` otherwise.
  [[nodiscard]] http_result post(const std::string& url, const std::function<std::string()>& make_body,
                                 const call_settings& s, call_stats& stats, const resend_rule& resend = {}) const;

  /// The key, for redaction of server text.
  [[nodiscard]] std::string_view secret() const noexcept { return key_; }
  /// An invalid-response error for a 2xx body that could not be read.
  [[nodiscard]] http_error invalid_response(const http_result& r, const std::string& url, const std::string& what,
                                            const call_stats& stats) const;

 private:
  [[nodiscard]] http_result perform(const std::string& url, const std::string& body, const call_settings& s) const;

  ConnectionOptions options_;
  std::string base_;
  std::string key_;
  mutable std::mutex rng_mutex_;
  mutable JitterSource rng_;
};

} // namespace bimanual::openai_detail
