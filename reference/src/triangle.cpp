// Exact reference for triangles and quads (see isect/reference.h, docs/reference.md).
//
// Möller–Trumbore's formulas (T. Möller, B. Trumbore, "Fast, Minimum Storage Ray/Triangle
// Intersection", JGT 2(1), 1997) are Cramer's rule for o + t·d = v0 + u·e1 + v·e2, so evaluated on
// exact numbers they give the exact t, u, v:
//   e1 = v1 − v0, e2 = v2 − v0, s = o − v0, p = d × e2, q = s × e1,
//   det = e1·p (= −d·ng), t = e2·q / det, u = s·p / det, v = d·q / det.
// Representation: the positions (org and vertices) are integers at one scale 2^ep and the direction
// components integers at a scale 2^ed, each the lowest set bit among its floats, so typical inputs
// give integers of a few dozen bits instead of the 2^-149 fixed point that always works. Then
// e1, e2, s are integers at 2^ep, det, s·p and d·q at 2^(2ep+ed), e2·q at 2^(3ep), and
// t = (e2·q / det)·2^(ep−ed). Every decision is a sign or a comparison of such integers (after
// flipping signs so det > 0); the one division per reported value happens only after the hit is
// certain.
#include "isect/reference.h"

#include <mpfr.h>

#include <bit>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>

namespace isect::ref {
namespace {

/// Exponent of the lowest set bit of f: |f| = odd · 2^result. INT_MAX for ±0.
int low_bit_exponent(float f) {
  std::uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  bits &= 0x7fffffffu;
  if (bits == 0) return INT_MAX;
  const int biased = static_cast<int>(bits >> 23);
  std::uint32_t m = bits & 0x7fffffu;
  int k = -149;  // subnormal: m · 2^-149
  if (biased != 0) {
    m |= 0x800000u;
    k = biased - 150;
  }
  return k + std::countr_zero(m);
}

/// f / 2^e as an integer; exact when e ≤ low_bit_exponent(f): the double f·2^-e has f's significand
/// and a magnitude below 2^(128+149), so ldexp and mpz_set_d lose nothing.
void set_scaled(mpz_class& z, float f, int e) { mpz_set_d(z.get_mpz_t(), std::ldexp(static_cast<double>(f), -e)); }

using V3 = mpz_class[3];

void sub(V3& r, const V3& a, const V3& b) {
  for (int i = 0; i < 3; ++i) mpz_sub(r[i].get_mpz_t(), a[i].get_mpz_t(), b[i].get_mpz_t());
}

/// r = a × b (r must not alias a or b); mpz_submul needs no temporary.
void cross(V3& r, const V3& a, const V3& b) {
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    mpz_mul(r[i].get_mpz_t(), a[j].get_mpz_t(), b[k].get_mpz_t());
    mpz_submul(r[i].get_mpz_t(), a[k].get_mpz_t(), b[j].get_mpz_t());
  }
}

void dot(mpz_class& r, const V3& a, const V3& b) {
  mpz_mul(r.get_mpz_t(), a[0].get_mpz_t(), b[0].get_mpz_t());
  mpz_addmul(r.get_mpz_t(), a[1].get_mpz_t(), b[1].get_mpz_t());
  mpz_addmul(r.get_mpz_t(), a[2].get_mpz_t(), b[2].get_mpz_t());
}

/// sign(a·2^ea − b·2^eb), exact.
int compare_scaled(const mpz_class& a, long ea, const mpz_class& b, long eb) {
  const int sa = sgn(a), sb = sgn(b);
  if (sa != sb) return sa < sb ? -1 : 1;
  if (sa == 0) return 0;
  thread_local mpz_class shifted;
  if (ea >= eb) {
    mpz_mul_2exp(shifted.get_mpz_t(), a.get_mpz_t(), static_cast<mp_bitcnt_t>(ea - eb));
    return mpz_cmp(shifted.get_mpz_t(), b.get_mpz_t());
  }
  mpz_mul_2exp(shifted.get_mpz_t(), b.get_mpz_t(), static_cast<mp_bitcnt_t>(eb - ea));
  return mpz_cmp(a.get_mpz_t(), shifted.get_mpz_t());
}

/// One MPFR number kept per thread (init and clear cost more than the rounding itself).
struct MpfrScratch {
  mpfr_t x;
  MpfrScratch() { mpfr_init2(x, 80); }
  ~MpfrScratch() { mpfr_clear(x); }
  MpfrScratch(const MpfrScratch&) = delete;
  MpfrScratch& operator=(const MpfrScratch&) = delete;
};

/// RN((n / d)·2^e), ties to even, d > 0 (d = nullptr means 1).
/// The integer quotient is taken with 66 to 67 bits and its last bit set when the remainder is not
/// zero (round to odd): a value rounded to odd with at least two bits more than the target rounds
/// to nearest exactly like the true value, for float's normal and subnormal range alike. The
/// quotient times 2^(e−k) is exact in MPFR (80 bits, exponent range far wider than float's), and
/// mpfr_get_flt rounds once.
float round_scaled(const mpz_class& n, const mpz_class* d, long e) {
  const int s = sgn(n);
  if (s == 0) return 0.0f;
  thread_local mpz_class num, den, q, r;
  thread_local MpfrScratch f;
  mpz_abs(num.get_mpz_t(), n.get_mpz_t());
  if (d) den = *d;
  else den = 1;
  const long k = 66 - (static_cast<long>(mpz_sizeinbase(num.get_mpz_t(), 2)) -
                       static_cast<long>(mpz_sizeinbase(den.get_mpz_t(), 2)));
  if (k >= 0) mpz_mul_2exp(num.get_mpz_t(), num.get_mpz_t(), static_cast<mp_bitcnt_t>(k));
  else mpz_mul_2exp(den.get_mpz_t(), den.get_mpz_t(), static_cast<mp_bitcnt_t>(-k));
  mpz_tdiv_qr(q.get_mpz_t(), r.get_mpz_t(), num.get_mpz_t(), den.get_mpz_t());
  if (sgn(r) != 0) mpz_setbit(q.get_mpz_t(), 0);
  mpfr_set_z(f.x, q.get_mpz_t(), MPFR_RNDN);  // exact: q < 2^67
  mpfr_mul_2si(f.x, f.x, e - k, MPFR_RNDN);   // exact: a power of two
  if (s < 0) mpfr_neg(f.x, f.x, MPFR_RNDN);
  return mpfr_get_flt(f.x, MPFR_RNDN);
}

/// The ray and up to four vertices as integers (positions at 2^ep, direction at 2^ed), and the
/// ray bounds as integer · 2^exponent.
struct Exact {
  V3 o, d, vert[4];
  mpz_class tnear, tfar;
  int ep = 0, ed = 0, en = 0, ef = 0;
  bool zero_dir = false;
};

int min_low_bit(const float* f, int n) {
  int e = INT_MAX;
  for (int i = 0; i < n; ++i) e = std::min(e, low_bit_exponent(f[i]));
  return e == INT_MAX ? 0 : e;  // all zero: any scale is exact
}

void load(Exact& x, const Ray& r, const glm::vec3* verts, int n) {
  float pos[15];
  for (int a = 0; a < 3; ++a) pos[a] = r.org[a];
  for (int i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) pos[3 + 3 * i + a] = verts[i][a];
  const float dir[3] = {canonical_dir(r.dir.x), canonical_dir(r.dir.y), canonical_dir(r.dir.z)};
  x.zero_dir = dir[0] == 0.0f && dir[1] == 0.0f && dir[2] == 0.0f;
  x.ep = min_low_bit(pos, 3 + 3 * n);
  x.ed = min_low_bit(dir, 3);
  x.en = min_low_bit(&r.tnear, 1);
  x.ef = min_low_bit(&r.tfar, 1);
  for (int a = 0; a < 3; ++a) {
    set_scaled(x.o[a], r.org[a], x.ep);
    set_scaled(x.d[a], dir[a], x.ed);
    for (int i = 0; i < n; ++i) set_scaled(x.vert[i][a], verts[i][a], x.ep);
  }
  set_scaled(x.tnear, r.tnear, x.en);
  set_scaled(x.tfar, r.tfar, x.ef);
}

/// One triangle's exact hit, signs normalized so det > 0: t = tn/det·2^(ep−ed), u = un/det,
/// v = vn/det, 1 − u − v = wn/det.
struct Half {
  V3 e1, e2, s, p, q;
  mpz_class det, tn, un, vn, wn, scratch;
};

/// The Möller test on exact integers, cheapest rejections first: det = 0, then t outside
/// [tnear, tfar], then a negative barycentric. No division.
bool hit_half(const Exact& x, const V3& a, const V3& b, const V3& c, Half& h) {
  sub(h.e1, b, a);
  sub(h.e2, c, a);
  cross(h.p, x.d, h.e2);
  dot(h.det, h.e1, h.p);
  const int sign = sgn(h.det);
  if (sign == 0) return false;
  sub(h.s, x.o, a);
  cross(h.q, h.s, h.e1);
  dot(h.tn, h.e2, h.q);
  if (sign < 0) {
    mpz_neg(h.det.get_mpz_t(), h.det.get_mpz_t());
    mpz_neg(h.tn.get_mpz_t(), h.tn.get_mpz_t());
  }
  // tnear ≤ tn/det·2^(ep−ed) ⇔ tnear·det ≤ tn·2^(ep−ed), det > 0.
  const long et = static_cast<long>(x.ep) - x.ed;
  mpz_mul(h.scratch.get_mpz_t(), x.tnear.get_mpz_t(), h.det.get_mpz_t());
  if (compare_scaled(h.tn, et, h.scratch, x.en) < 0) return false;
  mpz_mul(h.scratch.get_mpz_t(), x.tfar.get_mpz_t(), h.det.get_mpz_t());
  if (compare_scaled(h.tn, et, h.scratch, x.ef) > 0) return false;
  dot(h.un, h.s, h.p);
  if (sign < 0) mpz_neg(h.un.get_mpz_t(), h.un.get_mpz_t());
  if (sgn(h.un) < 0) return false;
  dot(h.vn, x.d, h.q);
  if (sign < 0) mpz_neg(h.vn.get_mpz_t(), h.vn.get_mpz_t());
  if (sgn(h.vn) < 0) return false;
  mpz_sub(h.wn.get_mpz_t(), h.det.get_mpz_t(), h.un.get_mpz_t());
  mpz_sub(h.wn.get_mpz_t(), h.wn.get_mpz_t(), h.vn.get_mpz_t());
  return sgn(h.wn) >= 0;
}

/// The reported fields of a hit on h; half 1 of a quad reports (1 − u', 1 − v') = (v'+w', u'+w')/det.
ExactTriHit report(const Exact& x, Half& h, int half) {
  ExactTriHit r;
  r.status = kHit;
  r.half = half;
  r.t = round_scaled(h.tn, &h.det, static_cast<long>(x.ep) - x.ed);
  if (half == 1) {
    mpz_add(h.scratch.get_mpz_t(), h.vn.get_mpz_t(), h.wn.get_mpz_t());
    r.u = round_scaled(h.scratch, &h.det, 0);
    mpz_add(h.scratch.get_mpz_t(), h.un.get_mpz_t(), h.wn.get_mpz_t());
    r.v = round_scaled(h.scratch, &h.det, 0);
  } else {
    r.u = round_scaled(h.un, &h.det, 0);
    r.v = round_scaled(h.vn, &h.det, 0);
  }
  const int zeros = (sgn(h.un) == 0) + (sgn(h.vn) == 0) + (sgn(h.wn) == 0);
  r.on_edge = zeros >= 1;
  r.on_vertex = zeros >= 2;
  V3& ng = h.p;  // p is no longer needed
  cross(ng, h.e1, h.e2);
  for (int a = 0; a < 3; ++a) r.ng[a] = round_scaled(ng[a], nullptr, 2L * x.ep);
  return r;
}

struct Scratch {
  Exact x;
  Half h[2];
};

Scratch& scratch() {
  // Per thread and reused: GMP allocation would otherwise dominate the cost of a call.
  thread_local Scratch s;
  return s;
}

}  // namespace

ExactTriHit triangle(const Ray& ray, const Triangle& tri) {
  ExactTriHit r;
  if (!is_valid(ray)) {
    r.status = kInvalid;
    return r;
  }
  if (is_degenerate(tri)) return r;
  Scratch& s = scratch();
  const glm::vec3 verts[3] = {tri.v0, tri.v1, tri.v2};
  load(s.x, ray, verts, 3);
  if (s.x.zero_dir) return r;  // det = 0
  if (!hit_half(s.x, s.x.vert[0], s.x.vert[1], s.x.vert[2], s.h[0])) return r;
  r = report(s.x, s.h[0], 0);
  r.half = -1;
  return r;
}

ExactTriHit quad(const Ray& ray, const Quad& q) {
  ExactTriHit r;
  if (!is_valid(ray)) {
    r.status = kInvalid;
    return r;
  }
  if (is_degenerate(q)) return r;
  Scratch& s = scratch();
  const glm::vec3 verts[4] = {q.v0, q.v1, q.v2, q.v3};
  load(s.x, ray, verts, 4);
  if (s.x.zero_dir) return r;
  const V3* v = s.x.vert;
  // Half 0 = (v0, v1, v3), half 1 = (v2, v3, v1), as quad_half() splits it.
  const bool hit0 = !is_collinear(quad_half(q, 0)) && hit_half(s.x, v[0], v[1], v[3], s.h[0]);
  const bool hit1 = !is_collinear(quad_half(q, 1)) && hit_half(s.x, v[2], v[3], v[1], s.h[1]);
  if (!hit0 && !hit1) return r;
  int half = hit0 ? 0 : 1;
  if (hit0 && hit1) {
    // Both t share the scale 2^(ep−ed): t1 < t0 ⇔ tn1·det0 < tn0·det1 (dets > 0). Ties stay on half 0.
    thread_local mpz_class l, rr;
    mpz_mul(l.get_mpz_t(), s.h[1].tn.get_mpz_t(), s.h[0].det.get_mpz_t());
    mpz_mul(rr.get_mpz_t(), s.h[0].tn.get_mpz_t(), s.h[1].det.get_mpz_t());
    if (mpz_cmp(l.get_mpz_t(), rr.get_mpz_t()) < 0) half = 1;
  }
  return report(s.x, s.h[half], half);
}

int orient3d(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d) {
  const glm::vec3 pts[4] = {a, b, c, d};
  float f[12];
  for (int i = 0; i < 4; ++i) {
    if (!all_finite(pts[i])) throw std::invalid_argument("isect::ref::orient3d: non-finite coordinate");
    for (int k = 0; k < 3; ++k) f[3 * i + k] = pts[i][k];
  }
  const int e = min_low_bit(f, 12);
  thread_local V3 p[4], ba, ca, da, n;
  thread_local mpz_class det;
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 3; ++k) set_scaled(p[i][k], pts[i][k], e);
  sub(ba, p[1], p[0]);
  sub(ca, p[2], p[0]);
  sub(da, p[3], p[0]);
  cross(n, ca, da);
  dot(det, ba, n);
  return sgn(det);
}

}  // namespace isect::ref
