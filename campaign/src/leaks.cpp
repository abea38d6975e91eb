#include "isect/campaign/leaks.h"

#include <tbb/combinable.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>
#include <stdexcept>

#include "isect/io/describe.h"
#include "isect/io/mesh_io.h"
#include "isect/mesh_gen.h"
#include "isect/reference.h"

namespace isect::campaign {

namespace {

constexpr const char* kTargetNames[3] = {"face", "edge", "vertex"};
constexpr std::uint64_t kBlock = 1024;

// Cube centre ± half as 6·n² quads (v0, v1, v2, v3 around each square). Grid coordinates use the
// formula of gen::tessellated_cube, so the faces that meet at a cube edge read the same floats.
std::vector<Quad> quad_cube(glm::dvec3 c, double half, int n) {
  auto coord = [&](int axis, int i) { return static_cast<float>(c[axis] + half * (2.0 * i - n) / n); };
  std::vector<Quad> out;
  for (int axis = 0; axis < 3; ++axis) {
    const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      const int k = side == 0 ? 0 : n;
      auto p = [&](int i, int j) {
        glm::vec3 v;
        v[axis] = coord(axis, k);
        v[a1] = coord(a1, i);
        v[a2] = coord(a2, j);
        return v;
      };
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          Quad q{p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1)};
          if (side == 0) std::swap(q.v1, q.v3);  // wound outward on both sides
          out.push_back(q);
        }
    }
  }
  return out;
}

// The quads' halves as an indexed mesh (vertices merged by value) to aim leak rays at, including
// the diagonals.
Mesh halves_mesh(const std::vector<Quad>& quads) {
  Mesh m;
  auto index = [&](const glm::vec3& v) {
    for (std::size_t i = 0; i < m.vertices.size(); ++i)
      if (m.vertices[i] == v) return static_cast<std::int32_t>(i);
    m.vertices.push_back(v);
    return static_cast<std::int32_t>(m.vertices.size() - 1);
  };
  for (const Quad& q : quads)
    for (int h = 0; h < 2; ++h) {
      const Triangle t = quad_half(q, h);
      m.faces.push_back({index(t.v0), index(t.v1), index(t.v2)});
    }
  return m;
}

// Exact crossings of the ray from p along a skewed direction (axis rays from a centre tend to run
// through the diagonals of axis-aligned faces); −1 when a crossing is on an edge or vertex (parity
// undecided there).
int exact_crossings(const Mesh& m, glm::vec3 p, int axis, float min_t) {
  Ray r;
  r.org = p;
  r.dir = glm::vec3(0x1.3p-3f, -0x1.7p-4f, 0x1.1p-5f);
  r.dir[axis] = 1.0f;
  int n = 0;
  for (const auto& f : m.faces) {
    const Triangle t{m.vertices[static_cast<std::size_t>(f[0])], m.vertices[static_cast<std::size_t>(f[1])],
                     m.vertices[static_cast<std::size_t>(f[2])]};
    const ref::ExactTriHit h = ref::triangle(r, t);
    if (h.status != kHit) continue;
    if (h.on_edge || h.on_vertex || h.t < min_t) return -1;
    ++n;
  }
  return n;
}

// Inside by exact parity along three skewed directions, and at least `clearance` away from the
// surface along each of them (a point on or next to the surface makes rays that only graze it).
bool is_inside(const Mesh& m, glm::vec3 p, float clearance) {
  for (int axis = 0; axis < 3; ++axis) {
    const int n = exact_crossings(m, p, axis, clearance);
    if (n < 0 || n % 2 == 0) return false;
  }
  return true;
}

void keep_first(std::vector<std::pair<std::uint64_t, std::string>>& v) {
  std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  if (v.size() > 5) v.resize(5);
}

}  // namespace

std::vector<LeakMesh> generated_leak_meshes() {
  std::vector<LeakMesh> out;
  const glm::vec3 far(1e5f);
  const Mesh sphere = gen::uv_sphere(glm::vec3(0.0f), 1.0f, 24, 12);
  const Mesh cube = gen::tessellated_cube(glm::vec3(0.0f), 1.0f, 4);
  out.push_back({"sphere", sphere, {}, glm::vec3(0.0f)});
  out.push_back({"sphere@1e5", gen::transformed(sphere, far, 1.0f), {}, far});
  out.push_back({"cube", cube, {}, glm::vec3(0.0f)});
  out.push_back({"cube@1e5", gen::transformed(cube, far, 1.0f), {}, far});
  for (const auto& [name, c] : {std::pair<const char*, glm::dvec3>{"quad-cube", glm::dvec3(0.0)},
                                std::pair<const char*, glm::dvec3>{"quad-cube@1e5", glm::dvec3(1e5)}}) {
    LeakMesh m;
    m.name = name;
    m.quads = quad_cube(c, 1.0, 4);
    m.triangles = halves_mesh(m.quads);
    m.inside = glm::vec3(c);
    out.push_back(std::move(m));
  }
  return out;
}

std::vector<LeakMesh> real_leak_meshes(const std::string& dir, std::vector<std::string>& skipped,
                                       const std::vector<std::string>& names) {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".off" &&
        (names.empty() || std::find(names.begin(), names.end(), e.path().stem().string()) != names.end()))
      files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::vector<LeakMesh> out;
  for (const auto& f : files) {
    const std::string name = f.stem().string();
    Mesh m;
    try {
      m = io::load_off(f);
    } catch (const std::exception& e) {
      skipped.push_back(name + ": " + e.what());
      continue;
    }
    if (!gen::is_closed_manifold(m)) {
      skipped.push_back(name + ": not a closed manifold");
      continue;
    }
    glm::vec3 lo(kMaxFloat), hi(-kMaxFloat);
    glm::dvec3 mean(0.0);
    for (const glm::vec3& v : m.vertices) {
      lo = glm::min(lo, v);
      hi = glm::max(hi, v);
      mean += glm::dvec3(v);
    }
    mean /= static_cast<double>(m.vertices.size());
    // Candidates: the centre of the bounds, the vertex mean, and points along the bounds' diagonals.
    std::vector<glm::vec3> candidates = {0.5f * (lo + hi), glm::vec3(mean)};
    for (float s : {0.3f, 0.4f, 0.45f, 0.55f, 0.6f, 0.7f}) {
      candidates.push_back(lo + s * (hi - lo));
      candidates.push_back(glm::vec3(lo.x + s * (hi.x - lo.x), hi.y - s * (hi.y - lo.y), lo.z + s * (hi.z - lo.z)));
    }
    bool found = false;
    const float clearance = 1e-2f * glm::length(hi - lo);
    for (const glm::vec3& p : candidates)
      if (is_inside(m, p, clearance)) {
        out.push_back({name, m, {}, p});
        found = true;
        break;
      }
    if (!found) skipped.push_back(name + ": no inside point found by exact parity");
  }
  return out;
}

LeakReport run_leaks(const std::vector<LeakMesh>& meshes, const LeakOptions& o) {
  std::vector<const Variant*> kernels = o.kernels;
  if (kernels.empty())
    for (const Variant& v : variants())
      if (v.primitive == PrimitiveType::kTriangle || v.primitive == PrimitiveType::kQuad) kernels.push_back(&v);
  for (const Variant* v : kernels)
    if (v->primitive != PrimitiveType::kTriangle && v->primitive != PrimitiveType::kQuad)
      throw std::invalid_argument("leak campaigns need triangle or quad variants, not " + std::string(v->name));
  std::vector<Isa> isas = o.isas;
  if (isas.empty())
    for (Isa i : kAllIsas)
      if (isa_supported(i)) isas.push_back(i);
  for (Isa i : isas)
    if (!isa_supported(i)) throw std::invalid_argument("ISA " + std::string(isa_name(i)) + " is not supported on this CPU");
  std::unique_ptr<tbb::global_control> limit;
  if (o.threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, o.threads);

  struct Job {
    const LeakMesh* mesh;
    const Variant* variant;
    Scene scene;
  };
  std::vector<Job> jobs;
  for (const LeakMesh& m : meshes)
    for (const Variant* v : kernels) {
      const bool quad_mesh = !m.quads.empty();
      if (quad_mesh != (v->primitive == PrimitiveType::kQuad)) continue;
      Job j{&m, v, {}};
      if (quad_mesh)
        for (const Quad& q : m.quads) j.scene.add(q);
      else
        j.scene.add(m.triangles);
      jobs.push_back(std::move(j));
    }
  const std::uint64_t blocks = (o.rays + kBlock - 1) / kBlock;
  const std::uint64_t total = blocks * kBlock * jobs.size() * isas.size();
  std::atomic<std::uint64_t> done{0};
  std::mutex progress_mutex;

  LeakReport rep;
  rep.seed = o.seed;
  rep.rays = o.rays;
  for (const Job& job : jobs) {
    tbb::combinable<std::vector<LeakCell>> acc([&] { return std::vector<LeakCell>(isas.size()); });
    tbb::parallel_for(tbb::blocked_range<std::uint64_t>(0, blocks, 1), [&](const tbb::blocked_range<std::uint64_t>& r) {
      auto& cells = acc.local();
      for (std::uint64_t b = r.begin(); b != r.end(); ++b) {
        const std::uint64_t first = b * kBlock, last = std::min(first + kBlock, o.rays);
        const std::size_t n = static_cast<std::size_t>(last - first);
        RayBatch rays(n);
        std::vector<gen::LeakRay> lr(n);
        for (std::size_t i = 0; i < n; ++i) {
          lr[i] = gen::leak_ray(job.mesh->triangles, job.mesh->inside, o.seed, first + i);
          rays.set(i, lr[i].ray);
        }
        const Variant* chosen[] = {job.variant};
        for (std::size_t k = 0; k < isas.size(); ++k) {
          TraceResult out;
          trace_scene(job.scene, rays, TraceRequest{Query::kAny, 0}, isas[k], chosen, out);
          LeakCell& c = cells[k];
          for (std::size_t i = 0; i < n; ++i) {
            const int t = static_cast<int>(lr[i].target);
            ++c.rays[t];
            if (out.hits.status[i] != kHit) {
              ++c.leaks[t];
              if (c.first_failures.size() < 5 || first + i < c.first_failures.back().first) {
                c.first_failures.emplace_back(first + i, std::string(kTargetNames[t]) + ": " + io::describe(lr[i].ray) +
                                                             " (status " + std::to_string(out.hits.status[i]) + ")");
                keep_first(c.first_failures);
              }
            }
          }
        }
        const std::uint64_t now = done += kBlock * isas.size();
        if (o.progress) {
          std::lock_guard<std::mutex> lock(progress_mutex);
          o.progress(now, total);
        }
      }
    });
    std::vector<LeakCell> cells(isas.size());
    acc.combine_each([&](const std::vector<LeakCell>& part) {
      for (std::size_t k = 0; k < isas.size(); ++k) {
        for (int t = 0; t < 3; ++t) {
          cells[k].rays[t] += part[k].rays[t];
          cells[k].leaks[t] += part[k].leaks[t];
        }
        cells[k].first_failures.insert(cells[k].first_failures.end(), part[k].first_failures.begin(),
                                       part[k].first_failures.end());
      }
    });
    for (std::size_t k = 0; k < isas.size(); ++k) {
      LeakCell& c = cells[k];
      c.kernel = std::string(job.variant->name);
      c.isa = std::string(isa_name(isas[k]));
      c.mesh = job.mesh->name;
      c.seed = o.seed;
      keep_first(c.first_failures);
      rep.cells.push_back(std::move(c));
    }
  }
  std::sort(rep.cells.begin(), rep.cells.end(), [](const LeakCell& a, const LeakCell& b) {
    return std::tie(a.kernel, a.isa, a.mesh) < std::tie(b.kernel, b.isa, b.mesh);
  });
  return rep;
}

nlohmann::json to_json(const LeakReport& r) {
  nlohmann::json cells = nlohmann::json::array();
  for (const LeakCell& c : r.cells) {
    nlohmann::json fails = nlohmann::json::array();
    for (const auto& [idx, what] : c.first_failures) fails.push_back({{"ray", idx}, {"what", what}});
    nlohmann::json by = nlohmann::json::object();
    for (int t = 0; t < 3; ++t) by[kTargetNames[t]] = {{"rays", c.rays[t]}, {"leaks", c.leaks[t]}};
    cells.push_back({{"kernel", c.kernel}, {"isa", c.isa}, {"mesh", c.mesh}, {"seed", c.seed},
                     {"rays", c.total_rays()}, {"leaks", c.total_leaks()}, {"by_target", by},
                     {"first_failures", fails}});
  }
  return {{"format", "isect-leaks-1"}, {"seed", r.seed}, {"rays_per_mesh", r.rays}, {"cells", cells}};
}

std::string summary_table(const LeakReport& r) {
  std::string s;
  char line[256];
  std::snprintf(line, sizeof line, "%-22s %-7s %-16s %10s %8s %8s %8s %8s\n", "variant", "isa", "mesh", "rays", "leaks",
                "face", "edge", "vertex");
  s += line;
  for (const LeakCell& c : r.cells) {
    std::snprintf(line, sizeof line, "%-22s %-7s %-16s %10llu %8llu %8llu %8llu %8llu\n", c.kernel.c_str(), c.isa.c_str(),
                  c.mesh.c_str(), static_cast<unsigned long long>(c.total_rays()),
                  static_cast<unsigned long long>(c.total_leaks()), static_cast<unsigned long long>(c.leaks[0]),
                  static_cast<unsigned long long>(c.leaks[1]), static_cast<unsigned long long>(c.leaks[2]));
    s += line;
  }
  return s;
}

}  // namespace isect::campaign
