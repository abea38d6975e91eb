// Box-family kernels through the registry: bit-identity across widths, frozen boundary cases, the
// grid walk cross-checked against robust slab tests of its cells, and the SoA/1×M shapes.
#include <gtest/gtest.h>

#include "isect/io/describe.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "isect/box.h"
#include "isect/box_block.h"
#include "isect/dispatch.h"
#include "isect/grid.h"
#include "isect/obb.h"
#include "isect/reference.h"

namespace isect {
namespace {

using io::describe;

constexpr std::uint64_t kSeed = 20261212;


// Rays with the values that break kernels: zero components of both signs, origins on planes,
// subnormal directions, a few invalid ones.
RayBatch hostile_rays(std::uint64_t seed, std::size_t n, const std::vector<float>& planes) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  std::uniform_int_distribution<int> pick(0, 15);
  RayBatch rays(n);
  for (std::size_t i = 0; i < n; ++i) {
    Ray r;
    r.org = {u(rng), u(rng), u(rng)};
    glm::vec3 target{u(rng) * 0.5f, u(rng) * 0.5f, u(rng) * 0.5f};
    r.dir = target - r.org;
    for (int a = 0; a < 3; ++a) {
      const int k = pick(rng);
      if (k == 0) r.dir[a] = 0.0f;
      if (k == 1) r.dir[a] = -0.0f;
      if (k == 2) r.org[a] = planes[static_cast<std::size_t>(pick(rng)) % planes.size()];
      if (k == 3) r.dir[a] = 0x1p-140f;
    }
    if (pick(rng) == 0) r.tfar = std::fabs(u(rng));
    if (i % 97 == 5) r.dir.y = std::nanf("");
    if (i % 89 == 7) std::swap(r.tnear, r.tfar);
    rays.set(i, r);
  }
  return rays;
}

Scene mixed_scene() {
  Scene s;
  s.add(Box{{-1, -1, -1}, {1, 1, 1}});
  s.add(Box{{0.5f, 0.5f, 0.5f}, {2, 2, 2}});
  s.add(Box{{-2, 0, -0.25f}, {-1, 0, 0.25f}});  // flat: still a closed set
  s.add(Box{{1, 1, 1}, {0, 0, 0}});              // degenerate: lo > hi
  const float c = std::sqrt(0.5f);
  s.add(Obb{{0.25f, -0.5f, 0}, {0.5f, 1, 0.75f}, glm::mat3(glm::vec3(c, c, 0), glm::vec3(-c, c, 0), glm::vec3(0, 0, 1))});
  s.add(Obb{{-1, 1, 0}, {0.25f, 0.25f, 0.25f}, glm::mat3(1.0f)});
  s.add(Grid{{-1, -1, -1}, {1, 1, 1}, {4, 3, 5}});
  return s;
}

bool same_bits(const void* a, const void* b, std::size_t bytes) { return std::memcmp(a, b, bytes) == 0; }

TEST(BoxKernels, IdenticalAcrossIsasInEveryQueryMode) {
  const Scene scene = mixed_scene();
  const RayBatch rays = hostile_rays(kSeed, 3000, {-1.0f, 1.0f, 0.5f, 0.0f, -2.0f, 2.0f});
  for (const Variant& v : variants()) {
    if (v.family != "box") continue;  // the scene holds box-family primitives only
    for (Query q : {Query::kClosest, Query::kAny, Query::kAll, Query::kCount}) {
      TraceRequest req{q, q == Query::kAny || q == Query::kCount ? Fields{0} : kAllFields};
      const Variant* chosen[] = {&v};
      TraceResult ref;
      trace_scene(scene, rays, req, Isa::kScalar, chosen, ref);
      for (Isa isa : kAllIsas) {
        if (isa == Isa::kScalar) continue;
        if (!isa_supported(isa)) {
          std::printf("[ SKIPPED  ] %s: %s not supported on this CPU\n", std::string(v.name).c_str(),
                      std::string(isa_name(isa)).c_str());
          continue;
        }
        TraceResult got;
        trace_scene(scene, rays, req, isa, chosen, got);
        SCOPED_TRACE(std::string(v.name) + " " + std::string(isa_name(isa)) + " query " +
                     std::string(query_name(q)) + " seed " + std::to_string(kSeed));
        const std::size_t n = rays.size();
        for (std::size_t i = 0; i < n; ++i) {
          ASSERT_EQ(got.hits.status[i], ref.hits.status[i]) << "ray " << i << " " << describe(rays.get(i));
          if (q == Query::kClosest && ref.hits.status[i] == kHit) {
            ASSERT_TRUE(same_bits(&got.hits.t[i], &ref.hits.t[i], 4)) << "ray " << i << " " << describe(rays.get(i));
            ASSERT_EQ(got.hits.id[i], ref.hits.id[i]);
            for (int a = 0; a < 3; ++a) ASSERT_TRUE(same_bits(&got.hits.ng[a][i], &ref.hits.ng[a][i], 4));
            ASSERT_TRUE(same_bits(&got.hits.u[i], &ref.hits.u[i], 4));
            ASSERT_TRUE(same_bits(&got.hits.v[i], &ref.hits.v[i], 4));
          }
          if (q == Query::kCount) ASSERT_EQ(got.hits.count[i], ref.hits.count[i]);
        }
        ASSERT_EQ(got.all.size(), ref.all.size());
        for (std::size_t k = 0; k < ref.all.size(); ++k)
          ASSERT_TRUE(same_bits(&got.all[k], &ref.all[k], sizeof(HitRecord))) << "record " << k;
      }
    }
  }
}

TEST(BoxKernels, HitsStayInsideTheIntervalAndAreNeverNaN) {
  const Scene scene = mixed_scene();
  const RayBatch rays = hostile_rays(kSeed + 1, 4000, {-1.0f, 1.0f, 0.5f});
  for (const Variant& v : variants()) {
    if (v.family != "box") continue;  // the scene holds box-family primitives only
    const Variant* chosen[] = {&v};
    TraceResult r;
    trace_scene(scene, rays, TraceRequest{Query::kAll, kAllFields}, best_isa(), chosen, r);
    for (const HitRecord& h : r.all) {
      const Ray ray = rays.get(h.ray);
      SCOPED_TRACE(std::string(v.name) + " seed " + std::to_string(kSeed + 1) + " " + describe(ray));
      ASSERT_TRUE(is_valid(ray));
      ASSERT_FALSE(std::isnan(h.t));
      ASSERT_FALSE(std::isnan(h.t_exit));
      ASSERT_GE(h.t, ray.tnear);
      ASSERT_LE(h.t, h.t_exit);
      ASSERT_LE(h.t_exit, ray.tfar);
      ASSERT_FALSE(std::isnan(h.u) || std::isnan(h.v) || std::isnan(h.ng.x));
    }
  }
}

TEST(BoxKernels, InvalidRaysAreFlaggedAndDegeneratePrimitivesMissed) {
  Scene s;
  s.add(Box{{-1, -1, -1}, {1, 1, 1}});
  s.add(Box{{0, 0, std::nanf("")}, {1, 1, 1}});
  s.add(Box{{0, 2, 0}, {1, 1, 1}});
  RayBatch rays(5);
  rays.set(0, Ray{{-5, 0, 0}, {1, 0, 0}, 0, kMaxFloat});
  rays.set(1, Ray{{std::nanf(""), 0, 0}, {1, 0, 0}, 0, kMaxFloat});
  rays.set(2, Ray{{-5, 0, 0}, {1, 0, 0}, 0, __builtin_huge_valf()});
  rays.set(3, Ray{{-5, 0, 0}, {1, 0, 0}, 2, 1});
  rays.set(4, Ray{{0.5f, 1.5f, 0.5f}, {0, 0, 1}, -10, 10});  // only the degenerate boxes lie here
  for (const char* name : {"box.slab", "box.slab_robust"}) {
    const Variant* chosen[] = {find_variant(name)};
    for (Isa isa : kAllIsas) {
      if (!isa_supported(isa)) continue;
      TraceResult r;
      trace_scene(s, rays, TraceRequest{Query::kCount, 0}, isa, chosen, r);
      EXPECT_EQ(r.hits.status[0], kHit) << name;
      EXPECT_EQ(r.hits.count[0], 1) << name;
      EXPECT_EQ(r.hits.status[1], kInvalid) << name;
      EXPECT_EQ(r.hits.status[2], kInvalid) << name;
      EXPECT_EQ(r.hits.status[3], kInvalid) << name;
      EXPECT_EQ(r.hits.status[4], kMiss) << name;
    }
  }
}

// Frozen boundary cases: every one is touching, so box.slab_robust must report a hit.
struct TouchCase {
  const char* what;
  Ray ray;
  Box box;
};

TEST(BoxSlabRobust, TouchingCasesAreHits) {
  const Box unit{{-1, -1, -1}, {1, 1, 1}};
  const TouchCase cases[] = {
      {"origin on the lo plane, zero x direction", Ray{{-1, 0.25f, 5}, {0, 0, -1}, 0, kMaxFloat}, unit},
      {"origin on the hi plane, -0 x direction", Ray{{1, 0.25f, 5}, {-0.0f, 0, -1}, 0, kMaxFloat}, unit},
      {"along an edge", Ray{{1, 1, 5}, {0, 0, -1}, 0, kMaxFloat}, unit},
      {"through a corner only", Ray{{2, 2, 2}, {-1, -1, -1}, 0, kMaxFloat}, Box{{0, 0, 0}, {1, 1, 1}}},
      {"tfar ends exactly on the face", Ray{{-3, 0, 0}, {1, 0, 0}, 0, 2}, unit},
      {"tnear == tfar inside", Ray{{0, 0, 0}, {1, 0, 0}, 0.5f, 0.5f}, unit},
      {"tnear exactly on the exit face", Ray{{0, 0, 0}, {1, 0, 0}, 1, 5}, unit},
      {"flat box crossed", Ray{{0.5f, -3, 0.5f}, {0, 1, 0}, 0, kMaxFloat}, Box{{0, 0, 0}, {1, 0, 1}}},
      {"point box hit exactly", Ray{{-1, 0x1p-3f, 0}, {1, 0, 0}, 0, kMaxFloat}, Box{{0, 0x1p-3f, 0}, {0, 0x1p-3f, 0}}},
      {"zero direction, origin on a corner", Ray{{1, 1, 1}, {0, 0, 0}, 0, 1}, unit},
      {"subnormal direction read as zero", Ray{{-1, 0, 9}, {0x1p-130f, 0, -1}, 0, kMaxFloat}, unit},
      {"far origin grazing a face", Ray{{-0x1.8p+20f, 1, 0}, {1, 0, 0}, 0, kMaxFloat}, unit},
      {"tiny box at tiny t", Ray{{0, 0, 0}, {1, 0, 0}, 0, kMaxFloat}, Box{{0x1p-140f, 0, 0}, {0x1p-139f, 0, 0}}},
  };
  for (const TouchCase& c : cases) {
    const SingleHit h = intersect_single<BoxRobust>(c.ray, c.box);
    EXPECT_TRUE(h.hit) << c.what << ": " << describe(c.ray);
    if (h.hit) {
      EXPECT_GE(h.t, c.ray.tnear) << c.what;
      EXPECT_LE(h.t, c.ray.tfar) << c.what;
    }
  }
}

// Frozen (found reading the code): plane − org overflows to ±inf when both are near the float
// range with opposite signs, although the segment reaches the box at a small t; the slab's t was then
// ±inf and box.slab_robust missed. Every case is a hit of the exact segment (t ≈ 2 or 3).
TEST(BoxSlabRobust, PlaneMinusOriginOverflowStillHits) {
  const float m = 0x1.fffffep+127f;
  const TouchCase cases[] = {
      {"origin at +FLT_MAX, box at −FLT_MAX", Ray{{m, 0, 0}, {-m, 0, 0}, 0, kMaxFloat},
       Box{{-m, -1, -1}, {-0x1.fffffcp+127f, 1, 1}}},
      {"origin at −FLT_MAX, box at +FLT_MAX", Ray{{-m, 0, 0}, {m, 0, 0}, 0, kMaxFloat},
       Box{{0x1.fffffcp+127f, -1, -1}, {m, 1, 1}}},
      {"on y, the box from 2^127 to FLT_MAX", Ray{{0, -m, 0}, {0, 0x1p+127f, 0}, 0, kMaxFloat},
       Box{{-1, 0x1p+127f, -1}, {1, m, 1}}},
      {"tnear < 0, the box behind", Ray{{m, 0, 0}, {m, 0, 0}, -4, 0}, Box{{-m, -1, -1}, {-0x1p+127f, 1, 1}}},
  };
  for (const TouchCase& c : cases) {
    SCOPED_TRACE(std::string(c.what) + ": " + describe(c.ray));
    ASSERT_EQ(ref::box(c.ray, c.box).status, kHit);
    const SingleHit h = intersect_single<BoxRobust>(c.ray, c.box);
    EXPECT_TRUE(h.hit);
    EXPECT_EQ(h.ng, ref::box(c.ray, c.box).ng);  // the entry face is found too
    Scene one;
    one.add(c.box);
    RayBatch rays(1);
    rays.set(0, c.ray);
    const Variant* chosen[] = {find_variant("box.slab_robust")};
    for (Isa isa : kAllIsas) {
      if (!isa_supported(isa)) continue;
      TraceResult out;
      trace_scene(one, rays, TraceRequest{Query::kClosest, kFieldT | kFieldId}, isa, chosen, out);
      EXPECT_EQ(out.hits.status[0], kHit) << isa_name(isa);
    }
  }
}

TEST(BoxSlabRobust, ClearMissesAreMisses) {
  const Box unit{{-1, -1, -1}, {1, 1, 1}};
  const Ray misses[] = {
      Ray{{-1.5f, 0, 5}, {0, 0, -1}, 0, kMaxFloat},  // zero x, origin outside the slab
      Ray{{-3, 0, 0}, {1, 0, 0}, 0, 1.5f},           // segment ends before the box
      Ray{{-3, 0, 0}, {-1, 0, 0}, 0, kMaxFloat},     // pointing away
      Ray{{0, 3, 0}, {1, 0, 0}, 0, kMaxFloat},       // passes above
  };
  for (const Ray& r : misses) {
    EXPECT_FALSE(intersect_single<BoxRobust>(r, unit).hit) << describe(r);
    EXPECT_FALSE(intersect_single<BoxFast>(r, unit).hit) << describe(r);
  }
}

// Frozen case: a direction component in (−2^-64, 0] has 1/d clamped to −2^64 (box.h). A clamp
// written for one width only (K = 16) once kept the magnitude and lost the sign, so rays with a −0
// or tiny negative component went the wrong way at that width alone. Known answers at every width.
TEST(BoxSlab, TinyNegativeDirectionComponentsKeepTheirSign) {
  Scene scene;
  scene.add(Box{{0, 0, 0}, {1, 1, 1}});
  // With the sign lost, an origin on the hi plane x = 1 gets the x interval [−2^64, 0] instead of
  // [0, 2^64], and the rays that run along that face miss.
  const Ray rays[] = {
      Ray{{1, 0.5f, -3}, {-0.0f, 0, 1}, 0, kMaxFloat},             // on the face x = 1, −0 in x
      Ray{{1, 0.5f, -3}, {-0x1p-70f, 0, 1}, 0, kMaxFloat},         // on it, leaving only near t = 2^70
      Ray{{0.5f, 0.5f, -3}, {-0x1p-70f, -0.0f, 1}, 0, kMaxFloat},  // inside both slabs: enters at z = 0
      Ray{{1.5f, 0.5f, -3}, {-0x1p-70f, -0.0f, 1}, 0, kMaxFloat},  // reaches x = 1 only near t = 2^69
      Ray{{0.5f, 1.5f, -3}, {0.0f, -0.0f, 1}, 0, kMaxFloat},      // −0 in y, outside the y slab
  };
  const int expected_status[] = {kHit, kHit, kHit, kMiss, kMiss};
  RayBatch batch(std::size(rays));
  for (std::size_t i = 0; i < std::size(rays); ++i) batch.set(i, rays[i]);
  const Variant* chosen[] = {find_variant("box.slab")};
  ASSERT_NE(chosen[0], nullptr);
  for (Isa isa : kAllIsas) {
    if (!isa_supported(isa)) {
      std::printf("[ SKIPPED  ] box.slab: %s not supported on this CPU\n", std::string(isa_name(isa)).c_str());
      continue;
    }
    TraceResult got;
    trace_scene(scene, batch, TraceRequest{Query::kClosest, kFieldT}, isa, chosen, got);
    for (std::size_t i = 0; i < std::size(rays); ++i) {
      EXPECT_EQ(got.hits.status[i], expected_status[i]) << isa_name(isa) << " " << describe(rays[i]);
      if (expected_status[i] == kHit) EXPECT_EQ(got.hits.t[i], 3.0f) << isa_name(isa) << " " << describe(rays[i]);
    }
  }
}

TEST(BoxSlab, EntryNormalAndUV) {
  const Box b{{0, 0, 0}, {2, 4, 8}};
  const SingleHit h = intersect_single<BoxFast>(Ray{{-1, 1, 2}, {1, 0, 0}, 0, kMaxFloat}, b);
  ASSERT_TRUE(h.hit);
  EXPECT_EQ(h.t, 1.0f);
  EXPECT_EQ(h.t_exit, 3.0f);
  EXPECT_EQ(h.ng, glm::vec3(-1, 0, 0));
  EXPECT_EQ(h.u, 0.25f);  // y / 4
  EXPECT_EQ(h.v, 0.25f);  // z / 8
  const SingleHit inside = intersect_single<BoxRobust>(Ray{{1, 1, 1}, {0, 1, 0}, 0, kMaxFloat}, b);
  ASSERT_TRUE(inside.hit);
  EXPECT_EQ(inside.t, 0.0f);
  EXPECT_EQ(inside.ng, glm::vec3(0.0f));
  const SingleHit top = intersect_single<BoxRobust>(Ray{{1, 1, 10}, {0, 0, -1}, 0, kMaxFloat}, b);
  ASSERT_TRUE(top.hit);
  EXPECT_EQ(top.ng, glm::vec3(0, 0, 1));
}

TEST(ObbSlab, RotatedBoxKnownAnswers) {
  const float c = std::sqrt(0.5f);
  // A unit cube turned 45° about z: its corner points along +x at distance sqrt(2)·0.5.
  const Obb b{{0, 0, 0}, {0.5f, 0.5f, 0.5f}, glm::mat3(glm::vec3(c, c, 0), glm::vec3(-c, c, 0), glm::vec3(0, 0, 1))};
  for (bool robust : {false, true}) {
    const Ray r{{-5, 0, 0}, {1, 0, 0}, 0, kMaxFloat};
    const SingleHit h = robust ? intersect_single<BoxRobust>(r, b) : intersect_single<BoxFast>(r, b);
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.t, 5.0f - std::sqrt(0.5f), 1e-5f);
    EXPECT_NEAR(h.t_exit, 5.0f + std::sqrt(0.5f), 1e-5f);
    const Ray miss{{-5, 0.75f, 0}, {1, 0, 0}, 0, kMaxFloat};
    EXPECT_FALSE(robust ? intersect_single<BoxRobust>(miss, b).hit : intersect_single<BoxFast>(miss, b).hit);
  }
}

// Regression: a ray parallel to a slab of an axis-aligned OBB (d' = 0 exactly, so the error bound
// E_d is 0 too) and outside it was reported as a hit by obb.slab_robust.
TEST(ObbSlabRobust, ParallelRayOutsideASlabMisses) {
  const Obb b{{0x0p+0f, 0x0p+0f, 0x0p+0f}, {0x1p+0f, 0x1p+0f, 0x1p+0f}, glm::mat3(1.0f)};
  const Ray rays[] = {Ray{{0x1.4p+2f, 0x0p+0f, -0x1.4p+2f}, {0x0p+0f, 0x0p+0f, 0x1p+0f}, 0, kMaxFloat},
                      Ray{{0x1.4p+2f, 0x0p+0f, 0x0p+0f}, {0x0p+0f, 0x0p+0f, 0x1p+0f}, 0, kMaxFloat}};
  for (const Ray& r : rays) {
    EXPECT_FALSE(intersect_single<BoxRobust>(r, b).hit) << describe(r);
    EXPECT_FALSE(intersect_single<BoxFast>(r, b).hit) << describe(r);
  }
  // Inside the slab (and on its plane) it is still a hit.
  EXPECT_TRUE(intersect_single<BoxRobust>(Ray{{0x1p+0f, 0x0p+0f, -0x1.4p+2f}, {0, 0, 1}, 0, kMaxFloat}, b).hit);
}

// Regression (campaign seed 7, degenerate distribution, case 19004): a subnormal-sized OBB and a
// point ray (zero direction) inside it; the frame transform's products underflow, which the
// relative error bounds alone did not cover, and obb.slab_robust missed.
TEST(ObbSlabRobust, UnderflowingTransformStillHits) {
  const Obb b{{-0x1.d0d88p-131f, 0x0p+0f, 0x0p+0f},
              {0x1.d0d88p-131f, 0x1p-145f, 0x1.41f78p-128f},
              glm::mat3(glm::vec3(-0x1.6cdccp-2f, 0x1.d4b746p-1f, -0x1.7f0126p-3f),
                        glm::vec3(0x1.c2c504p-1f, 0x1.9579cap-2f, 0x1.0b319ep-2f),
                        glm::vec3(0x1.406f6p-2f, -0x1.2595d2p-4f, -0x1.e4e64ap-1f))};
  const Ray r{{-0x1.019dfp-129f, -0x1.ed4p-133f, 0x1.05f508p-128f}, {0x0p+0f, 0x0p+0f, 0x0p+0f}, 0x0p+0f, kMaxFloat};
  EXPECT_TRUE(intersect_single<BoxRobust>(r, b).hit) << describe(r);
}

// The walk for one ray through the registry (all-hits), as (cell, t_enter, t_exit).
std::vector<HitRecord> walk(const Grid& g, const Ray& r, Isa isa = Isa::kScalar) {
  Scene s;
  s.add(g);
  RayBatch rays(1);
  rays.set(0, r);
  const Variant* chosen[] = {find_variant("grid.dda")};
  TraceResult out;
  trace_scene(s, rays, TraceRequest{Query::kAll, kFieldT | kFieldId | kFieldNormal}, isa, chosen, out);
  return out.all;
}

TEST(GridDda, ThroughCornersStepsDiagonally) {
  const Grid g{{0, 0, 0}, {4, 4, 4}, {4, 4, 4}};
  const auto cells = walk(g, Ray{{-1, -1, -1}, {1, 1, 1}, 0, kMaxFloat});
  ASSERT_EQ(cells.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(cells[k].sub, k + 4 * (k + 4 * k));
    EXPECT_EQ(cells[k].t, static_cast<float>(k + 1));
    EXPECT_EQ(cells[k].t_exit, static_cast<float>(k + 2));
  }
}

TEST(GridDda, AlongACellBoundaryWithZeroDirection) {
  const Grid g{{0, 0, 0}, {4, 4, 4}, {4, 4, 4}};
  // x = 2 exactly (a boundary), dx = 0: column 2 by the half-open rule; y = 1 boundary too.
  const auto cells = walk(g, Ray{{2, 1, -1}, {0, 0, 1}, 0, kMaxFloat});
  ASSERT_EQ(cells.size(), 4u);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(cells[k].sub, 2 + 4 * (1 + 4 * k));
  // Travelling in −z the same column, in reverse order.
  const auto back = walk(g, Ray{{2, 1, 5}, {0, 0, -1}, 0, kMaxFloat});
  ASSERT_EQ(back.size(), 4u);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(back[k].sub, 2 + 4 * (1 + 4 * (3 - k)));
}

TEST(GridDda, NegativeDirectionUsesHalfOpenCellsTheOtherWay) {
  const Grid g{{0, 0, 0}, {4, 1, 1}, {4, 1, 1}};
  // Starting exactly on the boundary x = 2 moving −x: the first cell is column 1, not 2.
  const auto cells = walk(g, Ray{{2, 0.5f, 0.5f}, {-1, 0, 0}, 0, kMaxFloat});
  ASSERT_EQ(cells.size(), 2u);
  EXPECT_EQ(cells[0].sub, 1);
  EXPECT_EQ(cells[1].sub, 0);
}

// Every reported cell must be touched by the segment (robust slab of the closed cell), the pieces
// must be contiguous, and every cell the segment crosses with a clear margin must be reported.
TEST(GridDda, CellsAgreeWithRobustSlabTestsOverAllCells) {
  std::mt19937_64 rng(kSeed + 2);
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  std::uniform_int_distribution<int> cells(1, 6), coin(0, 5);
  for (int trial = 0; trial < 400; ++trial) {
    const Grid g{{-1, -1.5f, -0.5f}, {1.5f, 1, 2}, {cells(rng), cells(rng), cells(rng)}};
    Ray r{{u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)}, 0, kMaxFloat};
    for (int a = 0; a < 3; ++a)
      if (coin(rng) == 0) r.dir[a] = coin(rng) < 3 ? 0.0f : -0.0f;
    for (Isa isa : kAllIsas) {
      if (!isa_supported(isa)) continue;
      const auto list = walk(g, r, isa);
      SCOPED_TRACE("seed " + std::to_string(kSeed + 2) + " trial " + std::to_string(trial) + " " + describe(r));
      std::vector<int> seen(static_cast<std::size_t>(g.cells.x * g.cells.y * g.cells.z), 0);
      for (std::size_t k = 0; k < list.size(); ++k) {
        const int c = list[k].sub;
        ASSERT_GE(c, 0);
        ASSERT_EQ(seen[static_cast<std::size_t>(c)], 0) << "cell reported twice";
        seen[static_cast<std::size_t>(c)] = 1;
        const int cx = c % g.cells.x, cy = (c / g.cells.x) % g.cells.y, cz = c / (g.cells.x * g.cells.y);
        const Box cell{{grid_boundary(g, 0, cx), grid_boundary(g, 1, cy), grid_boundary(g, 2, cz)},
                       {grid_boundary(g, 0, cx + 1), grid_boundary(g, 1, cy + 1), grid_boundary(g, 2, cz + 1)}};
        ASSERT_TRUE(intersect_single<BoxRobust>(r, cell).hit) << "reported cell " << c << " is not touched";
        if (k > 0) ASSERT_EQ(list[k].t, list[k - 1].t_exit) << "gap between pieces";
      }
      for (int c = 0; c < static_cast<int>(seen.size()); ++c) {
        if (seen[static_cast<std::size_t>(c)]) continue;
        const int cx = c % g.cells.x, cy = (c / g.cells.x) % g.cells.y, cz = c / (g.cells.x * g.cells.y);
        glm::vec3 lo{grid_boundary(g, 0, cx), grid_boundary(g, 1, cy), grid_boundary(g, 2, cz)};
        glm::vec3 hi{grid_boundary(g, 0, cx + 1), grid_boundary(g, 1, cy + 1), grid_boundary(g, 2, cz + 1)};
        const glm::vec3 margin = (hi - lo) * 1e-3f;
        const SingleHit h = intersect_single<BoxRobust>(r, Box{lo + margin, hi - margin});
        ASSERT_FALSE(h.hit && h.t_exit - h.t > 1e-3f) << "cell " << c << " crossed but not reported";
      }
    }
  }
}

// The walk computes boundary planes (grid_plane) instead of reading a table of grid_boundary():
// the two must give the same bits for every index, outside [0, n] included, on grids whose
// size rounds (thirds, sevenths), tiny and huge extents, −0 as lo and counts up to 2^20.
TEST(GridDda, PlaneFormulaIsGridBoundaryBitForBit) {
  std::mt19937_64 rng(kSeed + 3);
  std::uniform_real_distribution<float> mant(0.5f, 1.0f);
  std::uniform_int_distribution<int> expo(-60, 60), cells(1, 1 << 20), small(1, 9), coin(0, 3);
  std::vector<Grid> grids = {{{-0.0f, 0, 0}, {1, 2, 3}, {3, 7, 11}},
                             {{-1e30f, -0x1p-120f, 1e6f}, {1e30f, 0x1p-120f, 1e6f + 64}, {7, 3, 1 << 20}}};
  for (int k = 0; k < 300; ++k) {
    Grid g;
    for (int a = 0; a < 3; ++a) {
      const float lo = std::ldexp(mant(rng), expo(rng)) * (coin(rng) == 0 ? -1.0f : 1.0f);
      g.lo[a] = lo;
      g.hi[a] = lo + std::ldexp(mant(rng), expo(rng)) * std::max(1.0f, std::fabs(lo));
      g.cells[a] = coin(rng) == 0 ? cells(rng) : small(rng);
    }
    if (!is_degenerate(g)) grids.push_back(g);
  }
  for (const Grid& g : grids) {
    const GridBoundaries gb = grid_boundaries(g);
    for (int a = 0; a < 3; ++a) {
      const int n = g.cells[a];
      std::vector<int> idx = {-2, -1, 0, 1, 2, n - 2, n - 1, n, n + 1, n + 2};
      for (int k = 0; k < 20; ++k) idx.push_back(std::uniform_int_distribution<int>(0, n)(rng));
      for (int i : idx) {
        const float want = grid_boundary(g, a, i), got = grid_plane<1>(gb, a, i);
        ASSERT_TRUE(same_bits(&want, &got, sizeof want))
            << "seed " << kSeed + 3 << " axis " << a << " i " << i << " of " << n << ": " << got << " vs " << want;
      }
    }
  }
}

// The any query stops at the clip (grid_touched) instead of walking: it must be hit exactly where
// the closest query (the walk's first cell) is, at every width.
TEST(GridDda, AnyIsHitExactlyWhereClosestIs) {
  Scene s;
  s.add(Grid{{-1, -1.5f, -0.5f}, {1.5f, 1, 2}, {3, 5, 2}});
  s.add(Grid{{0.25f, 0.25f, 0.25f}, {3, 3, 3}, {1, 4, 2}});
  const RayBatch rays = hostile_rays(kSeed + 4, 4096, {-1, -1.5f, -0.5f, 1.5f, 1, 2, 0.25f, 3});
  const Variant* chosen[] = {find_variant("grid.dda")};
  for (Isa isa : kAllIsas) {
    if (!isa_supported(isa)) continue;
    TraceResult any, closest;
    trace_scene(s, rays, TraceRequest{Query::kAny, 0}, isa, chosen, any);
    trace_scene(s, rays, TraceRequest{Query::kClosest, kFieldT}, isa, chosen, closest);
    int hits = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
      ASSERT_EQ(any.hits.status[i], closest.hits.status[i]) << "seed " << kSeed + 4 << " ray " << i << " " << isa_name(isa);
      hits += any.hits.status[i] == kHit;
    }
    EXPECT_GT(hits, 100);
  }
}

TEST(BoxBlock, OneRayManyBoxesMatchesSingleTests) {
  std::mt19937_64 rng(kSeed + 3);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  for (int m : {1, 4, 8, 13, 16, 64}) {
    std::vector<Box> boxes;
    for (int k = 0; k < m; ++k) {
      glm::vec3 a{u(rng), u(rng), u(rng)}, b{u(rng), u(rng), u(rng)};
      boxes.push_back(Box{glm::min(a, b), glm::max(a, b)});
    }
    const BoxBlock block(boxes);
    for (int trial = 0; trial < 200; ++trial) {
      Ray r{{u(rng) * 2, u(rng) * 2, u(rng) * 2}, {u(rng), u(rng), u(rng)}, 0, kMaxFloat};
      if (trial % 5 == 0) r.dir.x = 0.0f;
      std::vector<float> t(block.padded_size());
      const std::uint64_t mask = intersect_block_robust<1>(r, block, t.data());
      for (int k = 0; k < m; ++k) {
        const SingleHit h = intersect_single<BoxRobust>(r, boxes[static_cast<std::size_t>(k)]);
        ASSERT_EQ(((mask >> k) & 1u) != 0, h.hit) << "m " << m << " box " << k << " " << describe(r);
        if (h.hit) ASSERT_EQ(t[static_cast<std::size_t>(k)], h.t);
      }
    }
  }
}

}  // namespace
}  // namespace isect
