// `isect bench`: times kernels through the variant registry beside the plain compiler-vectorized
// loop of their family and Embree (isect::perf::run_bench), or brute force against Embree's BVH
// for growing triangle scenes (--crossover, isect::perf::run_crossover), or what a kernel's promises
// cost a plain loop (--obligations, isect::perf::run_obligations), or the machine's compute roof
// (--roof, isect::perf::run_roof); the table on stdout, the JSON document with --json.
//
// The method and the JSON keys are in docs/performance.md. Every flag is checked before timing
// starts; nothing is printed or written unless the whole run succeeds.
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.h"
#include "isect/dispatch.h"
#include "isect/perf/bench.h"
#include "isect/perf/crossover.h"
#include "isect/perf/obligations.h"
#include "isect/perf/roof.h"
#include "output.h"
#include "select.h"

namespace isect::cli {
namespace {

constexpr OptionSpec kBenchOptions[] = {
    {"--kernel", "K[,K...]",
     "variant names, family names (box, triangle, quadric), quad (the quad.* variants) or all (default: box; "
     "with --crossover: triangle.watertight)"},
    {"--isa", "ISA[,ISA...]", "scalar | sse4 | avx2 | avx512 | auto | all (default: all supported; with --crossover: auto)"},
    {"--batch", "N[,N...]", "rays per batch (default: 2048,16777216; with --crossover one N, default 2048)"},
    {"--query", "Q[,Q...]", "closest | closest-all | any | count | all = closest,any,count (default: closest)"},
    {"--fields", "F[,F...]", "hit fields of the closest query: t,id,normal,uv (default: t,id)"},
    {"--reps", "R", "timed repetitions per measurement; the median is reported (default: 7)"},
    {"--min-time", "S", "seconds per repetition (default: 0.1)"},
    {"--seed", "S", "workload seed (default: 1)"},
    {"--no-embree", "", "leave out the Embree column"},
    {"--embree-path", "P", "direct | oracle: how the one-primitive scene reaches Embree (default: direct)"},
    {"--crossover", "", "brute force over M triangles vs Embree's BVH of them, M from --sizes"},
    {"--sizes", "M[,M...]", "with --crossover: triangles per scene (default: 1,16,256,4096)"},
    {"--obligations", "", "a plain loop with a kernel's promises added one at a time, beside the kernel "
                          "(--kernel box.slab | triangle.moller | sphere.naive, default box.slab)"},
    {"--roof", "", "the compute roof: rates of the SIMD layer's add, mul, fma, div, sqrt and select per ISA"},
    {"--json", "FILE", "write the JSON document here (replaced only on success)"},
};

// Registry order without repeats; `quad` (a primitive type, not a family) names the quad.* variants.
std::vector<std::string> select_bench_kernels(std::string_view text) {
  std::vector<bool> want(variants().size(), false);
  for (std::string_view item : split_list("--kernel", text)) {
    if (item == "quad") {
      for (std::size_t i = 0; i < variants().size(); ++i)
        want[i] = want[i] || variants()[i].primitive == PrimitiveType::kQuad;
      continue;
    }
    for (const Variant* v : select_kernels(item))
      for (std::size_t i = 0; i < variants().size(); ++i) want[i] = want[i] || &variants()[i] == v;
  }
  std::vector<std::string> out;
  for (std::size_t i = 0; i < variants().size(); ++i)
    if (want[i]) out.emplace_back(variants()[i].name);
  return out;
}

std::vector<perf::BenchQuery> select_queries(std::string_view text) {
  // "all" here means the three modes without field choices (closest, any, count); the all-hits
  // query itself is not timed, and closest-all is named on its own.
  bool want[4] = {};
  for (std::string_view item : split_list("--query", text)) {
    if (item == "all") {
      want[static_cast<int>(perf::BenchQuery::kClosest)] = want[static_cast<int>(perf::BenchQuery::kAny)] =
          want[static_cast<int>(perf::BenchQuery::kCount)] = true;
      continue;
    }
    const auto q = perf::parse_bench_query(item);
    if (!q)
      throw UsageError("--query: unknown query '" + std::string(item) +
                       "' (expected closest, closest-all, any, count or all)");
    want[static_cast<int>(*q)] = true;
  }
  std::vector<perf::BenchQuery> out;
  for (perf::BenchQuery q : perf::kAllBenchQueries)
    if (want[static_cast<int>(q)]) out.push_back(q);
  return out;
}

Fields parse_bench_fields(std::string_view text) {
  Fields f = 0;
  for (std::string_view item : split_list("--fields", text)) {
    Fields one = 0;
    if (item == "t") one = kFieldT;
    else if (item == "id") one = kFieldId;
    else if (item == "normal") one = kFieldNormal;
    else if (item == "uv") one = kFieldUV;
    if (one == 0) throw UsageError("--fields: unknown field '" + std::string(item) + "' (expected t, id, normal, uv)");
    if (f & one) throw UsageError("--fields: '" + std::string(item) + "' listed twice");
    f |= one;
  }
  return f;
}

perf::EmbreePath parse_embree_path(std::string_view text) {
  if (text == "direct") return perf::EmbreePath::kDirect;
  if (text == "oracle") return perf::EmbreePath::kOracle;
  throw UsageError("--embree-path: '" + std::string(text) + "' is not direct or oracle");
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

int run_crossover_command(const Args& args) {
  for (const char* flag : {"--query", "--fields"})
    if (args.has(flag)) throw UsageError(std::string(flag) + ": not used with --crossover (closest hits with t and id)");
  perf::CrossoverOptions opt;
  // Named variants go to run_crossover as given (it refuses non-triangle ones); families and `all`
  // contribute their triangle variants.
  opt.variants.clear();
  for (std::string_view item : split_list("--kernel", args.value_or("--kernel", "triangle.watertight"))) {
    for (const std::string& name : select_bench_kernels(item)) {
      const bool named = name == item;
      if (!named && find_variant(name)->primitive != PrimitiveType::kTriangle) continue;
      if (std::find(opt.variants.begin(), opt.variants.end(), name) == opt.variants.end()) opt.variants.push_back(name);
    }
  }
  if (opt.variants.empty()) throw UsageError("--kernel: --crossover needs triangle.* variants");
  opt.isas = select_isas("--isa", args.value_or("--isa", "auto")).isas;
  if (const auto b = args.value("--batch")) {
    const std::vector<std::size_t> batches = select_batches(*b);
    if (batches.size() != 1) throw UsageError("--batch: --crossover takes one batch size");
    opt.rays = batches[0];
  }
  if (const auto m = args.value("--sizes")) {
    opt.sizes.clear();
    for (std::string_view item : split_list("--sizes", *m))
      opt.sizes.push_back(static_cast<std::size_t>(parse_integer("--sizes", item, 1, std::uint64_t{1} << 24)));
  }
  opt.repetitions = static_cast<int>(parse_integer("--reps", args.value_or("--reps", "7"), 1, 1000));
  if (const auto t = args.value("--min-time")) opt.min_time = parse_seconds("--min-time", *t);
  opt.seed = parse_integer("--seed", args.value_or("--seed", "1"), 0, UINT64_MAX);
  opt.embree = !args.has("--no-embree");
  if (const auto p = args.value("--embree-path")) opt.embree_path = parse_embree_path(*p);
  const auto json_path = output_file_option(args, "--json");

  Progress line;
  line.step("bench: crossover of " + std::to_string(opt.variants.size()) + " kernels x " +
            std::to_string(opt.isas.size()) + " ISAs x " + std::to_string(opt.sizes.size()) + " scene sizes");
  perf::CrossoverResult result;
  try {
    result = perf::run_crossover(opt);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  line.clear();
  const std::string table = perf::format_crossover(result);
  if (json_path) write_output(json_path, perf::crossover_json(result).dump(2) + "\n");
  write_output(std::nullopt, table);
  return kExitOk;
}

int run_obligations_command(const Args& args) {
  for (const char* flag : {"--query", "--fields", "--embree-path", "--sizes", "--crossover"})
    if (args.has(flag))
      throw UsageError(std::string(flag) + ": not used with --obligations (closest queries, Embree's direct path)");
  perf::ObligationOptions opt;
  opt.embree = !args.has("--no-embree");
  if (const auto k = args.value("--kernel")) {
    opt.variants.clear();
    for (std::string_view item : split_list("--kernel", *k)) {
      bool known = false;
      for (const char* v : perf::kObligationVariants) known = known || item == v;
      if (!known) {
        std::string names;
        for (const char* v : perf::kObligationVariants) names += (names.empty() ? "" : ", ") + std::string(v);
        throw UsageError("--kernel: '" + std::string(item) + "' has no obliged plain loop (" + names + ")");
      }
      if (std::find(opt.variants.begin(), opt.variants.end(), item) == opt.variants.end())
        opt.variants.emplace_back(item);
    }
  }
  const IsaSelection isas = select_isas("--isa", args.value_or("--isa", "all"));
  opt.isas = isas.isas;
  if (const auto b = args.value("--batch")) opt.batches = select_batches(*b);
  opt.repetitions = static_cast<int>(parse_integer("--reps", args.value_or("--reps", "7"), 1, 1000));
  if (const auto t = args.value("--min-time")) opt.min_time = parse_seconds("--min-time", *t);
  opt.seed = parse_integer("--seed", args.value_or("--seed", "1"), 0, UINT64_MAX);
  const auto json_path = output_file_option(args, "--json");
  for (Isa isa : isas.skipped)
    std::fprintf(stderr, "isect bench: skipping %s (not supported on this CPU)\n", std::string(isa_name(isa)).c_str());
  Progress line;
  line.step("bench: obligations of " + std::to_string(opt.variants.size()) + " kernels x " + std::to_string(opt.batches.size()) + " batches x " +
            std::to_string(opt.isas.size()) + " ISAs");
  perf::ObligationResult result;
  try {
    result = perf::run_obligations(opt);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  line.clear();
  const std::string table = perf::format_obligations(result);
  if (json_path) write_output(json_path, perf::obligations_json(result).dump(2) + "\n");
  write_output(std::nullopt, table);
  return kExitOk;
}

int run_roof_command(const Args& args) {
  for (const char* flag : {"--kernel", "--batch", "--query", "--fields", "--seed", "--no-embree", "--embree-path",
                           "--sizes", "--crossover", "--obligations"})
    if (args.has(flag)) throw UsageError(std::string(flag) + ": not used with --roof (no kernel, no rays)");
  perf::RoofOptions opt;
  const IsaSelection isas = select_isas("--isa", args.value_or("--isa", "all"));
  opt.isas = isas.isas;
  opt.repetitions = static_cast<int>(parse_integer("--reps", args.value_or("--reps", "7"), 1, 1000));
  if (const auto t = args.value("--min-time")) opt.min_time = parse_seconds("--min-time", *t);
  const auto json_path = output_file_option(args, "--json");
  for (Isa isa : isas.skipped)
    std::fprintf(stderr, "isect bench: skipping %s (not supported on this CPU)\n", std::string(isa_name(isa)).c_str());
  Progress line;
  line.step("bench: compute roof of " + std::to_string(opt.isas.size()) + " ISAs x " +
            std::to_string(std::size(perf::kAllRoofOps)) + " operations");
  perf::RoofResult result;
  try {
    result = perf::run_roof(opt);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  line.clear();
  const std::string table = perf::format_roof(result);
  if (json_path) write_output(json_path, perf::roof_json(result).dump(2) + "\n");
  write_output(std::nullopt, table);
  return kExitOk;
}

int run_bench_command(const Args& args) {
  if (args.has("--roof")) return run_roof_command(args);
  if (args.has("--obligations")) return run_obligations_command(args);
  if (args.has("--crossover")) return run_crossover_command(args);
  if (args.has("--sizes")) throw UsageError("--sizes: only used with --crossover");
  perf::BenchOptions opt;
  opt.variants = select_bench_kernels(args.value_or("--kernel", "box"));
  const IsaSelection isas = select_isas("--isa", args.value_or("--isa", "all"));
  opt.isas = isas.isas;
  if (const auto b = args.value("--batch")) opt.batches = select_batches(*b);
  opt.queries = select_queries(args.value_or("--query", "closest"));
  if (const auto f = args.value("--fields")) opt.closest_fields = parse_bench_fields(*f);
  opt.repetitions = static_cast<int>(parse_integer("--reps", args.value_or("--reps", "7"), 1, 1000));
  if (const auto t = args.value("--min-time")) opt.min_time = parse_seconds("--min-time", *t);
  opt.seed = parse_integer("--seed", args.value_or("--seed", "1"), 0, UINT64_MAX);
  opt.embree = !args.has("--no-embree");
  if (const auto p = args.value("--embree-path")) opt.embree_path = parse_embree_path(*p);
  const auto json_path = output_file_option(args, "--json");
  for (Isa isa : isas.skipped)
    std::fprintf(stderr, "isect bench: skipping %s (not supported on this CPU)\n", std::string(isa_name(isa)).c_str());

  // On a terminal: rows done of all, the elapsed time and the row being timed. No ETA: rows differ
  // widely in length (batch size, ISA, Embree, the bandwidth probe of DRAM batches), and the
  // batches run one after the other.
  Progress line;
  const auto start = std::chrono::steady_clock::now();
  opt.progress = [&](const perf::BenchStep& s) {
    if (s.variant.empty()) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    char buf[200];
    std::snprintf(buf, sizeof buf, "bench: row %zu/%zu, %s elapsed: %s %s %zu rays %s", s.done + 1, s.total,
                  clock_text(elapsed).c_str(), s.variant.c_str(), std::string(isa_name(s.isa)).c_str(), s.rays,
                  std::string(perf::bench_query_name(s.query)).c_str());
    line.step(buf);
  };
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
    "isect bench [--kernel K[,K...]] [--isa ISA] [--batch N[,N...]] [--query Q[,Q...]] [--fields F[,F...]]\n"
    "                   [--reps R] [--min-time S] [--seed S] [--no-embree] [--embree-path P] [--json FILE]\n"
    "       isect bench --crossover [--kernel K[,K...]] [--isa ISA] [--sizes M[,M...]] [--batch N] ...\n"
    "       isect bench --obligations [--kernel box.slab,triangle.moller,sphere.naive] [--isa ISA] ...\n"
    "       isect bench --roof [--isa ISA] [--reps R] [--min-time S] [--json FILE]",
    "Times each (kernel, ISA, batch, query) through the variant registry, paired with the plain\n"
    "compiler-vectorized loop of its family (slab test for boxes, Moller-Trumbore for triangles and\n"
    "quads, the textbook quadratic for spheres) and Embree (the one-primitive scene) on the same rays,\n"
    "and on DRAM batches with the bandwidth probe. With --crossover: brute force over M random triangles against Embree's BVH of the same\n"
    "triangles, and the M where Embree becomes faster. With --obligations: the plain loop of box.slab,\n"
    "triangle.moller or sphere.naive with the kernel's promises (invalid rays, t_exit or id, zero or subnormal\n"
    "directions) added one at a time, and the kernel against the plain loop with all of them. With --roof:\n"
    "the rate of each SIMD operation the kernels are written in (12 independent chains), per ISA: an upper\n"
    "bound on any loop made of them. Rates are medians over --reps repetitions of at\n"
    "least --min-time seconds each. The method and the JSON keys are in docs/performance.md; options\n"
    "and defaults in docs/cli.md.",
    kBenchOptions,
    run_bench_command,
    {},
};

}  // namespace isect::cli
