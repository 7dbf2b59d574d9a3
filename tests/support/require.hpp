#pragma once
/// @file
/// REQUIRE for tests that also build without exceptions (doctest's REQUIRE needs them): checks `cond`
/// and leaves the test case when it fails.

#include <doctest/doctest.h>

#define BIMANUAL_TEST_REQUIRE(cond) \
  do {                              \
    CHECK(cond);                    \
    if (!(cond)) return;            \
  } while (false)
