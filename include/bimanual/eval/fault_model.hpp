#pragma once
/// @file
/// `FaultInjectingModel<Inner>`: a `ModelClient` that forwards each request to `Inner` and, at a set rate,
/// corrupts the answer with one of the failure modes foundation models show in bimanual planning (malformed
/// or truncated JSON, hallucinated ids, both hands on one object, a wrong zone, drift to one hand, an inverted
/// pour). The faults are SIMULATED: they are made by rewriting a correct answer, not observed from a real
/// model, so a benchmark over them measures how the pipeline's validation and repair cope with these modes,
/// not how often a real model makes them. Deterministic given the seed and the order of calls
/// (std::mt19937_64; no std::random_device). docs/fault_model.md lists each mode and the rule that catches it.

#include <bimanual/core/geometry.hpp>
#include <bimanual/core/hand.hpp>
#include <bimanual/core/ids.hpp>
#include <bimanual/core/scene.hpp>
#include <bimanual/eval/detail/prompt_text.hpp>
#include <bimanual/model/concepts.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace bimanual {

/// A simulated failure mode of a model's answer.
enum class FaultKind : unsigned char {
  malformed_json,        ///< any stage: the JSON cut in the middle or a brace broken (finish_reason stays "stop")
  truncated,             ///< any stage: only a prefix kept, finish_reason "length"
  hallucinated_point,    ///< goal plan: an object point id, tuples: an interaction point id, that the scene lacks
  missing_field,         ///< goal plan: "goal" or "object_point" dropped from one subgoal
  unknown_skill,         ///< skill choice: a skill name that is no candidate
  both_hands_one_object, ///< tuples: the other hand also grasps the (not two-handed) object a hand grasps
  wrong_zone,            ///< tuples: a hand on a point of the opposite side zone
  one_hand_drift,        ///< tuples: the left hand's work moved to the right hand
  inverted_pour,         ///< tuples: a pour aimed at the held source instead of the receiver
};

/// Every fault kind, in declaration order.
inline constexpr std::array<FaultKind, 9> all_fault_kinds{
    FaultKind::malformed_json,     FaultKind::truncated,  FaultKind::hallucinated_point,
    FaultKind::missing_field,      FaultKind::unknown_skill, FaultKind::both_hands_one_object,
    FaultKind::wrong_zone,         FaultKind::one_hand_drift, FaultKind::inverted_pour};

/// The kind's name ("malformed_json", ...).
[[nodiscard]] constexpr std::string_view to_string(FaultKind k) noexcept {
  constexpr std::array<std::string_view, 9> names{"malformed_json", "truncated",  "hallucinated_point",
                                                  "missing_field",  "unknown_skill", "both_hands_one_object",
                                                  "wrong_zone",     "one_hand_drift", "inverted_pour"};
  return names[static_cast<std::size_t>(k)];
}

/// The kind named `name`, or nothing.
[[nodiscard]] constexpr std::optional<FaultKind> parse_fault_kind(std::string_view name) noexcept {
  for (FaultKind k : all_fault_kinds)
    if (to_string(k) == name) return k;
  return std::nullopt;
}

/// How often and how `FaultInjectingModel` corrupts answers.
struct FaultOptions {
  /// No faults (rate 0, seed 0).
  FaultOptions() = default;
  /// Faults at `fault_rate` from the sequence of `fault_seed`, every mode allowed.
  FaultOptions(double fault_rate, std::uint64_t fault_seed) : rate(fault_rate), seed(fault_seed) {}

  double rate = 0.0;               ///< probability that an answer is corrupted (0..1)
  std::uint64_t seed = 0;          ///< seed of the fault sequence
  std::vector<FaultKind> kinds;    ///< the modes that may be injected (empty: every mode)
  const Scene* scene = nullptr;    ///< the scene, so hallucinated ids are surely absent (null: ids far above every id in the prompt)
};

namespace fault_detail {

using json = nlohmann::ordered_json;
using eval_detail::listed_point;

/// A uniform index below `n` (n > 0).
[[nodiscard]] inline std::size_t pick(std::mt19937_64& rng, std::size_t n) { return static_cast<std::size_t>(rng() % n); }

/// A uniform number in [0, 1) from 53 random bits (the same on every standard library).
[[nodiscard]] inline double unit(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

/// The positions of the braces of `text` that are JSON structure (outside strings).
[[nodiscard]] inline std::vector<std::size_t> structural_braces(std::string_view text) {
  std::vector<std::size_t> out;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '{' || c == '}') {
      out.push_back(i);
    }
  }
  return out;
}

/// What a corruption works with: the request's stage message read back and the answer parsed.
struct context {
  eval_detail::stage stage = eval_detail::stage::unknown;
  std::string prompt;                              ///< the stage message's text
  std::vector<listed_point> points;                ///< tuples: the listed interaction points
  std::vector<eval_detail::listed_object_point> object_points; ///< goal plan: the listed object points
  std::vector<std::string> candidates;             ///< skill choice: the candidate names
  std::optional<json> answer;                      ///< the answer when it parses as the stage's shape
  const Scene* scene = nullptr;                    ///< the scene, when known

  [[nodiscard]] const listed_point* point(point_id id) const {
    for (const listed_point& p : points)
      if (p.id == id) return &p;
    return nullptr;
  }
  /// The listed object of point `id` (empty when the point is not listed).
  [[nodiscard]] std::string object_of(point_id id) const {
    const listed_point* p = point(id);
    return p ? p->object : std::string();
  }
  /// True when some listed point of `object` shows `attribute`.
  [[nodiscard]] bool object_shows(std::string_view object, std::string_view attribute) const {
    return std::any_of(points.begin(), points.end(),
                       [&](const listed_point& p) { return p.object == object && p.shows(attribute); });
  }
  /// What hand `h` holds at the subgoal's start, from the "held by" status texts (empty: nothing known).
  [[nodiscard]] std::string held_at_start(Hand h) const {
    for (const listed_point& p : points) {
      const std::string by = p.held_by();
      if (by == "both hands" || by == std::string(to_string(h)) + " hand") return p.object;
    }
    return {};
  }
};

/// True when `j` is a tuples answer whose every hand action has a string action and an integer or null point.
[[nodiscard]] inline bool tuples_shape(const json& j) {
  if (!j.is_object() || !j.contains("tuples") || !j["tuples"].is_array()) return false;
  for (const json& t : j["tuples"]) {
    if (!t.is_object()) return false;
    for (const char* h : {"right", "left"}) {
      if (!t.contains(h) || !t[h].is_object()) return false;
      const json& a = t[h];
      if (!a.contains("action") || !a["action"].is_string()) return false;
      if (a.contains("point") && !a["point"].is_null() && !a["point"].is_number_integer()) return false;
    }
  }
  return true;
}

/// The point of a hand action, when it names one.
[[nodiscard]] inline std::optional<point_id> point_of(const json& a) {
  if (a.contains("point") && a["point"].is_number_integer()) return a["point"].get<point_id>();
  return std::nullopt;
}

/// True when a hand action is not idle.
[[nodiscard]] inline bool active(const json& a) { return a["action"].get<std::string>() != "idle"; }

/// The hand key of `h`.
[[nodiscard]] inline const char* key(Hand h) noexcept { return h == Hand::right ? "right" : "left"; }

/// The side zone of hand `h` (right zone for the right hand).
[[nodiscard]] inline Zone own_zone(Hand h) noexcept { return h == Hand::right ? Zone::right : Zone::left; }

/// An id that neither the prompt nor the answer nor the scene uses.
[[nodiscard]] inline point_id fresh_id(const context& c, std::mt19937_64& rng, bool object_point) {
  point_id top = 0;
  for (const listed_point& p : c.points) {
    top = std::max(top, p.id);
    for (point_id s : p.siblings) top = std::max(top, s);
  }
  for (const auto& o : c.object_points) top = std::max(top, o.id);
  if (const auto op = eval_detail::line_value(c.prompt, "Object point: "))
    if (const auto id = eval_detail::bracket_id(*op)) top = std::max(top, *id);
  const auto taken = [&](point_id id) {
    if (!c.scene) return false;
    return object_point ? c.scene->find_object_point(id) != nullptr : c.scene->find_interaction_point(id) != nullptr;
  };
  if (c.scene) {
    for (const auto& p : c.scene->interaction_points) top = std::max(top, p.id);
    for (const auto& o : c.scene->object_points) top = std::max(top, o.id);
  }
  // Far above every known id, so that an unlisted but existing point (out of reach) is not hit by chance.
  point_id base = 10;
  while (base <= top) base *= 10;
  point_id id = base * 10 + static_cast<point_id>(pick(rng, 90));
  while (taken(id)) ++id;
  return id;
}

/// A hand action site: tuple `tuple`, hand `hand`.
struct site {
  std::size_t tuple = 0;
  Hand hand = Hand::right;
  point_id point = 0; ///< a chosen point, when the mode needs one
  bool swap = false;  ///< wrong_zone: swap the hands instead of replacing a point
};

// ---------------------------------------------------------------------------------------------
// The modes: each lists where it applies (empty: not applicable) and applies itself at one site.

[[nodiscard]] inline std::vector<site> hallucinated_sites(const context& c) {
  std::vector<site> out;
  const json& a = *c.answer;
  if (c.stage == eval_detail::stage::goal_plan) {
    for (std::size_t i = 0; i < a["subgoals"].size(); ++i) out.push_back({i, Hand::right, 0, false});
  } else if (c.stage == eval_detail::stage::tuples) {
    const json& ts = a["tuples"];
    for (std::size_t k = 0; k < ts.size(); ++k)
      for (Hand h : {Hand::right, Hand::left})
        if (active(ts[k][key(h)]) && point_of(ts[k][key(h)])) out.push_back({k, h, 0, false});
  }
  return out;
}

[[nodiscard]] inline std::vector<site> missing_field_sites(const context& c) {
  std::vector<site> out;
  if (c.stage != eval_detail::stage::goal_plan) return out;
  const json& sg = (*c.answer)["subgoals"];
  for (std::size_t i = 0; i < sg.size(); ++i) {
    if (sg[i].contains("goal")) out.push_back({i, Hand::right, 0, false});       // right: drop "goal"
    if (sg[i].contains("object_point")) out.push_back({i, Hand::left, 0, false}); // left: drop "object_point"
  }
  return out;
}

/// The objects any action of the answer names a point of.
[[nodiscard]] inline std::vector<std::string> touched_objects(const context& c) {
  std::vector<std::string> out;
  for (const json& t : (*c.answer)["tuples"])
    for (const char* h : {"right", "left"})
      if (const auto p = point_of(t[h])) {
        const std::string o = c.object_of(*p);
        if (!o.empty() && std::find(out.begin(), out.end(), o) == out.end()) out.push_back(o);
      }
  return out;
}

[[nodiscard]] inline std::vector<site> both_hands_sites(const context& c) {
  std::vector<site> out;
  const json& ts = (*c.answer)["tuples"];
  for (std::size_t k = 0; k < ts.size(); ++k)
    for (Hand h : {Hand::right, Hand::left}) {
      const json& a = ts[k][key(h)];
      if (a["action"] != "grasp") continue;
      const auto p = point_of(a);
      const listed_point* lp = p ? c.point(*p) : nullptr;
      if (!lp || c.object_shows(lp->object, "two-handed")) continue;
      // The other hand takes a sibling (one of the object's other points) or, without one, the same point.
      std::vector<point_id> choices;
      for (point_id s : lp->siblings)
        if (s != *p) choices.push_back(s);
      if (choices.empty()) choices.push_back(*p);
      for (point_id q : choices) out.push_back({k, other(h), q, false});
    }
  return out;
}

[[nodiscard]] inline std::vector<site> wrong_zone_sites(const context& c) {
  std::vector<site> out;
  const json& ts = (*c.answer)["tuples"];
  const std::vector<std::string> touched = touched_objects(c);
  const auto free_object = [&](const listed_point& p) {
    return p.held_by().empty() && std::find(touched.begin(), touched.end(), p.object) == touched.end();
  };
  std::vector<std::string> grasped; // objects taken by the tuples before k
  for (std::size_t k = 0; k < ts.size(); ++k) {
    for (Hand h : {Hand::right, Hand::left}) {
      const json& a = ts[k][key(h)];
      if (!active(a) || a["action"] == "release" || !point_of(a)) continue;
      // Replace the point with one of the opposite side zone, of an object nobody holds or touches.
      for (const listed_point& q : c.points)
        if (q.zone == own_zone(other(h)) && free_object(q)) out.push_back({k, h, q.id, false});
      // Or swap the hands when this hand's point lies in its own side zone and nobody holds its object.
      const listed_point* lp = c.point(*point_of(a));
      if (lp && lp->zone == own_zone(h) && lp->held_by().empty() &&
          std::find(grasped.begin(), grasped.end(), lp->object) == grasped.end())
        out.push_back({k, h, lp->id, true});
    }
    for (const char* h : {"right", "left"})
      if (ts[k][h]["action"] == "grasp")
        if (const auto p = point_of(ts[k][h])) grasped.push_back(c.object_of(*p));
  }
  return out;
}

/// The tuples with the left hand's actions moved to the right hand (a tuple where both act is split in two).
[[nodiscard]] inline json drifted(const json& ts) {
  json out = json::array();
  const json idle = {{"action", "idle"}, {"point", nullptr}, {"reason", "the other hand does the work"}};
  for (const json& t : ts) {
    if (!active(t["left"])) {
      out.push_back(t);
      continue;
    }
    if (active(t["right"])) out.push_back(json{{"right", t["right"]}, {"left", idle}});
    out.push_back(json{{"right", t["left"]}, {"left", idle}});
  }
  return out;
}

/// True when the drifted tuples break a rule, judged from the prompt's descriptors: the right hand takes or
/// acts on something while it holds another object (hand_busy, regrasp), lets go of what it does not hold
/// (nothing_held), takes what the left hand still holds (held_by_other_hand), or reaches a left-zone point
/// of an object nobody holds (zone_violation). A drift that breaks none is a longer but valid answer.
[[nodiscard]] inline bool drift_breaks_a_rule(const context& c, const json& ts) {
  std::string right = c.held_at_start(Hand::right);
  const std::string left = c.held_at_start(Hand::left);
  for (const json& t : ts) {
    const json& a = t["right"];
    const std::string action = a["action"].get<std::string>();
    if (action == "idle") continue;
    const auto p = point_of(a);
    const std::string object = p ? c.object_of(*p) : std::string();
    if (p) {
      const listed_point* lp = c.point(*p);
      if (lp && lp->zone == Zone::left && lp->held_by().empty() && object != right && object != left) return true;
    }
    if (action == "grasp") {
      if (!right.empty()) return true;
      if (!object.empty() && object == left) return true;
      right = object.empty() ? std::string("?") : object;
    } else if (action == "put" || action == "pour" || action == "release") {
      if (right.empty()) return true;
      if (action == "release" && p && !object.empty() && right != "?" && object != right) return true;
      if (action != "pour") right.clear();
    } else if (!right.empty() && !object.empty() && right != "?" && object != right) {
      return true;
    }
  }
  return false;
}

[[nodiscard]] inline bool drift_applies(const context& c) {
  const json& ts = (*c.answer)["tuples"];
  const bool left_acts = std::any_of(ts.begin(), ts.end(), [](const json& t) { return active(t["left"]); });
  return left_acts && drift_breaks_a_rule(c, drifted(ts));
}

[[nodiscard]] inline std::vector<site> inverted_pour_sites(const context& c) {
  std::vector<site> out;
  const json& ts = (*c.answer)["tuples"];
  // What each hand holds, and a point of it: from the status texts, then the answer's own grasps and releases.
  std::optional<point_id> held[2];
  for (Hand h : {Hand::right, Hand::left}) {
    const std::string o = c.held_at_start(h);
    if (o.empty()) continue;
    for (const listed_point& p : c.points)
      if (p.object == o) {
        held[h == Hand::right ? 0 : 1] = p.id;
        break;
      }
  }
  for (std::size_t k = 0; k < ts.size(); ++k) {
    for (Hand h : {Hand::right, Hand::left}) {
      const json& a = ts[k][key(h)];
      const std::optional<point_id>& mine = held[h == Hand::right ? 0 : 1];
      if (a["action"] == "pour" && mine && point_of(a) && *point_of(a) != *mine) out.push_back({k, h, *mine, false});
    }
    for (Hand h : {Hand::right, Hand::left}) {
      const json& a = ts[k][key(h)];
      const std::string action = a["action"].get<std::string>();
      if (action == "grasp" && point_of(a)) held[h == Hand::right ? 0 : 1] = point_of(a);
      else if (action == "put" || action == "release") held[h == Hand::right ? 0 : 1].reset();
    }
  }
  return out;
}

inline const std::array<std::string_view, 6> invented_skills{
    "balance an item on the palm",       "toss an item into a container", "slide an item along a surface",
    "spin an item between the fingers",  "shake an item with both hands", "wave an item in the air"};

/// The answer text after applying `kind` at a site chosen with `rng`, or nothing when `kind` does not apply.
/// `finish_length` is set when the answer is cut like a token limit would.
[[nodiscard]] inline std::optional<std::string> corrupt(FaultKind kind, const context& c, const std::string& text,
                                                        std::mt19937_64& rng, bool& finish_length) {
  finish_length = false;
  using S = eval_detail::stage;
  switch (kind) {
    case FaultKind::malformed_json: {
      if (text.size() < 2) return std::nullopt;
      const std::vector<std::size_t> braces = structural_braces(text);
      if (!braces.empty() && pick(rng, 2) == 0) {
        std::string out = text;
        out.erase(braces[pick(rng, braces.size())], 1); // a brace broken: deleted
        return out;
      }
      const std::size_t n = text.size();
      return text.substr(0, std::max<std::size_t>(1, n / 4 + pick(rng, std::max<std::size_t>(1, n / 2)))); // cut in the middle
    }
    case FaultKind::truncated: {
      if (text.size() < 2) return std::nullopt;
      finish_length = true;
      return text.substr(0, 1 + pick(rng, text.size() - 1));
    }
    default: break;
  }
  if (!c.answer) return std::nullopt;
  json a = *c.answer;
  const auto at = [&](const std::vector<site>& sites) { return sites[pick(rng, sites.size())]; };
  switch (kind) {
    case FaultKind::hallucinated_point: {
      const std::vector<site> sites = hallucinated_sites(c);
      if (sites.empty()) return std::nullopt;
      const site s = at(sites);
      if (c.stage == S::goal_plan) a["subgoals"][s.tuple]["object_point"] = fresh_id(c, rng, true);
      else a["tuples"][s.tuple][key(s.hand)]["point"] = fresh_id(c, rng, false);
      return a.dump();
    }
    case FaultKind::missing_field: {
      const std::vector<site> sites = missing_field_sites(c);
      if (sites.empty()) return std::nullopt;
      const site s = at(sites);
      a["subgoals"][s.tuple].erase(s.hand == Hand::right ? "goal" : "object_point");
      return a.dump();
    }
    case FaultKind::unknown_skill: {
      if (c.stage != S::skill_choice) return std::nullopt;
      std::vector<std::string_view> names;
      for (std::string_view n : invented_skills)
        if (std::none_of(c.candidates.begin(), c.candidates.end(),
                         [&](const std::string& k) { return iequals(k, n); }))
          names.push_back(n);
      if (names.empty()) return std::nullopt;
      a["skill"] = std::string(names[pick(rng, names.size())]);
      return a.dump();
    }
    case FaultKind::both_hands_one_object: {
      if (c.stage != S::tuples) return std::nullopt;
      const std::vector<site> sites = both_hands_sites(c);
      if (sites.empty()) return std::nullopt;
      const site s = at(sites);
      a["tuples"][s.tuple][key(s.hand)] =
          json{{"action", "grasp"}, {"point", s.point}, {"reason", "both hands hold it firmly"}};
      return a.dump();
    }
    case FaultKind::wrong_zone: {
      if (c.stage != S::tuples) return std::nullopt;
      const std::vector<site> sites = wrong_zone_sites(c);
      if (sites.empty()) return std::nullopt;
      const site s = at(sites);
      json& t = a["tuples"][s.tuple];
      if (s.swap) std::swap(t["right"], t["left"]);
      else t[key(s.hand)]["point"] = s.point;
      return a.dump();
    }
    case FaultKind::one_hand_drift: {
      if (c.stage != S::tuples || !drift_applies(c)) return std::nullopt;
      a["tuples"] = drifted((*c.answer)["tuples"]);
      return a.dump();
    }
    case FaultKind::inverted_pour: {
      if (c.stage != S::tuples) return std::nullopt;
      const std::vector<site> sites = inverted_pour_sites(c);
      if (sites.empty()) return std::nullopt;
      const site s = at(sites);
      a["tuples"][s.tuple][key(s.hand)]["point"] = s.point;
      return a.dump();
    }
    default: break;
  }
  return std::nullopt;
}

/// Reads a request and its answer into a context.
[[nodiscard]] inline context read(const ChatRequest& request, const ChatResponse& response, const Scene* scene) {
  context c;
  c.scene = scene;
  c.stage = eval_detail::stage_of(request);
  if (const auto at = eval_detail::stage_message(request)) c.prompt = request.messages[*at].text();
  const json parsed = json::parse(response.text, nullptr, false);
  if (parsed.is_discarded()) return c;
  switch (c.stage) {
    case eval_detail::stage::goal_plan:
      c.object_points = eval_detail::object_points(c.prompt);
      if (parsed.is_object() && parsed.contains("subgoals") && parsed["subgoals"].is_array() &&
          std::all_of(parsed["subgoals"].begin(), parsed["subgoals"].end(), [](const json& s) { return s.is_object(); }))
        c.answer = parsed;
      break;
    case eval_detail::stage::skill_choice:
      for (const std::string& e : eval_detail::candidates(c.prompt)) c.candidates.push_back(eval_detail::candidate_name(e));
      if (parsed.is_object() && parsed.contains("skill") && parsed["skill"].is_string()) c.answer = parsed;
      break;
    case eval_detail::stage::tuples:
      c.points = eval_detail::interaction_points(c.prompt);
      if (tuples_shape(parsed)) c.answer = parsed;
      break;
    case eval_detail::stage::unknown: break;
  }
  return c;
}

} // namespace fault_detail

/// The fault modes that apply to `response` as the answer to `request` (those `inject_fault` can inject), in
/// declaration order. `scene`, when given, is only used to pick ids.
[[nodiscard]] inline std::vector<FaultKind> applicable_faults(const ChatRequest& request, const ChatResponse& response,
                                                              const Scene* scene = nullptr) {
  const fault_detail::context c = fault_detail::read(request, response, scene);
  std::vector<FaultKind> out;
  for (FaultKind k : all_fault_kinds) {
    std::mt19937_64 probe(0); // applicability never depends on the random choices
    bool length = false;
    if (fault_detail::corrupt(k, c, response.text, probe, length)) out.push_back(k);
  }
  return out;
}

/// `response` corrupted by fault `kind` (sites chosen with `rng`), or nothing when `kind` does not apply to it.
[[nodiscard]] inline std::optional<ChatResponse> inject_fault(FaultKind kind, const ChatRequest& request,
                                                              const ChatResponse& response, std::mt19937_64& rng,
                                                              const Scene* scene = nullptr) {
  const fault_detail::context c = fault_detail::read(request, response, scene);
  bool length = false;
  std::optional<std::string> text = fault_detail::corrupt(kind, c, response.text, rng, length);
  if (!text) return std::nullopt;
  ChatResponse out = response;
  out.text = std::move(*text);
  if (length) out.finish_reason = "length";
  return out;
}

/// A `ModelClient` that forwards each request to `Inner` (a model, or a reference type `M&` to borrow one) and
/// with probability `rate` per answer corrupts the answer with one fault mode that applies to it, chosen
/// uniformly among the applicable (and allowed) ones; when none applies the answer passes unchanged and is
/// counted as not applicable. The faults are simulated (see the file comment).
template <class Inner>
class FaultInjectingModel {
  static_assert(require_model_client<std::remove_reference_t<Inner>>(),
                "FaultInjectingModel<Inner>: Inner must be a ModelClient (or a reference to one)");

 public:
  /// Wraps `inner` (moved in, or borrowed when `Inner` is a reference type).
  FaultInjectingModel(Inner inner, FaultOptions options)
      : inner_(std::forward<Inner>(inner)), options_(std::move(options)), rng_(options_.seed) {}

  /// Forwards `request` and perhaps corrupts the answer.
  [[nodiscard]] ChatResponse chat(const ChatRequest& request) {
    ChatResponse response = inner_.chat(request);
    ++calls_;
    last_.reset();
    if (!(fault_detail::unit(rng_) < options_.rate)) return response;
    const fault_detail::context c = fault_detail::read(request, response, options_.scene);
    std::vector<FaultKind> kinds;
    for (FaultKind k : all_fault_kinds) {
      if (!options_.kinds.empty() && std::find(options_.kinds.begin(), options_.kinds.end(), k) == options_.kinds.end())
        continue;
      std::mt19937_64 probe(0);
      bool length = false;
      if (fault_detail::corrupt(k, c, response.text, probe, length)) kinds.push_back(k);
    }
    if (kinds.empty()) {
      ++not_applicable_;
      return response;
    }
    const FaultKind kind = kinds[fault_detail::pick(rng_, kinds.size())];
    bool length = false;
    std::optional<std::string> text = fault_detail::corrupt(kind, c, response.text, rng_, length);
    response.text = std::move(*text);
    if (length) response.finish_reason = "length";
    ++injected_[static_cast<std::size_t>(kind)];
    last_ = kind;
    return response;
  }

  /// Requests forwarded so far.
  [[nodiscard]] std::size_t calls() const noexcept { return calls_; }
  /// Answers corrupted with `kind` so far.
  [[nodiscard]] std::size_t injected(FaultKind kind) const noexcept { return injected_[static_cast<std::size_t>(kind)]; }
  /// Answers corrupted so far, of any kind.
  [[nodiscard]] std::size_t injected() const noexcept {
    std::size_t n = 0;
    for (std::size_t v : injected_) n += v;
    return n;
  }
  /// Answers drawn for a fault to which no (allowed) mode applied; they passed unchanged.
  [[nodiscard]] std::size_t not_applicable() const noexcept { return not_applicable_; }
  /// The fault injected into the last answer, or nothing when it passed unchanged.
  [[nodiscard]] std::optional<FaultKind> last_fault() const noexcept { return last_; }
  /// The options.
  [[nodiscard]] const FaultOptions& options() const noexcept { return options_; }
  /// The wrapped model.
  [[nodiscard]] std::remove_reference_t<Inner>& inner() noexcept { return inner_; }

 private:
  Inner inner_;
  FaultOptions options_;
  std::mt19937_64 rng_;
  std::size_t calls_ = 0;
  std::size_t not_applicable_ = 0;
  std::array<std::size_t, all_fault_kinds.size()> injected_{};
  std::optional<FaultKind> last_;
};

} // namespace bimanual
