// One ray × M disks, planes, cylinders, cones, ellipsoids or general quadrics (quadric/shape_block.h) at one ISA. Compiled
// once per ISA with ISECT_TARGET_ISA = 0…3 and that ISA's flags (kernels/CMakeLists.txt).
#include "shape_block_jobs.h"

#ifndef ISECT_TARGET_ISA
#error "ISECT_TARGET_ISA must be defined by the build"
#endif

namespace isect::detail {
namespace {

constexpr int kK = ISECT_TARGET_ISA == 0 ? 1 : ISECT_TARGET_ISA == 1 ? 4 : ISECT_TARGET_ISA == 2 ? 8 : 16;
static_assert(kWidthAvailable<kK>, "this unit is not compiled with the flags its ISA needs");

template <class Policy, class P>
void block(const Ray& r, const ShapeBlockView& b, float* t, std::uint32_t* w) {
  intersect_shape_block<Policy, P, kK>(r, b, t, w);
}

constexpr ShapeBlockTable kTable{{
    {"disk.fast", block<DiskFast, Disk>},
    {"disk.stable", block<DiskStable, Disk>},
    {"plane.fast", block<PlaneFast, Plane>},
    {"plane.stable", block<PlaneStable, Plane>},
    {"cylinder.fast", block<CylinderFast, Cylinder>},
    {"cylinder.stable", block<CylinderStable, Cylinder>},
    {"ellipsoid.fast", block<EllipsoidFast, Ellipsoid>},
    {"ellipsoid.stable", block<EllipsoidStable, Ellipsoid>},
    {"cone.fast", block<ConeFast, Cone>},
    {"cone.stable", block<ConeStable, Cone>},
    {"quadric.fast", block<QuadricFast, Quadric>},
    {"quadric.stable", block<QuadricStable, Quadric>},
}};

}  // namespace

template <>
const ShapeBlockTable& shape_block_table<ISECT_TARGET_ISA>() {
  return kTable;
}

}  // namespace isect::detail
