// Exact reference for cylinders (see isect/reference.h, docs/quadric.md "Exact reference for
// cylinders").
//
// Every input float is an exact rational; F = o − p0, A = p1 − p0 and the cross products F×A, d×A
// are exact, and so are the side's quadratic a·t² + 2b·t + c (times |A|², which changes no root),
// its discriminant Δ = b² − a·c, the axial coordinate (F + t·d)·A and the caps' roots and squared
// radii. A side root (−b + σ√Δ)/a is compared with a rational T through the sign of
// σ√Δ − (a·T + b), decided by the sign of the right side and, where needed, Δ against its square:
// no root is ever taken for a decision. Reported values are of the form x + y·√s with rationals
// x, y, s: rational (rounded exactly) when y = 0 or s is a rational square, otherwise irrational,
// so no float and no float midpoint equals them, and MPFR evaluates them at 256 bits or more in a
// form without cancellation (the conjugate (x² − y²·s)/(x − y·√s) when x and y·√s have opposite
// signs), checked with mpfr_can_round against 25 bits, the precision doubled until it passes.
#include <mpfr.h>

#include "axial_exact.h"
#include "isect/reference.h"

namespace isect::ref {
namespace {

using namespace axial;

void side_normal(const Problem& p, int sigma, const mpz_class& r, glm::vec3& n) {
  // n = (F⊥ + t·d⊥)/r with F⊥ = F − (fa/s)·A, d⊥ = d − (da/s)·A and t = −b/a + σ√Δ/a.
  const Surd surd{&p.discq, p.square, &p.root};
  const mpq_class fa_s = mpq_class(p.fa) / p.s, da_s = mpq_class(p.da) / p.s, b_a = mpq_class(p.qb) / p.qa;
  const mpq_class inv_r = mpq_class(1) / r, y_scale = mpq_class(sigma) / mpz_class(p.qa * r);
  for (int i = 0; i < 3; ++i) {
    const mpq_class fp = p.f.x[i] - fa_s * p.a.x[i];
    const mpq_class dp = p.d.x[i] - da_s * p.a.x[i];
    const mpq_class x = (fp - b_a * dp) * inv_r;
    const mpq_class y = y_scale * dp;
    n[i] = round_surd(x, y, surd);
  }
}

}  // namespace

ExactCylinderHit cylinder(const Ray& ray, const Cylinder& c) {
  ExactCylinderHit h;
  if (!is_valid(ray)) {
    h.status = kInvalid;
    return h;
  }
  if (is_degenerate(c)) return h;
  Problem p;
  long kp = 0, kd = 0;
  mpz_class r;
  init_problem(ray, c.p0, c.p1, &c.radius, 1, p, kp, kd, &r);
  const Vec fx = cross(p.f, p.a), dx = cross(p.d, p.a);
  p.qa = dot(dx, dx);
  p.qb = dot(fx, dx);
  p.r2s = r * r * p.s;
  p.qc = dot(fx, fx) - p.r2s;
  p.disc = p.qb * p.qb - p.qa * p.qc;
  p.discq = p.disc;
  h.parallel = sgn(p.qa) == 0;
  Root roots[4];
  bool candidate[4] = {false, false, false, false};
  if (!h.parallel) {
    {
      mpq_class g(p.disc, mpz_class(p.qa * p.r2s));
      g.canonicalize();
      mpfr_t x;
      mpfr_init2(x, 53);
      mpfr_set_q(x, g.get_mpq_t(), MPFR_RNDN);
      h.gap = mpfr_get_d(x, MPFR_RNDN);
      mpfr_clear(x);
    }
    if (sgn(p.disc) >= 0) {
      h.real_roots = true;
      h.tangent = sgn(p.disc) == 0;
      p.square = rational_sqrt(p.discq, p.root);
      for (int i = 0; i < 2; ++i) {
        roots[i].side = true;
        roots[i].sigma = i == 0 ? -1 : 1;
      }
      candidate[0] = true;
      candidate[1] = !h.tangent;
    }
  }
  if (c.caps && sgn(p.da) != 0) {
    roots[2].t = mpq_class(-p.fa) / p.da;
    roots[3].t = mpq_class(p.s - p.fa) / p.da;
    candidate[2] = candidate[3] = true;
  }
  for (int k = 0; k < 4; ++k) {
    if (!candidate[k] || !in_segment(p, roots[k])) continue;
    bool rim = false;
    if (k < 2) {
      if (!on_side(p, roots[k], rim)) continue;
    } else {
      // |(F + t·d)×A|² = |F×A|² + 2t·(F×A)·(d×A) + t²·|d×A|² = (c + r²|A|²) + 2t·b + t²·a.
      const mpq_class& t = roots[k].t;
      const mpq_class radial = mpq_class(p.qc + p.r2s) + 2 * t * p.qb + t * t * p.qa;
      const int cr = cmp(radial, p.r2s);
      if (cr > 0) continue;
      rim = cr == 0;
    }
    h.in[k] = true;
    h.on_rim = h.on_rim || rim;
    ++h.count;
  }
  if (h.count == 0) return h;
  // Reported roots of the hit pieces.
  for (int k = 0; k < 4; ++k) {
    if (!h.in[k]) continue;
    if (k < 2) {
      const Surd surd{&p.discq, p.square, &p.root};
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
  // The normal of the reported piece only (the campaign compares no other).
  if (h.sub < 2) {
    side_normal(p, roots[h.sub].sigma, r, h.ng);
  } else {
    // ∓A/|A| = ∓(A_i/|A|²)·√|A|².
    const mpq_class sq(p.s);
    mpq_class s_root;
    const bool s_square = rational_sqrt(sq, s_root);
    const Surd axis_surd{&sq, s_square, &s_root};
    for (int i = 0; i < 3; ++i)
      h.ng[i] = round_surd(mpq_class(0), mpq_class(mpq_class((h.sub == 2 ? -1 : 1) * p.a.x[i]) / p.s), axis_surd);
  }
  return h;
}

}  // namespace isect::ref
