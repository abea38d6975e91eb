// Tests of the sphere distributions (isect/raygen_sphere.h): reproducibility from (seed, index)
// alone, shard independence, and the intent of each distribution judged exactly, by the exact
// reference (ref::sphere) and by rationals (GMP, from ref::exact). Seeds are fixed and printed
// with every failing case (hex floats).
#include "isect/raygen_sphere.h"

#include <gmpxx.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "isect/reference.h"

namespace isect {
namespace {

using gen::Dist;
using gen::kAllDists;
using gen::kRaysPerPrimitive;

constexpr std::uint64_t kSeed = 0x5f3e2d1c;
constexpr std::uint64_t kCases = 64 * 80;  // 80 spheres per distribution

struct Case {
  Sphere sphere;
  Ray ray;
};
Case make_case(Dist d, std::uint64_t seed, std::uint64_t i) {
  const Sphere s = gen::sphere_for(d, seed, i / kRaysPerPrimitive);
  return {s, gen::sphere_ray(d, seed, i, s)};
}

std::string hex(float f) {
  char b[40];
  std::snprintf(b, sizeof b, "%a", static_cast<double>(f));
  return b;
}
std::string hex(const glm::vec3& v) { return "(" + hex(v.x) + "," + hex(v.y) + "," + hex(v.z) + ")"; }
std::string describe(const Case& c) {
  return "sphere " + hex(c.sphere.center) + " r " + hex(c.sphere.radius) + " ray org " + hex(c.ray.org) + " dir " +
         hex(c.ray.dir) + " [" + hex(c.ray.tnear) + "," + hex(c.ray.tfar) + "]";
}
std::string where(Dist d, std::uint64_t seed, std::uint64_t i) {
  return std::string(gen::dist_name(d)) + " seed " + std::to_string(seed) + " index " + std::to_string(i);
}

template <class T>
bool same_bits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

/// |o − c|² − r², exactly: < 0 inside, 0 on the surface.
int origin_side(const Case& c) {
  mpq_class sum = -ref::exact(c.sphere.radius) * ref::exact(c.sphere.radius);
  for (int a = 0; a < 3; ++a) {
    const mpq_class f = ref::exact(c.ray.org[a]) - ref::exact(c.sphere.center[a]);
    sum += f * f;
  }
  return sgn(sum);
}

bool zero_dir(const Ray& r) {
  return canonical_dir(r.dir.x) == 0.0f && canonical_dir(r.dir.y) == 0.0f && canonical_dir(r.dir.z) == 0.0f;
}

bool unbounded(const Ray& r) { return r.tnear == 0.0f && r.tfar == kMaxFloat; }

// ---------------------------------------------------------------------------------------------
// Reproducibility

TEST(SphereRaygenReproducible, SameSeedAndIndexGiveIdenticalBitsInAnyOrder) {
  const std::uint64_t indices[] = {0, 1, 63, 64, 65, 1000, 123456789, std::uint64_t{1} << 40};
  for (Dist d : kAllDists) {
    std::vector<Case> first;
    for (std::uint64_t i : indices) first.push_back(make_case(d, kSeed, i));
    for (int k = static_cast<int>(std::size(indices)) - 1; k >= 0; --k) {
      (void)gen::sphere_ray(Dist::kUniform, kSeed + 1, indices[k] + 7, Sphere{});
      (void)gen::sphere_for(Dist::kGrazing, kSeed + 3, indices[k] + 1);
      SCOPED_TRACE(where(d, kSeed, indices[k]));
      const Case c = make_case(d, kSeed, indices[k]);
      EXPECT_TRUE(same_bits(c.sphere, first[k].sphere)) << describe(c);
      EXPECT_TRUE(same_bits(c.ray, first[k].ray)) << describe(c) << " vs " << describe(first[k]);
    }
  }
}

TEST(SphereRaygenReproducible, ShardsAreIndependent) {
  // Cases 1000 … 1199 made as one shard equal the same indices inside a full run, and differ
  // between seeds and between distributions.
  for (Dist d : kAllDists) {
    std::vector<Case> full;
    for (std::uint64_t i = 0; i < 1200; ++i) full.push_back(make_case(d, kSeed, i));
    int same_other_seed = 0;
    for (std::uint64_t i = 1000; i < 1200; ++i) {
      const Case c = make_case(d, kSeed, i);
      ASSERT_TRUE(same_bits(c.ray, full[i].ray)) << where(d, kSeed, i);
      ASSERT_TRUE(same_bits(c.sphere, full[i].sphere)) << where(d, kSeed, i);
      same_other_seed += same_bits(make_case(d, kSeed + 1, i).ray, c.ray);
    }
    EXPECT_LT(same_other_seed, 5) << gen::dist_name(d);
  }
  int same_dist = 0;
  for (std::uint64_t i = 0; i < 200; ++i)
    same_dist += same_bits(make_case(Dist::kUniform, kSeed, i).ray, make_case(Dist::kTargeted, kSeed, i).ray);
  EXPECT_LT(same_dist, 5);
}

std::uint64_t fingerprint() {
  std::uint64_t h = 0xcbf29ce484222325ull;  // FNV-1a over the bytes of 256 cases per distribution
  for (Dist d : kAllDists)
    for (std::uint64_t i = 0; i < 256; ++i) {
      const Case c = make_case(d, 42, i * 37);
      unsigned char bytes[sizeof(Sphere) + sizeof(Ray)];
      std::memcpy(bytes, &c.sphere, sizeof(Sphere));
      std::memcpy(bytes + sizeof(Sphere), &c.ray, sizeof(Ray));
      for (unsigned char b : bytes) h = (h ^ b) * 0x100000001b3ull;
    }
  return h;
}

TEST(SphereRaygenReproducible, FrozenFingerprint) {
  // Any change to a draw changes this: the campaigns' cases are then new cases.
  const std::uint64_t h = fingerprint();
  std::printf("sphere raygen fingerprint: 0x%016llx\n", static_cast<unsigned long long>(h));
  EXPECT_EQ(h, 0x8bfe7e368fea5615ull);  // the same at -O0, -O2 and -O3 -march=native
}

// ---------------------------------------------------------------------------------------------
// Distributions

struct Stats {
  int n = 0, valid = 0, hits = 0, tangent = 0, bounded = 0;
};

Stats stats(Dist d) {
  Stats s;
  for (std::uint64_t i = 0; i < kCases; ++i) {
    const Case c = make_case(d, kSeed, i);
    const ref::ExactSphereHit h = ref::sphere(c.ray, c.sphere);
    ++s.n;
    s.valid += h.status != kInvalid;
    s.hits += h.status == kHit;
    s.tangent += h.tangent;
    s.bounded += !unbounded(c.ray) && is_valid(c.ray);
  }
  std::printf("%-10s hits %5.1f %%  tangent %5.1f %%  bounded %4.1f %%\n", std::string(gen::dist_name(d)).c_str(),
              100.0 * s.hits / s.n, 100.0 * s.tangent / s.n, 100.0 * s.bounded / s.n);
  return s;
}

TEST(SphereRaygenDistributions, HitRatesAndBoundedRays) {
  for (Dist d : kAllDists) {
    const Stats s = stats(d);
    if (d == Dist::kInvalid) {
      EXPECT_EQ(s.valid, 0);
      continue;
    }
    EXPECT_EQ(s.valid, s.n) << gen::dist_name(d);
    // One ray in eight ends near a root.
    EXPECT_GT(s.bounded, s.n / 16) << gen::dist_name(d);
    EXPECT_LT(s.bounded, s.n / 5) << gen::dist_name(d);
    if (d == Dist::kTargeted || d == Dist::kFar || d == Dist::kScale) {
      EXPECT_GT(s.hits, s.n * 35 / 100) << gen::dist_name(d);
      EXPECT_LT(s.hits, s.n * 70 / 100) << gen::dist_name(d);
    }
    if (d == Dist::kUniform) EXPECT_LT(s.hits, s.n / 2);
  }
}

TEST(SphereRaygenDistributions, GrazingRaysAreTangentOrWithinUlpsOfIt) {
  int exact_tangent = 0, inside = 0, outside = 0;
  for (std::uint64_t i = 0; i < kCases; ++i) {
    const Case c = make_case(Dist::kGrazing, kSeed, i);
    const ref::ExactSphereHit h = ref::sphere(c.ray, c.sphere);
    SCOPED_TRACE(where(Dist::kGrazing, kSeed, i) + ": " + describe(c));
    ASSERT_FALSE(is_degenerate(c.sphere));
    // gap = 1 − h²/r² ≈ 2(r − h)/r: the line passes within 2^-11 radii of tangency.
    ASSERT_LE(std::fabs(h.gap), 0x1p-10);
    exact_tangent += h.tangent;
    inside += h.gap > 0;
    outside += h.gap < 0;
  }
  std::printf("grazing: %d exactly tangent, %d just through, %d just past\n", exact_tangent, inside, outside);
  EXPECT_GT(exact_tangent, static_cast<int>(kCases) / 5);
  EXPECT_GT(inside, static_cast<int>(kCases) / 10);
  EXPECT_GT(outside, static_cast<int>(kCases) / 10);
}

TEST(SphereRaygenDistributions, AxisRaysHaveSignedZeroComponents) {
  int tangent = 0, pos_zero = 0, neg_zero = 0, two_zero = 0;
  for (std::uint64_t i = 0; i < kCases; ++i) {
    const Case c = make_case(Dist::kAxis, kSeed, i);
    int zeros = 0;
    for (int a = 0; a < 3; ++a) {
      if (c.ray.dir[a] != 0.0f) continue;
      ++zeros;
      (std::signbit(c.ray.dir[a]) ? neg_zero : pos_zero) += 1;
    }
    ASSERT_GE(zeros, 1) << where(Dist::kAxis, kSeed, i) << ": " << describe(c);
    ASSERT_LE(zeros, 2) << where(Dist::kAxis, kSeed, i) << ": " << describe(c);
    two_zero += zeros == 2;
    tangent += ref::sphere(c.ray, c.sphere).tangent;
  }
  EXPECT_GT(pos_zero, static_cast<int>(kCases) / 4);
  EXPECT_GT(neg_zero, static_cast<int>(kCases) / 4);
  EXPECT_GT(two_zero, static_cast<int>(kCases) / 4);
  EXPECT_GT(tangent, static_cast<int>(kCases) / 5);  // through c ± r·e_a in the tangent plane or line
}

TEST(SphereRaygenDistributions, FarOriginsAreThousandsToMillionsOfRadiiAway) {
  for (std::uint64_t i = 0; i < kCases; ++i) {
    const Case c = make_case(Dist::kFar, kSeed, i);
    double dist2 = 0;
    for (int a = 0; a < 3; ++a) {
      const double f = static_cast<double>(c.ray.org[a]) - c.sphere.center[a];
      dist2 += f * f;
    }
    const double ratio = std::sqrt(dist2) / c.sphere.radius;
    ASSERT_GE(ratio, 0x1p10 * 0.999) << where(Dist::kFar, kSeed, i) << ": " << describe(c);
    ASSERT_LE(ratio, 0x1p25) << where(Dist::kFar, kSeed, i) << ": " << describe(c);
  }
}

TEST(SphereRaygenDistributions, ScaleSpansRadiiAndOffsets) {
  float rmin = kMaxFloat, rmax = 0;
  int far_from_world_origin = 0, mid_radii = 0;
  for (std::uint64_t i = 0; i < kCases; i += kRaysPerPrimitive) {
    const Sphere s = gen::sphere_for(Dist::kScale, kSeed, i / kRaysPerPrimitive);
    ASSERT_FALSE(is_degenerate(s)) << i;
    rmin = std::min(rmin, s.radius);
    rmax = std::max(rmax, s.radius);
    const float off = std::max({std::fabs(s.center.x), std::fabs(s.center.y), std::fabs(s.center.z)});
    far_from_world_origin += off > 0x1p16f * s.radius;
    mid_radii += s.radius >= 0x1p-20f && s.radius <= 0x1p21f;
  }
  EXPECT_LT(rmin, 0x1p-60f);
  EXPECT_GT(rmax, 0x1p60f);
  EXPECT_GT(far_from_world_origin, 10);
  EXPECT_GT(mid_radii, 30);
}

TEST(SphereRaygenDistributions, InsideOriginsAreInsideOrOnTheSurface) {
  int in = 0, on = 0, out = 0;
  for (std::uint64_t i = 0; i < kCases; ++i) {
    const Case c = make_case(Dist::kInside, kSeed, i);
    const int side = origin_side(c);
    in += side < 0;
    on += side == 0;
    out += side > 0;
    if (side < 0 && unbounded(c.ray)) {
      // From inside, a ray always leaves through the far root.
      const ref::ExactSphereHit h = ref::sphere(c.ray, c.sphere);
      ASSERT_EQ(h.status, kHit) << where(Dist::kInside, kSeed, i) << ": " << describe(c);
      ASSERT_EQ(h.sub, 1) << where(Dist::kInside, kSeed, i) << ": " << describe(c);
    }
  }
  std::printf("inside: %d inside, %d exactly on the surface, %d just outside (rounded surface points)\n", in, on, out);
  EXPECT_GT(on, static_cast<int>(kCases) / 16);
  EXPECT_GT(in, static_cast<int>(kCases) * 6 / 10);
  EXPECT_LT(out, static_cast<int>(kCases) / 8);
}

TEST(SphereRaygenDistributions, DegenerateCasesMiss) {
  int bad_sphere = 0, zero_direction = 0, subnormal_direction = 0, ordinary = 0;
  for (std::uint64_t i = 0; i < kCases; ++i) {
    const Case c = make_case(Dist::kDegenerate, kSeed, i);
    const ref::ExactSphereHit h = ref::sphere(c.ray, c.sphere);
    bool sub = false;
    for (int a = 0; a < 3; ++a) sub |= c.ray.dir[a] != 0.0f && std::fabs(c.ray.dir[a]) < kMinNormal;
    if (is_degenerate(c.sphere)) {
      ++bad_sphere;
      ASSERT_EQ(h.status, kMiss) << where(Dist::kDegenerate, kSeed, i) << ": " << describe(c);
    } else if (zero_dir(c.ray)) {
      ++zero_direction;
      ASSERT_EQ(h.status, kMiss) << where(Dist::kDegenerate, kSeed, i) << ": " << describe(c);
    } else {
      ++ordinary;
    }
    subnormal_direction += sub;
  }
  EXPECT_GT(bad_sphere, static_cast<int>(kCases) / 3);
  EXPECT_GT(zero_direction, static_cast<int>(kCases) / 20);
  EXPECT_GT(subnormal_direction, static_cast<int>(kCases) / 8);
  EXPECT_GT(ordinary, 0);
}

}  // namespace
}  // namespace isect
