// Ellipsoid distributions (see isect/raygen_ellipsoid.h and docs/quadric.md "Ellipsoid
// distributions").
//
// Conventions as in sphere.cpp: geometry is drawn in double and rounded to float once; every draw
// is its own statement. Rays are drawn in the ellipsoid's unit-sphere frame (local x, |x| = 1 on
// the surface) and mapped to the world by p = c + Σ_i axes[i]·radii[i]·x_i (directions without
// the c), so a local direction keeps its parameter t.
#include "isect/raygen_ellipsoid.h"

#include <algorithm>
#include <cmath>

#include "counter_rng.h"
#include "surface_cases.h"

namespace isect::gen {
namespace {

using detail::bad_float;
using detail::corrupt;
using detail::dot;
using detail::DVec;
using detail::random_unit;
using detail::Rng;
using detail::subnormal;
using detail::to_double;
using detail::to_float;

// A stream of its own, apart from boxes (0x10 … 0x30), triangles (0x40, 0x50), spheres (0x60),
// disks and planes (0x70, 0x80).
constexpr std::uint64_t kStreamEllipsoid = 0xe0, kStreamRay = 0x100;

// ---------------------------------------------------------------------------------------------
// Ellipsoids

/// A signed permutation of the world axes (exactly orthonormal).
glm::mat3 signed_permutation(Rng& r) {
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  const int p = r.below(6);
  glm::mat3 m(0.0f);
  for (int i = 0; i < 3; ++i) {
    const double s = r.sign();
    m[i][perms[p][i]] = static_cast<float>(s);
  }
  return m;
}

/// The matrix of a random unit quaternion, computed in double and rounded to float (orthonormal
/// to a few 1e-8, far inside kEllipsoidAxesTolerance).
glm::mat3 random_rotation(Rng& r) {
  double q[4];
  for (int tries = 0; tries < 64; ++tries) {
    const double a = r.uniform(-1, 1), b = r.uniform(-1, 1), c = r.uniform(-1, 1), d = r.uniform(-1, 1);
    const double l2 = a * a + b * b + c * c + d * d;
    q[0] = a;
    q[1] = b;
    q[2] = c;
    q[3] = d;
    if (l2 > 1e-4 && l2 <= 1.0) {
      const double l = std::sqrt(l2);
      for (double& x : q) x /= l;
      break;
    }
  }
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  // Rows of the rotation matrix; axes[i] = row i.
  const double m[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                          {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                          {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
  glm::mat3 out;
  for (int i = 0; i < 3; ++i) out[i] = to_float(DVec(m[i][0], m[i][1], m[i][2]));
  return out;
}

Ellipsoid dyadic_ellipsoid(Rng& r) {
  Ellipsoid e;
  const double x = (r.below(257) - 128) / 16.0, y = (r.below(257) - 128) / 16.0, z = (r.below(257) - 128) / 16.0;
  e.center = to_float(DVec(x, y, z));
  for (int i = 0; i < 3; ++i) {
    const int n = 1 + r.below(15);
    const int k = r.below(4);
    e.radii[i] = static_cast<float>(std::ldexp(static_cast<double>(n), -k));
  }
  e.axes = signed_permutation(r);
  return e;
}

/// Radii around `base`: equal, mildly unequal, or very unequal (2^-10 : 1 : 2^10 in a random order).
glm::vec3 radii_around(Rng& r, double base) {
  DVec radii;
  switch (r.below(3)) {
    case 0: radii = DVec(base); break;
    case 1: {
      const double a = base * r.uniform(0.5, 2), b = base * r.uniform(0.5, 2), c = base * r.uniform(0.5, 2);
      radii = DVec(a, b, c);
      break;
    }
    default: {
      const int first = r.below(3);
      const double k[3] = {0x1p-10, 1.0, 0x1p10};
      for (int i = 0; i < 3; ++i) radii[(first + i) % 3] = base * k[i];
      break;
    }
  }
  return to_float(radii);
}

Ellipsoid general_ellipsoid(Rng& r) {
  Ellipsoid e;
  e.center = to_float(detail::uniform3(r, -8, 8));
  const double base = r.octaves(-3, 3);
  e.radii = radii_around(r, base);
  e.axes = r.one_in(4) ? signed_permutation(r) : random_rotation(r);
  return e;
}

Ellipsoid scale_ellipsoid(Rng& r) {
  Ellipsoid e;
  e.axes = random_rotation(r);
  if (r.coin()) {
    // Radii 2^-20 … 2^20 (≈ 1e-6 … 1e6), the centre 1 … 2^24 radii from the world origin.
    const double base = r.octaves(-20, 20), offset = r.octaves(0, 24);
    const DVec u = random_unit(r);
    e.radii = radii_around(r, base);
    e.center = to_float(u * (base * offset));
    return e;
  }
  // Radii ratios up to 2^20 around a base of 2^-30 … 2^30.
  const double base = r.octaves(-30, 30);
  const double k0 = r.octaves(-10, 10), k1 = r.octaves(-10, 10);
  e.radii = to_float(DVec(base, base * k0, base * k1));
  const DVec u = random_unit(r);
  const double offset = r.octaves(-4, 8);
  e.center = to_float(u * (base * offset));
  return e;
}

Ellipsoid degenerate_ellipsoid(Rng& r) {
  Ellipsoid e = r.coin() ? dyadic_ellipsoid(r) : general_ellipsoid(r);
  const int axis = r.below(3);
  switch (r.below(10)) {
    case 0:
      if (r.coin()) e.radii[axis] = 0.0f;
      else e.radii = glm::vec3(0.0f);
      break;
    case 1: e.radii[axis] = -0.0f; break;
    case 2: e.radii[axis] = -e.radii[axis]; break;
    case 3: e.radii[axis] = bad_float(r); break;
    case 4: e.center[axis] = bad_float(r); break;
    case 5: e.axes[axis][r.below(3)] = bad_float(r); break;
    case 6: e.axes[axis] = e.axes[axis] * 2.0f; break;                // not orthonormal
    case 7: e.radii[axis] = std::fabs(subnormal(r)); break;            // valid: 1/radius overflows in float
    case 8: e.radii[axis] = 0x1p120f; break;                           // valid: a flat-out huge axis
    default: break;                                                    // an ordinary one, for the degenerate rays
  }
  return e;
}

Ellipsoid ellipsoid_of(Dist dist, Rng& r) {
  switch (dist) {
    case Dist::kGrazing:
    case Dist::kAxis: return r.one_in(4) ? general_ellipsoid(r) : dyadic_ellipsoid(r);
    case Dist::kScale: return scale_ellipsoid(r);
    case Dist::kDegenerate: return degenerate_ellipsoid(r);
    default: return r.coin() ? dyadic_ellipsoid(r) : general_ellipsoid(r);
  }
}

// ---------------------------------------------------------------------------------------------
// Rays

/// The ellipsoid as the ray draws see it: finite stand-ins for non-finite or non-positive values.
struct Shape {
  DVec c{0.0};
  DVec r{1.0};
  DVec axes[3] = {DVec(1, 0, 0), DVec(0, 1, 0), DVec(0, 0, 1)};
  double rmax = 1.0;
};

Shape shape_of(const Ellipsoid& e) {
  Shape s;
  for (int a = 0; a < 3; ++a) s.c[a] = std::isfinite(e.center[a]) ? static_cast<double>(e.center[a]) : 0.0;
  for (int a = 0; a < 3; ++a) {
    const double r = std::fabs(static_cast<double>(e.radii[a]));
    s.r[a] = std::isfinite(r) && r > 0.0 ? r : 1.0;
  }
  bool finite = true;
  for (int i = 0; i < 3; ++i) finite = finite && all_finite(e.axes[i]);
  if (finite)
    for (int i = 0; i < 3; ++i) s.axes[i] = to_double(e.axes[i]);
  s.rmax = std::max(s.r.x, std::max(s.r.y, s.r.z));
  return s;
}

/// World point of the local point x, and world vector of the local vector v.
DVec world_point(const Shape& s, const DVec& x) {
  DVec p = s.c;
  for (int i = 0; i < 3; ++i) p = p + s.axes[i] * (s.r[i] * x[i]);
  return p;
}
DVec world_vector(const Shape& s, const DVec& v) {
  DVec p(0.0);
  for (int i = 0; i < 3; ++i) p = p + s.axes[i] * (s.r[i] * v[i]);
  return p;
}

Ray make(const DVec& o, const DVec& d) {
  Ray ray;
  ray.org = to_float(o);
  ray.dir = to_float(d);
  return ray;
}

/// A local unit vector perpendicular to x (|x| = 1).
DVec perpendicular(Rng& r, const DVec& x) {
  for (int tries = 0; tries < 16; ++tries) {
    const DVec w = random_unit(r);
    const DVec p = detail::cross(x, w);
    const double l = detail::length(p);
    if (l > 1e-3) return p / l;
  }
  return std::fabs(x.x) < 0.9 ? detail::cross(x, DVec(1, 0, 0)) : detail::cross(x, DVec(0, 1, 0));
}

/// A ray from local point `from` through local point `to` (both mapped), with a random positive
/// direction length.
Ray between(Rng& r, const Shape& s, const DVec& from, const DVec& to) {
  const DVec o = world_point(s, from);
  const DVec d = world_point(s, to) - o;
  const double k = r.octaves(-2, 3);
  return make(o, d * k);
}

Ray uniform_ray(Rng& r, const Shape& s) {
  const DVec o = s.c + detail::uniform3(r, -3, 3) * s.rmax;
  return make(o, random_unit(r) * r.octaves(-2, 3));
}

Ray targeted_ray(Rng& r, const Shape& s) {
  // Aimed at a local point inside (about half) or just outside the unit sphere.
  const DVec target = random_unit(r) * (r.coin() ? r.uniform(0, 1) : r.uniform(1, 1.25));
  const DVec from = random_unit(r) * r.uniform(2, 8);
  return between(r, s, from, target);
}

Ray grazing_ray(Rng& r, const Shape& s) {
  // Tangent (exactly so for dyadic ellipsoids at x = ±e_i along e_j) or near-tangent lines.
  DVec x, v;
  if (r.coin()) {
    const int i = r.below(3), j = (i + 1 + r.below(2)) % 3;
    x = DVec(0.0);
    x[i] = r.sign();
    v = DVec(0.0);
    v[j] = r.sign();
  } else {
    x = random_unit(r);
    v = perpendicular(r, x);
  }
  const int kind = r.below(4);
  if (kind == 1) x = x * (1.0 + std::ldexp(1.0, -10 - r.below(40)));  // just outside: a near miss
  if (kind == 2) x = x * (1.0 - std::ldexp(1.0, -10 - r.below(40)));  // just inside: a near tangent hit
  const double back = r.uniform(1, 4);
  const DVec from = x - v * back;
  const DVec o = world_point(s, from);
  const DVec d = world_vector(s, v) * r.octaves(-1, 2);
  if (kind == 3) return make(world_point(s, x), d);  // starting at the tangent point
  return make(o, d);
}

Ray axis_ray(Rng& r, const Shape& s) {
  // Along a semi-axis (direction components exactly 0 for dyadic ellipsoids) or a world axis.
  DVec d(0.0);
  const int i = r.below(3);
  DVec o;
  if (r.coin()) {
    DVec x(0.0);
    x[i] = -r.sign() * r.uniform(1.5, 4);
    const int j = (i + 1) % 3;
    if (r.coin()) x[j] = r.uniform(-1.2, 1.2);  // off the axis line: parallel to it
    o = world_point(s, x);
    DVec v(0.0);
    v[i] = x[i] < 0 ? 1.0 : -1.0;
    d = world_vector(s, v);
  } else {
    d[i] = r.sign();
    o = s.c + random_unit(r) * (s.rmax * r.uniform(0, 1.5));
    o[i] = s.c[i] - d[i] * s.rmax * r.uniform(2, 4);
  }
  return make(o, d);
}

Ray far_ray(Rng& r, const Shape& s) {
  const DVec target = random_unit(r) * r.uniform(0, 0.9);
  const double dist = r.octaves(10, 24) * s.rmax;
  const DVec o = s.c + random_unit(r) * dist;
  return make(o, (world_point(s, target) - o) * (1.0 / dist) * r.octaves(-2, 3));
}

Ray inside_ray(Rng& r, const Shape& s) {
  DVec x;
  switch (r.below(3)) {
    case 0: x = random_unit(r) * r.uniform(0, 0.99); break;  // inside
    case 1: {
      x = DVec(0.0);
      x[r.below(3)] = r.sign();  // exactly on the surface for dyadic ellipsoids
      break;
    }
    default: x = random_unit(r); break;  // on the surface up to rounding
  }
  return make(world_point(s, x), world_vector(s, random_unit(r)) * r.octaves(-1, 2));
}

Ray degenerate_ray(Rng& r, const Shape& s) {
  Ray ray = targeted_ray(r, s);
  switch (r.below(3)) {
    case 0: ray.dir = glm::vec3(0.0f); break;
    case 1: {
      const int n = 1 + r.below(3);
      const int first = r.below(3);
      ray.dir = glm::vec3(0.0f);
      for (int k = 0; k < n; ++k) ray.dir[(first + k) % 3] = subnormal(r);
      break;
    }
    default: break;  // a targeted ray: the ellipsoid is the degenerate part
  }
  return ray;
}

Ray draw(Dist dist, Rng& r, const Shape& s) {
  switch (dist) {
    case Dist::kUniform: return uniform_ray(r, s);
    case Dist::kTargeted: return targeted_ray(r, s);
    case Dist::kGrazing: return grazing_ray(r, s);
    case Dist::kAxis: return axis_ray(r, s);
    case Dist::kFar: return far_ray(r, s);
    case Dist::kScale: return r.coin() ? targeted_ray(r, s) : far_ray(r, s);
    case Dist::kInside: return inside_ray(r, s);
    case Dist::kDegenerate: return degenerate_ray(r, s);
    case Dist::kInvalid: return targeted_ray(r, s);
  }
  return Ray{};
}

/// For one ray in eight: tfar at (or one ulp beside) a root in double — the first one at or after
/// 0, else the closest approach — and for a quarter of those tnear = tfar as well.
void maybe_end_near(Rng& r, Ray& ray, const Shape& s) {
  if (!r.one_in(8)) return;
  const DVec o = to_double(ray.org) - s.c;
  const DVec dw(canonical_dir(ray.dir.x), canonical_dir(ray.dir.y), canonical_dir(ray.dir.z));
  DVec g, h;
  for (int i = 0; i < 3; ++i) {
    g[i] = dot(s.axes[i], o) / s.r[i];
    h[i] = dot(s.axes[i], dw) / s.r[i];
  }
  const double a = dot(h, h), b = dot(g, h), c = dot(g, g) - 1.0;
  detail::end_near_root(r, ray, a, b, c);
}

}  // namespace

Ellipsoid ellipsoid_for(Dist d, std::uint64_t seed, std::uint64_t prim_index) {
  Rng r(hash(seed, kStreamEllipsoid + static_cast<std::uint64_t>(d), prim_index));
  return ellipsoid_of(d, r);
}

Ray ellipsoid_ray(Dist d, std::uint64_t seed, std::uint64_t index, const Ellipsoid& e) {
  Rng r(hash(seed, kStreamRay + kStreamEllipsoid + static_cast<std::uint64_t>(d), index));
  const Shape sh = shape_of(e);
  Ray ray = draw(d, r, sh);
  if (d == Dist::kInvalid) corrupt(r, ray);
  else maybe_end_near(r, ray, sh);
  return ray;
}

}  // namespace isect::gen
