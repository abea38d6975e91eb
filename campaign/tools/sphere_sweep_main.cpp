// isect-sphere-sweep: the sphere error sweeps of isect/campaign/sphere_sweep.h as a table and JSON.
//   isect-sphere-sweep [--kernel a,b,…] [--rays N] [--seed S] [--isa NAME] [--json PATH]
// Used by scripts/update-quadric-doc.sh. Bad arguments: one line on stderr, exit 2, no output.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "isect/campaign/sphere_sweep.h"

namespace {

[[noreturn]] void usage(const std::string& what) {
  std::fprintf(stderr, "isect-sphere-sweep: %s\n", what.c_str());
  std::exit(2);
}

std::uint64_t number(const char* flag, const std::string& s) {
  std::size_t used = 0;
  unsigned long long v = 0;
  try {
    v = std::stoull(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != s.size() || s.empty() || s[0] == '-') usage(std::string(flag) + ": not a non-negative integer: '" + s + "'");
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace isect;
  campaign::SweepOptions opt;
  opt.isa = best_isa();
  std::string json_path;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) usage(a + ": missing value (or unknown option)");
    const std::string v = argv[++i];
    if (a == "--rays") {
      opt.rays = number("--rays", v);
      if (opt.rays == 0) usage("--rays: must be positive");
    } else if (a == "--seed") {
      opt.seed = number("--seed", v);
    } else if (a == "--isa") {
      const auto isa = parse_isa(v);
      if (!isa || !isa_supported(*isa)) usage("--isa: unknown or unsupported ISA '" + v + "'");
      opt.isa = *isa;
    } else if (a == "--kernel") {
      std::size_t start = 0;
      while (start <= v.size()) {
        const std::size_t comma = v.find(',', start);
        const std::string name = v.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
        const Variant* k = find_variant(name);
        if (!k || k->primitive != PrimitiveType::kSphere) usage("--kernel: not a sphere kernel: '" + name + "'");
        opt.kernels.push_back(k);
        if (comma == std::string::npos) break;
        start = comma + 1;
      }
    } else if (a == "--json") {
      json_path = v;
    } else {
      usage("unknown option " + a);
    }
  }
  // Opened before the run, so a bad path fails before anything is printed.
  std::ofstream json;
  if (!json_path.empty()) {
    json.open(json_path);
    if (!json) usage(json_path + ": cannot open for writing");
  }
  std::vector<campaign::SweepRow> rows;
  try {
    rows = campaign::sphere_sweep(opt);
  } catch (const std::exception& e) {
    usage(e.what());
  }
  std::printf("%-14s %-9s %6s %8s %7s %7s %9s %9s %11s\n", "kernel", "axis", "10^e", "rays", "f.hit", "f.miss", "ulp50",
              "ulp99", "ulpmax");
  for (const campaign::SweepRow& r : rows)
    std::printf("%-14s %-9s %6d %8llu %7llu %7llu %9lld %9lld %11lld\n", r.kernel.c_str(), r.axis.c_str(), r.exponent,
                static_cast<unsigned long long>(r.rays), static_cast<unsigned long long>(r.false_hits),
                static_cast<unsigned long long>(r.false_misses), static_cast<long long>(r.ulp.quantile(0.5)),
                static_cast<long long>(r.ulp.quantile(0.99)), static_cast<long long>(r.ulp.max()));
  if (!json_path.empty()) {
    json << campaign::sweep_to_json(rows, opt).dump(1) << "\n";
    if (!json.flush()) usage(json_path + ": write failed");
  }
  return 0;
}
