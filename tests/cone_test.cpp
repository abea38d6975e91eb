// Cones (cone.fast, cone.stable): hand-derived answers (side roots, tangent rays, rays through the
// apex, along and parallel to a generator line, along the axis, origins on the apex, open and
// capped, NaN/inf and degenerate cones), normals and (u, v) (the apex included), the registry,
// every query mode, identical bits at every supported ISA on the ray distributions, the stable
// variant's error bound against the exact reference (and the fast variant's degradation, printed),
// agreement with cylinder.stable when r0 == r1, the exact reference itself, reproducible
// distributions, the scene JSON (round trip and errors), a mixed scene with boxes, triangles,
// spheres and cylinders in every query mode, and the Embree oracle (cones as user geometry) at
// every entry point.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "cli_run.h"
#include "isect/dispatch.h"
#include "isect/embree/oracle.h"
#include "isect/io/describe.h"
#include "isect/io/error.h"
#include "isect/io/scene_json.h"
#include "isect/quadric.h"
#include "isect/raygen_cone.h"
#include "isect/reference.h"
#include "shape_test_support.h"

namespace isect {
namespace {

constexpr std::uint64_t kSeed = 20261218;
constexpr const char* kNames[] = {"cone.fast", "cone.stable"};

using namespace testing;  // kNaN, variant, scene_of, one, trace, json_error: shape_test_support.h

// Radius 4 at z = 0 narrowing to the apex (0, 0, 4): the radius at height z is 4 − z, slope −1.
const Cone kCone{{0, 0, 0}, 4, {0, 0, 4}, 0, true};
const Cone kOpen{{0, 0, 0}, 4, {0, 0, 4}, 0, false};

using Pieces = std::vector<std::pair<float, std::int32_t>>;

/// (t, sub) of every record of ray 0, in order.
Pieces pieces(const TraceResult& all) {
  Pieces out;
  for (const HitRecord& h : all.all)
    if (h.ray == 0) out.push_back({h.t, h.sub});
  return out;
}

TEST(ConeKernels, Registry) {
  for (const char* n : kNames) {
    EXPECT_EQ(variant(n).primitive, PrimitiveType::kCone);
    EXPECT_EQ(variant(n).family, "quadric");
    EXPECT_TRUE(variant(n).contract.isa_identical);
  }
  EXPECT_EQ(default_variant(PrimitiveType::kCone).name, "cone.stable");
  EXPECT_EQ(primitive_name(PrimitiveType::kCone), "cone");
  EXPECT_EQ(static_cast<int>(PrimitiveType::kCone), 10);
}

/// The pieces the all query lists for the given variants (count and closest agree), and the exact
/// reference's.
void expect_pieces(const Cone& c, const Ray& r, const Pieces& want, const char* what,
                   std::initializer_list<const char*> kernels = {"cone.fast", "cone.stable"}) {
  for (const char* k : kernels) {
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
  const ref::ExactConeHit e = ref::cone(r, c);
  Pieces exact;
  for (int p = 0; p < 4; ++p)
    if (e.in[p]) exact.push_back({e.ts[p], p});
  std::sort(exact.begin(), exact.end());
  EXPECT_EQ(exact, want) << "reference " << what;
  EXPECT_EQ(e.count, static_cast<int>(want.size())) << what;
}

TEST(ConeKernels, KnownAnswers) {
  // Across the side at z = 1 (radius 3): in at x = −3 (t 6), out at x = 3 (t 12).
  expect_pieces(kCone, Ray{{-9, 0, 1}, {1, 0, 0}}, {{6, 0}, {12, 1}}, "across");
  // Tangent at (2, 0, 2) along the circle of radius 2: one root (Δ exactly 0 in both variants).
  expect_pieces(kCone, Ray{{2, -9, 2}, {0, 1, 0}}, {{9, 0}}, "tangent");
  // Down the axis through the apex: a double root at the apex, then cap 0 at its centre.
  expect_pieces(kCone, Ray{{0, 0, 9}, {0, 0, -1}}, {{5, 0}, {9, 2}}, "axis through the apex");
  expect_pieces(kOpen, Ray{{0, 0, 9}, {0, 0, -1}}, {{5, 0}}, "axis through the apex, open");
  // Origin at the apex, across: the double root at t = 0.
  expect_pieces(kOpen, Ray{{0, 0, 4}, {1, 0, 0}}, {{0, 0}}, "origin at the apex");
  // On a generator line (x = 4 − z): the side is missed (the line lies on it), cap 0 on its rim.
  expect_pieces(kCone, Ray{{8, 0, -4}, {-1, 0, 1}}, {{4, 2}}, "on a generator");
  // Parallel to a generator, inside (x = 3 − z): the quadratic is linear, one side root at
  // z = 3.5 (t 9.5), and cap 0 at t 6. cone.fast misses the side there (a exactly 0).
  expect_pieces(kCone, Ray{{9, 0, -6}, {-1, 0, 1}}, {{6, 2}, {9.5f, 0}}, "parallel to a generator", {"cone.stable"});
  const TraceResult f = trace("cone.fast", scene_of(kCone), one(Ray{{9, 0, -6}, {-1, 0, 1}}), Query::kAll, kFieldT);
  EXPECT_EQ(pieces(f), (Pieces{{6, 2}})) << "cone.fast, a = 0";
  // Parallel to a generator, outside (x = 5 − z): meets only the other nappe (z = 4.5), and the
  // plane of cap 0 at x = 5, beyond its radius: nothing.
  expect_pieces(kCone, Ray{{11, 0, -6}, {-1, 0, 1}}, {}, "parallel outside", {"cone.stable"});
  // Steeper than the generators (a < 0), down at x = 1: the smaller root (t 4, z = 5) is on the
  // other nappe, so the frustum's side is met by the larger one (sub 1, z = 3), then cap 0.
  expect_pieces(kCone, Ray{{1, 0, 9}, {0, 0, -1}}, {{6, 1}, {9, 2}}, "steep");
  // A frustum from radius 1 at z = 0 to 3 at z = 2 (slope 1), across at z = 1 (radius 2).
  const Cone frustum{{0, 0, 0}, 1, {0, 0, 2}, 3, true};
  expect_pieces(frustum, Ray{{-5, 0, 1}, {1, 0, 0}}, {{3, 0}, {7, 1}}, "frustum");
  // Up the axis: cap 0 (radius 1), cap 1 (radius 3); the side's double root is the apex at z = −1,
  // outside the axial range.
  expect_pieces(frustum, Ray{{0, 0, -5}, {0, 0, 1}}, {{5, 2}, {7, 3}}, "frustum axis");
  // Segment limits: ends before the side, and is the entry point.
  expect_pieces(kCone, Ray{{-9, 0, 1}, {1, 0, 0}, 0, 5.5f}, {}, "segment ends before");
  expect_pieces(kCone, Ray{{-9, 0, 1}, {1, 0, 0}, 6, 6}, {{6, 0}}, "segment is the entry point");
  // Above the apex: only the other nappe.
  expect_pieces(kOpen, Ray{{-9, 0, 5}, {1, 0, 0}}, {}, "above the apex");
}

TEST(ConeKernels, NormalsAndUv) {
  const float h = static_cast<float>(std::sqrt(0.5L));
  for (const char* k : kNames) {
    const TraceResult a = trace(k, scene_of(kCone), one(Ray{{-9, 0, 1}, {1, 0, 0}}), Query::kAll, kAllFields);
    ASSERT_EQ(a.all.size(), 2u) << k;
    EXPECT_EQ(a.all[0].ng, glm::vec3(-h, 0, h)) << k;  // outward and up: the side leans in
    EXPECT_EQ(a.all[1].ng, glm::vec3(h, 0, h)) << k;
    EXPECT_EQ(a.all[0].v, 0.25f) << k;  // axial 1 of 4
    EXPECT_NEAR(std::fabs(a.all[0].u - a.all[1].u), 0.5f, 1e-6f) << k;
    // Cap 0 from below at (1, 0, 0): normal −z, v = 1/4 of the cap's radius 4.
    const TraceResult c = trace(k, scene_of(kCone), one(Ray{{1, 0, -3}, {0, 0, 1}}), Query::kAll, kAllFields);
    ASSERT_GE(c.all.size(), 1u) << k;
    EXPECT_EQ(c.all[0].sub, 2);
    EXPECT_EQ(c.all[0].ng, glm::vec3(0, 0, -1)) << k;
    EXPECT_EQ(c.all[0].v, 0.25f) << k;
    // The apex: the normal of the generator in the frame's b1 direction, unit, never NaN.
    const TraceResult ap = trace(k, scene_of(kCone), one(Ray{{0, 0, 9}, {0, 0, -1}}), Query::kClosest, kAllFields);
    ASSERT_EQ(ap.hits.status[0], kHit) << k;
    const glm::vec3 n(ap.hits.ng[0][0], ap.hits.ng[1][0], ap.hits.ng[2][0]);
    EXPECT_NEAR(glm::length(n), 1.0f, 1e-6f) << k;
    EXPECT_EQ(n.z, h) << k;
    EXPECT_EQ(ap.hits.v[0], 1.0f) << k;
    const ref::ExactConeHit e = ref::cone(Ray{{0, 0, 9}, {0, 0, -1}}, kCone);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(e.ng[i], n[i], 1e-6f) << k;
    // An oblique frustum: the normal is unit, matches the reference's, u and v in range.
    const Cone ob{{1, 2, 3}, 0.75f, {2, 4, 5}, 0.25f, true};
    const Ray r{{-4, 0, 4}, {1, 0.5f, 0}};
    const TraceResult o = trace(k, scene_of(ob), one(r), Query::kClosest, kAllFields);
    ASSERT_EQ(o.hits.status[0], kHit) << k;
    const glm::vec3 m(o.hits.ng[0][0], o.hits.ng[1][0], o.hits.ng[2][0]);
    EXPECT_NEAR(glm::length(m), 1.0f, 1e-6f);
    EXPECT_GE(o.hits.u[0], 0.0f);
    EXPECT_LT(o.hits.u[0], 1.0f);
    EXPECT_GE(o.hits.v[0], 0.0f);
    EXPECT_LE(o.hits.v[0], 1.0f);
    const ref::ExactConeHit eo = ref::cone(r, ob);
    ASSERT_EQ(eo.status, kHit);
    EXPECT_EQ(eo.sub, o.hits.sub[0]) << k;
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(eo.ng[i], m[i], 1e-5f) << k;
  }
  const ref::ExactConeHit e = ref::cone(Ray{{-9, 0, 1}, {1, 0, 0}}, kCone);
  EXPECT_EQ(e.ng, glm::vec3(-h, 0, h));
}

TEST(ConeKernels, DegenerateAndInvalid) {
  const Ray r{{-9, 0, 1}, {1, 0, 0}};
  const Cone bad[] = {{{0, 0, 0}, 0, {0, 0, 4}, 0, true},       {{0, 0, 0}, -1, {0, 0, 4}, 0, true},
                      {{0, 0, 0}, 4, {0, 0, 4}, -0.5f, true},   {{0, 0, 0}, 4, {0, 0, 0}, 0, true},
                      {{0, kNaN, 0}, 4, {0, 0, 4}, 0, true},    {{0, 0, 0}, 4, {0, 0, __builtin_inff()}, 0, true},
                      {{0, 0, 0}, kNaN, {0, 0, 4}, 0, true},    {{0, 0, 0}, 4, {0, 0, 4}, __builtin_inff(), true},
                      {{-3e38f, 0, 0}, 1, {3e38f, 0, 0}, 0, true}};
  for (const Cone& c : bad) {
    EXPECT_TRUE(is_degenerate(c)) << io::describe(c);
    EXPECT_EQ(ref::cone(r, c).status, kMiss) << io::describe(c);
    for (const char* k : kNames) EXPECT_EQ(trace(k, scene_of(c), one(r), Query::kClosest, kFieldT).hits.status[0], kMiss);
  }
  EXPECT_FALSE(is_degenerate(Cone{{0, 0, 0}, 0, {0, 0, 4}, 4, false}));
  const Ray invalid[] = {Ray{{kNaN, 0, 2}, {1, 0, 0}}, Ray{{-9, 0, 2}, {1, 0, 0}, 0, __builtin_inff()},
                         Ray{{-9, 0, 2}, {1, 0, 0}, 5, 4}};
  for (const Ray& iv : invalid) {
    EXPECT_EQ(ref::cone(iv, kCone).status, kInvalid);
    for (const char* k : kNames) {
      EXPECT_EQ(trace(k, scene_of(kCone), one(iv), Query::kClosest, kFieldT).hits.status[0], kInvalid) << k;
      EXPECT_EQ(trace(k, scene_of(kCone), one(iv), Query::kAll, kFieldT).all.size(), 0u) << k;
    }
  }
  EXPECT_EQ(ref::cone(Ray{{0, 0, 2}, {0, 0, 0}}, kCone).status, kMiss);
  for (const char* k : kNames)
    EXPECT_EQ(trace(k, scene_of(kCone), one(Ray{{0, 0, 2}, {0, -0.0f, 0}}), Query::kAny, 0).hits.status[0], kMiss);
}

TEST(ConeKernels, ScalarEntryPointMatchesTheTrace) {
  const Cone ob{{1, 2, 3}, 0.75f, {2, 4, 5}, 0.25f, true};
  for (const Ray& r : {Ray{{-4, 0, 4}, {1, 0.5f, 0}}, Ray{{1.5f, 2.5f, -3}, {0.125f, 0.25f, 1}}}) {
    const ConeHit a = intersect_cone<ConeStable>(r, ob);
    const TraceResult res = trace("cone.stable", scene_of(ob), one(r), Query::kClosest, kAllFields);
    ASSERT_EQ(a.hit, res.hits.status[0] == kHit);
    EXPECT_EQ(std::bit_cast<std::uint32_t>(a.t), std::bit_cast<std::uint32_t>(res.hits.t[0]));
    EXPECT_EQ(a.sub, res.hits.sub[0]);
    EXPECT_EQ(std::bit_cast<std::uint32_t>(a.u), std::bit_cast<std::uint32_t>(res.hits.u[0]));
    const ConeHit b = intersect_cone<ConeFast>(r, ob);
    const TraceResult rf = trace("cone.fast", scene_of(ob), one(r), Query::kClosest, kAllFields);
    EXPECT_EQ(std::bit_cast<std::uint32_t>(b.t), std::bit_cast<std::uint32_t>(rf.hits.t[0]));
  }
}

TEST(ConeKernels, IdenticalBitsAtEveryIsaAndQuery) {
  testing::expect_identical_bits_at_every_isa(kNames, kSeed, {.blocks = 3, .rays = 96}, gen::cone_for, gen::cone_ray);
}

// The stable variant's bound (cone_stable.h): on well-conditioned hits — the whole ray, origin
// within 2^7·max(r0, r1, length) of p0, slope 0 or 2^-3 ≤ |k| ≤ 2^3, 2^-3 ≤ |d̂·â| ≤ 1 − 2^-3,
// |Δ| ≥ 2^-4·(b² + |a·c|) (the reference's gap), hit points at least 1/8 of the larger radius from
// the apex — every piece's t is within kStableBound ulps of the exact t. Cases come from the
// targeted and scale distributions with a fixed seed. The fast variant's errors on the same cases,
// and both on far origins, are printed.
constexpr std::int64_t kStableBound = 8;

struct Worst {
  std::int64_t ulp = 0;
  std::size_t checked = 0, misses = 0;
};

void compare_pieces(const TraceResult& got, const ref::ExactConeHit& e, Worst& w, const std::string& where,
                    bool assert_bound) {
  for (int p = 0; p < 4; ++p) {
    if (!e.in[p]) continue;
    const auto it = std::find_if(got.all.begin(), got.all.end(), [&](const HitRecord& h) { return h.sub == p; });
    if (it == got.all.end()) {
      ++w.misses;
      if (assert_bound) ADD_FAILURE() << "misses piece " << p << ": " << where;
      continue;
    }
    ++w.checked;
    const std::int64_t d = std::abs(ref::ulp_diff(it->t, e.ts[p]));
    w.ulp = std::max(w.ulp, d);
    if (assert_bound) EXPECT_LE(d, kStableBound) << "piece " << p << " t " << it->t << " exact " << e.ts[p] << ": " << where;
  }
}

/// Whether every hit point of e is at least 1/8 of the larger radius from the apex.
bool away_from_apex(const Ray& r, const Cone& c, const ref::ExactConeHit& e) {
  const glm::dvec3 p0(c.p0), p1(c.p1), o(r.org), d(r.dir);
  const double rmax = std::max(c.r0, c.r1), k = (double(c.r1) - c.r0) / glm::length(p1 - p0);
  if (k == 0.0) return true;
  const glm::dvec3 apex = p0 - glm::normalize(p1 - p0) * (double(c.r0) / k);
  for (int p = 0; p < 4; ++p)
    if (e.in[p] && glm::length(o + d * double(e.ts[p]) - apex) < rmax / 8.0) return false;
  return true;
}

TEST(ConeKernels, StableWithinItsBoundOfTheExactReference) {
  Worst stable, fast, stable_far, fast_far;
  for (std::uint64_t k = 0; k < 2000; ++k) {
    const gen::Dist dist = k % 3 == 0 ? gen::Dist::kScale : gen::Dist::kTargeted;
    const Cone c = gen::cone_for(dist, kSeed, k / 4);
    const Ray r = gen::cone_ray(dist, kSeed, (k / 4) * gen::kRaysPerPrimitive + k % 4 + 8 * (k % 7), c);
    if (is_degenerate(c) || !is_valid(r)) continue;
    const glm::dvec3 p0(c.p0), p1(c.p1), o(r.org), d(r.dir);
    const glm::dvec3 ax = glm::normalize(p1 - p0);
    const double len = glm::length(p1 - p0), size = std::max<double>(std::max(c.r0, c.r1), len);
    const double slope = std::fabs((double(c.r1) - c.r0) / len);
    const double along = std::fabs(glm::dot(glm::normalize(d), ax));
    const bool well = glm::length(o - p0) <= 128.0 * size && along <= 1.0 - 0x1p-3 && along >= 0x1p-3 &&
                      (slope == 0.0 || (slope >= 0x1p-3 && slope <= 8.0)) && r.tnear == 0.0f && r.tfar == kMaxFloat;
    if (!well) continue;
    const ref::ExactConeHit e = ref::cone(r, c);
    if (e.status != kHit || !(std::fabs(e.gap) >= 0x1p-4) || !away_from_apex(r, c, e)) continue;
    const std::string where = io::describe(r) + " vs " + io::describe(c) + " seed " + std::to_string(kSeed);
    compare_pieces(trace("cone.stable", scene_of(c), one(r), Query::kAll, kFieldT), e, stable, where, true);
    compare_pieces(trace("cone.fast", scene_of(c), one(r), Query::kAll, kFieldT), e, fast, where, false);
  }
  EXPECT_GT(stable.checked, 200u);
  for (std::uint64_t k = 0; k < 400; ++k) {
    const Cone c = gen::cone_for(gen::Dist::kFar, kSeed, k / 8);
    const Ray r = gen::cone_ray(gen::Dist::kFar, kSeed, (k / 8) * gen::kRaysPerPrimitive + k % 8, c);
    const ref::ExactConeHit e = ref::cone(r, c);
    if (e.status != kHit) continue;
    compare_pieces(trace("cone.stable", scene_of(c), one(r), Query::kAll, kFieldT), e, stable_far, "", false);
    compare_pieces(trace("cone.fast", scene_of(c), one(r), Query::kAll, kFieldT), e, fast_far, "", false);
  }
  std::printf("cone.stable: %zu well-conditioned piece hits, worst %lld ulp; cone.fast on the same: worst %lld ulp, "
              "%zu missed\n",
              stable.checked, static_cast<long long>(stable.ulp), static_cast<long long>(fast.ulp), fast.misses);
  std::printf("far origins (2^10 ... 2^24 sizes): cone.stable worst %lld ulp, %zu of %zu pieces missed; cone.fast worst "
              "%lld ulp, %zu missed\n",
              static_cast<long long>(stable_far.ulp), stable_far.misses, stable_far.checked + stable_far.misses,
              static_cast<long long>(fast_far.ulp), fast_far.misses);
}

// r0 == r1 is a cylinder: cone.stable decides as cylinder.stable does on the targeted cases, with
// t within a few ulps (away from tangency and the rims), and both agree with the exact references.
TEST(ConeKernels, EqualRadiiAgreeWithCylinderStable) {
  std::size_t compared = 0;
  std::int64_t worst = 0;
  for (std::uint64_t k = 0; k < 600; ++k) {
    Cone c = gen::cone_for(gen::Dist::kTargeted, kSeed + 1, k / 8);
    c.r1 = c.r0 = std::max(c.r0, c.r1);
    const Ray r = gen::cone_ray(gen::Dist::kTargeted, kSeed + 1, (k / 8) * gen::kRaysPerPrimitive + k % 8, c);
    if (is_degenerate(c) || !is_valid(r)) continue;
    const Cylinder y{c.p0, c.p1, c.r0, c.caps};
    const ref::ExactConeHit ec = ref::cone(r, c);
    const ref::ExactCylinderHit ey = ref::cylinder(r, y);
    ASSERT_EQ(ec.status, ey.status) << io::describe(r) << " " << io::describe(c) << " seed " << kSeed + 1;
    for (int p = 0; p < 4; ++p) {
      ASSERT_EQ(ec.in[p], ey.in[p]) << io::describe(r) << " " << io::describe(c);
      if (ec.in[p]) ASSERT_EQ(ec.ts[p], ey.ts[p]);
    }
    if (ec.status != kHit || ec.on_rim || std::fabs(ec.gap) < 0x1p-4) continue;
    const TraceResult a = trace("cone.stable", scene_of(c), one(r), Query::kClosest, kFieldT | kFieldId);
    const TraceResult b = trace("cylinder.stable", scene_of(y), one(r), Query::kClosest, kFieldT | kFieldId);
    ASSERT_EQ(a.hits.status[0], b.hits.status[0]) << io::describe(r) << " " << io::describe(c) << " seed " << kSeed + 1;
    if (a.hits.status[0] != kHit) continue;
    EXPECT_EQ(a.hits.sub[0], b.hits.sub[0]) << io::describe(r) << " " << io::describe(c);
    const std::int64_t d = std::abs(ref::ulp_diff(a.hits.t[0], b.hits.t[0]));
    EXPECT_LE(d, 16) << io::describe(r) << " " << io::describe(c);
    worst = std::max(worst, d);
    ++compared;
  }
  EXPECT_GT(compared, 100u);
  std::printf("r0 == r1: %zu closest hits compared with cylinder.stable, worst %lld ulp apart\n", compared,
              static_cast<long long>(worst));
}

// Frozen: a cone of radius 2^-4 seen from 2^16 radii away: cone.fast's c loses the radius;
// cone.stable, which moves the origin next to the cone first, keeps the root.
TEST(ConeKernels, FarOriginStableKeepsTheRoot) {
  const Cone c{{0.5f, -0.25f, 1.0f}, 0.0625f, {1.5f, 0.75f, 2.0f}, 0.03125f, true};
  const Ray r{{4097.0f, -4095.75f, 1.5f}, {-1.0f, 1.0f, 0.0f}};  // through the axis at (1, 0.25, 1.5)
  const ref::ExactConeHit e = ref::cone(r, c);
  ASSERT_EQ(e.status, kHit);
  const TraceResult s = trace("cone.stable", scene_of(c), one(r), Query::kClosest, kFieldT);
  ASSERT_EQ(s.hits.status[0], kHit);
  EXPECT_LE(std::abs(ref::ulp_diff(s.hits.t[0], e.t)), kStableBound);
  const TraceResult f = trace("cone.fast", scene_of(c), one(r), Query::kClosest, kFieldT);
  std::printf("far origin: exact t %a, stable %a, fast %s %a\n", static_cast<double>(e.t), static_cast<double>(s.hits.t[0]),
              f.hits.status[0] == kHit ? "hit" : "miss", static_cast<double>(f.hits.t[0]));
}

TEST(ConeReference, ExactDecisionsAndRounding) {
  const ref::ExactConeHit t = ref::cone(Ray{{2, -9, 2}, {0, 1, 0}}, kCone);
  EXPECT_TRUE(t.tangent);
  EXPECT_EQ(t.count, 1);
  EXPECT_EQ(t.t, 9.0f);
  EXPECT_EQ(t.gap, 0.0);
  // Parallel to a generator: a = 0, one rational root.
  const ref::ExactConeHit lin = ref::cone(Ray{{9, 0, -6}, {-1, 0, 1}}, kOpen);
  EXPECT_TRUE(lin.parallel);
  EXPECT_EQ(lin.count, 1);
  EXPECT_EQ(lin.t, 9.5f);
  // On the generator: a = b = 0, no side root; cap 0 on its rim.
  const ref::ExactConeHit on = ref::cone(Ray{{8, 0, -4}, {-1, 0, 1}}, kCone);
  EXPECT_TRUE(on.parallel);
  EXPECT_TRUE(on.on_rim);
  EXPECT_EQ(on.sub, 2);
  // One ulp outside the rim of cap 0 along −z: missed.
  EXPECT_EQ(ref::cone(Ray{{std::nextafter(4.0f, 5.0f), 0, 3}, {0, 0, -1}}, kOpen).status, kMiss);
  // Irrational roots: x² + y² = (1 − z)² at z = 0.5, from (−2, 0.25, 0.5) along +x: x = ∓√(0.25 − 0.0625).
  const Cone unit{{0, 0, 0}, 1, {0, 0, 1}, 0, false};
  const ref::ExactConeHit irr = ref::cone(Ray{{-2, 0.25f, 0.5f}, {1, 0, 0}}, unit);
  ASSERT_EQ(irr.count, 2);
  EXPECT_EQ(irr.ts[0], static_cast<float>(2.0L - std::sqrt(0.1875L)));
  EXPECT_EQ(irr.ts[1], static_cast<float>(2.0L + std::sqrt(0.1875L)));
  // The closest of equal roots: through the rim point (4, 0, 0) from outside meets the side and
  // cap 0 at the same t; the lower sub is reported.
  const ref::ExactConeHit tie = ref::cone(Ray{{14, 0, -10}, {-1, 0, 1}}, Cone{{0, 0, 0}, 4, {0, 0, 4}, 2, true});
  ASSERT_TRUE(tie.in[0] && tie.in[2]) << tie.count;
  EXPECT_EQ(tie.ts[0], tie.ts[2]);
  EXPECT_EQ(tie.sub, 0);
}

TEST(ConeRaygen, ReproducibleAndCoversTheCases) {
  std::size_t rim = 0, parallel = 0, tangent = 0, on_surface = 0, degenerate = 0, invalid = 0, hits = 0, rays = 0;
  std::size_t equal = 0, apex = 0;
  float rmin = kMaxFloat, rmax = 0.0f;
  for (gen::Dist d : gen::kAllDists) {
    for (std::uint64_t b = 0; b < 12; ++b) {
      const Cone c = gen::cone_for(d, kSeed, b);
      ASSERT_EQ(io::describe(c), io::describe(gen::cone_for(d, kSeed, b)));
      degenerate += is_degenerate(c);
      equal += !is_degenerate(c) && c.r0 == c.r1;
      apex += !is_degenerate(c) && (c.r0 == 0.0f || c.r1 == 0.0f);
      for (std::uint64_t k = 0; k < 24; ++k) {
        const std::uint64_t i = b * gen::kRaysPerPrimitive + k;
        const Ray r = gen::cone_ray(d, kSeed, i, c);
        ASSERT_EQ(io::describe(r), io::describe(gen::cone_ray(d, kSeed, i, c)));
        if (d == gen::Dist::kInvalid) {
          invalid += !is_valid(r);
          continue;
        }
        const ref::ExactConeHit e = ref::cone(r, c);
        ++rays;
        hits += e.status == kHit;
        rim += e.on_rim;
        tangent += e.tangent && e.status == kHit;
        parallel += e.parallel && !(r.dir.x == 0 && r.dir.y == 0 && r.dir.z == 0) && !is_degenerate(c);
        on_surface += e.status == kHit && e.t == 0.0f && r.tnear == 0.0f;
      }
    }
  }
  for (std::uint64_t b = 0; b < 200; ++b) {
    const Cone c = gen::cone_for(gen::Dist::kScale, kSeed, b);
    rmin = std::min(rmin, std::max(c.r0, c.r1));
    rmax = std::max(rmax, std::max(c.r0, c.r1));
  }
  EXPECT_EQ(invalid, 12u * 24u);
  EXPECT_GT(rim, 5u);
  EXPECT_GT(tangent, 10u);
  EXPECT_GT(parallel, 5u);
  EXPECT_GT(on_surface, 10u);
  EXPECT_GT(degenerate, 5u);
  EXPECT_GT(equal, 2u);
  EXPECT_GT(apex, 10u);
  EXPECT_GT(hits, rays / 4);
  EXPECT_LT(rmin, 1e-5f);
  EXPECT_GT(rmax, 1e5f);
  std::printf("cone cases: %zu of %zu rays hit; %zu exactly on a rim, %zu tangent hits, %zu parallel to a generator, "
              "%zu starting on the surface; %zu degenerate cones, %zu with r0 == r1, %zu with an apex; scale radii "
              "%g ... %g\n",
              hits, rays, rim, tangent, parallel, on_surface, degenerate, equal, apex, static_cast<double>(rmin),
              static_cast<double>(rmax));
}

TEST(ConeScene, JsonRoundTripAndErrors) {
  const std::string text = R"({"primitives": [
      {"type": "cone", "p0": [1, 2, 3], "r0": 0.5, "p1": [1, 2, "0x1.8p+2"], "r1": 0, "caps": true},
      {"type": "sphere", "center": [0, 0, 0], "radius": 1},
      {"type": "cone", "p0": [0, 0, 0], "r0": 0, "p1": [1, 1, 1], "r1": 0, "caps": false}]})";
  const Scene s = io::parse_scene_json(text, "scene.json");
  ASSERT_EQ(s.cones.size(), 2u);
  EXPECT_EQ(s.cones.ids, (std::vector<std::int32_t>{0, 2}));
  EXPECT_EQ(s.cones.items[0].p1.z, 6.0f);
  EXPECT_EQ(s.cones.items[0].r0, 0.5f);
  EXPECT_TRUE(s.cones.items[0].caps);
  EXPECT_FALSE(s.cones.items[1].caps);
  EXPECT_TRUE(is_degenerate(s.cones.items[1]));  // both radii 0: accepted, missed by every ray
  for (io::FloatFormat f : {io::FloatFormat::kShortest, io::FloatFormat::kHex}) {
    const Scene back = io::parse_scene_json(io::format_scene_json(s, f), "back.json");
    EXPECT_EQ(io::format_scene_json(back, io::FloatFormat::kHex), io::format_scene_json(s, io::FloatFormat::kHex));
    EXPECT_EQ(back.cones.ids, s.cones.ids);
  }
  const std::string head = R"({"primitives": [{"type": "cone", )";
  EXPECT_EQ(json_error(head + R"("p0": [0, 0, 0], "r0": 1, "p1": [0, 0, 0], "r1": 0, "caps": true}]})"),
            "s.json: primitives[0].p1: p1 equals p0 (zero-length axis)");
  EXPECT_EQ(json_error(head + R"("p0": [0, 0, 0], "r0": -1, "p1": [0, 0, 1], "r1": 0, "caps": true}]})"),
            "s.json: primitives[0].r0: negative radius");
  EXPECT_EQ(json_error(head + R"("p0": [0, 0, 0], "r0": 1, "p1": [0, 0, 1], "r1": -0.5, "caps": true}]})"),
            "s.json: primitives[0].r1: negative radius");
  EXPECT_EQ(json_error(head + R"("p0": [0, 0, 0], "r0": 1, "p1": [0, 0, 1], "caps": true}]})"),
            "s.json: primitives[0].r1: missing field");
  EXPECT_EQ(json_error(head + R"("p0": [0, 0, 0], "r0": 1, "p1": [0, 0, 1], "r1": 0, "caps": "yes"}]})"),
            "s.json: primitives[0].caps: expected true or false, got a string");
  EXPECT_EQ(json_error(head + R"("p0": [-3e38, 0, 0], "r0": 1, "p1": [3e38, 0, 0], "r1": 0, "caps": true}]})"),
            "s.json: primitives[0].p1: the axis p1 - p0 is longer than the float range");
  const std::string nan = json_error(head + R"("p0": [0, "nan", 0], "r0": 1, "p1": [0, 0, 1], "r1": 0, "caps": true}]})");
  EXPECT_EQ(nan.rfind("s.json: primitives[0].p0[1]: ", 0), 0u) << nan;
  const std::string inf = json_error(head + R"("p0": [0, 0, 0], "r0": 1, "p1": [0, 0, 1], "r1": "inf", "caps": true}]})");
  EXPECT_EQ(inf.rfind("s.json: primitives[0].r1: ", 0), 0u) << inf;
  const std::string size = json_error(head + R"("p0": [0, 0, 0], "r0": 1, "p1": [0, 0, 1, 2], "r1": 0, "caps": true}]})");
  EXPECT_EQ(size.rfind("s.json: primitives[0].p1: ", 0), 0u) << size;
  const std::string key = json_error(head + R"("p0": [0, 0, 0], "r0": 1, "p1": [0, 0, 1], "r1": 0, "caps": true, "radius": 1}]})");
  EXPECT_EQ(key.rfind("s.json: primitives[0].radius: unknown key for cone", 0), 0u) << key;
  EXPECT_EQ(io::describe(Cone{{0, 0, 0}, 0.5f, {0, 0, 1}, 0, false}),
            "cone p0=(0x0p+0,0x0p+0,0x0p+0) r0=0x1p-1 p1=(0x0p+0,0x0p+0,0x1p+0) r1=0x0p+0 open");
}

TEST(ConeScene, MixedSceneEveryQueryAndIsa) {
  // Along +z from z = −10: box [−6, −5] (t 4 … 5), sphere r 1 at 0 (t 9, 11), triangle at z = 3
  // (t 13), cylinder r 1 around z from 5 to 6 (caps at t 15, 16), capped cone from radius 2 at
  // z = 8 to the apex at z = 10, entered through cap 0 at t 18 and left through the apex (t 20).
  // A second ray along +x at z = 9 meets the cone's side only (radius 1: t 9, 11 from x = −10).
  Scene s;
  s.add(Box{{-1, -1, -6}, {1, 1, -5}});
  s.add(Sphere{{0, 0, 0}, 1});
  s.add(Triangle{{-2, -2, 3}, {2, -2, 3}, {0, 2, 3}});
  s.add(Cylinder{{0, 0, 5}, {0, 0, 6}, 1, true});
  s.add(Cone{{0, 0, 8}, 2, {0, 0, 10}, 0, true});
  RayBatch rays(3);
  rays.set(0, Ray{{0, 0, -10}, {0, 0, 1}});
  rays.set(1, Ray{{-10, 0, 9}, {1, 0, 0}});
  rays.set(2, Ray{{0, 0, 20}, {0, 0, 1}});  // nothing ahead
  for (Isa isa : kAllIsas) {
    if (!isa_supported(isa)) continue;
    for (const char* ck : kNames) {
      const Variant* chosen[] = {&variant("box.slab_robust"), &variant("sphere.stable"), &variant("triangle.watertight"),
                                 &variant("cylinder.stable"), &variant(ck)};
      TraceResult c, a, n, any;
      trace_scene(s, rays, {Query::kClosest, kAllFields}, isa, chosen, c);
      trace_scene(s, rays, {Query::kAll, kAllFields}, isa, chosen, a);
      trace_scene(s, rays, {Query::kCount, 0}, isa, chosen, n);
      trace_scene(s, rays, {Query::kAny, 0}, isa, chosen, any);
      EXPECT_EQ(c.hits.t[0], 4.0f);
      EXPECT_EQ(c.hits.id[1], 4);
      EXPECT_EQ(c.hits.sub[1], 0);
      EXPECT_EQ(c.hits.t[1], 9.0f);
      EXPECT_EQ(c.hits.status[2], kMiss);
      EXPECT_EQ(n.hits.count[0], 8) << ck;  // box, two sphere roots, triangle, two caps, cone cap and apex
      EXPECT_EQ(n.hits.count[1], 2);
      EXPECT_EQ(any.hits.status[1], kHit);
      EXPECT_EQ(any.hits.status[2], kMiss);
      std::vector<std::tuple<float, std::int32_t, std::int32_t>> got;
      for (const HitRecord& h : a.all)
        if (h.ray == 0) got.push_back({h.t, h.id, h.sub});
      const std::vector<std::tuple<float, std::int32_t, std::int32_t>> want = {
          {4, 0, -1}, {9, 1, 0}, {11, 1, 1}, {13, 2, -1}, {15, 3, 2}, {16, 3, 3}, {18, 4, 2}, {20, 4, 0}};
      EXPECT_EQ(got, want) << isa_name(isa) << " " << ck;
    }
  }
}

TEST(ConeEmbree, EveryEntryPointMatchesTheLibrary) {
  Scene s;
  s.add(Cone{{0, 0, -2}, 0.5f, {0, 0, 2}, 0.125f, true});
  s.add(Cone{{-1, 0.25f, 3}, 0, {1, 0.25f, 4}, 0.375f, false});
  s.add(Cone{{0, 0, 6}, 0, {0, 0, 7}, 0, true});  // degenerate: left out silently
  const std::size_t n = 41;
  RayBatch rays(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float x = -0.6f + 0.03f * static_cast<float>(i);
    rays.set(i, Ray{{x, 0.125f, -10}, {0.001953125f * static_cast<float>(i % 5), 0, 1}});
  }
  rays.set(n - 1, Ray{{0, 0, -10}, {0, 0, 1}, -30, 9});  // tnear < 0: split into two Embree rays
  const Variant* lib[] = {&variant("cone.stable")};
  TraceResult want;
  trace_scene(s, rays, {Query::kClosest, kFieldT | kFieldId}, Isa::kScalar, lib, want);
  std::size_t hits = 0;
  for (std::size_t i = 0; i < n; ++i) hits += want.hits.status[i] == kHit;
  EXPECT_GT(hits, 10u);
  embree::Device device("threads=1,verbose=0");
  for (const embree::CallbackTable* cb : {&embree::reference_callbacks(), &embree::robust_kernel_callbacks()}) {
    const embree::EmbreeScene es(device, s, *cb);
    EXPECT_FALSE(es.is_native(PrimitiveType::kCone));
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
        // The reference callback gives the exact reference's t; the kernel callback cone.stable's.
        const float exact = ref::cone(r, s.cones.items[static_cast<std::size_t>(want.hits.id[i])]).t;
        EXPECT_EQ(c.hits.t[i], cb == &embree::reference_callbacks() ? exact : want.hits.t[i]) << where;
      }
      if (ep == embree::EntryPoint::k4) EXPECT_GT(stats.calls_by_width[4], 0u);
      if (ep == embree::EntryPoint::k8) EXPECT_GT(stats.calls_by_width[8], 0u);
      if (ep == embree::EntryPoint::k16) EXPECT_GT(stats.calls_by_width[16], 0u);
      if (ep == embree::EntryPoint::k1) EXPECT_GT(stats.calls_by_width[1], 0u);
      // rtcOccluded* through the same entry point.
      TraceResult any;
      embree::trace(es, rays, {Query::kAny, 0}, ep, any);
      for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(any.hits.status[i], want.hits.status[i]) << where << " " << i;
      // All hits: one record per cone and ray, naming the closest piece.
      TraceResult all;
      embree::trace(es, rays, {Query::kAll, kFieldT | kFieldId}, ep, all);
      for (const HitRecord& h : all.all) {
        EXPECT_GE(h.sub, 0) << where;
        EXPECT_LE(h.sub, 3) << where;
      }
    }
  }
  // A cone beyond Embree's range is listed.
  Scene far;
  far.add(Cone{{0, 0, 0}, 1e19f, {0, 0, 1}, 0, true});
  const embree::EmbreeScene ef(device, far, embree::reference_callbacks());
  ASSERT_EQ(ef.unrepresentable().size(), 1u);
  EXPECT_EQ(ef.unrepresentable()[0].type, PrimitiveType::kCone);
}

class ConeCli : public testing::CliTest {
 protected:
  void write(const std::string& name, const std::string& text) const { std::ofstream(path(name)) << text; }
};

TEST_F(ConeCli, TraceWithAKernelListAndBadScenes) {
  // A box at x in [−16, −15], then kCone across at z = 1 (radius 3): side at x = −3 and x = 3.
  write("s.json", R"({"primitives": [{"type": "box", "lo": [-16, -1, -1], "hi": [-15, 1, 2]},
      {"type": "cone", "p0": [0, 0, 0], "r0": 4, "p1": [0, 0, 4], "r1": 0, "caps": true}]})");
  write("r.csv", "-20,0,1,1,0,0\n");
  for (const char* k : {"cone.fast,box.slab", "box.slab_robust,cone.stable"}) {
    const testing::CliRun r = run({"trace", "--scene", path("s.json"), "--rays", path("r.csv"), "--query", "all", "--kernel", k,
                                   "--fields", "t,id"});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.out,
              "ray,status,t,t_exit,id,sub\n"
              "0,hit,4,5,0,-1\n"
              "0,hit,17,17,1,0\n"
              "0,hit,23,23,1,1\n")
        << k;
  }
  write("bad.json", R"({"primitives": [{"type": "cone", "p0": [0, 0, 0], "r0": 4, "p1": [0, 0, 4], "r1": -1, "caps": true}]})");
  const testing::CliRun b = run({"trace", "--scene", path("bad.json"), "--rays", path("r.csv")});
  EXPECT_EQ(b.code, 2);
  EXPECT_TRUE(b.out.empty());
  EXPECT_EQ(testing::line_count(b.err), 1u) << b.err;
  EXPECT_NE(b.err.find("primitives[0].r1: negative radius"), std::string::npos) << b.err;
  const testing::CliRun k = run({"trace", "--scene", path("s.json"), "--rays", path("r.csv"), "--kernel", "cone.nope"});
  EXPECT_EQ(k.code, 2);
  EXPECT_EQ(testing::line_count(k.err), 1u) << k.err;
  const testing::CliRun two = run({"trace", "--scene", path("s.json"), "--rays", path("r.csv"), "--kernel", "cone.fast,cone.stable"});
  EXPECT_EQ(two.code, 2);
  EXPECT_EQ(testing::line_count(two.err), 1u) << two.err;
}

}  // namespace
}  // namespace isect
