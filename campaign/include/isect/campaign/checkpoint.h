// isect/campaign/checkpoint.h — campaigns that can be interrupted and resumed: the campaign is cut
// into units, each unit's result is written to its own file in a checkpoint directory as soon as it
// is finished (temporary file renamed into place, so a file is complete or absent), and a rerun
// with the same directory loads the finished units instead of running them again.
//
// Usage:
//   isect::campaign::FuzzOptions opt;  opt.rays = 20000;
//   isect::campaign::FuzzReport r = isect::campaign::run_fuzz_checkpointed(opt, "out/cells");
//   // killed half-way? the same call again runs only the units that have no file yet.
//
// A fuzz unit is one (variant, distribution) pair at every ISA of the campaign (the ISA comparison
// needs the scalar width in the same run), for the campaign's shard. Since every cell is a pure
// function of (seed, rays, shard, variant, ISA, distribution), loading a unit gives the same bits as
// running it: the resumed campaign equals the uninterrupted one cell for cell (tested).
#pragma once

#include <nlohmann/json.hpp>

#include <functional>
#include <string>

#include "isect/campaign/fuzz.h"

namespace isect::campaign {

/// The file name of a fuzz unit inside a checkpoint directory: "fuzz-<variant>-<dist>-<shard>of<n>.json".
std::string fuzz_unit_file(const Variant& v, gen::Dist d, int shard, int shards);

/// Runs the campaign of `options` unit by unit, loading the units `dir` already holds and writing
/// each newly finished one there (`dir` is created if needed). `options.progress` sees the cases of
/// the whole campaign, loaded units counting as done. Throws std::invalid_argument for bad options
/// or a unit file from another campaign (other seed, rays, shard, Embree flags or ISAs), naming the
/// file; std::runtime_error when a file cannot be read or written.
FuzzReport run_fuzz_checkpointed(const FuzzOptions& options, const std::string& dir);

/// The cells of several reports of one campaign that cover different cells (units), in the order
/// run_fuzz gives (kernel, ISA, distribution). Throws std::invalid_argument when a cell appears twice
/// or the reports differ in seed, rays, shard or Embree flags.
FuzzReport concatenate(const std::vector<FuzzReport>& parts);

/// A JSON value stored as a unit: returns the content of `dir/name` when it exists and parses,
/// otherwise calls `compute`, writes its result there (atomically) and returns it. For the parts
/// of a larger campaign (leaks, sweeps, timings) that are one unit each.
nlohmann::json cached_unit(const std::string& dir, const std::string& name,
                           const std::function<nlohmann::json()>& compute);

}  // namespace isect::campaign
