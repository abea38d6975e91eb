// isect/quadric/ellipsoid_stable.h — `ellipsoid.stable` (the default for ellipsoids): the ray
// mapped into the unit-sphere frame and the sphere.stable root formulation there, in float
// (EllipsoidStable).
//
// Algorithm. The map of quadric/ellipsoid_fast.h, g = M·(o − c), h = M·d (the same float
// operations), then the roots of |g + t·h|² = 1 by E. Haines, J. Günther and T. Akenine-Möller,
// "Precision Improvements for Ray/Sphere Intersection", Ray Tracing Gems (2019), ch. 7 — the same
// code as sphere.stable (sphere_detail::stable_first and stable_second, quadric/sphere_stable.h): Δ' = a·(1 − l·l)
// from the perpendicular l = g − (b'/a)·h instead of b'² − a·c', and the cancellation-free pair
// q = −(b' + sign(b')·√Δ'), roots c'/q and q/a. The unit-sphere frame already has radius 1, so no
// radius scaling is needed; unlike sphere.stable, h is not rescaled by a power of two either (it
// would cost a tenth of the kernel, and a = h·h stays in range unless |d|/radius leaves about
// 2^±63, where the lane misses). Cost over ellipsoid.fast: the perpendicular vector and the same
// two divisions (1/a and c'/q instead of the two quotients by 2a).
//
// Conventions: quadric/ellipsoid_common.h (t0 ≤ t1 are subs 0 and 1, tangent = one root, unit
// outward normal Mᵀ·x/|Mᵀ·x|, (u, v) on the local unit sphere). Boundary: the rounded roots are
// compared with the closed [tnear, tfar]; Δ' exactly 0 is a tangent hit; rounding can turn a
// near-tangent ray either way (no promise).
// NaN/inf: invalid rays miss. A lane misses when a < 2^-126 (a zero direction, or one so short in
// ellipsoid units that h·h underflows) or when b', c', b'/a or Δ' is not finite: an origin more
// than about 2^63 of the smallest radius from the centre. A root beyond the float range becomes
// ±inf and fails the segment test; a NaN root fails it too.
// Error bound (asserted in tests/ellipsoid_test.cpp against the exact reference): on
// well-conditioned hits — the line's gap 1 − |l|² ≥ 1/4 in the unit frame (not near tangent), the
// origin outside at 2 largest radii … 2^20 smallest radii from the centre, radii within a factor
// 2^6 of each other, any rotation — the reported root is within 8 ulps of the correctly rounded
// exact root (kEllipsoidStableMaxUlp). Why: the map rounds o − c, M and M·(o − c), which moves the
// origin by a few units of u·|o − c| in world units (u = 2^-24); for a hit at an angle bounded
// away from grazing in the world, and t ≈ |o − c|/|d|, that is a few ulps of t, and the root
// formulation adds at most a few more (sphere.stable). The unit-frame gap bounds the world angle
// only up to the radii ratio, so very unequal radii (2^-10 : 1 : 2^10) lose about ratio·u of t, and
// beyond about 2^22 smallest radii the perpendicular l = g − (b'/a)·h' (a difference of vectors of
// length |g|) carries an error that reaches the unit radius, so the hit decision is rounding, as
// for sphere.stable. ellipsoid.fast loses its nearer root to cancellation long before
// (docs/quadric.md, "Ellipsoids", measures both). Outside those conditions no bound is claimed
// (Contract::max_ulp < 0): near-tangent roots are ill-conditioned
// for every float formula, and an origin very near the surface gives a t near 0 with an absolute,
// not relative, error. Identical bits at every width (plain IEEE operations, no FMA).
#pragma once

#include "isect/quadric/ellipsoid_common.h"
#include "isect/quadric/sphere_stable.h"

namespace isect {

/// The ulp bound ellipsoid.stable keeps on well-conditioned hits (header comment).
inline constexpr int kEllipsoidStableMaxUlp = 8;

template <int K>
struct EllipsoidStableKernel {
  using F = vfloat<K>;
  struct Ray {
    SphereRayBase<K> base;
  };

  static ISECT_INLINE Ray precompute(const RayK<K>& r) { return Ray{sphere_ray_base<K>(r)}; }

  static ISECT_INLINE SphereRoots<K> roots(const Ray& ray, const EllipsoidK<K>& e) {
    return second_half(first_half(ray, e), e);
  }

  /// roots() in two halves: everything before the square root, and the rest (see sphere.stable).
  using Half = sphere_detail::StableHalf<K>;
  static ISECT_INLINE Half first_half(const Ray& ray, const EllipsoidK<K>& e) {
    F g[3], h[3];
    ellipsoid_detail::unit_frame_line<K>(ray.base, e, g, h);
    const F a = h[0] * h[0] + h[1] * h[1] + h[2] * h[2];
    return sphere_detail::stable_first<K, false>(g, h, a, F(1.0f) / a, F(1.0f));
  }
  static ISECT_INLINE SphereRoots<K> second_half(const Half& half, const EllipsoidK<K>&) {
    return sphere_detail::stable_second<K>(half);
  }
};

/// Policy: `ellipsoid.stable` (the default for ellipsoids).
struct EllipsoidStable {
  template <int K>
  using Kernel = EllipsoidStableKernel<K>;
};

}  // namespace isect
