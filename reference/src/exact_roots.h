// Internal helpers of the exact references whose primitives are met at the roots of a quadratic
// with rational coefficients (ellipsoid.cpp, quadric.cpp): a scoped MPFR number, the exact square
// root of a rational square, the exact sign of σ·√D − R, and a correctly rounded irrational root.
#pragma once

#include <gmpxx.h>
#include <mpfr.h>

#include <stdexcept>
#include <string>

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

inline constexpr mpfr_prec_t kStartPrecision = 256;
inline constexpr mpfr_prec_t kMaxPrecision = mpfr_prec_t{1} << 20;

/// The root (−B + σ√D)/A of A·t² + 2B·t + C (D = B² − A·C > 0, A ≠ 0, either sign) to prec bits
/// by the cancellation-free pair: q = −(B + sign(B)·√D), roots q/A and C/q. Relative error below
/// 6 units of 2^-prec (D, √, the sum, C and the quotient rounded once each).
inline void root_big(const mpq_class& a, const mpq_class& b, const mpq_class& c, const mpq_class& d, int sigma, mpfr_ptr t,
                     mpfr_prec_t prec) {
  Big sq(prec), q(prec), cc(prec);
  mpfr_set_q(sq.get(), d.get_mpq_t(), MPFR_RNDN);
  mpfr_sqrt(sq.get(), sq.get(), MPFR_RNDN);
  const bool b_nonneg = sgn(b) >= 0;
  // B ≥ 0: q = −(B + √D), q/A is the σ = −1 root, C/q the σ = +1 one.  B < 0: q = √D − B, q/A is σ = +1.
  if (b_nonneg) {
    mpfr_add_q(q.get(), sq.get(), b.get_mpq_t(), MPFR_RNDN);
    mpfr_neg(q.get(), q.get(), MPFR_RNDN);
  } else {
    mpfr_sub_q(q.get(), sq.get(), b.get_mpq_t(), MPFR_RNDN);
  }
  const bool direct = b_nonneg ? sigma < 0 : sigma > 0;
  if (direct) {
    mpfr_div_q(t, q.get(), a.get_mpq_t(), MPFR_RNDN);
  } else {
    mpfr_set_q(cc.get(), c.get_mpq_t(), MPFR_RNDN);
    mpfr_div(t, cc.get(), q.get(), MPFR_RNDN);
  }
}

/// RN of the root root_big() describes, and the root itself in t at the precision that decided it
/// (from kStartPrecision, doubled until mpfr_can_round decides 25 bits). Throws
/// std::runtime_error naming `who` if 2^20 bits do not decide (an irrational root never needs it).
inline float rounded_root(const mpq_class& a, const mpq_class& b, const mpq_class& c, const mpq_class& d, int sigma, Big& t,
                          const char* who) {
  for (mpfr_prec_t prec = kStartPrecision; prec <= kMaxPrecision; prec *= 2) {
    mpfr_set_prec(t.get(), prec);
    root_big(a, b, c, d, sigma, t.get(), prec);
    if (mpfr_can_round(t.get(), prec - 3, MPFR_RNDN, MPFR_RNDZ, 25) != 0) return mpfr_get_flt(t.get(), MPFR_RNDN);
  }
  throw std::runtime_error(std::string(who) + ": root rounding undecided at 2^20 bits");
}

}  // namespace isect::ref::roots
