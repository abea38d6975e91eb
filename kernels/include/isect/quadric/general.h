// isect/quadric/general.h — ray–general-quadric kernels: `quadric.fast`, `quadric.stable` (the
// default).
//
// Usage (one ray, one quadric clipped by its box):
//   isect::SphereHitPair h = isect::intersect_quadric<isect::QuadricStable>(ray, quadric);
//   if (h.hit[0] || h.hit[1]) … h.t[h.hit[0] ? 0 : 1] is the closest hit …
// Packets of K rays: load_rays<K>() → Kernel::precompute() → quadric_test<Policy, K>() →
// quadric_finalize<K>() for the root wanted, with `using Kernel = typename Policy::template
// Kernel<K>` and a shape from broadcast_quadric<K>().
//
// Each variant's header states its algorithm, citation, boundary and NaN behaviour and error
// bound; quadric/quadric_common.h the shared conventions. Summary:
//   policy          header                     formulation
//   QuadricFast     quadric/quadric_fast.h     world coefficients, textbook b² − 4ac, float
//   QuadricStable   quadric/quadric_stable.h   shifted to the box centre and rescaled, ray
//                                              re-centred, q-form roots, float; ≤ 8 ulps on
//                                              well-conditioned hits
// All: a two-sided surface clipped by the closed box, closed interval [tnear, tfar], tangent
// (discriminant exactly 0) and linear (a exactly 0) are one hit, invalid rays and degenerate
// quadrics miss, no NaN t, identical bits at every width. docs/quadric.md, "General quadrics".
#pragma once

#include "isect/quadric/quadric_common.h"
#include "isect/quadric/quadric_fast.h"
#include "isect/quadric/quadric_stable.h"
#include "isect/quadric/sphere.h"

namespace isect {

/// One ray against one quadric (K = 1): the scalar entry point, the same bits as every width of
/// the traced kernels. Degenerate quadrics and invalid rays miss.
template <class Policy>
inline SphereHitPair intersect_quadric(const Ray& ray, const Quadric& quadric) {
  using Kernel = typename Policy::template Kernel<1>;
  if (is_degenerate(quadric)) return {};
  const typename Kernel::Ray r = Kernel::precompute(broadcast_ray<1>(ray));
  const QuadricK<1> s = broadcast_quadric<1>(quadric);
  const SphereTestResult<1> h = quadric_test<Policy, 1>(r, s);
  return hit_pair(h, [&](float t) { return quadric_finalize<1>(r.base, s, t, kFieldNormal | kFieldUV); });
}

}  // namespace isect
