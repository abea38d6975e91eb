// Tests of the Embree oracle for spheres (embree_ref/, docs/embree.md "Spheres"): native
// RTC_GEOMETRY_TYPE_SPHERE_POINT geometry in a hand-built mixed scene (two spheres and a box)
// through every entry point and query mode, answers derived by hand; Embree's own conventions
// measured on the raw API (both roots reach the filter, a tangent root twice, closed at tnear,
// an origin on the surface hits at t = 0, from inside the exit root); the oracle against the
// exact reference (ref::sphere) on the sphere distributions, with the disagreements the exact
// reference adjudicates counted by how close to tangency or to a bound they are. Randomized tests
// use fixed seeds and print them on failure.
#include "isect/embree/oracle.h"

#include <embree3/rtcore.h>
#include <glm/vec3.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "isect/raygen_sphere.h"
#include "isect/reference.h"

namespace isect {
namespace {

using embree::EntryPoint;
using embree::kAllEntryPoints;

constexpr float kNan = std::numeric_limits<float>::quiet_NaN();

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

TraceResult run(const embree::EmbreeScene& es, const RayBatch& rays, Query q, EntryPoint e) {
  TraceResult out;
  embree::trace(es, rays, TraceRequest{q, kAllFields}, e, out);
  return out;
}

std::string hex(float f) {
  char b[40];
  std::snprintf(b, sizeof b, "%a", static_cast<double>(f));
  return b;
}
std::string hex(const glm::vec3& v) {
  std::string s(1, '(');
  s += hex(v.x);
  s += ',';
  s += hex(v.y);
  s += ',';
  s += hex(v.z);
  s += ')';
  return s;
}
std::string describe(const Ray& r, const Sphere& s) {
  return "ray org " + hex(r.org) + " dir " + hex(r.dir) + " [" + hex(r.tnear) + "," + hex(r.tfar) + "] sphere " +
         hex(s.center) + " r " + hex(s.radius);
}

/// Expected closest hit and records of one ray in the hand-built scene.
struct Expect {
  Ray ray;
  HitStatus status;
  float t;
  int id, sub;
  glm::vec3 ng;
  std::vector<std::pair<float, std::pair<int, int>>> all;  // (t, (id, sub)) in order
};

TEST(EmbreeSphere, HandBuiltSceneAtEveryEntryPointAndQuery) {
  Scene scene;
  ASSERT_EQ(scene.add(Sphere{{0, 0, 0}, 1.0f}), 0);
  ASSERT_EQ(scene.add(Sphere{{5, 0, 0}, 2.0f}), 1);
  ASSERT_EQ(scene.add(Box{{10, -1, -1}, {11, 1, 1}}), 2);
  ASSERT_EQ(scene.add(Sphere{{0, 0, 0}, -1.0f}), 3);  // degenerate: left out, never hit
  const embree::EmbreeScene es(device(), scene, embree::reference_callbacks());
  EXPECT_TRUE(es.unrepresentable().empty());
  EXPECT_TRUE(es.is_native(PrimitiveType::kSphere));
  const float after2 = std::nextafter(2.0f, 3.0f);
  const std::vector<Expect> cases = {
      // Through sphere 0: roots 2 (in) and 4 (out).
      {make_ray({0, 0, -3}, {0, 0, 1}), kHit, 2, 0, 0, {0, 0, -1}, {{2.f, {0, 0}}, {4.f, {0, 1}}}},
      // Along x through both spheres and the box: 2, 4 (sphere 0), 6, 10 (sphere 1), 13 (box).
      {make_ray({-3, 0, 0}, {1, 0, 0}), kHit, 2, 0, 0, {-1, 0, 0},
       {{2.f, {0, 0}}, {4.f, {0, 1}}, {6.f, {1, 0}}, {10.f, {1, 1}}, {13.f, {2, -1}}}},
      // From the centre: only the exit root.
      {make_ray({0, 0, 0}, {0, 1, 0}), kHit, 1, 0, 1, {0, 1, 0}, {{1.f, {0, 1}}}},
      // From the surface outward: the root at t = 0 is the exit root.
      {make_ray({0, 0, -1}, {0, 0, -1}), kHit, 0, 0, 1, {0, 0, -1}, {{0.f, {0, 1}}}},
      // Tangent at (1, 0, 0): one root, reported once.
      {make_ray({1, 0, -3}, {0, 0, 1}), kHit, 3, 0, 0, {1, 0, 0}, {{3.f, {0, 0}}}},
      // tnear exactly at the entry root, and one ulp after it.
      {make_ray({0, 0, -3}, {0, 0, 1}, 2.0f), kHit, 2, 0, 0, {0, 0, -1}, {{2.f, {0, 0}}, {4.f, {0, 1}}}},
      {make_ray({0, 0, -3}, {0, 0, 1}, after2), kHit, 4, 0, 1, {0, 0, 1}, {{4.f, {0, 1}}}},
      // tfar exactly at the entry root.
      {make_ray({0, 0, -3}, {0, 0, 1}, 0.0f, 2.0f), kHit, 2, 0, 0, {0, 0, -1}, {{2.f, {0, 0}}}},
      // Behind the origin.
      {make_ray({0, 0, 3}, {0, 0, 1}), kMiss, 0, -1, -1, {0, 0, 0}, {}},
      // tnear < 0: the segment [−5, 5] from the centre meets both roots −1 (in) and 1 (out).
      {make_ray({0, 0, 0}, {0, 0, 1}, -5.0f, 5.0f), kHit, -1, 0, 0, {0, 0, -1}, {{-1.f, {0, 0}}, {1.f, {0, 1}}}},
      // Invalid.
      {make_ray({kNan, 0, 0}, {0, 0, 1}), kInvalid, 0, -1, -1, {0, 0, 0}, {}},
  };
  std::vector<Ray> rays;
  for (const Expect& e : cases) rays.push_back(e.ray);
  const RayBatch batch = batch_of(rays);
  for (EntryPoint ep : kAllEntryPoints) {
    SCOPED_TRACE(std::string("entry ") + std::string(embree::entry_point_name(ep)));
    const TraceResult closest = run(es, batch, Query::kClosest, ep);
    const TraceResult any = run(es, batch, Query::kAny, ep);
    const TraceResult all = run(es, batch, Query::kAll, ep);
    const TraceResult count = run(es, batch, Query::kCount, ep);
    for (std::size_t i = 0; i < cases.size(); ++i) {
      const Expect& e = cases[i];
      SCOPED_TRACE("case " + std::to_string(i));
      ASSERT_EQ(closest.hits.status[i], e.status);
      ASSERT_EQ(any.hits.status[i], e.status);
      if (e.status != kHit) continue;
      EXPECT_EQ(closest.hits.t[i], e.t);
      EXPECT_EQ(closest.hits.id[i], e.id);
      EXPECT_EQ(closest.hits.sub[i], e.sub);
      for (int a = 0; a < 3; ++a) EXPECT_NEAR(closest.hits.ng[a][i], e.ng[a], 1e-6f);
      EXPECT_EQ(count.hits.count[i], static_cast<int>(e.all.size()));
      std::vector<const HitRecord*> recs;
      for (const HitRecord& h : all.all)
        if (h.ray == i) recs.push_back(&h);
      ASSERT_EQ(recs.size(), e.all.size());
      for (std::size_t k = 0; k < recs.size(); ++k) {
        EXPECT_EQ(recs[k]->t, e.all[k].first) << k;
        EXPECT_EQ(recs[k]->id, e.all[k].second.first) << k;
        EXPECT_EQ(recs[k]->sub, e.all[k].second.second) << k;
      }
    }
  }
}

TEST(EmbreeSphere, UnrepresentableSpheresAreListed) {
  Scene scene;
  scene.add(Sphere{{1e19f, 0, 0}, 1.0f});
  scene.add(Sphere{{0, 0, 0}, 1e19f});
  scene.add(Sphere{{1.8e18f, 0, 0}, 1e17f});  // centre in range, centre + radius beyond it
  scene.add(Sphere{{0, 0, 0}, 1.0f});
  const embree::EmbreeScene es(device(), scene, embree::reference_callbacks());
  ASSERT_EQ(es.unrepresentable().size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(es.unrepresentable()[k].type, PrimitiveType::kSphere);
    EXPECT_EQ(es.unrepresentable()[k].id, k);
  }
  const TraceResult r = run(es, batch_of({make_ray({0, 0, -3}, {0, 0, 1})}), Query::kClosest, EntryPoint::k1);
  EXPECT_EQ(r.hits.id[0], 3);
}

// ---------------------------------------------------------------------------------------------
// Embree's own conventions, on the raw API (what docs/embree.md states).

struct RawHit {
  float t;
  glm::vec3 ng;
};
std::vector<RawHit>* g_raw = nullptr;

void raw_filter(const RTCFilterFunctionNArguments* a) {
  for (unsigned i = 0; i < a->N; ++i) {
    if (a->valid[i] != -1) continue;
    g_raw->push_back({RTCRayN_tfar(a->ray, a->N, i), glm::vec3(RTCHitN_Ng_x(a->hit, a->N, i),
                                                                RTCHitN_Ng_y(a->hit, a->N, i),
                                                                RTCHitN_Ng_z(a->hit, a->N, i))});
    a->valid[i] = 0;  // reject: traversal goes on and shows the next candidate
  }
}

/// Every candidate Embree's sphere test shows the filter for one ray, and its closest hit without a filter.
std::vector<RawHit> raw_candidates(const Ray& ray, float* closest_t) {
  std::vector<RawHit> out;
  for (int filtered = 0; filtered < 2; ++filtered) {
    RTCScene sc = rtcNewScene(device().get());
    RTCGeometry g = rtcNewGeometry(device().get(), RTC_GEOMETRY_TYPE_SPHERE_POINT);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 16, 1));
    vb[0] = 10.0f;
    vb[1] = vb[2] = 0.0f;
    vb[3] = 3.0f;
    if (filtered) rtcSetGeometryIntersectFilterFunction(g, raw_filter);
    rtcCommitGeometry(g);
    rtcAttachGeometry(sc, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(sc);
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh{};
    rh.ray.org_x = ray.org.x;
    rh.ray.org_y = ray.org.y;
    rh.ray.org_z = ray.org.z;
    rh.ray.dir_x = ray.dir.x;
    rh.ray.dir_y = ray.dir.y;
    rh.ray.dir_z = ray.dir.z;
    rh.ray.tnear = ray.tnear;
    rh.ray.tfar = ray.tfar;
    rh.ray.mask = ~0u;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    g_raw = &out;
    rtcIntersect1(sc, &ctx, &rh);
    g_raw = nullptr;
    if (!filtered) *closest_t = rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? -1.0f : rh.ray.tfar;
    rtcReleaseScene(sc);
  }
  return out;
}

TEST(EmbreeSphere, EmbreeConventionsMeasured) {
  // Sphere (10, 0, 0) radius 3. Through the centre from x = 5: roots 2 and 8, both shown to the
  // filter, Ng = p − c of length 3 (not normalized).
  float closest = 0;
  std::vector<RawHit> h = raw_candidates(make_ray({5, 0, 0}, {1, 0, 0}), &closest);
  ASSERT_EQ(h.size(), 2u);
  EXPECT_EQ(h[0].t, 2.0f);
  EXPECT_EQ(h[1].t, 8.0f);
  EXPECT_EQ(h[0].ng, glm::vec3(-3, 0, 0));
  EXPECT_EQ(h[1].ng, glm::vec3(3, 0, 0));
  EXPECT_EQ(closest, 2.0f);
  // Tangent (x = 13 … no: y = 3 at x = 10): the double root is shown twice at the same t.
  h = raw_candidates(make_ray({10, 3, -4}, {0, 0, 1}), &closest);
  ASSERT_EQ(h.size(), 2u);
  EXPECT_EQ(h[0].t, 4.0f);
  EXPECT_EQ(h[1].t, 4.0f);
  // tnear exactly at a root: the interval is closed there.
  h = raw_candidates(make_ray({5, 0, 0}, {1, 0, 0}, 2.0f), &closest);
  EXPECT_EQ(closest, 2.0f);
  // An origin on the surface: t = 0 is a hit (both ways).
  raw_candidates(make_ray({7, 0, 0}, {1, 0, 0}), &closest);
  EXPECT_EQ(closest, 0.0f);
  raw_candidates(make_ray({7, 0, 0}, {-1, 0, 0}), &closest);
  EXPECT_EQ(closest, 0.0f);
  // From inside: the exit root only.
  h = raw_candidates(make_ray({10, 0, 0}, {0, 0, 1}), &closest);
  ASSERT_EQ(h.size(), 1u);
  EXPECT_EQ(h[0].t, 3.0f);
}

// ---------------------------------------------------------------------------------------------
// Against the exact reference on the sphere distributions.

TEST(EmbreeSphere, AgreesWithTheExactReferenceAwayFromBoundaries) {
  const std::uint64_t seed = 31;
  const std::uint64_t spheres_per_dist = 24;
  for (gen::Dist d : gen::kAllDists) {
    int compared = 0, disagree = 0, disagree_benign = 0, t_far = 0;
    std::int64_t worst_benign_ulp = 0;
    for (std::uint64_t p = 0; p < spheres_per_dist; ++p) {
      const Sphere s = gen::sphere_for(d, seed, p);
      Scene scene;
      scene.add(s);
      const embree::EmbreeScene es(device(), scene, embree::reference_callbacks());
      if (!es.unrepresentable().empty()) continue;
      std::vector<Ray> rays;
      for (std::uint64_t k = 0; k < gen::kRaysPerPrimitive; ++k)
        rays.push_back(gen::sphere_ray(d, seed, p * gen::kRaysPerPrimitive + k, s));
      const EntryPoint ep = kAllEntryPoints[p % kAllEntryPoints.size()];
      const TraceResult got = run(es, batch_of(rays), Query::kClosest, ep);
      for (std::size_t i = 0; i < rays.size(); ++i) {
        const Ray& r = rays[i];
        const ref::ExactSphereHit x = ref::sphere(r, s);
        bool large = false;
        for (int a = 0; a < 3; ++a) large |= !(std::fabs(r.org[a]) <= 1.844e18f && std::fabs(r.dir[a]) <= 1.844e18f);
        if (x.status == kInvalid) {
          EXPECT_EQ(got.hits.status[i], kInvalid) << describe(r, s);
          continue;
        }
        if (large) continue;  // beyond Embree's ray range
        ++compared;
        // Benign: the line clearly through or clearly past (|gap| ≥ 2^-8), a bounded root well
        // inside the segment, a radius and distances where float keeps 16 bits of the radius.
        double dist = 0;
        for (int a = 0; a < 3; ++a) dist = std::max(dist, std::fabs(static_cast<double>(r.org[a]) - s.center[a]));
        const bool benign = std::fabs(x.gap) >= 0x1p-8 && dist < 64.0 * s.radius && s.radius > 0x1p-60f &&
                            s.radius < 0x1p60f && r.tnear == 0.0f && r.tfar == kMaxFloat &&
                            !(x.real_roots && std::fabs(x.t0) < 0x1p-8f * s.radius) &&
                            !(x.real_roots && std::fabs(x.t1) < 0x1p-8f * s.radius);
        const bool eh = got.hits.status[i] == kHit, rh = x.status == kHit;
        if (eh != rh) {
          ++disagree;
          if (benign) {
            ++disagree_benign;
            ADD_FAILURE() << gen::dist_name(d) << " seed " << seed << " sphere " << p << " ray " << i << ": Embree "
                          << (eh ? "hit" : "missed") << ", reference " << (rh ? "hit" : "missed") << ": "
                          << describe(r, s);
          }
          continue;
        }
        if (eh && rh && benign) {
          const std::int64_t u = std::llabs(ref::ulp_diff(got.hits.t[i], x.t));
          worst_benign_ulp = std::max(worst_benign_ulp, u);
          t_far += u > 64;
          EXPECT_EQ(got.hits.sub[i], x.sub) << describe(r, s);
        }
      }
    }
    std::printf("%-10s compared %4d, status differs %3d (benign %d), worst benign t error %lld ulp (%d > 64)\n",
                std::string(gen::dist_name(d)).c_str(), compared, disagree, disagree_benign,
                static_cast<long long>(worst_benign_ulp), t_far);
  }
}

TEST(EmbreeSphere, EntryPointsAgreeAwayFromTangency) {
  // Embree's single-ray and packet paths evaluate the sphere test with different arithmetic: on
  // near-tangent rays they may disagree (counted and printed); on lines clearly through or past
  // the sphere (|gap| ≥ 2^-8) and unbounded, every entry point gives the status of rtcIntersect1.
  const std::uint64_t seed = 5;
  std::vector<Sphere> spheres;
  for (gen::Dist d : {gen::Dist::kGrazing, gen::Dist::kInside, gen::Dist::kTargeted}) {
    Scene scene;
    std::vector<Ray> rays;
    spheres.clear();
    for (std::uint64_t p = 0; p < 8; ++p) {
      const Sphere s = gen::sphere_for(d, seed, p);
      scene.add(s);
      for (std::uint64_t k = 0; k < 32; ++k) {
        rays.push_back(gen::sphere_ray(d, seed, p * gen::kRaysPerPrimitive + k, s));
        spheres.push_back(s);
      }
    }
    const embree::EmbreeScene es(device(), scene, embree::reference_callbacks());
    const RayBatch batch = batch_of(rays);
    const TraceResult c1 = run(es, batch, Query::kClosest, EntryPoint::k1);
    int status_differs = 0, t_differs = 0;
    for (EntryPoint ep : kAllEntryPoints) {
      const TraceResult c = run(es, batch, Query::kClosest, ep);
      for (std::size_t i = 0; i < rays.size(); ++i) {
        if (c.hits.status[i] != c1.hits.status[i]) {
          ++status_differs;
          // The ray's own sphere decides whether this is near tangency (other spheres are far).
          // A bound at a root is the other boundary case (one ray in eight ends at one).
          const ref::ExactSphereHit x = ref::sphere(rays[i], spheres[i]);
          if (rays[i].tnear == 0.0f && rays[i].tfar == kMaxFloat)
            EXPECT_LT(std::fabs(x.gap), 0x1p-8) << gen::dist_name(d) << " entry " << embree::entry_point_name(ep)
                                              << " ray " << i << ": " << describe(rays[i], spheres[i]);
          continue;
        }
        if (c.hits.status[i] == kHit) t_differs += c.hits.t[i] != c1.hits.t[i];
      }
    }
    std::printf("%-10s vs rtcIntersect1 over the entry points: status differs %d, closest t differs %d\n",
                std::string(gen::dist_name(d)).c_str(), status_differs, t_differs);
  }
}

}  // namespace
}  // namespace isect
