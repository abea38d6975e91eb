// isect/perf/workload.h — the deterministic rays and one-primitive scenes every timing uses.
//
// The box family's target is the unit box [0, 1]^3 (as a Box, an Obb with identity axes, or a
// Grid); the triangle family's is kUnitTriangle or kUnitQuad, spheres' kUnitSphere, all inside the
// unit box; disks' kUnitDisk, planes' kUnitPlane (the disk's plane), cylinders' kUnitCylinder,
// ellipsoids' unit_ellipsoid(), cones' kUnitCone, general quadrics' unit_quadric(). Ray i of a
// batch depends only on (seed, i) through a counter-based hash, so a batch of any size is the
// prefix of every larger one. Origins lie on the sphere of radius 2 about the box centre; each ray
// is, with probability 1/2, aimed at a point of the target with margin (box family: a point of the
// inner box [0.1, 0.9]^3; triangle: barycentrics ≥ 0.05 from every edge; quad: a point of the
// parallelogram 0.05 … 0.95 along both sides; sphere: a point of the concentric ball of radius
// 0.4, uniform in volume; disk and plane: a point of the concentric disk of radius 0.4 in the
// disk's plane, uniform in area; cylinder: a point of the coaxial cylinder of 0.8 radii between 0.1
// and 0.9 of the axis, uniform in volume: inside the closed surface, so the ray crosses it;
// ellipsoid: a point of the concentric ellipsoid of 0.8 times its radii, uniform in volume; cone:
// a point of the coaxial frustum of 0.8 times the radii between 0.1 and 0.9 of the axis, uniform in
// area per cross-section, inside the closed surface; quadric: a point of the hyperboloid itself on
// the side facing the origin) or
// sent into the half-space facing away from the
// centre (a miss with margin: its distance to the centre never drops below 2, more than the box's
// circumradius √3/2, so it misses every target inside the box). The plane is unbounded, so for
// planes a miss direction is also mirrored in the plane when it points towards it: it then moves
// away from the plane, which it starts at least 2·|n̂·s| from. So about half the rays hit, for
// every primitive type (tests/perf_test.cpp checks it). The origin, the coin and the miss
// directions are the same for every type but that mirroring; only the aim point of the hit half
// differs. Direction is unit length; tnear = 0, tfar = 16.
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

/// The disk of the disk workload: centre 0.5 (the box centre), radius 0.5, normal (1, 2, 4)
/// (not unit length; tilted against every axis): inside the unit box.
inline constexpr Disk kUnitDisk{{0.5f, 0.5f, 0.5f}, {1.0f, 2.0f, 4.0f}, 0.5f};
/// The plane of the plane workload: the plane of kUnitDisk, n·p = n·(0.5, 0.5, 0.5) = 3.5.
inline constexpr Plane kUnitPlane{{1.0f, 2.0f, 4.0f}, 3.5f};

/// The cylinder of the cylinder workload: a capped cylinder of radius 0.1875 on an axis tilted
/// against every axis, inside the unit box (dyadic floats).
inline constexpr Cylinder kUnitCylinder{{0.3125f, 0.375f, 0.25f}, {0.6875f, 0.625f, 0.75f}, 0.1875f, true};

/// The cone of the cone workload: a capped frustum from radius 0.25 to 0.0625 on kUnitCylinder's
/// axis, inside the unit box (dyadic floats).
inline constexpr Cone kUnitCone{{0.3125f, 0.375f, 0.25f}, 0.25f, {0.6875f, 0.625f, 0.75f}, 0.0625f, true};

/// The ellipsoid of the ellipsoid workload: centre 0.5, radii (0.4375, 0.25, 0.1875) along the rows
/// (0.6, 0.8, 0), (−0.8, 0.6, 0), (0, 0, 1) (orthonormal to float rounding), inside the unit box.
Ellipsoid unit_ellipsoid();

/// The quadric of the general-quadric workload: the hyperboloid of one sheet
/// (x − ½)² + (y − ½)² − (z − ½)² = 1/16 (waist radius 1/4 about the vertical line through the box
/// centre) clipped by the unit box [0, 1]³ (dyadic floats).
Quadric unit_quadric();

/// Rays 0 … n−1 of the workload as a batch.
RayBatch make_rays(std::size_t n, std::uint64_t seed, PrimitiveType type = PrimitiveType::kBox);
/// Whether the primitive type has a workload (and so a plain loop and an Embree column); the
/// types without one are listed as skipped by `isect bench`.
bool has_workload(PrimitiveType type);
/// The types whose workloads are the same rays: kBox, kObb and kGrid share one (workload_family()
/// gives kBox for all three); kTriangle, kQuad, kSphere, kDisk, kPlane, kCylinder, kEllipsoid,
/// kCone and kQuadric each have their own.
/// Throws std::invalid_argument for a type without a workload (has_workload).
PrimitiveType workload_family(PrimitiveType type);

/// The one primitive of a scene of the given type: the unit box (kBox, kObb, kGrid),
/// kUnitTriangle (kTriangle), kUnitQuad (kQuad), kUnitSphere (kSphere), kUnitDisk (kDisk),
/// kUnitPlane (kPlane), kUnitCylinder (kCylinder), unit_ellipsoid() (kEllipsoid), kUnitCone (kCone)
/// or unit_quadric() (kQuadric).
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
/// M spheres for the one-ray × M-spheres timing, laid out like box_row(): sphere j is the ball
/// inscribed in box j of box_row() (centre (0.5 + 2j, 0.5, 0.5), odd ones shifted by 2 along y,
/// radius 0.5), so box_row_ray() hits the even ones, misses the odd ones, and the nearest hit is
/// sphere 0 at t ≈ 1.
std::vector<Sphere> sphere_row(std::size_t m);
/// M boxes for the one-ray × M-boxes timing: box j is the unit box shifted by 2j along x (the
/// direction of box_row_ray()), odd ones also by 2 along y, so the ray hits the even boxes, misses
/// the odd ones, and the nearest hit is box 0.
BoxArray box_row(std::size_t m);
/// The ray used against box_row(): from (−1, 0.5, 0.5) along +x, slightly tilted so that no
/// direction component is zero.
Ray box_row_ray();

}  // namespace isect::perf
