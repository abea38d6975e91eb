// Cylinders (cylinder.fast, cylinder.stable): hand-derived answers (side roots, tangent rays, rays
// through the rim, parallel to the axis on and off the side, in a cap plane, origins inside and on
// the surface, open and capped, NaN/inf and degenerate cylinders), the registry, every query mode,
// identical bits at every supported ISA on the ray distributions, the stable variant's error bound
// against the exact reference (and the fast variant's degradation, printed), the exact reference
// itself, reproducible distributions, the scene JSON (round trip and errors), a mixed scene with
// boxes, triangles, spheres and disks in every query mode, and the Embree oracle (cylinders as user
// geometry) at every entry point.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "isect/dispatch.h"
#include "isect/embree/oracle.h"
#include "isect/io/describe.h"
#include "isect/io/error.h"
#include "isect/io/scene_json.h"
#include "isect/quadric.h"
#include "isect/raygen_cylinder.h"
#include "isect/reference.h"
#include "shape_test_support.h"

namespace isect {
namespace {

constexpr std::uint64_t kSeed = 20261218;
constexpr const char* kNames[] = {"cylinder.fast", "cylinder.stable"};

using namespace testing;  // kNaN, variant, scene_of, one, trace, json_error: shape_test_support.h

// Radius 5 around the z axis from z = 0 to z = 4: (3, 4, z) is on the side, (3, 4, 0) and (3, 4, 4)
// on the rims.
const Cylinder kCyl{{0, 0, 0}, {0, 0, 4}, 5, true};
const Cylinder kOpen{{0, 0, 0}, {0, 0, 4}, 5, false};

/// (t, sub) of every record of ray 0, in order.
std::vector<std::pair<float, std::int32_t>> pieces(const TraceResult& all) {
  std::vector<std::pair<float, std::int32_t>> out;
  for (const HitRecord& h : all.all)
    if (h.ray == 0) out.push_back({h.t, h.sub});
  return out;
}

using Pieces = std::vector<std::pair<float, std::int32_t>>;

TEST(CylinderKernels, Registry) {
  for (const char* n : kNames) {
    EXPECT_EQ(variant(n).primitive, PrimitiveType::kCylinder);
    EXPECT_EQ(variant(n).family, "quadric");
    EXPECT_TRUE(variant(n).contract.isa_identical);
  }
  EXPECT_EQ(default_variant(PrimitiveType::kCylinder).name, "cylinder.stable");
  EXPECT_EQ(primitive_name(PrimitiveType::kCylinder), "cylinder");
}

// Each known case: the pieces the all query lists (both variants, and the exact reference agrees).
void expect_pieces(const Cylinder& c, const Ray& r, const Pieces& want, const char* what) {
  for (const char* k : kNames) {
    const TraceResult a = trace(k, scene_of(c), one(r), Query::kAll, kAllFields);
    EXPECT_EQ(pieces(a), want) << k << " " << what;
    const TraceResult n = trace(k, scene_of(c), one(r), Query::kCount, 0);
    EXPECT_EQ(n.hits.count[0], static_cast<std::int32_t>(want.size())) << k << " " << what;
    const TraceResult cl = trace(k, scene_of(c), one(r), Query::kClosest, kAllFields);
    EXPECT_EQ(cl.hits.status[0], want.empty() ? kMiss : kHit) << k << " " << what;
    if (!want.empty()) {
      EXPECT_EQ(cl.hits.t[0], want[0].first) << k << " " << what;
      EXPECT_EQ(cl.hits.sub[0], want[0].second) << k << " " << what;
    }
  }
  const ref::ExactCylinderHit e = ref::cylinder(r, c);
  Pieces exact;
  for (int p = 0; p < 4; ++p)
    if (e.in[p]) exact.push_back({e.ts[p], p});
  std::sort(exact.begin(), exact.end());
  EXPECT_EQ(exact, want) << "reference " << what;
  EXPECT_EQ(e.count, static_cast<int>(want.size())) << what;
}

TEST(CylinderKernels, KnownAnswers) {
  // Across the side at half height: in at x = −5 (t 4), out at x = 5 (t 14).
  expect_pieces(kCyl, Ray{{-9, 0, 2}, {1, 0, 0}}, {{4, 0}, {14, 1}}, "across");
  // Tangent at (5, 0, 2): one root, sub 0 (the discriminant is exactly 0 in both variants).
  expect_pieces(kCyl, Ray{{5, -9, 2}, {0, 1, 0}}, {{9, 0}}, "tangent");
  // Parallel to the axis through the rim point (3, 4, ·): misses the side, hits both caps on their rims.
  expect_pieces(kCyl, Ray{{3, 4, 9}, {0, 0, -1}}, {{5, 3}, {9, 2}}, "rim, from above");
  expect_pieces(kCyl, Ray{{3, 4, -9}, {0, 0, 1}}, {{9, 2}, {13, 3}}, "on the side, parallel");
  expect_pieces(kOpen, Ray{{3, 4, -9}, {0, 0, 1}}, {}, "open, on the side, parallel");
  // Parallel inside the radius: both caps; outside: nothing.
  expect_pieces(kCyl, Ray{{1, 1, -1}, {0, 0, 2}}, {{0.5f, 2}, {2.5f, 3}}, "parallel inside");
  expect_pieces(kCyl, Ray{{6, 0, -1}, {0, 0, 1}}, {}, "parallel outside");
  // In the plane of cap 0 (d·â = 0): the caps are missed, the side is met on its rim (axial 0).
  expect_pieces(kCyl, Ray{{-9, 0, 0}, {1, 0, 0}}, {{4, 0}, {14, 1}}, "in the cap plane");
  // Through the side and out through a cap, and an origin inside (open: only the exiting root).
  expect_pieces(kCyl, Ray{{-10, 0, -1}, {5, 0, 2.5f}}, {{1, 0}, {2, 3}}, "side then cap");
  expect_pieces(kOpen, Ray{{0, 0, 2}, {1, 0, 0}}, {{5, 1}}, "inside, open");
  expect_pieces(kCyl, Ray{{0, 0, 2}, {0, 0, -1}}, {{2, 2}}, "inside, towards cap 0");
  // Origin on the side (t = 0 is in the closed segment), and a segment ending before the side.
  expect_pieces(kCyl, Ray{{-5, 0, 2}, {1, 0, 0}}, {{0, 0}, {10, 1}}, "origin on the side");
  expect_pieces(kCyl, Ray{{-9, 0, 2}, {1, 0, 0}, 0, 3.5f}, {}, "segment ends before");
  expect_pieces(kCyl, Ray{{-9, 0, 2}, {1, 0, 0}, 4, 4}, {{4, 0}}, "segment is the entry point");
  // Above the top: the side roots' axial values are outside [0, 4].
  expect_pieces(kOpen, Ray{{-9, 0, 5}, {1, 0, 0}}, {}, "above");
}

TEST(CylinderKernels, NormalsAndUv) {
  for (const char* k : kNames) {
    const TraceResult a = trace(k, scene_of(kCyl), one(Ray{{-9, 0, 1}, {1, 0, 0}}), Query::kAll, kAllFields);
    ASSERT_EQ(a.all.size(), 2u) << k;
    EXPECT_EQ(a.all[0].ng, glm::vec3(-1, 0, 0)) << k;
    EXPECT_EQ(a.all[1].ng, glm::vec3(1, 0, 0)) << k;
    EXPECT_EQ(a.all[0].v, 0.25f) << k;  // axial 1 of 4
    // u: the angle about +z from the frame's b1 over 2π; the two points are half a turn apart.
    const float du = std::fabs(a.all[0].u - a.all[1].u);
    EXPECT_NEAR(du, 0.5f, 1e-6f) << k;
    const TraceResult c = trace(k, scene_of(kCyl), one(Ray{{3, 0, 9}, {0, 0, -1}}), Query::kAll, kAllFields);
    ASSERT_EQ(c.all.size(), 2u) << k;
    EXPECT_EQ(c.all[0].sub, 3);
    EXPECT_EQ(c.all[0].ng, glm::vec3(0, 0, 1)) << k;
    EXPECT_EQ(c.all[1].ng, glm::vec3(0, 0, -1)) << k;
    EXPECT_EQ(c.all[0].v, 0.6f) << k;  // 3 of 5 from the axis
    const ref::ExactCylinderHit e = ref::cylinder(Ray{{-9, 0, 1}, {1, 0, 0}}, kCyl);
    EXPECT_EQ(e.ng, glm::vec3(-1, 0, 0));
    // An oblique cylinder: the side normal is unit and perpendicular to the axis.
    const Cylinder ob{{1, 2, 3}, {2, 4, 5}, 0.75f, true};
    const Ray r{{-4, 0, 4}, {1, 0.5f, 0}};
    const TraceResult o = trace(k, scene_of(ob), one(r), Query::kClosest, kAllFields);
    ASSERT_EQ(o.hits.status[0], kHit) << k;
    const glm::vec3 n(o.hits.ng[0][0], o.hits.ng[1][0], o.hits.ng[2][0]);
    EXPECT_NEAR(glm::length(n), 1.0f, 1e-6f);
    const glm::vec3 ax = glm::normalize(ob.p1 - ob.p0);
    if (o.hits.sub[0] < 2) EXPECT_NEAR(glm::dot(n, ax), 0.0f, 1e-6f) << k;
    EXPECT_GE(o.hits.u[0], 0.0f);
    EXPECT_LT(o.hits.u[0], 1.0f);
    EXPECT_GE(o.hits.v[0], 0.0f);
    EXPECT_LE(o.hits.v[0], 1.0f);
    const ref::ExactCylinderHit eo = ref::cylinder(r, ob);
    ASSERT_EQ(eo.status, kHit);
    EXPECT_EQ(eo.sub, o.hits.sub[0]) << k;
    for (int a2 = 0; a2 < 3; ++a2) EXPECT_NEAR(eo.ng[a2], n[a2], 1e-5f) << k;
  }
}

TEST(CylinderKernels, DegenerateAndInvalid) {
  const Ray r{{-9, 0, 2}, {1, 0, 0}};
  const Cylinder bad[] = {{{0, 0, 0}, {0, 0, 4}, 0.0f, true},  {{0, 0, 0}, {0, 0, 4}, -1.0f, true},
                          {{0, 0, 0}, {0, 0, 0}, 5.0f, true},  {{0, kNaN, 0}, {0, 0, 4}, 5.0f, true},
                          {{0, 0, 0}, {0, 0, __builtin_inff()}, 5.0f, true}, {{0, 0, 0}, {0, 0, 4}, kNaN, true},
                          {{-3e38f, 0, 0}, {3e38f, 0, 0}, 1.0f, true}};
  for (const Cylinder& c : bad) {
    EXPECT_TRUE(is_degenerate(c)) << io::describe(c);
    EXPECT_EQ(ref::cylinder(r, c).status, kMiss) << io::describe(c);
    for (const char* k : kNames) EXPECT_EQ(trace(k, scene_of(c), one(r), Query::kClosest, kFieldT).hits.status[0], kMiss);
  }
  const Ray invalid[] = {Ray{{kNaN, 0, 2}, {1, 0, 0}}, Ray{{-9, 0, 2}, {1, 0, 0}, 0, __builtin_inff()},
                         Ray{{-9, 0, 2}, {1, 0, 0}, 5, 4}};
  for (const Ray& iv : invalid) {
    EXPECT_EQ(ref::cylinder(iv, kCyl).status, kInvalid);
    for (const char* k : kNames) {
      EXPECT_EQ(trace(k, scene_of(kCyl), one(iv), Query::kClosest, kFieldT).hits.status[0], kInvalid) << k;
      EXPECT_EQ(trace(k, scene_of(kCyl), one(iv), Query::kAll, kFieldT).all.size(), 0u) << k;
    }
  }
  // A zero direction misses (no quadratic, no cap root).
  EXPECT_EQ(ref::cylinder(Ray{{0, 0, 2}, {0, 0, 0}}, kCyl).status, kMiss);
  for (const char* k : kNames)
    EXPECT_EQ(trace(k, scene_of(kCyl), one(Ray{{0, 0, 2}, {0, -0.0f, 0}}), Query::kAny, 0).hits.status[0], kMiss);
}

TEST(CylinderKernels, ScalarEntryPointMatchesTheTrace) {
  const Cylinder ob{{1, 2, 3}, {2, 4, 5}, 0.75f, true};
  for (const Ray& r : {Ray{{-4, 0, 4}, {1, 0.5f, 0}}, Ray{{1.5f, 2.5f, -3}, {0.125f, 0.25f, 1}}}) {
    const CylinderHit a = intersect_cylinder<CylinderStable>(r, ob);
    const TraceResult res = trace("cylinder.stable", scene_of(ob), one(r), Query::kClosest, kAllFields);
    ASSERT_EQ(a.hit, res.hits.status[0] == kHit);
    EXPECT_EQ(std::bit_cast<std::uint32_t>(a.t), std::bit_cast<std::uint32_t>(res.hits.t[0]));
    EXPECT_EQ(a.sub, res.hits.sub[0]);
    EXPECT_EQ(std::bit_cast<std::uint32_t>(a.u), std::bit_cast<std::uint32_t>(res.hits.u[0]));
    const CylinderHit b = intersect_cylinder<CylinderFast>(r, ob);
    const TraceResult rf = trace("cylinder.fast", scene_of(ob), one(r), Query::kClosest, kAllFields);
    EXPECT_EQ(std::bit_cast<std::uint32_t>(b.t), std::bit_cast<std::uint32_t>(rf.hits.t[0]));
  }
}

TEST(CylinderKernels, IdenticalBitsAtEveryIsaAndQuery) {
  testing::expect_identical_bits_at_every_isa(kNames, kSeed, {.blocks = 4, .rays = 128}, gen::cylinder_for, gen::cylinder_ray);
}

// Frozen: the axis was once rounded to float before the frame, and GCC 12 kept that rounding in
// the scalar unit but not where the test called the kernel directly, so the scalar trace reported
// cap 1 at t = 0 and SSE4.1 a miss. Every width must give the same answer.
TEST(CylinderKernels, FrozenAxisRoundingAtEveryIsa) {
  const Ray r{{0x1.00c4dp+1f, 0x1.9748cap+0f, 0x1.404cd8p-2f}, {-0x1.cb6e18p-1f, 0x1.b604e8p-3f, 0x1.8b5b52p-2f}};
  const Cylinder c{{0x1.18c1f4p+1f, 0x1.874062p-2f, 0x1.c97a3ep-1f}, {0x1.042e28p+1f, 0x1.980512p+0f, 0x1.3ee30ep-2f},
                   0x1.b7c8d6p-3f, true};
  for (const char* k : kNames) {
    const CylinderHit one_ray = intersect_cylinder<CylinderFast>(r, c);
    for (Isa isa : kAllIsas) {
      if (!isa_supported(isa)) continue;
      const TraceResult t = trace(k, scene_of(c), one(r), Query::kAll, kFieldT, isa);
      const TraceResult s = trace(k, scene_of(c), one(r), Query::kAll, kFieldT);
      EXPECT_EQ(pieces(t), pieces(s)) << k << " " << isa_name(isa);
      if (std::string(k) == "cylinder.fast") EXPECT_EQ(t.all.empty(), !one_ray.hit) << isa_name(isa);
    }
  }
}

// The stable variant's bound (cylinder_stable.h): on well-conditioned hits — the whole ray, origin
// within 2^7·max(r, length) of the centre, 2^-3 ≤ |d̂·â| ≤ 1 − 2^-3, line at most 7/8 of the radius
// from the axis — every piece's t is within kStableBound ulps of the exact t. Cases come from the
// targeted and scale distributions with a fixed seed (oblique and axis-aligned cylinders, radii
// 2^-20 … 2^20), kept when the conditions hold. The fast variant's errors on the same cases, and both on far origins, are printed.
constexpr std::int64_t kStableBound = 8;

struct Worst {
  std::int64_t ulp = 0;
  std::size_t checked = 0, misses = 0;
};

void compare_pieces(const TraceResult& got, const ref::ExactCylinderHit& e, Worst& w, const std::string& where,
                    bool assert_bound) {
  std::vector<const HitRecord*> recs;
  for (const HitRecord& h : got.all) recs.push_back(&h);
  for (int p = 0; p < 4; ++p) {
    if (!e.in[p]) continue;
    const auto it = std::find_if(recs.begin(), recs.end(), [&](const HitRecord* h) { return h->sub == p; });
    if (it == recs.end()) {
      ++w.misses;
      if (assert_bound) ADD_FAILURE() << "misses piece " << p << ": " << where;
      continue;
    }
    ++w.checked;
    const std::int64_t d = std::abs(ref::ulp_diff((*it)->t, e.ts[p]));
    w.ulp = std::max(w.ulp, d);
    if (assert_bound) EXPECT_LE(d, kStableBound) << "piece " << p << " t " << (*it)->t << " exact " << e.ts[p] << ": " << where;
  }
}

TEST(CylinderKernels, StableWithinItsBoundOfTheExactReference) {
  Worst stable, fast, stable_far, fast_far;
  for (std::uint64_t k = 0; k < 1500; ++k) {
    const Cylinder c = gen::cylinder_for(k % 3 == 0 ? gen::Dist::kScale : gen::Dist::kTargeted, kSeed, k / 4);
    const gen::Dist rd = k % 3 == 0 ? gen::Dist::kScale : gen::Dist::kTargeted;
    const Ray r = gen::cylinder_ray(rd, kSeed, (k / 4) * gen::kRaysPerPrimitive + k % 4 + 8 * (k % 7), c);
    if (is_degenerate(c) || !is_valid(r)) continue;
    const glm::dvec3 p0(c.p0), p1(c.p1), o(r.org), d(r.dir);
    const glm::dvec3 ax = glm::normalize(p1 - p0);
    const double len = glm::length(p1 - p0), size = std::max<double>(c.radius, len);
    const glm::dvec3 dn = glm::normalize(d);
    const double along = std::fabs(glm::dot(dn, ax));
    const glm::dvec3 f = o - p0;
    const glm::dvec3 fp = f - ax * glm::dot(f, ax), dp = dn - ax * glm::dot(dn, ax);
    const double dist = glm::length(fp - dp * (glm::dot(fp, dp) / glm::dot(dp, dp)));
    const bool well = glm::length(o - (p0 + p1) * 0.5) <= 128.0 * size && along <= 1.0 - 0x1p-3 && along >= 0x1p-3 &&
                      dist <= 0.875 * c.radius && r.tnear == 0.0f && r.tfar == kMaxFloat;
    if (!well) continue;
    const ref::ExactCylinderHit e = ref::cylinder(r, c);
    if (e.status != kHit) continue;
    const std::string where = io::describe(r) + " vs " + io::describe(c) + " seed " + std::to_string(kSeed);
    compare_pieces(trace("cylinder.stable", scene_of(c), one(r), Query::kAll, kFieldT), e, stable, where, true);
    compare_pieces(trace("cylinder.fast", scene_of(c), one(r), Query::kAll, kFieldT), e, fast, where, false);
  }
  EXPECT_GT(stable.checked, 300u);
  for (std::uint64_t k = 0; k < 400; ++k) {
    const Cylinder c = gen::cylinder_for(gen::Dist::kFar, kSeed, k / 8);
    const Ray r = gen::cylinder_ray(gen::Dist::kFar, kSeed, (k / 8) * gen::kRaysPerPrimitive + k % 8, c);
    const ref::ExactCylinderHit e = ref::cylinder(r, c);
    if (e.status != kHit) continue;
    compare_pieces(trace("cylinder.stable", scene_of(c), one(r), Query::kAll, kFieldT), e, stable_far, "", false);
    compare_pieces(trace("cylinder.fast", scene_of(c), one(r), Query::kAll, kFieldT), e, fast_far, "", false);
  }
  std::printf("cylinder.stable: %zu well-conditioned piece hits, worst %lld ulp; cylinder.fast on the same: worst %lld "
              "ulp, %zu missed\n",
              stable.checked, static_cast<long long>(stable.ulp), static_cast<long long>(fast.ulp), fast.misses);
  std::printf("far origins (2^10 ... 2^24 sizes): cylinder.stable worst %lld ulp, %zu of %zu pieces missed; "
              "cylinder.fast worst %lld ulp, %zu missed\n",
              static_cast<long long>(stable_far.ulp), stable_far.misses, stable_far.checked + stable_far.misses,
              static_cast<long long>(fast_far.ulp), fast_far.misses);
}

// Frozen: an oblique cylinder of radius 2^-4 seen from 2^16 radii away, perpendicular to its axis:
// cylinder.fast's c = f·f − fa² − r² loses the radius; cylinder.stable keeps the root.
TEST(CylinderKernels, FarOriginStableKeepsTheRoot) {
  const Cylinder c{{0.5f, -0.25f, 1.0f}, {1.5f, 0.75f, 2.0f}, 0.0625f, true};
  const Ray r{{4097.0f, -4095.75f, 1.5f}, {-1.0f, 1.0f, 0.0f}};  // through the axis at (1, 0.25, 1.5)
  const ref::ExactCylinderHit e = ref::cylinder(r, c);
  ASSERT_EQ(e.status, kHit);
  const TraceResult s = trace("cylinder.stable", scene_of(c), one(r), Query::kClosest, kFieldT);
  ASSERT_EQ(s.hits.status[0], kHit);
  EXPECT_LE(std::abs(ref::ulp_diff(s.hits.t[0], e.t)), kStableBound);
  const TraceResult f = trace("cylinder.fast", scene_of(c), one(r), Query::kClosest, kFieldT);
  std::printf("far origin: exact t %a, stable %a, fast %s %a\n", static_cast<double>(e.t), static_cast<double>(s.hits.t[0]),
              f.hits.status[0] == kHit ? "hit" : "miss", static_cast<double>(f.hits.t[0]));
}

TEST(CylinderReference, ExactDecisionsAndRounding) {
  // Tangent: Δ = 0 exactly, one root; rim: a hit point exactly on a rim; parallel: a = 0.
  const ref::ExactCylinderHit t = ref::cylinder(Ray{{5, -9, 2}, {0, 1, 0}}, kCyl);
  EXPECT_TRUE(t.tangent);
  EXPECT_EQ(t.count, 1);
  EXPECT_EQ(t.t, 9.0f);
  EXPECT_EQ(t.gap, 0.0);
  const ref::ExactCylinderHit rim = ref::cylinder(Ray{{3, 4, 9}, {0, 0, -1}}, kCyl);
  EXPECT_TRUE(rim.parallel);
  EXPECT_TRUE(rim.on_rim);
  EXPECT_EQ(rim.sub, 3);
  EXPECT_EQ(rim.ng, glm::vec3(0, 0, 1));
  // Just outside the rim by one ulp: both caps missed.
  const ref::ExactCylinderHit out = ref::cylinder(Ray{{3, std::nextafter(4.0f, 5.0f), 9}, {0, 0, -1}}, kCyl);
  EXPECT_EQ(out.status, kMiss);
  // Irrational roots rounded correctly: x² + y² = 1 from (−2, 0.5, ·) along +x: t = 2 − √0.75.
  const Cylinder unit{{0, 0, -1}, {0, 0, 1}, 1, false};
  const ref::ExactCylinderHit irr = ref::cylinder(Ray{{-2, 0.5f, 0}, {1, 0, 0}}, unit);
  ASSERT_EQ(irr.count, 2);
  EXPECT_EQ(irr.ts[0], static_cast<float>(2.0L - std::sqrt(0.75L)));
  EXPECT_EQ(irr.ts[1], static_cast<float>(2.0L + std::sqrt(0.75L)));
  EXPECT_EQ(irr.sub, 0);
  EXPECT_EQ(irr.ng.x, static_cast<float>(-std::sqrt(0.75L)));
  EXPECT_EQ(irr.ng.y, 0.5f);
  // An oblique axis with an irrational length: the cap normal is RN(±A/|A|) per component.
  const Cylinder ob{{0, 0, 0}, {1, 1, 0}, 0.25f, true};
  const ref::ExactCylinderHit cap = ref::cylinder(Ray{{-1, -1, 0}, {1, 1, 0}}, ob);
  ASSERT_EQ(cap.status, kHit);
  EXPECT_EQ(cap.sub, 2);
  EXPECT_EQ(cap.t, 1.0f);
  EXPECT_EQ(cap.ng.x, static_cast<float>(-std::sqrt(0.5L)));
  // Closest of equal roots: a ray through the rim point from outside meets the side (sub 0) and
  // cap 0 (sub 2) at the same exact t; the lower sub is reported.
  const ref::ExactCylinderHit tie = ref::cylinder(Ray{{-10, 0, -5}, {1, 0, 1}}, kCyl);
  ASSERT_TRUE(tie.in[0] && tie.in[2]);
  EXPECT_EQ(tie.ts[0], tie.ts[2]);
  EXPECT_EQ(tie.sub, 0);
}

TEST(CylinderRaygen, ReproducibleAndCoversTheCases) {
  std::size_t rim = 0, parallel = 0, tangent = 0, on_surface = 0, degenerate = 0, invalid = 0, hits = 0, rays = 0;
  float rmin = kMaxFloat, rmax = 0.0f;
  for (gen::Dist d : gen::kAllDists) {
    for (std::uint64_t b = 0; b < 12; ++b) {
      const Cylinder c = gen::cylinder_for(d, kSeed, b);
      ASSERT_EQ(io::describe(c), io::describe(gen::cylinder_for(d, kSeed, b)));
      degenerate += is_degenerate(c);
      if (d == gen::Dist::kScale) {
        rmin = std::min(rmin, c.radius);
        rmax = std::max(rmax, c.radius);
      }
      for (std::uint64_t k = 0; k < 24; ++k) {
        const std::uint64_t i = b * gen::kRaysPerPrimitive + k;
        const Ray r = gen::cylinder_ray(d, kSeed, i, c);
        ASSERT_EQ(io::describe(r), io::describe(gen::cylinder_ray(d, kSeed, i, c)));
        if (d == gen::Dist::kInvalid) {
          invalid += !is_valid(r);
          continue;
        }
        const ref::ExactCylinderHit e = ref::cylinder(r, c);
        ++rays;
        hits += e.status == kHit;
        rim += e.on_rim;
        tangent += e.tangent && e.status == kHit;
        parallel += e.parallel && !(r.dir.x == 0 && r.dir.y == 0 && r.dir.z == 0) && !is_degenerate(c);
        on_surface += e.status == kHit && e.t == 0.0f && r.tnear == 0.0f;
      }
    }
  }
  EXPECT_EQ(invalid, 12u * 24u);
  EXPECT_GT(rim, 10u);
  EXPECT_GT(tangent, 10u);
  EXPECT_GT(parallel, 20u);
  EXPECT_GT(on_surface, 10u);
  EXPECT_GT(degenerate, 5u);
  EXPECT_GT(hits, rays / 4);
  EXPECT_LT(rmin, 1e-5f);
  EXPECT_GT(rmax, 1e5f);
  std::printf("cylinder cases: %zu of %zu rays hit; %zu exactly on a rim, %zu tangent hits, %zu parallel to the axis, "
              "%zu starting on the surface, %zu degenerate cylinders; scale radii %g ... %g\n",
              hits, rays, rim, tangent, parallel, on_surface, degenerate, static_cast<double>(rmin), static_cast<double>(rmax));
}

TEST(CylinderScene, JsonRoundTripAndErrors) {
  const std::string text = R"({"primitives": [
      {"type": "cylinder", "p0": [1, 2, 3], "p1": [1, 2, "0x1.8p+2"], "radius": 0.5, "caps": true},
      {"type": "sphere", "center": [0, 0, 0], "radius": 1},
      {"type": "cylinder", "p0": [0, 0, 0], "p1": [1, 1, 1], "radius": 0, "caps": false}]})";
  const Scene s = io::parse_scene_json(text, "scene.json");
  ASSERT_EQ(s.cylinders.size(), 2u);
  EXPECT_EQ(s.cylinders.ids, (std::vector<std::int32_t>{0, 2}));
  EXPECT_EQ(s.cylinders.items[0].p1.z, 6.0f);
  EXPECT_TRUE(s.cylinders.items[0].caps);
  EXPECT_FALSE(s.cylinders.items[1].caps);
  EXPECT_TRUE(is_degenerate(s.cylinders.items[1]));  // radius 0: accepted, missed by every ray
  for (io::FloatFormat f : {io::FloatFormat::kShortest, io::FloatFormat::kHex}) {
    const Scene back = io::parse_scene_json(io::format_scene_json(s, f), "back.json");
    EXPECT_EQ(io::format_scene_json(back, io::FloatFormat::kHex), io::format_scene_json(s, io::FloatFormat::kHex));
    EXPECT_EQ(back.cylinders.ids, s.cylinders.ids);
  }
  const std::string head = R"({"primitives": [{"type": "cylinder", )";
  EXPECT_EQ(json_error(head + R"("p0": [0, 0, 0], "p1": [0, 0, 0], "radius": 1, "caps": true}]})"),
            "s.json: primitives[0].p1: p1 equals p0 (zero-length axis)");
  EXPECT_EQ(json_error(head + R"("p0": [0, 0, 0], "p1": [0, 0, 1], "radius": -1, "caps": true}]})"),
            "s.json: primitives[0].radius: negative radius");
  EXPECT_EQ(json_error(head + R"("p0": [0, 0, 0], "p1": [0, 0, 1], "radius": 1}]})"),
            "s.json: primitives[0].caps: missing field");
  EXPECT_EQ(json_error(head + R"("p0": [0, 0, 0], "p1": [0, 0, 1], "radius": 1, "caps": 1}]})"),
            "s.json: primitives[0].caps: expected true or false, got a number");
  EXPECT_EQ(json_error(head + R"("p0": [-3e38, 0, 0], "p1": [3e38, 0, 0], "radius": 1, "caps": true}]})"),
            "s.json: primitives[0].p1: the axis p1 - p0 is longer than the float range");
  const std::string nan = json_error(head + R"("p0": [0, "nan", 0], "p1": [0, 0, 1], "radius": 1, "caps": true}]})");
  EXPECT_EQ(nan.rfind("s.json: primitives[0].p0[1]: ", 0), 0u) << nan;
  const std::string inf = json_error(head + R"("p0": [0, 0, 0], "p1": [0, 0, 1], "radius": "inf", "caps": true}]})");
  EXPECT_EQ(inf.rfind("s.json: primitives[0].radius: ", 0), 0u) << inf;
  const std::string size = json_error(head + R"("p0": [0, 0], "p1": [0, 0, 1], "radius": 1, "caps": true}]})");
  EXPECT_EQ(size.rfind("s.json: primitives[0].p0: ", 0), 0u) << size;
  const std::string key = json_error(head + R"("p0": [0, 0, 0], "p1": [0, 0, 1], "radius": 1, "caps": true, "r0": 1}]})");
  EXPECT_EQ(key.rfind("s.json: primitives[0].r0: unknown key for cylinder", 0), 0u) << key;
  EXPECT_EQ(io::describe(Cylinder{{0, 0, 0}, {0, 0, 1}, 0.5f, false}),
            "cylinder p0=(0x0p+0,0x0p+0,0x0p+0) p1=(0x0p+0,0x0p+0,0x1p+0) radius=0x1p-1 open");
}

TEST(CylinderScene, MixedSceneEveryQueryAndIsa) {
  // Along +z from z = −10: box [−6, −5] (t 4 … 5), disk at z = −2 (t 8), sphere r 1 at 0 (t 9, 11),
  // triangle at z = 3 (t 13), capped cylinder around x = 0.5 from z = 5 to 7 (caps at t 15, 17).
  // A second ray along +x at z = 6 meets the cylinder's side only (t 9.5, 11.5 from x = −10).
  Scene s;
  s.add(Box{{-1, -1, -6}, {1, 1, -5}});
  s.add(Disk{{0, 0, -2}, {0, 0, 1}, 1});
  s.add(Sphere{{0, 0, 0}, 1});
  s.add(Triangle{{-2, -2, 3}, {2, -2, 3}, {0, 2, 3}});
  s.add(Cylinder{{0.5f, 0, 5}, {0.5f, 0, 7}, 1, true});
  RayBatch rays(3);
  rays.set(0, Ray{{0, 0, -10}, {0, 0, 1}});
  rays.set(1, Ray{{-10, 0, 6}, {1, 0, 0}});
  rays.set(2, Ray{{0, 0, 20}, {0, 0, 1}});  // nothing ahead
  for (Isa isa : kAllIsas) {
    if (!isa_supported(isa)) continue;
    for (const char* ck : kNames) {
      const Variant* chosen[] = {&variant("box.slab_robust"), &variant("disk.stable"), &variant("sphere.stable"),
                                 &variant("triangle.watertight"), &variant(ck)};
      TraceResult c, a, n, any;
      trace_scene(s, rays, {Query::kClosest, kAllFields}, isa, chosen, c);
      trace_scene(s, rays, {Query::kAll, kAllFields}, isa, chosen, a);
      trace_scene(s, rays, {Query::kCount, 0}, isa, chosen, n);
      trace_scene(s, rays, {Query::kAny, 0}, isa, chosen, any);
      EXPECT_EQ(c.hits.t[0], 4.0f);
      EXPECT_EQ(c.hits.id[1], 4);
      EXPECT_EQ(c.hits.sub[1], 0);
      EXPECT_EQ(c.hits.t[1], 9.5f);
      EXPECT_EQ(c.hits.ng[0][1], -1.0f);
      EXPECT_EQ(c.hits.status[2], kMiss);
      EXPECT_EQ(n.hits.count[0], 7);  // box, disk, two sphere roots, triangle, two caps
      EXPECT_EQ(n.hits.count[1], 2);
      EXPECT_EQ(any.hits.status[1], kHit);
      EXPECT_EQ(any.hits.status[2], kMiss);
      std::vector<std::tuple<float, std::int32_t, std::int32_t>> got;
      for (const HitRecord& h : a.all)
        if (h.ray == 0) got.push_back({h.t, h.id, h.sub});
      const std::vector<std::tuple<float, std::int32_t, std::int32_t>> want = {
          {4, 0, -1}, {8, 1, 0}, {9, 2, 0}, {11, 2, 1}, {13, 3, -1}, {15, 4, 2}, {17, 4, 3}};
      EXPECT_EQ(got, want) << isa_name(isa) << " " << ck;
    }
  }
}

TEST(CylinderEmbree, EveryEntryPointMatchesTheLibrary) {
  Scene s;
  s.add(Cylinder{{0, 0, -2}, {0, 0, 2}, 0.5f, true});
  s.add(Cylinder{{-1, 0.25f, 3}, {1, 0.25f, 4}, 0.375f, false});
  s.add(Cylinder{{0, 0, 6}, {0, 0, 7}, 0.0f, true});  // degenerate: left out silently
  const std::size_t n = 41;
  RayBatch rays(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float x = -0.6f + 0.03f * static_cast<float>(i);
    rays.set(i, Ray{{x, 0.125f, -10}, {0.001953125f * static_cast<float>(i % 5), 0, 1}});
  }
  rays.set(n - 1, Ray{{0, 0, -10}, {0, 0, 1}, -30, 9});  // tnear < 0: split into two Embree rays
  const Variant* lib[] = {&variant("cylinder.stable")};
  TraceResult want;
  trace_scene(s, rays, {Query::kClosest, kFieldT | kFieldId}, Isa::kScalar, lib, want);
  embree::Device device("threads=1,verbose=0");
  for (const embree::CallbackTable* cb : {&embree::reference_callbacks(), &embree::robust_kernel_callbacks()}) {
    const embree::EmbreeScene es(device, s, *cb);
    EXPECT_FALSE(es.is_native(PrimitiveType::kCylinder));
    EXPECT_TRUE(es.unrepresentable().empty());
    for (embree::EntryPoint ep : embree::kAllEntryPoints) {
      const std::string where = std::string(cb->name) + " " + std::string(embree::entry_point_name(ep));
      TraceResult c;
      embree::TraceStats stats;
      embree::trace(es, rays, {Query::kClosest, kFieldT | kFieldId}, ep, c, &stats);
      for (std::size_t i = 0; i < n; ++i) {
        const Ray r = rays.get(i);
        ASSERT_EQ(c.hits.status[i], want.hits.status[i]) << where << " " << io::describe(r);
        if (want.hits.status[i] != kHit) continue;
        EXPECT_EQ(c.hits.id[i], want.hits.id[i]) << where;
        // The reference callback gives the exact reference's t; the kernel callback cylinder.stable's.
        const float exact = ref::cylinder(r, s.cylinders.items[static_cast<std::size_t>(want.hits.id[i])]).t;
        EXPECT_EQ(c.hits.t[i], cb == &embree::reference_callbacks() ? exact : want.hits.t[i]) << where;
      }
      // The user-geometry callback sees packets of the entry point's width.
      if (ep == embree::EntryPoint::k4) EXPECT_GT(stats.calls_by_width[4], 0u);
      if (ep == embree::EntryPoint::k8) EXPECT_GT(stats.calls_by_width[8], 0u);
      if (ep == embree::EntryPoint::k16) EXPECT_GT(stats.calls_by_width[16], 0u);
      if (ep == embree::EntryPoint::k1) EXPECT_GT(stats.calls_by_width[1], 0u);
      // rtcOccluded* through the same entry point.
      TraceResult any;
      embree::trace(es, rays, {Query::kAny, 0}, ep, any);
      for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(any.hits.status[i], want.hits.status[i]) << where << " " << i;
      // All hits: one record per cylinder and ray, naming the closest piece.
      TraceResult all;
      embree::trace(es, rays, {Query::kAll, kFieldT | kFieldId}, ep, all);
      for (const HitRecord& h : all.all) {
        EXPECT_GE(h.sub, 0) << where;
        EXPECT_LE(h.sub, 3) << where;
      }
    }
  }
  // A cylinder beyond Embree's range is listed.
  Scene far;
  far.add(Cylinder{{0, 0, 0}, {0, 0, 1}, 1e19f, true});
  const embree::EmbreeScene ef(device, far, embree::reference_callbacks());
  ASSERT_EQ(ef.unrepresentable().size(), 1u);
  EXPECT_EQ(ef.unrepresentable()[0].type, PrimitiveType::kCylinder);
}

}  // namespace
}  // namespace isect
