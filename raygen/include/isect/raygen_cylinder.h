// isect/raygen_cylinder.h — reproducible cylinder cases drawn from the named distributions.
//
// The same generator as the other families (isect/raygen.h): every case is a pure function of
// (distribution, seed, index), only IEEE-exact operations are used, and case i of a campaign uses
// cylinder i / kRaysPerPrimitive and ray i:
//
//   using namespace isect::gen;
//   const isect::Cylinder c = cylinder_for(Dist::kGrazing, seed, i / kRaysPerPrimitive);
//   const isect::Ray r = cylinder_ray(Dist::kGrazing, seed, i, c);
//
// "Dyadic" cylinders have p0 on a 1/16 grid in [−8, 8], an axis along ±x, ±y or ±z of dyadic length
// and a radius 5·2^-k: the points p0 + (3·e1 + 4·e2)·2^-k + s·â (e1, e2 the other two axes, s
// dyadic) then lie exactly on the side, so tangent rays, rays through the rim and rays running on
// the side are exact. Oblique cylinders have a small-integer or random axis. Caps are drawn on or
// off. Rays have tnear = 0 and tfar = kMaxFloat, except that one ray in eight of every distribution
// but `invalid` ends at (or one ulp beside) a side root computed in double, and a quarter of those
// also start there. docs/distributions.md ("Cylinders") lists what each distribution draws.
#pragma once

#include <cstdint>

#include "isect/primitives.h"
#include "isect/ray.h"
#include "isect/raygen.h"

namespace isect::gen {

/// Cylinder number prim_index of the distribution: dyadic (axis-aligned) or oblique around the
/// origin; for `scale` radii 2^-20 … 2^20 (about 1e-6 … 1e6) with lengths 2^-4 … 2^4 radii and p0 up
/// to 2^24 radii (or 2^20 absolute) from the world origin; radius 0, −0, negative, subnormal or huge,
/// p1 == p0, or non-finite values for `degenerate`.
Cylinder cylinder_for(Dist d, std::uint64_t seed, std::uint64_t prim_index);

/// Ray number `index` of the distribution for the cylinder it belongs to (cylinder_for(…, index /
/// kRaysPerPrimitive)). Works for any cylinder; the exactness promises hold for dyadic ones.
Ray cylinder_ray(Dist d, std::uint64_t seed, std::uint64_t index, const Cylinder& cylinder);

}  // namespace isect::gen
