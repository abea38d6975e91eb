// benchmarks/main.cpp — the Google Benchmark suite of the box and triangle kernels.
//
// For each kernel, ISA and batch (2048 rays, L1-resident; 16M rays, DRAM) and query mode (closest:
// t and status, plus id through the registry for triangles and quads; any: status only;
// closest-all: t, id, normal and uv, triangle family only) it registers
//   BM_Box<Fast|Robust,K>/rays:N/Q          the kernel templates of box.h, instantiated per ISA
//   BM_Triangle<Policy, K>/rays:N/Q         the kernel templates of triangle.h, instantiated per ISA
//   BM_Variant<name,isa>/rays:N/Q           every box-, triangle- and quad variant through the registry
//   BM_PlainSlab/rays:N/Q                   the plain slab loop (perf/baseline.h), the box family's bar
//   BM_PlainMoller/rays:N/Q, BM_PlainMollerQuad/rays:N/Q   the plain Möller–Trumbore loops
//   BM_EmbreeBox/rays:N                     Embree rtcIntersect16 on one user-geometry box with the
//                                           scalar box.slab callback (perf's direct path)
//   BM_EmbreeBoxOracle/rays:N               the same box through the oracle (its overhead)
//   BM_EmbreeTriangle/rays:N/Q, BM_EmbreeQuad/rays:N/Q     Embree on one native triangle / quad
//                                           (perf's direct path; rtcOccluded16 for any)
//   BM_EmbreeTriangleOracle/rays:N/closest  the same triangle through the oracle (its overhead)
//   BM_StreamProbe/rays:N                   the streaming-bandwidth probe (DRAM batches)
// Each primitive family runs on its own workload (perf/workload.h). One ray × M boxes (M = 4, 8,
// 16, 64): the registry's block kernels against the plain loop with the same output (t per box,
// hit bits), BM_BoxBlock<variant,isa>/boxes:M and BM_PlainBoxBlock/boxes:M, and the nearest hit
// over the boxes, BM_BoxRow<Fast|Robust,K>/boxes:M and BM_PlainBoxRow/boxes:M; one ray × M
// triangles (M = 4, 8, 16): BM_TriangleBlock<variant,isa>/triangles:M (dispatch.h
// triangle_block_function) and BM_PlainMollerBlock/triangles:M; one ray × M spheres (M = 4, 8,
// 16, 64): BM_SphereBlock<variant,isa>/spheres:M (dispatch.h sphere_block_function) and
// BM_PlainSphereBlock/spheres:M (the textbook quadratic, perf::plain_sphere_block); one ray × M
// disks, planes, cylinders, cones, ellipsoids or general quadrics (M = 4, 8, 16, 64): BM_ShapeBlock<variant,isa>/disks:M …
// (dispatch.h shape_block_function; no plain loop for these shapes). The sphere
// variants' many-rays rows are `isect bench --kernel sphere.naive,…` (perf/bench.h).
// Rates are items (rays, boxes, triangles or spheres) per second via SetItemsProcessed. The counters
// x_plain, x_embree and bw_frac come from perf::measure_group / perf::measure_paired in the same
// process right after the benchmark's own loop: median per-repetition ratios, side by side
// (docs/performance.md); x_plain and x_embree time the kernel in one group with its family's plain
// loop and Embree on the same rays and query, bw_frac pairs it with the probe.
// ISAs the CPU lacks are not registered, and a line says so.
//
// Extra flag (removed before Google Benchmark sees argv): --isect_batches=2048,16777216
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <optional>
#include <type_traits>
#include <tuple>
#include <string>
#include <vector>

#include "box_kernels.h"
#include "triangle_kernels.h"
#include "isect/dispatch.h"
#include "isect/perf/baseline.h"
#include "isect/perf/bench.h"
#include "isect/perf/embree_column.h"
#include "isect/perf/timer.h"
#include "isect/perf/workload.h"
#include "isect/triangle_block.h"

namespace isect::bench {

namespace {

constexpr double kRatioMinTime = 0.05;
constexpr int kRatioRepetitions = 5;
constexpr std::uint64_t kSeed = 1;

// One family's workload of n rays with every output buffer its loops write (the field buffers are
// sized on first use: a DRAM batch is large).
struct Batch {
  PrimitiveType family;
  RayBatch rays;
  AlignedVector<float> t, u, v, ng[3];
  AlignedVector<std::int32_t> status;
  RaySoA soa{};

  Batch(std::size_t n, PrimitiveType f)
      : family(f), rays(perf::make_rays(n, kSeed, f)), t(rays.padded_size()), status(rays.padded_size()) {
    for (int a = 0; a < 3; ++a) {
      soa.org[a] = rays.org(a);
      soa.dir[a] = rays.dir(a);
    }
    soa.tnear = rays.tnear();
    soa.tfar = rays.tfar();
    soa.padded_size = rays.padded_size();
  }
  bool dram() const { return static_cast<double>(rays.size()) * perf::kBytesPerRay >= perf::kDramBatchBytes; }
  void want_fields() {
    if (!u.empty()) return;
    for (auto* a : {&u, &v, &ng[0], &ng[1], &ng[2]}) a->resize(rays.padded_size());
  }
  perf::PlainTriangleOut plain_out(perf::BenchQuery q) {
    perf::PlainTriangleOut o;
    o.status = status.data();
    if (q == perf::BenchQuery::kAny) return o;
    o.t = t.data();
    if (q == perf::BenchQuery::kClosestAll) {
      want_fields();
      o.u = u.data();
      o.v = v.data();
      for (int a = 0; a < 3; ++a) o.ng[a] = ng[a].data();
    }
    return o;
  }
  TriangleOut direct_out(TriangleQuery q) {
    TriangleOut o;
    o.status = status.data();
    if (q == TriangleQuery::kAny) return o;
    o.t = t.data();
    if (q == TriangleQuery::kClosestAll) {
      want_fields();
      o.u = u.data();
      o.v = v.data();
      for (int a = 0; a < 3; ++a) o.ng[a] = ng[a].data();
    }
    return o;
  }
};

// Batches are built on first use and kept: the 16M batch takes a while to generate. Only one
// family's DRAM batches are kept at a time (the benchmarks are registered family by family).
Batch& batch(std::size_t n, PrimitiveType family) {
  static std::map<std::pair<std::size_t, PrimitiveType>, std::unique_ptr<Batch>> cache;
  family = perf::workload_family(family);
  auto& b = cache[{n, family}];
  if (!b) {
    b = std::make_unique<Batch>(n, family);
    if (b->dram())
      for (auto& [key, other] : cache)
        if (other && other.get() != b.get() && key.second != family && other->dram()) other.reset();
  }
  return *b;
}

const perf::EmbreeColumn& embree(PrimitiveType family, perf::EmbreePath path = perf::EmbreePath::kDirect) {
  static std::map<std::pair<PrimitiveType, perf::EmbreePath>, perf::EmbreeColumn> columns;
  family = perf::workload_family(family);
  auto it = columns.find({family, path});
  if (it == columns.end())
    it = columns.emplace(std::make_pair(family, path), perf::EmbreeColumn::create(family, path)).first;
  return it->second;
}

// What Embree runs for a row's query: the box column always closest with t; the triangle
// family's occlusion for any, closest with every field for closest-all, closest with t and id else.
std::pair<Query, Fields> embree_query(PrimitiveType family, perf::BenchQuery q) {
  if (perf::workload_family(family) == PrimitiveType::kBox) return {Query::kClosest, kFieldT};
  if (q == perf::BenchQuery::kAny) return {Query::kAny, 0};
  if (q == perf::BenchQuery::kClosestAll) return {Query::kClosest, kAllFields};
  return {Query::kClosest, kFieldT | kFieldId};
}

// The family's plain loop for a query, writing the batch's buffers.
void run_plain(Batch& b, perf::BenchQuery q) {
  switch (b.family) {
    case PrimitiveType::kTriangle: return perf::plain_moller_rays(b.rays, perf::kUnitTriangle, b.plain_out(q));
    case PrimitiveType::kQuad: return perf::plain_moller_quad_rays(b.rays, perf::kUnitQuad, b.plain_out(q));
    default:
      return perf::plain_slab_rays(b.rays, perf::kUnitBox, q == perf::BenchQuery::kAny ? nullptr : b.t.data(),
                                   b.status.data());
  }
}

// After the benchmark's own loop: the same kernel timed in one group with the plain loop of its
// family and Embree on the same rays (perf::measure_group), and, on DRAM batches, paired with the
// bandwidth probe. The kernel under test writes buffers of its own or the batch's: the plain loop
// and the probe then overwrite them, which none of them reads.
void ratio_counters(benchmark::State& state, Batch& b, perf::BenchQuery q, const std::function<void()>& kernel) {
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(b.rays.size()));
  const perf::EmbreeColumn& e = embree(b.family);
  const std::pair<Query, Fields> eq = embree_query(b.family, q);
  std::vector<std::function<void()>> group{kernel, [&] { run_plain(b, q); }};
  if (e.available()) group.push_back([&] { e.run(b.rays, eq.first, eq.second); });
  const perf::GroupMeasurement g = perf::measure_group(group, kRatioMinTime, kRatioRepetitions);
  state.counters["x_plain"] = g.ratio[1].median;
  if (e.available()) state.counters["x_embree"] = g.ratio[2].median;
  if (b.dram()) {
    // Paired with the probe (separate output buffers) for the same reason as with the plain loop.
    AlignedVector<float> pf(b.rays.padded_size());
    AlignedVector<std::int32_t> pi(b.rays.padded_size());
    const perf::PairedMeasurement bw = perf::measure_paired(
        kernel, [&] { perf::stream_probe(b.rays, pf.data(), pi.data()); }, kRatioMinTime, kRatioRepetitions);
    state.counters["bw_frac"] = bw.ratio.median;
  }
}

std::string query_suffix(perf::BenchQuery q) {
  std::string s(1, '/');
  s += perf::bench_query_name(q);
  return s;
}
std::string query_suffix(bool with_t) { return with_t ? "/closest" : "/any"; }

void register_box(const char* policy, int width, RaysFn fn, std::size_t n, bool with_t) {
  const std::string name = std::string("BM_Box<") + policy + "," + std::to_string(width) + ">/rays:" +
                           std::to_string(n) + query_suffix(with_t);
  benchmark::RegisterBenchmark(name.c_str(), [fn, n, with_t](benchmark::State& state) {
    Batch& b = batch(n, PrimitiveType::kBox);
    float* t = with_t ? b.t.data() : nullptr;
    for (auto _ : state) {
      fn(b.soa, perf::kUnitBox, t, b.status.data());
      benchmark::ClobberMemory();
    }
    ratio_counters(state, b, with_t ? perf::BenchQuery::kClosest : perf::BenchQuery::kAny,
                   [&] { fn(b.soa, perf::kUnitBox, t, b.status.data()); });
  })->UseRealTime();
}

void register_triangle(int policy, int width, TriangleRaysFn fn, std::size_t n, TriangleQuery tq) {
  const perf::BenchQuery q = tq == TriangleQuery::kAny          ? perf::BenchQuery::kAny
                             : tq == TriangleQuery::kClosestAll ? perf::BenchQuery::kClosestAll
                                                                : perf::BenchQuery::kClosest;
  const std::string name = std::string("BM_Triangle<") + kTrianglePolicyNames[policy] + ", " + std::to_string(width) +
                           ">/rays:" + std::to_string(n) + query_suffix(q);
  benchmark::RegisterBenchmark(name.c_str(), [fn, n, tq, q](benchmark::State& state) {
    Batch& b = batch(n, PrimitiveType::kTriangle);
    const BaldwinWeberCompact bw = compact(baldwin_weber_precompute(perf::kUnitTriangle));
    const TriangleOut out = b.direct_out(tq);
    for (auto _ : state) {
      fn(b.soa, perf::kUnitTriangle, bw, tq, out);
      benchmark::ClobberMemory();
    }
    ratio_counters(state, b, q, [&] { fn(b.soa, perf::kUnitTriangle, bw, tq, out); });
  })->UseRealTime();
}

void register_variant(const Variant& v, Isa isa, std::size_t n, perf::BenchQuery q) {
  const TraceFn fn = v.trace[static_cast<int>(isa)];
  const std::string name = "BM_Variant<" + std::string(v.name) + "," + std::string(isa_name(isa)) + ">/rays:" +
                           std::to_string(n) + query_suffix(q);
  const PrimitiveType prim = v.primitive;
  // Closest: t for the box family (as its plain loop), t and id for triangles and quads.
  const Fields closest = v.family == "box" ? kFieldT : kFieldT | kFieldId;
  benchmark::RegisterBenchmark(name.c_str(), [fn, prim, n, q, closest](benchmark::State& state) {
    Batch& b = batch(n, prim);
    const Scene scene = perf::unit_scene(prim);
    const TraceRequest req = perf::bench_request(q, closest);
    TraceResult out;
    fn(scene, b.rays, req, out);  // sizes `out` outside the timed loop (a 16M batch runs few iterations)
    for (auto _ : state) {
      fn(scene, b.rays, req, out);
      benchmark::ClobberMemory();
    }
    ratio_counters(state, b, q, [&] { fn(scene, b.rays, req, out); });
  })->UseRealTime();
}

void register_rate(const std::string& name, std::size_t n, PrimitiveType family, std::function<void(Batch&)> body) {
  benchmark::RegisterBenchmark(name.c_str(), [n, family, body](benchmark::State& state) {
    Batch& b = batch(n, family);
    for (auto _ : state) {
      body(b);
      benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(n));
  })->UseRealTime();
}

void register_baselines(std::size_t n) {
  for (bool with_t : {true, false}) {
    const perf::BenchQuery q = with_t ? perf::BenchQuery::kClosest : perf::BenchQuery::kAny;
    register_rate("BM_PlainSlab/rays:" + std::to_string(n) + query_suffix(with_t), n, PrimitiveType::kBox,
                  [q](Batch& b) { run_plain(b, q); });
  }
  if (embree(PrimitiveType::kBox).available())
    register_rate("BM_EmbreeBox/rays:" + std::to_string(n), n, PrimitiveType::kBox,
                  [](Batch& b) { embree(PrimitiveType::kBox).run(b.rays); });
  if (embree(PrimitiveType::kBox, perf::EmbreePath::kOracle).available())
    register_rate("BM_EmbreeBoxOracle/rays:" + std::to_string(n), n, PrimitiveType::kBox,
                  [](Batch& b) { embree(PrimitiveType::kBox, perf::EmbreePath::kOracle).run(b.rays); });
  if (static_cast<double>(n) * perf::kBytesPerRay >= perf::kDramBatchBytes) {
    const std::string name = "BM_StreamProbe/rays:" + std::to_string(n);
    benchmark::RegisterBenchmark(name.c_str(), [n](benchmark::State& state) {
      Batch& b = batch(n, PrimitiveType::kBox);
      for (auto _ : state) {
        perf::stream_probe(b.rays, b.t.data(), b.status.data());
        benchmark::ClobberMemory();
      }
      state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(n));
      state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                              static_cast<std::int64_t>(static_cast<double>(n) * perf::kBytesPerRay));
    })->UseRealTime();
  }
}

constexpr perf::BenchQuery kTriangleQueries[] = {perf::BenchQuery::kClosest, perf::BenchQuery::kAny,
                                                 perf::BenchQuery::kClosestAll};

void register_triangle_baselines(std::size_t n, PrimitiveType family) {
  {
    const std::string plain = family == PrimitiveType::kTriangle ? "BM_PlainMoller" : "BM_PlainMollerQuad";
    const std::string emb = family == PrimitiveType::kTriangle ? "BM_EmbreeTriangle" : "BM_EmbreeQuad";
    for (perf::BenchQuery q : kTriangleQueries) {
      register_rate(plain + "/rays:" + std::to_string(n) + query_suffix(q), n, family, [q](Batch& b) { run_plain(b, q); });
      if (!embree(family).available()) continue;
      const auto [query, fields] = embree_query(family, q);
      register_rate(emb + "/rays:" + std::to_string(n) + query_suffix(q), n, family,
                    [family, query = query, fields = fields](Batch& b) { embree(family).run(b.rays, query, fields); });
    }
  }
  if (family == PrimitiveType::kTriangle && embree(PrimitiveType::kTriangle, perf::EmbreePath::kOracle).available())
    register_rate("BM_EmbreeTriangleOracle/rays:" + std::to_string(n) + "/closest", n, PrimitiveType::kTriangle,
                  [](Batch& b) {
                    embree(PrimitiveType::kTriangle, perf::EmbreePath::kOracle).run(b.rays, Query::kClosest, kFieldT | kFieldId);
                  });
}

struct RowData {
  perf::BoxArray boxes;
  BoxSoA soa{};
  explicit RowData(std::size_t m) : boxes(perf::box_row(m)) {
    for (int a = 0; a < 3; ++a) {
      soa.lo[a] = boxes.lo[a].data();
      soa.hi[a] = boxes.hi[a].data();
    }
    soa.padded_size = boxes.padded_size();
  }
};

void register_row(const char* policy, int width, BoxesFn fn, std::size_t m) {
  const std::string name =
      std::string("BM_BoxRow<") + policy + "," + std::to_string(width) + ">/boxes:" + std::to_string(m);
  benchmark::RegisterBenchmark(name.c_str(), [fn, m](benchmark::State& state) {
    const RowData row(m);
    const Ray ray = perf::box_row_ray();
    for (auto _ : state) {
      Ray r = ray;
      benchmark::DoNotOptimize(r);  // keeps the per-ray precompute inside the loop
      perf::NearestBox h = fn(r, row.soa);
      benchmark::DoNotOptimize(h);
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(m));
    const perf::PairedMeasurement p = perf::measure_paired(
        [&] {
          Ray r = ray;
          benchmark::DoNotOptimize(r);
          perf::NearestBox h = fn(r, row.soa);
          benchmark::DoNotOptimize(h);
        },
        [&] {
          Ray r = ray;
          benchmark::DoNotOptimize(r);
          perf::NearestBox h = perf::plain_slab_boxes(r, row.boxes);
          benchmark::DoNotOptimize(h);
        },
        kRatioMinTime, kRatioRepetitions);
    state.counters["x_plain"] = p.ratio.median;
  })->UseRealTime();
}

// The registry's block kernel (dispatch.h box_block_function) against the plain loop with the same
// output (perf::plain_slab_block): t per box and hit bits.
void register_block(bool robust, Isa isa, std::size_t m) {
  const std::string name = std::string("BM_BoxBlock<") + (robust ? "box.slab_robust," : "box.slab,") +
                           std::string(isa_name(isa)) + ">/boxes:" + std::to_string(m);
  const BlockFn fn = box_block_function(robust, isa);
  benchmark::RegisterBenchmark(name.c_str(), [fn, m](benchmark::State& state) {
    const RowData row(m);
    std::vector<Box> list(m);
    for (std::size_t j = 0; j < m; ++j)
      list[j] = Box{{row.boxes.lo[0][j], row.boxes.lo[1][j], row.boxes.lo[2][j]},
                    {row.boxes.hi[0][j], row.boxes.hi[1][j], row.boxes.hi[2][j]}};
    const BoxBlock block(list);
    const BoxBlockView view = block.view();
    AlignedVector<float> t(std::max(block.padded_size(), row.boxes.padded_size()));
    std::vector<std::uint32_t> words(t.size() / 32 + 1);
    const Ray ray = perf::box_row_ray();
    auto kernel = [&] {
      Ray r = ray;
      benchmark::DoNotOptimize(r);
      fn(r, view, t.data(), words.data());
      benchmark::ClobberMemory();
    };
    for (auto _ : state) kernel();
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(m));
    const perf::PairedMeasurement p = perf::measure_paired(
        kernel,
        [&] {
          Ray r = ray;
          benchmark::DoNotOptimize(r);
          perf::plain_slab_block(r, row.boxes, t.data(), words.data());
          benchmark::ClobberMemory();
        },
        kRatioMinTime, kRatioRepetitions);
    state.counters["x_plain"] = p.ratio.median;
  })->UseRealTime();
}

void register_plain_block(std::size_t m) {
  const std::string name = "BM_PlainBoxBlock/boxes:" + std::to_string(m);
  benchmark::RegisterBenchmark(name.c_str(), [m](benchmark::State& state) {
    const RowData row(m);
    AlignedVector<float> t(row.boxes.padded_size());
    std::vector<std::uint32_t> words(t.size() / 32 + 1);
    const Ray ray = perf::box_row_ray();
    for (auto _ : state) {
      Ray r = ray;
      benchmark::DoNotOptimize(r);
      perf::plain_slab_block(r, row.boxes, t.data(), words.data());
      benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(m));
  })->UseRealTime();
}

void register_plain_row(std::size_t m) {
  const std::string name = "BM_PlainBoxRow/boxes:" + std::to_string(m);
  benchmark::RegisterBenchmark(name.c_str(), [m](benchmark::State& state) {
    const RowData row(m);
    const Ray ray = perf::box_row_ray();
    for (auto _ : state) {
      Ray r = ray;
      benchmark::DoNotOptimize(r);
      perf::NearestBox h = perf::plain_slab_boxes(r, row.boxes);
      benchmark::DoNotOptimize(h);
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(m));
  })->UseRealTime();
}

// One ray × M primitives: a registry block kernel against the plain loop with the same output (t
// per primitive and hit bits), on a row of M primitives along perf::box_row_ray(). Shape holds the
// primitive type, its row, its block and plain-loop arrays: Block(row) and Plain(row) are built from
// the same primitives, plain(ray, arr, t, words) is the plain loop.
template <class Block, class PlainArray, class Prim>
struct BlockShape {
  std::vector<Prim> (*row)(std::size_t);
  void (*plain)(const Ray&, const PlainArray&, float*, std::uint32_t*);
  const char* unit;  // "triangles", "spheres"
};

template <class Block, class PlainArray, class Prim, class Fn>
void register_block_kernel(const BlockShape<Block, PlainArray, Prim>& shape, const std::string& label, Fn fn,
                           std::size_t m) {
  const std::string name = label + "/" + shape.unit + ":" + std::to_string(m);
  benchmark::RegisterBenchmark(name.c_str(), [shape, fn, m](benchmark::State& state) {
    const std::vector<Prim> prims = shape.row(m);
    const PlainArray arr(prims);
    const Block block(prims);
    const auto view = block.view();
    AlignedVector<float> t(std::max(block.padded_size(), arr.padded_size()));
    std::vector<std::uint32_t> words(t.size() / 32 + 1);
    const Ray ray = perf::box_row_ray();
    auto kernel = [&] {
      Ray r = ray;
      benchmark::DoNotOptimize(r);
      fn(r, view, t.data(), words.data());
      benchmark::ClobberMemory();
    };
    for (auto _ : state) kernel();
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(m));
    const perf::PairedMeasurement p = perf::measure_paired(
        kernel,
        [&] {
          Ray r = ray;
          benchmark::DoNotOptimize(r);
          shape.plain(r, arr, t.data(), words.data());
          benchmark::ClobberMemory();
        },
        kRatioMinTime, kRatioRepetitions);
    state.counters["x_plain"] = p.ratio.median;
  })->UseRealTime();
}

template <class Block, class PlainArray, class Prim>
void register_plain_block_loop(const BlockShape<Block, PlainArray, Prim>& shape, const std::string& label,
                               std::size_t m) {
  const std::string name = label + "/" + shape.unit + ":" + std::to_string(m);
  benchmark::RegisterBenchmark(name.c_str(), [shape, m](benchmark::State& state) {
    const PlainArray arr(shape.row(m));
    AlignedVector<float> t(arr.padded_size());
    std::vector<std::uint32_t> words(t.size() / 32 + 1);
    const Ray ray = perf::box_row_ray();
    for (auto _ : state) {
      Ray r = ray;
      benchmark::DoNotOptimize(r);
      shape.plain(r, arr, t.data(), words.data());
      benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(m));
  })->UseRealTime();
}

const BlockShape<TriangleBlock, perf::TriangleArray, Triangle> kTriangleRow{perf::triangle_row, perf::plain_moller_block,
                                                                           "triangles"};
const BlockShape<SphereBlock, perf::SphereArray, Sphere> kSphereRow{perf::sphere_row, perf::plain_sphere_block, "spheres"};

// One ray × M disks, planes, cylinders, cones, ellipsoids or general quadrics: a row along +x like perf::sphere_row, every
// even primitive in the path of perf::box_row_ray(), every odd one beside it (the odd planes face
// away along z, so the ray meets them behind its origin). No plain loop: these shapes have no
// textbook baseline to pair with (perf::Baseline::kNone).
template <class P>
std::vector<P> shape_row(std::size_t m) {
  std::vector<P> out(m);
  for (std::size_t j = 0; j < m; ++j) {
    const float x = 0.5f + 2.0f * static_cast<float>(j);
    const float y = j % 2 == 1 ? 2.5f : 0.5f;
    if constexpr (std::is_same_v<P, Disk>) out[j] = Disk{{x, y, 0.5f}, {1.0f, 0.0f, 0.0f}, 0.5f};
    if constexpr (std::is_same_v<P, Plane>)
      out[j] = j % 2 == 1 ? Plane{{0.0f, 0.0f, 1.0f}, 5.0f} : Plane{{1.0f, 0.0f, 0.0f}, x};
    if constexpr (std::is_same_v<P, Cylinder>) out[j] = Cylinder{{x, y, 0.0f}, {x, y, 1.0f}, 0.5f, true};
    if constexpr (std::is_same_v<P, Ellipsoid>) out[j] = Ellipsoid{{x, y, 0.5f}, {0.5f, 0.4f, 0.3f}, glm::mat3(1.0f)};
    if constexpr (std::is_same_v<P, Cone>) out[j] = Cone{{x, y, 0.0f}, 0.5f, {x, y, 1.0f}, 0.25f, true};
    if constexpr (std::is_same_v<P, Quadric>) {
      // The sphere of radius 0.5 about (x, y, 0.5), clipped by its bounding box.
      const float z = 0.5f;
      out[j].coef = {1.0f, 1.0f, 1.0f, 0.0f, 0.0f, 0.0f, -2.0f * x, -2.0f * y, -2.0f * z, x * x + y * y + z * z - 0.25f};
      out[j].lo = glm::vec3(x - 0.5f, y - 0.5f, 0.0f);
      out[j].hi = glm::vec3(x + 0.5f, y + 0.5f, 1.0f);
    }
  }
  return out;
}

template <class P>
void register_shape_block(const char* label, const char* unit, ShapeBlockFn fn, std::size_t m) {
  const std::string name = std::string(label) + "/" + unit + ":" + std::to_string(m);
  benchmark::RegisterBenchmark(name.c_str(), [fn, m](benchmark::State& state) {
    const ShapeBlock<P> block(shape_row<P>(m));
    const ShapeBlockView view = block.view();
    AlignedVector<float> t(block.padded_size());
    std::vector<std::uint32_t> words(t.size() / 32 + 1);
    const Ray ray = perf::box_row_ray();
    for (auto _ : state) {
      Ray r = ray;
      benchmark::DoNotOptimize(r);
      fn(r, view, t.data(), words.data());
      benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(m));
  })->UseRealTime();
}

template <class P>
void register_shape_blocks(PrimitiveType type, const char* unit) {
  for (Isa isa : kAllIsas) {
    if (!isa_supported(isa)) continue;
    for (const Variant& v : variants()) {
      if (v.primitive != type) continue;
      const std::string label = "BM_ShapeBlock<" + std::string(v.name) + "," + std::string(isa_name(isa)) + ">";
      for (std::size_t m : {4, 8, 16, 64}) register_shape_block<P>(label.c_str(), unit, shape_block_function(v.name, type, isa), m);
    }
  }
}

std::string block_label(const char* kind, const char* variant, Isa isa) {
  return std::string("BM_") + kind + "<" + variant + "," + std::string(isa_name(isa)) + ">";
}

std::optional<TriangleKernels> triangle_kernels_for(Isa isa) {
  if (!isa_supported(isa)) return std::nullopt;
  switch (isa) {
    case Isa::kScalar: return triangle_kernels<Isa::kScalar>();
    case Isa::kSse4: return triangle_kernels<Isa::kSse4>();
    case Isa::kAvx2: return triangle_kernels<Isa::kAvx2>();
    case Isa::kAvx512: return triangle_kernels<Isa::kAvx512>();
  }
  return std::nullopt;
}

std::optional<BoxKernels> kernels_for(Isa isa) {
  if (!isa_supported(isa)) return std::nullopt;
  switch (isa) {
    case Isa::kScalar: return box_kernels<Isa::kScalar>();
    case Isa::kSse4: return box_kernels<Isa::kSse4>();
    case Isa::kAvx2: return box_kernels<Isa::kAvx2>();
    case Isa::kAvx512: return box_kernels<Isa::kAvx512>();
  }
  return std::nullopt;
}

// Strips --isect_batches=… from argv; returns the batch sizes (default 2048 and 16M).
std::vector<std::size_t> take_batches(int& argc, char** argv) {
  std::vector<std::size_t> batches = {2048, std::size_t{1} << 24};
  const std::string flag = "--isect_batches=";
  int out = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.rfind(flag, 0) != 0) {
      argv[out++] = argv[i];
      continue;
    }
    batches.clear();
    std::size_t pos = flag.size();
    while (pos < arg.size()) {
      std::size_t end = arg.find(',', pos);
      if (end == std::string::npos) end = arg.size();
      const std::string item = arg.substr(pos, end - pos);
      char* stop = nullptr;
      const unsigned long long v = std::strtoull(item.c_str(), &stop, 10);
      if (item.empty() || *stop != '\0' || v == 0) {
        std::fprintf(stderr, "isect_benchmarks: --isect_batches: '%s' is not a positive ray count\n", item.c_str());
        std::exit(2);
      }
      batches.push_back(static_cast<std::size_t>(v));
      pos = end + 1;
    }
  }
  argc = out;
  return batches;
}

}  // namespace

}  // namespace isect::bench

int main(int argc, char** argv) {
  using namespace isect;
  using namespace isect::bench;
  const std::vector<std::size_t> batches = take_batches(argc, argv);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;

  std::printf("embree: %s (box column: oracle; triangle and quad columns: %s)\n",
              embree(PrimitiveType::kBox).status().c_str(), embree(PrimitiveType::kTriangle).status().c_str());
  for (std::size_t n : batches) register_baselines(n);
  for (Isa isa : kAllIsas) {
    const std::optional<BoxKernels> k = kernels_for(isa);
    if (!k) {
      std::printf("skipping ISA %s: not supported by this CPU or build\n", std::string(isa_name(isa)).c_str());
      continue;
    }
    for (std::size_t n : batches)
      for (bool with_t : {true, false}) {
        register_box("Fast", k->width, k->fast_rays, n, with_t);
        register_box("Robust", k->width, k->robust_rays, n, with_t);
      }
    for (std::size_t m : {4, 8, 16, 64}) {
      register_row("Fast", k->width, k->fast_boxes, m);
      register_row("Robust", k->width, k->robust_boxes, m);
    }
  }
  for (std::size_t m : {4, 8, 16, 64}) {
    register_plain_row(m);
    register_plain_block(m);
  }
  for (Isa isa : kAllIsas) {
    if (!isa_supported(isa)) continue;
    for (bool robust : {false, true})
      for (std::size_t m : {4, 8, 16, 64}) register_block(robust, isa, m);
  }
  for (const Variant& v : variants()) {
    if (v.family != "box") continue;
    for (Isa isa : kAllIsas) {
      if (!isa_supported(isa) || v.trace[static_cast<int>(isa)] == nullptr) continue;
      for (std::size_t n : batches)
        for (perf::BenchQuery q : {perf::BenchQuery::kClosest, perf::BenchQuery::kAny}) register_variant(v, isa, n, q);
    }
  }

  // The triangle family, triangles first, then quads (one family's DRAM batches in memory at a time).
  for (std::size_t n : batches) register_triangle_baselines(n, PrimitiveType::kTriangle);
  for (Isa isa : kAllIsas) {
    const std::optional<TriangleKernels> k = triangle_kernels_for(isa);
    if (!k) continue;
    for (int policy = 0; policy < kTrianglePolicies; ++policy)
      for (std::size_t n : batches)
        for (TriangleQuery q : {TriangleQuery::kClosest, TriangleQuery::kAny, TriangleQuery::kClosestAll})
          register_triangle(policy, k->width, k->rays[policy], n, q);
  }
  for (PrimitiveType prim : {PrimitiveType::kTriangle, PrimitiveType::kQuad}) {
    if (prim == PrimitiveType::kQuad)
      for (std::size_t n : batches) register_triangle_baselines(n, PrimitiveType::kQuad);
    for (const Variant& v : variants()) {
      if (v.primitive != prim) continue;
      for (Isa isa : kAllIsas) {
        if (!isa_supported(isa) || v.trace[static_cast<int>(isa)] == nullptr) continue;
        for (std::size_t n : batches)
          for (perf::BenchQuery q : kTriangleQueries) register_variant(v, isa, n, q);
      }
    }
  }
  for (std::size_t m : {4, 8, 16}) register_plain_block_loop(kTriangleRow, "BM_PlainMollerBlock", m);
  for (Isa isa : kAllIsas) {
    if (!isa_supported(isa)) continue;
    for (const char* variant : kTriangleVariantNames)
      for (std::size_t m : {4, 8, 16})
        register_block_kernel(kTriangleRow, block_label("TriangleBlock", variant, isa),
                              triangle_block_function(variant, isa), m);
  }
  for (std::size_t m : {4, 8, 16, 64}) register_plain_block_loop(kSphereRow, "BM_PlainSphereBlock", m);
  for (Isa isa : kAllIsas) {
    if (!isa_supported(isa)) continue;
    for (const char* variant : {"sphere.naive", "sphere.stable", "sphere.double"})
      for (std::size_t m : {4, 8, 16, 64})
        register_block_kernel(kSphereRow, block_label("SphereBlock", variant, isa), sphere_block_function(variant, isa), m);
  }
  register_shape_blocks<Disk>(PrimitiveType::kDisk, "disks");
  register_shape_blocks<Plane>(PrimitiveType::kPlane, "planes");
  register_shape_blocks<Cylinder>(PrimitiveType::kCylinder, "cylinders");
  register_shape_blocks<Ellipsoid>(PrimitiveType::kEllipsoid, "ellipsoids");
  register_shape_blocks<Cone>(PrimitiveType::kCone, "cones");
  register_shape_blocks<Quadric>(PrimitiveType::kQuadric, "quadrics");
  std::fflush(stdout);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
