// isect/quadric/cylinder.h — ray–cylinder kernels: `cylinder.fast`, `cylinder.stable` (the default).
//
// Usage (one ray, one cylinder):
//   isect::CylinderHit h = isect::intersect_cylinder<isect::CylinderStable>(ray, cylinder);
//   if (h.hit) … h.t, h.sub (0/1 side entering/exiting, 2/3 cap 0/1), h.ng (unit), h.u, h.v …
// Packets of K rays: load_rays<K>() → Kernel::precompute() → Kernel::test(ray, broadcast_cylinder<K>())
// → cylinder_finalize<K>(), with `using Kernel = typename Policy::template Kernel<K>`.
//
// Each variant's header states its algorithm, citation, boundary and NaN behaviour and error
// bound; quadric/cylinder_common.h the shared conventions. Summary:
//   policy          header                      formulation
//   CylinderFast    quadric/cylinder_fast.h     textbook a t² + 2b t + c on the perpendicular
//                                               components, (−b ∓ √Δ)/a, float
//   CylinderStable  quadric/cylinder_stable.h   perpendicular projection first, Δ' = a·(r² − l·l),
//                                               roots c'/q and q/a, power-of-two rescaling, float;
//                                               ≤ 8 ulps on well-conditioned hits (tests)
// Both: a surface of up to four pieces, closed interval [tnear, tfar], rims on both pieces, tangent
// rays hit, invalid rays and degenerate cylinders miss, no NaN t, identical bits at every width.
// docs/quadric.md, "Cylinders".
#pragma once

#include "isect/quadric/cylinder_common.h"
#include "isect/quadric/cylinder_fast.h"
#include "isect/quadric/cylinder_stable.h"

namespace isect {

/// One ray against one cylinder: the closest piece hit, with the fields of the hit.
struct CylinderHit {
  bool hit = false;
  float t = 0.0f;   ///< 0 where not a hit
  int sub = -1;     ///< the piece (CylinderPiece), −1 on a miss
  glm::vec3 ng{0.0f};
  float u = 0.0f, v = 0.0f;
};

/// One ray against one cylinder (K = 1): the same bits as every width of the traced kernels.
template <class Policy>
inline CylinderHit intersect_cylinder(const Ray& ray, const Cylinder& cyl) {
  using Kernel = typename Policy::template Kernel<1>;
  CylinderHit out;
  if (is_degenerate(cyl)) return out;
  const typename Kernel::Ray r = Kernel::precompute(broadcast_ray<1>(ray));
  const CylinderK<1> s = broadcast_cylinder<1>(cyl);
  const CylinderTestResult<1> h = Kernel::test(r, s);
  for (int p = 0; p < kCylPieces; ++p)
    if (h.hit[p] && (!out.hit || h.t[p] < out.t)) {
      out.hit = true;
      out.t = h.t[p];
      out.sub = p;
    }
  if (!out.hit) return out;
  const CylinderFinal<1> f = cylinder_finalize<1>(r.base, s, out.t, out.sub, kFieldNormal | kFieldUV);
  out.ng = glm::vec3(f.ng[0], f.ng[1], f.ng[2]);
  out.u = f.u;
  out.v = f.v;
  return out;
}

}  // namespace isect
