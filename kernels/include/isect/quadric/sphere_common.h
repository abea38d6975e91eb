// isect/quadric/sphere_common.h — what every sphere kernel shares: spheres in registers, the ray
// as the kernels read it, the roots → hit decision, and the one normal and (u, v) formula.
//
// Conventions (primitives.h, docs/quadric.md): a sphere is a surface; a ray meets it at the roots
// t0 ≤ t1 of |o + t·d − c|² = r². Root t0 is sub-index 0 (entering), t1 sub-index 1 (exiting); a
// tangent ray (the kernel's discriminant exactly 0) has one root, reported once as sub 0. The
// closed segment [tnear, tfar] decides which roots are hits: closest reports the smaller one in
// range (a ray starting inside gets t1), all both, count how many. The normal is the unit outward
// normal, whichever side the ray comes from; (u, v) are longitude and polar angle about +z.
//
// A kernel is a class template over the width K with this shape:
//   struct Ray;  static Ray precompute(const RayK<K>&);   Ray has a member `base` (SphereRayBase)
//   static SphereRoots<K> roots(const Ray&, const SphereK<K>&);
// sphere_test() turns the roots into hit masks; sphere_finalize() computes the fields of one root.
#pragma once

#include <glm/vec3.hpp>

#include <cstdint>

#include "isect/box.h"
#include "isect/hit.h"
#include "isect/primitives.h"
#include "isect/ray.h"
#include "isect/simd/simd.h"
#include "isect/simd/vdouble.h"

namespace isect {

/// One sphere broadcast to K lanes, with the power of two that brings its radius near 1:
/// inv_scale = 2^-e and scale = 2^e, e = ilogb(radius) clamped to [−126, 126] (so both are normal
/// floats), and r_scaled = radius·inv_scale ∈ [2^-23, 4), exact. sphere.stable works in these units.
template <int K>
struct SphereK {
  vfloat<K> c[3], r;
  vfloat<K> inv_scale, scale, r_scaled;
};

/// The power of two that brings a radius near 1, as the stable sphere and cylinder kernels use it:
/// e = ilogb(radius) clamped to [−126, 126] (0 for a radius that is not positive and finite), and
/// inv_scale = 2^-e, scale = 2^e, both normal floats. Plain integer code on the float's bits, the same
/// at every width and with no library call (a subnormal radius has ilogb < −126 and clamps to −126).
struct RadiusScale {
  int e;
  float inv_scale, scale;
};

ISECT_INLINE float pow2f(int e) {  // 2^e for e in [−126, 127]
  return __builtin_bit_cast(float, static_cast<std::uint32_t>(e + 127) << 23);
}

ISECT_INLINE RadiusScale radius_scale(float radius) {
  int e = 0;
  if (radius > 0.0f && radius <= kMaxFloat) {
    e = static_cast<int>((__builtin_bit_cast(std::uint32_t, radius) >> 23) & 0xffu) - 127;
    e = e < -126 ? -126 : e > 126 ? 126 : e;
  }
  return RadiusScale{e, pow2f(-e), pow2f(e)};
}

template <int K>
ISECT_INLINE SphereK<K> broadcast_sphere(const Sphere& s) {
  SphereK<K> k;
  for (int a = 0; a < 3; ++a) k.c[a] = vfloat<K>(s.center[a]);
  k.r = vfloat<K>(s.radius);
  const RadiusScale rs = radius_scale(s.radius);
  k.inv_scale = vfloat<K>(rs.inv_scale);
  k.scale = vfloat<K>(rs.scale);
  k.r_scaled = vfloat<K>(s.radius * rs.inv_scale);  // exact: a power of two, result in [2^-23, 4)
  return k;
}

/// The ray as every sphere kernel reads it: canonical direction (ray.h), the segment, validity.
template <int K>
struct SphereRayBase {
  vfloat<K> org[3], dir[3], tnear, tfar;
  vbool<K> valid;
};

template <int K>
ISECT_INLINE SphereRayBase<K> sphere_ray_base(const RayK<K>& r) {
  SphereRayBase<K> b;
  for (int a = 0; a < 3; ++a) {
    b.org[a] = r.org[a];
    b.dir[a] = canonical_dir<K>(r.dir[a]);
  }
  b.tnear = r.tnear;
  b.tfar = r.tfar;
  b.valid = r.valid;
  return b;
}

/// A kernel's roots, before the segment test: `real` where the line meets the sphere and the
/// kernel's arithmetic stayed finite; t0 ≤ t1 there; `tangent` where the discriminant is exactly 0
/// (t0 == t1, one root).
template <int K>
struct SphereRoots {
  vbool<K> real, tangent;
  vfloat<K> t0, t1;
};

/// The roots that are hits: hit0 = t0 ∈ [tnear, tfar], hit1 = t1 ∈ [tnear, tfar] and not tangent.
/// A NaN root fails both comparisons, so no NaN is ever reported.
template <int K>
struct SphereTestResult {
  vbool<K> hit0, hit1;
  vfloat<K> t0, t1;
};

namespace sphere_detail {

/// Double square root lane by lane (correctly rounded, as IEEE requires of every sqrt instruction).
template <int K>
ISECT_INLINE vdouble<K> sqrt_d(const vdouble<K>& x) {
  if constexpr (K == 1) return __builtin_sqrt(x);
#if ISECT_HAS_K4
  else if constexpr (K == 4) {
    using H = typename vdoubleK<4>::H;
    return vdoubleK<4>((H)_mm_sqrt_pd((__m128d)x.lo), (H)_mm_sqrt_pd((__m128d)x.hi));
  }
#endif
#if ISECT_HAS_K8
  else if constexpr (K == 8) {
    using H = typename vdoubleK<8>::H;
    return vdoubleK<8>((H)_mm256_sqrt_pd((__m256d)x.lo), (H)_mm256_sqrt_pd((__m256d)x.hi));
  }
#endif
#if ISECT_HAS_K16
  else if constexpr (K == 16) {
    using H = typename vdoubleK<16>::H;
    return vdoubleK<16>((H)_mm512_sqrt_pd((__m512d)x.lo), (H)_mm512_sqrt_pd((__m512d)x.hi));
  }
#endif
}

/// 2^-e per lane for x ≥ 0 with e = ilogb(x) clamped to [−126, 126] (x = 0 and subnormal x give
/// 2^126): a normal power of two, so x·result is exact and lies in [1, 4) for normal x ≤ 2^127.
/// Read from the exponent bits in place (the same four integer operations at every width): the
/// exponent field E·2^23 clamped to [2^23, 253·2^23], and the result's bits 254·2^23 − that, which
/// is the float 2^(127 − E). x's sign bit is not read (x ≥ 0; a NaN x gives 2^-126).
template <int K>
ISECT_INLINE vfloat<K> inv_pow2_floor(vfloat<K> x) {
  constexpr std::int32_t kExp = 0x7f800000, kLo = 1 << 23, kHi = 253 << 23, kBias2 = 254 << 23;
  if constexpr (K == 1) {
    std::int32_t b;
    __builtin_memcpy(&b, &x, 4);
    std::int32_t e = b & kExp;
    e = e < kLo ? kLo : e > kHi ? kHi : e;
    const std::int32_t r = kBias2 - e;
    float f;
    __builtin_memcpy(&f, &r, 4);
    return f;
  }
#if ISECT_HAS_K4
  else if constexpr (K == 4) {
    __m128i e = _mm_and_si128(_mm_castps_si128(x.v), _mm_set1_epi32(kExp));
    e = _mm_min_epi32(_mm_max_epi32(e, _mm_set1_epi32(kLo)), _mm_set1_epi32(kHi));
    return vfloat4(_mm_castsi128_ps(_mm_sub_epi32(_mm_set1_epi32(kBias2), e)));
  }
#endif
#if ISECT_HAS_K8
  else if constexpr (K == 8) {
    __m256i e = _mm256_and_si256(_mm256_castps_si256(x.v), _mm256_set1_epi32(kExp));
    e = _mm256_min_epi32(_mm256_max_epi32(e, _mm256_set1_epi32(kLo)), _mm256_set1_epi32(kHi));
    return vfloat8(_mm256_castsi256_ps(_mm256_sub_epi32(_mm256_set1_epi32(kBias2), e)));
  }
#endif
#if ISECT_HAS_K16
  else if constexpr (K == 16) {
    __m512i e = _mm512_and_si512(_mm512_castps_si512(x.v), _mm512_set1_epi32(kExp));
    e = _mm512_min_epi32(_mm512_max_epi32(e, _mm512_set1_epi32(kLo)), _mm512_set1_epi32(kHi));
    return vfloat16(_mm512_castsi512_ps(_mm512_sub_epi32(_mm512_set1_epi32(kBias2), e)));
  }
#endif
}

inline constexpr float kPi = 0x1.921fb6p+1f;          // RN(π)
inline constexpr float kHalfPi = 0x1.921fb6p+0f;      // RN(π/2)
inline constexpr float kInvPi = 0x1.45f306p-2f;       // RN(1/π)
inline constexpr float kInvTwoPi = 0x1.45f306p-3f;    // RN(1/(2π))

/// atan(x) for x ∈ [0, 1]: x·P(x²), P the degree-10 interpolant of atan(√s)/√s at the Chebyshev
/// nodes of s ∈ [0, 1], coefficients rounded to float. Evaluated by Horner's rule with plain
/// products and sums (no FMA), so every width gives the same bits. Absolute error below 1e-7
/// (about 1.3 ulp at x = 1), checked against std::atan in tests/sphere_kernels_test.cpp.
template <int K>
ISECT_INLINE vfloat<K> atan_unit(vfloat<K> x) {
  using F = vfloat<K>;
  constexpr float c[11] = {0x1p+0f,           -0x1.55554ep-2f,   0x1.999748p-3f,  -0x1.246cdcp-3f,
                           0x1.c4a3bcp-4f,    -0x1.67d5dcp-4f,   0x1.11d442p-4f,  -0x1.67dc8ep-5f,
                           0x1.67058ep-6f,    -0x1.ccc31p-8f,    0x1.153ed6p-10f};
  const F s = x * x;
  F p(c[10]);
  for (int i = 9; i >= 0; --i) p = p * s + F(c[i]);
  return x * p;
}

/// atan2(y, x) in (−π, π] from atan_unit: the ratio min/max of the magnitudes, then the octant
/// reflections. atan2(±0, ±0) is 0; the sign of y picks the half plane (y = −0 gives −π for x < 0).
template <int K>
ISECT_INLINE vfloat<K> atan2_approx(vfloat<K> y, vfloat<K> x) {
  using F = vfloat<K>;
  const F ax = abs(x), ay = abs(y), zero(0.0f);
  const F hi = max(ax, ay), lo = min(ax, ay);
  const F ratio = select(hi > zero, lo / hi, zero);
  F a = atan_unit<K>(ratio);
  a = select(ay > ax, F(kHalfPi) - a, a);
  a = select(x < zero, F(kPi) - a, a);
  return copysign(a, y);
}

}  // namespace sphere_detail

/// Roots → hits for the ray's segment.
template <int K>
ISECT_INLINE SphereTestResult<K> sphere_hits(const SphereRayBase<K>& r, const SphereRoots<K>& q) {
  SphereTestResult<K> h;
  const vbool<K> live = r.valid & q.real;
  h.hit0 = live & (q.t0 >= r.tnear) & (q.t0 <= r.tfar);
  h.hit1 = live & !q.tangent & (q.t1 >= r.tnear) & (q.t1 <= r.tfar);
  h.t0 = q.t0;
  h.t1 = q.t1;
  return h;
}

/// The first root in [tnear, tfar]: the hit and t of sphere_hits' "hit0, else hit1" (`first`: it
/// is t0), from three comparisons instead of four, with the same result on every lane. Where
/// valid and real: if t0 ≥ tnear, t0 is the hit when t0 ≤ tfar, and otherwise t1 ≥ t0 > tfar is
/// outside too; if t0 < tnear or t0 is NaN (sphere.double's mark for a root outside the segment),
/// t1 is tested, and on a tangent ray t1 = t0 fails as t0 did, as !tangent makes hit1 fail. Only
/// the contract of SphereRoots is used (t0 ≤ t1 where both are numbers, tangent ⇒ t1 = t0).
template <int K>
struct SphereNearest {
  vbool<K> hit, first;
  vfloat<K> t;
};
template <int K>
ISECT_INLINE SphereNearest<K> sphere_nearest(const SphereRayBase<K>& r, const SphereRoots<K>& q) {
  SphereNearest<K> n;
  n.first = q.t0 >= r.tnear;
  n.t = select(n.first, q.t0, q.t1);
  n.hit = (r.valid & q.real) & (n.t >= r.tnear) & (n.t <= r.tfar);
  return n;
}

/// A kernel's roots and hit masks for K rays against one sphere.
template <class Policy, int K>
ISECT_INLINE SphereTestResult<K> sphere_test(const typename Policy::template Kernel<K>::Ray& r, const SphereK<K>& s) {
  using Kernel = typename Policy::template Kernel<K>;
  return sphere_hits<K>(r.base, Kernel::roots(r, s));
}

/// Fields of one root: the unit outward normal and (u, v).
template <int K>
struct SphereFinal {
  vfloat<K> ng[3];
  vfloat<K> u, v;
};

/// The normal every sphere variant reports at its t: w = (o − c) + t·d in double from the float
/// inputs and the reported float t (no rounding beyond double's), then w/|w| rounded to float per
/// component. It is the unit outward normal (p − c)/r of the point the reported t denotes, as exact
/// as that t allows; it does not read r, so it stays unit length when t is off the surface. w = 0
/// exactly (only a sphere far smaller than t's rounding, traced through its centre) gives +z.
template <int K>
ISECT_INLINE void sphere_normal(const SphereRayBase<K>& r, const SphereK<K>& s, vfloat<K> t, vfloat<K> (&ng)[3]) {
  using D = vdouble<K>;
  const D td = to_double<K>(t);
  D w[3];
  for (int a = 0; a < 3; ++a) w[a] = (to_double<K>(r.org[a]) - to_double<K>(s.c[a])) + td * to_double<K>(r.dir[a]);
  const D len2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
  const vbool<K> zero_w = len2 == D(0.0);
  const D len = sphere_detail::sqrt_d<K>(select(zero_w, D(1.0), len2));
  for (int a = 0; a < 3; ++a) ng[a] = select(zero_w, vfloat<K>(a == 2 ? 1.0f : 0.0f), to_float<K>(w[a] / len));
}

/// (u, v) of a unit normal n, identical at every width: u = φ/(2π) ∈ [0, 1) with φ = atan2(n.y,
/// n.x) the longitude about +z (u = 0 on the +x meridian, increasing towards +y), v = θ/π ∈ [0, 1]
/// with θ = atan2(√(n.x² + n.y²), n.z) the polar angle from +z (v = 0 at the +z pole). atan2 is the
/// float polynomial of sphere_detail; u within about 2^-24 absolute of the exact function of n.
template <int K>
ISECT_INLINE void sphere_uv(const vfloat<K> (&n)[3], vfloat<K>& u, vfloat<K>& v) {
  using F = vfloat<K>;
  const F zero(0.0f), one(1.0f);
  F uu = sphere_detail::atan2_approx<K>(n[1], n[0]) * F(sphere_detail::kInvTwoPi);
  uu = select(uu < zero, uu + one, uu);
  u = select(uu < one, uu, zero);  // a tiny negative angle can round to exactly 1 after the + 1
  const F rho = sqrt(n[0] * n[0] + n[1] * n[1]);
  const F vv = sphere_detail::atan2_approx<K>(rho, n[2]) * F(sphere_detail::kInvPi);
  v = min(max(vv, zero), one);
}

/// The requested fields of the root t.
template <int K>
ISECT_INLINE SphereFinal<K> sphere_finalize(const SphereRayBase<K>& r, const SphereK<K>& s, vfloat<K> t, Fields fields) {
  SphereFinal<K> f;
  if (fields & (kFieldNormal | kFieldUV)) sphere_normal<K>(r, s, t, f.ng);
  if (fields & kFieldUV) sphere_uv<K>(f.ng, f.u, f.v);
  return f;
}

}  // namespace isect
