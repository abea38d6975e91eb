// isect/perf/bench.h — `isect bench`: kernels through the variant registry, timed beside the plain
// loop of their family and Embree on the same rays, with the bandwidth probe for DRAM-sized batches.
//
// Usage:
//   isect::perf::BenchOptions opt;            // all box variants, supported ISAs, 2048 and 16M rays
//   opt.variants = {"box.slab", "triangle.moller"};
//   opt.queries = {isect::perf::BenchQuery::kClosest, isect::perf::BenchQuery::kAny};
//   isect::perf::BenchResult r = isect::perf::run_bench(opt);
//   std::cout << isect::perf::format_table(r) << isect::perf::to_json(r).dump(2);
//
// Method (docs/performance.md): every rate is a median over repetitions (perf::measure); the
// kernel, the plain loop of its family and Embree are timed side by side (perf::measure_group)
// and their ratios are the medians of the per-repetition ratios; on DRAM batches the kernel is
// also paired with the bandwidth probe (the bandwidth fraction is that median ratio). Rays/s counts the rays of the batch (not the
// padding lanes). Each primitive type is timed on its own workload (perf/workload.h: about half
// the rays hit its one primitive).
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "isect/dispatch.h"
#include "isect/hit.h"
#include "isect/perf/embree_column.h"
#include "isect/perf/timer.h"

namespace isect::perf {

/// Batches at least this large (in kBytesPerRay × rays) are called DRAM batches: they exceed the
/// last-level cache of any machine we run on, so they get a bandwidth fraction.
inline constexpr double kDramBatchBytes = 128.0 * 1024 * 1024;

/// What a row times: the query mode and the hit fields asked for.
enum class BenchQuery {
  kClosest,     ///< closest hit with BenchOptions::closest_fields (default t and id)
  kClosestAll,  ///< closest hit with every field: t, id, normal, uv
  kAny,         ///< occlusion: the hit flag only
  kCount,       ///< number of hits
};
inline constexpr BenchQuery kAllBenchQueries[] = {BenchQuery::kClosest, BenchQuery::kClosestAll, BenchQuery::kAny,
                                                  BenchQuery::kCount};
/// "closest", "closest-all", "any", "count".
std::string_view bench_query_name(BenchQuery q);
/// Parses a name of bench_query_name(); nullopt for anything else.
std::optional<BenchQuery> parse_bench_query(std::string_view name);
/// The registry request a query makes (closest_fields for kClosest).
TraceRequest bench_request(BenchQuery q, Fields closest_fields);

/// The plain compiler-vectorized loop a variant is compared with (perf/baseline.h).
/// kNone: the type has a workload but no plain loop (its rows have no plain rate or ratio).
enum class Baseline { kSlab, kMoller, kMollerQuad, kNaiveSphere, kDisk, kPlane, kNone };
/// "plain_slab_rays", "plain_moller_rays", "plain_moller_quad_rays", "plain_sphere_rays",
/// "plain_disk_rays", "plain_plane_rays", "none".
std::string_view baseline_name(Baseline b);
/// kSlab for the box family's types, kMoller for triangles, kMollerQuad for quads, kNaiveSphere
/// for spheres, kDisk for disks, kPlane for planes, kNone for the other quadric shapes.
Baseline baseline_for(PrimitiveType type);

/// What run_bench reports to BenchOptions::progress.
struct BenchStep {
  std::size_t done = 0;   ///< rows finished
  std::size_t total = 0;  ///< rows the run times (the rows of BenchResult), known before the first
  std::string variant;    ///< the row about to be timed (empty on the final call)
  Isa isa = Isa::kScalar;
  std::size_t rays = 0;
  BenchQuery query = BenchQuery::kClosest;
};

struct BenchOptions {
  std::vector<std::string> variants;  ///< names; empty = every variant of the "box" family
  std::vector<Isa> isas;              ///< empty = every supported ISA; an unsupported one is skipped
  std::vector<std::size_t> batches = {2048, std::size_t{1} << 24};  ///< rays per batch
  std::vector<BenchQuery> queries = {BenchQuery::kClosest};
  Fields closest_fields = kFieldT | kFieldId;  ///< fields of BenchQuery::kClosest (not empty)
  double min_time = 0.1;   ///< seconds per repetition
  int repetitions = 7;     ///< repetitions per measurement (median, p10, p90)
  std::uint64_t seed = 1;  ///< workload seed (perf/workload.h)
  bool embree = true;      ///< time Embree rtcIntersect16 / rtcOccluded16 where the build has it
  /// How triangles and quads reach Embree (embree_column.h); the box family always uses the oracle.
  EmbreePath embree_path = EmbreePath::kDirect;
  /// Optional: called as each row starts (BenchStep: rows finished, rows in all, the row) and
  /// once after the last (done == total, empty variant).
  std::function<void(const BenchStep&)> progress;
};

/// One (variant, ISA, batch, query) measurement. Rates are rays/s.
struct BenchRow {
  std::string variant;
  std::string primitive;
  Isa isa = Isa::kScalar;
  std::size_t rays = 0;
  BenchQuery query = BenchQuery::kClosest;
  Fields fields = 0;                    ///< the hit fields the kernel was asked for
  Baseline baseline = Baseline::kSlab;  ///< the plain loop of the variant's family
  bool dram = false;
  Rate kernel;                          ///< via find_variant(variant)->trace[isa]
  std::optional<Rate> plain;            ///< the baseline loop, timed paired with the kernel (none for kNone)
  std::optional<Rate> ratio_plain;      ///< kernel / plain, per-repetition ratios (none for kNone)
  std::optional<Rate> embree;           ///< Embree on the one-primitive scene of the variant's type,
                                        ///< timed in the same group as the kernel
  std::optional<double> ratio_embree;   ///< kernel / Embree: median of the per-repetition ratios
  std::string embree_call;              ///< "rtcIntersect16" or "rtcOccluded16" (empty without Embree)
  std::string embree_path;              ///< "oracle" or "direct" (empty without Embree)
  std::optional<double> bandwidth_fraction;  ///< DRAM batches: kernel / probe rays/s, paired, median ratio
  std::optional<Rate> probe_gb_per_s;         ///< DRAM batches: the probe as timed beside this kernel
  /// kAny rows, when kClosestAll is timed too: this kernel's occlusion rays/s over its closest
  /// rays/s with every field, the two paired directly (per-repetition ratios).
  std::optional<Rate> ratio_closest_all;
  double hit_fraction = 0.0;            ///< share of rays the kernel reported as hits (sanity)
  /// The variant whose cost this one is held to (cost_reference()), empty if none or not built for
  /// this ISA; when set it is timed in the row's group on the same rays, query and fields.
  std::string reference;
  std::optional<Rate> ratio_reference;  ///< kernel / reference, per-repetition ratios (null without)
};

/// The variant a variant's cost is compared with in the targets: `triangle.watertight` →
/// `triangle.moller`, `sphere.stable` → `sphere.naive`, `<shape>.stable` → `<shape>.fast`; empty for
/// the others (and when that variant is not registered).
std::string cost_reference(std::string_view variant);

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
/// variant, an empty batch, empty closest_fields, or bad timing options.
BenchResult run_bench(const BenchOptions& options);

/// JSON document (docs/performance.md lists the keys): schema, options, bandwidth, rows, skipped,
/// embree_status. Absent measurements are null, never zero.
nlohmann::json to_json(const BenchResult& result);

/// Human-readable table, one line per row, rates in Mrays/s.
std::string format_table(const BenchResult& result);

/// "t,id,normal,uv" style list of a field set.
std::string fields_name(Fields f);

}  // namespace isect::perf
