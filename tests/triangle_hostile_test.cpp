// Hostile triangles and quads: zero area, collinear, repeated vertices, needles and slivers, huge
// (1e30) and tiny (1e-30) coordinates, coordinates near ±1.8e18, ±1.8e19 (√ of the float range)
// and ±3.4e38, NaN/inf vertices, subnormal coordinates. For every triangle and quad variant at
// every ISA, with FTZ/DAZ off and on, in every query mode and through the scalar entry points and
// the one-ray × M block: no crash, no NaN t, t within [tnear, tfar] on hits, (u, v) in [0, 1],
// degenerate primitives and invalid rays never hit, the query modes agree with each other, and
// every width gives the scalar width's bits (in the same floating-point environment).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "isect/dispatch.h"
#include "isect/embree/ftz.h"
#include "isect/io/describe.h"
#include "isect/quad.h"
#include "isect/triangle.h"
#include "isect/triangle_block.h"

namespace isect {
namespace {

using io::describe;

constexpr std::uint64_t kSeed = 0x4057113;
constexpr const char* kPolicies[] = {"moller", "pluecker", "watertight", "baldwin_weber", "moller_double"};
const float kNan = std::nanf("");
const float kInf = __builtin_huge_valf();

std::string hex(float x) {
  char b[40];
  std::snprintf(b, sizeof b, "%a", static_cast<double>(x));
  return b;
}
bool same_float(float a, float b) { return std::memcmp(&a, &b, 4) == 0; }

// --- The hostile primitives ------------------------------------------------------------------------

std::vector<Triangle> fixed_triangles() {
  const float big = 1e30f, tiny = 1e-30f, r18 = 1.8e18f, r19 = 1.8e19f, mx = 0x1.fffffep127f;
  const float sub = 0x1p-140f, sub2 = 0x1.8p-133f;
  return {
      // zero area, repeated vertices, collinear (exactly, and only in double)
      {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}},
      {{1, 2, 3}, {1, 2, 3}, {4, 5, 7}},
      {{1, 2, 3}, {4, 5, 7}, {4, 5, 7}},
      {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}},
      {{0, 0, 0}, {1, 1, 1}, {0x1p-20f, 0x1p-20f, 0x1p-20f}},
      {{0, 0, 0}, {1, 2, 3}, {-3, -6, -9}},
      {{big, big, big}, {big, big, big}, {-big, 0, 0}},
      // nearly collinear: not degenerate, but the float cross product can lose it
      {{0, 0, 0}, {1, 1, 1}, {2, 2, 0x1.000002p+1f}},
      {{0, 0, 0}, {1, 1, 0}, {0x1p24f, 0x1.000002p24f, 0}},
      // needles and slivers
      {{0, 0, 0}, {1, 0, 0}, {0x1p-23f, 0x1p-23f, 0}},
      {{0, 0, 0}, {1, 0, 0}, {0.5f, 0x1p-100f, 0}},
      {{-1, 0, 0}, {1, 0, 0}, {0, 0x1p-120f, 0x1p-122f}},
      {{0, 0, 0}, {0x1p40f, 0, 0}, {0x1p39f, 1, 0}},
      {{0, 0, 0}, {tiny, 0, 0}, {0, 1, 0}},
      // huge and tiny (the squares overflow or underflow float)
      {{big, 0, 0}, {0, big, 0}, {0, 0, big}},
      {{-big, -big, 0}, {big, -big, 0}, {0, big, big}},
      {{tiny, 0, 0}, {0, tiny, 0}, {0, 0, tiny}},
      {{tiny, tiny, 0}, {2 * tiny, tiny, 0}, {tiny, 2 * tiny, tiny}},
      {{big, 0, 0}, {0, tiny, 0}, {0, 0, 1}},
      // near √(float max) and near float max
      {{r18, 0, 0}, {0, r18, 0}, {0, 0, r18}},
      {{-r18, -r18, r18}, {r18, -r18, -r18}, {0, r18, 0}},
      {{r19, 0, 0}, {0, r19, 0}, {0, 0, r19}},
      {{-r19, r19, 0}, {r19, r19, 0}, {0, -r19, r19}},
      {{r19, r19, r19}, {r19, r19, -r19}, {-r19, r19, 0}},
      {{mx, 0, 0}, {0, mx, 0}, {0, 0, mx}},
      {{mx, mx, mx}, {-mx, mx, 0}, {0, -mx, -mx}},
      {{mx, 0, 0}, {-mx, 0, 0}, {0, mx, 0}},
      {{mx, mx, 0}, {mx, -mx, 0}, {mx, 0, mx}},
      {{0x1p127f, 0, 1}, {0x1.000002p127f, 0, 1}, {0x1p127f, 1, 1}},
      // NaN and inf
      {{kNan, 0, 0}, {1, 0, 0}, {0, 1, 0}},
      {{0, 0, 0}, {1, kNan, 0}, {0, 1, 0}},
      {{0, 0, 0}, {1, 0, 0}, {0, 1, kNan}},
      {{kInf, 0, 0}, {1, 0, 0}, {0, 1, 0}},
      {{0, 0, 0}, {1, -kInf, 0}, {0, 1, 0}},
      {{kInf, kInf, kInf}, {-kInf, 0, 0}, {0, kNan, 0}},
      // subnormal coordinates
      {{sub, 0, 0}, {0, sub, 0}, {0, 0, sub}},
      {{0, 0, 0}, {sub2, 0, 0}, {0, sub2, 0}},
      {{0x1p-149f, 0, 0}, {0, 0x1p-149f, 0}, {0, 0, 0x1p-148f}},
      {{sub, 0, 1}, {1, sub, 1}, {0, 1, 1}},
      {{0, 0, sub}, {1, 0, -sub}, {0, 1, sub2}},
      {{0x1p-126f, 0, 0}, {0, 0x1p-126f, 0}, {0, 0, sub}},
      // ordinary ones beside them, so the scenes mix
      {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}},
      {{-1, -1, 2}, {1, -1, 2}, {0, 1, 2}},
  };
}

/// A random triangle of the hostile kinds: coordinates drawn at one of the awkward magnitudes
/// (signs mixed), sometimes with a repeated or collinear vertex, a subnormal or a NaN/inf.
Triangle random_hostile(std::mt19937_64& rng) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f), unit(0.0f, 1.0f);
  std::uniform_int_distribution<int> kind(0, 9);
  const float mags[] = {1.0f, 1e30f, 1e-30f, 1.8e18f, 1.8e19f, 0x1.fffffep127f, 0x1p-130f, 1e-38f, 0x1p100f, 0x1p-100f};
  const float m = mags[kind(rng)];
  auto p = [&] { return glm::vec3(u(rng) * m, u(rng) * m, u(rng) * m); };
  Triangle t{p(), p(), p()};
  switch (kind(rng)) {
    case 0: t.v2 = t.v0; break;
    case 1: t.v2 = t.v0 + 2.0f * (t.v1 - t.v0); break;        // collinear up to rounding
    case 2: t.v2 = t.v0 + unit(rng) * (t.v1 - t.v0); break;  // a sliver
    case 3: t.v1[static_cast<int>(unit(rng) * 2.99f)] = 0x1p-140f; break;
    case 4: t.v2[static_cast<int>(unit(rng) * 2.99f)] = unit(rng) < 0.5f ? kNan : -kInf; break;
    case 5: t.v1 = t.v0 + glm::vec3(0x1p-149f, 0, 0); break;
    default: break;
  }
  return t;
}

std::vector<Triangle> hostile_triangles(std::uint64_t seed) {
  std::vector<Triangle> t = fixed_triangles();
  std::mt19937_64 rng(seed);
  for (int i = 0; i < 40; ++i) t.push_back(random_hostile(rng));
  return t;
}

/// Quads from the hostile triangles: (v0, v1, v2, v0 + v2 − v1), folded, bow-tie, a hostile half
/// beside an ordinary one, and all four corners equal.
std::vector<Quad> hostile_quads(const std::vector<Triangle>& tris) {
  std::vector<Quad> q;
  for (std::size_t i = 0; i < tris.size(); ++i) {
    const Triangle& t = tris[i];
    q.push_back(Quad{t.v0, t.v1, t.v2, t.v0 + (t.v2 - t.v1)});
    if (i % 3 == 0) q.push_back(Quad{t.v0, t.v2, t.v1, t.v0 - (t.v2 - t.v1)});     // bow-tie-ish
    if (i % 3 == 1) q.push_back(Quad{{0, 0, 0}, {1, 0, 0}, t.v1, {0, 1, 0}});      // one ordinary corner set
    if (i % 3 == 2) q.push_back(Quad{t.v0, t.v0, t.v0, t.v0});
  }
  return q;
}

// --- Rays ----------------------------------------------------------------------------------------

double magnitude(const Triangle& t) {
  double m = 0.0;
  for (const glm::vec3& v : {t.v0, t.v1, t.v2})
    for (int a = 0; a < 3; ++a)
      if (std::isfinite(v[a])) m = std::max(m, std::fabs(double(v[a])));
  return m > 0.0 ? m : 1.0;
}

/// Rays aimed at vertices, edge points and interior points (in double, rounded), with direction
/// lengths from 2^-140 to 1e30, origins on the triangle and far away, tnear/tfar at the target,
/// negative tnear, subnormal and zero direction components, and some invalid rays.
RayBatch hostile_rays(std::uint64_t seed, std::size_t n, const std::vector<Triangle>& tris) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), unit(0.0, 1.0);
  std::uniform_int_distribution<std::size_t> pick(0, tris.size() - 1);
  std::uniform_int_distribution<int> mode(0, 15);
  RayBatch rays(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Triangle& t = tris[pick(rng)];
    glm::dvec3 v[3] = {glm::dvec3(t.v0), glm::dvec3(t.v1), glm::dvec3(t.v2)};
    for (auto& x : v)
      for (int a = 0; a < 3; ++a)
        if (!std::isfinite(x[a])) x[a] = 0.0;
    const int a = static_cast<int>(unit(rng) * 2.999), b = (a + 1) % 3;
    double w1 = unit(rng), w2 = unit(rng);
    if (w1 + w2 > 1.0) w1 = 1.0 - w1, w2 = 1.0 - w2;
    const int m = mode(rng);
    glm::dvec3 target = v[0] + w1 * (v[1] - v[0]) + w2 * (v[2] - v[0]);
    if (m % 4 == 1) target = v[a];
    if (m % 4 == 2) target = v[a] + unit(rng) * (v[b] - v[a]);
    const double size = magnitude(t) * std::exp2(-30.0 * unit(rng));
    const glm::dvec3 from = target + size * glm::dvec3(u(rng), u(rng), u(rng));
    const double lengths[] = {1.0, 0x1p-140, 1e-30, 1e30, 1e-38};
    const double len = lengths[m % 5];
    glm::dvec3 d = target - from;
    const double dn = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    if (dn > 0.0 && std::isfinite(dn)) d *= len / dn;
    Ray r;
    r.org = glm::vec3(from);
    r.dir = glm::vec3(d);
    const double t_hit = len > 0.0 ? dn / len : 0.0;
    if (m == 3) r.org = glm::vec3(target);                                        // starts on the triangle
    if (m == 4) r.tfar = static_cast<float>(std::min(t_hit, 3e38));              // ends at the target
    if (m == 5) r.tnear = r.tfar = static_cast<float>(std::min(t_hit, 3e38));
    if (m == 6) r.tnear = -kMaxFloat;
    if (m == 7) r.dir[static_cast<int>(unit(rng) * 2.999)] = unit(rng) < 0.5 ? 0x1p-140f : -0.0f;
    if (m == 8) r.dir = glm::vec3(0.0f);
    if (m == 9) r.org = glm::vec3(u(rng) * 1e38, u(rng) * 1e38, u(rng) * 1e38);
    if (m == 10) r.tnear = 0x1p-140f, r.tfar = 0x1p-130f;
    if (i % 53 == 7) r.org.y = kNan;
    if (i % 59 == 11) r.tfar = kInf;
    if (i % 61 == 13) r.tnear = 2.0f, r.tfar = 1.0f;
    rays.set(i, r);
  }
  return rays;
}

// --- Checks --------------------------------------------------------------------------------------

const Variant& variant(const std::string& name) {
  const Variant* v = find_variant(name);
  EXPECT_NE(v, nullptr) << name;
  return *v;
}

/// Runs f with FTZ/DAZ on or off; the checks run afterwards, in the default environment.
template <class F>
void in_environment(bool ftz, F f) {
  if (ftz) {
    embree::ScopedFtzDaz scope;
    f();
  } else {
    f();
  }
}

struct Run {
  TraceResult closest, any, all, count;
};

Run run_all(const Scene& s, const RayBatch& rays, Isa isa, const Variant& v, bool ftz) {
  const Variant* chosen[] = {&v};
  Run r;
  in_environment(ftz, [&] {
    trace_scene(s, rays, TraceRequest{Query::kClosest, kAllFields}, isa, chosen, r.closest);
    trace_scene(s, rays, TraceRequest{Query::kAny, 0}, isa, chosen, r.any);
    trace_scene(s, rays, TraceRequest{Query::kAll, kAllFields}, isa, chosen, r.all);
    trace_scene(s, rays, TraceRequest{Query::kCount, 0}, isa, chosen, r.count);
  });
  return r;
}

bool bad_float(float x) { return std::isnan(x); }

/// x as an instruction reads it under DAZ: a subnormal is a zero of the same sign.
float daz(float x) { return std::fabs(x) < 0x1p-126f ? std::copysign(0.0f, x) : x; }

/// t within the segment as the kernel reads it: under DAZ a subnormal tnear or tfar is 0 to every
/// instruction, so t = 0 can be reported for tnear = 2^-140 (docs/semantics.md: the FTZ/DAZ promise
/// is for values outside the subnormal range).
// Under DAZ a subnormal tnear or tfar reads as zero, and so does a t clamped to it: min and max
// are minss/minps at every width, which flush the value they return (simd/scalar.h).
bool in_segment(float t, const Ray& r, bool ftz) {
  const float lo = ftz ? daz(r.tnear) : r.tnear, hi = ftz ? daz(r.tfar) : r.tfar;
  return t >= lo && t <= hi;
}

/// The invariants of one run; `degenerate[id]` as the default environment decides it.
void check_run(const Run& r, const RayBatch& rays, const std::vector<bool>& degenerate, bool ftz, const std::string& what) {
  const std::size_t n = rays.size();
  std::vector<std::int32_t> per_ray(n, 0);
  std::vector<float> least(n, kInf);
  for (const HitRecord& h : r.all.all) {
    const Ray ray = rays.get(h.ray);
    SCOPED_TRACE(what + " all-hits record of ray " + std::to_string(h.ray) + " id " + std::to_string(h.id) + " " +
                 describe(ray));
    ASSERT_TRUE(is_valid(ray));
    ASSERT_FALSE(degenerate[static_cast<std::size_t>(h.id)]) << "a degenerate primitive was hit";
    ASSERT_FALSE(bad_float(h.t)) << "NaN t";
    ASSERT_TRUE(in_segment(h.t, ray, ftz)) << "t " << hex(h.t) << " outside [tnear, tfar]";
    ASSERT_TRUE(h.u >= 0.0f && h.u <= 1.0f) << "u " << hex(h.u);
    ASSERT_TRUE(h.v >= 0.0f && h.v <= 1.0f) << "v " << hex(h.v);
    ++per_ray[h.ray];
    least[h.ray] = std::min(least[h.ray], h.t);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Ray ray = rays.get(i);
    SCOPED_TRACE(what + " ray " + std::to_string(i) + " " + describe(ray));
    const std::int32_t want = is_valid(ray) ? (per_ray[i] ? kHit : kMiss) : kInvalid;
    ASSERT_EQ(r.closest.hits.status[i], want);
    ASSERT_EQ(r.any.hits.status[i], want);
    ASSERT_EQ(r.count.hits.status[i], want);
    if (want == kInvalid) continue;
    ASSERT_EQ(r.count.hits.count[i], per_ray[i]) << "count and all-hits disagree";
    if (want != kHit) continue;
    const float t = r.closest.hits.t[i];
    ASSERT_FALSE(bad_float(t));
    ASSERT_TRUE(in_segment(t, ray, ftz)) << "closest t " << hex(t);
    ASSERT_FALSE(degenerate[static_cast<std::size_t>(r.closest.hits.id[i])]);
    ASSERT_TRUE(r.closest.hits.u[i] >= 0.0f && r.closest.hits.u[i] <= 1.0f);
    ASSERT_TRUE(r.closest.hits.v[i] >= 0.0f && r.closest.hits.v[i] <= 1.0f);
    ASSERT_TRUE(same_float(t, least[i])) << "closest t " << hex(t) << ", least all-hits t " << hex(least[i]);
  }
}

void expect_same_bits(const Run& a, const Run& b, const RayBatch& rays, const std::string& what) {
  for (std::size_t i = 0; i < rays.size(); ++i) {
    SCOPED_TRACE(what + " ray " + std::to_string(i) + " " + describe(rays.get(i)));
    ASSERT_EQ(a.closest.hits.status[i], b.closest.hits.status[i]);
    ASSERT_EQ(a.count.hits.count[i], b.count.hits.count[i]);
    if (a.closest.hits.status[i] != kHit) continue;
    ASSERT_TRUE(same_float(a.closest.hits.t[i], b.closest.hits.t[i]));
    ASSERT_TRUE(same_float(a.closest.hits.u[i], b.closest.hits.u[i]));
    ASSERT_TRUE(same_float(a.closest.hits.v[i], b.closest.hits.v[i]));
    for (int k = 0; k < 3; ++k) ASSERT_TRUE(same_float(a.closest.hits.ng[k][i], b.closest.hits.ng[k][i]));
  }
  ASSERT_EQ(a.all.all.size(), b.all.all.size()) << what;
  for (std::size_t k = 0; k < a.all.all.size(); ++k)
    ASSERT_EQ(std::memcmp(&a.all.all[k], &b.all.all[k], sizeof(HitRecord)), 0) << what << " record " << k;
}

void expect_hostile_scene_survives(const Scene& scene, const std::vector<bool>& degenerate, const RayBatch& rays,
                                   const std::string& name) {
  const Variant& v = variant(name);
  for (bool ftz : {false, true}) {
    const Run scalar = run_all(scene, rays, Isa::kScalar, v, ftz);
    for (Isa isa : kAllIsas) {
      if (!isa_supported(isa)) {
        if (!ftz) std::printf("[ SKIPPED  ] %s: %s not supported on this CPU\n", name.c_str(), std::string(isa_name(isa)).c_str());
        continue;
      }
      const std::string what = name + " " + std::string(isa_name(isa)) + (ftz ? " FTZ/DAZ" : "") + " seed " +
                               std::to_string(kSeed);
      const Run r = isa == Isa::kScalar ? scalar : run_all(scene, rays, isa, v, ftz);
      if (isa == Isa::kScalar) {
        // Not part of any promise (ng overflows for huge triangles: ±inf, or inf − inf), so printed.
        std::size_t nan_normals = 0, hits = 0;
        for (std::size_t i = 0; i < rays.size(); ++i) {
          if (r.closest.hits.status[i] != kHit) continue;
          ++hits;
          for (int k = 0; k < 3; ++k)
            if (std::isnan(r.closest.hits.ng[k][i])) {
              ++nan_normals;
              break;
            }
        }
        std::printf("%-22s %-7s %5zu of %zu rays hit, %zu of them with a NaN normal component\n", name.c_str(),
                    ftz ? "FTZ/DAZ" : "", hits, rays.size(), nan_normals);
        EXPECT_GT(hits, rays.size() / 10) << what << ": the rays are aimed at the primitives";
      }
      check_run(r, rays, degenerate, ftz, what);
      if (::testing::Test::HasFatalFailure()) return;
      expect_same_bits(r, scalar, rays, what + " vs scalar");
      if (::testing::Test::HasFatalFailure()) return;
    }
  }
}

std::vector<bool> degenerate_flags(const Scene& s) {
  std::vector<bool> d(s.primitive_count(), false);
  for (std::size_t i = 0; i < s.triangles.size(); ++i) d[static_cast<std::size_t>(s.triangles.ids[i])] = is_degenerate(s.triangles.items[i]);
  for (std::size_t i = 0; i < s.quads.size(); ++i) d[static_cast<std::size_t>(s.quads.ids[i])] = is_degenerate(s.quads.items[i]);
  return d;
}

TEST(HostileTriangles, EveryVariantEveryIsaWithAndWithoutFtzDaz) {
  const std::vector<Triangle> tris = hostile_triangles(kSeed);
  Scene scene;
  for (const Triangle& t : tris) scene.add(t);
  const std::vector<bool> degenerate = degenerate_flags(scene);
  const RayBatch rays = hostile_rays(kSeed, 6000, tris);
  for (const char* p : kPolicies) expect_hostile_scene_survives(scene, degenerate, rays, std::string("triangle.") + p);
}

TEST(HostileQuads, EveryVariantEveryIsaWithAndWithoutFtzDaz) {
  const std::vector<Triangle> tris = hostile_triangles(kSeed + 1);
  const std::vector<Quad> quads = hostile_quads(tris);
  Scene scene;
  std::vector<Triangle> halves;
  for (const Quad& q : quads) {
    scene.add(q);
    halves.push_back(quad_half(q, 0));
    halves.push_back(quad_half(q, 1));
  }
  const std::vector<bool> degenerate = degenerate_flags(scene);
  const RayBatch rays = hostile_rays(kSeed + 1, 6000, halves);
  for (const char* p : kPolicies) expect_hostile_scene_survives(scene, degenerate, rays, std::string("quad.") + p);
}

// The scalar entry points (which do their own degeneracy check) and the one-ray × M block.
template <class P>
void expect_entry_points_survive(const char* name) {
  const std::vector<Triangle> tris = hostile_triangles(kSeed + 2);
  const std::vector<Quad> quads = hostile_quads(tris);
  const RayBatch rays = hostile_rays(kSeed + 2, 1500, tris);
  const TriangleBlock block(tris);
  const TriangleBlockView view = block.view();
  std::vector<float, AlignedAllocator<float>> t(view.count);
  std::vector<std::uint32_t> words(view.count / 32 + 1);
  for (bool ftz : {false, true}) {
    for (std::size_t i = 0; i < rays.size(); ++i) {
      const Ray ray = rays.get(i);
      const bool valid = is_valid(ray);
      for (std::size_t m = 0; m < tris.size(); ++m) {
        SingleHit h;
        in_environment(ftz, [&] { h = intersect_triangle<P>(ray, tris[m]); });
        if (!h.hit) continue;
        SCOPED_TRACE(std::string(name) + (ftz ? " FTZ/DAZ" : "") + " seed " + std::to_string(kSeed + 2) + " " +
                     describe(ray) + " " + describe(tris[m]));
        ASSERT_TRUE(valid);
        ASSERT_FALSE(is_degenerate(tris[m]));
        ASSERT_FALSE(bad_float(h.t));
        ASSERT_TRUE(in_segment(h.t, ray, ftz)) << hex(h.t);
        ASSERT_TRUE(h.u >= 0.0f && h.u <= 1.0f && h.v >= 0.0f && h.v <= 1.0f) << hex(h.u) << " " << hex(h.v);
      }
      for (const Quad& q : quads) {
        SingleHit h;
        in_environment(ftz, [&] { h = intersect_quad<P>(ray, q); });
        if (!h.hit) continue;
        SCOPED_TRACE(std::string(name) + (ftz ? " FTZ/DAZ" : "") + " seed " + std::to_string(kSeed + 2) + " " +
                     describe(ray) + " " + describe(q));
        ASSERT_TRUE(valid);
        ASSERT_FALSE(is_degenerate(q));
        ASSERT_FALSE(bad_float(h.t));
        ASSERT_TRUE(in_segment(h.t, ray, ftz)) << hex(h.t);
        ASSERT_TRUE(h.u >= 0.0f && h.u <= 1.0f && h.v >= 0.0f && h.v <= 1.0f) << hex(h.u) << " " << hex(h.v);
      }
      for (Isa isa : kAllIsas) {
        if (!isa_supported(isa)) continue;
        const TriangleBlockFn fn = triangle_block_function(name, isa);
        in_environment(ftz, [&] { fn(ray, view, t.data(), words.data()); });
        for (std::size_t m = 0; m < view.count; ++m) {
          if (!((words[m / 32] >> (m % 32)) & 1u)) continue;
          SCOPED_TRACE(std::string(name) + " block " + std::string(isa_name(isa)) + (ftz ? " FTZ/DAZ" : "") + " seed " +
                       std::to_string(kSeed + 2) + " slot " + std::to_string(m) + " " + describe(ray));
          ASSERT_LT(m, tris.size()) << "a padding slot was hit";
          ASSERT_TRUE(valid);
          ASSERT_FALSE(is_degenerate(tris[m])) << describe(tris[m]);
          ASSERT_FALSE(bad_float(t[m]));
          ASSERT_TRUE(in_segment(t[m], ray, ftz)) << hex(t[m]);
        }
      }
    }
  }
}

TEST(HostileTriangles, ScalarEntryPointsAndBlocks) {
  expect_entry_points_survive<TriangleMoller>("triangle.moller");
  expect_entry_points_survive<TrianglePluecker>("triangle.pluecker");
  expect_entry_points_survive<TriangleWatertight>("triangle.watertight");
  expect_entry_points_survive<TriangleBaldwinWeber>("triangle.baldwin_weber");
  expect_entry_points_survive<TriangleMollerDouble>("triangle.moller_double");
}

// Frozen cases: hits on triangles whose float edge vectors or normal products overflow. The shared
// normal formula's float products (triangle/common.h) give inf − inf = NaN in a component where the
// exact normal is 0 or ±inf (the reference reports (0, 0, −inf) for the first); those lanes are
// recomputed in double. t, u and v stay in range.
struct FrozenHit {
  const char* what;
  Triangle tri;
  Ray ray;
};
const FrozenHit kOverflowingNormals[] = {
    {"edge v1 - v0 overflows (moller_double hits)",
     {{0x1.fffffep127f, 0, 0}, {-0x1.fffffep127f, 0, 0}, {0, 0x1.fffffep127f, 0}},
     {{0, 0x1p100f, 1}, {0, 0, -1}, 0, kMaxFloat}},
    {"normal products overflow (watertight hits)",
     {{-0x1.28814ap+60f, -0x1.9ad88ep+60f, 0x1.44cdc8p+63f},
      {0x1.b4bb84p+62f, -0x1.595b98p+63f, -0x1.728aa2p+63f},
      {0x1.d9cbacp+63f, -0x1.3fae0ep+64f, -0x1.0a78c2p+65f}},
     {{0x1.11b9f8p+63f, -0x1.9913f8p+63f, -0x1.049f8cp+64f}, {0x1.92b43p+99f, 0x1.dc7bd8p+95f, 0x1.15c33ap+94f}, 0,
      kMaxFloat}},
};

template <class P>
void expect_frozen_overflow_cases(const char* name, bool check_normal) {
  for (const FrozenHit& c : kOverflowingNormals) {
    const SingleHit h = intersect_triangle<P>(c.ray, c.tri);
    if (!h.hit) continue;
    SCOPED_TRACE(std::string(name) + ": " + c.what);
    EXPECT_FALSE(bad_float(h.t));
    EXPECT_TRUE(in_segment(h.t, c.ray, false)) << hex(h.t);
    EXPECT_TRUE(h.u >= 0.0f && h.u <= 1.0f && h.v >= 0.0f && h.v <= 1.0f);
    if (check_normal)
      EXPECT_FALSE(std::isnan(h.ng.x) || std::isnan(h.ng.y) || std::isnan(h.ng.z))
          << "ng = (" << hex(h.ng.x) << ", " << hex(h.ng.y) << ", " << hex(h.ng.z) << ")";
  }
}

TEST(HostileTriangles, FrozenOverflowingNormalsKeepTAndUvInRange) {
  // The cases are hits for the variants that found them.
  EXPECT_TRUE(intersect_triangle<TriangleMollerDouble>(kOverflowingNormals[0].ray, kOverflowingNormals[0].tri).hit);
  EXPECT_TRUE(intersect_triangle<TriangleWatertight>(kOverflowingNormals[1].ray, kOverflowingNormals[1].tri).hit);
  expect_frozen_overflow_cases<TriangleMoller>("triangle.moller", false);
  expect_frozen_overflow_cases<TrianglePluecker>("triangle.pluecker", false);
  expect_frozen_overflow_cases<TriangleWatertight>("triangle.watertight", false);
  expect_frozen_overflow_cases<TriangleBaldwinWeber>("triangle.baldwin_weber", false);
  expect_frozen_overflow_cases<TriangleMollerDouble>("triangle.moller_double", false);
}

// A lane whose float normal would meet inf − inf or inf · 0 is recomputed in double and rounded
// once (triangle/common.h): the normal keeps ±inf, never NaN.
TEST(HostileTriangles, FrozenOverflowingNormalsAreNotNaN) {
  expect_frozen_overflow_cases<TriangleMoller>("triangle.moller", true);
  expect_frozen_overflow_cases<TrianglePluecker>("triangle.pluecker", true);
  expect_frozen_overflow_cases<TriangleWatertight>("triangle.watertight", true);
  expect_frozen_overflow_cases<TriangleBaldwinWeber>("triangle.baldwin_weber", true);
  expect_frozen_overflow_cases<TriangleMollerDouble>("triangle.moller_double", true);
}

// Every valid ray misses a scene of degenerate primitives only, whatever the variant and ISA.
TEST(HostileTriangles, DegenerateOnlyScenesAreMissed) {
  Scene scene;
  for (const Triangle& t : hostile_triangles(kSeed + 3))
    if (is_degenerate(t)) scene.add(t);
  for (const Triangle& t : fixed_triangles())
    if (is_degenerate(Quad{t.v0, t.v1, t.v2, t.v0})) scene.add(Quad{t.v0, t.v1, t.v2, t.v0});
  ASSERT_GT(scene.triangles.size(), 10u);
  ASSERT_GT(scene.quads.size(), 5u);
  const RayBatch rays = hostile_rays(kSeed + 3, 3000, scene.triangles.items);
  for (const char* p : kPolicies)
    for (Isa isa : kAllIsas) {
      if (!isa_supported(isa)) continue;
      const Variant* chosen[] = {&variant(std::string("triangle.") + p), &variant(std::string("quad.") + p)};
      for (bool ftz : {false, true}) {
        TraceResult r;
        in_environment(ftz, [&] { trace_scene(scene, rays, TraceRequest{Query::kCount, 0}, isa, chosen, r); });
        for (std::size_t i = 0; i < rays.size(); ++i)
          ASSERT_EQ(r.hits.status[i], is_valid(rays.get(i)) ? kMiss : kInvalid)
              << p << " " << isa_name(isa) << (ftz ? " FTZ/DAZ" : "") << " seed " << kSeed + 3 << " " << describe(rays.get(i));
      }
    }
}

}  // namespace
}  // namespace isect
