// Internal helpers of the exact references whose primitives are met at the roots of a quadratic
// with rational coefficients (ellipsoid.cpp, quadric.cpp): a scoped MPFR number, the exact square
// root of a rational square, and the exact sign of σ·√Δ − R.
#pragma once

#include <gmpxx.h>
#include <mpfr.h>

namespace isect::ref::roots {

/// An MPFR number of a given precision for the lifetime of a scope.
class Big {
 public:
  explicit Big(mpfr_prec_t p) { mpfr_init2(x_, p); }
  ~Big() { mpfr_clear(x_); }
  Big(const Big&) = delete;
  Big& operator=(const Big&) = delete;
  mpfr_ptr get() { return x_; }

 private:
  mpfr_t x_;
};

/// True, with root = √q, when q ≥ 0 is the square of a rational.
inline bool rational_square(const mpq_class& q, mpq_class& root) {
  if (sgn(q) < 0) return false;
  if (mpz_perfect_square_p(q.get_num_mpz_t()) == 0 || mpz_perfect_square_p(q.get_den_mpz_t()) == 0) return false;
  mpz_class n, d;
  mpz_sqrt(n.get_mpz_t(), q.get_num_mpz_t());
  mpz_sqrt(d.get_mpz_t(), q.get_den_mpz_t());
  root = mpq_class(n, d);
  root.canonicalize();
  return true;
}

/// sign(σ·√D − R) for D ≥ 0, σ = ±1, exactly.
inline int sign_sqrt_minus(int sigma, const mpq_class& disc, const mpq_class& r) {
  const mpq_class r2 = r * r;
  if (sigma > 0) {
    if (sgn(r) < 0) return 1;
    return cmp(disc, r2) > 0 ? 1 : cmp(disc, r2) < 0 ? -1 : 0;
  }
  if (sgn(r) > 0) return -1;
  return cmp(r2, disc) > 0 ? 1 : cmp(r2, disc) < 0 ? -1 : 0;
}

}  // namespace isect::ref::roots
