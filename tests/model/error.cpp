#include <bimanual/model/error.hpp>

#include <doctest/doctest.h>

#include <string>

using namespace bimanual;
using namespace std::chrono_literals;

TEST_CASE("the nested OpenAI error envelope gives message, type, code and param") {
  const ServerError e = parse_server_error(
      R"({"error": {"message": "Incorrect API key provided.", "type": "invalid_request_error",
                    "param": null, "code": "invalid_api_key"}})");
  CHECK(e.message == "Incorrect API key provided.");
  CHECK(e.type == "invalid_request_error");
  CHECK(e.code == "invalid_api_key");
  CHECK(e.param.empty());
}

TEST_CASE("llama.cpp's envelope with a numeric code keeps the number as text") {
  const ServerError e = parse_server_error(
      R"({"error": {"code": 400, "message": "Either \"json_schema\" or \"grammar\" can be specified, but not both", "type": "invalid_request_error"}})");
  CHECK(e.code == "400");
  CHECK(e.type == "invalid_request_error");
  CHECK(e.message.find("json_schema") != std::string::npos);
}

TEST_CASE("a flat error string is the message") {
  const ServerError e = parse_server_error(R"({"error": "model 'llama9' not found"})");
  CHECK(e.message == "model 'llama9' not found");
  CHECK(e.code.empty());
}

TEST_CASE("vLLM's flat envelope reads message, type and code from the top level") {
  const ServerError e = parse_server_error(
      R"({"object": "error", "message": "max_tokens is too large", "type": "BadRequestError", "param": null, "code": 400})");
  CHECK(e.message == "max_tokens is too large");
  CHECK(e.type == "BadRequestError");
  CHECK(e.code == "400");
}

TEST_CASE("a FastAPI detail string or list of validation errors is the message") {
  CHECK(parse_server_error(R"({"detail": "Not authenticated"})").message == "Not authenticated");
  const ServerError e = parse_server_error(
      R"({"detail": [{"loc": ["body", "messages"], "msg": "field required", "type": "missing"},
                     {"loc": ["body", "model"], "msg": "str type expected"}]})");
  CHECK(e.message.find("field required") != std::string::npos);
  CHECK(e.message.find("str type expected") != std::string::npos);
  CHECK(e.message.find("; ") != std::string::npos);
}

TEST_CASE("a body that is not JSON becomes a squeezed excerpt") {
  const ServerError e = parse_server_error("<html>\n  <body>502   Bad Gateway</body>\n</html>");
  CHECK(e.message == "<html> <body>502 Bad Gateway</body> </html>");
  const std::string big(5000, 'x');
  CHECK(parse_server_error(big).message.size() <= max_server_message + 3);
}

TEST_CASE("an http_error names the endpoint, status, code, message, wait and attempts") {
  HttpErrorInfo i;
  i.failure = HttpFailure::status;
  i.status = 429;
  i.url = "https://api.example.com/v1/chat/completions";
  i.server_message = "Rate limit reached";
  i.code = "rate_limit_exceeded";
  i.retry_after = 1500ms;
  i.attempts = 4;
  i.retryable = true;
  i.request_id = "req_123";
  const http_error e(i);
  const std::string what = e.what();
  CHECK(what.find("https://api.example.com/v1/chat/completions") == 0);
  CHECK(what.find("HTTP 429 (rate_limit_exceeded): Rate limit reached") != std::string::npos);
  CHECK(what.find("1500 ms") != std::string::npos);
  CHECK(what.find("4 attempts") != std::string::npos);
  CHECK(what.find("req_123") != std::string::npos);
  CHECK(e.status() == 429);
  CHECK(e.retry_after() == 1500ms);
  CHECK(e.retryable());
  CHECK(e.info() == i);
}

TEST_CASE("a transport http_error says what kind of failure and what the transport said") {
  HttpErrorInfo i;
  i.failure = HttpFailure::timeout;
  i.url = "http://127.0.0.1:9/v1/chat/completions";
  i.transport_message = "Operation timed out after 300 milliseconds";
  const http_error e(i);
  const std::string what = e.what();
  CHECK(what.find("timeout: Operation timed out after 300 milliseconds") != std::string::npos);
  CHECK(what.find("(1 attempt)") != std::string::npos);
  CHECK(e.status() == 0);
  CHECK(e.server_message().empty());
}

TEST_CASE("failure names round-trip") {
  for (HttpFailure f : {HttpFailure::status, HttpFailure::connect, HttpFailure::timeout, HttpFailure::truncated,
                        HttpFailure::transport, HttpFailure::invalid_response})
    CHECK(parse_http_failure(to_string(f)) == f);
  CHECK_FALSE(parse_http_failure("nope").has_value());
}

TEST_CASE("a replay miss is a bimanual error naming the cassette and the key") {
  const replay_miss m("session.json", "fnv1a64:0011223344556677", "no recorded answer");
  CHECK(std::string(m.what()) == "session.json: no recorded answer");
  CHECK(m.key() == "fnv1a64:0011223344556677");
  const error& base = m;
  CHECK(std::string(base.what()).find("session.json") == 0);
}
