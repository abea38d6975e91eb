// One ray × M disks, planes, cylinders, cones, ellipsoids and general quadrics (isect/quadric/shape_block.h): every slot of
// the block gives the bits of the variant's scalar entry point, at every ISA, with degenerate
// primitives and padding among the slots; the dispatcher refuses mismatched names and types.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "isect/dispatch.h"
#include "isect/io/describe.h"
#include "isect/quadric.h"
#include "isect/quadric/shape_block.h"

namespace isect {
namespace {

constexpr std::uint32_t kSeed = 20261218;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

struct Rng {
  std::mt19937 gen;
  explicit Rng(std::uint32_t seed) : gen(seed) {}
  float u(float lo, float hi) { return std::uniform_real_distribution<float>(lo, hi)(gen); }
  glm::vec3 v(float lo, float hi) { return {u(lo, hi), u(lo, hi), u(lo, hi)}; }
  glm::vec3 unit() {
    for (;;) {
      const glm::vec3 p = v(-1.0f, 1.0f);
      const float l = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
      if (l > 0.1f && l <= 1.0f) return p / l;
    }
  }
};

Disk random_prim(Rng& g, const Disk*) { return Disk{g.v(-2, 2), g.unit(), g.u(0.2f, 1.5f)}; }
Plane random_prim(Rng& g, const Plane*) { return Plane{g.unit() * g.u(0.5f, 2.0f), g.u(-2, 2)}; }
Cylinder random_prim(Rng& g, const Cylinder*) {
  const glm::vec3 c = g.v(-2, 2), a = g.unit() * g.u(0.3f, 1.5f);
  return Cylinder{c - a, c + a, g.u(0.1f, 1.0f), g.u(0, 1) < 0.5f};
}
Ellipsoid random_prim(Rng& g, const Ellipsoid*) {
  const glm::vec3 a = g.unit(), helper = std::fabs(a.x) < 0.5f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
  glm::vec3 b = glm::cross(a, helper);
  b /= std::sqrt(glm::dot(b, b));
  const glm::vec3 c = glm::cross(a, b);
  return Ellipsoid{g.v(-2, 2), g.v(0.2f, 1.5f), glm::mat3(a, b, c)};
}

Cone random_prim(Rng& g, const Cone*) {
  // Frusta, cylinders and apexes at either end, capped or open: every cap mask is exercised.
  const glm::vec3 c = g.v(-2, 2), a = g.unit() * g.u(0.3f, 1.5f);
  const float shape = g.u(0, 1);
  const float r0 = shape < 0.2f ? 0.0f : g.u(0.1f, 1.0f), r1 = shape > 0.8f ? 0.0f : shape > 0.6f ? r0 : g.u(0.1f, 1.0f);
  return Cone{c - a, r0, c + a, r1, g.u(0, 1) < 0.5f};
}
Quadric random_prim(Rng& g, const Quadric*) {
  // Ellipsoids, hyperboloids, paraboloids and cylinders with cross terms, clipped by a box around
  // their centre that cuts some of them.
  const glm::vec3 c = g.v(-2, 2);
  Quadric q;
  for (int k = 0; k < 6; ++k) q.coef[static_cast<std::size_t>(k)] = k < 3 ? g.u(-0.5f, 2.0f) : g.u(-0.5f, 0.5f);
  // (x − c)ᵀM(x − c) − s with M from A … F: the linear part −(2M c), the constant cᵀMc − s.
  const float a = q.coef[0], b = q.coef[1], cc = q.coef[2], d = q.coef[3] / 2, e = q.coef[4] / 2, f = q.coef[5] / 2;
  const glm::vec3 mc{a * c.x + d * c.y + e * c.z, d * c.x + b * c.y + f * c.z, e * c.x + f * c.y + cc * c.z};
  q.coef[6] = -2 * mc.x;
  q.coef[7] = -2 * mc.y;
  q.coef[8] = -2 * mc.z;
  q.coef[9] = c.x * mc.x + c.y * mc.y + c.z * mc.z - g.u(0.1f, 1.0f);
  const float h = g.u(0.5f, 1.5f);
  q.lo = c - h;
  q.hi = c + h;
  return q;
}

std::vector<Disk> degenerate(const Disk*) { return {Disk{{0, 0, 0}, {0, 0, 1}, 0.0f}, Disk{{kNaN, 0, 0}, {0, 0, 1}, 1.0f}, Disk{{0, 0, 0}, {0, 0, 0}, 1.0f}}; }
std::vector<Plane> degenerate(const Plane*) { return {Plane{{0, 0, 0}, 1.0f}, Plane{{0, kNaN, 1}, 0.0f}}; }
std::vector<Cylinder> degenerate(const Cylinder*) {
  return {Cylinder{{0, 0, 0}, {0, 0, 0}, 1.0f, true}, Cylinder{{0, 0, 0}, {0, 0, 1}, 0.0f, true},
          Cylinder{{0, 0, 0}, {0, 0, 1}, -1.0f, false}};
}
std::vector<Ellipsoid> degenerate(const Ellipsoid*) {
  return {Ellipsoid{{0, 0, 0}, {1, 0, 1}, glm::mat3(1.0f)}, Ellipsoid{{0, 0, kNaN}, {1, 1, 1}, glm::mat3(1.0f)}};
}

std::vector<Cone> degenerate(const Cone*) {
  return {Cone{{0, 0, 0}, 1.0f, {0, 0, 0}, 1.0f, true}, Cone{{0, 0, 0}, 0.0f, {0, 0, 1}, 0.0f, true},
          Cone{{0, kNaN, 0}, 1.0f, {0, 0, 1}, 0.5f, false}};
}
std::vector<Quadric> degenerate(const Quadric*) {
  Quadric zero, nan, inverted;
  zero.coef = {};
  nan.coef[4] = kNaN;
  inverted.lo = glm::vec3(1.0f);
  inverted.hi = glm::vec3(-1.0f);
  return {zero, nan, inverted};
}

// The scalar entry point's nearest hit: hit flag and t (0 where missed).
template <class Policy>
std::pair<bool, float> single(const Ray& r, const Disk& d) {
  const PlanarHit h = intersect_disk<Policy>(r, d);
  return {h.hit, h.t};
}
template <class Policy>
std::pair<bool, float> single(const Ray& r, const Plane& p) {
  const PlanarHit h = intersect_plane<Policy>(r, p);
  return {h.hit, h.t};
}
template <class Policy>
std::pair<bool, float> single(const Ray& r, const Cylinder& c) {
  const CylinderHit h = intersect_cylinder<Policy>(r, c);
  return {h.hit, h.t};
}
template <class Policy>
std::pair<bool, float> single(const Ray& r, const Ellipsoid& e) {
  const SphereHitPair h = intersect_ellipsoid<Policy>(r, e);
  return {h.hit[0] || h.hit[1], h.hit[0] ? h.t[0] : h.hit[1] ? h.t[1] : 0.0f};
}

template <class Policy>
std::pair<bool, float> single(const Ray& r, const Cone& c) {
  const ConeHit h = intersect_cone<Policy>(r, c);
  return {h.hit, h.t};
}
template <class Policy>
std::pair<bool, float> single(const Ray& r, const Quadric& q) {
  const SphereHitPair h = intersect_quadric<Policy>(r, q);
  return {h.hit[0] || h.hit[1], h.hit[0] ? h.t[0] : h.hit[1] ? h.t[1] : 0.0f};
}

template <class Policy, class P>
void expect_block_matches_single(const char* name, PrimitiveType type) {
  const std::uint32_t seed = kSeed + static_cast<std::uint32_t>(type);
  Rng g(seed);
  std::vector<P> prims;
  for (int i = 0; i < 70; ++i) prims.push_back(random_prim(g, static_cast<const P*>(nullptr)));
  // Degenerate primitives sit in the block as misses, between valid ones and across a word boundary.
  for (const P& d : degenerate(static_cast<const P*>(nullptr))) prims.insert(prims.begin() + 30, d);
  const ShapeBlock<P> block(prims);
  const ShapeBlockView view = block.view();
  ASSERT_EQ(view.count % kMaxWidth, 0u);
  std::vector<float, AlignedAllocator<float>> t(view.count);
  std::vector<std::uint32_t> words(view.count / 32 + 1);
  std::vector<Ray> rays;
  for (int i = 0; i < 300; ++i) {
    const glm::vec3 o = g.v(-6, 6), aim = g.v(-2, 2);
    rays.push_back(Ray{o, aim - o, i % 7 == 0 ? g.u(0, 4) : 0.0f, i % 5 == 0 ? g.u(1, 8) : kMaxFloat});
  }
  rays.push_back(Ray{{kNaN, 0, 0}, {1, 0, 0}, 0.0f, kMaxFloat});  // invalid: misses everything
  rays.push_back(Ray{{0, 0, -5}, {0, 0, 1}, 3.0f, 1.0f});          // tnear > tfar
  std::size_t hits = 0;
  for (Isa isa : kAllIsas) {
    if (!isa_supported(isa)) continue;
    const ShapeBlockFn fn = shape_block_function(name, type, isa);
    for (const Ray& ray : rays) {
      fn(ray, view, t.data(), words.data());
      for (std::size_t m = 0; m < view.count; ++m) {
        const bool bit = (words[m / 32] >> (m % 32)) & 1u;
        const auto [hit, want] = m < prims.size() ? single<Policy>(ray, prims[m]) : std::pair<bool, float>{false, 0.0f};
        hits += hit;
        if (bit == hit && std::memcmp(&t[m], &want, sizeof want) == 0) continue;
        FAIL() << name << " " << isa_name(isa) << " seed " << seed << " slot " << m << " " << io::describe(ray)
               << (m < prims.size() ? " " + io::describe(prims[m]) : std::string(" padding")) << ": block bit " << bit
               << " t " << std::hexfloat << t[m] << ", single hit " << hit << " t " << want;
      }
    }
  }
  EXPECT_GT(hits, 1000u) << name << " seed " << seed;
}

TEST(ShapeBlock, DisksMatchTheSingleRayKernelAtEveryIsa) {
  expect_block_matches_single<DiskFast, Disk>("disk.fast", PrimitiveType::kDisk);
  expect_block_matches_single<DiskStable, Disk>("disk.stable", PrimitiveType::kDisk);
}

TEST(ShapeBlock, PlanesMatchTheSingleRayKernelAtEveryIsa) {
  expect_block_matches_single<PlaneFast, Plane>("plane.fast", PrimitiveType::kPlane);
  expect_block_matches_single<PlaneStable, Plane>("plane.stable", PrimitiveType::kPlane);
}

TEST(ShapeBlock, CylindersMatchTheSingleRayKernelAtEveryIsa) {
  expect_block_matches_single<CylinderFast, Cylinder>("cylinder.fast", PrimitiveType::kCylinder);
  expect_block_matches_single<CylinderStable, Cylinder>("cylinder.stable", PrimitiveType::kCylinder);
}

TEST(ShapeBlock, EllipsoidsMatchTheSingleRayKernelAtEveryIsa) {
  expect_block_matches_single<EllipsoidFast, Ellipsoid>("ellipsoid.fast", PrimitiveType::kEllipsoid);
  expect_block_matches_single<EllipsoidStable, Ellipsoid>("ellipsoid.stable", PrimitiveType::kEllipsoid);
}

TEST(ShapeBlock, ConesMatchTheSingleRayKernelAtEveryIsa) {
  expect_block_matches_single<ConeFast, Cone>("cone.fast", PrimitiveType::kCone);
  expect_block_matches_single<ConeStable, Cone>("cone.stable", PrimitiveType::kCone);
}

TEST(ShapeBlock, QuadricsMatchTheSingleRayKernelAtEveryIsa) {
  expect_block_matches_single<QuadricFast, Quadric>("quadric.fast", PrimitiveType::kQuadric);
  expect_block_matches_single<QuadricStable, Quadric>("quadric.stable", PrimitiveType::kQuadric);
}

TEST(ShapeBlock, TheDispatcherRefusesOtherNamesAndTypes) {
  EXPECT_THROW(shape_block_function("disk.stable", PrimitiveType::kCylinder, Isa::kScalar), std::invalid_argument);
  EXPECT_THROW(shape_block_function("sphere.stable", PrimitiveType::kSphere, Isa::kScalar), std::invalid_argument);
  EXPECT_THROW(shape_block_function("disk", PrimitiveType::kDisk, Isa::kScalar), std::invalid_argument);
  EXPECT_NO_THROW(shape_block_function("plane.fast", PrimitiveType::kPlane, Isa::kScalar));
  EXPECT_THROW(shape_block_function("cone.stable", PrimitiveType::kCylinder, Isa::kScalar), std::invalid_argument);
  EXPECT_NO_THROW(shape_block_function("quadric.stable", PrimitiveType::kQuadric, Isa::kScalar));
}

}  // namespace
}  // namespace isect
