// isect/raygen_cone.h — reproducible cone cases drawn from the named distributions.
//
// The same generator as the other families (isect/raygen.h): every case is a pure function of
// (distribution, seed, index), only IEEE-exact operations are used, and case i of a campaign uses
// cone i / kRaysPerPrimitive and ray i:
//
//   using namespace isect::gen;
//   const isect::Cone c = cone_for(Dist::kGrazing, seed, i / kRaysPerPrimitive);
//   const isect::Ray r = cone_ray(Dist::kGrazing, seed, i, c);
//
// "Dyadic" cones have p0 on a 1/16 grid in [−8, 8], an axis along ±x, ±y or ±z of length 2^-2 … 2
// and radii r0 = 5·a·2^-k, r1 = 5·b·2^-k (small integers a, b, one of them possibly 0, a == b
// sometimes: a cylinder): the points at axial parameter j/8 and distance r(j/8) from the axis in
// the direction (3·e1 + 4·e2)/5 then lie exactly on the side, and so do the apex, the generator
// lines and the tangent directions built from them. Oblique cones have a random axis and radii.
// Caps are drawn on or off. Rays have tnear = 0 and tfar = kMaxFloat, except that one ray in eight
// of every distribution but `invalid` ends at (or one ulp beside) a side root computed in double,
// and a quarter of those also start there. docs/distributions.md ("Cones") lists what each
// distribution draws.
#pragma once

#include <cstdint>

#include "isect/primitives.h"
#include "isect/ray.h"
#include "isect/raygen.h"

namespace isect::gen {

/// Cone number prim_index of the distribution: dyadic (axis-aligned) or oblique; for `scale` radii
/// 2^-20 … 2^20 (about 1e-6 … 1e6) with half-angle slopes 2^-12 … 2^12 and p0 up to 2^24 sizes (or
/// 2^20 absolute) from the world origin; for `degenerate` both radii 0, a negative, NaN or inf
/// radius, p1 == p0, non-finite points, and the valid extremes (r0 == r1, subnormal or huge radii,
/// a one-ulp axis).
Cone cone_for(Dist d, std::uint64_t seed, std::uint64_t prim_index);

/// Ray number `index` of the distribution for the cone it belongs to (cone_for(…, index /
/// kRaysPerPrimitive)). Works for any cone; the exactness promises hold for dyadic ones.
Ray cone_ray(Dist d, std::uint64_t seed, std::uint64_t index, const Cone& cone);

}  // namespace isect::gen
