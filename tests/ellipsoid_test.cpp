// Ellipsoids (ellipsoid.fast, ellipsoid.stable): hand-derived answers (axis hits, tangent rays,
// origins on the surface and inside, rotated frames, (u, v), degenerate shapes, NaN/inf), the
// registry, identical bits at every supported ISA and query on the distributions, the stable
// variant's error bound against the exact reference and the fast variant's degradation (far
// origins, huge and tiny radii, very unequal radii), agreement with sphere.stable on spheres, the
// exact reference itself, reproducible distributions, the scene JSON (round trip and errors),
// mixed scenes with boxes, triangles, spheres and planes in every query mode, and the Embree oracle
// (user geometry with the reference and kernel callbacks) at every entry point.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <tuple>
#include <vector>

#include "cli_run.h"
#include "isect/dispatch.h"
#include "isect/embree/oracle.h"
#include "isect/io/describe.h"
#include "isect/io/error.h"
#include "isect/io/scene_json.h"
#include "isect/quadric.h"
#include "isect/raygen_ellipsoid.h"
#include "isect/raygen_sphere.h"
#include "isect/reference.h"
#include "shape_test_support.h"
#include "ulp_errors.h"

namespace isect {
namespace {

constexpr std::uint64_t kSeed = 20261217;
constexpr const char* kNames[] = {"ellipsoid.fast", "ellipsoid.stable"};

using namespace testing;  // kNaN, variant, scene_of, one, trace, json_error: shape_test_support.h

Ellipsoid axis_aligned(glm::vec3 c, glm::vec3 radii) {
  Ellipsoid e;
  e.center = c;
  e.radii = radii;
  return e;
}

// Radii 4, 1, 1/4 along x, y, z at the origin.
const Ellipsoid kEll = axis_aligned({0, 0, 0}, {4, 1, 0.25f});

// The same ellipsoid turned by 90° about z: semi-axis 0 (radius 4) along +y, semi-axis 1 along −x.
Ellipsoid turned() {
  Ellipsoid e = kEll;
  e.axes[0] = glm::vec3(0, 1, 0);
  e.axes[1] = glm::vec3(-1, 0, 0);
  e.axes[2] = glm::vec3(0, 0, 1);
  return e;
}

TEST(EllipsoidKernels, Registry) {
  for (const char* n : kNames) {
    EXPECT_EQ(variant(n).primitive, PrimitiveType::kEllipsoid);
    EXPECT_EQ(variant(n).family, "quadric");
    EXPECT_TRUE(variant(n).contract.isa_identical);
  }
  EXPECT_EQ(default_variant(PrimitiveType::kEllipsoid).name, "ellipsoid.stable");
  EXPECT_EQ(primitive_name(PrimitiveType::kEllipsoid), "ellipsoid");
}

TEST(EllipsoidKernels, KnownAnswers) {
  for (const char* name : kNames) {
    SCOPED_TRACE(name);
    auto all = [&](const Ellipsoid& e, const Ray& r) { return trace(name, scene_of(e), one(r), Query::kAll, kAllFields); };
    auto closest = [&](const Ellipsoid& e, const Ray& r) {
      return trace(name, scene_of(e), one(r), Query::kClosest, kAllFields).hits;
    };
    // Along the long axis: roots 6 and 14, normals −x and +x, (u, v) at the poles of the local x axis.
    TraceResult a = all(kEll, Ray{{-10, 0, 0}, {1, 0, 0}});
    ASSERT_EQ(a.all.size(), 2u);
    EXPECT_EQ(a.all[0].t, 6.0f);
    EXPECT_EQ(a.all[0].sub, 0);
    EXPECT_EQ(a.all[0].ng, glm::vec3(-1, 0, 0));
    EXPECT_EQ(a.all[0].u, 0.5f);
    EXPECT_EQ(a.all[0].v, 0.5f);
    EXPECT_EQ(a.all[1].t, 14.0f);
    EXPECT_EQ(a.all[1].sub, 1);
    EXPECT_EQ(a.all[1].ng, glm::vec3(1, 0, 0));
    EXPECT_EQ(a.all[1].u, 0.0f);
    // The direction is not normalized: t stays the ray's own parameter.
    a = all(kEll, Ray{{0, 0, 5}, {0, 0, -2}});
    ASSERT_EQ(a.all.size(), 2u);
    EXPECT_EQ(a.all[0].t, 2.375f);  // (5 − 0.25)/2
    EXPECT_EQ(a.all[0].ng, glm::vec3(0, 0, 1));
    EXPECT_EQ(a.all[0].v, 0.0f);  // the +z pole
    EXPECT_EQ(a.all[1].t, 2.625f);
    // Tangent: x = 4 touches the tip (4, 0, 0); one hit, sub 0, counted once.
    const Ray tangent{{4, -3, 0}, {0, 1, 0}};
    a = all(kEll, tangent);
    ASSERT_EQ(a.all.size(), 1u);
    EXPECT_EQ(a.all[0].t, 3.0f);
    EXPECT_EQ(a.all[0].sub, 0);
    EXPECT_EQ(trace(name, scene_of(kEll), one(tangent), Query::kCount, 0).hits.count[0], 1);
    // One ulp further out misses (the stable variant; the fast one's g·g − 1 loses the 2^-22 at
    // magnitude 10 and calls it tangent).
    if (std::string(name) == "ellipsoid.stable")
      EXPECT_EQ(closest(kEll, Ray{{std::nextafter(4.0f, 5.0f), -3, 0}, {0, 1, 0}}).status[0], kMiss);
    // Origin on the surface: root 0 at t = 0 is a hit (closed segment), the other at t = 2.
    HitBuffer h = closest(kEll, Ray{{0, 1, 0}, {0, -1, 0}});
    ASSERT_EQ(h.status[0], kHit);
    EXPECT_EQ(h.t[0], 0.0f);
    EXPECT_EQ(h.sub[0], 0);
    // Origin inside: only the exiting root, sub 1.
    h = closest(kEll, Ray{{0, 0, 0}, {0, 1, 0}});
    ASSERT_EQ(h.status[0], kHit);
    EXPECT_EQ(h.t[0], 1.0f);
    EXPECT_EQ(h.sub[0], 1);
    EXPECT_EQ(h.ng[1][0], 1.0f);
    // tfar before the first root, tnear after the last.
    EXPECT_EQ(closest(kEll, Ray{{-10, 0, 0}, {1, 0, 0}, 0, 5.5f}).status[0], kMiss);
    EXPECT_EQ(closest(kEll, Ray{{-10, 0, 0}, {1, 0, 0}, 14.5f, 20}).status[0], kMiss);
    // The turned ellipsoid: its long axis is world y.
    a = all(turned(), Ray{{0, -10, 0}, {0, 1, 0}});
    ASSERT_EQ(a.all.size(), 2u);
    EXPECT_EQ(a.all[0].t, 6.0f);
    EXPECT_EQ(a.all[0].ng, glm::vec3(0, -1, 0));
    EXPECT_EQ(a.all[0].u, 0.5f);  // local −x: longitude π
    h = closest(turned(), Ray{{-10, 0, 0}, {1, 0, 0}});
    ASSERT_EQ(h.status[0], kHit);
    EXPECT_EQ(h.t[0], 9.0f);  // world x is local −y, radius 1
    EXPECT_EQ(h.u[0], 0.25f);  // local +y: longitude π/2
    // The normal at an off-axis point is the normalized gradient (x/a², y/b², z/c²): radii 2, 1, 1
    // and the point (s, s/2, z) with s ≈ 1/√2, z ≈ √3/2.
    const float s = 0x1.6a09e6p-1f;
    h = closest(axis_aligned({0, 0, 0}, {2, 1, 1}), Ray{{s, 0.5f * s, 5}, {0, 0, -1}});
    ASSERT_EQ(h.status[0], kHit);
    const glm::dvec3 want = glm::normalize(glm::dvec3(s / 4.0, 0.5 * s, 5.0 - h.t[0]));
    EXPECT_NEAR(h.ng[0][0], want.x, 1e-6);
    EXPECT_NEAR(h.ng[1][0], want.y, 1e-6);
    EXPECT_NEAR(h.ng[2][0], want.z, 1e-4);
  }
}

TEST(EllipsoidKernels, DegenerateAndInvalid) {
  for (const char* name : kNames) {
    SCOPED_TRACE(name);
    const Ray r{{-10, 0, 0}, {1, 0, 0}};
    auto status = [&](const Ellipsoid& e, const Ray& ray) {
      return trace(name, scene_of(e), one(ray), Query::kClosest, kAllFields).hits.status[0];
    };
    Ellipsoid e = kEll;
    for (int k = 0; k < 8; ++k) {
      e = kEll;
      switch (k) {
        case 0: e.radii.y = 0.0f; break;
        case 1: e.radii.x = -4.0f; break;
        case 2: e.radii.z = kNaN; break;
        case 3: e.center.x = INFINITY; break;
        case 4: e.axes[1].y = kNaN; break;
        case 5: e.axes[0] = glm::vec3(2, 0, 0); break;  // not orthonormal
        case 6: e.axes[1] = glm::vec3(0.6f, 0.8f, 0); break;  // unit, not orthogonal to axes[0]
        default: e.radii = glm::vec3(0.0f); break;
      }
      EXPECT_TRUE(is_degenerate(e)) << k;
      EXPECT_EQ(status(e, r), kMiss) << k;
      EXPECT_FALSE(intersect_ellipsoid<EllipsoidStable>(r, e).hit[0]) << k;
    }
    EXPECT_EQ(status(kEll, Ray{{kNaN, 0, 0}, {1, 0, 0}}), kInvalid);
    EXPECT_EQ(status(kEll, Ray{{-10, 0, 0}, {1, 0, 0}, 2, 1}), kInvalid);
    EXPECT_EQ(status(kEll, Ray{{-10, 0, 0}, {0, 0, 0}}), kMiss);  // zero direction: no quadratic
    EXPECT_EQ(status(kEll, Ray{{-10, 0, 0}, {0x1p-140f, 0, 0}}), kMiss);  // subnormal: read as zero
    // A rotation orthonormal to about 1e-6 is accepted.
    e = kEll;
    e.axes[0] = glm::vec3(1.0f + 4e-6f, 0, 0);
    EXPECT_FALSE(is_degenerate(e));
  }
}

TEST(EllipsoidKernels, ScalarEntryPointsMatchTheTrace) {
  Ellipsoid e = gen::ellipsoid_for(gen::Dist::kTargeted, kSeed, 3);
  for (std::uint64_t i = 0; i < 64; ++i) {
    const Ray r = gen::ellipsoid_ray(gen::Dist::kTargeted, kSeed, 3 * gen::kRaysPerPrimitive + i, e);
    for (const char* name : kNames) {
      const SphereHitPair a = std::string(name) == "ellipsoid.fast" ? intersect_ellipsoid<EllipsoidFast>(r, e)
                                                                    : intersect_ellipsoid<EllipsoidStable>(r, e);
      const TraceResult res = trace(name, scene_of(e), one(r), Query::kAll, kAllFields);
      ASSERT_EQ(res.all.size(), static_cast<std::size_t>(a.hit[0] + a.hit[1])) << name;
      std::size_t k = 0;
      for (int root = 0; root < 2; ++root) {
        if (!a.hit[root]) continue;
        EXPECT_EQ(res.all[k].sub, root);
        EXPECT_EQ(std::bit_cast<std::uint32_t>(res.all[k].t), std::bit_cast<std::uint32_t>(a.t[root]));
        EXPECT_EQ(std::bit_cast<std::uint32_t>(res.all[k].u), std::bit_cast<std::uint32_t>(a.u[root]));
        EXPECT_EQ(res.all[k].ng, a.ng[root]);
        ++k;
      }
    }
  }
}

TEST(EllipsoidKernels, IdenticalBitsAtEveryIsaAndQuery) {
  testing::expect_identical_bits_at_every_isa(kNames, kSeed,
                                              {.blocks = 5, .rays = 150, .report_skipped = true, .status_names_prim = false},
                                              gen::ellipsoid_for, gen::ellipsoid_ray);
}

// The conditions of ellipsoid_stable.h's bound, from the float inputs (in double; the exact gap
// from the reference).
bool well_conditioned(const Ray& r, const Ellipsoid& e, const ref::ExactSphereHit& x) {
  if (x.status != kHit || x.sub != 0 || !(x.gap >= 0.25) || std::fabs(x.t) < 0x1p-100f) return false;
  const double rmax = std::max({e.radii.x, e.radii.y, e.radii.z}), rmin = std::min({e.radii.x, e.radii.y, e.radii.z});
  if (!(rmax <= 0x1p6 * rmin)) return false;
  double dist2 = 0;
  for (int a = 0; a < 3; ++a) {
    const double f = static_cast<double>(r.org[a]) - e.center[a];
    dist2 += f * f;
  }
  const double dist = std::sqrt(dist2);
  return r.tnear == 0.0f && r.tfar == kMaxFloat && dist >= 2 * rmax && dist <= 0x1p20 * rmin;
}

using Errors = testing::UlpErrors;

// The stable bound on the distributions' well-conditioned hits; fast measured on the same cases.
TEST(EllipsoidKernels, StableWithinItsBoundOfTheExactReference) {
  Errors stable, fast;
  for (gen::Dist d : {gen::Dist::kUniform, gen::Dist::kTargeted, gen::Dist::kFar, gen::Dist::kScale, gen::Dist::kAxis}) {
    for (std::uint64_t block = 0; block < 10; ++block) {
      const Ellipsoid prim = gen::ellipsoid_for(d, kSeed, block);
      const std::size_t n = 96;
      RayBatch rays(n);
      for (std::size_t i = 0; i < n; ++i) rays.set(i, gen::ellipsoid_ray(d, kSeed, block * gen::kRaysPerPrimitive + i, prim));
      const TraceResult s = trace("ellipsoid.stable", scene_of(prim), rays, Query::kClosest, kFieldT | kFieldId);
      const TraceResult f = trace("ellipsoid.fast", scene_of(prim), rays, Query::kClosest, kFieldT | kFieldId);
      for (std::size_t i = 0; i < n; ++i) {
        const Ray r = rays.get(i);
        const ref::ExactSphereHit x = ref::ellipsoid(r, prim);
        if (!well_conditioned(r, prim, x)) continue;
        stable.add(s.hits.status[i] == kHit, s.hits.t[i], x.t);
        fast.add(f.hits.status[i] == kHit, f.hits.t[i], x.t);
        ASSERT_EQ(s.hits.status[i], kHit) << gen::dist_name(d) << " seed " << kSeed << ": " << io::describe(r) << " vs "
                                          << io::describe(prim);
        ASSERT_LE(std::llabs(ref::ulp_diff(s.hits.t[i], x.t)), kEllipsoidStableMaxUlp)
            << gen::dist_name(d) << " seed " << kSeed << ": " << io::describe(r) << " vs " << io::describe(prim) << " t "
            << s.hits.t[i] << " exact " << x.t;
      }
    }
  }
  EXPECT_GT(stable.n, 400u);
  std::printf("well-conditioned hits: %zu; ellipsoid.stable worst %lld ulp (median %lld); ellipsoid.fast worst %lld ulp "
              "(median %lld), %zu missed\n",
              stable.n, static_cast<long long>(stable.worst), static_cast<long long>(stable.median()),
              static_cast<long long>(fast.worst), static_cast<long long>(fast.median()), fast.misses);
}

// The fast variant's degradation, measured against the exact reference on rotated ellipsoids with
// well-conditioned rays (gap ≥ 1/4) from 2^k largest radii away, and for huge and tiny radii: the
// stable variant keeps its bound at every distance up to 2^18 (3·2^18 < 2^20 smallest radii), the
// fast one does not.
TEST(EllipsoidKernels, FastDegradesWithDistanceStableDoesNot) {
  std::printf("%-24s %10s %10s %10s %10s %8s\n", "case", "stable max", "stable med", "fast max", "fast med", "fast miss");
  std::int64_t fast_far_median = 0;
  for (int k : {2, 4, 8, 12, 15, 18}) {
    for (double scale : {1e-6, 1.0, 1e6}) {
      Errors st, fa;
      for (std::uint64_t j = 0; j < 64; ++j) {
        // A rotated ellipsoid with radii 1 : 2 : 3 times `scale`, centred away from the world origin.
        Ellipsoid e = gen::ellipsoid_for(gen::Dist::kTargeted, kSeed + 7, j);
        const float base = static_cast<float>(scale);
        e.radii = glm::vec3(base, 2 * base, 3 * base);
        e.center = glm::vec3(1000 * base, -500 * base, 250 * base);
        if (is_degenerate(e)) continue;
        // Aimed at a point of the local sphere of radius 1/2: gap ≥ 3/4.
        const double rmax = 3.0 * scale;
        const glm::dvec3 u = glm::normalize(glm::dvec3(std::sin(j * 1.3 + 0.2), std::cos(j * 0.7), std::sin(j * 2.9 - 1.0)));
        const glm::dvec3 o = glm::dvec3(e.center) + u * (std::ldexp(1.0, k) * rmax);
        glm::dvec3 target = glm::dvec3(e.center);
        const glm::dvec3 w(0.3 * std::cos(j * 1.1), 0.3 * std::sin(j * 0.5), 0.2);
        for (int i = 0; i < 3; ++i) target += glm::dvec3(e.axes[i]) * (static_cast<double>(e.radii[i]) * w[i]);
        const Ray r{glm::vec3(o), glm::vec3(glm::normalize(target - o))};
        const ref::ExactSphereHit x = ref::ellipsoid(r, e);
        if (!well_conditioned(r, e, x)) continue;
        const SphereHitPair s = intersect_ellipsoid<EllipsoidStable>(r, e);
        const SphereHitPair f = intersect_ellipsoid<EllipsoidFast>(r, e);
        st.add(s.hit[0], s.t[0], x.t);
        fa.add(f.hit[0], f.t[0], x.t);
        ASSERT_TRUE(s.hit[0]) << "2^" << k << " radii away, scale " << scale << ": " << io::describe(r) << " vs " << io::describe(e);
        ASSERT_LE(std::llabs(ref::ulp_diff(s.t[0], x.t)), kEllipsoidStableMaxUlp)
            << "2^" << k << " radii away, scale " << scale << ": " << io::describe(r) << " vs " << io::describe(e);
      }
      ASSERT_GT(st.n, 32u) << k << " " << scale;
      char name[64];
      std::snprintf(name, sizeof name, "2^%d radii, radius %.0e", k, scale);
      std::printf("%-24s %10lld %10lld %10lld %10lld %8zu\n", name, static_cast<long long>(st.worst),
                  static_cast<long long>(st.median()), static_cast<long long>(fa.worst), static_cast<long long>(fa.median()),
                  fa.misses);
      if (k == 15) fast_far_median = std::max(fast_far_median, fa.median() + static_cast<std::int64_t>(fa.misses));
    }
  }
  // The measurement discriminates: 2^15 radii away the fast variant is far outside the bound.
  EXPECT_GT(fast_far_median, 100);
}

TEST(EllipsoidKernels, AgreesWithSphereStableOnSpheres) {
  // Equal radii and the identity rotation: the ellipsoid is the sphere; both stable formulations
  // are within a few ulps of the exact root, so of each other.
  for (gen::Dist d : {gen::Dist::kTargeted, gen::Dist::kFar, gen::Dist::kScale}) {
    std::int64_t worst = 0;
    for (std::uint64_t b = 0; b < 8; ++b) {
      const Sphere sp = gen::sphere_for(d, kSeed, b);
      if (is_degenerate(sp)) continue;
      const Ellipsoid e = axis_aligned(sp.center, glm::vec3(sp.radius));
      for (std::uint64_t i = 0; i < 64; ++i) {
        const Ray r = gen::sphere_ray(d, kSeed, b * gen::kRaysPerPrimitive + i, sp);
        const ref::ExactSphereHit xs = ref::sphere(r, sp), xe = ref::ellipsoid(r, e);
        ASSERT_EQ(xs.status, xe.status) << io::describe(r) << " vs " << io::describe(sp);
        if (xs.status != kHit) continue;
        ASSERT_EQ(xs.t, xe.t) << io::describe(r);  // the two exact references agree bit for bit
        ASSERT_EQ(xs.sub, xe.sub);
        if (!well_conditioned(r, e, xe)) continue;
        const SphereHitPair s = intersect_sphere<SphereStable>(r, sp), q = intersect_ellipsoid<EllipsoidStable>(r, e);
        ASSERT_TRUE(s.hit[0] && q.hit[0]) << io::describe(r);
        worst = std::max<std::int64_t>(worst, std::llabs(ref::ulp_diff(s.t[0], q.t[0])));
        // The same t gives the same point, so the same normal up to the rounding of M = 1/r.
        if (s.t[0] == q.t[0])
          for (int a = 0; a < 3; ++a) EXPECT_NEAR(q.ng[0][a], s.ng[0][a], 1e-6f) << io::describe(r);
      }
    }
    EXPECT_LE(worst, 2 * kEllipsoidStableMaxUlp) << gen::dist_name(d);
  }
}

TEST(EllipsoidReference, ExactDecisionsAndRounding) {
  // Tangent exactly (D = 0), one ulp outside, rational roots, inside, invalid.
  ref::ExactSphereHit h = ref::ellipsoid(Ray{{4, -3, 0}, {0, 1, 0}}, kEll);
  EXPECT_EQ(h.status, kHit);
  EXPECT_TRUE(h.tangent);
  EXPECT_EQ(h.count, 1);
  EXPECT_EQ(h.t, 3.0f);
  EXPECT_EQ(h.ng, glm::vec3(1, 0, 0));
  EXPECT_EQ(h.gap, 0.0);
  h = ref::ellipsoid(Ray{{std::nextafter(4.0f, 5.0f), -3, 0}, {0, 1, 0}}, kEll);
  EXPECT_EQ(h.status, kMiss);
  EXPECT_FALSE(h.real_roots);
  EXPECT_LT(h.gap, 0.0);
  h = ref::ellipsoid(Ray{{-10, 0, 0}, {1, 0, 0}}, turned());
  EXPECT_EQ(h.status, kHit);
  EXPECT_EQ(h.t0, 9.0f);
  EXPECT_EQ(h.t1, 11.0f);
  EXPECT_EQ(h.n0, glm::vec3(-1, 0, 0));
  EXPECT_EQ(h.count, 2);
  // Irrational roots: x²/16 + y² = 1 on the line y = 1/2 from x = −10: x = ±√12, t = 10 ∓ √12.
  h = ref::ellipsoid(Ray{{-10, 0.5f, 0}, {1, 0, 0}}, kEll);
  EXPECT_EQ(h.t0, static_cast<float>(10.0L - std::sqrt(12.0L)));
  EXPECT_EQ(h.t1, static_cast<float>(10.0L + std::sqrt(12.0L)));
  // Starting inside: sub 1; on the surface: t = 0, sub 0.
  h = ref::ellipsoid(Ray{{0, 0, 0}, {0, 0, 1}}, kEll);
  EXPECT_EQ(h.sub, 1);
  EXPECT_EQ(h.t, 0.25f);
  h = ref::ellipsoid(Ray{{0, 1, 0}, {0, -1, 0}}, kEll);
  EXPECT_EQ(h.sub, 0);
  EXPECT_EQ(h.t, 0.0f);
  EXPECT_EQ(ref::ellipsoid(Ray{{kNaN, 0, 0}, {1, 0, 0}}, kEll).status, kInvalid);
  Ellipsoid flat = kEll;
  flat.radii.z = 0.0f;
  EXPECT_EQ(ref::ellipsoid(Ray{{0, 0, 5}, {0, 0, -1}}, flat).status, kMiss);
}

TEST(EllipsoidRaygen, ReproducibleAndCoversTheCases) {
  std::size_t tangent = 0, on_surface = 0, inside = 0, degenerate = 0, invalid = 0, unequal = 0, rotated = 0, axis_dir = 0;
  for (gen::Dist d : gen::kAllDists) {
    for (std::uint64_t b = 0; b < 16; ++b) {
      const Ellipsoid e = gen::ellipsoid_for(d, kSeed, b);
      ASSERT_EQ(io::describe(e), io::describe(gen::ellipsoid_for(d, kSeed, b)));
      degenerate += is_degenerate(e);
      const float rmax = std::max({e.radii.x, e.radii.y, e.radii.z}), rmin = std::min({e.radii.x, e.radii.y, e.radii.z});
      unequal += !is_degenerate(e) && rmax >= 0x1p19f * rmin;
      rotated += !is_degenerate(e) && e.axes[0].x != 0.0f && e.axes[0].y != 0.0f;
      for (std::uint64_t k = 0; k < 16; ++k) {
        const std::uint64_t i = b * gen::kRaysPerPrimitive + k;
        const Ray r = gen::ellipsoid_ray(d, kSeed, i, e);
        ASSERT_EQ(io::describe(r), io::describe(gen::ellipsoid_ray(d, kSeed, i, e)));
        if (d == gen::Dist::kInvalid) {
          invalid += !is_valid(r);
          continue;
        }
        const ref::ExactSphereHit x = ref::ellipsoid(r, e);
        tangent += x.tangent;
        on_surface += x.status == kHit && x.t == 0.0f && r.tnear == 0.0f;
        inside += x.status == kHit && x.sub == 1 && r.tnear == 0.0f;
        axis_dir += (r.dir.x == 0.0f) + (r.dir.y == 0.0f) + (r.dir.z == 0.0f) >= 2;
      }
    }
  }
  EXPECT_EQ(invalid, 16u * 16u);
  EXPECT_GT(tangent, 10u);
  EXPECT_GT(on_surface, 10u);
  EXPECT_GT(inside, 20u);
  EXPECT_GT(degenerate, 10u);
  EXPECT_GT(unequal, 3u);
  EXPECT_GT(rotated, 20u);
  EXPECT_GT(axis_dir, 20u);
  std::printf("ellipsoid cases: %zu exactly tangent, %zu starting on the surface, %zu from inside, %zu degenerate, %zu with "
              "radii ratio >= 2^19, %zu rotated, %zu axis-parallel rays\n",
              tangent, on_surface, inside, degenerate, unequal, rotated, axis_dir);
}

TEST(EllipsoidScene, JsonRoundTripAndErrors) {
  const std::string text = R"({"primitives": [
      {"type": "sphere", "center": [0, 0, 0], "radius": 1},
      {"type": "ellipsoid", "center": [1, 2, 3], "radii": [4, 1, "0x1p-2"],
       "rotation": [[0, 1, 0], [-1, 0, 0], [0, 0, 1]]},
      {"type": "ellipsoid", "center": [0, 0, 0], "radii": [1, 0, 1], "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}]})";
  const Scene s = io::parse_scene_json(text, "scene.json");
  ASSERT_EQ(s.ellipsoids.size(), 2u);
  EXPECT_EQ(s.ellipsoids.ids, (std::vector<std::int32_t>{1, 2}));
  EXPECT_EQ(s.ellipsoids.items[0].axes[0], glm::vec3(0, 1, 0));  // row 0 of the rotation
  EXPECT_EQ(s.ellipsoids.items[0].radii.z, 0.25f);
  EXPECT_TRUE(is_degenerate(s.ellipsoids.items[1]));  // radius 0: accepted, missed by every ray
  for (io::FloatFormat f : {io::FloatFormat::kShortest, io::FloatFormat::kHex}) {
    const Scene back = io::parse_scene_json(io::format_scene_json(s, f), "back.json");
    EXPECT_EQ(io::format_scene_json(back, io::FloatFormat::kHex), io::format_scene_json(s, io::FloatFormat::kHex));
    EXPECT_EQ(back.ellipsoids.ids, s.ellipsoids.ids);
  }
  const std::string head = R"({"primitives": [{"type": "ellipsoid", )";
  const std::string id = R"("rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]])";
  EXPECT_EQ(json_error(head + R"("center": [0, 0, 0], "radii": [1, -1, 1], )" + id + "}]}"),
            "s.json: primitives[0].radii: negative radius radii[1]");
  EXPECT_EQ(json_error(head + R"("center": [0, 0, 0], "radii": [1, 1, 1], "rotation": [[1, 0, 0], [0, 2, 0], [0, 0, 1]]}]})"),
            "s.json: primitives[0].rotation: rotation[1] is not unit length (|a|^2 = 4.000000); rotation must be "
            "orthonormal to 1e-5");
  const std::string skew =
      json_error(head + R"("center": [0, 0, 0], "radii": [1, 1, 1], "rotation": [[1, 0, 0], [0.6, 0.8, 0], [0, 0, 1]]}]})");
  EXPECT_EQ(skew.rfind("s.json: primitives[0].rotation: rotation[0] and rotation[1] are not orthogonal", 0), 0u) << skew;
  EXPECT_EQ(json_error(head + R"("center": [0, 0, 0], "radii": [1, 1, 1]}]})"), "s.json: primitives[0].rotation: missing field");
  const std::string nan = json_error(head + R"("center": [0, "nan", 0], "radii": [1, 1, 1], )" + id + "}]}");
  EXPECT_EQ(nan.rfind("s.json: primitives[0].center[1]: ", 0), 0u) << nan;
  const std::string inf = json_error(head + R"("center": [0, 0, 0], "radii": [1, "inf", 1], )" + id + "}]}");
  EXPECT_EQ(inf.rfind("s.json: primitives[0].radii[1]: ", 0), 0u) << inf;
  const std::string size = json_error(head + R"("center": [0, 0, 0], "radii": [1, 1], )" + id + "}]}");
  EXPECT_EQ(size.rfind("s.json: primitives[0].radii: ", 0), 0u) << size;
  const std::string rows = json_error(head + R"("center": [0, 0, 0], "radii": [1, 1, 1], "rotation": [[1, 0, 0], [0, 1, 0]]}]})");
  EXPECT_EQ(rows.rfind("s.json: primitives[0].rotation: ", 0), 0u) << rows;
  const std::string key = json_error(head + R"("center": [0, 0, 0], "radii": [1, 1, 1], )" + id + R"(, "axis": 1}]})");
  EXPECT_EQ(key.rfind("s.json: primitives[0].axis: unknown key for ellipsoid", 0), 0u) << key;
  EXPECT_EQ(io::describe(kEll).rfind("ellipsoid center=(0x0p+0,0x0p+0,0x0p+0) radii=(0x1p+2,0x1p+0,0x1p-2) axes=", 0), 0u);
}

TEST(EllipsoidScene, MixedSceneEveryQueryAndIsa) {
  // Along +x from x = −20: box [−16, −15] (t 4 … 5), sphere r 1 at x = −10 (t 9, 11), ellipsoid
  // kEll turned about z at the origin (world x is its radius-1 axis: t 19, 21), triangle at x = 3
  // (t 23), plane x = 6 (t 26).
  Scene s;
  s.add(Box{{-16, -1, -1}, {-15, 1, 1}});
  s.add(Sphere{{-10, 0, 0}, 1});
  s.add(turned());
  s.add(Triangle{{3, -2, -2}, {3, 2, -2}, {3, 0, 2}});
  s.add(Plane{{1, 0, 0}, 6});
  RayBatch rays(3);
  rays.set(0, Ray{{-20, 0, 0}, {1, 0, 0}});
  rays.set(1, Ray{{-20, 0, 0}, {1, 0, 0}, 12, 20});  // only the ellipsoid's entering root
  rays.set(2, Ray{{0, 0, 0}, {1, 0, 0}, 0, 4});      // from inside the ellipsoid: its exiting root
  for (Isa isa : kAllIsas) {
    if (!isa_supported(isa)) continue;
    for (const char* ek : kNames) {
      const Variant* chosen[] = {&variant(ek), &variant("sphere.naive")};
      TraceResult c, a, n, any;
      trace_scene(s, rays, {Query::kClosest, kAllFields}, isa, chosen, c);
      trace_scene(s, rays, {Query::kAll, kAllFields}, isa, chosen, a);
      trace_scene(s, rays, {Query::kCount, 0}, isa, chosen, n);
      trace_scene(s, rays, {Query::kAny, 0}, isa, chosen, any);
      EXPECT_EQ(c.hits.t[0], 4.0f);
      EXPECT_EQ(c.hits.id[1], 2);
      EXPECT_EQ(c.hits.t[1], 19.0f);
      EXPECT_EQ(c.hits.sub[1], 0);
      EXPECT_EQ(c.hits.ng[0][1], -1.0f);
      EXPECT_EQ(c.hits.id[2], 2);
      EXPECT_EQ(c.hits.t[2], 1.0f);
      EXPECT_EQ(c.hits.sub[2], 1);
      EXPECT_EQ(n.hits.count[0], 7);  // box, two sphere roots, two ellipsoid roots, triangle, plane
      EXPECT_EQ(n.hits.count[1], 1);
      EXPECT_EQ(n.hits.count[2], 2);  // the ellipsoid's exit and the triangle at t 3
      EXPECT_EQ(any.hits.status[1], kHit);
      std::vector<std::tuple<float, std::int32_t, std::int32_t>> got;
      for (const HitRecord& h : a.all)
        if (h.ray == 0) got.push_back({h.t, h.id, h.sub});
      const std::vector<std::tuple<float, std::int32_t, std::int32_t>> want = {
          {4, 0, -1}, {9, 1, 0}, {11, 1, 1}, {19, 2, 0}, {21, 2, 1}, {23, 3, -1}, {26, 4, 0}};
      EXPECT_EQ(got, want) << isa_name(isa) << " " << ek;
    }
  }
}

TEST(EllipsoidEmbree, EveryEntryPointMatchesTheLibrary) {
  Scene s;
  s.add(turned());
  s.add(axis_aligned({0, 0, 8}, {1, 2, 0.5f}));
  Ellipsoid tilted = gen::ellipsoid_for(gen::Dist::kTargeted, kSeed, 1);
  tilted.center = glm::vec3(0.25f, 0, -6);
  tilted.radii = glm::vec3(0.5f, 1, 0.75f);
  s.add(tilted);
  const std::size_t n = 37;
  RayBatch rays(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float x = -0.45f + 0.025f * static_cast<float>(i);
    rays.set(i, Ray{{x, 0.125f, -20}, {0, 0, 1}});
  }
  rays.set(n - 1, Ray{{0, 0, 0}, {0, 0, 1}, -30, 7});  // tnear < 0: split into two Embree rays
  const Variant* lib[] = {&variant("ellipsoid.stable")};
  TraceResult want;
  trace_scene(s, rays, {Query::kClosest, kFieldT | kFieldId}, Isa::kScalar, lib, want);
  TraceResult want_any;
  trace_scene(s, rays, {Query::kAny, 0}, Isa::kScalar, lib, want_any);
  embree::Device device("threads=1,verbose=0");
  for (const embree::CallbackTable* cb : {&embree::reference_callbacks(), &embree::robust_kernel_callbacks()}) {
    const embree::EmbreeScene es(device, s, *cb);
    EXPECT_FALSE(es.is_native(PrimitiveType::kEllipsoid));
    EXPECT_TRUE(es.unrepresentable().empty());
    for (embree::EntryPoint ep : embree::kAllEntryPoints) {
      SCOPED_TRACE(std::string(cb->name) + " " + std::string(embree::entry_point_name(ep)));
      TraceResult c;
      embree::TraceStats stats;
      embree::trace(es, rays, {Query::kClosest, kFieldT | kFieldId | kFieldNormal}, ep, c, &stats);
      for (std::size_t i = 0; i < n; ++i) {
        ASSERT_EQ(c.hits.status[i], want.hits.status[i]) << i;
        if (want.hits.status[i] != kHit) continue;
        EXPECT_EQ(c.hits.id[i], want.hits.id[i]) << i;
        EXPECT_EQ(c.hits.sub[i], want.hits.sub[i]) << i;
        EXPECT_NEAR(c.hits.t[i], want.hits.t[i], 1e-5f * std::fabs(want.hits.t[i])) << i;
        EXPECT_NEAR(std::hypot(c.hits.ng[0][i], c.hits.ng[1][i], c.hits.ng[2][i]), 1.0f, 1e-6f);
      }
      // The user-geometry callback really sees packets of the entry point's width.
      if (ep == embree::EntryPoint::k4) EXPECT_GT(stats.calls_by_width[4], 0u);
      if (ep == embree::EntryPoint::k8) EXPECT_GT(stats.calls_by_width[8], 0u);
      if (ep == embree::EntryPoint::k16) EXPECT_GT(stats.calls_by_width[16], 0u);
      if (ep == embree::EntryPoint::k1) EXPECT_GT(stats.calls_by_width[1], 0u);
      // The all query: one record per ellipsoid the segment meets (the callback's nearest root).
      TraceResult all;
      embree::trace(es, rays, {Query::kAll, kFieldT | kFieldId}, ep, all);
      for (const HitRecord& h : all.all) {
        EXPECT_EQ(want.hits.status[h.ray], kHit);
        EXPECT_TRUE(h.sub == 0 || h.sub == 1);
      }
      // rtcOccluded* through the same entry point.
      TraceResult any;
      embree::trace(es, rays, {Query::kAny, 0}, ep, any);
      for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(any.hits.status[i], want_any.hits.status[i]) << i;
    }
  }
  // An ellipsoid whose box leaves Embree's range is listed.
  Scene far;
  far.add(axis_aligned({1e19f, 0, 0}, {1, 1, 1}));
  const embree::EmbreeScene ef(device, far, embree::reference_callbacks());
  ASSERT_EQ(ef.unrepresentable().size(), 1u);
  EXPECT_EQ(ef.unrepresentable()[0].type, PrimitiveType::kEllipsoid);
}

TEST(EllipsoidEmbree, AgreesWithTheExactReferenceOnTheDistributions) {
  // With the exact reference as the callback Embree reports exactly the reference's closest hits
  // (same t bits), whenever the ray and the box are representable.
  testing::expect_embree_agrees_with_the_exact_reference(kSeed, 6, gen::ellipsoid_for, gen::ellipsoid_ray, ref::ellipsoid);
}

class EllipsoidCli : public testing::CliTest {
 protected:
  void write(const std::string& name, const std::string& text) const { std::ofstream(path(name)) << text; }
};

TEST_F(EllipsoidCli, TraceWithAKernelListAndBadScenes) {
  write("s.json", R"({"primitives": [{"type": "box", "lo": [-16, -1, -1], "hi": [-15, 1, 1]},
      {"type": "ellipsoid", "center": [0, 0, 0], "radii": [4, 1, 0.25], "rotation": [[0, 1, 0], [-1, 0, 0], [0, 0, 1]]}]})");
  write("r.csv", "-20,0,0,1,0,0\n");
  const testing::CliRun r = run({"trace", "--scene", path("s.json"), "--rays", path("r.csv"), "--query", "all", "--kernel",
                                 "ellipsoid.fast,box.slab", "--fields", "t,id,normal"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out,
            "ray,status,t,t_exit,id,sub,ngx,ngy,ngz\n"
            "0,hit,4,5,0,-1,-1,0,0\n"
            "0,hit,19,19,1,0,-1,0,0\n"
            "0,hit,21,21,1,1,1,0,0\n");
  write("bad.json", R"({"primitives": [{"type": "ellipsoid", "center": [0, 0, 0], "radii": [4, 1, 1],
      "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 2]]}]})");
  const testing::CliRun b = run({"trace", "--scene", path("bad.json"), "--rays", path("r.csv")});
  EXPECT_EQ(b.code, 2);
  EXPECT_TRUE(b.out.empty());
  EXPECT_EQ(testing::line_count(b.err), 1u) << b.err;
  EXPECT_NE(b.err.find("primitives[0].rotation: rotation[2] is not unit length"), std::string::npos) << b.err;
  const testing::CliRun k = run({"trace", "--scene", path("s.json"), "--rays", path("r.csv"), "--kernel", "ellipsoid.nope"});
  EXPECT_EQ(k.code, 2);
  EXPECT_EQ(testing::line_count(k.err), 1u) << k.err;
}

}  // namespace
}  // namespace isect
