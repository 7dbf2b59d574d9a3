#pragma once
/// @file
/// BSP's first stage in code: the subgoal triplet (o_i, g_i, a_i), the hand demand of a subgoal
/// (read from its text or supplied by the caller), and the bimanual merge rule with "while holding [A]"
/// continuity, which turns the planner's triplets into the subgoals the agent visits (docs/merge_rule.md).

#include <bimanual/core/hand.hpp>
#include <bimanual/core/ids.hpp>
#include <bimanual/core/plan.hpp>
#include <bimanual/planning/detail/skill_text.hpp>

#include <algorithm>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace bimanual {

// =============================================================================================
// Triplets and hand demands
// =============================================================================================

/// One output of the goal planner: o_i (where), g_i (what, free-form) and a_i (the planner's
/// free-form abstract skill, later refined to a canonical one).
struct SubgoalTriplet {
  point_id object_point = 0; ///< o_i
  std::string goal;          ///< g_i, e.g. "grab the lunch box"
  std::string skill;         ///< a_i, e.g. "grab an item with one hand"
};

/// An object a subgoal names, normalized: lower case, articles and determiners dropped.
struct ObjectMention {
  std::string name;     ///< e.g. "lunch box", "bottle of coke"; a placeholder ("it", "item") or empty when unnamed
  bool specific = true; ///< false for a new instance ("a bottle", "another cup"): never the same as another mention
  unsigned count = 1;   ///< how many ("two bottles" -> 2)
  friend bool operator==(const ObjectMention&, const ObjectMention&) = default;
};

/// What one action of a subgoal does to the hands.
enum class HandEffect : std::uint8_t {
  takes,     ///< the object stays in hand afterwards (grasp, grab, pick up, take, carry, ...)
  frees,     ///< the hand lets the object go (put, place, drop, release, hand over, insert, ...)
  uses,      ///< acts on the object and keeps nothing new (press, open, pour, close, ...)
  transfers  ///< moves a held object to the other hand (it stays held)
};

/// The effect's name ("takes", "frees", "uses", "transfers").
[[nodiscard]] constexpr std::string_view to_string(HandEffect e) noexcept {
  switch (e) {
    case HandEffect::takes: return "takes";
    case HandEffect::frees: return "frees";
    case HandEffect::uses: return "uses";
    case HandEffect::transfers: return "transfers";
  }
  return "uses";
}

/// One manipulation named by a subgoal ("put the lunch box inside the microwave").
struct ObjectAction {
  HandEffect effect = HandEffect::uses; ///< what it does to the hands
  std::string verb;                     ///< the verb's base form as matched ("put", "pick up", "open")
  ObjectMention object;                     ///< the noun phrase after the verb
  bool opens = false;                   ///< it makes the object's inside reachable (open, unlock, lift the lid)
  std::optional<ObjectMention> interior;    ///< the container it reaches into or out of; an empty name for a bare "inside"
  std::optional<ObjectMention> tool;        ///< what it works with ("with the watering can", "using the kettle"), not a hand
  std::optional<Hand> to_hand;          ///< for a transfer, the receiving hand when named
  friend bool operator==(const ObjectAction&, const ObjectAction&) = default;
};

/// How a subgoal leaves the hands.
enum class HoldChange : std::uint8_t {
  none,  ///< nothing new is held and nothing held is let go
  holds, ///< a hand keeps something afterwards
  frees  ///< a hand lets go of something it held before
};

/// What a subgoal asks of the hands. Read from the subgoal's text by `analyze_hand_demand`, or
/// supplied by the caller (e.g. from a retrieved canonical skill's coordination and hand preconditions).
struct HandDemand {
  /// Hands busy at the same time while the subgoal runs, counting a hand that keeps what the subgoal
  /// takes (1 or 2; 0 when it names no manipulation, e.g. "walk to the counter"). A hand that only
  /// keeps holding the `holding` object is not counted here.
  unsigned hands = 1;
  std::vector<ObjectAction> actions; ///< the manipulations, in the order the text names them
  std::optional<ObjectMention> holding;  ///< "while holding [A]": A stays in a hand throughout
  std::optional<Hand> hand;          ///< the acting hand when the text names one ("with the right hand")

  /// The net effect on the hands: `holds` when something taken stays held, else `frees` when
  /// something held before is let go, else `none`.
  [[nodiscard]] HoldChange change() const {
    std::vector<const ObjectMention*> taken;
    bool freed_earlier = false;
    for (const ObjectAction& a : actions) {
      if (a.effect == HandEffect::takes) {
        taken.push_back(&a.object);
      } else if (a.effect == HandEffect::frees) {
        auto it = std::find_if(taken.rbegin(), taken.rend(), [&](const ObjectMention* r) {
          return a.object.name.empty() || detail::text::is_placeholder(a.object.name) ||
                 detail::text::names_match(r->name, a.object.name);
        });
        if (it != taken.rend())
          taken.erase(std::next(it).base());
        else
          freed_earlier = true;
      }
    }
    if (!taken.empty()) return HoldChange::holds;
    return freed_earlier ? HoldChange::frees : HoldChange::none;
  }

  /// The object the subgoal is about: the first action's object with a name, else the held one; null if none.
  [[nodiscard]] const ObjectMention* primary_object() const noexcept {
    for (const ObjectAction& a : actions)
      if (!a.object.name.empty()) return &a.object;
    return holding ? &*holding : nullptr;
  }
  friend bool operator==(const HandDemand&, const HandDemand&) = default;
};

/// The normalized form of an object name ("The Lunch Box" -> "lunch box").
[[nodiscard]] inline std::string normalize_object_name(std::string_view text) { return detail::text::normalize_name(text); }

/// True when two normalized names denote the same object: equal, or one names the other more
/// fully with the same head noun ("box" / "lunch box", "coke bottle" / "bottle of coke").
[[nodiscard]] inline bool same_object_name(std::string_view a, std::string_view b) {
  return detail::text::names_match(a, b);
}

/// True when a name stands for "the object in hand" instead of naming one ("it", "the held item").
[[nodiscard]] inline bool is_placeholder_name(std::string_view name) noexcept { return detail::text::is_placeholder(name); }

namespace detail {

/// One clause of a subgoal text: the tokens [begin, end) and whether it runs at the same time as the one before.
struct demand_clause {
  std::size_t begin = 0;
  std::size_t end = 0;
  bool concurrent = false;
};

/// The hand demand read from one text (a goal or a skill).
[[nodiscard]] inline HandDemand analyze_one_text(std::string_view text) {
  namespace tx = detail::text;
  const tx::token_list t(text);
  const std::size_t n = t.size();
  HandDemand d;
  std::vector<char> skip(n, 0);
  if (const auto h = tx::find_holding(t)) {
    d.holding = ObjectMention{h->object.name, h->object.specific, h->object.count};
    for (std::size_t k = h->first_token; k < h->end_token; ++k) skip[k] = 1;
  }
  auto word = [&](std::size_t i) -> std::string_view { return i < n && !skip[i] ? t.word(i) : std::string_view{}; };

  // hand phrases
  bool two_marker = false, one_marker = false, other_hand = false, simultaneous = false;
  bool right = false, left = false;
  for (std::size_t i = 0; i < n; ++i) {
    const std::string_view w = word(i);
    if (w.empty()) continue;
    const std::string_view nx = word(i + 1);
    const bool hand_word = nx == "hand" || nx == "hands" || nx == "arm" || nx == "arms";
    if ((w == "both" || w == "two" || w == "2" || w == "each") && hand_word) two_marker = true;
    if (w == "two-handed" || w == "bimanual" || w == "bimanually" || w == "two-hand" || w == "both-hands")
      two_marker = true;
    if ((w == "one" || w == "single") && (nx == "hand" || nx == "arm")) one_marker = true;
    if (w == "one-handed" || w == "single-handed" || w == "unimanual" || w == "unimanually") one_marker = true;
    if (w == "simultaneously" || w == "meanwhile" || w == "concurrently" ||
        (w == "same" && nx == "time" && i >= 2 && word(i - 1) == "the" && word(i - 2) == "at"))
      simultaneous = true;
    const bool right_word = w == "right" || w == "right-hand" || w == "right-handed";
    const bool left_word = w == "left" || w == "left-hand" || w == "left-handed";
    const bool names_hand = (w == "right" || w == "left" || w == "other") ? hand_word : (right_word || left_word);
    if (!names_hand) continue;
    // "to the left hand" names the receiving hand of a transfer, not the acting one
    std::size_t k = i;
    while (k > 0 && word(k - 1) == "the") --k;
    if (k > 0 && (word(k - 1) == "to" || word(k - 1) == "into")) continue;
    if (w == "other") other_hand = true;
    else if (right_word) right = true;
    else left = true;
  }
  if (right && left) two_marker = true;
  if (one_marker && other_hand) two_marker = true;
  if (right != left) d.hand = right ? Hand::right : Hand::left;

  // clauses
  std::vector<demand_clause> clauses;
  {
    std::size_t start = 0;
    bool open = false, next_concurrent = false;
    for (std::size_t i = 0; i <= n; ++i) {
      const std::string_view w = i < n ? t.word(i) : std::string_view{};
      const bool boundary = i == n || skip[i] || t.separator(i) || w == "and" || w == "then" || w == "before" ||
                            w == "after" || w == "while" || w == "whilst" || w == "meanwhile" ||
                            w == "simultaneously" || w == "concurrently";
      if (boundary) {
        if (open) clauses.push_back({start, i, next_concurrent});
        if (open) next_concurrent = false;
        open = false;
        if (i < n && !skip[i] && (w == "while" || w == "whilst" || w == "meanwhile")) next_concurrent = true;
      } else if (!open) {
        open = true;
        start = i;
      }
    }
  }

  bool any_concurrent = false;
  std::optional<tx::verb_kind> prev_kind;
  std::string prev_verb;
  for (const demand_clause& c : clauses) {
    std::size_t p = c.begin;
    while (p < c.end) {
      while (p < c.end && tx::one_of(t.word(p), tx::fillers)) ++p;
      if (p >= c.end) break;
      tx::verb_kind kind = tx::verb_kind::use;
      std::string verb;
      std::size_t q = p;
      bool vm_known = true;
      if (const auto vm = tx::match_verb(t, p, c.end)) {
        kind = vm->entry->kind;
        verb = std::string(vm->entry->first);
        if (!vm->entry->rest.empty()) {
          verb += ' ';
          verb += vm->entry->rest;
        }
        q = vm->end;
      } else if (prev_kind && (tx::one_of(t.word(p), tx::determiners) || c.end - p == 1)) {
        kind = *prev_kind;  // "grab the cup and the saucer": the verb carries over
        verb = prev_verb;
      } else {
        verb = std::string(t.word(p));  // an unknown verb acts on what follows it
        q = p + 1;
        vm_known = false;
      }
      prev_kind = kind;
      prev_verb = verb;
      if (kind == tx::verb_kind::no_hands) break;
      // particles and "onto" right after the verb ("pick the cup up" keeps its particle at the end)
      while (q < c.end && (t.word(q) == "up" || t.word(q) == "down" || t.word(q) == "away" || t.word(q) == "back" ||
                           t.word(q) == "off" || t.word(q) == "onto" || (t.word(q) == "out" && t.word(q + 1) != "of")))
        ++q;
      const tx::noun_phrase np = tx::read_noun_phrase(t, q, c.end);
      if (const std::string h = tx::head_noun(np.name); (h == "hand" || h == "arm") && !vm_known) {
        // "use the left hand to press the button", "using the left hand, press ...": the action follows
        p = np.end;
        if (t.word(p) == "to") ++p;
        continue;
      }
      ObjectAction a;
      a.verb = verb;
      a.object = ObjectMention{np.name, np.specific, np.count};
      switch (kind) {
        case tx::verb_kind::take: a.effect = HandEffect::takes; break;
        case tx::verb_kind::free: a.effect = HandEffect::frees; break;
        case tx::verb_kind::open: a.effect = HandEffect::uses; a.opens = true; break;
        case tx::verb_kind::transfer: a.effect = HandEffect::transfers; break;
        case tx::verb_kind::lift_like: {
          const auto ws = tx::words_of(np.name);
          bool lid = false;
          for (std::string_view w : ws) lid = lid || tx::one_of(w, tx::lid_words);
          a.effect = lid ? HandEffect::uses : HandEffect::takes;
          a.opens = lid;
          break;
        }
        default: a.effect = HandEffect::uses; break;
      }
      // "to the left / right / other hand" after a handing verb is a hand-to-hand transfer
      const std::string_view verb_first = std::string_view(verb).substr(0, std::string_view(verb).find(' '));
      if (a.effect == HandEffect::transfers || tx::one_of(verb_first, tx::handover_verbs)) {
        for (std::size_t k = np.end; k < c.end; ++k) {
          if (t.word(k) != "to") continue;
          std::size_t m = k + 1;
          if (t.word(m) == "the") ++m;
          const std::string_view which = t.word(m);
          if ((which == "other" || which == "right" || which == "left") && t.word(m + 1) == "hand") {
            a.effect = HandEffect::transfers;
            if (which != "other") a.to_hand = which == "right" ? Hand::right : Hand::left;
          }
          break;
        }
        if (a.effect == HandEffect::transfers && (a.object.name.empty() || a.object.name == "hands"))
          a.object = ObjectMention{"it", true, 1};
      }
      // the container reached into or out of
      for (std::size_t k = np.end; k < c.end; ++k) {
        const std::string_view w = t.word(k);
        if (w == "in" && t.word(k + 1) == "front") { ++k; continue; }
        const bool into = w == "into" || w == "inside" || w == "in" || w == "within";
        const bool out_of = w == "out" || w == "from";
        if (!into && !out_of) continue;
        std::size_t m = k + 1;
        if (t.word(m) == "of" || t.word(m) == "to" || (out_of && (t.word(m) == "inside" || t.word(m) == "within"))) ++m;
        const tx::noun_phrase where = tx::read_noun_phrase(t, m, c.end);
        const std::string h = tx::head_noun(where.name);
        if (h == "hand" || h == "arm") continue;  // "in the right hand"
        if (w == "from" && where.name.empty()) continue;
        a.interior = ObjectMention{where.name, where.specific, where.count};
        break;
      }
      // the tool it works with
      for (std::size_t k = np.end; k < c.end; ++k) {
        if (t.word(k) != "with" && t.word(k) != "using") continue;
        const tx::noun_phrase with = tx::read_noun_phrase(t, k + 1, c.end);
        const std::string h = tx::head_noun(with.name);
        if (with.name.empty() || h == "hand" || h == "arm") continue;
        a.tool = ObjectMention{with.name, with.specific, with.count};
        break;
      }
      // "take out the milk": the verb's own "out" reaches into an unnamed container
      if (!a.interior && kind == tx::verb_kind::take && verb.size() > 4 && verb.substr(verb.size() - 4) == " out")
        a.interior = ObjectMention{"", true, 1};
      if (c.concurrent) any_concurrent = true;
      d.actions.push_back(std::move(a));
      break;
    }
  }

  // hands at once
  if (d.actions.empty()) {
    d.hands = two_marker ? 2u : (one_marker ? 1u : 0u);
    return d;
  }
  if (two_marker) {
    d.hands = 2;
  } else if (one_marker) {
    d.hands = 1;
  } else {
    struct in_hand { const ObjectMention* ref; unsigned hands; };
    std::vector<in_hand> held;
    unsigned now = 0, peak = 0;
    auto find = [&](const ObjectMention& r) {
      return std::find_if(held.rbegin(), held.rend(), [&](const in_hand& h) {
        return r.name.empty() || tx::is_placeholder(r.name) || tx::names_match(h.ref->name, r.name);
      });
    };
    for (const ObjectAction& a : d.actions) {
      if (a.effect == HandEffect::takes) {
        const unsigned h = a.object.count >= 2 ? 2u : 1u;
        held.push_back({&a.object, h});
        now += h;
        peak = std::max(peak, now);
      } else if (a.effect == HandEffect::transfers) {
        peak = 2;
      } else {
        const auto it = held.empty() ? held.rend() : find(a.object);
        if (it != held.rend()) {
          peak = std::max(peak, now);
          if (a.effect == HandEffect::frees) {
            now -= it->hands;
            held.erase(std::next(it).base());
          }
        } else {
          peak = std::max(peak, now + 1);
        }
      }
    }
    if ((simultaneous || any_concurrent) && d.actions.size() >= 2) peak = std::max(peak, 2u);
    d.hands = std::clamp(peak, 1u, 2u);
  }
  return d;
}

} // namespace detail

/// The hand demand of one text: hands needed at once, the manipulations (verb, object, effect),
/// the "while holding [A]" object and the named hand. The vocabulary is in docs/merge_rule.md.
[[nodiscard]] inline HandDemand analyze_hand_demand(std::string_view text) { return detail::analyze_one_text(text); }

/// The hand demand of a subgoal from its goal and its abstract skill: the goal's actions (the skill's
/// when the goal names none), the larger hand count, and the goal's holding object and hand (else the skill's).
[[nodiscard]] inline HandDemand analyze_hand_demand(std::string_view goal, std::string_view skill) {
  HandDemand g = detail::analyze_one_text(goal);
  HandDemand s = detail::analyze_one_text(skill);
  g.hands = std::max(g.hands, s.hands);
  if (g.actions.empty()) g.actions = std::move(s.actions);
  if (!g.holding) g.holding = std::move(s.holding);
  if (!g.hand) g.hand = s.hand;
  return g;
}

/// The hand demand of a triplet, from its goal g_i and skill a_i.
[[nodiscard]] inline HandDemand analyze_hand_demand(const SubgoalTriplet& t) { return analyze_hand_demand(t.goal, t.skill); }

// =============================================================================================
// Customization points
// =============================================================================================

/// Anything that says whether two object points are adjacent (the library's adjacency graph, or the
/// user's own): `bool adjacent(point_id, point_id) const`. Treated as symmetric.
template <class G>
concept PointAdjacency = requires(const G& g, point_id a, point_id b) {
  { g.adjacent(a, b) } -> std::convertible_to<bool>;
};

/// A reach predicate: `bool(point_id anchor, point_id other)`, true when a stance at `anchor` can work
/// on `other` (e.g. `other`'s interaction points are among those sampled from `anchor`'s stance).
template <class R>
concept ReachPredicate = std::predicate<const R&, point_id, point_id>;

/// A source of hand demands: `(const SubgoalTriplet&) const` returning a `HandDemand`, or an
/// `std::optional<HandDemand>` whose empty value means "read it from the text".
template <class P>
concept DemandProvider = requires(const P& p, const SubgoalTriplet& t) {
  { p(t) } -> std::convertible_to<std::optional<HandDemand>>;
};

/// The default demand provider: `analyze_hand_demand` over the triplet's goal and skill.
struct TextDemands {
  /// The text analysis of `t`.
  [[nodiscard]] std::optional<HandDemand> operator()(const SubgoalTriplet& t) const { return analyze_hand_demand(t); }
};

/// The default reach: a stance at `anchor` reaches `other` when they are the same point or adjacent.
struct AdjacentReach {};

// =============================================================================================
// Merge results
// =============================================================================================

/// An object in a hand between subgoals, as the merge rule tracks it.
struct HeldObject {
  std::string object;                    ///< the name its grasp gave it
  unsigned hands = 1;                    ///< hands busy with it (2 for "carry the box with two hands")
  std::optional<Hand> hand;              ///< which hand, when the text or the caller named it
  std::optional<std::size_t> grasp_step; ///< the triplet that grasped it; empty when held from the start
  friend bool operator==(const HeldObject&, const HeldObject&) = default;
};

/// How a later step refers to an object an earlier step grasped.
enum class ContinuityKind : std::uint8_t {
  while_holding, ///< "while holding [A]": A stays in hand throughout the step
  uses_held      ///< the step acts on the held A (puts it inside, pours from it, hands it over)
};

/// The continuity kind's name ("while_holding", "uses_held").
[[nodiscard]] constexpr std::string_view to_string(ContinuityKind k) noexcept {
  return k == ContinuityKind::while_holding ? "while_holding" : "uses_held";
}

/// A resolved continuity: step `step` is bound to the grasp of `object` made by `grasp_step`.
struct Continuity {
  ContinuityKind kind = ContinuityKind::while_holding; ///< how the step refers to A
  std::size_t step = 0;                                ///< the referring triplet
  std::string object;                                  ///< A, as its grasp named it
  std::optional<std::size_t> grasp_step;               ///< the grasping triplet; empty when held from the start
  std::optional<std::size_t> grasp_subgoal;            ///< the merged subgoal that holds the grasping triplet
  unsigned hands = 1;                                  ///< hands busy with A
  std::optional<Hand> hand;                            ///< the hand holding A, when known
  friend bool operator==(const Continuity&, const Continuity&) = default;
};

/// A "while holding [A]" that no earlier grasp (still held) explains.
struct UnresolvedContinuity {
  std::size_t step = 0; ///< the referring triplet
  std::string object;   ///< A, as the step names it
  friend bool operator==(const UnresolvedContinuity&, const UnresolvedContinuity&) = default;
};

/// How a member joined the merged subgoal.
enum class JoinKind : std::uint8_t {
  first,      ///< the subgoal's first member
  parallel,   ///< independent of the earlier members: runs alongside them, one bimanual step
  sequential, ///< needs an earlier member's result (e.g. open, then put inside): ordered tuples, same stance
  continuity  ///< continues a grasp made by an earlier member, or shares one with it ("while holding [A]")
};

/// The join kind's name ("first", "parallel", "sequential", "continuity").
[[nodiscard]] constexpr std::string_view to_string(JoinKind k) noexcept {
  switch (k) {
    case JoinKind::first: return "first";
    case JoinKind::parallel: return "parallel";
    case JoinKind::sequential: return "sequential";
    case JoinKind::continuity: return "continuity";
  }
  return "first";
}

/// Why a triplet did or did not join the subgoal before it.
enum class MergeReason : std::uint8_t {
  merged_parallel,   ///< joined: independent, and the hands suffice for running alongside
  merged_sequential, ///< joined: depends on an earlier member, hands suffice step by step
  merged_continuity, ///< joined: continues (or shares) a grasp of an earlier member
  merging_disabled,  ///< not joined: merging is switched off (`MergeOptions::merging`)
  not_adjacent,      ///< not joined: its object point is neither the same as nor adjacent to the previous one
  exclusive_object,  ///< not joined: both grasp the same object, or one grasps what the other puts down first
  order_conflict,    ///< not joined: the earlier member needs this one's result (listed in the wrong order)
  hands_exceeded,    ///< not joined: the hands it needs plus those busy exceed two
  no_joint_reach     ///< not joined: no member point reaches all members
};

/// The reason's name ("merged_parallel", ..., "no_joint_reach").
[[nodiscard]] constexpr std::string_view to_string(MergeReason r) noexcept {
  switch (r) {
    case MergeReason::merged_parallel: return "merged_parallel";
    case MergeReason::merged_sequential: return "merged_sequential";
    case MergeReason::merged_continuity: return "merged_continuity";
    case MergeReason::merging_disabled: return "merging_disabled";
    case MergeReason::not_adjacent: return "not_adjacent";
    case MergeReason::exclusive_object: return "exclusive_object";
    case MergeReason::order_conflict: return "order_conflict";
    case MergeReason::hands_exceeded: return "hands_exceeded";
    case MergeReason::no_joint_reach: return "no_joint_reach";
  }
  return "merging_disabled";
}

/// True for the reasons that joined.
[[nodiscard]] constexpr bool is_merge(MergeReason r) noexcept {
  return r == MergeReason::merged_parallel || r == MergeReason::merged_sequential ||
         r == MergeReason::merged_continuity;
}

/// The decision taken for one triplet (every triplet but the first).
struct MergeDecision {
  std::size_t step = 0;                          ///< the triplet
  MergeReason reason = MergeReason::not_adjacent; ///< what was decided, and why
  /// True when the triplet joined the subgoal before it.
  [[nodiscard]] constexpr bool merged() const noexcept { return is_merge(reason); }
  friend bool operator==(const MergeDecision&, const MergeDecision&) = default;
};

/// One subgoal after merging: ONE stance (at `anchor`) and ONE tuple list for all its members.
struct MergedSubgoal {
  point_id anchor = 0;                 ///< o_t: the member point whose stance reaches every member
  std::vector<point_id> object_points; ///< the members' object points, first mention order, no repeats
  std::string goal;                    ///< g_t: the members' goals joined with " and "
  std::string skill;                   ///< a_t: the members' abstract skills joined with " and "
  std::vector<std::size_t> sources;    ///< the triplets merged here, in order
  std::vector<JoinKind> joins;         ///< how each source joined (aligned with `sources`)
  std::vector<Continuity> continuity;  ///< the members' resolved references to earlier grasps
  std::vector<HeldObject> held_before; ///< what the hands hold when the subgoal starts
  std::vector<HeldObject> held_after;  ///< what they hold when it ends
  friend bool operator==(const MergedSubgoal&, const MergedSubgoal&) = default;
};

/// The outcome of merging a triplet list.
struct MergeResult {
  std::vector<MergedSubgoal> subgoals;                     ///< in visiting order
  std::vector<UnresolvedContinuity> unresolved_continuity; ///< "while holding [A]" with no grasp of A in hand
  std::vector<MergeDecision> decisions;                    ///< one per triplet after the first
  std::vector<HandDemand> demands;                         ///< the demand used per triplet (held names resolved)

  /// The index of the subgoal that holds triplet `step`, or `npos`.
  [[nodiscard]] std::size_t subgoal_of(std::size_t step) const noexcept {
    for (std::size_t s = 0; s < subgoals.size(); ++s)
      for (std::size_t src : subgoals[s].sources)
        if (src == step) return s;
    return npos;
  }
  /// "No subgoal".
  static constexpr std::size_t npos = static_cast<std::size_t>(-1);
};

/// Options of `merge_subgoals`.
struct MergeOptions {
  /// False reproduces the paper's "w/o BSP" ablation: every triplet is its own subgoal and no
  /// continuity is resolved (nothing is reported unresolved either).
  bool merging = true;
  /// What the hands hold before the first triplet (both free unless the scene says otherwise).
  std::vector<HeldObject> initially_held;
};

/// The merged subgoal as a plan subgoal (object point = anchor, no tuples yet).
[[nodiscard]] inline Subgoal to_subgoal(const MergedSubgoal& m) { return Subgoal{m.anchor, m.goal, m.skill, {}}; }

/// All merged subgoals as plan subgoals, in order.
[[nodiscard]] inline std::vector<Subgoal> to_subgoals(const MergeResult& r) {
  std::vector<Subgoal> out;
  out.reserve(r.subgoals.size());
  for (const MergedSubgoal& m : r.subgoals) out.push_back(to_subgoal(m));
  return out;
}

// =============================================================================================
// The merge rule
// =============================================================================================

namespace detail {

/// A held object with a serial number, so references to it survive renaming and removal.
struct held_entry {
  HeldObject held;
  std::size_t serial = 0;
};

/// The most recent held entry that `name` refers to: a placeholder or empty name refers to the
/// most recent one; otherwise an equal name wins over a looser match.
[[nodiscard]] inline std::optional<std::size_t> find_held(const std::vector<held_entry>& l, std::string_view name,
                                                          bool placeholder_ok) {
  if (l.empty()) return std::nullopt;
  if (name.empty() || text::is_placeholder(name)) {
    if (!placeholder_ok) return std::nullopt;
    return l.size() - 1;
  }
  for (std::size_t k = l.size(); k-- > 0;)
    if (l[k].held.object == name) return k;
  for (std::size_t k = l.size(); k-- > 0;)
    if (text::names_match(l[k].held.object, name)) return k;
  return std::nullopt;
}

/// What the hand bookkeeping says about one triplet.
struct step_state {
  HandDemand demand;                         ///< with names of held objects resolved
  std::vector<held_entry> before;            ///< held objects before the step
  std::vector<std::size_t> used;             ///< serials of held entries (from before) the step acts on
  std::vector<std::size_t> created;          ///< serials of entries the step's grasps create
  std::vector<std::size_t> bound;            ///< serials its continuity binds to (holding and used)
  std::vector<Continuity> continuity;        ///< resolved references
  unsigned step_hands = 0;                   ///< hands busy while it runs, counting hands on what it acts on
};

/// Hands busy in `l` with entries other than `excluded`.
[[nodiscard]] inline unsigned busy_hands(const std::vector<held_entry>& l, const std::vector<std::size_t>& excluded) {
  unsigned n = 0;
  for (const held_entry& e : l)
    if (std::find(excluded.begin(), excluded.end(), e.serial) == excluded.end()) n += e.held.hands;
  return n;
}

/// The hand bookkeeping of a whole triplet list.
struct hand_track {
  std::vector<step_state> steps;   ///< one per triplet
  std::vector<held_entry> after_last;///< held objects after the last triplet
};

/// Walks the triplets in order, tracking what the hands hold: resolves "while holding [A]" and
/// held-object references, and records per-step bookkeeping.
inline hand_track track_hands(std::vector<HandDemand> demands, const std::vector<HeldObject>& initial,
                              std::vector<UnresolvedContinuity>& unresolved) {
  hand_track track;
  std::vector<step_state>& steps = track.steps;
  steps.resize(demands.size());
  std::vector<held_entry> ledger;
  std::size_t next_serial = 0;
  for (const HeldObject& h : initial) ledger.push_back({h, next_serial++});
  for (std::size_t i = 0; i < demands.size(); ++i) {
    step_state& s = steps[i];
    s.demand = std::move(demands[i]);
    s.before = ledger;
    HandDemand& d = s.demand;
    std::optional<std::size_t> holding_serial;
    auto bind = [&](ContinuityKind kind, const held_entry& e) {
      s.bound.push_back(e.serial);
      s.continuity.push_back(
          Continuity{kind, i, e.held.object, e.held.grasp_step, std::nullopt, e.held.hands, e.held.hand});
    };
    if (d.holding) {
      if (const auto k = find_held(ledger, d.holding->name, true)) {
        holding_serial = ledger[*k].serial;
        d.holding->name = ledger[*k].held.object;
        bind(ContinuityKind::while_holding, ledger[*k]);
      } else {
        unresolved.push_back({i, d.holding->name});
      }
    }
    std::size_t takes = 0;
    for (const ObjectAction& a : d.actions) takes += a.effect == HandEffect::takes ? 1u : 0u;
    for (ObjectAction& a : d.actions) {
      if (a.effect == HandEffect::takes) {
        const bool both = a.object.count >= 2 || (d.actions.size() == 1 && d.hands >= 2);
        const unsigned h = std::min(std::max(d.hands, 1u), both ? 2u : 1u);
        std::optional<Hand> which = h == 1 && takes == 1 ? d.hand : std::nullopt;
        s.created.push_back(next_serial);
        ledger.push_back({HeldObject{a.object.name, h, which, i}, next_serial++});
        continue;
      }
      const bool placeholder_ok = a.effect != HandEffect::uses || !a.object.name.empty();
      std::optional<std::size_t> k = find_held(ledger, a.object.name, placeholder_ok);
      ObjectMention* named = &a.object;
      // an action that does not act on a held object may still work with one: its tool or its source
      if (!k && a.effect == HandEffect::uses && a.tool && (k = find_held(ledger, a.tool->name, true))) named = &*a.tool;
      if (!k && a.effect == HandEffect::uses && a.interior && !a.interior->name.empty() &&
          (k = find_held(ledger, a.interior->name, true)))
        named = &*a.interior;
      if (!k) continue;
      held_entry& e = ledger[*k];
      named->name = e.held.object;
      const bool from_before = std::find(s.created.begin(), s.created.end(), e.serial) == s.created.end();
      if (from_before) {
        if (std::find(s.used.begin(), s.used.end(), e.serial) == s.used.end()) s.used.push_back(e.serial);
        if (holding_serial != e.serial &&
            std::find(s.bound.begin(), s.bound.end(), e.serial) == s.bound.end())
          bind(ContinuityKind::uses_held, e);
      }
      if (a.effect == HandEffect::frees) {
        ledger.erase(ledger.begin() + static_cast<std::ptrdiff_t>(*k));
      } else if (a.effect == HandEffect::transfers) {
        e.held.hand = a.to_hand ? a.to_hand : (e.held.hand ? std::optional<Hand>(other(*e.held.hand)) : std::nullopt);
      }
    }
    unsigned on_used = 0;
    for (const held_entry& e : s.before)
      if (std::find(s.used.begin(), s.used.end(), e.serial) != s.used.end()) on_used += e.held.hands;
    s.step_hands = std::min(2u, std::max(d.hands, on_used));
  }
  track.after_last = std::move(ledger);
  return track;
}

/// How a later member relates to an earlier one.
enum class pair_relation : std::uint8_t { independent, depends, exclusive, order_conflict };

/// The relation of `later` to `earlier` by the objects they name (docs/merge_rule.md, "Object relations").
[[nodiscard]] inline pair_relation relate(const HandDemand& earlier, const HandDemand& later) {
  auto same = [](const ObjectMention& a, const ObjectMention& b) { return text::names_match(a.name, b.name); };
  auto same_specific = [&](const ObjectMention& a, const ObjectMention& b) { return a.specific && b.specific && same(a, b); };
  auto is_take = [](const ObjectAction& a) { return a.effect == HandEffect::takes; };
  auto is_free = [](const ObjectAction& a) { return a.effect == HandEffect::frees; };
  // exclusive: the same object wanted in ways that exclude each other
  for (const ObjectAction& e : earlier.actions)
    for (const ObjectAction& l : later.actions) {
      if (is_take(e) && is_take(l) && same_specific(e.object, l.object)) return pair_relation::exclusive;
      if (is_free(e) && is_take(l) && l.object.specific && same(e.object, l.object)) return pair_relation::exclusive;
      if (is_free(e) && is_free(l) && same_specific(e.object, l.object)) return pair_relation::exclusive;
    }
  // order conflict: the earlier one needs what the later one does
  for (const ObjectAction& e : earlier.actions)
    for (const ObjectAction& l : later.actions)
      if (e.interior && !e.interior->name.empty() && l.opens && text::container_matches(l.object.name, e.interior->name))
        return pair_relation::order_conflict;
  if (earlier.holding)
    for (const ObjectAction& l : later.actions)
      if (is_take(l) && same(*earlier.holding, l.object)) return pair_relation::order_conflict;
  // depends: the later one needs the earlier one's result, or both act on one object in turn
  for (const ObjectAction& e : earlier.actions) {
    for (const ObjectAction& l : later.actions) {
      if (same(e.object, l.object) && !(is_take(e) && is_take(l))) return pair_relation::depends;
      if (e.opens && l.interior && text::container_matches(e.object.name, l.interior->name)) return pair_relation::depends;
    }
    if (later.holding && same(e.object, *later.holding)) return pair_relation::depends;
  }
  if (earlier.holding) {
    if (later.holding && same(*earlier.holding, *later.holding)) return pair_relation::depends;
    for (const ObjectAction& l : later.actions)
      if (same(*earlier.holding, l.object)) return pair_relation::depends;
  }
  return pair_relation::independent;
}

/// Removes trailing spaces and full stops.
[[nodiscard]] inline std::string trim_text(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && s[b] == ' ') ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '.')) --e;
  return std::string(s.substr(b, e - b));
}

/// Copies the held objects of a ledger.
[[nodiscard]] inline std::vector<HeldObject> held_objects(const std::vector<held_entry>& l) {
  std::vector<HeldObject> out;
  out.reserve(l.size());
  for (const held_entry& e : l) out.push_back(e.held);
  return out;
}

} // namespace detail

/// The bimanual merge rule over the planner's triplets (docs/merge_rule.md). A triplet joins the
/// subgoal before it when (1) its object point is the same as or adjacent to the previous member's
/// (or to that of the member whose grasp it continues), (2) the hands suffice: alongside the members
/// it runs with when independent, step by step when it depends on them, counting hands still holding
/// objects from earlier steps, (3) no member wants the same object in an excluding way, (4) no member
/// needs its result, and (5) one member point reaches all members (`reach`; default: same or adjacent).
/// "While holding [A]" binds to the latest grasp of A still held; one with no such grasp is reported
/// in `unresolved_continuity`. `demands` may supply hand demands instead of the text analysis.
template <class G, class Demands = TextDemands, class Reach = AdjacentReach>
[[nodiscard]] MergeResult merge_subgoals(std::span<const SubgoalTriplet> triplets, const G& adjacency,
                                         const MergeOptions& options = {}, const Demands& demands = {},
                                         const Reach& reach = {}) {
  static_assert(PointAdjacency<G>,
                "merge_subgoals: the adjacency type lacks `bool adjacent(point_id, point_id) const`");
  static_assert(DemandProvider<Demands>,
                "merge_subgoals: the demand provider lacks `operator()(const SubgoalTriplet&) const` returning "
                "HandDemand or std::optional<HandDemand>");
  static_assert(std::is_same_v<Reach, AdjacentReach> || ReachPredicate<Reach>,
                "merge_subgoals: the reach predicate lacks `bool operator()(point_id anchor, point_id other) const`");

  MergeResult result;
  const std::size_t n = triplets.size();
  std::vector<HandDemand> ds;
  ds.reserve(n);
  for (const SubgoalTriplet& t : triplets) {
    std::optional<HandDemand> d = demands(t);
    ds.push_back(d ? std::move(*d) : analyze_hand_demand(t));
  }

  if (!options.merging) {
    for (std::size_t i = 0; i < n; ++i) {
      const SubgoalTriplet& t = triplets[i];
      MergedSubgoal m;
      m.anchor = t.object_point;
      m.object_points = {t.object_point};
      m.goal = t.goal;
      m.skill = t.skill;
      m.sources = {i};
      m.joins = {JoinKind::first};
      result.subgoals.push_back(std::move(m));
      if (i > 0) result.decisions.push_back({i, MergeReason::merging_disabled});
    }
    result.demands = std::move(ds);
    return result;
  }

  detail::hand_track track = detail::track_hands(std::move(ds), options.initially_held, result.unresolved_continuity);
  const std::vector<detail::step_state>& steps = track.steps;

  auto same_or_adjacent = [&](point_id a, point_id b) -> bool {
    return a == b || static_cast<bool>(adjacency.adjacent(a, b)) || static_cast<bool>(adjacency.adjacent(b, a));
  };
  auto reaches = [&](point_id anchor, point_id other) -> bool {
    if (anchor == other) return true;
    if constexpr (std::is_same_v<Reach, AdjacentReach>)
      return same_or_adjacent(anchor, other);
    else
      return static_cast<bool>(std::invoke(reach, anchor, other));
  };
  auto contains = [](const std::vector<std::size_t>& v, std::size_t x) {
    return std::find(v.begin(), v.end(), x) != v.end();
  };

  struct group {
    std::vector<std::size_t> members;
    std::vector<JoinKind> joins;
    std::size_t phase_start = 0;
    point_id anchor = 0;
  };
  std::vector<group> groups;

  for (std::size_t i = 0; i < n; ++i) {
    const point_id p = triplets[i].object_point;
    if (i == 0) {
      groups.push_back({{0}, {JoinKind::first}, 0, p});
      continue;
    }
    group& g = groups.back();
    const detail::step_state& si = steps[i];
    MergeReason reason = MergeReason::merged_parallel;
    bool near = same_or_adjacent(p, triplets[g.members.back()].object_point);
    bool continues = false;
    for (std::size_t serial : si.bound)
      for (std::size_t m : g.members) {
        if (contains(steps[m].created, serial)) {
          continues = true;
          near = near || same_or_adjacent(p, triplets[m].object_point);
        } else if (contains(steps[m].bound, serial)) {
          continues = true;
        }
      }
    bool depends = false;
    std::optional<point_id> anchor;
    if (!near) {
      reason = MergeReason::not_adjacent;
    } else {
      for (std::size_t m : g.members) {
        const detail::pair_relation r = detail::relate(steps[m].demand, si.demand);
        if (r == detail::pair_relation::exclusive) { reason = MergeReason::exclusive_object; break; }
        if (r == detail::pair_relation::order_conflict) { reason = MergeReason::order_conflict; break; }
        if (r == detail::pair_relation::depends) depends = true;
      }
    }
    if (is_merge(reason)) {
      const bool sequential = depends || continues;
      unsigned need = 0;
      if (sequential) {
        need = detail::busy_hands(si.before, si.used) + si.step_hands;
      } else {
        std::vector<std::size_t> excluded = si.used;
        need = si.step_hands;
        for (std::size_t k = 0; k < g.members.size(); ++k) {
          const std::size_t m = g.members[k];
          if (m < g.phase_start) continue;
          excluded.insert(excluded.end(), steps[m].used.begin(), steps[m].used.end());
          need += steps[m].step_hands;
        }
        need += detail::busy_hands(steps[g.phase_start].before, excluded);
      }
      if (need > 2) reason = MergeReason::hands_exceeded;
      else reason = continues ? MergeReason::merged_continuity
                              : (depends ? MergeReason::merged_sequential : MergeReason::merged_parallel);
    }
    if (is_merge(reason)) {
      std::vector<point_id> pts;
      for (std::size_t m : g.members)
        if (std::find(pts.begin(), pts.end(), triplets[m].object_point) == pts.end())
          pts.push_back(triplets[m].object_point);
      if (std::find(pts.begin(), pts.end(), p) == pts.end()) pts.push_back(p);
      for (point_id c : pts)
        if (std::all_of(pts.begin(), pts.end(), [&](point_id q) { return reaches(c, q); })) {
          anchor = c;
          break;
        }
      if (!anchor) reason = MergeReason::no_joint_reach;
    }
    result.decisions.push_back({i, reason});
    if (!is_merge(reason)) {
      groups.push_back({{i}, {JoinKind::first}, i, p});
      continue;
    }
    const JoinKind join = reason == MergeReason::merged_continuity
                              ? JoinKind::continuity
                              : (reason == MergeReason::merged_sequential ? JoinKind::sequential : JoinKind::parallel);
    if (join != JoinKind::parallel) g.phase_start = i;
    g.members.push_back(i);
    g.joins.push_back(join);
    g.anchor = *anchor;
  }

  // build the merged subgoals
  std::vector<std::size_t> subgoal_of_step(n, 0);
  for (std::size_t s = 0; s < groups.size(); ++s)
    for (std::size_t m : groups[s].members) subgoal_of_step[m] = s;
  for (std::size_t s = 0; s < groups.size(); ++s) {
    const group& g = groups[s];
    MergedSubgoal out;
    out.anchor = g.anchor;
    out.sources = g.members;
    out.joins = g.joins;
    const bool several = g.members.size() > 1;
    for (std::size_t m : g.members) {
      const SubgoalTriplet& t = triplets[m];
      if (std::find(out.object_points.begin(), out.object_points.end(), t.object_point) == out.object_points.end())
        out.object_points.push_back(t.object_point);
      const bool bound_holding =
          std::any_of(steps[m].continuity.begin(), steps[m].continuity.end(),
                      [](const Continuity& c) { return c.kind == ContinuityKind::while_holding; });
      std::string goal = detail::trim_text(several && bound_holding ? detail::text::without_holding_phrase(t.goal)
                                                                    : std::string(t.goal));
      if (!several) goal = t.goal;
      if (!goal.empty()) {
        if (!out.goal.empty()) out.goal += " and ";
        out.goal += goal;
      }
      const std::string skill = several ? detail::trim_text(t.skill) : t.skill;
      if (!skill.empty()) {
        if (!out.skill.empty()) out.skill += " and ";
        out.skill += skill;
      }
      for (Continuity c : steps[m].continuity) {
        if (c.grasp_step) c.grasp_subgoal = subgoal_of_step[*c.grasp_step];
        out.continuity.push_back(std::move(c));
      }
    }
    out.held_before = detail::held_objects(steps[g.members.front()].before);
    const std::size_t after = g.members.back() + 1;
    out.held_after = detail::held_objects(after < n ? steps[after].before : track.after_last);
    result.subgoals.push_back(std::move(out));
  }
  for (const detail::step_state& s : steps) result.demands.push_back(s.demand);
  return result;
}

/// `merge_subgoals` over a vector of triplets.
template <class G, class Demands = TextDemands, class Reach = AdjacentReach>
[[nodiscard]] MergeResult merge_subgoals(const std::vector<SubgoalTriplet>& triplets, const G& adjacency,
                                         const MergeOptions& options = {}, const Demands& demands = {},
                                         const Reach& reach = {}) {
  return merge_subgoals(std::span<const SubgoalTriplet>(triplets), adjacency, options, demands, reach);
}

} // namespace bimanual
