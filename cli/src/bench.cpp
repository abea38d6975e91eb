// `isect bench`: times kernels through the variant registry beside the plain compiler-vectorized
// loop and Embree (isect::perf::run_bench); the table on stdout, the JSON document with --json.
//
// The method and the JSON keys are in docs/performance.md. Every flag is checked before timing
// starts; nothing is printed or written unless the whole run succeeds.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.h"
#include "isect/dispatch.h"
#include "isect/perf/bench.h"
#include "output.h"
#include "select.h"

namespace isect::cli {
namespace {

constexpr OptionSpec kBenchOptions[] = {
    {"--kernel", "K[,K...]", "box-family variant names, or all (default: all)"},
    {"--isa", "ISA[,ISA...]", "scalar | sse4 | avx2 | avx512 | auto | all (default: all supported)"},
    {"--batch", "N[,N...]", "rays per batch (default: 2048,16777216)"},
    {"--query", "Q[,Q...]", "closest | any | count | all = the three (default: closest)"},
    {"--reps", "R", "timed repetitions per measurement; the median is reported (default: 7)"},
    {"--min-time", "S", "seconds per repetition (default: 0.1)"},
    {"--seed", "S", "workload seed (default: 1)"},
    {"--no-embree", "", "leave out the Embree column"},
    {"--json", "FILE", "write the JSON document here (replaced only on success)"},
};

std::vector<std::string> select_bench_kernels(std::string_view text) {
  std::vector<std::string> out;
  for (std::string_view item : split_list("--kernel", text)) {
    if (item == "all") return {};  // run_bench's own default: every box-family variant
    const Variant* v = find_variant(item);
    if (v == nullptr) throw UsageError("--kernel: unknown kernel '" + std::string(item) + "' (see 'isect list')");
    if (v->family != "box")
      throw UsageError("--kernel: " + std::string(item) + " is in the " + std::string(v->family) +
                       " family; bench times box-family variants only");
    bool seen = false;
    for (const std::string& s : out) seen = seen || s == item;
    if (!seen) out.emplace_back(item);
  }
  return out;
}

std::vector<Query> select_queries(std::string_view text) {
  // "all" here means every query the benchmark times; the all-hits query itself is not timed.
  bool want[3] = {};
  constexpr Query kTimed[3] = {Query::kClosest, Query::kAny, Query::kCount};
  for (std::string_view item : split_list("--query", text)) {
    bool matched = false;
    for (int k = 0; k < 3; ++k)
      if (item == "all" || item == query_name(kTimed[k])) want[k] = matched = true;
    if (!matched)
      throw UsageError("--query: unknown query '" + std::string(item) + "' (expected closest, any, count or all)");
  }
  std::vector<Query> out;
  for (int k = 0; k < 3; ++k)
    if (want[k]) out.push_back(kTimed[k]);
  return out;
}

std::vector<std::size_t> select_batches(std::string_view text) {
  constexpr std::uint64_t kMaxBatch = std::uint64_t{1} << 30;
  std::vector<std::size_t> out;
  for (std::string_view item : split_list("--batch", text)) {
    const auto n = static_cast<std::size_t>(parse_integer("--batch", item, 1, kMaxBatch));
    bool seen = false;
    for (std::size_t b : out) seen = seen || b == n;
    if (!seen) out.push_back(n);
  }
  return out;
}

double parse_seconds(std::string_view option, std::string_view text) {
  const std::string s(text);
  char* end = nullptr;
  errno = 0;
  const double v = s.empty() ? 0.0 : std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v) || !(v > 0.0) || v > 3600.0)
    throw UsageError(std::string(option) + ": '" + s + "' is not a number of seconds in (0, 3600]");
  return v;
}

int run_bench_command(const Args& args) {
  perf::BenchOptions opt;
  opt.variants = select_bench_kernels(args.value_or("--kernel", "all"));
  const IsaSelection isas = select_isas("--isa", args.value_or("--isa", "all"));
  opt.isas = isas.isas;
  if (const auto b = args.value("--batch")) opt.batches = select_batches(*b);
  opt.queries = select_queries(args.value_or("--query", "closest"));
  opt.repetitions = static_cast<int>(parse_integer("--reps", args.value_or("--reps", "7"), 1, 1000));
  if (const auto t = args.value("--min-time")) opt.min_time = parse_seconds("--min-time", *t);
  opt.seed = parse_integer("--seed", args.value_or("--seed", "1"), 0, UINT64_MAX);
  opt.embree = !args.has("--no-embree");
  const auto json_path = output_file_option(args, "--json");
  for (Isa isa : isas.skipped)
    std::fprintf(stderr, "isect bench: skipping %s (not supported on this CPU)\n", std::string(isa_name(isa)).c_str());

  // run_bench reports no progress, so the line says only what is being timed.
  Progress line;
  line.step("bench: timing " +
            (opt.variants.empty() ? std::string("every box kernel") : std::to_string(opt.variants.size()) + " kernels") +
            " x " + std::to_string(opt.isas.size()) +
            " ISAs x " + std::to_string(opt.batches.size()) + " batches x " + std::to_string(opt.queries.size()) +
            " queries");
  perf::BenchResult result;
  try {
    result = perf::run_bench(opt);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  line.clear();
  const std::string table = perf::format_table(result);
  if (json_path) write_output(json_path, perf::to_json(result).dump(2) + "\n");
  write_output(std::nullopt, table);
  return kExitOk;
}

}  // namespace

const Command kBenchCommand = {
    "bench",
    "time kernels beside the plain loop and Embree (rays/s, same-run ratios)",
    "isect bench [--kernel K[,K...]] [--isa ISA] [--batch N[,N...]] [--query Q[,Q...]]\n"
    "                   [--reps R] [--min-time S] [--seed S] [--no-embree] [--json FILE]",
    "Times each (kernel, ISA, batch, query) through the variant registry, paired with the plain\n"
    "compiler-vectorized loop on the same rays, and Embree and the bandwidth probe once per batch.\n"
    "Rates are medians over --reps repetitions of at least --min-time seconds each. The method and\n"
    "the JSON keys are in docs/performance.md; options and defaults in docs/cli.md.",
    kBenchOptions,
    run_bench_command,
    {},
};

}  // namespace isect::cli
