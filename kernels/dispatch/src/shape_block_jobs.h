// Internal interface between dispatch.cpp and the per-ISA units of the one-ray × M-primitives
// blocks of disks, planes, cylinders, cones, ellipsoids and general quadrics (shape_block_isa.cpp): plain function pointers.
#pragma once

#include "isect/quadric/shape_block.h"

namespace isect::detail {

using ShapeBlockFnPtr = void (*)(const Ray&, const ShapeBlockView&, float*, std::uint32_t*);

/// The block kernels of one ISA, by variant name.
struct ShapeBlockTable {
  struct Entry {
    const char* variant;
    ShapeBlockFnPtr fn;
  };
  static constexpr int kCount = 12;
  Entry entries[kCount];
};
template <int IsaIndex>
const ShapeBlockTable& shape_block_table();
template <>
const ShapeBlockTable& shape_block_table<0>();
template <>
const ShapeBlockTable& shape_block_table<1>();
template <>
const ShapeBlockTable& shape_block_table<2>();
template <>
const ShapeBlockTable& shape_block_table<3>();

}  // namespace isect::detail
