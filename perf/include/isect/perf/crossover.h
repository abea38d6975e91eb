// isect/perf/crossover.h — `isect bench --crossover`: brute force through the registry against
// Embree's BVH over the same triangles, for growing scenes, and the scene size where Embree wins.
//
// Usage:
//   isect::perf::CrossoverOptions opt;        // triangle.watertight, widest ISA, M = 1 … 4096
//   isect::perf::CrossoverResult r = isect::perf::run_crossover(opt);
//   std::cout << isect::perf::format_crossover(r) << isect::perf::crossover_json(r).dump(2);
//
// Method (docs/performance.md): the scene of M triangles is perf::crossover_triangles(M, seed) (in
// the unit box, total area about constant), the rays are the box workload (make_rays: half aimed
// into the unit box). Brute force is the variant's registry entry point on a scene holding the M
// triangles (every ray against every triangle, closest hit with t and id); Embree is an
// EmbreeColumn over the same triangles (native triangle geometry, RTC_SCENE_FLAG_NONE, build
// quality medium, rtcIntersect16, closest hit with t and primID copied out; build time not
// counted). Both are timed side by side (measure_paired): the ratio is the median of the
// per-repetition ratios brute / Embree. The crossover is the first M of the list at which that
// median ratio drops below 1, and an estimate between the two sizes around it (log-log
// interpolation of the ratio).
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "isect/dispatch.h"
#include "isect/perf/embree_column.h"
#include "isect/perf/timer.h"

namespace isect::perf {

struct CrossoverOptions {
  std::vector<std::string> variants = {"triangle.watertight"};  ///< triangle-family variants (primitive triangle)
  std::vector<Isa> isas;                                      ///< empty = best_isa()
  std::vector<std::size_t> sizes = {1, 16, 256, 4096};        ///< M, triangles per scene
  std::size_t rays = 2048;                                    ///< rays per call
  double min_time = 0.1;
  int repetitions = 7;
  std::uint64_t seed = 1;  ///< seeds both the rays and the triangles
  bool embree = true;      ///< false: brute force only, no ratios and no crossover
  EmbreePath embree_path = EmbreePath::kDirect;
};

/// One (variant, ISA, M) measurement. Rates are rays/s.
struct CrossoverRow {
  std::string variant;
  Isa isa = Isa::kScalar;
  std::size_t m = 0;
  Rate brute;                          ///< registry brute force, paired with Embree
  std::optional<Rate> embree;          ///< Embree's BVH, paired with brute force
  std::optional<Rate> ratio;           ///< brute / Embree, per-repetition ratios
  double brute_hit_fraction = 0.0;     ///< share of rays brute force reported hit
  std::optional<double> agreement;     ///< share of rays on which both say hit / miss alike (and the same id)
};

/// The crossover of one (variant, ISA).
struct Crossover {
  std::string variant;
  Isa isa = Isa::kScalar;
  std::optional<std::size_t> first_m;  ///< first M where Embree's rays/s exceed brute force's; none if never
  std::optional<double> estimate;      ///< log-log interpolation of the ratio to 1 between the sizes around it
};

struct CrossoverResult {
  CrossoverOptions options;
  std::vector<CrossoverRow> rows;
  std::vector<Crossover> crossovers;
  std::string embree_status;  ///< "measured", or why there is no Embree column
};

/// Runs the comparison. Throws std::invalid_argument (one line, naming the option) for an unknown
/// or non-triangle variant, an unsupported ISA, an empty or zero size list, zero rays, or bad
/// timing options.
CrossoverResult run_crossover(const CrossoverOptions& options);

/// JSON document: schema "isect.crossover/1", options, rows, crossovers, embree_status (absent
/// measurements are null).
nlohmann::json crossover_json(const CrossoverResult& result);

/// Human-readable table, one line per row, then one line per crossover.
std::string format_crossover(const CrossoverResult& result);

}  // namespace isect::perf
