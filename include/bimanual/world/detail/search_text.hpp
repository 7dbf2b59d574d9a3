#pragma once
/// @file
/// The words of the exact planner's plans: a reason for every hand action, a goal sentence for every
/// subgoal, and the short description its skill is chosen by. Everything is derived from the tuple, the
/// state before it and the world truth; nothing here changes a plan.

#include <bimanual/core/hand.hpp>
#include <bimanual/core/hand_state.hpp>
#include <bimanual/core/points.hpp>
#include <bimanual/core/primitive.hpp>
#include <bimanual/core/scene.hpp>
#include <bimanual/core/tuple.hpp>
#include <bimanual/world/conditions.hpp>
#include <bimanual/world/state.hpp>
#include <bimanual/world/truth.hpp>

#include <algorithm>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace bimanual::detail::search_text {

/// "lunch box" for "lunch_box".
[[nodiscard]] inline std::string spoken(std::string_view name) {
  std::string out(name);
  std::replace(out.begin(), out.end(), '_', ' ');
  return out;
}

/// "the lunch box".
[[nodiscard]] inline std::string the(std::string_view name) { return "the " + spoken(name); }

/// "right hand" / "left hand".
[[nodiscard]] inline std::string hand_name(Hand h) { return std::string(to_string(h)) + " hand"; }

/// "the lunch box" for a body point, "the microwave handle" for another part.
[[nodiscard]] inline std::string point_phrase(const InteractionPoint& p) {
  const std::string& part = p.descriptor.part;
  if (part.empty() || iequals(part, "body")) return the(p.descriptor.object);
  return the(p.descriptor.object) + " " + spoken(part);
}

/// "a", "a and b", "a, b and c".
[[nodiscard]] inline std::string join_phrases(const std::vector<std::string>& items) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i) out += i + 1 == items.size() ? " and " : ", ";
    out += items[i];
  }
  return out;
}

/// `items` joined with "; ".
[[nodiscard]] inline std::string join_clauses(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) {
    if (s.empty()) continue;
    if (!out.empty()) out += "; ";
    out += s;
  }
  return out;
}

/// The words for what `value` of `key` says about `subject` ("the microwave door is open", "the cup holds tea",
/// "the cutlery drawer is open" when the object is named after the key, "the flower bed is watered" for yes).
[[nodiscard]] inline std::string value_text(const std::string& subject, const WorldTruth& w, key_id key, value_id value,
                                            bool equal) {
  const bool contents = key == w.contains_key();
  if (contents) {
    if (value == none_value) return subject + (equal ? " holds nothing" : " holds something");
    return subject + (equal ? " holds " : " does not hold ") + spoken(w.value_name(value));
  }
  const std::string k = spoken(w.key_name(key));
  const std::string v = value == none_value ? std::string() : spoken(w.value_name(value));
  if (v == "yes" || v == "no") {
    const bool positive = (v == "yes") == equal;
    return subject + (positive ? " is " : " is not ") + k;
  }
  const bool named_after = subject.size() > k.size() && subject.compare(subject.size() - k.size(), k.size(), k) == 0 &&
                           subject[subject.size() - k.size() - 1] == ' ';
  const std::string who = named_after ? subject : subject + " " + k;
  if (value == none_value) return who + (equal ? " is not set" : " is set");
  return who + (equal ? " is " : " is not ") + v;
}

/// The words of a condition as it reads when it holds ("the microwave door is closed", "something is in the
/// microwave"). `held` names what the acting hand holds (no_object: "the held item").
[[nodiscard]] inline std::string condition_text(const Condition& c, const WorldTruth& w, object_index held) {
  using K = Condition::Kind;
  const auto name = [&](const ObjectRef& r) {
    if (r.kind == ObjectRef::Kind::named) return the(w.object_name(r.index));
    return held == no_object ? std::string("the held item") : the(w.object_name(held));
  };
  const std::string s = name(c.subject);
  const bool yes = !c.negated;
  switch (c.kind) {
    case K::equals:
    case K::not_equals: {
      const bool eq = (c.kind == K::equals) == yes;
      if (c.value.is_key) {
        const std::string other = name(c.value.object) + " " + spoken(w.key_name(c.value.key));
        return s + " " + spoken(w.key_name(c.key)) + (eq ? " matches " : " differs from ") + other;
      }
      return value_text(s, w, c.key, c.value.value, eq);
    }
    case K::in: return s + (yes ? " is in " : " is not in ") + name(c.target);
    case K::on: return s + (yes ? " is on " : " is not on ") + name(c.target);
    case K::held:
      if (c.subject.kind == ObjectRef::Kind::held) return yes ? "the hand holds something" : "the hand is free";
      return s + (yes ? " is held" : " is not held");
    case K::held_by: return s + (yes ? " is held by the " : " is not held by the ") + hand_name(c.hand);
    case K::any_in: return yes ? "something is in " + s : "nothing is in " + s;
    case K::any_on: return yes ? "something is on " + s : "nothing is on " + s;
    case K::empty: return yes ? s + " is empty" : "something is in or on " + s;
  }
  return c.text;
}

/// The conditions' words joined with "and" (empty for none).
[[nodiscard]] inline std::string conditions_text(const std::vector<Condition>& conds, const WorldTruth& w,
                                                 object_index held) {
  std::vector<std::string> parts;
  for (const auto& c : conds) parts.push_back(condition_text(c, w, held));
  return join_phrases(parts);
}

/// What one tuple's hand action changes through the action table, as "the microwave door is open".
[[nodiscard]] inline std::vector<std::string> effect_texts(const WorldTruth& w, const WorldState& before,
                                                           const WorldState& after, const ActionRule* rule,
                                                           object_index held) {
  std::vector<std::string> out;
  if (!rule) return out;
  const EvalContext c = [&] {
    EvalContext x = EvalContext::of(w, before);
    x.held = held;
    return x;
  }();
  for (const Effect& e : rule->effects) {
    if (!all_hold(e.when, w, before, c)) continue;
    for (const Assignment& a : e.then) {
      std::vector<object_index> targets;
      if (a.kind == Assignment::Kind::object) {
        const object_index t = resolve(a.target, c);
        if (t != no_object) targets.push_back(t);
      } else {
        const object_index box = resolve(a.target, c);
        if (box != no_object)
          for_each_related(w, before, box, a.kind == Assignment::Kind::each_in ? Relation::in : Relation::on,
                           [&](object_index o) { targets.push_back(o); });
      }
      for (object_index t : targets) {
        const value_id v = after.value(w, t, a.key);
        if (v == before.value(w, t, a.key)) continue;
        std::string text = value_text(the(w.object_name(t)), w, a.key, v, true);
        if (std::find(out.begin(), out.end(), text) == out.end()) out.push_back(std::move(text));
      }
    }
  }
  return out;
}

/// The object hand `h` holds before the tuple, or no_object.
[[nodiscard]] inline object_index held_by(const WorldTruth& w, const WorldState& s, Hand h) {
  return held_object(w, s, h);
}

/// True when both hands carry out `a` together on one held object (joint put / release of a two-handed object).
[[nodiscard]] inline bool joint(const WorldTruth& w, const WorldState& s, const BimanualTuple& t) {
  const object_index r = held_by(w, s, Hand::right), l = held_by(w, s, Hand::left);
  return t.right.action == t.left.action && is_active(t.right) && t.right.point == t.left.point && r != no_object &&
         r == l;
}

/// True when the other hand lets go of object `x` in this tuple (a handover).
[[nodiscard]] inline bool other_lets_go(const WorldTruth& w, const WorldState& s, const BimanualTuple& t, Hand h,
                                        object_index x) {
  const Hand o = other(h);
  return held_by(w, s, o) == x && (t.of(o).action == Primitive::release || t.of(o).action == Primitive::put);
}

/// True when the other hand grasps object `x` in this tuple.
[[nodiscard]] inline bool other_grasps(const WorldTruth& w, const BimanualTuple& t, Hand h, object_index x) {
  const HandAction& a = t.of(other(h));
  return a.action == Primitive::grasp && a.point && w.object_of_point_id(*a.point) == x;
}

/// The reason of hand `h`'s action in tuple `t`, judged on the state `before` it (the tuple is valid there).
[[nodiscard]] inline std::string reason(const Scene& scene, const WorldTruth& w, const WorldState& before,
                                        const BimanualTuple& t, Hand h) {
  const HandAction& a = t.of(h);
  const object_index held = held_by(w, before, h);
  const std::string hand = hand_name(h);
  if (a.action == Primitive::idle) {
    if (held != no_object) return hand + " keeps holding " + the(w.object_name(held));
    return hand + " is free and not needed";
  }
  const auto pi = a.point ? w.point_index(*a.point) : std::nullopt;
  if (a.action == Primitive::release) {
    std::string r = hand + " lets go of " + (held != no_object ? the(w.object_name(held)) : std::string("what it holds"));
    if (held != no_object && other_grasps(w, t, h, held)) r += " so the " + hand_name(other(h)) + " can take it";
    else if (joint(w, before, t)) r += " together with the " + hand_name(other(h));
    return r;
  }
  if (!pi) return hand + " " + std::string(to_string(a.action)) + "s";
  const InteractionPoint& p = scene.interaction_points[*pi];
  const object_index self = w.object_of_point(*pi);
  const ActionRule* rule = w.rule(*pi, a.action);
  const std::string affords = point_phrase(p) + " affords " + std::string(to_string(a.action));
  const EvalContext ctx = EvalContext::of(w, before, h);
  std::vector<std::string> clauses;
  const auto requires_text = [&] {
    if (rule && !rule->preconditions.empty()) clauses.push_back(conditions_text(rule->preconditions, w, held));
  };
  switch (a.action) {
    case Primitive::grasp: {
      clauses.push_back(hand + " is free");
      clauses.push_back(affords);
      if (held_by(w, before, other(h)) == self && other_lets_go(w, before, t, h, self))
        clauses.push_back("the " + hand_name(other(h)) + " lets go of it in the same tuple");
      else if (w.objects()[self].mobility == Mobility::two_handed && other_grasps(w, t, h, self))
        clauses.push_back(the(w.object_name(self)) + " needs both hands and the " + hand_name(other(h)) +
                          " grasps it too");
      const auto [rel, box] = before.relation(w, self);
      if (rel == Relation::in && box != no_object && !w.objects()[box].access.empty())
        clauses.push_back(conditions_text(w.objects()[box].access, w, ctx.held));
      requires_text();
      break;
    }
    case Primitive::put: {
      clauses.push_back(hand + " holds " + the(w.object_name(held)));
      clauses.push_back(affords);
      if (w.put_relation(*pi) == Relation::in && !w.objects()[self].access.empty())
        clauses.push_back(conditions_text(w.objects()[self].access, w, held));
      if (joint(w, before, t)) clauses.push_back("both hands set " + the(w.object_name(held)) + " down together");
      requires_text();
      break;
    }
    case Primitive::pour: {
      const value_id v = before.value(w, held, w.contains_key());
      clauses.push_back(hand + " holds " + the(w.object_name(held)) + ", which holds " + spoken(w.value_name(v)));
      clauses.push_back(affords);
      requires_text();
      break;
    }
    default: {
      if (rule && !rule->preconditions.empty()) clauses.push_back(conditions_text(rule->preconditions, w, held));
      clauses.push_back(affords);
      if (rule) {
        std::vector<Condition> taken;
        for (const Effect& e : rule->effects)
          if (!e.when.empty() && all_hold(e.when, w, before, ctx))
            for (const Condition& c : e.when)
              if (std::none_of(taken.begin(), taken.end(), [&](const Condition& x) { return x.text == c.text; }) &&
                  std::none_of(rule->preconditions.begin(), rule->preconditions.end(),
                               [&](const Condition& x) { return x.text == c.text; }))
                taken.push_back(c);
        if (!taken.empty()) clauses.push_back(conditions_text(taken, w, held));
      }
      break;
    }
  }
  return join_clauses(clauses);
}

/// What hand `h`'s action in `t` does, as a verb phrase for a subgoal's goal ("put the lunch box in the
/// microwave"), or nothing for an idle hand or the second half of a joint action or handover. `with_effects`
/// adds what the action table changes ("... so the microwave door is open").
[[nodiscard]] inline std::optional<std::string> action_phrase(const Scene& scene, const WorldTruth& w,
                                                              const WorldState& before, const WorldState& after,
                                                              const BimanualTuple& t, Hand h, bool with_effects) {
  const HandAction& a = t.of(h);
  if (!is_active(a)) return std::nullopt;
  const object_index held = held_by(w, before, h);
  const bool both = joint(w, before, t);
  if (both && h == Hand::left) return std::nullopt;
  const std::string with_both = both ? " with both hands" : "";
  if (a.action == Primitive::release) {
    if (held == no_object) return std::nullopt;
    if (other_grasps(w, t, h, held)) return "pass " + the(w.object_name(held)) + " to the " + hand_name(other(h));
    return "let go of " + the(w.object_name(held)) + with_both;
  }
  const auto pi = a.point ? w.point_index(*a.point) : std::nullopt;
  if (!pi) return std::nullopt;
  const InteractionPoint& p = scene.interaction_points[*pi];
  const object_index self = w.object_of_point(*pi);
  std::string phrase;
  switch (a.action) {
    case Primitive::grasp:
      if (held_by(w, before, other(h)) == self && other_lets_go(w, before, t, h, self)) return std::nullopt;
      if (w.objects()[self].mobility == Mobility::two_handed && other_grasps(w, t, h, self)) {
        if (h == Hand::left) return std::nullopt;
        return "take " + the(w.object_name(self)) + " with both hands";
      }
      phrase = "take " + the(w.object_name(self));
      break;
    case Primitive::put:
      if (other_grasps(w, t, h, held)) return "pass " + the(w.object_name(held)) + " to the " + hand_name(other(h));
      phrase = "put " + the(w.object_name(held)) + (w.put_relation(*pi) == Relation::in ? " in " : " on ") +
               the(w.object_name(self)) + with_both;
      break;
    case Primitive::pour: {
      const value_id v = before.value(w, held, w.contains_key());
      phrase = "pour " + spoken(w.value_name(v)) + " from " + the(w.object_name(held)) + " into " + the(w.object_name(self));
      break;
    }
    default: phrase = std::string(to_string(a.action)) + " " + point_phrase(p); break;
  }
  if (with_effects) {
    const std::vector<std::string> fx = effect_texts(w, before, after, w.rule(*pi, a.action), held);
    if (!fx.empty()) phrase += " so " + join_phrases(fx);
  }
  return phrase;
}

/// The value an action's table entry sets on some key when it is taken in state `before` ("open", "closed"),
/// with that key, or nothing.
[[nodiscard]] inline std::optional<std::pair<std::string, std::string>> set_value(const WorldTruth& w,
                                                                                const WorldState& before,
                                                                                const ActionRule* rule, object_index held) {
  if (!rule) return std::nullopt;
  EvalContext c = EvalContext::of(w, before);
  c.held = held;
  for (const Effect& e : rule->effects) {
    if (!all_hold(e.when, w, before, c)) continue;
    for (const Assignment& a : e.then)
      if (!a.value.is_key && a.value.value != none_value) return std::pair{w.key_name(a.key), w.value_name(a.value.value)};
  }
  return std::nullopt;
}

/// What hand `h`'s action in `t` does in the words skills are named with ("grab an item", "open a door",
/// "pour into a container held by the other hand"), or nothing (idle, or the second half of a joint action).
[[nodiscard]] inline std::optional<std::string> skill_phrase(const Scene& scene, const WorldTruth& w,
                                                             const WorldState& before, const BimanualTuple& t, Hand h) {
  const HandAction& a = t.of(h);
  if (!is_active(a)) return std::nullopt;
  const object_index held = held_by(w, before, h);
  const bool both = joint(w, before, t);
  if (both && h == Hand::left) return std::nullopt;
  if (a.action == Primitive::release) {
    if (held != no_object && other_grasps(w, t, h, held)) return "hand over an item from one hand to the other";
    return both ? std::string("set down an object carried with two hands") : std::string("release an item");
  }
  const auto pi = a.point ? w.point_index(*a.point) : std::nullopt;
  if (!pi) return std::nullopt;
  const InteractionPoint& p = scene.interaction_points[*pi];
  const object_index self = w.object_of_point(*pi);
  const object_index other_held = held_by(w, before, other(h));
  switch (a.action) {
    case Primitive::grasp:
      if (other_held == self && other_lets_go(w, before, t, h, self)) return std::nullopt;
      if (w.objects()[self].mobility == Mobility::two_handed && other_grasps(w, t, h, self))
        return h == Hand::left ? std::nullopt : std::optional<std::string>("carry an object with two hands");
      if (t.of(other(h)).action == Primitive::grasp)
        return h == Hand::left ? std::nullopt : std::optional<std::string>("grab two items with two hands");
      return std::string("grab an item");
    case Primitive::put:
      if (other_grasps(w, t, h, held)) return std::string("hand over an item from one hand to the other");
      if (both) return std::string("set down an object carried with two hands");
      if (t.of(other(h)).action == Primitive::put && other_held != no_object && other_held != held)
        return h == Hand::left ? std::nullopt : std::optional<std::string>("put two items down with two hands");
      if (iequals(p.descriptor.part, "spout")) return std::string("place a cup under a spout");
      if (w.put_relation(*pi) == Relation::in)
        return self == other_held ? std::string("insert an item while supporting the receiver")
                                  : std::string("put an item into a container");
      return std::string("put an item onto a surface");
    case Primitive::pour:
      if (self == other_held) return std::string("pour into a container held by the other hand");
      if (w.objects()[self].mobility == Mobility::fixed) return std::string("pour from a held container onto a target");
      return std::string("pour from container a to container b");
    case Primitive::press: return std::string("press a button");
    default: break;
  }
  const auto sv = set_value(w, before, w.rule(*pi, a.action), held);
  const std::string part = spoken(p.descriptor.part);
  if (sv) {
    const std::string thing = spoken(sv->first);
    if (sv->second == "open") {
      if (a.action == Primitive::rotate) return "unscrew a " + thing;
      if (a.action == Primitive::lift) return "lift a " + thing;
      return "open a " + thing;
    }
    if (sv->second == "closed") {
      if (a.action == Primitive::rotate) return "screw a " + thing + " on";
      return "close a " + thing;
    }
  }
  if (a.action == Primitive::rotate) return "turn a " + part;
  return std::string(to_string(a.action)) + " a " + part;
}

} // namespace bimanual::detail::search_text
