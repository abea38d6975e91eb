// General quadrics clipped by a box (quadric.fast, quadric.stable): hand-derived answers (a sphere,
// tangents, clipping by the box, a paraboloid's axis (linear), a cone's apex and rulings, (u, v)),
// degenerate shapes and NaN/inf, the registry, identical bits at every supported ISA and query on
// the distributions, the stable variant's error bound against the exact reference and the fast
// variant's degradation (far origins, huge and tiny boxes), agreement with sphere.stable,
// ellipsoid.stable and the cylinder reference on the same surfaces, the exact reference itself,
// reproducible distributions, the scene JSON (round trip and errors), mixed scenes with boxes,
// triangles, spheres and planes in every query mode, the Embree oracle (user geometry with the
// reference and kernel callbacks) at every entry point, and the command line.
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
#include "isect/raygen_quadric.h"
#include "isect/raygen_sphere.h"
#include "isect/reference.h"
#include "shape_test_support.h"
#include "ulp_errors.h"

namespace isect {
namespace {

constexpr std::uint64_t kSeed = 20261218;
constexpr const char* kNames[] = {"quadric.fast", "quadric.stable"};

using namespace testing;  // kNaN, variant, scene_of, one, trace, json_error: shape_test_support.h

SphereHitPair scalar(const char* name, const Ray& r, const Quadric& q) {
  return std::string(name) == "quadric.fast" ? intersect_quadric<QuadricFast>(r, q) : intersect_quadric<QuadricStable>(r, q);
}

Quadric make(std::array<float, 10> coef, glm::vec3 lo, glm::vec3 hi) {
  Quadric q;
  q.coef = coef;
  q.lo = lo;
  q.hi = hi;
  return q;
}

// x² + y² + z² − 1 in the box [−2, 2]³: the unit sphere.
const Quadric kUnit = make({1, 1, 1, 0, 0, 0, 0, 0, 0, -1}, glm::vec3(-2), glm::vec3(2));

// The sphere of centre c (on a 1/16 grid) and radius r (n/8) as a quadric, coefficients exact.
Quadric sphere_quadric(const Sphere& s, float box_half) {
  const double c[3] = {s.center.x, s.center.y, s.center.z};
  const double j = c[0] * c[0] + c[1] * c[1] + c[2] * c[2] - double(s.radius) * s.radius;
  Quadric q = make({1, 1, 1, 0, 0, 0, float(-2 * c[0]), float(-2 * c[1]), float(-2 * c[2]), float(j)},
                   s.center - glm::vec3(box_half * s.radius), s.center + glm::vec3(box_half * s.radius));
  EXPECT_EQ(double(q.coef[9]), j) << "not exact: " << io::describe(s);
  return q;
}

TEST(QuadricKernels, Registry) {
  for (const char* n : kNames) {
    EXPECT_EQ(variant(n).primitive, PrimitiveType::kQuadric);
    EXPECT_EQ(variant(n).family, "quadric");
    EXPECT_TRUE(variant(n).contract.isa_identical);
  }
  EXPECT_EQ(default_variant(PrimitiveType::kQuadric).name, "quadric.stable");
  EXPECT_EQ(primitive_name(PrimitiveType::kQuadric), "quadric");
  // The registry lists the quadric variants last, after cone.stable.
  std::vector<std::string_view> names;
  for (const Variant& v : variants()) names.push_back(v.name);
  const auto it = std::find(names.begin(), names.end(), "cone.stable");
  ASSERT_NE(it, names.end());
  ASSERT_EQ(names.end() - it, 3);
  EXPECT_EQ(it[1], "quadric.fast");
  EXPECT_EQ(it[2], "quadric.stable");
}

TEST(QuadricKernels, KnownAnswers) {
  for (const char* name : kNames) {
    SCOPED_TRACE(name);
    auto all = [&](const Quadric& q, const Ray& r) { return trace(name, scene_of(q), one(r), Query::kAll, kAllFields); };
    auto closest = [&](const Quadric& q, const Ray& r) {
      return trace(name, scene_of(q), one(r), Query::kClosest, kAllFields).hits;
    };
    // Through the centre along +x: roots 2 and 4, normals −x and +x; (u, v) on the y and z axes of
    // the box (the normal's largest component is x): the box centre, (1/2, 1/2).
    TraceResult a = all(kUnit, Ray{{-3, 0, 0}, {1, 0, 0}});
    ASSERT_EQ(a.all.size(), 2u);
    EXPECT_EQ(a.all[0].t, 2.0f);
    EXPECT_EQ(a.all[0].sub, 0);
    EXPECT_EQ(a.all[0].ng, glm::vec3(-1, 0, 0));
    EXPECT_EQ(a.all[0].u, 0.5f);
    EXPECT_EQ(a.all[0].v, 0.5f);
    EXPECT_EQ(a.all[1].t, 4.0f);
    EXPECT_EQ(a.all[1].sub, 1);
    EXPECT_EQ(a.all[1].ng, glm::vec3(1, 0, 0));
    // A direction that is not unit length: t stays the ray's own parameter.
    a = all(kUnit, Ray{{0, 0, 5}, {0, 0, -2}});
    ASSERT_EQ(a.all.size(), 2u);
    EXPECT_EQ(a.all[0].t, 2.0f);
    EXPECT_EQ(a.all[0].ng, glm::vec3(0, 0, 1));
    EXPECT_EQ(a.all[0].u, 0.5f);  // x axis (k = 2: u on x, v on y)
    EXPECT_EQ(a.all[1].t, 3.0f);
    // Tangent: x = 1 touches (1, 0, 0); one hit, sub 0, counted once.
    const Ray tangent{{1, -4, 0}, {0, 1, 0}};
    a = all(kUnit, tangent);
    ASSERT_EQ(a.all.size(), 1u);
    EXPECT_EQ(a.all[0].t, 4.0f);
    EXPECT_EQ(a.all[0].sub, 0);
    EXPECT_EQ(trace(name, scene_of(kUnit), one(tangent), Query::kCount, 0).hits.count[0], 1);
    // Clipped: the box keeps z ≥ 0 only, so from below the first root (z = −1) is cut away and the
    // second (z = 1) is the hit, sub 1.
    const Quadric upper = make(kUnit.coef, {-2, -2, 0}, {2, 2, 2});
    a = all(upper, Ray{{0, 0, -3}, {0, 0, 1}});
    ASSERT_EQ(a.all.size(), 1u);
    EXPECT_EQ(a.all[0].t, 4.0f);
    EXPECT_EQ(a.all[0].sub, 1);
    // Clipped on a face exactly: the box ends at z = 0, where the ray x = −1 touches the sphere.
    const Quadric cut = make(kUnit.coef, {-2, -2, -2}, {2, 2, 0});
    a = all(cut, Ray{{-1, 0, -3}, {0, 0, 1}});
    ASSERT_EQ(a.all.size(), 1u);
    EXPECT_EQ(a.all[0].t, 3.0f);
    // Origin on the surface: the root t = 0 is a hit (closed segment); from inside: the exit, sub 1.
    HitBuffer h = closest(kUnit, Ray{{0, 1, 0}, {0, -1, 0}});
    ASSERT_EQ(h.status[0], kHit);
    EXPECT_EQ(h.t[0], 0.0f);
    EXPECT_EQ(h.sub[0], 0);
    h = closest(kUnit, Ray{{0, 0, 0}, {0, 1, 0}});
    ASSERT_EQ(h.status[0], kHit);
    EXPECT_EQ(h.t[0], 1.0f);
    EXPECT_EQ(h.sub[0], 1);
    // A paraboloid z = x² + y² along its axis: Q is linear along the ray (a = 0), one root −c/b.
    const Quadric para = gen::dyadic_quadric(gen::QuadricKind::kParaboloid, {0, 0, 0}, 0, 2.0f);
    a = all(para, Ray{{0.5f, 0, -3}, {0, 0, 1}});
    ASSERT_EQ(a.all.size(), 1u);
    EXPECT_EQ(a.all[0].t, 3.25f);
    EXPECT_EQ(a.all[0].sub, 0);
    // Normal ∇Q = (2x, 2y, −1) = (1, 0, −1)/√2 at (1/2, 0, 1/4).
    EXPECT_NEAR(a.all[0].ng.x, 0.70710678f, 1e-7f);
    EXPECT_NEAR(a.all[0].ng.z, -0.70710678f, 1e-7f);
    // A cone x² + y² = z² through its apex along the axis: a double root at the singular point,
    // normal −d/|d|.
    const Quadric cone = gen::dyadic_quadric(gen::QuadricKind::kCone, {0, 0, 0}, 0, 2.0f);
    a = all(cone, Ray{{0, 0, -3}, {0, 0, 2}});
    ASSERT_EQ(a.all.size(), 1u);
    EXPECT_EQ(a.all[0].t, 1.5f);
    EXPECT_EQ(a.all[0].ng, glm::vec3(0, 0, -1));
    // Along a ruling of the cone the line lies in the surface (a = b = c = 0): a miss.
    EXPECT_EQ(closest(cone, Ray{{-3, 0, -3}, {1, 0, 1}}).status[0], kMiss);
    // A hyperboloid of one sheet x² + y² − z² = 1, through its waist: two roots, normals radial.
    const Quadric hyp = gen::dyadic_quadric(gen::QuadricKind::kHyperboloid1, {0, 0, 0}, 0, 2.0f);
    a = all(hyp, Ray{{-3, 0, 0}, {1, 0, 0}});
    ASSERT_EQ(a.all.size(), 2u);
    EXPECT_EQ(a.all[0].t, 2.0f);
    EXPECT_EQ(a.all[1].t, 4.0f);
    EXPECT_EQ(a.all[0].ng, glm::vec3(-1, 0, 0));
    // Inside the tube the ray along the axis never meets it (Q = −1 − z² < 0).
    EXPECT_EQ(closest(hyp, Ray{{0, 0, -3}, {0, 0, 1}}).status[0], kMiss);
  }
  // One ulp outside the tangent misses (the stable variant; the fast one rounds b² − 4ac at the
  // origin's magnitude and may call it tangent).
  EXPECT_EQ(trace("quadric.stable", scene_of(kUnit), one(Ray{{std::nextafter(1.0f, 2.0f), -4, 0}, {0, 1, 0}}), Query::kAny,
                  0)
                .hits.status[0],
            kMiss);
}

TEST(QuadricKernels, DegenerateAndInvalid) {
  Quadric constant = kUnit;
  for (std::size_t i = 0; i < 9; ++i) constant.coef[i] = 0.0f;
  Quadric nan_coef = kUnit;
  nan_coef.coef[9] = kNaN;
  Quadric inf_box = kUnit;
  inf_box.hi.y = __builtin_inff();
  Quadric inverted = kUnit;
  inverted.lo.x = 3.0f;
  const Ray ray{{-3, 0, 0}, {1, 0, 0}};
  for (const Quadric& q : {constant, nan_coef, inf_box, inverted}) {
    EXPECT_TRUE(is_degenerate(q)) << io::describe(q);
    EXPECT_EQ(ref::quadric(ray, q).status, kMiss);
    for (const char* name : kNames) {
      EXPECT_EQ(trace(name, scene_of(q), one(ray), Query::kClosest, kAllFields).hits.status[0], kMiss) << name;
      const SphereHitPair p = scalar(name, ray, q);
      EXPECT_FALSE(p.hit[0] || p.hit[1]);
    }
  }
  // A point quadric (x² + y² + z² = 0) is not degenerate: a ray exactly through the point is a
  // tangent hit; any other ray misses.
  const Quadric point = make({1, 1, 1, 0, 0, 0, 0, 0, 0, 0}, glm::vec3(-1), glm::vec3(1));
  EXPECT_FALSE(is_degenerate(point));
  const ref::ExactQuadricHit px = ref::quadric(ray, point);
  EXPECT_EQ(px.status, kHit);
  EXPECT_TRUE(px.tangent);
  EXPECT_EQ(px.t, 3.0f);
  EXPECT_EQ(px.ng, glm::vec3(-1, 0, 0));  // singular: −d/|d|
  // A flat box is a proper clip: the plane x = 0 with the box flat in x.
  const Quadric flat = make({0, 0, 0, 0, 0, 0, 1, 0, 0, 0}, {0, -1, -1}, {0, 1, 1});
  for (const char* name : kNames) {
    SCOPED_TRACE(name);
    EXPECT_EQ(trace(name, scene_of(point), one(ray), Query::kClosest, kFieldT).hits.t[0], 3.0f);
    const HitBuffer f = trace(name, scene_of(flat), one(ray), Query::kClosest, kAllFields).hits;
    ASSERT_EQ(f.status[0], kHit);
    EXPECT_EQ(f.t[0], 3.0f);
    EXPECT_EQ(f.ng[0][0], 1.0f);
    // Invalid rays are flagged invalid; zero and subnormal directions miss.
    for (const Ray& bad : {Ray{{kNaN, 0, 0}, {1, 0, 0}}, Ray{{0, 0, 0}, {1, 0, 0}, 2, 1}, Ray{{0, 0, 0}, {0, __builtin_inff(), 0}}})
      EXPECT_EQ(trace(name, scene_of(kUnit), one(bad), Query::kClosest, kAllFields).hits.status[0], kInvalid);
    for (const Ray& zero : {Ray{{-3, 0, 0}, {0, 0, 0}}, Ray{{-3, 0, 0}, {0x1p-140f, 0, 0}}})
      EXPECT_EQ(trace(name, scene_of(kUnit), one(zero), Query::kClosest, kAllFields).hits.status[0], kMiss);
  }
  EXPECT_EQ(ref::quadric(Ray{{kNaN, 0, 0}, {1, 0, 0}}, kUnit).status, kInvalid);
}

TEST(QuadricKernels, ScalarEntryPointsMatchTheTrace) {
  for (gen::Dist d : {gen::Dist::kTargeted, gen::Dist::kGrazing, gen::Dist::kAxis}) {
    const Quadric q = gen::quadric_for(d, kSeed, 3);
    for (std::uint64_t i = 0; i < 64; ++i) {
      const Ray r = gen::quadric_ray(d, kSeed, 3 * gen::kRaysPerPrimitive + i, q);
      for (const char* name : kNames) {
        const SphereHitPair a = scalar(name, r, q);
        const TraceResult res = trace(name, scene_of(q), one(r), Query::kAll, kAllFields);
        ASSERT_EQ(res.all.size(), static_cast<std::size_t>(a.hit[0] + a.hit[1])) << name << " " << io::describe(r);
        std::size_t k = 0;
        for (int root = 0; root < 2; ++root) {
          if (!a.hit[root]) continue;
          EXPECT_EQ(res.all[k].sub, root);
          EXPECT_EQ(std::bit_cast<std::uint32_t>(res.all[k].t), std::bit_cast<std::uint32_t>(a.t[root]));
          EXPECT_EQ(std::bit_cast<std::uint32_t>(res.all[k].u), std::bit_cast<std::uint32_t>(a.u[root]));
          EXPECT_EQ(std::bit_cast<std::uint32_t>(res.all[k].v), std::bit_cast<std::uint32_t>(a.v[root]));
          EXPECT_EQ(res.all[k].ng, a.ng[root]);
          ++k;
        }
      }
    }
  }
}

TEST(QuadricKernels, IdenticalBitsAtEveryIsaAndQuery) {
  testing::expect_identical_bits_at_every_isa(
      kNames, kSeed, {.blocks = 4, .rays = 100, .report_skipped = true, .status_names_prim = false, .t_names_case = true},
      gen::quadric_for, gen::quadric_ray);
}

// Coefficients that the kernel's shift to the box centre keeps exact: every product and sum of
// broadcast_quadric fits double's 53 bits, checked by redoing the shift in long double.
bool exact_shift(const Quadric& q) {
  const long double m[3] = {(static_cast<long double>(q.lo.x) + q.hi.x) / 2, (static_cast<long double>(q.lo.y) + q.hi.y) / 2,
                            (static_cast<long double>(q.lo.z) + q.hi.z) / 2};
  const auto& c = q.coef;
  const long double j = m[0] * (c[0] * m[0] + c[3] * m[1] + c[4] * m[2] + c[6]) + m[1] * (c[1] * m[1] + c[5] * m[2] + c[7]) +
                        m[2] * (c[2] * m[2] + c[8]) + c[9];
  return static_cast<long double>(static_cast<float>(j)) == j &&
         static_cast<long double>(static_cast<float>(m[0])) == m[0] && static_cast<long double>(static_cast<float>(m[1])) == m[1] &&
         static_cast<long double>(static_cast<float>(m[2])) == m[2];
}

// The conditions of quadric_stable.h's bound, from the float inputs and the exact answer.
bool well_conditioned(const Ray& r, const Quadric& q, const ref::ExactQuadricHit& x) {
  if (x.status != kHit || !((x.sub == 0 ? x.cos0 : x.cos1) >= 0.25) || std::fabs(x.t) < 0x1p-100f) return false;
  if (r.tnear != 0.0f || r.tfar != kMaxFloat || !exact_shift(q)) return false;
  double size = 0;
  for (int a = 0; a < 3; ++a) size = std::max(size, double(q.hi[a]) - q.lo[a]);
  if (!(size > 0)) return false;
  double dist2 = 0;
  bool inside = true;
  for (int a = 0; a < 3; ++a) {
    const double o = r.org[a], m = (double(q.lo[a]) + q.hi[a]) / 2;
    dist2 += (o - m) * (o - m);
    inside = inside && o >= q.lo[a] && o <= q.hi[a];
    // The hit point at least 2^-10 box sizes inside every face.
    const double p = o + double(x.t) * canonical_dir(r.dir[a]);
    if (!(p >= q.lo[a] + 0x1p-10 * size && p <= q.hi[a] - 0x1p-10 * size)) return false;
  }
  const double dist = std::sqrt(dist2);
  return !inside && dist >= size && dist <= 0x1p12 * size;
}

using Errors = testing::UlpErrors;

// The stable bound on the distributions' well-conditioned hits; fast measured on the same cases.
TEST(QuadricKernels, StableWithinItsBoundOfTheExactReference) {
  Errors stable, fast;
  for (gen::Dist d : {gen::Dist::kUniform, gen::Dist::kTargeted, gen::Dist::kFar, gen::Dist::kScale, gen::Dist::kAxis}) {
    for (std::uint64_t block = 0; block < 16; ++block) {
      const Quadric prim = gen::quadric_for(d, kSeed, block);
      const std::size_t n = 64;
      RayBatch rays(n);
      for (std::size_t i = 0; i < n; ++i) rays.set(i, gen::quadric_ray(d, kSeed, block * gen::kRaysPerPrimitive + i, prim));
      const TraceResult s = trace("quadric.stable", scene_of(prim), rays, Query::kClosest, kFieldT | kFieldId);
      const TraceResult f = trace("quadric.fast", scene_of(prim), rays, Query::kClosest, kFieldT | kFieldId);
      for (std::size_t i = 0; i < n; ++i) {
        const Ray r = rays.get(i);
        const ref::ExactQuadricHit x = ref::quadric(r, prim);
        if (!well_conditioned(r, prim, x)) continue;
        stable.add(s.hits.status[i] == kHit, s.hits.t[i], x.t);
        fast.add(f.hits.status[i] == kHit, f.hits.t[i], x.t);
        ASSERT_EQ(s.hits.status[i], kHit) << gen::dist_name(d) << " seed " << kSeed << ": " << io::describe(r) << " vs "
                                          << io::describe(prim);
        ASSERT_LE(std::llabs(ref::ulp_diff(s.hits.t[i], x.t)), kQuadricStableMaxUlp)
            << gen::dist_name(d) << " seed " << kSeed << ": " << io::describe(r) << " vs " << io::describe(prim) << " t "
            << s.hits.t[i] << " exact " << x.t;
      }
    }
  }
  EXPECT_GT(stable.n, 300u);
  std::printf("well-conditioned hits: %zu; quadric.stable worst %lld ulp (median %lld); quadric.fast worst %lld ulp "
              "(median %lld), %zu missed\n",
              stable.n, static_cast<long long>(stable.worst), static_cast<long long>(stable.median()),
              static_cast<long long>(fast.worst), static_cast<long long>(fast.median()), fast.misses);
}

// The fast variant's degradation, measured against the exact reference on dyadic shapes (sphere,
// hyperboloid of one sheet, paraboloid) centred away from the world origin, with rays aimed at
// points inside them from 2^k box sizes away (k ≤ 12, the bound's range), for tiny, unit and huge
// sizes: the stable variant keeps its bound at every distance, the fast one does not.
TEST(QuadricKernels, FastDegradesWithDistanceStableDoesNot) {
  std::printf("%-34s %10s %10s %10s %10s %8s\n", "case", "stable max", "stable med", "fast max", "fast med", "fast miss");
  std::int64_t fast_far = 0;
  for (int k : {1, 4, 8, 10, 12}) {
    for (int e : {-20, 0, 20}) {
      Errors st, fa;
      for (gen::QuadricKind kind : {gen::QuadricKind::kSphere, gen::QuadricKind::kHyperboloid1, gen::QuadricKind::kParaboloid}) {
        const double s = std::ldexp(1.0, e);
        const glm::vec3 c(static_cast<float>(1000 * s), static_cast<float>(-500 * s), static_cast<float>(250 * s));
        const Quadric q = gen::dyadic_quadric(kind, c, e, 1.5f);
        for (std::uint64_t j = 0; j < 24; ++j) {
          const glm::dvec3 u = glm::normalize(glm::dvec3(std::sin(j * 1.3 + 0.2), std::cos(j * 0.7), std::sin(j * 2.9 - 1.0)));
          const glm::dvec3 o = glm::dvec3(c) + u * (std::ldexp(1.0, k) * 3 * s);
          // A point on the local z axis (inside each of the three shapes' surfaces' hulls), offset
          // a little so the rays differ.
          const glm::dvec3 target = glm::dvec3(c) + glm::dvec3(0.2 * std::cos(j * 1.1), 0.2 * std::sin(j * 0.5), 0.5) * s;
          const Ray r{glm::vec3(o), glm::vec3(glm::normalize(target - o))};
          const ref::ExactQuadricHit x = ref::quadric(r, q);
          if (!well_conditioned(r, q, x)) continue;
          const SphereHitPair sh = intersect_quadric<QuadricStable>(r, q);
          const SphereHitPair fh = intersect_quadric<QuadricFast>(r, q);
          const int sk = x.sub;
          st.add(sh.hit[sk], sh.t[sk], x.t);
          fa.add(fh.hit[sk], fh.t[sk], x.t);
          ASSERT_TRUE(sh.hit[sk]) << "2^" << k << " sizes away, 2^" << e << ": " << io::describe(r) << " vs " << io::describe(q);
          ASSERT_LE(std::llabs(ref::ulp_diff(sh.t[sk], x.t)), kQuadricStableMaxUlp)
              << "2^" << k << " sizes away, 2^" << e << ": " << io::describe(r) << " vs " << io::describe(q);
        }
      }
      ASSERT_GT(st.n, 16u) << k << " " << e;
      char name[64];
      std::snprintf(name, sizeof name, "2^%d box sizes, size 2^%d", k, e);
      std::printf("%-34s %10lld %10lld %10lld %10lld %8zu\n", name, static_cast<long long>(st.worst),
                  static_cast<long long>(st.median()), static_cast<long long>(fa.worst), static_cast<long long>(fa.median()),
                  fa.misses);
      if (k == 12) fast_far = std::max(fast_far, fa.median() + static_cast<std::int64_t>(fa.misses));
    }
  }
  // The measurement discriminates: 2^12 box sizes away the fast variant is far outside the bound.
  EXPECT_GT(fast_far, 100);
}

// A sphere (ellipsoid, cylinder) written as a quadric is the same surface: the exact references
// agree bit for bit, and on well-conditioned rays the stable kernels agree within their bounds.
TEST(QuadricKernels, AgreesWithTheDedicatedShapes) {
  std::int64_t worst_sphere = 0, worst_ellipsoid = 0;
  std::size_t compared = 0;
  for (gen::Dist d : {gen::Dist::kTargeted, gen::Dist::kGrazing, gen::Dist::kFar, gen::Dist::kInside}) {
    for (std::uint64_t b = 0; b < 8; ++b) {
      // A dyadic sphere: centre on a 1/16 grid, radius n/8.
      const Sphere sp{glm::vec3(float((int(b) * 37 % 97) - 48) / 16, float((int(b) * 53 % 89) - 44) / 16, float(int(b) - 4) / 16),
                      float(1 + (b * 5) % 15) / 8};
      const Quadric q = sphere_quadric(sp, 1.5f);
      Ellipsoid el;
      el.center = sp.center;
      el.radii = glm::vec3(sp.radius);
      for (std::uint64_t i = 0; i < 64; ++i) {
        const Ray r = gen::sphere_ray(d, kSeed, b * gen::kRaysPerPrimitive + i, sp);
        const ref::ExactSphereHit xs = ref::sphere(r, sp);
        const ref::ExactQuadricHit xq = ref::quadric(r, q);
        ASSERT_EQ(xs.status, xq.status) << gen::dist_name(d) << ": " << io::describe(r) << " vs " << io::describe(sp);
        if (xs.status != kHit) continue;
        ASSERT_EQ(xs.sub, xq.sub) << io::describe(r);
        ASSERT_EQ(xs.t, xq.t) << io::describe(r);
        ASSERT_EQ(xs.tangent, xq.tangent) << io::describe(r);
        if (!well_conditioned(r, q, xq)) continue;
        const SphereHitPair s = intersect_sphere<SphereStable>(r, sp), g = intersect_quadric<QuadricStable>(r, q);
        const SphereHitPair e = intersect_ellipsoid<EllipsoidStable>(r, el);
        const int k = xq.sub;
        ASSERT_TRUE(s.hit[k] && g.hit[k] && e.hit[k]) << io::describe(r);
        worst_sphere = std::max<std::int64_t>(worst_sphere, std::llabs(ref::ulp_diff(s.t[k], g.t[k])));
        worst_ellipsoid = std::max<std::int64_t>(worst_ellipsoid, std::llabs(ref::ulp_diff(e.t[k], g.t[k])));
        ++compared;
        // The same t gives the same point, so the same normal up to double rounding.
        if (s.t[k] == g.t[k])
          for (int a = 0; a < 3; ++a) EXPECT_NEAR(g.ng[k][a], s.ng[k][a], 1e-6f) << io::describe(r);
      }
    }
  }
  EXPECT_GT(compared, 50u);
  EXPECT_LE(worst_sphere, 2 * kQuadricStableMaxUlp);
  EXPECT_LE(worst_ellipsoid, kQuadricStableMaxUlp + kEllipsoidStableMaxUlp);
  // An open cylinder of radius 1/2 about the z axis through (1, 2, ·), 0 ≤ z ≤ 3, as
  // (x − 1)² + (y − 2)² − 1/4 clipped to the box z ∈ [0, 3]: the side's exact roots coincide, and
  // on well-conditioned rays cylinder.stable and quadric.stable agree within their bounds.
  const Cylinder cyl{{1, 2, 0}, {1, 2, 3}, 0.5f, false};
  const Quadric cq = make({1, 1, 0, 0, 0, 0, -2, -4, 0, 4.75f}, {0, 1, 0}, {2, 3, 3});
  std::size_t hits = 0, cyl_compared = 0;
  for (std::uint64_t i = 0; i < 256; ++i) {
    const double a = 0.37 * double(i), h = 0.011 * double(i % 256);
    const Ray r{{float(1 + 4 * std::cos(a)), float(2 + 4 * std::sin(a)), float(h)},
                {float(-std::cos(a) + 0.1 * std::sin(3 * a)), float(-std::sin(a)), float(0.3 * std::cos(5 * a))}};
    const ref::ExactCylinderHit xc = ref::cylinder(r, cyl);
    const ref::ExactQuadricHit xq = ref::quadric(r, cq);
    ASSERT_EQ(xc.status, xq.status) << io::describe(r);
    if (xc.status != kHit) continue;
    ++hits;
    EXPECT_EQ(xc.t, xq.t) << io::describe(r);
    EXPECT_EQ(xc.sub, xq.sub) << io::describe(r);
    if (!well_conditioned(r, cq, xq)) continue;
    const CylinderHit c = intersect_cylinder<CylinderStable>(r, cyl);
    const SphereHitPair g = intersect_quadric<QuadricStable>(r, cq);
    ASSERT_TRUE(c.hit && g.hit[xq.sub]) << io::describe(r);
    EXPECT_EQ(c.sub, xq.sub) << io::describe(r);
    EXPECT_LE(std::llabs(ref::ulp_diff(c.t, g.t[xq.sub])), 2 * kQuadricStableMaxUlp) << io::describe(r);
    ++cyl_compared;
  }
  EXPECT_GT(hits, 50u);
  EXPECT_GT(cyl_compared, 20u);
}

TEST(QuadricReference, ExactDecisionsAndRounding) {
  // Tangent exactly (Δ = 0), one ulp outside, rational roots, irrational roots, box faces.
  ref::ExactQuadricHit h = ref::quadric(Ray{{1, -4, 0}, {0, 1, 0}}, kUnit);
  EXPECT_EQ(h.status, kHit);
  EXPECT_TRUE(h.tangent);
  EXPECT_EQ(h.count, 1);
  EXPECT_EQ(h.t, 4.0f);
  EXPECT_EQ(h.ng, glm::vec3(1, 0, 0));
  EXPECT_EQ(h.cos0, 0.0);
  h = ref::quadric(Ray{{std::nextafter(1.0f, 2.0f), -4, 0}, {0, 1, 0}}, kUnit);
  EXPECT_EQ(h.status, kMiss);
  EXPECT_FALSE(h.real_roots);
  h = ref::quadric(Ray{{-3, 0, 0}, {1, 0, 0}}, kUnit);
  EXPECT_EQ(h.count, 2);
  EXPECT_EQ(h.t0, 2.0f);
  EXPECT_EQ(h.t1, 4.0f);
  EXPECT_EQ(h.cos0, 1.0);
  // An irrational root, 3 − √(3/4): correctly rounded (checked against long double).
  h = ref::quadric(Ray{{-3, 0.5f, 0}, {1, 0, 0}}, kUnit);
  ASSERT_EQ(h.status, kHit);
  EXPECT_EQ(h.t, static_cast<float>(3.0L - std::sqrt(0.75L)));
  // A negative leading coefficient (−Q): the same roots, in the same order, normals flipped.
  Quadric neg = kUnit;
  for (float& k : neg.coef) k = -k;
  const ref::ExactQuadricHit hn = ref::quadric(Ray{{-3, 0, 0}, {1, 0, 0}}, neg);
  EXPECT_EQ(hn.t0, 2.0f);
  EXPECT_EQ(hn.t1, 4.0f);
  EXPECT_EQ(hn.n0, glm::vec3(1, 0, 0));
  // A root exactly on a face of the box is inside (closed box) and flagged.
  const Quadric cut = make(kUnit.coef, {-2, -2, -2}, {2, 2, 0});
  h = ref::quadric(Ray{{-1, 0, -3}, {0, 0, 1}}, cut);  // tangent at (−1, 0, 0), on the face z = 0
  EXPECT_EQ(h.status, kHit);
  EXPECT_TRUE(h.on_box);
  EXPECT_EQ(h.t, 3.0f);
  // One ulp beyond the face: the root's point leaves the box.
  const Quadric cut2 = make(kUnit.coef, {-2, -2, -2}, {2, 2, -0x1p-24f});
  EXPECT_EQ(ref::quadric(Ray{{-1, 0, -3}, {0, 0, 1}}, cut2).status, kMiss);
  // The linear case: a paraboloid along its axis; segment ends exactly at the root.
  const Quadric para = gen::dyadic_quadric(gen::QuadricKind::kParaboloid, {0, 0, 0}, 0, 2.0f);
  h = ref::quadric(Ray{{0.5f, 0, -3}, {0, 0, 1}, 0, 3.25f}, para);
  EXPECT_TRUE(h.linear);
  EXPECT_EQ(h.status, kHit);
  EXPECT_EQ(h.t, 3.25f);
  EXPECT_EQ(ref::quadric(Ray{{0.5f, 0, -3}, {0, 0, 1}, 0, std::nextafter(3.25f, 0.0f)}, para).status, kMiss);
  // Line in the surface: no answer, a miss.
  const Quadric cone = gen::dyadic_quadric(gen::QuadricKind::kCone, {0, 0, 0}, 0, 2.0f);
  EXPECT_EQ(ref::quadric(Ray{{-3, 0, -3}, {1, 0, 1}}, cone).status, kMiss);
}

TEST(QuadricRaygen, ReproducibleAndCoversTheCases) {
  std::size_t tangent = 0, linear = 0, on_box = 0, hits = 0, rays = 0, start_on = 0, kinds_hit[16] = {};
  for (gen::Dist d : gen::kAllDists) {
    for (std::uint64_t b = 0; b < 12; ++b) {
      const Quadric q = gen::quadric_for(d, kSeed, b);
      const Quadric again = gen::quadric_for(d, kSeed, b);
      ASSERT_EQ(std::memcmp(&q, &again, sizeof q), 0);
      for (std::uint64_t i = 0; i < 16; ++i) {
        const Ray r = gen::quadric_ray(d, kSeed, b * gen::kRaysPerPrimitive + i, q);
        const Ray r2 = gen::quadric_ray(d, kSeed, b * gen::kRaysPerPrimitive + i, q);
        ASSERT_EQ(std::memcmp(&r, &r2, sizeof r), 0);
        const ref::ExactQuadricHit x = ref::quadric(r, q);
        ++rays;
        if (d == gen::Dist::kInvalid) {
          EXPECT_EQ(x.status, kInvalid);
          continue;
        }
        hits += x.status == kHit;
        tangent += x.status == kHit && x.tangent;
        linear += x.status == kHit && x.linear;
        on_box += x.on_box;
        start_on += x.status == kHit && x.t == 0.0f;
      }
    }
  }
  for (int k = 0; k < static_cast<int>(gen::QuadricKind::kCount); ++k) {
    const Quadric q = gen::dyadic_quadric(static_cast<gen::QuadricKind>(k), {0.5f, -0.25f, 1}, 0, 1.5f);
    EXPECT_FALSE(is_degenerate(q)) << gen::quadric_kind_name(static_cast<gen::QuadricKind>(k));
    for (std::uint64_t i = 0; i < 32; ++i)
      kinds_hit[k] += ref::quadric(gen::quadric_ray(gen::Dist::kTargeted, kSeed, i, q), q).status == kHit;
    EXPECT_GT(kinds_hit[k], 0u) << gen::quadric_kind_name(static_cast<gen::QuadricKind>(k));
  }
  std::printf("%zu rays: %zu hits, %zu tangent, %zu linear, %zu on a box face, %zu at t = 0\n", rays, hits, tangent, linear,
              on_box, start_on);
  EXPECT_GT(hits, rays / 5);
  EXPECT_GT(tangent, 0u);
  EXPECT_GT(linear, 0u);
  EXPECT_GT(start_on, 0u);
}

TEST(QuadricScene, JsonRoundTripAndErrors) {
  const std::string text = R"({"primitives": [
      {"type": "sphere", "center": [0, 0, 0], "radius": 1},
      {"type": "quadric", "coefficients": [1, 1, -1, 0, 0, 0, 0, 0, 0, "-0x1p-4"], "lo": [-1, -1, -1], "hi": [1, 1, 1]},
      {"type": "quadric", "coefficients": [0, 0, 0, 0, 0, 0, 1, 0, 0, 0], "lo": [0, -1, -1], "hi": [0, 1, 1]}]})";
  const Scene s = io::parse_scene_json(text, "scene.json");
  ASSERT_EQ(s.quadrics.size(), 2u);
  EXPECT_EQ(s.quadrics.ids, (std::vector<std::int32_t>{1, 2}));
  EXPECT_EQ(s.quadrics.items[0].coef[9], -0.0625f);
  EXPECT_EQ(s.quadrics.items[0].coef[2], -1.0f);
  EXPECT_FALSE(is_degenerate(s.quadrics.items[1]));  // a plane in a flat box
  for (io::FloatFormat f : {io::FloatFormat::kShortest, io::FloatFormat::kHex}) {
    const Scene back = io::parse_scene_json(io::format_scene_json(s, f), "back.json");
    EXPECT_EQ(io::format_scene_json(back, io::FloatFormat::kHex), io::format_scene_json(s, io::FloatFormat::kHex));
    EXPECT_EQ(back.quadrics.ids, s.quadrics.ids);
  }
  const std::string head = R"({"primitives": [{"type": "quadric", )";
  const std::string box = R"("lo": [-1, -1, -1], "hi": [1, 1, 1])";
  EXPECT_EQ(json_error(head + R"("coefficients": [0, 0, 0, 0, 0, 0, 0, 0, 0, 1], )" + box + "}]}"),
            "s.json: primitives[0].coefficients: every quadratic and linear coefficient (A ... I) is zero");
  EXPECT_EQ(json_error(head + R"("coefficients": [1, 1, 1, 0, 0, 0, 0, 0, 0, -1], "lo": [-1, 2, -1], "hi": [1, 1, 1]}]})"),
            "s.json: primitives[0].hi: hi[1] is below lo[1]");
  const std::string size = json_error(head + R"("coefficients": [1, 1, 1, 0, 0, 0, 0, 0, -1], )" + box + "}]}");
  EXPECT_EQ(size, "s.json: primitives[0].coefficients: expected 10 elements, got 9") << size;
  const std::string nan = json_error(head + R"("coefficients": [1, 1, 1, 0, "nan", 0, 0, 0, 0, -1], )" + box + "}]}");
  EXPECT_EQ(nan.rfind("s.json: primitives[0].coefficients[4]: ", 0), 0u) << nan;
  const std::string inf = json_error(head + R"("coefficients": [1, 1, 1, 0, 0, 0, 0, 0, 0, -1], "lo": [-1, -1, "-inf"], "hi": [1, 1, 1]}]})");
  EXPECT_EQ(inf.rfind("s.json: primitives[0].lo[2]: ", 0), 0u) << inf;
  const std::string lo = json_error(head + R"("coefficients": [1, 1, 1, 0, 0, 0, 0, 0, 0, -1], "lo": [-1, -1], "hi": [1, 1, 1]}]})");
  EXPECT_EQ(lo.rfind("s.json: primitives[0].lo: ", 0), 0u) << lo;
  EXPECT_EQ(json_error(head + R"("coefficients": [1, 1, 1, 0, 0, 0, 0, 0, 0, -1], "lo": [-1, -1, -1]}]})"),
            "s.json: primitives[0].hi: missing field");
  const std::string key = json_error(head + R"("coefficients": [1, 1, 1, 0, 0, 0, 0, 0, 0, -1], )" + box + R"(, "radius": 1}]})");
  EXPECT_EQ(key.rfind("s.json: primitives[0].radius: unknown key for quadric", 0), 0u) << key;
  const std::string text_coef = json_error(head + R"("coefficients": "1 1 1", )" + box + "}]}");
  EXPECT_EQ(text_coef.rfind("s.json: primitives[0].coefficients: ", 0), 0u) << text_coef;
  EXPECT_EQ(io::describe(kUnit).rfind("quadric coefficients=(0x1p+0,0x1p+0,0x1p+0,0x0p+0,", 0), 0u) << io::describe(kUnit);
}

TEST(QuadricScene, MixedSceneEveryQueryAndIsa) {
  // Along +x from x = −20: box [−16, −15] (t 4 … 5), sphere r 1 at x = −10 (t 9, 11), the
  // hyperboloid x² + y² − z² = 1 in [−2, 2]³ (t 19, 21), triangle at x = 3 (t 23), plane x = 6 (t 26).
  Scene s;
  s.add(Box{{-16, -1, -1}, {-15, 1, 1}});
  s.add(Sphere{{-10, 0, 0}, 1});
  s.add(gen::dyadic_quadric(gen::QuadricKind::kHyperboloid1, {0, 0, 0}, 0, 2.0f));
  s.add(Triangle{{3, -2, -2}, {3, 2, -2}, {3, 0, 2}});
  s.add(Plane{{1, 0, 0}, 6});
  RayBatch rays(3);
  rays.set(0, Ray{{-20, 0, 0}, {1, 0, 0}});
  rays.set(1, Ray{{-20, 0, 0}, {1, 0, 0}, 12, 20});  // only the quadric's first root
  rays.set(2, Ray{{0, 0, 0}, {1, 0, 0}, 0, 4});      // from inside the tube: its second root
  for (Isa isa : kAllIsas) {
    if (!isa_supported(isa)) continue;
    for (const char* qk : kNames) {
      const Variant* chosen[] = {&variant(qk), &variant("sphere.naive")};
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
      EXPECT_EQ(n.hits.count[0], 7);  // box, two sphere roots, two quadric roots, triangle, plane
      EXPECT_EQ(n.hits.count[1], 1);
      EXPECT_EQ(n.hits.count[2], 2);  // the quadric's second root and the triangle at t 3
      EXPECT_EQ(any.hits.status[1], kHit);
      std::vector<std::tuple<float, std::int32_t, std::int32_t>> got;
      for (const HitRecord& h : a.all)
        if (h.ray == 0) got.push_back({h.t, h.id, h.sub});
      const std::vector<std::tuple<float, std::int32_t, std::int32_t>> want = {
          {4, 0, -1}, {9, 1, 0}, {11, 1, 1}, {19, 2, 0}, {21, 2, 1}, {23, 3, -1}, {26, 4, 0}};
      EXPECT_EQ(got, want) << isa_name(isa) << " " << qk;
    }
  }
}

TEST(QuadricEmbree, EveryEntryPointMatchesTheLibrary) {
  Scene s;
  s.add(gen::dyadic_quadric(gen::QuadricKind::kHyperboloid1, {0, 0, 0}, -1, 2.0f));
  s.add(gen::dyadic_quadric(gen::QuadricKind::kParaboloid, {0, 0, 8}, 0, 1.0f));
  s.add(gen::dyadic_quadric(gen::QuadricKind::kCone, {0.25f, 0, -6}, 0, 1.0f));
  const std::size_t n = 37;
  RayBatch rays(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float x = -0.45f + 0.025f * static_cast<float>(i);
    rays.set(i, Ray{{x, 0.125f, -20}, {0, 0, 1}});
  }
  rays.set(n - 1, Ray{{0.3f, 0, 0}, {0, 0, 1}, -30, 7});  // tnear < 0: split into two Embree rays
  const Variant* lib[] = {&variant("quadric.stable")};
  TraceResult want;
  trace_scene(s, rays, {Query::kClosest, kFieldT | kFieldId}, Isa::kScalar, lib, want);
  TraceResult want_any;
  trace_scene(s, rays, {Query::kAny, 0}, Isa::kScalar, lib, want_any);
  std::size_t want_hits = 0;
  for (std::size_t i = 0; i < n; ++i) want_hits += want.hits.status[i] == kHit;
  EXPECT_GT(want_hits, n / 2);
  embree::Device device("threads=1,verbose=0");
  for (const embree::CallbackTable* cb :
       {&embree::reference_callbacks(), &embree::robust_kernel_callbacks(), &embree::kernel_callbacks()}) {
    const embree::EmbreeScene es(device, s, *cb);
    EXPECT_FALSE(es.is_native(PrimitiveType::kQuadric));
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
      // The all query: records only for rays the library hits, each naming a root (0 or 1).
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
  // A quadric whose box leaves Embree's range is listed.
  Scene far;
  far.add(make(kUnit.coef, {1e19f, -1, -1}, {2e19f, 1, 1}));
  const embree::EmbreeScene ef(device, far, embree::reference_callbacks());
  ASSERT_EQ(ef.unrepresentable().size(), 1u);
  EXPECT_EQ(ef.unrepresentable()[0].type, PrimitiveType::kQuadric);
}

TEST(QuadricEmbree, AgreesWithTheExactReferenceOnTheDistributions) {
  // With the exact reference as the callback Embree reports exactly the reference's closest hits
  // (same t bits), whenever the ray and the box are representable.
  testing::expect_embree_agrees_with_the_exact_reference(kSeed, 5, gen::quadric_for, gen::quadric_ray, ref::quadric);
}

class QuadricCli : public testing::CliTest {
 protected:
  void write(const std::string& name, const std::string& text) const { std::ofstream(path(name)) << text; }
};

TEST_F(QuadricCli, TraceWithAKernelListAndBadScenes) {
  write("s.json", R"({"primitives": [{"type": "box", "lo": [-16, -1, -1], "hi": [-15, 1, 1]},
      {"type": "quadric", "coefficients": [1, 1, -1, 0, 0, 0, 0, 0, 0, -1], "lo": [-2, -2, -2], "hi": [2, 2, 2]}]})");
  write("r.csv", "-20,0,0,1,0,0\n");
  const testing::CliRun r = run({"trace", "--scene", path("s.json"), "--rays", path("r.csv"), "--query", "all", "--kernel",
                                 "quadric.fast,box.slab", "--fields", "t,id,normal"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out,
            "ray,status,t,t_exit,id,sub,ngx,ngy,ngz\n"
            "0,hit,4,5,0,-1,-1,0,0\n"
            "0,hit,19,19,1,0,-1,0,0\n"
            "0,hit,21,21,1,1,1,0,0\n");
  write("bad.json", R"({"primitives": [{"type": "quadric", "coefficients": [1, 1, -1, 0, 0, 0, 0, 0, 0],
      "lo": [-2, -2, -2], "hi": [2, 2, 2]}]})");
  const testing::CliRun b = run({"trace", "--scene", path("bad.json"), "--rays", path("r.csv")});
  EXPECT_EQ(b.code, 2);
  EXPECT_TRUE(b.out.empty());
  EXPECT_EQ(testing::line_count(b.err), 1u) << b.err;
  EXPECT_NE(b.err.find("primitives[0].coefficients: expected 10 elements, got 9"), std::string::npos) << b.err;
  const testing::CliRun k = run({"trace", "--scene", path("s.json"), "--rays", path("r.csv"), "--kernel", "quadric.nope"});
  EXPECT_EQ(k.code, 2);
  EXPECT_EQ(testing::line_count(k.err), 1u) << k.err;
  // `isect list` names both variants.
  const testing::CliRun l = run({"list"});
  ASSERT_EQ(l.code, 0) << l.err;
  EXPECT_NE(l.out.find("quadric.fast"), std::string::npos);
  EXPECT_NE(l.out.find("quadric.stable"), std::string::npos);
  const testing::CliRun one_variant = run({"trace", "--scene", path("s.json"), "--rays", path("r.csv"), "--kernel", "quadric.stable"});
  EXPECT_EQ(one_variant.code, 0) << one_variant.err;
  // trace takes variant names only: `quadric` is the family's name, not a variant's.
  const testing::CliRun family = run({"trace", "--scene", path("s.json"), "--rays", path("r.csv"), "--kernel", "quadric"});
  EXPECT_EQ(family.code, 2);
  EXPECT_NE(family.err.find("unknown kernel 'quadric'"), std::string::npos) << family.err;
}

}  // namespace
}  // namespace isect
