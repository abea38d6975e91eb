// Extremes sweeps of every family but spheres and grids (see isect/campaign/extremes.h).
#include "isect/campaign/extremes.h"

#include <tbb/parallel_for.h>

#include <cmath>
#include <stdexcept>

#include "isect/raygen.h"
#include "isect/raygen_cone.h"
#include "isect/raygen_cylinder.h"
#include "isect/raygen_ellipsoid.h"
#include "isect/raygen_quadric.h"
#include "isect/raygen_planar.h"
#include "isect/raygen_triangle.h"
#include "isect/reference.h"

namespace isect::campaign {
namespace {

constexpr float kUlpFloor = 0x1p-100f;
constexpr gen::Dist kBase = gen::Dist::kTargeted;

struct Axis {
  const char* name;
  int lo, hi, step;
};
constexpr Axis kAxes[] = {{"distance", 0, 7, 1}, {"scale", -30, 30, 5}};

double pow10(int e) {
  double x = 1.0;
  for (int i = 0; i < std::abs(e); ++i) x *= 10.0;
  return e < 0 ? 1.0 / x : x;
}

glm::dvec3 d3(const glm::vec3& v) { return {v.x, v.y, v.z}; }
glm::vec3 f3(const glm::dvec3& v) { return {static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z)}; }
double len(const glm::dvec3& v) { return std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z); }

// Per primitive type: the primitive of a block, its rays, centre and size, scaling, the reference.
struct BoxKind {
  using Prim = Box;
  static Prim make(std::uint64_t seed, std::uint64_t b) { return gen::box_for(kBase, seed, b); }
  static Ray ray(std::uint64_t seed, std::uint64_t i, const Prim& p) { return gen::box_ray(kBase, seed, i, p); }
  static glm::dvec3 centre(const Prim& p) { return (d3(p.lo) + d3(p.hi)) * 0.5; }
  static double size(const Prim& p) { return len(d3(p.hi) - d3(p.lo)); }
  static Prim scaled(const Prim& p, double s) { return {f3(d3(p.lo) * s), f3(d3(p.hi) * s)}; }
  static ref::ExactHit exact(const Ray& r, const Prim& p) { return ref::box(r, p); }
};
struct ObbKind {
  using Prim = Obb;
  static Prim make(std::uint64_t seed, std::uint64_t b) { return gen::obb_for(kBase, seed, b); }
  static Ray ray(std::uint64_t seed, std::uint64_t i, const Prim& p) { return gen::obb_ray(kBase, seed, i, p); }
  static glm::dvec3 centre(const Prim& p) { return d3(p.center); }
  static double size(const Prim& p) { return 2.0 * len(d3(p.half)); }
  static Prim scaled(const Prim& p, double s) { return {f3(d3(p.center) * s), f3(d3(p.half) * s), p.axes}; }
  static ref::ExactHit exact(const Ray& r, const Prim& p) { return ref::obb(r, p); }
};
struct TriangleKind {
  using Prim = Triangle;
  static Prim make(std::uint64_t seed, std::uint64_t b) { return gen::triangle_for(kBase, seed, b); }
  static Ray ray(std::uint64_t seed, std::uint64_t i, const Prim& p) { return gen::triangle_ray(kBase, seed, i, p); }
  static glm::dvec3 centre(const Prim& p) { return (d3(p.v0) + d3(p.v1) + d3(p.v2)) / 3.0; }
  static double size(const Prim& p) {
    return std::fmax(len(d3(p.v1) - d3(p.v0)), std::fmax(len(d3(p.v2) - d3(p.v1)), len(d3(p.v0) - d3(p.v2))));
  }
  static Prim scaled(const Prim& p, double s) { return {f3(d3(p.v0) * s), f3(d3(p.v1) * s), f3(d3(p.v2) * s)}; }
  static ref::ExactTriHit exact(const Ray& r, const Prim& p) { return ref::triangle(r, p); }
};
struct QuadKind {
  using Prim = Quad;
  static Prim make(std::uint64_t seed, std::uint64_t b) { return gen::quad_for(kBase, seed, b); }
  static Ray ray(std::uint64_t seed, std::uint64_t i, const Prim& p) { return gen::quad_ray(kBase, seed, i, p); }
  static glm::dvec3 centre(const Prim& p) { return (d3(p.v0) + d3(p.v1) + d3(p.v2) + d3(p.v3)) * 0.25; }
  static double size(const Prim& p) { return std::fmax(len(d3(p.v2) - d3(p.v0)), len(d3(p.v3) - d3(p.v1))); }
  static Prim scaled(const Prim& p, double s) {
    return {f3(d3(p.v0) * s), f3(d3(p.v1) * s), f3(d3(p.v2) * s), f3(d3(p.v3) * s)};
  }
  static ref::ExactTriHit exact(const Ray& r, const Prim& p) { return ref::quad(r, p); }
};

struct DiskKind {
  using Prim = Disk;
  static Prim make(std::uint64_t seed, std::uint64_t b) { return gen::disk_for(kBase, seed, b); }
  static Ray ray(std::uint64_t seed, std::uint64_t i, const Prim& p) { return gen::disk_ray(kBase, seed, i, p); }
  static glm::dvec3 centre(const Prim& p) { return d3(p.center); }
  static double size(const Prim& p) { return 2.0 * static_cast<double>(p.radius); }
  static Prim scaled(const Prim& p, double s) {
    return {f3(d3(p.center) * s), p.normal, static_cast<float>(static_cast<double>(p.radius) * s)};
  }
  static ref::ExactPlanarHit exact(const Ray& r, const Prim& p) { return ref::disk(r, p); }
};
// A plane has no size: its unit is the coordinates' (distance rows move the origin 10^e units
// back), its centre the point of it nearest the coordinate origin; scaling every point by s scales
// the offset.
struct PlaneKind {
  using Prim = Plane;
  static Prim make(std::uint64_t seed, std::uint64_t b) { return gen::plane_for(kBase, seed, b); }
  static Ray ray(std::uint64_t seed, std::uint64_t i, const Prim& p) { return gen::plane_ray(kBase, seed, i, p); }
  static glm::dvec3 centre(const Prim& p) {
    const glm::dvec3 n = d3(p.normal);
    return n * (static_cast<double>(p.offset) / (n.x * n.x + n.y * n.y + n.z * n.z));
  }
  static double size(const Prim&) { return 1.0; }
  static Prim scaled(const Prim& p, double s) { return {p.normal, static_cast<float>(static_cast<double>(p.offset) * s)}; }
  static ref::ExactPlanarHit exact(const Ray& r, const Prim& p) { return ref::plane(r, p); }
};

struct CylinderKind {
  using Prim = Cylinder;
  static Prim make(std::uint64_t seed, std::uint64_t b) { return gen::cylinder_for(kBase, seed, b); }
  static Ray ray(std::uint64_t seed, std::uint64_t i, const Prim& p) { return gen::cylinder_ray(kBase, seed, i, p); }
  static glm::dvec3 centre(const Prim& p) { return (d3(p.p0) + d3(p.p1)) * 0.5; }
  static double size(const Prim& p) { return len(d3(p.p1) - d3(p.p0)) + 2.0 * static_cast<double>(p.radius); }
  static Prim scaled(const Prim& p, double s) {
    return {f3(d3(p.p0) * s), f3(d3(p.p1) * s), static_cast<float>(static_cast<double>(p.radius) * s), p.caps};
  }
  static ref::ExactCylinderHit exact(const Ray& r, const Prim& p) { return ref::cylinder(r, p); }
};
struct ConeKind {
  using Prim = Cone;
  static Prim make(std::uint64_t seed, std::uint64_t b) { return gen::cone_for(kBase, seed, b); }
  static Ray ray(std::uint64_t seed, std::uint64_t i, const Prim& p) { return gen::cone_ray(kBase, seed, i, p); }
  static glm::dvec3 centre(const Prim& p) { return (d3(p.p0) + d3(p.p1)) * 0.5; }
  static double size(const Prim& p) {
    return len(d3(p.p1) - d3(p.p0)) + 2.0 * std::fmax(static_cast<double>(p.r0), static_cast<double>(p.r1));
  }
  static Prim scaled(const Prim& p, double s) {
    return {f3(d3(p.p0) * s), static_cast<float>(static_cast<double>(p.r0) * s), f3(d3(p.p1) * s),
            static_cast<float>(static_cast<double>(p.r1) * s), p.caps};
  }
  static ref::ExactConeHit exact(const Ray& r, const Prim& p) { return ref::cone(r, p); }
};
struct EllipsoidKind {
  using Prim = Ellipsoid;
  static Prim make(std::uint64_t seed, std::uint64_t b) { return gen::ellipsoid_for(kBase, seed, b); }
  static Ray ray(std::uint64_t seed, std::uint64_t i, const Prim& p) { return gen::ellipsoid_ray(kBase, seed, i, p); }
  static glm::dvec3 centre(const Prim& p) { return d3(p.center); }
  static double size(const Prim& p) {
    return 2.0 * std::fmax(static_cast<double>(p.radii.x), std::fmax(static_cast<double>(p.radii.y), static_cast<double>(p.radii.z)));
  }
  static Prim scaled(const Prim& p, double s) {
    Prim q = p;
    q.center = f3(d3(p.center) * s);
    q.radii = f3(d3(p.radii) * s);
    return q;
  }
  static ref::ExactSphereHit exact(const Ray& r, const Prim& p) { return ref::ellipsoid(r, p); }
};
// A general quadric's centre and size are its clip box's; scaling every point by s divides the
// quadratic coefficients by s and multiplies the constant by s (the polynomial times s, which
// keeps the surface and every coefficient inside the float range for |log10 s| ≤ 30).
struct QuadricKind {
  using Prim = Quadric;
  static Prim make(std::uint64_t seed, std::uint64_t b) { return gen::quadric_for(kBase, seed, b); }
  static Ray ray(std::uint64_t seed, std::uint64_t i, const Prim& p) { return gen::quadric_ray(kBase, seed, i, p); }
  static glm::dvec3 centre(const Prim& p) { return (d3(p.lo) + d3(p.hi)) * 0.5; }
  static double size(const Prim& p) {
    const glm::dvec3 w = d3(p.hi) - d3(p.lo);
    return std::fmax(w.x, std::fmax(w.y, w.z));
  }
  static Prim scaled(const Prim& p, double s) {
    Prim q = p;
    for (std::size_t i = 0; i < 6; ++i) q.coef[i] = static_cast<float>(static_cast<double>(p.coef[i]) / s);
    q.coef[9] = static_cast<float>(static_cast<double>(p.coef[9]) * s);
    q.lo = f3(d3(p.lo) * s);
    q.hi = f3(d3(p.hi) * s);
    return q;
  }
  static ref::ExactQuadricHit exact(const Ray& r, const Prim& p) { return ref::quadric(r, p); }
};

/// Ray i of the block, transformed for the row.
template <class K>
Ray transformed(const Ray& base, const typename K::Prim& prim, const Axis& axis, double x) {
  Ray r = base;
  r.tnear = 0.0f;
  r.tfar = kMaxFloat;
  if (axis.name[0] == 's') {
    r.org = f3(d3(base.org) * x);
    return r;
  }
  const glm::dvec3 o = d3(base.org), d = d3(base.dir), c = K::centre(prim);
  const double dd = d.x * d.x + d.y * d.y + d.z * d.z;
  if (!(dd > 0.0) || !std::isfinite(dd)) return r;
  const glm::dvec3 q = o + d * (((c - o).x * d.x + (c - o).y * d.y + (c - o).z * d.z) / dd);
  r.org = f3(q - d * (x * K::size(prim) / std::sqrt(dd)));
  return r;
}

template <class K>
void run_row(const SweepOptions& opt, const Variant& v, const Axis& axis, int e, SweepRow& row) {
  const double x = pow10(e);
  const std::uint64_t blocks = (opt.rays + gen::kRaysPerPrimitive - 1) / gen::kRaysPerPrimitive;
  const Variant* chosen[] = {&v};
  for (std::uint64_t b = 0; b < blocks; ++b) {
    const typename K::Prim base = K::make(opt.seed, b);
    const typename K::Prim prim = axis.name[0] == 's' ? K::scaled(base, x) : base;
    Scene scene;
    scene.add(prim);
    RayBatch batch(gen::kRaysPerPrimitive);
    std::vector<Ray> rays;
    for (std::uint64_t i = 0; i < gen::kRaysPerPrimitive; ++i) {
      rays.push_back(transformed<K>(K::ray(opt.seed, b * gen::kRaysPerPrimitive + i, base), base, axis, x));
      batch.set(i, rays.back());
    }
    TraceResult got;
    trace_scene(scene, batch, TraceRequest{Query::kClosest, kFieldT}, opt.isa, chosen, got);
    for (std::size_t i = 0; i < rays.size(); ++i) {
      const auto exact = K::exact(rays[i], prim);
      if (exact.status == kInvalid) continue;
      const bool kh = got.hits.status[i] == kHit, rh = exact.status == kHit;
      ++row.rays;
      row.reference_hits += rh;
      row.false_hits += kh && !rh;
      row.false_misses += rh && !kh;
      if (kh && rh && (exact.t == 0.0f || std::fabs(exact.t) >= kUlpFloor)) row.ulp.add(ref::ulp_diff(got.hits.t[i], exact.t));
    }
  }
}

}  // namespace

std::vector<SweepRow> extremes_sweep(const SweepOptions& options) {
  std::vector<const Variant*> kernels = options.kernels;
  auto swept = [](const Variant& v) {
    return v.primitive == PrimitiveType::kBox || v.primitive == PrimitiveType::kObb ||
           v.primitive == PrimitiveType::kTriangle || v.primitive == PrimitiveType::kQuad ||
           v.primitive == PrimitiveType::kDisk || v.primitive == PrimitiveType::kPlane ||
           v.primitive == PrimitiveType::kCylinder || v.primitive == PrimitiveType::kEllipsoid ||
           v.primitive == PrimitiveType::kCone ||
           v.primitive == PrimitiveType::kQuadric;
  };
  if (kernels.empty())
    for (const Variant& v : variants())
      if (swept(v)) kernels.push_back(&v);
  for (const Variant* v : kernels)
    if (!swept(*v)) throw std::invalid_argument("extremes sweep: " + std::string(v->name) + " is not a box, OBB, triangle, quad, disk, plane, cylinder, ellipsoid, cone or quadric kernel");
  if (!isa_supported(options.isa))
    throw std::invalid_argument("extremes sweep: ISA " + std::string(isa_name(options.isa)) + " is not supported");
  std::vector<SweepRow> rows;
  struct Job {
    const Variant* v;
    const Axis* axis;
    int e;
  };
  std::vector<Job> jobs;
  for (const Variant* v : kernels)
    for (const Axis& a : kAxes)
      for (int e = a.lo; e <= a.hi; e += a.step) {
        jobs.push_back({v, &a, e});
        SweepRow r;
        r.kernel = std::string(v->name);
        r.axis = a.name;
        r.exponent = e;
        rows.push_back(r);
      }
  tbb::parallel_for(std::size_t{0}, jobs.size(), [&](std::size_t k) {
    const Job& j = jobs[k];
    switch (j.v->primitive) {
      case PrimitiveType::kBox: run_row<BoxKind>(options, *j.v, *j.axis, j.e, rows[k]); break;
      case PrimitiveType::kObb: run_row<ObbKind>(options, *j.v, *j.axis, j.e, rows[k]); break;
      case PrimitiveType::kTriangle: run_row<TriangleKind>(options, *j.v, *j.axis, j.e, rows[k]); break;
      case PrimitiveType::kDisk: run_row<DiskKind>(options, *j.v, *j.axis, j.e, rows[k]); break;
      case PrimitiveType::kPlane: run_row<PlaneKind>(options, *j.v, *j.axis, j.e, rows[k]); break;
      case PrimitiveType::kCylinder: run_row<CylinderKind>(options, *j.v, *j.axis, j.e, rows[k]); break;
      case PrimitiveType::kEllipsoid: run_row<EllipsoidKind>(options, *j.v, *j.axis, j.e, rows[k]); break;
      case PrimitiveType::kCone: run_row<ConeKind>(options, *j.v, *j.axis, j.e, rows[k]); break;
      case PrimitiveType::kQuadric: run_row<QuadricKind>(options, *j.v, *j.axis, j.e, rows[k]); break;
      default: run_row<QuadKind>(options, *j.v, *j.axis, j.e, rows[k]); break;
    }
  });
  return rows;
}

}  // namespace isect::campaign
