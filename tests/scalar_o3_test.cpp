// The scalar entry points (intersect_cone<…>(ray, cone) and friends) compiled at -O3 in a user's
// translation unit give the same bits as the traced kernels. tests/CMakeLists.txt builds this file
// with -O3 whatever the build type: GCC 12's -O3 (its SLP vectorizer) was seen to drop a
// double → float → double round trip in the set-up code the entry points inline, which the -O2
// builds of the other tests cannot show (platform.h, narrow_to_float).
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <string>

#include "isect/box.h"
#include "isect/dispatch.h"
#include "isect/io/describe.h"
#include "isect/obb.h"
#include "isect/quad.h"
#include "isect/quadric.h"
#include "isect/raygen.h"
#include "isect/raygen_cone.h"
#include "isect/raygen_cylinder.h"
#include "isect/raygen_ellipsoid.h"
#include "isect/raygen_planar.h"
#include "isect/raygen_quadric.h"
#include "isect/raygen_sphere.h"
#include "isect/raygen_triangle.h"
#include "isect/triangle.h"

namespace isect {
namespace {

constexpr std::uint64_t kSeed = 20261222;

std::uint32_t bits(float x) { return std::bit_cast<std::uint32_t>(x); }

/// What a scalar entry point reports for the closest hit, whatever its own hit type.
struct Closest {
  bool hit = false;
  float t = 0.0f, u = 0.0f, v = 0.0f;
  glm::vec3 ng{0.0f};
};
Closest closest(const SingleHit& h) { return {h.hit, h.t, h.u, h.v, h.ng}; }
Closest closest(const CylinderHit& h) { return {h.hit, h.t, h.u, h.v, h.ng}; }
Closest closest(const PlanarHit& h) { return {h.hit, h.t, h.u, h.v, h.ng}; }
Closest closest(const SphereHitPair& h) {
  const int k = h.hit[0] ? 0 : 1;
  return {h.hit[0] || h.hit[1], h.t[k], h.u[k], h.v[k], h.ng[k]};
}

TraceResult trace_one(const char* kernel, const Scene& s, const Ray& r, Isa isa) {
  const Variant* v = find_variant(kernel);
  EXPECT_NE(v, nullptr) << kernel;
  const Variant* chosen[] = {v};
  RayBatch b(1);
  b.set(0, r);
  TraceResult out;
  trace_scene(s, b, TraceRequest{Query::kClosest, kAllFields}, isa, chosen, out);
  return out;
}

/// Every distribution, a few primitives each: the entry point against the trace at the scalar ISA
/// and at the widest one this CPU has.
template <class P, class Scalar, class PrimFor, class RayFor>
void entry_point_matches_trace(const char* kernel, Scalar scalar, PrimFor prim_for, RayFor ray_for) {
  for (gen::Dist d : gen::kAllDists) {
    for (std::uint64_t block = 0; block < 4; ++block) {
      const P prim = prim_for(d, kSeed, block);
      Scene s;
      s.add(prim);
      for (std::uint64_t i = 0; i < 48; ++i) {
        const Ray r = ray_for(d, kSeed, block * gen::kRaysPerPrimitive + i, prim);
        const Closest a = closest(scalar(r, prim));
        for (Isa isa : {Isa::kScalar, best_isa()}) {
          const TraceResult res = trace_one(kernel, s, r, isa);
          const std::string where = std::string(kernel) + " " + std::string(isa_name(isa)) + " " +
                                    std::string(gen::dist_name(d)) + " seed " + std::to_string(kSeed) + " block " +
                                    std::to_string(block) + " ray " + std::to_string(i) + ": " + io::describe(r);
          ASSERT_EQ(a.hit, res.hits.status[0] == kHit) << where;
          if (!a.hit) continue;
          ASSERT_EQ(bits(a.t), bits(res.hits.t[0])) << where;
          ASSERT_EQ(bits(a.u), bits(res.hits.u[0])) << where;
          ASSERT_EQ(bits(a.v), bits(res.hits.v[0])) << where;
          for (int k = 0; k < 3; ++k) ASSERT_EQ(bits(a.ng[k]), bits(res.hits.ng[k][0])) << where << " ng[" << k << "]";
        }
      }
    }
  }
}

// Frozen: the scalar cone.stable entry point at -O3 reported u = 0x1.2f403ep-1 for this ray, one
// ulp below the trace's 0x1.2f404p-1 at every ISA: the float axis of the cone's frame was read back
// in double without its rounding to float.
TEST(ScalarO3, ConeFrameKeepsItsRoundingToFloat) {
  const Cone c{{1, 2, 3}, 0.75f, {2, 4, 5}, 0.25f, true};
  const Ray r{{-4, 0, 4}, {1, 0.5f, 0}};
  const ConeHit a = intersect_cone<ConeStable>(r, c);
  ASSERT_TRUE(a.hit);
  EXPECT_EQ(bits(a.t), bits(0x1.38b8eap+2f));
  EXPECT_EQ(bits(a.u), bits(0x1.2f404p-1f));
  EXPECT_EQ(bits(a.v), bits(0x1.3b7508p-2f));
  Scene s;
  s.add(c);
  const TraceResult res = trace_one("cone.stable", s, r, Isa::kScalar);
  EXPECT_EQ(bits(res.hits.u[0]), bits(a.u));
}

TEST(ScalarO3, QuadricEntryPointsMatchTheTrace) {
  entry_point_matches_trace<Cone>("cone.stable", intersect_cone<ConeStable>, gen::cone_for, gen::cone_ray);
  entry_point_matches_trace<Cone>("cone.fast", intersect_cone<ConeFast>, gen::cone_for, gen::cone_ray);
  entry_point_matches_trace<Cylinder>("cylinder.stable", intersect_cylinder<CylinderStable>, gen::cylinder_for,
                                      gen::cylinder_ray);
  entry_point_matches_trace<Cylinder>("cylinder.fast", intersect_cylinder<CylinderFast>, gen::cylinder_for,
                                      gen::cylinder_ray);
  entry_point_matches_trace<Ellipsoid>("ellipsoid.stable", intersect_ellipsoid<EllipsoidStable>, gen::ellipsoid_for,
                                       gen::ellipsoid_ray);
  entry_point_matches_trace<Ellipsoid>("ellipsoid.fast", intersect_ellipsoid<EllipsoidFast>, gen::ellipsoid_for,
                                       gen::ellipsoid_ray);
  entry_point_matches_trace<Quadric>("quadric.stable", intersect_quadric<QuadricStable>, gen::quadric_for,
                                     gen::quadric_ray);
  entry_point_matches_trace<Quadric>("quadric.fast", intersect_quadric<QuadricFast>, gen::quadric_for, gen::quadric_ray);
  entry_point_matches_trace<Sphere>("sphere.stable", intersect_sphere<SphereStable>, gen::sphere_for, gen::sphere_ray);
  entry_point_matches_trace<Sphere>("sphere.naive", intersect_sphere<SphereNaive>, gen::sphere_for, gen::sphere_ray);
  entry_point_matches_trace<Sphere>("sphere.double", intersect_sphere<SphereDouble>, gen::sphere_for, gen::sphere_ray);
  entry_point_matches_trace<Disk>("disk.stable", intersect_disk<DiskStable>, gen::disk_for, gen::disk_ray);
  entry_point_matches_trace<Disk>("disk.fast", intersect_disk<DiskFast>, gen::disk_for, gen::disk_ray);
  entry_point_matches_trace<Plane>("plane.stable", intersect_plane<PlaneStable>, gen::plane_for, gen::plane_ray);
  entry_point_matches_trace<Plane>("plane.fast", intersect_plane<PlaneFast>, gen::plane_for, gen::plane_ray);
}

TEST(ScalarO3, BoxAndTriangleEntryPointsMatchTheTrace) {
  entry_point_matches_trace<Box>(
      "box.slab", [](const Ray& r, const Box& b) { return intersect_single<BoxFast>(r, b); }, gen::box_for, gen::box_ray);
  entry_point_matches_trace<Box>(
      "box.slab_robust", [](const Ray& r, const Box& b) { return intersect_single<BoxRobust>(r, b); }, gen::box_for,
      gen::box_ray);
  entry_point_matches_trace<Triangle>("triangle.watertight", intersect_triangle<TriangleWatertight>, gen::triangle_for,
                                      gen::triangle_ray);
  entry_point_matches_trace<Triangle>("triangle.moller_double", intersect_triangle<TriangleMollerDouble>,
                                      gen::triangle_for, gen::triangle_ray);
  entry_point_matches_trace<Quad>("quad.watertight", intersect_quad<TriangleWatertight>, gen::quad_for, gen::quad_ray);
}

}  // namespace
}  // namespace isect
