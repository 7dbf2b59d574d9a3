#include <bimanual/planning/update.hpp>

#include "support/rule_scenes.hpp"

#include <doctest/doctest.h>

#include <string>
#include <vector>

using namespace bimanual;
using namespace bimanual::test;
using P = Primitive;

namespace {

/// Applies `t` at object point `at` and returns the new hand state.
HandState step(Scene& s, HandState& h, point_id at, const BimanualTuple& t) {
  apply(s, h, t, stance_of(s, at));
  return h;
}

Vec3 position_of(const Scene& s, point_id id) { return s.find_interaction_point(id)->position; }

} // namespace

TEST_CASE("update: a grasp grips the point's object and marks all its points held") {
  Scene s = rules_scene();
  HandState h;
  step(s, h, op::table, tuple(act(P::grasp, ip::bottle_body), idle()));
  BIMANUAL_TEST_REQUIRE(h.right);
  CHECK(*h.right == Grip{ip::bottle_body, "bottle"});
  CHECK(h.is_free(Hand::left));
  CHECK(has_status(s, ip::bottle_body, "held by right hand"));
  CHECK(has_status(s, ip::bottle_cap, "held by right hand"));
  CHECK(status_of(s, ip::cup_handle).empty());
}

TEST_CASE("update: a release frees the hand and leaves the object in front of the stance at grip height") {
  Scene s = rules_scene();
  HandState h = holding(s, ip::bottle_body);
  const Vec3 body = position_of(s, ip::bottle_body), cap = position_of(s, ip::bottle_cap);
  step(s, h, op::table, tuple(act(P::release), idle()));
  CHECK(h.is_free(Hand::right));
  // Table stance (0, 0, 0) faces +z: 0.4 m forward, at the body's height 0.9.
  CHECK(position_of(s, ip::bottle_body).isApprox(Vec3(0.0, 0.9, 0.4)));
  // The whole object moves alike.
  CHECK((position_of(s, ip::bottle_cap) - cap).isApprox(position_of(s, ip::bottle_body) - body));
  CHECK(status_of(s, ip::bottle_body).empty());
}

TEST_CASE("update: the release position follows the stance heading") {
  const Pose east{Vec3(1, 0, 2), 90.0};
  CHECK(release_position(east, 0.7).isApprox(Vec3(1.4, 0.7, 2.0)));
  CHECK(release_position(east, 0.7, 1.0).isApprox(Vec3(2.0, 0.7, 2.0)));
}

TEST_CASE("update: a put lands the gripped point on the target and says where the object is") {
  Scene s = rules_scene();
  HandState h;
  step(s, h, op::shelf, tuple(act(P::grasp, ip::lunch_box), idle()));
  step(s, h, op::microwave, tuple(act(P::put, ip::interior), idle()));
  CHECK(h.is_free(Hand::right));
  CHECK(position_of(s, ip::lunch_box).isApprox(position_of(s, ip::interior)));
  CHECK(status_of(s, ip::lunch_box) == std::vector<std::string>{"placed in microwave"});

  HandState b = holding(s, ip::bottle_body);
  step(s, b, op::table, tuple(act(P::put, ip::table_top), idle()));
  CHECK(position_of(s, ip::bottle_body).isApprox(position_of(s, ip::table_top)));
  CHECK(has_status(s, ip::bottle_cap, "placed on table"));
}

TEST_CASE("update: grasping a placed object again removes its placement") {
  Scene s = rules_scene();
  HandState h = holding(s, ip::bottle_body);
  step(s, h, op::table, tuple(act(P::put, ip::table_top), idle()));
  BIMANUAL_TEST_REQUIRE(has_status(s, ip::bottle_body, "placed on table"));
  step(s, h, op::table, tuple(idle(), act(P::grasp, ip::bottle_body)));
  CHECK(status_of(s, ip::bottle_body) == std::vector<std::string>{"held by left hand"});
}

TEST_CASE("update: a pour marks the pouring object and keeps it in hand") {
  Scene s = rules_scene();
  HandState h = holding(s, ip::kettle_handle, ip::cup_handle);
  step(s, h, op::table, tuple(act(P::pour, ip::cup_opening), idle(ip::cup_handle)));
  CHECK(h.holds(Hand::right, "kettle"));
  CHECK(h.holds(Hand::left, "cup"));
  CHECK(has_status(s, ip::kettle_handle, "poured into cup"));
  CHECK(has_status(s, ip::kettle_body, "poured into cup"));
  CHECK(!has_status(s, ip::cup_opening, "poured into cup"));
}

TEST_CASE("update: a handover moves the grip to the other hand without moving the object") {
  Scene s = rules_scene();
  HandState h = holding(s, 0, ip::bottle_body);
  apply(s, h, tuple(idle(ip::bottle_body), idle()), stance_of(s, op::table)); // sets the held status
  BIMANUAL_TEST_REQUIRE(has_status(s, ip::bottle_body, "held by left hand"));
  const Vec3 before = position_of(s, ip::bottle_body);
  step(s, h, op::table, tuple(act(P::grasp, ip::bottle_body), act(P::release)));
  CHECK(h.holds(Hand::right, "bottle"));
  CHECK(h.is_free(Hand::left));
  CHECK(position_of(s, ip::bottle_body).isApprox(before));
  CHECK(status_of(s, ip::bottle_body) == std::vector<std::string>{"held by right hand"});
}

TEST_CASE("update: a put handover gives the object to the grasping hand") {
  Scene s = rules_scene();
  HandState h = holding(s, 0, ip::bottle_body);
  const Vec3 before = position_of(s, ip::bottle_body);
  step(s, h, op::table, tuple(act(P::grasp, ip::bottle_body), act(P::put, ip::table_top)));
  CHECK(h.holds(Hand::right, "bottle"));
  CHECK(h.is_free(Hand::left));
  CHECK(position_of(s, ip::bottle_body).isApprox(before));
}

TEST_CASE("update: a two-handed grasp holds the object with both hands until both let go") {
  Scene s = rules_scene();
  HandState h;
  step(s, h, op::table, tuple(act(P::grasp, ip::crate_right), act(P::grasp, ip::crate_left)));
  CHECK(h.holds(Hand::right, "crate"));
  CHECK(h.holds(Hand::left, "crate"));
  CHECK(status_of(s, ip::crate_left) == std::vector<std::string>{"held by both hands"});
  const Vec3 before = position_of(s, ip::crate_left);
  step(s, h, op::table, tuple(act(P::release), idle()));
  CHECK(status_of(s, ip::crate_left) == std::vector<std::string>{"held by left hand"});
  CHECK(position_of(s, ip::crate_left).isApprox(before)); // still in the left hand
  step(s, h, op::table, tuple(idle(), act(P::put, ip::table_top)));
  CHECK(h == HandState{});
  // The left hand gripped crate_left, so that point lands on the table top.
  CHECK(position_of(s, ip::crate_left).isApprox(position_of(s, ip::table_top)));
  CHECK(status_of(s, ip::crate_right) == std::vector<std::string>{"placed on table"});
}

TEST_CASE("update: a put by one hand wins over a release of the same object by the other") {
  Scene s = rules_scene();
  HandState h = holding(s, ip::crate_right, ip::crate_left);
  step(s, h, op::table, tuple(act(P::release), act(P::put, ip::table_top)));
  CHECK(h == HandState{});
  CHECK(position_of(s, ip::crate_left).isApprox(position_of(s, ip::table_top)));
  CHECK(has_status(s, ip::crate_right, "placed on table"));
}

TEST_CASE("update: an acted point keeps only its latest action status") {
  Scene s = rules_scene();
  s.find_interaction_point(ip::door_handle)->descriptor.status.push_back("steaming");
  HandState h;
  step(s, h, op::microwave, tuple(idle(), act(P::pull, ip::door_handle)));
  CHECK(has_status(s, ip::door_handle, "pulled"));
  step(s, h, op::microwave, tuple(idle(), act(P::push, ip::door_handle)));
  CHECK(status_of(s, ip::door_handle) == std::vector<std::string>{"steaming", "pushed"});
  step(s, h, op::microwave, tuple(act(P::press, ip::start_button), idle()));
  CHECK(status_of(s, ip::start_button) == std::vector<std::string>{"pressed"});
  CHECK(h == HandState{});
  HandState c = holding(s, ip::crate_right, ip::crate_left);
  step(s, c, op::table, tuple(act(P::lift, ip::crate_right), act(P::lift, ip::crate_left)));
  CHECK(has_status(s, ip::crate_right, "lifted"));
  step(s, c, op::table, tuple(idle(), act(P::rotate, ip::bottle_cap)));
  CHECK(status_of(s, ip::bottle_cap) == std::vector<std::string>{"rotated"});
}

TEST_CASE("update: both hands' effects are judged on the state before the tuple") {
  const Scene s = rules_scene();
  // The right hand releases the cup while the left grasps it: before the tuple the right held it, so this
  // is a handover, whatever order the hands are read in.
  const HandState h = holding(s, ip::cup_handle);
  const HandState n = next_hand_state(s, h, tuple(act(P::release), act(P::grasp, ip::cup_handle)));
  CHECK(n.is_free(Hand::right));
  CHECK(n.holds(Hand::left, "cup"));
  // Without the release the left hand's grasp has no effect (the object is in the other hand).
  const HandState kept = next_hand_state(s, h, tuple(idle(), act(P::grasp, ip::cup_handle)));
  CHECK(kept == h);
}

TEST_CASE("update: effects that are not well-defined leave the state alone") {
  const Scene s = rules_scene();
  const HandState cup = holding(s, ip::cup_handle);
  // A busy hand keeps its grip; a regrasp keeps the original point.
  CHECK(next_hand_state(s, cup, tuple(act(P::grasp, ip::bottle_body), idle())) == cup);
  CHECK(next_hand_state(s, cup, tuple(act(P::grasp, ip::cup_opening), idle())) == cup);
  // A fixed point cannot be taken; an unknown point neither.
  CHECK(next_hand_state(s, {}, tuple(act(P::grasp, ip::rail), idle())) == HandState{});
  CHECK(next_hand_state(s, {}, tuple(act(P::grasp, 4242), idle())) == HandState{});
  // Releasing an object the hand does not hold, putting onto an unknown point or onto the held object itself.
  CHECK(next_hand_state(s, cup, tuple(act(P::release, ip::bottle_body), idle())) == cup);
  CHECK(next_hand_state(s, cup, tuple(act(P::put, 4242), idle())) == cup);
  CHECK(next_hand_state(s, cup, tuple(act(P::put, ip::cup_opening), idle())) == cup);
  // apply with such a tuple moves nothing.
  Scene moved = s;
  HandState h = cup;
  apply(moved, h, tuple(act(P::put, 4242), idle()), stance_of(s, op::table));
  CHECK(position_of(moved, ip::cup_handle).isApprox(position_of(s, ip::cup_handle)));
  CHECK(h == cup);
}

TEST_CASE("update: apply gives the hand state next_hand_state computes") {
  const Scene base = rules_scene();
  const std::vector<BimanualTuple> plan = {
      tuple(act(P::grasp, ip::cup_handle), act(P::grasp, ip::kettle_handle)),
      tuple(idle(ip::cup_handle), act(P::pour, ip::cup_opening)),
      tuple(act(P::put, ip::table_top), act(P::release)),
  };
  Scene s = base;
  HandState h;
  for (const auto& t : plan) {
    const HandState expected = next_hand_state(s, h, t);
    apply(s, h, t, stance_of(s, op::table));
    CHECK(h == expected);
  }
  CHECK(h == HandState{});
  CHECK(has_status(s, ip::cup_handle, "placed on table"));
  CHECK(has_status(s, ip::kettle_handle, "poured into cup"));
  CHECK(position_of(s, ip::kettle_handle).isApprox(Vec3(0.0, 0.9, 0.4)));
}

TEST_CASE("update: a put onto an interior places the object in it, elsewhere on it") {
  Descriptor d;
  for (const char* inner : {"interior", "Inside", "opening", "cavity", "compartment"}) {
    d.part = inner;
    CHECK(places_inside(d));
  }
  for (const char* outer : {"surface", "board", "lid", "body"}) {
    d.part = outer;
    CHECK(!places_inside(d));
  }
  d.attributes = {"open top"};
  CHECK(places_inside(d));
}
