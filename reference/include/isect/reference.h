// isect/reference.h — exact ground truth for the box family (Box, Obb, Grid), for triangles and
// quads, for spheres, for disks and planes, for cylinders, ellipsoids and general quadrics, from
// float inputs.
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

/// The exact answer for one ray against one triangle or quad (conventions of primitives.h).
/// On kMiss and kInvalid every other field keeps the default below (zeros, false, half −1).
struct ExactTriHit {
  HitStatus status = kMiss;
  float t = 0.0f;          ///< RN of the exact ((v0 − org)·ng) / (dir·ng), in [tnear, tfar]
  float u = 0.0f;          ///< RN of the exact barycentric of v1 (quads: the quad's u, see quad())
  float v = 0.0f;          ///< RN of the exact barycentric of v2 (quads: the quad's v)
  glm::vec3 ng{0.0f};      ///< RN of each component of the exact (v1 − v0) × (v2 − v0) of the triangle (half) hit; ±inf on overflow
  bool on_edge = false;    ///< the hit point is exactly on an edge of the triangle (half): u, v or 1 − u − v is exactly 0
  bool on_vertex = false;  ///< … exactly at a vertex: two of them are exactly 0
  int half = -1;           ///< quads: the half hit, 0 = (v0, v1, v3), 1 = (v2, v3, v1); triangles: −1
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

/// Exact hit of the closed segment with the closed two-sided triangle: det = dir·ng exactly 0
/// (parallel or in-plane ray, zero direction) misses; otherwise the hit point at the exact t must
/// have exact barycentrics u, v, 1 − u − v ≥ 0 (edges and vertices hit) and t ∈ [tnear, tfar].
/// is_degenerate(tri) (non-finite or is_collinear) misses.
ExactTriHit triangle(const Ray& ray, const Triangle& tri);

/// Exact hit with the quad's two halves quad_half(q, 0), quad_half(q, 1): the smaller exact t
/// wins, an exact tie goes to half 0; a half that is_collinear is skipped, is_degenerate(q) misses.
/// (u, v) over the quad: half 0 reports its (u, v), half 1 reports (1 − u', 1 − v') of its own
/// barycentrics, computed exactly and rounded once.
ExactTriHit quad(const Ray& ray, const Quad& q);

/// The exact answer for one ray against one sphere (primitives.h: a surface; roots t0 ≤ t1 of
/// |o + t·d − c|² = r²). With f = o − c, a = d·d, b' = f·d, c' = f·f − r², the discriminant
/// Δ' = b'² − a·c' = a·(r² − h²) (h the distance from the centre to the ray's line) is an exact
/// rational and so are the comparisons of the roots (−b' ± √Δ')/a with tnear and tfar (decided by
/// squaring, with the signs taken care of). t0, t1 and the normals are correctly rounded: exactly
/// through rationals when Δ' is a square, else from MPFR at 256 bits or more (docs/quadric.md,
/// "Accuracy"). A zero (or all-subnormal) direction has no quadratic and misses, as does
/// is_degenerate(sphere). On kInvalid every field keeps its default; on kMiss `real_roots` and,
/// when it is true, t0, t1, n0, n1 and `tangent` still describe the line's roots.
struct ExactSphereHit {
  HitStatus status = kMiss;
  bool real_roots = false;  ///< Δ' ≥ 0: the ray's line meets the sphere
  bool tangent = false;     ///< Δ' = 0 exactly: one double root, t0 == t1, reported once (sub 0)
  int count = 0;            ///< roots in [tnear, tfar]: 0, 1 or 2 (a tangent root counts once)
  bool in0 = false;         ///< t0 ∈ [tnear, tfar], decided exactly
  bool in1 = false;         ///< t1 ∈ [tnear, tfar] (false for a tangent ray: its one root is t0)
  float t0 = 0.0f;          ///< RN of the entering root (−b' − √Δ')/a
  float t1 = 0.0f;          ///< RN of the exiting root (−b' + √Δ')/a
  glm::vec3 n0{0.0f};       ///< RN of each component of the unit outward normal (f + t0·d)/r at the exact t0
  glm::vec3 n1{0.0f};       ///< … at the exact t1
  int sub = -1;             ///< the reported (closest) root: 0 = t0, 1 = t1; −1 on a miss
  float t = 0.0f;           ///< the reported root: t0 if in0, else t1 if in1
  glm::vec3 ng{0.0f};       ///< the normal at the reported root (n0 or n1)
  double gap = 0.0;         ///< RN (double) of Δ'/(a·r²) = 1 − h²/r²: 0 tangent, < 0 miss, 1 through the centre; 0 when undefined
};

/// Exact hit of the closed segment with the sphere surface; the reported root is the smallest in
/// [tnear, tfar] (a ray starting inside reports the exiting root, sub 1).
ExactSphereHit sphere(const Ray& ray, const Sphere& s);

/// Exact hit of the closed segment with the ellipsoid surface (primitives.h), in the same fields
/// as a sphere: with M the rational matrix of rows axes[i]/radii[i], g = M·(o − c) and h = M·d,
/// the roots t0 ≤ t1 of |g + t·h|² = 1; decisions exact (no tolerance), t0 and t1 correctly
/// rounded, normals at 320 bits (docs/quadric.md, "Exact reference for ellipsoids"); `gap` is
/// RN(D/A) = 1 − |l|² for the perpendicular l in the unit frame. is_degenerate(e) misses.
ExactSphereHit ellipsoid(const Ray& ray, const Ellipsoid& e);

/// The exact answer for one ray against one disk or plane (primitives.h: a two-sided surface met at
/// one root). With the direction read as the kernels read it (canonical_dir), den = n·d and
/// num = n·(c − o) (disk) or offset − n·o (plane) are exact rationals, and so is t = num/den: the
/// hit is decided exactly (den = 0 misses; t ∈ [tnear, tfar]; for a disk |o + t·d − c|² ≤ r²,
/// the rim included) and t is rounded once. The normal is RN of each component of n/|n|, exact
/// through rationals when |n|² is a rational square, else from MPFR at 256 bits or more
/// (docs/quadric.md, "Exact reference for disks and planes"). On kInvalid every field keeps its
/// default; on kMiss `parallel`, and when it is false `t_line`, still describe the line's root.
struct ExactPlanarHit {
  HitStatus status = kMiss;
  float t = 0.0f;        ///< RN of the exact root, on a hit
  float t_line = 0.0f;   ///< RN of the exact root of the line (also on a miss), 0 when parallel
  glm::vec3 ng{0.0f};    ///< RN of each component of n/|n|, on a hit
  bool parallel = false; ///< n·d = 0 exactly (a zero direction included): no root
  bool on_rim = false;   ///< disks: the exact hit point is exactly on the rim (|p − c| = r)
  int sub = -1;          ///< 0 on a hit, −1 on a miss
};

/// Exact hit of the closed segment with the closed disk; is_degenerate(disk) misses.
ExactPlanarHit disk(const Ray& ray, const Disk& d);
/// Exact hit of the closed segment with the plane; is_degenerate(plane) misses.
ExactPlanarHit plane(const Ray& ray, const Plane& p);
/// RN of each component of n/|n| for a finite non-zero n (the reference's normal of disks and planes).
glm::vec3 unit_normal(const glm::vec3& n);

/// The exact answer for one ray against one cylinder (primitives.h: a surface of up to four pieces,
/// sub 0, 1 the side's roots t0 ≤ t1, sub 2, 3 the caps at p0 and p1). With F = o − p0, A = p1 − p0
/// (exact rationals), the direction read as the kernels read it (canonical_dir), a = |d×A|²,
/// b = (F×A)·(d×A), c = |F×A|² − r²·|A|² and Δ = b² − a·c, the side roots are (−b ∓ √Δ)/a; a = 0
/// (a ray parallel to the axis, or a zero direction) has none. Every decision — Δ's sign, the roots
/// against tnear, tfar and the axial range 0 ≤ (F + t·d)·A ≤ |A|², the caps' rational roots against
/// the segment and the radius |(F + t·d)×A|² ≤ r²·|A|², and the order of the pieces' roots — is
/// made exactly (the surds by squaring), so no tolerance is used and no case is undecided. Roots
/// and normal components are correctly rounded: exactly through rationals when Δ (caps: |A|²) is
/// a rational square, else from MPFR at 256 bits or more with a cancellation-free form
/// (docs/quadric.md, "Exact reference for cylinders"). On kInvalid every field keeps its default.
struct ExactCylinderHit {
  HitStatus status = kMiss;
  bool parallel = false;    ///< a = 0 exactly: no side roots
  bool real_roots = false;  ///< Δ ≥ 0 and a > 0: the ray's line meets the infinite side
  bool tangent = false;     ///< Δ = 0 exactly: one side root, reported as sub 0
  bool in[4] = {false, false, false, false};  ///< piece hit (root in [tnear, tfar] and on the piece)
  float ts[4] = {0.0f, 0.0f, 0.0f, 0.0f};     ///< RN of each hit piece's root (0 elsewhere)
  bool on_rim = false;      ///< some hit point lies exactly on a rim (axial 0 or |A|² on the side, radius r on a cap)
  int count = 0;            ///< pieces hit
  int sub = -1;             ///< the reported (closest) piece: smallest exact root, the lower sub on ties; −1 on a miss
  float t = 0.0f;           ///< ts[sub]
  glm::vec3 ng{0.0f};       ///< RN per component of the unit outward normal of piece `sub` at its exact root
  double gap = 0.0;         ///< RN (double) of Δ/(a·r²·|A|²) = 1 − h²/r² (h the line's distance from the axis); 0 when a = 0
};

/// Exact hit of the closed segment with the cylinder's pieces; is_degenerate(cylinder) misses.
ExactCylinderHit cylinder(const Ray& ray, const Cylinder& c);

/// The exact answer for one ray against one cone frustum (primitives.h: the cylinder's pieces and
/// sub-indices), in ExactCylinderHit's fields: with F = o − p0, A = p1 − p0, s = |A|², δ = r1 − r0
/// and ρ0 = r0·s + δ·(F·A), the side's quadratic has a = s·|d×A|² − δ²·(d·A)²,
/// b = s·(F×A)·(d×A) − ρ0·δ·(d·A), c = s·|F×A|² − ρ0², Δ = b² − a·c. `parallel`: a = 0 exactly (a
/// line parallel to a generator), whose one root −c/(2b) is rational (none when b = 0: the line lies
/// on the cone or misses it); `real_roots`: Δ ≥ 0 (a ≠ 0) or b ≠ 0 (a = 0); `gap`: RN (double) of
/// Δ/(b² + |a·c|) ∈ [−1, 1] (0 at tangency). Decisions are exact (no tolerance, no undecided case),
/// roots correctly rounded; the normal is evaluated at 1024 bits, at the apex the kernels'
/// convention (docs/quadric.md, "Exact reference for cones").
using ExactConeHit = ExactCylinderHit;

/// Exact hit of the closed segment with the cone's pieces; is_degenerate(cone) misses.
ExactConeHit cone(const Ray& ray, const Cone& c);
/// The exact answer for one ray against one general quadric clipped by its box (primitives.h:
/// roots t0 ≤ t1 of Q(o + t·d) = a·t² + b·t + c whose points lie in the closed box). The
/// coefficients a = Q₂(d), b = ∇Q(o)·d, c = Q(o) and Δ = b² − 4ac are exact rationals of the float
/// inputs (the direction read as the kernels read it, canonical_dir), and every decision is a sign
/// test on them: Δ's sign (Δ = 0 exactly: tangent, one root), a = 0 exactly (linear: one root
/// −c/b; a = b = 0 misses), and each root against tnear, tfar and the box's face parameters
/// (lo_i − o_i)/d_i, (hi_i − o_i)/d_i (or o_i against the slab when d_i = 0), the surds by
/// squaring with the signs taken care of. So no tolerance is used and no case is undecided.
/// Roots are correctly rounded: exactly through rationals when Δ is a rational square, else from
/// MPFR at 256 bits or more (the cancellation-free pair, mpfr_can_round). Normals ∇Q/|∇Q| at the
/// exact root at 320 bits (−d/|d| at a singular point). No (u, v). On kInvalid every field keeps
/// its default; on kMiss `real_roots`, t0, t1 still describe the line's roots.
struct ExactQuadricHit {
  HitStatus status = kMiss;
  bool real_roots = false;  ///< the line has a root: Δ ≥ 0 with a ≠ 0, or a = 0 and b ≠ 0
  bool linear = false;      ///< a = 0 exactly (b ≠ 0): one root −c/b, sub 0
  bool tangent = false;     ///< Δ = 0 exactly with a ≠ 0: one double root, sub 0
  bool in0 = false;         ///< t0 ∈ [tnear, tfar] and o + t0·d in the box, decided exactly
  bool in1 = false;         ///< the same for t1 (false when there is one root)
  bool on_box = false;      ///< a hit root's point lies exactly on a face of the box
  int count = 0;            ///< roots hit: 0, 1 or 2
  float t0 = 0.0f;          ///< RN of the smaller root (the one root when linear or tangent)
  float t1 = 0.0f;          ///< RN of the larger root (t0 when there is one root)
  glm::vec3 n0{0.0f};       ///< RN per component of ∇Q/|∇Q| at the exact t0 (on real_roots)
  glm::vec3 n1{0.0f};       ///< … at the exact t1
  double cos0 = 0.0;        ///< |∇Q·d|/(|∇Q|·|d|) at the exact t0 (0 tangent; 1 along the normal)
  double cos1 = 0.0;        ///< … at t1
  int sub = -1;             ///< the reported (closest) root: 0 = t0, 1 = t1; −1 on a miss
  float t = 0.0f;           ///< the reported root
  glm::vec3 ng{0.0f};       ///< the normal at the reported root
};

/// Exact hit of the closed segment with the clipped quadric; is_degenerate(quadric) misses.
ExactQuadricHit quadric(const Ray& ray, const Quadric& q);

/// Exact sign of the orientation of the point set: sign of det[b−a, c−a, d−a] (−1, 0, +1).
/// Positive when d lies on the side of the plane (a, b, c) that (b − a) × (c − a) points to.
/// Throws std::invalid_argument for a non-finite coordinate.
int orient3d(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d);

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
