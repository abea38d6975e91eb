// Tests of the ray distributions (isect/raygen.h): reproducibility from (seed, index) alone, and
// the defining property of each distribution, judged with the exact reference where it is a
// geometric property. Seeds are fixed and printed with the failing case (hex floats).
#include "isect/raygen.h"

#include <gtest/gtest.h>

#include "isect/io/describe.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "isect/reference.h"

namespace isect {
namespace {

using io::describe;

using gen::Dist;
using gen::kAllDists;
using gen::kRaysPerPrimitive;

constexpr std::uint64_t kSeed = 0x1234abcd;

std::string where(Dist d, std::uint64_t seed, std::uint64_t i) {
  return std::string(gen::dist_name(d)) + " seed " + std::to_string(seed) + " index " + std::to_string(i);
}

template <class T>
bool same_bits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

/// One box-family case: the primitive of ray i and ray i.
struct BoxCase {
  Box box;
  Ray ray;
};
BoxCase box_case(Dist d, std::uint64_t seed, std::uint64_t i) {
  const Box b = gen::box_for(d, seed, i / kRaysPerPrimitive);
  return {b, gen::box_ray(d, seed, i, b)};
}

/// The segment holding only the ray's origin: hits a solid exactly when the origin is in it.
Ray point_at_origin(Ray r) {
  r.tnear = 0.0f;
  r.tfar = 0.0f;
  return r;
}

constexpr std::uint64_t kCases = 64 * 100;  // 100 primitives per distribution

TEST(RaygenNames, RoundTripAndRejectUnknown) {
  for (Dist d : kAllDists) {
    EXPECT_EQ(gen::parse_dist(gen::dist_name(d)), d);
    for (Dist e : kAllDists)
      if (e != d) {
        EXPECT_NE(gen::dist_name(d), gen::dist_name(e));
      }
  }
  EXPECT_FALSE(gen::parse_dist("Uniform").has_value());
  EXPECT_FALSE(gen::parse_dist("").has_value());
  EXPECT_EQ(gen::parse_dist("grazing"), Dist::kGrazing);
}

TEST(RaygenReproducible, SameSeedAndIndexGiveIdenticalBitsInAnyOrder) {
  // Generate forward, then backward and interleaved with other draws: no hidden state may leak.
  const std::uint64_t indices[] = {0, 1, 63, 64, 65, 1000, 123456789, std::uint64_t{1} << 40};
  for (Dist d : kAllDists) {
    std::vector<BoxCase> first;
    std::vector<Obb> obbs;
    std::vector<Ray> obb_rays, grid_rays;
    std::vector<Grid> grids;
    for (std::uint64_t i : indices) {
      first.push_back(box_case(d, kSeed, i));
      obbs.push_back(gen::obb_for(d, kSeed, i / kRaysPerPrimitive));
      obb_rays.push_back(gen::obb_ray(d, kSeed, i, obbs.back()));
      grids.push_back(gen::grid_for(d, kSeed, i / kRaysPerPrimitive));
      grid_rays.push_back(gen::grid_ray(d, kSeed, i, grids.back()));
    }
    for (int k = static_cast<int>(std::size(indices)) - 1; k >= 0; --k) {
      const std::uint64_t i = indices[k];
      (void)gen::box_ray(Dist::kUniform, kSeed + 1, i + 7, Box{});
      const BoxCase again = box_case(d, kSeed, i);
      SCOPED_TRACE(where(d, kSeed, i));
      EXPECT_TRUE(same_bits(again.box, first[k].box));
      EXPECT_TRUE(same_bits(again.ray, first[k].ray)) << describe(again.ray) << " vs " << describe(first[k].ray);
      const Obb o = gen::obb_for(d, kSeed, i / kRaysPerPrimitive);
      EXPECT_TRUE(same_bits(o, obbs[k]));
      EXPECT_TRUE(same_bits(gen::obb_ray(d, kSeed, i, o), obb_rays[k]));
      const Grid g = gen::grid_for(d, kSeed, i / kRaysPerPrimitive);
      EXPECT_TRUE(same_bits(g, grids[k]));
      EXPECT_TRUE(same_bits(gen::grid_ray(d, kSeed, i, g), grid_rays[k]));
    }
  }
  const auto long_list = gen::random_boxes(kSeed, 200);
  const auto short_list = gen::random_boxes(kSeed, 50);
  ASSERT_EQ(long_list.size(), 200u);
  for (std::size_t i = 0; i < short_list.size(); ++i) EXPECT_TRUE(same_bits(long_list[i], short_list[i])) << i;
}

TEST(RaygenReproducible, DifferentSeedsAndIndicesDiffer) {
  for (Dist d : kAllDists) {
    int same_box = 0, same_ray = 0, same_neighbour = 0;
    for (std::uint64_t i = 0; i < 64 * 20; i += 7) {
      const BoxCase a = box_case(d, 1, i), b = box_case(d, 2, i);
      same_box += same_bits(a.box, b.box);
      same_ray += same_bits(a.ray, gen::box_ray(d, 2, i, a.box));
      same_neighbour += same_bits(a.ray, gen::box_ray(d, 1, i + 1, a.box));
    }
    SCOPED_TRACE(gen::dist_name(d));
    EXPECT_LE(same_box, 2);
    EXPECT_LE(same_ray, 2);
    EXPECT_LE(same_neighbour, 2);
  }
  const auto s1 = gen::random_boxes(1, 10), s2 = gen::random_boxes(2, 10);
  int same_scene_boxes = 0;
  for (int i = 0; i < 10; ++i) same_scene_boxes += same_bits(s1[i], s2[i]);
  EXPECT_LE(same_scene_boxes, 1);
  EXPECT_NE(gen::hash(1, 0, 0), gen::hash(2, 0, 0));
  EXPECT_NE(gen::hash(1, 0, 0), gen::hash(1, 1, 0));
  EXPECT_NE(gen::hash(1, 0, 0), gen::hash(1, 0, 1));
}

TEST(RaygenAxis, DirectionsHaveExactSignedZerosAndOriginsOnFacePlanes) {
  int pos_zero = 0, neg_zero = 0, on_plane = 0;
  for (std::uint64_t i = 0; i < kCases; ++i) {
    const BoxCase c = box_case(Dist::kAxis, kSeed, i);
    SCOPED_TRACE(where(Dist::kAxis, kSeed, i) + ": " + describe(c.ray) + " " + describe(c.box));
    bool has_zero = false, plane = false;
    for (int a = 0; a < 3; ++a) {
      const float d = c.ray.dir[a];
      if (d == 0.0f) {
        has_zero = true;
        (std::signbit(d) ? neg_zero : pos_zero)++;
      }
      plane |= c.ray.org[a] == c.box.lo[a] || c.ray.org[a] == c.box.hi[a];
    }
    ASSERT_TRUE(has_zero);
    ASSERT_TRUE(is_valid(c.ray));
    on_plane += plane;
  }
  EXPECT_GT(pos_zero, static_cast<int>(kCases) / 5);
  EXPECT_GT(neg_zero, static_cast<int>(kCases) / 5);
  EXPECT_GT(on_plane, static_cast<int>(kCases) / 5);
}

double hit_fraction(Dist d, bool obb) {
  int hits = 0;
  for (std::uint64_t i = 0; i < kCases; ++i) {
    if (obb) {
      const Obb o = gen::obb_for(d, kSeed, i / kRaysPerPrimitive);
      hits += ref::obb(gen::obb_ray(d, kSeed, i, o), o).status == kHit;
    } else {
      const BoxCase c = box_case(d, kSeed, i);
      hits += ref::box(c.ray, c.box).status == kHit;
    }
  }
  return static_cast<double>(hits) / static_cast<double>(kCases);
}

TEST(RaygenTargeted, HitsAboutHalfTheTimeByTheExactReference) {
  const double box = hit_fraction(Dist::kTargeted, false), obb = hit_fraction(Dist::kTargeted, true);
  std::printf("targeted hit fraction: box %.3f obb %.3f (seed %llu)\n", box, obb,
              static_cast<unsigned long long>(kSeed));
  EXPECT_GT(box, 0.35);
  EXPECT_LT(box, 0.65);
  EXPECT_GT(obb, 0.35);
  EXPECT_LT(obb, 0.65);
}

TEST(RaygenUniform, MostRaysMiss) {
  const double box = hit_fraction(Dist::kUniform, false);
  std::printf("uniform hit fraction: box %.3f\n", box);
  EXPECT_LT(box, 0.5);
  EXPECT_GT(box, 0.0);
}

TEST(RaygenFar, OriginsAreFarAndAimed) {
  int hits = 0;
  for (std::uint64_t i = 0; i < kCases; ++i) {
    const BoxCase c = box_case(Dist::kFar, kSeed, i);
    SCOPED_TRACE(where(Dist::kFar, kSeed, i) + ": " + describe(c.ray) + " " + describe(c.box));
    double d2 = 0, size = 0;
    for (int a = 0; a < 3; ++a) {
      const double mid = 0.5 * (static_cast<double>(c.box.lo[a]) + c.box.hi[a]);
      d2 += (c.ray.org[a] - mid) * (c.ray.org[a] - mid);
      size = std::max(size, static_cast<double>(c.box.hi[a]) - c.box.lo[a]);
    }
    const double ratio = std::sqrt(d2) / size;
    ASSERT_GE(ratio, 0x1p10 * 0.99);
    ASSERT_LE(ratio, 0x1p24 * 1.01);
    hits += ref::box(c.ray, c.box).status == kHit;
  }
  EXPECT_GT(hits, static_cast<int>(kCases) / 4);
}

TEST(RaygenScale, SizesAndOffsetsSpanTheRange) {
  double min_size = 1e300, max_size = 0, min_off = 1e300, max_off = 0;
  int hits = 0;
  for (std::uint64_t i = 0; i < kCases; ++i) {
    const BoxCase c = box_case(Dist::kScale, kSeed, i);
    ASSERT_FALSE(is_degenerate(c.box)) << describe(c.box);
    ASSERT_TRUE(is_valid(c.ray)) << describe(c.ray);
    double size = 0, off = 0;
    for (int a = 0; a < 3; ++a) {
      size = std::max(size, static_cast<double>(c.box.hi[a]) - c.box.lo[a]);
      off = std::max(off, std::fabs(0.5 * (static_cast<double>(c.box.lo[a]) + c.box.hi[a])));
    }
    if (size > 0) min_size = std::min(min_size, size);
    max_size = std::max(max_size, size);
    min_off = std::min(min_off, off);
    max_off = std::max(max_off, off);
    hits += ref::box(c.ray, c.box).status == kHit;
  }
  EXPECT_LT(min_size, 1e-29);
  EXPECT_GT(max_size, 1e29);
  EXPECT_LT(min_off, 1e-29);
  EXPECT_GT(max_off, 1e29);
  EXPECT_GT(hits, static_cast<int>(kCases) / 5);
}

TEST(RaygenInside, OriginsAreInTheClosedBoxExactly) {
  int on_surface = 0;
  for (std::uint64_t i = 0; i < kCases; ++i) {
    const BoxCase c = box_case(Dist::kInside, kSeed, i);
    SCOPED_TRACE(where(Dist::kInside, kSeed, i) + ": " + describe(c.ray) + " " + describe(c.box));
    // Exactly: the origin is in the closed box iff the point segment {org} hits it.
    ASSERT_EQ(ref::box(point_at_origin(c.ray), c.box).status, kHit);
    bool surface = false;
    for (int a = 0; a < 3; ++a) surface |= c.ray.org[a] == c.box.lo[a] || c.ray.org[a] == c.box.hi[a];
    on_surface += surface;
  }
  EXPECT_GT(on_surface, static_cast<int>(kCases) / 4);
  EXPECT_LT(on_surface, static_cast<int>(kCases) * 3 / 4);
}

TEST(RaygenInside, ObbOriginsAreInsideExactly) {
  // With signed-permutation axes the generator's inside test is exact: every origin is inside.
  // Rotated OBBs are judged in double by the generator; allow a rare miss right at the surface.
  int rotated_inside = 0, rotated = 0;
  for (std::uint64_t i = 0; i < kCases; ++i) {
    const Obb o = gen::obb_for(Dist::kInside, kSeed, i / kRaysPerPrimitive);
    Obb p = o;
    p.axes = glm::mat3(glm::vec3(0, 1, 0), glm::vec3(0, 0, -1), glm::vec3(-1, 0, 0));
    const Ray rp = gen::obb_ray(Dist::kInside, kSeed, i, p);
    SCOPED_TRACE(where(Dist::kInside, kSeed, i) + ": " + describe(rp));
    ASSERT_EQ(ref::obb(point_at_origin(rp), p).status, kHit);
    const Ray ro = gen::obb_ray(Dist::kInside, kSeed, i, o);
    ++rotated;
    rotated_inside += ref::obb(point_at_origin(ro), o).status == kHit;
  }
  EXPECT_GE(rotated_inside, rotated * 999 / 1000);
}

TEST(RaygenInvalid, EveryRayIsInvalid) {
  for (std::uint64_t i = 0; i < kCases; ++i) {
    const BoxCase c = box_case(Dist::kInvalid, kSeed, i);
    SCOPED_TRACE(where(Dist::kInvalid, kSeed, i) + ": " + describe(c.ray));
    ASSERT_FALSE(is_valid(c.ray));
    ASSERT_EQ(ref::box(c.ray, c.box).status, kInvalid);
    const Obb o = gen::obb_for(Dist::kInvalid, kSeed, i / kRaysPerPrimitive);
    ASSERT_FALSE(is_valid(gen::obb_ray(Dist::kInvalid, kSeed, i, o)));
    const Grid g = gen::grid_for(Dist::kInvalid, kSeed, i / kRaysPerPrimitive);
    ASSERT_FALSE(is_valid(gen::grid_ray(Dist::kInvalid, kSeed, i, g)));
  }
}

TEST(RaygenValid, EveryOtherDistributionGivesValidRays) {
  for (Dist d : kAllDists) {
    if (d == Dist::kInvalid) continue;
    for (std::uint64_t i = 0; i < kCases; i += 3) {
      const BoxCase c = box_case(d, kSeed, i);
      SCOPED_TRACE(where(d, kSeed, i) + ": " + describe(c.ray));
      ASSERT_TRUE(is_valid(c.ray));
      const Obb o = gen::obb_for(d, kSeed, i / kRaysPerPrimitive);
      ASSERT_TRUE(is_valid(gen::obb_ray(d, kSeed, i, o)));
      const Grid g = gen::grid_for(d, kSeed, i / kRaysPerPrimitive);
      ASSERT_TRUE(is_valid(gen::grid_ray(d, kSeed, i, g)));
    }
  }
}

TEST(RaygenDegenerate, EveryCaseIsDegenerateSomehow) {
  int degenerate_boxes = 0, hit_flat = 0;
  for (std::uint64_t i = 0; i < kCases; ++i) {
    const BoxCase c = box_case(Dist::kDegenerate, kSeed, i);
    SCOPED_TRACE(where(Dist::kDegenerate, kSeed, i) + ": " + describe(c.ray) + " " + describe(c.box));
    bool flat_or_tiny = false, zero_dir = true, subnormal_dir = false;
    for (int a = 0; a < 3; ++a) {
      const float e = c.box.hi[a] - c.box.lo[a];
      flat_or_tiny |= e == 0.0f || std::fabs(c.box.hi[a]) < kMinNormal;
      zero_dir &= canonical_dir(c.ray.dir[a]) == 0.0f;
      subnormal_dir |= c.ray.dir[a] != 0.0f && std::fabs(c.ray.dir[a]) < kMinNormal;
    }
    const bool degenerate = is_degenerate(c.box);
    ASSERT_TRUE(degenerate || flat_or_tiny || zero_dir || subnormal_dir);
    degenerate_boxes += degenerate;
    hit_flat += !degenerate && flat_or_tiny && ref::box(c.ray, c.box).status == kHit;
  }
  EXPECT_GT(degenerate_boxes, static_cast<int>(kCases) / 10);
  EXPECT_GT(hit_flat, static_cast<int>(kCases) / 20);
}

TEST(RaygenGrazing, ManyRaysTouchOnlyAnEdgeOrVertex) {
  int touching = 0, in_plane = 0;
  for (std::uint64_t i = 0; i < kCases; ++i) {
    const BoxCase c = box_case(Dist::kGrazing, kSeed, i);
    const ref::ExactHit h = ref::box(c.ray, c.box);
    touching += h.status == kHit && h.touching;
    for (int a = 0; a < 3; ++a)
      if (c.ray.dir[a] == 0.0f && (c.ray.org[a] == c.box.lo[a] || c.ray.org[a] == c.box.hi[a])) {
        ++in_plane;
        break;
      }
  }
  std::printf("grazing: %d of %llu touch in one point, %d run in a face plane\n", touching,
              static_cast<unsigned long long>(kCases), in_plane);
  EXPECT_GT(touching, static_cast<int>(kCases) / 10);
  EXPECT_GT(in_plane, static_cast<int>(kCases) / 5);
}

TEST(RaygenEnds, EveryDistributionHasRaysEndingAtThePrimitive) {
  for (Dist d : kAllDists) {
    if (d == Dist::kInvalid) continue;
    int finite = 0, exactly_at = 0;
    for (std::uint64_t i = 0; i < kCases; ++i) {
      const BoxCase c = box_case(d, kSeed, i);
      if (c.ray.tfar == kMaxFloat) continue;
      ++finite;
      const ref::ExactHit h = ref::box(c.ray, c.box);
      exactly_at += h.status == kHit && (h.t_exit == c.ray.tfar || h.t == c.ray.tfar);
    }
    SCOPED_TRACE(gen::dist_name(d));
    EXPECT_GT(finite, static_cast<int>(kCases) / 20);
    EXPECT_LT(finite, static_cast<int>(kCases) / 4);
    if (d != Dist::kDegenerate && d != Dist::kUniform) {
      EXPECT_GT(exactly_at, 0);
    }
  }
}

TEST(RaygenObb, AxesAreOrthonormalToFloatPrecision) {
  for (Dist d : kAllDists) {
    if (d == Dist::kDegenerate) continue;
    for (std::uint64_t p = 0; p < 200; ++p) {
      const Obb o = gen::obb_for(d, kSeed, p);
      SCOPED_TRACE(where(d, kSeed, p));
      ASSERT_FALSE(is_degenerate(o));
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
          const double dot = static_cast<double>(o.axes[i].x) * o.axes[j].x +
                             static_cast<double>(o.axes[i].y) * o.axes[j].y +
                             static_cast<double>(o.axes[i].z) * o.axes[j].z;
          ASSERT_NEAR(dot, i == j ? 1.0 : 0.0, 4e-7);
        }
    }
  }
}

TEST(RaygenGrid, CellCountsAndRaysAlongBoundaries) {
  for (Dist d : kAllDists) {
    int in_boundary_plane = 0, walked = 0;
    for (std::uint64_t i = 0; i < kCases; i += 4) {
      const Grid g = gen::grid_for(d, kSeed, i / kRaysPerPrimitive);
      SCOPED_TRACE(where(d, kSeed, i));
      if (d == Dist::kDegenerate) continue;
      ASSERT_FALSE(is_degenerate(g));
      for (int a = 0; a < 3; ++a) {
        ASSERT_GE(g.cells[a], 1);
        ASSERT_LE(g.cells[a], 16);
      }
      const Ray r = gen::grid_ray(d, kSeed, i, g);
      for (int a = 0; a < 3; ++a) {
        if (r.dir[a] != 0.0f) continue;
        bool on = false;
        for (int k = 0; k <= g.cells[a]; ++k) on |= r.org[a] == grid_boundary(g, a, k);
        if (on) {
          ++in_boundary_plane;
          break;
        }
      }
      walked += !ref::grid_cells(r, g).empty();
    }
    if (d == Dist::kDegenerate || d == Dist::kInvalid) continue;
    SCOPED_TRACE(gen::dist_name(d));
    EXPECT_GT(in_boundary_plane, static_cast<int>(kCases / 4) / 8);
    EXPECT_GT(walked, 0);
  }
  int degenerate = 0;
  for (std::uint64_t p = 0; p < 300; ++p) degenerate += is_degenerate(gen::grid_for(Dist::kDegenerate, kSeed, p));
  EXPECT_GT(degenerate, 100);
}

TEST(RaygenScenes, BoxesOverlapAndShareFaces) {
  const auto boxes = gen::random_boxes(kSeed, 200);
  int shared = 0, overlapping = 0;
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    ASSERT_FALSE(is_degenerate(boxes[i])) << describe(boxes[i]);
    for (std::size_t j = 0; j < i; ++j) {
      const Box &a = boxes[i], &b = boxes[j];
      bool overlap_all = true;
      int touching_axes = 0;
      for (int k = 0; k < 3; ++k) {
        overlap_all &= a.lo[k] < b.hi[k] && b.lo[k] < a.hi[k];
        touching_axes += a.lo[k] == b.hi[k] || a.hi[k] == b.lo[k];
      }
      overlapping += overlap_all;
      if (touching_axes == 1) {
        bool others = true;
        for (int k = 0; k < 3; ++k)
          if (!(a.lo[k] == b.hi[k] || a.hi[k] == b.lo[k])) others &= a.lo[k] < b.hi[k] && b.lo[k] < a.hi[k];
        shared += others;
      }
    }
  }
  EXPECT_GT(shared, 20);
  EXPECT_GT(overlapping, 20);
}

}  // namespace
}  // namespace isect
