// isect/quadric/quadric_stable.h — `quadric.stable` (the default for general quadrics): the
// quadric shifted to its box centre and rescaled, the ray re-centred at its point nearest the box
// centre, and the cancellation-free root pair, in float (QuadricStable).
//
// Algorithm (docs/quadric.md, "General quadrics").
//  1. Per primitive (broadcast_quadric, in double, rounded once per coefficient): the quadric in
//     x = (p − m)·2^-e, m the box centre and 2^e the box's largest extent, divided by the power of
//     two of its largest coefficient. Why: Q evaluated near a box far from the world origin is a
//     difference of terms of size |coefficients|·|m|² (the cancellation quadric.fast suffers);
//     shifted to m, the terms are of the size of Q's variation over the box. The powers of two keep
//     every coefficient and every intermediate near 1 for any box size the float range holds.
//  2. Per ray: sphere.stable's precompute (the direction scaled by a power of two sd into [1, 4),
//     a_d = |d'|², 1/a_d), so |d'| never under- or overflows.
//  3. Per ray and primitive: f = (o − m)·2^-e, s = −(f·d')/a_d and x = f + s·d', the point of the
//     line nearest the box centre, for an origin outside the box (s = 0, x = f for one inside it:
//     the origin is then a well-conditioned place to expand Q, and an origin on the surface keeps
//     its root near 0 instead of t = s + r cancelling). Why: a far origin makes c = Q(f) and b² − 4ac cancel (the
//     far-origin failure of the textbook formula); from x, which lies near the box for every ray
//     that can hit it, a = Q₂(d'), b = ∇Q(x)·d' and c = Q(x) are of the size of the geometry
//     (the re-centring of Haines, Günther and Akenine-Möller, "Precision Improvements for
//     Ray/Sphere Intersection", Ray Tracing Gems (2019), ch. 7, applied to the general quadric).
//  4. Δ = b² − 4ac and the root pair without cancellation (W. H. Press et al., "Numerical Recipes",
//     §5.6): q = −(b + sign(b)·√Δ)/2, roots q/a and c/q. a ≈ 0 (Q nearly linear along the ray,
//     e.g. a ray parallel to a paraboloid's axis) is handled by the same pair: c/q stays the finite
//     root and q/a leaves the box; a exactly 0 is the linear case, one root c/q = −c/b. Δ exactly 0
//     is a tangent hit, one root q/a = −b/(2a).
//  5. Each root r's point x + r·d' against the box in the same coordinates, and t = ((s + r)·sd)·2^e
//     (two exact power-of-two products unless t leaves the range).
// Cost over quadric.fast: the re-centring (a dot product, three products and sums, the box test of
// the origin and a select)
// and the same two divisions; the per-ray precompute is sphere.stable's.
//
// Conventions: quadric/quadric_common.h (t0 ≤ t1 are subs 0 and 1, tangent or linear = one root,
// normal ∇Q/|∇Q|, (u, v) in the box). Boundary: the rounded roots are compared with the closed
// [tnear, tfar] and their rounded points with the box rounded to float in the shifted coordinates;
// Δ exactly 0 is a tangent hit; rounding can turn a near-tangent ray, or a hit point near a box
// face, either way (no promise).
// NaN/inf: invalid rays miss. A lane misses when a, b, c, Δ or s is not finite (an origin beyond
// about 2^60 box sizes from the box), or when a = b = 0 (no root, or the line lies in the
// surface). A root beyond the float range becomes ±inf and fails the segment test.
// Error bound (asserted in tests/quadric_test.cpp against the exact reference): on
// well-conditioned hits — the ray meets the surface at an angle whose cosine is at least 1/4
// (|∇Q·d| ≥ |∇Q|·|d|/4 at the exact root: not near tangent), the hit point at least 2^-10 box
// sizes inside the box faces, the origin outside the box at 1 … 2^12 box sizes from its centre,
// coefficients exact in float after the shift (dyadic test quadrics: spheres, ellipsoids,
// cylinders, cones, hyperboloids, paraboloids) — the reported root is within
// kQuadricStableMaxUlp ulps of the correctly rounded exact root. Why: the shift and scaling are
// exact for such inputs; f, s and x are rounded once each, which moves the line by a few units of
// u·|o − m| (u = 2^-24) — a few ulps of t for a hit at a bounded angle —, and the root pair adds a
// few more. The re-centred point x is a difference of vectors of length |o − m|, so it carries an
// absolute error of about 2^-24·|o − m|: beyond about 2^12 box sizes that error approaches the
// 2^-10 face margin and the box test of the hit point is rounding near the faces (at 2^20 box
// sizes it is 2^-4 box sizes; the roots themselves stay accurate relative to t). Outside those
// conditions no bound is claimed (Contract::max_ulp < 0): near-tangent
// roots are ill-conditioned for every float formula, an origin near the surface gives a t near 0
// with an absolute error, and coefficients that are not exact after the shift (a box far from the
// world origin with non-dyadic coefficients) are shifted with double's rounding. Identical bits at
// every width (plain IEEE operations, no FMA).
#pragma once

#include "isect/quadric/quadric_common.h"
#include "isect/quadric/sphere_stable.h"

namespace isect {

/// The ulp bound quadric.stable keeps on well-conditioned hits (header comment).
inline constexpr int kQuadricStableMaxUlp = 8;

template <int K>
struct QuadricStableKernel {
  using F = vfloat<K>;
  using B = vbool<K>;
  using Ray = typename SphereStableKernel<K>::Ray;

  static ISECT_INLINE Ray precompute(const RayK<K>& r) { return SphereStableKernel<K>::precompute(r); }

  static ISECT_INLINE SphereTestResult<K> test(const Ray& ray, const QuadricK<K>& s) {
    return second_half(first_half(ray, s), ray.base, s);
  }

  /// test() in two halves: everything before the square root, and the rest. A loop may run the
  /// first half of several packets before their second halves (trace_one_sphere_mode); the bits
  /// are those of test().
  struct Half {
    F x[3], dir[3];  ///< the re-centred origin and the scaled direction
    F a, b, c, disc, sc, sd;
    B real, linear;  ///< real: every condition of q.real (none needs the square root)
  };

  static ISECT_INLINE Half first_half(const Ray& ray, const QuadricK<K>& s) {
    const SphereRayBase<K>& r = ray.base;
    const F zero(0.0f);
    Half h;
    F f[3];
    for (int i = 0; i < 3; ++i) f[i] = canonical_dir<K>((r.org[i] - s.m[i]) * s.inv_scale);
    // Re-centre only an origin outside the box: inside, the origin itself is a well-conditioned
    // place to expand Q, and keeping it keeps the root of an origin on the surface near 0
    // (t = s + r would cancel there).
    const B inside = quadric_detail::in_box<K>(f, s.blo, s.bhi);
    h.sc = select(inside, zero, -((f[0] * ray.dir[0] + f[1] * ray.dir[1]) + f[2] * ray.dir[2]) * ray.inv_a);
    for (int i = 0; i < 3; ++i) {
      h.x[i] = f[i] + h.sc * ray.dir[i];
      h.dir[i] = ray.dir[i];
    }
    h.a = quadric_detail::quad_part<K>(s.s, ray.dir);
    h.b = quadric_detail::slope<K>(s.s, s.stwo, h.x, ray.dir);
    h.c = quadric_detail::value<K>(s.s, h.x);
    h.disc = h.b * h.b - (F(4.0f) * h.a) * h.c;
    h.linear = h.a == zero;
    const B fa = is_finite(h.a), fb = is_finite(h.b), fc = is_finite(h.c), fd = is_finite(h.disc), fs = is_finite(h.sc);
    h.real = fa & fb & fc & fd & fs & (h.disc >= zero) & !(h.linear & (h.b == zero));
    h.sd = ray.sd;
    return h;
  }

  /// The hits from the first half; r: the ray's tnear, tfar and valid (dir and org unused).
  static ISECT_INLINE SphereTestResult<K> second_half(const Half& h, const SphereRayBase<K>& r, const QuadricK<K>& s) {
    const F zero(0.0f);
    SphereRoots<K> q;
    q.real = h.real;
    const F root = sqrt(max(h.disc, zero));
    const F qq = select(h.linear, -h.b, F(-0.5f) * (h.b + copysign(root, h.b)));
    const F rq = qq / h.a;
    const F rc = select(qq != zero, h.c / qq, rq);
    const B tangent = h.disc == zero;
    const F r0 = select(h.linear, rc, select(tangent, rq, min(rq, rc)));
    const F r1 = select(h.linear, rc, select(tangent, rq, max(rq, rc)));
    q.tangent = h.linear | tangent;
    const F* x = h.x;
    const F* d = h.dir;
    const F p0[3] = {x[0] + r0 * d[0], x[1] + r0 * d[1], x[2] + r0 * d[2]};
    const F p1[3] = {x[0] + r1 * d[0], x[1] + r1 * d[1], x[2] + r1 * d[2]};
    q.t0 = ((h.sc + r0) * h.sd) * s.scale;
    q.t1 = ((h.sc + r1) * h.sd) * s.scale;
    return quadric_hits<K>(r, q, quadric_detail::in_box<K>(p0, s.blo, s.bhi), quadric_detail::in_box<K>(p1, s.blo, s.bhi));
  }
};

struct QuadricStable {
  template <int K>
  using Kernel = QuadricStableKernel<K>;
};

}  // namespace isect
