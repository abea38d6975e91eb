// isect/simd/vdouble.h — vdouble<K>: K doubles beside the K floats of vfloat<K>, for kernels that
// evaluate in double precision on float inputs (triangle.moller_double, the watertight fallback).
//
// K = 1 is plain `double`. Wider K are GCC vector extensions (vector_size(8·K)), compiled for
// whatever ISA the translation unit targets: the compiler splits a 16-double vector into two
// AVX-512 registers, four SSE registers hold K = 8, and so on. Every operation is a correctly
// rounded IEEE operation lane by lane (`-ffp-contract=off` keeps a*b+c two roundings), so results
// are the same bits at every width.
//
// Deliberately minimal: + − × ÷, unary minus, comparisons giving vbool<K>, select, abs, and the
// float ↔ double conversions (float → double is exact; double → float rounds to nearest-even).
#pragma once

#include <cstdint>

#include "isect/platform.h"
#include "isect/simd/simd.h"

namespace isect {

namespace simd_detail {
// vector_size cannot depend on a template parameter, so each width spells its types out.
template <int K>
struct VecTypes;
template <>
struct VecTypes<4> {
  typedef double D __attribute__((vector_size(32)));
  typedef std::int64_t L __attribute__((vector_size(32)));
  typedef float F32 __attribute__((vector_size(16)));
  typedef std::int32_t I32 __attribute__((vector_size(16)));
};
template <>
struct VecTypes<8> {
  typedef double D __attribute__((vector_size(64)));
  typedef std::int64_t L __attribute__((vector_size(64)));
  typedef float F32 __attribute__((vector_size(32)));
  typedef std::int32_t I32 __attribute__((vector_size(32)));
};
template <>
struct VecTypes<16> {
  typedef double D __attribute__((vector_size(128)));
  typedef std::int64_t L __attribute__((vector_size(128)));
  typedef float F32 __attribute__((vector_size(64)));
  typedef std::int32_t I32 __attribute__((vector_size(64)));
};
template <int K>
using Float32Vec = typename VecTypes<K>::F32;
template <int K>
using Int32Vec = typename VecTypes<K>::I32;
}  // namespace simd_detail

/// K > 1 doubles. Use through vdouble<K>.
template <int K>
struct vdoubleK {
  using Vec = typename simd_detail::VecTypes<K>::D;
  using Bits = typename simd_detail::VecTypes<K>::L;
  Vec v;
  vdoubleK() = default;
  ISECT_INLINE vdoubleK(const Vec& x) : v(x) {}
  ISECT_INLINE vdoubleK(double x) : v(Vec{}) {
    for (int i = 0; i < K; ++i) v[i] = x;
  }
};

namespace simd_detail {
template <int K>
struct DoubleType {
  using T = vdoubleK<K>;
};
template <>
struct DoubleType<1> {
  using T = double;
};

/// A lane mask (all ones / zeros per 64-bit lane) as vbool<K>.
template <int K>
ISECT_INLINE vbool<K> to_vbool(const typename vdoubleK<K>::Bits& m) {
  const Int32Vec<K> n = __builtin_convertvector(m, Int32Vec<K>);
  if constexpr (false) {
  }
#if ISECT_HAS_K4
  else if constexpr (K == 4) return vbool4((__m128)n);
#endif
#if ISECT_HAS_K8
  else if constexpr (K == 8) return vbool8((__m256)n);
#endif
#if ISECT_HAS_K16
  else if constexpr (K == 16) return vbool16(_mm512_movepi32_mask((__m512i)n));
#endif
}
/// vbool<K> as a 64-bit lane mask (an out-parameter: a returned wide vector would make GCC note
/// an ABI difference between ISAs that no caller of an always-inlined function is exposed to).
template <int K>
ISECT_INLINE void to_bits(vbool<K> m, typename vdoubleK<K>::Bits& out) {
  Int32Vec<K> n{};
  if constexpr (false) {
  }
#if ISECT_HAS_K4
  else if constexpr (K == 4) n = (Int32Vec<K>)m.v;
#endif
#if ISECT_HAS_K8
  else if constexpr (K == 8) n = (Int32Vec<K>)m.v;
#endif
#if ISECT_HAS_K16
  else if constexpr (K == 16) n = (Int32Vec<K>)_mm512_movm_epi32(m.v);
#endif
  out = __builtin_convertvector(n, typename vdoubleK<K>::Bits);
}
}  // namespace simd_detail

/// K doubles: `double` at K = 1, a GCC vector otherwise.
template <int K>
using vdouble = typename simd_detail::DoubleType<K>::T;

template <int K>
ISECT_INLINE vdoubleK<K> operator+(const vdoubleK<K>& a, const vdoubleK<K>& b) { return a.v + b.v; }
template <int K>
ISECT_INLINE vdoubleK<K> operator-(const vdoubleK<K>& a, const vdoubleK<K>& b) { return a.v - b.v; }
template <int K>
ISECT_INLINE vdoubleK<K> operator*(const vdoubleK<K>& a, const vdoubleK<K>& b) { return a.v * b.v; }
template <int K>
ISECT_INLINE vdoubleK<K> operator/(const vdoubleK<K>& a, const vdoubleK<K>& b) { return a.v / b.v; }
template <int K>
ISECT_INLINE vdoubleK<K> operator-(const vdoubleK<K>& a) { return -a.v; }
template <int K>
ISECT_INLINE vbool<K> operator<(const vdoubleK<K>& a, const vdoubleK<K>& b) { return simd_detail::to_vbool<K>(a.v < b.v); }
template <int K>
ISECT_INLINE vbool<K> operator<=(const vdoubleK<K>& a, const vdoubleK<K>& b) { return simd_detail::to_vbool<K>(a.v <= b.v); }
template <int K>
ISECT_INLINE vbool<K> operator>(const vdoubleK<K>& a, const vdoubleK<K>& b) { return simd_detail::to_vbool<K>(a.v > b.v); }
template <int K>
ISECT_INLINE vbool<K> operator>=(const vdoubleK<K>& a, const vdoubleK<K>& b) { return simd_detail::to_vbool<K>(a.v >= b.v); }
template <int K>
ISECT_INLINE vbool<K> operator==(const vdoubleK<K>& a, const vdoubleK<K>& b) { return simd_detail::to_vbool<K>(a.v == b.v); }

/// m ? a : b per lane.
ISECT_INLINE double select(bool m, double a, double b) { return m ? a : b; }
template <int K>
ISECT_INLINE vdoubleK<K> select(vbool<K> m, const vdoubleK<K>& a, const vdoubleK<K>& b) {
  using Bits = typename vdoubleK<K>::Bits;
  Bits mask;
  simd_detail::to_bits<K>(m, mask);
  return (typename vdoubleK<K>::Vec)(((Bits)a.v & mask) | ((Bits)b.v & ~mask));
}

/// |a| (clears the sign bit, NaN stays NaN).
ISECT_INLINE double abs(double a) { return __builtin_fabs(a); }
template <int K>
ISECT_INLINE vdoubleK<K> abs(const vdoubleK<K>& a) {
  using Bits = typename vdoubleK<K>::Bits;
  return (typename vdoubleK<K>::Vec)((Bits)a.v & ~(Bits)(vdoubleK<K>(-0.0).v));
}

/// Exact widening of K floats.
template <int K>
ISECT_INLINE vdouble<K> to_double(vfloat<K> x) {
  if constexpr (K == 1) return static_cast<double>(x);
  else return vdoubleK<K>(__builtin_convertvector((simd_detail::Float32Vec<K>)x.v, typename vdoubleK<K>::Vec));
}

/// K doubles rounded to float (nearest-even, as the current rounding mode says).
template <int K>
ISECT_INLINE vfloat<K> to_float(const vdouble<K>& x) {
  if constexpr (K == 1) return static_cast<float>(x);
  else return vfloat<K>(__builtin_convertvector(x.v, simd_detail::Float32Vec<K>));
}

}  // namespace isect
