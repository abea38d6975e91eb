// End-to-end tests of `isect report`, `isect tradeoff` and `isect fuzz --checkpoint` on tiny
// campaigns: the files a report writes (Markdown, JSON, non-empty PNG and SVG plots), resuming,
// and the errors — bad usage (exit 2, one line, no output directory), missing plotting packages
// (exit 1, one line, no output directory), a checkpoint reused without --resume. The campaign seed
// is the default (1) and is part of every command line the failures print.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli_run.h"
#include "isect/report/report.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace isect {
namespace {

using testing::CliRun;
using testing::line_count;
using testing::slurp;

// The interpreter `isect report` would find matplotlib with (see report/src/plots.cpp), named to it
// through ISECT_PYTHON so that each run does not probe again; empty when there is none.
const std::string& matplotlib_python() {
  static const std::string found = [] {
    for (const char* py : {"/usr/bin/python3", "python3"})
      if (std::system((std::string(py) + " -c 'import matplotlib' >/dev/null 2>&1").c_str()) == 0) return std::string(py);
    return std::string();
  }();
  return found;
}
bool matplotlib_available() { return !matplotlib_python().empty(); }

class CliReport : public testing::CliTest {
 protected:
  // A tiny report: two box variants, small campaign, timings at --quick length at the widest ISA
  // only (the DRAM batch dominates) unless `bench` is off.
  CliRun report(const std::string& out, std::vector<std::string> extra = {}, bool bench = true) const {
    std::vector<std::string> args = {"report", "--out", path(out), "--rays", "256", "--kernel", "box.slab,box.slab_robust"};
    if (bench) args.insert(args.end(), {"--quick", "--isa", "auto"});
    else args.push_back("--no-bench");
    args.insert(args.end(), extra.begin(), extra.end());
    return run(args, matplotlib_available() ? "ISECT_PYTHON=" + matplotlib_python() : "");
  }
  void expect_one_line_error(const CliRun& r, int code, const std::string& what, const std::string& dir) const {
    EXPECT_EQ(r.code, code) << r.command << "\n" << r.err;
    EXPECT_EQ(line_count(r.err), 1u) << r.command << "\n" << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << r.command << ": should say " << what << "\n" << r.err;
    EXPECT_EQ(r.out, "") << r.command;
    EXPECT_FALSE(fs::exists(path(dir))) << r.command << " created " << dir;
  }
};

TEST_F(CliReport, WritesMarkdownJsonAndNonEmptyPlots) {
  if (!matplotlib_available()) GTEST_SKIP() << "python3-matplotlib is not installed here (scripts/install-deps.sh installs it)";
  const CliRun r = report("rep");
  ASSERT_EQ(r.code, 0) << r.command << "\n" << r.err;
  EXPECT_NE(r.out.find("== box (box family)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("report written to " + path("rep/report.md")), std::string::npos) << r.out;
  const json j = json::parse(slurp(path("rep/report.json")));
  EXPECT_EQ(j["format"], "isect-report-1");
  EXPECT_TRUE(j["parts"].contains("bench"));
  ASSERT_EQ(j["groups"].size(), 1u);
  EXPECT_FALSE(j["groups"][0]["frontier"]["false_miss_rate"].empty());
  const std::string md = slurp(path("rep/report.md"));
  EXPECT_NE(md.find("## box (box family)"), std::string::npos);
  EXPECT_NE(md.find("plots/frontier-box.png"), std::string::npos);
  EXPECT_NE(md.find("plots/extremes-box.png"), std::string::npos);
  for (const char* name : {"frontier-box", "extremes-box"}) {
    const std::string png = slurp(path("rep/plots/" + std::string(name) + ".png"));
    const std::string svg = slurp(path("rep/plots/" + std::string(name) + ".svg"));
    EXPECT_GT(png.size(), 1000u) << name;
    EXPECT_EQ(png.substr(0, 4), "\x89PNG") << name;
    EXPECT_NE(svg.find("<svg"), std::string::npos) << name;
  }
  for (const auto& e : fs::directory_iterator(path("rep")))
    EXPECT_EQ(e.path().filename().string().rfind(".staging", 0), std::string::npos) << "left behind: " << e.path();
  // --quick times Embree on the L1 batch only (docs/cli.md), and says so.
  bool l1 = false, dram = false;
  for (const json& row : j["parts"]["bench"]["rows"]) {
    const bool small = row["rays"] == 2048;
    (small ? l1 : dram) = true;
    EXPECT_EQ(row["embree_rays_per_s"].is_null(), !small) << row.dump();
  }
  EXPECT_TRUE(l1 && dram);
  EXPECT_NE(md.find("A `--quick` report"), std::string::npos);
}

TEST_F(CliReport, APlotThatCannotBeWrittenIsOneLineNamingItsFile) {
  // The plots are drawn by one process per core; a failure in any of them fails the whole, with its
  // message. Every plot of the report is made unwritable (a directory in its place), then one.
  if (!matplotlib_available()) GTEST_SKIP() << "python3-matplotlib is not installed here (scripts/install-deps.sh installs it)";
  ASSERT_EQ(report("rep").code, 0);  // with timings: frontier plots too
  const std::string report_json = path("rep/report.json");
  ::setenv("ISECT_PYTHON", matplotlib_python().c_str(), 1);
  for (const char* blocked : {"extremes-box.svg", "frontier-box.png"}) {
    const fs::path plots = path(std::string("plots-") + blocked);
    fs::create_directories(plots / blocked);
    try {
      report::render_plots(report_json, plots.string());
      ADD_FAILURE() << "no error for the unwritable " << blocked;
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("plotting failed"), std::string::npos) << what;
      EXPECT_NE(what.find(blocked), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
  // A plot directory that is a file.
  std::ofstream(path("plots-file")) << "x";
  EXPECT_THROW(report::render_plots(report_json, path("plots-file")), std::runtime_error);
}

TEST_F(CliReport, ResumeReusesTheCheckpointAndRerunsOnlyWhatIsMissing) {
  if (!matplotlib_available()) GTEST_SKIP() << "python3-matplotlib is not installed here (scripts/install-deps.sh installs it)";
  ASSERT_EQ(report("rep", {}, false).code, 0);
  const json first = json::parse(slurp(path("rep/report.json")));
  // The same directory again without --resume: refused, nothing changed.
  const CliRun again = report("rep", {}, false);
  EXPECT_EQ(again.code, 2) << again.err;
  EXPECT_EQ(line_count(again.err), 1u) << again.err;
  EXPECT_NE(again.err.find("--resume"), std::string::npos) << again.err;
  // As if interrupted: some units never finished.
  fs::remove(path("rep/cells/fuzz-box.slab-grazing-0of1.json"));
  fs::remove(path("rep/cells/fuzz-box.slab_robust-uniform-0of1.json"));
  const CliRun resumed = report("rep", {"--resume"}, false);
  ASSERT_EQ(resumed.code, 0) << resumed.command << "\n" << resumed.err;
  const json second = json::parse(slurp(path("rep/report.json")));
  EXPECT_EQ(second["parts"], first["parts"]);
  EXPECT_EQ(second["groups"], first["groups"]);
  EXPECT_TRUE(fs::exists(path("rep/cells/fuzz-box.slab-grazing-0of1.json")));
}

TEST_F(CliReport, BadUsageIsOneLineExitTwoAndCreatesNothing) {
  expect_one_line_error(run({"report", "--out", path("o"), "--rays", "0"}), 2, "--rays", "o");
  expect_one_line_error(run({"report", "--out", path("o"), "--kernel", "box.nope"}), 2, "box.nope", "o");
  expect_one_line_error(run({"report", "--out", path("o"), "--isa", "mmx"}), 2, "--isa", "o");
  expect_one_line_error(run({"report", "--out", path("o"), "--bogus"}), 2, "--bogus", "o");
  expect_one_line_error(run({"report", "--out", path("o"), "--quick", "--quick"}), 2, "--quick", "o");
  std::ofstream(path("file")) << "x";
  const CliRun f = run({"report", "--out", path("file")});
  EXPECT_EQ(f.code, 2) << f.err;
  EXPECT_NE(f.err.find("not a directory"), std::string::npos) << f.err;
  expect_one_line_error(run({"tradeoff", "--json", ""}), 2, "--json", "o");
  // --meshes: a malformed list, a mesh the cache lacks, and no cache at all.
  const fs::path cache = path("cache");
  fs::create_directories(cache / "data" / "meshes");
  std::ofstream(cache / "data" / "meshes" / "tiny.off") << "OFF\n0 0 0\n";
  const std::string env = "ISECT_MESH_CACHE=" + cache.string();
  expect_one_line_error(run({"report", "--out", path("o"), "--meshes", "tiny,,x"}, env), 2, "--meshes", "o");
  expect_one_line_error(run({"report", "--out", path("o"), "--meshes", "../tiny"}, env), 2, "--meshes", "o");
  expect_one_line_error(run({"report", "--out", path("o"), "--meshes", "bunny00"}, env), 2, "no mesh 'bunny00.off'", "o");
  expect_one_line_error(run({"tradeoff", "--meshes", "nosuch"}, env), 2, "nosuch", "o");
  expect_one_line_error(run({"report", "--out", path("o"), "--meshes", "tiny"}, "ISECT_MESH_CACHE=" + path("none")), 2,
                        "no cached CGAL demo meshes", "o");
}

TEST_F(CliReport, MissingMatplotlibIsOneLineExitOneAndCreatesNothing) {
  const CliRun r = run({"report", "--out", path("o"), "--quick"}, "ISECT_PYTHON=/nonexistent/python3");
  expect_one_line_error(r, 1, "matplotlib", "o");
  EXPECT_NE(r.err.find("python3-matplotlib"), std::string::npos) << r.err;
  // An interpreter that runs but has no matplotlib: the same.
  const CliRun r2 = run({"report", "--out", path("o"), "--quick"}, "ISECT_PYTHON=/bin/false");
  expect_one_line_error(r2, 1, "matplotlib", "o");
}

TEST_F(CliReport, TradeoffPrintsTheTablesAndWritesTheJson) {
  const CliRun r = run({"tradeoff", "--rays", "256", "--kernel", "box.slab,box.slab_robust", "--no-bench", "--json",
                        path("t.json")});
  ASSERT_EQ(r.code, 0) << r.command << "\n" << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_NE(r.out.find("need no false misses on any distribution"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("box.slab_robust"), std::string::npos) << r.out;
  const json j = json::parse(slurp(path("t.json")));
  EXPECT_EQ(j["format"], "isect-report-1");
  EXPECT_FALSE(j["parts"].contains("bench"));
}

TEST_F(CliReport, FuzzCheckpointResumesToTheSameReport) {
  const std::vector<std::string> base = {"fuzz", "--rays", "700", "--kernel", "box.slab_robust,triangle.watertight",
                                         "--dist", "targeted,axis"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = base;
    a.insert(a.end(), extra.begin(), extra.end());
    return run(a);
  };
  ASSERT_EQ(with({"--json", path("one.json")}).code, 0);
  ASSERT_EQ(with({"--checkpoint", path("ck"), "--json", path("a.json")}).code, 0);
  fs::remove(path("ck/fuzz-triangle.watertight-axis-0of1.json"));
  const CliRun r = with({"--checkpoint", path("ck"), "--json", path("b.json")});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(json::parse(slurp(path("a.json"))), json::parse(slurp(path("one.json"))));
  EXPECT_EQ(json::parse(slurp(path("b.json"))), json::parse(slurp(path("one.json"))));
  // A checkpoint of another campaign (other seed) is refused, naming the file.
  const CliRun other = with({"--checkpoint", path("ck"), "--seed", "2"});
  EXPECT_EQ(other.code, 2) << other.err;
  EXPECT_EQ(line_count(other.err), 1u) << other.err;
  EXPECT_NE(other.err.find("fuzz-box.slab_robust-targeted-0of1.json"), std::string::npos) << other.err;
}

}  // namespace
}  // namespace isect
