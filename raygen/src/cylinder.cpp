// Cylinder distributions (see isect/raygen_cylinder.h and docs/distributions.md "Cylinders").
//
// Conventions as in sphere.cpp and planar.cpp: geometry is drawn in double and rounded to float
// once; only +, −, ×, ÷, sqrt, ldexp and nextafter are used; every draw is its own statement.
// Exact constructions (points on the side, on a rim, tangent and axis-parallel directions) are
// built from small dyadic numbers on axis-aligned cylinders and kept exact only where every
// component is a float.
#include "isect/raygen_cylinder.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "axial_shape.h"
#include "counter_rng.h"
#include "surface_cases.h"

namespace isect::gen {
namespace {

using detail::bad_float;
using detail::corrupt;
using detail::cross;
using detail::DVec;
using detail::dot;
using detail::length;
using detail::random_unit;
using detail::Rng;
using detail::round_float;
using detail::subnormal;
using detail::to_double;
using detail::to_float;
using namespace axial;

// Streams of their own, apart from the other families (0x10 … 0x80).
constexpr std::uint64_t kStreamCylinder = 0xb0, kStreamRay = 0x100;

// ---------------------------------------------------------------------------------------------
// Cylinders

Cylinder dyadic_cylinder(Rng& r) {
  const double x = (r.below(257) - 128) / 16.0, y = (r.below(257) - 128) / 16.0, z = (r.below(257) - 128) / 16.0;
  const DVec p0(x, y, z);
  const int k = r.below(3);
  const double sign = r.sign();
  const double len = (1 + r.below(8)) / 4.0;
  DVec p1 = p0;
  p1[k] += sign * len;
  const double radius = std::ldexp(5.0, -r.below(4));
  const bool caps = r.coin();
  return {to_float(p0), to_float(p1), round_float(radius), caps};
}

Cylinder oblique_cylinder(Rng& r) {
  const DVec p0 = detail::uniform3(r, -8, 8);
  DVec axis;
  if (r.coin()) {
    const double x = r.small_int(3), y = r.small_int(3), z = r.below(7) - 3.0;
    axis = DVec(x, y, z);
  } else {
    const DVec u = random_unit(r);
    const double len = r.octaves(-2, 3);
    axis = u * len;
  }
  const double radius = r.octaves(-3, 3);
  const bool caps = r.coin();
  return {to_float(p0), to_float(p0 + axis), round_float(radius), caps};
}

Cylinder scale_cylinder(Rng& r) {
  const double radius = r.octaves(-20, 20);  // ≈ 1e-6 … 1e6
  const double len = radius * r.octaves(-4, 4);
  DVec axis;
  if (r.coin()) {
    axis = DVec(0.0);
    const int k = r.below(3);
    axis[k] = r.sign();
  } else {
    axis = random_unit(r);
  }
  const DVec u = random_unit(r);
  // Centres far from the world origin: in radius units, or absolutely (2^10 … 2^20).
  const double offset = r.coin() ? radius * r.octaves(0, 24) : r.octaves(10, 20);
  const DVec p0 = u * offset;
  const bool caps = r.coin();
  return {to_float(p0), to_float(p0 + axis * len), round_float(radius), caps};
}

Cylinder degenerate_cylinder(Rng& r) {
  Cylinder c = r.coin() ? dyadic_cylinder(r) : oblique_cylinder(r);
  switch (r.below(10)) {
    case 0: c.radius = 0.0f; break;
    case 1: c.radius = -0.0f; break;
    case 2: c.radius = -c.radius; break;
    case 3: c.radius = std::fabs(subnormal(r)); break;  // valid: r² underflows in float
    case 4: c.p1 = c.p0; break;
    case 5: c.p0[r.below(3)] = bad_float(r); break;
    case 6: c.p1[r.below(3)] = bad_float(r); break;
    case 7: c.radius = r.coin() ? std::numeric_limits<float>::quiet_NaN() : std::numeric_limits<float>::infinity(); break;
    case 8: {  // valid: an axis one ulp long
      const int k = r.below(3);
      c.p1 = c.p0;
      c.p1[k] = std::nextafter(c.p0[k], kMaxFloat);
      break;
    }
    default: c.radius = 0x1p100f; break;  // valid: huge
  }
  return c;
}

Cylinder cylinder_of(Dist dist, Rng& r) {
  switch (dist) {
    case Dist::kGrazing:
    case Dist::kAxis:
    case Dist::kInside: return r.one_in(4) ? oblique_cylinder(r) : dyadic_cylinder(r);
    case Dist::kScale: return scale_cylinder(r);
    case Dist::kDegenerate: return degenerate_cylinder(r);
    default: return r.coin() ? dyadic_cylinder(r) : oblique_cylinder(r);
  }
}

// ---------------------------------------------------------------------------------------------
// Rays

/// A point exactly on the side at axial h (axis-aligned dyadic cylinders: (±3·e1 ± 4·e2)·r/5, in
/// either order), else the rounded point at the radius; `u` is the unit radial direction used.
DVec side_point(Rng& r, const Shape& s, double h, DVec& u) {
  if (s.aligned) {
    const double a = r.sign() * 3.0, b = r.sign() * 4.0;
    const bool swap = r.coin();
    u = (s.e1 * (swap ? b : a) + s.e2 * (swap ? a : b)) / 5.0;
    const DVec p = s.p0 + s.ax * h + u * s.r;
    if (is_float(p)) return p;
  }
  u = radial(r, s);
  return to_double(to_float(s.p0 + s.ax * h + u * s.r));
}

Ray uniform_ray(Rng& r, const Shape& s) {
  const DVec o = s.c + detail::uniform3(r, -3, 3) * s.size;
  const DVec d = random_unit(r);
  return make(o, d * std::ldexp(1.0, r.below(5) - 2));
}

Ray targeted_ray(Rng& r, const Shape& s) {
  const DVec o = outside(r, s);
  const double h = s.len * r.uniform(-0.2, 1.2);
  const double rho = r.uniform(0.0, 1.3);
  return aim(r, o, point(r, s, h, rho));
}

Ray grazing_ray(Rng& r, const Shape& s) {
  const int mode = r.below(6);
  const double h = s.len * (r.below(9) / 8.0);
  if (mode <= 1) {
    // Tangent to the side (exactly for axis-aligned dyadic cylinders: the line keeps distance r
    // from the axis at one point), or near-tangent by 2^-12 … 2^-40 of the radius.
    DVec u;
    DVec p = side_point(r, s, h, u);
    if (mode == 1) {
      const double sign = r.sign();
      p += u * (s.r * sign * std::ldexp(1.0, -12 - r.below(29)));
    }
    // Perpendicular to both the axis and the radial direction; integer components when aligned.
    DVec t = cross(s.ax, u);
    if (s.aligned) t *= 5.0;
    const double tilt = (r.below(5) - 2) / 4.0;
    const DVec d = t + s.ax * tilt;
    const double back = std::ldexp(1.0, std::ilogb(s.size) + 1 + r.below(2));
    return make(p - d * back, d);
  }
  if (mode == 2) {
    // Through a rim point (exactly on axis-aligned dyadic cylinders) from outside.
    DVec u;
    const DVec p = side_point(r, s, r.coin() ? 0.0 : s.len, u);
    const DVec o = to_double(to_float(outside(r, s)));
    Ray ray;
    ray.org = to_float(o);
    ray.dir = to_float(p - o);
    return ray;
  }
  if (mode == 3) {
    // In a cap plane (d·â = 0 exactly when axis-aligned): misses the caps, meets the side on its rims.
    const DVec o = s.p0 + s.ax * (r.coin() ? 0.0 : s.len) + s.e1 * (s.r * r.uniform(-2, 2)) - s.e2 * (2.0 * s.r);
    return make(o, s.e2 + s.e1 * ((r.below(5) - 2) / 4.0));
  }
  // Nearly parallel to the axis: tilted by 2^-8 … 2^-40, from before p0, within or near the radius.
  const double tilt = std::ldexp(1.0, -8 - r.below(33));
  const DVec o = point(r, s, -s.len * r.uniform(0.1, 2.0), r.uniform(0.0, 1.2));
  return make(o, s.ax + s.e1 * (r.sign() * tilt));
}

Ray axis_ray(Rng& r, const Shape& s) {
  const int mode = r.below(4);
  if (mode == 3) {
    // Direction components exactly ±0 (both signs).
    DVec d;
    const int first = r.below(3);
    const bool two = r.coin();
    const int second = (first + 1 + r.below(2)) % 3;
    for (int a = 0; a < 3; ++a) d[a] = (a == first || (two && a == second)) ? 0.0 : r.small_int(4);
    const DVec o = s.c + detail::uniform3(r, -1.5, 1.5) * s.size;
    Ray ray = make(o, d);
    for (int a = 0; a < 3; ++a)
      if (d[a] == 0.0) ray.dir[a] = r.coin() ? 0.0f : -0.0f;
    return ray;
  }
  // Parallel to the axis (exactly when axis-aligned): inside the radius, outside it, or on the side.
  const double where = r.uniform(-1.0, 2.0);
  const double h = s.len * where;
  DVec o;
  if (mode == 0) {
    o = point(r, s, h, r.uniform(0.0, 0.95));
  } else if (mode == 1) {
    o = point(r, s, h, r.uniform(1.05, 3.0));
  } else {
    DVec u;
    o = side_point(r, s, s.aligned ? s.len * std::floor(where * 8.0) / 8.0 : h, u);
  }
  const double sign = r.sign();
  const double scale = std::ldexp(1.0, r.below(5) - 2);
  return make(o, s.ax * (sign * scale));
}

Ray far_ray(Rng& r, const Shape& s) {
  const double k = r.octaves(10, 24);  // ≈ 1e3 … 1.7e7 sizes away
  const DVec u = random_unit(r);
  const DVec o = s.c + u * (s.size * k);
  const double h = s.len * r.uniform(0.0, 1.0);
  const double rho = r.uniform(0.0, 1.3);
  const DVec target = point(r, s, h, rho);
  Ray ray = make(o, target - o);
  if (r.coin()) {
    const DVec d = to_double(ray.dir);
    ray.dir = to_float(d / length(d));
  }
  return ray;
}

Ray inside_ray(Rng& r, const Shape& s) {
  const int mode = r.below(3);
  DVec o;
  if (mode == 0) {
    // On the side (exactly for axis-aligned dyadic cylinders).
    DVec u;
    o = side_point(r, s, s.len * (r.below(9) / 8.0), u);
  } else if (mode == 1) {
    // On a cap: p0 or p1 plus a small dyadic in-plane offset (exact when axis-aligned).
    const double a = r.below(9) - 4.0, b = r.below(9) - 4.0;
    o = s.p0 + s.ax * (r.coin() ? 0.0 : s.len) + (s.e1 * a + s.e2 * b) * (s.r / 8.0);
    if (!s.aligned) o = to_double(to_float(o));
  } else {
    o = point(r, s, s.len * r.unit(), r.unit());
  }
  const DVec d = random_unit(r);
  return make(o, d * std::ldexp(1.0, r.below(5) - 2));
}

Ray degenerate_ray(Rng& r, const Shape& s) {
  const int mode = r.below(3);
  if (mode == 0) {
    const DVec o = point(r, s, s.len * r.uniform(-0.5, 1.5), r.uniform(0.0, 2.0));
    Ray ray = make(o, DVec(0.0));
    for (int a = 0; a < 3; ++a) ray.dir[a] = r.coin() ? 0.0f : -0.0f;
    return ray;
  }
  Ray ray = targeted_ray(r, s);
  if (mode == 1) {
    const int n = 1 + r.below(3);
    const int first = r.below(3);
    for (int k = 0; k < n; ++k) ray.dir[(first + k) % 3] = subnormal(r);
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
    case Dist::kScale: return targeted_ray(r, s);  // the cylinder carries the scale
    case Dist::kInside: return inside_ray(r, s);
    case Dist::kDegenerate: return degenerate_ray(r, s);
    case Dist::kInvalid: return targeted_ray(r, s);
  }
  return Ray{};
}

/// For one ray in eight: tfar at (or one ulp beside) the first non-negative side root in double,
/// and for a quarter of those tnear = tfar as well.
void maybe_end_near(Rng& r, Ray& ray, const Shape& s) {
  if (!r.one_in(8)) return;
  const DVec o = to_double(ray.org);
  const DVec d(canonical_dir(ray.dir.x), canonical_dir(ray.dir.y), canonical_dir(ray.dir.z));
  const DVec f = o - s.p0;
  const DVec fp = f - s.ax * dot(f, s.ax), dp = d - s.ax * dot(d, s.ax);
  const double a = dot(dp, dp), b = dot(fp, dp), c = dot(fp, fp) - s.r * s.r;
  const double disc = b * b - a * c;
  double t = 0.0;
  if (a > 0.0 && disc >= 0.0) {
    const double root = std::sqrt(disc);
    t = (-b - root) / a;
    if (t < 0.0) t = (-b + root) / a;
  }
  if (!std::isfinite(t) || t < 0.0) t = 0.0;
  float tf = round_float(std::min(t, static_cast<double>(kMaxFloat)));
  const int nudge = r.below(3) - 1;
  if (nudge < 0) tf = std::nextafter(tf, -kMaxFloat);
  if (nudge > 0) tf = std::nextafter(tf, kMaxFloat);
  tf = std::clamp(tf, ray.tnear, kMaxFloat);
  ray.tfar = tf;
  if (r.one_in(4)) ray.tnear = tf;
}

}  // namespace

Cylinder cylinder_for(Dist d, std::uint64_t seed, std::uint64_t prim_index) {
  Rng r(hash(seed, kStreamCylinder + static_cast<std::uint64_t>(d), prim_index));
  return cylinder_of(d, r);
}

Ray cylinder_ray(Dist d, std::uint64_t seed, std::uint64_t index, const Cylinder& cylinder) {
  Rng r(hash(seed, kStreamRay + kStreamCylinder + static_cast<std::uint64_t>(d), index));
  const Shape sh = shape_of(cylinder.p0, cylinder.p1, cylinder.radius);
  Ray ray = draw(d, r, sh);
  if (d == Dist::kInvalid) corrupt(r, ray);
  else maybe_end_near(r, ray, sh);
  return ray;
}

}  // namespace isect::gen
