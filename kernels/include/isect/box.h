// isect/box.h — ray–box slab tests: `box.slab` (BoxFast) and `box.slab_robust` (BoxRobust).
//
// Usage (one ray, one box):
//   isect::SingleHit h = isect::intersect_single<isect::BoxRobust>(ray, box);
// Packets of K rays: load_rays<K>() → precompute_box<Policy>() → box_test() → box_finalize().
//
// Algorithm. Slab test (Kay & Kajiya 1986) with the near/far plane chosen per axis from the sign of
// the direction (Williams, Barrus, Morley & Shirley 2005), so a zero direction component needs no
// branch: 1/±0 = ±inf makes its slab either unbounded or empty.
//
// Semantics (docs/semantics.md, docs/box.md). A box is a closed solid; a ray is the closed segment
// [tnear, tfar]. The reported t is the first point of the segment inside the box,
// max(tnear, t_enter), clamped into [tnear, tfar]; t_exit is the last. The normal is the outward
// normal of the face the segment enters through (−sign(dir) on the entry axis; ties take the lowest
// axis) and (0,0,0) when the segment starts inside. (u, v) is the entry point on that face,
// normalized to [0,1] along axes (a+1)%3 and (a+2)%3. Invalid rays are kInvalid, never a NaN t.
//
// NaN rule. min/max return their second operand when either is NaN (simd/scalar.h). A slab value is
// NaN only for 0·inf, i.e. an origin exactly on a slab plane with a zero direction component: that
// plane then constrains nothing, so every reduction puts the slab value first and the running
// bound second.
//
// BoxFast (`box.slab`). t = fmsub(plane, 1/d, org·(1/d)): one FMA per plane. Direction components
// with |d| < 2^-64 are replaced by ±2^-64 so org·(1/d) stays finite for |org| < 2^64. Contract:
// no false-miss/false-hit promise near the boundary, no ulp bound (org·(1/d) cancels for origins far
// from the box); identical bits at every width.
//
// BoxRobust (`box.slab_robust`). Ize 2013, "Robust BVH Ray Traversal" (JCGT 2(2)):
// t = (plane − org)·(1/d) has relative error ≤ γ(3) (γ(n) = nu/(1−nu), u = 2^-24). The decision
// compares t_lo·(1 − 2γ(3)) − 2^-125 against t_hi·(1 + 2γ(3)) + 2^-125 (magnitudes scaled), and the
// same bounds against tfar/tnear, so the test never misses a box that the exact segment touches,
// including origins on a slab plane with a zero direction component; the absolute 2^-125 covers
// products that underflow (with or without FTZ). Reported t is within 4 ulps of the correctly
// rounded t for |t| ≥ 2^-100 (tests check it). Identical bits at every width.
#pragma once

#include <glm/vec3.hpp>

#include "isect/hit.h"
#include "isect/primitives.h"
#include "isect/ray.h"
#include "isect/simd/simd.h"

namespace isect {

/// Policy: fast slab test with FMA (`box.slab`).
struct BoxFast {
  static constexpr bool kRobust = false;
};
/// Policy: conservative slab test after Ize 2013 (`box.slab_robust`).
struct BoxRobust {
  static constexpr bool kRobust = true;
};

/// γ(n) = n·u / (1 − n·u) with u = 2^-24, the relative error bound of n roundings.
constexpr float gamma_bound(int n) {
  constexpr double u = 0x1p-24;
  return static_cast<float>(n * u / (1.0 - n * u));
}
/// Absolute slack that covers products which underflow (2^-125 > 2^-126, the FTZ flush size).
inline constexpr float kUnderflowSlack = 0x1p-125f;
inline constexpr float kInf = __builtin_huge_valf();

/// One-ray result, for the scalar entry points and the Embree callbacks.
struct SingleHit {
  bool hit = false;
  float t = 0.0f, t_exit = 0.0f;
  glm::vec3 ng{0.0f};
  float u = 0.0f, v = 0.0f;
};

/// K rays as registers, as given (directions not yet canonical: each kernel's precompute does
/// that, or something stronger).
template <int K>
struct RayK {
  vfloat<K> org[3], dir[3], tnear, tfar;
  vbool<K> valid;
};

/// Subnormal components become a zero of the same sign (ray.h).
template <int K>
ISECT_INLINE vfloat<K> canonical_dir(vfloat<K> d) {
  return flush_subnormal(d);
}

/// acc + x·0: stays ±0 while every x is finite and becomes NaN at the first NaN or ±inf, so one
/// comparison at the end classifies eight values (an exact test at every width).
template <int K>
ISECT_INLINE vfloat<K> accumulate_nonfinite(vfloat<K> acc, vfloat<K> x) {
  if constexpr (K >= 8) return fmadd(x, vfloat<K>(0.0f), acc);
  else return acc + x * vfloat<K>(0.0f);
}

template <int K>
ISECT_INLINE RayK<K> make_ray(const vfloat<K> (&o)[3], const vfloat<K> (&d)[3], vfloat<K> tn, vfloat<K> tf) {
  RayK<K> r;
  for (int a = 0; a < 3; ++a) {
    r.org[a] = o[a];
    r.dir[a] = d[a];
  }
  r.tnear = tn;
  r.tfar = tf;
  // The same exact classification in any order of the sums (every term is ±0 or NaN). This check
  // is a large share of a one-box trace, so it is written for the fewest operations per width.
  const vfloat<K> z(0.0f);
  if constexpr (K >= 8) {
    // With FMA: two chains of four x·0 + acc and one sum (9 operations, chains of 4).
    vfloat<K> a = o[0] * z, b = d[1] * z;
    a = accumulate_nonfinite<K>(a, o[1]);
    b = accumulate_nonfinite<K>(b, d[2]);
    a = accumulate_nonfinite<K>(a, o[2]);
    b = accumulate_nonfinite<K>(b, tn);
    a = accumulate_nonfinite<K>(a, d[0]);
    b = accumulate_nonfinite<K>(b, tf);
    r.valid = (tn <= tf) & ((a + b) == z);
  } else {
    // Without FMA: four x·0 + y·0 pairs summed as a tree (12 operations, chains of 4).
    const vfloat<K> a0 = accumulate_nonfinite<K>(o[0] * z, o[1]), a1 = accumulate_nonfinite<K>(o[2] * z, d[0]);
    const vfloat<K> a2 = accumulate_nonfinite<K>(d[1] * z, d[2]), a3 = accumulate_nonfinite<K>(tn * z, tf);
    r.valid = (tn <= tf) & (((a0 + a1) + (a2 + a3)) == z);
  }
  return r;
}

/// The array pointers of a RayBatch, read once before a loop over its packets. A loop that reads
/// them from the batch in every packet reloads all eight after each output store: the SIMD
/// stores may alias any object, the batch's own pointers included.
struct RayArrays {
  const float* org[3];
  const float* dir[3];
  const float* tnear;
  const float* tfar;
};
ISECT_INLINE RayArrays ray_arrays(const RayBatch& b) {
  return RayArrays{{b.org(0), b.org(1), b.org(2)}, {b.dir(0), b.dir(1), b.dir(2)}, b.tnear(), b.tfar()};
}

/// Rays first … first+K−1 of a batch (first is a multiple of K).
/// Loops hold the result (and what they compute from it) in non-const locals: GCC 12 does not
/// split a const aggregate into registers, and keeps storing it to the stack in every packet.
template <int K>
ISECT_INLINE RayK<K> load_rays(const RayArrays& b, std::size_t first) {
  vfloat<K> o[3], d[3];
  for (int a = 0; a < 3; ++a) {
    o[a] = load<K>(b.org[a] + first);
    d[a] = load<K>(b.dir[a] + first);
  }
  return make_ray<K>(o, d, load<K>(b.tnear + first), load<K>(b.tfar + first));
}
template <int K>
ISECT_INLINE RayK<K> load_rays(const RayBatch& b, std::size_t first) {
  return load_rays<K>(ray_arrays(b), first);
}

/// One ray in every lane.
template <int K>
ISECT_INLINE RayK<K> broadcast_ray(const Ray& ray) {
  vfloat<K> o[3], d[3];
  for (int a = 0; a < 3; ++a) {
    o[a] = vfloat<K>(ray.org[a]);
    d[a] = vfloat<K>(ray.dir[a]);
  }
  return make_ray<K>(o, d, vfloat<K>(ray.tnear), vfloat<K>(ray.tfar));
}

/// Per-ray precomputation for the slab test.
template <class Policy, int K>
struct BoxRay {
  vfloat<K> org[3], dir[3], rdir[3];  ///< dir canonical (BoxRobust) or as given (BoxFast)
  vfloat<K> org_rdir[3];  ///< BoxFast only: org·rdir
  vbool<K> neg[3];        ///< sign of 1/dir: the near plane is hi
  vfloat<K> tnear, tfar;
  vbool<K> valid;
};

template <class Policy, int K>
ISECT_INLINE BoxRay<Policy, K> precompute_box(const RayK<K>& r) {
  BoxRay<Policy, K> p;
  for (int a = 0; a < 3; ++a) {
    p.org[a] = r.org[a];
    if constexpr (Policy::kRobust) {
      p.dir[a] = canonical_dir<K>(r.dir[a]);
      p.rdir[a] = vfloat<K>(1.0f) / p.dir[a];
    } else {
      // |d| < 2^-64 acts as ±2^-64 (this also covers the subnormals canonical_dir would zero):
      // 1/d clamped to ±2^64 is exactly 1/(±2^-64) there, ±0 included (1/±0 = ±inf). A NaN d
      // (an invalid ray, masked) gives an unspecified rdir.
      p.dir[a] = r.dir[a];
      p.rdir[a] = clamp_abs(vfloat<K>(1.0f) / r.dir[a], vfloat<K>(0x1p64f));
      p.org_rdir[a] = r.org[a] * p.rdir[a];
    }
    // The sign of 1/d, not d < 0: −0 gives −inf and must pick hi as the near plane. Read as the
    // sign bit of d (that of 1/d for every d but a NaN, an invalid ray): the plane choice, and
    // box_test's plane − org with it, then does not wait for the division.
    p.neg[a] = sign_bit(p.dir[a]);
  }
  p.tnear = r.tnear;
  p.tfar = r.tfar;
  p.valid = r.valid;
  return p;
}

/// Box corners in registers: one box broadcast, or K boxes side by side (SIMD across boxes).
template <int K>
struct BoxK {
  vfloat<K> lo[3], hi[3];
};

template <int K>
ISECT_INLINE BoxK<K> broadcast_box(const Box& b) {
  BoxK<K> r;
  for (int a = 0; a < 3; ++a) {
    r.lo[a] = vfloat<K>(b.lo[a]);
    r.hi[a] = vfloat<K>(b.hi[a]);
  }
  return r;
}

/// The box every ray misses (lo = +inf, hi = −inf): what a degenerate box is replaced by.
inline Box empty_box() { return Box{glm::vec3(kInf), glm::vec3(-kInf)}; }

template <int K>
struct BoxTestResult {
  vbool<K> hit;
  vfloat<K> t;       ///< first point of the segment in the box (valid where hit)
  vfloat<K> t_exit;  ///< last point
};

/// The robust decision of box.slab_robust and obb.slab_robust: the segment [lo, hi] (already
/// clipped to [tnear, tfar], each end within γ(3) relative error) overlaps, with both ends widened
/// by 2γ(3) of their magnitude and by kUnderflowSlack, and the widened ends still reach tnear/tfar.
template <int K>
ISECT_INLINE vbool<K> widened_overlap(vfloat<K> lo, vfloat<K> hi, vfloat<K> tnear, vfloat<K> tfar) {
  const vfloat<K> g(2.0f * gamma_bound(3));
  const vfloat<K> slack(kUnderflowSlack);
  const vfloat<K> lo_dn = (lo - abs(lo) * g) - slack;
  const vfloat<K> hi_up = (hi + abs(hi) * g) + slack;
  return (lo_dn <= hi_up) & (lo_dn <= tfar) & (hi_up >= tnear);
}

/// (u, v) on the entry face: w holds the entry point's normalized coordinates per axis, ax[a] the
/// entry axis mask; u is along (a+1)%3, v along (a+2)%3; 0 where the segment starts inside.
template <int K>
ISECT_INLINE void entry_face_uv(const vbool<K> (&ax)[3], const vfloat<K> (&w)[3], vfloat<K>& u, vfloat<K>& v) {
  const vfloat<K> zero(0.0f);
  u = select(ax[0], w[1], select(ax[1], w[2], select(ax[2], w[0], zero)));
  v = select(ax[0], w[2], select(ax[1], w[0], select(ax[2], w[1], zero)));
}

/// q clamped to [0, 1], and 0 where the extent is not positive (the NaN of 0/0 included).
template <int K>
ISECT_INLINE vfloat<K> unit_coordinate(vfloat<K> q, vfloat<K> extent) {
  const vfloat<K> zero(0.0f);
  return select(extent > zero, min(max(q, zero), vfloat<K>(1.0f)), zero);
}

/// (plane − org)·rdir where plane − org overflows to ±inf (one of them at least 2^127 in magnitude,
/// opposite signs): both halved (exact at that size; an operand too small to halve exactly is below
/// half an ulp of the other) and 1/d doubled, the same product without the overflow
/// (BoxSlabRobust.PlaneMinusOriginOverflowStillHits); t, the value computed as usual, elsewhere.
template <int K>
ISECT_INLINE vfloat<K> slab_t_without_overflow(vfloat<K> diff, vfloat<K> plane, vfloat<K> org, vfloat<K> rdir,
                                               vfloat<K> t) {
  const vfloat<K> half(0.5f);
  return select(abs(diff) == vfloat<K>(kInf), (plane * half - org * half) * (rdir * vfloat<K>(2.0f)), t);
}

/// The slab test: masks and t, no division.
template <class Policy, int K>
ISECT_INLINE BoxTestResult<K> box_test(const BoxRay<Policy, K>& r, const BoxK<K>& b) {
  vfloat<K> tn[3], tf[3];
  [[maybe_unused]] vfloat<K> dn[3], df[3];
  for (int a = 0; a < 3; ++a) {
    const vfloat<K> near_plane = select(r.neg[a], b.hi[a], b.lo[a]);
    const vfloat<K> far_plane = select(r.neg[a], b.lo[a], b.hi[a]);
    if constexpr (Policy::kRobust) {
      dn[a] = near_plane - r.org[a];
      df[a] = far_plane - r.org[a];
      tn[a] = dn[a] * r.rdir[a];
      tf[a] = df[a] * r.rdir[a];
    } else {
      tn[a] = fmsub(near_plane, r.rdir[a], r.org_rdir[a]);
      tf[a] = fmsub(far_plane, r.rdir[a], r.org_rdir[a]);
    }
  }
  if constexpr (Policy::kRobust) {
    // plane − org may overflow although the segment reaches the plane at a small t: rare, so a
    // branch (slab_t_without_overflow; the same bits wherever it does not overflow).
    vfloat<K> nonfinite = dn[0] * vfloat<K>(0.0f);
    nonfinite = accumulate_nonfinite<K>(nonfinite, dn[1]);
    nonfinite = accumulate_nonfinite<K>(nonfinite, dn[2]);
    nonfinite = accumulate_nonfinite<K>(nonfinite, df[0]);
    nonfinite = accumulate_nonfinite<K>(nonfinite, df[1]);
    nonfinite = accumulate_nonfinite<K>(nonfinite, df[2]);
    if (any(!(nonfinite == vfloat<K>(0.0f)))) [[unlikely]] {
      for (int a = 0; a < 3; ++a) {
        const vfloat<K> near_plane = select(r.neg[a], b.hi[a], b.lo[a]);
        const vfloat<K> far_plane = select(r.neg[a], b.lo[a], b.hi[a]);
        tn[a] = slab_t_without_overflow<K>(dn[a], near_plane, r.org[a], r.rdir[a], tn[a]);
        tf[a] = slab_t_without_overflow<K>(df[a], far_plane, r.org[a], r.rdir[a], tf[a]);
      }
    }
  }
  BoxTestResult<K> res;
  const vfloat<K> lo = max(tn[0], max(tn[1], max(tn[2], r.tnear)));
  const vfloat<K> hi = min(tf[0], min(tf[1], min(tf[2], r.tfar)));
  if constexpr (Policy::kRobust) {
    res.hit = r.valid & widened_overlap<K>(lo, hi, r.tnear, r.tfar);
    // Keep t and t_exit inside [tnear, tfar] where the margin accepted a touching box.
    res.t = min(lo, r.tfar);
    res.t_exit = max(min(hi, r.tfar), res.t);
  } else {
    // A hit has tnear ≤ lo ≤ hi ≤ tfar already.
    res.hit = r.valid & (lo <= hi);
    res.t = lo;
    res.t_exit = hi;
  }
  return res;
}

/// box_test for BoxFast on a box with finite corners and lo ≤ hi (any non-degenerate Box; not the
/// empty padding boxes of a BoxBlock): identical results with fewer operations. With finite 1/d and
/// org·(1/d) the two plane values of an axis are never NaN, and a single rounding is monotone, so
/// min/max of them is exactly the near/far choice box_test makes from the sign of 1/d.
template <int K>
ISECT_INLINE BoxTestResult<K> box_test_finite(const BoxRay<BoxFast, K>& r, const BoxK<K>& b) {
  vfloat<K> tn[3], tf[3];
  for (int a = 0; a < 3; ++a) {
    const vfloat<K> t_lo = fmsub(b.lo[a], r.rdir[a], r.org_rdir[a]);
    const vfloat<K> t_hi = fmsub(b.hi[a], r.rdir[a], r.org_rdir[a]);
    tn[a] = min(t_lo, t_hi);
    tf[a] = max(t_lo, t_hi);
  }
  BoxTestResult<K> res;
  res.t = max(tn[0], max(tn[1], max(tn[2], r.tnear)));
  res.t_exit = min(tf[0], min(tf[1], min(tf[2], r.tfar)));
  res.hit = r.valid & (res.t <= res.t_exit);
  return res;
}

template <int K>
struct BoxFinal {
  vfloat<K> ng[3];
  vfloat<K> u, v;
};

/// Normal and (u, v) at the entry point, computed only for the fields asked for.
template <class Policy, int K>
ISECT_INLINE BoxFinal<K> box_finalize(const BoxRay<Policy, K>& r, const BoxK<K>& b, const BoxTestResult<K>& h,
                                      Fields fields) {
  BoxFinal<K> f;
  const vfloat<K> zero(0.0f);
  vfloat<K> tn[3];
  for (int a = 0; a < 3; ++a) {
    const vfloat<K> near_plane = select(r.neg[a], b.hi[a], b.lo[a]);
    if constexpr (Policy::kRobust) {
      const vfloat<K> dn = near_plane - r.org[a];
      tn[a] = dn * r.rdir[a];
      // The overflow case of box_test, computed the same way so the entry axis is found there too.
      if (any(abs(dn) == vfloat<K>(kInf))) [[unlikely]]
        tn[a] = slab_t_without_overflow<K>(dn, near_plane, r.org[a], r.rdir[a], tn[a]);
    } else {
      tn[a] = fmsub(near_plane, r.rdir[a], r.org_rdir[a]);
    }
  }
  // Entry through a face when the slab entry is inside the segment; otherwise the segment starts inside.
  const vfloat<K> t_enter = max(tn[0], max(tn[1], max(tn[2], vfloat<K>(-kInf))));
  const vbool<K> on_face = t_enter >= r.tnear;
  const vbool<K> ax0 = on_face & (tn[0] == t_enter);
  const vbool<K> ax1 = on_face & !ax0 & (tn[1] == t_enter);
  const vbool<K> ax2 = on_face & !ax0 & !ax1;
  const vbool<K> ax[3] = {ax0, ax1, ax2};
  if (fields & kFieldNormal) {
    for (int a = 0; a < 3; ++a)
      f.ng[a] = select(ax[a], select(r.neg[a], vfloat<K>(1.0f), vfloat<K>(-1.0f)), zero);
  }
  if (fields & kFieldUV) {
    vfloat<K> w[3];
    for (int a = 0; a < 3; ++a) {
      const vfloat<K> p = r.org[a] + h.t * r.dir[a];
      const vfloat<K> ext = b.hi[a] - b.lo[a];
      w[a] = unit_coordinate<K>((p - b.lo[a]) / ext, ext);
    }
    entry_face_uv<K>(ax, w, f.u, f.v);
  }
  return f;
}

/// A one-ray hit from its t, t_exit and finalized fields.
inline SingleHit single_hit(float t, float t_exit, const BoxFinal<1>& f) {
  SingleHit out;
  out.hit = true;
  out.t = t;
  out.t_exit = t_exit;
  out.ng = glm::vec3(f.ng[0], f.ng[1], f.ng[2]);
  out.u = f.u;
  out.v = f.v;
  return out;
}

/// One ray against one box (K = 1): the scalar entry point.
template <class Policy>
inline SingleHit intersect_single(const Ray& ray, const Box& box) {
  SingleHit out;
  if (is_degenerate(box)) return out;
  const RayK<1> r = broadcast_ray<1>(ray);
  const BoxRay<Policy, 1> p = precompute_box<Policy, 1>(r);
  const BoxK<1> b = broadcast_box<1>(box);
  const BoxTestResult<1> h = box_test<Policy, 1>(p, b);
  if (!h.hit) return out;
  return single_hit(h.t, h.t_exit, box_finalize<Policy, 1>(p, b, h, kFieldNormal | kFieldUV));
}

}  // namespace isect
