// Spheres in scenes: mixed scenes of boxes, triangles, quads and spheres through trace_scene in
// every query mode (a hand-built line of primitives with known answers, and random scenes against
// the per-type traces merged by hand, at every ISA), the scene JSON round trip and its errors,
// describe(Sphere), and `isect trace` on a sphere scene (CSV and JSON, every query, --kernel).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "isect/dispatch.h"
#include "isect/io/describe.h"
#include "isect/io/error.h"
#include "isect/io/scene_json.h"

namespace fs = std::filesystem;

namespace isect {
namespace {

constexpr std::uint64_t kSeed = 4242;

TraceResult trace(const Scene& s, const RayBatch& rays, Query q, Fields f, Isa isa,
                  std::vector<const Variant*> chosen = {}) {
  TraceResult out;
  trace_scene(s, rays, TraceRequest{q, f}, isa, chosen, out);
  return out;
}

// Along the z axis from z = −10: box [−6, −5] (t 4 … 5), triangle in z = −2 (t 8), sphere at the
// origin with radius 1 (t 9 and 11), quad in z = 3 (t 13), a second sphere at z = 6 radius 2
// (t 14 and 18) that the triangle's plane does not cut.
Scene line_scene() {
  Scene s;
  s.add(Box{{-1, -1, -6}, {1, 1, -5}});                             // id 0
  s.add(Triangle{{-2, -2, -2}, {2, -2, -2}, {0, 2, -2}});          // id 1
  s.add(Sphere{{0, 0, 0}, 1});                                      // id 2
  s.add(Quad{{-1, -1, 3}, {1, -1, 3}, {1, 1, 3}, {-1, 1, 3}});      // id 3
  s.add(Sphere{{0, 0, 6}, 2});                                      // id 4
  return s;
}

TEST(SphereScene, MixedLineEveryQuery) {
  const Scene s = line_scene();
  RayBatch rays(3);
  rays.set(0, Ray{{0, 0, -10}, {0, 0, 1}, 0, kMaxFloat});
  rays.set(1, Ray{{0, 0, -10}, {0, 0, 1}, 8.5f, 12.0f});  // only the first sphere
  rays.set(2, Ray{{0, 0, 1}, {0, 0, 1}, 0, kMaxFloat});   // on the first sphere, going out
  for (Isa isa : kAllIsas) {
    if (!isa_supported(isa)) continue;
    SCOPED_TRACE(std::string(isa_name(isa)));
    const TraceResult all = trace(s, rays, Query::kAll, kAllFields, isa);
    struct Want {
      std::uint32_t ray;
      std::int32_t id, sub;
      float t;
    };
    const std::vector<Want> want = {{0, 0, -1, 4}, {0, 1, -1, 8}, {0, 2, 0, 9},  {0, 2, 1, 11}, {0, 3, -1, 13},
                                    {0, 4, 0, 14}, {0, 4, 1, 18}, {1, 2, 0, 9},  {1, 2, 1, 11}, {2, 2, 1, 0},
                                    {2, 3, -1, 2}, {2, 4, 0, 3},  {2, 4, 1, 7}};
    ASSERT_EQ(all.all.size(), want.size());
    for (std::size_t k = 0; k < want.size(); ++k) {
      SCOPED_TRACE(k);
      EXPECT_EQ(all.all[k].ray, want[k].ray);
      EXPECT_EQ(all.all[k].id, want[k].id);
      EXPECT_EQ(all.all[k].sub, want[k].sub);
      EXPECT_EQ(all.all[k].t, want[k].t);
    }
    EXPECT_EQ(all.all[2].ng, glm::vec3(0, 0, -1));
    const TraceResult c = trace(s, rays, Query::kClosest, kAllFields, isa);
    EXPECT_EQ(c.hits.id[0], 0);
    EXPECT_EQ(c.hits.t[0], 4.0f);
    EXPECT_EQ(c.hits.id[1], 2);
    EXPECT_EQ(c.hits.sub[1], 0);
    EXPECT_EQ(c.hits.t[1], 9.0f);
    EXPECT_EQ(c.hits.ng[2][1], -1.0f);
    EXPECT_EQ(c.hits.id[2], 2);
    EXPECT_EQ(c.hits.sub[2], 1);
    EXPECT_EQ(c.hits.ng[2][2], 1.0f);
    const TraceResult n = trace(s, rays, Query::kCount, 0, isa);
    EXPECT_EQ(n.hits.count[0], 7);
    EXPECT_EQ(n.hits.count[1], 2);
    EXPECT_EQ(n.hits.count[2], 4);
    const TraceResult a = trace(s, rays, Query::kAny, 0, isa);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(a.hits.status[i], kHit);
    // Closest with only t asked for: the merge still compares ids.
    const TraceResult t_only = trace(s, rays, Query::kClosest, kFieldT, isa);
    EXPECT_EQ(t_only.hits.t[1], 9.0f);
    EXPECT_TRUE(t_only.hits.id.empty());
  }
}

// t_exit is an array only when the scene holds primitives whose hits are intervals (hit.h): the
// box's exit in the line scene, a surface's own t beside it, and no array for scenes of surfaces.
TEST(SphereScene, ExitTimesOnlyWhereHitsAreIntervals) {
  RayBatch rays(2);
  rays.set(0, Ray{{0, 0, -10}, {0, 0, 1}, 0, kMaxFloat});  // the box first, entered at 4, left at 5
  rays.set(1, Ray{{0, 0, -10}, {0, 0, 1}, 6.0f, 12.0f});   // past the box: the triangle at 8
  Scene surfaces = line_scene();
  surfaces.boxes = {};
  Scene one_sphere;
  one_sphere.add(Sphere{{0, 0, 0}, 1});
  for (Isa isa : kAllIsas) {
    if (!isa_supported(isa)) continue;
    SCOPED_TRACE(std::string(isa_name(isa)));
    const TraceResult mixed = trace(line_scene(), rays, Query::kClosest, kFieldT, isa);
    ASSERT_EQ(mixed.hits.t_exit.size(), mixed.hits.t.size());
    EXPECT_EQ(mixed.hits.t[0], 4.0f);
    EXPECT_EQ(mixed.hits.t_exit[0], 5.0f);
    EXPECT_EQ(mixed.hits.t[1], 8.0f);
    EXPECT_EQ(mixed.hits.t_exit[1], 8.0f);
    for (const Scene* s : {&surfaces, &one_sphere}) {
      const TraceResult r = trace(*s, rays, Query::kClosest, kAllFields, isa);
      EXPECT_FALSE(r.hits.t.empty());
      EXPECT_TRUE(r.hits.t_exit.empty());
      for (std::size_t i = 0; i < 2; ++i) EXPECT_EQ(r.hits.exit(i), r.hits.t[i]);
    }
    EXPECT_EQ(trace(surfaces, rays, Query::kClosest, kFieldT, isa).hits.t[1], 8.0f);
  }
}

TEST(SphereScene, NamedSphereKernelAndErrors) {
  const Scene s = line_scene();
  RayBatch rays(1);
  rays.set(0, Ray{{0, 0, -10}, {0, 0, 1}, 8.5f, 12.0f});
  for (const char* name : {"sphere.naive", "sphere.stable", "sphere.double"}) {
    const TraceResult r = trace(s, rays, Query::kClosest, kFieldT | kFieldId, Isa::kScalar, {find_variant(name)});
    EXPECT_EQ(r.hits.t[0], 9.0f) << name;
  }
  Scene boxes;
  boxes.add(Box{{0, 0, 0}, {1, 1, 1}});
  EXPECT_THROW(trace(boxes, rays, Query::kClosest, kFieldT, Isa::kScalar, {find_variant("sphere.stable")}),
               std::invalid_argument);
  EXPECT_THROW(trace(s, rays, Query::kClosest, kFieldT, Isa::kScalar,
                     {find_variant("sphere.stable"), find_variant("sphere.naive")}),
               std::invalid_argument);
}

// Random mixed scene: trace_scene against each type traced alone and merged here.
TEST(SphereScene, RandomMixedScenesMatchPerTypeMerge) {
  std::mt19937_64 rng(kSeed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  Scene mixed;
  std::vector<Scene> alone(3);
  auto p = [&] { return glm::vec3(3 * u(rng), 3 * u(rng), 3 * u(rng)); };
  for (int k = 0; k < 12; ++k) {
    switch (k % 3) {
      case 0: {
        const glm::vec3 a = p(), b = a + 0.5f * glm::abs(p());
        mixed.add(Box{a, b});
        break;
      }
      case 1: mixed.add(Triangle{p(), p(), p()}); break;
      default: mixed.add(Sphere{p(), 0.2f + std::fabs(u(rng))}); break;
    }
  }
  // Same ids in the single-type scenes: copy the arrays with their ids.
  alone[0].boxes = mixed.boxes;
  alone[1].triangles = mixed.triangles;
  alone[2].spheres = mixed.spheres;
  for (Scene& a : alone) a.next_id = mixed.next_id;
  RayBatch rays(1500);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const glm::vec3 o = 2.0f * p();
    Ray r{o, p() - o, 0, kMaxFloat};
    if (i % 5 == 0) r.tnear = std::fabs(u(rng));
    if (i % 7 == 0) r.org.y = __builtin_nanf("");
    rays.set(i, r);
  }
  for (Isa isa : kAllIsas) {
    if (!isa_supported(isa)) continue;
    SCOPED_TRACE(std::string(isa_name(isa)) + " seed " + std::to_string(kSeed));
    // all: the union of the parts, sorted.
    std::vector<HitRecord> merged;
    for (const Scene& a : alone) {
      const TraceResult part = trace(a, rays, Query::kAll, kAllFields, isa);
      merged.insert(merged.end(), part.all.begin(), part.all.end());
    }
    std::sort(merged.begin(), merged.end(), [](const HitRecord& a, const HitRecord& b) {
      if (a.ray != b.ray) return a.ray < b.ray;
      if (a.t != b.t) return a.t < b.t;
      if (a.id != b.id) return a.id < b.id;
      return a.sub < b.sub;
    });
    const TraceResult all = trace(mixed, rays, Query::kAll, kAllFields, isa);
    ASSERT_EQ(all.all.size(), merged.size());
    for (std::size_t k = 0; k < merged.size(); ++k) ASSERT_EQ(0, std::memcmp(&all.all[k], &merged[k], sizeof(HitRecord))) << k;
    std::size_t sphere_hits = 0;
    for (const HitRecord& r : merged) sphere_hits += r.sub >= 0 && r.ng != glm::vec3(0.0f) && glm::length(r.ng) > 0.999f;
    EXPECT_GT(sphere_hits, 100u);
    // closest, count, any: the first record per ray, the number of records, whether there is one.
    const TraceResult c = trace(mixed, rays, Query::kClosest, kAllFields, isa);
    const TraceResult n = trace(mixed, rays, Query::kCount, 0, isa);
    const TraceResult y = trace(mixed, rays, Query::kAny, 0, isa);
    std::vector<int> count(rays.size(), 0);
    std::vector<const HitRecord*> first(rays.size(), nullptr);
    for (const HitRecord& r : merged)
      if (count[r.ray]++ == 0) first[r.ray] = &r;
    for (std::size_t i = 0; i < rays.size(); ++i) {
      SCOPED_TRACE(io::describe(rays.get(i)));
      const std::int32_t want = is_valid(rays.get(i)) ? (count[i] ? kHit : kMiss) : kInvalid;
      ASSERT_EQ(c.hits.status[i], want);
      ASSERT_EQ(n.hits.status[i], want);
      ASSERT_EQ(y.hits.status[i], want);
      ASSERT_EQ(n.hits.count[i], count[i]);
      if (want != kHit) continue;
      EXPECT_EQ(c.hits.t[i], first[i]->t);
      EXPECT_EQ(c.hits.id[i], first[i]->id);
      EXPECT_EQ(c.hits.sub[i], first[i]->sub);
      EXPECT_EQ(c.hits.ng[0][i], first[i]->ng.x);
      EXPECT_EQ(c.hits.u[i], first[i]->u);
      EXPECT_EQ(c.hits.v[i], first[i]->v);
    }
  }
}

TEST(SphereScene, JsonRoundTrip) {
  const std::string text = R"({"primitives": [
      {"type": "box", "lo": [0, 0, 0], "hi": [1, 1, 1]},
      {"type": "sphere", "center": [1.5, "-0x1.8p-3", -0.0], "radius": 0.1},
      {"type": "sphere", "center": [0, 0, 0], "radius": "0x1p-149"},
      {"type": "sphere", "center": [0, 0, 0], "radius": -2},
      {"type": "sphere", "center": [3e38, 0, 0], "radius": -0.0}]})";
  const Scene s = io::parse_scene_json(text, "scene.json");
  ASSERT_EQ(s.spheres.size(), 4u);
  EXPECT_EQ(s.spheres.ids, (std::vector<std::int32_t>{1, 2, 3, 4}));
  EXPECT_EQ(s.spheres.items[0].radius, 0.1f);
  EXPECT_EQ(s.spheres.items[0].center.y, -0.1875f);
  EXPECT_TRUE(std::signbit(s.spheres.items[0].center.z));
  EXPECT_EQ(s.spheres.items[1].radius, 0x1p-149f);
  EXPECT_TRUE(is_degenerate(s.spheres.items[2]));  // accepted, missed by every ray
  EXPECT_TRUE(std::signbit(s.spheres.items[3].radius));
  for (io::FloatFormat f : {io::FloatFormat::kShortest, io::FloatFormat::kHex}) {
    const Scene back = io::parse_scene_json(io::format_scene_json(s, f), "back.json");
    ASSERT_EQ(back.spheres.size(), s.spheres.size());
    EXPECT_EQ(back.spheres.ids, s.spheres.ids);
    EXPECT_EQ(back.boxes.ids, s.boxes.ids);
    for (std::size_t i = 0; i < s.spheres.size(); ++i) {
      const Sphere &a = s.spheres.items[i], &b = back.spheres.items[i];
      EXPECT_EQ(std::bit_cast<std::uint32_t>(a.radius), std::bit_cast<std::uint32_t>(b.radius)) << i;
      for (int k = 0; k < 3; ++k)
        EXPECT_EQ(std::bit_cast<std::uint32_t>(a.center[k]), std::bit_cast<std::uint32_t>(b.center[k])) << i;
    }
  }
  EXPECT_NE(io::format_scene_json(s).find(R"({"type": "sphere", "center": [1.5, -0.1875, -0.0], "radius": 0.1})"),
            std::string::npos)
      << io::format_scene_json(s);
  EXPECT_EQ(io::describe(Sphere{{1, -0.5f, 0}, 0x1.8p-3f}), "sphere center=(0x1p+0,-0x1p-1,0x0p+0) radius=0x1.8p-3");
}

std::string json_error(const std::string& text) {
  try {
    io::parse_scene_json(text, "s.json");
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(SphereScene, JsonErrorsNameTheField) {
  EXPECT_EQ(json_error(R"({"primitives": [{"type": "sphere", "center": [0, 0, 0]}]})"),
            "s.json: primitives[0].radius: missing field");
  const std::string nonfinite = json_error(R"({"primitives": [{"type": "sphere", "center": [0, 0, 0], "radius": "inf"}]})");
  EXPECT_EQ(nonfinite.rfind("s.json: primitives[0].radius: ", 0), 0u) << nonfinite;
  const std::string nan_center =
      json_error(R"({"primitives": [{"type": "sphere", "center": [0, "nan", 0], "radius": 1}]})");
  EXPECT_EQ(nan_center.rfind("s.json: primitives[0].center[1]: ", 0), 0u) << nan_center;
  const std::string key = json_error(R"({"primitives": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "r": 2}]})");
  EXPECT_EQ(key.rfind("s.json: primitives[0].r: unknown key for sphere", 0), 0u) << key;
  const std::string size = json_error(R"({"primitives": [{"type": "sphere", "center": [0, 0], "radius": 1}]})");
  EXPECT_EQ(size.rfind("s.json: primitives[0].center: ", 0), 0u) << size;
  const std::string text = json_error(R"({"primitives": [{"type": "sphere", "center": [0, 0, 0], "radius": [1]}]})");
  EXPECT_EQ(text.rfind("s.json: primitives[0].radius: ", 0), 0u) << text;
}

// `isect trace` on a sphere scene, like tests/cli_test.cpp: the built binary in a temporary directory.
class SphereCli : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/isect_sphere_cli_XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    write(dir_ / "scene.json", R"({"primitives": [
        {"type": "box", "lo": [-1, -1, -6], "hi": [1, 1, -5]},
        {"type": "sphere", "center": [0, 0, 0], "radius": 1},
        {"type": "sphere", "center": [0, 0, 6], "radius": 2}]})");
    write(dir_ / "rays.csv",
          "ox,oy,oz,dx,dy,dz,tnear,tfar\n"
          "0,0,-10,0,0,1,6,100\n"
          "0,0,0,1,0,0,0,100\n"
          "1,0,-4.5,0,0,1,0,100\n"
          "0,5,-10,0,0,1,0,100\n");
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  static void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }
  static std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  std::pair<int, std::string> run(const std::vector<std::string>& args, std::string* err = nullptr) const {
    std::string cmd = "'" + std::string(ISECT_CLI_PATH) + "'";
    for (const std::string& a : args) cmd.append(" '").append(a).append("'");
    cmd.append(" > '").append((dir_ / "out").string()).append("' 2> '").append((dir_ / "err").string()).append("'");
    const int status = std::system(cmd.c_str());
    if (err) *err = slurp(dir_ / "err");
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(dir_ / "out")};
  }
  std::vector<std::string> base() const {
    return {"trace", "--scene", (dir_ / "scene.json").string(), "--rays", (dir_ / "rays.csv").string()};
  }
  fs::path dir_;
};

TEST_F(SphereCli, TraceEveryQuery) {
  std::string err;
  auto args = base();
  args.insert(args.end(), {"--format", "json", "--fields", "t,id,normal,uv"});
  const auto [code, out] = run(args, &err);
  ASSERT_EQ(code, 0) << err;
  EXPECT_EQ(err, "");
  const nlohmann::json j = nlohmann::json::parse(out);
  ASSERT_TRUE(j.contains("results")) << out;
  const auto& r = j["results"];
  ASSERT_EQ(r.size(), 4u);
  EXPECT_EQ(r[0]["status"], "hit");
  EXPECT_EQ(r[0]["t"], 9.0);
  EXPECT_EQ(r[0]["id"], 1);
  EXPECT_EQ(r[0]["sub"], 0);
  EXPECT_EQ(r[1]["t"], 1.0);
  EXPECT_EQ(r[1]["sub"], 1);
  EXPECT_EQ(r[2]["t"], 4.5);  // the tangent ray (exact double root)
  EXPECT_EQ(r[3]["status"], "miss");
  bool sphere_stable = false;
  for (const auto& k : j["kernels"]) sphere_stable = sphere_stable || k == "sphere.stable";
  EXPECT_TRUE(sphere_stable) << j["kernels"];

  for (const char* q : {"all", "count", "any"}) {
    auto a = base();
    a.insert(a.end(), {"--query", q});
    const auto [c2, o2] = run(a, &err);
    EXPECT_EQ(c2, 0) << q << ": " << err;
    EXPECT_FALSE(o2.empty());
  }
  auto cnt = base();
  cnt.insert(cnt.end(), {"--query", "count", "--format", "json"});
  const nlohmann::json jc = nlohmann::json::parse(run(cnt).second);
  EXPECT_EQ(jc["results"][0]["count"], 4);  // t ≥ 6: the first sphere twice, the second twice
  EXPECT_EQ(jc["results"][2]["count"], 3);  // the tangent root once, the second sphere twice
  auto all = base();
  all.insert(all.end(), {"--query", "all", "--format", "json", "--kernel", "sphere.double", "--hex"});
  const auto [c3, o3] = run(all, &err);
  ASSERT_EQ(c3, 0) << err;
  const nlohmann::json ja = nlohmann::json::parse(o3);
  EXPECT_NE(ja.dump().find("sphere.double"), std::string::npos);
  // Every query names the kernel; a sphere kernel on a scene without spheres is refused.
  write(dir_ / "box.json", R"({"primitives": [{"type": "box", "lo": [0, 0, 0], "hi": [1, 1, 1]}]})");
  const auto [c4, o4] = run({"trace", "--scene", (dir_ / "box.json").string(), "--rays", (dir_ / "rays.csv").string(),
                             "--kernel", "sphere.naive"},
                            &err);
  EXPECT_EQ(c4, 2);
  EXPECT_EQ(o4, "");
  EXPECT_NE(err.find("sphere.naive"), std::string::npos) << err;
}

TEST_F(SphereCli, InsideQueryCountsSphereCrossings) {
  // Nested spheres of radius 2 and 1: a point inside the inner one crosses both (even: outside
  // the hollow shell), a point between them crosses the outer one only.
  write(dir_ / "shell.json", R"({"primitives": [{"type": "sphere", "center": [0, 0, 0], "radius": 2},
                                                 {"type": "sphere", "center": [0, 0, 0], "radius": 1}]})");
  write(dir_ / "points.csv", "0,0,0,0x1.3p-3,-0x1.7p-4,1\n1.5,0,0,0x1.3p-3,-0x1.7p-4,1\n3,0,0,0x1.3p-3,-0x1.7p-4,1\n");
  std::string err;
  const auto [code, out] = run({"trace", "--scene", (dir_ / "shell.json").string(), "--rays", (dir_ / "points.csv").string(),
                                "--query", "inside"},
                               &err);
  ASSERT_EQ(code, 0) << err;
  EXPECT_EQ(out, "ray,status,count,inside\n0,hit,2,false\n1,hit,1,true\n2,miss,0,false\n");
}

}  // namespace
}  // namespace isect
