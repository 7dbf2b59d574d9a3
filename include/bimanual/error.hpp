#pragma once
/// @file
/// The library's exception tree, for what a caller cannot continue from.
/// Planning outcomes (violations, "no plan", a rejected model answer) are plain values instead.

#include <stdexcept>
#include <string>
#include <utility>

namespace bimanual {

/// Base of every exception the library throws.
class error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A file (or text) that does not hold what it should: names the file, the JSON path and what was expected.
class parse_error : public error {
 public:
  /// `file` may be a path or a label such as "<model answer>"; `json_path` is "$", "$.agent.position[1]", ...
  parse_error(std::string file, std::string json_path, std::string expected, std::string got = {})
      : error(compose(file, json_path, expected, got)),
        file_(std::move(file)),
        json_path_(std::move(json_path)),
        expected_(std::move(expected)),
        got_(std::move(got)) {}

  /// The file (or source label) that was rejected.
  [[nodiscard]] const std::string& file() const noexcept { return file_; }
  /// Where in the document: a JSONPath such as "$.object_points[2].position".
  [[nodiscard]] const std::string& json_path() const noexcept { return json_path_; }
  /// What was expected there.
  [[nodiscard]] const std::string& expected() const noexcept { return expected_; }
  /// What was found instead (may be empty).
  [[nodiscard]] const std::string& got() const noexcept { return got_; }

 private:
  static std::string compose(const std::string& file, const std::string& path, const std::string& expected,
                             const std::string& got) {
    std::string m = file + ": " + path + ": expected " + expected;
    if (!got.empty()) m += ", got " + got;
    return m;
  }
  std::string file_, json_path_, expected_, got_;
};

/// A file that cannot be opened, read or written.
class file_error : public error {
 public:
  /// `what` says what went wrong with `path`.
  file_error(std::string path, const std::string& what) : error(path + ": " + what), path_(std::move(path)) {}
  /// The path involved.
  [[nodiscard]] const std::string& path() const noexcept { return path_; }

 private:
  std::string path_;
};

} // namespace bimanual
