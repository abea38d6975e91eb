// isect/triangle/offset.h — where a ray that leaves a triangle should start, so that the variant
// that found the hit does not find the same triangle again (a "self-hit").
//
// Usage (a secondary ray from a hit, tnear = 0):
//   const isect::SingleHit h = isect::intersect_triangle<isect::TriangleWatertight>(ray, tri);
//   const glm::vec3 org = isect::offset_origin<isect::TriangleWatertight>(tri, h.u, h.v, dir);
//   const isect::Ray next{org, dir, 0.0f, isect::kMaxFloat};
//
// Method. The hit point p = v0 + u·(v1 − v0) + v·(v2 − v0) is formed in double from the float
// vertices and the kernel's (u, v): whatever (u, v) are, that point lies on the triangle's exact
// plane up to a double rounding (about 2^-52·M below). It is moved by δ along the unit normal
// n̂ = ng/|ng| towards the side the new direction points to (sign of dir·ng), and each coordinate
// is rounded to float away from p in the direction of its offset component, so the float origin is
// at least δ − 2^-50·M from the plane on the right side. With
//   u = 2^-24, L = the longest edge, A = |(v1 − v0) × (v2 − v0)|, Λ = L³ / A (≥ 2L/√3; large for
//   needles and slivers), M = the largest |coordinate| of the vertices,
// the distance is δ = u·(c_Λ·Λ + c_M·M), with (c_Λ, c_M) per variant (kRecommendedOffset below).
//
// Why those two terms (docs/triangle.md, "Reintersection", has the derivation): a kernel reports a
// hit only when its float evaluation of "which side of the plane is the origin" (Möller's T, the
// watertight T, Plücker's (v0 − org)·ng, Baldwin–Weber's oz) has the wrong sign, or when its det
// (dir against the plane) has the wrong sign and the barycentric test still passes. Both need the
// origin within the kernel's rounding error of the plane. The kernels that work on vertices minus
// the origin (Möller, Plücker, watertight) err by a few units of u·|org − v0|·|e1|·|e2|/A ≤ u·Λ:
// the plane that rounded edge vectors describe is tilted by u·|e1||e2|/A, and only differences of
// nearby floats enter. Baldwin–Weber's transform holds v0·ng rounded in float and computes oz as a
// sum of M-sized terms, so it also errs by a few u·M. moller_double evaluates in double, so its
// error is 2^-29 times smaller: δ only has to survive the rounding of the origin to float.
//
// What is promised (tests/triangle_reintersect_test.cpp asserts it): a ray with tnear = 0 from
// offset_origin<Policy>(tri, u, v, dir), for (u, v) from that policy's hit on tri (any (u, v) in
// [0, 1]² works: the point need only lie on the plane) and any dir, is not reported as hitting tri
// by that policy — for triangles of size 2^-30 … 2^30 (moller_double: 2^-60 … 2^60). Beyond that
// the float kernels' T, a product of three lengths, underflows to 0 (t = 0 = tnear: a hit whatever
// the offset) or overflows; the test prints those rates. What is not promised:
// that nothing else is skipped — every surface closer than δ to p on that side is stepped over, and
// in a mesh the offset point near an edge can be on the far side of a neighbour's plane.
// A dir with dir·ng = 0 (in double) is offset towards +ng. A degenerate triangle (never hit)
// returns p unmoved. The origin is ±inf when p + δ·n̂ leaves the float range (the ray is then
// invalid and misses everything).
#pragma once

#include <glm/vec3.hpp>

#include <cmath>
#include <limits>

#include "isect/offset_common.h"
#include "isect/primitives.h"
#include "isect/ray.h"
#include "isect/triangle/baldwin_weber.h"
#include "isect/triangle/moller.h"
#include "isect/triangle/moller_double.h"
#include "isect/triangle/pluecker.h"
#include "isect/triangle/watertight.h"

namespace isect {

/// The two coefficients of δ = 2^-24·(lambda·Λ + magnitude·M), see the top of this file.
struct OriginOffset {
  double lambda = 0.0;     ///< c_Λ: times u·L³/A (shape and size of the triangle)
  double magnitude = 0.0;  ///< c_M: times u·max |coordinate| (distance from the coordinate origin)
};

/// The offset each variant's reintersection promise is stated (and tested) with.
template <class Policy>
inline constexpr OriginOffset kRecommendedOffset{};
template <>
inline constexpr OriginOffset kRecommendedOffset<TriangleMoller>{64.0, 0x1p-20};
template <>
inline constexpr OriginOffset kRecommendedOffset<TrianglePluecker>{64.0, 0x1p-20};
template <>
inline constexpr OriginOffset kRecommendedOffset<TriangleWatertight>{64.0, 0x1p-20};
template <>
inline constexpr OriginOffset kRecommendedOffset<TriangleBaldwinWeber>{64.0, 64.0};
template <>
inline constexpr OriginOffset kRecommendedOffset<TriangleMollerDouble>{0x1p-16, 0x1p-20};

/// δ for a triangle (in the units of its coordinates); 0 for a degenerate triangle.
inline double offset_distance(const Triangle& tri, OriginOffset c) {
  using namespace offset_detail;
  if (is_degenerate(tri)) return 0.0;
  const Dvec v0 = d(tri.v0), v1 = d(tri.v1), v2 = d(tri.v2);
  const double l = std::fmax(norm(sub(v1, v0)), std::fmax(norm(sub(v2, v0)), norm(sub(v2, v1))));
  const double area2 = norm(cross(sub(v1, v0), sub(v2, v0)));
  double m = 0.0;
  for (const glm::vec3& v : {tri.v0, tri.v1, tri.v2})
    m = std::fmax(m, std::fmax(std::fabs(v.x), std::fmax(std::fabs(v.y), std::fabs(v.z))));
  return 0x1p-24 * (c.lambda * (l * (l / area2) * l) + c.magnitude * m);
}

/// The origin for a ray leaving tri at barycentrics (u, v) (weights of v1 and v2) in direction
/// dir, offset by δ(c) to the side dir points to; see the top of this file.
inline glm::vec3 offset_origin(const Triangle& tri, float u, float v, const glm::vec3& dir, OriginOffset c) {
  using namespace offset_detail;
  const Dvec v0 = d(tri.v0), e1 = sub(d(tri.v1), v0), e2 = sub(d(tri.v2), v0);
  const Dvec p{v0.x + (u * e1.x + v * e2.x), v0.y + (u * e1.y + v * e2.y), v0.z + (u * e1.z + v * e2.z)};
  const double delta = offset_distance(tri, c);
  if (delta == 0.0) return glm::vec3(narrow_to_float(p.x), narrow_to_float(p.y), narrow_to_float(p.z));
  const Dvec n = cross(e1, e2);
  // The side as the kernels read the direction: subnormal components are zeros (ray.h).
  const Dvec w{canonical_dir(dir.x), canonical_dir(dir.y), canonical_dir(dir.z)};
  const double s = (dot(w, n) < 0.0 ? -delta : delta) / norm(n);
  const Dvec off{s * n.x, s * n.y, s * n.z};
  return glm::vec3(round_away(p.x + off.x, off.x), round_away(p.y + off.y, off.y), round_away(p.z + off.z, off.z));
}

/// offset_origin with the offset recommended for the variant that found the hit.
template <class Policy>
inline glm::vec3 offset_origin(const Triangle& tri, float u, float v, const glm::vec3& dir) {
  return offset_origin(tri, u, v, dir, kRecommendedOffset<Policy>);
}

}  // namespace isect
