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

#include <algorithm>
#include <climits>
#include <stdexcept>

#include "isect/reference.h"

namespace isect::ref {
namespace {

constexpr mpfr_prec_t kStartPrecision = 256;
constexpr mpfr_prec_t kMaxPrecision = mpfr_prec_t{1} << 20;

/// An integer vector (the scaled inputs, their cross products).
struct Vec {
  mpz_class x[3];
};

mpz_class dot(const Vec& a, const Vec& b) { return a.x[0] * b.x[0] + a.x[1] * b.x[1] + a.x[2] * b.x[2]; }

Vec cross(const Vec& a, const Vec& b) {
  Vec c;
  c.x[0] = a.x[1] * b.x[2] - a.x[2] * b.x[1];
  c.x[1] = a.x[2] * b.x[0] - a.x[0] * b.x[2];
  c.x[2] = a.x[0] * b.x[1] - a.x[1] * b.x[0];
  return c;
}

/// The smallest k with f·2^k an integer for every finite f of the list (0 for a list of zeros).
long dyadic_exponent(const float* f, int n) {
  long k = LONG_MIN;
  for (int i = 0; i < n; ++i) {
    if (f[i] == 0.0f) continue;
    const mpq_class q = exact(f[i]);
    k = std::max(k, static_cast<long>(mpz_sizeinbase(q.get_den_mpz_t(), 2)) - 1);  // den = 2^j
  }
  return k == LONG_MIN ? 0 : k;
}

/// q·2^k exactly.
mpq_class scaled(const mpq_class& q, long k) {
  mpq_class out;
  if (k >= 0) mpq_mul_2exp(out.get_mpq_t(), q.get_mpq_t(), static_cast<mp_bitcnt_t>(k));
  else mpq_div_2exp(out.get_mpq_t(), q.get_mpq_t(), static_cast<mp_bitcnt_t>(-k));
  return out;
}
mpq_class scaled(float f, long k) { return scaled(exact(f), k); }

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
  Vec f, d, a;          // F = o − p0, direction, A = p1 − p0 (scaled to integers)
  mpz_class s;          // |A|²
  mpz_class fa, da;     // F·A, d·A
  mpz_class qa, qb, qc, disc;
  mpz_class r2s;        // r²·|A|²
  mpq_class discq;      // Δ as a rational (for the surds)
  mpq_class root;       // √Δ when Δ is a square
  bool square = false;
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
  return sign_sqrt_minus(x.sigma, p.discq, mpq_class(p.qa * t + p.qb));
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
  const mpq_class t0 = mpq_class(-p.fa) / p.da, t1 = mpq_class(p.s - p.fa) / p.da;
  const mpq_class& lo = sgn(p.da) > 0 ? t0 : t1;
  const mpq_class& hi = sgn(p.da) > 0 ? t1 : t0;
  const int c0 = compare(p, x, lo), c1 = compare(p, x, hi);
  rim = c0 == 0 || c1 == 0;
  return c0 >= 0 && c1 <= 0;
}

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
  // Positions times 2^kp and the direction times 2^kd are integers (every float is a dyadic
  // rational), so the products below run on integers without GCDs; the problem's parameter is then
  // t' = t·2^(kp − kd), and the reported roots are scaled back exactly.
  const float pos[10] = {ray.org.x, ray.org.y, ray.org.z, c.p0.x, c.p0.y, c.p0.z, c.p1.x, c.p1.y, c.p1.z, c.radius};
  const float dir[3] = {canonical_dir(ray.dir.x), canonical_dir(ray.dir.y), canonical_dir(ray.dir.z)};
  const long kp = dyadic_exponent(pos, 10), kd = dyadic_exponent(dir, 3);
  Problem p;
  for (int i = 0; i < 3; ++i) {
    p.f.x[i] = scaled(ray.org[i], kp).get_num() - scaled(c.p0[i], kp).get_num();
    p.d.x[i] = scaled(dir[i], kd).get_num();
    p.a.x[i] = scaled(c.p1[i], kp).get_num() - scaled(c.p0[i], kp).get_num();
  }
  const mpz_class r = scaled(c.radius, kp).get_num();
  p.s = dot(p.a, p.a);
  p.fa = dot(p.f, p.a);
  p.da = dot(p.d, p.a);
  p.tnear = scaled(ray.tnear, kp - kd);
  p.tfar = scaled(ray.tfar, kp - kd);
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
