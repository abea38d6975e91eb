// Tests of the exact sphere reference (isect/reference.h: sphere). Hand-built cases derive their
// answers in the comments; randomized cases (fixed seeds, printed with the case in hex floats on
// failure) compare with an independent evaluation written differently: the quadratic a·t² + 2b'·t + c
// in mpq (ref::exact of every float), its roots from the textbook formula in MPFR at 4096 bits, and,
// on benign rays, a long-double computation.
#include "isect/reference.h"

#include <gtest/gtest.h>
#include <mpfr.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

#include "isect/raygen_sphere.h"

namespace isect {
namespace {

using ref::ExactSphereHit;

constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

Ray make_ray(glm::vec3 o, glm::vec3 d, float tnear = 0.0f, float tfar = kMaxFloat) {
  Ray r;
  r.org = o;
  r.dir = d;
  r.tnear = tnear;
  r.tfar = tfar;
  return r;
}

std::string hex(float f) {
  char b[40];
  std::snprintf(b, sizeof b, "%a", static_cast<double>(f));
  return b;
}
std::string hex(const glm::vec3& v) { return "(" + hex(v.x) + "," + hex(v.y) + "," + hex(v.z) + ")"; }
std::string describe(const Ray& r, const Sphere& s) {
  return "ray org " + hex(r.org) + " dir " + hex(r.dir) + " [" + hex(r.tnear) + "," + hex(r.tfar) + "] sphere " +
         hex(s.center) + " r " + hex(s.radius);
}

const Sphere kUnit{{0.0f, 0.0f, 0.0f}, 1.0f};

TEST(ReferenceSphere, ThroughTheCentre) {
  // (0,0,−3) + t(0,0,1): |p|² = (t − 3)² = 1 at t = 2 and 4; normals (0,0,∓1).
  const ExactSphereHit h = ref::sphere(make_ray({0, 0, -3}, {0, 0, 1}), kUnit);
  EXPECT_EQ(h.status, kHit);
  EXPECT_TRUE(h.real_roots);
  EXPECT_FALSE(h.tangent);
  EXPECT_EQ(h.count, 2);
  EXPECT_EQ(h.t0, 2.0f);
  EXPECT_EQ(h.t1, 4.0f);
  EXPECT_EQ(h.sub, 0);
  EXPECT_EQ(h.t, 2.0f);
  EXPECT_EQ(h.ng, glm::vec3(0, 0, -1));
  EXPECT_EQ(h.n1, glm::vec3(0, 0, 1));
  EXPECT_EQ(h.gap, 1.0);  // through the centre: h = 0
}

TEST(ReferenceSphere, DirectionLengthDoesNotMatter) {
  // dir (0,0,4): roots in t are 2/4 and 4/4.
  const ExactSphereHit h = ref::sphere(make_ray({0, 0, -3}, {0, 0, 4}), kUnit);
  EXPECT_EQ(h.t0, 0.5f);
  EXPECT_EQ(h.t1, 1.0f);
  EXPECT_EQ(h.ng, glm::vec3(0, 0, -1));
}

TEST(ReferenceSphere, TangentExactly) {
  // P = (1,2,2) is on the sphere of radius 3 and d = (2,−1,0) ⟂ P, so org = P − 4d = (−7,6,2)
  // touches it at t = 4 only: Δ' = 0, normal P/3.
  const Sphere s{{0, 0, 0}, 3.0f};
  const ExactSphereHit h = ref::sphere(make_ray({-7, 6, 2}, {2, -1, 0}), s);
  EXPECT_EQ(h.status, kHit);
  EXPECT_TRUE(h.tangent);
  EXPECT_EQ(h.count, 1);
  EXPECT_EQ(h.sub, 0);
  EXPECT_EQ(h.t0, 4.0f);
  EXPECT_EQ(h.t1, 4.0f);
  EXPECT_EQ(h.gap, 0.0);
  EXPECT_EQ(h.ng, glm::vec3(1.0f / 3.0f, 2.0f / 3.0f, 2.0f / 3.0f));
  // The line moved one ulp along +z (along P's z, perpendicular to d): it passes outside, a miss.
  Ray out = make_ray({-7, 6, 2}, {2, -1, 0});
  out.org.z = std::nextafter(2.0f, 3.0f);
  const ExactSphereHit m = ref::sphere(out, s);
  EXPECT_EQ(m.status, kMiss);
  EXPECT_FALSE(m.real_roots);
  EXPECT_LT(m.gap, 0.0);
  // One ulp inward: two roots a hair apart around 4.
  out.org.z = std::nextafter(2.0f, 1.0f);
  const ExactSphereHit in = ref::sphere(out, s);
  EXPECT_EQ(in.status, kHit);
  EXPECT_FALSE(in.tangent);
  EXPECT_EQ(in.count, 2);
  EXPECT_LT(in.t0, in.t1);
  EXPECT_GT(in.gap, 0.0);
  EXPECT_LE(std::fabs(in.t0 - 4.0f), 0.01f);
}

TEST(ReferenceSphere, TangentAlongAnAxis) {
  // x = 1, y = 0: touches the unit sphere at (1,0,0), t = 3.
  const ExactSphereHit h = ref::sphere(make_ray({1, 0, -3}, {0, 0, 1}), kUnit);
  EXPECT_TRUE(h.tangent);
  EXPECT_EQ(h.t, 3.0f);
  EXPECT_EQ(h.ng, glm::vec3(1, 0, 0));
  const ExactSphereHit m = ref::sphere(make_ray({std::nextafter(1.0f, 2.0f), 0, -3}, {0, 0, 1}), kUnit);
  EXPECT_EQ(m.status, kMiss);
}

TEST(ReferenceSphere, OriginOnTheSurface) {
  // Leaving the surface outward: roots −2 and 0, the root 0 = tnear is reported (sub 1).
  const ExactSphereHit out = ref::sphere(make_ray({0, 0, -1}, {0, 0, -1}), kUnit);
  EXPECT_EQ(out.status, kHit);
  EXPECT_EQ(out.t0, -2.0f);
  EXPECT_EQ(out.t1, 0.0f);
  EXPECT_EQ(out.sub, 1);
  EXPECT_EQ(out.t, 0.0f);
  EXPECT_EQ(out.ng, glm::vec3(0, 0, -1));
  EXPECT_EQ(out.count, 1);
  // Going in: roots 0 and 2, both in range, 0 reported (sub 0).
  const ExactSphereHit in = ref::sphere(make_ray({0, 0, -1}, {0, 0, 1}), kUnit);
  EXPECT_EQ(in.sub, 0);
  EXPECT_EQ(in.t, 0.0f);
  EXPECT_EQ(in.t1, 2.0f);
  EXPECT_EQ(in.count, 2);
  // Starting just after the surface point: only the far root.
  const ExactSphereHit later = ref::sphere(make_ray({0, 0, -1}, {0, 0, 1}, 0x1p-149f), kUnit);
  EXPECT_EQ(later.sub, 1);
  EXPECT_EQ(later.t, 2.0f);
  // On a non-axis surface point with an irrational second root: (3,4,0)/5·… use the 3-4-5 sphere.
  const Sphere s{{0, 0, 0}, 5.0f};
  const ExactSphereHit h = ref::sphere(make_ray({3, 4, 0}, {1, 1, 1}), s);
  // a = 3, b' = 7, c = 0: roots 0 and −14/3; leaving outward, the root 0 is t1.
  EXPECT_EQ(h.t1, 0.0f);
  EXPECT_EQ(h.t0, -14.0f / 3.0f);
  EXPECT_EQ(h.t, 0.0f);
  EXPECT_EQ(h.ng, glm::vec3(0.6f, 0.8f, 0.0f));
}

TEST(ReferenceSphere, Inside) {
  // From the centre: roots −1 and 1, the exiting root is reported with the outward normal.
  const ExactSphereHit h = ref::sphere(make_ray({0, 0, 0}, {1, 0, 0}), kUnit);
  EXPECT_EQ(h.status, kHit);
  EXPECT_EQ(h.t0, -1.0f);
  EXPECT_EQ(h.t1, 1.0f);
  EXPECT_EQ(h.sub, 1);
  EXPECT_EQ(h.ng, glm::vec3(1, 0, 0));
  EXPECT_EQ(h.n0, glm::vec3(-1, 0, 0));
}

TEST(ReferenceSphere, Behind) {
  const ExactSphereHit h = ref::sphere(make_ray({0, 0, 3}, {0, 0, 1}), kUnit);
  EXPECT_EQ(h.status, kMiss);
  EXPECT_TRUE(h.real_roots);
  EXPECT_EQ(h.count, 0);
  EXPECT_EQ(h.sub, -1);
  EXPECT_EQ(h.t0, -4.0f);
  EXPECT_EQ(h.t1, -2.0f);
}

TEST(ReferenceSphere, BoundsExactlyAtARoot) {
  const glm::vec3 o{0, 0, -3}, d{0, 0, 1};
  EXPECT_EQ(ref::sphere(make_ray(o, d, 2.0f), kUnit).sub, 0);
  const ExactSphereHit after = ref::sphere(make_ray(o, d, std::nextafter(2.0f, 3.0f)), kUnit);
  EXPECT_EQ(after.sub, 1);
  EXPECT_EQ(after.t, 4.0f);
  EXPECT_EQ(after.count, 1);
  const ExactSphereHit upto = ref::sphere(make_ray(o, d, 0.0f, 2.0f), kUnit);
  EXPECT_EQ(upto.status, kHit);
  EXPECT_EQ(upto.count, 1);
  EXPECT_EQ(ref::sphere(make_ray(o, d, 0.0f, std::nextafter(2.0f, 0.0f)), kUnit).status, kMiss);
  const ExactSphereHit point = ref::sphere(make_ray(o, d, 4.0f, 4.0f), kUnit);
  EXPECT_EQ(point.status, kHit);
  EXPECT_EQ(point.sub, 1);
  EXPECT_EQ(ref::sphere(make_ray(o, d, 3.0f, 3.0f), kUnit).status, kMiss);  // between the roots
  // Tangent root exactly at tnear = tfar.
  EXPECT_EQ(ref::sphere(make_ray({1, 0, -3}, d, 3.0f, 3.0f), kUnit).status, kHit);
  EXPECT_EQ(ref::sphere(make_ray({1, 0, -3}, d, std::nextafter(3.0f, 4.0f)), kUnit).status, kMiss);
  // Irrational roots 3 ± √0.75: bounds one ulp either side of the rounded root decide exactly.
  const ExactSphereHit h = ref::sphere(make_ray({0.5f, 0, -3}, d), kUnit);
  ASSERT_EQ(h.count, 2);
  const float t0 = h.t0;
  const bool t0_above = static_cast<double>(t0) > 3.0 - std::sqrt(0.75);  // double decides: the gap is ~1e-8 relative
  EXPECT_EQ(ref::sphere(make_ray({0.5f, 0, -3}, d, t0), kUnit).sub, t0_above ? 1 : 0);
  EXPECT_EQ(ref::sphere(make_ray({0.5f, 0, -3}, d, 0.0f, t0), kUnit).status, t0_above ? kHit : kMiss);
}

TEST(ReferenceSphere, InvalidRays) {
  const Ray good = make_ray({0, 0, -3}, {0, 0, 1});
  for (int k = 0; k < 8; ++k) {
    Ray r = good;
    switch (k) {
      case 0: r.org.x = kNan; break;
      case 1: r.dir.y = kInf; break;
      case 2: r.dir.z = -kInf; break;
      case 3: r.tfar = kInf; break;
      case 4: r.tnear = kNan; break;
      case 5: r.tnear = 3.0f, r.tfar = 2.0f; break;
      case 6: r.tnear = -kInf; break;
      default: r.org.z = kInf; break;
    }
    const ExactSphereHit h = ref::sphere(r, kUnit);
    EXPECT_EQ(h.status, kInvalid) << k;
    EXPECT_FALSE(h.real_roots) << k;
    EXPECT_EQ(h.t, 0.0f) << k;
  }
}

TEST(ReferenceSphere, DegenerateSpheresAndDirectionsMiss) {
  const Ray r = make_ray({0, 0, -3}, {0, 0, 1});
  for (const Sphere& s : {Sphere{{0, 0, 0}, 0.0f}, Sphere{{0, 0, 0}, -1.0f}, Sphere{{0, 0, 0}, -0.0f},
                          Sphere{{kNan, 0, 0}, 1.0f}, Sphere{{0, 0, 0}, kInf}, Sphere{{0, 0, 0}, kNan}}) {
    const ExactSphereHit h = ref::sphere(r, s);
    EXPECT_EQ(h.status, kMiss) << describe(r, s);
    EXPECT_FALSE(h.real_roots);
  }
  EXPECT_EQ(ref::sphere(make_ray({0, 0, 0}, {0, -0.0f, 0}), kUnit).status, kMiss);
  // Subnormal components read as zeros: a zero direction.
  EXPECT_EQ(ref::sphere(make_ray({0, 0, 0}, {0x1p-130f, -0x1p-140f, 0}), kUnit).status, kMiss);
  // … and only they: a subnormal beside a normal component is dropped, the normal one stays.
  const ExactSphereHit h = ref::sphere(make_ray({0, 0, -3}, {0x1p-130f, 0, 1}), kUnit);
  EXPECT_EQ(h.t, 2.0f);
  EXPECT_EQ(h.ng, glm::vec3(0, 0, -1));
}

TEST(ReferenceSphere, ExtremeMagnitudes) {
  // A sphere of radius 2^-100 at 2^100 and one of radius 2^100: exact integers at any scale.
  const Sphere tiny{{0x1p100f, 0, 0}, 0x1p-100f};
  const ExactSphereHit a = ref::sphere(make_ray({0x1p100f, 0, -0x1p-98f}, {0, 0, 1}), tiny);
  EXPECT_EQ(a.t0, 0x1.8p-99f);  // 2^-98 − 2^-100 = 3·2^-100
  EXPECT_EQ(a.t1, 0x1.4p-98f);  // 2^-98 + 2^-100 = 5·2^-100
  EXPECT_EQ(a.ng, glm::vec3(0, 0, -1));
  const Sphere huge{{0, 0, 0}, 0x1p100f};
  const ExactSphereHit b = ref::sphere(make_ray({0, 0, 0}, {0x1p-100f, 0, 0}), huge);
  // Roots ±2^200: they round to ±inf, and the exact 2^200 is beyond tfar = kMaxFloat, so a miss.
  EXPECT_TRUE(b.real_roots);
  EXPECT_EQ(b.t0, -kInf);
  EXPECT_EQ(b.t1, kInf);
  EXPECT_EQ(b.status, kMiss);
  EXPECT_EQ(b.n1, glm::vec3(1, 0, 0));
}

// ---------------------------------------------------------------------------------------------
// Randomized: an independent evaluation.

/// Roots of a·t² + 2b'·t + c = 0 from the textbook formula at 4096 bits, rounded to float, and the
/// normals (f + t·d)/r from them: the cancellation in −b' + √Δ' and in f + t·d costs at most a few
/// hundred bits for float inputs.
struct Independent {
  int disc_sign = 0;
  float t0 = 0, t1 = 0;
  int cmp0_near = 0, cmp1_near = 0, cmp0_far = 0, cmp1_far = 0;  // sign(root − bound), 0 = undecided
  glm::vec3 n0{0.0f}, n1{0.0f};  // (f + t·d)/r at each root, from the same 4096-bit roots
};

Independent independent(const Ray& r, const Sphere& s) {
  Independent out;
  mpq_class f[3], d[3];
  for (int i = 0; i < 3; ++i) {
    f[i] = ref::exact(r.org[i]) - ref::exact(s.center[i]);
    d[i] = ref::exact(canonical_dir(r.dir[i]));
  }
  const mpq_class a = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  const mpq_class b = f[0] * d[0] + f[1] * d[1] + f[2] * d[2];
  const mpq_class c = f[0] * f[0] + f[1] * f[1] + f[2] * f[2] - ref::exact(s.radius) * ref::exact(s.radius);
  const mpq_class disc = b * b - a * c;
  out.disc_sign = sgn(disc);
  if (out.disc_sign < 0) return out;
  mpfr_t x, y, qa, qb, bound, comp;
  for (mpfr_ptr p : {x, y, qa, qb, bound, comp}) mpfr_init2(p, 4096);
  mpfr_set_q(x, disc.get_mpq_t(), MPFR_RNDN);
  mpfr_sqrt(x, x, MPFR_RNDN);
  mpfr_set_q(qa, a.get_mpq_t(), MPFR_RNDN);
  mpfr_set_q(qb, b.get_mpq_t(), MPFR_RNDN);
  float* t[2] = {&out.t0, &out.t1};
  int* cn[2] = {&out.cmp0_near, &out.cmp1_near};
  int* cf[2] = {&out.cmp0_far, &out.cmp1_far};
  for (int k = 0; k < 2; ++k) {
    if (k == 0) mpfr_neg(y, x, MPFR_RNDN);
    else mpfr_set(y, x, MPFR_RNDN);
    mpfr_sub(y, y, qb, MPFR_RNDN);
    mpfr_div(y, y, qa, MPFR_RNDN);
    *t[k] = mpfr_get_flt(y, MPFR_RNDN);
    glm::vec3& n = k == 0 ? out.n0 : out.n1;
    for (int a = 0; a < 3; ++a) {
      mpfr_set_q(comp, d[a].get_mpq_t(), MPFR_RNDN);
      mpfr_mul(comp, comp, y, MPFR_RNDN);
      mpfr_set_q(bound, f[a].get_mpq_t(), MPFR_RNDN);
      mpfr_add(comp, comp, bound, MPFR_RNDN);
      mpfr_set_flt(bound, s.radius, MPFR_RNDN);
      mpfr_div(comp, comp, bound, MPFR_RNDN);
      n[a] = mpfr_get_flt(comp, MPFR_RNDN);
    }
    for (int side = 0; side < 2; ++side) {
      mpfr_set_flt(bound, side == 0 ? r.tnear : r.tfar, MPFR_RNDN);
      mpfr_sub(bound, y, bound, MPFR_RNDN);
      // Decisive unless within 2^-3000 of the bound relative to the root (then equal, or undecided).
      int sign = mpfr_sgn(bound);
      if (sign != 0 && !mpfr_zero_p(y) && mpfr_get_exp(bound) < mpfr_get_exp(y) - 3000) sign = 0;
      *(side == 0 ? cn[k] : cf[k]) = sign;
    }
  }
  for (mpfr_ptr p : {x, y, qa, qb, bound, comp}) mpfr_clear(p);
  return out;
}

float pick(std::mt19937_64& g, float lo, float hi) { return std::uniform_real_distribution<float>(lo, hi)(g); }
glm::vec3 pick3(std::mt19937_64& g, float lo, float hi) { return {pick(g, lo, hi), pick(g, lo, hi), pick(g, lo, hi)}; }

/// Rays of six kinds: random, near-tangent (a rounded tangent construction, sometimes nudged by
/// ulps), bounds at a rounded root, exactly tangent (dyadic) and one ulp off exactly tangent.
void random_case(std::mt19937_64& g, Ray& r, Sphere& s) {
  const int scale = std::uniform_int_distribution<int>(-40, 40)(g);
  s.center = pick3(g, -8, 8) * std::ldexp(1.0f, scale);
  s.radius = pick(g, 0.25f, 4.0f) * std::ldexp(1.0f, scale);
  const int kind = std::uniform_int_distribution<int>(0, 5)(g);
  r = make_ray(s.center + pick3(g, -12, 12) * std::ldexp(1.0f, scale), pick3(g, -1, 1));
  if (kind == 1 || kind == 2) {
    // Aim at a tangent point: the line through c + r·u with direction ⟂ u (rounded: near-tangent).
    glm::vec3 u = pick3(g, -1, 1);
    u /= std::sqrt(u.x * u.x + u.y * u.y + u.z * u.z);
    glm::vec3 w = pick3(g, -1, 1);
    w -= u * (w.x * u.x + w.y * u.y + w.z * u.z);
    const glm::vec3 p = s.center + u * s.radius;
    r = make_ray(p - w * pick(g, 1, 8), w);
    if (kind == 2) {
      const int axis = std::uniform_int_distribution<int>(0, 2)(g);
      const int ulps = std::uniform_int_distribution<int>(-3, 3)(g);
      for (int k = 0; k < std::abs(ulps); ++k) r.org[axis] = std::nextafter(r.org[axis], ulps > 0 ? kInf : -kInf);
    }
  }
  if (kind == 4 || kind == 5) {
    // Exactly tangent: P = c + u·2^e with u from a Pythagorean quadruple (|u| an integer, the
    // radius), d = u × w for a small integer w, org = P − k·d: every value dyadic and exact.
    // kind 5 nudges one origin component by an ulp: just inside or just outside.
    static const int kQuads[5][4] = {{1, 2, 2, 3}, {2, 3, 6, 7}, {1, 4, 8, 9}, {4, 4, 7, 9}, {2, 6, 9, 11}};
    const int* q = kQuads[std::uniform_int_distribution<int>(0, 4)(g)];
    const int e = std::uniform_int_distribution<int>(-20, 20)(g);
    const int perm = std::uniform_int_distribution<int>(0, 2)(g);
    glm::vec3 u;
    for (int k = 0; k < 3; ++k)
      u[(k + perm) % 3] = static_cast<float>(q[k] * (std::uniform_int_distribution<int>(0, 1)(g) ? 1 : -1));
    glm::vec3 w;
    for (int k = 0; k < 3; ++k) w[k] = static_cast<float>(std::uniform_int_distribution<int>(-3, 3)(g));
    glm::vec3 d{u.y * w.z - u.z * w.y, u.z * w.x - u.x * w.z, u.x * w.y - u.y * w.x};
    if (d == glm::vec3(0)) d = {u.y, -u.x, 0};
    s.center = glm::vec3(std::uniform_int_distribution<int>(-64, 64)(g), std::uniform_int_distribution<int>(-64, 64)(g),
                         std::uniform_int_distribution<int>(-64, 64)(g)) * std::ldexp(1.0f, e - 2);
    s.radius = std::ldexp(static_cast<float>(q[3]), e);
    const glm::vec3 p = s.center + u * std::ldexp(1.0f, e);
    r = make_ray(p - d * std::ldexp(1.0f, std::uniform_int_distribution<int>(-2, 2)(g) + e), d);
    if (kind == 5) {
      const int axis = std::uniform_int_distribution<int>(0, 2)(g);
      r.org[axis] = std::nextafter(r.org[axis], std::uniform_int_distribution<int>(0, 1)(g) ? kInf : -kInf);
    }
  }
  if (kind == 3) {
    // Bounds at the rounded roots.
    const ExactSphereHit h = ref::sphere(r, s);
    if (h.real_roots) {
      r.tnear = std::uniform_int_distribution<int>(0, 1)(g) ? h.t0 : std::nextafter(h.t0, kInf);
      r.tfar = std::max(r.tnear, std::uniform_int_distribution<int>(0, 1)(g) ? h.t1 : std::nextafter(h.t1, -kInf));
    }
  }
}

TEST(ReferenceSphere, AgreesWithIndependentEvaluation) {
  const std::uint64_t seed = 20261212;
  std::mt19937_64 g(seed);
  int decided = 0, tangents = 0, real = 0;
  for (int i = 0; i < 3000; ++i) {
    Ray r;
    Sphere s;
    random_case(g, r, s);
    const ExactSphereHit h = ref::sphere(r, s);
    const Independent x = independent(r, s);
    const std::string where = "seed " + std::to_string(seed) + " case " + std::to_string(i) + ": " + describe(r, s);
    ASSERT_EQ(h.real_roots, x.disc_sign >= 0) << where;
    ASSERT_EQ(h.tangent, x.disc_sign == 0) << where;
    tangents += h.tangent;
    if (!h.real_roots) continue;
    ++real;
    ASSERT_EQ(h.t0, x.t0) << where;
    ASSERT_EQ(h.t1, x.t1) << where;
    ASSERT_EQ(h.n0, x.n0) << where;
    ASSERT_EQ(h.n1, x.n1) << where;
    if (x.cmp0_near != 0 && x.cmp0_far != 0 && x.cmp1_near != 0 && x.cmp1_far != 0) {
      ++decided;
      ASSERT_EQ(h.in0, x.cmp0_near > 0 && x.cmp0_far < 0) << where;
      if (!h.tangent) ASSERT_EQ(h.in1, x.cmp1_near > 0 && x.cmp1_far < 0) << where;
    }
  }
  EXPECT_GT(tangents, 200);
  EXPECT_GT(decided, real / 2);
  std::printf("real roots %d, tangent %d, bound comparisons all decided %d\n", real, tangents, decided);
}

TEST(ReferenceSphere, AgreesWithIndependentEvaluationOnTheDistributions) {
  // The campaign's own cases, sizes 2^-100 … 2^100 and far origins included.
  const std::uint64_t seed = 9;
  for (gen::Dist d : gen::kAllDists) {
    for (std::uint64_t i = 0; i < 640; ++i) {
      const Sphere s = gen::sphere_for(d, seed, i / gen::kRaysPerPrimitive);
      const Ray r = gen::sphere_ray(d, seed, i, s);
      const ExactSphereHit h = ref::sphere(r, s);
      const std::string where = std::string(gen::dist_name(d)) + " seed " + std::to_string(seed) + " index " +
                                std::to_string(i) + ": " + describe(r, s);
      if (!is_valid(r)) {
        ASSERT_EQ(h.status, kInvalid) << where;
        continue;
      }
      bool zero = true;
      for (int a = 0; a < 3; ++a) zero &= canonical_dir(r.dir[a]) == 0.0f;
      if (is_degenerate(s) || zero) {
        ASSERT_EQ(h.status, kMiss) << where;
        continue;
      }
      const Independent x = independent(r, s);
      ASSERT_EQ(h.real_roots, x.disc_sign >= 0) << where;
      ASSERT_EQ(h.tangent, x.disc_sign == 0) << where;
      if (!h.real_roots) continue;
      ASSERT_EQ(h.t0, x.t0) << where;
      ASSERT_EQ(h.t1, x.t1) << where;
      ASSERT_EQ(h.n0, x.n0) << where;
      ASSERT_EQ(h.n1, x.n1) << where;
      if (x.cmp0_near != 0 && x.cmp0_far != 0) ASSERT_EQ(h.in0, x.cmp0_near > 0 && x.cmp0_far < 0) << where;
      if (!h.tangent && x.cmp1_near != 0 && x.cmp1_far != 0)
        ASSERT_EQ(h.in1, x.cmp1_near > 0 && x.cmp1_far < 0) << where;
    }
  }
}

TEST(ReferenceSphere, AgreesWithLongDoubleOnBenignRays) {
  const std::uint64_t seed = 77;
  std::mt19937_64 g(seed);
  int exact_t = 0, total = 0;
  for (int i = 0; i < 3000; ++i) {
    Sphere s{pick3(g, -4, 4), pick(g, 0.5f, 2.0f)};
    Ray r = make_ray(s.center + pick3(g, -6, 6), glm::vec3(0));
    r.dir = s.center + pick3(g, -1.5f, 1.5f) - r.org;
    using LD = long double;
    LD f[3], d[3];
    for (int k = 0; k < 3; ++k) {
      f[k] = static_cast<LD>(r.org[k]) - s.center[k];
      d[k] = r.dir[k];
    }
    const LD a = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    const LD b = f[0] * d[0] + f[1] * d[1] + f[2] * d[2];
    const LD c = f[0] * f[0] + f[1] * f[1] + f[2] * f[2] - static_cast<LD>(s.radius) * s.radius;
    const LD disc = b * b - a * c;
    if (std::fabs(disc) < 1e-6L * b * b) continue;  // not benign
    const ExactSphereHit h = ref::sphere(r, s);
    const std::string where = "seed " + std::to_string(seed) + " case " + std::to_string(i) + ": " + describe(r, s);
    ASSERT_EQ(h.real_roots, disc > 0) << where;
    if (disc <= 0) continue;
    const LD sq = std::sqrt(disc);
    const LD q = -(b + (b >= 0 ? sq : -sq));
    const LD r0 = std::min(q / a, c / q), r1 = std::max(q / a, c / q);
    ++total;
    EXPECT_LE(std::abs(ref::ulp_diff(h.t0, static_cast<float>(r0))), 1) << where;
    EXPECT_LE(std::abs(ref::ulp_diff(h.t1, static_cast<float>(r1))), 1) << where;
    exact_t += h.t0 == static_cast<float>(r0) && h.t1 == static_cast<float>(r1);
    if (h.status == kHit) {
      const LD t = h.sub == 0 ? r0 : r1;
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(h.ng[k], static_cast<float>((f[k] + t * d[k]) / s.radius), 1e-6f) << where;
    }
  }
  EXPECT_GT(total, 1000);
  EXPECT_GE(exact_t, total * 99 / 100);
}

TEST(ReferenceSphere, TimingPerCall) {
  // Printed, not asserted.
  std::mt19937_64 g(5);
  const int n = 20000;
  std::vector<Ray> rays(n);
  std::vector<Sphere> spheres(n);
  for (int i = 0; i < n; ++i) random_case(g, rays[i], spheres[i]);
  int hits = 0;
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i) hits += ref::sphere(rays[i], spheres[i]).status == kHit;
  const double ns =
      std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start).count() / n;
  std::printf("ref::sphere: %.0f ns per call (%d of %d hit)\n", ns, hits, n);
  EXPECT_GT(hits, 0);
}

}  // namespace
}  // namespace isect
