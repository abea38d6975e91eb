// isect/quadric/sphere_naive.h — `sphere.naive`: the textbook quadratic formula in float
// (SphereNaive).
//
// Algorithm. Substituting the ray o + t·d into |p − c|² = r² gives a·t² + b·t + c' = 0 with
// f = o − c, a = d·d, b = 2·(f·d), c' = f·f − r²; the discriminant is Δ = b² − 4·a·c' and the
// roots are t = (−b ∓ √Δ) / (2a) (any graphics text, e.g. Shirley & Marschner, "Fundamentals of
// Computer Graphics", ch. 4.4). Kept as the baseline the stable variant is measured against.
//
// Conventions: quadric/sphere_common.h (t0 ≤ t1 are subs 0 and 1, tangent = one root, unit
// outward normal by the shared formula, (u, v) longitude / polar angle about +z). Boundary: the
// rounded roots are compared with the closed [tnear, tfar]; Δ exactly 0 is a tangent hit; rounding
// can turn a near-tangent ray either way (no promise).
// NaN/inf: invalid rays miss (RayK::valid). A lane misses when a < 2^-126 (a zero direction, or one
// so short that d·d underflows) or when a, b, c' or Δ is not finite (|f|·|d| or |f|² beyond the float
// range, about 1.8e19); a NaN root fails the segment test, so no NaN is reported.
// Error: none promised. b² and 4ac cancel as the origin moves away (c' ≈ |f|² is rounded to
// ulp(|f|²), which swamps r² once |f| ≫ r), and −b + √Δ cancels for the root nearer the origin;
// tests/sphere_kernels_test.cpp measures the degradation against a double computation and
// docs/quadric.md explains it. Identical bits at every width (plain IEEE operations, no FMA).
#pragma once

#include "isect/quadric/sphere_common.h"

namespace isect {

namespace sphere_detail {

/// The textbook roots of |f + t·d|² = r2 (r2 the squared radius), in float. Shared with
/// ellipsoid.fast, which calls it in the ellipsoid's unit-sphere frame (r2 = 1).
template <int K>
ISECT_INLINE SphereRoots<K> naive_roots(const vfloat<K> (&f)[3], const vfloat<K> (&d)[3], vfloat<K> r2) {
  using F = vfloat<K>;
  using B = vbool<K>;
  const F a = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  const F b = F(2.0f) * (f[0] * d[0] + f[1] * d[1] + f[2] * d[2]);
  const F c = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]) - r2;
  const F disc = b * b - F(4.0f) * a * c;
  SphereRoots<K> q;
  // Masks as named values: with K = 1 they are bools, and & on calls reads like a mistaken &&.
  const B fa = is_finite(a), fb = is_finite(b), fc = is_finite(c), fd = is_finite(disc);
  q.real = (a >= F(kMinNormal)) & fa & fb & fc & fd & (disc >= F(0.0f));
  const F root = sqrt(max(disc, F(0.0f)));
  const F two_a = F(2.0f) * a;
  q.t0 = (-b - root) / two_a;
  q.t1 = (-b + root) / two_a;
  q.tangent = disc == F(0.0f);
  return q;
}

}  // namespace sphere_detail

template <int K>
struct SphereNaiveKernel {
  using F = vfloat<K>;
  using B = vbool<K>;
  struct Ray {
    SphereRayBase<K> base;
  };

  static ISECT_INLINE Ray precompute(const RayK<K>& r) { return Ray{sphere_ray_base<K>(r)}; }

  static ISECT_INLINE SphereRoots<K> roots(const Ray& ray, const SphereK<K>& s) {
    const SphereRayBase<K>& r = ray.base;
    const F f[3] = {r.org[0] - s.c[0], r.org[1] - s.c[1], r.org[2] - s.c[2]};
    return sphere_detail::naive_roots<K>(f, r.dir, s.r * s.r);
  }
};

/// Policy: `sphere.naive`.
struct SphereNaive {
  template <int K>
  using Kernel = SphereNaiveKernel<K>;
};

}  // namespace isect
