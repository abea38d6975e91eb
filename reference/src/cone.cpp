// Exact reference for cones (see isect/reference.h, docs/quadric.md "Exact reference for cones").
//
// Every input float is an exact rational; with F = o − p0, A = p1 − p0, s = |A|², δ = r1 − r0 and
// the cross products F×A, d×A (integers after scaling by powers of two), the side of the frustum is
// |w×A|²·s = (r0·s + δ·(w·A))² for w = F + t·d, a quadratic a·t² + 2b·t + c with integer
//   a = s·|d×A|² − δ²·(d·A)²,  b = s·(F×A)·(d×A) − ρ0·δ·(d·A),  c = s·|F×A|² − ρ0²,
// ρ0 = r0·s + δ·(F·A), Δ = b² − a·c. a may be negative (the line steeper than the generators) or
// 0 (parallel to a generator: the one rational root −c/(2b), none when b = 0 too). Decisions are
// exact as for cylinders (reference/src/axial_exact.h: a root (−b + σ√Δ)/a against a rational
// through signs and squares), the axial range 0 ≤ (F + t·d)·A ≤ s (which excludes the second nappe,
// as r0 + δ·(w·A)/s ≥ 0 there), the caps' rational roots against r0²·s and r1²·s. Roots are
// correctly rounded (x + y·√Δ through round_surd). The normal of the reported piece, the unit
// gradient s·(s·w − (w·A)·A) − δ·(r0·s + δ·(w·A))·A of the side, is evaluated with MPFR at 1024 bits
// and rounded to float (not certified as correctly rounded: a component within 2^-1000 of a float
// midpoint could round the other way); at the apex (gradient exactly 0) the kernels' convention,
// (b1 − δ·A/s)/√(1 + δ²/s) with the float frame vector b1.
#include <mpfr.h>

#include <cmath>

#include "axial_exact.h"
#include "isect/quadric/planar_common.h"
#include "isect/reference.h"

namespace isect::ref {
namespace {

using namespace axial;

constexpr mpfr_prec_t kNormalPrecision = 1024;

/// x + y·√s at kNormalPrecision into out (the conjugate form when the terms have opposite signs).
void eval_surd(const mpq_class& x, const mpq_class& y, const mpq_class& s, mpfr_t out) {
  mpfr_t r, v;
  mpfr_inits2(kNormalPrecision, r, v, static_cast<mpfr_ptr>(nullptr));
  mpfr_set_q(r, s.get_mpq_t(), MPFR_RNDN);
  mpfr_sqrt(r, r, MPFR_RNDN);
  mpfr_set_q(v, y.get_mpq_t(), MPFR_RNDN);
  mpfr_mul(r, r, v, MPFR_RNDN);  // y·√s
  mpfr_set_q(out, x.get_mpq_t(), MPFR_RNDN);
  if (sgn(x) == 0 || sgn(y) == 0 || sgn(x) == sgn(y)) {
    mpfr_add(out, out, r, MPFR_RNDN);
  } else {
    mpfr_sub(r, out, r, MPFR_RNDN);  // x − y·√s, no cancellation
    const mpq_class n = x * x - y * y * s;
    mpfr_set_q(out, n.get_mpq_t(), MPFR_RNDN);
    mpfr_div(out, out, r, MPFR_RNDN);
  }
  mpfr_clears(r, v, static_cast<mpfr_ptr>(nullptr));
}

/// RN per component of the unit vector of X + Y·√s (three components).
glm::vec3 unit_surd_vector(const mpq_class (&x)[3], const mpq_class (&y)[3], const mpq_class& s) {
  mpfr_t g[3], n2, tmp;
  for (auto& c : g) mpfr_init2(c, kNormalPrecision);
  mpfr_inits2(kNormalPrecision, n2, tmp, static_cast<mpfr_ptr>(nullptr));
  mpfr_set_zero(n2, 1);
  for (int i = 0; i < 3; ++i) {
    eval_surd(x[i], y[i], s, g[i]);
    mpfr_sqr(tmp, g[i], MPFR_RNDN);
    mpfr_add(n2, n2, tmp, MPFR_RNDN);
  }
  mpfr_sqrt(n2, n2, MPFR_RNDN);
  glm::vec3 out;
  for (int i = 0; i < 3; ++i) {
    mpfr_div(tmp, g[i], n2, MPFR_RNDN);
    out[i] = mpfr_get_flt(tmp, MPFR_RNDN);
  }
  for (auto& c : g) mpfr_clear(c);
  mpfr_clears(n2, tmp, static_cast<mpfr_ptr>(nullptr));
  return out;
}

}  // namespace

ExactConeHit cone(const Ray& ray, const Cone& c) {
  ExactConeHit h;
  if (!is_valid(ray)) {
    h.status = kInvalid;
    return h;
  }
  if (is_degenerate(c)) return h;
  Problem p;
  long kp = 0, kd = 0;
  const float radii[2] = {c.r0, c.r1};
  mpz_class r[2];
  init_problem(ray, c.p0, c.p1, radii, 2, p, kp, kd, r);
  const mpz_class delta = r[1] - r[0];
  const Vec fx = cross(p.f, p.a), dx = cross(p.d, p.a);
  const mpz_class fxx = dot(fx, fx), fxd = dot(fx, dx), dxx = dot(dx, dx);
  const mpz_class rho0 = r[0] * p.s + delta * p.fa;
  p.qa = p.s * dxx - delta * delta * p.da * p.da;
  p.qb = p.s * fxd - rho0 * delta * p.da;
  p.qc = p.s * fxx - rho0 * rho0;
  p.disc = p.qb * p.qb - p.qa * p.qc;
  p.discq = p.disc;
  h.parallel = sgn(p.qa) == 0;
  {
    const mpz_class scale = p.qb * p.qb + abs(p.qa * p.qc);
    if (sgn(scale) != 0) {
      mpq_class g(p.disc, scale);
      g.canonicalize();
      h.gap = g.get_d();
    }
  }
  Root roots[4];
  bool candidate[4] = {false, false, false, false};
  if (!h.parallel) {
    if (sgn(p.disc) >= 0) {
      h.real_roots = true;
      h.tangent = sgn(p.disc) == 0;
      p.square = rational_sqrt(p.discq, p.root);
      // The smaller root first: σ = −1 when a > 0, +1 when a < 0.
      for (int i = 0; i < 2; ++i) {
        roots[i].side = true;
        roots[i].sigma = (i == 0 ? -1 : 1) * sgn(p.qa);
      }
      candidate[0] = true;
      candidate[1] = !h.tangent;
    }
  } else if (sgn(p.qb) != 0) {
    h.real_roots = true;
    roots[0].t = mpq_class(-p.qc) / mpq_class(2 * p.qb);
    candidate[0] = true;
  }
  const bool cap[2] = {c.caps && c.r0 > 0.0f, c.caps && c.r1 > 0.0f};
  if (sgn(p.da) != 0) {
    roots[2].t = mpq_class(-p.fa) / p.da;
    roots[3].t = mpq_class(p.s - p.fa) / p.da;
    candidate[2] = cap[0];
    candidate[3] = cap[1];
  }
  for (int k = 0; k < 4; ++k) {
    if (!candidate[k] || !in_segment(p, roots[k])) continue;
    bool rim = false;
    if (k < 2) {
      if (!on_side(p, roots[k], rim)) continue;
    } else {
      // |(F + t·d)×A|² against r²·|A|².
      const mpq_class& t = roots[k].t;
      const mpq_class radial = mpq_class(fxx) + 2 * t * fxd + t * t * dxx;
      const mpz_class rk2s = r[k - 2] * r[k - 2] * p.s;
      const int cr = cmp(radial, mpq_class(rk2s));
      if (cr > 0) continue;
      rim = cr == 0;
    }
    h.in[k] = true;
    h.on_rim = h.on_rim || rim;
    ++h.count;
  }
  if (h.count == 0) return h;
  const Surd surd{&p.discq, p.square, &p.root};
  for (int k = 0; k < 4; ++k) {
    if (!h.in[k]) continue;
    if (k < 2 && roots[k].side) {
      h.ts[k] = round_surd(scaled(mpq_class(mpq_class(-p.qb) / p.qa), kd - kp),
                           scaled(mpq_class(mpq_class(roots[k].sigma) / p.qa), kd - kp), surd);
    } else {
      h.ts[k] = round_nearest(scaled(roots[k].t, kd - kp));
    }
  }
  for (int k = 0; k < 4; ++k)
    if (h.in[k] && (h.sub < 0 || compare(p, roots[k], roots[h.sub]) < 0)) h.sub = k;
  h.status = kHit;
  h.t = h.ts[h.sub];
  const mpq_class sq(p.s);
  if (h.sub < 2) {
    // The gradient G0 + t·G1 with t = x + y·√Δ (y = 0 for a rational root).
    mpq_class x, y;
    if (roots[h.sub].side) {
      x = mpq_class(-p.qb) / p.qa;
      y = mpq_class(roots[h.sub].sigma) / p.qa;
    } else {
      x = roots[h.sub].t;
    }
    mpq_class gx[3], gy[3];
    bool zero = true;
    for (int i = 0; i < 3; ++i) {
      const mpz_class g0 = p.s * (p.s * p.f.x[i] - p.fa * p.a.x[i]) - delta * rho0 * p.a.x[i];
      const mpz_class g1 = p.s * (p.s * p.d.x[i] - p.da * p.a.x[i]) - delta * delta * p.da * p.a.x[i];
      gx[i] = g0 + x * g1;
      gy[i] = y * g1;
      if (p.square) {
        gx[i] += gy[i] * p.root;
        gy[i] = 0;
      }
      zero = zero && sgn(gx[i]) == 0 && sgn(gy[i]) == 0;
    }
    if (!zero) {
      h.ng = unit_surd_vector(gx, gy, p.discq);
    } else {
      // Apex: (b1 − δ·A/s)/√(1 + δ²/s) with the kernels' float b1, as (b1·s − δ·A)/√(s·(s + δ²)).
      float un[3], b1[3], b2[3];
      planar_detail::frame_d(double(c.p1.x) - c.p0.x, double(c.p1.y) - c.p0.y, double(c.p1.z) - c.p0.z, un, b1, b2);
      mpq_class ax[3], ay[3];
      for (int i = 0; i < 3; ++i) {
        ax[i] = exact(b1[i]) * p.s - mpq_class(delta * p.a.x[i]);
        ay[i] = 0;
      }
      h.ng = unit_surd_vector(ax, ay, sq);
    }
  } else {
    mpq_class s_root;
    const bool s_square = rational_sqrt(sq, s_root);
    const Surd axis_surd{&sq, s_square, &s_root};
    for (int i = 0; i < 3; ++i)
      h.ng[i] = round_surd(mpq_class(0), mpq_class(mpq_class((h.sub == 2 ? -1 : 1) * p.a.x[i]) / p.s), axis_surd);
  }
  return h;
}

}  // namespace isect::ref
