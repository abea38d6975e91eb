// isect/quadric/cone_stable.h — `cone.stable` (the default for cones): the cone's quadratic on the
// perpendicular components, relative to a point of the ray near the cone, with a discriminant
// from two squared norms, the root pair without cancellation and the linear case, in float
// (ConeStable).
//
// Algorithm. In the units of cylinder.stable (quadric/cylinder_stable.h: the direction scaled by
// the power of two sd into [1, 4), lengths by 2^-ilogb(max(r0, r1)), both exact), with f = o − p0:
//   1. An origin outside the cone's bounding sphere about the axis' midpoint m (radius²
//      (|p1 − p0|/2)² + max(r0, r1)², with a margin of 1/16) is moved along the ray to the ray's
//      point nearest m: t_s = −((f − m)·d)/(d·d) (1/(d·d) is the per-ray value of sphere.stable),
//      f' = f + t_s·d. Origins on or inside the surface keep t_s = 0, so their roots near t = 0 do
//      not lose their low bits in t_s + τ (and exact cases stay exact).
//      A ray that passes near the cone then has |f'| of the cone's size, whatever |o − p0| is, so
//      the coefficients below are formed from small numbers (the idea of E. Haines, J. Günther and
//      T. Akenine-Möller, "Precision Improvements for Ray/Sphere Intersection", Ray Tracing Gems
//      (2019), ch. 7, applied to the cone); the roots τ are relative to it and t = t_s + τ.
//   2. The perpendicular problem, with fa = f'·â, da = d·â, f⊥ = f' − fa·â, d⊥ = d − da·â formed
//      per component (no cancellation of d·d − da² for near-axial rays), the radius at f',
//      R = r0 + k·fa, and kd = k·da: |f⊥ + τ·d⊥|² = (R + τ·kd)², i.e. a·τ² + 2b·τ + c = 0 with
//        a = d⊥·d⊥ − kd²,   b = f⊥·d⊥ − R·kd,   c = f⊥·f⊥ − R².
//   3. Δ = b² − a·c = |g|² − |h|² with g = R·d⊥ − kd·f⊥ and h = f⊥ × d⊥ (expand both sides): two
//      squared norms of vectors formed without the products b² and a·c, the cone's form of the
//      sphere's a·(r² − |l|²) (which it becomes for k = 0: |h|² = a·|l|²).
//   4. q = −(b + sign(b)·√Δ), roots c/q and q/a (no cancellation; W. H. Press et al., "Numerical
//      Recipes", §5.6), ordered t0 ≤ t1 also when a < 0 (a ray steeper than the generators, which
//      can meet both nappes; the axial test keeps the frustum's).
//   5. a exactly 0 (a ray parallel to a generator line) is handled as the linear equation it is:
//      the one root c/q = −c/(2b) (sub 0); b = 0 as well (the ray on the side's line) misses it.
//   r0 == r1 is a cylinder (k = 0 exactly): the same steps with kd = 0 (agreement with
//   cylinder.stable tested). The caps are the cylinder's (axial_hits) with radii r0, r1.
//
// Conventions: quadric/cone_common.h (subs 0, 1 side, 2, 3 caps; unit outward normal, (u, v)).
// Boundary: the rounded roots are compared with the closed [tnear, tfar], the rounded axial and
// radial values with the closed ranges; Δ exactly 0 is a tangent hit; rounding can turn a tangent,
// near-tangent, apex or rim ray either way (no promise). da exactly 0 misses the caps.
// NaN/inf: invalid rays miss (RayK::valid). A lane misses the side when b, c, t_s or Δ is not
// finite (origins beyond about 2^60 radii, slopes beyond about 2^60). A root beyond the float range
// becomes ±inf and fails the segment or axial test; NaN roots fail them too: no NaN is reported.
// Error (tested against the exact reference in tests/cone_test.cpp): on well-conditioned side and
// cap hits — the whole ray [0, FLT_MAX], origin within 2^7·max(r0, r1, |p1 − p0|) of p0, slopes
// 2^-3 ≤ |k| ≤ 2^3 or k = 0, 2^-3 ≤ |d̂·â| ≤ 1 − 2^-3, the line's crossing of the side away from
// tangency (|Δ| ≥ 2^-4·(b² + |a·c|) exactly: the reference's gap), hit points at least 1/8 of the
// larger radius from the apex — every piece's t is within 8 ulps of the exact t (the test prints the maximum it observes;
// docs/quadric.md, "Cones"). No general bound (Contract::max_ulp < 0): the move of the origin
// rounds f' to ulp(|o − p0|), so far origins lose the radius, and near-tangent and near-apex roots
// are ill-conditioned for any float formula.
// Identical bits at every width (plain IEEE operations, no FMA).
#pragma once

#include "isect/quadric/cone_common.h"
#include "isect/quadric/sphere_stable.h"

namespace isect {

template <int K>
struct ConeStableKernel {
  using F = vfloat<K>;
  using B = vbool<K>;
  /// The ray as sphere.stable prepares it: the direction scaled by sd into [1, 4), a = dir·dir and
  /// inv_a = 1/a once per ray.
  using Ray = typename SphereStableKernel<K>::Ray;

  static ISECT_INLINE Ray precompute(const RayK<K>& rk) { return SphereStableKernel<K>::precompute(rk); }

  static ISECT_INLINE CylinderTestResult<K> test(const Ray& ray, const ConeK<K>& s) {
    const SphereRayBase<K>& r = ray.base;
    const CylinderK<K>& y = s.cyl;
    const F* d = ray.dir;
    const F zero(0.0f);
    CylinderLocal<K> c;
    F f[3];
    for (int i = 0; i < 3; ++i) f[i] = canonical_dir<K>((r.org[i] - y.p0[i]) * y.inv_scale);
    const F half = y.len_scaled * F(0.5f);
    F fm_d = zero, fm2 = zero;
    for (int i = 0; i < 3; ++i) {
      const F fm = f[i] - half * y.ax[i];
      fm_d = fm_d + fm * d[i];
      fm2 = fm2 + fm * fm;
    }
    // Only an origin outside the cone's bounding sphere (about the midpoint) is moved: one on or in
    // the surface keeps f exactly (t = t_s + τ would cancel for its roots near t = 0).
    const F ts = select(fm2 > s.shift_min2, -(fm_d * ray.inv_a), zero);
    for (int i = 0; i < 3; ++i) f[i] = f[i] + ts * d[i];
    c.fa = f[0] * y.ax[0] + f[1] * y.ax[1] + f[2] * y.ax[2];
    c.da = d[0] * y.ax[0] + d[1] * y.ax[1] + d[2] * y.ax[2];
    for (int i = 0; i < 3; ++i) {
      c.fp[i] = f[i] - c.fa * y.ax[i];
      c.dp[i] = d[i] - c.da * y.ax[i];
    }
    const F* fp = c.fp;
    const F* dp = c.dp;
    const F rad = s.r0_scaled + s.slope * c.fa;
    const F kd = s.slope * c.da;
    const F a = (dp[0] * dp[0] + dp[1] * dp[1] + dp[2] * dp[2]) - kd * kd;
    const F b = (fp[0] * dp[0] + fp[1] * dp[1] + fp[2] * dp[2]) - rad * kd;
    const F cc = (fp[0] * fp[0] + fp[1] * fp[1] + fp[2] * fp[2]) - rad * rad;
    F g2 = zero, h2 = zero;
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3, k = (i + 2) % 3;
      const F g = rad * dp[i] - kd * fp[i];
      const F h = fp[j] * dp[k] - fp[k] * dp[j];
      g2 = g2 + g * g;
      h2 = h2 + h * h;
    }
    const F disc = g2 - h2;
    const B linear = a == zero;
    // Masks as named values: with K = 1 they are bools, and & on calls reads like a mistaken &&.
    const B fb = is_finite(b), fc = is_finite(cc), fs = is_finite(ts), fd = is_finite(disc);
    const B nonneg = disc >= zero;
    const B line_on_side = linear & (b == zero);
    c.real = fb & fc & fs & fd & (nonneg | linear) & !line_on_side;
    const F root = select(linear, abs(b), sqrt(max(disc, zero)));
    const F q = -(b + copysign(root, b));
    const F tq = q / select(linear, F(1.0f), a);
    const F tc = select(q != zero, cc / q, tq);
    c.tangent = (disc == zero) | linear;
    c.t0 = select(linear, tc, select(disc == zero, tq, min(tq, tc)));
    c.t1 = select(c.tangent, c.t0, max(tq, tc));
    c.len = y.len_scaled;
    return axial_hits<K, true>(r, s.cap0, s.cap1, c, s.r0_scaled * s.r0_scaled, s.r1_scaled * s.r1_scaled, ts,
                               ray.sd, y.scale);
  }
};

/// Policy: `cone.stable` (the default for cones).
struct ConeStable {
  template <int K>
  using Kernel = ConeStableKernel<K>;
};

}  // namespace isect
