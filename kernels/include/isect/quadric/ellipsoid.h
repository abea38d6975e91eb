// isect/quadric/ellipsoid.h — ray–ellipsoid kernels: `ellipsoid.fast`, `ellipsoid.stable` (the
// default).
//
// Usage (one ray, one ellipsoid):
//   isect::SphereHitPair h = isect::intersect_ellipsoid<isect::EllipsoidStable>(ray, ellipsoid);
//   if (h.hit[0] || h.hit[1]) … h.t[h.hit[0] ? 0 : 1] is the closest hit …
// Packets of K rays: load_rays<K>() → Kernel::precompute() → ellipsoid_test<Policy, K>() →
// ellipsoid_finalize<K>() for the root wanted, with `using Kernel = typename Policy::template
// Kernel<K>` and a shape from broadcast_ellipsoid<K>().
//
// Each variant's header states its algorithm, citation, boundary and NaN behaviour and error
// bound; quadric/ellipsoid_common.h the shared conventions. Summary:
//   policy            header                        formulation
//   EllipsoidFast     quadric/ellipsoid_fast.h      map to the unit sphere, textbook b² − 4ac, float
//   EllipsoidStable   quadric/ellipsoid_stable.h    map to the unit sphere, sphere.stable's roots
//                                                   (RTG ch. 7), float; ≤ 8 ulps on well-conditioned hits
// All: a two-sided surface, closed interval [tnear, tfar], tangent (discriminant exactly 0) is one
// hit, invalid rays and degenerate ellipsoids miss, no NaN t, identical bits at every width.
// docs/quadric.md, "Ellipsoids".
#pragma once

#include "isect/quadric/ellipsoid_common.h"
#include "isect/quadric/ellipsoid_fast.h"
#include "isect/quadric/ellipsoid_stable.h"
#include "isect/quadric/sphere.h"

namespace isect {

/// One ray against one ellipsoid (K = 1): the scalar entry point, the same bits as every width of
/// the traced kernels. Degenerate ellipsoids and invalid rays miss.
template <class Policy>
inline SphereHitPair intersect_ellipsoid(const Ray& ray, const Ellipsoid& ellipsoid) {
  using Kernel = typename Policy::template Kernel<1>;
  if (is_degenerate(ellipsoid)) return {};
  const typename Kernel::Ray r = Kernel::precompute(broadcast_ray<1>(ray));
  const EllipsoidK<1> e = broadcast_ellipsoid<1>(ellipsoid);
  const SphereTestResult<1> h = ellipsoid_test<Policy, 1>(r, e);
  return hit_pair(h, [&](float t) { return ellipsoid_finalize<1>(r.base, e, t, kFieldNormal | kFieldUV); });
}

}  // namespace isect
