// Internal interface between dispatch.cpp and the per-ISA units of the one-ray × M-spheres block
// kernels (sphere_block_isa.cpp): plain function pointers only.
#pragma once

#include "isect/quadric/sphere_block.h"
#include "quadric_jobs.h"

namespace isect::detail {

/// The sphere block kernels, in SphereVariant order (quadric_jobs.h), one table per ISA index.
struct SphereBlockTable {
  void (*block[kSphereVariantCount])(const Ray&, const SphereBlockView&, float*, std::uint32_t*);
};
template <int IsaIndex>
const SphereBlockTable& sphere_block_table();
template <>
const SphereBlockTable& sphere_block_table<0>();
template <>
const SphereBlockTable& sphere_block_table<1>();
template <>
const SphereBlockTable& sphere_block_table<2>();
template <>
const SphereBlockTable& sphere_block_table<3>();

}  // namespace isect::detail
