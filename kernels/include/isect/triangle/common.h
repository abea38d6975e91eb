// isect/triangle/common.h — what every triangle kernel shares: triangles in registers, the one
// normal formula, the ray precomputation they all start from, and the clamps of their outputs.
//
// Conventions (primitives.h, docs/triangle.md): ng = (v1 − v0) × (v2 − v0), not normalized and not
// flipped toward the ray; the hit point is (1 − u − v)·v0 + u·v1 + v·v2; two-sided; edges and
// vertices belong to the triangle; a ray parallel to the plane (det exactly 0, a ray inside the
// plane included) misses; the ray is the closed segment [tnear, tfar].
//
// A kernel is a class template over the width K with this shape (the variant tag names it:
// `template <int K> using Kernel = …`):
//   using Shape;                                     what it reads per triangle (TriangleK<K>, or
//                                                    precomputed data for triangle.baldwin_weber)
//   static Shape shape(const TriangleK<K>&);         optional: what it derives from the corners
//                                                    once per triangle (kernel_shape() below)
//   struct Ray;  static Ray precompute(const RayK<K>&);
//   struct Test; static Test test(const Ray&, const Shape&);          masks; `hit` is the decision
//   static vfloat<K> t(const Ray&, const Test&);                      one division, where hit
//   static void uv(const Ray&, const Test&, vfloat<K>& u, vfloat<K>& v);
//   static void normal(const Shape&, const Test&, vfloat<K> (&ng)[3]);
#pragma once

#include <glm/vec3.hpp>

#include "isect/box.h"
#include "isect/hit.h"
#include "isect/primitives.h"
#include "isect/ray.h"
#include "isect/simd/simd.h"
#include "isect/simd/vdouble.h"

namespace isect {

/// Triangle corners in registers: one triangle broadcast, or K triangles side by side.
template <int K>
struct TriangleK {
  vfloat<K> v0[3], v1[3], v2[3];
};

template <int K>
ISECT_INLINE TriangleK<K> broadcast_triangle(const Triangle& t) {
  TriangleK<K> r;
  for (int a = 0; a < 3; ++a) {
    r.v0[a] = vfloat<K>(t.v0[a]);
    r.v1[a] = vfloat<K>(t.v1[a]);
    r.v2[a] = vfloat<K>(t.v2[a]);
  }
  return r;
}

/// The geometric normal (b − a) × (c − a) in float: the one formula every variant reports, so
/// normals are the same bits whichever kernel found the hit. Plain products and subtractions.
/// Where that overflows into inf − inf (or an edge difference overflows and meets a zero), the
/// lane is recomputed with differences and products in double, which cannot overflow for float
/// inputs, then rounded to float: ±inf or a finite value, never NaN for finite vertices. Lanes without a
/// NaN keep the float formula's bits.
template <int K>
ISECT_INLINE void triangle_normal(const vfloat<K> (&a)[3], const vfloat<K> (&b)[3], const vfloat<K> (&c)[3],
                                  vfloat<K> (&ng)[3]) {
  const vfloat<K> e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const vfloat<K> e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  ng[0] = e1[1] * e2[2] - e1[2] * e2[1];
  ng[1] = e1[2] * e2[0] - e1[0] * e2[2];
  ng[2] = e1[0] * e2[1] - e1[1] * e2[0];
  const vbool<K> nan0 = is_nan(ng[0]), nan1 = is_nan(ng[1]), nan2 = is_nan(ng[2]);
  const vbool<K> overflowed = nan0 | nan1 | nan2;
  if (any(overflowed)) [[unlikely]] {
    using D = vdouble<K>;
    D d1[3], d2[3];
    for (int i = 0; i < 3; ++i) {
      const D ai = to_double<K>(a[i]);
      d1[i] = to_double<K>(b[i]) - ai;
      d2[i] = to_double<K>(c[i]) - ai;
    }
    ng[0] = select(overflowed, to_float<K>(d1[1] * d2[2] - d1[2] * d2[1]), ng[0]);
    ng[1] = select(overflowed, to_float<K>(d1[2] * d2[0] - d1[0] * d2[2]), ng[1]);
    ng[2] = select(overflowed, to_float<K>(d1[0] * d2[1] - d1[1] * d2[0]), ng[2]);
  }
}

/// The shape Kernel reads for the triangle t in registers: t itself, or what the kernel's
/// `shape()` derives from it. Built once per triangle, so that a loop over rays with one triangle
/// does the per-triangle arithmetic once, not in every packet.
template <class Kernel, int K>
ISECT_INLINE typename Kernel::Shape kernel_shape(const TriangleK<K>& t) {
  if constexpr (requires { Kernel::shape(t); }) return Kernel::shape(t);
  else return t;
}

/// The normal of one triangle, on the host (the same bits as the K-wide formula).
ISECT_INLINE glm::vec3 triangle_normal(const Triangle& t) {
  const float a[3] = {t.v0.x, t.v0.y, t.v0.z}, b[3] = {t.v1.x, t.v1.y, t.v1.z}, c[3] = {t.v2.x, t.v2.y, t.v2.z};
  float ng[3];
  triangle_normal<1>(a, b, c, ng);
  return glm::vec3(ng[0], ng[1], ng[2]);
}

namespace tri_detail {

template <int K>
ISECT_INLINE void cross(const vfloat<K> (&a)[3], const vfloat<K> (&b)[3], vfloat<K> (&r)[3]) {
  r[0] = a[1] * b[2] - a[2] * b[1];
  r[1] = a[2] * b[0] - a[0] * b[2];
  r[2] = a[0] * b[1] - a[1] * b[0];
}
/// (a.x·b.x + a.y·b.y) + a.z·b.z, always in this order.
template <int K>
ISECT_INLINE vfloat<K> dot(const vfloat<K> (&a)[3], const vfloat<K> (&b)[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
template <int K>
ISECT_INLINE void sub(const vfloat<K> (&a)[3], const vfloat<K> (&b)[3], vfloat<K> (&r)[3]) {
  for (int i = 0; i < 3; ++i) r[i] = a[i] - b[i];
}

/// The ray as every triangle kernel reads it: canonical direction (ray.h), the segment, validity.
template <int K>
struct RayBase {
  vfloat<K> org[3], dir[3], tnear, tfar;
  vbool<K> valid;
};
template <int K>
ISECT_INLINE RayBase<K> ray_base(const RayK<K>& r) {
  RayBase<K> b;
  for (int a = 0; a < 3; ++a) {
    b.org[a] = r.org[a];
    b.dir[a] = canonical_dir<K>(r.dir[a]);
  }
  b.tnear = r.tnear;
  b.tfar = r.tfar;
  b.valid = r.valid;
  return b;
}

/// 0 < |det| ≤ max float: a det of zero is a ray parallel to the plane; an infinite (or NaN) det
/// means the products overflowed and nothing the kernel computes from it is meaningful.
template <int K>
ISECT_INLINE vbool<K> usable_det(vfloat<K> adet) {
  return (adet > vfloat<K>(0.0f)) & (adet <= vfloat<K>(kMaxFloat));
}

/// t moved into [tnear, tfar]: the division after a division-free interval test can round one ulp
/// past an end. A NaN t (0/0 of an overflowed case) becomes tnear: max() keeps its second operand.
template <int K>
ISECT_INLINE vfloat<K> clamp_t(vfloat<K> t, vfloat<K> tnear, vfloat<K> tfar) {
  return min(max(t, tnear), tfar);
}
/// A barycentric moved into [0, 1]; NaN becomes 0 (only overflowed cases produce one).
template <int K>
ISECT_INLINE vfloat<K> clamp_unit(vfloat<K> x) {
  return min(max(x, vfloat<K>(0.0f)), vfloat<K>(1.0f));
}

}  // namespace tri_detail

/// Results of the kernels' finalize step: only the fields asked for are written.
template <int K>
struct TriangleFinal {
  vfloat<K> ng[3];
  vfloat<K> u, v;
};

}  // namespace isect
