// isect/quadric/cylinder_common.h — what both cylinder kernels share: the cylinder in registers,
// the pieces → hits decision (side roots against the axial range, caps against the radius) and
// the one normal and (u, v) formula.
//
// Conventions (primitives.h, docs/quadric.md "Cylinders"): a cylinder is a surface of up to four
// pieces, sub 0 = the side's entering root t0, sub 1 = its exiting root t1 (t0 ≤ t1; a tangent
// ray, the kernel's discriminant exactly 0, has the one root t0), sub 2 = cap 0 (the disc at p0),
// sub 3 = cap 1 (at p1), caps only when Cylinder::caps. A piece is hit when its root lies in the
// closed [tnear, tfar] and the hit point on the piece: side roots with axial parameter in the
// closed [0, |p1 − p0|], cap roots within the closed disc. Closest reports the smallest such root
// (the lowest sub on equal t), all every piece hit, count how many. The normal is the unit outward
// normal whichever side the ray comes from (radial on the side, −â on cap 0, +â on cap 1, â the
// unit axis). (u, v): u = φ/(2π) ∈ [0, 1), φ the angle of the hit point about the axis measured in
// the tangent frame (b1, b2) of â (Duff et al. 2017, the disks' frame, quadric/planar_common.h);
// side: v = axial parameter / |p1 − p0| ∈ [0, 1]; caps: v = distance from the axis / radius ∈ [0, 1].
//
// A kernel is a class template over the width K with this shape:
//   struct Ray;  static Ray precompute(const RayK<K>&);   Ray has a member `base` (SphereRayBase)
//   static CylinderTestResult<K> test(const Ray&, const CylinderK<K>&);
// and computes, in its own units, the axial coordinates fa = f·â, da = d·â, the perpendicular
// parts f⊥, d⊥ and the side roots, then hands them to cylinder_hits().
#pragma once

#include "isect/quadric/planar_common.h"
#include "isect/quadric/sphere_common.h"

namespace isect {

/// One cylinder broadcast to K lanes, with what every kernel reads precomputed in scalar code.
/// `scale` = 2^e, e = ilogb(radius) clamped to [−126, 126], and inv_scale = 2^-e (cylinder.stable
/// works in these units: r_scaled ∈ [1, 2), len_scaled = RN(len·inv_scale)).
template <int K>
struct CylinderK {
  vfloat<K> p0[3];          ///< p0 as given
  vfloat<K> ax[3];          ///< RN(â), â = (p1 − p0)/|p1 − p0| from the exact difference (double)
  vfloat<K> b1[3], b2[3];   ///< the tangent frame of â, rounded to float
  vfloat<K> len;            ///< RN(|p1 − p0|)
  vfloat<K> r;              ///< the radius as given
  vfloat<K> inv_scale, scale, r_scaled, len_scaled;
  bool caps;
};

template <int K>
ISECT_INLINE CylinderK<K> broadcast_cylinder(const Cylinder& c) {
  CylinderK<K> k;
  // Scalar code, the same at every width; builtins only (jobs.h). The difference is exact in double
  // and goes to the frame unrounded (no float round trip, which GCC 12 was seen to drop in one
  // translation unit and keep in another).
  const double a[3] = {double(c.p1.x) - c.p0.x, double(c.p1.y) - c.p0.y, double(c.p1.z) - c.p0.z};
  float un[3], b1[3], b2[3];
  planar_detail::frame_d(a[0], a[1], a[2], un, b1, b2);
  const double len = __builtin_sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  for (int i = 0; i < 3; ++i) {
    k.p0[i] = vfloat<K>(c.p0[i]);
    k.ax[i] = vfloat<K>(un[i]);
    k.b1[i] = vfloat<K>(b1[i]);
    k.b2[i] = vfloat<K>(b2[i]);
  }
  k.len = vfloat<K>(narrow_to_float(len));
  k.r = vfloat<K>(c.radius);
  const RadiusScale rs = radius_scale(c.radius);
  k.inv_scale = vfloat<K>(rs.inv_scale);
  k.scale = vfloat<K>(rs.scale);
  k.r_scaled = vfloat<K>(c.radius * rs.inv_scale);  // exact (power-of-two scaling, as in broadcast_sphere)
  k.len_scaled = vfloat<K>(narrow_to_float(len * double(rs.inv_scale)));
  k.caps = c.caps;
  return k;
}

/// The pieces of a cylinder, in sub-index order.
enum CylinderPiece : int { kCylSide0 = 0, kCylSide1 = 1, kCylCap0 = 2, kCylCap1 = 3, kCylPieces = 4 };

/// The roots that are hits, per piece (t in the ray's parameter; 0 where not a hit).
template <int K>
struct CylinderTestResult {
  vbool<K> hit[kCylPieces];
  vfloat<K> t[kCylPieces];
};

/// What a kernel computed, in its own units (lengths times `unit_len`, t times `unit_t`):
/// fa = f·â and da = d·â (f = o − p0), f⊥ and d⊥ (the parts perpendicular to â), the squared
/// radius, the axis length, the side roots t0 ≤ t1 where `real`, and `tangent`.
template <int K>
struct CylinderLocal {
  vfloat<K> fa, da, fp[3], dp[3], r2, len;
  vbool<K> real, tangent;
  vfloat<K> t0, t1;
};

namespace cylinder_detail {

/// t in the closed [tnear, tfar].
template <int K>
ISECT_INLINE vbool<K> in_segment(const SphereRayBase<K>& r, vfloat<K> t) {
  const vbool<K> ge = t >= r.tnear;
  const vbool<K> le = t <= r.tfar;
  return ge & le;
}

}  // namespace cylinder_detail

/// The local τ in the ray's parameter (axial_hits).
template <int K, bool kShifted>
ISECT_INLINE vfloat<K> axial_to_ray(vfloat<K> tau, vfloat<K> shift, vfloat<K> m1, vfloat<K> m2) {
  if constexpr (kShifted) return ((shift + tau) * m1) * m2;
  else return (tau * m1) * m2;
}

/// The side pieces (subs 0 and 1) of axial_hits; reads c.fa, c.da, c.len, c.real, c.tangent, c.t0, c.t1.
template <int K, bool kShifted>
ISECT_INLINE void axial_side_hits(const SphereRayBase<K>& r, const CylinderLocal<K>& c, vfloat<K> shift, vfloat<K> m1,
                                  vfloat<K> m2, CylinderTestResult<K>& h) {
  using F = vfloat<K>;
  using B = vbool<K>;
  const F zero(0.0f);
  const F ts[2] = {c.t0, c.t1};
  for (int i = 0; i < 2; ++i) {
    const F t = axial_to_ray<K, kShifted>(ts[i], shift, m1, m2);
    const F axial = c.fa + ts[i] * c.da;
    const B lo = axial >= zero;
    const B hi = axial <= c.len;
    B hit = r.valid & c.real & cylinder_detail::in_segment<K>(r, t) & lo & hi;
    if (i == 1) hit = hit & !c.tangent;
    h.hit[i] = hit;
    h.t[i] = select(hit, t, zero);
  }
}

/// The cap pieces (subs 2 and 3) of axial_hits; reads c.fa, c.da, c.len, c.fp, c.dp.
template <int K, bool kShifted>
ISECT_INLINE void axial_cap_hits(const SphereRayBase<K>& r, bool cap0, bool cap1, const CylinderLocal<K>& c,
                                 vfloat<K> r2_0, vfloat<K> r2_1, vfloat<K> shift, vfloat<K> m1, vfloat<K> m2,
                                 CylinderTestResult<K>& h) {
  using F = vfloat<K>;
  using B = vbool<K>;
  const F zero(0.0f);
  for (int i = 2; i < 4; ++i) {
    if (!(i == 2 ? cap0 : cap1)) {
      h.hit[i] = splat_mask<K>(false);
      h.t[i] = zero;
      continue;
    }
    const B crossing = c.da != zero;
    const F tl = ((i == 2 ? zero : c.len) - c.fa) / c.da;
    F w2 = zero;
    for (int a = 0; a < 3; ++a) {
      const F w = c.fp[a] + tl * c.dp[a];
      w2 = w2 + w * w;
    }
    const F t = axial_to_ray<K, kShifted>(tl, shift, m1, m2);
    const B inside = w2 <= (i == 2 ? r2_0 : r2_1);
    const B hit = r.valid & crossing & cylinder_detail::in_segment<K>(r, t) & inside;
    h.hit[i] = hit;
    h.t[i] = select(hit, t, zero);
  }
}

/// Roots → hits for the shapes around an axis (cylinders, cones): side roots τ with axial parameter
/// fa + τ·da in [0, len]; caps (cap0, cap1 when present and da ≠ 0) at τ = (0 − fa)/da and
/// (len − fa)/da with |f⊥ + τ·d⊥|² ≤ r2_0, r2_1. The local τ is taken back to the ray's parameter by
/// ((shift + τ)·m1)·m2 when kShifted (the kernel moved the origin to o + shift·d), (τ·m1)·m2
/// otherwise (two exact powers of two for the stable variants, ones for the fast ones). A NaN root
/// fails every comparison.
template <int K, bool kShifted>
ISECT_INLINE CylinderTestResult<K> axial_hits(const SphereRayBase<K>& r, bool cap0, bool cap1, const CylinderLocal<K>& c,
                                              vfloat<K> r2_0, vfloat<K> r2_1, vfloat<K> shift, vfloat<K> m1,
                                              vfloat<K> m2) {
  CylinderTestResult<K> h;
  axial_side_hits<K, kShifted>(r, c, shift, m1, m2, h);
  axial_cap_hits<K, kShifted>(r, cap0, cap1, c, r2_0, r2_1, shift, m1, m2, h);
  return h;
}

/// Roots → hits of a cylinder: axial_hits with the one radius on both caps and no shift.
template <int K>
ISECT_INLINE CylinderTestResult<K> cylinder_hits(const SphereRayBase<K>& r, const CylinderK<K>& s,
                                                 const CylinderLocal<K>& c, vfloat<K> m1, vfloat<K> m2) {
  return axial_hits<K, false>(r, s.caps, s.caps, c, c.r2, c.r2, vfloat<K>(0.0f), m1, m2);
}

/// Fields of one piece's hit: the unit outward normal and (u, v).
template <int K>
struct CylinderFinal {
  vfloat<K> ng[3];
  vfloat<K> u, v;
};

/// The requested fields of piece `piece` hit at the reported t, identical for both variants of a
/// shape: w = (o − p0) + t·d in double from the float inputs, its axial part wa = w·â and
/// perpendicular part w⊥ = w − wa·â. Side: n = w⊥/|w⊥| (+b1 when w⊥ = 0 exactly), for a cone of
/// slope k = dr/ds the unit (n − k·â)/√(1 + k²), rounded per component; v = wa/len clamped to
/// [0, 1]; caps: n = ∓â, v = |w⊥|/cap_r clamped to [0, 1]; u from the angle of w⊥ in (b1, b2).
template <int K>
ISECT_INLINE CylinderFinal<K> axial_finalize(const SphereRayBase<K>& r, const CylinderK<K>& s, vfloat<K> t, int piece,
                                             Fields fields, double slope, vfloat<K> cap_r) {
  using D = vdouble<K>;
  using F = vfloat<K>;
  CylinderFinal<K> f;
  f.u = f.v = F(0.0f);
  for (int a = 0; a < 3; ++a) f.ng[a] = F(0.0f);
  if (!(fields & (kFieldNormal | kFieldUV))) return f;
  const D td = to_double<K>(t);
  D w[3], ax[3];
  for (int a = 0; a < 3; ++a) {
    w[a] = (to_double<K>(r.org[a]) - to_double<K>(s.p0[a])) + td * to_double<K>(r.dir[a]);
    ax[a] = to_double<K>(s.ax[a]);
  }
  const D wa = w[0] * ax[0] + w[1] * ax[1] + w[2] * ax[2];
  D wp[3];
  for (int a = 0; a < 3; ++a) wp[a] = w[a] - wa * ax[a];
  const D rho2 = wp[0] * wp[0] + wp[1] * wp[1] + wp[2] * wp[2];
  const bool side = piece < kCylCap0;
  if (side) {
    const vbool<K> zero_w = rho2 == D(0.0);
    const D len = sphere_detail::sqrt_d<K>(select(zero_w, D(1.0), rho2));
    if (slope == 0.0) {
      for (int a = 0; a < 3; ++a) f.ng[a] = select(zero_w, s.b1[a], to_float<K>(wp[a] / len));
    } else {
      const D inv_norm(1.0 / __builtin_sqrt(1.0 + slope * slope));
      for (int a = 0; a < 3; ++a) {
        const D radial = select(zero_w, to_double<K>(s.b1[a]), wp[a] / len);
        f.ng[a] = to_float<K>((radial - D(slope) * ax[a]) * inv_norm);
      }
    }
  } else {
    for (int a = 0; a < 3; ++a) f.ng[a] = piece == kCylCap0 ? -s.ax[a] : s.ax[a];
  }
  if (!(fields & kFieldUV)) return f;
  D x(0.0), y(0.0);
  for (int a = 0; a < 3; ++a) {
    x = x + wp[a] * to_double<K>(s.b1[a]);
    y = y + wp[a] * to_double<K>(s.b2[a]);
  }
  const F zero(0.0f), one(1.0f);
  F uu = sphere_detail::atan2_approx<K>(to_float<K>(y), to_float<K>(x)) * F(sphere_detail::kInvTwoPi);
  uu = select(uu < zero, uu + one, uu);
  f.u = select(uu < one, uu, zero);
  const D vv = side ? wa / to_double<K>(s.len) : sphere_detail::sqrt_d<K>(rho2) / to_double<K>(cap_r);
  const D clamped = select(vv < D(1.0), vv, D(1.0));
  f.v = to_float<K>(select(clamped > D(0.0), clamped, D(0.0)));
  return f;
}

/// The requested fields of a cylinder's piece (axial_finalize with slope 0 and the one radius).
template <int K>
ISECT_INLINE CylinderFinal<K> cylinder_finalize(const SphereRayBase<K>& r, const CylinderK<K>& s, vfloat<K> t,
                                                int piece, Fields fields) {
  return axial_finalize<K>(r, s, t, piece, fields, 0.0, s.r);
}

}  // namespace isect
