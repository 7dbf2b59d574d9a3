// One JSON POST over libcurl, and the retry loop the chat client and the embedder share.

#include "http.hpp"

#include <curl/curl.h>

#include <algorithm>
#include <cstdlib>
#include <memory>
#include <new>
#include <random>
#include <thread>

namespace bimanual::openai_detail {

namespace {

struct easy_deleter {
  void operator()(CURL* c) const noexcept { curl_easy_cleanup(c); }
};
using easy_handle = std::unique_ptr<CURL, easy_deleter>;

/// Overwrites `n` bytes at `p` so a secret does not linger in freed memory.
void wipe(char* p, std::size_t n) noexcept {
  volatile char* v = p;
  for (std::size_t i = 0; i < n; ++i) v[i] = 0;
}

struct slist_deleter {
  void operator()(curl_slist* l) const noexcept {
    for (curl_slist* it = l; it; it = it->next)
      if (it->data) wipe(it->data, std::char_traits<char>::length(it->data));
    curl_slist_free_all(l);
  }
};
using header_list = std::unique_ptr<curl_slist, slist_deleter>;

void append_header(header_list& list, const std::string& line) {
  curl_slist* head = curl_slist_append(list.get(), line.c_str());
  if (!head) throw std::bad_alloc();
  (void)list.release();
  list.reset(head);
}

struct body_sink {
  std::string* body = nullptr;
  std::size_t limit = 0;
  bool overflow = false;
};

std::size_t write_body(char* ptr, std::size_t size, std::size_t n, void* user) {
  auto* sink = static_cast<body_sink*>(user);
  const std::size_t len = size * n;
  if (sink->body->size() + len > sink->limit) {
    sink->overflow = true;
    return 0;
  }
  try {
    sink->body->append(ptr, len);
  } catch (...) {
    return 0;
  }
  return len;
}

std::string_view trim(std::string_view s) noexcept {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r' || s.back() == '\n')) s.remove_suffix(1);
  return s;
}

std::size_t write_header(char* buffer, std::size_t size, std::size_t n, void* user) {
  auto* headers = static_cast<std::map<std::string, std::string>*>(user);
  const std::size_t len = size * n;
  try {
    const std::string_view line = trim(std::string_view(buffer, len));
    if (line.substr(0, 5) == "HTTP/") {
      headers->clear(); // a new response (after 100 Continue or a redirect) starts its own headers
      return len;
    }
    const auto colon = line.find(':');
    if (colon == std::string_view::npos) return len;
    std::string name(trim(line.substr(0, colon)));
    for (char& c : name)
      if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    (*headers)[name] = std::string(trim(line.substr(colon + 1)));
  } catch (...) {
    return 0;
  }
  return len;
}

bool starts_with_ci(std::string_view s, std::string_view prefix) noexcept {
  if (s.size() < prefix.size()) return false;
  for (std::size_t i = 0; i < prefix.size(); ++i) {
    char c = s[i];
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    if (c != prefix[i]) return false;
  }
  return true;
}

bool has_line_break(std::string_view s) noexcept {
  return s.find('\r') != std::string_view::npos || s.find('\n') != std::string_view::npos;
}

void notify(const ExchangeHook& hook, const HttpExchange& x) {
  if (hook) hook(x);
}

} // namespace

void ensure_curl_global_init() {
  static std::once_flag once;
  static CURLcode result = CURLE_OK;
  std::call_once(once, [] { result = curl_global_init(CURL_GLOBAL_DEFAULT); });
  if (result != CURLE_OK) throw error(std::string("libcurl could not be initialised: ") + curl_easy_strerror(result));
}

std::string redact(std::string text, std::string_view secret) {
  if (secret.empty()) return text;
  static constexpr std::string_view mark = "[redacted]";
  std::size_t pos = 0;
  while ((pos = text.find(secret, pos)) != std::string::npos) {
    text.replace(pos, secret.size(), mark);
    pos += mark.size();
  }
  return text;
}

std::string display_url(std::string_view url) {
  const auto scheme = url.find("://");
  if (scheme == std::string_view::npos) return std::string(url);
  const auto host_start = scheme + 3;
  const auto path_start = url.find_first_of("/?#", host_start);
  const auto authority = url.substr(host_start, path_start == std::string_view::npos ? url.size() - host_start
                                                                                     : path_start - host_start);
  const auto at = authority.rfind('@');
  if (at == std::string_view::npos) return std::string(url);
  std::string out(url.substr(0, host_start));
  out += url.substr(host_start + at + 1);
  return out;
}

HttpErrorInfo classify_failure(const http_result& r, const std::string& url, std::string_view secret,
                               const call_settings& s) {
  HttpErrorInfo info;
  info.url = url;
  info.status = static_cast<int>(r.status);
  if (const auto id = r.header("x-request-id")) info.request_id = std::string(*id);
  if (r.curl_code != CURLE_OK) {
    const auto code = static_cast<CURLcode>(r.curl_code);
    std::string message = r.curl_message;
    switch (code) {
      case CURLE_COULDNT_CONNECT:
      case CURLE_COULDNT_RESOLVE_HOST:
      case CURLE_COULDNT_RESOLVE_PROXY:
        info.failure = HttpFailure::connect;
        info.retryable = true;
        break;
      case CURLE_OPERATION_TIMEDOUT:
        info.failure = HttpFailure::timeout;
        info.retryable = true;
        message += " (connect timeout " + std::to_string(s.connect_timeout.count()) + " ms, total timeout " +
                   std::to_string(s.total_timeout.count()) + " ms)";
        break;
      case CURLE_PARTIAL_FILE:
        info.failure = HttpFailure::truncated;
        info.retryable = true;
        message = "the answer ended before its announced length (" + message + ")";
        break;
      case CURLE_GOT_NOTHING:
      case CURLE_SEND_ERROR:
      case CURLE_RECV_ERROR:
      case CURLE_HTTP2:
      case CURLE_HTTP2_STREAM:
      case CURLE_SSL_CONNECT_ERROR:
        info.failure = HttpFailure::transport;
        info.retryable = true;
        break;
      default:
        info.failure = HttpFailure::transport;
        info.retryable = false;
        break;
    }
    info.transport_message = redact(std::move(message), secret);
    return info;
  }
  const ServerError e = parse_server_error(r.body);
  info.failure = HttpFailure::status;
  info.server_message = redact(e.message, secret);
  info.code = redact(e.code, secret);
  info.type = redact(e.type, secret);
  info.retry_after = server_retry_hint(r.header("retry-after-ms"), r.header("retry-after"), std::chrono::system_clock::now());
  info.retryable = is_retryable_http_failure(info.status, info.code, info.type);
  return info;
}

http_endpoint::http_endpoint(const ConnectionOptions& options, std::string_view who)
    : options_(options), rng_(0) {
  const std::string name(who);
  if (!starts_with_ci(options_.base_url, "http://") && !starts_with_ci(options_.base_url, "https://"))
    throw error(name + ": base_url must start with http:// or https://, got \"" + display_url(options_.base_url) + "\"");
  if (has_line_break(options_.base_url)) throw error(name + ": base_url must not contain a line break");
  if (options_.retry.max_attempts < 1)
    throw error(name + ": retry.max_attempts must be at least 1, got " + std::to_string(options_.retry.max_attempts));
  if (options_.retry.base.count() < 0 || options_.retry.cap.count() < 0 || options_.retry.max_server_wait.count() < 0)
    throw error(name + ": retry waits must not be negative");
  if (options_.connect_timeout.count() <= 0 || options_.total_timeout.count() <= 0)
    throw error(name + ": connect_timeout and total_timeout must be greater than 0 ms");
  if (options_.max_response_bytes == 0) throw error(name + ": max_response_bytes must be greater than 0");
  for (const auto& [key, value] : options_.headers)
    if (key.empty() || has_line_break(key) || has_line_break(value) || key.find(':') != std::string::npos)
      throw error(name + ": header \"" + (has_line_break(key) ? std::string("(with a line break)") : key) +
                  "\" is not a valid header name and value");
  base_ = options_.base_url;
  while (!base_.empty() && base_.back() == '/') base_.pop_back();
  if (!options_.api_key_env.empty()) {
    if (const char* v = std::getenv(options_.api_key_env.c_str()); v && *v) key_ = v;
    if (has_line_break(key_)) {
      wipe(key_.data(), key_.size());
      key_.clear();
      throw error(name + ": the API key in the environment variable " + options_.api_key_env + " contains a line break");
    }
  }
  if (options_.require_api_key && key_.empty())
    throw error(name + ": the environment variable " +
                (options_.api_key_env.empty() ? std::string("(none configured)") : options_.api_key_env) +
                " holds no API key");
  std::uint64_t seed = 0;
  if (options_.jitter_seed) {
    seed = *options_.jitter_seed;
  } else {
    std::random_device rd;
    seed = (static_cast<std::uint64_t>(rd()) << 32) ^ static_cast<std::uint64_t>(rd());
  }
  rng_ = JitterSource(seed);
  ensure_curl_global_init();
}

http_endpoint::~http_endpoint() { wipe(key_.data(), key_.size()); }

std::string http_endpoint::url(std::string_view path) const { return base_ + std::string(path); }

call_settings http_endpoint::settings(const CallOptions* call) const {
  call_settings s;
  s.retry = options_.retry;
  s.connect_timeout = options_.connect_timeout;
  s.total_timeout = options_.total_timeout;
  if (call) {
    if (call->retry) s.retry = *call->retry;
    if (call->connect_timeout) s.connect_timeout = *call->connect_timeout;
    if (call->total_timeout) s.total_timeout = *call->total_timeout;
    if (call->on_exchange) s.call_hook = &call->on_exchange;
  }
  if (s.retry.max_attempts < 1) throw error("model call: retry.max_attempts must be at least 1");
  if (s.connect_timeout.count() <= 0 || s.total_timeout.count() <= 0)
    throw error("model call: connect_timeout and total_timeout must be greater than 0 ms");
  return s;
}

http_result http_endpoint::perform(const std::string& url, const std::string& body, const call_settings& s) const {
  ensure_curl_global_init();
  easy_handle h(curl_easy_init());
  if (!h) throw error("libcurl could not create an easy handle");
  header_list headers;
  append_header(headers, "Content-Type: application/json");
  append_header(headers, "Accept: application/json");
  append_header(headers, "Expect:"); // no 100-continue round trip for large bodies
  if (!key_.empty()) {
    std::string auth = "Authorization: Bearer " + key_;
    append_header(headers, auth);
    wipe(auth.data(), auth.size());
  }
  for (const auto& [key, value] : options_.headers) append_header(headers, key + ": " + value);

  http_result r;
  body_sink sink{&r.body, options_.max_response_bytes, false};
  char errbuf[CURL_ERROR_SIZE];
  errbuf[0] = '\0';
  CURL* c = h.get();
  curl_easy_setopt(c, CURLOPT_URL, url.c_str());
  curl_easy_setopt(c, CURLOPT_POST, 1L);
  curl_easy_setopt(c, CURLOPT_POSTFIELDS, body.data());
  curl_easy_setopt(c, CURLOPT_POSTFIELDSIZE_LARGE, static_cast<curl_off_t>(body.size()));
  curl_easy_setopt(c, CURLOPT_HTTPHEADER, headers.get());
  curl_easy_setopt(c, CURLOPT_WRITEFUNCTION, &write_body);
  curl_easy_setopt(c, CURLOPT_WRITEDATA, &sink);
  curl_easy_setopt(c, CURLOPT_HEADERFUNCTION, &write_header);
  curl_easy_setopt(c, CURLOPT_HEADERDATA, &r.headers);
  curl_easy_setopt(c, CURLOPT_ERRORBUFFER, errbuf);
  curl_easy_setopt(c, CURLOPT_NOSIGNAL, 1L);
  curl_easy_setopt(c, CURLOPT_CONNECTTIMEOUT_MS, static_cast<long>(s.connect_timeout.count()));
  curl_easy_setopt(c, CURLOPT_TIMEOUT_MS, static_cast<long>(s.total_timeout.count()));
  curl_easy_setopt(c, CURLOPT_USERAGENT, options_.user_agent.c_str());
  curl_easy_setopt(c, CURLOPT_ACCEPT_ENCODING, "");
  curl_easy_setopt(c, CURLOPT_TCP_KEEPALIVE, 1L);
#if LIBCURL_VERSION_NUM >= 0x075500
  curl_easy_setopt(c, CURLOPT_PROTOCOLS_STR, "http,https");
#else
  curl_easy_setopt(c, CURLOPT_PROTOCOLS, static_cast<long>(CURLPROTO_HTTP | CURLPROTO_HTTPS));
#endif
  if (!options_.ca_file.empty()) curl_easy_setopt(c, CURLOPT_CAINFO, options_.ca_file.c_str());
  // TLS peer and host verification stay at libcurl's defaults: on.

  const auto start = std::chrono::steady_clock::now();
  const CURLcode rc = curl_easy_perform(c);
  r.latency = std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - start);
  r.curl_code = static_cast<int>(rc);
  long status = 0;
  curl_easy_getinfo(c, CURLINFO_RESPONSE_CODE, &status);
  r.status = status;
  if (rc != CURLE_OK) {
    if (sink.overflow)
      r.curl_message = "the answer is longer than " + std::to_string(options_.max_response_bytes) + " bytes";
    else
      r.curl_message = errbuf[0] ? std::string(errbuf) : std::string(curl_easy_strerror(rc));
    while (!r.curl_message.empty() && (r.curl_message.back() == '\n' || r.curl_message.back() == '\r'))
      r.curl_message.pop_back();
  }
  return r;
}

http_result http_endpoint::post(const std::string& url, const std::function<std::string()>& make_body,
                                const call_settings& s, call_stats& stats, const resend_rule& resend) const {
  const std::string shown_url = display_url(url);
  bool resent = false;
  int retries = 0;
  for (;;) {
    const std::string body = make_body();
    http_result r = perform(url, body, s);
    ++stats.attempts;
    if (options_.on_exchange || (s.call_hook && *s.call_hook)) {
      const std::string response = redact(r.body, key_);
      const std::string transport = r.curl_code != CURLE_OK ? redact(r.curl_message, key_) : std::string();
      HttpExchange x{shown_url, body, response, static_cast<int>(r.status), stats.attempts, r.latency, transport};
      notify(options_.on_exchange, x);
      if (s.call_hook) notify(*s.call_hook, x);
    }
    if (r.curl_code == CURLE_OK && r.status >= 200 && r.status < 300) return r;

    HttpErrorInfo info = classify_failure(r, shown_url, key_, s);
    info.attempts = stats.attempts;
    if (info.failure == HttpFailure::status && resend && !resent) {
      const ServerError e{info.server_message, info.type, info.code, {}};
      if (resend(r, e)) {
        resent = true;
        continue;
      }
    }
    const int budget_used = stats.attempts - (resent ? 1 : 0);
    if (!info.retryable || budget_used >= s.retry.max_attempts) throw http_error(std::move(info));
    ++retries;
    std::chrono::milliseconds wait{0};
    {
      std::lock_guard<std::mutex> lock(rng_mutex_);
      wait = retry_delay(s.retry, retries, info.retry_after, rng_);
    }
    stats.waits.push_back(wait);
    if (wait.count() > 0) std::this_thread::sleep_for(wait);
  }
}

http_error http_endpoint::invalid_response(const http_result& r, const std::string& url, const std::string& what,
                                           const call_stats& stats) const {
  HttpErrorInfo info;
  info.failure = HttpFailure::invalid_response;
  info.status = static_cast<int>(r.status);
  info.url = display_url(url);
  info.server_message = redact(what, key_);
  info.attempts = stats.attempts;
  info.retryable = false;
  if (const auto id = r.header("x-request-id")) info.request_id = std::string(*id);
  return http_error(std::move(info));
}

} // namespace bimanual::openai_detail
