#pragma once
/// @file
/// The OpenAI wire format as pure functions: chat-completion and embeddings request bodies,
/// and readers for their answers that never trust them (every rejection names the JSON path).
/// The libcurl client uses these; so can a user's own transport.

#include <bimanual/io/detail/reader.hpp>
#include <bimanual/model/concepts.hpp>
#include <bimanual/model/data_url.hpp>
#include <bimanual/model/error.hpp>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace bimanual::openai_wire {

/// The request field that carries the token limit.
enum class MaxTokensField : unsigned char {
  max_tokens,            ///< `max_tokens`: llama.cpp, vLLM, Ollama and OpenAI's chat models
  max_completion_tokens, ///< `max_completion_tokens`: what OpenAI's reasoning models require
};

/// How a chat request becomes a body.
struct ChatBodyOptions {
  std::string model;                                              ///< the `model` field
  StructuredOutput structured = StructuredOutput::json_schema;    ///< how a request's schema is sent
  MaxTokensField max_tokens_field = MaxTokensField::max_tokens;   ///< the token-limit field's name
  bool schema_in_prompt = true; ///< with json_object, append the schema to the last user message
  nlohmann::json extra_body = nlohmann::json::object(); ///< fields merged into the body last (e.g. llama.cpp's `cache_prompt`)
};

/// A message as the wire carries it: one text part becomes a plain string `content` (which every
/// server accepts), anything else an array of `text` and `image_url` parts.
[[nodiscard]] inline nlohmann::json message_json(const Message& m) {
  nlohmann::json out = {{"role", std::string(to_string(m.role))}};
  if (m.content.empty()) {
    out["content"] = "";
  } else if (m.content.size() == 1 && m.content.front().kind == ContentPart::Kind::text) {
    out["content"] = m.content.front().text;
  } else {
    nlohmann::json parts = nlohmann::json::array();
    for (const ContentPart& p : m.content) {
      if (p.kind == ContentPart::Kind::text) {
        parts.push_back({{"type", "text"}, {"text", p.text}});
      } else {
        nlohmann::json image = {{"url", p.image_url}};
        if (p.detail != ImageDetail::automatic) image["detail"] = std::string(to_string(p.detail));
        parts.push_back({{"type", "image_url"}, {"image_url", std::move(image)}});
      }
    }
    out["content"] = std::move(parts);
  }
  return out;
}

/// The instruction that carries a schema in the prompt when the server cannot enforce it.
[[nodiscard]] inline std::string schema_instruction(const ResponseSchema& s) {
  return "Answer with one JSON object and nothing else. It must conform to this JSON Schema (\"" + s.name +
         "\"):\n" + s.schema.dump();
}

/// The `response_format` for a schema sent in mode `mode` (null for `none`).
[[nodiscard]] inline nlohmann::json response_format_json(const ResponseSchema& s, StructuredOutput mode) {
  switch (mode) {
    case StructuredOutput::json_schema:
      return {{"type", "json_schema"},
              {"json_schema", {{"name", s.name}, {"schema", s.schema}, {"strict", s.strict}}}};
    case StructuredOutput::json_object: return {{"type", "json_object"}};
    case StructuredOutput::none: break;
  }
  return nullptr;
}

/// The body of POST /chat/completions for `r`.
[[nodiscard]] inline nlohmann::json chat_body(const ChatRequest& r, const ChatBodyOptions& o) {
  nlohmann::json body = nlohmann::json::object();
  body["model"] = o.model;
  nlohmann::json messages = nlohmann::json::array();
  const bool hint = r.schema && o.structured == StructuredOutput::json_object && o.schema_in_prompt;
  std::size_t last_user = r.messages.size();
  for (std::size_t i = 0; i < r.messages.size(); ++i)
    if (r.messages[i].role == Role::user) last_user = i;
  for (std::size_t i = 0; i < r.messages.size(); ++i) {
    if (hint && i == last_user) {
      Message m = r.messages[i];
      m.content.push_back(ContentPart::of_text("\n\n" + schema_instruction(*r.schema)));
      messages.push_back(message_json(m));
    } else {
      messages.push_back(message_json(r.messages[i]));
    }
  }
  if (hint && last_user == r.messages.size()) messages.push_back(message_json(Message::user(schema_instruction(*r.schema))));
  body["messages"] = std::move(messages);
  if (r.schema && o.structured != StructuredOutput::none) body["response_format"] = response_format_json(*r.schema, o.structured);
  if (r.temperature) body["temperature"] = *r.temperature;
  if (r.seed) body["seed"] = *r.seed;
  if (r.max_tokens)
    body[o.max_tokens_field == MaxTokensField::max_tokens ? "max_tokens" : "max_completion_tokens"] = *r.max_tokens;
  if (o.extra_body.is_object())
    for (auto it = o.extra_body.begin(); it != o.extra_body.end(); ++it) body[it.key()] = it.value();
  return body;
}

namespace detail {

/// `s` in lower case (ASCII).
[[nodiscard]] inline std::string ascii_lower(std::string_view s) {
  std::string out(s);
  for (char& c : out)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return out;
}

/// An optional non-negative integer field of `n` (absent or null: 0).
[[nodiscard]] inline std::int64_t count_field(const io::detail::node& n, std::string_view key) {
  const auto f = n.find(key);
  if (!f) return 0;
  const std::int64_t v = f->integer();
  if (v < 0) f->fail("a count of at least 0");
  return v;
}

} // namespace detail

/// True when a failed chat call says the server does not take `response_format` `json_schema`
/// (HTTP 400 or 422 whose message or body names `response_format` or `json_schema`). A message
/// about an invalid schema ("invalid schema", code `invalid_json_schema`) is the caller's schema
/// at fault, not the server's support, and does not count.
[[nodiscard]] inline bool rejects_json_schema(int status, const ServerError& e, std::string_view body) {
  if (status != 400 && status != 422) return false;
  const std::string text = detail::ascii_lower(e.message) + "\n" + detail::ascii_lower(body);
  if (e.code == "invalid_json_schema" || text.find("invalid schema") != std::string::npos) return false;
  return text.find("response_format") != std::string::npos || text.find("json_schema") != std::string::npos ||
         text.find("response format") != std::string::npos;
}

/// What a chat completion says.
struct ChatCompletion {
  std::string text;          ///< the first choice's content (text parts joined)
  std::string finish_reason; ///< why it stopped (empty when the server sent null)
  std::string refusal;       ///< the refusal text, if any
  Usage usage;               ///< token counts
  std::string model;         ///< the model named by the server
  std::string id;            ///< the completion's id
};

/// Reads a chat-completion body; `source` labels it in errors ("<response from URL>").
/// A body without choices or message is a `parse_error` naming the JSON path. Cached tokens come
/// from `usage.prompt_tokens_details.cached_tokens`, else llama.cpp's `timings.cache_n`.
[[nodiscard]] inline ChatCompletion parse_chat_completion(std::string_view body, const std::string& source) {
  using io::detail::node;
  const nlohmann::json j = io::detail::parse_json(body, source);
  const node root(j, "$", source);
  root.require_object();
  ChatCompletion c;
  if (auto m = root.find("model"); m && m->json().is_string()) c.model = m->string();
  if (auto id = root.find("id"); id && id->json().is_string()) c.id = id->string();
  const node choices = root.at("choices");
  if (choices.size() == 0) choices.fail("a non-empty array of choices", "an empty array");
  std::size_t pick = 0;
  for (std::size_t i = 0; i < choices.size(); ++i) {
    const auto idx = choices[i].require_object().find("index");
    if (idx && idx->json().is_number_integer() && idx->json().get<std::int64_t>() == 0) {
      pick = i;
      break;
    }
  }
  const node choice = choices[pick];
  const node message = choice.at("message").require_object();
  if (auto content = message.find("content")) {
    if (content->json().is_string()) {
      c.text = content->string();
    } else if (content->json().is_array()) {
      content->each([&](const node& part) {
        if (auto t = part.find("text")) c.text += t->string();
      });
    } else {
      content->fail("a string, an array of parts or null");
    }
  }
  if (auto refusal = message.find("refusal")) c.refusal = refusal->string();
  if (auto fr = choice.find("finish_reason")) c.finish_reason = fr->string();
  if (auto usage = root.find("usage")) {
    usage->require_object();
    c.usage.prompt_tokens = detail::count_field(*usage, "prompt_tokens");
    c.usage.completion_tokens = detail::count_field(*usage, "completion_tokens");
    c.usage.total_tokens = detail::count_field(*usage, "total_tokens");
    if (!usage->has("total_tokens")) c.usage.total_tokens = c.usage.prompt_tokens + c.usage.completion_tokens;
    if (auto details = usage->find("prompt_tokens_details"); details && details->has("cached_tokens"))
      c.usage.cached_tokens = detail::count_field(*details, "cached_tokens");
    else if (auto timings = root.find("timings"); timings && timings->has("cache_n"))
      c.usage.cached_tokens = detail::count_field(*timings, "cache_n");
  } else if (auto timings = root.find("timings"); timings && timings->has("cache_n")) {
    c.usage.cached_tokens = detail::count_field(*timings, "cache_n");
  }
  return c;
}

/// The body of POST /embeddings for `inputs`; `dimensions` is sent when given (OpenAI's
/// text-embedding-3 models shorten their vectors to it).
[[nodiscard]] inline nlohmann::json embeddings_body(std::string_view model, std::span<const std::string> inputs,
                                                    std::optional<std::size_t> dimensions = std::nullopt,
                                                    const nlohmann::json& extra_body = nlohmann::json::object()) {
  nlohmann::json body = {{"model", std::string(model)}, {"input", nlohmann::json::array()}};
  for (const std::string& s : inputs) body["input"].push_back(s);
  if (dimensions) body["dimensions"] = *dimensions;
  if (extra_body.is_object())
    for (auto it = extra_body.begin(); it != extra_body.end(); ++it) body[it.key()] = it.value();
  return body;
}

/// What an embeddings answer says, its vectors in the order of the inputs.
struct Embeddings {
  std::vector<std::vector<float>> vectors; ///< one vector per input, reordered by `index`
  Usage usage;                             ///< token counts (prompt and total)
  std::string model;                       ///< the model named by the server
};

/// Reads an embeddings body for `expected` inputs: every index in [0, expected) exactly once, all
/// vectors of one non-zero length of finite numbers (float arrays, or base64 of little-endian
/// float32). Anything else is a `parse_error` naming the JSON path.
[[nodiscard]] inline Embeddings parse_embeddings(std::string_view body, const std::string& source, std::size_t expected) {
  using io::detail::node;
  const nlohmann::json j = io::detail::parse_json(body, source);
  const node root(j, "$", source);
  root.require_object();
  Embeddings out;
  if (auto m = root.find("model"); m && m->json().is_string()) out.model = m->string();
  const node data = root.at("data");
  if (data.size() != expected)
    data.fail("an array of " + std::to_string(expected) + " embeddings", "an array of " + std::to_string(data.size()));
  out.vectors.assign(expected, {});
  std::vector<bool> seen(expected, false);
  std::size_t dim = 0;
  for (std::size_t i = 0; i < expected; ++i) {
    const node item = data[i].require_object();
    std::size_t index = i;
    if (auto idx = item.find("index")) {
      const std::int64_t v = idx->integer();
      if (v < 0 || static_cast<std::size_t>(v) >= expected)
        idx->fail("an index in [0, " + std::to_string(expected) + ")");
      index = static_cast<std::size_t>(v);
      if (seen[index]) idx->fail("an index not given before", "the index " + std::to_string(index) + " again");
    }
    seen[index] = true;
    const node emb = item.at("embedding");
    std::vector<float>& vec = out.vectors[index];
    if (emb.json().is_string()) {
      const auto bytes = base64_decode(emb.string());
      if (!bytes || bytes->size() % 4 != 0) emb.fail("base64 of little-endian float32 values");
      vec.resize(bytes->size() / 4);
      for (std::size_t k = 0; k < vec.size(); ++k) {
        std::uint32_t u = 0;
        for (int b = 3; b >= 0; --b) u = (u << 8) | static_cast<unsigned char>((*bytes)[k * 4 + static_cast<std::size_t>(b)]);
        float f = 0;
        std::memcpy(&f, &u, sizeof f);
        vec[k] = f;
      }
    } else {
      const nlohmann::json& arr = emb.require_array().json();
      vec.reserve(arr.size());
      for (std::size_t k = 0; k < arr.size(); ++k) {
        const nlohmann::json& x = arr[k];
        if (!x.is_number()) emb[k].fail("a number");
        vec.push_back(static_cast<float>(x.get<double>()));
      }
    }
    for (std::size_t k = 0; k < vec.size(); ++k)
      if (!std::isfinite(vec[k])) emb.fail("finite numbers", "a value out of range at position " + std::to_string(k));
    if (vec.empty()) emb.fail("a non-empty vector");
    if (dim == 0) dim = vec.size();
    if (vec.size() != dim)
      emb.fail("a vector of " + std::to_string(dim) + " numbers like the others", "one of " + std::to_string(vec.size()));
  }
  if (auto usage = root.find("usage")) {
    usage->require_object();
    out.usage.prompt_tokens = detail::count_field(*usage, "prompt_tokens");
    out.usage.total_tokens = detail::count_field(*usage, "total_tokens");
  }
  return out;
}

} // namespace bimanual::openai_wire
