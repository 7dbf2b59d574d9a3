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
    if (j_->is_number_integer()) return j_->get<std::int64_t>();
    if (j_->is_number_unsigned()) {
      const auto u = j_->get<std::uint64_t>();
      if (u > static_cast<std::uint64_t>(INT64_MAX)) fail("an integer that fits in 64 bits");
      return static_cast<std::int64_t>(u);
    }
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

/// Parses `text` (from `file`) into JSON; invalid JSON is a parse_error at "$" naming line and column.
inline nlohmann::json parse_json(std::string_view text, const std::string& file) {
  try {
    return nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::parse_error& e) {
    std::string what = e.what();
    const auto colon = what.rfind(": ");
    const std::string reason = colon == std::string::npos ? what : what.substr(colon + 2);
    throw parse_error(file, "$", "valid JSON", "invalid JSON at " + line_column(text, e.byte ? e.byte - 1 : 0) + " (" + reason + ")");
  }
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
