// isect/quadric/ellipsoid_common.h — what the ellipsoid kernels share: the ellipsoid's map to the
// unit-sphere frame, precomputed once per primitive, and the one normal and (u, v) formula.
//
// Conventions (primitives.h, docs/quadric.md "Ellipsoids"): with M the matrix whose row i is
// axes[i]/radii[i] (each entry rounded to float once, in broadcast_ellipsoid), the local point of p
// is x = M·(p − c) and the surface is |x| = 1. A ray o + t·d maps to the line g + t·h with
// g = M·(o − c) and h = M·d; h is not renormalized, so the roots t0 ≤ t1 of |g + t·h|² = 1 are
// the ray's own parameters. Root t0 is sub-index 0 (entering), t1 sub-index 1 (exiting); a tangent
// ray (the kernel's discriminant exactly 0) has one root, reported once as sub 0, as for spheres
// (quadric/sphere_common.h: the same SphereRoots → hit masks). The normal is the unit outward
// normal, whichever side the ray comes from: the gradient Mᵀ·x of |x|²/2, normalized; (u, v) are
// the longitude and polar angle of x/|x| about the local third axis (sphere_uv()).
//
// A kernel is a class template over the width K with this shape:
//   struct Ray;  static Ray precompute(const RayK<K>&);   Ray has a member `base` (SphereRayBase)
//   static SphereRoots<K> roots(const Ray&, const EllipsoidK<K>&);
#pragma once

#include "isect/quadric/sphere_common.h"

namespace isect {

/// One ellipsoid broadcast to K lanes: the centre and the map M (row i = axes[i]/radii[i]).
template <int K>
struct EllipsoidK {
  vfloat<K> c[3];
  vfloat<K> m[3][3];  ///< m[i][j] = RN(axes[i][j] / radii[i])
};

template <int K>
ISECT_INLINE EllipsoidK<K> broadcast_ellipsoid(const Ellipsoid& e) {
  EllipsoidK<K> k;
  for (int a = 0; a < 3; ++a) k.c[a] = vfloat<K>(e.center[a]);
  // Scalar code, the same at every width: one correctly rounded division per entry.
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) k.m[i][j] = vfloat<K>(e.axes[i][j] / e.radii[i]);
  return k;
}

namespace ellipsoid_detail {

/// y = M·v, row by row, in float (plain products and sums, no FMA: the same bits at every width).
template <int K>
ISECT_INLINE void map(const EllipsoidK<K>& e, const vfloat<K> (&v)[3], vfloat<K> (&y)[3]) {
  for (int i = 0; i < 3; ++i) y[i] = e.m[i][0] * v[0] + e.m[i][1] * v[1] + e.m[i][2] * v[2];
}

/// The ray's line in the unit-sphere frame: g = M·(o − c), h = M·d, in float.
template <int K>
ISECT_INLINE void unit_frame_line(const SphereRayBase<K>& r, const EllipsoidK<K>& e, vfloat<K> (&g)[3],
                                  vfloat<K> (&h)[3]) {
  const vfloat<K> f[3] = {r.org[0] - e.c[0], r.org[1] - e.c[1], r.org[2] - e.c[2]};
  map<K>(e, f, g);
  map<K>(e, r.dir, h);
}

}  // namespace ellipsoid_detail

/// The normal and (u, v) every ellipsoid variant reports at its t, computed in double from the
/// float inputs, the float map M and the reported float t: w = (o − c) + t·d, x = M·w, n = Mᵀ·x,
/// then n/|n| and x/|x| rounded to float per component; (u, v) = sphere_uv(x/|x|). n = 0 exactly
/// (only when w rounds to 0: an ellipsoid far smaller than t's rounding, traced through its
/// centre) gives +z, and so does x = 0 for (u, v).
template <int K>
ISECT_INLINE SphereFinal<K> ellipsoid_finalize(const SphereRayBase<K>& r, const EllipsoidK<K>& e, vfloat<K> t,
                                               Fields fields) {
  using D = vdouble<K>;
  using F = vfloat<K>;
  SphereFinal<K> f;
  if (!(fields & (kFieldNormal | kFieldUV))) return f;
  const D td = to_double<K>(t);
  D w[3], x[3], n[3];
  for (int a = 0; a < 3; ++a) w[a] = (to_double<K>(r.org[a]) - to_double<K>(e.c[a])) + td * to_double<K>(r.dir[a]);
  for (int i = 0; i < 3; ++i)
    x[i] = to_double<K>(e.m[i][0]) * w[0] + to_double<K>(e.m[i][1]) * w[1] + to_double<K>(e.m[i][2]) * w[2];
  for (int j = 0; j < 3; ++j)
    n[j] = to_double<K>(e.m[0][j]) * x[0] + to_double<K>(e.m[1][j]) * x[1] + to_double<K>(e.m[2][j]) * x[2];
  const D n2 = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
  const vbool<K> zero_n = n2 == D(0.0);
  const D nl = sphere_detail::sqrt_d<K>(select(zero_n, D(1.0), n2));
  for (int a = 0; a < 3; ++a) f.ng[a] = select(zero_n, F(a == 2 ? 1.0f : 0.0f), to_float<K>(n[a] / nl));
  if (fields & kFieldUV) {
    const D x2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
    const vbool<K> zero_x = x2 == D(0.0);
    const D xl = sphere_detail::sqrt_d<K>(select(zero_x, D(1.0), x2));
    F xs[3];
    for (int a = 0; a < 3; ++a) xs[a] = select(zero_x, F(a == 2 ? 1.0f : 0.0f), to_float<K>(x[a] / xl));
    sphere_uv<K>(xs, f.u, f.v);
  }
  return f;
}

/// A kernel's roots and hit masks for K rays against one ellipsoid (sphere_hits()).
template <class Policy, int K>
ISECT_INLINE SphereTestResult<K> ellipsoid_test(const typename Policy::template Kernel<K>::Ray& r,
                                                const EllipsoidK<K>& e) {
  using Kernel = typename Policy::template Kernel<K>;
  return sphere_hits<K>(r.base, Kernel::roots(r, e));
}

}  // namespace isect
