// run_roof (see roof.h): the compute-roof probes of every requested ISA, timed with perf::measure.
#include "isect/perf/roof.h"

#include <cmath>
#include <cstdio>
#include <iterator>
#include <stdexcept>

namespace isect::perf {

namespace {

[[noreturn]] void bad_option(const std::string& field, const std::string& what) {
  throw std::invalid_argument("roof option '" + field + "': " + what);
}

// Rounds of the probe loop per timed call: long enough that the loop's own overhead and
// the call are noise, short enough that min_time calibrates in many calls.
constexpr std::int64_t kIterationsPerCall = 4096;

using ProbeFn = double (*)(RoofOp, std::int64_t);
constexpr ProbeFn kProbes[] = {roof_probe<0>, roof_probe<1>, roof_probe<2>, roof_probe<3>};
static_assert(std::size(kProbes) == kAllIsas.size());

nlohmann::json rate_json(const Rate& r) { return {{"median", r.median}, {"p10", r.p10}, {"p90", r.p90}}; }

}  // namespace

std::string_view roof_op_name(RoofOp op) {
  switch (op) {
    case RoofOp::kFloatAdd: return "float add";
    case RoofOp::kFloatMul: return "float mul";
    case RoofOp::kFloatMulAdd: return "float mul+add";
    case RoofOp::kFloatFma: return "float fma";
    case RoofOp::kFloatDiv: return "float div";
    case RoofOp::kFloatSqrt: return "float sqrt";
    case RoofOp::kFloatSelect: return "float select";
    case RoofOp::kDoubleAdd: return "double add";
    case RoofOp::kDoubleMul: return "double mul";
    case RoofOp::kDoubleDiv: return "double div";
  }
  return "?";
}

RoofResult run_roof(const RoofOptions& options) {
  if (!(options.min_time > 0.0) || !std::isfinite(options.min_time)) bad_option("min_time", "must be > 0 seconds");
  if (options.repetitions < 1) bad_option("repetitions", "must be >= 1");
  std::vector<Isa> isas;
  if (options.isas.empty()) {
    for (Isa isa : kAllIsas)
      if (isa_supported(isa)) isas.push_back(isa);
  } else {
    for (Isa isa : options.isas) {
      if (!isa_supported(isa)) bad_option("isas", std::string(isa_name(isa)) + " is not supported on this CPU");
      bool seen = false;
      for (Isa s : isas) seen = seen || s == isa;
      if (!seen) isas.push_back(isa);
    }
  }
  RoofResult result;
  result.options = options;
  result.options.isas = isas;
  volatile double sink = 0.0;  // every call's value is kept, so no call is dropped
  for (Isa isa : isas) {
    const ProbeFn probe = kProbes[static_cast<int>(isa)];
    const int width = width_of(isa);
    for (RoofOp op : kAllRoofOps) {
      const Measurement m = measure([&] { sink = sink + probe(op, kIterationsPerCall); }, options.min_time,
                                    options.repetitions);
      RoofRow row;
      row.isa = isa;
      row.width = width;
      row.op = op;
      const double ops_per_call = static_cast<double>(kIterationsPerCall) * roof_ops_per_round(op, width);
      row.ops_per_s = m.scaled(ops_per_call);
      row.lane_ops_per_s = m.scaled(ops_per_call * width);
      result.rows.push_back(row);
    }
  }
  return result;
}

nlohmann::json roof_json(const RoofResult& r) {
  nlohmann::json j;
  j["schema"] = "isect.roof/1";
  std::vector<std::string> isas;
  for (Isa isa : r.options.isas) isas.emplace_back(isa_name(isa));
  j["options"] = {{"isas", isas},
                  {"min_time", r.options.min_time},
                  {"repetitions", r.options.repetitions},
                  {"chains", kRoofChains},
                  {"iterations_per_call", kIterationsPerCall}};
  j["rows"] = nlohmann::json::array();
  for (const RoofRow& row : r.rows)
    j["rows"].push_back({{"isa", isa_name(row.isa)},
                         {"width", row.width},
                         {"operation", roof_op_name(row.op)},
                         {"ops_per_s", rate_json(row.ops_per_s)},
                         {"lane_ops_per_s", rate_json(row.lane_ops_per_s)}});
  return j;
}

std::string format_roof(const RoofResult& r) {
  std::string out =
      "compute roof: K-wide operations of the SIMD layer per second, " + std::to_string(kRoofChains) +
      " independent chains (median, p10-p90 over repetitions)\n";
  char line[160];
  std::snprintf(line, sizeof line, "%-7s %3s  %-13s %12s %12s %21s\n", "isa", "K", "operation", "G ops/s",
                "G lanes/s", "p10-p90 G ops/s");
  out += line;
  for (const RoofRow& row : r.rows) {
    std::snprintf(line, sizeof line, "%-7s %3d  %-13s %12.2f %12.2f %10.2f-%-10.2f\n",
                  std::string(isa_name(row.isa)).c_str(), row.width, std::string(roof_op_name(row.op)).c_str(),
                  row.ops_per_s.median * 1e-9, row.lane_ops_per_s.median * 1e-9, row.ops_per_s.p10 * 1e-9,
                  row.ops_per_s.p90 * 1e-9);
    out += line;
  }
  return out;
}

}  // namespace isect::perf
