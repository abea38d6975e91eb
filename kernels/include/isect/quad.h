// isect/quad.h — ray–quad kernels: `quad.moller`, `quad.pluecker`, `quad.watertight`,
// `quad.baldwin_weber`, `quad.moller_double`, each the triangle kernel of the same policy run on the
// quad's two halves.
//
// Usage (one ray, one quad):
//   isect::SingleHit h = isect::intersect_quad<isect::TriangleWatertight>(ray, quad);
//
// A quad (v0, v1, v2, v3) is the triangles half 0 = (v0, v1, v3) and half 1 = (v2, v3, v1)
// (primitives.h quad_half, Embree's split), sharing the diagonal v1–v3; one primitive, one hit per
// ray: the closer half, ties (the diagonal of a planar quad) to half 0. Quad (u, v): half 0 gives
// its own (u, v); half 1's (u', v') becomes (1 − u', 1 − v') (one float subtraction each), so
// v0 ↦ (0, 0), v1 ↦ (1, 0), v2 ↦ (1, 1), v3 ↦ (0, 1). ng is the shared normal formula of the half
// hit ((v1 − v0) × (v3 − v0) or (v3 − v2) × (v1 − v2)). A half whose vertices are collinear
// (is_collinear) is missed on its own; the dispatch passes that as a per-quad bit mask.
//
// Watertight across the diagonal: half 0 runs the diagonal as v1 → v3 and half 1 as v3 → v1, from
// the same translated (and, for quad.watertight, sheared) floats of v1 and v3, so its edge function
// is exactly negated between the halves (triangle/watertight.h and triangle/pluecker.h say why that
// suffices). Everything else — boundary, NaN/inf, bounds — is that of the triangle kernel.
#pragma once

#include <cstdint>

#include "isect/triangle.h"

namespace isect {

/// Bit h set when half h of the quad can be hit (finite and not collinear).
ISECT_INLINE std::uint8_t quad_halves(const Quad& q) {
  if (is_degenerate(q)) return 0;
  return static_cast<std::uint8_t>((is_collinear(quad_half(q, 0)) ? 0 : 1) | (is_collinear(quad_half(q, 1)) ? 0 : 2));
}

/// What a kernel reads for one quad: the shapes of its halves and which halves exist.
template <class Policy, int K>
struct QuadShape {
  using Kernel = typename Policy::template Kernel<K>;
  typename Kernel::Shape h[2];
  vbool<K> ok[2];
};

/// The halves of q as triangles in registers (the registers are only rearranged, nothing computed).
template <int K>
ISECT_INLINE void quad_triangles(const Quad& q, TriangleK<K>& h0, TriangleK<K>& h1) {
  for (int a = 0; a < 3; ++a) {
    const vfloat<K> p0(q.v0[a]), p1(q.v1[a]), p2(q.v2[a]), p3(q.v3[a]);
    h0.v0[a] = p0, h0.v1[a] = p1, h0.v2[a] = p3;
    h1.v0[a] = p2, h1.v1[a] = p3, h1.v2[a] = p1;
  }
}

/// The shape of a quad for a policy that reads the triangle (not kPrecomputed).
template <class Policy, int K>
ISECT_INLINE QuadShape<Policy, K> quad_shape(const Quad& q, std::uint8_t halves) {
  using Kernel = typename Policy::template Kernel<K>;
  QuadShape<Policy, K> s;
  TriangleK<K> h0, h1;
  quad_triangles<K>(q, h0, h1);
  s.h[0] = kernel_shape<Kernel>(h0);
  s.h[1] = kernel_shape<Kernel>(h1);
  s.ok[0] = splat_mask<K>((halves & 1) != 0);
  s.ok[1] = splat_mask<K>((halves & 2) != 0);
  return s;
}

/// The shape of a quad for triangle.baldwin_weber: the two halves' transforms (fixed = −1 marks a
/// half that cannot be hit).
template <int K>
ISECT_INLINE QuadShape<TriangleBaldwinWeber, K> quad_shape_baldwin_weber(const BaldwinWeberCompact& h0,
                                                                         const BaldwinWeberCompact& h1) {
  QuadShape<TriangleBaldwinWeber, K> s;
  s.h[0] = broadcast_baldwin_weber<K>(h0);
  s.h[1] = broadcast_baldwin_weber<K>(h1);
  s.ok[0] = splat_mask<K>(h0.fixed >= 0);
  s.ok[1] = splat_mask<K>(h1.fixed >= 0);
  return s;
}

template <class Policy, int K>
struct QuadTestResult {
  vbool<K> hit;
  vbool<K> second;  ///< half 1 is the hit
  vfloat<K> t;
  TriangleTestResult<Policy, K> h[2];
};

template <class Policy, int K, TDivision kDivision = TDivision::kWhenAnyHit>
ISECT_INLINE QuadTestResult<Policy, K> quad_test(const typename Policy::template Kernel<K>::Ray& r,
                                                 const QuadShape<Policy, K>& s) {
  QuadTestResult<Policy, K> q;
  // The two halves written out: as a loop, GCC 12 kept it rolled for the larger kernels
  // (quad.watertight), with both halves' results going through the stack.
  q.h[0] = triangle_test<Policy, K, kDivision>(r, s.h[0]);
  q.h[0].hit = q.h[0].hit & s.ok[0];
  q.h[1] = triangle_test<Policy, K, kDivision>(r, s.h[1]);
  q.h[1].hit = q.h[1].hit & s.ok[1];
  // Ties go to half 0: half 1 wins only where it is strictly closer or half 0 missed.
  q.second = q.h[1].hit & ((!q.h[0].hit) | (q.h[1].t < q.h[0].t));
  q.hit = q.h[0].hit | q.h[1].hit;
  q.t = select(q.second, q.h[1].t, q.h[0].t);
  return q;
}

/// Normal and quad (u, v) of the half that was hit, only the fields asked for.
template <class Policy, int K>
ISECT_INLINE TriangleFinal<K> quad_finalize(const typename Policy::template Kernel<K>::Ray& r,
                                            const QuadShape<Policy, K>& s, const QuadTestResult<Policy, K>& q,
                                            Fields fields) {
  const vfloat<K> zero(0.0f), one(1.0f);
  TriangleFinal<K> f[2];
  for (int i = 0; i < 2; ++i) {
    f[i] = TriangleFinal<K>{{zero, zero, zero}, zero, zero};
    const vbool<K> mine = i == 0 ? q.hit & !q.second : q.second;
    if (any(mine)) f[i] = triangle_finalize<Policy, K>(r, s.h[i], q.h[i], fields);
  }
  TriangleFinal<K> out;
  if (fields & kFieldNormal)
    for (int a = 0; a < 3; ++a) out.ng[a] = select(q.second, f[1].ng[a], f[0].ng[a]);
  if (fields & kFieldUV) {
    out.u = select(q.second, one - f[1].u, f[0].u);
    out.v = select(q.second, one - f[1].v, f[0].v);
  }
  return out;
}

/// One ray against one quad (K = 1): the scalar entry point.
template <class Policy>
inline SingleHit intersect_quad(const Ray& ray, const Quad& quad) {
  using Kernel = typename Policy::template Kernel<1>;
  const std::uint8_t halves = quad_halves(quad);
  if (halves == 0) return SingleHit{};
  const typename Kernel::Ray r = Kernel::precompute(broadcast_ray<1>(ray));
  QuadShape<Policy, 1> s;
  if constexpr (Policy::kPrecomputed)
    s = quad_shape_baldwin_weber<1>(compact(baldwin_weber_precompute(quad_half(quad, 0))),
                                    compact(baldwin_weber_precompute(quad_half(quad, 1))));
  else
    s = quad_shape<Policy, 1>(quad, halves);
  const QuadTestResult<Policy, 1> q = quad_test<Policy, 1>(r, s);
  if (!q.hit) return SingleHit{};
  return single_hit(q.t, quad_finalize<Policy, 1>(r, s, q, kFieldNormal | kFieldUV));
}

}  // namespace isect
