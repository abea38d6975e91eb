// Tests of the triangle and quad distributions (isect/raygen_triangle.h) and of the generated
// meshes and leak rays (isect/mesh_gen.h): reproducibility from (seed, index) alone, the defining
// property of each distribution judged in exact rational arithmetic (GMP, from isect::ref::exact),
// and the topology of the meshes. Seeds are fixed and printed with every failing case (hex floats).
#include "isect/raygen_triangle.h"

#include <gmpxx.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "isect/io/describe.h"
#include "isect/mesh_gen.h"
#include "isect/reference.h"

namespace isect {
namespace {

using gen::Dist;
using gen::kAllDists;
using gen::kRaysPerPrimitive;
using io::describe;

constexpr std::uint64_t kSeed = 0x7e1a2b3c;
constexpr std::uint64_t kCases = 64 * 80;  // 80 primitives per distribution

std::string where(Dist d, std::uint64_t seed, std::uint64_t i) {
  return std::string(gen::dist_name(d)) + " seed " + std::to_string(seed) + " index " + std::to_string(i);
}

std::string hex(const glm::vec3& v) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "(%a, %a, %a)", static_cast<double>(v.x), static_cast<double>(v.y),
                static_cast<double>(v.z));
  return buf;
}
std::string describe_tri(const Triangle& t) { return "triangle " + hex(t.v0) + " " + hex(t.v1) + " " + hex(t.v2); }
std::string describe_quad(const Quad& q) {
  return "quad " + hex(q.v0) + " " + hex(q.v1) + " " + hex(q.v2) + " " + hex(q.v3);
}

template <class T>
bool same_bits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

struct TriCase {
  Triangle tri;
  Ray ray;
};
TriCase tri_case(Dist d, std::uint64_t seed, std::uint64_t i) {
  const Triangle t = gen::triangle_for(d, seed, i / kRaysPerPrimitive);
  return {t, gen::triangle_ray(d, seed, i, t)};
}
struct QuadCase {
  Quad quad;
  Ray ray;
};
QuadCase quad_case(Dist d, std::uint64_t seed, std::uint64_t i) {
  const Quad q = gen::quad_for(d, seed, i / kRaysPerPrimitive);
  return {q, gen::quad_ray(d, seed, i, q)};
}

// ---------------------------------------------------------------------------------------------
// Exact arithmetic

using Q3 = std::array<mpq_class, 3>;

Q3 exact3(const glm::vec3& v) { return {ref::exact(v.x), ref::exact(v.y), ref::exact(v.z)}; }
Q3 sub(const Q3& a, const Q3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Q3 cross(const Q3& a, const Q3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
mpq_class dot(const Q3& a, const Q3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

Q3 exact_dir(const Ray& r) {
  return {ref::exact(canonical_dir(r.dir.x)), ref::exact(canonical_dir(r.dir.y)), ref::exact(canonical_dir(r.dir.z))};
}

/// Where the ray's line meets the triangle's plane, exactly.
struct Crossing {
  bool parallel = false;  ///< d · ng = 0
  bool in_plane = false;  ///< parallel, and the origin in the plane
  mpq_class t;            ///< the line parameter of the crossing (not parallel)
  mpq_class w[3];         ///< its barycentrics (1 − u − v, u, v)
  int zeros() const { return (w[0] == 0) + (w[1] == 0) + (w[2] == 0); }
  bool on_closed_triangle() const { return !parallel && w[0] >= 0 && w[1] >= 0 && w[2] >= 0; }
};

Crossing crossing(const Ray& r, const Triangle& tri) {
  Crossing c;
  const Q3 v0 = exact3(tri.v0), e1 = sub(exact3(tri.v1), v0), e2 = sub(exact3(tri.v2), v0);
  const Q3 ng = cross(e1, e2), o = exact3(r.org), d = exact_dir(r);
  const mpq_class det = dot(d, ng);
  const Q3 ov = sub(v0, o);
  if (det == 0) {
    c.parallel = true;
    c.in_plane = dot(ov, ng) == 0;
    return c;
  }
  c.t = dot(ov, ng) / det;
  const Q3 q = {o[0] + c.t * d[0] - v0[0], o[1] + c.t * d[1] - v0[1], o[2] + c.t * d[2] - v0[2]};
  const mpq_class nn = dot(ng, ng);
  c.w[1] = dot(cross(q, e2), ng) / nn;
  c.w[2] = dot(cross(e1, q), ng) / nn;
  c.w[0] = 1 - c.w[1] - c.w[2];
  return c;
}

/// The library's semantics (primitives.h), exactly: a valid ray's closed segment meets the closed,
/// non-degenerate triangle at a t in [tnear, tfar]; parallel rays miss.
bool exact_hit(const Ray& r, const Triangle& tri) {
  if (!is_valid(r) || is_degenerate(tri)) return false;
  const Crossing c = crossing(r, tri);
  return c.on_closed_triangle() && c.t >= ref::exact(r.tnear) && c.t <= ref::exact(r.tfar);
}
bool exact_hit(const Ray& r, const Quad& q) {
  if (is_degenerate(q)) return false;
  for (int h = 0; h < 2; ++h) {
    const Triangle t = quad_half(q, h);
    if (!is_collinear(t) && exact_hit(r, t)) return true;
  }
  return false;
}

/// Sign of det[b − a, c − a, d − a].
int orient3d(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c, const glm::vec3& d) {
  const Q3 qa = exact3(a);
  return sgn(dot(sub(exact3(b), qa), cross(sub(exact3(c), qa), sub(exact3(d), qa))));
}

bool point_on_plane(const glm::vec3& p, const Triangle& t) {
  const Q3 v0 = exact3(t.v0);
  return dot(sub(exact3(p), v0), cross(sub(exact3(t.v1), v0), sub(exact3(t.v2), v0))) == 0;
}

/// The barycentrics of a point in the triangle's plane (exactly; meaningless off the plane).
std::array<mpq_class, 3> barycentrics(const glm::vec3& p, const Triangle& t) {
  Ray r;
  r.org = p;
  const Q3 v0 = exact3(t.v0), ng = cross(sub(exact3(t.v1), v0), sub(exact3(t.v2), v0));
  // A ray along the normal from p crosses the plane at p itself when p is on the plane.
  r.dir = glm::vec3(static_cast<float>(ng[0].get_d()), static_cast<float>(ng[1].get_d()), static_cast<float>(ng[2].get_d()));
  const Crossing c = crossing(r, t);
  return {c.w[0], c.w[1], c.w[2]};
}

double size_of(const glm::vec3* v, int n) {
  double s = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int a = 0; a < 3; ++a) s = std::max(s, std::fabs(static_cast<double>(v[i][a]) - v[j][a]));
  return s;
}

bool has_zero_or_subnormal_dir(const Ray& r) {
  bool zero = true, sub = false;
  for (int a = 0; a < 3; ++a) {
    zero &= canonical_dir(r.dir[a]) == 0.0f;
    sub |= r.dir[a] != 0.0f && std::fabs(r.dir[a]) < kMinNormal;
  }
  return zero || sub;
}

// ---------------------------------------------------------------------------------------------
// Reproducibility

TEST(TriangleRaygenReproducible, SameSeedAndIndexGiveIdenticalBitsInAnyOrder) {
  const std::uint64_t indices[] = {0, 1, 63, 64, 65, 1000, 123456789, std::uint64_t{1} << 40};
  for (Dist d : kAllDists) {
    std::vector<TriCase> tris;
    std::vector<QuadCase> quads;
    for (std::uint64_t i : indices) {
      tris.push_back(tri_case(d, kSeed, i));
      quads.push_back(quad_case(d, kSeed, i));
    }
    for (int k = static_cast<int>(std::size(indices)) - 1; k >= 0; --k) {
      const std::uint64_t i = indices[k];
      (void)gen::triangle_ray(Dist::kUniform, kSeed + 1, i + 7, Triangle{});
      (void)gen::quad_for(Dist::kGrazing, kSeed + 3, i + 1);
      SCOPED_TRACE(where(d, kSeed, i));
      const TriCase t = tri_case(d, kSeed, i);
      EXPECT_TRUE(same_bits(t.tri, tris[k].tri)) << describe_tri(t.tri);
      EXPECT_TRUE(same_bits(t.ray, tris[k].ray)) << describe(t.ray) << " vs " << describe(tris[k].ray);
      const QuadCase q = quad_case(d, kSeed, i);
      EXPECT_TRUE(same_bits(q.quad, quads[k].quad)) << describe_quad(q.quad);
      EXPECT_TRUE(same_bits(q.ray, quads[k].ray)) << describe(q.ray) << " vs " << describe(quads[k].ray);
    }
  }
  const auto long_list = gen::random_triangles(kSeed, 200), short_list = gen::random_triangles(kSeed, 50);
  ASSERT_EQ(long_list.size(), 200u);
  for (std::size_t i = 0; i < short_list.size(); ++i) EXPECT_TRUE(same_bits(long_list[i], short_list[i])) << i;
  EXPECT_TRUE(gen::random_triangles(kSeed, 0).empty());

  const Mesh sphere = gen::uv_sphere({0.5f, -1, 2}, 3, 12, 7);
  const gen::LeakRay l1 = gen::leak_ray(sphere, {0.5f, -1, 2}, kSeed, 77);
  (void)gen::leak_ray(sphere, {0.5f, -1, 2}, kSeed, 78);
  const gen::LeakRay l2 = gen::leak_ray(sphere, {0.5f, -1, 2}, kSeed, 77);
  EXPECT_TRUE(same_bits(l1.ray, l2.ray));
  EXPECT_TRUE(same_bits(l1.point, l2.point));
  EXPECT_EQ(l1.face, l2.face);
  const Mesh again = gen::uv_sphere({0.5f, -1, 2}, 3, 12, 7);
  ASSERT_EQ(again.vertices.size(), sphere.vertices.size());
  EXPECT_EQ(std::memcmp(again.vertices.data(), sphere.vertices.data(), sphere.vertices.size() * sizeof(glm::vec3)), 0);
}

TEST(TriangleRaygenReproducible, DifferentSeedsAndIndicesDiffer) {
  for (Dist d : kAllDists) {
    int same_tri = 0, same_ray = 0, same_neighbour = 0, same_quad = 0;
    for (std::uint64_t i = 0; i < 64 * 20; i += 7) {
      const TriCase a = tri_case(d, 1, i), b = tri_case(d, 2, i);
      same_tri += same_bits(a.tri, b.tri);
      same_ray += same_bits(a.ray, gen::triangle_ray(d, 2, i, a.tri));
      same_neighbour += same_bits(a.ray, gen::triangle_ray(d, 1, i + 1, a.tri));
      same_quad += same_bits(gen::quad_for(d, 1, i), gen::quad_for(d, 2, i));
    }
    SCOPED_TRACE(gen::dist_name(d));
    // Degenerate draws include a few fixed shapes (points at a dyadic centre) that may repeat.
    EXPECT_LE(same_tri, 2);
    EXPECT_LE(same_ray, 2);
    EXPECT_LE(same_neighbour, 2);
    EXPECT_LE(same_quad, 2);
  }
}

/// FNV-1a over the bits of the first cases of every distribution: the same on every build (no
/// libm, no contraction). A change here means the generator changed; frozen campaign seeds then
/// describe different cases, so such a change must be deliberate.
std::uint64_t fingerprint() {
  std::uint64_t h = 0xcbf29ce484222325ull;
  auto feed = [&](const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t k = 0; k < n; ++k) h = (h ^ b[k]) * 0x100000001b3ull;
  };
  for (Dist d : kAllDists)
    for (std::uint64_t i = 0; i < 256; i += 5) {
      const TriCase t = tri_case(d, 42, i);
      const QuadCase q = quad_case(d, 42, i);
      feed(&t, sizeof t);
      feed(&q, sizeof q);
    }
  const Mesh s = gen::uv_sphere({1, 2, 3}, 0.75f, 17, 9);
  feed(s.vertices.data(), s.vertices.size() * sizeof(glm::vec3));
  for (std::uint64_t i = 0; i < 30; ++i) {
    const gen::LeakRay l = gen::leak_ray(s, {1, 2, 3}, 42, i);
    feed(&l.ray, sizeof l.ray);
  }
  return h;
}

TEST(TriangleRaygenReproducible, FrozenFingerprint) {
  const std::uint64_t h = fingerprint();
  std::printf("triangle raygen fingerprint: 0x%016llx\n", static_cast<unsigned long long>(h));
  EXPECT_EQ(h, 0xe5eef7794dd2ae2eull);
}

TEST(TriangleRaygenReproducible, FrozenNearlyParallelQuadRays) {
  // GCC 12 -O2 once turned (double)(float)d back into d for the x and y components here, so
  // the origin target − d was computed from the unrounded direction: -0x1.6c7ffep+2 and
  // 0x1.000112p-2 instead of the values below (which -O0 and clang give).
  const Quad q = gen::quad_for(Dist::kGrazing, 42, 0);
  EXPECT_TRUE(same_bits(q, Quad{{-0x1.b8p+2f, 0x1.8p-3f, 0x1.2p+1f}, {-0x1.a8p+2f, 0x1.4p+0f, 0x1.88p+1f},
                                {-0x1.e8p+2f, 0x1.3p+0f, 0x1.18p+2f}, {-0x1.f8p+2f, 0x1.8p-3f, 0x1.ap+1f}}))
      << describe_quad(q);
  const Ray r0 = gen::quad_ray(Dist::kGrazing, 42, 0, q), r30 = gen::quad_ray(Dist::kGrazing, 42, 30, q);
  EXPECT_TRUE(same_bits(r0.org, glm::vec3(-0x1.6c8p+2f, -0x1.af0008p-1f, 0x1.50008p-5f))) << describe(r0);
  EXPECT_TRUE(same_bits(r0.dir, glm::vec3(-0x1.c00004p+0f, 0x1.100004p+0f, 0x1.67fffep+1f))) << describe(r0);
  EXPECT_TRUE(same_bits(r30.org, glm::vec3(-0x1.b5001p+2f, 0x1.000114p-2f, 0x1.e3ffd2p+0f))) << describe(r30);
  EXPECT_TRUE(same_bits(r30.dir, glm::vec3(-0x1.ffff7ep-1f, -0x1.00044cp-4f, 0x1.50002ep+0f))) << describe(r30);
}

// ---------------------------------------------------------------------------------------------
// Distributions

double tri_hit_fraction(Dist d) {
  int hits = 0;
  for (std::uint64_t i = 0; i < kCases; ++i) {
    const TriCase c = tri_case(d, kSeed, i);
    hits += exact_hit(c.ray, c.tri);
  }
  return static_cast<double>(hits) / kCases;
}
double quad_hit_fraction(Dist d) {
  int hits = 0;
  for (std::uint64_t i = 0; i < kCases; ++i) {
    const QuadCase c = quad_case(d, kSeed, i);
    hits += exact_hit(c.ray, c.quad);
  }
  return static_cast<double>(hits) / kCases;
}

TEST(TriangleRaygenTargeted, HitsAboutHalfTheTimeExactly) {
  const double tri = tri_hit_fraction(Dist::kTargeted), quad = quad_hit_fraction(Dist::kTargeted);
  std::printf("targeted hit fraction: triangle %.3f quad %.3f (seed %llu)\n", tri, quad,
              static_cast<unsigned long long>(kSeed));
  EXPECT_GT(tri, 0.35);
  EXPECT_LT(tri, 0.65);
  EXPECT_GT(quad, 0.35);
  EXPECT_LT(quad, 0.65);
}

TEST(TriangleRaygenUniform, MostRaysMiss) {
  const double tri = tri_hit_fraction(Dist::kUniform), quad = quad_hit_fraction(Dist::kUniform);
  std::printf("uniform hit fraction: triangle %.3f quad %.3f\n", tri, quad);
  EXPECT_GT(tri, 0.0);
  EXPECT_LT(tri, 0.5);
  EXPECT_GT(quad, 0.0);
  EXPECT_LT(quad, 0.5);
}

/// The exact crossing, one ulp-free classification of a grazing ray against one triangle.
enum class Graze { kEdge, kVertex, kInPlane, kNearlyParallel, kOther };
Graze classify(const Ray& r, const Triangle& t) {
  const Crossing c = crossing(r, t);
  if (c.parallel) return c.in_plane ? Graze::kInPlane : Graze::kNearlyParallel;
  if (c.on_closed_triangle() && c.zeros() == 2) return Graze::kVertex;
  if (c.on_closed_triangle() && c.zeros() == 1) return Graze::kEdge;
  // |d · ng| ≤ 2^-6 |d| |ng|, judged in double (a classification, not a decision of the kernels).
  const glm::dvec3 d(canonical_dir(r.dir.x), canonical_dir(r.dir.y), canonical_dir(r.dir.z));
  const glm::dvec3 e1 = glm::dvec3(t.v1) - glm::dvec3(t.v0), e2 = glm::dvec3(t.v2) - glm::dvec3(t.v0);
  const glm::dvec3 n(e1.y * e2.z - e1.z * e2.y, e1.z * e2.x - e1.x * e2.z, e1.x * e2.y - e1.y * e2.x);
  const double dn = d.x * n.x + d.y * n.y + d.z * n.z;
  const double ld = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z), ln = std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z);
  if (std::fabs(dn) <= 0x1p-6 * ld * ln) return Graze::kNearlyParallel;
  return Graze::kOther;
}

TEST(TriangleRaygenGrazing, RaysPassExactlyThroughEdgesAndVerticesOrRunAlongThePlane) {
  int count[5] = {0, 0, 0, 0, 0};
  for (std::uint64_t i = 0; i < kCases; ++i) {
    const TriCase c = tri_case(Dist::kGrazing, kSeed, i);
    SCOPED_TRACE(where(Dist::kGrazing, kSeed, i) + ": " + describe(c.ray) + " " + describe_tri(c.tri));
    ASSERT_FALSE(is_degenerate(c.tri));
    const Graze g = classify(c.ray, c.tri);
    ASSERT_NE(g, Graze::kOther);
    ++count[static_cast<int>(g)];
  }
  std::printf("grazing triangles: edge %d vertex %d in-plane %d nearly parallel %d of %llu\n", count[0], count[1],
              count[2], count[3], static_cast<unsigned long long>(kCases));
  const int n = static_cast<int>(kCases);
  EXPECT_GT(count[0], n / 5);
  EXPECT_GT(count[1], n / 10);
  EXPECT_GT(count[2], n / 10);
  EXPECT_GT(count[3], n / 10);
}

TEST(TriangleRaygenGrazing, QuadRaysHitEdgesVerticesAndTheSharedDiagonal) {
  int exact_boundary = 0, diagonal = 0, along = 0;
  for (std::uint64_t i = 0; i < kCases; ++i) {
    const QuadCase c = quad_case(Dist::kGrazing, kSeed, i);
    SCOPED_TRACE(where(Dist::kGrazing, kSeed, i) + ": " + describe(c.ray) + " " + describe_quad(c.quad));
    ASSERT_FALSE(is_degenerate(c.quad));
    bool classified = false, on_diagonal = false, on_boundary = false;
    for (int h = 0; h < 2; ++h) {
      const Triangle t = quad_half(c.quad, h);
      const Graze g = classify(c.ray, t);
      classified |= g != Graze::kOther;
      const Crossing x = crossing(c.ray, t);
      if (x.on_closed_triangle() && x.zeros() > 0) {
        on_boundary = true;
        on_diagonal |= x.w[0] == 0;  // half-local vertex 0 (v0 or v2) is opposite the diagonal v1–v3
      }
      along += h == 0 && (g == Graze::kInPlane || g == Graze::kNearlyParallel);
    }
    // A ray aimed at one half's edge may cross the other (non-planar) half's plane anywhere.
    ASSERT_TRUE(classified);
    exact_boundary += on_boundary;
    diagonal += on_diagonal;
  }
  std::printf("grazing quads: %d through an edge or vertex exactly, %d on the diagonal, %d along half 0\n",
              exact_boundary, diagonal, along);
  EXPECT_GT(exact_boundary, static_cast<int>(kCases) * 2 / 5);
  EXPECT_GT(diagonal, static_cast<int>(kCases) / 10);
  EXPECT_GT(along, static_cast<int>(kCases) / 10);
}

TEST(TriangleRaygenAxis, SignedZerosAxisAlignedPrimitivesAndOriginsOnThePlane) {
  int pos_zero = 0, neg_zero = 0, axis_aligned = 0, on_plane = 0, hits = 0;
  for (std::uint64_t i = 0; i < kCases; ++i) {
    const TriCase c = tri_case(Dist::kAxis, kSeed, i);
    SCOPED_TRACE(where(Dist::kAxis, kSeed, i) + ": " + describe(c.ray) + " " + describe_tri(c.tri));
    ASSERT_TRUE(is_valid(c.ray));
    ASSERT_FALSE(is_degenerate(c.tri));
    bool has_zero = false, flat = false;
    for (int a = 0; a < 3; ++a) {
      if (c.ray.dir[a] == 0.0f) {
        has_zero = true;
        (std::signbit(c.ray.dir[a]) ? neg_zero : pos_zero)++;
      }
      flat |= c.tri.v0[a] == c.tri.v1[a] && c.tri.v0[a] == c.tri.v2[a];
    }
    ASSERT_TRUE(has_zero);
    axis_aligned += flat;
    on_plane += point_on_plane(c.ray.org, c.tri);
    hits += exact_hit(c.ray, c.tri);
  }
  const int n = static_cast<int>(kCases);
  std::printf("axis: %d axis-aligned, %d origins on the plane, %d hits of %d\n", axis_aligned, on_plane, hits, n);
  EXPECT_GT(pos_zero, n / 5);
  EXPECT_GT(neg_zero, n / 5);
  EXPECT_GT(axis_aligned, n / 2);
  EXPECT_GT(on_plane, n / 10);
  EXPECT_GT(hits, n / 4);
  int flat_quads = 0;
  for (std::uint64_t p = 0; p < 200; ++p) {
    const Quad q = gen::quad_for(Dist::kAxis, kSeed, p);
    ASSERT_FALSE(is_degenerate(q)) << describe_quad(q);
    for (int a = 0; a < 3; ++a) flat_quads += q.v0[a] == q.v1[a] && q.v0[a] == q.v2[a] && q.v0[a] == q.v3[a];
  }
  EXPECT_GT(flat_quads, 100);
}

TEST(TriangleRaygenFar, OriginsAreFarAndAimed) {
  int hits = 0;
  for (std::uint64_t i = 0; i < kCases; ++i) {
    const TriCase c = tri_case(Dist::kFar, kSeed, i);
    SCOPED_TRACE(where(Dist::kFar, kSeed, i) + ": " + describe(c.ray) + " " + describe_tri(c.tri));
    const glm::vec3 v[3] = {c.tri.v0, c.tri.v1, c.tri.v2};
    double d2 = 0;
    for (int a = 0; a < 3; ++a) {
      const double mid = (static_cast<double>(v[0][a]) + v[1][a] + v[2][a]) / 3.0;
      d2 += (c.ray.org[a] - mid) * (c.ray.org[a] - mid);
    }
    // Relative to the longest edge (the generator's size), within the spread of the box metric.
    const double ratio = std::sqrt(d2) / size_of(v, 3);
    ASSERT_GE(ratio, 0x1p10 * 0.99);
    ASSERT_LE(ratio, 0x1p24 * 1.01 * std::sqrt(3.0));
    hits += exact_hit(c.ray, c.tri);
  }
  EXPECT_GT(hits, static_cast<int>(kCases) / 4);
}

TEST(TriangleRaygenScale, SizesAndOffsetsSpanTheRange) {
  double min_size = 1e300, max_size = 0, min_off = 1e300, max_off = 0;
  for (std::uint64_t p = 0; p < 1000; ++p) {
    const Triangle t = gen::triangle_for(Dist::kScale, kSeed, p);
    const glm::vec3 v[3] = {t.v0, t.v1, t.v2};
    const double size = size_of(v, 3);
    double off = 0;
    for (int a = 0; a < 3; ++a) off = std::max(off, std::fabs(v[0][a] + 0.0));
    if (size > 0) min_size = std::min(min_size, size);
    max_size = std::max(max_size, size);
    min_off = std::min(min_off, off);
    max_off = std::max(max_off, off);
  }
  int hits = 0;
  for (std::uint64_t i = 0; i < kCases; ++i) {
    const TriCase c = tri_case(Dist::kScale, kSeed, i);
    ASSERT_TRUE(is_valid(c.ray)) << where(Dist::kScale, kSeed, i) << ": " << describe(c.ray);
    hits += exact_hit(c.ray, c.tri);
  }
  EXPECT_LT(min_size, 1e-29);
  EXPECT_GT(max_size, 1e29);
  EXPECT_LT(min_off, 1e-29);
  EXPECT_GT(max_off, 1e29);
  EXPECT_GT(hits, static_cast<int>(kCases) / 5);
}

TEST(TriangleRaygenInside, OriginsLieOnThePlaneAndOftenOnTheTriangle) {
  int dyadic = 0, on_triangle = 0, general = 0, general_near = 0;
  for (std::uint64_t i = 0; i < kCases; ++i) {
    const TriCase c = tri_case(Dist::kInside, kSeed, i);
    SCOPED_TRACE(where(Dist::kInside, kSeed, i) + ": " + describe(c.ray) + " " + describe_tri(c.tri));
    bool is_dyadic = true;
    for (const glm::vec3& v : {c.tri.v0, c.tri.v1, c.tri.v2})
      for (int a = 0; a < 3; ++a) is_dyadic &= v[a] * 64.0f == std::trunc(v[a] * 64.0f) && std::fabs(v[a]) <= 64.0f;
    if (is_dyadic) {
      // Exactly on the plane, every one of them.
      ++dyadic;
      ASSERT_TRUE(point_on_plane(c.ray.org, c.tri));
      const auto w = barycentrics(c.ray.org, c.tri);
      on_triangle += w[0] >= 0 && w[1] >= 0 && w[2] >= 0;
    } else {
      // A rounded point of the plane: within a few ulps of the coordinates (relative 2^-21).
      ++general;
      const glm::dvec3 v0(c.tri.v0), e1 = glm::dvec3(c.tri.v1) - v0, e2 = glm::dvec3(c.tri.v2) - v0;
      const glm::dvec3 n(e1.y * e2.z - e1.z * e2.y, e1.z * e2.x - e1.x * e2.z, e1.x * e2.y - e1.y * e2.x);
      const glm::dvec3 q = glm::dvec3(c.ray.org) - v0;
      const double dist = std::fabs(q.x * n.x + q.y * n.y + q.z * n.z) / std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z);
      const double scale = std::max({std::fabs(v0.x), std::fabs(v0.y), std::fabs(v0.z), 1.0}) + 2 * std::sqrt(e1.x * e1.x + e1.y * e1.y + e1.z * e1.z);
      general_near += dist <= scale * 0x1p-21;
    }
  }
  std::printf("inside: %d dyadic (%d origins on the closed triangle), %d general (%d within 2^-21)\n", dyadic,
              on_triangle, general, general_near);
  EXPECT_GT(dyadic, static_cast<int>(kCases) / 4);
  EXPECT_GT(on_triangle, dyadic * 5 / 8);
  EXPECT_LT(on_triangle, dyadic * 7 / 8);
  EXPECT_EQ(general_near, general);
}

TEST(TriangleRaygenDegenerate, EveryCaseIsDegenerateSomehow) {
  int degenerate = 0, zero_dirs = 0, slivers = 0, tiny = 0;
  for (std::uint64_t i = 0; i < kCases; ++i) {
    const TriCase c = tri_case(Dist::kDegenerate, kSeed, i);
    SCOPED_TRACE(where(Dist::kDegenerate, kSeed, i) + ": " + describe(c.ray) + " " + describe_tri(c.tri));
    const bool deg = is_degenerate(c.tri);
    bool sliver = false, subnormal = false;
    if (!deg) {
      const glm::dvec3 v0(c.tri.v0), e1 = glm::dvec3(c.tri.v1) - v0, e2 = glm::dvec3(c.tri.v2) - v0;
      const glm::dvec3 n(e1.y * e2.z - e1.z * e2.y, e1.z * e2.x - e1.x * e2.z, e1.x * e2.y - e1.y * e2.x);
      const double sin2 = (n.x * n.x + n.y * n.y + n.z * n.z) / ((e1.x * e1.x + e1.y * e1.y + e1.z * e1.z) *
                                                                (e2.x * e2.x + e2.y * e2.y + e2.z * e2.z));
      sliver = sin2 < 0x1p-16;
      subnormal = true;
      for (const glm::vec3& v : {c.tri.v0, c.tri.v1, c.tri.v2})
        for (int a = 0; a < 3; ++a) subnormal &= std::fabs(v[a]) < kMinNormal;
    }
    const bool odd_dir = has_zero_or_subnormal_dir(c.ray);
    ASSERT_TRUE(deg || sliver || subnormal || odd_dir);
    ASSERT_TRUE(is_valid(c.ray));
    degenerate += deg;
    zero_dirs += odd_dir;
    slivers += sliver;
    tiny += subnormal;
  }
  const int n = static_cast<int>(kCases);
  std::printf("degenerate: %d degenerate triangles, %d slivers, %d subnormal-sized, %d zero/subnormal dirs\n",
              degenerate, slivers, tiny, zero_dirs);
  EXPECT_GT(degenerate, n / 3);
  EXPECT_GT(slivers, n / 20);
  EXPECT_GT(tiny, n / 20);
  EXPECT_GT(zero_dirs, n / 4);
}

TEST(TriangleRaygenDegenerate, QuadsHaveCollinearHalvesBowTiesOrFolds) {
  int degenerate = 0, one_half = 0, opposite = 0;
  for (std::uint64_t p = 0; p < 400; ++p) {
    const Quad q = gen::quad_for(Dist::kDegenerate, kSeed, p);
    SCOPED_TRACE(describe_quad(q));
    if (is_degenerate(q)) {
      ++degenerate;
      continue;
    }
    const Triangle h0 = quad_half(q, 0), h1 = quad_half(q, 1);
    if (is_collinear(h0) || is_collinear(h1)) {
      ++one_half;
      continue;
    }
    // Bow-ties and folds: the halves' normals point opposite ways.
    const Q3 a0 = exact3(h0.v0), a1 = exact3(h1.v0);
    const Q3 n0 = cross(sub(exact3(h0.v1), a0), sub(exact3(h0.v2), a0));
    const Q3 n1 = cross(sub(exact3(h1.v1), a1), sub(exact3(h1.v2), a1));
    ASSERT_LT(dot(n0, n1), 0);
    ++opposite;
  }
  std::printf("degenerate quads: %d degenerate, %d with one collinear half, %d bow-ties or folds of 400\n",
              degenerate, one_half, opposite);
  EXPECT_GT(degenerate, 100);
  EXPECT_GT(one_half, 40);
  EXPECT_GT(opposite, 40);
}

TEST(TriangleRaygenQuads, ConvexPlanarAndNonPlanar) {
  for (Dist d : {Dist::kUniform, Dist::kTargeted, Dist::kGrazing, Dist::kFar, Dist::kInside}) {
    int planar = 0, non_planar = 0;
    for (std::uint64_t p = 0; p < 300; ++p) {
      const Quad q = gen::quad_for(d, kSeed, p);
      SCOPED_TRACE(where(d, kSeed, p) + ": " + describe_quad(q));
      ASSERT_FALSE(is_degenerate(q));
      // Convex: both halves face the same way, and each diagonal separates the other two corners.
      const Triangle h0 = quad_half(q, 0), h1 = quad_half(q, 1);
      const Q3 a0 = exact3(h0.v0), a1 = exact3(h1.v0);
      const Q3 n0 = cross(sub(exact3(h0.v1), a0), sub(exact3(h0.v2), a0));
      const Q3 n1 = cross(sub(exact3(h1.v1), a1), sub(exact3(h1.v2), a1));
      ASSERT_GT(dot(n0, n1), 0);
      const int o = orient3d(q.v0, q.v1, q.v2, q.v3);
      planar += o == 0;
      non_planar += o != 0;
    }
    SCOPED_TRACE(gen::dist_name(d));
    EXPECT_GT(planar, 60);
    EXPECT_GT(non_planar, 30);
  }
}

TEST(TriangleRaygenInvalid, EveryRayIsInvalid) {
  for (std::uint64_t i = 0; i < kCases; ++i) {
    const TriCase c = tri_case(Dist::kInvalid, kSeed, i);
    const QuadCase q = quad_case(Dist::kInvalid, kSeed, i);
    SCOPED_TRACE(where(Dist::kInvalid, kSeed, i) + ": " + describe(c.ray) + " / " + describe(q.ray));
    ASSERT_FALSE(is_valid(c.ray));
    ASSERT_FALSE(is_valid(q.ray));
  }
}

TEST(TriangleRaygenValid, EveryOtherDistributionGivesValidRays) {
  for (Dist d : kAllDists) {
    if (d == Dist::kInvalid) continue;
    for (std::uint64_t i = 0; i < kCases; i += 3) {
      const TriCase c = tri_case(d, kSeed, i);
      const QuadCase q = quad_case(d, kSeed, i);
      SCOPED_TRACE(where(d, kSeed, i) + ": " + describe(c.ray) + " / " + describe(q.ray));
      ASSERT_TRUE(is_valid(c.ray));
      ASSERT_TRUE(is_valid(q.ray));
    }
  }
}

TEST(TriangleRaygenEnds, AboutOneRayInEightEndsAtThePlaneCrossing) {
  for (Dist d : kAllDists) {
    if (d == Dist::kInvalid) continue;
    int finite = 0, exactly_at = 0, quad_finite = 0;
    for (std::uint64_t i = 0; i < kCases; ++i) {
      const TriCase c = tri_case(d, kSeed, i);
      quad_finite += quad_case(d, kSeed, i).ray.tfar != kMaxFloat;
      if (c.ray.tfar == kMaxFloat) continue;
      ++finite;
      if (is_degenerate(c.tri)) continue;
      const Crossing x = crossing(c.ray, c.tri);
      exactly_at += !x.parallel && ref::round_nearest(x.t) == c.ray.tfar;
    }
    SCOPED_TRACE(gen::dist_name(d));
    const int n = static_cast<int>(kCases);
    EXPECT_GT(finite, n / 20);
    EXPECT_LT(finite, n / 4);
    EXPECT_GT(quad_finite, n / 20);
    EXPECT_LT(quad_finite, n / 4);
    if (d != Dist::kDegenerate) {
      EXPECT_GT(exactly_at, finite / 10);
    }
  }
}

TEST(TriangleRaygenScenes, SharedEdgesCoplanarNeighboursAndCopies) {
  const auto tris = gen::random_triangles(kSeed, 200);
  int shared_edges = 0, coplanar_neighbours = 0, copies = 0, shared_vertex = 0;
  for (std::size_t i = 0; i < tris.size(); ++i) {
    ASSERT_FALSE(is_degenerate(tris[i])) << i << " " << describe_tri(tris[i]);
    const glm::vec3 a[3] = {tris[i].v0, tris[i].v1, tris[i].v2};
    for (std::size_t j = 0; j < i; ++j) {
      const glm::vec3 b[3] = {tris[j].v0, tris[j].v1, tris[j].v2};
      int common = 0;
      for (const auto& p : a)
        for (const auto& q : b) common += same_bits(p, q);
      copies += common == 3;
      shared_vertex += common == 1;
      if (common == 2) {
        ++shared_edges;
        const glm::vec3* apex = nullptr;
        for (const auto& p : a) {
          bool in_b = false;
          for (const auto& q : b) in_b |= same_bits(p, q);
          if (!in_b) apex = &p;
        }
        coplanar_neighbours += apex != nullptr && point_on_plane(*apex, tris[j]);
      }
    }
  }
  std::printf("scene: %d shared edges (%d coplanar), %d shared vertices, %d copies\n", shared_edges,
              coplanar_neighbours, shared_vertex, copies);
  EXPECT_GT(shared_edges, 40);
  EXPECT_GT(coplanar_neighbours, 20);
  EXPECT_GT(shared_vertex, 10);
  EXPECT_GT(copies, 10);
}

// ---------------------------------------------------------------------------------------------
// Meshes

/// Exact signed volume ×6 of a closed mesh (sum of det[v0, v1, v2]): positive when wound outward.
mpq_class six_volume(const Mesh& m) {
  mpq_class v = 0;
  for (const auto& f : m.faces) {
    const Q3 a = exact3(m.vertices[f[0]]), b = exact3(m.vertices[f[1]]), c = exact3(m.vertices[f[2]]);
    v += dot(a, cross(b, c));
  }
  return v;
}

/// Every face's normal points away from the centre (exactly: ng · (v0 − centre) > 0).
bool faces_point_away(const Mesh& m, const glm::vec3& centre) {
  const Q3 c = exact3(centre);
  for (const auto& f : m.faces) {
    const Q3 a = exact3(m.vertices[f[0]]);
    const Q3 ng = cross(sub(exact3(m.vertices[f[1]]), a), sub(exact3(m.vertices[f[2]]), a));
    if (dot(ng, sub(a, c)) <= 0) return false;
  }
  return true;
}

TEST(MeshGen, UvSphereIsAClosedOutwardSphere) {
  for (const auto& [n_lon, n_lat] : {std::pair{3, 2}, std::pair{4, 2}, std::pair{12, 7}, std::pair{33, 17}}) {
    const glm::vec3 centre(0.25f, -3.0f, 7.5f);
    const float radius = 2.5f;
    const Mesh m = gen::uv_sphere(centre, radius, n_lon, n_lat);
    SCOPED_TRACE(std::to_string(n_lon) + " x " + std::to_string(n_lat));
    EXPECT_EQ(m.vertices.size(), static_cast<std::size_t>(n_lon * (n_lat - 1) + 2));
    EXPECT_EQ(m.faces.size(), static_cast<std::size_t>(2 * n_lon * (n_lat - 1)));
    EXPECT_TRUE(gen::is_closed_manifold(m));
    EXPECT_GT(six_volume(m), 0);
    EXPECT_TRUE(faces_point_away(m, centre));
    EXPECT_TRUE(same_bits(m.vertices.front(), glm::vec3(0.25f, -3.0f, 10.0f)));
    EXPECT_TRUE(same_bits(m.vertices.back(), glm::vec3(0.25f, -3.0f, 5.0f)));
    std::set<std::array<float, 3>> distinct;
    for (const glm::vec3& v : m.vertices) {
      distinct.insert({v.x, v.y, v.z});
      const glm::dvec3 d = glm::dvec3(v) - glm::dvec3(centre);
      EXPECT_NEAR(std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z), radius, 4e-6);
    }
    EXPECT_EQ(distinct.size(), m.vertices.size());  // no duplicated seam or pole vertices
  }
}

TEST(MeshGen, SphereAnglesMatchLibmAndFrozenVertices) {
  // The generator evaluates its own polynomials; libm is only the yardstick here.
  const int n_lon = 24, n_lat = 12;
  const Mesh m = gen::uv_sphere({0, 0, 0}, 1.0f, n_lon, n_lat);
  const double pi = 3.14159265358979323846;
  for (int j = 1; j < n_lat; ++j)
    for (int i = 0; i < n_lon; ++i) {
      const glm::vec3 v = m.vertices[static_cast<std::size_t>(1 + (j - 1) * n_lon + i)];
      const double theta = pi * j / n_lat, phi = 2 * pi * i / n_lon;
      const glm::vec3 want(static_cast<float>(std::sin(theta) * std::cos(phi)),
                           static_cast<float>(std::sin(theta) * std::sin(phi)), static_cast<float>(std::cos(theta)));
      for (int a = 0; a < 3; ++a) {
        // Within one float ulp, or both within 2^-30 of an exact zero (libm's cos(π/2) is 6e-17).
        const bool close = std::fabs(ref::ulp_diff(v[a], want[a])) <= 1 || std::fabs(v[a] - want[a]) <= 0x1p-30f;
        EXPECT_TRUE(close) << "ring " << j << " meridian " << i << " axis " << a << ": " << hex(v);
      }
    }
  // Mirror symmetry is exact: every coordinate is the same polynomial value up to sign.
  const glm::vec3 a = m.vertices[1 + 1], b = m.vertices[1 + n_lon - 1];  // φ = 15° and −15° on the first ring
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, -b.y);
  EXPECT_EQ(a.z, b.z);
  const glm::vec3 quarter = m.vertices[static_cast<std::size_t>(1 + (n_lat / 2 - 1) * n_lon + n_lon / 4)];
  EXPECT_TRUE(same_bits(quarter, glm::vec3(0.0f, 1.0f, 0.0f))) << hex(quarter);  // θ = φ = 90° exactly
  // Frozen: θ = 15°, φ = 15° (sin 15° cos 15° = 1/4, sin² 15° = (2 − √3)/4, cos 15° = (√6 + √2)/4).
  EXPECT_TRUE(same_bits(m.vertices[1 + 1], glm::vec3(0x1p-2f, 0x1.126146p-4f, 0x1.ee8dd4p-1f))) << hex(m.vertices[2]);
}

TEST(MeshGen, TessellatedCubeIsClosedOutwardAndExactOnItsFaces) {
  for (int n : {1, 2, 3, 8}) {
    const glm::vec3 centre(1.0f, -2.0f, 0.5f);
    const float half = 1.5f;
    const Mesh m = gen::tessellated_cube(centre, half, n);
    SCOPED_TRACE("n = " + std::to_string(n));
    EXPECT_EQ(m.vertices.size(), static_cast<std::size_t>(6 * n * n + 2));
    EXPECT_EQ(m.faces.size(), static_cast<std::size_t>(12 * n * n));
    EXPECT_TRUE(gen::is_closed_manifold(m));
    // Outward, and the volume exactly (2·half)^3 when the grid is exact (n a power of two).
    const mpq_class v6 = six_volume(m);
    EXPECT_GT(v6, 0);
    if ((n & (n - 1)) == 0) {
      EXPECT_EQ(v6, 6 * 27);
    }
    for (const glm::vec3& p : m.vertices) {
      int on = 0;
      for (int a = 0; a < 3; ++a) {
        on += p[a] == centre[a] - half || p[a] == centre[a] + half;
        EXPECT_GE(p[a], centre[a] - half);
        EXPECT_LE(p[a], centre[a] + half);
      }
      EXPECT_GE(on, 1) << hex(p);
    }
  }
}

TEST(MeshGen, TransformedScalesAndOffsetsEveryVertex) {
  const Mesh m = gen::uv_sphere({0, 0, 0}, 1.0f, 8, 5);
  const Mesh t = gen::transformed(m, {0x1p20f, -3.0f, 0.125f}, 0.5f);
  ASSERT_EQ(t.vertices.size(), m.vertices.size());
  EXPECT_EQ(t.faces, m.faces);
  for (std::size_t i = 0; i < m.vertices.size(); ++i)
    for (int a = 0; a < 3; ++a) {
      const double want = 0.5 * m.vertices[i][a] + (a == 0 ? 0x1p20 : a == 1 ? -3.0 : 0.125);
      EXPECT_EQ(t.vertices[i][a], static_cast<float>(want)) << i;
    }
  EXPECT_TRUE(same_bits(t.vertices.front(), glm::vec3(0x1p20f, -3.0f, 0.625f)));
  EXPECT_TRUE(gen::is_closed_manifold(t));
  // Rounded once: (1 + 2^-23)² + 2^-24 = 1 + 2.5·2^-23 + 2^-46 rounds up to 1 + 3·2^-23; float
  // arithmetic would round the product to 1 + 2·2^-23 first and then tie down to it.
  Mesh one;
  one.vertices = {{0x1.000002p0f, 0, 0}};
  EXPECT_EQ(gen::transformed(one, {0x1p-24f, 0, 0}, 0x1.000002p0f).vertices[0].x, 0x1.000006p0f);
}

TEST(MeshGen, BadArgumentsThrow) {
  EXPECT_THROW(gen::uv_sphere({0, 0, 0}, 1.0f, 2, 5), std::invalid_argument);
  EXPECT_THROW(gen::uv_sphere({0, 0, 0}, 1.0f, 5, 1), std::invalid_argument);
  EXPECT_THROW(gen::uv_sphere({0, 0, 0}, 0.0f, 5, 5), std::invalid_argument);
  EXPECT_THROW(gen::uv_sphere({0, 0, 0}, -1.0f, 5, 5), std::invalid_argument);
  EXPECT_THROW(gen::uv_sphere({NAN, 0, 0}, 1.0f, 5, 5), std::invalid_argument);
  EXPECT_THROW(gen::uv_sphere({0, 0, 0}, 1.0f, 1 << 14, 1 << 14), std::invalid_argument);
  EXPECT_THROW(gen::tessellated_cube({0, 0, 0}, 1.0f, 0), std::invalid_argument);
  EXPECT_THROW(gen::tessellated_cube({0, 0, 0}, 1.0f, 1025), std::invalid_argument);
  EXPECT_THROW(gen::tessellated_cube({0, 0, 0}, INFINITY, 2), std::invalid_argument);
  EXPECT_THROW(gen::leak_ray(Mesh{}, {0, 0, 0}, 1, 0), std::invalid_argument);
  Mesh broken;
  broken.vertices = {{0, 0, 0}};
  broken.faces = {{0, 1, 2}};
  EXPECT_THROW(gen::leak_ray(broken, {0, 0, 0}, 1, 0), std::invalid_argument);
  try {
    gen::uv_sphere({0, 0, 0}, 1.0f, 2, 5);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("uv_sphere"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
  }
}

Mesh tetrahedron() {
  Mesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  m.faces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return m;
}

TEST(MeshGen, ClosedManifoldRejectsOpenFlippedDuplicatedAndPinchedMeshes) {
  const Mesh t = tetrahedron();
  EXPECT_TRUE(gen::is_closed_manifold(t));
  EXPECT_GT(six_volume(t), 0);
  EXPECT_FALSE(gen::is_closed_manifold(Mesh{}));

  Mesh open = t;
  open.faces.pop_back();
  EXPECT_FALSE(gen::is_closed_manifold(open));

  Mesh flipped = t;
  std::swap(flipped.faces[1][1], flipped.faces[1][2]);
  EXPECT_FALSE(gen::is_closed_manifold(flipped));

  Mesh doubled = t;
  doubled.faces.push_back(t.faces[0]);
  EXPECT_FALSE(gen::is_closed_manifold(doubled));

  Mesh repeated = t;
  repeated.faces[0] = {0, 0, 1};
  EXPECT_FALSE(gen::is_closed_manifold(repeated));

  Mesh out_of_range = t;
  out_of_range.faces[0][2] = 4;
  EXPECT_FALSE(gen::is_closed_manifold(out_of_range));
  out_of_range.faces[0][2] = -1;
  EXPECT_FALSE(gen::is_closed_manifold(out_of_range));

  // Two tetrahedra sharing only vertex 0: every edge is paired, but the vertex joins two sheets.
  Mesh pinched = t;
  pinched.vertices.push_back({-1, 0, 0});
  pinched.vertices.push_back({0, -1, 0});
  pinched.vertices.push_back({0, 0, -1});
  for (auto f : t.faces) {
    for (auto& k : f) k = k == 0 ? 0 : k + 3;
    pinched.faces.push_back(f);
  }
  EXPECT_FALSE(gen::is_closed_manifold(pinched));

  // Two separate closed pieces are fine, and unused vertices are allowed.
  Mesh two = gen::tessellated_cube({0, 0, 0}, 1.0f, 2);
  const Mesh other = gen::tessellated_cube({5, 0, 0}, 1.0f, 1);
  const auto base = static_cast<std::int32_t>(two.vertices.size()) + 1;
  two.vertices.push_back({9, 9, 9});
  two.vertices.insert(two.vertices.end(), other.vertices.begin(), other.vertices.end());
  for (auto f : other.faces) {
    for (auto& k : f) k += base;
    two.faces.push_back(f);
  }
  EXPECT_TRUE(gen::is_closed_manifold(two));
}

// ---------------------------------------------------------------------------------------------
// Leak rays

TEST(LeakRays, CycleTargetsAndAimAtThem) {
  const glm::vec3 centre(0.5f, 0.25f, -1.0f);
  const Mesh m = gen::uv_sphere(centre, 2.0f, 20, 11);
  for (std::uint64_t i = 0; i < 600; ++i) {
    const gen::LeakRay l = gen::leak_ray(m, centre, kSeed, i);
    SCOPED_TRACE("seed " + std::to_string(kSeed) + " index " + std::to_string(i) + ": " + describe(l.ray));
    ASSERT_EQ(static_cast<int>(l.target), static_cast<int>(i % 3));
    ASSERT_GE(l.face, 0);
    ASSERT_LT(static_cast<std::size_t>(l.face), m.faces.size());
    EXPECT_TRUE(same_bits(l.ray.org, centre));
    EXPECT_EQ(l.ray.tnear, 0.0f);
    EXPECT_EQ(l.ray.tfar, kMaxFloat);
    ASSERT_TRUE(is_valid(l.ray));
    for (int a = 0; a < 3; ++a)
      EXPECT_EQ(l.ray.dir[a], static_cast<float>(static_cast<double>(l.point[a]) - centre[a]));
    const auto& f = m.faces[static_cast<std::size_t>(l.face)];
    const Triangle tri{m.vertices[f[0]], m.vertices[f[1]], m.vertices[f[2]]};
    if (l.target == gen::LeakTarget::kVertex) {
      EXPECT_TRUE(same_bits(l.point, tri.v0) || same_bits(l.point, tri.v1) || same_bits(l.point, tri.v2));
    } else {
      // Within rounding of the face's plane, and inside (kFace) or on an edge (kEdge) of it.
      const glm::dvec3 v0(tri.v0), e1 = glm::dvec3(tri.v1) - v0, e2 = glm::dvec3(tri.v2) - v0;
      const glm::dvec3 n(e1.y * e2.z - e1.z * e2.y, e1.z * e2.x - e1.x * e2.z, e1.x * e2.y - e1.y * e2.x);
      const double nn = n.x * n.x + n.y * n.y + n.z * n.z;
      const glm::dvec3 q = glm::dvec3(l.point) - v0;
      const glm::dvec3 qe2(q.y * e2.z - q.z * e2.y, q.z * e2.x - q.x * e2.z, q.x * e2.y - q.y * e2.x);
      const glm::dvec3 e1q(e1.y * q.z - e1.z * q.y, e1.z * q.x - e1.x * q.z, e1.x * q.y - e1.y * q.x);
      const double u = (qe2.x * n.x + qe2.y * n.y + qe2.z * n.z) / nn, v = (e1q.x * n.x + e1q.y * n.y + e1q.z * n.z) / nn;
      const double w = 1 - u - v, eps = 1e-5;
      EXPECT_GE(std::min({u, v, w}), l.target == gen::LeakTarget::kFace ? 1.0 / 64 - eps : -eps) << u << " " << v;
      if (l.target == gen::LeakTarget::kEdge) {
        EXPECT_LE(std::min({std::fabs(u), std::fabs(v), std::fabs(w)}), eps);
      }
    }
  }
}

/// Whether the ray hits any face of the mesh exactly (a double pre-filter skips faces it clearly misses).
bool hits_mesh_exactly(const Ray& r, const Mesh& m) {
  const glm::dvec3 o(r.org), d(r.dir);
  for (const auto& f : m.faces) {
    const Triangle tri{m.vertices[f[0]], m.vertices[f[1]], m.vertices[f[2]]};
    const glm::dvec3 v0(tri.v0), e1 = glm::dvec3(tri.v1) - v0, e2 = glm::dvec3(tri.v2) - v0, s = o - v0;
    const glm::dvec3 p(d.y * e2.z - d.z * e2.y, d.z * e2.x - d.x * e2.z, d.x * e2.y - d.y * e2.x);
    const glm::dvec3 q(s.y * e1.z - s.z * e1.y, s.z * e1.x - s.x * e1.z, s.x * e1.y - s.y * e1.x);
    const double det = p.x * e1.x + p.y * e1.y + p.z * e1.z;
    if (det == 0) continue;
    const double u = (p.x * s.x + p.y * s.y + p.z * s.z) / det, v = (q.x * d.x + q.y * d.y + q.z * d.z) / det;
    if (u < -1e-6 || v < -1e-6 || u + v > 1 + 1e-6) continue;
    if (exact_hit(r, tri)) return true;
  }
  return false;
}

TEST(LeakRays, NoneEscapesAClosedMeshInExactArithmetic) {
  // The exact semantics are watertight: a ray from inside a closed mesh hits some face, whether
  // it is aimed at a face, an edge or a vertex. (A kernel's leak test is this, with the kernel.)
  const glm::vec3 centre(0.375f, -0.5f, 1.25f);
  const Mesh meshes[] = {gen::uv_sphere(centre, 1.5f, 16, 9), gen::tessellated_cube(centre, 1.0f, 3),
                         gen::transformed(gen::uv_sphere({0, 0, 0}, 1.0f, 7, 5), centre, 0x1p-20f)};
  const glm::vec3 insides[] = {centre, centre + glm::vec3(0.25f, -0.125f, 0.3f), centre};
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(gen::is_closed_manifold(meshes[k]));
    for (std::uint64_t i = 0; i < 150; ++i) {
      const gen::LeakRay l = gen::leak_ray(meshes[k], insides[k], kSeed, i);
      ASSERT_TRUE(hits_mesh_exactly(l.ray, meshes[k])) << "mesh " << k << " seed " << kSeed << " index " << i << ": "
                                                       << describe(l.ray);
    }
  }
}

}  // namespace
}  // namespace isect
