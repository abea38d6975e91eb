// `isect report` and `isect tradeoff`: the speed–accuracy campaign (isect::report::run_campaign)
// over every variant × ISA, its Pareto frontiers and recommendation tables. `report` writes
// DIR/report.md, DIR/report.json and DIR/plots/*.png|svg and keeps its checkpoint in DIR/cells
// (--resume continues an interrupted run); `tradeoff` prints the tables (and --json) only.
//
// Every option, the output directory and the plotting packages are checked before the campaign
// starts, so bad usage creates nothing; the report files are written to a staging directory inside
// DIR and renamed into place only once all of them are complete.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.h"
#include "isect/io/mesh_io.h"
#include "isect/report/report.h"
#include "output.h"
#include "select.h"

namespace isect::cli {
namespace {

namespace fs = std::filesystem;

constexpr std::string_view kDefaultRays = "100000";
constexpr std::string_view kQuickRays = "2000";

constexpr OptionSpec kReportOptions[] = {
    {"--out", "DIR", "output directory (default: report)"},
    {"--rays", "N", "agreement cases per variant and distribution; the other parts scale with it (default: 100000, "
                    "--quick: 2000)"},
    {"--quick", "", "a small campaign with short timings (about a minute)"},
    {"--kernel", "K[,K...]", "variant names, family names or all (default: all)"},
    {"--isa", "ISA[,ISA...]", "scalar | sse4 | avx2 | avx512 | auto | all (default: all supported)"},
    {"--seed", "S", "campaign seed (default: 1)"},
    {"--threads", "T", "worker threads, 0 = all cores (default: 0); results do not depend on it"},
    {"--no-bench", "", "leave out the timings (no cost axis)"},
    {"--meshes", "M[,M...]", "the cached CGAL demo meshes to use beside the generated ones, by file stem, or all "
                             "(default: bunny00, the Stanford bunny)"},
    {"--resume", "", "continue the interrupted campaign whose checkpoint is in DIR/cells"},
};

constexpr OptionSpec kTradeoffOptions[] = {
    {"--rays", "N", "agreement cases per variant and distribution (default: 100000, --quick: 2000)"},
    {"--quick", "", "a small campaign with short timings"},
    {"--kernel", "K[,K...]", "variant names, family names or all (default: all)"},
    {"--isa", "ISA[,ISA...]", "scalar | sse4 | avx2 | avx512 | auto | all (default: all supported)"},
    {"--seed", "S", "campaign seed (default: 1)"},
    {"--threads", "T", "worker threads, 0 = all cores (default: 0)"},
    {"--no-bench", "", "leave out the timings (no cost axis)"},
    {"--meshes", "M[,M...]", "the cached CGAL demo meshes to use, by file stem, or all (default: bunny00)"},
    {"--json", "FILE", "write the report JSON here (replaced only on success)"},
};

struct Setup {
  report::ReportOptions options;
  std::vector<Isa> skipped;
};

Setup parse_common(const Args& args, std::string_view name) {
  Setup s;
  report::ReportOptions& o = s.options;
  o.quick = args.has("--quick");
  o.rays = parse_integer("--rays", args.value_or("--rays", o.quick ? kQuickRays : kDefaultRays), 1, std::uint64_t{1} << 40);
  if (args.has("--kernel")) o.kernels = select_kernels(*args.value("--kernel"));
  const IsaSelection isas = select_isas("--isa", args.value_or("--isa", "all"));
  o.isas = isas.isas;
  s.skipped = isas.skipped;
  o.seed = parse_integer("--seed", args.value_or("--seed", "1"), 0, UINT64_MAX);
  o.threads = static_cast<int>(parse_integer("--threads", args.value_or("--threads", "0"), 0, 4096));
  o.bench = !args.has("--no-bench");
  for (const Variant* v : o.kernels)
    for (Isa isa : o.isas)
      if (v->trace[static_cast<int>(isa)] == nullptr)
        throw UsageError("--isa: kernel " + std::string(v->name) + " is not built for " + std::string(isa_name(isa)) +
                         " (see 'isect list')");
  o.mesh_dir = io::cgal_mesh_dir();
  if (args.has("--meshes")) {
    const std::string list(*args.value("--meshes"));
    o.mesh_names.clear();
    if (list != "all") {
      std::size_t start = 0;
      for (;;) {
        const std::size_t comma = list.find(',', start);
        const std::string name = list.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
        if (name.empty() || name.find('/') != std::string::npos)
          throw UsageError("--meshes: '" + list + "' is not a comma-separated list of mesh names or all");
        o.mesh_names.push_back(name);
        if (comma == std::string::npos) break;
        start = comma + 1;
      }
    }
    if (!o.mesh_dir) throw UsageError("--meshes: no cached CGAL demo meshes (run scripts/fetch-meshes.sh)");
    for (const std::string& n : o.mesh_names)
      if (!std::filesystem::is_regular_file(std::filesystem::path(*o.mesh_dir) / (n + ".off")))
        throw UsageError("--meshes: no mesh '" + n + ".off' in " + *o.mesh_dir);
  }
  // The command as it reproduces this report.
  o.command = "isect ";  // appended, not "isect " + std::string(name): GCC 12's -Wrestrict false positive
  o.command += name;
  for (const char* opt : {"--rays", "--kernel", "--isa", "--seed", "--meshes"})
    if (args.has(opt)) o.command += " " + std::string(opt) + " " + std::string(*args.value(opt));
  if (o.quick) o.command += " --quick";
  if (!o.bench) o.command += " --no-bench";
  return s;
}

/// The progress line on a terminal: stage, percent of the stage, ETA of the stage.
class StageProgress {
 public:
  explicit StageProgress(Progress& line) : line_(line) {}
  void operator()(int stage, const std::string& name, std::uint64_t done, std::uint64_t total) {
    const auto now = std::chrono::steady_clock::now();
    if (stage != stage_) {
      stage_ = stage;
      stage_start_ = now;
    } else if (now - last_ < std::chrono::milliseconds(100) && done < total) {
      return;
    }
    last_ = now;
    const double f = total ? static_cast<double>(done) / static_cast<double>(total) : 1.0;
    const double in_stage = std::chrono::duration<double>(now - stage_start_).count();
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    char buf[160];
    std::snprintf(buf, sizeof buf, "report: [%d/%d] %s %5.1f%%  ETA %s  (elapsed %s)", stage, report::kStages,
                  name.c_str(), 100.0 * f, f > 0 && f < 1 ? clock_text(in_stage * (1.0 - f) / f).c_str() : "?",
                  clock_text(elapsed).c_str());
    line_.step(buf);
  }

 private:
  Progress& line_;
  int stage_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), stage_start_ = start_, last_{};
};

bool all_held(const nlohmann::json& r) {
  for (const auto& v : r["variants"])
    if (!v["contract_held"].get<bool>()) return false;
  return true;
}

std::string footer(const nlohmann::json& r) {
  std::string s = "meshes: " + r["meshes"].get<std::string>() + "\n";
  s += all_held(r) ? "every contract held\n" : "some contract is BROKEN (see the variant tables)\n";
  return s;
}

void write_file(const fs::path& path, const std::string& content) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << content;
  out.flush();
  if (!out) throw std::runtime_error(path.string() + ": cannot write");
}

int run_report_command(const Args& args) {
  Setup s = parse_common(args, "report");
  const fs::path dir(std::string(args.value_or("--out", "report")));
  if (dir.empty()) throw UsageError("--out: empty directory name");
  const bool resume = args.has("--resume");
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) throw UsageError("--out: " + dir.string() + " exists and is not a directory");
  const fs::path cells = dir / "cells";
  if (!resume && fs::exists(cells, ec) && !fs::is_empty(cells, ec))
    throw UsageError("--out: " + dir.string() + " holds the checkpoint of an earlier campaign (" + cells.string() +
                     "); pass --resume to continue it, or remove it");
  if (const std::string missing = report::plotting_unavailable(); !missing.empty()) throw std::runtime_error(missing);
  for (Isa isa : s.skipped)
    std::fprintf(stderr, "isect report: skipping %s (not supported on this CPU)\n", std::string(isa_name(isa)).c_str());
  s.options.command += " --out " + dir.string();

  Progress line;
  StageProgress progress(line);
  if (::isatty(STDERR_FILENO) == 1)
    s.options.progress = [&](int st, const std::string& n, std::uint64_t d, std::uint64_t t) { progress(st, n, d, t); };
  const auto start = std::chrono::steady_clock::now();
  nlohmann::json rep;
  try {
    rep = report::run_campaign(s.options, cells.string());
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  rep["elapsed_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  line.step("report: drawing the plots");

  // Stage everything, then rename into place: a failure leaves the earlier report (if any) as it was.
  const fs::path stage = dir / (".staging-" + std::to_string(::getpid()));
  fs::remove_all(stage, ec);
  fs::create_directories(stage / "plots");
  try {
    write_file(stage / "report.json", rep.dump(1) + "\n");
    write_file(stage / "report.md", report::markdown(rep));
    report::render_plots((stage / "report.json").string(), (stage / "plots").string());
    for (const std::string& p : report::plot_names(rep))
      for (const char* ext : {".png", ".svg"})
        if (!fs::exists(stage / "plots" / (p + ext))) throw std::runtime_error("plotting failed: no plots/" + p + ext);
    fs::remove_all(dir / "plots", ec);
    fs::rename(stage / "plots", dir / "plots");
    fs::rename(stage / "report.json", dir / "report.json");
    fs::rename(stage / "report.md", dir / "report.md");
    fs::remove_all(stage, ec);
  } catch (...) {
    fs::remove_all(stage, ec);
    throw;
  }
  line.clear();
  std::fputs((report::summary_text(rep) + footer(rep)).c_str(), stdout);
  std::printf("report written to %s (JSON: %s, plots: %s/*.png and *.svg; checkpoint: %s)\n",
              (dir / "report.md").c_str(), (dir / "report.json").c_str(), (dir / "plots").c_str(), cells.c_str());
  return all_held(rep) ? kExitOk : kExitFailure;
}

int run_tradeoff_command(const Args& args) {
  Setup s = parse_common(args, "tradeoff");
  const auto json_path = output_file_option(args, "--json");
  for (Isa isa : s.skipped)
    std::fprintf(stderr, "isect tradeoff: skipping %s (not supported on this CPU)\n", std::string(isa_name(isa)).c_str());
  Progress line;
  StageProgress progress(line);
  if (::isatty(STDERR_FILENO) == 1)
    s.options.progress = [&](int st, const std::string& n, std::uint64_t d, std::uint64_t t) { progress(st, n, d, t); };
  nlohmann::json rep;
  try {
    rep = report::run_campaign(s.options, std::nullopt);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  line.clear();
  if (json_path) write_output(json_path, rep.dump(1) + "\n");
  write_output(std::nullopt, report::summary_text(rep) + footer(rep));
  return all_held(rep) ? kExitOk : kExitFailure;
}

}  // namespace

const Command kReportCommand = {
    "report",
    "the speed-accuracy report: every variant x ISA timed and checked, frontiers, plots",
    "isect report [--out DIR] [--rays N] [--quick] [--kernel K[,K...]] [--isa ISA] [--seed S]\n"
    "                    [--threads T] [--no-bench] [--meshes M[,M...]] [--resume]",
    "Runs the default campaign over every chosen variant and ISA: the agreement campaign on every ray\n"
    "distribution (exact reference and Embree), leaks from inside closed meshes (the Stanford bunny of\n"
    "the CGAL demo meshes too when scripts/fetch-meshes.sh has cached them; --meshes chooses others),\n"
    "self-hits after reintersection, error versus origin distance and scale, and throughput on L1-\n"
    "and DRAM-sized batches. Writes DIR/report.md,\n"
    "DIR/report.json and DIR/plots/ (PNG and SVG, drawn with python3-matplotlib), prints the\n"
    "recommendation and frontier tables. Finished parts are kept in DIR/cells; --resume continues an\n"
    "interrupted run. Exit 0, 1 when a contract is broken or the work failed, 2 on bad usage.",
    kReportOptions,
    run_report_command,
    {},
};

const Command kTradeoffCommand = {
    "tradeoff",
    "the speed-accuracy tables of 'report' on stdout, without files or plots",
    "isect tradeoff [--rays N] [--quick] [--kernel K[,K...]] [--isa ISA] [--seed S] [--threads T]\n"
    "                      [--no-bench] [--meshes M[,M...]] [--json FILE]",
    "Runs the campaign of 'isect report' and prints, per family and primitive type, the\n"
    "recommendation table (need X -> use Y, costs Z x the fastest) and the Pareto frontier of cost\n"
    "against every error measure. --json writes the report JSON. Exit codes as for 'report'.",
    kTradeoffOptions,
    run_tradeoff_command,
    {},
};

}  // namespace isect::cli
