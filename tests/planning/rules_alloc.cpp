// Proves that the rules allocate nothing on the valid path: this file replaces the global allocation
// functions with counting ones (for the whole test program; they only count, then defer to malloc).
#include <bimanual/planning/rules.hpp>

#include "support/rule_scenes.hpp"

#include <doctest/doctest.h>

#include <cstddef>
#include <cstdlib>
#include <new>
#include <vector>

namespace {

std::size_t g_allocations = 0;

void* allocate(std::size_t n, std::size_t align, bool nothrow) {
  ++g_allocations;
  if (n == 0) n = 1;
  void* p = nullptr;
  if (align <= alignof(std::max_align_t)) {
    p = std::malloc(n);
  } else {
    const std::size_t rounded = (n + align - 1) / align * align;
    p = std::aligned_alloc(align, rounded);
  }
  if (!p && !nothrow) {
#if defined(__cpp_exceptions)
    throw std::bad_alloc();
#else
    std::abort();
#endif
  }
  return p;
}

/// Counts the allocations made while `f` runs.
template <class F>
std::size_t allocations_during(F&& f) {
  const std::size_t before = g_allocations;
  f();
  return g_allocations - before;
}

} // namespace

void* operator new(std::size_t n) { return allocate(n, 0, false); }
void* operator new[](std::size_t n) { return allocate(n, 0, false); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return allocate(n, 0, true); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return allocate(n, 0, true); }
void* operator new(std::size_t n, std::align_val_t a) { return allocate(n, static_cast<std::size_t>(a), false); }
void* operator new[](std::size_t n, std::align_val_t a) { return allocate(n, static_cast<std::size_t>(a), false); }
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return allocate(n, static_cast<std::size_t>(a), true);
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return allocate(n, static_cast<std::size_t>(a), true);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }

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
