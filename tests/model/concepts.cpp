#include <bimanual/model/cassette.hpp>
#include <bimanual/model/concepts.hpp>
#include <bimanual/model/openai.hpp>

#include <doctest/doctest.h>

using namespace bimanual;

namespace {

/// The smallest user client: one member.
struct echo_client {
  ChatResponse chat(const ChatRequest& r) {
    ChatResponse out;
    out.text = r.messages.empty() ? "" : r.messages.back().text();
    return out;
  }
};

struct no_chat {
  int ask(const ChatRequest&) { return 0; }
};

struct wrong_result {
  int chat(const ChatRequest&) { return 0; }
};

struct wrong_argument {
  ChatResponse chat(int) { return {}; }
};

} // namespace

static_assert(ModelClient<openai_client>, "the shipped HTTP client is a ModelClient");
static_assert(ModelClient<replay_client>, "the replay client is a ModelClient");
static_assert(ModelClient<recording_client<replay_client&>>, "a borrowing recorder is a ModelClient");
static_assert(ModelClient<recording_client<echo_client>>, "an owning recorder is a ModelClient");
static_assert(ModelClient<echo_client>, "a minimal user type is a ModelClient");
static_assert(require_model_client<echo_client>());
static_assert(!ModelClient<no_chat>, "a type without chat() is not a ModelClient");
static_assert(!ModelClient<wrong_result>, "chat() must return a ChatResponse");
static_assert(!ModelClient<wrong_argument>, "chat() must take a ChatRequest");
static_assert(!ModelClient<const echo_client>, "a non-const chat() is not callable on a const client");

TEST_CASE("a minimal user client answers through the concept") {
  echo_client c;
  const auto ask = [](ModelClient auto& m) { return m.chat(ChatRequest{{Message::user("hi")}, {}, {}, {}, {}}).text; };
  CHECK(ask(c) == "hi");
}

TEST_CASE("roles, image details and structured modes round-trip through their names") {
  for (Role r : {Role::system, Role::developer, Role::user, Role::assistant}) CHECK(parse_role(to_string(r)) == r);
  CHECK_FALSE(parse_role("tool").has_value());
  for (ImageDetail d : {ImageDetail::automatic, ImageDetail::low, ImageDetail::high})
    CHECK(parse_image_detail(to_string(d)) == d);
  CHECK(to_string(ImageDetail::automatic) == "auto");
  for (StructuredOutput s : {StructuredOutput::none, StructuredOutput::json_schema, StructuredOutput::json_object})
    CHECK(parse_structured_output(to_string(s)) == s);
}

TEST_CASE("a message joins its text parts and knows when it holds an image") {
  Message m = Message::user("left ");
  m.content.push_back(ContentPart::of_image("data:image/png;base64,AA=="));
  m.content.push_back(ContentPart::of_text("right"));
  CHECK(m.text() == "left right");
  CHECK(m.has_image());
  CHECK_FALSE(Message::system("x").has_image());
  CHECK(Message::assistant("x").role == Role::assistant);
}

TEST_CASE("a response reports a cut by length and a refusal") {
  ChatResponse r;
  r.finish_reason = "length";
  CHECK(r.cut_by_length());
  r.finish_reason = "stop";
  CHECK_FALSE(r.cut_by_length());
  CHECK_FALSE(r.refused());
  r.refusal = "no";
  CHECK(r.refused());
}

TEST_CASE("usage adds up") {
  Usage u{10, 2, 12, 4};
  u += Usage{5, 1, 6, 5};
  CHECK(u == Usage{15, 3, 18, 9});
}
