// isect/primitives.h — the primitive types as plain data (GLM at the API boundary).
//
// Each type says when it is degenerate; a degenerate primitive is missed by every ray.
#pragma once

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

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
/// computed the way docs/box.md states. Degenerate when lo ≥ hi on an axis, a count is < 1, a
/// value is non-finite, or hi − lo overflows float on an axis (its interior boundaries would be
/// infinite: grid_boundary).
struct Grid {
  glm::vec3 lo{0.0f};
  glm::vec3 hi{1.0f};
  glm::ivec3 cells{1};
};

/// Triangle v0, v1, v2: a two-sided surface with zero thickness. Winding and normal follow the
/// right-hand rule: ng = (v1 − v0) × (v2 − v0); barycentrics (u, v) weight v1 and v2, so the hit
/// point is (1 − u − v)·v0 + u·v1 + v·v2 (Embree's convention: its e1 = v0 − v1, e2 = v2 − v0 and
/// Ng = e2 × e1 are the same vector). Its boundary (edges and vertices) belongs to it. A ray
/// parallel to its plane, including one inside the plane, misses it. Degenerate (missed by every
/// ray) when a coordinate is non-finite or the vertices are collinear (see is_degenerate).
struct Triangle {
  glm::vec3 v0{0.0f}, v1{0.0f}, v2{0.0f};
};

/// Quad v0, v1, v2, v3 (in order around its boundary), split like Embree's quad geometry into the
/// triangles (v0, v1, v3) and (v2, v3, v1), sharing the diagonal v1–v3. One primitive id; (u, v)
/// over the quad: v0 ↦ (0, 0), v1 ↦ (1, 0), v2 ↦ (1, 1), v3 ↦ (0, 1); the second triangle's
/// barycentrics (u', v') map to (1 − u', 1 − v'). ng is the normal of the half that was hit.
/// Degenerate when a coordinate is non-finite; a half that is collinear is missed on its own.
struct Quad {
  glm::vec3 v0{0.0f}, v1{0.0f}, v2{0.0f}, v3{0.0f};
};

/// Indexed triangle mesh with shared vertices: the neighbours of an edge read the same floats, which
/// is what watertight kernels need. In a scene it becomes one Triangle per face, all with the mesh's
/// id and the face index as sub-index.
struct Mesh {
  std::vector<glm::vec3> vertices;
  std::vector<std::array<std::int32_t, 3>> faces;
};

/// Sphere { p : |p − center| = radius }: a surface, not a solid, so a ray starting inside hits it
/// on the way out. A ray meets it at the roots t0 ≤ t1 of |o + t·d − center|² = radius²; a tangent
/// ray (double root, t0 = t1) hits. The normal is the unit outward normal (p − center) / radius,
/// whichever side the ray comes from. Degenerate (missed by every ray) when a value is non-finite
/// or radius ≤ 0 (a point sphere has no surface area to hit).
struct Sphere {
  glm::vec3 center{0.0f};
  float radius = 1.0f;
};

/// Disk { p : n·(p − center) = 0, |p − center| ≤ radius } with n = normal (any non-zero length): a
/// closed, two-sided flat surface; its rim belongs to it. A ray meets it at the one root
/// t = n·(center − o) / (n·d) (sub-index 0); a ray parallel to its plane (n·d exactly 0), including
/// one inside the plane, misses it, like a triangle. The reported normal is the unit normal
/// n/|n| whichever side the ray comes from; (u, v) are the angle about n and the distance from the
/// centre over the radius (docs/quadric.md, "Disks and planes"). Degenerate (missed by every ray)
/// when a value is non-finite, the normal is zero or radius ≤ 0.
struct Disk {
  glm::vec3 center{0.0f};
  glm::vec3 normal{0.0f, 0.0f, 1.0f};
  float radius = 1.0f;
};

/// Plane { p : n·p = offset } with n = normal (any non-zero length): an unbounded two-sided
/// surface. A ray meets it at t = (offset − n·o) / (n·d) (sub-index 0); n·d exactly 0 misses. The
/// reported normal is n/|n|; (u, v) are the hit point's coordinates along the plane's tangent
/// frame (docs/quadric.md, "Disks and planes"). Degenerate when a value is non-finite or the normal
/// is zero.
struct Plane {
  glm::vec3 normal{0.0f, 0.0f, 1.0f};
  float offset = 0.0f;
};

/// Cylinder of radius `radius` around the segment p0 → p1: the side { p : distance(p, line) =
/// radius, 0 ≤ (p − p0)·(p1 − p0) ≤ |p1 − p0|² } and, when `caps`, the two closed discs of that
/// radius at p0 (cap 0) and p1 (cap 1). A surface, not a solid: a ray meets the side at the roots
/// t0 ≤ t1 of its quadratic (sub 0 entering, sub 1 exiting; a tangent ray has one root, sub 0) and
/// the caps at one root each (sub 2, sub 3); the rims belong to both the side and the cap. A ray
/// parallel to the axis misses the side (also one running on it); a ray parallel to the cap planes
/// misses the caps. The normal is the unit outward normal: radial on the side, −axis on cap 0 and
/// +axis on cap 1; (u, v) are the angle about the axis over 2π and the axial parameter (side) or
/// the relative radius (caps) (docs/quadric.md, "Cylinders"). Degenerate (missed by every ray)
/// when a value is non-finite, p0 == p1, |p1 − p0| exceeds the float range or radius ≤ 0.
struct Cylinder {
  glm::vec3 p0{0.0f};
  glm::vec3 p1{0.0f, 0.0f, 1.0f};
  float radius = 1.0f;
  bool caps = true;
};

/// Ellipsoid { p : Σ_i (axes[i]·(p − center) / radii[i])² = 1 } with axes[i] the i-th column (the
/// direction of semi-axis i in world coordinates; the scene JSON's "rotation" rows): a surface, like
/// a sphere, met at the roots t0 ≤ t1 (sub-indices 0 entering, 1 exiting); a tangent ray (double
/// root) hits once. The normal is the unit outward normal (the gradient Σ_i axes[i]·x_i/radii[i] at
/// the local point x_i = axes[i]·(p − center)/radii[i], normalized); (u, v) are the longitude and polar
/// angle of x about the ellipsoid's own third axis (docs/quadric.md, "Ellipsoids"). Degenerate when a
/// value is non-finite, a radius is ≤ 0, or the axes are not orthonormal to kEllipsoidAxesTolerance.
struct Ellipsoid {
  glm::vec3 center{0.0f};
  glm::vec3 radii{1.0f};
  glm::mat3 axes{1.0f};
};

/// Largest |axes[i]·axes[j] − δij| (in double) of a non-degenerate ellipsoid: the scene JSON's 1e-5.
inline constexpr double kEllipsoidAxesTolerance = 1e-5;

/// Cone frustum around the segment p0 → p1 with radius r0 at p0 and r1 at p1, linear in between
/// (r0 or r1 may be 0: an apex): the side { p : distance(p, line) = r0 + (r1 − r0)·s,
/// s = (p − p0)·(p1 − p0)/|p1 − p0|² ∈ [0, 1] } and, when `caps`, the closed discs of radius r0 at
/// p0 (cap 0) and r1 at p1 (cap 1); a cap of radius 0 is no disc. A surface like the cylinder: the
/// side's roots t0 ≤ t1 (sub 0, 1; a tangent ray has one root, sub 0), the caps sub 2, 3, rims on
/// both pieces. A ray along a line of the side (a generator) misses the side. The normal is the
/// unit outward normal of the side (at the apex the one of the generator in the direction of the
/// frame vector b1), ∓axis on the caps; (u, v) as the cylinder's (docs/quadric.md, "Cones").
/// Degenerate when a value is non-finite, p0 == p1, |p1 − p0| exceeds the float range, a radius is
/// negative or both are 0.
struct Cone {
  glm::vec3 p0{0.0f};
  float r0 = 1.0f;
  glm::vec3 p1{0.0f, 0.0f, 1.0f};
  float r1 = 0.0f;
  bool caps = true;
};

/// General quadric surface clipped by a closed axis-aligned box:
///   { p : lo ≤ p ≤ hi, Q(p) = 0 },  Q(p) = A x² + B y² + C z² + D xy + E xz + F yz + G x + H y + I z + J
/// with coef = {A, B, C, D, E, F, G, H, I, J} (the scene JSON's "coefficients", in that order).
/// A surface: a ray meets it at the roots t0 ≤ t1 of Q(o + t·d) = a·t² + b·t + c (sub 0, sub 1)
/// whose points lie in the box; a tangent ray (double root) and a ray along which Q is linear
/// (a = 0: one root) hit once, as sub 0; a line lying in the surface (a = b = c = 0) misses. The
/// normal is the gradient ∇Q at the hit, normalized (pointing to the side where Q > 0; −d/|d| at a
/// singular point, ∇Q = 0); (u, v) are the hit point's position in the box, normalized to [0, 1],
/// on the two axes other than the normal's largest component (docs/quadric.md, "General
/// quadrics"). Degenerate (missed by every ray) when a value is non-finite, lo > hi on an axis, or
/// all of A … I are zero.
struct Quadric {
  std::array<float, 10> coef{1.0f, 1.0f, 1.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, -1.0f};
  glm::vec3 lo{-1.0f};
  glm::vec3 hi{1.0f};
};

/// The two triangles of a quad (docs/triangle.md): half 0 = (v0, v1, v3), half 1 = (v2, v3, v1).
inline Triangle quad_half(const Quad& q, int half) {
  return half == 0 ? Triangle{q.v0, q.v1, q.v3} : Triangle{q.v2, q.v3, q.v1};
}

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
    if (!(g.lo[a] < g.hi[a]) || g.cells[a] < 1 || !std::isfinite(g.hi[a] - g.lo[a])) return true;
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

/// True when the cross product (v1 − v0) × (v2 − v0), evaluated in double, is exactly zero on all
/// three components: the vertices are collinear (or coincide) as far as double arithmetic sees.
/// This predicate *defines* a collinear triangle for every kernel and for the exact reference, so
/// that all of them agree on which triangles are skipped.
inline bool is_collinear(const Triangle& t) {
  const double ax = double(t.v1.x) - t.v0.x, ay = double(t.v1.y) - t.v0.y, az = double(t.v1.z) - t.v0.z;
  const double bx = double(t.v2.x) - t.v0.x, by = double(t.v2.y) - t.v0.y, bz = double(t.v2.z) - t.v0.z;
  return ay * bz - az * by == 0.0 && az * bx - ax * bz == 0.0 && ax * by - ay * bx == 0.0;
}
inline bool is_degenerate(const Triangle& t) {
  return !all_finite(t.v0) || !all_finite(t.v1) || !all_finite(t.v2) || is_collinear(t);
}
inline bool is_degenerate(const Sphere& s) { return !all_finite(s.center) || !std::isfinite(s.radius) || !(s.radius > 0.0f); }
inline bool is_zero(const glm::vec3& v) { return v.x == 0.0f && v.y == 0.0f && v.z == 0.0f; }
inline bool is_degenerate(const Disk& d) {
  return !all_finite(d.center) || !all_finite(d.normal) || is_zero(d.normal) || !std::isfinite(d.radius) ||
         !(d.radius > 0.0f);
}
inline bool is_degenerate(const Plane& p) { return !all_finite(p.normal) || is_zero(p.normal) || !std::isfinite(p.offset); }
inline bool is_degenerate(const Cylinder& c) {
  if (!all_finite(c.p0) || !all_finite(c.p1) || !std::isfinite(c.radius) || !(c.radius > 0.0f)) return true;
  const double ax = double(c.p1.x) - c.p0.x, ay = double(c.p1.y) - c.p0.y, az = double(c.p1.z) - c.p0.z;
  const double len2 = ax * ax + ay * ay + az * az;
  return len2 == 0.0 || !(len2 <= 0x1.fffffep+127 * 0x1.fffffep+127);
}
inline bool is_degenerate(const Ellipsoid& e) {
  if (!all_finite(e.center) || !all_finite(e.radii)) return true;
  if (!(e.radii.x > 0.0f) || !(e.radii.y > 0.0f) || !(e.radii.z > 0.0f)) return true;
  for (int i = 0; i < 3; ++i)
    if (!all_finite(e.axes[i])) return true;
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) {
      double dot = 0.0;
      for (int c = 0; c < 3; ++c) dot += static_cast<double>(e.axes[i][c]) * static_cast<double>(e.axes[j][c]);
      if (!(std::fabs(dot - (i == j ? 1.0 : 0.0)) <= kEllipsoidAxesTolerance)) return true;
    }
  return false;
}
inline bool is_degenerate(const Cone& c) {
  if (!std::isfinite(c.r0) || !std::isfinite(c.r1) || !(c.r0 >= 0.0f) || !(c.r1 >= 0.0f)) return true;
  if (c.r0 == 0.0f && c.r1 == 0.0f) return true;
  return is_degenerate(Cylinder{c.p0, c.p1, 1.0f, c.caps});
}

inline bool is_degenerate(const Quadric& q) {
  if (!all_finite(q.lo) || !all_finite(q.hi) || q.lo.x > q.hi.x || q.lo.y > q.hi.y || q.lo.z > q.hi.z) return true;
  bool varies = false;
  for (int i = 0; i < 10; ++i) {
    if (!std::isfinite(q.coef[static_cast<std::size_t>(i)])) return true;
    if (i < 9 && q.coef[static_cast<std::size_t>(i)] != 0.0f) varies = true;
  }
  return !varies;
}
inline bool is_degenerate(const Quad& q) {
  return !all_finite(q.v0) || !all_finite(q.v1) || !all_finite(q.v2) || !all_finite(q.v3) ||
         (is_collinear(quad_half(q, 0)) && is_collinear(quad_half(q, 1)));
}

}  // namespace isect
