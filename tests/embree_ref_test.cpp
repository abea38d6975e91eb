// Tests of the Embree oracle (embree_ref/): hand-built scenes with answers derived by hand, every
// Embree entry point against every other and against brute force over the exact reference
// (isect::ref on every primitive), grid cells, OBBs, unrepresentable primitives, invalid rays, rays
// with tnear < 0, and FTZ/DAZ. Randomized tests use a local generator with a fixed seed and print
// the seed and the failing ray as hex floats.
#include "isect/embree/oracle.h"

#include <gtest/gtest.h>

#include "isect/io/describe.h"

#include <algorithm>
#include <limits>
#include <xmmintrin.h>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <string>
#include <tuple>
#include <vector>

#include "isect/reference.h"

namespace isect {
namespace {

using io::describe;

using embree::EntryPoint;
using embree::kAllEntryPoints;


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
    if (!a.t.empty() && (a.t[i] != b.t[i] || a.exit(i) != b.exit(i) || a.t_exit.size() != b.t_exit.size()))
      return static_cast<long>(i);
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

// Between RTC_GEOMETRY_TYPE_ORIENTED_DISC_POINT (52) and RTC_GEOMETRY_TYPE_USER (120): no type.
constexpr auto kUnknownGeometryType = static_cast<RTCGeometryType>(100);

TEST(EmbreeHandles, EmbreeErrorsBecomeExceptionsWithText) {
  // rtcNewGeometry rejects an unknown geometry type with RTC_ERROR_UNKNOWN "invalid geometry type".
  // kUnknownGeometryType is inside the enum's range of values (a cast of a value outside it is
  // undefined behaviour) but names no geometry type.
  try {
    embree::Geometry bad(device(), kUnknownGeometryType);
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
  EXPECT_THROW(embree::Geometry(device(), kUnknownGeometryType), embree::EmbreeError);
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

// Frozen: without padded bounds Embree (robust or not, every entry point) skipped the box for a ray
// lying in its face plane x = 1 with dir.x = 0, and the packet paths (8, 1M) skipped it for a
// segment ending exactly on its entry face. Box 0 is the unit box; the others only make a BVH.
TEST(EmbreeOracle, FrozenCullingCasesAreHit) {
  Scene s;
  s.add(Box{{0, 0, 0}, {1, 1, 1}});
  for (int i = 1; i < 40; ++i) s.add(Box{glm::vec3(10.0f * i), glm::vec3(10.0f * i + 1)});
  const std::vector<Ray> rays = {
      make_ray({0x1p-1f, 0x1p-1f, -0x1p+1f}, {0, 0, 1}, 0, 0x1p+1f),  // ends on the entry face, t = 2
      make_ray({0x1p+0f, 0x1p-1f, -0x1p+1f}, {0, 0, 1}),               // in the face plane x = 1
      make_ray({0x1p+0f, 0x1p+0f, -0x1p+1f}, {0, 0, 1}),               // along the edge x = y = 1
      make_ray({0x1p-1f, 0x1p-1f, 0x1p+0f}, {0, 0, 1}, 0, 0),          // a point on the top face
      make_ray({0x1p+0f, 0x1p+0f, 0x1p+0f}, {1, 1, 1}),                // leaves from the corner
  };
  for (bool robust : {true, false}) {
    const embree::EmbreeScene es(device(), s, embree::reference_callbacks(), embree::BuildOptions{robust});
    for (EntryPoint e : kAllEntryPoints) {
      const TraceResult r = run(es, batch_of(rays), Query::kClosest, e);
      for (std::size_t i = 0; i < rays.size(); ++i) {
        EXPECT_EQ(r.hits.status[i], kHit) << "robust " << robust << " entry " << embree::entry_point_name(e) << " "
                                          << describe(rays[i]);
        EXPECT_EQ(r.hits.id[i], 0);
      }
    }
  }
}

// embree::node_tests_keep against Embree: rays built to pass exactly through a point of a box's
// edge or of a box that is a segment (zero extent on two axes: FuzzRegression.
// EmbreeFastNodeTestKeepsASegmentBox), from origins 2^-6 … 2^14 times the box's scale away, with
// tnear < 0 for half of them. The exact reference confirms each hit; wherever node_tests_keep holds,
// every entry point must find the box. Neighbouring boxes make Embree test BVH nodes.
TEST(EmbreeOracle, NodeTestsKeepWhatTheirPredicateSays) {
  constexpr std::uint64_t kSeed = 0x5eed00a1;
  constexpr int kScenes = 400, kRaysPerScene = 64;
  Rng g{kSeed};
  std::size_t kept = 0, rays_total = 0, misses_not_kept = 0;
  for (int sc = 0; sc < kScenes; ++sc) {
    const int e = g.below(41) - 20;  // the box's scale 2^e
    const float scale = std::ldexp(1.0f, e);
    auto coarse = [&](int n) { return std::ldexp(static_cast<float>(g.below(2 * n + 1) - n), e - 3); };  // k·2^(e-3)
    const int axis = g.below(3), b = (axis + 1) % 3, c = (axis + 2) % 3;
    const bool segment = sc % 2 == 0;
    Box target;
    target.lo[axis] = coarse(8) - scale;
    target.hi[axis] = target.lo[axis] + 2 * scale;
    for (int o : {b, c}) {
      target.lo[o] = coarse(8);
      target.hi[o] = segment ? target.lo[o] : target.lo[o] + scale;
    }
    Scene s;
    s.add(target);
    s.add(Box{{0, 0, 0}, {0, 0, 0}});
    for (int i = 0; i < 6; ++i) {
      const glm::vec3 lo{coarse(16), coarse(16), coarse(16)};
      s.add(Box{lo, lo + glm::vec3(scale * 0.5f)});
    }
    const embree::EmbreeScene es(device(), s, embree::reference_callbacks());
    std::vector<Ray> rays;
    std::vector<bool> keep;
    while (static_cast<int>(rays.size()) < kRaysPerScene) {
      // p on the edge (hi[b], hi[c]) of the box, or on the segment.
      glm::vec3 p;
      p[axis] = target.lo[axis] + std::ldexp(static_cast<float>(g.below(17)), e - 3);
      p[b] = target.hi[b];
      p[c] = target.hi[c];
      glm::vec3 d;
      for (int a = 0; a < 3; ++a) d[a] = static_cast<float>(g.below(31) - 15);
      if (d == glm::vec3(0.0f)) continue;
      const float k = std::ldexp(1.0f, e + g.below(21) - 6 - 4);  // |k·d| ≈ 2^-6 … 2^14 times the scale
      const bool behind = g.below(2) == 1;                          // the hit at t = −k, tnear < 0
      glm::dvec3 org_exact = glm::dvec3(p) + (behind ? 1.0 : -1.0) * double{k} * glm::dvec3(d);
      const glm::vec3 org(org_exact);
      if (glm::dvec3(org) != org_exact) continue;  // only rays through p exactly
      const Ray r = make_ray(org, d, behind ? -2 * k : 0.0f);
      const ref::ExactHit x = ref::box(r, target);
      ASSERT_EQ(x.status, kHit) << "seed " << kSeed << " scene " << sc << " " << describe(r);
      rays.push_back(r);
      keep.push_back(embree::node_tests_keep(s, PrimitiveType::kBox, 0, r, x.t));
    }
    for (EntryPoint ep : kAllEntryPoints) {
      const auto all = per_ray(run(es, batch_of(rays), Query::kAll, ep), rays.size());
      for (std::size_t i = 0; i < rays.size(); ++i) {
        const bool found = std::any_of(all[i].begin(), all[i].end(), [](const HitRecord& h) { return h.id == 0; });
        if (keep[i]) {
          ASSERT_TRUE(found) << "seed " << kSeed << " scene " << sc << " entry " << embree::entry_point_name(ep)
                             << " misses " << describe(target) << ": "
                             << describe(rays[i]);
        } else if (ep == EntryPoint::k1 && !found) {
          ++misses_not_kept;
        }
      }
    }
    for (bool k : keep) kept += k;
    rays_total += rays.size();
  }
  // The predicate holds for a good part of the rays (origins up to about 2^8 times the scale away).
  EXPECT_GT(kept, rays_total / 3);
  std::printf("node_tests_keep: %zu of %zu rays; rtcIntersect1 missed %zu of the others\n", kept, rays_total,
              misses_not_kept);
}

// ---------------------------------------------------------------------------------------------
// Random rays: every entry point against every other, and against brute force

constexpr std::uint64_t kSceneSeed = 0x5eed0001;
constexpr std::uint64_t kRaySeed = 0x5eed0002;
constexpr std::size_t kRandomRays = 10000;

TEST(EmbreeOracle, EveryEntryPointGivesIdenticalResults) {
  const Scene s = random_scene(kSceneSeed);
  const std::vector<Ray> rays = random_rays(kRaySeed, kRandomRays);
  const RayBatch batch = batch_of(rays);
  const embree::EmbreeScene es(device(), s, embree::reference_callbacks());
  ASSERT_TRUE(es.unrepresentable().empty());

  const TraceResult closest1 = run(es, batch, Query::kClosest, EntryPoint::k1);
  const TraceResult any1 = run(es, batch, Query::kAny, EntryPoint::k1);
  std::size_t hits = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    hits += closest1.hits.status[i] == kHit;
    ASSERT_EQ(any1.hits.status[i], closest1.hits.status[i]) << "seed " << kRaySeed << " ray " << i << " "
                                                            << describe(rays[i]);
  }
  // The scene and rays are built so that both outcomes are common.
  EXPECT_GT(hits, rays.size() / 5);
  EXPECT_LT(hits, rays.size() * 4 / 5);

  for (EntryPoint e : kAllEntryPoints) {
    embree::TraceStats stats;
    const TraceResult c = run(es, batch, Query::kClosest, e, &stats);
    long d = first_difference(c.hits, closest1.hits, rays.size());
    EXPECT_EQ(d, -1) << "entry " << embree::entry_point_name(e) << " seed " << kRaySeed << " ray " << d << " "
                     << (d >= 0 ? describe(rays[d]) : "");
    const TraceResult a = run(es, batch, Query::kAny, e, &stats);
    d = first_difference(a.hits, any1.hits, rays.size());
    EXPECT_EQ(d, -1) << "occluded, entry " << embree::entry_point_name(e) << " seed " << kRaySeed << " ray " << d
                     << " " << (d >= 0 ? describe(rays[d]) : "");
    // The packet entry points really hand packets to the callbacks (a callback that only read lane 0
    // would lose hits here; see SingleLaneCallbackLosesPacketHits).
    std::uint64_t wide = 0;
    for (int w = 2; w <= 16; ++w) wide += stats.calls_by_width[w];
    if (e == EntryPoint::k1) EXPECT_EQ(wide, 0u);
    if (e == EntryPoint::k4) EXPECT_GT(stats.calls_by_width[4], 0u);
    if (e == EntryPoint::k8) EXPECT_GT(stats.calls_by_width[8], 0u);
    if (e == EntryPoint::k16) EXPECT_GT(stats.calls_by_width[16], 0u);
  }
}

TEST(EmbreeOracle, ClosestAndAllHitsEqualBruteForce) {
  const Scene s = random_scene(kSceneSeed);
  const std::vector<Ray> rays = random_rays(kRaySeed, kRandomRays);
  const RayBatch batch = batch_of(rays);
  const embree::EmbreeScene es(device(), s, embree::reference_callbacks());
  const TraceResult closest = run(es, batch, Query::kClosest, EntryPoint::k16);
  const TraceResult count = run(es, batch, Query::kCount, EntryPoint::k1M);
  const auto all16 = per_ray(run(es, batch, Query::kAll, EntryPoint::k16), rays.size());
  const auto all1 = per_ray(run(es, batch, Query::kAll, EntryPoint::k1), rays.size());
  std::size_t records = 0, failures = 0;
  for (std::size_t i = 0; i < rays.size() && failures < 5; ++i) {
    const std::vector<HitRecord> bf = brute_force_hits(s, rays[i], static_cast<std::uint32_t>(i));
    records += bf.size();
    const std::string where = "seed " + std::to_string(kRaySeed) + " ray " + std::to_string(i) + " " + describe(rays[i]);
    bool ok = closest.hits.status[i] == (bf.empty() ? kMiss : kHit) && count.hits.count[i] == static_cast<int>(bf.size());
    if (ok && !bf.empty())
      ok = closest.hits.id[i] == bf[0].id && closest.hits.sub[i] == bf[0].sub && closest.hits.t[i] == bf[0].t &&
           closest.hits.exit(i) == bf[0].t_exit && closest.hits.ng[0][i] == bf[0].ng.x &&
           closest.hits.ng[1][i] == bf[0].ng.y && closest.hits.ng[2][i] == bf[0].ng.z && closest.hits.u[i] == bf[0].u &&
           closest.hits.v[i] == bf[0].v;
    for (const auto* list : {&all16[i], &all1[i]}) {
      ok = ok && list->size() == bf.size();
      for (std::size_t k = 0; ok && k < bf.size(); ++k) ok = same_record((*list)[k], bf[k]);
    }
    if (!ok) {
      ++failures;
      ADD_FAILURE() << where << ": oracle " << all16[i].size() << " hits, brute force " << bf.size()
                    << (bf.empty() ? "" : ", first " + describe(bf[0]));
    }
  }
  EXPECT_GT(records, rays.size());  // the lists are not trivially empty
}

TEST(EmbreeOracle, FastFlagNeverInventsHits) {
  // RTC_SCENE_FLAG_NONE may only lose candidates: every hit it reports is a brute-force hit.
  const Scene s = random_scene(kSceneSeed);
  const std::vector<Ray> rays = random_rays(kRaySeed + 1, 2000);
  const embree::EmbreeScene fast(device(), s, embree::reference_callbacks(), embree::BuildOptions{false});
  const auto all = per_ray(run(fast, batch_of(rays), Query::kAll, EntryPoint::k8), rays.size());
  std::size_t lost = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const std::vector<HitRecord> bf = brute_force_hits(s, rays[i], static_cast<std::uint32_t>(i));
    for (const HitRecord& h : all[i])
      EXPECT_TRUE(std::any_of(bf.begin(), bf.end(), [&](const HitRecord& b) { return same_record(b, h); }))
          << "seed " << kRaySeed + 1 << " " << describe(rays[i]) << " " << describe(h);
    lost += bf.size() - std::min(bf.size(), all[i].size());
  }
  std::printf("fast flag: %zu brute-force hits not reported on %zu rays\n", lost, rays.size());
}

TEST(EmbreeOracle, PacketEntryPointsHandPacketsToTheCallbacks) {
  // 16 parallel rays through one box: under rtcIntersect16 Embree hands the callback a packet of 16,
  // so a callback that handled only lane 0 would report 1 hit instead of 16.
  std::vector<Ray> rays;
  for (int i = 0; i < 16; ++i) rays.push_back(make_ray({-0.9f + 0.1f * static_cast<float>(i), 0, -5}, {0, 0, 1}));
  // The oracle's callbacks on the same box and rays find all 16 at every entry point.
  Scene s;
  s.add(Box{{-1, -1, -1}, {1, 1, 1}});
  const embree::EmbreeScene es(device(), s, embree::reference_callbacks());
  for (EntryPoint e : kAllEntryPoints) {
    embree::TraceStats stats;
    const TraceResult r = run(es, batch_of(rays), Query::kClosest, e, &stats);
    EXPECT_EQ(std::count(r.hits.status.begin(), r.hits.status.begin() + 16, kHit), 16)
        << "entry " << embree::entry_point_name(e);
    if (e == EntryPoint::k16) EXPECT_EQ(stats.calls_by_width[16], 1u);
  }
}

// ---------------------------------------------------------------------------------------------
// Grids, OBBs

TEST(EmbreeOracle, GridCellsReportGridAndCell) {
  Scene s;
  s.add(Box{{-10, -10, -10}, {-9, -9, -9}});            // id 0, elsewhere
  const std::int32_t gid = s.add(Grid{{0, 0, 0}, {4, 4, 4}, {4, 4, 4}});  // id 1, unit cells
  const embree::EmbreeScene es(device(), s, embree::reference_callbacks());
  // Along +x through the centres of row y = 2, z = 1: cells x = 0 … 3, sub = x + 4·(2 + 4·1) = x + 24,
  // entered at t = 1 + x from x = −1.
  const std::vector<Ray> rays = {make_ray({-1, 2.5f, 1.5f}, {1, 0, 0})};
  for (EntryPoint e : kAllEntryPoints) {
    const TraceResult c = run(es, batch_of(rays), Query::kClosest, e);
    EXPECT_EQ(c.hits.id[0], gid);
    EXPECT_EQ(c.hits.sub[0], 24);
    EXPECT_EQ(c.hits.t[0], 1.0f);
    EXPECT_EQ(c.hits.t_exit[0], 2.0f);
    EXPECT_EQ(c.hits.ng[0][0], -1.0f);
    const TraceResult all = run(es, batch_of(rays), Query::kAll, e);
    ASSERT_EQ(all.all.size(), 4u);
    for (int x = 0; x < 4; ++x) {
      EXPECT_EQ(all.all[x].id, gid);
      EXPECT_EQ(all.all[x].sub, x + 24);
      EXPECT_EQ(all.all[x].t, 1.0f + static_cast<float>(x));
    }
  }
}

TEST(EmbreeOracle, ObbsMatchTheirAxisAlignedTwin) {
  // An OBB whose axes are the permuted unit vectors (y, z, x) with half (1, 2, 3) is the box
  // x ∈ [−3, 3], y ∈ [−1, 1], z ∈ [−2, 2] around its centre: same hits, same t.
  Scene obb_scene, box_scene;
  Obb o;
  o.center = {1, 2, 3};
  o.half = {1, 2, 3};
  o.axes = glm::mat3(glm::vec3(0, 1, 0), glm::vec3(0, 0, 1), glm::vec3(1, 0, 0));
  obb_scene.add(o);
  box_scene.add(Box{{-2, 1, 1}, {4, 3, 5}});
  // A 45° OBB about z: its corner (1 + √2·…) is outside the unpadded AABB of its half-extents, so
  // the exact bounds matter.
  Obb r;
  r.center = {20, 0, 0};
  r.half = {1, 1, 1};
  const float c = 0x1.6a09e6p-1f;  // ≈ √2/2
  r.axes = glm::mat3(glm::vec3(c, c, 0), glm::vec3(-c, c, 0), glm::vec3(0, 0, 1));
  obb_scene.add(r);
  const embree::EmbreeScene eo(device(), obb_scene, embree::reference_callbacks());
  const embree::EmbreeScene eb(device(), box_scene, embree::reference_callbacks());
  const std::vector<Ray> rays = random_rays(7, 2000);
  const TraceResult ro = run(eo, batch_of(rays), Query::kClosest, EntryPoint::k8);
  const TraceResult rb = run(eb, batch_of(rays), Query::kClosest, EntryPoint::k8);
  std::size_t hits = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const ref::ExactHit e = ref::obb(rays[i], r);
    if (e.status == kHit && ro.hits.id[i] == 1) continue;  // the rotated one, checked below
    hits += rb.hits.status[i] == kHit;
    EXPECT_EQ(ro.hits.status[i], rb.hits.status[i]) << "seed 7 " << describe(rays[i]);
    if (rb.hits.status[i] == kHit) EXPECT_EQ(ro.hits.t[i], rb.hits.t[i]) << "seed 7 " << describe(rays[i]);
  }
  EXPECT_GT(hits, 10u);
  // Rays aimed at the rotated OBB's corners (20 ± √2, 0, z) along −x and +x graze a vertex.
  const std::vector<Ray> corner = {make_ray({30, 0, 0.5f}, {-1, 0, 0}), make_ray({10, 0, 0.5f}, {1, 0, 0}),
                                   make_ray({20, 10, 0.5f}, {0, -1, 0})};
  for (EntryPoint e : kAllEntryPoints) {
    const TraceResult t = run(eo, batch_of(corner), Query::kClosest, e);
    for (std::size_t i = 0; i < corner.size(); ++i) {
      const ref::ExactHit x = ref::obb(corner[i], r);
      ASSERT_EQ(x.status, kHit);
      EXPECT_EQ(t.hits.status[i], kHit) << describe(corner[i]);
      EXPECT_EQ(t.hits.id[i], 1);
      EXPECT_EQ(t.hits.t[i], x.t);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Unrepresentable primitives, invalid rays

TEST(EmbreeOracle, UnrepresentablePrimitivesAreListedNotTraced) {
  Scene s;
  s.add(Box{{0, 0, 0}, {1, 1, 1}});                      // 0: fine
  s.add(Box{{0, 0, 2e19f}, {1, 1, 3e19f}});              // 1: beyond 1.844e18
  s.add(Box{{2, 0, 0}, {1, 1, 1}});                      // 2: degenerate (lo > hi): missed, not listed
  Obb flat;                                               // 3: axes 0 and 1 parallel: unbounded prism
  flat.axes = glm::mat3(glm::vec3(1, 0, 0), glm::vec3(2, 0, 0), glm::vec3(0, 0, 1));
  s.add(flat);
  Obb far;                                                // 4: bounds reach 1.9e18
  far.center = {0, 0, 1.8e18f};
  far.half = {1, 1, 1e17f};
  s.add(far);
  s.add(Grid{{0, 0, 10}, {1, 1, 11}, {512, 512, 128}});  // 5: 2^25 cells
  s.add(Grid{{0, 0, 20}, {1, 1, 21}, {2, 2, 2}});        // 6: fine
  const embree::EmbreeScene es(device(), s, embree::reference_callbacks());
  std::vector<std::int32_t> ids;
  for (const embree::Unrepresentable& u : es.unrepresentable()) {
    ids.push_back(u.id);
    EXPECT_FALSE(u.reason.empty());
  }
  EXPECT_EQ(ids, (std::vector<std::int32_t>{1, 3, 4, 5}));
  ASSERT_EQ(es.unrepresentable().size(), 4u);
  EXPECT_EQ(es.unrepresentable()[0].type, PrimitiveType::kBox);
  EXPECT_EQ(es.unrepresentable()[1].type, PrimitiveType::kObb);
  EXPECT_EQ(es.unrepresentable()[3].type, PrimitiveType::kGrid);
  EXPECT_EQ(es.unrepresentable()[3].index, 0);

  // Up the column x = y = 0.5 the exact reference hits 0, 1, 3 (the prism contains the line), 4, 5
  // and grid 6; the oracle reports only what Embree holds: box 0 and grid 6, whose 8 cells all touch
  // the line x = y = 0.5 (it runs along their shared edge).
  const std::vector<Ray> rays = {make_ray({0.5f, 0.5f, -1}, {0, 0, 1})};
  for (EntryPoint e : kAllEntryPoints) {
    const TraceResult all = run(es, batch_of(rays), Query::kAll, e);
    std::vector<std::int32_t> got;
    for (const HitRecord& h : all.all) got.push_back(h.id);
    EXPECT_EQ(got, (std::vector<std::int32_t>{0, 6, 6, 6, 6, 6, 6, 6, 6})) << "entry " << embree::entry_point_name(e);
  }
}

TEST(EmbreeOracle, InvalidRaysAreNotTraced) {
  const Scene s = column_scene();
  const embree::EmbreeScene es(device(), s, embree::reference_callbacks());
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  const std::vector<Ray> rays = {
      make_ray({nan, 0.5f, 0}, {0, 0, 1}),              // NaN origin
      make_ray({0.5f, 0.5f, 0}, {0, 0, 1}, 0, inf),     // infinite tfar
      make_ray({0.5f, 0.5f, 0}, {0, 0, 1}, 3, 2),       // tnear > tfar
      make_ray({0.5f, 0.5f, 0}, {0, inf, 1}),           // infinite direction
      make_ray({0.5f, 0.5f, 0}, {0, 0, 1}),             // valid: box 1 at t = 2
  };
  const RayBatch batch = batch_of(rays);
  for (EntryPoint e : kAllEntryPoints) {
    for (Query q : {Query::kClosest, Query::kAny, Query::kAll, Query::kCount}) {
      const TraceResult r = run(es, batch, q, e);
      for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(r.hits.status[i], kInvalid) << "ray " << i;
      EXPECT_EQ(r.hits.status[4], kHit);
      for (std::size_t i = rays.size(); i < batch.padded_size(); ++i) EXPECT_EQ(r.hits.status[i], kInvalid);
      for (const HitRecord& h : r.all) EXPECT_EQ(h.ray, 4u);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// FTZ/DAZ

TEST(EmbreeFtzDaz, ScopeSetsAndRestoresMxcsr) {
  const unsigned before = _mm_getcsr();
  {
    embree::ScopedFtzDaz scope;
    EXPECT_TRUE(embree::ftz_daz_enabled());
    EXPECT_EQ(scope.saved(), before);
  }
  EXPECT_EQ(_mm_getcsr(), before);
}

TEST(EmbreeFtzDaz, NoSubnormalsNoDifference) {
  const Scene s = random_scene(kSceneSeed);
  const std::vector<Ray> rays = random_rays(kRaySeed + 2, 3000);
  const RayBatch batch = batch_of(rays);
  const embree::EmbreeScene es(device(), s, embree::reference_callbacks());
  for (EntryPoint e : {EntryPoint::k1, EntryPoint::k16, EntryPoint::k1M}) {
    const TraceResult plain = run(es, batch, Query::kClosest, e);
    const TraceResult plain_all = run(es, batch, Query::kAll, e);
    TraceResult ftz, ftz_all;
    {
      embree::ScopedFtzDaz scope;
      ftz = run(es, batch, Query::kClosest, e);
      ftz_all = run(es, batch, Query::kAll, e);
    }
    const long d = first_difference(plain.hits, ftz.hits, rays.size());
    EXPECT_EQ(d, -1) << "seed " << kRaySeed + 2 << " " << (d >= 0 ? describe(rays[d]) : "");
    ASSERT_EQ(plain_all.all.size(), ftz_all.all.size());
    for (std::size_t k = 0; k < plain_all.all.size(); ++k) EXPECT_TRUE(same_record(plain_all.all[k], ftz_all.all[k]));
  }
}

TEST(EmbreeFtzDaz, SubnormalInputsShowWhatChanges) {
  // Subnormal coordinates in boxes and rays. The reference reads every float exactly, whatever
  // MXCSR says, so each difference between the two runs is printed; the test asserts the
  // documented outcome (docs/embree.md) rather than hiding it.
  Scene s;
  s.add(Box{{0x1p-140f, 0, 0}, {1, 1, 1}});           // 0: lo.x subnormal
  s.add(Box{{-1, -1, 3}, {-0x1p-135f, 1, 4}});        // 1: hi.x = −subnormal
  s.add(Box{{0x1p-149f, 0x1p-149f, 6}, {0x1p-148f, 0x1p-148f, 7}});  // 2: a subnormal-sized box
  const std::vector<Ray> rays = {
      make_ray({0, 0.5f, -1}, {0, 0, 1}),                    // 0: x = 0 just misses box 0 (lo.x > 0)
      make_ray({0x1p-140f, 0.5f, -1}, {0, 0, 1}),            // 1: on box 0's face x = 2^-140
      make_ray({-0x1p-136f, 0.5f, 2}, {0, 0, 1}),            // 2: x = −2^-136 > hi.x = −2^-135: misses box 1
      make_ray({0, 0.5f, 2}, {0, 0, 1}),                     // 3: x = 0 > hi.x: misses box 1
      make_ray({0x1.8p-149f, 0x1.8p-149f, 5}, {0, 0, 1}),    // 4: through box 2
      make_ray({0.5f, 0.5f, -1}, {0x1p-130f, 0, 1}),         // 5: subnormal direction (read as 0 anyway)
  };
  const embree::EmbreeScene es(device(), s, embree::reference_callbacks());
  for (EntryPoint e : {EntryPoint::k1, EntryPoint::k16}) {
    const TraceResult plain = run(es, batch_of(rays), Query::kClosest, e);
    TraceResult ftz;
    {
      embree::ScopedFtzDaz scope;
      ftz = run(es, batch_of(rays), Query::kClosest, e);
    }
    for (std::size_t i = 0; i < rays.size(); ++i) {
      const std::vector<HitRecord> bf = brute_force_hits(s, rays[i], static_cast<std::uint32_t>(i));
      // Without FTZ/DAZ the oracle is the brute-force answer.
      EXPECT_EQ(plain.hits.status[i], bf.empty() ? kMiss : kHit) << describe(rays[i]);
      if (plain.hits.status[i] != ftz.hits.status[i] || plain.hits.t[i] != ftz.hits.t[i])
        std::printf("FTZ/DAZ changes entry %s ray %zu (%s): status %d -> %d, t %a -> %a\n",
                    std::string(embree::entry_point_name(e)).c_str(), i, describe(rays[i]).c_str(),
                    plain.hits.status[i], ftz.hits.status[i], plain.hits.t[i], ftz.hits.t[i]);
    }
    // Measured and documented: with DAZ the subnormal coordinates of boxes 0 and 1 read as zero in
    // the callbacks, so the three near misses at x = 0 and x = −2^-136 become touching hits.
    for (std::size_t i : {0u, 2u, 3u}) {
      EXPECT_EQ(plain.hits.status[i], kMiss) << describe(rays[i]);
      EXPECT_EQ(ftz.hits.status[i], kHit) << describe(rays[i]);
    }
  }
}

}  // namespace
}  // namespace isect
