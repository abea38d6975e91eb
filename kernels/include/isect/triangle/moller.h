// isect/triangle/moller.h — `triangle.moller`: Möller–Trumbore in float (TriangleMoller).
//
// Algorithm. T. Möller and B. Trumbore, "Fast, Minimum Storage Ray/Triangle Intersection", Journal
// of Graphics Tools 2(1), 1997. With e1 = v1 − v0, e2 = v2 − v0, s = org − v0, p = dir × e2,
// q = s × e1: det = e1·p, u = s·p / det, v = dir·q / det, t = e2·q / det.
// Test (no division, as Embree's MoellerTrumboreIntersector splits it): the numerators take the sign
// of det (xorsign) so that U = |det|·u, V = |det|·v, T = |det|·t, and the hit is
//   0 < |det| ≤ max float, U ≥ 0, V ≥ 0, U + V ≤ |det|, |det|·tnear ≤ T ≤ |det|·tfar.
// Finalize: t = T / |det|, u = U / |det|, v = V / |det| for the lanes that survived.
//
// Conventions: triangle/common.h (ng = (v1 − v0) × (v2 − v0), u weights v1, v weights v2, two-sided).
// Boundary: every comparison is closed, so an edge, a vertex, tnear or tfar that the *rounded*
// numerators reach exactly is a hit; rounding can move a boundary case either way (no promise).
// det exactly 0 (parallel ray, a ray inside the plane, a zero direction) misses.
// NaN/inf: invalid rays miss (RayK::valid). A det that overflows (|coordinates|² beyond float range)
// misses; t is clamped into [tnear, tfar] and u, v into [0, 1], so no NaN is reported.
// Error bound checked by the tests: t, u, v within a few ulps of a double-precision Möller formula
// on well-conditioned random cases (tests/triangle_kernels_test.cpp); no bound in general (t's
// numerator cancels for origins far from the triangle). Identical bits at every width.
// Reintersection: start secondary rays at offset_origin<TriangleMoller>() (triangle/offset.h), δ =
// 2^-24·(64·L³/A + 2^-20·M); with tnear = 0 they do not hit the triangle they leave, for triangles
// of size 2^-30 … 2^30 (tests/triangle_reintersect_test.cpp, docs/triangle.md).
#pragma once

#include "isect/triangle/common.h"

namespace isect {

template <int K>
struct MollerKernel {
  using F = vfloat<K>;
  using B = vbool<K>;
  using Shape = TriangleK<K>;
  using Ray = tri_detail::RayBase<K>;
  struct Test {
    B hit;
    F U, V, T, adet;  ///< numerators with the sign of det folded in, and |det|
  };

  static ISECT_INLINE Ray precompute(const RayK<K>& r) { return tri_detail::ray_base<K>(r); }

  static ISECT_INLINE Test test(const Ray& r, const Shape& tri) {
    using namespace tri_detail;
    F e1[3], e2[3], s[3], p[3], q[3];
    sub<K>(tri.v1, tri.v0, e1);
    sub<K>(tri.v2, tri.v0, e2);
    cross<K>(r.dir, e2, p);
    const F det = dot<K>(e1, p);
    sub<K>(r.org, tri.v0, s);
    cross<K>(s, e1, q);
    Test h;
    h.adet = abs(det);
    h.U = xorsign(dot<K>(s, p), det);
    h.V = xorsign(dot<K>(r.dir, q), det);
    h.T = xorsign(dot<K>(e2, q), det);
    const F zero(0.0f);
    const B det_ok = usable_det<K>(h.adet);
    h.hit = r.valid & det_ok & (h.U >= zero) & (h.V >= zero) & (h.U + h.V <= h.adet) &
            (h.T >= h.adet * r.tnear) & (h.T <= h.adet * r.tfar);
    return h;
  }

  static ISECT_INLINE F t(const Ray& r, const Test& h) { return tri_detail::clamp_t<K>(h.T / h.adet, r.tnear, r.tfar); }

  static ISECT_INLINE void uv(const Ray&, const Test& h, F& u, F& v) {
    u = tri_detail::clamp_unit<K>(h.U / h.adet);
    v = tri_detail::clamp_unit<K>(h.V / h.adet);
  }

  static ISECT_INLINE void normal(const Shape& tri, const Test&, F (&ng)[3]) { triangle_normal<K>(tri.v0, tri.v1, tri.v2, ng); }
};

/// Policy: `triangle.moller` / `quad.moller`.
struct TriangleMoller {
  template <int K>
  using Kernel = MollerKernel<K>;
  static constexpr bool kPrecomputed = false;
};

}  // namespace isect
