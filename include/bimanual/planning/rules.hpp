#pragma once
/// @file
/// The planner rules: validate one bimanual tuple against the scene, the hand state before it and the
/// points sampled at the current stance. Every violation is reported, in a fixed order (right hand, left
/// hand, then the tuple as a whole). Pure functions; nothing is allocated unless a violation is reported.
/// The rules and their decisions are described in docs/rules.md.

#include <bimanual/core/describe.hpp>
#include <bimanual/core/geometry.hpp>
#include <bimanual/core/hand.hpp>
#include <bimanual/core/hand_state.hpp>
#include <bimanual/core/points.hpp>
#include <bimanual/core/primitive.hpp>
#include <bimanual/core/sampling.hpp>
#include <bimanual/core/scene.hpp>
#include <bimanual/core/tuple.hpp>
#include <bimanual/core/violation.hpp>
#include <bimanual/planning/update.hpp>

#include <concepts>
#include <cstddef>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace bimanual {

/// Where rules report violations: anything callable with a `Violation&&` (or a `const Violation&`).
template <class S>
concept ViolationSink = std::invocable<S&, Violation&&>;

/// A sink that wants only what went wrong, not the sentence: it also has `code(tuple, hand, code)`, which
/// the rules call instead of building the message (a search that discards rejected candidates).
template <class S>
concept ViolationCodeSink = ViolationSink<S> && requires(S& s, std::size_t tuple, Who w, ViolationCode c) {
  s.code(tuple, w, c);
};

namespace detail {

/// A sink that appends to a vector.
struct vector_sink {
  std::vector<Violation>* out; ///< where violations go
  void operator()(Violation&& v) const { out->push_back(std::move(v)); }
};

/// Reports violations of one tuple through a sink and counts them.
template <class Sink>
class reporter {
 public:
  reporter(Sink& sink, std::size_t tuple) noexcept : sink_(&sink), tuple_(tuple) {}
  /// Reports `code` about `w`; `message` is a callable building the text, called only now (and never
  /// for a `ViolationCodeSink`).
  template <class Message>
  void operator()(Who w, ViolationCode code, Message&& message) {
    if constexpr (ViolationCodeSink<Sink>)
      sink_->code(tuple_, w, code);
    else
      std::invoke(*sink_, Violation{tuple_, w, code, std::forward<Message>(message)()});
    ++count_;
  }
  /// How many violations were reported.
  [[nodiscard]] std::size_t count() const noexcept { return count_; }

 private:
  Sink* sink_;
  std::size_t tuple_;
  std::size_t count_ = 0;
};

/// "right hand" or "left hand".
[[nodiscard]] inline std::string hand_text(Hand h) { return std::string(to_string(h)) + " hand"; }

/// "point 31 (lunch_box body)".
[[nodiscard]] inline std::string point_text(const InteractionPoint& p) {
  return "point " + std::to_string(p.id) + " (" + p.descriptor.object + " " + p.descriptor.part + ")";
}

/// The verb of an action as a sentence uses it ("grasps", "pushes", ...).
[[nodiscard]] inline std::string verb_text(Primitive p) {
  switch (p) {
    case Primitive::press: return "presses";
    case Primitive::push: return "pushes";
    case Primitive::pour: return "pours into";
    case Primitive::put: return "puts onto";
    default: return std::string(to_string(p)) + "s";
  }
}

/// The sampled entry of point `id`, or null.
[[nodiscard]] inline const SampledPoint* find_in(std::span<const SampledPoint> sample, point_id id) noexcept {
  for (const auto& s : sample)
    if (s.point->id == id) return &s;
  return nullptr;
}

/// True when `a` is a non-idle action that concerns `object`: it names a point of it, or it is a put, pour
/// or release by a hand that holds it (`g`).
[[nodiscard]] inline bool acts_on(const Scene& scene, const HandAction& a, const std::optional<Grip>& g,
                                  std::string_view object) noexcept {
  if (!is_active(a)) return false;
  if (needs_held_object(a.action) && g && g->object == object) return true;
  if (!a.point) return false;
  const InteractionPoint* p = scene.find_interaction_point(*a.point);
  return p && p->descriptor.object == object;
}

/// The per-hand rules for hand `h`.
template <class Report>
void check_hand(const Scene& scene, const HandState& hands, std::span<const SampledPoint> sample,
                const BimanualTuple& t, Hand h, Report& report) {
  const HandAction& a = t.of(h);
  const std::optional<Grip>& g = hands.of(h);
  const Who w = who(h);

  if (a.action == Primitive::idle) {
    if (a.point && !scene.find_interaction_point(*a.point))
      report(w, ViolationCode::unknown_point, [&] {
        return hand_text(h) + " idles at point " + std::to_string(*a.point) + ", which the scene does not have";
      });
    return;
  }
  if (!a.point) {
    if (a.action != Primitive::release)
      report(w, ViolationCode::unknown_point,
             [&] { return hand_text(h) + ": " + std::string(to_string(a.action)) + " needs a point"; });
    else if (!g)
      report(w, ViolationCode::nothing_held, [&] { return hand_text(h) + " releases but holds nothing"; });
    return;
  }
  const InteractionPoint* p = scene.find_interaction_point(*a.point);
  if (!p) {
    report(w, ViolationCode::unknown_point, [&] {
      return hand_text(h) + " " + verb_text(a.action) + " point " + std::to_string(*a.point) +
             ", which the scene does not have";
    });
    return;
  }
  const std::string_view object = p->descriptor.object;

  // Reach and zone.
  const SampledPoint* s = find_in(sample, p->id);
  if (!s)
    report(w, ViolationCode::out_of_reach,
           [&] { return hand_text(h) + " " + verb_text(a.action) + " " + point_text(*p) + ", which is out of reach here"; });
  else if (!hands.holds_any(object) &&
           ((h == Hand::left && s->zone == Zone::right) || (h == Hand::right && s->zone == Zone::left)))
    report(w, ViolationCode::zone_violation, [&] {
      return hand_text(h) + " " + verb_text(a.action) + " " + point_text(*p) + ", which lies in the " +
             std::string(to_string(s->zone)) + " zone";
    });

  // Affordance.
  const bool self_target =
      (a.action == Primitive::put || a.action == Primitive::pour) && g && g->object == object;
  if (self_target)
    report(w, ViolationCode::affordance_mismatch, [&] {
      return hand_text(h) + " " + verb_text(a.action) + " " + point_text(*p) + ": " +
             (a.action == Primitive::pour ? "pours into the held object itself" : "puts the held object onto itself");
    });
  else if (a.action != Primitive::release && !p->descriptor.affordances.contains(a.action))
    report(w, ViolationCode::affordance_mismatch, [&] {
      return hand_text(h) + " " + verb_text(a.action) + " " + point_text(*p) + ", which affords " +
             describe(p->descriptor.affordances);
    });

  // Fixed objects.
  if ((a.action == Primitive::grasp || a.action == Primitive::lift) && is_fixed(p->descriptor))
    report(w, ViolationCode::fixed_object, [&] {
      return hand_text(h) + " " + verb_text(a.action) + " " + point_text(*p) + ", which is fixed in place";
    });

  // Hand state.
  switch (a.action) {
    case Primitive::grasp: {
      if (g && g->object == object)
        report(w, ViolationCode::regrasp,
               [&] { return hand_text(h) + " grasps " + std::string(object) + ", which it already holds"; });
      else if (g)
        report(w, ViolationCode::hand_busy, [&] {
          return hand_text(h) + " grasps " + point_text(*p) + " but already holds " + g->object;
        });
      const std::optional<Grip>& og = hands.of(other(h));
      if (!(g && g->object == object) && og && og->object == object) {
        const HandAction& oa = t.of(other(h));
        const bool handover = lets_go(scene, oa, *og);
        const bool joint = object_is_two_handed(scene, object) && grasps_object(scene, oa, object);
        if (!handover && !joint)
          report(w, ViolationCode::held_by_other_hand, [&] {
            return hand_text(h) + " grasps " + point_text(*p) + ", but the " + hand_text(other(h)) + " holds " +
                   std::string(object);
          });
      }
      break;
    }
    case Primitive::put:
    case Primitive::pour:
      if (!g)
        report(w, ViolationCode::nothing_held,
               [&] { return hand_text(h) + " " + verb_text(a.action) + " " + point_text(*p) + " but holds nothing"; });
      break;
    case Primitive::release:
      if (!g)
        report(w, ViolationCode::nothing_held,
               [&] { return hand_text(h) + " releases " + std::string(object) + " but holds nothing"; });
      else if (g->object != object)
        report(w, ViolationCode::nothing_held, [&] {
          return hand_text(h) + " releases " + std::string(object) + " but holds " + g->object;
        });
      break;
    case Primitive::press:
    case Primitive::push:
    case Primitive::pull:
    case Primitive::lift:
    case Primitive::rotate:
      // A hand that holds something acts only on what it holds.
      if (g && g->object != object)
        report(w, ViolationCode::hand_busy, [&] {
          return hand_text(h) + " " + verb_text(a.action) + " " + point_text(*p) + " but holds " + g->object;
        });
      break;
    default: break;
  }
}

/// The rules on the tuple as a whole (conflict, two_handed_required).
template <class Report>
void check_both(const Scene& scene, const HandState& hands, const BimanualTuple& t, Report& report) {
  const HandAction& r = t.right;
  const HandAction& l = t.left;
  const InteractionPoint* rp = is_active(r) && r.point ? scene.find_interaction_point(*r.point) : nullptr;
  const InteractionPoint* lp = is_active(l) && l.point ? scene.find_interaction_point(*l.point) : nullptr;

  // conflict
  if (rp && lp) {
    if (rp == lp) {
      // One object carried by both hands may be put, poured or released by both at one point.
      const bool joint = r.action == l.action && needs_held_object(r.action) && hands.right && hands.left &&
                         hands.right->object == hands.left->object;
      // A handover may pass an object at the point where it is held: one hand releases, the other grasps.
      const bool handover = (r.action == Primitive::grasp && l.action == Primitive::release && hands.left &&
                             hands.left->object == rp->descriptor.object) ||
                            (l.action == Primitive::grasp && r.action == Primitive::release && hands.right &&
                             hands.right->object == rp->descriptor.object);
      if (!joint && !handover)
        report(Who::both, ViolationCode::conflict, [&] {
          return "both hands act on " + point_text(*rp) + " (right " + std::string(to_string(r.action)) + ", left " +
                 std::string(to_string(l.action)) + ")";
        });
    } else if (rp->descriptor.object == lp->descriptor.object) {
      const std::string_view object = rp->descriptor.object;
      if (r.action == Primitive::grasp && l.action == Primitive::grasp && !object_is_two_handed(scene, object))
        report(Who::both, ViolationCode::conflict, [&] {
          return "both hands on one object: both grasp " + std::string(object) + ", which is not two-handed";
        });
      const bool push_pull = (r.action == Primitive::push && l.action == Primitive::pull) ||
                             (r.action == Primitive::pull && l.action == Primitive::push);
      if (push_pull)
        report(Who::both, ViolationCode::conflict, [&] {
          return "the right hand " + verb_text(r.action) + " and the left hand " + verb_text(l.action) + " " +
                 std::string(object) + " at once";
        });
    }
  }

  // two_handed_required: the tuple leaves a two-handed object in one hand...
  std::string_view flagged[4]; // at most one per hand in each of the two checks below
  std::size_t n_flagged = 0;
  const auto is_flagged = [&](std::string_view o) {
    for (std::size_t i = 0; i < n_flagged; ++i)
      if (flagged[i] == o) return true;
    return false;
  };
  const std::optional<grip_ref> after[2] = {grip_after(scene, hands, t, Hand::right),
                                            grip_after(scene, hands, t, Hand::left)};
  for (Hand h : {Hand::right, Hand::left}) {
    const auto& mine = after[h == Hand::right ? 0 : 1];
    const auto& theirs = after[h == Hand::right ? 1 : 0];
    if (!mine || (theirs && theirs->object == mine->object)) continue;
    const std::string_view object = mine->object;
    if (is_flagged(object) || !object_is_two_handed(scene, object)) continue;
    // ...unless it was already held that way before the tuple (reported where it began).
    if (hands.holds(h, object) && !hands.holds(other(h), object)) continue;
    flagged[n_flagged++] = object;
    report(Who::both, ViolationCode::two_handed_required, [&] {
      return std::string(object) + " is two-handed but the " + hand_text(h) + " alone holds it after this tuple";
    });
  }
  // ...or lifts or puts it with one hand while the other does nothing with it.
  for (Hand h : {Hand::right, Hand::left}) {
    const HandAction& a = t.of(h);
    std::string_view object;
    if (a.action == Primitive::lift && a.point) {
      if (const InteractionPoint* p = scene.find_interaction_point(*a.point)) object = p->descriptor.object;
    } else if (a.action == Primitive::put && hands.of(h)) {
      object = hands.of(h)->object;
    }
    if (object.empty() || is_flagged(object) || !object_is_two_handed(scene, object)) continue;
    if (acts_on(scene, t.of(other(h)), hands.of(other(h)), object)) continue;
    flagged[n_flagged++] = object;
    report(Who::both, ViolationCode::two_handed_required, [&] {
      return hand_text(h) + " " + std::string(a.action == Primitive::lift ? "lifts " : "puts ") + std::string(object) +
             ", which is two-handed, while the " + hand_text(other(h)) + " does nothing with it";
    });
  }
}

} // namespace detail

/// Checks tuple `t` (index `tuple_index` over the whole plan) against `scene`, the hand state `hands` before
/// it and `sample` = P^(t) at the current stance (from `sample_points`). Reports every violation to `sink`
/// and returns how many there were. Allocates nothing when the tuple is valid.
template <class Sink>
std::size_t check_tuple(const Scene& scene, const HandState& hands, std::span<const SampledPoint> sample,
                        const BimanualTuple& t, std::size_t tuple_index, Sink&& sink) {
  static_assert(ViolationSink<Sink>,
                "bimanual::check_tuple: the sink must be callable as sink(bimanual::Violation&&), e.g. a lambda "
                "taking `const bimanual::Violation&` or `bimanual::Violation&&`");
  detail::reporter<std::remove_reference_t<Sink>> report(sink, tuple_index);
  detail::check_hand(scene, hands, sample, t, Hand::right, report);
  detail::check_hand(scene, hands, sample, t, Hand::left, report);
  detail::check_both(scene, hands, t, report);
  return report.count();
}

/// Checks tuple `t` and returns its violations (empty when it is valid).
[[nodiscard]] inline std::vector<Violation> check_tuple(const Scene& scene, const HandState& hands,
                                                        std::span<const SampledPoint> sample, const BimanualTuple& t,
                                                        std::size_t tuple_index = 0) {
  std::vector<Violation> out;
  check_tuple(scene, hands, sample, t, tuple_index, detail::vector_sink{&out});
  return out;
}

/// True when tuple `t` breaks no rule. Allocates nothing when it is valid.
[[nodiscard]] inline bool is_valid(const Scene& scene, const HandState& hands, std::span<const SampledPoint> sample,
                                   const BimanualTuple& t) {
  std::size_t n = 0;
  check_tuple(scene, hands, sample, t, 0, [&n](const Violation&) { ++n; });
  return n == 0;
}

} // namespace bimanual
