// Second translation unit of the umbrella ODR test.
#include <bimanual/bimanual.hpp>
#include <bimanual/eval.hpp>

int umbrella_odr_b() { return static_cast<int>(bimanual::all_primitives.size()); }
