// isect/perf/workload.h — the deterministic rays and one-primitive scenes every timing uses.
//
// The target is the unit box [0, 1]^3 (as a Box, an Obb with identity axes, or a Grid). Ray i of a
// batch depends only on (seed, i) through a counter-based hash, so a batch of any size is the
// prefix of every larger one. Origins lie on the sphere of radius 2 about the box centre; each ray
// is, with probability 1/2, aimed at a point of the inner box [0.1, 0.9]^3 (a hit with margin) or
// sent into the half-space facing away from the centre (a miss with margin: its distance to the
// centre never drops below 2, more than the box's circumradius √3/2). Direction is unit length;
// tnear = 0, tfar = 16.
#pragma once

#include <cstddef>
#include <cstdint>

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

/// Ray i of the workload with this seed (see the file comment).
Ray workload_ray(std::uint64_t seed, std::size_t i);
/// Whether workload_ray(seed, i) was built as a hit (with margin) or as a miss.
bool workload_ray_hits(std::uint64_t seed, std::size_t i);
/// Rays 0 … n−1 of the workload as a batch.
RayBatch make_rays(std::size_t n, std::uint64_t seed);

/// The unit box as the one primitive of a scene of the given type.
Scene unit_scene(PrimitiveType type);
/// M boxes for the one-ray × M-boxes timing: box j is the unit box shifted by 2j along x (the
/// direction of box_row_ray()), odd ones also by 2 along y, so the ray hits the even boxes, misses
/// the odd ones, and the nearest hit is box 0.
BoxArray box_row(std::size_t m);
/// The ray used against box_row(): from (−1, 0.5, 0.5) along +x, slightly tilted so that no
/// direction component is zero.
Ray box_row_ray();

}  // namespace isect::perf
