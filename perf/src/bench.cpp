// run_bench (see bench.h): the registry kernels, the plain loop, Embree and the bandwidth probe on
// one deterministic workload per batch size.
#include "isect/perf/bench.h"

#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <stdexcept>

#include "isect/perf/baseline.h"
#include "isect/perf/embree_column.h"
#include "isect/perf/workload.h"

namespace isect::perf {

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
    if (v->family != "box") bad_option("variants", "'" + name + "' is not a box-family variant");
    out.push_back(v);
  }
  return out;
}

Fields fields_for(Query q) { return q == Query::kClosest ? kFieldT : Fields{0}; }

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

}  // namespace

BenchResult run_bench(const BenchOptions& options) {
  BenchResult result;
  result.options = options;
  if (!(options.min_time > 0.0) || !std::isfinite(options.min_time)) bad_option("min_time", "must be > 0 seconds");
  if (options.repetitions < 1) bad_option("repetitions", "must be >= 1");
  if (options.batches.empty()) bad_option("batches", "no batch size given");
  for (std::size_t b : options.batches)
    if (b == 0) bad_option("batches", "a batch of 0 rays");
  if (options.queries.empty()) bad_option("queries", "no query given");
  for (Query q : options.queries)
    if (q == Query::kAll) bad_option("queries", "'all' is not timed (its output size depends on the scene)");

  const std::vector<const Variant*> chosen = resolve_variants(options);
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

  const EmbreeColumn embree = options.embree ? EmbreeColumn::create() : EmbreeColumn::disabled("not requested");
  result.embree_status = embree.status();

  for (std::size_t n : options.batches) {
    const RayBatch rays = make_rays(n, options.seed);
    const std::size_t padded = rays.padded_size();
    AlignedVector<float> t(padded);
    AlignedVector<std::int32_t> status(padded);
    const bool dram = static_cast<double>(n) * kBytesPerRay >= kDramBatchBytes;
    const double rays_per_call = static_cast<double>(n);

    // The probe writes its own buffers so that pairing it with a kernel leaves the kernel's alone.
    AlignedVector<float> probe_f(dram ? padded : 0);
    AlignedVector<std::int32_t> probe_i(dram ? padded : 0);
    const std::function<void()> probe = [&] { stream_probe(rays, probe_f.data(), probe_i.data()); };

    std::optional<Rate> embree_rate;
    if (embree.available()) {
      const Measurement m = embree.measure(rays, options.min_time, options.repetitions);
      embree_rate = m.scaled(rays_per_call);
    }

    for (const Variant* v : chosen) {
      const Scene scene = unit_scene(v->primitive);
      for (Isa isa : isas) {
        const TraceFn fn = v->trace[static_cast<int>(isa)];
        if (fn == nullptr) {
          result.skipped.push_back({std::string(v->name), std::string(isa_name(isa)), "not built for this ISA"});
          continue;
        }
        for (Query q : options.queries) {
          const TraceRequest req{q, fields_for(q)};
          TraceResult out;
          fn(scene, rays, req, out);  // also the warm-up that sizes `out`
          BenchRow row;
          row.variant = std::string(v->name);
          row.primitive = std::string(primitive_name(v->primitive));
          row.isa = isa;
          row.rays = n;
          row.query = q;
          row.dram = dram;
          row.hit_fraction = hit_fraction(out, q, n);
          float* t_out = q == Query::kClosest ? t.data() : nullptr;
          const PairedMeasurement p = measure_paired([&] { fn(scene, rays, req, out); },
                                                     [&] { plain_slab_rays(rays, kUnitBox, t_out, status.data()); },
                                                     options.min_time, options.repetitions);
          row.kernel = p.a.scaled(rays_per_call);
          row.plain = p.b.scaled(rays_per_call);
          row.ratio_plain = p.ratio;
          if (embree_rate) {
            row.embree = embree_rate;
            row.ratio_embree = row.kernel.median / embree_rate->median;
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
      }
    }
    if (dram) {
      const Measurement m = measure(probe, options.min_time, options.repetitions);
      result.bandwidth.push_back({n, m.scaled(rays_per_call * kBytesPerRay * 1e-9)});
    }
  }
  return result;
}

nlohmann::json to_json(const BenchResult& r) {
  nlohmann::json j;
  j["schema"] = "isect.bench/1";
  nlohmann::json opt;
  opt["variants"] = r.options.variants;
  std::vector<std::string> isas;
  for (Isa isa : r.options.isas) isas.emplace_back(isa_name(isa));
  opt["isas"] = isas;
  opt["batches"] = r.options.batches;
  std::vector<std::string> queries;
  for (Query q : r.options.queries) queries.emplace_back(query_name(q));
  opt["queries"] = queries;
  opt["min_time"] = r.options.min_time;
  opt["repetitions"] = r.options.repetitions;
  opt["seed"] = r.options.seed;
  opt["embree"] = r.options.embree;
  j["options"] = opt;
  j["bytes_per_ray"] = kBytesPerRay;
  j["embree_status"] = r.embree_status;
  j["bandwidth"] = nlohmann::json::array();
  for (const BandwidthRow& b : r.bandwidth) j["bandwidth"].push_back({{"rays", b.rays}, {"gb_per_s", rate_json(b.gb_per_s)}});
  j["rows"] = nlohmann::json::array();
  for (const BenchRow& row : r.rows) {
    nlohmann::json e;
    e["variant"] = row.variant;
    e["primitive"] = row.primitive;
    e["isa"] = std::string(isa_name(row.isa));
    e["width"] = width_of(row.isa);
    e["rays"] = row.rays;
    e["query"] = std::string(query_name(row.query));
    e["dram"] = row.dram;
    e["kernel_rays_per_s"] = rate_json(row.kernel);
    e["plain_rays_per_s"] = rate_json(row.plain);
    e["ratio_plain"] = rate_json(row.ratio_plain);
    e["embree_rays_per_s"] = row.embree ? rate_json(*row.embree) : nlohmann::json(nullptr);
    e["ratio_embree"] = row.ratio_embree ? nlohmann::json(*row.ratio_embree) : nlohmann::json(nullptr);
    e["bandwidth_fraction"] = row.bandwidth_fraction ? nlohmann::json(*row.bandwidth_fraction) : nlohmann::json(nullptr);
    e["probe_gb_per_s"] = row.probe_gb_per_s ? rate_json(*row.probe_gb_per_s) : nlohmann::json(nullptr);
    e["hit_fraction"] = row.hit_fraction;
    j["rows"].push_back(e);
  }
  j["skipped"] = nlohmann::json::array();
  for (const SkippedRow& s : r.skipped) j["skipped"].push_back({{"variant", s.variant}, {"isa", s.isa}, {"reason", s.reason}});
  return j;
}

std::string format_table(const BenchResult& r) {
  std::string s;
  char line[256];
  for (const BandwidthRow& b : r.bandwidth) {
    std::snprintf(line, sizeof line, "bandwidth probe alone, %zu rays: %.2f GB/s (p10 %.2f, p90 %.2f)\n", b.rays,
                  b.gb_per_s.median, b.gb_per_s.p10, b.gb_per_s.p90);
    s += line;
  }
  s += "embree: " + r.embree_status + "\n";
  std::snprintf(line, sizeof line, "%-16s %-7s %9s %-8s %11s %11s %8s %11s %9s %7s\n", "variant", "isa", "rays", "query",
                "kernel Mr/s", "plain Mr/s", "x plain", "embree Mr/s", "x embree", "bw %");
  s += line;
  for (const BenchRow& row : r.rows) {
    char emb[32] = "-", xemb[32] = "-", bw[32] = "-";
    if (row.embree) std::snprintf(emb, sizeof emb, "%.1f", row.embree->median * 1e-6);
    if (row.ratio_embree) std::snprintf(xemb, sizeof xemb, "%.1f", *row.ratio_embree);
    if (row.bandwidth_fraction) std::snprintf(bw, sizeof bw, "%.0f", *row.bandwidth_fraction * 100.0);
    std::snprintf(line, sizeof line, "%-16s %-7s %9zu %-8s %11.1f %11.1f %8.2f %11s %9s %7s\n", row.variant.c_str(),
                  std::string(isa_name(row.isa)).c_str(), row.rays, std::string(query_name(row.query)).c_str(),
                  row.kernel.median * 1e-6, row.plain.median * 1e-6, row.ratio_plain.median, emb, xemb, bw);
    s += line;
  }
  for (const SkippedRow& k : r.skipped) s += "skipped " + k.variant + " on " + k.isa + ": " + k.reason + "\n";
  return s;
}

}  // namespace isect::perf
