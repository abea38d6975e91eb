// isect/simd/avx2.h — K = 8 on AVX2 + FMA: vfloat8, vint8, vbool8 (same lane semantics as scalar.h).
#pragma once

#include <immintrin.h>

#include <cstdint>

#include "isect/platform.h"

namespace isect {

struct vbool8 {
  __m256 v;
  vbool8() = default;
  ISECT_INLINE vbool8(__m256 x) : v(x) {}
  ISECT_INLINE explicit vbool8(bool b) : v(_mm256_castsi256_ps(_mm256_set1_epi32(b ? -1 : 0))) {}
  ISECT_INLINE operator __m256() const { return v; }
};

struct vfloat8 {
  __m256 v;
  vfloat8() = default;
  ISECT_INLINE vfloat8(__m256 x) : v(x) {}
  ISECT_INLINE vfloat8(float x) : v(_mm256_set1_ps(x)) {}
  ISECT_INLINE operator __m256() const { return v; }
  ISECT_INLINE static vfloat8 load(const float* p) { return _mm256_load_ps(p); }
  ISECT_INLINE static vfloat8 loadu(const float* p) { return _mm256_loadu_ps(p); }
  ISECT_INLINE void store(float* p) const { _mm256_store_ps(p, v); }
  ISECT_INLINE void stream(float* p) const { _mm256_stream_ps(p, v); }
};

struct vint8 {
  __m256i v;
  vint8() = default;
  ISECT_INLINE vint8(__m256i x) : v(x) {}
  ISECT_INLINE vint8(std::int32_t x) : v(_mm256_set1_epi32(x)) {}
  ISECT_INLINE operator __m256i() const { return v; }
  ISECT_INLINE static vint8 load(const std::int32_t* p) { return _mm256_load_si256(reinterpret_cast<const __m256i*>(p)); }
  ISECT_INLINE static vint8 step() { return _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7); }
  ISECT_INLINE void store(std::int32_t* p) const { _mm256_store_si256(reinterpret_cast<__m256i*>(p), v); }
  ISECT_INLINE void stream(std::int32_t* p) const { _mm256_stream_si256(reinterpret_cast<__m256i*>(p), v); }
};

ISECT_INLINE vbool8 operator&(vbool8 a, vbool8 b) { return _mm256_and_ps(a, b); }
ISECT_INLINE vbool8 operator|(vbool8 a, vbool8 b) { return _mm256_or_ps(a, b); }
ISECT_INLINE vbool8 operator^(vbool8 a, vbool8 b) { return _mm256_xor_ps(a, b); }
ISECT_INLINE vbool8 operator!(vbool8 a) { return _mm256_xor_ps(a, _mm256_castsi256_ps(_mm256_set1_epi32(-1))); }
ISECT_INLINE std::uint32_t movemask(vbool8 a) { return static_cast<std::uint32_t>(_mm256_movemask_ps(a)); }
ISECT_INLINE bool any(vbool8 a) { return _mm256_movemask_ps(a) != 0; }
ISECT_INLINE bool all(vbool8 a) { return _mm256_movemask_ps(a) == 0xff; }
ISECT_INLINE bool none(vbool8 a) { return _mm256_movemask_ps(a) == 0; }
ISECT_INLINE vbool8 select(vbool8 m, vbool8 a, vbool8 b) { return _mm256_blendv_ps(b, a, m); }

ISECT_INLINE vfloat8 operator+(vfloat8 a, vfloat8 b) { return _mm256_add_ps(a, b); }
ISECT_INLINE vfloat8 operator-(vfloat8 a, vfloat8 b) { return _mm256_sub_ps(a, b); }
ISECT_INLINE vfloat8 operator*(vfloat8 a, vfloat8 b) { return _mm256_mul_ps(a, b); }
ISECT_INLINE vfloat8 operator/(vfloat8 a, vfloat8 b) { return _mm256_div_ps(a, b); }
ISECT_INLINE vfloat8 operator-(vfloat8 a) { return _mm256_xor_ps(a, _mm256_set1_ps(-0.0f)); }
ISECT_INLINE vfloat8& operator+=(vfloat8& a, vfloat8 b) { return a = a + b; }
ISECT_INLINE vfloat8& operator-=(vfloat8& a, vfloat8 b) { return a = a - b; }
ISECT_INLINE vfloat8& operator*=(vfloat8& a, vfloat8 b) { return a = a * b; }
ISECT_INLINE vbool8 operator<(vfloat8 a, vfloat8 b) { return _mm256_cmp_ps(a, b, _CMP_LT_OQ); }
ISECT_INLINE vbool8 operator<=(vfloat8 a, vfloat8 b) { return _mm256_cmp_ps(a, b, _CMP_LE_OQ); }
ISECT_INLINE vbool8 operator>(vfloat8 a, vfloat8 b) { return _mm256_cmp_ps(a, b, _CMP_GT_OQ); }
ISECT_INLINE vbool8 operator>=(vfloat8 a, vfloat8 b) { return _mm256_cmp_ps(a, b, _CMP_GE_OQ); }
ISECT_INLINE vbool8 operator==(vfloat8 a, vfloat8 b) { return _mm256_cmp_ps(a, b, _CMP_EQ_OQ); }
ISECT_INLINE vbool8 operator!=(vfloat8 a, vfloat8 b) { return _mm256_cmp_ps(a, b, _CMP_NEQ_UQ); }
ISECT_INLINE vfloat8 min(vfloat8 a, vfloat8 b) { return _mm256_min_ps(a, b); }
ISECT_INLINE vfloat8 max(vfloat8 a, vfloat8 b) { return _mm256_max_ps(a, b); }
ISECT_INLINE vfloat8 abs(vfloat8 a) { return _mm256_andnot_ps(_mm256_set1_ps(-0.0f), a); }
ISECT_INLINE vfloat8 sqrt(vfloat8 a) { return _mm256_sqrt_ps(a); }
ISECT_INLINE vfloat8 select(vbool8 m, vfloat8 a, vfloat8 b) { return _mm256_blendv_ps(b, a, m); }
ISECT_INLINE vbool8 is_finite(vfloat8 a) { return _mm256_cmp_ps(abs(a), _mm256_set1_ps(3.40282347e+38f), _CMP_LE_OQ); }
ISECT_INLINE vbool8 is_nan(vfloat8 a) { return _mm256_cmp_ps(a, a, _CMP_UNORD_Q); }
ISECT_INLINE vfloat8 abs_max(vfloat8 a, vfloat8 b) { return max(abs(a), abs(b)); }  // scalar.h
ISECT_INLINE vfloat8 clamp_abs(vfloat8 a, vfloat8 m) { return min(max(a, -m), m); }  // scalar.h
/// flush_subnormal (scalar.h): |a| < 2^-126 → a & sign (four operations).
ISECT_INLINE vfloat8 flush_subnormal(vfloat8 a) {
  const __m256 s = _mm256_set1_ps(-0.0f);
  return _mm256_blendv_ps(a, _mm256_and_ps(a, s), _mm256_cmp_ps(_mm256_andnot_ps(s, a), _mm256_set1_ps(0x1p-126f), _CMP_LT_OQ));
}
ISECT_INLINE vfloat8 copysign(vfloat8 b, vfloat8 a) {
  const __m256 s = _mm256_set1_ps(-0.0f);
  return _mm256_or_ps(_mm256_andnot_ps(s, b), _mm256_and_ps(s, a));
}
ISECT_INLINE vfloat8 xorsign(vfloat8 b, vfloat8 a) { return _mm256_xor_ps(b, _mm256_and_ps(_mm256_set1_ps(-0.0f), a)); }
ISECT_INLINE vbool8 sign_bit(vfloat8 a) { return _mm256_castsi256_ps(_mm256_srai_epi32(_mm256_castps_si256(a), 31)); }
ISECT_INLINE vfloat8 fmadd(vfloat8 a, vfloat8 b, vfloat8 c) { return _mm256_fmadd_ps(a, b, c); }
ISECT_INLINE vfloat8 fmsub(vfloat8 a, vfloat8 b, vfloat8 c) { return _mm256_fmsub_ps(a, b, c); }
ISECT_INLINE vfloat8 fnmadd(vfloat8 a, vfloat8 b, vfloat8 c) { return _mm256_fnmadd_ps(a, b, c); }
ISECT_INLINE float extract(vfloat8 a, int i) {
  alignas(32) float t[8];
  _mm256_store_ps(t, a);
  return t[i];
}
ISECT_INLINE float reduce_min(vfloat8 a) {
  __m128 m = _mm_min_ps(_mm256_castps256_ps128(a), _mm256_extractf128_ps(a, 1));
  m = _mm_min_ps(m, _mm_shuffle_ps(m, m, _MM_SHUFFLE(2, 3, 0, 1)));
  m = _mm_min_ps(m, _mm_shuffle_ps(m, m, _MM_SHUFFLE(1, 0, 3, 2)));
  return _mm_cvtss_f32(m);
}

ISECT_INLINE vint8 floor_to_int(vfloat8 x) { return _mm256_cvttps_epi32(_mm256_floor_ps(x)); }
ISECT_INLINE vfloat8 to_float(vint8 i) { return _mm256_cvtepi32_ps(i); }
ISECT_INLINE vfloat8 gather(const float* base, vint8 idx) { return _mm256_i32gather_ps(base, idx, 4); }

ISECT_INLINE vint8 operator+(vint8 a, vint8 b) { return _mm256_add_epi32(a, b); }
ISECT_INLINE vint8 operator-(vint8 a, vint8 b) { return _mm256_sub_epi32(a, b); }
ISECT_INLINE vint8 operator*(vint8 a, vint8 b) { return _mm256_mullo_epi32(a, b); }
ISECT_INLINE vint8 operator&(vint8 a, vint8 b) { return _mm256_and_si256(a, b); }
ISECT_INLINE vint8 operator|(vint8 a, vint8 b) { return _mm256_or_si256(a, b); }
ISECT_INLINE vbool8 operator==(vint8 a, vint8 b) { return _mm256_castsi256_ps(_mm256_cmpeq_epi32(a, b)); }
ISECT_INLINE vbool8 operator<(vint8 a, vint8 b) { return _mm256_castsi256_ps(_mm256_cmpgt_epi32(b, a)); }
ISECT_INLINE vint8 min(vint8 a, vint8 b) { return _mm256_min_epi32(a, b); }
ISECT_INLINE vint8 max(vint8 a, vint8 b) { return _mm256_max_epi32(a, b); }
ISECT_INLINE vint8 select(vbool8 m, vint8 a, vint8 b) {
  return _mm256_castps_si256(_mm256_blendv_ps(_mm256_castsi256_ps(b), _mm256_castsi256_ps(a), m));
}
ISECT_INLINE std::int32_t extract(vint8 a, int i) {
  alignas(32) std::int32_t t[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(t), a);
  return t[i];
}

}  // namespace isect
