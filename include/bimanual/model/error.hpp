#pragma once
/// @file
/// Errors of the model clients: `http_error` (a call that failed for good: HTTP status,
/// transport, timeout, truncated or unreadable answer) and `replay_miss` (a cassette without
/// the request). Both derive from `bimanual::error`. Neither ever carries an API key.

#include <bimanual/error.hpp>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace bimanual {

/// What went wrong with an HTTP call.
enum class HttpFailure : unsigned char {
  status,           ///< the server answered with a status that is not 2xx
  connect,          ///< no connection: refused, unreachable, name not resolved
  timeout,          ///< the connect timeout or the total timeout ran out
  truncated,        ///< the answer ended before its announced length (curl error 18)
  transport,        ///< another transport failure (TLS, send or receive error, ...)
  invalid_response, ///< a 2xx answer that is not what the endpoint returns
};

/// The failure's name ("status", "connect", "timeout", "truncated", "transport", "invalid_response").
[[nodiscard]] constexpr std::string_view to_string(HttpFailure f) noexcept {
  switch (f) {
    case HttpFailure::status: return "status";
    case HttpFailure::connect: return "connect";
    case HttpFailure::timeout: return "timeout";
    case HttpFailure::truncated: return "truncated";
    case HttpFailure::transport: return "transport";
    case HttpFailure::invalid_response: return "invalid_response";
  }
  return "transport";
}

/// The failure named `name`, or nothing.
[[nodiscard]] constexpr std::optional<HttpFailure> parse_http_failure(std::string_view name) noexcept {
  for (HttpFailure f : {HttpFailure::status, HttpFailure::connect, HttpFailure::timeout, HttpFailure::truncated,
                        HttpFailure::transport, HttpFailure::invalid_response})
    if (to_string(f) == name) return f;
  return std::nullopt;
}

/// The error a server's answer describes, from whichever envelope it used.
struct ServerError {
  std::string message; ///< the human-readable message
  std::string type;    ///< the error's type ("invalid_request_error", "insufficient_quota", ...), may be empty
  std::string code;    ///< the error's code ("invalid_api_key", "insufficient_quota", "400", ...), may be empty
  std::string param;   ///< the request parameter at fault, may be empty
  friend bool operator==(const ServerError&, const ServerError&) = default;
};

namespace model_detail {

/// `s` with runs of whitespace collapsed to one space, trimmed, and cut to `limit` characters.
[[nodiscard]] inline std::string squeeze_text(std::string_view s, std::size_t limit) {
  std::string out;
  bool space = false;
  for (char c : s) {
    if (c == ' ' || c == '\n' || c == '\r' || c == '\t') {
      space = !out.empty();
      continue;
    }
    if (space) out += ' ';
    space = false;
    out += c;
    if (out.size() >= limit) {
      out += "...";
      break;
    }
  }
  return out;
}

/// A JSON value as error text: strings as they are, numbers and other values dumped, null as empty.
[[nodiscard]] inline std::string error_field_text(const nlohmann::json& v) {
  if (v.is_null()) return {};
  if (v.is_string()) return v.get<std::string>();
  return v.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

/// The field `key` of object `j` as error text (empty when absent).
[[nodiscard]] inline std::string error_field(const nlohmann::json& j, const char* key) {
  if (!j.is_object()) return {};
  auto it = j.find(key);
  return it == j.end() ? std::string{} : error_field_text(*it);
}

} // namespace model_detail

/// The longest server message kept, in characters.
inline constexpr std::size_t max_server_message = 1000;

/// Reads the error in a server's answer body. Understands the OpenAI envelope
/// `{"error": {"message", "type", "code", "param"}}` (also used by llama.cpp and Ollama), flat
/// ones `{"error": "text"}`, `{"message": ..., "type": ..., "code": ...}` (vLLM) and
/// `{"detail": ...}` (FastAPI, a string or a list of `{"msg"}`), and plain text.
[[nodiscard]] inline ServerError parse_server_error(std::string_view body) {
  ServerError e;
  const nlohmann::json j = nlohmann::json::parse(body.begin(), body.end(), nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    e.message = model_detail::squeeze_text(body, max_server_message);
    return e;
  }
  if (auto it = j.find("error"); it != j.end()) {
    if (it->is_object()) {
      e.message = model_detail::error_field(*it, "message");
      e.type = model_detail::error_field(*it, "type");
      e.code = model_detail::error_field(*it, "code");
      e.param = model_detail::error_field(*it, "param");
    } else {
      e.message = model_detail::error_field_text(*it);
      e.type = model_detail::error_field(j, "type");
      e.code = model_detail::error_field(j, "code");
    }
  }
  if (e.message.empty() && j.contains("message")) {
    e.message = model_detail::error_field(j, "message");
    if (e.type.empty()) e.type = model_detail::error_field(j, "type");
    if (e.code.empty()) e.code = model_detail::error_field(j, "code");
    if (e.param.empty()) e.param = model_detail::error_field(j, "param");
  }
  if (e.message.empty() && j.contains("detail")) {
    const nlohmann::json& d = j["detail"];
    if (d.is_array()) {
      for (const nlohmann::json& item : d) {
        std::string m = item.is_object() && item.contains("msg") ? model_detail::error_field(item, "msg")
                                                                  : model_detail::error_field_text(item);
        if (item.is_object() && item.contains("loc")) m = model_detail::error_field(item, "loc") + ": " + m;
        if (!e.message.empty()) e.message += "; ";
        e.message += m;
      }
    } else {
      e.message = model_detail::error_field_text(d);
    }
  }
  if (e.message.empty()) e.message = model_detail::squeeze_text(body, max_server_message);
  e.message = model_detail::squeeze_text(e.message, max_server_message);
  return e;
}

/// Everything known about a failed call.
struct HttpErrorInfo {
  HttpFailure failure = HttpFailure::transport; ///< what kind of failure
  int status = 0;                 ///< the HTTP status, 0 when no answer came
  std::string url;                ///< the endpoint called (never with credentials)
  std::string server_message;     ///< the server's message (status and invalid-response failures)
  std::string code;               ///< the server's error code, may be empty
  std::string type;               ///< the server's error type, may be empty
  std::string transport_message;  ///< what the transport said (connect, timeout, truncated, transport)
  std::optional<std::chrono::milliseconds> retry_after; ///< the wait the server asked for, if any
  int attempts = 1;               ///< HTTP requests sent before giving up, the first included
  bool retryable = false;         ///< whether the failure is of a kind that is retried
  std::string request_id;         ///< the server's request id (x-request-id), may be empty
  friend bool operator==(const HttpErrorInfo&, const HttpErrorInfo&) = default;
};

/// A model call that failed for good (after the retries the policy allows). Inspect it with
/// `failure()`, `status()`, `server_message()`, `code()`, `retry_after()`, `attempts()`.
class http_error : public error {
 public:
  /// An error from its description.
  explicit http_error(HttpErrorInfo info) : error(compose(info)), info_(std::move(info)) {}

  /// The whole description.
  [[nodiscard]] const HttpErrorInfo& info() const noexcept { return info_; }
  /// What kind of failure.
  [[nodiscard]] HttpFailure failure() const noexcept { return info_.failure; }
  /// The HTTP status, 0 when no answer came.
  [[nodiscard]] int status() const noexcept { return info_.status; }
  /// The endpoint called.
  [[nodiscard]] const std::string& url() const noexcept { return info_.url; }
  /// The server's message (empty for transport failures).
  [[nodiscard]] const std::string& server_message() const noexcept { return info_.server_message; }
  /// The server's error code ("insufficient_quota", "invalid_api_key", ...), may be empty.
  [[nodiscard]] const std::string& code() const noexcept { return info_.code; }
  /// The server's error type, may be empty.
  [[nodiscard]] const std::string& type() const noexcept { return info_.type; }
  /// What the transport said, for connect, timeout, truncated and transport failures.
  [[nodiscard]] const std::string& transport_message() const noexcept { return info_.transport_message; }
  /// The wait the server asked for (retry-after-ms or Retry-After), if any.
  [[nodiscard]] std::optional<std::chrono::milliseconds> retry_after() const noexcept { return info_.retry_after; }
  /// HTTP requests sent before giving up.
  [[nodiscard]] int attempts() const noexcept { return info_.attempts; }
  /// Whether the failure is of a kind that is retried (the retries ran out if it still surfaced).
  [[nodiscard]] bool retryable() const noexcept { return info_.retryable; }
  /// The server's request id, may be empty.
  [[nodiscard]] const std::string& request_id() const noexcept { return info_.request_id; }

 private:
  static std::string compose(const HttpErrorInfo& i) {
    std::string m = i.url.empty() ? std::string("model call") : i.url;
    m += ": ";
    switch (i.failure) {
      case HttpFailure::status:
        m += "HTTP " + std::to_string(i.status);
        if (!i.code.empty())
          m += " (" + i.code + ")";
        else if (!i.type.empty())
          m += " (" + i.type + ")";
        if (!i.server_message.empty()) m += ": " + i.server_message;
        break;
      case HttpFailure::invalid_response:
        m += "invalid response";
        if (i.status != 0) m += " (HTTP " + std::to_string(i.status) + ")";
        if (!i.server_message.empty()) m += ": " + i.server_message;
        break;
      default:
        m += std::string(to_string(i.failure));
        if (!i.transport_message.empty()) m += ": " + i.transport_message;
        break;
    }
    if (i.retry_after) m += "; the server asks to wait " + std::to_string(i.retry_after->count()) + " ms";
    m += " (" + std::to_string(i.attempts) + (i.attempts == 1 ? " attempt)" : " attempts)");
    if (!i.request_id.empty()) m += " [request " + i.request_id + "]";
    return m;
  }
  HttpErrorInfo info_;
};

/// A replay that found no recorded answer for a request: names the cassette and the request.
class replay_miss : public error {
 public:
  /// `cassette` is the file, `key` the request's key, `what` the explanation.
  replay_miss(std::string cassette, std::string key, const std::string& what)
      : error(cassette + ": " + what), cassette_(std::move(cassette)), key_(std::move(key)) {}
  /// The cassette file (or label).
  [[nodiscard]] const std::string& cassette() const noexcept { return cassette_; }
  /// The canonical key of the request that found no answer.
  [[nodiscard]] const std::string& key() const noexcept { return key_; }

 private:
  std::string cassette_, key_;
};

} // namespace bimanual
