// fuzz_quadric: one ray against up to four spheres, disks, planes, cylinders, ellipsoids, cones and
// general quadrics (family
// "quadric"), every variant at every supported ISA in every query mode, checked against the exact
// reference and Embree.
// Input layout and invariants: family_check.h.
#include <cstddef>
#include <cstdint>

#include "family_check.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace isect::fuzz;
  check_case(Family::kQuadric, decode_case(Family::kQuadric, data, size), "fuzz_quadric");
  return 0;
}
