// Self-hits after reintersection (see isect/campaign/reintersect.h).
#include "isect/campaign/reintersect.h"

#include <tbb/parallel_for.h>

#include <cmath>
#include <stdexcept>
#include <tuple>

#include "isect/mesh_gen.h"
#include "isect/triangle/offset.h"

namespace isect::campaign {
namespace {

glm::dvec3 d3(const glm::vec3& v) { return {v.x, v.y, v.z}; }

/// The continued ray's origin for variant v: the recommended offset of its policy, or none.
glm::vec3 leaving_origin(const Variant& v, const Triangle& tri, float u, float w, const glm::vec3& dir, bool offset) {
  if (!offset) return offset_origin(tri, u, w, dir, OriginOffset{0.0, 0.0});
  const std::string_view n = v.name;
  if (n == "triangle.moller") return offset_origin<TriangleMoller>(tri, u, w, dir);
  if (n == "triangle.pluecker") return offset_origin<TrianglePluecker>(tri, u, w, dir);
  if (n == "triangle.watertight") return offset_origin<TriangleWatertight>(tri, u, w, dir);
  if (n == "triangle.baldwin_weber") return offset_origin<TriangleBaldwinWeber>(tri, u, w, dir);
  if (n == "triangle.moller_double") return offset_origin<TriangleMollerDouble>(tri, u, w, dir);
  throw std::invalid_argument("reintersect: no recommended offset for " + std::string(n));
}

void run_cell(const LeakMesh& mesh, const Variant& v, Isa isa, const ReintersectOptions& opt, ReintersectCell& cell) {
  Scene scene;
  scene.add(mesh.triangles);
  const auto& faces = scene.triangles.items;
  const Variant* chosen[] = {&v};
  RayBatch incoming(opt.rays);
  for (std::uint64_t i = 0; i < opt.rays; ++i) {
    const gen::LeakRay lr = gen::leak_ray(mesh.triangles, mesh.inside, opt.seed, i);
    Ray r = lr.ray;
    if (i % 2 == 1) {  // from outside: mirror the origin through the target, aim at the same point
      const glm::dvec3 p = d3(lr.point), o = d3(lr.ray.org);
      const glm::dvec3 out = p + (p - o);
      r.org = glm::vec3(out);
      r.dir = glm::vec3(p - d3(r.org));
    }
    incoming.set(i, r);
  }
  cell.incoming = opt.rays;
  TraceResult first;
  trace_scene(scene, incoming, TraceRequest{Query::kClosest, kFieldT | kFieldId | kFieldUV}, isa, chosen, first);
  std::vector<std::int32_t> face_of;
  std::vector<Ray> plain, offset;
  for (std::uint64_t i = 0; i < opt.rays; ++i) {
    if (first.hits.status[i] != kHit) continue;
    const std::int32_t f = first.hits.sub[i];
    const Triangle& tri = faces[static_cast<std::size_t>(f)];
    const glm::dvec3 d = d3(incoming.get(i).dir);
    const glm::dvec3 e1 = d3(tri.v1) - d3(tri.v0), e2 = d3(tri.v2) - d3(tri.v0);
    const glm::dvec3 n(e1.y * e2.z - e1.z * e2.y, e1.z * e2.x - e1.x * e2.z, e1.x * e2.y - e1.y * e2.x);
    const double nn = n.x * n.x + n.y * n.y + n.z * n.z, dn = d.x * n.x + d.y * n.y + d.z * n.z;
    if (!(nn > 0.0) || dn == 0.0) continue;
    const glm::vec3 dirs[2] = {glm::vec3(d - n * (2.0 * dn / nn)), incoming.get(i).dir};  // reflected, transmitted
    for (const glm::vec3& dir : dirs) {
      face_of.push_back(f);
      plain.push_back(Ray{leaving_origin(v, tri, first.hits.u[i], first.hits.v[i], dir, false), dir, 0.0f, kMaxFloat});
      offset.push_back(Ray{leaving_origin(v, tri, first.hits.u[i], first.hits.v[i], dir, true), dir, 0.0f, kMaxFloat});
    }
  }
  cell.leaving = face_of.size();
  for (int k = 0; k < 2; ++k) {
    const std::vector<Ray>& rays = k == 0 ? plain : offset;
    RayBatch batch(rays.size());
    for (std::size_t j = 0; j < rays.size(); ++j) batch.set(j, rays[j]);
    TraceResult all;
    trace_scene(scene, batch, TraceRequest{Query::kAll, kFieldT | kFieldId}, isa, chosen, all);
    std::uint64_t self = 0;
    for (const HitRecord& h : all.all) self += h.sub == face_of[h.ray];
    (k == 0 ? cell.self_plain : cell.self_offset) = self;
  }
}

}  // namespace

std::vector<ReintersectCell> run_reintersect(const std::vector<LeakMesh>& meshes, const ReintersectOptions& options) {
  std::vector<const Variant*> kernels = options.kernels;
  if (kernels.empty())
    for (const Variant& v : variants())
      if (v.primitive == PrimitiveType::kTriangle) kernels.push_back(&v);
  for (const Variant* v : kernels)
    if (v->primitive != PrimitiveType::kTriangle)
      throw std::invalid_argument("reintersect: " + std::string(v->name) + " is not a triangle kernel");
  std::vector<Isa> isas = options.isas;
  if (isas.empty())
    for (Isa isa : kAllIsas)
      if (isa_supported(isa)) isas.push_back(isa);
  for (Isa isa : isas)
    if (!isa_supported(isa)) throw std::invalid_argument("reintersect: ISA " + std::string(isa_name(isa)) + " is not supported");
  struct Job {
    const LeakMesh* mesh;
    const Variant* v;
    Isa isa;
  };
  std::vector<Job> jobs;
  std::vector<ReintersectCell> cells;
  for (const Variant* v : kernels)
    for (Isa isa : isas)
      for (const LeakMesh& m : meshes) {
        if (!m.quads.empty()) continue;
        jobs.push_back({&m, v, isa});
        ReintersectCell c;
        c.kernel = std::string(v->name);
        c.isa = std::string(isa_name(isa));
        c.mesh = m.name;
        cells.push_back(c);
      }
  tbb::parallel_for(std::size_t{0}, jobs.size(),
                    [&](std::size_t k) { run_cell(*jobs[k].mesh, *jobs[k].v, jobs[k].isa, options, cells[k]); });
  return cells;
}

nlohmann::json reintersect_to_json(const std::vector<ReintersectCell>& cells, const ReintersectOptions& options) {
  nlohmann::json out = nlohmann::json::array();
  for (const ReintersectCell& c : cells)
    out.push_back({{"kernel", c.kernel},
                   {"isa", c.isa},
                   {"mesh", c.mesh},
                   {"incoming", c.incoming},
                   {"leaving", c.leaving},
                   {"self_plain", c.self_plain},
                   {"self_offset", c.self_offset}});
  return {{"format", "isect-reintersect-1"}, {"seed", options.seed}, {"rays_per_mesh", options.rays}, {"cells", out}};
}

}  // namespace isect::campaign
