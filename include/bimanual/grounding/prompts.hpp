#pragma once
/// @file
/// The vision-model prompts of VPG and the readers of their answers: naming the task-relevant objects
/// of an overview image (guided by the scene label and the command list), and describing the numbered
/// marks of a Set-of-Marks close-up (object, part, attributes, affordances, siblings) through a JSON
/// Schema. Answers are data to check: every reader rejects what does not fit with a parse_error that
/// names the answer, the JSON path and what was expected.

#include <bimanual/core/points.hpp>
#include <bimanual/core/primitive.hpp>
#include <bimanual/error.hpp>
#include <bimanual/grounding/image.hpp>
#include <bimanual/io/detail/reader.hpp>
#include <bimanual/io/json.hpp>
#include <bimanual/model/concepts.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstddef>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace bimanual {

/// The source label of object-naming answers in errors.
inline constexpr std::string_view object_names_answer = "<model answer: object names>";
/// The source label of Set-of-Marks answers in errors.
inline constexpr std::string_view mark_descriptors_answer = "<model answer: mark descriptors>";

/// `text` without surrounding blanks and without a Markdown code fence (```json ... ```), as models
/// asked for JSON without an enforced schema often answer.
[[nodiscard]] inline std::string_view strip_code_fence(std::string_view text) noexcept {
  const auto blank = [](char c) { return c == ' ' || c == '\n' || c == '\r' || c == '\t'; };
  while (!text.empty() && blank(text.front())) text.remove_prefix(1);
  while (!text.empty() && blank(text.back())) text.remove_suffix(1);
  if (text.size() >= 6 && text.substr(0, 3) == "```" && text.substr(text.size() - 3) == "```") {
    text.remove_suffix(3);
    const auto nl = text.find('\n');
    text.remove_prefix(nl == std::string_view::npos ? 3 : nl + 1);
    while (!text.empty() && blank(text.back())) text.remove_suffix(1);
  }
  return text;
}

// ---------------------------------------------------------------------------------------------
// Object naming

/// The JSON Schema of an object-naming answer: {"objects": [string, ...]}.
[[nodiscard]] inline nlohmann::json object_names_schema() {
  return {{"type", "object"},
          {"properties", {{"objects", {{"type", "array"}, {"items", {{"type", "string"}}}}}}},
          {"required", {"objects"}},
          {"additionalProperties", false}};
}

/// The request that asks which task-relevant objects the overview image shows. `image_url` is the
/// image's data URL (see `png_data_url`).
[[nodiscard]] inline ChatRequest object_naming_request(const std::string& scene_label, const std::vector<std::string>& commands,
                                                       const std::string& image_url, ImageDetail detail = ImageDetail::high) {
  ChatRequest r;
  r.messages.push_back(Message::system(
      "You ground scenes for a two-handed robot. From one high-angle overview image you name the objects a "
      "task could involve, as short noun phrases that a text-prompted object detector (Grounding DINO) "
      "understands. Answer with JSON only."));
  std::string text = "Scene: " + scene_label + ".\nCommands the robot may be given in this scene:\n";
  if (commands.empty()) text += "- (none given)\n";
  for (const auto& c : commands) text += "- " + c + "\n";
  text +=
      "\nList the objects visible in the image that any of these commands could involve: the items to pick up, "
      "carry, open, press, pour or put somewhere, and the furniture and appliances that hold them or that they "
      "go into or onto. Use one short lower-case noun phrase per kind of object (\"microwave\", \"coke bottle\", "
      "\"shelf\"), each at most once; leave out walls, floor and ceiling.\n"
      "Answer as {\"objects\": [\"...\", ...]}.";
  Message user;
  user.role = Role::user;
  user.content.push_back(ContentPart::of_text(std::move(text)));
  user.content.push_back(ContentPart::of_image(image_url, detail));
  r.messages.push_back(std::move(user));
  r.schema = ResponseSchema{"object_names", object_names_schema(), true};
  return r;
}

/// Reads an object-naming answer: a list of labels, trimmed, case-insensitive duplicates removed
/// (first kept), at least one. Throws parse_error naming `object_names_answer`.
[[nodiscard]] inline std::vector<std::string> parse_object_names(std::string_view answer) {
  const std::string file(object_names_answer);
  const nlohmann::json j = io::detail::parse_json(strip_code_fence(answer), file);
  const io::detail::node root(j, "$", file);
  root.require_object();
  const io::detail::node list = root.at("objects");
  list.require_array();
  std::vector<std::string> out;
  list.each([&](const io::detail::node& n) {
    std::string s = n.string();
    const auto first = s.find_first_not_of(" \t\r\n");
    const auto last = s.find_last_not_of(" \t\r\n");
    if (first == std::string::npos) n.fail("a non-empty object name");
    s = s.substr(first, last - first + 1);
    if (std::none_of(out.begin(), out.end(), [&](const std::string& o) { return iequals(o, s); })) out.push_back(std::move(s));
  });
  if (out.empty()) list.fail("at least one object name", "an empty list");
  return out;
}

// ---------------------------------------------------------------------------------------------
// Set-of-Marks descriptors

/// What the prompt tells the model about one mark.
struct MarkHint {
  int id = 0;               ///< the number drawn
  std::string phrase;       ///< the detector's label for the region
  PixelIndex pixel;         ///< where the number is drawn
};

/// The model's description of one mark.
struct MarkDescription {
  int id = 0;                          ///< the mark described
  std::string object;                  ///< the parent object
  std::string part;                    ///< handle, lid, door, button, knob, spout, body, ...
  std::vector<std::string> attributes; ///< visual attributes
  PrimitiveSet affordances;            ///< what a hand may do there
  std::vector<int> siblings;           ///< other marks on the same parent object (ascending, without `id`)
};

/// The JSON Schema of a Set-of-Marks answer: {"marks": [{id, object, part, attributes, affordances, siblings}]},
/// affordances restricted to the primitive names other than `idle`.
[[nodiscard]] inline nlohmann::json mark_descriptors_schema() {
  nlohmann::json names = nlohmann::json::array();
  for (Primitive p : all_primitives)
    if (p != Primitive::idle) names.push_back(std::string(to_string(p)));
  const nlohmann::json strings = {{"type", "array"}, {"items", {{"type", "string"}}}};
  nlohmann::json mark = {
      {"type", "object"},
      {"properties",
       {{"id", {{"type", "integer"}}},
        {"object", {{"type", "string"}}},
        {"part", {{"type", "string"}}},
        {"attributes", strings},
        {"affordances", {{"type", "array"}, {"items", {{"type", "string"}, {"enum", names}}}}},
        {"siblings", {{"type", "array"}, {"items", {{"type", "integer"}}}}}}},
      {"required", {"id", "object", "part", "attributes", "affordances", "siblings"}},
      {"additionalProperties", false}};
  return {{"type", "object"},
          {"properties", {{"marks", {{"type", "array"}, {"items", std::move(mark)}}}}},
          {"required", {"marks"}},
          {"additionalProperties", false}};
}

/// The request that asks for the descriptors of the numbered marks in a close-up of `object_label`.
/// `image_url` is the marked image's data URL.
[[nodiscard]] inline ChatRequest mark_descriptor_request(const std::string& scene_label, const std::string& object_label,
                                                         const std::vector<MarkHint>& marks, const std::string& image_url,
                                                         ImageDetail detail = ImageDetail::high) {
  ChatRequest r;
  r.messages.push_back(Message::system(
      "You describe the parts of objects that a two-handed robot can touch. The image carries numbered marks: "
      "each number sits on a tinted, outlined region that a detector found. Answer with JSON only."));
  std::string text = "Scene: " + scene_label + ".\nThis close-up shows the " + object_label + ".\nMarks (number: detector phrase, pixel column and row of the number):\n";
  for (const MarkHint& m : marks)
    text += "- " + std::to_string(m.id) + ": \"" + m.phrase + "\" at (" + std::to_string(m.pixel.x) + ", " + std::to_string(m.pixel.y) + ")\n";
  text += "\nFor each mark on a part of an object the robot could act on, give:\n"
          "- object: the parent object the part belongs to, the same name for every mark on that object;\n"
          "- part: handle, lid, door, button, knob, spout, body, ...;\n"
          "- attributes: visual attributes that matter for manipulation, such as wall-mounted, fixed, hinged, "
          "opens horizontally, opens vertically, filled, empty, open, closed, two-handed (carried only with both hands);\n"
          "- affordances: what a hand can do there, from: " + io::affordance_names() + ";\n"
          "- siblings: the numbers of the other marks on the same parent object.\n"
          "Leave out marks that outline nothing the robot could act on.\n"
          "Answer as {\"marks\": [{\"id\": 1, \"object\": \"...\", \"part\": \"...\", \"attributes\": [...], "
          "\"affordances\": [...], \"siblings\": [...]}, ...]}.";
  Message user;
  user.role = Role::user;
  user.content.push_back(ContentPart::of_text(std::move(text)));
  user.content.push_back(ContentPart::of_image(image_url, detail));
  r.messages.push_back(std::move(user));
  r.schema = ResponseSchema{"mark_descriptors", mark_descriptors_schema(), true};
  return r;
}

/// Reads a Set-of-Marks answer for the marks `shown`. Each description needs an id among `shown`
/// (each at most once), a non-empty object and part, attribute strings (trimmed, empty ones dropped),
/// affordance names (primitives other than idle, each at most once) and sibling ids among `shown`
/// (the mark's own id and repeats are dropped). Throws parse_error naming `mark_descriptors_answer`.
[[nodiscard]] inline std::vector<MarkDescription> parse_mark_descriptions(std::string_view answer, const std::vector<int>& shown) {
  const std::string file(mark_descriptors_answer);
  const nlohmann::json j = io::detail::parse_json(strip_code_fence(answer), file);
  const io::detail::node root(j, "$", file);
  root.require_object();
  const std::set<int> known(shown.begin(), shown.end());
  std::string known_text;
  for (int k : known) known_text += (known_text.empty() ? "" : ", ") + std::to_string(k);
  const auto mark_id = [&](const io::detail::node& n) {
    if (!n.json().is_number_integer() && !n.json().is_number_unsigned()) n.fail("a mark number (one of " + known_text + ")");
    const std::int64_t v = n.integer();
    if (!known.count(static_cast<int>(v)) || v != static_cast<int>(v)) n.fail("a mark number (one of " + known_text + ")");
    return static_cast<int>(v);
  };
  std::set<int> seen;
  std::vector<MarkDescription> out;
  root.at("marks").each([&](const io::detail::node& n) {
    n.require_object();
    MarkDescription d;
    const io::detail::node id = n.at("id");
    d.id = mark_id(id);
    if (!seen.insert(d.id).second) id.fail("each mark described at most once", "mark " + std::to_string(d.id) + " again");
    d.object = n.at("object").nonempty_string();
    d.part = n.at("part").nonempty_string();
    n.at("attributes").each([&](const io::detail::node& a) {
      std::string s = a.string();
      const auto first = s.find_first_not_of(" \t\r\n");
      if (first == std::string::npos) return;
      s = s.substr(first, s.find_last_not_of(" \t\r\n") - first + 1);
      if (std::none_of(d.attributes.begin(), d.attributes.end(), [&](const std::string& o) { return iequals(o, s); }))
        d.attributes.push_back(std::move(s));
    });
    d.affordances = io::affordances_from_json(n.at("affordances"));
    std::set<int> sib;
    n.at("siblings").each([&](const io::detail::node& s) {
      const int v = mark_id(s);
      if (v != d.id) sib.insert(v);
    });
    d.siblings.assign(sib.begin(), sib.end());
    out.push_back(std::move(d));
  });
  return out;
}

/// The follow-up message after an answer that failed validation: what was wrong, and a request to answer again.
[[nodiscard]] inline Message rejected_answer_message(const std::string& why) {
  return Message::user("That answer could not be used: " + why + ". Answer again, as JSON that follows the schema.");
}

} // namespace bimanual
