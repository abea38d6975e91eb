// End-to-end tests of `isect trace` on mesh scenes: the count query on segments against a cube
// read from an OFF file, `--query inside` (point-in-mesh parity) on inside and outside points and
// nested shells, its JSON form, and bad input (missing or malformed mesh files, options the query
// does not take) giving one line on stderr, exit 2 and no output. Runs the built binary
// (ISECT_CLI_PATH) in a temporary directory, like tests/cli_test.cpp.
//
// The cube is [-1, 1]³ with its six faces as quads in the OFF file, fan-triangulated by the loader
// along the diagonal from each face's first vertex; the query directions are skewed so that no ray
// crosses a diagonal or an edge, except in the one test that shows what happens when one does.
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

#include "isect/dispatch.h"

namespace fs = std::filesystem;

namespace isect {
namespace {

struct CliRun {
  int code = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_file(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

constexpr const char* kCubeOff =
    "OFF\n"
    "# the cube [-1, 1]^3, faces wound outward\n"
    "8 6 0\n"
    "-1 -1 -1\n"
    "1 -1 -1\n"
    "1 1 -1\n"
    "-1 1 -1\n"
    "-1 -1 1\n"
    "1 -1 1\n"
    "1 1 1\n"
    "-1 1 1\n"
    "4 0 3 2 1\n"
    "4 4 5 6 7\n"
    "4 0 1 5 4\n"
    "4 2 3 7 6\n"
    "4 0 4 7 3\n"
    "4 1 2 6 5\n";

// A direction that crosses the cube's faces away from their diagonals and edges from every query
// point below (the same kind of skew campaign/leaks.cpp uses for its exact parity).
constexpr const char* kSkew = "0x1.3p-3,-0x1.7p-4,1";

class CliTriangle : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/isect_cli_triangle_XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    fs::create_directory(dir_ / "meshes");
    write_file(dir_ / "meshes" / "cube.off", kCubeOff);
    write_file(dir_ / "cube.json", R"({"primitives": [{"type": "mesh", "file": "meshes/cube.off"}]})");
    // A hollow shell: the cube and the same cube at half size inside it.
    write_file(dir_ / "shell.json", R"({"primitives": [
        {"type": "mesh", "file": "meshes/cube.off"},
        {"type": "mesh", "file": "meshes/cube.off", "transform": {"scale": 0.5}}]})");
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  CliRun run(const std::vector<std::string>& args) const {
    // Built by appending: GCC 12 warns falsely (-Wrestrict) on " " + std::string here.
    std::string cmd = quoted(ISECT_CLI_PATH);
    for (const std::string& a : args) cmd.append(" ").append(quoted(a));
    cmd.append(" > ").append(quoted((dir_ / "stdout").string()));
    cmd.append(" 2> ").append(quoted((dir_ / "stderr").string())).append(" < /dev/null");
    const int status = std::system(cmd.c_str());
    CliRun r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(dir_ / "stdout");
    r.err = slurp(dir_ / "stderr");
    return r;
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  /// trace with the given scene and rays text, expecting success; returns stdout.
  std::string trace(const std::string& scene, const std::string& rays, std::vector<std::string> extra) const {
    write_file(dir_ / "rays.csv", rays);
    std::vector<std::string> args = {"trace", "--scene", path(scene), "--rays", path("rays.csv")};
    args.insert(args.end(), extra.begin(), extra.end());
    const CliRun r = run(args);
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    return r.out;
  }

  fs::path dir_;
};

std::vector<std::string> supported_isa_names() {
  std::vector<std::string> out;
  for (Isa isa : kAllIsas)
    if (isa_supported(isa)) out.emplace_back(isa_name(isa));
  return out;
}

std::vector<std::string> triangle_kernels() {
  std::vector<std::string> out;
  for (const Variant& v : variants())
    if (v.primitive == PrimitiveType::kTriangle) out.emplace_back(v.name);
  return out;
}

// Segments along +x at y = 0.1, z = 0.2 from x = -3: the faces x = -1 and x = 1 are crossed at
// t = 2 and t = 4. A segment crosses the surface as often as its [tnear, tfar] contains those.
TEST_F(CliTriangle, CountOnSegmentsThroughAnOffCube) {
  const std::string rays =
      "ox,oy,oz,dx,dy,dz,tnear,tfar\n"
      "-3,0.1,0.2,1,0,0,0,1\n"      // ends before the cube
      "-3,0.1,0.2,1,0,0,0,2.5\n"    // ends inside
      "-3,0.1,0.2,1,0,0,0,10\n"     // through it
      "-3,0.1,0.2,1,0,0,2.5,10\n"   // starts inside
      "-3,0.1,0.2,1,0,0,2,4\n"      // both ends on the surface: closed interval
      "-3,0.1,0.2,1,0,0,2.5,3.5\n"  // inside only
      "-3,5,0.2,1,0,0,0,10\n"       // beside it
      "-3,0.1,0.2,1,0,0,3,2\n";     // tnear > tfar: invalid
  const std::string want =
      "ray,status,count\n0,miss,0\n1,hit,1\n2,hit,2\n3,hit,1\n4,hit,2\n5,miss,0\n6,miss,0\n7,invalid,\n";
  for (const std::string& kernel : triangle_kernels())
    for (const std::string& isa : supported_isa_names())
      EXPECT_EQ(trace("cube.json", rays, {"--query", "count", "--kernel", kernel, "--isa", isa}), want)
          << kernel << " " << isa;
}

TEST_F(CliTriangle, InsideByParity) {
  // Origins are the query points; tnear and tfar are left to their defaults (0, the largest float).
  std::string rays = "ox,oy,oz,dx,dy,dz\n";
  for (const char* p : {"0,0,0", "0.9,-0.95,0.5", "-0.99,0.99,-0.99", "2,0,0", "0,0,-1.5", "5,5,5", "0,0,1.001"})
    rays += std::string(p) + "," + kSkew + "\n";
  rays += std::string("nan,0,0,") + kSkew + "\n";
  const std::string want =
      "ray,status,count,inside\n"
      "0,hit,1,true\n"
      "1,hit,1,true\n"
      "2,hit,1,true\n"
      "3,miss,0,false\n"
      "4,hit,2,false\n"  // below the cube, looking up through it
      "5,miss,0,false\n"
      "6,miss,0,false\n"  // just above the top face, looking up
      "7,invalid,,\n";
  for (const std::string& kernel : triangle_kernels())
    for (const std::string& isa : supported_isa_names())
      EXPECT_EQ(trace("cube.json", rays, {"--query", "inside", "--kernel", kernel, "--isa", isa}), want)
          << kernel << " " << isa;
}

TEST_F(CliTriangle, InsideANestedShellIsOutside) {
  std::string rays;
  for (const char* p : {"0,0,0", "0.75,0.1,0", "0.25,-0.3,0.1", "-0.8,0.8,0.8", "3,0,0"})
    rays += std::string(p) + "," + kSkew + "\n";
  EXPECT_EQ(trace("shell.json", rays, {"--query", "inside"}),
            "ray,status,count,inside\n0,hit,2,false\n1,hit,1,true\n2,hit,2,false\n3,hit,1,true\n4,miss,0,false\n");
}

TEST_F(CliTriangle, InsideAsJson) {
  const std::string rays = std::string("0,0,0,") + kSkew + "\n3,0,0," + kSkew + "\nnan,0,0," + kSkew + "\n";
  const nlohmann::json j = nlohmann::json::parse(trace("cube.json", rays, {"--query", "inside", "--format", "json"}));
  EXPECT_EQ(j["query"], "inside");
  EXPECT_EQ(j["kernels"], nlohmann::json::array({"triangle.watertight"}));
  EXPECT_EQ(j["fields"], nlohmann::json::array());
  EXPECT_EQ(j["rays"], 3);
  ASSERT_EQ(j["results"].size(), 3u);
  EXPECT_EQ(j["results"][0], nlohmann::json::parse(R"({"ray": 0, "status": "hit", "count": 1, "inside": true})"));
  EXPECT_EQ(j["results"][1], nlohmann::json::parse(R"({"ray": 1, "status": "miss", "count": 0, "inside": false})"));
  EXPECT_EQ(j["results"][2], nlohmann::json::parse(R"({"ray": 2, "status": "invalid"})"));
}

// The limit docs/cli.md states: an axis ray from (0.25, 0.25, 0.25) meets the face x = 1 exactly on
// its diagonal (y = z), where both triangles of the face contain the point and both are counted.
TEST_F(CliTriangle, ACrossingOnASharedEdgeCountsOncePerTriangle) {
  EXPECT_EQ(trace("cube.json", "0.25,0.25,0.25,1,0,0\n", {"--query", "inside", "--kernel", "triangle.watertight"}),
            "ray,status,count,inside\n0,hit,2,false\n");
  EXPECT_EQ(trace("cube.json", std::string("0.25,0.25,0.25,") + kSkew + "\n", {"--query", "inside"}),
            "ray,status,count,inside\n0,hit,1,true\n");
}

TEST_F(CliTriangle, HelpNamesTheInsideQuery) {
  const CliRun r = run({"trace", "--help"});
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("closest | any | all | count | inside"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--query inside is a point-in-mesh test by parity"), std::string::npos) << r.out;
}

TEST_F(CliTriangle, BadInputExitsTwoWithOneLineAndNoOutput) {
  write_file(dir_ / "rays.csv", std::string("0,0,0,") + kSkew + "\n");
  write_file(dir_ / "missing.json", R"({"primitives": [{"type": "mesh", "file": "meshes/nowhere.off"}]})");
  // Line 5 has two coordinates; line 12 names vertex 8 of 0 … 7; one file ends after 5 faces.
  std::string short_vertex = kCubeOff;
  short_vertex.replace(short_vertex.find("\n1 -1 -1\n"), 9, "\n1 -1\n");
  write_file(dir_ / "meshes" / "short_vertex.off", short_vertex);
  std::string bad_index = kCubeOff;
  bad_index.replace(bad_index.find("4 0 3 2 1\n"), 10, "4 0 3 2 8\n");
  write_file(dir_ / "meshes" / "bad_index.off", bad_index);
  std::string truncated = kCubeOff;
  truncated.erase(truncated.find("4 1 2 6 5\n"));
  write_file(dir_ / "meshes" / "truncated.off", truncated);
  write_file(dir_ / "meshes" / "not_off.off", "PLY\n8 6 0\n");
  for (const char* name : {"short_vertex", "bad_index", "truncated", "not_off"})
    write_file(dir_ / (std::string(name) + ".json"),
               std::string(R"({"primitives": [{"type": "mesh", "file": "meshes/)") + name + R"(.off"}]})");
  write_file(dir_ / "mixed.json", R"({"primitives": [{"type": "mesh", "file": "meshes/cube.off"},
                                                      {"type": "box", "lo": [5, 5, 5], "hi": [6, 6, 6]}]})");
  const std::string r = path("rays.csv");
  struct Case {
    std::vector<std::string> args;
    std::string message;  // must appear in the one stderr line
  };
  const std::vector<Case> cases = {
      {{"--scene", path("missing.json"), "--rays", r}, "primitives[0].file: "},
      {{"--scene", path("missing.json"), "--rays", r}, "nowhere.off"},
      {{"--scene", path("short_vertex.json"), "--rays", r}, "short_vertex.off:5:"},
      {{"--scene", path("bad_index.json"), "--rays", r}, "bad_index.off:12:"},
      {{"--scene", path("truncated.json"), "--rays", r}, "truncated.off"},
      {{"--scene", path("not_off.json"), "--rays", r}, "not_off.off:1:"},
      {{"--scene", path("cube.json"), "--rays", r, "--query", "inside", "--fields", "t"},
       "--fields: the inside query reports a count and a parity only"},
      {{"--scene", path("mixed.json"), "--rays", r, "--query", "inside"},
       "--query inside: " + path("mixed.json") + " has box primitives"},
      {{"--scene", path("cube.json"), "--rays", r, "--query", "outside"},
       "--query: unknown query 'outside' (expected closest, any, all, count or inside)"},
  };
  for (const Case& c : cases)
    for (const std::string& query : {std::string("count"), std::string("inside")}) {
      std::vector<std::string> args = {"trace"};
      args.insert(args.end(), c.args.begin(), c.args.end());
      if (std::find(args.begin(), args.end(), "--query") == args.end()) args.insert(args.end(), {"--query", query});
      args.insert(args.end(), {"--out", path("never.csv")});
      const CliRun res = run(args);
      std::string shown;
      for (const std::string& a : args) shown += a + " ";
      EXPECT_EQ(res.code, 2) << shown << "\n" << res.err;
      EXPECT_EQ(res.out, "") << shown;
      ASSERT_FALSE(res.err.empty()) << shown;
      EXPECT_EQ(res.err.rfind("isect trace: ", 0), 0u) << res.err;
      EXPECT_NE(res.err.find(c.message), std::string::npos) << shown << "\nstderr: " << res.err;
      EXPECT_EQ(res.err.find('\n'), res.err.size() - 1) << "one line only: " << res.err;
      EXPECT_FALSE(fs::exists(path("never.csv"))) << shown;
      // Without --out nothing reaches stdout either.
      args.resize(args.size() - 2);
      const CliRun to_stdout = run(args);
      EXPECT_EQ(to_stdout.code, 2) << shown;
      EXPECT_EQ(to_stdout.out, "") << shown;
    }
}

}  // namespace
}  // namespace isect
