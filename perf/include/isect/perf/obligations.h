// isect/perf/obligations.h — `isect bench --obligations`: what a kernel's contract costs a plain
// compiler-vectorized loop, one promise at a time, beside the hand-written kernel (box.slab against
// the plain slab loop, triangle.moller against the plain Möller–Trumbore loop).
//
// Usage:
//   isect::perf::ObligationOptions opt;        // every supported ISA, 2048 and 16M rays
//   isect::perf::ObligationResult r = isect::perf::run_obligations(opt);
//   std::cout << isect::perf::format_obligations(r) << isect::perf::obligations_json(r).dump(2);
//
// Method (docs/performance.md, docs/box.md, docs/triangle.md): on the variant's workload
// (perf/workload.h) each level of its obliged plain loop (baseline.h: SlabObligation for box.slab,
// MollerObligation for triangle.moller, SphereObligation for sphere.naive; level 0 is the textbook loop of `isect bench`, each later
// level adds one promise; triangle.moller_double's ladder is the float textbook loop, then the same
// loop in double, then the promises of triangle.moller in double) is timed paired with level 0 (measure_paired: per-repetition ratios,
// median). Then the kernel's closest query (box.slab: t, so status, t and t_exit; triangle.moller:
// and sphere.naive: t and id, so status, t, id and for spheres sub: what the top level writes; for
// sphere.naive also sphere.stable, whose target is set against the naive loop) is timed at each ISA paired with level 0
// and, separately, with the top level: "kernel / plain" is the ratio `isect bench` reports,
// "kernel / same contract" the ratio against a plain loop that keeps the promises the kernel keeps.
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

/// The variants that have an obliged plain loop.
inline constexpr const char* kObligationVariants[] = {"box.slab", "triangle.moller", "triangle.moller_double",
                                                      "sphere.naive"};

struct ObligationOptions {
  std::vector<std::string> variants = {"box.slab"};  ///< names from kObligationVariants
  std::vector<Isa> isas;  ///< empty = every supported ISA
  std::vector<std::size_t> batches = {2048, std::size_t{1} << 24};
  double min_time = 0.1;
  int repetitions = 7;
  std::uint64_t seed = 1;
  bool embree = true;  ///< also time Embree's rtcIntersect16 on the one-primitive scene, paired with level 0
};

/// One plain level on one batch. Rates are rays/s.
struct ObligationLevelRow {
  std::string variant;  ///< the kernel whose promises the level adds
  std::size_t rays = 0;
  int level = 0;           ///< 0 = the textbook loop
  std::string obligation;  ///< obligation_name of the level; triangle.moller_double's ladder: "plain" (the float
                           ///< textbook loop), "in double precision", then MollerObligation's names from kInvalidMiss
  Rate rate;               ///< this level, paired with kNone
  Rate ratio_plain;        ///< this level / kNone, per-repetition ratios (1 for kNone itself)
};

/// A kernel at one ISA on one batch, timed against one ladder.
struct ObligationKernelRow {
  std::string ladder;   ///< the variant whose obliged loop it is timed against
  std::string variant;  ///< the kernel: the ladder's variant, or sphere.stable beside sphere.naive
  std::string fields;  ///< the closest query's fields
  std::size_t rays = 0;
  Isa isa = Isa::kScalar;
  Rate rate;                 ///< the kernel, as timed beside kNone
  Rate ratio_plain;          ///< kernel / kNone
  Rate ratio_same_contract;  ///< kernel / the top level (the plain loop with every promise)
};

/// Embree (perf::EmbreeColumn, the direct path: rtcIntersect16, closest with the ladder's fields) on
/// the variant's one-primitive scene and the same batch, paired with level 0, so that any row's
/// × Embree is its ratio_plain / this ratio_plain. `status` is "measured" or why it is not (then
/// the rates are 0 and JSON has null).
struct ObligationEmbreeRow {
  std::string variant;  ///< the ladder
  std::size_t rays = 0;
  std::string status;
  Rate rate;
  Rate ratio_plain;  ///< Embree / level 0
};

struct ObligationResult {
  ObligationOptions options;
  std::vector<ObligationLevelRow> levels;
  std::vector<ObligationKernelRow> kernels;
  std::vector<ObligationEmbreeRow> embree;  ///< one per (variant, batch) when options.embree
};

/// "plain", "invalid rays miss", "invalid status", "t_exit", "zero directions".
std::string_view obligation_name(SlabObligation level);
/// "plain", "invalid rays miss", "invalid status", "id", "subnormal directions".
std::string_view obligation_name(MollerObligation level);
/// "plain", "invalid rays miss", "invalid status", "id and sub", "finite coefficients".
std::string_view obligation_name(SphereObligation level);

/// Runs the measurements. Throws std::invalid_argument (one line, naming the option) for a variant
/// without an obliged loop, no variant, an empty or zero batch list or bad timing options;
/// unsupported ISAs are left out.
ObligationResult run_obligations(const ObligationOptions& options);

/// JSON document: schema "isect.obligations/1", options, levels, kernels.
nlohmann::json obligations_json(const ObligationResult& result);

/// Human-readable table: per variant and batch the levels, then the kernel rows.
std::string format_obligations(const ObligationResult& result);

}  // namespace isect::perf
