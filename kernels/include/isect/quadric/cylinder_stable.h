// isect/quadric/cylinder_stable.h — `cylinder.stable` (the default for cylinders): the
// perpendicular problem with the discriminant from the perpendicular distance and the root pair
// without cancellation, in float (CylinderStable).
//
// Algorithm. The side of the cylinder is the sphere problem of quadric/sphere_stable.h in the
// plane perpendicular to the axis: with f = o − p0 and the parts f⊥ = f − (f·â)·â and
// d⊥ = d − (d·â)·â perpendicular to the unit axis â, the roots solve |f⊥ + t·d⊥|² = r². As there
// (E. Haines, J. Günther and T. Akenine-Möller, "Precision Improvements for Ray/Sphere
// Intersection", Ray Tracing Gems (2019), ch. 7, applied to the projected problem), with
// a = d⊥·d⊥, b' = f⊥·d⊥ and c' = f⊥·f⊥ − r²:
//   l = f⊥ − (b'/a)·d⊥            the vector from the axis to the line's closest approach, ⊥ â
//   Δ' = a·(r² − l·l)              = b'² − a·c', without the cancellation of b'² − a·c'
//   q = −(b' + sign(b')·√Δ')       no cancellation
//   roots c'/q and q/a             (the smaller is t0)
// Projecting first is what removes the textbook cancellation of a = d·d − (d·â)² for rays nearly
// parallel to the axis: d⊥ is formed component by component and a is a sum of squares. The
// problem is rescaled by powers of two (exact) as sphere.stable is: the direction by sd so that its
// largest component is in [1, 4), lengths by 2^-ilogb(r) so that the radius is in [1, 2); 1/a is
// computed once per ray and cylinder, so the side costs two divisions, as the textbook form does.
// The caps are the disks of quadric/planar_fast.h in the same units: t = (0 − fa)/da and
// (len − fa)/da, fa = f·â, da = d·â, the hit point's perpendicular part f⊥ + t·d⊥ against r²
// (quadric/cylinder_common.h).
//
// Conventions: quadric/cylinder_common.h (subs 0, 1 side, 2, 3 caps; unit outward normal, (u, v)).
// Boundary: the rounded roots are compared with the closed [tnear, tfar], the rounded axial and
// radial values with the closed ranges; Δ' exactly 0 is a tangent hit; rounding can turn a tangent,
// near-tangent or rim ray either way (no promise). A ray parallel to the axis has d⊥ = 0 (exactly,
// for an axis along a coordinate axis; to rounding otherwise): a < 2^-126 misses the side, a
// nearly parallel ray gets roots far along the axis, which the axial test rejects unless the ray
// runs within rounding of the side. da exactly 0 misses the caps.
// NaN/inf: invalid rays miss (RayK::valid). A lane misses the side when b', c', b'/a or Δ' is not
// finite (origins more than about 2^62 radii from the axis). A root beyond the float range becomes
// ±inf and fails the segment test; NaN roots fail it too, so no NaN is reported.
// Error (tested against the exact reference in tests/cylinder_test.cpp): on well-conditioned side
// and cap hits — the whole ray [0, FLT_MAX], origin within 2^7·max(r, |p1 − p0|) of the centre,
// 2^-3 ≤ |d̂·â| ≤ 1 − 2^-3 (away from the axis direction and from the cap planes), the line's
// distance from the axis at most 7/8 of the radius (Δ' ≥ (15/64)·a·r²) — every piece's t is within
// 8 ulps of the exact t (the test prints the maximum it observes; docs/quadric.md, "Cylinders"). There is no general bound (Contract::max_ulp
// < 0): as for spheres, f = o − p0 is rounded to ulp(|f|), so far origins lose the radius (at about
// 2^22 radii the decision is rounding), and near-tangent roots are ill-conditioned for any float
// formula. Exactly scale invariant in the power-of-two sense of sphere.stable.
// Identical bits at every width (plain IEEE operations, no FMA).
#pragma once

#include "isect/quadric/cylinder_common.h"
#include "isect/quadric/sphere_stable.h"

namespace isect {

template <int K>
struct CylinderStableKernel {
  using F = vfloat<K>;
  using B = vbool<K>;
  /// The ray as sphere.stable prepares it: the direction scaled by the power of two sd into [1, 4)
  /// (its a = dir·dir and 1/a, once per ray, are not used here).
  using Ray = typename SphereStableKernel<K>::Ray;

  static ISECT_INLINE Ray precompute(const RayK<K>& rk) { return SphereStableKernel<K>::precompute(rk); }

  static ISECT_INLINE CylinderTestResult<K> test(const Ray& ray, const CylinderK<K>& s) {
    return second_half(first_half(ray, s), ray.base, s);
  }

  /// test() in two halves: everything before the side's square root (with the caps, which do not
  /// need it), and the rest. A loop may run the first half of several packets before their second
  /// halves (trace_one_cylinder_mode); the bits are those of test().
  struct Half {
    sphere_detail::StableHalf<K> side;  ///< b', c', Δ', 1/a and `real` of the side
    F fa, da, sd;
    CylinderTestResult<K> caps;  ///< pieces 2 and 3 set
  };

  static ISECT_INLINE Half first_half(const Ray& ray, const CylinderK<K>& s) {
    const SphereRayBase<K>& r = ray.base;
    const F* d = ray.dir;
    const F zero(0.0f);
    const F rad = s.r_scaled;
    CylinderLocal<K> c;
    Half h;
    // f in radius units: exact but for components below 2^-126 of the radius, read as zeros.
    F f[3];
    for (int i = 0; i < 3; ++i) f[i] = canonical_dir<K>((r.org[i] - s.p0[i]) * s.inv_scale);
    c.fa = f[0] * s.ax[0] + f[1] * s.ax[1] + f[2] * s.ax[2];
    c.da = d[0] * s.ax[0] + d[1] * s.ax[1] + d[2] * s.ax[2];
    for (int i = 0; i < 3; ++i) {
      c.fp[i] = f[i] - c.fa * s.ax[i];
      c.dp[i] = d[i] - c.da * s.ax[i];
    }
    const F* fp = c.fp;
    const F* dp = c.dp;
    const F a = dp[0] * dp[0] + dp[1] * dp[1] + dp[2] * dp[2];
    sphere_detail::StableHalf<K>& sh = h.side;
    sh.b = fp[0] * dp[0] + fp[1] * dp[1] + fp[2] * dp[2];
    c.r2 = rad * rad;
    sh.c = (fp[0] * fp[0] + fp[1] * fp[1] + fp[2] * fp[2]) - c.r2;
    const B usable = a >= F(kMinNormal);
    sh.inv_a = F(1.0f) / select(usable, a, F(1.0f));
    const F k = sh.b * sh.inv_a;
    const F l[3] = {fp[0] - k * dp[0], fp[1] - k * dp[1], fp[2] - k * dp[2]};
    sh.disc = a * (c.r2 - (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]));
    // Of the finiteness tests b', c', b'/a and Δ' of the header, two are implied on every valid
    // ray, as in sphere_detail::stable_first: f is never NaN, |d_i| < 4 and |â_i| ≤ 1 + 2^-23, so
    // |d⊥_i| < 17 and a < 3·17²; c' ≥ −r² is never −inf, and NaN only when f⊥ is; c' < +inf ⇒
    // f⊥·f⊥ finite ⇒ |f⊥_i| < 2^64 ⇒ b' finite; then b'/a (1/a ≤ 2^126 where usable) is finite or
    // ±inf, never NaN, so it keeps its test; with it finite l is never NaN, and l·l ≤ +inf gives
    // Δ' ∈ [−inf, 3·17²·r²): never NaN or +inf, and Δ' ≥ 0 rejects −inf. The same `real` on
    // every valid ray (invalid rays are masked by RayK::valid).
    const B fk = is_finite(k);  // a named value: with K = 1 masks are bools, and & on calls reads like &&
    sh.real = usable & (sh.c < F(kInf)) & fk & (sh.disc >= zero);
    c.len = s.len_scaled;
    axial_cap_hits<K, false>(r, s.caps, s.caps, c, c.r2, c.r2, zero, ray.sd, s.scale, h.caps);
    h.fa = c.fa;
    h.da = c.da;
    h.sd = ray.sd;
    return h;
  }

  /// The side pieces from the first half; r: the ray's tnear, tfar and valid (dir and org unused).
  static ISECT_INLINE CylinderTestResult<K> second_half(const Half& h, const SphereRayBase<K>& r,
                                                        const CylinderK<K>& s) {
    // The side's roots as sphere.stable takes them (sphere_detail::stable_second: q = 0 only on a
    // tangent ray where real; the roots of lanes that are not real are masked by c.real).
    const SphereRoots<K> roots = sphere_detail::stable_second<K>(h.side);
    CylinderLocal<K> c;
    c.fa = h.fa;
    c.da = h.da;
    c.len = s.len_scaled;
    c.real = roots.real;
    c.tangent = roots.tangent;
    c.t0 = roots.t0;
    c.t1 = roots.t1;
    CylinderTestResult<K> res = h.caps;
    axial_side_hits<K, false>(r, c, F(0.0f), h.sd, s.scale, res);
    return res;
  }
};

/// Policy: `cylinder.stable` (the default for cylinders).
struct CylinderStable {
  template <int K>
  using Kernel = CylinderStableKernel<K>;
};

}  // namespace isect
