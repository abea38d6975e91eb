// isect_perf_bench — run_bench from the command line, for use until (and beside) `isect bench`.
//
//   isect_perf_bench [--variant NAME]... [--isa NAME]... [--batch N]...
//                    [--query closest|closest-all|any|count]... [--min-time S] [--repetitions R]
//                    [--seed N] [--no-embree] [--embree-path direct|oracle] [--json FILE]
// Prints the table to stdout; --json writes the JSON document (docs/performance.md) to FILE.
// Bad arguments: one line on stderr naming the argument, exit status 2, nothing written.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>

#include "isect/perf/bench.h"

namespace {

[[noreturn]] void usage_error(const std::string& msg) {
  std::fprintf(stderr, "isect_perf_bench: %s\n", msg.c_str());
  std::exit(2);
}

unsigned long long parse_count(const std::string& flag, const std::string& v) {
  char* end = nullptr;
  const unsigned long long n = std::strtoull(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || v[0] == '-') usage_error(flag + ": '" + v + "' is not a non-negative integer");
  return n;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace isect;
  perf::BenchOptions o;
  std::string json_path;
  bool batches_given = false, queries_given = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage_error(a + ": missing value");
      return argv[++i];
    };
    if (a == "--variant") o.variants.push_back(value());
    else if (a == "--isa") {
      const std::string v = value();
      const auto isa = parse_isa(v);
      if (!isa) usage_error("--isa: unknown ISA '" + v + "' (scalar, sse4, avx2, avx512)");
      o.isas.push_back(*isa);
    } else if (a == "--batch") {
      if (!batches_given) o.batches.clear();
      batches_given = true;
      o.batches.push_back(static_cast<std::size_t>(parse_count(a, value())));
    } else if (a == "--query") {
      if (!queries_given) o.queries.clear();
      queries_given = true;
      const std::string v = value();
      const auto q = perf::parse_bench_query(v);
      if (!q) usage_error("--query: '" + v + "' is not closest, closest-all, any or count");
      o.queries.push_back(*q);
    } else if (a == "--min-time") {
      const std::string v = value();
      char* end = nullptr;
      o.min_time = std::strtod(v.c_str(), &end);
      if (v.empty() || *end != '\0') usage_error("--min-time: '" + v + "' is not a number of seconds");
    } else if (a == "--repetitions") o.repetitions = static_cast<int>(parse_count(a, value()));
    else if (a == "--seed") o.seed = parse_count(a, value());
    else if (a == "--no-embree") o.embree = false;
    else if (a == "--embree-path") {
      const std::string v = value();
      if (v == "direct") o.embree_path = perf::EmbreePath::kDirect;
      else if (v == "oracle") o.embree_path = perf::EmbreePath::kOracle;
      else usage_error("--embree-path: '" + v + "' is not direct or oracle");
    }
    else if (a == "--json") json_path = value();
    else usage_error("unknown argument '" + a + "'");
  }
  try {
    const perf::BenchResult r = perf::run_bench(o);
    const std::string doc = perf::to_json(r).dump(2) + "\n";
    if (!json_path.empty()) {
      std::ofstream f(json_path);
      if (!f || !(f << doc)) usage_error("--json: cannot write '" + json_path + "'");
    }
    std::cout << perf::format_table(r);
  } catch (const std::invalid_argument& e) {
    usage_error(e.what());
  }
  return 0;
}
