// isect/perf/bench.h — `isect bench`: kernels through the variant registry, timed beside the plain
// loop and Embree on the same rays, with the bandwidth probe for DRAM-sized batches.
//
// Usage:
//   isect::perf::BenchOptions opt;            // all box variants, supported ISAs, 2048 and 16M rays
//   opt.variants = {"box.slab"};
//   isect::perf::BenchResult r = isect::perf::run_bench(opt);
//   std::cout << isect::perf::format_table(r) << isect::perf::to_json(r).dump(2);
//
// Method (docs/performance.md): every rate is a median over repetitions (perf::measure); the
// kernel and the plain loop are timed side by side (perf::measure_paired) and their ratio is the
// median of the per-repetition ratios; on DRAM batches the kernel is also paired with the bandwidth
// probe (the bandwidth fraction is that median ratio); Embree is timed once per batch in the same run. Rays/s counts the rays of the batch (not the padding lanes).
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "isect/dispatch.h"
#include "isect/hit.h"
#include "isect/perf/timer.h"

namespace isect::perf {

/// Batches at least this large (in kBytesPerRay × rays) are called DRAM batches: they exceed the
/// last-level cache of any machine we run on, so they get a bandwidth fraction.
inline constexpr double kDramBatchBytes = 128.0 * 1024 * 1024;

struct BenchOptions {
  std::vector<std::string> variants;  ///< names; empty = every variant of the "box" family
  std::vector<Isa> isas;              ///< empty = every supported ISA; an unsupported one is skipped
  std::vector<std::size_t> batches = {2048, std::size_t{1} << 24};  ///< rays per batch
  std::vector<Query> queries = {Query::kClosest};  ///< closest (t), any, count; kAll is refused
  double min_time = 0.1;   ///< seconds per repetition
  int repetitions = 7;     ///< repetitions per measurement (median, p10, p90)
  std::uint64_t seed = 1;  ///< workload seed (perf/workload.h)
  bool embree = true;      ///< time Embree rtcIntersect16 where the build has it
};

/// One (variant, ISA, batch, query) measurement. Rates are rays/s.
struct BenchRow {
  std::string variant;
  std::string primitive;
  Isa isa = Isa::kScalar;
  std::size_t rays = 0;
  Query query = Query::kClosest;
  bool dram = false;
  Rate kernel;                          ///< via find_variant(variant)->trace[isa]
  Rate plain;                           ///< perf::plain_slab_rays, timed paired with the kernel
  Rate ratio_plain;                     ///< kernel / plain, per-repetition ratios
  std::optional<Rate> embree;           ///< rtcIntersect16 on the one-primitive scene
  std::optional<double> ratio_embree;   ///< kernel median / Embree median
  std::optional<double> bandwidth_fraction;  ///< DRAM batches: kernel / probe rays/s, paired, median ratio
  std::optional<Rate> probe_gb_per_s;         ///< DRAM batches: the probe as timed beside this kernel
  double hit_fraction = 0.0;            ///< share of rays the kernel reported as hits (sanity)
};

/// The bandwidth probe alone on one batch size, timed after the rows of that batch.
struct BandwidthRow {
  std::size_t rays = 0;
  Rate gb_per_s;  ///< 1e9 bytes/s of kBytesPerRay × rays
};

struct SkippedRow {
  std::string variant;
  std::string isa;
  std::string reason;
};

struct BenchResult {
  BenchOptions options;
  std::vector<BenchRow> rows;
  std::vector<BandwidthRow> bandwidth;
  std::vector<SkippedRow> skipped;
  std::string embree_status;  ///< "measured", or why the Embree column is empty
};

/// Runs the benchmark. Throws std::invalid_argument (one line, naming the option) for an unknown
/// variant, a variant outside the box family, an empty batch, Query::kAll, or bad timing options.
BenchResult run_bench(const BenchOptions& options);

/// JSON document (docs/performance.md lists the keys): schema, options, bandwidth, rows, skipped,
/// embree_status. Absent measurements are null, never zero.
nlohmann::json to_json(const BenchResult& result);

/// Human-readable table, one line per row, rates in Mrays/s.
std::string format_table(const BenchResult& result);

}  // namespace isect::perf
