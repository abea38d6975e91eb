// benchmarks/triangle_kernels.h — the triangle kernels (kernels/include/isect/triangle.h)
// instantiated once per ISA, each in triangle_isa.cpp compiled with that ISA's flags, behind plain
// function pointers (the reason for the raw-pointer interface is in box_kernels.h).
#pragma once

#include <cstddef>
#include <cstdint>

#include "box_kernels.h"
#include "isect/primitives.h"
#include "isect/triangle/baldwin_weber.h"

namespace isect::bench {

/// The five triangle policies, in this order everywhere in the suite.
inline constexpr int kTrianglePolicies = 5;
/// "Moller", "Pluecker", "Watertight", "BaldwinWeber", "MollerDouble" (the template names).
inline constexpr const char* kTrianglePolicyNames[kTrianglePolicies] = {"Moller", "Pluecker", "Watertight",
                                                                        "BaldwinWeber", "MollerDouble"};
/// Their registry names.
inline constexpr const char* kTriangleVariantNames[kTrianglePolicies] = {
    "triangle.moller", "triangle.pluecker", "triangle.watertight", "triangle.baldwin_weber", "triangle.moller_double"};

/// What a direct kernel loop writes: status (1/0) always; t (+inf on a miss) for the closest
/// queries; u, v and ng (0 on a miss) for closest with all fields.
enum class TriangleQuery { kClosest, kAny, kClosestAll };

struct TriangleOut {
  std::int32_t* status = nullptr;
  float* t = nullptr;
  float* u = nullptr;
  float* v = nullptr;
  float* ng[3] = {nullptr, nullptr, nullptr};
};

/// Many rays × one triangle: load → precompute → test (→ t → normal, uv) of one policy. `bw` is
/// the triangle's compact Baldwin–Weber transform, computed by the caller on the host as the
/// dispatch does (only triangle.baldwin_weber reads it).
using TriangleRaysFn = void (*)(const RaySoA&, const Triangle&, const BaldwinWeberCompact& bw, TriangleQuery,
                                const TriangleOut&);

struct TriangleKernels {
  int width = 0;
  TriangleRaysFn rays[kTrianglePolicies] = {};
};

/// Defined in triangle_isa.cpp, once per ISA. Call only where isa_supported(I).
template <Isa I>
TriangleKernels triangle_kernels();

}  // namespace isect::bench
