#pragma once
/// @file
/// Internal: typed access into a parsed JSON document that knows its file and JSON path,
/// so every rejection names both. Not part of the public API.

#include <bimanual/core/geometry.hpp>
#include <bimanual/error.hpp>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <cstdint>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace bimanual::io::detail {

/// A short description of a JSON value for error messages ("a string \"x\"", "null", ...).
inline std::string describe_value(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return "null";
    case nlohmann::json::value_t::boolean: return j.get<bool>() ? "true" : "false";
    case nlohmann::json::value_t::string: {
      std::string s = j.get<std::string>();
      if (s.size() > 40) s = s.substr(0, 37) + "...";
      return "the string \"" + s + "\"";
    }
    case nlohmann::json::value_t::number_integer:
    case nlohmann::json::value_t::number_unsigned:
    case nlohmann::json::value_t::number_float: return "the number " + j.dump();
    case nlohmann::json::value_t::object: return "an object";
    case nlohmann::json::value_t::array: return "an array";
    default: return "an unsupported value";
  }
}

/// A position in a document: the value, its JSONPath, and the file it came from.
class node {
 public:
  /// Wraps `j`, found at `path` in `file`.
  node(const nlohmann::json& j, std::string path, const std::string& file) : j_(&j), path_(std::move(path)), file_(&file) {}

  /// The raw JSON value.
  [[nodiscard]] const nlohmann::json& json() const noexcept { return *j_; }
  /// The JSONPath of this value.
  [[nodiscard]] const std::string& path() const noexcept { return path_; }
  /// The file this value came from.
  [[nodiscard]] const std::string& file() const noexcept { return *file_; }

  /// Throws a parse_error at this value saying what was expected.
  [[noreturn]] void fail(const std::string& expected) const {
    throw parse_error(*file_, path_, expected, describe_value(*j_));
  }
  /// Throws a parse_error at this value with a custom "got" text.
  [[noreturn]] void fail(const std::string& expected, const std::string& got) const {
    throw parse_error(*file_, path_, expected, got);
  }

  /// Requires an object.
  const node& require_object() const {
    if (!j_->is_object()) fail("an object");
    return *this;
  }
  /// Requires an array.
  const node& require_array() const {
    if (!j_->is_array()) fail("an array");
    return *this;
  }

  /// The required field `key` of this object.
  [[nodiscard]] node at(std::string_view key) const {
    require_object();
    auto it = j_->find(key);
    if (it == j_->end()) throw parse_error(*file_, path_, "a field \"" + std::string(key) + "\"", "none");
    return node(*it, path_ + "." + std::string(key), *file_);
  }
  /// The optional field `key` (absent or null gives nothing).
  [[nodiscard]] std::optional<node> find(std::string_view key) const {
    require_object();
    auto it = j_->find(key);
    if (it == j_->end() || it->is_null()) return std::nullopt;
    return node(*it, path_ + "." + std::string(key), *file_);
  }
  /// True when the object has field `key` (even if null).
  [[nodiscard]] bool has(std::string_view key) const { return j_->is_object() && j_->contains(key); }

  /// Number of elements of this array.
  [[nodiscard]] std::size_t size() const {
    require_array();
    return j_->size();
  }
  /// Element `i` of this array.
  [[nodiscard]] node operator[](std::size_t i) const {
    require_array();
    return node((*j_)[i], path_ + "[" + std::to_string(i) + "]", *file_);
  }
  /// Calls `f(node)` for each element of this array.
  template <class F>
  void each(F&& f) const {
    const std::size_t n = size();
    for (std::size_t i = 0; i < n; ++i) f((*this)[i]);
  }

  /// A string.
  [[nodiscard]] std::string string() const {
    if (!j_->is_string()) fail("a string");
    return j_->get<std::string>();
  }
  /// A non-empty string.
  [[nodiscard]] std::string nonempty_string() const {
    std::string s = string();
    if (s.empty()) fail("a non-empty string");
    return s;
  }
  /// A boolean.
  [[nodiscard]] bool boolean() const {
    if (!j_->is_boolean()) fail("true or false");
    return j_->get<bool>();
  }
  /// A finite number.
  [[nodiscard]] double number() const {
    if (!j_->is_number()) fail("a number");
    const double v = j_->get<double>();
    if (!std::isfinite(v)) fail("a finite number", "a value out of range");
    return v;
  }
  /// A number that is finite and greater than zero.
  [[nodiscard]] double positive_number() const {
    const double v = number();
    if (!(v > 0.0)) fail("a number greater than 0");
    return v;
  }
  /// A number that is finite and at least zero.
  [[nodiscard]] double nonnegative_number() const {
    const double v = number();
    if (v < 0.0) fail("a number of at least 0");
    return v;
  }
  /// An integer (a JSON number with no fractional part that fits in 64 bits).
  [[nodiscard]] std::int64_t integer() const {
    if (j_->is_number_unsigned()) {  // nlohmann counts unsigned values as integers too: check them first
      const auto u = j_->get<std::uint64_t>();
      if (u > static_cast<std::uint64_t>(INT64_MAX)) fail("an integer that fits in 64 bits");
      return static_cast<std::int64_t>(u);
    }
    if (j_->is_number_integer()) return j_->get<std::int64_t>();
    fail("an integer");
  }
  /// A position [x, y, z] of three finite numbers.
  [[nodiscard]] Vec3 vec3() const {
    if (!j_->is_array() || j_->size() != 3) fail("an array of three numbers [x, y, z]");
    return {(*this)[0].number(), (*this)[1].number(), (*this)[2].number()};
  }
  /// An array of strings.
  [[nodiscard]] std::vector<std::string> strings() const {
    std::vector<std::string> out;
    each([&](const node& n) { out.push_back(n.string()); });
    return out;
  }

 private:
  const nlohmann::json* j_;
  std::string path_;
  const std::string* file_;
};

/// Line and column (1-based) of byte offset `pos` in `text`.
inline std::string line_column(std::string_view text, std::size_t pos) {
  std::size_t line = 1, col = 1;
  for (std::size_t i = 0; i < pos && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(col);
}

/// Builds a document from nlohmann's SAX events while tracking the JSONPath of the value being read,
/// so that a number too large for a double and a repeated key are rejected at their own path.
class locating_sax final : public nlohmann::json_sax<nlohmann::json> {
 public:
  /// Fills `root`; errors name `file` and positions in `text`.
  locating_sax(nlohmann::json& root, std::string_view text, const std::string& file) : root_(&root), text_(text), file_(&file) {}

  bool null() override { return value(nullptr); }
  bool boolean(bool v) override { return value(v); }
  bool number_integer(number_integer_t v) override { return value(v); }
  bool number_unsigned(number_unsigned_t v) override { return value(v); }
  bool number_float(number_float_t v, const string_t&) override { return value(v); }
  bool string(string_t& v) override { return value(std::move(v)); }
  bool binary(binary_t& v) override { return value(nlohmann::json::binary(v)); }
  bool start_object(std::size_t) override { return open(nlohmann::json::object(), false); }
  bool key(string_t& k) override {
    frame& f = stack_.back();
    const bool repeated = f.container->contains(k);
    f.key = std::move(k);
    if (repeated) {
      error_ = bimanual::parse_error(*file_, path(), "each key at most once in an object",
                                     "a second \"" + f.key + "\"");
      return false;
    }
    return true;
  }
  bool end_object() override { return close(); }
  bool start_array(std::size_t) override { return open(nlohmann::json::array(), true); }
  bool end_array() override { return close(); }
  bool parse_error(std::size_t position, const std::string& last_token, const nlohmann::json::exception& ex) override {
    const std::string where = line_column(text_, position ? position - 1 : 0);
    if (ex.id == 406) {  // a number that does not fit in a double
      error_ = bimanual::parse_error(*file_, path(), "a finite number",
                                     "the number " + last_token + ", out of range, at " + where);
      return false;
    }
    std::string what = ex.what();
    const auto colon = what.rfind(": ");
    const std::string reason = colon == std::string::npos ? what : what.substr(colon + 2);
    error_ = bimanual::parse_error(*file_, "$", "valid JSON", "invalid JSON at " + where + " (" + reason + ")");
    return false;
  }

  /// The error that stopped the parse, if any.
  [[nodiscard]] const std::optional<bimanual::parse_error>& error() const noexcept { return error_; }

 private:
  struct frame {
    nlohmann::json* container;
    bool is_array;
    std::size_t index = 0;
    std::string key;
  };

  /// The JSONPath of the value about to be read.
  [[nodiscard]] std::string path() const {
    std::string p = "$";
    for (const frame& f : stack_) p += f.is_array ? "[" + std::to_string(f.index) + "]" : "." + f.key;
    return p;
  }
  /// Stores `v` at the current position and returns where it went.
  nlohmann::json* place(nlohmann::json&& v) {
    if (stack_.empty()) {
      *root_ = std::move(v);
      return root_;
    }
    frame& f = stack_.back();
    if (f.is_array) {
      f.container->push_back(std::move(v));
      ++f.index;
      return &f.container->back();
    }
    return &((*f.container)[f.key] = std::move(v));
  }
  bool value(nlohmann::json&& v) {
    (void)place(std::move(v));
    return true;
  }
  bool open(nlohmann::json&& empty, bool is_array) {
    nlohmann::json* at = place(std::move(empty));
    // The index of an array element counts it once it is placed; keep the element's own index for paths inside it.
    if (!stack_.empty() && stack_.back().is_array) --stack_.back().index;
    stack_.push_back(frame{at, is_array, 0, {}});
    return true;
  }
  bool close() {
    stack_.pop_back();
    if (!stack_.empty() && stack_.back().is_array) ++stack_.back().index;
    return true;
  }

  nlohmann::json* root_;
  std::string_view text_;
  const std::string* file_;
  std::vector<frame> stack_;
  std::optional<bimanual::parse_error> error_;
};

/// Parses `text` (from `file`) into JSON. Invalid JSON is a parse_error at "$" naming the line and
/// column; a number too large for a double (such as 1e999) is a parse_error at its own JSON path; a
/// key repeated within one object is a parse_error at the repeated key's path.
[[nodiscard]] inline nlohmann::json parse_json(std::string_view text, const std::string& file) {
  nlohmann::json root;
  locating_sax sax(root, text, file);
  const bool ok = nlohmann::json::sax_parse(text.begin(), text.end(), &sax);
  if (!ok) {
    if (sax.error()) throw *sax.error();
    throw bimanual::parse_error(file, "$", "valid JSON", "invalid JSON");
  }
  return root;
}

/// Reads the whole file at `path`; a file that cannot be read is a file_error.
inline std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw file_error(path, "cannot open for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw file_error(path, "read failed");
  return ss.str();
}

/// Writes `text` to `path` through a temporary file renamed into place, so a failed write
/// never leaves a half-written file.
inline void write_text_file_atomically(const std::string& path, std::string_view text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw file_error(path, "cannot open for writing");
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.flush();
    if (!out) {
      out.close();
      std::remove(tmp.c_str());
      throw file_error(path, "write failed");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw file_error(path, "cannot replace: " + ec.message());
  }
}

/// Requires the root to be an object whose "format" is `tag`.
inline void require_format(const node& root, std::string_view tag) {
  root.require_object();
  if (!root.has("format"))
    throw parse_error(root.file(), "$", "a field \"format\" with the value \"" + std::string(tag) + "\"", "none");
  const node f = root.at("format");
  if (!f.json().is_string() || f.json().get<std::string>() != tag) f.fail("\"" + std::string(tag) + "\"");
}

} // namespace bimanual::io::detail
