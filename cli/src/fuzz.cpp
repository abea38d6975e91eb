// `isect fuzz`: an agreement campaign (isect::campaign::run_fuzz) over chosen kernels, ray
// distributions and ISAs; the summary table on stdout, the JSON report with --json, exit 1 when a
// contract is broken.
//
// Every flag is checked before the campaign starts, so bad usage costs nothing and writes nothing.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "commands.h"
#include "fuzz_report.h"
#include "isect/campaign/checkpoint.h"
#include "isect/campaign/fuzz.h"
#include "isect/dispatch.h"
#include "isect/raygen.h"
#include "output.h"
#include "select.h"

namespace isect::cli {
namespace {

constexpr OptionSpec kFuzzOptions[] = {
    {"--kernel", "K[,K...]", "variant names, family names (box) or all (default: all)"},
    {"--dist", "D[,D...]", "ray distributions or all (default: all)"},
    {"--rays", "N", "cases per (kernel, distribution) (default: 100000)"},
    {"--seed", "S", "campaign seed (default: 1)"},
    {"--isa", "ISA[,ISA...]", "scalar | sse4 | avx2 | avx512 | auto | all (default: all supported)"},
    {"--threads", "T", "worker threads, 0 = all cores (default: 0)"},
    {"--shard", "i/n", "run only shard i of n, 0 <= i < n (default: 0/1); see 'isect merge'"},
    {"--no-embree", "", "do not compare with the Embree oracle"},
    {"--embree-scene", "robust|default", "Embree scene flags: RTC_SCENE_FLAG_ROBUST or Embree's default (default: robust)"},
    {"--json", "FILE", "write the JSON report here (replaced only on success)"},
    {"--checkpoint", "DIR", "keep each finished (kernel, distribution) in DIR; the same command again resumes"},
};

std::string dist_names() {
  std::string s;
  for (gen::Dist d : gen::kAllDists) s += std::string(gen::dist_name(d)) + ", ";
  return s + "all";
}

std::vector<gen::Dist> select_dists(std::string_view text) {
  std::vector<bool> want(gen::kAllDists.size(), false);
  for (std::string_view item : split_list("--dist", text)) {
    if (item == "all") {
      want.assign(want.size(), true);
      continue;
    }
    const std::optional<gen::Dist> d = gen::parse_dist(item);
    if (!d) throw UsageError("--dist: unknown distribution '" + std::string(item) + "' (expected " + dist_names() + ")");
    for (std::size_t i = 0; i < gen::kAllDists.size(); ++i)
      if (gen::kAllDists[i] == *d) want[i] = true;
  }
  std::vector<gen::Dist> out;
  for (std::size_t i = 0; i < gen::kAllDists.size(); ++i)
    if (want[i]) out.push_back(gen::kAllDists[i]);
  return out;
}

void parse_shard(std::string_view text, int& shard, int& shards) {
  const std::size_t slash = text.find('/');
  if (slash == std::string_view::npos)
    throw UsageError("--shard: '" + std::string(text) + "' is not i/n (for example 0/4)");
  constexpr std::uint64_t kMaxShards = 1u << 20;
  const std::uint64_t n = parse_integer("--shard (n)", text.substr(slash + 1), 1, kMaxShards);
  const std::uint64_t i = parse_integer("--shard (i)", text.substr(0, slash), 0, kMaxShards);
  if (i >= n)
    throw UsageError("--shard: index " + std::to_string(i) + " is not below the shard count " + std::to_string(n) +
                     " (shards are 0/" + std::to_string(n) + " to " + std::to_string(n - 1) + "/" +
                     std::to_string(n) + ")");
  shard = static_cast<int>(i);
  shards = static_cast<int>(n);
}

// Cases of this shard: the campaign splits contiguous primitive blocks, as fuzz.h describes.
std::uint64_t shard_rays(std::uint64_t rays, int shard, int shards) {
  const std::uint64_t blocks = (rays + gen::kRaysPerPrimitive - 1) / gen::kRaysPerPrimitive;
  const auto s = static_cast<std::uint64_t>(shard), n = static_cast<std::uint64_t>(shards);
  const std::uint64_t b0 = blocks * s / n, b1 = blocks * (s + 1) / n;
  return std::min(b1 * gen::kRaysPerPrimitive, rays) - std::min(b0 * gen::kRaysPerPrimitive, rays);
}

std::string rate_text(double per_s) {
  char buf[32];
  if (per_s >= 1e6) std::snprintf(buf, sizeof buf, "%.2fM", per_s * 1e-6);
  else if (per_s >= 1e3) std::snprintf(buf, sizeof buf, "%.1fk", per_s * 1e-3);
  else std::snprintf(buf, sizeof buf, "%.0f", per_s);
  return buf;
}

// The progress line: percent, cases/s and ETA, at most ten updates a second. The campaign reports
// progress in its own units; only the fraction done is used, scaled to the cases of all cells.
class FuzzProgress {
 public:
  FuzzProgress(Progress& line, std::uint64_t cases) : line_(line), cases_(cases) {}

  void operator()(std::uint64_t done, std::uint64_t total) {
    const auto now = std::chrono::steady_clock::now();
    if (total == 0 || (now - last_ < std::chrono::milliseconds(100) && done < total)) return;
    last_ = now;
    const double f = static_cast<double>(done) / static_cast<double>(total);
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    char buf[160];
    std::snprintf(buf, sizeof buf, "fuzz: %5.1f%%  %s cases/s  ETA %s", 100.0 * f,
                  rate_text(elapsed > 0 ? f * static_cast<double>(cases_) / elapsed : 0.0).c_str(),
                  f > 0 ? clock_text(elapsed * (1.0 - f) / f).c_str() : "?");
    line_.step(buf);
  }

 private:
  Progress& line_;
  std::uint64_t cases_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last_{};
};

int run_fuzz_command(const Args& args) {
  campaign::FuzzOptions opt;
  opt.kernels = select_kernels(args.value_or("--kernel", "all"));
  opt.dists = select_dists(args.value_or("--dist", "all"));
  const IsaSelection isas = select_isas("--isa", args.value_or("--isa", "all"));
  opt.isas = isas.isas;
  constexpr std::uint64_t kMaxRays = std::uint64_t{1} << 48;
  opt.rays = parse_integer("--rays", args.value_or("--rays", "100000"), 1, kMaxRays);
  opt.seed = parse_integer("--seed", args.value_or("--seed", "1"), 0, UINT64_MAX);
  opt.threads = static_cast<int>(parse_integer("--threads", args.value_or("--threads", "0"), 0, 4096));
  parse_shard(args.value_or("--shard", "0/1"), opt.shard, opt.shards);
  opt.embree = !args.has("--no-embree");
  {
    const std::string_view es = args.value_or("--embree-scene", "robust");
    if (es != "robust" && es != "default")
      throw UsageError("--embree-scene: expected robust or default, not '" + std::string(es) + "'");
    opt.embree_robust = es == "robust";
  }
  const auto json_path = output_file_option(args, "--json");
  for (const Variant* v : opt.kernels)
    for (Isa isa : opt.isas)
      if (v->trace[static_cast<int>(isa)] == nullptr)
        throw UsageError("--isa: kernel " + std::string(v->name) + " is not built for " + std::string(isa_name(isa)) +
                         " (see 'isect list')");
  for (Isa isa : isas.skipped)
    std::fprintf(stderr, "isect fuzz: skipping %s (not supported on this CPU)\n", std::string(isa_name(isa)).c_str());

  Progress line;
  FuzzProgress progress(line, shard_rays(opt.rays, opt.shard, opt.shards) * opt.kernels.size() * opt.isas.size() *
                                  opt.dists.size());
  if (::isatty(STDERR_FILENO) == 1) opt.progress = [&](std::uint64_t done, std::uint64_t total) { progress(done, total); };
  campaign::FuzzReport report;
  try {
    if (const auto dir = args.value("--checkpoint")) {
      if (dir->empty()) throw UsageError("--checkpoint: empty directory name");
      report = campaign::run_fuzz_checkpointed(opt, std::string(*dir));
    } else {
      report = campaign::run_fuzz(opt);
    }
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  line.clear();
  return emit_fuzz_report(report, json_path);
}

}  // namespace

const Command kFuzzCommand = {
    "fuzz",
    "agreement campaign: kernels vs the exact reference vs Embree, contracts checked",
    "isect fuzz [--kernel K[,K...]] [--dist D[,D...]] [--rays N] [--seed S] [--isa ISA]\n"
    "                  [--threads T] [--shard i/n] [--no-embree] [--embree-scene robust|default]\n"
    "                  [--json FILE] [--checkpoint DIR]",
    "Runs the same reproducible cases through every chosen kernel at every chosen ISA, the exact\n"
    "reference and the Embree oracle, and checks each kernel's contract per (kernel, ISA,\n"
    "distribution) cell. Prints the summary table and, for a broken contract, its first failing\n"
    "cases as hex floats. Exit 0 when every contract held, 1 when one is broken, 2 on bad usage.\n"
    "Shards (--shard i/n) of one campaign are combined with 'isect merge'; see docs/cli.md.",
    kFuzzOptions,
    run_fuzz_command,
    {},
};

}  // namespace isect::cli
