// run_obligations (see obligations.h): a kernel's obliged plain loop, one promise at a time, and
// the kernel itself, on the kernel's workload.
#include "isect/perf/obligations.h"

#include <cmath>
#include <cstdio>
#include <functional>
#include <iterator>
#include <stdexcept>

#include "isect/perf/bench.h"
#include "isect/perf/embree_column.h"
#include "isect/perf/workload.h"

namespace isect::perf {

namespace {

[[noreturn]] void bad_option(const std::string& field, const std::string& what) {
  throw std::invalid_argument("bench option '" + field + "': " + what);
}

// Output arrays of one obliged loop (each loop writes its own, so a pair never shares lines).
struct LadderOut {
  AlignedVector<float> t, t_exit;
  AlignedVector<std::int32_t> id, sub, status;
  explicit LadderOut(std::size_t p) : t(p), t_exit(p), id(p), sub(p), status(p) {}
};

// One variant's ladder: its workload, the closest fields its kernel rows ask for, the level names,
// the loop of level l, and the kernels timed against it (the variant, and for sphere.naive also
// sphere.stable, whose target is set against the naive loop).
struct Ladder {
  PrimitiveType workload;
  Fields fields;
  std::vector<std::string> names;
  std::function<void(const RayBatch&, int, LadderOut&)> run;
  std::vector<std::string> kernels;
};

Ladder ladder_of(const std::string& variant) {
  if (variant == "box.slab") {
    Ladder l{PrimitiveType::kBox, kFieldT, {}, [](const RayBatch& rays, int level, LadderOut& o) {
               plain_slab_obliged_rays(rays, kUnitBox, kSlabObligations[level], o.t.data(), o.t_exit.data(),
                                       o.status.data());
             }, {variant}};
    for (SlabObligation s : kSlabObligations) l.names.emplace_back(obligation_name(s));
    return l;
  }
  if (variant == "triangle.moller") {
    Ladder l{PrimitiveType::kTriangle, kFieldT | kFieldId, {}, [](const RayBatch& rays, int level, LadderOut& o) {
               plain_moller_obliged_rays(rays, kUnitTriangle, kMollerObligations[level], o.t.data(), o.id.data(),
                                         o.sub.data(), o.status.data());
             }, {variant}};
    for (MollerObligation m : kMollerObligations) l.names.emplace_back(obligation_name(m));
    return l;
  }
  if (variant == "triangle.moller_double") {
    // Level 0 is the float textbook loop (the bar of `isect bench`), level 1 the same formula in
    // double, then triangle.moller's promises added to the double loop one at a time.
    Ladder l{PrimitiveType::kTriangle, kFieldT | kFieldId, {}, [](const RayBatch& rays, int level, LadderOut& o) {
               if (level == 0)
                 plain_moller_obliged_rays(rays, kUnitTriangle, MollerObligation::kNone, o.t.data(), o.id.data(),
                                           o.sub.data(), o.status.data());
               else
                 plain_moller_double_obliged_rays(rays, kUnitTriangle, kMollerObligations[level - 1], o.t.data(),
                                                  o.id.data(), o.sub.data(), o.status.data());
             }, {variant}};
    l.names = {"plain", "in double precision"};
    for (std::size_t m = 1; m < std::size(kMollerObligations); ++m)
      l.names.emplace_back(obligation_name(kMollerObligations[m]));
    return l;
  }
  if (variant == "sphere.naive") {
    Ladder l{PrimitiveType::kSphere, kFieldT | kFieldId, {}, [](const RayBatch& rays, int level, LadderOut& o) {
               plain_sphere_obliged_rays(rays, kUnitSphere, kSphereObligations[level], o.t.data(), o.id.data(),
                                         o.sub.data(), o.status.data());
             }, {variant, "sphere.stable"}};
    for (SphereObligation m : kSphereObligations) l.names.emplace_back(obligation_name(m));
    return l;
  }
  std::string known;
  for (const char* v : kObligationVariants) known += (known.empty() ? "" : ", ") + std::string(v);
  bad_option("variants", "'" + variant + "' has no obliged plain loop (" + known + ")");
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

std::string_view obligation_name(SphereObligation level) {
  switch (level) {
    case SphereObligation::kNone: return "plain";
    case SphereObligation::kInvalidMiss: return "invalid rays miss";
    case SphereObligation::kInvalidStatus: return "invalid status";
    case SphereObligation::kIdSub: return "id and sub";
    case SphereObligation::kFiniteCoefficients: return "finite coefficients";
  }
  return "?";
}

std::string_view obligation_name(MollerObligation level) {
  switch (level) {
    case MollerObligation::kNone: return "plain";
    case MollerObligation::kInvalidMiss: return "invalid rays miss";
    case MollerObligation::kInvalidStatus: return "invalid status";
    case MollerObligation::kId: return "id";
    case MollerObligation::kSubnormalDirections: return "subnormal directions";
  }
  return "?";
}

ObligationResult run_obligations(const ObligationOptions& options) {
  if (options.variants.empty()) bad_option("variants", "no variant given");
  if (!(options.min_time > 0.0) || !std::isfinite(options.min_time)) bad_option("min_time", "must be > 0 seconds");
  if (options.repetitions < 1) bad_option("repetitions", "must be >= 1");
  if (options.batches.empty()) bad_option("batches", "no batch size given");
  for (std::size_t b : options.batches)
    if (b == 0) bad_option("batches", "a batch of 0 rays");
  std::vector<Ladder> ladders;
  for (const std::string& v : options.variants) ladders.push_back(ladder_of(v));  // all checked before timing
  ObligationResult result;
  result.options = options;
  std::vector<Isa> isas;
  for (Isa isa : options.isas.empty() ? std::vector<Isa>(std::begin(kAllIsas), std::end(kAllIsas)) : options.isas)
    if (isa_supported(isa)) isas.push_back(isa);
  for (std::size_t k = 0; k < ladders.size(); ++k) {
    const Ladder& lad = ladders[k];
    const Scene scene = unit_scene(find_variant(options.variants[k])->primitive);
    const TraceRequest req{Query::kClosest, lad.fields};
    const int top = static_cast<int>(lad.names.size()) - 1;
    for (std::size_t n : options.batches) {
      const RayBatch rays = make_rays(n, options.seed, lad.workload);
      const double per_call = static_cast<double>(n);
      LadderOut base(rays.padded_size()), level_out(rays.padded_size());
      const auto plain = [&] { lad.run(rays, 0, base); };
      for (int l = 0; l <= top; ++l) {
        const PairedMeasurement p =
            measure_paired([&] { lad.run(rays, l, level_out); }, plain, options.min_time, options.repetitions);
        result.levels.push_back({options.variants[k], n, l, lad.names[l], p.a.scaled(per_call), p.ratio});
      }
      if (options.embree) {
        ObligationEmbreeRow e{options.variants[k], n, "", {}, {}};
        // The direct path, as `isect bench` times it; create() reports a failed scene in status().
        const EmbreeColumn col = EmbreeColumn::create(lad.workload);
        e.status = col.status();
        if (col.available()) {
          col.run(rays, Query::kClosest, lad.fields);  // warm-up: the column's buffers
          const PairedMeasurement p = measure_paired([&] { col.run(rays, Query::kClosest, lad.fields); }, plain,
                                                     options.min_time, options.repetitions);
          e.rate = p.a.scaled(per_call);
          e.ratio_plain = p.ratio;
        }
        result.embree.push_back(e);
      }
      for (const std::string& name : lad.kernels) {
        const Variant* variant = find_variant(name);
        for (Isa isa : isas) {
          const TraceFn fn = variant->trace[static_cast<int>(isa)];
          if (fn == nullptr) continue;
          TraceResult out;
          fn(scene, rays, req, out);  // the warm-up that sizes `out`
          const auto kernel = [&] { fn(scene, rays, req, out); };
          const PairedMeasurement p = measure_paired(kernel, plain, options.min_time, options.repetitions);
          const PairedMeasurement same =
              measure_paired(kernel, [&] { lad.run(rays, top, level_out); }, options.min_time, options.repetitions);
          result.kernels.push_back(
              {options.variants[k], name, fields_name(lad.fields), n, isa, p.a.scaled(per_call), p.ratio, same.ratio});
        }
      }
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
  j["options"] = {{"variants", r.options.variants},
                  {"isas", isas},
                  {"batches", r.options.batches},
                  {"min_time", r.options.min_time},
                  {"repetitions", r.options.repetitions},
                  {"seed", r.options.seed},
                  {"embree", r.options.embree}};
  j["levels"] = nlohmann::json::array();
  for (const ObligationLevelRow& l : r.levels)
    j["levels"].push_back({{"variant", l.variant},
                           {"rays", l.rays},
                           {"level", l.level},
                           {"obligation", l.obligation},
                           {"rays_per_s", rate_json(l.rate)},
                           {"ratio_plain", rate_json(l.ratio_plain)}});
  j["kernels"] = nlohmann::json::array();
  for (const ObligationKernelRow& k : r.kernels)
    j["kernels"].push_back({{"rays", k.rays},
                            {"ladder", k.ladder},
                            {"variant", k.variant},
                            {"isa", std::string(isa_name(k.isa))},
                            {"query", "closest"},
                            {"fields", k.fields},
                            {"rays_per_s", rate_json(k.rate)},
                            {"ratio_plain", rate_json(k.ratio_plain)},
                            {"ratio_same_contract", rate_json(k.ratio_same_contract)}});
  j["embree"] = nlohmann::json::array();
  for (const ObligationEmbreeRow& e : r.embree) {
    const bool measured = e.status == "measured";
    j["embree"].push_back({{"variant", e.variant},
                           {"rays", e.rays},
                           {"status", e.status},
                           {"rays_per_s", measured ? rate_json(e.rate) : nlohmann::json()},
                           {"ratio_plain", measured ? rate_json(e.ratio_plain) : nlohmann::json()}});
  }
  return j;
}

std::string format_obligations(const ObligationResult& r) {
  std::string s;
  char line[200];
  std::snprintf(line, sizeof line, "%9s  %-32s %11s %9s %9s\n", "rays", "plain loop + obligations", "Mr/s", "x plain",
                "x same");
  s += line;
  for (const std::string& v : r.options.variants)
    for (std::size_t n : r.options.batches) {
      for (const ObligationLevelRow& l : r.levels) {
        if (l.rays != n || l.variant != v) continue;
        const std::string what = (l.level == 0 ? v + ": " : "  + ") + l.obligation;
        std::snprintf(line, sizeof line, "%9zu  %-32s %11.1f %9.2f %9s\n", n, what.c_str(), l.rate.median * 1e-6,
                      l.ratio_plain.median, "-");
        s += line;
      }
      for (const ObligationEmbreeRow& e : r.embree) {
        if (e.rays != n || e.variant != v) continue;
        if (e.status == "measured")
          std::snprintf(line, sizeof line, "%9zu  %-32s %11.1f %9.2f %9s\n", n, "Embree rtcIntersect16",
                        e.rate.median * 1e-6, e.ratio_plain.median, "-");
        else
          std::snprintf(line, sizeof line, "%9zu  %-32s %11s %9s %9s  (%s)\n", n, "Embree rtcIntersect16", "-", "-", "-",
                        e.status.c_str());
        s += line;
      }
      for (const ObligationKernelRow& k : r.kernels) {
        if (k.rays != n || k.ladder != v) continue;
        const std::string what = k.variant + " " + std::string(isa_name(k.isa));
        std::snprintf(line, sizeof line, "%9zu  %-32s %11.1f %9.2f %9.2f\n", n, what.c_str(), k.rate.median * 1e-6,
                      k.ratio_plain.median, k.ratio_same_contract.median);
        s += line;
      }
    }
  return s;
}

}  // namespace isect::perf
