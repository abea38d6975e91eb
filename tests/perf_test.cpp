// Tests of the timing harness (perf/): the baselines compute the right thing, measure() yields
// usable numbers, and the bench JSON carries its documented keys. Nothing here asserts a speed.
#include <gtest/gtest.h>

#include "isect/io/describe.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>

#include "isect/box.h"
#include "isect/box_block.h"
#include "isect/dispatch.h"
#include "isect/perf/baseline.h"
#include "isect/perf/bench.h"
#include "isect/perf/embree_column.h"
#include "isect/perf/timer.h"
#include "isect/perf/workload.h"

namespace isect {
namespace {

using perf::kUnitBox;

// Signed length of the part of the segment inside the box, in double (exact enough to classify
// rays whose answer is not decided within a margin of the boundary).
double inside_length(const Ray& r, const Box& b) {
  double lo = r.tnear, hi = r.tfar;
  for (int a = 0; a < 3; ++a) {
    const double o = r.org[a], d = r.dir[a];
    if (d == 0.0) {
      if (o < b.lo[a] || o > b.hi[a]) return -1.0;
      continue;
    }
    double t0 = (b.lo[a] - o) / d, t1 = (b.hi[a] - o) / d;
    if (t0 > t1) std::swap(t0, t1);
    lo = std::max(lo, t0);
    hi = std::min(hi, t1);
  }
  return hi - lo;
}

constexpr double kMargin = 1e-3;


// Workload rays followed by general random rays (origins in [-2, 3]^3, random directions,
// some starting inside, some with short segments), all away from the boundary.
RayBatch mixed_rays(std::uint64_t seed, std::size_t n_workload, std::size_t n_random) {
  std::vector<Ray> rays;
  for (std::size_t i = 0; i < n_workload; ++i) rays.push_back(perf::workload_ray(seed, i));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> pos(-2.0f, 3.0f), dir(-1.0f, 1.0f), len(0.0f, 6.0f);
  while (rays.size() < n_workload + n_random) {
    Ray r;
    r.org = {pos(rng), pos(rng), pos(rng)};
    r.dir = {dir(rng), dir(rng), dir(rng)};
    r.tnear = 0.0f;
    r.tfar = len(rng);
    if (std::fabs(inside_length(r, kUnitBox)) > kMargin) rays.push_back(r);
  }
  RayBatch b(rays.size());
  for (std::size_t i = 0; i < rays.size(); ++i) b.set(i, rays[i]);
  return b;
}

TEST(PerfWorkload, AboutHalfTheRaysHitWithMargin) {
  const std::uint64_t seed = 11;
  const std::size_t n = 20000;
  std::size_t hits = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Ray r = perf::workload_ray(seed, i);
    const double len = inside_length(r, kUnitBox);
    const bool built_hit = perf::workload_ray_hits(seed, i);
    ASSERT_GT(std::fabs(len), kMargin) << "seed " << seed << " ray " << i << ": " << io::describe(r);
    ASSERT_EQ(len > 0.0, built_hit) << "seed " << seed << " ray " << i << ": " << io::describe(r);
    hits += built_hit ? 1 : 0;
  }
  const double f = static_cast<double>(hits) / n;
  EXPECT_GT(f, 0.45) << "seed " << seed;
  EXPECT_LT(f, 0.55) << "seed " << seed;
}

TEST(PerfWorkload, BatchIsPrefixOfLargerBatch) {
  const RayBatch a = perf::make_rays(100, 3), b = perf::make_rays(1000, 3);
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Ray ra = a.get(i), rb = b.get(i);
    ASSERT_EQ(ra.org, rb.org) << "ray " << i;
    ASSERT_EQ(ra.dir, rb.dir) << "ray " << i;
  }
  EXPECT_NE(perf::make_rays(1, 3).get(0).org, perf::make_rays(1, 4).get(0).org);
}

TEST(PerfBaseline, PlainSlabAgreesWithRegisteredRobustKernel) {
  const std::uint64_t seed = 0x5eed;
  const RayBatch rays = mixed_rays(seed, 3000, 3000);
  AlignedVector<float> t(rays.padded_size());
  AlignedVector<std::int32_t> status(rays.padded_size());
  perf::plain_slab_rays(rays, kUnitBox, t.data(), status.data());

  const Variant* v = find_variant("box.slab_robust");
  ASSERT_NE(v, nullptr) << "box.slab_robust is not registered";
  const Scene scene = perf::unit_scene(PrimitiveType::kBox);
  int isas_checked = 0;
  for (Isa isa : kAllIsas) {
    if (!isa_supported(isa) || v->trace[static_cast<int>(isa)] == nullptr) continue;
    ++isas_checked;
    TraceResult out;
    v->trace[static_cast<int>(isa)](scene, rays, TraceRequest{Query::kClosest, kFieldT}, out);
    ASSERT_GE(out.hits.status.size(), rays.size());
    for (std::size_t i = 0; i < rays.size(); ++i) {
      const bool kernel_hit = out.hits.status[i] == kHit;
      ASSERT_EQ(status[i] == 1, kernel_hit)
          << "seed " << seed << " ray " << i << " isa " << isa_name(isa) << ": " << io::describe(rays.get(i));
      if (kernel_hit) {  // both are the entry point; the margin keeps them far from any tie
        ASSERT_NEAR(t[i], out.hits.t[i], 1e-4f * std::max(1.0f, t[i])) << "seed " << seed << " ray " << i;
      }
    }
  }
  EXPECT_GT(isas_checked, 0);
}

TEST(PerfBaseline, PlainSlabMatchesExactClassification) {
  const std::uint64_t seed = 77;
  const RayBatch rays = mixed_rays(seed, 1000, 5000);
  AlignedVector<std::int32_t> status(rays.padded_size(), -7), status_only(rays.padded_size(), -7);
  AlignedVector<float> t(rays.padded_size());
  perf::plain_slab_rays(rays, kUnitBox, t.data(), status.data());
  perf::plain_slab_rays(rays, kUnitBox, nullptr, status_only.data());
  for (std::size_t i = 0; i < rays.padded_size(); ++i) {
    if (i >= rays.size()) {  // padding lanes are invalid rays
      ASSERT_EQ(status[i], 0) << "padding lane " << i;
      continue;
    }
    const Ray r = rays.get(i);
    ASSERT_EQ(status[i] == 1, inside_length(r, kUnitBox) > 0.0) << "seed " << seed << " ray " << i << ": " << io::describe(r);
    ASSERT_EQ(status[i], status_only[i]) << "seed " << seed << " ray " << i;
    if (status[i] == 1) {
      const Ray q = r;
      const glm::vec3 p = q.org + t[i] * q.dir;
      // The entry point lies on the box (within float error) or is the origin when it starts inside.
      for (int a = 0; a < 3; ++a) {
        ASSERT_GE(p[a], -1e-4f) << "seed " << seed << " ray " << i;
        ASSERT_LE(p[a], 1.0f + 1e-4f) << "seed " << seed << " ray " << i;
      }
    }
  }
}

TEST(PerfBaseline, PlainBoxesFindsNearestHit) {
  const std::uint64_t seed = 2024;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> pos(-4.0f, 4.0f), ext(0.05f, 1.5f), dir(-1.0f, 1.0f);
  int checked = 0, hits = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const std::size_t m = 1 + trial % 70;
    std::vector<Box> boxes(m);
    perf::BoxArray arr(m);
    for (std::size_t j = 0; j < m; ++j) {
      const glm::vec3 lo{pos(rng), pos(rng), pos(rng)};
      boxes[j] = Box{lo, lo + glm::vec3(ext(rng), ext(rng), ext(rng))};
      arr.set(j, boxes[j]);
    }
    Ray r;
    r.org = {pos(rng) * 2.0f, pos(rng) * 2.0f, pos(rng) * 2.0f};
    r.dir = {dir(rng), dir(rng), dir(rng)};
    // Expected: the smallest entry distance, in double, among clearly hit boxes; skip the trial if
    // any box is undecided within the margin or two entries are too close to order.
    bool decided = true;
    std::vector<std::pair<double, std::size_t>> entries;
    for (std::size_t j = 0; j < m; ++j) {
      const double len = inside_length(r, boxes[j]);
      if (std::fabs(len) <= kMargin) decided = false;
      if (len > 0.0) {
        double lo = r.tnear;
        for (int a = 0; a < 3; ++a) {
          const double d = r.dir[a];
          const double t0 = (boxes[j].lo[a] - r.org[a]) / d, t1 = (boxes[j].hi[a] - r.org[a]) / d;
          lo = std::max(lo, std::min(t0, t1));
        }
        entries.push_back({lo, j});
      }
    }
    std::sort(entries.begin(), entries.end());
    if (entries.size() >= 2 && entries[1].first - entries[0].first < kMargin) decided = false;
    if (!decided) continue;
    ++checked;
    const perf::NearestBox got = perf::plain_slab_boxes(r, arr);
    if (entries.empty()) {
      ASSERT_EQ(got.index, -1) << "seed " << seed << " trial " << trial << ": " << io::describe(r);
    } else {
      ++hits;
      ASSERT_EQ(got.index, static_cast<std::int32_t>(entries[0].second))
          << "seed " << seed << " trial " << trial << ": " << io::describe(r);
      ASSERT_NEAR(got.t, entries[0].first, 1e-4 * std::max(1.0, entries[0].first)) << "seed " << seed << " trial " << trial;
    }
  }
  EXPECT_GT(checked, 200);
  EXPECT_GT(hits, 20);
}

TEST(PerfBaseline, PlainBlockAgreesWithRegisteredBlockKernel) {
  const std::uint64_t seed = 31337;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> pos(-4.0f, 4.0f), ext(0.05f, 1.5f), dir(-1.0f, 1.0f);
  int compared = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const std::size_t m = 1 + trial % 70;
    std::vector<Box> boxes(m);
    perf::BoxArray arr(m);
    for (std::size_t j = 0; j < m; ++j) {
      const glm::vec3 lo{pos(rng), pos(rng), pos(rng)};
      boxes[j] = Box{lo, lo + glm::vec3(ext(rng), ext(rng), ext(rng))};
      arr.set(j, boxes[j]);
    }
    Ray r;
    r.org = {pos(rng) * 2.0f, pos(rng) * 2.0f, pos(rng) * 2.0f};
    r.dir = {dir(rng), dir(rng), dir(rng)};
    AlignedVector<float> t_plain(arr.padded_size());
    std::vector<std::uint32_t> w_plain(arr.padded_size() / 32 + 1);
    perf::plain_slab_block(r, arr, t_plain.data(), w_plain.data());
    const BoxBlock block(boxes);
    for (Isa isa : kAllIsas) {
      if (!isa_supported(isa)) continue;
      AlignedVector<float> t(block.padded_size());
      std::vector<std::uint32_t> w(block.padded_size() / 32 + 1);
      box_block_function(true, isa)(r, block.view(), t.data(), w.data());
      for (std::size_t j = 0; j < m; ++j) {
        if (std::fabs(inside_length(r, boxes[j])) <= kMargin) continue;
        const bool hp = (w_plain[j / 32] >> (j % 32)) & 1u, hk = (w[j / 32] >> (j % 32)) & 1u;
        ASSERT_EQ(hp, hk) << "seed " << seed << " trial " << trial << " box " << j << " isa " << isa_name(isa)
                          << ": " << io::describe(r);
        if (hp) {
          ASSERT_NEAR(t_plain[j], t[j], 1e-4f * std::max(1.0f, t[j])) << "seed " << seed << " trial " << trial;
        }
        ++compared;
      }
    }
    for (std::size_t j = m; j < arr.padded_size(); ++j)
      ASSERT_EQ((w_plain[j / 32] >> (j % 32)) & 1u, 0u) << "padding box " << j << " hit";
  }
  EXPECT_GT(compared, 1000);
}

TEST(PerfBaseline, BoxRowIsHitAtBoxZero) {
  for (std::size_t m : {4u, 8u, 16u, 64u}) {
    const perf::NearestBox h = perf::plain_slab_boxes(perf::box_row_ray(), perf::box_row(m));
    EXPECT_EQ(h.index, 0) << "m " << m;
    EXPECT_FLOAT_EQ(h.t, 1.0f) << "m " << m;  // from x = −1 to the face x = 0 at unit speed
  }
}

TEST(PerfProbe, ReadsEveryInputLane) {
  const RayBatch rays = perf::make_rays(1000, 5);
  AlignedVector<float> f(rays.padded_size());
  AlignedVector<std::int32_t> k(rays.padded_size(), -1);
  perf::stream_probe(rays, f.data(), k.data());
  for (std::size_t i = 0; i < rays.padded_size(); ++i) {
    const float expect = ((rays.org(0)[i] + rays.org(1)[i]) + (rays.org(2)[i] + rays.dir(0)[i])) +
                         ((rays.dir(1)[i] + rays.dir(2)[i]) + (rays.tnear()[i] + rays.tfar()[i]));
    ASSERT_EQ(f[i], expect) << "lane " << i;
    ASSERT_EQ(k[i], expect > 0.0f ? 1 : 0) << "lane " << i;
  }
}

TEST(PerfTimer, MeasureGivesPositiveFiniteMedians) {
  volatile double sink = 0.0;
  std::vector<double> data(4096, 1.0);
  const perf::Measurement m = perf::measure(
      [&] {
        double s = 0.0;
        for (double x : data) s += x;
        sink = sink + s;
      },
      0.005, 5);
  EXPECT_EQ(m.repetitions, 5);
  EXPECT_EQ(m.samples.size(), 5u);
  EXPECT_GE(m.calls_per_repetition, 1);
  EXPECT_TRUE(std::isfinite(m.calls_per_s.median));
  EXPECT_GT(m.calls_per_s.median, 0.0);
  EXPECT_LE(m.calls_per_s.p10, m.calls_per_s.median);
  EXPECT_LE(m.calls_per_s.median, m.calls_per_s.p90);
  const perf::Rate r = m.scaled(4096.0);
  EXPECT_DOUBLE_EQ(r.median, m.calls_per_s.median * 4096.0);
}

TEST(PerfTimer, RepetitionLastsAtLeastMinTime) {
  // A call of known least duration: no repetition may be shorter than min_time, and no rate can
  // exceed one call per 2 ms.
  auto sleepy = [] {
    perf::Timer t;
    while (t.seconds() < 0.002) {
    }
  };
  const perf::Measurement m = perf::measure(sleepy, 0.02, 3);
  ASSERT_EQ(m.seconds.size(), 3u);
  for (double s : m.seconds) EXPECT_GE(s, 0.02);
  for (double r : m.samples) EXPECT_LE(r, 1.0 / 0.002);
}

TEST(PerfTimer, PairedRatioComparesTheTwo) {
  auto spin = [](double seconds) {
    return [seconds] {
      perf::Timer t;
      while (t.seconds() < seconds) {
      }
    };
  };
  // a takes a quarter of b's time: about 4× the rate. Load on a shared machine stretches both
  // (a preempted call lasts a time slice), so only the direction is checked (the test runs alone:
  // RUN_SERIAL in tests/CMakeLists.txt).
  const perf::PairedMeasurement p = perf::measure_paired(spin(0.0002), spin(0.0008), 0.05, 7);
  EXPECT_GT(p.ratio.median, 1.0);
  EXPECT_EQ(p.a.samples.size(), 7u);
  EXPECT_EQ(p.b.samples.size(), 7u);
}

TEST(PerfTimer, RejectsBadArguments) {
  auto noop = [] {};
  EXPECT_THROW(perf::measure(noop, 0.0, 3), std::invalid_argument);
  EXPECT_THROW(perf::measure(noop, std::nan(""), 3), std::invalid_argument);
  EXPECT_THROW(perf::measure(noop, 0.01, 0), std::invalid_argument);
  EXPECT_THROW(perf::measure_paired(noop, noop, -1.0, 3), std::invalid_argument);
}

TEST(PerfTimer, SummarizeUsesOrderStatistics) {
  const perf::Rate r = perf::summarize({11, 3, 7, 1, 9, 5, 2, 4, 6, 8, 10});
  EXPECT_DOUBLE_EQ(r.median, 6.0);
  EXPECT_DOUBLE_EQ(r.p10, 2.0);
  EXPECT_DOUBLE_EQ(r.p90, 10.0);
  const perf::Rate e = perf::summarize({});
  EXPECT_EQ(e.median, 0.0);
}

TEST(PerfBench, JsonHasDocumentedKeys) {
  perf::BenchOptions o;
  o.variants = {"box.slab", "box.slab_robust"};
  o.batches = {512};
  o.queries = {Query::kClosest, Query::kAny};
  o.min_time = 0.002;
  o.repetitions = 3;
  const perf::BenchResult r = perf::run_bench(o);
  const nlohmann::json j = perf::to_json(r);
  for (const char* key : {"schema", "options", "bytes_per_ray", "embree_status", "bandwidth", "rows", "skipped"})
    EXPECT_TRUE(j.contains(key)) << "missing top-level key " << key;
  EXPECT_EQ(j["schema"], "isect.bench/1");
  ASSERT_FALSE(j["rows"].empty());
  std::size_t supported = 0;
  for (Isa isa : kAllIsas) supported += isa_supported(isa) ? 1 : 0;
  EXPECT_EQ(r.rows.size() + r.skipped.size(), 2 * 2 * supported);
  for (const auto& row : j["rows"]) {
    for (const char* key : {"variant", "primitive", "isa", "width", "rays", "query", "dram", "kernel_rays_per_s",
                            "plain_rays_per_s", "ratio_plain", "embree_rays_per_s", "ratio_embree",
                            "bandwidth_fraction", "probe_gb_per_s", "hit_fraction"})
      ASSERT_TRUE(row.contains(key)) << "row missing key " << key << ": " << row.dump();
    for (const char* rate : {"kernel_rays_per_s", "plain_rays_per_s", "ratio_plain"}) {
      const double med = row[rate]["median"];
      EXPECT_TRUE(std::isfinite(med) && med > 0.0) << rate << " in " << row.dump();
    }
    EXPECT_EQ(row["rays"], 512);
    EXPECT_FALSE(row["dram"].get<bool>());
    EXPECT_TRUE(row["bandwidth_fraction"].is_null());  // only DRAM batches have one
    EXPECT_TRUE(row["probe_gb_per_s"].is_null());
    // The kernel sees the same workload as the generator's own hit flags: about half hit.
    const double hf = row["hit_fraction"];
    EXPECT_GT(hf, 0.35) << row.dump();
    EXPECT_LT(hf, 0.65) << row.dump();
    EXPECT_EQ(row["embree_rays_per_s"].is_null(), r.embree_status != "measured");
  }
  const std::string table = perf::format_table(r);
  EXPECT_NE(table.find("box.slab_robust"), std::string::npos);
}

TEST(PerfBench, RejectsBadOptions) {
  perf::BenchOptions o;
  o.variants = {"box.nonexistent"};
  o.batches = {64};
  try {
    perf::run_bench(o);
    FAIL() << "unknown variant accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("box.nonexistent"), std::string::npos) << e.what();
  }
  perf::BenchOptions z;
  z.variants = {"box.slab"};
  z.batches = {0};
  EXPECT_THROW(perf::run_bench(z), std::invalid_argument);
  perf::BenchOptions q;
  q.variants = {"box.slab"};
  q.batches = {64};
  q.queries = {Query::kAll};
  EXPECT_THROW(perf::run_bench(q), std::invalid_argument);
}

TEST(PerfEmbree, AgreesWithPlainLoopAwayFromBoundary) {
  const perf::EmbreeColumn e = perf::EmbreeColumn::create();
  if (!e.available()) GTEST_SKIP() << "Embree column unavailable: " << e.status();
  const std::uint64_t seed = 99;
  const RayBatch rays = mixed_rays(seed, 2000, 2000);
  AlignedVector<float> t(rays.padded_size()), te(rays.padded_size());
  AlignedVector<std::int32_t> s(rays.padded_size()), se(rays.padded_size());
  perf::plain_slab_rays(rays, kUnitBox, t.data(), s.data());
  e.trace(rays, te.data(), se.data());
  for (std::size_t i = 0; i < rays.size(); ++i) {
    ASSERT_EQ(s[i], se[i]) << "seed " << seed << " ray " << i << ": " << io::describe(rays.get(i));
    if (s[i] == 1) {
      ASSERT_NEAR(t[i], te[i], 1e-4f * std::max(1.0f, t[i])) << "seed " << seed << " ray " << i;
    }
  }
}

}  // namespace
}  // namespace isect
