// Deterministic workloads (see workload.h): a splitmix64-style hash of (seed, index, stream).
#include "isect/perf/workload.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace isect::perf {

namespace {

std::uint64_t mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// Uniform double in [0, 1) from draw number k of ray i.
double uniform(std::uint64_t seed, std::size_t i, unsigned k) {
  const std::uint64_t h = mix(mix(seed ^ mix(static_cast<std::uint64_t>(i))) + k);
  return static_cast<double>(h >> 11) * 0x1p-53;
}

struct V3 {
  double x, y, z;
};

V3 unit_vector(double u, double v) {
  const double z = 2.0 * u - 1.0;
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  const double phi = 2.0 * 3.14159265358979323846 * v;
  return {r * std::cos(phi), r * std::sin(phi), z};
}

}  // namespace

bool workload_ray_hits(std::uint64_t seed, std::size_t i) { return uniform(seed, i, 0) < 0.5; }

bool has_workload(PrimitiveType type) {
  switch (type) {
    case PrimitiveType::kBox:
    case PrimitiveType::kObb:
    case PrimitiveType::kGrid:
    case PrimitiveType::kTriangle:
    case PrimitiveType::kQuad:
    case PrimitiveType::kSphere:
    case PrimitiveType::kDisk:
    case PrimitiveType::kPlane:
    case PrimitiveType::kCylinder:
    case PrimitiveType::kEllipsoid:
    case PrimitiveType::kCone: return true;
    case PrimitiveType::kQuadric: return true;
  }
  return false;
}

PrimitiveType workload_family(PrimitiveType type) {
  switch (type) {
    case PrimitiveType::kBox:
    case PrimitiveType::kObb:
    case PrimitiveType::kGrid: return PrimitiveType::kBox;
    case PrimitiveType::kTriangle: return PrimitiveType::kTriangle;
    case PrimitiveType::kQuad: return PrimitiveType::kQuad;
    case PrimitiveType::kSphere: return PrimitiveType::kSphere;
    case PrimitiveType::kDisk: return PrimitiveType::kDisk;
    case PrimitiveType::kPlane: return PrimitiveType::kPlane;
    case PrimitiveType::kCylinder: return PrimitiveType::kCylinder;
    case PrimitiveType::kEllipsoid: return PrimitiveType::kEllipsoid;
    case PrimitiveType::kCone: return PrimitiveType::kCone;
    case PrimitiveType::kQuadric: return PrimitiveType::kQuadric;
  }
  throw std::invalid_argument("no benchmark workload for " + std::string(primitive_name(type)) + "s");
}

namespace {

V3 vec(const glm::vec3& v) { return {v.x, v.y, v.z}; }
V3 lerp3(const V3& a, const V3& b, const V3& c, double wb, double wc) {
  // a + wb·(b − a) + wc·(c − a), in double.
  return {a.x + wb * (b.x - a.x) + wc * (c.x - a.x), a.y + wb * (b.y - a.y) + wc * (c.y - a.y),
          a.z + wb * (b.z - a.z) + wc * (c.z - a.z)};
}

V3 unit_normal() {
  const V3 n = vec(kUnitDisk.normal);
  const double len = std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z);
  return {n.x / len, n.y / len, n.z / len};
}

// An orthonormal pair perpendicular to the unit vector n (whose y or z is non-zero):
// b1 = n × x̂ normalized, b2 = n × b1.
void frame_of(const V3& n, V3& b1, V3& b2) {
  V3 a{0.0, n.z, -n.y};
  const double la = std::sqrt(a.y * a.y + a.z * a.z);
  b1 = {a.x / la, a.y / la, a.z / la};
  b2 = {n.y * b1.z - n.z * b1.y, n.z * b1.x - n.x * b1.z, n.x * b1.y - n.y * b1.x};
}

// A point of the shape around the axis p0 → p1 with radius r0 + (r1 − r0)·s at axial fraction s:
// s = 0.1 + 0.8·r3, at 0.8 of that radius times √r4 and the angle 2π·r5 (cylinders: uniform in
// volume; cones: uniform in area per cross-section).
V3 axial_point(const glm::vec3& p0f, const glm::vec3& p1f, double r0, double r1, double r3, double r4, double r5) {
  const V3 p0 = vec(p0f), p1 = vec(p1f);
  const V3 a{p1.x - p0.x, p1.y - p0.y, p1.z - p0.z};
  const double la = std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z);
  const V3 n{a.x / la, a.y / la, a.z / la};
  V3 b1, b2;
  frame_of(n, b1, b2);
  const double s = 0.1 + 0.8 * r3, rad = r0 + (r1 - r0) * s, rho = 0.8 * rad * std::sqrt(r4);
  const double phi = 2.0 * 3.14159265358979323846 * r5;
  const double x = rho * std::cos(phi), y = rho * std::sin(phi);
  return {p0.x + s * a.x + x * b1.x + y * b2.x, p0.y + s * a.y + x * b1.y + y * b2.y, p0.z + s * a.z + x * b1.z + y * b2.z};
}

// The frame of kUnitDisk's plane.
void disk_frame(V3& b1, V3& b2) { frame_of(unit_normal(), b1, b2); }

// The aim point of a ray built as a hit: a point of the target with margin (workload.h).
V3 aim_point(std::uint64_t seed, std::size_t i, PrimitiveType family) {
  const double r3 = uniform(seed, i, 3), r4 = uniform(seed, i, 4), r5 = uniform(seed, i, 5);
  switch (family) {
    case PrimitiveType::kTriangle: {
      // Uniform over the triangle shrunk to barycentrics >= m: fold the unit square onto the
      // lower triangle, then scale it into [m, 1 − 2m].
      constexpr double m = 0.05;
      double a = r3, b = r4;
      if (a + b > 1.0) a = 1.0 - a, b = 1.0 - b;
      const double wb = m + (1.0 - 3.0 * m) * a, wc = m + (1.0 - 3.0 * m) * b;
      return lerp3(vec(kUnitTriangle.v0), vec(kUnitTriangle.v1), vec(kUnitTriangle.v2), wb, wc);
    }
    case PrimitiveType::kQuad:
      return lerp3(vec(kUnitQuad.v0), vec(kUnitQuad.v1), vec(kUnitQuad.v3), 0.05 + 0.9 * r3, 0.05 + 0.9 * r4);
    case PrimitiveType::kSphere: {
      // Uniform in the ball of radius 0.4 about the centre: a unit direction times 0.4 ∛r5.
      const V3 u = unit_vector(r3, r4);
      const double rho = 0.4 * std::cbrt(r5);
      const glm::vec3& c = kUnitSphere.center;
      return {c.x + rho * u.x, c.y + rho * u.y, c.z + rho * u.z};
    }
    case PrimitiveType::kDisk:
    case PrimitiveType::kPlane: {
      // Uniform in the disk of radius 0.4 about the centre, in kUnitDisk's plane: polar
      // coordinates (0.4 √r3, 2π r4) along an orthonormal pair perpendicular to the normal.
      V3 b1, b2;
      disk_frame(b1, b2);
      const double rho = 0.4 * std::sqrt(r3), phi = 2.0 * 3.14159265358979323846 * r4;
      const double x = rho * std::cos(phi), y = rho * std::sin(phi);
      const glm::vec3& c = kUnitDisk.center;
      return {c.x + x * b1.x + y * b2.x, c.y + x * b1.y + y * b2.y, c.z + x * b1.z + y * b2.z};
    }
    case PrimitiveType::kCylinder:
      // Uniform in the coaxial cylinder of radius 0.8 r between 0.1 and 0.9 of the axis.
      return axial_point(kUnitCylinder.p0, kUnitCylinder.p1, kUnitCylinder.radius, kUnitCylinder.radius, r3, r4, r5);
    case PrimitiveType::kCone:
      // In the coaxial frustum of 0.8 times the radii between 0.1 and 0.9 of the axis.
      return axial_point(kUnitCone.p0, kUnitCone.p1, kUnitCone.r0, kUnitCone.r1, r3, r4, r5);
    case PrimitiveType::kEllipsoid: {
      // Uniform in the ellipsoid scaled by 0.8 about its centre: a point of the ball of radius 0.8
      // (unit_vector times 0.8 ∛r5) through the semi-axes.
      const Ellipsoid e = unit_ellipsoid();
      const V3 u = unit_vector(r3, r4);
      const double rho = 0.8 * std::cbrt(r5);
      const double l[3] = {rho * u.x * e.radii.x, rho * u.y * e.radii.y, rho * u.z * e.radii.z};
      V3 p = vec(e.center);
      for (int i = 0; i < 3; ++i) {
        p.x += l[i] * e.axes[i].x;
        p.y += l[i] * e.axes[i].y;
        p.z += l[i] * e.axes[i].z;
      }
      return p;
    }
    case PrimitiveType::kQuadric: {
      // A point of the hyperboloid itself at height 1/2 + s_z/4 (± 1/16), s the origin's direction
      // from the centre as workload_ray draws it, at an angle within ±45° of s's when the origin is
      // outside the tube (Q > 0: the wall facing it) and of the opposite one when it is inside the
      // tube's extension above or below the box (the far wall). The ray then crosses the surface
      // there at a bounded angle, inside the clip box (the tube's radius √(1/16 + (z − 1/2)²) stays
      // below 0.4); a point inside the tube would not guarantee a crossing, since the tube's inside
      // is not convex and meets the box's faces.
      const V3 s = unit_vector(uniform(seed, i, 1), uniform(seed, i, 2));
      const double z = 0.5 + 0.25 * s.z + 0.0625 * (2.0 * r3 - 1.0), dz = z - 0.5;
      const double rho = std::sqrt(0.0625 + dz * dz);
      const bool outside = 4.0 * (s.x * s.x + s.y * s.y - s.z * s.z) > 0.0625;
      const double phi = std::atan2(s.y, s.x) + (outside ? 0.0 : 3.14159265358979323846) + 1.5707963267948966 * (r4 - 0.5);
      return {0.5 + rho * std::cos(phi), 0.5 + rho * std::sin(phi), z};
    }
    default: return {0.1 + 0.8 * r3, 0.1 + 0.8 * r4, 0.1 + 0.8 * r5};
  }
}

}  // namespace

Ray workload_ray(std::uint64_t seed, std::size_t i, PrimitiveType type) {
  const V3 c{0.5, 0.5, 0.5};
  const V3 s = unit_vector(uniform(seed, i, 1), uniform(seed, i, 2));
  const V3 o{c.x + 2.0 * s.x, c.y + 2.0 * s.y, c.z + 2.0 * s.z};
  V3 d;
  if (workload_ray_hits(seed, i)) {
    const V3 p = aim_point(seed, i, workload_family(type));
    d = {p.x - o.x, p.y - o.y, p.z - o.z};
  } else {
    d = unit_vector(uniform(seed, i, 3), uniform(seed, i, 4));
    // Into the half-space facing away from the centre, i.e. along +s.
    if (d.x * s.x + d.y * s.y + d.z * s.z < 0.0) d = {-d.x, -d.y, -d.z};
    if (type == PrimitiveType::kPlane) {
      // Away from the plane too: mirror d in it when it heads towards the side the origin is not on.
      const V3 n = unit_normal();
      const double side = n.x * s.x + n.y * s.y + n.z * s.z, dn = n.x * d.x + n.y * d.y + n.z * d.z;
      if (side * dn < 0.0) d = {d.x - 2.0 * dn * n.x, d.y - 2.0 * dn * n.y, d.z - 2.0 * dn * n.z};
    }
  }
  const double len = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
  Ray r;
  r.org = {static_cast<float>(o.x), static_cast<float>(o.y), static_cast<float>(o.z)};
  r.dir = {static_cast<float>(d.x / len), static_cast<float>(d.y / len), static_cast<float>(d.z / len)};
  r.tnear = 0.0f;
  r.tfar = 16.0f;
  return r;
}

RayBatch make_rays(std::size_t n, std::uint64_t seed, PrimitiveType type) {
  RayBatch b(n);
  for (std::size_t i = 0; i < n; ++i) b.set(i, workload_ray(seed, i, type));
  return b;
}

Scene unit_scene(PrimitiveType type) {
  Scene s;
  switch (type) {
    case PrimitiveType::kBox: s.add(kUnitBox); break;
    case PrimitiveType::kObb: s.add(Obb{{0.5f, 0.5f, 0.5f}, {0.5f, 0.5f, 0.5f}, glm::mat3(1.0f)}); break;
    case PrimitiveType::kGrid:
      s.add(Grid{kUnitBox.lo, kUnitBox.hi, glm::ivec3(kGridCells)});
      break;
    case PrimitiveType::kTriangle: s.add(kUnitTriangle); break;
    case PrimitiveType::kQuad: s.add(kUnitQuad); break;
    case PrimitiveType::kSphere: s.add(kUnitSphere); break;
    case PrimitiveType::kDisk: s.add(kUnitDisk); break;
    case PrimitiveType::kPlane: s.add(kUnitPlane); break;
    case PrimitiveType::kCylinder: s.add(kUnitCylinder); break;
    case PrimitiveType::kEllipsoid: s.add(unit_ellipsoid()); break;
    case PrimitiveType::kCone: s.add(kUnitCone); break;
    case PrimitiveType::kQuadric: s.add(unit_quadric()); break;
  }
  return s;
}

Ellipsoid unit_ellipsoid() {
  // Semi-axes along the rows of an exact rotation (a Pythagorean 3-4-5 turn about z, then the axes
  // permuted): no axis along a coordinate axis but the last.
  Ellipsoid e;
  e.center = {0.5f, 0.5f, 0.5f};
  e.radii = {0.4375f, 0.25f, 0.1875f};
  e.axes[0] = {0.6f, 0.8f, 0.0f};
  e.axes[1] = {-0.8f, 0.6f, 0.0f};
  e.axes[2] = {0.0f, 0.0f, 1.0f};
  return e;
}

std::vector<Triangle> crossover_triangles(std::size_t m, std::uint64_t seed) {
  std::vector<Triangle> out;
  out.reserve(m);
  const double s = std::min(0.45, 1.0 / std::sqrt(static_cast<double>(std::max<std::size_t>(m, 1))));
  // Stream 0x7c… keeps these draws apart from the ray workload's; M is mixed in so that every size
  // is its own set (a prefix would keep the big early triangles of a small set).
  const std::uint64_t base = mix(seed ^ 0x7c0ff5e7u) ^ mix(static_cast<std::uint64_t>(m));
  for (std::size_t j = 0; out.size() < m; ++j) {
    auto u = [&](unsigned k) { return uniform(base, j, k); };
    const V3 c{s + (1.0 - 2.0 * s) * u(0), s + (1.0 - 2.0 * s) * u(1), s + (1.0 - 2.0 * s) * u(2)};
    glm::vec3 p[3];
    for (int k = 0; k < 3; ++k) {
      const V3 d = unit_vector(u(3 + 2 * k), u(4 + 2 * k));
      p[k] = glm::vec3(static_cast<float>(c.x + s * d.x), static_cast<float>(c.y + s * d.y),
                       static_cast<float>(c.z + s * d.z));
    }
    const Triangle t{p[0], p[1], p[2]};
    if (!is_degenerate(t)) out.push_back(t);
  }
  return out;
}

std::vector<Triangle> triangle_row(std::size_t m) {
  std::vector<Triangle> out(m);
  for (std::size_t j = 0; j < m; ++j) {
    const float x = 0.5f + 2.0f * static_cast<float>(j);
    const float dy = j % 2 == 1 ? 2.0f : 0.0f;
    out[j] = Triangle{{x, 0.0f + dy, 0.0f}, {x, 1.0f + dy, 0.0f}, {x, 0.5f + dy, 1.0f}};
  }
  return out;
}

std::vector<Sphere> sphere_row(std::size_t m) {
  std::vector<Sphere> out(m);
  for (std::size_t j = 0; j < m; ++j) {
    const float x = 0.5f + 2.0f * static_cast<float>(j);
    const float y = j % 2 == 1 ? 2.5f : 0.5f;
    out[j] = Sphere{{x, y, 0.5f}, 0.5f};
  }
  return out;
}

BoxArray box_row(std::size_t m) {
  BoxArray a(m);
  for (std::size_t j = 0; j < m; ++j) {
    const float dx = 2.0f * static_cast<float>(j);
    const float dy = j % 2 == 1 ? 2.0f : 0.0f;
    a.set(j, Box{{kUnitBox.lo.x + dx, kUnitBox.lo.y + dy, kUnitBox.lo.z},
                 {kUnitBox.hi.x + dx, kUnitBox.hi.y + dy, kUnitBox.hi.z}});
  }
  return a;
}

Ray box_row_ray() {
  Ray r;
  r.org = {-1.0f, 0.5f, 0.5f};
  r.dir = {1.0f, 0x1p-10f, -0x1p-11f};
  r.tnear = 0.0f;
  r.tfar = kMaxFloat;
  return r;
}

Quadric unit_quadric() {
  // (x − ½)² + (y − ½)² − (z − ½)² − 1/16 = 0: every coefficient dyadic.
  Quadric q;
  q.coef = {1.0f, 1.0f, -1.0f, 0.0f, 0.0f, 0.0f, -1.0f, -1.0f, 1.0f, 0.1875f};
  q.lo = glm::vec3(0.0f);
  q.hi = glm::vec3(1.0f);
  return q;
}

}  // namespace isect::perf
