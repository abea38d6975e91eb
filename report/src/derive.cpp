// The derived tables of a report: measures per variant × ISA, Pareto frontiers and recommendations
// per group (family and primitive), the extremes per group (see isect/report/report.h).
#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <map>
#include <set>
#include <string>

#include "isect/report/analysis.h"
#include "isect/report/report.h"

namespace isect::report {
namespace {

using nlohmann::json;

double rate(std::uint64_t n, std::uint64_t d) { return d == 0 ? 0.0 : static_cast<double>(n) / static_cast<double>(d); }
json null_if_missing(const json& j, const char* key) { return j.contains(key) ? j[key] : json(nullptr); }

/// The closest-hit row of (kernel, isa) and batch kind (L1 or DRAM) in a benchmark document
/// (`isect.bench/2`, or the report's own kernel timings in the same row format); null when absent.
json throughput(const json& bench, const std::string& kernel, const std::string& isa, bool dram) {
  if (bench.is_null()) return nullptr;
  for (const json& r : bench["rows"])
    if (r["variant"] == kernel && r["isa"] == isa && r["query"] == "closest" && r["dram"].get<bool>() == dram)
      return {{"rays", r["rays"]},
              {"rays_per_s", r["kernel_rays_per_s"]["median"]},
              {"ratio_plain", r["ratio_plain"].is_null() ? json(nullptr) : r["ratio_plain"]["median"]},
              {"ratio_embree", r["ratio_embree"]},
              {"bandwidth_fraction", r["bandwidth_fraction"]}};
  return nullptr;
}

/// Position in kAllIsas (scalar first), for ordering rows.
int isa_rank(const json& name) {
  for (std::size_t i = 0; i < std::size(kAllIsas); ++i)
    if (name == isa_name(kAllIsas[i])) return static_cast<int>(i);
  return static_cast<int>(std::size(kAllIsas));
}

std::string group_of(const Variant& v) { return std::string(primitive_name(v.primitive)); }

// Worst over a set of values where larger is worse; null when there are none.
struct Worst {
  double v = -1.0;
  void add(double x) { v = std::max(v, x); }
  json get() const { return v < 0 ? json(nullptr) : json(v); }
};

}  // namespace

const std::vector<Measure>& measures() {
  static const std::vector<Measure> m = {
      {"false_miss_rate", "false misses (worst distribution)", true},
      {"false_hit_rate", "false hits (worst distribution)", true},
      {"ulp_p99", "t error p99 in ulps (worst distribution)", false},
      {"ulp_max", "t error max in ulps (worst distribution)", false},
      {"embree_disagreement", "hit/miss disagreement with Embree (worst distribution)", true},
      {"leak_rate", "leaks from inside closed meshes", true},
      {"self_hit_plain", "self-hits from the unoffset hit point", true},
      {"extremes_false_miss_rate", "false misses at extreme distance or scale (worst row)", true},
      {"extremes_ulp_p99", "t error p99 at extreme distance or scale (worst row, ulps)", false},
  };
  return m;
}

json derive(const json& parts, const json& header) {
  const json bench = null_if_missing(parts, "bench");
  // Per (kernel, isa): accuracy from the fuzz cells.
  std::map<std::pair<std::string, std::string>, json> rows;
  for (const json& c : parts["fuzz"]["cells"]) {
    json& row = rows[{c["kernel"], c["isa"]}];
    if (row.is_null()) row = {{"dists", json::array()}, {"contract_held", true}, {"isa_mismatches", 0}};
    const std::uint64_t n = c["rays"], ec = c["embree_compared"], em = c["embree_mismatches"];
    row["dists"].push_back({{"dist", c["dist"]},
                            {"rays", n},
                            {"reference_hits", c["reference_hits"]},
                            {"false_miss_rate", rate(c["false_misses"], n)},
                            {"false_hit_rate", rate(c["false_hits"], n)},
                            {"ulp_samples", c["ulp_samples"]},
                            {"ulp_p50", c["ulp_p50"]},
                            {"ulp_p99", c["ulp_p99"]},
                            {"ulp_max", c["ulp_max"]},
                            {"embree_compared", ec},
                            {"embree_agreement", ec == 0 ? json(nullptr) : json(1.0 - rate(em, ec))}});
    row["contract_held"] = row["contract_held"].get<bool>() && c["contract"] == "held";
    row["isa_mismatches"] = row["isa_mismatches"].get<std::uint64_t>() + c["isa_mismatches"].get<std::uint64_t>();
  }
  // Leaks and self-hits per (kernel, isa), summed over meshes.
  std::map<std::pair<std::string, std::string>, std::pair<std::uint64_t, std::uint64_t>> leaks, self_plain, self_offset;
  if (parts.contains("leaks"))
    for (const json& c : parts["leaks"]["cells"]) {
      auto& l = leaks[{c["kernel"], c["isa"]}];
      l.first += c["leaks"].get<std::uint64_t>();
      l.second += c["rays"].get<std::uint64_t>();
    }
  if (parts.contains("reintersect"))
    for (const json& c : parts["reintersect"]["cells"]) {
      auto& p = self_plain[{c["kernel"], c["isa"]}];
      p.first += c["self_plain"].get<std::uint64_t>();
      p.second += c["leaving"].get<std::uint64_t>();
      if (c["self_offset"].is_null()) continue;  // no recommended offset for this variant
      auto& q = self_offset[{c["kernel"], c["isa"]}];
      q.first += c["self_offset"].get<std::uint64_t>();
      q.second += c["leaving"].get<std::uint64_t>();
    }
  // Extremes per kernel (one ISA).
  std::map<std::string, std::pair<Worst, Worst>> extremes;  // false-miss rate, ulp p99
  json extreme_rows = json::array();
  for (const json& r : parts["sweeps"]["rows"]) {
    const std::uint64_t n = r["rays"];
    auto& w = extremes[r["kernel"]];
    w.first.add(rate(r["false_misses"], n));
    if (r["ulp_samples"].get<std::uint64_t>() > 0) w.second.add(r["ulp_p99"].get<double>());
    extreme_rows.push_back({{"kernel", r["kernel"]},
                            {"axis", r["axis"]},
                            {"exponent", r["exponent"]},
                            {"rays", n},
                            {"reference_hits", r["reference_hits"]},
                            {"false_miss_rate", rate(r["false_misses"], n)},
                            {"false_hit_rate", rate(r["false_hits"], n)},
                            {"ulp_samples", r["ulp_samples"]},
                            {"ulp_p50", r["ulp_p50"]},
                            {"ulp_p99", r["ulp_p99"]},
                            {"ulp_max", r["ulp_max"]}});
  }

  json variant_rows = json::array();
  std::set<std::string> isas_present;
  for (auto& entry : rows) {
    const std::pair<std::string, std::string> key = entry.first;  // a lambda below captures it
    json& row = entry.second;
    const Variant* v = find_variant(key.first);
    if (v == nullptr) continue;
    isas_present.insert(key.second);
    row["kernel"] = key.first;
    row["isa"] = key.second;
    row["family"] = std::string(v->family);
    row["group"] = group_of(*v);
    for (const bool dram : {false, true}) {
      json t = throughput(bench, key.first, key.second, dram);
      row[dram ? "dram" : "l1"] = t;
    }
    Worst fm, fh, p50, p99, umax, dis;
    for (const json& d : row["dists"]) {
      fm.add(d["false_miss_rate"]);
      fh.add(d["false_hit_rate"]);
      if (d["ulp_samples"].get<std::uint64_t>() > 0) {
        p50.add(d["ulp_p50"].get<double>());
        p99.add(d["ulp_p99"].get<double>());
        umax.add(d["ulp_max"].get<double>());
      }
      if (!d["embree_agreement"].is_null()) dis.add(1.0 - d["embree_agreement"].get<double>());
    }
    json m = {{"false_miss_rate", fm.get()}, {"false_hit_rate", fh.get()}, {"ulp_p50", p50.get()},
              {"ulp_p99", p99.get()},         {"ulp_max", umax.get()},       {"embree_disagreement", dis.get()}};
    auto frac = [&](const auto& map) -> json {
      const auto it = map.find(key);
      return it == map.end() ? json(nullptr) : json(rate(it->second.first, it->second.second));
    };
    m["leak_rate"] = frac(leaks);
    m["self_hit_plain"] = frac(self_plain);
    m["self_hit_offset"] = frac(self_offset);
    const auto e = extremes.find(key.first);
    m["extremes_false_miss_rate"] = e == extremes.end() ? json(nullptr) : e->second.first.get();
    m["extremes_ulp_p99"] = e == extremes.end() ? json(nullptr) : e->second.second.get();
    row["measures"] = m;
    variant_rows.push_back(row);
  }
  // Registry order.
  std::stable_sort(variant_rows.begin(), variant_rows.end(), [](const json& a, const json& b) {
    const auto ia = find_variant(a["kernel"].get<std::string>()) - variants().data();
    const auto ib = find_variant(b["kernel"].get<std::string>()) - variants().data();
    return ia != ib ? ia < ib : isa_rank(a["isa"]) < isa_rank(b["isa"]);
  });

  // Groups: one primitive type each, at the widest ISA of the campaign.
  std::string widest;
  for (const json& isa : header["isas"])
    if (widest.empty() || isa_rank(isa) > isa_rank(widest)) widest = isa;
  json groups = json::array();
  std::vector<std::string> group_names;
  for (const Variant& v : variants()) {
    const std::string g = group_of(v);
    if (std::find(group_names.begin(), group_names.end(), g) == group_names.end()) group_names.push_back(g);
  }
  for (const std::string& g : group_names) {
    json points = json::array();
    double fastest = 0.0;
    for (const json& r : variant_rows)
      if (r["group"] == g && r["isa"] == widest && !r["l1"].is_null())
        fastest = std::max(fastest, r["l1"]["rays_per_s"].get<double>());
    std::string family;
    for (const json& r : variant_rows) {
      if (r["group"] != g || r["isa"] != widest) continue;
      family = r["family"];
      json p = {{"kernel", r["kernel"]}, {"measures", r["measures"]}};
      p["cost"] = (fastest > 0 && !r["l1"].is_null()) ? json(fastest / r["l1"]["rays_per_s"].get<double>()) : json(nullptr);
      p["l1_rays_per_s"] = r["l1"].is_null() ? json(nullptr) : r["l1"]["rays_per_s"];
      points.push_back(p);
    }
    if (points.empty()) continue;
    json frontier = json::object();
    for (const Measure& m : measures()) frontier[m.key] = pareto(points, m.key);
    json group = {{"name", g}, {"family", family}, {"isa", widest}, {"points", points}, {"frontier", frontier}};
    group["recommendations"] = recommend(points);
    json ex = json::array();
    for (const json& r : extreme_rows) {
      const Variant* v = find_variant(r["kernel"].get<std::string>());
      if (v && group_of(*v) == g) ex.push_back(r);
    }
    group["extremes"] = ex;
    group["extremes_isa"] = parts["sweeps"]["isa"];
    groups.push_back(group);
  }
  return {{"variants", variant_rows}, {"groups", groups}};
}

}  // namespace isect::report
