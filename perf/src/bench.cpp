// run_bench (see bench.h): the registry kernels, the plain loop of their family, Embree and the
// bandwidth probe on one deterministic workload per batch size and primitive family.
#include "isect/perf/bench.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iterator>
#include <map>
#include <tuple>
#include <utility>
#include <stdexcept>

#include "isect/perf/baseline.h"
#include "isect/perf/embree_column.h"
#include "isect/perf/workload.h"

namespace isect::perf {

std::string_view bench_query_name(BenchQuery q) {
  switch (q) {
    case BenchQuery::kClosest: return "closest";
    case BenchQuery::kClosestAll: return "closest-all";
    case BenchQuery::kAny: return "any";
    case BenchQuery::kCount: return "count";
  }
  return "?";
}

std::optional<BenchQuery> parse_bench_query(std::string_view name) {
  for (BenchQuery q : kAllBenchQueries)
    if (bench_query_name(q) == name) return q;
  return std::nullopt;
}

TraceRequest bench_request(BenchQuery q, Fields closest_fields) {
  switch (q) {
    case BenchQuery::kClosest: return {Query::kClosest, closest_fields};
    case BenchQuery::kClosestAll: return {Query::kClosest, kAllFields};
    case BenchQuery::kAny: return {Query::kAny, 0};
    case BenchQuery::kCount: return {Query::kCount, 0};
  }
  return {};
}

std::string_view baseline_name(Baseline b) {
  switch (b) {
    case Baseline::kSlab: return "plain_slab_rays";
    case Baseline::kMoller: return "plain_moller_rays";
    case Baseline::kMollerQuad: return "plain_moller_quad_rays";
    case Baseline::kNaiveSphere: return "plain_sphere_rays";
    case Baseline::kDisk: return "plain_disk_rays";
    case Baseline::kPlane: return "plain_plane_rays";
    case Baseline::kNone: return "none";
  }
  return "?";
}

Baseline baseline_for(PrimitiveType type) {
  switch (workload_family(type)) {
    case PrimitiveType::kTriangle: return Baseline::kMoller;
    case PrimitiveType::kQuad: return Baseline::kMollerQuad;
    case PrimitiveType::kSphere: return Baseline::kNaiveSphere;
    case PrimitiveType::kDisk: return Baseline::kDisk;
    case PrimitiveType::kPlane: return Baseline::kPlane;
    case PrimitiveType::kBox: return Baseline::kSlab;
    default: return Baseline::kNone;
  }
}

std::string fields_name(Fields f) {
  std::string s;
  constexpr std::pair<Fields, const char*> kNames[] = {
      {kFieldT, "t"}, {kFieldId, "id"}, {kFieldNormal, "normal"}, {kFieldUV, "uv"}};
  for (const auto& [bit, name] : kNames)
    if (f & bit) {
      if (!s.empty()) s += ',';
      s += name;
    }
  return s;
}

namespace {

[[noreturn]] void bad_option(const std::string& field, const std::string& what) {
  throw std::invalid_argument("bench option '" + field + "': " + what);
}

std::vector<const Variant*> resolve_variants(const BenchOptions& o) {
  std::vector<const Variant*> out;
  if (o.variants.empty()) {
    for (const Variant& v : variants())
      if (v.family == "box") out.push_back(&v);
    return out;
  }
  for (const std::string& name : o.variants) {
    const Variant* v = find_variant(name);
    if (v == nullptr) bad_option("variants", "unknown variant '" + name + "'");
    out.push_back(v);
  }
  return out;
}

double hit_fraction(const TraceResult& out, Query q, std::size_t n) {
  if (n == 0) return 0.0;
  std::size_t hits = 0;
  if (q == Query::kCount) {
    for (std::size_t i = 0; i < n && i < out.hits.count.size(); ++i) hits += out.hits.count[i] > 0 ? 1 : 0;
  } else {
    for (std::size_t i = 0; i < n && i < out.hits.status.size(); ++i) hits += out.hits.status[i] == kHit ? 1 : 0;
  }
  return static_cast<double>(hits) / static_cast<double>(n);
}

nlohmann::json rate_json(const Rate& r) { return {{"median", r.median}, {"p10", r.p10}, {"p90", r.p90}}; }

// The plain loop of one family on one batch, writing what the query asks for into buffers of its own.
class PlainLoop {
 public:
  PlainLoop(Baseline b, std::size_t padded) : baseline_(b), t_(padded), u_(padded), v_(padded), status_(padded) {
    for (auto& a : ng_) a.resize(padded);
  }
  void run(const RayBatch& rays, BenchQuery q) {
    const bool with_t = q == BenchQuery::kClosest || q == BenchQuery::kClosestAll;
    const bool all = q == BenchQuery::kClosestAll;
    if (baseline_ == Baseline::kNone) return;
    if (baseline_ == Baseline::kSlab) return plain_slab_rays(rays, kUnitBox, with_t ? t_.data() : nullptr, status_.data());
    if (baseline_ == Baseline::kNaiveSphere || baseline_ == Baseline::kDisk || baseline_ == Baseline::kPlane) {
      PlainSphereOut o;
      o.status = status_.data();
      if (with_t) o.t = t_.data();
      if (all)
        for (int a = 0; a < 3; ++a) o.ng[a] = ng_[a].data();
      if (baseline_ == Baseline::kDisk) return plain_disk_rays(rays, kUnitDisk, o);
      if (baseline_ == Baseline::kPlane) return plain_plane_rays(rays, kUnitPlane, o);
      return plain_sphere_rays(rays, kUnitSphere, o);
    }
    PlainTriangleOut o;
    o.status = status_.data();
    if (with_t) o.t = t_.data();
    if (all) {
      o.u = u_.data();
      o.v = v_.data();
      for (int a = 0; a < 3; ++a) o.ng[a] = ng_[a].data();
    }
    if (baseline_ == Baseline::kMoller) plain_moller_rays(rays, kUnitTriangle, o);
    else plain_moller_quad_rays(rays, kUnitQuad, o);
  }

 private:
  Baseline baseline_;
  AlignedVector<float> t_, u_, v_, ng_[3];
  AlignedVector<std::int32_t> status_;
};

// What Embree runs for a query: closest with the ids (and every field for closest-all), or
// occlusion. The box column runs one closest query with t only whatever the row asks.
struct EmbreeQuery {
  Query query;
  Fields fields;
  bool operator<(const EmbreeQuery& o) const { return std::tie(query, fields) < std::tie(o.query, o.fields); }
};
EmbreeQuery embree_query(PrimitiveType family, BenchQuery q) {
  if (family == PrimitiveType::kBox) return {Query::kClosest, kFieldT};
  switch (q) {
    case BenchQuery::kAny: return {Query::kAny, 0};
    case BenchQuery::kClosestAll: return {Query::kClosest, kAllFields};
    default: return {Query::kClosest, kFieldT | kFieldId};  // count: one primitive, hit at most once
  }
}

}  // namespace

std::string cost_reference(std::string_view variant) {
  std::string ref;
  if (variant == "triangle.watertight") ref = "triangle.moller";
  else if (variant == "sphere.stable") ref = "sphere.naive";
  else if (const std::size_t dot = variant.rfind('.'); dot != std::string_view::npos && variant.substr(dot) == ".stable")
    ref = std::string(variant.substr(0, dot)) + ".fast";
  return !ref.empty() && find_variant(ref) != nullptr ? ref : std::string();
}

BenchResult run_bench(const BenchOptions& options) {
  BenchResult result;
  result.options = options;
  result.options.progress = nullptr;  // the caller's callback is for this run only
  if (!(options.min_time > 0.0) || !std::isfinite(options.min_time)) bad_option("min_time", "must be > 0 seconds");
  if (options.repetitions < 1) bad_option("repetitions", "must be >= 1");
  if (options.batches.empty()) bad_option("batches", "no batch size given");
  for (std::size_t b : options.batches)
    if (b == 0) bad_option("batches", "a batch of 0 rays");
  if (options.queries.empty()) bad_option("queries", "no query given");
  if (options.closest_fields == 0 || (options.closest_fields & ~kAllFields) != 0)
    bad_option("closest_fields", "must name at least one of t, id, normal, uv");

  std::vector<const Variant*> chosen;
  for (const Variant* v : resolve_variants(options)) {
    if (has_workload(v->primitive)) chosen.push_back(v);
    else result.skipped.push_back({std::string(v->name), "*", "no benchmark workload for " +
                                                                   std::string(primitive_name(v->primitive)) + "s yet"});
  }
  std::vector<Isa> isas;
  if (options.isas.empty()) {
    for (Isa isa : kAllIsas)
      if (isa_supported(isa)) isas.push_back(isa);
  } else {
    for (Isa isa : options.isas) {
      if (isa_supported(isa)) isas.push_back(isa);
      else result.skipped.push_back({"*", std::string(isa_name(isa)), "ISA not supported by this CPU or build"});
    }
  }

  // The workloads the chosen variants need, in the order of their first variant.
  std::vector<PrimitiveType> families;
  for (const Variant* v : chosen) {
    const PrimitiveType f = workload_family(v->primitive);
    if (std::find(families.begin(), families.end(), f) == families.end()) families.push_back(f);
  }
  std::map<PrimitiveType, EmbreeColumn> columns;
  for (PrimitiveType f : families)
    columns.emplace(f, options.embree ? EmbreeColumn::create(f, options.embree_path)
                                      : EmbreeColumn::disabled("not requested"));
  result.embree_status = columns.empty() ? std::string("not requested") : columns.begin()->second.status();
  for (const auto& [f, c] : columns)
    if (c.status() != "measured") result.embree_status = c.status();

  // Rows in all, for the progress callback: the loops below time one row per (batch, variant
  // built for the ISA, ISA, query).
  std::size_t rows_built = 0;
  for (const Variant* v : chosen)
    for (Isa isa : isas)
      if (v->trace[static_cast<int>(isa)] != nullptr) ++rows_built;
  const std::size_t total_rows = rows_built * options.queries.size() * options.batches.size();
  const auto report = [&](const Variant* v, Isa isa, std::size_t n, BenchQuery q) {
    if (!options.progress) return;
    BenchStep step;
    step.done = result.rows.size();
    step.total = total_rows;
    if (v != nullptr) {
      step.variant = std::string(v->name);
      step.isa = isa;
      step.rays = n;
      step.query = q;
    }
    options.progress(step);
  };

  for (std::size_t n : options.batches) {
    const bool dram = static_cast<double>(n) * kBytesPerRay >= kDramBatchBytes;
    const double rays_per_call = static_cast<double>(n);
    std::optional<Measurement> probe_alone;
    for (PrimitiveType family : families) {
      // One workload at a time: a DRAM batch is 640 MiB of rays.
      const RayBatch rays = make_rays(n, options.seed, family);
      const std::size_t padded = rays.padded_size();
      PlainLoop plain(baseline_for(family), padded);

      // The probe writes its own buffers so that pairing it with a kernel leaves the kernel's alone.
      AlignedVector<float> probe_f(dram ? padded : 0);
      AlignedVector<std::int32_t> probe_i(dram ? padded : 0);
      const std::function<void()> probe = [&] { stream_probe(rays, probe_f.data(), probe_i.data()); };

      const EmbreeColumn& embree = columns.at(family);
      for (const Variant* v : chosen) {
        if (workload_family(v->primitive) != family) continue;
        const Scene scene = unit_scene(v->primitive);
        for (Isa isa : isas) {
          const TraceFn fn = v->trace[static_cast<int>(isa)];
          if (fn == nullptr) {
            result.skipped.push_back({std::string(v->name), std::string(isa_name(isa)), "not built for this ISA"});
            continue;
          }
          for (BenchQuery q : options.queries) {
            report(v, isa, n, q);
            const TraceRequest req = bench_request(q, options.closest_fields);
            TraceResult out;
            fn(scene, rays, req, out);  // also the warm-up that sizes `out`
            BenchRow row;
            row.variant = std::string(v->name);
            row.primitive = std::string(primitive_name(v->primitive));
            row.isa = isa;
            row.rays = n;
            row.query = q;
            row.fields = req.fields;
            row.baseline = baseline_for(v->primitive);
            row.dram = dram;
            row.hit_fraction = hit_fraction(out, req.query, n);
            // The kernel, its family's plain loop, Embree and the variant whose cost the kernel is
            // held to, on the same rays, timed side by side (measure_group): the ratios are
            // medians of per-repetition ratios, so load on the machine that drifts between rows
            // does not enter them.
            std::vector<std::function<void()>> group{[&] { fn(scene, rays, req, out); }};
            if (row.baseline != Baseline::kNone) group.push_back([&] { plain.run(rays, q); });
            const EmbreeQuery eq = embree_query(family, q);
            if (embree.available()) group.push_back([&] { embree.run(rays, eq.query, eq.fields); });
            const Variant* ref = nullptr;
            if (const std::string name = cost_reference(v->name); !name.empty()) ref = find_variant(name);
            const TraceFn ref_fn = ref ? ref->trace[static_cast<int>(isa)] : nullptr;
            const Scene ref_scene = ref_fn ? unit_scene(ref->primitive) : Scene{};
            TraceResult ref_out;
            if (ref_fn) {
              ref_fn(ref_scene, rays, req, ref_out);
              group.push_back([&] { ref_fn(ref_scene, rays, req, ref_out); });
            }
            const GroupMeasurement g = measure_group(group, options.min_time, options.repetitions);
            row.kernel = g.m[0].scaled(rays_per_call);
            if (ref_fn) {
              row.reference = std::string(ref->name);
              row.ratio_reference = g.ratio.back();
            }
            std::size_t next = 1;
            if (row.baseline != Baseline::kNone) {
              row.plain = g.m[next].scaled(rays_per_call);
              row.ratio_plain = g.ratio[next];
              ++next;
            }
            if (embree.available()) {
              row.embree = g.m[next].scaled(rays_per_call);
              row.ratio_embree = g.ratio[next].median;
              row.embree_call = eq.query == Query::kAny ? "rtcOccluded16" : "rtcIntersect16";
              row.embree_path = std::string(embree_path_name(embree.path()));
            }
            if (dram) {
              // Paired with the probe, like the plain loop: DRAM bandwidth drifts with the load on the
              // machine (and with the page sizes the kernel happens to give the batch) more than anything.
              const PairedMeasurement bw = measure_paired([&] { fn(scene, rays, req, out); }, probe, options.min_time,
                                                          options.repetitions);
              row.bandwidth_fraction = bw.ratio.median;
              row.probe_gb_per_s = bw.b.scaled(rays_per_call * kBytesPerRay * 1e-9);
            }
            result.rows.push_back(row);
          }
          // Occlusion against closest with every field, paired directly: the two differ by less
          // than the drift between rows on a loaded machine.
          const bool both = std::find(options.queries.begin(), options.queries.end(), BenchQuery::kAny) !=
                                options.queries.end() &&
                            std::find(options.queries.begin(), options.queries.end(), BenchQuery::kClosestAll) !=
                                options.queries.end();
          if (both) {
            const TraceRequest any = bench_request(BenchQuery::kAny, 0), full = bench_request(BenchQuery::kClosestAll, 0);
            TraceResult a, b;
            const PairedMeasurement p = measure_paired([&] { fn(scene, rays, any, a); }, [&] { fn(scene, rays, full, b); },
                                                       options.min_time, options.repetitions);
            for (BenchRow& row : result.rows)
              if (row.variant == v->name && row.isa == isa && row.rays == n && row.query == BenchQuery::kAny)
                row.ratio_closest_all = p.ratio;
          }
        }
      }
      if (dram && !probe_alone) probe_alone = measure(probe, options.min_time, options.repetitions);
    }
    if (probe_alone) result.bandwidth.push_back({n, probe_alone->scaled(rays_per_call * kBytesPerRay * 1e-9)});
  }
  report(nullptr, Isa::kScalar, 0, BenchQuery::kClosest);
  return result;
}

nlohmann::json to_json(const BenchResult& r) {
  nlohmann::json j;
  j["schema"] = "isect.bench/2";
  nlohmann::json opt;
  opt["variants"] = r.options.variants;
  std::vector<std::string> isas;
  for (Isa isa : r.options.isas) isas.emplace_back(isa_name(isa));
  opt["isas"] = isas;
  opt["batches"] = r.options.batches;
  std::vector<std::string> queries;
  for (BenchQuery q : r.options.queries) queries.emplace_back(bench_query_name(q));
  opt["queries"] = queries;
  opt["closest_fields"] = fields_name(r.options.closest_fields);
  opt["min_time"] = r.options.min_time;
  opt["repetitions"] = r.options.repetitions;
  opt["seed"] = r.options.seed;
  opt["embree"] = r.options.embree;
  opt["embree_path"] = std::string(embree_path_name(r.options.embree_path));
  j["options"] = opt;
  j["bytes_per_ray"] = kBytesPerRay;
  j["embree_status"] = r.embree_status;
  j["bandwidth"] = nlohmann::json::array();
  for (const BandwidthRow& b : r.bandwidth) j["bandwidth"].push_back({{"rays", b.rays}, {"gb_per_s", rate_json(b.gb_per_s)}});
  j["rows"] = nlohmann::json::array();
  auto null_or = [](bool has, const nlohmann::json& v) { return has ? v : nlohmann::json(nullptr); };
  for (const BenchRow& row : r.rows) {
    nlohmann::json e;
    e["variant"] = row.variant;
    e["primitive"] = row.primitive;
    e["isa"] = std::string(isa_name(row.isa));
    e["width"] = width_of(row.isa);
    e["rays"] = row.rays;
    e["query"] = std::string(bench_query_name(row.query));
    e["fields"] = fields_name(row.fields);
    e["baseline"] = std::string(baseline_name(row.baseline));
    e["dram"] = row.dram;
    e["kernel_rays_per_s"] = rate_json(row.kernel);
    e["plain_rays_per_s"] = row.plain ? rate_json(*row.plain) : nlohmann::json(nullptr);
    e["ratio_plain"] = row.ratio_plain ? rate_json(*row.ratio_plain) : nlohmann::json(nullptr);
    e["embree_rays_per_s"] = row.embree ? rate_json(*row.embree) : nlohmann::json(nullptr);
    e["ratio_embree"] = row.ratio_embree ? nlohmann::json(*row.ratio_embree) : nlohmann::json(nullptr);
    e["embree_call"] = null_or(row.embree.has_value(), row.embree_call);
    e["embree_path"] = null_or(row.embree.has_value(), row.embree_path);
    e["bandwidth_fraction"] = row.bandwidth_fraction ? nlohmann::json(*row.bandwidth_fraction) : nlohmann::json(nullptr);
    e["probe_gb_per_s"] = row.probe_gb_per_s ? rate_json(*row.probe_gb_per_s) : nlohmann::json(nullptr);
    e["ratio_closest_all"] = row.ratio_closest_all ? rate_json(*row.ratio_closest_all) : nlohmann::json(nullptr);
    e["hit_fraction"] = row.hit_fraction;
    e["reference"] = null_or(row.ratio_reference.has_value(), row.reference);
    e["ratio_reference"] = row.ratio_reference ? rate_json(*row.ratio_reference) : nlohmann::json(nullptr);
    j["rows"].push_back(e);
  }
  j["skipped"] = nlohmann::json::array();
  for (const SkippedRow& s : r.skipped) j["skipped"].push_back({{"variant", s.variant}, {"isa", s.isa}, {"reason", s.reason}});
  return j;
}

std::string format_table(const BenchResult& r) {
  std::string s;
  char line[320];
  for (const BandwidthRow& b : r.bandwidth) {
    std::snprintf(line, sizeof line, "bandwidth probe alone, %zu rays: %.2f GB/s (p10 %.2f, p90 %.2f)\n", b.rays,
                  b.gb_per_s.median, b.gb_per_s.p10, b.gb_per_s.p90);
    s += line;
  }
  s += "embree: " + r.embree_status + "\n";
  // The plain loop of each row is named by a letter; the legend lists the ones that occur.
  constexpr Baseline kBaselines[] = {Baseline::kSlab, Baseline::kMoller, Baseline::kMollerQuad,
                                     Baseline::kNaiveSphere, Baseline::kDisk, Baseline::kPlane};
  auto tag = [](Baseline b) { return "SMQNDP"[static_cast<int>(b)]; };
  bool seen[std::size(kBaselines) + 1] = {};
  for (const BenchRow& row : r.rows) seen[static_cast<int>(row.baseline)] = true;
  for (Baseline b : kBaselines)
    if (seen[static_cast<int>(b)]) s += std::string("plain ") + tag(b) + " = perf::" + std::string(baseline_name(b)) + "\n";
  std::snprintf(line, sizeof line, "%-22s %-7s %9s %-11s %11s %13s %8s %11s %9s %7s %5s %9s %7s\n", "variant", "isa",
                "rays", "query", "kernel Mr/s", "plain Mr/s", "x plain", "embree Mr/s", "x embree", "bw %", "hit",
                "x c-all", "x ref");
  s += line;
  for (const BenchRow& row : r.rows) {
    char emb[32] = "-", xemb[32] = "-", bw[32] = "-", plain[32] = "-", xplain[32] = "-", xall[32] = "-", xref[32] = "-";
    if (row.ratio_reference) std::snprintf(xref, sizeof xref, "%.2f", row.ratio_reference->median);
    if (row.ratio_closest_all) std::snprintf(xall, sizeof xall, "%.2f", row.ratio_closest_all->median);
    if (row.embree) std::snprintf(emb, sizeof emb, "%.1f", row.embree->median * 1e-6);
    if (row.ratio_embree) std::snprintf(xemb, sizeof xemb, "%.1f", *row.ratio_embree);
    if (row.bandwidth_fraction) std::snprintf(bw, sizeof bw, "%.0f", *row.bandwidth_fraction * 100.0);
    if (row.plain) std::snprintf(plain, sizeof plain, "%.1f (%c)", row.plain->median * 1e-6, tag(row.baseline));
    if (row.ratio_plain) std::snprintf(xplain, sizeof xplain, "%.2f", row.ratio_plain->median);
    std::snprintf(line, sizeof line, "%-22s %-7s %9zu %-11s %11.1f %13s %8s %11s %9s %7s %5.2f %9s %7s\n",
                  row.variant.c_str(), std::string(isa_name(row.isa)).c_str(), row.rays,
                  std::string(bench_query_name(row.query)).c_str(), row.kernel.median * 1e-6, plain, xplain, emb,
                  xemb, bw, row.hit_fraction, xall, xref);
    s += line;
  }
  for (const SkippedRow& k : r.skipped) s += "skipped " + k.variant + " on " + k.isa + ": " + k.reason + "\n";
  return s;
}

}  // namespace isect::perf
