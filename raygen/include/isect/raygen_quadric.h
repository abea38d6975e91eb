// isect/raygen_quadric.h — reproducible general-quadric cases drawn from the named distributions.
//
// The same generator as the other families (isect/raygen.h): every case is a pure function of
// (distribution, seed, index), only IEEE-exact operations are used, and case i of a campaign uses
// quadric i / kRaysPerPrimitive and ray i:
//
//   using namespace isect::gen;
//   const isect::Quadric q = quadric_for(Dist::kGrazing, seed, i / kRaysPerPrimitive);
//   const isect::Ray r = quadric_ray(Dist::kGrazing, seed, i, q);
//
// Quadrics are drawn by kind (QuadricKind: spheres, ellipsoids, cylinders, cones, hyperboloids of
// one and two sheets, elliptic and hyperbolic paraboloids, crossing and parallel plane pairs).
// "Dyadic" ones are axis-aligned, Σ αᵢ(xᵢ − cᵢ)² + β(x_k − c_k) + γ with αᵢ ∈ ±2^-2 … ±2^2 (or 0),
// a centre on a 1/16 grid in [−8, 8] and γ = ±n·2^-2k: their coefficients are exact in float, and
// so are the surface points the rays use (exact tangents, origins exactly on the surface). Others
// are the same shapes under a random rotation, rounded to float once per coefficient. The clip box
// is centred on the shape, a few of its sizes wide (sometimes cutting through it). Rays have
// tnear = 0 and tfar = kMaxFloat, except that one ray in eight of every distribution but `invalid`
// ends at (or one ulp beside) a root computed in double, and a quarter of those also start there.
// docs/quadric.md ("General-quadric distributions") lists what each distribution draws.
#pragma once

#include <cstdint>

#include "isect/primitives.h"
#include "isect/ray.h"
#include "isect/raygen.h"

namespace isect::gen {

/// The shapes the generator draws (in the order of quadric_kind_name()).
enum class QuadricKind : int {
  kSphere, kEllipsoid, kCylinder, kCone, kHyperboloid1, kHyperboloid2, kParaboloid, kSaddle, kPlaneCross,
  kPlanePair, kCount
};

/// "sphere", "ellipsoid", "cylinder", "cone", "hyperboloid1", "hyperboloid2", "paraboloid",
/// "saddle", "plane_cross", "plane_pair".
const char* quadric_kind_name(QuadricKind k);

/// A dyadic axis-aligned quadric of the kind: centre c, scale 2^e (its "radius"), clip box
/// c ± box_half·2^e (box_half > 0). Coefficients exact in float for |c| ≤ 8 on the 1/16 grid and
/// |e| ≤ 2. The sphere is Σ (xᵢ − cᵢ)² − 2^2e: the same surface as Sphere{c, 2^e}.
Quadric dyadic_quadric(QuadricKind k, const glm::vec3& c, int e, float box_half);

/// Quadric number prim_index of the distribution: dyadic or rotated shapes around the origin; for
/// `scale`, sizes 2^-20 … 2^20 (≈ 1e-6 … 1e6) with centres up to 2^24 sizes from the world origin;
/// for `degenerate`, all of A … I zero, a non-finite coefficient or box value, lo > hi, or valid
/// extremes (a point quadric Σ (xᵢ − cᵢ)² = 0, a flat box) and ordinary quadrics for the
/// degenerate rays.
Quadric quadric_for(Dist d, std::uint64_t seed, std::uint64_t prim_index);

/// Ray number `index` of the distribution for the quadric it belongs to
/// (quadric_for(…, index / kRaysPerPrimitive)). Works for any quadric; exact tangency and
/// on-surface promises hold for dyadic axis-aligned ones.
Ray quadric_ray(Dist d, std::uint64_t seed, std::uint64_t index, const Quadric& q);

}  // namespace isect::gen
