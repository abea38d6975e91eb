// isect/quadric/sphere_offset.h — where a ray that leaves a sphere should start, so that the
// variant that found the hit does not find the same surface point again (a "self-hit").
//
// Usage (a secondary ray from a hit of `ray` at t, tnear = 0):
//   const isect::SphereHitPair h = isect::intersect_sphere<isect::SphereStable>(ray, sphere);
//   const glm::vec3 org = isect::sphere_offset_origin<isect::SphereStable>(sphere, ray, h.t[0], dir);
//   const isect::Ray next{org, dir, 0.0f, isect::kMaxFloat};
//
// Method. The hit point p = org + t·dir is formed in double and projected onto the exact sphere,
// q = c + r·(p − c)/|p − c| (double), so whatever the kernel's rounding of t, the point lies on
// the surface up to a double rounding. It is moved by δ along the unit outward normal
// n̂ = (q − c)/|q − c| towards the side the new direction points to (outwards when dir·n̂ ≥ 0,
// inwards otherwise), and each coordinate is rounded to float away from q in the direction of its
// offset component (offset_common.h), so the float origin is at least δ from the surface (up to
// the double rounding) on the right side. With u = 2^-24, r the radius and
// M = max(|c_x|, |c_y|, |c_z|) + r (the largest coordinate a surface point can have):
//   δ = u·(c_r·r + c_M·M), (c_r, c_M) per variant (kRecommendedSphereOffset below).
//
// Why those two terms (docs/quadric.md, "Reintersection"): an origin outside the sphere moving
// away from it has two negative roots, and one inside has roots of opposite signs with the
// negative one near 0; a kernel reports the point it leaves again only when its float c' = |f|² − r²
// (f = o − c) or its near root has the wrong sign. Both err by a few u·r² in c' (f is the
// difference of two floats, |f| ≈ r) and the near root by a few u·r, so an origin further than a
// few u·r from the surface is decided right: the c_r term. The c_M term covers the rounding of a
// point near the sphere to float coordinates, u·M per coordinate, which the projection cannot
// undo: the float origin is the one the kernel sees. sphere.double evaluates in double, so its
// c_r is 2^-29 times smaller and δ only has to survive the rounding of the origin to float.
//
// What is promised (tests/sphere_reintersect_test.cpp asserts it): a ray with tnear = 0 from
// sphere_offset_origin<Policy>(sphere, ray, t, dir), for t a hit of ray on the sphere reported by
// any sphere variant and any dir, is not reported as hitting the sphere within half the chord
// length 2r·|dir·n̂|/|dir| by that policy (outwards: not at all, a convex surface cannot be met
// again) — for radii 2^-60 … 2^60, centres up to 2^20 radii from the coordinate origin and
// |dir·n̂| ≥ 2^-10·|dir|. A ray closer to tangent than that is not a self-hit question: its
// far root is within a few δ/|cos| of the start (printed by the test, not promised). What is not
// promised: that nothing else is skipped — every surface closer than δ to q on that side is
// stepped over. A degenerate sphere (never hit) or p at the centre returns p rounded, unmoved.
// The origin is ±inf when q + δ·n̂ leaves the float range (the ray is then invalid and misses).
#pragma once

#include <glm/vec3.hpp>

#include <cmath>

#include "isect/offset_common.h"
#include "isect/primitives.h"
#include "isect/quadric/sphere_double.h"
#include "isect/quadric/sphere_naive.h"
#include "isect/quadric/sphere_stable.h"
#include "isect/ray.h"

namespace isect {

/// The two coefficients of δ = 2^-24·(radius·r + magnitude·M), see the top of this file.
struct SphereOriginOffset {
  double radius = 0.0;     ///< c_r: times u·r (the kernel's rounding relative to the radius)
  double magnitude = 0.0;  ///< c_M: times u·M (rounding the origin to float coordinates)
};

/// The offset each sphere variant's reintersection promise is stated (and tested) with.
template <class Policy>
inline constexpr SphereOriginOffset kRecommendedSphereOffset{};
template <>
inline constexpr SphereOriginOffset kRecommendedSphereOffset<SphereNaive>{64.0, 4.0};
template <>
inline constexpr SphereOriginOffset kRecommendedSphereOffset<SphereStable>{64.0, 4.0};
template <>
inline constexpr SphereOriginOffset kRecommendedSphereOffset<SphereDouble>{0x1p-16, 4.0};

/// δ for a sphere (in the units of its coordinates); 0 for a degenerate sphere.
inline double sphere_offset_distance(const Sphere& s, SphereOriginOffset c) {
  if (is_degenerate(s)) return 0.0;
  const double m = std::fmax(std::fabs(s.center.x), std::fmax(std::fabs(s.center.y), std::fabs(s.center.z))) +
                   static_cast<double>(s.radius);
  return 0x1p-24 * (c.radius * static_cast<double>(s.radius) + c.magnitude * m);
}

/// The origin for a ray leaving the sphere at the hit of `ray` at distance t, in direction dir,
/// offset by δ(c) to the side dir points to; see the top of this file.
inline glm::vec3 sphere_offset_origin(const Sphere& s, const Ray& ray, float t, const glm::vec3& dir,
                                      SphereOriginOffset c) {
  using namespace offset_detail;
  const Dvec o = d(ray.org), w = d(ray.dir), cen = d(s.center);
  const double td = t;
  const Dvec p{o.x + td * w.x, o.y + td * w.y, o.z + td * w.z};
  const Dvec f = sub(p, cen);
  const double len = norm(f);
  const double delta = sphere_offset_distance(s, c);
  if (delta == 0.0 || !(len > 0.0) || !std::isfinite(len))
    return glm::vec3(narrow_to_float(p.x), narrow_to_float(p.y), narrow_to_float(p.z));
  const Dvec n{f.x / len, f.y / len, f.z / len};
  const double r = s.radius;
  const Dvec q{cen.x + r * n.x, cen.y + r * n.y, cen.z + r * n.z};
  // The side as the kernels read the direction: subnormal components are zeros (ray.h).
  const Dvec v{canonical_dir(dir.x), canonical_dir(dir.y), canonical_dir(dir.z)};
  const double k = dot(v, n) < 0.0 ? -delta : delta;
  const Dvec off{k * n.x, k * n.y, k * n.z};
  return glm::vec3(round_away(q.x + off.x, off.x), round_away(q.y + off.y, off.y), round_away(q.z + off.z, off.z));
}

/// sphere_offset_origin with the offset recommended for the variant that found the hit.
template <class Policy>
inline glm::vec3 sphere_offset_origin(const Sphere& s, const Ray& ray, float t, const glm::vec3& dir) {
  return sphere_offset_origin(s, ray, t, dir, kRecommendedSphereOffset<Policy>);
}

}  // namespace isect
