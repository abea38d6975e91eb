// isect/quadric/planar.h — ray–disk and ray–plane kernels: `disk.fast`, `disk.stable` (the
// default), `plane.fast`, `plane.stable` (the default).
//
// Usage (one ray, one disk or plane):
//   isect::PlanarHit h = isect::intersect_disk<isect::DiskStable>(ray, disk);
//   if (h.hit) … h.t, h.ng (unit normal), h.u, h.v …
//   isect::PlanarHit p = isect::intersect_plane<isect::PlaneStable>(ray, plane);
// Packets of K rays: load_rays<K>() → Kernel::precompute() → Kernel::test(ray, broadcast_disk<K>())
// → planar_finalize<K, kDisk>(), with `using Kernel = typename Policy::template Kernel<K>`.
//
// Each variant's header states its algorithm, citation, boundary and NaN behaviour and error
// bound; quadric/planar_common.h the shared conventions. Summary:
//   policy                    header                    formulation
//   DiskFast, PlaneFast       quadric/planar_fast.h     t = num/den and the rim test in float
//   DiskStable, PlaneStable   quadric/planar_stable.h   the same in double on the float inputs, t
//                                                       rounded once; ≤ 1 ulp from RN(t) when both
//                                                       dot products are well conditioned
// All: a two-sided surface, one root (sub 0), closed interval [tnear, tfar], a disk's rim belongs
// to it, a ray parallel to the plane misses, invalid rays and degenerate primitives miss, no NaN t,
// identical bits at every width. docs/quadric.md, "Disks and planes".
#pragma once

#include "isect/quadric/planar_common.h"
#include "isect/quadric/planar_fast.h"
#include "isect/quadric/planar_stable.h"

namespace isect {

/// One ray against one disk or plane, with the fields of the hit.
struct PlanarHit {
  bool hit = false;
  float t = 0.0f;  ///< 0 where not a hit
  glm::vec3 ng{0.0f};
  float u = 0.0f, v = 0.0f;
};

namespace planar_detail {
template <class Policy, class P>
inline PlanarHit intersect_one(const Ray& ray, const P& prim) {
  using Kernel = typename Policy::template Kernel<1>;
  PlanarHit out;
  if (is_degenerate(prim)) return out;
  const typename Kernel::Ray r = Kernel::precompute(broadcast_ray<1>(ray));
  const PlanarK<1> s = broadcast_planar<1>(prim);
  const PlanarTestResult<1> h = Kernel::test(r, s);
  if (!h.hit) return out;
  const PlanarFinal<1> f = planar_finalize<1, Policy::kDisk>(r.base, s, h.t, kFieldNormal | kFieldUV);
  out.hit = true;
  out.t = h.t;
  out.ng = glm::vec3(f.ng[0], f.ng[1], f.ng[2]);
  out.u = f.u;
  out.v = f.v;
  return out;
}
}  // namespace planar_detail

/// One ray against one disk (K = 1): the same bits as every width of the traced kernels.
template <class Policy>
inline PlanarHit intersect_disk(const Ray& ray, const Disk& disk) {
  static_assert(Policy::kDisk, "intersect_disk takes DiskFast or DiskStable");
  return planar_detail::intersect_one<Policy>(ray, disk);
}

/// One ray against one plane (K = 1): the same bits as every width of the traced kernels.
template <class Policy>
inline PlanarHit intersect_plane(const Ray& ray, const Plane& plane) {
  static_assert(!Policy::kDisk, "intersect_plane takes PlaneFast or PlaneStable");
  return planar_detail::intersect_one<Policy>(ray, plane);
}

}  // namespace isect
