// The Markdown report and the terminal summary (see isect/report/report.h).
#include <algorithm>
#include <cstdio>
#include <string>

#include "isect/report/report.h"
#include "isect/report/analysis.h"

namespace isect::report {
namespace {

using nlohmann::json;

std::string fmt(const char* f, double x) {
  char b[64];
  std::snprintf(b, sizeof b, f, x);
  return b;
}
/// A rate as a percentage; exactly 0 as "0"; null as "–".
std::string pct(const json& x) {
  if (x.is_null()) return "–";
  const double v = x.get<double>();
  if (v == 0.0) return "0";
  return v >= 0.001 ? fmt("%.2f%%", 100.0 * v) : fmt("%.1e%%", 100.0 * v);
}
std::string ulps(const json& x) {
  if (x.is_null()) return "–";
  const double v = x.get<double>();
  return v >= 1e6 ? fmt("%.1e", v) : fmt("%.0f", v);
}
std::string value_of(const Measure& m, const json& x) { return m.fraction ? pct(x) : ulps(x); }
std::string mrays(const json& t) { return t.is_null() ? "–" : fmt("%.1f", t["rays_per_s"].get<double>() / 1e6); }
std::string ratio(const json& t, const char* key) {
  return t.is_null() || t[key].is_null() ? "–" : fmt("%.2f×", t[key].get<double>());
}
std::string cost(const json& c) { return c.is_null() ? "–" : fmt("%.2f×", c.get<double>()); }
std::string code(const json& s) { return "`" + s.get<std::string>() + "`"; }

std::string title(const json& g) { return g["name"].get<std::string>() + " (" + g["family"].get<std::string>() + " family)"; }

std::string throughput_table(const json& report, const json& g) {
  std::string s =
      "| variant | ISA | L1 Mrays/s | × plain | × Embree | DRAM Mrays/s | × plain | × Embree | false miss | false hit | "
      "ulp p50 / p99 / max | Embree agree | leaks | self-hits | contract |\n"
      "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";
  for (const json& r : report["variants"]) {
    if (r["group"] != g["name"]) continue;
    const json& m = r["measures"];
    const json& l1 = r["l1"];
    const json& dram = r["dram"];
    const json agree = m["embree_disagreement"].is_null() ? json(nullptr) : json(1.0 - m["embree_disagreement"].get<double>());
    s += "| " + code(r["kernel"]) + " | " + r["isa"].get<std::string>() + " | " + mrays(l1) + " | " + ratio(l1, "ratio_plain") +
         " | " + ratio(l1, "ratio_embree") + " | " + mrays(dram) + " | " + ratio(dram, "ratio_plain") + " | " +
         ratio(dram, "ratio_embree") + " | " + pct(m["false_miss_rate"]) + " | " + pct(m["false_hit_rate"]) + " | " +
         ulps(m["ulp_p50"]) + " / " + ulps(m["ulp_p99"]) + " / " + ulps(m["ulp_max"]) + " | " +
         (agree.is_null() ? "–" : fmt("%.2f%%", 100.0 * agree.get<double>())) + " | " + pct(m["leak_rate"]) + " | " +
         pct(m["self_hit_plain"]) + " | " + (r["contract_held"].get<bool>() ? "held" : "**broken**") + " |\n";
  }
  return s;
}

std::string distribution_table(const json& report, const json& g) {
  std::string s = "| variant | distribution | cases | false miss | false hit | ulp p50 / p99 / max | Embree agree |\n"
                  "|---|---|---:|---:|---:|---:|---:|\n";
  for (const json& r : report["variants"]) {
    if (r["group"] != g["name"] || r["isa"] != g["isa"]) continue;
    for (const json& d : r["dists"]) {
      const bool t = d["ulp_samples"].get<std::uint64_t>() > 0;
      s += "| " + code(r["kernel"]) + " | " + d["dist"].get<std::string>() + " | " + std::to_string(d["rays"].get<std::uint64_t>()) +
           " | " + pct(d["false_miss_rate"]) + " | " + pct(d["false_hit_rate"]) + " | " +
           (t ? ulps(d["ulp_p50"]) + " / " + ulps(d["ulp_p99"]) + " / " + ulps(d["ulp_max"]) : std::string("–")) + " | " +
           (d["embree_agreement"].is_null() ? "–" : fmt("%.2f%%", 100.0 * d["embree_agreement"].get<double>())) + " |\n";
    }
  }
  return s;
}

std::string recommendation_table(const json& g) {
  std::string s = "| need | use | costs × the fastest | measured |\n|---|---|---:|---:|\n";
  for (const json& r : g["recommendations"]) {
    std::string measured = "–";
    for (const Measure& m : measures())
      if (!r["measure"].is_null() && r["measure"] == m.key) measured = value_of(m, r["value"]);
    s += "| " + r["need"].get<std::string>() + " | " + (r["kernel"].is_null() ? "none of the variants measured here" : code(r["kernel"])) +
         " | " + cost(r["cost"]) + " | " + (r["value"].is_null() ? "–" : measured) + " |\n";
  }
  return s;
}

std::string frontier_table(const json& g) {
  std::string s = "| error measure | frontier (cost × the fastest: value) |\n|---|---|\n";
  for (const Measure& m : measures()) {
    const json& f = g["frontier"][m.key];
    if (f.empty()) continue;
    std::string cells;
    for (const json& p : f)
      cells += (cells.empty() ? "" : " → ") + code(p["kernel"]) + " " + cost(p["cost"]) + ": " + value_of(m, p["value"]);
    s += "| " + std::string(m.label) + " | " + cells + " |\n";
  }
  return s;
}

/// Exponents (10^e) where a kernel's hit decisions break on an axis: false misses or false hits
/// above kBreakRate of the row's cases.
constexpr double kBreakRate = 1e-3;
std::string breaks(const json& g, const std::string& kernel, const std::string& axis) {
  std::string out;
  for (const json& r : g["extremes"]) {
    if (r["kernel"] != kernel || r["axis"] != axis) continue;
    if (r["false_miss_rate"].get<double>() > kBreakRate || r["false_hit_rate"].get<double>() > kBreakRate)
      out += (out.empty() ? "" : ", ") + std::to_string(r["exponent"].get<int>());
  }
  return out.empty() ? "none" : out;
}

std::string extremes_table(const json& g, const std::string& axis) {
  std::vector<std::string> kernels;
  std::vector<int> exps;
  for (const json& r : g["extremes"]) {
    if (r["axis"] != axis) continue;
    const std::string k = r["kernel"];
    if (std::find(kernels.begin(), kernels.end(), k) == kernels.end()) kernels.push_back(k);
    const int e = r["exponent"];
    if (std::find(exps.begin(), exps.end(), e) == exps.end()) exps.push_back(e);
  }
  if (kernels.empty()) return "";
  std::string s = "| 10^e |";
  for (const auto& k : kernels) s += " `" + k + "` p99 ulp / f. miss / f. hit |";
  s += "\n|---:|";
  for (std::size_t i = 0; i < kernels.size(); ++i) s += "---:|";
  s += "\n";
  for (int e : exps) {
    s += "| " + std::to_string(e) + " |";
    for (const auto& k : kernels)
      for (const json& r : g["extremes"])
        if (r["axis"] == axis && r["kernel"] == k && r["exponent"] == e) {
          // Appended piece by piece: GCC 12 warns (-Wrestrict, a known false positive) on
          // "literal" + std::string temporaries here.
          s += ' ';
          s += r["ulp_samples"].get<std::uint64_t>() > 0 ? ulps(r["ulp_p99"]) : std::string("–");
          s += " / ";
          s += pct(r["false_miss_rate"]);
          s += " / ";
          s += pct(r["false_hit_rate"]);
          s += " |";
        }
    s += "\n";
  }
  s += "\nHit decisions break (false misses or false hits in more than 0.1% of the cases) at 10^e for e in: ";
  for (std::size_t i = 0; i < kernels.size(); ++i) s += (i ? "; " : "") + std::string("`") + kernels[i] + "` " + breaks(g, kernels[i], axis);
  return s + ".\n";
}

}  // namespace

std::vector<std::string> plot_names(const json& report) {
  std::vector<std::string> out;
  for (const json& g : report["groups"]) {
    bool costs = false;
    for (const json& p : g["points"]) costs = costs || !p["cost"].is_null();
    if (costs) out.push_back("frontier-" + g["name"].get<std::string>());
    if (!g["extremes"].empty()) out.push_back("extremes-" + g["name"].get<std::string>());
  }
  return out;
}

std::string markdown(const json& report) {
  const json& mc = report["machine"];
  std::string s = "# isect speed–accuracy report\n\n";
  s += "Command: `" + report["command"].get<std::string>() + "`  \n";
  s += "Machine: " + mc["cpu"].get<std::string>() + ", " + std::to_string(mc["cores"].get<unsigned>()) +
       " hardware threads, best ISA " + mc["best_isa"].get<std::string>();
  if (mc.contains("load_average") && mc["load_average"].get<double>() >= 0)
    s += ", load average " + fmt("%.1f", mc["load_average"].get<double>()) + " when the run started";
  s += "  \n";
  if (report.contains("elapsed_s")) s += "Run time: " + fmt("%.0f", report["elapsed_s"].get<double>()) + " s  \n";
  s += "Seed " + std::to_string(report["seed"].get<std::uint64_t>()) + "; ISAs:";
  for (const json& i : report["isas"]) s += " " + i.get<std::string>();
  const json& z = report["sizes"];
  s += "; " + std::to_string(z["agreement_cases_per_variant_and_distribution"].get<std::uint64_t>()) +
       " agreement cases per variant and distribution, " + std::to_string(z["leak_rays_per_mesh"].get<std::uint64_t>()) +
       " leak rays and " + std::to_string(z["reintersect_incoming_rays_per_mesh"].get<std::uint64_t>()) +
       " reintersection rays per mesh and shape case, " + std::to_string(z["sweep_cases_per_row"].get<std::uint64_t>()) +
       " cases per extremes row.  \n";
  s += "Meshes: " + report["meshes"].get<std::string>() + ".\n";
  if (!report["parts"].contains("bench"))
    s += "\nThroughput was not measured in this run (no cost axis: frontiers and \"× the fastest\" are empty).\n";
  else if (report.value("quick", false))
    s += "\nA `--quick` report: one short repetition per timing, and the DRAM batch at the widest ISA only, without "
         "the Embree column (its DRAM \"× Embree\" cells are empty).\n";

  s += "\n## How to read this\n\n"
       "Throughput is the closest-hit query (t and id) on an L1-sized batch (2048 rays) and a DRAM-sized one "
       "(4 Mi rays), median rays/s, with the same-run ratios to the plain compiler-vectorized loop of the family and "
       "to Embree (`isect bench`, docs/performance.md; shapes without a plain loop have no plain ratio). Accuracy is "
       "the agreement campaign (`isect fuzz`) against the "
       "exact reference: false-miss and false-hit rates per case, t error in ulps where both hit; the variant tables "
       "give the worst distribution, the distribution tables each one. Leaks are misses of rays from inside closed "
       "meshes (`isect leaks`); self-hits are continued rays (reflected and transmitted, origin at the hit point "
       "rounded to float, tnear 0) that hit the face they leave, or on spheres (`campaign::run_sphere_reintersect`) "
       "leave outwards and hit the sphere again, or inwards and hit it nearer than half the chord; on disks and planes "
       "any hit of a continued ray, on capped cylinders and cones, on ellipsoids and on general quadrics (an ellipsoid "
       "written as one) as on spheres with the exact exit root for the chord (`campaign::run_shape_reintersect`). Cost is the fastest variant's L1 rays/s at the widest "
       "ISA over this variant's: 1× is the fastest of its group. A variant is on the frontier of an error measure when "
       "every cheaper variant has a larger error. Groups are the primitive types: a box kernel and an OBB kernel do not "
       "answer the same question, so they are not ranked against each other.\n";

  for (const json& g : report["groups"]) {
    const std::string name = g["name"];
    s += "\n## " + title(g) + "\n\n### Recommendations (" + g["isa"].get<std::string>() + ")\n\n" + recommendation_table(g);
    s += "\n### Pareto frontier (cost versus each error measure, " + g["isa"].get<std::string>() + ")\n\n" + frontier_table(g);
    for (const std::string& p : plot_names(report))
      if (p == "frontier-" + name) s += "\n![cost versus error, " + name + "](plots/" + p + ".png)\n";
    s += "\n### Every variant × ISA\n\n" + throughput_table(report, g);
    s += "\n### Accuracy per distribution (" + g["isa"].get<std::string>() + ")\n\n" + distribution_table(report, g);
  }
  s += "\n## Extremes\n\nError versus the origin's distance (primitive sizes from the aim point) and versus the scale "
       "of the whole configuration, at ISA " +
       report["parts"]["sweeps"]["isa"].get<std::string>() +
       " (campaign/extremes.h; the sphere rows are the sweep of docs/quadric.md, whose distance is counted in radii "
       "from the surface).\n";
  for (const json& g : report["groups"]) {
    if (g["extremes"].empty()) continue;
    s += "\n### " + title(g) + "\n\n#### Error versus distance\n\n" + extremes_table(g, "distance") +
         "\n#### Error versus scale\n\n" + extremes_table(g, "scale");
    s += "\n![error versus distance and scale, " + g["name"].get<std::string>() + "](plots/extremes-" +
         g["name"].get<std::string>() + ".png)\n";
  }
  return s;
}

std::string summary_text(const json& report) {
  std::string s;
  for (const json& g : report["groups"]) {
    s += "== " + title(g) + ", " + g["isa"].get<std::string>() + " ==\n";
    char line[256];
    for (const json& r : g["recommendations"]) {
      std::snprintf(line, sizeof line, "  need %-52s -> %-24s %s\n", r["need"].get<std::string>().c_str(),
                    r["kernel"].is_null() ? "(none)" : r["kernel"].get<std::string>().c_str(),
                    r["cost"].is_null() ? "" : ("costs " + cost(r["cost"]) + " the fastest").c_str());
      s += line;
    }
    for (const Measure& m : measures()) {
      const json& f = g["frontier"][m.key];
      if (f.empty()) continue;
      std::string cells;
      for (const json& p : f) cells += (cells.empty() ? "" : ", ") + p["kernel"].get<std::string>() + " " + cost(p["cost"]) + " " + value_of(m, p["value"]);
      s += "  frontier " + std::string(m.key) + ": " + cells + "\n";
    }
  }
  return s;
}

}  // namespace isect::report
