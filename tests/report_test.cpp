// The report pipeline on tiny campaigns: checkpoints (an interrupted campaign resumed equals one
// run; a unit of another campaign is refused), independence of the thread count, sharded and merged
// campaigns equal to one machine's, the report JSON's keys, the Pareto frontier and the
// recommendations on known points, self-hits with and without the recommended offset, and the
// extremes sweep against the contracts. Seeds are fixed (kSeed) and printed by every failure.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <tbb/global_control.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>

#include "isect/campaign/checkpoint.h"
#include "isect/campaign/extremes.h"
#include "isect/campaign/fuzz.h"
#include "isect/campaign/reintersect.h"
#include "isect/report/analysis.h"
#include "isect/report/report.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace isect {
namespace {

constexpr std::uint64_t kSeed = 11;

class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/isect_report_test_XXXXXX";
    if (::mkdtemp(tmpl) == nullptr) throw std::runtime_error("mkdtemp");
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string str(const std::string& sub = "") const { return (path_ / sub).string(); }

 private:
  fs::path path_;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

campaign::FuzzOptions small_fuzz() {
  campaign::FuzzOptions o;
  o.kernels = {find_variant("box.slab_robust"), find_variant("triangle.watertight"), find_variant("sphere.stable")};
  o.dists = {gen::Dist::kTargeted, gen::Dist::kGrazing, gen::Dist::kAxis};
  o.rays = 700;  // not a multiple of 64: the last block is partial
  o.seed = kSeed;
  return o;
}

report::ReportOptions small_report() {
  report::ReportOptions o;
  o.kernels = {find_variant("box.slab"), find_variant("box.slab_robust"), find_variant("triangle.moller"),
               find_variant("triangle.watertight"), find_variant("sphere.stable")};
  o.rays = 320;
  o.seed = kSeed;
  o.bench = false;
  return o;
}

TEST(Checkpoint, InterruptedAndResumedCampaignEqualsOneRun) {
  const campaign::FuzzOptions opt = small_fuzz();
  const json one = campaign::to_json(campaign::run_fuzz(opt));
  TempDir dir;
  // Interrupt the campaign once four of its nine units are done: the progress callback throws.
  campaign::FuzzOptions interrupted = opt;
  interrupted.progress = [&](std::uint64_t, std::uint64_t) {
    std::size_t files = 0;
    for (const auto& e : fs::directory_iterator(dir.str())) files += e.path().extension() == ".json";
    if (files >= 4) throw std::runtime_error("interrupted");
  };
  EXPECT_THROW(campaign::run_fuzz_checkpointed(interrupted, dir.str()), std::runtime_error);
  std::map<std::string, std::string> before;
  for (const auto& e : fs::directory_iterator(dir.str())) before[e.path().filename().string()] = slurp(e.path());
  ASSERT_EQ(before.size(), 4u) << "seed " << kSeed;

  std::uint64_t first_progress = UINT64_MAX;
  campaign::FuzzOptions resumed = opt;
  resumed.progress = [&](std::uint64_t done, std::uint64_t) { first_progress = std::min(first_progress, done); };
  const json again = campaign::to_json(campaign::run_fuzz_checkpointed(resumed, dir.str()));
  EXPECT_EQ(again, one) << "seed " << kSeed;
  // The finished units were loaded, not run again: their files are untouched, the progress starts past them.
  for (const auto& [name, text] : before) EXPECT_EQ(slurp(fs::path(dir.str()) / name), text) << name;
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir.str())) files += e.path().extension() == ".json";
  EXPECT_EQ(files, 9u);
  EXPECT_GT(first_progress, 0u);
  // Loading everything gives the same report again.
  EXPECT_EQ(campaign::to_json(campaign::run_fuzz_checkpointed(opt, dir.str())), one);
}

TEST(Checkpoint, RefusesAUnitOfAnotherCampaign) {
  TempDir dir;
  campaign::FuzzOptions opt = small_fuzz();
  opt.kernels = {find_variant("box.slab_robust")};
  opt.dists = {gen::Dist::kTargeted};
  campaign::run_fuzz_checkpointed(opt, dir.str());
  opt.seed = kSeed + 1;
  try {
    campaign::run_fuzz_checkpointed(opt, dir.str());
    FAIL() << "a unit of seed " << kSeed << " was accepted for seed " << opt.seed;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("fuzz-box.slab_robust-targeted-0of1.json"), std::string::npos) << e.what();
  }
}

TEST(Checkpoint, ShardsOfACheckpointedCampaignMergeToOneRun) {
  const campaign::FuzzOptions opt = small_fuzz();
  const json one = campaign::to_json(campaign::run_fuzz(opt));
  TempDir dir;
  std::vector<campaign::FuzzReport> shards;
  for (int s = 0; s < 3; ++s) {
    campaign::FuzzOptions o = opt;
    o.shard = s;
    o.shards = 3;
    o.threads = 1 + s % 2;
    shards.push_back(campaign::run_fuzz_checkpointed(o, dir.str()));  // one directory holds every shard's units
  }
  EXPECT_EQ(campaign::to_json(campaign::merge(shards)), one) << "seed " << kSeed;
}

TEST(Report, CountsDoNotDependOnTheThreadCount) {
  report::ReportOptions a = small_report(), b = small_report();
  a.threads = 1;
  b.threads = 2;
  const json ra = report::run_campaign(a, std::nullopt), rb = report::run_campaign(b, std::nullopt);
  EXPECT_EQ(ra["parts"], rb["parts"]) << "seed " << kSeed;
  EXPECT_EQ(ra["variants"], rb["variants"]);
  EXPECT_EQ(ra["groups"], rb["groups"]);
}

TEST(Report, CheckpointedReportEqualsOneRunAndItsJsonHasTheDocumentedKeys) {
  const report::ReportOptions opt = small_report();
  const json one = report::run_campaign(opt, std::nullopt);
  TempDir dir;
  const json first = report::run_campaign(opt, dir.str("cells"));
  EXPECT_EQ(first["parts"], one["parts"]) << "seed " << kSeed;
  // Drop two units (as if the run had been interrupted before them) and resume.
  fs::remove(dir.str("cells/fuzz-box.slab-axis-0of1.json"));
  for (const auto& e : fs::directory_iterator(dir.str("cells")))
    if (e.path().filename().string().rfind("leaks", 0) == 0) fs::remove(e.path());
  const json resumed = report::run_campaign(opt, dir.str("cells"));
  EXPECT_EQ(resumed["parts"], one["parts"]);
  EXPECT_EQ(resumed["groups"], one["groups"]);

  for (const char* k : {"format", "command", "seed", "rays", "quick", "machine", "isas", "sizes", "meshes", "parts",
                        "variants", "groups"})
    EXPECT_TRUE(one.contains(k)) << k;
  EXPECT_EQ(one["format"], "isect-report-1");
  for (const char* k : {"fuzz", "leaks", "reintersect", "sweeps"}) EXPECT_TRUE(one["parts"].contains(k)) << k;
  EXPECT_FALSE(one["parts"].contains("bench"));
  ASSERT_FALSE(one["variants"].empty());
  std::set<std::string> kernels;
  for (const json& v : one["variants"]) {
    kernels.insert(v["kernel"].get<std::string>());
    for (const char* k : {"kernel", "isa", "family", "group", "l1", "dram", "dists", "measures", "contract_held"})
      EXPECT_TRUE(v.contains(k)) << k;
    for (const report::Measure& m : report::measures()) EXPECT_TRUE(v["measures"].contains(m.key)) << m.key;
    EXPECT_TRUE(v["l1"].is_null());  // no timings in this run
    EXPECT_EQ(v["dists"].size(), gen::kAllDists.size());
    EXPECT_TRUE(v["contract_held"].get<bool>()) << v["kernel"] << " " << v["isa"] << " seed " << kSeed;
  }
  EXPECT_EQ(kernels.size(), 5u);
  std::set<std::string> groups;
  for (const json& g : one["groups"]) {
    groups.insert(g["name"].get<std::string>());
    for (const char* k : {"name", "family", "isa", "points", "frontier", "recommendations", "extremes"})
      EXPECT_TRUE(g.contains(k)) << k;
    EXPECT_FALSE(g["extremes"].empty()) << g["name"];
  }
  EXPECT_EQ(groups, (std::set<std::string>{"box", "triangle", "sphere"}));
  const std::string md = report::markdown(one);
  EXPECT_NE(md.find("## Extremes"), std::string::npos);
  EXPECT_NE(md.find("`triangle.watertight`"), std::string::npos);
}

json point(const char* kernel, double cost, double err) {
  json m = json::object();
  for (const report::Measure& me : report::measures()) m[me.key] = nullptr;
  m["false_miss_rate"] = err;
  return {{"kernel", kernel}, {"cost", cost}, {"measures", m}};
}

TEST(Pareto, KeepsOnlyPointsEveryCheaperOneIsWorseThan) {
  const json pts = json::array({point("c", 3.0, 0.4), point("a", 1.0, 0.5), point("b", 2.0, 0.3), point("d", 4.0, 0.0),
                                point("e", 2.0, 0.3), point("f", 5.0, 0.0)});
  const json f = report::pareto(pts, "false_miss_rate");
  ASSERT_EQ(f.size(), 3u) << f.dump();
  EXPECT_EQ(f[0]["kernel"], "a");
  EXPECT_EQ(f[1]["kernel"], "b");  // e ties with b in cost and error: the first one listed stays
  EXPECT_EQ(f[2]["kernel"], "d");  // f is as good as d but dearer
  EXPECT_TRUE(report::pareto(pts, "leak_rate").empty());  // not measured
}

TEST(Recommend, TheCheapestPointThatMeetsEachNeed) {
  const json pts = json::array({point("slow", 3.0, 0.0), point("fast", 1.0, 0.2), point("mid", 2.0, 0.0)});
  const json r = report::recommend(pts);
  ASSERT_GE(r.size(), 2u) << r.dump();
  EXPECT_EQ(r[0]["need"], "the highest throughput");
  EXPECT_EQ(r[0]["kernel"], "fast");
  EXPECT_EQ(r[1]["measure"], "false_miss_rate");
  EXPECT_EQ(r[1]["kernel"], "mid");
  EXPECT_EQ(r[1]["cost"], 2.0);
  for (const json& x : r) EXPECT_NE(x["measure"], "leak_rate");  // needs that nothing measured are left out
}

TEST(Reintersect, TheRecommendedOffsetHasNoSelfHitsAndTheHitPointHasSome) {
  campaign::ReintersectOptions opt;
  opt.rays = 512;
  opt.seed = kSeed;
  const auto cells = campaign::run_reintersect(campaign::generated_leak_meshes(), opt);
  ASSERT_FALSE(cells.empty());
  std::uint64_t plain = 0;
  std::map<std::string, std::uint64_t> leaving;
  for (const auto& c : cells) {
    // Not per mesh: triangle.baldwin_weber misses most rays at meshes far from the coordinate
    // origin (tests/triangle_reintersect_test.cpp), so its cells there may have none.
    leaving[c.kernel] += c.leaving;
    EXPECT_EQ(c.self_offset, 0u) << c.kernel << " " << c.isa << " " << c.mesh << " seed " << kSeed;
    plain += c.self_plain;
    EXPECT_NE(c.mesh.find("quad"), 0u);  // quad meshes are skipped
  }
  for (const auto& [k, n] : leaving) EXPECT_GT(n, opt.rays) << k << " seed " << kSeed;
  EXPECT_GT(plain, 0u) << "no self-hit from the rounded hit point at all: the measure would show nothing";
}

// Spheres: the recommended offset (isect/quadric/sphere_offset.h) has no self-hits in any case and
// at any ISA; the rounded hit point has some; every aimed ray hits; the counts do not depend on the
// thread count.
TEST(Reintersect, SpheresRecommendedOffsetHasNoSelfHitsAndTheHitPointHasSome) {
  campaign::ReintersectOptions opt;
  opt.rays = 1024;
  opt.seed = kSeed;
  const auto cells = campaign::run_sphere_reintersect(opt);
  ASSERT_EQ(cells.size() % 4, 0u);
  std::map<std::string, std::uint64_t> plain;
  for (const auto& c : cells) {
    EXPECT_EQ(c.self_offset, 0u) << c.kernel << " " << c.isa << " " << c.mesh << " seed " << kSeed;
    EXPECT_EQ(c.incoming, opt.rays);
    EXPECT_GT(c.leaving, opt.rays) << c.kernel << " " << c.isa << " " << c.mesh << " seed " << kSeed;
    plain[c.kernel] += c.self_plain;
  }
  EXPECT_EQ(plain.size(), 3u);
  for (const auto& [k, n] : plain) EXPECT_GT(n, 0u) << k << ": no self-hit from the rounded hit point (seed " << kSeed << ")";
  {
    const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    const auto again = campaign::run_sphere_reintersect(opt);
    ASSERT_EQ(again.size(), cells.size());
    for (std::size_t k = 0; k < cells.size(); ++k) {
      EXPECT_EQ(again[k].self_plain, cells[k].self_plain) << k;
      EXPECT_EQ(again[k].leaving, cells[k].leaving) << k;
    }
  }
  opt.kernels = {find_variant("triangle.moller")};
  EXPECT_THROW(campaign::run_sphere_reintersect(opt), std::invalid_argument);
}

// Disks, planes, capped cylinders and cones, ellipsoids: every variant × ISA × case is there, with no
// offset count; the cylinder's, cone's and ellipsoid's transmitted rays legitimately hit the far side, so not every
// hit of a continued ray is a self-hit there; the counts do not depend on the thread count.
TEST(Reintersect, ShapesAreCountedAndTheExitIsNotASelfHit) {
  campaign::ReintersectOptions opt;
  opt.rays = 512;
  opt.seed = kSeed;
  opt.isas = {best_isa()};
  opt.kernels = {find_variant("disk.stable"), find_variant("plane.fast"), find_variant("cylinder.stable"),
                 find_variant("cone.stable"), find_variant("ellipsoid.stable"), find_variant("quadric.stable")};
  const auto cells = campaign::run_shape_reintersect(opt);
  ASSERT_EQ(cells.size(), 23u);  // 6 variants × 4 cases, but general quadrics are not taken far away
  std::map<std::string, std::uint64_t> leaving, self;
  for (const auto& c : cells) {
    EXPECT_FALSE(c.has_offset);
    EXPECT_EQ(c.incoming, opt.rays);
    EXPECT_LE(c.leaving, 2 * c.incoming);
    EXPECT_LE(c.self_plain, c.leaving) << c.kernel << " " << c.mesh;
    EXPECT_GT(c.leaving, opt.rays / 4) << c.kernel << " " << c.mesh << ": the aimed rays mostly miss (seed " << kSeed << ")";
    leaving[c.kernel] += c.leaving;
    self[c.kernel] += c.self_plain;
  }
  for (const auto& [k, n] : leaving) std::printf("%s: %llu of %llu continued rays self-hit\n", k.c_str(),
                                                 static_cast<unsigned long long>(self[k]), static_cast<unsigned long long>(n));
  // A rounded hit point lies on either side of the surface about equally often, so about half the
  // continued rays self-hit. Half of them go inwards and every one of those meets the far side:
  // counting the exit as a self-hit would give about three quarters.
  for (const char* k : {"cylinder.stable", "cone.stable", "ellipsoid.stable", "quadric.stable"})
    EXPECT_LT(self[k], leaving[k] * 5 / 8) << k << ": exits counted as self-hits (seed " << kSeed << ")";
  const nlohmann::json j = campaign::reintersect_to_json(cells, opt);
  EXPECT_TRUE(j["cells"][0]["self_offset"].is_null());
  {
    const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    const auto again = campaign::run_shape_reintersect(opt);
    ASSERT_EQ(again.size(), cells.size());
    for (std::size_t k = 0; k < cells.size(); ++k) {
      EXPECT_EQ(again[k].mesh, cells[k].mesh) << k;
      EXPECT_EQ(again[k].self_plain, cells[k].self_plain) << k;
      EXPECT_EQ(again[k].leaving, cells[k].leaving) << k;
    }
  }
  opt.kernels = {find_variant("sphere.stable")};
  EXPECT_THROW(campaign::run_shape_reintersect(opt), std::invalid_argument);
}

TEST(Extremes, EveryRowIsThereAndNeverFalseMissVariantsKeepTheirPromise) {
  campaign::SweepOptions opt;
  opt.rays = 256;
  opt.seed = kSeed;
  opt.isa = best_isa();
  for (const Variant& v : variants())
    if (v.contract.never_false_miss && v.primitive != PrimitiveType::kGrid && v.primitive != PrimitiveType::kSphere)
      opt.kernels.push_back(&v);
  ASSERT_FALSE(opt.kernels.empty());
  const auto rows = campaign::extremes_sweep(opt);
  EXPECT_EQ(rows.size(), opt.kernels.size() * (8 + 13));
  for (const auto& r : rows) {
    EXPECT_EQ(r.rays, 256u) << r.kernel << " " << r.axis << " " << r.exponent;
    EXPECT_EQ(r.false_misses, 0u) << r.kernel << " " << r.axis << " 10^" << r.exponent << " seed " << kSeed;
  }
  opt.kernels = {find_variant("grid.dda")};
  EXPECT_THROW(campaign::extremes_sweep(opt), std::invalid_argument);
}

// Disks and planes are swept too: the stable variants stay within their bound (one ulp of the
// correctly rounded t) and decide every hit right on every row of these well-conditioned targeted
// rays, while the fast variants decide wrongly or err more far away (shown, not bounded).
// Cylinders, ellipsoids, cones and general quadrics are swept too: every row is there with
// reference hits, and the stable variants decide no worse than the fast ones at the far and scaled
// extremes (their ulp bounds are stated for well-conditioned hits only, so none is asserted here).
TEST(Extremes, CylindersEllipsoidsConesAndQuadricsAreSwept) {
  campaign::SweepOptions opt;
  opt.rays = 256;
  opt.seed = kSeed;
  opt.isa = best_isa();
  for (const char* k : {"cylinder.fast", "cylinder.stable", "ellipsoid.fast", "ellipsoid.stable", "cone.fast", "cone.stable",
                        "quadric.fast", "quadric.stable"})
    opt.kernels.push_back(find_variant(k));
  const auto rows = campaign::extremes_sweep(opt);
  ASSERT_EQ(rows.size(), opt.kernels.size() * (8 + 13));
  std::map<std::string, std::uint64_t> wrong;
  for (const auto& r : rows) {
    SCOPED_TRACE(r.kernel + " " + r.axis + " 10^" + std::to_string(r.exponent) + " seed " + std::to_string(kSeed));
    EXPECT_EQ(r.rays, 256u);
    EXPECT_GT(r.reference_hits, 50u);
    std::printf("%-16s %-8s 10^%-3d hits %3llu fm %3llu fh %3llu ulp p99 %lld max %lld\n", r.kernel.c_str(),
                r.axis.c_str(), r.exponent, static_cast<unsigned long long>(r.reference_hits),
                static_cast<unsigned long long>(r.false_misses), static_cast<unsigned long long>(r.false_hits),
                static_cast<long long>(r.ulp.quantile(0.99)), static_cast<long long>(r.ulp.max()));
    wrong[r.kernel] += r.false_misses + r.false_hits;
  }
  EXPECT_LE(wrong["cylinder.stable"], wrong["cylinder.fast"]);
  EXPECT_LE(wrong["ellipsoid.stable"], wrong["ellipsoid.fast"]);
  EXPECT_LE(wrong["cone.stable"], wrong["cone.fast"]);
  EXPECT_LE(wrong["quadric.stable"], wrong["quadric.fast"]);
}

TEST(Extremes, DisksAndPlanesStableHoldsTheBoundFastDegradesWithDistance) {
  campaign::SweepOptions opt;
  opt.rays = 512;
  opt.seed = kSeed;
  opt.isa = best_isa();
  for (const char* k : {"disk.fast", "disk.stable", "plane.fast", "plane.stable"}) opt.kernels.push_back(find_variant(k));
  const auto rows = campaign::extremes_sweep(opt);
  ASSERT_EQ(rows.size(), opt.kernels.size() * (8 + 13));
  std::map<std::string, std::int64_t> far_max;
  for (const auto& r : rows) {
    SCOPED_TRACE(r.kernel + " " + r.axis + " 10^" + std::to_string(r.exponent) + " seed " + std::to_string(kSeed));
    EXPECT_EQ(r.rays, 512u);
    EXPECT_GT(r.reference_hits, 100u);
    std::printf("%-13s %-8s 10^%-3d hits %3llu fm %2llu fh %2llu ulp max %lld\n", r.kernel.c_str(), r.axis.c_str(),
                r.exponent, static_cast<unsigned long long>(r.reference_hits),
                static_cast<unsigned long long>(r.false_misses), static_cast<unsigned long long>(r.false_hits),
                static_cast<long long>(r.ulp.max()));
    if (r.kernel.find(".stable") != std::string::npos) {
      EXPECT_LE(r.ulp.max(), 1);
      EXPECT_EQ(r.false_misses + r.false_hits, 0u);
    }
    // At 10^7 sizes: wrong decisions plus the worst ulp error.
    if (r.axis == "distance" && r.exponent == 7)
      far_max[r.kernel] = static_cast<std::int64_t>(r.false_misses + r.false_hits) + r.ulp.max();
  }
  EXPECT_GT(far_max["disk.fast"], far_max["disk.stable"]);
  EXPECT_GT(far_max["plane.fast"], far_max["plane.stable"]);
}

}  // namespace
}  // namespace isect
