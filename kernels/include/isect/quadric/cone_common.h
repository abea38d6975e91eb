// isect/quadric/cone_common.h — what both cone kernels share: the cone in registers (the
// cylinder's axis frame plus the two radii and the slope), the pieces → hits decision and the
// fields, both through the cylinder's code (quadric/cylinder_common.h: axial_hits, axial_finalize).
//
// Conventions (primitives.h, docs/quadric.md "Cones"): a cone frustum is a surface of up to four
// pieces with the cylinder's sub-indices: sub 0 = the side's smaller root t0, sub 1 = its larger
// root t1 (a tangent ray, the kernel's discriminant exactly 0, has the one root t0; a ray with a
// single root because its quadratic is linear, too), sub 2 = cap 0 (the disc of radius r0 at p0),
// sub 3 = cap 1 (radius r1 at p1), caps only when Cone::caps and the cap's radius is > 0. The side
// is the part 0 ≤ s ≤ |p1 − p0| (s = (p − p0)·â, â the unit axis) of the double cone
// |p⊥| = r0 + k·s, k = (r1 − r0)/|p1 − p0|; in that range r0 + k·s ≥ 0, so the axial test also
// removes the other nappe. A piece is hit when its root lies in the closed [tnear, tfar] and the
// hit point on the piece (closed ranges, rims on both pieces). Normal: the unit outward normal,
// (n⊥ − k·â)/√(1 + k²) on the side with n⊥ the unit radial direction, at the apex (w⊥ = 0 exactly)
// n⊥ = b1, so the normal is the one of the generator in the b1 direction, never NaN; ∓â on the
// caps. (u, v): u = φ/(2π) ∈ [0, 1) as the cylinder's (the angle in the frame (b1, b2) of â);
// side: v = s/|p1 − p0| ∈ [0, 1]; caps: v = distance from the axis / the cap's radius ∈ [0, 1].
//
// A kernel is a class template over the width K with this shape:
//   struct Ray;  static Ray precompute(const RayK<K>&);   Ray has a member `base` (SphereRayBase)
//   static CylinderTestResult<K> test(const Ray&, const ConeK<K>&);
#pragma once

#include "isect/quadric/cylinder_common.h"

namespace isect {

/// One cone broadcast to K lanes. `cyl` holds the axis frame, p0, the length and the scale of the
/// larger radius (CylinderK with radius max(r0, r1): scale = 2^ilogb(max(r0, r1)) clamped); the
/// radii as given, in those units, and the slope k = RN((r1 − r0)/|p1 − p0|) from double.
template <int K>
struct ConeK {
  CylinderK<K> cyl;
  vfloat<K> r0, r1;                ///< as given
  vfloat<K> r0_scaled, r1_scaled;  ///< RN(r·inv_scale) (exact but below 2^-149 of the scale)
  vfloat<K> slope;                 ///< RN(k)
  vfloat<K> slope2p1;              ///< RN(1 + RN(k)²) (cone.fast's textbook coefficient)
  vfloat<K> shift_min2;            ///< cone.stable: 17/16·((len/2)² + max(r0, r1)²) in its units, squared
                                   ///< distance from the midpoint beyond which it moves the origin
  double slope_d;                  ///< k in double (the normal)
  bool cap0, cap1;                 ///< caps present: Cone::caps and the radius > 0
};

template <int K>
ISECT_INLINE ConeK<K> broadcast_cone(const Cone& c) {
  ConeK<K> k;
  const float rmax = c.r0 > c.r1 ? c.r0 : c.r1;
  k.cyl = broadcast_cylinder<K>(Cylinder{c.p0, c.p1, rmax, c.caps});
  const double a[3] = {double(c.p1.x) - c.p0.x, double(c.p1.y) - c.p0.y, double(c.p1.z) - c.p0.z};
  const double len = __builtin_sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  k.slope_d = (double(c.r1) - double(c.r0)) / len;
  const float slope = narrow_to_float(k.slope_d);
  k.r0 = vfloat<K>(c.r0);
  k.r1 = vfloat<K>(c.r1);
  const RadiusScale scale = radius_scale(rmax);
  const float inv = scale.inv_scale;
  k.r0_scaled = vfloat<K>(c.r0 * inv);
  k.r1_scaled = vfloat<K>(c.r1 * inv);
  k.slope = vfloat<K>(slope);
  k.slope2p1 = vfloat<K>(1.0f + slope * slope);
  {
    // Power-of-two scalings in double: exact.
    const double half = len * double(inv) * 0.5, rs = double(rmax) * double(inv);
    k.shift_min2 = vfloat<K>(narrow_to_float(1.0625 * (half * half + rs * rs)));
  }
  k.cap0 = c.caps && c.r0 > 0.0f;
  k.cap1 = c.caps && c.r1 > 0.0f;
  return k;
}

/// The requested fields of piece `piece` hit at the reported t (axial_finalize with the slope and
/// the cap's radius), identical for both variants.
template <int K>
ISECT_INLINE CylinderFinal<K> cone_finalize(const SphereRayBase<K>& r, const ConeK<K>& s, vfloat<K> t, int piece,
                                            Fields fields) {
  return axial_finalize<K>(r, s.cyl, t, piece, fields, s.slope_d, piece == kCylCap1 ? s.r1 : s.r0);
}

}  // namespace isect
