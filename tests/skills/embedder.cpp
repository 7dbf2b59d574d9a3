#include <bimanual/skills/embedder.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <numeric>
#include <string>
#include <string_view>
#include <vector>

using namespace bimanual;

namespace {

// The smallest user embedder: a dimension and a text embedding.
struct MinimalEmbedder {
  std::size_t dimension() const { return 2; }
  std::vector<float> embed(std::string_view text) const { return {static_cast<float>(text.size()), 1.f}; }
};

// A batch embedder that counts how it was called.
struct CountingBatchEmbedder {
  mutable int single_calls = 0, batch_calls = 0;
  std::size_t dimension() const { return 1; }
  std::vector<float> embed(std::string_view) const {
    ++single_calls;
    return {1.f};
  }
  std::vector<std::vector<float>> embed_batch(std::span<const std::string> texts) const {
    ++batch_calls;
    return std::vector<std::vector<float>>(texts.size(), std::vector<float>{2.f});
  }
};

// A batch embedder that loses a vector.
struct ShortBatchEmbedder {
  std::size_t dimension() const { return 1; }
  std::vector<float> embed(std::string_view) const { return {1.f}; }
  std::vector<std::vector<float>> embed_batch(std::span<const std::string>) const { return {}; }
};

struct NoEmbed {
  std::size_t dimension() const { return 2; }
};
struct NoDimension {
  std::vector<float> embed(std::string_view) const { return {}; }
};
struct WrongReturn {
  std::size_t dimension() const { return 2; }
  std::vector<double> embed(std::string_view) const { return {}; }
};
struct NonConstEmbed {
  std::size_t dimension() const { return 2; }
  std::vector<float> embed(std::string_view) { return {}; }
};

float dot(const std::vector<float>& a, const std::vector<float>& b) {
  return std::inner_product(a.begin(), a.end(), b.begin(), 0.f);
}

std::vector<std::string> token_texts(const HashingEmbedder& e, std::string_view text) {
  std::vector<std::string> out;
  for (const auto& t : e.tokens(text)) out.push_back(t.text);
  return out;
}

} // namespace

static_assert(Embedder<HashingEmbedder>);
static_assert(BatchEmbedder<HashingEmbedder>);
static_assert(Embedder<MinimalEmbedder>);
static_assert(!BatchEmbedder<MinimalEmbedder>);
static_assert(BatchEmbedder<CountingBatchEmbedder>);
static_assert(!Embedder<NoEmbed>);
static_assert(!Embedder<NoDimension>);
static_assert(!Embedder<WrongReturn>);
static_assert(!Embedder<NonConstEmbed>);
static_assert(check_embedder<MinimalEmbedder>());

TEST_CASE("the hashing embedder has the dimension it was given") {
  CHECK(HashingEmbedder{}.dimension() == 512);
  CHECK(HashingEmbedder{}.embed("open the door").size() == 512);
  HashingEmbedderOptions o;
  o.dimension = 384;
  const HashingEmbedder e(o);
  CHECK(e.dimension() == 384);
  CHECK(e.embed("open the door").size() == 384);
  o.dimension = 0;
  CHECK(HashingEmbedder(o).dimension() == 1);
}

TEST_CASE("the hashing embedder is deterministic") {
  const HashingEmbedder a, b;
  const std::string text = "use both hands to pick up the two cans";
  CHECK(a.embed(text) == a.embed(text));
  CHECK(a.embed(text) == b.embed(text));
}

TEST_CASE("the hashing embedder's features land where FNV-1a puts them") {
  // Values from an independent implementation of the seeded FNV-1a + mix used for features.
  CHECK(detail::hashing::feature_hash('w', "grasp", 0) == 0xa2b96d8c6d94a1d1ull);
  CHECK(detail::hashing::feature_hash('w', "grasp", 1) == 0x778dd4db0bc76279ull);
  CHECK(detail::hashing::feature_hash('b', "open door", 0) == 0xa76f55341e7741aaull);
  HashingEmbedderOptions o;
  o.char_ngram_min = 0;  // words only
  const std::vector<float> v = HashingEmbedder(o).embed("grasp");
  // 0xa2b96d8c6d94a1d1 % 512 == 465, and its top bit is set: a negative sign.
  CHECK(v[465] == doctest::Approx(-1.0f));
  CHECK(dot(v, v) == doctest::Approx(1.0f));
}

TEST_CASE("embeddings are L2-normalized, and text without content words embeds to zero") {
  const HashingEmbedder e;
  for (const char* text : {"grab two items with two hands", "Open the DOOR!", "tap", "pour from container A to container B"}) {
    CAPTURE(text);
    CHECK(std::sqrt(dot(e.embed(text), e.embed(text))) == doctest::Approx(1.0f).epsilon(1e-5));
  }
  for (const char* text : {"", "   ", "the of and to", "!!!", "x"}) {
    CAPTURE(text);
    const auto v = e.embed(text);
    CHECK(dot(v, v) == 0.0f);
  }
}

TEST_CASE("case and punctuation do not change an embedding") {
  const HashingEmbedder e;
  CHECK(e.embed("Open the DOOR!") == e.embed("open the door"));
  CHECK(e.embed("pick-up the cup.") == e.embed("pick up the cup"));
}

TEST_CASE("different seeds give unrelated embeddings") {
  HashingEmbedderOptions o;
  o.seed = 7;
  const auto a = HashingEmbedder{}.embed("open the drawer");
  const auto b = HashingEmbedder(o).embed("open the drawer");
  CHECK(a != b);
  CHECK(std::abs(dot(a, b)) < 0.5f);
}

TEST_CASE("inflections are lemmatized before the lexicon maps them") {
  const HashingEmbedder e;
  CHECK(token_texts(e, "grabbing") == std::vector<std::string>{"grasp"});
  CHECK(token_texts(e, "grabbed") == std::vector<std::string>{"grasp"});
  CHECK(token_texts(e, "closed") == std::vector<std::string>{"close"});
  CHECK(token_texts(e, "carries") == std::vector<std::string>{"carry"});
  CHECK(token_texts(e, "shelves") == std::vector<std::string>{"surface"});
  CHECK(token_texts(e, "held") == std::vector<std::string>{"hold"});
  CHECK(token_texts(e, "doors") == std::vector<std::string>{"door"});
  // Unknown words keep a light stem, so their inflections still meet.
  CHECK(token_texts(e, "hinges") == token_texts(e, "hinge"));
}

TEST_CASE("phrases map before words, stop words drop, and button context turns push into press") {
  const HashingEmbedder e;
  CHECK(token_texts(e, "take hold of the door") == std::vector<std::string>{"grasp", "door"});
  CHECK(token_texts(e, "pick up with both hands") == std::vector<std::string>{"grasp", "bimanual"});
  CHECK(token_texts(e, "with one hand") == std::vector<std::string>{"unimanual"});
  CHECK(token_texts(e, "let go of it") == std::vector<std::string>{"release"});
  CHECK(token_texts(e, "move it to the other hand") ==
        std::vector<std::string>{"carry", "handover", "other", "hand"});
  CHECK(token_texts(e, "push the button") == std::vector<std::string>{"press", "button"});
  CHECK(token_texts(e, "push the door") == std::vector<std::string>{"push", "door"});
  CHECK(token_texts(e, "container B") == std::vector<std::string>{"container"});
}

TEST_CASE("action tokens weigh more than object and generic tokens") {
  const HashingEmbedder e;
  const auto toks = e.tokens("grab the bottle");
  REQUIRE(toks.size() == 3);
  CHECK(toks[0].text == "grasp");
  CHECK(toks[0].lemma == "grab");
  CHECK(toks[0].weight == e.options().action_weight);
  CHECK(toks[1].text == "container");
  CHECK(toks[1].weight == e.options().word_weight);
  CHECK(toks[2].text == "item");
  CHECK(toks[2].weight == e.options().generic_word_weight);
}

TEST_CASE("a paraphrase is closer to its meaning than to other skills") {
  const HashingEmbedder e;
  const auto grab = e.embed("grab an item with one hand");
  CHECK(dot(grab, e.embed("pick up the mug")) > dot(grab, e.embed("open the drawer")));
  const auto pour = e.embed("pour from container A to container B");
  CHECK(dot(pour, e.embed("tip the kettle into the cup")) > dot(pour, e.embed("press the button")));
  const auto drawer = e.embed("open a drawer");
  CHECK(dot(drawer, e.embed("pull the drawer out")) > dot(drawer, e.embed("close the lid")));
}

TEST_CASE("embed_batch gives the same vectors as embed, in order") {
  const HashingEmbedder e;
  const std::vector<std::string> texts{"open a lid", "close a lid", "press a button"};
  const auto batch = e.embed_batch(texts);
  REQUIRE(batch.size() == 3);
  for (std::size_t i = 0; i < texts.size(); ++i) CHECK(batch[i] == e.embed(texts[i]));
}

TEST_CASE("embed_all uses the batch call when there is one and single calls otherwise") {
  const std::vector<std::string> texts{"a", "bb", "ccc"};
  const CountingBatchEmbedder counting;
  const auto b = embed_all(counting, texts);
  CHECK(counting.batch_calls == 1);
  CHECK(counting.single_calls == 0);
  REQUIRE(b.size() == 3);
  CHECK(b[2] == std::vector<float>{2.f});
  const auto m = embed_all(MinimalEmbedder{}, texts);
  REQUIRE(m.size() == 3);
  CHECK(m[1] == std::vector<float>{2.f, 1.f});
  CHECK_THROWS_AS((void)embed_all(ShortBatchEmbedder{}, texts), error);
}
