// Tests of the timing harness (perf/): the baselines compute the right thing, the workloads hit
// what they claim, measure() yields usable numbers, and the bench and crossover JSON carry their
// documented keys. Nothing here asserts a speed.
#include <gtest/gtest.h>

#include "isect/io/describe.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <array>
#include <cstdio>
#include <fstream>
#include <sys/wait.h>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "isect/box.h"
#include "isect/box_block.h"
#include "isect/triangle_block.h"
#include "isect/dispatch.h"
#include "isect/perf/baseline.h"
#include "isect/perf/bench.h"
#include "isect/perf/crossover.h"
#include "isect/perf/embree_column.h"
#include "isect/perf/obligations.h"
#include "isect/perf/roof.h"
#include "isect/perf/timer.h"
#include "isect/perf/workload.h"

namespace isect {
namespace {

using perf::kUnitBox;

// Signed length of the part of the segment inside the box, in double (exact enough to classify
// rays whose answer is not decided within a margin of the boundary).
double inside_length(const Ray& r, const Box& b) {
  double lo = r.tnear, hi = r.tfar;
  for (int a = 0; a < 3; ++a) {
    const double o = r.org[a], d = r.dir[a];
    if (d == 0.0) {
      if (o < b.lo[a] || o > b.hi[a]) return -1.0;
      continue;
    }
    double t0 = (b.lo[a] - o) / d, t1 = (b.hi[a] - o) / d;
    if (t0 > t1) std::swap(t0, t1);
    lo = std::max(lo, t0);
    hi = std::min(hi, t1);
  }
  return hi - lo;
}

constexpr double kMargin = 1e-3;


// Workload rays followed by general random rays (origins in [-2, 3]^3, random directions,
// some starting inside, some with short segments), all away from the boundary.
RayBatch mixed_rays(std::uint64_t seed, std::size_t n_workload, std::size_t n_random) {
  std::vector<Ray> rays;
  for (std::size_t i = 0; i < n_workload; ++i) rays.push_back(perf::workload_ray(seed, i));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> pos(-2.0f, 3.0f), dir(-1.0f, 1.0f), len(0.0f, 6.0f);
  while (rays.size() < n_workload + n_random) {
    Ray r;
    r.org = {pos(rng), pos(rng), pos(rng)};
    r.dir = {dir(rng), dir(rng), dir(rng)};
    r.tnear = 0.0f;
    r.tfar = len(rng);
    if (std::fabs(inside_length(r, kUnitBox)) > kMargin) rays.push_back(r);
  }
  RayBatch b(rays.size());
  for (std::size_t i = 0; i < rays.size(); ++i) b.set(i, rays[i]);
  return b;
}

TEST(PerfWorkload, AboutHalfTheRaysHitWithMargin) {
  const std::uint64_t seed = 11;
  const std::size_t n = 20000;
  std::size_t hits = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Ray r = perf::workload_ray(seed, i);
    const double len = inside_length(r, kUnitBox);
    const bool built_hit = perf::workload_ray_hits(seed, i);
    ASSERT_GT(std::fabs(len), kMargin) << "seed " << seed << " ray " << i << ": " << io::describe(r);
    ASSERT_EQ(len > 0.0, built_hit) << "seed " << seed << " ray " << i << ": " << io::describe(r);
    hits += built_hit ? 1 : 0;
  }
  const double f = static_cast<double>(hits) / n;
  EXPECT_GT(f, 0.45) << "seed " << seed;
  EXPECT_LT(f, 0.55) << "seed " << seed;
}

TEST(PerfWorkload, BatchIsPrefixOfLargerBatch) {
  const RayBatch a = perf::make_rays(100, 3), b = perf::make_rays(1000, 3);
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Ray ra = a.get(i), rb = b.get(i);
    ASSERT_EQ(ra.org, rb.org) << "ray " << i;
    ASSERT_EQ(ra.dir, rb.dir) << "ray " << i;
  }
  EXPECT_NE(perf::make_rays(1, 3).get(0).org, perf::make_rays(1, 4).get(0).org);
}

TEST(PerfBaseline, PlainSlabAgreesWithRegisteredRobustKernel) {
  const std::uint64_t seed = 0x5eed;
  const RayBatch rays = mixed_rays(seed, 3000, 3000);
  AlignedVector<float> t(rays.padded_size());
  AlignedVector<std::int32_t> status(rays.padded_size());
  perf::plain_slab_rays(rays, kUnitBox, t.data(), status.data());

  const Variant* v = find_variant("box.slab_robust");
  ASSERT_NE(v, nullptr) << "box.slab_robust is not registered";
  const Scene scene = perf::unit_scene(PrimitiveType::kBox);
  int isas_checked = 0;
  for (Isa isa : kAllIsas) {
    if (!isa_supported(isa) || v->trace[static_cast<int>(isa)] == nullptr) continue;
    ++isas_checked;
    TraceResult out;
    v->trace[static_cast<int>(isa)](scene, rays, TraceRequest{Query::kClosest, kFieldT}, out);
    ASSERT_GE(out.hits.status.size(), rays.size());
    for (std::size_t i = 0; i < rays.size(); ++i) {
      const bool kernel_hit = out.hits.status[i] == kHit;
      ASSERT_EQ(status[i] == 1, kernel_hit)
          << "seed " << seed << " ray " << i << " isa " << isa_name(isa) << ": " << io::describe(rays.get(i));
      if (kernel_hit) {  // both are the entry point; the margin keeps them far from any tie
        ASSERT_NEAR(t[i], out.hits.t[i], 1e-4f * std::max(1.0f, t[i])) << "seed " << seed << " ray " << i;
      }
    }
  }
  EXPECT_GT(isas_checked, 0);
}

// The checks every obliged loop shares, level by level (baseline.h): level 0 is the textbook loop
// bit for bit (t0, s0); from level 1 on an invalid ray misses, and from level 2 on it is reported
// as −1; a valid ray gets status 0 or 1, and the textbook's when `as_plain` (the levels that do not
// change decisions on these rays). `run(level)` fills t and s; `own(level, i, ray)` checks what the
// level adds. Every failure names the seed, the level and the ray.
template <class Run, class Own>
void check_obliged_levels(std::uint64_t seed, const RayBatch& rays, int levels, const float* t0, const std::int32_t* s0,
                          const float* t, const std::int32_t* s, bool as_plain, Run run, Own own) {
  for (int l = 0; l < levels; ++l) {
    run(l);
    for (std::size_t i = 0; i < rays.size(); ++i) {
      const Ray r = rays.get(i);
      SCOPED_TRACE("seed " + std::to_string(seed) + " level " + std::to_string(l) + " ray " + std::to_string(i) + ": " +
                   io::describe(r));
      if (l == 0) {
        ASSERT_EQ(s[i], s0[i]);
        ASSERT_TRUE(std::memcmp(&t[i], &t0[i], sizeof(float)) == 0);
        continue;
      }
      if (!is_valid(r)) {
        ASSERT_EQ(s[i], l >= 2 ? -1 : 0);
        continue;
      }
      ASSERT_TRUE(s[i] == 0 || s[i] == 1);
      if (as_plain) ASSERT_EQ(s[i], s0[i]);
      own(l, i, r);
      if (::testing::Test::HasFatalFailure()) return;
    }
  }
}

// Each level of plain_slab_obliged_rays keeps the promise it adds and the decisions of the ones
// before: kNone is plain_slab_rays; invalid rays miss, then are reported as −1; t_exit is the far
// end of the hit; with zero directions no hit has a NaN t or t_exit. On the margin rays every level
// decides as box.slab_robust does.
TEST(PerfBaseline, ObligedSlabLevelsKeepTheirPromises) {
  const std::uint64_t seed = 0x0b1e;
  const RayBatch margin = mixed_rays(seed, 2000, 2000);
  // Hostile rays: NaN and inf components, tnear > tfar, zero directions with origins on face planes.
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 2.0f);
  std::uniform_int_distribution<int> pick(0, 9);
  RayBatch hostile(4000);
  for (std::size_t i = 0; i < hostile.size(); ++i) {
    Ray r{{u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)}, 0.0f, 10.0f};
    for (int a = 0; a < 3; ++a) {
      const int k = pick(rng);
      if (k == 0) r.dir[a] = 0.0f;
      if (k == 1) r.org[a] = pick(rng) < 5 ? 0.0f : 1.0f;
    }
    const int k = pick(rng);
    if (k == 0) r.org[pick(rng) % 3] = std::nanf("");
    if (k == 1) r.dir[pick(rng) % 3] = std::numeric_limits<float>::infinity();
    if (k == 2) std::swap(r.tnear, r.tfar);
    if (k == 3) r.tfar = std::numeric_limits<float>::infinity();
    hostile.set(i, r);
  }
  const Variant* robust = find_variant("box.slab_robust");
  ASSERT_NE(robust, nullptr);
  TraceResult ref;
  robust->trace[0](perf::unit_scene(PrimitiveType::kBox), margin, TraceRequest{Query::kClosest, kFieldT}, ref);
  const RayBatch* batches[] = {&margin, &hostile};
  for (const RayBatch* rays : batches) {
    const std::size_t p = rays->padded_size();
    AlignedVector<float> t0(p), t(p), t_exit(p);
    AlignedVector<std::int32_t> s0(p), s(p);
    perf::plain_slab_rays(*rays, kUnitBox, t0.data(), s0.data());
    const bool on_margin = rays == &margin;  // the hostile rays' zero directions change decisions
    check_obliged_levels(
        seed, *rays, static_cast<int>(std::size(perf::kSlabObligations)), t0.data(), s0.data(), t.data(), s.data(),
        on_margin,
        [&](int l) { perf::plain_slab_obliged_rays(*rays, kUnitBox, perf::kSlabObligations[l], t.data(), t_exit.data(), s.data()); },
        [&](int l, std::size_t i, const Ray&) {
          if (on_margin) ASSERT_EQ(s[i] == 1, ref.hits.status[i] == kHit);
          if (s[i] == 1 && l >= 3) ASSERT_LE(t[i], t_exit[i]);
          if (s[i] == 1 && l >= 4) ASSERT_TRUE(!std::isnan(t[i]) && !std::isnan(t_exit[i]));
        });
  }
}

// The promise of kZeroDirection in a frozen case: a ray inside the face plane x = 0 with dx = 0
// crosses the closed box's face from z = 0 to z = 1. (0 − 0)·(1/0) is NaN in the textbook formula;
// with 1/d clamped the slab holds for every t.
TEST(PerfBaseline, ObligedSlabHitsARayInsideAFacePlane) {
  RayBatch rays(1);
  rays.set(0, Ray{{0.0f, 0.5f, -1.0f}, {0.0f, 0.0f, 1.0f}, 0.0f, 10.0f});
  AlignedVector<float> t(rays.padded_size()), t_exit(rays.padded_size());
  AlignedVector<std::int32_t> s(rays.padded_size());
  perf::plain_slab_obliged_rays(rays, kUnitBox, perf::SlabObligation::kZeroDirection, t.data(), t_exit.data(), s.data());
  EXPECT_EQ(s[0], 1);
  EXPECT_EQ(t[0], 1.0f);
  EXPECT_EQ(t_exit[0], 2.0f);
}

// perf::make_rays(n, seed, type) with about a quarter of the rays made invalid, chosen by a
// generator seeded with `seed`: one origin component set to bad_org, one direction component to
// bad_dir, or tnear and tfar swapped.
RayBatch spoiled_rays(std::size_t n, std::uint64_t seed, PrimitiveType type, float bad_org, float bad_dir) {
  RayBatch rays = perf::make_rays(n, seed, type);
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> pick(0, 11);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    Ray r = rays.get(i);
    const int k = pick(rng);
    if (k == 0) r.org[pick(rng) % 3] = bad_org;
    if (k == 1) r.dir[pick(rng) % 3] = bad_dir;
    if (k == 2) std::swap(r.tnear, r.tfar);
    rays.set(i, r);
  }
  return rays;
}

// triangle.moller's obliged loop: kNone is plain_moller_rays; invalid rays miss, then are reported
// as −1; the id is 0 on a hit and −1 on a miss. Valid workload rays are decided as by the textbook
// loop at every level.
TEST(PerfBaseline, ObligedMollerLevelsKeepTheirPromises) {
  const std::uint64_t seed = 0x0b1f;
  const RayBatch rays =
      spoiled_rays(3000, seed, PrimitiveType::kTriangle, std::nanf(""), -std::numeric_limits<float>::infinity());
  const std::size_t p = rays.padded_size();
  AlignedVector<float> t0(p), t(p);
  AlignedVector<std::int32_t> s0(p), s(p), id(p), sub(p);
  perf::PlainTriangleOut o;
  o.status = s0.data();
  o.t = t0.data();
  perf::plain_moller_rays(rays, perf::kUnitTriangle, o);
  int hits = 0;
  check_obliged_levels(
      seed, rays, static_cast<int>(std::size(perf::kMollerObligations)), t0.data(), s0.data(), t.data(), s.data(), true,
      [&](int l) {
        perf::plain_moller_obliged_rays(rays, perf::kUnitTriangle, perf::kMollerObligations[l], t.data(), id.data(),
                                        sub.data(), s.data());
      },
      [&](int l, std::size_t i, const Ray&) {
        if (l >= 3) {
          ASSERT_EQ(id[i], s[i] == 1 ? 0 : -1);
          ASSERT_EQ(sub[i], -1);
        }
        hits += l == 4 && s[i] == 1;
      });
  EXPECT_GT(hits, 500);
}

// The double bar of triangle.moller_double keeps the same promises at each level as the float
// one. Its t, computed in double and rounded once, is within one float ulp of the
// triangle.moller_double kernel's (both are double arithmetic rounded to float), and the two decide
// every valid ray alike except within double rounding of an edge (none expected here).
TEST(PerfBaseline, ObligedMollerDoubleLevelsKeepTheirPromises) {
  const std::uint64_t seed = 0x0b21;
  const RayBatch rays =
      spoiled_rays(3000, seed, PrimitiveType::kTriangle, std::numeric_limits<float>::infinity(), std::nanf(""));
  const std::size_t p = rays.padded_size();
  AlignedVector<float> t0(p), t(p);
  AlignedVector<std::int32_t> s0(p), s(p), id(p), sub(p);
  perf::plain_moller_double_obliged_rays(rays, perf::kUnitTriangle, perf::MollerObligation::kNone, t0.data(), id.data(),
                                         sub.data(), s0.data());
  TraceResult ref;
  find_variant("triangle.moller_double")->trace[0](perf::unit_scene(PrimitiveType::kTriangle), rays,
                                                   TraceRequest{Query::kClosest, kFieldT}, ref);
  int hits = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    if (!is_valid(rays.get(i))) continue;
    SCOPED_TRACE("seed " + std::to_string(seed) + " ray " + std::to_string(i) + ": " + io::describe(rays.get(i)));
    ASSERT_EQ(s0[i], ref.hits.status[i] == kHit ? 1 : 0);
    if (s0[i] != 1) continue;
    ++hits;
    ASSERT_LE(std::fabs(t0[i] - ref.hits.t[i]), std::numeric_limits<float>::epsilon() * std::fabs(ref.hits.t[i]));
  }
  EXPECT_GT(hits, 500);
  check_obliged_levels(
      seed, rays, static_cast<int>(std::size(perf::kMollerObligations)), t0.data(), s0.data(), t.data(), s.data(), true,
      [&](int l) {
        perf::plain_moller_double_obliged_rays(rays, perf::kUnitTriangle, perf::kMollerObligations[l], t.data(),
                                               id.data(), sub.data(), s.data());
      },
      [&](int l, std::size_t i, const Ray&) {
        if (l >= 3) {
          ASSERT_EQ(id[i], s[i] == 1 ? 0 : -1);
          ASSERT_EQ(sub[i], -1);
        }
      });
}

// The promise of kSubnormalDirections in a frozen case: the direction (0x1.fffffcp-127, 0, 0) is
// subnormal, so every kernel reads it as a zero direction, which misses. The textbook loop divides
// by its tiny (subnormal) det and hits the triangle at t ≈ 6e37.
TEST(PerfBaseline, ObligedMollerReadsSubnormalDirectionsAsZero) {
  RayBatch rays(1);
  rays.set(0, Ray{{-1.0f, 0.5f, 0.5f}, {0x1.fffffcp-127f, 0.0f, 0.0f}, 0.0f, kMaxFloat});
  AlignedVector<float> t(rays.padded_size());
  AlignedVector<std::int32_t> s(rays.padded_size()), id(rays.padded_size()), sub(rays.padded_size());
  perf::plain_moller_obliged_rays(rays, perf::kUnitTriangle, perf::MollerObligation::kId, t.data(), id.data(), sub.data(),
                                  s.data());
  EXPECT_EQ(s[0], 1) << "the textbook arithmetic no longer hits: pick another frozen ray";
  perf::plain_moller_obliged_rays(rays, perf::kUnitTriangle, perf::MollerObligation::kSubnormalDirections, t.data(),
                                  id.data(), sub.data(), s.data());
  EXPECT_EQ(s[0], 0);
  EXPECT_EQ(id[0], -1);
  TraceResult out;
  find_variant("triangle.moller")->trace[0](perf::unit_scene(PrimitiveType::kTriangle), rays,
                                            TraceRequest{Query::kClosest, kFieldT}, out);
  EXPECT_EQ(out.hits.status[0], kMiss);
}

// sphere.naive's obliged loop: kNone is plain_sphere_rays; invalid rays miss, then are reported as
// −1; id is 0 / −1 and sub the root (0 from outside, 1 from inside). Valid workload rays are
// decided as by the textbook loop at every level.
TEST(PerfBaseline, ObligedSphereLevelsKeepTheirPromises) {
  const std::uint64_t seed = 0x0b20;
  RayBatch rays = perf::make_rays(3000, seed, PrimitiveType::kSphere);
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> pick(0, 11);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    Ray r = rays.get(i);
    const int k = pick(rng);
    if (k == 0) r.dir[pick(rng) % 3] = std::nanf("");
    if (k == 1) r.org[pick(rng) % 3] = std::numeric_limits<float>::infinity();
    if (k == 2) std::swap(r.tnear, r.tfar);
    if (k == 3) r.org = glm::vec3(0.5f, 0.5f, 0.5f) + 0.25f * (r.org - glm::vec3(0.5f));  // closer: some start inside
    rays.set(i, r);
  }
  const std::size_t p = rays.padded_size();
  AlignedVector<float> t0(p), t(p);
  AlignedVector<std::int32_t> s0(p), s(p), id(p), sub(p);
  perf::PlainSphereOut o;
  o.status = s0.data();
  o.t = t0.data();
  perf::plain_sphere_rays(rays, perf::kUnitSphere, o);
  int inside = 0;
  check_obliged_levels(
      seed, rays, static_cast<int>(std::size(perf::kSphereObligations)), t0.data(), s0.data(), t.data(), s.data(), true,
      [&](int l) {
        perf::plain_sphere_obliged_rays(rays, perf::kUnitSphere, perf::kSphereObligations[l], t.data(), id.data(),
                                        sub.data(), s.data());
      },
      [&](int l, std::size_t i, const Ray& r) {
        if (l < 3) return;
        ASSERT_EQ(id[i], s[i] == 1 ? 0 : -1);
        const double dist = glm::length(glm::dvec3(r.org) - glm::dvec3(0.5));
        if (s[i] == 1 && std::fabs(dist - 0.5) > 1e-3) ASSERT_EQ(sub[i], dist < 0.5 ? 1 : 0);
        if (s[i] != 1) ASSERT_EQ(sub[i], -1);
        inside += l == 3 && s[i] == 1 && sub[i] == 1;
      });
  EXPECT_GT(inside, 20) << "no ray started inside the sphere";
}

// The promise of kFiniteCoefficients in a frozen case: the direction (1e-20, 0, 0) is a normal
// float, but d·d = 1e-40 underflows below 2^-126, which sphere.naive (and every level from
// kFiniteCoefficients on) reads as a miss; the textbook arithmetic, in subnormals, finds the sphere
// at t ≈ 1e20.
TEST(PerfBaseline, ObligedSphereMissesWhenDDotDUnderflows) {
  RayBatch rays(1);
  rays.set(0, Ray{{-1.0f, 0.5f, 0.5f}, {1e-20f, 0.0f, 0.0f}, 0.0f, kMaxFloat});
  AlignedVector<float> t(rays.padded_size());
  AlignedVector<std::int32_t> s(rays.padded_size()), id(rays.padded_size()), sub(rays.padded_size());
  perf::plain_sphere_obliged_rays(rays, perf::kUnitSphere, perf::SphereObligation::kIdSub, t.data(), id.data(),
                                  sub.data(), s.data());
  EXPECT_EQ(s[0], 1) << "the textbook arithmetic no longer hits: pick another frozen ray";
  perf::plain_sphere_obliged_rays(rays, perf::kUnitSphere, perf::SphereObligation::kFiniteCoefficients, t.data(),
                                  id.data(), sub.data(), s.data());
  EXPECT_EQ(s[0], 0);
  EXPECT_EQ(sub[0], -1);
  TraceResult out;
  find_variant("sphere.naive")->trace[0](perf::unit_scene(PrimitiveType::kSphere), rays,
                                         TraceRequest{Query::kClosest, kFieldT}, out);
  EXPECT_EQ(out.hits.status[0], kMiss);
}

TEST(PerfObligations, JsonHasDocumentedKeys) {
  perf::ObligationOptions o;
  o.variants = {"box.slab", "triangle.moller", "triangle.moller_double", "sphere.naive"};
  o.batches = {512};
  o.min_time = 0.002;
  o.repetitions = 3;
  const perf::ObligationResult r = perf::run_obligations(o);
  std::size_t supported = 0;
  for (Isa isa : kAllIsas) supported += isa_supported(isa) ? 1 : 0;
  // triangle.moller_double's ladder: the float textbook loop, then the double loop at every level.
  ASSERT_EQ(r.levels.size(), std::size(perf::kSlabObligations) + 2 * std::size(perf::kMollerObligations) + 1 +
                                 std::size(perf::kSphereObligations));
  // box.slab, triangle.moller, triangle.moller_double, sphere.naive and sphere.stable
  ASSERT_EQ(r.kernels.size(), 5 * supported);
  ASSERT_EQ(r.embree.size(), 4u);  // one per ladder and batch
  const nlohmann::json j = perf::obligations_json(r);
  EXPECT_EQ(j["schema"], "isect.obligations/1");
  for (const auto& l : j["levels"]) {
    for (const char* key : {"variant", "rays", "level", "obligation", "rays_per_s", "ratio_plain"})
      ASSERT_TRUE(l.contains(key)) << l.dump();
    EXPECT_GT(l["rays_per_s"]["median"].get<double>(), 0.0) << l.dump();
  }
  for (const auto& k : j["kernels"]) {
    for (const char* key :
         {"rays", "ladder", "variant", "isa", "query", "fields", "rays_per_s", "ratio_plain", "ratio_same_contract"})
      ASSERT_TRUE(k.contains(key)) << k.dump();
    EXPECT_GT(k["ratio_same_contract"]["median"].get<double>(), 0.0) << k.dump();
  }
  ASSERT_EQ(j["embree"].size(), 4u);
  for (const auto& e : j["embree"]) {
    for (const char* key : {"variant", "rays", "status", "rays_per_s", "ratio_plain"})
      ASSERT_TRUE(e.contains(key)) << e.dump();
    if (e["status"] == "measured") EXPECT_GT(e["rays_per_s"]["median"].get<double>(), 0.0) << e.dump();
    else EXPECT_TRUE(e["rays_per_s"].is_null()) << e.dump();
  }
  EXPECT_NE(perf::format_obligations(r).find("box.slab"), std::string::npos);
  EXPECT_NE(perf::format_obligations(r).find("in double precision"), std::string::npos);
  perf::ObligationOptions bad;
  bad.variants = {"box.slab_robust"};
  EXPECT_THROW(perf::run_obligations(bad), std::invalid_argument);
  bad.variants = {};
  EXPECT_THROW(perf::run_obligations(bad), std::invalid_argument);
  bad.variants = {"box.slab"};
  bad.batches = {};
  EXPECT_THROW(perf::run_obligations(bad), std::invalid_argument);
  bad.batches = {0};
  EXPECT_THROW(perf::run_obligations(bad), std::invalid_argument);
  bad.batches = {64};
  bad.repetitions = 0;
  EXPECT_THROW(perf::run_obligations(bad), std::invalid_argument);
}

TEST(PerfBaseline, PlainSlabMatchesExactClassification) {
  const std::uint64_t seed = 77;
  const RayBatch rays = mixed_rays(seed, 1000, 5000);
  AlignedVector<std::int32_t> status(rays.padded_size(), -7), status_only(rays.padded_size(), -7);
  AlignedVector<float> t(rays.padded_size());
  perf::plain_slab_rays(rays, kUnitBox, t.data(), status.data());
  perf::plain_slab_rays(rays, kUnitBox, nullptr, status_only.data());
  for (std::size_t i = 0; i < rays.padded_size(); ++i) {
    if (i >= rays.size()) {  // padding lanes are invalid rays
      ASSERT_EQ(status[i], 0) << "padding lane " << i;
      continue;
    }
    const Ray r = rays.get(i);
    ASSERT_EQ(status[i] == 1, inside_length(r, kUnitBox) > 0.0) << "seed " << seed << " ray " << i << ": " << io::describe(r);
    ASSERT_EQ(status[i], status_only[i]) << "seed " << seed << " ray " << i;
    if (status[i] == 1) {
      const Ray q = r;
      const glm::vec3 p = q.org + t[i] * q.dir;
      // The entry point lies on the box (within float error) or is the origin when it starts inside.
      for (int a = 0; a < 3; ++a) {
        ASSERT_GE(p[a], -1e-4f) << "seed " << seed << " ray " << i;
        ASSERT_LE(p[a], 1.0f + 1e-4f) << "seed " << seed << " ray " << i;
      }
    }
  }
}

TEST(PerfBaseline, PlainBoxesFindsNearestHit) {
  const std::uint64_t seed = 2024;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> pos(-4.0f, 4.0f), ext(0.05f, 1.5f), dir(-1.0f, 1.0f);
  int checked = 0, hits = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const std::size_t m = 1 + trial % 70;
    std::vector<Box> boxes(m);
    perf::BoxArray arr(m);
    for (std::size_t j = 0; j < m; ++j) {
      const glm::vec3 lo{pos(rng), pos(rng), pos(rng)};
      boxes[j] = Box{lo, lo + glm::vec3(ext(rng), ext(rng), ext(rng))};
      arr.set(j, boxes[j]);
    }
    Ray r;
    r.org = {pos(rng) * 2.0f, pos(rng) * 2.0f, pos(rng) * 2.0f};
    r.dir = {dir(rng), dir(rng), dir(rng)};
    // Expected: the smallest entry distance, in double, among clearly hit boxes; skip the trial if
    // any box is undecided within the margin or two entries are too close to order.
    bool decided = true;
    std::vector<std::pair<double, std::size_t>> entries;
    for (std::size_t j = 0; j < m; ++j) {
      const double len = inside_length(r, boxes[j]);
      if (std::fabs(len) <= kMargin) decided = false;
      if (len > 0.0) {
        double lo = r.tnear;
        for (int a = 0; a < 3; ++a) {
          const double d = r.dir[a];
          const double t0 = (boxes[j].lo[a] - r.org[a]) / d, t1 = (boxes[j].hi[a] - r.org[a]) / d;
          lo = std::max(lo, std::min(t0, t1));
        }
        entries.push_back({lo, j});
      }
    }
    std::sort(entries.begin(), entries.end());
    if (entries.size() >= 2 && entries[1].first - entries[0].first < kMargin) decided = false;
    if (!decided) continue;
    ++checked;
    const perf::NearestBox got = perf::plain_slab_boxes(r, arr);
    if (entries.empty()) {
      ASSERT_EQ(got.index, -1) << "seed " << seed << " trial " << trial << ": " << io::describe(r);
    } else {
      ++hits;
      ASSERT_EQ(got.index, static_cast<std::int32_t>(entries[0].second))
          << "seed " << seed << " trial " << trial << ": " << io::describe(r);
      ASSERT_NEAR(got.t, entries[0].first, 1e-4 * std::max(1.0, entries[0].first)) << "seed " << seed << " trial " << trial;
    }
  }
  EXPECT_GT(checked, 200);
  EXPECT_GT(hits, 20);
}

TEST(PerfBaseline, PlainBlockAgreesWithRegisteredBlockKernel) {
  const std::uint64_t seed = 31337;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> pos(-4.0f, 4.0f), ext(0.05f, 1.5f), dir(-1.0f, 1.0f);
  int compared = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const std::size_t m = 1 + trial % 70;
    std::vector<Box> boxes(m);
    perf::BoxArray arr(m);
    for (std::size_t j = 0; j < m; ++j) {
      const glm::vec3 lo{pos(rng), pos(rng), pos(rng)};
      boxes[j] = Box{lo, lo + glm::vec3(ext(rng), ext(rng), ext(rng))};
      arr.set(j, boxes[j]);
    }
    Ray r;
    r.org = {pos(rng) * 2.0f, pos(rng) * 2.0f, pos(rng) * 2.0f};
    r.dir = {dir(rng), dir(rng), dir(rng)};
    AlignedVector<float> t_plain(arr.padded_size());
    std::vector<std::uint32_t> w_plain(arr.padded_size() / 32 + 1);
    perf::plain_slab_block(r, arr, t_plain.data(), w_plain.data());
    const BoxBlock block(boxes);
    for (Isa isa : kAllIsas) {
      if (!isa_supported(isa)) continue;
      AlignedVector<float> t(block.padded_size());
      std::vector<std::uint32_t> w(block.padded_size() / 32 + 1);
      box_block_function(true, isa)(r, block.view(), t.data(), w.data());
      for (std::size_t j = 0; j < m; ++j) {
        if (std::fabs(inside_length(r, boxes[j])) <= kMargin) continue;
        const bool hp = (w_plain[j / 32] >> (j % 32)) & 1u, hk = (w[j / 32] >> (j % 32)) & 1u;
        ASSERT_EQ(hp, hk) << "seed " << seed << " trial " << trial << " box " << j << " isa " << isa_name(isa)
                          << ": " << io::describe(r);
        if (hp) {
          ASSERT_NEAR(t_plain[j], t[j], 1e-4f * std::max(1.0f, t[j])) << "seed " << seed << " trial " << trial;
        }
        ++compared;
      }
    }
    for (std::size_t j = m; j < arr.padded_size(); ++j)
      ASSERT_EQ((w_plain[j / 32] >> (j % 32)) & 1u, 0u) << "padding box " << j << " hit";
  }
  EXPECT_GT(compared, 1000);
}

TEST(PerfBaseline, BoxRowIsHitAtBoxZero) {
  for (std::size_t m : {4u, 8u, 16u, 64u}) {
    const perf::NearestBox h = perf::plain_slab_boxes(perf::box_row_ray(), perf::box_row(m));
    EXPECT_EQ(h.index, 0) << "m " << m;
    EXPECT_FLOAT_EQ(h.t, 1.0f) << "m " << m;  // from x = −1 to the face x = 0 at unit speed
  }
}

TEST(PerfProbe, ReadsEveryInputLane) {
  const RayBatch rays = perf::make_rays(1000, 5);
  AlignedVector<float> f(rays.padded_size());
  AlignedVector<std::int32_t> k(rays.padded_size(), -1);
  perf::stream_probe(rays, f.data(), k.data());
  for (std::size_t i = 0; i < rays.padded_size(); ++i) {
    const float expect = ((rays.org(0)[i] + rays.org(1)[i]) + (rays.org(2)[i] + rays.dir(0)[i])) +
                         ((rays.dir(1)[i] + rays.dir(2)[i]) + (rays.tnear()[i] + rays.tfar()[i]));
    ASSERT_EQ(f[i], expect) << "lane " << i;
    ASSERT_EQ(k[i], expect > 0.0f ? 1 : 0) << "lane " << i;
  }
}

TEST(PerfTimer, MeasureGivesPositiveFiniteMedians) {
  volatile double sink = 0.0;
  std::vector<double> data(4096, 1.0);
  const perf::Measurement m = perf::measure(
      [&] {
        double s = 0.0;
        for (double x : data) s += x;
        sink = sink + s;
      },
      0.005, 5);
  EXPECT_EQ(m.repetitions, 5);
  EXPECT_EQ(m.samples.size(), 5u);
  EXPECT_GE(m.calls_per_repetition, 1);
  EXPECT_TRUE(std::isfinite(m.calls_per_s.median));
  EXPECT_GT(m.calls_per_s.median, 0.0);
  EXPECT_LE(m.calls_per_s.p10, m.calls_per_s.median);
  EXPECT_LE(m.calls_per_s.median, m.calls_per_s.p90);
  const perf::Rate r = m.scaled(4096.0);
  EXPECT_DOUBLE_EQ(r.median, m.calls_per_s.median * 4096.0);
}

TEST(PerfTimer, RepetitionLastsAtLeastMinTime) {
  // A call of known least duration: no repetition may be shorter than min_time, and no rate can
  // exceed one call per 2 ms.
  auto sleepy = [] {
    perf::Timer t;
    while (t.seconds() < 0.002) {
    }
  };
  const perf::Measurement m = perf::measure(sleepy, 0.02, 3);
  ASSERT_EQ(m.seconds.size(), 3u);
  for (double s : m.seconds) EXPECT_GE(s, 0.02);
  for (double r : m.samples) EXPECT_LE(r, 1.0 / 0.002);
}

TEST(PerfTimer, PairedRatioComparesTheTwo) {
  auto spin = [](double seconds) {
    return [seconds] {
      perf::Timer t;
      while (t.seconds() < seconds) {
      }
    };
  };
  // a takes a quarter of b's time: about 4× the rate. Load on a shared machine stretches both
  // (a preempted call lasts a time slice), so only the direction is checked (the test runs alone:
  // RUN_SERIAL in tests/CMakeLists.txt).
  const perf::PairedMeasurement p = perf::measure_paired(spin(0.0002), spin(0.0008), 0.05, 7);
  EXPECT_GT(p.ratio.median, 1.0);
  EXPECT_EQ(p.a.samples.size(), 7u);
  EXPECT_EQ(p.b.samples.size(), 7u);
}

TEST(PerfTimer, GroupRunsEveryFunctionInAlternatingOrder) {
  // The order of the calls is recorded: calibration first (each function alone), then in every
  // repetition all of them, forwards on even repetitions and backwards on odd ones.
  std::vector<int> order;
  auto tagged = [&order](int tag) {
    return [&order, tag] {
      if (order.empty() || order.back() != tag) order.push_back(tag);
      perf::Timer t;
      while (t.seconds() < 0.0002) {
      }
    };
  };
  const perf::GroupMeasurement g = perf::measure_group({tagged(0), tagged(1), tagged(2)}, 0.01, 4);
  ASSERT_EQ(g.m.size(), 3u);
  ASSERT_EQ(g.ratio.size(), 3u);
  for (const perf::Measurement& m : g.m) {
    EXPECT_EQ(m.samples.size(), 4u);
    EXPECT_EQ(m.seconds.size(), 4u);
    EXPECT_GT(m.calls_per_s.median, 0.0);
  }
  EXPECT_DOUBLE_EQ(g.ratio[0].median, 1.0);
  // Each ratio is rate(0) / rate(i) per repetition: recompute it from the samples.
  for (std::size_t k = 1; k < 3; ++k) {
    std::vector<double> r;
    for (std::size_t i = 0; i < 4; ++i) r.push_back(g.m[0].samples[i] / g.m[k].samples[i]);
    EXPECT_DOUBLE_EQ(g.ratio[k].median, perf::summarize(r).median);
  }
  // Calibration 0 1 2, then 0 1 2 | 2 1 0 | 0 1 2 | 2 1 0, with runs of one function merged.
  const std::vector<int> expected{0, 1, 2, 0, 1, 2, 1, 0, 1, 2, 1, 0};
  EXPECT_EQ(order, expected);
}

TEST(PerfTimer, RejectsBadArguments) {
  auto noop = [] {};
  EXPECT_THROW(perf::measure(noop, 0.0, 3), std::invalid_argument);
  EXPECT_THROW(perf::measure(noop, std::nan(""), 3), std::invalid_argument);
  EXPECT_THROW(perf::measure(noop, 0.01, 0), std::invalid_argument);
  EXPECT_THROW(perf::measure_paired(noop, noop, -1.0, 3), std::invalid_argument);
  EXPECT_THROW(perf::measure_group({}, 0.01, 3), std::invalid_argument);
  EXPECT_THROW(perf::measure_group({noop}, 0.01, 0), std::invalid_argument);
}

TEST(PerfTimer, SummarizeUsesOrderStatistics) {
  const perf::Rate r = perf::summarize({11, 3, 7, 1, 9, 5, 2, 4, 6, 8, 10});
  EXPECT_DOUBLE_EQ(r.median, 6.0);
  EXPECT_DOUBLE_EQ(r.p10, 2.0);
  EXPECT_DOUBLE_EQ(r.p90, 10.0);
  const perf::Rate e = perf::summarize({});
  EXPECT_EQ(e.median, 0.0);
}

TEST(PerfBench, JsonHasDocumentedKeys) {
  perf::BenchOptions o;
  o.variants = {"box.slab", "box.slab_robust"};
  o.batches = {512};
  o.queries = {perf::BenchQuery::kClosest, perf::BenchQuery::kAny};
  o.min_time = 0.002;
  o.repetitions = 3;
  const perf::BenchResult r = perf::run_bench(o);
  const nlohmann::json j = perf::to_json(r);
  for (const char* key : {"schema", "options", "bytes_per_ray", "embree_status", "bandwidth", "rows", "skipped"})
    EXPECT_TRUE(j.contains(key)) << "missing top-level key " << key;
  EXPECT_EQ(j["schema"], "isect.bench/2");
  ASSERT_FALSE(j["rows"].empty());
  std::size_t supported = 0;
  for (Isa isa : kAllIsas) supported += isa_supported(isa) ? 1 : 0;
  EXPECT_EQ(r.rows.size() + r.skipped.size(), 2 * 2 * supported);
  for (const auto& row : j["rows"]) {
    for (const char* key : {"variant", "primitive", "isa", "width", "rays", "query", "fields", "baseline", "dram",
                            "kernel_rays_per_s", "plain_rays_per_s", "ratio_plain", "embree_rays_per_s",
                            "ratio_embree", "embree_call", "embree_path", "bandwidth_fraction", "probe_gb_per_s",
                            "ratio_closest_all", "hit_fraction", "reference", "ratio_reference"})
      ASSERT_TRUE(row.contains(key)) << "row missing key " << key << ": " << row.dump();
    EXPECT_EQ(row["baseline"], "plain_slab_rays") << row.dump();
    EXPECT_TRUE(row["ratio_closest_all"].is_null()) << "closest-all was not timed: " << row.dump();
    for (const char* rate : {"kernel_rays_per_s", "plain_rays_per_s", "ratio_plain"}) {
      const double med = row[rate]["median"];
      EXPECT_TRUE(std::isfinite(med) && med > 0.0) << rate << " in " << row.dump();
    }
    EXPECT_EQ(row["rays"], 512);
    EXPECT_FALSE(row["dram"].get<bool>());
    EXPECT_TRUE(row["bandwidth_fraction"].is_null());  // only DRAM batches have one
    EXPECT_TRUE(row["probe_gb_per_s"].is_null());
    // The kernel sees the same workload as the generator's own hit flags: about half hit.
    const double hf = row["hit_fraction"];
    EXPECT_GT(hf, 0.35) << row.dump();
    EXPECT_LT(hf, 0.65) << row.dump();
    EXPECT_EQ(row["embree_rays_per_s"].is_null(), r.embree_status != "measured");
  }
  const std::string table = perf::format_table(r);
  EXPECT_NE(table.find("box.slab_robust"), std::string::npos);
}

TEST(PerfBench, CostReferencesAreTheVariantsOfTheCostTargets) {
  EXPECT_EQ(perf::cost_reference("triangle.watertight"), "triangle.moller");
  EXPECT_EQ(perf::cost_reference("sphere.stable"), "sphere.naive");
  for (const char* shape : {"ellipsoid", "cylinder", "cone", "disk", "plane", "quadric"})
    EXPECT_EQ(perf::cost_reference(std::string(shape) + ".stable"), std::string(shape) + ".fast") << shape;
  for (const char* none : {"triangle.moller", "quad.watertight", "box.slab_robust", "sphere.naive", "cylinder.fast",
                           "nothing.stable", ""})
    EXPECT_EQ(perf::cost_reference(none), "") << none;
  // Every reference is a registered variant of the same primitive type.
  for (const Variant& v : variants()) {
    const std::string ref = perf::cost_reference(v.name);
    if (ref.empty()) continue;
    const Variant* r = find_variant(ref);
    ASSERT_NE(r, nullptr) << v.name;
    EXPECT_EQ(r->primitive, v.primitive) << v.name;
  }
}

TEST(PerfBench, RejectsBadOptions) {
  perf::BenchOptions o;
  o.variants = {"box.nonexistent"};
  o.batches = {64};
  try {
    perf::run_bench(o);
    FAIL() << "unknown variant accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("box.nonexistent"), std::string::npos) << e.what();
  }
  perf::BenchOptions z;
  z.variants = {"box.slab"};
  z.batches = {0};
  EXPECT_THROW(perf::run_bench(z), std::invalid_argument);
  perf::BenchOptions q;
  q.variants = {"box.slab"};
  q.batches = {64};
  q.queries = {};
  EXPECT_THROW(perf::run_bench(q), std::invalid_argument);
  perf::BenchOptions f;
  f.variants = {"triangle.moller"};
  f.batches = {64};
  f.closest_fields = 0;
  EXPECT_THROW(perf::run_bench(f), std::invalid_argument);
}

TEST(PerfBench, DisksAndPlanesHaveTheirOwnWorkloadsAndPlainLoops) {
  perf::BenchOptions o;
  o.variants = {"disk.stable", "plane.fast", "sphere.stable"};
  o.isas = {Isa::kScalar};
  o.batches = {256};
  o.min_time = 0.001;
  o.repetitions = 1;
  o.embree = false;
  const perf::BenchResult r = perf::run_bench(o);
  ASSERT_EQ(r.rows.size(), 3u * o.queries.size());
  EXPECT_TRUE(r.skipped.empty());
  for (const perf::BenchRow& row : r.rows) {
    const perf::Baseline want = row.variant == "disk.stable"  ? perf::Baseline::kDisk
                                : row.variant == "plane.fast" ? perf::Baseline::kPlane
                                                              : perf::Baseline::kNaiveSphere;
    EXPECT_EQ(row.baseline, want) << row.variant;
    EXPECT_GT(row.hit_fraction, 0.35) << row.variant << " " << perf::bench_query_name(row.query);
    EXPECT_LT(row.hit_fraction, 0.65) << row.variant << " " << perf::bench_query_name(row.query);
  }
  const std::string table = perf::format_table(r);
  EXPECT_NE(table.find("plain D = perf::plain_disk_rays"), std::string::npos) << table;
  EXPECT_NE(table.find("plain P = perf::plain_plane_rays"), std::string::npos) << table;
}

TEST(PerfBench, ProgressNamesEveryRowBeforeItIsTimed) {
  perf::BenchOptions o;
  o.variants = {"box.slab", "sphere.naive"};
  o.isas = {Isa::kScalar};
  if (isa_supported(Isa::kSse4)) o.isas.push_back(Isa::kSse4);
  o.batches = {64, 128};
  o.queries = {perf::BenchQuery::kClosest, perf::BenchQuery::kAny};
  o.min_time = 0.001;
  o.repetitions = 1;
  o.embree = false;
  std::vector<perf::BenchStep> steps;
  o.progress = [&](const perf::BenchStep& s) { steps.push_back(s); };
  const perf::BenchResult r = perf::run_bench(o);
  const std::size_t rows = 2 * o.isas.size() * 2 * 2;
  ASSERT_EQ(r.rows.size(), rows);
  ASSERT_EQ(steps.size(), rows + 1);
  for (std::size_t i = 0; i < rows; ++i) {
    EXPECT_EQ(steps[i].done, i);
    EXPECT_EQ(steps[i].total, rows);
    EXPECT_EQ(steps[i].variant, r.rows[i].variant) << i;
    EXPECT_EQ(steps[i].isa, r.rows[i].isa) << i;
    EXPECT_EQ(steps[i].rays, r.rows[i].rays) << i;
    EXPECT_EQ(steps[i].query, r.rows[i].query) << i;
  }
  EXPECT_EQ(steps.back().done, rows);
  EXPECT_EQ(steps.back().total, rows);
  EXPECT_TRUE(steps.back().variant.empty());
  EXPECT_FALSE(r.options.progress) << "the result keeps the caller's callback";
}

TEST(PerfBench, QueryNamesRoundTrip) {
  for (perf::BenchQuery q : perf::kAllBenchQueries) {
    const auto back = perf::parse_bench_query(perf::bench_query_name(q));
    ASSERT_TRUE(back.has_value()) << perf::bench_query_name(q);
    EXPECT_EQ(*back, q);
  }
  EXPECT_FALSE(perf::parse_bench_query("all").has_value());
  EXPECT_EQ(perf::bench_request(perf::BenchQuery::kClosestAll, kFieldT).fields, kAllFields);
  EXPECT_EQ(perf::bench_request(perf::BenchQuery::kAny, kFieldT).fields, Fields{0});
  EXPECT_EQ(perf::bench_request(perf::BenchQuery::kClosest, kFieldT | kFieldUV).fields, kFieldT | kFieldUV);
  EXPECT_EQ(perf::fields_name(kAllFields), "t,id,normal,uv");
}

// The box column on both paths (the oracle's one-box scene; perf's own user primitive), closest
// and occlusion.
TEST(PerfEmbree, AgreesWithPlainLoopAwayFromBoundary) {
  for (const perf::EmbreeColumn& e : {perf::EmbreeColumn::create(), perf::EmbreeColumn::create(PrimitiveType::kBox)}) {
    if (!e.available()) GTEST_SKIP() << "Embree column unavailable: " << e.status();
    const std::uint64_t seed = 99;
    const RayBatch rays = mixed_rays(seed, 2000, 2000);
    AlignedVector<float> t(rays.padded_size()), te(rays.padded_size());
    AlignedVector<std::int32_t> s(rays.padded_size()), se(rays.padded_size());
    std::vector<std::int32_t> occluded;
    perf::plain_slab_rays(rays, kUnitBox, t.data(), s.data());
    e.trace(rays, te.data(), se.data());
    e.occluded(rays, occluded);
    const std::string_view path = perf::embree_path_name(e.path());
    for (std::size_t i = 0; i < rays.size(); ++i) {
      ASSERT_EQ(s[i], se[i]) << path << " seed " << seed << " ray " << i << ": " << io::describe(rays.get(i));
      ASSERT_EQ(s[i], occluded[i]) << path << " occlusion, seed " << seed << " ray " << i;
      if (s[i] == 1) {
        ASSERT_NEAR(t[i], te[i], 1e-4f * std::max(1.0f, t[i])) << path << " seed " << seed << " ray " << i;
      }
    }
  }
}

// ---- Triangle family ----

struct DoubleMoller {
  bool parallel = true;  // det == 0 in double
  double det = 0.0, u = 0.0, v = 0.0, t = 0.0;
  double margin = 0.0;  // smallest of u, v, 1 − u − v
};

// Möller–Trumbore in double (a reference for classification away from edges, not an exact one).
DoubleMoller double_moller(const Ray& r, const Triangle& tri) {
  auto d3 = [](const glm::vec3& a) { return std::array<double, 3>{a.x, a.y, a.z}; };
  const auto v0 = d3(tri.v0), v1 = d3(tri.v1), v2 = d3(tri.v2), o = d3(r.org), d = d3(r.dir);
  const std::array<double, 3> e1{v1[0] - v0[0], v1[1] - v0[1], v1[2] - v0[2]}, e2{v2[0] - v0[0], v2[1] - v0[1], v2[2] - v0[2]};
  auto cross = [](const std::array<double, 3>& a, const std::array<double, 3>& b) {
    return std::array<double, 3>{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  };
  auto dot = [](const std::array<double, 3>& a, const std::array<double, 3>& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
  const auto p = cross(d, e2);
  DoubleMoller m;
  m.det = dot(e1, p);
  if (m.det == 0.0) return m;
  m.parallel = false;
  const std::array<double, 3> sv{o[0] - v0[0], o[1] - v0[1], o[2] - v0[2]};
  const auto q = cross(sv, e1);
  m.u = dot(sv, p) / m.det;
  m.v = dot(d, q) / m.det;
  m.t = dot(e2, q) / m.det;
  m.margin = std::min({m.u, m.v, 1.0 - m.u - m.v});
  return m;
}

// Decided with margin: not grazing, away from every edge and from both ends of the segment.
bool clearly_decided(const Ray& r, const Triangle& tri, const DoubleMoller& m) {
  if (m.parallel) return false;
  const glm::vec3 n = glm::cross(tri.v1 - tri.v0, tri.v2 - tri.v0);
  const double cosine = std::fabs(glm::dot(glm::normalize(n), glm::normalize(r.dir)));
  if (cosine < 1e-2) return false;
  if (std::fabs(m.margin) < 1e-3) return false;
  const double scale = std::max(1.0, std::fabs(m.t));
  return std::fabs(m.t - r.tnear) > 1e-3 * scale && std::fabs(m.t - r.tfar) > 1e-3 * scale;
}

bool double_hit(const Ray& r, const DoubleMoller& m) {
  return !m.parallel && m.margin >= 0.0 && m.t >= r.tnear && m.t <= r.tfar;
}

std::vector<Triangle> random_test_triangles(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<float> pos(-2.0f, 2.0f);
  std::vector<Triangle> out;
  while (static_cast<int>(out.size()) < n) {
    const Triangle t{{pos(rng), pos(rng), pos(rng)}, {pos(rng), pos(rng), pos(rng)}, {pos(rng), pos(rng), pos(rng)}};
    if (!is_degenerate(t)) out.push_back(t);
  }
  return out;
}

RayBatch random_test_rays(std::mt19937_64& rng, std::size_t n) {
  std::uniform_real_distribution<float> pos(-4.0f, 4.0f), dir(-1.0f, 1.0f), len(0.5f, 12.0f), near(-1.0f, 1.0f);
  RayBatch b(n);
  for (std::size_t i = 0; i < n; ++i) {
    Ray r;
    r.org = {pos(rng), pos(rng), pos(rng)};
    r.dir = {dir(rng), dir(rng), dir(rng)};
    r.tnear = i % 4 == 0 ? near(rng) : 0.0f;
    r.tfar = len(rng);
    b.set(i, r);
  }
  return b;
}

TraceResult registry_trace(const char* variant, const Scene& scene, const RayBatch& rays, Fields fields) {
  const Variant* v = find_variant(variant);
  EXPECT_NE(v, nullptr) << variant << " is not registered";
  TraceResult out;
  if (v != nullptr) v->trace[static_cast<int>(best_isa())](scene, rays, TraceRequest{Query::kClosest, fields}, out);
  return out;
}

TEST(PerfBaseline, PlainMollerAgreesWithMollerDoubleAwayFromEdges) {
  const std::uint64_t seed = 0x7a1;
  std::mt19937_64 rng(seed);
  std::vector<Triangle> tris = random_test_triangles(rng, 24);
  tris.push_back(perf::kUnitTriangle);
  int compared = 0, hits = 0;
  for (std::size_t k = 0; k < tris.size(); ++k) {
    const Triangle& tri = tris[k];
    // The unit triangle with its own workload, the others with random rays.
    const RayBatch rays = k + 1 == tris.size() ? perf::make_rays(3000, seed, PrimitiveType::kTriangle) : random_test_rays(rng, 3000);
    const std::size_t padded = rays.padded_size();
    AlignedVector<float> t(padded), u(padded), v(padded), nx(padded), ny(padded), nz(padded), t_only(padded);
    AlignedVector<std::int32_t> status(padded, -7), status_t(padded, -7), status_only(padded, -7);
    perf::PlainTriangleOut all;
    all.status = status.data();
    all.t = t.data();
    all.u = u.data();
    all.v = v.data();
    all.ng[0] = nx.data(), all.ng[1] = ny.data(), all.ng[2] = nz.data();
    perf::plain_moller_rays(rays, tri, all);
    perf::PlainTriangleOut with_t;
    with_t.status = status_t.data();
    with_t.t = t_only.data();
    perf::plain_moller_rays(rays, tri, with_t);
    perf::PlainTriangleOut bare;
    bare.status = status_only.data();
    perf::plain_moller_rays(rays, tri, bare);
    Scene scene;
    scene.add(tri);
    const TraceResult ref = registry_trace("triangle.moller_double", scene, rays, kAllFields);
    ASSERT_GE(ref.hits.status.size(), rays.size());
    const glm::vec3 n = triangle_normal(tri);
    for (std::size_t i = 0; i < padded; ++i) {
      ASSERT_EQ(status[i], status_t[i]) << "seed " << seed << " triangle " << k << " lane " << i;
      ASSERT_EQ(status[i], status_only[i]) << "seed " << seed << " triangle " << k << " lane " << i;
      if (status[i] == 1) ASSERT_EQ(t[i], t_only[i]) << "seed " << seed << " triangle " << k << " lane " << i;
      if (i >= rays.size()) {
        ASSERT_EQ(status[i], 0) << "padding lane " << i;
        continue;
      }
      const Ray r = rays.get(i);
      const DoubleMoller m = double_moller(r, tri);
      if (!clearly_decided(r, tri, m)) continue;
      ++compared;
      const bool ref_hit = ref.hits.status[i] == kHit;
      ASSERT_EQ(ref_hit, double_hit(r, m)) << "seed " << seed << " triangle " << k << " ray " << i << ": " << io::describe(r);
      ASSERT_EQ(status[i] == 1, ref_hit) << "seed " << seed << " triangle " << k << " ray " << i << ": " << io::describe(r)
                                         << " " << io::describe(tri);
      if (!ref_hit) {
        ASSERT_EQ(t[i], std::numeric_limits<float>::infinity()) << "seed " << seed << " ray " << i;
        ASSERT_EQ(u[i], 0.0f);
        ASSERT_EQ(nx[i], 0.0f);
        continue;
      }
      ++hits;
      const float tol = 1e-4f * std::max(1.0f, std::fabs(ref.hits.t[i]));
      ASSERT_NEAR(t[i], ref.hits.t[i], tol) << "seed " << seed << " triangle " << k << " ray " << i;
      ASSERT_NEAR(u[i], ref.hits.u[i], 1e-4f) << "seed " << seed << " triangle " << k << " ray " << i;
      ASSERT_NEAR(v[i], ref.hits.v[i], 1e-4f) << "seed " << seed << " triangle " << k << " ray " << i;
      ASSERT_EQ(glm::vec3(nx[i], ny[i], nz[i]), n) << "seed " << seed << " triangle " << k << " ray " << i;
    }
  }
  EXPECT_GT(compared, 40000);
  EXPECT_GT(hits, 1500);
}

TEST(PerfBaseline, PlainMollerQuadAgreesWithQuadMollerDouble) {
  const std::uint64_t seed = 0x9ad;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> pos(-2.0f, 2.0f);
  std::vector<Quad> quads = {perf::kUnitQuad};
  while (quads.size() < 16) {
    // Parallelograms: exactly planar only up to rounding, which is all the halves need.
    const glm::vec3 a{pos(rng), pos(rng), pos(rng)}, b{pos(rng), pos(rng), pos(rng)}, d{pos(rng), pos(rng), pos(rng)};
    const Quad q{a, b, b + d - a, d};
    if (!is_degenerate(q) && !is_collinear(quad_half(q, 0)) && !is_collinear(quad_half(q, 1))) quads.push_back(q);
  }
  int compared = 0, second_half = 0;
  for (std::size_t k = 0; k < quads.size(); ++k) {
    const Quad& q = quads[k];
    const RayBatch rays = k == 0 ? perf::make_rays(3000, seed, PrimitiveType::kQuad) : random_test_rays(rng, 3000);
    const std::size_t padded = rays.padded_size();
    AlignedVector<float> t(padded), u(padded), v(padded), nx(padded), ny(padded), nz(padded);
    AlignedVector<std::int32_t> status(padded, -7);
    perf::PlainTriangleOut all;
    all.status = status.data();
    all.t = t.data();
    all.u = u.data();
    all.v = v.data();
    all.ng[0] = nx.data(), all.ng[1] = ny.data(), all.ng[2] = nz.data();
    perf::plain_moller_quad_rays(rays, q, all);
    Scene scene;
    scene.add(q);
    const TraceResult ref = registry_trace("quad.moller_double", scene, rays, kAllFields);
    for (std::size_t i = 0; i < rays.size(); ++i) {
      const Ray r = rays.get(i);
      const Triangle h0 = quad_half(q, 0), h1 = quad_half(q, 1);
      const DoubleMoller m0 = double_moller(r, h0), m1 = double_moller(r, h1);
      if (!clearly_decided(r, h0, m0) || !clearly_decided(r, h1, m1)) continue;
      const bool hit0 = double_hit(r, m0), hit1 = double_hit(r, m1);
      if (hit0 && hit1 && std::fabs(m0.t - m1.t) < 1e-3 * std::max(1.0, std::fabs(m0.t))) continue;  // no clear order
      ++compared;
      const bool ref_hit = ref.hits.status[i] == kHit;
      ASSERT_EQ(ref_hit, hit0 || hit1) << "seed " << seed << " quad " << k << " ray " << i << ": " << io::describe(r);
      ASSERT_EQ(status[i] == 1, ref_hit) << "seed " << seed << " quad " << k << " ray " << i << ": " << io::describe(r)
                                         << " " << io::describe(q);
      if (!ref_hit) continue;
      const bool second = hit1 && (!hit0 || m1.t < m0.t);
      second_half += second ? 1 : 0;
      const DoubleMoller& m = second ? m1 : m0;
      ASSERT_NEAR(t[i], ref.hits.t[i], 1e-4f * std::max(1.0f, std::fabs(ref.hits.t[i]))) << "seed " << seed << " ray " << i;
      // The plain loop reports the half's own barycentrics and normal.
      ASSERT_NEAR(u[i], m.u, 1e-4) << "seed " << seed << " quad " << k << " ray " << i;
      ASSERT_NEAR(v[i], m.v, 1e-4) << "seed " << seed << " quad " << k << " ray " << i;
      ASSERT_EQ(glm::vec3(nx[i], ny[i], nz[i]), triangle_normal(second ? h1 : h0)) << "seed " << seed << " ray " << i;
    }
    for (std::size_t i = rays.size(); i < padded; ++i) ASSERT_EQ(status[i], 0) << "padding lane " << i;
  }
  EXPECT_GT(compared, 20000);
  EXPECT_GT(second_half, 500);
}

TEST(PerfBaseline, PlainMollerBlockAgreesWithRegisteredBlockKernel) {
  const std::uint64_t seed = 0xb10c;
  std::mt19937_64 rng(seed);
  int compared = 0, hits = 0;
  for (int trial = 0; trial < 150; ++trial) {
    const int m = 1 + trial % 40;
    const std::vector<Triangle> tris = random_test_triangles(rng, m);
    const perf::TriangleArray arr(tris);
    const RayBatch one = random_test_rays(rng, 1);
    const Ray r = one.get(0);
    AlignedVector<float> t_plain(arr.padded_size());
    std::vector<std::uint32_t> w_plain(arr.padded_size() / 32 + 1, 0xdeadbeefu);
    perf::plain_moller_block(r, arr, t_plain.data(), w_plain.data());
    const TriangleBlock block(tris);
    for (Isa isa : kAllIsas) {
      if (!isa_supported(isa)) continue;
      AlignedVector<float> t(block.padded_size());
      std::vector<std::uint32_t> w(block.padded_size() / 32 + 1);
      triangle_block_function("triangle.moller_double", isa)(r, block.view(), t.data(), w.data());
      for (int j = 0; j < m; ++j) {
        const DoubleMoller dm = double_moller(r, tris[j]);
        if (!clearly_decided(r, tris[j], dm)) continue;
        const bool hp = (w_plain[j / 32] >> (j % 32)) & 1u, hk = (w[j / 32] >> (j % 32)) & 1u;
        ASSERT_EQ(hp, hk) << "seed " << seed << " trial " << trial << " triangle " << j << " isa " << isa_name(isa)
                          << ": " << io::describe(r) << " " << io::describe(tris[j]);
        if (hp) {
          ++hits;
          ASSERT_NEAR(t_plain[j], t[j], 1e-4f * std::max(1.0f, std::fabs(t[j]))) << "seed " << seed << " trial " << trial;
        } else {
          ASSERT_EQ(t_plain[j], 0.0f) << "seed " << seed << " trial " << trial << " triangle " << j;
        }
        ++compared;
      }
    }
    for (std::size_t j = static_cast<std::size_t>(m); j < arr.padded_size(); ++j)
      ASSERT_EQ((w_plain[j / 32] >> (j % 32)) & 1u, 0u) << "padding triangle " << j << " hit";
  }
  EXPECT_GT(compared, 2000);
  EXPECT_GT(hits, 50);
}

TEST(PerfBaseline, TriangleRowIsHitAtEvenTriangles) {
  const Ray r = perf::box_row_ray();
  for (std::size_t m : {4u, 8u, 16u}) {
    const std::vector<Triangle> row = perf::triangle_row(m);
    ASSERT_EQ(row.size(), m);
    const perf::TriangleArray arr(row);
    AlignedVector<float> t(arr.padded_size());
    std::vector<std::uint32_t> w(arr.padded_size() / 32 + 1);
    perf::plain_moller_block(r, arr, t.data(), w.data());
    for (std::size_t j = 0; j < m; ++j) {
      EXPECT_EQ(((w[j / 32] >> (j % 32)) & 1u) != 0, j % 2 == 0) << "m " << m << " triangle " << j;
      if (j % 2 == 0) EXPECT_NEAR(t[j], 1.5f + 2.0f * static_cast<float>(j), 1e-4f) << "m " << m << " triangle " << j;
    }
  }
}

// The plain sphere block loop against sphere.double's block kernel on rays through the row: the
// hit bits agree and t agrees to the plain loop's accuracy (the row's hits are far from tangent).
TEST(PerfBaseline, SphereRowIsHitAtEvenSpheresByBothBlockLoops) {
  const Ray r = perf::box_row_ray();
  for (std::size_t m : {4u, 8u, 16u, 64u}) {
    const std::vector<Sphere> row = perf::sphere_row(m);
    ASSERT_EQ(row.size(), m);
    const perf::SphereArray arr(row);
    AlignedVector<float> t(arr.padded_size());
    std::vector<std::uint32_t> w(arr.padded_size() / 32 + 1, 0xdeadbeefu);
    perf::plain_sphere_block(r, arr, t.data(), w.data());
    const SphereBlock block(row);
    AlignedVector<float> tk(block.padded_size());
    std::vector<std::uint32_t> wk(block.padded_size() / 32 + 1);
    for (Isa isa : kAllIsas) {
      if (!isa_supported(isa)) continue;
      sphere_block_function("sphere.double", isa)(r, block.view(), tk.data(), wk.data());
      for (std::size_t j = 0; j < arr.padded_size(); ++j) {
        const bool even = j < m && j % 2 == 0;
        EXPECT_EQ(((w[j / 32] >> (j % 32)) & 1u) != 0, even) << "m " << m << " sphere " << j;
        EXPECT_EQ(((wk[j / 32] >> (j % 32)) & 1u) != 0, even) << "m " << m << " sphere " << j << " " << isa_name(isa);
        if (!even) {
          EXPECT_EQ(t[j], 0.0f) << "m " << m << " sphere " << j;
          continue;
        }
        // Entry near x = 2j, t ≈ 1 + 2j; the ray's slight tilt moves it off the centre line by up to
        // 2^-10 per unit of x, which moves the entry by less than 0.05 over 64 spheres.
        EXPECT_NEAR(t[j], 1.0f + 2.0f * static_cast<float>(j), 0.05f) << "m " << m << " sphere " << j;
        // The textbook quadratic loses digits as the origin recedes (up to 250 radii here: c' ≈ |f|²
        // rounds to ulp(|f|²)); sphere.double does not.
        EXPECT_NEAR(t[j], tk[j], 1e-4f * tk[j]) << "m " << m << " sphere " << j << " " << isa_name(isa);
      }
    }
  }
}

TEST(PerfWorkload, TriangleAndQuadWorkloadsHitAboutHalfWithMargin) {
  const std::uint64_t seed = 12;
  const std::size_t n = 20000;
  for (PrimitiveType type : {PrimitiveType::kTriangle, PrimitiveType::kQuad}) {
    std::size_t hits = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const Ray r = perf::workload_ray(seed, i, type);
      const bool built_hit = perf::workload_ray_hits(seed, i);
      // Same origin as the box workload; the miss half is the same rays.
      const Ray box = perf::workload_ray(seed, i, PrimitiveType::kBox);
      ASSERT_EQ(r.org, box.org) << "seed " << seed << " ray " << i;
      if (!built_hit) ASSERT_EQ(r.dir, box.dir) << "seed " << seed << " ray " << i;
      std::vector<Triangle> parts;
      if (type == PrimitiveType::kTriangle) parts = {perf::kUnitTriangle};
      else parts = {quad_half(perf::kUnitQuad, 0), quad_half(perf::kUnitQuad, 1)};
      bool hit = false;
      double best_margin = -1.0;
      for (const Triangle& tri : parts) {
        const DoubleMoller m = double_moller(r, tri);
        ASSERT_FALSE(m.parallel) << "seed " << seed << " ray " << i;
        hit = hit || double_hit(r, m);
        best_margin = std::max(best_margin, m.margin);
      }
      ASSERT_EQ(hit, built_hit) << "seed " << seed << " ray " << i << " type " << primitive_name(type) << ": " << io::describe(r);
      if (built_hit && type == PrimitiveType::kTriangle)
        ASSERT_GE(best_margin, 0.049) << "seed " << seed << " ray " << i << ": " << io::describe(r);
      hits += hit ? 1 : 0;
    }
    const double f = static_cast<double>(hits) / n;
    EXPECT_GT(f, 0.45) << primitive_name(type);
    EXPECT_LT(f, 0.55) << primitive_name(type);
  }
}

// Distance from the sphere centre to the ray's line (closest approach over t >= 0), in double.
double closest_approach(const Ray& r, const Sphere& sp) {
  const glm::dvec3 o(r.org), d(r.dir), c(sp.center);
  const double t = std::max(0.0, glm::dot(c - o, d) / glm::dot(d, d));
  return glm::length(o + t * d - c);
}

TEST(PerfWorkload, SphereWorkloadHitsAboutHalfWithMargin) {
  const std::uint64_t seed = 13;
  const std::size_t n = 20000;
  std::size_t hits = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Ray r = perf::workload_ray(seed, i, PrimitiveType::kSphere);
    const bool built_hit = perf::workload_ray_hits(seed, i);
    const Ray box = perf::workload_ray(seed, i, PrimitiveType::kBox);
    ASSERT_EQ(r.org, box.org) << "seed " << seed << " ray " << i;
    if (!built_hit) ASSERT_EQ(r.dir, box.dir) << "seed " << seed << " ray " << i;
    const double dist = closest_approach(r, perf::kUnitSphere);
    // Hits pass within 0.4 of the centre (radius 0.5), misses never come closer than about 2.
    if (built_hit) ASSERT_LE(dist, 0.4 + 1e-6) << "seed " << seed << " ray " << i << ": " << io::describe(r);
    else ASSERT_GE(dist, 1.99) << "seed " << seed << " ray " << i << ": " << io::describe(r);
    hits += built_hit ? 1 : 0;
  }
  const double f = static_cast<double>(hits) / n;
  EXPECT_GT(f, 0.45);
  EXPECT_LT(f, 0.55);
}

// Where the ray built from the workload meets the disk's plane, in double (the plane is the
// disk's, so this serves both): t of the crossing (NaN when parallel) and its distance from the
// centre.
struct PlaneCrossing {
  double t, dist;
};
PlaneCrossing plane_crossing(const Ray& r) {
  const glm::dvec3 o(r.org), d(r.dir), c(perf::kUnitDisk.center), n(perf::kUnitDisk.normal);
  const double t = glm::dot(n, c - o) / glm::dot(n, d);
  return {t, glm::length(o + t * d - c)};
}

TEST(PerfWorkload, DiskAndPlaneWorkloadsHitAboutHalfWithMargin) {
  const std::uint64_t seed = 17;
  const std::size_t n = 20000;
  EXPECT_FLOAT_EQ(glm::dot(perf::kUnitPlane.normal, perf::kUnitDisk.center), perf::kUnitPlane.offset);
  for (PrimitiveType type : {PrimitiveType::kDisk, PrimitiveType::kPlane}) {
    std::size_t hits = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const Ray r = perf::workload_ray(seed, i, type);
      const bool built_hit = perf::workload_ray_hits(seed, i);
      ASSERT_EQ(r.org, perf::workload_ray(seed, i, PrimitiveType::kBox).org) << "seed " << seed << " ray " << i;
      const PlaneCrossing x = plane_crossing(r);
      SCOPED_TRACE(std::string(primitive_name(type)) + " seed " + std::to_string(seed) + " ray " + std::to_string(i) +
                   ": " + io::describe(r));
      if (built_hit) {
        // Through the disk of radius 0.4 (the target's radius is 0.5), well inside the segment.
        ASSERT_LE(x.dist, 0.4 + 1e-5);
        ASSERT_GT(x.t, 0.5);
        ASSERT_LT(x.t, 4.0);
      } else if (type == PrimitiveType::kDisk) {
        // The miss directions of every type: the line never comes within about 2 of the centre.
        ASSERT_EQ(r.dir, perf::workload_ray(seed, i, PrimitiveType::kBox).dir);
        ASSERT_TRUE(!(x.t >= 0.0) || x.dist >= 1.99);
      } else {
        ASSERT_FALSE(x.t >= 0.0) << "a plane miss ray heads towards the plane";
      }
      hits += built_hit ? 1 : 0;
    }
    const double f = static_cast<double>(hits) / n;
    EXPECT_GT(f, 0.45) << primitive_name(type);
    EXPECT_LT(f, 0.55) << primitive_name(type);
  }
}

TEST(PerfBaseline, PlainDiskAndPlaneLoopsAgreeWithTheStableKernels) {
  const std::uint64_t seed = 0xd15c;
  for (PrimitiveType type : {PrimitiveType::kDisk, PrimitiveType::kPlane}) {
    const bool disk = type == PrimitiveType::kDisk;
    const RayBatch rays = perf::make_rays(4000, seed, type);
    const std::size_t padded = rays.padded_size();
    AlignedVector<float> t(padded), nx(padded), ny(padded), nz(padded), t_only(padded);
    AlignedVector<std::int32_t> status(padded, -7), status_t(padded, -7), status_only(padded, -7);
    perf::PlainSphereOut all, with_t, bare;
    all.status = status.data();
    all.t = t.data();
    all.ng[0] = nx.data(), all.ng[1] = ny.data(), all.ng[2] = nz.data();
    with_t.status = status_t.data();
    with_t.t = t_only.data();
    bare.status = status_only.data();
    for (const perf::PlainSphereOut* o : {&all, &with_t, &bare}) {
      if (disk) perf::plain_disk_rays(rays, perf::kUnitDisk, *o);
      else perf::plain_plane_rays(rays, perf::kUnitPlane, *o);
    }
    const Scene scene = perf::unit_scene(type);
    const TraceResult ref = registry_trace(disk ? "disk.stable" : "plane.stable", scene, rays, kAllFields);
    int hits = 0;
    for (std::size_t i = 0; i < padded; ++i) {
      SCOPED_TRACE(std::string(primitive_name(type)) + " seed " + std::to_string(seed) + " lane " + std::to_string(i));
      ASSERT_EQ(status[i], status_t[i]);
      ASSERT_EQ(status[i], status_only[i]);
      if (i >= rays.size()) {
        ASSERT_EQ(status[i], 0) << "padding lane";
        continue;
      }
      // The workload keeps a margin from the rim and from the plane's horizon: every formula decides alike.
      ASSERT_EQ(status[i] == 1, ref.hits.status[i] == kHit) << io::describe(rays.get(i));
      if (status[i] != 1) {
        ASSERT_EQ(t[i], std::numeric_limits<float>::infinity());
        ASSERT_EQ(nx[i], 0.0f);
        continue;
      }
      ++hits;
      ASSERT_EQ(t[i], t_only[i]);
      // n·o − offset cancels in float (|n·o| up to about 14 against 3.5): a few 1e-5 relative.
      ASSERT_NEAR(t[i], ref.hits.t[i], 1e-4f * std::max(1.0f, ref.hits.t[i]));
      ASSERT_NEAR(nx[i], ref.hits.ng[0][i], 1e-6f);
      ASSERT_NEAR(ny[i], ref.hits.ng[1][i], 1e-6f);
      ASSERT_NEAR(nz[i], ref.hits.ng[2][i], 1e-6f);
    }
    EXPECT_GT(hits, 1800) << primitive_name(type);
  }
}

// Every primitive type benched without a plain loop (Baseline::kNone): its default variant calls
// a hit exactly the rays built as hits (the aim points keep a margin inside the closed shape, the
// misses never come within 2 of the box centre), through the registry and through the Embree
// column on both paths (the oracle's user geometry, perf's own user primitive), closest and
// occlusion.
TEST(PerfWorkload, TypesWithoutPlainLoopHitExactlyTheBuiltHits) {
  const std::uint64_t seed = 29;
  const std::size_t n = 4000;
  int types = 0;
  std::vector<PrimitiveType> seen;
  for (const Variant& any : variants()) {
    const PrimitiveType type = any.primitive;
    if (std::find(seen.begin(), seen.end(), type) != seen.end()) continue;
    seen.push_back(type);
    if (!perf::has_workload(type) || perf::baseline_for(type) != perf::Baseline::kNone) continue;
    ++types;
    const RayBatch rays = perf::make_rays(n, seed, type);
    const Scene scene = perf::unit_scene(type);
    const Variant& v = default_variant(type);
    const TraceResult r = registry_trace(std::string(v.name).c_str(), scene, rays, kFieldT | kFieldId);
    std::size_t hits = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const bool built = perf::workload_ray_hits(seed, i);
      ASSERT_EQ(r.hits.status[i] == kHit, built) << v.name << " seed " << seed << " ray " << i << ": "
                                                 << io::describe(rays.get(i));
      if (built) ASSERT_LT(r.hits.t[i], 4.0f) << v.name << " seed " << seed << " ray " << i;
      hits += built;
    }
    for (perf::EmbreePath path : {perf::EmbreePath::kDirect, perf::EmbreePath::kOracle}) {
      const perf::EmbreeColumn e = perf::EmbreeColumn::create(type, path);
      if (!e.available()) continue;
      EXPECT_EQ(e.path(), path) << primitive_name(type);
      perf::EmbreeHits h;
      std::vector<std::int32_t> occluded;
      e.trace(rays, h);
      e.occluded(rays, occluded);
      for (std::size_t i = 0; i < n; ++i) {
        const bool built = perf::workload_ray_hits(seed, i);
        ASSERT_EQ(h.status[i] == 1, built) << "Embree " << perf::embree_path_name(path) << ", " << v.name << " seed "
                                           << seed << " ray " << i;
        ASSERT_EQ(occluded[i] == 1, built) << "Embree " << perf::embree_path_name(path) << " occlusion, " << v.name
                                           << " seed " << seed << " ray " << i;
        // The callback is the fast variant, the registry ran the default one: t agrees to rounding.
        if (built) ASSERT_NEAR(h.t[i], r.hits.t[i], 1e-4f * std::max(1.0f, r.hits.t[i])) << "Embree " << perf::embree_path_name(path) << ", " << v.name << " seed " << seed << " ray " << i;
      }
    }
    EXPECT_GT(hits, n * 45 / 100) << primitive_name(type);
    EXPECT_LT(hits, n * 55 / 100) << primitive_name(type);
  }
  EXPECT_GE(types, 1);
}

TEST(PerfBaseline, PlainSphereAgreesWithSphereDouble) {
  const std::uint64_t seed = 0x5e1;
  const RayBatch rays = perf::make_rays(4000, seed, PrimitiveType::kSphere);
  const std::size_t padded = rays.padded_size();
  AlignedVector<float> t(padded), nx(padded), ny(padded), nz(padded), t_only(padded);
  AlignedVector<std::int32_t> status(padded, -7), status_t(padded, -7), status_only(padded, -7);
  perf::PlainSphereOut all;
  all.status = status.data();
  all.t = t.data();
  all.ng[0] = nx.data(), all.ng[1] = ny.data(), all.ng[2] = nz.data();
  perf::plain_sphere_rays(rays, perf::kUnitSphere, all);
  perf::PlainSphereOut with_t;
  with_t.status = status_t.data();
  with_t.t = t_only.data();
  perf::plain_sphere_rays(rays, perf::kUnitSphere, with_t);
  perf::PlainSphereOut bare;
  bare.status = status_only.data();
  perf::plain_sphere_rays(rays, perf::kUnitSphere, bare);
  Scene scene;
  scene.add(perf::kUnitSphere);
  const TraceResult ref = registry_trace("sphere.double", scene, rays, kAllFields);
  ASSERT_GE(ref.hits.status.size(), rays.size());
  int hits = 0;
  for (std::size_t i = 0; i < padded; ++i) {
    ASSERT_EQ(status[i], status_t[i]) << "seed " << seed << " lane " << i;
    ASSERT_EQ(status[i], status_only[i]) << "seed " << seed << " lane " << i;
    if (i >= rays.size()) {
      ASSERT_EQ(status[i], 0) << "padding lane " << i;
      continue;
    }
    const Ray r = rays.get(i);
    // The workload keeps a margin of 0.1 radii from tangency, so every formula decides alike.
    ASSERT_EQ(status[i] == 1, ref.hits.status[i] == kHit) << "seed " << seed << " ray " << i << ": " << io::describe(r);
    if (status[i] != 1) {
      ASSERT_EQ(t[i], std::numeric_limits<float>::infinity()) << "seed " << seed << " ray " << i;
      ASSERT_EQ(nx[i], 0.0f) << "seed " << seed << " ray " << i;
      continue;
    }
    ++hits;
    ASSERT_EQ(t[i], t_only[i]) << "seed " << seed << " ray " << i;
    ASSERT_NEAR(t[i], ref.hits.t[i], 1e-5f * std::max(1.0f, ref.hits.t[i])) << "seed " << seed << " ray " << i;
    ASSERT_NEAR(nx[i], ref.hits.ng[0][i], 1e-4f) << "seed " << seed << " ray " << i;
    ASSERT_NEAR(ny[i], ref.hits.ng[1][i], 1e-4f) << "seed " << seed << " ray " << i;
    ASSERT_NEAR(nz[i], ref.hits.ng[2][i], 1e-4f) << "seed " << seed << " ray " << i;
  }
  EXPECT_GT(hits, 1700);
}

TEST(PerfWorkload, UnitScenesHoldOneProperPrimitiveInTheUnitBox) {
  for (PrimitiveType type : {PrimitiveType::kBox, PrimitiveType::kObb, PrimitiveType::kGrid, PrimitiveType::kTriangle,
                             PrimitiveType::kQuad, PrimitiveType::kSphere}) {
    const Scene s = perf::unit_scene(type);
    EXPECT_EQ(s.primitive_count(), 1u) << primitive_name(type);
  }
  EXPECT_FALSE(is_degenerate(perf::kUnitTriangle));
  EXPECT_FALSE(is_degenerate(perf::kUnitQuad));
  EXPECT_FALSE(is_degenerate(perf::kUnitSphere));
  for (int a = 0; a < 3; ++a) {
    EXPECT_GE(perf::kUnitSphere.center[a] - perf::kUnitSphere.radius, 0.0f);
    EXPECT_LE(perf::kUnitSphere.center[a] + perf::kUnitSphere.radius, 1.0f);
  }
  const Quad& q = perf::kUnitQuad;
  EXPECT_EQ(q.v2, q.v1 + q.v3 - q.v0) << "the unit quad is a parallelogram";
  for (const glm::vec3& p : {perf::kUnitTriangle.v0, perf::kUnitTriangle.v1, perf::kUnitTriangle.v2, q.v0, q.v1, q.v2, q.v3})
    for (int a = 0; a < 3; ++a) {
      EXPECT_GE(p[a], 0.0f);
      EXPECT_LE(p[a], 1.0f);
    }
  const glm::vec3 n = triangle_normal(perf::kUnitTriangle);
  EXPECT_NE(n.x, 0.0f);
  EXPECT_NE(n.y, 0.0f);
  EXPECT_NE(n.z, 0.0f);
}

TEST(PerfWorkload, CrossoverTrianglesLieInTheUnitBox) {
  for (std::size_t m : {1u, 16u, 256u}) {
    const std::vector<Triangle> a = perf::crossover_triangles(m, 5), b = perf::crossover_triangles(m, 5);
    ASSERT_EQ(a.size(), m);
    double area = 0.0;
    for (std::size_t j = 0; j < m; ++j) {
      ASSERT_FALSE(is_degenerate(a[j])) << "m " << m << " triangle " << j;
      ASSERT_EQ(a[j].v0, b[j].v0) << "not deterministic";
      ASSERT_EQ(a[j].v2, b[j].v2) << "not deterministic";
      for (const glm::vec3& p : {a[j].v0, a[j].v1, a[j].v2})
        for (int k = 0; k < 3; ++k) {
          ASSERT_GE(p[k], 0.0f) << "m " << m << " triangle " << j;
          ASSERT_LE(p[k], 1.0f) << "m " << m << " triangle " << j;
        }
      area += 0.5 * glm::length(triangle_normal(a[j]));
    }
    // Corners at distance min(0.45, 1 / √M) from the centroid: the total area stays of the same order.
    EXPECT_GT(area, 0.05) << "m " << m;
    EXPECT_LT(area, 1.0) << "m " << m;
  }
  EXPECT_NE(perf::crossover_triangles(4, 1)[0].v0, perf::crossover_triangles(4, 2)[0].v0);
}

// triangle_isa.cpp traces a one-primitive scene through its own loop (the shape read once, no
// closest merge); it must give the bits of the general loop, which a second primitive that no ray
// can reach (beyond every tfar) forces.
TEST(PerfKernels, SinglePrimitiveLoopMatchesTheGeneralLoop) {
  const std::uint64_t seed = 0x51e;
  std::mt19937_64 rng(seed);
  RayBatch rays = random_test_rays(rng, 1500);
  const RayBatch workload = perf::make_rays(1500, seed, PrimitiveType::kTriangle);
  RayBatch both(rays.size() + workload.size());
  for (std::size_t i = 0; i < rays.size(); ++i) both.set(i, rays.get(i));
  for (std::size_t i = 0; i < workload.size(); ++i) both.set(rays.size() + i, workload.get(i));
  const Triangle far{{1000.0f, 1000.0f, 1000.0f}, {1001.0f, 1000.0f, 1000.0f}, {1000.0f, 1001.0f, 1000.0f}};
  const Quad far_quad{far.v0, far.v1, {1001.0f, 1001.0f, 1000.0f}, far.v2};
  int checked = 0;
  for (const Variant& v : variants()) {
    if (v.primitive != PrimitiveType::kTriangle && v.primitive != PrimitiveType::kQuad) continue;
    Scene one, two;
    if (v.primitive == PrimitiveType::kTriangle) {
      one.add(perf::kUnitTriangle);
      two.add(perf::kUnitTriangle);
      two.add(far);
    } else {
      one.add(perf::kUnitQuad);
      two.add(perf::kUnitQuad);
      two.add(far_quad);
    }
    for (Isa isa : kAllIsas) {
      if (!isa_supported(isa)) continue;
      for (const TraceRequest req : {TraceRequest{Query::kClosest, kFieldT | kFieldId}, TraceRequest{Query::kClosest, kAllFields},
                                     TraceRequest{Query::kAny, 0}, TraceRequest{Query::kCount, 0}}) {
        TraceResult a, b;
        v.trace[static_cast<int>(isa)](one, both, req, a);
        v.trace[static_cast<int>(isa)](two, both, req, b);
        ++checked;
        const HitBuffer &x = a.hits, &y = b.hits;
        ASSERT_EQ(x.status.size(), y.status.size());
        auto same = [](const auto& p, const auto& q) {
          return p.size() == q.size() && (p.empty() || std::memcmp(p.data(), q.data(), p.size() * sizeof(p[0])) == 0);
        };
        const std::string where = std::string(v.name) + " " + std::string(isa_name(isa)) + " " +
                                  std::string(query_name(req.query)) + " fields " + perf::fields_name(req.fields) +
                                  " seed " + std::to_string(seed);
        ASSERT_TRUE(same(x.status, y.status)) << where;
        ASSERT_TRUE(same(x.t, y.t)) << where;
        ASSERT_TRUE(same(x.t_exit, y.t_exit)) << where;
        ASSERT_TRUE(same(x.id, y.id)) << where;
        ASSERT_TRUE(same(x.sub, y.sub)) << where;
        for (int k = 0; k < 3; ++k) ASSERT_TRUE(same(x.ng[k], y.ng[k])) << where;
        ASSERT_TRUE(same(x.u, y.u)) << where;
        ASSERT_TRUE(same(x.v, y.v)) << where;
        ASSERT_TRUE(same(x.count, y.count)) << where;
      }
    }
  }
  EXPECT_GE(checked, 40);
}

TEST(PerfBench, TriangleJsonHasDocumentedKeys) {
  perf::BenchOptions o;
  o.variants = {"triangle.moller", "quad.watertight", "sphere.stable"};
  o.isas = {best_isa()};
  o.batches = {512};
  o.queries = {perf::BenchQuery::kClosest, perf::BenchQuery::kClosestAll, perf::BenchQuery::kAny};
  o.min_time = 0.002;
  o.repetitions = 3;
  const perf::BenchResult r = perf::run_bench(o);
  const nlohmann::json j = perf::to_json(r);
  ASSERT_EQ(j["rows"].size(), 9u) << j.dump();
  EXPECT_EQ(j["options"]["closest_fields"], "t,id");
  EXPECT_EQ(j["options"]["embree_path"], "direct");
  const bool embree = r.embree_status == "measured";
  for (const auto& row : j["rows"]) {
    const bool quad = row["variant"] == "quad.watertight", sphere = row["variant"] == "sphere.stable";
    EXPECT_EQ(row["primitive"], quad ? "quad" : sphere ? "sphere" : "triangle");
    EXPECT_EQ(row["baseline"], quad     ? "plain_moller_quad_rays"
                               : sphere ? "plain_sphere_rays"
                                        : "plain_moller_rays")
        << row.dump();
    const std::string q = row["query"];
    EXPECT_EQ(row["fields"], q == "closest" ? "t,id" : q == "closest-all" ? "t,id,normal,uv" : "") << row.dump();
    for (const char* rate : {"kernel_rays_per_s", "plain_rays_per_s", "ratio_plain"}) {
      const double med = row[rate]["median"];
      EXPECT_TRUE(std::isfinite(med) && med > 0.0) << rate << " in " << row.dump();
    }
    EXPECT_EQ(row["embree_rays_per_s"].is_null(), !embree) << row.dump();
    if (embree) {
      EXPECT_EQ(row["embree_call"], q == "any" ? "rtcOccluded16" : "rtcIntersect16") << row.dump();
      EXPECT_EQ(row["embree_path"], "direct") << row.dump();
    } else {
      EXPECT_TRUE(row["embree_call"].is_null()) << row.dump();
    }
    const double hf = row["hit_fraction"];
    EXPECT_GT(hf, 0.35) << row.dump();
    EXPECT_LT(hf, 0.65) << row.dump();
    // Occlusion rows carry the paired ratio to closest with every field; the others do not.
    EXPECT_EQ(row["ratio_closest_all"].is_null(), q != "any") << row.dump();
    if (q == "any") EXPECT_GT(row["ratio_closest_all"]["median"].get<double>(), 0.0) << row.dump();
    // sphere.stable is timed beside sphere.naive, the variant whose cost it is held to; the
    // others have no such reference (quad.watertight's target is not a cost ratio).
    if (sphere) {
      EXPECT_EQ(row["reference"], "sphere.naive") << row.dump();
      const double ref = row["ratio_reference"]["median"];
      EXPECT_TRUE(std::isfinite(ref) && ref > 0.0) << row.dump();
    } else {
      EXPECT_TRUE(row["reference"].is_null()) << row.dump();
      EXPECT_TRUE(row["ratio_reference"].is_null()) << row.dump();
    }
  }
  const std::string table = perf::format_table(r);
  EXPECT_NE(table.find("plain_moller_quad_rays"), std::string::npos) << table;
  EXPECT_NE(table.find("plain_sphere_rays"), std::string::npos) << table;
  EXPECT_NE(table.find("closest-all"), std::string::npos) << table;
}

TEST(PerfCrossover, TinySizesAreWellFormed) {
  perf::CrossoverOptions o;
  o.variants = {"triangle.moller", "triangle.watertight"};
  o.sizes = {16, 1};  // unsorted on purpose: the output is in increasing M
  o.rays = 256;
  o.min_time = 0.002;
  o.repetitions = 3;
  const perf::CrossoverResult r = perf::run_crossover(o);
  const nlohmann::json j = perf::crossover_json(r);
  for (const char* key : {"schema", "options", "rows", "crossovers", "embree_status"})
    EXPECT_TRUE(j.contains(key)) << "missing top-level key " << key;
  EXPECT_EQ(j["schema"], "isect.crossover/1");
  EXPECT_EQ(j["options"]["sizes"], nlohmann::json::array({1, 16}));
  ASSERT_EQ(j["rows"].size(), 4u) << j.dump();
  const bool embree = r.embree_status == "measured";
  for (std::size_t k = 0; k < r.rows.size(); ++k) {
    const auto& row = j["rows"][k];
    for (const char* key : {"variant", "isa", "width", "m", "brute_rays_per_s", "embree_rays_per_s", "ratio_brute_embree",
                            "brute_hit_fraction", "agreement"})
      ASSERT_TRUE(row.contains(key)) << "row missing key " << key << ": " << row.dump();
    EXPECT_EQ(row["m"], k < 2 ? 1 : 16) << row.dump();
    EXPECT_GT(row["brute_rays_per_s"]["median"].get<double>(), 0.0) << row.dump();
    EXPECT_EQ(row["embree_rays_per_s"].is_null(), !embree) << row.dump();
    if (embree) {
      // Same triangles, same rays: Embree's BVH and brute force agree on hit, miss and id except
      // where a ray grazes an edge.
      EXPECT_GT(row["agreement"].get<double>(), 0.97) << row.dump();
      EXPECT_NEAR(row["ratio_brute_embree"]["median"].get<double>(),
                  row["brute_rays_per_s"]["median"].get<double>() / row["embree_rays_per_s"]["median"].get<double>(),
                  10.0 * row["ratio_brute_embree"]["median"].get<double>())
          << row.dump();
    }
    EXPECT_GT(row["brute_hit_fraction"].get<double>(), 0.0) << row.dump();
  }
  ASSERT_EQ(j["crossovers"].size(), embree ? 2u : 0u) << j.dump();
  for (const auto& c : j["crossovers"]) {
    ASSERT_TRUE(c.contains("first_m") && c.contains("estimate")) << c.dump();
    if (!c["first_m"].is_null()) EXPECT_TRUE(c["first_m"] == 1 || c["first_m"] == 16) << c.dump();
    if (!c["estimate"].is_null()) {
      EXPECT_GE(c["estimate"].get<double>(), 1.0) << c.dump();
      EXPECT_LE(c["estimate"].get<double>(), 16.0) << c.dump();
    }
  }
  if (embree) EXPECT_NE(perf::format_crossover(r).find("crossover triangle.watertight"), std::string::npos);
}

TEST(PerfCrossover, RejectsBadOptions) {
  perf::CrossoverOptions box;
  box.variants = {"box.slab"};
  box.sizes = {1};
  EXPECT_THROW(perf::run_crossover(box), std::invalid_argument);
  perf::CrossoverOptions quad;
  quad.variants = {"quad.moller"};
  quad.sizes = {1};
  EXPECT_THROW(perf::run_crossover(quad), std::invalid_argument);
  perf::CrossoverOptions zero;
  zero.sizes = {0};
  EXPECT_THROW(perf::run_crossover(zero), std::invalid_argument);
  perf::CrossoverOptions none;
  none.sizes = {};
  EXPECT_THROW(perf::run_crossover(none), std::invalid_argument);
}

TEST(PerfEmbree, TriangleAndQuadColumnsAgreeWithPlainLoops) {
  for (PrimitiveType type : {PrimitiveType::kTriangle, PrimitiveType::kQuad}) {
    for (perf::EmbreePath path : {perf::EmbreePath::kDirect, perf::EmbreePath::kOracle}) {
      const perf::EmbreeColumn e = perf::EmbreeColumn::create(type, path);
      if (!e.available()) GTEST_SKIP() << "Embree column unavailable: " << e.status();
      EXPECT_EQ(e.path(), path);
      const std::uint64_t seed = 41;
      const RayBatch rays = perf::make_rays(2000, seed, type);
      const std::size_t padded = rays.padded_size();
      AlignedVector<float> t(padded);
      AlignedVector<std::int32_t> s(padded);
      perf::PlainTriangleOut o;
      o.status = s.data();
      o.t = t.data();
      if (type == PrimitiveType::kTriangle) perf::plain_moller_rays(rays, perf::kUnitTriangle, o);
      else perf::plain_moller_quad_rays(rays, perf::kUnitQuad, o);
      perf::EmbreeHits h;
      e.trace(rays, h);
      ASSERT_EQ(h.status.size(), padded);
      for (std::size_t i = 0; i < rays.size(); ++i) {
        ASSERT_EQ(s[i], h.status[i]) << "seed " << seed << " ray " << i << " " << primitive_name(type) << " "
                                     << perf::embree_path_name(path) << ": " << io::describe(rays.get(i));
        if (s[i] == 1) {
          ASSERT_EQ(h.id[i], 0) << "seed " << seed << " ray " << i;
          // t of a grazing ray is ill-conditioned in every float formula; compare the others.
          const glm::vec3 n = glm::normalize(triangle_normal(type == PrimitiveType::kTriangle ? perf::kUnitTriangle
                                                                                            : quad_half(perf::kUnitQuad, 0)));
          if (std::fabs(glm::dot(n, glm::normalize(rays.get(i).dir))) > 0.05f)
            ASSERT_NEAR(t[i], h.t[i], 1e-4f * std::max(1.0f, t[i])) << "seed " << seed << " ray " << i;
        }
      }
      // Every query the bench times runs.
      for (Query q : {Query::kClosest, Query::kAny, Query::kCount}) e.run(rays, q, q == Query::kClosest ? kAllFields : 0);
    }
  }
}

TEST(PerfEmbree, SphereColumnAgreesWithPlainLoop) {
  for (perf::EmbreePath path : {perf::EmbreePath::kDirect, perf::EmbreePath::kOracle}) {
    const perf::EmbreeColumn e = perf::EmbreeColumn::create(PrimitiveType::kSphere, path);
    if (!e.available()) GTEST_SKIP() << "Embree column unavailable: " << e.status();
    EXPECT_EQ(e.path(), path);
    const std::uint64_t seed = 43;
    const RayBatch rays = perf::make_rays(2000, seed, PrimitiveType::kSphere);
    const std::size_t padded = rays.padded_size();
    AlignedVector<float> t(padded);
    AlignedVector<std::int32_t> s(padded);
    perf::PlainSphereOut o;
    o.status = s.data();
    o.t = t.data();
    perf::plain_sphere_rays(rays, perf::kUnitSphere, o);
    perf::EmbreeHits h;
    e.trace(rays, h);
    ASSERT_EQ(h.status.size(), padded);
    for (std::size_t i = 0; i < rays.size(); ++i) {
      ASSERT_EQ(s[i], h.status[i]) << "seed " << seed << " ray " << i << " " << perf::embree_path_name(path) << ": "
                                   << io::describe(rays.get(i));
      if (s[i] == 1) {
        ASSERT_EQ(h.id[i], 0) << "seed " << seed << " ray " << i;
        ASSERT_NEAR(t[i], h.t[i], 1e-4f * std::max(1.0f, t[i])) << "seed " << seed << " ray " << i;
      }
    }
    for (Query q : {Query::kClosest, Query::kAny, Query::kCount}) e.run(rays, q, q == Query::kClosest ? kAllFields : 0);
  }
}

// Disks: Embree's native oriented disc on the direct path, the oracle's disc otherwise; planes:
// user geometry (Embree has no plane geometry), perf's own or the oracle's.
TEST(PerfEmbree, DiskAndPlaneColumnsAgreeWithThePlainLoops) {
  for (PrimitiveType type : {PrimitiveType::kDisk, PrimitiveType::kPlane})
    for (perf::EmbreePath path : {perf::EmbreePath::kDirect, perf::EmbreePath::kOracle}) {
      const perf::EmbreeColumn e = perf::EmbreeColumn::create(type, path);
      if (!e.available()) GTEST_SKIP() << "Embree column unavailable: " << e.status();
      EXPECT_EQ(e.path(), path);
      const std::uint64_t seed = 47;
      const RayBatch rays = perf::make_rays(2000, seed, type);
      const std::size_t padded = rays.padded_size();
      AlignedVector<float> t(padded);
      AlignedVector<std::int32_t> s(padded);
      perf::PlainSphereOut o;
      o.status = s.data();
      o.t = t.data();
      if (type == PrimitiveType::kDisk) perf::plain_disk_rays(rays, perf::kUnitDisk, o);
      else perf::plain_plane_rays(rays, perf::kUnitPlane, o);
      perf::EmbreeHits h;
      e.trace(rays, h);
      ASSERT_EQ(h.status.size(), padded);
      for (std::size_t i = 0; i < rays.size(); ++i) {
        ASSERT_EQ(s[i], h.status[i]) << primitive_name(type) << " seed " << seed << " ray " << i << " "
                                     << perf::embree_path_name(e.path()) << ": " << io::describe(rays.get(i));
        if (s[i] == 1) {
          ASSERT_EQ(h.id[i], 0) << "seed " << seed << " ray " << i;
          ASSERT_NEAR(t[i], h.t[i], 1e-4f * std::max(1.0f, t[i])) << "seed " << seed << " ray " << i;
        }
      }
      for (Query q : {Query::kClosest, Query::kAny, Query::kCount}) e.run(rays, q, q == Query::kClosest ? kAllFields : 0);
    }
}

TEST(PerfEmbree, TriangleSceneColumnFindsTheSameTriangles) {
  const std::vector<Triangle> tris = perf::crossover_triangles(64, 3);
  const perf::EmbreeColumn direct = perf::EmbreeColumn::create(tris, perf::EmbreePath::kDirect);
  const perf::EmbreeColumn oracle = perf::EmbreeColumn::create(tris, perf::EmbreePath::kOracle);
  if (!direct.available() || !oracle.available()) GTEST_SKIP() << "Embree column unavailable: " << direct.status();
  const RayBatch rays = perf::make_rays(1500, 3);
  perf::EmbreeHits a, b;
  direct.trace(rays, a);
  oracle.trace(rays, b);
  std::size_t hits = 0, differ = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    hits += a.status[i];
    differ += (a.status[i] != b.status[i] || a.id[i] != b.id[i]) ? 1 : 0;
  }
  EXPECT_GT(hits, 100u);
  // The oracle's robust rules and the fast scene flag differ only on grazing rays.
  EXPECT_LE(differ, 3u);
}

// `isect bench` end to end for what the triangle family added: --crossover, closest-all, --fields.
struct CliRun {
  int code = -1;
  std::string out;  // stdout and stderr together
};

CliRun run_cli(const std::string& args) {
  const std::string cmd = std::string(ISECT_CLI_PATH) + " " + args + " 2>&1";
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  std::size_t k;
  while ((k = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, k);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

nlohmann::json read_json_file(const std::string& path) {
  std::ifstream f(path);
  return nlohmann::json::parse(f, nullptr, false);
}

TEST(PerfCli, BenchCrossoverAndTriangleQueries) {
  const std::string dir = ::testing::TempDir();
  const std::string cross = dir + "/perf_cli_crossover.json", bench = dir + "/perf_cli_bench.json";
  const CliRun c = run_cli("bench --crossover --kernel triangle.moller --sizes 4,1 --batch 64 --reps 1 --min-time 0.001 "
                           "--json " + cross);
  ASSERT_EQ(c.code, 0) << c.out;
  EXPECT_NE(c.out.find("crossover triangle.moller"), std::string::npos) << c.out;
  const nlohmann::json cj = read_json_file(cross);
  ASSERT_FALSE(cj.is_discarded()) << cross;
  EXPECT_EQ(cj["schema"], "isect.crossover/1");
  ASSERT_EQ(cj["rows"].size(), 2u) << cj.dump();
  EXPECT_EQ(cj["rows"][0]["m"], 1);
  EXPECT_EQ(cj["rows"][0]["isa"], std::string(isa_name(best_isa())));

  const CliRun b = run_cli("bench --kernel quad --isa auto --batch 64 --reps 1 --min-time 0.001 --no-embree "
                           "--query closest-all,any --fields t --json " + bench);
  ASSERT_EQ(b.code, 0) << b.out;
  const nlohmann::json bj = read_json_file(bench);
  ASSERT_FALSE(bj.is_discarded()) << bench;
  ASSERT_EQ(bj["rows"].size(), 10u) << bj.dump();  // five quad variants × two queries
  EXPECT_EQ(bj["options"]["closest_fields"], "t");
  for (const auto& row : bj["rows"]) {
    EXPECT_EQ(row["primitive"], "quad") << row.dump();
    EXPECT_EQ(row["baseline"], "plain_moller_quad_rays") << row.dump();
  }

  // Bad usage: one line naming the option, exit 2, no file.
  for (const std::string& bad : {std::string("--crossover --query any"), std::string("--crossover --kernel box.slab"),
                                 std::string("--crossover --batch 64,128"), std::string("--sizes 4"),
                                 std::string("--fields t,t"), std::string("--query closest-some"),
                                 std::string("--embree-path fast")}) {
    const std::string out = dir + "/perf_cli_bad.json";
    std::remove(out.c_str());
    const CliRun r = run_cli("bench " + bad + " --reps 1 --min-time 0.001 --json " + out);
    EXPECT_EQ(r.code, 2) << bad << ": " << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << bad << ": " << r.out;
    std::ifstream f(out);
    EXPECT_FALSE(f.good()) << bad << " wrote " << out;
  }
}


// The probe loops compute what they claim on every ISA: after n rounds each of the twelve chains
// holds the same value at every width (the SIMD layer's operations give the same bits at every
// width, fmadd included), and the sums, selects and square roots have closed forms.
TEST(PerfRoof, ProbesComputeTheSameChainsAtEveryIsa) {
  using Probe = double (*)(perf::RoofOp, std::int64_t);
  const Probe probes[] = {perf::roof_probe<0>, perf::roof_probe<1>, perf::roof_probe<2>, perf::roof_probe<3>};
  constexpr std::int64_t kRounds = 100;
  for (perf::RoofOp op : perf::kAllRoofOps) {
    const std::string name(perf::roof_op_name(op));
    const double scalar = probes[0](op, kRounds);
    // The sum over twelve chains of (first lane − 1).
    if (op == perf::RoofOp::kFloatAdd || op == perf::RoofOp::kDoubleAdd) EXPECT_EQ(scalar, 12.0 * kRounds * 0x1p-20) << name;
    if (op == perf::RoofOp::kFloatSelect) EXPECT_EQ(scalar, 12.0 * 0x1p-23) << name;
    if (op == perf::RoofOp::kFloatSqrt) EXPECT_EQ(scalar, 0.0) << name;  // √ from 2 reaches 1 in float
    if (op != perf::RoofOp::kFloatSqrt) EXPECT_NE(scalar, 0.0) << name << ": the chains did not move";
    EXPECT_TRUE(std::isfinite(scalar)) << name;
    for (Isa isa : kAllIsas) {
      if (!isa_supported(isa)) {
        std::printf("[ SKIPPED ] roof probe at %s: not supported on this CPU\n", std::string(isa_name(isa)).c_str());
        continue;
      }
      const double v = probes[static_cast<int>(isa)](op, kRounds);
      // Doubles at K > 1 run six two-register chains: six first lanes and six second-half first
      // lanes, the same twelve values.
      EXPECT_EQ(v, scalar) << name << " at " << isa_name(isa);
    }
  }
}

TEST(PerfRoof, RowsCoverEveryOperationAndCountLanes) {
  perf::RoofOptions o;
  o.isas = {Isa::kScalar, best_isa()};
  o.min_time = 0.002;
  o.repetitions = 2;
  const perf::RoofResult r = perf::run_roof(o);
  const std::size_t isas = best_isa() == Isa::kScalar ? 1 : 2;
  ASSERT_EQ(r.rows.size(), isas * std::size(perf::kAllRoofOps));
  for (const perf::RoofRow& row : r.rows) {
    EXPECT_EQ(row.width, width_of(row.isa));
    EXPECT_GT(row.ops_per_s.median, 0.0);
    EXPECT_TRUE(std::isfinite(row.ops_per_s.median));
    EXPECT_DOUBLE_EQ(row.lane_ops_per_s.median, row.ops_per_s.median * row.width);
  }
  const nlohmann::json j = perf::roof_json(r);
  EXPECT_EQ(j["schema"], "isect.roof/1");
  for (const auto& row : j["rows"])
    for (const char* key : {"isa", "width", "operation", "ops_per_s", "lane_ops_per_s"})
      ASSERT_TRUE(row.contains(key)) << row.dump();
  EXPECT_NE(perf::format_roof(r).find("double div"), std::string::npos);
  perf::RoofOptions bad;
  bad.repetitions = 0;
  EXPECT_THROW(perf::run_roof(bad), std::invalid_argument);
  bad.repetitions = 1;
  bad.min_time = 0.0;
  EXPECT_THROW(perf::run_roof(bad), std::invalid_argument);
  for (Isa isa : kAllIsas)
    if (!isa_supported(isa)) {
      perf::RoofOptions unsupported;
      unsupported.isas = {isa};
      EXPECT_THROW(perf::run_roof(unsupported), std::invalid_argument);
    }
}

}  // namespace
}  // namespace isect
