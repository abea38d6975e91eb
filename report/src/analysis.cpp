// Pareto frontiers and recommendations (see isect/report/analysis.h).
#include <algorithm>
#include <functional>
#include <limits>
#include <optional>
#include <string>

#include "isect/report/analysis.h"

namespace isect::report {
namespace {

using nlohmann::json;

bool has(const json& p, const char* key) { return !p["measures"][key].is_null(); }
double value(const json& p, const char* key) { return p["measures"][key].get<double>(); }

/// Indices of the points in increasing cost; points without a cost keep their order after those with one.
std::vector<std::size_t> by_cost(const json& points) {
  std::vector<std::size_t> idx(points.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) {
    const bool ca = !points[a]["cost"].is_null(), cb = !points[b]["cost"].is_null();
    if (ca != cb) return ca;
    return ca && points[a]["cost"].get<double>() < points[b]["cost"].get<double>();
  });
  return idx;
}

}  // namespace

json pareto(const json& points, const char* key) {
  std::vector<std::size_t> idx;
  for (std::size_t i : by_cost(points))
    if (!points[i]["cost"].is_null() && has(points[i], key)) idx.push_back(i);
  // Equal costs: the smaller error first, so it alone can be on the frontier.
  std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) {
    const double ca = points[a]["cost"], cb = points[b]["cost"];
    return ca != cb ? ca < cb : value(points[a], key) < value(points[b], key);
  });
  json out = json::array();
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i : idx) {
    const double v = value(points[i], key);
    if (!(v < best)) continue;
    best = v;
    out.push_back({{"kernel", points[i]["kernel"]}, {"cost", points[i]["cost"]}, {"value", v}});
  }
  return out;
}

json recommend(const json& points) {
  struct Need {
    const char* text;
    const char* key;
    double at_most;  ///< meets the need when the measure is ≤ this; < 0: the smallest value wins
  };
  static const Need kNeeds[] = {
      {"the highest throughput", nullptr, 0.0},
      {"no false misses on any distribution", "false_miss_rate", 0.0},
      {"no false hits on any distribution", "false_hit_rate", 0.0},
      {"t within 1 ulp for 99% of hits on every distribution", "ulp_p99", 1.0},
      {"the smallest worst-case t error", "ulp_max", -1.0},
      {"the fewest hit/miss disagreements with Embree", "embree_disagreement", -1.0},
      {"no leaks from inside closed meshes", "leak_rate", 0.0},
      {"no self-hits without an origin offset", "self_hit_plain", 0.0},
      {"no false misses at extreme distance or scale", "extremes_false_miss_rate", 0.0},
  };
  json out = json::array();
  const std::vector<std::size_t> order = by_cost(points);
  for (const Need& n : kNeeds) {
    if (n.key != nullptr) {
      bool any = false;
      for (const json& p : points) any = any || has(p, n.key);
      if (!any) continue;  // not measured for this group (leaks for boxes, …)
    }
    std::optional<std::size_t> pick;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i : order) {
      const json& p = points[i];
      if (n.key == nullptr) {
        if (!p["cost"].is_null()) pick = i;
        if (pick) break;
        continue;
      }
      if (!has(p, n.key)) continue;
      const double v = value(p, n.key);
      if (n.at_most >= 0 ? v <= n.at_most : v < best) {
        best = v;
        pick = i;
        if (n.at_most >= 0) break;
      }
    }
    json r = {{"need", n.text}, {"measure", n.key ? json(n.key) : json(nullptr)}, {"kernel", nullptr}, {"cost", nullptr},
              {"value", nullptr}};
    if (pick) {
      r["kernel"] = points[*pick]["kernel"];
      r["cost"] = points[*pick]["cost"];
      if (n.key) r["value"] = points[*pick]["measures"][n.key];
    }
    if (n.key == nullptr && !pick) continue;  // no timings: no "fastest" row
    out.push_back(r);
  }
  return out;
}

}  // namespace isect::report
