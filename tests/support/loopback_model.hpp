#pragma once
/// @file
/// A loopback OpenAI-compatible model for tests: decoding a chat-completions body back into a
/// `ChatRequest`, serving any fixture `ModelClient` from a `loopback_server`, and a URL whose port
/// refuses connections.

#include <bimanual/model/concepts.hpp>

#include "support/loopback_server.hpp"

#include <nlohmann/json.hpp>

#include <doctest/doctest.h>

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <exception>
#include <memory>
#include <mutex>
#include <string>

namespace bimanual::test {

/// The `ChatRequest` an OpenAI chat-completions body carries: its messages' text parts and its
/// `response_format` schema name (what a fixture model reads).
[[nodiscard]] inline ChatRequest chat_request_from_wire(const nlohmann::json& body) {
  ChatRequest r;
  for (const nlohmann::json& m : body.at("messages")) {
    Message msg;
    msg.role = parse_role(m.at("role").get<std::string>()).value_or(Role::user);
    const nlohmann::json& c = m.at("content");
    if (c.is_string()) {
      msg.content.push_back(ContentPart::of_text(c.get<std::string>()));
    } else {
      for (const nlohmann::json& part : c)
        if (part.value("type", "") == "text") msg.content.push_back(ContentPart::of_text(part.at("text").get<std::string>()));
    }
    r.messages.push_back(std::move(msg));
  }
  if (body.contains("response_format") && body["response_format"].value("type", "") == "json_schema") {
    const nlohmann::json& s = body["response_format"]["json_schema"];
    r.schema = ResponseSchema{s.at("name").get<std::string>(), s.value("schema", nlohmann::json::object()),
                              s.value("strict", true)};
  }
  return r;
}

/// The wire body of `a` as a server sends it; half its prompt tokens are reported as cached.
[[nodiscard]] inline ScriptedResponse chat_answer(const ChatResponse& a) {
  ChatBody b;
  b.content = a.text;
  b.finish_reason = a.finish_reason;
  b.prompt_tokens = a.usage.prompt_tokens;
  b.completion_tokens = a.usage.completion_tokens;
  b.cached_tokens = a.usage.prompt_tokens / 2;
  return ok(b);
}

/// Answers `/v1/chat/completions` of `server` from `model` (any fixture `ModelClient`, shared with the caller
/// and called under one lock). Half the prompt tokens are reported as cached. A model that throws gets a 400
/// answer carrying its message, so the client reports why instead of retrying.
template <class Model>
void serve_fixture_model(loopback_server& server, std::shared_ptr<Model> model) {
  static_assert(require_model_client<Model>());
  auto lock = std::make_shared<std::mutex>();
  server.respond_with("/v1/chat/completions", [model, lock](const RecordedRequest& req) {
    try {
      const ChatRequest r = chat_request_from_wire(req.json());
      std::lock_guard<std::mutex> guard(*lock);
      return chat_answer(model->chat(r));
    } catch (const std::exception& e) {
      return failure(400, e.what(), "invalid_request_error");
    }
  });
}

/// The base URL of a port on 127.0.0.1 that was just free (bound, read, closed): connections are refused.
inline std::string refused_url() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  REQUIRE(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0);
  socklen_t len = sizeof addr;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  const int port = ntohs(addr.sin_port);
  ::close(fd);
  return "http://127.0.0.1:" + std::to_string(port) + "/v1";
}

} // namespace bimanual::test
