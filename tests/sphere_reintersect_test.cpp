// Reintersection on spheres: rays that leave a sphere at a hit point, from the origin
// sphere_offset_origin<Policy>() gives (isect/quadric/sphere_offset.h), must not find the point they
// leave again ("self-hits") — for every sphere variant, outwards (no hit at all: a sphere is convex)
// and inwards (the first hit is the far side, not the start), from entering and exiting hits, at
// grazing angles too, for radii 2^-60 … 2^60 and centres up to 2^20 radii from the coordinate
// origin, and through the registry at every ISA. The recommended offset is asserted; fractions of
// it (down to none) are printed, to show how much margin the constants have.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "isect/dispatch.h"
#include "isect/io/describe.h"
#include "isect/quadric.h"
#include "isect/quadric/sphere_offset.h"
#include "leaving_dir.h"

namespace isect {
namespace {

using io::describe;
using test::ddot;
using test::leaving_dir;
using test::unit_vector;

constexpr std::uint64_t kSeed = 0x5be7e0ff;

// Fractions of the recommended offset; index 0 (the recommendation) is asserted, 0 means the
// origin is the projected hit point rounded to float.
constexpr double kFractions[] = {1.0, 1.0 / 4, 1.0 / 16, 1.0 / 64, 1.0 / 1024, 0.0};
constexpr int kLevels = static_cast<int>(std::size(kFractions));

SphereOriginOffset scaled(SphereOriginOffset c, double f) { return {c.radius * f, c.magnitude * f}; }

struct Tally {
  std::uint64_t rays[2] = {0, 0};  // [0] outwards, [1] inwards
  std::uint64_t self[kLevels][2] = {};
  std::uint64_t far_missed = 0;    // inwards at the recommended offset: the far side not found
  std::uint64_t incoming = 0, incoming_hits = 0;
  std::string first;               // the first failure at the recommended offset

  std::string rates() const {
    std::string out;
    for (int l = 0; l < kLevels; ++l) {
      char b[96];
      const double r0 = rays[0] ? double(self[l][0]) / double(rays[0]) : 0.0;
      const double r1 = rays[1] ? double(self[l][1]) / double(rays[1]) : 0.0;
      std::snprintf(b, sizeof b, "  x%-9g out %.2e in %.2e\n", kFractions[l], r0, r1);
      out += b;
    }
    return out;
  }
};

/// A sphere of radius about 2^e at distance offset·radius from the coordinate origin.
Sphere random_sphere(std::mt19937_64& rng, int e, double offset) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double r = std::ldexp(1.0 + unit(rng), e);
  return Sphere{glm::vec3(offset * r * unit_vector(rng)), static_cast<float>(r)};
}

/// Whether the secondary ray `next` (unit direction, leaving at cosine `cosine` to the outward
/// normal, sign = side) is a self-hit for policy P: outwards any hit, inwards a first hit nearer
/// than half the chord 2r·|cosine|.
template <class P>
bool self_hit(const Sphere& s, const Ray& next, double cosine, bool& far_found) {
  const SphereHitPair h = intersect_sphere<P>(next, s);
  far_found = h.hit[0] || h.hit[1];
  if (cosine >= 0.0) return far_found;
  const float first = h.hit[0] ? h.t[0] : h.t[1];
  return far_found && static_cast<double>(first) < static_cast<double>(s.radius) * -cosine;
}

/// Leaving rays from the hits of policy P on sphere s: `incoming` rays aimed inside 0.9 radii of
/// the centre from 4 radii away; at each hit (entering and exiting root) one ray outwards and one
/// inwards with the cosine drawn by kind (leaving_dir), at every offset level. Cosines below 2^-10
/// are skipped (the far side is then within a few δ of the start; see sphere_offset.h).
template <class P>
void leave(std::mt19937_64& rng, const Sphere& s, int incoming, Tally& tally, std::vector<Ray>* recommended) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const glm::dvec3 c(s.center);
  const double r = s.radius;
  for (int k = 0; k < incoming; ++k) {
    const glm::dvec3 o = c + 4.0 * r * unit_vector(rng);
    const glm::dvec3 aim = c + 0.9 * r * glm::dvec3(u(rng), u(rng), u(rng)) / std::sqrt(3.0);
    const Ray in{glm::vec3(o), glm::vec3(glm::normalize(aim - o)), 0.0f, kMaxFloat};
    ++tally.incoming;
    const SphereHitPair h = intersect_sphere<P>(in, s);
    if (!h.hit[0] && !h.hit[1]) continue;
    ++tally.incoming_hits;
    for (int root = 0; root < 2; ++root) {
      if (!h.hit[root]) continue;
      const glm::dvec3 p = glm::dvec3(in.org) + static_cast<double>(h.t[root]) * glm::dvec3(in.dir);
      const glm::dvec3 n = glm::normalize(p - c);
      for (int side = 0; side < 2; ++side) {
        glm::vec3 dir;
        if (!leaving_dir(rng, n, side == 0 ? 1 : -1, static_cast<int>(rng() % 3), dir)) continue;
        const glm::dvec3 dd = glm::normalize(glm::dvec3(dir));
        const double cosine = ddot(dd, n);
        if (std::fabs(cosine) < 0x1p-10) continue;
        ++tally.rays[side];
        for (int l = 0; l < kLevels; ++l) {
          const glm::vec3 org = sphere_offset_origin(s, in, h.t[root], dir, scaled(kRecommendedSphereOffset<P>, kFractions[l]));
          const Ray next{org, dir, 0.0f, kMaxFloat};
          bool far_found = false;
          const bool self = self_hit<P>(s, next, cosine, far_found);
          if (self) ++tally.self[l][side];
          if (l != 0) continue;
          if (recommended) recommended->push_back(next);
          const bool missed = side == 1 && !far_found;
          if (missed) ++tally.far_missed;
          if ((self || missed) && tally.first.empty())
            tally.first = std::string(self ? "self-hit" : "far side missed") + " from " + describe(in) + " root " +
                          std::to_string(root) + " on " + describe(s) + ": " + describe(next);
        }
      }
    }
  }
}

template <class P>
void check_policy(const char* name, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Tally all;
  constexpr int kExponents[] = {-60, -30, -8, 0, 8, 30, 60};
  constexpr double kOffsets[] = {0.0, 2.0, 0x1p10, 0x1p20};
  for (int e : kExponents)
    for (double off : kOffsets)
      for (int sphere = 0; sphere < 4; ++sphere) {
        const Sphere s = random_sphere(rng, e, off);
        Tally t;
        leave<P>(rng, s, 150, t, nullptr);
        all.incoming += t.incoming;
        all.incoming_hits += t.incoming_hits;
        all.far_missed += t.far_missed;
        for (int side = 0; side < 2; ++side) {
          all.rays[side] += t.rays[side];
          for (int l = 0; l < kLevels; ++l) all.self[l][side] += t.self[l][side];
        }
        if (all.first.empty()) all.first = t.first;
      }
  std::printf("%s: %llu incoming, %llu hit, %llu out / %llu in leaving rays; self-hit rate by offset fraction:\n%s",
              name, static_cast<unsigned long long>(all.incoming), static_cast<unsigned long long>(all.incoming_hits),
              static_cast<unsigned long long>(all.rays[0]), static_cast<unsigned long long>(all.rays[1]),
              all.rates().c_str());
  EXPECT_EQ(all.incoming_hits, all.incoming) << name << " seed " << seed << ": aimed rays must hit";
  EXPECT_GT(all.rays[0], 10000u) << name;
  EXPECT_GT(all.rays[1], 10000u) << name;
  EXPECT_EQ(all.self[0][0], 0u) << name << " seed " << seed << ": " << all.first;
  EXPECT_EQ(all.self[0][1], 0u) << name << " seed " << seed << ": " << all.first;
  EXPECT_EQ(all.far_missed, 0u) << name << " seed " << seed << ": " << all.first;
}

TEST(SphereReintersect, NaiveRecommendedOffsetHasNoSelfHits) { check_policy<SphereNaive>("sphere.naive", kSeed); }
TEST(SphereReintersect, StableRecommendedOffsetHasNoSelfHits) { check_policy<SphereStable>("sphere.stable", kSeed + 1); }
TEST(SphereReintersect, DoubleRecommendedOffsetHasNoSelfHits) { check_policy<SphereDouble>("sphere.double", kSeed + 2); }

// The secondary rays at the recommended offset traced through the registry at every supported
// ISA give the scalar entry point's closest hit, bit for bit.
template <class P>
void registry_matches(const char* name, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const Sphere s = random_sphere(rng, 3, 0x1p10);
  std::vector<Ray> next;
  Tally t;
  leave<P>(rng, s, 400, t, &next);
  ASSERT_GT(next.size(), 1000u) << name;
  RayBatch rays(next.size());
  for (std::size_t i = 0; i < next.size(); ++i) rays.set(i, next[i]);
  Scene scene;
  scene.add(s);
  const Variant* v = find_variant(name);
  ASSERT_NE(v, nullptr) << name;
  for (Isa isa : kAllIsas) {
    if (!isa_supported(isa) || v->trace[static_cast<int>(isa)] == nullptr) continue;
    TraceResult out;
    v->trace[static_cast<int>(isa)](scene, rays, TraceRequest{Query::kClosest, kFieldT}, out);
    for (std::size_t i = 0; i < next.size(); ++i) {
      const SphereHitPair h = intersect_sphere<P>(next[i], s);
      const bool hit = h.hit[0] || h.hit[1];
      ASSERT_EQ(out.hits.status[i] == kHit, hit) << name << " " << isa_name(isa) << " seed " << seed << ": " << describe(next[i]);
      if (hit) ASSERT_EQ(out.hits.t[i], h.hit[0] ? h.t[0] : h.t[1]) << name << " " << isa_name(isa) << " seed " << seed;
    }
  }
}

TEST(SphereReintersect, RegistryMatchesScalarAtEveryIsa) {
  registry_matches<SphereNaive>("sphere.naive", kSeed + 3);
  registry_matches<SphereStable>("sphere.stable", kSeed + 4);
  registry_matches<SphereDouble>("sphere.double", kSeed + 5);
}

// Frozen, exact: an offset of zero leaves the origin on the surface, where an outward ray is hit
// at t = 0 (the closed segment starts on the sphere) — the case the offset exists for.
TEST(SphereReintersect, OriginOnTheSurfaceIsHitAtZero) {
  const Sphere s{{0.0f, 0.0f, 0.0f}, 1.0f};
  const Ray in{{-4.0f, 0.0f, 0.0f}, {1.0f, 0.0f, 0.0f}, 0.0f, kMaxFloat};
  const SphereHitPair h = intersect_sphere<SphereStable>(in, s);
  ASSERT_TRUE(h.hit[0]);
  ASSERT_EQ(h.t[0], 3.0f);
  const glm::vec3 out_dir{-1.0f, 0x1p-3f, 0.0f};
  const glm::vec3 bare = sphere_offset_origin(s, in, h.t[0], out_dir, SphereOriginOffset{});
  EXPECT_EQ(bare, glm::vec3(-1.0f, 0.0f, 0.0f));
  const SphereHitPair on = intersect_sphere<SphereStable>(Ray{bare, out_dir, 0.0f, kMaxFloat}, s);
  EXPECT_TRUE(on.hit[1] && on.t[1] == 0.0f) << "the exiting root is the start";
  const glm::vec3 moved = sphere_offset_origin<SphereStable>(s, in, h.t[0], out_dir);
  EXPECT_LT(moved.x, -1.0f);
  EXPECT_EQ(moved.y, 0.0f);
  const SphereHitPair again = intersect_sphere<SphereStable>(Ray{moved, out_dir, 0.0f, kMaxFloat}, s);
  EXPECT_FALSE(again.hit[0] || again.hit[1]);
}

}  // namespace
}  // namespace isect
