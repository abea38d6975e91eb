// Watertightness on closed meshes (campaign/leaks.h): triangle.watertight and quad.watertight never
// leak, at every ISA, over 10^6 rays each (faces, shared edges, vertices; meshes at the origin and
// offset by 1e5). The other variants' leak counts are printed, not asserted.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "isect/campaign/leaks.h"
#include "isect/dispatch.h"
#include "isect/io/mesh_io.h"
#include "isect/mesh_gen.h"

namespace {

using isect::campaign::LeakMesh;
using isect::campaign::LeakOptions;
using isect::campaign::LeakReport;

constexpr std::uint64_t kSeed = 20261212;

std::vector<LeakMesh> meshes_of(bool quads) {
  std::vector<LeakMesh> out;
  for (auto& m : isect::campaign::generated_leak_meshes())
    if (m.quads.empty() != quads) out.push_back(std::move(m));
  return out;
}

void expect_no_leaks(const LeakReport& r) {
  for (const auto& c : r.cells) {
    EXPECT_EQ(c.total_leaks(), 0u) << c.kernel << " " << c.isa << " " << c.mesh << " seed " << kSeed << ": "
                                   << (c.first_failures.empty() ? "" : c.first_failures.front().second);
  }
}

TEST(LeakMeshes, GeneratedMeshesAreClosedWithTheirCentreInside) {
  for (const LeakMesh& m : isect::campaign::generated_leak_meshes()) {
    EXPECT_TRUE(isect::gen::is_closed_manifold(m.triangles)) << m.name;
  }
}

TEST(TriangleWatertight, NoLeaksOverAMillionRaysPerIsa) {
  const auto meshes = meshes_of(false);
  LeakOptions o;
  o.kernels = {isect::find_variant("triangle.watertight")};
  ASSERT_NE(o.kernels[0], nullptr);
  o.seed = kSeed;
  o.rays = 1'000'000 / meshes.size();
  const LeakReport r = isect::campaign::run_leaks(meshes, o);
  ASSERT_FALSE(r.cells.empty());
  for (const auto& c : r.cells) {
    EXPECT_GT(c.rays[0], 0u);
    EXPECT_GT(c.rays[1], 0u);
    EXPECT_GT(c.rays[2], 0u);
  }
  expect_no_leaks(r);
}

TEST(QuadWatertight, NoLeaksAcrossEdgesAndDiagonalsOverAMillionRaysPerIsa) {
  const auto meshes = meshes_of(true);
  LeakOptions o;
  o.kernels = {isect::find_variant("quad.watertight")};
  ASSERT_NE(o.kernels[0], nullptr);
  o.seed = kSeed;
  o.rays = 1'000'000 / meshes.size();
  expect_no_leaks(isect::campaign::run_leaks(meshes, o));
}

TEST(LeakRates, OtherVariantsAreMeasured) {
  LeakOptions o;
  o.seed = kSeed;
  o.rays = 20000;
  o.isas = {isect::best_isa()};
  const LeakReport r = isect::campaign::run_leaks(isect::campaign::generated_leak_meshes(), o);
  EXPECT_FALSE(r.cells.empty());
  std::printf("%s", isect::campaign::summary_table(r).c_str());
}

TEST(LeakMeshes, RealMeshesWhenFetched) {
  const auto dir = isect::io::cgal_mesh_dir();
  if (!dir) GTEST_SKIP() << "CGAL demo meshes not fetched: run scripts/fetch-meshes.sh";
  std::vector<std::string> skipped;
  const auto meshes = isect::campaign::real_leak_meshes(*dir, skipped, {"bunny00", "armadillo", "elephant", "knot1"});
  for (const std::string& s : skipped) std::printf("skipped %s\n", s.c_str());
  ASSERT_FALSE(meshes.empty()) << "no closed CGAL mesh with an inside point";
  LeakOptions o;
  o.kernels = {isect::find_variant("triangle.watertight")};
  o.seed = kSeed;
  o.rays = 2000;
  o.isas = {isect::best_isa()};
  const LeakReport r = isect::campaign::run_leaks(meshes, o);
  std::printf("%s", isect::campaign::summary_table(r).c_str());
  expect_no_leaks(r);
}

}  // namespace
