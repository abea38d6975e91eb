// isect/obb.h — ray–oriented-box tests: `obb.slab` (BoxFast) and `obb.slab_robust` (BoxRobust).
//
// An OBB is the intersection of three slabs |a_i·(p − c)| ≤ h_i (primitives.h). The ray is moved into
// the box frame, s_i(t) = o'_i + t·d'_i with o'_i = a_i·(o − c), d'_i = a_i·d, and each slab gives
// the interval |s_i(t)| ≤ h_i.
//
// obb.slab: o', d' in float, then the fast slab test of box.h against [−h, h]. No promise near the
// boundary, no ulp bound.
//
// obb.slab_robust: the float transform carries the error bounds (Higham, "Accuracy and Stability of
// Numerical Algorithms", §3.1, dot products)
//   |o'_c − o'| ≤ E_o = γ(6)·Σ_j |a_ij|·|o_j − c_j|,   |d'_c − d'| ≤ E_d = γ(5)·Σ_j |a_ij|·|d_j|
// (one more γ step than the operations need, to cover rounding of the bounds themselves), each plus
// 2^-123 for products that underflow (with or without FTZ). Every t
// that satisfies the exact slab satisfies |o'_c + t·d'_c| ≤ h + E_o + |t|·E_d; for D = |d'_c| > E_d
// that set lies in [(−h' − o'_c)/(D ∓ E_d), (h' − o'_c)/(D ± E_d)] (sign-normalized, h' = h + E_o,
// taking the wider end of each). For D ≤ E_d the slab is unbounded, except that a direction known
// to be exactly zero (every a_ij·d_j = 0) keeps or rejects the whole ray by |o'_c| ≤ h'. The interval
// ends are then widened by 2γ(3) and 2^-125 like box.slab_robust. Contract: never a false miss;
// identical bits at every width. t is as accurate as the transform allows: no ulp bound is promised.
//
// Normal on entry: −sign(d'_i)·a_i (the axis as given, unit when the axes are); (u, v) are
// (s_j + h_j)/(2h_j) for j = (i+1)%3, (i+2)%3 at the entry point. Other semantics as box.h.
#pragma once

#include "isect/box.h"

namespace isect {

/// Absolute part of the frame-transform error bounds (underflow, FTZ).
inline constexpr float kTransformSlack = 0x1p-123f;

/// An OBB in registers (broadcast).
template <int K>
struct ObbK {
  vfloat<K> c[3], h[3], axis[3][3];  ///< axis[i][j] = component j of axis i
};

template <int K>
ISECT_INLINE ObbK<K> broadcast_obb(const Obb& b) {
  ObbK<K> r;
  for (int i = 0; i < 3; ++i) {
    r.c[i] = vfloat<K>(b.center[i]);
    r.h[i] = vfloat<K>(b.half[i]);
    for (int j = 0; j < 3; ++j) r.axis[i][j] = vfloat<K>(b.axes[i][j]);
  }
  return r;
}

/// The degenerate-OBB stand-in every ray misses.
inline Obb empty_obb() {
  Obb b;
  b.center = glm::vec3(0.0f);
  b.half = glm::vec3(-1.0f);
  return b;
}

template <int K>
struct ObbTestResult {
  vbool<K> hit;
  vfloat<K> t, t_exit, t_enter;
  vfloat<K> s_org[3], s_dir[3];  ///< o', d' (for the fields)
};

template <class Policy, int K>
ISECT_INLINE ObbTestResult<K> obb_test(const RayK<K>& r, const ObbK<K>& b) {
  ObbTestResult<K> res;
  vfloat<K> w[3], dir[3];
  for (int j = 0; j < 3; ++j) {
    w[j] = r.org[j] - b.c[j];
    dir[j] = canonical_dir<K>(r.dir[j]);
  }
  vfloat<K> tn[3], tf[3];
  const vfloat<K> zero(0.0f);
  for (int i = 0; i < 3; ++i) {
    const vfloat<K> os = b.axis[i][0] * w[0] + b.axis[i][1] * w[1] + b.axis[i][2] * w[2];
    const vfloat<K> ds = b.axis[i][0] * dir[0] + b.axis[i][1] * dir[1] + b.axis[i][2] * dir[2];
    res.s_org[i] = os;
    res.s_dir[i] = ds;
    const vbool<K> neg = copysign(vfloat<K>(1.0f), ds) < zero;
    if constexpr (Policy::kRobust) {
      // Relative bounds plus an absolute 2^-123 for products and sums that underflow (each of the
      // few operations loses at most 2^-126 even when FTZ flushes it).
      const vfloat<K> e_o =
          vfloat<K>(gamma_bound(6)) *
              (abs(b.axis[i][0]) * abs(w[0]) + abs(b.axis[i][1]) * abs(w[1]) + abs(b.axis[i][2]) * abs(w[2])) +
          vfloat<K>(kTransformSlack);
      const vfloat<K> e_d = vfloat<K>(gamma_bound(5)) * (abs(b.axis[i][0]) * abs(dir[0]) +
                                                         abs(b.axis[i][1]) * abs(dir[1]) +
                                                         abs(b.axis[i][2]) * abs(dir[2])) +
                            vfloat<K>(kTransformSlack);
      // Sign-normalize so the direction is positive: s(t) = σ·os + t·D with D = |ds|.
      const vfloat<K> o_n = select(neg, -os, os);
      const vfloat<K> big_d = abs(ds);
      // h + E_o rounded up: when E_o is below half an ulp of h the sum would drop it.
      const vfloat<K> hp = (b.h[i] + e_o) * vfloat<K>(1.0f + 0x1p-22f);
      const vfloat<K> dm = big_d - e_d, dp = big_d + e_d;
      const vfloat<K> n_lo = -hp - o_n, n_hi = hp - o_n;
      // The wider end of each: numerators of either sign divided by the smaller or larger D.
      const vfloat<K> lo = min(n_lo / dm, n_lo / dp);
      const vfloat<K> hi = max(n_hi / dm, n_hi / dp);
      const vbool<K> bounded = dm > zero;
      // D ≤ E_d: the direction along this axis may be zero. If it is exactly zero the slab
      // holds for every t or none, by |o'| ≤ h'. Otherwise the sign of d' is unknown and the slab
      // is treated as unbounded (−inf … +inf, which the reductions ignore).
      // Exactly zero means every product a_ij·d_j is zero as a real number (not merely underflowed).
      vbool<K> exact_zero = splat_mask<K>(true);
      for (int j = 0; j < 3; ++j) exact_zero = exact_zero & ((b.axis[i][j] == zero) | (dir[j] == zero));
      const vbool<K> open = (!exact_zero) | (abs(o_n) <= hp);
      tn[i] = select(bounded, lo, select(open, vfloat<K>(-kInf), vfloat<K>(kInf)));
      tf[i] = select(bounded, hi, select(open, vfloat<K>(kInf), vfloat<K>(-kInf)));
    } else {
      const vfloat<K> tiny(0x1p-64f);
      const vfloat<K> d = select(abs(ds) < tiny, copysign(tiny, ds), ds);
      const vfloat<K> rd = vfloat<K>(1.0f) / d;
      const vfloat<K> ord = os * rd;
      const vfloat<K> near_plane = select(neg, b.h[i], -b.h[i]);
      const vfloat<K> far_plane = select(neg, -b.h[i], b.h[i]);
      tn[i] = fmsub(near_plane, rd, ord);
      tf[i] = fmsub(far_plane, rd, ord);
    }
  }
  res.t_enter = max(tn[0], max(tn[1], max(tn[2], vfloat<K>(-kInf))));
  const vfloat<K> lo = max(res.t_enter, r.tnear);
  const vfloat<K> hi = min(tf[0], min(tf[1], min(tf[2], r.tfar)));
  const vbool<K> ok = r.valid & (b.h[0] >= zero) & (b.h[1] >= zero) & (b.h[2] >= zero);
  if constexpr (Policy::kRobust) res.hit = ok & widened_overlap<K>(lo, hi, r.tnear, r.tfar);
  else res.hit = ok & (lo <= hi);
  res.t = min(lo, r.tfar);
  res.t_exit = max(min(hi, r.tfar), res.t);
  return res;
}

/// Normal and (u, v) at the entry point, in world space.
template <class Policy, int K>
ISECT_INLINE BoxFinal<K> obb_finalize(const RayK<K>& r, const ObbK<K>& b, const ObbTestResult<K>& h, Fields fields) {
  BoxFinal<K> f;
  const vfloat<K> zero(0.0f);
  const vbool<K> on_face = h.t_enter >= r.tnear;
  // The entry axis: the slab whose entry equals t_enter (recomputed with the fast formula would
  // differ from the robust bounds, so compare the box-frame position with the half-extent instead).
  vfloat<K> dist[3];
  for (int i = 0; i < 3; ++i) {
    const vfloat<K> s = h.s_org[i] + h.t * h.s_dir[i];
    dist[i] = abs(abs(s) - b.h[i]);  // 0 on the entry face
  }
  const vbool<K> ax0 = on_face & (dist[0] <= dist[1]) & (dist[0] <= dist[2]);
  const vbool<K> ax1 = on_face & !ax0 & (dist[1] <= dist[2]);
  const vbool<K> ax2 = on_face & !ax0 & !ax1;
  const vbool<K> ax[3] = {ax0, ax1, ax2};
  if (fields & kFieldNormal) {
    for (int j = 0; j < 3; ++j) f.ng[j] = zero;
    for (int i = 0; i < 3; ++i) {
      const vbool<K> neg = copysign(vfloat<K>(1.0f), h.s_dir[i]) < zero;
      for (int j = 0; j < 3; ++j) {
        const vfloat<K> n = select(neg, b.axis[i][j], -b.axis[i][j]);
        f.ng[j] = select(ax[i], n, f.ng[j]);
      }
    }
  }
  if (fields & kFieldUV) {
    vfloat<K> w[3];
    for (int i = 0; i < 3; ++i) {
      const vfloat<K> s = h.s_org[i] + h.t * h.s_dir[i];
      const vfloat<K> ext = b.h[i] + b.h[i];
      w[i] = unit_coordinate<K>((s + b.h[i]) / ext, ext);
    }
    entry_face_uv<K>(ax, w, f.u, f.v);
  }
  return f;
}

template <class Policy>
inline SingleHit intersect_single(const Ray& ray, const Obb& obb) {
  SingleHit out;
  if (is_degenerate(obb)) return out;
  const RayK<1> r = broadcast_ray<1>(ray);
  const ObbK<1> b = broadcast_obb<1>(obb);
  const ObbTestResult<1> h = obb_test<Policy, 1>(r, b);
  if (!h.hit) return out;
  return single_hit(h.t, h.t_exit, obb_finalize<Policy, 1>(r, b, h, kFieldNormal | kFieldUV));
}

}  // namespace isect
