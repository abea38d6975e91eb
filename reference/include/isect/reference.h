// isect/reference.h — exact ground truth for the box family (Box, Obb, Grid), from float inputs.
//
// Every input float is taken as the exact rational it denotes; decisions (hit or miss, which slab
// is entered, which grid cell comes next) are made on exact rationals (GMP) and only the reported
// values are rounded, once, to the nearest float (ties to even) through MPFR. Nothing here has an
// epsilon. The semantics are the library's (ray.h, primitives.h): closed solids, closed parameter
// interval [tnear, tfar], touching counts as a hit, subnormal direction components read as signed
// zeros (isect::canonical_dir), invalid rays → kInvalid, degenerate primitives → kMiss.
// The derivation and the exactness argument are in docs/reference.md.
//
//   isect::Ray r{{0, 0, -1}, {0, 0, 1}};
//   isect::ref::ExactHit h = isect::ref::box(r, isect::Box{{-1, -1, 0}, {1, 1, 2}});
//   // h.status == kHit, h.t == 1, h.entry_axis == 2, h.ng == (0, 0, -1), h.u == h.v == 0.5
#pragma once

#include <gmpxx.h>

#include <glm/vec3.hpp>

#include <cstdint>
#include <vector>

#include "isect/hit.h"
#include "isect/primitives.h"
#include "isect/ray.h"

namespace isect::ref {

/// The exact answer for one ray against one solid (Box or Obb).
/// On kMiss and kInvalid every other field is zero (t, t_exit, ng, u, v), touching is false and
/// entry_axis is −1.
struct ExactHit {
  HitStatus status = kMiss;
  float t = 0.0f;         ///< RN(max(tnear, t_enter)): where the closed segment first meets the solid
  float t_exit = 0.0f;    ///< RN(min(tfar, t_exit)): where it last meets it
  bool touching = false;  ///< the exact enter and exit above are equal: the segment meets the solid in one point
  int entry_axis = -1;    ///< slab entered at t_enter when t_enter ≥ tnear (ties: lowest axis); −1 when starting inside
  glm::vec3 ng{0.0f};     ///< outward normal of the entered face (Box: unit; Obb: ±axes[i] as given); 0 when entry_axis < 0
  float u = 0.0f;         ///< entry point on the face along axis (a+1)%3, in [0, 1], correctly rounded
  float v = 0.0f;         ///< … along axis (a+2)%3
};

/// One grid cell visited by a ray, in order of t.
struct ExactCell {
  std::int32_t cell = -1;   ///< x + nx·(y + ny·z)
  float t_enter = 0.0f;     ///< RN of the exact start of the cell's piece of the segment
  float t_exit = 0.0f;      ///< RN of the exact end (the piece is half-open there unless it is the last)
  bool zero_length = false; ///< the piece is a single point (exact start == exact end)
};

/// Exact hit of the closed ray segment with the closed axis-aligned box.
ExactHit box(const Ray& ray, const Box& b);

/// Exact hit with the oriented box { p : |axes[i]·(p − center)| ≤ half[i] }, axes[i] the columns,
/// used exactly as given (no orthonormality is assumed).
ExactHit obb(const Ray& ray, const Obb& b);

/// The cells the DDA definition visits (docs/reference.md): the segment clipped to [tnear, tfar]
/// and to the closed grid box, split into cells half-open in the direction of travel, with exact
/// ties (a ray through an edge or a corner steps on all tied axes at once). Empty for invalid
/// rays, degenerate grids and misses. Throws std::invalid_argument if grid_boundary is not
/// increasing along the walk (possible only with about 2^22 or more cells on an axis).
std::vector<ExactCell> grid_cells(const Ray& ray, const Grid& g);

/// The exact rational value of a finite float (NaN and infinities are not rationals: undefined).
mpq_class exact(float f);

/// The float nearest to q, ties to even (correct rounding, subnormals included; overflow → ±inf).
float round_nearest(const mpq_class& q);

/// Signed distance of a and b on the ordered line of floats: position(a) − position(b), where −0
/// and +0 share one position and consecutive floats differ by one (±inf sit one past ±kMaxFloat).
/// kUlpNan when either is NaN.
std::int64_t ulp_diff(float a, float b);

/// What ulp_diff returns when a or b is NaN (larger than any distance between two non-NaN floats, which is < 2^33).
inline constexpr std::int64_t kUlpNan = std::int64_t{1} << 40;

}  // namespace isect::ref
