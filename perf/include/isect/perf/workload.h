// isect/perf/workload.h — the deterministic rays and one-primitive scenes every timing uses.
//
// The box family's target is the unit box [0, 1]^3 (as a Box, an Obb with identity axes, or a
// Grid); the triangle family's is kUnitTriangle or kUnitQuad, spheres' kUnitSphere, all inside the
// unit box. Ray i of a
// batch depends only on (seed, i) through a counter-based hash, so a batch of any size is the
// prefix of every larger one. Origins lie on the sphere of radius 2 about the box centre; each ray
// is, with probability 1/2, aimed at a point of the target with margin (box family: a point of the
// inner box [0.1, 0.9]^3; triangle: barycentrics ≥ 0.05 from every edge; quad: a point of the
// parallelogram 0.05 … 0.95 along both sides; sphere: a point of the concentric ball of radius
// 0.4, uniform in volume) or sent into the half-space facing away from the
// centre (a miss with margin: its distance to the centre never drops below 2, more than the box's
// circumradius √3/2, so it misses every target inside the box). So about half the rays hit, for
// every primitive type (tests/perf_test.cpp checks it). The origin, the coin and the miss
// directions are the same for every type; only the aim point of the hit half differs. Direction is
// unit length; tnear = 0, tfar = 16.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "isect/dispatch.h"
#include "isect/perf/baseline.h"
#include "isect/primitives.h"
#include "isect/ray.h"
#include "isect/scene.h"

namespace isect::perf {

/// The unit box [0, 1]^3 the workloads aim at.
inline constexpr Box kUnitBox{{0.0f, 0.0f, 0.0f}, {1.0f, 1.0f, 1.0f}};
/// Cells per axis of the grid scene (grid.dda walks them; the outline is still the unit box).
inline constexpr int kGridCells = 4;

/// The triangle of the triangle workload: dyadic corners inside the unit box, tilted against every
/// axis (no component of its normal is zero).
inline constexpr Triangle kUnitTriangle{{0.125f, 0.25f, 0.0f}, {1.0f, 0.375f, 0.625f}, {0.25f, 0.875f, 1.0f}};
/// The quad of the quad workload: an exactly planar parallelogram (v2 = v1 + v3 − v0 in dyadic
/// floats) inside the unit box, tilted against every axis.
inline constexpr Quad kUnitQuad{{0.0f, 0.125f, 0.0f}, {1.0f, 0.0f, 0.375f}, {1.0f, 0.75f, 1.0f}, {0.0f, 0.875f, 0.625f}};

/// Ray i of the workload with this seed for targets of the given primitive type (see the file
/// comment); the box family's types share one workload.
Ray workload_ray(std::uint64_t seed, std::size_t i, PrimitiveType type = PrimitiveType::kBox);
/// Whether workload_ray(seed, i, ·) was built as a hit (with margin) or as a miss (the same for
/// every type).
bool workload_ray_hits(std::uint64_t seed, std::size_t i);
/// The sphere of the sphere workload: the ball inscribed in the unit box (centre 0.5, radius 0.5).
inline constexpr Sphere kUnitSphere{{0.5f, 0.5f, 0.5f}, 0.5f};

/// Rays 0 … n−1 of the workload as a batch.
RayBatch make_rays(std::size_t n, std::uint64_t seed, PrimitiveType type = PrimitiveType::kBox);
/// Whether the primitive type has a workload (and so a plain loop and an Embree column): every
/// type but kDisk, kPlane and kCylinder, which `isect bench` lists as skipped.
bool has_workload(PrimitiveType type);
/// The types whose workloads are the same rays: kBox, kObb and kGrid share one (workload_family()
/// gives kBox for all three); kTriangle, kQuad and kSphere each have their own. Throws
/// std::invalid_argument for a type without a workload (has_workload).
PrimitiveType workload_family(PrimitiveType type);

/// The one primitive of a scene of the given type: the unit box (kBox, kObb, kGrid),
/// kUnitTriangle (kTriangle), kUnitQuad (kQuad) or kUnitSphere (kSphere).
Scene unit_scene(PrimitiveType type);

/// M triangles in the unit box for the brute-force / BVH crossover: with s = min(0.45, 1 / √M), triangle j
/// has its centroid uniform in [s, 1 − s]^3 and its corners at the centroid plus s times uniformly
/// random unit vectors, so every corner lies in [0, 1]^3 and the total area (and so the number of
/// triangles a workload ray crosses) stays about the same as M grows, as for a finer tessellation
/// of the same surfaces. Deterministic in (seed, M, j). None is degenerate.
std::vector<Triangle> crossover_triangles(std::size_t m, std::uint64_t seed);

/// M triangles for the one-ray × M-triangles timing, laid out like box_row(): triangle j lies in
/// the plane x = 0.5 + 2j, odd ones shifted by 2 along y, so box_row_ray() hits the even ones,
/// misses the odd ones, and the nearest hit is triangle 0 at t ≈ 1.5.
std::vector<Triangle> triangle_row(std::size_t m);
/// M boxes for the one-ray × M-boxes timing: box j is the unit box shifted by 2j along x (the
/// direction of box_row_ray()), odd ones also by 2 along y, so the ray hits the even boxes, misses
/// the odd ones, and the nearest hit is box 0.
BoxArray box_row(std::size_t m);
/// The ray used against box_row(): from (−1, 0.5, 0.5) along +x, slightly tilted so that no
/// direction component is zero.
Ray box_row_ray();

}  // namespace isect::perf
