// isect/raygen_planar.h — reproducible disk and plane cases drawn from the named distributions.
//
// The same generator as the other families (isect/raygen.h): every case is a pure function of
// (distribution, seed, index), only IEEE-exact operations are used, and case i of a campaign uses
// primitive i / kRaysPerPrimitive and ray i:
//
//   using namespace isect::gen;
//   const isect::Disk d = disk_for(Dist::kGrazing, seed, i / kRaysPerPrimitive);
//   const isect::Ray r = disk_ray(Dist::kGrazing, seed, i, d);
//
// "Dyadic" disks have a centre on a 1/16 grid in [−8, 8], an axis-aligned or small-integer normal
// and a radius 5·2^-k: with an axis-aligned normal the points c ± (3, 4)·2^-k of the disk's plane
// lie exactly on the rim, and points c + (small integers)·2^-k exactly on the surface. Dyadic
// planes have a small-integer normal and a dyadic offset. Rays have tnear = 0 and tfar =
// kMaxFloat, except that one ray in eight of every distribution but `invalid` ends at (or one ulp
// beside) the root computed in double, and a quarter of those also start there.
// docs/quadric.md ("Disk and plane distributions") lists what each distribution draws.
#pragma once

#include <cstdint>

#include "isect/primitives.h"
#include "isect/ray.h"
#include "isect/raygen.h"

namespace isect::gen {

/// Disk number prim_index of the distribution: dyadic or full-precision around the origin; radii
/// 2^-20 … 2^20 with centres up to 2^24 radii away, or sizes and offsets 2^-100 … 2^100, for
/// `scale`; radius 0, −0, negative, subnormal or huge, a zero or subnormal normal, or non-finite
/// values for `degenerate`.
Disk disk_for(Dist d, std::uint64_t seed, std::uint64_t prim_index);

/// Ray number `index` of the distribution for the disk it belongs to (disk_for(…, index /
/// kRaysPerPrimitive)). Works for any disk; the exact rim and on-surface promises hold for dyadic ones.
Ray disk_ray(Dist d, std::uint64_t seed, std::uint64_t index, const Disk& disk);

/// Plane number prim_index of the distribution (dyadic or full precision; offsets and normal
/// lengths 2^-100 … 2^100 for `scale`; zero, subnormal or non-finite values for `degenerate`).
Plane plane_for(Dist d, std::uint64_t seed, std::uint64_t prim_index);

/// Ray number `index` of the distribution for its plane, drawn around the plane's point closest
/// to the world origin at the scale of the plane's offset (at least 1).
Ray plane_ray(Dist d, std::uint64_t seed, std::uint64_t index, const Plane& plane);

}  // namespace isect::gen
