// `isect leaks`: watertightness campaign (isect::campaign::run_leaks): rays from inside closed
// meshes aimed at faces, shared edges and vertices; a miss is a leak. Summary table on stdout, JSON
// with --json. Exit 1 when a variant whose contract promises watertightness leaked.
#include <unistd.h>

#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.h"
#include "isect/campaign/leaks.h"
#include "isect/io/mesh_io.h"
#include "output.h"
#include "select.h"

namespace isect::cli {
namespace {

constexpr OptionSpec kLeaksOptions[] = {
    {"--kernel", "K[,K...]", "triangle/quad variant names, triangle, quad or all (default: all)"},
    {"--isa", "ISA[,ISA...]", "scalar | sse4 | avx2 | avx512 | auto | all (default: all supported)"},
    {"--rays", "N", "rays per mesh (default: 30000)"},
    {"--seed", "S", "campaign seed (default: 1)"},
    {"--real", "", "also the closed CGAL demo meshes (scripts/fetch-meshes.sh must have run)"},
    {"--threads", "T", "worker threads, 0 = all cores (default: 0)"},
    {"--json", "FILE", "write the JSON report here (replaced only on success)"},
};

// Variants whose contract promises no leaks: the watertight ones.
bool promises_watertight(const Variant& v) { return v.name == "triangle.watertight" || v.name == "quad.watertight"; }

int run_leaks_command(const Args& args) {
  campaign::LeakOptions opt;
  for (const Variant* v : select_kernels(args.value_or("--kernel", "all")))
    if (v->primitive == PrimitiveType::kTriangle || v->primitive == PrimitiveType::kQuad) opt.kernels.push_back(v);
  if (opt.kernels.empty()) throw UsageError("--kernel: no triangle or quad variant selected (see 'isect list')");
  const IsaSelection isas = select_isas("--isa", args.value_or("--isa", "all"));
  opt.isas = isas.isas;
  opt.rays = parse_integer("--rays", args.value_or("--rays", "30000"), 1, std::uint64_t{1} << 40);
  opt.seed = parse_integer("--seed", args.value_or("--seed", "1"), 0, UINT64_MAX);
  opt.threads = static_cast<int>(parse_integer("--threads", args.value_or("--threads", "0"), 0, 4096));
  const auto json_path = output_file_option(args, "--json");
  for (Isa isa : isas.skipped)
    std::fprintf(stderr, "isect leaks: skipping %s (not supported on this CPU)\n", std::string(isa_name(isa)).c_str());

  std::vector<campaign::LeakMesh> meshes = campaign::generated_leak_meshes();
  if (args.has("--real")) {
    const auto dir = io::cgal_mesh_dir();
    if (!dir) throw UsageError("--real: no CGAL demo meshes found; run scripts/fetch-meshes.sh first");
    std::vector<std::string> skipped;
    for (auto& m : campaign::real_leak_meshes(*dir, skipped)) meshes.push_back(std::move(m));
    for (const std::string& s : skipped) std::fprintf(stderr, "isect leaks: skipping mesh %s\n", s.c_str());
  }

  Progress line;
  if (::isatty(STDERR_FILENO) == 1)
    opt.progress = [&](std::uint64_t done, std::uint64_t total) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "leaks: %5.1f%%", total ? 100.0 * static_cast<double>(done) / static_cast<double>(total) : 100.0);
      line.step(buf);
    };
  campaign::LeakReport report;
  try {
    report = campaign::run_leaks(meshes, opt);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  line.clear();
  bool broken = false;
  std::string failures;
  for (const campaign::LeakCell& c : report.cells) {
    const Variant* v = find_variant(c.kernel);
    if (v && promises_watertight(*v) && c.total_leaks() > 0) {
      broken = true;
      for (const auto& [idx, what] : c.first_failures)
        failures += c.kernel + " " + c.isa + " " + c.mesh + " ray " + std::to_string(idx) + ": " + what + "\n";
    }
  }
  if (json_path) write_output(*json_path, campaign::to_json(report).dump(2) + "\n");
  std::fputs(campaign::summary_table(report).c_str(), stdout);
  if (broken) std::fprintf(stderr, "isect leaks: a watertight variant leaked:\n%s", failures.c_str());
  return broken ? kExitFailure : kExitOk;
}

}  // namespace

const Command kLeaksCommand = {
    "leaks",
    "watertightness: rays from inside closed meshes through faces, shared edges and vertices",
    "isect leaks [--kernel K[,K...]] [--isa ISA] [--rays N] [--seed S] [--real] [--threads T]\n"
    "                   [--json FILE]",
    "Shoots rays from a point inside each closed mesh (generated spheres and cubes at the origin\n"
    "and offset by 1e5, a cube of quads, and with --real the closed CGAL demo meshes) at interior\n"
    "points of faces, at points on shared edges and exactly at vertices, and counts the rays that\n"
    "hit nothing (leaks) per variant, ISA and mesh. Exit 1 when triangle.watertight or\n"
    "quad.watertight leaked, 2 on bad usage.",
    kLeaksOptions,
    run_leaks_command,
    {},
};

}  // namespace isect::cli
