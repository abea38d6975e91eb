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
//   |o'_c − o'| ≤ γ(6)·Σ_j |a_ij|·|o_j − c_j|,   |d'_c − d'| ≤ γ(5)·Σ_j |a_ij|·|d_j|
// (one more γ step than the operations need, to cover rounding of the bounds themselves), used in
// the cheaper, wider form E_o = γ(6)·‖a_i‖₁·max_j |o_j − c_j|, E_d = γ(5)·‖a_i‖₁·max_j |d_j| (‖a_i‖₁
// per box, rounded up; ‖a_i‖₁·max_j|x_j| is computed first, so it is infinite wherever o'_c or d'_c
// can overflow, where the γ-bounds do not hold), each plus 2^-123 for products that underflow (with
// or without FTZ). Every t
// that satisfies the exact slab satisfies |o'_c + t·d'_c| ≤ h + E_o + |t|·E_d; for D = |d'_c| > E_d
// that set lies in [(−h' − o'_c)/(D ∓ E_d), (h' − o'_c)/(D ± E_d)] (sign-normalized, h' = h + E_o,
// taking the wider end of each). For D ≤ E_d the slab is unbounded, except that a direction known
// to be exactly zero (every a_ij·d_j = 0) rejects the whole ray only where |o'_c| > h' (a NaN,
// from an overflow, keeps it). The interval ends are then widened by 2γ(3) and 2^-125 like
// box.slab_robust. Contract: never a false miss;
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
  vfloat<K> norm1[3];  ///< ‖a_i‖₁·(1 + 2^-20), rounded up (obb.slab_robust)
};

/// ‖a‖₁ of an axis, rounded up: the two sums lose at most an ulp each, which the factor 1 + 2^-20
/// covers. Infinite when it overflows: then ‖a‖₁·max|x_j| is infinite, or NaN for x = 0, and a NaN
/// slab end is ignored by the reductions (the slab is unbounded), which is conservative too.
inline float axis_norm1_up(const glm::vec3& a) {
  const float norm1 = std::fabs(a.x) + std::fabs(a.y) + std::fabs(a.z);
  return norm1 * (1.0f + 0x1p-20f);
}

template <int K>
ISECT_INLINE ObbK<K> broadcast_obb(const Obb& b) {
  ObbK<K> r;
  for (int i = 0; i < 3; ++i) {
    r.c[i] = vfloat<K>(b.center[i]);
    r.h[i] = vfloat<K>(b.half[i]);
    for (int j = 0; j < 3; ++j) r.axis[i][j] = vfloat<K>(b.axes[i][j]);
    r.norm1[i] = vfloat<K>(axis_norm1_up(b.axes[i]));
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
  [[maybe_unused]] vfloat<K> w_max, d_max, abs_o[3], h_up[3];
  [[maybe_unused]] vbool<K> unbounded[3];
  if constexpr (Policy::kRobust) {
    w_max = max(abs(w[0]), max(abs(w[1]), abs(w[2])));
    d_max = max(abs(dir[0]), max(abs(dir[1]), abs(dir[2])));
  }
  for (int i = 0; i < 3; ++i) {
    const vfloat<K> os = b.axis[i][0] * w[0] + b.axis[i][1] * w[1] + b.axis[i][2] * w[2];
    const vfloat<K> ds = b.axis[i][0] * dir[0] + b.axis[i][1] * dir[1] + b.axis[i][2] * dir[2];
    res.s_org[i] = os;
    res.s_dir[i] = ds;
    const vbool<K> neg = sign_bit(ds);
    if constexpr (Policy::kRobust) {
      // Relative bounds plus an absolute 2^-123 for products and sums that underflow (each of the
      // few operations loses at most 2^-126 even when FTZ flushes it). Σ_j |a_ij|·|x_j| is bounded
      // by ‖a_i‖₁·max_j |x_j|: one product per axis instead of a dot product. That product comes
      // first: it is at least (1 + 2^-21) times every partial sum of the frame coordinate, so it is
      // infinite wherever the coordinate overflows (the γ-bound holds only without overflow;
      // FuzzRegression.ObbRobustBoundOverflowsWithTheFrameCoordinate).
      const vfloat<K> e_o = (b.norm1[i] * w_max) * vfloat<K>(gamma_bound(6)) + vfloat<K>(kTransformSlack);
      const vfloat<K> e_d = (b.norm1[i] * d_max) * vfloat<K>(gamma_bound(5)) + vfloat<K>(kTransformSlack);
      // Sign-normalize so the direction is positive: s(t) = σ·os + t·D with D = |ds|.
      const vfloat<K> o_n = xorsign(os, ds);
      const vfloat<K> big_d = abs(ds);
      // h + E_o rounded up: when E_o is below half an ulp of h the sum would drop it.
      const vfloat<K> hp = (b.h[i] + e_o) * vfloat<K>(1.0f + 0x1p-22f);
      const vfloat<K> dm = big_d - e_d, dp = big_d + e_d;
      const vfloat<K> n_lo = -hp - o_n, n_hi = hp - o_n;
      // The wider end of each: a negative numerator divided by the smaller D, a positive one by
      // the larger (the min and max of both quotients, with one division each).
      const vfloat<K> lo = n_lo / select(n_lo < zero, dm, dp);
      const vfloat<K> hi = n_hi / select(n_hi < zero, dp, dm);
      tn[i] = lo;
      tf[i] = hi;
      unbounded[i] = !(dm > zero);
      abs_o[i] = abs(o_n);
      h_up[i] = hp;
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
  if constexpr (Policy::kRobust) {
    // D ≤ E_d: the direction along axis i may be zero. If it is exactly zero the slab holds for
    // every t or none, by |o'| ≤ h'. Otherwise the sign of d' is unknown and the slab is treated
    // as unbounded (−inf … +inf, which the reductions ignore). Exactly zero means every product
    // a_ij·d_j is zero as a real number (not merely underflowed). Rare (a direction within the
    // bound of perpendicular to an axis), so it is a branch: the lanes' values are the same either way.
    if (any(unbounded[0] | unbounded[1] | unbounded[2])) [[unlikely]] {
      for (int i = 0; i < 3; ++i) {
        vbool<K> exact_zero = splat_mask<K>(true);
        for (int j = 0; j < 3; ++j) exact_zero = exact_zero & ((b.axis[i][j] == zero) | (dir[j] == zero));
        // Not |o'| > h' rather than |o'| ≤ h': a NaN (an overflowed coordinate or bound) keeps the slab.
        const vbool<K> open = (!exact_zero) | !(abs_o[i] > h_up[i]);
        tn[i] = select(unbounded[i], select(open, vfloat<K>(-kInf), vfloat<K>(kInf)), tn[i]);
        tf[i] = select(unbounded[i], select(open, vfloat<K>(kInf), vfloat<K>(-kInf)), tf[i]);
      }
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
