// Contract tests: every variant at every available ISA on every distribution, against the exact
// reference and the Embree oracle, plus the campaign machinery (shards, merge, thread counts, JSON).
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "isect/campaign/fuzz.h"

namespace isect::campaign {
namespace {

constexpr std::uint64_t kSeed = 7;

void print_failures(const FuzzReport& r) {
  for (const CellResult& c : r.cells) {
    if (c.contract_held()) continue;
    std::printf("contract broken: %s %s %s (seed %llu)\n", c.kernel.c_str(), c.isa.c_str(), c.dist.c_str(),
                static_cast<unsigned long long>(c.seed));
    for (const auto& b : c.broken) std::printf("  clause: %s\n", b.c_str());
    for (const auto& [idx, what] : c.first_failures)
      std::printf("  case %llu: %s\n", static_cast<unsigned long long>(idx), what.c_str());
  }
}

// The CI-sized campaign: 5·10^4 cases per (variant, distribution), every ISA this CPU has (the
// time grows with the number of variants; larger campaigns: `isect fuzz --rays N`).
TEST(Contracts, HoldForEveryVariantIsaAndDistribution) {
  FuzzOptions o;
  o.rays = 50000;
  o.seed = kSeed;
  for (Isa i : kAllIsas)
    if (!isa_supported(i)) std::printf("[ SKIPPED  ] ISA %s is not supported on this CPU\n", std::string(isa_name(i)).c_str());
  const FuzzReport r = run_fuzz(o);
  std::printf("%s", summary_table(r).c_str());
  print_failures(r);
  EXPECT_TRUE(r.all_held()) << "seed " << kSeed;
  // The campaign really compared something everywhere.
  for (const CellResult& c : r.cells) {
    EXPECT_EQ(c.rays, o.rays) << c.kernel << " " << c.isa << " " << c.dist;
    if (c.dist != "invalid") EXPECT_GT(c.hits, 0u) << c.kernel << " " << c.dist;
    if (c.isa != "scalar") EXPECT_TRUE(c.isa_compared);
  }
}

TEST(Contracts, RobustBoxNeverMissesAndStaysWithinItsUlpBound) {
  FuzzOptions o;
  o.rays = 20000;
  o.seed = kSeed + 1;
  o.kernels = {find_variant("box.slab_robust"), find_variant("obb.slab_robust")};
  o.embree = false;
  const FuzzReport r = run_fuzz(o);
  for (const CellResult& c : r.cells) {
    SCOPED_TRACE(c.kernel + " " + c.isa + " " + c.dist + " seed " + std::to_string(o.seed));
    EXPECT_EQ(c.false_misses, 0u);
    if (c.kernel == "box.slab_robust") EXPECT_LE(c.ulp.max(), 4);
  }
  print_failures(r);
}

// Triangles and quads are Embree's native geometry: compare with its default scene flags too (the
// campaign above uses RTC_SCENE_FLAG_ROBUST), every distribution, every ISA.
TEST(Contracts, TrianglesAgainstEmbreeDefaultSceneFlags) {
  FuzzOptions o;
  o.rays = 20000;
  o.seed = kSeed + 2;
  o.embree_robust = false;
  for (const Variant& v : variants())
    if (v.primitive == PrimitiveType::kTriangle || v.primitive == PrimitiveType::kQuad) o.kernels.push_back(&v);
  ASSERT_FALSE(o.kernels.empty());
  const FuzzReport r = run_fuzz(o);
  print_failures(r);
  EXPECT_TRUE(r.all_held()) << "seed " << o.seed;
  EXPECT_FALSE(r.embree_robust);
  for (const CellResult& c : r.cells) {
    if (c.dist != "invalid") EXPECT_GT(c.embree_compared, 0u) << c.kernel << " " << c.dist;
    EXPECT_EQ(c.embree_mismatches, c.embree_ref_sided_kernel + c.embree_ref_sided_embree) << c.kernel << " " << c.dist;
  }
  EXPECT_EQ(to_json(r)["embree_scene"], "default");
  EXPECT_EQ(to_json(report_from_json(to_json(r))).dump(), to_json(r).dump());
}

FuzzOptions small(int threads, int shard = 0, int shards = 1) {
  FuzzOptions o;
  o.rays = 3000;
  o.seed = 99;
  o.threads = threads;
  o.shard = shard;
  o.shards = shards;
  o.dists = {gen::Dist::kTargeted, gen::Dist::kGrazing, gen::Dist::kAxis};
  return o;
}

TEST(Campaign, IdenticalWhateverTheThreadCount) {
  const auto a = to_json(run_fuzz(small(1)));
  const auto b = to_json(run_fuzz(small(2)));
  EXPECT_EQ(a.dump(), b.dump());
}

TEST(Campaign, MergedShardsEqualTheWholeRun) {
  const FuzzReport whole = run_fuzz(small(2));
  std::vector<FuzzReport> parts;
  for (int s = 0; s < 3; ++s) parts.push_back(report_from_json(to_json(run_fuzz(small(2, s, 3)))));
  const FuzzReport merged = merge(parts);
  EXPECT_EQ(to_json(merged).dump(), to_json(whole).dump());
}

TEST(Campaign, MergeRejectsMissingDuplicateAndForeignShards) {
  std::vector<FuzzReport> parts;
  for (int s = 0; s < 2; ++s) parts.push_back(run_fuzz(small(2, s, 2)));
  EXPECT_THROW(merge({parts[0]}), std::invalid_argument);
  EXPECT_THROW(merge({parts[0], parts[0]}), std::invalid_argument);
  FuzzOptions other = small(2, 1, 2);
  other.seed = 100;
  EXPECT_THROW(merge({parts[0], run_fuzz(other)}), std::invalid_argument);
  FuzzOptions flags = small(2, 1, 2);
  flags.embree_robust = false;
  EXPECT_THROW(merge({parts[0], run_fuzz(flags)}), std::invalid_argument);
  EXPECT_NO_THROW(merge({parts[1], parts[0]}));
}

TEST(Campaign, JsonHasTheDocumentedKeys) {
  const auto j = to_json(run_fuzz(small(2)));
  for (const char* k : {"seed", "rays", "shard", "shards", "cells", "all_held"}) EXPECT_TRUE(j.contains(k)) << k;
  for (const auto& c : j["cells"])
    for (const char* k : {"kernel", "isa", "dist", "rays", "seed", "false_hits", "false_misses", "embree_mismatches",
                          "embree_sided", "ulp_p50", "ulp_p99", "ulp_max", "isa_identical", "contract"})
      EXPECT_TRUE(c.contains(k)) << k;
  EXPECT_THROW(report_from_json(nlohmann::json{{"format", "something else"}}), std::runtime_error);
}

TEST(UlpHistogramTest, QuantilesAreExactForSmallErrors) {
  UlpHistogram h;
  for (int i = 0; i < 100; ++i) h.add(i < 98 ? 1 : 7);
  EXPECT_EQ(h.quantile(0.5), 1);
  EXPECT_EQ(h.quantile(0.99), 7);
  EXPECT_EQ(h.max(), 7);
  h.add(-5000);
  EXPECT_EQ(h.max(), 5000);
  EXPECT_EQ(h.quantile(1.0), 4096);
}

// A contract that the data contradicts must be reported broken (the checker itself can fail).
TEST(Contracts, CheckerReportsBrokenClauses) {
  CellResult c;
  c.false_misses = 1;
  c.ulp.add(9);
  c.isa_mismatches = 2;
  check_contract(*find_variant("box.slab_robust"), c);
  EXPECT_EQ(c.broken.size(), 3u);
  CellResult ok;
  ok.false_misses = 5;
  check_contract(*find_variant("box.slab"), ok);
  EXPECT_TRUE(ok.contract_held());
}

}  // namespace
}  // namespace isect::campaign
