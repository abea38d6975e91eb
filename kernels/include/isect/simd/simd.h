// isect/simd/simd.h — vfloat<K>, vint<K>, vbool<K> for the widths this translation unit can use.
//
// K = 1 maps to the plain scalar types, so one kernel template serves every width:
//   vfloat<1> = float, vint<1> = std::int32_t, vbool<1> = bool.
// Wider K exist only where the TU is compiled for them (see ISECT_HAS_K4/K8/K16 in platform.h);
// the dispatch library builds one TU per ISA with that ISA's flags.
#pragma once

#include <cstdint>

#include "isect/platform.h"
#include "isect/simd/scalar.h"
#if ISECT_HAS_K4
#include "isect/simd/sse4.h"
#endif
#if ISECT_HAS_K8
#include "isect/simd/avx2.h"
#endif
#if ISECT_HAS_K16
#include "isect/simd/avx512.h"
#endif

namespace isect {

namespace simd_detail {
template <int K>
struct Types;
template <>
struct Types<1> {
  using F = float;
  using I = std::int32_t;
  using B = bool;
};
#if ISECT_HAS_K4
template <>
struct Types<4> {
  using F = vfloat4;
  using I = vint4;
  using B = vbool4;
};
#endif
#if ISECT_HAS_K8
template <>
struct Types<8> {
  using F = vfloat8;
  using I = vint8;
  using B = vbool8;
};
#endif
#if ISECT_HAS_K16
template <>
struct Types<16> {
  using F = vfloat16;
  using I = vint16;
  using B = vbool16;
};
#endif
}  // namespace simd_detail

template <int K>
using vfloat = typename simd_detail::Types<K>::F;
template <int K>
using vint = typename simd_detail::Types<K>::I;
template <int K>
using vbool = typename simd_detail::Types<K>::B;

/// True when this translation unit can instantiate kernels at width K.
template <int K>
inline constexpr bool kWidthAvailable = K == 1 || (K == 4 && ISECT_HAS_K4) || (K == 8 && ISECT_HAS_K8) ||
                                        (K == 16 && ISECT_HAS_K16);

/// Loads K floats from a kAlignment-aligned address.
template <int K>
ISECT_INLINE vfloat<K> load(const float* p) {
  if constexpr (K == 1) return *p;
  else return vfloat<K>::load(p);
}
template <int K>
ISECT_INLINE vint<K> load(const std::int32_t* p) {
  if constexpr (K == 1) return *p;
  else return vint<K>::load(p);
}
/// Stores K floats to a kAlignment-aligned address.
template <int K>
ISECT_INLINE void store(float* p, vfloat<K> v) {
  if constexpr (K == 1) *p = v;
  else v.store(p);
}
template <int K>
ISECT_INLINE void store(std::int32_t* p, vint<K> v) {
  if constexpr (K == 1) *p = v;
  else v.store(p);
}
/// store(), bypassing the caches (non-temporal stores: a full line at K = 16, half or a quarter
/// of one at K = 8 and 4) for outputs too large to stay cached; K = 1 stores plainly (a four-byte
/// non-temporal store writes a partial line). The same values; a reader on another thread needs a
/// store fence first (the trace entry points issue one, dispatch.cpp).
template <int K>
ISECT_INLINE void stream(float* p, vfloat<K> v) {
  if constexpr (K == 1) *p = v;
  else v.stream(p);
}
template <int K>
ISECT_INLINE void stream(std::int32_t* p, vint<K> v) {
  if constexpr (K == 1) *p = v;
  else v.stream(p);
}
/// Lane indices 0, 1, …, K−1.
template <int K>
ISECT_INLINE vint<K> lane_index() {
  if constexpr (K == 1) return 0;
  else return vint<K>::step();
}
/// A mask with every lane set to b.
template <int K>
ISECT_INLINE vbool<K> splat_mask(bool b) {
  if constexpr (K == 1) return b;
  else return vbool<K>(b);
}

}  // namespace isect
