// isect/raygen_sphere.h — reproducible sphere cases drawn from the named distributions.
//
// The same generator as the box and triangle families (isect/raygen.h): every case is a pure
// function of (distribution, seed, index), only IEEE-exact operations are used, and case i of a
// campaign uses sphere i / kRaysPerPrimitive and ray i:
//
//   using namespace isect::gen;
//   const isect::Sphere s = sphere_for(Dist::kGrazing, seed, i / kRaysPerPrimitive);
//   const isect::Ray r = sphere_ray(Dist::kGrazing, seed, i, s);
//
// "Dyadic" spheres have a centre on a 1/16 grid in [−8, 8] and a radius n·2^-k (k = 0 … 3) where n
// is the length of an integer vector u (a Pythagorean quadruple such as (1, 2, 2) → 3): the points
// c ± u·2^-k are then exactly on the surface, and a ray through one of them along an integer
// multiple of u × w is exactly tangent. Rays have tnear = 0 and tfar = kMaxFloat, except that one
// ray in eight of every distribution but `invalid` ends at (or one ulp beside) a root computed in
// double (the closest approach for a line that misses), and a quarter of those also start there.
// docs/quadric.md ("Sphere distributions") lists what each distribution draws.
#pragma once

#include <cstdint>

#include "isect/primitives.h"
#include "isect/ray.h"
#include "isect/raygen.h"

namespace isect::gen {

/// Sphere number prim_index of the distribution: dyadic or full-precision around the origin;
/// radii 2^-20 … 2^20 with centres up to 2^24 radii from the world origin, or sizes and offsets
/// 2^-100 … 2^100, for `scale`; radius 0, −0, negative, subnormal or non-finite values for `degenerate`.
Sphere sphere_for(Dist d, std::uint64_t seed, std::uint64_t prim_index);

/// Ray number `index` of the distribution for the sphere it belongs to
/// (sphere_for(…, index / kRaysPerPrimitive)). Works for any sphere; the exact tangency and
/// on-surface promises hold for dyadic ones.
Ray sphere_ray(Dist d, std::uint64_t seed, std::uint64_t index, const Sphere& s);

}  // namespace isect::gen
