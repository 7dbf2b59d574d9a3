#include <bimanual/planning/rules.hpp>

#include "support/rule_scenes.hpp"

#include <doctest/doctest.h>

#include <string>
#include <vector>

using namespace bimanual;
using namespace bimanual::test;
using P = Primitive;
using C = ViolationCode;

namespace {

struct counts_only {
  int* n;
  void operator()(const Violation&) const { ++*n; }
};
struct takes_rvalue {
  void operator()(Violation&&) const {}
};
struct takes_string {
  void operator()(const std::string&) const {}
};

// A check that finds nothing, spelled out so failures print the codes.
std::vector<std::string> names(const std::vector<Violation>& vs) {
  std::vector<std::string> out;
  for (const auto& v : vs) out.push_back(std::string(to_string(v.code)) + "/" + std::string(to_string(v.hand)));
  return out;
}

} // namespace

static_assert(ViolationSink<counts_only>, "a callable taking const Violation& is a sink");
static_assert(ViolationSink<takes_rvalue>, "a callable taking Violation&& is a sink");
static_assert(!ViolationSink<takes_string>, "a callable taking something else is not a sink");
static_assert(!ViolationSink<int>, "a non-callable is not a sink");

// ---- unknown_point ----------------------------------------------------------------------------------------

TEST_CASE("unknown_point: a point the scene lacks is flagged and that hand is not checked further") {
  const Scene s = rules_scene();
  const auto vs = check_at(s, {}, op::table, tuple(act(P::grasp, 999), idle()));
  BIMANUAL_TEST_REQUIRE(vs.size() == 1);
  CHECK(vs[0].code == C::unknown_point);
  CHECK(vs[0].hand == Who::right);
  CHECK(vs[0].message.find("999") != std::string::npos);
}

TEST_CASE("unknown_point: a grasp without a point is flagged") {
  const Scene s = rules_scene();
  const auto vs = check_at(s, {}, op::table, tuple(idle(), act(P::grasp)));
  BIMANUAL_TEST_REQUIRE(vs.size() == 1);
  CHECK(vs[0].code == C::unknown_point);
  CHECK(vs[0].hand == Who::left);
  CHECK(vs[0].message.find("grasp needs a point") != std::string::npos);
}

TEST_CASE("unknown_point: an idle may name a known point but not a missing one") {
  const Scene s = rules_scene();
  const HandState h = holding(s, ip::bottle_body);
  CHECK(check_at(s, h, op::table, tuple(idle(ip::bottle_body), idle())).empty());
  const auto vs = check_at(s, h, op::table, tuple(idle(), idle(12345)));
  BIMANUAL_TEST_REQUIRE(vs.size() == 1);
  CHECK(vs[0].code == C::unknown_point);
  CHECK(vs[0].hand == Who::left);
}

TEST_CASE("unknown_point: a release without a point releases whatever the hand holds") {
  const Scene s = rules_scene();
  CHECK(check_at(s, holding(s, ip::bottle_body), op::table, tuple(act(P::release), idle())).empty());
}

// ---- out_of_reach -----------------------------------------------------------------------------------------

TEST_CASE("out_of_reach: a point beyond the sample radius is flagged") {
  const Scene s = rules_scene();
  const auto vs = check_at(s, {}, op::table, tuple(idle(), act(P::grasp, ip::apple)));
  CHECK(names(vs) == std::vector<std::string>{"out_of_reach/left"});
  CHECK(check_at(s, {}, op::shelf, tuple(idle(), act(P::grasp, ip::apple))).empty());
}

TEST_CASE("out_of_reach: the points of a held object travel with the agent") {
  const Scene s = rules_scene();
  const HandState h = holding(s, ip::bottle_body);
  // At the microwave the bottle's cap is far from where the bottle was picked up, but it is in hand.
  CHECK(check_at(s, h, op::microwave, tuple(idle(ip::bottle_body), act(P::rotate, ip::bottle_cap))).empty());
  CHECK(has(check_at(s, {}, op::microwave, tuple(idle(), act(P::rotate, ip::bottle_cap))), C::out_of_reach, Who::left));
}

// ---- zone_violation ---------------------------------------------------------------------------------------

TEST_CASE("zone_violation: left hand may not take a right-zone point") {
  const Scene s = rules_scene();
  const auto vs = check_at(s, {}, op::table, tuple(idle(), act(P::grasp, ip::cup_handle)));
  CHECK(names(vs) == std::vector<std::string>{"zone_violation/left"});
  CHECK(vs[0].message.find("right zone") != std::string::npos);
}

TEST_CASE("zone_violation: right hand may not take a left-zone point") {
  const Scene s = rules_scene();
  const auto vs = check_at(s, {}, op::table, tuple(act(P::grasp, ip::kettle_handle), idle()));
  CHECK(names(vs) == std::vector<std::string>{"zone_violation/right"});
}

TEST_CASE("zone_violation: a mid point is fine for either hand") {
  const Scene s = rules_scene();
  CHECK(check_at(s, {}, op::table, tuple(act(P::grasp, ip::bottle_body), idle())).empty());
  CHECK(check_at(s, {}, op::table, tuple(idle(), act(P::grasp, ip::bottle_body))).empty());
}

TEST_CASE("zone_violation: each hand on its own side passes") {
  const Scene s = rules_scene();
  CHECK(check_at(s, {}, op::table, tuple(act(P::grasp, ip::cup_handle), act(P::grasp, ip::kettle_handle))).empty());
}

TEST_CASE("zone_violation: the points of held objects are exempt") {
  const Scene s = rules_scene();
  // The left hand holds the bottle (its points are zoned left); the right hand turns its cap.
  CHECK(check_at(s, holding(s, 0, ip::bottle_body), op::table,
                 tuple(act(P::rotate, ip::bottle_cap), idle(ip::bottle_body))).empty());
  // The left hand holds the cup; the right hand pours the kettle into it.
  CHECK(check_at(s, holding(s, ip::kettle_handle, ip::cup_handle), op::table,
                 tuple(act(P::pour, ip::cup_opening), idle(ip::cup_handle))).empty());
}

// ---- affordance_mismatch ----------------------------------------------------------------------------------

TEST_CASE("affordance_mismatch: the action must be one the point affords") {
  const Scene s = rules_scene();
  const auto vs = check_at(s, {}, op::table, tuple(act(P::press, ip::cup_handle), idle()));
  CHECK(names(vs) == std::vector<std::string>{"affordance_mismatch/right"});
  CHECK(vs[0].message.find("grasp, lift") != std::string::npos);
  CHECK(check_at(s, {}, op::table, tuple(act(P::pull, ip::drawer_handle), idle())).empty());
}

TEST_CASE("affordance_mismatch: put needs a placement site that affords put") {
  const Scene s = rules_scene();
  const HandState h = holding(s, ip::bottle_body);
  CHECK(check_at(s, h, op::table, tuple(act(P::put, ip::table_top), idle())).empty());
  CHECK(names(check_at(s, h, op::table, tuple(act(P::put, ip::drawer_handle), idle()))) ==
        std::vector<std::string>{"affordance_mismatch/right"});
}

TEST_CASE("affordance_mismatch: pour needs a receiving point") {
  const Scene s = rules_scene();
  // Kettle into cup: the cup's opening receives.
  CHECK(check_at(s, holding(s, ip::kettle_handle), op::table, tuple(act(P::pour, ip::cup_opening), idle())).empty());
  // Inverted: the cup poured into the kettle's body, which is no receiver.
  const auto vs =
      check_at(s, holding(s, ip::cup_handle, ip::kettle_handle), op::table, tuple(act(P::pour, ip::kettle_body), idle()));
  CHECK(names(vs) == std::vector<std::string>{"affordance_mismatch/right"});
}

TEST_CASE("affordance_mismatch: pouring into the held object itself is flagged") {
  const Scene s = rules_scene();
  const auto vs = check_at(s, holding(s, ip::cup_handle), op::table, tuple(act(P::pour, ip::cup_opening), idle()));
  CHECK(names(vs) == std::vector<std::string>{"affordance_mismatch/right"});
  CHECK(vs[0].message.find("pours into the held object itself") != std::string::npos);
}

// ---- fixed_object -----------------------------------------------------------------------------------------

TEST_CASE("fixed_object: a wall-mounted point may not be grasped") {
  const Scene s = rules_scene();
  const auto vs = check_at(s, {}, op::table, tuple(act(P::grasp, ip::rail), idle()));
  CHECK(names(vs) == std::vector<std::string>{"fixed_object/right"});
}

TEST_CASE("fixed_object: a fixed point may not be lifted") {
  Scene s = rules_scene();
  s.find_interaction_point(ip::table_top)->descriptor.affordances.insert(P::lift);
  const auto vs = check_at(s, {}, op::table, tuple(idle(), act(P::lift, ip::table_top)));
  CHECK(names(vs) == std::vector<std::string>{"fixed_object/left"});
}

TEST_CASE("fixed_object: pulling, pushing and pressing fixed points is fine") {
  const Scene s = rules_scene();
  CHECK(check_at(s, {}, op::table, tuple(act(P::pull, ip::rail), act(P::press, ip::light_switch))).empty());
  CHECK(check_at(s, {}, op::microwave, tuple(act(P::press, ip::start_button), act(P::pull, ip::door_handle))).empty());
}

// ---- nothing_held -----------------------------------------------------------------------------------------

TEST_CASE("nothing_held: put, pour and release with an empty hand are flagged") {
  const Scene s = rules_scene();
  CHECK(names(check_at(s, {}, op::table, tuple(act(P::put, ip::table_top), idle()))) ==
        std::vector<std::string>{"nothing_held/right"});
  CHECK(names(check_at(s, {}, op::table, tuple(act(P::pour, ip::cup_opening), idle()))) ==
        std::vector<std::string>{"nothing_held/right"});
  CHECK(names(check_at(s, {}, op::table, tuple(idle(), act(P::release)))) == std::vector<std::string>{"nothing_held/left"});
}

TEST_CASE("nothing_held: releasing an object the hand does not hold names both objects") {
  const Scene s = rules_scene();
  const auto vs = check_at(s, holding(s, ip::cup_handle), op::table, tuple(act(P::release, ip::bottle_body), idle()));
  CHECK(names(vs) == std::vector<std::string>{"nothing_held/right"});
  CHECK(vs[0].message.find("releases bottle but holds cup") != std::string::npos);
  CHECK(check_at(s, holding(s, ip::cup_handle), op::table, tuple(act(P::release, ip::cup_handle), idle())).empty());
}

// ---- hand_busy and regrasp --------------------------------------------------------------------------------

TEST_CASE("hand_busy: a hand that holds one object may not grasp another") {
  const Scene s = rules_scene();
  const auto vs = check_at(s, holding(s, ip::cup_handle), op::table, tuple(act(P::grasp, ip::bottle_body), idle()));
  CHECK(names(vs) == std::vector<std::string>{"hand_busy/right"});
  CHECK(check_at(s, holding(s, ip::cup_handle), op::table, tuple(idle(ip::cup_handle), act(P::grasp, ip::bottle_body)))
            .empty());
}

TEST_CASE("hand_busy: a hand that holds something may not press, pull or rotate another object") {
  const Scene s = rules_scene();
  const HandState h = holding(s, ip::bottle_body);
  CHECK(names(check_at(s, h, op::table, tuple(act(P::pull, ip::drawer_handle), idle()))) ==
        std::vector<std::string>{"hand_busy/right"});
  CHECK(names(check_at(s, h, op::table, tuple(act(P::press, ip::light_switch), idle()))) ==
        std::vector<std::string>{"hand_busy/right"});
  // The free hand may; and the holding hand may act on what it holds.
  CHECK(check_at(s, h, op::table, tuple(idle(ip::bottle_body), act(P::pull, ip::drawer_handle))).empty());
  CHECK(check_at(s, h, op::table, tuple(act(P::lift, ip::bottle_body), idle())).empty());
}

TEST_CASE("regrasp: grasping the object the hand already holds is regrasp, not hand_busy") {
  const Scene s = rules_scene();
  const auto vs = check_at(s, holding(s, ip::kettle_handle), op::table, tuple(act(P::grasp, ip::kettle_handle), idle()));
  CHECK(has(vs, C::regrasp, Who::right));
  CHECK(!has(vs, C::hand_busy));
  // Another point of the same object is still the same object.
  const auto other_point =
      check_at(s, holding(s, 0, ip::kettle_handle), op::table, tuple(idle(), act(P::grasp, ip::kettle_body)));
  CHECK(names(other_point) == std::vector<std::string>{"regrasp/left"});
}

// ---- held_by_other_hand -----------------------------------------------------------------------------------

TEST_CASE("held_by_other_hand: the other hand's object may not be grasped") {
  const Scene s = rules_scene();
  const auto vs = check_at(s, holding(s, 0, ip::bottle_body), op::table, tuple(act(P::grasp, ip::bottle_body), idle()));
  CHECK(names(vs) == std::vector<std::string>{"held_by_other_hand/right"});
  CHECK(vs[0].message.find("left hand holds bottle") != std::string::npos);
}

TEST_CASE("held_by_other_hand: a handover in one tuple is fine") {
  const Scene s = rules_scene();
  const HandState h = holding(s, 0, ip::bottle_body);
  CHECK(check_at(s, h, op::table, tuple(act(P::grasp, ip::bottle_body), act(P::release))).empty());
  // Taking it at the very point the other hand lets go of is a handover too (a one-point object).
  CHECK(check_at(s, h, op::table, tuple(act(P::grasp, ip::bottle_body), act(P::release, ip::bottle_body))).empty());
  CHECK(check_at(s, h, op::table, tuple(act(P::grasp, ip::bottle_body), act(P::put, ip::table_top))).empty());
}

TEST_CASE("held_by_other_hand: a two-handed object grasped by both hands in one tuple is fine") {
  const Scene s = rules_scene();
  // Both free: the usual two-handed grasp.
  CHECK(check_at(s, {}, op::table, tuple(act(P::grasp, ip::crate_right), act(P::grasp, ip::crate_left))).empty());
  // The right hand already holds the crate and both grasp it: the left joins (no held_by_other_hand), the
  // right regrasps.
  const auto vs = check_at(s, holding(s, ip::crate_right), op::table,
                           tuple(act(P::grasp, ip::crate_right), act(P::grasp, ip::crate_left)));
  CHECK(!has(vs, C::held_by_other_hand));
  CHECK(has(vs, C::regrasp, Who::right));
  // A one-handed object gets no such exception.
  CHECK(has(check_at(s, holding(s, ip::cup_handle), op::table,
                     tuple(act(P::grasp, ip::cup_handle), act(P::grasp, ip::cup_opening))),
            C::held_by_other_hand, Who::left));
}

// ---- conflict ---------------------------------------------------------------------------------------------

TEST_CASE("conflict: both hands acting on one point is flagged") {
  const Scene s = rules_scene();
  const auto vs = check_at(s, {}, op::table, tuple(act(P::grasp, ip::drawer_handle), act(P::pull, ip::drawer_handle)));
  CHECK(has(vs, C::conflict, Who::both));
  CHECK(vs.back().message.find("right grasp, left pull") != std::string::npos);
}

TEST_CASE("conflict: both hands grasping one point is flagged") {
  const Scene s = rules_scene();
  const auto vs = check_at(s, {}, op::table, tuple(act(P::grasp, ip::bottle_body), act(P::grasp, ip::bottle_body)));
  CHECK(names(vs) == std::vector<std::string>{"conflict/both"});
}

TEST_CASE("conflict: both hands on one object that is not two-handed") {
  const Scene s = rules_scene();
  const auto vs = check_at(s, {}, op::table, tuple(act(P::grasp, ip::cup_handle), act(P::grasp, ip::cup_opening)));
  CHECK(has(vs, C::conflict, Who::both));
  CHECK(vs.back().message.find("both hands on one object") != std::string::npos);
}

TEST_CASE("conflict: one hand pushes while the other pulls the same object") {
  Scene s = rules_scene();
  s.interaction_points.push_back(point(51, Vec3(-0.1, 0.7, 0.8), "drawer", "front", {P::push, P::pull}));
  const auto vs = check_at(s, {}, op::table, tuple(act(P::push, 51), act(P::pull, ip::drawer_handle)));
  CHECK(names(vs) == std::vector<std::string>{"conflict/both"});
  CHECK(check_at(s, {}, op::table, tuple(act(P::pull, 51), act(P::pull, ip::drawer_handle))).empty());
}

TEST_CASE("conflict: one hand idling on the other hand's point is fine") {
  const Scene s = rules_scene();
  CHECK(check_at(s, holding(s, 0, ip::bottle_body), op::table,
                 tuple(act(P::rotate, ip::bottle_cap), idle(ip::bottle_cap))).empty());
}

TEST_CASE("conflict: both hands putting a jointly carried object at one site is fine") {
  const Scene s = rules_scene();
  const HandState both = holding(s, ip::crate_right, ip::crate_left);
  CHECK(check_at(s, both, op::table, tuple(act(P::put, ip::table_top), act(P::put, ip::table_top))).empty());
}

// ---- two_handed_required ----------------------------------------------------------------------------------

TEST_CASE("two_handed_required: a two-handed object grasped by one hand is flagged") {
  const Scene s = rules_scene();
  const auto vs = check_at(s, {}, op::table, tuple(act(P::grasp, ip::crate_right), idle()));
  CHECK(names(vs) == std::vector<std::string>{"two_handed_required/both"});
  CHECK(vs[0].message.find("crate") != std::string::npos);
}

TEST_CASE("two_handed_required: letting go with one hand of a two-handed carry is flagged") {
  const Scene s = rules_scene();
  const HandState both = holding(s, ip::crate_right, ip::crate_left);
  CHECK(names(check_at(s, both, op::table, tuple(idle(), act(P::release)))) ==
        std::vector<std::string>{"two_handed_required/both"});
  CHECK(check_at(s, both, op::table, tuple(act(P::release), act(P::release))).empty());
}

TEST_CASE("two_handed_required: lifting or putting a two-handed object takes both hands") {
  const Scene s = rules_scene();
  const HandState both = holding(s, ip::crate_right, ip::crate_left);
  CHECK(names(check_at(s, both, op::table, tuple(act(P::lift, ip::crate_right), idle()))) ==
        std::vector<std::string>{"two_handed_required/both"});
  CHECK(check_at(s, both, op::table, tuple(act(P::lift, ip::crate_right), act(P::lift, ip::crate_left))).empty());
  // One hand puts the crate down while the other only keeps holding it.
  const auto put_one = check_at(s, both, op::table, tuple(act(P::put, ip::table_top), idle()));
  CHECK(names(put_one) == std::vector<std::string>{"two_handed_required/both"});
}

TEST_CASE("two_handed_required: a one-handed hold is reported where it begins, not again") {
  const Scene s = rules_scene();
  CHECK(check_at(s, holding(s, ip::crate_right), op::table, tuple(idle(ip::crate_right), idle())).empty());
}

// ---- reporting --------------------------------------------------------------------------------------------

TEST_CASE("every violation is reported: right hand first, then left, then the tuple") {
  const Scene s = rules_scene();
  // Right: presses the kettle's body (left zone, affords only grasp). Left: holds the bottle and grasps the
  // cup's handle (right zone).
  const auto vs = check_at(s, holding(s, 0, ip::bottle_body), op::table,
                           tuple(act(P::press, ip::kettle_body), act(P::grasp, ip::cup_handle)));
  CHECK(names(vs) == std::vector<std::string>{"zone_violation/right", "affordance_mismatch/right", "zone_violation/left",
                                              "hand_busy/left"});
  // The tuple-level conflict comes after the hands.
  const auto both = check_at(s, {}, op::table, tuple(act(P::grasp, ip::kettle_handle), act(P::grasp, ip::kettle_handle)));
  CHECK(names(both) == std::vector<std::string>{"zone_violation/right", "conflict/both"});
}

TEST_CASE("the sink and the vector overload report the same violations with the tuple index") {
  const Scene s = rules_scene();
  const HandState h = holding(s, ip::cup_handle);
  const BimanualTuple t = tuple(act(P::grasp, ip::bottle_body), act(P::grasp, 777));
  const auto sample = sample_points(s, h, stance_of(s, op::table));
  std::vector<Violation> through_sink;
  const std::size_t n = check_tuple(s, h, sample, t, 7, [&](Violation&& v) { through_sink.push_back(std::move(v)); });
  const auto direct = check_tuple(s, h, sample, t, 7);
  BIMANUAL_TEST_REQUIRE(n == 2);
  BIMANUAL_TEST_REQUIRE(direct.size() == 2);
  for (std::size_t i = 0; i < n; ++i) {
    CHECK(through_sink[i].tuple == 7);
    CHECK(direct[i].tuple == 7);
    CHECK(through_sink[i].code == direct[i].code);
    CHECK(through_sink[i].message == direct[i].message);
  }
  int count = 0;
  CHECK(check_tuple(s, h, sample, t, 0, counts_only{&count}) == 2);
  CHECK(count == 2);
  CHECK(!is_valid(s, h, sample, t));
  CHECK(is_valid(s, h, sample, tuple(idle(ip::cup_handle), act(P::grasp, ip::bottle_body))));
}

namespace {
/// A sink that wants codes only; it records whether a whole violation (with its message) ever arrived.
struct code_recorder {
  std::vector<ViolationCode>* codes;
  int* messages;
  void code(std::size_t, Who, ViolationCode c) const { codes->push_back(c); }
  void operator()(Violation&&) const { ++*messages; }
};
} // namespace

TEST_CASE("a codes-only sink gets the same codes and no message is built for it") {
  const Scene s = rules_scene();
  const HandState h = holding(s, ip::cup_handle);
  const BimanualTuple t = tuple(act(P::grasp, ip::bottle_body), act(P::grasp, 777));
  const auto sample = sample_points(s, h, stance_of(s, op::table));
  std::vector<ViolationCode> got;
  int messages = 0;
  static_assert(ViolationCodeSink<code_recorder>);
  CHECK(check_tuple(s, h, sample, t, 0, code_recorder{&got, &messages}) == 2);
  CHECK(messages == 0);
  CHECK(got == codes(check_tuple(s, h, sample, t)));
}
