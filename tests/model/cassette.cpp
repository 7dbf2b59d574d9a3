#include <bimanual/model/cassette.hpp>
#include <bimanual/model/openai.hpp>

#include "support/loopback_server.hpp"

#include <doctest/doctest.h>

#include <cstdio>
#include <memory>
#include <string>
#include <type_traits>

using namespace bimanual;
using namespace bimanual::test;
using namespace std::chrono_literals;
using nlohmann::json;

namespace {

const std::string chat_path = "/v1/chat/completions";

/// A cassette path for one test, removed afterwards.
class temp_cassette {
 public:
  explicit temp_cassette(const std::string& name) : path_("bimanual_model_test_" + name + ".json") {}
  ~temp_cassette() { std::remove(path_.c_str()); }
  temp_cassette(const temp_cassette&) = delete;
  temp_cassette& operator=(const temp_cassette&) = delete;
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  std::string path_;
};

OpenAIClientOptions options_for(const loopback_server& server) {
  OpenAIClientOptions o;
  o.base_url = server.base_url();
  o.model = "test-model";
  o.api_key_env = "BIMANUAL_MODEL_TEST_CASSETTE_KEY_NEVER_SET";
  o.retry.base = 1ms;
  o.retry.cap = 2ms;
  o.jitter_seed = 9;
  return o;
}

ChatRequest ask(const std::string& text) {
  ChatRequest r;
  r.messages.push_back(Message::system("You plan two-handed tasks."));
  r.messages.push_back(Message::user(text));
  return r;
}

ChatRequest rich_request() {
  ChatRequest r = ask("Which point opens the door?");
  r.messages.back().content.push_back(ContentPart::of_image("data:image/png;base64,iVBORw0KGgo=", ImageDetail::high));
  r.schema = ResponseSchema{"choice", json{{"type", "object"}, {"properties", {{"id", {{"type", "integer"}}}}}}, true};
  r.temperature = 0.2;
  r.seed = 11;
  r.max_tokens = 128;
  return r;
}

template <class F>
std::string miss_text(F&& f) {
  try {
    f();
  } catch (const replay_miss& e) {
    return e.what();
  }
  FAIL("no replay_miss was thrown");
  return {};
}

} // namespace

static_assert(std::is_same_v<decltype(recording_client(std::declval<openai_client&>(), std::string())),
                             recording_client<openai_client&>>,
              "a recorder of an lvalue borrows it");
static_assert(std::is_same_v<decltype(recording_client(std::declval<openai_client>(), std::string())),
                             recording_client<openai_client>>,
              "a recorder of an rvalue owns it");

TEST_CASE("the request key is canonical: equal requests share it and any parameter changes it") {
  const std::string k = request_key(rich_request());
  CHECK(k.rfind("fnv1a64:", 0) == 0);
  CHECK(k.size() == 8 + 16);
  CHECK(request_key(rich_request()) == k);
  ChatRequest other = rich_request();
  other.seed = 12;
  CHECK(request_key(other) != k);
  other = rich_request();
  other.messages.back().content.back().detail = ImageDetail::low;
  CHECK(request_key(other) != k);
  other = rich_request();
  other.schema->strict = false;
  CHECK(request_key(other) != k);
  other = rich_request();
  other.temperature.reset();
  CHECK(request_key(other) != k);
}

TEST_CASE("the cassette format round-trips every field") {
  Cassette c;
  ChatResponse r;
  r.text = "{\"id\": 31}";
  r.finish_reason = "length";
  r.refusal = "";
  r.usage = Usage{100, 20, 120, 64};
  r.model = "gpt-4.1";
  r.id = "chatcmpl-9";
  r.attempts = 3;
  r.latency = 123456us;
  r.retry_waits = {50ms, 7ms};
  r.structured = StructuredOutput::json_object;
  c.interactions.push_back({rich_request(), r, std::nullopt});
  HttpErrorInfo e;
  e.failure = HttpFailure::status;
  e.status = 429;
  e.url = "https://api.openai.com/v1/chat/completions";
  e.server_message = "quota";
  e.code = "insufficient_quota";
  e.retry_after = 2000ms;
  e.attempts = 1;
  c.interactions.push_back({ask("again"), std::nullopt, e});
  const json j = cassette_json(c);
  CHECK(j["format"] == "bimanual-cassette/1");
  CHECK(j["interactions"][0]["key"] == request_key(rich_request()));
  CHECK(parse_cassette(j.dump(), "mem.json") == c);
}

TEST_CASE("record then replay gives equal answers, bit for bit, with no server") {
  const temp_cassette file("record_replay");
  std::vector<ChatResponse> recorded;
  {
    loopback_server server;
    ChatBody b;
    b.content = "{\"id\": 31}";
    b.cached_tokens = 8;
    server.script(chat_path, failure(500, "hiccup"));
    server.script(chat_path, ok(b));
    server.script(chat_path, ok_text("first answer"));
    server.script(chat_path, ok_text("second answer to the same question"));
    recording_client recorder(openai_client(options_for(server)), file.path());
    recorded.push_back(recorder.chat(rich_request()));
    recorded.push_back(recorder.chat(ask("same question")));
    recorded.push_back(recorder.chat(ask("same question")));
    CHECK(recorder.cassette().interactions.size() == 3);
    CHECK(recorded[0].attempts == 2);
  } // the server is gone

  replay_client replay(file.path());
  CHECK(replay.size() == 3);
  CHECK(replay.chat(rich_request()) == recorded[0]);
  CHECK(replay.chat(ask("same question")) == recorded[1]);
  CHECK(replay.chat(ask("same question")) == recorded[2]);
  CHECK(replay.unplayed() == 0);
  CHECK(replay.replayed() == 3);
  CHECK(load_cassette(file.path()).interactions.at(0).response == recorded[0]);
}

TEST_CASE("recorded failures replay as the same http_error") {
  const temp_cassette file("record_error");
  HttpErrorInfo original;
  {
    loopback_server server;
    server.script(chat_path, failure(401, "Incorrect API key provided.", "invalid_request_error", "invalid_api_key"));
    openai_client client(options_for(server));
    recording_client recorder(client, file.path());
    try {
      (void)recorder.chat(ask("hi"));
      FAIL("no error");
    } catch (const http_error& e) {
      original = e.info();
    }
  }
  replay_client replay(file.path());
  try {
    (void)replay.chat(ask("hi"));
    FAIL("the replay did not rethrow");
  } catch (const http_error& e) {
    CHECK(e.info() == original);
    CHECK(e.status() == 401);
  }
}

TEST_CASE("a replay miss names the request and points at a recording that differs in its parameters") {
  Cassette c;
  ChatResponse r;
  r.text = "ok";
  ChatRequest recorded = ask("open the microwave");
  recorded.temperature = 0.0;
  c.interactions.push_back({recorded, r, std::nullopt});
  replay_client replay(c, "session.json");

  ChatRequest warmer = recorded;
  warmer.temperature = 0.7;
  const std::string m = miss_text([&] { (void)replay.chat(warmer); });
  CHECK(m.find("session.json") == 0);
  CHECK(m.find(request_key(warmer)) != std::string::npos);
  CHECK(m.find("open the microwave") != std::string::npos);
  CHECK(m.find("differs in temperature") != std::string::npos);

  const std::string unknown = miss_text([&] { (void)replay.chat(ask("something never asked")); });
  CHECK(unknown.find("no recorded answer") != std::string::npos);
  CHECK(unknown.find("differs in") == std::string::npos);
}

TEST_CASE("a request asked more often than recorded misses unless repeats are allowed") {
  Cassette c;
  ChatResponse a, b;
  a.text = "a";
  b.text = "b";
  c.interactions.push_back({ask("q"), a, std::nullopt});
  c.interactions.push_back({ask("q"), b, std::nullopt});
  replay_client strict(c, "strict.json");
  CHECK(strict.chat(ask("q")).text == "a");
  CHECK(strict.chat(ask("q")).text == "b");
  const std::string m = miss_text([&] { (void)strict.chat(ask("q")); });
  CHECK(m.find("recorded 2 times") != std::string::npos);
  strict.rewind();
  CHECK(strict.chat(ask("q")).text == "a");

  replay_client loose(c, "loose.json", ReplayOptions{true});
  CHECK(loose.chat(ask("q")).text == "a");
  CHECK(loose.chat(ask("q")).text == "b");
  CHECK(loose.chat(ask("q")).text == "a");
}

TEST_CASE("malformed cassettes are rejected naming the file and the JSON path") {
  const auto fails_at = [](const std::string& text, const std::string& path) {
    try {
      (void)parse_cassette(text, "bad.json");
    } catch (const parse_error& e) {
      CHECK(e.file() == "bad.json");
      CHECK(e.json_path() == path);
      return;
    }
    FAIL("accepted: " << text);
  };
  fails_at(R"({"format": "bimanual-cassette/2", "interactions": []})", "$.format");
  fails_at(R"({"format": "bimanual-cassette/1"})", "$");
  const std::string req = R"({"messages": [{"role": "user", "content": [{"type": "text", "text": "hi"}]}]})";
  fails_at(R"({"format": "bimanual-cassette/1", "interactions": [{"request": )" + req + "}]}", "$.interactions[0]");
  fails_at(R"({"format": "bimanual-cassette/1", "interactions": [{"key": "fnv1a64:0000000000000000", "request": )" + req +
               R"(, "response": {"text": "x"}}]})",
           "$.interactions[0].key");
  fails_at(R"({"format": "bimanual-cassette/1", "interactions": [{"request": {"messages": [{"role": "robot", "content": []}]}, "response": {"text": "x"}}]})",
           "$.interactions[0].request.messages[0].role");
  fails_at(R"({"format": "bimanual-cassette/1", "interactions": [{"request": )" + req +
               R"(, "error": {"failure": "meltdown"}}]})",
           "$.interactions[0].error.failure");
  // A hand-written interaction without a key is accepted; its key is computed.
  const Cassette ok = parse_cassette(
      R"({"format": "bimanual-cassette/1", "interactions": [{"request": )" + req + R"(, "response": {"text": "x"}}]})",
      "hand.json");
  REQUIRE(ok.interactions.size() == 1);
  CHECK(ok.interactions[0].request.messages[0].text() == "hi");
}

TEST_CASE("a recorder that cannot write its cassette fails at construction") {
  Cassette none;
  replay_client inner(none, "empty");
  CHECK_THROWS_AS((recording_client<replay_client&>(inner, "/nonexistent-dir/x/cassette.json")), file_error);
}

TEST_CASE("the recorder rewrites the cassette after every call") {
  const temp_cassette file("incremental");
  Cassette source;
  ChatResponse r;
  r.text = "x";
  source.interactions.push_back({ask("one"), r, std::nullopt});
  source.interactions.push_back({ask("two"), r, std::nullopt});
  replay_client inner(source, "source");
  recording_client recorder(inner, file.path());
  CHECK(load_cassette(file.path()).interactions.empty());
  (void)recorder.chat(ask("one"));
  CHECK(load_cassette(file.path()).interactions.size() == 1);
  (void)recorder.chat(ask("two"));
  CHECK(load_cassette(file.path()) == source);
}
