// run_obligations (see obligations.h): the plain slab loop with box.slab's promises added one at a
// time, and box.slab itself, on the box workload.
#include "isect/perf/obligations.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "isect/perf/workload.h"

namespace isect::perf {

namespace {

[[noreturn]] void bad_option(const std::string& field, const std::string& what) {
  throw std::invalid_argument("bench option '" + field + "': " + what);
}

}  // namespace

std::string_view obligation_name(SlabObligation level) {
  switch (level) {
    case SlabObligation::kNone: return "plain";
    case SlabObligation::kInvalidMiss: return "invalid rays miss";
    case SlabObligation::kInvalidStatus: return "invalid status";
    case SlabObligation::kExit: return "t_exit";
    case SlabObligation::kZeroDirection: return "zero directions";
  }
  return "?";
}

ObligationResult run_obligations(const ObligationOptions& options) {
  if (!(options.min_time > 0.0) || !std::isfinite(options.min_time)) bad_option("min_time", "must be > 0 seconds");
  if (options.repetitions < 1) bad_option("repetitions", "must be >= 1");
  if (options.batches.empty()) bad_option("batches", "no batch size given");
  for (std::size_t b : options.batches)
    if (b == 0) bad_option("batches", "a batch of 0 rays");
  ObligationResult result;
  result.options = options;
  std::vector<Isa> isas;
  for (Isa isa : options.isas.empty() ? std::vector<Isa>(std::begin(kAllIsas), std::end(kAllIsas)) : options.isas)
    if (isa_supported(isa)) isas.push_back(isa);
  const Variant* slab = find_variant("box.slab");
  const Scene scene = unit_scene(PrimitiveType::kBox);
  const TraceRequest req{Query::kClosest, kFieldT};
  for (std::size_t n : options.batches) {
    const RayBatch rays = make_rays(n, options.seed, PrimitiveType::kBox);
    const std::size_t padded = rays.padded_size();
    const double per_call = static_cast<double>(n);
    // Each loop writes buffers of its own, so that a pair never shares its output lines.
    struct Out {
      AlignedVector<float> t, t_exit;
      AlignedVector<std::int32_t> status;
      explicit Out(std::size_t p) : t(p), t_exit(p), status(p) {}
    };
    Out base(padded), level_out(padded);
    auto run_level = [&](SlabObligation l, Out& o) {
      plain_slab_obliged_rays(rays, kUnitBox, l, o.t.data(), o.t_exit.data(), o.status.data());
    };
    const auto plain = [&] { run_level(SlabObligation::kNone, base); };
    for (SlabObligation l : kSlabObligations) {
      const PairedMeasurement p =
          measure_paired([&] { run_level(l, level_out); }, plain, options.min_time, options.repetitions);
      result.levels.push_back({n, l, p.a.scaled(per_call), p.ratio});
    }
    for (Isa isa : isas) {
      const TraceFn fn = slab->trace[static_cast<int>(isa)];
      if (fn == nullptr) continue;
      TraceResult out;
      fn(scene, rays, req, out);  // the warm-up that sizes `out`
      const auto kernel = [&] { fn(scene, rays, req, out); };
      const PairedMeasurement p = measure_paired(kernel, plain, options.min_time, options.repetitions);
      const PairedMeasurement same = measure_paired(
          kernel, [&] { run_level(SlabObligation::kZeroDirection, level_out); }, options.min_time, options.repetitions);
      result.kernels.push_back({n, isa, p.a.scaled(per_call), p.ratio, same.ratio});
    }
  }
  return result;
}

namespace {
nlohmann::json rate_json(const Rate& r) { return {{"median", r.median}, {"p10", r.p10}, {"p90", r.p90}}; }
}  // namespace

nlohmann::json obligations_json(const ObligationResult& r) {
  nlohmann::json j;
  j["schema"] = "isect.obligations/1";
  std::vector<std::string> isas;
  for (Isa isa : r.options.isas) isas.emplace_back(isa_name(isa));
  j["options"] = {{"isas", isas},
                  {"batches", r.options.batches},
                  {"min_time", r.options.min_time},
                  {"repetitions", r.options.repetitions},
                  {"seed", r.options.seed}};
  j["levels"] = nlohmann::json::array();
  for (const ObligationLevelRow& l : r.levels)
    j["levels"].push_back({{"rays", l.rays},
                           {"level", static_cast<int>(l.level)},
                           {"obligation", std::string(obligation_name(l.level))},
                           {"rays_per_s", rate_json(l.rate)},
                           {"ratio_plain", rate_json(l.ratio_plain)}});
  j["kernels"] = nlohmann::json::array();
  for (const ObligationKernelRow& k : r.kernels)
    j["kernels"].push_back({{"rays", k.rays},
                            {"variant", "box.slab"},
                            {"isa", std::string(isa_name(k.isa))},
                            {"query", "closest"},
                            {"fields", "t"},
                            {"rays_per_s", rate_json(k.rate)},
                            {"ratio_plain", rate_json(k.ratio_plain)},
                            {"ratio_same_contract", rate_json(k.ratio_same_contract)}});
  return j;
}

std::string format_obligations(const ObligationResult& r) {
  std::string s;
  char line[200];
  std::snprintf(line, sizeof line, "%9s  %-26s %11s %9s %9s\n", "rays", "plain loop + obligations", "Mr/s", "x plain",
                "x same");
  s += line;
  for (std::size_t n : r.options.batches) {
    for (const ObligationLevelRow& l : r.levels) {
      if (l.rays != n) continue;
      std::snprintf(line, sizeof line, "%9zu  %-26s %11.1f %9.2f %9s\n", n, std::string(obligation_name(l.level)).c_str(),
                    l.rate.median * 1e-6, l.ratio_plain.median, "-");
      s += line;
    }
    for (const ObligationKernelRow& k : r.kernels) {
      if (k.rays != n) continue;
      const std::string what = "box.slab " + std::string(isa_name(k.isa));
      std::snprintf(line, sizeof line, "%9zu  %-26s %11.1f %9.2f %9.2f\n", n, what.c_str(), k.rate.median * 1e-6,
                    k.ratio_plain.median, k.ratio_same_contract.median);
      s += line;
    }
  }
  return s;
}

}  // namespace isect::perf
