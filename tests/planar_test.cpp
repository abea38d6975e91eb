// Disks and planes (disk.fast, disk.stable, plane.fast, plane.stable): hand-derived answers (rim,
// in-plane and parallel rays, origins on the surface, both sides, NaN/inf and degenerate shapes),
// the registry, every query mode, identical bits at every supported ISA on the ray distributions,
// the stable variants' error bound against the exact reference, the exact reference itself,
// reproducible distributions, the scene JSON (round trip and errors), mixed scenes with boxes,
// triangles and spheres in every query mode, and the Embree oracle (native oriented discs, planes
// as user geometry) at every entry point.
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
#include "isect/raygen_planar.h"
#include "isect/reference.h"
#include "shape_test_support.h"

namespace isect {
namespace {

constexpr std::uint64_t kSeed = 20261217;
constexpr const char* kDiskNames[] = {"disk.fast", "disk.stable"};
constexpr const char* kPlaneNames[] = {"plane.fast", "plane.stable"};

using namespace testing;  // kNaN, variant, scene_of, one, trace, json_error: shape_test_support.h

const Disk kDisk{{0, 0, 0}, {0, 0, 2}, 5};  // radius 5 in z = 0; (3, 4, 0) is on the rim

TEST(PlanarKernels, Registry) {
  for (const char* n : kDiskNames) {
    EXPECT_EQ(variant(n).primitive, PrimitiveType::kDisk);
    EXPECT_EQ(variant(n).family, "quadric");
  }
  for (const char* n : kPlaneNames) EXPECT_EQ(variant(n).primitive, PrimitiveType::kPlane);
  EXPECT_EQ(default_variant(PrimitiveType::kDisk).name, "disk.stable");
  EXPECT_EQ(default_variant(PrimitiveType::kPlane).name, "plane.stable");
  EXPECT_EQ(primitive_name(PrimitiveType::kDisk), "disk");
  EXPECT_EQ(primitive_name(PrimitiveType::kPlane), "plane");
}

TEST(PlanarKernels, DiskKnownAnswers) {
  for (const char* name : kDiskNames) {
    SCOPED_TRACE(name);
    auto closest = [&](const Ray& r) {
      const TraceResult res = trace(name, scene_of(kDisk), one(r), Query::kClosest, kAllFields);
      return res.hits;
    };
    // Through the centre from above and from below: the same unit normal (+z), t = 2.
    HitBuffer h = closest(Ray{{0, 0, 2}, {0, 0, -1}});
    EXPECT_EQ(h.status[0], kHit);
    EXPECT_EQ(h.t[0], 2.0f);
    EXPECT_EQ(h.sub[0], 0);
    EXPECT_EQ(glm::vec3(h.ng[0][0], h.ng[1][0], h.ng[2][0]), glm::vec3(0, 0, 1));
    EXPECT_EQ(h.v[0], 0.0f);
    h = closest(Ray{{0, 0, -3}, {0, 0, 1}});
    EXPECT_EQ(h.t[0], 3.0f);
    EXPECT_EQ(h.ng[2][0], 1.0f);
    // Exactly through the rim point (3, 4, 0): a hit, v = 1; one ulp outside it: a miss.
    h = closest(Ray{{3, 4, 1}, {0, 0, -1}});
    EXPECT_EQ(h.status[0], kHit);
    EXPECT_EQ(h.t[0], 1.0f);
    EXPECT_EQ(h.v[0], 1.0f);
    EXPECT_EQ(closest(Ray{{3, std::nextafter(4.0f, 5.0f), 1}, {0, 0, -1}}).status[0], kMiss);
    // (u, v) = (φ/2π, ρ/r) in the Duff et al. frame of +z: b1 = (1, 0, 0), b2 = (0, 1, 0).
    h = closest(Ray{{0, 2.5f, 1}, {0, 0, -1}});
    EXPECT_NEAR(h.u[0], 0.25f, 1e-6f);
    EXPECT_EQ(h.v[0], 0.5f);
    // Parallel, inside the plane, zero direction: misses. Behind the origin and beyond tfar: misses.
    EXPECT_EQ(closest(Ray{{-9, 0, 0}, {1, 0, 0}}).status[0], kMiss);
    EXPECT_EQ(closest(Ray{{-9, 0, 1}, {1, 0, 0}}).status[0], kMiss);
    EXPECT_EQ(closest(Ray{{0, 0, 1}, {0, 0, 0}}).status[0], kMiss);
    EXPECT_EQ(closest(Ray{{0, 0, 1}, {0, 0, 1}}).status[0], kMiss);
    EXPECT_EQ(closest(Ray{{0, 0, 1}, {0, 0, -1}, 0, 0.5f}).status[0], kMiss);
    // The segment is closed: ending exactly on the disk, and starting on it, are hits at t = tfar / 0.
    EXPECT_EQ(closest(Ray{{0, 0, 1}, {0, 0, -1}, 0, 1}).status[0], kHit);
    h = closest(Ray{{1, 1, 0}, {0, 1, 1}});
    EXPECT_EQ(h.status[0], kHit);
    EXPECT_EQ(h.t[0], 0.0f);
    // Invalid rays and degenerate disks.
    EXPECT_EQ(closest(Ray{{kNaN, 0, 1}, {0, 0, -1}}).status[0], kInvalid);
    for (const Disk& bad : {Disk{{0, 0, 0}, {0, 0, 0}, 1}, Disk{{0, 0, 0}, {0, 0, 1}, 0}, Disk{{0, 0, 0}, {0, 0, 1}, -1},
                            Disk{{kNaN, 0, 0}, {0, 0, 1}, 1}, Disk{{0, 0, 0}, {0, kNaN, 1}, 1}}) {
      EXPECT_TRUE(is_degenerate(bad));
      const TraceResult res = trace(name, scene_of(bad), one(Ray{{0, 0, 1}, {0, 0, -1}}), Query::kClosest, kAllFields);
      EXPECT_EQ(res.hits.status[0], kMiss) << io::describe(bad);
    }
  }
}

TEST(PlanarKernels, PlaneKnownAnswers) {
  const Plane p{{0, 2, 0}, 4};  // y = 2
  for (const char* name : kPlaneNames) {
    SCOPED_TRACE(name);
    const TraceResult res = trace(name, scene_of(p), one(Ray{{1, -2, 3}, {0, 2, 0}}), Query::kClosest, kAllFields);
    const HitBuffer& h = res.hits;
    EXPECT_EQ(h.status[0], kHit);
    EXPECT_EQ(h.t[0], 2.0f);
    EXPECT_EQ(glm::vec3(h.ng[0][0], h.ng[1][0], h.ng[2][0]), glm::vec3(0, 1, 0));
    // (u, v) = (p·b1, p·b2), the frame of +y: b1 = (1, −0, −0), b2 = (0, −1·(−1)… ) — read back
    // from the kernel's own frame and checked against the hit point (1, 2, 3).
    PlanarK<1> k = broadcast_plane<1>(p);
    EXPECT_FLOAT_EQ(h.u[0], 1.0f * k.b1[0] + 2.0f * k.b1[1] + 3.0f * k.b1[2]);
    EXPECT_FLOAT_EQ(h.v[0], 1.0f * k.b2[0] + 2.0f * k.b2[1] + 3.0f * k.b2[2]);
    EXPECT_EQ(trace(name, scene_of(p), one(Ray{{0, 2, 0}, {1, 0, 0}}), Query::kAny, 0).hits.status[0], kMiss);
    EXPECT_EQ(trace(name, scene_of(p), one(Ray{{0, 2, 0}, {0, 1, 0}}), Query::kAny, 0).hits.status[0], kHit);
    EXPECT_EQ(trace(name, scene_of(Plane{{0, 0, 0}, 1}), one(Ray{{0, 2, 0}, {0, 1, 0}}), Query::kAny, 0).hits.status[0],
              kMiss);
  }
}

TEST(PlanarKernels, ScalarEntryPointsMatchTheTrace) {
  const Ray r{{0.5f, -1.25f, 3}, {0.125f, 0.5f, -1}};
  const PlanarHit a = intersect_disk<DiskStable>(r, kDisk);
  const TraceResult res = trace("disk.stable", scene_of(kDisk), one(r), Query::kClosest, kAllFields);
  ASSERT_TRUE(a.hit);
  EXPECT_EQ(std::bit_cast<std::uint32_t>(a.t), std::bit_cast<std::uint32_t>(res.hits.t[0]));
  EXPECT_EQ(std::bit_cast<std::uint32_t>(a.u), std::bit_cast<std::uint32_t>(res.hits.u[0]));
  const Plane p{{1, 2, 3}, 0.5f};
  const PlanarHit b = intersect_plane<PlaneFast>(r, p);
  const TraceResult rp = trace("plane.fast", scene_of(p), one(r), Query::kClosest, kAllFields);
  EXPECT_EQ(b.hit, rp.hits.status[0] == kHit);
  EXPECT_EQ(std::bit_cast<std::uint32_t>(b.t), std::bit_cast<std::uint32_t>(rp.hits.t[0]));
}

TEST(PlanarKernels, IdenticalBitsAtEveryIsaAndQuery) {
  // Each kernel on its own: a failure of one does not stop the others.
  const testing::IsaCheck check{.blocks = 6, .rays = 200, .records = false, .status_names_prim = false};
  for (const char* k : kDiskNames) testing::expect_identical_bits_at_every_isa({&k, 1}, kSeed, check, gen::disk_for, gen::disk_ray);
  for (const char* k : kPlaneNames) testing::expect_identical_bits_at_every_isa({&k, 1}, kSeed, check, gen::plane_for, gen::plane_ray);
}

// Condition numbers of the stable variants' dot products, exactly (reference.h's rationals).
struct Conditioning {
  double num = 0.0, den = 0.0;
};
Conditioning conditioning(const Ray& r, const glm::vec3& n, const glm::vec3* c, float offset) {
  mpq_class num = c ? mpq_class(0) : ref::exact(offset), snum = c ? mpq_class(0) : abs(ref::exact(offset));
  mpq_class den = 0, sden = 0;
  for (int i = 0; i < 3; ++i) {
    const mpq_class term = c ? mpq_class(ref::exact(n[i]) * (ref::exact((*c)[i]) - ref::exact(r.org[i])))
                             : mpq_class(-ref::exact(n[i]) * ref::exact(r.org[i]));
    num += term;
    snum += abs(term);
    const mpq_class dterm = ref::exact(n[i]) * ref::exact(canonical_dir(r.dir[i]));
    den += dterm;
    sden += abs(dterm);
  }
  Conditioning k;
  k.num = sgn(num) == 0 ? HUGE_VAL : mpq_class(snum / abs(num)).get_d();
  k.den = sgn(den) == 0 ? HUGE_VAL : mpq_class(sden / abs(den)).get_d();
  return k;
}

// The stable variants' bound (planar_stable.h): within 1 ulp of the exact t when both condition
// numbers are ≤ 2^24, and the hit decision agrees with the reference away from the rim and the
// segment's ends. The fast variants' errors on the same cases are printed for docs/quadric.md.
template <class P, class Gen, class RayGen, class Ref>
void stable_bound(const char* stable, const char* fast, Gen prim_for, RayGen ray_for, Ref exact) {
  std::int64_t worst_stable = 0, worst_fast = 0;
  std::size_t checked = 0;
  for (gen::Dist d : {gen::Dist::kUniform, gen::Dist::kTargeted, gen::Dist::kFar, gen::Dist::kScale, gen::Dist::kGrazing}) {
    for (std::uint64_t block = 0; block < 8; ++block) {
      const P prim = prim_for(d, kSeed, block);
      RayBatch rays(128);
      for (std::size_t i = 0; i < 128; ++i) rays.set(i, ray_for(d, kSeed, block * gen::kRaysPerPrimitive + i, prim));
      const TraceResult s = trace(stable, scene_of(prim), rays, Query::kClosest, kFieldT);
      const TraceResult f = trace(fast, scene_of(prim), rays, Query::kClosest, kFieldT);
      for (std::size_t i = 0; i < 128; ++i) {
        const Ray r = rays.get(i);
        const ref::ExactPlanarHit e = exact(r, prim);
        if (e.status != kHit || s.hits.status[i] != kHit) continue;
        Conditioning k;
        if constexpr (std::is_same_v<P, Disk>) k = conditioning(r, prim.normal, &prim.center, 0.0f);
        else k = conditioning(r, prim.normal, nullptr, prim.offset);
        if (!(k.num <= 0x1p24 && k.den <= 0x1p24) || std::fabs(e.t) < 0x1p-100f) continue;
        ++checked;
        const std::int64_t ds = std::abs(ref::ulp_diff(s.hits.t[i], e.t));
        worst_stable = std::max(worst_stable, ds);
        ASSERT_LE(ds, 1) << stable << " " << gen::dist_name(d) << " seed " << kSeed << ": " << io::describe(r) << " vs "
                         << io::describe(prim) << " t " << s.hits.t[i] << " exact " << e.t;
        if (f.hits.status[i] == kHit) worst_fast = std::max(worst_fast, std::abs(ref::ulp_diff(f.hits.t[i], e.t)));
      }
    }
  }
  EXPECT_GT(checked, 500u);
  std::printf("%s: %zu well-conditioned hits, worst %lld ulp; %s on the same: worst %lld ulp\n", stable, checked,
              static_cast<long long>(worst_stable), fast, static_cast<long long>(worst_fast));
}

TEST(PlanarKernels, StableWithinOneUlpOfTheExactReference) {
  stable_bound<Disk>("disk.stable", "disk.fast", gen::disk_for, gen::disk_ray,
                     [](const Ray& r, const Disk& d) { return ref::disk(r, d); });
  stable_bound<Plane>("plane.stable", "plane.fast", gen::plane_for, gen::plane_ray,
                      [](const Ray& r, const Plane& p) { return ref::plane(r, p); });
}

TEST(PlanarKernels, FarOriginStableKeepsTheRoot) {
  // An origin 2^24 away along the normal of an offset plane: float's n·o loses the offset, double keeps it.
  const Plane p{{0, 0, 1}, 0.1f};
  const Ray r{{0.3f, 0.7f, 0x1p24f}, {0x1p-3f, 0, -1}};
  const PlanarHit s = intersect_plane<PlaneStable>(r, p);
  const ref::ExactPlanarHit e = ref::plane(r, p);
  ASSERT_TRUE(s.hit);
  ASSERT_EQ(e.status, kHit);
  EXPECT_LE(std::llabs(ref::ulp_diff(s.t, e.t)), 1);
}

TEST(PlanarReference, ExactDecisionsAndRounding) {
  // Rim exactly, one ulp outside, parallel, in the plane.
  ref::ExactPlanarHit h = ref::disk(Ray{{3, 4, 1}, {0, 0, -1}}, kDisk);
  EXPECT_EQ(h.status, kHit);
  EXPECT_TRUE(h.on_rim);
  EXPECT_EQ(h.t, 1.0f);
  EXPECT_EQ(h.ng, glm::vec3(0, 0, 1));
  EXPECT_EQ(ref::disk(Ray{{3, std::nextafter(4.0f, 5.0f), 1}, {0, 0, -1}}, kDisk).status, kMiss);
  EXPECT_TRUE(ref::disk(Ray{{-9, 0, 0}, {1, 0, 0}}, kDisk).parallel);
  EXPECT_EQ(ref::disk(Ray{{kNaN, 0, 0}, {1, 0, 0}}, kDisk).status, kInvalid);
  // t = 1/3 rounds once; the unit normal (1, 2, 2)/3 is rational and rounded exactly; (1, 1, 0)/√2 via MPFR.
  h = ref::plane(Ray{{0, 0, 0}, {3, 0, 0}}, Plane{{1, 2, 2}, 1});
  EXPECT_EQ(h.t, 0x1.555556p-2f);
  EXPECT_EQ(h.ng, glm::vec3(1.0f / 3.0f, 2.0f / 3.0f, 2.0f / 3.0f));
  const glm::vec3 n = ref::unit_normal(glm::vec3(1, 1, 0));
  EXPECT_EQ(n.x, static_cast<float>(std::sqrt(0.5)));
  EXPECT_EQ(n.z, 0.0f);
  // Subnormal direction components read as zeros: parallel.
  EXPECT_TRUE(ref::plane(Ray{{0, 0, 1}, {1, 0, 0x1p-140f}}, Plane{{0, 0, 1}, 0}).parallel);
}

TEST(PlanarRaygen, ReproducibleAndCoversTheCases) {
  std::size_t rim = 0, parallel = 0, on_surface = 0, degenerate = 0, invalid = 0;
  for (gen::Dist d : gen::kAllDists) {
    for (std::uint64_t b = 0; b < 16; ++b) {
      const Disk dk = gen::disk_for(d, kSeed, b);
      const Disk again = gen::disk_for(d, kSeed, b);
      ASSERT_EQ(io::describe(dk), io::describe(again));
      degenerate += is_degenerate(dk);
      for (std::uint64_t k = 0; k < 16; ++k) {
        const std::uint64_t i = b * gen::kRaysPerPrimitive + k;
        const Ray r = gen::disk_ray(d, kSeed, i, dk);
        ASSERT_EQ(io::describe(r), io::describe(gen::disk_ray(d, kSeed, i, dk)));
        if (d == gen::Dist::kInvalid) {
          invalid += !is_valid(r);
          continue;
        }
        const ref::ExactPlanarHit e = ref::disk(r, dk);
        rim += e.on_rim;
        parallel += e.parallel && !(r.dir.x == 0 && r.dir.y == 0 && r.dir.z == 0);
        on_surface += e.status == kHit && e.t == 0.0f && r.tnear == 0.0f;
      }
      const Plane p = gen::plane_for(d, kSeed, b);
      ASSERT_EQ(io::describe(p), io::describe(gen::plane_for(d, kSeed, b)));
    }
  }
  EXPECT_EQ(invalid, 16u * 16u);
  EXPECT_GT(rim, 10u);
  EXPECT_GT(parallel, 5u);
  EXPECT_GT(on_surface, 10u);
  EXPECT_GT(degenerate, 5u);
  std::printf("disk cases: %zu exactly on the rim, %zu parallel, %zu starting on the surface, %zu degenerate disks\n", rim,
              parallel, on_surface, degenerate);
}

TEST(PlanarScene, JsonRoundTripAndErrors) {
  const std::string text = R"({"primitives": [
      {"type": "disk", "center": [1, 2, 3], "normal": [0, 0, "-0x1p-3"], "radius": 0.5},
      {"type": "plane", "normal": [0, 1, 0], "offset": -0.0},
      {"type": "disk", "center": [0, 0, 0], "normal": [1, 1, 1], "radius": 0}]})";
  const Scene s = io::parse_scene_json(text, "scene.json");
  ASSERT_EQ(s.disks.size(), 2u);
  ASSERT_EQ(s.planes.size(), 1u);
  EXPECT_EQ(s.planes.ids, std::vector<std::int32_t>{1});
  EXPECT_EQ(s.disks.items[0].normal.z, -0.125f);
  EXPECT_TRUE(std::signbit(s.planes.items[0].offset));
  EXPECT_TRUE(is_degenerate(s.disks.items[1]));  // radius 0: accepted, missed by every ray
  for (io::FloatFormat f : {io::FloatFormat::kShortest, io::FloatFormat::kHex}) {
    const Scene back = io::parse_scene_json(io::format_scene_json(s, f), "back.json");
    EXPECT_EQ(io::format_scene_json(back, io::FloatFormat::kHex), io::format_scene_json(s, io::FloatFormat::kHex));
    EXPECT_EQ(back.disks.ids, s.disks.ids);
  }
  EXPECT_EQ(json_error(R"({"primitives": [{"type": "disk", "center": [0, 0, 0], "normal": [0, 0, 0], "radius": 1}]})"),
            "s.json: primitives[0].normal: the normal is the zero vector");
  EXPECT_EQ(json_error(R"({"primitives": [{"type": "disk", "center": [0, 0, 0], "normal": [0, 0, 1], "radius": -1}]})"),
            "s.json: primitives[0].radius: negative radius");
  EXPECT_EQ(json_error(R"({"primitives": [{"type": "plane", "normal": [0, 0, 1]}]})"),
            "s.json: primitives[0].offset: missing field");
  const std::string nan = json_error(R"({"primitives": [{"type": "plane", "normal": [0, "nan", 1], "offset": 0}]})");
  EXPECT_EQ(nan.rfind("s.json: primitives[0].normal[1]: ", 0), 0u) << nan;
  const std::string size = json_error(R"({"primitives": [{"type": "disk", "center": [0, 0], "normal": [0, 0, 1], "radius": 1}]})");
  EXPECT_EQ(size.rfind("s.json: primitives[0].center: ", 0), 0u) << size;
  const std::string key = json_error(R"({"primitives": [{"type": "plane", "normal": [0, 0, 1], "offset": 0, "caps": true}]})");
  EXPECT_EQ(key.rfind("s.json: primitives[0].caps: unknown key for plane", 0), 0u) << key;
  EXPECT_EQ(io::describe(Plane{{0, 0, 1}, 0.5f}), "plane normal=(0x0p+0,0x0p+0,0x1p+0) offset=0x1p-1");
}

TEST(PlanarScene, MixedSceneEveryQueryAndIsa) {
  // Along +z from z = −10: box [−6, −5] (t 4 … 5), disk at z = −2 (t 8), sphere r 1 at 0 (t 9, 11),
  // triangle at z = 3 (t 13), plane z = 6 (t 16).
  Scene s;
  s.add(Box{{-1, -1, -6}, {1, 1, -5}});
  s.add(Disk{{0, 0, -2}, {0, 0, 1}, 1});
  s.add(Sphere{{0, 0, 0}, 1});
  s.add(Triangle{{-2, -2, 3}, {2, -2, 3}, {0, 2, 3}});
  s.add(Plane{{0, 0, -1}, -6});
  RayBatch rays(3);
  rays.set(0, Ray{{0, 0, -10}, {0, 0, 1}});
  rays.set(1, Ray{{0, 0, -10}, {0, 0, 1}, 6, 8.5f});  // only the disk
  rays.set(2, Ray{{0, 0, 20}, {0, 0, 1}});            // nothing ahead
  for (Isa isa : kAllIsas) {
    if (!isa_supported(isa)) continue;
    for (const char* dk : kDiskNames)
      for (const char* pk : kPlaneNames) {
        const Variant* chosen[] = {&variant(dk), &variant(pk)};
        TraceResult c, a, n, any;
        trace_scene(s, rays, {Query::kClosest, kAllFields}, isa, chosen, c);
        trace_scene(s, rays, {Query::kAll, kAllFields}, isa, chosen, a);
        trace_scene(s, rays, {Query::kCount, 0}, isa, chosen, n);
        trace_scene(s, rays, {Query::kAny, 0}, isa, chosen, any);
        EXPECT_EQ(c.hits.t[0], 4.0f);
        EXPECT_EQ(c.hits.id[1], 1);
        EXPECT_EQ(c.hits.t[1], 8.0f);
        EXPECT_EQ(c.hits.status[2], kMiss);
        EXPECT_EQ(n.hits.count[0], 6);  // box, disk, two sphere roots, triangle, plane
        EXPECT_EQ(n.hits.count[1], 1);
        EXPECT_EQ(any.hits.status[1], kHit);
        std::vector<std::pair<float, std::int32_t>> got;
        for (const HitRecord& h : a.all)
          if (h.ray == 0) got.push_back({h.t, h.id});
        const std::vector<std::pair<float, std::int32_t>> want = {{4, 0}, {8, 1}, {9, 2}, {11, 2}, {13, 3}, {16, 4}};
        EXPECT_EQ(got, want) << isa_name(isa) << " " << dk << " " << pk;
      }
  }
}

TEST(PlanarEmbree, EveryEntryPointMatchesTheLibrary) {
  Scene s;
  s.add(Disk{{0, 0, -2}, {0, 0, 3}, 1});
  s.add(Plane{{0, 0, -1}, -6});
  s.add(Disk{{0, 0, 2}, {1, 0, 1}, 0.5f});
  const std::size_t n = 37;
  RayBatch rays(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float x = -0.4f + 0.025f * static_cast<float>(i);
    rays.set(i, Ray{{x, 0.125f, -10}, {0, 0, 1}});
  }
  rays.set(n - 1, Ray{{0, 0, -10}, {0, 0, 1}, -30, 7});  // tnear < 0: split into two Embree rays
  const Variant* lib[] = {&variant("disk.stable"), &variant("plane.stable")};
  TraceResult want;
  trace_scene(s, rays, {Query::kAll, kFieldT | kFieldId}, Isa::kScalar, lib, want);
  embree::Device device("threads=1,verbose=0");
  const embree::EmbreeScene es(device, s, embree::reference_callbacks());
  EXPECT_TRUE(es.is_native(PrimitiveType::kDisk));
  EXPECT_FALSE(es.is_native(PrimitiveType::kPlane));
  EXPECT_TRUE(es.unrepresentable().empty());
  for (embree::EntryPoint ep : embree::kAllEntryPoints) {
    TraceResult got;
    embree::TraceStats stats;
    embree::trace(es, rays, {Query::kAll, kFieldT | kFieldId | kFieldNormal}, ep, got, &stats);
    ASSERT_EQ(got.all.size(), want.all.size()) << embree::entry_point_name(ep);
    for (std::size_t k = 0; k < got.all.size(); ++k) {
      EXPECT_EQ(got.all[k].ray, want.all[k].ray) << embree::entry_point_name(ep);
      EXPECT_EQ(got.all[k].id, want.all[k].id) << embree::entry_point_name(ep);
      EXPECT_EQ(got.all[k].sub, 0);
      EXPECT_NEAR(got.all[k].t, want.all[k].t, 1e-5f * std::fabs(want.all[k].t)) << embree::entry_point_name(ep);
      EXPECT_NEAR(glm::length(got.all[k].ng), 1.0f, 1e-6f);
    }
    // The plane's user-geometry callback really sees packets of the entry point's width.
    if (ep == embree::EntryPoint::k4) EXPECT_GT(stats.calls_by_width[4], 0u);
    if (ep == embree::EntryPoint::k8) EXPECT_GT(stats.calls_by_width[8], 0u);
    if (ep == embree::EntryPoint::k16) EXPECT_GT(stats.calls_by_width[16], 0u);
    if (ep == embree::EntryPoint::k1) EXPECT_GT(stats.calls_by_width[1], 0u);
    TraceResult c;
    embree::trace(es, rays, {Query::kClosest, kFieldT | kFieldId}, ep, c);
    for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(c.hits.status[i], want.hits.status[i]) << i;
    // rtcOccluded* through the same entry point.
    TraceResult any;
    embree::trace(es, rays, {Query::kAny, 0}, ep, any);
    for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(any.hits.status[i], want.hits.status[i]) << i;
  }
  // A plane whose axis-aligned position is beyond Embree's range is listed.
  Scene far;
  far.add(Plane{{0, 0, 1}, 1e19f});
  const embree::EmbreeScene ef(device, far, embree::reference_callbacks());
  ASSERT_EQ(ef.unrepresentable().size(), 1u);
  EXPECT_EQ(ef.unrepresentable()[0].type, PrimitiveType::kPlane);
}


// What Embree's oriented disc does near its own surface (docs/embree.md, "Disks and planes"). Its
// build (embree-config.cmake) sets EMBREE_DISC_POINT_SELF_INTERSECTION_AVOIDANCE and a curve
// self-intersection factor of 2; measured through the oracle at rtcIntersect1, an oriented disc is
// nevertheless hit from either side at any distance, an origin on the disc included (t = 0), as the
// library's disk is.
TEST(PlanarEmbree, DiscSelfIntersectionAvoidanceMeasured) {
  embree::Device device("threads=1,verbose=0");
  const float ks[] = {0.0f, 0.25f, 1.0f, 1.9f, 2.1f, 3.0f, 8.0f};
  std::string line;
  for (float side : {1.0f, -1.0f}) {
    for (float k : ks) {
      Scene s;
      s.add(Disk{{0, 0, 0}, {0, 0, 1}, 1});
      RayBatch rays(1);
      rays.set(0, Ray{{0.25f, 0, side * k}, {0, 0, -side}});
      const embree::EmbreeScene es(device, s, embree::reference_callbacks());
      TraceResult got;
      embree::trace(es, rays, {Query::kAny, 0}, embree::EntryPoint::k1, got);
      const bool hit = got.hits.status[0] == kHit;
      line += (side > 0 ? " +" : " -") + std::to_string(k).substr(0, 4) + (hit ? ":hit" : ":miss");
      // The library hits in every case (t = k ≥ 0), and so does Embree.
      EXPECT_TRUE(hit) << "k " << k << " side " << side;
    }
  }
  std::printf("Embree oriented disc, r = 1, origin k radii away along the normal:%s\n", line.c_str());
}

// Embree's oriented-disc test against the exact reference on every disk distribution: they agree
// wherever the case is clearly away from the rim (|ρ²/r² − 1| ≥ 2^-8 at the exact root), from the
// segment's ends and from grazing incidence (|n̂·d̂| ≥ 2^-8), with origins within 64 radii. The counts
// of boundary disagreements and the worst t error on agreeing hits are printed (docs/embree.md). As
// Embree computes in float, centres more than 2^12 radii from the world origin and normals shorter
// than 2^-30 do not count as clear cases.
TEST(PlanarEmbree, DiscsAgreeWithTheExactReferenceAwayFromBoundaries) {
  embree::Device device("threads=1,verbose=0");
  for (gen::Dist d : gen::kAllDists) {
    int compared = 0, disagree = 0;
    std::int64_t worst_ulp = 0;
    for (std::uint64_t p = 0; p < 16; ++p) {
      const Disk dk = gen::disk_for(d, kSeed, p);
      const Scene scene = scene_of(dk);
      const embree::EmbreeScene es(device, scene, embree::reference_callbacks());
      if (!es.unrepresentable().empty()) continue;
      const std::size_t n = 128;
      RayBatch rays(n);
      for (std::size_t k = 0; k < n; ++k) rays.set(k, gen::disk_ray(d, kSeed, p * gen::kRaysPerPrimitive + k, dk));
      TraceResult got;
      embree::trace(es, rays, {Query::kClosest, kFieldT | kFieldId}, embree::kAllEntryPoints[p % 5], got);
      for (std::size_t i = 0; i < n; ++i) {
        const Ray r = rays.get(i);
        const ref::ExactPlanarHit x = ref::disk(r, dk);
        if (x.status == kInvalid) {
          EXPECT_EQ(got.hits.status[i], kInvalid);
          continue;
        }
        bool large = false;
        for (int a = 0; a < 3; ++a) large |= !(std::fabs(r.org[a]) <= 1.844e18f && std::fabs(r.dir[a]) <= 1.844e18f);
        if (large || is_degenerate(dk)) continue;
        ++compared;
        double dist = 0, rho2 = 0, dd = 0, nn = 0, nd = 0;
        for (int a = 0; a < 3; ++a) {
          dist = std::max(dist, std::fabs(static_cast<double>(r.org[a]) - dk.center[a]));
          const double w = r.org[a] + static_cast<double>(x.t_line) * canonical_dir(r.dir[a]) - dk.center[a];
          rho2 += w * w;
          dd += static_cast<double>(canonical_dir(r.dir[a])) * canonical_dir(r.dir[a]);
          nn += static_cast<double>(dk.normal[a]) * dk.normal[a];
          nd += static_cast<double>(dk.normal[a]) * canonical_dir(r.dir[a]);
        }
        const double rr = static_cast<double>(dk.radius) * dk.radius;
        double cmax = 0;
        for (int a = 0; a < 3; ++a) cmax = std::max(cmax, std::fabs(static_cast<double>(dk.center[a])));
        // Embree works in float: c − o and c − o − t·d keep 12 bits of the radius only when the
        // centre is within 2^12 radii of the world origin; normals of tiny length underflow.
        const bool benign = cmax < 0x1p12 * dk.radius && nn > 0x1p-60 && !x.parallel && std::fabs(rho2 / rr - 1.0) >= 0x1p-8 && dist < 64.0 * dk.radius &&
                            dk.radius > 0x1p-60f && dk.radius < 0x1p60f && r.tnear == 0.0f && r.tfar == kMaxFloat &&
                            x.t_line * std::sqrt(dd) > 0x1p-8 * dk.radius && std::fabs(nd) >= 0x1p-8 * std::sqrt(nn * dd);
        const bool eh = got.hits.status[i] == kHit, rh = x.status == kHit;
        if (eh != rh) {
          ++disagree;
          EXPECT_FALSE(benign) << gen::dist_name(d) << " seed " << kSeed << " disk " << p << " ray " << i << ": Embree "
                               << (eh ? "hit" : "missed") << ": " << io::describe(r) << " vs " << io::describe(dk);
        } else if (eh && benign) {
          worst_ulp = std::max(worst_ulp, std::abs(ref::ulp_diff(got.hits.t[i], x.t)));
        }
      }
    }
    std::printf("%-10s compared %4d, status differs %3d (all at boundaries), worst benign t error %lld ulp\n",
                std::string(gen::dist_name(d)).c_str(), compared, disagree, static_cast<long long>(worst_ulp));
  }
}

}  // namespace
}  // namespace isect
