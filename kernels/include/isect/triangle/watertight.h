// isect/triangle/watertight.h — `triangle.watertight`: Woop, Benthin & Wald's watertight test
// (TriangleWatertight).
//
// Algorithm. S. Woop, C. Benthin and I. Wald, "Watertight Ray/Triangle Intersection", Journal of
// Computer Graphics Techniques 2(1), 2013. Per ray: kz = the axis of largest |dir| (ties: lowest
// axis), kx = kz + 1, ky = kx + 1 (mod 3); Sx = dir[kx]/dir[kz], Sy = dir[ky]/dir[kz],
// Sz = 1/dir[kz]. (The paper also swaps kx and ky when dir[kz] < 0, so that the sign of U, V, W
// keeps the triangle's winding for back-face culling. The test here is two-sided: the swap would
// negate U, V, W, det and T exactly, each a difference or sum of the same rounded products taken
// the other way round, and leave every decision and t = T/det, u = V/det, v = W/det as they are,
// but for the sign of a t that is exactly 0; at K = 16 its per-lane mask logic was a large share of
// the precompute.) Per triangle: A, B, C = v0, v1,
// v2 − org; sheared Ax = A[kx] − Sx·A[kz], Ay = A[ky] − Sy·A[kz] (likewise B, C); 2-D edge functions
//   U = Cx·By − Cy·Bx,  V = Ax·Cy − Ay·Cx,  W = Bx·Ay − By·Ax
// (plain products and one subtraction each: no FMA, so the presence of an FMA unit cannot change
// them). If any of U, V, W is exactly 0, all three are recomputed with the products in double and
// rounded to float, as in the paper. Hit: U, V, W all ≥ 0 or all ≤ 0 (two-sided), det = U + V + W
// ≠ 0, and T = U·Az + V·Bz + W·Cz (Az = Sz·A[kz], …) within |det|·tnear … |det|·tfar with the sign
// of det folded in. Finalize: t = T / det, u = V / det (weight of v1), v = W / det (weight of v2).
// Several rays at once: kx, ky, kz differ per lane, so the permutation is done with selects.
//
// Contract (the paper's argument): a float edge function either has the sign of the exact
// expression in the sheared float coordinates or is 0 (rounding is monotone, so RN(a·b) ≥ RN(c·d)
// whenever a·b > c·d). A 0 passes the sign test on both sides, which is what closes the gaps; the
// double fallback then gives it its exact sign (it stays 0 if that underflows in float), so a ray
// beside an edge is not counted for both triangles.
// The coordinates of a vertex are the same floats in every triangle that shares it, and a shared
// edge's function in the neighbour has the same products subtracted the other way round, so the two
// triangles see exactly opposite signs: no ray through the interior of a closed mesh with shared
// vertices passes between its triangles, at edges and at vertices. It holds while nothing
// overflows: |v − org| below about 2^62 and det·t below float max (a tiny |dir| makes t, and T,
// large). It is watertightness, not exactness: the shear rounds the vertices, so a ray that exactly
// touches an edge can be judged a miss (no never-false-miss promise).
//
// Conventions: triangle/common.h. Boundary: closed; a point on an edge (edge function 0) is a hit.
// NaN/inf: invalid rays and zero directions miss; overflowed det misses; t, u, v are clamped
// (common.h), so no NaN is reported.
// Error bound checked by the tests: t, u, v within a few ulps of a double Möller formula on
// well-conditioned random cases; no bound in general. Identical bits at every width.
// Reintersection: start secondary rays at offset_origin<TriangleWatertight>() (triangle/offset.h),
// δ = 2^-24·(64·L³/A + 2^-20·M); with tnear = 0 they do not hit the triangle they leave, for
// triangles of size 2^-30 … 2^30 (tests/triangle_reintersect_test.cpp, docs/triangle.md).
#pragma once

#include "isect/simd/vdouble.h"
#include "isect/triangle/common.h"

namespace isect {

template <int K>
struct WatertightKernel {
  using F = vfloat<K>;
  using B = vbool<K>;
  using D = vdouble<K>;
  using Shape = TriangleK<K>;
  struct Ray {
    F org[3];
    B x0, x1, y0, y1, z0, z1;  ///< kx == 0, kx == 1, ky == 0, … per lane
    F Sx, Sy, Sz, tnear, tfar;
    B valid;
  };
  struct Test {
    B hit;
    F V, W, T, det;
  };

  /// c[k] where k is 0 (m0), 1 (m1) or 2 (neither), lane by lane.
  static ISECT_INLINE F pick(const F (&c)[3], B m0, B m1) { return select(m0, c[0], select(m1, c[1], c[2])); }

  static ISECT_INLINE Ray precompute(const RayK<K>& rk) {
    const tri_detail::RayBase<K> b = tri_detail::ray_base<K>(rk);
    Ray r;
    for (int a = 0; a < 3; ++a) r.org[a] = b.org[a];
    const F ax = abs(b.dir[0]), ay = abs(b.dir[1]), az = abs(b.dir[2]);
    const B kz0 = (ax >= ay) & (ax >= az);
    const B kz1 = (!kz0) & (ay >= az);
    const B kz2 = !(kz0 | kz1);
    const F dz = pick(b.dir, kz0, kz1);
    // kx = kz + 1, ky = kz + 2 (mod 3), whatever the sign of dir[kz]: (1, 2), (2, 0), (0, 1).
    r.z0 = kz0;
    r.z1 = kz1;
    r.x0 = kz2;
    r.x1 = kz0;
    r.y0 = kz1;
    r.y1 = kz2;
    r.Sx = pick(b.dir, r.x0, r.x1) / dz;
    r.Sy = pick(b.dir, r.y0, r.y1) / dz;
    r.Sz = F(1.0f) / dz;
    r.tnear = b.tnear;
    r.tfar = b.tfar;
    // A zero direction (dir[kz] = 0) is parallel to every plane.
    r.valid = b.valid & (abs(dz) > F(0.0f));
    return r;
  }

  static ISECT_INLINE Test test(const Ray& r, const Shape& tri) {
    F A[3], Bv[3], C[3];
    tri_detail::sub<K>(tri.v0, r.org, A);
    tri_detail::sub<K>(tri.v1, r.org, Bv);
    tri_detail::sub<K>(tri.v2, r.org, C);
    const F Akz = pick(A, r.z0, r.z1), Bkz = pick(Bv, r.z0, r.z1), Ckz = pick(C, r.z0, r.z1);
    const F Ax = pick(A, r.x0, r.x1) - r.Sx * Akz, Ay = pick(A, r.y0, r.y1) - r.Sy * Akz;
    const F Bx = pick(Bv, r.x0, r.x1) - r.Sx * Bkz, By = pick(Bv, r.y0, r.y1) - r.Sy * Bkz;
    const F Cx = pick(C, r.x0, r.x1) - r.Sx * Ckz, Cy = pick(C, r.y0, r.y1) - r.Sy * Ckz;
    F U = Cx * By - Cy * Bx;
    F V = Ax * Cy - Ay * Cx;
    F W = Bx * Ay - By * Ax;
    const F zero(0.0f);
    const B on_edge = r.valid & ((U == zero) | (V == zero) | (W == zero));
    if (any(on_edge)) [[unlikely]] {
      const D ax = to_double<K>(Ax), ay = to_double<K>(Ay), bx = to_double<K>(Bx), by = to_double<K>(By);
      const D cx = to_double<K>(Cx), cy = to_double<K>(Cy);
      U = select(on_edge, to_float<K>(cx * by - cy * bx), U);
      V = select(on_edge, to_float<K>(ax * cy - ay * cx), V);
      W = select(on_edge, to_float<K>(bx * ay - by * ax), W);
    }
    const B same_sign = ((U >= zero) & (V >= zero) & (W >= zero)) | ((U <= zero) & (V <= zero) & (W <= zero));
    Test h;
    h.det = U + V + W;
    h.V = V;
    h.W = W;
    const F Az = r.Sz * Akz, Bz = r.Sz * Bkz, Cz = r.Sz * Ckz;
    h.T = U * Az + V * Bz + W * Cz;
    const F adet = abs(h.det);
    const F Tn = xorsign(h.T, h.det);
    const B det_ok = tri_detail::usable_det<K>(adet);
    h.hit = r.valid & same_sign & det_ok & (Tn >= adet * r.tnear) & (Tn <= adet * r.tfar);
    return h;
  }

  static ISECT_INLINE F t(const Ray& r, const Test& h) { return tri_detail::clamp_t<K>(h.T / h.det, r.tnear, r.tfar); }

  static ISECT_INLINE void uv(const Ray&, const Test& h, F& u, F& v) {
    u = tri_detail::clamp_unit<K>(h.V / h.det);
    v = tri_detail::clamp_unit<K>(h.W / h.det);
  }

  static ISECT_INLINE void normal(const Shape& tri, const Test&, F (&ng)[3]) { triangle_normal<K>(tri.v0, tri.v1, tri.v2, ng); }
};

/// Policy: `triangle.watertight` / `quad.watertight` (the defaults).
struct TriangleWatertight {
  template <int K>
  using Kernel = WatertightKernel<K>;
  static constexpr bool kPrecomputed = false;
};

}  // namespace isect
