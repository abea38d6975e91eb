// Run-time ISA detection, the variant registry, and the scene-level trace that merges per-type results.
// Compiled for the baseline ISA; the kernels themselves run in the per-ISA units (jobs.h).
#include "isect/dispatch.h"

#include <cpuid.h>

#include <xmmintrin.h>

#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "jobs.h"
#include "quadric_jobs.h"
#include "shape_block_jobs.h"
#include "sphere_block_jobs.h"

namespace isect {

int width_of(Isa isa) {
  switch (isa) {
    case Isa::kScalar: return 1;
    case Isa::kSse4: return 4;
    case Isa::kAvx2: return 8;
    case Isa::kAvx512: return 16;
  }
  return 1;
}

std::string_view isa_name(Isa isa) {
  switch (isa) {
    case Isa::kScalar: return "scalar";
    case Isa::kSse4: return "sse4";
    case Isa::kAvx2: return "avx2";
    case Isa::kAvx512: return "avx512";
  }
  return "?";
}

std::optional<Isa> parse_isa(std::string_view name) {
  for (Isa i : kAllIsas)
    if (isa_name(i) == name) return i;
  return std::nullopt;
}

namespace {

// CPUID bits for the features __builtin_cpu_supports does not know in every compiler (clang 14
// rejects "f16c", "movbe" and "lzcnt").
constexpr int kEcx = 2;
bool cpuid_bit(unsigned leaf, int reg, int bit) {
  unsigned r[4] = {0, 0, 0, 0};
  if (!__get_cpuid(leaf, &r[0], &r[1], &r[2], &r[3])) return false;
  return (r[reg] >> bit) & 1u;
}

// What the CPU and OS can run: each level needs every feature its -march=x86-64-vN unit may use.
bool cpu_has(Isa isa) {
  __builtin_cpu_init();
  switch (isa) {
    case Isa::kScalar: return true;
    case Isa::kSse4:
      return __builtin_cpu_supports("sse4.1") && __builtin_cpu_supports("sse4.2") && __builtin_cpu_supports("popcnt") &&
             __builtin_cpu_supports("ssse3");
    case Isa::kAvx2:
      return cpu_has(Isa::kSse4) && __builtin_cpu_supports("avx") && __builtin_cpu_supports("avx2") &&
             __builtin_cpu_supports("fma") && __builtin_cpu_supports("bmi") && __builtin_cpu_supports("bmi2") &&
             cpuid_bit(1, kEcx, 29) && cpuid_bit(1, kEcx, 22) && cpuid_bit(0x80000001u, kEcx, 5);  // f16c, movbe, lzcnt
    case Isa::kAvx512:
      return cpu_has(Isa::kAvx2) && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
             __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512bw") &&
             __builtin_cpu_supports("avx512cd");
  }
  return false;
}

// ISECT_MAX_ISA=<name> caps the ISAs this process uses, so a machine with AVX-512 can run the
// suite the way a machine without it would.
int isa_cap() {
  static const int cap = [] {
    const char* env = std::getenv("ISECT_MAX_ISA");
    if (!env || !*env) return kIsaCount - 1;
    const auto i = parse_isa(env);
    return i ? static_cast<int>(*i) : kIsaCount - 1;
  }();
  return cap;
}

}  // namespace

bool isa_supported(Isa isa) {
  static const std::array<bool, kIsaCount> ok = [] {
    std::array<bool, kIsaCount> r{};
    for (Isa i : kAllIsas) r[static_cast<int>(i)] = cpu_has(i);
    return r;
  }();
  return static_cast<int>(isa) <= isa_cap() && ok[static_cast<int>(isa)];
}

Isa best_isa() {
  Isa best = Isa::kScalar;
  for (Isa i : kAllIsas)
    if (isa_supported(i)) best = i;
  return best;
}

std::string_view primitive_name(PrimitiveType t) {
  switch (t) {
    case PrimitiveType::kBox: return "box";
    case PrimitiveType::kObb: return "obb";
    case PrimitiveType::kGrid: return "grid";
    case PrimitiveType::kTriangle: return "triangle";
    case PrimitiveType::kQuad: return "quad";
    case PrimitiveType::kSphere: return "sphere";
    case PrimitiveType::kDisk: return "disk";
    case PrimitiveType::kPlane: return "plane";
    case PrimitiveType::kCylinder: return "cylinder";
    case PrimitiveType::kEllipsoid: return "ellipsoid";
    case PrimitiveType::kCone: return "cone";
    case PrimitiveType::kQuadric: return "quadric";
  }
  return "?";
}

namespace {

using detail::Job;
using detail::KernelTable;

const KernelTable& table(int isa) {
  switch (isa) {
    case 0: return detail::kernel_table<0>();
    case 1: return detail::kernel_table<1>();
    case 2: return detail::kernel_table<2>();
    default: return detail::kernel_table<3>();
  }
}

const detail::TriangleKernelTable& triangle_table(int isa) {
  switch (isa) {
    case 0: return detail::triangle_kernel_table<0>();
    case 1: return detail::triangle_kernel_table<1>();
    case 2: return detail::triangle_kernel_table<2>();
    default: return detail::triangle_kernel_table<3>();
  }
}

const detail::QuadricKernelTable& quadric_table(int isa) {
  switch (isa) {
    case 0: return detail::quadric_kernel_table<0>();
    case 1: return detail::quadric_kernel_table<1>();
    case 2: return detail::quadric_kernel_table<2>();
    default: return detail::quadric_kernel_table<3>();
  }
}

const detail::SphereBlockTable& sphere_block_table(int isa) {
  switch (isa) {
    case 0: return detail::sphere_block_table<0>();
    case 1: return detail::sphere_block_table<1>();
    case 2: return detail::sphere_block_table<2>();
    default: return detail::sphere_block_table<3>();
  }
}

void emit_records(void* ctx, const HitRecord* r, std::size_t n) {
  auto* v = static_cast<std::vector<HitRecord>*>(ctx);
  v->insert(v->end(), r, r + n);
}

bool record_less(const HitRecord& a, const HitRecord& b) {
  if (a.ray != b.ray) return a.ray < b.ray;
  if (a.t != b.t) return a.t < b.t;
  if (a.id != b.id) return a.id < b.id;
  return a.sub < b.sub;
}

detail::HitOut hit_out(HitBuffer& h) {
  detail::HitOut o;
  auto p = [](auto& v) { return v.empty() ? nullptr : v.data(); };
  o.status = p(h.status);
  o.t = p(h.t);
  o.t_exit = p(h.t_exit);
  o.id = p(h.id);
  o.sub = p(h.sub);
  for (int a = 0; a < 3; ++a) o.ng[a] = p(h.ng[a]);
  o.u = p(h.u);
  o.v = p(h.v);
  o.count = p(h.count);
  return o;
}

void check_request(const TraceRequest& req) {
  if (req.query == Query::kAny && req.fields != 0)
    throw std::invalid_argument("query 'any' reports a hit flag only; no hit fields can be requested");
  if ((req.fields & ~kAllFields) != 0) throw std::invalid_argument("unknown hit field bits");
}

template <class P>
struct Prepared {
  std::vector<P> prims;
  std::vector<std::int32_t> ids;
  std::vector<GridBoundaries> bounds;
  const P* view = nullptr;  // what the kernel reads: the scene's own array, or `prims`
  const std::int32_t* view_ids = nullptr;
  std::size_t view_count = 0;
  std::vector<std::int32_t> subs;             // triangles, quads: sub-indices beside `prims`
  const std::int32_t* view_subs = nullptr;    // null: every sub-index is −1
  std::vector<BaldwinWeberCompact> bw;        // *.baldwin_weber: per triangle, two per quad
  std::vector<std::uint8_t> halves;           // quads: quad_halves() of each
};

template <class P>
Prepared<P> prepare(const PrimitiveArray<P>& arr) {
  Prepared<P> p;
  if constexpr (!std::is_same_v<P, Grid>) {
    // The common case, nothing degenerate: the kernels read the scene's arrays in place.
    bool clean = true;
    for (const P& x : arr.items) clean = clean && !is_degenerate(x);
    if (clean) {
      p.view = arr.items.data();
      p.view_ids = arr.ids.data();
      p.view_count = arr.items.size();
      if (arr.subs.size() == arr.items.size()) p.view_subs = arr.subs.data();
      return p;
    }
  }
  for (std::size_t i = 0; i < arr.size(); ++i) {
    if (is_degenerate(arr.items[i])) continue;  // missed by every ray
    p.prims.push_back(arr.items[i]);
    p.ids.push_back(arr.ids[i]);
    p.subs.push_back(i < arr.subs.size() ? arr.subs[i] : -1);
  }
  if constexpr (std::is_same_v<P, Grid>)
    for (const Grid& g : p.prims) p.bounds.push_back(grid_boundaries(g));
  p.view = p.prims.data();
  p.view_ids = p.ids.data();
  p.view_count = p.prims.size();
  p.view_subs = p.subs.data();
  return p;
}

// What the triangle and quad kernels read beside the primitives, computed once per trace in scalar
// code: which halves of each quad can be hit, and the Baldwin–Weber transforms when that kernel runs.
template <class P>
void prepare_surfaces(Prepared<P>& p, bool baldwin_weber) {
  if constexpr (std::is_same_v<P, Quad>) {
    p.halves.resize(p.view_count);
    for (std::size_t i = 0; i < p.view_count; ++i) p.halves[i] = quad_halves(p.view[i]);
    if (baldwin_weber)
      for (std::size_t i = 0; i < p.view_count; ++i)
        for (int h = 0; h < 2; ++h) p.bw.push_back(compact(baldwin_weber_precompute(quad_half(p.view[i], h))));
  } else if constexpr (std::is_same_v<P, Triangle>) {
    if (baldwin_weber)
      for (std::size_t i = 0; i < p.view_count; ++i) p.bw.push_back(compact(baldwin_weber_precompute(p.view[i])));
  }
}

// (u, v) of a grid cell hit: the entry point within the entered face of the cell, computed here in
// scalar code after the walk (bit-identical whatever ISA walked).
void grid_uv(const Grid& g, const Ray& ray, std::int32_t cell, float t, const float ng[3], float& u, float& v) {
  u = v = 0.0f;
  int axis = -1;
  for (int a = 0; a < 3; ++a)
    if (ng[a] != 0.0f) axis = a;
  if (axis < 0 || cell < 0) return;
  const int c[3] = {cell % g.cells[0], (cell / g.cells[0]) % g.cells[1], cell / (g.cells[0] * g.cells[1])};
  float w[3];
  for (int a = 0; a < 3; ++a) {
    const float b0 = grid_boundary(g, a, c[a]), b1 = grid_boundary(g, a, c[a] + 1);
    const float p = ray.org[a] + t * canonical_dir(ray.dir[a]);
    const float q = (p - b0) / (b1 - b0);
    w[a] = q > 0.0f ? (q < 1.0f ? q : 1.0f) : 0.0f;
  }
  u = w[(axis + 1) % 3];
  v = w[(axis + 2) % 3];
}

template <class P>
void run_variant(const PrimitiveArray<P>& arr, void (*fn)(const Job<P>&), const RayBatch& rays,
                 const TraceRequest& req, TraceResult& out, bool baldwin_weber = false) {
  check_request(req);
  Prepared<P> prep = prepare(arr);
  prepare_surfaces(prep, baldwin_weber);
  // The kernels write every entry; t_exit only for the primitives whose hits are intervals.
  constexpr bool kIntervals = std::is_same_v<P, Box> || std::is_same_v<P, Obb> || std::is_same_v<P, Grid>;
  out.hits.shape(rays.padded_size(), req.fields, req.query, kIntervals);
  out.all.clear();
  Job<P> job;
  job.prims = prep.view;
  job.ids = prep.view_ids;
  job.count = prep.view_count;
  job.bounds = prep.bounds.empty() ? nullptr : prep.bounds.data();
  job.rays = &rays;
  job.query = req.query;
  job.fields = req.fields;
  job.out = hit_out(out.hits);
  job.out.stream = rays.padded_size() >= kStreamingStoreRays;
  job.sink = detail::HitSink{emit_records, &out.all};
  job.subs = prep.view_subs;
  job.bw = prep.bw.empty() ? nullptr : prep.bw.data();
  job.halves = prep.halves.empty() ? nullptr : prep.halves.data();
  fn(job);
  if (job.out.stream) _mm_sfence();  // order the non-temporal stores before what the caller does next
  if (req.query == Query::kAll) std::sort(out.all.begin(), out.all.end(), record_less);
  if constexpr (std::is_same_v<P, Grid>) {
    if (req.fields & kFieldUV) {
      // Map global ids back to grids.
      auto grid_of = [&](std::int32_t id) -> const Grid& {
        const auto it = std::lower_bound(prep.ids.begin(), prep.ids.end(), id);
        return prep.prims[static_cast<std::size_t>(it - prep.ids.begin())];
      };
      for (HitRecord& r : out.all) {
        const float ng[3] = {r.ng.x, r.ng.y, r.ng.z};
        grid_uv(grid_of(r.id), rays.get(r.ray), r.sub, r.t, ng, r.u, r.v);
      }
      HitBuffer& h = out.hits;
      if (req.query == Query::kClosest)
        for (std::size_t i = 0; i < rays.size(); ++i)
          if (h.status[i] == kHit) {
            const float ng[3] = {h.ng[0].empty() ? 0.0f : h.ng[0][i], h.ng[1].empty() ? 0.0f : h.ng[1][i],
                                 h.ng[2].empty() ? 0.0f : h.ng[2][i]};
            grid_uv(grid_of(h.id[i]), rays.get(i), h.sub[i], h.t[i], ng, h.u[i], h.v[i]);
          }
    }
  }
}

// The grid walk needs the normal to place (u, v); ask the kernel for it and drop it afterwards if unwanted.
template <int IsaIdx, int Which>
void trace_entry(const Scene& s, const RayBatch& rays, const TraceRequest& req, TraceResult& out) {
  const KernelTable& t = table(IsaIdx);
  switch (Which) {
    case 0: run_variant(s.boxes, t.box_fast, rays, req, out); break;
    case 1: run_variant(s.boxes, t.box_robust, rays, req, out); break;
    case 2: run_variant(s.obbs, t.obb_fast, rays, req, out); break;
    case 3: run_variant(s.obbs, t.obb_robust, rays, req, out); break;
    case 4: {
      // (u, v) of a cell is placed from the entry normal, t and the cell: compute those with it.
      TraceRequest r2 = req;
      if (req.fields & kFieldUV) r2.fields |= kFieldNormal | kFieldT | kFieldId;
      run_variant(s.grids, t.grid_dda, rays, r2, out);
      if (r2.fields != req.fields) {
        HitBuffer& h = out.hits;
        if (!(req.fields & kFieldNormal)) {
          for (auto& n : h.ng) n.clear();
          for (HitRecord& r : out.all) r.ng = glm::vec3(0.0f);
        }
        if (!(req.fields & kFieldT)) {
          h.t.clear();
          h.t_exit.clear();
          for (HitRecord& r : out.all) r.t = r.t_exit = 0.0f;
        }
        if (!(req.fields & kFieldId)) {
          h.id.clear();
          h.sub.clear();
          for (HitRecord& r : out.all) r.id = r.sub = -1;
        }
        h.fields = req.fields;
      }
      break;
    }
    case 5: case 6: case 7: case 8: case 9: {
      constexpr int k = Which >= 5 && Which <= 9 ? Which - 5 : 0;  // detail::TriangleVariant
      run_variant(s.triangles, triangle_table(IsaIdx).triangle[k], rays, req, out, k == detail::kTriBaldwinWeber);
      break;
    }
    case 10: case 11: case 12: case 13: case 14: {
      constexpr int k = Which >= 10 && Which <= 14 ? Which - 10 : 0;
      run_variant(s.quads, triangle_table(IsaIdx).quad[k], rays, req, out, k == detail::kTriBaldwinWeber);
      break;
    }
    case 15: case 16: case 17: {
      constexpr int k = Which >= 15 && Which <= 17 ? Which - 15 : 0;  // detail::SphereVariant
      run_variant(s.spheres, quadric_table(IsaIdx).sphere[k], rays, req, out);
      break;
    }
    case 18: case 19: {
      constexpr int k = Which >= 18 && Which <= 19 ? Which - 18 : 0;  // detail::PlanarVariant
      run_variant(s.disks, quadric_table(IsaIdx).disk[k], rays, req, out);
      break;
    }
    case 20: case 21: {
      constexpr int k = Which >= 20 && Which <= 21 ? Which - 20 : 0;
      run_variant(s.planes, quadric_table(IsaIdx).plane[k], rays, req, out);
      break;
    }
    case 22: case 23: {
      constexpr int k = Which >= 22 && Which <= 23 ? Which - 22 : 0;  // detail::CylinderVariant
      run_variant(s.cylinders, quadric_table(IsaIdx).cylinder[k], rays, req, out);
      break;
    }
    case 24: case 25: {
      constexpr int k = Which >= 24 && Which <= 25 ? Which - 24 : 0;  // detail::EllipsoidVariant
      run_variant(s.ellipsoids, quadric_table(IsaIdx).ellipsoid[k], rays, req, out);
      break;
    }
    case 26: case 27: {
      constexpr int k = Which >= 26 && Which <= 27 ? Which - 26 : 0;  // detail::ConeVariant
      run_variant(s.cones, quadric_table(IsaIdx).cone[k], rays, req, out);
      break;
    }
    case 28: case 29: {
      constexpr int k = Which >= 28 && Which <= 29 ? Which - 28 : 0;  // detail::QuadricVariant
      run_variant(s.quadrics, quadric_table(IsaIdx).quadric[k], rays, req, out);
      break;
    }
  }
}

template <int Which>
constexpr std::array<TraceFn, kIsaCount> entries() {
  return {&trace_entry<0, Which>, &trace_entry<1, Which>, &trace_entry<2, Which>, &trace_entry<3, Which>};
}

const std::vector<Variant>& registry() {
  static const std::vector<Variant> v = {
      {"box.slab", "box", PrimitiveType::kBox, false,
       Contract{false, false, -1.0, true,
                "fast slab test, reciprocal direction and one FMA per plane; no boundary or ulp promise"},
       entries<0>()},
      {"box.slab_robust", "box", PrimitiveType::kBox, true,
       Contract{true, false, 4.0, true,
                "Ize 2013 conservative slab test; never misses a touched box; t within 4 ulps (|t| >= 2^-100)"},
       entries<1>()},
      {"obb.slab", "box", PrimitiveType::kObb, false,
       Contract{false, false, -1.0, true, "ray moved into the box frame in float, then the fast slab test"},
       entries<2>()},
      {"obb.slab_robust", "box", PrimitiveType::kObb, true,
       Contract{true, false, -1.0, true,
                "frame transform with error bounds, widened slab intervals; never misses a touched OBB"},
       entries<3>()},
      {"grid.dda", "box", PrimitiveType::kGrid, true,
       Contract{false, false, -1.0, true,
                "Amanatides-Woo walk, half-open cells in the travel direction, ties step together"},
       entries<4>()},
      // Triangles and quads (triangle.h, quad.h); entries 5 + detail::TriangleVariant, 10 + … for quads.
      {"triangle.moller", "triangle", PrimitiveType::kTriangle, false,
       Contract{false, false, -1.0, true,
                "Moller-Trumbore 1997 in float, division-free sign tests; no boundary, leak or ulp promise; "
                "no self-hits from offset_origin() at sizes 2^-30..2^30 (triangle/offset.h)"},
       entries<5>()},
      {"triangle.pluecker", "triangle", PrimitiveType::kTriangle, false,
       Contract{false, false, -1.0, true,
                "Pluecker edge functions relative to the origin (Embree robust mode); neighbours see exactly "
                "opposite values on a shared edge; can leak at shared vertices; no ulp promise; no self-hits from "
                "offset_origin() at sizes 2^-30..2^30"},
       entries<6>()},
      {"triangle.watertight", "triangle", PrimitiveType::kTriangle, true,
       Contract{false, false, -1.0, true,
                "Woop-Benthin-Wald 2013 with the double fallback; no leaks between triangles of a closed mesh "
                "with shared vertices (no overflow); no ulp promise; no self-hits from offset_origin() at sizes "
                "2^-30..2^30"},
       entries<7>()},
      {"triangle.baldwin_weber", "triangle", PrimitiveType::kTriangle, false,
       Contract{false, false, -1.0, true,
                "Baldwin-Weber 2016 precomputed float transform per triangle; no boundary, leak or ulp promise; "
                "no self-hits from offset_origin() at sizes 2^-30..2^30"},
       entries<8>()},
      {"triangle.moller_double", "triangle", PrimitiveType::kTriangle, false,
       Contract{false, false, -1.0, true,
                "Moller-Trumbore in double on float inputs, t rounded once; within 1 ulp on well-conditioned "
                "hits (tests), no general bound; no self-hits from offset_origin()"},
       entries<9>()},
      {"quad.moller", "triangle", PrimitiveType::kQuad, false,
       Contract{false, false, -1.0, true, "triangle.moller on both halves (v0,v1,v3), (v2,v3,v1); closer half, ties to half 0"},
       entries<10>()},
      {"quad.pluecker", "triangle", PrimitiveType::kQuad, false,
       Contract{false, false, -1.0, true,
                "triangle.pluecker on both halves; exactly opposite edge values on the diagonal; no ulp promise"},
       entries<11>()},
      {"quad.watertight", "triangle", PrimitiveType::kQuad, true,
       Contract{false, false, -1.0, true,
                "triangle.watertight on both halves; no leaks across the diagonal or between quads sharing "
                "vertices (no overflow); no ulp promise"},
       entries<12>()},
      {"quad.baldwin_weber", "triangle", PrimitiveType::kQuad, false,
       Contract{false, false, -1.0, true, "triangle.baldwin_weber on both halves (two transforms per quad)"},
       entries<13>()},
      {"quad.moller_double", "triangle", PrimitiveType::kQuad, false,
       Contract{false, false, -1.0, true, "triangle.moller_double on both halves; t rounded once"},
       entries<14>()},
      // Spheres (quadric/sphere.h); entries 15 + detail::SphereVariant.
      {"sphere.naive", "quadric", PrimitiveType::kSphere, false,
       Contract{false, false, -1.0, true,
                "textbook b^2-4ac and (-b +- sqrt)/2a in float; no boundary or ulp promise, degrades with origin "
                "distance (cancellation)"},
       entries<15>()},
      {"sphere.stable", "quadric", PrimitiveType::kSphere, true,
       Contract{false, false, -1.0, true,
                "Haines-Guenther-Akenine-Moller 2019 (RTG ch. 7): discriminant from the perpendicular distance, roots "
                "c/q and q/a, float, rescaled by powers of two (exactly scale invariant); no ulp bound, no boundary "
                "promise"},
       entries<16>()},
      {"sphere.double", "quadric", PrimitiveType::kSphere, false,
       Contract{false, false, -1.0, true,
                "the stable formulation in double on float inputs, segment test in double, t rounded once; no "
                "general ulp bound (near-tangent roots), no boundary promise"},
       entries<17>()},
      // Disks and planes (quadric/planar.h); entries 18 + detail::PlanarVariant, 20 + … for planes.
      {"disk.fast", "quadric", PrimitiveType::kDisk, false,
       Contract{false, false, -1.0, true,
                "t = n.(c-o)/(n.d) and the rim test |p-c|^2 <= r^2 in float; no boundary or ulp promise, degrades "
                "with origin distance"},
       entries<18>()},
      {"disk.stable", "quadric", PrimitiveType::kDisk, true,
       Contract{false, false, -1.0, true,
                "the same in double on float inputs, segment and rim test in double, t rounded once; within 1 ulp "
                "of the exact t when both dot products have condition <= 2^24 (tests), no general bound"},
       entries<19>()},
      {"plane.fast", "quadric", PrimitiveType::kPlane, false,
       Contract{false, false, -1.0, true,
                "t = (offset-n.o)/(n.d) in float; no boundary or ulp promise, degrades with origin distance"},
       entries<20>()},
      {"plane.stable", "quadric", PrimitiveType::kPlane, true,
       Contract{false, false, -1.0, true,
                "the same in double on float inputs (exact products), segment test in double, t rounded once; "
                "within 1 ulp of the exact t when both dot products have condition <= 2^24 (tests)"},
       entries<21>()},
      // Cylinders (quadric/cylinder.h); entries 22 + detail::CylinderVariant.
      {"cylinder.fast", "quadric", PrimitiveType::kCylinder, false,
       Contract{false, false, -1.0, true,
                "textbook quadratic on the components perpendicular to the axis, (-b -+ sqrt)/a, caps as planes, "
                "float; no boundary or ulp promise, degrades with origin distance and near-axial rays"},
       entries<22>()},
      {"cylinder.stable", "quadric", PrimitiveType::kCylinder, true,
       Contract{false, false, -1.0, true,
                "perpendicular projection first, discriminant a(r^2-|l|^2), roots c/q and q/a (RTG ch. 7 on the "
                "projected problem), float, power-of-two rescaling; <= 8 ulps on well-conditioned hits (tests), no "
                "general ulp bound, no boundary promise"},
       entries<23>()},
      // Ellipsoids (quadric/ellipsoid.h); entries 24 + detail::EllipsoidVariant.
      {"ellipsoid.fast", "quadric", PrimitiveType::kEllipsoid, false,
       Contract{false, false, -1.0, true,
                "map to the unit sphere (rows axes/radii), textbook b^2-4ac and (-b +- sqrt)/2a in float; no "
                "boundary or ulp promise, degrades with origin distance (cancellation)"},
       entries<24>()},
      {"ellipsoid.stable", "quadric", PrimitiveType::kEllipsoid, true,
       Contract{false, false, -1.0, true,
                "map to the unit sphere, then sphere.stable's roots (RTG ch. 7: discriminant from the perpendicular, "
                "c/q and q/a) in float; within 8 ulps of the exact t on well-conditioned hits (tests), no general "
                "bound, no boundary promise"},
       entries<25>()},
      // Cones (quadric/cone.h); entries 26 + detail::ConeVariant.
      {"cone.fast", "quadric", PrimitiveType::kCone, false,
       Contract{false, false, -1.0, true,
                "textbook quadratic of the infinite cone relative to p0, (-b -+ sqrt)/a, clipped to the axial "
                "range, caps as planes, float; no boundary or ulp promise, degrades with origin distance"},
       entries<26>()},
      {"cone.stable", "quadric", PrimitiveType::kCone, true,
       Contract{false, false, -1.0, true,
                "origin moved near the axis midpoint, perpendicular components, discriminant |g|^2-|h|^2, roots "
                "c/q and q/a, linear case explicit, float, power-of-two rescaling; <= 8 ulps on well-conditioned "
                "hits (tests), no general ulp bound, no boundary promise"},
       entries<27>()},
      // General quadrics clipped by a box (quadric/general.h); entries 28 + detail::QuadricVariant.
      {"quadric.fast", "quadric", PrimitiveType::kQuadric, false,
       Contract{false, false, -1.0, true,
                "a t^2 + b t + c from the world coefficients, textbook (-b -+ sqrt)/2a, linear root -c/b, box test "
                "of o + t d in float; no boundary or ulp promise, degrades with origin and box distance"},
       entries<28>()},
      {"quadric.stable", "quadric", PrimitiveType::kQuadric, true,
       Contract{false, false, -1.0, true,
                "quadric shifted to the box centre and rescaled (double, once per primitive), ray re-centred at its "
                "point nearest the centre, q-form roots c/q and q/a (a ~ 0 and a = 0 included), float; within 8 ulps "
                "of the exact t on well-conditioned hits (tests), no general bound, no boundary promise"},
       entries<29>()},
  };
  return v;
}

}  // namespace

std::span<const Variant> variants() { return registry(); }

const Variant* find_variant(std::string_view name) {
  for (const Variant& v : registry())
    if (v.name == name) return &v;
  return nullptr;
}

const Variant& default_variant(PrimitiveType t) {
  for (const Variant& v : registry())
    if (v.primitive == t && v.is_default) return v;
  throw std::logic_error("no default variant for a primitive type");
}

BlockFn box_block_function(bool robust, Isa isa) {
  if (!isa_supported(isa)) throw std::invalid_argument("ISA " + std::string(isa_name(isa)) + " is not supported on this CPU");
  const KernelTable& t = table(static_cast<int>(isa));
  return robust ? t.block_robust : t.block_fast;
}

TriangleBlockFn triangle_block_function(std::string_view variant, Isa isa) {
  // In detail::TriangleVariant order.
  constexpr std::string_view kNames[detail::kTriVariantCount] = {
      "triangle.moller", "triangle.pluecker", "triangle.watertight", "triangle.baldwin_weber", "triangle.moller_double"};
  int k = -1;
  for (int i = 0; i < detail::kTriVariantCount; ++i)
    if (kNames[i] == variant) k = i;
  if (k < 0) throw std::invalid_argument("'" + std::string(variant) + "' is not a triangle kernel (see 'isect list')");
  if (!isa_supported(isa)) throw std::invalid_argument("ISA " + std::string(isa_name(isa)) + " is not supported on this CPU");
  return triangle_table(static_cast<int>(isa)).block[k];
}

SphereBlockFn sphere_block_function(std::string_view variant, Isa isa) {
  // In detail::SphereVariant order.
  constexpr std::string_view kNames[detail::kSphereVariantCount] = {"sphere.naive", "sphere.stable", "sphere.double"};
  int k = -1;
  for (int i = 0; i < detail::kSphereVariantCount; ++i)
    if (kNames[i] == variant) k = i;
  if (k < 0) throw std::invalid_argument("'" + std::string(variant) + "' is not a sphere kernel (see 'isect list')");
  if (!isa_supported(isa)) throw std::invalid_argument("ISA " + std::string(isa_name(isa)) + " is not supported on this CPU");
  return sphere_block_table(static_cast<int>(isa)).block[k];
}

ShapeBlockFn shape_block_function(std::string_view variant, PrimitiveType type, Isa isa) {
  const Variant* v = find_variant(variant);
  if (v == nullptr || v->primitive != type)
    throw std::invalid_argument("'" + std::string(variant) + "' is not a " + std::string(primitive_name(type)) +
                                " kernel (see 'isect list')");
  if (!isa_supported(isa)) throw std::invalid_argument("ISA " + std::string(isa_name(isa)) + " is not supported on this CPU");
  const detail::ShapeBlockTable& table = [&]() -> const detail::ShapeBlockTable& {
    switch (static_cast<int>(isa)) {
      case 0: return detail::shape_block_table<0>();
      case 1: return detail::shape_block_table<1>();
      case 2: return detail::shape_block_table<2>();
      default: return detail::shape_block_table<3>();
    }
  }();
  for (const auto& e : table.entries)
    if (e.variant == variant) return e.fn;
  throw std::invalid_argument("'" + std::string(variant) + "' has no one-ray block kernel");
}

void trace_scene(const Scene& scene, const RayBatch& rays, const TraceRequest& req, Isa isa,
                 std::span<const Variant* const> chosen, TraceResult& out) {
  check_request(req);
  if (!isa_supported(isa)) throw std::invalid_argument("ISA " + std::string(isa_name(isa)) + " is not supported on this CPU");
  for (const Variant* v : chosen)
    if (v == nullptr) throw std::invalid_argument("null variant");
  auto pick = [&](PrimitiveType t) -> const Variant& {
    const Variant* found = nullptr;
    for (const Variant* v : chosen)
      if (v->primitive == t) {
        if (found) throw std::invalid_argument("two variants given for primitive type " + std::string(primitive_name(t)));
        found = v;
      }
    return found ? *found : default_variant(t);
  };

  const std::pair<PrimitiveType, bool> present[] = {{PrimitiveType::kBox, !scene.boxes.empty()},
                                                    {PrimitiveType::kObb, !scene.obbs.empty()},
                                                    {PrimitiveType::kGrid, !scene.grids.empty()},
                                                    {PrimitiveType::kTriangle, !scene.triangles.empty()},
                                                    {PrimitiveType::kQuad, !scene.quads.empty()},
                                                    {PrimitiveType::kSphere, !scene.spheres.empty()},
                                                    {PrimitiveType::kDisk, !scene.disks.empty()},
                                                    {PrimitiveType::kPlane, !scene.planes.empty()},
                                                    {PrimitiveType::kCylinder, !scene.cylinders.empty()},
                                                    {PrimitiveType::kEllipsoid, !scene.ellipsoids.empty()},
                                                    {PrimitiveType::kCone, !scene.cones.empty()},
                                                    {PrimitiveType::kQuadric, !scene.quadrics.empty()}};
  for (const Variant* v : chosen) {
    bool used = false;
    for (const auto& [t, has] : present) used |= (t == v->primitive && has);
    if (!used)
      throw std::invalid_argument("kernel " + std::string(v->name) + " is for " + std::string(primitive_name(v->primitive)) +
                                  " primitives, which the scene does not contain");
  }
  // Merging closest hits of several types compares t, then id: compute both even when not asked for.
  int types = 0;
  for (const auto& [t, has] : present) types += has;
  if (types == 1) {
    // One type: its kernel writes every ray's status itself; nothing to merge.
    for (const auto& [type, has] : present) {
      if (!has) continue;
      const Variant& v = pick(type);
      const TraceFn fn = v.trace[static_cast<int>(isa)];
      if (!fn) throw std::invalid_argument("kernel " + std::string(v.name) + " was not built for " + std::string(isa_name(isa)));
      fn(scene, rays, req, out);
    }
    return;
  }
  TraceRequest inner = req;
  if (req.query == Query::kClosest && types > 1) inner.fields |= kFieldT | kFieldId;
  const bool intervals = !scene.boxes.empty() || !scene.obbs.empty() || !scene.grids.empty();
  out.hits.reset(rays.padded_size(), inner.fields, req.query, intervals);
  out.all.clear();
  HitBuffer& h = out.hits;

  for (std::size_t i = 0; i < rays.padded_size(); ++i)
    h.status[i] = i < rays.size() && is_valid(rays.get(i)) ? kMiss : kInvalid;
  TraceResult part;
  for (const auto& [type, has] : present) {
    if (!has) continue;
    const Variant& v = pick(type);
    const TraceFn fn = v.trace[static_cast<int>(isa)];
    if (!fn) throw std::invalid_argument("kernel " + std::string(v.name) + " was not built for " + std::string(isa_name(isa)));
    fn(scene, rays, inner, part);
    const HitBuffer& p = part.hits;
    for (std::size_t i = 0; i < rays.size(); ++i) {
      if (p.status[i] != kHit) continue;
      switch (req.query) {
        case Query::kAny: h.status[i] = kHit; break;
        case Query::kCount:
          h.status[i] = kHit;
          h.count[i] += p.count[i];
          break;
        case Query::kAll: h.status[i] = kHit; break;
        case Query::kClosest: {
          bool take = h.status[i] != kHit;
          if (!take) take = p.t[i] < h.t[i] || (p.t[i] == h.t[i] && !p.id.empty() && p.id[i] < h.id[i]);
          if (!take) break;
          h.status[i] = kHit;
          auto copy = [&](auto& dst, const auto& src) {
            if (!src.empty()) dst[i] = src[i];
          };
          copy(h.t, p.t);
          if (!h.t_exit.empty() && !p.t.empty()) h.t_exit[i] = p.exit(i);  // a point's exit is its t
          copy(h.id, p.id);
          copy(h.sub, p.sub);
          for (int a = 0; a < 3; ++a) copy(h.ng[a], p.ng[a]);
          copy(h.u, p.u);
          copy(h.v, p.v);
          break;
        }
      }
    }
    if (req.query == Query::kAll) out.all.insert(out.all.end(), part.all.begin(), part.all.end());
  }
  if (req.query == Query::kAll) std::sort(out.all.begin(), out.all.end(), record_less);
  if (inner.fields != req.fields) {
    if (!(req.fields & kFieldT)) h.t.clear(), h.t_exit.clear();
    if (!(req.fields & kFieldId)) h.id.clear(), h.sub.clear();
    h.fields = req.fields;
  }
}

}  // namespace isect
