// isect/quadric/planar_stable.h — `disk.stable` (the default for disks), `plane.stable` (the
// default for planes): the ray–plane root in double on the float inputs, rounded once, with a
// proven error bound (DiskStable, PlaneStable).
//
// Algorithm. The root of quadric/planar_fast.h, t = n·(c − o) / (n·d) (plane: (offset − n·o) /
// (n·d)), with every input widened exactly to double and every operation in double (vdouble<K>):
// the products n_i·d_i and n_i·o_i of two floats are exact in double, so den has two roundings and
// the plane's num three; the disk's f_i = c_i − o_i one each (exact unless the exponents of c_i and
// o_i are more than 29 apart). A far origin therefore costs nothing beyond the conditioning of the
// two dot products, unlike float, where c − o alone is rounded to ulp(|c − o|). The disk's rim
// test w·w ≤ r², w = t·d − f, is made in double too, and so is the segment test; t is then rounded
// to float once (rounding to nearest is monotonic and the ends are floats, so a t in the segment
// stays in it). The formulation is the textbook one (Shirley & Marschner, ch. 4.4); only the
// arithmetic differs: in float there is no cancellation-free rewriting of a dot product, so the
// stable variant buys its accuracy with precision (docs/quadric.md, "Accuracy of disks and planes").
//
// Conventions: quadric/planar_common.h (one root, sub 0; unit normal n̂, (u, v) as there).
// Boundary: closed comparisons in double; a ray through the rim or ending on the surface is decided
// on t and w·w with the error below, so the decision can still be wrong within it (no promise).
// den exactly 0 in double (which, with exact products, is rarely a rounding artefact) misses.
// NaN/inf: invalid rays miss. For finite float inputs nothing overflows or underflows in double
// (|num| < 2^260, |den| ≥ 2^-275 unless 0, t ≤ tfar < 2^128 where compared), so a zero den is the
// only miss besides the segment and rim tests, and no NaN or inf t is reported.
// Error (tested against the exact reference in tests/planar_kernels_test.cpp): with u = 2^-53,
// κ_num = Σ|n_i·(c_i − o_i)| / |n·(c − o)| (plane: (|offset| + Σ|n_i·o_i|) / |offset − n·o|) and
// κ_den = Σ|n_i·d_i| / |n·d| the condition numbers of the two dot products, num and den carry
// relative errors α, β with |α| ≤ γ4·κ_num (plane: γ3·κ_num) and |β| ≤ γ2·κ_den (γ_k = k·u/(1 − k·u)),
// so the double t satisfies
//   |t_d − t| ≤ ((|α| + |β|) / (1 − |β|) + u)·|t| ≈ (4·κ_num + 2·κ_den + 1)·u·|t|
// and the reported float is RN(t_d). Whenever κ_num, κ_den ≤ 2^24 that is below 2^-26·|t|, less
// than half an ulp of t, so the reported t is the correctly rounded t or one of its two
// neighbours (|t_reported − RN(t)| ≤ 1 ulp). Origins on or
// very near the plane (κ_num → ∞: t near 0 with an absolute error of about u·|c − o|/|n·d|·|n|)
// and rays nearly parallel to it (κ_den → ∞) have no relative bound, so Contract::max_ulp stays < 0.
// Identical bits at every width.
#pragma once

#include "isect/quadric/planar_common.h"

namespace isect {

template <int K, bool kDisk>
struct PlanarStableKernel {
  using F = vfloat<K>;
  using D = vdouble<K>;
  using B = vbool<K>;
  struct Ray {
    SphereRayBase<K> base;
    D org[3], dir[3], tnear, tfar;
  };

  static ISECT_INLINE Ray precompute(const RayK<K>& rk) {
    Ray r;
    r.base = sphere_ray_base<K>(rk);
    for (int i = 0; i < 3; ++i) {
      r.org[i] = to_double<K>(r.base.org[i]);
      r.dir[i] = to_double<K>(r.base.dir[i]);
    }
    r.tnear = to_double<K>(r.base.tnear);
    r.tfar = to_double<K>(r.base.tfar);
    return r;
  }

  /// What test() reads of the shape, widened to double: once per primitive in a loop over rays
  /// with one disk or plane (prepare()), instead of in every packet. Widening is exact, so the bits
  /// are those of test(r, s).
  struct Prepared {
    D n[3], c[3], offset, r2;
  };
  static ISECT_INLINE Prepared prepare(const PlanarK<K>& s) {
    Prepared w;
    for (int i = 0; i < 3; ++i) {
      w.n[i] = to_double<K>(s.n[i]);
      w.c[i] = to_double<K>(s.c[i]);
    }
    w.offset = to_double<K>(s.offset);
    const D rad = to_double<K>(s.r);
    w.r2 = rad * rad;
    return w;
  }

  static ISECT_INLINE PlanarTestResult<K> test(const Ray& r, const PlanarK<K>& s) { return test(r, prepare(s)); }

  static ISECT_INLINE PlanarTestResult<K> test(const Ray& r, const Prepared& s) {
    const D zero(0.0);
    const D (&n)[3] = s.n;
    D f[3] = {zero, zero, zero};
    D num;
    if constexpr (kDisk) {
      for (int i = 0; i < 3; ++i) f[i] = s.c[i] - r.org[i];
      num = n[0] * f[0] + n[1] * f[1] + n[2] * f[2];
    } else {
      num = s.offset - (n[0] * r.org[0] + n[1] * r.org[1] + n[2] * r.org[2]);
    }
    const D den = n[0] * r.dir[0] + n[1] * r.dir[1] + n[2] * r.dir[2];
    const B crossing = !(den == zero);
    const D t = num / select(crossing, den, D(1.0));
    B hit = r.base.valid & crossing & (t >= r.tnear) & (t <= r.tfar);
    if constexpr (kDisk) {
      D w2 = zero;
      for (int i = 0; i < 3; ++i) {
        const D w = t * r.dir[i] - f[i];
        w2 = w2 + w * w;
      }
      hit = hit & (w2 <= s.r2);
    }
    PlanarTestResult<K> res;
    res.hit = hit;
    res.t = to_float<K>(select(hit, t, zero));
    return res;
  }
};

/// Policy: `disk.stable` (the default for disks).
struct DiskStable {
  static constexpr bool kDisk = true;
  template <int K>
  using Kernel = PlanarStableKernel<K, true>;
};

/// Policy: `plane.stable` (the default for planes).
struct PlaneStable {
  static constexpr bool kDisk = false;
  template <int K>
  using Kernel = PlanarStableKernel<K, false>;
};

}  // namespace isect
