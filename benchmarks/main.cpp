// benchmarks/main.cpp — the Google Benchmark suite of the box kernels.
//
// For each box kernel, ISA and batch (2048 rays, L1-resident; 16M rays, DRAM) and query mode
// (closest: t and status; any: status only) it registers
//   BM_Box<Fast|Robust,K>/rays:N/Q        the kernel templates of box.h, instantiated per ISA
//   BM_Variant<name,isa>/rays:N/Q         every box-family variant through the registry
//   BM_PlainSlab/rays:N/Q                 the plain compiler-vectorized loop (perf/baseline.h)
//   BM_EmbreeBox/rays:N                   Embree rtcIntersect16 on the one-box scene
//   BM_StreamProbe/rays:N                 the streaming-bandwidth probe (DRAM batches)
// and one ray × M boxes (M = 4, 8, 16, 64): the registry's block kernels against the plain loop with
// the same output (t per box, hit bits), BM_BoxBlock<variant,isa>/boxes:M and BM_PlainBoxBlock/boxes:M,
// and the nearest hit over the boxes, BM_BoxRow<Fast|Robust,K>/boxes:M and BM_PlainBoxRow/boxes:M.
// Rates are items (rays or boxes) per second via SetItemsProcessed. The counters x_plain,
// x_embree and bw_frac come from perf::measure_paired / perf::measure in the same process right
// after the benchmark's own loop: median per-repetition ratios, side by side (docs/performance.md);
// x_plain and bw_frac pair the kernel with the plain loop and with the probe.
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
#include <string>
#include <vector>

#include "box_kernels.h"
#include "isect/dispatch.h"
#include "isect/perf/baseline.h"
#include "isect/perf/bench.h"
#include "isect/perf/embree_column.h"
#include "isect/perf/timer.h"
#include "isect/perf/workload.h"

namespace isect::bench {

namespace {

constexpr double kRatioMinTime = 0.05;
constexpr int kRatioRepetitions = 5;
constexpr std::uint64_t kSeed = 1;

struct Batch {
  RayBatch rays;
  AlignedVector<float> t;
  AlignedVector<std::int32_t> status;
  RaySoA soa{};
  std::optional<double> embree_rays_per_s;
  bool embree_measured = false;

  explicit Batch(std::size_t n) : rays(perf::make_rays(n, kSeed)), t(rays.padded_size()), status(rays.padded_size()) {
    for (int a = 0; a < 3; ++a) {
      soa.org[a] = rays.org(a);
      soa.dir[a] = rays.dir(a);
    }
    soa.tnear = rays.tnear();
    soa.tfar = rays.tfar();
    soa.padded_size = rays.padded_size();
  }
  bool dram() const { return static_cast<double>(rays.size()) * perf::kBytesPerRay >= perf::kDramBatchBytes; }
};

// Batches are built on first use and kept: the 16M batch takes a while to generate.
Batch& batch(std::size_t n) {
  static std::map<std::size_t, std::unique_ptr<Batch>> cache;
  auto& b = cache[n];
  if (!b) b = std::make_unique<Batch>(n);
  return *b;
}

const perf::EmbreeColumn& embree() {
  static const perf::EmbreeColumn column = perf::EmbreeColumn::create();
  return column;
}

std::optional<double> embree_rate(Batch& b) {
  if (!b.embree_measured && embree().available()) {
    const perf::Measurement m = embree().measure(b.rays, kRatioMinTime * 2, kRatioRepetitions);
    b.embree_rays_per_s = m.calls_per_s.median * static_cast<double>(b.rays.size());
  }
  b.embree_measured = true;
  return b.embree_rays_per_s;
}

// After the benchmark's own loop: the same kernel paired with the plain loop on the same rays,
// and, on DRAM batches, with the bandwidth probe; Embree is measured once per batch and process.
void ratio_counters(benchmark::State& state, Batch& b, bool with_t, const std::function<void()>& kernel) {
  const double n = static_cast<double>(b.rays.size());
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(b.rays.size()));
  float* t = with_t ? b.t.data() : nullptr;
  const perf::PairedMeasurement p = perf::measure_paired(
      kernel, [&] { perf::plain_slab_rays(b.rays, perf::kUnitBox, t, b.status.data()); }, kRatioMinTime,
      kRatioRepetitions);
  const double kernel_rate = p.a.calls_per_s.median * n;
  state.counters["x_plain"] = p.ratio.median;
  if (const std::optional<double> e = embree_rate(b)) state.counters["x_embree"] = kernel_rate / *e;
  if (b.dram()) {
    // Paired with the probe (separate output buffers) for the same reason as with the plain loop.
    AlignedVector<float> pf(b.rays.padded_size());
    AlignedVector<std::int32_t> pi(b.rays.padded_size());
    const perf::PairedMeasurement bw = perf::measure_paired(
        kernel, [&] { perf::stream_probe(b.rays, pf.data(), pi.data()); }, kRatioMinTime, kRatioRepetitions);
    state.counters["bw_frac"] = bw.ratio.median;
  }
}

std::string query_suffix(bool with_t) { return with_t ? "/closest" : "/any"; }

void register_box(const char* policy, int width, RaysFn fn, std::size_t n, bool with_t) {
  const std::string name = std::string("BM_Box<") + policy + "," + std::to_string(width) + ">/rays:" +
                           std::to_string(n) + query_suffix(with_t);
  benchmark::RegisterBenchmark(name.c_str(), [fn, n, with_t](benchmark::State& state) {
    Batch& b = batch(n);
    float* t = with_t ? b.t.data() : nullptr;
    for (auto _ : state) {
      fn(b.soa, perf::kUnitBox, t, b.status.data());
      benchmark::ClobberMemory();
    }
    ratio_counters(state, b, with_t, [&] { fn(b.soa, perf::kUnitBox, t, b.status.data()); });
  })->UseRealTime();
}

void register_variant(const Variant& v, Isa isa, std::size_t n, Query q) {
  const TraceFn fn = v.trace[static_cast<int>(isa)];
  const bool with_t = q == Query::kClosest;
  const std::string name = "BM_Variant<" + std::string(v.name) + "," + std::string(isa_name(isa)) + ">/rays:" +
                           std::to_string(n) + query_suffix(with_t);
  const PrimitiveType prim = v.primitive;
  benchmark::RegisterBenchmark(name.c_str(), [fn, prim, n, q, with_t](benchmark::State& state) {
    Batch& b = batch(n);
    const Scene scene = perf::unit_scene(prim);
    const TraceRequest req{q, with_t ? kFieldT : Fields{0}};
    TraceResult out;
    fn(scene, b.rays, req, out);  // sizes `out` outside the timed loop (a 16M batch runs few iterations)
    for (auto _ : state) {
      fn(scene, b.rays, req, out);
      benchmark::ClobberMemory();
    }
    ratio_counters(state, b, with_t, [&] { fn(scene, b.rays, req, out); });
  })->UseRealTime();
}

void register_baselines(std::size_t n) {
  for (bool with_t : {true, false}) {
    const std::string name = "BM_PlainSlab/rays:" + std::to_string(n) + query_suffix(with_t);
    benchmark::RegisterBenchmark(name.c_str(), [n, with_t](benchmark::State& state) {
      Batch& b = batch(n);
      float* t = with_t ? b.t.data() : nullptr;
      for (auto _ : state) {
        perf::plain_slab_rays(b.rays, perf::kUnitBox, t, b.status.data());
        benchmark::ClobberMemory();
      }
      state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(n));
    })->UseRealTime();
  }
  if (embree().available()) {
    const std::string name = "BM_EmbreeBox/rays:" + std::to_string(n);
    benchmark::RegisterBenchmark(name.c_str(), [n](benchmark::State& state) {
      Batch& b = batch(n);
      for (auto _ : state) {
        embree().trace(b.rays, b.t.data(), b.status.data());
        benchmark::ClobberMemory();
      }
      state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(n));
    })->UseRealTime();
  }
  if (static_cast<double>(n) * perf::kBytesPerRay >= perf::kDramBatchBytes) {
    const std::string name = "BM_StreamProbe/rays:" + std::to_string(n);
    benchmark::RegisterBenchmark(name.c_str(), [n](benchmark::State& state) {
      Batch& b = batch(n);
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

  std::printf("embree: %s\n", embree().status().c_str());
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
        for (Query q : {Query::kClosest, Query::kAny}) register_variant(v, isa, n, q);
    }
  }
  std::fflush(stdout);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
