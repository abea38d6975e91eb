// fuzz_box: one ray against up to four boxes, OBBs and grids (family "box"), every variant at every
// supported ISA in every query mode, checked against the exact reference. Input layout and
// invariants: family_check.h.
#include <cstddef>
#include <cstdint>

#include "family_check.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace isect::fuzz;
  check_case(Family::kBox, decode_case(Family::kBox, data, size), "fuzz_box");
  return 0;
}
