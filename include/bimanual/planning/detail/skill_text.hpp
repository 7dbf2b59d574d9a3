#pragma once
/// @file
/// The text machinery behind the hand-demand reading of a subgoal: tokens, the manipulation
/// vocabulary (verbs, hand phrases), noun phrases and "while holding [A]" phrases. Pure functions
/// over ASCII text, no exceptions. The vocabulary is listed in docs/merge_rule.md.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace bimanual::detail::text {

/// True when `w` is one of `list`.
template <std::size_t N>
[[nodiscard]] constexpr bool one_of(std::string_view w, const std::string_view (&list)[N]) noexcept {
  for (std::string_view x : list)
    if (x == w) return true;
  return false;
}

/// ASCII lower case of `c`.
[[nodiscard]] constexpr char lower_char(char c) noexcept {
  return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
}

/// A text split into lower-case words and separators, each with its character span in the original.
class token_list {
 public:
  /// Splits `text`: words are runs of letters, digits, `'` and inner `-`; `, ; : . ! ? ( )` are separators;
  /// every other character is a space.
  explicit token_list(std::string_view text) : lowered_(text.size(), ' ') {
    for (std::size_t i = 0; i < text.size(); ++i) lowered_[i] = lower_char(text[i]);
    std::size_t i = 0;
    while (i < lowered_.size()) {
      const char c = lowered_[i];
      if (is_word_char(c)) {
        std::size_t j = i;
        while (j < lowered_.size() &&
               (is_word_char(lowered_[j]) ||
                (lowered_[j] == '-' && j + 1 < lowered_.size() && is_word_char(lowered_[j + 1]))))
          ++j;
        toks_.push_back({i, j, false});
        i = j;
      } else {
        if (is_separator(c)) toks_.push_back({i, i + 1, true});
        ++i;
      }
    }
  }

  /// Number of tokens.
  [[nodiscard]] std::size_t size() const noexcept { return toks_.size(); }
  /// The lower-case word at `i`; empty past the end and for separators.
  [[nodiscard]] std::string_view word(std::size_t i) const noexcept {
    if (i >= toks_.size() || toks_[i].separator) return {};
    return std::string_view(lowered_).substr(toks_[i].begin, toks_[i].end - toks_[i].begin);
  }
  /// True when token `i` is a separator (punctuation).
  [[nodiscard]] bool separator(std::size_t i) const noexcept { return i < toks_.size() && toks_[i].separator; }
  /// Offset in the original text where token `i` starts.
  [[nodiscard]] std::size_t begin(std::size_t i) const noexcept { return toks_[i].begin; }
  /// Offset in the original text just past token `i`.
  [[nodiscard]] std::size_t end(std::size_t i) const noexcept { return toks_[i].end; }

 private:
  static constexpr bool is_word_char(char c) noexcept {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '\'';
  }
  static constexpr bool is_separator(char c) noexcept {
    return c == ',' || c == ';' || c == ':' || c == '.' || c == '!' || c == '?' || c == '(' || c == ')';
  }
  struct tok {
    std::size_t begin;
    std::size_t end;
    bool separator;
  };
  std::string lowered_;
  std::vector<tok> toks_;
};

// ---------------------------------------------------------------------------------------------
// Vocabulary
// ---------------------------------------------------------------------------------------------

/// What a manipulation verb does to the hands.
enum class verb_kind : std::uint8_t {
  take,      ///< the hand keeps the object afterwards (grasp, grab, pick up, take, carry, ...)
  free,      ///< the hand lets the object go (put, place, drop, release, hand over, insert, ...)
  use,       ///< acts on the object without keeping it (press, push, pour, close, ...)
  open,      ///< acts on a container so that its inside becomes reachable (open, unlock, ...)
  transfer,  ///< moves a held object from one hand to the other
  lift_like, ///< `open` when the object is a lid, cover, cap, door or flap, else `take` (lift, remove)
  no_hands   ///< needs no hand (go, walk, wait, look, ...)
};

/// One vocabulary entry: a verb's first word and the exact words that must follow it.
struct verb_entry {
  std::string_view first; ///< the verb's base form
  std::string_view rest;  ///< following words, space separated, matched exactly ("up", "go of")
  verb_kind kind;         ///< what it does to the hands
};

/// The manipulation verbs, phrasal entries before the single word with the same first word.
inline constexpr verb_entry verbs[] = {
    // take: the hand keeps the object
    {"grasp", "", verb_kind::take},      {"grab", "", verb_kind::take},       {"pick", "up", verb_kind::take},
    {"pick", "out", verb_kind::take},    {"pick", "", verb_kind::take},       {"take", "off", verb_kind::lift_like},
    {"take", "out", verb_kind::take},    {"take", "", verb_kind::take},       {"hold", "", verb_kind::take},
    {"carry", "", verb_kind::take},      {"fetch", "", verb_kind::take},      {"get", "", verb_kind::take},
    {"collect", "", verb_kind::take},    {"retrieve", "", verb_kind::take},   {"seize", "", verb_kind::take},
    {"grip", "", verb_kind::take},       {"clutch", "", verb_kind::take},     {"bring", "", verb_kind::take},
    {"obtain", "", verb_kind::take},     {"catch", "", verb_kind::take},      {"receive", "", verb_kind::take},
    {"lift", "open", verb_kind::open},   {"lift", "", verb_kind::lift_like},  {"raise", "", verb_kind::lift_like},
    {"remove", "", verb_kind::lift_like},
    // free: the hand lets go
    {"put", "down", verb_kind::free},    {"put", "back", verb_kind::free},    {"put", "away", verb_kind::free},
    {"put", "", verb_kind::free},        {"place", "", verb_kind::free},      {"set", "down", verb_kind::free},
    {"set", "", verb_kind::free},        {"drop", "off", verb_kind::free},    {"drop", "", verb_kind::free},
    {"release", "", verb_kind::free},    {"let", "go of", verb_kind::free},   {"let", "go", verb_kind::free},
    {"hand", "over", verb_kind::free},   {"hand", "", verb_kind::free},       {"give", "", verb_kind::free},
    {"pass", "", verb_kind::free},       {"insert", "", verb_kind::free},     {"throw", "away", verb_kind::free},
    {"throw", "out", verb_kind::free},   {"throw", "", verb_kind::free},      {"toss", "", verb_kind::free},
    {"discard", "", verb_kind::free},    {"dump", "", verb_kind::free},       {"deposit", "", verb_kind::free},
    {"store", "", verb_kind::free},      {"hang", "", verb_kind::free},       {"lay", "", verb_kind::free},
    {"return", "to", verb_kind::no_hands}, {"return", "", verb_kind::free},   {"leave", "", verb_kind::free},
    {"stow", "", verb_kind::free},       {"dispose", "of", verb_kind::free},  {"lower", "", verb_kind::free},
    {"load", "", verb_kind::free},       {"stack", "", verb_kind::free},      {"drop", "in", verb_kind::free},
    // transfer between hands
    {"transfer", "", verb_kind::transfer}, {"swap", "hands", verb_kind::transfer},
    {"switch", "hands", verb_kind::transfer},
    // open: makes an inside reachable
    {"open", "", verb_kind::open},       {"unlock", "", verb_kind::open},     {"uncover", "", verb_kind::open},
    {"unscrew", "", verb_kind::open},    {"unseal", "", verb_kind::open},     {"unzip", "", verb_kind::open},
    {"unwrap", "", verb_kind::open},     {"uncap", "", verb_kind::open},      {"pull", "open", verb_kind::open},
    {"pull", "out", verb_kind::open},    {"slide", "open", verb_kind::open},  {"flip", "open", verb_kind::open},
    {"pop", "open", verb_kind::open},    {"push", "open", verb_kind::open},
    // use: acts on the object, keeps nothing new
    {"close", "", verb_kind::use},       {"shut", "", verb_kind::use},        {"lock", "", verb_kind::use},
    {"press", "", verb_kind::use},       {"push", "", verb_kind::use},        {"pull", "", verb_kind::use},
    {"turn", "on", verb_kind::use},      {"turn", "off", verb_kind::use},     {"turn", "", verb_kind::use},
    {"rotate", "", verb_kind::use},      {"twist", "", verb_kind::use},       {"flip", "", verb_kind::use},
    {"switch", "on", verb_kind::use},    {"switch", "off", verb_kind::use},   {"switch", "", verb_kind::use},
    {"toggle", "", verb_kind::use},      {"tap", "", verb_kind::use},         {"touch", "", verb_kind::use},
    {"pour", "", verb_kind::use},        {"fill", "", verb_kind::use},        {"water", "", verb_kind::use},
    {"wipe", "", verb_kind::use},        {"clean", "", verb_kind::use},       {"stir", "", verb_kind::use},
    {"shake", "", verb_kind::use},       {"scan", "", verb_kind::use},        {"slide", "", verb_kind::use},
    {"knock", "", verb_kind::use},       {"squeeze", "", verb_kind::use},     {"cut", "", verb_kind::use},
    {"scoop", "", verb_kind::use},       {"spray", "", verb_kind::use},       {"plug", "", verb_kind::use},
    {"unplug", "", verb_kind::use},      {"tilt", "", verb_kind::use},        {"wash", "", verb_kind::use},
    {"rinse", "", verb_kind::use},       {"empty", "", verb_kind::use},       {"activate", "", verb_kind::use},
    {"start", "", verb_kind::use},       {"stop", "", verb_kind::use},        {"heat", "", verb_kind::use},
    {"pay", "", verb_kind::use},         {"support", "", verb_kind::use},     {"steady", "", verb_kind::use},
    {"brace", "", verb_kind::use},       {"stabilize", "", verb_kind::use},   {"screw", "", verb_kind::use},
    {"tighten", "", verb_kind::use},     {"loosen", "", verb_kind::use},      {"adjust", "", verb_kind::use},
    {"operate", "", verb_kind::use},     {"move", "to", verb_kind::no_hands}, {"move", "", verb_kind::use},
    {"dispense", "", verb_kind::use},
    // no hands
    {"go", "", verb_kind::no_hands},     {"walk", "", verb_kind::no_hands},   {"navigate", "", verb_kind::no_hands},
    {"approach", "", verb_kind::no_hands}, {"wait", "", verb_kind::no_hands}, {"look", "", verb_kind::no_hands},
    {"head", "to", verb_kind::no_hands}, {"stand", "", verb_kind::no_hands},  {"find", "", verb_kind::no_hands},
    {"locate", "", verb_kind::no_hands}, {"observe", "", verb_kind::no_hands}, {"watch", "", verb_kind::no_hands},
    {"inspect", "", verb_kind::no_hands},
};

/// Irregular verb forms and their base form.
inline constexpr std::string_view irregular_forms[][2] = {
    {"took", "take"},   {"taken", "take"}, {"held", "hold"},   {"threw", "throw"},
    {"thrown", "throw"}, {"got", "get"},   {"gotten", "get"},  {"gave", "give"},
    {"given", "give"},  {"laid", "lay"},   {"brought", "bring"}, {"caught", "catch"},
    {"went", "go"},     {"gone", "go"},    {"found", "find"},  {"stood", "stand"},
};

/// Words dropped from the front of a noun phrase (articles, determiners, quantifiers, possessives).
inline constexpr std::string_view determiners[] = {
    "the",  "a",    "an",     "another", "some",    "any",  "one",   "two",   "three", "four",   "five",
    "both", "each", "all",    "this",    "that",    "these", "those", "its",   "their", "his",    "her",
    "my",   "your", "our",    "other",   "several", "2",    "3",     "4",     "5",     "second", "same"};

/// Determiners that introduce a not-yet-identified instance ("a cup", "another bottle").
inline constexpr std::string_view indefinite_determiners[] = {"a", "an", "another", "some", "any", "several"};

/// Words that end a noun phrase (prepositions, particles, conjunctions, clause words).
inline constexpr std::string_view phrase_stops[] = {
    "in",    "into",   "inside",  "on",     "onto",   "to",     "toward", "towards", "from",   "with",
    "under", "underneath", "at",  "by",     "for",    "near",   "next",   "beside",  "behind", "above",
    "below", "over",   "through", "using",  "out",    "off",    "up",     "down",    "away",   "back",
    "until", "so",     "then",    "and",    "or",     "but",    "while",  "before",  "after",  "if",
    "when",  "as",     "holding", "keeping", "is",    "are",    "simultaneously"};

/// Words that stand for "the object already in hand" rather than naming one.
inline constexpr std::string_view placeholder_words[] = {
    "it",    "them",   "this",   "that",  "these", "those", "item",
    "items", "object", "objects", "thing", "things", "held", "same"};

/// Parts that name where an object is opened, not which object (ignored when matching containers).
inline constexpr std::string_view part_words[] = {"door", "lid", "handle", "knob", "cap",
                                                              "cover", "top", "flap", "of"};

/// Objects whose lifting or removal opens something (`lift the lid` opens; `lift the box` takes).
inline constexpr std::string_view lid_words[] = {"lid", "cover", "cap", "door", "flap", "top", "seat", "hatch"};

/// Fillers skipped before a verb ("then carefully open ...").
inline constexpr std::string_view fillers[] = {"then", "also", "carefully", "gently", "now",   "first",
                                                         "next", "finally", "please", "slowly", "quickly", "just",
                                                         "again", "still", "and"};

/// Verbs after which "to the left/right/other hand" makes a hand-to-hand transfer.
inline constexpr std::string_view handover_verbs[] = {"hand", "give", "pass", "move", "switch", "transfer"};

/// The numeric value of a count word ("two" -> 2, "both" -> 2, "pair" -> 2), or 0.
[[nodiscard]] constexpr unsigned count_word(std::string_view w) noexcept {
  if (w == "two" || w == "both" || w == "2" || w == "pair") return 2;
  if (w == "three" || w == "3" || w == "several") return 3;
  if (w == "four" || w == "4") return 4;
  if (w == "five" || w == "5") return 5;
  return 0;
}

/// True when a verb entry's first word is `w`.
[[nodiscard]] constexpr bool is_verb_word(std::string_view w) noexcept {
  for (const verb_entry& v : verbs)
    if (v.first == w) return true;
  return false;
}

/// The base form of `w` when it is an inflection of a vocabulary verb ("grabbing" -> "grab",
/// "placed" -> "place", "picks" -> "pick", "took" -> "take"); empty when it is none.
[[nodiscard]] inline std::string verb_base(std::string_view w) {
  if (w.empty()) return {};
  if (is_verb_word(w)) return std::string(w);
  for (const auto& f : irregular_forms)
    if (f[0] == w) return std::string(f[1]);
  auto try_stem = [](std::string_view stem, std::string& out) {
    if (stem.size() < 2) return false;
    if (is_verb_word(stem)) { out = std::string(stem); return true; }
    std::string e(stem);
    e += 'e';
    if (is_verb_word(e)) { out = e; return true; }
    if (stem.size() >= 3 && stem[stem.size() - 1] == stem[stem.size() - 2]) {
      const std::string_view undoubled = stem.substr(0, stem.size() - 1);
      if (is_verb_word(undoubled)) { out = std::string(undoubled); return true; }
    }
    return false;
  };
  auto ends = [&](std::string_view suffix) {
    return w.size() > suffix.size() && w.substr(w.size() - suffix.size()) == suffix;
  };
  std::string out;
  if (ends("ing") && try_stem(w.substr(0, w.size() - 3), out)) return out;
  if (ends("ied")) {
    std::string y(w.substr(0, w.size() - 3));
    y += 'y';
    if (is_verb_word(y)) return y;
  }
  if (ends("ed") && try_stem(w.substr(0, w.size() - 2), out)) return out;
  if (ends("ies")) {
    std::string y(w.substr(0, w.size() - 3));
    y += 'y';
    if (is_verb_word(y)) return y;
  }
  if (ends("es") && is_verb_word(w.substr(0, w.size() - 2))) return std::string(w.substr(0, w.size() - 2));
  if (ends("s") && is_verb_word(w.substr(0, w.size() - 1))) return std::string(w.substr(0, w.size() - 1));
  return {};
}

/// A verb found in a token list.
struct verb_match {
  const verb_entry* entry = nullptr; ///< the vocabulary entry
  std::size_t end = 0;               ///< the token just past the verb (and its fixed words)
};

/// The longest vocabulary verb starting at token `i` and ending before `limit`, if any.
[[nodiscard]] inline std::optional<verb_match> match_verb(const token_list& t, std::size_t i, std::size_t limit) {
  const std::string base = verb_base(t.word(i));
  if (base.empty()) return std::nullopt;
  std::optional<verb_match> best;
  std::size_t best_len = 0;
  for (const verb_entry& v : verbs) {
    if (v.first != base) continue;
    std::size_t j = i + 1;
    std::string_view rest = v.rest;
    bool ok = true;
    std::size_t len = 1;
    while (!rest.empty()) {
      const std::size_t sp = rest.find(' ');
      const std::string_view w = rest.substr(0, sp);
      if (j >= limit || t.word(j) != w) { ok = false; break; }
      ++j;
      ++len;
      rest = sp == std::string_view::npos ? std::string_view{} : rest.substr(sp + 1);
    }
    if (ok && (!best || len > best_len)) {
      best = verb_match{&v, j};
      best_len = len;
    }
  }
  return best;
}

// ---------------------------------------------------------------------------------------------
// Noun phrases
// ---------------------------------------------------------------------------------------------

/// A noun phrase read from tokens: the normalized name and how it was introduced.
struct noun_phrase {
  std::string name;      ///< lower case, articles and determiners dropped, words joined by one space
  bool specific = true;  ///< false when introduced by an indefinite determiner ("a", "another", ...)
  unsigned count = 1;    ///< 2 or more for "two bottles", "both cups", "a pair of gloves"
  std::size_t begin = 0; ///< the first token read
  std::size_t end = 0;   ///< the token just past the phrase
};

/// True when every word of `name` is a placeholder word ("it", "the held item", "that object").
[[nodiscard]] inline bool is_placeholder(std::string_view name) noexcept {
  if (name.empty()) return false;
  std::size_t i = 0;
  while (i < name.size()) {
    std::size_t j = name.find(' ', i);
    if (j == std::string_view::npos) j = name.size();
    if (!one_of(name.substr(i, j - i), placeholder_words)) return false;
    i = j + 1;
  }
  return true;
}

/// Reads the noun phrase that starts at token `i` and ends before `limit`: skips determiners,
/// keeps words until a phrase stop or a separator; keeps "of"
/// inside ("bottle of coke", "lid of trash bin"). A lone "it" / "this" / "them" is kept as the name.
[[nodiscard]] inline noun_phrase read_noun_phrase(const token_list& t, std::size_t i, std::size_t limit) {
  noun_phrase np;
  np.begin = i;
  bool saw_definite = false;
  bool saw_indefinite = false;
  // leading determiners and counts
  while (i < limit && !t.separator(i)) {
    const std::string_view w = t.word(i);
    if (w == "pair" && t.word(i + 1) == "of") {
      np.count = std::max(np.count, 2u);
      i += 2;
      continue;
    }
    if (!one_of(w, determiners)) break;
    // a determiner used as a pronoun: "this", "that", "these", "those" with nothing after them
    const bool pronoun_like = (w == "this" || w == "that" || w == "these" || w == "those");
    const bool next_ends = i + 1 >= limit || t.separator(i + 1) || one_of(t.word(i + 1), phrase_stops);
    if (pronoun_like && next_ends) break;
    if (one_of(w, indefinite_determiners) || (w == "one" && !saw_definite)) saw_indefinite = true;
    if (w == "the" || w == "this" || w == "that" || w == "these" || w == "those" || w == "its" ||
        w == "their" || w == "his" || w == "her" || w == "my" || w == "your" || w == "our" || w == "same")
      saw_definite = true;
    if (const unsigned c = count_word(w); c > 0) np.count = std::max(np.count, c);
    ++i;
  }
  np.specific = saw_definite || !saw_indefinite;
  // the words of the phrase
  while (i < limit && !t.separator(i)) {
    const std::string_view w = t.word(i);
    if (w == "of") {
      // keep "of" only when a noun follows ("bottle of coke"), skipping its articles
      std::size_t j = i + 1;
      while (j < limit && (t.word(j) == "the" || t.word(j) == "a" || t.word(j) == "an")) ++j;
      if (np.name.empty() || j >= limit || t.separator(j) || one_of(t.word(j), phrase_stops)) break;
      np.name += " of";
      i = j;
      continue;
    }
    if (one_of(w, phrase_stops)) break;
    if (w == "the" || w == "a" || w == "an") { ++i; continue; }
    if (!np.name.empty()) np.name += ' ';
    np.name += w;
    ++i;
  }
  np.end = i;
  return np;
}

/// The normalized form of an object name: lower case, articles and determiners dropped.
[[nodiscard]] inline std::string normalize_name(std::string_view text) {
  const token_list t(text);
  std::string out;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const std::string_view w = t.word(i);
    if (w.empty() || one_of(w, determiners)) continue;
    if (!out.empty()) out += ' ';
    out += w;
  }
  return out;
}

/// The words of a normalized name.
[[nodiscard]] inline std::vector<std::string_view> words_of(std::string_view name) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < name.size()) {
    std::size_t j = name.find(' ', i);
    if (j == std::string_view::npos) j = name.size();
    if (j > i) out.push_back(name.substr(i, j - i));
    i = j + 1;
  }
  return out;
}

/// A crude singular of an English noun ("bottles" -> "bottle", "boxes" -> "box", "cherries" -> "cherry").
[[nodiscard]] inline std::string singular(std::string_view w) {
  auto ends = [&](std::string_view s) { return w.size() > s.size() + 1 && w.substr(w.size() - s.size()) == s; };
  if (ends("ies")) return std::string(w.substr(0, w.size() - 3)) + "y";
  if (ends("xes") || ends("ches") || ends("shes") || ends("sses")) return std::string(w.substr(0, w.size() - 2));
  if (ends("s") && !ends("ss")) return std::string(w.substr(0, w.size() - 1));
  return std::string(w);
}

/// The head noun of a name: the last word before "of" ("bottle of coke" -> "bottle"), else the last word.
[[nodiscard]] inline std::string head_noun(std::string_view name) {
  const auto ws = words_of(name);
  if (ws.empty()) return {};
  std::size_t head = ws.size() - 1;
  for (std::size_t k = 1; k < ws.size(); ++k)
    if (ws[k] == "of") { head = k - 1; break; }
  return singular(ws[head]);
}

/// True when `a` and `b` name the same object: equal, or the same head noun with the words of one
/// among the words of the other ("box" and "lunch box"; "coke bottle" and "bottle of coke"). A
/// placeholder or an empty name matches nothing here.
[[nodiscard]] inline bool names_match(std::string_view a, std::string_view b) {
  if (a.empty() || b.empty() || is_placeholder(a) || is_placeholder(b)) return false;
  if (a == b) return true;
  if (head_noun(a) != head_noun(b)) return false;
  auto subset = [](std::string_view x, std::string_view y) {
    const auto wy = words_of(y);
    for (std::string_view w : words_of(x)) {
      if (w == "of") continue;
      const std::string sw = singular(w);
      const bool found = std::any_of(wy.begin(), wy.end(), [&](std::string_view v) { return singular(v) == sw; });
      if (!found) return false;
    }
    return true;
  };
  return subset(a, b) || subset(b, a);
}

/// True when an opened object and a container reference share a word that is not a part name
/// ("microwave door" and "microwave"); an empty container (a bare "inside") matches any opening.
[[nodiscard]] inline bool container_matches(std::string_view opened, std::string_view container) {
  if (container.empty()) return true;
  if (opened.empty() || is_placeholder(container)) return false;
  const auto wc = words_of(container);
  for (std::string_view w : words_of(opened)) {
    if (one_of(w, part_words)) continue;
    const std::string sw = singular(w);
    if (std::any_of(wc.begin(), wc.end(), [&](std::string_view v) { return singular(v) == sw; })) return true;
  }
  return false;
}

// ---------------------------------------------------------------------------------------------
// "while holding [A]"
// ---------------------------------------------------------------------------------------------

/// A continuity phrase found in a text: the held object and the tokens and characters it spans.
struct holding_phrase {
  noun_phrase object;          ///< A
  std::size_t first_token = 0; ///< the first token of the phrase
  std::size_t end_token = 0;   ///< the token just past the phrase
  std::size_t char_begin = 0;  ///< where the phrase starts in the original text
  std::size_t char_end = 0;    ///< where it ends in the original text
};

/// Finds the first continuity phrase: "while (still) holding A", "(keep / still / continue) holding A",
/// "holding A, ..." at the start, "while keeping A in hand", "with A in (one / the right / ...) hand",
/// "while the (right / left / other) hand holds A".
[[nodiscard]] inline std::optional<holding_phrase> find_holding(const token_list& t) {
  const std::size_t n = t.size();
  auto finish = [&](std::size_t first, const noun_phrase& np, std::size_t end) {
    holding_phrase h;
    h.object = np;
    h.first_token = first;
    h.end_token = end;
    h.char_begin = t.begin(first);
    h.char_end = t.end(end - 1);
    return h;
  };
  auto lead_in = [&](std::size_t i) {
    // walk back over "while", "still", "keep", "continue", "continuing", "and"
    while (i > 0) {
      const std::string_view w = t.word(i - 1);
      if (w == "while" || w == "still" || w == "keep" || w == "continue" || w == "continuing" || w == "and" ||
          w == "whilst")
        --i;
      else
        break;
    }
    return i;
  };
  for (std::size_t i = 0; i < n; ++i) {
    const std::string_view w = t.word(i);
    if (w == "holding" || w == "grasping" || w == "gripping") {
      if (i > 0 && (t.word(i - 1) == "is" || t.word(i - 1) == "are" || t.word(i - 1) == "hand")) continue;
      std::size_t j = i + 1;
      if (t.word(j) == "onto" || (t.word(j) == "on" && t.word(j + 1) == "to")) j += t.word(j) == "onto" ? 1 : 2;
      const noun_phrase np = read_noun_phrase(t, j, n);
      if (np.name.empty()) continue;
      std::size_t end = np.end;
      // "holding A in the right hand" belongs to the phrase
      if (t.word(end) == "in" || t.word(end) == "with") {
        std::size_t k = end + 1;
        while (k < n && (t.word(k) == "the" || t.word(k) == "one" || t.word(k) == "right" || t.word(k) == "left" ||
                         t.word(k) == "other" || t.word(k) == "both" || t.word(k) == "two"))
          ++k;
        if (t.word(k) == "hand" || t.word(k) == "hands") end = k + 1;
      }
      const std::size_t first = lead_in(i);
      // only a phrase that starts the text, or follows "while"/"still"/"keep", is a continuity phrase;
      // "holding A" after a separator also counts ("..., holding the cup")
      const bool leads = first < i || i == 0 || t.separator(i - 1);
      if (!leads) continue;
      if (end < n && t.separator(end) && first == 0) ++end;  // "holding A, press ..."
      return finish(first, np, end);
    }
    if (w == "keeping" || (w == "keep" && t.word(i + 1) != "holding")) {
      const noun_phrase np = read_noun_phrase(t, i + 1, n);
      if (np.name.empty()) continue;
      std::size_t end = np.end;
      if (t.word(end) == "in") {
        std::size_t k = end + 1;
        while (k < n && (t.word(k) == "the" || t.word(k) == "one" || t.word(k) == "right" || t.word(k) == "left" ||
                         t.word(k) == "other"))
          ++k;
        if (t.word(k) != "hand") continue;
        end = k + 1;
      } else if (t.word(end) == "held" || t.word(end) == "grasped" || t.word(end) == "gripped") {
        end += 1;
      } else {
        continue;
      }
      return finish(lead_in(i), np, end);
    }
    if (w == "with" && i + 1 < n) {
      const noun_phrase np = read_noun_phrase(t, i + 1, n);
      if (np.name.empty() || t.word(np.end) != "in") continue;
      std::size_t k = np.end + 1;
      while (k < n && (t.word(k) == "the" || t.word(k) == "one" || t.word(k) == "right" || t.word(k) == "left" ||
                       t.word(k) == "other" || t.word(k) == "his" || t.word(k) == "her" || t.word(k) == "its"))
        ++k;
      if (t.word(k) != "hand") continue;
      std::size_t end = k + 1;
      if (end < n && t.separator(end) && i == 0) ++end;
      return finish(i, np, end);
    }
    if (w == "while" || w == "whilst") {
      std::size_t k = i + 1;
      if (t.word(k) == "the") ++k;
      if (t.word(k) == "right" || t.word(k) == "left" || t.word(k) == "other" || t.word(k) == "one") ++k;
      if (t.word(k) == "hand" && (t.word(k + 1) == "holds" || t.word(k + 1) == "keeps" || t.word(k + 1) == "grips")) {
        const noun_phrase np = read_noun_phrase(t, k + 2, n);
        if (np.name.empty()) continue;
        return finish(i, np, np.end);
      }
    }
  }
  return std::nullopt;
}

/// `text` without its continuity phrase (and the separator or space it leaves behind); `text`
/// itself when it has none.
[[nodiscard]] inline std::string without_holding_phrase(std::string_view text) {
  const token_list t(text);
  const auto h = find_holding(t);
  if (!h) return std::string(text);
  std::string out(text.substr(0, h->char_begin));
  std::string_view tail = text.substr(h->char_end);
  // trim the seam: no doubled spaces, no space before punctuation, no leading separator
  while (!out.empty() && (out.back() == ' ' || out.back() == ',')) out.pop_back();
  std::size_t k = 0;
  while (k < tail.size() && tail[k] == ' ') ++k;
  tail = tail.substr(k);
  if (out.empty()) {
    while (!tail.empty() && (tail.front() == ',' || tail.front() == ' ')) tail.remove_prefix(1);
    return std::string(tail);
  }
  if (!tail.empty() && tail.front() != ',' && tail.front() != '.' && tail.front() != ';') out += ' ';
  out += tail;
  return out;
}

} // namespace bimanual::detail::text
