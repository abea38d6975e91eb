// End-to-end tests of `isect fuzz`, `isect merge` and `isect bench`: runs the built binary
// (ISECT_CLI_PATH) in a temporary directory and checks exit codes, stdout, stderr and the JSON
// files.
//
// The campaigns are small (2000 rays, two distributions, one kernel) so the whole file runs in a
// few seconds. The campaign seed is fixed by the command line (--seed, default 1) and printed by
// every failing expectation through the command line it quotes.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.h"
#include "isect/dispatch.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace isect {
namespace {

using testing::CliRun;
using testing::line_count;
using testing::slurp;
using testing::write_file;

// Keys every fuzz cell has (docs/cli.md, "fuzz JSON").
const char* const kCellKeys[] = {
    "kernel",          "isa",          "dist",           "rays",          "seed",
    "invalid_rays",    "reference_hits", "false_hits",   "false_misses",  "status_errors",
    "bad_t",           "normal_mismatches", "ulp_p50",   "ulp_p99",       "ulp_max",
    "ulp_samples",     "ulp_histogram", "isa_identical", "isa_mismatches", "isa_compared",
    "embree_compared", "embree_mismatches", "embree_sided", "embree_unrepresentable", "contract",
    "broken",          "first_failures",
};

class CliFuzz : public testing::CliTest {
 protected:
  // The small campaign of these tests, with extra flags, its JSON written to `name`.
  CliRun fuzz(const std::string& name, std::vector<std::string> extra = {}) const {
    std::vector<std::string> args = {"fuzz",     "--rays",   "2000",           "--dist", "targeted,axis",
                                     "--kernel", "box.slab_robust", "--json", path(name)};
    args.insert(args.end(), extra.begin(), extra.end());
    return run(args);
  }
  json read_json(const std::string& name) const { return json::parse(slurp(dir_ / name)); }

  // Expects exit 2, one line on stderr naming `place`, nothing on stdout, and `out` not created.
  void expect_usage_error(const CliRun& r, const std::string& place, const std::string& out = "") const {
    EXPECT_EQ(r.code, 2) << r.command << "\n" << r.err;
    EXPECT_EQ(line_count(r.err), 1u) << r.command << "\n" << r.err;
    EXPECT_NE(r.err.find(place), std::string::npos) << r.command << ": message should name " << place << "\n" << r.err;
    EXPECT_EQ(r.out, "") << r.command;
    if (!out.empty()) {
      EXPECT_FALSE(fs::exists(dir_ / out)) << r.command << " created " << out;
    }
  }
};

std::vector<std::string> supported_isa_names() {
  std::vector<std::string> out;
  for (Isa isa : kAllIsas)
    if (isa_supported(isa)) out.emplace_back(isa_name(isa));
  return out;
}

TEST_F(CliFuzz, HelpListsTheNewCommands) {
  const CliRun r = run({"--help"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* c : {"fuzz", "merge", "bench"}) {
    EXPECT_NE(r.out.find(std::string("  ") + c + " "), std::string::npos) << c;
    const CliRun h = run({c, "--help"});
    EXPECT_EQ(h.code, 0) << c << ": " << h.err;
    EXPECT_NE(h.out.find(std::string("usage: isect ") + c), std::string::npos) << c << ": " << h.out;
  }
}

TEST_F(CliFuzz, SmallCampaignHoldsAndWritesTheDocumentedJson) {
  const CliRun r = fuzz("f.json");
  ASSERT_EQ(r.code, 0) << r.command << "\n" << r.out << r.err;
  // stderr is not a terminal, so no progress may appear; only ISAs this CPU lacks are named.
  std::istringstream err(r.err);
  for (std::string line; std::getline(err, line);)
    EXPECT_EQ(line.rfind("isect fuzz: skipping ", 0), 0u) << "unexpected stderr line: " << line;
  const json j = read_json("f.json");
  EXPECT_EQ(j.at("format"), "isect-fuzz-1");
  EXPECT_EQ(j.at("seed"), 1);
  EXPECT_EQ(j.at("rays"), 2000);
  EXPECT_EQ(j.at("shard"), 0);
  EXPECT_EQ(j.at("shards"), 1);
  EXPECT_EQ(j.at("all_held"), true);
  const std::vector<std::string> isas = supported_isa_names();
  ASSERT_EQ(j.at("cells").size(), isas.size() * 2);
  std::set<std::string> seen;
  for (const json& c : j.at("cells")) {
    for (const char* key : kCellKeys) EXPECT_TRUE(c.contains(key)) << key << " missing in " << c.dump();
    EXPECT_EQ(c.at("kernel"), "box.slab_robust");
    EXPECT_TRUE(c.at("dist") == "targeted" || c.at("dist") == "axis") << c.at("dist");
    EXPECT_EQ(c.at("rays"), 2000);
    EXPECT_EQ(c.at("seed"), 1);
    EXPECT_EQ(c.at("contract"), "held");
    // box.slab_robust promises never to miss: the campaign must have counted none.
    EXPECT_EQ(c.at("false_misses"), 0);
    seen.insert(c.at("isa").get<std::string>() + " " + c.at("dist").get<std::string>());
    // The table shows one row per cell.
    EXPECT_NE(r.out.find(c.at("isa").get<std::string>()), std::string::npos);
  }
  EXPECT_EQ(seen.size(), isas.size() * 2) << "cells repeat";
  EXPECT_NE(r.out.find("box.slab_robust"), std::string::npos);
  EXPECT_NE(r.out.find("every contract held"), std::string::npos) << r.out;
}

TEST_F(CliFuzz, ThreadCountDoesNotChangeTheCells) {
  ASSERT_EQ(fuzz("all.json").code, 0);
  ASSERT_EQ(fuzz("one.json", {"--threads", "1"}).code, 0);
  EXPECT_EQ(read_json("all.json"), read_json("one.json"));
}

TEST_F(CliFuzz, MergedShardsEqualTheUnshardedRun) {
  ASSERT_EQ(fuzz("full.json").code, 0);
  ASSERT_EQ(fuzz("s0.json", {"--shard", "0/2"}).code, 0);
  ASSERT_EQ(fuzz("s1.json", {"--shard", "1/2"}).code, 0);
  const json s0 = read_json("s0.json"), s1 = read_json("s1.json"), full = read_json("full.json");
  EXPECT_EQ(s1.at("shard"), 1);
  EXPECT_EQ(s1.at("shards"), 2);
  ASSERT_EQ(s0.at("cells").size(), full.at("cells").size());
  for (std::size_t k = 0; k < full.at("cells").size(); ++k) {
    const auto a = s0["cells"][k]["rays"].get<std::uint64_t>(), b = s1["cells"][k]["rays"].get<std::uint64_t>();
    EXPECT_GT(a, 0u);
    EXPECT_GT(b, 0u);
    EXPECT_EQ(a + b, 2000u) << "shards must split the cases without overlap";
  }
  // Order on the command line does not matter.
  const CliRun m = run({"merge", path("s1.json"), path("s0.json"), "--json", path("merged.json")});
  ASSERT_EQ(m.code, 0) << m.command << "\n" << m.err;
  const json merged = read_json("merged.json");
  EXPECT_EQ(merged.at("shard"), 0);
  EXPECT_EQ(merged.at("shards"), 1);
  EXPECT_EQ(merged.at("cells"), full.at("cells"));
  EXPECT_EQ(merged, full);

  // Three shards as well, merged in a scrambled order.
  for (int s = 0; s < 3; ++s)
    ASSERT_EQ(fuzz(std::string("t") + std::to_string(s) + ".json", {"--shard", std::to_string(s) + "/3"}).code, 0);
  const CliRun m3 = run({"merge", path("t2.json"), path("t0.json"), path("t1.json"), "--json", path("m3.json")});
  ASSERT_EQ(m3.code, 0) << m3.err;
  EXPECT_EQ(read_json("m3.json").at("cells"), full.at("cells"));
  // The merged table is the unsharded table.
  const CliRun plain = run({"merge", path("full.json")});
  ASSERT_EQ(plain.code, 0) << plain.err;
  EXPECT_EQ(m3.out, plain.out);
}

TEST_F(CliFuzz, MergeRejectsAMissingShard) {
  ASSERT_EQ(fuzz("s0.json", {"--shard", "0/2"}).code, 0);
  expect_usage_error(run({"merge", path("s0.json"), "--json", path("m.json")}), path("s0.json"), "m.json");
}

TEST_F(CliFuzz, MergeRejectsTheSameShardTwice) {
  ASSERT_EQ(fuzz("s0.json", {"--shard", "0/2"}).code, 0);
  ASSERT_EQ(fuzz("s1.json", {"--shard", "1/2"}).code, 0);
  fs::copy_file(dir_ / "s0.json", dir_ / "again.json");
  const CliRun r = run({"merge", path("s0.json"), path("s1.json"), path("again.json"), "--json", path("m.json")});
  expect_usage_error(r, path("again.json"), "m.json");
  expect_usage_error(run({"merge", path("s0.json"), path("s0.json")}), path("s0.json"));
}

TEST_F(CliFuzz, MergeRejectsShardsOfDifferentCampaigns) {
  ASSERT_EQ(fuzz("s0.json", {"--shard", "0/2"}).code, 0);
  ASSERT_EQ(fuzz("seed2.json", {"--shard", "1/2", "--seed", "2"}).code, 0);
  expect_usage_error(run({"merge", path("s0.json"), path("seed2.json")}), path("seed2.json"));
  // Same seed, rays and shard count, but other cells: not the same campaign either.
  ASSERT_EQ(run({"fuzz", "--rays", "2000", "--dist", "grazing", "--kernel", "box.slab_robust", "--shard", "1/2",
                 "--json", path("other.json")})
                .code,
            0);
  expect_usage_error(run({"merge", path("s0.json"), path("other.json")}), path("other.json"));
  ASSERT_EQ(fuzz("t1.json", {"--shard", "1/3"}).code, 0);
  expect_usage_error(run({"merge", path("s0.json"), path("t1.json")}), path("t1.json"));
}

TEST_F(CliFuzz, MergeRejectsCorruptFilesNamingFileAndField) {
  ASSERT_EQ(fuzz("s0.json", {"--shard", "0/2"}).code, 0);
  ASSERT_EQ(fuzz("s1.json", {"--shard", "1/2"}).code, 0);
  const std::string good = slurp(dir_ / "s1.json");
  write_file(dir_ / "cut.json", good.substr(0, good.size() / 2));
  expect_usage_error(run({"merge", path("s0.json"), path("cut.json"), "--json", path("m.json")}), path("cut.json"),
                     "m.json");

  json j = json::parse(good);
  j["cells"][1]["false_hits"] = "many";
  write_file(dir_ / "type.json", j.dump());
  expect_usage_error(run({"merge", path("s0.json"), path("type.json")}), path("type.json") + ": cells[1].false_hits");

  j = json::parse(good);
  j["cells"][0]["false_misses"] = -1;
  write_file(dir_ / "negative.json", j.dump());
  expect_usage_error(run({"merge", path("s0.json"), path("negative.json")}),
                     path("negative.json") + ": cells[0].false_misses");

  j = json::parse(good);
  j["cells"][0].erase("ulp_histogram");
  write_file(dir_ / "missing.json", j.dump());
  const CliRun missing = run({"merge", path("s0.json"), path("missing.json")});
  expect_usage_error(missing, path("missing.json"));
  EXPECT_NE(missing.err.find("ulp_histogram"), std::string::npos) << missing.err;

  j = json::parse(good);
  j["format"] = "something-else";
  write_file(dir_ / "format.json", j.dump());
  expect_usage_error(run({"merge", path("s0.json"), path("format.json")}), path("format.json") + ": format");

  write_file(dir_ / "array.json", "[1, 2]");
  expect_usage_error(run({"merge", path("s0.json"), path("array.json")}), path("array.json"));
  expect_usage_error(run({"merge", path("s0.json"), path("absent.json")}), path("absent.json"));
  expect_usage_error(run({"merge", path("s0.json"), dir_.string()}), dir_.string());
  expect_usage_error(run({"merge"}), "no report files");
}

TEST_F(CliFuzz, MergeExitsOneAndShowsTheFailuresWhenAContractIsBroken) {
  ASSERT_EQ(fuzz("s0.json", {"--shard", "0/2"}).code, 0);
  ASSERT_EQ(fuzz("s1.json", {"--shard", "1/2"}).code, 0);
  // A false miss breaks box.slab_robust's contract; merge re-checks contracts from the counts.
  // Case 0 is the smallest index, so it stays among the first failures kept after merging.
  json j = read_json("s0.json");
  const std::string what = "false miss: ray org=(0x1p+0,0x0p+0,0x0p+0) dir=(0x0p+0,0x1p+0,0x0p+0)";
  j["cells"][0]["false_misses"] = 3;
  j["cells"][0]["first_failures"] = json::array({{{"case", 0}, {"what", what}}});
  write_file(dir_ / "s0.json", j.dump());
  const CliRun r = run({"merge", path("s0.json"), path("s1.json"), "--json", path("m.json")});
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.out.find("BROKEN"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("case 0: " + what), std::string::npos) << r.out;
  const json m = read_json("m.json");
  EXPECT_EQ(m.at("all_held"), false);
  std::size_t broken = 0;
  for (const json& c : m.at("cells")) broken += c.at("contract") == "broken";
  EXPECT_EQ(broken, 1u);
}

TEST_F(CliFuzz, FuzzRejectsBadUsage) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--kernel", "box.nope"}, "--kernel"},
      {{"--kernel", "box.slab,"}, "--kernel"},
      {{"--dist", "sideways"}, "--dist"},
      {{"--isa", "mmx"}, "--isa"},
      {{"--shard", "2/2"}, "--shard"},
      {{"--shard", "1"}, "--shard"},
      {{"--shard", "0/0"}, "--shard"},
      {{"--shard", "-1/2"}, "--shard"},
      {{"--shard", "a/b"}, "--shard"},
      {{"--rays", "0"}, "--rays"},
      {{"--rays", "12x"}, "--rays"},
      {{"--seed", "-3"}, "--seed"},
      {{"--threads", "many"}, "--threads"},
      {{"--bogus"}, "--bogus"},
      {{"stray"}, "stray"},
  };
  for (const auto& [extra, place] : cases) {
    std::vector<std::string> args = {"fuzz", "--json", path("f.json")};
    args.insert(args.end(), extra.begin(), extra.end());
    expect_usage_error(run(args), place, "f.json");
  }
  for (Isa isa : kAllIsas)
    if (!isa_supported(isa)) expect_usage_error(run({"fuzz", "--isa", std::string(isa_name(isa))}), "--isa");
  // stdout holds the table, so the report cannot go there too.
  expect_usage_error(run({"fuzz", "--json", "-"}), "--json");
  expect_usage_error(run({"fuzz", "--json", ""}), "--json");
}

TEST_F(CliFuzz, FuzzWritesNothingWhenTheJsonCannotBeWritten) {
  const CliRun r = fuzz("no/such/dir/f.json");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(line_count(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("no/such/dir/f.json"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "") << "the table must not appear when the report could not be written";
}

TEST_F(CliFuzz, BenchTinyBatchWritesParsableJson) {
  const CliRun r = run({"bench", "--batch", "256", "--reps", "3", "--min-time", "0.01", "--kernel", "box.slab",
                        "--isa", "auto", "--json", path("b.json")});
  ASSERT_EQ(r.code, 0) << r.command << "\n" << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_NE(r.out.find("box.slab"), std::string::npos) << r.out;
  const json j = read_json("b.json");
  for (const char* key : {"schema", "options", "bandwidth", "rows", "skipped", "embree_status"})
    EXPECT_TRUE(j.contains(key)) << key;
  ASSERT_EQ(j.at("rows").size(), 1u) << j.dump();
  const json& row = j["rows"][0];
  EXPECT_EQ(row.at("variant"), "box.slab");
  EXPECT_EQ(row.at("isa"), std::string(isa_name(best_isa())));
  EXPECT_EQ(row.at("rays"), 256);
  EXPECT_EQ(row.at("query"), "closest");
  EXPECT_EQ(j.at("options").at("repetitions"), 3);
}

TEST_F(CliFuzz, BenchMapsQueryAllToEveryTimedQuery) {
  const CliRun r = run({"bench", "--batch", "64", "--reps", "1", "--min-time", "0.001", "--kernel", "box.slab",
                        "--isa", "scalar", "--query", "all", "--no-embree", "--json", path("b.json")});
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = read_json("b.json");
  ASSERT_EQ(j.at("rows").size(), 3u) << j.dump();
  std::set<std::string> queries;
  for (const json& row : j.at("rows")) queries.insert(row.at("query").get<std::string>());
  EXPECT_EQ(queries, (std::set<std::string>{"closest", "any", "count"}));
}

TEST_F(CliFuzz, BenchObligationsWritesEveryLevelAndTheKernel) {
  const CliRun r = run({"bench", "--obligations", "--kernel", "box.slab,triangle.moller", "--batch", "256", "--reps",
                        "2", "--min-time", "0.005", "--isa", "auto", "--json", path("o.json")});
  ASSERT_EQ(r.code, 0) << r.command << "\n" << r.err;
  EXPECT_NE(r.out.find("zero directions"), std::string::npos) << r.out;
  const json j = read_json("o.json");
  EXPECT_EQ(j.at("schema"), "isect.obligations/1");
  ASSERT_EQ(j.at("levels").size(), 10u) << j.dump();
  ASSERT_EQ(j.at("kernels").size(), 2u) << j.dump();
  EXPECT_EQ(j["kernels"][0].at("variant"), "box.slab");
  EXPECT_EQ(j["kernels"][1].at("variant"), "triangle.moller");
  EXPECT_EQ(j["kernels"][1].at("fields"), "t,id");
  EXPECT_EQ(j["kernels"][0].at("isa"), std::string(isa_name(best_isa())));
  // Embree on the same rays, one row per ladder and batch: measured, or null with the reason.
  ASSERT_EQ(j.at("embree").size(), 2u) << j.dump();
  for (const json& e : j["embree"]) {
    ASSERT_TRUE(e.contains("status")) << e.dump();
    if (e["status"] == "measured") EXPECT_GT(e["ratio_plain"]["median"].get<double>(), 0.0) << e.dump();
    else EXPECT_TRUE(e["ratio_plain"].is_null()) << e.dump();
  }
  EXPECT_NE(r.out.find("Embree rtcIntersect16"), std::string::npos) << r.out;
  // --no-embree leaves Embree out; the double ladder is the float textbook loop, then the double one.
  const CliRun d = run({"bench", "--obligations", "--kernel", "triangle.moller_double", "--batch", "256", "--reps", "2",
                        "--min-time", "0.005", "--isa", "auto", "--no-embree", "--json", path("d.json")});
  ASSERT_EQ(d.code, 0) << d.command << "\n" << d.err;
  const json dj = read_json("d.json");
  EXPECT_TRUE(dj.at("embree").empty()) << dj.dump();
  ASSERT_EQ(dj.at("levels").size(), 6u) << dj.dump();
  EXPECT_EQ(dj["levels"][0].at("obligation"), "plain");
  EXPECT_EQ(dj["levels"][1].at("obligation"), "in double precision");
  EXPECT_EQ(dj["levels"][5].at("obligation"), "subnormal directions");
  ASSERT_EQ(dj.at("kernels").size(), 1u) << dj.dump();
  EXPECT_EQ(dj["kernels"][0].at("variant"), "triangle.moller_double");
  // Options that do not apply are refused, not ignored.
  for (const char* flag : {"--query", "--crossover"}) {
    std::vector<std::string> args = {"bench", "--obligations", "--json", path("p.json"), flag};
    if (std::string(flag) == "--query") args.push_back("any");
    expect_usage_error(run(args), flag, "p.json");
  }
  // So is a kernel without an obliged loop.
  expect_usage_error(run({"bench", "--obligations", "--kernel", "box.slab_robust", "--json", path("p.json")}), "--kernel",
                     "p.json");
}

TEST_F(CliFuzz, BenchRoofWritesEveryOperationOfEveryIsa) {
  const CliRun r = run({"bench", "--roof", "--isa", "scalar", "--reps", "2", "--min-time", "0.002", "--json",
                        path("roof.json")});
  ASSERT_EQ(r.code, 0) << r.command << "\n" << r.err;
  EXPECT_NE(r.out.find("float mul+add"), std::string::npos) << r.out;
  const json j = read_json("roof.json");
  EXPECT_EQ(j.at("schema"), "isect.roof/1");
  ASSERT_EQ(j.at("rows").size(), 10u) << j.dump();  // perf::kAllRoofOps
  for (const json& row : j.at("rows")) {
    EXPECT_EQ(row.at("isa"), "scalar");
    EXPECT_GT(row.at("ops_per_s").at("median").get<double>(), 0.0) << row.dump();
  }
  // Options about kernels and rays do not apply and are refused, not ignored.
  for (const char* flag : {"--kernel", "--batch", "--obligations"}) {
    std::vector<std::string> args = {"bench", "--roof", "--json", path("q.json"), flag};
    if (std::string(flag) != "--obligations") args.push_back(std::string(flag) == "--kernel" ? "box.slab" : "64");
    expect_usage_error(run(args), flag, "q.json");
  }
  expect_usage_error(run({"bench", "--roof", "--isa", "mmx", "--json", path("q.json")}), "--isa", "q.json");
}

TEST_F(CliFuzz, BenchRejectsBadUsage) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--kernel", "box.nope"}, "--kernel"}, {{"--batch", "0"}, "--batch"},
      {{"--batch", "1,,2"}, "--batch"},      {{"--query", "sometimes"}, "--query"},
      {{"--reps", "0"}, "--reps"},           {{"--min-time", "-1"}, "--min-time"},
      {{"--min-time", "soon"}, "--min-time"}, {{"--isa", "mmx"}, "--isa"},
  };
  for (const auto& [extra, place] : cases) {
    std::vector<std::string> args = {"bench", "--json", path("b.json")};
    args.insert(args.end(), extra.begin(), extra.end());
    expect_usage_error(run(args), place, "b.json");
  }
}

}  // namespace
}  // namespace isect
