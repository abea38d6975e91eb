// Tests of the Embree oracle (embree_ref/): hand-built scenes with answers derived by hand, every
// Embree entry point against every other and against brute force over the exact reference
// (isect::ref on every primitive), grid cells, OBBs, unrepresentable primitives, invalid rays, rays
// with tnear < 0, and FTZ/DAZ. Randomized tests use a local generator with a fixed seed and print
// the seed and the failing ray as hex floats.
#include "isect/embree/oracle.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <string>
#include <tuple>
#include <vector>

#include "isect/reference.h"

namespace isect {
namespace {

using embree::EntryPoint;
using embree::kAllEntryPoints;

std::string describe(const Ray& r) {
  char buf[320];
  std::snprintf(buf, sizeof buf, "org (%a, %a, %a) dir (%a, %a, %a) tnear %a tfar %a", r.org.x, r.org.y, r.org.z,
                r.dir.x, r.dir.y, r.dir.z, r.tnear, r.tfar);
  return buf;
}

Ray make_ray(glm::vec3 o, glm::vec3 d, float tnear = 0.0f, float tfar = kMaxFloat) {
  Ray r;
  r.org = o;
  r.dir = d;
  r.tnear = tnear;
  r.tfar = tfar;
  return r;
}

RayBatch batch_of(const std::vector<Ray>& rays) {
  RayBatch b(rays.size());
  for (std::size_t i = 0; i < rays.size(); ++i) b.set(i, rays[i]);
  return b;
}

// One device for the whole file; one build thread keeps the shared machine usable.
embree::Device& device() {
  static embree::Device d("threads=1,verbose=0");
  return d;
}

TraceResult run(const embree::EmbreeScene& es, const RayBatch& rays, Query q, EntryPoint e,
                embree::TraceStats* stats = nullptr) {
  TraceResult out;
  embree::trace(es, rays, TraceRequest{q, kAllFields}, e, out, stats);
  return out;
}

// ---------------------------------------------------------------------------------------------
// A tiny counter-based generator (splitmix64), local to this file.

struct Rng {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  float uniform(float lo, float hi) {
    const float u = static_cast<float>(next() >> 40) * 0x1p-24f;  // [0, 1)
    return lo + (hi - lo) * u;
  }
  int below(int n) { return static_cast<int>(next() % static_cast<std::uint64_t>(n)); }
};

glm::vec3 uniform3(Rng& g, float lo, float hi) { return {g.uniform(lo, hi), g.uniform(lo, hi), g.uniform(lo, hi)}; }

// Boxes, OBBs (random rotations, some sheared) and two grids inside [-6, 6]^3.
Scene random_scene(std::uint64_t seed) {
  Rng g{seed};
  Scene s;
  for (int i = 0; i < 40; ++i) {
    const glm::vec3 c = uniform3(g, -6, 6), h = uniform3(g, 0.05f, 1.2f);
    Box b{c - h, c + h};
    if (i % 10 == 3) b.hi.y = b.lo.y;  // flat boxes are closed sets and can be hit
    s.add(b);
    if (i % 8 == 0) {
      Obb o;
      o.center = uniform3(g, -6, 6);
      o.half = uniform3(g, 0.1f, 1.0f);
      const float a = g.uniform(0, 6.2831853f), b2 = g.uniform(0, 6.2831853f);
      const glm::vec3 x{std::cos(a), std::sin(a), 0.0f};
      const glm::vec3 y{-std::sin(a) * std::cos(b2), std::cos(a) * std::cos(b2), std::sin(b2)};
      const glm::vec3 z = glm::cross(x, y);
      o.axes = glm::mat3(x, y, i % 16 == 0 ? z + 0.25f * x : z);  // some non-orthonormal axes
      s.add(o);
    }
  }
  s.add(Grid{{-5, -5, -5}, {-1, -2, -3}, {4, 3, 5}});
  s.add(Grid{{1.5f, 0.25f, -2}, {5.5f, 4, 2}, {3, 5, 2}});
  return s;
}

// Rays from a shell around the scene aimed into it; some with axis-parallel directions, zero
// direction components, tnear < 0, short segments, and the exact tfar of the default.
std::vector<Ray> random_rays(std::uint64_t seed, std::size_t n) {
  Rng g{seed};
  std::vector<Ray> rays(n);
  for (std::size_t i = 0; i < n; ++i) {
    Ray r;
    r.org = uniform3(g, -12, 12);
    r.dir = uniform3(g, -6, 6) - r.org;
    const int kind = g.below(10);
    if (kind == 0) r.dir[g.below(3)] = 0.0f;
    if (kind == 1) {
      r.dir = glm::vec3(0.0f);
      r.dir[g.below(3)] = g.below(2) ? 1.0f : -1.0f;
      r.org = uniform3(g, -6, 6);
    }
    if (kind == 2) r.org = uniform3(g, -6, 6);  // starts among the primitives
    r.tnear = kind == 3 ? g.uniform(-2, 0) : (kind == 4 ? g.uniform(0, 0.5f) : 0.0f);
    r.tfar = kind == 5 ? g.uniform(0.2f, 1.0f) : kMaxFloat;
    rays[i] = r;
  }
  return rays;
}

// ---------------------------------------------------------------------------------------------
// Brute force: the exact reference on every primitive of the scene.

std::vector<HitRecord> brute_force_hits(const Scene& s, const Ray& r, std::uint32_t ray_index) {
  std::vector<HitRecord> out;
  auto push = [&](const ref::ExactHit& h, std::int32_t id, std::int32_t sub) {
    if (h.status != kHit) return;
    out.push_back(HitRecord{ray_index, id, sub, h.t, h.t_exit, h.ng, h.u, h.v});
  };
  for (std::size_t i = 0; i < s.boxes.size(); ++i) push(ref::box(r, s.boxes.items[i]), s.boxes.ids[i], -1);
  for (std::size_t i = 0; i < s.obbs.size(); ++i) push(ref::obb(r, s.obbs.items[i]), s.obbs.ids[i], -1);
  for (std::size_t gi = 0; gi < s.grids.size(); ++gi) {
    const Grid& g = s.grids.items[gi];
    if (is_degenerate(g)) continue;
    for (int z = 0; z < g.cells.z; ++z)
      for (int y = 0; y < g.cells.y; ++y)
        for (int x = 0; x < g.cells.x; ++x) {
          const Box cell{{grid_boundary(g, 0, x), grid_boundary(g, 1, y), grid_boundary(g, 2, z)},
                         {grid_boundary(g, 0, x + 1), grid_boundary(g, 1, y + 1), grid_boundary(g, 2, z + 1)}};
          push(ref::box(r, cell), s.grids.ids[gi], x + g.cells.x * (y + g.cells.y * z));
        }
  }
  std::sort(out.begin(), out.end(), [](const HitRecord& a, const HitRecord& b) {
    return std::tie(a.t, a.id, a.sub) < std::tie(b.t, b.id, b.sub);
  });
  return out;
}

bool same_record(const HitRecord& a, const HitRecord& b) {
  return a.ray == b.ray && a.id == b.id && a.sub == b.sub && a.t == b.t && a.t_exit == b.t_exit && a.ng == b.ng &&
         a.u == b.u && a.v == b.v;
}

std::string describe(const HitRecord& h) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "id %d sub %d t %a t_exit %a ng (%a, %a, %a) uv (%a, %a)", h.id, h.sub, h.t,
                h.t_exit, h.ng.x, h.ng.y, h.ng.z, h.u, h.v);
  return buf;
}

/// Per ray, the hit list of an all-hits result.
std::vector<std::vector<HitRecord>> per_ray(const TraceResult& r, std::size_t n) {
  std::vector<std::vector<HitRecord>> out(n);
  for (const HitRecord& h : r.all) out[h.ray].push_back(h);
  return out;
}

/// First lane where two closest/any/count results differ, or -1.
long first_difference(const HitBuffer& a, const HitBuffer& b, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    if (a.status[i] != b.status[i]) return static_cast<long>(i);
    if (!a.t.empty() && (a.t[i] != b.t[i] || a.t_exit[i] != b.t_exit[i])) return static_cast<long>(i);
    if (!a.id.empty() && (a.id[i] != b.id[i] || a.sub[i] != b.sub[i])) return static_cast<long>(i);
    if (!a.ng[0].empty() && (a.ng[0][i] != b.ng[0][i] || a.ng[1][i] != b.ng[1][i] || a.ng[2][i] != b.ng[2][i]))
      return static_cast<long>(i);
    if (!a.u.empty() && (a.u[i] != b.u[i] || a.v[i] != b.v[i])) return static_cast<long>(i);
    if (!a.count.empty() && a.count[i] != b.count[i]) return static_cast<long>(i);
  }
  return -1;
}

// ---------------------------------------------------------------------------------------------
// Handles

TEST(EmbreeHandles, EmbreeErrorsBecomeExceptionsWithText) {
  // rtcNewGeometry rejects an unknown geometry type with RTC_ERROR_UNKNOWN "invalid geometry type".
  try {
    embree::Geometry bad(device(), static_cast<RTCGeometryType>(999));
    FAIL() << "an unknown geometry type did not throw";
  } catch (const embree::EmbreeError& e) {
    EXPECT_NE(e.code(), RTC_ERROR_NONE);
    const std::string what = e.what();
    EXPECT_NE(what.find("rtcNewGeometry: RTC_ERROR_"), std::string::npos) << what;
    EXPECT_NE(what.find("invalid geometry type"), std::string::npos) << what;
  }
  // The record is cleared by the throw: the next check passes.
  EXPECT_NO_THROW(device().check("after"));
}

TEST(EmbreeHandles, ErrorsOfRawCallsAreCaughtByCheck) {
  // The error callback sees errors of raw rtc* calls too; check() turns the pending one into an exception.
  embree::Geometry tri(device(), RTC_GEOMETRY_TYPE_TRIANGLE);
  rtcSetGeometryUserPrimitiveCount(tri.get(), 4);  // only user geometry has a primitive count
  EXPECT_THROW(tri.check("rtcSetGeometryUserPrimitiveCount"), embree::EmbreeError);
  EXPECT_THROW(embree::Geometry(device(), static_cast<RTCGeometryType>(999)), embree::EmbreeError);
}

TEST(EmbreeHandles, HandlesAreMoveOnly) {
  static_assert(!std::is_copy_constructible_v<embree::Device>);
  static_assert(!std::is_copy_constructible_v<embree::Scene>);
  static_assert(!std::is_copy_constructible_v<embree::Geometry>);
  embree::Scene a(device());
  const RTCScene handle = a.get();
  embree::Scene b(std::move(a));
  EXPECT_EQ(b.get(), handle);
  EXPECT_EQ(a.get(), nullptr);  // NOLINT(bugprone-use-after-move): the moved-from owner is empty
}

// ---------------------------------------------------------------------------------------------
// Hand-built scenes

// Boxes stacked along z on the column x, y ∈ [0, 1]; rays go up the column at x = y = 0.5.
Scene column_scene() {
  Scene s;
  s.add(Box{{0, 0, 5}, {1, 1, 6}});      // id 0
  s.add(Box{{0, 0, 2}, {1, 1, 3}});      // id 1: the first one a ray from z = 0 meets
  s.add(Box{{3, 3, 0}, {4, 4, 10}});     // id 2: off the column
  s.add(Box{{0, 0, 8}, {1, 1, 9}});      // id 3
  s.add(Box{{0, 0, 8}, {1, 1, 9}});      // id 4: a copy of 3, loses the tie on id
  s.add(Box{{0.5f, 0, 11}, {2, 1, 12}});  // id 5: its face x = 0.5 contains the column ray
  return s;
}

TEST(EmbreeOracle, HandBuiltColumnHasKnownClosestHits) {
  const Scene s = column_scene();
  const embree::EmbreeScene es(device(), s, embree::reference_callbacks());
  const glm::vec3 up{0, 0, 1};
  const std::vector<Ray> rays = {
      make_ray({0.5f, 0.5f, 0}, up),             // 0: box 1 at t = 2 through its bottom face
      make_ray({0.5f, 0.5f, 0}, up, 0, 1.5f),    // 1: segment ends before box 1: miss
      make_ray({0.5f, 0.5f, 0}, up, 0, 2.0f),    // 2: ends exactly on box 1's face: closed, hit at 2
      make_ray({0.5f, 0.5f, 2.5f}, up),          // 3: starts inside box 1: t = tnear = 0, no face
      make_ray({0.5f, 0.5f, 7}, up),             // 4: boxes 3 and 4 tie at t = 1: id 3
      make_ray({0.5f, 0.5f, 10}, up),            // 5: box 5 touched on its face at t = 1
      make_ray({0.5f, 0.5f, 7}, -up),            // 6: downwards: box 0's top face z = 6 at t = 1
      make_ray({0.5f, 0.5f, 20}, up),            // 7: above everything: miss
  };
  for (EntryPoint e : kAllEntryPoints) {
    SCOPED_TRACE(std::string("entry point ") + std::string(embree::entry_point_name(e)));
    const TraceResult r = run(es, batch_of(rays), Query::kClosest, e);
    const HitBuffer& h = r.hits;
    EXPECT_EQ(h.status[0], kHit);
    EXPECT_EQ(h.id[0], 1);
    EXPECT_EQ(h.sub[0], -1);
    EXPECT_EQ(h.t[0], 2.0f);
    EXPECT_EQ(h.t_exit[0], 3.0f);
    EXPECT_EQ(h.ng[2][0], -1.0f);
    EXPECT_EQ(h.u[0], 0.5f);  // entry point (0.5, 0.5, 2): u along x, v along y
    EXPECT_EQ(h.v[0], 0.5f);
    EXPECT_EQ(h.status[1], kMiss);
    EXPECT_EQ(h.id[1], -1);
    EXPECT_EQ(h.status[2], kHit);
    EXPECT_EQ(h.t[2], 2.0f);
    EXPECT_EQ(h.t_exit[2], 2.0f);
    EXPECT_EQ(h.status[3], kHit);
    EXPECT_EQ(h.id[3], 1);
    EXPECT_EQ(h.t[3], 0.0f);
    EXPECT_EQ(h.t_exit[3], 0.5f);
    EXPECT_EQ(h.ng[0][3], 0.0f);
    EXPECT_EQ(h.ng[1][3], 0.0f);
    EXPECT_EQ(h.ng[2][3], 0.0f);
    EXPECT_EQ(h.status[4], kHit);
    EXPECT_EQ(h.id[4], 3);
    EXPECT_EQ(h.t[4], 1.0f);
    EXPECT_EQ(h.status[5], kHit);
    EXPECT_EQ(h.id[5], 5);
    EXPECT_EQ(h.t[5], 1.0f);
    EXPECT_EQ(h.status[6], kHit);
    EXPECT_EQ(h.id[6], 0);
    EXPECT_EQ(h.t[6], 1.0f);
    EXPECT_EQ(h.ng[2][6], 1.0f);
    EXPECT_EQ(h.status[7], kMiss);

    const TraceResult any = run(es, batch_of(rays), Query::kAny, e);
    for (std::size_t i = 0; i < rays.size(); ++i) EXPECT_EQ(any.hits.status[i], h.status[i]) << "ray " << i;

    // From z = 0 upwards: boxes 1, 0, 3, 4 (3 and 4 tie on t, ordered by id), 5.
    const TraceResult all = run(es, batch_of({rays[0]}), Query::kAll, e);
    std::vector<std::int32_t> ids;
    for (const HitRecord& rec : all.all) ids.push_back(rec.id);
    EXPECT_EQ(ids, (std::vector<std::int32_t>{1, 0, 3, 4, 5}));
    const TraceResult count = run(es, batch_of(rays), Query::kCount, e);
    EXPECT_EQ(count.hits.count[0], 5);
    EXPECT_EQ(count.hits.count[1], 0);
    EXPECT_EQ(count.hits.count[4], 3);  // 3, 4 and 5
  }
}

TEST(EmbreeOracle, NegativeTnearCoversTheSegmentBehindTheOrigin) {
  // From z = 5.5 along +z, box 1 (z ∈ [2, 3]) is t ∈ [−3.5, −2.5] and box 0 (z ∈ [5, 6]) is
  // t ∈ [−0.5, 0.5]: only a segment reaching back past t = −0.5 sees anything behind the origin.
  const Scene s = column_scene();
  const embree::EmbreeScene es(device(), s, embree::reference_callbacks());
  const std::vector<Ray> rays = {
      make_ray({0.5f, 0.5f, 5.5f}, {0, 0, 1}, -4, 10),         // 0: straddles 0: box 1 at −3.5, bottom face
      make_ray({0.5f, 0.5f, 5.5f}, {0, 0, 1}, -4, -2.75f),     // 1: all behind the origin: box 1 at −3.5
      make_ray({0.5f, 0.5f, 5.5f}, {0, 0, 1}, -3.25f, -3.0f),  // 2: inside box 1 throughout: t = tnear
      make_ray({0.5f, 0.5f, 5.5f}, {0, 0, 1}, -2, -0.75f),     // 3: z ∈ [3.5, 4.75], between boxes: miss
      make_ray({0.5f, 0.5f, 5.5f}, {0, 0, 1}, -0.25f, 0.25f),  // 4: inside box 0: t = −0.25
  };
  for (EntryPoint e : kAllEntryPoints) {
    SCOPED_TRACE(std::string("entry point ") + std::string(embree::entry_point_name(e)));
    const TraceResult r = run(es, batch_of(rays), Query::kClosest, e);
    EXPECT_EQ(r.hits.status[0], kHit);
    EXPECT_EQ(r.hits.id[0], 1);
    EXPECT_EQ(r.hits.t[0], -3.5f);
    EXPECT_EQ(r.hits.t_exit[0], -2.5f);
    EXPECT_EQ(r.hits.ng[2][0], -1.0f);
    EXPECT_EQ(r.hits.status[1], kHit);
    EXPECT_EQ(r.hits.t[1], -3.5f);
    EXPECT_EQ(r.hits.status[2], kHit);
    EXPECT_EQ(r.hits.t[2], -3.25f);
    EXPECT_EQ(r.hits.ng[2][2], 0.0f);
    EXPECT_EQ(r.hits.status[3], kMiss);
    EXPECT_EQ(r.hits.status[4], kHit);
    EXPECT_EQ(r.hits.id[4], 0);
    EXPECT_EQ(r.hits.t[4], -0.25f);
    for (std::size_t i = 0; i < rays.size(); ++i) {
      const std::vector<HitRecord> bf = brute_force_hits(s, rays[i], static_cast<std::uint32_t>(i));
      EXPECT_EQ(r.hits.status[i], bf.empty() ? kMiss : kHit) << describe(rays[i]);
      if (!bf.empty()) {
        EXPECT_EQ(r.hits.id[i], bf[0].id) << describe(rays[i]);
        EXPECT_EQ(r.hits.t[i], bf[0].t) << describe(rays[i]);
      }
    }
    const TraceResult all = run(es, batch_of(rays), Query::kAll, e);
    const auto lists = per_ray(all, rays.size());
    for (std::size_t i = 0; i < rays.size(); ++i) {
      const std::vector<HitRecord> bf = brute_force_hits(s, rays[i], static_cast<std::uint32_t>(i));
      ASSERT_EQ(lists[i].size(), bf.size()) << describe(rays[i]);
      for (std::size_t k = 0; k < bf.size(); ++k) EXPECT_TRUE(same_record(lists[i][k], bf[k])) << describe(bf[k]);
    }
    const TraceResult any = run(es, batch_of(rays), Query::kAny, e);
    for (std::size_t i = 0; i < rays.size(); ++i) EXPECT_EQ(any.hits.status[i], r.hits.status[i]);
  }
}

}  // namespace
}  // namespace isect
