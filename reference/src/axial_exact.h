// Shared by the exact references of the shapes around an axis (reference/src/cylinder.cpp,
// reference/src/cone.cpp): integer vectors of the scaled inputs, the scaling to integers, and
// numbers x + y·√s (exact signs by squaring, correct rounding through MPFR).
#pragma once

#include <mpfr.h>

#include <algorithm>
#include <climits>
#include <stdexcept>

#include "isect/reference.h"

namespace isect::ref::axial {

constexpr mpfr_prec_t kStartPrecision = 256;
constexpr mpfr_prec_t kMaxPrecision = mpfr_prec_t{1} << 20;

/// An integer vector (the scaled inputs, their cross products).
struct Vec {
  mpz_class x[3];
};

inline mpz_class dot(const Vec& a, const Vec& b) { return a.x[0] * b.x[0] + a.x[1] * b.x[1] + a.x[2] * b.x[2]; }

inline Vec cross(const Vec& a, const Vec& b) {
  Vec c;
  c.x[0] = a.x[1] * b.x[2] - a.x[2] * b.x[1];
  c.x[1] = a.x[2] * b.x[0] - a.x[0] * b.x[2];
  c.x[2] = a.x[0] * b.x[1] - a.x[1] * b.x[0];
  return c;
}

/// The smallest k with f·2^k an integer for every finite f of the list (0 for a list of zeros).
inline long dyadic_exponent(const float* f, int n) {
  long k = LONG_MIN;
  for (int i = 0; i < n; ++i) {
    if (f[i] == 0.0f) continue;
    const mpq_class q = exact(f[i]);
    k = std::max(k, static_cast<long>(mpz_sizeinbase(q.get_den_mpz_t(), 2)) - 1);  // den = 2^j
  }
  return k == LONG_MIN ? 0 : k;
}

/// q·2^k exactly.
inline mpq_class scaled(const mpq_class& q, long k) {
  mpq_class out;
  if (k >= 0) mpq_mul_2exp(out.get_mpq_t(), q.get_mpq_t(), static_cast<mp_bitcnt_t>(k));
  else mpq_div_2exp(out.get_mpq_t(), q.get_mpq_t(), static_cast<mp_bitcnt_t>(-k));
  return out;
}
inline mpq_class scaled(float f, long k) { return scaled(exact(f), k); }

/// √q when the canonical rational q ≥ 0 is the square of a rational.
inline bool rational_sqrt(const mpq_class& q, mpq_class& root) {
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
inline float round_surd(const mpq_class& x, const mpq_class& y, const Surd& s) {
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
  throw std::runtime_error("isect::ref: rounding undecided at 2^20 bits");
}

/// sign(σ·√Δ − R) for Δ ≥ 0, σ = ±1, exactly.
inline int sign_sqrt_minus(int sigma, const mpq_class& disc, const mpq_class& r) {
  const mpq_class r2 = r * r;
  if (sigma > 0) {
    if (sgn(r) < 0) return 1;
    return cmp(disc, r2) > 0 ? 1 : (cmp(disc, r2) < 0 ? -1 : 0);
  }
  if (sgn(r) > 0) return -1;
  return cmp(r2, disc) > 0 ? 1 : (cmp(r2, disc) < 0 ? -1 : 0);
}


/// The side's quadratic a·t² + 2b·t + c (integers) of a ray against a shape around the axis A.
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

/// Fills p's vectors, |A|², F·A, d·A and the segment from the ray and the axis p0 → p1. Positions
/// (with the n lengths `lengths`) times 2^kp and the direction times 2^kd are integers (every float
/// is a dyadic rational), so the products run on integers without GCDs; the problem's parameter is
/// then t' = t·2^(kp − kd), and the reported roots are scaled back exactly. `scaled_lengths` gets
/// the lengths times 2^kp (integers).
inline void init_problem(const Ray& ray, glm::vec3 p0, glm::vec3 p1, const float* lengths, int n, Problem& p, long& kp,
                         long& kd, mpz_class* scaled_lengths) {
  float pos[12] = {ray.org.x, ray.org.y, ray.org.z, p0.x, p0.y, p0.z, p1.x, p1.y, p1.z};
  for (int i = 0; i < n && i < 3; ++i) pos[9 + i] = lengths[i];
  const float dir[3] = {canonical_dir(ray.dir.x), canonical_dir(ray.dir.y), canonical_dir(ray.dir.z)};
  kp = dyadic_exponent(pos, 9 + n);
  kd = dyadic_exponent(dir, 3);
  for (int i = 0; i < 3; ++i) {
    p.f.x[i] = scaled(ray.org[i], kp).get_num() - scaled(p0[i], kp).get_num();
    p.d.x[i] = scaled(dir[i], kd).get_num();
    p.a.x[i] = scaled(p1[i], kp).get_num() - scaled(p0[i], kp).get_num();
  }
  for (int i = 0; i < n; ++i) scaled_lengths[i] = scaled(lengths[i], kp).get_num();
  p.s = dot(p.a, p.a);
  p.fa = dot(p.f, p.a);
  p.da = dot(p.d, p.a);
  p.tnear = scaled(ray.tnear, kp - kd);
  p.tfar = scaled(ray.tfar, kp - kd);
}

/// One piece's root: a side root (−b + σ√Δ)/a, or a rational.
struct Root {
  bool side = false;
  int sigma = 0;
  mpq_class t;
};

/// sign(root − T) (a side root needs a ≠ 0; a < 0 reverses the sign of σ√Δ − (a·T + b)).
inline int compare(const Problem& p, const Root& x, const mpq_class& t) {
  if (!x.side) return cmp(x.t, t);
  return sign_sqrt_minus(x.sigma, p.discq, mpq_class(p.qa * t + p.qb)) * sgn(p.qa);
}

/// sign(x − y) for two pieces' roots.
inline int compare(const Problem& p, const Root& x, const Root& y) {
  if (x.side && y.side) return (x.sigma < y.sigma ? -1 : (x.sigma > y.sigma ? 1 : 0)) * sgn(p.qa);
  if (!y.side) return compare(p, x, y.t);
  return -compare(p, y, x.t);
}

inline bool in_segment(const Problem& p, const Root& x) { return compare(p, x, p.tnear) >= 0 && compare(p, x, p.tfar) <= 0; }

/// 0 ≤ (F + t·d)·A ≤ |A|² for a side root; `rim` when an end holds with equality.
inline bool on_side(const Problem& p, const Root& x, bool& rim) {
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

}  // namespace isect::ref::axial
