#include <bimanual/planning/check.hpp>

#include "support/rule_scenes.hpp"

#include <doctest/doctest.h>

#include <string>
#include <tuple>
#include <vector>

using namespace bimanual;
using namespace bimanual::test;
using P = Primitive;
using C = ViolationCode;

namespace {

Subgoal subgoal(point_id at, std::string goal, std::vector<BimanualTuple> tuples) {
  return Subgoal{at, std::move(goal), "", std::move(tuples)};
}

/// Heat a lunch box: grab it at the shelf; at the microwave open the door with the left hand while the
/// right holds the box, put it inside, close the door, start it.
Plan lunch_box_plan() {
  Plan p;
  p.scene = "rules_test";
  p.task = "heat a lunch box";
  p.subgoals = {
      subgoal(op::shelf, "grab the lunch box", {tuple(act(P::grasp, ip::lunch_box), idle())}),
      subgoal(op::microwave, "open the microwave while holding the lunch box",
              {tuple(idle(ip::lunch_box), act(P::pull, ip::door_handle))}),
      subgoal(op::microwave, "put the lunch box in the microwave and start it",
              {tuple(act(P::put, ip::interior), idle()), tuple(idle(), act(P::push, ip::door_handle)),
               tuple(act(P::press, ip::start_button), idle())}),
  };
  return p;
}

/// A plan with one or two faults in most tuples.
Plan faulty_plan() {
  Plan p;
  p.scene = "rules_test";
  p.task = "several mistakes";
  p.subgoals = {
      subgoal(op::table, "work at the table",
              {
                  tuple(act(P::grasp, ip::kettle_handle), idle()),       // 0: right on a left-zone point
                  tuple(act(P::grasp, ip::bottle_body), act(P::release)), // 1: right busy, left empty
                  tuple(idle(ip::kettle_handle), act(P::grasp, ip::rail)),  // 2: wall-mounted rail
              }),
      subgoal(77, "go somewhere that does not exist",
              {
                  tuple(idle(), idle()),                                             // 3: unknown object point
                  tuple(act(P::pour, ip::cup_opening), act(P::grasp, ip::crate_left)), // 4: crate in one hand
              }),
      subgoal(op::microwave, "at the microwave",
              {
                  tuple(act(P::put, ip::interior), idle()),                         // 5: fine
                  tuple(act(P::rotate, ip::start_button), act(P::put, ip::interior)), // 6: no rotate; crate put alone
                  tuple(act(P::grasp, ip::lunch_box), idle()),                      // 7: the box is at the shelf
              }),
  };
  return p;
}

using Row = std::tuple<std::size_t, std::string, std::string>;

std::vector<Row> rows(const std::vector<Violation>& vs) {
  std::vector<Row> out;
  for (const auto& v : vs) out.emplace_back(v.tuple, std::string(to_string(v.hand)), std::string(to_string(v.code)));
  return out;
}

} // namespace

TEST_CASE("check: heating a lunch box across three subgoals is valid") {
  const Scene s = rules_scene();
  const Plan plan = lunch_box_plan();
  std::vector<Violation> seen;
  const CheckSummary summary = check_plan(s, plan, [&](const Violation& v) { seen.push_back(v); });
  CHECK(seen.empty());
  CHECK(summary.violations == 0);
  CHECK(summary.tuples_checked == 5);
  CHECK(!summary.stopped_early);
  CHECK(check_plan(s, plan).empty());
}

TEST_CASE("check: the walk carries the hand state and the scene updates through the plan") {
  const Scene s = rules_scene();
  const Plan plan = lunch_box_plan();
  PlanWalk walk(s);
  CHECK(walk.step(plan.subgoals[0]).empty());
  CHECK(walk.hands().holds(Hand::right, "lunch_box"));
  CHECK(walk.pose().position.isApprox(Vec3(3, 0, 0)));
  CHECK(walk.step(plan.subgoals[1]).empty());
  CHECK(walk.step(plan.subgoals[2]).empty());
  CHECK(walk.next_tuple() == 5);
  CHECK(walk.hands() == HandState{});
  CHECK(has_status(walk.scene(), ip::lunch_box, "placed in microwave"));
  CHECK(has_status(walk.scene(), ip::door_handle, "pushed"));
  CHECK(has_status(walk.scene(), ip::start_button, "pressed"));
  CHECK(walk.scene().find_interaction_point(ip::lunch_box)->position.isApprox(Vec3(0.0, 1.0, 5.6)));
  // The caller's scene is untouched.
  CHECK(s.find_interaction_point(ip::lunch_box)->descriptor.status.empty());
}

TEST_CASE("check: a walk is a value, so a candidate subgoal can be tried on a copy") {
  const Scene s = rules_scene();
  const Plan plan = lunch_box_plan();
  PlanWalk walk(s);
  CHECK(walk.step(plan.subgoals[0]).empty());
  PlanWalk trial = walk;
  // Putting the box in before the door is opened is fine for the rules (the world judges the door);
  // a put with the wrong hand is not.
  const auto bad = trial.step(subgoal(op::microwave, "put it in", {tuple(idle(), act(P::put, ip::interior))}));
  CHECK(rows(bad) == std::vector<Row>{{1, "left", "nothing_held"}});
  CHECK(walk.next_tuple() == 1);
  CHECK(walk.hands().holds(Hand::right, "lunch_box"));
}

TEST_CASE("check: a plan with several faults gives each code at its tuple") {
  const Scene s = rules_scene();
  const auto vs = check_plan(s, faulty_plan());
  const std::vector<Row> expected = {
      {0, "right", "zone_violation"},      {1, "right", "hand_busy"},
      {1, "left", "nothing_held"},         {2, "left", "fixed_object"},
      {3, "both", "unknown_point"},        {4, "both", "two_handed_required"},
      {6, "right", "affordance_mismatch"}, {6, "both", "two_handed_required"},
      {7, "right", "out_of_reach"},
  };
  CHECK(rows(vs) == expected);
  for (const auto& v : vs) CHECK(!v.message.empty());
}

TEST_CASE("check: a tuple with violations still updates the state later tuples are judged against") {
  const Scene s = rules_scene();
  const auto vs = check_plan(s, faulty_plan());
  // Tuple 0 grasps the kettle across the body (zone_violation); tuple 1 is judged with the kettle in the
  // right hand (hand_busy), and tuple 4 pours it without a nothing_held.
  CHECK(rows(vs)[1] == Row{1, "right", "hand_busy"});
  for (const auto& v : vs) CHECK(!(v.tuple == 4 && v.code == C::nothing_held));
}

TEST_CASE("check: a missing object point is reported once, and its tuples are judged where the agent stands") {
  const Scene s = rules_scene();
  Plan p;
  p.subgoals = {
      subgoal(op::table, "take the bottle", {tuple(act(P::grasp, ip::bottle_body), idle())}),
      subgoal(404, "nowhere", {}),
      subgoal(405, "still nowhere", {tuple(idle(ip::bottle_body), act(P::rotate, ip::bottle_cap)),
                                     tuple(act(P::put, ip::table_top), idle())}),
  };
  const auto vs = check_plan(s, p);
  // A subgoal without tuples reports at the index its first tuple would have had.
  CHECK(rows(vs) == std::vector<Row>{{1, "both", "unknown_point"}, {1, "both", "unknown_point"}});
  CHECK(vs[0].message.find("404") != std::string::npos);
  CHECK(vs[1].message.find("405") != std::string::npos);
}

TEST_CASE("check: stop_at_first_violation ends the walk after the first violating tuple") {
  const Scene s = rules_scene();
  CheckOptions options;
  options.stop_at_first_violation = true;
  std::vector<Violation> seen;
  const CheckSummary summary =
      check_plan(s, faulty_plan(), [&](Violation&& v) { seen.push_back(std::move(v)); }, options);
  CHECK(rows(seen) == std::vector<Row>{{0, "right", "zone_violation"}});
  CHECK(summary.violations == 1);
  CHECK(summary.tuples_checked == 1);
  CHECK(summary.stopped_early);
  CHECK(check_plan(s, faulty_plan(), options).size() == 1);
  // A valid plan is walked to the end.
  const CheckSummary full = check_plan(s, lunch_box_plan(), [](const Violation&) {}, options);
  CHECK(full.tuples_checked == 5);
  CHECK(!full.stopped_early);
}

TEST_CASE("check: the walk starts from the hands the scene gives") {
  Scene s = rules_scene();
  s.hands.left = ip::bottle_body;
  Plan p;
  p.subgoals = {subgoal(op::table, "open the bottle",
                        {tuple(act(P::rotate, ip::bottle_cap), idle(ip::bottle_body)),
                         tuple(act(P::grasp, ip::cup_handle), act(P::grasp, ip::kettle_handle))})};
  CHECK(rows(check_plan(s, p)) == std::vector<Row>{{1, "left", "hand_busy"}});
}
