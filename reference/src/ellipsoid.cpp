// Exact reference for ellipsoids (see isect/reference.h, docs/quadric.md "Exact reference for
// ellipsoids").
//
// The ellipsoid is the one primitives.h defines from its float values, with nothing rounded: the
// map M (row i = axes[i]/radii[i]) is a matrix of rationals, and so are the ray's line in the unit
// frame, g = M·(o − c) and h = M·d (the direction read as the kernels read it, canonical_dir), and
// the coefficients A = h·h, B = g·h, C = g·g − 1 and the discriminant D = B² − A·C. Every decision
// is a sign of a rational expression: D itself (D = 0 exactly is tangent), and for each root
// (−B ± √D)/A the comparisons with tnear and tfar, ±√D ≥ B + A·T decided from the sign of B + A·T
// and, where needed, D against (B + A·T)² — no root is taken. So the hit/miss decision, the
// tangency and the sub-index are exact; no tolerance is used anywhere.
//
// Reported values: when D is the square of a rational the roots are rational and are rounded
// exactly. Otherwise no root is a float or a float midpoint, and MPFR evaluates the
// cancellation-free pair q = −(B + sign(B)·√D), roots q/A and C/q, from 256 bits, checked with
// mpfr_can_round against 25 bits and the precision doubled until the check passes: t0 and t1 are
// correctly rounded. The normal Mᵀ·x/|Mᵀ·x| at the exact root (x = g + t·h, |x| = 1), computed as
// Mᵀ·g + t·Mᵀ·h from the exact rationals and the root of at least 256 bits that decided t's
// rounding, is evaluated at 320 bits and rounded to float: accurate far below half an ulp unless
// the two terms cancel by more than about 200 bits, but not certified as correctly rounded (a
// component within about 2^-200 relative of a float midpoint could round the other way).
#include <mpfr.h>

#include <stdexcept>

#include "exact_roots.h"
#include "isect/reference.h"

namespace isect::ref {
namespace {

using roots::Big;
using roots::rational_square;
using roots::sign_sqrt_minus;

using roots::kStartPrecision;
constexpr mpfr_prec_t kNormalPrecision = 320;

struct Problem {
  mpq_class g[3], h[3], a, b, c, d;
  mpq_class ng[3], nh[3];  ///< Mᵀ·g and Mᵀ·h: the gradient at g + t·h is ng + t·nh
};

/// sign(root_σ − T), root_σ = (−B + σ√D)/A, A > 0: root ≥ T ⇔ σ√D ≥ B + A·T.
int compare_root(const Problem& p, int sigma, float t) { return sign_sqrt_minus(sigma, p.d, p.b + p.a * exact(t)); }

/// Mᵀ·(g + t·h) = ng + t·nh, normalized, at kNormalPrecision from the root t (exact rational or MPFR).
glm::vec3 normal_at(const Problem& p, mpfr_ptr t) {
  const mpfr_prec_t prec = kNormalPrecision;
  Big n[3] = {Big(prec), Big(prec), Big(prec)};
  Big tmp(prec), len(prec);
  mpfr_set_zero(len.get(), 1);
  for (int j = 0; j < 3; ++j) {
    mpfr_mul_q(n[j].get(), t, p.nh[j].get_mpq_t(), MPFR_RNDN);
    mpfr_add_q(n[j].get(), n[j].get(), p.ng[j].get_mpq_t(), MPFR_RNDN);
    mpfr_sqr(tmp.get(), n[j].get(), MPFR_RNDN);
    mpfr_add(len.get(), len.get(), tmp.get(), MPFR_RNDN);
  }
  glm::vec3 out(0.0f, 0.0f, 1.0f);
  if (mpfr_zero_p(len.get())) return out;
  mpfr_sqrt(len.get(), len.get(), MPFR_RNDN);
  for (int j = 0; j < 3; ++j) {
    mpfr_div(tmp.get(), n[j].get(), len.get(), MPFR_RNDN);
    out[j] = mpfr_get_flt(tmp.get(), MPFR_RNDN);
  }
  return out;
}

double gap_of(const Problem& p) {
  mpq_class g = p.d / p.a;
  g.canonicalize();
  return g.get_d();
}

}  // namespace

ExactSphereHit ellipsoid(const Ray& ray, const Ellipsoid& e) {
  ExactSphereHit h;
  if (!is_valid(ray)) {
    h.status = kInvalid;
    return h;
  }
  if (is_degenerate(e)) return h;
  const float dir[3] = {canonical_dir(ray.dir.x), canonical_dir(ray.dir.y), canonical_dir(ray.dir.z)};
  if (dir[0] == 0.0f && dir[1] == 0.0f && dir[2] == 0.0f) return h;  // a = 0: no quadratic
  Problem p;
  mpq_class f[3];
  for (int j = 0; j < 3; ++j) f[j] = exact(ray.org[j]) - exact(e.center[j]);
  // Row by row: the dyadic dot products first, one division by the radius each.
  for (int i = 0; i < 3; ++i) {
    mpq_class gi = 0, hi = 0;
    for (int j = 0; j < 3; ++j) {
      const mpq_class a = exact(e.axes[i][j]);
      gi += a * f[j];
      hi += a * exact(dir[j]);
    }
    const mpq_class r = exact(e.radii[i]);
    p.g[i] = gi / r;
    p.h[i] = hi / r;
  }
  p.a = p.h[0] * p.h[0] + p.h[1] * p.h[1] + p.h[2] * p.h[2];
  p.b = p.g[0] * p.h[0] + p.g[1] * p.h[1] + p.g[2] * p.h[2];
  p.c = p.g[0] * p.g[0] + p.g[1] * p.g[1] + p.g[2] * p.g[2] - 1;
  p.d = p.b * p.b - p.a * p.c;
  if (sgn(p.a) == 0) return h;  // the axes span the space, so only a zero direction (handled above)
  h.gap = gap_of(p);
  if (sgn(p.d) < 0) return h;
  h.real_roots = true;
  h.tangent = sgn(p.d) == 0;
  for (int j = 0; j < 3; ++j) {
    p.ng[j] = 0;
    p.nh[j] = 0;
    for (int i = 0; i < 3; ++i) {
      const mpq_class m = exact(e.axes[i][j]) / exact(e.radii[i]);
      p.ng[j] += m * p.g[i];
      p.nh[j] += m * p.h[i];
    }
  }
  mpq_class root;
  if (rational_square(p.d, root)) {
    for (int s = 0; s < 2; ++s) {
      const mpq_class t = (-p.b + (s == 0 ? -root : root)) / p.a;
      (s == 0 ? h.t0 : h.t1) = round_nearest(t);
      Big tb(kNormalPrecision);
      mpfr_set_q(tb.get(), t.get_mpq_t(), MPFR_RNDN);
      (s == 0 ? h.n0 : h.n1) = normal_at(p, tb.get());
    }
  } else {
    for (int s = 0; s < 2; ++s) {
      const int sigma = s == 0 ? -1 : 1;
      Big tb(kStartPrecision);
      (s == 0 ? h.t0 : h.t1) = roots::rounded_root(p.a, p.b, p.c, p.d, sigma, tb, "isect::ref::ellipsoid");
      (s == 0 ? h.n0 : h.n1) = normal_at(p, tb.get());
    }
  }
  auto in_range = [&](int sigma) { return compare_root(p, sigma, ray.tnear) >= 0 && compare_root(p, sigma, ray.tfar) <= 0; };
  h.in0 = in_range(-1);
  h.in1 = !h.tangent && in_range(1);
  h.count = static_cast<int>(h.in0) + static_cast<int>(h.in1);
  if (h.count == 0) return h;
  h.status = kHit;
  h.sub = h.in0 ? 0 : 1;
  h.t = h.in0 ? h.t0 : h.t1;
  h.ng = h.in0 ? h.n0 : h.n1;
  return h;
}

}  // namespace isect::ref
