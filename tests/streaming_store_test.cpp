// Batches of at least kStreamingStoreRays rays write their results with non-temporal stores
// (dispatch.h); the bits must be those of the same rays traced in small batches, which keep the
// cached stores. One variant of each trace loop (boxes, grids, triangles, quads, the two-root,
// axial and planar quadric loops), one primitive and two (the one-primitive loops and the general
// ones), the closest query with every field and with t and id, any and count, at every supported
// ISA with vector lanes (K = 1 stores plainly in both cases). Fixed seed, printed on failure.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "float_bits.h"
#include "isect/dispatch.h"
#include "isect/raygen.h"
#include "isect/raygen_cylinder.h"
#include "isect/raygen_planar.h"
#include "isect/raygen_sphere.h"
#include "isect/raygen_triangle.h"

namespace isect {
namespace {

using isect::test::bits_of;

constexpr std::uint64_t kSeed = 20261224;
constexpr std::size_t kRays = kStreamingStoreRays + 37;  // padded: at least the threshold
constexpr std::size_t kChunk = 1 << 16;
constexpr gen::Dist kMix[] = {gen::Dist::kTargeted, gen::Dist::kTargeted, gen::Dist::kGrazing, gen::Dist::kUniform,
                              gen::Dist::kInvalid};

struct Setup {
  Scene one, two;
  RayBatch rays;
};

template <class P>
Setup make_setup(P (*prim_for)(gen::Dist, std::uint64_t, std::uint64_t),
                 Ray (*ray_for)(gen::Dist, std::uint64_t, std::uint64_t, const P&)) {
  Setup s;
  const P p = prim_for(gen::Dist::kTargeted, kSeed, 0), q = prim_for(gen::Dist::kTargeted, kSeed, 1);
  s.one.add(p);
  s.two.add(p);
  s.two.add(q);
  s.rays.resize(kRays);
  for (std::size_t i = 0; i < kRays; ++i) s.rays.set(i, ray_for(kMix[(i / 64) % std::size(kMix)], kSeed, i, p));
  return s;
}

Setup setup_for(PrimitiveType type) {
  switch (type) {
    case PrimitiveType::kBox: return make_setup<Box>(gen::box_for, gen::box_ray);
    case PrimitiveType::kGrid: return make_setup<Grid>(gen::grid_for, gen::grid_ray);
    case PrimitiveType::kTriangle: return make_setup<Triangle>(gen::triangle_for, gen::triangle_ray);
    case PrimitiveType::kQuad: return make_setup<Quad>(gen::quad_for, gen::quad_ray);
    case PrimitiveType::kSphere: return make_setup<Sphere>(gen::sphere_for, gen::sphere_ray);
    case PrimitiveType::kCylinder: return make_setup<Cylinder>(gen::cylinder_for, gen::cylinder_ray);
    case PrimitiveType::kDisk: return make_setup<Disk>(gen::disk_for, gen::disk_ray);
    default: ADD_FAILURE() << "no setup for this type"; return {};
  }
}

// Rays [first, first + n) of a batch as a batch of their own.
RayBatch slice(const RayBatch& b, std::size_t first, std::size_t n) {
  RayBatch s(n);
  for (std::size_t i = 0; i < n; ++i) s.set(i, b.get(first + i));
  return s;
}

template <class V>
void expect_slice(const V& big, const V& small, std::size_t first, std::size_t n, const char* what) {
  ASSERT_EQ(big.empty(), small.empty()) << what;
  if (big.empty()) return;
  for (std::size_t i = 0; i < n; ++i) {
    if constexpr (std::is_same_v<typename V::value_type, float>) {
      if (bits_of(big[first + i]) != bits_of(small[i])) {
        ADD_FAILURE() << what << " differs at ray " << first + i << ": " << big[first + i] << " against " << small[i];
        return;
      }
    } else if (big[first + i] != small[i]) {
      ADD_FAILURE() << what << " differs at ray " << first + i << ": " << big[first + i] << " against " << small[i];
      return;
    }
  }
}

void check(const char* name) {
  const Variant* v = find_variant(name);
  ASSERT_NE(v, nullptr) << name;
  const Setup s = setup_for(v->primitive);
  ASSERT_GE(s.rays.padded_size(), kStreamingStoreRays);
  // Closest with every field and with t, id only: the one-primitive loops store with and without
  // the null tests (store_out.h).
  const TraceRequest requests[] = {
      {Query::kClosest, kAllFields}, {Query::kClosest, kFieldT | kFieldId}, {Query::kAny, 0}, {Query::kCount, 0}};
  std::size_t hits = 0;
  for (Isa isa : {Isa::kSse4, Isa::kAvx2, Isa::kAvx512}) {
    if (!isa_supported(isa) || v->trace[static_cast<int>(isa)] == nullptr) continue;
    const TraceFn fn = v->trace[static_cast<int>(isa)];
    for (const Scene* scene : {&s.one, &s.two}) {
      for (const TraceRequest& req : requests) {
        SCOPED_TRACE(testing::Message() << name << " " << isa_name(isa) << " primitives " << scene->next_id
                                        << " query " << static_cast<int>(req.query) << " seed " << kSeed);
        TraceResult big;
        fn(*scene, s.rays, req, big);
        for (std::size_t first = 0; first < kRays; first += kChunk) {
          const std::size_t n = std::min(kChunk, kRays - first);
          const RayBatch part = slice(s.rays, first, n);
          TraceResult small;
          fn(*scene, part, req, small);
          const HitBuffer &a = big.hits, &b = small.hits;
          expect_slice(a.status, b.status, first, n, "status");
          expect_slice(a.count, b.count, first, n, "count");
          expect_slice(a.t, b.t, first, n, "t");
          expect_slice(a.t_exit, b.t_exit, first, n, "t_exit");
          expect_slice(a.id, b.id, first, n, "id");
          expect_slice(a.sub, b.sub, first, n, "sub");
          for (int ax = 0; ax < 3; ++ax) expect_slice(a.ng[ax], b.ng[ax], first, n, "normal");
          expect_slice(a.u, b.u, first, n, "u");
          expect_slice(a.v, b.v, first, n, "v");
          if (testing::Test::HasFailure()) return;
        }
        for (std::size_t i = 0; i < kRays; ++i) hits += big.hits.status[i] == kHit ? 1 : 0;
      }
    }
  }
  if (isa_supported(Isa::kSse4)) EXPECT_GT(hits, 0u) << name << ": the rays must hit for the comparison to mean much";
}

class StreamingStores : public testing::TestWithParam<std::string> {};

TEST_P(StreamingStores, GiveTheBitsOfSmallBatches) { check(GetParam().c_str()); }

INSTANTIATE_TEST_SUITE_P(EveryTraceLoop, StreamingStores,
                         testing::Values("box.slab", "grid.dda", "triangle.moller", "quad.watertight", "sphere.stable",
                                         "cylinder.stable", "disk.stable"),
                         [](const testing::TestParamInfo<std::string>& i) {
                           std::string n = i.param;
                           for (char& c : n)
                             if (c == '.') c = '_';
                           return n;
                         });

}  // namespace
}  // namespace isect
