#pragma once
/// @file
/// Shared helpers of the io/ tests: fixture paths, scratch files, error capture, deep equality.

#include <bimanual/core.hpp>
#include <bimanual/error.hpp>

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace io_test {

/// The repository root.
inline std::filesystem::path source_dir() { return std::filesystem::path(BIMANUAL_SOURCE_DIR); }

/// tests/data/io.
inline std::filesystem::path data_dir() { return source_dir() / "tests" / "data" / "io"; }

/// The path of the fixture `name` in tests/data/io, as a string.
inline std::string fixture(const std::string& name) { return (data_dir() / name).string(); }

/// The parsed JSON of the fixture `name`.
inline nlohmann::json fixture_json(const std::string& name) {
  std::ifstream in(fixture(name));
  REQUIRE_MESSAGE(in, "cannot open fixture " << name);
  return nlohmann::json::parse(in);
}

/// The whole text of the file at `path`.
inline std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE_MESSAGE(in, "cannot open " << path.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// A fresh directory under the system temporary directory, removed with its contents on destruction.
class scratch_dir {
 public:
  scratch_dir() {
    std::random_device rd;
    const auto base = std::filesystem::temp_directory_path();
    for (int attempt = 0; attempt < 100; ++attempt) {
      path_ = base / ("bimanual-io-test-" + std::to_string(rd()) + std::to_string(rd()));
      if (std::filesystem::create_directory(path_)) return;
    }
    FAIL("cannot create a scratch directory under " << base.string());
  }
  scratch_dir(const scratch_dir&) = delete;
  scratch_dir& operator=(const scratch_dir&) = delete;
  ~scratch_dir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  /// The path of `name` inside the directory, as a string.
  [[nodiscard]] std::string file(const std::string& name) const { return (path_ / name).string(); }
  /// The directory.
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

 private:
  std::filesystem::path path_;
};

/// Runs `f` and returns the parse_error it throws; fails the test when it throws none.
template <class F>
bimanual::parse_error expect_parse_error(F&& f) {
  std::optional<bimanual::parse_error> caught;
  try {
    f();
  } catch (const bimanual::parse_error& e) {
    caught = e;
  }
  REQUIRE_MESSAGE(caught.has_value(), "expected a parse_error, none was thrown");
  return *caught;
}

/// Checks the three parts of a parse_error and that its message carries them.
inline void check_error(const bimanual::parse_error& e, const std::string& file, const std::string& json_path,
                        const std::string& expected) {
  INFO("message: " << std::string(e.what()));
  CHECK(e.file() == file);
  CHECK(e.json_path() == json_path);
  CHECK(e.expected() == expected);
  const std::string what = e.what();
  CHECK(what.find(file) != std::string::npos);
  CHECK(what.find(json_path) != std::string::npos);
  CHECK(what.find(expected) != std::string::npos);
}

/// Checks that two poses are identical.
inline void check_equal(const bimanual::Pose& a, const bimanual::Pose& b) {
  CHECK(a.position == b.position);
  CHECK(a.heading_deg == b.heading_deg);
}

/// Checks that two scenes are identical, field by field.
inline void check_equal(const bimanual::Scene& a, const bimanual::Scene& b) {
  CHECK(a.name == b.name);
  CHECK(a.label == b.label);
  CHECK(a.commands == b.commands);
  check_equal(a.agent, b.agent);
  CHECK(a.body.sample_radius == b.body.sample_radius);
  CHECK(a.body.mid_half_width == b.body.mid_half_width);
  CHECK(a.body.stance_offset == b.body.stance_offset);
  CHECK(a.hands.right == b.hands.right);
  CHECK(a.hands.left == b.hands.left);
  REQUIRE(a.object_points.size() == b.object_points.size());
  for (std::size_t i = 0; i < a.object_points.size(); ++i) {
    INFO("object point " << i);
    const auto& x = a.object_points[i];
    const auto& y = b.object_points[i];
    CHECK(x.id == y.id);
    CHECK(x.label == y.label);
    CHECK(x.position == y.position);
    REQUIRE(x.stance.has_value() == y.stance.has_value());
    if (x.stance) check_equal(*x.stance, *y.stance);
  }
  REQUIRE(a.interaction_points.size() == b.interaction_points.size());
  for (std::size_t i = 0; i < a.interaction_points.size(); ++i) {
    INFO("interaction point " << i);
    const auto& x = a.interaction_points[i];
    const auto& y = b.interaction_points[i];
    CHECK(x.id == y.id);
    CHECK(x.position == y.position);
    CHECK(x.descriptor.object == y.descriptor.object);
    CHECK(x.descriptor.part == y.descriptor.part);
    CHECK(x.descriptor.attributes == y.descriptor.attributes);
    CHECK(x.descriptor.affordances == y.descriptor.affordances);
    CHECK(x.descriptor.status == y.descriptor.status);
  }
}

/// Checks that two hand actions are identical.
inline void check_equal(const bimanual::HandAction& a, const bimanual::HandAction& b) {
  CHECK(a.action == b.action);
  CHECK(a.point == b.point);
  CHECK(a.reason == b.reason);
}

/// Checks that two plans are identical, field by field.
inline void check_equal(const bimanual::Plan& a, const bimanual::Plan& b) {
  CHECK(a.scene == b.scene);
  CHECK(a.task == b.task);
  REQUIRE(a.subgoals.size() == b.subgoals.size());
  for (std::size_t i = 0; i < a.subgoals.size(); ++i) {
    INFO("subgoal " << i);
    const auto& x = a.subgoals[i];
    const auto& y = b.subgoals[i];
    CHECK(x.object_point == y.object_point);
    CHECK(x.goal == y.goal);
    CHECK(x.skill == y.skill);
    REQUIRE(x.tuples.size() == y.tuples.size());
    for (std::size_t k = 0; k < x.tuples.size(); ++k) {
      INFO("tuple " << k);
      check_equal(x.tuples[k].right, y.tuples[k].right);
      check_equal(x.tuples[k].left, y.tuples[k].left);
    }
  }
}

/// Every regular file under `dir` (recursively when `recursive`) whose name ends in ".json", sorted.
inline std::vector<std::filesystem::path> json_files(const std::filesystem::path& dir, bool recursive) {
  std::vector<std::filesystem::path> out;
  if (!std::filesystem::is_directory(dir)) return out;
  auto take = [&](const std::filesystem::directory_entry& e) {
    if (e.is_regular_file() && e.path().extension() == ".json") out.push_back(e.path());
  };
  if (recursive)
    for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) take(e);
  else
    for (const auto& e : std::filesystem::directory_iterator(dir)) take(e);
  std::sort(out.begin(), out.end());
  return out;
}

} // namespace io_test
