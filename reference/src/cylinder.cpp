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

#include <stdexcept>

#include "isect/reference.h"

namespace isect::ref {
namespace {

constexpr mpfr_prec_t kStartPrecision = 256;
constexpr mpfr_prec_t kMaxPrecision = mpfr_prec_t{1} << 20;

struct Vec {
  mpq_class x[3];
};

mpq_class dot(const Vec& a, const Vec& b) { return a.x[0] * b.x[0] + a.x[1] * b.x[1] + a.x[2] * b.x[2]; }

Vec cross(const Vec& a, const Vec& b) {
  Vec c;
  c.x[0] = a.x[1] * b.x[2] - a.x[2] * b.x[1];
  c.x[1] = a.x[2] * b.x[0] - a.x[0] * b.x[2];
  c.x[2] = a.x[0] * b.x[1] - a.x[1] * b.x[0];
  return c;
}

/// √q when the canonical rational q ≥ 0 is the square of a rational.
bool rational_sqrt(const mpq_class& q, mpq_class& root) {
  if (sgn(q) < 0) return false;
  if (mpz_perfect_square_p(q.get_num_mpz_t()) == 0 || mpz_perfect_square_p(q.get_den_mpz_t()) == 0) return false;
  mpz_class n, d;
  mpz_sqrt(n.get_mpz_t(), q.get_num_mpz_t());
  mpz_sqrt(d.get_mpz_t(), q.get_den_mpz_t());
  root = mpq_class(n, d);
  root.canonicalize();
  return true;
}

/// A number x + y·√s (s ≥ 0); `root` holds √s when `square`.
struct Surd {
  const mpq_class* s;
  bool square;
  const mpq_class* root;
};

/// RN(x + y·√s). Same signs (or x = 0): summed directly; opposite: (x² − y²·s)/(x − y·√s), the
/// numerator exact. At most 7 rounding units of 2^-prec either way, hence err_bits 4.
float round_surd(const mpq_class& x, const mpq_class& y, const Surd& s) {
  if (sgn(y) == 0) return round_nearest(x);
  if (s.square) return round_nearest(mpq_class(x + y * *s.root));
  for (mpfr_prec_t prec = kStartPrecision; prec <= kMaxPrecision; prec *= 2) {
    mpfr_t r, v, w;
    mpfr_inits2(prec, r, v, w, static_cast<mpfr_ptr>(nullptr));
    mpfr_set_q(r, s.s->get_mpq_t(), MPFR_RNDN);
    mpfr_sqrt(r, r, MPFR_RNDN);
    mpfr_set_q(v, y.get_mpq_t(), MPFR_RNDN);
    mpfr_mul(r, r, v, MPFR_RNDN);  // y·√s
    mpfr_set_q(v, x.get_mpq_t(), MPFR_RNDN);
    if (sgn(x) == 0 || sgn(x) == sgn(y)) {
      mpfr_add(v, v, r, MPFR_RNDN);
    } else {
      mpfr_sub(w, v, r, MPFR_RNDN);  // x − y·√s: both terms of one sign
      const mpq_class n = x * x - y * y * *s.s;
      mpfr_set_q(v, n.get_mpq_t(), MPFR_RNDN);
      mpfr_div(v, v, w, MPFR_RNDN);
    }
    const bool ok = mpfr_can_round(v, prec - 4, MPFR_RNDN, MPFR_RNDZ, 25) != 0;
    const float out = ok ? mpfr_get_flt(v, MPFR_RNDN) : 0.0f;
    mpfr_clears(r, v, w, static_cast<mpfr_ptr>(nullptr));
    if (ok) return out;
  }
  throw std::runtime_error("isect::ref::cylinder: rounding undecided at 2^20 bits");
}

/// sign(σ·√Δ − R) for Δ ≥ 0, σ = ±1, exactly.
int sign_sqrt_minus(int sigma, const mpq_class& disc, const mpq_class& r) {
  const mpq_class r2 = r * r;
  if (sigma > 0) {
    if (sgn(r) < 0) return 1;
    return cmp(disc, r2) > 0 ? 1 : (cmp(disc, r2) < 0 ? -1 : 0);
  }
  if (sgn(r) > 0) return -1;
  return cmp(r2, disc) > 0 ? 1 : (cmp(r2, disc) < 0 ? -1 : 0);
}

struct Problem {
  Vec f, d, a;          // F = o − p0, direction, A = p1 − p0
  mpq_class s;          // |A|²
  mpq_class fa, da;     // F·A, d·A
  mpq_class qa, qb, qc, disc;
  mpq_class root;       // √Δ when Δ is a rational square
  bool square = false;
  mpq_class r2s;        // r²·|A|²
  mpq_class tnear, tfar;
};

/// One piece's root: a side root (−b + σ√Δ)/a, or a rational.
struct Root {
  bool side = false;
  int sigma = 0;
  mpq_class t;
};

/// sign(root − T).
int compare(const Problem& p, const Root& x, const mpq_class& t) {
  if (!x.side) return cmp(x.t, t);
  return sign_sqrt_minus(x.sigma, p.disc, mpq_class(p.qa * t + p.qb));
}

/// sign(x − y) for two pieces' roots.
int compare(const Problem& p, const Root& x, const Root& y) {
  if (x.side && y.side) return x.sigma < y.sigma ? -1 : (x.sigma > y.sigma ? 1 : 0);
  if (!y.side) return compare(p, x, y.t);
  return -compare(p, y, x.t);
}

bool in_segment(const Problem& p, const Root& x) { return compare(p, x, p.tnear) >= 0 && compare(p, x, p.tfar) <= 0; }

/// 0 ≤ (F + t·d)·A ≤ |A|² for a side root; `rim` when an end holds with equality.
bool on_side(const Problem& p, const Root& x, bool& rim) {
  rim = false;
  if (sgn(p.da) == 0) {
    const int lo = sgn(p.fa), hi = cmp(p.fa, p.s);
    rim = lo == 0 || hi == 0;
    return lo >= 0 && hi <= 0;
  }
  // t at axial 0 and at axial |A|², ordered by the sign of d·A.
  const mpq_class t0 = -p.fa / p.da, t1 = (p.s - p.fa) / p.da;
  const mpq_class& lo = sgn(p.da) > 0 ? t0 : t1;
  const mpq_class& hi = sgn(p.da) > 0 ? t1 : t0;
  const int c0 = compare(p, x, lo), c1 = compare(p, x, hi);
  rim = c0 == 0 || c1 == 0;
  return c0 >= 0 && c1 <= 0;
}

void side_normal(const Problem& p, int sigma, const mpq_class& r, glm::vec3& n) {
  // n = (F⊥ + t·d⊥)/r with F⊥ = F − (fa/s)·A, d⊥ = d − (da/s)·A and t = −b/a + σ√Δ/a.
  const Surd surd{&p.disc, p.square, &p.root};
  for (int i = 0; i < 3; ++i) {
    const mpq_class fp = p.f.x[i] - p.fa / p.s * p.a.x[i];
    const mpq_class dp = p.d.x[i] - p.da / p.s * p.a.x[i];
    const mpq_class x = (fp - p.qb / p.qa * dp) / r;
    const mpq_class y = sigma * dp / (p.qa * r);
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
  for (int i = 0; i < 3; ++i) {
    p.f.x[i] = exact(ray.org[i]) - exact(c.p0[i]);
    p.d.x[i] = exact(canonical_dir(ray.dir[i]));
    p.a.x[i] = exact(c.p1[i]) - exact(c.p0[i]);
  }
  const mpq_class r = exact(c.radius);
  p.s = dot(p.a, p.a);
  p.fa = dot(p.f, p.a);
  p.da = dot(p.d, p.a);
  p.tnear = exact(ray.tnear);
  p.tfar = exact(ray.tfar);
  const Vec fx = cross(p.f, p.a), dx = cross(p.d, p.a);
  p.qa = dot(dx, dx);
  p.qb = dot(fx, dx);
  p.r2s = r * r * p.s;
  p.qc = dot(fx, fx) - p.r2s;
  p.disc = p.qb * p.qb - p.qa * p.qc;
  h.parallel = sgn(p.qa) == 0;
  Root roots[4];
  bool candidate[4] = {false, false, false, false};
  if (!h.parallel) {
    {
      mpq_class g = p.disc / (p.qa * p.r2s);
      mpfr_t x;
      mpfr_init2(x, 53);
      mpfr_set_q(x, g.get_mpq_t(), MPFR_RNDN);
      h.gap = mpfr_get_d(x, MPFR_RNDN);
      mpfr_clear(x);
    }
    if (sgn(p.disc) >= 0) {
      h.real_roots = true;
      h.tangent = sgn(p.disc) == 0;
      p.square = rational_sqrt(p.disc, p.root);
      for (int i = 0; i < 2; ++i) {
        roots[i].side = true;
        roots[i].sigma = i == 0 ? -1 : 1;
      }
      candidate[0] = true;
      candidate[1] = !h.tangent;
    }
  }
  if (c.caps && sgn(p.da) != 0) {
    roots[2].t = -p.fa / p.da;
    roots[3].t = (p.s - p.fa) / p.da;
    candidate[2] = candidate[3] = true;
  }
  for (int k = 0; k < 4; ++k) {
    if (!candidate[k] || !in_segment(p, roots[k])) continue;
    bool rim = false;
    if (k < 2) {
      if (!on_side(p, roots[k], rim)) continue;
    } else {
      Vec w;
      for (int i = 0; i < 3; ++i) w.x[i] = p.f.x[i] + roots[k].t * p.d.x[i];
      const Vec wx = cross(w, p.a);
      const int cr = cmp(dot(wx, wx), p.r2s);
      if (cr > 0) continue;
      rim = cr == 0;
    }
    h.in[k] = true;
    h.on_rim = h.on_rim || rim;
    ++h.count;
  }
  if (h.count == 0) return h;
  // Reported values of the hit pieces.
  mpq_class s_root;
  const bool s_square = rational_sqrt(p.s, s_root);
  const Surd axis_surd{&p.s, s_square, &s_root};
  for (int k = 0; k < 4; ++k) {
    if (!h.in[k]) continue;
    if (k < 2) {
      const Surd surd{&p.disc, p.square, &p.root};
      h.ts[k] = round_surd(mpq_class(-p.qb / p.qa), mpq_class(roots[k].sigma / p.qa), surd);
      side_normal(p, roots[k].sigma, r, h.ns[k]);
    } else {
      h.ts[k] = round_nearest(roots[k].t);
      // ∓A/|A| = ∓(A_i/|A|²)·√|A|².
      for (int i = 0; i < 3; ++i)
        h.ns[k][i] = round_surd(mpq_class(0), mpq_class((k == 2 ? -1 : 1) * p.a.x[i] / p.s), axis_surd);
    }
  }
  for (int k = 0; k < 4; ++k)
    if (h.in[k] && (h.sub < 0 || compare(p, roots[k], roots[h.sub]) < 0)) h.sub = k;
  h.status = kHit;
  h.t = h.ts[h.sub];
  h.ng = h.ns[h.sub];
  return h;
}

}  // namespace isect::ref
