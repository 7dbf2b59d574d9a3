#pragma once
/// @file
/// Record and replay of model calls. `recording_client<Inner>` wraps any `ModelClient` and writes
/// every request with its answer (or its `http_error`) to a `"bimanual-cassette/1"` file;
/// `replay_client` answers from such a file with no network, matching requests by their
/// canonical form, bit for bit. The format is described in docs/model_client.md.

#include <bimanual/io/detail/reader.hpp>
#include <bimanual/model/concepts.hpp>
#include <bimanual/model/error.hpp>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace bimanual {

/// The cassette format tag.
inline constexpr std::string_view cassette_format = "bimanual-cassette/1";

namespace model_detail {

/// JSON text of `j`, invalid UTF-8 replaced, as every cassette writes it.
[[nodiscard]] inline std::string dump(const nlohmann::json& j, int indent = -1) {
  return j.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

/// 64-bit FNV-1a of `s`.
[[nodiscard]] constexpr std::uint64_t fnv1a64(std::string_view s) noexcept {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (char c : s) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ull;
  }
  return h;
}

} // namespace model_detail

/// The canonical JSON of a request: its messages (every part spelled out), schema and sampling
/// parameters; absent parameters are left out. Object keys are sorted, so its text is canonical.
[[nodiscard]] inline nlohmann::json canonical_request(const ChatRequest& r) {
  nlohmann::json messages = nlohmann::json::array();
  for (const Message& m : r.messages) {
    nlohmann::json parts = nlohmann::json::array();
    for (const ContentPart& p : m.content) {
      if (p.kind == ContentPart::Kind::text)
        parts.push_back({{"type", "text"}, {"text", p.text}});
      else
        parts.push_back({{"type", "image"}, {"url", p.image_url}, {"detail", std::string(to_string(p.detail))}});
    }
    messages.push_back({{"role", std::string(to_string(m.role))}, {"content", std::move(parts)}});
  }
  nlohmann::json j = {{"messages", std::move(messages)}};
  if (r.schema) j["schema"] = {{"name", r.schema->name}, {"schema", r.schema->schema}, {"strict", r.schema->strict}};
  if (r.temperature) j["temperature"] = *r.temperature;
  if (r.seed) j["seed"] = *r.seed;
  if (r.max_tokens) j["max_tokens"] = *r.max_tokens;
  return j;
}

/// The request's key: "fnv1a64:" and 16 hex digits of the canonical JSON's text.
[[nodiscard]] inline std::string request_key(const ChatRequest& r) {
  const std::uint64_t h = model_detail::fnv1a64(model_detail::dump(canonical_request(r)));
  static constexpr char hex[] = "0123456789abcdef";
  std::string out = "fnv1a64:";
  for (int shift = 60; shift >= 0; shift -= 4) out += hex[(h >> shift) & 0xF];
  return out;
}

/// The JSON of an answer as a cassette stores it (every field, so a replay is bit for bit).
[[nodiscard]] inline nlohmann::json response_json(const ChatResponse& r) {
  nlohmann::json waits = nlohmann::json::array();
  for (auto w : r.retry_waits) waits.push_back(w.count());
  return {{"text", r.text},
          {"finish_reason", r.finish_reason},
          {"refusal", r.refusal},
          {"usage",
           {{"prompt_tokens", r.usage.prompt_tokens},
            {"completion_tokens", r.usage.completion_tokens},
            {"total_tokens", r.usage.total_tokens},
            {"cached_tokens", r.usage.cached_tokens}}},
          {"model", r.model},
          {"id", r.id},
          {"attempts", r.attempts},
          {"latency_us", r.latency.count()},
          {"retry_waits_ms", std::move(waits)},
          {"structured", std::string(to_string(r.structured))}};
}

/// The JSON of a failed call as a cassette stores it.
[[nodiscard]] inline nlohmann::json error_json(const HttpErrorInfo& e) {
  nlohmann::json j = {{"failure", std::string(to_string(e.failure))},
                      {"status", e.status},
                      {"url", e.url},
                      {"server_message", e.server_message},
                      {"code", e.code},
                      {"type", e.type},
                      {"transport_message", e.transport_message},
                      {"attempts", e.attempts},
                      {"retryable", e.retryable},
                      {"request_id", e.request_id}};
  if (e.retry_after) j["retry_after_ms"] = e.retry_after->count();
  return j;
}

namespace model_detail {

using io::detail::node;

[[nodiscard]] inline std::string string_or_empty(const node& n, std::string_view key) {
  auto f = n.find(key);
  return f ? f->string() : std::string{};
}

[[nodiscard]] inline std::int64_t count(const node& n, std::string_view key) {
  const std::int64_t v = n.at(key).integer();
  if (v < 0) n.at(key).fail("an integer of at least 0");
  return v;
}

[[nodiscard]] inline int small_int(const node& n) {
  const std::int64_t v = n.integer();
  if (v < 0 || v > INT32_MAX) n.fail("an integer in [0, 2147483647]");
  return static_cast<int>(v);
}

[[nodiscard]] inline ChatRequest request_from(const node& n) {
  n.require_object();
  ChatRequest r;
  n.at("messages").each([&](const node& m) {
    m.require_object();
    Message msg;
    const node role = m.at("role");
    const auto parsed_role = parse_role(role.string());
    if (!parsed_role) role.fail("one of \"system\", \"developer\", \"user\", \"assistant\"");
    msg.role = *parsed_role;
    m.at("content").each([&](const node& p) {
      p.require_object();
      const node type = p.at("type");
      const std::string t = type.string();
      if (t == "text") {
        msg.content.push_back(ContentPart::of_text(p.at("text").string()));
      } else if (t == "image") {
        ImageDetail detail = ImageDetail::automatic;
        if (auto d = p.find("detail")) {
          const auto parsed = parse_image_detail(d->string());
          if (!parsed) d->fail("one of \"auto\", \"low\", \"high\"");
          detail = *parsed;
        }
        msg.content.push_back(ContentPart::of_image(p.at("url").string(), detail));
      } else {
        type.fail("\"text\" or \"image\"");
      }
    });
    r.messages.push_back(std::move(msg));
  });
  if (auto s = n.find("schema")) {
    s->require_object();
    ResponseSchema schema;
    schema.name = s->at("name").string();
    schema.schema = s->at("schema").json();
    if (auto strict = s->find("strict")) schema.strict = strict->boolean();
    r.schema = std::move(schema);
  }
  if (auto t = n.find("temperature")) r.temperature = t->number();
  if (auto seed = n.find("seed")) r.seed = seed->integer();
  if (auto mt = n.find("max_tokens")) {
    const std::int64_t v = mt->integer();
    if (v < 0 || v > INT32_MAX) mt->fail("an integer in [0, 2147483647]");
    r.max_tokens = static_cast<std::int32_t>(v);
  }
  return r;
}

[[nodiscard]] inline ChatResponse response_from(const node& n) {
  n.require_object();
  ChatResponse r;
  r.text = n.at("text").string();
  r.finish_reason = string_or_empty(n, "finish_reason");
  r.refusal = string_or_empty(n, "refusal");
  if (auto u = n.find("usage")) {
    u->require_object();
    r.usage.prompt_tokens = count(*u, "prompt_tokens");
    r.usage.completion_tokens = count(*u, "completion_tokens");
    r.usage.total_tokens = count(*u, "total_tokens");
    r.usage.cached_tokens = count(*u, "cached_tokens");
  }
  r.model = string_or_empty(n, "model");
  r.id = string_or_empty(n, "id");
  if (auto a = n.find("attempts")) r.attempts = small_int(*a);
  if (auto l = n.find("latency_us")) r.latency = std::chrono::microseconds(l->integer());
  if (auto w = n.find("retry_waits_ms"))
    w->each([&](const node& x) { r.retry_waits.emplace_back(x.integer()); });
  if (auto s = n.find("structured")) {
    const auto parsed = parse_structured_output(s->string());
    if (!parsed) s->fail("one of \"none\", \"json_schema\", \"json_object\"");
    r.structured = *parsed;
  }
  return r;
}

[[nodiscard]] inline HttpErrorInfo error_from(const node& n) {
  n.require_object();
  HttpErrorInfo e;
  const node f = n.at("failure");
  const auto parsed = parse_http_failure(f.string());
  if (!parsed) f.fail("one of \"status\", \"connect\", \"timeout\", \"truncated\", \"transport\", \"invalid_response\"");
  e.failure = *parsed;
  if (auto s = n.find("status")) e.status = small_int(*s);
  e.url = string_or_empty(n, "url");
  e.server_message = string_or_empty(n, "server_message");
  e.code = string_or_empty(n, "code");
  e.type = string_or_empty(n, "type");
  e.transport_message = string_or_empty(n, "transport_message");
  if (auto a = n.find("attempts")) e.attempts = small_int(*a);
  if (auto r = n.find("retryable")) e.retryable = r->boolean();
  e.request_id = string_or_empty(n, "request_id");
  if (auto ra = n.find("retry_after_ms")) e.retry_after = std::chrono::milliseconds(ra->integer());
  return e;
}

} // namespace model_detail

/// One recorded call: the request, and its answer or its error.
struct CassetteInteraction {
  ChatRequest request;                 ///< what was asked
  std::optional<ChatResponse> response; ///< the answer, when the call succeeded
  std::optional<HttpErrorInfo> error;   ///< the failure, when it did not
  friend bool operator==(const CassetteInteraction&, const CassetteInteraction&) = default;
};

/// A cassette: recorded calls in the order they were made.
struct Cassette {
  std::vector<CassetteInteraction> interactions; ///< in call order
  friend bool operator==(const Cassette&, const Cassette&) = default;
};

/// The cassette as JSON: `{"format": "bimanual-cassette/1", "interactions": [{"key", "request",
/// "response" | "error"}]}`.
[[nodiscard]] inline nlohmann::json cassette_json(const Cassette& c) {
  nlohmann::json list = nlohmann::json::array();
  for (const CassetteInteraction& i : c.interactions) {
    nlohmann::json j = {{"key", request_key(i.request)}, {"request", canonical_request(i.request)}};
    if (i.response) j["response"] = response_json(*i.response);
    if (i.error) j["error"] = error_json(*i.error);
    list.push_back(std::move(j));
  }
  return {{"format", std::string(cassette_format)}, {"interactions", std::move(list)}};
}

/// Reads a cassette from `text` (from `file`); anything malformed is a `parse_error` naming the JSON
/// path. A `key` that does not match its request is rejected (the file was edited or damaged);
/// a missing `key` is computed.
[[nodiscard]] inline Cassette parse_cassette(std::string_view text, const std::string& file) {
  using io::detail::node;
  const nlohmann::json j = io::detail::parse_json(text, file);
  const node root(j, "$", file);
  io::detail::require_format(root, cassette_format);
  Cassette c;
  root.at("interactions").each([&](const node& n) {
    n.require_object();
    CassetteInteraction i;
    i.request = model_detail::request_from(n.at("request"));
    if (auto k = n.find("key")) {
      const std::string want = request_key(i.request);
      if (k->string() != want) k->fail("the request's key \"" + want + "\"");
    }
    const auto response = n.find("response");
    const auto err = n.find("error");
    if (response.has_value() == err.has_value()) n.fail("exactly one of \"response\" and \"error\"", "both or neither");
    if (response) i.response = model_detail::response_from(*response);
    if (err) i.error = model_detail::error_from(*err);
    c.interactions.push_back(std::move(i));
  });
  return c;
}

/// Reads the cassette file at `path` (`file_error` when unreadable, `parse_error` when malformed).
[[nodiscard]] inline Cassette load_cassette(const std::string& path) {
  return parse_cassette(io::detail::read_text_file(path), path);
}

/// Writes `c` to `path` atomically (a failed write leaves the old file).
inline void save_cassette(const Cassette& c, const std::string& path) {
  io::detail::write_text_file_atomically(path, model_detail::dump(cassette_json(c), 1) + "\n");
}

/// Wraps a `ModelClient` and records every call to a cassette file, rewritten after each call so
/// a session cut short keeps what it got. `Inner` may be a reference type (the wrapper then
/// borrows the client). Failed calls (`http_error`) are recorded and rethrown.
template <class Inner>
class recording_client {
  static_assert(require_model_client<std::remove_reference_t<Inner>>());

 public:
  /// Records the calls of `inner` to `path`; writes an empty cassette there at once, so a path that
  /// cannot be written fails here.
  recording_client(Inner inner, std::string path)
      : inner_(std::forward<Inner>(inner)), path_(std::move(path)), mutex_(std::make_unique<std::mutex>()) {
    save_cassette(cassette_, path_);
  }

  /// Asks the inner client and records the exchange.
  [[nodiscard]] ChatResponse chat(const ChatRequest& request) {
    try {
      ChatResponse r = inner_.chat(request);
      record({request, r, std::nullopt});
      return r;
    } catch (const http_error& e) {
      record({request, std::nullopt, e.info()});
      throw;
    }
  }

  /// Asks the inner client with per-call options (when it takes them) and records the exchange.
  template <class Options>
    requires requires(std::remove_reference_t<Inner>& c, const ChatRequest& r, const Options& o) { c.chat(r, o); }
  [[nodiscard]] ChatResponse chat(const ChatRequest& request, const Options& options) {
    try {
      ChatResponse r = inner_.chat(request, options);
      record({request, r, std::nullopt});
      return r;
    } catch (const http_error& e) {
      record({request, std::nullopt, e.info()});
      throw;
    }
  }

  /// What has been recorded so far.
  [[nodiscard]] Cassette cassette() const {
    std::lock_guard<std::mutex> lock(*mutex_);
    return cassette_;
  }
  /// The cassette file.
  [[nodiscard]] const std::string& path() const noexcept { return path_; }
  /// The wrapped client.
  [[nodiscard]] std::remove_reference_t<Inner>& inner() noexcept { return inner_; }

 private:
  void record(CassetteInteraction i) {
    std::lock_guard<std::mutex> lock(*mutex_);
    cassette_.interactions.push_back(std::move(i));
    save_cassette(cassette_, path_);
  }

  Inner inner_;
  std::string path_;
  Cassette cassette_;
  std::unique_ptr<std::mutex> mutex_;
};

/// Deduces a borrowing recorder for an lvalue client and an owning one for an rvalue.
template <class I>
recording_client(I&&, std::string) -> recording_client<I>;

/// How a replay treats requests made more often than they were recorded.
struct ReplayOptions {
  bool allow_repeats = false; ///< when a request's recordings are used up, start them over instead of failing
};

/// Answers from a cassette with no network: the n-th identical request gets the n-th recorded
/// answer (or rethrows the recorded `http_error`). A request with no recording left is a
/// `replay_miss` naming the request. Satisfies `ModelClient`.
class replay_client {
 public:
  /// Replays the cassette file at `path`.
  explicit replay_client(const std::string& path, ReplayOptions options = {})
      : replay_client(load_cassette(path), path, options) {}

  /// Replays `cassette`; `label` names it in errors.
  replay_client(Cassette cassette, std::string label, ReplayOptions options = {})
      : cassette_(std::move(cassette)), label_(std::move(label)), options_(options),
        mutex_(std::make_unique<std::mutex>()) {
    for (std::size_t i = 0; i < cassette_.interactions.size(); ++i)
      by_key_[request_key(cassette_.interactions[i].request)].push_back(i);
    played_.assign(cassette_.interactions.size(), false);
  }

  /// The recorded answer to `request`.
  [[nodiscard]] ChatResponse chat(const ChatRequest& request) {
    std::lock_guard<std::mutex> lock(*mutex_);
    const std::string key = request_key(request);
    std::vector<std::size_t> matches;
    if (auto it = by_key_.find(key); it != by_key_.end())
      for (std::size_t i : it->second)
        if (cassette_.interactions[i].request == request) matches.push_back(i);
    if (matches.empty()) throw replay_miss(label_, key, miss_text(request, key));
    std::size_t& cursor = cursors_[key];
    if (cursor >= matches.size()) {
      if (!options_.allow_repeats)
        throw replay_miss(label_, key,
                          "request " + key + " (" + summary(request) + ") was recorded " +
                              std::to_string(matches.size()) + (matches.size() == 1 ? " time" : " times") +
                              " and every recording has been replayed (ReplayOptions::allow_repeats starts them over)");
      cursor = 0;
    }
    const std::size_t index = matches[cursor++];
    played_[index] = true;
    ++replayed_;
    const CassetteInteraction& i = cassette_.interactions[index];
    if (i.error) throw http_error(*i.error);
    return *i.response;
  }

  /// Recorded interactions.
  [[nodiscard]] std::size_t size() const noexcept { return cassette_.interactions.size(); }
  /// Answers given so far.
  [[nodiscard]] std::size_t replayed() const {
    std::lock_guard<std::mutex> lock(*mutex_);
    return replayed_;
  }
  /// Recorded interactions never replayed.
  [[nodiscard]] std::size_t unplayed() const {
    std::lock_guard<std::mutex> lock(*mutex_);
    std::size_t n = 0;
    for (bool p : played_) n += p ? 0 : 1;
    return n;
  }
  /// Starts every request's recordings over.
  void rewind() {
    std::lock_guard<std::mutex> lock(*mutex_);
    cursors_.clear();
    played_.assign(cassette_.interactions.size(), false);
    replayed_ = 0;
  }
  /// The cassette replayed.
  [[nodiscard]] const Cassette& cassette() const noexcept { return cassette_; }

 private:
  static std::string summary(const ChatRequest& r) {
    std::string s = std::to_string(r.messages.size()) + (r.messages.size() == 1 ? " message" : " messages");
    for (auto it = r.messages.rbegin(); it != r.messages.rend(); ++it) {
      if (it->role != Role::user) continue;
      std::string text = model_detail::squeeze_text(it->text(), 80);
      s += "; the last user message begins \"" + text + "\"";
      break;
    }
    return s;
  }

  std::string miss_text(const ChatRequest& request, const std::string& key) const {
    std::string m = "no recorded answer for request " + key + " (" + summary(request) + "); the cassette holds " +
                    std::to_string(cassette_.interactions.size()) + " recordings";
    // Point at a recording that differs only in its parameters, the usual cause of a miss.
    const nlohmann::json want = canonical_request(request);
    for (const CassetteInteraction& i : cassette_.interactions) {
      const nlohmann::json got = canonical_request(i.request);
      if (got["messages"] != want["messages"]) continue;
      std::string differs;
      for (const char* field : {"schema", "temperature", "seed", "max_tokens"}) {
        const bool a = want.contains(field), b = got.contains(field);
        if (a != b || (a && want[field] != got[field])) differs += std::string(differs.empty() ? "" : ", ") + field;
      }
      if (!differs.empty()) {
        m += "; a recording with the same messages differs in " + differs;
        break;
      }
    }
    return m;
  }

  Cassette cassette_;
  std::string label_;
  ReplayOptions options_;
  std::map<std::string, std::vector<std::size_t>> by_key_;
  std::map<std::string, std::size_t> cursors_;
  std::vector<bool> played_;
  std::size_t replayed_ = 0;
  std::unique_ptr<std::mutex> mutex_;
};

} // namespace bimanual
