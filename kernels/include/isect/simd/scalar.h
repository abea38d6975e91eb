// isect/simd/scalar.h — K = 1: vfloat<1> is float, vint<1> is int32_t, vbool<1> is bool.
//
// The functions here define the lane semantics that every wider ISA reproduces bit for bit:
//   min(a, b) = a < b ? a : b   and   max(a, b) = a > b ? a : b
// so when either operand is NaN the *second* operand is returned (the x86 minps/maxps rule).
// Kernels rely on that: they put the value that must survive a NaN in the second position.
// The float min/max are the minss/maxss instructions themselves, not the ternary the compiler may
// turn into a compare and blend: under DAZ the instructions return a subnormal operand as zero,
// the blend returns its bits, and the wider widths use minps/maxps.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#include <xmmintrin.h>

#include "isect/platform.h"

namespace isect {

ISECT_INLINE float min(float a, float b) { return _mm_cvtss_f32(_mm_min_ss(_mm_set_ss(a), _mm_set_ss(b))); }
ISECT_INLINE float max(float a, float b) { return _mm_cvtss_f32(_mm_max_ss(_mm_set_ss(a), _mm_set_ss(b))); }
ISECT_INLINE std::int32_t min(std::int32_t a, std::int32_t b) { return a < b ? a : b; }
ISECT_INLINE std::int32_t max(std::int32_t a, std::int32_t b) { return a > b ? a : b; }
ISECT_INLINE float abs(float a) { return std::fabs(a); }
ISECT_INLINE float sqrt(float a) { return std::sqrt(a); }
/// a * b + c with one rounding. With an FMA unit that is one instruction. Without one (the scalar
/// x86-64 build) std::fma is a slow library routine, so the double-precision argument of sse4.h's
/// fmadd is used: the product is exact in double, RN64(a*b + c) is one rounding and RN32 of it is
/// correct except when it is a float rounding midpoint or in the float subnormal range; only
/// those rare cases call std::fma.
ISECT_INLINE float fmadd(float a, float b, float c) {
#if defined(__FMA__)
  return std::fma(a, b, c);
#else
  const double r = static_cast<double>(a) * static_cast<double>(b) + static_cast<double>(c);
  std::uint64_t bits;
  std::memcpy(&bits, &r, sizeof bits);
  const bool midpoint = (bits & 0x1fffffffu) == 0x10000000u;
  const bool tiny = std::fabs(r) < 0x1p-126 && r != 0.0;
  if (midpoint || tiny) [[unlikely]]
    return std::fma(a, b, c);
  return narrow_to_float(r);
#endif
}
/// a * b - c with one rounding.
ISECT_INLINE float fmsub(float a, float b, float c) { return fmadd(a, b, -c); }
/// -(a * b) + c with one rounding.
ISECT_INLINE float fnmadd(float a, float b, float c) { return fmadd(-a, b, c); }
ISECT_INLINE float select(bool m, float a, float b) { return m ? a : b; }
ISECT_INLINE std::int32_t select(bool m, std::int32_t a, std::int32_t b) { return m ? a : b; }
ISECT_INLINE bool select(bool m, bool a, bool b) { return m ? a : b; }
/// True for finite values; false for NaN and ±inf.
ISECT_INLINE bool is_finite(float a) { return std::fabs(a) <= 3.40282347e+38f; }
ISECT_INLINE bool is_nan(float a) { return a != a; }
/// A subnormal or zero a becomes a zero of a's sign; anything else is returned as is (NaN
/// included). The same bits at every width, whatever the FTZ/DAZ mode: the widths below test the
/// exponent field (an integer test) or compare |a| after an exact bit operation.
ISECT_INLINE float flush_subnormal(float a) { return std::fabs(a) < 0x1p-126f ? std::copysign(0.0f, a) : a; }
/// max(|a|, |b|), +0 for two zeros (callers pass no NaN: which operand a NaN gives is unspecified).
ISECT_INLINE float abs_max(float a, float b) { return max(abs(a), abs(b)); }
/// min(max(a, −m), m) for a normal or infinite m > 0: a with its magnitude clamped to m (callers
/// pass no NaN a: its value for NaN is unspecified; so is the sign of a zero result when m is 0,
/// or subnormal under DAZ).
ISECT_INLINE float clamp_abs(float a, float m) { return min(max(a, -m), m); }
/// Sign bit of a moved onto |b| (works on ±0 and NaN like the bit operation it is).
ISECT_INLINE float copysign(float b, float a) { return std::copysign(b, a); }
/// The sign bit of a as a mask (−0 and a NaN with its sign bit set included): one bit operation,
/// unlike a < 0, which is false for −0 and NaN.
ISECT_INLINE bool sign_bit(float a) { return std::signbit(a); }
/// Exclusive-or of the sign of a into b: b * sign(a) without a multiply (and without NaN for a = ±0).
ISECT_INLINE float xorsign(float b, float a) {
  std::uint32_t ub, ua;
  std::memcpy(&ub, &b, 4);
  std::memcpy(&ua, &a, 4);
  ub ^= ua & 0x80000000u;
  std::memcpy(&b, &ub, 4);
  return b;
}
ISECT_INLINE bool any(bool m) { return m; }
ISECT_INLINE bool all(bool m) { return m; }
ISECT_INLINE bool none(bool m) { return !m; }
ISECT_INLINE std::uint32_t movemask(bool m) { return m ? 1u : 0u; }
ISECT_INLINE float extract(float v, int) { return v; }
ISECT_INLINE std::int32_t extract(std::int32_t v, int) { return v; }
ISECT_INLINE float reduce_min(float v) { return v; }
/// floor(x) converted to int32 (x must be within the int32 range).
ISECT_INLINE std::int32_t floor_to_int(float x) { return static_cast<std::int32_t>(std::floor(x)); }
ISECT_INLINE float to_float(std::int32_t i) { return static_cast<float>(i); }
/// base[idx] per lane.
ISECT_INLINE float gather(const float* base, std::int32_t idx) { return base[idx]; }

namespace simd_detail {
ISECT_INLINE float load1(const float* p) { return *p; }
ISECT_INLINE std::int32_t load1(const std::int32_t* p) { return *p; }
}  // namespace simd_detail

}  // namespace isect
