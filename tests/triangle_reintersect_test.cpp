// Reintersection: rays that leave a triangle at a hit point, from the origin offset_origin<Policy>()
// gives (isect/triangle/offset.h), must not hit the triangle they leave ("self-hits") — for every
// triangle variant, towards the reflection and the transmission side, at grazing angles too, on
// random triangles of several shapes, scales and distances from the coordinate origin, and on
// generated meshes traced through the registry at every ISA. The recommended offset is asserted;
// fractions of it (down to none at all) are printed, to show how much margin the constants have.
#include <gtest/gtest.h>

#include <iterator>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include "isect/dispatch.h"
#include "isect/io/describe.h"
#include "isect/mesh_gen.h"
#include "isect/triangle.h"
#include "isect/triangle/offset.h"
#include "leaving_dir.h"

namespace isect {
namespace {

using test::ddot;
using test::leaving_dir;
using test::unit_vector;

using io::describe;

constexpr std::uint64_t kSeed = 0x5e1f4175;

std::string hex(double x) {
  char b[48];
  std::snprintf(b, sizeof b, "%a", x);
  return b;
}

// Fractions of the recommended offset; index 0 (the recommendation) is asserted, 0 means the
// origin is the hit point rounded to float.
constexpr double kFractions[] = {1.0, 1.0 / 4, 1.0 / 16, 1.0 / 64, 1.0 / 1024, 0.0};
constexpr int kLevels = static_cast<int>(std::size(kFractions));

OriginOffset scaled(OriginOffset c, double f) { return {c.lambda * f, c.magnitude * f}; }

struct Tally {
  std::uint64_t rays[2] = {0, 0};                // [0] reflection side, [1] transmission side
  std::uint64_t self[kLevels][2] = {};
  std::uint64_t incoming = 0, incoming_hits = 0;
  std::string first;                              // the first self-hit at the recommended offset

  void add(const Tally& o) {
    for (int s = 0; s < 2; ++s) {
      rays[s] += o.rays[s];
      for (int l = 0; l < kLevels; ++l) self[l][s] += o.self[l][s];
    }
    incoming += o.incoming;
    incoming_hits += o.incoming_hits;
    if (first.empty()) first = o.first;
  }
  std::string rates() const {
    std::string out;
    for (int l = 0; l < kLevels; ++l) {
      char b[96];
      const double r0 = rays[0] ? double(self[l][0]) / double(rays[0]) : 0.0;
      const double r1 = rays[1] ? double(self[l][1]) / double(rays[1]) : 0.0;
      std::snprintf(b, sizeof b, "  x%-9g refl %.2e trans %.2e\n", kFractions[l], r0, r1);
      out += b;
    }
    return out;
  }
};

glm::dvec3 dcross(const glm::dvec3& a, const glm::dvec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

glm::dvec3 normal_of(const Triangle& t) {
  const glm::dvec3 v0(t.v0), e1 = glm::dvec3(t.v1) - v0, e2 = glm::dvec3(t.v2) - v0;
  return dcross(e1, e2);
}

// --- Random triangles ---------------------------------------------------------------------------

enum class Shape { kFat, kNeedle, kSliver };
constexpr const char* kShapeNames[] = {"fat", "needle", "sliver"};

/// A triangle of size `scale` at distance offset·scale from the coordinate origin, built in double
/// and rounded once; needles have one edge 10^-1 … 10^-4 of the others, slivers a vertex that close
/// to the opposite edge.
Triangle random_triangle(std::mt19937_64& rng, Shape shape, double scale, double offset) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), unit(0.0, 1.0);
  const glm::dvec3 c = offset * scale * unit_vector(rng);
  const glm::dvec3 a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
  glm::dvec3 p = glm::dvec3(u(rng), u(rng), u(rng));
  const double thin = std::pow(10.0, -1.0 - 3.0 * unit(rng));
  if (shape == Shape::kNeedle) p = a + thin * unit_vector(rng);
  if (shape == Shape::kSliver) {
    const glm::dvec3 e = b - a;
    glm::dvec3 perp = dcross(e, unit_vector(rng));
    perp /= std::sqrt(ddot(perp, perp));
    p = a + unit(rng) * e + thin * std::sqrt(ddot(e, e)) * perp;
  }
  auto f = [&](const glm::dvec3& q) { return glm::vec3(c + scale * q); };
  return Triangle{f(a), f(b), f(p)};
}

/// Leaving rays from hits of policy P on triangle `tri`: `incoming` rays aimed at its interior,
/// edges and vertices from `distance` times its size away, and four leaving directions per hit
/// (two per side, at every kind of angle), each tested from the origin of every offset level.
template <class P>
void leave_triangle(const Triangle& tri, std::mt19937_64& rng, int incoming, Tally& tally) {
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::uniform_real_distribution<double> dunit(0.0, 1.0);
  const glm::dvec3 n_raw = normal_of(tri);
  const glm::dvec3 n = n_raw / std::sqrt(ddot(n_raw, n_raw));
  const glm::vec3 v[3] = {tri.v0, tri.v1, tri.v2};
  const double size = std::sqrt(ddot(glm::dvec3(tri.v1) - glm::dvec3(tri.v0), glm::dvec3(tri.v1) - glm::dvec3(tri.v0)));
  const OriginOffset rec = kRecommendedOffset<P>;
  for (int k = 0; k < incoming; ++k) {
    float w1 = unit(rng), w2 = unit(rng);
    if (w1 + w2 > 1.0f) w1 = 1.0f - w1, w2 = 1.0f - w2;
    glm::dvec3 target = glm::dvec3(tri.v0) + double(w1) * (glm::dvec3(tri.v1) - glm::dvec3(tri.v0)) +
                        double(w2) * (glm::dvec3(tri.v2) - glm::dvec3(tri.v0));
    if (k % 8 == 1) target = glm::dvec3(v[k % 3]);                                   // a vertex
    if (k % 8 == 2) target = glm::mix(glm::dvec3(v[k % 3]), glm::dvec3(v[(k + 1) % 3]), dunit(rng));  // an edge
    const glm::dvec3 from = target + size * std::exp2(6.0 * dunit(rng)) * unit_vector(rng);
    Ray in;
    in.org = glm::vec3(from);
    const glm::dvec3 aim = target - glm::dvec3(in.org);
    in.dir = glm::vec3(aim / std::sqrt(ddot(aim, aim)));
    ++tally.incoming;
    const SingleHit h = intersect_triangle<P>(in, tri);
    if (!h.hit) continue;
    ++tally.incoming_hits;
    const double s_in = ddot(glm::dvec3(in.dir), n_raw);
    if (s_in == 0.0) continue;
    const int in_side = s_in < 0.0 ? -1 : 1;
    for (int j = 0; j < 4; ++j) {
      const int transmission = j & 1;
      const int side = transmission ? in_side : -in_side;
      glm::vec3 dir;
      if (!leaving_dir(rng, n, side, (k + j) % 4, dir)) continue;
      ++tally.rays[transmission];
      for (int l = 0; l < kLevels; ++l) {
        const Ray out{offset_origin(tri, h.u, h.v, dir, scaled(rec, kFractions[l])), dir, 0.0f, kMaxFloat};
        if (!intersect_triangle<P>(out, tri).hit) continue;
        ++tally.self[l][transmission];
        if (l == 0 && tally.first.empty())
          tally.first = describe(tri) + " u=" + hex(h.u) + " v=" + hex(h.v) + " " + describe(out);
      }
    }
  }
}

/// Scales of the random triangles. For the float kernels the promise covers 2^-30 … 2^30
/// (offset.h: products of three lengths must neither underflow nor overflow float) and the others
/// are printed only; triangle.moller_double works in double and is asserted at every scale.
constexpr double kScales[] = {0x1p-60, 0x1p-30, 0x1p-10, 1.0, 0x1p10, 0x1p30, 0x1p60};
constexpr double kOffsets[] = {0.0, 8.0, 0x1p10, 0x1p20};
template <class P>
bool in_promise(double scale) {
  return std::is_same_v<P, TriangleMollerDouble> || (scale >= 0x1p-30 && scale <= 0x1p30);
}

struct ShapeTally {
  Tally inside;   ///< scales the promise covers
  Tally outside;  ///< 2^-60 and 2^60
};

template <class P>
ShapeTally random_triangles(const char* name, Shape shape, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  ShapeTally all;
  for (double scale : kScales)
    for (double offset : kOffsets) {
      Tally t;
      for (int i = 0; i < 40; ++i) {
        const Triangle tri = random_triangle(rng, shape, scale, offset);
        if (is_degenerate(tri)) continue;
        leave_triangle<P>(tri, rng, 16, t);
      }
      (in_promise<P>(scale) ? all.inside : all.outside).add(t);
    }
  const Tally& in = all.inside;
  std::printf("%s, %s triangles, scales %s (%llu of %llu incoming rays hit), self-hit rate by fraction of\n"
              "the recommended offset:\n%s",
              name, kShapeNames[static_cast<int>(shape)], in_promise<P>(0x1p60) ? "2^-60 ... 2^60" : "2^-30 ... 2^30",
              static_cast<unsigned long long>(in.incoming_hits),
              static_cast<unsigned long long>(in.incoming), in.rates().c_str());
  const Tally& out = all.outside;
  if (out.rays[0] + out.rays[1] > 0)
    std::printf("  outside the promise (scales 2^-60, 2^60): %llu self-hits at x1, %llu with no offset, in %llu rays\n",
              static_cast<unsigned long long>(out.self[0][0] + out.self[0][1]),
              static_cast<unsigned long long>(out.self[kLevels - 1][0] + out.self[kLevels - 1][1]),
              static_cast<unsigned long long>(out.rays[0] + out.rays[1]));
  return all;
}

template <class P>
void expect_no_self_hits_on_random_triangles(const char* name) {
  for (Shape shape : {Shape::kFat, Shape::kNeedle, Shape::kSliver}) {
    const std::uint64_t seed = kSeed + 17 * static_cast<std::uint64_t>(shape);
    const Tally t = random_triangles<P>(name, shape, seed).inside;
    EXPECT_GT(t.rays[0], 1000u) << name;
    EXPECT_GT(t.rays[1], 1000u) << name;
    EXPECT_EQ(t.self[0][0] + t.self[0][1], 0u)
        << name << " " << kShapeNames[static_cast<int>(shape)] << " seed " << seed << ": first self-hit " << t.first;
  }
}

TEST(Reintersect, NoSelfHitsFromTheRecommendedOffsetMoller) {
  expect_no_self_hits_on_random_triangles<TriangleMoller>("triangle.moller");
}
TEST(Reintersect, NoSelfHitsFromTheRecommendedOffsetPluecker) {
  expect_no_self_hits_on_random_triangles<TrianglePluecker>("triangle.pluecker");
}
TEST(Reintersect, NoSelfHitsFromTheRecommendedOffsetWatertight) {
  expect_no_self_hits_on_random_triangles<TriangleWatertight>("triangle.watertight");
}
TEST(Reintersect, NoSelfHitsFromTheRecommendedOffsetBaldwinWeber) {
  expect_no_self_hits_on_random_triangles<TriangleBaldwinWeber>("triangle.baldwin_weber");
}
TEST(Reintersect, NoSelfHitsFromTheRecommendedOffsetMollerDouble) {
  expect_no_self_hits_on_random_triangles<TriangleMollerDouble>("triangle.moller_double");
}

// --- The helper itself ----------------------------------------------------------------------------

TEST(OffsetOrigin, KnownAnswers) {
  const Triangle tri{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  // L = √2, A = 1: Λ = 2√2; δ = 2^-24·(64·2√2 + 2^-20·1) for triangle.watertight.
  const double delta = 0x1p-24 * (64.0 * 2.0 * std::sqrt(2.0) + 0x1p-20);
  EXPECT_DOUBLE_EQ(offset_distance(tri, kRecommendedOffset<TriangleWatertight>), delta);
  const float up = offset_origin<TriangleWatertight>(tri, 0.25f, 0.25f, {0, 0, 1}).z;
  EXPECT_GE(double(up), delta);
  EXPECT_LT(double(std::nextafter(up, 0.0f)), delta);  // the smallest float not below δ
  const glm::vec3 below = offset_origin<TriangleWatertight>(tri, 0.25f, 0.25f, {0.5f, 0.25f, -1});
  EXPECT_EQ(below, glm::vec3(0.25f, 0.25f, -up));
  // Tangent directions, and a subnormal normal component (read as zero), go to +ng.
  EXPECT_EQ(offset_origin<TriangleWatertight>(tri, 0.5f, 0.0f, {1, 0, 0}), glm::vec3(0.5f, 0.0f, up));
  EXPECT_EQ(offset_origin<TriangleWatertight>(tri, 0.5f, 0.0f, {1, 0, -0x1p-140f}), glm::vec3(0.5f, 0.0f, up));
  // The winding decides ng, not the side: the flipped triangle gives the same origins.
  const Triangle flipped{{0, 0, 0}, {0, 1, 0}, {1, 0, 0}};
  EXPECT_EQ(offset_origin<TriangleWatertight>(flipped, 0.25f, 0.25f, {0, 0, 1}).z, up);
  // Degenerate: the point, unmoved.
  const Triangle line{{0, 0, 0}, {1, 1, 1}, {2, 2, 2}};
  EXPECT_EQ(offset_distance(line, kRecommendedOffset<TriangleWatertight>), 0.0);
  EXPECT_EQ(offset_origin<TriangleWatertight>(line, 0.5f, 0.0f, {0, 0, 1}), glm::vec3(0.5f, 0.5f, 0.5f));
  // Baldwin–Weber adds 64·u·M: at 2^20 from the coordinate origin that dominates.
  const glm::vec3 far(0x1p20f, 0.0f, 0.0f);
  const Triangle moved{tri.v0 + far, tri.v1 + far, tri.v2 + far};
  EXPECT_DOUBLE_EQ(offset_distance(moved, kRecommendedOffset<TriangleBaldwinWeber>),
                   0x1p-24 * (64.0 * 2.0 * std::sqrt(2.0) + 64.0 * (0x1p20 + 1.0)));
  // Leaving the float range gives an infinite (invalid) origin, not a wrapped one.
  const Triangle huge{{0x1.fffffep127f, 0, 0}, {0x1.fffffep127f, 0x1p127f, 0}, {0x1.fffffep127f, 0, 0x1p127f}};
  const glm::vec3 o = offset_origin<TriangleWatertight>(huge, 0.25f, 0.25f, {1, 0, 0});
  EXPECT_TRUE(std::isinf(o.x)) << o.x;
  EXPECT_FALSE(is_valid(Ray{o, {1, 0, 0}, 0.0f, kMaxFloat}));
}

// The origin is on the side dir points to, at least δ from the exact plane of the float vertices
// (distance in long double: 11 more bits than the double the helper uses).
TEST(OffsetOrigin, AtLeastTheOffsetFromThePlane) {
  const std::uint64_t seed = kSeed + 5;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  int checked = 0;
  for (Shape shape : {Shape::kFat, Shape::kNeedle, Shape::kSliver})
    for (double scale : kScales)
      for (double offset : kOffsets)
        for (int i = 0; i < 40; ++i) {
          const Triangle tri = random_triangle(rng, shape, scale, offset);
          if (is_degenerate(tri)) continue;
          using L = long double;
          const L a[3] = {tri.v0.x, tri.v0.y, tri.v0.z};
          const L e1[3] = {L(tri.v1.x) - a[0], L(tri.v1.y) - a[1], L(tri.v1.z) - a[2]};
          const L e2[3] = {L(tri.v2.x) - a[0], L(tri.v2.y) - a[1], L(tri.v2.z) - a[2]};
          const L n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
          const L nn = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
          const glm::dvec3 nd(double(n[0] / nn), double(n[1] / nn), double(n[2] / nn));
          float u = unit(rng), v = unit(rng);
          if (u + v > 1.0f) u = 1.0f - u, v = 1.0f - v;
          for (int side : {-1, 1}) {
            glm::vec3 dir;
            if (!leaving_dir(rng, nd, side, i % 4, dir)) continue;
            for (const OriginOffset c : {kRecommendedOffset<TriangleMoller>, kRecommendedOffset<TriangleBaldwinWeber>,
                                         kRecommendedOffset<TriangleMollerDouble>}) {
              const glm::vec3 o = offset_origin(tri, u, v, dir, c);
              if (!all_finite(o)) continue;
              const L dist = ((L(o.x) - a[0]) * n[0] + (L(o.y) - a[1]) * n[1] + (L(o.z) - a[2]) * n[2]) / nn;
              const double delta = offset_distance(tri, c);
              ASSERT_GE(double(dist * side), delta * (1.0 - 0x1p-20))
                  << "seed " << seed << " " << describe(tri) << " u=" << hex(u) << " v=" << hex(v) << " side " << side;
              ++checked;
            }
          }
        }
  EXPECT_GT(checked, 10000);
}

// --- Meshes, through the registry ---------------------------------------------------------------

struct MeshCase {
  const char* what;
  Mesh mesh;
  glm::vec3 center;
  float radius;
};

std::vector<MeshCase> mesh_cases() {
  const Mesh sphere = gen::uv_sphere(glm::vec3(0.0f), 1.0f, 32, 16);
  const Mesh cube = gen::tessellated_cube(glm::vec3(0.0f), 1.0f, 4);
  const glm::vec3 near(3.0f, -2.0f, 5.0f), far(1e5f, -3e4f, 7e4f);
  return {{"sphere", sphere, glm::vec3(0.0f), 1.0f},
          {"sphere x1e-3 @(3,-2,5)", gen::transformed(sphere, near, 1e-3f), near, 1e-3f},
          {"cube", cube, glm::vec3(0.0f), 1.0f},
          {"cube x8 @1e5", gen::transformed(cube, far, 8.0f), far, 8.0f}};
}

/// Hits of policy P (registered as `variant`) on a mesh from inside (leak rays) and outside, then
/// four leaving rays per hit from offset_origin<P>(), traced through the registry (all-hits query) at
/// every ISA: a record of the face the ray left is a self-hit. The scalar kernel gives the same count
/// and the printed rates at fractions of the offset.
template <class P>
void expect_no_self_hits_on_meshes(const char* variant) {
  const Variant* v = find_variant(variant);
  ASSERT_NE(v, nullptr) << variant;
  const Variant* chosen[] = {v};
  for (const MeshCase& mc : mesh_cases()) {
    const std::uint64_t seed = kSeed + 101;
    std::mt19937_64 rng(seed);
    Scene scene;
    scene.add(mc.mesh);
    const auto& faces = scene.triangles.items;
    std::uniform_int_distribution<std::size_t> pick(0, faces.size() - 1);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    const std::size_t n_in = 1200;
    RayBatch incoming(n_in);
    for (std::size_t i = 0; i < n_in; ++i) {
      Ray r;
      if (i % 2 == 0) {
        r = gen::leak_ray(mc.mesh, mc.center, seed, i).ray;
      } else {
        const Triangle& f = faces[pick(rng)];
        float w1 = unit(rng), w2 = unit(rng);
        if (w1 + w2 > 1.0f) w1 = 1.0f - w1, w2 = 1.0f - w2;
        const glm::dvec3 target = glm::dvec3(f.v0) + double(w1) * (glm::dvec3(f.v1) - glm::dvec3(f.v0)) +
                                  double(w2) * (glm::dvec3(f.v2) - glm::dvec3(f.v0));
        r.org = glm::vec3(glm::dvec3(mc.center) + 4.0 * double(mc.radius) * unit_vector(rng));
        r.dir = glm::vec3(target - glm::dvec3(r.org));
      }
      incoming.set(i, r);
    }
    TraceResult first;
    trace_scene(scene, incoming, TraceRequest{Query::kClosest, kFieldT | kFieldId | kFieldUV}, best_isa(), chosen, first);

    struct Leaving {
      std::int32_t face;
      float u, v;
      int transmission;
    };
    std::vector<Leaving> leaving;
    std::vector<Ray> rays;
    for (std::size_t i = 0; i < n_in; ++i) {
      if (first.hits.status[i] != kHit) continue;
      const std::int32_t f = first.hits.sub[i];
      const Triangle& tri = faces[static_cast<std::size_t>(f)];
      const glm::dvec3 n_raw = normal_of(tri), n = n_raw / std::sqrt(ddot(n_raw, n_raw));
      const double s_in = ddot(glm::dvec3(incoming.get(i).dir), n_raw);
      if (s_in == 0.0) continue;
      for (int j = 0; j < 4; ++j) {
        const int transmission = j & 1, side = (s_in < 0.0 ? -1 : 1) * (transmission ? 1 : -1);
        glm::vec3 dir;
        if (!leaving_dir(rng, n, side, static_cast<int>(i + j) % 4, dir)) continue;
        leaving.push_back({f, first.hits.u[i], first.hits.v[i], transmission});
        rays.push_back(Ray{offset_origin<P>(tri, first.hits.u[i], first.hits.v[i], dir), dir, 0.0f, kMaxFloat});
      }
    }
    // triangle.baldwin_weber misses most rays aimed at the meshes far from the coordinate origin
    // (relative to their size): its transform holds cross products of absolute vertex positions,
    // whose rounding grows with (distance / size)².
    ASSERT_GT(leaving.size(), n_in / 20) << mc.what << " " << variant << ": too few incoming hits";
    RayBatch batch(rays.size());
    for (std::size_t k = 0; k < rays.size(); ++k) batch.set(k, rays[k]);

    // The scalar kernel, at every fraction of the offset.
    Tally tally;
    for (std::size_t k = 0; k < rays.size(); ++k) {
      const Leaving& l = leaving[k];
      const Triangle& tri = faces[static_cast<std::size_t>(l.face)];
      ++tally.rays[l.transmission];
      for (int lv = 0; lv < kLevels; ++lv) {
        const OriginOffset c = scaled(kRecommendedOffset<P>, kFractions[lv]);
        const Ray out{offset_origin(tri, l.u, l.v, rays[k].dir, c), rays[k].dir, 0.0f, kMaxFloat};
        if (!intersect_triangle<P>(out, tri).hit) continue;
        ++tally.self[lv][l.transmission];
        if (lv == 0 && tally.first.empty()) tally.first = "face " + std::to_string(l.face) + " " + describe(tri) + " " + describe(out);
      }
    }
    std::printf("%s on %s (%zu faces), %zu leaving rays, self-hit rate by fraction of the recommended offset:\n%s", variant,
                mc.what, faces.size(), rays.size(), tally.rates().c_str());
    EXPECT_EQ(tally.self[0][0] + tally.self[0][1], 0u) << variant << " " << mc.what << " seed " << seed << ": " << tally.first;

    // The registry at every ISA: the same rays, every hit listed.
    for (Isa isa : kAllIsas) {
      if (!isa_supported(isa)) {
        std::printf("[ SKIPPED  ] %s: %s not supported on this CPU\n", variant, std::string(isa_name(isa)).c_str());
        continue;
      }
      TraceResult all;
      trace_scene(scene, batch, TraceRequest{Query::kAll, kFieldT | kFieldId}, isa, chosen, all);
      std::uint64_t self = 0;
      for (const HitRecord& h : all.all) {
        if (h.sub != leaving[h.ray].face) continue;
        ++self;
        if (self == 1)
          ADD_FAILURE() << variant << " " << isa_name(isa) << " " << mc.what << " seed " << seed << ": self-hit of face "
                        << h.sub << " at t=" << hex(h.t) << " " << describe(batch.get(h.ray));
      }
      EXPECT_EQ(self, 0u) << variant << " " << isa_name(isa) << " " << mc.what;
    }
  }
}

TEST(Reintersect, NoSelfHitsOnMeshesAtEveryIsa) {
  expect_no_self_hits_on_meshes<TriangleMoller>("triangle.moller");
  expect_no_self_hits_on_meshes<TrianglePluecker>("triangle.pluecker");
  expect_no_self_hits_on_meshes<TriangleWatertight>("triangle.watertight");
  expect_no_self_hits_on_meshes<TriangleBaldwinWeber>("triangle.baldwin_weber");
  expect_no_self_hits_on_meshes<TriangleMollerDouble>("triangle.moller_double");
}

}  // namespace
}  // namespace isect
