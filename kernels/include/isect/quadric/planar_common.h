// isect/quadric/planar_common.h — what the disk and plane kernels share: the shapes in registers,
// the unit normal and tangent frame computed once per primitive, and the one (u, v) formula.
//
// Conventions (primitives.h, docs/quadric.md "Disks and planes"): a disk or plane is a two-sided
// surface met at one root t (sub-index 0); n·d exactly 0 (in the kernel's arithmetic) misses,
// including a ray inside the plane. The closed segment [tnear, tfar] decides the hit, and a disk's
// rim belongs to it. The normal is the unit normal n̂ = RN(n/|n|) of the primitive as given,
// whichever side the ray comes from (the same bits at every width: computed in scalar double
// once per primitive). The tangent frame (b1, b2) is the branch-free orthonormal basis of
// T. Duff et al., "Building an Orthonormal Basis, Revisited", JCGT 6(1), 2017, built from n/|n| in
// double and rounded to float:
//   disk:  (u, v) = (φ/(2π), ρ/r) with w = p − c, φ = atan2(w·b2, w·b1) ∈ [0, 2π), ρ = |w| (v
//          clamped to [0, 1]): angle about n̂ from b1 and distance from the centre over the radius;
//   plane: (u, v) = (p·b1, p·b2): the hit point's coordinates along the frame (world units).
// p is o + t·d in double from the float inputs and the reported t.
//
// A kernel is a class template over the width K and the shape (kDisk):
//   struct Ray;  static Ray precompute(const RayK<K>&);   Ray has a member `base` (SphereRayBase)
//   static PlanarTestResult<K> test(const Ray&, const PlanarK<K>&);
// planar_finalize() computes the requested fields of a hit.
#pragma once

#include "isect/quadric/sphere_common.h"

namespace isect {

/// A disk or a plane broadcast to K lanes, with what every kernel reads precomputed in scalar code.
template <int K>
struct PlanarK {
  vfloat<K> n[3];     ///< the normal as given (not normalized)
  vfloat<K> c[3];     ///< disk: centre; plane: zeros
  vfloat<K> r;        ///< disk: radius; plane: 0
  vfloat<K> offset;   ///< plane: offset; disk: 0
  vfloat<K> un[3];    ///< RN(n/|n|), the reported normal
  vfloat<K> b1[3], b2[3];  ///< the tangent frame (Duff et al. 2017), rounded to float
};

namespace planar_detail {

/// n/|n| and the Duff et al. frame of it, in double (from a double n: no rounding before the frame);
/// results rounded to float. Scalar code, the same
/// at every width; forced inline like everything an ISA unit includes (jobs.h), builtins only.
ISECT_INLINE void frame_d(double nx, double ny, double nz, float (&un)[3], float (&b1)[3], float (&b2)[3]) {
  // Scaled by the largest magnitude first, so that the squares neither overflow nor underflow.
  const double ax = __builtin_fabs(nx), ay = __builtin_fabs(ny), az = __builtin_fabs(nz);
  const double m = ax > ay ? (ax > az ? ax : az) : (ay > az ? ay : az);
  const double sx = m > 0.0 ? nx / m : 0.0, sy = m > 0.0 ? ny / m : 0.0, sz = m > 0.0 ? nz / m : 1.0;
  const double len = __builtin_sqrt(sx * sx + sy * sy + sz * sz);
  const double x = sx / len, y = sy / len, z = sz / len;
  const double sign = z >= 0.0 ? 1.0 : -1.0;
  const double a = -1.0 / (sign + z);
  const double b = x * y * a;
  const double t1[3] = {1.0 + sign * x * x * a, sign * b, -sign * x};
  const double t2[3] = {b, sign + y * y * a, -y};
  const double u[3] = {x, y, z};
  for (int i = 0; i < 3; ++i) {
    un[i] = narrow_to_float(u[i]);
    b1[i] = narrow_to_float(t1[i]);
    b2[i] = narrow_to_float(t2[i]);
  }
}
/// frame_d of a float normal.
ISECT_INLINE void frame(const glm::vec3& nf, float (&un)[3], float (&b1)[3], float (&b2)[3]) {
  frame_d(nf.x, nf.y, nf.z, un, b1, b2);
}

template <int K>
ISECT_INLINE void broadcast_frame(const glm::vec3& n, PlanarK<K>& k) {
  float un[3], b1[3], b2[3];
  frame(n, un, b1, b2);
  for (int a = 0; a < 3; ++a) {
    k.n[a] = vfloat<K>(n[a]);
    k.un[a] = vfloat<K>(un[a]);
    k.b1[a] = vfloat<K>(b1[a]);
    k.b2[a] = vfloat<K>(b2[a]);
  }
}

}  // namespace planar_detail

template <int K>
ISECT_INLINE PlanarK<K> broadcast_disk(const Disk& d) {
  PlanarK<K> k;
  planar_detail::broadcast_frame<K>(d.normal, k);
  for (int a = 0; a < 3; ++a) k.c[a] = vfloat<K>(d.center[a]);
  k.r = vfloat<K>(d.radius);
  k.offset = vfloat<K>(0.0f);
  return k;
}

template <int K>
ISECT_INLINE PlanarK<K> broadcast_plane(const Plane& p) {
  PlanarK<K> k;
  planar_detail::broadcast_frame<K>(p.normal, k);
  for (int a = 0; a < 3; ++a) k.c[a] = vfloat<K>(0.0f);
  k.r = vfloat<K>(0.0f);
  k.offset = vfloat<K>(p.offset);
  return k;
}

template <int K>
ISECT_INLINE PlanarK<K> broadcast_planar(const Disk& d) { return broadcast_disk<K>(d); }
template <int K>
ISECT_INLINE PlanarK<K> broadcast_planar(const Plane& p) { return broadcast_plane<K>(p); }

/// The root that is a hit: t ∈ [tnear, tfar] (and, for a disk, inside the closed disk); 0 elsewhere.
template <int K>
struct PlanarTestResult {
  vbool<K> hit;
  vfloat<K> t;
};

/// Fields of a hit: the unit normal and (u, v).
template <int K>
struct PlanarFinal {
  vfloat<K> ng[3];
  vfloat<K> u, v;
};

/// The requested fields of the hit at t (planar_common.h conventions).
template <int K, bool kDisk>
ISECT_INLINE PlanarFinal<K> planar_finalize(const SphereRayBase<K>& r, const PlanarK<K>& s, vfloat<K> t, Fields fields) {
  using D = vdouble<K>;
  PlanarFinal<K> f;
  for (int a = 0; a < 3; ++a) f.ng[a] = s.un[a];
  f.u = f.v = vfloat<K>(0.0f);
  if (!(fields & kFieldUV)) return f;
  const D td = to_double<K>(t);
  D w[3];
  for (int a = 0; a < 3; ++a) w[a] = (to_double<K>(r.org[a]) - to_double<K>(s.c[a])) + td * to_double<K>(r.dir[a]);
  D x(0.0), y(0.0);
  for (int a = 0; a < 3; ++a) {
    x = x + w[a] * to_double<K>(s.b1[a]);
    y = y + w[a] * to_double<K>(s.b2[a]);
  }
  if constexpr (kDisk) {
    using F = vfloat<K>;
    const F zero(0.0f), one(1.0f);
    F uu = sphere_detail::atan2_approx<K>(to_float<K>(y), to_float<K>(x)) * F(sphere_detail::kInvTwoPi);
    uu = select(uu < zero, uu + one, uu);
    f.u = select(uu < one, uu, zero);
    const D rho = sphere_detail::sqrt_d<K>(x * x + y * y);
    const D vv = rho / to_double<K>(s.r);
    f.v = to_float<K>(select(vv < D(1.0), vv, D(1.0)));
  } else {
    f.u = to_float<K>(x);
    f.v = to_float<K>(y);
  }
  return f;
}

}  // namespace isect
