// isect/simd/avx512.h — K = 16 on AVX-512 F/VL/DQ/BW: vfloat16, vint16, vbool16 (mask registers).
#pragma once

#include <immintrin.h>

#include <cstdint>

#include "isect/platform.h"

namespace isect {

struct vbool16 {
  __mmask16 v;
  vbool16() = default;
  ISECT_INLINE vbool16(__mmask16 x) : v(x) {}
  ISECT_INLINE explicit vbool16(bool b) : v(b ? 0xffff : 0) {}
  ISECT_INLINE operator __mmask16() const { return v; }
};

struct vfloat16 {
  __m512 v;
  vfloat16() = default;
  ISECT_INLINE vfloat16(__m512 x) : v(x) {}
  ISECT_INLINE vfloat16(float x) : v(_mm512_set1_ps(x)) {}
  ISECT_INLINE operator __m512() const { return v; }
  ISECT_INLINE static vfloat16 load(const float* p) { return _mm512_load_ps(p); }
  ISECT_INLINE static vfloat16 loadu(const float* p) { return _mm512_loadu_ps(p); }
  ISECT_INLINE void store(float* p) const { _mm512_store_ps(p, v); }
  ISECT_INLINE void stream(float* p) const { _mm512_stream_ps(p, v); }
};

struct vint16 {
  __m512i v;
  vint16() = default;
  ISECT_INLINE vint16(__m512i x) : v(x) {}
  ISECT_INLINE vint16(std::int32_t x) : v(_mm512_set1_epi32(x)) {}
  ISECT_INLINE operator __m512i() const { return v; }
  ISECT_INLINE static vint16 load(const std::int32_t* p) { return _mm512_load_si512(p); }
  ISECT_INLINE static vint16 step() { return _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15); }
  ISECT_INLINE void store(std::int32_t* p) const { _mm512_store_si512(p, v); }
  ISECT_INLINE void stream(std::int32_t* p) const { _mm512_stream_si512(reinterpret_cast<__m512i*>(p), v); }
};

// Mask logic as plain integer operations on __mmask16, not the _k*_mask16 intrinsics: those pin
// every & and | to a k-register instruction, while on plain integers GCC folds a mask into the
// compare that produces the other operand (vcmpps k{m}) or into the masked blend that consumes it.
// The same bits, and fewer instructions in every loop with long mask chains (docs/performance.md).
ISECT_INLINE vbool16 operator&(vbool16 a, vbool16 b) { return static_cast<__mmask16>(a.v & b.v); }
ISECT_INLINE vbool16 operator|(vbool16 a, vbool16 b) { return static_cast<__mmask16>(a.v | b.v); }
ISECT_INLINE vbool16 operator^(vbool16 a, vbool16 b) { return static_cast<__mmask16>(a.v ^ b.v); }
ISECT_INLINE vbool16 operator!(vbool16 a) { return static_cast<__mmask16>(~a.v); }
ISECT_INLINE std::uint32_t movemask(vbool16 a) { return static_cast<std::uint32_t>(a.v); }
ISECT_INLINE bool any(vbool16 a) { return a.v != 0; }
ISECT_INLINE bool all(vbool16 a) { return a.v == 0xffff; }
ISECT_INLINE bool none(vbool16 a) { return a.v == 0; }
ISECT_INLINE vbool16 select(vbool16 m, vbool16 a, vbool16 b) { return static_cast<__mmask16>((m.v & a.v) | (~m.v & b.v)); }

ISECT_INLINE vfloat16 operator+(vfloat16 a, vfloat16 b) { return _mm512_add_ps(a, b); }
ISECT_INLINE vfloat16 operator-(vfloat16 a, vfloat16 b) { return _mm512_sub_ps(a, b); }
ISECT_INLINE vfloat16 operator*(vfloat16 a, vfloat16 b) { return _mm512_mul_ps(a, b); }
ISECT_INLINE vfloat16 operator/(vfloat16 a, vfloat16 b) { return _mm512_div_ps(a, b); }
ISECT_INLINE vfloat16 operator-(vfloat16 a) {
  return _mm512_castsi512_ps(_mm512_xor_si512(_mm512_castps_si512(a), _mm512_set1_epi32(static_cast<int>(0x80000000u))));
}
ISECT_INLINE vfloat16& operator+=(vfloat16& a, vfloat16 b) { return a = a + b; }
ISECT_INLINE vfloat16& operator-=(vfloat16& a, vfloat16 b) { return a = a - b; }
ISECT_INLINE vfloat16& operator*=(vfloat16& a, vfloat16 b) { return a = a * b; }
ISECT_INLINE vbool16 operator<(vfloat16 a, vfloat16 b) { return _mm512_cmp_ps_mask(a, b, _CMP_LT_OQ); }
ISECT_INLINE vbool16 operator<=(vfloat16 a, vfloat16 b) { return _mm512_cmp_ps_mask(a, b, _CMP_LE_OQ); }
ISECT_INLINE vbool16 operator>(vfloat16 a, vfloat16 b) { return _mm512_cmp_ps_mask(a, b, _CMP_GT_OQ); }
ISECT_INLINE vbool16 operator>=(vfloat16 a, vfloat16 b) { return _mm512_cmp_ps_mask(a, b, _CMP_GE_OQ); }
ISECT_INLINE vbool16 operator==(vfloat16 a, vfloat16 b) { return _mm512_cmp_ps_mask(a, b, _CMP_EQ_OQ); }
ISECT_INLINE vbool16 operator!=(vfloat16 a, vfloat16 b) { return _mm512_cmp_ps_mask(a, b, _CMP_NEQ_UQ); }
ISECT_INLINE vfloat16 min(vfloat16 a, vfloat16 b) { return _mm512_min_ps(a, b); }
ISECT_INLINE vfloat16 max(vfloat16 a, vfloat16 b) { return _mm512_max_ps(a, b); }
ISECT_INLINE vfloat16 abs(vfloat16 a) { return _mm512_abs_ps(a); }
ISECT_INLINE vfloat16 sqrt(vfloat16 a) { return _mm512_sqrt_ps(a); }
ISECT_INLINE vfloat16 select(vbool16 m, vfloat16 a, vfloat16 b) { return _mm512_mask_blend_ps(m, b, a); }
ISECT_INLINE vbool16 is_finite(vfloat16 a) { return _mm512_cmp_ps_mask(abs(a), _mm512_set1_ps(3.40282347e+38f), _CMP_LE_OQ); }
ISECT_INLINE vbool16 is_nan(vfloat16 a) { return _mm512_cmp_ps_mask(a, a, _CMP_UNORD_Q); }
/// max(|a|, |b|) in one operation (VRANGEPS: larger magnitude, sign cleared); scalar.h.
ISECT_INLINE vfloat16 abs_max(vfloat16 a, vfloat16 b) { return _mm512_range_ps(a, b, 0x0b); }
/// clamp_abs (scalar.h) in one operation: VRANGEPS, smaller magnitude, sign of a.
ISECT_INLINE vfloat16 clamp_abs(vfloat16 a, vfloat16 m) { return _mm512_range_ps(a, m, 0x02); }
/// flush_subnormal (scalar.h) in two operations: lanes whose exponent field is 0 (zeros and
/// subnormals) keep only their sign bit.
ISECT_INLINE vfloat16 flush_subnormal(vfloat16 a) {
  const __m512i x = _mm512_castps_si512(a);
  const __mmask16 tiny = _mm512_testn_epi32_mask(x, _mm512_set1_epi32(0x7f800000));
  return _mm512_castsi512_ps(_mm512_mask_and_epi32(x, tiny, x, _mm512_set1_epi32(static_cast<int>(0x80000000u))));
}
ISECT_INLINE vfloat16 copysign(vfloat16 b, vfloat16 a) {
  const __m512i s = _mm512_set1_epi32(static_cast<int>(0x80000000u));
  // (s & a) | (~s & b)
  return _mm512_castsi512_ps(_mm512_ternarylogic_epi32(s, _mm512_castps_si512(a), _mm512_castps_si512(b), 0xca));
}
ISECT_INLINE vfloat16 xorsign(vfloat16 b, vfloat16 a) {
  const __m512i s = _mm512_set1_epi32(static_cast<int>(0x80000000u));
  return _mm512_castsi512_ps(_mm512_xor_si512(_mm512_castps_si512(b), _mm512_and_si512(s, _mm512_castps_si512(a))));
}
ISECT_INLINE vbool16 sign_bit(vfloat16 a) { return _mm512_movepi32_mask(_mm512_castps_si512(a)); }
ISECT_INLINE vfloat16 fmadd(vfloat16 a, vfloat16 b, vfloat16 c) { return _mm512_fmadd_ps(a, b, c); }
ISECT_INLINE vfloat16 fmsub(vfloat16 a, vfloat16 b, vfloat16 c) { return _mm512_fmsub_ps(a, b, c); }
ISECT_INLINE vfloat16 fnmadd(vfloat16 a, vfloat16 b, vfloat16 c) { return _mm512_fnmadd_ps(a, b, c); }
ISECT_INLINE float extract(vfloat16 a, int i) {
  alignas(64) float t[16];
  _mm512_store_ps(t, a);
  return t[i];
}
ISECT_INLINE float reduce_min(vfloat16 a) {
  // A fixed tree of minps (not _mm512_reduce_min_ps) so the NaN rule matches the narrower widths.
  __m256 m8 = _mm256_min_ps(_mm512_castps512_ps256(a), _mm512_extractf32x8_ps(a, 1));
  __m128 m = _mm_min_ps(_mm256_castps256_ps128(m8), _mm256_extractf128_ps(m8, 1));
  m = _mm_min_ps(m, _mm_shuffle_ps(m, m, _MM_SHUFFLE(2, 3, 0, 1)));
  m = _mm_min_ps(m, _mm_shuffle_ps(m, m, _MM_SHUFFLE(1, 0, 3, 2)));
  return _mm_cvtss_f32(m);
}

ISECT_INLINE vint16 floor_to_int(vfloat16 x) {
  return _mm512_cvttps_epi32(_mm512_roundscale_ps(x, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC));
}
ISECT_INLINE vfloat16 to_float(vint16 i) { return _mm512_cvtepi32_ps(i); }
ISECT_INLINE vfloat16 gather(const float* base, vint16 idx) { return _mm512_i32gather_ps(idx, base, 4); }

ISECT_INLINE vint16 operator+(vint16 a, vint16 b) { return _mm512_add_epi32(a, b); }
ISECT_INLINE vint16 operator-(vint16 a, vint16 b) { return _mm512_sub_epi32(a, b); }
ISECT_INLINE vint16 operator*(vint16 a, vint16 b) { return _mm512_mullo_epi32(a, b); }
ISECT_INLINE vint16 operator&(vint16 a, vint16 b) { return _mm512_and_si512(a, b); }
ISECT_INLINE vint16 operator|(vint16 a, vint16 b) { return _mm512_or_si512(a, b); }
ISECT_INLINE vbool16 operator==(vint16 a, vint16 b) { return _mm512_cmpeq_epi32_mask(a, b); }
ISECT_INLINE vbool16 operator<(vint16 a, vint16 b) { return _mm512_cmplt_epi32_mask(a, b); }
ISECT_INLINE vint16 min(vint16 a, vint16 b) { return _mm512_min_epi32(a, b); }
ISECT_INLINE vint16 max(vint16 a, vint16 b) { return _mm512_max_epi32(a, b); }
ISECT_INLINE vint16 select(vbool16 m, vint16 a, vint16 b) { return _mm512_mask_blend_epi32(m, b, a); }
ISECT_INLINE std::int32_t extract(vint16 a, int i) {
  alignas(64) std::int32_t t[16];
  _mm512_store_si512(t, a);
  return t[i];
}

}  // namespace isect
