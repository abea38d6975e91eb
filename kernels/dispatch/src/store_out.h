// Output stores of the per-ISA trace loops (box_isa.cpp, triangle_isa.cpp, quadric_isa.cpp).
// Included by each ISA unit after it has defined its width: internal linkage, so every unit keeps
// its own copy, compiled with its own flags (jobs.h).
#pragma once

#include <cstddef>
#include <cstdint>

#include "isect/simd/simd.h"

namespace isect::detail {
namespace {

/// One packet of K results at index i of an output array, skipped when the array was not asked
/// for (null); `nt`: with non-temporal stores (HitOut::stream; the same for every packet of a
/// trace, so the branch is predicted).
/// K = 1 has no streaming store (simd.h), so it does not test `nt`.
template <int K>
ISECT_INLINE void store_out(float* p, std::size_t i, vfloat<K> v, bool nt) {
  if (!p) return;
  if (K > 1 && nt) stream<K>(p + i, v);
  else store<K>(p + i, v);
}
template <int K>
ISECT_INLINE void store_out(std::int32_t* p, std::size_t i, vint<K> v, bool nt) {
  if (!p) return;
  if (K > 1 && nt) stream<K>(p + i, v);
  else store<K>(p + i, v);
}

}  // namespace
}  // namespace isect::detail
