// isect/quadric/cone.h — ray–cone kernels: `cone.fast`, `cone.stable` (the default).
//
// Usage (one ray, one cone frustum):
//   isect::ConeHit h = isect::intersect_cone<isect::ConeStable>(ray, cone);
//   if (h.hit) … h.t, h.sub (0/1 side roots, 2/3 cap 0/1), h.ng (unit), h.u, h.v …
// Packets of K rays: load_rays<K>() → Kernel::precompute() → Kernel::test(ray, broadcast_cone<K>())
// → cone_finalize<K>(), with `using Kernel = typename Policy::template Kernel<K>`.
//
// Each variant's header states its algorithm, citation, boundary and NaN behaviour and error
// bound; quadric/cone_common.h the shared conventions. Summary:
//   policy      header                  formulation
//   ConeFast    quadric/cone_fast.h     textbook a t² + 2b t + c of the infinite cone relative to
//                                       p0, (−b ∓ √Δ)/a, clipped to the axial range, float
//   ConeStable  quadric/cone_stable.h   origin moved to the ray's point nearest the axis' midpoint,
//                                       perpendicular components, Δ = |g|² − |h|², roots c/q and
//                                       q/a, the linear case, power-of-two rescaling, float;
//                                       ≤ 8 ulps on well-conditioned hits (tests)
// Both: a surface of up to four pieces (the cylinder's sub-indices), closed interval
// [tnear, tfar], rims on both pieces, tangent rays hit, invalid rays and degenerate cones miss, no
// NaN t, identical bits at every width. docs/quadric.md, "Cones".
#pragma once

#include "isect/quadric/cone_common.h"
#include "isect/quadric/cone_fast.h"
#include "isect/quadric/cone_stable.h"
#include "isect/quadric/cylinder.h"

namespace isect {

/// One ray against one cone: the closest piece hit, with the fields of the hit (CylinderHit's).
using ConeHit = CylinderHit;

/// One ray against one cone (K = 1): the same bits as every width of the traced kernels.
template <class Policy>
inline ConeHit intersect_cone(const Ray& ray, const Cone& cone) {
  using Kernel = typename Policy::template Kernel<1>;
  ConeHit out;
  if (is_degenerate(cone)) return out;
  const typename Kernel::Ray r = Kernel::precompute(broadcast_ray<1>(ray));
  const ConeK<1> s = broadcast_cone<1>(cone);
  const CylinderTestResult<1> h = Kernel::test(r, s);
  for (int p = 0; p < kCylPieces; ++p)
    if (h.hit[p] && (!out.hit || h.t[p] < out.t)) {
      out.hit = true;
      out.t = h.t[p];
      out.sub = p;
    }
  if (!out.hit) return out;
  const CylinderFinal<1> f = cone_finalize<1>(r.base, s, out.t, out.sub, kFieldNormal | kFieldUV);
  out.ng = glm::vec3(f.ng[0], f.ng[1], f.ng[2]);
  out.u = f.u;
  out.v = f.v;
  return out;
}

}  // namespace isect
