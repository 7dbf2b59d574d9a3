#pragma once
/// @file
/// Skill files ("format": "bimanual-skill/1"): parse one, load one, load a folder into a
/// SkillLibrary, and write one back. docs/skills.md lists every field.

#include <bimanual/core/points.hpp>
#include <bimanual/error.hpp>
#include <bimanual/io/detail/reader.hpp>
#include <bimanual/skills/skill.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

namespace bimanual {

/// The format tag every skill file carries.
inline constexpr std::string_view skill_format = "bimanual-skill/1";

/// An ordered set of skill prototypes with unique names (compared case-insensitively).
class SkillLibrary {
 public:
  SkillLibrary() = default;

  /// Adds `skill`; a name already present (case-insensitively) is an error naming both sources.
  void add(SkillPrototype skill) {
    if (const SkillPrototype* old = find(skill.name)) {
      const std::string where = old->source.empty() ? std::string("an earlier skill") : old->source;
      throw parse_error(skill.source.empty() ? std::string("<skill>") : skill.source, "$.name",
                        "a skill name not already used", "\"" + skill.name + "\", already defined in " + where);
    }
    skills_.push_back(std::move(skill));
  }

  /// The skill named `name` (case-insensitive), or null.
  [[nodiscard]] const SkillPrototype* find(std::string_view name) const noexcept {
    for (const auto& s : skills_)
      if (iequals(s.name, name)) return &s;
    return nullptr;
  }
  /// True when a skill is named `name` (case-insensitive).
  [[nodiscard]] bool contains(std::string_view name) const noexcept { return find(name) != nullptr; }

  /// All skills, in the order they were added (for a folder: by file name).
  [[nodiscard]] const std::vector<SkillPrototype>& skills() const noexcept { return skills_; }
  /// Skill `i`.
  [[nodiscard]] const SkillPrototype& operator[](std::size_t i) const noexcept { return skills_[i]; }
  /// Number of skills.
  [[nodiscard]] std::size_t size() const noexcept { return skills_.size(); }
  /// True when there is no skill.
  [[nodiscard]] bool empty() const noexcept { return skills_.empty(); }
  /// First skill.
  [[nodiscard]] auto begin() const noexcept { return skills_.begin(); }
  /// Past the last skill.
  [[nodiscard]] auto end() const noexcept { return skills_.end(); }

 private:
  std::vector<SkillPrototype> skills_;
};

namespace detail {

/// The primitive list as an error message shows it.
inline constexpr std::string_view skill_primitive_names =
    "one of idle, grasp, release, put, press, push, pull, lift, rotate, pour";

/// An optional array of non-empty strings.
[[nodiscard]] inline std::vector<std::string> skill_strings(const io::detail::node& obj, std::string_view key) {
  std::vector<std::string> out;
  if (const auto f = obj.find(key)) f->each([&](const io::detail::node& n) { out.push_back(n.nonempty_string()); });
  return out;
}

/// One hand's step {action, point?, reason?}.
[[nodiscard]] inline TemplateAction template_action_from_json(const io::detail::node& n) {
  n.require_object();
  TemplateAction a;
  const io::detail::node action = n.at("action");
  const std::string name = action.string();
  const auto p = parse_primitive(name);
  if (!p) action.fail(std::string(skill_primitive_names));
  a.action = *p;
  if (const auto point = n.find("point")) {
    const std::string t = point->json().is_string() ? point->json().get<std::string>() : std::string();
    if (!point->json().is_string() || !is_point_template(t))
      point->fail("a point template such as \"<held item>\" (text in angle brackets) or null");
    a.point = t;
  }
  if (!a.point && a.action != Primitive::idle && a.action != Primitive::release)
    throw parse_error(n.file(), n.path() + ".point", "a point template for \"" + name + "\" (only idle and release may name none)",
                      n.has("point") ? "null" : "none");
  if (const auto r = n.find("reason")) a.reason = r->string();
  return a;
}

/// H: {right, left}, each free, holding or any.
[[nodiscard]] inline HandPreconditions hands_from_json(const io::detail::node& n) {
  n.require_object();
  auto one = [&](std::string_view key) {
    const io::detail::node v = n.at(key);
    const auto r = parse_hand_requirement(v.string());
    if (!r) v.fail("one of free, holding, any");
    return *r;
  };
  HandPreconditions h;
  h.right = one("right");
  h.left = one("left");
  return h;
}

} // namespace detail

/// Validates and converts a parsed skill document; the skill's `source` is the node's file.
/// Unknown fields are ignored. Throws parse_error.
[[nodiscard]] inline SkillPrototype skill_from_json(const io::detail::node& root) {
  io::detail::require_format(root, skill_format);
  SkillPrototype s;
  s.source = root.file();
  s.name = root.at("name").nonempty_string();
  {
    const io::detail::node c = root.at("coordination");
    const auto v = parse_coordination(c.string());
    if (!v) c.fail("one of unimanual, bimanual_same_object, bimanual_separate_objects");
    s.coordination = *v;
  }
  {
    const io::detail::node seq = root.at("sequence");
    seq.require_array();
    if (seq.size() == 0) seq.fail("a non-empty array of tuples {right, left}", "an empty array");
    seq.each([&](const io::detail::node& t) {
      t.require_object();
      TemplateTuple tuple;
      tuple.right = detail::template_action_from_json(t.at("right"));
      tuple.left = detail::template_action_from_json(t.at("left"));
      s.sequence.push_back(std::move(tuple));
    });
  }
  {
    const io::detail::node pts = root.at("point_templates");
    pts.require_array();
    if (pts.size() == 0) pts.fail("a non-empty array of descriptor strings", "an empty array");
    pts.each([&](const io::detail::node& n) {
      std::string text = n.nonempty_string();
      const DescriptorTemplateResult d = parse_descriptor_template(text);
      if (!d.value) n.fail(d.error, "\"" + text + "\"");
      s.point_templates.push_back(std::move(text));
    });
  }
  s.hands = detail::hands_from_json(root.at("hands"));
  if (const auto d = root.find("description")) s.description = d->string();
  s.aliases = detail::skill_strings(root, "aliases");
  s.tags = detail::skill_strings(root, "tags");
  return s;
}

/// Parses and validates skill text; `source_label` (a path or a label) is the "file" of every error.
[[nodiscard]] inline SkillPrototype parse_skill(std::string_view json_text, const std::string& source_label) {
  const nlohmann::json j = io::detail::parse_json(json_text, source_label);
  return skill_from_json(io::detail::node(j, "$", source_label));
}

/// Reads and validates the skill file at `path`. Throws file_error or parse_error.
[[nodiscard]] inline SkillPrototype load_skill(const std::string& path) {
  return parse_skill(io::detail::read_text_file(path), path);
}

/// The `*.json` files directly in `folder`, sorted by file name. Throws file_error when the folder
/// cannot be listed.
[[nodiscard]] inline std::vector<std::filesystem::path> skill_files(const std::filesystem::path& folder) {
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec)) throw file_error(folder.string(), "not a readable folder");
  std::vector<std::filesystem::path> files;
  std::filesystem::directory_iterator it(folder, ec), end;
  if (ec) throw file_error(folder.string(), "cannot list: " + ec.message());
  for (; it != end; it.increment(ec)) {
    if (ec) throw file_error(folder.string(), "cannot list: " + ec.message());
    const auto& p = it->path();
    if (p.extension() == ".json" && it->is_regular_file(ec)) files.push_back(p);
  }
  std::sort(files.begin(), files.end(),
            [](const auto& a, const auto& b) { return a.filename().string() < b.filename().string(); });
  return files;
}

/// Loads every `*.json` file directly in `folder`, in file-name order, into one library. Any bad
/// file, a folder without skill files, or two files with the same skill name (both are named)
/// throws; nothing half-loaded is returned.
[[nodiscard]] inline SkillLibrary load_skill_library(const std::filesystem::path& folder) {
  const auto files = skill_files(folder);
  if (files.empty()) throw file_error(folder.string(), "holds no *.json skill files");
  SkillLibrary lib;
  for (const auto& f : files) lib.add(load_skill(f.string()));
  return lib;
}

/// The skill as a JSON document whose keys keep the documented order (format first); empty
/// optional fields are left out.
[[nodiscard]] inline nlohmann::ordered_json skill_to_json(const SkillPrototype& s) {
  using J = nlohmann::ordered_json;
  auto action = [](const TemplateAction& a) {
    J j = J::object();
    j["action"] = std::string(to_string(a.action));
    j["point"] = a.point ? J(*a.point) : J(nullptr);
    if (!a.reason.empty()) j["reason"] = a.reason;
    return j;
  };
  J j = J::object();
  j["format"] = std::string(skill_format);
  j["name"] = s.name;
  if (!s.description.empty()) j["description"] = s.description;
  if (!s.aliases.empty()) j["aliases"] = s.aliases;
  j["coordination"] = std::string(to_string(s.coordination));
  J seq = J::array();
  for (const auto& t : s.sequence) seq.push_back(J{{"right", action(t.right)}, {"left", action(t.left)}});
  j["sequence"] = std::move(seq);
  j["point_templates"] = s.point_templates;
  j["hands"] = J{{"right", std::string(to_string(s.hands.right))}, {"left", std::string(to_string(s.hands.left))}};
  if (!s.tags.empty()) j["tags"] = s.tags;
  return j;
}

/// Writes the skill to `path` (2-space indent, trailing newline) through a temporary file renamed
/// into place.
inline void save_skill(const std::string& path, const SkillPrototype& s) {
  std::string text;
  try {
    text = skill_to_json(s).dump(2) + "\n";
  } catch (const nlohmann::json::type_error& e) {
    throw error(path + ": cannot write: " + e.what());
  }
  io::detail::write_text_file_atomically(path, text);
}

} // namespace bimanual
