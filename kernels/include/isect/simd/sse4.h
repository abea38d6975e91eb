// isect/simd/sse4.h — K = 4 on SSE4.1 (x86-64-v2): vfloat4, vint4, vbool4.
//
// SSE4.1 has no FMA instruction. fmadd() is still the correctly rounded a*b+c so that kernels that
// write an FMA give the same bits at K = 4 as at K = 1, 8 and 16: see fmadd() below for how.
#pragma once

#include <smmintrin.h>
#if defined(__FMA__)
#include <immintrin.h>
#endif

#include <cmath>
#include <cstdint>

#include "isect/platform.h"

namespace isect {

struct vbool4 {
  __m128 v;
  vbool4() = default;
  ISECT_INLINE vbool4(__m128 x) : v(x) {}
  ISECT_INLINE explicit vbool4(bool b) : v(_mm_castsi128_ps(_mm_set1_epi32(b ? -1 : 0))) {}
  ISECT_INLINE operator __m128() const { return v; }
};

struct vfloat4 {
  __m128 v;
  vfloat4() = default;
  ISECT_INLINE vfloat4(__m128 x) : v(x) {}
  ISECT_INLINE vfloat4(float x) : v(_mm_set1_ps(x)) {}
  ISECT_INLINE operator __m128() const { return v; }
  ISECT_INLINE static vfloat4 load(const float* p) { return _mm_load_ps(p); }
  ISECT_INLINE static vfloat4 loadu(const float* p) { return _mm_loadu_ps(p); }
  ISECT_INLINE void store(float* p) const { _mm_store_ps(p, v); }
  ISECT_INLINE void stream(float* p) const { _mm_stream_ps(p, v); }
};

struct vint4 {
  __m128i v;
  vint4() = default;
  ISECT_INLINE vint4(__m128i x) : v(x) {}
  ISECT_INLINE vint4(std::int32_t x) : v(_mm_set1_epi32(x)) {}
  ISECT_INLINE operator __m128i() const { return v; }
  ISECT_INLINE static vint4 load(const std::int32_t* p) { return _mm_load_si128(reinterpret_cast<const __m128i*>(p)); }
  ISECT_INLINE static vint4 step() { return _mm_setr_epi32(0, 1, 2, 3); }
  ISECT_INLINE void store(std::int32_t* p) const { _mm_store_si128(reinterpret_cast<__m128i*>(p), v); }
  ISECT_INLINE void stream(std::int32_t* p) const { _mm_stream_si128(reinterpret_cast<__m128i*>(p), v); }
};

// --- vbool4
ISECT_INLINE vbool4 operator&(vbool4 a, vbool4 b) { return _mm_and_ps(a, b); }
ISECT_INLINE vbool4 operator|(vbool4 a, vbool4 b) { return _mm_or_ps(a, b); }
ISECT_INLINE vbool4 operator^(vbool4 a, vbool4 b) { return _mm_xor_ps(a, b); }
ISECT_INLINE vbool4 operator!(vbool4 a) { return _mm_xor_ps(a, _mm_castsi128_ps(_mm_set1_epi32(-1))); }
ISECT_INLINE std::uint32_t movemask(vbool4 a) { return static_cast<std::uint32_t>(_mm_movemask_ps(a)); }
ISECT_INLINE bool any(vbool4 a) { return _mm_movemask_ps(a) != 0; }
ISECT_INLINE bool all(vbool4 a) { return _mm_movemask_ps(a) == 0xf; }
ISECT_INLINE bool none(vbool4 a) { return _mm_movemask_ps(a) == 0; }
ISECT_INLINE vbool4 select(vbool4 m, vbool4 a, vbool4 b) { return _mm_blendv_ps(b, a, m); }

// --- vfloat4 arithmetic (all correctly rounded IEEE operations)
ISECT_INLINE vfloat4 operator+(vfloat4 a, vfloat4 b) { return _mm_add_ps(a, b); }
ISECT_INLINE vfloat4 operator-(vfloat4 a, vfloat4 b) { return _mm_sub_ps(a, b); }
ISECT_INLINE vfloat4 operator*(vfloat4 a, vfloat4 b) { return _mm_mul_ps(a, b); }
ISECT_INLINE vfloat4 operator/(vfloat4 a, vfloat4 b) { return _mm_div_ps(a, b); }
ISECT_INLINE vfloat4 operator-(vfloat4 a) { return _mm_xor_ps(a, _mm_set1_ps(-0.0f)); }
ISECT_INLINE vfloat4& operator+=(vfloat4& a, vfloat4 b) { return a = a + b; }
ISECT_INLINE vfloat4& operator-=(vfloat4& a, vfloat4 b) { return a = a - b; }
ISECT_INLINE vfloat4& operator*=(vfloat4& a, vfloat4 b) { return a = a * b; }
ISECT_INLINE vbool4 operator<(vfloat4 a, vfloat4 b) { return _mm_cmplt_ps(a, b); }
ISECT_INLINE vbool4 operator<=(vfloat4 a, vfloat4 b) { return _mm_cmple_ps(a, b); }
ISECT_INLINE vbool4 operator>(vfloat4 a, vfloat4 b) { return _mm_cmpgt_ps(a, b); }
ISECT_INLINE vbool4 operator>=(vfloat4 a, vfloat4 b) { return _mm_cmpge_ps(a, b); }
ISECT_INLINE vbool4 operator==(vfloat4 a, vfloat4 b) { return _mm_cmpeq_ps(a, b); }
ISECT_INLINE vbool4 operator!=(vfloat4 a, vfloat4 b) { return _mm_cmpneq_ps(a, b); }
/// a < b ? a : b per lane (second operand when either is NaN).
ISECT_INLINE vfloat4 min(vfloat4 a, vfloat4 b) { return _mm_min_ps(a, b); }
/// a > b ? a : b per lane (second operand when either is NaN).
ISECT_INLINE vfloat4 max(vfloat4 a, vfloat4 b) { return _mm_max_ps(a, b); }
ISECT_INLINE vfloat4 abs(vfloat4 a) { return _mm_andnot_ps(_mm_set1_ps(-0.0f), a); }
ISECT_INLINE vfloat4 sqrt(vfloat4 a) { return _mm_sqrt_ps(a); }
ISECT_INLINE vfloat4 select(vbool4 m, vfloat4 a, vfloat4 b) { return _mm_blendv_ps(b, a, m); }
ISECT_INLINE vbool4 is_finite(vfloat4 a) { return _mm_cmple_ps(abs(a), _mm_set1_ps(3.40282347e+38f)); }
ISECT_INLINE vbool4 is_nan(vfloat4 a) { return _mm_cmpunord_ps(a, a); }
ISECT_INLINE vfloat4 abs_max(vfloat4 a, vfloat4 b) { return max(abs(a), abs(b)); }  // scalar.h
ISECT_INLINE vfloat4 clamp_abs(vfloat4 a, vfloat4 m) { return min(max(a, -m), m); }  // scalar.h
/// flush_subnormal (scalar.h): |a| < 2^-126 → a & sign (four operations).
ISECT_INLINE vfloat4 flush_subnormal(vfloat4 a) {
  const __m128 s = _mm_set1_ps(-0.0f);
  return _mm_blendv_ps(a, _mm_and_ps(a, s), _mm_cmplt_ps(_mm_andnot_ps(s, a), _mm_set1_ps(0x1p-126f)));
}
ISECT_INLINE vfloat4 copysign(vfloat4 b, vfloat4 a) {
  const __m128 s = _mm_set1_ps(-0.0f);
  return _mm_or_ps(_mm_andnot_ps(s, b), _mm_and_ps(s, a));
}
ISECT_INLINE vfloat4 xorsign(vfloat4 b, vfloat4 a) { return _mm_xor_ps(b, _mm_and_ps(_mm_set1_ps(-0.0f), a)); }
ISECT_INLINE vbool4 sign_bit(vfloat4 a) { return _mm_castsi128_ps(_mm_srai_epi32(_mm_castps_si128(a), 31)); }
ISECT_INLINE float extract(vfloat4 a, int i) {
  alignas(16) float t[4];
  _mm_store_ps(t, a);
  return t[i];
}
ISECT_INLINE float reduce_min(vfloat4 a) {
  __m128 m = _mm_min_ps(a, _mm_shuffle_ps(a, a, _MM_SHUFFLE(2, 3, 0, 1)));
  m = _mm_min_ps(m, _mm_shuffle_ps(m, m, _MM_SHUFFLE(1, 0, 3, 2)));
  return _mm_cvtss_f32(m);
}

namespace simd_detail {
/// Rounds the double lanes of r to float, and reports lanes where RN32(r) might differ from the
/// correctly rounded float of the exact value that r approximates (see fmadd).
ISECT_INLINE int fma_suspect(__m128d r) {
  const __m128i bits = _mm_castpd_si128(r);
  const __m128i low = _mm_and_si128(bits, _mm_set1_epi64x(0x1fffffff));
  const __m128i mid = _mm_cmpeq_epi64(low, _mm_set1_epi64x(0x10000000));
  const __m128d mag = _mm_andnot_pd(_mm_set1_pd(-0.0), r);
  const __m128d tiny = _mm_and_pd(_mm_cmplt_pd(mag, _mm_set1_pd(0x1p-126)), _mm_cmpneq_pd(r, _mm_setzero_pd()));
  return _mm_movemask_pd(_mm_or_pd(_mm_castsi128_pd(mid), tiny));
}
}  // namespace simd_detail

/// Correctly rounded a * b + c without an FMA unit.
/// The product of two floats is exact in double (48 significant bits), so r = RN64(a*b + c) has a
/// single rounding. RN64 never moves a value across a float rounding midpoint (midpoints are
/// doubles), so RN32(r) is correct unless r *is* a midpoint (its low 29 bits are 1 followed by
/// zeros) or r lies in the float subnormal range, where midpoints sit elsewhere. Those rare lanes
/// are recomputed with std::fma.
ISECT_INLINE vfloat4 fmadd(vfloat4 a, vfloat4 b, vfloat4 c) {
#if defined(__FMA__)
  return _mm_fmadd_ps(a, b, c);
#else
  const __m128d a0 = _mm_cvtps_pd(a), a1 = _mm_cvtps_pd(_mm_movehl_ps(a, a));
  const __m128d b0 = _mm_cvtps_pd(b), b1 = _mm_cvtps_pd(_mm_movehl_ps(b, b));
  const __m128d c0 = _mm_cvtps_pd(c), c1 = _mm_cvtps_pd(_mm_movehl_ps(c, c));
  const __m128d r0 = _mm_add_pd(_mm_mul_pd(a0, b0), c0);
  const __m128d r1 = _mm_add_pd(_mm_mul_pd(a1, b1), c1);
  if ((simd_detail::fma_suspect(r0) | simd_detail::fma_suspect(r1)) != 0) [[unlikely]] {
    alignas(16) float ta[4], tb[4], tc[4];
    _mm_store_ps(ta, a);
    _mm_store_ps(tb, b);
    _mm_store_ps(tc, c);
    for (int i = 0; i < 4; ++i) ta[i] = std::fma(ta[i], tb[i], tc[i]);
    return _mm_load_ps(ta);
  }
  return _mm_movelh_ps(_mm_cvtpd_ps(r0), _mm_cvtpd_ps(r1));
#endif
}
ISECT_INLINE vfloat4 fmsub(vfloat4 a, vfloat4 b, vfloat4 c) { return fmadd(a, b, -c); }
ISECT_INLINE vfloat4 fnmadd(vfloat4 a, vfloat4 b, vfloat4 c) { return fmadd(-a, b, c); }

ISECT_INLINE vint4 floor_to_int(vfloat4 x) { return _mm_cvttps_epi32(_mm_floor_ps(x)); }
ISECT_INLINE vfloat4 to_float(vint4 i) { return _mm_cvtepi32_ps(i); }
ISECT_INLINE vfloat4 gather(const float* base, __m128i idx) {
  alignas(16) std::int32_t i[4];
  _mm_store_si128(reinterpret_cast<__m128i*>(i), idx);
  return _mm_setr_ps(base[i[0]], base[i[1]], base[i[2]], base[i[3]]);
}

// --- vint4
ISECT_INLINE vint4 operator+(vint4 a, vint4 b) { return _mm_add_epi32(a, b); }
ISECT_INLINE vint4 operator-(vint4 a, vint4 b) { return _mm_sub_epi32(a, b); }
ISECT_INLINE vint4 operator*(vint4 a, vint4 b) { return _mm_mullo_epi32(a, b); }
ISECT_INLINE vint4 operator&(vint4 a, vint4 b) { return _mm_and_si128(a, b); }
ISECT_INLINE vint4 operator|(vint4 a, vint4 b) { return _mm_or_si128(a, b); }
ISECT_INLINE vbool4 operator==(vint4 a, vint4 b) { return _mm_castsi128_ps(_mm_cmpeq_epi32(a, b)); }
ISECT_INLINE vbool4 operator<(vint4 a, vint4 b) { return _mm_castsi128_ps(_mm_cmplt_epi32(a, b)); }
ISECT_INLINE vint4 min(vint4 a, vint4 b) { return _mm_min_epi32(a, b); }
ISECT_INLINE vint4 max(vint4 a, vint4 b) { return _mm_max_epi32(a, b); }
ISECT_INLINE vint4 select(vbool4 m, vint4 a, vint4 b) {
  return _mm_castps_si128(_mm_blendv_ps(_mm_castsi128_ps(b), _mm_castsi128_ps(a), m));
}
ISECT_INLINE std::int32_t extract(vint4 a, int i) {
  alignas(16) std::int32_t t[4];
  _mm_store_si128(reinterpret_cast<__m128i*>(t), a);
  return t[i];
}

}  // namespace isect
