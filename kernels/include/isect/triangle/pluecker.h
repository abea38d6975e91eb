// isect/triangle/pluecker.h — `triangle.pluecker`: edge functions relative to the ray origin
// (TrianglePluecker).
//
// Algorithm. The Plücker-coordinate test (K. Shoemake, "Plücker Coordinate Tutorial", Ray Tracing
// News 11(1), 1998) in the form Embree uses for its robust mode (I. Wald et al., "Embree: A Kernel
// Framework for Efficient CPU Ray Tracing", ACM TOG 33(4), 2014; Embree's
// triangle_intersector_pluecker.h). The vertices are moved by −org (a, b, c); the edge function of the
// directed edge x → y is
//   f(x, y) = ((x − y) × (x + y)) · dir  = 2 (x × y) · dir,
// and U = f(c, a), V = f(a, b), W = f(b, c) are 2·det times the barycentrics of v1, v2 and v0.
// The hit needs U, V, W all ≥ 0 or all ≤ 0 (two-sided) and U + V + W ≠ 0; then, with
// ng = (v1 − v0) × (v2 − v0) (the shared formula, computed once per triangle into the Shape) and
// den = ng·dir, T = a·ng is tested division-free against |den|·tnear … |den|·tfar with the sign
// of den folded in, and t = T / den, u = U / (U + V + W), v = V / (U + V + W).
//
// Why this form: a neighbour that shares the edge x → y (it runs it as y → x) computes f(y, x) from
// the same floats, and y − x = −(x − y), y + x = x + y exactly, so its edge value is exactly the
// negation: along a shared edge one of the two triangles always passes the sign test (zero passes
// both). That is all it promises: at a shared vertex the edge values are independent roundings and a
// ray can pass between the triangles of the fan (tests print how often), and a single triangle's
// boundary is judged with rounded edge values (no false-miss or false-hit promise). Embree adds a
// relative epsilon to the sign test; this kernel keeps the exact-zero boundary of isect's semantics.
//
// Conventions: triangle/common.h. Boundary: closed comparisons on rounded values.
// NaN/inf: invalid rays miss; den or U + V + W overflowing (|coordinates − org|² beyond float range)
// misses; t, u, v are clamped (common.h), so no NaN is reported.
// Error bound checked by the tests: t, u, v within a few ulps of a double Möller formula on
// well-conditioned random cases; no bound in general. Identical bits at every width.
// Reintersection: start secondary rays at offset_origin<TrianglePluecker>() (triangle/offset.h), δ
// = 2^-24·(64·L³/A + 2^-20·M); with tnear = 0 they do not hit the triangle they leave, for
// triangles of size 2^-30 … 2^30 (tests/triangle_reintersect_test.cpp, docs/triangle.md).
#pragma once

#include "isect/triangle/common.h"

namespace isect {

template <int K>
struct PlueckerKernel {
  using F = vfloat<K>;
  using B = vbool<K>;
  /// The corners and the normal, which depends on the triangle only and is computed once per
  /// triangle (kernel_shape()).
  struct Shape : TriangleK<K> {
    F ng[3];
  };
  using Ray = tri_detail::RayBase<K>;
  struct Test {
    B hit;
    F U, V, uvw;  ///< edge functions of v1 and v2, and their sum with W
    F T, aden;    ///< (v0 − org)·ng with the sign of den folded in, and |den|
  };

  static ISECT_INLINE Shape shape(const TriangleK<K>& t) {
    Shape s;
    static_cast<TriangleK<K>&>(s) = t;
    triangle_normal<K>(t.v0, t.v1, t.v2, s.ng);
    return s;
  }

  /// f(x, y) = ((x − y) × (x + y))·dir.
  static ISECT_INLINE F edge(const F (&x)[3], const F (&y)[3], const F (&dir)[3]) {
    F e[3], s[3], c[3];
    for (int a = 0; a < 3; ++a) {
      e[a] = x[a] - y[a];
      s[a] = x[a] + y[a];
    }
    tri_detail::cross<K>(e, s, c);
    return tri_detail::dot<K>(c, dir);
  }

  static ISECT_INLINE Ray precompute(const RayK<K>& r) { return tri_detail::ray_base<K>(r); }

  static ISECT_INLINE Test test(const Ray& r, const Shape& tri) {
    using namespace tri_detail;
    F a[3], b[3], c[3];
    sub<K>(tri.v0, r.org, a);
    sub<K>(tri.v1, r.org, b);
    sub<K>(tri.v2, r.org, c);
    Test h;
    h.U = edge(c, a, r.dir);
    h.V = edge(a, b, r.dir);
    const F W = edge(b, c, r.dir);
    h.uvw = h.U + h.V + W;
    const F zero(0.0f);
    const B same_sign = ((h.U >= zero) & (h.V >= zero) & (W >= zero)) | ((h.U <= zero) & (h.V <= zero) & (W <= zero));
    const F den = dot<K>(tri.ng, r.dir);
    h.aden = abs(den);
    h.T = xorsign(dot<K>(a, tri.ng), den);
    const B uvw_ok = usable_det<K>(abs(h.uvw)), den_ok = usable_det<K>(h.aden);
    h.hit = r.valid & same_sign & uvw_ok & den_ok & (h.T >= h.aden * r.tnear) &
            (h.T <= h.aden * r.tfar);
    return h;
  }

  static ISECT_INLINE F t(const Ray& r, const Test& h) { return tri_detail::clamp_t<K>(h.T / h.aden, r.tnear, r.tfar); }

  static ISECT_INLINE void uv(const Ray&, const Test& h, F& u, F& v) {
    u = tri_detail::clamp_unit<K>(h.U / h.uvw);
    v = tri_detail::clamp_unit<K>(h.V / h.uvw);
  }

  static ISECT_INLINE void normal(const Shape& tri, const Test&, F (&ng)[3]) {
    for (int a = 0; a < 3; ++a) ng[a] = tri.ng[a];
  }
};

/// Policy: `triangle.pluecker` / `quad.pluecker`.
struct TrianglePluecker {
  template <int K>
  using Kernel = PlueckerKernel<K>;
  static constexpr bool kPrecomputed = false;
};

}  // namespace isect
