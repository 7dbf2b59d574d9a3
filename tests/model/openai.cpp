// openai_client against a real HTTP server on loopback (tests/support/loopback_server.hpp).

#include <bimanual/model/openai.hpp>

#include "support/loopback_server.hpp"

#include <doctest/doctest.h>

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

using namespace bimanual;
using namespace bimanual::test;
using namespace std::chrono_literals;
using nlohmann::json;

namespace {

constexpr const char* key_var = "BIMANUAL_MODEL_TEST_API_KEY";

/// Sets (or unsets) an environment variable for the lifetime of the object.
class scoped_env {
 public:
  scoped_env(const char* name, const char* value) : name_(name) {
    if (value)
      ::setenv(name, value, 1);
    else
      ::unsetenv(name);
  }
  ~scoped_env() { ::unsetenv(name_); }
  scoped_env(const scoped_env&) = delete;
  scoped_env& operator=(const scoped_env&) = delete;

 private:
  const char* name_;
};

/// Fast, deterministic settings against `server`.
OpenAIClientOptions options_for(const loopback_server& server) {
  OpenAIClientOptions o;
  o.base_url = server.base_url();
  o.model = "test-model";
  o.api_key_env = key_var;
  o.connect_timeout = 2000ms;
  o.total_timeout = 5000ms;
  o.retry.max_attempts = 3;
  o.retry.base = 1ms;
  o.retry.cap = 4ms;
  o.jitter_seed = 1;
  return o;
}

ChatRequest hello() {
  ChatRequest r;
  r.messages.push_back(Message::user("hello"));
  return r;
}

/// Runs `f`, which must throw an http_error, and returns it.
template <class F>
http_error expect_http_error(F&& f) {
  try {
    f();
  } catch (const http_error& e) {
    return e;
  }
  FAIL("no http_error was thrown");
  return http_error(HttpErrorInfo{});
}

const std::string chat_path = "/v1/chat/completions";

/// A port on 127.0.0.1 with nothing listening: bound, never listened on, held while alive.
class dead_port {
 public:
  dead_port() {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    REQUIRE(::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0);
    socklen_t len = sizeof addr;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len);
    port_ = ntohs(addr.sin_port);
  }
  ~dead_port() { ::close(fd_); }
  dead_port(const dead_port&) = delete;
  dead_port& operator=(const dead_port&) = delete;
  [[nodiscard]] std::uint16_t port() const { return port_; }

 private:
  int fd_ = -1;
  std::uint16_t port_ = 0;
};

} // namespace

static_assert(ModelClient<openai_client>, "openai_client is a ModelClient");

TEST_CASE("a plain chat returns the answer's text, finish reason, usage and model") {
  loopback_server server;
  ChatBody body;
  body.content = "Grasp the handle with the right hand.";
  body.model = "gpt-4.1-2025-04-14";
  body.prompt_tokens = 120;
  body.completion_tokens = 9;
  server.script(chat_path, ok(body));
  const scoped_env no_key(key_var, nullptr);
  const openai_client client(options_for(server));

  const ChatResponse r = client.chat(hello());
  CHECK(r.text == "Grasp the handle with the right hand.");
  CHECK(r.finish_reason == "stop");
  CHECK_FALSE(r.cut_by_length());
  CHECK(r.model == "gpt-4.1-2025-04-14");
  CHECK(r.id == "chatcmpl-loopback");
  CHECK(r.usage == Usage{120, 9, 129, 0});
  CHECK(r.attempts == 1);
  CHECK(r.retry_waits.empty());
  CHECK(r.structured == StructuredOutput::none);
  CHECK(r.latency.count() > 0);

  const auto reqs = server.requests();
  REQUIRE(reqs.size() == 1);
  CHECK(reqs[0].method == "POST");
  CHECK(reqs[0].path == chat_path);
  CHECK(reqs[0].header("content-type") == "application/json");
  CHECK(reqs[0].header("user-agent") == std::string("bimanual/") + version_string);
  CHECK_FALSE(reqs[0].header("expect").has_value());
  CHECK(client.chat_url() == server.base_url() + "/chat/completions");
}

TEST_CASE("the request body carries model, messages, an image data URL, json_schema, seed, temperature and max_tokens") {
  loopback_server server;
  server.script(chat_path, ok_text(R"({"point": 31})"));
  const scoped_env no_key(key_var, nullptr);
  const openai_client client(options_for(server));

  ChatRequest req;
  req.messages.push_back(Message::system("You are a bimanual planner."));
  Message user;
  user.content.push_back(ContentPart::of_text("Pick the handle."));
  user.content.push_back(ContentPart::of_image("data:image/png;base64,iVBORw0KGgo=", ImageDetail::low));
  req.messages.push_back(user);
  req.schema = ResponseSchema{
      "point_choice",
      json{{"type", "object"}, {"properties", {{"point", {{"type", "integer"}}}}}, {"required", {"point"}},
           {"additionalProperties", false}},
      true};
  req.seed = 42;
  req.temperature = 0.0;
  req.max_tokens = 256;
  const ChatResponse r = client.chat(req);
  CHECK(r.structured == StructuredOutput::json_schema);

  const json b = server.requests().at(0).json();
  CHECK(b["model"] == "test-model");
  CHECK(b["messages"][0] == json{{"role", "system"}, {"content", "You are a bimanual planner."}});
  CHECK(b["messages"][1]["role"] == "user");
  CHECK(b["messages"][1]["content"][0] == json{{"type", "text"}, {"text", "Pick the handle."}});
  CHECK(b["messages"][1]["content"][1]["type"] == "image_url");
  CHECK(b["messages"][1]["content"][1]["image_url"]["url"] == "data:image/png;base64,iVBORw0KGgo=");
  CHECK(b["messages"][1]["content"][1]["image_url"]["detail"] == "low");
  CHECK(b["response_format"]["type"] == "json_schema");
  CHECK(b["response_format"]["json_schema"]["name"] == "point_choice");
  CHECK(b["response_format"]["json_schema"]["strict"] == true);
  CHECK(b["response_format"]["json_schema"]["schema"] == req.schema->schema);
  CHECK(b["seed"] == 42);
  CHECK(b["temperature"] == 0.0);
  CHECK(b["max_tokens"] == 256);
}

TEST_CASE("the Authorization header is sent only when the key variable is set") {
  loopback_server server;
  server.script(chat_path, ok_text("a"));
  server.script(chat_path, ok_text("b"));
  {
    const scoped_env key(key_var, "sk-test-0123456789");
    const openai_client client(options_for(server));
    CHECK(client.has_api_key());
    (void)client.chat(hello());
  }
  {
    const scoped_env no_key(key_var, nullptr);
    const openai_client client(options_for(server));
    CHECK_FALSE(client.has_api_key());
    (void)client.chat(hello());
  }
  const auto reqs = server.requests();
  REQUIRE(reqs.size() == 2);
  CHECK(reqs[0].header("authorization") == "Bearer sk-test-0123456789");
  CHECK_FALSE(reqs[1].header("authorization").has_value());
}

TEST_CASE("an empty key variable counts as unset and an empty variable name never sends a key") {
  loopback_server server;
  server.script(chat_path, ok_text("a"));
  server.script(chat_path, ok_text("b"));
  {
    const scoped_env empty(key_var, "");
    const openai_client client(options_for(server));
    CHECK_FALSE(client.has_api_key());
    (void)client.chat(hello());
  }
  {
    const scoped_env key(key_var, "sk-should-not-be-sent");
    auto o = options_for(server);
    o.api_key_env.clear();
    const openai_client client(o);
    CHECK_FALSE(client.has_api_key());
    (void)client.chat(hello());
  }
  for (const auto& r : server.requests()) CHECK_FALSE(r.header("authorization").has_value());
}

TEST_CASE("the API key never appears in errors or traces, even when the server echoes it") {
  const char* secret = "sk-live-SECRET-9f8e7d6c5b4a";
  loopback_server server;
  server.script(chat_path, failure(401, std::string("Incorrect API key provided: ") + secret + ".",
                                   "invalid_request_error", "invalid_api_key"));
  const scoped_env key(key_var, secret);
  std::vector<std::string> traced;
  auto o = options_for(server);
  o.on_exchange = [&](const HttpExchange& x) {
    traced.emplace_back(x.request_body);
    traced.emplace_back(x.response_body);
    traced.emplace_back(x.url);
    traced.emplace_back(x.error);
  };
  const openai_client client(o);
  const http_error e = expect_http_error([&] { (void)client.chat(hello()); });
  CHECK(e.status() == 401);
  CHECK(std::string(e.what()).find(secret) == std::string::npos);
  CHECK(e.server_message().find(secret) == std::string::npos);
  CHECK(e.server_message().find("[redacted]") != std::string::npos);
  REQUIRE_FALSE(traced.empty());
  for (const std::string& t : traced) CHECK(t.find(secret) == std::string::npos);
  CHECK(server.requests().at(0).header("authorization") == std::string("Bearer ") + secret);

  // Transport failures and settings errors do not carry it either.
  const dead_port nothing;
  auto o2 = options_for(server);
  o2.base_url = "http://127.0.0.1:" + std::to_string(nothing.port()) + "/v1";
  o2.retry.max_attempts = 1;
  const openai_client refused(o2);
  const http_error c = expect_http_error([&] { (void)refused.chat(hello()); });
  CHECK(std::string(c.what()).find(secret) == std::string::npos);
}

TEST_CASE("a required key that is not set fails at construction, naming the variable only") {
  const scoped_env no_key(key_var, nullptr);
  OpenAIClientOptions o;
  o.api_key_env = key_var;
  o.require_api_key = true;
  try {
    const openai_client client(o);
    FAIL("constructed without a key");
  } catch (const error& e) {
    CHECK(std::string(e.what()).find(key_var) != std::string::npos);
  }
}

TEST_CASE("a 429 with retry-after-ms is retried after the asked wait") {
  loopback_server server;
  ScriptedResponse limited = failure(429, "Rate limit reached for requests", "requests", "rate_limit_exceeded");
  limited.headers = {{"retry-after-ms", "50"}, {"Retry-After", "1"}};
  server.script(chat_path, limited);
  server.script(chat_path, ok_text("after the wait"));
  const scoped_env no_key(key_var, nullptr);
  const openai_client client(options_for(server));

  const ChatResponse r = client.chat(hello());
  CHECK(r.text == "after the wait");
  CHECK(r.attempts == 2);
  REQUIRE(r.retry_waits.size() == 1);
  CHECK(r.retry_waits[0] == 50ms);
  const auto reqs = server.requests();
  REQUIRE(reqs.size() == 2);
  CHECK(reqs[1].received - reqs[0].received >= 50ms);
}

TEST_CASE("Retry-After in seconds is honoured up to max_server_wait") {
  loopback_server server;
  ScriptedResponse busy = failure(503, "overloaded");
  busy.headers = {{"Retry-After", "30"}};
  server.script(chat_path, busy);
  server.script(chat_path, ok_text("ok"));
  const scoped_env no_key(key_var, nullptr);
  auto o = options_for(server);
  o.retry.max_server_wait = 20ms;
  const openai_client client(o);
  const ChatResponse r = client.chat(hello());
  REQUIRE(r.retry_waits.size() == 1);
  CHECK(r.retry_waits[0] == 20ms);
  CHECK(r.attempts == 2);
}

TEST_CASE("a 500 then success is retried with a jittered wait within the ceiling") {
  loopback_server server;
  server.script(chat_path, failure(500, "The server had an error while processing your request."));
  server.script(chat_path, ok_text("second time lucky"));
  const scoped_env no_key(key_var, nullptr);
  const openai_client client(options_for(server));
  const ChatResponse r = client.chat(hello());
  CHECK(r.text == "second time lucky");
  CHECK(r.attempts == 2);
  REQUIRE(r.retry_waits.size() == 1);
  CHECK(r.retry_waits[0] <= 1ms);
  CHECK(server.request_count() == 2);
}

TEST_CASE("408 and 409 are retried") {
  for (int status : {408, 409}) {
    loopback_server server;
    server.script(chat_path, failure(status, "try again"));
    server.script(chat_path, ok_text("ok"));
    const scoped_env no_key(key_var, nullptr);
    const openai_client client(options_for(server));
    CHECK(client.chat(hello()).attempts == 2);
  }
}

TEST_CASE("a 401 is not retried and carries the server's message") {
  loopback_server server;
  server.script(chat_path, failure(401, "Incorrect API key provided.", "invalid_request_error", "invalid_api_key"));
  server.script(chat_path, ok_text("never sent"));
  const scoped_env no_key(key_var, nullptr);
  const openai_client client(options_for(server));
  const http_error e = expect_http_error([&] { (void)client.chat(hello()); });
  CHECK(e.failure() == HttpFailure::status);
  CHECK(e.status() == 401);
  CHECK(e.server_message() == "Incorrect API key provided.");
  CHECK(e.code() == "invalid_api_key");
  CHECK(e.type() == "invalid_request_error");
  CHECK(e.attempts() == 1);
  CHECK_FALSE(e.retryable());
  const std::string what = e.what();
  CHECK(what.find("HTTP 401") != std::string::npos);
  CHECK(what.find("Incorrect API key provided.") != std::string::npos);
  CHECK(what.find(client.chat_url()) != std::string::npos);
  CHECK(server.request_count() == 1);
  CHECK(server.pending(chat_path) == 1);
}

TEST_CASE("400, 403 and 404 are not retried") {
  for (int status : {400, 403, 404}) {
    loopback_server server;
    server.script(chat_path, failure(status, "no"));
    server.script(chat_path, ok_text("never sent"));
    const scoped_env no_key(key_var, nullptr);
    const openai_client client(options_for(server));
    const http_error e = expect_http_error([&] { (void)client.chat(hello()); });
    CHECK(e.status() == status);
    CHECK(e.attempts() == 1);
    CHECK(server.request_count() == 1);
  }
}

TEST_CASE("a 429 for insufficient quota is not retried") {
  loopback_server server;
  ScriptedResponse quota = failure(429, "You exceeded your current quota, please check your plan and billing details.",
                                   "insufficient_quota", "insufficient_quota");
  quota.headers = {{"retry-after-ms", "1"}};
  server.script(chat_path, quota);
  server.script(chat_path, ok_text("never sent"));
  const scoped_env no_key(key_var, nullptr);
  const openai_client client(options_for(server));
  const http_error e = expect_http_error([&] { (void)client.chat(hello()); });
  CHECK(e.status() == 429);
  CHECK(e.code() == "insufficient_quota");
  CHECK(e.attempts() == 1);
  CHECK_FALSE(e.retryable());
  CHECK(e.retry_after() == 1ms);
  CHECK(server.request_count() == 1);
}

TEST_CASE("retries stop at max_attempts and the error counts them") {
  loopback_server server;
  for (int i = 0; i < 4; ++i) server.script(chat_path, failure(503, "busy"));
  const scoped_env no_key(key_var, nullptr);
  const openai_client client(options_for(server));
  const http_error e = expect_http_error([&] { (void)client.chat(hello()); });
  CHECK(e.status() == 503);
  CHECK(e.attempts() == 3);
  CHECK(e.retryable());
  CHECK(std::string(e.what()).find("3 attempts") != std::string::npos);
  CHECK(server.request_count() == 3);
}

TEST_CASE("a 400 rejecting json_schema falls back to json_object once and the client remembers") {
  loopback_server server;
  server.script(chat_path, failure(400, "Invalid parameter: 'response_format' of type 'json_schema' is not supported with this model.",
                                   "invalid_request_error", "unsupported_parameter"));
  server.script(chat_path, ok_text(R"({"point": 7})"));
  server.script(chat_path, ok_text(R"({"point": 8})"));
  const scoped_env no_key(key_var, nullptr);
  const openai_client client(options_for(server));
  CHECK(client.structured_output() == StructuredOutput::json_schema);

  ChatRequest req = hello();
  req.schema = ResponseSchema{"point", json{{"type", "object"}}, true};
  const ChatResponse first = client.chat(req);
  CHECK(first.text == R"({"point": 7})");
  CHECK(first.structured == StructuredOutput::json_object);
  CHECK(first.attempts == 2);
  CHECK(first.retry_waits.empty());
  CHECK(client.structured_output() == StructuredOutput::json_object);

  const ChatResponse second = client.chat(req);
  CHECK(second.structured == StructuredOutput::json_object);
  CHECK(second.attempts == 1);

  const auto reqs = server.requests();
  REQUIRE(reqs.size() == 3);
  CHECK(reqs[0].json()["response_format"]["type"] == "json_schema");
  const json fallback = reqs[1].json();
  CHECK(fallback["response_format"] == json{{"type", "json_object"}});
  const std::string hint = fallback["messages"][0]["content"][1]["text"].get<std::string>();
  CHECK(hint.find("JSON Schema") != std::string::npos);
  CHECK(reqs[2].json()["response_format"] == json{{"type", "json_object"}});
}

TEST_CASE("the fallback is tried once: a server that also rejects json_object gives the error") {
  loopback_server server;
  server.script(chat_path, failure(400, "response_format is not supported"));
  server.script(chat_path, failure(400, "response_format is not supported"));
  server.script(chat_path, ok_text("never sent"));
  const scoped_env no_key(key_var, nullptr);
  const openai_client client(options_for(server));
  ChatRequest req = hello();
  req.schema = ResponseSchema{"x", json{{"type", "object"}}, true};
  const http_error e = expect_http_error([&] { (void)client.chat(req); });
  CHECK(e.status() == 400);
  CHECK(e.attempts() == 2);
  CHECK(server.request_count() == 2);
}

TEST_CASE("without the fallback a json_schema rejection is an error") {
  loopback_server server;
  server.script(chat_path, failure(400, "json_schema is not supported"));
  const scoped_env no_key(key_var, nullptr);
  auto o = options_for(server);
  o.json_schema_fallback = false;
  const openai_client client(o);
  ChatRequest req = hello();
  req.schema = ResponseSchema{"x", json{{"type", "object"}}, true};
  const http_error e = expect_http_error([&] { (void)client.chat(req); });
  CHECK(e.status() == 400);
  CHECK(client.structured_output() == StructuredOutput::json_schema);
}

TEST_CASE("a slow answer past the total timeout is a timeout error") {
  loopback_server server;
  ScriptedResponse slow = ok_text("too late");
  slow.delay = 2000ms;
  server.script(chat_path, slow);
  const scoped_env no_key(key_var, nullptr);
  auto o = options_for(server);
  o.total_timeout = 300ms;
  o.retry.max_attempts = 1;
  const openai_client client(o);
  const http_error e = expect_http_error([&] { (void)client.chat(hello()); });
  CHECK(e.failure() == HttpFailure::timeout);
  CHECK(e.status() == 0);
  CHECK(e.retryable());
  CHECK(e.attempts() == 1);
  CHECK(e.transport_message().find("total timeout 300 ms") != std::string::npos);
  CHECK(std::string(e.what()).find("timeout") != std::string::npos);
}

TEST_CASE("a timeout is retried and the next attempt can succeed") {
  loopback_server server;
  ScriptedResponse slow = ok_text("too late");
  slow.delay = 2000ms;
  server.script(chat_path, slow);
  server.script(chat_path, ok_text("in time"));
  const scoped_env no_key(key_var, nullptr);
  auto o = options_for(server);
  o.total_timeout = 300ms;
  const openai_client client(o);
  const ChatResponse r = client.chat(hello());
  CHECK(r.text == "in time");
  CHECK(r.attempts == 2);
}

TEST_CASE("connection refused is a connect error after the retries") {
  const dead_port nothing;
  const scoped_env no_key(key_var, nullptr);
  OpenAIClientOptions o;
  o.base_url = "http://127.0.0.1:" + std::to_string(nothing.port()) + "/v1";
  o.api_key_env = key_var;
  o.retry.max_attempts = 2;
  o.retry.base = 1ms;
  o.retry.cap = 1ms;
  o.connect_timeout = 2000ms;
  o.jitter_seed = 3;
  const openai_client client(o);
  const http_error e = expect_http_error([&] { (void)client.chat(hello()); });
  CHECK(e.failure() == HttpFailure::connect);
  CHECK(e.status() == 0);
  CHECK(e.attempts() == 2);
  CHECK(e.retryable());
  CHECK_FALSE(e.transport_message().empty());
  CHECK(std::string(e.what()).find(std::to_string(nothing.port())) != std::string::npos);
}

TEST_CASE("a truncated body is a truncated error, retried like a transport failure") {
  loopback_server server;
  for (int i = 0; i < 2; ++i) {
    ScriptedResponse cut = ok_text("this answer will be cut in the middle");
    cut.truncate_after = 40;
    server.script(chat_path, cut);
  }
  const scoped_env no_key(key_var, nullptr);
  auto o = options_for(server);
  o.retry.max_attempts = 2;
  const openai_client client(o);
  const http_error e = expect_http_error([&] { (void)client.chat(hello()); });
  CHECK(e.failure() == HttpFailure::truncated);
  CHECK(e.attempts() == 2);
  CHECK(e.retryable());
  CHECK(e.transport_message().find("ended before its announced length") != std::string::npos);
}

TEST_CASE("a truncated body then a whole one succeeds") {
  loopback_server server;
  ScriptedResponse cut = ok_text("cut");
  cut.truncate_after = 10;
  server.script(chat_path, cut);
  server.script(chat_path, ok_text("whole"));
  const scoped_env no_key(key_var, nullptr);
  const openai_client client(options_for(server));
  const ChatResponse r = client.chat(hello());
  CHECK(r.text == "whole");
  CHECK(r.attempts == 2);
}

TEST_CASE("a connection closed without an answer is retried") {
  loopback_server server;
  ScriptedResponse gone;
  gone.close_without_answer = true;
  server.script(chat_path, gone);
  server.script(chat_path, ok_text("back"));
  const scoped_env no_key(key_var, nullptr);
  const openai_client client(options_for(server));
  const ChatResponse r = client.chat(hello());
  CHECK(r.text == "back");
  CHECK(r.attempts == 2);
}

TEST_CASE("an answer cut by finish_reason length is reported, not thrown") {
  loopback_server server;
  ChatBody b;
  b.content = R"({"tuples": [{"right": {"action": "gra)";
  b.finish_reason = "length";
  server.script(chat_path, ok(b));
  const scoped_env no_key(key_var, nullptr);
  const openai_client client(options_for(server));
  const ChatResponse r = client.chat(hello());
  CHECK(r.cut_by_length());
  CHECK(r.finish_reason == "length");
  CHECK(r.text == b.content);
}

TEST_CASE("cached prompt tokens are reported") {
  loopback_server server;
  ChatBody b;
  b.prompt_tokens = 2048;
  b.cached_tokens = 1920;
  server.script(chat_path, ok(b));
  const scoped_env no_key(key_var, nullptr);
  const openai_client client(options_for(server));
  CHECK(client.chat(hello()).usage.cached_tokens == 1920);
}

TEST_CASE("flat error envelopes give the server's message") {
  struct flat_case {
    int status;
    std::string body;
    std::string message;
  };
  const std::vector<flat_case> cases = {
      {400, R"({"error": "model \"llama9\" not found, try pulling it first"})", "model \"llama9\" not found, try pulling it first"},
      {404, R"({"object": "error", "message": "The model `x` does not exist.", "type": "NotFoundError", "code": 404})",
       "The model `x` does not exist."},
      {401, R"({"detail": "Not authenticated"})", "Not authenticated"},
      {403, "Forbidden by proxy", "Forbidden by proxy"},
  };
  for (const flat_case& c : cases) {
    loopback_server server;
    ScriptedResponse r;
    r.status = c.status;
    r.body = c.body;
    server.script(chat_path, r);
    const scoped_env no_key(key_var, nullptr);
    const openai_client client(options_for(server));
    const http_error e = expect_http_error([&] { (void)client.chat(hello()); });
    CHECK(e.status() == c.status);
    CHECK(e.server_message() == c.message);
    CHECK(std::string(e.what()).find(c.message) != std::string::npos);
  }
}

TEST_CASE("a 2xx body that is not a chat completion is an invalid_response error, not retried") {
  loopback_server server;
  ScriptedResponse odd;
  odd.body = R"({"object": "list", "data": []})";
  server.script(chat_path, odd);
  server.script(chat_path, ok_text("never sent"));
  const scoped_env no_key(key_var, nullptr);
  const openai_client client(options_for(server));
  const http_error e = expect_http_error([&] { (void)client.chat(hello()); });
  CHECK(e.failure() == HttpFailure::invalid_response);
  CHECK(e.status() == 200);
  CHECK(e.server_message().find("choices") != std::string::npos);
  CHECK(e.attempts() == 1);
  CHECK(server.request_count() == 1);
}

TEST_CASE("per-call options override the model, the timeouts and the retries") {
  loopback_server server;
  server.script(chat_path, ok_text("a"));
  server.script(chat_path, failure(500, "boom"));
  server.script(chat_path, ok_text("never sent"));
  const scoped_env no_key(key_var, nullptr);
  const openai_client client(options_for(server));

  CallOptions call;
  call.model = "another-model";
  std::vector<int> statuses;
  call.on_exchange = [&](const HttpExchange& x) { statuses.push_back(x.status); };
  (void)client.chat(hello(), call);
  CHECK(server.requests().at(0).json()["model"] == "another-model");

  CallOptions once;
  once.retry = RetryPolicy{1, 1ms, 1ms, 1ms};
  const http_error e = expect_http_error([&] { (void)client.chat(hello(), once); });
  CHECK(e.attempts() == 1);
  CHECK(server.request_count() == 2);
  CHECK(statuses == std::vector<int>{200});
}

TEST_CASE("the exchange hook sees every attempt with bodies, status and attempt number") {
  loopback_server server;
  server.script(chat_path, failure(502, "bad gateway"));
  server.script(chat_path, ok_text("fine"));
  const scoped_env no_key(key_var, nullptr);
  struct seen {
    std::string url, request, response;
    int status, attempt;
    bool timed;
  };
  std::vector<seen> log;
  auto o = options_for(server);
  o.on_exchange = [&](const HttpExchange& x) {
    log.push_back({std::string(x.url), std::string(x.request_body), std::string(x.response_body), x.status, x.attempt,
                   x.latency.count() > 0});
  };
  const openai_client client(o);
  (void)client.chat(hello());
  REQUIRE(log.size() == 2);
  const auto reqs = server.requests();
  CHECK(log[0].status == 502);
  CHECK(log[0].attempt == 1);
  CHECK(log[0].response.find("bad gateway") != std::string::npos);
  CHECK(log[1].status == 200);
  CHECK(log[1].attempt == 2);
  CHECK(log[1].request == reqs[1].body);
  CHECK(log[1].url == client.chat_url());
  CHECK(log[1].timed);
}

TEST_CASE("credentials in the base URL are not shown in errors") {
  loopback_server server;
  server.script(chat_path, failure(401, "no"));
  const scoped_env no_key(key_var, nullptr);
  auto o = options_for(server);
  o.base_url = "http://user:hunter2@127.0.0.1:" + std::to_string(server.port()) + "/v1/";
  const openai_client client(o);
  const http_error e = expect_http_error([&] { (void)client.chat(hello()); });
  CHECK(std::string(e.what()).find("hunter2") == std::string::npos);
  CHECK(e.url() == "http://127.0.0.1:" + std::to_string(server.port()) + "/v1/chat/completions");
}

TEST_CASE("settings a client cannot use are rejected at construction") {
  const auto rejects = [](OpenAIClientOptions o, const std::string& words) {
    try {
      const openai_client client(std::move(o));
    } catch (const error& e) {
      CHECK(std::string(e.what()).find(words) != std::string::npos);
      return;
    }
    FAIL("accepted settings that should fail with \"" << words << "\"");
  };
  OpenAIClientOptions o;
  o.api_key_env.clear();
  o.base_url = "ftp://example.com/v1";
  rejects(o, "base_url");
  o.base_url = "http://127.0.0.1:1/v1";
  o.retry.max_attempts = 0;
  rejects(o, "max_attempts");
  o.retry.max_attempts = 1;
  o.total_timeout = 0ms;
  rejects(o, "timeout");
  o.total_timeout = 1000ms;
  o.model.clear();
  rejects(o, "model");
  o.model = "m";
  o.headers = {{"X-Bad", "a\r\nInjected: yes"}};
  rejects(o, "header");
}

TEST_CASE("extra headers and extra body fields are sent") {
  loopback_server server;
  server.script(chat_path, ok_text("ok"));
  const scoped_env no_key(key_var, nullptr);
  auto o = options_for(server);
  o.headers = {{"OpenAI-Project", "proj_123"}};
  o.extra_body = {{"cache_prompt", true}};
  o.max_tokens_field = openai_wire::MaxTokensField::max_completion_tokens;
  const openai_client client(o);
  ChatRequest r = hello();
  r.max_tokens = 64;
  (void)client.chat(r);
  const auto req = server.requests().at(0);
  CHECK(req.header("openai-project") == "proj_123");
  CHECK(req.json()["cache_prompt"] == true);
  CHECK(req.json()["max_completion_tokens"] == 64);
}

TEST_CASE("concurrent calls on one client each get their own answer") {
  loopback_server server;
  server.respond_with(chat_path, [](const RecordedRequest& req) {
    return ok_text("echo: " + req.json()["messages"][0]["content"].get<std::string>());
  });
  const scoped_env no_key(key_var, nullptr);
  const openai_client client(options_for(server));
  std::vector<std::string> answers(6);
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < answers.size(); ++i)
    threads.emplace_back([&, i] {
      ChatRequest r;
      r.messages.push_back(Message::user("q" + std::to_string(i)));
      answers[i] = client.chat(r).text;
    });
  for (auto& t : threads) t.join();
  for (std::size_t i = 0; i < answers.size(); ++i) CHECK(answers[i] == "echo: q" + std::to_string(i));
  CHECK(server.request_count() == answers.size());
}
