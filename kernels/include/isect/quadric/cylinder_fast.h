// isect/quadric/cylinder_fast.h — `cylinder.fast`: the textbook quadratic on the components
// perpendicular to the axis, in float (CylinderFast).
//
// Algorithm. A point p is on the infinite cylinder when |(p − p0) − ((p − p0)·â)·â|² = r²
// (â the unit axis). Substituting the ray o + t·d, with f = o − p0, fa = f·â and da = d·â, gives
// a·t² + 2b·t + c = 0 with
//   a = d·d − da²,   b = f·d − fa·da,   c = f·f − fa² − r²,   Δ = b² − a·c,
//   t0,1 = (−b ∓ √Δ)/a
// (J. M. Cychosz and W. N. Waggenspack, Jr., "Intersecting a Ray with a Cylinder", Graphics Gems
// IV (1994); P. Shirley and S. Marschner, "Fundamentals of Computer Graphics", ch. 4), followed by
// the axial test 0 ≤ fa + t·da ≤ |p1 − p0| and, for capped cylinders, the two cap planes
// t = (0 − fa)/da, (|p1 − p0| − fa)/da with the radial test |f⊥ + t·d⊥|² ≤ r²
// (quadric/cylinder_common.h). Every operation in float, in the units of the inputs.
//
// Conventions: quadric/cylinder_common.h (subs 0, 1 side, 2, 3 caps; unit outward normal, (u, v)).
// Boundary: the rounded roots are compared with the closed [tnear, tfar] and the rounded axial and
// radial values with the closed ranges; Δ exactly 0 is a tangent hit; rounding can turn a tangent,
// near-tangent or rim ray either way (no promise). a ≤ 0 after rounding (a ray parallel or nearly
// parallel to the axis) misses the side; da exactly 0 misses the caps.
// NaN/inf: invalid rays miss (RayK::valid). Overflowing squares (|f| ≳ 1.8e19, radii ≳ 1.8e19)
// make Δ inf or NaN, and the side is then missed or decided by inf comparisons (no promise); NaN
// roots fail the segment test, so no NaN is reported.
// Error: none promised (Contract::max_ulp < 0). a = d·d − da² cancels for rays nearly parallel to
// the axis, c = f·f − fa² − r² is rounded relative to |f|² (far origins lose the radius: at about
// 2^12 radii away its rounding is r² itself), and b² − a·c cancels near tangency; the campaign
// tables in docs/quadric.md ("Accuracy of cylinders") measure it.
// Identical bits at every width (plain IEEE operations, no FMA).
#pragma once

#include "isect/quadric/cylinder_common.h"

namespace isect {

template <int K>
struct CylinderFastKernel {
  using F = vfloat<K>;
  using B = vbool<K>;
  struct Ray {
    SphereRayBase<K> base;
  };

  static ISECT_INLINE Ray precompute(const RayK<K>& r) { return Ray{sphere_ray_base<K>(r)}; }

  static ISECT_INLINE CylinderTestResult<K> test(const Ray& ray, const CylinderK<K>& s) {
    const SphereRayBase<K>& r = ray.base;
    const F* d = r.dir;
    const F zero(0.0f);
    CylinderLocal<K> c;
    F f[3];
    for (int i = 0; i < 3; ++i) f[i] = r.org[i] - s.p0[i];
    c.fa = f[0] * s.ax[0] + f[1] * s.ax[1] + f[2] * s.ax[2];
    c.da = d[0] * s.ax[0] + d[1] * s.ax[1] + d[2] * s.ax[2];
    for (int i = 0; i < 3; ++i) {
      c.fp[i] = f[i] - c.fa * s.ax[i];
      c.dp[i] = d[i] - c.da * s.ax[i];
    }
    const F a = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) - c.da * c.da;
    const F b = (f[0] * d[0] + f[1] * d[1] + f[2] * d[2]) - c.fa * c.da;
    c.r2 = s.r * s.r;
    const F cc = ((f[0] * f[0] + f[1] * f[1] + f[2] * f[2]) - c.fa * c.fa) - c.r2;
    const F disc = b * b - a * cc;
    const B positive = a > zero;
    const B nonneg = disc >= zero;
    c.real = positive & nonneg;
    c.tangent = disc == zero;
    const F root = sqrt(max(disc, zero));
    const F den = select(positive, a, F(1.0f));
    c.t0 = (-b - root) / den;
    c.t1 = (-b + root) / den;
    c.len = s.len;
    return cylinder_hits<K>(r, s, c, F(1.0f), F(1.0f));
  }
};

/// Policy: `cylinder.fast`.
struct CylinderFast {
  template <int K>
  using Kernel = CylinderFastKernel<K>;
};

}  // namespace isect
