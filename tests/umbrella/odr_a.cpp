// The umbrella header (and the evaluation fixtures) included in two translation units of one program: a definition in a header
// that is not inline fails to link here.
#include <bimanual/bimanual.hpp>
#include <bimanual/eval.hpp>

#include <doctest/doctest.h>

int umbrella_odr_b();

TEST_CASE("the umbrella header links when included in two translation units") {
  CHECK(bimanual::to_string(bimanual::Primitive::grasp) == "grasp");
  CHECK(umbrella_odr_b() == 10);
}
