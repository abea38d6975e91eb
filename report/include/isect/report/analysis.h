// isect/report/analysis.h — the error measures of the report and the two analyses over them: the
// Pareto frontier of cost against one measure, and the recommendation table.
#pragma once

#include <nlohmann/json.hpp>

#include <vector>

namespace isect::report {

struct Measure {
  const char* key;    ///< key in a variant row's "measures"
  const char* label;  ///< what it is, for tables and plots
  bool fraction;      ///< a rate in [0, 1] (shown as a percentage), else ulps
};

/// Every measure, in the order the report shows them.
const std::vector<Measure>& measures();

/// The points (kernel, cost, measures) not dominated in (cost, measure `key`): a point is on the
/// frontier when every cheaper point has a strictly larger error. Points without a cost or without
/// the measure are left out. [{kernel, cost, value}, …] in increasing cost.
nlohmann::json pareto(const nlohmann::json& points, const char* key);

/// "need X → use Y, costs Z× the fastest": for each need, the cheapest point that meets it (in
/// point order when there are no costs). [{need, kernel|null, cost|null, value|null}, …].
nlohmann::json recommend(const nlohmann::json& points);

}  // namespace isect::report
