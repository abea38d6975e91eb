// isect/quadric/quadric_common.h — what both general-quadric kernels share: the quadric and its
// clip box in registers (as given, and shifted to the box centre and rescaled for
// quadric.stable), the roots → hits decision (segment and clip box) and the one normal and (u, v)
// formula.
//
// Conventions (primitives.h, docs/quadric.md "General quadrics"): Q(p) = A x² + B y² + C z² +
// D xy + E xz + F yz + G x + H y + I z + J, clipped by the closed box [lo, hi]. Along a ray
// Q(o + t·d) = a·t² + b·t + c with a = Q₂(d) (the quadratic part), b = ∇Q(o)·d, c = Q(o). The
// roots t0 ≤ t1 are sub 0 and sub 1; a tangent ray (the kernel's discriminant exactly 0) and a
// ray along which the kernel's a is exactly 0 (Q linear along the ray) have one root, sub 0. A
// root is a hit when it lies in the closed [tnear, tfar] and its point o + t·d in the closed box
// (the kernel's rounded point against the kernel's box bounds). Closest reports the smaller hit
// root, all both, count how many. Normal: ∇Q at the hit, normalized — it points to the side where
// Q > 0 (outward for x² + y² + z² − 1), whichever side the ray comes from; at a singular point
// (∇Q = 0 exactly, e.g. a cone's apex) it is −d/|d|. (u, v): with k the axis of the normal's
// largest |component| (the lowest on ties), u = (p_i − lo_i)/(hi_i − lo_i) on axis i = (k+1) % 3
// and v the same on axis (k+2) % 3, clamped to [0, 1] (0 on a flat axis).
//
// A kernel is a class template over the width K with this shape:
//   struct Ray;  static Ray precompute(const RayK<K>&);   Ray has a member `base` (SphereRayBase)
//   static SphereTestResult<K> test(const Ray&, const QuadricK<K>&);
#pragma once

#include "isect/quadric/sphere_common.h"

// clang-14 was seen to contract the products and sums of quadric.stable into FMAs in the AVX-512
// unit (-mprefer-vector-width=512) despite -ffp-contract=off, which broke the identical bits at
// every width (QuadricKernels.IdenticalBitsAtEveryIsaAndQuery in the fuzz preset); the pragma
// states the build's rule again for the rest of the translation unit. GCC honours the flag.
#if defined(__clang__)
#pragma clang fp contract(off)
#endif

namespace isect {

/// One quadric broadcast to K lanes, with what both kernels read precomputed in scalar code.
/// `q` is the quadric as given, `two` = RN(2A), RN(2B), RN(2C); lo, hi the box as given.
/// For quadric.stable: m = RN((lo + hi)/2) the box centre, scale = 2^e with e = ilogb of the box's
/// largest extent clamped to [−126, 126] (e = 0 for a point box), inv_scale = 2^-e, and `s` the
/// quadric in the coordinates x = (p − m)·2^-e divided by a power of two 2^k (k = ilogb of its
/// largest coefficient), computed in double from the float coefficients and rounded once per
/// coefficient; blo, bhi = RN((lo − m)·2^-e), RN((hi − m)·2^-e) the box in those coordinates.
/// The finalize step reads `lin` = ∇Q(m) in double (the linear part of Q shifted to m).
template <int K>
struct QuadricK {
  vfloat<K> q[10], two[3], lo[3], hi[3];
  vfloat<K> m[3], scale, inv_scale, s[10], stwo[3], blo[3], bhi[3];
  double lin[3];
  double quad[6];  ///< A … F as given, in double
};

namespace quadric_detail {

/// Q₂(v) = A v₀² + B v₁² + C v₂² + D v₀v₁ + E v₀v₂ + F v₁v₂, factored (no FMA).
template <int K>
ISECT_INLINE vfloat<K> quad_part(const vfloat<K> (&q)[10], const vfloat<K> (&v)[3]) {
  return v[0] * (q[0] * v[0] + q[3] * v[1] + q[4] * v[2]) + v[1] * (q[1] * v[1] + q[5] * v[2]) + v[2] * (q[2] * v[2]);
}

/// Q(x) = x₀(A x₀ + D x₁ + E x₂ + G) + x₁(B x₁ + F x₂ + H) + x₂(C x₂ + I) + J.
template <int K>
ISECT_INLINE vfloat<K> value(const vfloat<K> (&q)[10], const vfloat<K> (&x)[3]) {
  return ((x[0] * (((q[0] * x[0] + q[3] * x[1]) + q[4] * x[2]) + q[6]) +
           x[1] * ((q[1] * x[1] + q[5] * x[2]) + q[7])) +
          x[2] * (q[2] * x[2] + q[8])) +
         q[9];
}

/// ∇Q(x)·d with two = (2A, 2B, 2C): the ray's b.
template <int K>
ISECT_INLINE vfloat<K> slope(const vfloat<K> (&q)[10], const vfloat<K> (&two)[3], const vfloat<K> (&x)[3],
                             const vfloat<K> (&d)[3]) {
  const vfloat<K> gx = ((two[0] * x[0] + q[3] * x[1]) + q[4] * x[2]) + q[6];
  const vfloat<K> gy = ((q[3] * x[0] + two[1] * x[1]) + q[5] * x[2]) + q[7];
  const vfloat<K> gz = ((q[4] * x[0] + q[5] * x[1]) + two[2] * x[2]) + q[8];
  return (gx * d[0] + gy * d[1]) + gz * d[2];
}

/// lo ≤ p ≤ hi on every axis (closed; NaN fails).
template <int K>
ISECT_INLINE vbool<K> in_box(const vfloat<K> (&p)[3], const vfloat<K> (&lo)[3], const vfloat<K> (&hi)[3]) {
  const vbool<K> b0 = (p[0] >= lo[0]) & (p[0] <= hi[0]);
  const vbool<K> b1 = (p[1] >= lo[1]) & (p[1] <= hi[1]);
  const vbool<K> b2 = (p[2] >= lo[2]) & (p[2] <= hi[2]);
  return b0 & b1 & b2;
}

}  // namespace quadric_detail

template <int K>
ISECT_INLINE QuadricK<K> broadcast_quadric(const Quadric& g) {
  QuadricK<K> k;
  // Scalar code, the same at every width; builtins only (jobs.h).
  double m[3], ext = 0.0;
  for (int a = 0; a < 3; ++a) {
    k.lo[a] = vfloat<K>(g.lo[a]);
    k.hi[a] = vfloat<K>(g.hi[a]);
    const float mf = narrow_to_float((double(g.lo[a]) + double(g.hi[a])) * 0.5);
    k.m[a] = vfloat<K>(mf);
    m[a] = mf;
    const double w = double(g.hi[a]) - double(g.lo[a]);
    ext = w > ext ? w : ext;
  }
  for (int i = 0; i < 10; ++i) k.q[i] = vfloat<K>(g.coef[static_cast<std::size_t>(i)]);
  for (int i = 0; i < 3; ++i) k.two[i] = vfloat<K>(g.coef[static_cast<std::size_t>(i)] * 2.0f);
  double c[10];
  for (int i = 0; i < 10; ++i) c[i] = g.coef[static_cast<std::size_t>(i)];
  for (int i = 0; i < 6; ++i) k.quad[i] = c[i];
  // The quadric in x = p − m: same quadratic part, linear part ∇Q(m), constant Q(m).
  const double gx = ((2.0 * c[0] * m[0] + c[3] * m[1]) + c[4] * m[2]) + c[6];
  const double gy = ((c[3] * m[0] + 2.0 * c[1] * m[1]) + c[5] * m[2]) + c[7];
  const double gz = ((c[4] * m[0] + c[5] * m[1]) + 2.0 * c[2] * m[2]) + c[8];
  const double q0 = ((m[0] * (((c[0] * m[0] + c[3] * m[1]) + c[4] * m[2]) + c[6]) + m[1] * ((c[1] * m[1] + c[5] * m[2]) + c[7])) +
                     m[2] * (c[2] * m[2] + c[8])) +
                    c[9];
  k.lin[0] = gx;
  k.lin[1] = gy;
  k.lin[2] = gz;
  int e = ext > 0.0 && ext <= 0x1.fffffep+127 ? __builtin_ilogb(ext) : 0;
  e = e < -126 ? -126 : e > 126 ? 126 : e;
  k.scale = vfloat<K>(__builtin_ldexpf(1.0f, e));
  k.inv_scale = vfloat<K>(__builtin_ldexpf(1.0f, -e));
  // In x' = x·2^-e: quadratic part ×2^2e, linear ×2^e; then the whole polynomial ×2^-k.
  double s[10] = {__builtin_ldexp(c[0], 2 * e), __builtin_ldexp(c[1], 2 * e), __builtin_ldexp(c[2], 2 * e),
                  __builtin_ldexp(c[3], 2 * e), __builtin_ldexp(c[4], 2 * e), __builtin_ldexp(c[5], 2 * e),
                  __builtin_ldexp(gx, e),       __builtin_ldexp(gy, e),       __builtin_ldexp(gz, e),
                  q0};
  double big = 0.0;
  for (int i = 0; i < 10; ++i) {
    const double v = s[i] < 0.0 ? -s[i] : s[i];
    big = v > big ? v : big;
  }
  const int kexp = big > 0.0 && big <= 0x1p+1000 ? __builtin_ilogb(big) : 0;
  for (int i = 0; i < 10; ++i) k.s[i] = vfloat<K>(narrow_to_float(__builtin_ldexp(s[i], -kexp)));
  for (int i = 0; i < 3; ++i) k.stwo[i] = vfloat<K>(narrow_to_float(__builtin_ldexp(s[i], 1 - kexp)));
  for (int a = 0; a < 3; ++a) {
    k.blo[a] = vfloat<K>(narrow_to_float(__builtin_ldexp(double(g.lo[a]) - m[a], -e)));
    k.bhi[a] = vfloat<K>(narrow_to_float(__builtin_ldexp(double(g.hi[a]) - m[a], -e)));
  }
  return k;
}

/// Roots → hits: hit0 = valid & real & t0 ∈ [tnear, tfar] & in0, hit1 the same for t1 and not
/// tangent (in0, in1: the kernel's box test of each root's point). t0, t1 are kept as given.
template <int K>
ISECT_INLINE SphereTestResult<K> quadric_hits(const SphereRayBase<K>& r, const SphereRoots<K>& q, vbool<K> in0,
                                              vbool<K> in1) {
  SphereTestResult<K> h = sphere_hits<K>(r, q);
  h.hit0 = h.hit0 & in0;
  h.hit1 = h.hit1 & in1;
  return h;
}

/// The requested fields at the reported t, identical for both variants, in double from the float
/// inputs: w = (o − m) + t·d, ∇Q = 2·A₂·w + ∇Q(m) (A₂ the symmetric matrix of the quadratic part),
/// n = ∇Q/|∇Q| rounded per component (−d/|d| when ∇Q = 0 exactly); (u, v) from p = m + w as in the
/// header comment.
template <int K>
ISECT_INLINE SphereFinal<K> quadric_finalize(const SphereRayBase<K>& r, const QuadricK<K>& s, vfloat<K> t,
                                             Fields fields) {
  using D = vdouble<K>;
  using F = vfloat<K>;
  SphereFinal<K> f;
  f.u = f.v = F(0.0f);
  for (int a = 0; a < 3; ++a) f.ng[a] = F(0.0f);
  if (!(fields & (kFieldNormal | kFieldUV))) return f;
  const D td = to_double<K>(t);
  D w[3], dd[3];
  for (int a = 0; a < 3; ++a) {
    dd[a] = to_double<K>(r.dir[a]);
    w[a] = (to_double<K>(r.org[a]) - to_double<K>(s.m[a])) + td * dd[a];
  }
  const double* c = s.quad;
  D n[3];
  n[0] = ((D(2.0 * c[0]) * w[0] + D(c[3]) * w[1]) + D(c[4]) * w[2]) + D(s.lin[0]);
  n[1] = ((D(c[3]) * w[0] + D(2.0 * c[1]) * w[1]) + D(c[5]) * w[2]) + D(s.lin[1]);
  n[2] = ((D(c[4]) * w[0] + D(c[5]) * w[1]) + D(2.0 * c[2]) * w[2]) + D(s.lin[2]);
  const D n2 = (n[0] * n[0] + n[1] * n[1]) + n[2] * n[2];
  const vbool<K> singular = n2 == D(0.0);
  const D d2 = (dd[0] * dd[0] + dd[1] * dd[1]) + dd[2] * dd[2];
  const D nl = sphere_detail::sqrt_d<K>(select(singular, D(1.0), n2));
  const D dl = sphere_detail::sqrt_d<K>(select(d2 == D(0.0), D(1.0), d2));
  for (int a = 0; a < 3; ++a) f.ng[a] = select(singular, to_float<K>(-dd[a] / dl), to_float<K>(n[a] / nl));
  if (!(fields & kFieldUV)) return f;
  const F ax[3] = {abs(f.ng[0]), abs(f.ng[1]), abs(f.ng[2])};
  // k = the axis of the largest |n_k|, the lowest on ties: u on (k+1) % 3, v on (k+2) % 3.
  const vbool<K> k0 = (ax[0] >= ax[1]) & (ax[0] >= ax[2]);
  const vbool<K> not0 = !k0;
  const vbool<K> k1 = not0 & (ax[1] >= ax[2]);
  F rel[3];
  for (int a = 0; a < 3; ++a) {
    const D lo = to_double<K>(s.lo[a]) - to_double<K>(s.m[a]);
    const D width = to_double<K>(s.hi[a]) - to_double<K>(s.lo[a]);
    const D x = select(width > D(0.0), (w[a] - lo) / select(width > D(0.0), width, D(1.0)), D(0.0));
    const D lo_clamped = select(x > D(0.0), x, D(0.0));
    rel[a] = to_float<K>(select(lo_clamped < D(1.0), lo_clamped, D(1.0)));
  }
  f.u = select(k0, rel[1], select(k1, rel[2], rel[0]));
  f.v = select(k0, rel[2], select(k1, rel[0], rel[1]));
  return f;
}

/// A kernel's hit masks for K rays against one quadric.
template <class Policy, int K>
ISECT_INLINE SphereTestResult<K> quadric_test(const typename Policy::template Kernel<K>::Ray& r,
                                              const QuadricK<K>& s) {
  using Kernel = typename Policy::template Kernel<K>;
  return Kernel::test(r, s);
}

}  // namespace isect
