#include <bimanual/skills/index.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

using namespace bimanual;

namespace {

// A user embedder over three dimensions with hand-made vectors, for exact cosine values.
struct TableEmbedder {
  std::size_t dimension() const { return 3; }
  std::vector<float> embed(std::string_view text) const {
    if (text == "x") return {1.f, 0.f, 0.f};
    if (text == "y") return {0.f, 1.f, 0.f};
    if (text == "xy") return {3.f, 4.f, 0.f};
    return {0.f, 0.f, 1.f};
  }
};

using TableIndex = BasicSkillIndex<TableEmbedder>;

std::vector<float> v3(float a, float b, float c) { return {a, b, c}; }

} // namespace

static_assert(Embedder<TableEmbedder>);

TEST_CASE("top-k orders by cosine and breaks ties by row") {
  TableIndex idx;
  idx.add("a", v3(1, 0, 0));
  idx.add("b", v3(0.6f, 0.8f, 0));
  idx.add("c", v3(0, 1, 0));
  idx.add("d", v3(2, 0, 0));  // the same direction as "a"
  const auto hits = idx.top_k(v3(1, 0, 0), 4);
  REQUIRE(hits.size() == 4);
  CHECK(hits[0].index == 0);
  CHECK(hits[0].name == "a");
  CHECK(hits[0].score == doctest::Approx(1.0f));
  CHECK(hits[1].index == 3);
  CHECK(hits[1].score == doctest::Approx(1.0f));
  CHECK(hits[2].name == "b");
  CHECK(hits[2].score == doctest::Approx(0.6f));
  CHECK(hits[3].name == "c");
  CHECK(hits[3].score == doctest::Approx(0.0f));
}

TEST_CASE("rows and queries are normalized, so scores are cosines") {
  TableIndex idx;
  idx.add("x", v3(5, 0, 0));
  idx.add("y", v3(0, 0.5f, 0));
  idx.add("neg", v3(-1, 0, 0));
  CHECK(idx.matrix().row(0).norm() == doctest::Approx(1.0f));
  CHECK(idx.matrix()(0, 0) == doctest::Approx(1.0f));
  const auto hits = idx.top_k(v3(3, 4, 0), 3);
  CHECK(hits[0].name == "y");
  CHECK(hits[0].score == doctest::Approx(0.8f));
  CHECK(hits[1].name == "x");
  CHECK(hits[1].score == doctest::Approx(0.6f));
  CHECK(hits[2].name == "neg");
  CHECK(hits[2].score == doctest::Approx(-0.6f));
  const Eigen::VectorXf s = idx.scores(v3(0, 2, 0));
  REQUIRE(s.size() == 3);
  CHECK(s[1] == doctest::Approx(1.0f));
  CHECK(s[0] == doctest::Approx(0.0f));
}

TEST_CASE("k is clamped to the number of rows") {
  TableIndex idx;
  CHECK(idx.top_k(v3(1, 0, 0), 10).empty());
  idx.add("a", v3(1, 0, 0));
  idx.add("b", v3(0, 1, 0));
  CHECK(idx.top_k(v3(1, 0, 0), 10).size() == 2);
  CHECK(idx.top_k(v3(1, 0, 0), 1).size() == 1);
  CHECK(idx.top_k(v3(1, 0, 0), 0).empty());
}

TEST_CASE("text queries go through the index's embedder") {
  TableIndex idx;
  idx.add_text("along x", "x");
  idx.add_text("along y", "y");
  const auto by_text = idx.top_k(std::string_view("xy"), 2);
  const auto by_vector = idx.top_k(v3(3, 4, 0), 2);
  REQUIRE(by_text.size() == 2);
  CHECK(by_text[0].name == "along y");
  CHECK(by_text[0].score == doctest::Approx(0.8f));
  CHECK(by_text[1].index == by_vector[1].index);
}

TEST_CASE("several phrasings make one row at the normalized mean of their embeddings") {
  TableIndex idx;
  const std::vector<std::string> texts{"x", "y"};
  idx.add_texts("both", texts);
  const float h = 1.0f / std::sqrt(2.0f);
  CHECK(idx.matrix()(0, 0) == doctest::Approx(h));
  CHECK(idx.matrix()(0, 1) == doctest::Approx(h));
  CHECK(idx.matrix()(0, 2) == doctest::Approx(0.0f));
  CHECK_THROWS_AS(idx.add_texts("none", std::span<const std::string>{}), error);
  CHECK(idx.size() == 1);
}

TEST_CASE("a wrong length or a non-finite value is rejected and nothing is added") {
  TableIndex idx;
  idx.add("a", v3(1, 0, 0));
  CHECK_THROWS_AS(idx.add("short", std::vector<float>{1.f, 0.f}), error);
  CHECK_THROWS_AS(idx.add("nan", v3(std::numeric_limits<float>::quiet_NaN(), 0, 0)), error);
  CHECK(idx.size() == 1);
  CHECK(idx.names() == std::vector<std::string>{"a"});
  CHECK_THROWS_AS((void)idx.top_k(std::vector<float>{1.f}, 1), error);
  CHECK_THROWS_AS((void)idx.top_k(v3(std::numeric_limits<float>::infinity(), 0, 0), 1), error);
}

TEST_CASE("a zero row or a zero query scores zero") {
  TableIndex idx;
  idx.add("zero", v3(0, 0, 0));
  idx.add("x", v3(1, 0, 0));
  CHECK(idx.top_k(v3(1, 0, 0), 2)[1].score == 0.0f);
  const auto hits = idx.top_k(v3(0, 0, 0), 2);
  CHECK(hits[0].score == 0.0f);
  CHECK(hits[0].index == 0);
}

TEST_CASE("rows survive the matrix growing") {
  TableIndex idx;
  idx.reserve(2);
  for (int i = 0; i < 100; ++i) idx.add("r" + std::to_string(i), v3(static_cast<float>(i), 1, 0));
  CHECK(idx.size() == 100);
  CHECK(idx.matrix().rows() == 100);
  CHECK(idx.matrix().cols() == 3);
  for (int i : {0, 7, 50, 99}) {
    const float n = std::sqrt(static_cast<float>(i * i) + 1.f);
    CHECK(idx.matrix()(i, 0) == doctest::Approx(static_cast<float>(i) / n));
    CHECK(idx.matrix()(i, 1) == doctest::Approx(1.f / n));
    CHECK(idx.name(static_cast<std::size_t>(i)) == "r" + std::to_string(i));
  }
}

TEST_CASE("an index built from a library has one normalized row per skill, in library order") {
  SkillLibrary lib;
  for (const char* name : {"open a drawer", "close a drawer", "press a button"}) {
    SkillPrototype s;
    s.name = name;
    lib.add(s);
  }
  const SkillIndex idx(lib);
  REQUIRE(idx.size() == 3);
  CHECK(idx.dimension() == 512);
  CHECK(idx.names() == std::vector<std::string>{"open a drawer", "close a drawer", "press a button"});
  for (Eigen::Index i = 0; i < 3; ++i) CHECK(idx.matrix().row(i).norm() == doctest::Approx(1.0f));
  CHECK(idx.top_k(std::string_view("pull the drawer out"), 1)[0].name == "open a drawer");
  CHECK(idx.top_k(std::string_view("push the drawer shut"), 1)[0].name == "close a drawer");
}

TEST_CASE("a skill's aliases join its row") {
  SkillPrototype s;
  s.name = "open a lid";
  s.aliases = {"lift the cover"};
  SkillIndex idx;
  idx.add(s);
  const std::vector<std::string> texts = retrieval_texts(s);
  SkillIndex by_texts;
  by_texts.add_texts(s.name, texts);
  CHECK(idx.matrix().isApprox(by_texts.matrix()));
  SkillIndex name_only;
  name_only.add_text(s.name, s.name);
  CHECK_FALSE(idx.matrix().isApprox(name_only.matrix()));
}
