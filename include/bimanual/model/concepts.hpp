#pragma once
/// @file
/// The model plug: chat request and response types and the `ModelClient` concept. (The
/// `Embedder` concepts live in skills/embedder.hpp; `openai_embedder` satisfies them.)

#include <nlohmann/json.hpp>

#include <chrono>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace bimanual {

/// Who speaks a chat message.
enum class Role : unsigned char {
  system,    ///< instructions from the application
  developer, ///< OpenAI's newer name for application instructions (sent as is)
  user,      ///< the request
  assistant, ///< an earlier answer of the model
};

/// The role's name on the wire ("system", "developer", "user", "assistant").
[[nodiscard]] constexpr std::string_view to_string(Role r) noexcept {
  switch (r) {
    case Role::system: return "system";
    case Role::developer: return "developer";
    case Role::user: return "user";
    case Role::assistant: return "assistant";
  }
  return "user";
}

/// The role named `name`, or nothing.
[[nodiscard]] constexpr std::optional<Role> parse_role(std::string_view name) noexcept {
  for (Role r : {Role::system, Role::developer, Role::user, Role::assistant})
    if (to_string(r) == name) return r;
  return std::nullopt;
}

/// How much detail a vision model spends on an image.
enum class ImageDetail : unsigned char {
  automatic, ///< the server decides (nothing is sent)
  low,       ///< "low"
  high,      ///< "high"
};

/// The detail's name on the wire ("auto", "low", "high").
[[nodiscard]] constexpr std::string_view to_string(ImageDetail d) noexcept {
  switch (d) {
    case ImageDetail::automatic: return "auto";
    case ImageDetail::low: return "low";
    case ImageDetail::high: return "high";
  }
  return "auto";
}

/// The detail named `name` ("auto", "low", "high"), or nothing.
[[nodiscard]] constexpr std::optional<ImageDetail> parse_image_detail(std::string_view name) noexcept {
  for (ImageDetail d : {ImageDetail::automatic, ImageDetail::low, ImageDetail::high})
    if (to_string(d) == name) return d;
  return std::nullopt;
}

/// One part of a message: a text, or an image given by URL (usually a base64 data URL,
/// `data:image/png;base64,...`; see `model/data_url.hpp`).
struct ContentPart {
  /// What the part holds.
  enum class Kind : unsigned char { text, image };

  Kind kind = Kind::text;                      ///< text or image
  std::string text;                            ///< the text (kind text)
  std::string image_url;                       ///< the image's URL or data URL (kind image)
  ImageDetail detail = ImageDetail::automatic; ///< how closely the model looks (kind image)

  /// A text part.
  [[nodiscard]] static ContentPart of_text(std::string t) {
    ContentPart p;
    p.text = std::move(t);
    return p;
  }
  /// An image part from a URL or data URL.
  [[nodiscard]] static ContentPart of_image(std::string url, ImageDetail d = ImageDetail::automatic) {
    ContentPart p;
    p.kind = Kind::image;
    p.image_url = std::move(url);
    p.detail = d;
    return p;
  }
  friend bool operator==(const ContentPart&, const ContentPart&) = default;
};

/// One chat message: a role and its content parts.
struct Message {
  Role role = Role::user;           ///< who speaks
  std::vector<ContentPart> content; ///< text and image parts, in order

  /// A message of one text part.
  [[nodiscard]] static Message of(Role r, std::string text) {
    Message m;
    m.role = r;
    m.content.push_back(ContentPart::of_text(std::move(text)));
    return m;
  }
  /// A system message of one text part.
  [[nodiscard]] static Message system(std::string text) { return of(Role::system, std::move(text)); }
  /// A user message of one text part.
  [[nodiscard]] static Message user(std::string text) { return of(Role::user, std::move(text)); }
  /// An assistant message of one text part.
  [[nodiscard]] static Message assistant(std::string text) { return of(Role::assistant, std::move(text)); }

  /// The text parts joined without separator (images left out).
  [[nodiscard]] std::string text() const {
    std::string out;
    for (const ContentPart& p : content)
      if (p.kind == ContentPart::Kind::text) out += p.text;
    return out;
  }
  /// True when some part is an image.
  [[nodiscard]] bool has_image() const noexcept {
    for (const ContentPart& p : content)
      if (p.kind == ContentPart::Kind::image) return true;
    return false;
  }
  friend bool operator==(const Message&, const Message&) = default;
};

/// A JSON Schema the answer must follow (OpenAI structured outputs).
struct ResponseSchema {
  std::string name;      ///< the schema's name: letters, digits, '_' and '-', at most 64 characters
  nlohmann::json schema; ///< the JSON Schema of the answer (an object schema)
  bool strict = true;    ///< ask the server to enforce the schema exactly
  friend bool operator==(const ResponseSchema&, const ResponseSchema&) = default;
};

/// One chat request. The model and the transport settings belong to the client.
struct ChatRequest {
  std::vector<Message> messages;         ///< the conversation, stable parts first so prompt caches hit
  std::optional<ResponseSchema> schema;  ///< the answer's JSON Schema, if the answer is structured
  std::optional<double> temperature;     ///< sampling temperature (server default when absent)
  std::optional<std::int64_t> seed;      ///< sampling seed, for servers that honour it
  std::optional<std::int32_t> max_tokens; ///< the longest answer in tokens
  friend bool operator==(const ChatRequest&, const ChatRequest&) = default;
};

/// Token counts of one call, as the server reports them (0 where it reports nothing).
struct Usage {
  std::int64_t prompt_tokens = 0;     ///< tokens read
  std::int64_t completion_tokens = 0; ///< tokens written
  std::int64_t total_tokens = 0;      ///< prompt + completion
  std::int64_t cached_tokens = 0;     ///< prompt tokens served from the server's prompt cache

  /// Adds another call's counts.
  Usage& operator+=(const Usage& o) noexcept {
    prompt_tokens += o.prompt_tokens;
    completion_tokens += o.completion_tokens;
    total_tokens += o.total_tokens;
    cached_tokens += o.cached_tokens;
    return *this;
  }
  friend bool operator==(const Usage&, const Usage&) = default;
};

/// Which `response_format` a call sent on its last attempt.
enum class StructuredOutput : unsigned char {
  none,        ///< no schema was asked for
  json_schema, ///< `{type: json_schema}`: the server was asked to enforce the schema
  json_object, ///< `{type: json_object}`: the fallback for servers without json_schema; the schema is only in the prompt
};

/// The mode's name ("none", "json_schema", "json_object").
[[nodiscard]] constexpr std::string_view to_string(StructuredOutput s) noexcept {
  switch (s) {
    case StructuredOutput::none: return "none";
    case StructuredOutput::json_schema: return "json_schema";
    case StructuredOutput::json_object: return "json_object";
  }
  return "none";
}

/// The mode named `name`, or nothing.
[[nodiscard]] constexpr std::optional<StructuredOutput> parse_structured_output(std::string_view name) noexcept {
  for (StructuredOutput s : {StructuredOutput::none, StructuredOutput::json_schema, StructuredOutput::json_object})
    if (to_string(s) == name) return s;
  return std::nullopt;
}

/// One chat answer plus what it cost to get it.
struct ChatResponse {
  std::string text;          ///< the answer's text (empty when the model refused or wrote nothing)
  std::string finish_reason; ///< why the model stopped: "stop", "length", "content_filter", ... as sent
  std::string refusal;       ///< the model's refusal text, when it refused (structured outputs)
  Usage usage;               ///< token counts
  std::string model;         ///< the model the server says answered
  std::string id;            ///< the server's id of the completion

  int attempts = 1;                                ///< HTTP requests sent for this answer, the first included
  std::chrono::microseconds latency{0};            ///< from the first request to the answer, waits included
  std::vector<std::chrono::milliseconds> retry_waits; ///< the wait before each retry, in order
  StructuredOutput structured = StructuredOutput::none; ///< the response_format the answer was asked with

  /// True when the answer was cut by the token limit (`finish_reason` "length"): it may be incomplete.
  [[nodiscard]] bool cut_by_length() const noexcept { return finish_reason == "length"; }
  /// True when the model refused to answer.
  [[nodiscard]] bool refused() const noexcept { return !refusal.empty(); }
  friend bool operator==(const ChatResponse&, const ChatResponse&) = default;
};

namespace model_detail {

/// `T` has `chat(const ChatRequest&)` returning something convertible to `ChatResponse`.
template <class T>
concept has_chat = requires(T& client, const ChatRequest& request) {
  { client.chat(request) } -> std::convertible_to<ChatResponse>;
};

} // namespace model_detail

/// A chat model gateway: `ChatResponse chat(const ChatRequest&)`. Failures it cannot answer
/// through (transport, HTTP status, exhausted retries) are exceptions; an answer cut short or
/// refused is a value (`cut_by_length()`, `refused()`).
template <class T>
concept ModelClient = model_detail::has_chat<T>;

/// Compile-time check with a message that names what `T` lacks; use at entry points.
template <class T>
constexpr bool require_model_client() noexcept {
  static_assert(model_detail::has_chat<T>,
                "a ModelClient needs a member `ChatResponse chat(const ChatRequest&)` (callable on a non-const "
                "object, returning something convertible to bimanual::ChatResponse)");
  return model_detail::has_chat<T>;
}

} // namespace bimanual
