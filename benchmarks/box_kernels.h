// benchmarks/box_kernels.h — the box kernels (kernels/include/isect/box.h) instantiated once per
// ISA, each in box_isa.cpp compiled with that ISA's flags, behind plain function pointers.
//
// The interface is raw pointers and POD on purpose: nothing inline that the ISA translation units
// share with the rest of the program crosses it, so the linker cannot pick an AVX-512 copy of a
// shared inline function for code that runs on a CPU without AVX-512.
#pragma once

#include <cstddef>
#include <cstdint>

#include "isect/dispatch.h"
#include "isect/perf/baseline.h"
#include "isect/primitives.h"
#include "isect/ray.h"

namespace isect::bench {

/// A SoA batch as bare pointers (padded_size lanes each).
struct RaySoA {
  const float* org[3];
  const float* dir[3];
  const float* tnear;
  const float* tfar;
  std::size_t padded_size;
};

/// Boxes as bare pointers, padded_size (a multiple of kMaxWidth) entries each.
struct BoxSoA {
  const float* lo[3];
  const float* hi[3];
  std::size_t padded_size;
};

/// Many rays × one box: status 1/0 per lane and, when t != nullptr, the entry t (+∞ on a miss);
/// the same bytes per ray as perf::plain_slab_rays.
using RaysFn = void (*)(const RaySoA&, const Box&, float* t, std::int32_t* status);
/// One ray × boxes, SIMD across boxes: nearest hit (ties: smaller index).
using BoxesFn = perf::NearestBox (*)(const Ray&, const BoxSoA&);

struct BoxKernels {
  int width = 0;
  RaysFn fast_rays = nullptr;    ///< BoxFast (`box.slab`)
  RaysFn robust_rays = nullptr;  ///< BoxRobust (`box.slab_robust`)
  BoxesFn fast_boxes = nullptr;
  BoxesFn robust_boxes = nullptr;
};

/// Defined in box_isa.cpp, once per ISA. Call only where isa_supported(I).
template <Isa I>
BoxKernels box_kernels();

}  // namespace isect::bench
