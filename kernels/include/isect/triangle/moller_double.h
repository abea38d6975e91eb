// isect/triangle/moller_double.h — `triangle.moller_double`: Möller–Trumbore evaluated in double on
// float inputs (TriangleMollerDouble).
//
// Algorithm. The formulas of triangle/moller.h (Möller & Trumbore, JGT 2(1), 1997), with every
// input widened exactly to double and every operation in double (vdouble<K>, simd/vdouble.h); the
// decision uses the same division-free sign tests, in double; t = T / |det|, u, v are divided in
// double and rounded to float once.
//
// Conventions: triangle/common.h (ng = (v1 − v0) × (v2 − v0) in float by the shared formula,
// u weights v1, v weights v2, two-sided).
// Boundary: closed comparisons in double. The 29 extra bits make boundary misjudgements far rarer
// than in float but do not remove them (no promise). det exactly 0 in double misses.
// NaN/inf: invalid rays miss. Float inputs cannot overflow double products (|x|³ ≤ 2^384), so no
// NaN arises for finite inputs; t is still clamped into [tnear, tfar] after rounding to float.
// Error bound checked by the tests: t within 1 ulp of the correctly rounded t (measured against a
// long-double formula) for well-conditioned hits; no bound for grazing or far-origin cases, where
// the double numerators cancel too. Identical bits at every width.
// Reintersection: start secondary rays at offset_origin<TriangleMollerDouble>()
// (triangle/offset.h), δ = 2^-24·(2^-16·L³/A + 2^-20·M), little more than rounding the origin
// outward; with tnear = 0 they do not hit the triangle they leave, at every size from 2^-60 to 2^60
// (tests/triangle_reintersect_test.cpp, docs/triangle.md).
#pragma once

#include "isect/simd/vdouble.h"
#include "isect/triangle/common.h"

namespace isect {

template <int K>
struct MollerDoubleKernel {
  using F = vfloat<K>;
  using D = vdouble<K>;
  using B = vbool<K>;
  /// The float corners (for the shared normal formula) and what test() needs of the triangle in
  /// double: v0 and the edges, widened and subtracted once per triangle (kernel_shape()) instead of
  /// in every packet. Float differences are exact in double, so the bits are those of widening in
  /// test().
  struct Shape : TriangleK<K> {
    D dv0[3], e1[3], e2[3];
  };
  struct Ray {
    D org[3], dir[3], tnear, tfar;
    F tnear_f, tfar_f;
    B valid;
  };
  struct Test {
    B hit;
    D U, V, T, adet;  ///< numerators with the sign of det folded in, and |det|
  };

  static ISECT_INLINE void widen(const F (&x)[3], D (&r)[3]) {
    for (int a = 0; a < 3; ++a) r[a] = to_double<K>(x[a]);
  }
  static ISECT_INLINE void cross(const D (&a)[3], const D (&b)[3], D (&r)[3]) {
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
  }
  static ISECT_INLINE D dot(const D (&a)[3], const D (&b)[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

  static ISECT_INLINE Ray precompute(const RayK<K>& rk) {
    const tri_detail::RayBase<K> b = tri_detail::ray_base<K>(rk);
    Ray r;
    widen(b.org, r.org);
    widen(b.dir, r.dir);
    r.tnear = to_double<K>(b.tnear);
    r.tfar = to_double<K>(b.tfar);
    r.tnear_f = b.tnear;
    r.tfar_f = b.tfar;
    r.valid = b.valid;
    return r;
  }

  static ISECT_INLINE Shape shape(const TriangleK<K>& t) {
    Shape sh;
    static_cast<TriangleK<K>&>(sh) = t;
    D v1[3], v2[3];
    widen(t.v0, sh.dv0);
    widen(t.v1, v1);
    widen(t.v2, v2);
    for (int a = 0; a < 3; ++a) {
      sh.e1[a] = v1[a] - sh.dv0[a];
      sh.e2[a] = v2[a] - sh.dv0[a];
    }
    return sh;
  }

  static ISECT_INLINE Test test(const Ray& r, const Shape& tri) {
    const D (&e1)[3] = tri.e1;
    const D (&e2)[3] = tri.e2;
    D s[3], p[3], q[3];
    for (int a = 0; a < 3; ++a) s[a] = r.org[a] - tri.dv0[a];
    cross(r.dir, e2, p);
    const D det = dot(e1, p);
    cross(s, e1, q);
    const D zero(0.0);
    Test h;
    h.adet = abs(det);
    // The numerators times sign(det), exactly (sign bits only). For det = ±0 (and NaN, which finite
    // inputs cannot produce) the sign is arbitrary, but such lanes miss by adet > 0.
    h.U = xorsign(dot(s, p), det);
    h.V = xorsign(dot(r.dir, q), det);
    h.T = xorsign(dot(e2, q), det);
    h.hit = r.valid & (h.adet > zero) & (h.U >= zero) & (h.V >= zero) & (h.U + h.V <= h.adet) &
            (h.T >= h.adet * r.tnear) & (h.T <= h.adet * r.tfar);
    return h;
  }

  static ISECT_INLINE F t(const Ray& r, const Test& h) {
    return tri_detail::clamp_t<K>(to_float<K>(h.T / h.adet), r.tnear_f, r.tfar_f);
  }

  static ISECT_INLINE void uv(const Ray&, const Test& h, F& u, F& v) {
    u = tri_detail::clamp_unit<K>(to_float<K>(h.U / h.adet));
    v = tri_detail::clamp_unit<K>(to_float<K>(h.V / h.adet));
  }

  static ISECT_INLINE void normal(const Shape& tri, const Test&, F (&ng)[3]) { triangle_normal<K>(tri.v0, tri.v1, tri.v2, ng); }
};

/// Policy: `triangle.moller_double` / `quad.moller_double`.
struct TriangleMollerDouble {
  template <int K>
  using Kernel = MollerDoubleKernel<K>;
  static constexpr bool kPrecomputed = false;
};

}  // namespace isect
