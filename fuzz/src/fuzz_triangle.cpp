// fuzz_triangle: one ray against up to four triangles and quads (family "triangle"), every variant at
// every supported ISA in every query mode, checked against the exact reference. Input layout and
// invariants: family_check.h.
#include <cstddef>
#include <cstdint>

#include "family_check.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace isect::fuzz;
  check_case(Family::kTriangle, decode_case(Family::kTriangle, data, size), "fuzz_triangle");
  return 0;
}
