// isect/simd/vdouble.h — vdouble<K>: K doubles beside the K floats of vfloat<K>, for kernels that
// evaluate in double precision on float inputs (triangle.moller_double, the watertight fallback).
//
// K = 1 is plain `double`. Wider K are two GCC vector-extension halves of K/2 doubles each
// (vector_size(4·K): 2 + 2 at SSE4, 4 + 4 at AVX2, 8 + 8 at AVX-512), one register of the unit's ISA
// each. A single vector_size(8·K) vector would be wider than the hardware register, and GCC 12
// lowers comparisons and shuffles of such vectors lane by lane (scalar compares, element-wise
// spills), which made triangle.moller_double 2x slower at AVX-512 here; halves of register width
// keep every operation one instruction.
// Every operation is a correctly rounded IEEE operation lane by lane (`-ffp-contract=off` keeps
// a*b+c two roundings), so results are the same bits at every width.
//
// Deliberately minimal: + − × ÷, unary minus, comparisons giving vbool<K>, select, abs, xorsign, and the
// float ↔ double conversions (float → double is exact; double → float rounds to nearest-even).
// Vectors are taken by const reference: GCC notes that wide vectors passed by value change the ABI
// between ISAs, which always-inlined code never exposes.
#pragma once

#include <cstdint>

#include "isect/platform.h"
#include "isect/simd/simd.h"

namespace isect {

namespace simd_detail {
// vector_size cannot depend on a template parameter, so each width spells its half out.
template <int K>
struct HalfTypes;
template <>
struct HalfTypes<4> {
  typedef double H __attribute__((vector_size(16)));
  typedef std::int64_t HL __attribute__((vector_size(16)));
};
template <>
struct HalfTypes<8> {
  typedef double H __attribute__((vector_size(32)));
  typedef std::int64_t HL __attribute__((vector_size(32)));
  typedef float HF __attribute__((vector_size(16)));
};
template <>
struct HalfTypes<16> {
  typedef double H __attribute__((vector_size(64)));
  typedef std::int64_t HL __attribute__((vector_size(64)));
  typedef float HF __attribute__((vector_size(32)));
};
}  // namespace simd_detail

/// K > 1 doubles as two halves of K/2 lanes (lanes 0 … K/2−1 in lo). Use through vdouble<K>.
template <int K>
struct vdoubleK {
  using H = typename simd_detail::HalfTypes<K>::H;
  using HL = typename simd_detail::HalfTypes<K>::HL;
  H lo, hi;
  vdoubleK() = default;
  ISECT_INLINE vdoubleK(const H& l, const H& h) : lo(l), hi(h) {}
  /// x in every lane (through the bits, so −0 stays −0).
  ISECT_INLINE vdoubleK(double x) {
    std::int64_t b;
    __builtin_memcpy(&b, &x, 8);
    lo = hi = (H)(HL{} + b);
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

enum class Cmp { kLt, kLe, kGt, kGe, kEq };

/// a P b per lane as vbool<K> (ordered: false where either is NaN).
template <Cmp P, int K>
ISECT_INLINE vbool<K> compare(const vdoubleK<K>& a, const vdoubleK<K>& b) {
  if constexpr (false) {
  }
#if ISECT_HAS_K16
  else if constexpr (K == 16) {
    constexpr int kImm = P == Cmp::kLt ? _CMP_LT_OQ : P == Cmp::kLe ? _CMP_LE_OQ : P == Cmp::kGt ? _CMP_GT_OQ
                         : P == Cmp::kGe ? _CMP_GE_OQ : _CMP_EQ_OQ;
    const __mmask8 lo = _mm512_cmp_pd_mask((__m512d)a.lo, (__m512d)b.lo, kImm);
    const __mmask8 hi = _mm512_cmp_pd_mask((__m512d)a.hi, (__m512d)b.hi, kImm);
    // KUNPCKBW joins the halves in the mask registers; written as lo | (hi << 8), GCC moved both
    // to general registers and the result back, in every compare.
    return vbool16(_mm512_kunpackb(hi, lo));
  }
#endif
  else {
    using HL = typename vdoubleK<K>::HL;
    HL ml, mh;
    if constexpr (P == Cmp::kLt) ml = a.lo < b.lo, mh = a.hi < b.hi;
    else if constexpr (P == Cmp::kLe) ml = a.lo <= b.lo, mh = a.hi <= b.hi;
    else if constexpr (P == Cmp::kGt) ml = a.lo > b.lo, mh = a.hi > b.hi;
    else if constexpr (P == Cmp::kGe) ml = a.lo >= b.lo, mh = a.hi >= b.hi;
    else ml = a.lo == b.lo, mh = a.hi == b.hi;
    if constexpr (false) {
    }
#if ISECT_HAS_K4
    else if constexpr (K == 4) {
      // The low 32 bits of each 64-bit lane mask, in lane order.
      return vbool4(_mm_shuffle_ps((__m128)ml, (__m128)mh, _MM_SHUFFLE(2, 0, 2, 0)));
    }
#endif
#if ISECT_HAS_K8
    else if constexpr (K == 8) {
      // The same per 128-bit lane, then the 64-bit pairs back in lane order.
      const __m256 packed = _mm256_shuffle_ps((__m256)ml, (__m256)mh, _MM_SHUFFLE(2, 0, 2, 0));
      return vbool8(_mm256_castpd_ps(_mm256_permute4x64_pd(_mm256_castps_pd(packed), _MM_SHUFFLE(3, 1, 2, 0))));
    }
#endif
  }
}
}  // namespace simd_detail

/// K doubles: `double` at K = 1, two vector halves otherwise.
template <int K>
using vdouble = typename simd_detail::DoubleType<K>::T;

template <int K>
ISECT_INLINE vdoubleK<K> operator+(const vdoubleK<K>& a, const vdoubleK<K>& b) { return {a.lo + b.lo, a.hi + b.hi}; }
template <int K>
ISECT_INLINE vdoubleK<K> operator-(const vdoubleK<K>& a, const vdoubleK<K>& b) { return {a.lo - b.lo, a.hi - b.hi}; }
template <int K>
ISECT_INLINE vdoubleK<K> operator*(const vdoubleK<K>& a, const vdoubleK<K>& b) { return {a.lo * b.lo, a.hi * b.hi}; }
template <int K>
ISECT_INLINE vdoubleK<K> operator/(const vdoubleK<K>& a, const vdoubleK<K>& b) { return {a.lo / b.lo, a.hi / b.hi}; }
template <int K>
ISECT_INLINE vdoubleK<K> operator-(const vdoubleK<K>& a) { return {-a.lo, -a.hi}; }
template <int K>
ISECT_INLINE vbool<K> operator<(const vdoubleK<K>& a, const vdoubleK<K>& b) {
  return simd_detail::compare<simd_detail::Cmp::kLt, K>(a, b);
}
template <int K>
ISECT_INLINE vbool<K> operator<=(const vdoubleK<K>& a, const vdoubleK<K>& b) {
  return simd_detail::compare<simd_detail::Cmp::kLe, K>(a, b);
}
template <int K>
ISECT_INLINE vbool<K> operator>(const vdoubleK<K>& a, const vdoubleK<K>& b) {
  return simd_detail::compare<simd_detail::Cmp::kGt, K>(a, b);
}
template <int K>
ISECT_INLINE vbool<K> operator>=(const vdoubleK<K>& a, const vdoubleK<K>& b) {
  return simd_detail::compare<simd_detail::Cmp::kGe, K>(a, b);
}
template <int K>
ISECT_INLINE vbool<K> operator==(const vdoubleK<K>& a, const vdoubleK<K>& b) {
  return simd_detail::compare<simd_detail::Cmp::kEq, K>(a, b);
}

/// m ? a : b per lane.
ISECT_INLINE double select(bool m, double a, double b) { return m ? a : b; }
template <int K>
ISECT_INLINE vdoubleK<K> select([[maybe_unused]] vbool<K> m, [[maybe_unused]] const vdoubleK<K>& a,
                                [[maybe_unused]] const vdoubleK<K>& b) {
  using H [[maybe_unused]] = typename vdoubleK<K>::H;
  if constexpr (false) {
  }
#if ISECT_HAS_K4
  else if constexpr (K == 4) {
    return {(H)_mm_blendv_pd((__m128d)b.lo, (__m128d)a.lo, _mm_castps_pd(_mm_unpacklo_ps(m.v, m.v))),
            (H)_mm_blendv_pd((__m128d)b.hi, (__m128d)a.hi, _mm_castps_pd(_mm_unpackhi_ps(m.v, m.v)))};
  }
#endif
#if ISECT_HAS_K8
  else if constexpr (K == 8) {
    const __m256i mi = _mm256_castps_si256(m.v);
    const __m256d ml = _mm256_castsi256_pd(_mm256_cvtepi32_epi64(_mm256_castsi256_si128(mi)));
    const __m256d mh = _mm256_castsi256_pd(_mm256_cvtepi32_epi64(_mm256_extracti128_si256(mi, 1)));
    return {(H)_mm256_blendv_pd((__m256d)b.lo, (__m256d)a.lo, ml), (H)_mm256_blendv_pd((__m256d)b.hi, (__m256d)a.hi, mh)};
  }
#endif
#if ISECT_HAS_K16
  else if constexpr (K == 16) {
    return {(H)_mm512_mask_blend_pd(static_cast<__mmask8>(m.v), (__m512d)b.lo, (__m512d)a.lo),
            (H)_mm512_mask_blend_pd(static_cast<__mmask8>(m.v >> 8), (__m512d)b.hi, (__m512d)a.hi)};
  }
#endif
}

/// |a| (clears the sign bit, NaN stays NaN).
ISECT_INLINE double abs(double a) { return __builtin_fabs(a); }
template <int K>
ISECT_INLINE vdoubleK<K> abs(const vdoubleK<K>& a) {
  using H = typename vdoubleK<K>::H;
  using HL = typename vdoubleK<K>::HL;
  const HL magnitude = HL{} + static_cast<std::int64_t>(0x7fffffffffffffffull);
  return {(H)((HL)a.lo & magnitude), (H)((HL)a.hi & magnitude)};
}

/// b with the sign of a exclusive-or'ed into it: b·sign(a) without a multiply, one bit operation
/// per half (like xorsign of vfloat<K>; a = ±0 and NaN a give b or −b by their sign bit).
ISECT_INLINE double xorsign(double b, double a) {
  std::uint64_t ub, ua;
  __builtin_memcpy(&ub, &b, 8);
  __builtin_memcpy(&ua, &a, 8);
  ub ^= ua & 0x8000000000000000ull;
  __builtin_memcpy(&b, &ub, 8);
  return b;
}
template <int K>
ISECT_INLINE vdoubleK<K> xorsign(const vdoubleK<K>& b, const vdoubleK<K>& a) {
  using H = typename vdoubleK<K>::H;
  using HL = typename vdoubleK<K>::HL;
  const HL sign = HL{} + static_cast<std::int64_t>(0x8000000000000000ull);
  return {(H)((HL)b.lo ^ ((HL)a.lo & sign)), (H)((HL)b.hi ^ ((HL)a.hi & sign))};
}

/// Exact widening of K floats.
template <int K>
ISECT_INLINE vdouble<K> to_double(vfloat<K> x) {
  if constexpr (K == 1) return static_cast<double>(x);
#if ISECT_HAS_K4
  else if constexpr (K == 4) {
    using H = typename vdoubleK<4>::H;
    return vdoubleK<4>((H)_mm_cvtps_pd(x.v), (H)_mm_cvtps_pd(_mm_movehl_ps(x.v, x.v)));
  }
#endif
#if ISECT_HAS_K8
  else if constexpr (K == 8) {
    // The intrinsic, not __builtin_convertvector: GCC 12 lowers that widening to two conversions of
    // half the width and a shuffle per half (four instructions where VCVTPS2PD is one).
    using H = typename vdoubleK<8>::H;
    return vdoubleK<8>((H)_mm256_cvtps_pd(_mm256_castps256_ps128(x.v)), (H)_mm256_cvtps_pd(_mm256_extractf128_ps(x.v, 1)));
  }
#endif
#if ISECT_HAS_K16
  else if constexpr (K == 16) {
    using H = typename vdoubleK<16>::H;  // the intrinsic for the same reason as at K = 8
    return vdoubleK<16>((H)_mm512_cvtps_pd(_mm512_castps512_ps256(x.v)), (H)_mm512_cvtps_pd(_mm512_extractf32x8_ps(x.v, 1)));
  }
#endif
}

/// K doubles rounded to float (nearest-even, as the current rounding mode says).
template <int K>
ISECT_INLINE vfloat<K> to_float(const vdouble<K>& x) {
  if constexpr (K == 1) return narrow_to_float(x);
#if ISECT_HAS_K4
  else if constexpr (K == 4) return _mm_movelh_ps(_mm_cvtpd_ps((__m128d)x.lo), _mm_cvtpd_ps((__m128d)x.hi));
#endif
#if ISECT_HAS_K8
  else if constexpr (K == 8) {
    using HF = typename simd_detail::HalfTypes<8>::HF;
    return _mm256_set_m128((__m128)__builtin_convertvector(x.hi, HF), (__m128)__builtin_convertvector(x.lo, HF));
  }
#endif
#if ISECT_HAS_K16
  else if constexpr (K == 16) {
    using HF = typename simd_detail::HalfTypes<16>::HF;
    return _mm512_insertf32x8(_mm512_castps256_ps512((__m256)__builtin_convertvector(x.lo, HF)),
                              (__m256)__builtin_convertvector(x.hi, HF), 1);
  }
#endif
}

}  // namespace isect
