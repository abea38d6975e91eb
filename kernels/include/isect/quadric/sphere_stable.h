// isect/quadric/sphere_stable.h — `sphere.stable`: the discriminant from the perpendicular
// distance and the root pair without cancellation, in float (SphereStable).
//
// Algorithm. E. Haines, J. Günther and T. Akenine-Möller, "Precision Improvements for Ray/Sphere
// Intersection", Ray Tracing Gems (2019), ch. 7. With f = o − c, a = d·d, b' = f·d (half the
// textbook b) and c' = f·f − r²:
//   l = f − (b'/a)·d                the vector from the centre to the closest point of the line
//   Δ' = a·(r² − l·l)               = b'² − a·c' (eq. 7.5: Δ/4), without the cancellation of b'² − a·c'
//   q = −(b' + sign(b')·√Δ')        no cancellation: b' and sign(b')·√Δ' have the same sign
//   roots c'/q and q/a              (eq. 7.7; the smaller is t0)
// A tangent ray (Δ' exactly 0) has the one root q/a = −b'/a. q = 0 only happens there (b' = 0
// and Δ' = 0: an origin on the surface moving along it), so c'/q is never 0/0; an origin on the
// surface (c' = 0) gives the root c'/q = 0 exactly.
//
// Conventions: quadric/sphere_common.h (t0 ≤ t1 are subs 0 and 1, tangent = one root, unit
// outward normal by the shared formula, (u, v) longitude / polar angle about +z). Boundary: the
// rounded roots are compared with the closed [tnear, tfar]; Δ' exactly 0 is a tangent hit;
// rounding can turn a near-tangent ray either way (no promise).
// NaN/inf: invalid rays miss (RayK::valid). A lane misses when a < 2^-126 (zero or underflowing
// direction) or a, b', c', b'/a or Δ' is not finite (|f|² beyond the float range, about 1.8e19);
// a NaN root fails the segment test, so no NaN is reported.
// Error: no ulp bound is claimed (Contract::max_ulp < 0): t0 = c'/q inherits the rounding of
// c' = f·f − r², which is relative to |f|², so for far origins t is accurate relative to the
// distance but not to the radius, and near-tangent roots are ill-conditioned for any float
// formula. The perpendicular vector l = f − (b'/a)·d is itself a difference of two vectors of
// length |f|, so it carries an absolute error of about ulp(|f|): once the origin is more than about
// 2^22 radii away that error reaches r and the hit decision is rounding (misses and false hits).
// tests/sphere_kernels_test.cpp checks that t stays within a few ulps of a long double evaluation
// on well-conditioned rays from 10^3 to 10^6 radii away, where sphere.naive is off by thousands of
// ulps or misses; the exact-reference error tables are in docs/quadric.md ("Accuracy").
// Identical bits at every width (plain IEEE operations, no FMA).
#pragma once

#include "isect/quadric/sphere_common.h"

namespace isect {

template <int K>
struct SphereStableKernel {
  using F = vfloat<K>;
  using B = vbool<K>;
  struct Ray {
    SphereRayBase<K> base;
    F a;  ///< d·d
  };

  static ISECT_INLINE Ray precompute(const RayK<K>& rk) {
    Ray r{sphere_ray_base<K>(rk), F(0.0f)};
    const F* d = r.base.dir;
    r.a = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    return r;
  }

  static ISECT_INLINE SphereRoots<K> roots(const Ray& ray, const SphereK<K>& s) {
    const SphereRayBase<K>& r = ray.base;
    const F a = ray.a;
    const F f[3] = {r.org[0] - s.c[0], r.org[1] - s.c[1], r.org[2] - s.c[2]};
    const F b = f[0] * r.dir[0] + f[1] * r.dir[1] + f[2] * r.dir[2];
    const F c = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]) - s.r * s.r;
    const F k = b / a;
    const F l[3] = {f[0] - k * r.dir[0], f[1] - k * r.dir[1], f[2] - k * r.dir[2]};
    const F disc = a * (s.r * s.r - (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]));
    const F zero(0.0f);
    SphereRoots<K> res;
    res.real = (a >= F(kMinNormal)) & is_finite(a) & is_finite(b) & is_finite(c) & is_finite(k) &
               is_finite(disc) & (disc >= zero);
    const F root = sqrt(max(disc, zero));
    const F q = -(b + copysign(root, b));
    const F tq = q / a;
    const F tc = select(q != zero, c / q, tq);
    res.tangent = disc == zero;
    res.t0 = select(res.tangent, tq, min(tq, tc));
    res.t1 = select(res.tangent, tq, max(tq, tc));
    return res;
  }
};

/// Policy: `sphere.stable` (the default for spheres).
struct SphereStable {
  template <int K>
  using Kernel = SphereStableKernel<K>;
};

}  // namespace isect
