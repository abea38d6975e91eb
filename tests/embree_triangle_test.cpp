// Tests of the Embree oracle for triangles and quads (embree_ref/, docs/embree.md "Triangles and
// quads"): a small hand-built scene of a mesh, triangles, a quad and a box through every entry point
// and query mode with answers derived by hand; Embree's (u, v) and Ng against a double-precision
// Möller–Trumbore on random triangles and both halves of random quads; mesh ids and face subs; both
// scene flags; mixed user (box) and native (triangle) geometry against brute force; rays with
// tnear < 0; Embree's own treatment of a hit at exactly tnear; unrepresentable and degenerate
// triangles; quads with a collinear half; the user-geometry path with a callback. The library's
// triangle kernels and exact reference are not used: expected values come from hand computation or
// from the double Möller below. Randomized tests use fixed seeds and print them on failure.
#include "isect/embree/oracle.h"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "isect/io/describe.h"
#include "isect/reference.h"

namespace isect {
namespace {

using embree::EntryPoint;
using embree::kAllEntryPoints;
using io::describe;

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

std::string where(EntryPoint e, bool robust) {
  return std::string("entry ") + std::string(embree::entry_point_name(e)) + (robust ? " robust" : " default flags");
}

std::string describe(const HitRecord& h) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "id %d sub %d t %a ng (%a, %a, %a) uv (%a, %a)", h.id, h.sub, h.t, h.ng.x, h.ng.y,
                h.ng.z, h.u, h.v);
  return buf;
}

/// Distance in floats between two finite floats of the same sign (0 when equal).
std::int64_t ulps(float a, float b) {
  auto key = [](float x) {
    std::int32_t i;
    std::memcpy(&i, &x, sizeof i);
    return i < 0 ? -static_cast<std::int64_t>(i & 0x7fffffff) : static_cast<std::int64_t>(i);
  };
  return std::llabs(key(a) - key(b));
}

// ---------------------------------------------------------------------------------------------
// A double-precision Möller–Trumbore: (u, v) weight v1 and v2, closed edges, det = 0 misses.

struct DoubleHit {
  bool hit = false;
  bool plane = false;  ///< det ≠ 0: t, u, v are defined
  double t = 0, u = 0, v = 0;
  double margin = 0;  ///< min(u, v, 1 − u − v): how far inside the edges the hit is
};

DoubleHit moller_double(const Ray& r, const Triangle& tri) {
  const glm::dvec3 v0(tri.v0), v1(tri.v1), v2(tri.v2), o(r.org), d(canonical_dir(r.dir.x), canonical_dir(r.dir.y),
                                                                      canonical_dir(r.dir.z));
  const glm::dvec3 e1 = v1 - v0, e2 = v2 - v0;
  const glm::dvec3 p = glm::cross(d, e2);
  const double det = glm::dot(e1, p);
  DoubleHit h;
  if (det == 0.0) return h;
  h.plane = true;
  const glm::dvec3 s = o - v0;
  const glm::dvec3 q = glm::cross(s, e1);
  h.u = glm::dot(s, p) / det;
  h.v = glm::dot(d, q) / det;
  h.t = glm::dot(e2, q) / det;
  h.margin = std::min({h.u, h.v, 1.0 - h.u - h.v});
  h.hit = h.margin >= 0.0 && h.t >= r.tnear && h.t <= r.tfar;
  return h;
}

glm::dvec3 normal_double(const Triangle& t) {
  return glm::cross(glm::dvec3(t.v1) - glm::dvec3(t.v0), glm::dvec3(t.v2) - glm::dvec3(t.v0));
}

/// The quad through its halves: the nearer half (half 0 on a tie), quad (u, v) and that half's normal.
DoubleHit quad_double(const Ray& r, const Quad& q, int* half = nullptr) {
  const DoubleHit h0 = moller_double(r, quad_half(q, 0));
  DoubleHit h1 = moller_double(r, quad_half(q, 1));
  h1.u = 1.0 - h1.u;
  h1.v = 1.0 - h1.v;
  const bool second = h1.hit && (!h0.hit || h1.t < h0.t);
  if (half) *half = second ? 1 : 0;
  return second ? h1 : h0;
}

// The same tests as callbacks (the user-geometry path), rounded to float once.
glm::vec3 float_normal(const Triangle& t) { return glm::cross(t.v1 - t.v0, t.v2 - t.v0); }

bool double_triangle_fn(const Ray& r, const void* p, embree::UserHit& out) {
  const Triangle& tri = *static_cast<const Triangle*>(p);
  if (is_degenerate(tri)) return false;
  const DoubleHit h = moller_double(r, tri);
  if (!h.hit) return false;
  out.t = out.t_exit = static_cast<float>(h.t);
  out.u = static_cast<float>(h.u);
  out.v = static_cast<float>(h.v);
  out.ng = float_normal(tri);
  return out.t >= r.tnear && out.t <= r.tfar;
}

bool double_quad_fn(const Ray& r, const void* p, embree::UserHit& out) {
  const Quad& q = *static_cast<const Quad*>(p);
  int half = 0;
  const DoubleHit h = quad_double(r, q, &half);
  if (!h.hit || is_collinear(quad_half(q, half))) return false;
  out.t = out.t_exit = static_cast<float>(h.t);
  out.u = static_cast<float>(h.u);
  out.v = static_cast<float>(h.v);
  out.ng = float_normal(quad_half(q, half));
  return out.t >= r.tnear && out.t <= r.tfar;
}

const embree::CallbackTable& double_callbacks() {
  static const embree::CallbackTable table = [] {
    embree::CallbackTable t = embree::reference_callbacks();
    t.name = "double moller";
    t.triangle = double_triangle_fn;
    t.quad = double_quad_fn;
    return t;
  }();
  return table;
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

// ---------------------------------------------------------------------------------------------
// The device Embree was built with

TEST(EmbreeTriangles, DeviceSupportsWhatTheOracleNeeds) {
  const RTCDevice d = device().get();
  EXPECT_EQ(rtcGetDeviceProperty(d, RTC_DEVICE_PROPERTY_TRIANGLE_GEOMETRY_SUPPORTED), 1);
  EXPECT_EQ(rtcGetDeviceProperty(d, RTC_DEVICE_PROPERTY_QUAD_GEOMETRY_SUPPORTED), 1);
  EXPECT_EQ(rtcGetDeviceProperty(d, RTC_DEVICE_PROPERTY_FILTER_FUNCTION_SUPPORTED), 1);
  // Two-sided like the library: a build with backface culling would miss every back face.
  EXPECT_EQ(rtcGetDeviceProperty(d, RTC_DEVICE_PROPERTY_BACKFACE_CULLING_ENABLED), 0);
}

// ---------------------------------------------------------------------------------------------
// Hand-built scene: planes of primitives stacked along z, crossed by rays parallel to z.
//
//   id 0  mesh: the unit square at z = 2 as faces 0 = (0,0)(1,0)(1,1) (y ≤ x) and 1 = (0,0)(1,1)(0,1)
//   id 1  triangle (0,0,4) (2,0,4) (0,2,4)
//   id 2  quad (0,0,6) (1,0,6) (1,1,6) (0,1,6): half 0 is x + y ≤ 1, quad (u, v) = (x, y)
//   id 3  box [0,1]² × [8, 9]
//   id 4  a copy of triangle 1: ties with it at every t and loses on id

Scene column_scene() {
  Scene s;
  Mesh m;
  m.vertices = {{0, 0, 2}, {1, 0, 2}, {1, 1, 2}, {0, 1, 2}};
  m.faces = {{0, 1, 2}, {0, 2, 3}};
  s.add(m);
  s.add(Triangle{{0, 0, 4}, {2, 0, 4}, {0, 2, 4}});
  s.add(Quad{{0, 0, 6}, {1, 0, 6}, {1, 1, 6}, {0, 1, 6}});
  s.add(Box{{0, 0, 8}, {1, 1, 9}});
  s.add(Triangle{{0, 0, 4}, {2, 0, 4}, {0, 2, 4}});
  return s;
}

struct Expected {
  std::int32_t id, sub;
  float t;
  glm::vec3 ng;
  float u, v;
};

// Rays up the column at (0.625, 0.25) (mesh face 0, quad half 0) and at (0.25, 0.875) (mesh face 1,
// quad half 1); all barycentrics below are dyadic, so the exact values are floats.
constexpr float kX0 = 0.625f, kY0 = 0.25f, kX1 = 0.25f, kY1 = 0.875f;

std::vector<Expected> all_hits_up(int which) {
  const glm::vec3 up{0, 0, 1};
  if (which == 0)
    return {
        {0, 0, 2, up, kX0 - kY0, kY0},                   // face 0: (x, y) = u·(1,0) + v·(1,1)
        {1, -1, 4, 4.0f * up, kX0 / 2, kY0 / 2},         // ng = (2,0,0) × (0,2,0)
        {4, -1, 4, 4.0f * up, kX0 / 2, kY0 / 2},
        {2, -1, 6, up, kX0, kY0},                        // quad half 0
        {3, -1, 8, -up, kX0, kY0},                       // box bottom face
    };
  return {
      {0, 1, 2, up, kX1, kY1 - kX1},                     // face 1: (x, y) = u·(1,1) + v·(0,1)
      {1, -1, 4, 4.0f * up, kX1 / 2, kY1 / 2},
      {4, -1, 4, 4.0f * up, kX1 / 2, kY1 / 2},
      {2, -1, 6, up, kX1, kY1},                          // quad half 1, (u, v) = (1 − u', 1 − v')
      {3, -1, 8, -up, kX1, kY1},
  };
}

// Embree's t, u, v come from a reciprocal refined by one Newton step (rcp), not a division: a few ulps.
constexpr std::int64_t kNativeUlps = 4;

void expect_hit(const Expected& e, std::int32_t id, std::int32_t sub, float t, glm::vec3 ng, float u, float v,
                const std::string& what) {
  EXPECT_EQ(id, e.id) << what;
  EXPECT_EQ(sub, e.sub) << what;
  EXPECT_LE(ulps(t, e.t), kNativeUlps) << what << " t " << t << " expected " << e.t;
  // Normals: same direction and length up to rounding (docs/embree.md: compared with a tolerance).
  EXPECT_NEAR(glm::length(ng - e.ng), 0.0f, 1e-6f * glm::length(e.ng)) << what;
  if (e.id == 3) {
    // The box is user geometry through the exact reference: exact t and normal (its (u, v) is the
    // box family's business).
    EXPECT_EQ(t, e.t) << what;
    EXPECT_EQ(ng, e.ng) << what;
  } else {
    EXPECT_NEAR(u, e.u, 1e-6f) << what;
    EXPECT_NEAR(v, e.v, 1e-6f) << what;
  }
}

TEST(EmbreeTriangles, HandBuiltColumnAtEveryEntryPointAndQuery) {
  const Scene s = column_scene();
  const glm::vec3 up{0, 0, 1};
  const std::vector<Ray> rays = {
      make_ray({kX0, kY0, 0}, up),                        // 0: all five, mesh face 0 first
      make_ray({kX1, kY1, 0}, up),                        // 1: all five, mesh face 1 first
      make_ray({kX0, kY0, 10}, -up),                      // 2: downwards: box top z = 9 at t = 1, then back faces
      make_ray({kX0, kY0, 0}, up, 0, 1.5f),               // 3: ends before the mesh: miss
      make_ray({kX0, kY0, 0}, up, 0, 2),                  // 4: ends exactly on the mesh: closed, hit at 2
      make_ray({kX0, kY0, 0}, up, 2, 3),                  // 5: starts exactly on the mesh: closed, hit at 2
      make_ray({kX0, kY0, 5}, up, -4, 10),                // 6: z ∈ [1, 15] around the origin: mesh at t = −3
      make_ray({kX0, kY0, 5}, up, -4, -2),                // 7: z ∈ [1, 3], all behind the origin: mesh at −3
      make_ray({-1, kY0, 2}, {1, 0, 0}),                  // 8: lies in the mesh's plane: misses it
      make_ray({3, 3, 0}, up),                            // 9: beside everything: miss
      make_ray({kX0, kY0, 3}, up),                        // 10: triangles 1 and 4 tie at t = 1: id 1
      make_ray({kX0, kY0, 0}, up, 0, std::nextafter(2.0f, 0.0f)),   // 11: ends one ulp before the mesh
      make_ray({kX0, kY0, 0}, up, std::nextafter(2.0f, 3.0f), 3),   // 12: starts one ulp after it
  };
  const RayBatch batch = batch_of(rays);
  for (bool robust : {true, false}) {
    const embree::EmbreeScene es(device(), s, embree::reference_callbacks(), embree::BuildOptions{robust});
    ASSERT_TRUE(es.is_native(PrimitiveType::kTriangle));
    ASSERT_TRUE(es.is_native(PrimitiveType::kQuad));
    ASSERT_NE(es.geom_id(PrimitiveType::kTriangle), RTC_INVALID_GEOMETRY_ID);
    ASSERT_NE(es.geom_id(PrimitiveType::kQuad), RTC_INVALID_GEOMETRY_ID);
    EXPECT_EQ(es.quad_half_geom_id(), RTC_INVALID_GEOMETRY_ID);
    ASSERT_TRUE(es.unrepresentable().empty());
    for (EntryPoint e : kAllEntryPoints) {
      const std::string at = where(e, robust);
      embree::TraceStats stats;
      const TraceResult c = run(es, batch, Query::kClosest, e, &stats);
      EXPECT_GT(stats.native_candidates, 0u) << at;
      const HitBuffer& h = c.hits;
      auto closest = [&](std::size_t i, const Expected& x) {
        ASSERT_EQ(h.status[i], kHit) << at << " ray " << i;
        expect_hit(x, h.id[i], h.sub[i], h.t[i], {h.ng[0][i], h.ng[1][i], h.ng[2][i]}, h.u[i], h.v[i],
                   at + " ray " + std::to_string(i));
        // The scene holds a box, so t_exit is there; a surface's is its t.
        ASSERT_FALSE(h.t_exit.empty()) << at;
        EXPECT_EQ(h.t_exit[i], h.t[i]) << at << " ray " << i;
      };
      closest(0, all_hits_up(0)[0]);
      closest(1, all_hits_up(1)[0]);
      EXPECT_EQ(h.id[2], 3) << at;
      EXPECT_EQ(h.t[2], 1.0f) << at;
      EXPECT_EQ(h.status[3], kMiss) << at;
      EXPECT_EQ(h.id[3], -1) << at;
      closest(4, all_hits_up(0)[0]);
      closest(5, all_hits_up(0)[0]);
      Expected behind = all_hits_up(0)[0];
      behind.t = -3;
      closest(6, behind);
      closest(7, behind);
      EXPECT_EQ(h.status[8], kMiss) << at;
      EXPECT_EQ(h.status[9], kMiss) << at;
      EXPECT_EQ(h.id[10], 1) << at;
      EXPECT_LE(ulps(h.t[10], 1.0f), kNativeUlps) << at;
      // Embree's segment is widened: these two reach the mesh, and the filter must reject them.
      EXPECT_EQ(h.status[11], kMiss) << at;
      EXPECT_EQ(h.status[12], kMiss) << at;

      const TraceResult any = run(es, batch, Query::kAny, e);
      for (std::size_t i = 0; i < rays.size(); ++i) EXPECT_EQ(any.hits.status[i], h.status[i]) << at << " ray " << i;

      const TraceResult count = run(es, batch, Query::kCount, e);
      const std::vector<int> counts = {5, 5, 5, 0, 1, 1, 5, 1, 0, 0, 4, 0, 0};
      for (std::size_t i = 0; i < rays.size(); ++i) EXPECT_EQ(count.hits.count[i], counts[i]) << at << " ray " << i;

      const TraceResult all = run(es, batch, Query::kAll, e);
      std::vector<std::vector<HitRecord>> lists(rays.size());
      for (const HitRecord& r : all.all) lists[r.ray].push_back(r);
      for (int which : {0, 1}) {
        const std::vector<Expected> x = all_hits_up(which);
        ASSERT_EQ(lists[which].size(), x.size()) << at;
        for (std::size_t k = 0; k < x.size(); ++k) {
          const HitRecord& r = lists[which][k];
          expect_hit(x[k], r.id, r.sub, r.t, r.ng, r.u, r.v, at + " all-hits ray " + std::to_string(which));
          if (r.id != 3) EXPECT_EQ(r.t_exit, r.t) << at;
        }
      }
      // Downwards from z = 10: box (t = 1, top face), quad (4), triangles 1 and 4 (6), mesh (8), all two-sided.
      std::vector<std::int32_t> ids;
      for (const HitRecord& r : lists[2]) ids.push_back(r.id);
      EXPECT_EQ(ids, (std::vector<std::int32_t>{3, 2, 1, 4, 0})) << at;
      // Around the origin from z = 5: mesh −3, triangles −1, quad 1, box 3.
      ids.clear();
      std::vector<float> ts;
      for (const HitRecord& r : lists[6]) {
        ids.push_back(r.id);
        ts.push_back(r.t);
      }
      EXPECT_EQ(ids, (std::vector<std::int32_t>{0, 1, 4, 2, 3})) << at;
      ASSERT_EQ(ts.size(), 5u);
      EXPECT_LE(ulps(ts[0], -3.0f), kNativeUlps) << at;
      EXPECT_LE(ulps(ts[1], -1.0f), kNativeUlps) << at;
      EXPECT_LE(ulps(ts[3], 1.0f), kNativeUlps) << at;
      EXPECT_EQ(ts[4], 3.0f) << at;
    }
  }
}

TEST(EmbreeTriangles, SharedEdgesAndQuadDiagonalsAreHit) {
  // Up the line x = y = 0.5: the mesh's shared edge (0,0)–(1,1) and the quad's diagonal v1–v3
  // (x + y = 1). Edges belong to their triangles, so nothing leaks; Embree may report one or both
  // faces of an edge (each is a hit of a closed triangle).
  const Scene s = column_scene();
  const std::vector<Ray> rays = {make_ray({0.5f, 0.5f, 0}, {0, 0, 1}), make_ray({0.5f, 0.5f, 10}, {0, 0, -1})};
  for (bool robust : {true, false}) {
    const embree::EmbreeScene es(device(), s, embree::reference_callbacks(), embree::BuildOptions{robust});
    for (EntryPoint e : kAllEntryPoints) {
      const TraceResult c = run(es, batch_of(rays), Query::kClosest, e);
      EXPECT_EQ(c.hits.id[0], 0) << where(e, robust);
      EXPECT_EQ(c.hits.id[1], 3) << where(e, robust);
      const TraceResult all = run(es, batch_of(rays), Query::kAll, e);
      for (std::uint32_t ray : {0u, 1u}) {
        std::set<std::int32_t> ids;
        std::size_t mesh_faces = 0;
        for (const HitRecord& h : all.all)
          if (h.ray == ray) {
            ids.insert(h.id);
            mesh_faces += h.id == 0;
          }
        EXPECT_EQ(ids, (std::set<std::int32_t>{0, 1, 2, 3, 4})) << where(e, robust) << " ray " << ray;
        if (e == EntryPoint::k1 && ray == 0)
          std::printf("shared edge, %s: %zu of the mesh's 2 faces reported\n", robust ? "robust" : "default flags",
                      mesh_faces);
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Embree's own boundary rule at tnear, without the oracle. Measured with Embree 3.13.5: the default
// flags' Möller–Trumbore test accepts t in (tnear, tfar], the robust (RTC_SCENE_FLAG_ROBUST) Plücker
// test t in [tnear, tfar]; both include tfar.

TEST(EmbreeTriangles, EmbreeTnearRuleDependsOnTheSceneFlags) {
  for (bool robust : {true, false}) {
    embree::Scene scene(device(), robust ? RTC_SCENE_FLAG_ROBUST : RTC_SCENE_FLAG_NONE);
    embree::Geometry geom(device(), RTC_GEOMETRY_TYPE_TRIANGLE);
    const float verts[9] = {0, 0, 2, 1, 0, 2, 0, 1, 2};
    auto* vb = static_cast<float*>(
        rtcSetNewGeometryBuffer(geom.get(), RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3));
    auto* ib = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(geom.get(), RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), 1));
    ASSERT_NE(vb, nullptr);
    ASSERT_NE(ib, nullptr);
    std::copy(verts, verts + 9, vb);
    ib[0] = 0;
    ib[1] = 1;
    ib[2] = 2;
    geom.commit();
    geom.attach(scene);
    scene.commit();
    auto hit_at = [&](float oz, float tnear, float tfar) {
      RTCIntersectContext ctx;
      rtcInitIntersectContext(&ctx);
      RTCRayHit rh{};
      rh.ray.org_x = 0.25f;
      rh.ray.org_y = 0.25f;
      rh.ray.org_z = oz;
      rh.ray.dir_z = 1.0f;
      rh.ray.tnear = tnear;
      rh.ray.tfar = tfar;
      rh.ray.mask = ~0u;
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(scene.get(), &ctx, &rh);
      return rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
    };
    const std::string flags = robust ? "robust" : "default flags";
    EXPECT_TRUE(hit_at(0, 0, 10)) << flags;
    EXPECT_TRUE(hit_at(0, 0, 2)) << flags << ": t = tfar is inside";
    EXPECT_FALSE(hit_at(0, 0, std::nextafter(2.0f, 0.0f))) << flags;
    EXPECT_TRUE(hit_at(0, std::nextafter(2.0f, 0.0f), 10)) << flags;
    EXPECT_EQ(hit_at(0, 2, 10), robust) << flags << ": t = tnear";
    EXPECT_EQ(hit_at(2, 0, 10), robust) << flags << ": the origin on the triangle (t = tnear = 0)";
  }
}

TEST(EmbreeTriangles, OracleClosesTnearAboveZero) {
  // The oracle widens tnear > 0 downwards, so a hit at exactly tnear is reported with either flag,
  // like the library's closed interval. t = 0 cannot be widened (Embree's segments start at 0): an
  // origin on a native triangle hits it only with the robust flag, whose test includes tnear.
  Scene s;
  s.add(Triangle{{0, 0, 2}, {1, 0, 2}, {0, 1, 2}});   // id 0
  s.add(Triangle{{0, 0, 3}, {1, 0, 3}, {0, 1, 3}});   // id 1
  const std::vector<Ray> rays = {
      make_ray({0.25f, 0.25f, 0}, {0, 0, 1}, 2, 5),      // 0: t = tnear = 2 on triangle 0, then triangle 1
      make_ray({0.25f, 0.25f, 2}, {0, 0, 1}),            // 1: origin on triangle 0
      make_ray({0.25f, 0.25f, 2}, {0, 0, 1}, -1, 1),     // 2: same, with t = 0 inside the segment
  };
  for (bool robust : {true, false}) {
    const embree::EmbreeScene es(device(), s, embree::reference_callbacks(), embree::BuildOptions{robust});
    for (EntryPoint e : kAllEntryPoints) {
      const TraceResult c = run(es, batch_of(rays), Query::kClosest, e);
      EXPECT_EQ(c.hits.id[0], 0) << where(e, robust);
      EXPECT_EQ(c.hits.t[0], 2.0f) << where(e, robust);
      for (std::size_t i : {1u, 2u}) {
        EXPECT_EQ(c.hits.id[i], robust ? 0 : 1) << where(e, robust) << " ray " << i;
        EXPECT_EQ(c.hits.t[i], robust ? 0.0f : 1.0f) << where(e, robust) << " ray " << i;
        EXPECT_FALSE(std::signbit(c.hits.t[i])) << where(e, robust) << " ray " << i;  // +0, not −0
      }
      const TraceResult n = run(es, batch_of(rays), Query::kCount, e);
      EXPECT_EQ(n.hits.count[0], 2) << where(e, robust);
      // Ray 2's two halves both touch triangle 0 at t = 0: reported once.
      EXPECT_EQ(n.hits.count[1], robust ? 2 : 1) << where(e, robust);
      EXPECT_EQ(n.hits.count[2], robust ? 2 : 1) << where(e, robust);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Embree's (u, v) and Ng against the double Möller

// A well-shaped random triangle in [-4, 4]^3 and a ray from a random origin through a point with
// barycentrics at least 0.05 inside every edge, so no rounding can move it across one.
struct Aimed {
  Ray ray;
  double u, v;  // barycentrics of the aimed point
};

// The ray meets the plane at more than ~11° (|cos| > 0.2 to the normal), so t, u and v are well
// conditioned and the error bounds below stay a few ulps.
Aimed aim(Rng& g, const Triangle& tri) {
  const glm::dvec3 n = glm::normalize(normal_double(tri));
  for (;;) {
    double u, v;
    do {
      u = g.uniform(0.05f, 0.9f);
      v = g.uniform(0.05f, 0.9f);
    } while (1.0 - u - v < 0.05);
    const glm::dvec3 p = (1.0 - u - v) * glm::dvec3(tri.v0) + u * glm::dvec3(tri.v1) + v * glm::dvec3(tri.v2);
    Ray r;
    r.org = uniform3(g, -8, 8);
    r.dir = glm::vec3(p - glm::dvec3(r.org));
    if (std::fabs(glm::dot(glm::normalize(glm::dvec3(r.dir)), n)) > 0.2) return {r, u, v};
  }
}

Triangle random_triangle(Rng& g) {
  for (;;) {
    const Triangle t{uniform3(g, -4, 4), uniform3(g, -4, 4), uniform3(g, -4, 4)};
    const glm::dvec3 n = normal_double(t);
    const double e = std::max({glm::length(glm::dvec3(t.v1 - t.v0)), glm::length(glm::dvec3(t.v2 - t.v0)),
                               glm::length(glm::dvec3(t.v2 - t.v1))});
    if (glm::length(n) > 0.1 * e * e) return t;  // not a sliver
  }
}

struct Errors {
  std::int64_t t = 0;
  double uv = 0, ng_angle = 0, ng_length = 0;
  void add(const DoubleHit& x, float t_got, float u, float v, glm::vec3 ng, const glm::dvec3& ng_exact) {
    t = std::max(t, ulps(t_got, static_cast<float>(x.t)));
    uv = std::max({uv, std::fabs(u - x.u), std::fabs(v - x.v)});
    const glm::dvec3 a = glm::normalize(glm::dvec3(ng)), b = glm::normalize(ng_exact);
    ng_angle = std::max(ng_angle, glm::length(a - b));
    ng_length = std::max(ng_length, std::fabs(glm::length(glm::dvec3(ng)) / glm::length(ng_exact) - 1.0));
  }
};

constexpr std::uint64_t kUvSeed = 0x7a1e0001;

TEST(EmbreeTriangles, NativeTrianglesMatchDoubleMoller) {
  Rng g{kUvSeed};
  Scene s;
  std::vector<Triangle> tris;
  for (int i = 0; i < 64; ++i) {
    tris.push_back(random_triangle(g));
    s.add(tris.back());
  }
  // One ray per triangle, run against that triangle alone (a scene per triangle would be slow, so
  // the ray's segment ends just past its own triangle and starts just before it: the aimed hit is
  // the only one in [0.999 t, 1.001 t]).
  std::vector<Ray> rays;
  std::vector<DoubleHit> expected;
  for (int i = 0; i < 64; ++i) {
    Aimed a = aim(g, tris[i]);
    DoubleHit x = moller_double(a.ray, tris[i]);
    ASSERT_TRUE(x.hit);
    a.ray.tnear = static_cast<float>(0.999 * x.t);
    a.ray.tfar = static_cast<float>(1.001 * x.t);
    rays.push_back(a.ray);
    expected.push_back(x);
  }
  for (bool robust : {true, false}) {
    const embree::EmbreeScene es(device(), s, embree::reference_callbacks(), embree::BuildOptions{robust});
    for (EntryPoint e : kAllEntryPoints) {
      const TraceResult all = run(es, batch_of(rays), Query::kAll, e);
      Errors err;
      std::vector<int> found(rays.size(), 0);
      for (const HitRecord& r : all.all) {
        if (r.id != static_cast<std::int32_t>(r.ray)) continue;  // another triangle inside the window
        ++found[r.ray];
        const DoubleHit& x = expected[r.ray];
        err.add(x, r.t, r.u, r.v, r.ng, normal_double(tris[r.ray]));
        EXPECT_EQ(r.sub, -1);
      }
      for (std::size_t i = 0; i < rays.size(); ++i)
        EXPECT_EQ(found[i], 1) << where(e, robust) << " seed " << kUvSeed << " ray " << i << " " << describe(rays[i])
                               << " " << describe(tris[i]);
      // u weights v1 and v2 weights v: a swapped or 1 − u convention would be off by O(1).
      // Measured: t within 4 ulps of the double result, (u, v) within 7e-7, Ng within 3e-7.
      EXPECT_LT(err.uv, 4e-6) << where(e, robust);
      EXPECT_LE(err.t, 16) << where(e, robust);
      EXPECT_LT(err.ng_angle, 2e-6) << where(e, robust);  // same direction: Ng = (v1 − v0) × (v2 − v0)
      EXPECT_LT(err.ng_length, 2e-6) << where(e, robust);
      if (e == EntryPoint::k1 || e == EntryPoint::k16)
        std::printf("triangles, %s: max |t − t_double| %lld ulps, |uv − uv_double| %.3g, Ng direction %.3g, length %.3g\n",
                    where(e, robust).c_str(), static_cast<long long>(err.t), err.uv, err.ng_angle, err.ng_length);
    }
  }
}

TEST(EmbreeTriangles, NativeQuadsMatchDoubleMollerOnBothHalves) {
  Rng g{kUvSeed + 1};
  Scene s;
  std::vector<Quad> quads;
  std::vector<Ray> rays;
  std::vector<DoubleHit> expected;
  std::vector<int> halves;
  for (int i = 0; i < 64; ++i) {
    // Planar or not: Embree's quad is its two triangles either way.
    Quad q;
    for (;;) {
      q = Quad{uniform3(g, -4, 4), uniform3(g, -4, 4), uniform3(g, -4, 4), uniform3(g, -4, 4)};
      const Triangle h0 = quad_half(q, 0), h1 = quad_half(q, 1);
      if (glm::length(normal_double(h0)) > 4.0 && glm::length(normal_double(h1)) > 4.0) break;
    }
    const int half = i % 2;
    Aimed a = aim(g, quad_half(q, half));
    int got_half = -1;
    DoubleHit x = quad_double(a.ray, q, &got_half);
    const DoubleHit other = moller_double(a.ray, quad_half(q, 1 - half));
    if (!x.hit || got_half != half || (other.hit && std::fabs(other.t - x.t) < 0.01 * x.t)) {
      --i;  // the other half is in front or too near along the ray: draw again
      continue;
    }
    a.ray.tnear = static_cast<float>(0.999 * x.t);
    a.ray.tfar = static_cast<float>(1.001 * x.t);
    quads.push_back(q);
    s.add(q);
    rays.push_back(a.ray);
    expected.push_back(x);
    halves.push_back(half);
  }
  for (bool robust : {true, false}) {
    const embree::EmbreeScene es(device(), s, embree::reference_callbacks(), embree::BuildOptions{robust});
    for (EntryPoint e : kAllEntryPoints) {
      const TraceResult all = run(es, batch_of(rays), Query::kAll, e);
      Errors err[2];
      std::vector<int> found(rays.size(), 0);
      for (const HitRecord& r : all.all) {
        if (r.id != static_cast<std::int32_t>(r.ray)) continue;
        ++found[r.ray];
        const int half = halves[r.ray];
        err[half].add(expected[r.ray], r.t, r.u, r.v, r.ng, normal_double(quad_half(quads[r.ray], half)));
      }
      for (std::size_t i = 0; i < rays.size(); ++i)
        EXPECT_EQ(found[i], 1) << where(e, robust) << " seed " << kUvSeed + 1 << " ray " << i << " "
                               << describe(rays[i]) << " " << describe(quads[i]);
      for (int half : {0, 1}) {
        // Measured: t within 2 ulps, (u, v) within 7e-7, Ng within 5e-7; a wrong half mapping is O(1).
        EXPECT_LT(err[half].uv, 4e-6) << where(e, robust) << " half " << half;
        EXPECT_LE(err[half].t, 16) << where(e, robust) << " half " << half;
        EXPECT_LT(err[half].ng_angle, 2e-6) << where(e, robust) << " half " << half;  // the hit half's normal
        EXPECT_LT(err[half].ng_length, 2e-6) << where(e, robust) << " half " << half;
        if (e == EntryPoint::k1 || e == EntryPoint::k16)
          std::printf("quads half %d, %s: max |t − t_double| %lld ulps, |uv − uv_double| %.3g, Ng direction %.3g, length %.3g\n",
                      half, where(e, robust).c_str(), static_cast<long long>(err[half].t), err[half].uv,
                      err[half].ng_angle, err[half].ng_length);
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Meshes: every face reports the mesh's id and its face index

TEST(EmbreeTriangles, MeshFacesReportMeshIdAndFaceIndex) {
  // An octahedron with shared vertices (id 1) between a box (id 0) and a standalone triangle (id 2).
  Mesh octa;
  octa.vertices = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  octa.faces = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  Scene s;
  s.add(Box{{10, 10, 10}, {11, 11, 11}});
  const std::int32_t mesh_id = s.add(octa);
  const std::int32_t tri_id = s.add(Triangle{{-5, -5, -5}, {-4, -5, -5}, {-5, -4, -5}});
  ASSERT_EQ(s.triangles.size(), 9u);
  // From the centre outwards through each face's centroid: that face alone, at t = 1 (direction =
  // centroid), with an outward normal (the faces wind counter-clockwise seen from outside).
  std::vector<Ray> rays;
  for (const auto& f : octa.faces) {
    const glm::vec3 c = (octa.vertices[f[0]] + octa.vertices[f[1]] + octa.vertices[f[2]]) / 3.0f;
    rays.push_back(make_ray({0, 0, 0}, c));
  }
  rays.push_back(make_ray({-4.75f, -4.75f, 0}, {0, 0, -1}));  // the standalone triangle
  for (bool robust : {true, false}) {
    const embree::EmbreeScene es(device(), s, embree::reference_callbacks(), embree::BuildOptions{robust});
    for (EntryPoint e : kAllEntryPoints) {
      const TraceResult c = run(es, batch_of(rays), Query::kClosest, e);
      for (std::size_t f = 0; f < octa.faces.size(); ++f) {
        ASSERT_EQ(c.hits.status[f], kHit) << where(e, robust) << " face " << f;
        EXPECT_EQ(c.hits.id[f], mesh_id) << where(e, robust);
        EXPECT_EQ(c.hits.sub[f], static_cast<std::int32_t>(f)) << where(e, robust);
        EXPECT_LE(ulps(c.hits.t[f], 1.0f), kNativeUlps) << where(e, robust);
        const glm::vec3 ng{c.hits.ng[0][f], c.hits.ng[1][f], c.hits.ng[2][f]};
        EXPECT_GT(glm::dot(ng, rays[f].dir), 0.0f) << where(e, robust) << " face " << f;  // outward
        EXPECT_NEAR(c.hits.u[f], 1.0f / 3.0f, 1e-6f);
        EXPECT_NEAR(c.hits.v[f], 1.0f / 3.0f, 1e-6f);
      }
      const std::size_t last = octa.faces.size();
      EXPECT_EQ(c.hits.id[last], tri_id) << where(e, robust);
      EXPECT_EQ(c.hits.sub[last], -1) << where(e, robust);
      EXPECT_LE(ulps(c.hits.t[last], 5.0f), kNativeUlps) << where(e, robust);
      // The ray through face 0's centroid, extended through the whole octahedron: face 0 at t = 1 and
      // the opposite face 6 (−x, −y, −z) at t = −1.
      const TraceResult all = run(es, batch_of({make_ray({0, 0, 0}, rays[0].dir, -10, 10)}), Query::kAll, e);
      ASSERT_EQ(all.all.size(), 2u) << where(e, robust);
      EXPECT_EQ(all.all[0].sub, 6);
      EXPECT_EQ(all.all[1].sub, 0);
      EXPECT_EQ(all.all[0].id, mesh_id);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Mixed user (boxes) and native (triangles, quads) geometry against brute force

Scene mixed_scene(std::uint64_t seed) {
  Rng g{seed};
  Scene s;
  for (int i = 0; i < 30; ++i) {
    const glm::vec3 c = uniform3(g, -6, 6), h = uniform3(g, 0.05f, 1.0f);
    s.add(Box{c - h, c + h});
    const glm::vec3 p = uniform3(g, -6, 6);
    s.add(Triangle{p, p + uniform3(g, -2, 2), p + uniform3(g, -2, 2)});
    if (i % 3 == 0) {
      const glm::vec3 a = uniform3(g, -1.5f, 1.5f), b = uniform3(g, -1.5f, 1.5f);
      const glm::vec3 q = uniform3(g, -6, 6);
      s.add(Quad{q, q + a, q + a + b + uniform3(g, -0.2f, 0.2f), q + b});
    }
    if (i % 10 == 0) {
      Mesh m;  // a tetrahedron
      const glm::vec3 o = uniform3(g, -6, 6);
      m.vertices = {o, o + glm::vec3(1.5f, 0, 0), o + glm::vec3(0, 1.5f, 0), o + glm::vec3(0, 0, 1.5f)};
      m.faces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
      s.add(m);
    }
  }
  return s;
}

std::vector<Ray> mixed_rays(std::uint64_t seed, std::size_t n) {
  Rng g{seed};
  std::vector<Ray> rays(n);
  for (std::size_t i = 0; i < n; ++i) {
    Ray r;
    r.org = uniform3(g, -12, 12);
    r.dir = uniform3(g, -6, 6) - r.org;
    const int kind = g.below(8);
    if (kind == 0) r.dir[g.below(3)] = 0.0f;
    if (kind == 1) r.org = uniform3(g, -6, 6);  // starts among the primitives
    if (kind == 2) {
      r.org = uniform3(g, -6, 6);
      r.tnear = g.uniform(-2, 0);  // reaches behind the origin
    }
    if (kind == 3) r.tfar = g.uniform(0.2f, 1.0f);
    rays[i] = r;
  }
  return rays;
}

// One brute-force hit with how far inside its primitive's edges it is (boxes: exact, margin 1).
struct BruteHit {
  std::int32_t id, sub;
  double t, margin;
};

std::vector<BruteHit> brute_force(const Scene& s, const Ray& r) {
  std::vector<BruteHit> out;
  for (std::size_t i = 0; i < s.boxes.size(); ++i) {
    const ref::ExactHit h = ref::box(r, s.boxes.items[i]);
    if (h.status == kHit) out.push_back({s.boxes.ids[i], -1, h.t, 1.0});
  }
  // Triangles and quad halves within 1e-4 of their edges and of the segment count as possible hits.
  auto near_hit = [&](const DoubleHit& h) {
    return h.plane && std::isfinite(h.t) && h.margin > -1e-4 && h.t >= r.tnear - 1e-4 * (1.0 + std::fabs(h.t)) &&
           h.t <= r.tfar + 1e-4 * (1.0 + std::fabs(h.t));
  };
  for (std::size_t i = 0; i < s.triangles.size(); ++i) {
    const DoubleHit h = moller_double(r, s.triangles.items[i]);
    if (near_hit(h)) out.push_back({s.triangles.ids[i], s.triangles.subs[i], h.t, h.margin});
  }
  for (std::size_t i = 0; i < s.quads.size(); ++i)
    for (int half : {0, 1}) {
      const DoubleHit h = moller_double(r, quad_half(s.quads.items[i], half));
      if (near_hit(h)) out.push_back({s.quads.ids[i], -1, h.t, h.margin});
    }
  return out;
}

constexpr std::uint64_t kMixedSceneSeed = 0x7a1e0010, kMixedRaySeed = 0x7a1e0011;

TEST(EmbreeTriangles, MixedSceneAgreesWithBruteForceAtEveryEntryPoint) {
  const Scene s = mixed_scene(kMixedSceneSeed);
  const std::vector<Ray> rays = mixed_rays(kMixedRaySeed, 2000);
  const RayBatch batch = batch_of(rays);
  std::vector<std::vector<BruteHit>> brute(rays.size());
  for (std::size_t i = 0; i < rays.size(); ++i) brute[i] = brute_force(s, rays[i]);
  const std::set<std::int32_t> box_ids(s.boxes.ids.begin(), s.boxes.ids.end());
  for (bool robust : {true, false}) {
    const embree::EmbreeScene es(device(), s, embree::reference_callbacks(), embree::BuildOptions{robust});
    ASSERT_TRUE(es.unrepresentable().empty());
    const TraceResult closest1 = run(es, batch, Query::kClosest, EntryPoint::k1);
    std::size_t native_closest = 0, checked = 0, failures = 0;
    for (EntryPoint e : kAllEntryPoints) {
      const TraceResult c = run(es, batch, Query::kClosest, e);
      const TraceResult any = run(es, batch, Query::kAny, e);
      const TraceResult all = run(es, batch, Query::kAll, e);
      const TraceResult count = run(es, batch, Query::kCount, e);
      std::vector<std::vector<HitRecord>> lists(rays.size());
      for (const HitRecord& r : all.all) lists[r.ray].push_back(r);
      std::size_t t_differs = 0;
      for (std::size_t i = 0; i < rays.size() && failures < 10; ++i) {
        const std::string at = where(e, robust) + " seed " + std::to_string(kMixedRaySeed) + " ray " +
                               std::to_string(i) + " " + describe(rays[i]);
        // Same answer at every entry point: status and primitive exactly, t within rounding (the
        // reciprocal Embree refines differs between its SSE, AVX2 and AVX-512 code paths).
        EXPECT_EQ(c.hits.status[i], closest1.hits.status[i]) << at;
        EXPECT_EQ(c.hits.id[i], closest1.hits.id[i]) << at;
        EXPECT_EQ(c.hits.sub[i], closest1.hits.sub[i]) << at;
        EXPECT_LE(ulps(c.hits.t[i], closest1.hits.t[i]), kNativeUlps) << at;
        t_differs += c.hits.t[i] != closest1.hits.t[i];
        EXPECT_EQ(any.hits.status[i], c.hits.status[i]) << at;
        EXPECT_EQ(count.hits.count[i], static_cast<int>(lists[i].size())) << at;

        // Against brute force, away from edges: a hit well inside (margin > 1e-4) must be reported,
        // one well outside must not; the closest must be the brute-force closest unless two are
        // within rounding of each other.
        const std::vector<BruteHit>& bf = brute[i];
        std::set<std::pair<std::int32_t, std::int32_t>> got;
        for (const HitRecord& h : lists[i]) got.insert({h.id, h.sub});
        for (const BruteHit& b : bf) {
          const bool inside = b.margin > 1e-4 && b.t >= rays[i].tnear + 1e-4 * std::fabs(b.t) &&
                              b.t <= rays[i].tfar - 1e-4 * std::fabs(b.t) && std::fabs(b.t) > 1e-4;
          if (!inside) continue;
          ++checked;
          if (!got.count({b.id, b.sub})) {
            ++failures;
            ADD_FAILURE() << at << ": missing id " << b.id << " sub " << b.sub << " t " << b.t;
          }
        }
        for (const HitRecord& h : lists[i]) {
          const bool known = std::any_of(bf.begin(), bf.end(), [&](const BruteHit& b) {
            return b.id == h.id && b.sub == h.sub && std::fabs(b.t - h.t) <= 1e-4 * (1.0 + std::fabs(b.t));
          });
          if (!known) {
            ++failures;
            ADD_FAILURE() << at << ": reported " << describe(h) << " is no brute-force hit";
          }
        }
        if (c.hits.status[i] == kHit && (c.hits.id[i] != lists[i].front().id || c.hits.sub[i] != lists[i].front().sub)) {
          ++failures;
          ADD_FAILURE() << at << ": closest is not the first of all hits";
        }
        native_closest += c.hits.status[i] == kHit && !box_ids.count(c.hits.id[i]);
      }
      std::printf("mixed scene, %s: closest t differs bitwise from entry 1 on %zu of %zu rays\n",
                  where(e, robust).c_str(), t_differs, rays.size());
    }
    EXPECT_GT(checked, rays.size());   // the comparison is not vacuous
    EXPECT_GT(native_closest, 5 * rays.size() / 10);  // native primitives win many closest hits (all five entry points)
  }
}

// ---------------------------------------------------------------------------------------------
// Primitives Embree cannot hold, degenerate ones, quads with a collinear half

TEST(EmbreeTriangles, UnrepresentableTrianglesAndQuadsAreListed) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  Scene s;
  s.add(Triangle{{0, 0, 1}, {1, 0, 1}, {0, 1, 1}});                        // 0: fine
  s.add(Triangle{{0, 0, 2}, {1, 0, 2}, {0, 1, 2e19f}});                    // 1: beyond 1.844e18
  s.add(Triangle{{0, 0, 3}, {nan, 0, 3}, {0, 1, 3}});                      // 2: degenerate (NaN): not listed
  s.add(Triangle{{0, 0, 4}, {1, 1, 4}, {2, 2, 4}});                        // 3: collinear: not listed
  s.add(Quad{{0, 0, 5}, {1, 0, 5}, {1, 1, 5}, {0, 1, -1e19f}});            // 4: beyond the range
  s.add(Quad{{0, 0, 6}, {1, 0, 6}, {1, 1, 6}, {0, 1, 6}});                 // 5: fine
  Mesh m;                                                                   // 6: one face out of range
  m.vertices = {{0, 0, 7}, {1, 0, 7}, {0, 1, 7}, {0, 0, -3e18f}};
  m.faces = {{0, 1, 2}, {0, 1, 3}};
  s.add(m);
  for (const embree::CallbackTable* table : {&embree::reference_callbacks(), &double_callbacks()}) {
    const embree::EmbreeScene es(device(), s, *table);
    std::vector<std::tuple<std::int32_t, PrimitiveType, std::int32_t>> listed;
    for (const embree::Unrepresentable& u : es.unrepresentable()) {
      listed.emplace_back(u.id, u.type, u.index);
      EXPECT_FALSE(u.reason.empty());
    }
    EXPECT_EQ(listed, (std::vector<std::tuple<std::int32_t, PrimitiveType, std::int32_t>>{
                          {1, PrimitiveType::kTriangle, 1},
                          {4, PrimitiveType::kQuad, 0},
                          {6, PrimitiveType::kTriangle, 5}}))
        << table->name;
    // Up the line x = y = 0.25 the representable ones are hit: triangle 0, quad 5, mesh face 0. The
    // line crosses the collinear triangle 3's segment at (0.25, 0.25, 4): the library misses a
    // collinear triangle, and the oracle leaves it out.
    for (EntryPoint e : kAllEntryPoints) {
      const TraceResult all = run(es, batch_of({make_ray({0.25f, 0.25f, 0}, {0, 0, 1})}), Query::kAll, e);
      std::vector<std::pair<std::int32_t, std::int32_t>> got;
      for (const HitRecord& h : all.all) got.emplace_back(h.id, h.sub);
      EXPECT_EQ(got, (std::vector<std::pair<std::int32_t, std::int32_t>>{{0, -1}, {5, -1}, {6, 0}}))
          << table->name << " entry " << embree::entry_point_name(e);
    }
  }
}

TEST(EmbreeTriangles, QuadWithACollinearHalfIsTracedAsItsOtherHalf) {
  Scene s;
  // Quad 0: v2 = v3, so half 1 (v2, v3, v1) is collinear and half 0 (v0, v1, v3) is the triangle
  // (0,0) (2,0) (0,2) at z = 1, quad (u, v) = (x/2, y/2) there.
  s.add(Quad{{0, 0, 1}, {2, 0, 1}, {0, 2, 1}, {0, 2, 1}});
  // Quad 1: v0 = v1, so half 0 is collinear; half 1 = (v2, v3, v1) = (2,2) (0,2) (0,0) at z = 2. At
  // (x, y) the barycentrics of v3 and v1 are u' = (y − x)/2 and v' = 1 − y/2, so at (0.5, 1.25)
  // u' = v' = 0.375 and quad (u, v) = (1 − u', 1 − v') = (0.625, 0.625).
  s.add(Quad{{0, 0, 2}, {0, 0, 2}, {2, 2, 2}, {0, 2, 2}});
  const std::vector<Ray> rays = {make_ray({0.5f, 1, 0}, {0, 0, 1}), make_ray({0.5f, 1.25f, 3}, {0, 0, -1})};
  for (bool robust : {true, false}) {
    const embree::EmbreeScene es(device(), s, embree::reference_callbacks(), embree::BuildOptions{robust});
    EXPECT_NE(es.quad_half_geom_id(), RTC_INVALID_GEOMETRY_ID);
    EXPECT_TRUE(es.unrepresentable().empty());
    for (EntryPoint e : kAllEntryPoints) {
      const TraceResult c = run(es, batch_of(rays), Query::kClosest, e);
      EXPECT_EQ(c.hits.id[0], 0) << where(e, robust);
      EXPECT_EQ(c.hits.sub[0], -1) << where(e, robust);
      EXPECT_LE(ulps(c.hits.t[0], 1.0f), kNativeUlps) << where(e, robust);
      EXPECT_NEAR(c.hits.u[0], 0.25f, 1e-6f) << where(e, robust);
      EXPECT_NEAR(c.hits.v[0], 0.5f, 1e-6f) << where(e, robust);
      EXPECT_GT(c.hits.ng[2][0], 0.0f) << where(e, robust);  // (2,0,0) × (0,2,0)
      EXPECT_EQ(c.hits.id[1], 1) << where(e, robust);
      EXPECT_LE(ulps(c.hits.t[1], 1.0f), kNativeUlps) << where(e, robust);
      EXPECT_NEAR(c.hits.u[1], 0.625f, 1e-6f) << where(e, robust);
      EXPECT_NEAR(c.hits.v[1], 0.625f, 1e-6f) << where(e, robust);
      EXPECT_GT(c.hits.ng[2][1], 0.0f) << where(e, robust);  // (v3 − v2) × (v1 − v2) = (−2,0,0) × (−2,−2,0)
      // Each ray crosses both quads, inside the valid halves.
      const TraceResult all = run(es, batch_of(rays), Query::kAll, e);
      ASSERT_EQ(all.all.size(), 4u) << where(e, robust);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The user-geometry path: a given triangle / quad test inside Embree's BVH

TEST(EmbreeTriangles, CallbackTrianglesRunTheGivenTest) {
  const Scene s = mixed_scene(kMixedSceneSeed);
  const std::vector<Ray> rays = mixed_rays(kMixedRaySeed + 1, 2000);
  const RayBatch batch = batch_of(rays);
  const embree::EmbreeScene es(device(), s, double_callbacks());
  EXPECT_FALSE(es.is_native(PrimitiveType::kTriangle));
  EXPECT_FALSE(es.is_native(PrimitiveType::kQuad));
  const TraceResult closest1 = run(es, batch, Query::kClosest, EntryPoint::k1);
  const TraceResult all1 = run(es, batch, Query::kAll, EntryPoint::k1);
  // The callbacks compute the hit, so every entry point gives identical bits.
  for (EntryPoint e : kAllEntryPoints) {
    embree::TraceStats stats;
    const TraceResult c = run(es, batch, Query::kClosest, e, &stats);
    EXPECT_EQ(stats.native_candidates, 0u);
    const TraceResult all = run(es, batch, Query::kAll, e);
    for (std::size_t i = 0; i < rays.size(); ++i) {
      ASSERT_EQ(c.hits.status[i], closest1.hits.status[i]) << "entry " << embree::entry_point_name(e) << " ray " << i;
      ASSERT_EQ(c.hits.t[i], closest1.hits.t[i]) << "entry " << embree::entry_point_name(e) << " ray " << i;
      ASSERT_EQ(c.hits.id[i], closest1.hits.id[i]);
      ASSERT_EQ(c.hits.sub[i], closest1.hits.sub[i]);
      ASSERT_EQ(c.hits.u[i], closest1.hits.u[i]);
    }
    ASSERT_EQ(all.all.size(), all1.all.size()) << "entry " << embree::entry_point_name(e);
  }
  // And the closest hit is exactly the callback's own answer on the nearest primitive (brute force
  // over the callbacks, ties by (t, id, sub)).
  std::size_t hits = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    std::tuple<float, std::int32_t, std::int32_t> best{std::numeric_limits<float>::infinity(), -1, -1};
    embree::UserHit h;
    for (std::size_t k = 0; k < s.boxes.size(); ++k) {
      const ref::ExactHit x = ref::box(rays[i], s.boxes.items[k]);
      if (x.status == kHit) best = std::min(best, std::make_tuple(x.t, s.boxes.ids[k], -1));
    }
    for (std::size_t k = 0; k < s.triangles.size(); ++k)
      if (double_triangle_fn(rays[i], &s.triangles.items[k], h))
        best = std::min(best, std::make_tuple(h.t, s.triangles.ids[k], s.triangles.subs[k]));
    for (std::size_t k = 0; k < s.quads.size(); ++k)
      if (double_quad_fn(rays[i], &s.quads.items[k], h)) best = std::min(best, std::make_tuple(h.t, s.quads.ids[k], -1));
    const bool hit = std::get<1>(best) >= 0;
    hits += hit;
    ASSERT_EQ(closest1.hits.status[i], hit ? kHit : kMiss) << "seed " << kMixedRaySeed + 1 << " " << describe(rays[i]);
    if (hit) {
      EXPECT_EQ(closest1.hits.t[i], std::get<0>(best)) << describe(rays[i]);
      EXPECT_EQ(closest1.hits.id[i], std::get<1>(best)) << describe(rays[i]);
      EXPECT_EQ(closest1.hits.sub[i], std::get<2>(best)) << describe(rays[i]);
    }
  }
  EXPECT_GT(hits, rays.size() / 5);
}

TEST(EmbreeTriangles, InvalidRaysAreNotTracedAgainstTriangles) {
  const Scene s = column_scene();
  const embree::EmbreeScene es(device(), s, embree::reference_callbacks());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<Ray> rays = {make_ray({nan, kY0, 0}, {0, 0, 1}), make_ray({kX0, kY0, 0}, {0, 0, 1}, 3, 2),
                                 make_ray({kX0, kY0, 0}, {0, 0, 1})};
  for (EntryPoint e : kAllEntryPoints)
    for (Query q : {Query::kClosest, Query::kAny, Query::kAll, Query::kCount}) {
      const TraceResult r = run(es, batch_of(rays), q, e);
      EXPECT_EQ(r.hits.status[0], kInvalid);
      EXPECT_EQ(r.hits.status[1], kInvalid);
      EXPECT_EQ(r.hits.status[2], kHit);
      for (const HitRecord& h : r.all) EXPECT_EQ(h.ray, 2u);
    }
}

}  // namespace
}  // namespace isect
