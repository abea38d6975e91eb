// isect/quadric/cone_fast.h — `cone.fast`: the textbook quadratic of the infinite cone, relative to
// p0, clipped to the axial range, in float (ConeFast).
//
// Algorithm. A point p is on the infinite (double) cone when |w⊥|² = (r0 + k·s)², with w = p − p0,
// s = w·â, |w⊥|² = w·w − s² and the slope k = (r1 − r0)/|p1 − p0|. Substituting the ray o + t·d,
// with f = o − p0, fa = f·â, da = d·â and m = 1 + k², gives a·t² + 2b·t + c = 0 with
//   a = d·d − m·da²,   b = f·d − m·fa·da − r0·k·da,   c = f·f − m·fa² − 2·r0·k·fa − r0²,
//   Δ = b² − a·c,      t = (−b ∓ √Δ)/a   (ordered: t0 ≤ t1 also when a < 0)
// (the ray–cone quadratic of P. Hanrahan, "Ray Tracing Algebraic Surfaces", SIGGRAPH 1983, and of
// E. Haines' "Essential Ray Tracing Algorithms" in A. Glassner (ed.), "An Introduction to Ray
// Tracing", 1989, written for the frustum's p0 instead of the apex), followed by the axial test
// 0 ≤ fa + t·da ≤ |p1 − p0|, which also removes the second nappe, and, for capped cones, the two
// cap planes t = (0 − fa)/da, (|p1 − p0| − fa)/da with the radial test |f⊥ + t·d⊥|² ≤ r0², r1²
// (quadric/cylinder_common.h, axial_hits). Every operation in float, in the units of the inputs.
//
// Conventions: quadric/cone_common.h (subs 0, 1 side, 2, 3 caps; unit outward normal, (u, v)).
// Boundary: the rounded roots are compared with the closed [tnear, tfar] and the rounded axial and
// radial values with the closed ranges; Δ exactly 0 is a tangent hit; rounding can turn a tangent,
// near-tangent, apex or rim ray either way (no promise). a exactly 0 after rounding (a ray parallel
// to a generator line: the quadratic is linear) misses the side; da exactly 0 misses the caps.
// NaN/inf: invalid rays miss (RayK::valid). Overflowing products (|f| ≳ 1e19, k ≳ 1e19) make Δ
// inf or NaN, and the side is then missed or decided by inf comparisons (no promise); NaN roots
// fail the segment test, so no NaN is reported.
// Error: none promised (Contract::max_ulp < 0). c is rounded relative to |f|² (far origins lose the
// radius), a = d·d − m·da² cancels for rays nearly parallel to the axis or to a generator, and
// b² − a·c cancels near tangency and, through the large f·d and f·f, for far origins; the campaign
// table in docs/quadric.md ("Accuracy of cones") measures it.
// Identical bits at every width (plain IEEE operations, no FMA).
#pragma once

#include "isect/quadric/cone_common.h"

namespace isect {

template <int K>
struct ConeFastKernel {
  using F = vfloat<K>;
  using B = vbool<K>;
  struct Ray {
    SphereRayBase<K> base;
  };

  static ISECT_INLINE Ray precompute(const RayK<K>& r) { return Ray{sphere_ray_base<K>(r)}; }

  static ISECT_INLINE CylinderTestResult<K> test(const Ray& ray, const ConeK<K>& s) {
    const SphereRayBase<K>& r = ray.base;
    const CylinderK<K>& y = s.cyl;
    const F* d = r.dir;
    const F zero(0.0f);
    CylinderLocal<K> c;
    F f[3];
    for (int i = 0; i < 3; ++i) f[i] = r.org[i] - y.p0[i];
    c.fa = f[0] * y.ax[0] + f[1] * y.ax[1] + f[2] * y.ax[2];
    c.da = d[0] * y.ax[0] + d[1] * y.ax[1] + d[2] * y.ax[2];
    for (int i = 0; i < 3; ++i) {
      c.fp[i] = f[i] - c.fa * y.ax[i];
      c.dp[i] = d[i] - c.da * y.ax[i];
    }
    const F m = s.slope2p1;
    const F rk = s.r0 * s.slope;
    const F a = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) - m * (c.da * c.da);
    const F b = ((f[0] * d[0] + f[1] * d[1] + f[2] * d[2]) - m * (c.fa * c.da)) - rk * c.da;
    const F cc = (((f[0] * f[0] + f[1] * f[1] + f[2] * f[2]) - m * (c.fa * c.fa)) - F(2.0f) * rk * c.fa) - s.r0 * s.r0;
    const F disc = b * b - a * cc;
    const B nonzero = a != zero;
    const B nonneg = disc >= zero;
    c.real = nonzero & nonneg;
    c.tangent = disc == zero;
    const F root = sqrt(max(disc, zero));
    const F den = select(nonzero, a, F(1.0f));
    const F ta = (-b - root) / den;
    const F tb = (-b + root) / den;
    c.t0 = min(ta, tb);
    c.t1 = max(ta, tb);
    c.len = y.len;
    return axial_hits<K, false>(r, s.cap0, s.cap1, c, s.r0 * s.r0, s.r1 * s.r1, zero, F(1.0f), F(1.0f));
  }
};

/// Policy: `cone.fast`.
struct ConeFast {
  template <int K>
  using Kernel = ConeFastKernel<K>;
};

}  // namespace isect
