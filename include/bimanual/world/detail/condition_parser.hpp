#pragma once
/// @file
/// Internal: the tokenizer and recursive-descent parser of the world condition language.
/// Included by world/conditions.hpp after the compiled types; not part of the public API.

#include <bimanual/core/hand.hpp>
#include <bimanual/error.hpp>

#include <cstddef>
#include <string>
#include <string_view>

namespace bimanual::detail {

/// True for the characters of a bare word: letters, digits, '_' and '-'.
[[nodiscard]] constexpr bool is_condition_word_char(char c) noexcept {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
}

/// True when `s` is a non-empty bare word (letters, digits, '_', '-').
[[nodiscard]] constexpr bool is_condition_plain_word(std::string_view s) noexcept {
  if (s.empty()) return false;
  for (char c : s)
    if (!is_condition_word_char(c)) return false;
  return true;
}

/// One token of a condition text.
struct condition_token {
  /// What the token is.
  enum class kind : unsigned char { word, quoted, number, dot, equals, not_equals, assign, colon, end, bad };
  kind type = kind::end;  ///< what the token is
  std::string_view text;  ///< its text (without the quotes of a quoted word)
  std::size_t column = 1; ///< 1-based column where it starts
};

/// The parser of one text. Throws parse_error naming the file, the JSON path and the text.
class condition_parser {
 public:
  condition_parser(std::string_view text, WorldSymbols& symbols, const ConditionScope& scope, const std::string& file,
                   const std::string& json_path)
      : text_(text), symbols_(&symbols), scope_(&scope), file_(&file), path_(&json_path) {
    advance();
    advance();
  }

  /// The whole text as one condition.
  Condition condition() {
    expected_ = "a condition such as \"microwave.door == open\", \"lunch_box in microwave\", \"any in fridge\" or "
                "\"not cup held\"";
    if (cur_.type == condition_token::kind::end) fail("an empty text");
    Condition c = parse_condition();
    expect_end();
    c.text = std::string(text_);
    return c;
  }

  /// The whole text as one assignment.
  Assignment assignment() {
    expected_ = "an effect such as \"microwave.door = open\" or \"each in microwave: temperature = hot\"";
    if (cur_.type == condition_token::kind::end) fail("an empty text");
    Assignment a;
    if (is_keyword("each") && next_.type == condition_token::kind::word && (next_.text == "in" || next_.text == "on")) {
      advance();
      a.kind = cur_.text == "in" ? Assignment::Kind::each_in : Assignment::Kind::each_on;
      advance();
      a.target = object("the container after \"each " + std::string(a.kind == Assignment::Kind::each_in ? "in" : "on") + "\"");
      if (cur_.type != condition_token::kind::colon) fail_here("\":\" after the container");
      advance();
      a.key = key();
    } else {
      a.target = object("an object");
      if (cur_.type != condition_token::kind::dot) fail_here("\".KEY = VALUE\" after the object");
      advance();
      a.key = key();
    }
    if (cur_.type == condition_token::kind::equals)
      fail_here("\"=\" (an effect assigns with =; == compares, in conditions)");
    if (cur_.type != condition_token::kind::assign) fail_here("\"=\" after the key");
    advance();
    a.value = operand();
    expect_end();
    a.text = std::string(text_);
    return a;
  }

 private:
  using kind = condition_token::kind;

  Condition parse_condition() {
    if (is_keyword("not") && next_.type != kind::dot) {
      advance();
      if (cur_.type == kind::end) fail_here("a condition after \"not\"");
      Condition c = parse_condition();
      c.negated = !c.negated;
      return c;
    }
    Condition c;
    if (is_keyword("any") && next_.type == kind::word && (next_.text == "in" || next_.text == "on")) {
      advance();
      c.kind = cur_.text == "in" ? Condition::Kind::any_in : Condition::Kind::any_on;
      advance();
      c.subject = object("an object after \"any " + std::string(c.kind == Condition::Kind::any_in ? "in" : "on") + "\"");
      return c;
    }
    if (is_keyword("empty") && (next_.type == kind::word || next_.type == kind::quoted)) {
      advance();
      c.kind = Condition::Kind::empty;
      c.subject = object("an object after \"empty\"");
      return c;
    }
    c.subject = object("an object");
    if (cur_.type == kind::dot) {
      advance();
      c.key = key();
      if (cur_.type == kind::assign) fail_here("== or != (a single \"=\" assigns, in effects; a condition compares)");
      if (cur_.type != kind::equals && cur_.type != kind::not_equals) fail_here("== or != after the key");
      c.kind = cur_.type == kind::equals ? Condition::Kind::equals : Condition::Kind::not_equals;
      advance();
      c.value = operand();
      return c;
    }
    if (cur_.type == kind::word && (cur_.text == "in" || cur_.text == "on")) {
      c.kind = cur_.text == "in" ? Condition::Kind::in : Condition::Kind::on;
      advance();
      c.target = object("an object after \"" + std::string(c.kind == Condition::Kind::in ? "in" : "on") + "\"");
      return c;
    }
    if (cur_.type == kind::word && cur_.text == "held") {
      c.kind = Condition::Kind::held;
      advance();
      return c;
    }
    if (cur_.type == kind::word && cur_.text == "held_by") {
      c.kind = Condition::Kind::held_by;
      advance();
      const auto h = cur_.type == kind::word ? parse_hand(cur_.text) : std::nullopt;
      if (!h) fail_here("right or left after \"held_by\"");
      c.hand = *h;
      advance();
      return c;
    }
    fail_here("\".KEY == VALUE\", \"in OBJ\", \"on OBJ\", \"held\" or \"held_by right|left\" after the object");
  }

  /// An object name, `self` or `held`.
  ObjectRef object(const std::string& what) {
    if (cur_.type != kind::word && cur_.type != kind::quoted) fail_here(what);
    const condition_token t = cur_;
    advance();
    if (t.type == kind::word && t.text == "self") {
      if (scope_->self == no_object) fail("\"self\" in " + std::string(scope_->place) + ", where it names no object");
      return ObjectRef{ObjectRef::Kind::named, scope_->self};
    }
    if (t.type == kind::word && t.text == "held") {
      if (!scope_->allow_held) fail("\"held\" in " + std::string(scope_->place) + ", where no hand acts");
      return ObjectRef{ObjectRef::Kind::held, 0};
    }
    const auto o = symbols_->find_object(t.text);
    if (!o)
      throw parse_error(*file_, *path_, "an object named in world.objects or by an interaction point",
                        "\"" + std::string(t.text) + "\" in \"" + std::string(text_) + "\"");
    return ObjectRef{ObjectRef::Kind::named, *o};
  }

  /// A state key: a bare word.
  key_id key() {
    if (cur_.type != kind::word) fail_here("a key (a bare word such as door, power or contains)");
    const key_id k = symbols_->intern_key(cur_.text);
    advance();
    return k;
  }

  /// A literal value (bare word, number or 'quoted text') or OBJ.KEY.
  Operand operand() {
    Operand v;
    if ((cur_.type == kind::word || cur_.type == kind::quoted) && next_.type == kind::dot) {
      v.is_key = true;
      v.object = object("an object");
      advance(); // the dot
      v.key = key();
      return v;
    }
    if (cur_.type != kind::word && cur_.type != kind::quoted && cur_.type != kind::number)
      fail_here("a value (a bare word such as open, a number, 'quoted text' or OBJ.KEY)");
    v.value = symbols_->intern_value(cur_.text);
    advance();
    return v;
  }

  [[nodiscard]] bool is_keyword(std::string_view w) const noexcept { return cur_.type == kind::word && cur_.text == w; }

  void expect_end() {
    if (cur_.type != kind::end) fail_here("the end of the text");
  }

  [[noreturn]] void fail(const std::string& detail) const {
    throw parse_error(*file_, *path_, expected_, "\"" + std::string(text_) + "\" (" + detail + ")");
  }

  [[noreturn]] void fail_here(const std::string& wanted) const {
    std::string found;
    switch (cur_.type) {
      case kind::end: found = "the end of the text"; break;
      case kind::bad: found = "the character '" + std::string(cur_.text) + "'"; break;
      default: found = "\"" + std::string(cur_.text) + "\""; break;
    }
    if (cur_.type == kind::bad && cur_.text == "'") found = "an unterminated quote";
    fail("at column " + std::to_string(cur_.column) + ": " + found + " where " + wanted + " should be");
  }

  void advance() {
    cur_ = next_;
    next_ = lex();
  }

  condition_token lex() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t')) ++pos_;
    condition_token t;
    t.column = pos_ + 1;
    if (pos_ >= text_.size()) {
      t.type = kind::end;
      return t;
    }
    const char c = text_[pos_];
    const auto two = [&](char second) { return pos_ + 1 < text_.size() && text_[pos_ + 1] == second; };
    if (c == '=' && two('=')) return sym(t, kind::equals, 2);
    if (c == '!' && two('=')) return sym(t, kind::not_equals, 2);
    if (c == '=') return sym(t, kind::assign, 1);
    if (c == '.') return sym(t, kind::dot, 1);
    if (c == ':') return sym(t, kind::colon, 1);
    if (c == '\'') {
      const std::size_t close = text_.find('\'', pos_ + 1);
      if (close == std::string_view::npos || close == pos_ + 1) {
        t.type = kind::bad;
        t.text = text_.substr(pos_, 1);
        pos_ = text_.size();
        return t;
      }
      t.type = kind::quoted;
      t.text = text_.substr(pos_ + 1, close - pos_ - 1);
      pos_ = close + 1;
      return t;
    }
    if (is_condition_word_char(c)) {
      std::size_t end = pos_;
      while (end < text_.size() && is_condition_word_char(text_[end])) ++end;
      std::string_view run = text_.substr(pos_, end - pos_);
      const bool integer = is_integer_text(run);
      if (integer && end + 1 < text_.size() && text_[end] == '.' && text_[end + 1] >= '0' && text_[end + 1] <= '9') {
        ++end;
        while (end < text_.size() && text_[end] >= '0' && text_[end] <= '9') ++end;
      }
      t.type = integer ? kind::number : kind::word;
      t.text = text_.substr(pos_, end - pos_);
      pos_ = end;
      return t;
    }
    t.type = kind::bad;
    t.text = text_.substr(pos_, 1);
    pos_ = text_.size();
    return t;
  }

  /// True for "12" or "-3": an optional minus and digits only.
  [[nodiscard]] static bool is_integer_text(std::string_view s) noexcept {
    std::size_t i = (!s.empty() && s[0] == '-') ? 1 : 0;
    if (i >= s.size()) return false;
    for (; i < s.size(); ++i)
      if (s[i] < '0' || s[i] > '9') return false;
    return true;
  }

  condition_token sym(condition_token t, kind k, std::size_t n) {
    t.type = k;
    t.text = text_.substr(pos_, n);
    pos_ += n;
    return t;
  }

  std::string_view text_;
  WorldSymbols* symbols_;
  const ConditionScope* scope_;
  const std::string* file_;
  const std::string* path_;
  std::string expected_;
  std::size_t pos_ = 0;
  condition_token cur_, next_;
};

} // namespace bimanual::detail
