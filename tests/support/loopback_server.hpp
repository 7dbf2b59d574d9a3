#pragma once
/// @file
/// A real HTTP/1.1 server on 127.0.0.1 for tests: an ephemeral port, its own threads, POSIX
/// sockets. It speaks the OpenAI wire format by answering each path (`/v1/chat/completions`,
/// `/v1/embeddings`, ...) from a queue of scripted responses (status, headers, body, an optional
/// delay, an optional truncated body or an early close), then from an optional handler. It
/// records every request (method, path, headers, body). Every wait is bounded, and stopping
/// interrupts delays at once, so nothing hangs.

#include <nlohmann/json.hpp>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>
#include <utility>
#include <vector>

namespace bimanual::test {

/// One scripted answer.
struct ScriptedResponse {
  int status = 200;                                          ///< the HTTP status
  std::vector<std::pair<std::string, std::string>> headers;  ///< extra headers (Retry-After, ...)
  std::string body;                                          ///< the body
  std::string content_type = "application/json";            ///< the Content-Type header
  std::chrono::milliseconds delay{0};                        ///< wait this long before answering
  std::optional<std::size_t> truncate_after; ///< announce the whole body, send only this many bytes, close
  bool close_without_answer = false;         ///< read the request, then close without a word
};

/// One request as the server received it.
struct RecordedRequest {
  std::string method;                                       ///< "POST", ...
  std::string path;                                         ///< "/v1/chat/completions" (query stripped)
  std::vector<std::pair<std::string, std::string>> headers; ///< in arrival order, names as sent
  std::string body;                                         ///< the body
  std::chrono::steady_clock::time_point received;           ///< when the request was complete

  /// The value of header `name` (case-insensitive), if present.
  [[nodiscard]] std::optional<std::string> header(std::string_view name) const {
    for (const auto& [k, v] : headers) {
      if (k.size() != name.size()) continue;
      bool same = true;
      for (std::size_t i = 0; i < k.size() && same; ++i) {
        auto lower = [](char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; };
        same = lower(k[i]) == lower(name[i]);
      }
      if (same) return v;
    }
    return std::nullopt;
  }
  /// The body parsed as JSON (throws when it is not JSON).
  [[nodiscard]] nlohmann::json json() const { return nlohmann::json::parse(body); }
};

/// The server. Construct it, script answers, point a client at `base_url()`.
class loopback_server {
 public:
  /// Computes the answer to a request when the path's queue is empty.
  using handler = std::function<ScriptedResponse(const RecordedRequest&)>;

  /// Binds 127.0.0.1 on an ephemeral port and starts serving.
  loopback_server() {
    listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (listen_fd_ < 0) throw std::runtime_error("loopback_server: socket failed");
    const int one = 1;
    ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = 0;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(listen_fd_, 64) != 0) {
      ::close(listen_fd_);
      throw std::runtime_error("loopback_server: cannot listen on 127.0.0.1");
    }
    socklen_t len = sizeof addr;
    ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&addr), &len);
    port_ = ntohs(addr.sin_port);
    if (::pipe2(wake_, O_CLOEXEC | O_NONBLOCK) != 0) {
      ::close(listen_fd_);
      throw std::runtime_error("loopback_server: pipe failed");
    }
    acceptor_ = std::thread([this] { accept_loop(); });
  }

  /// Stops serving (interrupting any delayed answer) and joins every thread.
  ~loopback_server() { stop(); }

  loopback_server(const loopback_server&) = delete;
  loopback_server& operator=(const loopback_server&) = delete;

  /// The port listened on.
  [[nodiscard]] std::uint16_t port() const noexcept { return port_; }
  /// "http://127.0.0.1:<port>/v1", the base URL of an OpenAI-compatible server.
  [[nodiscard]] std::string base_url() const { return "http://127.0.0.1:" + std::to_string(port_) + "/v1"; }

  /// Queues `r` as the next answer on `path` ("/v1/chat/completions").
  void script(const std::string& path, ScriptedResponse r) {
    std::lock_guard<std::mutex> lock(mutex_);
    scripts_[path].push_back(std::move(r));
  }
  /// Answers `path` with `h` whenever its queue is empty.
  void respond_with(const std::string& path, handler h) {
    std::lock_guard<std::mutex> lock(mutex_);
    handlers_[path] = std::move(h);
  }
  /// Every request received so far, in arrival order.
  [[nodiscard]] std::vector<RecordedRequest> requests() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return log_;
  }
  /// The number of requests received so far.
  [[nodiscard]] std::size_t request_count() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return log_.size();
  }
  /// Scripted answers on `path` not given yet.
  [[nodiscard]] std::size_t pending(const std::string& path) const {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = scripts_.find(path);
    return it == scripts_.end() ? 0 : it->second.size();
  }

  /// Stops serving; idempotent.
  void stop() {
    if (stopped_.exchange(true)) return;
    const char c = 'x';
    [[maybe_unused]] const auto n = ::write(wake_[1], &c, 1);
    if (acceptor_.joinable()) acceptor_.join();
    std::vector<std::thread> workers;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      workers.swap(workers_);
    }
    for (std::thread& t : workers)
      if (t.joinable()) t.join();
    ::close(listen_fd_);
    ::close(wake_[0]);
    ::close(wake_[1]);
  }

 private:
  static constexpr int io_timeout_ms = 5000; ///< the longest wait for a client's next bytes

  [[nodiscard]] bool stopping() const noexcept { return stopped_.load(); }

  /// Waits until `fd` is ready for `events` or the server stops; false on stop or timeout.
  [[nodiscard]] bool wait_for(int fd, short events, int timeout_ms) const {
    pollfd fds[2] = {{fd, events, 0}, {wake_[0], POLLIN, 0}};
    for (;;) {
      const int r = ::poll(fds, 2, timeout_ms);
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) return false;
      if (fds[1].revents != 0) return false;
      return fds[0].revents != 0;
    }
  }

  /// Sleeps `ms` unless the server stops first; false when stopped.
  [[nodiscard]] bool pause(std::chrono::milliseconds ms) const {
    if (ms.count() <= 0) return !stopping();
    pollfd fds[1] = {{wake_[0], POLLIN, 0}};
    const auto until = std::chrono::steady_clock::now() + ms;
    for (;;) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - std::chrono::steady_clock::now());
      if (left.count() <= 0) return !stopping();
      const int r = ::poll(fds, 1, static_cast<int>(left.count()));
      if (r > 0) return false;
      if (r < 0 && errno != EINTR) return false;
    }
  }

  void accept_loop() {
    while (!stopping()) {
      if (!wait_for(listen_fd_, POLLIN, 200)) continue;
      const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
      if (fd < 0) continue;
      std::lock_guard<std::mutex> lock(mutex_);
      workers_.emplace_back([this, fd] {
        try {
          serve(fd);
        } catch (...) {
          // A malformed request ends its connection only.
        }
        ::close(fd);
      });
    }
  }

  /// Reads more bytes into `buf`; false on close, error, timeout or stop.
  [[nodiscard]] bool read_more(int fd, std::string& buf) const {
    if (!wait_for(fd, POLLIN, io_timeout_ms)) return false;
    char chunk[16384];
    const ssize_t n = ::recv(fd, chunk, sizeof chunk, 0);
    if (n <= 0) return false;
    buf.append(chunk, static_cast<std::size_t>(n));
    return true;
  }

  /// Sends all of `data`; false when the peer is gone or the server stops.
  [[nodiscard]] bool send_all(int fd, std::string_view data) const {
    while (!data.empty()) {
      if (!wait_for(fd, POLLOUT, io_timeout_ms)) return false;
      const ssize_t n = ::send(fd, data.data(), data.size(), MSG_NOSIGNAL);
      if (n <= 0) return false;
      data.remove_prefix(static_cast<std::size_t>(n));
    }
    return true;
  }

  static std::string reason(int status) {
    switch (status) {
      case 200: return "OK";
      case 400: return "Bad Request";
      case 401: return "Unauthorized";
      case 403: return "Forbidden";
      case 404: return "Not Found";
      case 408: return "Request Timeout";
      case 409: return "Conflict";
      case 422: return "Unprocessable Entity";
      case 429: return "Too Many Requests";
      case 500: return "Internal Server Error";
      case 502: return "Bad Gateway";
      case 503: return "Service Unavailable";
      default: return "Status";
    }
  }

  void serve(int fd) {
    std::string buf;
    std::size_t header_end = std::string::npos;
    while ((header_end = buf.find("\r\n\r\n")) == std::string::npos) {
      if (buf.size() > (1u << 20) || !read_more(fd, buf)) return;
    }
    RecordedRequest req;
    std::string_view head(buf.data(), header_end);
    const auto line_end = head.find("\r\n");
    const std::string_view request_line = head.substr(0, line_end);
    const auto sp1 = request_line.find(' ');
    const auto sp2 = request_line.find(' ', sp1 == std::string_view::npos ? 0 : sp1 + 1);
    if (sp1 == std::string_view::npos || sp2 == std::string_view::npos) return;
    req.method = std::string(request_line.substr(0, sp1));
    req.path = std::string(request_line.substr(sp1 + 1, sp2 - sp1 - 1));
    if (const auto q = req.path.find('?'); q != std::string::npos) req.path.resize(q);
    std::size_t content_length = 0;
    bool expect_continue = false;
    std::string_view rest = line_end == std::string_view::npos ? std::string_view{} : head.substr(line_end + 2);
    while (!rest.empty()) {
      const auto e = rest.find("\r\n");
      const std::string_view line = rest.substr(0, e);
      rest = e == std::string_view::npos ? std::string_view{} : rest.substr(e + 2);
      const auto colon = line.find(':');
      if (colon == std::string_view::npos) continue;
      std::string name(line.substr(0, colon));
      std::string_view value = line.substr(colon + 1);
      while (!value.empty() && value.front() == ' ') value.remove_prefix(1);
      req.headers.emplace_back(name, std::string(value));
    }
    if (auto cl = req.header("content-length")) content_length = std::stoul(*cl);
    if (auto ex = req.header("expect")) expect_continue = *ex == "100-continue";
    if (req.header("transfer-encoding")) {
      (void)send_all(fd, "HTTP/1.1 501 Not Implemented\r\nContent-Length: 0\r\nConnection: close\r\n\r\n");
      return;
    }
    if (expect_continue && !send_all(fd, "HTTP/1.1 100 Continue\r\n\r\n")) return;
    const std::size_t body_start = header_end + 4;
    while (buf.size() < body_start + content_length)
      if (!read_more(fd, buf)) return;
    req.body = buf.substr(body_start, content_length);
    req.received = std::chrono::steady_clock::now();

    std::optional<ScriptedResponse> answer;
    handler h;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      log_.push_back(req);
      if (auto it = scripts_.find(req.path); it != scripts_.end() && !it->second.empty()) {
        answer = std::move(it->second.front());
        it->second.pop_front();
      } else if (auto hit = handlers_.find(req.path); hit != handlers_.end()) {
        h = hit->second;
      }
    }
    if (!answer && h) answer = h(req);
    if (!answer) {
      ScriptedResponse none;
      none.status = 404;
      none.body = nlohmann::json{{"error",
                                  {{"message", "no scripted response for " + req.method + " " + req.path},
                                   {"type", "not_found"},
                                   {"code", nullptr}}}}
                      .dump();
      answer = std::move(none);
    }
    if (!pause(answer->delay)) return;
    if (answer->close_without_answer) return;
    std::string out = "HTTP/1.1 " + std::to_string(answer->status) + " " + reason(answer->status) + "\r\n";
    out += "Content-Type: " + answer->content_type + "\r\n";
    out += "Content-Length: " + std::to_string(answer->body.size()) + "\r\n";
    out += "Connection: close\r\n";
    for (const auto& [k, v] : answer->headers) out += k + ": " + v + "\r\n";
    out += "\r\n";
    if (answer->truncate_after)
      out += answer->body.substr(0, std::min(*answer->truncate_after, answer->body.size()));
    else
      out += answer->body;
    if (!send_all(fd, out)) return;
    ::shutdown(fd, SHUT_WR);
    // Let the client read everything and close first; bounded.
    std::string drain;
    while (read_more(fd, drain) && drain.size() < (1u << 20)) {
    }
  }

  int listen_fd_ = -1;
  int wake_[2] = {-1, -1};
  std::uint16_t port_ = 0;
  std::atomic<bool> stopped_{false};
  std::thread acceptor_;
  mutable std::mutex mutex_;
  std::vector<std::thread> workers_;
  std::map<std::string, std::deque<ScriptedResponse>> scripts_;
  std::map<std::string, handler> handlers_;
  std::vector<RecordedRequest> log_;
};

/// A chat-completion body in the OpenAI wire format.
struct ChatBody {
  std::string content = "ok";             ///< the answer's text
  std::string finish_reason = "stop";     ///< why it stopped
  std::string model = "loopback-model";   ///< the model named
  std::int64_t prompt_tokens = 10;        ///< usage.prompt_tokens
  std::int64_t completion_tokens = 5;     ///< usage.completion_tokens
  std::optional<std::int64_t> cached_tokens; ///< usage.prompt_tokens_details.cached_tokens, if sent

  /// The JSON text.
  [[nodiscard]] std::string dump() const {
    nlohmann::json usage = {{"prompt_tokens", prompt_tokens},
                            {"completion_tokens", completion_tokens},
                            {"total_tokens", prompt_tokens + completion_tokens}};
    if (cached_tokens) usage["prompt_tokens_details"] = {{"cached_tokens", *cached_tokens}};
    return nlohmann::json{{"id", "chatcmpl-loopback"},
                          {"object", "chat.completion"},
                          {"created", 1700000000},
                          {"model", model},
                          {"choices",
                           {{{"index", 0},
                             {"message", {{"role", "assistant"}, {"content", content}, {"refusal", nullptr}}},
                             {"finish_reason", finish_reason}}}},
                          {"usage", std::move(usage)}}
        .dump();
  }
};

/// A 200 answer carrying `body`.
[[nodiscard]] inline ScriptedResponse ok(const ChatBody& body) {
  ScriptedResponse r;
  r.body = body.dump();
  return r;
}

/// A 200 chat answer with text `content`.
[[nodiscard]] inline ScriptedResponse ok_text(std::string content) {
  ChatBody b;
  b.content = std::move(content);
  return ok(b);
}

/// An answer with `status` and the OpenAI error envelope.
[[nodiscard]] inline ScriptedResponse failure(int status, const std::string& message, const std::string& type = "",
                                              const std::string& code = "") {
  ScriptedResponse r;
  r.status = status;
  r.body = nlohmann::json{{"error",
                           {{"message", message},
                            {"type", type.empty() ? nlohmann::json(nullptr) : nlohmann::json(type)},
                            {"param", nullptr},
                            {"code", code.empty() ? nlohmann::json(nullptr) : nlohmann::json(code)}}}}
               .dump();
  return r;
}

/// An embeddings body: `vectors[k]` is reported with index `indices[k]`, in the order given.
[[nodiscard]] inline std::string embeddings_body(const std::vector<std::vector<float>>& vectors,
                                                 const std::vector<int>& indices, std::int64_t prompt_tokens = 8) {
  nlohmann::json data = nlohmann::json::array();
  for (std::size_t k = 0; k < vectors.size(); ++k)
    data.push_back({{"object", "embedding"}, {"index", indices[k]}, {"embedding", vectors[k]}});
  return nlohmann::json{{"object", "list"},
                        {"data", std::move(data)},
                        {"model", "loopback-embedder"},
                        {"usage", {{"prompt_tokens", prompt_tokens}, {"total_tokens", prompt_tokens}}}}
      .dump();
}

} // namespace bimanual::test
