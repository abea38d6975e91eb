// run_crossover (see crossover.h): brute force through the registry vs Embree's BVH per scene size.
#include "isect/perf/crossover.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "isect/perf/workload.h"

namespace isect::perf {

namespace {

[[noreturn]] void bad_option(const std::string& field, const std::string& what) {
  throw std::invalid_argument("crossover option '" + field + "': " + what);
}

nlohmann::json rate_json(const Rate& r) { return {{"median", r.median}, {"p10", r.p10}, {"p90", r.p90}}; }

// The crossover of rows of one (variant, ISA), in increasing M.
Crossover find_crossover(const std::vector<const CrossoverRow*>& rows) {
  Crossover c;
  c.variant = rows.front()->variant;
  c.isa = rows.front()->isa;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    if (!rows[k]->ratio || !(rows[k]->ratio->median < 1.0)) continue;
    c.first_m = rows[k]->m;
    if (k > 0 && rows[k - 1]->ratio) {
      const double ra = rows[k - 1]->ratio->median, rb = rows[k]->ratio->median;
      const double la = std::log(static_cast<double>(rows[k - 1]->m)), lb = std::log(static_cast<double>(rows[k]->m));
      const double f = std::log(ra) / (std::log(ra) - std::log(rb));  // ra >= 1 > rb, so f in [0, 1)
      c.estimate = std::exp(la + f * (lb - la));
    }
    break;
  }
  return c;
}

}  // namespace

CrossoverResult run_crossover(const CrossoverOptions& options) {
  CrossoverResult result;
  result.options = options;
  if (!(options.min_time > 0.0) || !std::isfinite(options.min_time)) bad_option("min_time", "must be > 0 seconds");
  if (options.repetitions < 1) bad_option("repetitions", "must be >= 1");
  if (options.rays == 0) bad_option("rays", "a batch of 0 rays");
  if (options.sizes.empty()) bad_option("sizes", "no scene size given");
  for (std::size_t m : options.sizes)
    if (m == 0) bad_option("sizes", "a scene of 0 triangles");
  if (options.variants.empty()) bad_option("variants", "no variant given");
  std::vector<const Variant*> chosen;
  for (const std::string& name : options.variants) {
    const Variant* v = find_variant(name);
    if (v == nullptr) bad_option("variants", "unknown variant '" + name + "'");
    if (v->primitive != PrimitiveType::kTriangle) bad_option("variants", "'" + name + "' is not a triangle variant");
    chosen.push_back(v);
  }
  std::vector<Isa> isas = options.isas;
  if (isas.empty()) isas.push_back(best_isa());
  for (Isa isa : isas) {
    if (!isa_supported(isa)) bad_option("isas", "ISA " + std::string(isa_name(isa)) + " is not supported on this CPU");
    for (const Variant* v : chosen)
      if (v->trace[static_cast<int>(isa)] == nullptr)
        bad_option("isas", std::string(v->name) + " is not built for " + std::string(isa_name(isa)));
  }
  result.options.isas = isas;
  std::vector<std::size_t> sizes = options.sizes;
  std::sort(sizes.begin(), sizes.end());
  sizes.erase(std::unique(sizes.begin(), sizes.end()), sizes.end());
  result.options.sizes = sizes;

  const RayBatch rays = make_rays(options.rays, options.seed);
  const double n = static_cast<double>(options.rays);
  result.embree_status = options.embree ? "measured" : "not requested";
  for (std::size_t m : sizes) {
    const std::vector<Triangle> tris = crossover_triangles(m, options.seed);
    Scene scene;
    for (const Triangle& t : tris) scene.add(t);
    const EmbreeColumn embree =
        options.embree ? EmbreeColumn::create(tris, options.embree_path) : EmbreeColumn::disabled("not requested");
    if (options.embree && !embree.available()) result.embree_status = embree.status();
    EmbreeHits reference;
    if (embree.available()) embree.trace(rays, reference);
    for (const Variant* v : chosen) {
      for (Isa isa : isas) {
        const TraceFn fn = v->trace[static_cast<int>(isa)];
        const TraceRequest req{Query::kClosest, kFieldT | kFieldId};
        TraceResult out;
        fn(scene, rays, req, out);
        CrossoverRow row;
        row.variant = std::string(v->name);
        row.isa = isa;
        row.m = m;
        std::size_t hits = 0, same = 0;
        for (std::size_t i = 0; i < rays.size(); ++i) {
          const bool hit = out.hits.status[i] == kHit;
          hits += hit ? 1 : 0;
          if (embree.available()) {
            const bool ehit = reference.status[i] == 1;
            same += hit == ehit && (!hit || out.hits.id[i] == reference.id[i]) ? 1 : 0;
          }
        }
        row.brute_hit_fraction = static_cast<double>(hits) / n;
        const auto brute = [&] { fn(scene, rays, req, out); };
        if (embree.available()) {
          row.agreement = static_cast<double>(same) / n;
          const PairedMeasurement p = measure_paired(
              brute, [&] { embree.run(rays, Query::kClosest, kFieldT | kFieldId); }, options.min_time,
              options.repetitions);
          row.brute = p.a.scaled(n);
          row.embree = p.b.scaled(n);
          row.ratio = p.ratio;
        } else {
          row.brute = measure(brute, options.min_time, options.repetitions).scaled(n);
        }
        result.rows.push_back(row);
      }
    }
  }
  if (options.embree) {
    for (const Variant* v : chosen)
      for (Isa isa : isas) {
        std::vector<const CrossoverRow*> mine;
        for (const CrossoverRow& r : result.rows)
          if (r.variant == v->name && r.isa == isa) mine.push_back(&r);
        result.crossovers.push_back(find_crossover(mine));
      }
  }
  return result;
}

nlohmann::json crossover_json(const CrossoverResult& r) {
  nlohmann::json j;
  j["schema"] = "isect.crossover/1";
  nlohmann::json opt;
  opt["variants"] = r.options.variants;
  std::vector<std::string> isas;
  for (Isa isa : r.options.isas) isas.emplace_back(isa_name(isa));
  opt["isas"] = isas;
  opt["sizes"] = r.options.sizes;
  opt["rays"] = r.options.rays;
  opt["min_time"] = r.options.min_time;
  opt["repetitions"] = r.options.repetitions;
  opt["seed"] = r.options.seed;
  opt["embree"] = r.options.embree;
  opt["embree_path"] = std::string(embree_path_name(r.options.embree_path));
  j["options"] = opt;
  j["embree_status"] = r.embree_status;
  j["rows"] = nlohmann::json::array();
  for (const CrossoverRow& row : r.rows) {
    nlohmann::json e;
    e["variant"] = row.variant;
    e["isa"] = std::string(isa_name(row.isa));
    e["width"] = width_of(row.isa);
    e["m"] = row.m;
    e["brute_rays_per_s"] = rate_json(row.brute);
    e["embree_rays_per_s"] = row.embree ? rate_json(*row.embree) : nlohmann::json(nullptr);
    e["ratio_brute_embree"] = row.ratio ? rate_json(*row.ratio) : nlohmann::json(nullptr);
    e["brute_hit_fraction"] = row.brute_hit_fraction;
    e["agreement"] = row.agreement ? nlohmann::json(*row.agreement) : nlohmann::json(nullptr);
    j["rows"].push_back(e);
  }
  j["crossovers"] = nlohmann::json::array();
  for (const Crossover& c : r.crossovers) {
    nlohmann::json e;
    e["variant"] = c.variant;
    e["isa"] = std::string(isa_name(c.isa));
    e["first_m"] = c.first_m ? nlohmann::json(*c.first_m) : nlohmann::json(nullptr);
    e["estimate"] = c.estimate ? nlohmann::json(*c.estimate) : nlohmann::json(nullptr);
    j["crossovers"].push_back(e);
  }
  return j;
}

std::string format_crossover(const CrossoverResult& r) {
  std::string s = "embree: " + r.embree_status + " (" + std::string(embree_path_name(r.options.embree_path)) +
                  " path, rtcIntersect16)\n";
  char line[256];
  std::snprintf(line, sizeof line, "%-22s %-7s %6s %12s %12s %9s %6s %7s\n", "variant", "isa", "M", "brute Mr/s",
                "embree Mr/s", "x embree", "hit", "agree");
  s += line;
  for (const CrossoverRow& row : r.rows) {
    char emb[32] = "-", x[32] = "-", agree[32] = "-";
    if (row.embree) std::snprintf(emb, sizeof emb, "%.2f", row.embree->median * 1e-6);
    if (row.ratio) std::snprintf(x, sizeof x, "%.2f", row.ratio->median);
    if (row.agreement) std::snprintf(agree, sizeof agree, "%.4f", *row.agreement);
    std::snprintf(line, sizeof line, "%-22s %-7s %6zu %12.2f %12s %9s %6.3f %7s\n", row.variant.c_str(),
                  std::string(isa_name(row.isa)).c_str(), row.m, row.brute.median * 1e-6, emb, x,
                  row.brute_hit_fraction, agree);
    s += line;
  }
  for (const Crossover& c : r.crossovers) {
    std::string where = "Embree is not faster at any M measured";
    if (c.first_m) {
      where = "Embree faster from M = " + std::to_string(*c.first_m);
      if (c.estimate) {
        std::snprintf(line, sizeof line, " (ratio 1 near M = %.0f)", *c.estimate);
        where += line;
      } else {
        where += " (the smallest size measured)";
      }
    }
    s += "crossover " + c.variant + " " + std::string(isa_name(c.isa)) + ": " + where + "\n";
  }
  return s;
}

}  // namespace isect::perf
