// isect/quadric/planar_fast.h — `disk.fast`, `plane.fast`: the ray–plane root in float
// (DiskFast, PlaneFast).
//
// Algorithm. Substituting the ray o + t·d into the plane n·(p − c) = 0 (disk) or n·p = offset
// (plane) gives the one root t = n·(c − o) / (n·d), respectively (offset − n·o) / (n·d) (any
// graphics text, e.g. Shirley & Marschner, "Fundamentals of Computer Graphics", ch. 4.4; the disk
// test as in M. Pharr, W. Jakob, G. Humphreys, "Physically Based Rendering", 3rd ed., §3.4.2:
// the hit point's distance from the centre against the radius). Every operation in float:
//   f = c − o, num = n·f (plane: offset − n·o), den = n·d, t = num/den,
//   disk only: w = t·d − f (the hit point minus the centre), inside = w·w ≤ r².
//
// Conventions: quadric/planar_common.h (one root, sub 0; unit normal n̂ of the primitive, (u, v)
// angle / relative radius for disks, frame coordinates for planes). Boundary: the rounded t is
// compared with the closed [tnear, tfar] and the rounded w·w with r²; rounding can turn a ray
// through the rim, or ending on the surface, either way (no promise). den exactly 0 misses.
// NaN/inf: invalid rays miss (RayK::valid). A t that overflows to ±inf fails the segment test and
// a NaN t (num and den both 0 or inf) fails it too, so no NaN is reported; |w|² or r² beyond the
// float range (disks of radius ≳ 1.8e19) decides the rim test by inf comparisons, and |w|² and r²
// below it (radius ≲ 1e-19: both underflow towards 0) by comparing zeros and subnormals — every
// ray through the disk's plane near it then hits (no promise; the extremes sweep of `isect report`
// shows both).
// Error: none promised. num and den are dot products that cancel when the origin is near the
// plane or the ray nearly parallel to it, and f = c − o is rounded to ulp(|c − o|): far origins
// lose the relative accuracy of t (docs/quadric.md, "Accuracy of disks and planes").
// Identical bits at every width (plain IEEE operations, no FMA).
#pragma once

#include "isect/quadric/planar_common.h"

namespace isect {

template <int K, bool kDisk>
struct PlanarFastKernel {
  using F = vfloat<K>;
  using B = vbool<K>;
  struct Ray {
    SphereRayBase<K> base;
  };

  static ISECT_INLINE Ray precompute(const RayK<K>& r) { return Ray{sphere_ray_base<K>(r)}; }

  static ISECT_INLINE PlanarTestResult<K> test(const Ray& ray, const PlanarK<K>& s) {
    const SphereRayBase<K>& r = ray.base;
    const F zero(0.0f);
    F f[3] = {zero, zero, zero};
    F num;
    if constexpr (kDisk) {
      for (int a = 0; a < 3; ++a) f[a] = s.c[a] - r.org[a];
      num = s.n[0] * f[0] + s.n[1] * f[1] + s.n[2] * f[2];
    } else {
      num = s.offset - (s.n[0] * r.org[0] + s.n[1] * r.org[1] + s.n[2] * r.org[2]);
    }
    const F den = s.n[0] * r.dir[0] + s.n[1] * r.dir[1] + s.n[2] * r.dir[2];
    const F t = num / den;
    // Masks as named values: with K = 1 they are bools, and & on calls reads like a mistaken &&.
    const B crossing = den != zero;
    B hit = r.valid & crossing & (t >= r.tnear) & (t <= r.tfar);
    if constexpr (kDisk) {
      F w2 = zero;
      for (int a = 0; a < 3; ++a) {
        const F w = t * r.dir[a] - f[a];
        w2 = w2 + w * w;
      }
      hit = hit & (w2 <= s.r * s.r);
    }
    PlanarTestResult<K> res;
    res.hit = hit;
    res.t = select(hit, t, zero);
    return res;
  }
};

/// Policy: `disk.fast`.
struct DiskFast {
  static constexpr bool kDisk = true;
  template <int K>
  using Kernel = PlanarFastKernel<K, true>;
};

/// Policy: `plane.fast`.
struct PlaneFast {
  static constexpr bool kDisk = false;
  template <int K>
  using Kernel = PlanarFastKernel<K, false>;
};

}  // namespace isect
