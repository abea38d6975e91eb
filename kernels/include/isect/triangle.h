// isect/triangle.h — ray–triangle kernels: `triangle.moller`, `triangle.pluecker`,
// `triangle.watertight`, `triangle.baldwin_weber`, `triangle.moller_double`.
//
// Usage (one ray, one triangle):
//   isect::SingleHit h = isect::intersect_triangle<isect::TriangleWatertight>(ray, tri);
// Packets of K rays: load_rays<K>() → Kernel::precompute() → triangle_test() → triangle_finalize(),
// with `using Kernel = typename Policy::template Kernel<K>` and a shape from triangle_shape<Policy, K>()
// (kernel_shape<Kernel>(broadcast_triangle<K>()), or broadcast_baldwin_weber<K>() for the precomputed
// variant). Quads: quad.h; one ray × M
// triangles: triangle_block.h.
//
// Each variant's header states its algorithm, citation, boundary and NaN behaviour and the bound its
// tests check; triangle/common.h the shared conventions. Summary:
//   policy                 header                      promise
//   TriangleMoller         triangle/moller.h           none beyond the shared semantics
//   TrianglePluecker       triangle/pluecker.h         shared edges see exactly opposite edge values
//   TriangleWatertight     triangle/watertight.h       no leaks in closed meshes with shared vertices
//   TriangleBaldwinWeber   triangle/baldwin_weber.h    none (precomputed float transform)
//   TriangleMollerDouble   triangle/moller_double.h    double evaluation, t rounded once
// All: two-sided, closed interval and closed triangle, det exactly 0 misses, invalid rays miss,
// reported t ∈ [tnear, tfar] and never NaN, identical bits at every width. docs/triangle.md.
// Secondary rays from a hit: offset_origin<Policy>() (triangle/offset.h) gives the origin from which
// that policy does not find the triangle again.
#pragma once

#include "isect/triangle/baldwin_weber.h"
#include "isect/triangle/common.h"
#include "isect/triangle/moller.h"
#include "isect/triangle/moller_double.h"
#include "isect/triangle/offset.h"
#include "isect/triangle/pluecker.h"
#include "isect/triangle/watertight.h"

namespace isect {

/// A kernel's test plus t (divided only when some lane hit; 0 where missed).
template <class Policy, int K>
struct TriangleTestResult {
  using Kernel = typename Policy::template Kernel<K>;
  vbool<K> hit;
  vfloat<K> t;
  typename Kernel::Test k;
};

/// When triangle_test computes t (the division of the kernels that test without one): the same t
/// either way.
enum class TDivision {
  kWhenAnyHit,  ///< only for packets with a hit: loops over many primitives, most of which a packet misses
  kAlways,      ///< in every packet, beside the interval test rather than after it: one primitive,
                ///< where packets with a hit are common and the branch only makes the division wait
                ///< for the whole test (docs/performance.md)
};

template <class Policy, int K, TDivision kDivision = TDivision::kWhenAnyHit>
ISECT_INLINE TriangleTestResult<Policy, K> triangle_test(const typename Policy::template Kernel<K>::Ray& r,
                                                         const typename Policy::template Kernel<K>::Shape& s) {
  using Kernel = typename Policy::template Kernel<K>;
  TriangleTestResult<Policy, K> res;
  res.k = Kernel::test(r, s);
  res.hit = res.k.hit;
  res.t = vfloat<K>(0.0f);
  // Lanes that miss may divide by zero or overflow; the select drops what they compute.
  if constexpr (kDivision == TDivision::kAlways) res.t = select(res.hit, Kernel::t(r, res.k), res.t);
  else if (any(res.hit)) res.t = select(res.hit, Kernel::t(r, res.k), res.t);
  return res;
}

/// Normal and (u, v) of a hit, only the fields asked for.
template <class Policy, int K>
ISECT_INLINE TriangleFinal<K> triangle_finalize(const typename Policy::template Kernel<K>::Ray& r,
                                                const typename Policy::template Kernel<K>::Shape& s,
                                                const TriangleTestResult<Policy, K>& h, Fields fields) {
  using Kernel = typename Policy::template Kernel<K>;
  TriangleFinal<K> f;
  if (fields & kFieldNormal) Kernel::normal(s, h.k, f.ng);
  if (fields & kFieldUV) Kernel::uv(r, h.k, f.u, f.v);
  return f;
}

/// What a kernel reads for one triangle, broadcast to K lanes.
template <class Policy, int K>
ISECT_INLINE typename Policy::template Kernel<K>::Shape triangle_shape(const Triangle& t) {
  if constexpr (Policy::kPrecomputed) return broadcast_baldwin_weber<K>(compact(baldwin_weber_precompute(t)));
  else return kernel_shape<typename Policy::template Kernel<K>>(broadcast_triangle<K>(t));
}

/// A one-ray hit from a K = 1 result.
ISECT_INLINE SingleHit single_hit(float t, const TriangleFinal<1>& f) {
  SingleHit out;
  out.hit = true;
  out.t = t;
  out.t_exit = t;
  out.ng = glm::vec3(f.ng[0], f.ng[1], f.ng[2]);
  out.u = f.u;
  out.v = f.v;
  return out;
}

/// One ray against one triangle (K = 1): the scalar entry point. Degenerate triangles miss.
template <class Policy>
inline SingleHit intersect_triangle(const Ray& ray, const Triangle& tri) {
  using Kernel = typename Policy::template Kernel<1>;
  if (is_degenerate(tri)) return SingleHit{};
  const typename Kernel::Ray r = Kernel::precompute(broadcast_ray<1>(ray));
  const typename Kernel::Shape s = triangle_shape<Policy, 1>(tri);
  const TriangleTestResult<Policy, 1> h = triangle_test<Policy, 1>(r, s);
  if (!h.hit) return SingleHit{};
  return single_hit(h.t, triangle_finalize<Policy, 1>(r, s, h, kFieldNormal | kFieldUV));
}

}  // namespace isect
