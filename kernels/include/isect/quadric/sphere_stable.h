// isect/quadric/sphere_stable.h — `sphere.stable`: the discriminant from the perpendicular
// distance and the root pair without cancellation, in float (SphereStable).
//
// Algorithm. E. Haines, J. Günther and T. Akenine-Möller, "Precision Improvements for Ray/Sphere
// Intersection", Ray Tracing Gems (2019), ch. 7, on the problem rescaled by powers of two (exact):
// the direction by sd so that its largest component is in [1, 4), lengths by 2^-ilogb(r) so that
// the radius is in [1, 2) (docs/quadric.md, "Scaling"). The roots do not change under either
// scaling except by the exact factors undone at the end, and nothing overflows or underflows for
// any radius or direction length the float range holds. In those units, with f = o − c,
// a = d·d, b' = f·d (half the textbook b) and c' = f·f − r²:
//   l = f − (b'/a)·d                the vector from the centre to the closest point of the line
//   Δ' = a·(r² − l·l)               = b'² − a·c' (eq. 7.5: Δ/4), without the cancellation of b'² − a·c'
//   q = −(b' + sign(b')·√Δ')        no cancellation: b' and sign(b')·√Δ' have the same sign
//   roots c'/q and q/a              (eq. 7.7; the smaller is t0)
// The two quotients by a are products with 1/a, computed once per ray in precompute() (a is in
// [1, 48) after the direction scaling, so 1/a is exact to half an ulp and never overflows): one
// division per ray and sphere (c'/q) instead of three, for one more rounding in b'/a and q/a.
// A tangent ray (Δ' exactly 0) has the one root q/a = −b'/a. q = 0 only happens there (b' = 0
// and Δ' = 0: an origin on the surface moving along it), so c'/q is never 0/0; an origin on the
// surface (c' = 0) gives the root c'/q = 0 exactly.
//
// Conventions: quadric/sphere_common.h (t0 ≤ t1 are subs 0 and 1, tangent = one root, unit
// outward normal by the shared formula, (u, v) longitude / polar angle about +z). Boundary: the
// rounded roots are compared with the closed [tnear, tfar]; Δ' exactly 0 is a tangent hit;
// rounding can turn a near-tangent ray either way (no promise).
// NaN/inf: invalid rays miss (RayK::valid). A zero direction misses (a = 0). A lane also misses
// when b', c', b'/a or Δ' is not finite: an origin more than about 2^62 radii from the centre
// (|f|² beyond the float range in radius units). A root beyond the float range becomes ±inf and
// fails the segment test; a NaN root fails it too, so no NaN is reported.
// Error: no ulp bound is claimed (Contract::max_ulp < 0): t0 = c'/q inherits the rounding of
// c' = f·f − r², which is relative to |f|², so for far origins t is accurate relative to the
// distance but not to the radius, and near-tangent roots are ill-conditioned for any float
// formula. The perpendicular vector l = f − (b'/a)·d is itself a difference of two vectors of
// length |f|, so it carries an absolute error of about ulp(|f|): once the origin is more than about
// 2^22 radii away that error reaches r and the hit decision is rounding (misses and false hits).
// tests/sphere_kernels_test.cpp checks that t stays within a few ulps of a long double evaluation
// on well-conditioned rays from 10^3 to 10^6 radii away, where sphere.naive is off by thousands of
// ulps or misses; the exact-reference error tables are in docs/quadric.md ("Accuracy").
// Exactly scale invariant: centre, radius and origin scaled by 2^k and the direction by 2^m give
// roots scaled by exactly 2^(k−m) and the same normal and (u, v) bits (tested for |k| ≤ 100).
// Identical bits at every width (plain IEEE operations, no FMA; the exponent read of sd is an
// integer operation).
#pragma once

#include "isect/quadric/sphere_common.h"

namespace isect {

namespace sphere_detail {

/// What stable_first computes, before the square root: b', c', Δ' and 1/a, and `real`; stable_second
/// takes the rest. Split so that a loop can run the two halves of many packets in turn.
template <int K>
struct StableHalf {
  vfloat<K> b, c, disc, inv_a;
  vbool<K> real;
};

/// The roots t'' of |f + t''·d|² = rad² by the formulation above, in the units of the scaled
/// problem (the caller multiplies them back), as stable_second(stable_first(…)): a = d·d ≥ 2^-126
/// where real, inv_a = 1/a. Shared with ellipsoid.stable, which calls them in the ellipsoid's
/// unit-sphere frame (rad = 1), and cylinder.stable (stable_second).
///
/// kScaledRay: the caller guarantees what sphere.stable's scaling gives every valid ray: f is never
/// NaN, |d_i| < 4 and a is 0 or in [1, 48), rad ∈ [2^-23, 4). Then three of the finiteness tests
/// are implied by the others, and they are left out (the same `real` on every valid ray, proved
/// here; an invalid ray's lanes are masked by RayK::valid whatever `real` holds):
///   - c finite ⇒ f·f finite ⇒ every |f_i| < 2^64 ⇒ |b| < 3·2^66, finite (fb);
///   - b finite and a ∈ [1, 48) ⇒ inv_a ∈ (1/48, 1] ⇒ k finite (fk); a = 0 fails a ≥ 2^-126;
///   - then l is finite, l·l may overflow to +inf but is never NaN, so rad² − l·l ∈ [−inf, 16) and
///     Δ' ∈ [−inf, 768): never NaN or +inf, and Δ' ≥ 0 alone rejects −inf (fd);
///   - and c ≥ −rad² is never −inf, and NaN only for a NaN f, so c < +inf is the test of fc.
template <int K, bool kScaledRay>
ISECT_INLINE StableHalf<K> stable_first(const vfloat<K> (&f)[3], const vfloat<K> (&d)[3], vfloat<K> a, vfloat<K> inv_a,
                                        vfloat<K> rad) {
  using F = vfloat<K>;
  using B = vbool<K>;
  StableHalf<K> h;
  h.b = f[0] * d[0] + f[1] * d[1] + f[2] * d[2];
  h.c = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]) - rad * rad;
  const F k = h.b * inv_a;
  const F l[3] = {f[0] - k * d[0], f[1] - k * d[1], f[2] - k * d[2]};
  h.disc = a * (rad * rad - (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]));
  h.inv_a = inv_a;
  const F zero(0.0f);
  // Masks as named values: with K = 1 they are bools, and & on calls reads like a mistaken &&.
  if constexpr (kScaledRay) {
    h.real = (a >= F(kMinNormal)) & (h.c < F(kInf)) & (h.disc >= zero);
  } else {
    const B fb = is_finite(h.b), fc = is_finite(h.c), fk = is_finite(k), fd = is_finite(h.disc);
    h.real = (a >= F(kMinNormal)) & fb & fc & fk & fd & (h.disc >= zero);
  }
  return h;
}

template <int K>
ISECT_INLINE SphereRoots<K> stable_second(const StableHalf<K>& h) {
  using F = vfloat<K>;
  const F zero(0.0f);
  SphereRoots<K> res;
  res.real = h.real;
  const F root = sqrt(max(h.disc, zero));
  const F q = -(h.b + copysign(root, h.b));
  const F tq = q * h.inv_a;
  // A tangent ray's one root is tq: tc is set to it there, so min and max both give tq's bits.
  // Where `real`, q = 0 only on a tangent ray (b = ±0 and √Δ' = 0, so Δ' = 0: the square root of
  // a positive float is positive), so no secant lane of a real root divides by zero; on the lanes
  // that are not real, t0 and t1 are never read (sphere_hits masks them).
  res.tangent = h.disc == zero;
  const F tc = select(!res.tangent, h.c / q, tq);
  res.t0 = min(tq, tc);
  res.t1 = max(tq, tc);
  return res;
}

}  // namespace sphere_detail

template <int K>
struct SphereStableKernel {
  using F = vfloat<K>;
  using B = vbool<K>;
  struct Ray {
    SphereRayBase<K> base;
    F dir[3];  ///< base.dir·sd: largest component in [1, 4)
    F sd;      ///< the power of two of inv_pow2_floor(max |d_i|)
    F a;       ///< dir·dir
    F inv_a;   ///< 1/a, once per ray: b'/a and q/a are products with it
  };

  static ISECT_INLINE Ray precompute(const RayK<K>& rk) {
    Ray r;
    r.base = sphere_ray_base<K>(rk);
    const F* d = r.base.dir;
    const F largest = abs_max(abs_max(d[0], d[1]), d[2]);
    r.sd = sphere_detail::inv_pow2_floor<K>(largest);
    if (all(largest < F(2.0f))) {
      // The common case (unit directions): sd ≥ 1 in every lane, and each d_i is ±0 or at least
      // 2^-126 in magnitude (canonical), so d_i·sd is exact and never subnormal — canonical_dir
      // below would change nothing. (NaN and inf fail the test.)
      for (int i = 0; i < 3; ++i) r.dir[i] = d[i] * r.sd;
    } else {
      // Exact, except that a component below 2^-126 of the largest one would become subnormal:
      // such components are read as zeros (canonical_dir), whatever the FTZ/DAZ mode.
      for (int i = 0; i < 3; ++i) r.dir[i] = canonical_dir<K>(d[i] * r.sd);
    }
    r.a = r.dir[0] * r.dir[0] + r.dir[1] * r.dir[1] + r.dir[2] * r.dir[2];
    r.inv_a = F(1.0f) / r.a;
    return r;
  }

  /// roots() in two halves: everything before the square root (the discriminant, b', c', 1/a and
  /// `real`, with the ray's sd), and the rest. A loop may run the first half of several packets
  /// before their second halves (trace_one_sphere_mode); the bits are those of roots().
  struct Half {
    sphere_detail::StableHalf<K> h;
    F sd;
  };
  static ISECT_INLINE Half first_half(const Ray& ray, const SphereK<K>& s) {
    const SphereRayBase<K>& r = ray.base;
    // f in radius units (times a power of two): exact but for components that fall below 2^-126
    // of the radius, read as zeros.
    F f[3];
    for (int i = 0; i < 3; ++i) f[i] = canonical_dir<K>((r.org[i] - s.c[i]) * s.inv_scale);
    return Half{sphere_detail::stable_first<K, true>(f, ray.dir, ray.a, ray.inv_a, s.r_scaled), ray.sd};
  }
  static ISECT_INLINE SphereRoots<K> second_half(const Half& half, const SphereK<K>& s) {
    SphereRoots<K> res = sphere_detail::stable_second<K>(half.h);
    // Back to the ray's parameter: the scaled line is f + t''·dir with dir = d·sd and f in units
    // of s.scale, so t = t''·sd·scale (two exact power-of-two products unless t leaves the range).
    res.t0 = (res.t0 * half.sd) * s.scale;
    res.t1 = (res.t1 * half.sd) * s.scale;
    return res;
  }

  static ISECT_INLINE SphereRoots<K> roots(const Ray& ray, const SphereK<K>& s) {
    return second_half(first_half(ray, s), s);
  }
};

/// Policy: `sphere.stable` (the default for spheres).
struct SphereStable {
  template <int K>
  using Kernel = SphereStableKernel<K>;
};

}  // namespace isect
