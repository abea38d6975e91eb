// isect/raygen_ellipsoid.h — reproducible ellipsoid cases drawn from the named distributions.
//
// The same generator as the other families (isect/raygen.h): every case is a pure function of
// (distribution, seed, index), only IEEE-exact operations are used, and case i of a campaign uses
// ellipsoid i / kRaysPerPrimitive and ray i:
//
//   using namespace isect::gen;
//   const isect::Ellipsoid e = ellipsoid_for(Dist::kGrazing, seed, i / kRaysPerPrimitive);
//   const isect::Ray r = ellipsoid_ray(Dist::kGrazing, seed, i, e);
//
// "Dyadic" ellipsoids have a centre on a 1/16 grid in [−8, 8], radii n·2^-k (small integers n)
// and axes that are a signed permutation of the world axes: the points c ± radii[i]·axes[i] are
// then exactly on the surface, and a ray through one of them along another axis is exactly tangent.
// Other ellipsoids have a random rotation (a random unit quaternion's matrix rounded to float,
// orthonormal to about 1e-7) and radii from equal to very unequal (up to 2^-10 : 1 : 2^10).
// Rays have tnear = 0 and tfar = kMaxFloat, except that one ray in eight of every distribution
// but `invalid` ends at (or one ulp beside) a root computed in double, and a quarter of those also
// start there. docs/quadric.md ("Ellipsoid distributions") lists what each distribution draws.
#pragma once

#include <cstdint>

#include "isect/primitives.h"
#include "isect/ray.h"
#include "isect/raygen.h"

namespace isect::gen {

/// Ellipsoid number prim_index of the distribution: dyadic or rotated around the origin; for
/// `scale`, radii 2^-20 … 2^20 (≈ 1e-6 … 1e6) with centres up to 2^24 radii from the world origin,
/// or radii ratios up to 2^20; for `degenerate`, a zero, negative or non-finite radius, non-finite
/// centre or axes, axes that are not orthonormal, or valid extremes (a subnormal or 2^120 radius)
/// and ordinary ellipsoids for the degenerate rays.
Ellipsoid ellipsoid_for(Dist d, std::uint64_t seed, std::uint64_t prim_index);

/// Ray number `index` of the distribution for the ellipsoid it belongs to
/// (ellipsoid_for(…, index / kRaysPerPrimitive)). Works for any ellipsoid; the exact tangency and
/// on-surface promises hold for dyadic ones.
Ray ellipsoid_ray(Dist d, std::uint64_t seed, std::uint64_t index, const Ellipsoid& e);

}  // namespace isect::gen
