// Exact reference for spheres (see isect/reference.h, docs/quadric.md "Accuracy").
//
// Representation as for triangles (triangle.cpp): the positions (org, centre) and the radius are
// integers at one scale 2^ep, the direction components integers at 2^ed (ep, ed the lowest set
// bits among those floats). With F = O − C, the quadratic |F + t'·Dv|² = Rr² has the integer
// coefficients
//   A = Dv·Dv (scale 2^2ed), B = F·Dv (2^(ep+ed)), C = F·F − Rr² (2^2ep), D = B² − A·C (2^(2ep+2ed)),
// and the roots of the ray's t are t = (−B ± √D)/A · 2^(ep−ed). Every decision is a sign of an
// integer expression in A, B, D and the bounds: t ≥ T·2^eT ⇔ ±√D ≥ B + A·T·2^(eT+ed−ep) (times A·2^(ed−ep) > 0),
// and ±√D ≥ R is decided by the sign of R and, where needed, by D against R² — no root is taken.
//
// Reported values: when D is a perfect square (D = 0 tangent, C = 0 origin on the surface, and
// the many dyadic cases where the roots are rational) the roots and normals are rationals and are
// rounded exactly. Otherwise √D is irrational, so no root and no non-zero normal component is a
// float or a float midpoint, and MPFR evaluates them with formulas free of cancellation at
// p = 256 bits, checked with mpfr_can_round against 25 bits (no 25-bit number in the error
// interval: the nearest float, normal or subnormal, is then determined); p is doubled until the
// check passes.
#include "isect/reference.h"

#include <mpfr.h>

#include <algorithm>
#include <bit>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>

namespace isect::ref {
namespace {

constexpr mpfr_prec_t kStartPrecision = 256;
constexpr mpfr_prec_t kMaxPrecision = mpfr_prec_t{1} << 20;

/// Exponent of the lowest set bit of f: |f| = odd · 2^result. INT_MAX for ±0.
int low_bit_exponent(float f) {
  std::uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  bits &= 0x7fffffffu;
  if (bits == 0) return INT_MAX;
  const int biased = static_cast<int>(bits >> 23);
  std::uint32_t m = bits & 0x7fffffu;
  int k = -149;
  if (biased != 0) {
    m |= 0x800000u;
    k = biased - 150;
  }
  return k + std::countr_zero(m);
}

int min_low_bit(const float* f, int n) {
  int e = INT_MAX;
  for (int i = 0; i < n; ++i) e = std::min(e, low_bit_exponent(f[i]));
  return e == INT_MAX ? 0 : e;
}

/// f / 2^e as an integer, exact when e ≤ low_bit_exponent(f) (see triangle.cpp).
void set_scaled(mpz_class& z, float f, int e) { mpz_set_d(z.get_mpz_t(), std::ldexp(static_cast<double>(f), -e)); }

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

/// z as an MPFR number, exactly (precision from its size).
void set_exact(Big& b, const mpz_class& z) {
  const auto bits = static_cast<mpfr_prec_t>(std::max<std::size_t>(mpz_sizeinbase(z.get_mpz_t(), 2), 2));
  mpfr_set_prec(b.get(), bits);
  mpfr_set_z(b.get(), z.get_mpz_t(), MPFR_RNDN);
}

/// The sphere problem in integers, reused per thread (GMP allocation would dominate otherwise).
struct Problem {
  mpz_class o[3], c[3], d[3], f[3], rr;
  mpz_class a, b, cc, disc, root;  // root = √disc when disc is a perfect square
  mpz_class tnear, tfar;
  int ep = 0, ed = 0, en = 0, ef = 0;
  bool square = false;
  mpz_class scratch, scratch2, rhs;
};

Problem& problem() {
  thread_local Problem p;
  return p;
}

/// sign(σ·√D − R) for D ≥ 0, σ = ±1, exactly.
int sign_sqrt_minus(int sigma, const mpz_class& disc, const mpz_class& r, mpz_class& tmp) {
  if (sigma > 0) {
    if (sgn(r) < 0) return 1;
    mpz_mul(tmp.get_mpz_t(), r.get_mpz_t(), r.get_mpz_t());  // R ≥ 0: √D − R has the sign of D − R²
    return mpz_cmp(disc.get_mpz_t(), tmp.get_mpz_t()) > 0 ? 1 : (mpz_cmp(disc.get_mpz_t(), tmp.get_mpz_t()) < 0 ? -1 : 0);
  }
  if (sgn(r) > 0) return -1;
  mpz_mul(tmp.get_mpz_t(), r.get_mpz_t(), r.get_mpz_t());  // R ≤ 0: −√D − R = |R| − √D has the sign of R² − D
  const int c = mpz_cmp(tmp.get_mpz_t(), disc.get_mpz_t());
  return c > 0 ? 1 : (c < 0 ? -1 : 0);
}

/// sign(root_σ − T·2^eT), root_σ = (−B + σ√D)/A · 2^(ep−ed).
int compare_root(Problem& p, int sigma, const mpz_class& t, long et) {
  const long k = et + p.ed - p.ep;
  // ±√D ≥ B + A·T·2^k, both sides times 2^(−k) when k < 0 (√D then times 2^(−k): D times 4^(−k)).
  mpz_mul(p.rhs.get_mpz_t(), p.a.get_mpz_t(), t.get_mpz_t());
  if (k >= 0) {
    mpz_mul_2exp(p.rhs.get_mpz_t(), p.rhs.get_mpz_t(), static_cast<mp_bitcnt_t>(k));
    mpz_add(p.rhs.get_mpz_t(), p.rhs.get_mpz_t(), p.b.get_mpz_t());
    return sign_sqrt_minus(sigma, p.disc, p.rhs, p.scratch);
  }
  mpz_mul_2exp(p.scratch2.get_mpz_t(), p.b.get_mpz_t(), static_cast<mp_bitcnt_t>(-k));
  mpz_add(p.rhs.get_mpz_t(), p.rhs.get_mpz_t(), p.scratch2.get_mpz_t());
  mpz_mul_2exp(p.scratch2.get_mpz_t(), p.disc.get_mpz_t(), static_cast<mp_bitcnt_t>(-2 * k));
  return sign_sqrt_minus(sigma, p.scratch2, p.rhs, p.scratch);
}

bool root_in_range(Problem& p, int sigma) {
  return compare_root(p, sigma, p.tnear, p.en) >= 0 && compare_root(p, sigma, p.tfar, p.ef) <= 0;
}

/// RN of the rational num/den · 2^e (den ≠ 0).
float round_rational(const mpz_class& num, const mpz_class& den, long e) {
  mpq_class q(num, den);
  q.canonicalize();
  if (e >= 0) mpq_mul_2exp(q.get_mpq_t(), q.get_mpq_t(), static_cast<mp_bitcnt_t>(e));
  else mpq_div_2exp(q.get_mpq_t(), q.get_mpq_t(), static_cast<mp_bitcnt_t>(-e));
  return round_nearest(q);
}

/// The roots and normals when D is a perfect square: every value is rational.
void report_rational(Problem& p, ExactSphereHit& h) {
  const long et = static_cast<long>(p.ep) - p.ed;
  mpz_class num, den;
  mpz_mul(den.get_mpz_t(), p.a.get_mpz_t(), p.rr.get_mpz_t());
  for (int s = 0; s < 2; ++s) {
    const int sigma = s == 0 ? -1 : 1;
    // t = (−B + σ√D)/A · 2^(ep−ed)
    num = -p.b;
    if (sigma > 0) num += p.root;
    else num -= p.root;
    (s == 0 ? h.t0 : h.t1) = round_rational(num, p.a, et);
    glm::vec3& n = s == 0 ? h.n0 : h.n1;
    for (int i = 0; i < 3; ++i) {
      // n_i = (F_i·A − Dv_i·B + σ·Dv_i·√D) / (A·Rr)
      num = p.f[i] * p.a - p.d[i] * p.b;
      if (sigma > 0) num += p.d[i] * p.root;
      else num -= p.d[i] * p.root;
      n[i] = round_rational(num, den, 0);
    }
  }
}

/// Evaluates at precision prec and stores the float if the rounding is certain.
/// err_bits: the computed x has a relative error below 2^(−prec + err_bits).
bool certain(mpfr_ptr x, mpfr_prec_t prec, int err_bits, float& out) {
  if (!mpfr_can_round(x, static_cast<mpfr_exp_t>(prec - err_bits), MPFR_RNDN, MPFR_RNDZ, 25)) return false;
  out = mpfr_get_flt(x, MPFR_RNDN);
  return true;
}

/// One root, σ = −1 (t0) or +1 (t1), from the cancellation-free pair q = −(B + sign(B)·√D):
/// q/A is the root whose sign matches −sign(B) (the larger one in magnitude), C/q the other.
/// Relative error below 4·2^−prec (√, one add, one division: at most 3.02 units), hence err_bits 3.
bool root_at(Problem& p, int sigma, mpfr_prec_t prec, float& out) {
  Big sq(prec), q(prec), t(prec), exact(64);
  set_exact(exact, p.disc);
  mpfr_sqrt(sq.get(), exact.get(), MPFR_RNDN);
  const bool b_nonneg = sgn(p.b) >= 0;
  // B ≥ 0: q = −(B + √D) < 0, t0 = q/A, t1 = C/q.  B < 0: q = √D − B > 0, t1 = q/A, t0 = C/q.
  if (b_nonneg) {
    mpfr_add_z(q.get(), sq.get(), p.b.get_mpz_t(), MPFR_RNDN);
    mpfr_neg(q.get(), q.get(), MPFR_RNDN);
  } else {
    mpfr_sub_z(q.get(), sq.get(), p.b.get_mpz_t(), MPFR_RNDN);
  }
  const bool direct = b_nonneg ? sigma < 0 : sigma > 0;
  if (direct) {
    mpfr_div_z(t.get(), q.get(), p.a.get_mpz_t(), MPFR_RNDN);
  } else {
    set_exact(exact, p.cc);
    mpfr_div(t.get(), exact.get(), q.get(), MPFR_RNDN);
  }
  mpfr_mul_2si(t.get(), t.get(), static_cast<long>(p.ep) - p.ed, MPFR_RNDN);  // exact
  return certain(t.get(), prec, 3, out);
}

/// One normal component n_i = (X + Y·√D)/(A·Rr), X = F_i·A − Dv_i·B, Y = σ·Dv_i ≠ 0, D not a square.
/// Same signs: summed directly; opposite: as (X² − Y²·D)/((X − Y·√D)·A·Rr), the numerator exact.
/// At most 6 rounding units either way, hence err_bits 4 (with margin: 2^4 > 6.1).
bool normal_at(Problem& p, const mpz_class& x, const mpz_class& y, mpfr_prec_t prec, float& out) {
  Big sq(prec), s(prec), den(prec), exact(64);
  set_exact(exact, p.disc);
  mpfr_sqrt(sq.get(), exact.get(), MPFR_RNDN);
  mpz_class ar = p.a * p.rr;
  if (sgn(x) == 0 || sgn(x) == sgn(y)) {
    mpfr_mul_z(s.get(), sq.get(), y.get_mpz_t(), MPFR_RNDN);
    mpfr_add_z(s.get(), s.get(), x.get_mpz_t(), MPFR_RNDN);
    mpfr_div_z(s.get(), s.get(), ar.get_mpz_t(), MPFR_RNDN);
  } else {
    mpfr_mul_z(den.get(), sq.get(), y.get_mpz_t(), MPFR_RNDN);
    mpfr_z_sub(den.get(), x.get_mpz_t(), den.get(), MPFR_RNDN);  // X − Y√D, no cancellation
    mpfr_mul_z(den.get(), den.get(), ar.get_mpz_t(), MPFR_RNDN);
    const mpz_class n = x * x - y * y * p.disc;
    set_exact(exact, n);
    mpfr_div(s.get(), exact.get(), den.get(), MPFR_RNDN);
  }
  return certain(s.get(), prec, 4, out);
}

void report_irrational(Problem& p, ExactSphereHit& h) {
  for (int s = 0; s < 2; ++s) {
    const int sigma = s == 0 ? -1 : 1;
    float& t = s == 0 ? h.t0 : h.t1;
    glm::vec3& n = s == 0 ? h.n0 : h.n1;
    mpfr_prec_t prec = kStartPrecision;
    while (!root_at(p, sigma, prec, t)) {
      prec *= 2;
      if (prec > kMaxPrecision) throw std::runtime_error("isect::ref::sphere: root rounding undecided at 2^20 bits");
    }
    for (int i = 0; i < 3; ++i) {
      const mpz_class x = p.f[i] * p.a - p.d[i] * p.b;
      if (sgn(p.d[i]) == 0) {
        mpz_class den = p.a * p.rr;
        n[i] = round_rational(x, den, 0);
        continue;
      }
      const mpz_class y = sigma > 0 ? mpz_class(p.d[i]) : mpz_class(-p.d[i]);
      prec = kStartPrecision;
      while (!normal_at(p, x, y, prec, n[i])) {
        prec *= 2;
        if (prec > kMaxPrecision) throw std::runtime_error("isect::ref::sphere: normal rounding undecided at 2^20 bits");
      }
    }
  }
}

double gap_of(const Problem& p) {
  mpq_class g(p.disc, p.a * p.rr * p.rr);
  g.canonicalize();
  Big x(53);
  mpfr_set_q(x.get(), g.get_mpq_t(), MPFR_RNDN);
  return mpfr_get_d(x.get(), MPFR_RNDN);
}

}  // namespace

ExactSphereHit sphere(const Ray& ray, const Sphere& s) {
  ExactSphereHit h;
  if (!is_valid(ray)) {
    h.status = kInvalid;
    return h;
  }
  if (is_degenerate(s)) return h;
  const float dir[3] = {canonical_dir(ray.dir.x), canonical_dir(ray.dir.y), canonical_dir(ray.dir.z)};
  if (dir[0] == 0.0f && dir[1] == 0.0f && dir[2] == 0.0f) return h;  // a = 0: no quadratic
  Problem& p = problem();
  const float pos[7] = {ray.org.x, ray.org.y, ray.org.z, s.center.x, s.center.y, s.center.z, s.radius};
  p.ep = min_low_bit(pos, 7);
  p.ed = min_low_bit(dir, 3);
  p.en = min_low_bit(&ray.tnear, 1);
  p.ef = min_low_bit(&ray.tfar, 1);
  for (int i = 0; i < 3; ++i) {
    set_scaled(p.o[i], ray.org[i], p.ep);
    set_scaled(p.c[i], s.center[i], p.ep);
    set_scaled(p.d[i], dir[i], p.ed);
    mpz_sub(p.f[i].get_mpz_t(), p.o[i].get_mpz_t(), p.c[i].get_mpz_t());
  }
  set_scaled(p.rr, s.radius, p.ep);
  set_scaled(p.tnear, ray.tnear, p.en);
  set_scaled(p.tfar, ray.tfar, p.ef);
  mpz_set_ui(p.a.get_mpz_t(), 0);
  mpz_set_ui(p.b.get_mpz_t(), 0);
  mpz_mul(p.cc.get_mpz_t(), p.rr.get_mpz_t(), p.rr.get_mpz_t());
  mpz_neg(p.cc.get_mpz_t(), p.cc.get_mpz_t());
  for (int i = 0; i < 3; ++i) {
    mpz_addmul(p.a.get_mpz_t(), p.d[i].get_mpz_t(), p.d[i].get_mpz_t());
    mpz_addmul(p.b.get_mpz_t(), p.f[i].get_mpz_t(), p.d[i].get_mpz_t());
    mpz_addmul(p.cc.get_mpz_t(), p.f[i].get_mpz_t(), p.f[i].get_mpz_t());
  }
  mpz_mul(p.disc.get_mpz_t(), p.b.get_mpz_t(), p.b.get_mpz_t());
  mpz_submul(p.disc.get_mpz_t(), p.a.get_mpz_t(), p.cc.get_mpz_t());
  h.gap = gap_of(p);
  if (sgn(p.disc) < 0) return h;
  h.real_roots = true;
  h.tangent = sgn(p.disc) == 0;
  p.square = mpz_perfect_square_p(p.disc.get_mpz_t()) != 0;
  if (p.square) {
    mpz_sqrt(p.root.get_mpz_t(), p.disc.get_mpz_t());
    report_rational(p, h);
  } else {
    report_irrational(p, h);
  }
  h.in0 = root_in_range(p, -1);
  h.in1 = !h.tangent && root_in_range(p, 1);
  h.count = static_cast<int>(h.in0) + static_cast<int>(h.in1);
  if (h.count == 0) return h;
  h.status = kHit;
  h.sub = h.in0 ? 0 : 1;
  h.t = h.in0 ? h.t0 : h.t1;
  h.ng = h.in0 ? h.n0 : h.n1;
  return h;
}

}  // namespace isect::ref
