#include <bimanual/model/openai_wire.hpp>

#include <doctest/doctest.h>

#include <cstring>
#include <string>
#include <vector>

using namespace bimanual;
using namespace bimanual::openai_wire;
using nlohmann::json;

namespace {

ChatRequest full_request() {
  ChatRequest r;
  r.messages.push_back(Message::system("You plan two-handed tasks."));
  Message user;
  user.role = Role::user;
  user.content.push_back(ContentPart::of_text("Which point is the handle?"));
  user.content.push_back(ContentPart::of_image("data:image/png;base64,iVBORw==", ImageDetail::high));
  r.messages.push_back(user);
  r.schema = ResponseSchema{"point_choice", json{{"type", "object"}, {"properties", {{"id", {{"type", "integer"}}}}}}, true};
  r.temperature = 0.25;
  r.seed = 7;
  r.max_tokens = 300;
  return r;
}

std::string source() { return "<response>"; }

} // namespace

TEST_CASE("a chat body carries model, messages, response_format json_schema and sampling fields") {
  ChatBodyOptions o;
  o.model = "gpt-4.1";
  const json b = chat_body(full_request(), o);
  CHECK(b["model"] == "gpt-4.1");
  CHECK(b["messages"][0] == json{{"role", "system"}, {"content", "You plan two-handed tasks."}});
  const json& parts = b["messages"][1]["content"];
  REQUIRE(parts.is_array());
  CHECK(parts[0] == json{{"type", "text"}, {"text", "Which point is the handle?"}});
  CHECK(parts[1] == json{{"type", "image_url"}, {"image_url", {{"url", "data:image/png;base64,iVBORw=="}, {"detail", "high"}}}});
  CHECK(b["response_format"]["type"] == "json_schema");
  CHECK(b["response_format"]["json_schema"]["name"] == "point_choice");
  CHECK(b["response_format"]["json_schema"]["strict"] == true);
  CHECK(b["response_format"]["json_schema"]["schema"]["type"] == "object");
  CHECK(b["temperature"] == 0.25);
  CHECK(b["seed"] == 7);
  CHECK(b["max_tokens"] == 300);
  CHECK_FALSE(b.contains("max_completion_tokens"));
}

TEST_CASE("absent parameters are left out of the body") {
  ChatRequest r;
  r.messages.push_back(Message::user("hi"));
  ChatBodyOptions o;
  o.model = "m";
  const json b = chat_body(r, o);
  CHECK(b.size() == 2);
  CHECK(b.contains("model"));
  CHECK(b.contains("messages"));
}

TEST_CASE("an automatic image detail is not sent") {
  Message m;
  m.content.push_back(ContentPart::of_image("https://example.com/a.png"));
  const json j = message_json(m);
  CHECK(j["content"][0]["image_url"] == json{{"url", "https://example.com/a.png"}});
}

TEST_CASE("the json_object fallback sends no schema field but puts the schema in the last user message") {
  ChatBodyOptions o;
  o.model = "m";
  o.structured = StructuredOutput::json_object;
  const json b = chat_body(full_request(), o);
  CHECK(b["response_format"] == json{{"type", "json_object"}});
  const json& parts = b["messages"][1]["content"];
  REQUIRE(parts.size() == 3);
  const std::string hint = parts[2]["text"].get<std::string>();
  CHECK(hint.find("JSON Schema") != std::string::npos);
  CHECK(hint.find("point_choice") != std::string::npos);
  CHECK(hint.find("\"integer\"") != std::string::npos);
  CHECK(b["messages"][0]["content"] == "You plan two-handed tasks.");

  o.schema_in_prompt = false;
  CHECK(chat_body(full_request(), o)["messages"][1]["content"].size() == 2);
}

TEST_CASE("max_completion_tokens and extra body fields are honoured") {
  ChatBodyOptions o;
  o.model = "o3";
  o.max_tokens_field = MaxTokensField::max_completion_tokens;
  o.extra_body = {{"cache_prompt", true}, {"seed", 99}};
  const json b = chat_body(full_request(), o);
  CHECK(b["max_completion_tokens"] == 300);
  CHECK_FALSE(b.contains("max_tokens"));
  CHECK(b["cache_prompt"] == true);
  CHECK(b["seed"] == 99);
}

TEST_CASE("a server that names response_format or json_schema in a 400 rejects json_schema") {
  CHECK(rejects_json_schema(400, ServerError{"response_format type json_schema is not supported", "", "", ""}, ""));
  CHECK(rejects_json_schema(400, ServerError{"Either \"json_schema\" or \"grammar\" can be specified", "", "", ""}, ""));
  CHECK(rejects_json_schema(422, ServerError{"", "", "", ""}, R"({"detail":[{"loc":["body","response_format"]}]})"));
  CHECK_FALSE(rejects_json_schema(401, ServerError{"response_format", "", "", ""}, ""));
  CHECK_FALSE(rejects_json_schema(400, ServerError{"max_tokens is too large", "", "", ""}, ""));
  CHECK_FALSE(rejects_json_schema(
      400, ServerError{"Invalid schema for response_format 'x': 'additionalProperties' is required", "", "", ""}, ""));
  CHECK_FALSE(rejects_json_schema(400, ServerError{"bad", "", "invalid_json_schema", "response_format"}, ""));
}

TEST_CASE("a chat completion gives text, finish reason, model, id and usage with cached tokens") {
  const auto c = parse_chat_completion(
      R"({"id": "chatcmpl-1", "model": "gpt-4.1-2025-04-14",
          "choices": [{"index": 0, "message": {"role": "assistant", "content": "{\"id\": 31}", "refusal": null},
                       "finish_reason": "stop"}],
          "usage": {"prompt_tokens": 1200, "completion_tokens": 20, "total_tokens": 1220,
                    "prompt_tokens_details": {"cached_tokens": 1024}}})",
      source());
  CHECK(c.text == "{\"id\": 31}");
  CHECK(c.finish_reason == "stop");
  CHECK(c.model == "gpt-4.1-2025-04-14");
  CHECK(c.id == "chatcmpl-1");
  CHECK(c.usage == Usage{1200, 20, 1220, 1024});
  CHECK(c.refusal.empty());
}

TEST_CASE("llama.cpp's timings.cache_n stands in for cached tokens") {
  const auto c = parse_chat_completion(
      R"({"choices": [{"message": {"content": "ok"}, "finish_reason": "length"}],
          "usage": {"prompt_tokens": 5, "completion_tokens": 3},
          "timings": {"cache_n": 236, "prompt_n": 1}})",
      source());
  CHECK(c.usage.cached_tokens == 236);
  CHECK(c.usage.total_tokens == 8);
  CHECK(c.finish_reason == "length");
}

TEST_CASE("content may be null, an array of parts, or come with a refusal") {
  CHECK(parse_chat_completion(R"({"choices": [{"message": {"content": null}, "finish_reason": null}]})", source()).text.empty());
  CHECK(parse_chat_completion(
            R"({"choices": [{"message": {"content": [{"type": "text", "text": "a"}, {"type": "text", "text": "b"}]}}]})",
            source())
            .text == "ab");
  const auto r = parse_chat_completion(
      R"({"choices": [{"message": {"content": null, "refusal": "I can't help with that."}, "finish_reason": "stop"}]})",
      source());
  CHECK(r.refusal == "I can't help with that.");
}

TEST_CASE("the choice with index 0 is read even when it is not first") {
  const auto c = parse_chat_completion(
      R"({"choices": [{"index": 1, "message": {"content": "second"}}, {"index": 0, "message": {"content": "first"}}]})",
      source());
  CHECK(c.text == "first");
}

TEST_CASE("a completion without choices or with bad fields is a parse error naming the path") {
  const auto fails_at = [](const std::string& body, const std::string& path) {
    try {
      (void)parse_chat_completion(body, "<response>");
    } catch (const parse_error& e) {
      CHECK(e.file() == "<response>");
      CHECK(e.json_path() == path);
      return;
    }
    FAIL("no parse_error for " << body);
  };
  fails_at(R"({"object": "chat.completion"})", "$");
  fails_at(R"({"choices": []})", "$.choices");
  fails_at(R"({"choices": [{"finish_reason": "stop"}]})", "$.choices[0]");
  fails_at(R"({"choices": [{"message": {"content": 5}}]})", "$.choices[0].message.content");
  fails_at(R"({"choices": [{"message": {"content": "x"}}], "usage": {"prompt_tokens": -1}})", "$.usage.prompt_tokens");
  fails_at("not json", "$");
}

TEST_CASE("an embeddings body lists the inputs and the dimensions when given") {
  const std::vector<std::string> in{"a", "b"};
  const json b = embeddings_body("text-embedding-3-small", in, 256);
  CHECK(b["model"] == "text-embedding-3-small");
  CHECK(b["input"] == json::array({"a", "b"}));
  CHECK(b["dimensions"] == 256);
  CHECK_FALSE(embeddings_body("m", in).contains("dimensions"));
}

TEST_CASE("embeddings are reordered by index") {
  const auto e = parse_embeddings(
      R"({"data": [{"index": 2, "embedding": [3, 3]}, {"index": 0, "embedding": [1, 1]}, {"index": 1, "embedding": [2, 2]}],
          "model": "emb", "usage": {"prompt_tokens": 6, "total_tokens": 6}})",
      source(), 3);
  REQUIRE(e.vectors.size() == 3);
  CHECK(e.vectors[0] == std::vector<float>{1, 1});
  CHECK(e.vectors[1] == std::vector<float>{2, 2});
  CHECK(e.vectors[2] == std::vector<float>{3, 3});
  CHECK(e.usage.prompt_tokens == 6);
  CHECK(e.model == "emb");
}

TEST_CASE("base64 float32 embeddings decode") {
  const float values[2] = {0.5f, -2.0f};
  std::string bytes(8, '\0');
  std::memcpy(bytes.data(), values, 8); // the test machine is little-endian like the wire
  const std::string body = R"({"data": [{"index": 0, "embedding": ")" + base64_encode(bytes) + R"("}]})";
  CHECK(parse_embeddings(body, source(), 1).vectors[0] == std::vector<float>{0.5f, -2.0f});
}

TEST_CASE("malformed embeddings are parse errors naming the path") {
  const auto fails_at = [](const std::string& body, std::size_t n, const std::string& path) {
    try {
      (void)parse_embeddings(body, "<response>", n);
    } catch (const parse_error& e) {
      CHECK(e.json_path() == path);
      return;
    }
    FAIL("no parse_error for " << body);
  };
  fails_at(R"({"data": [{"index": 0, "embedding": [1]}]})", 2, "$.data");
  fails_at(R"({"data": [{"index": 0, "embedding": [1]}, {"index": 0, "embedding": [1]}]})", 2, "$.data[1].index");
  fails_at(R"({"data": [{"index": 5, "embedding": [1]}]})", 1, "$.data[0].index");
  fails_at(R"({"data": [{"index": 0, "embedding": [1, 2]}, {"index": 1, "embedding": [1]}]})", 2, "$.data[1].embedding");
  fails_at(R"({"data": [{"index": 0, "embedding": ["x"]}]})", 1, "$.data[0].embedding[0]");
  fails_at(R"({"data": [{"index": 0, "embedding": []}]})", 1, "$.data[0].embedding");
}
