// Self-hits after reintersection (see isect/campaign/reintersect.h).
#include "isect/campaign/reintersect.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "isect/mesh_gen.h"
#include "isect/reference.h"
#include "isect/quadric/sphere_offset.h"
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

// --- Spheres -------------------------------------------------------------------------------------

std::uint64_t mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// Uniform double in [0, 1) from draw k of ray i of a case.
double draw(std::uint64_t seed, std::uint64_t i, unsigned k) {
  return static_cast<double>(mix(mix(seed ^ mix(i)) + k) >> 11) * 0x1p-53;
}

glm::dvec3 unit_from(double u, double w) {
  const double z = 2.0 * u - 1.0, r = std::sqrt(std::fmax(0.0, 1.0 - z * z)), phi = 2.0 * 3.14159265358979323846 * w;
  return {r * std::cos(phi), r * std::sin(phi), z};
}

struct SphereCase {
  const char* name;
  int exponent;     // radius in [2^e, 2^(e+1))
  double distance;  // centre distance from the coordinate origin, in radii
};
constexpr SphereCase kSphereCases[] = {
    {"sphere r=1", 0, 2.0}, {"sphere r=2^-30", -30, 2.0}, {"sphere r=2^30", 30, 2.0}, {"sphere far", 0, 0x1p20}};

Sphere case_sphere(const SphereCase& c, std::uint64_t seed) {
  const double r = std::ldexp(1.0 + draw(seed, 0, 100), c.exponent);
  const glm::dvec3 centre = c.distance * r * unit_from(draw(seed, 0, 101), draw(seed, 0, 102));
  return Sphere{glm::vec3(centre), static_cast<float>(r)};
}

glm::vec3 sphere_leaving_origin(const Variant& v, const Sphere& s, const Ray& in, float t, const glm::vec3& dir, bool offset) {
  if (!offset) return sphere_offset_origin(s, in, t, dir, SphereOriginOffset{0.0, 0.0});
  const std::string_view n = v.name;
  if (n == "sphere.naive") return sphere_offset_origin<SphereNaive>(s, in, t, dir);
  if (n == "sphere.stable") return sphere_offset_origin<SphereStable>(s, in, t, dir);
  if (n == "sphere.double") return sphere_offset_origin<SphereDouble>(s, in, t, dir);
  throw std::invalid_argument("reintersect: no recommended offset for " + std::string(n));
}

void run_sphere_cell(const SphereCase& sc, const Variant& v, Isa isa, const ReintersectOptions& opt,
                     ReintersectCell& cell) {
  const std::uint64_t seed = mix(opt.seed ^ mix(static_cast<std::uint64_t>(&sc - kSphereCases) + 1));
  const Sphere s = case_sphere(sc, seed);
  Scene scene;
  scene.add(s);
  const Variant* chosen[] = {&v};
  const glm::dvec3 c(s.center);
  const double r = s.radius;
  RayBatch incoming(opt.rays);
  for (std::uint64_t i = 0; i < opt.rays; ++i) {
    const glm::dvec3 o = c + 4.0 * r * unit_from(draw(seed, i + 1, 0), draw(seed, i + 1, 1));
    const glm::dvec3 aim = c + 0.9 * r * std::cbrt(draw(seed, i + 1, 4)) * unit_from(draw(seed, i + 1, 2), draw(seed, i + 1, 3));
    incoming.set(i, Ray{glm::vec3(o), glm::vec3(glm::normalize(aim - o)), 0.0f, kMaxFloat});
  }
  cell.incoming = opt.rays;
  TraceResult first;
  trace_scene(scene, incoming, TraceRequest{Query::kClosest, kFieldT}, isa, chosen, first);
  std::vector<double> cosine;
  std::vector<Ray> plain, offset;
  for (std::uint64_t i = 0; i < opt.rays; ++i) {
    if (first.hits.status[i] != kHit) continue;
    const Ray in = incoming.get(i);
    const float t = first.hits.t[i];
    const glm::dvec3 d(in.dir), p = glm::dvec3(in.org) + static_cast<double>(t) * d;
    const glm::dvec3 n = glm::normalize(p - c);
    const double dn = glm::dot(d, n);
    const glm::vec3 dirs[2] = {glm::vec3(d - 2.0 * dn * n), in.dir};  // reflected, transmitted
    for (const glm::vec3& dir : dirs) {
      const double cs = glm::dot(glm::normalize(glm::dvec3(dir)), n);
      if (std::fabs(cs) < 0x1p-10) continue;
      cosine.push_back(cs);
      plain.push_back(Ray{sphere_leaving_origin(v, s, in, t, dir, false), dir, 0.0f, kMaxFloat});
      offset.push_back(Ray{sphere_leaving_origin(v, s, in, t, dir, true), dir, 0.0f, kMaxFloat});
    }
  }
  cell.leaving = cosine.size();
  for (int k = 0; k < 2; ++k) {
    const std::vector<Ray>& rays = k == 0 ? plain : offset;
    RayBatch batch(rays.size());
    for (std::size_t j = 0; j < rays.size(); ++j) batch.set(j, rays[j]);
    TraceResult next;
    trace_scene(scene, batch, TraceRequest{Query::kClosest, kFieldT}, isa, chosen, next);
    std::uint64_t self = 0;
    for (std::size_t j = 0; j < rays.size(); ++j) {
      if (next.hits.status[j] != kHit) continue;
      self += cosine[j] > 0.0 || static_cast<double>(next.hits.t[j]) < r * -cosine[j];
    }
    (k == 0 ? cell.self_plain : cell.self_offset) = self;
  }
}

// --- Disks, planes, cylinders, ellipsoids ---------------------------------------------------------

struct ShapeCase {
  const char* name;
  int exponent;     // size in [2^e, 2^(e+1))
  double distance;  // centre distance from the coordinate origin, in sizes
};
constexpr PrimitiveType kShapeTypes[] = {PrimitiveType::kDisk,     PrimitiveType::kPlane,     PrimitiveType::kCylinder,
                                         PrimitiveType::kCone,     PrimitiveType::kEllipsoid, PrimitiveType::kQuadric};
constexpr ShapeCase kShapeCases[] = {{"r=1", 0, 2.0}, {"r=2^-30", -30, 2.0}, {"r=2^30", 30, 2.0}, {"far", 0, 0x1p20}};

/// Whether a case applies to a type. A general quadric is written in world coordinates, so far from
/// the origin its float coefficients cannot hold the shape: 2^20 sizes away, J = c·Mc − 1 is about
/// 2^40 and its rounding is far larger than the 1 that sets the size. General quadrics skip "far".
bool shape_case_applies(PrimitiveType type, const ShapeCase& c) { return type != PrimitiveType::kQuadric || c.distance <= 2.0; }

/// One case's primitive: flat (a disk, a plane: a line meets it once, so every hit of a continued
/// ray is a self-hit) or convex and closed (a capped cylinder or cone, an ellipsoid, a general
/// quadric that is an ellipsoid inside its clip box: a continued ray going inwards has one legitimate
/// hit, where it exits), and the exact last root of a ray, for the latter.
struct ShapeInstance {
  Scene scene;
  glm::dvec3 centre{0.0};
  double size = 0.0;
  bool flat = false;
  std::function<double(const Ray&)> exit;  ///< largest exact root in [0, tfar] (0 when none)
};

/// An orthonormal frame (a, b, c) around the unit vector a: the ellipsoid's axes.
std::pair<glm::dvec3, glm::dvec3> frame_around(const glm::dvec3& a) {
  const glm::dvec3 helper = std::fabs(a.x) < 0.5 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  const glm::dvec3 b = glm::normalize(glm::cross(a, helper));
  return {b, glm::cross(a, b)};
}

ShapeInstance shape_instance(PrimitiveType type, const ShapeCase& c, std::uint64_t seed) {
  ShapeInstance in;
  in.size = std::ldexp(1.0 + draw(seed, 0, 100), c.exponent);
  in.centre = c.distance * in.size * unit_from(draw(seed, 0, 101), draw(seed, 0, 102));
  const glm::dvec3 a = unit_from(draw(seed, 0, 103), draw(seed, 0, 104));
  const glm::vec3 centre(in.centre), axis(a);
  const float size = static_cast<float>(in.size);
  switch (type) {
    case PrimitiveType::kDisk:
      in.scene.add(Disk{centre, axis, size});
      in.flat = true;
      break;
    case PrimitiveType::kPlane:
      in.scene.add(Plane{axis, static_cast<float>(glm::dot(a, glm::dvec3(centre)))});
      in.flat = true;
      break;
    case PrimitiveType::kCylinder: {
      const Cylinder cyl{glm::vec3(in.centre - in.size * a), glm::vec3(in.centre + in.size * a), 0.5f * size, true};
      in.scene.add(cyl);
      in.exit = [cyl](const Ray& r) {
        const ref::ExactCylinderHit h = ref::cylinder(r, cyl);
        double t = 0.0;
        for (int k = 0; k < 4; ++k)
          if (h.in[k]) t = std::max(t, static_cast<double>(h.ts[k]));
        return t;
      };
      break;
    }
    case PrimitiveType::kCone: {
      // A capped frustum of length 2s, radii s/2 and s/8 (convex, as the capped cylinder).
      const Cone cone{glm::vec3(in.centre - in.size * a), 0.5f * size, glm::vec3(in.centre + in.size * a), 0.125f * size, true};
      in.scene.add(cone);
      in.exit = [cone](const Ray& r) {
        const ref::ExactConeHit h = ref::cone(r, cone);
        double t = 0.0;
        for (int k = 0; k < 4; ++k)
          if (h.in[k]) t = std::max(t, static_cast<double>(h.ts[k]));
        return t;
      };
      break;
    }
    case PrimitiveType::kEllipsoid: {
      // Semi-axes size, size/2, size/4 along an orthonormal frame around `a`.
      const auto [b, c2] = frame_around(a);
      Ellipsoid e{centre, glm::vec3(size, 0.5f * size, 0.25f * size), glm::mat3(glm::vec3(a), glm::vec3(b), glm::vec3(c2))};
      in.scene.add(e);
      in.exit = [e](const Ray& r) {
        const ref::ExactSphereHit h = ref::ellipsoid(r, e);
        return h.in1 ? static_cast<double>(h.t1) : h.in0 ? static_cast<double>(h.t0) : 0.0;
      };
      break;
    }
    case PrimitiveType::kQuadric: {
      // The ellipsoid case's ellipsoid, written as (x − c)ᵀM(x − c) = 1 with M = R·diag(1/s², 4/s², 16/s²)·Rᵀ
      // and expanded into the ten coefficients (rounded to float: the primitive is the float quadric,
      // still an ellipsoid this near the origin), clipped by a box that holds it whole.
      const auto [b, c2] = frame_around(a);
      const glm::dvec3 axes[3] = {a, b, c2};
      const double inv2[3] = {1.0 / (in.size * in.size), 4.0 / (in.size * in.size), 16.0 / (in.size * in.size)};
      glm::dmat3 m(0.0);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          for (int k = 0; k < 3; ++k) m[j][i] += axes[k][i] * inv2[k] * axes[k][j];
      const glm::dvec3 c(centre), mc = m * c;
      Quadric q;
      const double coef[10] = {m[0][0],       m[1][1],       m[2][2],       2.0 * m[1][0], 2.0 * m[2][0],
                               2.0 * m[2][1], -2.0 * mc[0],  -2.0 * mc[1],  -2.0 * mc[2],  glm::dot(c, mc) - 1.0};
      for (int k = 0; k < 10; ++k) q.coef[static_cast<std::size_t>(k)] = static_cast<float>(coef[k]);
      q.lo = glm::vec3(c - 1.25 * in.size);
      q.hi = glm::vec3(c + 1.25 * in.size);
      in.scene.add(q);
      in.exit = [q](const Ray& r) {
        const ref::ExactQuadricHit h = ref::quadric(r, q);
        return h.in1 ? static_cast<double>(h.t1) : h.in0 ? static_cast<double>(h.t0) : 0.0;
      };
      break;
    }
    default: throw std::invalid_argument("reintersect: no shape case for this primitive type");
  }
  return in;
}

void run_shape_cell(PrimitiveType type, const ShapeCase& sc, const Variant& v, Isa isa, const ReintersectOptions& opt,
                    ReintersectCell& cell) {
  const std::uint64_t seed =
      mix(opt.seed ^ mix(static_cast<std::uint64_t>(&sc - kShapeCases) + 1) ^ mix(static_cast<std::uint64_t>(type) + 17));
  const ShapeInstance shape = shape_instance(type, sc, seed);
  const Variant* chosen[] = {&v};
  const double s = shape.size;
  RayBatch incoming(opt.rays);
  for (std::uint64_t i = 0; i < opt.rays; ++i) {
    const glm::dvec3 o = shape.centre + 4.0 * s * unit_from(draw(seed, i + 1, 0), draw(seed, i + 1, 1));
    const glm::dvec3 aim =
        shape.centre + 0.9 * s * std::cbrt(draw(seed, i + 1, 4)) * unit_from(draw(seed, i + 1, 2), draw(seed, i + 1, 3));
    incoming.set(i, Ray{glm::vec3(o), glm::vec3(glm::normalize(aim - o)), 0.0f, kMaxFloat});
  }
  cell.incoming = opt.rays;
  cell.has_offset = false;
  TraceResult first;
  trace_scene(shape.scene, incoming, TraceRequest{Query::kClosest, kFieldT | kFieldNormal}, isa, chosen, first);
  std::vector<bool> inwards;
  std::vector<Ray> rays;
  for (std::uint64_t i = 0; i < opt.rays; ++i) {
    if (first.hits.status[i] != kHit) continue;
    const Ray in = incoming.get(i);
    const glm::dvec3 d(in.dir), p = glm::dvec3(in.org) + static_cast<double>(first.hits.t[i]) * d;
    const glm::dvec3 n(first.hits.ng[0][i], first.hits.ng[1][i], first.hits.ng[2][i]);
    const double dn = glm::dot(d, n);
    if (!(std::fabs(dn) >= 0x1p-10)) continue;  // near the tangent plane (or no usable normal)
    // Every incoming ray starts outside: the reflected one leaves outwards, the transmitted one inwards.
    const glm::vec3 dirs[2] = {glm::vec3(d - 2.0 * dn * n), in.dir};
    for (int k = 0; k < 2; ++k) {
      inwards.push_back(k == 1);
      rays.push_back(Ray{glm::vec3(p), dirs[k], 0.0f, kMaxFloat});
    }
  }
  cell.leaving = rays.size();
  RayBatch batch(rays.size());
  for (std::size_t j = 0; j < rays.size(); ++j) batch.set(j, rays[j]);
  TraceResult next;
  trace_scene(shape.scene, batch, TraceRequest{Query::kClosest, kFieldT}, isa, chosen, next);
  std::uint64_t self = 0;
  for (std::size_t j = 0; j < rays.size(); ++j) {
    if (next.hits.status[j] != kHit) continue;
    self += shape.flat || !inwards[j] || static_cast<double>(next.hits.t[j]) < 0.5 * shape.exit(rays[j]);
  }
  cell.self_plain = self;
}

std::vector<Isa> checked_isas(const ReintersectOptions& options) {
  std::vector<Isa> isas = options.isas;
  if (isas.empty())
    for (Isa isa : kAllIsas)
      if (isa_supported(isa)) isas.push_back(isa);
  for (Isa isa : isas)
    if (!isa_supported(isa)) throw std::invalid_argument("reintersect: ISA " + std::string(isa_name(isa)) + " is not supported");
  return isas;
}

}  // namespace

namespace {

// Every kernel × ISA × scene case as a cell, run in parallel: `type` is the kernels' primitive
// type (what `what` names in errors), `cases` the scene cases with their names, run(case, variant,
// isa, cell) one cell.
template <class Case, class Run>
std::vector<ReintersectCell> run_cells(const ReintersectOptions& options, PrimitiveType type, const char* what,
                                       const std::vector<std::pair<const Case*, std::string>>& cases, Run run) {
  std::vector<const Variant*> kernels = options.kernels;
  if (kernels.empty())
    for (const Variant& v : variants())
      if (v.primitive == type) kernels.push_back(&v);
  for (const Variant* v : kernels)
    if (v->primitive != type)
      throw std::invalid_argument("reintersect: " + std::string(v->name) + " is not a " + what + " kernel");
  const std::vector<Isa> isas = checked_isas(options);
  struct Job {
    const Case* c;
    const Variant* v;
    Isa isa;
  };
  std::vector<Job> jobs;
  std::vector<ReintersectCell> cells;
  for (const Variant* v : kernels)
    for (Isa isa : isas)
      for (const auto& [c, name] : cases) {
        jobs.push_back({c, v, isa});
        ReintersectCell cell;
        cell.kernel = std::string(v->name);
        cell.isa = std::string(isa_name(isa));
        cell.mesh = name;
        cells.push_back(cell);
      }
  tbb::parallel_for(std::size_t{0}, jobs.size(), [&](std::size_t k) { run(*jobs[k].c, *jobs[k].v, jobs[k].isa, cells[k]); });
  return cells;
}

}  // namespace

std::vector<ReintersectCell> run_sphere_reintersect(const ReintersectOptions& options) {
  std::vector<std::pair<const SphereCase*, std::string>> cases;
  for (const SphereCase& sc : kSphereCases) cases.emplace_back(&sc, sc.name);
  return run_cells(options, PrimitiveType::kSphere, "sphere", cases,
                   [&](const SphereCase& c, const Variant& v, Isa isa, ReintersectCell& cell) {
                     run_sphere_cell(c, v, isa, options, cell);
                   });
}

std::vector<ReintersectCell> run_reintersect(const std::vector<LeakMesh>& meshes, const ReintersectOptions& options) {
  std::vector<std::pair<const LeakMesh*, std::string>> cases;
  for (const LeakMesh& m : meshes)
    if (m.quads.empty()) cases.emplace_back(&m, m.name);
  return run_cells(options, PrimitiveType::kTriangle, "triangle", cases,
                   [&](const LeakMesh& m, const Variant& v, Isa isa, ReintersectCell& cell) {
                     run_cell(m, v, isa, options, cell);
                   });
}

std::vector<ReintersectCell> run_shape_reintersect(const ReintersectOptions& options) {
  std::vector<ReintersectCell> cells;
  for (const PrimitiveType type : kShapeTypes) {
    ReintersectOptions o = options;
    o.kernels.clear();
    for (const Variant* v : options.kernels)
      if (v->primitive == type) o.kernels.push_back(v);
    if (!options.kernels.empty() && o.kernels.empty()) continue;
    std::vector<std::pair<const ShapeCase*, std::string>> cases;
    const std::string what(primitive_name(type));
    for (const ShapeCase& sc : kShapeCases)
      if (shape_case_applies(type, sc)) cases.emplace_back(&sc, what + " " + sc.name);
    const std::vector<ReintersectCell> part =
        run_cells(o, type, what.c_str(), cases, [&](const ShapeCase& c, const Variant& v, Isa isa, ReintersectCell& cell) {
          run_shape_cell(type, c, v, isa, o, cell);
        });
    cells.insert(cells.end(), part.begin(), part.end());
  }
  for (const Variant* v : options.kernels)
    if (std::find(std::begin(kShapeTypes), std::end(kShapeTypes), v->primitive) == std::end(kShapeTypes))
      throw std::invalid_argument("reintersect: " + std::string(v->name) +
                                  " is not a disk, plane, cylinder, cone, ellipsoid or quadric kernel");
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
                   {"self_offset", c.has_offset ? nlohmann::json(c.self_offset) : nlohmann::json(nullptr)}});
  return {{"format", "isect-reintersect-1"}, {"seed", options.seed}, {"rays_per_mesh", options.rays}, {"cells", out}};
}

}  // namespace isect::campaign
