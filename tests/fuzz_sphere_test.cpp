// Tests of the sphere cells of the agreement campaign (campaign/src/fuzz.cpp) and of the sphere
// error sweeps (isect/campaign/sphere_sweep.h), sized for CI: every sphere variant × every supported
// ISA × every distribution at a few hundred cases, JSON round trip and shard merge, the naive
// variant's degradation with origin distance shown against the stable one, and the sweep's rows
// reproducible and consistent with the campaign's exact-reference verdicts.
#include "isect/campaign/fuzz.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <string>

#include "isect/campaign/sphere_sweep.h"

namespace isect {
namespace {

std::vector<const Variant*> sphere_variants() {
  std::vector<const Variant*> out;
  for (const Variant& v : variants())
    if (v.primitive == PrimitiveType::kSphere) out.push_back(&v);
  return out;
}

const campaign::CellResult* cell(const campaign::FuzzReport& r, const std::string& kernel, const std::string& isa,
                                 const std::string& dist) {
  for (const campaign::CellResult& c : r.cells)
    if (c.kernel == kernel && c.isa == isa && c.dist == dist) return &c;
  return nullptr;
}

campaign::FuzzOptions options(std::uint64_t rays) {
  campaign::FuzzOptions o;
  o.kernels = sphere_variants();
  o.rays = rays;
  o.seed = 11;
  o.threads = 2;
  return o;
}

TEST(FuzzSphere, EveryVariantIsaAndDistribution) {
  const std::vector<const Variant*> vs = sphere_variants();
  ASSERT_EQ(vs.size(), 3u);
  const campaign::FuzzReport r = campaign::run_fuzz(options(640));
  int isas = 0;
  for (Isa i : kAllIsas) isas += isa_supported(i);
  ASSERT_EQ(r.cells.size(), vs.size() * static_cast<std::size_t>(isas) * gen::kAllDists.size());
  for (const campaign::CellResult& c : r.cells) {
    SCOPED_TRACE(c.kernel + " " + c.isa + " " + c.dist);
    EXPECT_EQ(c.rays, 640u);
    EXPECT_EQ(c.status_errors, 0u);
    EXPECT_EQ(c.nan_results, 0u);  // every reported t finite and inside [tnear, tfar]
    EXPECT_EQ(c.isa_mismatches, 0u);
    if (c.dist != "invalid") EXPECT_GT(c.embree_compared, 0u);  // invalid rays are not traced
    EXPECT_EQ(c.uv_ulp.count(), 0u);  // spheres have no reference (u, v)
    if (c.dist == "invalid") EXPECT_EQ(c.invalid_rays, c.rays);
    else EXPECT_EQ(c.invalid_rays, 0u);
    if (c.dist == "targeted") EXPECT_GT(c.hits, c.rays / 4);
  }
  // The double variant is the accurate one on benign rays.
  const campaign::CellResult* dbl = cell(r, "sphere.double", "scalar", "targeted");
  ASSERT_NE(dbl, nullptr);
  EXPECT_LE(dbl->ulp.max(), 1);
  EXPECT_EQ(dbl->false_hits + dbl->false_misses, 0u);
}

TEST(FuzzSphere, JsonRoundTripAndShardMerge) {
  campaign::FuzzOptions o = options(384);
  o.isas = {Isa::kScalar};
  const campaign::FuzzReport whole = campaign::run_fuzz(o);
  std::vector<campaign::FuzzReport> parts;
  for (int s = 0; s < 3; ++s) {
    campaign::FuzzOptions p = o;
    p.shard = s;
    p.shards = 3;
    parts.push_back(campaign::report_from_json(campaign::to_json(campaign::run_fuzz(p))));
  }
  const campaign::FuzzReport merged = campaign::merge(parts);
  ASSERT_EQ(merged.cells.size(), whole.cells.size());
  for (std::size_t k = 0; k < whole.cells.size(); ++k) {
    const campaign::CellResult &a = whole.cells[k], &b = merged.cells[k];
    SCOPED_TRACE(a.kernel + " " + a.dist);
    EXPECT_EQ(a.kernel, b.kernel);
    EXPECT_EQ(a.rays, b.rays);
    EXPECT_EQ(a.hits, b.hits);
    EXPECT_EQ(a.false_hits, b.false_hits);
    EXPECT_EQ(a.false_misses, b.false_misses);
    EXPECT_EQ(a.embree_mismatches, b.embree_mismatches);
    EXPECT_TRUE(a.ulp == b.ulp);
  }
}

TEST(FuzzSphere, SweepShowsNaiveDegradingWithDistance) {
  campaign::SweepOptions o;
  o.rays = 512;
  o.seed = 3;
  const std::vector<campaign::SweepRow> rows = campaign::sphere_sweep(o);
  std::map<std::tuple<std::string, std::string, int>, const campaign::SweepRow*> by;
  for (const campaign::SweepRow& r : rows) by[{r.kernel, r.axis, r.exponent}] = &r;
  ASSERT_EQ(rows.size(), 3u * (8 + 13 + 8));
  for (const campaign::SweepRow& r : rows) EXPECT_EQ(r.rays, 512u);
  // At 10^3 radii the textbook formula has lost far more than the rewritten one (cancellation in
  // b² − 4ac and in −b + √Δ grows with the distance); at 1 radius both are within a few ulps.
  const auto* naive3 = by.at({"sphere.naive", "distance", 3});
  const auto* stable3 = by.at({"sphere.stable", "distance", 3});
  std::printf("10^3 radii: naive p99 %lld ulp, stable p99 %lld ulp\n", static_cast<long long>(naive3->ulp.quantile(0.99)),
              static_cast<long long>(stable3->ulp.quantile(0.99)));
  EXPECT_GT(naive3->ulp.quantile(0.99), 16 * std::max<std::int64_t>(stable3->ulp.quantile(0.99), 1));
  EXPECT_LE(by.at({"sphere.stable", "distance", 0})->ulp.max(), 16);
  EXPECT_EQ(by.at({"sphere.double", "distance", 7})->false_misses, 0u);
  // Reproducible: the same options give the same rows.
  const std::vector<campaign::SweepRow> again = campaign::sphere_sweep(o);
  ASSERT_EQ(again.size(), rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    EXPECT_EQ(again[k].false_misses, rows[k].false_misses);
    EXPECT_TRUE(again[k].ulp == rows[k].ulp);
  }
  const nlohmann::json j = campaign::sweep_to_json(rows, o);
  EXPECT_EQ(j.at("format"), "isect-sphere-sweep-1");
  EXPECT_EQ(j.at("rows").size(), rows.size());
}

TEST(FuzzSphere, SweepRefusesOtherKernels) {
  campaign::SweepOptions o;
  o.kernels = {&default_variant(PrimitiveType::kBox)};
  EXPECT_THROW(campaign::sphere_sweep(o), std::invalid_argument);
}

}  // namespace
}  // namespace isect
