// The sphere kernels (sphere.naive, sphere.stable, sphere.double): hand-derived answers (hit,
// miss, an exact double root, origins inside and on the surface, rays behind, zero and subnormal
// directions, NaN/inf rays and spheres, radius 0 and negative, huge and tiny radii), every query
// mode, the scalar entry point against the traced kernels, identical bits at every supported ISA
// (with FTZ/DAZ off and on), the (u, v) polynomial against libm, and far origins: sphere.stable
// and sphere.double close to a long double evaluation, sphere.naive's degradation measured and
// printed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "isect/dispatch.h"
#include "isect/embree/ftz.h"
#include "isect/io/describe.h"
#include "isect/quadric.h"

namespace isect {
namespace {

constexpr std::uint64_t kSeed = 20261212;
constexpr const char* kNames[] = {"sphere.naive", "sphere.stable", "sphere.double"};
constexpr float kNaN = __builtin_nanf("");
constexpr float kInfF = __builtin_huge_valf();

const Variant& variant(const char* name) {
  const Variant* v = find_variant(name);
  EXPECT_NE(v, nullptr) << name;
  return *v;
}

/// One-sphere scene, every ray of `rays`, at one ISA.
TraceResult trace(const char* kernel, const Scene& s, const RayBatch& rays, Query q, Fields f, Isa isa = Isa::kScalar) {
  const Variant* chosen[] = {&variant(kernel)};
  TraceResult out;
  trace_scene(s, rays, TraceRequest{q, f}, isa, chosen, out);
  return out;
}

RayBatch one(const Ray& r) {
  RayBatch b(1);
  b.set(0, r);
  return b;
}

Scene scene_of(const Sphere& s) {
  Scene sc;
  sc.add(s);
  return sc;
}

/// Closest hit of one ray through the registry (scalar ISA).
struct One {
  std::int32_t status;
  float t;
  std::int32_t sub;
  glm::vec3 ng;
  float u, v;
};
One closest(const char* kernel, const Sphere& s, const Ray& r, Isa isa = Isa::kScalar) {
  const TraceResult res = trace(kernel, scene_of(s), one(r), Query::kClosest, kAllFields, isa);
  const HitBuffer& h = res.hits;
  return {h.status[0], h.t[0], h.sub[0], {h.ng[0][0], h.ng[1][0], h.ng[2][0]}, h.u[0], h.v[0]};
}

std::vector<HitRecord> all_hits(const char* kernel, const Sphere& s, const Ray& r) {
  return trace(kernel, scene_of(s), one(r), Query::kAll, kAllFields).all;
}

const Sphere kUnit{{0.0f, 0.0f, 0.0f}, 1.0f};

TEST(SphereKernels, RegisteredWithHonestContracts) {
  for (const char* n : kNames) {
    const Variant& v = variant(n);
    EXPECT_EQ(v.family, "quadric");
    EXPECT_EQ(v.primitive, PrimitiveType::kSphere);
    EXPECT_LT(v.contract.max_ulp, 0.0) << n << ": no bound is claimed";
    EXPECT_TRUE(v.contract.isa_identical);
    EXPECT_FALSE(v.contract.never_false_miss);
    for (Isa isa : kAllIsas)
      if (isa_supported(isa)) EXPECT_NE(v.trace[static_cast<int>(isa)], nullptr) << n;
  }
  EXPECT_EQ(default_variant(PrimitiveType::kSphere).name, "sphere.stable");
  EXPECT_EQ(primitive_name(PrimitiveType::kSphere), "sphere");
}

TEST(SphereKernels, ThroughTheCentre) {
  const Ray r{{0, 0, -3}, {0, 0, 1}, 0, kMaxFloat};
  for (const char* n : kNames) {
    SCOPED_TRACE(n);
    const One h = closest(n, kUnit, r);
    EXPECT_EQ(h.status, kHit);
    EXPECT_EQ(h.t, 2.0f);
    EXPECT_EQ(h.sub, 0);
    EXPECT_EQ(h.ng, glm::vec3(0, 0, -1));
    EXPECT_EQ(h.u, 0.0f);  // atan2(0, 0) = 0
    EXPECT_EQ(h.v, 1.0f);  // the −z pole
    const auto all = all_hits(n, kUnit, r);
    ASSERT_EQ(all.size(), 2u);
    EXPECT_EQ(all[0].t, 2.0f);
    EXPECT_EQ(all[0].sub, 0);
    EXPECT_EQ(all[1].t, 4.0f);
    EXPECT_EQ(all[1].sub, 1);
    EXPECT_EQ(all[1].ng, glm::vec3(0, 0, 1));
    EXPECT_EQ(all[1].v, 0.0f);
    EXPECT_EQ(all[0].t_exit, 2.0f);
    // The segment picks the roots: [3, 5] holds only t1; [2.5, 3.5] neither.
    Ray s = r;
    s.tnear = 3.0f;
    s.tfar = 5.0f;
    EXPECT_EQ(closest(n, kUnit, s).t, 4.0f);
    EXPECT_EQ(closest(n, kUnit, s).sub, 1);
    s.tnear = 2.5f;
    s.tfar = 3.5f;
    EXPECT_EQ(closest(n, kUnit, s).status, kMiss);
    // Closed interval: tfar exactly at t0, tnear exactly at t1.
    s.tnear = 0.0f;
    s.tfar = 2.0f;
    EXPECT_EQ(closest(n, kUnit, s).t, 2.0f);
    s.tnear = 4.0f;
    s.tfar = 9.0f;
    EXPECT_EQ(closest(n, kUnit, s).t, 4.0f);
  }
}

TEST(SphereKernels, NonUnitDirectionAndOffCentre) {
  // Direction (0, 0, 2): the roots halve. Sphere at (1, 2, 3), radius 2, ray along +x through
  // the centre from x = -5: t = 4 and 8.
  for (const char* n : kNames) {
    SCOPED_TRACE(n);
    EXPECT_EQ(closest(n, kUnit, Ray{{0, 0, -3}, {0, 0, 2}, 0, kMaxFloat}).t, 1.0f);
    const Sphere s{{1, 2, 3}, 2};
    const auto all = all_hits(n, s, Ray{{-5, 2, 3}, {1, 0, 0}, 0, kMaxFloat});
    ASSERT_EQ(all.size(), 2u);
    EXPECT_EQ(all[0].t, 4.0f);
    EXPECT_EQ(all[1].t, 8.0f);
    EXPECT_EQ(all[0].ng, glm::vec3(-1, 0, 0));
    EXPECT_EQ(all[0].u, 0.5f);   // the −x meridian
    EXPECT_EQ(all[0].v, 0.5f);   // the equator
    EXPECT_EQ(all[1].u, 0.0f);
  }
}

TEST(SphereKernels, MissesAndRaysBehind) {
  for (const char* n : kNames) {
    SCOPED_TRACE(n);
    EXPECT_EQ(closest(n, kUnit, Ray{{0, 2, -3}, {0, 0, 1}, 0, kMaxFloat}).status, kMiss);
    // Roots −4 and −2: behind the origin.
    EXPECT_EQ(closest(n, kUnit, Ray{{0, 0, 3}, {0, 0, 1}, 0, kMaxFloat}).status, kMiss);
    // … but a segment reaching back finds them.
    EXPECT_EQ(closest(n, kUnit, Ray{{0, 0, 3}, {0, 0, 1}, -10, kMaxFloat}).t, -4.0f);
    EXPECT_EQ(trace(n, scene_of(kUnit), one(Ray{{0, 0, 3}, {0, 0, 1}, 0, kMaxFloat}), Query::kCount, 0).hits.count[0], 0);
  }
}

TEST(SphereKernels, OriginInsideGetsTheExitRoot) {
  for (const char* n : kNames) {
    SCOPED_TRACE(n);
    const One h = closest(n, kUnit, Ray{{0, 0, 0}, {1, 0, 0}, 0, kMaxFloat});
    EXPECT_EQ(h.status, kHit);
    EXPECT_EQ(h.t, 1.0f);
    EXPECT_EQ(h.sub, 1);
    EXPECT_EQ(h.ng, glm::vec3(1, 0, 0));  // outward, although the ray comes from inside
    const auto all = all_hits(n, kUnit, Ray{{0, 0, 0}, {1, 0, 0}, 0, kMaxFloat});
    ASSERT_EQ(all.size(), 1u);
    EXPECT_EQ(all[0].sub, 1);
  }
}

TEST(SphereKernels, OriginExactlyOnTheSurface) {
  for (const char* n : kNames) {
    SCOPED_TRACE(n);
    // Going in: roots 0 and 2, t = 0 is in the closed segment.
    const auto in = all_hits(n, kUnit, Ray{{0, 0, -1}, {0, 0, 1}, 0, kMaxFloat});
    ASSERT_EQ(in.size(), 2u);
    EXPECT_EQ(in[0].t, 0.0f);
    EXPECT_EQ(in[0].sub, 0);
    EXPECT_EQ(in[1].t, 2.0f);
    // Going out: roots −2 and 0; the one at 0 is t1.
    const One out = closest(n, kUnit, Ray{{0, 0, -1}, {0, 0, -1}, 0, kMaxFloat});
    EXPECT_EQ(out.status, kHit);
    EXPECT_EQ(out.t, 0.0f);
    EXPECT_EQ(out.sub, 1);
    EXPECT_EQ(out.ng, glm::vec3(0, 0, -1));
    // tnear just past 0 skips it.
    EXPECT_EQ(closest(n, kUnit, Ray{{0, 0, -1}, {0, 0, -1}, 0x1p-149f, kMaxFloat}).status, kMiss);
    // Moving along the surface (b' = 0 and Δ' = 0, so q = 0): one tangent root at 0, no NaN.
    const auto along = all_hits(n, kUnit, Ray{{0, 0, -1}, {1, 0, 0}, 0, kMaxFloat});
    ASSERT_EQ(along.size(), 1u);
    EXPECT_EQ(along[0].t, 0.0f);
    EXPECT_EQ(along[0].sub, 0);
  }
}

TEST(SphereKernels, TangentRayIsOneHit) {
  // f = (1, 0, −5), d = +z: b' = −5, c' = 25, l = (1, 0, 0), Δ' = 1·(1 − 1) = 0 and the naive
  // Δ = 100 − 100 = 0, both exactly: a double root at t = 5.
  const Ray r{{1, 0, -5}, {0, 0, 1}, 0, kMaxFloat};
  for (const char* n : kNames) {
    SCOPED_TRACE(n);
    const One h = closest(n, kUnit, r);
    EXPECT_EQ(h.status, kHit);
    EXPECT_EQ(h.t, 5.0f);
    EXPECT_EQ(h.sub, 0);
    EXPECT_EQ(h.ng, glm::vec3(1, 0, 0));
    EXPECT_EQ(h.v, 0.5f);
    const auto all = all_hits(n, kUnit, r);
    ASSERT_EQ(all.size(), 1u);
    EXPECT_EQ(all[0].sub, 0);
    EXPECT_EQ(trace(n, scene_of(kUnit), one(r), Query::kCount, 0).hits.count[0], 1);
    EXPECT_EQ(trace(n, scene_of(kUnit), one(r), Query::kAny, 0).hits.status[0], kHit);
  }
  // One ulp further out misses: l·l = RN((1 + 2^-23)²) = 1 + 2^-22 > r². sphere.naive's
  // c' = f·f − r² rounds the 2^-22 away (f·f = 26 + 2^-22 → 26) and still sees a double root.
  for (const char* n : {"sphere.stable", "sphere.double"})
    EXPECT_EQ(closest(n, kUnit, Ray{{0x1.000002p+0f, 0, -5}, {0, 0, 1}, 0, kMaxFloat}).status, kMiss) << n;
}

TEST(SphereKernels, ZeroAndSubnormalDirectionsMiss) {
  for (const char* n : kNames) {
    SCOPED_TRACE(n);
    // From inside, where any direction would meet the surface.
    EXPECT_EQ(closest(n, kUnit, Ray{{0, 0, 0}, {0, 0, 0}, 0, kMaxFloat}).status, kMiss);
    EXPECT_EQ(closest(n, kUnit, Ray{{0, 0, 0}, {0x1p-140f, -0x1p-130f, 0x1p-149f}, 0, kMaxFloat}).status, kMiss);
    // From the surface itself.
    EXPECT_EQ(closest(n, kUnit, Ray{{0, 0, 1}, {-0.0f, 0, 0}, 0, kMaxFloat}).status, kMiss);
  }
}

TEST(SphereKernels, InvalidRaysAndDegenerateSpheres) {
  const Ray good{{0, 0, -3}, {0, 0, 1}, 0, kMaxFloat};
  std::vector<Ray> bad;
  for (int k = 0; k < 8; ++k)
    for (float x : {kNaN, kInfF, -kInfF}) {
      Ray r = good;
      if (k < 3) r.org[k] = x;
      else if (k < 6) r.dir[k - 3] = x;
      else if (k == 6) r.tnear = x;
      else r.tfar = x;
      bad.push_back(r);
    }
  bad.push_back(Ray{{0, 0, -3}, {0, 0, 1}, 2, 1});  // tnear > tfar
  const std::vector<Sphere> degenerate = {{{kNaN, 0, 0}, 1}, {{0, kInfF, 0}, 1}, {{0, 0, 0}, kNaN},
                                          {{0, 0, 0}, kInfF}, {{0, 0, 0}, 0.0f}, {{0, 0, 0}, -0.0f},
                                          {{0, 0, 0}, -1.0f}};
  for (const char* n : kNames) {
    SCOPED_TRACE(n);
    for (const Ray& r : bad) {
      SCOPED_TRACE(io::describe(r));
      for (Query q : {Query::kClosest, Query::kAny, Query::kAll, Query::kCount}) {
        const TraceResult res = trace(n, scene_of(kUnit), one(r), q, q == Query::kAny ? 0 : kAllFields);
        EXPECT_EQ(res.hits.status[0], kInvalid);
        EXPECT_TRUE(res.all.empty());
        if (q == Query::kClosest) EXPECT_EQ(res.hits.t[0], 0.0f);
      }
    }
    for (const Sphere& s : degenerate) {
      SCOPED_TRACE(io::describe(s));
      EXPECT_EQ(closest(n, s, good).status, kMiss);
      EXPECT_FALSE(intersect_sphere<SphereStable>(good, s).hit[0]);
    }
  }
}

TEST(SphereKernels, HugeAndTinyRadii) {
  for (const char* n : kNames) {
    SCOPED_TRACE(n);
    // Radius 2^20 from 2^21 away: every intermediate exact, roots 2^20 and 3·2^20.
    const auto pow2 = all_hits(n, Sphere{{0, 0, 0}, 0x1p20f}, Ray{{0, 0, -0x1p21f}, {0, 0, 1}, 0, kMaxFloat});
    ASSERT_EQ(pow2.size(), 2u);
    EXPECT_EQ(pow2[0].t, 0x1p20f);
    EXPECT_EQ(pow2[1].t, 0x1.8p21f);
    // Radius 1e6 from 2e6 away (r² is not a float): roots 1e6 and 3e6 within 4 ulps.
    const auto big = all_hits(n, Sphere{{0, 0, 0}, 1e6f}, Ray{{0, 0, -2e6f}, {0, 0, 1}, 0, kMaxFloat});
    ASSERT_EQ(big.size(), 2u);
    EXPECT_NEAR(big[0].t, 1e6, 4 * 0x1p-4);
    EXPECT_NEAR(big[1].t, 3e6, 4 * 0x1p-2);
  }
  for (const char* n : {"sphere.stable", "sphere.double"}) {
    SCOPED_TRACE(n);
    // Radius 2^-20 one unit away: roots 1 ∓ 2^-20 (1 − 2^-20 is RN(1/(1 + 2^-20))). In float,
    // c' = 1 − 2^-40 rounds to 1, so sphere.naive's Δ = 4 − 4·1 = 0: it sees one tangent root.
    const auto small = all_hits(n, Sphere{{0, 0, 0}, 0x1p-20f}, Ray{{0, 0, -1}, {0, 0, 1}, 0, kMaxFloat});
    ASSERT_EQ(small.size(), 2u);
    EXPECT_EQ(small[0].t, 1.0f - 0x1p-20f);
    EXPECT_EQ(small[1].t, 1.0f + 0x1p-20f);
    EXPECT_EQ(small[0].ng, glm::vec3(0, 0, -1));
    EXPECT_EQ(small[1].ng, glm::vec3(0, 0, 1));
    // Radius 1e-6 at distance 1: within 4 ulps of 1 ∓ 1e-6.
    const auto m = all_hits(n, Sphere{{0, 0, 0}, 1e-6f}, Ray{{0, 0, -1}, {0, 0, 1}, 0, kMaxFloat});
    ASSERT_EQ(m.size(), 2u);
    EXPECT_NEAR(m[0].t, 1.0 - double(1e-6f), 4 * 0x1p-24);
    EXPECT_NEAR(m[1].t, 1.0 + double(1e-6f), 4 * 0x1p-23);
  }
  // |f|² beyond the float range: sphere.naive misses; sphere.stable (which works in radius units)
  // and sphere.double hit.
  const Sphere s{{0, 0, 0}, 1e19f};
  const Ray far{{0, 0, -3e19f}, {0, 0, 1}, 0, kMaxFloat};
  EXPECT_EQ(closest("sphere.naive", s, far).status, kMiss);
  for (const char* n : {"sphere.stable", "sphere.double"}) {
    const One d = closest(n, s, far);
    EXPECT_EQ(d.status, kHit) << n;
    EXPECT_NEAR(d.t, 2e19, 2e19 * 0x1p-22) << n;
    EXPECT_EQ(d.ng, glm::vec3(0, 0, -1)) << n;
  }
  // A direction of length 2^-100 and one of 2^100: d·d under- and overflows in float.
  for (const char* n : {"sphere.stable", "sphere.double"}) {
    EXPECT_EQ(closest(n, kUnit, Ray{{0, 0, -3}, {0, 0, 0x1p-100f}, 0, kMaxFloat}).t, 0x1p101f) << n;
    EXPECT_EQ(closest(n, kUnit, Ray{{0, 0, -3}, {0, 0, 0x1p100f}, 0, kMaxFloat}).t, 0x1p-99f) << n;
  }
  EXPECT_EQ(closest("sphere.naive", kUnit, Ray{{0, 0, -3}, {0, 0, 0x1p-100f}, 0, kMaxFloat}).status, kMiss);
}

// radius_scale() reads the exponent from the float's bits; it must agree exactly with ilogb and
// ldexp (what it replaced) on every kind of radius: subnormal, normal, powers of two and their
// neighbours, the largest float, and the values that have no scale.
TEST(SphereKernels, RadiusScaleMatchesIlogbAndLdexp) {
  std::vector<float> radii = {0x1p-149f, 0x1.8p-140f, 0x1.fffffcp-127f, 0x1p-126f, 0x1.000002p-126f, 0x1p-1f,
                              0x1.fffffep-1f, 1.0f, 0x1.000002p+0f, 3.0f, 0x1p+126f, 0x1.fffffep+126f, 0x1p+127f,
                              kMaxFloat};
  std::mt19937 rng(20261218);
  std::uniform_int_distribution<std::uint32_t> bits(1u, 0x7f7fffffu);
  for (int i = 0; i < 10000; ++i) {
    const std::uint32_t b = bits(rng);
    float r;
    std::memcpy(&r, &b, sizeof r);
    radii.push_back(r);
  }
  for (const float r : radii) {
    int e = std::ilogb(r);
    e = e < -126 ? -126 : e > 126 ? 126 : e;
    const RadiusScale rs = radius_scale(r);
    ASSERT_EQ(rs.e, e) << std::hexfloat << r << " (seed 20261218)";
    ASSERT_EQ(rs.inv_scale, std::ldexp(1.0f, -e)) << std::hexfloat << r;
    ASSERT_EQ(rs.scale, std::ldexp(1.0f, e)) << std::hexfloat << r;
    ASSERT_EQ(r * rs.inv_scale, std::ldexp(r, -e)) << std::hexfloat << r;
  }
  for (const float r : {0.0f, -0.0f, -1.0f, -0x1p-149f, kInf, -kInf, std::numeric_limits<float>::quiet_NaN()}) {
    const RadiusScale rs = radius_scale(r);
    EXPECT_EQ(rs.e, 0) << r;
    EXPECT_EQ(rs.inv_scale, 1.0f);
    EXPECT_EQ(rs.scale, 1.0f);
  }
}

TEST(SphereKernels, StableAndDoubleAreExactlyScaleInvariant) {
  // Positions (centre, radius, origin) scaled by 2^k and the direction by 2^m: the roots scale by
  // exactly 2^(k−m) and the normal and (u, v) keep their bits, for sphere.stable (which rescales
  // by powers of two itself) and sphere.double (no overflow or underflow in double).
  std::mt19937_64 rng(kSeed + 9);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::uniform_int_distribution<int> ks(-100, 100), ms(-60, 60);
  for (const char* n : {"sphere.stable", "sphere.double"}) {
    for (int i = 0; i < 3000; ++i) {
      const Sphere s{{u(rng), u(rng), u(rng)}, 0.5f + std::fabs(u(rng))};
      const glm::vec3 o{4 * u(rng), 4 * u(rng), 4 * u(rng)};
      const glm::vec3 aim = s.center + s.radius * glm::vec3(u(rng), u(rng), u(rng));
      const Ray r{o, aim - o, 0, kMaxFloat};
      int k = ks(rng), m = ms(rng);
      if (std::abs(k - m) > 110) m = k;
      const Sphere ss{glm::vec3(std::ldexp(s.center.x, k), std::ldexp(s.center.y, k), std::ldexp(s.center.z, k)),
                      std::ldexp(s.radius, k)};
      const Ray rr{glm::vec3(std::ldexp(o.x, k), std::ldexp(o.y, k), std::ldexp(o.z, k)),
                   glm::vec3(std::ldexp(r.dir.x, m), std::ldexp(r.dir.y, m), std::ldexp(r.dir.z, m)), 0, kMaxFloat};
      const auto a = all_hits(n, s, r), b = all_hits(n, ss, rr);
      SCOPED_TRACE(std::string(n) + " " + io::describe(r) + " " + io::describe(s) + " k " + std::to_string(k) + " m " +
                   std::to_string(m) + " seed " + std::to_string(kSeed + 9));
      ASSERT_EQ(a.size(), b.size());
      for (std::size_t h = 0; h < a.size(); ++h) {
        ASSERT_EQ(std::ldexp(a[h].t, k - m), b[h].t);
        ASSERT_EQ(a[h].sub, b[h].sub);
        ASSERT_EQ(a[h].ng, b[h].ng);
        ASSERT_EQ(a[h].u, b[h].u);
        ASSERT_EQ(a[h].v, b[h].v);
      }
    }
  }
}

// Random spheres and rays of every kind that matters here: aimed through the sphere, near
// tangent, from inside, from far away, short segments, invalid, zero and subnormal directions.
struct Batch {
  Scene scene;
  RayBatch rays;
};

Batch random_batch(std::uint64_t seed, int spheres, std::size_t n, bool hostile) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::uniform_int_distribution<int> pick(0, 9);
  Batch b;
  std::vector<Sphere> ss;
  for (int k = 0; k < spheres; ++k) {
    Sphere s{{4 * u(rng), 4 * u(rng), 4 * u(rng)}, 0.25f + std::fabs(u(rng))};
    if (hostile && k % 4 == 3) s.radius = std::ldexp(0.5f + std::fabs(u(rng)), static_cast<int>(16 * u(rng)));
    ss.push_back(s);
    b.scene.add(s);
  }
  b.rays.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Sphere& s = ss[i % ss.size()];
    glm::vec3 o{8 * u(rng), 8 * u(rng), 8 * u(rng)};
    glm::vec3 aim = s.center + s.radius * glm::vec3(u(rng), u(rng), u(rng));
    Ray r{o, aim - o, 0, kMaxFloat};
    switch (pick(rng)) {
      case 0: r.org = s.center + 0.5f * s.radius * glm::vec3(u(rng), u(rng), u(rng)); break;  // inside
      case 1: {  // near tangent: aim at a point on the silhouette
        const glm::vec3 d = glm::normalize(s.center - o);
        glm::vec3 side = glm::normalize(glm::cross(d, glm::vec3(u(rng), u(rng), u(rng)) + glm::vec3(0.01f)));
        r.dir = (s.center + s.radius * (1.0f + 1e-6f * u(rng)) * side) - o;
        break;
      }
      case 2: r.org = o * 1e4f; r.dir = aim - r.org; break;  // far origin
      case 3: r.tnear = 10 * std::fabs(u(rng)); r.tfar = r.tnear + std::fabs(u(rng)); break;
      default: break;
    }
    if (hostile) {
      switch (i % 17) {
        case 0: r.dir = glm::vec3(0.0f); break;
        case 1: r.dir = glm::vec3(0x1p-140f, 0, -0x1p-135f); break;
        case 2: r.org.x = kNaN; break;
        case 3: r.tfar = kInfF; break;
        case 4: r.dir *= 1e18f; break;
        case 5: r.dir *= 1e-18f; break;
        case 6: r.org *= 1e15f; break;
        default: break;
      }
    }
    b.rays.set(i, r);
  }
  return b;
}

bool same_bits(const TraceResult& a, const TraceResult& b, std::size_t n, std::string& why) {
  auto cmp = [&](const auto& x, const auto& y, const char* what) {
    if (x.size() != y.size()) return why = std::string(what) + " size", false;
    for (std::size_t i = 0; i < std::min(n, x.size()); ++i)
      if (std::memcmp(&x[i], &y[i], sizeof x[i]) != 0) return why = std::string(what) + " ray " + std::to_string(i), false;
    return true;
  };
  const HitBuffer &p = a.hits, &q = b.hits;
  if (!cmp(p.status, q.status, "status") || !cmp(p.t, q.t, "t") || !cmp(p.t_exit, q.t_exit, "t_exit") ||
      !cmp(p.id, q.id, "id") || !cmp(p.sub, q.sub, "sub") || !cmp(p.u, q.u, "u") || !cmp(p.v, q.v, "v") ||
      !cmp(p.count, q.count, "count"))
    return false;
  for (int k = 0; k < 3; ++k)
    if (!cmp(p.ng[k], q.ng[k], "ng")) return false;
  if (a.all.size() != b.all.size()) return why = "all size", false;
  for (std::size_t k = 0; k < a.all.size(); ++k)
    if (std::memcmp(&a.all[k], &b.all[k], sizeof(HitRecord)) != 0) return why = "record " + std::to_string(k), false;
  return true;
}

void expect_isa_identical(const Batch& b, std::uint64_t seed) {
  for (const char* n : kNames)
    for (Query q : {Query::kClosest, Query::kAny, Query::kAll, Query::kCount}) {
      const Fields f = q == Query::kAny || q == Query::kCount ? 0 : kAllFields;
      const TraceResult ref = trace(n, b.scene, b.rays, q, f, Isa::kScalar);
      for (Isa isa : kAllIsas) {
        if (isa == Isa::kScalar || !isa_supported(isa)) continue;
        const TraceResult got = trace(n, b.scene, b.rays, q, f, isa);
        std::string why;
        EXPECT_TRUE(same_bits(ref, got, b.rays.size(), why))
            << n << " " << query_name(q) << " " << isa_name(isa) << ": " << why << " (seed " << seed << ")";
      }
    }
}

TEST(SphereKernels, IdenticalBitsAtEveryIsa) {
  for (std::uint64_t seed : {kSeed, kSeed + 1}) {
    expect_isa_identical(random_batch(seed, 1, 3000, false), seed);
    expect_isa_identical(random_batch(seed, 7, 1500, true), seed);
  }
}

TEST(SphereKernels, IdenticalBitsAtEveryIsaUnderFtzDaz) {
  const Batch hostile = random_batch(kSeed + 7, 7, 1500, true);
  const Batch plain = random_batch(kSeed + 8, 5, 2000, false);
  std::vector<TraceResult> before;
  for (const char* n : kNames) before.push_back(trace(n, plain.scene, plain.rays, Query::kAll, kAllFields));
  embree::ScopedFtzDaz ftz;
  ASSERT_TRUE(embree::ftz_daz_enabled());
  expect_isa_identical(hostile, kSeed + 7);
  // Nothing subnormal in these inputs or their intermediates: FTZ/DAZ changes no bit.
  for (std::size_t k = 0; k < std::size(kNames); ++k) {
    std::string why;
    EXPECT_TRUE(same_bits(before[k], trace(kNames[k], plain.scene, plain.rays, Query::kAll, kAllFields), plain.rays.size(), why))
        << kNames[k] << ": " << why << " (seed " << kSeed + 8 << ")";
  }
}

template <class Policy>
void expect_scalar_entry_matches(const char* name, const Batch& b) {
  const Sphere& s = b.scene.spheres.items[0];
  const TraceResult all = trace(name, b.scene, b.rays, Query::kAll, kAllFields);
  std::vector<std::vector<HitRecord>> per_ray(b.rays.size());
  for (const HitRecord& r : all.all) per_ray[r.ray].push_back(r);
  for (std::size_t i = 0; i < b.rays.size(); ++i) {
    const SphereHitPair h = intersect_sphere<Policy>(b.rays.get(i), s);
    std::vector<HitRecord> mine;
    for (int k = 0; k < 2; ++k)
      if (h.hit[k]) {
        HitRecord r;
        r.ray = static_cast<std::uint32_t>(i);
        r.id = 0;
        r.sub = k;
        r.t = r.t_exit = h.t[k];
        r.ng = h.ng[k];
        r.u = h.u[k];
        r.v = h.v[k];
        mine.push_back(r);
      }
    ASSERT_EQ(mine.size(), per_ray[i].size()) << name << " " << io::describe(b.rays.get(i));
    for (std::size_t k = 0; k < mine.size(); ++k)
      ASSERT_EQ(0, std::memcmp(&mine[k], &per_ray[i][k], sizeof(HitRecord))) << name << " " << io::describe(b.rays.get(i));
  }
}

TEST(SphereKernels, ScalarEntryPointMatchesTheTrace) {
  const Batch b = random_batch(kSeed + 3, 1, 2000, true);
  expect_scalar_entry_matches<SphereNaive>("sphere.naive", b);
  expect_scalar_entry_matches<SphereStable>("sphere.stable", b);
  expect_scalar_entry_matches<SphereDouble>("sphere.double", b);
}

TEST(SphereKernels, ClosestAllCountAnyAgree) {
  const Batch b = random_batch(kSeed + 4, 9, 3000, true);
  for (const char* n : kNames) {
    const TraceResult c = trace(n, b.scene, b.rays, Query::kClosest, kAllFields);
    const TraceResult a = trace(n, b.scene, b.rays, Query::kAll, kAllFields);
    const TraceResult k = trace(n, b.scene, b.rays, Query::kCount, 0);
    const TraceResult y = trace(n, b.scene, b.rays, Query::kAny, 0);
    std::vector<int> per(b.rays.size(), 0);
    std::vector<const HitRecord*> first(b.rays.size(), nullptr);
    for (const HitRecord& r : a.all) {
      if (per[r.ray]++ == 0) first[r.ray] = &r;
      EXPECT_FALSE(std::isnan(r.t));
      EXPECT_GE(r.t, b.rays.get(r.ray).tnear);
      EXPECT_LE(r.t, b.rays.get(r.ray).tfar);
      EXPECT_NEAR(glm::length(r.ng), 1.0f, 1e-6f) << n << " " << io::describe(b.rays.get(r.ray));
      EXPECT_TRUE(r.sub == 0 || r.sub == 1);
    }
    for (std::size_t i = 0; i < b.rays.size(); ++i) {
      SCOPED_TRACE(std::string(n) + " " + io::describe(b.rays.get(i)) + " seed " + std::to_string(kSeed + 4));
      ASSERT_EQ(k.hits.count[i], per[i]);
      ASSERT_EQ(y.hits.status[i], c.hits.status[i]);
      ASSERT_EQ(k.hits.status[i], c.hits.status[i]);
      if (c.hits.status[i] != kHit) {
        ASSERT_EQ(per[i], 0);
        continue;
      }
      ASSERT_NE(first[i], nullptr);
      EXPECT_EQ(c.hits.t[i], first[i]->t);
      EXPECT_EQ(c.hits.id[i], first[i]->id);
      EXPECT_EQ(c.hits.sub[i], first[i]->sub);
      EXPECT_EQ(c.hits.u[i], first[i]->u);
      EXPECT_EQ(c.hits.ng[2][i], first[i]->ng.z);
    }
  }
}

TEST(SphereKernels, UvPolynomialAgainstLibm) {
  // Normals all over the sphere, the poles, the seams and the axes: (u, v) against libm's atan2 on
  // the same float normal, in double.
  std::mt19937_64 rng(kSeed + 5);
  std::normal_distribution<float> g(0.0f, 1.0f);
  std::vector<glm::vec3> ns = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1},
                               {-1, -0.0f, 0}, {-1, 0x1p-30f, 0}, {-1, -0x1p-30f, 0}, {0x1p-30f, 0, 1}};
  for (int i = 0; i < 200000; ++i) ns.push_back(glm::normalize(glm::vec3(g(rng), g(rng), g(rng))));
  double worst_u = 0, worst_v = 0;
  for (const glm::vec3& n : ns) {
    const float nn[3] = {n.x, n.y, n.z};
    float u, v;
    sphere_uv<1>(nn, u, v);
    ASSERT_GE(u, 0.0f);
    ASSERT_LT(u, 1.0f);
    ASSERT_GE(v, 0.0f);
    ASSERT_LE(v, 1.0f);
    double ue = std::atan2(double(n.y), double(n.x)) / (2 * M_PI);
    if (ue < 0) ue += 1;
    double du = std::fabs(u - ue);
    du = std::min(du, 1 - du);  // across the seam
    const double ve = std::atan2(std::hypot(double(n.x), double(n.y)), double(n.z)) / M_PI;
    worst_u = std::max(worst_u, du);
    worst_v = std::max(worst_v, std::fabs(v - ve));
  }
  std::printf("(u, v) against libm: max |du| = %.3g, max |dv| = %.3g\n", worst_u, worst_v);
  EXPECT_LE(worst_u, 0x1p-22);
  EXPECT_LE(worst_v, 0x1p-22);
  // atan_unit itself, on a fine grid of [0, 1].
  double worst = 0;
  for (int i = 0; i <= 1 << 20; ++i) {
    const float x = static_cast<float>(i) / static_cast<float>(1 << 20);
    worst = std::max(worst, std::fabs(sphere_detail::atan_unit<1>(x) - std::atan(double(x))));
  }
  EXPECT_LE(worst, 1e-7);
}

double ulps(float got, long double exact) {
  const float e = static_cast<float>(exact);
  const double ulp = std::ldexp(1.0, std::ilogb(std::max(std::fabs(e), 0x1p-126f)) - 23);
  return static_cast<double>(std::fabs(static_cast<long double>(got) - exact)) / ulp;
}

/// The stable formulation in long double on the float inputs: the stand-in for the exact roots on
/// well-conditioned rays (the exact reference is ref::sphere, reference/).
void long_double_roots(const Ray& r, const Sphere& s, long double& t0, long double& t1) {
  long double f[3], d[3];
  for (int a = 0; a < 3; ++a) {
    f[a] = static_cast<long double>(r.org[a]) - s.center[a];
    d[a] = r.dir[a];
  }
  const long double a = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  const long double b = f[0] * d[0] + f[1] * d[1] + f[2] * d[2];
  const long double c = f[0] * f[0] + f[1] * f[1] + f[2] * f[2] - static_cast<long double>(s.radius) * s.radius;
  long double l2 = 0;
  for (int k = 0; k < 3; ++k) {
    const long double l = f[k] - b / a * d[k];
    l2 += l * l;
  }
  const long double disc = a * (static_cast<long double>(s.radius) * s.radius - l2);
  const long double q = -(b + std::copysign(std::sqrt(disc), b));
  t0 = std::min(c / q, q / a);
  t1 = std::max(c / q, q / a);
}

TEST(SphereKernels, FarOriginsStableStaysCloseNaiveDegrades) {
  // Unit-ish spheres, origins 1e3 … 1e7 radii away, aimed within half a radius of the centre
  // (well conditioned: the ray is far from tangent). Errors in float ulps of t against the long
  // double evaluation of the same inputs.
  std::mt19937_64 rng(kSeed + 6);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::printf("%-10s %-14s %10s %10s %10s\n", "distance", "kernel", "p50 ulp", "max ulp", "misses");
  for (double dist : {1e3, 1e4, 1e5, 1e6, 1e7}) {
    std::vector<double> err[3];
    int misses[3] = {0, 0, 0};
    for (int i = 0; i < 2000; ++i) {
      const Sphere s{{u(rng), u(rng), u(rng)}, 1.0f + 0.5f * u(rng)};
      const glm::vec3 dir = glm::normalize(glm::vec3(u(rng), u(rng), u(rng)));
      const glm::vec3 o = s.center + static_cast<float>(dist) * s.radius * dir;
      const glm::vec3 aim = s.center + 0.5f * s.radius * glm::vec3(u(rng), u(rng), u(rng)) / 1.8f;
      const Ray r{o, aim - o, 0, kMaxFloat};
      long double t0, t1;
      long_double_roots(r, s, t0, t1);
      ASSERT_GT(t0, 0.0L);
      const SphereHitPair h[3] = {intersect_sphere<SphereNaive>(r, s), intersect_sphere<SphereStable>(r, s),
                                  intersect_sphere<SphereDouble>(r, s)};
      for (int k = 0; k < 3; ++k) {
        if (!h[k].hit[0] || !h[k].hit[1]) {
          ++misses[k];
          continue;
        }
        err[k].push_back(std::max(ulps(h[k].t[0], t0), ulps(h[k].t[1], t1)));
      }
    }
    for (int k = 0; k < 3; ++k) {
      std::sort(err[k].begin(), err[k].end());
      const double p50 = err[k].empty() ? 0 : err[k][err[k].size() / 2];
      const double mx = err[k].empty() ? 0 : err[k].back();
      std::printf("%-10.0e %-14s %10.3g %10.3g %10d\n", dist, kNames[k], p50, mx, misses[k]);
      // sphere.naive: measured, not asserted. sphere.stable beyond 2^22 radii: l = f − (b'/a)·d
      // cancels to within ulp(|f|) ≥ r, so near-axis rays are decided by rounding (printed only).
      if (k == 0 || (k == 1 && dist > 0x1p22)) continue;
      SCOPED_TRACE(std::string(kNames[k]) + " at distance " + std::to_string(dist) + " seed " + std::to_string(kSeed + 6));
      EXPECT_EQ(misses[k], 0);
      EXPECT_LE(mx, k == 2 ? 1.0 : 8.0);
    }
  }
}

// --- One ray × M spheres ----------------------------------------------------------------------------

template <class Policy>
void expect_sphere_block_matches_single(const char* name) {
  const std::uint64_t seed = kSeed + 11;
  const Batch b = random_batch(seed, 66, 400, true);
  std::vector<Sphere> spheres = b.scene.spheres.items;
  // Degenerate spheres sit in the block as misses, between valid ones and across a word boundary.
  for (const Sphere& d : {Sphere{{0, 0, 0}, 0.0f}, Sphere{{kNaN, 0, 0}, 1.0f}, Sphere{{0, 0, 0}, -1.0f},
                          Sphere{{0, 0, 0}, kInfF}, Sphere{{0, kInfF, 0}, 1.0f}})
    spheres.insert(spheres.begin() + 30, d);
  const SphereBlock block(spheres);
  const SphereBlockView view = block.view();
  ASSERT_EQ(view.count % kMaxWidth, 0u);
  std::vector<float, AlignedAllocator<float>> t(view.count);
  std::vector<std::uint32_t> words(view.count / 32 + 1);
  std::size_t hits = 0;
  for (Isa isa : kAllIsas) {
    if (!isa_supported(isa)) continue;
    const SphereBlockFn fn = sphere_block_function(name, isa);
    for (std::size_t i = 0; i < b.rays.size(); ++i) {
      const Ray ray = b.rays.get(i);
      fn(ray, view, t.data(), words.data());
      for (std::size_t m = 0; m < view.count; ++m) {
        const bool bit = (words[m / 32] >> (m % 32)) & 1u;
        const SphereHitPair h = m < spheres.size() ? intersect_sphere<Policy>(ray, spheres[m]) : SphereHitPair{};
        const bool hit = h.hit[0] || h.hit[1];
        const float want = h.hit[0] ? h.t[0] : h.hit[1] ? h.t[1] : 0.0f;
        hits += hit;
        if (bit == hit && std::memcmp(&t[m], &want, sizeof want) == 0) continue;
        FAIL() << name << " " << isa_name(isa) << " seed " << seed << " slot " << m << " " << io::describe(ray)
               << (m < spheres.size() ? " " + io::describe(spheres[m]) : std::string(" padding")) << ": block bit "
               << bit << " t " << std::hexfloat << t[m] << ", single hit " << hit << " t " << want;
      }
    }
  }
  EXPECT_GT(hits, 0u) << name << " seed " << seed;
}

TEST(SphereBlock, MatchesTheSingleRayKernelAtEveryIsa) {
  expect_sphere_block_matches_single<SphereNaive>("sphere.naive");
  expect_sphere_block_matches_single<SphereStable>("sphere.stable");
  expect_sphere_block_matches_single<SphereDouble>("sphere.double");
  EXPECT_THROW(sphere_block_function("disk.stable", Isa::kScalar), std::invalid_argument);
  EXPECT_THROW(sphere_block_function("sphere", Isa::kScalar), std::invalid_argument);
}

}  // namespace
}  // namespace isect
