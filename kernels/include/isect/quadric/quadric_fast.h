// isect/quadric/quadric_fast.h — `quadric.fast`: the ray substituted into the quadric in world
// coordinates and the textbook quadratic formula, in float (QuadricFast).
//
// Algorithm. Q(o + t·d) = a·t² + b·t + c with a = Q₂(d), b = ∇Q(o)·d and c = Q(o) evaluated from
// the coefficients as given (quadric/quadric_common.h), Δ = b² − 4ac and t = (−b ∓ √Δ)/(2a)
// (the ray–quadric substitution of E. Haines, "Essential Ray Tracing Algorithms", ch. 2 of
// A. S. Glassner (ed.), "An Introduction to Ray Tracing" (1989), with the textbook root pair). Where a is
// exactly 0 the one root is −c/b. Each root's point o + t·d is rounded and tested against the box
// as given. Kept as the baseline quadric.stable is measured against.
//
// Conventions: quadric/quadric_common.h (t0 ≤ t1 are subs 0 and 1, tangent or linear = one root,
// normal ∇Q/|∇Q|, (u, v) in the box). Boundary: the rounded roots are compared with the closed
// [tnear, tfar] and their rounded points with the closed box; Δ exactly 0 is a tangent hit;
// rounding can turn a near-tangent ray, or a hit point near a box face, either way (no promise).
// NaN/inf: invalid rays miss (RayK::valid). A lane misses when a, b, c or Δ is not finite (the
// origin far enough out that Q(o) leaves the float range), or when a = b = 0 (no root, or the line
// lies in the surface); a NaN root fails the segment test, so no NaN is reported.
// Error: none promised. c = Q(o) is the difference of terms of size |coefficients|·|o|², so for
// an origin far from the surface (in units of the box) or a box far from the world origin, c and
// b² − 4ac cancel, and −b ± √Δ cancels for the root nearer the origin; the box test rounds the
// point at ulp(|o|). tests/quadric_test.cpp measures the degradation against the exact reference
// (far origins, huge and tiny boxes) and docs/quadric.md ("General quadrics") shows it. Identical
// bits at every width (plain IEEE operations, no FMA).
#pragma once

#include "isect/quadric/quadric_common.h"

namespace isect {

template <int K>
struct QuadricFastKernel {
  using F = vfloat<K>;
  using B = vbool<K>;
  struct Ray {
    SphereRayBase<K> base;
  };

  static ISECT_INLINE Ray precompute(const RayK<K>& r) { return Ray{sphere_ray_base<K>(r)}; }

  static ISECT_INLINE SphereTestResult<K> test(const Ray& ray, const QuadricK<K>& s) {
    const SphereRayBase<K>& r = ray.base;
    const F zero(0.0f);
    const F a = quadric_detail::quad_part<K>(s.q, r.dir);
    const F b = quadric_detail::slope<K>(s.q, s.two, r.org, r.dir);
    const F c = quadric_detail::value<K>(s.q, r.org);
    const F disc = b * b - (F(4.0f) * a) * c;
    const B linear = a == zero;
    const B fa = is_finite(a), fb = is_finite(b), fc = is_finite(c), fd = is_finite(disc);
    SphereRoots<K> q;
    q.real = fa & fb & fc & fd & (disc >= zero) & !(linear & (b == zero));
    const F root = sqrt(max(disc, zero));
    const F two_a = F(2.0f) * a;
    const F r0 = (-b - root) / two_a;
    const F r1 = (-b + root) / two_a;
    const F rl = -c / b;
    q.t0 = select(linear, rl, min(r0, r1));
    q.t1 = select(linear, rl, max(r0, r1));
    q.tangent = linear | (disc == zero);
    const F p0[3] = {r.org[0] + q.t0 * r.dir[0], r.org[1] + q.t0 * r.dir[1], r.org[2] + q.t0 * r.dir[2]};
    const F p1[3] = {r.org[0] + q.t1 * r.dir[0], r.org[1] + q.t1 * r.dir[1], r.org[2] + q.t1 * r.dir[2]};
    return quadric_hits<K>(r, q, quadric_detail::in_box<K>(p0, s.lo, s.hi), quadric_detail::in_box<K>(p1, s.lo, s.hi));
  }
};

/// Policy: `quadric.fast`.
struct QuadricFast {
  template <int K>
  using Kernel = QuadricFastKernel<K>;
};

}  // namespace isect
