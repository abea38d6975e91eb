// Exact reference for general quadrics clipped by a box (see isect/reference.h, docs/quadric.md
// "Exact reference for general quadrics").
//
// The quadric is the one primitives.h defines from its float values: with o, d (canonical_dir) and
// the coefficients as exact rationals, the ray's polynomial a·t² + 2b·t + c (a = Q₂(d),
// b = ∇Q(o)·d / 2, c = Q(o); half-b form) and D = b² − a·c (a quarter of Δ) are exact rationals.
// A root is r_σ = (−b + σ√D)/a; r_σ − T has the sign of (σ√D − (b + a·T))·sign(a), decided by
// roots::sign_sqrt_minus without taking a root. Every comparison the definition needs is of that form, with T a rational: tnear,
// tfar, and the face parameters (lo_i − o_i)/d_i, (hi_i − o_i)/d_i of the box (a root's point is in
// the box exactly when the root lies between them; for d_i = 0 the origin's coordinate is compared
// with the slab directly). Linear (a = 0) and tangent (D = 0) rays and rational √D have rational
// roots, compared directly. So every decision is exact; no tolerance is used anywhere.
//
// Reported values: rational roots are rounded exactly; otherwise no root is a float or a float
// midpoint and MPFR evaluates the cancellation-free pair q = −(b + sign(b)·√D), roots q/a and c/q,
// from 256 bits, checked with mpfr_can_round and the precision doubled until it passes
// (roots::rounded_root, shared with the ellipsoid reference). The normal
// ∇Q(o) + t·2A₂d (A₂ the symmetric matrix of the quadratic part), normalized, is evaluated at
// 320 bits from the root that decided t's rounding, as for ellipsoids (not certified as correctly
// rounded when its terms cancel by more than about 200 bits).
#include <mpfr.h>

#include <stdexcept>

#include "exact_roots.h"
#include "isect/reference.h"

namespace isect::ref {
namespace {

using roots::Big;

constexpr mpfr_prec_t kNormalPrecision = 320;

/// The ray's polynomial in half-b form, a·t² + 2b·t + c (b = ∇Q(o)·d / 2), D = b² − a·c.
struct Problem {
  mpq_class o[3], d[3], lo[3], hi[3];
  mpq_class a, b, c, disc;
  mpq_class g0[3], g1[3];  ///< ∇Q(o) and 2A₂d: the gradient at o + t·d is g0 + t·g1
  bool rational = false;   ///< the roots are rational (linear, tangent, or Δ a rational square)
  mpq_class r[2];          ///< the rational roots r0 ≤ r1 when `rational`
  int sigma[2] = {-1, 1};  ///< otherwise root k is r_σ with σ = sigma[k]
};

/// sign(root_k − T), exactly.
int compare_root(const Problem& p, int k, const mpq_class& t) {
  if (p.rational) return cmp(p.r[k], t) > 0 ? 1 : cmp(p.r[k], t) < 0 ? -1 : 0;
  const int s = roots::sign_sqrt_minus(p.sigma[k], p.disc, mpq_class(p.b + p.a * t));
  return sgn(p.a) > 0 ? s : -s;
}

/// Root k in [tnear, tfar] and its point in the closed box; `on_face` when the point is on a face.
bool root_hits(const Problem& p, int k, const Ray& ray, bool& on_face) {
  if (compare_root(p, k, exact(ray.tnear)) < 0 || compare_root(p, k, exact(ray.tfar)) > 0) return false;
  bool face = false;
  for (int i = 0; i < 3; ++i) {
    if (sgn(p.d[i]) == 0) {
      if (p.o[i] < p.lo[i] || p.o[i] > p.hi[i]) return false;
      face = face || p.o[i] == p.lo[i] || p.o[i] == p.hi[i];
      continue;
    }
    // Along +d_i the point enters the slab at the lo face; along −d_i at the hi face.
    const mpq_class enter = ((sgn(p.d[i]) > 0 ? p.lo[i] : p.hi[i]) - p.o[i]) / p.d[i];
    const mpq_class leave = ((sgn(p.d[i]) > 0 ? p.hi[i] : p.lo[i]) - p.o[i]) / p.d[i];
    const int e = compare_root(p, k, enter), l = compare_root(p, k, leave);
    if (e < 0 || l > 0) return false;
    face = face || e == 0 || l == 0;
  }
  on_face = on_face || face;
  return true;
}

/// ∇Q at the root t, normalized, at kNormalPrecision (−d/|d| when it is 0), and the cosine
/// |∇Q·d|/(|∇Q|·|d|) of the angle between the ray and the normal.
glm::vec3 normal_at(const Problem& p, const Ray& ray, mpfr_ptr t, double& cosine) {
  const mpfr_prec_t prec = kNormalPrecision;
  Big n[3] = {Big(prec), Big(prec), Big(prec)};
  Big tmp(prec), len(prec), slope(prec), dl(prec);
  mpfr_set_zero(len.get(), 1);
  mpfr_set_zero(slope.get(), 1);
  mpfr_set_zero(dl.get(), 1);
  for (int j = 0; j < 3; ++j) {
    mpfr_mul_q(n[j].get(), t, p.g1[j].get_mpq_t(), MPFR_RNDN);
    mpfr_add_q(n[j].get(), n[j].get(), p.g0[j].get_mpq_t(), MPFR_RNDN);
    mpfr_sqr(tmp.get(), n[j].get(), MPFR_RNDN);
    mpfr_add(len.get(), len.get(), tmp.get(), MPFR_RNDN);
    mpfr_mul_q(tmp.get(), n[j].get(), p.d[j].get_mpq_t(), MPFR_RNDN);
    mpfr_add(slope.get(), slope.get(), tmp.get(), MPFR_RNDN);
    mpfr_set_q(tmp.get(), mpq_class(p.d[j] * p.d[j]).get_mpq_t(), MPFR_RNDN);
    mpfr_add(dl.get(), dl.get(), tmp.get(), MPFR_RNDN);
  }
  cosine = 0.0;
  if (mpfr_zero_p(len.get())) {
    return unit_normal(glm::vec3(-canonical_dir(ray.dir.x), -canonical_dir(ray.dir.y), -canonical_dir(ray.dir.z)));
  }
  mpfr_sqrt(len.get(), len.get(), MPFR_RNDN);
  mpfr_sqrt(dl.get(), dl.get(), MPFR_RNDN);
  mpfr_abs(slope.get(), slope.get(), MPFR_RNDN);
  mpfr_div(slope.get(), slope.get(), len.get(), MPFR_RNDN);
  mpfr_div(slope.get(), slope.get(), dl.get(), MPFR_RNDN);
  cosine = mpfr_get_d(slope.get(), MPFR_RNDN);
  glm::vec3 out;
  for (int j = 0; j < 3; ++j) {
    mpfr_div(tmp.get(), n[j].get(), len.get(), MPFR_RNDN);
    out[j] = mpfr_get_flt(tmp.get(), MPFR_RNDN);
  }
  return out;
}

}  // namespace

ExactQuadricHit quadric(const Ray& ray, const Quadric& q) {
  ExactQuadricHit h;
  if (!is_valid(ray)) {
    h.status = kInvalid;
    return h;
  }
  if (is_degenerate(q)) return h;
  Problem p;
  mpq_class k[10];
  for (int i = 0; i < 10; ++i) k[i] = exact(q.coef[static_cast<std::size_t>(i)]);
  for (int i = 0; i < 3; ++i) {
    p.o[i] = exact(ray.org[i]);
    p.d[i] = exact(canonical_dir(ray.dir[i]));
    p.lo[i] = exact(q.lo[i]);
    p.hi[i] = exact(q.hi[i]);
  }
  const mpq_class* o = p.o;
  const mpq_class* d = p.d;
  // ∇Q(o) and 2A₂d (A₂ = [[A, D/2, E/2], [D/2, B, F/2], [E/2, F/2, C]]).
  p.g0[0] = 2 * k[0] * o[0] + k[3] * o[1] + k[4] * o[2] + k[6];
  p.g0[1] = k[3] * o[0] + 2 * k[1] * o[1] + k[5] * o[2] + k[7];
  p.g0[2] = k[4] * o[0] + k[5] * o[1] + 2 * k[2] * o[2] + k[8];
  p.g1[0] = 2 * k[0] * d[0] + k[3] * d[1] + k[4] * d[2];
  p.g1[1] = k[3] * d[0] + 2 * k[1] * d[1] + k[5] * d[2];
  p.g1[2] = k[4] * d[0] + k[5] * d[1] + 2 * k[2] * d[2];
  p.a = (p.g1[0] * d[0] + p.g1[1] * d[1] + p.g1[2] * d[2]) / 2;
  p.b = (p.g0[0] * d[0] + p.g0[1] * d[1] + p.g0[2] * d[2]) / 2;
  p.c = o[0] * (k[0] * o[0] + k[3] * o[1] + k[4] * o[2] + k[6]) + o[1] * (k[1] * o[1] + k[5] * o[2] + k[7]) +
        o[2] * (k[2] * o[2] + k[8]) + k[9];
  int roots = 2;
  if (sgn(p.a) == 0) {
    if (sgn(p.b) == 0) return h;  // no root, or the line lies in the surface
    h.linear = true;
    roots = 1;
    p.rational = true;
    p.r[0] = p.r[1] = -p.c / (2 * p.b);
  } else {
    p.disc = p.b * p.b - p.a * p.c;
    if (sgn(p.disc) < 0) return h;
    mpq_class s;
    if (sgn(p.disc) == 0) {
      h.tangent = true;
      roots = 1;
      p.rational = true;
      p.r[0] = p.r[1] = -p.b / p.a;
    } else if (roots::rational_square(p.disc, s)) {
      p.rational = true;
      const mpq_class x = (-p.b - s) / p.a, y = (-p.b + s) / p.a;
      p.r[0] = x < y ? x : y;
      p.r[1] = x < y ? y : x;
    }
    // r_σ with σ = −1 is the smaller root when a > 0.
    p.sigma[0] = sgn(p.a) > 0 ? -1 : 1;
    p.sigma[1] = -p.sigma[0];
  }
  h.real_roots = true;
  float* ts[2] = {&h.t0, &h.t1};
  glm::vec3* ns[2] = {&h.n0, &h.n1};
  double* cs[2] = {&h.cos0, &h.cos1};
  for (int i = 0; i < roots; ++i) {
    Big tb(kNormalPrecision);
    if (p.rational) {
      *ts[i] = round_nearest(p.r[i]);
      mpfr_set_q(tb.get(), p.r[i].get_mpq_t(), MPFR_RNDN);
    } else {
      *ts[i] = roots::rounded_root(p.a, p.b, p.c, p.disc, p.sigma[i], tb, "isect::ref::quadric");
    }
    *ns[i] = normal_at(p, ray, tb.get(), *cs[i]);
  }
  if (roots == 1) {
    h.t1 = h.t0;
    h.n1 = h.n0;
    h.cos1 = h.cos0;
  }
  h.in0 = root_hits(p, 0, ray, h.on_box);
  h.in1 = roots == 2 && root_hits(p, 1, ray, h.on_box);
  h.count = static_cast<int>(h.in0) + static_cast<int>(h.in1);
  if (h.count == 0) return h;
  h.status = kHit;
  h.sub = h.in0 ? 0 : 1;
  h.t = h.in0 ? h.t0 : h.t1;
  h.ng = h.in0 ? h.n0 : h.n1;
  return h;
}

}  // namespace isect::ref
