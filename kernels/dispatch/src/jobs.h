// Internal interface between dispatch.cpp (baseline ISA) and the per-ISA translation units.
//
// Everything crossing it is plain pointers and function pointers: no standard-library template is
// instantiated in an ISA unit, so the linker can never merge an AVX-512 copy of a shared inline
// function into the code a scalar or SSE4 caller runs.
#pragma once

#include <cstddef>
#include <cstdint>

#include "isect/box_block.h"
#include "isect/grid.h"
#include "isect/hit.h"
#include "isect/primitives.h"
#include "isect/quad.h"
#include "isect/ray.h"
#include "isect/triangle_block.h"

namespace isect::detail {

struct HitOut {
  std::int32_t* status = nullptr;
  float* t = nullptr;
  float* t_exit = nullptr;
  std::int32_t* id = nullptr;
  std::int32_t* sub = nullptr;
  float* ng[3] = {nullptr, nullptr, nullptr};
  float* u = nullptr;
  float* v = nullptr;
  std::int32_t* count = nullptr;
  bool stream = false;  ///< non-temporal stores (batches of at least kStreamingStoreRays rays)
};

/// Receives all-hits records (defined in dispatch.cpp).
struct HitSink {
  void (*emit)(void* ctx, const HitRecord* records, std::size_t n) = nullptr;
  void* ctx = nullptr;
};

template <class P>
struct Job {
  const P* prims = nullptr;  ///< no degenerate primitives (prepare() leaves them out)
  const std::int32_t* ids = nullptr;
  std::size_t count = 0;
  const GridBoundaries* bounds = nullptr;  ///< grids only, one per primitive
  const RayBatch* rays = nullptr;
  Query query = Query::kClosest;
  Fields fields = 0;
  HitOut out;
  HitSink sink;
  const std::int32_t* subs = nullptr;       ///< triangles, quads: sub-index per primitive (mesh face, else −1)
  const BaldwinWeberCompact* bw = nullptr;  ///< *.baldwin_weber: one transform per triangle, two per quad
  const std::uint8_t* halves = nullptr;     ///< quads: bit h set when half h can be hit (quad_halves)
};

struct KernelTable {
  void (*box_fast)(const Job<Box>&);
  void (*box_robust)(const Job<Box>&);
  void (*obb_fast)(const Job<Obb>&);
  void (*obb_robust)(const Job<Obb>&);
  void (*grid_dda)(const Job<Grid>&);
  void (*block_fast)(const Ray&, const BoxBlockView&, float*, std::uint32_t*);
  void (*block_robust)(const Ray&, const BoxBlockView&, float*, std::uint32_t*);
};

/// One table per ISA index (0 scalar, 1 sse4, 2 avx2, 3 avx512), each defined in its own unit.
template <int IsaIndex>
const KernelTable& kernel_table();
template <>
const KernelTable& kernel_table<0>();
template <>
const KernelTable& kernel_table<1>();
template <>
const KernelTable& kernel_table<2>();
template <>
const KernelTable& kernel_table<3>();

/// The triangle-family policies, in the order of TriangleKernelTable's arrays.
enum TriangleVariant : int { kTriMoller, kTriPluecker, kTriWatertight, kTriBaldwinWeber, kTriMollerDouble, kTriVariantCount };

/// triangle.* and quad.* variants and their one-ray × M-triangle blocks, one table per ISA index
/// (defined in triangle_isa.cpp).
struct TriangleKernelTable {
  void (*triangle[kTriVariantCount])(const Job<Triangle>&);
  void (*quad[kTriVariantCount])(const Job<Quad>&);
  void (*block[kTriVariantCount])(const Ray&, const TriangleBlockView&, float*, std::uint32_t*);
};
template <int IsaIndex>
const TriangleKernelTable& triangle_kernel_table();
template <>
const TriangleKernelTable& triangle_kernel_table<0>();
template <>
const TriangleKernelTable& triangle_kernel_table<1>();
template <>
const TriangleKernelTable& triangle_kernel_table<2>();
template <>
const TriangleKernelTable& triangle_kernel_table<3>();

}  // namespace isect::detail
