// isect/report/report.h — the speed–accuracy report: one campaign over every variant × ISA (the
// agreement campaign on every ray distribution, leaks on closed meshes, self-hits after
// reintersection, the extremes sweeps, the throughput benchmark), the measures derived from it per
// variant, the Pareto frontier of cost against each error measure per family and primitive, the
// recommendation table, and its Markdown rendering. `isect report` and `isect tradeoff` are thin
// layers over this.
//
// Usage:
//   isect::report::ReportOptions opt;  opt.rays = 2000;  opt.bench = false;
//   nlohmann::json r = isect::report::run_campaign(opt, "out/cells");   // resumable with the same dir
//   std::string md = isect::report::markdown(r);
//
// Everything but the timings is a pure function of the options (seed, sizes, kernels, ISAs): any
// thread count, any interruption and resumption give the same counts (tests/report_test.cpp).
// The JSON ("format": "isect-report-1") holds the raw results of each part under "parts" and the
// derived tables under "variants", "groups" and "extremes"; docs/cli.md lists the keys.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "isect/dispatch.h"

namespace isect::report {

/// The CGAL demo mesh the default report uses beside the generated ones: the Stanford bunny
/// (75,408 triangles). Every closed mesh of the cache is one `--meshes all` away; the leak and
/// reintersection rays are traced by brute force, so their cost grows with the triangle count.
inline constexpr std::string_view kDefaultReportMesh = "bunny00";

struct ReportOptions {
  std::uint64_t rays = 20000;            ///< agreement cases per (variant, distribution); the other parts scale with it
  bool quick = false;                    ///< short timings (one repetition, 10 ms)
  std::uint64_t seed = 1;
  int threads = 0;                       ///< 0: every core
  bool bench = true;                     ///< time the kernels (off: no throughput, no cost axis)
  std::vector<const Variant*> kernels;   ///< empty: every variant
  std::vector<Isa> isas;                 ///< empty: every supported ISA
  std::optional<std::string> mesh_dir;   ///< CGAL demo meshes (scripts/fetch-meshes.sh); none: generated meshes only
  std::vector<std::string> mesh_names = {std::string(kDefaultReportMesh)};  ///< which of them (file stems); empty: all
  std::string command;                   ///< the command line, recorded in the report
  /// (stage number 1…5, stage name, done, total) now and then; may be empty.
  std::function<void(int, const std::string&, std::uint64_t, std::uint64_t)> progress;
};

/// Number of stages the progress callback counts through.
inline constexpr int kStages = 5;

/// Runs the campaign and derives the tables. With a checkpoint directory every finished unit is
/// stored there and a rerun with the same directory and options loads it instead of running it
/// again. Throws std::invalid_argument for bad options or a checkpoint of another campaign.
nlohmann::json run_campaign(const ReportOptions& options, const std::optional<std::string>& checkpoint_dir);

/// The derived tables ("variants", "groups", "extremes") from the raw parts of a report; what
/// run_campaign adds. Exposed so a report can be re-derived from its JSON.
nlohmann::json derive(const nlohmann::json& parts, const nlohmann::json& header);

/// The whole report as Markdown (`DIR/report.md`); plots are referenced as plots/NAME.png.
std::string markdown(const nlohmann::json& report);

/// The summary tables for a terminal: per group the recommendation table and the frontier.
std::string summary_text(const nlohmann::json& report);

/// The names of the plots the renderer draws for this report (without extension), e.g.
/// "frontier-triangle", "extremes-box".
std::vector<std::string> plot_names(const nlohmann::json& report);

/// Empty when a plotting interpreter ($ISECT_PYTHON, else python3 on PATH or /usr/bin/python3) imports matplotlib;
/// otherwise one line saying what is missing and how to install it.
std::string plotting_unavailable();

/// Draws every plot of plot_names() as PLOTS_DIR/NAME.png and NAME.svg from the report JSON file,
/// with the renderer compiled in from scripts/render_report.py. Throws std::runtime_error with the
/// renderer's last error line on failure.
void render_plots(const std::string& report_json, const std::string& plots_dir);

}  // namespace isect::report
