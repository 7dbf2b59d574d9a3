#pragma once
/// @file
/// SkillIndex: the names of a skill library and their L2-normalized embeddings as one row-major
/// Eigen float matrix (n x D), searched by cosine similarity (one matrix-vector product, then a
/// partial sort). The refiner takes its top-10 candidates from here, IPBP its top-2 prototypes.

#include <bimanual/error.hpp>
#include <bimanual/skills/embedder.hpp>
#include <bimanual/skills/library.hpp>
#include <bimanual/skills/skill.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numeric>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace bimanual {

/// One search result: the row, the skill name there, and the cosine similarity to the query.
struct SkillMatch {
  std::size_t index = 0; ///< row in the index (for an index built from a library: the library position)
  std::string name;      ///< the skill name of that row
  float score = 0.f;     ///< cosine similarity, in [-1, 1]
};

/// A cosine-similarity index over skill names, templated on the Embedder that turns text into
/// vectors. Rows are stored normalized; a zero vector stays zero and scores 0 against everything.
/// Queries are const and touch no shared state, so concurrent searches are safe.
template <class E = HashingEmbedder>
class BasicSkillIndex {
  static_assert(check_embedder<E>());

 public:
  /// The embedder type.
  using embedder_type = E;
  /// The storage: one row per skill, D columns, row-major.
  using matrix_type = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  /// An empty index whose vectors have `embedder.dimension()` entries.
  explicit BasicSkillIndex(E embedder = E{}) : embedder_(std::move(embedder)), dim_(embedder_.dimension()) {
    if (dim_ == 0) throw error("bimanual: an embedder of dimension 0 cannot index skills");
    matrix_.resize(0, static_cast<Eigen::Index>(dim_));
  }
  /// An index of every skill of `library`, in library order (see add_library).
  explicit BasicSkillIndex(const SkillLibrary& library, E embedder = E{}) : BasicSkillIndex(std::move(embedder)) {
    add_library(library);
  }

  /// The embedder used for text.
  [[nodiscard]] const E& embedder() const noexcept { return embedder_; }
  /// D, the length of every row.
  [[nodiscard]] std::size_t dimension() const noexcept { return dim_; }
  /// Number of rows.
  [[nodiscard]] std::size_t size() const noexcept { return names_.size(); }
  /// True when the index has no row.
  [[nodiscard]] bool empty() const noexcept { return names_.empty(); }
  /// The name of row `i`.
  [[nodiscard]] const std::string& name(std::size_t i) const noexcept { return names_[i]; }
  /// All names, by row.
  [[nodiscard]] const std::vector<std::string>& names() const noexcept { return names_; }
  /// The normalized embeddings, one row per name (size() x dimension()).
  [[nodiscard]] auto matrix() const noexcept { return matrix_.topRows(static_cast<Eigen::Index>(size())); }

  /// Makes room for `rows` rows without further reallocation.
  void reserve(std::size_t rows) {
    if (static_cast<Eigen::Index>(rows) > matrix_.rows()) grow_to(rows);
  }

  /// Adds a row named `name` holding `embedding` normalized; returns its index. Throws
  /// bimanual::error (and adds nothing) when the length is not dimension() or a value is not finite.
  std::size_t add(std::string name, std::span<const float> embedding) {
    check_vector(embedding, [&] { return "embedding for \"" + name + "\""; });
    const std::size_t row = size();
    if (static_cast<Eigen::Index>(row) == matrix_.rows()) grow_to(std::max<std::size_t>(8, 2 * row));
    names_.push_back(std::move(name));
    auto r = matrix_.row(static_cast<Eigen::Index>(row));
    for (std::size_t j = 0; j < dim_; ++j) r(static_cast<Eigen::Index>(j)) = embedding[j];
    const float norm = r.norm();
    if (norm > 0.f) r /= norm;
    return row;
  }

  /// Adds a row named `name` for the embedding of `text`.
  std::size_t add_text(std::string name, std::string_view text) {
    const std::vector<float> v = embedder_.embed(text);
    return add(std::move(name), std::span<const float>(v));
  }

  /// Adds a row named `name` for several phrasings of one skill: the normalized mean of their
  /// normalized embeddings. Throws bimanual::error when `texts` is empty.
  std::size_t add_texts(std::string name, std::span<const std::string> texts) {
    if (texts.empty()) throw error("bimanual: no text to embed for \"" + name + "\"");
    const std::vector<float> v = centroid(embed_all(embedder_, texts), 0, texts.size(), name);
    return add(std::move(name), std::span<const float>(v));
  }

  /// Adds a row for `skill`, from its name and aliases (retrieval_texts).
  std::size_t add(const SkillPrototype& skill) {
    const std::vector<std::string> texts = retrieval_texts(skill);
    return add_texts(skill.name, texts);
  }

  /// Adds one row per skill of `library`, in order, embedding every name and alias in one
  /// embed_all call; on any error nothing is added.
  void add_library(const SkillLibrary& library) {
    std::vector<std::string> texts;
    std::vector<std::size_t> first;
    for (const SkillPrototype& s : library) {
      first.push_back(texts.size());
      for (std::string& t : retrieval_texts(s)) texts.push_back(std::move(t));
    }
    first.push_back(texts.size());
    const std::vector<std::vector<float>> all = embed_all(embedder_, texts);
    std::vector<std::vector<float>> rows;
    rows.reserve(library.size());
    for (std::size_t i = 0; i < library.size(); ++i) rows.push_back(centroid(all, first[i], first[i + 1], library[i].name));
    reserve(size() + library.size());
    for (std::size_t i = 0; i < library.size(); ++i) add(library[i].name, std::span<const float>(rows[i]));
  }

  /// The cosine similarity of every row to `query` (normalized here; a zero query scores 0).
  /// Throws bimanual::error when the length is not dimension() or a value is not finite.
  [[nodiscard]] Eigen::VectorXf scores(std::span<const float> query) const {
    check_vector(query, [] { return std::string("query"); });
    Eigen::VectorXf q = Eigen::Map<const Eigen::VectorXf>(query.data(), static_cast<Eigen::Index>(dim_));
    const float norm = q.norm();
    if (norm > 0.f) q /= norm;
    return matrix() * q;
  }

  /// The `k` rows most similar to `query` (k clamped to size()), best first; equal scores keep
  /// row order.
  [[nodiscard]] std::vector<SkillMatch> top_k(std::span<const float> query, std::size_t k) const {
    const Eigen::VectorXf s = scores(query);
    const std::size_t n = size();
    k = std::min(k, n);
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t{0});
    auto better = [&](std::size_t a, std::size_t b) {
      const float sa = s[static_cast<Eigen::Index>(a)], sb = s[static_cast<Eigen::Index>(b)];
      return sa > sb || (sa == sb && a < b);
    };
    std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(k), order.end(), better);
    std::vector<SkillMatch> out;
    out.reserve(k);
    for (std::size_t i = 0; i < k; ++i)
      out.push_back(SkillMatch{order[i], names_[order[i]], s[static_cast<Eigen::Index>(order[i])]});
    return out;
  }

  /// The `k` rows most similar to the embedding of `text`.
  [[nodiscard]] std::vector<SkillMatch> top_k(std::string_view text, std::size_t k) const {
    const std::vector<float> q = embedder_.embed(text);
    return top_k(std::span<const float>(q), k);
  }

 private:
  /// Throws unless `v` has dimension() finite values; `what()` names it in the message.
  template <class What>
  void check_vector(std::span<const float> v, What&& what) const {
    if (v.size() != dim_)
      throw error("bimanual: " + what() + " has " + std::to_string(v.size()) + " values, expected " +
                  std::to_string(dim_) + " (the embedder's dimension)");
    for (float x : v)
      if (!std::isfinite(x)) throw error("bimanual: " + what() + " holds a value that is not finite");
  }

  std::vector<float> centroid(const std::vector<std::vector<float>>& vs, std::size_t from, std::size_t to,
                              const std::string& name) const {
    std::vector<float> sum(dim_, 0.f);
    for (std::size_t i = from; i < to; ++i) {
      check_vector(vs[i], [&] { return "embedding for \"" + name + "\""; });
      double norm = 0.0;
      for (float x : vs[i]) norm += static_cast<double>(x) * static_cast<double>(x);
      if (norm <= 0.0) continue;
      const float inv = static_cast<float>(1.0 / std::sqrt(norm));
      for (std::size_t j = 0; j < dim_; ++j) sum[j] += vs[i][j] * inv;
    }
    return sum;
  }

  void grow_to(std::size_t rows) {
    matrix_.conservativeResize(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(dim_));
  }

  E embedder_;
  std::size_t dim_;
  matrix_type matrix_;
  std::vector<std::string> names_;
};

/// The index with the built-in offline embedder.
using SkillIndex = BasicSkillIndex<HashingEmbedder>;

} // namespace bimanual
