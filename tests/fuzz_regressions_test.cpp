// Frozen cases found by the libFuzzer targets (fuzz/, docs/reliability.md), each with the invariant
// it broke. Every case is the minimized input (or the decoded ray and primitives as hex floats);
// the fuzz build replays the whole committed corpus as well (ctest -R FuzzCorpus in that build).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>

#include "isect/dispatch.h"
#include "isect/obb.h"
#include "isect/embree/oracle.h"
#include "isect/reference.h"
#include "isect/io/describe.h"
#include "isect/io/error.h"
#include "isect/io/mesh_io.h"
#include "isect/io/scene_json.h"

namespace {

using namespace isect;

// True when the text has a byte that is not printable on one line (a NUL, a control byte, DEL).
bool has_control_byte(std::string_view s) {
  for (char c : s)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return true;
  return false;
}

// One ray through a scene of one primitive with one kernel at one ISA.
template <class P>
TraceResult trace_one(const P& prim, const Ray& r, const char* kernel, TraceRequest req, Isa isa) {
  Scene s;
  s.add(prim);
  RayBatch rays(1);
  rays.set(0, r);
  const Variant* chosen[] = {find_variant(kernel)};
  TraceResult out;
  trace_scene(s, rays, req, isa, chosen, out);
  return out;
}

// fuzz_ply: an element name with control bytes and a NUL went into the message unescaped, so what()
// stopped at the NUL (the reason was lost) and the line held raw control bytes.
TEST(FuzzRegression, PlyElementNameWithControlBytesStaysOneLine) {
  const std::string ply = std::string("ply\nformat ascii 1.0\nelement k\x1a\0k 1\nproperty uchar q\n", 53) +
                          "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                          "element face 0\nproperty list uchar int vertex_indices\nend_header\n300\n0 0 0\n";
  try {
    io::parse_ply(ply, "x.ply");
    FAIL() << "expected an InputError";
  } catch (const io::InputError& e) {
    EXPECT_FALSE(has_control_byte(e.message())) << io::printable(e.message(), 200);
    const std::string what = e.what();  // as a C string: cut at a NUL
    EXPECT_FALSE(has_control_byte(what)) << io::printable(what, 200);
    EXPECT_NE(what.find("out of range"), std::string::npos) << io::printable(what, 200);
    EXPECT_EQ(what.rfind("x.ply:12: ", 0), 0u) << io::printable(what, 200);
  }
}

// fuzz_scene_json: the JSON library's syntax message quotes the last byte read as is; a DEL (0x7f)
// reached the one-line message raw.
TEST(FuzzRegression, SceneJsonSyntaxErrorQuotesControlBytesEscaped) {
  for (const std::string_view text : {std::string_view("\x7f\"pwimi{"), std::string_view("{\"primitives\": [\x01]}")}) {
    try {
      io::parse_scene_json(text, "s.json");
      FAIL() << "expected an InputError for " << io::printable(text);
    } catch (const io::InputError& e) {
      EXPECT_FALSE(has_control_byte(e.message())) << io::printable(e.message(), 200);
      EXPECT_EQ(std::string(e.what()).rfind("s.json:1:", 0), 0u) << io::printable(e.what(), 200);
    }
  }
}

// fuzz_box: the segment enters the grid exactly on a cell boundary and its first piece is a single
// point (cell 94, t_enter = t_exit), the next piece (cell 92) starts at the same t. The closest hit
// must follow the tie rule (smallest t, then smallest id, then smallest sub-index: hit.h), i.e. be
// the first all-hits record; the closest query reported the walk's first cell instead.
TEST(FuzzRegression, GridClosestTiesGoToTheSmallestCell) {
  const Grid g{{0x1.c6b658p-48f, 0x1.f6345ap-48f, 0x1.9ed556p-46f}, {0x1.c6b65ap-48f, 0x1.f6345cp-48f, 0x1.9ed558p-46f}, {8, 2, 6}};
  const Ray r{{0x1.c6bc92p-48f, 0x1.f6345cp-48f, 0x1.9ed47ep-46f}, {-0x1.8f739ep-64f, -0x0p+0f, 0x1.b4633cp-65f}, 0x0p+0f,
              0x1.fffffep+127f};
  for (Isa isa : kAllIsas) {
    if (!isa_supported(isa)) continue;
    SCOPED_TRACE(std::string(isa_name(isa)) + ": " + io::describe(r) + " vs " + io::describe(g));
    const TraceResult all = trace_one(g, r, "grid.dda", TraceRequest{Query::kAll, kFieldT | kFieldId}, isa);
    const TraceResult closest = trace_one(g, r, "grid.dda", TraceRequest{Query::kClosest, kFieldT | kFieldId}, isa);
    ASSERT_GE(all.all.size(), 2u);
    EXPECT_EQ(all.all[0].t, all.all[1].t);  // the tie this case is about
    EXPECT_EQ(all.all[0].sub, 92);
    ASSERT_EQ(closest.hits.status[0], kHit);
    EXPECT_EQ(closest.hits.t[0], all.all[0].t);
    EXPECT_EQ(closest.hits.sub[0], all.all[0].sub);
    EXPECT_EQ(closest.hits.t_exit[0], all.all[0].t_exit);
  }
}

// fuzz_box: a grid whose extent hi − lo overflows float on an axis (here ±FLT_MAX in x) has
// infinite interior boundaries (grid_boundary: size = (hi − lo)/n = inf), and the exact
// reference's DDA turned an infinite boundary into a GMP integer: SIGFPE. Such a grid is now
// degenerate (primitives.h), so the kernels, the reference and the oracle all skip it.
TEST(FuzzRegression, GridWiderThanTheFloatRangeIsDegenerate) {
  const Grid g{{-0x1.fffffep+127f, 0, 0}, {0x1.fffffep+127f, 1, 1}, {2, 1, 1}};
  ASSERT_TRUE(is_degenerate(g)) << io::describe(g);
  const Ray r{{0, 0x1p-1f, 0x1p-1f}, {1, 0, 0}, 0, 0x1.fffffep+127f};
  EXPECT_TRUE(ref::grid_cells(r, g).empty());
  for (Isa isa : kAllIsas) {
    if (!isa_supported(isa)) continue;
    EXPECT_TRUE(trace_one(g, r, "grid.dda", TraceRequest{Query::kAll, kFieldT | kFieldId}, isa).all.empty())
        << isa_name(isa);
  }
  // One axis wide, the others ordinary: still degenerate; a grid that fits is not.
  EXPECT_TRUE(is_degenerate(Grid{{0, 0, -0x1p+127f}, {1, 1, 0x1p+127f}, {1, 1, 4}}));
  EXPECT_FALSE(is_degenerate(Grid{{0, 0, -0x1p+126f}, {1, 1, 0x1p+126f}, {1, 1, 4}}));
}

// fuzz_box, never_false_miss of obb.slab_robust (CI run of 2026-12-24, after its error bounds became
// γ·‖a_i‖₁·max_j|x_j|): axis 0 of the OBB has a component −2^127, so its frame coordinate
// a_0·(o − c) overflows to −inf, while the bound γ(6)·‖a_0‖₁·max|o − c| (about 2.7e37) stayed finite
// and the slab rejected every t. The dot-product bound it replaced overflowed to inf with the
// coordinate. The bound is now ‖a_i‖₁·max|x_j| first (infinite wherever the coordinate can
// overflow), times γ after.
TEST(FuzzRegression, ObbRobustBoundOverflowsWithTheFrameCoordinate) {
  Obb o;
  o.center = {0x1.19850cp-56f, -0x1.a15ea2p+1f, -0x1.b24fc6p+2f};
  o.half = {0x1.0f7cccp+2f, 0x1.55af8cp+0f, 0x1.0fbccp-3f};
  o.axes = glm::mat3(glm::vec3(0x1p+0f, 0x0p+0f, -0x1p+127f), glm::vec3(0x0p+0f, 0x1p+0f, 0x0p+0f),
                     glm::vec3(0x0p+0f, 0x0p+0f, 0x1p+0f));
  const Ray r{{0x1.04df5p+17f, 0x1.2afff6p+17f, 0x1.a86a18p+18f},
              {-0x1.1d189cp-2f, -0x1.46c308p-2f, -0x1.cfd26ep-1f},
              0,
              0x1.fffffep+127f};
  SCOPED_TRACE(io::describe(r));
  const ref::ExactHit exact = ref::obb(r, o);
  ASSERT_EQ(exact.status, kHit);
  ASSERT_EQ(exact.t, 0x1.d481a4p+18f);
  for (Isa isa : kAllIsas) {
    if (!isa_supported(isa)) continue;
    for (Query q : {Query::kClosest, Query::kAny, Query::kAll}) {
      const TraceResult out =
          trace_one(o, r, "obb.slab_robust", TraceRequest{q, q == Query::kAny ? Fields{0} : kFieldT | kFieldId}, isa);
      EXPECT_EQ(out.hits.status[0], kHit) << isa_name(isa) << " query " << static_cast<int>(q);
      if (q == Query::kAll) {
        EXPECT_EQ(out.all.size(), 1u) << isa_name(isa);
      }
    }
    EXPECT_TRUE(intersect_single<BoxRobust>(r, o).hit);
  }
}

// Found while fixing the case above (not by the fuzzer): o − c overflows to inf on x, so the frame
// coordinates of the y and z axes are 0·inf = NaN, although exactly they are 0, and the direction
// is exactly perpendicular to those axes. The zero-direction rule kept such a slab only when
// |o'| ≤ h', which is false for a NaN: the OBB the ray reaches at t ≈ 2 was missed. The rule is now
// "not |o'| > h'", so a NaN keeps the slab (conservative, as the contract asks).
TEST(FuzzRegression, ObbRobustKeepsAZeroDirectionSlabWithANaNCoordinate) {
  Obb o;
  o.center = {-0x1.fffffep+127f, 0, 0};
  o.half = {1, 1, 1};
  const Ray r{{0x1.fffffep+127f, 0, 0}, {-0x1.fffffep+127f, 0, 0}, 0, 0x1.fffffep+127f};
  SCOPED_TRACE(io::describe(r));
  const ref::ExactHit exact = ref::obb(r, o);
  ASSERT_EQ(exact.status, kHit);
  for (Isa isa : kAllIsas) {
    if (!isa_supported(isa)) continue;
    EXPECT_EQ(trace_one(o, r, "obb.slab_robust", TraceRequest{Query::kClosest, kFieldT | kFieldId}, isa).hits.status[0], kHit)
        << isa_name(isa);
  }
  EXPECT_TRUE(intersect_single<BoxRobust>(r, o).hit);
}

// fuzz_box, Embree check: with the exact reference as the boxes' callback, Embree missed a box the
// exact segment touches. The ray's direction components are about 1e-19: Embree's traversal raises
// nonzero components below 1e-18 in magnitude to 1e-18 before taking reciprocals, and the node
// test then misses (docs/embree.md). Embree's convention, frozen here: the fuzz targets count such
// a miss only within the drift the padding covers (embree::node_tests_keep); campaigns count it,
// adjudicated by the reference.
TEST(FuzzRegression, EmbreeClampsTinyDirectionComponents) {
  Scene s;
  s.add(Box{{0, 0, 0}, {0, 0, 0}});
  s.add(Box{{0, 0, 0}, {0, 0, 0}});
  s.add(Box{{0, 0, 0}, {0, 0x1.58p+55f, 0x1.5a4fc6p-75f}});
  const Box far{{-0x1.5364p+6f, -0x1.84bp+5f, 0x1.694p+5f}, {-0x1.ca5p+4f, 0x1.7138p+5f, 0x1.88dp+5f}};
  s.add(far);
  embree::Device device("threads=1,verbose=0");
  const embree::EmbreeScene es(device, s, embree::reference_callbacks());
  auto embree_hits = [&](const Ray& r) {
    RayBatch rays(1);
    rays.set(0, r);
    TraceResult out;
    embree::trace(es, rays, TraceRequest{Query::kAny, 0}, embree::EntryPoint::k1, out);
    return out.hits.status[0] == kHit;
  };
  // The same line with its direction scaled by powers of two: the exact answer cannot change.
  for (int e : {0, 3, 4, 8}) {
    const Ray r{{0x1.c6bc92p-48f, 0x1.f6345cp-48f, 0x1.d59e7ep-47f},
                {std::ldexp(-0x1.8e8c6ep-64f, e), -0x0p+0f, std::ldexp(0x1.b4633cp-65f, e)}, 0, 0x1.fffffep+127f};
    SCOPED_TRACE(io::describe(r));
    ASSERT_EQ(ref::box(r, far).status, kHit);
    const bool tiny = std::fabs(r.dir.x) < embree::kEmbreeMinDirection;
    EXPECT_EQ(embree_hits(r), !tiny) << "Embree's handling of direction components below 1e-18 changed";
  }
}

// fuzz_box, Embree check (second case): a zero direction component counts as 1e-18 too. The ray
// runs along the top edge (y = 1, z = 0) of a flat box; it was missed 1.5·2^20 ray lengths away,
// when the padding was 2^-40 on z (then relative to each coordinate, 0 here): Embree's node test on
// z saw the line leave the box's padded plane after t = 2^-40 / 1e-18 ≈ 9.1e5. The padding on z is
// now 2^-12 (relative to the box's largest coordinate, 1), so Embree keeps the box up to t ≈ 1.2e14;
// a direction of 2^-59 (below 1e-18 as well) puts the box at t = 2^59 and Embree misses it again.
// embree::node_tests_keep holds exactly where Embree must find the box.
TEST(FuzzRegression, EmbreeTreatsZeroDirectionComponentsAsTiny) {
  Scene s;
  s.add(Box{{-1, -1, -1}, {1, 0, 0}});
  s.add(Box{{0, 0, 0}, {0, 0, 0}});
  s.add(Box{{0, 0, 0}, {0, 0, 0}});
  const Box flat{{0, 0, 0}, {1, 1, 0}};
  s.add(flat);
  embree::Device device("threads=1,verbose=0");
  const embree::EmbreeScene es(device, s, embree::reference_callbacks());
  struct Case {
    Ray ray;
    bool keep;
  };
  const Case cases[] = {{Ray{{-0x1p+6f, 1, 0}, {1, 0, 0}, 0, 0x1.fffffep+127f}, true},
                        {Ray{{-1, 1, 0}, {0x1p-59f, 0, 0}, 0, 0x1.fffffep+127f}, false}};
  for (const Case& c : cases) {
    SCOPED_TRACE(io::describe(c.ray));
    const ref::ExactHit exact = ref::box(c.ray, flat);
    ASSERT_EQ(exact.status, kHit);
    EXPECT_EQ(embree::node_tests_keep(s, PrimitiveType::kBox, 3, c.ray, exact.t), c.keep);
    RayBatch rays(1);
    rays.set(0, c.ray);
    TraceResult out;
    embree::trace(es, rays, TraceRequest{Query::kAll, kFieldT | kFieldId}, embree::EntryPoint::k1, out);
    const bool found = std::any_of(out.all.begin(), out.all.end(), [](const HitRecord& h) { return h.id == 3; });
    EXPECT_EQ(found, c.keep) << "Embree's handling of zero direction components changed";
  }
}

// fuzz_box, Embree check (CI run of 2026-12-24): a box that is a segment of the x axis (zero
// extent in y and z), in a scene with a second box so that Embree tests a BVH node, is missed by a
// ray that crosses the segment at t = −1 from 12 units away. Embree traverses user geometry with its
// fast node test, RTC_SCENE_FLAG_ROBUST or not: the ray's t-intervals on y and z are each a few ulps
// wide and were computed with different roundings, so they did not overlap, and the 2^-40 of padding
// (all the padding a coordinate of 0 got) could not make up for it. Padding is now relative to the
// largest coordinate of the primitive on every axis (kBoundsPadding), and embree::node_tests_keep
// states when it is enough.
TEST(FuzzRegression, EmbreeFastNodeTestKeepsASegmentBox) {
  Scene s;
  Obb nan_half;
  nan_half.center = {-0x1.bf812ep+27f, 0x1.0e806ep-25f, 0x1.00d4p-135f};
  nan_half.half = {std::numeric_limits<float>::quiet_NaN(), 0x1.3fbf8p-132f, 0x1.81ecp-126f};
  nan_half.axes = glm::mat3(glm::vec3(0x1.8p-134f, 0x1.81a4p-134f, 0x1.017ecp-113f),
                            glm::vec3(0x1.30100ep+2f, -0x1.01d4p-135f, 0x1.7ep-142f),
                            glm::vec3(0x1.900058p+107f, 0x1.e0cacep+67f, 0x1.e6cacep+83f));
  s.add(nan_half);
  s.add(Grid{{0x1.d328p-136f, 0x1p-134f, 0x1.03f2fcp-127f}, {0x1.3p-134f, 0, 0}, {1, 1, 1}});
  const Box segment{{-0x1.04p+6f, 0, 0}, {0, 0, 0}};
  s.add(segment);
  s.add(Box{{0, 0, 0}, {0, 0, 0}});
  const Ray r{{0x1.336338p+2f, -0x1.89e1cp+3f, -0x1.2995bep+3f},
              {0x1.336d0ep+2f, -0x1.89e1cp+3f, -0x1.2995bep+3f},
              -0x1.2f6d0ep+2f,
              0x1.6f9abep+1f};
  SCOPED_TRACE(io::describe(r));
  const ref::ExactHit exact = ref::box(r, segment);
  ASSERT_EQ(exact.status, kHit);
  ASSERT_EQ(exact.t, -0x1p+0f);
  EXPECT_TRUE(embree::node_tests_keep(s, PrimitiveType::kBox, 0, r, exact.t));
  embree::Device device("threads=1,verbose=0");
  const embree::EmbreeScene es(device, s, embree::reference_callbacks());
  RayBatch rays(1);
  rays.set(0, r);
  for (embree::EntryPoint ep : embree::kAllEntryPoints) {
    TraceResult out;
    embree::trace(es, rays, TraceRequest{Query::kAll, kFieldT | kFieldId}, ep, out);
    const auto rec = std::find_if(out.all.begin(), out.all.end(), [](const HitRecord& h) { return h.id == 2; });
    ASSERT_NE(rec, out.all.end()) << "rtcIntersect" << embree::entry_point_name(ep) << " misses the segment box";
    EXPECT_EQ(rec->t, exact.t);
  }
}

}  // namespace
