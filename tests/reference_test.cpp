// Tests of the exact reference (isect/reference.h): hand-built cases whose answers follow from the
// definitions by hand, and randomized properties with fixed seeds (seed and case printed as hex
// floats on failure). Known answers are derived in the comments, never copied from the code's output.
#include "isect/reference.h"

#include <gtest/gtest.h>

#include "isect/io/describe.h"

#include <algorithm>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>

namespace isect {
namespace {

using io::describe;

using ref::ExactCell;
using ref::ExactHit;


Ray make_ray(glm::vec3 o, glm::vec3 d, float tnear = 0.0f, float tfar = kMaxFloat) {
  Ray r;
  r.org = o;
  r.dir = d;
  r.tnear = tnear;
  r.tfar = tfar;
  return r;
}

const Box kUnit{{0, 0, 0}, {1, 1, 1}};

// ---------------------------------------------------------------------------------------------
// Box, hand-built

TEST(ReferenceBox, FrontFaceHitHasKnownFields) {
  // z enters at -1 + t = 0 → t = 1, leaves at t = 3; the entry point (0, 0, 0) is the face centre.
  const ExactHit h = ref::box(make_ray({0, 0, -1}, {0, 0, 1}), Box{{-1, -1, 0}, {1, 1, 2}});
  EXPECT_EQ(h.status, kHit);
  EXPECT_EQ(h.t, 1.0f);
  EXPECT_EQ(h.t_exit, 3.0f);
  EXPECT_FALSE(h.touching);
  EXPECT_EQ(h.entry_axis, 2);
  EXPECT_EQ(h.ng, glm::vec3(0, 0, -1));
  EXPECT_EQ(h.u, 0.5f);  // x: (0 - -1) / 2
  EXPECT_EQ(h.v, 0.5f);  // y
}

TEST(ReferenceBox, NegativeDirectionEntersHighFace) {
  // x = 3 - 2t enters hi = 1 at t = 1, leaves lo = 0 at t = 1.5; outward normal of the hi face is +x.
  const ExactHit h = ref::box(make_ray({3, 0.25f, 0.75f}, {-2, 0, 0}), kUnit);
  EXPECT_EQ(h.status, kHit);
  EXPECT_EQ(h.t, 1.0f);
  EXPECT_EQ(h.t_exit, 1.5f);
  EXPECT_EQ(h.entry_axis, 0);
  EXPECT_EQ(h.ng, glm::vec3(1, 0, 0));
  EXPECT_EQ(h.u, 0.25f);
  EXPECT_EQ(h.v, 0.75f);
}

TEST(ReferenceBox, TouchingEdgeIsHit) {
  // x = -1 + t ∈ [0, 1] for t ∈ [1, 2]; z = t ∈ [0, 1] for t ∈ [0, 1]: the closed sets meet at t = 1
  // only, the edge x = 0, z = 1. Ties between slabs go to the lowest axis (x entry is 1, z entry 0).
  const ExactHit h = ref::box(make_ray({-1, 0.5f, 0}, {1, 0, 1}), kUnit);
  EXPECT_EQ(h.status, kHit);
  EXPECT_TRUE(h.touching);
  EXPECT_EQ(h.t, 1.0f);
  EXPECT_EQ(h.t_exit, 1.0f);
  EXPECT_EQ(h.entry_axis, 0);
  EXPECT_EQ(h.ng, glm::vec3(-1, 0, 0));
  EXPECT_EQ(h.u, 0.5f);
  EXPECT_EQ(h.v, 1.0f);
}

TEST(ReferenceBox, TouchingCornerIsHit) {
  // Each of x, y runs through [0, 1] for t ∈ [1, 2], z for t ∈ [-1, 0] + 1 = [0, 1]: only t = 1.
  const ExactHit h = ref::box(make_ray({-1, -1, 0}, {1, 1, 1}), kUnit);
  EXPECT_EQ(h.status, kHit);
  EXPECT_TRUE(h.touching);
  EXPECT_EQ(h.t, 1.0f);
  EXPECT_EQ(h.entry_axis, 0);  // x and y tie at 1: lowest axis
  EXPECT_EQ(h.u, 0.0f);        // y = 0 at the corner
  EXPECT_EQ(h.v, 1.0f);        // z = 1
}

TEST(ReferenceBox, PassingOneUlpBesideEdgeMisses) {
  const float above = std::nextafter(1.0f, 2.0f);
  EXPECT_EQ(ref::box(make_ray({-1, above, 0}, {1, 0, 1}), kUnit).status, kMiss);
  // z = 2^-149 + t reaches 1 at 1 - 2^-149, just before x reaches 0 at t = 1.
  EXPECT_EQ(ref::box(make_ray({-1, 0.5f, 0x1p-149f}, {1, 0, 1}), kUnit).status, kMiss);
  // The other way the two intervals overlap in [1, 1 + 2^-149]: a hit.
  EXPECT_EQ(ref::box(make_ray({-1, 0.5f, -0x1p-149f}, {1, 0, 1}), kUnit).status, kHit);
}

TEST(ReferenceBox, GrazingAlongFaceIsHit) {
  // The ray runs inside the face plane x = 1 (closed box): it meets the face for z ∈ [0, 1].
  const ExactHit h = ref::box(make_ray({1, 0.5f, -4}, {0, 0, 2}), kUnit);
  EXPECT_EQ(h.status, kHit);
  EXPECT_FALSE(h.touching);
  EXPECT_EQ(h.t, 2.0f);
  EXPECT_EQ(h.t_exit, 2.5f);
  EXPECT_EQ(h.entry_axis, 2);
  EXPECT_EQ(h.ng, glm::vec3(0, 0, -1));
  EXPECT_EQ(h.u, 1.0f);  // x on the hi face
  EXPECT_EQ(h.v, 0.5f);
  EXPECT_EQ(ref::box(make_ray({std::nextafter(1.0f, 2.0f), 0.5f, -4}, {0, 0, 2}), kUnit).status, kMiss);
}

TEST(ReferenceBox, OriginOnFaceWithSignedZeroDirection) {
  // d.x = ±0 with o.x on the lo face: the x slab constrains nothing, both signs alike; a subnormal
  // component reads as a zero of its sign.
  for (float dx : {0.0f, -0.0f, 0x1p-140f, -0x1p-127f}) {
    SCOPED_TRACE(dx);
    const ExactHit h = ref::box(make_ray({0, 0.5f, -1}, {dx, 0, 1}), kUnit);
    EXPECT_EQ(h.status, kHit);
    EXPECT_EQ(h.t, 1.0f);
    EXPECT_EQ(h.t_exit, 2.0f);
    EXPECT_EQ(h.entry_axis, 2);
    EXPECT_EQ(h.u, 0.0f);
  }
  // 2^-126 is normal and moves the ray: with x = t·2^-126 the ray is inside the slab for all t ≥ 0.
  EXPECT_EQ(ref::box(make_ray({0, 0.5f, -1}, {-0x1p-126f, 0, 1}), kUnit).status, kMiss);
}

TEST(ReferenceBox, InsideStartReportsTnearAndNoFace) {
  const ExactHit h = ref::box(make_ray({0.5f, 0.5f, 0.5f}, {1, 0, 0}), kUnit);
  EXPECT_EQ(h.status, kHit);
  EXPECT_EQ(h.t, 0.0f);
  EXPECT_EQ(h.t_exit, 0.5f);
  EXPECT_EQ(h.entry_axis, -1);
  EXPECT_EQ(h.ng, glm::vec3(0));
  EXPECT_EQ(h.u, 0.0f);
  EXPECT_EQ(h.v, 0.0f);
  // tnear on the entry face itself counts as entering (t_enter ≥ tnear).
  const ExactHit f = ref::box(make_ray({-1, 0.5f, 0.5f}, {1, 0, 0}, 1.0f), kUnit);
  EXPECT_EQ(f.entry_axis, 0);
  EXPECT_EQ(f.t, 1.0f);
}

TEST(ReferenceBox, TnearEqualsTfar) {
  const ExactHit in = ref::box(make_ray({-1, 0.5f, 0.5f}, {1, 0, 0}, 1.5f, 1.5f), kUnit);
  EXPECT_EQ(in.status, kHit);
  EXPECT_TRUE(in.touching);
  EXPECT_EQ(in.t, 1.5f);
  EXPECT_EQ(in.t_exit, 1.5f);
  EXPECT_EQ(in.entry_axis, -1);
  EXPECT_EQ(ref::box(make_ray({-1, 0.5f, 0.5f}, {1, 0, 0}, 2.5f, 2.5f), kUnit).status, kMiss);
}

TEST(ReferenceBox, TfarExactlyAtFace) {
  const ExactHit h = ref::box(make_ray({-1, 0.5f, 0.5f}, {1, 0, 0}, 0.0f, 1.0f), kUnit);
  EXPECT_EQ(h.status, kHit);
  EXPECT_TRUE(h.touching);
  EXPECT_EQ(h.t, 1.0f);
  EXPECT_EQ(h.entry_axis, 0);
  EXPECT_EQ(ref::box(make_ray({-1, 0.5f, 0.5f}, {1, 0, 0}, 0.0f, std::nextafter(1.0f, 0.0f)), kUnit).status, kMiss);
  // A segment ending on the exit face from inside is also fine, and one starting after the exit misses.
  EXPECT_EQ(ref::box(make_ray({-1, 0.5f, 0.5f}, {1, 0, 0}, 2.0f, 5.0f), kUnit).status, kHit);
  EXPECT_EQ(ref::box(make_ray({-1, 0.5f, 0.5f}, {1, 0, 0}, std::nextafter(2.0f, 3.0f), 5.0f), kUnit).status, kMiss);
}

TEST(ReferenceBox, NanAndInfRaysAreInvalid) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const Ray good = make_ray({-1, 0.5f, 0.5f}, {1, 0, 0});
  for (int field = 0; field < 8; ++field)
    for (float bad : {nan, inf, -inf}) {
      Ray r = good;
      if (field < 3) r.org[field] = bad;
      else if (field < 6) r.dir[field - 3] = bad;
      else if (field == 6) r.tnear = bad;
      else r.tfar = bad;
      SCOPED_TRACE(describe(r));
      const ExactHit h = ref::box(r, kUnit);
      EXPECT_EQ(h.status, kInvalid);
      EXPECT_EQ(ref::obb(r, Obb{}).status, kInvalid);
      EXPECT_TRUE(ref::grid_cells(r, Grid{}).empty());
    }
  EXPECT_EQ(ref::box(make_ray({-1, 0.5f, 0.5f}, {1, 0, 0}, 2.0f, 1.0f), kUnit).status, kInvalid);
}

TEST(ReferenceBox, DegenerateBoxesMiss) {
  const Ray r = make_ray({0.5f, 0.5f, -1}, {0, 0, 1});
  EXPECT_EQ(ref::box(r, Box{{0, 0, 0}, {1, 1, -0x1p-20f}}).status, kMiss);  // lo > hi on z
  EXPECT_EQ(ref::box(r, Box{{0, 1, 0}, {1, 0, 1}}).status, kMiss);           // lo > hi on y
  EXPECT_EQ(ref::box(r, Box{{0, 0, 0}, {1, 1, std::numeric_limits<float>::infinity()}}).status, kMiss);
  EXPECT_EQ(ref::box(r, Box{{std::numeric_limits<float>::quiet_NaN(), 0, 0}, {1, 1, 1}}).status, kMiss);
}

TEST(ReferenceBox, FlatAndPointBoxesAreHit) {
  // z-flat box at z = 0.5: entered and left at t = 1.5; v (along y) spans [0, 1], u (x) too.
  const ExactHit f = ref::box(make_ray({0.25f, 0.75f, -1}, {0, 0, 1}), Box{{0, 0, 0.5f}, {1, 1, 0.5f}});
  EXPECT_EQ(f.status, kHit);
  EXPECT_TRUE(f.touching);
  EXPECT_EQ(f.t, 1.5f);
  EXPECT_EQ(f.entry_axis, 2);
  EXPECT_EQ(f.u, 0.25f);
  EXPECT_EQ(f.v, 0.75f);
  // Point box hit by a ray through it; u, v are 0 on the flat axes.
  const ExactHit p = ref::box(make_ray({-3, 2, 2}, {1, 0, 0}), Box{{2, 2, 2}, {2, 2, 2}});
  EXPECT_EQ(p.status, kHit);
  EXPECT_EQ(p.t, 5.0f);
  EXPECT_TRUE(p.touching);
  EXPECT_EQ(p.u, 0.0f);
  EXPECT_EQ(p.v, 0.0f);
  // Zero-length direction: a point query.
  EXPECT_EQ(ref::box(make_ray({2, 2, 2}, {0, 0, 0}), Box{{2, 2, 2}, {2, 2, 2}}).status, kHit);
  EXPECT_EQ(ref::box(make_ray({2, 2, std::nextafter(2.0f, 3.0f)}, {0, 0, 0}), Box{{2, 2, 2}, {2, 2, 2}}).status,
            kMiss);
}

TEST(ReferenceBox, RoundsInexactEntryToNearest) {
  // t = (1 - 0) / 3 is not a float: the reported t must be the float nearest to 1/3.
  const ExactHit h = ref::box(make_ray({0, 0.5f, 0.5f}, {3, 0, 0}, 0.0f), Box{{1, 0, 0}, {2, 1, 1}});
  EXPECT_EQ(h.t, 1.0f / 3.0f);  // IEEE division is correctly rounded
  EXPECT_EQ(h.t_exit, 2.0f / 3.0f);
}

// ---------------------------------------------------------------------------------------------
// OBB, hand-built

/// The unit cube rotated by 45° about z: axes[0] = (c, c, 0), axes[1] = (-c, c, 0), axes[2] = z,
/// with c the float nearest to √½ (so the axes are not exactly unit; the reference uses them as given).
Obb rotated45() {
  const float c = static_cast<float>(std::sqrt(0.5));
  Obb b;
  b.center = {0, 0, 0};
  b.half = {1, 1, 1};
  b.axes = glm::mat3(glm::vec3(c, c, 0), glm::vec3(-c, c, 0), glm::vec3(0, 0, 1));
  return b;
}

TEST(ReferenceObb, Rotated45ThroughVertex) {
  // Along the x axis from x = -5: s0 = c(t - 5), s1 = -c(t - 5); both reach their bound 1 at
  // t = 5 - 1/c (a vertex of the square, ≈ 5 - √2) and leave at 5 + 1/c. Tie → axis 0.
  const Obb b = rotated45();
  const double c = b.axes[0].x;
  const ExactHit h = ref::obb(make_ray({-5, 0, 0}, {1, 0, 0}), b);
  ASSERT_EQ(h.status, kHit);
  EXPECT_NEAR(h.t, 5.0 - std::sqrt(2.0), 1e-6);
  EXPECT_EQ(h.t, ref::round_nearest(5 - 1 / ref::exact(static_cast<float>(c))));
  EXPECT_EQ(h.t_exit, ref::round_nearest(5 + 1 / ref::exact(static_cast<float>(c))));
  EXPECT_EQ(h.entry_axis, 0);
  EXPECT_EQ(h.ng, -b.axes[0]);
  EXPECT_EQ(h.u, 1.0f);    // s1 = 1 at the vertex: (1 + 1) / 2
  EXPECT_EQ(h.v, 0.5f);    // s2 = 0
  EXPECT_FALSE(h.touching);
}

TEST(ReferenceObb, Rotated45FaceCentre) {
  // Along the diagonal (1, 1, 0) from (-5, -5, 0): s1 stays exactly 0 (its rate -c + c is 0) and
  // s0 = 2c(t - 5) enters at t = 5 - 1/(2c) ≈ 5 - √½, in the middle of the face with normal -axes[0].
  const Obb b = rotated45();
  const ExactHit h = ref::obb(make_ray({-5, -5, 0}, {1, 1, 0}), b);
  ASSERT_EQ(h.status, kHit);
  EXPECT_NEAR(h.t, 5.0 - std::sqrt(0.5), 1e-6);
  EXPECT_EQ(h.t, ref::round_nearest(5 - 1 / (2 * ref::exact(b.axes[0].x))));
  EXPECT_EQ(h.entry_axis, 0);
  EXPECT_EQ(h.ng, -b.axes[0]);
  EXPECT_EQ(h.u, 0.5f);
  EXPECT_EQ(h.v, 0.5f);
}

TEST(ReferenceObb, Rotated45MissesBesideVertex) {
  // Parallel to the x axis at y = 1/c + a bit: beyond the vertex at (0, √2) of the rotated square.
  const Obb b = rotated45();
  EXPECT_EQ(ref::obb(make_ray({-5, 1.4143f, 0}, {1, 0, 0}), b).status, kMiss);
  EXPECT_EQ(ref::obb(make_ray({-5, 1.4141f, 0}, {1, 0, 0}), b).status, kHit);
}

TEST(ReferenceObb, DegenerateObbsMiss) {
  const Ray r = make_ray({0, 0, -5}, {0, 0, 1});
  Obb neg;
  neg.half = {1, -0x1p-30f, 1};
  EXPECT_EQ(ref::obb(r, neg).status, kMiss);
  Obb zero_axis;
  zero_axis.axes[1] = glm::vec3(0);
  EXPECT_EQ(ref::obb(r, zero_axis).status, kMiss);
  Obb flat;  // half 0 on z: a square, hit and touching
  flat.half = {1, 1, 0};
  const ExactHit h = ref::obb(r, flat);
  EXPECT_EQ(h.status, kHit);
  EXPECT_TRUE(h.touching);
  EXPECT_EQ(h.t, 5.0f);
  EXPECT_EQ(h.ng, glm::vec3(0, 0, -1));
}

// ---------------------------------------------------------------------------------------------
// Grid, hand-built: [0, 4]^3 with 4 cells per axis has boundaries 0, 1, 2, 3, 4 (exact).

const Grid kGrid4{{0, 0, 0}, {4, 4, 4}, {4, 4, 4}};

int id4(int x, int y, int z) { return x + 4 * (y + 4 * z); }

TEST(ReferenceGrid, RayThroughEdgesStepsDiagonally) {
  // (−1, −1) + t(1, 1) crosses x = k and y = k at the same t = k + 1: both axes step at once.
  const auto cells = ref::grid_cells(make_ray({-1, -1, 0.5f}, {1, 1, 0}), kGrid4);
  ASSERT_EQ(cells.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(cells[k].cell, id4(k, k, 0));
    EXPECT_EQ(cells[k].t_enter, static_cast<float>(k + 1));
    EXPECT_EQ(cells[k].t_exit, static_cast<float>(k + 2));
    EXPECT_FALSE(cells[k].zero_length);
  }
}

TEST(ReferenceGrid, RayThroughCornersStepsDiagonally) {
  const auto cells = ref::grid_cells(make_ray({5, 5, 5}, {-2, -2, -2}), kGrid4);
  ASSERT_EQ(cells.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(cells[k].cell, id4(3 - k, 3 - k, 3 - k));
    EXPECT_EQ(cells[k].t_enter, 0.5f * static_cast<float>(k + 1));
  }
}

TEST(ReferenceGrid, AxisParallelRayOnCellBoundary) {
  // y = 2 with d_y = 0 belongs to column 2 (b_2 ≤ y < b_3); y = 4 is the outer boundary: clamped to 3.
  for (float y : {2.0f, 4.0f, 0.0f}) {
    const int row = y == 4.0f ? 3 : static_cast<int>(y);
    for (float dy : {0.0f, -0.0f}) {
      SCOPED_TRACE(y);
      const auto up = ref::grid_cells(make_ray({-1, y, 0.5f}, {1, dy, 0}), kGrid4);
      ASSERT_EQ(up.size(), 4u);
      for (int k = 0; k < 4; ++k) EXPECT_EQ(up[k].cell, id4(k, row, 0));
      const auto down = ref::grid_cells(make_ray({5, y, 0.5f}, {-1, dy, 0}), kGrid4);
      ASSERT_EQ(down.size(), 4u);
      for (int k = 0; k < 4; ++k) {
        EXPECT_EQ(down[k].cell, id4(3 - k, row, 0));
        EXPECT_EQ(down[k].t_enter, static_cast<float>(k + 1));
      }
    }
  }
}

TEST(ReferenceGrid, StartOnBoundaryIsHalfOpenInTravelDirection) {
  // From x = 2 exactly: moving up the point is in column 2 ([2, 3)), moving down in column 1 ((1, 2]).
  const auto up = ref::grid_cells(make_ray({2, 0.5f, 0.5f}, {1, 0, 0}), kGrid4);
  ASSERT_EQ(up.size(), 2u);
  EXPECT_EQ(up[0].cell, id4(2, 0, 0));
  const auto down = ref::grid_cells(make_ray({2, 0.5f, 0.5f}, {-1, 0, 0}), kGrid4);
  ASSERT_EQ(down.size(), 2u);
  EXPECT_EQ(down[0].cell, id4(1, 0, 0));
  EXPECT_EQ(down[1].cell, id4(0, 0, 0));
  EXPECT_EQ(down[1].t_exit, 2.0f);
}

TEST(ReferenceGrid, TouchingGridCornerIsOneZeroLengthCell) {
  // x = -1 + t ∈ [0, 4] for t ∈ [1, 5], y = 3 + t ∈ [0, 4] for t ∈ [-3, 1]: only t = 1, the corner
  // (0, 4) of the footprint, with z = 4 on the top face. y = 4 and z = 4 clamp to the last column.
  const auto cells = ref::grid_cells(make_ray({-1, 3, 4}, {1, 1, 0}), kGrid4);
  ASSERT_EQ(cells.size(), 1u);
  EXPECT_TRUE(cells[0].zero_length);
  EXPECT_EQ(cells[0].cell, id4(0, 3, 3));
  EXPECT_EQ(cells[0].t_enter, 1.0f);
  EXPECT_EQ(cells[0].t_exit, 1.0f);
}

TEST(ReferenceGrid, TfarOnInteriorBoundaryEndsWithZeroLengthCell) {
  // x = -0.5 + t with tfar = 1.5 ends on the interior boundary x = 1; moving up, that end point
  // belongs to column 1 (half-open upward): a one-point piece after column 0's [0.5, 1.5).
  const auto cells = ref::grid_cells(make_ray({-0.5f, 0.5f, 0.5f}, {1, 0, 0}, 0.0f, 1.5f), kGrid4);
  ASSERT_EQ(cells.size(), 2u);
  EXPECT_EQ(cells[0].cell, id4(0, 0, 0));
  EXPECT_EQ(cells[0].t_enter, 0.5f);
  EXPECT_EQ(cells[0].t_exit, 1.5f);
  EXPECT_FALSE(cells[0].zero_length);
  EXPECT_EQ(cells[1].cell, id4(1, 0, 0));
  EXPECT_TRUE(cells[1].zero_length);
  // tnear == tfar inside a cell: one zero-length piece.
  const auto point = ref::grid_cells(make_ray({0.5f, 2.5f, 3.5f}, {1, 1, 1}, 0.25f, 0.25f), kGrid4);
  ASSERT_EQ(point.size(), 1u);
  EXPECT_EQ(point[0].cell, id4(0, 2, 3));
  EXPECT_TRUE(point[0].zero_length);
}

TEST(ReferenceGrid, MissesAndDegenerateGridsGiveNoCells) {
  EXPECT_TRUE(ref::grid_cells(make_ray({-1, 5, 0.5f}, {1, 0, 0}), kGrid4).empty());
  EXPECT_TRUE(ref::grid_cells(make_ray({-1, 0.5f, 0.5f}, {1, 0, 0}), Grid{{0, 0, 0}, {4, 0, 4}, {4, 4, 4}}).empty());
  EXPECT_TRUE(ref::grid_cells(make_ray({-1, 0.5f, 0.5f}, {1, 0, 0}), Grid{{0, 0, 0}, {4, 4, 4}, {4, 0, 4}}).empty());
}

TEST(ReferenceGrid, CollapsedBoundariesSkipEmptyColumns) {
  // lo = 2^24 with 16 cells of 0.5: most boundaries 2^24 + k/2 round back onto 2^24 + 2j, so
  // several columns are empty; the walk must still cover [lo, hi] contiguously.
  const Grid g{{0x1p24f, 0, 0}, {0x1p24f + 8, 1, 1}, {16, 1, 1}};
  const auto cells = ref::grid_cells(make_ray({0x1p24f - 2, 0.5f, 0.5f}, {1, 0, 0}), g);
  ASSERT_FALSE(cells.empty());
  EXPECT_EQ(cells.front().t_enter, 2.0f);
  EXPECT_EQ(cells.back().t_exit, 10.0f);
  for (std::size_t k = 0; k + 1 < cells.size(); ++k) {
    EXPECT_EQ(cells[k].t_exit, cells[k + 1].t_enter);
    EXPECT_LT(cells[k].cell, cells[k + 1].cell);
    const int x = cells[k].cell;
    EXPECT_LT(grid_boundary(g, 0, x), grid_boundary(g, 0, x + 1)) << "empty column " << x << " visited";
  }
}

// ---------------------------------------------------------------------------------------------
// Rounding and ulp distance

TEST(ReferenceRounding, UlpDiffOrdersFloats) {
  EXPECT_EQ(ref::ulp_diff(0.0f, -0.0f), 0);
  EXPECT_EQ(ref::ulp_diff(std::nextafter(1.0f, 2.0f), 1.0f), 1);
  EXPECT_EQ(ref::ulp_diff(1.0f, std::nextafter(1.0f, 2.0f)), -1);
  EXPECT_EQ(ref::ulp_diff(0x1p-149f, -0x1p-149f), 2);
  EXPECT_EQ(ref::ulp_diff(std::numeric_limits<float>::infinity(), kMaxFloat), 1);
  EXPECT_EQ(ref::ulp_diff(2.0f, 1.0f), std::int64_t{1} << 23);
  EXPECT_EQ(ref::ulp_diff(std::numeric_limits<float>::quiet_NaN(), 1.0f), ref::kUlpNan);
}

TEST(ReferenceRounding, ExactRoundTripsEveryFloatKind) {
  for (float f : {0.0f, -0.0f, 0x1p-149f, -0x1.fffffcp-127f, 0x1p-126f, 1.0f, 0x1.91530cp-1f, -kMaxFloat}) {
    EXPECT_EQ(ref::round_nearest(ref::exact(f)), f) << std::hexfloat << f;
    EXPECT_EQ(std::signbit(ref::round_nearest(ref::exact(f))), std::signbit(f) && f != 0.0f);
  }
}

/// Whether f is the correctly rounded (nearest, ties to even) float of q, decided exactly.
bool is_nearest(float f, const mpq_class& q) {
  if (!std::isfinite(f)) return false;
  const mpq_class err = abs(ref::exact(f) - q);
  for (float n : {std::nextafter(f, -kMaxFloat), std::nextafter(f, kMaxFloat)}) {
    if (n == f) continue;
    const mpq_class e = abs(ref::exact(n) - q);
    if (e < err) return false;
    if (e == err) {
      std::uint32_t bits;
      std::memcpy(&bits, &f, sizeof bits);
      if (bits & 1u) return false;  // a tie must go to the even significand
    }
  }
  return true;
}

TEST(ReferenceRounding, RoundNearestIsCorrectlyRoundedIncludingTiesAndSubnormals) {
  const unsigned seed = 20240611;
  std::mt19937_64 rng(seed);
  for (int i = 0; i < 20000; ++i) {
    // A random float f (normal or subnormal) and its successor: test the midpoint exactly, and
    // points a random fraction of the way between, in the binary and the non-binary sense.
    const int e = static_cast<int>(rng() % 300) - 160;  // includes the subnormal range and 2^127
    float f = std::ldexp(1.0f + static_cast<float>(rng() % (1u << 23)) * 0x1p-23f, std::max(e, -149));
    if (!std::isfinite(f)) f = kMaxFloat;
    if (rng() & 1) f = -f;
    const float g = std::nextafter(f, f < 0 ? -kMaxFloat : kMaxFloat);
    if (g == f || !std::isfinite(g)) continue;
    const mpq_class a = ref::exact(f), b = ref::exact(g);
    const mpq_class mid = (a + b) / 2;
    const mpq_class frac(static_cast<long>(rng() % 1000003), 1000003);
    const mpq_class third = a + (b - a) * frac;
    // Just beside the midpoint, closer than a 64-bit intermediate can tell: catches double rounding.
    mpq_class nudge = (b - a);
    mpq_div_2exp(nudge.get_mpq_t(), nudge.get_mpq_t(), 70);
    const mpq_class above = mid + nudge, below = mid - nudge;
    for (const mpq_class& q : {mid, third, above, below}) {
      const float r = ref::round_nearest(q);
      ASSERT_TRUE(is_nearest(r, q)) << "seed " << seed << " case " << i << " f " << std::hexfloat << f
                                    << " got " << r << " for " << q.get_str();
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Randomized properties

/// Random float with few significant bits on a coarse grid (often ties) or a full random one.
struct Sampler {
  std::mt19937_64 rng;
  explicit Sampler(std::uint64_t seed) : rng(seed) {}
  float uniform(float a, float b) { return a + (b - a) * std::uniform_real_distribution<float>(0.0f, 1.0f)(rng); }
  float coarse(int lo, int hi) { return static_cast<float>(std::uniform_int_distribution<int>(lo * 4, hi * 4)(rng)) * 0.25f; }
  float value(int lo, int hi) { return (rng() & 1) ? coarse(lo, hi) : uniform(static_cast<float>(lo), static_cast<float>(hi)); }
  float dir() {
    const unsigned k = rng() % 8;
    if (k == 0) return (rng() & 1) ? 0.0f : -0.0f;
    if (k < 4) return coarse(-2, 2);
    return uniform(-1, 1);
  }
  Box box(int range) {
    Box b;
    for (int a = 0; a < 3; ++a) {
      float x = value(-range, range), y = value(-range, range);
      if (x > y) std::swap(x, y);
      b.lo[a] = x;
      b.hi[a] = y;
    }
    return b;
  }
  /// A ray from around the region; half of them aimed at a point of `target` (a coarse or random
  /// point in it, so many hit, some exactly through edges and corners).
  Ray ray(int range, const Box& target) {
    Ray r;
    for (int a = 0; a < 3; ++a) {
      r.org[a] = value(-2 * range, 2 * range);
      r.dir[a] = dir();
    }
    if (rng() & 1) {
      for (int a = 0; a < 3; ++a) {
        const float p = (rng() % 4 == 0) ? ((rng() & 1) ? target.lo[a] : target.hi[a])
                                          : uniform(target.lo[a], target.hi[a]);
        r.dir[a] = p - r.org[a];
      }
    }
    if (rng() % 4 == 0) {
      r.tnear = coarse(0, 2);
      r.tfar = r.tnear + coarse(0, 4);
    }
    return r;
  }
};

/// Long-double slab test, accurate to far below a float ulp unless the decision is a near-tie.
struct LongDoubleHit {
  bool hit;
  long double t, t_exit, margin;
};
LongDoubleHit long_double_box(const Ray& r, const Box& b) {
  long double te = r.tnear, tx = r.tfar;
  for (int a = 0; a < 3; ++a) {
    const long double d = canonical_dir(r.dir[a]);
    const long double o = r.org[a];
    if (d == 0) {
      if (o < b.lo[a] || o > b.hi[a]) return {false, 0, 0, 1};
      continue;
    }
    long double t0 = (b.lo[a] - o) / d, t1 = (b.hi[a] - o) / d;
    if (t0 > t1) std::swap(t0, t1);
    te = std::max(te, t0);
    tx = std::min(tx, t1);
  }
  return {te <= tx, te, tx, (tx - te) / std::max(std::fabs(te) + std::fabs(tx), 1e-30L)};
}

TEST(ReferenceBoxRandom, AgreesWithLongDoubleWhereItIsAccurate) {
  const std::uint64_t seed = 0x5eed0001;
  Sampler s(seed);
  int compared = 0, exact_t = 0;
  for (int i = 0; i < 30000; ++i) {
    const Box b = s.box(4);
    const Ray r = s.ray(4, b);
    const ExactHit h = ref::box(r, b);
    const LongDoubleHit l = long_double_box(r, b);
    SCOPED_TRACE("seed " + std::to_string(seed) + " case " + std::to_string(i) + ": " + describe(r) + " " +
                 describe(b));
    if (std::fabs(l.margin) < 1e-12L) continue;  // too close to a tie for long double to decide
    ASSERT_EQ(h.status, l.hit ? kHit : kMiss);
    if (!l.hit) continue;
    ++compared;
    const float tl = static_cast<float>(l.t), txl = static_cast<float>(l.t_exit);
    ASSERT_LE(std::llabs(ref::ulp_diff(h.t, tl)), 1) << std::hexfloat << h.t << " vs " << tl;
    ASSERT_LE(std::llabs(ref::ulp_diff(h.t_exit, txl)), 1) << std::hexfloat << h.t_exit << " vs " << txl;
    exact_t += h.t == tl;
    ASSERT_LE(h.t, h.t_exit);
    ASSERT_GE(h.t, r.tnear);
    ASSERT_LE(h.t_exit, r.tfar);
  }
  EXPECT_GT(compared, 3000);
  EXPECT_GT(exact_t, compared * 99 / 100);
}

TEST(ReferenceBoxRandom, BoxAsIdentityObbGivesIdenticalResults) {
  const std::uint64_t seed = 0x5eed0002;
  Sampler s(seed);
  int hits = 0;
  for (int i = 0; i < 20000; ++i) {
    Box b = s.box(4);
    // Dyadic centres and halves so the OBB describes exactly the same set.
    for (int a = 0; a < 3; ++a) {
      b.lo[a] = s.coarse(-4, 4);
      b.hi[a] = b.lo[a] + s.coarse(0, 4);
    }
    Obb o;
    o.center = (b.lo + b.hi) * 0.5f;
    o.half = (b.hi - b.lo) * 0.5f;
    const Ray r = s.ray(4, b);
    const ExactHit hb = ref::box(r, b), ho = ref::obb(r, o);
    SCOPED_TRACE("seed " + std::to_string(seed) + " case " + std::to_string(i) + ": " + describe(r) + " " +
                 describe(b));
    ASSERT_EQ(hb.status, ho.status);
    ASSERT_EQ(hb.t, ho.t);
    ASSERT_EQ(hb.t_exit, ho.t_exit);
    ASSERT_EQ(hb.touching, ho.touching);
    ASSERT_EQ(hb.entry_axis, ho.entry_axis);
    ASSERT_EQ(hb.ng, ho.ng);
    ASSERT_EQ(hb.u, ho.u);
    ASSERT_EQ(hb.v, ho.v);
    hits += hb.status == kHit;
  }
  EXPECT_GT(hits, 1000);
}

TEST(ReferenceBoxRandom, EntryPointLiesOnTheEnteredFace) {
  const std::uint64_t seed = 0x5eed0003;
  Sampler s(seed);
  for (int i = 0; i < 20000; ++i) {
    const Box b = s.box(4);
    const Ray r = s.ray(4, b);
    const ExactHit h = ref::box(r, b);
    if (h.status != kHit) continue;
    SCOPED_TRACE("seed " + std::to_string(seed) + " case " + std::to_string(i) + ": " + describe(r) + " " +
                 describe(b));
    ASSERT_TRUE(h.u >= 0.0f && h.u <= 1.0f && h.v >= 0.0f && h.v <= 1.0f);
    if (h.touching) {
      ASSERT_EQ(h.t, h.t_exit);
    }
    if (h.entry_axis < 0) {
      ASSERT_EQ(h.t, r.tnear);
      continue;
    }
    const int a = h.entry_axis;
    ASSERT_NE(canonical_dir(r.dir[a]), 0.0f);
    ASSERT_EQ(std::fabs(h.ng[a]), 1.0f);
    // The exact entry point's coordinate on the entry axis is the face plane named by the normal.
    const mpq_class t = (ref::exact(h.ng[a] < 0 ? b.lo[a] : b.hi[a]) - ref::exact(r.org[a])) / ref::exact(r.dir[a]);
    ASSERT_EQ(ref::round_nearest(t), h.t);
  }
}

TEST(ReferenceObbRandom, RotatedAgreesWithLongDoubleWhereItIsAccurate) {
  const std::uint64_t seed = 0x5eed0007;
  Sampler s(seed);
  int compared = 0;
  for (int i = 0; i < 20000; ++i) {
    // A rotation from a random unit quaternion, rounded to float: orthonormal only to float precision,
    // which the reference must not care about (it uses the axes as given, and so does this check).
    double q[4], l2 = 0;
    for (double& x : q) {
      x = std::uniform_real_distribution<double>(-1, 1)(s.rng);
      l2 += x * x;
    }
    for (double& x : q) x /= std::sqrt(l2);
    const double x = q[0], y = q[1], z = q[2], w = q[3];
    Obb o;
    o.axes = glm::mat3(glm::vec3(1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)),
                       glm::vec3(2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x)),
                       glm::vec3(2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)));
    o.center = {s.value(-4, 4), s.value(-4, 4), s.value(-4, 4)};
    o.half = {s.uniform(0.1f, 2), s.uniform(0.1f, 2), s.uniform(0.1f, 2)};
    const Ray r = s.ray(4, Box{o.center - o.half, o.center + o.half});
    const ExactHit h = ref::obb(r, o);
    long double te = r.tnear, tx = r.tfar;
    bool empty = false;
    for (int k = 0; k < 3; ++k) {
      long double s0 = 0, rate = 0;
      for (int j = 0; j < 3; ++j) {
        s0 += static_cast<long double>(o.axes[k][j]) * (static_cast<long double>(r.org[j]) - o.center[j]);
        rate += static_cast<long double>(o.axes[k][j]) * canonical_dir(r.dir[j]);
      }
      if (rate == 0) {
        empty |= std::fabs(s0) > o.half[k];
        continue;
      }
      long double t0 = (-o.half[k] - s0) / rate, t1 = (o.half[k] - s0) / rate;
      if (t0 > t1) std::swap(t0, t1);
      te = std::max(te, t0);
      tx = std::min(tx, t1);
    }
    SCOPED_TRACE("seed " + std::to_string(seed) + " case " + std::to_string(i) + ": " + describe(r));
    if (empty || std::fabs(tx - te) < 1e-9L * std::max(std::fabs(te) + std::fabs(tx), 1e-30L)) continue;
    ASSERT_EQ(h.status, te <= tx ? kHit : kMiss);
    if (h.status != kHit) continue;
    ++compared;
    ASSERT_LE(std::llabs(ref::ulp_diff(h.t, static_cast<float>(te))), 1);
    ASSERT_LE(std::llabs(ref::ulp_diff(h.t_exit, static_cast<float>(tx))), 1);
  }
  EXPECT_GT(compared, 3000);
}

/// The closed cell box (x, y, z) of a grid, from the shared boundary formula.
Box cell_box(const Grid& g, int x, int y, int z) {
  const int c[3] = {x, y, z};
  Box b;
  for (int a = 0; a < 3; ++a) {
    b.lo[a] = grid_boundary(g, a, c[a]);
    b.hi[a] = grid_boundary(g, a, c[a] + 1);
  }
  return b;
}

TEST(ReferenceGridRandom, CellsAreContiguousAndCoverTheBoxInterval) {
  const std::uint64_t seed = 0x5eed0004;
  Sampler s(seed);
  int walked = 0;
  for (int i = 0; i < 20000; ++i) {
    Grid g;
    for (int a = 0; a < 3; ++a) {
      g.lo[a] = s.value(-4, 3);
      g.hi[a] = g.lo[a] + ((s.rng() & 1) ? s.coarse(1, 4) : s.uniform(0.01f, 4.0f));
      g.cells[a] = 1 + static_cast<int>(s.rng() % 8);
    }
    const Ray r = s.ray(4, Box{g.lo, g.hi});
    const auto cells = ref::grid_cells(r, g);
    const ExactHit h = ref::box(r, Box{g.lo, g.hi});
    SCOPED_TRACE("seed " + std::to_string(seed) + " case " + std::to_string(i) + ": " + describe(r) + " " +
                 describe(g));
    ASSERT_EQ(cells.empty(), h.status != kHit);
    if (cells.empty()) continue;
    ++walked;
    ASSERT_EQ(cells.front().t_enter, h.t);
    ASSERT_EQ(cells.back().t_exit, h.t_exit);
    // On an axis the ray does not move along, every cell has the column of o_a by the rule
    // b_i ≤ o_a < b_{i+1}, the last column taking o_a = hi (checked by a plain scan).
    for (int a = 0; a < 3; ++a) {
      if (canonical_dir(r.dir[a]) != 0.0f) continue;
      int column = 0;
      for (int k = 1; k < g.cells[a]; ++k)
        if (grid_boundary(g, a, k) <= r.org[a]) column = k;
      for (const ExactCell& c : cells) {
        const int coords[3] = {c.cell % g.cells.x, (c.cell / g.cells.x) % g.cells.y, c.cell / (g.cells.x * g.cells.y)};
        ASSERT_EQ(coords[a], column) << "axis " << a;
      }
    }
    for (std::size_t k = 0; k < cells.size(); ++k) {
      ASSERT_GE(cells[k].cell, 0);
      ASSERT_LT(cells[k].cell, g.cells.x * g.cells.y * g.cells.z);
      ASSERT_LE(cells[k].t_enter, cells[k].t_exit);
      if (k + 1 < cells.size()) {
        ASSERT_EQ(cells[k].t_exit, cells[k + 1].t_enter);
        ASSERT_NE(cells[k].cell, cells[k + 1].cell);
        ASSERT_FALSE(cells[k].zero_length) << "only the last piece can be a single point";
      }
    }
  }
  EXPECT_GT(walked, 2000);
}

TEST(ReferenceGridRandom, TransverseRaysMatchBruteForceOverCells) {
  // With every direction component non-zero, the segment meets each closed cell box in exactly the
  // closure of its half-open piece, so the walk must list exactly the cells whose exact box hit has
  // positive length, with the same rounded t — checked cell by cell with ref::box.
  const std::uint64_t seed = 0x5eed0005;
  Sampler s(seed);
  int checked = 0;
  for (int i = 0; i < 3000; ++i) {
    Grid g;
    for (int a = 0; a < 3; ++a) {
      g.lo[a] = s.coarse(-2, 1);
      g.hi[a] = g.lo[a] + s.coarse(1, 3);
      g.cells[a] = 1 + static_cast<int>(s.rng() % 4);
    }
    Ray r = s.ray(2, Box{g.lo, g.hi});
    for (int a = 0; a < 3; ++a)
      while (canonical_dir(r.dir[a]) == 0.0f) r.dir[a] = s.dir();
    const auto cells = ref::grid_cells(r, g);
    SCOPED_TRACE("seed " + std::to_string(seed) + " case " + std::to_string(i) + ": " + describe(r) + " " +
                 describe(g));
    std::vector<ExactCell> brute;
    for (int z = 0; z < g.cells.z; ++z)
      for (int y = 0; y < g.cells.y; ++y)
        for (int x = 0; x < g.cells.x; ++x) {
          const ExactHit h = ref::box(r, cell_box(g, x, y, z));
          if (h.status == kHit && !h.touching) brute.push_back({x + g.cells.x * (y + g.cells.y * z), h.t, h.t_exit, false});
        }
    std::size_t positive = 0;
    for (const ExactCell& c : cells) {
      if (c.zero_length) continue;
      ++positive;
      bool found = false;
      for (const ExactCell& b : brute)
        if (b.cell == c.cell) {
          found = true;
          ASSERT_EQ(b.t_enter, c.t_enter) << "cell " << c.cell;
          ASSERT_EQ(b.t_exit, c.t_exit) << "cell " << c.cell;
        }
      ASSERT_TRUE(found) << "cell " << c.cell << " walked but not crossed";
    }
    ASSERT_EQ(positive, brute.size());
    checked += !brute.empty();
  }
  EXPECT_GT(checked, 300);
}

TEST(ReferenceSpeed, ReportsMicrosecondsPerCall) {
  // Not a pass/fail test of speed: prints the cost of one call so docs/reference.md can quote it.
  Sampler s(0x5eed0006);
  std::vector<Ray> rays;
  std::vector<Box> boxes;
  for (int i = 0; i < 20000; ++i) {
    boxes.push_back(s.box(4));
    rays.push_back(s.ray(4, boxes.back()));
  }
  // Process CPU time: the build machine is shared, so wall time would measure the neighbours.
  struct Clock {
    static double now() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }
  };
  int hits = 0;
  auto t0 = Clock::now();
  for (std::size_t i = 0; i < rays.size(); ++i) hits += ref::box(rays[i], boxes[i]).status == kHit;
  auto t1 = Clock::now();
  Obb o = rotated45();
  for (std::size_t i = 0; i < rays.size(); ++i) hits += ref::obb(rays[i], o).status == kHit;
  auto t2 = Clock::now();
  const Grid g{{-4, -4, -4}, {4, 4, 4}, {8, 8, 8}};
  std::size_t visited = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) visited += ref::grid_cells(rays[i], g).size();
  auto t3 = Clock::now();
  const double n = static_cast<double>(rays.size());
  auto us = [&](double a, double b) { return (b - a) * 1e6 / n; };
  std::printf("reference speed: box %.2f us/call, obb %.2f us/call, grid 8x8x8 %.2f us/call (%.2f cells/ray)\n",
              us(t0, t1), us(t1, t2), us(t2, t3), static_cast<double>(visited) / n);
  EXPECT_GT(hits, 0);
  EXPECT_GT(visited, 0u);
}

}  // namespace
}  // namespace isect
