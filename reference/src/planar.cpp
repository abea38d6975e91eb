// Exact reference for disks and planes (see isect/reference.h, docs/quadric.md "Exact reference for
// disks and planes").
//
// Every quantity of the decision is a rational of the float inputs: den = n·d, num = n·(c − o) or
// offset − n·o, t = num/den, and for a disk the squared distance |o + t·d − c|² of the hit point
// from the centre, compared with r². GMP rationals carry them exactly; t is rounded once. Only the
// unit normal n/|n| can be irrational: it is rounded exactly through rationals when |n|² is the
// square of a rational, and otherwise (no float and no float midpoint can then equal it) from
// MPFR at 256 bits or more, checked with mpfr_can_round against 25 bits, the precision doubled
// until the check passes.
#include <mpfr.h>

#include <stdexcept>

#include "isect/reference.h"

namespace isect::ref {
namespace {

constexpr mpfr_prec_t kStartPrecision = 256;
constexpr mpfr_prec_t kMaxPrecision = mpfr_prec_t{1} << 20;

bool perfect_square(const mpz_class& z) { return sgn(z) >= 0 && mpz_perfect_square_p(z.get_mpz_t()) != 0; }

/// RN(x / √s) for a rational s > 0 that is not a rational square and x ≠ 0. The computed value has a
/// relative error below 3 units of 2^-prec (one rounding each for s, √ and ÷), hence err_bits 3.
float irrational_component(const mpq_class& x, const mpq_class& s) {
  for (mpfr_prec_t prec = kStartPrecision; prec <= kMaxPrecision; prec *= 2) {
    mpfr_t r, q;
    mpfr_init2(r, prec);
    mpfr_init2(q, prec);
    mpfr_set_q(r, s.get_mpq_t(), MPFR_RNDN);
    mpfr_sqrt(r, r, MPFR_RNDN);
    mpfr_set_q(q, x.get_mpq_t(), MPFR_RNDN);
    mpfr_div(q, q, r, MPFR_RNDN);
    const bool ok = mpfr_can_round(q, prec - 3, MPFR_RNDN, MPFR_RNDZ, 25) != 0;
    const float out = ok ? mpfr_get_flt(q, MPFR_RNDN) : 0.0f;
    mpfr_clear(r);
    mpfr_clear(q);
    if (ok) return out;
  }
  throw std::runtime_error("isect::ref::unit_normal: rounding undecided at 2^20 bits");
}

ExactPlanarHit finish(const Ray& ray, const glm::vec3& n, const mpq_class& num, const mpq_class& den,
                      const Disk* disk) {
  ExactPlanarHit h;
  if (sgn(den) == 0) {
    h.parallel = true;
    return h;
  }
  mpq_class t = num / den;
  t.canonicalize();
  h.t_line = round_nearest(t);
  if (t < exact(ray.tnear) || t > exact(ray.tfar)) return h;
  if (disk != nullptr) {
    mpq_class w2 = 0;
    for (int i = 0; i < 3; ++i) {
      const mpq_class w = exact(ray.org[i]) + t * exact(canonical_dir(ray.dir[i])) - exact(disk->center[i]);
      w2 += w * w;
    }
    const mpq_class r2 = exact(disk->radius) * exact(disk->radius);
    const int c = cmp(w2, r2);
    if (c > 0) return h;
    h.on_rim = c == 0;
  }
  h.status = kHit;
  h.t = h.t_line;
  h.ng = unit_normal(n);
  h.sub = 0;
  return h;
}

mpq_class dot_dir(const glm::vec3& n, const Ray& ray) {
  mpq_class den = 0;
  for (int i = 0; i < 3; ++i) den += exact(n[i]) * exact(canonical_dir(ray.dir[i]));
  return den;
}

}  // namespace

glm::vec3 unit_normal(const glm::vec3& n) {
  mpq_class s = 0;
  for (int i = 0; i < 3; ++i) s += exact(n[i]) * exact(n[i]);
  s.canonicalize();
  glm::vec3 out(0.0f);
  if (perfect_square(s.get_num()) && perfect_square(s.get_den())) {
    mpz_class a, b;
    mpz_sqrt(a.get_mpz_t(), s.get_num_mpz_t());
    mpz_sqrt(b.get_mpz_t(), s.get_den_mpz_t());
    const mpq_class len(a, b);
    for (int i = 0; i < 3; ++i) out[i] = round_nearest(mpq_class(exact(n[i]) / len));
    return out;
  }
  for (int i = 0; i < 3; ++i) out[i] = n[i] == 0.0f ? n[i] : irrational_component(exact(n[i]), s);
  return out;
}

ExactPlanarHit disk(const Ray& ray, const Disk& d) {
  if (!is_valid(ray)) {
    ExactPlanarHit h;
    h.status = kInvalid;
    return h;
  }
  if (is_degenerate(d)) return ExactPlanarHit{};
  mpq_class num = 0;
  for (int i = 0; i < 3; ++i) num += exact(d.normal[i]) * (exact(d.center[i]) - exact(ray.org[i]));
  return finish(ray, d.normal, num, dot_dir(d.normal, ray), &d);
}

ExactPlanarHit plane(const Ray& ray, const Plane& p) {
  if (!is_valid(ray)) {
    ExactPlanarHit h;
    h.status = kInvalid;
    return h;
  }
  if (is_degenerate(p)) return ExactPlanarHit{};
  mpq_class num = exact(p.offset);
  for (int i = 0; i < 3; ++i) num -= exact(p.normal[i]) * exact(ray.org[i]);
  return finish(ray, p.normal, num, dot_dir(p.normal, ray), nullptr);
}

}  // namespace isect::ref
