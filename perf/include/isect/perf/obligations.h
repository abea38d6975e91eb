// isect/perf/obligations.h — `isect bench --obligations`: what box.slab's contract costs a plain
// compiler-vectorized loop, one promise at a time, beside the hand-written kernel.
//
// Usage:
//   isect::perf::ObligationOptions opt;        // every supported ISA, 2048 and 16M rays
//   isect::perf::ObligationResult r = isect::perf::run_obligations(opt);
//   std::cout << isect::perf::format_obligations(r) << isect::perf::obligations_json(r).dump(2);
//
// Method (docs/performance.md, docs/box.md): on the box workload (perf/workload.h) each level of
// plain_slab_obliged_rays (baseline.h SlabObligation: the plain loop, then invalid rays miss, are
// reported invalid, t_exit is written, zero directions give no NaN) is timed paired with level
// kNone, the textbook loop of `isect bench` (measure_paired: per-repetition ratios, median). Then
// box.slab's closest query with t (status, t and t_exit: what the top level writes) is timed at
// each ISA paired with kNone and, separately, with the top level: "kernel / plain" is the ratio
// `isect bench` reports, "kernel / same contract" the ratio against a plain loop that keeps the
// promises the kernel keeps.
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "isect/dispatch.h"
#include "isect/perf/baseline.h"
#include "isect/perf/timer.h"

namespace isect::perf {

struct ObligationOptions {
  std::vector<Isa> isas;  ///< empty = every supported ISA
  std::vector<std::size_t> batches = {2048, std::size_t{1} << 24};
  double min_time = 0.1;
  int repetitions = 7;
  std::uint64_t seed = 1;
};

/// One plain level on one batch. Rates are rays/s.
struct ObligationLevelRow {
  std::size_t rays = 0;
  SlabObligation level = SlabObligation::kNone;
  Rate rate;               ///< this level, paired with kNone
  Rate ratio_plain;        ///< this level / kNone, per-repetition ratios (1 for kNone itself)
};

/// box.slab at one ISA on one batch.
struct ObligationKernelRow {
  std::size_t rays = 0;
  Isa isa = Isa::kScalar;
  Rate rate;                 ///< the kernel, as timed beside kNone
  Rate ratio_plain;          ///< kernel / kNone
  Rate ratio_same_contract;  ///< kernel / kZeroDirection (the plain loop with every promise)
};

struct ObligationResult {
  ObligationOptions options;
  std::vector<ObligationLevelRow> levels;
  std::vector<ObligationKernelRow> kernels;
};

/// "plain", "invalid rays miss", "invalid status", "t_exit", "zero directions".
std::string_view obligation_name(SlabObligation level);

/// Runs the measurements. Throws std::invalid_argument (one line, naming the option) for an empty
/// or zero batch list or bad timing options; unsupported ISAs are left out.
ObligationResult run_obligations(const ObligationOptions& options);

/// JSON document: schema "isect.obligations/1", options, levels, kernels.
nlohmann::json obligations_json(const ObligationResult& result);

/// Human-readable table: the levels of each batch, then the kernel rows.
std::string format_obligations(const ObligationResult& result);

}  // namespace isect::perf
