// isect/raygen_triangle.h — reproducible triangle and quad cases drawn from the named distributions.
//
// The same generator as the box family (isect/raygen.h): every case is a pure function of
// (distribution, seed, index), only IEEE-exact operations are used, and case i of a campaign uses
// primitive i / kRaysPerPrimitive and ray i:
//
//   using namespace isect::gen;
//   const isect::Triangle t = triangle_for(Dist::kGrazing, seed, i / kRaysPerPrimitive);
//   const isect::Ray r = triangle_ray(Dist::kGrazing, seed, i, t);
//
// "Dyadic" primitives have coordinates on a 1/64 grid with |x| ≤ 64 (grazing and axis primitives
// always are): for them the generator's aim points (vertices, points k/64 of the way along an edge,
// barycentric combinations with weights k/64) are exact, and a ray written as target − k·d with
// float d and a power of two k passes exactly through its target. Rays have tnear = 0 and
// tfar = kMaxFloat, except that about one ray in eight of every distribution but `invalid` ends
// at (or one ulp beside) the t where its line crosses the primitive's plane (computed in double),
// and a quarter of those also start there. docs/distributions.md ("Triangles") has the details.
#pragma once

#include <cstdint>
#include <vector>

#include "isect/primitives.h"
#include "isect/ray.h"
#include "isect/raygen.h"

namespace isect::gen {

/// Triangle number prim_index of the distribution: dyadic or full-precision, axis-aligned for `axis`,
/// log-uniform sizes and offsets for `scale`, collinear / repeated / non-finite / sliver /
/// subnormal-sized ones for `degenerate`.
Triangle triangle_for(Dist d, std::uint64_t seed, std::uint64_t prim_index);
/// Ray number `index` of the distribution, for the triangle it belongs to
/// (triangle_for(…, index / kRaysPerPrimitive)). Works for any triangle; the exact-aiming
/// promises hold for dyadic ones.
Ray triangle_ray(Dist d, std::uint64_t seed, std::uint64_t index, const Triangle& t);

/// Quad number prim_index: convex, exactly planar (dyadic) or planar up to rounding, or non-planar
/// (v2 lifted off the plane of v0, v1, v3); `degenerate` gives quads with one or both halves
/// collinear, bow-ties, folded and non-finite ones.
Quad quad_for(Dist d, std::uint64_t seed, std::uint64_t prim_index);
/// Ray number `index` for that quad, drawn as for a triangle on one of its halves; edge targets
/// include the shared diagonal v1–v3 a third of the time.
Ray quad_ray(Dist d, std::uint64_t seed, std::uint64_t index, const Quad& q);

/// `count` dyadic triangles for multi-triangle scenes: triangles sharing an edge with an earlier
/// one (same two floats, opposite direction, the new vertex often exactly coplanar), sharing a
/// vertex, coplanar and overlapping, exact and re-ordered copies. None is degenerate. Triangle i
/// depends only on (seed, i) and triangles 0 … i−1, so a longer list extends a shorter one.
std::vector<Triangle> random_triangles(std::uint64_t seed, int count);

}  // namespace isect::gen
