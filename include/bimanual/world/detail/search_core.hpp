#pragma once
/// @file
/// The exact planner's engine: A* over (world state, where the agent stands) with the lexicographic cost
/// (tuples, walk, hand actions) and the relaxed bound on the tuples still needed, duplicate detection on the
/// state's hash, successors generated through the simulator's own step function, and an incumbent that ends
/// the search as soon as no open node can beat it. docs/planner.md describes the search and proves it optimal.

#include <bimanual/core/geometry.hpp>
#include <bimanual/core/hand.hpp>
#include <bimanual/core/primitive.hpp>
#include <bimanual/core/sampling.hpp>
#include <bimanual/core/scene.hpp>
#include <bimanual/core/tuple.hpp>
#include <bimanual/core/violation.hpp>
#include <bimanual/world/detail/search_heuristic.hpp>
#include <bimanual/world/relevance.hpp>
#include <bimanual/world/simulator.hpp>
#include <bimanual/world/state.hpp>
#include <bimanual/world/truth.hpp>

#include <compare>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <queue>
#include <unordered_map>
#include <utility>
#include <vector>

namespace bimanual::detail::search {

/// The cost of a partial plan, compared lexicographically: tuples (Op.), then walk in micrometres, then
/// active hand actions.
struct cost {
  std::uint32_t tuples = 0;  ///< Op. so far
  std::int64_t walk = 0;     ///< metres walked, in micrometres (integers: sums are exact)
  std::uint32_t actions = 0; ///< non-idle hand actions so far
  friend constexpr auto operator<=>(const cost&, const cost&) = default;
  /// This cost plus `o`.
  [[nodiscard]] constexpr cost plus(const cost& o) const noexcept {
    return {tuples + o.tuples, walk + o.walk, actions + o.actions};
  }
};

/// A tuple stored without its reason texts.
struct compact_tuple {
  Primitive right = Primitive::idle; ///< the right hand's action
  Primitive left = Primitive::idle;  ///< the left hand's action
  bool right_has_point = false;      ///< the right action names a point
  bool left_has_point = false;       ///< the left action names a point
  point_id right_point = 0;          ///< its point
  point_id left_point = 0;           ///< its point

  /// The full tuple (reasons empty).
  [[nodiscard]] BimanualTuple expand() const {
    BimanualTuple t;
    t.right.action = right;
    t.left.action = left;
    if (right_has_point) t.right.point = right_point;
    if (left_has_point) t.left.point = left_point;
    return t;
  }
};

/// "No node": the parent of the root, or no incumbent yet.
inline constexpr std::uint32_t no_node = std::numeric_limits<std::uint32_t>::max();

/// One search node: a world state where the agent stands (`at`: an object point index, -1 the start pose).
/// An `arrived` node has just walked there and must act before it may walk on (no empty subgoals).
struct node {
  WorldState state;          ///< the world
  cost g;                    ///< the best cost found to reach it
  std::uint32_t h = 0;       ///< lower bound on the tuples still needed (the heuristic)
  std::uint32_t parent = no_node; ///< the node it was reached from
  std::uint32_t next_same_hash = no_node; ///< the next node with the same key hash
  std::int32_t at = -1;      ///< object point index, -1 for the agent's start pose
  bool arrived = false;      ///< reached by a walk, no tuple yet at `at`
  bool closed = false;       ///< expanded
  bool walked = false;       ///< the edge from the parent is a walk (else a tuple)
  compact_tuple tuple;       ///< the tuple of the edge from the parent
};

/// One successor tuple at a stance: the tuple, the state after it and how many hands act.
struct successor {
  compact_tuple tuple;       ///< the tuple
  WorldState after;          ///< the state after it
  std::uint32_t actions = 0; ///< non-idle hand actions (1 or 2)
};

/// One candidate hand action.
struct candidate {
  Primitive action = Primitive::idle; ///< the primitive
  std::optional<point_id> point;      ///< the point (none: a release that names no point)
};

/// The successor generator: every valid tuple at a stance, through the simulator's step function.
/// The search's violation sink: the codes only (no message is built for a rejected candidate), kept
/// when `out` is given.
struct code_sink {
  std::vector<std::pair<Who, ViolationCode>>* out; ///< where (hand, code) pairs go, or null to drop them
  void code(std::size_t /*tuple*/, Who w, ViolationCode c) const {
    if (out) out->push_back({w, c});
  }
  void operator()(Violation&& v) const { code(v.tuple, v.hand, v.code); }
};

class tuple_generator {
 public:
  tuple_generator(SymbolicSimulator& sim, const Relevance& relevance) : sim_(sim), rel_(relevance) {}

  /// Fills `out` with every tuple valid at `stance` from state `s` (no both-idle tuple): singles first in
  /// candidate order, then pairs. Returns the number of step() calls made.
  std::size_t generate(const WorldState& s, const Pose& stance, std::vector<successor>& out) {
    out.clear();
    std::size_t steps = 0;
    const WorldTruth& w = sim_.truth();
    const Scene& scene = sim_.scene_in(s);
    const std::vector<SampledPoint>& sample = sim_.sample(s, stance);
    for (Hand h : {Hand::right, Hand::left}) {
      auto& list = cands_[index(h)];
      list.clear();
      const auto& grip = s.hands().of(h);
      // Release first: among equally good plans a handover or a set-down then reads as a release. A release
      // names no point (so it never shares a point with the other hand's action, which the core rules would
      // call a conflict), except where the action table has an entry for releasing at a point of the object.
      if (grip) {
        list.push_back({Primitive::release, std::nullopt});
        const object_index x = w.object_of_point_id(grip->point);
        if (x != no_object)
          for (std::uint32_t pi : w.objects()[x].points)
            if (w.rule(pi, Primitive::release)) list.push_back({Primitive::release, scene.interaction_points[pi].id});
      }
      for (const SampledPoint& sp : sample) {
        const auto pi = static_cast<std::uint32_t>(sp.point - scene.interaction_points.data());
        PrimitiveSet keep = rel_.actions[pi];
        if (keep.empty()) continue;
        const std::string& object = sp.point->descriptor.object;
        const bool held_any = s.hands().holds_any(object);
        if (!held_any && ((h == Hand::left && sp.zone == Zone::right) || (h == Hand::right && sp.zone == Zone::left)))
          continue;
        const Mobility mob = w.objects()[w.object_of_point(pi)].mobility;
        keep.for_each([&](Primitive a) {
          switch (a) {
            case Primitive::grasp:
              if (grip || mob == Mobility::fixed) return;
              break;
            case Primitive::put:
            case Primitive::pour:
              if (!grip || grip->object == object) return;
              break;
            case Primitive::lift:
              // A lift of a fixed object is forbidden, unless the world defines it (an articulation: a lid or a
              // door that opens upwards).
              if (mob == Mobility::fixed && !w.rule(pi, Primitive::lift)) return;
              break;
            default: break;
          }
          list.push_back({a, sp.point->id});
        });
      }
    }

    // Singles: (a, idle) and (idle, a). A hand action with a violation of its own (other than one the other
    // hand's action can lift: a handover's held_by_other_hand) is dead for every pairing.
    for (Hand h : {Hand::right, Hand::left}) {
      auto& dead = dead_[index(h)];
      dead.assign(cands_[index(h)].size(), false);
      for (std::size_t i = 0; i < cands_[index(h)].size(); ++i) {
        BimanualTuple t;
        set(t.of(h), cands_[index(h)][i]);
        codes_.clear();
        WorldState after;
        ++steps;
        const std::size_t n = sim_.step(s, t, stance, 0, code_sink{&codes_}, after);
        if (n == 0) {
          out.push_back({compact(t), std::move(after), 1});
          continue;
        }
        for (const auto& [who_, code] : codes_)
          if (who_ == who(h) && code != ViolationCode::held_by_other_hand) dead[i] = true;
      }
    }

    // Pairs: both hands on one point together first (a joint put or release of an object carried with both
    // hands), so that among equally good plans the joint action is the one kept.
    const auto& rc = cands_[0];
    const auto& lc = cands_[1];
    for (int pass = 0; pass < 2; ++pass)
    for (std::size_t i = 0; i < rc.size(); ++i) {
      if (dead_[0][i]) continue;
      for (std::size_t j = 0; j < lc.size(); ++j) {
        if (dead_[1][j]) continue;
        const bool same_point = rc[i].point && lc[j].point && *rc[i].point == *lc[j].point;
        const bool joint_release = rc[i].action == Primitive::release && lc[j].action == Primitive::release;
        if ((same_point || joint_release) != (pass == 0)) continue;
        if (cheap_conflict(s, rc[i], lc[j])) continue;
        BimanualTuple t;
        set(t.right, rc[i]);
        set(t.left, lc[j]);
        WorldState after;
        ++steps;
        const std::size_t n = sim_.step(s, t, stance, 0, code_sink{nullptr}, after);
        if (n == 0) out.push_back({compact(t), std::move(after), 2});
      }
    }
    return steps;
  }

 private:
  static constexpr std::size_t index(Hand h) noexcept { return h == Hand::right ? 0 : 1; }

  static void set(HandAction& a, const candidate& c) {
    a.action = c.action;
    a.point = c.point;
  }

  [[nodiscard]] static compact_tuple compact(const BimanualTuple& t) {
    compact_tuple c;
    c.right = t.right.action;
    c.left = t.left.action;
    c.right_has_point = t.right.point.has_value();
    c.left_has_point = t.left.point.has_value();
    c.right_point = t.right.point.value_or(0);
    c.left_point = t.left.point.value_or(0);
    return c;
  }

  /// Pairs the core rules reject for sure without a step: both hands on one point (unless both put, pour or
  /// release one object they hold together), both grasping one object that is not two-handed.
  [[nodiscard]] bool cheap_conflict(const WorldState& s, const candidate& r, const candidate& l) const {
    const WorldTruth& w = sim_.truth();
    if (!r.point || !l.point) return false;
    if (*r.point == *l.point) {
      const auto& gr = s.hands().right;
      const auto& gl = s.hands().left;
      const bool joint = r.action == l.action && needs_held_object(r.action) && gr && gl && gr->object == gl->object;
      return !joint;
    }
    if (r.action == Primitive::grasp && l.action == Primitive::grasp) {
      const object_index a = w.object_of_point_id(*r.point), b = w.object_of_point_id(*l.point);
      return a == b && w.objects()[a].mobility != Mobility::two_handed;
    }
    return false;
  }

  SymbolicSimulator& sim_;
  const Relevance& rel_;
  std::vector<candidate> cands_[2];
  std::vector<bool> dead_[2];
  std::vector<std::pair<Who, ViolationCode>> codes_;
};

/// The open list entry: f = g + h (h added to the tuples), insertion order (ties: first generated first), node.
struct open_entry {
  cost f;                 ///< the node's estimated total cost when pushed
  cost g;                 ///< the node's cost when pushed
  std::uint64_t seq = 0;  ///< insertion counter
  std::uint32_t node = 0; ///< the node
};

/// Orders the heap so that its top is the lowest (g, seq).
struct open_after {
  /// True when `a` comes after `b` (higher f, or equal f and generated later).
  bool operator()(const open_entry& a, const open_entry& b) const noexcept {
    if (a.f != b.f) return a.f > b.f;
    return a.seq > b.seq;
  }
};

/// How a search run ended.
enum class end_kind : std::uint8_t {
  proven,     ///< the incumbent is optimal
  exhausted,  ///< nothing left to expand and no plan
  budget,     ///< the node budget ran out
};

/// The search itself (A*; uniform cost without a bound). `stances[i]` is the stance of object point i, `reachable[i]` whether the
/// agent can walk to it, `walk[a][b]` the walk from a to b in micrometres (a == stances.size() is the start).
class engine {
 public:
  engine(SymbolicSimulator& sim, const WorldTask& task, const Relevance& relevance, std::vector<Pose> stances,
         std::vector<bool> reachable, std::vector<std::vector<std::int64_t>> walk, std::size_t budget,
         bool heuristic, const WorldState& start)
      : sim_(sim), task_(task), gen_(sim, relevance), stances_(std::move(stances)), reachable_(std::move(reachable)),
        walk_(std::move(walk)), budget_(budget) {
    if (heuristic) bound_.emplace(sim.truth(), sim.scene(), relevance, task, start);
  }

  /// Runs the search from state `start` at the agent's start pose.
  end_kind run(const WorldState& start) {
    nodes_.clear();
    buckets_.clear();
    open_ = {};
    node root;
    root.state = start;
    root.at = -1;
    root.h = bound(start);
    if (root.h == unreachable_bound) {
      dead_ends_ = 1;
      return end_kind::exhausted;
    }
    add(std::move(root));
    push(0);
    while (!open_.empty()) {
      const open_entry top = open_.top();
      node& n = nodes_[top.node];
      if (n.closed || n.g != top.g) {
        open_.pop();
        continue;
      }
      if (incumbent_ != no_node && nodes_[incumbent_].g <= top.f) return end_kind::proven;
      if (expanded_ >= budget_) {
        frontier_ = top.f;
        return end_kind::budget;
      }
      open_.pop();
      n.closed = true;
      ++expanded_;
      expand(top.node);
    }
    return incumbent_ != no_node ? end_kind::proven : end_kind::exhausted;
  }

  /// The goal node of the best plan found, or no_node.
  [[nodiscard]] std::uint32_t incumbent() const noexcept { return incumbent_; }
  /// The nodes (for walking back from the incumbent).
  [[nodiscard]] const std::vector<node>& nodes() const noexcept { return nodes_; }
  /// Nodes expanded.
  [[nodiscard]] std::size_t expanded() const noexcept { return expanded_; }
  /// Nodes generated (successors created, duplicates included).
  [[nodiscard]] std::size_t generated() const noexcept { return generated_; }
  /// Distinct nodes stored.
  [[nodiscard]] std::size_t stored() const noexcept { return nodes_.size(); }
  /// The lowest open estimate (g + h) when the budget ran out: no plan costs less.
  [[nodiscard]] const cost& frontier() const noexcept { return frontier_; }
  /// Successors dropped because the heuristic proved no plan continues from them.
  [[nodiscard]] std::size_t dead_ends() const noexcept { return dead_ends_; }

 private:
  /// Stores `n` and indexes it; returns its index.
  std::uint32_t add(node n) {
    const std::uint64_t h = key_hash(n.state, n.at, n.arrived);
    const auto index = static_cast<std::uint32_t>(nodes_.size());
    auto [it, fresh] = buckets_.try_emplace(h, index);
    if (!fresh) {
      n.next_same_hash = it->second;
      it->second = index;
    }
    nodes_.push_back(std::move(n));
    return index;
  }

  /// The stored node with the same key as `n`, or no_node.
  [[nodiscard]] std::uint32_t find(const WorldState& s, std::int32_t at, bool arrived) const {
    const std::uint64_t h = key_hash(s, at, arrived);
    const auto it = buckets_.find(h);
    if (it == buckets_.end()) return no_node;
    for (std::uint32_t i = it->second; i != no_node; i = nodes_[i].next_same_hash) {
      const node& c = nodes_[i];
      if (c.at == at && c.arrived == arrived && c.state == s) return i;
    }
    return no_node;
  }

  /// The hash of a node key (state, place, arrived).
  [[nodiscard]] static std::uint64_t key_hash(const WorldState& s, std::int32_t at, bool arrived) noexcept {
    std::uint64_t h = static_cast<std::uint64_t>(s.hash());
    h ^= (static_cast<std::uint64_t>(static_cast<std::uint32_t>(at + 1)) << 1 | (arrived ? 1u : 0u)) *
         0x9e3779b97f4a7c15ull;
    return h;
  }

  [[nodiscard]] std::uint32_t bound(const WorldState& s) { return bound_ ? (*bound_)(s) : 0; }

  [[nodiscard]] static cost estimate(const cost& g, std::uint32_t h) noexcept { return cost{g.tuples + h, g.walk, g.actions}; }

  void push(std::uint32_t i) {
    const node& n = nodes_[i];
    open_.push(open_entry{estimate(n.g, n.h), n.g, seq_++, i});
  }

  /// Offers a successor of node `parent`. `h` is its bound when known (a walk keeps the state and its bound).
  void offer(std::uint32_t parent, WorldState&& s, std::int32_t at, bool arrived, const cost& g, bool walked,
             const compact_tuple& t, bool goal, std::optional<std::uint32_t> h) {
    ++generated_;
    if (goal) {
      if (incumbent_ != no_node && !(g < nodes_[incumbent_].g)) return;
      node n;
      n.state = std::move(s);
      n.g = g;
      n.h = 0;
      n.parent = parent;
      n.at = at;
      n.arrived = arrived;
      n.closed = true;
      n.walked = walked;
      n.tuple = t;
      incumbent_ = static_cast<std::uint32_t>(nodes_.size());
      nodes_.push_back(std::move(n)); // not indexed: goal nodes are never expanded
      return;
    }
    if (incumbent_ != no_node && !(g < nodes_[incumbent_].g)) return; // cannot lead to a better plan
    const std::uint32_t old = find(s, at, arrived);
    if (old != no_node) {
      node& o = nodes_[old];
      if (!(g < o.g)) return;
      // A better way to a known node (after expansion only if the bound were inconsistent; it is not, but
      // reopening keeps the search exact either way).
      o.closed = false;
      o.g = g;
      o.parent = parent;
      o.walked = walked;
      o.tuple = t;
      if (incumbent_ != no_node && !(estimate(g, o.h) < nodes_[incumbent_].g)) return;
      push(old);
      return;
    }
    const std::uint32_t hb = h ? *h : bound(s);
    if (hb == unreachable_bound) {
      ++dead_ends_;
      return;
    }
    if (incumbent_ != no_node && !(estimate(g, hb) < nodes_[incumbent_].g)) return;
    node n;
    n.state = std::move(s);
    n.g = g;
    n.h = hb;
    n.parent = parent;
    n.at = at;
    n.arrived = arrived;
    n.walked = walked;
    n.tuple = t;
    push(add(std::move(n)));
  }

  void expand(std::uint32_t i) {
    const WorldState state = nodes_[i].state;
    const cost g = nodes_[i].g;
    const std::uint32_t h = nodes_[i].h;
    const std::int32_t at = nodes_[i].at;
    const bool arrived = nodes_[i].arrived;

    bool tuples = at >= 0;
    bool walks = at < 0 || !arrived;
    if (at >= 0) {
      // The twin at the same place with the other flag: when it was expanded at no higher cost, its tuples
      // (the same as ours) are already out there.
      const std::uint32_t twin = find(state, at, !arrived);
      if (twin != no_node && nodes_[twin].closed && !(g < nodes_[twin].g)) tuples = false;
    }
    if (tuples) {
      gen_.generate(state, stances_[static_cast<std::size_t>(at)], succ_);
      for (successor& s : succ_) {
        const bool goal = sim_.goal_holds(s.after, task_);
        offer(i, std::move(s.after), at, false, g.plus(cost{1, 0, s.actions}), false, s.tuple, goal, std::nullopt);
      }
    }
    if (walks) {
      const std::size_t from = at < 0 ? stances_.size() : static_cast<std::size_t>(at);
      for (std::size_t j = 0; j < stances_.size(); ++j) {
        if (static_cast<std::int32_t>(j) == at || !reachable_[j] || walk_[from][j] < 0) continue;
        WorldState copy = state;
        offer(i, std::move(copy), static_cast<std::int32_t>(j), true, g.plus(cost{0, walk_[from][j], 0}), true, {},
              false, h);
      }
    }
  }

  SymbolicSimulator& sim_;
  const WorldTask& task_;
  tuple_generator gen_;
  std::vector<Pose> stances_;
  std::vector<bool> reachable_;
  std::vector<std::vector<std::int64_t>> walk_;
  std::size_t budget_ = 0;

  std::vector<node> nodes_;
  std::unordered_map<std::uint64_t, std::uint32_t> buckets_;
  std::priority_queue<open_entry, std::vector<open_entry>, open_after> open_;
  std::vector<successor> succ_;
  std::optional<relaxed_bound> bound_;
  std::size_t dead_ends_ = 0;
  std::uint64_t seq_ = 0;
  std::uint32_t incumbent_ = no_node;
  std::size_t expanded_ = 0;
  std::size_t generated_ = 0;
  cost frontier_;
};

} // namespace bimanual::detail::search
