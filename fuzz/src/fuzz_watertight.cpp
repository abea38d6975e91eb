// fuzz_watertight: rays from the centre of a generated closed mesh must hit it (no leak) with the
// variants that promise watertightness (triangle.watertight on triangle meshes, quad.watertight on
// quad meshes), at every supported ISA, in the any and closest queries.
//
// Input layout (ByteReader, fuzz_input.h):
//   byte 0       mesh: % 3 → gen::uv_sphere | gen::tessellated_cube | a cube of quads (quad_cube below)
//   bytes 1, 2   resolution: sphere n_lon = 3 + b1 % 30, n_lat = 2 + b2 % 15; cubes n = 1 + b1 % 8
//   bytes 3, 4   scale s = (1 + b4 / 256) · 2^(b3 % 41 − 20)
//   6 bytes      centre: three int16 q, c = RN(s · q / 8): |c| ≤ 4096·s, so rounding moves the
//                vertices by at most about 2^-11·s and the centre stays well inside
//   byte         ray: bit 0 clear → direction from 3 raw floats, scaled by a power of two so its
//                largest component is in [1, 2) (inputs with a non-finite or all-zero direction are
//                skipped); bit 0 set → gen::leak_ray(mesh, centre, seed = u64, index = u64), aimed
//                exactly at face points, edge points and vertices.
// The ray starts at the centre with tnear = 0, tfar = kMaxFloat, so it must cross the surface
// (the sizes above keep every product far from overflow, the contracts' one exception).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "fuzz_input.h"
#include "isect/dispatch.h"
#include "isect/io/describe.h"
#include "isect/mesh_gen.h"

namespace {

using namespace isect;

struct Case {
  std::string mesh;  // how to rebuild it, for the report
  Scene scene;
  Ray ray;
  const Variant* variant = nullptr;
};

std::string hex(double f) {
  char s[40];
  std::snprintf(s, sizeof s, "%a", f);
  return s;
}

[[noreturn]] void leak(const Case& c, Isa isa, const char* query, const std::string& what) {
  std::fprintf(stderr, "fuzz_watertight: %s [kernel=%s isa=%s query=%s]: %s; mesh %s\n", what.c_str(),
               std::string(c.variant->name).c_str(), std::string(isa_name(isa)).c_str(), query, io::describe(c.ray).c_str(),
               c.mesh.c_str());
  std::fflush(stderr);
  std::abort();
}

// ISECT_FUZZ_LEAKY=1 swaps in the Moller variants, which make no leak promise: a check that the
// target finds leaks where there are some (docs/reliability.md), not a campaign setting.
const Variant& need_variant(const char* name) {
  const char* leaky = std::getenv("ISECT_FUZZ_LEAKY");
  if (leaky && std::string(leaky) == "1") name = std::string(name).rfind("quad.", 0) == 0 ? "quad.moller" : "triangle.moller";
  const Variant* v = find_variant(name);
  if (!v) {
    std::fprintf(stderr, "fuzz_watertight: variant %s is not registered\n", name);
    std::abort();
  }
  return *v;
}

// Cube centre ± half as 6·n² quads (v0, v1, v2, v3 around each square), grid coordinates
// centre + half·(2i − n)/n in double rounded once, the formula of gen::tessellated_cube: the quads
// that meet at a cube edge read the same floats. Wound outward.
std::vector<Quad> quad_cube(glm::vec3 centre, float half, int n) {
  auto coord = [&](int axis, int i) { return static_cast<float>(centre[axis] + static_cast<double>(half) * (2.0 * i - n) / n); };
  std::vector<Quad> out;
  for (int axis = 0; axis < 3; ++axis) {
    const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      auto p = [&](int i, int j) {
        glm::vec3 v;
        v[axis] = coord(axis, side == 0 ? 0 : n);
        v[a1] = coord(a1, i);
        v[a2] = coord(a2, j);
        return v;
      };
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          Quad q{p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1)};
          if (side == 0) std::swap(q.v1, q.v3);
          out.push_back(q);
        }
    }
  }
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::ByteReader in(data, size);
  const int kind = in.byte() % 3;
  const std::uint8_t r1 = in.byte(), r2 = in.byte();
  const int e = in.byte() % 41 - 20;
  const float s = std::ldexp(1.0f + static_cast<float>(in.byte()) / 256.0f, e);
  glm::vec3 centre;
  for (int a = 0; a < 3; ++a) centre[a] = static_cast<float>(static_cast<double>(s) * static_cast<std::int16_t>(in.u16()) / 8.0);

  Case c;
  Mesh aim;  // the triangles leak rays are aimed at
  if (kind == 0) {
    const int n_lon = 3 + r1 % 30, n_lat = 2 + r2 % 15;
    aim = gen::uv_sphere(centre, s, n_lon, n_lat);
    c.scene.add(aim);
    c.mesh = "gen::uv_sphere(centre (" + hex(centre.x) + ", " + hex(centre.y) + ", " + hex(centre.z) + "), radius " + hex(s) +
             ", " + std::to_string(n_lon) + ", " + std::to_string(n_lat) + ")";
    c.variant = &need_variant("triangle.watertight");
  } else if (kind == 1) {
    const int n = 1 + r1 % 8;
    aim = gen::tessellated_cube(centre, s, n);
    c.scene.add(aim);
    c.mesh = "gen::tessellated_cube(centre (" + hex(centre.x) + ", " + hex(centre.y) + ", " + hex(centre.z) + "), half " +
             hex(s) + ", " + std::to_string(n) + ")";
    c.variant = &need_variant("triangle.watertight");
  } else {
    const int n = 1 + r1 % 8;
    for (const Quad& p : quad_cube(centre, s, n)) {
      c.scene.add(p);
      for (int h = 0; h < 2; ++h) {
        const Triangle t = quad_half(p, h);
        const auto base = static_cast<std::int32_t>(aim.vertices.size());
        aim.vertices.insert(aim.vertices.end(), {t.v0, t.v1, t.v2});
        aim.faces.push_back({base, base + 1, base + 2});
      }
    }
    c.mesh = "quad cube (fuzz_watertight.cpp quad_cube) centre (" + hex(centre.x) + ", " + hex(centre.y) + ", " +
             hex(centre.z) + "), half " + hex(s) + ", " + std::to_string(n);
    c.variant = &need_variant("quad.watertight");
  }

  if ((in.byte() & 1) == 0) {
    glm::vec3 d = in.vec3(false);
    if (!all_finite(d)) return 0;
    const float m = std::fmax(std::fabs(d.x), std::fmax(std::fabs(d.y), std::fabs(d.z)));
    if (m < kMinNormal) return 0;  // read as a zero direction, which reaches nothing
    const int shift = -std::ilogb(m);
    for (int a = 0; a < 3; ++a) d[a] = std::ldexp(d[a], shift);
    c.ray = Ray{centre, d, 0.0f, kMaxFloat};
  } else {
    const std::uint64_t seed = in.u64(), index = in.u64();
    c.ray = gen::leak_ray(aim, centre, seed, index).ray;
  }

  RayBatch rays(1);
  rays.set(0, c.ray);
  const Variant* chosen[] = {c.variant};
  for (Isa isa : kAllIsas) {
    if (!isa_supported(isa)) continue;
    TraceResult any, closest;
    trace_scene(c.scene, rays, TraceRequest{Query::kAny, 0}, isa, chosen, any);
    if (any.hits.status[0] != kHit) leak(c, isa, "any", "leak: the ray from the centre escapes");
    trace_scene(c.scene, rays, TraceRequest{Query::kClosest, kFieldT | kFieldId}, isa, chosen, closest);
    if (closest.hits.status[0] != kHit) leak(c, isa, "closest", "leak: the ray from the centre escapes");
    const float t = closest.hits.t[0];
    if (!(std::isfinite(t) && t >= 0.0f)) leak(c, isa, "closest", "hit at t = " + hex(t) + " outside [0, kMaxFloat]");
  }
  return 0;
}
