// The one-primitive loops (dispatch/src: box_isa.cpp trace_one_prim_mode and, for grids, the
// fixed-store trace_grids_mode and trace_one_grid_closest; triangle_isa.cpp the kSingle loops;
// quadric_isa.cpp trace_one_sphere_mode, trace_one_cylinder_mode, trace_one_planar_mode) against
// the general loop over primitives: a scene of one primitive P takes the first, a scene {P, P} the
// second. With the copy second, every closest hit of {P, P} is P's own (ties keep the lower id),
// `any` is the same flag and `count` is twice P's. Every box, OBB, grid, triangle, quad and
// quadric-family variant, every ray distribution, every supported ISA; the closest query with t
// and id (every array present: the unchecked stores of store_out.h), with t only, id only and no
// field (arrays absent: the checked stores) and with every field, any and count; fixed seed,
// printed on failure.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "float_bits.h"
#include "isect/dispatch.h"
#include "isect/raygen.h"
#include "isect/raygen_cone.h"
#include "isect/raygen_cylinder.h"
#include "isect/raygen_ellipsoid.h"
#include "isect/raygen_planar.h"
#include "isect/raygen_quadric.h"
#include "isect/raygen_sphere.h"
#include "isect/raygen_triangle.h"

namespace isect {
namespace {

using isect::test::bits_of;

constexpr std::uint64_t kSeed = 20261224;
constexpr std::uint64_t kPrimitivesPerDist = 6;
// Thirteen packets at K = 16: the stable sphere and ellipsoid loop that runs eight packets at a
// time in two halves runs one such block, then its two-packet loop and a last packet alone; the
// other loops that take two packets at a time (disk.stable, the grid's closest query, and the
// moller, moller_double and watertight triangles and quads) also run their last packet alone.
constexpr std::uint64_t kRaysPerCase = 3 * gen::kRaysPerPrimitive + 16;

// One primitive of a distribution, its rays, and the two scenes: {P} and {P, P}.
struct Case {
  Scene one, two;
  RayBatch rays;
};

template <class P>
Case make_case(P (*prim_for)(gen::Dist, std::uint64_t, std::uint64_t),
               Ray (*ray_for)(gen::Dist, std::uint64_t, std::uint64_t, const P&), gen::Dist d, std::uint64_t k) {
  Case c;
  const P p = prim_for(d, kSeed, k);
  c.one.add(p);
  c.two.add(p);
  c.two.add(p);
  c.rays.resize(kRaysPerCase);
  for (std::uint64_t i = 0; i < kRaysPerCase; ++i) c.rays.set(i, ray_for(d, kSeed, k * kRaysPerCase + i, p));
  return c;
}

Case case_for(PrimitiveType type, gen::Dist d, std::uint64_t k) {
  switch (type) {
    case PrimitiveType::kSphere: return make_case<Sphere>(gen::sphere_for, gen::sphere_ray, d, k);
    case PrimitiveType::kEllipsoid: return make_case<Ellipsoid>(gen::ellipsoid_for, gen::ellipsoid_ray, d, k);
    case PrimitiveType::kCylinder: return make_case<Cylinder>(gen::cylinder_for, gen::cylinder_ray, d, k);
    case PrimitiveType::kCone: return make_case<Cone>(gen::cone_for, gen::cone_ray, d, k);
    case PrimitiveType::kDisk: return make_case<Disk>(gen::disk_for, gen::disk_ray, d, k);
    case PrimitiveType::kPlane: return make_case<Plane>(gen::plane_for, gen::plane_ray, d, k);
    case PrimitiveType::kQuadric: return make_case<Quadric>(gen::quadric_for, gen::quadric_ray, d, k);
    case PrimitiveType::kBox: return make_case<Box>(gen::box_for, gen::box_ray, d, k);
    case PrimitiveType::kObb: return make_case<Obb>(gen::obb_for, gen::obb_ray, d, k);
    case PrimitiveType::kGrid: return make_case<Grid>(gen::grid_for, gen::grid_ray, d, k);
    case PrimitiveType::kTriangle: return make_case<Triangle>(gen::triangle_for, gen::triangle_ray, d, k);
    case PrimitiveType::kQuad: return make_case<Quad>(gen::quad_for, gen::quad_ray, d, k);
    default: ADD_FAILURE() << "no one-primitive loop for this type"; return {};
  }
}

void expect_same_floats(const AlignedVector<float>& a, const AlignedVector<float>& b, std::size_t n, const char* what) {
  ASSERT_EQ(a.empty(), b.empty()) << what;
  if (a.empty()) return;
  for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(bits_of(a[i]), bits_of(b[i])) << what << ", ray " << i;
}

template <class T, class A>
void expect_same(const std::vector<T, A>& a, const std::vector<T, A>& b, std::size_t n, const char* what) {
  ASSERT_EQ(a.empty(), b.empty()) << what;
  if (a.empty()) return;
  for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(a[i], b[i]) << what << ", ray " << i;
}

void check_variant(const Variant& v) {
  const TraceRequest requests[] = {{Query::kClosest, kFieldT | kFieldId},
                                   {Query::kClosest, kFieldT},
                                   {Query::kClosest, kFieldId},
                                   {Query::kClosest, 0},
                                   {Query::kClosest, kAllFields},
                                   {Query::kAny, 0},
                                   {Query::kCount, 0}};
  std::size_t hits = 0;
  for (gen::Dist d : gen::kAllDists) {
    for (std::uint64_t k = 0; k < kPrimitivesPerDist; ++k) {
      const Case c = case_for(v.primitive, d, k);
      const std::size_t n = c.rays.size();
      for (Isa isa : kAllIsas) {
        if (!isa_supported(isa) || v.trace[static_cast<int>(isa)] == nullptr) continue;
        const TraceFn fn = v.trace[static_cast<int>(isa)];
        for (const TraceRequest& req : requests) {
          SCOPED_TRACE(testing::Message() << v.name << " " << isa_name(isa) << " " << gen::dist_name(d) << " primitive "
                                          << k << " seed " << kSeed << " query " << static_cast<int>(req.query)
                                          << " fields " << req.fields);
          TraceResult one, two;
          fn(c.one, c.rays, req, one);
          fn(c.two, c.rays, req, two);
          const HitBuffer &a = one.hits, &b = two.hits;
          ASSERT_EQ(a.status.size(), b.status.size());
          expect_same(a.status, b.status, n, "status");
          if (req.query == Query::kCount) {
            ASSERT_EQ(a.count.size(), b.count.size());
            for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(2 * a.count[i], b.count[i]) << "count, ray " << i;
          }
          if (req.query != Query::kClosest) continue;
          expect_same_floats(a.t, b.t, n, "t");
          expect_same_floats(a.t_exit, b.t_exit, n, "t_exit");
          expect_same(a.id, b.id, n, "id");
          expect_same(a.sub, b.sub, n, "sub");
          for (int ax = 0; ax < 3; ++ax) expect_same_floats(a.ng[ax], b.ng[ax], n, "normal");
          expect_same_floats(a.u, b.u, n, "u");
          expect_same_floats(a.v, b.v, n, "v");
          for (std::size_t i = 0; i < n; ++i) hits += a.status[i] == kHit ? 1 : 0;
          if (testing::Test::HasFailure()) return;
        }
      }
    }
  }
  // The comparison means something only if the rays hit.
  EXPECT_GT(hits, 0u) << v.name;
}

class OnePrimitiveLoops : public testing::TestWithParam<std::string> {};

TEST_P(OnePrimitiveLoops, MatchTheLoopOverPrimitives) {
  const Variant* v = find_variant(GetParam());
  ASSERT_NE(v, nullptr) << GetParam();
  check_variant(*v);
}

std::vector<std::string> one_primitive_variants(std::string_view family) {
  std::vector<std::string> names;
  for (const Variant& v : variants())
    if (v.family == family) names.emplace_back(v.name);
  return names;
}

std::string test_name(const testing::TestParamInfo<std::string>& i) {
  std::string s = i.param;
  for (char& ch : s)
    if (ch == '.') ch = '_';
  return s;
}

INSTANTIATE_TEST_SUITE_P(BoxFamily, OnePrimitiveLoops, testing::ValuesIn(one_primitive_variants("box")), test_name);
INSTANTIATE_TEST_SUITE_P(TriangleFamily, OnePrimitiveLoops, testing::ValuesIn(one_primitive_variants("triangle")),
                         test_name);
INSTANTIATE_TEST_SUITE_P(QuadricFamily, OnePrimitiveLoops, testing::ValuesIn(one_primitive_variants("quadric")),
                         test_name);

}  // namespace
}  // namespace isect
