// isect/triangle/baldwin_weber.h — `triangle.baldwin_weber`: a precomputed per-triangle transform
// (TriangleBaldwinWeber).
//
// Algorithm. D. Baldwin and M. Weber, "Fast Ray-Triangle Intersections by Coordinate
// Transformation", Journal of Computer Graphics Techniques 5(3), 2016. On the host, once per
// triangle (baldwin_weber_precompute, float, the paper's formulas): with e1 = v1 − v0, e2 = v2 − v0
// and n = e1 × e2 (the shared normal formula), the axis k of largest |n| (strictly larger, as in
// the paper's branches: x, else y, else z) gives a 3×4 affine map whose rows are
//   b1(p) — the barycentric of v1, b2(p) — of v2, and (n·p − n·v0) / n[k] — distance along n,
// with column k of the rows equal to (0, 0, 1): the "fixed column". The kernel reads only that data:
//   dz = row2·dir, oz = row2·org + m11, t = −oz / dz (tnear ≤ t ≤ tfar),
//   h = org + t·dir, b1 = row0·h + m3, b2 = row1·h + m7, hit when b1 ≥ 0, b2 ≥ 0, b1 + b2 ≤ 1.
// The barycentric rows skip the fixed column (its entries are 0), so each row is two products and
// the offset, in the paper's order; the fixed column is chosen per lane with selects, which lets
// one code path serve one triangle broadcast and K different triangles (triangle_block.h).
// This algorithm needs t before the barycentrics, so its test holds the one division.
//
// Conventions: triangle/common.h (the normal is the shared formula, stored with the transform;
// u = b1, v = b2). Boundary: closed comparisons on the transformed, rounded coordinates; the
// transform itself is rounded to float, so the triangle it describes is not exactly the input
// (no boundary promise). dz exactly 0 misses; a triangle whose float normal is 0 (not collinear in
// double, but so small or thin that float loses it) gets an all-zero transform and is missed.
// NaN/inf: invalid rays miss; t is compared with tnear and tfar before it is used, so a NaN t
// (overflowed transform) misses; u, v and t are never NaN.
// Error bound checked by the tests: t, u, v within a few ulps of a double Möller formula on
// well-conditioned random cases (the transform's rounding dominates); no bound in general.
// Identical bits at every width.
// Reintersection: start secondary rays at offset_origin<TriangleBaldwinWeber>()
// (triangle/offset.h), δ = 2^-24·(64·L³/A + 64·M): the transform is rounded at the scale of the
// coordinates; with tnear = 0 they do not hit the triangle they leave, for triangles of
// size 2^-30 … 2^30 (tests/triangle_reintersect_test.cpp, docs/triangle.md).
#pragma once

#include <cmath>
#include <cstdint>

#include "isect/triangle/common.h"

namespace isect {

/// The precomputed transform of one triangle (the paper's 12 floats) and the shared normal.
struct BaldwinWeber {
  float m[12] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};  ///< rows b1, b2, distance; columns x, y, z, offset
  std::int32_t fixed = -1;                             ///< column with entries (0, 0, 1); −1: missed by every ray
  float ng[3] = {0, 0, 0};                             ///< (v1 − v0) × (v2 − v0), the shared formula
};

/// The paper's precomputation, in float. A collinear or non-finite triangle (is_degenerate) and one
/// whose float normal is zero get fixed = −1 and an all-zero transform.
ISECT_INLINE BaldwinWeber baldwin_weber_precompute(const Triangle& tri) {
  BaldwinWeber r;
  if (is_degenerate(tri)) return r;
  const glm::vec3 v0 = tri.v0, v1 = tri.v1, v2 = tri.v2;
  const glm::vec3 e1(v1.x - v0.x, v1.y - v0.y, v1.z - v0.z), e2(v2.x - v0.x, v2.y - v0.y, v2.z - v0.z);
  const glm::vec3 n = triangle_normal(tri);
  const float d0n = v0.x * n.x + v0.y * n.y + v0.z * n.z;
  float* m = r.m;
  if (std::fabs(n.x) > std::fabs(n.y) && std::fabs(n.x) > std::fabs(n.z)) {
    const float x1 = v1.y * v0.z - v1.z * v0.y, x2 = v2.y * v0.z - v2.z * v0.y;
    m[0] = 0.0f, m[1] = e2.z / n.x, m[2] = -e2.y / n.x, m[3] = x2 / n.x;
    m[4] = 0.0f, m[5] = -e1.z / n.x, m[6] = e1.y / n.x, m[7] = -x1 / n.x;
    m[8] = 1.0f, m[9] = n.y / n.x, m[10] = n.z / n.x, m[11] = -d0n / n.x;
    r.fixed = 0;
  } else if (std::fabs(n.y) > std::fabs(n.z)) {
    const float x1 = v1.z * v0.x - v1.x * v0.z, x2 = v2.z * v0.x - v2.x * v0.z;
    m[0] = -e2.z / n.y, m[1] = 0.0f, m[2] = e2.x / n.y, m[3] = x2 / n.y;
    m[4] = e1.z / n.y, m[5] = 0.0f, m[6] = -e1.x / n.y, m[7] = -x1 / n.y;
    m[8] = n.x / n.y, m[9] = 1.0f, m[10] = n.z / n.y, m[11] = -d0n / n.y;
    r.fixed = 1;
  } else if (std::fabs(n.z) > 0.0f) {
    const float x1 = v1.x * v0.y - v1.y * v0.x, x2 = v2.x * v0.y - v2.y * v0.x;
    m[0] = e2.y / n.z, m[1] = -e2.x / n.z, m[2] = 0.0f, m[3] = x2 / n.z;
    m[4] = -e1.y / n.z, m[5] = e1.x / n.z, m[6] = 0.0f, m[7] = -x1 / n.z;
    m[8] = n.x / n.z, m[9] = n.y / n.z, m[10] = 1.0f, m[11] = -d0n / n.z;
    r.fixed = 2;
  } else {
    return r;
  }
  r.ng[0] = n.x, r.ng[1] = n.y, r.ng[2] = n.z;
  return r;
}

/// The transform in registers, one triangle broadcast or K side by side: each barycentric row as
/// (first free column, second free column, offset), the distance row in full.
template <int K>
struct BaldwinWeberK {
  vfloat<K> r0[3], r1[3], r2[4];
  vbool<K> fixed_x, fixed_z;  ///< fixed column 0 / 2 (else 1)
  vfloat<K> ng[3];
};

/// The compact form of a transform: r0, r1 (two coefficients and the offset each), r2 (four),
/// fixed, ng — the 13 floats and one int a block stores per triangle (triangle_block.h).
struct BaldwinWeberCompact {
  float r0[3], r1[3], r2[4];
  std::int32_t fixed;
  float ng[3];
};

ISECT_INLINE BaldwinWeberCompact compact(const BaldwinWeber& b) {
  BaldwinWeberCompact c{};
  const int k = b.fixed < 0 ? 0 : b.fixed;
  const int fa = k == 0 ? 1 : 0, fb = k == 2 ? 1 : 2;  // the free columns, in order
  c.r0[0] = b.m[fa], c.r0[1] = b.m[fb], c.r0[2] = b.m[3];
  c.r1[0] = b.m[4 + fa], c.r1[1] = b.m[4 + fb], c.r1[2] = b.m[7];
  for (int i = 0; i < 4; ++i) c.r2[i] = b.m[8 + i];
  c.fixed = b.fixed;
  for (int a = 0; a < 3; ++a) c.ng[a] = b.ng[a];
  return c;
}

template <int K>
ISECT_INLINE BaldwinWeberK<K> broadcast_baldwin_weber(const BaldwinWeberCompact& c) {
  BaldwinWeberK<K> r;
  for (int i = 0; i < 3; ++i) {
    r.r0[i] = vfloat<K>(c.r0[i]);
    r.r1[i] = vfloat<K>(c.r1[i]);
    r.ng[i] = vfloat<K>(c.ng[i]);
  }
  for (int i = 0; i < 4; ++i) r.r2[i] = vfloat<K>(c.r2[i]);
  r.fixed_x = splat_mask<K>(c.fixed == 0);
  r.fixed_z = splat_mask<K>(c.fixed == 2);
  return r;
}

template <int K>
struct BaldwinWeberKernel {
  using F = vfloat<K>;
  using B = vbool<K>;
  using Shape = BaldwinWeberK<K>;
  using Ray = tri_detail::RayBase<K>;
  struct Test {
    B hit;
    F t, b1, b2;
  };

  static ISECT_INLINE Ray precompute(const RayK<K>& r) { return tri_detail::ray_base<K>(r); }

  static ISECT_INLINE Test test(const Ray& r, const Shape& s) {
    const F dz = s.r2[0] * r.dir[0] + s.r2[1] * r.dir[1] + s.r2[2] * r.dir[2];
    const F oz = s.r2[0] * r.org[0] + s.r2[1] * r.org[1] + s.r2[2] * r.org[2] + s.r2[3];
    Test h;
    h.t = -oz / dz;
    const F zero(0.0f);
    B hit = r.valid & (abs(dz) > zero) & (h.t >= r.tnear) & (h.t <= r.tfar);
    F p[3];
    for (int a = 0; a < 3; ++a) p[a] = r.org[a] + h.t * r.dir[a];
    const F pa = select(s.fixed_x, p[1], p[0]);  // first free column
    const F pb = select(s.fixed_z, p[1], p[2]);  // second free column
    h.b1 = s.r0[0] * pa + s.r0[1] * pb + s.r0[2];
    h.b2 = s.r1[0] * pa + s.r1[1] * pb + s.r1[2];
    h.hit = hit & (h.b1 >= zero) & (h.b2 >= zero) & (h.b1 + h.b2 <= F(1.0f));
    return h;
  }

  // The test compared t with tnear and tfar and b1, b2 with 0 and 1 already: nothing to clamp.
  static ISECT_INLINE F t(const Ray&, const Test& h) { return h.t; }

  static ISECT_INLINE void uv(const Ray&, const Test& h, F& u, F& v) {
    u = h.b1;
    v = h.b2;
  }

  static ISECT_INLINE void normal(const Shape& s, const Test&, F (&ng)[3]) {
    for (int a = 0; a < 3; ++a) ng[a] = s.ng[a];
  }
};

/// Policy: `triangle.baldwin_weber` / `quad.baldwin_weber`. kPrecomputed: the kernel reads
/// BaldwinWeber data (computed on the host), not the triangle.
struct TriangleBaldwinWeber {
  template <int K>
  using Kernel = BaldwinWeberKernel<K>;
  static constexpr bool kPrecomputed = true;
};

}  // namespace isect
