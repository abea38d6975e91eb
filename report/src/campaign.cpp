// The report's campaign: runs the parts (see isect/report/report.h) and stores them.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>
#include <stdexcept>

#include "isect/campaign/checkpoint.h"
#include "isect/campaign/extremes.h"
#include "isect/campaign/fuzz.h"
#include "isect/campaign/leaks.h"
#include "isect/campaign/reintersect.h"
#include "isect/campaign/sphere_sweep.h"
#include "isect/perf/bench.h"
#include "isect/perf/workload.h"
#include "isect/raygen_sphere.h"
#include "isect/report/report.h"

#include <tbb/global_control.h>

namespace isect::report {
namespace {

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) {
      const auto p = line.find(':');
      if (p != std::string::npos) return line.substr(line.find_first_not_of(' ', p + 1));
    }
  return "unknown CPU";
}

/// FNV-1a of the text, as 16 hex digits: names the selection (kernels, ISAs) in unit file names, so
/// a resumed report never reuses a unit computed for another selection.
std::string fingerprint(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : text) h = (h ^ c) * 0x100000001b3ull;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

/// The 1-minute load average when the campaign starts (timings on a busy machine are slower and noisier).
double load_average() {
  std::ifstream in("/proc/loadavg");
  double x = -1.0;
  in >> x;
  return in ? x : -1.0;
}

std::vector<const Variant*> kernels_of(const ReportOptions& o, bool (*keep)(const Variant&)) {
  std::vector<const Variant*> out;
  if (o.kernels.empty()) {
    for (const Variant& v : variants())
      if (keep(v)) out.push_back(&v);
  } else {
    for (const Variant* v : o.kernels)
      if (keep(*v)) out.push_back(v);
  }
  return out;
}

bool is_mesh(const Variant& v) { return v.primitive == PrimitiveType::kTriangle || v.primitive == PrimitiveType::kQuad; }
bool is_triangle(const Variant& v) { return v.primitive == PrimitiveType::kTriangle; }
bool is_sphere(const Variant& v) { return v.primitive == PrimitiveType::kSphere; }
bool is_reshape(const Variant& v) {  // the shapes of campaign::run_shape_reintersect
  return v.primitive == PrimitiveType::kDisk || v.primitive == PrimitiveType::kPlane ||
         v.primitive == PrimitiveType::kCylinder || v.primitive == PrimitiveType::kCone ||
         v.primitive == PrimitiveType::kEllipsoid || v.primitive == PrimitiveType::kQuadric;
}
bool is_swept(const Variant& v) {
  return is_mesh(v) || v.primitive == PrimitiveType::kBox || v.primitive == PrimitiveType::kObb ||
         v.primitive == PrimitiveType::kDisk || v.primitive == PrimitiveType::kPlane ||
         v.primitive == PrimitiveType::kCylinder || v.primitive == PrimitiveType::kEllipsoid ||
         v.primitive == PrimitiveType::kCone ||
         v.primitive == PrimitiveType::kQuadric;
}
bool is_benched(const Variant& v) { return perf::has_workload(v.primitive); }

// A part computed directly, or through the checkpoint directory when there is one.
nlohmann::json unit(const std::optional<std::string>& dir, const std::string& name,
                    const std::function<nlohmann::json()>& compute) {
  return dir ? campaign::cached_unit(*dir, name, compute) : compute();
}

}  // namespace

nlohmann::json run_campaign(const ReportOptions& o, const std::optional<std::string>& dir) {
  std::unique_ptr<tbb::global_control> limit;
  if (o.threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                  static_cast<std::size_t>(o.threads));
  std::vector<Isa> isas = o.isas;
  if (isas.empty())
    for (Isa isa : kAllIsas)
      if (isa_supported(isa)) isas.push_back(isa);
  Isa widest = isas.front();
  for (Isa isa : isas) widest = static_cast<int>(isa) > static_cast<int>(widest) ? isa : widest;
  auto progress = [&](int stage, const char* name) {
    return [&o, stage, name](std::uint64_t done, std::uint64_t total) {
      if (o.progress) o.progress(stage, name, done, total);
    };
  };
  if (o.mesh_dir)  // a named mesh that is not there is an error before anything runs
    for (const std::string& n : o.mesh_names)
      if (!std::filesystem::is_regular_file(std::filesystem::path(*o.mesh_dir) / (n + ".off")))
        throw std::invalid_argument("--meshes: no mesh '" + n + ".off' in " + *o.mesh_dir);
  // The sizes of the other parts follow the agreement campaign's.
  const std::uint64_t leak_rays = std::max<std::uint64_t>(64, o.rays / 2);
  const std::uint64_t reint_rays = std::clamp<std::uint64_t>(o.rays / 4, 256, 8192);
  const std::uint64_t sweep_rays = std::max<std::uint64_t>(64, o.rays / 16);
  std::string selection;
  for (const Variant* v : o.kernels) selection += std::string(v->name) + ",";
  selection += "/";
  for (Isa isa : isas) selection += std::string(isa_name(isa)) + ",";
  const std::string tag = "-seed" + std::to_string(o.seed) + "-rays" + std::to_string(o.rays) + "-" + fingerprint(selection);

  nlohmann::json header = {{"format", "isect-report-1"},
                           {"command", o.command},
                           {"seed", o.seed},
                           {"rays", o.rays},
                           {"quick", o.quick},
                           {"machine",
                            {{"cpu", cpu_model()},
                             {"cores", std::thread::hardware_concurrency()},
                             {"best_isa", std::string(isa_name(best_isa()))},
                             {"load_average", load_average()}}},
                           {"isas", nlohmann::json::array()},
                           {"sizes",
                            {{"agreement_cases_per_variant_and_distribution", o.rays},
                             {"leak_rays_per_mesh", leak_rays},
                             {"reintersect_incoming_rays_per_mesh", reint_rays},
                             {"sweep_cases_per_row", sweep_rays}}}};
  for (Isa isa : isas) header["isas"].push_back(std::string(isa_name(isa)));
  nlohmann::json parts;

  // 1. Agreement against the exact reference and Embree, every distribution.
  {
    campaign::FuzzOptions f;
    f.kernels = o.kernels;
    f.isas = isas;
    f.rays = o.rays;
    f.seed = o.seed;
    f.threads = o.threads;
    f.progress = progress(1, "agreement");
    const campaign::FuzzReport r = dir ? campaign::run_fuzz_checkpointed(f, *dir) : campaign::run_fuzz(f);
    parts["fuzz"] = campaign::to_json(r);
  }

  // 2. Leaks on closed meshes (generated, and the CGAL demo meshes when cached).
  std::vector<campaign::LeakMesh> meshes = campaign::generated_leak_meshes();
  std::vector<std::string> skipped;
  std::string names;  // the chosen demo meshes, in words and in the checkpoint tag
  for (const std::string& n : o.mesh_names) names += (names.empty() ? "" : ", ") + n;
  if (o.mesh_dir)
    for (auto& m : campaign::real_leak_meshes(*o.mesh_dir, skipped, o.mesh_names)) meshes.push_back(std::move(m));
  header["meshes"] = !o.mesh_dir ? std::string("generated only (no cached CGAL demo meshes; scripts/fetch-meshes.sh)")
                     : o.mesh_names.empty() ? "generated and the closed CGAL demo meshes of " + *o.mesh_dir
                                            : "generated and the CGAL demo mesh(es) " + names + " of " + *o.mesh_dir;
  header["meshes_skipped"] = skipped;
  header["mesh_names"] = nlohmann::json::array();
  for (const auto& m : meshes) header["mesh_names"].push_back(m.name);
  const std::string mesh_tag =
      tag + (!o.mesh_dir ? "-generated" : o.mesh_names.empty() ? "-real" : "-real-" + fingerprint(names));
  const auto mesh_kernels = kernels_of(o, is_mesh);
  if (!mesh_kernels.empty())
    parts["leaks"] = unit(dir, "leaks" + mesh_tag + ".json", [&] {
      campaign::LeakOptions l;
      l.kernels = mesh_kernels;
      l.isas = isas;
      l.rays = leak_rays;
      l.seed = o.seed;
      l.threads = o.threads;
      l.progress = progress(2, "leaks");
      return campaign::to_json(campaign::run_leaks(meshes, l));
    });

  // 3. Self-hits after reintersection: triangle meshes, spheres, the other shapes (one part).
  const auto tri_kernels = kernels_of(o, is_triangle);
  const auto sphere_kernels = kernels_of(o, is_sphere);
  const auto shape_kernels = kernels_of(o, is_reshape);
  if (!tri_kernels.empty() || !sphere_kernels.empty() || !shape_kernels.empty())
    parts["reintersect"] = unit(dir, "self-hits" + mesh_tag + ".json", [&] {
      campaign::ReintersectOptions r;
      r.isas = isas;
      r.rays = reint_rays;
      r.seed = o.seed;
      std::vector<campaign::ReintersectCell> cells;
      auto add = [&](const std::vector<const Variant*>& kernels, auto run) {
        if (kernels.empty()) return;
        r.kernels = kernels;
        const std::vector<campaign::ReintersectCell> part = run(r);
        cells.insert(cells.end(), part.begin(), part.end());
      };
      if (o.progress) o.progress(3, "self-hits", 0, 3);
      add(tri_kernels, [&](const campaign::ReintersectOptions& x) { return campaign::run_reintersect(meshes, x); });
      if (o.progress) o.progress(3, "self-hits", 1, 3);
      add(sphere_kernels, campaign::run_sphere_reintersect);
      if (o.progress) o.progress(3, "self-hits", 2, 3);
      add(shape_kernels, campaign::run_shape_reintersect);
      r.kernels.clear();
      return campaign::reintersect_to_json(cells, r);
    });

  // 4. Extremes: error versus distance and scale at the widest ISA.
  parts["sweeps"] = unit(dir, "sweeps" + tag + "-" + std::string(isa_name(widest)) + ".json", [&] {
    campaign::SweepOptions s;
    s.rays = sweep_rays;
    s.seed = o.seed;
    s.isa = widest;
    std::vector<campaign::SweepRow> sweep_rows;
    if (o.progress) o.progress(4, "extremes", 0, 2);
    s.kernels = kernels_of(o, is_swept);
    if (!s.kernels.empty())
      for (const campaign::SweepRow& r : campaign::extremes_sweep(s)) sweep_rows.push_back(r);
    if (o.progress) o.progress(4, "extremes", 1, 2);
    s.kernels = kernels_of(o, is_sphere);
    if (!s.kernels.empty())
      for (const campaign::SweepRow& r : campaign::sphere_sweep(s)) sweep_rows.push_back(r);
    nlohmann::json j = campaign::sweep_to_json(sweep_rows, s);
    j["format"] = "isect-sweeps-1";
    return j;
  });

  // 5. Throughput (not deterministic: cached like the rest, so a resumed report keeps its timings).
  const auto bench_kernels = kernels_of(o, is_benched);
  const int reps = o.quick ? 1 : 3;
  const double min_time = o.quick ? 0.005 : 0.04;
  if (o.bench && !bench_kernels.empty())
    parts["bench"] = unit(dir, "bench" + tag + (o.quick ? "-quick" : "") + ".json", [&] {
      if (o.progress) o.progress(5, "throughput", 0, 1);
      perf::BenchOptions b;
      for (const Variant* v : bench_kernels) b.variants.emplace_back(v->name);
      b.isas = isas;
      b.repetitions = reps;
      b.min_time = min_time;
      b.seed = o.seed;
      // An L1-sized batch, then one past kDramBatchBytes (4 Mi rays, 160 MiB of ray input); --quick
      // times the DRAM batch at the widest ISA only and without the Embree column (Embree on 4 Mi
      // rays for every shape would be most of a quick report's time).
      b.batches = {2048};
      nlohmann::json j = perf::to_json(perf::run_bench(b));
      if (o.progress) o.progress(5, "throughput", 1, 3);
      b.batches = {std::size_t{1} << 22};
      if (o.quick) {
        b.isas = {widest};
        b.embree = false;
      }
      const nlohmann::json dram = perf::to_json(perf::run_bench(b));
      for (const auto& r : dram["rows"]) j["rows"].push_back(r);
      for (const auto& r : dram["bandwidth"]) j["bandwidth"].push_back(r);
      j["options"]["batches"] = {2048, std::size_t{1} << 22};
      j["options"]["dram_isas"] = dram["options"]["isas"];
      return j;
    });
  if (o.progress) o.progress(kStages, "done", 1, 1);

  nlohmann::json report = header;
  report["parts"] = parts;
  const nlohmann::json d = derive(parts, header);
  for (auto it = d.begin(); it != d.end(); ++it) report[it.key()] = it.value();
  return report;
}

}  // namespace isect::report
