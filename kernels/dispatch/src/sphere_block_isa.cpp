// One ray × M spheres (quadric/sphere_block.h) for sphere.naive, sphere.stable and sphere.double at
// one ISA. Compiled once per ISA with ISECT_TARGET_ISA = 0…3 and that ISA's flags
// (kernels/CMakeLists.txt).
#include "sphere_block_jobs.h"

#ifndef ISECT_TARGET_ISA
#error "ISECT_TARGET_ISA must be defined by the build"
#endif

namespace isect::detail {
namespace {

constexpr int kK = ISECT_TARGET_ISA == 0 ? 1 : ISECT_TARGET_ISA == 1 ? 4 : ISECT_TARGET_ISA == 2 ? 8 : 16;
static_assert(kWidthAvailable<kK>, "this unit is not compiled with the flags its ISA needs");

template <class Policy>
void block(const Ray& r, const SphereBlockView& b, float* t, std::uint32_t* w) {
  intersect_sphere_block<Policy, kK>(r, b, t, w);
}

// In SphereVariant order (quadric_jobs.h).
constexpr SphereBlockTable kTable{{block<SphereNaive>, block<SphereStable>, block<SphereDouble>}};

}  // namespace

template <>
const SphereBlockTable& sphere_block_table<ISECT_TARGET_ISA>() {
  return kTable;
}

}  // namespace isect::detail
