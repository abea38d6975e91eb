// isect/primitives.h — the primitive types as plain data (GLM at the API boundary).
//
// Each type says when it is degenerate; a degenerate primitive is missed by every ray.
#pragma once

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include <cmath>

namespace isect {

/// Axis-aligned box, a closed solid: { p : lo ≤ p ≤ hi }. Flat and point boxes (lo = hi on some
/// axes) are proper closed sets and can be hit; lo > hi on any axis or a non-finite coordinate
/// makes the box degenerate.
struct Box {
  glm::vec3 lo{0.0f};
  glm::vec3 hi{0.0f};
};

/// Oriented box, a closed solid defined as the intersection of three slabs
///   { p : |axes[i] · (p − center)| ≤ half[i], i = 0, 1, 2 }
/// where axes[i] is the i-th column. With orthonormal axes this is the box of half-extents `half`.
/// Negative half-extents, non-finite values or a zero axis make it degenerate.
struct Obb {
  glm::vec3 center{0.0f};
  glm::vec3 half{0.5f};
  glm::mat3 axes{1.0f};
};

/// Uniform grid of cells[0]·cells[1]·cells[2] equal boxes spanning [lo, hi]. Cell (x, y, z) is the
/// closed box lo + (x, y, z)·size … lo + (x+1, y+1, z+1)·size with size = (hi − lo) / cells,
/// computed the way docs/box.md states. Degenerate when lo ≥ hi on an axis, a count is < 1, or a
/// value is non-finite.
struct Grid {
  glm::vec3 lo{0.0f};
  glm::vec3 hi{1.0f};
  glm::ivec3 cells{1};
};

inline bool all_finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

inline bool is_degenerate(const Box& b) {
  return !all_finite(b.lo) || !all_finite(b.hi) || b.lo.x > b.hi.x || b.lo.y > b.hi.y || b.lo.z > b.hi.z;
}
inline bool is_degenerate(const Obb& b) {
  if (!all_finite(b.center) || !all_finite(b.half)) return true;
  if (b.half.x < 0.0f || b.half.y < 0.0f || b.half.z < 0.0f) return true;
  for (int i = 0; i < 3; ++i) {
    if (!all_finite(b.axes[i])) return true;
    if (b.axes[i].x == 0.0f && b.axes[i].y == 0.0f && b.axes[i].z == 0.0f) return true;
  }
  return false;
}
inline bool is_degenerate(const Grid& g) {
  if (!all_finite(g.lo) || !all_finite(g.hi)) return true;
  for (int a = 0; a < 3; ++a)
    if (!(g.lo[a] < g.hi[a]) || g.cells[a] < 1) return true;
  return false;
}

/// Boundary plane i (0 … cells[a]) of a grid along axis a, the one formula every kernel and the
/// exact reference use: size = (hi − lo) / n rounded to float; b_i = lo + i·size rounded to float
/// (two roundings, no FMA); b_0 = lo and b_n = hi exactly.
inline float grid_boundary(const Grid& g, int a, int i) {
  if (i <= 0) return g.lo[a];
  if (i >= g.cells[a]) return g.hi[a];
  const float size = (g.hi[a] - g.lo[a]) / static_cast<float>(g.cells[a]);
  const float offset = static_cast<float>(i) * size;
  return g.lo[a] + offset;
}

}  // namespace isect
