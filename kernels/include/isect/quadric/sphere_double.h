// isect/quadric/sphere_double.h — `sphere.double`: the stable formulation of sphere_stable.h
// evaluated in double on the float inputs (SphereDouble).
//
// Algorithm. Haines, Günther & Akenine-Möller, Ray Tracing Gems (2019), ch. 7, as in
// quadric/sphere_stable.h: f = o − c, a = d·d, b' = f·d, c' = f·f − r², l = f − (b'/a)·d,
// Δ' = a·(r² − l·l), q = −(b' + sign(b')·√Δ'), roots c'/q and q/a; every input widened exactly to
// double and every operation in double (vdouble<K>). The roots are compared with [tnear, tfar] in
// double and rounded to float once; rounding to nearest is monotonic and the ends are floats, so
// a root in the segment stays in it after rounding.
//
// Conventions: quadric/sphere_common.h (t0 ≤ t1 are subs 0 and 1, tangent = Δ' exactly 0 in
// double, unit outward normal by the shared formula, (u, v) longitude / polar angle about +z).
// Boundary: closed comparisons in double; the extra 29 bits make wrong tangency and end-point
// decisions much rarer than in float but do not remove them (no promise).
// NaN/inf: invalid rays miss. For finite float inputs nothing overflows or underflows in double
// (|f|² ≤ 2^257, a ≥ 2^-252 for a normal direction component), so the only misses besides a
// negative Δ' are a zero direction (a = 0; subnormal components are zeros, ray.h).
// Error: no ulp bound is claimed (Contract::max_ulp < 0): for well-conditioned hits t is the
// correctly rounded root or one ulp from it (tests/sphere_kernels_test.cpp compares with a long
// double evaluation), but near-tangent roots and origins beyond about 2^29 radii away lose the
// margin. The exact-reference tables are in docs/quadric.md ("Accuracy").
// Identical bits at every width.
#pragma once

#include "isect/quadric/sphere_common.h"

namespace isect {

template <int K>
struct SphereDoubleKernel {
  using F = vfloat<K>;
  using D = vdouble<K>;
  using B = vbool<K>;
  struct Ray {
    SphereRayBase<K> base;
    D org[3], dir[3], tnear, tfar, a;
  };

  static ISECT_INLINE Ray precompute(const RayK<K>& rk) {
    Ray r;
    r.base = sphere_ray_base<K>(rk);
    for (int i = 0; i < 3; ++i) {
      r.org[i] = to_double<K>(r.base.org[i]);
      r.dir[i] = to_double<K>(r.base.dir[i]);
    }
    r.tnear = to_double<K>(r.base.tnear);
    r.tfar = to_double<K>(r.base.tfar);
    r.a = r.dir[0] * r.dir[0] + r.dir[1] * r.dir[1] + r.dir[2] * r.dir[2];
    return r;
  }

  static ISECT_INLINE SphereRoots<K> roots(const Ray& r, const SphereK<K>& s) {
    const D* d = r.dir;
    const D rad = to_double<K>(s.r);
    D f[3];
    for (int i = 0; i < 3; ++i) f[i] = r.org[i] - to_double<K>(s.c[i]);
    const D a = r.a;
    const D b = f[0] * d[0] + f[1] * d[1] + f[2] * d[2];
    const D c = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]) - rad * rad;
    const D zero(0.0);
    const vbool<K> moving = a > zero;
    const D k = b / select(moving, a, D(1.0));
    const D l[3] = {f[0] - k * d[0], f[1] - k * d[1], f[2] - k * d[2]};
    const D disc = a * (rad * rad - (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]));
    const vbool<K> real = moving & (disc >= zero);
    const D root = sphere_detail::sqrt_d<K>(select(real, disc, zero));
    const D q = select(b < zero, root - b, -(b + root));
    const D tq = q / select(moving, a, D(1.0));
    const vbool<K> q_nonzero = !(q == zero);
    const D tc = select(q_nonzero, c / select(q_nonzero, q, D(1.0)), tq);
    const vbool<K> tangent = disc == zero;
    const D t0 = select(tangent | (tq < tc), tq, tc);
    const D t1 = select(tangent | (tq > tc), tq, tc);
    // The segment test in double, then one rounding per root. Lanes whose root is outside the
    // segment get a NaN so that sphere_hits() (the float comparisons) rejects them too.
    const D nan(__builtin_nan(""));
    const D lo = r.tnear, hi = r.tfar;
    SphereRoots<K> res;
    res.real = real;
    res.tangent = tangent;
    res.t0 = to_float<K>(select((t0 >= lo) & (t0 <= hi), t0, nan));
    res.t1 = to_float<K>(select((t1 >= lo) & (t1 <= hi), t1, nan));
    return res;
  }
};

/// Policy: `sphere.double`.
struct SphereDouble {
  template <int K>
  using Kernel = SphereDoubleKernel<K>;
};

}  // namespace isect
