#pragma once
/// @file
/// What the command-line tools share: reading the command line (`--name VALUE` and `--name=VALUE`),
/// number arguments, and loading a scene file with its optional world truth and navigation grid.
#include <bimanual/core/scene.hpp>
#include <bimanual/io/detail/reader.hpp>
#include <bimanual/io/navigation.hpp>
#include <bimanual/io/scene.hpp>
#include <bimanual/io/world.hpp>
#include <bimanual/world/truth.hpp>

#include <nlohmann/json.hpp>

#include <charconv>
#include <cstddef>
#include <exception>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>

namespace bimanual_tool {

/// Walks a command line one argument at a time; `--name=value` and `--name value` both give values.
class ArgumentCursor {
 public:
  /// The arguments of `argv` after the program name; `program` prefixes messages.
  ArgumentCursor(int argc, char** argv, std::string_view program) : argc_(argc), argv_(argv), program_(program) {}

  /// Moves to the next argument; false when there is none.
  bool next() {
    if (++i_ >= argc_) return false;
    raw_ = argv_[i_];
    name_ = raw_;
    inline_value_.reset();
    if (raw_.starts_with("--") && raw_.find('=') != std::string_view::npos) {
      name_ = raw_.substr(0, raw_.find('='));
      inline_value_ = std::string(raw_.substr(raw_.find('=') + 1));
    }
    return true;
  }
  /// The argument's name: "--scene" for "--scene=x".
  [[nodiscard]] std::string_view name() const noexcept { return name_; }
  /// The argument as given.
  [[nodiscard]] std::string_view raw() const noexcept { return raw_; }
  /// The argument's value (inline, or the next argument); false, after saying so, when there is none.
  bool value(std::string& out) {
    if (inline_value_) {
      out = *inline_value_;
      return true;
    }
    if (i_ + 1 >= argc_) {
      std::cerr << program_ << ": " << name_ << " needs a value\n";
      return false;
    }
    out = argv_[++i_];
    return true;
  }
  /// Says that the argument is unknown; returns false.
  bool unknown() const {
    std::cerr << program_ << ": unknown argument '" << raw_ << "'\n";
    return false;
  }

 private:
  int argc_;
  char** argv_;
  std::string_view program_;
  int i_ = 0;
  std::string_view raw_;
  std::string_view name_;
  std::optional<std::string> inline_value_;
};

/// A whole number written in `text` (digits only); false when it is not one.
inline bool parse_count(std::string_view text, std::size_t& out) {
  std::size_t v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || text.empty()) return false;
  out = v;
  return true;
}

/// A number from 0 to 1 written in `text`; false when it is not one.
inline bool parse_unit(std::string_view text, double& out) {
  try {
    std::size_t used = 0;
    const double v = std::stod(std::string(text), &used);
    if (used != text.size() || !(v >= 0.0 && v <= 1.0)) return false;
    out = v;
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

/// A scene file's scene, world truth and navigation grid.
struct LoadedScene {
  std::string path;                                ///< the file
  bimanual::Scene scene;                           ///< the scene
  std::optional<bimanual::WorldTruth> world;       ///< its world truth, when it has a "world" section
  std::optional<bimanual::NavigationGrid> grid;    ///< its navigation grid, when it has one
};

/// Loads a scene document once: scene, world truth (optional) and navigation grid (optional). Throws
/// `bimanual::error` naming the file, the JSON path and what was expected.
inline LoadedScene load_scene_file(const std::string& path) {
  namespace io = bimanual::io;
  const nlohmann::json j = io::detail::parse_json(io::detail::read_text_file(path), path);
  const io::detail::node root(j, "$", path);
  LoadedScene s;
  s.path = path;
  s.scene = io::scene_from_json(root);
  s.world = io::optional_world_from_json(root, s.scene);
  s.grid = io::navigation_from_json(root);
  return s;
}

} // namespace bimanual_tool
