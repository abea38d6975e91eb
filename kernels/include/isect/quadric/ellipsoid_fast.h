// isect/quadric/ellipsoid_fast.h — `ellipsoid.fast`: the ray mapped into the ellipsoid's
// unit-sphere frame and the textbook quadratic formula, in float (EllipsoidFast).
//
// Algorithm. The affine map x = M·(p − c) (quadric/ellipsoid_common.h; M = diag(1/radii)·Rᵀ for
// the rotation R whose columns are the axes) takes the ellipsoid to the unit sphere and the ray to
// g + t·h, g = M·(o − c), h = M·d, with the same parameter t (h is not renormalized). Then
// |g + t·h|² = 1 is a·t² + b·t + c' = 0 with a = h·h, b = 2·g·h, c' = g·g − 1, Δ = b² − 4·a·c' and
// t = (−b ∓ √Δ)/(2a) (quadric/sphere_naive.h, the same code; the transformation of a quadric by
// an affine map: e.g. P. Shirley and S. Marschner, "Fundamentals of Computer Graphics", ch. 13.2,
// instancing). Kept as the baseline ellipsoid.stable is measured against.
//
// Conventions: quadric/ellipsoid_common.h (t0 ≤ t1 are subs 0 and 1, tangent = one root, unit
// outward normal Mᵀ·x/|Mᵀ·x|, (u, v) on the local unit sphere). Boundary: the rounded roots are
// compared with the closed [tnear, tfar]; Δ exactly 0 is a tangent hit; rounding can turn a
// near-tangent ray either way (no promise).
// NaN/inf: invalid rays miss (RayK::valid). A lane misses when a < 2^-126 (a zero direction, or
// one so short in ellipsoid units that h·h underflows) or when a, b, c' or Δ is not finite (the
// origin beyond about 2^63 of the smallest radius); a NaN root fails the segment test, so no NaN
// is reported.
// Error: none promised. As for sphere.naive, b² and 4ac cancel as the origin moves away (c' ≈ |g|²
// rounds to ulp(|g|²), which swamps the 1 once |g| ≫ 1, that is once the origin is far in units
// of the radii), and −b + √Δ cancels for the root nearer the origin. tests/ellipsoid_test.cpp
// measures the degradation against the exact reference (far origins, huge and tiny radii) and
// docs/quadric.md ("Ellipsoids") shows it. Identical bits at every width (plain IEEE operations,
// no FMA).
#pragma once

#include "isect/quadric/ellipsoid_common.h"
#include "isect/quadric/sphere_naive.h"

namespace isect {

template <int K>
struct EllipsoidFastKernel {
  using F = vfloat<K>;
  struct Ray {
    SphereRayBase<K> base;
  };

  static ISECT_INLINE Ray precompute(const RayK<K>& r) { return Ray{sphere_ray_base<K>(r)}; }

  static ISECT_INLINE SphereRoots<K> roots(const Ray& ray, const EllipsoidK<K>& e) {
    F g[3], h[3];
    ellipsoid_detail::unit_frame_line<K>(ray.base, e, g, h);
    return sphere_detail::naive_roots<K>(g, h, F(1.0f));
  }
};

/// Policy: `ellipsoid.fast`.
struct EllipsoidFast {
  template <int K>
  using Kernel = EllipsoidFastKernel<K>;
};

}  // namespace isect
