// isect/quadric/sphere.h — ray–sphere kernels: `sphere.naive`, `sphere.stable` (the default),
// `sphere.double`.
//
// Usage (one ray, one sphere):
//   isect::SphereHitPair h = isect::intersect_sphere<isect::SphereStable>(ray, sphere);
//   if (h.hit[0] || h.hit[1]) … h.t[h.hit[0] ? 0 : 1] is the closest hit …
// Packets of K rays: load_rays<K>() → Kernel::precompute() → sphere_test<Policy, K>() →
// sphere_finalize<K>() for the root wanted, with `using Kernel = typename Policy::template Kernel<K>`
// and a shape from broadcast_sphere<K>().
//
// Each variant's header states its algorithm, citation, boundary and NaN behaviour and what its
// tests check; quadric/sphere_common.h the shared conventions. Summary:
//   policy         header                    formulation
//   SphereNaive    quadric/sphere_naive.h    textbook b² − 4ac and (−b ± √Δ)/2a, float
//   SphereStable   quadric/sphere_stable.h   Ray Tracing Gems ch. 7: Δ' from the perpendicular
//                                            distance, roots c'/q and q/a, float
//   SphereDouble   quadric/sphere_double.h   the stable formulation in double, t rounded once
// All: a two-sided surface, closed interval [tnear, tfar], tangent (discriminant exactly 0) is one
// hit, invalid rays and degenerate spheres miss, no NaN t, identical bits at every width.
// docs/quadric.md.
#pragma once

#include "isect/quadric/sphere_common.h"
#include "isect/quadric/sphere_double.h"
#include "isect/quadric/sphere_naive.h"
#include "isect/quadric/sphere_stable.h"

namespace isect {

/// Both roots of one ray against one sphere, with the fields of each root that is a hit.
struct SphereHitPair {
  bool hit[2] = {false, false};  ///< root 0 (t0, entering) and root 1 (t1, exiting) in [tnear, tfar]
  float t[2] = {0.0f, 0.0f};     ///< 0 where not a hit
  glm::vec3 ng[2] = {glm::vec3(0.0f), glm::vec3(0.0f)};
  float u[2] = {0.0f, 0.0f}, v[2] = {0.0f, 0.0f};
};

/// The SphereHitPair of a two-root shape's hit masks at K = 1 (spheres, ellipsoids, general
/// quadrics), the fields of each hit root from finalize(t) (a SphereFinal<1>).
template <class Finalize>
inline SphereHitPair hit_pair(const SphereTestResult<1>& h, Finalize&& finalize) {
  SphereHitPair out;
  const bool hit[2] = {h.hit0, h.hit1};
  const float t[2] = {h.t0, h.t1};
  for (int k = 0; k < 2; ++k) {
    if (!hit[k]) continue;
    const SphereFinal<1> f = finalize(t[k]);
    out.hit[k] = true;
    out.t[k] = t[k];
    out.ng[k] = glm::vec3(f.ng[0], f.ng[1], f.ng[2]);
    out.u[k] = f.u;
    out.v[k] = f.v;
  }
  return out;
}

/// One ray against one sphere (K = 1): the scalar entry point, the same bits as every width of
/// the traced kernels. Degenerate spheres and invalid rays miss.
template <class Policy>
inline SphereHitPair intersect_sphere(const Ray& ray, const Sphere& sphere) {
  using Kernel = typename Policy::template Kernel<1>;
  if (is_degenerate(sphere)) return {};
  const typename Kernel::Ray r = Kernel::precompute(broadcast_ray<1>(ray));
  const SphereK<1> s = broadcast_sphere<1>(sphere);
  const SphereTestResult<1> h = sphere_test<Policy, 1>(r, s);
  return hit_pair(h, [&](float t) { return sphere_finalize<1>(r.base, s, t, kFieldNormal | kFieldUV); });
}

}  // namespace isect
