// openai_embedder against a real HTTP server on loopback.

#include <bimanual/model/openai.hpp>
#include <bimanual/skills/embedder.hpp>

#include "support/loopback_server.hpp"

#include <doctest/doctest.h>

#include <chrono>
#include <string>
#include <vector>

using namespace bimanual;
using namespace bimanual::test;
using namespace std::chrono_literals;
using nlohmann::json;

static_assert(check_embedder<openai_embedder>(), "openai_embedder satisfies the skills Embedder concept");
static_assert(Embedder<openai_embedder>);
static_assert(BatchEmbedder<openai_embedder>, "openai_embedder embeds in batches");

namespace {

const std::string path = "/v1/embeddings";

OpenAIEmbedderOptions options_for(const loopback_server& server) {
  OpenAIEmbedderOptions o;
  o.base_url = server.base_url();
  o.model = "test-embedder";
  o.api_key_env = "BIMANUAL_MODEL_TEST_EMBEDDER_KEY_NEVER_SET";
  o.retry.base = 1ms;
  o.retry.cap = 2ms;
  o.jitter_seed = 5;
  o.total_timeout = 5000ms;
  return o;
}

/// Answers each request with the vector {k, k} for an input "t<k>" ({-1, -1} for any other text),
/// listing the vectors in reverse order with their indices.
ScriptedResponse reversed_answer(const RecordedRequest& req) {
  const json inputs = req.json()["input"];
  std::vector<std::vector<float>> vectors;
  std::vector<int> indices;
  for (int i = static_cast<int>(inputs.size()) - 1; i >= 0; --i) {
    const std::string text = inputs[static_cast<std::size_t>(i)].get<std::string>();
    const bool numbered = text.size() > 1 && text[0] == 't' && text.find_first_not_of("0123456789", 1) == std::string::npos;
    const float k = numbered ? std::stof(text.substr(1)) : -1.0f;
    vectors.push_back({k, k});
    indices.push_back(i);
  }
  ScriptedResponse r;
  r.body = embeddings_body(vectors, indices, static_cast<std::int64_t>(inputs.size()));
  return r;
}

} // namespace

TEST_CASE("embeddings are sent in batches and reordered by index") {
  loopback_server server;
  server.respond_with(path, reversed_answer);
  auto o = options_for(server);
  o.batch_size = 2;
  const openai_embedder embedder(o);
  const std::vector<std::string> texts{"t0", "t1", "t2", "t3", "t4"};
  const auto vectors = embedder.embed_batch(texts);
  REQUIRE(vectors.size() == 5);
  for (std::size_t k = 0; k < vectors.size(); ++k)
    CHECK(vectors[k] == std::vector<float>{static_cast<float>(k), static_cast<float>(k)});
  const auto reqs = server.requests();
  REQUIRE(reqs.size() == 3);
  CHECK(reqs[0].json()["input"] == json::array({"t0", "t1"}));
  CHECK(reqs[1].json()["input"] == json::array({"t2", "t3"}));
  CHECK(reqs[2].json()["input"] == json::array({"t4"}));
  CHECK(reqs[0].json()["model"] == "test-embedder");
  CHECK_FALSE(reqs[0].json().contains("dimensions"));
  CHECK(embedder.usage().prompt_tokens == 5);
  CHECK(embedder.requests_sent() == 3);
  CHECK(embedder.dimension() == 2);
  CHECK(server.request_count() == 3);
}

TEST_CASE("one text embeds through the same endpoint") {
  loopback_server server;
  server.respond_with(path, reversed_answer);
  const openai_embedder embedder(options_for(server));
  CHECK(embedder.embed("t7") == std::vector<float>{7, 7});
  CHECK(embedder.embeddings_url() == server.base_url() + "/embeddings");
}

TEST_CASE("an empty batch sends nothing") {
  loopback_server server;
  const openai_embedder embedder(options_for(server));
  CHECK(embedder.embed_batch({}).empty());
  CHECK(server.request_count() == 0);
}

TEST_CASE("configured dimensions are sent and every vector is checked against them") {
  loopback_server server;
  server.respond_with(path, reversed_answer);
  auto o = options_for(server);
  o.dimensions = 3;
  const openai_embedder embedder(o);
  CHECK(embedder.dimension() == 3);
  CHECK(server.request_count() == 0);
  try {
    (void)embedder.embed("t1");
    FAIL("a 2-number vector was accepted as 3-dimensional");
  } catch (const http_error& e) {
    CHECK(e.failure() == HttpFailure::invalid_response);
    CHECK(std::string(e.what()).find("expected vectors of 3 numbers, got 2") != std::string::npos);
  }
  CHECK(server.requests().at(0).json()["dimensions"] == 3);
}

TEST_CASE("an unknown dimension is learned from one request") {
  loopback_server server;
  server.respond_with(path, reversed_answer);
  const openai_embedder embedder(options_for(server));
  CHECK(embedder.dimension() == 2);
  CHECK(embedder.dimension() == 2);
  CHECK(server.request_count() == 1);
  CHECK(server.requests().at(0).json()["input"].size() == 1);
}

TEST_CASE("a vector length that changes between batches is an error") {
  loopback_server server;
  ScriptedResponse first, second;
  first.body = embeddings_body({{1, 2}}, {0});
  second.body = embeddings_body({{1, 2, 3}}, {0});
  server.script(path, first);
  server.script(path, second);
  auto o = options_for(server);
  o.batch_size = 1;
  const openai_embedder embedder(o);
  const std::vector<std::string> texts{"a", "b"};
  CHECK_THROWS_AS((void)embedder.embed_batch(texts), http_error);
}

TEST_CASE("embedding failures are retried and then raised as http errors") {
  loopback_server server;
  server.script(path, failure(503, "loading model"));
  server.respond_with(path, reversed_answer);
  const openai_embedder embedder(options_for(server));
  CHECK(embedder.embed("t3") == std::vector<float>{3, 3});
  CHECK(embedder.requests_sent() == 2);

  loopback_server other;
  other.script(path, failure(404, "model \"nomic\" not found", "not_found_error"));
  const openai_embedder missing(options_for(other));
  try {
    (void)missing.embed("x");
    FAIL("no error for a 404");
  } catch (const http_error& e) {
    CHECK(e.status() == 404);
    CHECK(e.server_message() == "model \"nomic\" not found");
    CHECK(e.attempts() == 1);
  }
}

TEST_CASE("embedder settings it cannot use are rejected") {
  OpenAIEmbedderOptions o;
  o.api_key_env.clear();
  o.batch_size = 0;
  CHECK_THROWS_AS(openai_embedder{o}, error);
  o.batch_size = 8;
  o.dimensions = 0;
  CHECK_THROWS_AS(openai_embedder{o}, error);
}
