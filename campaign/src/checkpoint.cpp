// Checkpointed campaigns (see isect/campaign/checkpoint.h).
#include "isect/campaign/checkpoint.h"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <tuple>

namespace isect::campaign {
namespace {

namespace fs = std::filesystem;

void write_atomically(const fs::path& path, const std::string& content) {
  const fs::path tmp = path.string() + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << content;
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw std::runtime_error(path.string() + ": cannot write");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error(path.string() + ": cannot write (" + ec.message() + ")");
  }
}

/// The parsed file, or nullopt when it does not exist.
std::optional<nlohmann::json> read_json(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream s;
  s << in.rdbuf();
  try {
    return nlohmann::json::parse(s.str());
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(path.string() + ": not a checkpoint file (" + e.what() + ")");
  }
}

void make_dir(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) throw std::runtime_error(dir + ": cannot create the checkpoint directory");
}

}  // namespace

std::string fuzz_unit_file(const Variant& v, gen::Dist d, int shard, int shards) {
  return "fuzz-" + std::string(v.name) + "-" + std::string(gen::dist_name(d)) + "-" + std::to_string(shard) + "of" +
         std::to_string(shards) + ".json";
}

FuzzReport run_fuzz_checkpointed(const FuzzOptions& options, const std::string& dir) {
  std::vector<const Variant*> kernels = options.kernels;
  if (kernels.empty())
    for (const Variant& v : variants()) kernels.push_back(&v);
  std::vector<gen::Dist> dists = options.dists;
  if (dists.empty()) dists.assign(gen::kAllDists.begin(), gen::kAllDists.end());
  std::vector<Isa> isas = options.isas;
  if (isas.empty())
    for (Isa isa : kAllIsas)
      if (isa_supported(isa)) isas.push_back(isa);
  if (options.shards < 1 || options.shard < 0 || options.shard >= options.shards)
    throw std::invalid_argument("bad shard " + std::to_string(options.shard) + "/" + std::to_string(options.shards));
  make_dir(dir);

  // Cases of one unit in this shard, for the progress of the whole campaign.
  std::uint64_t unit_cases = 0;
  {
    const std::uint64_t blocks = (options.rays + gen::kRaysPerPrimitive - 1) / gen::kRaysPerPrimitive;
    const std::uint64_t b0 = blocks * static_cast<std::uint64_t>(options.shard) / static_cast<std::uint64_t>(options.shards);
    const std::uint64_t b1 = blocks * static_cast<std::uint64_t>(options.shard + 1) / static_cast<std::uint64_t>(options.shards);
    unit_cases = std::min(options.rays, b1 * gen::kRaysPerPrimitive) - std::min(options.rays, b0 * gen::kRaysPerPrimitive);
    unit_cases *= isas.size();
  }
  const std::uint64_t total = unit_cases * kernels.size() * dists.size();
  std::uint64_t done = 0;

  std::vector<FuzzReport> parts;
  for (const Variant* v : kernels)
    for (gen::Dist d : dists) {
      const fs::path path = fs::path(dir) / fuzz_unit_file(*v, d, options.shard, options.shards);
      if (const auto j = read_json(path)) {
        FuzzReport r;
        try {
          r = report_from_json(*j);
        } catch (const std::exception& e) {
          throw std::invalid_argument(path.string() + ": " + e.what());
        }
        bool same = r.seed == options.seed && r.rays == options.rays && r.shard == options.shard &&
                    r.shards == options.shards && r.embree_robust == options.embree_robust && r.cells.size() == isas.size();
        for (const CellResult& c : r.cells) {
          same = same && c.kernel == v->name && c.dist == gen::dist_name(d);
          bool isa_known = false;
          for (Isa isa : isas) isa_known = isa_known || c.isa == isa_name(isa);
          same = same && isa_known;
        }
        if (!same)
          throw std::invalid_argument(path.string() + ": from a different campaign (seed, rays, shard, ISAs or Embree "
                                      "flags differ); remove the directory or use the same options");
        parts.push_back(std::move(r));
      } else {
        FuzzOptions one = options;
        one.kernels = {v};
        one.dists = {d};
        one.isas = isas;
        const std::uint64_t base = done;
        if (options.progress)
          one.progress = [&](std::uint64_t k, std::uint64_t) { options.progress(base + k, total); };
        parts.push_back(run_fuzz(one));
        write_atomically(path, to_json(parts.back()).dump(1) + "\n");
      }
      done += unit_cases;
      if (options.progress) options.progress(done, total);
    }
  return concatenate(parts);
}

FuzzReport concatenate(const std::vector<FuzzReport>& parts) {
  FuzzReport out;
  if (parts.empty()) return out;
  out.seed = parts[0].seed;
  out.rays = parts[0].rays;
  out.embree_robust = parts[0].embree_robust;
  out.shard = parts[0].shard;
  out.shards = parts[0].shards;
  for (const FuzzReport& p : parts) {
    if (p.seed != out.seed || p.rays != out.rays || p.embree_robust != out.embree_robust || p.shard != out.shard ||
        p.shards != out.shards)
      throw std::invalid_argument("concatenate: the parts come from different campaigns");
    out.cells.insert(out.cells.end(), p.cells.begin(), p.cells.end());
  }
  std::sort(out.cells.begin(), out.cells.end(), [](const CellResult& a, const CellResult& b) {
    return std::tie(a.kernel, a.isa, a.dist) < std::tie(b.kernel, b.isa, b.dist);
  });
  for (std::size_t i = 1; i < out.cells.size(); ++i)
    if (std::tie(out.cells[i].kernel, out.cells[i].isa, out.cells[i].dist) ==
        std::tie(out.cells[i - 1].kernel, out.cells[i - 1].isa, out.cells[i - 1].dist))
      throw std::invalid_argument("concatenate: cell " + out.cells[i].kernel + " " + out.cells[i].isa + " " +
                                  out.cells[i].dist + " appears twice");
  return out;
}

nlohmann::json cached_unit(const std::string& dir, const std::string& name,
                           const std::function<nlohmann::json()>& compute) {
  make_dir(dir);
  const fs::path path = fs::path(dir) / name;
  if (auto j = read_json(path)) return std::move(*j);
  nlohmann::json j = compute();
  write_atomically(path, j.dump(1) + "\n");
  return j;
}

}  // namespace isect::campaign
