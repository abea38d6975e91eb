// isect/raygen.h — reproducible test cases (primitives and rays) drawn from named distributions.
//
// Every case is a pure function of (distribution, seed, index): a counter-based generator hashes
// (seed, stream, index) into a key and draws from key + counter, so there is no sequential state,
// any shard of a campaign can be generated on its own, and every build (any ISA) produces the same
// bits. Only IEEE-exact operations are used (+, −, ×, ÷, sqrt, ldexp; no libm transcendentals),
// with contraction off, so the cases do not depend on the math library either.
//
// Case i of a campaign uses primitive i / kRaysPerPrimitive and ray i:
//
//   using namespace isect::gen;
//   const isect::Box b = box_for(Dist::kGrazing, seed, i / kRaysPerPrimitive);
//   const isect::Ray r = box_ray(Dist::kGrazing, seed, i, b);
//
// Rays have tnear = 0 and tfar = kMaxFloat unless the distribution says otherwise; about one ray
// in eight of every distribution but `invalid` has a finite tfar at, or one ulp beside, the t where
// it enters or leaves the primitive (computed in double; at its closest approach if it misses).
// The distributions are described in docs/distributions.md.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "isect/primitives.h"
#include "isect/ray.h"

namespace isect::gen {

enum class Dist : int {
  kUniform,     ///< random rays around the primitive; most miss
  kTargeted,    ///< aimed at points inside (≈ half) or just outside the primitive
  kGrazing,     ///< exactly through edges and vertices, and rays running inside a face plane
  kAxis,        ///< direction components exactly ±0 (both signs), origins exactly on face planes
  kFar,         ///< origin 2^10 … 2^24 primitive sizes away, aimed at the primitive
  kScale,       ///< primitive sizes and offsets log-uniform in [2^-100, 2^100), rays scaled along
  kInside,      ///< origin inside the primitive or exactly on its surface
  kDegenerate,  ///< flat, point, inverted or non-finite primitives; zero-length or subnormal directions
  kInvalid,     ///< NaN/inf components, tnear > tfar, infinite tfar: every ray is invalid
};

inline constexpr std::array<Dist, 9> kAllDists = {Dist::kUniform, Dist::kTargeted, Dist::kGrazing,
                                                  Dist::kAxis,    Dist::kFar,      Dist::kScale,
                                                  Dist::kInside,  Dist::kDegenerate, Dist::kInvalid};

/// Rays per primitive in a campaign: ray i belongs to primitive i / kRaysPerPrimitive.
inline constexpr std::uint64_t kRaysPerPrimitive = 64;

/// The distribution's stable name ("uniform", "targeted", …), as used on the command line and in JSON.
std::string_view dist_name(Dist d);
/// The distribution with that exact name; nullopt for anything else.
std::optional<Dist> parse_dist(std::string_view name);

/// 64 well-mixed bits from (seed, stream, index): the counter-based generator's key.
std::uint64_t hash(std::uint64_t seed, std::uint64_t stream, std::uint64_t index);

/// Axis-aligned box number prim_index of the distribution.
Box box_for(Dist d, std::uint64_t seed, std::uint64_t prim_index);
/// Ray number `index` of the distribution, for the box it belongs to (box_for(…, index / kRaysPerPrimitive)).
Ray box_ray(Dist d, std::uint64_t seed, std::uint64_t index, const Box& b);

/// Oriented box number prim_index: random rotation (columns orthonormal to float precision), or a
/// signed permutation of the axes (exact) for `axis` and half of `grazing`.
Obb obb_for(Dist d, std::uint64_t seed, std::uint64_t prim_index);
/// Ray number `index` for that OBB: drawn in its local frame as for a box, then mapped to world.
Ray obb_ray(Dist d, std::uint64_t seed, std::uint64_t index, const Obb& b);

/// Grid number prim_index: 1 … 16 cells per axis (degenerate ones for `degenerate`).
Grid grid_for(Dist d, std::uint64_t seed, std::uint64_t prim_index);
/// Ray number `index` for that grid; often inside a cell-boundary plane or through cell edges and corners.
Ray grid_ray(Dist d, std::uint64_t seed, std::uint64_t index, const Grid& g);

/// `count` boxes for multi-box scenes: overlapping boxes, boxes sharing a face exactly, and copies.
/// Box i depends only on (seed, i) and boxes 0 … i−1, so a longer list extends a shorter one.
std::vector<Box> random_boxes(std::uint64_t seed, int count);

}  // namespace isect::gen
