// Proves that the rules allocate nothing on the valid path: this file replaces the global allocation
// functions with counting ones (for the whole test program; they only count, then defer to malloc).
#include <bimanual/planning/rules.hpp>

#include "support/counting_new.hpp"
#include "support/rule_scenes.hpp"

#include <doctest/doctest.h>

#include <cstddef>
#include <cstdlib>
#include <new>
#include <vector>

using namespace bimanual;
using namespace bimanual::test;
using P = Primitive;

TEST_CASE("rules allocate nothing on the valid path") {
  const Scene s = rules_scene();
  struct Case {
    HandState hands;
    point_id at;
    BimanualTuple tuple;
  };
  // Every case is valid; built before counting starts.
  const std::vector<Case> cases = {
      {{}, op::table, tuple(act(P::grasp, ip::cup_handle), act(P::grasp, ip::kettle_handle))},
      {{}, op::table, tuple(act(P::grasp, ip::crate_right), act(P::grasp, ip::crate_left))},
      {holding(s, ip::crate_right, ip::crate_left), op::table, tuple(act(P::lift, ip::crate_right), act(P::lift, ip::crate_left))},
      {holding(s, ip::crate_right, ip::crate_left), op::table, tuple(act(P::put, ip::table_top), act(P::put, ip::table_top))},
      {holding(s, 0, ip::bottle_body), op::table, tuple(act(P::grasp, ip::bottle_body), act(P::release))},
      {holding(s, ip::kettle_handle, ip::cup_handle), op::table, tuple(act(P::pour, ip::cup_opening), idle(ip::cup_handle))},
      {holding(s, 0, ip::bottle_body), op::table, tuple(act(P::rotate, ip::bottle_cap), idle(ip::bottle_body))},
      {holding(s, ip::lunch_box), op::microwave, tuple(idle(ip::lunch_box), act(P::pull, ip::door_handle))},
      {holding(s, ip::lunch_box), op::microwave, tuple(act(P::put, ip::interior), idle())},
      {{}, op::microwave, tuple(act(P::press, ip::start_button), act(P::push, ip::door_handle))},
  };
  std::vector<std::vector<SampledPoint>> samples;
  for (const auto& c : cases) samples.push_back(sample_points(s, c.hands, stance_of(s, c.at)));

  for (std::size_t i = 0; i < cases.size(); ++i) {
    CAPTURE(i);
    std::size_t reported = 99;
    const std::size_t n = allocations_during([&] {
      reported = check_tuple(s, cases[i].hands, samples[i], cases[i].tuple, i, [](const Violation&) {});
    });
    CHECK(reported == 0);
    CHECK(n == 0);
    bool valid = false;
    CHECK(allocations_during([&] { valid = is_valid(s, cases[i].hands, samples[i], cases[i].tuple); }) == 0);
    CHECK(valid);
    std::size_t found = 99;
    CHECK(allocations_during([&] { found = check_tuple(s, cases[i].hands, samples[i], cases[i].tuple).size(); }) == 0);
    CHECK(found == 0);
  }
}

TEST_CASE("the allocation counter sees the messages of a violation") {
  const Scene s = rules_scene();
  const HandState h;
  const BimanualTuple t = tuple(act(P::grasp, ip::kettle_handle), idle()); // right hand, left-zone point
  const auto sample = sample_points(s, h, stance_of(s, op::table));
  std::size_t reported = 0;
  const std::size_t n = allocations_during(
      [&] { reported = check_tuple(s, h, sample, t, 0, [](const Violation&) {}); });
  CHECK(reported == 1);
  CHECK(n > 0);
}
