// The HTTP detector adapter over libcurl (include/bimanual/grounding/http_detector.hpp).

#include <bimanual/grounding/http_detector.hpp>
#include <bimanual/model/error.hpp>

#include <curl/curl.h>

#include <cctype>
#include <chrono>
#include <cstdlib>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <thread>

namespace bimanual {

namespace {

void ensure_curl_global_init() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (curl_global_init(CURL_GLOBAL_DEFAULT) != CURLE_OK) throw error("detector: curl_global_init failed");
  });
}

struct response {
  long status = 0;
  std::string body;
  std::map<std::string, std::string> headers; // lower-case names
  CURLcode code = CURLE_OK;
  std::string curl_message;
  bool too_large = false;
};

struct sink {
  response* r;
  std::size_t limit;
};

std::size_t on_body(char* data, std::size_t size, std::size_t n, void* user) {
  auto* s = static_cast<sink*>(user);
  const std::size_t bytes = size * n;
  if (s->r->body.size() + bytes > s->limit) {
    s->r->too_large = true;
    return 0; // aborts the transfer
  }
  s->r->body.append(data, bytes);
  return bytes;
}

std::size_t on_header(char* data, std::size_t size, std::size_t n, void* user) {
  auto* r = static_cast<response*>(user);
  const std::string line(data, size * n);
  const auto colon = line.find(':');
  if (colon != std::string::npos) {
    std::string name = line.substr(0, colon);
    for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    std::string value = line.substr(colon + 1);
    const auto first = value.find_first_not_of(" \t");
    const auto last = value.find_last_not_of(" \t\r\n");
    r->headers[name] = first == std::string::npos ? "" : value.substr(first, last - first + 1);
  } else if (line.rfind("HTTP/", 0) == 0) {
    r->headers.clear(); // a new response (after a 100 Continue or a redirect)
  }
  return size * n;
}

/// `url` without user information, for messages.
std::string display_url(const std::string& url) {
  const auto scheme = url.find("://");
  if (scheme == std::string::npos) return url;
  const auto at = url.find('@', scheme + 3);
  const auto slash = url.find('/', scheme + 3);
  if (at == std::string::npos || (slash != std::string::npos && at > slash)) return url;
  return url.substr(0, scheme + 3) + url.substr(at + 1);
}

std::string redact(std::string text, const std::string& secret) {
  if (secret.empty()) return text;
  for (auto p = text.find(secret); p != std::string::npos; p = text.find(secret, p)) text.replace(p, secret.size(), "[redacted]");
  return text;
}

class easy_handle {
 public:
  easy_handle() : h_(curl_easy_init()) {
    if (!h_) throw error("detector: curl_easy_init failed");
  }
  ~easy_handle() { curl_easy_cleanup(h_); }
  easy_handle(const easy_handle&) = delete;
  easy_handle& operator=(const easy_handle&) = delete;
  CURL* get() const noexcept { return h_; }

 private:
  CURL* h_;
};

class header_list {
 public:
  ~header_list() { curl_slist_free_all(list_); }
  void add(const std::string& h) {
    curl_slist* n = curl_slist_append(list_, h.c_str());
    if (!n) throw error("detector: out of memory for headers");
    list_ = n;
  }
  curl_slist* get() const noexcept { return list_; }

 private:
  curl_slist* list_ = nullptr;
};

response post(const HttpDetectorOptions& o, const std::string& token, const std::string& body) {
  easy_handle h;
  header_list headers;
  headers.add("Content-Type: application/json");
  headers.add("Accept: application/json");
  headers.add("Expect:");
  if (!token.empty()) headers.add("Authorization: Bearer " + token);
  for (const auto& [k, v] : o.headers) headers.add(k + ": " + v);
  response r;
  sink s{&r, o.max_response_bytes};
  char errbuf[CURL_ERROR_SIZE] = {0};
  CURL* c = h.get();
  curl_easy_setopt(c, CURLOPT_URL, o.url.c_str());
  curl_easy_setopt(c, CURLOPT_POST, 1L);
  curl_easy_setopt(c, CURLOPT_POSTFIELDS, body.data());
  curl_easy_setopt(c, CURLOPT_POSTFIELDSIZE_LARGE, static_cast<curl_off_t>(body.size()));
  curl_easy_setopt(c, CURLOPT_HTTPHEADER, headers.get());
  curl_easy_setopt(c, CURLOPT_WRITEFUNCTION, on_body);
  curl_easy_setopt(c, CURLOPT_WRITEDATA, &s);
  curl_easy_setopt(c, CURLOPT_HEADERFUNCTION, on_header);
  curl_easy_setopt(c, CURLOPT_HEADERDATA, &r);
  curl_easy_setopt(c, CURLOPT_ERRORBUFFER, errbuf);
  curl_easy_setopt(c, CURLOPT_CONNECTTIMEOUT_MS, static_cast<long>(o.connect_timeout.count()));
  curl_easy_setopt(c, CURLOPT_TIMEOUT_MS, static_cast<long>(o.total_timeout.count()));
  curl_easy_setopt(c, CURLOPT_NOSIGNAL, 1L);
  curl_easy_setopt(c, CURLOPT_SSL_VERIFYPEER, 1L);
  curl_easy_setopt(c, CURLOPT_SSL_VERIFYHOST, 2L);
  curl_easy_setopt(c, CURLOPT_USERAGENT, "bimanual-grounding");
  if (!o.ca_file.empty()) curl_easy_setopt(c, CURLOPT_CAINFO, o.ca_file.c_str());
  r.code = curl_easy_perform(c);
  if (r.code != CURLE_OK) r.curl_message = errbuf[0] ? errbuf : curl_easy_strerror(r.code);
  curl_easy_getinfo(c, CURLINFO_RESPONSE_CODE, &r.status);
  return r;
}

} // namespace

http_detector::http_detector(HttpDetectorOptions options) : options_(std::move(options)), jitter_(0) {
  const std::string& u = options_.url;
  if (u.rfind("http://", 0) != 0 && u.rfind("https://", 0) != 0)
    throw error("detector: expected an http:// or https:// URL, got \"" + display_url(u) + "\"");
  if (options_.connect_timeout.count() <= 0 || options_.total_timeout.count() <= 0)
    throw error("detector: the connect and total timeouts must be above zero");
  if (options_.retry.max_attempts < 1) throw error("detector: at least one attempt is needed");
  if (!options_.api_key_env.empty())
    if (const char* v = std::getenv(options_.api_key_env.c_str())) token_ = v;
  jitter_ = JitterSource(options_.jitter_seed ? *options_.jitter_seed : std::random_device{}());
  ensure_curl_global_init();
}

std::vector<Detection> http_detector::detect(const RgbImage& image, const std::vector<std::string>& prompts) {
  const std::string body = detect_request_to_json(image, prompts, options_.thresholds).dump();
  const std::string where = "detector " + display_url(options_.url);
  last_attempts_ = 0;
  for (int attempt = 1;; ++attempt) {
    last_attempts_ = attempt;
    const response r = post(options_, token_, body);
    std::string failure;
    int status = 0;
    std::string server;
    bool retryable = false;
    std::optional<std::chrono::milliseconds> hint;
    if (r.too_large) {
      failure = where + ": the answer is larger than " + std::to_string(options_.max_response_bytes) + " bytes";
    } else if (r.code != CURLE_OK) {
      failure = where + ": " + redact(r.curl_message, token_);
      retryable = r.code == CURLE_COULDNT_CONNECT || r.code == CURLE_OPERATION_TIMEDOUT || r.code == CURLE_GOT_NOTHING ||
                  r.code == CURLE_RECV_ERROR || r.code == CURLE_SEND_ERROR || r.code == CURLE_PARTIAL_FILE;
    } else if (r.status < 200 || r.status >= 300) {
      status = static_cast<int>(r.status);
      server = redact(parse_server_error(r.body).message, token_);
      failure = where + ": HTTP " + std::to_string(status) + (server.empty() ? "" : " (" + server + ")");
      retryable = is_retryable_status(status);
      const auto header = [&](const char* name) -> std::optional<std::string_view> {
        const auto it = r.headers.find(name);
        if (it == r.headers.end()) return std::nullopt;
        return std::string_view(it->second);
      };
      hint = server_retry_hint(header("retry-after-ms"), header("retry-after"), std::chrono::system_clock::now());
    } else {
      return parse_detections(r.body, image.size(), where);
    }
    if (!retryable || attempt >= options_.retry.max_attempts)
      throw detector_error(failure + (attempt > 1 ? " after " + std::to_string(attempt) + " attempts" : ""), status, server);
    std::this_thread::sleep_for(retry_delay(options_.retry, attempt, hint, jitter_));
  }
}

} // namespace bimanual
