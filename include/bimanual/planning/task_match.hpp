#pragma once
/// @file
/// Matching free text ("warm up my bento") to one of a scene's tasks (each an instruction plus aliases) with an
/// embedder, offline by default: the best match when it is close enough, and the closest candidates otherwise.
/// docs/tools.md explains the threshold.

#include <bimanual/skills/embedder.hpp>

#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <iterator>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace bimanual {

/// A task as the matcher sees it: an `instruction` string and a range of `aliases` strings (a world task,
/// or any type of the user's with those two members).
template <class T>
concept TaskText = requires(const T& t) {
  { t.instruction } -> std::convertible_to<std::string_view>;
  { *std::begin(t.aliases) } -> std::convertible_to<std::string_view>;
};

/// Options of task matching.
struct TaskMatchOptions {
  double threshold = 0.5;     ///< the lowest cosine similarity that counts as a match
  double sure = 0.9;          ///< from this similarity on, no shared word is needed
  std::size_t candidates = 3; ///< how many closest tasks to report
};

/// One task's best text and its similarity to the query.
struct TaskCandidate {
  std::size_t task = 0;     ///< index of the task in the list given
  std::string text;         ///< its instruction or alias that is closest to the query
  double score = 0.0;       ///< cosine similarity of that text to the query (1 for an exact match)
  bool shares_word = false; ///< the text and the query share a content word (not an action word)
};

/// The outcome of matching one text against a list of tasks.
struct TaskMatch {
  std::optional<std::size_t> task;    ///< the matched task, when its score reaches the threshold
  double score = 0.0;                 ///< the best score over every task
  bool exact = false;                 ///< the query is one of the texts (case, outer spaces and runs of spaces aside)
  std::vector<TaskCandidate> closest; ///< the closest tasks, best first (each task once)

  /// True when a task matched.
  [[nodiscard]] bool matched() const noexcept { return task.has_value(); }
};

namespace detail::task_match {

/// `s` in lower case, trimmed, with each run of white space folded to one space.
[[nodiscard]] inline std::string normalized(std::string_view s) {
  std::string out;
  bool space = false;
  for (char c : s) {
    const bool ws = c == ' ' || c == '\t' || c == '\n' || c == '\r';
    if (ws) {
      space = !out.empty();
      continue;
    }
    if (space) out += ' ';
    space = false;
    out += (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
  }
  return out;
}

/// Cosine similarity of two vectors of equal length (0 when either is zero).
[[nodiscard]] inline double cosine(const std::vector<float>& a, const std::vector<float>& b) noexcept {
  double dot = 0.0, na = 0.0, nb = 0.0;
  const std::size_t n = std::min(a.size(), b.size());
  for (std::size_t i = 0; i < n; ++i) {
    dot += static_cast<double>(a[i]) * static_cast<double>(b[i]);
    na += static_cast<double>(a[i]) * static_cast<double>(a[i]);
    nb += static_cast<double>(b[i]) * static_cast<double>(b[i]);
  }
  if (na <= 0.0 || nb <= 0.0) return 0.0;
  return dot / std::sqrt(na * nb);
}

/// Words that say nothing about which task is meant.
[[nodiscard]] inline bool filler(std::string_view w) noexcept {
  constexpr std::string_view words[] = {"in", "into", "on", "onto", "to", "from", "with", "of", "away", "up",
                                        "down", "out", "off", "two", "one", "both", "please", "some"};
  if (w.size() < 2) return true;
  for (std::string_view x : words)
    if (w == x) return true;
  return false;
}

/// The content words of `text` as the embedder reads them: lemmas of its tokens that are not action words.
template <class E>
[[nodiscard]] std::vector<std::string> content_words(const E& embedder, std::string_view text) {
  std::vector<std::string> out;
  if constexpr (requires { embedder.tokens(text); embedder.options().action_weight; }) {
    for (const auto& t : embedder.tokens(text)) {
      if (t.weight == embedder.options().action_weight || filler(t.lemma)) continue;
      if (std::find(out.begin(), out.end(), t.lemma) == out.end()) out.push_back(t.lemma);
    }
  } else {
    std::string word;
    const auto flush = [&] {
      if (!word.empty() && !filler(word) && std::find(out.begin(), out.end(), word) == out.end()) out.push_back(word);
      word.clear();
    };
    for (char c : text) {
      if ((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9')) word += c;
      else flush();
    }
    flush();
  }
  return out;
}

/// True when `a` and `b` have a word in common.
[[nodiscard]] inline bool share(const std::vector<std::string>& a, const std::vector<std::string>& b) {
  return std::any_of(a.begin(), a.end(), [&](const std::string& w) { return std::find(b.begin(), b.end(), w) != b.end(); });
}

} // namespace detail::task_match

/// Matches `text` to one of `tasks` (a range of TaskText): every instruction and alias is embedded with
/// `embedder`; a task scores the best cosine similarity of its texts to the query (an exact text scores 1).
/// The best task is the match when its score reaches `options.threshold` and, below `options.sure`, its best
/// text shares a content word with the query (the embedder weighs actions heavily: "throw the can away" is
/// close to "put the spoon in the drawer" without naming anything in it). `closest` lists the best tasks
/// either way. Equal scores keep the list order.
template <class Tasks, class E = HashingEmbedder>
[[nodiscard]] TaskMatch match_task(std::string_view text, const Tasks& tasks, const E& embedder = E{},
                                   const TaskMatchOptions& options = {}) {
  static_assert(check_embedder<E>());
  using Task = std::remove_cvref_t<decltype(*std::begin(tasks))>;
  static_assert(TaskText<Task>,
                "bimanual::match_task: each task needs a string member `instruction` and a range of strings `aliases`");
  namespace tm = detail::task_match;
  TaskMatch out;
  const std::string query = tm::normalized(text);
  const std::vector<float> q = embedder.embed(query);
  const std::vector<std::string> words = tm::content_words(embedder, query);
  std::vector<TaskCandidate> best;
  std::size_t index = 0;
  for (const auto& t : tasks) {
    TaskCandidate c{index, std::string(std::string_view(t.instruction)), -2.0, false};
    const auto consider = [&](std::string_view candidate) {
      const std::string n = tm::normalized(candidate);
      double s = 0.0;
      if (n == query) {
        s = 1.0;
        out.exact = true;
      } else {
        s = tm::cosine(q, embedder.embed(n));
      }
      if (s > c.score) {
        c.score = s;
        c.text = std::string(candidate);
        c.shares_word = n == query || tm::share(words, tm::content_words(embedder, n));
      }
    };
    consider(std::string_view(t.instruction));
    for (const auto& a : t.aliases) consider(std::string_view(a));
    best.push_back(std::move(c));
    ++index;
  }
  std::stable_sort(best.begin(), best.end(), [](const TaskCandidate& a, const TaskCandidate& b) { return a.score > b.score; });
  if (!best.empty()) {
    out.score = best.front().score;
    const TaskCandidate& top = best.front();
    if (top.score >= options.threshold && (top.score >= options.sure || top.shares_word)) out.task = top.task;
  }
  if (best.size() > options.candidates) best.resize(options.candidates);
  out.closest = std::move(best);
  return out;
}

} // namespace bimanual
