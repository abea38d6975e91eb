// End-to-end tests of the `isect` command-line tool: runs the built binary (ISECT_CLI_PATH) on
// small scenes and ray files written to a temporary directory, and checks exit codes, stdout,
// stderr and the output files.
//
// Known answers come from geometry chosen so every t is a small integer: axis-aligned rays from
// z = -5 against boxes stacked along z.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.h"
#include "isect/dispatch.h"
#include "isect/io/float_text.h"

namespace fs = std::filesystem;

namespace isect {
namespace {

using testing::CliRun;
using testing::quoted;
using testing::slurp;
using testing::write_file;

// Rows of a CSV text, each split at commas (header included).
std::vector<std::vector<std::string>> csv_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::size_t start = 0;
    for (;;) {
      const std::size_t c = line.find(',', start);
      cells.push_back(line.substr(start, c == std::string::npos ? std::string::npos : c - start));
      if (c == std::string::npos) break;
      start = c + 1;
    }
    rows.push_back(cells);
  }
  return rows;
}

class Cli : public testing::CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    write_file(dir_ / "boxes.json", R"({"primitives": [
        {"type": "box", "lo": [-1, -1, -1], "hi": [1, 1, 1]},
        {"type": "box", "lo": [-1, -1, 3], "hi": [1, 1, 4]},
        {"type": "box", "lo": [0.5, 0.5, -1], "hi": ["0x1p+1", 2, 0]}]})");
    // ray 0: through boxes 0 and 1 (t 4–6, 8–9); ray 1: misses; ray 2: invalid (tnear > tfar);
    // ray 3: ends before box 1 (tfar 7); ray 4: starts inside box 0 (t from 5);
    // ray 5: along +x at y = z = -0.5... inside box 0 only → t 4–6 from x = -5.
    write_file(dir_ / "rays.csv",
               "# test rays\n"
               "ox,oy,oz,dx,dy,dz,tnear,tfar\n"
               "0,0,-5,0,0,1,0,100\n"
               "5,5,-5,0,0,1,0,100\n"
               "0,0,-5,0,0,1,2,1\n"
               "0,0,-5,0,0,1,0,7\n"
               "0,0,-5,0,0,1,5,100\n"
               "-5,-0.5,-0.5,1,0,0,0,100\n");
  }

  // Runs trace on boxes.json + rays.csv with extra args; expects success and returns stdout.
  std::string trace(std::vector<std::string> extra) const {
    std::vector<std::string> args = {"trace", "--scene", path("boxes.json"), "--rays", path("rays.csv")};
    args.insert(args.end(), extra.begin(), extra.end());
    const CliRun r = run(args);
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.err, "") << "stderr is not a terminal, so no progress may appear";
    return r.out;
  }
};

std::vector<std::string> supported_isa_names() {
  std::vector<std::string> out;
  for (Isa isa : kAllIsas)
    if (isa_supported(isa)) out.emplace_back(isa_name(isa));
  return out;
}

std::vector<std::string> box_kernels() {
  std::vector<std::string> out;
  for (const Variant& v : variants())
    if (v.primitive == PrimitiveType::kBox) out.emplace_back(v.name);
  return out;
}

TEST_F(Cli, ListNamesEveryRegisteredVariant) {
  const CliRun r = run({"list"});
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_FALSE(variants().empty());
  for (const Variant& v : variants()) EXPECT_NE(r.out.find(std::string(v.name)), std::string::npos) << v.name;
  for (const std::string& isa : supported_isa_names()) EXPECT_NE(r.out.find(isa), std::string::npos) << isa;
}

TEST_F(Cli, ListJsonMatchesTheRegistry) {
  const CliRun r = run({"list", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["variants"].size(), variants().size());
  for (std::size_t i = 0; i < variants().size(); ++i) {
    const Variant& v = variants()[i];
    const nlohmann::json& e = j["variants"][i];
    EXPECT_EQ(e["name"], std::string(v.name));
    EXPECT_EQ(e["family"], std::string(v.family));
    EXPECT_EQ(e["primitive"], std::string(primitive_name(v.primitive)));
    EXPECT_EQ(e["default"], v.is_default);
    EXPECT_EQ(e["contract"]["never_false_miss"], v.contract.never_false_miss);
    EXPECT_EQ(e["contract"]["never_false_hit"], v.contract.never_false_hit);
    EXPECT_EQ(e["contract"]["isa_identical"], v.contract.isa_identical);
    for (const auto& isa : e["isas"]) {
      const auto parsed = parse_isa(isa.get<std::string>());
      ASSERT_TRUE(parsed.has_value()) << isa;
      EXPECT_TRUE(isa_supported(*parsed)) << isa;
      EXPECT_NE(v.trace[static_cast<int>(*parsed)], nullptr) << isa;
    }
  }
  ASSERT_EQ(j["isas"].size(), static_cast<std::size_t>(kIsaCount));
  for (const auto& isa : j["isas"]) EXPECT_EQ(isa["supported"], isa_supported(*parse_isa(isa["name"].get<std::string>())));
  EXPECT_EQ(j["best_isa"], std::string(isa_name(best_isa())));
}

TEST_F(Cli, ClosestHitsHaveKnownAnswersOnEveryKernelAndIsa) {
  const std::string want =
      "ray,status,t,id\n"
      "0,hit,4,0\n"
      "1,miss,,\n"
      "2,invalid,,\n"
      "3,hit,4,0\n"
      "4,hit,5,0\n"
      "5,hit,4,0\n";
  for (const std::string& kernel : box_kernels())
    for (const std::string& isa : supported_isa_names()) {
      const auto rows = csv_rows(trace({"--kernel", kernel, "--isa", isa}));
      ASSERT_EQ(rows.size(), 7u) << kernel << " " << isa;
      ASSERT_EQ(rows[0], (std::vector<std::string>{"ray", "status", "t", "t_exit", "id", "sub"}));
      std::string got = "ray,status,t,id\n";
      for (std::size_t i = 1; i < rows.size(); ++i) got += rows[i][0] + "," + rows[i][1] + "," + rows[i][2] + "," + rows[i][4] + "\n";
      EXPECT_EQ(got, want) << kernel << " " << isa;
    }
}

TEST_F(Cli, AllQueryListsEveryHitSortedByT) {
  const auto rows = csv_rows(trace({"--query", "all", "--fields", "id,t"}));
  // Columns in fixed order whatever order --fields used.
  ASSERT_EQ(rows[0], (std::vector<std::string>{"ray", "status", "t", "t_exit", "id", "sub"}));
  std::string got;
  for (std::size_t i = 1; i < rows.size(); ++i)
    got += rows[i][0] + "," + rows[i][1] + "," + rows[i][2] + "," + rows[i][3] + "," + rows[i][4] + "\n";
  EXPECT_EQ(got,
            "0,hit,4,6,0\n"
            "0,hit,8,9,1\n"
            "2,invalid,,,\n"
            "3,hit,4,6,0\n"
            "4,hit,5,6,0\n"
            "4,hit,8,9,1\n"
            "5,hit,4,6,0\n");
}

TEST_F(Cli, GridCellsAreReportedAsSubIndices) {
  // Cells 0 and 1 of a 1x1x2 grid span z 6–7 and 7–8: t 11–12 and 12–13 from z = -5.
  write_file(dir_ / "grid.json", R"({"primitives": [
      {"type": "box", "lo": [-1, -1, -1], "hi": [1, 1, 1]},
      {"type": "grid", "lo": [-1, -1, 6], "hi": [1, 1, 8], "cells": [1, 1, 2]}]})");
  write_file(dir_ / "one.csv", "0.25,0.25,-5,0,0,1\n");
  const CliRun r = run({"trace", "--scene", path("grid.json"), "--rays", path("one.csv"), "--query", "all"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out,
            "ray,status,t,t_exit,id,sub\n"
            "0,hit,4,6,0,-1\n"
            "0,hit,11,12,1,0\n"
            "0,hit,12,13,1,1\n");
}

TEST_F(Cli, CountAndAnyQueries) {
  EXPECT_EQ(trace({"--query", "count"}),
            "ray,status,count\n0,hit,2\n1,miss,0\n2,invalid,\n3,hit,1\n4,hit,2\n5,hit,1\n");
  EXPECT_EQ(trace({"--query", "any"}), "ray,status\n0,hit\n1,miss\n2,invalid\n3,hit\n4,hit\n5,hit\n");
}

TEST_F(Cli, NormalsOfTheEntryFace) {
  const auto rows = csv_rows(trace({"--fields", "normal"}));
  ASSERT_EQ(rows[0], (std::vector<std::string>{"ray", "status", "ngx", "ngy", "ngz"}));
  // Ray 0 enters box 0 through z = -1 going +z; ray 5 through x = -1 going +x.
  EXPECT_EQ(io::parse_float(rows[1][4]).value, -1.0f);
  EXPECT_EQ(io::parse_float(rows[6][2]).value, -1.0f);
  EXPECT_EQ(io::parse_float(rows[6][4]).value, 0.0f);
}

TEST_F(Cli, JsonOutputParsesAndAgreesWithCsv) {
  const nlohmann::json j = nlohmann::json::parse(trace({"--format", "json", "--query", "all"}));
  EXPECT_EQ(j["query"], "all");
  ASSERT_EQ(j["results"].size(), 6u);
  EXPECT_EQ(j["results"][0]["status"], "hit");
  ASSERT_EQ(j["results"][0]["hits"].size(), 2u);
  EXPECT_EQ(j["results"][0]["hits"][1]["t"], 8);
  EXPECT_EQ(j["results"][0]["hits"][1]["id"], 1);
  EXPECT_EQ(j["results"][1]["status"], "miss");
  EXPECT_EQ(j["results"][2]["status"], "invalid");
  EXPECT_EQ(j["kernels"].size(), 1u);  // only boxes in the scene
}

TEST_F(Cli, HexOutputReadsBackToTheSameFloats) {
  // t = 4.9 is not a short binary fraction, so decimal and hex spellings differ.
  write_file(dir_ / "odd.csv", "0.1,0.2,-5,0,0,1.25\n");
  const std::vector<std::string> base = {"trace", "--scene", path("boxes.json"), "--rays", path("odd.csv")};
  std::vector<std::string> hex = base;
  hex.push_back("--hex");
  const CliRun d = run(base), h = run(hex);
  ASSERT_EQ(d.code, 0) << d.err;
  ASSERT_EQ(h.code, 0) << h.err;
  const auto dr = csv_rows(d.out), hr = csv_rows(h.out);
  ASSERT_EQ(dr.size(), 2u);
  ASSERT_EQ(hr.size(), 2u);
  EXPECT_EQ(hr[1][2].substr(0, 2), "0x");
  const float td = io::parse_float(dr[1][2]).value, th = io::parse_float(hr[1][2]).value;
  EXPECT_EQ(td, th);
  EXPECT_NEAR(td, 4.0f / 1.25f, 1e-5f);
}

TEST_F(Cli, OutFileIsReplacedOnlyOnSuccess) {
  const std::string out = path("result.csv");
  write_file(out, "previous contents\n");
  std::vector<std::string> args = {"trace", "--scene", path("boxes.json"), "--rays", path("rays.csv"), "--out", out};
  CliRun r = run(args);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(slurp(out).substr(0, 15), "ray,status,t,t_");
  const std::string good = slurp(out);
  write_file(dir_ / "bad.csv", "0,0,-5,0,0,1\n0,0,-5,0,0,x\n");
  args[4] = path("bad.csv");
  r = run(args);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(slurp(out), good) << "a failed run must leave the old file alone";
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  // A missing directory fails while writing (exit 1), not as bad usage.
  args[4] = path("rays.csv");
  args[6] = path("no/such/dir/out.csv");
  r = run(args);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(path("no/such/dir/out.csv")), std::string::npos) << r.err;
}

TEST_F(Cli, BadInputsExitTwoWithOneLineNamingThePlace) {
  write_file(dir_ / "bad_cols.csv", "ox,oy,oz,dx,dy,dz\n0,0,0,0,0,1\n0,0,0,0,0,1,0,1\n");
  write_file(dir_ / "bad_num.csv", "0,0,0,0,0,1\n0,0,0,0,0,1e99\n");
  // The position of a syntax error is the last character read: the closing quote of "lo".
  write_file(dir_ / "syntax.json", "{\"primitives\": [\n  {\"type\": \"box\" \"lo\": [0,0,0]}]}");
  write_file(dir_ / "nan.json", R"({"primitives": [{"type": "box", "lo": [0, 0, 0], "hi": [1, "nan", 1]}]})");
  write_file(dir_ / "cells.json",
             R"({"primitives": [{"type": "grid", "lo": [0, 0, 0], "hi": [1, 1, 1], "cells": [1, 0, 1]}]})");
  const std::string s = path("boxes.json"), r = path("rays.csv");
  struct Case {
    std::vector<std::string> args;
    std::string message;  // must appear in the one stderr line
  };
  std::vector<Case> cases = {
      {{"trace", "--scene", s, "--rays", path("bad_cols.csv")}, path("bad_cols.csv") + ":3: expected 6 columns (as on line 1), got 8"},
      {{"trace", "--scene", s, "--rays", path("bad_num.csv")}, path("bad_num.csv") + ":2: column 6 (dz): out of float range '1e99'"},
      {{"trace", "--scene", path("syntax.json"), "--rays", r}, path("syntax.json") + ":2:21: JSON syntax error"},
      {{"trace", "--scene", path("nan.json"), "--rays", r}, path("nan.json") + ": primitives[0].hi[1]: non-finite value 'nan'"},
      {{"trace", "--scene", path("cells.json"), "--rays", r}, path("cells.json") + ": primitives[0].cells[1]: cell count 0"},
      {{"trace", "--scene", path("missing.json"), "--rays", r}, path("missing.json") + ": cannot open file"},
      {{"trace", "--scene", s, "--rays", r, "--kernel", "box.nonexistent"}, "--kernel: unknown kernel 'box.nonexistent'"},
      {{"trace", "--scene", s, "--rays", r, "--kernel", "grid.dda"}, "--kernel: grid.dda intersects grid primitives but"},
      {{"trace", "--scene", s, "--rays", r, "--query", "any", "--fields", "t"}, "--fields: the any query reports a hit flag only"},
      {{"trace", "--scene", s, "--rays", r, "--query", "nearest"}, "--query: unknown query 'nearest'"},
      {{"trace", "--scene", s, "--rays", r, "--fields", "t,depth"}, "--fields: unknown field 'depth'"},
      {{"trace", "--scene", s, "--rays", r, "--fields", "t,,id"}, "--fields: empty item in list 't,,id'"},
      {{"trace", "--scene", s, "--rays", r, "--isa", "neon"}, "--isa: unknown ISA 'neon'"},
      {{"trace", "--scene", s, "--rays", r, "--format", "xml"}, "--format: unknown format 'xml'"},
      {{"trace", "--scene", s, "--rays", r, "--verbose"}, "unknown option '--verbose'"},
      {{"trace", "--scene", s, "--rays", r, "--rays", r}, "--rays: given more than once"},
      {{"trace", "--scene", s, "--rays"}, "--rays: missing value FILE"},
      {{"trace", "--scene", s, "--out", path("x.csv"), "--rays"}, "--rays: missing value FILE"},
      {{"trace", "--scene", s}, "--rays: required option missing"},
      {{"trace", "--scene", s, "--rays", r, "extra"}, "unexpected argument 'extra'"},
      {{"trace", "--scene", s, "--rays", r, "--hex=yes"}, "--hex: takes no value"},
      {{"list", "--table"}, "unknown option '--table'"},
      {{"teleport"}, "unknown command 'teleport'"},
      {{"--frobnicate"}, "unknown option '--frobnicate'"},
  };
  const std::vector<std::string> box = box_kernels();
  if (box.size() >= 2)
    cases.push_back({{"trace", "--scene", s, "--rays", r, "--kernel", box[0] + "," + box[1]}, "name at most one per type"});
  for (Isa isa : kAllIsas)
    if (!isa_supported(isa))
      cases.push_back({{"trace", "--scene", s, "--rays", r, "--isa", std::string(isa_name(isa))},
                       "--isa: " + std::string(isa_name(isa)) + " is not supported on this CPU"});

  for (const Case& c : cases) {
    std::vector<std::string> args = c.args;
    const bool traces = args[0] == "trace" && std::find(args.begin(), args.end(), "--out") == args.end();
    if (traces) {
      args.push_back("--out");
      args.push_back(path("never.csv"));
    }
    const CliRun run_result = run(args);
    std::string shown;
    for (const std::string& a : c.args) shown += a + " ";
    EXPECT_EQ(run_result.code, 2) << shown << "\n" << run_result.err;
    EXPECT_EQ(run_result.out, "") << shown;
    EXPECT_NE(run_result.err.find(c.message), std::string::npos) << shown << "\nstderr: " << run_result.err;
    ASSERT_FALSE(run_result.err.empty()) << shown;
    EXPECT_EQ(run_result.err.find('\n'), run_result.err.size() - 1) << "one line only: " << run_result.err;
    EXPECT_FALSE(fs::exists(path("never.csv"))) << shown;
  }
}

TEST_F(Cli, NoArgumentsIsAUsageError) {
  const CliRun r = run({});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("usage: isect"), std::string::npos);
  EXPECT_EQ(r.out, "");
}

TEST_F(Cli, HelpAndVersion) {
  CliRun r = run({"--help"});
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("trace"), std::string::npos);
  EXPECT_NE(r.out.find("list"), std::string::npos);
  r = run({"trace", "--help"});
  EXPECT_EQ(r.code, 0);
  for (const char* flag : {"--scene", "--rays", "--kernel", "--query", "--fields", "--isa", "--out", "--format", "--hex"})
    EXPECT_NE(r.out.find(flag), std::string::npos) << flag;
  r = run({"list", "--help"});
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("--json"), std::string::npos);
  r = run({"--version"});
  EXPECT_EQ(r.code, 0);
  EXPECT_EQ(r.out.rfind("isect ", 0), 0u) << r.out;
  EXPECT_EQ(r.out.back(), '\n');
}

TEST_F(Cli, RaysFromStandardInput) {
  const std::string cmd = quoted(ISECT_CLI_PATH) + " trace --scene " + quoted(path("boxes.json")) +
                          " --rays - --query count < " + quoted(path("rays.csv")) + " > " + quoted(path("o.csv"));
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(slurp(path("o.csv")), "ray,status,count\n0,hit,2\n1,miss,0\n2,invalid,\n3,hit,1\n4,hit,2\n5,hit,1\n");
}

}  // namespace
}  // namespace isect
